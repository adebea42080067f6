"""The install split (issue 17): ``pip install quad-trajectory`` gives flightplan and gcs; the
simulator, sweeps and the TUI's web face need their extra, and say so when it is missing.

``make test-gcs`` runs this file with flightplan's and gcs's tests in a fresh venv holding
``pip install .`` alone (``QT_BASE_INSTALL=1``); the full suite runs it in the dev venv, where
the extras' absence is made by blocking their modules in a fresh interpreter.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from flightplan.extras import DIST_NAME, EXTRA_MODULES, missing_extra

try:
    import tomllib
except ImportError:                      # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

ROOT = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
ALL_EXTRA_MODULES = sorted({m for mods in EXTRA_MODULES.values() for m in mods})
BASE_INSTALL = os.environ.get("QT_BASE_INSTALL") == "1"

# a fresh interpreter in which no extra's module can be imported (as after `pip install .`)
_BLOCK = f"import sys\nfor _m in {ALL_EXTRA_MODULES!r}:\n    sys.modules[_m] = None\n"


def _requirement_modules(req: str) -> set[str]:
    """The top-level modules a requirement line installs: its name as an import name, and
    each of its own extras that names a module of its own (``dask[distributed]``)."""
    m = re.match(r"\s*([A-Za-z0-9_.-]+)\s*(?:\[([^\]]*)\])?", req)
    assert m, req
    names = {m.group(1).lower().replace("-", "_")}
    names |= {e.strip() for e in (m.group(2) or "").split(",") if e.strip()}
    return names


def _run(code: str, *args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-c", code, *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def test_each_extra_names_the_modules_its_requirements_install():
    extras = PROJECT["optional-dependencies"]
    for extra, modules in EXTRA_MODULES.items():
        got = set().union(*(_requirement_modules(r) for r in extras[extra]))
        assert got == set(modules), extra
    assert extras["all"] == [f"{DIST_NAME}[{','.join(sorted(EXTRA_MODULES))}]"]
    assert {"test", "docs"} <= set(extras)


def test_the_base_install_holds_no_module_of_an_extra():
    base = set().union(*(_requirement_modules(r) for r in PROJECT["dependencies"]))
    assert base & set(ALL_EXTRA_MODULES) == set()
    assert {"numpy", "pymavlink", "textual", "pymap3d", "geographiclib", "matplotlib",
            "pyulog"} <= base


def test_every_gcs_and_flightplan_module_imports_without_the_extras():
    probe = _BLOCK + (
        "import importlib, json, pkgutil\n"
        "names = []\n"
        "for top in ('flightplan', 'gcs'):\n"
        "    pkg = importlib.import_module(top)\n"
        "    names.append(top)\n"
        "    for info in pkgutil.walk_packages(pkg.__path__, top + '.'):\n"
        "        importlib.import_module(info.name)\n"
        "        names.append(info.name)\n"
        "print(json.dumps(names))\n")
    r = _run(probe)
    assert r.returncode == 0, r.stderr
    names = json.loads(r.stdout.strip().splitlines()[-1])
    assert {"gcs.tui.web", "gcs.tui.app", "gcs.cli.parser", "gcs.analysis.report",
            "flightplan.mission"} <= set(names)


def test_missing_extra_names_what_is_absent_and_the_pip_line(monkeypatch):
    monkeypatch.setitem(sys.modules, "numba", None)
    monkeypatch.setitem(sys.modules, "scipy", None)
    msg = missing_extra("sim", ["numba", "scipy"])
    assert msg == ("needs the [sim] extra (numba, scipy are not installed): "
                   "pip install 'quad-trajectory[sim]'")
    monkeypatch.setitem(sys.modules, "textual_serve", None)
    assert missing_extra("web") == ("needs the [web] extra (textual_serve is not installed): "
                                    "pip install 'quad-trajectory[web]'")
    with pytest.raises(ValueError, match="no module 'numpy'"):
        missing_extra("sim", ["numpy"])


SIM_LINE = ("vehicle-sim: error: needs the [sim] extra (numba, filterpy, scipy are not "
            "installed): pip install 'quad-trajectory[sim]'\n")


@pytest.mark.parametrize("argv", [[], ["sweep", "missions/none.toml"]])
def test_vehicle_sim_without_the_sim_extra_exits_2_naming_it(argv):
    r = _run(_BLOCK + "from vehicle_sim.cli import main\nsys.exit(main(sys.argv[1:]))", *argv)
    assert (r.returncode, r.stderr, r.stdout) == (2, SIM_LINE, "")


@pytest.mark.skipif(missing_extra("sim") is not None, reason="the [sim] extra is checked first")
def test_vehicle_sim_sweep_without_the_sweep_extra_exits_2_naming_it():
    code = ("import sys\nfor _m in ('pyarrow', 'distributed'):\n    sys.modules[_m] = None\n"
            "from vehicle_sim.cli import main\nsys.exit(main(sys.argv[1:]))")
    r = _run(code, "sweep", "spec.toml", "--dask", "tcp://127.0.0.1:1")
    assert (r.returncode, r.stderr) == (2, "vehicle-sim: error: needs the [sweep] extra "
                                           "(pyarrow, distributed are not installed): pip "
                                           "install 'quad-trajectory[sweep]'\n")


def test_gcs_tui_web_without_the_web_extra_exits_2_naming_it():
    r = _run(_BLOCK + "from gcs.cli import main\nsys.exit(main(sys.argv[1:]))",
             "tui", "--web", "8000", "--connect", "udpin:127.0.0.1:1")
    assert (r.returncode, r.stderr) == (2, "gcs tui: error: --web: needs the [web] extra "
                                           "(textual_serve is not installed): pip install "
                                           "'quad-trajectory[web]'\n")


@pytest.mark.skipif(not BASE_INSTALL, reason="QT_BASE_INSTALL=1: `make test-gcs`'s venv only")
def test_base_install_really_lacks_every_extra_and_its_scripts_say_so(tmp_path):
    """In `make test-gcs`'s venv: nothing of an extra installed, and the installed scripts (not
    this checkout's modules) run from elsewhere: ``gcs`` works, ``vehicle-sim`` names [sim]."""
    for extra in EXTRA_MODULES:
        assert missing_extra(extra) is not None, extra
    bindir = Path(sys.executable).parent
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run([str(bindir / "vehicle-sim")], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=60)
    assert (r.returncode, r.stderr) == (2, SIM_LINE)
    r = subprocess.run([str(bindir / "gcs"), "plan", str(ROOT / "missions" / "line_100m.toml")],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(bindir / "python"), "-c",
                        "import gcs, importlib.resources as r; print(gcs.__file__); "
                        "print(r.files('gcs.tui').joinpath('app.tcss').is_file())"],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=60)
    where, has_css = r.stdout.split()
    assert not Path(where).is_relative_to(ROOT / "gcs") and has_css == "True", r.stdout
