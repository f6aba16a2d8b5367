"""bmmplan.robot."""
