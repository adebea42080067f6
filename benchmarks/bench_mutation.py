"""Mutation check of the controllers and the ramps: does a unit test notice a deleted term?

Each entry of ``MUTANTS`` deletes one term of ``vehicle_sim/autopilot/control.py`` (the
paper's trajectory controller of section VI.A/B, the feedforward controller, the 500 Hz
attitude/rate controller and the mixer) by a source-text replacement: a term multiplied away,
a factor dropped, a limit opened; ``RAMP_MUTANTS`` do the same to the velocity ramps of
Fig. 5 (``flightplan/trajectory/ramps.py``). Every mutant is applied to a temporary copy of the
packages (the real files are never edited), then the unit tests of that file
(``tests/unit/vehicle_sim/test_*control*.py``, ``tests/unit/flightplan/test_trajectory*.py``)
run against the copy with numba's JIT off (``NUMBA_DISABLE_JIT=1``: the same Python source, no
compile time), each run a fork of a process that imported pytest and numpy once. A mutant is
*caught* when at least one test fails, *survived* when all pass. The unmutated copy must pass
first.

Writes the "mutation" section of benchmarks/RESULTS.md (term -> the tests that caught it);
exits 1 if any term survived, 2 if a mutant no longer matches the source (the file changed:
update its entry) or the unmutated tests fail.

    .venv/bin/python benchmarks/bench_mutation.py [--only TEXT] [--list] [--no-write]
"""

from __future__ import annotations

import argparse
import importlib
import os
import shutil
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import NamedTuple

from results_md import markdown_table, write_section

ROOT = Path(__file__).resolve().parent.parent
CONTROL = Path("vehicle_sim/autopilot/control.py")
RAMPS = Path("flightplan/trajectory/ramps.py")
RUN_TIMEOUT_S = 300.0
# plugins the controller tests do not use (their start-up is most of a run's time)
NO_PLUGINS = ("no:cacheprovider", "no:xdist", "no:hypothesispytest", "no:textual-snapshot",
              "no:syrupy", "no:asyncio")


class Mutant(NamedTuple):
    """One deleted term: ``old`` (text occurring exactly once in its file) becomes ``new``."""

    name: str
    old: str
    new: str


P_LIMIT_TILT = ("    phi_d, theta_d, alpha = limit_tilt(phi_d, theta_d, g.alpha_max_rad)\n"
                "    thr = _clip(thr, g.thr_min_n, g.thr_max_n)\n")
F_LIMIT_TILT = ("    phi_d, theta_d, alpha = limit_tilt(phi_d, theta_d, g.alpha_max_rad)\n"
                "    if alpha > g.alpha_max_rad:\n")
NO_LIMIT = "    alpha = math.sqrt(phi_d * phi_d + theta_d * theta_d)\n"
P_THR_CLIP = ("    thr = _clip(thr, g.thr_min_n, g.thr_max_n)\n"
              "    zl = z_loss_factor(e_z, g.e_z_err_m)\n    phi_d *= zl")
F_THR_CLIP = ("    thr = _clip(thr, g.thr_min_n, g.thr_max_n)\n"
              "    # the paper's e_z")
I_X = "ctrl[I_XYZ] + asymmetric_integral_rate(d_x, vel[0], g.k_ih, g.k_il) * dt_s,\n"
I_Y = "ctrl[I_XYZ + 1] + asymmetric_integral_rate(d_y, vel[1], g.k_ih, g.k_il) * dt_s,\n"
I_Z = "ctrl[I_XYZ + 2] + asymmetric_integral_rate(e_z, climb_c, g.k_ih_z, g.k_il_z) * dt_s,\n"
PAD = "        "
PHI_PI = "phi_pi = math.sin(omega_psi) * g.k_p_xy * d + s_psi * i_x - c_psi * i_y"
THETA_PI = "theta_pi = math.cos(omega_psi) * g.k_p_xy * d + c_psi * i_x + s_psi * i_y"
PHI_D = "phi_d = phi_pi + (s_psi * vd_x - c_psi * vd_y) + (s_psi * ad_x - c_psi * ad_y)"
THETA_D = "theta_d = theta_pi + (c_psi * vd_x + s_psi * vd_y) + (c_psi * ad_x + s_psi * ad_y)"
THR = "thr = vp.mass_kg * GRAVITY_MPS2 + thr_pi + vd_z + ad_z"
TILT_COMP = "thr = thr / max(0.2, math.cos(euler[0]) * math.cos(euler[1]))"
F_ACMD = ("a_cmd[i] = sd[6 + i] + drag + kp[i] * e + kv[i] * (sd[3 + i] - vel[i])"
          " + ctrl[I_FF + i]")
F_CAP = "thr = min(thr, -fd / max(0.2, math.cos(phi_d) * math.cos(theta_d)))"
P_C = "p_c = _clip(dphi_c - sth * dpsi_c, -g.rate_max_radps, g.rate_max_radps)"
Q_C = ("q_c = _clip(cph * dtheta_c + sph * cth * dpsi_c, -g.pitch_rate_max_radps,\n"
       "                g.pitch_rate_max_radps)")
R_C = ("r_c = _clip(-sph * dtheta_c + cph * cth * dpsi_c, -g.yaw_rate_max_radps,\n"
       "                g.yaw_rate_max_radps)")
KP = ("kp = (g.rate_k_roll * g.rate_p_roll, g.rate_k_pitch * g.rate_p_pitch,\n"
      "          g.rate_k_yaw * g.rate_p_yaw)")
KI = ("ki = (g.rate_k_roll * g.rate_i_roll, g.rate_k_pitch * g.rate_i_pitch,\n"
      "          g.rate_k_yaw * g.rate_i_yaw)")
U_ROLL = "u_roll = kp[0] * ep + ctrl[I_RATE] - g.rate_k_roll * g.rate_d_roll * ctrl[ANG_ACC]"
U_PITCH = ("u_pitch = kp[1] * eq + ctrl[I_RATE + 1] - g.rate_k_pitch * g.rate_d_pitch"
           " * ctrl[ANG_ACC + 1]")
U_YAW = "u_yaw = kp[2] * er + ctrl[I_RATE + 2]"
I_RATE_UPD = ("ctrl[I_RATE + i] = _clip(ctrl[I_RATE + i] + _i_factor(errs[i]) * ki[i] * errs[i]"
              " * dt_s,\n                                 -RATE_INT_LIM, RATE_INT_LIM)")
I_RATE_LOOP = ("    # the integral takes this step's error after the torque (RateControl::update)\n"
               "    errs = (ep, eq, er)\n    for i in range(3):\n        " + I_RATE_UPD + "\n")
# from the D input to the torques: the integral's update moved ahead of it is the order before
# PX4's (this step's K I e dt in this step's torque)
TORQUE_PART = ("    if ctrl[D_VALID] != 0.0:\n"
               "        a_lp = dt_s / (dt_s + 1.0 / (2.0 * math.pi * DGYRO_CUTOFF_HZ))\n"
               "        for i in range(2):\n"
               "            raw = (rates[i] - ctrl[LAST_RATE + i]) / dt_s\n"
               "            ctrl[ANG_ACC + i] += a_lp * (raw - ctrl[ANG_ACC + i])\n"
               "    ctrl[LAST_RATE] = rates[0]\n    ctrl[LAST_RATE + 1] = rates[1]\n"
               "    ctrl[D_VALID] = 1.0\n    " + U_ROLL + "\n    " + U_PITCH + "\n    " + U_YAW
               + "\n")
D_LP = "ctrl[ANG_ACC + i] += a_lp * (raw - ctrl[ANG_ACC + i])"
D_RAW = "raw = (rates[i] - ctrl[LAST_RATE + i]) / dt_s"
D_KEEP = "    ctrl[LAST_RATE] = rates[0]\n    ctrl[LAST_RATE + 1] = rates[1]\n"
DTHRUST = "dthrust_du = 2.0 * kf * w_hover * (vp.rotor_speed_max_radps - vp.rotor_speed_min_radps)"
SCALE_RET = "return math.sqrt(2.0) * vp.arm_length_m * dthrust_du, 4.0 * vp.k_moment_m * dthrust_du"
TAUS = "tau_x, tau_y, tau_z = u_roll * s_rp, u_pitch * s_rp, u_yaw * s_yaw"
MIX_CALL = "mix(ctrl[THR], tau_x / vp.arm_length_m, tau_y / vp.arm_length_m, tau_z, vp, w_cmd)"


def _drop(text: str, term: str) -> str:
    if term not in text:
        raise ValueError(f"{term!r} not in {text!r}")
    return text.replace(term, "", 1)


MUTANTS: tuple[Mutant, ...] = (
    # --- the paper's controller, VI.A position control
    Mutant("paper d_x = cos(omega) d", "d_x = math.cos(omega) * d", "d_x = d"),
    Mutant("paper d_y = sin(omega) d", "d_y = math.sin(omega) * d", "d_y = 0.0 * d"),
    Mutant("paper omega_psi: psi_c", "omega_psi = psi_c - omega", "omega_psi = -omega"),
    Mutant("paper g(t): k_ih (moving away)", "return k_ih * d", "return k_il * d"),
    Mutant("paper g(t): k_il (approaching)", "return k_il * d", "return k_ih * d"),
    Mutant("paper I_x integration", I_X, I_X.replace(" * dt_s,", " * 0.0,")),
    Mutant("paper I_y integration", I_Y, I_Y.replace(" * dt_s,", " * 0.0,")),
    Mutant("paper I_z integration", I_Z, I_Z.replace(" * dt_s,", " * 0.0,")),
    Mutant("paper I_x limit", I_X + PAD + "                -g.i_xy_limit_rad, g.i_xy_limit_rad)",
           I_X + PAD + "                -1e9, 1e9)"),
    Mutant("paper I_y limit", I_Y + PAD + "-g.i_xy_limit_rad, g.i_xy_limit_rad)",
           I_Y + PAD + "-1e9, 1e9)"),
    Mutant("paper I_z limit", I_Z + PAD + "-g.i_z_limit_n, g.i_z_limit_n)",
           I_Z + PAD + "-1e9, 1e9)"),
    Mutant("paper phi^PI: k_p^xy d", PHI_PI,
           _drop(PHI_PI, "math.sin(omega_psi) * g.k_p_xy * d + ")),
    Mutant("paper phi^PI: sin(psi) I_x", PHI_PI, _drop(PHI_PI, " + s_psi * i_x")),
    Mutant("paper phi^PI: cos(psi) I_y", PHI_PI, _drop(PHI_PI, " - c_psi * i_y")),
    Mutant("paper theta^PI: k_p^xy d", THETA_PI,
           _drop(THETA_PI, "math.cos(omega_psi) * g.k_p_xy * d + ")),
    Mutant("paper theta^PI: cos(psi) I_x", THETA_PI, _drop(THETA_PI, " + c_psi * i_x")),
    Mutant("paper theta^PI: sin(psi) I_y", THETA_PI, _drop(THETA_PI, " + s_psi * i_y")),
    Mutant("paper thr^PI: k_p^z e_z", "thr_pi = g.k_p_z * e_z + i_z", "thr_pi = i_z"),
    Mutant("paper thr^PI: I_z", "thr_pi = g.k_p_z * e_z + i_z", "thr_pi = g.k_p_z * e_z"),
    # --- VI.B velocity and acceleration damping
    Mutant("paper VD_x: xdot_d", "g.k_v * (sd[3] - vel[0])", "g.k_v * (0.0 - vel[0])"),
    Mutant("paper VD_x: xdot_c", "g.k_v * (sd[3] - vel[0])", "g.k_v * (sd[3] - 0.0)"),
    Mutant("paper VD_y: ydot_d", "g.k_v * (sd[4] - vel[1])", "g.k_v * (0.0 - vel[1])"),
    Mutant("paper VD_y: ydot_c", "g.k_v * (sd[4] - vel[1])", "g.k_v * (sd[4] - 0.0)"),
    Mutant("paper AD_x: xddot_d", "g.k_a * (sd[6] - acc[0])", "g.k_a * (0.0 - acc[0])"),
    Mutant("paper AD_x: xddot_c", "g.k_a * (sd[6] - acc[0])", "g.k_a * (sd[6] - 0.0)"),
    Mutant("paper AD_y: yddot_d", "g.k_a * (sd[7] - acc[1])", "g.k_a * (0.0 - acc[1])"),
    Mutant("paper AD_y: yddot_c", "g.k_a * (sd[7] - acc[1])", "g.k_a * (sd[7] - 0.0)"),
    Mutant("paper VD_z: zdot_d", "g.k_v_z * (-sd[5] - climb_c)", "g.k_v_z * (0.0 - climb_c)"),
    Mutant("paper VD_z: zdot_c", "g.k_v_z * (-sd[5] - climb_c)", "g.k_v_z * (-sd[5] - 0.0)"),
    Mutant("paper AD_z: zddot_d", "g.k_a_z * (-sd[8] + acc[2])", "g.k_a_z * (0.0 + acc[2])"),
    Mutant("paper AD_z: zddot_c", "g.k_a_z * (-sd[8] + acc[2])", "g.k_a_z * (-sd[8] + 0.0)"),
    Mutant("paper phi_d: sin(psi) VD_x", PHI_D, _drop(PHI_D, "s_psi * vd_x ")),
    Mutant("paper phi_d: cos(psi) VD_y", PHI_D, _drop(PHI_D, "- c_psi * vd_y")),
    Mutant("paper phi_d: sin(psi) AD_x", PHI_D, _drop(PHI_D, "s_psi * ad_x ")),
    Mutant("paper phi_d: cos(psi) AD_y", PHI_D, _drop(PHI_D, "- c_psi * ad_y")),
    Mutant("paper theta_d: cos(psi) VD_x", THETA_D, _drop(THETA_D, "c_psi * vd_x + ")),
    Mutant("paper theta_d: sin(psi) VD_y", THETA_D, _drop(THETA_D, " + s_psi * vd_y")),
    Mutant("paper theta_d: cos(psi) AD_x", THETA_D, _drop(THETA_D, "c_psi * ad_x + ")),
    Mutant("paper theta_d: sin(psi) AD_y", THETA_D, _drop(THETA_D, " + s_psi * ad_y")),
    Mutant("paper thr: hover m g", THR, _drop(THR, "vp.mass_kg * GRAVITY_MPS2 + ")),
    Mutant("paper thr: thr^PI", THR, _drop(THR, " + thr_pi")),
    Mutant("paper thr: VD_z", THR, _drop(THR, " + vd_z")),
    Mutant("paper thr: AD_z", THR, _drop(THR, " + ad_z")),
    Mutant("paper thr / (cos phi cos theta)", TILT_COMP, "thr = thr"),
    Mutant("paper tilt compensation: cos phi", TILT_COMP,
           _drop(TILT_COMP, "math.cos(euler[0]) * ")),
    Mutant("paper tilt compensation: cos theta", TILT_COMP,
           _drop(TILT_COMP, " * math.cos(euler[1])")),
    Mutant("paper tilt compensation: 0.2 floor", TILT_COMP, TILT_COMP.replace("0.2", "0.0")),
    Mutant("paper alpha_max limit", P_LIMIT_TILT, NO_LIMIT + P_LIMIT_TILT.split("\n")[1] + "\n"),
    Mutant("limit_tilt keeps the direction", "return phi * s, theta * s, alpha",
           "return _clip(phi, -alpha_max, alpha_max), _clip(theta, -alpha_max, alpha_max), "
           "alpha"),
    Mutant("paper thr_min", P_THR_CLIP, P_THR_CLIP.replace("g.thr_min_n", "-1e9")),
    Mutant("paper thr_max", P_THR_CLIP, P_THR_CLIP.replace("g.thr_max_n", "1e9")),
    Mutant("paper z_loss on phi_d", "    phi_d *= zl\n", ""),
    Mutant("paper z_loss on theta_d", "    theta_d *= zl\n", ""),
    Mutant("z_loss: e_z^err in 1/(e_z - (e_z^err - 1))", "1.0 / (e_z - (e_z_err - 1.0))",
           "1.0 / (e_z - (0.0 - 1.0))"),
    Mutant("z_loss: threshold e_z > e_z^err", "if e_z > e_z_err:", "if e_z > 0.0:"),
    Mutant("paper output sign of phi_d (NED)", "ctrl[PHI_D] = -phi_d", "ctrl[PHI_D] = phi_d"),
    Mutant("paper output sign of theta_d (NED)", "ctrl[THETA_D] = -theta_d",
           "ctrl[THETA_D] = theta_d"),
    Mutant("paper psi_d from S_d", "ctrl[PSI_D] = sd[9]\n    ctrl[PSI_RATE_D] = 0.0",
           "ctrl[PSI_D] = 0.0\n    ctrl[PSI_RATE_D] = 0.0"),
    # --- the feedforward controller
    Mutant("ff acceleration feedforward", F_ACMD, _drop(F_ACMD, "sd[6 + i] + ")),
    Mutant("ff drag compensation", F_ACMD, _drop(F_ACMD, "drag + ")),
    Mutant("ff drag: v |v| / m", "drag = cd[i] * sd[3 + i] * abs(sd[3 + i]) / m",
           "drag = cd[i] * sd[3 + i] * abs(sd[3 + i])"),
    Mutant("ff P xy", "kp = (g.ff_k_p_xy, g.ff_k_p_xy, g.ff_k_p_z)",
           "kp = (0.0, 0.0, g.ff_k_p_z)"),
    Mutant("ff P z", "kp = (g.ff_k_p_xy, g.ff_k_p_xy, g.ff_k_p_z)",
           "kp = (g.ff_k_p_xy, g.ff_k_p_xy, 0.0)"),
    Mutant("ff V xy", "kv = (g.ff_k_v_xy, g.ff_k_v_xy, g.ff_k_v_z)",
           "kv = (0.0, 0.0, g.ff_k_v_z)"),
    Mutant("ff V z", "kv = (g.ff_k_v_xy, g.ff_k_v_xy, g.ff_k_v_z)",
           "kv = (g.ff_k_v_xy, g.ff_k_v_xy, 0.0)"),
    Mutant("ff V: desired velocity", F_ACMD, F_ACMD.replace("(sd[3 + i] - vel[i])", "(-vel[i])")),
    Mutant("ff V: measured velocity", F_ACMD, F_ACMD.replace("(sd[3 + i] - vel[i])",
                                                             "(sd[3 + i])")),
    Mutant("ff I xy", "ki = (g.ff_k_i_xy, g.ff_k_i_xy, g.ff_k_i_z)",
           "ki = (0.0, 0.0, g.ff_k_i_z)"),
    Mutant("ff I z", "ki = (g.ff_k_i_xy, g.ff_k_i_xy, g.ff_k_i_z)",
           "ki = (g.ff_k_i_xy, g.ff_k_i_xy, 0.0)"),
    Mutant("ff integral in a_cmd", F_ACMD, _drop(F_ACMD, " + ctrl[I_FF + i]")),
    Mutant("ff integral limit", "-g.ff_i_limit_mps2, g.ff_i_limit_mps2)", "-1e9, 1e9)"),
    Mutant("ff gravity in F = m (a - g)", "m * (a_cmd[2] - GRAVITY_MPS2)", "m * a_cmd[2]"),
    Mutant("ff never pulled down (fd floor)",
           "fd = -0.1 * m * GRAVITY_MPS2          # never ask to be pulled down", "pass"),
    Mutant("ff yaw rotation of the thrust axis", "psi = euler[2]\n", "psi = 0.0\n"),
    Mutant("ff exact roll: asin", "phi_d = math.asin(_clip(-ay, -1.0, 1.0))", "phi_d = -ay"),
    Mutant("ff exact pitch: atan2", "theta_d = math.atan2(ax, zz)", "theta_d = math.asin(ax)"),
    Mutant("ff alpha_max limit", F_LIMIT_TILT, NO_LIMIT + F_LIMIT_TILT.split("\n")[1] + "\n"),
    Mutant("ff altitude first thrust cap", F_CAP, "thr = thr"),
    Mutant("ff altitude first: / (cos phi cos theta)", F_CAP, "thr = min(thr, -fd)"),
    Mutant("ff altitude first: 0.2 floor", F_CAP, F_CAP.replace("0.2", "0.0")),
    Mutant("ff thr_min", F_THR_CLIP, F_THR_CLIP.replace("g.thr_min_n", "-1e9")),
    Mutant("ff thr_max", F_THR_CLIP, F_THR_CLIP.replace("g.thr_max_n", "1e9")),
    Mutant("ff z_loss on phi_d", "ctrl[PHI_D] = phi_d * zl", "ctrl[PHI_D] = phi_d"),
    Mutant("ff z_loss on theta_d", "ctrl[THETA_D] = theta_d * zl", "ctrl[THETA_D] = theta_d"),
    Mutant("ff psi_d from S_d", "ctrl[PSI_D] = sd[9]\n    ctrl[PSI_RATE_D] = sd[10]",
           "ctrl[PSI_D] = 0.0\n    ctrl[PSI_RATE_D] = sd[10]"),
    Mutant("ff yaw rate feedforward", "ctrl[PSI_RATE_D] = sd[10]", "ctrl[PSI_RATE_D] = 0.0"),
    # --- 500 Hz attitude control (PX4's MC_*_P, MC_*RATE_MAX)
    Mutant("att roll: measured phi", "g.k_att * (ctrl[PHI_D] - phi)", "g.k_att * ctrl[PHI_D]"),
    Mutant("att roll: P gain MC_ROLL_P", "dphi_c = g.k_att * (", "dphi_c = ("),
    Mutant("att pitch: measured theta", "g.k_att_pitch * (ctrl[THETA_D] - theta)",
           "g.k_att_pitch * ctrl[THETA_D]"),
    Mutant("att pitch: its own P (MC_PITCH_P)", "dtheta_c = g.k_att_pitch * (",
           "dtheta_c = g.k_att * ("),
    Mutant("att yaw: wrap_pi", "wrap_pi(ctrl[PSI_D] - psi)", "(ctrl[PSI_D] - psi)"),
    Mutant("att yaw: P on the angle", "g.k_att_yaw * wrap_pi(ctrl[PSI_D] - psi) + ", ""),
    Mutant("att yaw: its own P (MC_YAW_P)", "g.k_att_yaw * wrap_pi(", "g.k_att * wrap_pi("),
    Mutant("att yaw: rate feedforward", "wrap_pi(ctrl[PSI_D] - psi) + ctrl[PSI_RATE_D]",
           "wrap_pi(ctrl[PSI_D] - psi)"),
    Mutant("att p = dphi - sin(theta) dpsi", P_C, P_C.replace(" - sth * dpsi_c", "")),
    Mutant("att q: cos(phi) dtheta", Q_C, Q_C.replace("cph * dtheta_c", "dtheta_c")),
    Mutant("att q: sin(phi) cos(theta) dpsi", Q_C, Q_C.replace(" + sph * cth * dpsi_c", "")),
    Mutant("att r: -sin(phi) dtheta", R_C, R_C.replace("-sph * dtheta_c + ", "")),
    Mutant("att r: cos(phi) cos(theta) dpsi", R_C, R_C.replace("cph * cth * dpsi_c",
                                                               "dpsi_c")),
    Mutant("att roll rate limit MC_ROLLRATE_MAX", P_C, "p_c = dphi_c - sth * dpsi_c"),
    Mutant("att pitch rate limit MC_PITCHRATE_MAX", Q_C,
           "q_c = cph * dtheta_c + sph * cth * dpsi_c"),
    Mutant("att pitch rate limit: its own", Q_C, Q_C.replace("g.pitch_rate_max_radps",
                                                             "g.rate_max_radps")),
    Mutant("att yaw rate limit MC_YAWRATE_MAX", R_C,
           "r_c = -sph * dtheta_c + cph * cth * dpsi_c"),
    Mutant("att roll rate limit on the body rate, not on dphi", P_C,
           "p_c = _clip(dphi_c, -g.rate_max_radps, g.rate_max_radps) - sth * dpsi_c"),
    # --- PX4's rate loop (RateControl.cpp: K (P e + I_int - D w_dot), normalized torque)
    Mutant("rate roll P", U_ROLL, U_ROLL.replace("kp[0] * ep + ", "")),
    Mutant("rate pitch P", U_PITCH, U_PITCH.replace("kp[1] * eq + ", "")),
    Mutant("rate yaw P", U_YAW, U_YAW.replace("kp[2] * er + ", "")),
    Mutant("rate roll P: K (MC_ROLLRATE_K)", KP, KP.replace("g.rate_k_roll * ", "", 1)),
    Mutant("rate pitch P: K", KP, KP.replace("g.rate_k_pitch * ", "", 1)),
    Mutant("rate yaw P: K", KP, KP.replace("g.rate_k_yaw * ", "", 1)),
    Mutant("rate pitch P: its own (MC_PITCHRATE_P)", KP, KP.replace("g.rate_p_pitch",
                                                                    "g.rate_p_roll")),
    Mutant("rate yaw P: its own (MC_YAWRATE_P)", KP, KP.replace("g.rate_p_yaw",
                                                                "g.rate_p_roll")),
    Mutant("rate roll I", U_ROLL, U_ROLL.replace(" + ctrl[I_RATE]", "")),
    Mutant("rate pitch I", U_PITCH, U_PITCH.replace(" + ctrl[I_RATE + 1]", "")),
    Mutant("rate yaw I", U_YAW, U_YAW.replace(" + ctrl[I_RATE + 2]", "")),
    Mutant("rate roll I: K", KI, KI.replace("g.rate_k_roll * ", "", 1)),
    Mutant("rate pitch I: K", KI, KI.replace("g.rate_k_pitch * ", "", 1)),
    Mutant("rate yaw I: K", KI, KI.replace("g.rate_k_yaw * ", "", 1)),
    Mutant("rate pitch I: its own (MC_PITCHRATE_I)", KI, KI.replace("g.rate_i_pitch",
                                                                    "g.rate_i_roll")),
    Mutant("rate yaw I: its own (MC_YAWRATE_I)", KI, KI.replace("g.rate_i_yaw",
                                                                "g.rate_i_roll")),
    Mutant("rate I: the error", I_RATE_UPD, I_RATE_UPD.replace(" * errs[i] * dt_s", " * dt_s")),
    Mutant("rate I: dt", I_RATE_UPD, I_RATE_UPD.replace(" * errs[i] * dt_s", " * errs[i]")),
    Mutant("rate I: i_factor", I_RATE_UPD, I_RATE_UPD.replace("_i_factor(errs[i]) * ", "")),
    Mutant("rate I: i_factor 1 - (e / 400 deg/s)^2", "return max(0.0, 1.0 - r * r)",
           "return max(0.0, 1.0 - abs(r))"),
    Mutant("rate I: i_factor at least 0", "return max(0.0, 1.0 - r * r)",
           "return 1.0 - r * r"),
    Mutant("rate I: 400 deg/s", "RATE_I_ERR_RADPS = math.radians(400.0)",
           "RATE_I_ERR_RADPS = math.radians(4000.0)"),
    Mutant("rate I: used from the next step (PX4's order)", TORQUE_PART + I_RATE_LOOP,
           I_RATE_LOOP + TORQUE_PART),
    Mutant("rate I: the integral's update", I_RATE_LOOP, ""),
    Mutant("rate integral limit", I_RATE_UPD, I_RATE_UPD.replace("-RATE_INT_LIM, RATE_INT_LIM",
                                                                 "-1e9, 1e9")),
    Mutant("rate integral limit 0.3 (MC_RR_INT_LIM)", "RATE_INT_LIM = 0.3 ",
           "RATE_INT_LIM = 0.5 "),
    Mutant("rate roll D", U_ROLL, U_ROLL.replace(
        " - g.rate_k_roll * g.rate_d_roll * ctrl[ANG_ACC]", "")),
    Mutant("rate pitch D", U_PITCH, U_PITCH.replace(
        " - g.rate_k_pitch * g.rate_d_pitch * ctrl[ANG_ACC + 1]", "")),
    Mutant("rate roll D: K", U_ROLL, U_ROLL.replace("g.rate_k_roll * g.rate_d_roll",
                                                    "g.rate_d_roll")),
    Mutant("rate pitch D: K", U_PITCH, U_PITCH.replace("g.rate_k_pitch * g.rate_d_pitch",
                                                       "g.rate_d_pitch")),
    Mutant("rate pitch D: its own (MC_PITCHRATE_D)", U_PITCH, U_PITCH.replace(
        "g.rate_d_pitch", "g.rate_d_roll")),
    Mutant("rate D: low-pass of the derivative", D_LP, "ctrl[ANG_ACC + i] = raw"),
    Mutant("rate D: cutoff IMU_DGYRO_CUTOFF 30 Hz", "DGYRO_CUTOFF_HZ = 30.0 ",
           "DGYRO_CUTOFF_HZ = 60.0 "),
    Mutant("rate D: / dt", D_RAW, D_RAW.replace(" / dt_s", "")),
    Mutant("rate D: the previous rate", D_KEEP, ""),
    Mutant("rate D: no kick on the first sample", "if ctrl[D_VALID] != 0.0:", "if True:"),
    # --- normalized torque -> N m (PX4's allocation on this vehicle)
    Mutant("torque scale: roll/pitch sqrt(2)", SCALE_RET,
           SCALE_RET.replace("math.sqrt(2.0) * ", "")),
    Mutant("torque scale: roll/pitch arm length", SCALE_RET,
           SCALE_RET.replace("vp.arm_length_m * ", "")),
    Mutant("torque scale: yaw 4 k_m", SCALE_RET, SCALE_RET.replace("4.0 * vp.k_moment_m * ", "")),
    Mutant("torque scale: yaw k_m", SCALE_RET, SCALE_RET.replace(" * vp.k_moment_m", "")),
    Mutant("torque scale: dT/du = 2 k w_h", DTHRUST, DTHRUST.replace("2.0 * kf * ", "kf * ")),
    Mutant("torque scale: hover rotor speed", DTHRUST, DTHRUST.replace(" * w_hover", "")),
    Mutant("torque scale: motor range w_max - w_min", DTHRUST,
           DTHRUST.replace(" - vp.rotor_speed_min_radps", "")),
    Mutant("torque scale: hover from m g", "w_hover = math.sqrt(vp.mass_kg * GRAVITY_MPS2 / "
                                           "(4.0 * kf))",
           "w_hover = math.sqrt(GRAVITY_MPS2 / (4.0 * kf))"),
    Mutant("torque: roll scale", TAUS, TAUS.replace("u_roll * s_rp", "u_roll")),
    Mutant("torque: pitch scale", TAUS, TAUS.replace("u_pitch * s_rp", "u_pitch")),
    Mutant("torque: yaw scale", TAUS, TAUS.replace("u_yaw * s_yaw", "u_yaw")),
    Mutant("torque / arm length (roll)", MIX_CALL, MIX_CALL.replace("tau_x / vp.arm_length_m",
                                                                    "tau_x")),
    Mutant("torque / arm length (pitch)", MIX_CALL, MIX_CALL.replace("tau_y / vp.arm_length_m",
                                                                     "tau_y")),
    Mutant("thrust to the mixer", MIX_CALL, MIX_CALL.replace("ctrl[THR]", "0.0")),
    # --- the mixer
    Mutant("mix: u1 / 4", "base = u1 / 4.0", "base = 0.0"),
    Mutant("mix: roll force on rotors 2, 4", "t2 = base - u2 / 2.0\n    t4 = base + u2 / 2.0",
           "t2 = base\n    t4 = base"),
    Mutant("mix: pitch force on rotors 1, 3", "t1 = base + u3 / 2.0\n    t3 = base - u3 / 2.0",
           "t1 = base\n    t3 = base"),
    Mutant("mix: yaw torque", "yaw = u4 / (4.0 * vp.k_moment_m)", "yaw = 0.0"),
    Mutant("mix: yaw gives way (up)", "yaw = min(yaw, max(0.0, room_up))", "yaw = yaw"),
    Mutant("mix: yaw gives way (down)", "yaw = max(yaw, -max(0.0, room_dn))", "yaw = yaw"),
    Mutant("mix: rotor thrust saturation", "ti = _clip(t[i], t_min, t_max)", "ti = abs(t[i])"),
)


COS_R = "lambda s: 0.5 * (1.0 - np.cos(np.pi * np.asarray(s, dtype=float))),"
COS_DR = "lambda s: 0.5 * np.pi * np.sin(np.pi * np.asarray(s, dtype=float)),"
COS_I = ("0.5 * np.asarray(s, dtype=float)\n"
         "            - np.sin(np.pi * np.asarray(s, dtype=float)) / (2.0 * np.pi)")
JERK = 'Ramp("jerk", *_poly([0.0, 0.0, 0.0, 10.0, -15.0, 6.0]))'

RAMP_MUTANTS: tuple[Mutant, ...] = (
    Mutant("ramp jump: a step", "is_step=True)", "is_step=False)"),
    Mutant("ramp jump: R(s) = s", "lambda s: np.asarray(s, dtype=float), is_step",
           "lambda s: 0.0 * np.asarray(s, dtype=float), is_step"),
    Mutant("ramp x: s", 'Ramp("x", *_poly([0.0, 1.0]))', 'Ramp("x", *_poly([0.0, 0.0]))'),
    Mutant("ramp x2: s^2", 'Ramp("x2", *_poly([0.0, 0.0, 1.0]))',
           'Ramp("x2", *_poly([0.0, 0.0, 0.0]))'),
    Mutant("ramp -x2: 2 s", 'Ramp("-x2", *_poly([0.0, 2.0, -1.0]))',
           'Ramp("-x2", *_poly([0.0, 0.0, -1.0]))'),
    Mutant("ramp -x2: -s^2", 'Ramp("-x2", *_poly([0.0, 2.0, -1.0]))',
           'Ramp("-x2", *_poly([0.0, 2.0, 0.0]))'),
    Mutant("ramp x3: 3 s^2", 'Ramp("x3", *_poly([0.0, 0.0, 3.0, -2.0]))',
           'Ramp("x3", *_poly([0.0, 0.0, 0.0, -2.0]))'),
    Mutant("ramp x3: -2 s^3", 'Ramp("x3", *_poly([0.0, 0.0, 3.0, -2.0]))',
           'Ramp("x3", *_poly([0.0, 0.0, 3.0, 0.0]))'),
    Mutant("ramp cos: r, cos(pi s)", COS_R, COS_R.replace("np.cos(np.pi * np.asarray(s, "
                                                          "dtype=float))", "0.0")),
    Mutant("ramp cos: dr/ds", COS_DR, "lambda s: 0.0 * np.asarray(s, dtype=float),"),
    Mutant("ramp cos: R, s / 2", COS_I, COS_I.replace("0.5 * np.asarray(s, dtype=float)",
                                                      "0.0")),
    Mutant("ramp cos: R, sin(pi s) / (2 pi)", COS_I,
           COS_I.replace("np.sin(np.pi * np.asarray(s, dtype=float))", "0.0")),
    Mutant("ramp jerk: 10 s^3", JERK, JERK.replace("10.0", "0.0")),
    Mutant("ramp jerk: -15 s^4", JERK, JERK.replace("-15.0", "0.0")),
    Mutant("ramp jerk: 6 s^5", JERK, JERK.replace("6.0", "0.0")),
)


class Target(NamedTuple):
    """A file, the unit tests that must catch its mutants, and modules worth importing once
    before the runs (never the file itself)."""

    path: Path
    tests: str
    preload: tuple[str, ...]
    mutants: tuple[Mutant, ...]


TARGETS = (
    # the ramps first: the controller's preloads import flightplan
    Target(RAMPS, "tests/unit/flightplan/test_trajectory*.py", (), RAMP_MUTANTS),
    Target(CONTROL, "tests/unit/vehicle_sim/test_*control*.py",
           # the estimator (filterpy, scipy: 1.2 s an import) and the param store are
           # test_rate_control's flights' and do not import control.py
           ("vehicle_sim.plant.params", "vehicle_sim.plant.dynamics",
            "vehicle_sim.autopilot.geo", "vehicle_sim.autopilot.estimation",
            "vehicle_sim.params.store"), MUTANTS),
)


def module_name(path: Path) -> str:
    return ".".join(path.with_suffix("").parts)


def apply(source: str, m: Mutant, path: Path = CONTROL) -> str:
    """``source`` with ``m`` applied; ValueError unless ``m.old`` occurs exactly once."""
    n = source.count(m.old)
    if n != 1:
        raise ValueError(f"mutant {m.name!r}: its text occurs {n} times in {path} "
                         "(expected once; the file changed, update the entry)")
    return source.replace(m.old, m.new, 1)


def copy_tree(dst: Path) -> None:
    """The packages and the tests, as the controller tests import them, under ``dst``."""
    for pkg in ("vehicle_sim", "flightplan", "tests"):
        shutil.copytree(ROOT / pkg, dst / pkg,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc"))
    shutil.copy2(ROOT / "pyproject.toml", dst / "pyproject.toml")


def warm_up(tree: Path) -> None:
    """Import what every test run needs (pytest, numpy, numba with the JIT off) once, in this
    process, with ``tree``'s packages first on the path: each run is then a fork of it, so a
    mutant costs its tests' time, not the interpreter's start."""
    os.environ["NUMBA_DISABLE_JIT"] = "1"
    os.environ["PYTHONDONTWRITEBYTECODE"] = "1"
    sys.dont_write_bytecode = True
    sys.path.insert(0, str(tree))
    for mod in ("pytest", "pytest_timeout", "numpy", "numba"):
        importlib.import_module(mod)


def preload(tree: Path, target: Target) -> None:
    """Import ``target.preload`` from ``tree``; RuntimeError if that brought in the target file
    or packages from elsewhere."""
    for mod in target.preload:
        importlib.import_module(mod)
    if module_name(target.path) in sys.modules:
        raise RuntimeError(f"the warm-up imported {target.path}")
    for pkg in ("vehicle_sim", "flightplan"):
        if pkg in sys.modules and not str(sys.modules[pkg].__file__).startswith(str(tree)):
            raise RuntimeError(f"the warm-up imported {pkg} from outside the copy")


def run_tests(tree: Path, tests: list[str]) -> tuple[list[str], str]:
    """Run ``tests`` in ``tree`` (JIT off) in a fork of this process; (names of the failed
    tests, a problem or "")."""
    report = tree / "report.xml"
    report.unlink(missing_ok=True)
    args = ["-q", "-o", "addopts=", "--tb=no", f"--junitxml={report}", f"--rootdir={tree}",
            "-c", str(tree / "pyproject.toml"), *(a for p in NO_PLUGINS for a in ("-p", p)),
            *tests]
    pid = os.fork()
    if pid == 0:                                  # the child: run pytest, never return
        code = 3
        try:
            os.chdir(tree)
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.dup2(devnull, 2)
            import pytest
            code = int(pytest.main(args))
        finally:
            os._exit(code)
    deadline = time.monotonic() + RUN_TIMEOUT_S
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() > deadline:
            os.kill(pid, 9)
            os.waitpid(pid, 0)
            return ["(timeout)"], ""
        time.sleep(0.02)
    code = os.waitstatus_to_exitcode(status)
    if not report.exists():
        return [], f"pytest wrote no report (exit {code})"
    failed = [case.get("name", "?") for case in ET.parse(report).getroot().iter("testcase")
              if case.find("failure") is not None or case.find("error") is not None]
    if code not in (0, 1):
        return failed or [f"(pytest exit {code})"], ""
    return failed, ""


def run_target(tree: Path, target: Target, mutants: list[Mutant]) -> tuple[list, list, str]:
    """Every mutant of ``target`` in ``tree``: (rows for the table, names survived, the test
    files); RuntimeError if the unmutated tests fail or a run breaks."""
    source = (tree / target.path).read_text()
    mutated = [(m, apply(source, m, target.path)) for m in mutants]
    preload(tree, target)
    tests = sorted(str(p.relative_to(tree)) for p in tree.glob(target.tests))
    failed, problem = run_tests(tree, tests)
    if failed or problem:
        raise RuntimeError(f"the unmutated tests of {target.path} fail: {failed or problem}")
    rows, survived = [], []
    try:
        for m, text in mutated:
            (tree / target.path).write_text(text)
            failed, problem = run_tests(tree, tests)
            if problem:
                raise RuntimeError(f"{m.name}: {problem}")
            if not failed:
                survived.append(m.name)
            shown = ", ".join(f"`{t}`" for t in failed[:3])
            if len(failed) > 3:
                shown += f" (+{len(failed) - 3})"
            rows.append((f"{m.name}", "caught" if failed else "**SURVIVED**", shown or "-"))
            print(f"{'caught  ' if failed else 'SURVIVED'} {m.name}: {shown or '-'}",
                  flush=True)
    finally:
        (tree / target.path).write_text(source)
    return rows, survived, ", ".join(f"`{t}`" for t in tests)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="only the mutants whose name contains TEXT")
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--no-write", action="store_true", help="do not write RESULTS.md")
    args = ap.parse_args(argv)
    chosen = [(t, [m for m in t.mutants if args.only in m.name]) for t in TARGETS]
    chosen = [(t, ms) for t, ms in chosen if ms]
    if args.list:
        print("\n".join(f"{t.path}: {m.name}" for t, ms in chosen for m in ms))
        return 0
    t0 = time.monotonic()
    parts, all_survived, total = [], [], 0
    with tempfile.TemporaryDirectory(prefix="mutation-") as tmp:
        tree = Path(tmp)
        copy_tree(tree)
        warm_up(tree)
        for target, mutants in chosen:
            try:
                rows, survived, tests = run_target(tree, target, mutants)
            except (RuntimeError, ValueError) as exc:
                print(f"bench_mutation: error: {exc}", file=sys.stderr)
                return 2
            total += len(rows)
            all_survived += survived
            summary = (f"{len(rows) - len(survived)} of {len(rows)} deleted terms of "
                       f"`{target.path}` caught by {tests}"
                       + (f"; survived: {', '.join(survived)}" if survived else ""))
            print(summary)
            parts.append(markdown_table((f"deleted term ({target.path.name})", "result",
                                         "failing tests"), rows) + f"\n{summary}.\n")
    elapsed = time.monotonic() - t0
    body = ("Each row deletes one term of the file in a temporary copy and runs that file's "
            "unit tests against it (`benchmarks/bench_mutation.py`, numba's JIT off, "
            f"{elapsed:.0f} s for {total} mutants).\n\n" + "\n".join(parts))
    if not args.no_write and not args.only:
        write_section("mutation", body)
    return 1 if all_survived else 0


if __name__ == "__main__":
    sys.exit(main())
