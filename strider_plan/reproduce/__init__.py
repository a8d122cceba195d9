"""The paper's tables and figures regenerated in simulation, one command each (``strider-plan reproduce``)."""
