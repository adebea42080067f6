"""MAVLink 2 signing end to end (issue 10), a real vehicle-sim and real `gcs` processes: a
vehicle with a key file obeys a ground station with the same key and ignores one without it
or with another; it signs every frame; a forged frame with a future timestamp does not lock the
real station out; a new vehicle is provisioned by `gcs signing setup` (SETUP_SIGNING), keeps
key and timestamp across a restart, and `gcs signing off` turns signing off again."""


from pymavlink import mavutil  # noqa: E402

from flightplan.signing import Verifier, load_key_file, timestamp_now
from tests.loopback.gcs.test_cli_errors import run_gcs
from vehicle_sim.harness import Gcs, vehicle_process

M = mavutil.mavlink


def key_file(tmp_path, name: str, phrase: str) -> str:
    p = tmp_path / name
    p.write_text(phrase + "\n")
    return str(p)


def vehicle_frames(gcs: Gcs, n: int, timeout_s: float = 10.0) -> list[bytes]:
    """The raw bytes of the next ``n`` frames from the vehicle."""
    out = []
    while len(out) < n:
        m = gcs.wait(["ATTITUDE", "HEARTBEAT", "SYS_STATUS", "GLOBAL_POSITION_INT"], timeout_s)
        assert m is not None, "the vehicle went quiet"
        out.append(bytes(m.get_msgbuf()))
    return out


def assert_signed_with(frames: list[bytes], key: str) -> None:
    """Every frame signed, and its signature good for the key in file ``key``."""
    check = Verifier(load_key_file(key), 0)
    assert all(check.check(f) is None and f[2] & M.MAVLINK_IFLAG_SIGNED for f in frames)


def stamp(frame: bytes) -> int:
    return int.from_bytes(frame[-12:-6], "little")


def ok(out) -> None:
    assert out.returncode == 0, out.stdout + out.stderr


def test_a_keyed_vehicle_obeys_only_a_ground_station_with_its_key(tmp_path):
    key = key_file(tmp_path, "fleet.key", "sixteen quadrocopters in a row")
    other = key_file(tmp_path, "other.key", "someone else")
    with vehicle_process("--signing-key-file", key, speed=10.0, ports=2, seed=21) as (_, ports):
        url = f"udpin:127.0.0.1:{ports[0]}"
        watcher = Gcs(ports[1])
        try:
            assert_signed_with(vehicle_frames(watcher, 30), key)
            ok(run_gcs("param", "set", "MPC_XY_CRUISE", "6.5", "--connect", url,
                       "--signing-key-file", key))
            out = run_gcs("param", "get", "MPC_XY_CRUISE", "--connect", url,
                          "--signing-key-file", key)
            ok(out)
            assert "6.5" in out.stdout
            for args in ([], ["--signing-key-file", other]):
                out = run_gcs("param", "set", "MPC_XY_CRUISE", "3", "--connect", url,
                              "--timeout", "5", *args)
                assert out.returncode == 3, out.stdout + out.stderr
            out = run_gcs("param", "get", "MPC_XY_CRUISE", "--connect", url,
                          "--signing-key-file", key)
            ok(out)
            assert "6.5" in out.stdout                   # the unkeyed sets were ignored

            # the forged-future-timestamp attack on the watcher's own stream
            # the watcher is a second ground station with the sysid and compid of `gcs`: a
            # link id of its own makes its frames a signing stream of their own, as MAVLink
            # requires (each stream's timestamps only grow)
            watcher.conn.setup_signing(load_key_file(key), sign_outgoing=True,
                                       allow_unsigned_callback=lambda *a: True, link_id=7)
            watcher.heartbeat()
            genuine = watcher.mav.command_long_encode(1, 1, M.MAV_CMD_REQUEST_MESSAGE, 0,
                                                      M.MAVLINK_MSG_ID_AUTOPILOT_VERSION,
                                                      0, 0, 0, 0, 0, 0).pack(watcher.mav)
            forged = bytearray(genuine)
            forged[-12:-6] = (timestamp_now() + 10 * 365 * 86400 * 100_000).to_bytes(6, "little")
            forged[-6:] = b"\x00" * 6
            # what queued up while the `gcs` runs went on: a full socket buffer drops new
            # frames, and the ACK looked for below would be one of them
            assert watcher.drain() > 0
            watcher.conn.write(bytes(forged))
            # locked out would mean never answered again: the very next genuine command is
            ack = watcher.command(M.MAV_CMD_REQUEST_MESSAGE, M.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
            assert ack is not None and ack.result == M.MAV_RESULT_ACCEPTED
        finally:
            watcher.close()


def test_provisioning_by_setup_signing_survives_a_restart_and_can_be_undone(tmp_path):
    key = key_file(tmp_path, "new.key", "a brand new vehicle")
    state = str(tmp_path / "state")
    with vehicle_process(speed=10.0, ports=2, seed=22, state_dir=state) as (_, ports):
        url = f"udpin:127.0.0.1:{ports[0]}"
        watcher = Gcs(ports[1])
        try:
            assert not vehicle_frames(watcher, 5)[-1][2] & M.MAVLINK_IFLAG_SIGNED
            out = run_gcs("signing", "setup", "--key-file", key, "--connect", url)
            ok(out)
            assert "signing on" in out.stdout
            out = run_gcs("param", "get", "MAV_SYS_ID", "--connect", url, "--timeout", "5")
            assert out.returncode == 3, out.stdout + out.stderr
            ok(run_gcs("param", "get", "MAV_SYS_ID", "--connect", url,
                       "--signing-key-file", key))
            # the watcher's socket still holds what came while the `gcs` runs went on, frames
            # from before the key among them (unsigned); from now on every frame is signed
            watcher.drain()
            frames = vehicle_frames(watcher, 20)
            assert_signed_with(frames, key)
            before = max(stamp(f) for f in frames)
        finally:
            watcher.close()
    with vehicle_process(speed=10.0, ports=2, seed=22, state_dir=state) as (_, ports):
        url = f"udpin:127.0.0.1:{ports[0]}"
        watcher = Gcs(ports[1])
        try:
            frames = vehicle_frames(watcher, 5)
            assert_signed_with(frames, key)               # the key survived the restart
            assert stamp(frames[0]) > before
            # a second SETUP_SIGNING, unsigned, is ignored; one signed with the key is not
            out = run_gcs("signing", "off", "--connect", url, "--timeout", "4")
            assert out.returncode == 3 and "--signing-key-file" in out.stderr, out.stderr
            ok(run_gcs("signing", "off", "--connect", url, "--signing-key-file", key))
            ok(run_gcs("param", "get", "MAV_SYS_ID", "--connect", url, "--timeout", "5"))
        finally:
            watcher.close()
