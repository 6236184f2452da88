"""Input checks shared by every orientation estimator: shapes, bad samples, the initial orientation, timing.

Policy for bad samples (the same for the reference implementations, the compiled kernels and the peer
adapters, because all of them consume the output of :func:`prepare_inputs`):

* **Gyroscope**: a row with any non-finite component is a gap. Gaps are *bridged* by linear interpolation of
  each axis between the valid samples on either side (leading and trailing gaps hold the nearest valid
  sample; a recording with no valid gyroscope sample is integrated as zero rate). The propagation therefore
  never sees NaN and the filter state never becomes NaN.
* **Accelerometer**: a row that is non-finite, or whose norm is 0 or overflows, cannot give a direction of
  gravity. It is *flagged* as unusable and the correction step is skipped for that sample (the filter
  propagates with the gyroscope alone); the stateless ``acc_mag`` estimator returns NaN there. A saturated
  but finite sample is used as it is (it is merely a wrong measurement, and gating it is a filter design
  choice the paper does not make).
* **Magnetometer**: the same test; an unusable row skips the heading correction only.

Every bridged or flagged sample is reported once per call with an :class:`InputQualityWarning` naming the
channel, the count and the first index.
"""

from __future__ import annotations

import os
import sys
import warnings
from dataclasses import dataclass

import numpy as np


class InputQualityWarning(UserWarning):
    """Some input samples were bridged (gyroscope gaps) or skipped (unusable accelerometer/magnetometer)."""


@dataclass(frozen=True)
class PreparedInputs:
    """Sensor arrays made safe for an estimator, with the masks that say which samples carry information.

    Attributes
    ----------
    gyr_rps : (N, 3) float array
        Angular rate in rad/s, gaps bridged (never NaN).
    acc_mps2 : (N, 3) float array
        Specific force in m/s^2, unusable rows set to 0.
    acc_valid : (N,) bool array
        True where the accelerometer gives a direction of gravity.
    mag : (N, 3) float array or None
        Magnetic field (any unit), unusable rows set to 0; None when no magnetometer was given.
    mag_valid : (N,) bool array
        True where the magnetometer gives a direction (all False without a magnetometer).
    gyr_bridged : (N,) bool array
        True where the gyroscope sample was interpolated.
    """

    gyr_rps: np.ndarray
    acc_mps2: np.ndarray
    acc_valid: np.ndarray
    mag: np.ndarray | None
    mag_valid: np.ndarray
    gyr_bridged: np.ndarray

    @property
    def n_samples(self) -> int:
        return len(self.gyr_rps)


def check_fs_hz(fs_hz) -> float:
    """``fs_hz`` as a float, or a ``ValueError`` if it is not a finite positive number."""
    try:
        value = float(fs_hz)
    except (TypeError, ValueError):
        raise ValueError(f"fs_hz must be a positive number of samples per second, got {fs_hz!r}") from None
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"fs_hz must be a finite positive number of samples per second, got {fs_hz!r}")
    return value


def as_vector_series(values, name: str, n_samples: int | None = None) -> np.ndarray:
    """``values`` as a float ``(N, 3)`` array, or a ``ValueError`` naming the field and what is wrong."""
    try:
        array = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a numeric (N, 3) array: {error}") from None
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got shape {array.shape}")
    if n_samples is not None and len(array) != n_samples:
        raise ValueError(f"{name} has {len(array)} samples but gyr has {n_samples}; all channels must align")
    if len(array) == 0:
        raise ValueError(f"{name} is empty: an estimator needs at least one sample")
    return array


def _usable_direction(vectors: np.ndarray) -> np.ndarray:
    # The squared norm is finite and positive exactly when every component is finite and the norm can be
    # computed without overflow or underflow, which is what the estimators need to normalise the vector.
    with np.errstate(over="ignore", invalid="ignore"):
        squared_norm = np.einsum("ij,ij->i", vectors, vectors)
    return np.isfinite(squared_norm) & (squared_norm > 0)


def _finite_rows(values: np.ndarray) -> np.ndarray:
    if np.isfinite(values).all():  # the common case, ten times cheaper than the row-wise test
        return np.ones(len(values), dtype=bool)
    return np.isfinite(values).all(axis=1)


def _zero_unusable(values: np.ndarray, valid: np.ndarray) -> np.ndarray:
    return values if valid.all() else np.where(valid[:, None], values, 0.0)


def _bridge_gaps(values: np.ndarray, valid: np.ndarray) -> np.ndarray:
    if valid.all():
        return values
    if not valid.any():
        return np.zeros_like(values)
    index = np.arange(len(values))
    bridged = np.empty_like(values)
    for axis in range(values.shape[1]):
        # np.interp holds the end values outside the valid range, which is the documented edge behaviour.
        bridged[:, axis] = np.interp(index, index[valid], values[valid, axis])
    return bridged


def prepare_inputs(gyr, acc, mag=None, *, warn: bool = True) -> PreparedInputs:
    """Check shapes, bridge gyroscope gaps and flag unusable accelerometer/magnetometer samples.

    Parameters
    ----------
    gyr : (N, 3) array_like
        Angular rate, rad/s, sensor frame.
    acc : (N, 3) array_like or None
        Specific force, m/s^2, sensor frame. None is allowed for pure gyroscope integration (every sample is
        then flagged as unusable).
    mag : (N, 3) array_like or None
        Magnetic field, any unit (only its direction is used).
    warn : bool
        Emit one :class:`InputQualityWarning` per channel with bridged or unusable samples.

    Returns
    -------
    PreparedInputs
    """
    gyr = as_vector_series(gyr, "gyr")
    n_samples = len(gyr)
    gyr_finite = _finite_rows(gyr)
    gyr_clean = _bridge_gaps(gyr, gyr_finite)

    if acc is None:
        acc = np.zeros((n_samples, 3))
        acc_valid = np.zeros(n_samples, dtype=bool)
        acc_given = False
    else:
        acc = as_vector_series(acc, "acc", n_samples)
        acc_valid = _usable_direction(acc)
        acc_given = True
    acc_clean = _zero_unusable(acc, acc_valid)

    if mag is None:
        mag_clean = None
        mag_valid = np.zeros(n_samples, dtype=bool)
    else:
        mag = as_vector_series(mag, "mag", n_samples)
        mag_valid = _usable_direction(mag)
        mag_clean = _zero_unusable(mag, mag_valid)

    if warn:
        messages = []
        if not gyr_finite.all():
            bad = np.flatnonzero(~gyr_finite)
            messages.append(
                f"gyr: {len(bad)} non-finite sample(s) bridged by linear interpolation (first at index {bad[0]})"
            )
        if acc_given and not acc_valid.all():
            bad = np.flatnonzero(~acc_valid)
            messages.append(
                f"acc: {len(bad)} unusable sample(s) (non-finite or zero norm), correction skipped "
                f"(first at index {bad[0]})"
            )
        if mag is not None and not mag_valid.all():
            bad = np.flatnonzero(~mag_valid)
            messages.append(
                f"mag: {len(bad)} unusable sample(s) (non-finite or zero norm), heading correction skipped "
                f"(first at index {bad[0]})"
            )
        if messages:
            warnings.warn("; ".join(messages), InputQualityWarning, stacklevel=_stacklevel_outside_package())

    return PreparedInputs(
        gyr_rps=np.ascontiguousarray(gyr_clean),
        acc_mps2=np.ascontiguousarray(acc_clean),
        acc_valid=acc_valid,
        mag=None if mag_clean is None else np.ascontiguousarray(mag_clean),
        mag_valid=mag_valid,
        gyr_bridged=~gyr_finite,
    )


def _stacklevel_outside_package() -> int:
    """``stacklevel`` for ``warnings.warn`` in the caller that names the first line outside this package."""
    package_dir = os.path.dirname(os.path.abspath(__file__))
    frame, level = sys._getframe(1), 1
    while frame is not None and os.path.dirname(os.path.abspath(frame.f_code.co_filename)) == package_dir:
        frame, level = frame.f_back, level + 1
    return level


def as_initial_quaternion(q0) -> np.ndarray:
    """A user-given initial orientation as a unit scalar-first quaternion, or a clear ``ValueError``."""
    q = np.asarray(q0, dtype=float)
    if q.shape != (4,):
        raise ValueError(f"q0 must be one scalar-first quaternion [w, x, y, z] of shape (4,), got {q.shape}")
    norm = np.linalg.norm(q)
    if not np.isfinite(norm) or norm == 0:
        raise ValueError(f"q0 must be a finite non-zero quaternion, got {q0!r}")
    return q / norm


# --- timing --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SamplingCheck:
    """What a time vector says about the sampling, compared with the nominal ``fs_hz``.

    Attributes
    ----------
    fs_nominal_hz : float
        The rate the caller claims.
    fs_measured_hz : float
        ``1 / median(diff(time_s))``.
    n_intervals : int
        Number of sample intervals checked.
    max_jitter_fraction : float
        Largest ``|dt - 1/fs_nominal| * fs_nominal`` over all intervals.
    n_irregular : int
        Intervals deviating from ``1/fs_nominal`` by more than the tolerance (gaps included).
    first_irregular_index : int or None
        Index ``i`` of the first irregular interval ``time_s[i+1] - time_s[i]``.
    n_gaps : int
        Intervals longer than 1.5 nominal periods, i.e. at least one sample missing.
    jitter_tolerance : float
        The tolerance used (fraction of the nominal period).
    """

    fs_nominal_hz: float
    fs_measured_hz: float
    n_intervals: int
    max_jitter_fraction: float
    n_irregular: int
    first_irregular_index: int | None
    n_gaps: int
    jitter_tolerance: float

    @property
    def rate_matches(self) -> bool:
        """True when the median rate is within the tolerance of the nominal one."""
        return abs(self.fs_measured_hz / self.fs_nominal_hz - 1.0) <= self.jitter_tolerance

    @property
    def ok(self) -> bool:
        """True when the rate matches and no interval deviates by more than the tolerance."""
        return self.rate_matches and self.n_irregular == 0

    def describe(self) -> str:
        """One line saying what is wrong, or that the timing is fine."""
        if self.ok:
            return (
                f"sampling OK: {self.fs_measured_hz:.6g} Hz measured for fs_hz={self.fs_nominal_hz:.6g}, "
                f"max jitter {100 * self.max_jitter_fraction:.3g} % of a period"
            )
        problems = []
        if not self.rate_matches:
            problems.append(
                f"fs_hz={self.fs_nominal_hz:.6g} but the timestamps say {self.fs_measured_hz:.6g} Hz (median interval)"
            )
        if self.n_irregular:
            problems.append(
                f"{self.n_irregular} of {self.n_intervals} intervals deviate by more than "
                f"{100 * self.jitter_tolerance:.3g} % of the nominal period (max "
                f"{100 * self.max_jitter_fraction:.3g} %, first after sample {self.first_irregular_index}, "
                f"{self.n_gaps} gap(s) with missing samples)"
            )
        return "sampling problem: " + "; ".join(problems)


def check_sampling(time_s, fs_hz, *, jitter_tolerance: float = 0.1, raise_error: bool = False) -> SamplingCheck:
    """Compare a time vector with the nominal sampling rate the estimators will be given.

    The estimators take a constant ``fs_hz``; this reports a wrong ``fs_hz`` (the median interval disagrees
    with it by more than ``jitter_tolerance``) and any interval off by more than ``jitter_tolerance`` of the
    nominal period (jitter, or gaps where samples are missing).

    Parameters
    ----------
    time_s : (N,) array_like
        Sample times in seconds, strictly increasing.
    fs_hz : float
        Nominal sampling rate.
    jitter_tolerance : float
        Allowed deviation as a fraction of the nominal period (0.1 = 10 %).
    raise_error : bool
        Raise ``ValueError`` with :meth:`SamplingCheck.describe` instead of returning a failed check.

    Returns
    -------
    SamplingCheck

    Raises
    ------
    ValueError
        Always for a time vector that is not 1-D, has fewer than two samples, contains non-finite values or
        does not increase strictly (the index is named); for any timing problem when ``raise_error``.
    """
    fs_hz = check_fs_hz(fs_hz)
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or len(t) < 2:
        raise ValueError(f"time_s must be a 1-D array of at least 2 samples, got shape {t.shape}")
    bad = np.flatnonzero(~np.isfinite(t))
    if len(bad):
        raise ValueError(f"time_s has {len(bad)} non-finite value(s), first at index {bad[0]}")
    intervals = np.diff(t)
    backwards = np.flatnonzero(intervals <= 0)
    if len(backwards):
        i = backwards[0]
        raise ValueError(
            f"time_s must increase strictly; time_s[{i + 1}] = {float(t[i + 1])!r} follows "
            f"time_s[{i}] = {float(t[i])!r}"
        )
    period_s = 1.0 / fs_hz
    deviation = np.abs(intervals - period_s) / period_s
    irregular = np.flatnonzero(deviation > jitter_tolerance)
    check = SamplingCheck(
        fs_nominal_hz=fs_hz,
        fs_measured_hz=float(1.0 / np.median(intervals)),
        n_intervals=len(intervals),
        max_jitter_fraction=float(deviation.max()),
        n_irregular=len(irregular),
        first_irregular_index=int(irregular[0]) if len(irregular) else None,
        n_gaps=int(np.count_nonzero(intervals > 1.5 * period_s)),
        jitter_tolerance=float(jitter_tolerance),
    )
    if raise_error and not check.ok:
        raise ValueError(check.describe())
    return check


def first_valid_index(valid: np.ndarray) -> int | None:
    hits = np.flatnonzero(valid)
    return int(hits[0]) if len(hits) else None
