"""The .tlog writer (``gcs.link.tlog``) flushes on its own: what was written is in the file
within the flush interval even when nothing more is written (a kill -9 then loses at most the
last interval)."""

from __future__ import annotations

import time

from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from gcs.analysis.tlog_records import split_records  # noqa: E402
from gcs.link.tlog import TlogWriter  # noqa: E402

_MAV = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
FRAME = _MAV.heartbeat_encode(2, 12, 0, 0, 3).pack(_MAV)


def test_records_reach_the_file_within_the_interval_without_more_writes(tmp_path):
    path = tmp_path / "f.tlog"
    w = TlogWriter(path, flush_interval_s=0.2)
    try:
        w.write(FRAME, t_unix_s=1.7e9)
        w.write(FRAME, t_unix_s=1.7e9 + 0.01)
        deadline = time.monotonic() + 0.6
        while time.monotonic() < deadline and path.stat().st_size < 2 * (8 + len(FRAME)):
            time.sleep(0.02)
        records, truncated, bad = split_records(path.read_bytes())   # another reader, open
        assert len(records) == 2 and not truncated and bad == 0
    finally:
        w.close()


def test_a_log_cut_mid_record_reads_up_to_the_last_whole_one(tmp_path):
    path = tmp_path / "f.tlog"
    with TlogWriter(path) as w:
        for i in range(3):
            w.write(FRAME, t_unix_s=1.7e9 + i)
    data = path.read_bytes()
    for cut in range(1, 8 + len(FRAME)):
        records, truncated, _ = split_records(data[:-cut])
        assert len(records) == 2 and truncated
