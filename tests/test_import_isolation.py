"""Imports run one way: vehicle_sim -> flightplan <- gcs (issue 8).

Each check runs a fresh interpreter, so modules the test session already loaded do not count.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_PROBE = """
import importlib, json, pkgutil, sys
pkg = importlib.import_module({package!r})
names = [pkg.__name__]
for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
    importlib.import_module(info.name)
    names.append(info.name)
bad = sorted(m for m in sys.modules if m.split(".")[0] in {forbidden!r})
print(json.dumps({{"imported": names, "bad": bad}}))
"""


def _probe(package: str, forbidden: set[str]) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    code = _PROBE.format(package=package, forbidden=sorted(forbidden))
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_every_gcs_module_loads_without_the_simulator_numba_or_filterpy():
    res = _probe("gcs", {"vehicle_sim", "numba", "filterpy"})
    assert "gcs.plan.mission" in res["imported"] and "gcs.cli" in res["imported"]
    assert res["bad"] == [], f"importing gcs loaded: {res['bad']}"


def test_flightplan_imports_neither_side_nor_numba_filterpy_or_sockets():
    res = _probe("flightplan", {"vehicle_sim", "gcs", "numba", "filterpy", "socket"})
    assert "flightplan.mission" in res["imported"]
    assert "flightplan.trajectory" in res["imported"]
    assert res["bad"] == [], f"importing flightplan loaded: {res['bad']}"


def test_no_vehicle_sim_module_imports_gcs():
    res = _probe("vehicle_sim", {"gcs"})
    assert "vehicle_sim.process" in res["imported"]
    assert res["bad"] == [], f"importing vehicle_sim loaded: {res['bad']}"
