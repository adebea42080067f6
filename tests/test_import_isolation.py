"""Imports run one way: vehicle_sim -> flightplan <- gcs (issue 8).

Each check runs a fresh interpreter, so modules the test session already loaded do not count;
the three interpreters start together (``probes``), not one after the other.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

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


# package -> the top-level modules importing it must not load
FORBIDDEN = {
    "gcs": {"vehicle_sim", "numba", "filterpy"},
    "flightplan": {"vehicle_sim", "gcs", "numba", "filterpy", "socket"},
    "vehicle_sim": {"gcs"},
}


@pytest.fixture(scope="module")
def probes() -> dict[str, dict]:
    """Import every module of each package of ``FORBIDDEN`` in its own fresh interpreter, all
    at once; per package the modules imported and the forbidden ones that got loaded."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    procs = {
        package: subprocess.Popen(
            [sys.executable, "-c", _PROBE.format(package=package, forbidden=sorted(forbidden))],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        for package, forbidden in FORBIDDEN.items()}
    results = {}
    for package, proc in procs.items():
        out, err = proc.communicate(timeout=120)
        assert proc.returncode == 0, err
        results[package] = json.loads(out.strip().splitlines()[-1])
    return results


def test_every_gcs_module_loads_without_the_simulator_numba_or_filterpy(probes):
    res = probes["gcs"]
    assert FORBIDDEN["gcs"] == {"vehicle_sim", "numba", "filterpy"}
    assert "gcs.plan.mission" in res["imported"] and "gcs.cli" in res["imported"]
    assert res["bad"] == [], f"importing gcs loaded: {res['bad']}"


def test_flightplan_imports_neither_side_nor_numba_filterpy_or_sockets(probes):
    res = probes["flightplan"]
    assert FORBIDDEN["flightplan"] == {"vehicle_sim", "gcs", "numba", "filterpy", "socket"}
    assert "flightplan.mission" in res["imported"]
    assert "flightplan.trajectory" in res["imported"]
    assert res["bad"] == [], f"importing flightplan loaded: {res['bad']}"


def test_no_vehicle_sim_module_imports_gcs(probes):
    res = probes["vehicle_sim"]
    assert FORBIDDEN["vehicle_sim"] == {"gcs"}
    assert "vehicle_sim.process" in res["imported"]
    assert res["bad"] == [], f"importing vehicle_sim loaded: {res['bad']}"
