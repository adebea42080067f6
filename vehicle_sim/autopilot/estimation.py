"""State estimation: attitude from gyro/accelerometer/magnetometer and the paper's section V
position/velocity filter with delayed GPS.

Two parts, joined by plain arrays:

* ``propagate`` (numba, 500 Hz): a Mahony-type complementary filter for attitude (quaternion,
  body FRD -> NED) with gyro-bias learning, then the IMU-propagated ("onboard-calculated")
  position and velocity, and a ring buffer of the past states p_{t-k}, v_{t-k}. What the
  accelerometer's specific force is held against depends on what is known:

  - at rest on the ground (disarmed, no rotation above 3 deg/s for 1 s, as PX4's land detector
    judges ``at_rest``): gravity alone, and the gyro reads its own bias, which is averaged
    directly (PX4 ekf2's ZeroGyroUpdate, src/modules/ekf2/EKF/aid_sources/ZeroGyroUpdate.cpp);
  - with GPS: the kinematic acceleration from consecutive GPS velocities against the mean
    specific force (NED) over the same interval, taken from the buffer at the times the
    receiver measured them (not the present specific force against a reference t_p old:
    during an acceleration that lag read as a tilt of several degrees and taught the gyro
    bias a wrong value);
  - in flight without GPS: what a multicopter's accelerometer reads whatever its tilt, the
    thrust along body z plus the airframe's drag of the estimated velocity. Taking the
    specific force for gravity (zero acceleration) instead, as before, read a level coast's
    drag deceleration (c_d v^2 / m, 0.5 m/s^2 at 5 m/s) as a tilt of 3 deg within
    1 / att_k_acc = 5 s and flew the vehicle there. The horizontal specific force is drag
    plus the accelerometer's bias, so it tells velocity rather than tilt: the correction
    keeps the tilt consistent with the velocity through the drag (which bounds the gyro's
    drift in a long descent) and is weak (``att_k_drag``), as the bias (and any wind) is
    in it too. The gyro bias is not learned meanwhile.
* ``DelayedGpsFilter`` (Python, 5 Hz): the Kalman filter of section V, built on filterpy. Each
  fix describes the state S_{t-t_p} of t_p ago; it is fused against the buffered state of that
  time, p_{t+1} = p_t + K (p^gps - p_{t-t_p}), and the same correction, carried forward through
  the state transition, is applied to every buffered state since t - t_p and to the present state
  (the paper: "the states of the past have to be updated in the same way"). The covariance lives
  on the delayed time horizon (as in PX4's ekf2) and is predicted from fix to fix, so with 500 ms
  delay and a 200 ms period the two or three fixes in flight each meet a consistent covariance.
  With ``delay_compensation = 0`` the same filter fuses every fix against the present state: the
  naive filter that the paper warns about.

Estimate layout (``est``, float64, length ``N_EST``):
0:4 quaternion w, x, y, z (body -> NED); 4:7 gyro bias (rad/s); 7:10 position NED (m);
10:13 velocity NED (m/s); 13:16 accelerometer bias expressed in NED (m/s^2); 16:19 acceleration
NED, low-passed (m/s^2); 19 barometric altitude, low-passed (m); 20:23 reference kinematic
acceleration from GPS (NED m/s^2, low-passed, for the tilt reference); 23:26 roll, pitch, yaw (rad);
26:29 body rates (rad/s); 29:35 the output position and velocity (NED): the filter state seen
through an output complementary filter, as PX4's ekf2 hands its controllers. It is propagated
with the same IMU increments and pulled towards the filter state with time constants
``out_tau_pos_s`` / ``out_tau_vel_s``, so a GPS correction reaches the controllers smoothly
instead of as a step every 200 ms. 35 weight of the GPS tilt reference (1 while GPS
velocities arrive, fading without); 36 time without rotation while landed (s); 37 samples
averaged into the gyro bias at rest; 38:41 mean specific force (NED m/s^2) over the GPS
velocity intervals, low-passed as 20:23; 41:44 integral of the specific force (NED, m/s).
Ring buffer (``buf``, shape (N_BUF, 10)): position (3), velocity (3), barometric altitude,
specific-force integral (3).
"""

from __future__ import annotations

import math

import numpy as np
from filterpy.kalman import KalmanFilter
from numba import njit

from vehicle_sim.autopilot.geo import geodetic_to_ned_fast
from vehicle_sim.plant.params import GRAVITY_MPS2, EstimatorParams, SensorParams, VehicleParams
from vehicle_sim.plant.sensors import GpsFix

N_EST = 44
Q0, GBIAS, P, V, ABIAS, ACC, BARO, AREF, EULER, RATES = 0, 4, 7, 10, 13, 16, 19, 20, 23, 26
OUT_P, OUT_V = 29, 32
AREF_W, MOVED_S, REST_N, SREF, SINT = 35, 36, 37, 38, 41
N_BUF_COLS = 10
AREF_ALPHA = 0.15         # low-pass of the GPS tilt reference, per fix (5 Hz)
AREF_FADE_PER_FIX = 0.5   # the GPS tilt reference's weight, per missing GPS fix
REST_GYRO_MAX_RADPS = math.radians(3.0)   # PX4 LandDetector: rotating faster than 3 deg/s ...
REST_HOLD_S = 1.0                         # ... within the last second: not at rest


def buffer_length(gps_latency_s: float, dt_s: float) -> int:
    """Ring-buffer rows needed to look back one latency plus a margin."""
    return int(math.ceil(gps_latency_s / dt_s)) + 64


def initial_estimate(pos_ned_m: np.ndarray, vel_ned_mps: np.ndarray, euler_rad: np.ndarray,
                     buf: np.ndarray) -> np.ndarray:
    """An estimate that starts at the given state (the vehicle was initialised on the ground)."""
    est = np.zeros(N_EST)
    est[Q0:Q0 + 4] = euler_to_quat(euler_rad[0], euler_rad[1], euler_rad[2])
    est[P:P + 3] = pos_ned_m
    est[V:V + 3] = vel_ned_mps
    est[BARO] = -pos_ned_m[2]
    est[EULER:EULER + 3] = euler_rad
    est[OUT_P:OUT_P + 3] = pos_ned_m
    est[OUT_V:OUT_V + 3] = vel_ned_mps
    est[AREF_W] = 1.0
    est[MOVED_S] = REST_HOLD_S         # as PX4's land detector: at rest from the start
    est[SREF + 2] = -GRAVITY_MPS2
    buf[:, 0:3] = pos_ned_m
    buf[:, 3:6] = vel_ned_mps
    buf[:, 6] = -pos_ned_m[2]
    return est


@njit(cache=True)
def euler_to_quat(phi: float, theta: float, psi: float) -> np.ndarray:
    cr, sr = math.cos(phi / 2), math.sin(phi / 2)
    cp, sp = math.cos(theta / 2), math.sin(theta / 2)
    cy, sy = math.cos(psi / 2), math.sin(psi / 2)
    return np.array([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


@njit(cache=True)
def quat_to_dcm(q: np.ndarray, r: np.ndarray) -> None:
    """Quaternion (w, x, y, z) -> rotation matrix body -> NED, into ``r`` (3x3)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    r[0, 0] = 1 - 2 * (y * y + z * z)
    r[0, 1] = 2 * (x * y - w * z)
    r[0, 2] = 2 * (x * z + w * y)
    r[1, 0] = 2 * (x * y + w * z)
    r[1, 1] = 1 - 2 * (x * x + z * z)
    r[1, 2] = 2 * (y * z - w * x)
    r[2, 0] = 2 * (x * z - w * y)
    r[2, 1] = 2 * (y * z + w * x)
    r[2, 2] = 1 - 2 * (x * x + y * y)


@njit(cache=True)
def _tilt_correction(fx: float, fy: float, fz: float, bx: float, by: float, bz: float,
                     gain: float) -> tuple[float, float, float]:
    """Mahony correction rate (rad/s) turning the measured specific force ``f`` towards the
    expected ``b`` (same frame): gain * (f x b) of the unit vectors; none for a specific
    force far from 1 g (free fall, a hard manoeuvre) or a degenerate vector."""
    nf = math.sqrt(fx * fx + fy * fy + fz * fz)
    nb = math.sqrt(bx * bx + by * by + bz * bz)
    if nf < 1e-3 or nb < 1e-3 or abs(nf - GRAVITY_MPS2) >= 0.5 * GRAVITY_MPS2:
        return 0.0, 0.0, 0.0
    k = gain / (nf * nb)
    return k * (fy * bz - fz * by), k * (fz * bx - fx * bz), k * (fx * by - fy * bx)


@njit(cache=True)
def propagate(est: np.ndarray, buf: np.ndarray, step: int, imu: np.ndarray,
              ep: EstimatorParams, sp: SensorParams, vp: VehicleParams, landed: bool,
              dt_s: float, r: np.ndarray) -> None:
    """One 500 Hz estimator step from an IMU sample; stores the new state in the ring buffer.

    ``landed``: the vehicle is on the ground (disarmed); with no rotation above
    REST_GYRO_MAX_RADPS for REST_HOLD_S it is at rest and the gyro reads its own bias."""
    q = est[Q0:Q0 + 4]
    # --- at rest, the gyro measures its bias (PX4 ekf2 ZeroGyroUpdate): averaged directly
    if math.sqrt(imu[0] * imu[0] + imu[1] * imu[1] + imu[2] * imu[2]) > REST_GYRO_MAX_RADPS \
            or not landed:
        est[MOVED_S] = 0.0
        est[REST_N] = 0.0
    else:
        est[MOVED_S] += dt_s
    if est[MOVED_S] >= REST_HOLD_S and ep.rest_gyro_tau_s > 0.0:
        est[REST_N] += 1.0
        k = max(1.0 / est[REST_N], min(1.0, dt_s / ep.rest_gyro_tau_s))
        for i in range(3):
            est[GBIAS + i] += k * (imu[i] - est[GBIAS + i])
    quat_to_dcm(q, r)
    # --- attitude: tilt from the specific force, heading from the magnetometer
    fx, fy, fz = imu[3], imu[4], imu[5]
    ex = ey = ez = 0.0            # corrections that also teach the gyro bias
    w = est[AREF_W]
    if est[MOVED_S] >= REST_HOLD_S:
        # at rest the specific force is gravity's reaction alone
        ex, ey, ez = _tilt_correction(fx, fy, fz, -GRAVITY_MPS2 * r[2, 0],
                                      -GRAVITY_MPS2 * r[2, 1], -GRAVITY_MPS2 * r[2, 2],
                                      ep.att_k_acc)
    elif w > 0.0:
        # GPS: the specific force (NED) over the interval of two GPS velocities against their
        # kinematic acceleration, both taken at the time the receiver measured them
        sn, se, sd = est[SREF], est[SREF + 1], est[SREF + 2]
        en, ee, ed = est[AREF], est[AREF + 1], est[AREF + 2] - GRAVITY_MPS2
        cn, ce, cd = _tilt_correction(sn, se, sd, en, ee, ed, w * ep.att_k_acc)
        ex = r[0, 0] * cn + r[1, 0] * ce + r[2, 0] * cd
        ey = r[0, 1] * cn + r[1, 1] * ce + r[2, 1] * cd
        ez = r[0, 2] * cn + r[1, 2] * ce + r[2, 2] * cd
    mx = my = mz = 0.0            # corrections from the airframe model (no bias learning)
    if w < 1.0 and est[MOVED_S] < REST_HOLD_S and ep.att_k_drag > 0.0:
        # in flight without GPS: what a multicopter's accelerometer reads, the thrust along
        # body z (as measured) plus the drag of the estimated velocity; no tilt and no
        # acceleration is assumed, so a level coast's drag is not taken for tilt
        m = vp.mass_kg
        dn = -vp.c_d1 * est[V] * abs(est[V]) / m
        de = -vp.c_d2 * est[V + 1] * abs(est[V + 1]) / m
        dd = -vp.c_d3 * est[V + 2] * abs(est[V + 2]) / m
        mx, my, mz = _tilt_correction(fx, fy, fz,
                                      r[0, 0] * dn + r[1, 0] * de + r[2, 0] * dd,
                                      r[0, 1] * dn + r[1, 1] * de + r[2, 1] * dd, fz,
                                      (1.0 - w) * ep.att_k_drag)
    mn = r[0, 0] * imu[6] + r[0, 1] * imu[7] + r[0, 2] * imu[8]
    me = r[1, 0] * imu[6] + r[1, 1] * imu[7] + r[1, 2] * imu[8]
    if mn * mn + me * me > 1e-8:
        yaw_err = math.atan2(me, mn) - math.atan2(sp.mag_field_e_gauss, sp.mag_field_n_gauss)
        yaw_err = math.atan2(math.sin(yaw_err), math.cos(yaw_err))
        wz_ned = -ep.att_k_mag * yaw_err
        ex += r[2, 0] * wz_ned
        ey += r[2, 1] * wz_ned
        ez += r[2, 2] * wz_ned
    kb = ep.att_k_bias * dt_s
    est[GBIAS] -= kb * ex
    est[GBIAS + 1] -= kb * ey
    est[GBIAS + 2] -= kb * ez
    ex += mx
    ey += my
    ez += mz
    wx = imu[0] - est[GBIAS]
    wy = imu[1] - est[GBIAS + 1]
    wz = imu[2] - est[GBIAS + 2]
    est[RATES], est[RATES + 1], est[RATES + 2] = wx, wy, wz
    wx += ex
    wy += ey
    wz += ez
    w0, x0, y0, z0 = q[0], q[1], q[2], q[3]
    h = 0.5 * dt_s
    q[0] = w0 + h * (-x0 * wx - y0 * wy - z0 * wz)
    q[1] = x0 + h * (w0 * wx + y0 * wz - z0 * wy)
    q[2] = y0 + h * (w0 * wy - x0 * wz + z0 * wx)
    q[3] = z0 + h * (w0 * wz + x0 * wy - y0 * wx)
    nq = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    for i in range(4):
        q[i] /= nq
    quat_to_dcm(q, r)
    est[EULER] = math.atan2(r[2, 1], r[2, 2])
    est[EULER + 1] = -math.asin(max(-1.0, min(1.0, r[2, 0])))
    est[EULER + 2] = math.atan2(r[1, 0], r[0, 0])
    # --- strapdown position and velocity
    fx, fy, fz = imu[3], imu[4], imu[5]
    for i in range(3):
        a = r[i, 0] * fx + r[i, 1] * fy + r[i, 2] * fz - est[ABIAS + i]
        if i == 2:
            a += GRAVITY_MPS2
        v_old = est[V + i]
        est[V + i] = v_old + a * dt_s
        est[P + i] += 0.5 * (v_old + est[V + i]) * dt_s
        est[ACC + i] += (a - est[ACC + i]) * min(1.0, dt_s / 0.02)
        # output predictor: same increments, pulled towards the filter state
        ov_old = est[OUT_V + i]
        ov = ov_old + a * dt_s
        ov += (est[V + i] - ov) * min(1.0, dt_s / ep.out_tau_vel_s)
        est[OUT_V + i] = ov
        op = est[OUT_P + i] + 0.5 * (ov_old + ov) * dt_s
        op += (est[P + i] - op) * min(1.0, dt_s / ep.out_tau_pos_s)
        est[OUT_P + i] = op
        # the integral of the specific force (NED, as measured): the tilt reference's other side
        est[SINT + i] += (r[i, 0] * fx + r[i, 1] * fy + r[i, 2] * fz) * dt_s
    est[BARO] += (imu[9] - est[BARO]) * min(1.0, dt_s / ep.baro_lp_tau_s)
    k = step % buf.shape[0]
    for i in range(3):
        buf[k, i] = est[P + i]
        buf[k, 3 + i] = est[V + i]
        buf[k, 7 + i] = est[SINT + i]
    buf[k, 6] = est[BARO]


@njit(cache=True)
def apply_correction(est: np.ndarray, buf: np.ndarray, step_from: int, step_now: int,
                     dx: np.ndarray, dt_s: float) -> None:
    """Apply a correction found at ``step_from`` to every buffered state up to now.

    dx = (dp(3), dv(3), db(3)); it is carried forward by the transition of the IMU-propagated
    model: dp(tau) = dp + dv tau - db tau^2 / 2, dv(tau) = dv - db tau.
    """
    n = buf.shape[0]
    for j in range(step_from, step_now + 1):
        tau = (j - step_from) * dt_s
        k = j % n
        for i in range(3):
            buf[k, i] += dx[i] + dx[3 + i] * tau - 0.5 * dx[6 + i] * tau * tau
            buf[k, 3 + i] += dx[3 + i] - dx[6 + i] * tau
    tau = (step_now - step_from) * dt_s
    for i in range(3):
        est[P + i] += dx[i] + dx[3 + i] * tau - 0.5 * dx[6 + i] * tau * tau
        est[V + i] += dx[3 + i] - dx[6 + i] * tau
        est[ABIAS + i] += dx[6 + i]


def transition(dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """F and the exact discrete process noise Q of the 9-state model over dt_s (unit PSDs).

    Returns (F, Qa) where Qa is the noise of a unit-PSD white acceleration on (p, v).
    """
    f = np.eye(9)
    for i in range(3):
        f[i, 3 + i] = dt_s
        f[i, 6 + i] = -0.5 * dt_s * dt_s
        f[3 + i, 6 + i] = -dt_s
    return f, np.array([[dt_s**3 / 3, dt_s**2 / 2], [dt_s**2 / 2, dt_s]])


class DelayedGpsFilter:
    """Section V's Kalman filter on filterpy: GPS (5 Hz, t_p late) and barometer fused against
    the buffered IMU-propagated state of the fix's own time.

    State (9): position NED, velocity NED, accelerometer bias NED. Measurement (7): GPS position
    NED (from latitude/longitude/altitude), GPS velocity NED, barometric altitude.
    """

    def __init__(self, ep: EstimatorParams, dt_s: float, home: tuple[float, float, float]):
        self.dt_s = dt_s
        self.home_rad = (math.radians(home[0]), math.radians(home[1]), home[2])
        self.kf = KalmanFilter(dim_x=9, dim_z=7)
        self.kf.P = np.diag([0.5**2] * 3 + [0.2**2] * 3 + [0.1**2] * 3)
        self.ep = ep                                       # sets R
        h = np.zeros((7, 9))
        for i in range(6):
            h[i, i] = 1.0
        h[6, 2] = -1.0
        self.kf.H = h
        self.step_last: int | None = None
        self.last_vel: np.ndarray | None = None
        self.last_vel_t: float | None = None
        self.last_sint: np.ndarray | None = None   # specific-force integral at last_vel_t
        #: the last fix's innovation z - H x (7: GPS position NED, velocity NED, baro), NaN
        #: where a measurement was gated out or absent
        self.last_innovation = np.full(7, np.nan)
        self.fused = 0
        self.rejected = 0            # fixes whose position failed the innovation gate
        self.last_aid_step: int | None = None      # last GPS position or velocity fused
        self.last_pos_step: int | None = None      # last GPS position fused

    @property
    def ep(self) -> EstimatorParams:
        """The filter's parameters. Setting them (a parameter changed in flight) rebuilds the
        measurement noise R at once; the process noise Q is built from them at every fix."""
        return self._ep

    @ep.setter
    def ep(self, ep: EstimatorParams) -> None:
        self._ep = ep
        self.kf.R = np.diag([ep.gps_pos_sigma_m**2] * 3 + [ep.gps_vel_sigma_mps**2] * 3
                            + [ep.baro_sigma_m**2])

    @property
    def delay_compensated(self) -> bool:
        return self.ep.delay_compensation != 0.0

    def _process_noise(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        f, qa = transition(dt)
        q = np.zeros((9, 9))
        for i in range(3):
            q[np.ix_([i, 3 + i], [i, 3 + i])] = self.ep.acc_noise_psd * qa
            q[6 + i, 6 + i] = self.ep.acc_bias_walk_psd * dt
        return f, q

    def _predict_to(self, step_ref: int) -> None:
        if self.step_last is not None and step_ref > self.step_last:
            f, q = self._process_noise((step_ref - self.step_last) * self.dt_s)
            self.kf.predict(F=f, Q=q)
        if self.step_last is None or step_ref > self.step_last:
            self.step_last = step_ref

    def _gate(self, z: np.ndarray, x_prior: np.ndarray, rows: list[int]) -> list[int]:
        """The measurement rows that pass PX4's innovation gates: the horizontal GPS position
        (N and E together), the vertical one and the velocity (all three together) each pass
        when every normalised innovation y^2 / S is below gate^2 (EKF2_GPS_P_GATE,
        EKF2_GPS_V_GATE, in standard deviations); the barometer is not gated."""
        h, p, r = self.kf.H, self.kf.P, self.kf.R
        y = z - h @ x_prior
        s = np.einsum("ij,jk,ik->i", h, p, h) + np.diag(r)
        ratio = y * y / s
        self.last_innovation = np.where(np.isin(np.arange(7), rows), y, np.nan)
        pos_g2, vel_g2 = self.ep.gps_pos_gate_sd ** 2, self.ep.gps_vel_gate_sd ** 2
        groups = ((0, 1), (2,), (3, 4, 5))
        out = [6] if 6 in rows else []
        for grp, g2 in zip(groups, (pos_g2, pos_g2, vel_g2), strict=True):
            if all(i in rows for i in grp) and all(ratio[i] < g2 for i in grp):
                out.extend(grp)
        for i in range(6):
            if i not in out:
                self.last_innovation[i] = np.nan
        return sorted(out)

    def _update(self, z: np.ndarray, rows: list[int], x_prior: np.ndarray, est: np.ndarray,
                buf: np.ndarray, step_ref: int, step_now: int) -> np.ndarray:
        """A Kalman update with the measurement rows ``rows`` and the correction applied
        to the buffered and present states; returns the correction (dp, dv, db)."""
        self.kf.x = x_prior.copy()
        if rows:
            idx = np.array(rows)
            self.kf.update(z[idx], R=self.kf.R[np.ix_(idx, idx)], H=self.kf.H[idx])
        dx = self.kf.x - x_prior
        apply_correction(est, buf, step_ref, step_now, dx, self.dt_s)
        return dx

    def fuse(self, fix: GpsFix, est: np.ndarray, buf: np.ndarray, step_now: int) -> np.ndarray:
        """Fuse one fix (with the barometer) through the innovation gates; returns the
        correction (dp, dv, db) applied. A fix whose position is gated out still has its
        velocity fused if that passes (the position then dead-reckons on GPS velocity); after
        ``noaid_timeout_s`` without any aiding the first fix is taken ungated."""
        step_ref = fix.step_measured if self.delay_compensated else step_now
        step_ref = max(step_ref, step_now - buf.shape[0] + 1)
        k = step_ref % buf.shape[0]
        x_prior = np.concatenate([buf[k, 0:6], est[ABIAS:ABIAS + 3]])
        self._predict_to(step_ref)
        lat0, lon0, alt0 = self.home_rad
        n, e, d = geodetic_to_ned_fast(math.radians(fix.lat_deg), math.radians(fix.lon_deg),
                                       fix.alt_m, lat0, lon0, alt0)
        z = np.array([n, e, d, *fix.vel_ned_mps, buf[k, 6]])
        rows = self._gate(z, x_prior, list(range(7)))
        if self.last_aid_step is not None and 0 not in rows and \
                self.aid_age_s(step_now) > self.ep.noaid_timeout_s:
            # aiding starts again after the dead-reckoning timeout: no gate (PX4 resets to
            # the GNSS position then), the grown covariance takes the fix nearly as it is
            rows = list(range(7))
        dx = self._update(z, rows, x_prior, est, buf, step_ref, step_now)
        if 0 in rows:
            self.last_pos_step = step_now
        else:
            self.rejected += 1
        if 0 in rows or 3 in rows:
            self.last_aid_step = step_now
        self._update_reference_acceleration(fix, est, buf, step_now)
        self.fused += 1
        return dx

    def fuse_baro(self, est: np.ndarray, buf: np.ndarray, step_ref: int, step_now: int
                  ) -> np.ndarray:
        """Fuse the barometric altitude alone (no GPS fix arrived: the height stays aided
        while the horizontal position dead-reckons), on the filter's delayed horizon
        ``step_ref``; returns the correction."""
        step_ref = max(step_ref, step_now - buf.shape[0] + 1,
                       self.step_last if self.step_last is not None else 0)
        k = step_ref % buf.shape[0]
        x_prior = np.concatenate([buf[k, 0:6], est[ABIAS:ABIAS + 3]])
        self._predict_to(step_ref)
        z = np.zeros(7)
        z[6] = buf[k, 6]
        self.last_innovation = np.full(7, np.nan)
        # no GPS velocities: the GPS tilt reference fades out (the airframe model takes over)
        est[AREF_W] *= AREF_FADE_PER_FIX
        return self._update(z, [6], x_prior, est, buf, step_ref, step_now)

    def aid_age_s(self, step_now: int) -> float:
        """Time since a GPS position or velocity was last fused (s); inf before the first."""
        if self.last_aid_step is None:
            return math.inf
        return (step_now - self.last_aid_step) * self.dt_s

    def predicted_position_sigma_m(self, step_now: int) -> float:
        """1-sigma horizontal position uncertainty predicted to ``step_now`` (m): it grows
        while nothing aids the horizontal position (PX4's eph)."""
        p = self.kf.P
        if self.step_last is not None and step_now > self.step_last:
            f, q = self._process_noise((step_now - self.step_last) * self.dt_s)
            p = f @ p @ f.T + q
        return float(math.sqrt(p[0, 0] + p[1, 1]))

    def _update_reference_acceleration(self, fix: GpsFix, est: np.ndarray, buf: np.ndarray,
                                       step_now: int) -> None:
        """The tilt reference: the kinematic acceleration from consecutive GPS velocities and
        the mean specific force (NED) the IMU measured over the same interval (from the
        buffer, at the receiver's measurement times), both low-passed alike."""
        n = buf.shape[0]
        s_int = buf[fix.step_measured % n, 7:10].copy() \
            if 0 <= step_now - fix.step_measured < n else None
        if self.last_vel is not None and self.last_sint is not None and s_int is not None \
                and fix.t_measured_s > self.last_vel_t:
            dt = fix.t_measured_s - self.last_vel_t
            a = (fix.vel_ned_mps - self.last_vel) / dt
            s_mean = (s_int - self.last_sint) / dt
            alpha = AREF_ALPHA if est[AREF_W] >= 1.0 else 1.0   # after a gap: afresh
            est[AREF:AREF + 3] += alpha * (a - est[AREF:AREF + 3])
            est[SREF:SREF + 3] += alpha * (s_mean - est[SREF:SREF + 3])
            est[AREF_W] = 1.0
        self.last_vel = fix.vel_ned_mps.copy()
        self.last_vel_t = fix.t_measured_s
        self.last_sint = s_int

    def position_sigma_m(self) -> float:
        """1-sigma horizontal position uncertainty on the delayed horizon."""
        return float(math.sqrt(self.kf.P[0, 0] + self.kf.P[1, 1]))
