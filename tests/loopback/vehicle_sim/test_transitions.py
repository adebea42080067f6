"""A mode switch at speed over loopback (issue 7): RTL commanded on an orbit at 5 m/s.

Before the fix RTL set S_d to the switch point with zero velocity: the vehicle overshot it
by about 3 m and swung back (|S_d - position| 2.8 m with ideal sensing, 2.75-3.1 m with the
estimator in the loop). Now RTL first brakes from the current S_d state. Checked on the
vehicle's own messages: POSITION_TARGET_LOCAL_NED (S_d) against LOCAL_POSITION_NED, paired
by their time stamps; along-track position relative to the switch point from
LOCAL_POSITION_NED. Flown at --speed 20.

With the estimator in the loop ("full") the vehicle already tracks the orbit itself only to
about 0.6 m (estimated attitude and velocity err during sustained acceleration), so there the
bound is that tracking error plus 0.8 m, and 1 m of fall-back; with ideal sensing the
issue's bounds hold as they are (0.5 m, no swing back).
"""

import math

import numpy as np
import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import Gcs, vehicle_process

M = mavutil.mavlink
NAN = float("nan")
ALT = 10.0
HOME = (53.1467, 8.1811, 10.0)  # the vehicle's start (lat deg, lon deg, alt m AMSL)
DLAT = 1.0 / 111_250.0          # about 1 m of latitude


def _pairs(gcs, sim_s):
    """(t s, S_d NED, position NED, velocity NED) for ``sim_s`` of simulated time."""
    out, pos, target = [], {}, {}
    t_end = None
    while True:
        m = gcs.wait(["LOCAL_POSITION_NED", "POSITION_TARGET_LOCAL_NED"], 5)
        assert m is not None, "telemetry stopped"
        t = m.time_boot_ms
        if m.get_type() == "LOCAL_POSITION_NED":
            pos[t] = (np.array([m.x, m.y, m.z]), np.array([m.vx, m.vy, m.vz]))
        else:
            target[t] = np.array([m.x, m.y, m.z])
        if t in pos and t in target:
            out.append((t / 1000.0, target.pop(t), *pos.pop(t)))
        t_end = t_end if t_end is not None else t + sim_s * 1000.0
        if t >= t_end:
            return out


@pytest.mark.parametrize("sensing,err_margin_m,fall_max_m", [("ideal", 0.0, 0.2),
                                                              ("full", 0.8, 1.0)])
def test_rtl_from_an_orbit_at_5mps_brakes_without_swing_back(sensing, err_margin_m,
                                                              fall_max_m):
    with vehicle_process("--sensing", sensing, "--home", ",".join(map(str, HOME)),
                         speed=20.0) as (proc, ports):
        gcs = Gcs(ports[0])
        try:
            assert gcs.wait("HEARTBEAT", 20) is not None
            assert gcs.wait("SYS_STATUS", 30, cond=lambda m: m.onboard_control_sensors_health
                            & M.MAV_SYS_STATUS_PREARM_CHECK) is not None
            assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == \
                M.MAV_RESULT_ACCEPTED
            lat0, lon0, alt0 = HOME
            assert gcs.command(M.MAV_CMD_NAV_TAKEOFF, NAN, NAN, NAN, NAN, NAN, NAN,
                               alt0 + ALT).result == M.MAV_RESULT_ACCEPTED
            assert gcs.wait("GLOBAL_POSITION_INT", 60,
                            cond=lambda m: m.relative_alt > 9500) is not None
            _pairs(gcs, 3.0)                                  # settle after the climb
            ack = gcs.command(M.MAV_CMD_DO_ORBIT, 15.0, 5.0, 0, NAN, lat0 + 15 * DLAT, lon0,
                              alt0 + ALT)
            assert ack.result == M.MAV_RESULT_ACCEPTED
            _pairs(gcs, 10.0)                                 # onto the circle, up to speed
            steady = _pairs(gcs, 4.0)
            # at speed on the orbit: the estimated speed's mean, and its dips (with the
            # estimator in the loop and PX4's attitude gains they reach about 4.55 m/s)
            speeds = [math.hypot(v[0], v[1]) for _, _, _, v in steady]
            assert np.mean(speeds) > 4.8 and min(speeds) > 4.5, \
                f"not at 5 m/s on the orbit: mean {np.mean(speeds):.2f}, min {min(speeds):.2f}"
            tracking = max(float(np.linalg.norm(sd - p)) for _, sd, p, _ in steady)
            _, _, p0, v0 = steady[-1]
            u = np.array([v0[0], v0[1], 0.0]) / math.hypot(v0[0], v0[1])
            assert gcs.command(M.MAV_CMD_NAV_RETURN_TO_LAUNCH).result == M.MAV_RESULT_ACCEPTED
            rows = _pairs(gcs, 10.0)        # brake (about 3 s), then the climb to 30 m
            err = max(float(np.linalg.norm(sd - p)) for _, sd, p, _ in rows)
            along = np.array([float(np.dot(p - p0, u)) for _, _, p, _ in rows])
            fall = float(np.max(np.maximum.accumulate(along) - along))
            print(f"[{sensing}] orbit tracking {tracking:.2f} m, through RTL "
                  f"|S_d - position| {err:.2f} m, fall-back {fall:.2f} m")
            assert err < max(0.5, tracking + err_margin_m), \
                f"|S_d - position| reached {err:.2f} m (orbit tracking {tracking:.2f} m)"
            assert fall < fall_max_m, f"swung back by {fall:.2f} m"
        finally:
            gcs.close()
