"""The paper's four orientation estimators (Sec. III.B.1, eq. 1-14), written to be read beside the paper.

Every estimator has the signature ``f(gyr, acc, mag=None, *, fs_hz, **params) -> (N, 4)`` and returns the
orientation ``R_GS`` (sensor to global) as scalar-first quaternions in the North-West-Up frame. Inputs:
``gyr`` in rad/s, ``acc`` in m/s^2 (specific force, +g on the axis pointing up at rest), ``mag`` in any unit
(its direction is used), all in the sensor frame, sampled at the constant rate ``fs_hz``.

Sample ``k`` of the output is the orientation after sample ``k``: ``q[0]`` is the initial orientation and
for ``k >= 1`` the filters propagate with ``gyr[k]`` over ``dt = 1 / fs_hz`` and then correct with
``acc[k]`` and ``mag[k]``. Bad samples follow the policy of :mod:`limbkit.orientation._inputs` (gyroscope
gaps bridged, unusable accelerometer/magnetometer samples skipped, a warning either way).

These are the readable reference implementations: plain per-sample loops (the Kalman filter on
``filterpy.kalman.KalmanFilter``). The compiled kernels in :mod:`limbkit.orientation.fast` compute the same
numbers to 1e-9 orders of magnitude faster; the tests hold them to that.

Where the printed equations and the NWU frame disagree
------------------------------------------------------
With ``R_GS = Rz(yaw) Ry(pitch) Rx(roll)`` (eq. 6) a static accelerometer reads
``g [-sin(pitch), cos(pitch) sin(roll), cos(pitch) cos(roll)]``. Hence, self-consistently with eq. 6 and 7:

* roll ``= atan2(acc_y, acc_z)``. Eq. (1) as printed, ``atan(acc_y / sqrt(acc_x^2 + acc_z^2))``, is the
  elevation of the sensor's y axis above the horizontal; it equals the Z-Y'-X'' roll only at zero pitch.
* pitch ``= atan2(-acc_x, sqrt(acc_y^2 + acc_z^2))`` (``= -asin(acc_x / g)``, the accelerometer form of eq.
  7's ``-asin(R31)``). Eq. (2) as printed has the opposite sign: in NWU a positive pitch turns the x axis
  down, where the accelerometer reads a negative ``acc_x``.
* heading (eq. 3) is used exactly as printed, ``Xh = mx cos(theta) + my sin(theta) sin(phi) + mz sin(theta)
  cos(phi)``, ``Yh = -my cos(phi) + mz sin(phi)``, with ``atan2(Yh, Xh)`` for the full +-180 deg range: these
  are the horizontal components of the field de-rotated by pitch and roll, and yaw is measured from
  magnetic north towards west.

:func:`acc_tilt_angles_as_printed` keeps the printed eq. (1)-(2) for comparison.
"""

from __future__ import annotations

import numpy as np

from limbkit import frames
from limbkit.orientation._inputs import (
    PreparedInputs,
    as_initial_quaternion,
    check_fs_hz,
    first_valid_index,
    prepare_inputs,
)

# Recommended parameters (the defaults of the estimators and of their compiled twins). The filter
# constants were chosen on the slow undisturbed BROAD trials (total-error RMSE), the closest of that
# benchmark to rehabilitation movements; they are round values near the optimum, not fitted numbers.
COMPLEMENTARY_TIME_CONSTANT_S = 2.0
"""Default time constant of the complementary filters; ``alpha = 1 / (1 + time_constant_s * fs_hz)``."""

PITCH_LIMIT_RAD = float(np.deg2rad(80.0))
"""Beyond this |pitch| the Euler complementary filter blends in rotation space (see :func:`complementary`)."""

KALMAN_GYR_NOISE_RPS = 0.01
"""Standard deviation of the gyroscope rate error per sample (rad/s) that sets the Kalman filter's Q."""

KALMAN_ACC_NOISE_MPS2 = 0.2
"""Standard deviation of the accelerometer error per axis (m/s^2, incl. motion) that sets the tilt part of R."""

KALMAN_MAG_NOISE = 0.02
"""Standard deviation of each magnetometer axis as a fraction of the field magnitude (heading part of R)."""

KALMAN_INITIAL_STD_RAD = 0.1
"""Standard deviation of each rotation component of the initial orientation (sets P0)."""

HEADING_STD_WITHOUT_MAG_RAD = float(np.pi)
"""Heading standard deviation given to a measurement that has no magnetometer: an uninformative heading."""


# --- eq. (1)-(3): orientation from the accelerometer and the magnetometer -----------------------------------


def acc_mag_parts(acc: np.ndarray, mag: np.ndarray | None):
    """Eq. (1)-(3) on whole arrays: ``[yaw, pitch, roll]`` and the horizontal fraction of the field."""
    ax, ay, az = acc[:, 0], acc[:, 1], acc[:, 2]
    roll = np.arctan2(ay, az)
    pitch = np.arctan2(-ax, np.sqrt(ay * ay + az * az))
    if mag is None:
        return np.column_stack([np.zeros_like(roll), pitch, roll]), np.zeros_like(roll)
    mx, my, mz = mag[:, 0], mag[:, 1], mag[:, 2]
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    xh = mx * cp + my * sp * sr + mz * sp * cr
    yh = -my * cr + mz * sr
    yaw = np.arctan2(yh, xh)
    with np.errstate(invalid="ignore", divide="ignore"):
        horizontal_fraction = np.sqrt(xh * xh + yh * yh) / np.sqrt(mx * mx + my * my + mz * mz)
    return np.column_stack([yaw, pitch, roll]), horizontal_fraction


def acc_mag_angles(acc, mag=None) -> np.ndarray:
    """Paper eq. (1)-(3): Euler angles ``[yaw, pitch, roll]`` (rad) from the accelerometer and magnetometer.

    Roll and pitch come from the direction of gravity, yaw from the tilt-compensated magnetic field, in the
    signs that are consistent with NWU and eq. (6) (see the module docstring for the difference from the
    printed eq. 1-2). Valid for a sensor at rest or moving slowly: the accelerometer is taken to measure
    gravity only.

    Parameters
    ----------
    acc : (N, 3) array_like
        Specific force, m/s^2 (any unit works: only the direction is used).
    mag : (N, 3) array_like or None
        Magnetic field, any unit. Without it yaw is 0 (roll and pitch only, as for the Wii Remote).

    Returns
    -------
    (N, 3) ndarray
        ``[yaw, pitch, roll]`` in rad; rows whose accelerometer sample is unusable (non-finite or zero norm)
        are NaN, and so is yaw where the magnetometer sample is unusable.
    """
    prepared = prepare_inputs(np.zeros_like(np.asarray(acc, dtype=float)), acc, mag, warn=False)
    angles, _ = acc_mag_parts(prepared.acc_mps2, prepared.mag)
    angles[~prepared.acc_valid] = np.nan
    if mag is not None:
        angles[~prepared.mag_valid, 0] = np.nan
    return angles


def acc_tilt_angles_as_printed(acc) -> np.ndarray:
    """Paper eq. (1)-(2) exactly as printed: ``[pitch, roll]`` (rad), for comparison only.

    ``roll = atan(acc_y / sqrt(acc_x^2 + acc_z^2))`` and ``pitch = atan(acc_x / sqrt(acc_y^2 + acc_z^2))``:
    the elevations of the sensor's y and x axes, range +-90 deg. They differ from the Z-Y'-X'' angles of
    eq. (6)-(7) (see :func:`acc_mag_angles`) in the sign of pitch and, away from zero pitch, in roll.
    """
    a = np.asarray(acc, dtype=float)
    ax, ay, az = a[:, 0], a[:, 1], a[:, 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        roll = np.arctan(ay / np.sqrt(ax * ax + az * az))
        pitch = np.arctan(ax / np.sqrt(ay * ay + az * az))
    return np.column_stack([pitch, roll])


def initial_orientation(prepared: PreparedInputs) -> np.ndarray:
    """The default initial orientation of every filter: the acc&mag estimate of the first usable sample.

    The first sample where the accelerometer (and, when there is a magnetometer, the magnetometer too) is
    usable; if the magnetometer is never usable together with the accelerometer, the first usable
    accelerometer sample with yaw 0; if the accelerometer is never usable, the identity.
    """
    both = prepared.acc_valid & (prepared.mag_valid if prepared.mag is not None else True)
    index = first_valid_index(both)
    use_mag = prepared.mag is not None
    if index is None:
        index = first_valid_index(prepared.acc_valid)
        use_mag = False
    if index is None:
        return np.array([1.0, 0.0, 0.0, 0.0])
    acc = prepared.acc_mps2[index : index + 1]
    mag = prepared.mag[index : index + 1] if use_mag else None
    angles, _ = acc_mag_parts(acc, mag)
    yaw, pitch, roll = angles[0]
    return frames.euler_zyx_to_quat(yaw, pitch, roll)


def prepared_period_and_start(gyr, acc, mag, fs_hz, q0):
    """The prepared inputs, the sample period (s) and the initial orientation ``R_GS`` of an estimate."""
    prepared = prepare_inputs(gyr, acc, mag)
    dt = 1.0 / check_fs_hz(fs_hz)
    q_start = initial_orientation(prepared) if q0 is None else as_initial_quaternion(q0)
    return prepared, dt, q_start


def acc_mag(gyr, acc, mag=None, *, fs_hz) -> np.ndarray:
    """Orientation from the accelerometer and magnetometer alone (eq. 1-3, then eq. 11), sample by sample.

    Parameters
    ----------
    gyr : (N, 3) array_like or None
        Not used (kept for the common signature); its shape is checked when given.
    acc, mag : (N, 3) array_like
        See :func:`acc_mag_angles`. Without ``mag`` the yaw is 0.
    fs_hz : float
        Not used (the estimate has no memory); checked for the common signature.

    Returns
    -------
    (N, 4) ndarray
        ``R_GS`` quaternions; NaN rows where the accelerometer (or the given magnetometer) is unusable.
    """
    check_fs_hz(fs_hz)
    acc_array = np.asarray(acc, dtype=float)
    prepared = prepare_inputs(np.zeros_like(acc_array) if gyr is None else gyr, acc_array, mag)
    angles, _ = acc_mag_parts(prepared.acc_mps2, prepared.mag)
    q = frames.euler_zyx_to_quat(angles[:, 0], angles[:, 1], angles[:, 2])
    unusable = ~prepared.acc_valid
    if mag is not None:
        unusable |= ~prepared.mag_valid
    q[unusable] = np.nan
    return q


# --- eq. (4)-(5): gyroscope integration ----------------------------------------------------------------------


def rotvec_to_quat(rotvec: np.ndarray) -> np.ndarray:
    """The exponential map: quaternion of a rotation by ``|rotvec|`` about ``rotvec`` (zero-safe)."""
    angle = np.sqrt(rotvec @ rotvec)
    if angle == 0.0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return np.concatenate([[np.cos(0.5 * angle)], np.sin(0.5 * angle) / angle * rotvec])


def _skew(v: np.ndarray) -> np.ndarray:
    """``[v]x``, the matrix of the cross product ``v x .``."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def gyro(gyr, acc=None, mag=None, *, fs_hz, q0=None, method: str = "exponential") -> np.ndarray:
    """Orientation by integrating the gyroscope from a known start (eq. 4-5).

    A gyroscope measures the rate ``w`` in the *sensor* frame, so a step rotates about a sensor axis and
    multiplies on the right: ``R_GS(t + dt) = R_GS(t) R(dt)``, ``q(t + dt) = q(t) * dq``. The paper's eq. (5),
    ``R(t + dt) = R(dt) R(t)``, is the same update written for a rate expressed in the global frame; with the
    body rate of a gyroscope the left product would rotate about the wrong (global) axes.

    Parameters
    ----------
    gyr : (N, 3) array_like
        Angular rate, rad/s, sensor frame.
    acc, mag : (N, 3) array_like or None
        Used only for the default initial orientation.
    fs_hz : float
        Sampling rate.
    q0 : (4,) array_like or None
        Initial orientation ``R_GS``; default the acc&mag estimate of the first usable sample
        (:func:`initial_orientation`).
    method : {"exponential", "small_angle"}
        ``"exponential"`` (recommended): ``R(dt) = exp([w dt]x)``, exact for a rate that is constant over the
        step. ``"small_angle"``: the paper's eq. (4), ``R(dt) = I + [w dt]x``, its first-order truncation;
        the product is not a rotation, so it is re-orthonormalised after every step by the polar
        decomposition (the nearest rotation matrix, through the SVD). Each step then turns by
        ``atan(|w| dt)`` instead of ``|w| dt``, an angle error of about ``(|w| dt)^3 / 3`` per step.

    Returns
    -------
    (N, 4) ndarray
        ``R_GS`` quaternions; ``q[0] = q0`` and ``q[k]`` has integrated ``gyr[1..k]``.
    """
    if method not in ("exponential", "small_angle"):
        raise ValueError(f"method must be 'exponential' or 'small_angle', got {method!r}")
    prepared, dt, q = prepared_period_and_start(gyr, acc, mag, fs_hz, q0)
    out = np.empty((prepared.n_samples, 4))
    out[0] = q
    if method == "exponential":
        for k in range(1, prepared.n_samples):
            q = frames.quat_multiply(q, rotvec_to_quat(prepared.gyr_rps[k] * dt))
            q = q / np.linalg.norm(q)
            out[k] = q
        return out
    rotation = frames.quat_to_matrix(q)
    for k in range(1, prepared.n_samples):
        product = rotation @ (np.eye(3) + _skew(prepared.gyr_rps[k] * dt))  # eq. (4) on the right, eq. (5)
        u, _, vt = np.linalg.svd(product)
        rotation = u @ vt  # polar decomposition: the rotation nearest to the product
        q = frames.quat_align_sign(frames.quat_from_matrix(rotation), q)
        out[k] = q
    return out


def gyro_small_angle(gyr, acc=None, mag=None, *, fs_hz, q0=None) -> np.ndarray:
    """:func:`gyro` with the paper's small-angle step (eq. 4), for the estimator registry."""
    return gyro(gyr, acc, mag, fs_hz=fs_hz, q0=q0, method="small_angle")


# --- eq. (8): complementary filter ---------------------------------------------------------------------------


def complementary(
    gyr,
    acc,
    mag=None,
    *,
    fs_hz,
    alpha: float | None = None,
    pitch_limit_rad: float = PITCH_LIMIT_RAD,
    q0=None,
) -> np.ndarray:
    """The paper's complementary filter (eq. 8): a per-sample blend of Euler angles.

    At each sample the previous orientation is propagated by the gyroscope (``R(t-1) exp([w dt]x)``, the
    exact form of eq. 4-5 with the body-frame rate on the right), converted to Euler angles by eq. (7), and
    blended with the acc&mag angles of eq. (1)-(3), then turned back into a rotation by eq. (11)::

        angles_t = (1 - alpha) * angles_gyro + alpha * angles_acc&mag

    written as ``angles_gyro + alpha * wrap(angles_acc&mag - angles_gyro)`` so that roll and yaw blend across
    +-180 deg the short way round (then wrapped into [-pi, pi)); pitch lies in [-90, 90] deg and needs no
    wrapping. The initial condition is the acc&mag estimate of the first usable sample. The state carried
    from sample to sample is the rotation itself, not the angles, so a sample without a usable
    accelerometer is pure propagation and never goes through an Euler round trip.

    Pitch = +-90 deg: there roll and yaw are not separable (gimbal lock), the accelerometer's roll
    ``atan2(acc_y, acc_z)`` divides noise by ``cos(pitch)``, and two Euler triples of nearly the same
    rotation can differ by up to 180 deg in roll and yaw, so that blending them angle by angle can turn the
    estimate the wrong way. When the propagated or the measured |pitch| exceeds ``pitch_limit_rad``, that
    sample is therefore blended in rotation space instead, exactly as in :func:`complementary_quaternion`
    (the fraction ``alpha`` of the tilt error and of the heading error, which is eq. 8 to first order), and
    the result is converted back to Euler angles by eq. (7). Outside that band the filter is eq. (8)
    unchanged.

    Parameters
    ----------
    gyr, acc, mag : (N, 3) array_like
        rad/s, m/s^2, any unit. Without ``mag`` (or where a magnetometer sample is unusable) yaw is not
        corrected: it is integrated from the gyroscope (relative yaw, as for the Wii Remote).
    fs_hz : float
        Sampling rate.
    alpha : float or None
        Weight of the acc&mag angles per sample, in [0, 1]; 0 is pure gyroscope integration, 1 is acc&mag
        alone; the time constant is ``(1 - alpha) / (alpha fs_hz)`` seconds. The paper gives no value; None
        takes the one of ``COMPLEMENTARY_TIME_CONSTANT_S`` (2 s) at this ``fs_hz``
        (:func:`complementary_alpha`).
    pitch_limit_rad : float
        Edge of the gimbal-lock band (see above).
    q0 : (4,) array_like or None
        Initial orientation; default the acc&mag estimate of the first usable sample.

    Returns
    -------
    (N, 4) ndarray
        ``R_GS`` quaternions, a continuous series (no jumps between ``q`` and ``-q``).
    """
    alpha = _alpha(alpha, fs_hz)
    prepared, dt, q = prepared_period_and_start(gyr, acc, mag, fs_hz, q0)
    angles_am, _ = acc_mag_parts(prepared.acc_mps2, prepared.mag)
    out = np.empty((prepared.n_samples, 4))
    out[0] = q
    for k in range(1, prepared.n_samples):
        q = frames.quat_multiply(q, rotvec_to_quat(prepared.gyr_rps[k] * dt))  # R(t-1) exp([w dt]x)
        q = q / np.linalg.norm(q)
        if prepared.acc_valid[k]:
            yaw, pitch, roll = frames.quat_to_euler_zyx(q)  # eq. (7): the gyro-propagated angles
            yaw_am, pitch_am, roll_am = angles_am[k]
            if abs(pitch) <= pitch_limit_rad and abs(pitch_am) <= pitch_limit_rad:  # eq. (8)
                pitch = pitch + alpha * (pitch_am - pitch)
                roll = frames.wrap_angle(roll + alpha * frames.wrap_angle(roll_am - roll))
                if prepared.mag_valid[k]:
                    yaw = frames.wrap_angle(yaw + alpha * frames.wrap_angle(yaw_am - yaw))
                # eq. (11); its sign chosen next to the propagated q, so that the series is continuous
                q = frames.quat_align_sign(frames.euler_zyx_to_quat(yaw, pitch, roll), q)
            else:  # gimbal-lock band: the same blend in rotation space
                q = _blend_in_rotation_space(q, prepared, k, alpha)
        out[k] = q
    return out


def _tilt_error(q: np.ndarray, acc: np.ndarray) -> tuple[np.ndarray, float]:
    """Axis and angle (global frame) of the shortest arc taking the measured up direction to the vertical.

    ``v = R(q) acc/|acc|`` is where the prediction ``q`` puts the measured up direction; the shortest arc to
    the vertical turns about the horizontal axis ``v x z``, so it changes the inclination only, never the
    heading.
    """
    v = frames.rotate_to_global(q, acc / np.linalg.norm(acc))
    horizontal = np.hypot(v[0], v[1])
    if horizontal > 0.0:
        return np.array([v[1], -v[0], 0.0]) / horizontal, float(np.arctan2(horizontal, v[2]))
    if v[2] < 0.0:  # measured up exactly opposite the predicted one: any horizontal axis does
        return np.array([1.0, 0.0, 0.0]), float(np.pi)
    return np.array([1.0, 0.0, 0.0]), 0.0


def _axis_angle_quat(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    return np.concatenate([[np.cos(0.5 * angle_rad)], np.sin(0.5 * angle_rad) * axis])


def _heading_error(q: np.ndarray, mag: np.ndarray) -> float:
    """Angle (rad) from north to the horizontal part of the field as ``q`` puts it in the global frame."""
    h = frames.rotate_to_global(q, mag)
    if h[0] == 0.0 and h[1] == 0.0:
        return 0.0  # a vertical field has no heading
    return float(np.arctan2(h[1], h[0]))


def _blend_in_rotation_space(q: np.ndarray, prepared: PreparedInputs, k: int, alpha: float) -> np.ndarray:
    """Rotate ``q`` by the fraction ``alpha`` of its tilt error and, with a usable magnetometer, of its heading error.

    The heading error is measured on ``q`` with its tilt fully corrected, so that a remaining tilt error
    does not leak into the heading through the vertical component of the field.
    """
    axis, angle = _tilt_error(q, prepared.acc_mps2[k])
    q_out = frames.quat_multiply(_axis_angle_quat(axis, alpha * angle), q)
    if prepared.mag_valid[k]:
        q_level = frames.quat_multiply(_axis_angle_quat(axis, angle), q)
        heading = _heading_error(q_level, prepared.mag[k])
        q_out = frames.quat_multiply(_axis_angle_quat(np.array([0.0, 0.0, 1.0]), -alpha * heading), q_out)
    return q_out / np.linalg.norm(q_out)


def complementary_quaternion(gyr, acc, mag=None, *, fs_hz, alpha: float | None = None, q0=None) -> np.ndarray:
    """Complementary filter in quaternion form: eq. (8)'s blend without Euler angles, hence no singularity.

    Each sample: propagate ``q = q * exp(w dt / 2)`` (body rate, right product); rotate by the fraction
    ``alpha`` of the shortest arc that brings the measured up direction to the vertical (tilt, about a
    horizontal global axis); then, with a magnetometer, rotate about the vertical by ``alpha`` times the
    angle between the horizontal field and north (heading), that angle being measured with the tilt fully
    corrected so that tilt and heading converge independently. To first order in the error this is eq. (8) with
    the same ``alpha``; the tilt and heading corrections are separated so that a magnetic disturbance never
    tilts the estimate, and nothing depends on Euler angles.

    Parameters
    ----------
    gyr, acc, mag : (N, 3) array_like
        rad/s, m/s^2, any unit. Without ``mag`` the heading is integrated from the gyroscope only.
    fs_hz : float
        Sampling rate.
    alpha : float or None
        Fraction of the acc&mag correction applied per sample, in [0, 1]; None as in :func:`complementary`.
    q0 : (4,) array_like or None
        Initial orientation; default the acc&mag estimate of the first usable sample.

    Returns
    -------
    (N, 4) ndarray
        ``R_GS`` quaternions.
    """
    alpha = _alpha(alpha, fs_hz)
    prepared, dt, q = prepared_period_and_start(gyr, acc, mag, fs_hz, q0)
    out = np.empty((prepared.n_samples, 4))
    out[0] = q
    for k in range(1, prepared.n_samples):
        q = frames.quat_multiply(q, rotvec_to_quat(prepared.gyr_rps[k] * dt))
        q = q / np.linalg.norm(q)
        if prepared.acc_valid[k]:
            q = _blend_in_rotation_space(q, prepared, k, alpha)
        out[k] = q
    return out


def complementary_alpha(time_constant_s: float, fs_hz: float) -> float:
    """The eq. (8) weight ``alpha`` that gives a first-order time constant ``time_constant_s`` at ``fs_hz``.

    ``y_t = (1 - alpha) y_t-1 + alpha x_t`` relaxes with ``tau = dt (1 - alpha) / alpha``, hence
    ``alpha = 1 / (1 + tau fs_hz)``.
    """
    return 1.0 / (1.0 + float(time_constant_s) * check_fs_hz(fs_hz))


def _alpha(alpha, fs_hz) -> float:
    if alpha is None:
        return complementary_alpha(COMPLEMENTARY_TIME_CONSTANT_S, fs_hz)
    return _check_fraction(alpha, "alpha")


def _check_fraction(value, name: str) -> float:
    value = float(value)
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must lie in [0, 1], got {value!r}")
    return value


# --- eq. (9)-(14): quaternion Kalman filter ------------------------------------------------------------------


def omega_matrix(gyr_rps: np.ndarray) -> np.ndarray:
    """The 4x4 matrix ``Omega(w)`` of eq. (9) with ``Omega(w) q = q * [0, w]`` (body rate, right product)."""
    wx, wy, wz = gyr_rps
    return np.array(
        [
            [0.0, -wx, -wy, -wz],
            [wx, 0.0, wz, -wy],
            [wy, -wz, 0.0, wx],
            [wz, wy, -wx, 0.0],
        ]
    )


def kalman_measurement_covariance(z: np.ndarray, tilt_std_rad: float, heading_std_rad: float) -> np.ndarray:
    """R of a measured quaternion ``z`` whose tilt and heading errors are independent small rotations.

    An error rotation ``d`` (global frame) changes ``z`` by ``dq = 1/2 [0, d] * z``. With standard deviation
    ``tilt_std_rad`` about each horizontal axis and ``heading_std_rad`` about the vertical, the covariance is
    ``1/4 G diag(tilt^2, tilt^2, heading^2) G^T`` where the columns of ``G`` are ``[0, e_i] * z``; they are
    orthonormal and orthogonal to ``z``, so that, completed by ``tilt^2 / 4 z z^T``, ::

        R = tilt^2 / 4 * I + (heading^2 - tilt^2) / 4 * h h^T,   h = [-z3, -z2, z1, z0]

    (``h`` is the change of ``z`` under a rotation about the vertical). The completing ``tilt^2 / 4`` along
    ``z`` itself, the quaternion's norm, keeps R invertible; the norm is restored after each update anyway.
    """
    h = np.array([-z[3], -z[2], z[1], z[0]])
    tilt_var = tilt_std_rad**2
    return 0.25 * tilt_var * np.eye(4) + 0.25 * (heading_std_rad**2 - tilt_var) * np.outer(h, h)


def kalman(
    gyr,
    acc,
    mag=None,
    *,
    fs_hz,
    gyr_noise_rps: float = KALMAN_GYR_NOISE_RPS,
    acc_noise_mps2: float = KALMAN_ACC_NOISE_MPS2,
    mag_noise: float = KALMAN_MAG_NOISE,
    initial_std_rad: float = KALMAN_INITIAL_STD_RAD,
    q0=None,
) -> np.ndarray:
    """The paper's quaternion Kalman filter (eq. 9-14) on ``filterpy.kalman.KalmanFilter``.

    State ``x = q`` (``R_GS``), measurement matrix ``H = I``.

    * Prediction (eq. 9-10): ``x^- = F x``, ``P^- = F P F^T + Q`` with ``F = I + dt/2 Omega(w)``. The paper
      prints ``Omega`` without the ``dt/2``: it comes from ``dq/dt = 1/2 q * [0, w]`` integrated over one
      step (first order, as eq. 4). ``Q = (dt/2 gyr_noise_rps)^2 (I - q q^T)`` is the gyroscope's white rate
      noise carried through the same equation (``q * [0, e]`` spans the three directions orthogonal to q).
    * Measurement: with a magnetometer, ``z`` is the quaternion (eq. 11) of the acc&mag angles (eq. 1-3).
      Without one (or where a sample is unusable), ``z`` is the prediction tilted onto the measured gravity
      by the shortest arc, so it corrects inclination only, and its heading is uninformative
      (``HEADING_STD_WITHOUT_MAG_RAD``). ``z`` takes the sign that points towards ``x^-`` (``q`` and ``-q``
      are the same rotation, but the filter's linear update is not).
    * ``R`` from the sensor noise (:func:`kalman_measurement_covariance`): tilt standard deviation
      ``acc_noise_mps2 / g``, heading ``mag_noise / (horizontal fraction of the field)``.
    * Update (eq. 12-14): ``K = P^- (P^- + R)^-1``, ``x = x^- + K (z - x^-)``; filterpy updates P in the
      Joseph form ``(I - K) P^- (I - K)^T + K R K^T``, which equals eq. (14) ``(I - K) P^-`` for this optimal
      gain and stays symmetric and positive (the compiled twin uses eq. 14 symmetrised, a third of the cost;
      the two agree to rounding). ``x`` is renormalised after each step (P is left as it is).

    Parameters
    ----------
    gyr, acc, mag : (N, 3) array_like
        rad/s, m/s^2, any unit.
    fs_hz : float
        Sampling rate.
    gyr_noise_rps : float
        Gyroscope rate noise (rad/s) behind Q. Larger values trust the gyroscope less.
    acc_noise_mps2 : float
        Accelerometer noise (m/s^2) behind the tilt part of R. Larger values trust the accelerometer less.
    mag_noise : float
        Magnetometer noise per axis as a fraction of the field magnitude behind the heading part of R.
    initial_std_rad : float
        Initial uncertainty of each rotation component: ``P0 = (initial_std_rad / 2)^2 I``.
    q0 : (4,) array_like or None
        Initial state; default the acc&mag estimate of the first usable sample.

    Returns
    -------
    (N, 4) ndarray
        ``R_GS`` quaternions (the renormalised state after each sample).
    """
    # Loaded by this estimator only, so that importing limbkit.orientation stays free of filterpy.
    from filterpy.kalman import KalmanFilter

    gyr_noise_rps, acc_noise_mps2, mag_noise, initial_std_rad = _check_positive(
        gyr_noise_rps=gyr_noise_rps,
        acc_noise_mps2=acc_noise_mps2,
        mag_noise=mag_noise,
        initial_std_rad=initial_std_rad,
    )
    prepared, dt, q_start = prepared_period_and_start(gyr, acc, mag, fs_hz, q0)
    angles_am, horizontal_fraction = acc_mag_parts(prepared.acc_mps2, prepared.mag)
    tilt_std_rad = acc_noise_mps2 / frames.GRAVITY_MPS2
    identity = np.eye(4)

    kf = KalmanFilter(dim_x=4, dim_z=4)
    kf.x = q_start.reshape(4, 1).copy()
    kf.P = (0.5 * initial_std_rad) ** 2 * identity
    kf.H = identity.copy()
    out = np.empty((prepared.n_samples, 4))
    out[0] = kf.x[:, 0]
    for k in range(1, prepared.n_samples):
        q_prev = kf.x[:, 0]
        transition = identity + 0.5 * dt * omega_matrix(prepared.gyr_rps[k])  # eq. (9) with its dt/2
        process_noise = (0.5 * dt * gyr_noise_rps) ** 2 * (identity - np.outer(q_prev, q_prev))
        kf.predict(F=transition, Q=process_noise)  # eq. (9)-(10)
        if prepared.acc_valid[k]:
            prior = kf.x[:, 0] / np.linalg.norm(kf.x[:, 0])
            if prepared.mag_valid[k]:
                yaw_am, pitch_am, roll_am = angles_am[k]
                z = frames.euler_zyx_to_quat(yaw_am, pitch_am, roll_am)  # eq. (11)
                # mag_noise / horizontal fraction, capped at the uninformative value (a vertical field
                # has no heading at all).
                heading_std_rad = HEADING_STD_WITHOUT_MAG_RAD
                if mag_noise < HEADING_STD_WITHOUT_MAG_RAD * horizontal_fraction[k]:
                    heading_std_rad = mag_noise / horizontal_fraction[k]
            else:
                axis, angle = _tilt_error(prior, prepared.acc_mps2[k])
                z = frames.quat_multiply(_axis_angle_quat(axis, angle), prior)
                heading_std_rad = HEADING_STD_WITHOUT_MAG_RAD
            z = frames.quat_align_sign(z, kf.x[:, 0])
            measurement_noise = kalman_measurement_covariance(z, tilt_std_rad, heading_std_rad)
            kf.update(z.reshape(4, 1), R=measurement_noise)  # eq. (12)-(14)
        kf.x = kf.x / np.linalg.norm(kf.x)
        out[k] = kf.x[:, 0]
    return out


def _check_positive(**values) -> list[float]:
    checked = []
    for name, value in values.items():
        value = float(value)
        if not np.isfinite(value) or value <= 0:
            raise ValueError(f"{name} must be a finite positive number, got {value!r}")
        checked.append(value)
    return checked
