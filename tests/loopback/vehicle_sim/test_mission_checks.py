"""Mission feasibility on the vehicle process (issue 7): a plan made for another home is
accepted at upload (as PX4), the reason is sent as STATUSTEXT, and the mission does not start."""

from __future__ import annotations

import math

import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import Gcs, vehicle_process

M = mavutil.mavlink
NAN = float("nan")
ZURICH = (47.397742, 8.545594, 488.0)      # the README's --home example (PX4 SITL's home)
OLDENBURG = (53.1467, 8.1811, 10.0)


# ---------------------------------------------------------------------------- loopback
LAT, LON, ALT = ZURICH
DLAT = 1.0 / 111_250.0


def _plan_for(lat, lon):
    rel = M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    dlon = DLAT / math.cos(math.radians(lat))
    return [(rel, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, lat, lon, 10.0),
            (rel, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, lat + 30 * DLAT, lon, 10.0),
            (rel, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, lat + 30 * DLAT, lon + 30 * dlon,
             -32_000.0),
            (rel, M.MAV_CMD_NAV_LAND, 0, 0, 0, NAN, lat, lon, 0.0)]


@pytest.mark.timeout(120)
def test_vehicle_refuses_to_start_a_plan_made_for_another_home():
    with vehicle_process("--home", f"{LAT},{LON},{ALT}", speed=10.0) as (proc, ports):
        gcs = Gcs(ports[0])
        try:
            assert gcs.wait("HEARTBEAT", 20) is not None
            assert gcs.wait("SYS_STATUS", 30, cond=lambda m: m.onboard_control_sensors_health
                            & M.MAV_SYS_STATUS_PREARM_CHECK) is not None
            texts: list[str] = []
            # PX4 stores the upload (ACCEPTED) and says why it cannot be flown
            assert gcs.upload(_plan_for(*OLDENBURG[:2])) == M.MAV_MISSION_ACCEPTED
            # (the first waypoint 660 km from home: a warning only, as PX4 v1.16's MIS_DIST_1WP)
            st = gcs.wait("STATUSTEXT", 10, cond=lambda m: "First waypoint" in m.text)
            assert st is not None and st.severity == M.MAV_SEVERITY_WARNING
            st = gcs.wait("STATUSTEXT", 10, cond=lambda m: "below home" in m.text)
            assert st is not None and st.severity == M.MAV_SEVERITY_CRITICAL
            # it is not started, neither by MISSION_START nor by Mission mode, nor armed in it
            ack = gcs.command(M.MAV_CMD_MISSION_START, 0, 0)
            assert ack is not None and ack.result == M.MAV_RESULT_DENIED
            texts = [m.text for m in gcs.backlog if m.get_type() == "STATUSTEXT"]
            assert any("below home" in t for t in texts), texts
            ack = gcs.command(M.MAV_CMD_DO_SET_MODE, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 4, 4)
            assert ack.result == M.MAV_RESULT_DENIED
            hb = gcs.wait("HEARTBEAT", 5, cond=lambda m: m.get_srcSystem() == 1)
            assert (hb.custom_mode >> 24) & 0xFF != 4, "switched to Mission mode"
            # a plan for this home but 32 km below it: refused too, for that reason alone
            assert gcs.upload(_plan_for(LAT, LON)) == M.MAV_MISSION_ACCEPTED
            ack = gcs.command(M.MAV_CMD_MISSION_START, 0, 3)   # (not a retransmission)
            assert ack.result == M.MAV_RESULT_DENIED
            texts = [m.text for m in gcs.backlog if m.get_type() == "STATUSTEXT"]
            assert any("Waypoint 3 below home" in t for t in texts), texts
            gp = gcs.wait("GLOBAL_POSITION_INT", 5)
            assert abs(gp.relative_alt) < 500, "the vehicle took off"
            hb = gcs.wait("HEARTBEAT", 5, cond=lambda m: m.get_srcSystem() == 1)
            assert not hb.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED
            # a feasible plan is taken: Mission mode accepted, arming in it too
            good = _plan_for(LAT, LON)
            good[2] = good[2][:8] + (10.0,)
            assert gcs.upload(good) == M.MAV_MISSION_ACCEPTED
            ack = gcs.command(M.MAV_CMD_DO_SET_MODE, M.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 4, 4,
                              1)   # (p4, unused: not taken for a retransmission)
            assert ack.result == M.MAV_RESULT_ACCEPTED
            # in Mission mode (disarmed) an infeasible upload makes arming fail, with the reason
            assert gcs.upload(_plan_for(*OLDENBURG[:2])) == M.MAV_MISSION_ACCEPTED
            ack = gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1)
            assert ack.result == M.MAV_RESULT_DENIED
            texts = [m.text for m in gcs.backlog if m.get_type() == "STATUSTEXT"]
            assert any("below home" in t for t in texts), texts
            assert gcs.upload(good) == M.MAV_MISSION_ACCEPTED
            assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1, 1).result \
                == M.MAV_RESULT_ACCEPTED          # (p2 1: not taken for a retransmission)
            assert gcs.wait("GLOBAL_POSITION_INT", 60, cond=lambda m: m.relative_alt > 5000)
        finally:
            gcs.close()
