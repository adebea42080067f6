"""Flights of the vehicle process over loopback (pymavlink ground station): a fixed-wing-style
mission, offboard control and its failsafe, orbit, RTL. Run at --speed 20; every bound is a
physical one (metres, degrees) checked on the vehicle's own messages."""

import math
import struct
import time

import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import Gcs, vehicle_process

M = mavutil.mavlink
NAN = float("nan")
LAT, LON, ALT = 53.1467, 8.1811, 10.0
REL = M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
DLAT = 1.0 / 111_250.0          # about 1 m of latitude
DLON = DLAT / math.cos(math.radians(LAT))


def armable(gcs):
    assert gcs.wait("SYS_STATUS", 30, cond=lambda m: m.onboard_control_sensors_health
                    & M.MAV_SYS_STATUS_PREARM_CHECK) is not None


def take_off(gcs, alt_m, reached_mm):
    """Arm, take off to ``alt_m`` above home and wait until it is above ``reached_mm``."""
    armable(gcs)
    assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == M.MAV_RESULT_ACCEPTED
    assert gcs.command(M.MAV_CMD_NAV_TAKEOFF, NAN, NAN, NAN, NAN, NAN, NAN, ALT + alt_m).result \
        == 0
    assert gcs.wait("GLOBAL_POSITION_INT", 60,
                    cond=lambda m: m.relative_alt > reached_mm) is not None


def upload(gcs, items):
    """items: (frame, command, p1..p4, north m, east m, alt) around home; the MISSION_ACK."""
    return gcs.upload([(fr, cmd, p1, p2, p3, p4, LAT + n * DLAT, LON + e * DLON, alt)
                       if fr != M.MAV_FRAME_MISSION else (fr, cmd, p1, p2, p3, p4, 0, 0, alt)
                       for fr, cmd, p1, p2, p3, p4, n, e, alt in items])


def fly_until_disarmed(gcs, timeout_s, on_msg=None):
    deadline = time.monotonic() + timeout_s
    seen_armed = False
    while time.monotonic() < deadline:
        m = gcs.conn.recv_match(blocking=True, timeout=0.2)
        if m is None:
            continue
        if on_msg:
            on_msg(m)
        if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1:
            armed = bool(m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED)
            seen_armed |= armed
            if seen_armed and not armed:
                return True
    return False


@pytest.fixture
def vehicle():
    with vehicle_process("--home", f"{LAT},{LON},{ALT}", speed=20.0) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None
        yield proc, gcs
        gcs.close()


def test_fixed_wing_style_mission_with_corner_and_geocentric_loiter(vehicle):
    proc, gcs = vehicle
    items = [
        (REL, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, 0, 0, 10.0),
        (REL, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 8.0, NAN, 60, 0, 15.0),     # fly-through, r 8 m
        (REL, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, 60, 50, 15.0),
        (REL, M.MAV_CMD_DO_SET_ROI_LOCATION, 0, 0, 0, 0, 30, 50, 0.0),
        (REL, M.MAV_CMD_NAV_LOITER_TURNS, 1, 0, 15.0, 0, 30, 50, 15.0),  # geocentric circle
        (M.MAV_FRAME_MISSION, M.MAV_CMD_DO_SET_ROI_NONE, 0, 0, 0, 0, 0, 0, 0),
        (REL, M.MAV_CMD_NAV_LAND, 0, 0, 0, NAN, 0, 0, 0.0),
    ]
    assert upload(gcs, items) == M.MAV_MISSION_ACCEPTED
    armable(gcs)
    assert gcs.command(M.MAV_CMD_DO_SET_MODE, 1, 4, 4).result == M.MAV_RESULT_ACCEPTED
    assert gcs.command(M.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == M.MAV_RESULT_ACCEPTED
    reached, states, track = set(), [], []
    heading_err = []

    def watch(m):
        t = m.get_type()
        if t == "MISSION_ITEM_REACHED":
            reached.add(m.seq)
        elif t == "MISSION_CURRENT":
            states.append(m.mission_state)
        elif t == "GLOBAL_POSITION_INT":
            n = (m.lat / 1e7 - LAT) / DLAT
            e = (m.lon / 1e7 - LON) / DLON
            track.append((n, e, m.relative_alt / 1000.0, m.hdg / 100.0))

    assert fly_until_disarmed(gcs, 120, watch), "mission did not end landed and disarmed"
    assert reached >= {0, 1, 2, 4, 6}
    assert 5 in states                                  # MISSION_STATE_COMPLETE
    n, e, alt, _ = track[-1]
    assert math.hypot(n, e) < 2.0 and alt < 0.5        # landed at home
    # the corner at waypoint 1 was flown through: the track never came within 2 m of it
    assert min(math.hypot(tn - 60, te) for tn, te, _, _ in track) > 2.0
    # while circling the ROI at 15 m, the nose pointed at it
    for tn, te, talt, hdg in track:
        r = math.hypot(tn - 30, te - 50)
        if abs(r - 15.0) < 1.0 and talt > 14:
            want = math.degrees(math.atan2(50 - te, 30 - tn)) % 360
            heading_err.append(abs((hdg - want + 180) % 360 - 180))
    assert len(heading_err) > 20
    assert sum(heading_err) / len(heading_err) < 10.0


def set_int_param(gcs, name: str, value: int) -> None:
    """PARAM_SET of an INT32 (bytewise in the float, as PX4) and wait for its echo."""
    wire = struct.unpack("<f", struct.pack("<i", value))[0]
    gcs.mav.param_set_send(1, 1, name.encode(), wire, M.MAV_PARAM_TYPE_INT32)
    echo = gcs.wait("PARAM_VALUE", 5, cond=lambda m: m.param_id == name)
    assert echo is not None and struct.unpack("<i", struct.pack("<f", echo.param_value))[0] \
        == value


def test_offboard_goto_then_setpoint_loss_lands(vehicle):
    proc, gcs = vehicle
    # PX4's COM_OBL_RC_ACT 4: land at once when the setpoints stop (the hold fallback and
    # its QT_OBL_LAND_T landing: test_fault_injection.py)
    set_int_param(gcs, "COM_OBL_RC_ACT", 4)
    take_off(gcs, 5.0, 4600)

    def stream(target, seconds):
        end = time.monotonic() + seconds
        best = 1e9
        while time.monotonic() < end:
            gcs.mav.set_position_target_local_ned_send(0, 1, 1, M.MAV_FRAME_LOCAL_NED, 0x09F8,
                                                       *target, 0, 0, 0, 0, 0, 0, 0.0, 0.0)
            m = gcs.wait("LOCAL_POSITION_NED", 0.05)
            if m is not None:
                best = math.dist((m.x, m.y, m.z), target)
                if best < 0.3:
                    return best
        return best

    stream((0.0, 0.0, -5.0), 0.3)
    assert gcs.command(M.MAV_CMD_DO_SET_MODE, 1, 6, 0).result == M.MAV_RESULT_ACCEPTED
    for target in ((10.0, 0.0, -6.0), (10.0, 10.0, -8.0)):
        assert stream(target, 8.0) < 0.3, f"offboard goto {target} not reached"
    # stop streaming: land after COM_OF_LOSS_T, then disarm on the ground
    seen: list = []
    hb = gcs.wait("HEARTBEAT", 10, cond=lambda m: m.custom_mode == (4 << 16) | (6 << 24),
                  keep=seen)
    assert hb is not None, "no failsafe land after the setpoints stopped"
    assert any(m.get_type() == "STATUSTEXT" and "setpoints lost, landing" in m.text
               for m in seen) or gcs.wait("STATUSTEXT", 5, cond=lambda m: "lost" in m.text)
    assert fly_until_disarmed(gcs, 60)


def test_orbit_and_rtl_land_near_home(vehicle):
    proc, gcs = vehicle
    take_off(gcs, 10.0, 9500)
    centre = (LAT + 30 * DLAT, LON)
    ack = gcs.command(M.MAV_CMD_DO_ORBIT, 12.0, 3.0, 0, NAN, centre[0], centre[1], ALT + 10)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    hb = gcs.wait("HEARTBEAT", 5, cond=lambda m: m.custom_mode == (3 << 16) | (1 << 24))
    assert hb is not None, "not in POSCTL/ORBIT"
    on_circle = []
    deadline = time.monotonic() + 6
    while time.monotonic() < deadline:
        m = gcs.wait("GLOBAL_POSITION_INT", 1)
        n = (m.lat / 1e7 - LAT) / DLAT
        e = (m.lon / 1e7 - LON) / DLON
        r = math.hypot(n - 30, e)
        if abs(r - 12) < 1.0:
            want = math.degrees(math.atan2(-e, 30 - n)) % 360
            on_circle.append(abs((m.hdg / 100 - want + 180) % 360 - 180))
    assert len(on_circle) > 5 and max(on_circle) < 10
    # home is where this flight armed: the test before ended with a landing in place, not at
    # the simulation's origin (LAT, LON)
    home = gcs.wait("HOME_POSITION", 10)
    assert home is not None
    assert gcs.command(M.MAV_CMD_NAV_RETURN_TO_LAUNCH).result == M.MAV_RESULT_ACCEPTED
    last = {}
    assert fly_until_disarmed(gcs, 120, lambda m: last.update({m.get_type(): m}))
    g = last["GLOBAL_POSITION_INT"]
    dist = math.hypot((g.lat - home.latitude) / 1e7 / DLAT,
                      (g.lon - home.longitude) / 1e7 / DLON)
    assert dist < 2.0, dist


def test_offboard_velocity_body_velocity_and_attitude_setpoints(vehicle):
    proc, gcs = vehicle
    take_off(gcs, 6.0, 5600)

    def stream(sim_seconds, send):
        """Send a setpoint every 50 ms of simulated time for ``sim_seconds``; last LPN."""
        start = gcs.wait("LOCAL_POSITION_NED", 2)
        last = start
        while last.time_boot_ms - start.time_boot_ms < sim_seconds * 1000:
            send()
            m = gcs.wait("LOCAL_POSITION_NED", 0.1)
            last = m or last
        return start, last

    def vel_ned():
        gcs.mav.set_position_target_local_ned_send(0, 1, 1, M.MAV_FRAME_LOCAL_NED, 0x09C7, 0, 0,
                                                   0, 2.0, 0, 0, 0, 0, 0, 0, 0)

    stream(0.3, vel_ned)
    assert gcs.command(M.MAV_CMD_DO_SET_MODE, 1, 6, 0).result == M.MAV_RESULT_ACCEPTED
    stream(3.0, vel_ned)                         # settle on 2 m/s north
    a, b = stream(4.0, vel_ned)
    assert (b.x - a.x) / ((b.time_boot_ms - a.time_boot_ms) / 1000) == pytest.approx(2.0,
                                                                                    abs=0.3)
    assert abs(b.vy) < 0.3 and abs(b.z + 6) < 0.5

    def body_vel():                              # 1.5 m/s forward while turning at 0.3 rad/s
        gcs.mav.set_position_target_local_ned_send(0, 1, 1, M.MAV_FRAME_BODY_NED, 0x05C7, 0, 0,
                                                   0, 1.5, 0, 0, 0, 0, 0, 0, 0.3)

    att0 = gcs.wait("ATTITUDE", 2)
    stream(3.0, body_vel)
    att1 = gcs.wait("ATTITUDE", 2)
    turned = (att1.yaw - att0.yaw + math.pi) % (2 * math.pi) - math.pi
    assert turned > 0.5

    def attitude():                              # 5 degrees nose down, hover thrust
        q = [math.cos(math.radians(-2.5)), 0.0, math.sin(math.radians(-2.5)), 0.0]
        gcs.mav.set_attitude_target_send(0, 1, 1, 0b00000111, q, 0, 0, 0, 0.52)

    a, b = stream(2.0, attitude)
    pitch = gcs.wait("ATTITUDE", 2).pitch
    assert math.degrees(pitch) == pytest.approx(-5.0, abs=1.5)
    speed_gain = math.hypot(b.vx, b.vy) - math.hypot(a.vx, a.vy)
    assert speed_gain > 0.5                      # it accelerates along its nose
    # a NaN in a used field is refused and does not reach the vehicle
    gcs.mav.set_position_target_local_ned_send(0, 1, 1, M.MAV_FRAME_LOCAL_NED, 0x09C7, 0, 0, 0,
                                               NAN, 0, 0, 0, 0, 0, 0, 0)
    assert gcs.wait("STATUSTEXT", 5, cond=lambda m: "NaN" in m.text) is not None


def test_offboard_body_rate_setpoints_turn_the_vehicle(vehicle):
    proc, gcs = vehicle
    take_off(gcs, 6.0, 5600)

    def rates():            # attitude ignored (bit 7): yaw at 0.5 rad/s, hover thrust
        gcs.mav.set_attitude_target_send(0, 1, 1, 1 << 7, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.5,
                                         0.51)

    for _ in range(5):
        rates()
        gcs.wait("ATTITUDE", 0.05)
    assert gcs.command(M.MAV_CMD_DO_SET_MODE, 1, 6, 0).result == M.MAV_RESULT_ACCEPTED
    a0 = gcs.wait("ATTITUDE", 2)
    a1 = a0
    while a1.time_boot_ms - a0.time_boot_ms < 3000:
        rates()
        a1 = gcs.wait("ATTITUDE", 0.1) or a1
    turned = (a1.yaw - a0.yaw) % (2 * math.pi)
    assert turned == pytest.approx(1.5, abs=0.4)       # 0.5 rad/s for 3 s
    assert abs(a1.roll) < 0.1 and abs(a1.pitch) < 0.1
