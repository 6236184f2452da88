"""Analysis of results: error metrics between an estimate and a reference.

Orientation errors follow the BROAD benchmark (Laidig et al., Data 6(7):72, 2021): the error quaternion
``e = q_est * conj(q_ref)`` is expressed in the earth (global) frame without any further alignment, and
split into

* total error ``2 acos|w|``: the angle of the rotation between the two orientations;
* heading error ``2 atan(|z| / |w|)``: the part about the vertical;
* inclination error ``2 acos(sqrt(w^2 + z^2))``: the part about a horizontal axis (tilt).

They are computed here in the algebraically identical forms ``2 atan2(|(x, y, z)|, |w|)``,
``2 atan2(|z|, |w|)`` and ``2 atan2(sqrt(x^2 + y^2), sqrt(w^2 + z^2))``, because ``acos`` of a number
close to 1 loses half the digits (an error below about 1e-6 deg would read as 0 or 2e-6 deg). Angles are
in radians; NaN in either series gives NaN for that sample only.

Also here: angles in degrees as the notebooks plot them, and reading a parameter sweep (:func:`range_within`,
:func:`log_crossings`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from limbkit import frames


@dataclass(frozen=True)
class OrientationError:
    """Per-sample orientation error (rad), see the module docstring.

    Attributes
    ----------
    total_rad, heading_rad, inclination_rad : ndarray
        Each of the shape of the input series without its last axis.
    """

    total_rad: np.ndarray
    heading_rad: np.ndarray
    inclination_rad: np.ndarray


def _quaternions(q, name: str) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != 4:
        raise ValueError(f"{name} must be scalar-first quaternions [w, x, y, z] of shape (..., 4), got {q.shape}")
    return q


def error_quaternion(q_est, q_ref) -> np.ndarray:
    """``q_est * conj(q_ref)``, normalised: the rotation from the reference to the estimate, earth frame."""
    q_est = _quaternions(q_est, "q_est")
    q_ref = _quaternions(q_ref, "q_ref")
    try:
        np.broadcast_shapes(q_est.shape, q_ref.shape)
    except ValueError:
        raise ValueError(f"q_est {q_est.shape} and q_ref {q_ref.shape} do not match") from None
    e = frames.quat_multiply(q_est, frames.quat_conjugate(q_ref))
    with np.errstate(invalid="ignore", divide="ignore"):
        return e / np.linalg.norm(e, axis=-1, keepdims=True)


def orientation_error(q_est, q_ref) -> OrientationError:
    """Total, heading and inclination error between two quaternion series (BROAD's definitions).

    Parameters
    ----------
    q_est, q_ref : (..., 4) array_like
        Estimated and reference orientations ``R_GS`` in the same global frame, scalar-first. Their signs do
        not matter (``q`` and ``-q`` are the same rotation).

    Returns
    -------
    OrientationError
        Angles in rad, in ``[0, pi]``.
    """
    e = error_quaternion(q_est, q_ref)
    w, x, y, z = np.abs(np.moveaxis(e, -1, 0))
    return OrientationError(
        total_rad=2.0 * np.arctan2(np.sqrt(x * x + y * y + z * z), w),
        heading_rad=2.0 * np.arctan2(z, w),
        inclination_rad=2.0 * np.arctan2(np.sqrt(x * x + y * y), np.sqrt(w * w + z * z)),
    )


def euler_angle_errors(q_est, q_ref) -> np.ndarray:
    """Differences of the Z-Y'-X'' Euler angles, ``[yaw, pitch, roll]`` (rad), each wrapped into [-pi, pi).

    This is how the paper reports static accuracy (Table 1: roll, pitch, yaw errors against the MTx). Note
    that Euler differences depend on the orientation itself and are ill-defined near pitch = +-90 deg; the
    rotation-based :func:`orientation_error` is not.

    Parameters
    ----------
    q_est, q_ref : (..., 4) array_like
        Scalar-first quaternions.

    Returns
    -------
    (..., 3) ndarray
        ``wrap(angles(q_est) - angles(q_ref))`` in the order ``[yaw, pitch, roll]`` of :mod:`limbkit.frames`.
    """
    q_est = _quaternions(q_est, "q_est")
    q_ref = _quaternions(q_ref, "q_ref")
    return frames.wrap_angle(_euler_with_nan(q_est) - _euler_with_nan(q_ref))


def _euler_with_nan(q: np.ndarray) -> np.ndarray:
    # scipy refuses NaN quaternions; such samples give NaN angles here.
    flat = q.reshape(-1, 4)
    finite = np.isfinite(flat).all(axis=1) & (np.abs(flat).sum(axis=1) > 0)
    angles = np.full((len(flat), 3), np.nan)
    if finite.any():
        angles[finite] = frames.quat_to_euler_zyx(flat[finite])
    return angles.reshape(q.shape[:-1] + (3,))


def rmse(errors, mask=None, axis: int = 0):
    """Root mean square of ``errors`` over the samples selected by ``mask``, ignoring NaN.

    Parameters
    ----------
    errors : array_like
        Errors, samples along ``axis`` (for example the output of :func:`orientation_error` or
        :func:`euler_angle_errors`).
    mask : (N,) array_like of bool or None
        Samples to include (e.g. BROAD's ``movement`` flag); None includes all.
    axis : int
        The sample axis.

    Returns
    -------
    float or ndarray
        NaN where no selected sample is finite.
    """
    errors = np.asarray(errors, dtype=float)
    if mask is not None:
        mask = np.asarray(mask, dtype=bool).ravel()
        if len(mask) != errors.shape[axis]:
            raise ValueError(f"mask has {len(mask)} samples but errors has {errors.shape[axis]} along axis {axis}")
        errors = np.compress(mask, errors, axis=axis)
    squared = errors * errors
    count = np.sum(np.isfinite(squared), axis=axis)
    total = np.nansum(squared, axis=axis)
    with np.errstate(invalid="ignore", divide="ignore"):
        result = np.sqrt(np.where(count > 0, total / np.maximum(count, 1), np.nan))
    return float(result) if np.ndim(result) == 0 else result


@dataclass(frozen=True)
class SegmentStatistics:
    """Mean and standard deviation of a quantity within each segment (NaN ignored).

    Attributes
    ----------
    mean, sd : ndarray
        Shape ``(S,) + values.shape[1:]``; ``sd`` is the sample standard deviation (``ddof=1``), NaN for a
        segment with fewer than two finite samples.
    n : ndarray of int
        Finite samples per segment (and per component).
    starts, stops : ndarray of int
        The segments, half-open sample ranges ``[start, stop)``.
    """

    mean: np.ndarray
    sd: np.ndarray
    n: np.ndarray
    starts: np.ndarray
    stops: np.ndarray


def segment_mean_sd(values, segments) -> SegmentStatistics:
    """Mean +- SD of ``values`` in each segment, e.g. the error per static pose of a goniometer test.

    Parameters
    ----------
    values : (N, ...) array_like
        One row per sample.
    segments : (S, 2) array_like of int
        Half-open sample ranges ``[start, stop)``.

    Returns
    -------
    SegmentStatistics
    """
    values = np.asarray(values, dtype=float)
    bounds = np.asarray(segments)
    if bounds.ndim != 2 or bounds.shape[1] != 2:
        raise ValueError(f"segments must be (S, 2) pairs [start, stop), got shape {bounds.shape}")
    if not np.issubdtype(bounds.dtype, np.integer):
        if not np.all(bounds == np.round(bounds)):
            raise ValueError("segments must hold integer sample indices")
        bounds = bounds.astype(int)
    means, sds, counts = [], [], []
    for i, (start, stop) in enumerate(bounds):
        if not 0 <= start < stop <= len(values):
            raise ValueError(f"segment {i} = [{start}, {stop}) is empty or outside the {len(values)} samples")
        chunk = values[start:stop]
        finite = np.isfinite(chunk)
        n = finite.sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = np.nansum(chunk, axis=0) / np.where(n > 0, n, np.nan)
            deviation = np.where(finite, chunk - mean, 0.0)
            sd = np.sqrt(np.sum(deviation * deviation, axis=0) / np.where(n > 1, n - 1, np.nan))
        means.append(mean)
        sds.append(sd)
        counts.append(n)
    return SegmentStatistics(
        mean=np.array(means),
        sd=np.array(sds),
        n=np.array(counts),
        starts=bounds[:, 0].copy(),
        stops=bounds[:, 1].copy(),
    )


# ---------------------------------------------------------------------------------------------------------------
# Angles in degrees.
# ---------------------------------------------------------------------------------------------------------------


def wrap_deg(angle_deg) -> np.ndarray:
    """Angles (deg) wrapped into [-180, 180)."""
    return np.degrees(frames.wrap_angle(np.radians(angle_deg)))


def euler_deg(q) -> np.ndarray:
    """Z-Y'-X'' Euler angles ``[yaw, pitch, roll]`` (deg) of quaternions (N, 4)."""
    return np.degrees(frames.quat_to_euler_zyx(q))


def euler_at_times(time_from, angles_deg, time_to) -> np.ndarray:
    """Euler angles (N, 3) in deg sampled at ``time_from``, linearly interpolated at ``time_to``: unwrapped first,
    so an angle crossing +-180 deg is interpolated the short way, then wrapped again.
    """
    unwrapped = np.unwrap(np.radians(angles_deg), axis=0)
    return wrap_deg(np.column_stack([np.degrees(np.interp(time_to, time_from, unwrapped[:, i])) for i in range(3)]))


def unwrapped_roll_deg(q) -> np.ndarray:
    """Z-Y'-X'' roll (deg) of quaternions (..., N, 4), unwrapped along the sample axis (continuous through +-180)."""
    q = np.asarray(q, dtype=float)
    flat = frames.quat_to_euler_zyx(q.reshape(-1, 4))[:, 2].reshape(q.shape[:-1])
    return np.degrees(np.unwrap(flat, axis=-1))


# ---------------------------------------------------------------------------------------------------------------
# Reading a parameter sweep.
# ---------------------------------------------------------------------------------------------------------------


def range_within(parameters, errors, limit: float) -> tuple[float, float] | None:
    """The smallest and largest swept parameter at which the error is at most ``limit`` (None if nowhere).

    ``parameters`` are in increasing order, one per entry of ``errors``.
    """
    parameters, errors = np.asarray(parameters), np.asarray(errors)
    inside = np.flatnonzero(errors <= limit)
    return (parameters[inside[0]], parameters[inside[-1]]) if len(inside) else None


def log_crossings(parameters, errors, level: float) -> list[float]:
    """The parameters where the error curve crosses ``level``, interpolated linearly in the error and in the
    logarithm of the (positive) parameter between neighbouring sweep points.
    """
    parameters, errors = np.asarray(parameters), np.asarray(errors)
    out = []
    for k in np.flatnonzero(np.diff(np.sign(errors - level)) != 0):
        f = (level - errors[k]) / (errors[k + 1] - errors[k])
        out.append(float(np.exp(np.log(parameters[k]) + f * (np.log(parameters[k + 1]) - np.log(parameters[k])))))
    return out
