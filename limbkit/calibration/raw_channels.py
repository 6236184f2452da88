"""What the sensor channels of a raw recording are, and the range-switched gyro decoded before calibration.

:func:`raw_units_of` reads a sensor's raw unit from the channels table; :func:`only_point` finds the one tracked
point a device calibration reads; :func:`event_mask` and :func:`event_spans` turn BIDS events into sample ranges.
Range-switching gyros (the Wii MotionPlus: 14-bit counts in a slow or a fast range per axis and sample, given by
the ``<point>_flag_<axis>`` channels) are decoded to nominal deg/s with the Linux ``hid-wiimote`` constants of
:mod:`limbkit.device_facts` (:func:`prepare_recording`); their calibration then maps those deg/s to rad/s.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from limbkit.calibration._common import AXES, CalibrationError
from limbkit.device_facts import (
    MOTIONPLUS_FAST_COUNTS_PER_DEG_S,
    MOTIONPLUS_SLOW_COUNTS_PER_DEG_S,
    MOTIONPLUS_ZERO_COUNTS,
)


def raw_units_of(recording, tracked_point: str, kind: str) -> str:
    """The raw unit of a recording's channels of one kind: ``raw_units`` when given, else ``units``.

    Raises when the three axes disagree.
    """
    names = [f"{tracked_point}_{kind}_{axis}" for axis in ("x", "y", "z")]
    units = set()
    for name in names:
        row = recording.channel(name)
        raw = str(row["raw_units"]) if "raw_units" in row.index else "n/a"
        units.add(raw if raw != "n/a" else str(row["units"]))
    if len(units) != 1:
        raise CalibrationError(
            f"recording '{recording.tracksys}': channels {names} have different units {sorted(units)}"
        )
    return units.pop()


def only_point(recording) -> str:
    """The one tracked point with sensor channels (acc, gyr or mag) of a device's recording."""
    points = [
        p
        for p in recording.tracked_points()
        if any(f"{p}_{kind}_x" in recording.samples.columns for kind in ("acc", "gyr", "mag"))
    ]
    if len(points) != 1:
        raise CalibrationError(
            f"recording '{recording.tracksys}' has sensor tracked points {points}; a device "
            f"calibration needs exactly one"
        )
    return points[0]


def device_of(recording) -> str:
    """The device kind of a recording (``meta["limbkit"]["device"]``, empty when unknown)."""
    return str(recording.info.get("device", ""))


def recording_name(recording, label: str | None = None) -> str:
    """How messages name a recording: ``label`` (a file name, a turntable run) or its tracksys and task."""
    if label:
        return f"recording '{label}'"
    task = recording.meta.get("TaskName")
    return f"recording '{recording.tracksys}'" + (f" (task {task})" if task else "")


def event_mask(recording, predicate) -> np.ndarray:
    """(N,) bool: the samples inside the events whose ``trial_type`` satisfies ``predicate(trial_type)``.

    A sample at ``t`` is inside an event when ``onset <= t < onset + duration``.
    """
    time = recording.time
    mask = np.zeros(len(time), dtype=bool)
    for onset, duration, trial_type in zip(
        recording.events.get("onset", []),
        recording.events.get("duration", []),
        recording.events.get("trial_type", []),
        strict=False,
    ):
        if isinstance(trial_type, str) and predicate(trial_type):
            start = int(np.searchsorted(time, float(onset), side="left"))
            stop = int(np.searchsorted(time, float(onset) + float(duration), side="left"))
            mask[start:stop] = True
    return mask


def event_spans(recording, predicate, what: str) -> list[tuple[str, int, int]]:
    """``(what trial_type, start, stop)`` of the events whose trial type satisfies ``predicate``."""
    time = recording.time
    spans = []
    for onset, duration, trial_type in zip(
        recording.events.get("onset", []),
        recording.events.get("duration", []),
        recording.events.get("trial_type", []),
        strict=False,
    ):
        if isinstance(trial_type, str) and predicate(trial_type):
            start = int(np.searchsorted(time, float(onset), side="left"))
            stop = int(np.searchsorted(time, float(onset) + float(duration), side="left"))
            spans.append((f"{what} '{trial_type}' at {float(onset):.2f} s", start, stop))
    return spans


def has_range_flags(recording, tracked_point: str) -> bool:
    """True when the gyro is a range-switching MotionPlus: ``<point>_flag_x/y/z`` beside raw-count gyro channels."""
    names = set(recording.samples.columns)
    if not all(f"{tracked_point}_flag_{axis}" in names for axis in AXES):
        return False
    return raw_units_of(recording, tracked_point, "gyr") == "count"


def decode_range_switched_gyro(counts, fast_flags) -> np.ndarray:
    """Wii MotionPlus counts to nominal deg/s: ``(count - 8192) / k``, ``k`` per sample and axis by its range flag.

    ``fast_flags`` is 1 where the axis was in the fast range (8192/2000 counts per deg/s), 0 in the slow one
    (8192/440). The result is linear in the true rate across range switches (the twin's and the driver's model),
    so one offset and one scale per axis calibrate it.
    """
    counts = np.asarray(counts, dtype=np.float64)
    flags = np.asarray(fast_flags)
    if counts.shape != flags.shape:
        raise CalibrationError(f"gyro counts {counts.shape} and range flags {flags.shape} differ in shape")
    if not np.all(np.isin(flags[np.isfinite(flags)] if flags.dtype.kind == "f" else flags, (0, 1))):
        raise CalibrationError("MotionPlus range flags must be 0 (slow) or 1 (fast)")
    per_deg_s = np.where(flags == 1, MOTIONPLUS_FAST_COUNTS_PER_DEG_S, MOTIONPLUS_SLOW_COUNTS_PER_DEG_S)
    return (counts - MOTIONPLUS_ZERO_COUNTS) / per_deg_s


def prepare_recording(recording):
    """The recording as a calibration expects it: range-switching gyros decoded to nominal deg/s.

    Other recordings are returned as they are. The decoded gyro channels get ``units`` ``deg/s`` and
    ``raw_units`` ``n/a``; the flag channels are kept.
    """
    points = recording.tracked_points()
    decoded = [p for p in points if f"{p}_gyr_x" in recording.samples.columns and has_range_flags(recording, p)]
    if not decoded:
        return recording
    samples = recording.samples.copy()
    channels = recording.channels.copy()
    for point in decoded:
        names = [f"{point}_gyr_{axis}" for axis in AXES]
        values = decode_range_switched_gyro(samples[names].to_numpy(), recording.vectors(point, "flag"))
        for j, name in enumerate(names):
            samples[name] = values[:, j]
            row = int(np.flatnonzero(channels["name"].to_numpy() == name)[0])
            channels.iloc[row, channels.columns.get_loc("units")] = "deg/s"
            if "raw_units" in channels.columns:
                channels.iloc[row, channels.columns.get_loc("raw_units")] = "n/a"
    return replace(recording, samples=samples, channels=channels)
