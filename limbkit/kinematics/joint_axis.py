"""Hinge-joint axis from the raw gyroscope (and accelerometer) data of two IMUs, without orientations.

Seel et al. 2012 ("Joint axis and position estimation from inertial measurement data by exploiting kinematic
constraints", IEEE CCA): for a hinge with axis ``j1`` in sensor 1's frame and ``j2`` in sensor 2's, the angular
velocities of the two segments differ only by the rate about the axis, so their parts perpendicular to the axis
have the same length, ``|g1 x j1| - |g2 x j2| = 0`` at every sample. The two axes (four angles) are the
least-squares solution of that constraint. As in Olsson et al. 2020 ("Robust plug-and-play joint axis estimation
using inertial sensors", Sensors 20:3534) the fit uses a robust (Huber) loss and only the samples with angular-rate
energy; the accelerometers fix the relative sign of ``j2`` that the gyro constraint cannot see, and may add
Olsson's second residual ``j1.a1 - j2.a2``.

Unlike :mod:`~limbkit.kinematics.functional_alignment` (the flexion axis from the sensor orientations), nothing
here needs an orientation estimate or a magnetometer.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.signal import butter, sosfiltfilt

from limbkit import frames

MAX_STD_RAD = float(np.radians(2.0))
"""Default: an axis whose 1-sigma angular uncertainty is above this (2 deg) is reported as not excited."""
MAX_CONDITION = 1e6
"""Default: a fit whose normal matrix ``J^T J`` (tangent plane, both axes) has a larger condition number is not
excited. Measured on a simulated arm: 7-80 for a random 3-D proximal motion at about 1 rad/s, 400-4000 as that
motion slows to 0.2-0.05 rad/s, 2e4 with the proximal segment still (gyro noise only), singular without noise for
rotation about the axis alone or a still proximal segment (the constraint then holds for a continuum of axes)."""
MIN_PERPENDICULAR_RATE_RAD_S = 0.1
"""Default: each segment must turn at least this fast (RMS over the samples used, rad/s) about directions
perpendicular to the axis. Measured: a proximal motion of 0.1 rad/s gave 0.12 rad/s and an axis error of 1.5 deg
(gyro noise and offset 0.01 rad/s); rotation about the axis alone leaves the gyro noise, 0.014 rad/s, where the
constraint's minimum is a cone rather than a bowl and the Gauss-Newton uncertainty means nothing."""
MIN_RATE_RAD_S = 0.2
"""Default sample selection: a sample is used when the RMS angular rate of the two sensors over the selection
window is at least this (rad/s); still samples carry only noise."""
MAX_SAMPLES = 3000
"""Default: at most this many samples (evenly spaced among the selected ones) enter the fit."""
MIN_AXIS_GRAVITY_M_S2 = 0.3
"""Default: the relative sign is resolved only when the low-passed specific force along the axis has at least this
RMS (m/s^2), i.e. the axis is tilted on average about 2 deg or more out of the horizontal; well below what any
random 3-D motion gave (0.9 m/s^2 and more), well above the low-passed noise (0.01 m/s^2 for 0.1 m/s^2 white)."""
MIN_SIGN_AGREEMENT = 0.8
"""Default: the normalised agreement ``mean(p1 p2) / mean((p1^2 + p2^2) / 2)`` of the two axis components
``p_i = j_i . a_i`` of the low-passed specific force must reach this to resolve the sign (1: identical). Measured
on a simulated arm (acc noise 0.1 m/s^2): 0.93-1.00 with 0.9-6 m/s^2 along the axis for random 3-D motion; when
the axis stays horizontal only the joint's and lever arms' accelerations are left along it, about 0.6 m/s^2 with
an agreement of 0.51-0.62 (the sign then came out right, but not by a margin to rely on)."""

LOWPASS_ORDER = 2
"""Order of the zero-phase Butterworth low-pass of the gyroscopes (``lowpass_hz``); run forward and backward, so the
magnitude response is squared (an effective fourth order without phase lag)."""

SOFT_TISSUE_LOWPASS_HZ = 4.0
"""Cut-off (Hz) of the gyroscopes' low-pass (``lowpass_hz`` of :func:`estimate_hinge_axis`) for sensors on soft
tissue. Measured on the hinge twin (``simulate_hinge_chain``, seeds 0-4, hinge axes x, y, z, 1 % lost samples;
worse of the two axis errors, median / max): rigid mounts 0.03 / 0.31 deg unfiltered, 0.06 / 0.26 at 4 Hz (no run
worse by more than 0.06 deg; 3 Hz cost up to 0.2 deg, 2 Hz up to 0.7); 1 deg soft tissue 2.31 / 5.87 unfiltered,
1.52 / 2.59 at 4 Hz (3 Hz 1.70 / 2.68, 5 Hz 1.75 / 2.79); 2 deg soft tissue 9.05 / 87 unfiltered, 3.55 / 6.18 at
4 Hz (3 Hz 3.58 / 5.45). Not the default: filtering makes the residuals correlated, so the fit's uncertainty
(``std_rad_*``, and the excitation verdict built on it) would understate the error, and noise-free data would no
longer be fitted exactly (0.03-0.09 deg off)."""

_MIN_SAMPLES = 20
_NORM_FLOOR = 1e-12


RESIDUAL_GYRO_BIAS_RAD_S = 0.005
"""Default offset (rad/s) a low-cost gyro may carry into the fit: the largest per-axis turn-on-to-turn-on spread
measured on a real low-cost IMU (BROAD, 4.9e-3 rad/s = 0.28 deg/s; ``limbkit.sim.error_model``). A constant
offset is invisible in the residuals but biases the axes most where the motion excites them least (a nearly
still upper arm during elbow flexion: axes 3-10 deg off on the simulated arm with a residual-only 1-sigma of
0.1-0.6 deg), so the uncertainty and the excitation verdict account for it by default."""


class JointAxisWarning(UserWarning):
    """The movement does not excite the joint axis enough (or the relative sign could not be fixed by gravity)."""


@dataclass(frozen=True)
class JointAxisEstimate:
    """A hinge joint's axis in the frames of the two sensors on its segments (:func:`estimate_hinge_axis`).

    Attributes
    ----------
    axis_1, axis_2 : numpy.ndarray
        (3,) unit axis in sensor 1's and sensor 2's frame. When ``sign_resolved`` the two describe the same physical
        direction (a positive rotation about one is a positive rotation about the other); otherwise the relative
        sign is the better-agreeing guess (without accelerometers, arbitrary). NaN when too few samples were finite.
    std_rad_1, std_rad_2 : float
        1-sigma angular uncertainty of each axis (rad): the RMS angle between the estimate and the truth expected
        from the residual scatter, ``sqrt(trace)`` of the axis's 2x2 tangent-plane block of the Gauss-Newton
        covariance. For the Huber loss that is the sandwich ``H^-1 (J^T Psi^2 J) H^-1``, ``H = J^T D J`` (``Psi``
        the clipped residuals, ``D`` 1 inside the Huber scale, 0 outside), which is ``sigma^2 (J^T J)^-1`` with
        ``sigma`` from the residuals when no residual is clipped. A declared gyro offset (``gyro_bias_rad_s``) is
        propagated and added; an undeclared one is not covered (it is systematic, not scatter).
    sign_resolved : bool
        Whether the accelerometers fixed the relative sign of ``axis_2`` (False without accelerometers or when the
        axis stays near horizontal).
    residual_rms_rad_s : float
        RMS of the constraint residual ``|g1 x j1| - |g2 x j2|`` (rad/s) over the samples used.
    samples_used : int
        Samples in the fit (finite and selected by angular rate).
    lost_samples : int
        Rows with a non-finite value in any given input, left out.
    excited : bool
        Whether the motion excites the axis: uncertainty, conditioning and perpendicular rates within the limits.
    reason : str
        What was measured against the thresholds, in words.
    method : str
        How the axes were found (residuals, loss, starts).
    condition_number : float
        Condition number of the tangent-plane ``J^T W J`` (4x4).
    perpendicular_rate_rad_s : tuple of float
        RMS rate perpendicular to the axis in sensor 1 and sensor 2 (rad/s) over the samples used.
    sign_agreement : float
        Normalised agreement of ``j1 . a1`` and ``j2 . a2`` (low-passed specific force) after the sign choice, in
        [-1, 1]; NaN without accelerometers.
    axis_gravity_rms_m_s2 : float
        RMS of the low-passed specific force along the axis (m/s^2); NaN without accelerometers.
    """

    axis_1: np.ndarray
    axis_2: np.ndarray
    std_rad_1: float
    std_rad_2: float
    sign_resolved: bool
    residual_rms_rad_s: float
    samples_used: int
    lost_samples: int
    excited: bool
    reason: str
    method: str
    condition_number: float = float("nan")
    perpendicular_rate_rad_s: tuple[float, float] = (float("nan"), float("nan"))
    sign_agreement: float = float("nan")
    axis_gravity_rms_m_s2: float = float("nan")


def _as_series(values, name: str, n: int | None = None) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{name} must be (N, 3), got shape {array.shape}")
    if n is not None and array.shape[0] != n:
        raise ValueError(f"{name} must have the same {n} samples as gyr_1, got {array.shape[0]}")
    return array


def _chart(center: np.ndarray) -> np.ndarray:
    """Orthonormal basis (columns) whose first column is ``center``: the frame of the spherical coordinates."""
    least_aligned = np.eye(3)[int(np.argmin(np.abs(center)))]
    e1 = np.cross(center, least_aligned)
    e1 /= np.linalg.norm(e1)
    return np.column_stack([center, e1, np.cross(center, e1)])


def _from_chart(basis: np.ndarray, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vector at spherical ``angles = (azimuth, elevation)`` in ``basis`` and its (3, 2) derivative."""
    azimuth, elevation = angles
    ca, sa, ce, se = np.cos(azimuth), np.sin(azimuth), np.cos(elevation), np.sin(elevation)
    local = np.array([ce * ca, ce * sa, se])
    d_local = np.array([[-ce * sa, -se * ca], [ce * ca, -se * sa], [0.0, ce]])
    return basis @ local, basis @ d_local


def _perpendicular_rate(gyr: np.ndarray, gyr_squared: np.ndarray, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``|g x j|`` per sample (``|g|^2 - (g.j)^2`` under the root) and its gradient with respect to ``j``."""
    along = gyr @ axis
    norm = np.sqrt(np.maximum(gyr_squared - along * along, 0.0))
    safe = norm > _NORM_FLOOR
    scale = np.where(safe, 1.0 / np.where(safe, norm, 1.0), 0.0)
    grad = (gyr_squared * scale)[:, None] * axis - (along * scale)[:, None] * gyr
    return norm, grad


def _perpendicular_unit(gyr: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Unit vector of each rate's part perpendicular to ``axis`` (zero where there is none), (N, 3)."""
    perpendicular = gyr - (gyr @ axis)[:, None] * axis
    norm = np.linalg.norm(perpendicular, axis=1, keepdims=True)
    return np.where(norm > _NORM_FLOOR, perpendicular / np.maximum(norm, _NORM_FLOOR), 0.0)


class _Problem:
    """The stacked residuals (gyro constraint, optionally Olsson's weighted accelerometer residual) in spherical
    coordinates of two charts.
    """

    def __init__(self, gyr_1, gyr_2, acc_1, acc_2, acc_weight: float):
        self.gyr_1, self.gyr_2 = gyr_1, gyr_2
        self.squared_1, self.squared_2 = np.sum(gyr_1 * gyr_1, axis=1), np.sum(gyr_2 * gyr_2, axis=1)
        self.acc_1, self.acc_2 = acc_1, acc_2
        self.acc_weight = acc_weight
        self.bases = (np.eye(3), np.eye(3))
        self._cache: tuple[bytes, np.ndarray, np.ndarray] | None = None

    def set_centers(self, axis_1: np.ndarray, axis_2: np.ndarray) -> None:
        self.bases = (_chart(axis_1), _chart(axis_2))
        self._cache = None

    def axes(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return _from_chart(self.bases[0], x[:2])[0], _from_chart(self.bases[1], x[2:])[0]

    def residuals(self, x: np.ndarray) -> np.ndarray:
        return self._evaluate(x)[0]

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        return self._evaluate(x)[1]

    def _evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = np.asarray(x, dtype=float).tobytes()
        if self._cache is not None and self._cache[0] == key:  # least_squares asks for the Jacobian at the same x
            return self._cache[1], self._cache[2]
        j1, d1 = _from_chart(self.bases[0], x[:2])
        j2, d2 = _from_chart(self.bases[1], x[2:])
        n1, grad1 = _perpendicular_rate(self.gyr_1, self.squared_1, j1)
        n2, grad2 = _perpendicular_rate(self.gyr_2, self.squared_2, j2)
        residual = [n1 - n2]
        jac = [np.hstack([grad1 @ d1, -grad2 @ d2])]
        if self.acc_weight > 0:
            w = self.acc_weight
            residual.append(w * (self.acc_1 @ j1 - self.acc_2 @ j2))
            jac.append(np.hstack([w * self.acc_1 @ d1, -w * self.acc_2 @ d2]))
        result = np.concatenate(residual), np.vstack(jac)
        self._cache = (key, result[0], result[1])
        return result


def _moving_mean(values: np.ndarray, window: int) -> np.ndarray:
    """Centred moving mean over ``window`` samples, ignoring non-finite rows (NaN where a window has none)."""
    finite = np.isfinite(values)
    filled = np.where(finite, values, 0.0)
    half = window // 2
    kernel = np.ones(2 * half + 1)
    total = np.apply_along_axis(lambda c: np.convolve(c, kernel, mode="same"), 0, filled)
    count = np.apply_along_axis(lambda c: np.convolve(c, kernel, mode="same"), 0, finite.astype(float))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1.0), np.nan)


def _fibonacci_hemisphere(count: int) -> np.ndarray:
    """``count`` nearly evenly spread unit vectors on the upper hemisphere (the fit is blind to each axis's sign)."""
    k = np.arange(count) + 0.5
    z = 1.0 - k / count
    azimuth = np.pi * (1.0 + 5.0**0.5) * k
    r = np.sqrt(1.0 - z * z)
    return np.column_stack([r * np.cos(azimuth), r * np.sin(azimuth), z])


def _starts(initial_axes, n_start_directions: int) -> list[tuple[np.ndarray, np.ndarray]]:
    if initial_axes is not None:
        pairs = np.asarray(initial_axes, dtype=float)
        if pairs.shape == (2, 3):
            pairs = pairs[None]
        if pairs.ndim != 3 or pairs.shape[1:] != (2, 3) or len(pairs) == 0:
            raise ValueError(f"initial_axes must be (2, 3) or (K, 2, 3) pairs (axis_1, axis_2), got {pairs.shape}")
        return [
            (frames.unit_vector(p[0], f"initial_axes[{k}][0]"), frames.unit_vector(p[1], f"initial_axes[{k}][1]"))
            for k, p in enumerate(pairs)
        ]
    if n_start_directions < 1:
        raise ValueError(f"n_start_directions must be at least 1, got {n_start_directions}")
    directions = _fibonacci_hemisphere(n_start_directions)
    return [(a, b) for a in directions for b in directions]


def _solve(problem: _Problem, j1: np.ndarray, j2: np.ndarray, *, loss: str, f_scale: float, max_nfev: int):
    problem.set_centers(j1, j2)
    fit = least_squares(
        problem.residuals,
        np.zeros(4),
        jac=problem.jacobian,
        loss=loss,
        f_scale=f_scale,
        method="trf",
        x_scale=1.0,
        ftol=1e-15,
        xtol=1e-15,
        gtol=1e-15,
        max_nfev=max_nfev,
    )
    a1, a2 = problem.axes(fit.x)
    return a1 / np.linalg.norm(a1), a2 / np.linalg.norm(a2), fit


def _robust_refine(problem: _Problem, j1: np.ndarray, j2: np.ndarray):
    """Huber fit from ``(j1, j2)``, its scale 1.345 robust (MAD) residual scales; done twice, so that both the
    scale and the chart are those of the solution.
    """
    fit = None
    f_scale = 1.0
    for _ in range(2):
        problem.set_centers(j1, j2)
        residual = problem.residuals(np.zeros(4)) if fit is None else fit.fun
        mad = 1.4826 * float(np.median(np.abs(residual - np.median(residual))))
        f_scale = max(1.345 * mad, 1e-9)  # the floor keeps noise-free data (residuals ~1e-16) well posed
        j1, j2, fit = _solve(problem, j1, j2, loss="huber", f_scale=f_scale, max_nfev=200)
    return j1, j2, fit, f_scale


def lowpass_rates(gyr, fs_hz: float, cutoff_hz: float) -> np.ndarray:
    """Zero-phase Butterworth low-pass (order :data:`LOWPASS_ORDER`, forward and backward) of (N, 3) rates.

    Parameters
    ----------
    gyr : array_like
        (N, 3) angular rates (rad/s, any one frame); rows with a non-finite value are lost.
    fs_hz, cutoff_hz : float
        Sample rate and cut-off, Hz; a cut-off at or above ``fs_hz / 2`` returns the rates unchanged.

    Returns
    -------
    numpy.ndarray
        (N, 3) filtered rates (rad/s, same frame); lost rows are interpolated for the filter and NaN again in the
        result.
    """
    gyr = np.asarray(gyr, dtype=float)
    if gyr.ndim != 2 or gyr.shape[1] != 3:
        raise ValueError(f"gyr must be (N, 3) rad/s, got shape {gyr.shape}")
    if not (np.isfinite(fs_hz) and fs_hz > 0 and np.isfinite(cutoff_hz) and cutoff_hz > 0):
        raise ValueError(f"fs_hz and cutoff_hz must be positive, got {fs_hz!r} and {cutoff_hz!r}")
    finite = np.isfinite(gyr).all(axis=1)
    kept = np.flatnonzero(finite)
    if cutoff_hz >= fs_hz / 2 or len(kept) < 2:
        return gyr.copy()
    filled = np.column_stack([np.interp(np.arange(len(gyr)), kept, gyr[kept, i]) for i in range(3)])
    sos = butter(LOWPASS_ORDER, cutoff_hz, btype="low", fs=fs_hz, output="sos")
    padlen = min(3 * (2 * len(sos) + 1), len(gyr) - 1)
    out = sosfiltfilt(sos, filled, axis=0, padlen=padlen)
    out[~finite] = np.nan
    return out


def _nan_estimate(lost: int, used: int, reason: str) -> JointAxisEstimate:
    nan3 = np.full(3, np.nan)
    return JointAxisEstimate(nan3, nan3.copy(), np.nan, np.nan, False, np.nan, used, lost, False, reason, "none")


def estimate_hinge_axis(
    gyr_1,
    gyr_2,
    acc_1=None,
    acc_2=None,
    *,
    fs_hz: float,
    initial_axes=None,
    sign_reference=None,
    acc_weight: float = 0.0,
    n_start_directions: int = 6,
    min_rate_rad_s: float = MIN_RATE_RAD_S,
    rate_window_s: float = 0.2,
    max_samples: int = MAX_SAMPLES,
    acc_lowpass_s: float = 1.0,
    max_std_rad: float = MAX_STD_RAD,
    max_condition: float = MAX_CONDITION,
    min_perpendicular_rate_rad_s: float = MIN_PERPENDICULAR_RATE_RAD_S,
    min_axis_gravity_m_s2: float = MIN_AXIS_GRAVITY_M_S2,
    min_sign_agreement: float = MIN_SIGN_AGREEMENT,
    gyro_bias_rad_s: float = RESIDUAL_GYRO_BIAS_RAD_S,
    lowpass_hz: float | None = None,
    warn: bool = True,
) -> JointAxisEstimate:
    """Axis of a hinge joint in the frames of the two IMUs on its segments, from their gyroscopes (Seel et al.
    2012) and, when given, accelerometers (relative sign; Olsson et al. 2020's second residual).

    Method. The residual ``|g1 x j1| - |g2 x j2|`` (rad/s) of every selected sample is minimised over the two unit
    axes, each in spherical coordinates of a frame centred on its current estimate (so the fit never sits at a
    pole), by :func:`scipy.optimize.least_squares` (trust-region Gauss-Newton with the analytic Jacobian):
    first with a squared loss from ``n_start_directions**2`` pairs of start directions spread over the
    hemisphere (or ``initial_axes``), then, from the best, with a Huber loss whose scale is 1.345 times the
    robust (MAD) residual scale, repeated once so the chart is centred on the solution. Samples are selected by
    angular-rate energy: the RMS rate of both gyroscopes over ``rate_window_s`` must reach ``min_rate_rad_s``;
    at most ``max_samples`` evenly spaced ones are kept. Deterministic.

    Signs. The gyro constraint is blind to the sign of each axis. With the accelerometers, the low-passed
    (``acc_lowpass_s`` moving mean) specific force along the axis is the same seen from both sensors when the
    signs agree (gravity dominates; the hinge's own rotation adds nothing along its axis), so ``j2`` is flipped
    when ``j1 . a1`` and ``j2 . a2`` disagree; ``sign_resolved`` requires that component to have an RMS of at least
    ``min_axis_gravity_m_s2`` and a normalised agreement of at least ``min_sign_agreement``, which fails when the
    axis stays horizontal. The overall sign puts ``j1 . sign_reference > 0``, else a positive component on
    ``j1``'s largest axis.

    Excitation. ``excited`` is False (and :class:`JointAxisWarning` is issued when ``warn``) when either axis's
    uncertainty exceeds ``max_std_rad`` (:data:`MAX_STD_RAD`, 2 deg), the tangent-plane ``J^T W J`` has a condition
    number above ``max_condition`` (:data:`MAX_CONDITION`) or is singular, or either sensor's RMS rate
    perpendicular to its axis is below ``min_perpendicular_rate_rad_s`` (:data:`MIN_PERPENDICULAR_RATE_RAD_S`);
    the thresholds are those measured in the constants' docstrings.

    Parameters
    ----------
    gyr_1, gyr_2 : (N, 3) array_like
        Angular rates (rad/s) of the proximal (1) and distal (2) segment's sensor, each in its own sensor frame, on
        the same time base. A row with a non-finite value in any input is left out and counted (``lost_samples``).
    acc_1, acc_2 : (N, 3) array_like, optional
        Specific force (m/s^2, +9.81 up at rest) in the same sensor frames; both or neither.
    fs_hz : float
        Sample rate (Hz) of the common time base.
    initial_axes : (2, 3) or (K, 2, 3) array_like, optional
        Start pairs ``(axis_1, axis_2)`` (sensor frames; need not be unit) replacing the spread of directions.
    sign_reference : (3,) array_like, optional
        A direction in sensor 1's frame; the result has ``axis_1 . sign_reference > 0``.
    acc_weight : float
        Weight (rad/s per m/s^2) of Olsson's residual ``j1.a1 - j2.a2`` (on the low-passed specific force), added
        after the sign is fixed; 0 (default) leaves it out: the sensors' lever arms bias it (qmt's Olsson estimate,
        weight 1/50, was 0.03-0.2 deg off on noise-free data where the gyro fit is exact), and on random 3-D arm
        motions with gyro noise it did not reduce the error.
    n_start_directions : int
        Start directions per axis (pairs tried: its square).
    min_rate_rad_s, rate_window_s, max_samples
        Sample selection (rad/s, s, count): see Method.
    acc_lowpass_s : float
        Width (s) of the moving mean applied to the specific force for the sign.
    max_std_rad, max_condition, min_perpendicular_rate_rad_s
        Excitation thresholds (rad, dimensionless, rad/s).
    min_axis_gravity_m_s2, min_sign_agreement
        Sign-resolution thresholds (m/s^2, dimensionless).
    gyro_bias_rad_s : float
        Magnitude (rad/s) of the offset each gyroscope may still carry (e.g. what its calibration leaves); its effect
        on the axes, for an offset of that size in a random direction, is added to ``std_rad_1``/``std_rad_2``.
        Default :data:`RESIDUAL_GYRO_BIAS_RAD_S`, a low-cost MEMS gyro's turn-on offset; 0: the uncertainty is the
        residual scatter alone (right only for gyros whose offset was removed at this power-up).
    lowpass_hz : float or None
        Cut-off (Hz) of a zero-phase Butterworth low-pass (order :data:`LOWPASS_ORDER`, run forward and backward)
        applied to both gyroscopes before the fit, lost rows interpolated for the filter and left out of the fit
        as before. Soft tissue makes each sensor wobble on its segment; that wobble's rate is not shared by the two
        sensors and breaks the constraint, and much of it lies above voluntary movement:
        :data:`SOFT_TISSUE_LOWPASS_HZ` (4 Hz) was measured best for skin-mounted sensors. None (default), or a
        cut-off at or above ``fs_hz / 2`` (nothing sampled above it), leaves the rates unfiltered; with a filter
        the uncertainties ``std_rad_*`` assume independent residuals and so understate the error.
    warn : bool
        Issue :class:`JointAxisWarning` when the motion is not excited or the sign is not resolved with
        accelerometers given.

    Returns
    -------
    JointAxisEstimate
        Axes (sensor frames, unit), their uncertainties (rad), the sign and excitation verdicts, samples used and
        lost. With fewer than 20 usable samples every axis is NaN and ``excited`` False (no exception).

    Raises
    ------
    ValueError
        On shapes that are not (N, 3) on the same samples, only one accelerometer, a non-positive ``fs_hz``, or
        malformed ``initial_axes`` / ``sign_reference``.
    """
    g1 = _as_series(gyr_1, "gyr_1")
    n = len(g1)
    g2 = _as_series(gyr_2, "gyr_2", n)
    if (acc_1 is None) != (acc_2 is None):
        raise ValueError("acc_1 and acc_2 must be given together (or neither)")
    accelerometers = None if acc_1 is None else (_as_series(acc_1, "acc_1", n), _as_series(acc_2, "acc_2", n))
    has_acc = accelerometers is not None
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise ValueError(f"fs_hz must be positive, got {fs_hz}")
    if not gyro_bias_rad_s >= 0:
        raise ValueError(f"gyro_bias_rad_s must be >= 0, got {gyro_bias_rad_s}")
    if acc_weight < 0:
        raise ValueError(f"acc_weight must be >= 0, got {acc_weight}")
    if lowpass_hz is not None and not (np.isfinite(lowpass_hz) and lowpass_hz > 0):
        raise ValueError(f"lowpass_hz must be a positive cut-off in Hz (or None), got {lowpass_hz!r}")
    reference = None if sign_reference is None else frames.unit_vector(sign_reference, "sign_reference")
    starts = _starts(initial_axes, n_start_directions)

    channels = [g1, g2, *(accelerometers or ())]
    finite = np.all(np.hstack([np.isfinite(c) for c in channels]), axis=1)
    lost = int(n - finite.sum())
    if lowpass_hz is not None:
        g1 = np.where(finite[:, None], lowpass_rates(np.where(finite[:, None], g1, np.nan), fs_hz, lowpass_hz), np.nan)
        g2 = np.where(finite[:, None], lowpass_rates(np.where(finite[:, None], g2, np.nan), fs_hz, lowpass_hz), np.nan)

    window = max(1, int(round(rate_window_s * fs_hz)))
    energy = _moving_mean(np.sum(np.where(finite[:, None], g1 * g1 + g2 * g2, np.nan), axis=1) / 2.0, window)
    selected = finite & (np.nan_to_num(energy, nan=0.0) >= min_rate_rad_s**2)
    selection_note = f"angular rate >= {min_rate_rad_s:g} rad/s"
    if selected.sum() < _MIN_SAMPLES:
        selected = finite
        selection_note = "all finite samples (too few above the rate threshold)"
    index = np.flatnonzero(selected)
    if len(index) > max_samples:
        index = index[np.linspace(0, len(index) - 1, max_samples).round().astype(int)]
    if len(index) < _MIN_SAMPLES:
        reason = f"{len(index)} usable samples of {n} ({lost} lost); the fit needs at least {_MIN_SAMPLES}"
        if warn:
            warnings.warn(f"estimate_hinge_axis: {reason}", JointAxisWarning, stacklevel=2)
        return _nan_estimate(lost, len(index), reason)

    gyro = _Problem(g1[index], g2[index], None, None, 0.0)
    coarse = gyro
    if len(index) > 400:  # the starts only need to find the basin: a subset is enough and keeps them cheap
        sub = index[np.linspace(0, len(index) - 1, 400).round().astype(int)]
        coarse = _Problem(g1[sub], g2[sub], None, None, 0.0)
    best = None
    for s1, s2 in starts:
        j1, j2, fit = _solve(coarse, s1, s2, loss="linear", f_scale=1.0, max_nfev=50)
        if best is None or fit.cost < best[2]:
            best = (j1, j2, float(fit.cost))
    assert best is not None
    j1, j2 = best[0], best[1]

    problem = gyro
    j1, j2, fit, f_scale = _robust_refine(problem, j1, j2)

    # Relative sign from gravity along the axis.
    sign_resolved = False
    agreement = gravity_rms = float("nan")
    sign_note = "no accelerometers: relative sign not resolved"
    if accelerometers is not None:
        a1, a2 = accelerometers
        lp_window = max(1, int(round(acc_lowpass_s * fs_hz)))
        lp1 = _moving_mean(np.where(finite[:, None], a1, np.nan), lp_window)[finite]
        lp2 = _moving_mean(np.where(finite[:, None], a2, np.nan), lp_window)[finite]
        p1, p2 = lp1 @ j1, lp2 @ j2
        power = float(np.mean((p1 * p1 + p2 * p2) / 2.0))
        agreement = float(np.mean(p1 * p2) / power) if power > 0 else 0.0
        gravity_rms = float(np.sqrt(power))
        if agreement < 0:
            j2, agreement = -j2, -agreement
        sign_resolved = bool(gravity_rms >= min_axis_gravity_m_s2 and agreement >= min_sign_agreement)
        sign_note = (
            f"relative sign {'resolved' if sign_resolved else 'NOT resolved'}: specific force along the axis "
            f"{gravity_rms:.2f} m/s^2 RMS (needs {min_axis_gravity_m_s2:g}), agreement {agreement:.2f} "
            f"(needs {min_sign_agreement:g})"
        )
        if acc_weight > 0 and sign_resolved:
            lp_used = np.searchsorted(np.flatnonzero(finite), index)
            problem = _Problem(g1[index], g2[index], lp1[lp_used], lp2[lp_used], acc_weight)
            j1, j2, fit, f_scale = _robust_refine(problem, j1, j2)

    # Overall sign.
    flip = (j1 @ reference < 0) if reference is not None else (j1[int(np.argmax(np.abs(j1)))] < 0)
    if flip:
        j1, j2 = -j1, -j2

    # Uncertainty: the Huber fit's Gauss-Newton (sandwich) covariance in the tangent plane at the solution, where
    # the chart's two angles are orthonormal tangent directions, so its blocks are in rad^2.
    problem.set_centers(j1, j2)
    residual = problem.residuals(np.zeros(4))
    jac = problem.jacobian(np.zeros(4))
    inside = np.abs(residual) <= f_scale
    influence = np.clip(residual, -f_scale, f_scale)  # Huber's psi
    normal = jac.T @ (inside[:, None] * jac)
    dof = max(len(residual) - 4, 1)
    spread = jac.T @ ((influence**2)[:, None] * jac) * (len(residual) / dof)
    eigenvalues = np.linalg.eigvalsh(jac.T @ jac)
    condition = float(eigenvalues[-1] / eigenvalues[0]) if eigenvalues[0] > 0 else float("inf")
    if np.isfinite(condition) and condition < 1e15 and np.linalg.matrix_rank(normal) == 4:
        inverse = np.linalg.inv(normal)
        covariance = inverse @ spread @ inverse
        if gyro_bias_rad_s > 0:
            # A constant offset b_i shifts each residual by -(unit perpendicular rate) . b_i: propagated through the
            # fit for an offset of that magnitude in a random direction (variance |b|^2 / 3 per axis).
            m = len(index)
            bias_rows = np.zeros((len(residual), 6))
            bias_rows[:m, :3] = -_perpendicular_unit(g1[index], j1)
            bias_rows[:m, 3:] = _perpendicular_unit(g2[index], j2)
            gain = inverse @ (jac.T @ (inside[:, None] * bias_rows))
            covariance = covariance + gyro_bias_rad_s**2 / 3.0 * gain @ gain.T
        std_1 = float(np.sqrt(max(np.trace(covariance[:2, :2]), 0.0)))
        std_2 = float(np.sqrt(max(np.trace(covariance[2:, 2:]), 0.0)))
    else:
        std_1 = std_2 = float("inf")
    gyro_residual = residual[: len(index)]
    residual_rms = float(np.sqrt(np.mean(gyro_residual**2)))
    perp_1 = float(np.sqrt(np.mean(np.sum(np.cross(g1[index], j1) ** 2, axis=1))))
    perp_2 = float(np.sqrt(np.mean(np.sum(np.cross(g2[index], j2) ** 2, axis=1))))

    problems = []
    if max(std_1, std_2) > max_std_rad:
        problems.append(
            f"uncertainty {np.degrees(std_1):.2f} / {np.degrees(std_2):.2f} deg above {np.degrees(max_std_rad):.1f}"
        )
    if not condition <= max_condition:
        problems.append(f"J^T J condition number {condition:.3g} above {max_condition:.3g}")
    if min(perp_1, perp_2) < min_perpendicular_rate_rad_s:
        problems.append(
            f"rate perpendicular to the axis {perp_1:.3f} / {perp_2:.3f} rad/s below {min_perpendicular_rate_rad_s:g}"
        )
    excited = not problems
    measured = (
        f"std {np.degrees(std_1):.3f} / {np.degrees(std_2):.3f} deg, condition {condition:.3g}, perpendicular rate "
        f"{perp_1:.2f} / {perp_2:.2f} rad/s, residual {residual_rms:.4f} rad/s RMS, {len(index)} samples "
        f"({selection_note}), {lost} lost; {sign_note}"
    )
    reason = ("not excited: " + "; ".join(problems) + ". " if problems else "excited: ") + measured
    if warn and not excited:
        warnings.warn(f"estimate_hinge_axis: {reason}", JointAxisWarning, stacklevel=2)
    elif warn and has_acc and not sign_resolved:
        warnings.warn(f"estimate_hinge_axis: {sign_note}", JointAxisWarning, stacklevel=2)
    residuals_used = "gyro + accelerometer" if problem.acc_weight > 0 else "gyro"
    method = (
        f"Seel 2012 {residuals_used} constraint, Huber loss (scale {f_scale:.3g} rad/s), "
        f"{len(starts)} start pairs, sign by {'gravity along the axis' if has_acc else 'convention only'}"
    )
    return JointAxisEstimate(
        axis_1=j1,
        axis_2=j2,
        std_rad_1=std_1,
        std_rad_2=std_2,
        sign_resolved=sign_resolved,
        residual_rms_rad_s=residual_rms,
        samples_used=len(index),
        lost_samples=lost,
        excited=excited,
        reason=reason,
        method=method,
        condition_number=condition,
        perpendicular_rate_rad_s=(perp_1, perp_2),
        sign_agreement=agreement,
        axis_gravity_rms_m_s2=gravity_rms,
    )
