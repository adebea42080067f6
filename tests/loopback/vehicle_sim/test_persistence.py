"""Nothing lost on the vehicle (issue 10): a kill -9 in the middle of a mission upload, at
seeded random moments, leaves the stored mission as it was before the upload began; a mission
file damaged while the vehicle was down gives way to its previous good copy."""

import random

from pymavlink import mavutil  # noqa: E402

from vehicle_sim.harness import Gcs, vehicle_process

M = mavutil.mavlink
NAN = float("nan")
LAT, LON = 53.1467, 8.1811
HOME = ("--home", f"{LAT},{LON},10")


def mission(n: int, dlat: float) -> list[tuple]:
    """A takeoff and ``n`` waypoints (``dlat`` tells two missions apart)."""
    items = [(M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, NAN, LAT,
              LON, 10.0)]
    for i in range(n):
        items.append((M.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, M.MAV_CMD_NAV_WAYPOINT, 0, 0.5, 0,
                      NAN, LAT + dlat + i * 1e-5, LON, 10.0))
    return items


def send_item(gcs: Gcs, seq: int, it: tuple) -> None:
    gcs.mav.mission_item_int_send(1, 1, seq, it[0], it[1], 0, 1, *it[2:6], int(it[6] * 1e7),
                                  int(it[7] * 1e7), it[8], 0)


def upload(gcs: Gcs, items: list[tuple], stop_after: int | None = None):
    """Upload ``items``; with ``stop_after``, return once that many items were sent."""
    gcs.mav.mission_count_send(1, 1, len(items), 0)
    sent = 0
    while True:
        m = gcs.wait(["MISSION_REQUEST_INT", "MISSION_ACK"], 5)
        assert m is not None, "upload stalled"
        if m.get_type() == "MISSION_ACK":
            return m.type
        send_item(gcs, m.seq, items[m.seq])
        sent += 1
        if stop_after is not None and sent >= stop_after:
            return None


def _ask(gcs: Gcs, send, what: str, tries: int = 3, **wait):
    """Send a request until its answer comes (a ground station re-requests, as the protocol
    says; one datagram may be late on a loaded machine right after a restart)."""
    for _ in range(tries):
        send()
        got = gcs.wait(what, 5, **wait)
        if got is not None:
            return got
    return None


def download_lats(gcs: Gcs) -> list[int]:
    cnt = _ask(gcs, lambda: gcs.mav.mission_request_list_send(1, 1, 0), "MISSION_COUNT")
    assert cnt is not None
    out = []
    for seq in range(cnt.count):
        it = _ask(gcs, lambda s=seq: gcs.mav.mission_request_int_send(1, 1, s, 0),
                  "MISSION_ITEM_INT", cond=lambda m, s=seq: m.seq == s)
        assert it is not None
        out.append(it.x)
    gcs.mav.mission_ack_send(1, 1, M.MAV_MISSION_ACCEPTED, 0)
    return out


def lats(items: list[tuple]) -> list[int]:
    return [int(it[6] * 1e7) for it in items]


def started(*extra: str, state_dir: str):
    return vehicle_process(*HOME, *extra, speed=10.0, state_dir=state_dir)


def test_kill_9_during_a_mission_upload_leaves_the_old_mission(tmp_path):
    rng = random.Random(10)
    old = mission(8, 2e-4)
    state = str(tmp_path / "state")
    with started(state_dir=state) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None
        assert upload(gcs, old) == M.MAV_MISSION_ACCEPTED
        gcs.close()
    for attempt in range(3):
        new = mission(40, 5e-4 + attempt * 1e-4)
        with started(state_dir=state) as (proc, ports):
            gcs = Gcs(ports[0])
            assert gcs.wait("HEARTBEAT", 20) is not None
            upload(gcs, new, stop_after=rng.randrange(1, len(new)))
            proc.kill()                       # kill -9 mid-transfer
            proc.wait()
            gcs.close()
        with started(state_dir=state) as (proc, ports):
            gcs = Gcs(ports[0])
            assert gcs.wait("HEARTBEAT", 20) is not None
            assert download_lats(gcs) == lats(old), f"attempt {attempt}"
            gcs.close()
    # killed right after a completed upload: the new mission is whole
    with started(state_dir=state) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None
        assert upload(gcs, new) == M.MAV_MISSION_ACCEPTED
        proc.kill()
        proc.wait()
        gcs.close()
    with started(state_dir=state) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None
        assert download_lats(gcs) == lats(new)
        gcs.close()


def test_a_damaged_mission_file_gives_way_to_the_previous_good_one(tmp_path):
    state = tmp_path / "state"
    first, second = mission(3, 2e-4), mission(5, 3e-4)
    with started(state_dir=str(state)) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None
        assert upload(gcs, first) == M.MAV_MISSION_ACCEPTED
        assert upload(gcs, second) == M.MAV_MISSION_ACCEPTED
        gcs.close()
    path = state / "missions.json"
    path.write_bytes(path.read_bytes()[:100])          # half of it lost
    with started(state_dir=str(state)) as (proc, ports):
        gcs = Gcs(ports[0])
        assert gcs.wait("HEARTBEAT", 20) is not None
        assert download_lats(gcs) == lats(first)
        gcs.close()
        proc.terminate()
        out = proc.communicate(timeout=10)[0]
    assert "missions.json: corrupt" in out and "previous good copy" in out, out
