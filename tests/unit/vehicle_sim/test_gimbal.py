"""The simulated gimbal (``vehicle_sim.payload.gimbal``) under gimbal protocol v2 inputs:
rates, attitudes, a ROI and DO_GIMBAL_MANAGER_CONFIGURE's control rules."""

import math

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink

from vehicle_sim.payload.gimbal import Gimbal

M = mavlink
NAN = float("nan")
PITCHYAW = M.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW
CONFIGURE = M.MAV_CMD_DO_GIMBAL_MANAGER_CONFIGURE


def run(g: Gimbal, seconds: float, yaw: float = 0.0, pos=(0.0, 0.0, -10.0), t0: float = 0.0):
    for k in range(int(seconds / 0.02) + 1):
        g.update(t0 + k * 0.02, yaw, np.array(pos))
    return t0 + seconds


def test_pitchyaw_rates_with_nan_angles_move_at_that_rate_until_the_next_command():
    g = Gimbal()
    run(g, 0.1)
    g.command(PITCHYAW, (NAN, NAN, 5.0, -10.0, 0, NAN, 1), 0.1)   # deg/s
    t = run(g, 4.0, t0=0.1)
    assert math.degrees(g.pitch_rad) == pytest.approx(20.0, abs=0.5)
    assert math.degrees(g.yaw_rad) == pytest.approx(-40.0, abs=0.5)
    g.command(PITCHYAW, (0.0, 0.0, NAN, NAN, 0, NAN, 1), t)
    run(g, 2.0, t0=t)
    assert abs(g.pitch_rad) < 1e-9 and abs(g.yaw_rad) < 1e-9


def test_manager_set_attitude_angles_and_rates():
    g = Gimbal()
    q = (math.cos(math.radians(-45) / 2), 0.0, math.sin(math.radians(-45) / 2), 0.0)
    g.set_attitude(0, q, None, None)
    t = run(g, 2.0)
    assert math.degrees(g.pitch_rad) == pytest.approx(-45.0, abs=1e-6)
    g.set_attitude(0, None, math.radians(10.0), None)
    run(g, 2.0, t0=t)
    assert math.degrees(g.pitch_rad) == pytest.approx(-25.0, abs=0.5)


def test_roi_points_the_gimbal_at_the_location():
    g = Gimbal()
    g.set_roi(np.array([30.0, 30.0, 0.0]))      # ground, 42 m away, vehicle 10 m up
    run(g, 3.0, yaw=math.radians(90.0))
    assert math.degrees(g.pitch_rad) == pytest.approx(-math.degrees(math.atan2(10, 42.43)),
                                                      abs=0.1)
    assert math.degrees(g.yaw_rad) == pytest.approx(45.0 - 90.0, abs=0.1)   # vehicle frame
    g.set_roi(None)
    g.command(PITCHYAW, (0.0, NAN, NAN, NAN, 0, NAN, 1), 3.0)
    run(g, 2.0, t0=3.0)
    assert abs(g.pitch_rad) < 1e-9


def test_configure_sets_leaves_and_releases_control():
    g = Gimbal()
    g.command(CONFIGURE, (245, 190, 245, 190, 0, 0, 1), 0.0)
    assert g.primary_control == (245, 190) and g.secondary_control == (245, 190)
    g.command(CONFIGURE, (-1, -1, -3, -3, 0, 0, 1), 0.0)
    assert g.primary_control == (245, 190) and g.secondary_control == (0, 0)
    g.command(CONFIGURE, (-3, -3, -3, -3, 0, 0, 1), 0.0)
    assert g.primary_control == (0, 0)
