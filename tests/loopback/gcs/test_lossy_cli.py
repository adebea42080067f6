"""The ground station's commands through a lossy link, from the command line (issue 16): every
`gcs` run goes through the shipped `gcs proxy --loss 0.3` process (30 % of the datagrams
dropped each way), 10 proxy seeds each for `gcs upload`, `gcs download` and `gcs param list`
(vehicle-sim at --speed 1, as PX4 SITL runs: its heartbeats come at 1 Hz, and three in a row
go missing every 40 s or so) and for `gcs fly` in mission and in offboard mode (a short hop at
--speed 10). Each run must do what it says, checked on the vehicle's own, lossless second
link: the params the plan sets, the mission it uploads, the whole param list, a flight
completed, landed and disarmed. The runs go in two lanes at once (the transfers, the
flights), each on its own vehicle and thread, started with the module: a run mostly waits on
the link."""

from __future__ import annotations

import json
import math
import re
import signal
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from contextlib import ExitStack, contextmanager
from pathlib import Path

import pytest

from flightplan.geodesy import geodetic_to_ned
from vehicle_sim.harness import Gcs, free_udp_port, vehicle_process

ROOT = Path(__file__).resolve().parents[3]
GCS = [sys.executable, "-m", "gcs.cli"]
SEEDS = range(1, 11)
LOSS = 0.3
#: the loss each way the proxy dealt (its own counts) is 30 % within this many standard
#: deviations of a binomial count of the run's datagrams
LOSS_SIGMAS = 4.0
TRANSFER_SPEED = 1.0     # heartbeats at 1 Hz wall: the old 3-s heartbeat rule's failure
FLY_SPEED = 10.0         # offboard setpoints stream on the wall clock: keep their jitter small
FLY_TEST = "test_fly_through_30_percent_loss"
TRANSFER_TEST = "test_upload_download_and_param_list_through_30_percent_loss"
#: vehicles the transfer seeds are dealt out to, each with its own sequence of runs (one: on
#: two shared cores a second lane made the module slower, 293 s against 155-212 s)
TRANSFER_LANES = 1
#: how long a test waits for its run (wall s; runs queue behind the others of their lane)
RESULT_TIMEOUT_S = 900.0
PORT_LOCK = threading.Lock()
HOP = """name = "hop {seed}"

[home]
lat = 47.397742
lon = 8.545594
alt = 488.0

[settings]
v_cr_mps = {cruise}
climb_rate_mps = 2.0
sink_rate_mps = 1.5
ramp = "cos"
t_alter_s = 3.0
takeoff_alt_m = 5.0
land_speed_mps = 0.7

[[segment]]
type = "takeoff"
alt_m = 5.0

[[segment]]
type = "line"
to = {{ north_m = {north}, east_m = 0.0, up_m = 0.0, from = "previous" }}

[[segment]]
type = "land"
"""


def run_gcs(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([*GCS, *args], capture_output=True, text=True, timeout=timeout,
                          cwd=ROOT)


def write_hop(tmp_path: Path, seed: int) -> tuple[Path, float, float]:
    """A plan of its own per seed (another cruise speed, another length): what the vehicle
    holds afterwards can only come from this run."""
    cruise, north = round(3.0 + 0.1 * seed, 1), 20.0 + seed
    path = tmp_path / f"hop{seed}.toml"
    path.write_text(HOP.format(seed=seed, cruise=cruise, north=north))
    return path, cruise, north


@contextmanager
def lossy_proxy(vehicle_port: int, seed: int):
    """`gcs proxy --client vehicle --loss 0.3 --seed N`: the vehicle sends to
    ``vehicle_port``, the ground station listens on the URL yielded. On exit the proxy is
    stopped with SIGINT and its counts must show the loss it was asked for."""
    with PORT_LOCK:                  # the other lanes ask for ports too
        gcs_port = free_udp_port()
    proc = subprocess.Popen([*GCS, "proxy", "--listen", str(vehicle_port), "--to",
                             f"127.0.0.1:{gcs_port}", "--client", "vehicle", "--loss",
                             str(LOSS), "--seed", str(seed)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            cwd=ROOT)
    try:
        banner = proc.stdout.readline()
        assert banner.startswith("gcs proxy:"), banner + proc.stdout.read()
        yield f"udpin:127.0.0.1:{gcs_port}"
    finally:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=20)
    for way in ("ground station -> vehicle", "vehicle -> ground station"):
        m = re.search(rf"{way}: received (\d+), forwarded \d+, dropped (\d+)", out)
        assert m, out
        received, dropped = int(m.group(1)), int(m.group(2))
        sigma = math.sqrt(LOSS * (1.0 - LOSS) / max(received, 1))
        assert received > 50 and abs(dropped / received - LOSS) < LOSS_SIGMAS * sigma, out


def read_param(direct: Gcs, name: str) -> float:
    """A REAL32 param read on the vehicle's lossless link."""
    for _ in range(3):
        direct.drain()
        direct.mav.param_request_read_send(1, 1, name.encode(), -1)
        m = direct.wait("PARAM_VALUE", 3.0, cond=lambda m: m.param_id == name)
        if m is not None:
            return m.param_value
    raise AssertionError(f"no PARAM_VALUE {name} on the direct link")


def param_count(direct: Gcs) -> int:
    direct.drain()
    direct.mav.param_request_read_send(1, 1, b"", 0)
    m = direct.wait("PARAM_VALUE", 5.0, cond=lambda m: m.param_index == 0)
    assert m is not None
    return m.param_count


def explain(out: subprocess.CompletedProcess) -> str:
    return f"exit {out.returncode}\n{out.stdout[-3000:]}\n{out.stderr[-3000:]}"


def transfer_once(vehicle_port: int, direct: Gcs, tmp: Path, seed: int) -> dict:
    """This seed's upload, download and param list through one proxy, then what the vehicle
    holds, read on its lossless link."""
    plan, cruise, north = write_hop(tmp, seed)
    back = tmp / "back.plan"
    with lossy_proxy(vehicle_port, seed) as url:
        up = run_gcs("upload", str(plan), "--connect", url)
        down = run_gcs("download", "-o", str(back), "--connect", url)
        listed = run_gcs("param", "list", "--connect", url)
    return {"up": up, "down": down, "listed": listed, "cruise": cruise, "north": north,
            "back": back, "held": read_param(direct, "MPC_XY_CRUISE"),
            "count": param_count(direct)}


def fly_once(vehicle_port: int, tmp: Path, mode: str, seed: int):
    """One `gcs fly` of this seed's plan through its own proxy: (the run, its summary)."""
    plan, _, _ = write_hop(tmp, seed)
    summary = tmp / "summary.json"
    args = ["fly", str(plan), "--tlog", str(tmp / "f.tlog"), "--summary-json",
            str(summary)] + (["--offboard"] if mode == "offboard" else [])
    with lossy_proxy(vehicle_port, seed) as url:
        out = run_gcs(*args, "--connect", url)
    return out, (json.loads(summary.read_text()) if summary.exists() else None)


def _selected(request, test: str, *names: str) -> list[tuple]:
    return [tuple(it.callspec.params[n] for n in names) for it in request.session.items
            if it.module is request.module and it.originalname == test]


@pytest.fixture(scope="module")
def campaign(request, tmp_path_factory):
    """Every run the session selected, started with the module's first test: the transfers
    on ``TRANSFER_LANES`` vehicles at 1x (seeds dealt out in turn), the flights on one at
    ``FLY_SPEED``, each lane one run after another on a thread of its own (a run mostly waits
    on the link). (kind, ...) -> a future of ``transfer_once`` / ``fly_once``."""
    transfers = _selected(request, TRANSFER_TEST, "seed")
    flights = _selected(request, FLY_TEST, "mode", "seed")
    futures: dict[tuple, object] = {}
    with ExitStack() as stack:
        for lane in range(TRANSFER_LANES):
            seeds = [s for (s,) in transfers[lane::TRANSFER_LANES]]
            if not seeds:
                continue
            with PORT_LOCK:               # the lanes started already ask for ports too
                _, ports = stack.enter_context(vehicle_process(speed=TRANSFER_SPEED, ports=2,
                                                               seed=16 + lane))
            direct = Gcs(ports[1])
            stack.callback(direct.close)
            assert direct.wait("HOME_POSITION", 60.0) is not None, "the vehicle has no home"
            pool = stack.enter_context(ThreadPoolExecutor(1, f"lossy-transfer-{lane}"))
            for seed in seeds:
                futures[("transfer", seed)] = pool.submit(
                    transfer_once, ports[0], direct, tmp_path_factory.mktemp("transfer"), seed)
        if flights:
            with PORT_LOCK:
                _, ports = stack.enter_context(vehicle_process(speed=FLY_SPEED, ports=1,
                                                               seed=15))
            pool = stack.enter_context(ThreadPoolExecutor(1, "lossy-fly"))
            for mode, seed in flights:
                futures[(mode, seed)] = pool.submit(
                    fly_once, ports[0], tmp_path_factory.mktemp(f"fly-{mode}"), mode, seed)
        yield futures
        for f in futures.values():
            f.cancel()


@pytest.mark.parametrize("seed", SEEDS)
def test_upload_download_and_param_list_through_30_percent_loss(campaign, seed):
    r = campaign[("transfer", seed)].result(timeout=RESULT_TIMEOUT_S)
    up, down, listed, cruise = r["up"], r["down"], r["listed"], r["cruise"]
    # upload: every param the plan needs set (none "not set", MIS_DIST_1WP read), the mission
    assert up.returncode == 0, explain(up)
    assert "uploaded 3 mission items" in up.stdout, explain(up)
    assert "not set" not in up.stdout and "MIS_DIST_1WP" not in up.stdout, explain(up)
    assert f"param MPC_XY_CRUISE = {cruise:g}" in up.stdout, explain(up)
    assert r["held"] == pytest.approx(cruise)
    # download: this run's mission, its waypoint `north` m north of the vehicle's home
    assert down.returncode == 0, explain(down)
    assert "downloaded 3 mission items" in down.stdout, explain(down)
    doc = json.loads(r["back"].read_text())
    items = doc["mission"]["items"]
    home = doc["mission"]["plannedHomePosition"]
    n, e, _ = geodetic_to_ned(*items[1]["params"][4:7], *home)
    assert (float(n), float(e)) == pytest.approx((r["north"], 0.0), abs=0.5)
    # param list: all of them, the plan's value among them
    assert listed.returncode == 0, explain(listed)
    rows = dict(line.split() for line in listed.stdout.splitlines() if line.strip())
    assert len(rows) == r["count"]
    assert float(rows["MPC_XY_CRUISE"]) == pytest.approx(cruise)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("mode", ["mission", "offboard"])
def test_fly_through_30_percent_loss(campaign, mode, seed):
    out, s = campaign[(mode, seed)].result(timeout=RESULT_TIMEOUT_S)
    assert out.returncode == 0, explain(out)
    assert "\nCOMPLETED" in out.stdout and "not set" not in out.stdout, explain(out)
    assert s["completed"] is True and s["mode"] == mode and not s["ended_armed"], s
    # flown as planned: the figures come from the 70 % of the telemetry that arrived
    assert s["tracking_error_m"]["rms"] < 0.6, s["tracking_error_m"]
    assert s["path_deviation_m"]["rms"] < 0.8, s["path_deviation_m"]
