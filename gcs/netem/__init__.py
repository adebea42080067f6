"""A seeded user-space UDP proxy that impairs a MAVLink link (loss, duplicates, reordering,
delay, truncation, corruption per direction); no MAVLink decoding, usable against any UDP
endpoint (vehicle-sim, PX4 SITL, another ground station)."""

from .proxy import DirectionStats, Impairer, Impairment, LossyProxy, ProxyStats

__all__ = ["DirectionStats", "Impairer", "Impairment", "LossyProxy", "ProxyStats"]
