"""The vehicle's onboard ULog log (PX4's log format): topic layouts (``topics``), the file
writer (``writer``) and the per-flight logger the process feeds (``logger``)."""

from .logger import FlightLogger

__all__ = ["FlightLogger"]
