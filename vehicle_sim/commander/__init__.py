"""Modes, setpoint sources, failsafes, RTL, the navigator and mission feasibility checks."""
