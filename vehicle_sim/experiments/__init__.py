"""Offline scenarios, the reproduction of the paper's experiments, and the fuzz campaign against
a vehicle process (``fuzz_campaign``)."""
