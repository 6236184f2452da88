"""Relative heading of two segments without a magnetometer, from the kinematic constraint of the joint between them.

Two sensors whose orientations come from 6D filters (gyroscope and accelerometer) have the right inclination, but
each heading drifts on its own: the relative orientation ``R_GS1^T R_GS2`` is wrong by an unknown rotation
``delta(t)`` about global up, ``R_GS2,true = Rz(delta) R_GS2``. The joint fixes it without the field, so the
estimate is immune to indoor magnetic disturbance (Laidig, Schauer, Seel 2017, ICORR, "Exploiting kinematic
constraints to compensate magnetometer disturbances when calculating joint angles of approximate hinge joints from
orientation estimates of inertial sensors"; Laidig et al. 2019/2021 for joints with two degrees of freedom):

* hinge (:func:`hinge_heading_offset`): the axis seen by both sensors is one global direction,
  ``R_GS1 j1 = Rz(delta) R_GS2 j2``; each sample gives ``delta`` as the angle between the two horizontal
  projections, as precise as the projections are long;
* two axes (:func:`two_dof_heading_offset`): ``j1`` fixed in segment 1, ``j2`` fixed in segment 2 (elbow flexion
  and pronation); the angle between ``R_GS1 j1`` and ``Rz(delta) R_GS2 j2`` is constant, which a window of samples
  fixes by least squares once the axes have moved.

The per-sample (or per-window) offsets are fused by a one-state Kalman filter on the angle, with a random-walk
drift and the innovation wrapped to ``[-pi, pi)``; the offline smoother adds a Rauch-Tung-Striebel backward pass.
When the axis is (near) vertical the heading is not observable from the constraint: no update is made, the
estimate is held and its standard deviation grows with the drift model.

Frames: G is North-West-Up (z up, the only property used); quaternions scalar-first, ``q_gs`` takes sensor
coordinates into G. Angles rad, angular rates rad/s, sample rates Hz.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np
from scipy.ndimage import uniform_filter1d

from limbkit import frames
from limbkit.kinematics._common import as_quaternions

DEFAULT_DRIFT_RATE_RAD_PER_SQRT_S = float(np.radians(2.0))
"""Default random-walk rate of the relative heading (rad/s^0.5): 2 deg/s^0.5. The gyro bias instability of a
low-cost MEMS gyro suggests about 0.5 deg/s^0.5, but the relative heading of two 6D filters also ramps with their
residual biases (the tests: 60 deg over a minute); there 0.5 deg/s^0.5 left the smoother 0.8 deg and the causal
filter 3.4 deg RMS behind the truth, 2 deg/s^0.5 0.2 and 0.9 deg, and with 0.5 deg of tilt noise 2 deg/s^0.5 was
still the best of 0.5-4 for the filter and within 0.1 deg of the best for the smoother."""

DEFAULT_INCLINATION_STD_RAD = float(np.radians(1.0))
"""Default inclination error (rad, one standard deviation) of each 6D orientation estimate."""

DEFAULT_ERROR_CORRELATION_S = 1.0
"""Default correlation time (s) of a 6D filter's inclination error: samples closer than this are not independent,
so the measurement variance is inflated by ``fs_hz * correlation_s``."""

DEFAULT_MIN_OBSERVABILITY = float(np.sin(np.radians(10.0)) ** 2)
"""Default observability below which a sample is not used: the axis within 10 deg of vertical in either frame."""

AMBIGUITY_EVIDENCE = 9.0
"""Log-likelihood-ratio evidence (twice the log of the ratio, the samples' correlation counted) below which a
two-axis window counts as ambiguous: its rival heading keeps more than about 1 % of the weight. Each window's
variance includes the two-point mixture of its headings whatever the evidence; this only sets what is counted in
``RelativeHeading.ambiguous_windows`` and which windows' angles between the axes enter the median."""

_PRIOR_VARIANCE = np.pi**2 / 3.0  # variance of an angle uniform on the circle: nothing known about the offset


@dataclass(frozen=True)
class RelativeHeading:
    """Heading offset between two segments' 6D orientations, from a joint constraint.

    Attributes
    ----------
    delta_rad : numpy.ndarray
        (N,) heading offset (rad, wrapped to ``[-pi, pi)``, rotation about global up) that takes the second
        sensor's global frame into the first's: ``q_gs2_corrected = heading_rotation(delta) * q_gs2``. Across lost
        rows and unobservable stretches it is the filter's prediction (held), not NaN.
    delta_std_rad : numpy.ndarray
        (N,) standard deviation (rad) of ``delta_rad``; it grows wherever the constraint does not observe the
        heading.
    q_gs2_corrected : numpy.ndarray
        (N, 4) the second sensor's orientation (sensor -> global of the first sensor), scalar-first; NaN on lost
        rows.
    observability : numpy.ndarray
        (N,) in [0, 1]: for a hinge the smaller squared horizontal projection of the axis (0: axis vertical in
        either frame); for two axes the windowed mean squared sensitivity of the constraint to the heading. NaN on
        lost rows.
    axis_2_sign : int
        +1 or -1: the sign applied to ``axis_2`` (hinge); +1 for two axes (the angle absorbs the sign).
    sign_resolved : bool
        Whether the data decided the sign of ``axis_2`` (hinge), or the angle between the axes (two axes, always
        true when the angle was given).
    lost_samples : int
        Rows with a non-finite or zero value in any input.
    unobservable_fraction : float
        Share of the rows that are not lost whose observability is below the threshold (nothing learned there).
    axes_angle_rad : float
        Angle (rad) between ``R_GS1 j1`` and ``R_GS2 j2`` once corrected: 0 or pi for a hinge (by construction),
        given or estimated for two axes.
    ambiguous_windows : int
        Two axes: windows whose second heading fits almost as well as the first (evidence below
        :data:`AMBIGUITY_EVIDENCE`); their variance holds both. 0 for a hinge.
    """

    delta_rad: np.ndarray
    delta_std_rad: np.ndarray
    q_gs2_corrected: np.ndarray
    observability: np.ndarray
    axis_2_sign: int
    sign_resolved: bool
    lost_samples: int
    unobservable_fraction: float
    axes_angle_rad: float = 0.0
    ambiguous_windows: int = 0


def heading_rotation(delta_rad) -> np.ndarray:
    """Quaternions of rotations by ``delta_rad`` about global up.

    Parameters
    ----------
    delta_rad : array_like
        (N,) or scalar angle(s), rad, right-handed about global z (up).

    Returns
    -------
    numpy.ndarray
        (N, 4) (or (4,)) scalar-first quaternions; NaN where the angle is NaN.
    """
    delta = np.asarray(delta_rad, dtype=float)
    return frames.quat_from_axis_angle(np.broadcast_to(frames.UP, (*delta.shape, 3)), delta)


def _orientation_pair(q_gs1, q_gs2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q1 = as_quaternions(q_gs1, "q_gs1")
    q2 = as_quaternions(q_gs2, "q_gs2")
    if q1.ndim != 2 or q2.ndim != 2 or q1.shape != q2.shape:
        raise ValueError(f"q_gs1 and q_gs2 must both be (N, 4) on the same samples, got {q1.shape} and {q2.shape}")
    norm1 = np.linalg.norm(q1, axis=1)
    norm2 = np.linalg.norm(q2, axis=1)
    valid = np.isfinite(norm1) & np.isfinite(norm2) & (norm1 > 0) & (norm2 > 0)
    unit1 = np.full_like(q1, np.nan)
    unit2 = np.full_like(q2, np.nan)
    unit1[valid] = q1[valid] / norm1[valid, None]
    unit2[valid] = q2[valid] / norm2[valid, None]
    return unit1, unit2, valid


def _rates(gyr, n: int, name: str) -> np.ndarray:
    g = np.asarray(gyr, dtype=float)
    if g.shape != (n, 3):
        raise ValueError(f"{name} must be (N, 3) rad/s on the orientation samples (N = {n}), got {g.shape}")
    return g


def _global_vectors(q: np.ndarray, v_sensor: np.ndarray, valid: np.ndarray) -> np.ndarray:
    out = np.full((len(q), 3), np.nan)
    if np.any(valid):
        out[valid] = frames.rotate_to_global(q[valid], v_sensor)
    return out


def _check_common(fs_hz: float, mode: str, drift_rate: float) -> None:
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise ValueError(f"fs_hz must be a positive sample rate in Hz, got {fs_hz}")
    if mode not in ("smoother", "filter"):
        raise ValueError(f"mode must be 'smoother' (offline) or 'filter' (causal), got {mode!r}")
    if not (np.isfinite(drift_rate) and drift_rate > 0):
        raise ValueError(f"drift_rate_rad_per_sqrt_s must be positive, got {drift_rate}")


def _track_angle(
    measured: np.ndarray, variance: np.ndarray, *, fs_hz: float, drift_rate: float, smoother: bool
) -> tuple[np.ndarray, np.ndarray]:
    """One-state Kalman filter (and RTS smoother) of a wrapped angle with a random-walk drift.

    ``measured`` (N,) rad with NaN where there is no measurement, ``variance`` (N,) rad^2. The state is kept
    unwrapped so that the backward pass can difference it; only innovations are wrapped.
    """
    n = len(measured)
    process = drift_rate**2 / fs_hz
    x_filt = np.empty(n)
    p_filt = np.empty(n)
    x, p = 0.0, _PRIOR_VARIANCE
    has_measurement = np.isfinite(measured) & np.isfinite(variance)
    for k in range(n):
        if k > 0:
            p += process
        if has_measurement[k]:
            innovation = (measured[k] - x + np.pi) % (2.0 * np.pi) - np.pi
            gain = p / (p + variance[k])
            x += gain * innovation
            p *= 1.0 - gain
        x_filt[k] = x
        p_filt[k] = p
    if not smoother or n < 2:
        return frames.wrap_angle(x_filt), np.sqrt(p_filt)
    x_s = x_filt.copy()
    p_s = p_filt.copy()
    for k in range(n - 2, -1, -1):
        p_pred = p_filt[k] + process
        c = p_filt[k] / p_pred
        x_s[k] = x_filt[k] + c * (x_s[k + 1] - x_filt[k])
        p_s[k] = p_filt[k] + c * c * (p_s[k + 1] - p_pred)
    return frames.wrap_angle(x_s), np.sqrt(np.maximum(p_s, 0.0))


def _hinge_track(
    a: np.ndarray,
    b: np.ndarray,
    valid: np.ndarray,
    *,
    fs_hz: float,
    drift_rate: float,
    smoother: bool,
    inclination_std: float,
    correlation_s: float,
    min_observability: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    h1_sq = a[:, 0] ** 2 + a[:, 1] ** 2
    h2_sq = b[:, 0] ** 2 + b[:, 1] ** 2
    observability = np.minimum(h1_sq, h2_sq)
    measured = frames.wrap_angle(np.arctan2(a[:, 1], a[:, 0]) - np.arctan2(b[:, 1], b[:, 0]))
    # A z-mismatch means the joint is not acting as this hinge at that moment: count it as tilt error.
    mismatch_z = a[:, 2] - b[:, 2]
    usable = valid & (observability >= min_observability)
    inflation = max(1.0, fs_hz * correlation_s)  # neighbouring samples share the 6D filter's error
    with np.errstate(divide="ignore", invalid="ignore"):
        variance = (inclination_std**2 + mismatch_z**2) * (1.0 / h1_sq + 1.0 / h2_sq) * inflation
    measured = np.where(usable, measured, np.nan)
    delta, std = _track_angle(measured, variance, fs_hz=fs_hz, drift_rate=drift_rate, smoother=smoother)
    return delta, std, observability


def _gyro_hinge_residual(
    q1: np.ndarray, q2: np.ndarray, gyr1: np.ndarray, gyr2: np.ndarray, a: np.ndarray, delta: np.ndarray, rows
) -> float:
    """Mean squared relative angular velocity (rad/s)^2 off the hinge axis, with the heading corrected by delta."""
    w1 = frames.rotate_to_global(q1[rows], gyr1[rows])
    w2 = frames.rotate_to_global(frames.quat_multiply(heading_rotation(delta[rows]), q2[rows]), gyr2[rows])
    relative = w2 - w1
    along = np.sum(relative * a[rows], axis=1, keepdims=True) * a[rows]
    return float(np.mean(np.sum((relative - along) ** 2, axis=1)))


def hinge_heading_offset(
    q_gs1,
    q_gs2,
    axis_1,
    axis_2,
    *,
    fs_hz: float,
    gyr_1=None,
    gyr_2=None,
    mode: str = "smoother",
    drift_rate_rad_per_sqrt_s: float = DEFAULT_DRIFT_RATE_RAD_PER_SQRT_S,
    inclination_std_rad: float = DEFAULT_INCLINATION_STD_RAD,
    error_correlation_s: float = DEFAULT_ERROR_CORRELATION_S,
    min_observability: float = DEFAULT_MIN_OBSERVABILITY,
) -> RelativeHeading:
    """Heading offset between two 6D orientations from a hinge joint's constraint ``R_GS1 j1 = Rz(delta) R_GS2 j2``.

    Each sample measures ``delta`` as the angle (about global up) from the horizontal projection of ``R_GS2 j2``
    to that of ``R_GS1 j1``, with variance ``(s^2 + dz^2) (1/h1^2 + 1/h2^2)`` (``s`` the inclination error,
    ``dz`` the difference of the two axes' z components, which a hinge keeps at 0, ``h1``, ``h2`` the lengths of
    the projections), inflated by ``fs_hz * error_correlation_s``. Samples whose smaller squared projection is below
    ``min_observability`` (axis near vertical) are not used. A one-state Kalman filter with a random-walk drift
    fuses them (Laidig, Schauer, Seel 2017).

    The sign of ``axis_2`` relative to ``axis_1`` is chosen by the data: with gyros, the sign whose corrected
    relative angular velocity stays closer to the hinge axis (squared residual at least 4 times smaller than the
    other sign's); without, the sign whose axis inclinations agree (z components of ``R_GS1 j1`` and
    ``+-R_GS2 j2``: the wrong sign's disagreement must exceed 3 times the right one's and 3 inclination errors).
    When the data cannot decide (the axis never leaves the horizontal), ``axis_2`` is kept as given and
    ``sign_resolved`` is false.

    Parameters
    ----------
    q_gs1, q_gs2 : array_like
        (N, 4) scalar-first orientations of the proximal and distal sensors (sensor -> global NWU) from 6D filters,
        on the same samples. Rows with a non-finite or zero quaternion are lost.
    axis_1, axis_2 : array_like
        (3,) unit hinge axis in the first and in the second sensor's frame.
    fs_hz : float
        Sample rate, Hz.
    gyr_1, gyr_2 : array_like, optional
        (N, 3) angular rates (rad/s, each in its own sensor frame), used only to choose the sign of ``axis_2``.
        Both or neither. Non-finite rows are lost.
    mode : {"smoother", "filter"}
        ``"smoother"``: forward filter and Rauch-Tung-Striebel backward pass (offline, best); ``"filter"``: causal.
    drift_rate_rad_per_sqrt_s : float
        Random-walk rate of the relative heading, rad/s^0.5.
    inclination_std_rad : float
        Inclination error of each orientation estimate, rad.
    error_correlation_s : float
        Correlation time of that error, s.
    min_observability : float
        Smallest squared horizontal projection of the axis (in both frames) for a sample to be used.

    Returns
    -------
    RelativeHeading
        The offset, its standard deviation, the corrected ``q_gs2`` and what the data could observe.
    """
    _check_common(fs_hz, mode, drift_rate_rad_per_sqrt_s)
    q1, q2, valid = _orientation_pair(q_gs1, q_gs2)
    n = len(q1)
    j1 = frames.unit_vector(axis_1, "axis_1")
    j2 = frames.unit_vector(axis_2, "axis_2")
    if (gyr_1 is None) != (gyr_2 is None):
        raise ValueError("give both gyr_1 and gyr_2, or neither")
    if gyr_1 is not None:
        g1 = _rates(gyr_1, n, "gyr_1")
        g2 = _rates(gyr_2, n, "gyr_2")
        valid &= np.all(np.isfinite(g1), axis=1) & np.all(np.isfinite(g2), axis=1)
    smoother = mode == "smoother"
    a = _global_vectors(q1, j1, valid)
    b = _global_vectors(q2, j2, valid)
    track = partial(
        _hinge_track,
        valid=valid,
        fs_hz=fs_hz,
        drift_rate=drift_rate_rad_per_sqrt_s,
        smoother=smoother,
        inclination_std=inclination_std_rad,
        correlation_s=error_correlation_s,
        min_observability=min_observability,
    )

    sign, resolved = 1, False
    tracks = {1: track(a, b)}
    if np.any(valid):
        if gyr_1 is not None:
            tracks[-1] = track(a, -b)
            rows = valid & (tracks[1][2] >= min_observability)
            if np.any(rows):
                cost = {s: _gyro_hinge_residual(q1, q2, g1, g2, a, tracks[s][0], rows) for s in (1, -1)}
                best, other = (1, -1) if cost[1] <= cost[-1] else (-1, 1)
                resolved = cost[other] > 4.0 * cost[best]
                if resolved:
                    sign = best
        if not resolved:
            rms = {s: float(np.sqrt(np.mean((a[valid, 2] - s * b[valid, 2]) ** 2))) for s in (1, -1)}
            best, other = (1, -1) if rms[1] <= rms[-1] else (-1, 1)
            resolved = rms[other] > 3.0 * max(rms[best], inclination_std_rad)
            if resolved:
                sign = best
                if sign not in tracks:
                    tracks[sign] = track(a, -b)
    delta, std, observability = tracks[sign]
    return _result(
        delta,
        std,
        q2,
        observability,
        valid,
        min_observability,
        axis_2_sign=sign,
        sign_resolved=resolved,
        axes_angle_rad=0.0 if sign > 0 else float(np.pi),
    )


def _result(
    delta: np.ndarray,
    std: np.ndarray,
    q2: np.ndarray,
    observability: np.ndarray,
    valid: np.ndarray,
    min_observability: float,
    *,
    axis_2_sign: int,
    sign_resolved: bool,
    axes_angle_rad: float,
    ambiguous_windows: int = 0,
) -> RelativeHeading:
    corrected = frames.quat_multiply(heading_rotation(delta), q2)
    corrected[~valid] = np.nan
    observability = np.where(valid, np.clip(observability, 0.0, 1.0), np.nan)
    kept = int(np.count_nonzero(valid))
    unobservable = float(np.count_nonzero(observability[valid] < min_observability) / kept) if kept else 1.0
    return RelativeHeading(
        delta_rad=delta,
        delta_std_rad=std,
        q_gs2_corrected=corrected,
        observability=observability,
        axis_2_sign=int(axis_2_sign),
        sign_resolved=bool(sign_resolved),
        lost_samples=int(len(valid) - kept),
        unobservable_fraction=unobservable,
        axes_angle_rad=float(axes_angle_rad),
        ambiguous_windows=int(ambiguous_windows),
    )


# --- two degrees of freedom ----------------------------------------------------------------------------------


def _dot_terms(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``a . Rz(delta) b = A cos(delta) + B sin(delta) + C``, per sample."""
    return a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1], a[:, 1] * b[:, 0] - a[:, 0] * b[:, 1], a[:, 2] * b[:, 2]


def _refine(
    coef_a: np.ndarray, coef_b: np.ndarray, coef_c: np.ndarray, delta: float, cosine: float, free: bool, steps: int
) -> tuple[float, float, float]:
    """Gauss-Newton from ``delta`` (and ``cosine`` when ``free``): ``(delta, cosine, sum of squared residuals)``."""
    for _ in range(steps):
        f = np.cos(delta) * coef_a + np.sin(delta) * coef_b + coef_c
        jac = -np.sin(delta) * coef_a + np.cos(delta) * coef_b
        residual = f - cosine
        if free:
            design = np.stack([jac, -np.ones_like(jac)], axis=1)
            step, *_ = np.linalg.lstsq(design, -residual, rcond=None)
            delta += float(step[0])
            cosine = float(np.clip(cosine + step[1], -1.0, 1.0))
        else:
            denom = float(jac @ jac)
            if denom <= 0:
                break
            delta -= float(jac @ residual) / denom
    f = np.cos(delta) * coef_a + np.sin(delta) * coef_b + coef_c
    return delta, cosine, float(np.sum((f - cosine) ** 2))


def _grid_minima(costs: np.ndarray) -> np.ndarray:
    """Indices of the local minima of costs on a circular grid, lowest first."""
    lower_than_left = costs <= np.roll(costs, 1)
    lower_than_right = costs <= np.roll(costs, -1)
    minima = np.flatnonzero(lower_than_left & lower_than_right)
    return minima[np.argsort(costs[minima])]


def _fit_window(
    coef_a: np.ndarray, coef_b: np.ndarray, coef_c: np.ndarray, cos_angle: float | None, steps: int, grid: np.ndarray
) -> tuple[float, float, float, float, float, float]:
    """Least-squares fit of delta (and the cosine of the axes' angle when ``cos_angle`` is None) to one window.

    The cost is a trigonometric polynomial of degree two in delta, so it has at most two minima; a window in which
    the axes barely move makes them almost equally deep. Gauss-Newton is run from every local minimum of a coarse
    grid (the better grid point may lie in the worse basin, as the true basin can be narrower than the grid's
    step) and the lowest converged minimum is kept; the other is returned as the rival.

    Returns ``(delta, cosine, residual variance, sum of squared sensitivities, rival's excess sum of squared
    residuals over the best's, rival's delta)``; the excess is inf and the rival's delta NaN without a rival.
    """
    values = np.cos(grid)[:, None] * coef_a + np.sin(grid)[:, None] * coef_b + coef_c
    free = cos_angle is None
    costs = np.var(values, axis=1) if cos_angle is None else np.mean((values - cos_angle) ** 2, axis=1)
    fits = []
    for index in _grid_minima(costs)[:2]:
        cosine = float(np.mean(values[index])) if cos_angle is None else float(cos_angle)
        fits.append(_refine(coef_a, coef_b, coef_c, float(grid[index]), cosine, free, steps))
    fits.sort(key=lambda fit: fit[2])
    delta, cosine, best_ssr = fits[0]
    rival_excess, rival_delta = np.inf, np.nan
    if len(fits) > 1 and abs(frames.wrap_angle(fits[1][0] - delta)) > np.radians(1.0):
        rival_excess, rival_delta = fits[1][2] - best_ssr, float(frames.wrap_angle(fits[1][0]))
    f = np.cos(delta) * coef_a + np.sin(delta) * coef_b + coef_c
    jac = -np.sin(delta) * coef_a + np.cos(delta) * coef_b
    residual_var = float(best_ssr / max(len(f) - (2 if free else 1), 1))
    if free:
        # the common offset of the residuals is taken by the cosine: the heading sees the rest
        jac = jac - np.mean(jac)
    return float(frames.wrap_angle(delta)), cosine, residual_var, float(jac @ jac), rival_excess, rival_delta


def two_dof_heading_offset(
    q_gs1,
    q_gs2,
    axis_1,
    axis_2,
    *,
    fs_hz: float,
    axes_angle_rad: float | None = None,
    mode: str = "smoother",
    window_s: float = 2.0,
    hop_s: float = 0.5,
    window_rate_hz: float = 10.0,
    gauss_newton_steps: int = 5,
    drift_rate_rad_per_sqrt_s: float = DEFAULT_DRIFT_RATE_RAD_PER_SQRT_S,
    inclination_std_rad: float = DEFAULT_INCLINATION_STD_RAD,
    error_correlation_s: float = DEFAULT_ERROR_CORRELATION_S,
    min_observability: float = DEFAULT_MIN_OBSERVABILITY,
) -> RelativeHeading:
    """Heading offset between two 6D orientations across a joint with two axes (Laidig et al. 2019/2021).

    ``axis_1`` is fixed in segment 1 and ``axis_2`` in segment 2 (e.g. elbow flexion in the upper arm and
    pronation along the forearm), so the angle between ``R_GS1 j1`` and ``Rz(delta) R_GS2 j2`` is constant. In
    windows of ``window_s`` every ``hop_s`` (samples taken at about ``window_rate_hz``), a grid search and
    Gauss-Newton steps fit ``delta`` (and, when ``axes_angle_rad`` is None, the angle: a first pass fits it per
    window, their median is then held fixed for the second). Each window's estimate, with the variance of least
    squares (the residual variance, at least the inclination error's, over the summed squared sensitivity, inflated
    by the window's overlap and by the samples' correlation), is a measurement at the window's centre for the same
    one-state Kalman filter and smoother as :func:`hinge_heading_offset`. A window whose mean squared sensitivity is
    below ``min_observability``, or that holds fewer than half its samples, gives no measurement.

    Parameters
    ----------
    q_gs1, q_gs2 : array_like
        (N, 4) scalar-first orientations (sensor -> global NWU) of the two sensors from 6D filters.
    axis_1, axis_2 : array_like
        (3,) unit axes in the first and in the second sensor's frame.
    fs_hz : float
        Sample rate, Hz.
    axes_angle_rad : float, optional
        Known angle (rad) between the two axes; estimated from the data when None (90 deg when no window can
        estimate it).
    mode : {"smoother", "filter"}
        Offline smoother or causal filter (a causal estimate is dated at the window's end, not its centre).
    window_s, hop_s : float
        Window length and step, s.
    window_rate_hz : float
        Rate (Hz) at which samples enter a window's fit.
    gauss_newton_steps : int
        Gauss-Newton iterations per window.
    drift_rate_rad_per_sqrt_s, inclination_std_rad, error_correlation_s, min_observability : float
        As for :func:`hinge_heading_offset` (observability here: the mean squared sensitivity of the constraint
        to delta over a window, in [0, 1]).

    Returns
    -------
    RelativeHeading
        The offset and its standard deviation per sample, the corrected ``q_gs2``, the observability, and the
        angle between the axes used (``axes_angle_rad``; ``sign_resolved`` false when a free angle could not be
        estimated).
    """
    _check_common(fs_hz, mode, drift_rate_rad_per_sqrt_s)
    if not (window_s > 0 and hop_s > 0 and window_rate_hz > 0):
        raise ValueError(
            f"window_s, hop_s and window_rate_hz must be positive, got {window_s}, {hop_s}, {window_rate_hz}"
        )
    if axes_angle_rad is not None and not (0.0 <= axes_angle_rad <= np.pi):
        raise ValueError(f"axes_angle_rad must lie in [0, pi], got {axes_angle_rad}")
    q1, q2, valid = _orientation_pair(q_gs1, q_gs2)
    n = len(q1)
    j1 = frames.unit_vector(axis_1, "axis_1")
    j2 = frames.unit_vector(axis_2, "axis_2")
    a = _global_vectors(q1, j1, valid)
    b = _global_vectors(q2, j2, valid)
    coef_a, coef_b, coef_c = _dot_terms(a, b)
    sensitivity_bound = (a[:, 0] ** 2 + a[:, 1] ** 2) * (b[:, 0] ** 2 + b[:, 1] ** 2)

    half = max(int(round(0.5 * window_s * fs_hz)), 1)
    hop = max(int(round(hop_s * fs_hz)), 1)
    stride = max(int(round(fs_hz / window_rate_hz)), 1)
    centres = np.arange(0, n, hop) if mode == "smoother" else np.arange(2 * half, n, hop)
    grid = np.radians(np.arange(0.0, 360.0, 5.0))

    def windows(cos_angle: float | None):
        for centre in centres:
            lo = int(centre) - (half if mode == "smoother" else 2 * half)
            hi = int(centre) + (half + 1 if mode == "smoother" else 1)
            rows = np.arange(max(lo, 0), min(hi, n), stride)
            rows = rows[valid[rows]]
            if len(rows) < max(0.5 * (hi - lo) / stride, 3):
                continue
            bound = float(np.mean(sensitivity_bound[rows]))
            if bound < min_observability:
                continue
            fit = _fit_window(coef_a[rows], coef_b[rows], coef_c[rows], cos_angle, gauss_newton_steps, grid)
            yield centre, fit

    correlation = max(1.0, window_rate_hz * error_correlation_s)
    cos_angle = None if axes_angle_rad is None else float(np.cos(axes_angle_rad))
    angle_known = cos_angle is not None
    if cos_angle is None:
        first_pass = [fit for _, fit in windows(None) if fit[3] > 0]
        decided = [
            fit[1]
            for fit in first_pass
            if fit[4] / (max(fit[2], inclination_std_rad**2) * correlation) >= AMBIGUITY_EVIDENCE
        ]
        cosines = decided or [fit[1] for fit in first_pass]
        cos_angle = float(np.median(cosines)) if cosines else 0.0  # no window could tell: perpendicular axes
    measured = np.full(n, np.nan)
    variance = np.full(n, np.inf)
    overlap = max(1.0, 2 * half / hop)
    fitted = 0
    ambiguous = 0
    for centre, (delta, _, residual_var, info, rival_excess, rival_delta) in windows(cos_angle):
        if info <= 0:
            continue
        fitted += 1
        noise = max(residual_var, inclination_std_rad**2)
        measured[centre] = delta
        variance[centre] = noise / info * overlap * correlation
        # The window's two minima as two hypotheses: the rival's weight from the likelihood ratio, with the
        # samples' correlation counted, and the variance of the two-point mixture added to the fit's own.
        evidence = rival_excess / (noise * correlation)
        if np.isfinite(evidence):
            rival_weight = 1.0 / (1.0 + np.exp(min(0.5 * evidence, 700.0)))
            separation = float(frames.wrap_angle(rival_delta - delta))
            variance[centre] += rival_weight * (1.0 - rival_weight) * separation**2
            ambiguous += int(evidence < AMBIGUITY_EVIDENCE)
    delta, std = _track_angle(
        measured, variance, fs_hz=fs_hz, drift_rate=drift_rate_rad_per_sqrt_s, smoother=mode == "smoother"
    )
    jac_sq = np.where(valid, (-np.sin(delta) * coef_a + np.cos(delta) * coef_b) ** 2, 0.0)
    weight = uniform_filter1d(valid.astype(float), size=2 * half + 1, mode="nearest")
    with np.errstate(divide="ignore", invalid="ignore"):
        observability = uniform_filter1d(jac_sq, size=2 * half + 1, mode="nearest") / weight
    return _result(
        delta,
        std,
        q2,
        np.nan_to_num(observability, nan=0.0),
        valid,
        min_observability,
        axis_2_sign=1,
        sign_resolved=angle_known or fitted > 0,
        axes_angle_rad=float(np.arccos(np.clip(cos_angle, -1.0, 1.0))),
        ambiguous_windows=ambiguous,
    )
