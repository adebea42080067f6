"""Benchmark: the mission file parsers and the feasibility check under hypothesis, at full size
(issue 10, "bad input"): 2000 examples per parser (``--examples``), the strategies of the
fast property tests (``tests/unit/gcs/test_formats_properties.py``,
``test_feasibility_properties.py``).

Every example must give a Mission (then its feasibility report and segment table, as ``gcs
plan`` shows them) or the formats' one clear error (``ValueError`` from the ``loads_*``
functions, ``MissionFileError`` from ``load``: exit 2 with one line); any other exception or
a malformed message is an error found.  The runs do not stop at an error: each is counted
and the first few are listed.  Writes the "reliability-parsers" section of
benchmarks/RESULTS.md and exits 1 if any error was found.

    .venv/bin/python benchmarks/bench_parsers.py [--examples 2000] [--only toml]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from results_md import markdown_table, write_section

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gcs.formats import MissionFileError, load  # noqa: E402
from gcs.formats.qgc_plan import loads_plan  # noqa: E402
from gcs.formats.toml_plan import loads_toml  # noqa: E402
from gcs.formats.wpl import loads_wpl  # noqa: E402
from gcs.plan.feasibility import check  # noqa: E402
from tests.unit.gcs import test_feasibility_properties as fp  # noqa: E402
from tests.unit.gcs import test_formats_properties as pp  # noqa: E402


def _load_bytes(args: tuple[bytes, str]) -> None:
    data, ext = args
    path = pp._TMP / f"bench{ext}"
    path.write_bytes(data)
    try:
        m = load(path)
    except MissionFileError as e:
        pp.assert_clear(e, f"{path}: ")
        return
    pp.cli_view(m)


def _feasible(m: Any) -> None:
    if m is not None:
        fp.assert_report(check(m), m)


def _segment_missions(args: tuple[Any, Any]) -> None:
    m, lim = args
    if m is not None:
        fp.assert_report(check(m, lim), m)


#: parser name -> (strategy, what to do with one example)
CASES: dict[str, tuple[st.SearchStrategy[Any], Callable[[Any], None]]] = {
    "toml: near-valid documents": (pp.TOML_INPUTS, lambda t: pp.outcome(lambda: loads_toml(t))),
    "toml: random text": (pp.random_toml_text(), lambda t: pp.outcome(lambda: loads_toml(t))),
    ".plan: near-valid documents": (pp.PLAN_INPUTS,
                                    lambda t: pp.outcome(lambda: loads_plan(t, "b"))),
    ".plan: random JSON and text": (pp.random_json_text(),
                                    lambda t: pp.outcome(lambda: loads_plan(t, "b"))),
    "wpl: near-valid texts": (st.tuples(pp.WPL_INPUTS, st.sampled_from([None, pp.HOME])),
                              lambda a: pp.outcome(lambda: loads_wpl(a[0], "b", a[1]))),
    "wpl: random text": (st.text(max_size=300), lambda t: pp.outcome(
        lambda: loads_wpl(t, "b", pp.HOME))),
    "load: any bytes, any extension": (st.tuples(
        st.one_of(st.binary(max_size=300), pp.TOML_INPUTS.map(str.encode),
                  pp.PLAN_INPUTS.map(str.encode), pp.WPL_INPUTS.map(str.encode)),
        st.sampled_from([".toml", ".plan", ".waypoints", ".txt", ".json", ""])), _load_bytes),
    "feasibility: segment missions": (st.tuples(fp.missions(), fp.LIMITS), _segment_missions),
    "feasibility: item missions": (fp.item_missions(), _feasible),
}


def run(name: str, n: int) -> dict[str, Any]:
    """``n`` examples of one case; the errors counted, not raised."""
    strategy, body = CASES[name]
    stats: dict[str, Any] = {"examples": 0, "errors": 0, "first": []}

    @settings(max_examples=n, derandomize=True, database=None, deadline=None,
              phases=[Phase.explicit, Phase.generate],
              suppress_health_check=list(HealthCheck))
    @given(strategy)
    def prop(x: Any) -> None:
        stats["examples"] += 1
        try:
            body(x)
        except Exception as e:  # noqa: BLE001 - every escape is an error found
            stats["errors"] += 1
            if len(stats["first"]) < 3:
                tb = traceback.extract_tb(e.__traceback__)[-1]
                stats["first"].append({"error": f"{type(e).__name__}: {str(e)[:300]}",
                                       "at": f"{tb.filename}:{tb.lineno}",
                                       "input": repr(x)[:500]})

    t0 = time.perf_counter()
    prop()
    stats["seconds"] = time.perf_counter() - t0
    return stats


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--examples", type=int, default=2000, help="examples per parser")
    ap.add_argument("--only", default="", help="run the cases whose name contains this")
    args = ap.parse_args()
    results = {}
    for name in CASES:
        if args.only and args.only not in name:
            continue
        r = results[name] = run(name, args.examples)
        print(f"{name:<34} {r['examples']:>7} examples  {r['errors']:>4} errors  "
              f"{r['seconds']:7.1f} s", flush=True)
        for f in r["first"]:
            print(f"    {f['error']}\n      at {f['at']}\n      input {f['input']}")
    errors = sum(r["errors"] for r in results.values())
    out = ROOT / "out" / "bench"
    out.mkdir(parents=True, exist_ok=True)
    (out / "parsers.json").write_text(json.dumps(results, indent=2))
    rows = [(name, r["examples"], r["errors"], f"{r['seconds']:.0f}")
            for name, r in results.items()]
    body = ("File parsers and feasibility check under hypothesis (`benchmarks/bench_parsers.py`,"
            f" {args.examples} examples per parser, derandomized): every input gives a mission "
            "or the formats' one clear error (exit 2 with one line), never a traceback.\n\n"
            + markdown_table(("parser", "examples run", "errors found", "time (s)"), rows)
            + f"\nTarget: 0 errors found; {errors} found.\n")
    print(f"wrote {write_section('reliability-parsers', body)}")
    return 0 if errors == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
