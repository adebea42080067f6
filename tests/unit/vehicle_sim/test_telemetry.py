"""Telemetry formatting without a link: units of GPS_RAW_INT and the scaled integers, the default
home and the --home flag. The telemetry of a running vehicle process (health bits, HOME_POSITION,
ATTITUDE rates, ATTITUDE_TARGET, MAV_SYS_ID) is in
``tests/loopback/vehicle_sim/test_telemetry.py``."""


import numpy as np
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from vehicle_sim.cli import _process_config, build_parser  # noqa: E402
from vehicle_sim.mavlink.endpoint import MavlinkEndpoint  # noqa: E402
from vehicle_sim.mavlink.telemetry import Telemetry  # noqa: E402
from vehicle_sim.process import ProcessConfig  # noqa: E402

PX4_SITL_HOME = (47.397742, 8.545594, 488.0)     # PX4_HOME_LAT/LON/ALT of PX4 SITL


def endpoint_for(tel: Telemetry) -> MavlinkEndpoint:
    """An endpoint without links that formats ``tel`` (``_msg`` needs nothing else)."""
    return MavlinkEndpoint([], 1, None, None, lambda: tel, lambda *a: None, {})


def test_scaled_integers_are_rounded_and_gps_raw_int_has_dops():
    tel = Telemetry(lat_deg=47.39774259999, lon_deg=8.54559449999, alt_amsl_m=488.0009,
                    gps_lat_deg=47.39774259999, gps_lon_deg=8.54559449999, gps_alt_m=488.0,
                    gps_fix_type=3, gps_satellites=12, gps_eph_m=0.5, gps_epv_m=0.5,
                    gps_vel_acc_mps=0.1, gps_hdop=0.7, gps_vdop=1.1,
                    vel_ned_mps=np.array([0.0149, -0.0151, 0.0]),
                    true_lat_deg=47.39774259999, true_lon_deg=8.54559449999,
                    home_valid=True, home_lat_deg=47.39774259999, home_lon_deg=8.54559449999)
    ep = endpoint_for(tel)
    gp = ep._msg("GLOBAL_POSITION_INT", tel)
    assert (gp.lat, gp.lon, gp.alt) == (473977426, 85455945, 488001)
    assert (gp.vx, gp.vy) == (1, -2)
    g = ep._msg("GPS_RAW_INT", tel)
    assert (g.lat, g.lon) == (473977426, 85455945)
    assert (g.eph, g.epv) == (70, 110)                      # HDOP, VDOP x 100
    assert (g.h_acc, g.v_acc, g.vel_acc) == (500, 500, 100)  # mm, mm, mm/s
    hp = ep._msg("HOME_POSITION", tel)
    assert (hp.latitude, hp.longitude) == (473977426, 85455945)
    hil = ep._msg("HIL_STATE_QUATERNION", tel)
    assert (hil.lat, hil.lon) == (473977426, 85455945)
    no_fix = Telemetry(gps_fix_type=0)
    g = endpoint_for(no_fix)._msg("GPS_RAW_INT", no_fix)
    assert (g.eph, g.epv, g.vel, g.cog) == (65535, 65535, 65535, 65535)


def test_default_home_is_px4_sitl_and_home_flag_sets_it():
    assert ProcessConfig().home == PX4_SITL_HOME
    assert _process_config(build_parser().parse_args([])).home == PX4_SITL_HOME
    cfg = _process_config(build_parser().parse_args(["--home", "53.1467,8.1811,10"]))
    assert cfg.home == (53.1467, 8.1811, 10.0)


class _FakeLink:
    """A link that keeps what is sent on it (no socket)."""

    def __init__(self) -> None:
        self.sent: list[bytes] = []
        self.tx_seq = 0                  # the link's next MAVLink sequence number

    def send(self, data: bytes) -> None:
        self.sent.append(data)


def test_every_frame_has_its_links_next_sequence_number():
    """The receiver counts lost frames from seq gaps (gcs.link.quality): the vehicle numbers
    its frames per link, 0, 1, 2 ... modulo 256, as PX4 does per channel (it sent seq 0
    always)."""
    a, b = _FakeLink(), _FakeLink()
    ep = MavlinkEndpoint([a, b], 1, None, None, lambda: None, lambda *x: None, {})
    hb = ep.mav.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4, 0, 0,
                                 mavlink.MAV_STATE_STANDBY)
    for _ in range(300):
        ep.broadcast(hb)
    ep._send(a, hb)                                          # one more on link a only
    seqs = {name: [mavlink.MAVLink(None).parse_char(d).get_seq() for d in ln.sent]
            for name, ln in (("a", a), ("b", b))}
    assert seqs["a"] == [k % 256 for k in range(301)]
    assert seqs["b"] == [k % 256 for k in range(300)]
