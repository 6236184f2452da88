"""What the data of a calibration must be: within the ADC range, still in a static pose, long enough, one unit.

A calibration refuses data it cannot trust, with an error naming the recording, the pose (or move, or rotation)
and the axis: raw counts at or within :data:`SATURATION_MARGIN_COUNTS` of the device's ADC limits
(:func:`raw_count_limits`, from :mod:`limbkit.device_facts`) in the spans a fit uses
(:func:`check_saturation_spans`); a sensor that moved during a pose labelled static (:func:`check_static_poses`: a
window mean beyond :data:`STILL_SIGMAS` standard errors of the sensor's own noise, measured on the six poses); a
pose shorter than :data:`MIN_POSE_SAMPLES` or too short for its accelerometer mean to reach
:data:`POSE_PRECISION_G` (:func:`check_pose_precision`); and sessions of one unit in different raw units or unit
conventions (:func:`check_same_units`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence

import numpy as np

from limbkit.calibration._common import AXES, SENSOR_NAMES, CalibrationError, describe_range
from limbkit.calibration.raw_channels import device_of, has_range_flags, only_point, raw_units_of
from limbkit.calibration.segments import Segment
from limbkit.calibration.transitions import quantisation_step
from limbkit.device_facts import MOTIONPLUS_RAW_RANGE, PSMOVE_RAW_RANGE, WIIMOTE_ACC_RAW_RANGES

SATURATION_MARGIN_COUNTS = 2
"""A raw count within this many counts of the lowest or highest count the device's decoder can return counts as
saturated: the ADC (or the analogue stage before it) has clipped, and a mean over it is not the true value."""

STILL_WINDOW_S = 0.25
"""Window (s) of the moving mean with which a static pose is checked for motion."""
SETTLE_S = 1.0
"""Time (s) at each end of a static pose left out of the motion check: a pose's events may open while the move
into it settles (``limbkit record``'s guide opens a pose 0.4-0.5 s before the twins' minimum-jerk moves end, at a
few deg/s), as detected static segments stop half a window short of the motion. At most a quarter of the pose."""
STILL_SIGMAS = 8.0
"""A static pose moved when a window's mean departs from the pose's median by more than this many standard errors
of the window mean (the sensor's noise over the window) plus one quantisation step. Measured on still poses: at
most 0.67 of that threshold over the twin's six-position sessions of seeds 0-20 (every low-cost unit, both sensors;
the largest the phone's accelerometer), 0.50 on the real NilsPod session of imucal and 0.49 on a session guided by
``limbkit record``; a hand turn or a tilt of a few degrees departs by hundreds of standard errors."""
MIN_POSE_SAMPLES = 5
"""Fewest samples a static pose may hold, whatever the noise: below it the noise floor itself is not measured."""
POSE_PRECISION_G = 1e-3
"""Largest standard error of a static pose's accelerometer mean, as a fraction of g (0.01 m/s^2): half of the
0.02 m/s^2 offset that the six-position calibration is held to, and 0.05 % of the 2 g between the two faces of an
axis that set its scale (an error of the pose mean ``e`` moves the offset by ``e/2`` and the scale by ``e/2g``)."""


RAW_COUNT_RANGES = {
    ("psmove", "acc"): (PSMOVE_RAW_RANGE,) * 3,
    ("psmove", "gyr"): (PSMOVE_RAW_RANGE,) * 3,
    ("wiimote", "acc"): WIIMOTE_ACC_RAW_RANGES,
    ("wiimote", "gyr"): (MOTIONPLUS_RAW_RANGE,) * 3,
}
"""``(device, sensor) -> ((lowest, highest) count of x, y, z)``: the devices whose sensors report raw counts."""


@functools.cache
def raw_count_limits(device: str, kind: str) -> tuple[np.ndarray, np.ndarray] | None:
    """``(lowest, highest)`` raw count (3,) a device's sensor can report; None when unknown.

    Known (:data:`RAW_COUNT_RANGES`, from :mod:`limbkit.device_facts`): the PS Move accelerometer and gyro (signed
    16-bit words), the Wii Remote's accelerometer (10-bit) and the MotionPlus gyro (14-bit). Devices delivering
    physical units (a phone, the MTx) have no raw limit here. The limits are the innermost of the three axes (the
    Wii Remote's y and z lack their LSB): a count near either is saturated on any axis.
    """
    ranges = RAW_COUNT_RANGES.get((device, kind))
    if ranges is None:
        return None
    lowest = max(float(low) for low, _ in ranges)
    highest = min(float(high) for _, high in ranges)
    return np.full(3, lowest), np.full(3, highest)


def check_saturation_spans(recording, point: str, kind: str, spans, *, name: str) -> None:
    """Refuse raw counts at (or within :data:`SATURATION_MARGIN_COUNTS` of) the device's ADC limits in the spans.

    Parameters
    ----------
    recording : Recording
        The raw recording (counts as the device reported them, before any decoding).
    point, kind : str
        Tracked point and sensor (``acc``, ``gyr``).
    spans : iterable of (str, int, int)
        ``(what, start, stop)``: the poses, moves and rotations the fit uses, e.g. ``("pose x_up", 240, 540)``.
    name : str
        The recording, for the message.

    Raises
    ------
    CalibrationError
        Naming the recording, the pose or rotation, the sensor and the axis, and the first saturated sample.
    """
    if raw_units_of(recording, point, kind) != "count":
        return
    limits = raw_count_limits(device_of(recording), kind)
    if limits is None:
        return
    low, high = limits
    values = recording.vectors(point, kind).astype(np.float64)
    time = recording.time
    for what, start, stop in spans:
        block = values[start:stop]
        hits = (block <= low + SATURATION_MARGIN_COUNTS) | (block >= high - SATURATION_MARGIN_COUNTS)
        if not hits.any():
            continue
        axis = int(np.flatnonzero(hits.any(axis=0))[0])
        first = start + int(np.flatnonzero(hits[:, axis])[0])
        limit = high[axis] if values[first, axis] >= (low[axis] + high[axis]) / 2 else low[axis]
        raise CalibrationError(
            f"{name}: {SENSOR_NAMES[kind]} axis {AXES[axis]} is saturated during {what} "
            f"({describe_range(start, stop)}): {int(hits[:, axis].sum())} sample(s) at or within "
            f"{SATURATION_MARGIN_COUNTS} counts of the ADC limit {limit:g}, the first at sample {first} "
            f"({time[first]:.2f} s), so the mean of that part is not the true value; record it again more gently"
        )


def _robust_sigma(block: np.ndarray) -> np.ndarray:
    """(3,) white-noise standard deviation of samples from their first differences (median absolute deviation):
    a slow drift or a motion over part of the block hardly moves it.
    """
    if len(block) < 3:
        return np.zeros(block.shape[1])
    differences = np.diff(block, axis=0)
    mad = np.median(np.abs(differences - np.median(differences, axis=0)), axis=0)
    return 1.4826 * mad / math.sqrt(2.0)


def noise_floor(values: np.ndarray, poses: Mapping[str, Segment]) -> tuple[np.ndarray, np.ndarray]:
    """``(sigma, step)`` (3,) of one sensor: its per-sample white noise at rest and its quantisation step.

    ``sigma`` is the median over the poses of each pose's own noise (:func:`_robust_sigma`), at least the
    quantisation noise ``step / sqrt(12)``: a median over six poses is not moved by one pose that moved, and a
    still sensor's noise is what its noise density gives (``ND sqrt(fs/2)``, SENSORS.md), measured here in the
    raw units, whose scale is not known before the calibration.
    """
    step = quantisation_step(values)
    per_pose = np.array([_robust_sigma(values[s.start : s.stop]) for s in poses.values()])
    sigma = np.median(per_pose, axis=0) if len(per_pose) else np.zeros(3)
    return np.maximum(sigma, step / math.sqrt(12.0)), step


def pose_motion(values: np.ndarray, poses: Mapping[str, Segment], fs_hz: float) -> dict[str, dict]:
    """How far each static pose is from still: per pose, the largest departure of a :data:`STILL_WINDOW_S` moving
    mean from the pose's median, as a multiple of the threshold of :func:`check_static_poses` (above 1: moved),
    over the pose without :data:`SETTLE_S` at either end.

    Returns
    -------
    dict
        ``pose -> {"ratio", "axis", "sample", "departure", "sigma", "window_s"}`` for the axis departing most
        (departure and sigma in input units).
    """
    sigma, step = noise_floor(values, poses)
    window = max(1, int(round(STILL_WINDOW_S * fs_hz)))
    out = {}
    for label, segment in poses.items():
        block = values[segment.start : segment.stop]
        finite = np.all(np.isfinite(block), axis=1)
        guard = min(int(round(SETTLE_S * fs_hz)), len(block) // 4)
        first = guard
        block = block[guard : len(block) - guard]
        block = block[finite[guard : len(finite) - guard]]
        if len(block) == 0:
            continue
        w = min(window, len(block))
        sums = np.cumsum(np.vstack([np.zeros((1, 3)), block]), axis=0)
        departure = np.abs((sums[w:] - sums[:-w]) / w - np.median(block, axis=0))
        threshold = STILL_SIGMAS * sigma / math.sqrt(w) + step
        excess = departure / np.where(threshold > 0, threshold, np.inf)
        axis = int(np.argmax(excess.max(axis=0)))
        out[label] = {
            "ratio": float(excess[:, axis].max()),
            "axis": axis,
            "sample": segment.start + first + int(np.argmax(excess[:, axis])),
            "departure": float(departure[:, axis].max()),
            "sigma": float(sigma[axis]),
            "window_s": w / fs_hz,
        }
    return out


def check_static_poses(values: np.ndarray, poses: Mapping[str, Segment], fs_hz: float, *, kind: str, name: str) -> None:
    """Refuse a static pose during which the sensor moved: a window mean far from the pose's median.

    The test statistic is the largest departure of a :data:`STILL_WINDOW_S` moving mean from the pose's median;
    the threshold is :data:`STILL_SIGMAS` standard errors of the window mean (:func:`noise_floor`) plus one
    quantisation step (:func:`pose_motion`). A rotation shows on the gyro (also one about the vertical, which
    leaves the accelerometer unchanged); a tilt or a knock on the accelerometer.

    Raises
    ------
    CalibrationError
        Naming the recording, the pose, the sensor and the axis that moved, and when.
    """
    for label, motion in pose_motion(values, poses, fs_hz).items():
        if motion["ratio"] > 1.0:
            segment = poses[label]
            raise CalibrationError(
                f"{name}: the {SENSOR_NAMES[kind]} moved during pose {label} "
                f"({describe_range(segment.start, segment.stop)}): axis {AXES[motion['axis']]} departs from its rest "
                f"by {motion['departure']:.4g} (mean over {motion['window_s']:.2f} s from sample {motion['sample']}), "
                f"more than {STILL_SIGMAS:g} standard errors of its noise ({motion['sigma']:.3g} per sample); a "
                f"static pose must be held still: record it again"
            )


def check_pose_lengths(ranges: Mapping[str, tuple[int, int]], *, name: str) -> None:
    """Refuse a pose shorter than :data:`MIN_POSE_SAMPLES` (before its statistics are computed)."""
    for label, (start, stop) in ranges.items():
        if stop - start < MIN_POSE_SAMPLES:
            raise CalibrationError(
                f"{name}: pose {label} ({describe_range(start, stop)}) holds {stop - start} sample(s); a static "
                f"pose needs at least {MIN_POSE_SAMPLES} (and enough for its mean to reach "
                f"{POSE_PRECISION_G:g} g): hold each face for a few seconds"
            )


def check_pose_precision(acc: np.ndarray, poses: Mapping[str, Segment], fs_hz: float, *, name: str) -> None:
    """Refuse a pose too short for the precision of the accelerometer mean (:data:`POSE_PRECISION_G`).

    The samples needed are ``(sigma / (POSE_PRECISION_G * g))^2`` per axis, with ``sigma`` the accelerometer's
    noise (:func:`noise_floor`) and ``g`` in raw units from the two faces of each axis (half their difference).
    """
    sigma, _ = noise_floor(acc, poses)
    one_g = np.array(
        [abs(poses[f"{a}_up"].mean_acc[i] - poses[f"{a}_down"].mean_acc[i]) / 2.0 for i, a in enumerate(AXES)]
    )
    if not np.all(one_g > 0):
        return
    needed = int(max(MIN_POSE_SAMPLES, math.ceil(float(np.max((sigma / (POSE_PRECISION_G * one_g)) ** 2)))))
    for label, segment in poses.items():
        if segment.n_valid < needed:
            raise CalibrationError(
                f"{name}: pose {label} ({describe_range(segment.start, segment.stop)}) holds {segment.n_valid} "
                f"sample(s); at this accelerometer's noise ({', '.join(f'{v:.3g}' for v in sigma)} per sample) its "
                f"mean reaches {POSE_PRECISION_G:g} g only over {needed} samples ({needed / fs_hz:.2f} s): hold "
                f"each face longer"
            )


def unit_convention(recording, point: str, kind: str) -> tuple[str, str | None, bool]:
    """What one sensor's raw values are: ``(raw unit, device or None, range-switched)``.

    The device (``meta["limbkit"]["device"]``) and the range switching (the MotionPlus flags) matter for counts:
    PS Move counts and MotionPlus counts are both ``count`` and still two conventions.
    """
    units = raw_units_of(recording, point, kind)
    if units != "count":
        return units, None, False
    return units, device_of(recording) or None, kind == "gyr" and has_range_flags(recording, point)


def _describe_convention(convention: tuple[str, str | None, bool]) -> str:
    units, device, switched = convention
    text = f"{device} counts" if device and units == "count" else units
    return text + (" with range flags (MotionPlus)" if switched else "")


def check_same_units(reference, reference_name: str, other, other_name: str, kinds: Sequence[str]) -> None:
    """Refuse recordings of one unit whose raw sensor channels are in different units or conventions.

    Two conventions agree when their units and range switching agree and their devices do (a recording that does
    not say its device agrees with any).
    """
    point, other_point = only_point(reference), only_point(other)
    for kind in kinds:
        if (
            f"{point}_{kind}_x" not in reference.samples.columns
            or f"{other_point}_{kind}_x" not in other.samples.columns
        ):
            continue
        ours, theirs = unit_convention(reference, point, kind), unit_convention(other, other_point, kind)
        same_device = ours[1] is None or theirs[1] is None or ours[1] == theirs[1]
        if ours[0] != theirs[0] or ours[2] != theirs[2] or not same_device:
            raise CalibrationError(
                f"{other_name}: channel '{other_point}_{kind}_x' is in {_describe_convention(theirs)!r} but "
                f"{reference_name} has '{point}_{kind}_x' in {_describe_convention(ours)!r}; one calibration cannot "
                f"combine them: record every calibration session of the unit in the same raw units"
            )
