"""strider_plan: humanoid loco-manipulation after STRIDER."""

__version__ = "0.1.0"
