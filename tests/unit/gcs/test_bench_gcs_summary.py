"""bench_gcs's summary line names every figure worse than the paper's, not only "N of N met"."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "benchmarks"))
import bench_gcs  # noqa: E402


def _flight(conditions, paper, **figures):
    return {"completed": True, "conditions": conditions, "paper": paper, "tracking_rms_m": 0.26,
            "path_rms_m": 0.22, "heading_mean_deg": None, **figures}


@pytest.fixture
def results():
    line, alt = dict(bench_gcs.CALM)["line_100m"], dict(bench_gcs.CALM)["altitude_change"]
    return {"line_100m/mission": _flight("calm", line, pos_mean_m=0.247, speed_mean_mps=0.191),
            "altitude_change/offboard": _flight("calm", alt, alt_mean_m=0.0859,
                                                vz_mean_mps=0.0763)}


def test_summary_names_the_figures_worse_than_the_papers(results):
    checks = bench_gcs.gcs_checks(results)
    assert all(c[3] for c in checks)                 # every threshold met ...
    body = bench_gcs.results_markdown(results, checks)
    summary = [line for line in body.splitlines() if line.startswith("Thresholds")]
    assert len(summary) == 1
    s = summary[0]
    assert f"{len(checks)} of {len(checks)} met" in s
    # ... and yet two figures are worse than the paper's: both named, with both values
    assert "2 figures worse than the paper's" in s
    assert "line_100m/mission speed (m/s) 0.191 against 0.12 (+59 %)" in s
    assert "altitude_change/offboard climb (m/s) 0.0763 against 0.04 (+91 %)" in s
    assert "position" not in s and "altitude (m)" not in s      # those are better


def test_summary_says_so_when_nothing_is_worse(results):
    results["line_100m/mission"]["speed_mean_mps"] = 0.1
    results["altitude_change/offboard"]["vz_mean_mps"] = 0.04
    line = bench_gcs.summary_line(results, bench_gcs.gcs_checks(results))
    assert line.endswith("met; no figure worse than the paper's.")
