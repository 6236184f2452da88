"""Clinical tasks: transfers of a wrist trajectory, repetitions of a joint angle, baseline wander.

Wrist trajectories (nine-hole peg test, bean bag test; Bai et al. 2020, Sec. IV.D)
    :func:`segment_transfers` splits a wrist trajectory ``(N, 3)`` m into *transfers*, the movements between
    pauses: the wrist speed (optionally low-passed position, central differences) is thresholded, each
    supra-threshold run is widened to the speed minima on either side (so a movement's time includes its slow
    start and end; the first and last moving samples are the neighbours of those minima), and runs closer than
    ``min_pause_s`` are merged. For each transfer it reports the start and end points (median position over the
    adjoining pauses, robust to sensor noise), the displacement and straight-line distance between them, the path
    length, movement time, peak speed, and smoothness (SPARC and log dimensionless jerk,
    :mod:`limbkit.smoothness`); :func:`transfer_speed_peaks` counts a transfer's submovements.
    :func:`successive_distances` gives the distances between successive placement
    points (pegs), :func:`baseline_wander` the drift of one coordinate (e.g. wrist height)
    over the rest phases.

Joint-angle repetitions (range of motion; the WISE recordings)
    :func:`segment_repetitions` finds the repetitions of a joint angle as its prominent peaks (scipy's
    prominence, the same definition as MATLAB's ``findpeaks``), each bounded by the lowest sample between it
    and its neighbouring peaks; :func:`peaks_per_repetition` reads another system's peak inside each of those
    windows, so two systems are compared repetition by repetition, by time, not by rank.
    :func:`wise_repetition_peaks` is the complete WISE protocol (the published analysis of the WISE authors,
    ``dataanalysis_individual.m`` of rashwinr/WISE, re-stated, not copied): the samples up to and including the
    first one whose time rounds to 12 s discarded (:func:`wise_start_index`), out-of-range samples dropped, a
    3-sample centred moving average, the IMU shoulder-rotation angle re-zeroed where the Kinect reads near neutral,
    then the peak criteria of that analysis.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, filtfilt, find_peaks

from limbkit import smoothness

# ---------------------------------------------------------------------------------------------------------------
# Smoothing and checks of a series.
# ---------------------------------------------------------------------------------------------------------------


def moving_average(values, span: int) -> np.ndarray:
    """Centred moving average whose window shrinks symmetrically at the ends.

    Sample ``i`` is the mean of ``values[i - h : i + h + 1]`` with ``h = min(span // 2, i, N - 1 - i)``, so the
    first and last samples are kept and no value is invented beyond the series (this is what MATLAB's
    ``smooth(y, span)`` does; an even span is reduced by one to stay centred).

    Parameters
    ----------
    values : (N,) array_like
        Finite samples.
    span : int
        Window length in samples, >= 1.
    """
    x = np.asarray(values, dtype=float)
    if x.ndim != 1:
        raise ValueError(f"values must be 1-D, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"values hold a non-finite sample at index {int(np.flatnonzero(~np.isfinite(x))[0])}")
    span = int(span)
    if span < 1:
        raise ValueError(f"span must be >= 1, got {span}")
    half = (span - 1) // 2 if span % 2 == 0 else span // 2
    n = len(x)
    if n == 0 or half == 0:
        return x.copy()
    cumulative = np.concatenate(([0.0], np.cumsum(x)))
    index = np.arange(n)
    h = np.minimum(half, np.minimum(index, n - 1 - index))
    return (cumulative[index + h + 1] - cumulative[index - h]) / (2 * h + 1)


def _finite_1d(values, name: str) -> np.ndarray:
    x = np.asarray(values, dtype=float)
    if x.ndim != 1 or len(x) < 3:
        raise ValueError(f"{name} must be a 1-D series of at least 3 samples, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(
            f"{name} holds a non-finite sample at index {int(np.flatnonzero(~np.isfinite(x))[0])}; "
            "drop missing samples first"
        )
    return x


# ---------------------------------------------------------------------------------------------------------------
# Repetitions of a joint angle.
# ---------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Repetitions:
    """Repetitions of a joint angle: one prominent peak each, bounded by the troughs around it.

    Attributes
    ----------
    start_index, peak_index, end_index : (R,) ndarray of int
        Sample indices: the lowest sample between the previous peak (or the series start) and this peak, the
        peak, and the lowest sample between this peak and the next (or the series end).
    peak_deg, start_deg, end_deg : (R,) ndarray
        The angle at those samples.
    """

    start_index: np.ndarray
    peak_index: np.ndarray
    end_index: np.ndarray
    peak_deg: np.ndarray
    start_deg: np.ndarray
    end_deg: np.ndarray

    def __len__(self) -> int:
        return len(self.peak_index)

    @property
    def arc_deg(self) -> np.ndarray:
        """Range of motion of each repetition: peak minus the lower of its two troughs."""
        return self.peak_deg - np.minimum(self.start_deg, self.end_deg)


def segment_repetitions(
    angle_deg, *, min_peak_deg: float, min_prominence_deg: float, max_repetitions: int | None = None
) -> Repetitions:
    """Segment a joint-angle series into repetitions, one per prominent peak.

    Parameters
    ----------
    angle_deg : (N,) array_like
        The angle, finite (drop missing samples first).
    min_peak_deg : float
        A peak must reach at least this angle.
    min_prominence_deg : float
        and rise at least this much above the higher of the two lowest points separating it from higher
        peaks (topographic prominence), so that a wobble at the top of a movement is not a repetition.
    max_repetitions : int, optional
        Keep only the first ones.

    Returns
    -------
    Repetitions
    """
    x = _finite_1d(angle_deg, "angle_deg")
    peaks, _ = find_peaks(x, height=min_peak_deg, prominence=min_prominence_deg)
    if max_repetitions is not None:
        peaks = peaks[: int(max_repetitions)]
    starts, ends = [], []
    for j, peak in enumerate(peaks):
        left = peaks[j - 1] if j > 0 else 0
        right = peaks[j + 1] if j + 1 < len(peaks) else len(x) - 1
        starts.append(left + int(np.argmin(x[left : peak + 1])))
        ends.append(peak + int(np.argmin(x[peak : right + 1])))
    start = np.asarray(starts, dtype=int)
    end = np.asarray(ends, dtype=int)
    peaks = np.asarray(peaks, dtype=int)
    return Repetitions(
        start_index=start, peak_index=peaks, end_index=end, peak_deg=x[peaks], start_deg=x[start], end_deg=x[end]
    )


def peaks_per_repetition(angle_deg, repetitions: Repetitions) -> np.ndarray:
    """The maximum of another series inside each repetition's window ``[start, end]``.

    Parameters
    ----------
    angle_deg : (N,) array_like
        A second system's angle on the same samples as the series that was segmented.
    repetitions : Repetitions
        From :func:`segment_repetitions` of the reference series.

    Returns
    -------
    (R,) ndarray
    """
    x = np.asarray(angle_deg, dtype=float)
    if len(repetitions) and repetitions.end_index.max() >= len(x):
        raise ValueError(
            f"angle_deg has {len(x)} samples but the repetitions reach sample "
            f"{int(repetitions.end_index.max())}; segment the same samples"
        )
    return np.array([np.max(x[s : e + 1]) for s, e in zip(repetitions.start_index, repetitions.end_index, strict=True)])


def find_troughs(angle_deg, *, max_trough_deg: float, min_prominence_deg: float) -> np.ndarray:
    """Indices of the prominent troughs (local minima at or below ``max_trough_deg``) of a series."""
    x = _finite_1d(angle_deg, "angle_deg")
    troughs, _ = find_peaks(-x, height=-max_trough_deg, prominence=min_prominence_deg)
    return troughs.astype(int)


# ---------------------------------------------------------------------------------------------------------------
# The WISE protocol.
# ---------------------------------------------------------------------------------------------------------------

WISE_PEAK_CRITERIA: dict[str, tuple[float, float]] = {
    "shoulder_flexion": (80.0, 50.0),
    "shoulder_abduction": (80.0, 50.0),
    "elbow_flexion": (80.0, 50.0),
    "shoulder_rotation": (20.0, 20.0),
}
"""Joint -> (minimum peak, minimum prominence), deg, as in the WISE authors' analysis."""

WISE_SKIP_S = 12.0
"""The WISE analysis drops the start of each 65 s trial (rest and settling before the exercise) up to and including
its first sample whose time *rounds* to 12 s; see :func:`wise_start_index`."""


def wise_start_index(time_s) -> int:
    """Index of the first sample the WISE analysis keeps: the one after the first whose time rounds to 12 s.

    The WISE authors' analysis drops the samples of a trial up to and including the first one whose time, rounded
    to the nearest second (MATLAB ``round``: halves away from zero), equals :data:`WISE_SKIP_S` (12 s), and keeps
    the rest. At the files' 3.6 Hz the dropped sample lies between 11.5 and 12.5 s, so the first sample kept is
    one to three tenths of a second before or after 12 s: a trial does not start at a fixed 12.0 s. The rule is by
    position, not a time mask: a later sample with an earlier time stamp is kept. (Checked on the data: the IMU
    shoulder-rotation angle is re-zeroed over the samples kept, so the first sample kept shifts every tabulated
    rotation peak; this rule reproduces the re-zeroing behind all 18 rotation tables of the nine ``_true`` files,
    while "from 12.0 s on" and "from the sample that rounds to 12 s on" each miss some by up to 0.23 deg.)

    Where no sample rounds to 12 s (a gap in the recording around 12 s), the trial is kept from the first sample
    at or after 11.5 s (the first that rounds to more than 12 s); where every sample is before 11.5 s, the result is
    ``len(time_s)`` (nothing is kept).

    Parameters
    ----------
    time_s : (N,) array_like
        The trial's time stamps, s, as recorded.

    Returns
    -------
    int
    """
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"time_s must be 1-D, got shape {t.shape}")
    rounded = np.where(t >= 0, np.floor(t + 0.5), np.ceil(t - 0.5))  # MATLAB round: halves away from zero
    hits = np.flatnonzero(rounded == WISE_SKIP_S)
    if len(hits):
        return int(hits[0]) + 1
    later = np.flatnonzero(t >= WISE_SKIP_S - 0.5)
    return int(later[0]) if len(later) else len(t)


WISE_SMOOTH_SAMPLES = 3
"""Moving-average span of the WISE analysis: about one second at the files' 3.6 Hz."""

WISE_ELBOW_VALID_BELOW_DEG = 200.0
"""Elbow angles at or above this are invalid (IMU angle wrap-around); the WISE analysis drops them."""

WISE_ROTATION_NEUTRAL_DEG = 15.0
"""The IMU shoulder-rotation angle is re-zeroed on the samples where the Kinect angle is within this of 0."""


@dataclass(frozen=True)
class WiseRepetitions:
    """Per-repetition peaks of one WISE trial, both systems, segmented on the Kinect angle.

    Attributes
    ----------
    time_s : (N,) ndarray
        Times of the samples analysed (after the first sample that rounds to 12 s, invalid samples removed).
    kinect_deg, imu_deg : (N,) ndarray
        The smoothed angles that were segmented (IMU re-zeroed for shoulder rotation).
    repetitions : Repetitions
        Of the Kinect angle.
    kinect_peak_deg, imu_peak_deg : (R,) ndarray
        Each system's peak inside each repetition.
    imu_offset_deg : float
        The offset subtracted from the IMU angle (0 except for shoulder rotation).
    dropped_samples : int
        Samples after the skip that were missing or out of range in either system.
    """

    time_s: np.ndarray
    kinect_deg: np.ndarray
    imu_deg: np.ndarray
    repetitions: Repetitions
    kinect_peak_deg: np.ndarray
    imu_peak_deg: np.ndarray
    imu_offset_deg: float
    dropped_samples: int


def wise_repetition_peaks(time_s, kinect_deg, imu_deg, *, joint: str) -> WiseRepetitions:
    """Find the repetitions of a WISE trial and each system's peak in each (the WISE authors' protocol).

    Steps: drop the samples up to and including the first one whose time rounds to 12 s (:func:`wise_start_index`,
    the authors' rule); drop samples where either angle is missing (NaN)
    or, for the elbow, at or above 200 deg; for shoulder rotation subtract from the IMU angle its mean over the
    samples where the Kinect angle is within 15 deg of neutral (the two systems' rotation angles have different
    zeros); smooth both with a 3-sample moving average (:func:`moving_average`); segment the Kinect angle with
    the criteria of :data:`WISE_PEAK_CRITERIA`; read the IMU peak inside each Kinect repetition.

    Parameters
    ----------
    time_s, kinect_deg, imu_deg : (N,) array_like
        One trial's time and the two systems' angle of the exercised joint (from
        :func:`limbkit.datasets.load_wise_trial`, columns ``kinect_<stem>`` and ``imu_<stem>``).
    joint : str
        ``"shoulder_flexion"``, ``"shoulder_abduction"``, ``"elbow_flexion"`` or ``"shoulder_rotation"``
        (the stem without its side).

    Returns
    -------
    WiseRepetitions
    """
    if joint not in WISE_PEAK_CRITERIA:
        raise ValueError(f"unknown joint {joint!r}; known: {', '.join(WISE_PEAK_CRITERIA)}")
    t = np.asarray(time_s, dtype=float)
    k = np.asarray(kinect_deg, dtype=float)
    i = np.asarray(imu_deg, dtype=float)
    if not (t.ndim == k.ndim == i.ndim == 1 and len(t) == len(k) == len(i)):
        raise ValueError(
            f"time_s, kinect_deg and imu_deg must be 1-D and equally long, got {t.shape}, {k.shape}, {i.shape}"
        )
    after_skip = np.arange(len(t)) >= wise_start_index(t)
    valid = after_skip & np.isfinite(k) & np.isfinite(i)
    if joint == "elbow_flexion":
        valid &= (k < WISE_ELBOW_VALID_BELOW_DEG) & (i < WISE_ELBOW_VALID_BELOW_DEG)
    t, k, i = t[valid], k[valid], i[valid]
    if len(t) < 3:
        last = f"{t[-1]:g} s" if len(t) else "no sample"
        raise ValueError(
            f"fewer than 3 valid samples after the first sample that rounds to {WISE_SKIP_S:g} s "
            f"({int(np.count_nonzero(valid))} valid; the trial ends at {last})"
        )
    offset = 0.0
    if joint == "shoulder_rotation":
        neutral = np.abs(k) < WISE_ROTATION_NEUTRAL_DEG
        if not neutral.any():
            raise ValueError(
                f"no sample with the Kinect rotation within {WISE_ROTATION_NEUTRAL_DEG:g} deg of 0; "
                "cannot re-zero the IMU angle"
            )
        offset = float(np.mean(i[neutral]))
        i = i - offset
    k = moving_average(k, WISE_SMOOTH_SAMPLES)
    i = moving_average(i, WISE_SMOOTH_SAMPLES)
    min_peak, min_prominence = WISE_PEAK_CRITERIA[joint]
    repetitions = segment_repetitions(k, min_peak_deg=min_peak, min_prominence_deg=min_prominence)
    return WiseRepetitions(
        time_s=t,
        kinect_deg=k,
        imu_deg=i,
        repetitions=repetitions,
        kinect_peak_deg=repetitions.peak_deg.copy(),
        imu_peak_deg=peaks_per_repetition(i, repetitions),
        imu_offset_deg=offset,
        dropped_samples=int(np.count_nonzero(after_skip & ~valid)),
    )


def wise_trial_peaks(samples, kinect_column: str, imu_column: str, joint: str) -> WiseRepetitions:
    """:func:`wise_repetition_peaks` of two columns of a WISE trial's samples (a DataFrame indexed by time in s, as
    :func:`limbkit.datasets.load_wise_trial` returns it).
    """
    return wise_repetition_peaks(
        samples.index.to_numpy(), samples[kinect_column].to_numpy(), samples[imu_column].to_numpy(), joint=joint
    )


# ---------------------------------------------------------------------------------------------------------------
# Transfers of a wrist trajectory.
# ---------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Transfers:
    """Transfers (movements between pauses) of a wrist trajectory.

    Attributes
    ----------
    start_index, end_index : (K,) ndarray of int
        First and last sample of each transfer.
    start_s, end_s, movement_time_s : (K,) ndarray
        Their times (``index / fs_hz``) and the movement time ``end_s - start_s``.
    start_point_m, end_point_m : (K, 3) ndarray
        Rest positions before and after: the median position over the adjoining pause (at most
        ``rest_window_s``), or the boundary sample where there is no pause.
    displacement_m : (K, 3) ndarray
        ``end_point_m - start_point_m``.
    distance_m : (K,) ndarray
        Straight-line distance between start and end points.
    path_length_m : (K,) ndarray
        Length of the path travelled within the transfer.
    peak_speed_m_s : (K,) ndarray
        Largest speed within the transfer.
    sparc, log_dimensionless_jerk : (K,) ndarray
        Smoothness of each transfer's speed / velocity profile; NaN where a transfer is too short to measure.
    speed_m_s : (N,) ndarray
        The speed the segmentation used.
    threshold_m_s : float
        The speed threshold used.
    pause_start_index, pause_end_index : (P,) ndarray of int
        The pauses (rest phases): the samples before the first transfer, between transfers and after the last
        one, where not empty.
    fs_hz : float
        Sampling rate.
    """

    start_index: np.ndarray
    end_index: np.ndarray
    start_s: np.ndarray
    end_s: np.ndarray
    movement_time_s: np.ndarray
    start_point_m: np.ndarray
    end_point_m: np.ndarray
    displacement_m: np.ndarray
    distance_m: np.ndarray
    path_length_m: np.ndarray
    peak_speed_m_s: np.ndarray
    sparc: np.ndarray
    log_dimensionless_jerk: np.ndarray
    speed_m_s: np.ndarray
    threshold_m_s: float
    pause_start_index: np.ndarray
    pause_end_index: np.ndarray
    fs_hz: float

    def __len__(self) -> int:
        return len(self.start_index)


def _lowpass(position: np.ndarray, fs_hz: float, cutoff_hz: float | None) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth low-pass of each column (none when ``cutoff_hz`` is None)."""
    if cutoff_hz is None:
        return position
    if not 0 < cutoff_hz < fs_hz / 2:
        raise ValueError(f"lowpass_hz must be between 0 and the Nyquist frequency {fs_hz / 2:g} Hz, got {cutoff_hz}")
    b, a = butter(2, cutoff_hz / (fs_hz / 2))
    if len(position) <= 3 * max(len(a), len(b)):
        raise ValueError(f"trajectory too short ({len(position)} samples) to low-pass; give lowpass_hz=None")
    return filtfilt(b, a, position, axis=0)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Inclusive (start, end) index pairs of the True runs of a boolean array."""
    padded = np.concatenate(([False], mask, [False]))
    edges = np.flatnonzero(np.diff(padded.astype(int)))
    return [(int(s), int(e) - 1) for s, e in zip(edges[::2], edges[1::2], strict=True)]


def segment_transfers(
    position_m,
    fs_hz: float,
    *,
    lowpass_hz: float | None = 5.0,
    speed_threshold_m_s: float | None = None,
    threshold_fraction: float = 0.1,
    min_pause_s: float = 0.2,
    min_transfer_s: float = 0.2,
    rest_window_s: float = 0.5,
) -> Transfers:
    """Split a wrist trajectory into transfers between pauses (peg or bag transfers).

    Parameters
    ----------
    position_m : (N, 3) array_like
        Wrist positions (e.g. in the trunk frame), evenly sampled, finite.
    fs_hz : float
        Sampling rate.
    lowpass_hz : float or None
        Cut-off of the zero-phase low-pass applied to the positions before differentiating (sensor noise is
        amplified by differentiation); None for noise-free data.
    speed_threshold_m_s : float, optional
        Speed above which the wrist is moving. Default: ``threshold_fraction`` times the 99th percentile of
        the speed (a robust peak), so the rule scales with the task.
    threshold_fraction : float
        See ``speed_threshold_m_s``.
    min_pause_s : float
        Transfers separated by a shorter pause are one transfer.
    min_transfer_s : float
        Supra-threshold runs shorter than this are noise, not transfers.
    rest_window_s : float
        At most this much of each adjoining pause is averaged (median) for the start and end points.

    Returns
    -------
    Transfers
    """
    position = np.asarray(position_m, dtype=float)
    if position.ndim != 2 or position.shape[1] != 3 or len(position) < 5:
        raise ValueError(f"position_m must be (N, 3) with N >= 5, got shape {position.shape}")
    if not np.all(np.isfinite(position)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(position), axis=1))[0])
        raise ValueError(f"position_m holds a non-finite value at sample {bad}")
    fs_hz = float(fs_hz)
    if not fs_hz > 0:
        raise ValueError(f"fs_hz must be positive, got {fs_hz}")
    filtered = _lowpass(position, fs_hz, lowpass_hz)
    velocity = np.gradient(filtered, 1.0 / fs_hz, axis=0)
    speed = np.linalg.norm(velocity, axis=1)
    if speed_threshold_m_s is None:
        if not 0 < threshold_fraction < 1:
            raise ValueError(f"threshold_fraction must be in (0, 1), got {threshold_fraction}")
        threshold = float(threshold_fraction * np.percentile(speed, 99))
    else:
        threshold = float(speed_threshold_m_s)
    if not threshold > 0:
        raise ValueError("the trajectory does not move (speed threshold 0); nothing to segment")

    # A pause is the speed below the threshold for min_pause_s or longer: runs with a shorter gap between them are
    # one transfer. The gap is measured before the runs are widened: widening a noisy estimate to its speed minima
    # can eat most of a real pause (a PS Move's 0.39 s pause between two peg transfers shrank below 0.2 s and
    # merged them).
    merged: list[list[int]] = []
    for start, end in _runs(speed > threshold):
        if merged and (start - merged[-1][1] - 1) / fs_hz < min_pause_s:
            merged[-1][1] = max(merged[-1][1], end)
        else:
            merged.append([start, end])
    # Widen each transfer to the speed minima either side (a movement starts where the speed starts rising), never
    # into its neighbour. A fall must exceed rounding noise (a rest position computed as 1 - 1e-16 is still rest).
    tiny = 1e-9 * float(speed.max())
    for k, (start, end) in enumerate(merged):
        floor = merged[k - 1][1] + 1 if k else 0
        ceiling = merged[k + 1][0] - 1 if k + 1 < len(merged) else len(speed) - 1
        while start > floor and speed[start - 1] < speed[start] - tiny:
            start -= 1
        while end < ceiling and speed[end + 1] < speed[end] - tiny:
            end += 1
        # The central difference at a speed minimum spans the samples either side of it, so the position at
        # the minimum's neighbour towards the run is still the rest position: the movement begins (ends) there.
        if start > 0 and start + 1 < end:
            start += 1
        if end < len(speed) - 1 and end - 1 > start:
            end -= 1
        merged[k] = [start, end]
    segments = [(s, e) for s, e in merged if (e - s) / fs_hz >= min_transfer_s]

    bounds = [-1] + [x for s, e in segments for x in (s, e)] + [len(position)]
    pauses = [(bounds[2 * j] + 1, bounds[2 * j + 1] - 1) for j in range(len(segments) + 1)]
    pauses_kept = [(s, e) for s, e in pauses if e >= s]
    rest = int(max(1, round(rest_window_s * fs_hz)))

    starts, ends, start_points, end_points, lengths, peaks, sparcs, ldljs = [], [], [], [], [], [], [], []
    for j, (s, e) in enumerate(segments):
        before_s, before_e = pauses[j]
        after_s, after_e = pauses[j + 1]
        if before_e >= before_s:
            start_points.append(np.median(position[max(before_s, before_e - rest + 1) : before_e + 1], axis=0))
        else:
            start_points.append(position[s])
        if after_e >= after_s:
            end_points.append(np.median(position[after_s : min(after_e, after_s + rest - 1) + 1], axis=0))
        else:
            end_points.append(position[e])
        starts.append(s)
        ends.append(e)
        lengths.append(float(np.sum(np.linalg.norm(np.diff(position[s : e + 1], axis=0), axis=1))))
        peaks.append(float(speed[s : e + 1].max()))
        try:
            sparcs.append(smoothness.sparc(speed[s : e + 1], fs_hz))
        except ValueError:
            sparcs.append(float("nan"))
        try:
            ldljs.append(smoothness.log_dimensionless_jerk(velocity[s : e + 1], fs_hz))
        except ValueError:
            ldljs.append(float("nan"))

    start_index = np.asarray(starts, dtype=int)
    end_index = np.asarray(ends, dtype=int)
    start_point = np.asarray(start_points, dtype=float).reshape(-1, 3)
    end_point = np.asarray(end_points, dtype=float).reshape(-1, 3)
    displacement = end_point - start_point
    return Transfers(
        start_index=start_index,
        end_index=end_index,
        start_s=start_index / fs_hz,
        end_s=end_index / fs_hz,
        movement_time_s=(end_index - start_index) / fs_hz,
        start_point_m=start_point,
        end_point_m=end_point,
        displacement_m=displacement,
        distance_m=np.linalg.norm(displacement, axis=1),
        path_length_m=np.asarray(lengths),
        peak_speed_m_s=np.asarray(peaks),
        sparc=np.asarray(sparcs),
        log_dimensionless_jerk=np.asarray(ldljs),
        speed_m_s=speed,
        threshold_m_s=threshold,
        pause_start_index=np.asarray([s for s, _ in pauses_kept], dtype=int),
        pause_end_index=np.asarray([e for _, e in pauses_kept], dtype=int),
        fs_hz=fs_hz,
    )


def transfer_speed_peaks(transfers: Transfers, index: int) -> int:
    """The number of speed peaks of transfer ``index``: the submovements a segmented, patient-like transfer is
    made of (peaks above 10 % of the transfer's peak speed with a prominence of 5 % of it).
    """
    speed = transfers.speed_m_s[transfers.start_index[index] : transfers.end_index[index] + 1]
    peaks, _ = find_peaks(speed, height=0.1 * speed.max(), prominence=0.05 * speed.max())
    return len(peaks)


def successive_distances(points_m) -> np.ndarray:
    """Distances between successive points (e.g. where successive pegs were placed), ``(K - 1,)`` m."""
    points = np.asarray(points_m, dtype=float)
    if points.ndim != 2 or len(points) < 2:
        raise ValueError(f"points_m must be (K, d) with K >= 2, got shape {points.shape}")
    return np.linalg.norm(np.diff(points, axis=0), axis=1)


@dataclass(frozen=True)
class BaselineWander:
    """Drift of one coordinate over the rest phases of a task.

    Attributes
    ----------
    time_s : (P,) ndarray
        Middle of each rest phase.
    level_m : (P,) ndarray
        Median of the coordinate over each rest phase.
    baseline_m : (N,) ndarray
        The rest levels linearly interpolated over the whole recording (constant before the first and after
        the last rest phase): an estimate of the wander to subtract.
    half_range_m : float
        Half the spread of the rest levels, ``(max - min) / 2``: the "+-" of a wander bound.
    max_deviation_m : float
        Largest deviation of a rest level from the first one.
    """

    time_s: np.ndarray
    level_m: np.ndarray
    baseline_m: np.ndarray
    half_range_m: float
    max_deviation_m: float


def baseline_wander(coordinate_m, fs_hz: float, pause_start_index, pause_end_index) -> BaselineWander:
    """Estimate the baseline wander of one position coordinate from its rest phases.

    In a task whose rest positions all lie at one height (the pegboard and the bowl of the nine-hole peg
    test on one table), the wrist height at rest should not change; what it does is drift of the estimate.

    Parameters
    ----------
    coordinate_m : (N,) array_like
        One coordinate of the trajectory (e.g. wrist z in the trunk frame), m.
    fs_hz : float
        Sampling rate.
    pause_start_index, pause_end_index : (P,) array_like of int
        The rest phases (inclusive), e.g. :attr:`Transfers.pause_start_index` / ``pause_end_index``.

    Returns
    -------
    BaselineWander
    """
    z = np.asarray(coordinate_m, dtype=float)
    if z.ndim != 1:
        raise ValueError(f"coordinate_m must be 1-D, got shape {z.shape}")
    starts = np.asarray(pause_start_index, dtype=int)
    ends = np.asarray(pause_end_index, dtype=int)
    if len(starts) != len(ends) or len(starts) == 0:
        raise ValueError("need at least one rest phase, with as many starts as ends")
    if np.any(ends < starts) or starts.min() < 0 or ends.max() >= len(z):
        raise ValueError(f"rest phases must be inclusive index ranges inside the {len(z)} samples")
    levels = np.array([np.median(z[s : e + 1]) for s, e in zip(starts, ends, strict=True)])
    times = (starts + ends) / 2.0 / float(fs_hz)
    baseline = np.interp(np.arange(len(z)) / float(fs_hz), times, levels)
    return BaselineWander(
        time_s=times,
        level_m=levels,
        baseline_m=baseline,
        half_range_m=float((levels.max() - levels.min()) / 2),
        max_deviation_m=float(np.max(np.abs(levels - levels[0]))),
    )
