"""Shared fixtures: the built-in robot is loaded once per session."""

from __future__ import annotations

import pytest

from bmmplan.robot.robot import Robot


@pytest.fixture(scope="session")
def robot() -> Robot:
    """The built-in bmm17."""
    return Robot.builtin("bmm17")
