"""bmmplan.scenarios."""
