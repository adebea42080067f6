"""The simulated vehicle: model parameters, rigid-body dynamics, sensors, battery."""
