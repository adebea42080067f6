"""Battery and rotor power: hover power and endurance of the default vehicle, discharge,
voltage sag, bad input."""

import math

import numpy as np
import pytest

from vehicle_sim.plant.battery import Battery, cell_ocv_v, rotor_power_w
from vehicle_sim.plant.params import DEFAULT_VEHICLE, hover_rotor_speed_radps

K = DEFAULT_VEHICLE.k_thrust_n_per_rad2s2


def hover_power_w(mass_kg: float = 1.5) -> float:
    w = hover_rotor_speed_radps(DEFAULT_VEHICLE._replace(mass_kg=mass_kg))
    return rotor_power_w([w] * 4, K)


def test_hover_power_is_plausible():
    assert DEFAULT_VEHICLE.mass_kg == 1.5
    assert 150.0 <= hover_power_w() <= 300.0


def test_momentum_theory_formula():
    w = np.array([700.0, 800.0, 900.0, 1000.0])
    t = K * w**2
    area = math.pi * 0.128**2
    shaft = np.sum(t**1.5) / (0.6 * math.sqrt(2 * 1.225 * area))
    assert rotor_power_w(w, K, motor_efficiency=1.0) == pytest.approx(shaft + 5.0)
    assert rotor_power_w(w, K, motor_efficiency=1.0, avionics_w=0.0) == pytest.approx(shaft)
    assert rotor_power_w(w, K) == pytest.approx(shaft / 0.7 + 5.0)
    # P ~ T^1.5: twice the thrust on every rotor costs 2^1.5 the rotor power
    p1 = rotor_power_w(w, K, avionics_w=0.0)
    assert rotor_power_w(w * math.sqrt(2), K, avionics_w=0.0) == pytest.approx(2**1.5 * p1)
    assert rotor_power_w(np.zeros(4), K) == 5.0
    assert rotor_power_w(-w, K) == rotor_power_w(w, K)


def test_hover_endurance_is_plausible_and_discharge_monotonic():
    b = Battery(5000, 4)
    p = hover_power_w()
    remaining, voltage = [b.remaining], []
    seconds = 0
    while b.remaining > 0.0 and seconds < 3600:
        b.update(1.0, p)
        seconds += 1
        remaining.append(b.remaining)
        voltage.append(b.voltage_v)
    assert 10.0 <= seconds / 60.0 <= 25.0
    assert np.all(np.diff(remaining) < 0.0)
    assert np.all(np.diff(voltage) <= 1e-12)
    assert remaining[-1] == 0.0 and b.consumed_mah >= 5000.0


def test_open_circuit_curve():
    assert cell_ocv_v(1.0) == 4.2 and cell_ocv_v(0.0) == 3.5
    assert cell_ocv_v(2.0) == 4.2 and cell_ocv_v(-1.0) == 3.5
    soc = np.linspace(0, 1, 101)
    assert np.all(np.diff([cell_ocv_v(s) for s in soc]) > 0)
    b = Battery()
    assert b.voltage_v == pytest.approx(16.8) and b.remaining == 1.0 and b.current_a == 0.0
    assert Battery(initial_remaining=0.0).voltage_v == pytest.approx(14.0)


def test_voltage_sags_under_load():
    b = Battery(internal_resistance_ohm=0.05)
    b.update(0.0, 0.0)
    idle_v = b.voltage_v
    b.update(0.0, 200.0)
    assert b.voltage_v < idle_v
    assert b.voltage_v == pytest.approx(b.open_circuit_voltage_v - b.current_a * 0.05)
    assert b.current_a * b.voltage_v == pytest.approx(200.0)
    assert b.remaining == 1.0  # dt = 0 draws no charge
    cells = b.cell_voltages_v
    assert len(cells) == 4 and len(set(cells)) == 1 and sum(cells) == pytest.approx(b.voltage_v)
    b.update(0.0, 0.0)
    assert b.voltage_v == pytest.approx(idle_v)


def test_ideal_pack_and_coulomb_count():
    b = Battery(internal_resistance_ohm=0.0)
    b.update(0.0, 168.0)  # 168 W at 16.8 V = 10 A
    assert b.current_a == pytest.approx(10.0) and b.voltage_v == pytest.approx(16.8)
    b.update(36.0, 168.0)  # 10 A (a little more as the voltage falls) for 36 s = 100 mAh
    assert b.consumed_mah == pytest.approx(100.0, rel=5e-3) and b.consumed_mah > 100.0
    assert b.remaining == pytest.approx(0.98, abs=1e-4)
    assert b.current_a * b.voltage_v == pytest.approx(168.0)
    assert b.voltage_v == pytest.approx(b.open_circuit_voltage_v)


def test_demand_beyond_maximum_power():
    b = Battery(internal_resistance_ohm=0.02)
    b.update(0.0, 1.0e5)
    assert b.power_limited
    assert b.current_a == pytest.approx(16.8 / 0.04)
    assert b.voltage_v == pytest.approx(8.4)
    b.update(1.0, 1.0e5)
    assert b.power_limited and b.voltage_v == pytest.approx(b.open_circuit_voltage_v / 2)
    b.update(1.0, 100.0)
    assert not b.power_limited


@pytest.mark.parametrize("dt,power,arg", [
    (-1.0, 100.0, "dt_s"), (math.nan, 100.0, "dt_s"), (math.inf, 100.0, "dt_s"),
    (1.0, math.nan, "power_w"), (1.0, -5.0, "power_w"), (1.0, "lots", "power_w"),
])
def test_update_rejects_bad_input(dt, power, arg):
    b = Battery()
    with pytest.raises(ValueError, match=arg):
        b.update(dt, power)
    assert b.consumed_mah == 0.0


@pytest.mark.parametrize("kwargs,arg", [
    ({"capacity_mah": 0}, "capacity_mah"), ({"capacity_mah": math.nan}, "capacity_mah"),
    ({"n_cells": 0}, "n_cells"), ({"n_cells": 4.0}, "n_cells"),
    ({"internal_resistance_ohm": -0.1}, "internal_resistance_ohm"),
    ({"initial_remaining": 1.5}, "initial_remaining"),
])
def test_battery_rejects_bad_construction(kwargs, arg):
    with pytest.raises(ValueError, match=arg):
        Battery(**kwargs)


@pytest.mark.parametrize("kwargs,arg", [
    ({"rotor_speeds_radps": [math.nan] * 4}, "rotor_speeds_radps"),
    ({"rotor_speeds_radps": []}, "rotor_speeds_radps"),
    ({"k_thrust": 0.0}, "k_thrust"), ({"k_thrust": math.nan}, "k_thrust"),
    ({"rotor_radius_m": -1.0}, "rotor_radius_m"),
    ({"figure_of_merit": 1.2}, "figure_of_merit"), ({"figure_of_merit": 0.0}, "figure_of_merit"),
    ({"rho": 0.0}, "rho"), ({"motor_efficiency": 1.5}, "motor_efficiency"),
    ({"avionics_w": -1.0}, "avionics_w"),
])
def test_rotor_power_rejects_bad_input(kwargs, arg):
    args = {"rotor_speeds_radps": [800.0] * 4, "k_thrust": K, **kwargs}
    with pytest.raises(ValueError, match=arg):
        rotor_power_w(**args)
