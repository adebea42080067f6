"""The ground station takes a COMMAND_ACK frame seen again soon (the same bytes, sequence number
included) for a repeat: the vehicle's answer to a resend or a network duplicate, never the next
call's answer. A vehicle that restarted numbers its frames from 0 again: its new ACK may repeat
an old one's bytes, and is an answer all the same."""

import socket
import threading

from pymavlink import mavutil  # noqa: E402

from gcs.client import VehicleLink  # noqa: E402
from vehicle_sim.harness import free_udp_port

M = mavutil.mavlink
SYSID = 9
COMMAND = M.MAV_CMD_DO_SET_MISSION_CURRENT


class RestartingVehicle(threading.Thread):
    """Answers every COMMAND_LONG with one fixed ACK frame (as vehicle-sim repeats the ACK frame
    of a command it ran); ``boot()`` sends heartbeats numbered from 0, as after a restart."""

    def __init__(self, gcs_port: int) -> None:
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.05)
        self.gcs = ("127.0.0.1", gcs_port)
        self.mav = M.MAVLink(None, srcSystem=SYSID, srcComponent=1)
        self.ack = b""
        self.commands = 0
        self.running = True

    def boot(self, heartbeats: int) -> None:
        self.mav.seq = 0
        self.heartbeats(heartbeats)
        self.ack = self.mav.command_ack_encode(COMMAND, M.MAV_RESULT_ACCEPTED, 0, 0, 255,
                                               190).pack(self.mav)
        self.mav.seq = (self.mav.seq + 1) % 256

    def heartbeats(self, n: int) -> None:
        for _ in range(n):
            self.sock.sendto(self.mav.heartbeat_encode(
                M.MAV_TYPE_QUADROTOR, M.MAV_AUTOPILOT_PX4, 0, 0, M.MAV_STATE_STANDBY)
                .pack(self.mav), self.gcs)
            self.mav.seq = (self.mav.seq + 1) % 256

    def run(self) -> None:
        parser = M.MAVLink(None)
        while self.running:
            try:
                data, _ = self.sock.recvfrom(4096)
            except TimeoutError:
                continue
            for msg in parser.parse_buffer(data) or []:
                if msg.get_type() == "COMMAND_LONG":
                    self.commands += 1
                    self.sock.sendto(self.ack, self.gcs)


def test_a_restarted_vehicles_ack_repeating_an_old_ones_bytes_is_an_answer():
    port = free_udp_port()
    fake = RestartingVehicle(port)
    link = VehicleLink(f"udpin:127.0.0.1:{port}", target_sysid=SYSID)
    try:
        fake.start()
        fake.boot(50)
        link.connect(5.0)
        assert link.command(COMMAND, 0, retries=1, timeout_s=0.5) == M.MAV_RESULT_ACCEPTED
        fake.heartbeats(10)                  # its telemetry goes on, then it restarts:
        fake.boot(50)                        # the same 50 frames, the same ACK bytes
        link.wait_until(lambda s: True, wall_s=1.0)
        assert link.command(COMMAND, 0, retries=1, timeout_s=0.5) == M.MAV_RESULT_ACCEPTED
        assert link.last_command_tries == 1
    finally:
        fake.running = False
        link.close()
        fake.join(2)
