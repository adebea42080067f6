"""The command handler without sockets (``vehicle_sim.mavlink.command_handler``): COMMAND_LONG
frames into an endpoint with a real commander and param store, the COMMAND_ACK read back, the
commander's S_d flown exactly (``test_commander.Flight``). DO_CHANGE_SPEED and DO_ORBIT params
as PX4 reads them (px4-semantics.md §3, §4)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from tests.unit.vehicle_sim.test_commander import HOME, Flight, airborne  # noqa: E402
from vehicle_sim.commander.types import Mode  # noqa: E402
from vehicle_sim.mavlink.endpoint import MavlinkEndpoint  # noqa: E402
from vehicle_sim.mavlink.link import Peer  # noqa: E402
from vehicle_sim.mavlink.telemetry import Telemetry  # noqa: E402
from vehicle_sim.params.store import ParamStore  # noqa: E402

M = mavlink
NAN = float("nan")
GCS = Peer(255, 190)


class FakeLink:
    """What the handler needs of a link: ``send`` and a sequence number."""

    def __init__(self) -> None:
        self.sent: list[bytes] = []
        self.tx_seq = 0

    def send(self, data: bytes) -> None:
        self.sent.append(data)


class Bench:
    """An endpoint around a commander that is flown by ``Flight``."""

    def __init__(self, f: Flight) -> None:
        self.f = f
        self.params = ParamStore(None)
        self.link = FakeLink()
        self.ep = MavlinkEndpoint([], 1, f.c, self.params, self.telemetry, lambda *a: None, {})
        self.ep.statustext = lambda text, severity=0: self.texts.append(text)
        self.texts: list[str] = []
        self._gcs = M.MAVLink(None, srcSystem=GCS.sysid, srcComponent=GCS.compid)

    def telemetry(self) -> Telemetry:
        st = self.f.c.status
        return Telemetry(time_s=st.t_s, pos_ned_m=st.pos_ned.copy(), origin_alt_m=HOME[2],
                         home_alt_m=HOME[2])

    def command(self, cmd: int, *params: float) -> int:
        """A fresh COMMAND_LONG; the result of its COMMAND_ACK."""
        p = [float(v) for v in params] + [0.0] * (7 - len(params))
        return self._run(self._gcs.command_long_encode(1, 1, cmd, 0, *p),
                         self.ep._on_command_long)

    def command_int(self, cmd: int, frame: int, p1_4, x: int, y: int, z: float) -> int:
        """A COMMAND_INT; the result of its COMMAND_ACK."""
        return self._run(self._gcs.command_int_encode(1, 1, frame, cmd, 0, 0, *p1_4, x, y, z),
                         self.ep._on_command_int)

    def _run(self, msg, handler) -> int:
        msg = M.MAVLink(None).parse_char(msg.pack(self._gcs))
        cmd = msg.command
        self.link.sent.clear()
        handler(self.link, msg, GCS)
        acks = [m for m in M.MAVLink(None).parse_buffer(b"".join(self.link.sent)) or []
                if m.get_type() == "COMMAND_ACK"]
        assert len(acks) == 1 and acks[0].command == cmd
        return acks[0].result


def at(lat_m: float, lon_m: float) -> tuple[float, float]:
    """lat, lon (deg) of a point north / east of the local origin (m)."""
    from flightplan.geodesy import ned_to_geodetic
    lat, lon, _ = ned_to_geodetic(lat_m, lon_m, 0.0, *HOME)
    return lat, lon


@pytest.mark.parametrize("p1, p2", [(7, 3.0), (-1, 3.0), (NAN, 3.0), (1, 25.0), (0, 50.0),
                                    (1, -1.0), (1, -2.0), (2, NAN)])
def test_do_change_speed_is_always_accepted(p1, p2):
    """PX4 replies ACCEPTED to every DO_CHANGE_SPEED, in any mode (the navigator ignores p1;
    today an unknown p1 or a speed above 20 m/s was DENIED)."""
    c, f = airborne()
    assert Bench(f).command(M.MAV_CMD_DO_CHANGE_SPEED, p1, p2, -1) == M.MAV_RESULT_ACCEPTED


def test_do_change_speed_above_mpc_xy_vel_max_flies_mpc_xy_vel_max():
    c, f = airborne()
    b = Bench(f)
    c.reposition(np.array([600.0, 0.0, -10.0]), None)
    f.run(8.0)
    b.params.set("MPC_XY_VEL_MAX", 10.0)
    assert b.command(M.MAV_CMD_DO_CHANGE_SPEED, 1, 25.0, -1) == M.MAV_RESULT_ACCEPTED
    f.run(8.0)
    assert f.hspeed()[-1] == pytest.approx(10.0, abs=0.01)


def test_do_orbit_mavsdk_style_params_and_p4_ignored():
    """MAVSDK's do_orbit (COMMAND_INT frame 3: radius, speed, yaw 0, centre degE7, AMSL z), here
    with p4 = 2 pi: a 10 m circle 10 m above home at 2 m/s; p4 (an angle to stop after) is
    ignored, as PX4: it keeps orbiting past one turn (2 pi 10 m / 2 m/s = 31 s)."""
    c, f = airborne(alt=2.5)
    b = Bench(f)
    lat, lon = at(30.0, -40.0)
    assert b.command_int(M.MAV_CMD_DO_ORBIT, M.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                         (10.0, 2.0, 0, 6.28), round(lat * 1e7), round(lon * 1e7),
                         HOME[2] + 10.0) == M.MAV_RESULT_ACCEPTED
    assert c.mode == Mode.ORBIT
    f.run(40.0 + 80.0)
    rows = [(math.hypot(p[0] - 30.0, p[1] + 40.0), p[2]) for t, p, _, _ in f.log
            if t >= f.t - 40.0]
    r, d = np.array(rows).T
    assert np.allclose(r, 10.0, atol=0.02) and np.allclose(d, -10.0, atol=0.01)
    assert f.hspeed()[-1] == pytest.approx(2.0, abs=0.01)


def test_do_orbit_radius_limit_is_the_mc_orbit_rad_max_param():
    c, f = airborne()
    b = Bench(f)
    b.params.set("MC_ORBIT_RAD_MAX", 30.0)
    lat, lon = at(0.0, 40.0)
    assert b.command(M.MAV_CMD_DO_ORBIT, 40.0, 3.0, 0, NAN, lat, lon,
                     HOME[2] + 10.0) == M.MAV_RESULT_ACCEPTED
    assert "Orbit radius limit exceeded" in [e.text for e in c.events if e.kind == "text"]
    b.params.set("MC_ORBIT_YAW_MOD", 3)
    assert b.command(M.MAV_CMD_DO_ORBIT, 30.0, 3.0, 5, NAN, lat, lon,
                     HOME[2] + 10.0) == M.MAV_RESULT_ACCEPTED   # 5: the param's behaviour
    assert c.orbit_state.yaw_behaviour == 3 and c.orbit_state.radius_m == 30.0
