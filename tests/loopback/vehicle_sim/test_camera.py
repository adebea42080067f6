"""A survey leg with camera and gimbal items, flown by the vehicle process over loopback
(pymavlink ground station, --speed 20): distance triggering every 10 m yields
CAMERA_TRIGGER + CAMERA_IMAGE_CAPTURED with consecutive indices at the vehicle's positions,
10 m apart along the line; the gimbal pitch item shows in GIMBAL_DEVICE_ATTITUDE_STATUS."""

from __future__ import annotations

import math

import pymap3d
import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import Gcs, vehicle_process

M = mavutil.mavlink
NAN = float("nan")
LAT, LON, ALT = 47.397742, 8.545594, 488.0
REL = M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
MIS = M.MAV_FRAME_MISSION
LEG_M = 65.0          # shots at 0, 10, .., 60 m (the last 5 m: none)
SPACING_M = 10.0


def _geo(n: float, e: float) -> tuple[float, float]:
    lat, lon, _ = pymap3d.ned2geodetic(n, e, 0.0, LAT, LON, ALT)
    return lat, lon


def _pitch_deg(q) -> float:
    w, x, y, z = q
    return math.degrees(math.asin(max(-1.0, min(1.0, 2.0 * (w * y - z * x)))))


@pytest.mark.timeout(180)
def test_distance_triggered_survey_leg_and_gimbal_pitch():
    start, end = _geo(0.0, 0.0), _geo(LEG_M, 0.0)
    items = [
        (REL, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, *start, 10.0),
        (MIS, M.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW, -60.0, 0.0, NAN, NAN,
         M.GIMBAL_MANAGER_FLAGS_ROLL_LOCK | M.GIMBAL_MANAGER_FLAGS_PITCH_LOCK, 0, 0),
        (MIS, M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, SPACING_M, 0, 1, 0, 0, 0, 0),
        (REL, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, *end, 10.0),
        (MIS, M.MAV_CMD_DO_SET_CAM_TRIGG_DIST, 0, 0, 0, 0, 0, 0, 0),
        (REL, M.MAV_CMD_NAV_LAND, 0, 0, 0, NAN, *end, 0.0),
    ]
    with vehicle_process("--home", f"{LAT},{LON},{ALT}", speed=20.0) as (proc, ports):
        gcs = Gcs(ports[0])
        try:
            assert gcs.wait("HEARTBEAT", 20) is not None
            assert gcs.wait("SYS_STATUS", 30, cond=lambda m: m.onboard_control_sensors_health
                            & M.MAV_SYS_STATUS_PREARM_CHECK) is not None
            g0 = gcs.wait("GIMBAL_DEVICE_ATTITUDE_STATUS", 10)
            assert g0 is not None and abs(_pitch_deg(g0.q)) < 0.5
            assert gcs.upload(items) == M.MAV_MISSION_ACCEPTED
            assert gcs.command(M.MAV_CMD_MISSION_START, 0, 0).result == M.MAV_RESULT_ACCEPTED
            assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == M.MAV_RESULT_ACCEPTED
            images, triggers, positions, gimbal = [], [], [], []
            seen_armed = False
            for _ in range(200_000):
                m = gcs.wait(["CAMERA_IMAGE_CAPTURED", "CAMERA_TRIGGER", "GLOBAL_POSITION_INT",
                              "GIMBAL_DEVICE_ATTITUDE_STATUS", "HEARTBEAT"], 30)
                assert m is not None, "the vehicle went silent"
                kind = m.get_type()
                if kind == "CAMERA_IMAGE_CAPTURED":
                    images.append(m)
                elif kind == "CAMERA_TRIGGER":
                    triggers.append(m)
                elif kind == "GLOBAL_POSITION_INT":
                    positions.append(m)
                elif kind == "GIMBAL_DEVICE_ATTITUDE_STATUS":
                    gimbal.append(m)
                elif m.get_srcSystem() == 1:
                    armed = bool(m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
                    seen_armed |= armed
                    if seen_armed and not armed:
                        break
            else:
                pytest.fail("the mission did not end with a landing")
            # out of Mission mode (disarmed after the landing) the gimbal centres, as PX4's
            level = gcs.wait("GIMBAL_DEVICE_ATTITUDE_STATUS", 10,
                             cond=lambda m: abs(_pitch_deg(m.q)) < 0.5)
            assert level is not None, "the gimbal did not centre after the mission"
        finally:
            gcs.close()
    # one shot at the start of the leg (p3 = 1), then one every 10 m up to its end
    n_expected = int(LEG_M // SPACING_M) + 1
    assert [im.image_index for im in images] == list(range(n_expected)), \
        [im.image_index for im in images]
    assert [t.seq for t in triggers] == list(range(n_expected))
    assert all(im.get_srcComponent() == 1 and im.capture_result == 1 for im in images)
    ned = [pymap3d.geodetic2ned(im.lat / 1e7, im.lon / 1e7, im.alt / 1e3, LAT, LON, ALT)
           for im in images]
    gaps = [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(ned, ned[1:], strict=False)]
    assert all(abs(g - SPACING_M) < 0.3 for g in gaps), f"spacing {gaps}"
    print(f"shot spacing (m): {[round(g, 3) for g in gaps]}")
    for im, (n, e, d) in zip(images, ned, strict=True):
        assert -1.0 < n < LEG_M + 1.0 and abs(e) < 1.0, f"shot off the line at {n:.1f}/{e:.1f}"
        assert abs(im.relative_alt / 1e3 - 10.0) < 1.0 and abs(-d - im.relative_alt / 1e3) < 0.01
        # the vehicle's own position report nearest in time (10 Hz) is within its travel
        near = min(positions, key=lambda p: abs(p.time_boot_ms - im.time_boot_ms))
        dt_s = abs(near.time_boot_ms - im.time_boot_ms) / 1e3
        pn, pe, _ = pymap3d.geodetic2ned(near.lat / 1e7, near.lon / 1e7, near.alt / 1e3,
                                         LAT, LON, ALT)
        assert dt_s <= 0.15 and math.hypot(pn - n, pe - e) <= 6.0 * dt_s + 0.2, \
            f"shot {im.image_index} at {n:.2f}/{e:.2f}, vehicle at {pn:.2f}/{pe:.2f}"
        nq = math.sqrt(sum(v * v for v in im.q))
        assert abs(nq - 1.0) < 1e-3
    assert triggers[0].time_usec // 1000 == images[0].time_boot_ms
    # the gimbal pitch item: -60 deg reported while the leg is flown
    pitched = [g for g in gimbal if abs(_pitch_deg(g.q) + 60.0) < 0.5]
    assert pitched, f"pitch never -60: {[round(_pitch_deg(g.q), 1) for g in gimbal][-5:]}"
    assert pitched[0].time_boot_ms <= images[1].time_boot_ms
    assert pitched[0].flags & M.GIMBAL_DEVICE_FLAGS_PITCH_LOCK
    assert pitched[0].gimbal_device_id == 1
