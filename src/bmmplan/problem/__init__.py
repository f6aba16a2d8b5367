"""bmmplan.problem."""
