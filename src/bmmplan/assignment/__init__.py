"""bmmplan.assignment."""
