"""`vehicle-sim reproduce` run as a process: its JSON has every experiment in every mode, its
plots are figs. 5 to 12, its table names the paper's figures, and an unusable plot directory is
a clear error.
"""

import json
import os
import subprocess
import sys

import pytest

from vehicle_sim.experiments.reproduce import experiments, format_table

CLI = [sys.executable, "-m", "vehicle_sim.cli"]


@pytest.fixture(scope="module")
def json_report(tmp_path_factory):
    plots = tmp_path_factory.mktemp("plots")
    out = subprocess.run([*CLI, "reproduce", "--json", "--plots", str(plots)],
                         capture_output=True, text=True, timeout=240, check=True)
    return json.loads(out.stdout), plots


def test_json_has_every_experiment_in_every_mode_and_a_real_time_factor(json_report):
    report, _ = json_report
    assert report["real_time_factor"] > 1.0
    for exp in experiments():
        entry = report[exp.key]
        assert entry["parameters"] == exp.params
        for ctrl in ("paper", "feedforward"):
            for sensing in ("ideal", "full"):
                f = entry["figures"][ctrl][sensing]
                assert f["position_error_m"]["mean"] > 0
                assert f["position_error_m"]["rms"] >= f["position_error_m"]["mean"]
                assert "theta_d_max_step_deg" in f and "speed_error_mps" in f
                assert f["hover_after"]["position_error_m"]["mean"] > 0
    circle = report["geocentric_circle"]["figures"]["feedforward"]["ideal"]
    assert circle["heading_error_deg"]["mean"] < 2.0
    assert "estimation_error_m" in report["line_cos"]["figures"]["paper"]["full"]
    assert "altitude_error_m" in report["altitude_change"]["figures"]["paper"]["ideal"]


def test_plots_in_the_style_of_figs_5_to_12(json_report):
    _, plots = json_report
    names = sorted(os.listdir(plots))
    assert names == ["fig05_ramps.png", "fig06_line_cos.png", "fig07_error_per_ramp.png",
                     "fig08_theta_d_per_ramp.png", "fig09_error_per_talter.png",
                     "fig10_altitude_change.png", "fig11_geocentric_circle.png",
                     "fig12_circle_error.png"]
    for n in names:
        with open(plots / n, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_unusable_plot_dir_is_a_clear_error():
    out = subprocess.run([*CLI, "reproduce", "--plots", "/proc/forbidden/x"],
                         capture_output=True, text=True, timeout=240)
    assert out.returncode == 2
    assert "error" in out.stderr and "Traceback" not in out.stderr
    assert "/proc/forbidden/x" in out.stderr


def test_table_output(json_report):
    report, _ = json_report
    table = format_table(report)
    for exp in experiments():
        assert exp.key in table
    assert "(paper, Table 1: 1.06 m)" in table and "real-time factor" in table
