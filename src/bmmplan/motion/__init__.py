"""bmmplan.motion."""
