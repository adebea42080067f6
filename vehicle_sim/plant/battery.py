"""LiPo battery and rotor power model for the simulated vehicle's BATTERY_STATUS / SYS_STATUS.

* ``rotor_power_w``: electrical power drawn by the rotors from momentum theory (ideal induced
  power of a hovering rotor, T^1.5 / sqrt(2 rho A), divided by the rotor's figure of merit and
  the motor-and-ESC efficiency) plus a constant avionics draw.
* ``Battery``: coulomb counting of a pack of ``n_cells`` LiPo cells in series with an
  open-circuit voltage from a typical discharge curve (4.2 V/cell full, 3.5 V/cell empty) and
  an internal resistance: the terminal voltage is V_oc - I R, and the current is the one that
  delivers the requested power at that terminal voltage, P = I (V_oc - I R).

Pure: no MAVLink imports. Units are SI (plus mAh for charge) and in the names.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from flightplan import checks

__all__ = [
    "CELL_FULL_V",
    "CELL_EMPTY_V",
    "AVIONICS_POWER_W",
    "cell_ocv_v",
    "rotor_power_w",
    "Battery",
    "charge_state",
]

CELL_FULL_V = 4.2
CELL_EMPTY_V = 3.5
AVIONICS_POWER_W = 5.0

# Open-circuit voltage of a LiPo cell (V) against state of charge (0..1): a typical curve
# with the steep knee below ~15 % and the flat plateau around 3.8 V.
_SOC = np.array([0.00, 0.05, 0.10, 0.15, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80, 0.90,
                 0.95, 1.00])
_OCV_V = np.array([CELL_EMPTY_V, 3.58, 3.64, 3.68, 3.71, 3.75, 3.79, 3.82, 3.86, 3.91, 3.98,
                   4.07, 4.13, CELL_FULL_V])



def cell_ocv_v(remaining: float) -> float:
    """Open-circuit voltage of one cell (V) at state of charge ``remaining`` (0..1, clipped)."""
    return float(np.interp(min(max(remaining, 0.0), 1.0), _SOC, _OCV_V))


def rotor_power_w(
    rotor_speeds_radps: Sequence[float] | np.ndarray,
    k_thrust: float,
    rotor_radius_m: float = 0.128,
    figure_of_merit: float = 0.6,
    rho: float = 1.225,
    motor_efficiency: float = 0.7,
    avionics_w: float = AVIONICS_POWER_W,
) -> float:
    """Electrical power (W) for rotors at ``rotor_speeds_radps`` (rad/s), momentum theory.

    T_i = k_thrust w_i^2 (N, ``k_thrust`` in N/(rad/s)^2), P_i = T_i^1.5 / (FM sqrt(2 rho A))
    with A = pi r^2 (m^2) and rho (kg/m^3) is the shaft power; the battery supplies
    sum(P_i) / motor_efficiency + avionics_w. ``motor_efficiency`` (motor times ESC, 0..1;
    0.7 is typical of small BLDC drives at hover) turns shaft power into electrical power;
    pass 1.0 for the shaft power alone. Climb and forward-flight power are not modelled.
    """
    w = np.asarray(rotor_speeds_radps, dtype=float)
    if w.size == 0 or not np.all(np.isfinite(w)):
        raise ValueError(f"rotor_speeds_radps: must be finite and non-empty (got {w!r})")
    k = checks.positive("k_thrust", k_thrust)
    r = checks.positive("rotor_radius_m", rotor_radius_m)
    fm = checks.positive("figure_of_merit", figure_of_merit)
    if fm > 1.0:
        raise ValueError(f"figure_of_merit: must be in (0, 1] (got {figure_of_merit!r})")
    density = checks.positive("rho", rho)
    eta = checks.positive("motor_efficiency", motor_efficiency)
    if eta > 1.0:
        raise ValueError(f"motor_efficiency: must be in (0, 1] (got {motor_efficiency!r})")
    avionics = checks.non_negative("avionics_w", avionics_w)
    thrust_n = k * w * w
    area_m2 = math.pi * r * r
    shaft_w = float(np.sum(thrust_n**1.5)) / (fm * math.sqrt(2.0 * density * area_m2))
    return shaft_w / eta + avionics


class Battery:
    """A LiPo pack: ``capacity_mah`` (mAh), ``n_cells`` in series, pack internal resistance
    ``internal_resistance_ohm`` (Ohm), starting at ``initial_remaining`` (0..1).

    ``update(dt_s, power_w)`` draws ``power_w`` (W) for ``dt_s`` (s). Charge is counted with
    the mean of the currents at the start and the end of the step (Heun); afterwards
    ``current_a`` and ``voltage_v`` describe the end of the step, so that current_a * voltage_v
    = power_w (the telemetry stays consistent). When the demand exceeds the most the pack
    can deliver, V_oc^2 / (4 R), the current is that of the maximum-power point and
    ``power_limited`` is True. Past empty, ``consumed_mah`` keeps counting while ``remaining``
    stays at 0 and the open-circuit voltage at 3.5 V/cell.
    """

    def __init__(self, capacity_mah: float = 5000.0, n_cells: int = 4,
                 internal_resistance_ohm: float = 0.02, initial_remaining: float = 1.0) -> None:
        self.capacity_mah = checks.positive("capacity_mah", capacity_mah)
        if isinstance(n_cells, bool) or not isinstance(n_cells, int) or n_cells < 1:
            raise ValueError(f"n_cells: must be an int >= 1 (got {n_cells!r})")
        self.n_cells = n_cells
        self.internal_resistance_ohm = checks.non_negative("internal_resistance_ohm",
                                                     internal_resistance_ohm)
        rem0 = checks.finite("initial_remaining", initial_remaining)
        if not 0.0 <= rem0 <= 1.0:
            raise ValueError(f"initial_remaining: must be in [0, 1] (got {initial_remaining!r})")
        self.consumed_mah = (1.0 - rem0) * self.capacity_mah  # mAh drawn since "full"
        self.current_a = 0.0        # A, of the last update
        self.power_w = 0.0          # W demanded in the last update
        self.power_limited = False  # the last demand exceeded the pack's maximum power
        self.elapsed_s = 0.0

    @property
    def remaining(self) -> float:
        """State of charge, 0 (empty) .. 1 (full)."""
        return min(max(1.0 - self.consumed_mah / self.capacity_mah, 0.0), 1.0)

    @property
    def open_circuit_voltage_v(self) -> float:
        """Pack voltage without load (V)."""
        return self.n_cells * cell_ocv_v(self.remaining)

    @property
    def voltage_v(self) -> float:
        """Pack terminal voltage under the last update's current (V): V_oc - I R."""
        return self.open_circuit_voltage_v - self.current_a * self.internal_resistance_ohm

    @property
    def cell_voltages_v(self) -> list[float]:
        """Terminal voltage of each cell (V); the cells are assumed balanced."""
        return [self.voltage_v / self.n_cells] * self.n_cells

    def _current(self, p: float) -> tuple[float, bool]:
        v_oc = self.open_circuit_voltage_v
        r = self.internal_resistance_ohm
        disc = v_oc * v_oc - 4.0 * r * p
        if disc < 0.0:  # beyond the maximum-power point V_oc^2 / (4 R)
            return v_oc / (2.0 * r), True
        # root of R I^2 - V_oc I + P = 0 on the stable branch, written to be exact for R = 0
        return 2.0 * p / (v_oc + math.sqrt(disc)), False

    def update(self, dt_s: float, power_w: float) -> None:
        """Draw ``power_w`` (W, >= 0) for ``dt_s`` (s, >= 0)."""
        dt = checks.non_negative("dt_s", dt_s)
        p = checks.non_negative("power_w", power_w)
        i_start, _ = self._current(p)
        self.consumed_mah += i_start * dt / 3.6  # A s -> mAh (predictor)
        i_end, _ = self._current(p)
        self.consumed_mah += (i_end - i_start) * dt / 7.2  # trapezoid (Heun) correction
        self.current_a, self.power_limited = self._current(p)  # operating point at the end
        self.power_w = p
        self.elapsed_s += dt


def charge_state(remaining: float, low_thr: float, crit_thr: float, emergen_thr: float) -> int:
    """MAV_BATTERY_CHARGE_STATE of a state of charge ``remaining`` (0..1) against PX4's
    ``BAT_LOW_THR`` / ``BAT_CRIT_THR`` / ``BAT_EMERGEN_THR`` (fractions; strict comparisons as
    PX4's battery.cpp): 1 OK, 2 LOW, 3 CRITICAL, 4 EMERGENCY."""
    if remaining < emergen_thr:
        return 4
    if remaining < crit_thr:
        return 3
    if remaining < low_thr:
        return 2
    return 1
