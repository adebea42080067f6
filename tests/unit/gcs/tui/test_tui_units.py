"""The TUI's pure pieces: point syntax, new STATUSTEXTs, the tracking reference, param value
checks, link health from snapshots."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from gcs.formats import load
from gcs.plan import GeoPoint, Offset
from gcs.tui.plan_doc import PlanDocument
from gcs.tui.points import format_point, parse_point
from gcs.tui.session import ReplaySession
from gcs.tui.tracking import Reference
from gcs.tui.widgets.fly.status_log import new_texts
from gcs.tui.widgets.params.param_table import check_value
from tests.unit.gcs.tui.helpers import CIRCLE, replay_session


def test_points_read_back_what_they_show():
    for p in (Offset(25.0, 0.0, 10.0), Offset(-3.5, 2.0, 0.0, "previous"),
              GeoPoint(53.1467, 8.1811, 12.0)):
        assert parse_point("to", format_point(p)) == p
    assert parse_point("to", "1, 2, 3, prev") == Offset(1.0, 2.0, 3.0, "previous")
    assert parse_point("to", "") is None
    with pytest.raises(ValueError, match="to: give north, east, up"):
        parse_point("to", "1, 2")
    with pytest.raises(ValueError, match="lat_deg: must be in"):
        parse_point("to", "@95, 8, 10")


def test_new_texts_are_found_also_when_the_oldest_are_dropped():
    assert new_texts((), ("a",)) == ("a",)
    assert new_texts(("a", "b"), ("a", "b", "c", "d")) == ("c", "d")
    assert new_texts(("a", "b", "c"), ("b", "c", "d")) == ("d",)
    assert new_texts(("a", "a"), ("a", "a", "a")) == ("a",)
    assert new_texts(("x",), ("x",)) == ()


def test_the_reference_interpolates_the_planned_path():
    path = load(CIRCLE).planned_path(rate_hz=10.0)
    ref = Reference(path, 100.0)
    assert ref.desired(99.0) is None
    pos, speed = ref.desired(100.0 + float(path.t_s[50]))
    assert np.allclose(pos, path.pos_ned[50]) and speed >= 0.0
    end, _ = ref.desired(1e9)
    assert np.allclose(end, path.pos_ned[-1])


def test_param_values_are_checked_for_type_and_range():
    assert check_value("TRJ_RAMP", 5, "3") == 3
    with pytest.raises(ValueError, match="integer param"):
        check_value("TRJ_RAMP", 5, "2.5")
    with pytest.raises(ValueError, match="outside"):
        check_value("MPC_XY_CRUISE", 5.0, "99")
    with pytest.raises(ValueError, match="MPC_XY_CRUISE: must be a number"):
        check_value("MPC_XY_CRUISE", 5.0, "fast")
    with pytest.raises(ValueError, match="finite"):
        check_value("X_UNKNOWN", 1.0, "nan")
    assert check_value("X_UNKNOWN", 1.0, "1e3") == 1000.0


def test_link_health_lost_and_found_from_the_snapshots():
    ses = replay_session(t_end_s=5.0)
    assert ses.link_status()[0] == "ok"
    last = ses.state
    ses._age_s = 5.0                                  # nothing heard for 5 s: not yet lost
    ses.poll()
    assert ses.link_status()[0] == "ok" and not ses.lost
    ses._age_s = 6.0                                  # 6 s: the link rule (5 s)
    ses.poll()
    assert ses.link_status() == ("lost", "LINK LOST 6 s") and ses.lost
    ses._age_s = 0.2
    hb = last.last_heartbeat_wall
    ses.feed(replace(last, seq=last.seq + 1, last_heartbeat_wall=hb + 7,
                     heartbeats=last.heartbeats + 1))
    ses.poll()                                        # one heartbeat is no recovery
    assert ses.link_status()[0] == "lost" and "1 of 2 heartbeats" in ses.link_status()[1]
    ses.feed(replace(last, seq=last.seq + 2, last_heartbeat_wall=hb + 8,
                     heartbeats=last.heartbeats + 2))
    ses.poll()
    assert ses.link_status()[0] == "found" and not ses.lost
    assert ses.events[-2:] == ["vehicle 1: link lost", "vehicle 1: link found again"]
    assert ReplaySession([]).link_status()[0] == "none"


def test_frames_without_heartbeats_show_the_vehicle_lost_after_10_s():
    ses = replay_session(t_end_s=5.0)
    last = ses.state
    hb = last.last_heartbeat_wall
    # other frames keep coming (the link lives), the autopilot's heartbeats stopped
    ses.feed(replace(last, seq=last.seq + 1, last_frame_wall=hb + 9.5))
    ses.poll()
    assert ses.link_status()[0] == "ok"
    ses.feed(replace(last, seq=last.seq + 2, last_frame_wall=hb + 10.5))
    ses.poll()
    assert ses.link_status() == ("lost", "VEHICLE LOST: no heartbeat for 11 s")


def test_the_tracking_error_is_against_the_reference_and_its_mean_runs():
    ses = replay_session(t_end_s=60.0)
    assert math.isclose(ses.error_now_m, 0.3, abs_tol=1e-6)
    h = ses.history()
    assert h.mean_error.n == len(h.samples)
    assert 0.0 < h.mean_error.mean < 0.3             # 0 while hovering, 0.3 m while moving


def test_undo_redo_walk_the_history_and_a_new_edit_drops_the_redo():
    doc = PlanDocument(load(CIRCLE))
    m0 = doc.mission
    doc.delete_segment(1)
    m1 = doc.mission
    doc.move_segment(0, 1)
    assert doc.undo() == "move segment 0 to 1" and doc.mission is m1
    assert doc.undo() == "delete segment 1" and doc.mission is m0
    assert doc.undo() is None
    assert doc.redo() == "delete segment 1" and doc.mission is m1
    doc.delete_segment(0)
    assert doc.redo() is None


def test_the_plan_file_is_shown_relative_to_the_working_directory(tmp_path, monkeypatch):
    from gcs.tui.plan_doc import PlanDocument

    (tmp_path / "m").mkdir()
    doc = PlanDocument(path=tmp_path / "m" / "a.toml")
    monkeypatch.chdir(tmp_path)
    assert doc.shown_path == "m/a.toml"
    monkeypatch.chdir(tmp_path / "m")
    assert doc.shown_path == "a.toml"
    elsewhere = tmp_path / "other"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert doc.shown_path == str(tmp_path / "m" / "a.toml")
    assert PlanDocument().shown_path == "not saved"


def test_param_edits_are_checked_against_the_vehicles_metadata_first():
    from flightplan.component_metadata import ParamMeta
    from gcs.tui.widgets.params.param_table import check_value, describe

    meta = {"MPC_XY_CRUISE": ParamMeta("MPC_XY_CRUISE", "REAL32", 5.0, 0.1, 12.0, "m/s",
                                       "Cruise speed"),
            "MPC_TILTMAX_AIR": ParamMeta("MPC_TILTMAX_AIR", "REAL32", 45.0, 20.0, 89.0, "deg",
                                         "Maximal tilt")}
    assert check_value("MPC_XY_CRUISE", 5.0, "15") == 15.0          # the table allows 20
    with pytest.raises(ValueError, match=r"15 is outside \[0.1, 12\] m/s"):
        check_value("MPC_XY_CRUISE", 5.0, "15", meta)
    with pytest.raises(ValueError, match=r"outside \[20, 89\] deg"):
        check_value("MPC_TILTMAX_AIR", 45.0, "95", meta)
    assert check_value("MPC_TILTMAX_AIR", 45.0, "95") == 95.0       # no range known
    assert "[20, 89] deg" in describe("MPC_TILTMAX_AIR", meta)
    with pytest.raises(ValueError, match="integer"):
        check_value("TRJ_RAMP", 5, "2.5", meta)
