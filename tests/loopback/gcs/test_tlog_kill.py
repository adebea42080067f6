"""Nothing lost on the ground (issue 10): a `gcs fly --tlog` killed with SIGKILL mid-flight
leaves a .tlog that holds everything up to at most a second before the kill, that pymavlink
and `gcs report` read (a record cut short at the end is skipped)."""

import subprocess
import time

from pymavlink import mavutil  # noqa: E402

from gcs.analysis.tlog_records import split_records
from tests.loopback.gcs.test_cli_errors import GCS, ROOT, run_gcs
from vehicle_sim.harness import vehicle_process

#: what the flusher may hold back (its 1 s), plus scheduling slack on a loaded machine
MAX_LOST_S = 1.0 + 0.3


def test_kill_9_of_the_ground_station_loses_at_most_the_last_second(tmp_path):
    tlog = tmp_path / "killed.tlog"
    with vehicle_process(speed=4.0, seed=31) as (_, ports):
        fly = subprocess.Popen([*GCS, "fly", "missions/line_100m.toml", "--connect",
                                f"udpin:127.0.0.1:{ports[0]}", "--tlog", str(tlog)],
                               cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
        try:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline and not (tlog.exists()
                                                       and tlog.stat().st_size > 50_000):
                assert fly.poll() is None, "gcs fly ended early"
                time.sleep(0.2)
            assert tlog.stat().st_size > 50_000, "no telemetry logged"
            time.sleep(2.0)
            t_kill = time.time()
            fly.kill()
        finally:
            fly.kill()
            fly.wait()
    records, _, bad = split_records(tlog.read_bytes())
    assert bad == 0 and len(records) > 100
    assert records[-1][0] >= t_kill - MAX_LOST_S, (t_kill - records[-1][0])
    log = mavutil.mavlink_connection(str(tlog))
    n = 0
    while log.recv_match(blocking=False) is not None:
        n += 1
    assert n >= len(records) - 1
    out = run_gcs("report", str(tlog), "-o", str(tmp_path / "report"))
    assert out.returncode == 0, out.stdout + out.stderr
    assert (tmp_path / "report" / "summary.md").exists()
