"""biped_drake: design, optimize, simulate and evaluate energy-efficient semi-active bipeds on Drake."""

__version__ = "0.1.0"
