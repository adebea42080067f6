"""Third-party client test: MAVProxy 1.8.75's ``signing setup PASSPHRASE`` provisions
`vehicle-sim` (SETUP_SIGNING with SHA-256 of the passphrase), after which the vehicle signs
with that key and `gcs` obeys it with the same passphrase in a key file, and not without."""

from __future__ import annotations

import time

import pytest

from flightplan.signing import Verifier, key_from_passphrase
from tests.loopback.gcs.test_cli_errors import run_gcs
from tests.loopback.interop.test_mavproxy import MavProxy
from vehicle_sim.harness import Gcs, mavutil, vehicle_process

M = mavutil.mavlink
PASSPHRASE = "mavproxy-set-me-up"

pytestmark = pytest.mark.timeout(120)


def test_mavproxy_signing_setup_provisions_the_vehicle(tmp_path):
    key = key_from_passphrase(PASSPHRASE)
    key_file = tmp_path / "phrase.txt"
    key_file.write_text(PASSPHRASE + "\n")
    with vehicle_process(speed=10.0, ports=2, seed=41) as (_, (port_mp, port_watch)):
        watch = Gcs(port_watch)
        mp = MavProxy(port_mp, tmp_path)
        try:
            mp.out.expect("Detected vehicle 1:1", 20.0)
            mark = mp.send("module load signing")
            mark = mp.send(f"signing setup {PASSPHRASE}")
            mp.out.expect("Sent secret_key", 10.0, mark)
            check = Verifier(key, 0)
            deadline = time.monotonic() + 10
            signed_ok = 0
            while signed_ok < 10 and time.monotonic() < deadline:
                m = watch.wait(["HEARTBEAT", "ATTITUDE", "SYS_STATUS"], 2)
                if m is not None and check.check(bytes(m.get_msgbuf())) is None \
                        and m.get_msgbuf()[2] & M.MAVLINK_IFLAG_SIGNED:
                    signed_ok += 1
            assert signed_ok == 10, "the vehicle does not sign with MAVProxy's key"
        finally:
            mp.close()
            watch.close()
        url = f"udpin:127.0.0.1:{port_mp}"
        out = run_gcs("param", "get", "MAV_SYS_ID", "--connect", url,
                      "--signing-key-file", str(key_file))
        assert out.returncode == 0, out.stdout + out.stderr
        out = run_gcs("param", "get", "MAV_SYS_ID", "--connect", url, "--timeout", "5")
        assert out.returncode == 3, out.stdout + out.stderr
        assert "signs its messages" in out.stderr
