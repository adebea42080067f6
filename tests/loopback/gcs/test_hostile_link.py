"""Mission transfers over a hostile link (issue 10): vehicle-sim at 10x behind the lossy proxy
(``gcs.netem``) at 30 % loss each way with 5 % duplicates and 5 % reordering. Upload and
download come back byte-identical; an upload cancelled or refused at a random item leaves the
old mission. The proxy itself over UDP: it forwards both ways in order with no impairment, and
``gcs proxy`` prints its counts on Ctrl-C. The full campaign (500 items x 20 seeds, 100 aborts)
is ``benchmarks/bench_links.py``."""

import random
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gcs.link.cancel import CancelToken
from gcs.link.errors import Cancelled, MissionError
from gcs.link.vehicle import VehicleLink
from gcs.netem import Impairment, LossyProxy
from gcs.netem.campaign import HOSTILE, random_mission, wire_bytes
from vehicle_sim.harness import free_udp_port

ROOT = Path(__file__).resolve().parents[3]


def udp(timeout_s: float = 1.0) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    s.bind(("127.0.0.1", 0))
    s.settimeout(timeout_s)
    return s


def drain(s: socket.socket, n: int) -> list[bytes]:
    out = []
    try:
        while len(out) < n:
            out.append(s.recvfrom(100)[0])
    except TimeoutError:
        pass
    return out


def test_the_proxy_forwards_both_ways_in_order_without_impairment():
    target, client = udp(), udp()
    with LossyProxy(0, target.getsockname(), up=Impairment(), down=Impairment()) as px:
        target_side = ("127.0.0.1", px.target_side_port)
        target.sendto(b"early", target_side)              # nobody to send it to yet
        deadline = time.monotonic() + 5
        while px.stats().down.unroutable == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        sent = [i.to_bytes(2, "big") for i in range(300)]
        for i, d in enumerate(sent):
            client.sendto(d, ("127.0.0.1", px.port))
            if i % 50 == 49:
                time.sleep(0.01)          # no burst beyond the sockets' buffers
        assert drain(target, 300) == sent
        for i, d in enumerate(sent):
            target.sendto(d, target_side)
            if i % 50 == 49:
                time.sleep(0.01)
        assert drain(client, 300) == sent
        st = px.stats()
    assert (st.up.received, st.up.forwarded, st.up.dropped) == (300, 300, 0)
    assert (st.down.received, st.down.forwarded, st.down.unroutable) == (301, 300, 1)


@pytest.mark.parametrize("client, flag, line", [
    ("gcs", "--up-loss", "ground station -> vehicle"),
    ("vehicle", "--down-loss", "vehicle -> ground station"),   # the vehicle sends to --listen
])
def test_gcs_proxy_drops_at_its_rate_and_prints_its_counts_on_ctrl_c(client, flag, line):
    target, client_sock = udp(0.5), udp()
    port = free_udp_port()
    proc = subprocess.Popen([sys.executable, "-m", "gcs.cli", "proxy", "--listen", str(port),
                             "--to", f"127.0.0.1:{target.getsockname()[1]}", "--client", client,
                             flag, "0.5", "--seed", "3"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        assert "Ctrl-C stops" in proc.stdout.readline()
        for i in range(400):
            client_sock.sendto(i.to_bytes(2, "big"), ("127.0.0.1", port))
            if i % 50 == 0:
                time.sleep(0.01)
        got = drain(target, 400)
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert 160 < len(got) < 240
    counts = next(ln for ln in out.splitlines() if ln.startswith(line))
    assert "received 400," in counts and f"forwarded {len(got)}," in counts
    assert f"dropped {400 - len(got)}," in counts


@pytest.fixture
def hostile(request):
    """vehicle-sim at 10x sending to a lossy proxy (30 % each way, 5 % duplicates and
    reordering, seeded by the test's ``seed``) in front of the ground station's udpin port;
    yields (link, proxy). One proxy for the link's life: pymavlink's udpin connection adds a
    new sender to a set its send iterates unlocked, so a proxy on a new port mid-way can break
    a send."""
    gcs_port, proxy_port = free_udp_port(), free_udp_port()
    proc = subprocess.Popen([sys.executable, "-m", "vehicle_sim.cli", "--speed", "10",
                             "--quiet", "--udp-out", f"127.0.0.1:{proxy_port}"], cwd=ROOT)
    proxy = LossyProxy(proxy_port, ("127.0.0.1", gcs_port), up=HOSTILE, down=HOSTILE,
                       seed=request.node.callspec.params["seed"]).start()
    link = VehicleLink(f"udpin:127.0.0.1:{gcs_port}", target_sysid=1)
    try:
        link.connect(30)
        yield link, proxy
    finally:
        link.close()
        proxy.close()
        proc.terminate()
        proc.wait(10)


@pytest.mark.parametrize("seed", [1, 2])
def test_upload_and_download_through_30_percent_loss_are_byte_identical(hostile, seed):
    link, proxy = hostile
    items = random_mission(150, seed)
    t0 = time.monotonic()
    before = link.quality.snapshot(link.target_sysid).retries_of("mission")
    link.upload(items)
    up = link.last_transfer
    back = link.download()
    down = link.last_transfer
    assert wire_bytes(back) == wire_bytes(items)
    assert up.ok and down.ok and up.retries > 10 and down.retries > 10
    # the link figures the TUI shows count them, and the loss the proxy made
    q = link.quality.snapshot(link.target_sysid)
    assert q.retries_of("mission") - before == up.retries + down.retries
    assert 15.0 < q.loss_pct < 45.0
    st = proxy.stats()
    for way in (st.up, st.down):
        assert way.dropped / way.received == pytest.approx(0.3, abs=0.1)
        assert way.duplicated > 0 and way.reordered > 0
    assert time.monotonic() - t0 < 60


@pytest.mark.parametrize("seed", [3, 4])
def test_an_upload_cancelled_or_refused_at_a_random_item_keeps_the_old_mission(hostile, seed):
    link, _ = hostile
    rng = random.Random(seed)
    old = random_mission(30, 100 + seed)
    link.upload(old)
    for attempt in range(2):
        new = random_mission(40, 200 + 10 * seed + attempt)
        k = rng.randrange(1, 39)
        token = CancelToken()

        def progress(s, n, k=k, token=token):
            if s >= k:
                token.cancel()

        with pytest.raises(Cancelled):
            link.upload(new, progress=progress, cancel=token)
        assert wire_bytes(link.download()) == wire_bytes(old)
        bad = list(new)
        k = rng.randrange(1, 40)
        bad[k] = bad[k].__class__(**{**bad[k].__dict__, "lat_deg": 95.0})
        with pytest.raises(MissionError, match="INVALID_PARAM5_X"):
            link.upload(bad)
        assert wire_bytes(link.download()) == wire_bytes(old)
