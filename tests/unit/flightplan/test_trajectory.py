"""Tests for flightplan.trajectory (desired state generation, Puls & Hein VI.C / Fig. 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flightplan.angles import wrap_angle
from flightplan.trajectory import (
    RAMP_TYPES,
    Arc,
    Circle,
    GeocentricCircle,
    Hold,
    Line,
    SpeedProfile,
    Trajectory,
    TrajectoryBuilder,
    corner_blend,
    corner_speed_mps,
    get_ramp,
    plan_corner,
)

SMOOTH_RAMPS = ("x3", "cos", "jerk")


def _angdiff(a, b):
    return wrap_angle(np.asarray(a) - np.asarray(b))


def _cumtrapz(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    dt = np.diff(t)[:, None]
    inc = 0.5 * (y[1:] + y[:-1]) * dt
    return np.vstack([np.zeros((1, y.shape[1])), np.cumsum(inc, axis=0)])


# ------------------------------------------------------------------------------ ramps
@pytest.mark.parametrize("name", RAMP_TYPES)
def test_ramp_end_values(name):
    rp = get_ramp(name)
    r0, r1 = rp.r(np.array([0.0, 1.0]))
    assert r1 == pytest.approx(1.0, abs=1e-12)
    if name == "jump":
        assert r0 == pytest.approx(1.0)  # velocity step at the start
    else:
        assert r0 == pytest.approx(0.0, abs=1e-12)
    assert rp.integral(np.array([0.0]))[0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("name", RAMP_TYPES)
def test_ramp_derivative_and_integral_consistent(name):
    rp = get_ramp(name)
    s = np.linspace(0.0, 1.0, 20001)
    r = rp.r(s)
    # derivative vs finite differences
    np.testing.assert_allclose(np.gradient(r, s)[1:-1], rp.dr(s)[1:-1], atol=1e-6)
    # R(s) vs numerical (trapezoid) integration of r
    num = np.concatenate([[0.0], np.cumsum(0.5 * (r[1:] + r[:-1]) * np.diff(s))])
    np.testing.assert_allclose(rp.integral(s), num, atol=1e-8)
    assert rp.integral_1 == pytest.approx(num[-1], abs=1e-8)
    # monotone 0..1
    assert np.all(np.diff(r) >= -1e-12)


EXPECTED_R1 = {"jump": 1.0, "x": 0.5, "x2": 1 / 3, "-x2": 2 / 3, "x3": 0.5, "cos": 0.5, "jerk": 0.5}


@pytest.mark.parametrize("name", RAMP_TYPES)
def test_ramp_area(name):
    assert get_ramp(name).integral_1 == pytest.approx(EXPECTED_R1[name], rel=1e-12)


# acceleration continuous at ramp start <=> r'(0) == 0, at ramp end (into cruise) <=> r'(1) == 0
CONT = {
    "x": (False, False),
    "x2": (True, False),
    "-x2": (False, True),
    "x3": (True, True),
    "cos": (True, True),
    "jerk": (True, True),
}


@pytest.mark.parametrize("name", sorted(CONT))
def test_ramp_acceleration_continuity_class(name):
    rp = get_ramp(name)
    d0, d1 = rp.dr(np.array([0.0, 1.0]))
    cont_start, cont_end = CONT[name]
    assert (abs(d0) < 1e-12) == cont_start
    assert (abs(d1) < 1e-12) == cont_end


@pytest.mark.parametrize("name", sorted(CONT))
def test_profile_accel_jumps_match_ramp_class(name):
    """Check the continuity class in the generated profile itself (accel left/right of the
    ramp start, the ramp->cruise switch, the cruise->stop switch and the stop)."""
    prof = SpeedProfile(100.0, 5.0, name, 6.0, 6.0)
    t1, t2, t3 = 6.0, 6.0 + prof.t_cruise_s, prof.duration_s
    eps = 1e-7
    _, sd, sdd = prof.eval(
        np.array([-eps, eps, t1 - eps, t1 + eps, t2 - eps, t2 + eps, t3 - eps, t3 + eps])
    )
    np.testing.assert_allclose(sd[0::2], sd[1::2], atol=1e-5)  # velocity always continuous
    jumps = np.abs(sdd[1::2] - sdd[0::2]) > 1e-3
    cont_start, cont_end = CONT[name]
    # start of flight, end of accel ramp, start of stop ramp (mirror), end of flight
    assert list(~jumps) == [cont_start, cont_end, cont_end, cont_start]


def test_jump_profile():
    prof = SpeedProfile(100.0, 5.0, "jump", 6.0, 6.0)
    assert prof.duration_s == pytest.approx(20.0)
    s, sd, sdd = prof.eval(np.array([0.0, 10.0, 19.999, 20.0]))
    np.testing.assert_allclose(sd, [5.0, 5.0, 5.0, 0.0])
    np.testing.assert_allclose(sdd, 0.0)
    np.testing.assert_allclose(s, [0.0, 50.0, 99.995, 100.0])


def test_unknown_ramp():
    with pytest.raises(ValueError, match=r"^ramp: unknown ramp type 'foo'"):
        get_ramp("foo")


# ------------------------------------------------------------------------------ profile
def test_profile_paper_fig6_timing():
    # 100 m, 6 s cos ramp, 5 m/s: ramps cover 2 * 0.5 * 5 * 6 = 30 m -> cruise 14 s
    prof = SpeedProfile(100.0, 5.0, "cos", 6.0, 6.0)
    assert prof.v_peak_mps == 5.0
    assert prof.duration_s == pytest.approx(26.0)
    s, sd, _ = prof.eval(np.array([-1.0, 3.0, 6.0, 13.0, 26.0, 30.0]))
    np.testing.assert_allclose(sd, [0.0, 2.5, 5.0, 5.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(s[[0, 2, 4, 5]], [0.0, 15.0, 100.0, 100.0], atol=1e-12)


def test_stop_ramp_is_time_reverse_of_start_ramp():
    prof = SpeedProfile(50.0, 3.0, "x2", 4.0, 4.0)
    tau = np.linspace(0.0, 4.0, 41)
    _, v_up, a_up = prof.eval(tau)
    _, v_dn, a_dn = prof.eval(prof.duration_s - tau)
    np.testing.assert_allclose(v_dn[1:], v_up[1:], atol=1e-12)
    np.testing.assert_allclose(a_dn[1:-1], -a_up[1:-1], atol=1e-12)


def test_asymmetric_ramp_times():
    prof = SpeedProfile(40.0, 3.0, "x2", 2.0, 8.0)
    # ramp distance 3 * (2 + 8) / 3 = 10 m, cruise 30 m -> 10 s
    assert prof.duration_s == pytest.approx(20.0)
    s, sd, _ = prof.eval(np.array([2.0, 12.0, 20.0]))
    np.testing.assert_allclose(s, [2.0, 32.0, 40.0])
    np.testing.assert_allclose(sd, [3.0, 3.0, 0.0])


@pytest.mark.parametrize("name", [r for r in RAMP_TYPES if r != "jump"])
def test_short_path_lowers_peak_speed(name):
    prof = SpeedProfile(10.0, 5.0, name, 6.0, 4.0)
    assert prof.t_cruise_s == 0.0
    assert prof.v_peak_mps == pytest.approx(10.0 / (get_ramp(name).integral_1 * 10.0))
    assert prof.v_peak_mps < 5.0
    assert prof.duration_s == pytest.approx(10.0)
    t = np.linspace(-1.0, 11.0, 12001)
    s, sd, _ = prof.eval(t)
    assert s[-1] == 10.0 and sd[-1] == 0.0
    assert np.max(sd) <= prof.v_peak_mps + 1e-12
    assert np.all(np.diff(s) >= -1e-12)


# ------------------------------------------------------------------------------ lines
def test_line_ends_exactly_and_velocity_integrates_to_position():
    a, b = np.array([1.0, 2.0, -10.0]), np.array([61.0, -78.0, -10.0])
    line = Line(
        a,
        b,
        v_cr_mps=5.0,
        climb_rate_mps=2.0,
        sink_rate_mps=1.5,
        ramp="cos",
        t_alter_up_s=6.0,
        t_alter_down_s=6.0,
        yaw_rad=0.3,
    )
    t = np.arange(0.0, line.duration_s + 1.0, 1e-3)
    st = line.sample(t)
    end = line.sample(np.array([line.duration_s, line.duration_s + 5.0]))
    np.testing.assert_array_equal(end.pos_ned, np.vstack([b, b]))
    np.testing.assert_array_equal(end.vel_ned, 0.0)
    np.testing.assert_array_equal(line.end_position_ned, b)
    integ = a + _cumtrapz(st.vel_ned, t)
    assert np.max(np.abs(integ - st.pos_ned)) < 1e-3
    # acceleration is the derivative of velocity (cos ramp: smooth)
    fd = np.gradient(st.vel_ned, t, axis=0)
    assert np.max(np.abs(fd[1:-1] - st.acc_ned[1:-1])) < 1e-2
    speed = np.linalg.norm(st.vel_ned, axis=1)
    assert np.max(speed) <= 5.0 + 1e-12
    assert np.max(speed) == pytest.approx(5.0)
    # course is the constant start bearing
    moving = speed > 1e-6
    course = np.arctan2(st.vel_ned[moving, 1], st.vel_ned[moving, 0])
    np.testing.assert_allclose(_angdiff(course, line.bearing_rad), 0.0, atol=1e-12)
    np.testing.assert_allclose(st.yaw_rad, 0.3)
    np.testing.assert_allclose(st.yaw_rate_radps, 0.0)


@pytest.mark.parametrize(
    "end, vz_limit, limiting",
    [
        ((10.0, 0.0, -20.0), 2.0, "vertical"),  # steep climb: climb rate limits
        ((30.0, 40.0, 10.0), 1.5, "horizontal"),  # shallow descent: v_cr limits
        ((3.0, 4.0, 30.0), 1.5, "vertical"),  # steep descent: sink rate limits
    ],
)
def test_3d_line_respects_climb_and_sink(end, vz_limit, limiting):
    line = Line(
        (0.0, 0.0, 0.0),
        end,
        v_cr_mps=5.0,
        climb_rate_mps=2.0,
        sink_rate_mps=1.5,
        ramp="x3",
        t_alter_up_s=3.0,
        t_alter_down_s=3.0,
    )
    t = np.linspace(0.0, line.duration_s, 20001)
    st = line.sample(t)
    vh = np.hypot(st.vel_ned[:, 0], st.vel_ned[:, 1])
    vz = st.vel_ned[:, 2]
    assert np.max(vh) <= 5.0 + 1e-9
    assert np.max(np.abs(vz)) <= vz_limit + 1e-9
    if limiting == "vertical":
        assert np.max(np.abs(vz)) == pytest.approx(vz_limit)
    else:
        assert np.max(vh) == pytest.approx(5.0)
    assert np.sign(vz[len(t) // 2]) == np.sign(end[2])
    # both components progress in the same proportion and finish together
    frac_n = st.pos_ned[:, 0] / end[0]
    frac_d = st.pos_ned[:, 2] / end[2]
    np.testing.assert_allclose(frac_n, frac_d, atol=1e-12)
    np.testing.assert_array_equal(st.pos_ned[-1], end)
    np.testing.assert_array_equal(st.vel_ned[-1], 0.0)


def test_vertical_line_flies_at_climb_rate():
    line = Line(
        (0, 0, 0),
        (0, 0, -50),
        v_cr_mps=5.0,
        climb_rate_mps=2.0,
        sink_rate_mps=1.5,
        ramp="jump",
        t_alter_up_s=6.0,
        t_alter_down_s=6.0,
    )
    assert line.duration_s == pytest.approx(25.0)
    st = line.sample(np.array([10.0]))
    np.testing.assert_allclose(st.vel_ned[0], [0.0, 0.0, -2.0])


# ------------------------------------------------------------------------------ circles
def _circle_state(dir_, yaw_mode="centre", ramp="cos", target=None):
    c = np.array([10.0, -20.0])
    circ = Circle(
        c,
        25.0,
        1.0,
        dir_,
        0.7,
        -15.0,
        v_cr_mps=5.0,
        ramp=ramp,
        t_alter_up_s=6.0,
        t_alter_down_s=6.0,
        yaw_mode=yaw_mode,
        target_ne=target,
    )
    t = np.arange(0.0, circ.duration_s, 1e-3)
    return c, circ, t, circ.sample(t)


@pytest.mark.parametrize("dir_", [1, -1])
def test_geocentric_circle(dir_):
    c, circ, t, st = _circle_state(dir_)
    rel = st.pos_ned[:, :2] - c
    np.testing.assert_allclose(np.hypot(rel[:, 0], rel[:, 1]), 25.0, atol=1e-9)
    np.testing.assert_allclose(st.pos_ned[:, 2], -15.0)
    # yaw points from desired position to the centre
    to_centre = np.arctan2(-rel[:, 1], -rel[:, 0])
    np.testing.assert_allclose(_angdiff(st.yaw_rad, to_centre), 0.0, atol=1e-9)
    assert np.all(st.yaw_rad <= np.pi) and np.all(st.yaw_rad > -np.pi)
    # dir = +1: bearing from centre increases (clockwise seen from above)
    b = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    assert np.all(dir_ * np.diff(b) >= -1e-12)
    assert dir_ * (b[-1] - b[0]) == pytest.approx(2 * np.pi, abs=1e-3)
    # start point is at start bearing 0.7 from the centre
    assert np.arctan2(rel[0, 1], rel[0, 0]) == pytest.approx(0.7)
    # cruise: yaw rate = dir * v / r
    speed = np.linalg.norm(st.vel_ned, axis=1)
    cruise = (t > 6.5) & (t < circ.duration_s - 6.5)
    np.testing.assert_allclose(speed[cruise], 5.0, atol=1e-12)
    np.testing.assert_allclose(st.yaw_rate_radps[cruise], dir_ * 5.0 / 25.0, atol=1e-12)
    # yaw rate is the derivative of yaw everywhere
    fd_yaw = np.gradient(np.unwrap(st.yaw_rad), t)
    np.testing.assert_allclose(fd_yaw[1:-1], st.yaw_rate_radps[1:-1], atol=1e-5)
    # velocity is tangential and in the flight direction
    np.testing.assert_allclose(np.sum(st.vel_ned[:, :2] * rel, axis=1), 0.0, atol=1e-9)
    cross = rel[:, 0] * st.vel_ned[:, 1] - rel[:, 1] * st.vel_ned[:, 0]  # >0: clockwise
    assert np.all(dir_ * cross[speed > 1e-6] > 0)


@pytest.mark.parametrize("dir_", [1, -1])
def test_circle_acceleration_matches_velocity_derivative(dir_):
    c, circ, t, st = _circle_state(dir_)
    fd = np.gradient(st.vel_ned, t, axis=0)
    assert np.max(np.abs(fd[1:-1] - st.acc_ned[1:-1])) < 1e-3
    fdp = np.gradient(st.pos_ned, t, axis=0)
    assert np.max(np.abs(fdp[1:-1] - st.vel_ned[1:-1])) < 1e-3
    rel = st.pos_ned[:, :2] - c
    inward = -rel / 25.0
    a_rad = np.sum(st.acc_ned[:, :2] * inward, axis=1)
    v = np.linalg.norm(st.vel_ned, axis=1)
    np.testing.assert_allclose(a_rad, v**2 / 25.0, atol=1e-12)
    assert np.max(a_rad) == pytest.approx(1.0)  # 5^2 / 25


def test_circle_velocity_integrates_to_position_and_closes():
    c, circ, t, st = _circle_state(1, ramp="jerk")
    integ = st.pos_ned[0] + _cumtrapz(st.vel_ned, t)
    assert np.max(np.abs(integ - st.pos_ned)) < 1e-3
    np.testing.assert_allclose(circ.end_position_ned, st.pos_ned[0], atol=1e-9)
    assert circ.duration_s == pytest.approx(2 * np.pi * 25.0 / 5.0 + 6.0)


def test_circle_target_yaw_mode():
    target = np.array([15.0, -18.0])  # inside the circle, off-centre
    c, circ, t, st = _circle_state(-1, yaw_mode="target", target=target)
    to_t = np.arctan2(target[1] - st.pos_ned[:, 1], target[0] - st.pos_ned[:, 0])
    np.testing.assert_allclose(_angdiff(st.yaw_rad, to_t), 0.0, atol=1e-9)
    fd_yaw = np.gradient(np.unwrap(st.yaw_rad), t)
    np.testing.assert_allclose(fd_yaw[1:-1], st.yaw_rate_radps[1:-1], atol=1e-5)
    # not the same as pointing at the centre
    assert np.ptp(st.yaw_rate_radps[(t > 7) & (t < 30)]) > 0.01


def test_tangent_yaw_and_fixed_yaw():
    _, circ, t, st = _circle_state(1, yaw_mode="tangent")
    moving = np.linalg.norm(st.vel_ned, axis=1) > 1e-6
    course = np.arctan2(st.vel_ned[:, 1], st.vel_ned[:, 0])
    np.testing.assert_allclose(_angdiff(st.yaw_rad[moving], course[moving]), 0.0, atol=1e-9)
    _, _, _, st = _circle_state(1, yaw_mode="fixed")
    np.testing.assert_allclose(st.yaw_rad, 0.0)
    np.testing.assert_allclose(st.yaw_rate_radps, 0.0)


def test_geocentric_circle_class_defaults():
    g = GeocentricCircle((0.0, 0.0), 30.0, 1.0, 1, 0.0, -10.0, v_cr_mps=3.0, ramp="x2")
    assert g.yaw_mode == "centre"
    # starts north of the centre, so the nose looks south
    assert abs(_angdiff(g.start_yaw_rad, np.pi)) < 1e-12
    g2 = GeocentricCircle((0.0, 0.0), 30.0, 1.0, 1, 0.0, -10.0, target_ne=(1.0, 1.0))
    assert g2.yaw_mode == "target"


def test_circle_default_yaw_mode_and_explicit_override():
    # a plain circle keeps its yaw fixed, with or without a target, unless told otherwise
    c = Circle((0.0, 0.0), 30.0, 1.0, 1, 0.0, -10.0, target_ne=(1.0, 1.0), yaw_rad=0.5)
    assert c.yaw_mode == "fixed"
    np.testing.assert_allclose(c.sample(np.linspace(0.0, c.duration_s, 7)).yaw_rad, 0.5)
    # an explicit yaw mode wins over the geocentric circle's default
    g = GeocentricCircle((0.0, 0.0), 30.0, 1.0, 1, 0.0, -10.0, yaw_mode="tangent")
    assert g.yaw_mode == "tangent"
    with pytest.raises(ValueError, match=r"^yaw_mode:"):
        GeocentricCircle((0.0, 0.0), 30.0, 1.0, 1, 0.0, -10.0, yaw_mode="up")


def test_helix_arc():
    arc = Arc(
        (0.0, 0.0, -10.0),
        (0.0, 20.0),
        math.pi,
        -1,
        v_cr_mps=5.0,
        ramp="cos",
        t_alter_up_s=4.0,
        t_alter_down_s=4.0,
        end_down_m=-40.0,
        climb_rate_mps=2.0,
        sink_rate_mps=1.5,
        yaw_mode="centre",
    )
    t = np.arange(0.0, arc.duration_s, 1e-3)
    st = arc.sample(t)
    np.testing.assert_allclose(arc.end_position_ned, [0.0, 40.0, -40.0], atol=1e-9)
    # climb 30 m over 20*pi m horizontal: climb rate (2 m/s) limits, horizontal 2*pi/3 m/s
    assert np.max(-st.vel_ned[:, 2]) == pytest.approx(2.0)
    assert np.max(np.hypot(st.vel_ned[:, 0], st.vel_ned[:, 1])) < 5.0
    fd = np.gradient(st.vel_ned, t, axis=0)
    assert np.max(np.abs(fd[1:-1] - st.acc_ned[1:-1])) < 1e-3
    # start is west of the centre (bearing -pi/2); dir=-1 sweeps the bearing down by pi
    rel = st.pos_ned[:, :2] - np.array([0.0, 20.0])
    b = np.unwrap(np.arctan2(rel[:, 1], rel[:, 0]))
    assert b[-1] - b[0] == pytest.approx(-np.pi, abs=1e-3)


# ------------------------------------------------------------------------------ trajectory
def test_builder_chain_and_trajectory_sampling():
    traj = (
        TrajectoryBuilder((0.0, 0.0, 0.0), yaw_rad=0.5, v_cr_mps=5.0, ramp="cos", t_alter_s=4.0)
        .line_by(0.0, 0.0, 10.0)
        .line_to((50.0, 0.0, -10.0))
        .circle((50.0, 25.0), 1.0, 1, geocentric=True)
        .hold(3.0)
        .line_to((0.0, 0.0, -10.0), ramp="jerk", t_alter_up_s=2.0, v_cr_mps=3.0)
        .build()
    )
    assert isinstance(traj, Trajectory)
    segs = traj.segments
    assert [type(s) for s in segs] == [Line, Line, Circle, Hold, Line]
    assert segs[0].duration_s == pytest.approx(10.0 / 2.0 + 4.0)  # climb rate 2 m/s
    assert segs[0].start_yaw_rad == 0.5 and segs[1].start_yaw_rad == 0.5
    # geocentric circle: the centre is due east of the circle's start point, so nose east
    assert segs[2].start_yaw_rad == pytest.approx(np.pi / 2)
    # the hold inherits the circle's end yaw
    assert segs[3].start_yaw_rad == pytest.approx(segs[2].end_yaw_rad)
    assert segs[4].profile.t_up_s == 2.0 and segs[4].profile.t_down_s == 4.0
    assert traj.duration_s == pytest.approx(sum(s.duration_s for s in segs))

    st = traj.sample_at_rate(100.0)
    assert st.t_s[0] == 0.0 and st.t_s[-1] == pytest.approx(traj.duration_s)
    assert np.all(np.diff(st.t_s) > 0)
    assert np.max(np.diff(st.t_s)) <= 0.01 + 1e-9
    # continuous position across segment boundaries, at rest at each boundary
    assert np.max(np.linalg.norm(np.diff(st.pos_ned, axis=0), axis=1)) < 0.06
    assert list(np.unique(st.segment)) == [0, 1, 2, 3, 4]
    for t0 in traj.start_times_s[1:]:
        b = traj.sample(np.array([t0]))
        np.testing.assert_allclose(b.vel_ned, 0.0, atol=1e-12)
    np.testing.assert_allclose(st.pos_ned[-1], [0.0, 0.0, -10.0])

    out = traj.sample(np.array([-5.0, traj.duration_s + 5.0]))
    np.testing.assert_allclose(out.pos_ned, [[0, 0, 0], [0, 0, -10]], atol=1e-12)
    np.testing.assert_allclose(out.vel_ned, 0.0)
    np.testing.assert_allclose(out.acc_ned, 0.0)
    np.testing.assert_allclose(out.yaw_rate_radps, 0.0)
    assert out.yaw_rad[0] == pytest.approx(0.5)
    assert out.segment.tolist() == [0, 4]


def test_zero_length_segments_are_skipped():
    traj = TrajectoryBuilder((1.0, 2.0, -3.0)).line_to((1.0, 2.0, -3.0)).hold(2.0).build()
    assert traj.duration_s == pytest.approx(2.0)
    st = traj.sample(np.array([0.0, 1.0]))
    assert st.segment.tolist() == [1, 1]
    np.testing.assert_allclose(st.pos_ned, [[1, 2, -3], [1, 2, -3]])


# ------------------------------------------------------------------------------ validation
@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: Line((0, 0, 0), (1, 0, 0), v_cr_mps=-1.0), "v_cr_mps: must be > 0 (got -1)"),
        (lambda: Line((0, 0, np.nan), (1, 0, 0)), "start_ned: contains NaN"),
        (lambda: Line((0, 0, 0), (1, np.inf, 0)), "end_ned:"),
        (lambda: Line((0, 0, 0), (1, 0)), "end_ned:"),
        (lambda: Line((0, 0, 0), (1, 0, 0), climb_rate_mps=0.0), "climb_rate_mps:"),
        (lambda: Line((0, 0, 0), (1, 0, 0), sink_rate_mps=np.nan), "sink_rate_mps:"),
        (lambda: Line((0, 0, 0), (1, 0, 0), ramp="foo"), "ramp: unknown ramp type 'foo'"),
        (lambda: Line((0, 0, 0), (1, 0, 0), t_alter_up_s=-1.0), "t_alter_up_s: must be >= 0"),
        (lambda: Line((0, 0, 0), (1, 0, 0), t_alter_down_s=-1.0), "t_alter_down_s:"),
        (lambda: Line((0, 0, 0), (1, 0, 0), yaw_rad=np.inf), "yaw_rad:"),
        (lambda: Circle((0, 0), 0.0, 1.0, 1, 0.0, 0.0), "radius_m: must be > 0 (got 0)"),
        (lambda: Circle((0, 0), 5.0, 0.0, 1, 0.0, 0.0), "turns:"),
        (lambda: Circle((0, 0), 5.0, 1.0, 0, 0.0, 0.0), "dir: must be +1 (clockwise) or -1"),
        (lambda: Circle((0, np.nan), 5.0, 1.0, 1, 0.0, 0.0), "center_ne: contains NaN"),
        (lambda: Circle((0, 0), 5.0, 1.0, 1, np.nan, 0.0), "start_bearing_rad:"),
        (lambda: Circle((0, 0), 5.0, 1.0, 1, 0.0, 0.0, yaw_mode="up"), "yaw_mode:"),
        (lambda: Circle((0, 0), 5.0, 1.0, 1, 0.0, 0.0, yaw_mode="target"), "target_ne:"),
        (lambda: Arc((0, 0, 0), (0, 0), 1.0, 1), "radius_m: must be > 0 (got 0)"),
        (lambda: Arc((0, 0, 0), (5, 0), -1.0, 1), "angle_rad: must be > 0"),
        (lambda: Arc((0, 0, 0), (5, 0), 1.0, 2), "dir:"),
        (lambda: Arc((0, 0, 0), (5, 0), 1.0, 1, end_down_m=np.nan), "end_down_m:"),
        (lambda: Hold((0, 0, 0), -1.0), "duration_s: must be >= 0"),
        (lambda: Hold((0, 0, 0), 1.0, yaw_rad=np.nan), "yaw_rad:"),
        (lambda: SpeedProfile(-1.0, 1.0), "length_m:"),
        (lambda: Trajectory([]), "segments:"),
        (lambda: TrajectoryBuilder((0, 0, 0), t_alter_s=-2.0), "t_alter_s:"),
        (lambda: TrajectoryBuilder((0, 0, 0)).line_by(1, 0, 0, t_alter_s=-1), "t_alter_s:"),
        (lambda: TrajectoryBuilder((0, 0, 0)).line_by(1, 0, 0, v_cr_mps=0), "v_cr_mps:"),
        (lambda: TrajectoryBuilder((0, 0, 0)).circle((0, 0), 1, 1), "radius_m:"),
        (lambda: TrajectoryBuilder((0, 0, 0)).hold(-1.0), "duration_s:"),
        (lambda: Line((0, 0, 0), (1, 0, 0)).sample(np.array([np.nan])), "t_s:"),
        (lambda: Trajectory([Hold((0, 0, 0), 1.0)]).sample_at_rate(0.0), "rate_hz:"),
    ],
)
def test_validation_errors_name_field(make, field):
    with pytest.raises(ValueError) as exc:
        make()
    assert str(exc.value).startswith(field)


def test_builder_rejects_unknown_override():
    with pytest.raises(TypeError, match=r"^speed:"):
        TrajectoryBuilder((0, 0, 0)).line_to((1, 0, 0), speed=3.0)


# ------------------------------------------------------------------------------ v_start / v_end
@pytest.mark.parametrize("name", RAMP_TYPES)
@pytest.mark.parametrize(
    "length, v0, ve",
    [
        (100.0, 2.0, 3.0),  # long: cruise at v_cr
        (100.0, 5.0, 0.0),  # start at v_cr: zero-length start ramp
        (12.0, 1.0, 4.0),  # short: peak lowered
        (3.0, 4.0, 1.0),  # very short: peak = max(v0, ve), ramp time shortened
        (2.0, 4.0, 4.0),  # constant speed
        (0.5, 0.0, 5.0),  # very short, accelerate only
    ],
)
def test_profile_with_start_and_end_speed_ends_exactly_at_L(name, length, v0, ve):
    prof = SpeedProfile(length, 5.0, name, 3.0, 4.0, v_start_mps=v0, v_end_mps=ve)
    dur = prof.duration_s
    assert dur > 0.0
    eps = 1e-9
    s, sd, _ = prof.eval(np.array([0.0, dur - eps, dur]))
    assert s[0] == 0.0 and s[2] == length
    assert sd[0] == pytest.approx(v0, abs=1e-6 if name != "jump" else 5.0)
    if name != "jump":
        assert sd[1] == pytest.approx(ve, abs=1e-6)
        assert s[1] == pytest.approx(length, abs=1e-6)
    assert max(v0, ve) - 1e-12 <= prof.v_peak_mps <= 5.0
    t = np.linspace(0.0, dur, 20001)
    s, sd, sdd = prof.eval(t)
    assert np.all(np.diff(s) >= -1e-12)
    assert np.max(sd) <= prof.v_peak_mps + 1e-12
    # s_dot integrates to s
    integ = np.concatenate([[0.0], np.cumsum(0.5 * (sd[1:] + sd[:-1]) * np.diff(t))])
    assert np.max(np.abs(integ - s)) < 1e-3 * max(length, 1.0) + (0.3 if name == "jump" else 0)


def test_profile_zero_ramp_when_start_speed_equals_peak():
    prof = SpeedProfile(100.0, 5.0, "cos", 3.0, 3.0, v_start_mps=5.0, v_end_mps=2.0)
    assert prof.t_up_s == 0.0 and prof.t_down_s == 3.0
    # stop ramp distance 3 * (2 + 0.5 * 3) = 10.5 m -> cruise 89.5 m
    assert prof.t_cruise_s == pytest.approx(89.5 / 5.0)
    prof = SpeedProfile(3.0, 5.0, "cos", 3.0, 3.0, v_start_mps=4.0, v_end_mps=1.0)
    # ramp 4 -> 1 needs 3 * (1 + 0.5 * 3) = 7.5 m > 3 m: ramp time shortened to 1.2 s
    assert prof.v_peak_mps == 4.0 and prof.t_up_s == 0.0
    assert prof.t_down_s == pytest.approx(1.2)


@pytest.mark.parametrize(
    "kw, field",
    [
        (dict(v_start_mps=-1.0), "v_start_mps: must be >= 0"),
        (dict(v_start_mps=6.0), "v_start_mps: must be <= v_cr_mps"),
        (dict(v_end_mps=np.nan), "v_end_mps: must be finite"),
        (dict(v_end_mps=np.inf), "v_end_mps:"),
    ],
)
def test_profile_speed_validation(kw, field):
    with pytest.raises(ValueError) as exc:
        SpeedProfile(10.0, 5.0, **kw)
    assert str(exc.value).startswith(field)


def test_line_passes_start_end_speed():
    line = Line((0, 0, 0), (30, 40, 0), v_cr_mps=5.0, t_alter_up_s=2.0, t_alter_down_s=2.0,
                v_start_mps=2.0, v_end_mps=3.0)
    st = line.sample(np.array([0.0, line.duration_s - 1e-9]))
    np.testing.assert_allclose(st.vel_ned[0], [1.2, 1.6, 0.0], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(st.vel_ned[1]), 3.0, atol=1e-6)
    np.testing.assert_array_equal(line.sample(np.array([line.duration_s])).pos_ned[0],
                                  [30, 40, 0])


def test_line_yaw_target():
    target = np.array([10.0, 10.0])
    line = Line((0, 0, -5), (0, 40, -5), v_cr_mps=5.0, yaw_rad=0.3, yaw_target_ne=target)
    t = np.arange(0.0, line.duration_s, 1e-3)
    st = line.sample(t)
    to_t = np.arctan2(target[1] - st.pos_ned[:, 1], target[0] - st.pos_ned[:, 0])
    np.testing.assert_allclose(_angdiff(st.yaw_rad, to_t), 0.0, atol=1e-12)
    fd = np.gradient(np.unwrap(st.yaw_rad), t)
    np.testing.assert_allclose(fd[1:-1], st.yaw_rate_radps[1:-1], atol=1e-4)
    assert line.start_yaw_rad == pytest.approx(np.pi / 4)
    assert line.end_yaw_rad == pytest.approx(np.arctan2(-30.0, 10.0))
    # on the target (vertical line through it): fallback yaw
    v = Line((10, 10, 0), (10, 10, -5), yaw_rad=0.3, yaw_target_ne=target)
    np.testing.assert_allclose(v.sample(np.array([0.0, 1.0])).yaw_rad, 0.3)


# ------------------------------------------------------------------------------ corners
def test_corner_blend_geometry():
    a, b, c = np.array([0.0, 0.0, -10.0]), np.array([50.0, 0.0, -10.0]), (50.0, 50.0, -20.0)
    p1, arc, p2 = corner_blend(a, b, c, 10.0)
    assert arc is not None
    assert arc.dir == 1 and arc.angle_rad == pytest.approx(np.pi / 2)
    assert arc.radius_m == pytest.approx(10.0) and arc.tangent_m == pytest.approx(10.0)
    np.testing.assert_allclose(p1, [40.0, 0.0, -10.0])
    np.testing.assert_allclose(p2, [50.0, 10.0, -12.0])  # down interpolated along B-C
    np.testing.assert_allclose(arc.center_ne, [40.0, 10.0])
    # tangency: centre -> tangent point is perpendicular to each leg
    assert np.dot(p1[:2] - arc.center_ne, b[:2] - a[:2]) == pytest.approx(0.0, abs=1e-9)
    assert np.dot(p2[:2] - arc.center_ne, np.array(c[:2]) - b[:2]) == pytest.approx(0.0, abs=1e-9)
    # left turn, 45 deg
    p1, arc, p2 = corner_blend((0, 0, 0), (0, 100, 0), (100, 200, 0), 20.0)
    assert arc.dir == -1 and arc.angle_rad == pytest.approx(np.pi / 4)
    d = 20.0 * np.tan(np.pi / 8)
    np.testing.assert_allclose(p1, [0.0, 100.0 - d, 0.0], atol=1e-12)
    assert np.hypot(*(p1[:2] - arc.center_ne)) == pytest.approx(20.0)
    assert np.hypot(*(p2[:2] - arc.center_ne)) == pytest.approx(20.0)


def test_corner_blend_reduces_radius_and_rejects_straight_or_reversing():
    # legs of 8 m: tangent distance limited to 4 m (half a leg) -> radius 4 m at 90 deg
    p1, arc, p2 = corner_blend((0, 0, 0), (8, 0, 0), (8, 8, 0), 10.0)
    assert arc.tangent_m == pytest.approx(4.0) and arc.radius_m == pytest.approx(4.0)
    for c in [(100.0, 0.5, 0.0), (0.0, 1.0, 0.0)]:  # 0.57 deg and 178.9 deg turns
        p1, arc, p2 = corner_blend((0, 0, 0), (50, 0, 0), c, 10.0)
        assert arc is None
        np.testing.assert_array_equal(p1, [50, 0, 0])
        np.testing.assert_array_equal(p2, [50, 0, 0])
    assert corner_blend((0, 0, 0), (0, 0, -10), (10, 0, -10), 5.0)[1] is None  # vertical leg


@pytest.mark.parametrize("radius, v_expect", [(10.0, 5.0), (4.0, np.sqrt(10.0))])
def test_fly_through_corner_path(radius, v_expect):
    traj = (
        TrajectoryBuilder((0.0, 0.0, -10.0), v_cr_mps=5.0, ramp="cos", t_alter_s=3.0)
        .path([(50.0, 0.0, -10.0), (50.0, 40.0, -10.0), (10.0, 80.0, -10.0)],
              corner_radius_m=radius, corner_lat_acc_mps2=2.5)
        .build()
    )
    assert [type(s) for s in traj.segments] == [Line, Arc, Line, Arc, Line]
    assert corner_speed_mps(radius, 5.0, 2.5) == pytest.approx(v_expect)
    st = traj.sample_at_rate(1000.0)
    speed = np.linalg.norm(st.vel_ned, axis=1)
    # never stops between start and end; velocity continuous (no jumps) everywhere
    inner = (st.t_s > 3.0) & (st.t_s < traj.duration_s - 3.0)
    assert np.min(speed[inner]) > 0.99 * v_expect
    assert np.max(np.linalg.norm(np.diff(st.vel_ned, axis=0), axis=1)) < 0.01
    for k in (1, 3):
        arc = traj.segments[k]
        m = st.segment == k
        # radius respected, constant corner speed <= sqrt(a_lat r), centripetal <= a_lat
        rel = st.pos_ned[m, :2] - arc.center_ne
        np.testing.assert_allclose(np.hypot(rel[:, 0], rel[:, 1]), radius, atol=1e-9)
        np.testing.assert_allclose(speed[m], v_expect, atol=1e-9)
        assert np.all(speed[m] <= np.sqrt(2.5 * radius) + 1e-9)
        assert np.max(np.linalg.norm(st.acc_ned[m], axis=1)) <= 2.5 + 1e-9
        # tangent to both lines: velocity direction continuous at both tangent points
        t_a, t_b = traj.start_times_s[k], traj.end_times_s[k]
        before = traj.sample(np.array([t_a - 1e-9, t_b - 1e-9]))
        after = traj.sample(np.array([t_a, t_b]))
        np.testing.assert_allclose(before.vel_ned, after.vel_ned, atol=1e-6)
        np.testing.assert_allclose(before.pos_ned, after.pos_ned, atol=1e-6)
    np.testing.assert_allclose(st.pos_ned[-1], [10.0, 80.0, -10.0])
    assert speed[-1] == 0.0


def test_plan_corner_speed_respects_climb_limit_and_next_limits():
    from flightplan.trajectory import SpeedLimits

    plan = plan_corner((0, 0, 0), (50, 0, 0), (50, 50, 0), 20.0, SpeedLimits(8.0, 2.0, 1.5),
                       SpeedLimits(3.0, 2.0, 1.5), 2.5)
    assert plan.speed_mps == pytest.approx(3.0)  # next leg flies at 3 m/s
    # steep climb on the second leg: climb rate 2 m/s over a 1:1 gradient -> 2 m/s horizontal
    plan = plan_corner((0, 0, 0), (50, 0, 0), (50, 50, -50), 20.0)
    assert plan.speed_mps == pytest.approx(2.0)


def test_path_with_yaw_target_and_without_corners():
    target = (25.0, 25.0)
    traj = (
        TrajectoryBuilder((0.0, 0.0, -5.0), t_alter_s=2.0)
        .path([(50.0, 0.0, -5.0), (50.0, 50.0, -5.0)], corner_radius_m=8.0, yaw_target_ne=target)
        .path([(0.0, 50.0, -5.0)])
        .build()
    )
    st = traj.sample_at_rate(200.0)
    m = st.segment <= 2
    to_t = np.arctan2(target[1] - st.pos_ned[m, 1], target[0] - st.pos_ned[m, 0])
    np.testing.assert_allclose(_angdiff(st.yaw_rad[m], to_t), 0.0, atol=1e-9)
    assert isinstance(traj.segments[-1], Line) and len(traj.segments) == 4
