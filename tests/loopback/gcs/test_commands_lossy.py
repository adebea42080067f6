"""Commands through 30 % loss each way (``gcs.netem.LossyProxy``): each one executed exactly
once, resends and duplicates recognised by the vehicle, and nearly all acknowledged within
three retries when every transmission goes twice as the same frame. Each command is a camera
shot with its own command identity, counted as images on a second, direct link of the vehicle.
The full 1000-command campaign: ``benchmarks/bench_commands.py``."""

import threading
import time

from pymavlink import mavutil  # noqa: E402

from gcs.client import VehicleLink  # noqa: E402
from gcs.netem.proxy import Impairment, LossyProxy  # noqa: E402
from vehicle_sim.harness import Gcs, free_udp_port, vehicle_process

M = mavutil.mavlink
COMMANDS = 50


def _count_images(gcs: Gcs, indices: list, stop: threading.Event) -> None:
    while not stop.is_set():
        m = gcs.conn.recv_match(type="CAMERA_IMAGE_CAPTURED", blocking=True, timeout=0.1)
        if m is not None:
            indices.append(m.image_index)


def test_commands_through_30_percent_loss_run_exactly_once():
    gcs_port = free_udp_port()
    lossy = Impairment(loss=0.3)
    indices: list[int] = []
    tries: list[int] = []
    stop = threading.Event()
    with LossyProxy(0, ("127.0.0.1", gcs_port), up=lossy, down=lossy, seed=4) as proxy, \
            vehicle_process("--udp-out", f"127.0.0.1:{proxy.port}", speed=1.0,
                            ports=1) as (_, ports):
        direct = Gcs(ports[0])
        reader = threading.Thread(target=_count_images, args=(direct, indices, stop))
        reader.start()
        link = VehicleLink(f"udpin:127.0.0.1:{gcs_port}")
        try:
            link.connect(timeout_s=30)
            for i in range(COMMANDS):
                link.command(M.MAV_CMD_DO_DIGICAM_CONTROL, 0, 0, 0, 0, 1, i + 1, 0,
                             retries=12, timeout_s=0.3, copies=2)
                tries.append(link.last_command_tries)
            deadline = time.monotonic() + 5
            while len(indices) < COMMANDS and time.monotonic() < deadline:
                time.sleep(0.05)
            time.sleep(0.5)                      # a late second execution would show here
        finally:
            link.close()
            stop.set()
            reader.join(timeout=2)
            direct.close()
        stats = proxy.stats()
    assert stats.up.dropped > 0 and stats.down.dropped > 0
    # every command answered (so each ran at least once) and one image each: exactly once
    assert sorted(indices) == list(range(COMMANDS))
    assert sum(1 for t in tries if t <= 4) >= 0.95 * COMMANDS
