"""Synchronisation of two measurement systems: motion onset (paper eq. 26), resampling, cross-correlation.

The paper synchronises its systems by the start of the motion: every subject rests before a test, and motion
starts where the short-time energy of the gyro norm (eq. 26)

    E_i = sum over the window of N samples of sqrt(wx^2 + wy^2 + wz^2)

crosses a threshold. limbkit makes the rule explicit:

* the gyro offset of the rest phase (its mean rate, paper eq. 20) is removed before the norm is taken, so that
  ``E`` measures motion and not the bias of an uncalibrated gyro;
* the window is trailing, ``E_i`` sums samples ``i - N + 1 .. i`` (``N = round(window_s * fs_hz)``), so the
  first sample at which ``E`` rises is the first sample that moves;
* the threshold is ``mean(E) + k_sd * SD(E)`` over the rest phase (the first ``rest_s`` seconds); with
  ``k_sd = 5`` noise alone crosses it with a probability below 1e-6 per sample (for Gaussian ``E``; a gyro whose
  noise is below one count gives a discrete ``E`` that crosses now and then, hence the next rule);
* the onset is the first sample after the rest phase at which ``E`` exceeds the threshold and stays above it
  for ``min_duration_s``; the offset is the last moving sample: the end of the last stretch that stays above the
  threshold for ``min_duration_s``, minus the ``N - 1`` samples by which the trailing window outlasts the motion.

The rule finds where the *sensor* starts and stops moving: a device that keeps moving on the limb after the limb
stops (a heavy controller rocking on soft tissue) ends later than the limb does.

How early the rule fires depends on the noise: a movement that starts smoothly from rest (a minimum-jerk
movement's rate grows as t^2) crosses the threshold of a noisy gyro later than that of a quiet one. Two systems
aligned by their onsets are therefore off by the difference of their detection lags; :func:`synchronise`
measures that residual by cross-correlating the two gyro norms (which do not depend on how each sensor is
mounted on the segment) on one time base, and reports it.

Times are seconds; rates rad/s (any consistent unit works for onsets); an offset ``offset_s`` maps system B's
clock onto system A's: ``t_A = t_B + offset_s``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from limbkit import frames


class NoRestPhaseError(ValueError):
    """The recording does not begin with the rest phase the onset rule needs."""


class NoMotionError(NoRestPhaseError):
    """The recording rests throughout: no sample after the rest phase crosses the threshold."""


def _gyr(values, name: str = "gyr") -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape[1] != 3:
        raise ValueError(f"{name} must be an (N, 3) series of angular rates, got shape {values.shape}")
    return values


def _positive(value: float, name: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be positive, got {value!r}")
    return value


def window_samples(window_s: float, fs_hz: float) -> int:
    """``N`` of eq. 26: the window in samples (at least 1)."""
    return max(1, int(round(_positive(window_s, "window_s") * _positive(fs_hz, "fs_hz"))))


def gyro_norm(gyr, bias=None) -> np.ndarray:
    """``|w - bias|`` per sample (N,)."""
    gyr = _gyr(gyr)
    return np.linalg.norm(gyr - (np.zeros(3) if bias is None else np.asarray(bias, dtype=float)), axis=1)


def short_time_energy(gyr, window_n: int, *, bias=None) -> np.ndarray:
    """Paper eq. 26 over a trailing window: ``E_i = sum_{j=i-N+1}^{i} |w_j - bias|``.

    The first ``N - 1`` values (an incomplete window) are NaN.
    """
    n = int(window_n)
    if n < 1:
        raise ValueError(f"window_n must be >= 1, got {window_n!r}")
    norm = gyro_norm(gyr, bias)
    energy = np.full(len(norm), np.nan)
    if len(norm) >= n:
        cumulative = np.concatenate([[0.0], np.cumsum(norm)])
        energy[n - 1 :] = cumulative[n:] - cumulative[:-n]
    return energy


@dataclass(frozen=True)
class MotionBounds:
    """Where a motion starts and ends by the threshold rule (see the module docstring).

    Attributes
    ----------
    onset_index, offset_index : int, int or None
        First and last moving sample; ``offset_index`` is None when the motion lasts until the end (no final
        rest).
    onset_s, offset_s : float, float or None
        The same as times on the recording's clock.
    threshold : float
        ``rest_mean + k_sd * rest_sd`` of ``E``.
    rest_mean, rest_sd : float
        Mean and SD of ``E`` over the rest phase.
    rest_stop_index : int
        End (exclusive) of the rest phase used.
    window_n : int
        ``N`` of eq. 26.
    bias : numpy.ndarray
        (3,) rest-phase mean rate removed before the norm.
    energy : numpy.ndarray
        (N,) ``E``.
    """

    onset_index: int
    offset_index: int | None
    onset_s: float
    offset_s: float | None
    threshold: float
    rest_mean: float
    rest_sd: float
    rest_stop_index: int
    window_n: int
    bias: np.ndarray
    energy: np.ndarray


def _times(time_s, n: int, fs_hz: float) -> np.ndarray:
    if time_s is None:
        return np.arange(n) / fs_hz
    time_s = np.asarray(time_s, dtype=float)
    if time_s.shape != (n,):
        raise ValueError(f"time_s has shape {time_s.shape}, expected ({n},) like the rates")
    if n > 1 and np.any(np.diff(time_s) <= 0):
        raise ValueError("time_s must increase strictly")
    return time_s


def _rest_statistics(gyr: np.ndarray, fs_hz: float, rest_s: float, window_n: int, max_rest_sd_rad_s: float):
    rest_stop = int(round(_positive(rest_s, "rest_s") * fs_hz))
    if rest_stop < window_n + 10 or rest_stop >= len(gyr):
        raise NoRestPhaseError(
            f"a rest phase of {rest_s} s ({rest_stop} samples at {fs_hz} Hz) needs at least {window_n + 10} samples "
            f"and must end before the recording does ({len(gyr)} samples)"
        )
    rest = gyr[:rest_stop]
    if not np.all(np.isfinite(rest)):
        raise NoRestPhaseError(f"the rest phase (first {rest_s} s) holds NaN or inf rates")
    spread = rest.std(axis=0)
    if np.any(spread > max_rest_sd_rad_s):
        raise NoRestPhaseError(
            f"no rest phase precedes the motion: in the first {rest_s} s the rate varies by "
            f"{np.round(spread, 4).tolist()} (SD per axis) > {max_rest_sd_rad_s}; the subject must keep still "
            "before the test (or pass a shorter rest_s)"
        )
    bias = rest.mean(axis=0)
    return rest_stop, bias


def motion_bounds(
    gyr,
    fs_hz: float,
    *,
    time_s=None,
    rest_s: float = 1.0,
    window_s: float = 0.1,
    k_sd: float = 5.0,
    min_duration_s: float = 0.2,
    max_rest_sd_rad_s: float = 0.1,
    min_rate_rad_s: float = 1e-6,
) -> MotionBounds:
    """Motion onset and offset by the short-time energy of the gyro norm (paper eq. 26).

    Parameters
    ----------
    gyr : (N, 3) array_like
        Angular rate, rad/s (raw counts work too if ``max_rest_sd_rad_s`` is scaled with them).
    fs_hz : float
        Sample rate.
    time_s : (N,) array_like, optional
        The recording's time base (the onset and offset times are read from it); ``k / fs_hz`` by default.
    rest_s : float
        Length of the rest phase at the start, s: it gives the gyro offset and the threshold.
    window_s : float
        Window of eq. 26, s.
    k_sd : float
        Threshold in rest-phase standard deviations of ``E`` above its rest-phase mean.
    min_duration_s : float
        ``E`` must stay above the threshold this long for the crossing to count as motion.
    max_rest_sd_rad_s : float
        Largest per-axis SD of the rate in the rest phase that still counts as rest.
    min_rate_rad_s : float
        Floor of the threshold above the rest mean, per sample of the window: a rest without any noise (simulated
        data) would otherwise put the threshold at the rest mean itself, where rounding errors cross it.

    Raises
    ------
    NoRestPhaseError
        When the first ``rest_s`` seconds are not at rest, are too short, or the threshold is crossed inside
        them; or when no motion follows.
    """
    gyr = _gyr(gyr)
    fs_hz = _positive(fs_hz, "fs_hz")
    time = _times(time_s, len(gyr), fs_hz)
    n = window_samples(window_s, fs_hz)
    rest_stop, bias = _rest_statistics(gyr, fs_hz, rest_s, n, max_rest_sd_rad_s)
    energy = short_time_energy(gyr, n, bias=bias)
    rest_energy = energy[n - 1 : rest_stop]
    mean, sd = float(np.mean(rest_energy)), float(np.std(rest_energy))
    threshold = mean + max(float(k_sd) * sd, n * float(min_rate_rad_s))
    above = np.nan_to_num(energy, nan=-np.inf) > threshold
    # Motion already inside the rest phase: the last part of the rest is above the threshold.
    tail = above[max(n - 1, rest_stop - n) : rest_stop]
    if tail.size and tail.all():
        raise NoRestPhaseError(
            f"no rest phase precedes the motion: E exceeds the rest threshold already at "
            f"{time[rest_stop - 1]:.3f} s, inside the first {rest_s} s"
        )
    min_n = max(1, int(round(_positive(min_duration_s, "min_duration_s") * fs_hz)))
    onset = _first_sustained(above, rest_stop, min_n)
    if onset is None:
        raise NoMotionError(
            f"no motion after the rest phase: E never exceeds the threshold {threshold:.4g} for {min_duration_s} s"
        )
    # The last sample of the last sustained stretch above the threshold (searched backwards, so that a lone
    # noise excursion in the final rest does not count).
    last = max(len(gyr) - 1 - _first_sustained(above[::-1], 0, min_n), onset)  # a run exists: the onset's
    ended = last < len(gyr) - min_n
    offset_index = max(last - (n - 1), onset) if ended else None
    return MotionBounds(
        onset,
        offset_index,
        float(time[onset]),
        float(time[offset_index]) if offset_index is not None else None,
        threshold,
        mean,
        sd,
        rest_stop,
        n,
        bias,
        energy,
    )


def _first_sustained(above: np.ndarray, start: int, min_n: int) -> int | None:
    """First index >= start from which ``above`` holds for ``min_n`` samples."""
    run = 0
    for index in range(start, len(above)):
        run = run + 1 if above[index] else 0
        if run >= min_n:
            return index - min_n + 1
    return None


def motion_segments(
    bounds: MotionBounds, *, fs_hz: float, min_gap_s: float = 0.3, min_duration_s: float = 0.2
) -> list[tuple[int, int]]:
    """Every stretch of motion (first and last moving sample, inclusive) by the same threshold rule.

    Stretches separated by less than ``min_gap_s`` of rest merge; stretches shorter than ``min_duration_s`` are
    dropped.
    """
    n = bounds.window_n
    above = np.nan_to_num(bounds.energy, nan=-np.inf) > bounds.threshold
    above[: bounds.rest_stop_index] = False
    edges = np.diff(np.concatenate([[0], above.astype(int), [0]]))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1) - 1 - (n - 1)  # last moving sample of each stretch
    segments: list[list[int]] = []
    gap_n = int(round(min_gap_s * fs_hz))
    for a, b in zip(starts, stops, strict=True):
        b = max(int(b), int(a))
        if segments and a - segments[-1][1] <= gap_n:
            segments[-1][1] = b
        else:
            segments.append([int(a), b])
    min_n = int(round(min_duration_s * fs_hz))
    return [(a, b) for a, b in segments if b - a + 1 >= min_n]


# ----------------------------------------------------------------------------------------------------------------
# Resampling
# ----------------------------------------------------------------------------------------------------------------


def regular_time_base(time_s, *, breaks_s=(), max_step_periods: float | None = 10.0) -> np.ndarray:
    """Sample times of a device that samples at a fixed rate, from the host's receive times.

    A recorder stamps each sample when it arrives, so the times carry the transport's latency jitter, and a
    report that holds several samples gives them the same or crowded stamps (``limbkit record`` makes them
    non-decreasing, not strictly increasing). The device itself samples on its own steady clock: the times here
    are the least-squares line ``t_k = a + k T`` through the receive times over the sample index ``k``, which
    keeps the mean latency and removes the jitter. Where samples were lost (``breaks_s``: the onsets of
    ``samples_missed`` or other gap events, or any step of more than ``max_step_periods`` periods in the receive
    times) the index restarts: every stretch gets its own offset ``a``, all share one period ``T``.

    Parameters
    ----------
    time_s : (N,) array_like
        Receive times (s), non-decreasing.
    breaks_s : sequence of float
        Times at which samples are known to be missing (the first sample at or after each starts a stretch).
    max_step_periods : float or None
        A step in the receive times longer than this many mean periods is taken as lost samples too. None when
        the breaks are known to be complete (a recorder that counts the device's sequence numbers, like
        ``limbkit record``): a long step is then a latency spike, after which the samples arrive in a burst,
        and the line runs through it.

    Returns
    -------
    numpy.ndarray
        (N,) strictly increasing times (s); ``time_s`` itself when it has fewer than 3 samples.

    Raises
    ------
    ValueError
        When ``time_s`` is not finite or decreases.
    """
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"time_s must be 1-D, got shape {t.shape}")
    if len(t) < 3:
        return t.copy()
    if not np.all(np.isfinite(t)):
        raise ValueError("time_s must be finite")
    steps = np.diff(t)
    if np.any(steps < 0):
        raise ValueError(f"time_s decreases at sample {int(np.argmax(steps < 0)) + 1}")
    nominal = (t[-1] - t[0]) / (len(t) - 1)
    starts = {0}
    if max_step_periods is not None:
        starts.update(int(i) + 1 for i in np.flatnonzero(steps > max_step_periods * nominal))
    starts.update(int(np.searchsorted(t, b)) for b in breaks_s if t[0] < b <= t[-1])
    bounds = sorted(i for i in starts if i < len(t)) + [len(t)]
    stretches = [(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b > a]
    # One period for all stretches (pooled within-stretch regression), one offset per stretch.
    sxy = sxx = 0.0
    for a, b in stretches:
        k = np.arange(b - a, dtype=float)
        k -= k.mean()
        sxy += float(k @ (t[a:b] - t[a:b].mean()))
        sxx += float(k @ k)
    if sxx == 0.0 or sxy <= 0.0:
        return t.copy()
    period = sxy / sxx
    out = np.empty_like(t)
    for a, b in stretches:
        k = np.arange(b - a, dtype=float)
        out[a:b] = t[a:b].mean() + (k - k.mean()) * period
    # A stretch fitted after a gap cannot start before the previous one ended.
    for a, _b in stretches[1:]:
        if out[a] <= out[a - 1]:
            out[a:] += out[a - 1] + period - out[a]
    return out


def common_time_base(time_a, time_b, fs_hz: float) -> np.ndarray:
    """A uniform time grid ``k / fs_hz`` covering the overlap of two time bases (same clock)."""
    fs_hz = _positive(fs_hz, "fs_hz")
    start = max(float(np.min(time_a)), float(np.min(time_b)))
    stop = min(float(np.max(time_a)), float(np.max(time_b)))
    if stop <= start:
        raise ValueError(f"the two time bases do not overlap ({start:.3f} s >= {stop:.3f} s)")
    first = int(np.ceil(start * fs_hz - 1e-9))
    last = int(np.floor(stop * fs_hz + 1e-9))
    return np.arange(first, last + 1) / fs_hz


def resample(time_s, values, new_time_s) -> np.ndarray:
    """Values at new times by linear interpolation per column; NaN outside the original time range.

    For orientations use :func:`resample_quaternions`.
    """
    time_s = np.asarray(time_s, dtype=float)
    values = np.asarray(values, dtype=float)
    new_time_s = np.asarray(new_time_s, dtype=float)
    if values.shape[0] != time_s.shape[0]:
        raise ValueError(f"{values.shape[0]} values but {time_s.shape[0]} times")
    if len(time_s) > 1 and np.any(np.diff(time_s) <= 0):
        raise ValueError("time_s must increase strictly")
    flat = values.reshape(len(time_s), -1)
    out = np.column_stack(
        [np.interp(new_time_s, time_s, flat[:, j], left=np.nan, right=np.nan) for j in range(flat.shape[1])]
    )
    return out.reshape((len(new_time_s),) + values.shape[1:])


def resample_quaternions(time_s, q, new_time_s) -> np.ndarray:
    """Orientations at new times by spherical linear interpolation (scalar-first); NaN outside the range."""
    from scipy.spatial.transform import Slerp

    time_s = np.asarray(time_s, dtype=float)
    new_time_s = np.asarray(new_time_s, dtype=float)
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4 or len(q) != len(time_s):
        raise ValueError(f"q must be (N, 4) with N = {len(time_s)} times, got {q.shape}")
    inside = (new_time_s >= time_s[0]) & (new_time_s <= time_s[-1])
    out = np.full((len(new_time_s), 4), np.nan)
    if inside.any():
        slerp = Slerp(time_s, frames.as_rotation(q))
        out[inside] = frames.quat_from_rotation(slerp(new_time_s[inside]))
    return out


# ----------------------------------------------------------------------------------------------------------------
# Cross-correlation and synchronisation
# ----------------------------------------------------------------------------------------------------------------


def cross_correlation_lag(a, b, fs_hz: float, *, max_lag_s: float) -> tuple[float, float]:
    """The lag that best aligns ``b`` with ``a``: ``b(t + lag) ~ a(t)``, with sub-sample resolution.

    Pearson correlation of ``a[i]`` and ``b[i + k]`` over their overlap for every ``|k| <= max_lag_s * fs_hz``
    (NaN samples excluded), the peak refined by a parabola through it and its neighbours.

    Returns
    -------
    (lag_s, peak_correlation)
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.shape != b.shape or a.ndim != 1:
        raise ValueError(f"a and b must be 1-D series of equal length, got {a.shape} and {b.shape}")
    fs_hz = _positive(fs_hz, "fs_hz")
    k_max = int(np.ceil(_positive(max_lag_s, "max_lag_s") * fs_hz))
    if k_max >= len(a) - 2:
        raise ValueError(f"max_lag_s = {max_lag_s} s is as long as the series ({len(a)} samples)")
    lags = np.arange(-k_max, k_max + 1)
    r = np.full(len(lags), np.nan)
    for j, k in enumerate(lags):
        x = a[max(0, -k) : len(a) - max(0, k)]
        y = b[max(0, k) : len(b) - max(0, -k)]
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() > 2 and np.std(x[ok]) > 0 and np.std(y[ok]) > 0:
            r[j] = np.corrcoef(x[ok], y[ok])[0, 1]
    if not np.any(np.isfinite(r)):
        raise ValueError("the series do not overlap or do not vary: no correlation can be computed")
    best = int(np.nanargmax(r))
    shift = 0.0
    if 0 < best < len(r) - 1 and np.isfinite(r[best - 1]) and np.isfinite(r[best + 1]):
        curvature = r[best - 1] - 2.0 * r[best] + r[best + 1]
        if curvature < 0:
            shift = 0.5 * (r[best - 1] - r[best + 1]) / curvature
    return float((lags[best] + shift) / fs_hz), float(r[best])


@dataclass(frozen=True)
class SyncResult:
    """Alignment of system B's clock to system A's: ``t_A = t_B + offset_s``.

    Attributes
    ----------
    offset_s : float
        The final offset (onsets, then cross-correlation).
    onset_offset_s : float
        The offset from the motion onsets alone (``onset_A - onset_B``).
    refinement_s : float
        The residual offset the cross-correlation found after the onset alignment (``offset_s -
        onset_offset_s``): the difference of the two systems' detection lags.
    residual_s : float
        The lag the cross-correlation still finds after the final offset is applied: a check, close to zero.
    peak_correlation : float
        Pearson correlation of the two gyro norms at the final offset.
    fs_hz : float
        Rate of the common time base the norms were compared on.
    bounds_a, bounds_b : MotionBounds
        Onset detection of each system.
    """

    offset_s: float
    onset_offset_s: float
    refinement_s: float
    residual_s: float
    peak_correlation: float
    fs_hz: float
    bounds_a: MotionBounds
    bounds_b: MotionBounds


def _norm_on(time_s, gyr, bias, grid) -> np.ndarray:
    return gyro_norm(resample(time_s, gyr, grid), bias)


def synchronise(
    time_a,
    gyr_a,
    time_b,
    gyr_b,
    *,
    fs_a_hz: float,
    fs_b_hz: float,
    fs_hz: float | None = None,
    rest_s: float = 1.0,
    window_s: float = 0.1,
    k_sd: float = 5.0,
    max_lag_s: float = 0.5,
    margin_s: float = 0.5,
) -> SyncResult:
    """Align two systems that recorded the same motion (ideally sensors on the same segment).

    1. Motion onset of each system (:func:`motion_bounds`); the onsets give a first offset.
    2. Both rate series are resampled (linear interpolation) onto one uniform time base on A's clock at ``fs_hz``
       (default: the higher of the two rates), B shifted by the first offset; the norms of the bias-removed rates
       are cross-correlated over the motion (onset to offset, plus ``margin_s``), lags within ``max_lag_s``.
    3. The lag found corrects the offset; the correlation is repeated at the corrected offset and its lag is
       reported as ``residual_s``.

    Parameters
    ----------
    time_a, gyr_a, time_b, gyr_b : array_like
        Each system's time base (s, its own clock) and (N, 3) rates (rad/s, calibrated or at least offset-free
        scale: the norms are compared after each series' rest-phase mean is removed).
    fs_a_hz, fs_b_hz : float
        Nominal rates of the two systems.
    """
    time_a = _times(time_a, len(_gyr(gyr_a, "gyr_a")), fs_a_hz)
    time_b = _times(time_b, len(_gyr(gyr_b, "gyr_b")), fs_b_hz)
    gyr_a, gyr_b = _gyr(gyr_a, "gyr_a"), _gyr(gyr_b, "gyr_b")
    bounds_a = motion_bounds(gyr_a, fs_a_hz, time_s=time_a, rest_s=rest_s, window_s=window_s, k_sd=k_sd)
    bounds_b = motion_bounds(gyr_b, fs_b_hz, time_s=time_b, rest_s=rest_s, window_s=window_s, k_sd=k_sd)
    coarse = bounds_a.onset_s - bounds_b.onset_s
    fs = float(fs_hz) if fs_hz is not None else max(float(fs_a_hz), float(fs_b_hz))
    grid = common_time_base(time_a, time_b + coarse, fs)
    end_a = bounds_a.offset_s if bounds_a.offset_s is not None else time_a[-1]
    end_b = (bounds_b.offset_s if bounds_b.offset_s is not None else time_b[-1]) + coarse
    window = (grid >= min(bounds_a.onset_s, bounds_b.onset_s + coarse) - margin_s) & (
        grid <= max(end_a, end_b) + margin_s
    )
    grid = grid[window]
    norm_a = _norm_on(time_a, gyr_a, bounds_a.bias, grid)

    def lag_at(offset: float) -> tuple[float, float]:
        norm_b = _norm_on(time_b + offset, gyr_b, bounds_b.bias, grid)
        return cross_correlation_lag(norm_a, norm_b, fs, max_lag_s=max_lag_s)

    lag, _ = lag_at(coarse)
    offset = coarse - lag
    residual, peak = lag_at(offset)
    return SyncResult(offset, coarse, offset - coarse, residual, peak, fs, bounds_a, bounds_b)
