"""Tests of the views: schedule.png, replay.html, tree.html."""
