"""Closed-form and semi-analytical solvers. Depends on ``cases`` only."""
__version__ = "0.1.0"
