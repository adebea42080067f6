"""The loopback harness's port allocation: ports of one xdist worker's own block, below the
kernel's ephemeral range, never handed out twice by one process, never one in use."""

import socket

from vehicle_sim import harness


def test_ports_are_in_this_workers_block_and_below_the_ephemeral_range(monkeypatch):
    monkeypatch.delenv("HARNESS_PORT_SLOT", raising=False)
    monkeypatch.setattr(harness, "_next_port", [])
    for worker, index in (("gw0", 0), ("gw1", 1), ("gw3", 3), ("master", 0)):
        monkeypatch.setenv("PYTEST_XDIST_WORKER", worker)
        lo = harness.PORT_BASE + index * harness.PORT_BLOCK
        ports = [harness.free_udp_port() for _ in range(5)]
        assert all(lo <= p < lo + harness.PORT_BLOCK for p in ports), (worker, ports)
        assert max(ports) < 32768


def test_a_process_never_hands_out_a_port_twice_and_skips_ports_in_use(monkeypatch):
    monkeypatch.delenv("HARNESS_PORT_SLOT", raising=False)
    monkeypatch.setenv("PYTEST_XDIST_WORKER", "gw2")
    monkeypatch.setattr(harness, "_next_port", [7])
    lo = harness.PORT_BASE + 2 * harness.PORT_BLOCK
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as held:
        held.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as pymavlink's udpin
        held.bind(("127.0.0.1", lo + 8))
        ports = [harness.free_udp_port() for _ in range(3)]
    assert ports[0] == lo + 7 and lo + 8 not in ports and len(set(ports)) == 3


def test_a_port_slot_moves_every_worker_two_blocks_on_per_slot(monkeypatch):
    monkeypatch.setattr(harness, "_next_port", [])
    for slot, worker, index in (("3", "gw0", 6), ("3", "gw1", 7), ("7", "gw1", 15)):
        monkeypatch.setenv("HARNESS_PORT_SLOT", slot)
        monkeypatch.setenv("PYTEST_XDIST_WORKER", worker)
        lo = harness.PORT_BASE + index * harness.PORT_BLOCK
        ports = [harness.free_udp_port() for _ in range(3)]
        assert all(lo <= p < lo + harness.PORT_BLOCK for p in ports), (slot, worker, ports)
        assert max(ports) < 32768
