"""The paper's section VII simulations, re-run: `vehicle-sim reproduce`.

Experiments (each in both controller modes, with ideal sensing as the paper's Matlab/Simulink
simulations and with full sensing: estimator in the loop, GPS noise and 500 ms delay):

* ``line_<ramp>``: 100 m 1D flight at v_cr = 5 m/s, t_alter = 6 s, for every ramp of Fig. 5
  (Table 1, Figs. 6-8): mean absolute position error, mean speed error, largest step of theta_d
  between two controller cycles.
* ``talter_<s>``: the same flight with the cos ramp and t_alter from 2 s to 12 s (Fig. 9).
* ``altitude_change``: a 30 m climb with the x^2 ramp at 3 m/s, 3 s start and 6 s stop ramp
  (Fig. 10): mean altitude and vertical-speed error.
* ``geocentric_circle``: one turn of a 25 m circle at 5 m/s with an 18 s cos ramp, nose on the
  centre (Figs. 11-12): position error and mean heading error to the centre.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

import numpy as np

from flightplan.trajectory import RAMP_TYPES, Trajectory, TrajectoryBuilder, get_ramp
from vehicle_sim.experiments.scenario import Scenario, SimResult, run_scenario

ALT_M = 10.0                      # flights start hovering 10 m above home
T_ALTER_SWEEP_S = (2.0, 4.0, 6.0, 8.0, 10.0, 12.0)
CONTROLLERS = ("paper", "feedforward")
SENSINGS = ("ideal", "full")
PAPER_TABLE1_M = {"jump": 1.06, "x": 0.32, "x3": 0.33, "-x2": 0.33, "x2": 0.33, "cos": 0.32}


@dataclass(frozen=True)
class Experiment:
    """One flight of section VII with its parameters."""

    key: str
    kind: str
    params: dict

    def trajectory(self) -> Trajectory:
        p = self.params
        start = (0.0, 0.0, -ALT_M)
        if self.kind == "line":
            b = TrajectoryBuilder(start, v_cr_mps=p["v_cr_mps"], ramp=p["ramp"],
                                  t_alter_s=p["t_alter_s"])
            return b.line_by(p["length_m"], 0.0, 0.0).build()
        if self.kind == "altitude":
            b = TrajectoryBuilder(start, climb_rate_mps=p["climb_rate_mps"], ramp=p["ramp"],
                                  t_alter_up_s=p["t_alter_up_s"],
                                  t_alter_down_s=p["t_alter_down_s"])
            return b.line_by(0.0, 0.0, p["climb_m"]).build()
        if self.kind == "circle":
            r = p["radius_m"]
            # start on the circle, south of the centre, facing it (north)
            b = TrajectoryBuilder(start, yaw_rad=0.0, v_cr_mps=p["v_cr_mps"], ramp=p["ramp"],
                                  t_alter_s=p["t_alter_s"])
            return b.circle((r, 0.0), turns=p["turns"], dir=p["dir"], geocentric=True).build()
        raise ValueError(f"kind: unknown experiment kind {self.kind!r}")


def experiments() -> list[Experiment]:
    """All experiments of the reproduction, in table order."""
    out = [Experiment(f"line_{r}", "line", {"length_m": 100.0, "v_cr_mps": 5.0, "ramp": r,
                                             "t_alter_s": 6.0}) for r in RAMP_TYPES]
    out += [Experiment(f"talter_{t:g}s", "line", {"length_m": 100.0, "v_cr_mps": 5.0,
                                                    "ramp": "cos", "t_alter_s": t})
            for t in T_ALTER_SWEEP_S]
    out.append(Experiment("altitude_change", "altitude",
                          {"climb_m": 30.0, "climb_rate_mps": 3.0, "ramp": "x2",
                           "t_alter_up_s": 3.0, "t_alter_down_s": 6.0}))
    out.append(Experiment("geocentric_circle", "circle",
                          {"radius_m": 25.0, "v_cr_mps": 5.0, "ramp": "cos", "t_alter_s": 18.0,
                           "turns": 1.0, "dir": 1}))
    return out


def _stats(e: np.ndarray) -> dict:
    return {"mean": float(np.mean(e)), "rms": float(np.sqrt(np.mean(e**2))),
            "max": float(np.max(e))}


def figures(exp: Experiment, res: SimResult) -> dict:
    """The experiment's figures from one run, over the flight: from the start of S_d to its
    end. The hover at the end point after it (``t_post_s``) is reported apart, under
    ``hover_after``, and not averaged in. The largest theta_d step includes the steps into and
    out of the flight (the controller cycle before S_d starts and after it ends)."""
    m = res.during_trajectory(settle_s=0.0)
    t = res.t_s - res.t_traj0_s
    duration_s = float(res.scenario.trajectory.duration_s)
    hover = t > duration_s
    pos_err = res.position_error()[m]
    spd_err = res.speed_error()[m]
    theta_d = res.theta_d[m]
    idx = np.flatnonzero(m)
    theta_d_edges = res.theta_d[max(idx[0] - 1, 0):idx[-1] + 2]
    out = {
        "position_error_m": _stats(pos_err),
        "speed_error_mps": _stats(spd_err),
        "theta_d_max_step_deg": float(np.degrees(np.max(np.abs(np.diff(theta_d_edges))))),
        "theta_d_max_deg": float(np.degrees(np.max(np.abs(theta_d)))),
        "duration_s": duration_s,
    }
    if np.any(hover):
        out["hover_after"] = {"duration_s": float(t[hover][-1] - duration_s),
                              "position_error_m": _stats(res.position_error()[hover]),
                              "speed_error_mps": _stats(res.speed_error()[hover])}
    if exp.kind == "altitude":
        out["altitude_error_m"] = _stats(np.abs(res.true_pos[m, 2] - res.sd.pos_ned[m, 2]))
        out["vertical_speed_error_mps"] = _stats(np.abs(res.true_vel[m, 2]
                                                        - res.sd.vel_ned[m, 2]))
        if np.any(hover):
            out["hover_after"]["altitude_error_m"] = _stats(
                np.abs(res.true_pos[hover, 2] - res.sd.pos_ned[hover, 2]))
    if exp.kind == "circle":
        r = exp.params["radius_m"]
        centre = np.array([r, 0.0])
        rel = centre - res.true_pos[m, 0:2]
        bearing = np.arctan2(rel[:, 1], rel[:, 0])
        head_err = np.abs(np.degrees(np.angle(np.exp(1j * (res.true_euler[m, 2] - bearing)))))
        out["heading_error_deg"] = {"mean": float(head_err.mean()), "max": float(head_err.max())}
        radial = np.abs(np.linalg.norm(rel, axis=1) - r)
        out["radial_error_m"] = _stats(radial)
    if res.scenario.sensing == "full":
        out["estimation_error_m"] = _stats(res.estimation_error()[m])
        if np.any(hover):
            out["hover_after"]["estimation_error_m"] = _stats(res.estimation_error()[hover])
    return out


def run_all(seed: int = 1, keep: bool = False) -> tuple[dict, dict]:
    """Run every experiment in every mode. Returns (report, results by (key, ctrl, sensing))."""
    exps = experiments()
    # compile once outside the timing
    run_scenario(Scenario(exps[0].trajectory(), controller="paper", sensing="full", seed=seed,
                          t_pre_s=0.5, t_post_s=0.0))
    report: dict = {}
    results: dict = {}
    sim_s = 0.0
    wall0 = time.perf_counter()
    for exp in exps:
        traj = exp.trajectory()
        entry = {"kind": exp.kind, "parameters": dict(exp.params), "figures": {}}
        for c in CONTROLLERS:
            entry["figures"][c] = {}
            for s in SENSINGS:
                res = run_scenario(Scenario(traj, controller=c, sensing=s, seed=seed))
                sim_s += res.simulated_s
                entry["figures"][c][s] = figures(exp, res)
                if keep:
                    results[(exp.key, c, s)] = res
        if exp.kind == "line" and exp.params["ramp"] in PAPER_TABLE1_M \
                and exp.params["t_alter_s"] == 6.0:
            entry["paper_mean_position_error_m"] = PAPER_TABLE1_M[exp.params["ramp"]]
        report[exp.key] = entry
    wall = time.perf_counter() - wall0
    report["real_time_factor"] = sim_s / wall
    report["simulated_s"] = sim_s
    report["wall_s"] = wall
    return report, results


def format_table(report: dict) -> str:
    """Human-readable table of the report."""
    lines = []
    lines.append("figures over the flight (start to end of S_d); the hover at the end point "
                 "after it apart")
    hdr = (f"{'experiment':<20}{'ctrl':<12}{'sensing':<8}{'pos mean':>9}{'pos rms':>9}"
           f"{'spd mean':>9}{'dθd max':>9}  other figures")
    lines.append(hdr)
    lines.append("-" * len(hdr))
    for key, entry in report.items():
        if not isinstance(entry, dict):
            continue
        for c, by_s in entry["figures"].items():
            for s, f in by_s.items():
                extra = ""
                if "heading_error_deg" in f:
                    extra = f"heading {f['heading_error_deg']['mean']:.2f}°"
                if "altitude_error_m" in f:
                    extra = (f"alt {f['altitude_error_m']['mean']:.3f} m, "
                             f"vz {f['vertical_speed_error_mps']['mean']:.3f} m/s")
                if "estimation_error_m" in f:
                    extra += f" est {f['estimation_error_m']['rms']:.2f} m"
                if "hover_after" in f:
                    extra += f" (hover after: {f['hover_after']['position_error_m']['mean']:.3f} m)"
                lines.append(
                    f"{key:<20}{c:<12}{s:<8}{f['position_error_m']['mean']:>9.3f}"
                    f"{f['position_error_m']['rms']:>9.3f}{f['speed_error_mps']['mean']:>9.3f}"
                    f"{f['theta_d_max_step_deg']:>9.3f}  {extra.strip()}")
        if "paper_mean_position_error_m" in entry:
            lines.append(f"{'':<20}(paper, Table 1: {entry['paper_mean_position_error_m']:.2f} m)")
    lines.append("")
    lines.append(f"real-time factor: {report['real_time_factor']:.0f}x "
                 f"({report['simulated_s']:.0f} simulated s in {report['wall_s']:.1f} wall s)")
    return "\n".join(lines)


def write_plots(results: dict, out_dir: str) -> list[str]:
    """PNGs in the style of the paper's Figs. 5-12 (paper controller, ideal sensing, plus the
    feedforward mode where it helps to compare)."""
    import os

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(out_dir, exist_ok=True)
    written = []

    def save(fig, name, *axes):
        """Write ``fig`` as ``name``, with a legend and a grid on each of ``axes``."""
        for a in axes:
            a.legend()
            a.grid(True)
        path = os.path.join(out_dir, name)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)

    # Fig. 5: velocity ramps
    fig, ax = plt.subplots(figsize=(7, 4))
    t = np.linspace(0, 6.0, 300)
    for r in RAMP_TYPES:
        ramp = get_ramp(r)
        v = 5.0 * (np.ones_like(t) if ramp.is_step else ramp.r(t / 6.0))
        ax.plot(t, v, label=r)
    ax.set(xlabel="t [s]", ylabel="v [m/s]", title="Fig. 5: velocity ramps, 0 → 5 m/s, t_alter 6 s")
    save(fig, "fig05_ramps.png", ax)

    def tt(res):
        return res.t_s - res.t_traj0_s

    # Fig. 6: 1D flight with cos ramp
    res = results[("line_cos", "paper", "ideal")]
    fig, axs = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    axs[0].plot(tt(res), res.sd.pos_ned[:, 0], "--", label="x_d")
    axs[0].plot(tt(res), res.true_pos[:, 0], label="x_c")
    axs[0].set(ylabel="x [m]", title="Fig. 6: 100 m 1D flight, 6 s cos ramp, v_cr 5 m/s")
    axs[1].plot(tt(res), res.sd.vel_ned[:, 0], "--", label="ẋ_d")
    axs[1].plot(tt(res), res.true_vel[:, 0], label="ẋ_c")
    axs[1].set(xlabel="t [s]", ylabel="v [m/s]")
    save(fig, "fig06_line_cos.png", *axs)

    # Figs. 7 and 8: position error and theta_d per ramp
    fig7, ax7 = plt.subplots(figsize=(7, 4))
    fig8, ax8 = plt.subplots(figsize=(7, 4))
    for r in RAMP_TYPES:
        res = results[(f"line_{r}", "paper", "ideal")]
        ax7.plot(tt(res), res.position_error(), label=r)
        ax8.plot(tt(res), np.degrees(-res.theta_d), label=r)
    ax7.set(xlabel="t [s]", ylabel="|e| [m]", title="Fig. 7: position error per ramp")
    ax8.set(xlabel="t [s]", ylabel="θ_d [deg] (forward +)", title="Fig. 8: θ_d per ramp")
    save(fig7, "fig07_error_per_ramp.png", ax7)
    save(fig8, "fig08_theta_d_per_ramp.png", ax8)

    # Fig. 9: error per t_alter
    fig, ax = plt.subplots(figsize=(7, 4))
    for ta in T_ALTER_SWEEP_S:
        res = results[(f"talter_{ta:g}s", "paper", "ideal")]
        ax.plot(tt(res), res.position_error(), label=f"t_alter {ta:g} s")
    ax.set(xlabel="t [s]", ylabel="|e| [m]", title="Fig. 9: position error per t_alter (cos)")
    save(fig, "fig09_error_per_talter.png", ax)

    # Fig. 10: altitude change
    fig, axs = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for c, style in (("paper", "-"), ("feedforward", ":")):
        res = results[("altitude_change", c, "ideal")]
        axs[0].plot(tt(res), -res.true_pos[:, 2], style, label=f"z_c ({c})")
        axs[1].plot(tt(res), -res.true_vel[:, 2], style, label=f"ż_c ({c})")
    axs[0].plot(tt(res), -res.sd.pos_ned[:, 2], "k--", label="z_d")
    axs[1].plot(tt(res), -res.sd.vel_ned[:, 2], "k--", label="ż_d")
    axs[0].set(ylabel="altitude [m]", title="Fig. 10: altitude change, x² ramp, 3 m/s")
    axs[1].set(xlabel="t [s]", ylabel="climb [m/s]")
    save(fig, "fig10_altitude_change.png", *axs)

    # Figs. 11 and 12: geocentric circle and its error
    fig, ax = plt.subplots(figsize=(6, 6))
    res = results[("geocentric_circle", "paper", "ideal")]
    ax.plot(res.sd.pos_ned[:, 1], res.sd.pos_ned[:, 0], "k--", label="S_d")
    ax.plot(res.true_pos[:, 1], res.true_pos[:, 0], label="paper")
    resf = results[("geocentric_circle", "feedforward", "ideal")]
    ax.plot(resf.true_pos[:, 1], resf.true_pos[:, 0], ":", label="feedforward")
    idx = np.arange(0, len(res.t_s), 150)
    psi = res.true_euler[idx, 2]
    ax.quiver(res.true_pos[idx, 1], res.true_pos[idx, 0], np.sin(psi), np.cos(psi),
              scale=25, width=0.004, color="tab:red", label="heading")
    ax.plot([0], [25.0], "k+", ms=12)
    ax.set(xlabel="east [m]", ylabel="north [m]", aspect="equal",
           title="Fig. 11: geocentric circle, r 25 m, 18 s cos, 5 m/s")
    ax.legend(loc="upper right")
    ax.grid(True)
    save(fig, "fig11_geocentric_circle.png")
    fig, ax = plt.subplots(figsize=(7, 4))
    for c in CONTROLLERS:
        r_ = results[("geocentric_circle", c, "ideal")]
        ax.plot(tt(r_), r_.position_error(), label=c)
    ax.set(xlabel="t [s]", ylabel="|e| [m]", title="Fig. 12: position error, geocentric circle")
    save(fig, "fig12_circle_error.png", ax)
    return written


def main(json_out: bool, plots_dir: str | None, seed: int) -> int:
    """Run, print the table (or JSON) and write the plots; OSError for an unusable plot dir."""
    if plots_dir:
        import os

        try:
            os.makedirs(plots_dir, exist_ok=True)
        except OSError as exc:
            raise OSError(f"--plots: cannot create directory {plots_dir!r}: {exc.strerror}") \
                from exc
        if not os.access(plots_dir, os.W_OK):
            raise OSError(f"--plots: directory {plots_dir!r} is not writable")
    report, results = run_all(seed=seed, keep=plots_dir is not None)
    if json_out:
        print(json.dumps(report, indent=2))
    else:
        print(format_table(report))
    if plots_dir:
        paths = write_plots(results, plots_dir)
        if not json_out:
            print(f"plots: {len(paths)} PNGs in {plots_dir}")
    return 0

