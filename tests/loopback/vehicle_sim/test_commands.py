"""Commands over loopback (pymavlink ground station): every fresh command runs, a resend
(``confirmation`` > 0) of an accepted one runs once, DO_SET_HOME, COMMAND_INT frames, and
arming the moment MAVSDK's health rule says ready (20 fresh starts). The pure decoding is in
``tests/unit/vehicle_sim/test_commands.py``."""

import math
import struct
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pymap3d
import pytest
from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import Gcs, vehicle_process
from vehicle_sim.mavlink.commands import (  # noqa: E402
    MAV_RESULT_UNSUPPORTED_MAV_FRAME,
)

M = mavutil.mavlink
NAN = float("nan")
ARM = M.MAV_CMD_COMPONENT_ARM_DISARM


def command(gcs: Gcs, cmd: int, *params: float, confirmation: int = 0, timeout_s: float = 5.0):
    p = list(params) + [0.0] * (7 - len(params))
    gcs.mav.command_long_send(1, 1, cmd, confirmation, *p)
    gcs.backlog = []
    return gcs.wait("COMMAND_ACK", timeout_s, cond=lambda m: m.command == cmd,
                    keep=gcs.backlog)


def command_int(gcs: Gcs, cmd: int, frame: int, p1_4=(0, 0, 0, 0), x=0, y=0, z=0.0):
    gcs.mav.command_int_send(1, 1, frame, cmd, 0, 0, *p1_4, x, y, z)
    gcs.backlog = []
    return gcs.wait("COMMAND_ACK", 5.0, cond=lambda m: m.command == cmd, keep=gcs.backlog)


def wait_ready(gcs: Gcs):
    """HOME_POSITION once the vehicle is armable (PREARM_CHECK healthy)."""
    assert gcs.wait("SYS_STATUS", 30, cond=lambda m: m.onboard_control_sensors_health
                    & M.MAV_SYS_STATUS_PREARM_CHECK) is not None, "never armable"
    home = gcs.wait("HOME_POSITION", 10)
    assert home is not None, "no HOME_POSITION"
    return home


def armed_heartbeat(gcs: Gcs, armed: bool, timeout_s: float = 3.0):
    return gcs.wait("HEARTBEAT", timeout_s, cond=lambda m: m.get_srcSystem() == 1 and bool(
        m.base_mode & M.MAV_MODE_FLAG_SAFETY_ARMED) == armed)


def set_param(gcs: Gcs, name: str, value: float, int32: bool = False) -> None:
    """PARAM_SET; an INT32 travels bit for bit in the float field (PX4's encoding)."""
    wire = struct.unpack("<f", struct.pack("<i", int(value)))[0] if int32 else float(value)
    gcs.mav.param_set_send(1, 1, name.encode(), wire, M.MAV_PARAM_TYPE_INT32 if int32
                           else M.MAV_PARAM_TYPE_REAL32)
    assert gcs.wait("PARAM_VALUE", 5, cond=lambda m: m.param_id == name) is not None


# ------------------------------------------------------------------ loopback
def test_arm_disarm_alternating_follows_every_command(vehicle):
    _, gcs = vehicle
    wait_ready(gcs)
    set_param(gcs, "COM_DISARM_PRFLT", 0.0)       # no auto-disarm between the commands
    for i in range(10):
        want = i % 2 == 0
        t0 = time.monotonic()
        ack = command(gcs, ARM, 1.0 if want else 0.0)
        assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED, (i, ack)
        assert armed_heartbeat(gcs, want) is not None, f"command {i}: armed != {want}"
        # 1 s apart (wall clock), reading meanwhile (a full socket buffer would drop ACKs)
        gcs.wait("NO_SUCH_MESSAGE", max(0.0, 1.0 - (time.monotonic() - t0)))
    # PX4: a repeated ARM while armed is simply ACCEPTED again
    assert command(gcs, ARM, 1.0).result == M.MAV_RESULT_ACCEPTED
    assert command(gcs, ARM, 1.0).result == M.MAV_RESULT_ACCEPTED
    assert armed_heartbeat(gcs, True) is not None
    assert command(gcs, ARM, 0.0).result == M.MAV_RESULT_ACCEPTED


def test_refused_mode_is_accepted_once_the_cause_is_gone(vehicle):
    _, gcs = vehicle
    home = wait_ready(gcs)
    ack = command(gcs, M.MAV_CMD_DO_SET_MODE, 1, 4, 4)            # MISSION, none stored
    assert ack.result == M.MAV_RESULT_TEMPORARILY_REJECTED
    lat, lon = home.latitude / 1e7, home.longitude / 1e7
    rel = M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    assert gcs.upload([(rel, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, lat, lon, 5.0),
                        (rel, M.MAV_CMD_NAV_WAYPOINT, 0, 0, 0, NAN, lat + 1e-4, lon, 5.0)]) == 0
    ack = command(gcs, M.MAV_CMD_DO_SET_MODE, 1, 4, 4)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    hb = gcs.wait("HEARTBEAT", 3, cond=lambda m: m.custom_mode == (4 << 16) | (4 << 24))
    assert hb is not None, "HEARTBEAT does not show AUTO.MISSION"
    # a refused command resent with confirmation 1 is evaluated again (here: still refused,
    # OFFBOARD without setpoints), never answered from a cache
    assert command(gcs, M.MAV_CMD_DO_SET_MODE, 1, 6, 0).result == \
        M.MAV_RESULT_TEMPORARILY_REJECTED
    assert command(gcs, M.MAV_CMD_DO_SET_MODE, 1, 6, 0, confirmation=1).result == \
        M.MAV_RESULT_TEMPORARILY_REJECTED


def test_a_resend_of_an_accepted_command_runs_once(vehicle):
    _, gcs = vehicle
    wait_ready(gcs)
    assert command(gcs, ARM, 1.0).result == M.MAV_RESULT_ACCEPTED
    texts = []
    gcs.mav.command_long_send(1, 1, M.MAV_CMD_NAV_TAKEOFF, 0, NAN, NAN, NAN, NAN, NAN, NAN,
                              NAN)
    acks = []
    for conf in (1, 2):          # as if both ACKs were lost: MAVSDK resends, confirmation + 1
        gcs.mav.command_long_send(1, 1, M.MAV_CMD_NAV_TAKEOFF, conf, NAN, NAN, NAN, NAN, NAN,
                                  NAN, NAN)
    deadline = time.monotonic() + 4.0
    while time.monotonic() < deadline:
        m = gcs.wait(["COMMAND_ACK", "STATUSTEXT"], 0.5)
        if m is None:
            continue
        if m.get_type() == "COMMAND_ACK" and m.command == M.MAV_CMD_NAV_TAKEOFF:
            acks.append(m.result)
        elif m.get_type() == "STATUSTEXT" and m.text.startswith("Takeoff to"):
            texts.append(m.text)
    assert acks == [M.MAV_RESULT_ACCEPTED] * 3
    assert len(texts) == 1, f"takeoff executed {len(texts)} times: {texts}"


def test_a_duplicated_datagram_runs_once_and_gets_the_same_ack_frame(vehicle):
    """A network duplicate (the very same frame twice) is a repeat: one camera shot, and the
    same ACK frame twice; resends out of order (confirmation 3, then 2) do not run either and
    get that frame too; a fresh command with the same params (a new frame) runs again."""
    _, gcs = vehicle
    shot = gcs.mav.command_long_encode(1, 1, M.MAV_CMD_DO_DIGICAM_CONTROL, 0, 0, 0, 0, 0, 1,
                                       41, 0)
    frame = shot.pack(gcs.mav)
    gcs.mav.seq = (gcs.mav.seq + 1) % 256
    vehicle_addr = next(iter(gcs.conn.clients))
    acks, images = [], []

    def collect(seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            m = gcs.wait(["COMMAND_ACK", "CAMERA_IMAGE_CAPTURED"], 0.3)
            if m is None:
                continue
            if m.get_type() == "COMMAND_ACK" and m.command == M.MAV_CMD_DO_DIGICAM_CONTROL:
                acks.append(bytes(m.get_msgbuf()))
            elif m.get_type() == "CAMERA_IMAGE_CAPTURED":
                images.append(m.image_index)

    gcs.conn.port.sendto(frame, vehicle_addr)
    gcs.conn.port.sendto(frame, vehicle_addr)
    collect(1.5)
    assert len(images) == 1 and len(acks) == 2 and acks[0] == acks[1]
    for conf in (3, 2):
        gcs.mav.command_long_send(1, 1, M.MAV_CMD_DO_DIGICAM_CONTROL, conf, 0, 0, 0, 0, 1, 41,
                                  0)
    collect(1.5)
    assert len(images) == 1 and len(acks) == 4
    assert len(set(acks)) == 1         # every repeat gets the command's own ACK frame again
    gcs.mav.command_long_send(1, 1, M.MAV_CMD_DO_DIGICAM_CONTROL, 0, 0, 0, 0, 0, 1, 41, 0)
    collect(1.5)
    assert len(images) == 2 and images[1] == images[0] + 1


def test_a_new_ground_station_process_with_the_same_sequence_numbers_is_obeyed(vehicle):
    """One `gcs fly` after another: the new process numbers its frames from 0 again, so its
    command may carry the very bytes (sequence number included) of the last process's, answered
    a moment ago. Frames of the new process came in between: it is a new command and runs (it
    used to be taken for a duplicated datagram: ACKed, not run, and the vehicle never armed)."""
    _, gcs = vehicle
    vehicle_addr = next(iter(gcs.conn.clients))
    images = []

    def shot_from_a_process_at(seq0: int) -> None:
        gcs.mav.seq = seq0
        for _ in range(5):                   # its heartbeats, its params, its upload ...
            gcs.heartbeat()
        frame = gcs.mav.command_long_encode(1, 1, M.MAV_CMD_DO_DIGICAM_CONTROL, 0, 0, 0, 0, 0,
                                            1, 42, 0).pack(gcs.mav)
        gcs.mav.seq = (gcs.mav.seq + 1) % 256
        gcs.conn.port.sendto(frame, vehicle_addr)
        ack = gcs.wait("COMMAND_ACK", 5, cond=lambda m: m.command
                       == M.MAV_CMD_DO_DIGICAM_CONTROL)
        assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
        m = gcs.wait("CAMERA_IMAGE_CAPTURED", 1.5)
        if m is not None:
            images.append(m.image_index)
        for _ in range(3):                   # and its heartbeats in flight, until it exits
            gcs.heartbeat()

    shot_from_a_process_at(0)
    shot_from_a_process_at(0)                # a second process, well within 5 s
    assert len(images) == 2 and images[1] == images[0] + 1, images


def test_do_set_home_moves_home_not_the_vehicle_and_rtl_goes_there(vehicle):
    _, gcs = vehicle
    home = wait_ready(gcs)
    lat0, lon0, alt0 = home.latitude / 1e7, home.longitude / 1e7, home.altitude / 1000
    assert command(gcs, M.MAV_CMD_DO_SET_HOME, 0, 0, 0, NAN, NAN, NAN, alt0).result == \
        M.MAV_RESULT_DENIED                                    # lat/lon missing
    lp0 = gcs.wait("LOCAL_POSITION_NED", 5)
    lat1, lon1, _ = pymap3d.ned2geodetic(20.0, -10.0, 0.0, lat0, lon0, alt0)
    # COMMAND_INT: a float32 COMMAND_LONG param holds latitude only to about 0.4 m
    ack = command_int(gcs, M.MAV_CMD_DO_SET_HOME, M.MAV_FRAME_GLOBAL_INT, (0, 0, 0, NAN),
                      int(round(lat1 * 1e7)), int(round(lon1 * 1e7)), alt0)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    h = gcs.wait("HOME_POSITION", 3, cond=lambda m: abs(m.latitude / 1e7 - lat1) < 1e-6,
                 backlog=True)
    assert h is not None, "HOME_POSITION does not follow DO_SET_HOME"
    assert (h.x - home.x, h.y - home.y) == pytest.approx((20.0, -10.0), abs=0.05)
    lp = gcs.wait("LOCAL_POSITION_NED", 5)
    assert math.dist((lp.x, lp.y), (lp0.x, lp0.y)) < 0.5, "the vehicle's position jumped"
    # the manual home sticks at arming; RTL flies to it and lands there
    assert command(gcs, ARM, 1.0).result == M.MAV_RESULT_ACCEPTED
    assert command(gcs, M.MAV_CMD_NAV_TAKEOFF, NAN, NAN, NAN, NAN, NAN, NAN,
                   alt0 + 6.0).result == M.MAV_RESULT_ACCEPTED
    assert gcs.wait("GLOBAL_POSITION_INT", 60, cond=lambda m: m.relative_alt > 5000)
    h = gcs.wait("HOME_POSITION", 5)
    assert abs(h.latitude / 1e7 - lat1) < 1e-6, "arming replaced the manual home"
    assert command(gcs, M.MAV_CMD_NAV_RETURN_TO_LAUNCH).result == M.MAV_RESULT_ACCEPTED
    assert armed_heartbeat(gcs, False, 120) is not None, "RTL did not land and disarm"
    g = gcs.wait("GLOBAL_POSITION_INT", 5)
    n, e, _ = pymap3d.geodetic2ned(g.lat / 1e7, g.lon / 1e7, alt0, lat1, lon1, alt0)
    assert math.hypot(n, e) < 2.0, f"landed {math.hypot(n, e):.1f} m from the new home"
    # use-current-position: home comes back to where the vehicle stands
    assert command(gcs, M.MAV_CMD_DO_SET_HOME, 1).result == M.MAV_RESULT_ACCEPTED
    h = gcs.wait("HOME_POSITION", 3, backlog=True)
    lp = gcs.wait("LOCAL_POSITION_NED", 5)
    assert math.dist((h.x, h.y), (lp.x, lp.y)) < 0.5


def test_command_int_frame_is_ignored_z_is_amsl_and_strict_refuses_as_px4_main(vehicle):
    """As PX4 v1.14-v1.16, a COMMAND_INT's frame is ignored and z is AMSL: MAVSDK sends
    frame 3 (GLOBAL_RELATIVE_ALT) with an AMSL altitude. QT_CMDINT_STRICT = 1 refuses all but
    GLOBAL_INT with COMMAND_UNSUPPORTED_MAV_FRAME, as PX4 main."""
    _, gcs = vehicle
    home = wait_ready(gcs)
    assert command(gcs, ARM, 1.0).result == M.MAV_RESULT_ACCEPTED
    alt0 = home.altitude / 1000
    assert command(gcs, M.MAV_CMD_NAV_TAKEOFF, NAN, NAN, NAN, NAN, NAN, NAN,
                   alt0 + 5.0).result == M.MAV_RESULT_ACCEPTED
    assert gcs.wait("GLOBAL_POSITION_INT", 60, cond=lambda m: m.relative_alt > 4500)
    # 5 m north, 8 m above home given AMSL in frame 3 (MAVSDK's way): flown at 8 m, not 8 m
    # plus the home altitude
    lat, lon, _ = pymap3d.ned2geodetic(5.0, 0.0, 0.0, home.latitude / 1e7,
                                       home.longitude / 1e7, alt0)
    x, y = int(round(lat * 1e7)), int(round(lon * 1e7))
    ack = command_int(gcs, M.MAV_CMD_DO_REPOSITION, M.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                      (-1, 1, 0, NAN), x, y, alt0 + 8.0)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    lp = gcs.wait("LOCAL_POSITION_NED", 40, cond=lambda m: math.dist(
        (m.x, m.y, m.z), (home.x + 5.0, home.y, home.z - 8.0)) < 0.4)
    assert lp is not None, "reposition (COMMAND_INT frame 3, AMSL z) not reached"
    # a mode switch in MAV_FRAME_MISSION (no position) is accepted
    ack = command_int(gcs, M.MAV_CMD_DO_SET_MODE, M.MAV_FRAME_MISSION, (1, 4, 3, 0))
    assert ack.result == M.MAV_RESULT_ACCEPTED
    # PX4 main's rule: only GLOBAL_INT
    set_param(gcs, "QT_CMDINT_STRICT", 1, int32=True)
    ack = command_int(gcs, M.MAV_CMD_DO_REPOSITION, M.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                      (-1, 1, 0, NAN), x, y, alt0 + 3.0)
    assert ack.result == MAV_RESULT_UNSUPPORTED_MAV_FRAME, ack
    assert gcs.wait("STATUSTEXT", 3, cond=lambda m: "frame 3 unsupported" in m.text,
                    backlog=True) is not None
    ack = command_int(gcs, M.MAV_CMD_DO_REPOSITION, M.MAV_FRAME_GLOBAL_INT, (-1, 1, 0, NAN),
                      x, y, alt0 + 6.0)
    assert ack.result == M.MAV_RESULT_ACCEPTED
    assert gcs.wait("LOCAL_POSITION_NED", 40, cond=lambda m: abs(
        m.z - (home.z - 6.0)) < 0.4) is not None, "GLOBAL_INT reposition not flown"


def _arm_when_mavsdk_says_healthy(seed: int) -> tuple[int, float]:
    """One fresh start: arm the moment MAVSDK's health rule (SYS_STATUS GPS present and
    healthy: global/local position OK; a HOME_POSITION received: home OK) holds. The ACK
    result and the simulated time of the arm."""
    with vehicle_process(speed=20.0, seed=seed) as (proc, ports):
        gcs = Gcs(ports[0])
        try:
            gps_ok = home_ok = False
            deadline = time.monotonic() + 30
            while not (gps_ok and home_ok):
                assert time.monotonic() < deadline, "never healthy"
                m = gcs.wait(["SYS_STATUS", "HOME_POSITION"], 1.0)
                if m is None:
                    continue
                if m.get_type() == "SYS_STATUS":
                    bit = M.MAV_SYS_STATUS_SENSOR_GPS
                    gps_ok = bool(m.onboard_control_sensors_present & bit
                                  and m.onboard_control_sensors_health & bit)
                else:
                    home_ok = True
            hil = gcs.last.get("ATTITUDE")
            ack = command(gcs, ARM, 1.0)
            assert ack is not None, "no ACK to arm"
            return ack.result, (hil.time_boot_ms / 1000 if hil else float("nan"))
        finally:
            gcs.close()


def test_arming_the_moment_health_is_ok_succeeds_in_20_fresh_starts():
    # two fresh vehicles at a time (each has its own ports and seed): the starts are
    # independent, and this machine has two cores
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(_arm_when_mavsdk_says_healthy, range(20)))
    bad = [(seed, r) for seed, r in enumerate(results) if r[0] != M.MAV_RESULT_ACCEPTED]
    assert not bad, f"arming denied in {len(bad)} of 20 starts: {bad}"
    assert np.all(np.isfinite([t for _, t in results]))
