"""A whole raw BIDS-motion dataset to its calibrated BIDS derivative: one calibration per device, applied everywhere.

This is what ``limbkit calibrate RAW --out OUT`` runs (:func:`calibrate_dataset`). Per device unit (its
``device_id``: ``meta["limbkit"]["device_id"]``, else the BIDS ``DeviceSerialNumber``):

* **Low-cost devices in raw units** (PS Move, Wii Remote, phone): :func:`calibrate_unit` computes one
  :class:`~limbkit.calibration.Calibration` from the unit's calibration recordings, found by their events:

  - the *six-position* recording (events naming the six faces, ``pose_x_up`` ...): accelerometer by the paper's
    eq. 17-19 (``method="paper"``) or the Ferraris 3 x 3 model (``method="misalignment"``), gyro offset by eq. 20;
  - *turntable* runs (an event ``turntable_<rpm>rpm`` with rests around it): the gyro sensitivity of the axis
    along the spin by eq. 25, each run's offset taken from its own rests (every power-up has its own turn-on
    bias, and the six-position offset would leave that difference in the scale);
  - the gyro axes no turntable run covered: the scale from the moves between the six-position poses
    (gravity matching, :func:`~limbkit.calibration.transitions.gravity_matching_gyro`), beyond the paper. The
    gyro model is diagonal in the gyro's own axes (``method="paper"``), or, with ``method="misalignment"``, turned
    into the Ferraris accelerometer's (housing) frame by the rotation the gravity matching fits, so that both
    sensors share one frame;
  - the *magnetometer* recording (events ``mag_<axis>_north`` / ``_south`` ..., a tumble): hard and soft iron by
    an ellipsoid fit (Li and Griffiths 2004) over all its samples, the sign of each axis from the poses pointing
    it north and south (the PS Move reports its magnetometer y axis reversed), output normalised to |B| = 1. The
    paper's diagonal model (eq. 21-24) leaves the soft-iron coupling; the residual of the diagonal model fitted
    to the same samples is stored beside the ellipsoid's.

  A unit without a recording whose events name the faces takes the first whose task label says six-position
  (:data:`SIXPOS_TASKS`; its faces are then detected at rest from gravity, and a missing face is an error naming
  it and the file), else the first recording that rests on all six faces (:func:`find_six_position`). A unit
  with none falls back to the device's factory calibration kept in its sidecar by ``limbkit record``
  (:mod:`limbkit.calibration.factory`; ``method`` ``factory``, said in the channel descriptions, in
  ``limbkit.calibration_source`` and in the report). Without a magnetometer recording, a magnetometer in raw units
  is left uncalibrated: no ``mag`` sensor in the calibration file, a warning in its ``warnings`` and in the report,
  the channels kept in raw counts (described as NOT calibrated) and ``limbkit.uncalibrated_sensors`` in the
  calibrated recording's sidecar. *360 deg turns* on a table (events ``turn360_<axis>``, :func:`measure_turn360`)
  give the gyro scale of the vertical axis like a turntable run.

  The calibration file goes to ``OUT/calibration/<device>.json`` and is applied to every recording of the unit.
* **Factory-calibrated devices** (Xsens MTx: its outputs are SI already, :data:`FACTORY_CALIBRATED`): passed
  through, files copied unchanged. Only a check is computed, the static gyro offset over the six faces of its
  six-position recording (``OUT/calibration/checks.json``); it is not applied, because it is the turn-on bias of
  that power-up and the other recordings had their own.
* **Ground truth** (tracksys ``truth``, SI by construction) and recordings already calibrated: copied unchanged.

Range-switching gyros (the Wii MotionPlus: 14-bit counts in a slow or a fast range per axis and sample, given by
the ``<point>_flag_<axis>`` channels) are first decoded to nominal deg/s with the Linux ``hid-wiimote`` constants
(:func:`prepare_recording`); their calibration then maps those deg/s to rad/s, and applying it to a raw
recording goes through the same decoding (:func:`apply_calibration`).

Raw ADC counts with a large zero (the Wii's 512) are centred before the poses are named: the centre is the
midpoint of the 1st and 99th percentiles of each axis over the six-position recording (its poses span -g to +g),
and is added back to the bias, so the calibration applies to the raw counts.

A calibration refuses data it cannot trust, with an error naming the recording, the pose (or move, or rotation)
and the axis: raw counts at or within :data:`SATURATION_MARGIN_COUNTS` of the device's ADC limits (read from the
device decoders, :func:`raw_count_limits`) in a pose, a static segment, a move the gravity matching integrates, a
turntable spin or a 360 deg turn and their rests (:func:`check_saturation_spans`); a sensor that moved during a
pose labelled static (:func:`check_static_poses`: a window mean beyond :data:`STILL_SIGMAS` standard errors of the
sensor's own noise, measured on the six poses); a pose shorter than :data:`MIN_POSE_SAMPLES` or too short for its
accelerometer mean to reach :data:`POSE_PRECISION_G` (:func:`check_pose_precision`); and sessions of one unit in
different raw units or unit conventions (:func:`check_same_units`).

Reruns do only what changed: ``OUT/.limbkit-calibrate.json`` keeps the SHA-256 of every input file, calibration
file and output file; a calibration whose inputs are unchanged is reused, a recording whose inputs and calibration
are unchanged (and whose outputs are intact) is skipped.
"""

from __future__ import annotations

import functools
import json
import math
import os
import re
import shutil
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterable, Mapping, Sequence

import numpy as np

from limbkit._io import atomic_write_text, outputs_intact, read_state
from limbkit.calibration._common import AXES, SENSOR_NAMES, CalibrationError, describe_range, unit_factor
from limbkit.calibration.extended import (
    ferraris_accel,
    field_norm_errors,
    fit_ellipsoid,
    magnetometer_axis_aligned,
)
from limbkit.calibration.model import Calibration, SensorCalibration, diagonal_sensor
from limbkit.calibration.paper import (
    gyro_offset,
    six_position_accel,
    turntable_gyro_scale,
    turntable_run,
)
from limbkit.calibration.pipeline import METHODS, raw_units_of
from limbkit.calibration.segments import POSES, Segment, ranges_from_events, six_position_segments
from limbkit.calibration.transitions import detect_static_quantised, gravity_matching_gyro, quantisation_step
from limbkit.frames import GRAVITY_MPS2

STATE_FILE = ".limbkit-calibrate.json"
"""Bookkeeping of a derivative (SHA-256 of inputs and outputs) in its root; not part of the dataset proper."""
STATE_VERSION = 1
CALIBRATION_FOLDER = "calibration"
"""Folder of the derivative holding the calibration files (listed in ``.bidsignore``: not BIDS data)."""
DERIVATIVE_NAME = "limbkit calibrated recordings"

FACTORY_CALIBRATED = {
    "mtx": "Xsens MTx: calibrated SI outputs from its factory calibration (Xsens MT0100P), magnetometer normalised "
           "to the local field",
}
"""Devices (``meta["limbkit"]["device"]``) whose outputs are SI already: passed through unchanged."""
FACTORY_CALIBRATED_MANUFACTURERS = ("Xsens",)

STANDARD_SPEEDS_RPM = (100.0 / 3.0, 45.0, 78.0)
"""Record-player speeds. Event labels round them (``turntable_33.3rpm``); a labelled speed within
:data:`SPEED_ROUNDING` of a standard speed is taken as that speed (33.3 rpm is 33 1/3 rpm, 3.491 rad/s)."""
SPEED_ROUNDING = 0.005

_FILE_SUFFIXES = ("_motion.tsv", "_motion.json", "_channels.tsv", "_channels.json", "_events.tsv", "_events.json")
_TURNTABLE_RE = re.compile(r"^turntable_(\d+(?:\.\d+)?)rpm$")
_TURN360_RE = re.compile(r"^turn360_([xyz])$")
SIXPOS_TASKS = ("sixpos", "sixposition", "6pos", "sixpose", "calibsixpos")
"""Task labels (lower case, BIDS labels have no hyphen) that make a recording a six-position candidate even
without events: ``limbkit record --protocol six-position`` writes ``sixpos``."""
_MAG_POSE_RE = re.compile(r"^mag_([xyz])_(north|south)$")


# ----------------------------------------------------------------------------------------------------------------
# Devices and their recordings
# ----------------------------------------------------------------------------------------------------------------

def device_id_of(meta: Mapping, tracksys: str) -> str:
    """The id of the physical unit of a recording: ``meta["limbkit"]["device_id"]``, else ``DeviceSerialNumber``.

    Falls back to ``tracksys-<label>`` (a tracksys label names one unit within a dataset).
    """
    own = meta.get("limbkit") or {}
    for value in (own.get("device_id"), meta.get("DeviceSerialNumber")):
        if isinstance(value, str) and value.strip() and value != "n/a":
            return value.strip()
    return f"tracksys-{tracksys}"


def _stem_of(motion_path: Path) -> str:
    return motion_path.name[: -len("_motion.tsv")]


def recording_files(motion_path: Path) -> list[Path]:
    """The files of one recording that exist (motion, channels, events, and their sidecars)."""
    stem = _stem_of(motion_path)
    return [motion_path.with_name(stem + suffix) for suffix in _FILE_SUFFIXES
            if motion_path.with_name(stem + suffix).exists()]


@dataclass(frozen=True)
class RecordingEntry:
    """One raw recording as found on disk (its sidecar read, not its samples)."""

    path: Path
    relative: str
    tracksys: str
    task: str
    run: int | None
    device_id: str
    device: str
    model: str
    trial_types: tuple[str, ...]
    action: str
    """``calibrate``, ``pass-through`` (factory-calibrated), ``copy`` (truth or already calibrated)."""


@dataclass
class DeviceUnit:
    """All recordings of one physical unit in a dataset."""

    device_id: str
    tracksys: str
    device: str
    model: str
    action: str
    recordings: list[RecordingEntry] = field(default_factory=list)

    def with_events(self, predicate) -> list[RecordingEntry]:
        """Recordings whose events satisfy ``predicate(trial_types)``, sorted by path."""
        return sorted((r for r in self.recordings if predicate(set(r.trial_types))), key=lambda r: r.relative)

    @property
    def sixpos(self) -> RecordingEntry | None:
        """The six-position recording: events naming all six faces."""
        found = self.with_events(lambda types: all(f"pose_{pose}" in types for pose in POSES))
        return found[0] if found else None

    @property
    def sixpos_by_task(self) -> list[RecordingEntry]:
        """Recordings whose task label says six-position (:data:`SIXPOS_TASKS`), whatever their events."""
        return sorted((r for r in self.recordings if r.task.lower() in SIXPOS_TASKS), key=lambda r: r.relative)

    @property
    def turn360(self) -> list[RecordingEntry]:
        """360 deg turns about the vertical on a table: an event ``turn360_<axis>`` (``--protocol turn360``)."""
        return self.with_events(lambda types: any(_TURN360_RE.match(t) for t in types))

    def calibration_entries(self) -> list[RecordingEntry]:
        """The recordings a calibration of this unit is computed from (their digests decide a rerun).

        With a six-position recording found by its events: it, the magnetometer recording, the turntable runs
        and the 360 deg turns. Otherwise any recording may hold the six faces or the factory calibration, so all.
        """
        if self.sixpos is None:
            return sorted(self.recordings, key=lambda r: r.relative)
        entries = [self.sixpos, self.magcal, *self.turntable]
        entries += [e for e in self.turn360 if e not in entries]
        return [e for e in entries if e is not None]

    @property
    def magcal(self) -> RecordingEntry | None:
        """The magnetometer calibration recording: events pointing axes north and south (``mag_x_north`` ...)."""
        found = self.with_events(lambda types: any(_MAG_POSE_RE.match(t) for t in types))
        return found[0] if found else None

    @property
    def turntable(self) -> list[RecordingEntry]:
        """Turntable runs: an event ``turntable_<rpm>rpm``."""
        return self.with_events(lambda types: any(_TURNTABLE_RE.match(t) for t in types))


def _read_trial_types(events_path: Path) -> tuple[str, ...]:
    if not events_path.exists():
        return ()
    lines = events_path.read_text(encoding="utf-8").splitlines()
    if not lines:
        return ()
    header = lines[0].split("\t")
    if "trial_type" not in header:
        return ()
    column = header.index("trial_type")
    return tuple(dict.fromkeys(line.split("\t")[column] for line in lines[1:] if line.strip()))


def _action_of(tracksys: str, meta: Mapping) -> str:
    own = meta.get("limbkit") or {}
    if tracksys == "truth" or own.get("device") == "truth" or own.get("calibration_id"):
        return "copy"
    if own.get("device") in FACTORY_CALIBRATED or meta.get("Manufacturer") in FACTORY_CALIBRATED_MANUFACTURERS:
        return "pass-through"
    return "calibrate"


def scan_dataset(raw_root: Path | str) -> dict[str, DeviceUnit]:
    """Every recording of a raw dataset, grouped by device unit (sidecars and events only, no samples).

    Raises
    ------
    CalibrationError
        When the folder is not a BIDS dataset, holds no recording, or one device id is used by two tracksys
        labels (two units cannot share an id).
    """
    from limbkit.recording import RecordingFormatError, _read_json, parse_bids_filename

    root = Path(raw_root)
    if not (root / "dataset_description.json").is_file():
        raise CalibrationError(f"{root}: not a BIDS dataset (no dataset_description.json)")
    paths = sorted(list(root.glob("sub-*/motion/*_motion.tsv")) + list(root.glob("sub-*/ses-*/motion/*_motion.tsv")))
    if not paths:
        raise CalibrationError(f"{root}: no *_motion.tsv recording found")
    units: dict[str, DeviceUnit] = {}
    for path in paths:
        try:
            entities = parse_bids_filename(path.name)
            meta = _read_json(path.with_name(_stem_of(path) + "_motion.json"))
        except (ValueError, RecordingFormatError) as exc:
            raise CalibrationError(str(exc)) from None
        tracksys = entities.get("tracksys")
        if not tracksys:
            raise CalibrationError(f"{path}: file name has no tracksys-<label> entity")
        own = meta.get("limbkit") or {}
        device_id = device_id_of(meta, tracksys)
        entry = RecordingEntry(
            path=path, relative=path.relative_to(root).as_posix(), tracksys=tracksys, task=entities.get("task", ""),
            run=int(entities["run"]) if str(entities.get("run", "")).isdigit() else None, device_id=device_id,
            device=str(own.get("device", "")), model=str(meta.get("ManufacturersModelName", "")),
            trial_types=_read_trial_types(path.with_name(_stem_of(path) + "_events.tsv")),
            action=_action_of(tracksys, meta))
        key = f"truth/{entry.relative}" if entry.action == "copy" and tracksys == "truth" else device_id
        unit = units.setdefault(key, DeviceUnit(device_id=device_id, tracksys=tracksys, device=entry.device,
                                                model=entry.model, action=entry.action))
        if unit.tracksys != tracksys:
            raise CalibrationError(f"{path}: device id {device_id!r} is also used by tracksys '{unit.tracksys}'; "
                                   f"each unit needs its own id (meta['limbkit']['device_id'] or "
                                   f"DeviceSerialNumber)")
        if entry.action == "calibrate" and unit.action != "calibrate":
            unit.action = "calibrate"
        unit.recordings.append(entry)
    return units


# ----------------------------------------------------------------------------------------------------------------
# From raw channels to calibration input
# ----------------------------------------------------------------------------------------------------------------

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
    # The decoder's own nominal constants (one place: limbkit.devices.wiimote), the same on every axis.
    from limbkit.devices.wiimote import MotionPlusScale

    scale = MotionPlusScale.kernel()
    per_deg_s = np.where(flags == 1, scale.fast.counts_per_deg_s[0], scale.slow.counts_per_deg_s[0])
    zero = np.where(flags == 1, scale.fast.zero_counts[0], scale.slow.zero_counts[0])
    return (counts - zero) / per_deg_s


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


def _only_point(recording) -> str:
    points = [p for p in recording.tracked_points()
              if any(f"{p}_{kind}_x" in recording.samples.columns for kind in ("acc", "gyr", "mag"))]
    if len(points) != 1:
        raise CalibrationError(f"recording '{recording.tracksys}' has sensor tracked points {points}; a device "
                               f"calibration needs exactly one")
    return points[0]


def event_mask(recording, predicate) -> np.ndarray:
    """(N,) bool: the samples inside the events whose ``trial_type`` satisfies ``predicate(trial_type)``.

    A sample at ``t`` is inside an event when ``onset <= t < onset + duration``.
    """
    time = recording.time
    mask = np.zeros(len(time), dtype=bool)
    for onset, duration, trial_type in zip(recording.events.get("onset", []), recording.events.get("duration", []),
                                           recording.events.get("trial_type", [])):
        if isinstance(trial_type, str) and predicate(trial_type):
            start = int(np.searchsorted(time, float(onset), side="left"))
            stop = int(np.searchsorted(time, float(onset) + float(duration), side="left"))
            mask[start:stop] = True
    return mask


def standard_speed_rpm(labelled_rpm: float) -> float:
    """The turntable speed a label means: a standard record speed when within 0.5 % of it (33.3 -> 33 1/3)."""
    for speed in STANDARD_SPEEDS_RPM:
        if abs(labelled_rpm - speed) <= SPEED_ROUNDING * speed:
            return speed
    return float(labelled_rpm)


def turntable_speed_of(recording) -> tuple[str, float]:
    """``(trial_type, rpm)`` of a turntable run's constant-speed event (``turntable_<rpm>rpm``)."""
    labels = [t for t in recording.events.get("trial_type", []) if isinstance(t, str) and _TURNTABLE_RE.match(t)]
    if len(set(labels)) != 1:
        raise CalibrationError(f"recording '{recording.tracksys}' (task {recording.meta.get('TaskName')}): expected "
                               f"one constant-speed event 'turntable_<rpm>rpm', found {sorted(set(labels))}")
    return labels[0], standard_speed_rpm(float(_TURNTABLE_RE.match(labels[0]).group(1)))


@dataclass(frozen=True)
class TurntableMeasurement:
    """One turntable run of one device, its own rest output removed (input units).

    Attributes
    ----------
    label : str
        ``<task> run <n>``.
    rpm, rate_radps : float
        Speed (standard speed, see :func:`standard_speed_rpm`) and ``2 pi rpm / 60``.
    axis, direction : int
        Sensor axis along the spin and the sense of the turn about it (+1 right-handed).
    spin_mean, rest_mean : numpy.ndarray
        (3,) gyro output during the constant speed and at rest (input units).
    sensitivity : float
        Eq. 25 on ``axis``: ``(spin - rest) / (direction * rate)``, input units per rad/s.
    n_samples : int
    """

    label: str
    rpm: float
    rate_radps: float
    axis: int
    direction: int
    spin_mean: np.ndarray
    rest_mean: np.ndarray
    sensitivity: float
    n_samples: int
    kind: str = "turntable"
    """``turntable`` (eq. 25, constant speed) or ``turn360`` (one hand turn on a table, :func:`measure_turn360`)."""


TURN360_MIN_ALIGNMENT = 0.95
"""Share of the integrated rotation a 360 deg turn must have about one sensor axis (within 18 deg of it)."""


def measure_turn360(recording, *, label: str | None = None,
                    min_alignment: float = TURN360_MIN_ALIGNMENT) -> list[TurntableMeasurement]:
    """The gyro sensitivity of the vertical axis from 360 deg turns on a table (``limbkit record --protocol turn360``).

    The device rests on a table with one face up (events ``rest``), is turned by hand one full turn about the
    vertical (event ``turn360_<axis>``, the sensor axis that points up or down) and rests again on the same face,
    back at its starting mark. Whatever the speed profile, the rate integrated over the turn, less the mean of the
    rests (this power-up's offset), is the sensitivity times the angle: ``sum((w - w_rest) dt) = s * 2 pi``, so
    ``s = |integral| / (2 pi)`` (input units per rad/s; positive, as eq. 25 takes the turn's sense from the data).

    Precision: a turn that ends ``e`` degrees off its mark gives a relative error ``e / 360`` (1 deg: 0.3 %); an
    axis tilted ``b`` from the vertical gives ``1 - cos b`` (5 deg: 0.4 %); a turn whose integrated rotation is
    less than :data:`TURN360_MIN_ALIGNMENT` about one axis (tilted more than 18 deg) is refused. The other two gyro axes are not excited and keep the six-position or
    factory scale. A horizontal magnetometer calibration (a circle in the horizontal plane) would also need the
    vertical axis, so the magnetometer is calibrated from the tumble (``magcal``) only.

    Returns
    -------
    list of TurntableMeasurement
        One per ``turn360_<axis>`` event, ``kind="turn360"``; ``rpm`` and ``rate_radps`` are the turn's mean
        speed.
    """
    name = label or f"360 deg turn of '{recording.tracksys}'"
    point = _only_point(recording)
    # A turn integrates the rate, and its rests give the offset: a clipped sample in either is a wrong angle.
    spans = (_event_spans(recording, lambda t: bool(_TURN360_RE.match(t)), "the turn")
             + _event_spans(recording, lambda t: t == "rest", "the rest"))
    check_saturation_spans(recording, point, "gyr", spans, name=recording_name(recording, label))
    recording = prepare_recording(recording)
    gyr = recording.vectors(point, "gyr").astype(np.float64)
    rest = event_mask(recording, lambda t: t == "rest")
    if rest.sum() < 2:
        raise CalibrationError(f"{name}: no 'rest' events; the turn's offset comes from the rests before and after it")
    bias = gyr[rest].mean(axis=0)
    events = [(float(o), float(d), str(t)) for o, d, t in zip(recording.events["onset"], recording.events["duration"],
                                                           recording.events["trial_type"])
              if isinstance(t, str) and _TURN360_RE.match(t)]
    if not events:
        raise CalibrationError(f"{name}: no event 'turn360_<axis>'")
    fs = recording.fs_hz
    out = []
    for number, (onset, duration, trial_type) in enumerate(events, start=1):
        start = int(np.searchsorted(recording.time, onset, side="left"))
        stop = int(np.searchsorted(recording.time, onset + duration, side="left"))
        if stop - start < 2:
            raise CalibrationError(f"{name}: event {trial_type} at {onset:.2f} s covers no sample")
        block = gyr[start:stop]
        if not np.all(np.isfinite(block)):
            raise CalibrationError(f"{name}: event {trial_type} at {onset:.2f} s holds missing gyro samples; a lost "
                                   f"sample is a lost angle")
        integral = (block - bias).sum(axis=0) / fs
        axis = int(np.argmax(np.abs(integral)))
        norm = float(np.linalg.norm(integral))
        if norm == 0 or abs(integral[axis]) < min_alignment * norm:
            raise CalibrationError(f"{name}: the turn {trial_type} at {onset:.2f} s is not about one sensor axis "
                                   f"(integrated {integral.tolist()}); turn the device flat on the table")
        labelled = "xyz".index(_TURN360_RE.match(trial_type).group(1))
        if axis != labelled:
            raise CalibrationError(f"{name}: event {trial_type} at {onset:.2f} s names axis {AXES[labelled]} but the "
                                   f"device turned about {AXES[axis]}")
        seconds = (stop - start) / fs
        out.append(TurntableMeasurement(
            label=f"{name} turn {number}", rpm=60.0 / seconds, rate_radps=2.0 * np.pi / seconds, axis=axis,
            direction=1 if integral[axis] > 0 else -1, spin_mean=block.mean(axis=0), rest_mean=bias,
            sensitivity=abs(float(integral[axis])) / (2.0 * np.pi), n_samples=stop - start, kind="turn360"))
    return out


def measure_turntable_run(recording, *, label: str | None = None, min_alignment: float = 0.99,
                          precision: float = 1e-3) -> TurntableMeasurement:
    """Eq. 25 for one turntable run: gyro output at constant speed minus the run's rests, on the spin axis.

    The sensor axis along the spin is the one carrying the rate; it must carry at least ``min_alignment`` of the
    rate's norm (within 8 deg of the spin axis), else the run does not calibrate a single axis.
    """
    name = label or f"turntable run of '{recording.tracksys}'"
    trial_type, rpm = turntable_speed_of(recording)
    point = _only_point(recording)
    spans = (_event_spans(recording, lambda t: t == trial_type, "the spin")
             + _event_spans(recording, lambda t: t == "rest", "the rest"))
    check_saturation_spans(recording, point, "gyr", spans, name=recording_name(recording, label))
    recording = prepare_recording(recording)
    gyr = recording.vectors(point, "gyr").astype(np.float64)
    spin = event_mask(recording, lambda t: t == trial_type)
    rest = event_mask(recording, lambda t: t == "rest")
    if rest.sum() < 2:
        raise CalibrationError(f"{name}: no 'rest' events; eq. 25 needs the gyro output at rest of the same run")
    rest_mean = gyr[rest].mean(axis=0)
    net = gyr[spin] - rest_mean
    mean = net.mean(axis=0)
    axis = int(np.argmax(np.abs(mean)))
    if abs(mean[axis]) < min_alignment * float(np.linalg.norm(mean)):
        raise CalibrationError(f"{name}: the spin axis is not along one sensor axis (rate {mean.tolist()}); "
                               f"eq. 25 calibrates one axis per run")
    direction = 1 if mean[axis] > 0 else -1
    run = turntable_run(net, recording.fs_hz, axis=axis, rpm=rpm, direction=direction, label=name,
                        precision=precision)
    sensitivity = float(turntable_gyro_scale(run.mean_output[axis], 0.0, run.rate_ideal_radps))
    return TurntableMeasurement(label=name, rpm=rpm, rate_radps=abs(run.rate_ideal_radps), axis=axis,
                                direction=direction, spin_mean=gyr[spin].mean(axis=0), rest_mean=rest_mean,
                                sensitivity=sensitivity, n_samples=run.n_samples)


# ----------------------------------------------------------------------------------------------------------------
# What the data of a calibration must be: within the ADC range, still in a static pose, long enough, one unit
# ----------------------------------------------------------------------------------------------------------------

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


def _probe_decoder(decode, payloads) -> tuple[np.ndarray, np.ndarray]:
    values = np.array([decode(payload) for payload in payloads], dtype=np.float64).reshape(-1, 3)
    # The innermost limits of the three axes (the Wii Remote's y and z lack their LSB): a count near either
    # is saturated on any axis.
    return np.full(3, values.min(axis=0).max()), np.full(3, values.max(axis=0).min())


@functools.lru_cache(maxsize=None)
def raw_count_limits(device: str, kind: str) -> tuple[np.ndarray, np.ndarray] | None:
    """``(lowest, highest)`` raw count (3,) that a device's decoder returns for one sensor; None when unknown.

    The limits are read from the device modules (:mod:`limbkit.devices`), the one place that knows each word:
    the decoder's output for a report whose bytes are all zeros and all ones is the word's range. Known: the PS
    Move accelerometer and gyro (signed 16-bit words), the Wii Remote's accelerometer (10-bit) and the MotionPlus
    gyro (14-bit). Devices delivering physical units (a phone, the MTx) have no raw limit here.
    """
    if device == "psmove" and kind in ("acc", "gyr"):
        from limbkit.devices import psmove

        length = psmove.INPUT_REPORT_LENGTH[psmove.ZCM1]

        def decode(byte):
            report = psmove.decode_input(bytes([psmove.INPUT_REPORT_ID]) + bytes([byte]) * (length - 1), psmove.ZCM1)
            return report.accel_frames if kind == "acc" else report.gyro_frames

        return _probe_decoder(decode, (0x00, 0xFF))
    if device == "wiimote" and kind == "acc":
        from limbkit.devices import wiimote

        def decode(byte):
            return wiimote.decode_input(bytes([wiimote.CORE_ACCEL]) + bytes([byte]) * 21).accel

        return _probe_decoder(decode, (0x00, 0xFF))
    if device == "wiimote" and kind == "gyr":
        from limbkit.devices import wiimote

        def decode(byte):
            frame = wiimote.decode_motionplus(bytes([byte] * 5 + [(byte & 0xFC) | 0x02]))
            return frame.yaw, frame.roll, frame.pitch

        return _probe_decoder(decode, (0x00, 0xFF))
    return None


def recording_name(recording, label: str | None = None) -> str:
    """How messages name a recording: ``label`` (a file name, a turntable run) or its tracksys and task."""
    if label:
        return f"recording '{label}'"
    task = recording.meta.get("TaskName")
    return f"recording '{recording.tracksys}'" + (f" (task {task})" if task else "")


def _device_of(recording) -> str:
    return str((recording.meta.get("limbkit") or {}).get("device", ""))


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
    limits = raw_count_limits(_device_of(recording), kind)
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
    a slow drift or a motion over part of the block hardly moves it."""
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
    per_pose = np.array([_robust_sigma(values[s.start:s.stop]) for s in poses.values()])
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
        block = values[segment.start:segment.stop]
        finite = np.all(np.isfinite(block), axis=1)
        guard = min(int(round(SETTLE_S * fs_hz)), len(block) // 4)
        first = guard
        block = block[guard:len(block) - guard]
        block = block[finite[guard:len(finite) - guard]]
        if len(block) == 0:
            continue
        w = min(window, len(block))
        sums = np.cumsum(np.vstack([np.zeros((1, 3)), block]), axis=0)
        departure = np.abs((sums[w:] - sums[:-w]) / w - np.median(block, axis=0))
        threshold = STILL_SIGMAS * sigma / math.sqrt(w) + step
        excess = departure / np.where(threshold > 0, threshold, np.inf)
        axis = int(np.argmax(excess.max(axis=0)))
        out[label] = {"ratio": float(excess[:, axis].max()), "axis": axis,
                      "sample": segment.start + first + int(np.argmax(excess[:, axis])),
                      "departure": float(departure[:, axis].max()), "sigma": float(sigma[axis]), "window_s": w / fs_hz}
    return out


def check_static_poses(values: np.ndarray, poses: Mapping[str, Segment], fs_hz: float, *, kind: str,
                       name: str) -> None:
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
    one_g = np.array([abs(poses[f"{a}_up"].mean_acc[i] - poses[f"{a}_down"].mean_acc[i]) / 2.0
                      for i, a in enumerate(AXES)])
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
    return units, _device_of(recording) or None, kind == "gyr" and has_range_flags(recording, point)


def _describe_convention(convention: tuple[str, str | None, bool]) -> str:
    units, device, switched = convention
    text = f"{device} counts" if device and units == "count" else units
    return text + (" with range flags (MotionPlus)" if switched else "")


def check_same_units(reference, reference_name: str, other, other_name: str, kinds: Sequence[str]) -> None:
    """Refuse recordings of one unit whose raw sensor channels are in different units or conventions.

    Two conventions agree when their units and range switching agree and their devices do (a recording that does
    not say its device agrees with any).
    """
    point, other_point = _only_point(reference), _only_point(other)
    for kind in kinds:
        if f"{point}_{kind}_x" not in reference.samples.columns or \
                f"{other_point}_{kind}_x" not in other.samples.columns:
            continue
        ours, theirs = unit_convention(reference, point, kind), unit_convention(other, other_point, kind)
        same_device = ours[1] is None or theirs[1] is None or ours[1] == theirs[1]
        if ours[0] != theirs[0] or ours[2] != theirs[2] or not same_device:
            raise CalibrationError(
                f"{other_name}: channel '{other_point}_{kind}_x' is in {_describe_convention(theirs)!r} but "
                f"{reference_name} has '{point}_{kind}_x' in {_describe_convention(ours)!r}; one calibration cannot "
                f"combine them: record every calibration session of the unit in the same raw units"
            )


# ----------------------------------------------------------------------------------------------------------------
# One device
# ----------------------------------------------------------------------------------------------------------------

def _centre(values: np.ndarray) -> np.ndarray:
    finite = values[np.all(np.isfinite(values), axis=1)]
    return (np.percentile(finite, 1.0, axis=0) + np.percentile(finite, 99.0, axis=0)) / 2.0


def _shift(segment: Segment, acc_shift: np.ndarray) -> Segment:
    return replace(segment, mean_acc=segment.mean_acc + acc_shift)


def acquisition_date(raw_root: Path | None, entry: RecordingEntry | None) -> str | None:
    """``YYYY-MM-DD`` of a recording from its ``*_scans.tsv`` (None when unknown)."""
    if raw_root is None or entry is None:
        return None
    parts = Path(entry.relative).parts
    scans = Path(raw_root).joinpath(*parts[:-2]) / f"{'_'.join(parts[:-2])}_scans.tsv"
    if not scans.exists():
        return None
    lines = scans.read_text(encoding="utf-8").splitlines()
    header = lines[0].split("\t") if lines else []
    if "filename" not in header or "acq_time" not in header:
        return None
    wanted = "/".join(parts[-2:])
    for line in lines[1:]:
        cells = line.split("\t")
        if len(cells) == len(header) and cells[header.index("filename")] == wanted:
            match = re.match(r"^(\d{4}-\d{2}-\d{2})T", cells[header.index("acq_time")])
            return match.group(1) if match else None
    return None


@dataclass(frozen=True, eq=False)
class SixPosition:
    """What a six-position recording gives (:func:`six_position`).

    Attributes
    ----------
    acc : SensorCalibration
        The accelerometer calibration of the chosen method (eq. 17-19, or Ferraris).
    acc_directions : SensorCalibration
        The Ferraris 3 x 3 accelerometer calibration, whatever the method: the gyro scale from the moves needs
        the directions of gravity, and the diagonal model leaves the cross-axis error in them (the Wii Remote's
        ADXL330 has up to 1 %, i.e. 0.6 deg).
    offset : GyroOffset
        Gyro offset, paper eq. 20.
    poses : dict of Segment
        The six faces (raw means).
    static : tuple of Segment
        Every static segment found (raw means), for the moves between them.
    acc_units, gyr_units : str
        Raw units (``deg/s`` for a decoded MotionPlus).
    fs_hz : float
    """

    acc: SensorCalibration
    acc_directions: SensorCalibration
    offset: object
    poses: Mapping[str, Segment]
    static: tuple
    acc_units: str
    gyr_units: str
    fs_hz: float
    method: str = "paper"


def six_position(recording, *, method: str = "paper", name: str | None = None) -> SixPosition:
    """Accelerometer calibration and gyro offset (eq. 20) from a raw six-position recording.

    The faces are taken from the events when they name all six (``pose_x_up`` ...), else detected
    (:func:`~limbkit.calibration.transitions.detect_static_quantised`); every static segment is kept for the
    gyro scale from the moves.

    The data must support the calibration, else a CalibrationError names the recording (``name``, default its
    tracksys and task), the pose or move and the axis: no raw count at the device's ADC limits in a pose, a static
    segment or a move between them (:func:`check_saturation_spans`), no motion during a pose
    (:func:`check_static_poses`), every pose long enough for the precision of its mean
    (:func:`check_pose_lengths`, :func:`check_pose_precision`).
    """
    if method not in METHODS:
        raise CalibrationError(f"method must be one of {METHODS}, got {method!r}")
    name = name or recording_name(recording)
    raw = recording
    recording = prepare_recording(recording)
    point = _only_point(recording)
    acc = recording.vectors(point, "acc").astype(np.float64)
    gyr = recording.vectors(point, "gyr").astype(np.float64)
    acc_units = raw_units_of(recording, point, "acc")
    gyr_units = raw_units_of(recording, point, "gyr")
    fs = recording.fs_hz
    centre = _centre(acc)
    centred = acc - centre
    static = detect_static_quantised(gyr, centred, fs)
    ranges = ranges_from_events(recording.events, fs, time=recording.time) if len(recording.events) else {}
    if all(pose in ranges for pose in POSES):
        pose_ranges = {p: ranges[p] for p in POSES}
        check_pose_lengths(pose_ranges, name=name)
        _check_six_position_saturation(raw, point, pose_ranges, static, name)
        poses = six_position_segments(gyr, centred, fs, ranges=pose_ranges)
    else:
        poses = six_position_segments(gyr, centred, fs, segments=static)
        _check_six_position_saturation(raw, point, {label: (s.start, s.stop) for label, s in poses.items()},
                                       static, name)
    check_static_poses(gyr, poses, fs, kind="gyr", name=name)
    check_static_poses(acc, poses, fs, kind="acc", name=name)
    check_pose_precision(centred, poses, fs, name=name)
    full = ferraris_accel(poses, input_units=acc_units)
    chosen = six_position_accel(poses, input_units=acc_units) if method == "paper" else full
    return SixPosition(
        acc=replace(chosen, bias=chosen.bias + centre),
        acc_directions=replace(full, bias=full.bias + centre),
        offset=gyro_offset(poses),
        poses={label: _shift(segment, centre) for label, segment in poses.items()},
        static=tuple(_shift(segment, centre) for segment in static),
        acc_units=acc_units, gyr_units=gyr_units, fs_hz=fs, method=method)


def _check_six_position_saturation(raw, point: str, poses: Mapping[str, tuple[int, int]], static, name: str) -> None:
    """:func:`check_saturation_spans` over what the six-position fit uses: the poses and the static segments (both
    sensors), and the moves between consecutive static segments (the gyro, integrated by the gravity matching)."""
    spans = [(f"pose {label}", start, stop) for label, (start, stop) in poses.items()]
    spans += [(f"the static segment near {s.nearest_pose}", s.start, s.stop) for s in static]
    ordered = sorted(static, key=lambda s: s.start)
    moves = [(f"the move from {a.nearest_pose} to {b.nearest_pose}", a.stop, b.start)
             for a, b in zip(ordered[:-1], ordered[1:]) if b.start > a.stop]
    check_saturation_spans(raw, point, "acc", spans, name=name)
    check_saturation_spans(raw, point, "gyr", spans + moves, name=name)


def _event_spans(recording, predicate, what: str) -> list[tuple[str, int, int]]:
    """``(what trial_type, start, stop)`` of the events whose trial type satisfies ``predicate``."""
    time = recording.time
    spans = []
    for onset, duration, trial_type in zip(recording.events.get("onset", []), recording.events.get("duration", []),
                                           recording.events.get("trial_type", [])):
        if isinstance(trial_type, str) and predicate(trial_type):
            start = int(np.searchsorted(time, float(onset), side="left"))
            stop = int(np.searchsorted(time, float(onset) + float(duration), side="left"))
            spans.append((f"{what} '{trial_type}' at {float(onset):.2f} s", start, stop))
    return spans


def gyro_calibration(sixpos, turntable_runs: Sequence[TurntableMeasurement], found: SixPosition) -> SensorCalibration:
    """The gyro: offset (eq. 20), eq. 25 sensitivities of the turntable axes, gravity matching for the others.

    With ``found.method == "misalignment"`` the result is expressed in the Ferraris accelerometer's (housing)
    frame: ``matrix = F diag(scale)`` with ``F`` the rotation between the gyro axes and that frame fitted with the
    gravity matching, so that both sensors of the calibrated recording share one frame. Otherwise it is diagonal,
    in the gyro's own axes (as the paper's per-axis accelerometer model is in the accelerometer's).

    Parameters
    ----------
    sixpos : Recording
        The raw six-position recording.
    turntable_runs : sequence of TurntableMeasurement
        The unit's turntable runs (:func:`measure_turntable_run`), possibly none.
    found : SixPosition
        :func:`six_position` of the same recording.
    """
    sixpos = prepare_recording(sixpos)
    point = _only_point(sixpos)
    gyr = sixpos.vectors(point, "gyr").astype(np.float64)
    offset, gyr_units = found.offset, found.gyr_units
    by_axis: dict[int, list[TurntableMeasurement]] = {}
    for run in turntable_runs:
        by_axis.setdefault(run.axis, []).append(run)
    fixed = {axis: float(np.mean([r.sensitivity for r in runs])) for axis, runs in by_axis.items()}
    residuals = {
        "offset_standard_error": offset.standard_error.tolist(),
        "offset_spread_over_poses": offset.spread.tolist(),
        "offset_units": gyr_units,
        "offset_n_samples": offset.n_samples,
    }
    frame = np.eye(3)
    if len(fixed) < 3:
        try:
            nominal = unit_factor("gyr", gyr_units)
            matched = gravity_matching_gyro(gyr, sixpos.fs_hz, found.static, found.acc_directions,
                                            bias=offset.offset, fixed_sensitivity=fixed, input_units=gyr_units,
                                            initial_si_per_unit=nominal,
                                            express_in_accelerometer_frame=found.method == "misalignment")
        except CalibrationError as exc:
            raise CalibrationError(f"gyro axes {', '.join(AXES[a] for a in range(3) if a not in fixed)} have no "
                                   f"turntable run and the six-position moves do not calibrate them: {exc}") from None
        scale = 1.0 / matched.sensitivity
        if matched.model == "misalignment":
            frame = matched.matrix @ np.diag(1.0 / scale)
        residuals.update(matched.residuals)
        moved = [AXES[a] for a in range(3) if a not in fixed]
        method = (f"offset paper eq. 20; scale of axis {', '.join(moved)} by gravity matching over the "
                  f"six-position moves (Tedaldi et al. 2014, beyond the paper: no turntable run about "
                  f"{'it' if len(moved) == 1 else 'them'})")
    else:
        scale = np.zeros(3)
        method = "offset paper eq. 20"
    for axis, sensitivity in fixed.items():
        scale[axis] = 1.0 / sensitivity
    turned = sorted({r.axis for r in turntable_runs if r.kind == "turntable"})
    by_hand = sorted({r.axis for r in turntable_runs if r.kind == "turn360"})
    if turned:
        method += (f"; scale of axis {', '.join(AXES[a] for a in turned)} from turntable runs, paper eq. 25 "
                   f"(each run's offset from its own rests)")
    if by_hand:
        method += (f"; scale of axis {', '.join(AXES[a] for a in by_hand)} from 360 deg turns on a table (rate "
                   f"integrated over the turn = 2 pi, offset from the rests around it)")
    if fixed:
        residuals["turntable_sensitivity_per_radps"] = {r.label: r.sensitivity for runs in by_axis.values()
                                                        for r in runs}
    if found.method == "misalignment" and len(fixed) < 3:
        sensor = SensorCalibration(kind="gyr", model="misalignment", input_units=gyr_units, output_units="rad/s",
                                   method=method + "; expressed in the Ferraris accelerometer's frame by the rotation "
                                                   "fitted with the gravity matching",
                                   matrix=frame @ np.diag(scale), bias=offset.offset, residuals=residuals)
    else:
        sensor = diagonal_sensor("gyr", scale, offset.offset, input_units=gyr_units, method=method,
                                 residuals=residuals)
    if turntable_runs:
        rates = {r.label: float(np.linalg.norm(sensor.apply(r.spin_mean))) for r in turntable_runs}
        sensor = replace(sensor, residuals={**sensor.residuals, "turntable_rate_radps": rates,
                                            "turntable_nominal_rate_radps": {r.label: r.rate_radps
                                                                             for r in turntable_runs}})
    return sensor


def magnetometer_calibration(recording) -> SensorCalibration:
    """Hard and soft iron by an ellipsoid fit over a magnetometer calibration recording, output |B| = 1.

    The ellipsoid's symmetric transform cannot reverse an axis, so each axis's sign comes from the poses that
    point it north and south (events ``mag_<axis>_north`` / ``mag_<axis>_south``): pointing north, the
    calibrated axis must read the positive horizontal field. Residuals (``a.u.``): the field-norm errors over the
    tumble (events ``tumble``; all samples without them) and, beside them, those of the diagonal (axis-aligned)
    model fitted to the same samples, the model of the paper's eq. 23-24.
    """
    point = _only_point(recording)
    mag = recording.vectors(point, "mag").astype(np.float64)
    units = raw_units_of(recording, point, "mag")
    finite = np.all(np.isfinite(mag), axis=1)
    if finite.sum() < 10:
        raise CalibrationError(f"recording '{recording.tracksys}': fewer than 10 finite magnetometer samples")
    fit = fit_ellipsoid(mag[finite])
    signs = np.ones(3)
    notes = []
    for axis, name in enumerate(AXES):
        north = event_mask(recording, lambda t, n=name: t == f"mag_{n}_north") & finite
        south = event_mask(recording, lambda t, n=name: t == f"mag_{n}_south") & finite
        if north.sum() == 0 or south.sum() == 0:
            notes.append(f"axis {name}: no mag_{name}_north/south poses, its sign is assumed as wired")
            continue
        reading = (fit.transform @ (mag[north].mean(axis=0) - fit.center))[axis] - (
            fit.transform @ (mag[south].mean(axis=0) - fit.center))[axis]
        if reading < 0:
            signs[axis] = -1.0
    tumble = event_mask(recording, lambda t: t == "tumble") & finite
    evaluate = tumble if tumble.sum() >= 10 else finite
    matrix = np.diag(signs) @ fit.transform
    reversed_axes = [AXES[a] for a in range(3) if signs[a] < 0]
    method = (f"ellipsoid fit (Li and Griffiths 2004) to {int(finite.sum())} samples, hard and soft iron, "
              f"normalised to |B| = 1"
              + (f"; raw axis {', '.join(reversed_axes)} reads against the field and is reversed (found from the "
                 f"north/south poses)" if reversed_axes else ""))
    sensor = SensorCalibration(kind="mag", model="ellipsoid", method=method, matrix=matrix, bias=fit.center,
                               input_units=units, output_units="a.u.")
    diagonal = magnetometer_axis_aligned(mag[finite], input_units=units)
    residuals = {f"{key}": value for key, value in field_norm_errors(sensor.apply(mag[evaluate])).items()}
    residuals.update({f"diagonal_model_{key}": value
                      for key, value in field_norm_errors(diagonal.apply(mag[evaluate])).items()})
    residuals.update({"evaluated_on": "tumble" if evaluate is tumble else "all samples",
                      "n_evaluated": int(evaluate.sum()), "axis_signs": signs.tolist(), "notes": notes,
                      "radii_input_units": fit.radii.tolist()})
    return replace(sensor, residuals=residuals)


def calibrate_unit(
    sixpos,
    *,
    turntable: Iterable = (),
    magcal=None,
    method: str = "paper",
    device_id: str | None = None,
    date: str | None = None,
    source_recording: str | None = None,
    turn360: Iterable = (),
) -> Calibration:
    """The calibration of one device from its six-position, turntable and magnetometer recordings.

    Parameters
    ----------
    sixpos : Recording
        The raw six-position recording (accelerometer, gyro offset, gyro scale of axes without a turntable run).
    turntable : iterable of Recording or (label, Recording)
        Raw turntable runs of the same unit (eq. 25 on the axis along the spin).
    magcal : Recording, optional
        Raw magnetometer calibration recording. Without it a magnetometer in raw units is left uncalibrated
        (no ``mag`` sensor in the calibration) and the calibration's warnings say so
        (:data:`~limbkit.calibration.factory.MAG_UNCALIBRATED_WARNING`).
    method : {"paper", "misalignment"}
        Accelerometer model: eq. 17-19 (diagonal) or Ferraris (3 x 3). The gyro is diagonal either way (the
        six-position moves cannot determine its cross-axis terms); the magnetometer is an ellipsoid either way.
    device_id : str, optional
        Default: the six-position recording's (:func:`device_id_of`).
    date : str, optional
        ISO date of the calibration; default today.
    source_recording : str, optional
        File name of the six-position recording, for the file's provenance.
    turn360 : iterable of Recording or (label, Recording)
        Raw recordings of 360 deg turns on a table (:func:`measure_turn360`): the gyro scale of the vertical axis.

    Returns
    -------
    Calibration
    """
    device_id = device_id or device_id_of(sixpos.meta, sixpos.tracksys)
    sixpos_name = recording_name(sixpos, source_recording)
    turntable, turn360 = list(turntable), list(turn360)
    # Every recording's raw units must be those of the six-position recording, before anything is computed.
    for what, items in (("turntable run", turntable), ("360 deg turn", turn360)):
        for item in items:
            label, recording = item if isinstance(item, tuple) else (None, item)
            if device_id_of(recording.meta, recording.tracksys) != device_id:
                raise CalibrationError(f"{what} '{label or recording.tracksys}' is from device "
                                       f"{device_id_of(recording.meta, recording.tracksys)!r}, not {device_id!r}")
            check_same_units(sixpos, sixpos_name, recording, recording_name(recording, label), ("gyr",))
    if magcal is not None:
        if device_id_of(magcal.meta, magcal.tracksys) != device_id:
            raise CalibrationError(f"magnetometer recording '{magcal.tracksys}' is from device "
                                   f"{device_id_of(magcal.meta, magcal.tracksys)!r}, not {device_id!r}")
        check_same_units(sixpos, sixpos_name, magcal, recording_name(magcal), ("mag",))
    found = six_position(sixpos, method=method, name=sixpos_name)
    runs = []
    for item in turntable:
        label, recording = item if isinstance(item, tuple) else (None, item)
        if device_id_of(recording.meta, recording.tracksys) != device_id:
            raise CalibrationError(f"turntable run '{label or recording.tracksys}' is from device "
                                   f"{device_id_of(recording.meta, recording.tracksys)!r}, not {device_id!r}")
        runs.append(measure_turntable_run(recording, label=label))
    for item in turn360:
        label, recording = item if isinstance(item, tuple) else (None, item)
        if device_id_of(recording.meta, recording.tracksys) != device_id:
            raise CalibrationError(f"360 deg turn '{label or recording.tracksys}' is from device "
                                   f"{device_id_of(recording.meta, recording.tracksys)!r}, not {device_id!r}")
        runs.extend(measure_turn360(recording, label=label))
    sensors = {"acc": found.acc, "gyr": gyro_calibration(sixpos, runs, found)}
    point = _only_point(sixpos)
    has_raw_mag = f"{point}_mag_x" in sixpos.samples.columns and raw_units_of(sixpos, point, "mag") not in ("a.u.",)
    if magcal is not None:
        if device_id_of(magcal.meta, magcal.tracksys) != device_id:
            raise CalibrationError(f"magnetometer recording '{magcal.tracksys}' is from device "
                                   f"{device_id_of(magcal.meta, magcal.tracksys)!r}, not {device_id!r}")
        sensors["mag"] = magnetometer_calibration(magcal)
    model = str(sixpos.meta.get("ManufacturersModelName") or (sixpos.meta.get("limbkit") or {}).get("device", ""))
    segments = {label: (s.start, s.stop) for label, s in found.poses.items()}
    warnings = tuple(sensors["mag"].residuals.get("notes", ())) if "mag" in sensors else ()
    if "mag" not in sensors and has_raw_mag:
        from limbkit.calibration.factory import MAG_UNCALIBRATED_WARNING

        warnings += (MAG_UNCALIBRATED_WARNING,)
    return Calibration(device_id=device_id, device_model=model, date=date or _today(), method=method,
                       sensors=sensors, source_recording=source_recording, g_mps2=GRAVITY_MPS2, segments=segments,
                       warnings=warnings)


def _today() -> str:
    import datetime as _dt

    return _dt.date.today().isoformat()


def apply_calibration(calibration: Calibration, recording):
    """A raw recording of the device in SI units: decoded (:func:`prepare_recording`), then calibrated.

    The channel descriptions of the converted channels say what was done; ``meta["limbkit"]["device_id"]`` is
    set from :func:`device_id_of` when the sidecar has none.
    """
    import copy

    from limbkit.calibration.factory import FACTORY_METHOD

    meta = copy.deepcopy(recording.meta)
    meta.setdefault("limbkit", {}).setdefault("device_id", device_id_of(recording.meta, recording.tracksys))
    prepared = prepare_recording(replace(recording, meta=meta))
    uncalibrated = uncalibrated_kinds(calibration, prepared)
    # Only a magnetometer may stay raw (no magnetometer recording); any other raw sensor is refused by apply().
    calibrated = calibration.apply(prepared, allow_partial=uncalibrated == ["mag"])
    factory = calibration.method == FACTORY_METHOD
    channels = calibrated.channels.copy()
    if "description" in channels.columns:
        table = recording.channels
        raws = table["raw_units"].tolist() if "raw_units" in table.columns else ["n/a"] * len(table)
        raw_units = {name: raw if raw != "n/a" else units for name, units, raw in
                     zip(table["name"], table["units"], raws)}
        column = channels.columns.get_loc("description")
        for row, (name, kind_type) in enumerate(zip(channels["name"], channels["type"])):
            kind = str(name).split("_")[1] if str(name).count("_") >= 2 else ""
            if kind in calibration.sensors and kind_type in ("ACCEL", "GYRO", "MAGN"):
                units = channels.iloc[row, channels.columns.get_loc("units")]
                source = (f"the device's factory calibration, {calibration.sensors[kind].method[len('factory calibration: '):]}; "
                          if factory else "")
                channels.iloc[row, column] = (f"calibrated to {units} by limbkit ({source}calibration "
                                              f"{calibration.calibration_id}) from: {channels.iloc[row, column]} "
                                              f"[{raw_units.get(name, 'n/a')}]")
            elif kind in uncalibrated and kind_type == "MAGN":
                channels.iloc[row, column] = (f"NOT calibrated (no magnetometer calibration recording; raw "
                                              f"{raw_units.get(name, 'n/a')}): {channels.iloc[row, column]}")
    calibrated = replace(calibrated, channels=channels)
    if factory:
        calibrated.meta["limbkit"]["calibration_source"] = "factory"
    if uncalibrated:
        calibrated.meta["limbkit"]["uncalibrated_sensors"] = {
            kind: "no magnetometer calibration recording: channels left in raw device units" for kind in uncalibrated}
    calibrated.meta["limbkit"]["calibration_file"] = f"{CALIBRATION_FOLDER}/{calibration_file_name(calibration)}"
    return calibrated


def uncalibrated_kinds(calibration: Calibration, recording) -> list[str]:
    """Sensor kinds (``acc``, ``gyr``, ``mag``) with raw-unit channels in ``recording`` that ``calibration`` lacks."""
    channels = recording.channels
    if "raw_units" not in channels.columns:
        return []
    kinds = []
    for name, kind_type, units, raw in zip(channels["name"], channels["type"], channels["units"],
                                           channels["raw_units"]):
        kind = str(name).split("_")[1] if str(name).count("_") >= 2 else ""
        if kind_type in ("ACCEL", "GYRO", "MAGN") and units == "n/a" and raw != "n/a" and \
                kind not in calibration.sensors and kind not in kinds:
            kinds.append(kind)
    return kinds


def calibration_file_name(calibration: Calibration | str) -> str:
    """``<device id with only letters and digits>.json``."""
    device_id = calibration.device_id if isinstance(calibration, Calibration) else str(calibration)
    return (re.sub(r"[^0-9A-Za-z]+", "", device_id) or "device") + ".json"


def gyro_offset_check(recording) -> dict:
    """The static gyro offset (eq. 20) and face |acc| of a factory-calibrated device's six-position recording.

    A check only: it is the turn-on bias of that power-up (for the MTx up to about 1 deg/s, its bias stability),
    which changes at every power-up, so it is reported and not applied.
    """
    point = _only_point(recording)
    gyr = recording.vectors(point, "gyr").astype(np.float64)
    acc = recording.vectors(point, "acc").astype(np.float64)
    ranges = ranges_from_events(recording.events, recording.fs_hz, time=recording.time)
    poses = six_position_segments(gyr, acc, recording.fs_hz, ranges={p: ranges[p] for p in POSES})
    offset = gyro_offset(poses)
    norms = {pose: float(np.linalg.norm(s.mean_acc)) for pose, s in poses.items()}
    return {
        "gyro_offset_radps": offset.offset.tolist(),
        "gyro_offset_deg_s": np.degrees(offset.offset).tolist(),
        "gyro_offset_standard_error_radps": offset.standard_error.tolist(),
        "face_norm_mps2": norms,
        "face_norm_max_error_mps2": max(abs(n - GRAVITY_MPS2) for n in norms.values()),
        "applied": False,
    }


# ----------------------------------------------------------------------------------------------------------------
# The dataset
# ----------------------------------------------------------------------------------------------------------------

def _sha256(path: Path) -> str:
    from limbkit.manifest import sha256_file

    return sha256_file(path)


def _input_digests(root: Path, entries: Sequence[RecordingEntry]) -> dict[str, str]:
    out = {}
    for entry in entries:
        for path in recording_files(entry.path):
            out[path.relative_to(root).as_posix()] = _sha256(path)
    return dict(sorted(out.items()))


@dataclass
class CalibrateReport:
    """What :func:`calibrate_dataset` did.

    Attributes
    ----------
    out : Path
    calibrations : dict
        ``device_id -> calibration file`` (relative to ``out``).
    computed, reused : list of str
        Device ids whose calibration was computed now / taken from the previous run.
    written, skipped : list of str
        Recordings (relative motion paths) written now / unchanged since the previous run.
    removed : list of str
        Outputs of recordings no longer in the raw dataset.
    actions : dict
        ``tracksys -> action`` (``calibrate``, ``pass-through``, ``copy``).
    """

    out: Path
    calibrations: dict = field(default_factory=dict)
    computed: list = field(default_factory=list)
    reused: list = field(default_factory=list)
    written: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    removed: list = field(default_factory=list)
    actions: dict = field(default_factory=dict)
    sources: dict = field(default_factory=dict)
    """``device_id -> what its calibration is from`` (a calibration session, or the factory calibration)."""
    warnings: list = field(default_factory=list)
    """``<tracksys>: <warning>`` of every calibration (an uncalibrated magnetometer, a factory fallback ...)."""

    def format(self) -> str:
        """One line per kind of work, then one per factory calibration and per warning."""
        lines = [f"{self.out}: {len(self.calibrations)} calibration(s) ({len(self.computed)} computed, "
                 f"{len(self.reused)} unchanged); {len(self.written)} recording(s) written, {len(self.skipped)} "
                 f"unchanged" + (f", {len(self.removed)} removed" if self.removed else "")]
        lines += [f"{device}: calibrated from {source}" for device, source in sorted(self.sources.items())
                  if source.startswith("the device's factory")]
        lines += [f"warning: {warning}" for warning in self.warnings]
        return "\n".join(lines)


def _calibrate_unit_job(raw_root: str, unit: DeviceUnit, method: str) -> tuple[str, str, dict]:
    """Worker: compute one unit's calibration; returns (device_id, calibration JSON, check)."""
    from limbkit.recording import read_recording

    root = Path(raw_root)
    sixpos_entry = unit.sixpos
    if unit.action == "pass-through":
        check = {}
        if sixpos_entry is not None:
            try:
                check = gyro_offset_check(read_recording(sixpos_entry.path))
            except CalibrationError as exc:
                check = {"error": str(exc)}
            check["source_recording"] = sixpos_entry.path.name
        return unit.device_id, "", check
    name = f"device {unit.device_id!r} (tracksys '{unit.tracksys}')"
    try:
        found = find_six_position(unit)
        if found is None:
            calibration = _factory_fallback(root, unit)
            if calibration is None:
                raise CalibrationError(
                    f"no six-position recording (events naming the faces pose_x_up ... pose_z_down, a task label "
                    f"{'/'.join(SIXPOS_TASKS[:2])}, or a recording that rests on all six faces) among "
                    f"{sorted(r.path.name for r in unit.recordings)}, and no factory calibration in their sidecars "
                    f"(limbkit.device_info of a PS Move or Wii Remote recorded by 'limbkit record')")
            return unit.device_id, calibration.to_json(), {}
        sixpos_entry, sixpos = found
        turntable = [(f"{e.task} run {e.run}" if e.run is not None else e.task, read_recording(e.path))
                     for e in unit.turntable]
        turn360 = [(e.path.name, read_recording(e.path)) for e in unit.turn360 if e is not sixpos_entry]
        magcal = read_recording(unit.magcal.path) if unit.magcal is not None else None
        calibration = calibrate_unit(sixpos, turntable=turntable, magcal=magcal, method=method,
                                     device_id=unit.device_id, date=acquisition_date(root, sixpos_entry),
                                     source_recording=sixpos_entry.path.name, turn360=turn360)
    except CalibrationError as exc:
        raise CalibrationError(f"{name}: {exc}") from None
    return unit.device_id, calibration.to_json(), {}


def find_six_position(unit: DeviceUnit):
    """``(entry, Recording)`` of the unit's six-position recording, or None when it has none.

    In this order: the recording whose events name the six faces; else the first whose task label says
    six-position (:data:`SIXPOS_TASKS`), whose faces are then detected from the data -- a face missing there is an
    error naming the face(s) and the file; else the first other recording (not a magnetometer, turntable or
    360 deg turn recording) that rests on all six faces.
    """
    from limbkit.recording import read_recording

    if unit.sixpos is not None:
        return unit.sixpos, read_recording(unit.sixpos.path)
    special = {e.relative for e in ([unit.magcal] if unit.magcal else []) + unit.turntable + unit.turn360}
    by_task = [e for e in unit.sixpos_by_task if e.relative not in special]
    if by_task:
        entry = by_task[0]
        recording = read_recording(entry.path)
        try:
            six_position(recording)
        except CalibrationError as exc:
            raise CalibrationError(f"{entry.relative}: six-position recording (task '{entry.task}'): {exc}") from None
        return entry, recording
    for entry in sorted(unit.recordings, key=lambda r: r.relative):
        if entry.relative in special or entry.action != "calibrate":
            continue
        recording = read_recording(entry.path)
        try:
            six_position(recording)
        except CalibrationError:
            continue
        return entry, recording
    return None


def _factory_fallback(root: Path, unit: DeviceUnit) -> Calibration | None:
    """The unit's factory calibration from the first of its recordings whose sidecar holds it, or None."""
    from limbkit.calibration.factory import factory_calibration, has_factory_calibration
    from limbkit.recording import read_recording

    for entry in sorted(unit.recordings, key=lambda r: r.relative):
        json_path = entry.path.with_name(_stem_of(entry.path) + "_motion.json")
        meta = json.loads(json_path.read_text(encoding="utf-8"))
        if not has_factory_calibration(meta, unit.device):
            continue
        recording = read_recording(entry.path)
        point = _only_point(recording)
        names = set(recording.samples.columns)
        has_gyro = f"{point}_gyr_x" in names
        has_raw_mag = f"{point}_mag_x" in names and raw_units_of(recording, point, "mag") not in ("a.u.", "uT")
        relative = json_path.relative_to(root).as_posix()
        return factory_calibration(meta, unit.device, device_id=unit.device_id,
                                   date=acquisition_date(root, entry) or _today(), where=relative,
                                   has_gyro=has_gyro, has_raw_mag=has_raw_mag, source_recording=entry.path.name)
    return None


def _write_recording_job(raw_root: str, out_root: str, relative: str, action: str,
                         calibration_path: str | None) -> dict[str, str]:
    """Worker: write one recording of the derivative; returns ``relative output path -> sha256``."""
    from limbkit.recording import read_recording, write_recording

    raw = Path(raw_root) / relative
    target_dir = Path(out_root) / Path(relative).parent
    target_dir.mkdir(parents=True, exist_ok=True)
    written = []
    if action in ("copy", "pass-through"):
        for path in recording_files(raw):
            target = target_dir / path.name
            shutil.copyfile(path, target)
            written.append(target)
    else:
        calibration = Calibration.load(calibration_path)
        recording = read_recording(raw)
        try:
            calibrated = apply_calibration(calibration, recording)
        except CalibrationError as exc:
            raise CalibrationError(f"{relative}: {exc}") from None
        written = write_recording(calibrated, target_dir, _stem_of(raw))
    return {p.relative_to(out_root).as_posix(): _sha256(p) for p in written}


def _write_json(path: Path, document) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(document, indent=2, sort_keys=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def _run(jobs: int, function, argument_lists: Sequence[tuple], progress: bool, description: str) -> list:
    from tqdm import tqdm

    results = [None] * len(argument_lists)
    if not argument_lists:
        return results
    with tqdm(total=len(argument_lists), desc=description, unit="item", disable=not progress) as bar:
        if jobs <= 1 or len(argument_lists) == 1:
            for index, arguments in enumerate(argument_lists):
                results[index] = function(*arguments)
                bar.update()
            return results
        with ProcessPoolExecutor(max_workers=min(jobs, len(argument_lists))) as pool:
            futures = {pool.submit(function, *arguments): index for index, arguments in enumerate(argument_lists)}
            from concurrent.futures import as_completed

            for future in as_completed(futures):
                results[futures[future]] = future.result()
                bar.update()
    return results


_README = """# {name}

A BIDS derivative of the raw dataset `{source}`, written by `limbkit calibrate` (limbkit {version},
method `{method}`). Every recording of the raw dataset is here, under the same name:

- **calibrated**: recordings of low-cost devices in raw units (PS Move, Wii Remote, phone), converted to SI
  (m/s^2, rad/s, magnetometer normalised to |B| = 1, `a.u.`) with the calibration of their unit, in
  `{folder}/<device>.json` (schema `limbkit-calibration`; the model is `si = matrix @ (raw - bias)`).
  Wii MotionPlus gyro counts are first decoded with their range flags to nominal deg/s (Linux `hid-wiimote`
  constants), which is what their calibration converts.
- **passed through**: factory-calibrated devices (Xsens MTx), copied unchanged; their static gyro offset over
  the six-position recording is in `{folder}/checks.json` (a check, not applied: it is the turn-on bias of that
  power-up).
- **copied**: the ground truth (`tracksys-truth`), SI already.

`{folder}/devices.tsv` lists the units and what was done with each. Calibration of a unit:

- accelerometer: the six faces of the six-position recording; {acc_method};
- gyro offset: the same faces (paper eq. 20);
- gyro scale: the axis along the turntable's spin from the turntable runs (paper eq. 25, each run's offset from
  its own rests, 33.3 rpm taken as 33 1/3 rpm); the other axes from the moves between the six poses (gravity
  matching, Tedaldi et al. 2014);
- magnetometer: hard and soft iron from an ellipsoid fit (Li and Griffiths 2004) over the magnetometer
  recording, each axis's sign from the poses pointing it north and south.

The gyro offset is that of the six-position recording's power-up; recordings made after another power-up carry
their own turn-on bias (for the twin's low-cost devices about 0.2 deg/s), which an orientation filter or a rest
at the start of each test removes.

Regenerate with `limbkit calibrate <source dataset> --out <this folder>`; only what changed is recomputed
(`{state}` keeps the SHA-256 of every input and output).
"""


def _readme_notes(notes: Mapping) -> str:
    """README paragraphs for factory calibrations and uncalibrated magnetometers (none for a full session)."""
    text = ""
    if notes.get("factory"):
        text += (f"\n**Factory calibration.** {', '.join(notes['factory'])} had no calibration session: their "
                 f"calibration (method `factory`) is the device's own factory calibration that `limbkit record` kept "
                 f"in the raw sidecar (`limbkit.device_info`: the PS Move calibration blob, the Wii Remote EEPROM "
                 f"and MotionPlus block). Their calibrated recordings say so in `limbkit.calibration_source` and in "
                 f"the channel descriptions.\n")
    if notes.get("mag"):
        text += (f"\n**Magnetometer not calibrated.** {', '.join(notes['mag'])} had no magnetometer calibration "
                 f"recording: their magnetometer channels stay in raw device units (`units` n/a, `raw_units` count, "
                 f"described as NOT calibrated), their calibration file has no `mag` sensor and says so in "
                 f"`warnings`, and `limbkit.uncalibrated_sensors` of each recording lists `mag`.\n")
    return text


def calibrate_dataset(
    raw_root: Path | str,
    out_root: Path | str,
    *,
    method: str = "paper",
    jobs: int | None = None,
    progress: bool = True,
    force: bool = False,
) -> CalibrateReport:
    """Calibrate every device of a raw BIDS-motion dataset and write the BIDS derivative.

    Parameters
    ----------
    raw_root : path
        The raw dataset (e.g. ``data/raw``).
    out_root : path
        The derivative to write (e.g. ``data/calibrated``); created if needed.
    method : {"paper", "misalignment"}
        See :func:`calibrate_unit`.
    jobs : int, optional
        Worker processes (default: every core).
    progress : bool
        tqdm progress bars on stderr.
    force : bool
        Recompute and rewrite everything, whatever the state file says.

    Returns
    -------
    CalibrateReport

    Raises
    ------
    CalibrationError
        Naming the device (or recording) whose calibration cannot be computed or applied.
    """
    from limbkit import __version__
    from limbkit.recording import write_dataset_description

    if method not in METHODS:
        raise CalibrationError(f"method must be one of {METHODS}, got {method!r}")
    raw = Path(raw_root).resolve()
    out = Path(out_root).resolve()
    if raw == out or raw in out.parents:
        raise CalibrationError(f"the output folder {out} must not be inside the raw dataset {raw}")
    if out.exists() and any(out.iterdir()) and not (out / "dataset_description.json").exists():
        raise CalibrationError(f"{out} is not empty and is not a dataset; refusing to write into it")
    jobs = max(1, int(jobs if jobs is not None else (os.cpu_count() or 1)))
    units = scan_dataset(raw)
    out.mkdir(parents=True, exist_ok=True)
    previous = {} if force else read_state(out / STATE_FILE, STATE_VERSION)
    if previous and (previous.get("method") != method or previous.get("limbkit_version") != __version__):
        previous = {}
    report = CalibrateReport(out=Path(out_root))
    state = {"state_version": STATE_VERSION, "limbkit_version": __version__, "method": method,
             "calibrations": {}, "outputs": {}}

    # 1. Calibrations (and checks), one job per unit whose inputs changed.
    folder = out / CALIBRATION_FOLDER
    folder.mkdir(exist_ok=True)
    needed = []
    checks = {}
    for key, unit in sorted(units.items(), key=lambda item: item[1].tracksys):
        if unit.action == "copy":
            continue
        inputs = _input_digests(raw, unit.calibration_entries())
        old = (previous.get("calibrations") or {}).get(unit.device_id)
        file_name = calibration_file_name(unit.device_id) if unit.action == "calibrate" else None
        if old and old.get("inputs") == inputs and (file_name is None or (
                (folder / file_name).is_file() and _sha256(folder / file_name) == old.get("sha256"))):
            state["calibrations"][unit.device_id] = old
            report.reused.append(unit.device_id)
            if old.get("check"):
                checks[unit.device_id] = old["check"]
        else:
            needed.append((unit, inputs, file_name))
    results = _run(jobs, _calibrate_unit_job, [(str(raw), unit, method) for unit, _, _ in needed], progress,
                   "calibrating")
    for (unit, inputs, file_name), (device_id, text, check) in zip(needed, results):
        entry = {"inputs": inputs, "tracksys": unit.tracksys}
        if file_name:
            atomic_write_text(folder / file_name, text)
            entry.update(file=f"{CALIBRATION_FOLDER}/{file_name}", sha256=_sha256(folder / file_name))
        if check:
            check = {"tracksys": unit.tracksys, **check}
            entry["check"] = check
            checks[device_id] = check
        state["calibrations"][device_id] = entry
        report.computed.append(device_id)
    from limbkit.calibration.factory import FACTORY_METHOD

    notes = {"factory": [], "mag": []}
    for unit in sorted(units.values(), key=lambda u: u.tracksys):
        if unit.action == "calibrate":
            report.calibrations[unit.device_id] = f"{CALIBRATION_FOLDER}/{calibration_file_name(unit.device_id)}"
            calibration = Calibration.load(folder / calibration_file_name(unit.device_id))
            if calibration.method == FACTORY_METHOD:
                report.sources[unit.device_id] = ("the device's factory calibration (" + "; ".join(
                    sensor.method[len("factory calibration: "):] for sensor in calibration.sensors.values()) + ")")
                notes["factory"].append(unit.tracksys)
            else:
                report.sources[unit.device_id] = f"the calibration session {calibration.source_recording}"
            if any(w.startswith("mag: NOT calibrated") for w in calibration.warnings):
                notes["mag"].append(unit.tracksys)
            report.warnings += [f"{unit.tracksys}: {w}" for w in calibration.warnings
                                if w.startswith(("mag: NOT", "no calibration session"))]
    known_files = {calibration_file_name(u.device_id) for u in units.values() if u.action == "calibrate"}
    for stale in folder.glob("*.json"):
        if stale.name not in known_files and stale.name != "checks.json":
            stale.unlink()

    # 2. Recordings, one job per recording whose inputs or calibration changed.
    work = []
    for unit in units.values():
        calibration_sha = (state["calibrations"].get(unit.device_id) or {}).get("sha256")
        for entry in unit.recordings:
            inputs = _input_digests(raw, [entry])
            key = {"inputs": inputs, "action": entry.action, "calibration_sha256": calibration_sha
                   if entry.action == "calibrate" else None}
            old = (previous.get("outputs") or {}).get(entry.relative)
            report.actions[entry.tracksys] = entry.action
            if old and all(old.get(k) == v for k, v in key.items()) and outputs_intact(out, old.get("files", {})):
                state["outputs"][entry.relative] = old
                report.skipped.append(entry.relative)
                continue
            calibration_path = (str(out / report.calibrations[unit.device_id]) if entry.action == "calibrate"
                                else None)
            work.append((entry, key, calibration_path))
    written = _run(jobs, _write_recording_job,
                   [(str(raw), str(out), entry.relative, entry.action, path) for entry, _, path in work],
                   progress, "writing")
    for (entry, key, _), files in zip(work, written):
        state["outputs"][entry.relative] = {**key, "files": files}
        report.written.append(entry.relative)
    for relative, old in (previous.get("outputs") or {}).items():
        if relative not in state["outputs"]:
            for rel in old.get("files", {}):
                if (out / rel).is_file():
                    (out / rel).unlink()
            report.removed.append(relative)

    # 3. Dataset-level files.
    _write_dataset_files(raw, out, units, checks, method, __version__, write_dataset_description, notes)
    _write_json(out / STATE_FILE, state)
    return report


def _write_dataset_files(raw: Path, out: Path, units: Mapping[str, DeviceUnit], checks: Mapping, method: str,
                         version: str, write_dataset_description, notes: Mapping | None = None) -> None:
    raw_description = json.loads((raw / "dataset_description.json").read_text(encoding="utf-8"))
    # A relative URL: the derivative sits beside its source (data/raw -> data/calibrated), and no machine path
    # ends up in committed files.
    source = {"URL": os.path.relpath(raw, out).replace(os.sep, "/")}
    write_dataset_description(
        out, f"{DERIVATIVE_NAME}: {raw_description.get('Name', raw.name)}", dataset_type="derivative",
        generated_by=[{"Name": "limbkit", "Version": version,
                       "Description": f"limbkit calibrate, method '{method}'"}],
        source_datasets=[source], license=str(raw_description.get("License", "CC0")))
    for name in ("participants.tsv", "participants.json"):
        if (raw / name).is_file():
            shutil.copyfile(raw / name, out / name)
    for scans in list(raw.glob("sub-*/*_scans.tsv")) + list(raw.glob("sub-*/ses-*/*_scans.tsv")):
        target = out / scans.relative_to(raw)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(scans, target)
    (out / ".bidsignore").write_text(f"{CALIBRATION_FOLDER}\n", encoding="utf-8")
    acc_method = "paper eq. 17-19, offset in its physically consistent form" if method == "paper" else \
        "Ferraris 3 x 3 model with cross-axis misalignment"
    (out / "README.md").write_text(_README.format(
        name=DERIVATIVE_NAME, source=os.path.relpath(raw, out).replace(os.sep, "/"), version=version, method=method,
        folder=CALIBRATION_FOLDER, acc_method=acc_method, state=STATE_FILE) + _readme_notes(notes or {}),
        encoding="utf-8")
    rows = ["tracksys\tdevice_id\tdevice_model\taction\tcalibration_file"]
    for unit in sorted(units.values(), key=lambda u: (u.tracksys, u.device_id)):
        if unit.action == "copy" and unit.tracksys == "truth":
            continue
        file = f"{CALIBRATION_FOLDER}/{calibration_file_name(unit.device_id)}" if unit.action == "calibrate" else "n/a"
        rows.append("\t".join([unit.tracksys, unit.device_id, unit.model or "n/a", unit.action, file]))
    if any(u.tracksys == "truth" for u in units.values()):
        rows.append("truth\tn/a\tsimulated ground truth\tcopy\tn/a")
    (out / CALIBRATION_FOLDER / "devices.tsv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    _write_json(out / CALIBRATION_FOLDER / "checks.json", {
        "description": "Factory-calibrated devices, passed through unchanged: the static gyro offset (paper eq. "
                       "20) and face |acc| of their six-position recording. A check, not applied: the offset is "
                       "that power-up's turn-on bias.",
        "devices": {k: checks[k] for k in sorted(checks)}})


def derivative_manifest(out_root: Path | str):
    """Manifest entries (:mod:`limbkit.manifest`) of a derivative, without the state file."""
    from limbkit.manifest import build_manifest

    return build_manifest(Path(out_root), exclude=frozenset({STATE_FILE}))


def install_derivative(staging: Path | str, out_root: Path | str) -> list[str]:
    """Install a derivative written into ``staging`` as ``out_root`` (:func:`limbkit.manifest.install_tree`).

    Files that agree by value with those already in ``out_root`` are kept; the state file is then brought up to
    date with the SHA-256 of what is installed, so the next run still skips what has not changed.
    """
    from limbkit.manifest import install_tree

    out = Path(out_root)
    changed = install_tree(Path(staging), out, exclude=frozenset({STATE_FILE}))
    state = read_state(out / STATE_FILE, STATE_VERSION)
    if state:
        renamed = {}
        for entry in state.get("calibrations", {}).values():
            if entry.get("file") and (out / entry["file"]).is_file():
                renamed[entry.get("sha256")] = entry["sha256"] = _sha256(out / entry["file"])
        for entry in state.get("outputs", {}).values():
            if entry.get("calibration_sha256") in renamed:
                entry["calibration_sha256"] = renamed[entry["calibration_sha256"]]
            entry["files"] = {rel: _sha256(out / rel) if (out / rel).is_file() else sha
                              for rel, sha in entry.get("files", {}).items()}
        _write_json(out / STATE_FILE, state)
    return changed


def compare_derivative_manifest(out_root: Path | str, expected) -> list[str]:
    """Differences between a derivative and its manifest (the state file is not compared)."""
    from limbkit.manifest import compare_manifest

    return compare_manifest(Path(out_root), expected, exclude=frozenset({STATE_FILE}))
