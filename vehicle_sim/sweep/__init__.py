"""Sweeps: many headless flights over a grid or a seeded random sample of scenario
parameters, in parallel, resumable, into one table (``vehicle-sim sweep SPEC.toml``)."""
