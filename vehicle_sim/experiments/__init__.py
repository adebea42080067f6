"""Offline scenarios and the reproduction of the paper's experiments."""
