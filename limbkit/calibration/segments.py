"""Static poses and turns of a calibration recording: automatic detection and explicit sample ranges.

A six-position calibration needs the six faces of the sensor, each axis once up and once down (labels
:data:`POSES`); a Ferraris-style or known-angle gyro calibration also needs one turn about each axis
(:data:`TURNS`). They are found from the moving standard deviation of the gyroscope and the accelerometer
(:func:`detect_static_segments`, :func:`six_position_segments`, :func:`turn_segments`) or given explicitly, as
imucal's ``*_list.json`` (:func:`ranges_from_section_list`) or as BIDS events (:func:`ranges_from_events`).

Sample ranges are half-open ``[start, stop)`` as Python slices (imucal's ``start``/``end`` are the same); messages
name the first and the last sample included.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from limbkit.calibration._common import (
    AXES,
    CalibrationError,
    as_vectors,
    check_fs,
    check_saturation,
    describe_range,
    nan_rows,
)

POSES = ("x_up", "x_down", "y_up", "y_down", "z_up", "z_down")
"""The six static faces: ``x_up`` means the sensor's +x axis points up (the accelerometer reads +g on x)."""

TURNS = ("x_rot", "y_rot", "z_rot")
"""One turn about each sensor axis (imucal's names), e.g. a 360 deg hand turn."""

#: imucal's section names -> limbkit labels (``p``: the positive axis up, ``a``: the axis down).
IMUCAL_SECTION_NAMES = {
    "x_p": "x_up",
    "x_a": "x_down",
    "y_p": "y_up",
    "y_a": "y_down",
    "z_p": "z_up",
    "z_a": "z_down",
    "x_rot": "x_rot",
    "y_rot": "y_rot",
    "z_rot": "z_rot",
}

_POSE_RE = re.compile(r"^(?:pose_)?([xyz])_(up|down|p|a|pos|neg)$")
_TURN_RE = re.compile(r"^(?:(?:pose_|turn_|rotation_|rot_)([xyz])(?:_rot)?|([xyz])_(?:rot|turn|rotation))$")


def label_from_name(name: str) -> str | None:
    """The limbkit label (:data:`POSES` / :data:`TURNS`) for a section or event name, None if it is neither.

    Accepted: ``x_up``/``x_down``, imucal's ``x_p``/``x_a``, BIDS trial types ``pose_x_up``, and for turns
    ``x_rot``, ``turn_x``, ``rotation_x``, ``pose_x_rot`` (case-insensitive).
    """
    text = str(name).strip().lower()
    pose = _POSE_RE.match(text)
    if pose:
        axis, direction = pose.groups()
        return f"{axis}_{'up' if direction in ('up', 'p', 'pos') else 'down'}"
    turn = _TURN_RE.match(text)
    if turn:
        return f"{turn.group(1) or turn.group(2)}_rot"
    return None


@dataclass(frozen=True, eq=False)
class Segment:
    """One part of a recording used by a calibration: a static pose or a turn.

    Attributes
    ----------
    start, stop : int
        Sample range ``[start, stop)``.
    label : str or None
        A pose of :data:`POSES`, a turn of :data:`TURNS`, or None for a static segment too tilted to name.
    mean_acc, mean_gyr : numpy.ndarray
        (3,) means over the valid samples, in the input units of each sensor.
    std_acc, std_gyr : numpy.ndarray
        (3,) sample standard deviations (input units).
    n_valid : int
        Samples that entered the means (fewer than ``stop - start`` when NaN samples were omitted).
    mean_mag : numpy.ndarray or None
        (3,) magnetometer mean when a magnetometer was given.
    warnings : tuple of str
        What weakened this segment (e.g. omitted NaN samples).
    """

    start: int
    stop: int
    label: str | None
    mean_acc: np.ndarray
    mean_gyr: np.ndarray
    std_acc: np.ndarray
    std_gyr: np.ndarray
    n_valid: int
    mean_mag: np.ndarray | None = None
    warnings: tuple[str, ...] = ()

    @property
    def n_samples(self) -> int:
        """Length of the range in samples."""
        return self.stop - self.start

    @property
    def slice(self) -> slice:
        """The range as a slice into the recording's arrays."""
        return slice(self.start, self.stop)

    def duration_s(self, fs_hz: float) -> float:
        """Length of the range in seconds."""
        return self.n_samples / float(fs_hz)

    @property
    def up_axis(self) -> int:
        """Index (0, 1, 2) of the axis closest to the vertical, by the mean specific force."""
        return int(np.argmax(np.abs(self.mean_acc)))

    @property
    def up_sign(self) -> int:
        """+1 when that axis points up (reads +g), -1 when it points down."""
        return 1 if self.mean_acc[self.up_axis] >= 0 else -1

    @property
    def nearest_pose(self) -> str:
        """The face of :data:`POSES` closest to this segment's attitude, however tilted."""
        return f"{AXES[self.up_axis]}_{'up' if self.up_sign > 0 else 'down'}"

    @property
    def tilt_deg(self) -> float:
        """Angle (deg) between the mean specific force and the nearest axis."""
        norm = float(np.linalg.norm(self.mean_acc))
        if norm == 0:
            return 90.0
        return math.degrees(math.acos(min(1.0, abs(float(self.mean_acc[self.up_axis])) / norm)))

    def describe(self) -> str:
        """``samples a-b`` plus the attitude, for messages."""
        return f"{describe_range(self.start, self.stop)} ({self.tilt_deg:.0f} deg from {self.nearest_pose})"


def summarise_segment(
    gyr,
    acc,
    start: int,
    stop: int,
    label: str | None = None,
    *,
    mag=None,
    nan_policy: str = "raise",
    acc_saturation=None,
    gyr_saturation=None,
) -> Segment:
    """Statistics of the sample range ``[start, stop)`` as a :class:`Segment`.

    Parameters
    ----------
    gyr, acc : array_like, shape (N, 3)
        The whole recording, input units.
    start, stop : int
        Sample range.
    label : str, optional
        What the range is (named in messages).
    mag : array_like, shape (N, 3), optional
        Magnetometer samples; their mean is kept too.
    nan_policy : {"raise", "omit"}
        NaN samples in the range raise a CalibrationError, or are left out with a warning kept in the segment.
    acc_saturation, gyr_saturation : float or (3,), optional
        Saturation limits in input units; a sample at or beyond one raises a CalibrationError.

    Returns
    -------
    Segment
    """
    gyr = as_vectors(gyr, "gyr")
    acc = as_vectors(acc, "acc")
    if len(gyr) != len(acc):
        raise CalibrationError(f"gyr has {len(gyr)} samples but acc has {len(acc)}; they must be simultaneous")
    start, stop = int(start), int(stop)
    name = f"{label or 'segment'} ({describe_range(start, stop)})"
    if not 0 <= start < stop <= len(acc):
        raise CalibrationError(
            f"{label or 'segment'}: sample range [{start}, {stop}) is empty or outside the "
            f"recording of {len(acc)} samples"
        )
    if nan_policy not in ("raise", "omit"):
        raise CalibrationError(f"nan_policy must be 'raise' or 'omit', got {nan_policy!r}")
    blocks = {"acc": acc[start:stop], "gyr": gyr[start:stop]}
    mag_block = None
    if mag is not None:
        mag = as_vectors(mag, "mag")
        if len(mag) != len(acc):
            raise CalibrationError(f"mag has {len(mag)} samples but acc has {len(acc)}; they must be simultaneous")
        mag_block = blocks["mag"] = mag[start:stop]
    keep = np.ones(stop - start, dtype=bool)
    warnings: list[str] = []
    for sensor, block in blocks.items():
        bad = nan_rows(block)
        if len(bad) == 0:
            continue
        text = f"{name}: {len(bad)} NaN sample(s) in {sensor}, the first at sample {start + int(bad[0])}"
        if nan_policy == "raise":
            raise CalibrationError(text + "; pass nan_policy='omit' to leave them out of the means")
        keep[bad] = False
        warnings.append(text + " (left out of the means)")
    n_valid = int(keep.sum())
    if n_valid < 2:
        raise CalibrationError(f"{name}: fewer than 2 valid samples")
    check_saturation(blocks["acc"][keep], acc_saturation, sensor="accelerometer", where=name)
    check_saturation(blocks["gyr"][keep], gyr_saturation, sensor="gyroscope", where=name)
    return Segment(
        start=start,
        stop=stop,
        label=label,
        mean_acc=blocks["acc"][keep].mean(axis=0),
        mean_gyr=blocks["gyr"][keep].mean(axis=0),
        std_acc=blocks["acc"][keep].std(axis=0, ddof=1),
        std_gyr=blocks["gyr"][keep].std(axis=0, ddof=1),
        n_valid=n_valid,
        mean_mag=None if mag_block is None else mag_block[keep].mean(axis=0),
        warnings=tuple(warnings),
    )


def segment_halves(segment: Segment, gyr, acc, *, mag=None, nan_policy: str = "raise") -> tuple[Segment, Segment]:
    """The first and the second half of a segment, each summarised anew (for out-of-sample checks)."""
    middle = segment.start + segment.n_samples // 2
    first = summarise_segment(gyr, acc, segment.start, middle, segment.label, mag=mag, nan_policy=nan_policy)
    second = summarise_segment(gyr, acc, middle, segment.stop, segment.label, mag=mag, nan_policy=nan_policy)
    return first, second


# -- explicit sample ranges ---------------------------------------------------------------------------------------


def ranges_from_section_list(source: Mapping | str | Path) -> dict[str, tuple[int, int]]:
    """Sample ranges from imucal's section list (``{"x_p": {"start": 540, "end": 1271}, ...}``).

    Parameters
    ----------
    source : dict, or path of a ``*_list.json`` file
        Section names as imucal writes them (``x_p``/``x_a``/... and ``x_rot``...) or limbkit labels; ``end``
        is exclusive, as in imucal.

    Returns
    -------
    dict
        ``label -> (start, stop)`` with limbkit labels (:data:`POSES`, :data:`TURNS`).
    """
    where = "section list"
    if isinstance(source, (str, Path)):
        path = Path(source)
        where = str(path)
        try:
            source = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise CalibrationError(f"{path}: section list file not found") from None
        except json.JSONDecodeError as exc:
            raise CalibrationError(
                f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})"
            ) from None
    if not isinstance(source, Mapping):
        raise CalibrationError(f"{where}: expected an object of sections, got {type(source).__name__}")
    ranges: dict[str, tuple[int, int]] = {}
    for name, entry in source.items():
        label = label_from_name(name)
        if label is None:
            raise CalibrationError(
                f"{where}: section '{name}' is not a pose or turn name "
                f"(expected one of {sorted(IMUCAL_SECTION_NAMES)} or {list(POSES + TURNS)})"
            )
        if not isinstance(entry, Mapping) or "start" not in entry or "end" not in entry:
            raise CalibrationError(f"{where}: section '{name}' needs fields 'start' and 'end'")
        try:
            start, stop = _as_index(entry["start"]), _as_index(entry["end"])
        except (TypeError, ValueError):
            raise CalibrationError(
                f"{where}: section '{name}': 'start' and 'end' must be sample numbers, got "
                f"{entry['start']!r} and {entry['end']!r}"
            ) from None
        if stop <= start:
            raise CalibrationError(f"{where}: section '{name}': 'end' ({stop}) must be after 'start' ({start})")
        if label in ranges:
            raise CalibrationError(f"{where}: section '{name}' repeats {label}")
        ranges[label] = (start, stop)
    return ranges


def _as_index(value) -> int:
    if isinstance(value, bool):
        raise TypeError("a boolean is not a sample number")
    number = float(value)
    if not number.is_integer() or number < 0:
        raise ValueError("not a sample number")
    return int(number)


def ranges_from_events(events, fs_hz: float, *, time=None) -> dict[str, tuple[int, int]]:
    """Sample ranges from BIDS events (``onset``, ``duration`` in s, ``trial_type`` such as ``pose_x_up``).

    Rows whose trial type is not a pose or turn name (:func:`label_from_name`) are ignored (a calibration
    recording may carry other events).

    Parameters
    ----------
    events : pandas.DataFrame
        A Recording's events.
    fs_hz : float
        Sampling frequency, used when ``time`` is not given (sample k at ``k / fs_hz``).
    time : array_like, shape (N,), optional
        The recording's sample times; ranges are then the samples with ``onset <= t < onset + duration``.

    Returns
    -------
    dict
        ``label -> (start, stop)``.
    """
    fs = check_fs(fs_hz)
    for column in ("onset", "duration", "trial_type"):
        if column not in events.columns:
            raise CalibrationError(f"events: column '{column}' is missing (have {list(events.columns)})")
    times = None if time is None else np.asarray(time, dtype=np.float64)
    ranges: dict[str, tuple[int, int]] = {}
    for row_number, (onset, duration, trial_type) in enumerate(
        zip(events["onset"], events["duration"], events["trial_type"], strict=False), start=1
    ):
        label = label_from_name(trial_type) if isinstance(trial_type, str) else None
        if label is None:
            continue
        where = f"events row {row_number} (trial_type '{trial_type}')"
        try:
            onset_s, duration_s = float(onset), float(duration)
        except (TypeError, ValueError):
            raise CalibrationError(f"{where}: onset and duration must be numbers") from None
        if not (math.isfinite(onset_s) and math.isfinite(duration_s) and duration_s > 0):
            raise CalibrationError(
                f"{where}: needs a finite onset and a positive duration, got onset={onset!r}, duration={duration!r}"
            )
        if times is None:
            start = int(round(onset_s * fs))
            stop = int(round((onset_s + duration_s) * fs))
        else:
            start = int(np.searchsorted(times, onset_s, side="left"))
            stop = int(np.searchsorted(times, onset_s + duration_s, side="left"))
        if stop <= start:
            raise CalibrationError(f"{where}: covers no sample")
        if label in ranges:
            raise CalibrationError(f"{where}: {label} appears twice in the events")
        ranges[label] = (start, stop)
    return ranges


# -- automatic detection ------------------------------------------------------------------------------------------


def moving_std(values, window_n: int) -> np.ndarray:
    """Norm over the axes of the per-axis standard deviation in a centred window of ``window_n`` samples.

    Returns
    -------
    numpy.ndarray, shape (N,)
        ``sqrt(var_x + var_y + var_z)`` of the window centred on each sample; ``inf`` where the window does not
        fit in the recording or holds a NaN sample (such samples are never static).
    """
    x = np.asarray(values, dtype=np.float64)
    n = int(window_n)
    out = np.full(len(x), np.inf)
    if n < 2 or len(x) < n:
        return out
    finite = np.all(np.isfinite(x), axis=1)
    # Centring first keeps the running sums small, so the variance does not drown in rounding.
    centre = np.nanmean(np.where(finite[:, None], x, np.nan), axis=0) if finite.any() else np.zeros(x.shape[1])
    clean = np.where(finite[:, None], x - centre, 0.0)
    zero = np.zeros((1, x.shape[1]))
    s1 = np.concatenate([zero, np.cumsum(clean, axis=0)])
    s2 = np.concatenate([zero, np.cumsum(clean * clean, axis=0)])
    bad = np.concatenate([[0], np.cumsum(~finite)])
    sum1 = s1[n:] - s1[:-n]
    sum2 = s2[n:] - s2[:-n]
    variance = np.maximum(sum2 / n - (sum1 / n) ** 2, 0.0).sum(axis=1)
    windowed = np.sqrt(variance)
    windowed[(bad[n:] - bad[:-n]) > 0] = np.inf
    first = (n - 1) // 2
    out[first : first + len(windowed)] = windowed
    return out


@dataclass(frozen=True)
class StaticMask:
    """Which samples are static, and the thresholds that decided it.

    Attributes
    ----------
    static : numpy.ndarray
        (N,) bool.
    gyr_threshold, acc_threshold : float
        Moving standard deviation (norm over the axes, input units) below which a window counts as static.
    window_n : int
        Window length in samples.
    """

    static: np.ndarray
    gyr_threshold: float
    acc_threshold: float
    window_n: int


def _threshold(moving: np.ndarray, values: np.ndarray, given, factor: float, percentile: float) -> float:
    if given is not None:
        return float(given)
    finite = moving[np.isfinite(moving)]
    if len(finite) == 0:
        return 0.0
    floor = float(np.percentile(finite, percentile))
    # Noise-free (synthetic) data has a floor of rounding size; keep the threshold above rounding.
    scale = float(np.sqrt(np.nanmean(values * values))) if np.isfinite(values).any() else 0.0
    return max(factor * floor, 1e-9 * scale)


def static_mask(
    gyr,
    acc,
    fs_hz: float,
    *,
    window_s: float = 0.5,
    gyr_threshold: float | None = None,
    acc_threshold: float | None = None,
    threshold_factor: float = 3.0,
    noise_percentile: float = 10.0,
) -> StaticMask:
    """Samples at rest: the gyro and the accelerometer moving standard deviations both below their thresholds.

    Parameters
    ----------
    gyr, acc : array_like, shape (N, 3)
        Input units (raw counts are fine: the thresholds are in the same units).
    fs_hz : float
        Sampling frequency.
    window_s : float
        Window of the moving standard deviation (s).
    gyr_threshold, acc_threshold : float, optional
        Thresholds on the norm of the per-axis moving standard deviations (input units). By default
        ``threshold_factor`` times the ``noise_percentile`` percentile of the moving standard deviation over
        the recording: the sensor's own noise floor, as long as at least that fraction of the recording is at
        rest (true of any calibration recording; pass explicit thresholds otherwise).
    """
    fs = check_fs(fs_hz)
    gyr = as_vectors(gyr, "gyr")
    acc = as_vectors(acc, "acc")
    if len(gyr) != len(acc):
        raise CalibrationError(f"gyr has {len(gyr)} samples but acc has {len(acc)}; they must be simultaneous")
    window_n = max(2, int(round(window_s * fs)))
    moving_gyr = moving_std(gyr, window_n)
    moving_acc = moving_std(acc, window_n)
    gyr_limit = _threshold(moving_gyr, gyr, gyr_threshold, threshold_factor, noise_percentile)
    acc_limit = _threshold(moving_acc, acc, acc_threshold, threshold_factor, noise_percentile)
    static = (moving_gyr <= gyr_limit) & (moving_acc <= acc_limit)
    return StaticMask(static=static, gyr_threshold=gyr_limit, acc_threshold=acc_limit, window_n=window_n)


def detect_static_segments(
    gyr,
    acc,
    fs_hz: float,
    *,
    window_s: float = 0.5,
    min_duration_s: float = 1.0,
    max_tilt_deg: float = 20.0,
    gyr_threshold: float | None = None,
    acc_threshold: float | None = None,
    threshold_factor: float = 3.0,
    noise_percentile: float = 10.0,
    mag=None,
) -> tuple[Segment, ...]:
    """Static segments of a recording, each labelled with the face that points up.

    A sample is static when the windows centred on it are quiet (:func:`static_mask`); runs of static samples
    of at least ``min_duration_s`` become segments. Because a window touching motion is not quiet, each segment
    stops about half a window short of the motion on either side. The label is the nearest face of
    :data:`POSES` when the mean specific force is within ``max_tilt_deg`` of an axis, else None (a tilted rest).

    Parameters
    ----------
    gyr, acc : array_like, shape (N, 3)
        Gyroscope and accelerometer, input units.
    fs_hz : float
        Sampling frequency (Hz).
    window_s, gyr_threshold, acc_threshold, threshold_factor, noise_percentile
        See :func:`static_mask`.
    min_duration_s : float
        Shortest static segment kept (s).
    max_tilt_deg : float
        Largest angle between the mean specific force and an axis for the segment to be labelled.
    mag : array_like, shape (N, 3), optional
        Magnetometer; its mean over each segment is kept.

    Returns
    -------
    tuple of Segment
        In time order. Samples with NaN are never static, so they split or shorten segments.
    """
    fs = check_fs(fs_hz)
    mask = static_mask(
        gyr,
        acc,
        fs,
        window_s=window_s,
        gyr_threshold=gyr_threshold,
        acc_threshold=acc_threshold,
        threshold_factor=threshold_factor,
        noise_percentile=noise_percentile,
    )
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.static.astype(np.int8), [0]])))
    min_n = max(2, int(math.ceil(min_duration_s * fs)))
    segments = []
    for start, stop in edges.reshape(-1, 2):
        if stop - start < min_n:
            continue
        segment = summarise_segment(gyr, acc, int(start), int(stop), mag=mag)
        label = segment.nearest_pose if segment.tilt_deg <= max_tilt_deg else None
        segments.append(replace(segment, label=label))
    return tuple(segments)


def six_position_segments(
    gyr,
    acc,
    fs_hz: float,
    *,
    ranges: Mapping[str, tuple[int, int]] | None = None,
    segments: Sequence[Segment] | None = None,
    max_tilt_deg: float = 20.0,
    acc_saturation=None,
    gyr_saturation=None,
    nan_policy: str = "raise",
    mag=None,
    **detect_options,
) -> dict[str, Segment]:
    """The six faces of a six-position calibration, one :class:`Segment` per label of :data:`POSES`.

    Parameters
    ----------
    gyr, acc : array_like, shape (N, 3)
        The calibration recording, input units.
    fs_hz : float
        Sampling frequency (Hz).
    ranges : dict, optional
        Explicit ``label -> (start, stop)`` (from :func:`ranges_from_section_list` or
        :func:`ranges_from_events`); each is checked against the data (the named axis must point up or down).
        Without it the faces are detected (:func:`detect_static_segments` with ``detect_options``), and the
        longest static segment of each face is used (a calibration session often rests on one face several
        times, e.g. before and after a turn).
    segments : sequence of Segment, optional
        Already detected static segments to choose from.
    max_tilt_deg : float
        Largest angle between the mean specific force and the named axis.
    acc_saturation, gyr_saturation : float or (3,), optional
        Saturation limits (input units); a pose reaching one raises a CalibrationError naming pose and axis.
    nan_policy : {"raise", "omit"}
        See :func:`summarise_segment`.
    mag : array_like, shape (N, 3), optional
        Magnetometer samples, whose pose means are kept.

    Returns
    -------
    dict
        ``label -> Segment`` in the order of :data:`POSES`.

    Raises
    ------
    CalibrationError
        When a face is missing or ambiguous (named, with the segments that came closest), when an explicit
        range does not show the face it is labelled with, on saturation, or on NaN samples.
    """
    fs = check_fs(fs_hz)
    checks = dict(acc_saturation=acc_saturation, gyr_saturation=gyr_saturation, nan_policy=nan_policy, mag=mag)
    if ranges is not None:
        missing = [pose for pose in POSES if pose not in ranges]
        if missing:
            raise CalibrationError(
                f"pose(s) {', '.join(missing)} missing from the given sample ranges (given: "
                f"{', '.join(ranges) or 'none'}); a six-position calibration needs all of {', '.join(POSES)}"
            )
        chosen = {}
        for pose in POSES:
            start, stop = ranges[pose]
            segment = summarise_segment(gyr, acc, start, stop, pose, **checks)
            if segment.nearest_pose != pose or segment.tilt_deg > max_tilt_deg:
                raise CalibrationError(
                    f"pose {pose} ({describe_range(start, stop)}): the data show {segment.nearest_pose} tilted "
                    f"{segment.tilt_deg:.0f} deg (mean acc {np.round(segment.mean_acc, 3).tolist()}); the range "
                    f"or its label is wrong"
                )
            chosen[pose] = segment
        return chosen

    found = (
        tuple(segments)
        if segments is not None
        else detect_static_segments(gyr, acc, fs, max_tilt_deg=max_tilt_deg, **detect_options)
    )
    by_pose: dict[str, list[Segment]] = {pose: [] for pose in POSES}
    for segment in found:
        if segment.label in by_pose and segment.tilt_deg <= max_tilt_deg:
            by_pose[segment.label].append(segment)
    missing = [pose for pose in POSES if not by_pose[pose]]
    if missing:
        labelled = [pose for pose in POSES if by_pose[pose]]
        parts = []
        for pose in missing:
            near = [s for s in found if s.nearest_pose == pose]
            if near:
                parts.append(
                    f"pose {pose} is ambiguous: the closest static segment(s) "
                    f"{'; '.join(s.describe() for s in near)} are more than {max_tilt_deg:g} deg from "
                    f"the axis"
                )
            else:
                parts.append(f"pose {pose} is missing: no static segment has {pose.replace('_', ' ')}")
        raise CalibrationError(
            f"six-position calibration: {'; '.join(parts)}. Found {len(found)} static segment(s)"
            f"{' with faces ' + ', '.join(labelled) if labelled else ''}. Record the missing face(s) for a few "
            f"seconds each, or give the sample ranges explicitly"
        )
    chosen = {}
    for pose in POSES:
        best = max(by_pose[pose], key=lambda s: s.n_samples)
        chosen[pose] = summarise_segment(gyr, acc, best.start, best.stop, pose, **checks)
    return chosen


def turn_segments(
    gyr,
    acc,
    fs_hz: float,
    *,
    ranges: Mapping[str, tuple[int, int]] | None = None,
    static: Sequence[Segment] | None = None,
    gyr_bias=None,
    angle_rad: float = 2.0 * math.pi,
    gyr_si_per_unit: float | None = None,
    angle_tolerance: float = 0.25,
    gyr_saturation=None,
    **detect_options,
) -> dict[str, Segment]:
    """The three turns (:data:`TURNS`) of a calibration recording, one about each sensor axis.

    Parameters
    ----------
    gyr, acc : array_like, shape (N, 3)
        Input units.
    fs_hz : float
        Sampling frequency (Hz).
    ranges : dict, optional
        Explicit ``label -> (start, stop)``; must contain ``x_rot``, ``y_rot``, ``z_rot``.
    static : sequence of Segment, optional
        Static segments (default: :func:`detect_static_segments` with ``detect_options``). A turn is the motion
        between two consecutive static segments on the same face (a full turn returns to its starting
        attitude), or before the first or after the last, whose integrated rate is along one axis (at least
        90 % of the norm); the largest such motion per axis.
    gyr_bias : (3,), optional
        Gyro bias removed before integrating (input units); default: mean over the static segments.
    angle_rad : float
        The angle of each turn (default one revolution).
    gyr_si_per_unit : float, optional
        Nominal rad/s per input unit (e.g. pi/180 for deg/s). When given, a candidate turn must integrate to
        ``angle_rad`` within ``angle_tolerance`` (relative); without it (raw counts) the largest one is taken.
    gyr_saturation : float or (3,), optional
        Gyro saturation limit (input units): a turn that reaches it cannot integrate to the right angle.

    Returns
    -------
    dict
        ``label -> Segment``. NaN samples inside a turn always raise (an omitted sample is a lost angle).
    """
    fs = check_fs(fs_hz)
    gyr = as_vectors(gyr, "gyr")
    acc = as_vectors(acc, "acc")
    if ranges is not None:
        missing = [turn for turn in TURNS if turn not in ranges]
        if missing:
            raise CalibrationError(
                f"turn(s) {', '.join(missing)} missing from the given sample ranges "
                f"(given: {', '.join(ranges) or 'none'})"
            )
        return {turn: summarise_segment(gyr, acc, *ranges[turn], turn, gyr_saturation=gyr_saturation) for turn in TURNS}
    rests = tuple(static) if static is not None else detect_static_segments(gyr, acc, fs, **detect_options)
    if not rests:
        raise CalibrationError("turn detection needs static rests between the turns; found no static segment")
    bias = np.mean([s.mean_gyr for s in rests], axis=0) if gyr_bias is None else np.asarray(gyr_bias, dtype=np.float64)
    best: dict[str, tuple[float, int, int]] = {}
    # Motions between consecutive rests, and before the first / after the last rest (a recording may start or
    # end with a turn).
    # A full turn ends in the attitude it started from, so a motion between rests on different faces (a change
    # of face) is not one.
    gaps = [(0, rests[0].start)]
    gaps += [(a.stop, b.start) for a, b in zip(rests[:-1], rests[1:], strict=False) if a.nearest_pose == b.nearest_pose]
    gaps.append((rests[-1].stop, len(gyr)))
    for start, stop in gaps:
        if stop - start < 2:
            continue
        block = gyr[start:stop]
        if len(nan_rows(block)):
            continue
        integral = (block - bias).sum(axis=0) / fs
        axis = int(np.argmax(np.abs(integral)))
        norm = float(np.linalg.norm(integral))
        if norm == 0 or abs(integral[axis]) < 0.9 * norm:
            continue
        if gyr_si_per_unit is not None and abs(norm * gyr_si_per_unit - angle_rad) > angle_tolerance * angle_rad:
            continue
        label = f"{AXES[axis]}_rot"
        if label not in best or abs(integral[axis]) > best[label][0]:
            best[label] = (abs(float(integral[axis])), start, stop)
    missing = [turn for turn in TURNS if turn not in best]
    if missing:
        condition = (
            f" that integrates to {math.degrees(angle_rad):.0f} deg within {angle_tolerance:.0%}"
            if gyr_si_per_unit is not None
            else ""
        )
        raise CalibrationError(
            f"turn(s) {', '.join(missing)} missing: no motion between two rests turns about that axis alone"
            f"{condition} (found: {', '.join(sorted(best)) or 'none'}); record one turn about each axis with a "
            f"rest before and after it, or give the sample ranges explicitly"
        )
    return {
        turn: summarise_segment(gyr, acc, best[turn][1], best[turn][2], turn, gyr_saturation=gyr_saturation)
        for turn in TURNS
    }
