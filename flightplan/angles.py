"""Angle wrap and attitude conversions (quaternion <-> ZYX Euler), numpy reference versions.

Quaternions are (w, x, y, z), rotating body FRD into NED; Euler angles are ZYX (roll phi,
pitch theta, yaw psi) in radians, as MAVLink ATTITUDE / ATTITUDE_QUATERNION carry them.
The simulator's numba fast paths (``vehicle_sim.autopilot.estimation.euler_to_quat``,
``vehicle_sim.autopilot.control.wrap_pi``) compute the same;
``tests/unit/flightplan/test_angles.py`` checks that they agree.
"""

from __future__ import annotations

import numpy as np

__all__ = ["wrap_angle", "quat_to_euler", "euler_to_quat"]


def wrap_angle(a: np.ndarray | float) -> np.ndarray:
    """Wrap angle(s) in radians to the interval (-pi, pi]."""
    a = np.asarray(a, dtype=float)
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def quat_to_euler(q: np.ndarray) -> np.ndarray:
    """Quaternions (N, 4) (w, x, y, z; body -> NED) to ZYX Euler angles (N, 3) (roll, pitch,
    yaw) in radians, yaw in (-pi, pi]."""
    q = np.asarray(q, dtype=float).reshape(-1, 4)
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.column_stack([roll, pitch, yaw])


def euler_to_quat(euler_rad: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (N, 3) (roll, pitch, yaw; rad) to unit quaternions (N, 4) (w, x, y, z;
    body -> NED)."""
    e = np.asarray(euler_rad, dtype=float).reshape(-1, 3)
    cr, sr = np.cos(e[:, 0] / 2), np.sin(e[:, 0] / 2)
    cp, sp = np.cos(e[:, 1] / 2), np.sin(e[:, 1] / 2)
    cy, sy = np.cos(e[:, 2] / 2), np.sin(e[:, 2] / 2)
    return np.column_stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])
