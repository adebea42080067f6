"""Physical constants both sides use (SI units)."""

from __future__ import annotations

#: standard gravity (m/s^2), as ISO 80000-3 defines it
GRAVITY_MPS2 = 9.80665
