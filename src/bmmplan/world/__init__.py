"""The world as the tasks change it, and the records the assignment layer hands the motion layer."""
