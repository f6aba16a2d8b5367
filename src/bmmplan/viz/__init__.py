"""bmmplan.viz."""
