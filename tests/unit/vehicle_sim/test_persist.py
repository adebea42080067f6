"""State files written so that nothing is lost (``vehicle_sim.persist``) and the stored missions'
format (``vehicle_sim.process.dump_missions`` / ``parse_missions``)."""

from __future__ import annotations

import json
import os

import pytest

from flightplan.mission import MissionItem
from vehicle_sim import persist
from vehicle_sim.persist import read_with_fallback, write_atomic
from vehicle_sim.process import dump_missions, parse_missions


def test_write_keeps_the_previous_version_and_leaves_no_temp_files(tmp_path):
    p = tmp_path / "state.json"
    write_atomic(p, b"one")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["state.json"]
    write_atomic(p, b"two")
    assert p.read_bytes() == b"two" and (tmp_path / "state.json.prev").read_bytes() == b"one"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["state.json", "state.json.prev"]


def test_a_write_that_fails_leaves_the_old_file(tmp_path, monkeypatch):
    p = tmp_path / "state.json"
    write_atomic(p, b"old")

    def broken_fsync(fd):
        raise OSError("disk full")

    monkeypatch.setattr(persist.os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="disk full"):
        write_atomic(p, b"new")
    monkeypatch.undo()
    assert p.read_bytes() == b"old"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["state.json"]


@pytest.mark.parametrize("damage", [b"", b"{\"half\": ", b"\xff\xfe", b"[1, 2]"])
def test_a_corrupt_file_gives_way_to_the_previous_good_one(tmp_path, damage):
    p = tmp_path / "state.json"
    write_atomic(p, b'{"v": 1}')
    write_atomic(p, b'{"v": 2}')
    p.write_bytes(damage)                      # a disk, a hand edit, another writer

    def parse(data: bytes) -> int:
        value = json.loads(data.decode("utf-8"))
        if not isinstance(value, dict):
            raise ValueError("not an object")
        return value["v"]

    value, warnings = read_with_fallback(p, parse)
    assert value == 1
    assert len(warnings) == 2 and "corrupt" in warnings[0] and "previous good" in warnings[1]
    assert (tmp_path / "state.json.corrupt").read_bytes() == damage
    # the next write keeps the good copy: the bad file is out of the way
    write_atomic(p, b'{"v": 3}')
    assert read_with_fallback(p, parse) == (3, [])
    assert (tmp_path / "state.json.prev").read_bytes() == b'{"v": 1}'


def test_nothing_stored_is_no_value_and_no_warning(tmp_path):
    (tmp_path / ".state.json.abc.tmp").write_bytes(b"half")    # an interrupted write
    assert read_with_fallback(tmp_path / "state.json", json.loads) == (None, [])
    assert list(tmp_path.iterdir()) == []


def test_missions_round_trip_and_bad_content_is_an_error():
    items = [MissionItem(0, 16, 3, 0.0, 2.0, 0.0, float("nan"), 47.4, 8.5, 10.0)]
    missions = {0: items, 1: [], 2: []}
    assert repr(parse_missions(dump_missions(missions))) == repr(missions)   # NaN as NaN
    for bad in (b"[]", b'{"0": 3}', b'{"7": []}', b'{"0": [{"nope": 1}]}', b"{"):
        with pytest.raises((ValueError, TypeError, KeyError)):
            parse_missions(bad)


@pytest.mark.parametrize("call", ["fsync", "link", "replace"])
@pytest.mark.parametrize("nth", [1, 2])
def test_kill_9_at_any_step_of_a_write_leaves_a_whole_old_or_new_file(tmp_path, call, nth):
    """A child process writes and SIGKILLs itself at the nth call of an os function inside
    write_atomic (no clean-up runs, as with kill -9): the file reads whole, old or new."""
    import signal

    p = tmp_path / "state.json"
    write_atomic(p, b'{"v": "old"}')
    write_atomic(p, b'{"v": "older"}')
    write_atomic(p, b'{"v": "old"}')
    pid = os.fork()
    if pid == 0:                                     # the child: dies mid-write
        try:
            real = getattr(os, call)
            count = [0]

            def dying(*args, **kw):
                count[0] += 1
                if count[0] == nth:
                    os.kill(os.getpid(), signal.SIGKILL)
                return real(*args, **kw)

            setattr(os, call, dying)
            write_atomic(p, b'{"v": "new"}')
        finally:
            os._exit(0)
    os.waitpid(pid, 0)
    value, _ = read_with_fallback(p, lambda d: json.loads(d.decode())["v"])
    assert value in ("old", "new")
    write_atomic(p, b'{"v": "next"}')                # and the next write works
    assert read_with_fallback(p, lambda d: json.loads(d.decode())["v"]) == ("next", [])
