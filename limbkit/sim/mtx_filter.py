"""The twin's model of the Xsens MTx on-board orientation filter (XKF-3): a quaternion error-state Kalman filter.

The MTx computes its orientation output with the Xsens Kalman Filter for 3 degrees of freedom, XKF-3 (MT0100P
rev. N §3.2): the gyros are integrated, the accelerometers' measurement of gravity stabilises inclination under
"the assumption that on average the acceleration due to the movement is zero" (§3.2.1), the magnetometers'
measurement of magnetic north stabilises heading, and the filter estimates the rate-gyro biases itself ("under
normal circumstances ... the MT will successfully automatically estimate the rate gyroscope biases", §3.3). Xsens
publish no equations or gains of XKF-3. This module is a documented filter of that description, run on the
twin's own MTx sensor outputs, so the reference's error arises from the simulated sensor errors and the motion
instead of being drawn from the datasheet's accuracy figures.

The filter (multiplicative / error-state EKF, the structure of the indirect Kalman filters Xsens' authors published
for body-segment orientation, Luinge & Veltink 2005, Roetenberg et al. 2005; cited for the structure only, no
parameter is taken from them):

* nominal state ``q`` (R_GS, scalar-first, NWU) and gyro bias ``b`` (S axes, rad/s); error state
  ``x = [dtheta_G, db]`` (6), ``q_true = Exp(dtheta_G) q``, ``b_true = b + db``;
* prediction with the bias-corrected rate of the two samples around the step (trapezoidal), exact quaternion
  exponential; ``F = [[I, -R(q) dt], [0, I]]``, ``Q = diag(q_g dt I, q_b dt I)`` with ``q_g = ND_g^2 / 2``
  (angle random walk of the gyro noise density ND_g, SENSORS.md's one-sided convention) and ``q_b`` the bias
  random walk;
* inclination update: ``r = (R(q) f)_xy / g`` (measured specific force rotated into G, its horizontal part),
  ``H = [[0, -1, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0]]``, ``R_a = (ND_a^2 + ND_d^2) fs / (2 g^2) I``: the
  accelerometer's white noise plus the movement's acceleration, which XKF-3 takes as zero on average and the
  filter as white noise of density ND_d ([assumed], below);
* heading update: ``r = atan2(m_y, m_x)`` of the measured field rotated into G (magnetic north is G x),
  ``H = [0, 0, -1, 0, 0, 0]`` (no direct effect of the magnetometer on inclination, as Xsens describe it),
  ``R_m = R_a / w^2`` with the magnetometer weighting factor ``w`` (1: "the magnetometer data is considered
  equal to the accelerometer data", the default of the MTx manual's sensor fusion settings);
* Joseph-form covariance updates, the error injected after each update (``q <- Exp(dtheta) q``, ``b <- b + db``).

Initialisation: ``q`` from the first accelerometer and magnetometer sample (gravity up, the field's horizontal
part north), ``b = 0`` (the factory bias is already removed from the calibrated rates; what remains is this
power-up's bias), ``P0 = diag(R_a, R_a, R_m, s_b^2 I)`` with ``s_b`` the 1-sigma turn-on bias. The filter may be
run over a warm-up first (the MTx at rest in its first pose before the recording starts, see
:func:`onboard_orientation`).

What it leaves out of XKF-3: the scenarios (§3.2.4: one fixed tuning, closest to 'human'), the compensation of
centripetal accelerations the manual claims (§3.2.1: a sustained centripetal acceleration, as on the turntable,
tilts this filter's estimate), magnetic-disturbance rejection and any adaptation of the gains. The output stage
adds the datasheet's 0.05 deg white resolution noise (§4.2) and MT Manager's 6-decimal export
(:mod:`limbkit.sim.sensors`).

Speed: one compiled (numba) loop over the samples, under 1 us per sample (a 100 Hz, 10-minute recording in about
0.05 s, after the one-off compilation, cached on disk).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from numba import njit

from limbkit import frames

G_MPS2 = frames.GRAVITY_MPS2

MODEL_NAME = (
    "limbkit.sim.mtx_onboard: error-state quaternion EKF (orientation error in G + gyro bias), "
    "accelerometer inclination and magnetometer heading updates; a model of Xsens XKF-3"
)


@dataclass(frozen=True)
class FilterParameters:
    """Gains of the on-board filter model, SI units (the sources are in :data:`limbkit.sim.sensors.ERROR_MODEL`).

    Attributes
    ----------
    gyr_noise_density_rad_s : float
        Gyro white-noise density ND_g (rad/s/sqrt(Hz), one-sided): process noise of the orientation.
    gyr_bias_random_walk_rad_s : float
        Bias random walk (rad/s/sqrt(s)): process noise of the bias states.
    gyr_bias_initial_sigma_rad_s : float
        1-sigma of the power-up bias, the bias states' initial standard deviation.
    acc_noise_density_mps2 : float
        Accelerometer white-noise density ND_a (m/s^2/sqrt(Hz)).
    acc_disturbance_density_mps2 : float
        Density ND_d (m/s^2/sqrt(Hz)) of the movement's acceleration as the filter models it (white, zero mean).
    mag_weight : float
        Magnetometer weighting factor w: heading measurement variance = inclination variance / w^2.
    warmup_s : float
        Time the filter runs at rest in the first pose before the recording starts.
    """

    gyr_noise_density_rad_s: float
    gyr_bias_random_walk_rad_s: float
    gyr_bias_initial_sigma_rad_s: float
    acc_noise_density_mps2: float
    acc_disturbance_density_mps2: float
    mag_weight: float = 1.0
    warmup_s: float = 0.0

    def as_dict(self) -> dict:
        """The parameters as plain floats (JSON-ready)."""
        return {k: float(v) for k, v in asdict(self).items()}

    def tilt_time_constant_s(self) -> float:
        """Time constant of the inclination correction without the bias states, ``ND_theta / sqrt(2 q_g)``.

        For a random-walk state with per-step process variance ``Q = q_g dt`` and per-sample measurement variance
        ``R = ND_theta^2 fs / 2`` the steady gain is ``K ~ sqrt(Q / R)`` when small, so the correction's time
        constant ``1 / (K fs) = ND_theta / ND_g`` (rad/sqrt(Hz) over rad/s/sqrt(Hz)) does not depend on the rate.
        """
        nd_theta = math.hypot(self.acc_noise_density_mps2, self.acc_disturbance_density_mps2) / G_MPS2
        return nd_theta / self.gyr_noise_density_rad_s


def initial_orientation(acc, mag) -> np.ndarray:
    """``R_GS`` from one specific-force and one field sample: gravity up (G z), the field's horizontal part north
    (G x). Returns a scalar-first quaternion.
    """
    acc = np.asarray(acc, dtype=float)
    mag = np.asarray(mag, dtype=float)
    z = acc / np.linalg.norm(acc)
    horizontal = mag - (mag @ z) * z
    x = horizontal / np.linalg.norm(horizontal)
    y = np.cross(z, x)
    # Rows of R_GS are the G axes seen in S.
    return frames.quat_canonical(frames.quat_from_matrix(np.stack([x, y, z])))


def onboard_orientation(
    acc, gyr, mag, fs_hz: float, parameters: FilterParameters, *, warmup=None, return_bias: bool = False
):
    """The MTx's orientation output, computed by the filter model from its calibrated sensor data.

    Parameters
    ----------
    acc, gyr, mag : (N, 3) array_like
        Calibrated specific force (m/s^2), rate (rad/s) and magnetic field (any unit: only its direction is used),
        sensor frame S, at ``fs_hz``.
    fs_hz : float
        Sample rate (the filter runs at it).
    parameters : FilterParameters
    warmup : tuple of three (M, 3) arrays, optional
        Samples the filter processes before the first one of ``acc, gyr, mag`` (the device at rest before the
        recording starts); not part of the output. The filter is initialised from the first of them.
    return_bias : bool
        Also return the bias estimate per sample.

    Returns
    -------
    (N, 4) ndarray
        ``R_GS`` (NWU, scalar-first, canonical sign), one per input sample; with ``return_bias`` a tuple
        ``(q, bias (N, 3))``.
    """
    acc = np.ascontiguousarray(acc, dtype=np.float64)
    gyr = np.ascontiguousarray(gyr, dtype=np.float64)
    mag = np.ascontiguousarray(mag, dtype=np.float64)
    if not (acc.shape == gyr.shape == mag.shape) or acc.ndim != 2 or acc.shape[1] != 3:
        raise ValueError(f"acc {acc.shape}, gyr {gyr.shape} and mag {mag.shape} must all be (N, 3)")
    n_warm = 0
    if warmup is not None:
        w_acc, w_gyr, w_mag = (np.ascontiguousarray(w, dtype=np.float64) for w in warmup)
        n_warm = len(w_acc)
        acc = np.concatenate([w_acc, acc])
        gyr = np.concatenate([w_gyr, gyr])
        mag = np.concatenate([w_mag, mag])
    if len(acc) == 0:
        empty = np.zeros((0, 4))
        return (empty, np.zeros((0, 3))) if return_bias else empty
    p = parameters
    dt = 1.0 / float(fs_hz)
    var_tilt = (p.acc_noise_density_mps2**2 + p.acc_disturbance_density_mps2**2) * fs_hz / 2.0 / G_MPS2**2
    var_heading = var_tilt / p.mag_weight**2
    q0 = initial_orientation(acc[0], mag[0])
    q, bias = xkf_run(
        q0,
        acc,
        gyr,
        mag,
        dt,
        p.gyr_noise_density_rad_s**2 / 2.0 * dt,
        p.gyr_bias_random_walk_rad_s**2 * dt,
        p.gyr_bias_initial_sigma_rad_s**2,
        var_tilt,
        var_heading,
        G_MPS2,
    )
    q = frames.quat_canonical(q[n_warm:])
    return (q, bias[n_warm:]) if return_bias else q


# ----------------------------------------------------------------------------------------------------------------
# The compiled filter loop
# ----------------------------------------------------------------------------------------------------------------
# fastmath stays off: the result must not depend on the processor's vector units (ARCHITECTURE.md, Reproducibility).


@njit(cache=True)
def _rotation_matrix(q0, q1, q2, q3, out):
    out[0, 0] = 1.0 - 2.0 * (q2 * q2 + q3 * q3)
    out[0, 1] = 2.0 * (q1 * q2 - q0 * q3)
    out[0, 2] = 2.0 * (q1 * q3 + q0 * q2)
    out[1, 0] = 2.0 * (q1 * q2 + q0 * q3)
    out[1, 1] = 1.0 - 2.0 * (q1 * q1 + q3 * q3)
    out[1, 2] = 2.0 * (q2 * q3 - q0 * q1)
    out[2, 0] = 2.0 * (q1 * q3 - q0 * q2)
    out[2, 1] = 2.0 * (q2 * q3 + q0 * q1)
    out[2, 2] = 1.0 - 2.0 * (q1 * q1 + q2 * q2)


@njit(cache=True)
def _quat_exp(vx, vy, vz):
    """Quaternion of the rotation vector v (rad)."""
    angle = math.sqrt(vx * vx + vy * vy + vz * vz)
    if angle < 1e-12:
        return 1.0, 0.5 * vx, 0.5 * vy, 0.5 * vz
    s = math.sin(0.5 * angle) / angle
    return math.cos(0.5 * angle), s * vx, s * vy, s * vz


@njit(cache=True)
def _quat_mul(a0, a1, a2, a3, b0, b1, b2, b3):
    return (
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
        a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
    )


@njit(cache=True)
def _joseph_update(p, h, r_inv_s, k, tmp, tmp2, m):
    """P <- (I - K H) P (I - K H)^T + K R K^T for ``m`` scalar-equivalent rows, in place.

    ``h`` (m, 6), ``k`` (6, m) the gain, ``r_inv_s`` (m, m) the measurement covariance R.
    """
    # A = I - K H into tmp
    for i in range(6):
        for j in range(6):
            acc = 1.0 if i == j else 0.0
            for a in range(m):
                acc -= k[i, a] * h[a, j]
            tmp[i, j] = acc
    # tmp2 = A P
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for a in range(6):
                acc += tmp[i, a] * p[a, j]
            tmp2[i, j] = acc
    # P = tmp2 A^T + K R K^T
    for i in range(6):
        for j in range(6):
            acc = 0.0
            for a in range(6):
                acc += tmp2[i, a] * tmp[j, a]
            for a in range(m):
                for b in range(m):
                    acc += k[i, a] * r_inv_s[a, b] * k[j, b]
            p[i, j] = acc
    for i in range(6):
        for j in range(i + 1, 6):
            mean = 0.5 * (p[i, j] + p[j, i])
            p[i, j] = mean
            p[j, i] = mean


@njit(cache=True)
def xkf_run(q_init, acc, gyr, mag, dt, q_angle, q_bias, p_bias0, var_tilt, var_heading, g):
    """The error-state filter over all samples (see the module docstring); returns (q (N, 4), bias (N, 3)).

    ``q_angle``, ``q_bias``: per-step process variances of the orientation and bias errors; ``p_bias0``: initial
    bias variance; ``var_tilt``, ``var_heading``: per-sample measurement variances (rad^2).
    """
    n = acc.shape[0]
    q_out = np.empty((n, 4))
    b_out = np.empty((n, 3))
    p = np.zeros((6, 6))
    p[0, 0] = var_tilt
    p[1, 1] = var_tilt
    p[2, 2] = var_heading
    for i in range(3, 6):
        p[i, i] = p_bias0
    rot = np.empty((3, 3))
    fp = np.empty((6, 6))
    tmp = np.empty((6, 6))
    tmp2 = np.empty((6, 6))
    h_acc = np.zeros((2, 6))
    h_acc[0, 1] = -1.0
    h_acc[1, 0] = 1.0
    h_mag = np.zeros((1, 6))
    h_mag[0, 2] = -1.0
    r_acc = np.zeros((2, 2))
    r_acc[0, 0] = var_tilt
    r_acc[1, 1] = var_tilt
    r_mag = np.zeros((1, 1))
    r_mag[0, 0] = var_heading
    k_acc = np.empty((6, 2))
    k_mag = np.empty((6, 1))
    dx = np.empty(6)
    q0, q1, q2, q3 = q_init[0], q_init[1], q_init[2], q_init[3]
    b0 = 0.0
    b1 = 0.0
    b2 = 0.0
    for k in range(n):
        if k > 0:
            # -- prediction: trapezoidal bias-corrected rate, exact exponential (body-frame increment)
            wx = 0.5 * (gyr[k - 1, 0] + gyr[k, 0]) - b0
            wy = 0.5 * (gyr[k - 1, 1] + gyr[k, 1]) - b1
            wz = 0.5 * (gyr[k - 1, 2] + gyr[k, 2]) - b2
            d0, d1, d2, d3 = _quat_exp(wx * dt, wy * dt, wz * dt)
            q0, q1, q2, q3 = _quat_mul(q0, q1, q2, q3, d0, d1, d2, d3)
            norm = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
            q0, q1, q2, q3 = q0 / norm, q1 / norm, q2 / norm, q3 / norm
            _rotation_matrix(q0, q1, q2, q3, rot)
            # P <- F P F^T + Q with F = [[I, -R dt], [0, I]]
            for i in range(6):
                for j in range(6):
                    acc_ij = p[i, j]
                    if i < 3:
                        for a in range(3):
                            acc_ij -= rot[i, a] * dt * p[3 + a, j]
                    fp[i, j] = acc_ij
            for i in range(6):
                for j in range(6):
                    acc_ij = fp[i, j]
                    if j < 3:
                        for a in range(3):
                            acc_ij -= fp[i, 3 + a] * rot[j, a] * dt
                    p[i, j] = acc_ij
            for i in range(3):
                p[i, i] += q_angle
                p[3 + i, 3 + i] += q_bias
        else:
            _rotation_matrix(q0, q1, q2, q3, rot)
        # -- inclination: the horizontal part of the specific force in G, in units of g
        fx = (rot[0, 0] * acc[k, 0] + rot[0, 1] * acc[k, 1] + rot[0, 2] * acc[k, 2]) / g
        fy = (rot[1, 0] * acc[k, 0] + rot[1, 1] * acc[k, 1] + rot[1, 2] * acc[k, 2]) / g
        if math.isfinite(fx) and math.isfinite(fy):
            # S = H P H^T + R (2 x 2); K = P H^T S^-1
            s00 = p[1, 1] + r_acc[0, 0]
            s01 = -p[1, 0]
            s11 = p[0, 0] + r_acc[1, 1]
            det = s00 * s11 - s01 * s01
            i00 = s11 / det
            i01 = -s01 / det
            i11 = s00 / det
            for i in range(6):
                ph0 = -p[i, 1]
                ph1 = p[i, 0]
                k_acc[i, 0] = ph0 * i00 + ph1 * i01
                k_acc[i, 1] = ph0 * i01 + ph1 * i11
            for i in range(6):
                dx[i] = k_acc[i, 0] * fx + k_acc[i, 1] * fy
            _joseph_update(p, h_acc, r_acc, k_acc, tmp, tmp2, 2)
            e0, e1, e2, e3 = _quat_exp(dx[0], dx[1], dx[2])
            q0, q1, q2, q3 = _quat_mul(e0, e1, e2, e3, q0, q1, q2, q3)
            b0 += dx[3]
            b1 += dx[4]
            b2 += dx[5]
            _rotation_matrix(q0, q1, q2, q3, rot)
        # -- heading: the azimuth of the field's horizontal part in G (magnetic north is G x)
        mx = rot[0, 0] * mag[k, 0] + rot[0, 1] * mag[k, 1] + rot[0, 2] * mag[k, 2]
        my = rot[1, 0] * mag[k, 0] + rot[1, 1] * mag[k, 1] + rot[1, 2] * mag[k, 2]
        mz = rot[2, 0] * mag[k, 0] + rot[2, 1] * mag[k, 1] + rot[2, 2] * mag[k, 2]
        horizontal = math.sqrt(mx * mx + my * my)
        if math.isfinite(horizontal) and horizontal > 0.1 * math.sqrt(horizontal * horizontal + mz * mz):
            psi = math.atan2(my, mx)
            s = p[2, 2] + r_mag[0, 0]
            for i in range(6):
                k_mag[i, 0] = -p[i, 2] / s
            for i in range(6):
                dx[i] = k_mag[i, 0] * psi
            _joseph_update(p, h_mag, r_mag, k_mag, tmp, tmp2, 1)
            e0, e1, e2, e3 = _quat_exp(dx[0], dx[1], dx[2])
            q0, q1, q2, q3 = _quat_mul(e0, e1, e2, e3, q0, q1, q2, q3)
            b0 += dx[3]
            b1 += dx[4]
            b2 += dx[5]
        norm = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        q0, q1, q2, q3 = q0 / norm, q1 / norm, q2 / norm, q3 / norm
        q_out[k, 0] = q0
        q_out[k, 1] = q1
        q_out[k, 2] = q2
        q_out[k, 3] = q3
        b_out[k, 0] = b0
        b_out[k, 1] = b1
        b_out[k, 2] = b2
    return q_out, b_out
