"""MAVLink 2 on every link, chosen in one place: ``flightplan/__init__`` sets MAVLINK20, which
pymavlink's ``mavutil`` reads when first imported, and both packages import it first."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_PROBE = ("import importlib, sys; importlib.import_module(sys.argv[1]); "
          "from pymavlink import mavutil; print(mavutil.mavlink.WIRE_PROTOCOL_VERSION)")


@pytest.mark.parametrize("module", ["gcs.link.constants", "vehicle_sim.mavlink.commands"])
def test_a_fresh_process_speaks_mavlink2_without_the_variable_set(module):
    env = {k: v for k, v in os.environ.items() if k != "MAVLINK20"}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    out = subprocess.run([sys.executable, "-c", _PROBE, module], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "2.0"


def test_the_variable_is_set_in_one_place():
    setter = re.compile(r"""os\.environ\[["']MAVLINK20["']\]\s*=|setdefault\(["']MAVLINK20""")
    places = [p.relative_to(ROOT).as_posix()
              for top in ("flightplan", "vehicle_sim", "gcs", "tests", "benchmarks")
              for p in sorted((ROOT / top).rglob("*.py")) if setter.search(p.read_text())]
    assert places == ["flightplan/__init__.py"]
