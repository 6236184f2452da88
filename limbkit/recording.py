"""The one data model of limbkit (Recording, Session) and its BIDS-motion files.

A :class:`Recording` is one tracking system over one trial; a :class:`Session` groups the Recordings of one trial
by several systems. On disk they are BIDS-motion files::

    <root>/sub-<s>/[ses-<x>/]motion/sub-<s>[_ses-<x>]_task-<t>_tracksys-<k>[_run-<n>]_motion.tsv   samples
                                                                            ..._channels.tsv  one row per column
                                                                            ..._channels.json extra columns, frames
                                                                            ..._motion.json   sidecar (meta)
                                                                            ..._events.tsv    events (maybe none)
                                                                            ..._events.json   events columns
    <root>/sub-<s>/[ses-<x>/]sub-<s>[_ses-<x>]_scans.tsv                     filename, acq_time

File conventions (all enforced on write and checked on read):

* ``*_motion.tsv`` has no header; its columns follow the rows of ``*_channels.tsv``. The first column is the time
  base, channel ``time`` of BIDS type ``LATENCY`` in ``s``; it becomes the ``time`` index of
  :attr:`Recording.samples` and is not a data column.
* Numbers are written losslessly: float64 as Python's shortest round-trip ``repr`` (``0.1``, ``-0.0``,
  ``1e-05``, ``inf``), integers (raw counts) as integers, ``n/a`` for NaN. A column whose every cell is an integer
  literal is read back as int64; any other numeric column as float64. Reading a written file therefore gives
  the same float64 bits (NaN payloads aside) and integer channels stay integer (int64; float32 channels come back
  as float64 of the same value).
* One number grammar, on write and on read (:data:`NUMBER_GRAMMAR`): ASCII ``-?(0|[1-9][0-9]*)``, then optionally
  ``.`` and digits, then optionally ``e+`` or ``e-`` and digits; ``inf`` / ``-inf`` where the writer writes
  infinities (data channels, event durations, never times or onsets); ``n/a`` for a missing value. No spaces,
  underscores, ``+`` signs, leading zeros, other digits than ASCII, ``nan``, or literals beyond the float64 range
  (``1e+400``) or below it (``1e-400`` would read as 0); integers stay within int64.
* Times are finite and non-decreasing (equal consecutive times occur when a device's host times tie); the time
  base is the first channel, and only the first channel may be of type LATENCY.
* Every motion file ends with a line end: a last line without one is a recording cut short (an interrupted
  acquisition, a full disk), which ``limbkit repair <folder>`` closes.
* :func:`write_recording` stamps ``meta["limbkit"]["content_sha256"]`` (see :func:`recording_content_digest`):
  one SHA-256 over the bytes of the motion, channels and events files and over the sidecar's own content, so that
  :func:`read_recording` refuses a recording changed after it was written (:class:`RecordingChangedError`).
  Files without the field (other tools, older limbkit) are read without this check, and so is a recording still
  being acquired (``limbkit.acquisition.complete`` false: its rows are appended before its sidecar follows).
  After an edit on purpose, :func:`restamp_recording` records the new content.
* Files are read only when they are regular files of bounded size (:data:`limbkit._io.MAX_TEXT_BYTES` for a
  motion file, :data:`limbkit._io.MAX_SIDECAR_BYTES` for the others) and UTF-8 text; where the dataset root is
  known (:func:`list_sessions`, :func:`read_session`, :func:`validate_dataset`), a symbolic link that leads out of
  it is refused.
* Channel names follow ``<tracked_point>_<kind>_<component>`` (see :data:`CHANNEL_TYPES`).

BIDS-motion notes: the spec asks for LATENCY values written as ``ss[.000000]`` (at most 6 decimals). limbkit
writes the shortest exact representation, which meets that form whenever the times are multiples of 1 us (for
example ``numpy.arange(n) / fs_hz`` for 50, 100, 200 Hz, but not ``arange(n) * (1 / fs_hz)``); other rates and
irregular device clocks give longer numbers rather than lossy ones.
Only files next to the motion file are read (no BIDS inheritance from parent folders).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd

from limbkit._io import (
    MAX_SIDECAR_BYTES,
    MAX_TEXT_BYTES,
    UnreadableFileError,
    atomic_write_text,
    parse_json_text,
    read_text_checked,
)
from limbkit.bids import BIDS_VERSION, ValidationIssue, ValidationReport, run_bids_validator

__all__ = [
    "BIDS_VERSION",
    "CHANNEL_COLUMNS",
    "CHANNEL_TYPES",
    "MOTION_CHANNEL_TYPES",
    "REFERENCE_FRAMES",
    "CONTENT_DIGEST_FIELD",
    "NUMBER_GRAMMAR",
    "Recording",
    "RecordingChangedError",
    "RecordingFormatError",
    "Session",
    "ValidationIssue",
    "ValidationReport",
    "bids_stem",
    "channel_name_problem",
    "channels_sidecar",
    "list_sessions",
    "motion_sidecar",
    "parse_bids_filename",
    "read_recording",
    "read_session",
    "recording_content_digest",
    "restamp_recording",
    "validate_dataset",
    "with_content_digest",
    "write_dataset_description",
    "write_participants",
    "write_readme",
    "write_recording",
    "write_session",
]


class RecordingFormatError(ValueError):
    """A recording file (or a Recording about to be written) breaks the format.

    The message always names the file, and the line / column / field where it applies. A file that cannot be read
    at all (:class:`limbkit._io.UnreadableFileError`: not a regular file, too large, not UTF-8, invalid JSON) is
    reported as this error too, with the same message: to a reader of recordings both mean "this recording is
    not in the format", and one class is what callers catch.
    """


class RecordingChangedError(RecordingFormatError):
    """A recording whose files no longer match the content digest written with them (see
    :func:`recording_content_digest`): it was changed, or cut, after it was written."""


# ----------------------------------------------------------------------------------------------------------------
# Channel vocabulary
# ----------------------------------------------------------------------------------------------------------------

#: Columns every channels table carries, in file order (the first five are BIDS-required, in the order BIDS wants).
CHANNEL_COLUMNS = ("name", "component", "type", "tracked_point", "units", "reference_frame")

#: Channel kind (the middle part of a channel name) -> BIDS-motion channel type.
CHANNEL_TYPES = {
    "acc": "ACCEL",  # specific force, 3 axes
    "gyr": "GYRO",  # angular rate, 3 axes
    "mag": "MAGN",  # magnetic field, 3 axes
    "ori": "ORNT",  # orientation quaternion w, x, y, z
    "pos": "POS",  # position, 3 axes
    "vel": "VEL",  # linear velocity, 3 axes
    "angacc": "ANGACCEL",  # angular acceleration, 3 axes
    "jntang": "JNTANG",  # joint angle, one channel per angle (`<joint>_jntang[_<label>]`)
    "temp": "MISC",  # sensor temperature, scalar
    "counter": "MISC",  # device sample / sequence counter, scalar
    "flag": "MISC",  # device status flags, scalar or per axis (e.g. a gyro fast-range flag)
}

#: The channel types BIDS-motion allows (including the LATENCY time base).
MOTION_CHANNEL_TYPES = ("ACCEL", "ANGACCEL", "GYRO", "JNTANG", "LATENCY", "MAGN", "MISC", "ORNT", "POS", "VEL")

# Kinds that are always three spatial components; "ori" is always a w, x, y, z quaternion.
_VECTOR_KINDS = ("acc", "gyr", "mag", "pos", "vel", "angacc")
_SCALAR_OR_VECTOR_KINDS = ("temp", "counter", "flag")
_XYZ = ("x", "y", "z")
_WXYZ = ("w", "x", "y", "z")

# Columns the BIDS-motion channels table defines; any other column must be described in *_channels.json.
_BIDS_CHANNEL_COLUMNS = (
    "name", "component", "type", "tracked_point", "units", "placement", "reference_frame", "description",
    "sampling_frequency", "status", "status_description",
)
_NUMERIC_CHANNEL_COLUMNS = ("sampling_frequency",)

#: Descriptions of the non-BIDS channel columns limbkit uses, written to *_channels.json.
CHANNEL_COLUMN_DESCRIPTIONS = {
    "raw_units": {
        "LongName": "Raw device units",
        "Description": "Unit of the value as the device reports it when it is not a physical unit "
                       "(for example 'count' for ADC counts); 'units' is 'n/a' for such channels until a "
                       "calibration converts them. 'n/a' for channels in physical units.",
    },
}

_GLOBAL_FRAME_DESCRIPTION = (
    "Earth-fixed frame G of limbkit: x towards magnetic north, y west, z up (NWU). Orientation channels hold the "
    "unit quaternion (scalar first: quat_w, quat_x, quat_y, quat_z) of the rotation R_GS that takes "
    "sensor-frame vectors into G."
)

#: Known reference-frame levels and their *_channels.json description (BIDS RotationRule, RotationOrder,
#: SpatialAxes). Recordings using other levels describe them in ``Recording.channels_sidecar``.
REFERENCE_FRAMES = {
    "global": {
        "SpatialAxes": "FLU",  # x forward (north), y left (west), z up: the NWU frame
        "RotationRule": "right-hand",
        "RotationOrder": "n/a",  # orientation is stored as quaternions, not Euler angles
        "Description": _GLOBAL_FRAME_DESCRIPTION,
    },
    "local": {
        "RotationRule": "right-hand",
        "RotationOrder": "n/a",
        "Description": "Right-handed sensor frame S of the device (x along the controller or segment); each "
                       "device module of limbkit documents how its raw axes map to it.",
    },
}

_LABEL_RE = re.compile(r"^[0-9a-zA-Z]+$")
_ACQ_TIME_RE = re.compile(r"^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d{1,6})?Z?$")
# Deleting these characters from a column's joined text leaves nothing iff every cell is an integer literal.
_INT_LITERAL_CHARS = str.maketrans("", "", "0123456789+-\t")
_NA = "n/a"
# Channel names that mean the time base (compared in lower case); reserved for it.
_TIME_NAMES = ("time", "t")


def _components_of(kind: str, width: int) -> tuple[str, ...] | None:
    """Components for an array of ``width`` columns of ``kind`` (() for a scalar); None if impossible."""
    if kind == "ori":
        return _WXYZ if width == 4 else None
    if kind in _VECTOR_KINDS:
        return _XYZ if width == 3 else None
    if kind in _SCALAR_OR_VECTOR_KINDS:
        return {1: (), 3: _XYZ}.get(width)
    if kind == "jntang":
        return () if width == 1 else None
    return None


def _bids_component(kind: str, component: str) -> str:
    if not component:
        return _NA
    return f"quat_{component}" if kind == "ori" else component


def channel_name_problem(name: str, channel_type: str, tracked_point: str, component: str) -> str | None:
    """Check one channel against limbkit's naming convention.

    The convention is ``<tracked_point>_<kind>_<component>`` with ``kind`` a key of :data:`CHANNEL_TYPES` whose
    type matches, components ``x y z`` (BIDS component ``x y z``) or ``w x y z`` for ``ori`` (BIDS component
    ``quat_w`` ...), and ``<tracked_point>_<kind>`` with component ``n/a`` for scalar kinds. Joint angles may
    carry a free label: ``<joint>_jntang_<label>``. The time base (type LATENCY named ``time``) is exempt.

    Returns
    -------
    str or None
        What is wrong, or None when the channel follows the convention.
    """
    if channel_type == "LATENCY" and name == "time":
        return None
    prefix = f"{tracked_point}_"
    if tracked_point in ("", _NA) or not name.startswith(prefix):
        return f"name '{name}' does not start with its tracked_point '{tracked_point}' followed by '_'"
    parts = name[len(prefix):].split("_")
    kind = parts[0]
    if kind not in CHANNEL_TYPES:
        return f"name '{name}': kind '{kind}' is not one of {sorted(CHANNEL_TYPES)}"
    if CHANNEL_TYPES[kind] != channel_type:
        return f"name '{name}': kind '{kind}' means type {CHANNEL_TYPES[kind]}, but the type is {channel_type}"
    if kind == "jntang":
        if len(parts) > 2 or (len(parts) == 2 and not parts[1]):
            return f"name '{name}': a joint angle is named <joint>_jntang or <joint>_jntang_<label>"
        return None if component == _NA else f"name '{name}': a joint angle has component 'n/a', not '{component}'"
    if len(parts) == 1:
        if kind in _SCALAR_OR_VECTOR_KINDS:
            return None if component == _NA else f"name '{name}': a scalar channel has component 'n/a'"
        return f"name '{name}': kind '{kind}' needs a component suffix"
    if len(parts) != 2:
        return f"name '{name}' has more parts than <tracked_point>_<kind>_<component>"
    allowed = _WXYZ if kind == "ori" else _XYZ
    if parts[1] not in allowed:
        return f"name '{name}': component suffix '{parts[1]}' is not one of {allowed}"
    expected = _bids_component(kind, parts[1])
    if component != expected:
        return f"name '{name}': component column is '{component}', expected '{expected}'"
    return None


# ----------------------------------------------------------------------------------------------------------------
# Data model
# ----------------------------------------------------------------------------------------------------------------

def _empty_events() -> pd.DataFrame:
    return pd.DataFrame({
        "onset": pd.Series([], dtype="float64"),
        "duration": pd.Series([], dtype="float64"),
        "trial_type": pd.Series([], dtype="str"),
    })


@dataclass(eq=False)
class Recording:
    """One tracking system over one trial.

    Attributes
    ----------
    samples : pandas.DataFrame
        Index named ``time``: float64 seconds from onset, non-decreasing. One column per channel, float64 for
        physical values, integer for raw counts.
    channels : pandas.DataFrame
        The BIDS channels table: one row per ``samples`` column in the same order, columns
        :data:`CHANNEL_COLUMNS` (+ optional ``raw_units``, ``sampling_frequency``, ``status`` ...). Missing
        values are the string ``"n/a"``.
    meta : dict
        The ``*_motion.json`` sidecar (``SamplingFrequency``, ``TaskName``, ...); limbkit's own keys live under
        ``meta["limbkit"]`` (``synthetic``, ``generator``, ``generator_version``, ``seed``, ``device``,
        ``device_id``, ``calibration_id`` ...).
    events : pandas.DataFrame
        BIDS events: ``onset`` (s, on the same axis as ``time``), ``duration`` (s), ``trial_type``, plus any
        extra columns. May be empty.
    tracksys : str
        BIDS ``tracksys`` label, e.g. ``"psmove1"``, ``"mtx2"``, ``"truth"``.
    channels_sidecar : dict
        Extra content for ``*_channels.json``: descriptions of non-BIDS channel columns and of reference-frame
        levels other than :data:`REFERENCE_FRAMES` (filled from the file on read).
    events_sidecar : dict
        ``*_events.json`` content (e.g. ``{"speed_rpm": {"Description": ..., "Units": "rpm"}}`` for an extra
        events column); written when not empty.
    """

    samples: pd.DataFrame
    channels: pd.DataFrame
    meta: dict
    events: pd.DataFrame
    tracksys: str
    channels_sidecar: dict = field(default_factory=dict)
    events_sidecar: dict = field(default_factory=dict)

    # -- accessors --------------------------------------------------------------------------------------------
    @property
    def fs_hz(self) -> float:
        """Nominal sampling frequency, ``meta["SamplingFrequency"]`` (Hz)."""
        try:
            return float(self.meta["SamplingFrequency"])
        except KeyError:
            raise KeyError(f"recording '{self.tracksys}' has no meta['SamplingFrequency']") from None

    @property
    def time(self) -> np.ndarray:
        """Sample times (N,), float64 seconds from onset."""
        return self.samples.index.to_numpy(dtype=np.float64)

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return len(self.samples)

    def tracked_points(self) -> list[str]:
        """Tracked points in channel order, without repeats (the time base's ``n/a`` excluded)."""
        points = [p for p in self.channels["tracked_point"].tolist() if p != _NA]
        return list(dict.fromkeys(points))

    def vectors(self, tracked_point: str, kind: str) -> np.ndarray:
        """Samples of one quantity of one tracked point.

        Parameters
        ----------
        tracked_point : str
            e.g. ``"forearm"``.
        kind : str
            A key of :data:`CHANNEL_TYPES`, e.g. ``"gyr"``.

        Returns
        -------
        numpy.ndarray
            (N, 3) for x, y, z quantities, (N, 4) scalar-first ``w, x, y, z`` for ``ori``, (N,) for scalar
            channels. The dtype is that of the channels (int64 for raw counts, float64 otherwise).
        """
        scalar = f"{tracked_point}_{kind}"
        if scalar in self.samples.columns:
            return self.samples[scalar].to_numpy()
        components = _WXYZ if kind == "ori" else _XYZ
        names = [f"{tracked_point}_{kind}_{c}" for c in components]
        missing = [n for n in names if n not in self.samples.columns]
        if missing:
            raise KeyError(
                f"recording '{self.tracksys}' has no channel(s) {missing}; it has {list(self.samples.columns)}"
            )
        return self.samples[names].to_numpy()

    def channel(self, name: str) -> pd.Series:
        """The channels-table row of channel ``name``."""
        matches = np.flatnonzero(self.channels["name"].to_numpy() == name)
        if len(matches) == 0:
            raise KeyError(f"recording '{self.tracksys}' has no channel '{name}'")
        return self.channels.iloc[int(matches[0])]

    def units_of(self, name: str) -> str:
        """Units of channel ``name`` (``"n/a"`` for raw device units and quaternions)."""
        return str(self.channel(name)["units"])

    def __repr__(self) -> str:
        return (f"Recording(tracksys={self.tracksys!r}, n_samples={self.n_samples}, "
                f"n_channels={self.samples.shape[1]}, fs_hz={self.meta.get('SamplingFrequency')!r}, "
                f"n_events={len(self.events)})")

    # -- construction ----------------------------------------------------------------------------------------
    @classmethod
    def from_arrays(
        cls,
        tracksys: str,
        fs_hz: float,
        time: np.ndarray,
        arrays: Mapping[tuple[str, str], np.ndarray],
        units: Mapping[str, str],
        raw_units: Mapping[str, str] | None = None,
        reference_frame: str | Mapping[str, str] = "local",
        meta: dict | None = None,
        events: pd.DataFrame | None = None,
        task_name: str | None = None,
    ) -> "Recording":
        """Build a Recording from numpy arrays.

        Parameters
        ----------
        tracksys : str
            BIDS tracksys label (letters and digits).
        fs_hz : float
            Nominal sampling frequency, stored as ``meta["SamplingFrequency"]``.
        time : array_like, shape (N,)
            Sample times in seconds, non-decreasing.
        arrays : dict
            ``(tracked_point, kind) -> array``: (N, 3) for ``acc gyr mag pos vel angacc``, (N, 4) ``w, x, y, z``
            for ``ori``, (N,) or (N, 3) for ``temp counter flag``, (N,) for ``jntang``. Channels appear in the
            dict's order, named ``<tracked_point>_<kind>_<component>`` (``<tracked_point>_<kind>`` for scalars).
            Integer arrays (raw counts) stay integer.
        units : dict
            ``kind -> units`` (BIDS units, e.g. ``"m/s^2"``, ``"rad/s"``, ``"uT"``); ``"n/a"`` for raw device
            units. ``ori`` defaults to ``"n/a"`` (quaternions are unitless).
        raw_units : dict, optional
            ``kind -> raw device unit`` (e.g. ``"count"``); adds a ``raw_units`` column (``n/a`` for the kinds
            not listed).
        reference_frame : str or dict
            Frame level of every channel, or ``kind -> level`` (kinds not listed get ``"local"``). Orientation
            and position usually refer to ``"global"``.
        meta : dict, optional
            Further sidecar content (copied), e.g. ``{"limbkit": {"synthetic": True, ...}}``.
        events : pandas.DataFrame, optional
            onset, duration, trial_type (+ extra columns).
        task_name : str, optional
            ``meta["TaskName"]``; when omitted, :func:`write_session` fills it with the session's task.

        Returns
        -------
        Recording
        """
        time_s = np.asarray(time, dtype=np.float64)
        if time_s.ndim != 1:
            raise ValueError(f"time must be 1-D, got shape {time_s.shape}")
        n = len(time_s)
        columns: dict[str, np.ndarray] = {}
        rows: list[dict[str, str]] = []
        for key, values in arrays.items():
            if not (isinstance(key, tuple) and len(key) == 2):
                raise ValueError(f"arrays keys must be (tracked_point, kind) tuples, got {key!r}")
            point, kind = key
            if kind not in CHANNEL_TYPES:
                raise ValueError(f"{key}: unknown kind '{kind}'; known kinds: {sorted(CHANNEL_TYPES)}")
            if not point or "\t" in point or point == _NA:
                raise ValueError(f"{key}: tracked_point must be a non-empty name")
            array = np.asarray(values)
            width = 1 if array.ndim == 1 else (array.shape[1] if array.ndim == 2 else -1)
            components = _components_of(kind, width)
            if components is None or array.shape[0] != n:
                raise ValueError(
                    f"{key}: array of shape {array.shape} does not fit kind '{kind}' with {n} samples "
                    f"(expected (N, 3) for {_VECTOR_KINDS}, (N, 4) for ori, (N,) or (N, 3) for "
                    f"{_SCALAR_OR_VECTOR_KINDS}, (N,) for jntang)"
                )
            unit = units.get(kind, _NA if kind == "ori" else None)
            if unit is None:
                raise ValueError(f"{key}: no units given for kind '{kind}' (units={dict(units)})")
            frame = reference_frame if isinstance(reference_frame, str) else reference_frame.get(kind, "local")
            block = array.reshape(n, max(len(components), 1))
            for j, component in enumerate(components or ("",)):
                name = f"{point}_{kind}_{component}" if component else f"{point}_{kind}"
                if name in columns:
                    raise ValueError(f"{key}: channel '{name}' appears twice")
                columns[name] = block[:, j].copy()
                row = {
                    "name": name,
                    "component": _bids_component(kind, component),
                    "type": CHANNEL_TYPES[kind],
                    "tracked_point": point,
                    "units": unit,
                    "reference_frame": frame,
                }
                if raw_units is not None:
                    row["raw_units"] = raw_units.get(kind, _NA)
                rows.append(row)
        channel_columns = list(CHANNEL_COLUMNS) + (["raw_units"] if raw_units is not None else [])
        channels = pd.DataFrame({c: pd.Series([r[c] for r in rows], dtype="str") for c in channel_columns})
        samples = pd.DataFrame(columns, index=pd.Index(time_s, name="time", dtype="float64"))
        if not columns:
            samples = pd.DataFrame(index=pd.Index(time_s, name="time", dtype="float64"))
        full_meta = copy.deepcopy(dict(meta or {}))  # the caller's nested dicts stay theirs
        if task_name is not None:
            full_meta["TaskName"] = task_name
        full_meta["SamplingFrequency"] = float(fs_hz)
        return cls(
            samples=samples,
            channels=channels,
            meta=full_meta,
            events=_empty_events() if events is None else events.reset_index(drop=True).copy(),
            tracksys=tracksys,
        )


@dataclass(eq=False)
class Session:
    """The Recordings of one trial by several tracking systems.

    Attributes
    ----------
    subject, task : str
        BIDS labels (letters and digits, without the ``sub-`` / ``task-`` prefix).
    session : str, optional
        BIDS session label.
    run : int, optional
        BIDS run index.
    recordings : dict
        ``tracksys label -> Recording`` (each Recording's ``tracksys`` equals its key).
    acq_time : str, optional
        Acquisition time ``YYYY-MM-DDThh:mm:ss[.ffffff][Z]`` for ``*_scans.tsv``.
    """

    subject: str
    task: str
    session: str | None = None
    run: int | None = None
    recordings: dict[str, Recording] = field(default_factory=dict)
    acq_time: str | None = None


# ----------------------------------------------------------------------------------------------------------------
# File names
# ----------------------------------------------------------------------------------------------------------------

def _check_label(value: str, entity: str) -> str:
    if not isinstance(value, str) or not _LABEL_RE.match(value):
        raise ValueError(f"BIDS {entity} label must be letters and digits only (no prefix), got {value!r}")
    return value


def bids_stem(subject: str, task: str, tracksys: str, session: str | None = None, run: int | None = None) -> str:
    """File-name stem ``sub-<s>[_ses-<x>]_task-<t>_tracksys-<k>[_run-<n>]`` (BIDS entity order)."""
    parts = [f"sub-{_check_label(subject, 'subject')}"]
    if session is not None:
        parts.append(f"ses-{_check_label(session, 'session')}")
    parts.append(f"task-{_check_label(task, 'task')}")
    parts.append(f"tracksys-{_check_label(tracksys, 'tracksys')}")
    if run is not None:
        if isinstance(run, bool) or int(run) != run or run < 0:
            raise ValueError(f"BIDS run must be a non-negative integer, got {run!r}")
        parts.append(f"run-{int(run)}")
    return "_".join(parts)


def parse_bids_filename(filename: str) -> dict[str, str]:
    """Split a BIDS file name into its entities, suffix and extension.

    ``"sub-01_task-x_tracksys-mtx1_run-2_motion.tsv"`` -> ``{"sub": "01", "task": "x", "tracksys": "mtx1",
    "run": "2", "suffix": "motion", "extension": ".tsv"}``.
    """
    name = Path(filename).name
    base, dot, extension = name.partition(".")
    parts = base.split("_")
    entities: dict[str, str] = {}
    for part in parts[:-1]:
        key, sep, value = part.partition("-")
        if not sep or not value or key in entities:
            raise ValueError(f"{filename}: '{part}' is not a BIDS key-value entity")
        entities[key] = value
    entities["suffix"] = parts[-1]
    entities["extension"] = dot + extension
    return entities


def _session_dir(root: Path, subject: str, session: str | None) -> Path:
    folder = Path(root) / f"sub-{subject}"
    return folder / f"ses-{session}" if session is not None else folder


def _scans_path(root: Path, subject: str, session: str | None) -> Path:
    prefix = f"sub-{subject}" + (f"_ses-{session}" if session is not None else "")
    return _session_dir(root, subject, session) / f"{prefix}_scans.tsv"


# ----------------------------------------------------------------------------------------------------------------
# Low-level text I/O
# ----------------------------------------------------------------------------------------------------------------

def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def _dump_json(obj: Any, path: Path) -> str:
    try:
        return json.dumps(obj, indent=2, ensure_ascii=False, allow_nan=False, default=_json_default) + "\n"
    except (TypeError, ValueError) as exc:
        raise RecordingFormatError(f"{path}: cannot write JSON: {exc} (NaN/inf are not JSON; use null)") from exc


def _inside_root(path: Path, root: Path | None) -> None:
    """Refuse a file that a symbolic link takes out of the dataset ``root`` (no check without a root)."""
    if root is None:
        return
    resolved = Path(os.path.realpath(path))
    base = Path(os.path.realpath(root))
    if resolved != base and base not in resolved.parents:
        raise RecordingFormatError(f"{path}: a symbolic link to {resolved}, outside the dataset {root}; only files "
                                   f"inside the dataset are read (copy the file into it)")


def _read_text(path: Path, *, what: str, max_bytes: int = MAX_SIDECAR_BYTES, root: Path | None = None,
               missing: str | None = None) -> str:
    """The UTF-8 text of one file of a recording, every problem a RecordingFormatError naming the file."""
    _inside_root(path, root)
    try:
        return read_text_checked(path, max_bytes=max_bytes, what=f"{what} file")
    except FileNotFoundError:
        raise RecordingFormatError(missing or f"{path}: {what} file is missing") from None
    except UnreadableFileError as exc:
        raise RecordingFormatError(str(exc)) from None
    except OSError as exc:  # no permission, an I/O error: still one line naming the file
        raise RecordingFormatError(f"{path}: cannot read the {what} file ({exc.strerror or exc})") from None


def _json_object(text: str, path: Path) -> dict:
    try:
        obj = parse_json_text(text, path, what="JSON sidecar")
    except UnreadableFileError as exc:
        raise RecordingFormatError(str(exc)) from None
    if not isinstance(obj, dict):
        raise RecordingFormatError(f"{path}: top level must be a JSON object, got {type(obj).__name__}")
    return obj


def _read_json_with_text(path: Path, root: Path | None = None) -> tuple[dict, str]:
    text = _read_text(path, what="sidecar", root=root, missing=f"{path}: required sidecar file is missing")
    return _json_object(text, path), text


def _read_json(path: Path, root: Path | None = None) -> dict:
    """A JSON sidecar (an object); missing, unreadable, invalid or too deep: RecordingFormatError naming it."""
    return _read_json_with_text(path, root)[0]


def _check_cell_text(value: str, path: Path, where: str) -> str:
    if value == "" or any(c in value for c in "\t\n\r"):
        raise RecordingFormatError(
            f"{path}: {where}: value {value!r} is empty or contains a tab/newline (use 'n/a' for missing values)"
        )
    return value


def _format_column(values: pd.Series | np.ndarray, path: Path, where: str) -> list[str]:
    """Cells of one column: integers as integers, floats as shortest round-trip repr, NaN/None as n/a."""
    series = values if isinstance(values, pd.Series) else pd.Series(values)
    dtype = series.dtype
    if pd.api.types.is_bool_dtype(dtype):
        raise RecordingFormatError(f"{path}: {where}: boolean values are not supported; store them as integers")
    if pd.api.types.is_integer_dtype(dtype):
        if series.isna().any():
            raise RecordingFormatError(f"{path}: {where}: integer column has missing values")
        integers = series.to_numpy(dtype=np.uint64 if dtype.kind == "u" else np.int64)
        if dtype.kind == "u" and len(integers) and integers.max() > np.iinfo(np.int64).max:
            raise RecordingFormatError(f"{path}: {where}: values beyond the int64 range cannot be read back exactly")
        return list(map(str, integers.tolist()))
    if pd.api.types.is_float_dtype(dtype):
        floats = series.to_numpy(dtype=np.float64, na_value=np.nan)
        cells = list(map(repr, floats.tolist()))  # repr of a Python float is its shortest exact form
        if np.isnan(floats).any():
            cells = [_NA if c == "nan" else c for c in cells]
        return cells
    if pd.api.types.is_numeric_dtype(dtype):
        raise RecordingFormatError(f"{path}: {where}: unsupported numeric dtype {dtype}")
    cells = []
    for value in series.tolist():
        if value is None or value is pd.NA or (isinstance(value, (float, np.floating)) and math.isnan(value)):
            cells.append(_NA)
        elif isinstance(value, (bool, np.bool_)):
            raise RecordingFormatError(f"{path}: {where}: boolean values are not supported")
        elif isinstance(value, (float, np.floating)):
            cells.append(repr(float(value)))
        elif isinstance(value, (int, np.integer)):
            cells.append(str(int(value)))
        else:
            cells.append(_check_cell_text(str(value), path, where))
    return cells


def _join_tsv(columns: list[list[str]], header: list[str] | None) -> str:
    lines = ["\t".join(header)] if header is not None else []
    lines.extend("\t".join(row) for row in zip(*columns))
    return "\n".join(lines) + ("\n" if lines else "")


def _split_lines(text: str) -> list[str]:
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return [line[:-1] if line.endswith("\r") else line for line in lines]


def _split_tsv_lines(path: Path, *, what: str, root: Path | None = None,
                     max_bytes: int = MAX_SIDECAR_BYTES) -> list[str]:
    return _split_lines(_read_text(path, what=what, max_bytes=max_bytes, root=root))


def _table_from_lines(path: Path, lines: list[str]) -> tuple[list[str], list[list[str]]]:
    if not lines:
        raise RecordingFormatError(f"{path}: empty file, expected a header line")
    header = lines[0].split("\t")
    duplicates = sorted({c for c in header if header.count(c) > 1})
    if duplicates:
        raise RecordingFormatError(f"{path}, line 1: duplicate column(s) {duplicates}")
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        cells = line.split("\t")
        if len(cells) != len(header):
            raise RecordingFormatError(
                f"{path}, line {number}: {len(cells)} values but the header has {len(header)} columns"
            )
        rows.append(cells)
    return header, rows


def _read_table(path: Path, *, what: str, root: Path | None = None) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a TSV with a header; every row must have as many cells as the header."""
    return _table_from_lines(path, _split_tsv_lines(path, what=what, root=root))


#: The number grammar of limbkit's TSV files (what :func:`_format_column` writes, and all the reader accepts).
NUMBER_GRAMMAR = r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:e[+-][0-9]+)?|-?inf|n/a"
_NUMBER_TOKEN_RE = re.compile(NUMBER_GRAMMAR)
_NUMBER_HINT = ("limbkit reads numbers as it writes them: ASCII digits with an optional leading '-', '.' and "
                "'e+NN'/'e-NN' exponent, no spaces, underscores or leading zeros; 'n/a' for a missing value")

# The grammar checked over a whole text at once (bytes classes and the pairs of neighbours allowed), so that a
# large motion file is screened at numpy speed; a text that fails is then searched cell by cell for the message.
_SEP, _ZERO, _DIGIT, _DOT, _MINUS, _PLUS, _EXP, _N, _SLASH, _A, _I, _F, _OTHER = range(13)
_CLASS_OF_BYTE = bytearray([_OTHER]) * 256
for _byte in b"123456789":
    _CLASS_OF_BYTE[_byte] = _DIGIT
for _byte, _class in zip(b"0.-+e\t\nn/aif", (_ZERO, _DOT, _MINUS, _PLUS, _EXP, _SEP, _SEP, _N, _SLASH, _A, _I, _F)):
    _CLASS_OF_BYTE[_byte] = _class
_CLASS_OF_BYTE = bytes(_CLASS_OF_BYTE)
_FOLLOWERS = {
    _SEP: (_ZERO, _DIGIT, _MINUS, _N, _I), _MINUS: (_ZERO, _DIGIT, _I), _DIGIT: (_ZERO, _DIGIT, _DOT, _EXP, _SEP),
    _ZERO: (_ZERO, _DIGIT, _DOT, _EXP, _SEP), _DOT: (_ZERO, _DIGIT), _EXP: (_PLUS, _MINUS), _PLUS: (_ZERO, _DIGIT),
    _N: (_SLASH, _F), _SLASH: (_A,), _A: (_SEP,), _I: (_N,), _F: (_SEP,),
}
# Each pair of neighbours becomes one byte: 0 for a pair the grammar never has, a letter for the pairs that tell a
# leading zero (S: separator then 0, M: minus then 0, B: 0 then a digit, C: the exponent's minus), "." otherwise.
_PAIR_MARK = bytearray(256)
for _first, _nexts in _FOLLOWERS.items():
    for _next in _nexts:
        _PAIR_MARK[_first << 4 | _next] = ord(".")
for _pair, _mark in (((_SEP, _ZERO), "S"), ((_MINUS, _ZERO), "M"), ((_ZERO, _ZERO), "B"), ((_ZERO, _DIGIT), "B"),
                     ((_EXP, _MINUS), "C")):
    _PAIR_MARK[_pair[0] << 4 | _pair[1]] = ord(_mark)
_PAIR_MARK = bytes(_PAIR_MARK)
del _byte, _class, _first, _nexts, _next, _pair, _mark


def _numbers_screen(data: bytes) -> bool:
    """Whether every tab- or newline-separated cell of ``data`` may be a number of :data:`NUMBER_GRAMMAR`.

    Together with Python's ``float``/``int`` accepting the cell this is the grammar exactly: the neighbour pairs
    rule out signs, dots and exponents out of place, spaces, underscores, non-ASCII digits and empty cells, and
    the remaining checks rule out ``nan``-like letters and leading zeros (a 0 that starts a number and is
    followed by a digit; the exponent's ``e-05`` is no such zero).
    """
    buffer = b"\n" + data if data.endswith(b"\n") else b"\n" + data + b"\n"
    if b"\r" in buffer:
        buffer = buffer.replace(b"\r\n", b"\n")
    classes = np.frombuffer(buffer.translate(_CLASS_OF_BYTE), dtype=np.uint8)
    marks = ((classes[:-1] << 4) | classes[1:]).tobytes().translate(_PAIR_MARK)
    if b"\x00" in marks or b"SB" in marks or (b"MB" in marks and marks.count(b"MB") != marks.count(b"CMB")):
        return False
    return not (b"e-i" in buffer or b"\tnf" in buffer or b"\nnf" in buffer or b"in/" in buffer)


def _cell_problem(token: str, allow_inf: bool) -> str | None:
    """What is wrong with one cell as a number (None: nothing)."""
    if not _NUMBER_TOKEN_RE.fullmatch(token):
        return f"{token!r} is not a number ({_NUMBER_HINT})" if token else f"empty value ({_NUMBER_HINT})"
    if token == _NA:
        return None
    value = float(token)
    if math.isinf(value):
        if "inf" not in token:
            return f"{token!r} is beyond the float64 range"
        if not allow_inf:
            return f"{token!r}: the value must be finite"
    elif value == 0.0 and any(c in "123456789" for c in token.partition("e")[0]):
        return f"{token!r} is below the float64 range (it would read as 0)"
    return None


def _locate_number_problem(tokens, path: Path, column_label: str, first_line: int, allow_inf: bool) -> None:
    for offset, token in enumerate(tokens):
        problem = _cell_problem(token, allow_inf)
        if problem:
            raise RecordingFormatError(f"{path}, line {first_line + offset}, {column_label}: {problem}")


def _parse_numbers(tokens: tuple[str, ...] | list[str], path: Path, column_label: str,
                   first_line: int, *, allow_int: bool = True, allow_inf: bool = True,
                   screened: bool = False) -> np.ndarray:
    """Parse one column of cells: int64 if every cell is an integer literal, else float64 (n/a -> NaN).

    Every cell must follow :data:`NUMBER_GRAMMAR` (``screened``: the caller has checked that already, for the
    whole file); ``allow_inf`` is False for the columns the writer keeps finite (times, onsets). Python's
    ``float`` is correctly rounded, so the shortest ``repr`` written by this module comes back with the same bits.

    Raises
    ------
    RecordingFormatError
        Naming the line and column of the first cell that is not such a number, is beyond int64 (an integer
        column) or the float64 range, or is infinite where ``allow_inf`` is False.
    """
    count = len(tokens)
    if not count:
        return np.array([], dtype=np.float64)
    joined = "\t".join(tokens)
    if not screened and not (joined.isascii() and _numbers_screen(joined.encode("ascii"))):
        _locate_number_problem(tokens, path, column_label, first_line, allow_inf)
    if allow_int and not joined.translate(_INT_LITERAL_CHARS):
        try:
            return np.fromiter(map(int, tokens), dtype=np.int64, count=count)
        except (OverflowError, ValueError):  # ValueError: more digits than Python converts
            offset = next((k for k, t in enumerate(tokens) if not -2**63 <= int(t[:25]) < 2**63), 0)
            raise RecordingFormatError(f"{path}, line {first_line + offset}, {column_label}: the integer "
                                       f"{tokens[offset][:30]!r}{'...' if len(tokens[offset]) > 30 else ''} is "
                                       f"beyond the int64 range") from None
    try:
        values = np.fromiter(map(float, tokens), dtype=np.float64, count=count)
    except ValueError:  # usually n/a cells
        try:
            values = np.fromiter(map(float, ("nan" if t == _NA else t for t in tokens)), dtype=np.float64,
                                 count=count)
        except ValueError:
            _locate_number_problem(tokens, path, column_label, first_line, allow_inf)
            raise RecordingFormatError(f"{path}, {column_label}: a value is not a number") from None
    infinite = np.isinf(values)
    if infinite.any() and (not allow_inf or joined.count("inf") != np.count_nonzero(infinite)):
        _locate_number_problem(tokens, path, column_label, first_line, allow_inf)
    if "e-" in joined:
        for offset in np.flatnonzero(values == 0.0).tolist():
            if "e" in tokens[offset]:
                _locate_number_problem(tokens[offset:offset + 1], path, column_label, first_line + offset,
                                       allow_inf)
    return values


# ----------------------------------------------------------------------------------------------------------------
# Sidecars
# ----------------------------------------------------------------------------------------------------------------

_MOTION_KEY_ORDER = (
    "TaskName", "TaskDescription", "Instructions", "TrackingSystemName", "Manufacturer", "ManufacturersModelName",
    "DeviceSerialNumber", "SoftwareVersions", "SamplingFrequency", "SamplingFrequencyEffective",
    "RecordingDuration", "RecordingType", "MissingValues", "SubjectArtefactDescription", "TrackedPointsCount",
    "MotionChannelCount",
) + tuple(f"{t}ChannelCount" for t in MOTION_CHANNEL_TYPES)


def motion_sidecar(recording: Recording) -> dict:
    """The ``*_motion.json`` content :func:`write_recording` writes for ``recording``.

    ``recording.meta`` is kept as given, except that the channel counts (``MotionChannelCount`` counts the
    time base too, ``<TYPE>ChannelCount`` for every motion type, ``TrackedPointsCount``) and
    ``RecordingDuration`` are recomputed from the data, and these are filled in when absent:
    ``TrackingSystemName`` (the tracksys label), ``SamplingFrequencyEffective`` (from the time stamps, when
    there are two distinct ones), ``MissingValues``, ``Manufacturer`` and ``ManufacturersModelName`` (``"n/a"``).
    ``meta["limbkit"]`` is written last. A content digest in ``meta`` is left out: :func:`write_recording` adds
    the one of the files it writes (:func:`recording_content_digest`).
    """
    meta = _sidecar_without_digest(recording.meta)
    types = recording.channels["type"].tolist() if "type" in recording.channels else []
    derived: dict[str, Any] = {"MotionChannelCount": len(types) + 1}  # +1: the LATENCY time base
    for channel_type in MOTION_CHANNEL_TYPES:
        derived[f"{channel_type}ChannelCount"] = types.count(channel_type) + (channel_type == "LATENCY")
    derived["TrackedPointsCount"] = len(recording.tracked_points())
    time_s = recording.time
    if len(time_s):
        # Duration covers the last sample period too; rounded to 1 us so it reads cleanly.
        derived["RecordingDuration"] = round(float(time_s[-1] - time_s[0]) + 1.0 / recording.fs_hz, 6)
    meta.update(derived)
    defaults: dict[str, Any] = {
        "TrackingSystemName": recording.tracksys,
        "Manufacturer": _NA,
        "ManufacturersModelName": _NA,
        "MissingValues": _NA,
    }
    # BIDS types this field as a number, so it is left out when the time stamps cannot give it.
    if len(time_s) > 1 and time_s[-1] > time_s[0]:
        defaults["SamplingFrequencyEffective"] = round(float((len(time_s) - 1) / (time_s[-1] - time_s[0])), 6)
    for key, value in defaults.items():
        meta.setdefault(key, value)
    ordered = {key: meta[key] for key in _MOTION_KEY_ORDER if key in meta}
    ordered.update({k: v for k, v in meta.items() if k not in ordered and k != "limbkit"})
    if "limbkit" in meta:
        ordered["limbkit"] = meta["limbkit"]
    return ordered


def channels_sidecar(recording: Recording, path: Path | str = "<channels.json>") -> dict:
    """The ``*_channels.json`` content: descriptions of non-BIDS columns and of the reference-frame levels.

    Raises
    ------
    RecordingFormatError
        When a column or a reference-frame level has no description (BIDS requires one for extra columns).
    """
    path = Path(path)
    custom = dict(recording.channels_sidecar)
    sidecar: dict[str, Any] = {}
    for column in recording.channels.columns:
        if column == "reference_frame":
            levels = sorted({v for v in recording.channels[column].tolist() if v != _NA})
            given = dict(custom.get("reference_frame", {}))
            given_levels = dict(given.get("Levels", {}))
            out_levels = {}
            for level in levels:
                if level in given_levels:
                    out_levels[level] = given_levels[level]
                elif level in REFERENCE_FRAMES:
                    out_levels[level] = REFERENCE_FRAMES[level]
                else:
                    raise RecordingFormatError(
                        f"{path}: reference_frame level '{level}' is not one of {sorted(REFERENCE_FRAMES)}; "
                        f"describe it in recording.channels_sidecar['reference_frame']['Levels']['{level}']"
                    )
            entry = {"LongName": "Reference frame",
                     "Description": "Frame in which the channel's values are expressed."}
            entry.update({k: v for k, v in given.items() if k != "Levels"})
            entry["Levels"] = out_levels
            sidecar[column] = entry
        elif column in custom:
            sidecar[column] = custom[column]
        elif column in CHANNEL_COLUMN_DESCRIPTIONS:
            sidecar[column] = CHANNEL_COLUMN_DESCRIPTIONS[column]
        elif column not in _BIDS_CHANNEL_COLUMNS:
            raise RecordingFormatError(
                f"{path}: channels column '{column}' is not a BIDS column; describe it in "
                f"recording.channels_sidecar['{column}'] = {{'Description': ...}}"
            )
    for key, value in custom.items():
        sidecar.setdefault(key, value)
    return sidecar


# ----------------------------------------------------------------------------------------------------------------
# Writing
# ----------------------------------------------------------------------------------------------------------------

def _check_recording_for_write(recording: Recording, motion_path: Path) -> np.ndarray:
    """Raise RecordingFormatError naming ``motion_path`` for anything that would make an invalid file."""
    samples, channels = recording.samples, recording.channels
    if not isinstance(samples, pd.DataFrame) or not isinstance(channels, pd.DataFrame):
        raise RecordingFormatError(f"{motion_path}: samples and channels must be pandas DataFrames")
    missing_columns = [c for c in CHANNEL_COLUMNS if c not in channels.columns]
    if missing_columns:
        raise RecordingFormatError(f"{motion_path}: channels table lacks column(s) {missing_columns}")
    names = channels["name"].tolist()
    columns = list(samples.columns)
    if len(names) != len(columns):
        raise RecordingFormatError(
            f"{motion_path}: channels table has {len(names)} rows but samples has {len(columns)} columns"
        )
    for position, (name, column) in enumerate(zip(names, columns)):
        if name != column:
            raise RecordingFormatError(
                f"{motion_path}: channels row {position} is '{name}' but samples column {position} is "
                f"'{column}' (the channels table must list the samples columns in the same order)"
            )
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise RecordingFormatError(f"{motion_path}: duplicate channel name(s) {duplicates}")
    reserved = [n for n in names if isinstance(n, str) and n.lower() in _TIME_NAMES]
    if reserved:
        raise RecordingFormatError(f"{motion_path}: channel name '{reserved[0]}' is reserved for the time base "
                                   f"(the samples index)")
    for position, channel_type in enumerate(channels["type"].tolist()):
        if channel_type not in MOTION_CHANNEL_TYPES or channel_type == "LATENCY":
            raise RecordingFormatError(
                f"{motion_path}: channel '{names[position]}' has type {channel_type!r}; data channels must be "
                f"one of {[t for t in MOTION_CHANNEL_TYPES if t != 'LATENCY']}"
            )
    if samples.index.name != "time":
        raise RecordingFormatError(f"{motion_path}: samples index must be named 'time', got {samples.index.name!r}")
    try:
        time_s = samples.index.to_numpy(dtype=np.float64)
    except (TypeError, ValueError):
        raise RecordingFormatError(f"{motion_path}: samples index 'time' must be numeric seconds") from None
    if len(time_s) == 0:
        raise RecordingFormatError(f"{motion_path}: the recording has no samples (BIDS does not allow empty files)")
    bad = np.flatnonzero(~np.isfinite(time_s))
    if len(bad):
        raise RecordingFormatError(
            f"{motion_path}: time of sample {bad[0]} is {float(time_s[bad[0]])!r} (must be finite)"
        )
    backwards = np.flatnonzero(np.diff(time_s) < 0)
    if len(backwards):
        k = int(backwards[0]) + 1
        raise RecordingFormatError(
            f"{motion_path}: time goes backwards at sample {k}: {float(time_s[k])!r} s after {float(time_s[k - 1])!r} s"
        )
    frequency = recording.meta.get("SamplingFrequency")
    if isinstance(frequency, bool) or not isinstance(frequency, (int, float)) or not frequency > 0:
        raise RecordingFormatError(
            f"{motion_path}: meta['SamplingFrequency'] must be a positive number, got {frequency!r}"
        )
    _check_label(recording.tracksys, "tracksys")
    return time_s


def _events_columns(events: pd.DataFrame, path: Path) -> tuple[list[str], list[list[str]]]:
    if "onset" not in events.columns or "duration" not in events.columns:
        raise RecordingFormatError(f"{path}: events need 'onset' and 'duration' columns, got {list(events.columns)}")
    order = ["onset", "duration"] + [c for c in events.columns if c not in ("onset", "duration")]
    for column in ("onset", "duration") if len(events) else ():
        if not pd.api.types.is_numeric_dtype(events[column].dtype) or pd.api.types.is_bool_dtype(events[column]):
            raise RecordingFormatError(f"{path}: events column '{column}' must be numeric seconds")
    onset = events["onset"].to_numpy(dtype=np.float64, na_value=np.nan)
    if not np.isfinite(onset).all():
        row = int(np.flatnonzero(~np.isfinite(onset))[0])
        raise RecordingFormatError(f"{path}: events row {row}: onset must be a finite number")
    duration = events["duration"].to_numpy(dtype=np.float64, na_value=np.nan)
    if (duration < 0).any():
        row = int(np.flatnonzero(duration < 0)[0])
        raise RecordingFormatError(f"{path}: events row {row}: duration {duration[row]} is negative")
    cells = [_format_column(events[c], path, f"events column '{c}'") for c in order]
    return [str(c) for c in order], cells


def format_motion_rows(time_s: np.ndarray, samples: pd.DataFrame, path: Path) -> str:
    """``*_motion.tsv`` lines (time base first, then every ``samples`` column), as :func:`write_recording`
    writes them; used as is by writers that append rows while recording (:mod:`limbkit.devices.recorder`)."""
    cells = [_format_column(np.asarray(time_s, dtype=np.float64), path, "time")]
    for name in samples.columns:
        cells.append(_format_column(samples[name], path, f"channel '{name}'"))
    return _join_tsv(cells, None)


def write_recording(recording: Recording, directory: Path, stem: str, *, task_name: str | None = None) -> list[Path]:
    """Write one Recording as ``<stem>_motion.tsv``, ``_channels.tsv``, ``_channels.json``, ``_motion.json``,
    ``_events.tsv`` (header only when there are no events) and ``_events.json`` (when
    ``recording.events_sidecar`` is not empty) in ``directory``.

    An ``_events.json`` left by an earlier write of the same stem that no longer applies is removed. The sidecar
    carries ``limbkit.content_sha256``, the digest of what is written (:func:`recording_content_digest`), which
    :func:`read_recording` checks. :func:`write_session` is the usual entry point; this one serves derivatives and
    custom layouts.

    Parameters
    ----------
    task_name : str, optional
        ``TaskName`` to use when ``recording.meta`` has none.

    Returns
    -------
    list of Path
        The files written.
    """
    directory = Path(directory)
    motion_path = directory / f"{stem}_motion.tsv"
    time_s = _check_recording_for_write(recording, motion_path)
    if task_name is not None and "TaskName" not in recording.meta:
        recording = Recording(recording.samples, recording.channels, {**recording.meta, "TaskName": task_name},
                              recording.events, recording.tracksys, recording.channels_sidecar,
                              recording.events_sidecar)
    if not isinstance(recording.meta.get("TaskName"), str) or not recording.meta["TaskName"]:
        raise RecordingFormatError(f"{motion_path}: meta['TaskName'] is required (BIDS)")

    channels_path = directory / f"{stem}_channels.tsv"
    channels_json_path = directory / f"{stem}_channels.json"
    json_path = directory / f"{stem}_motion.json"
    events_path = directory / f"{stem}_events.tsv"
    events_json_path = directory / f"{stem}_events.json"

    # Everything is formatted (and so checked) before the first file is touched.
    channel_table = recording.channels
    header = list(CHANNEL_COLUMNS[:5]) + [c for c in channel_table.columns if c not in CHANNEL_COLUMNS[:5]]
    time_row = {"name": "time", "component": _NA, "type": "LATENCY", "tracked_point": _NA, "units": "s"}
    channel_cells = []
    for column in header:
        cells = _format_column(channel_table[column].reset_index(drop=True), channels_path, f"column '{column}'")
        channel_cells.append([time_row.get(column, _NA)] + cells)
    channels_text = _join_tsv(channel_cells, header)
    channels_json_text = _dump_json(channels_sidecar(recording, channels_json_path), channels_json_path)
    # An events file is written even without events: the validator expects one per task recording, and a
    # header-only file keeps the events columns.
    events = recording.events if recording.events is not None else _empty_events()
    events_header, events_cells = _events_columns(events.reset_index(drop=True), events_path)
    events_text = _join_tsv(events_cells, events_header)
    events_json_text = _dump_json(recording.events_sidecar, events_json_path) if recording.events_sidecar else None
    motion_text = format_motion_rows(time_s, recording.samples, motion_path)
    sidecar = json.loads(_dump_json(motion_sidecar(recording), json_path))  # as a reader will see it
    digest = recording_content_digest(_sha256_hex(motion_text), channels_text, events_text, sidecar,
                                      channels_json_text=channels_json_text, events_json_text=events_json_text)
    try:
        motion_json_text = _dump_json(with_content_digest(sidecar, digest), json_path)
    except ValueError as exc:
        raise RecordingFormatError(f"{json_path}: {exc}") from None

    written = [
        atomic_write_text(channels_path, channels_text),
        atomic_write_text(channels_json_path, channels_json_text),
        atomic_write_text(json_path, motion_json_text),
    ]
    written.append(atomic_write_text(events_path, events_text))
    if events_json_text is not None:
        written.append(atomic_write_text(events_json_path, events_json_text))
    elif events_json_path.exists():
        events_json_path.unlink()  # left from an earlier write of this stem; no longer describes anything
    written.append(atomic_write_text(motion_path, motion_text))
    return written


def _read_scans(path: Path, root: Path | None = None) -> tuple[list[str], list[dict[str, str]]]:
    if not os.path.lexists(path):
        return ["filename", "acq_time"], []
    header, rows = _read_table(path, what="scans", root=root)
    if "filename" not in header:
        raise RecordingFormatError(f"{path}, line 1: scans table needs a 'filename' column")
    return header, [dict(zip(header, row)) for row in rows]


def _update_scans(path: Path, entries: dict[str, str | None]) -> Path:
    header, rows = _read_scans(path)
    if "acq_time" not in header:
        header.insert(1, "acq_time")
    by_name = {row["filename"]: row for row in rows}
    for filename, acq_time in entries.items():
        row = by_name.setdefault(filename, {c: _NA for c in header})
        row["filename"] = filename
        row["acq_time"] = acq_time if acq_time is not None else _NA
    ordered = [by_name[name] for name in sorted(by_name)]
    columns = [[row.get(c, _NA) for row in ordered] for c in header]
    return atomic_write_text(path, _join_tsv(columns, header))


def write_session(session: Session, root: Path) -> list[Path]:
    """Write every Recording of a Session and list them in the subject's (or session's) ``*_scans.tsv``.

    Parameters
    ----------
    session : Session
    root : Path
        Dataset root.

    Returns
    -------
    list of Path
        Files written (the scans file last).
    """
    root = Path(root)
    _check_label(session.subject, "subject")
    _check_label(session.task, "task")
    if session.session is not None:
        _check_label(session.session, "session")
    if session.acq_time is not None and not _ACQ_TIME_RE.match(session.acq_time):
        raise ValueError(f"acq_time must look like YYYY-MM-DDThh:mm:ss[.ffffff][Z], got {session.acq_time!r}")
    if not session.recordings:
        raise ValueError(f"session sub-{session.subject} task-{session.task} has no recordings")
    folder = _session_dir(root, session.subject, session.session) / "motion"
    written: list[Path] = []
    scans: dict[str, str | None] = {}
    for label, recording in session.recordings.items():
        if recording.tracksys != label:
            raise ValueError(f"session.recordings key '{label}' differs from its recording's tracksys "
                             f"'{recording.tracksys}'")
        stem = bids_stem(session.subject, session.task, label, session.session, session.run)
        written.extend(write_recording(recording, folder, stem, task_name=session.task))
        scans[f"motion/{stem}_motion.tsv"] = session.acq_time
    written.append(_update_scans(_scans_path(root, session.subject, session.session), scans))
    return written


# ----------------------------------------------------------------------------------------------------------------
# Reading
# ----------------------------------------------------------------------------------------------------------------

def _channels_from_table(path: Path, header: list[str], rows: list[list[str]]) -> pd.DataFrame:
    missing = [c for c in CHANNEL_COLUMNS[:5] if c not in header]
    if missing:
        raise RecordingFormatError(f"{path}, line 1: missing required column(s) {missing}; header is {header}")
    name_at, type_at, units_at = header.index("name"), header.index("type"), header.index("units")
    seen: dict[str, int] = {}
    for number, row in enumerate(rows, start=2):
        name, channel_type, units = row[name_at], row[type_at], row[units_at]
        if name in seen:
            raise RecordingFormatError(
                f"{path}, line {number}: duplicate channel name '{name}' (first on line {seen[name]})"
            )
        seen[name] = number
        if channel_type not in MOTION_CHANNEL_TYPES:
            raise RecordingFormatError(
                f"{path}, line {number}, column 'type': unknown channel type '{channel_type}' for channel "
                f"'{name}' (BIDS-motion types: {list(MOTION_CHANNEL_TYPES)})"
            )
        # BIDS puts the time base first; anywhere else its times would be read as data and times invented.
        if channel_type == "LATENCY" and number != 2:
            raise RecordingFormatError(
                f"{path}, line {number}, column 'type': channel '{name}' is a LATENCY time base but not the "
                f"first channel (line 2); BIDS-motion keeps the time base first, and only one"
            )
        if channel_type != "LATENCY" and (name.lower() in _TIME_NAMES or (number == 2 and units == "s")):
            raise RecordingFormatError(
                f"{path}, line {number}, column 'type': channel '{name}' (units '{units}') looks like the time "
                f"base but is of type {channel_type}; the time base is channel 'time' of type LATENCY in 's' "
                f"on the first channel line"
            )
    data: dict[str, Any] = {}
    for j, column in enumerate(header):
        cells = [row[j] for row in rows]
        if column in _NUMERIC_CHANNEL_COLUMNS:
            data[column] = pd.Series(
                _parse_numbers(cells, path, f"column '{column}'", 2, allow_int=False), dtype="float64"
            )
        else:
            data[column] = pd.Series(cells, dtype="str")
    return pd.DataFrame(data)


def _read_channels(path: Path, root: Path | None = None) -> pd.DataFrame:
    header, rows = _read_table(path, what="channels", root=root)
    return _channels_from_table(path, header, rows)


def _events_from_table(path: Path, header: list[str], rows: list[list[str]]) -> pd.DataFrame:
    for required in ("onset", "duration"):
        if required not in header:
            raise RecordingFormatError(f"{path}, line 1: events need an '{required}' column; header is {header}")
    data: dict[str, pd.Series] = {}
    for j, column in enumerate(header):
        cells = [row[j] for row in rows]
        label = f"column '{column}'"
        if column in ("onset", "duration"):
            # the writer keeps onsets finite (a duration may be inf)
            values = _parse_numbers(cells, path, label, 2, allow_int=False, allow_inf=column != "onset")
            if column == "onset" and np.isnan(values).any():
                raise RecordingFormatError(f"{path}, line {int(np.flatnonzero(np.isnan(values))[0]) + 2}, "
                                           f"column 'onset': onset must be a number")
            data[column] = pd.Series(values, dtype="float64")
        elif column == "trial_type":
            data[column] = pd.Series([None if c == _NA else c for c in cells], dtype="str")
        else:
            try:
                values = _parse_numbers(cells, path, label, 2)
                data[column] = pd.Series(values)
            except RecordingFormatError:
                data[column] = pd.Series([None if c == _NA else c for c in cells], dtype="str")
    return pd.DataFrame(data)


def _read_events(path: Path, root: Path | None = None) -> pd.DataFrame:
    header, rows = _read_table(path, what="events", root=root)
    return _events_from_table(path, header, rows)


# ----------------------------------------------------------------------------------------------------------------
# Content digest
# ----------------------------------------------------------------------------------------------------------------

#: The key under ``meta["limbkit"]`` (``*_motion.json``) that holds the content digest.
CONTENT_DIGEST_FIELD = "content_sha256"
_DIGEST_HEADER = "limbkit recording content, SHA-256, v1"
_HEX64_RE = re.compile(r"[0-9a-f]{64}")


def _sidecar_without_digest(sidecar: Mapping) -> dict:
    """``sidecar`` without ``limbkit.content_sha256`` (and without ``limbkit`` when that was all it held)."""
    out = dict(sidecar)
    own = out.get("limbkit")
    if isinstance(own, dict) and CONTENT_DIGEST_FIELD in own:
        own = {k: v for k, v in own.items() if k != CONTENT_DIGEST_FIELD}
        if own:
            out["limbkit"] = own
        else:
            del out["limbkit"]
    return out


def _sha256_hex(content: str | bytes | None) -> str:
    if content is None:
        return "-"
    return hashlib.sha256(content.encode("utf-8") if isinstance(content, str) else bytes(content)).hexdigest()


def recording_content_digest(motion_sha256_hex: str, channels_text: str | bytes, events_text: str | bytes | None,
                             sidecar_without_digest: Mapping, *, channels_json_text: str | bytes | None,
                             events_json_text: str | bytes | None) -> str:
    """The content digest of one recording, stored as ``meta["limbkit"]["content_sha256"]`` in ``*_motion.json``.

    It is the hex SHA-256 of the UTF-8 text of seven lines, each ending in ``\\n``::

        limbkit recording content, SHA-256, v1
        motion.tsv <SHA-256 of the *_motion.tsv bytes>
        channels.tsv <SHA-256 of the *_channels.tsv bytes>
        channels.json <SHA-256 of the *_channels.json bytes, or - when there is no such file>
        events.tsv <SHA-256 of the *_events.tsv bytes, or ->
        events.json <SHA-256 of the *_events.json bytes, or ->
        motion.json <SHA-256 of the sidecar's canonical JSON without the digest field>

    The canonical JSON is ``json.dumps(sidecar, sort_keys=True, separators=(",", ":"), ensure_ascii=False)`` of
    the sidecar as JSON values (numpy scalars as numbers, tuples as lists), without ``limbkit.content_sha256``
    (and without ``limbkit`` when the digest was all it held): so the sidecar's layout (indentation, key order)
    is free, and its content is not. Texts are hashed as their UTF-8 bytes.

    Parameters
    ----------
    motion_sha256_hex : str
        SHA-256 (64 lowercase hex digits) of the motion file's bytes; a writer that appends rows keeps a running
        ``hashlib.sha256`` of what it wrote.
    channels_text, events_text : str or bytes
        The ``*_channels.tsv`` and ``*_events.tsv`` content (``events_text`` None: no events file).
    sidecar_without_digest : mapping
        The ``*_motion.json`` content (a digest field in it is ignored).
    channels_json_text, events_json_text : str or bytes or None
        The ``*_channels.json`` and ``*_events.json`` content, None for a file that is not there.

    Returns
    -------
    str
        64 lowercase hex digits.
    """
    if not isinstance(motion_sha256_hex, str) or not _HEX64_RE.fullmatch(motion_sha256_hex):
        raise ValueError(f"motion_sha256_hex must be 64 lowercase hex digits, got {motion_sha256_hex!r}")
    plain = json.loads(json.dumps(_sidecar_without_digest(sidecar_without_digest), allow_nan=False,
                                  default=_json_default))
    canonical = json.dumps(plain, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    lines = [
        _DIGEST_HEADER,
        f"motion.tsv {motion_sha256_hex}",
        f"channels.tsv {_sha256_hex(channels_text)}",
        f"channels.json {_sha256_hex(channels_json_text)}",
        f"events.tsv {_sha256_hex(events_text)}",
        f"events.json {_sha256_hex(events_json_text)}",
        f"motion.json {_sha256_hex(canonical)}",
    ]
    return hashlib.sha256("".join(f"{line}\n" for line in lines).encode("utf-8")).hexdigest()


def with_content_digest(sidecar: Mapping, digest: str) -> dict:
    """A copy of the ``*_motion.json`` content ``sidecar`` with ``limbkit.content_sha256 = digest``.

    ``limbkit`` becomes (or stays) the last key and the digest its last entry, as :func:`write_recording` writes
    it; ``digest`` is :func:`recording_content_digest` of the files the sidecar goes with.

    Raises
    ------
    ValueError
        ``sidecar["limbkit"]`` is not an object, or ``digest`` is not 64 lowercase hex digits.
    """
    if not isinstance(digest, str) or not _HEX64_RE.fullmatch(digest):
        raise ValueError(f"a content digest is 64 lowercase hex digits, got {digest!r}")
    out = _sidecar_without_digest(sidecar)
    own = out.pop("limbkit", None)
    if own is not None and not isinstance(own, Mapping):
        raise ValueError(f"meta['limbkit'] must be an object to hold the content digest, got {type(own).__name__}")
    out["limbkit"] = {**(own or {}), CONTENT_DIGEST_FIELD: digest}
    return out


@dataclass
class _RecordingFiles:
    """What :func:`_read_recording_files` read, for the digest: the texts and the sidecar as in the file."""

    motion_path: Path
    json_path: Path
    motion_sha256: str
    channels_text: str
    channels_json_text: str | None
    events_text: str | None
    events_json_text: str | None
    sidecar: dict
    sidecar_text: str

    def digest(self) -> str:
        return recording_content_digest(self.motion_sha256, self.channels_text, self.events_text, self.sidecar,
                                        channels_json_text=self.channels_json_text,
                                        events_json_text=self.events_json_text)


def _check_content_digest(files: _RecordingFiles) -> None:
    """Refuse a recording whose files differ from the digest written with them (no digest: nothing to check)."""
    own = files.sidecar.get("limbkit")
    stamped = own.get(CONTENT_DIGEST_FIELD) if isinstance(own, dict) else None
    acquisition = own.get("acquisition") if isinstance(own, dict) else None
    if isinstance(acquisition, dict) and acquisition.get("complete") is False:
        # Still being recorded (or interrupted): rows are appended before the sidecar follows, so the files and
        # the digest of the last flush disagree for a moment; 'limbkit repair' closes such a recording and a
        # complete recording is checked.
        return
    folder = files.motion_path.parent
    what_now = (f"if its acquisition was interrupted, 'limbkit repair {folder}' closes it and records its content "
                f"again; after an edit on purpose, 'limbkit restamp {files.motion_path}' records the new content; "
                f"otherwise restore the recording from a copy")
    if stamped is None:
        # A damaged key must not pass for a file that never had a digest: the field's name, or a digest left
        # under another key of limbkit's object, betray it.
        others = [k for k, v in own.items() if isinstance(v, str) and _HEX64_RE.fullmatch(v)] \
            if isinstance(own, dict) else []
        if f'"{CONTENT_DIGEST_FIELD}"' in files.sidecar_text or others:
            raise RecordingChangedError(
                f"{files.json_path}: the content digest 'limbkit.{CONTENT_DIGEST_FIELD}' is damaged or misplaced: "
                f"the recording changed after it was written; {what_now}"
            )
        return
    if not isinstance(stamped, str) or not _HEX64_RE.fullmatch(stamped):
        raise RecordingChangedError(
            f"{files.json_path}: 'limbkit.{CONTENT_DIGEST_FIELD}' is {stamped!r}, not 64 hex digits: the recording "
            f"changed after it was written; {what_now}"
        )
    if files.digest() != stamped:
        raise RecordingChangedError(
            f"{files.motion_path}: the recording changed after it was written: its files (motion, channels, events, "
            f"sidecars) do not match 'limbkit.{CONTENT_DIGEST_FIELD}' in {files.json_path.name}; {what_now}"
        )


# ----------------------------------------------------------------------------------------------------------------
# Reading a recording
# ----------------------------------------------------------------------------------------------------------------

def _locate_motion_problem(path: Path, lines: list[str], names: list[str], has_time: bool) -> None:
    """The first cell of the motion file outside the number grammar, as an error (the slow path)."""
    for number, line in enumerate(lines, start=1):
        for j, token in enumerate(line.split("\t")):
            problem = _cell_problem(token, allow_inf=not (has_time and j == 0))
            if problem:
                raise RecordingFormatError(f"{path}, line {number}, column {j + 1} ('{names[j]}'): {problem}")


def _optional_text(path: Path, what: str, root: Path | None) -> str | None:
    return _read_text(path, what=what, root=root) if os.path.lexists(path) else None


def _read_recording_files(motion_tsv: Path, root: Path | None) -> tuple[Recording, _RecordingFiles]:
    path = Path(motion_tsv)
    if not path.name.endswith("_motion.tsv"):
        raise RecordingFormatError(f"{path}: not a *_motion.tsv file")
    try:
        entities = parse_bids_filename(path.name)
    except ValueError as exc:
        raise RecordingFormatError(str(exc)) from None
    if "tracksys" not in entities:
        raise RecordingFormatError(f"{path}: file name has no tracksys-<label> entity")
    if not os.path.lexists(path):
        raise RecordingFormatError(f"{path}: motion file is missing")
    stem = path.name[: -len("_motion.tsv")]
    json_path = path.with_name(f"{stem}_motion.json")
    channels_path = path.with_name(f"{stem}_channels.tsv")
    channels_json_path = path.with_name(f"{stem}_channels.json")
    events_path = path.with_name(f"{stem}_events.tsv")
    events_json_path = path.with_name(f"{stem}_events.json")

    sidecar, sidecar_text = _read_json_with_text(json_path, root)
    meta = _sidecar_without_digest(sidecar)
    if "SamplingFrequency" not in meta:
        raise RecordingFormatError(f"{json_path}: required field 'SamplingFrequency' is missing")
    frequency = meta["SamplingFrequency"]
    if isinstance(frequency, bool) or not isinstance(frequency, (int, float)) or not frequency > 0:
        raise RecordingFormatError(f"{json_path}: field 'SamplingFrequency' must be a positive number, "
                                   f"got {frequency!r}")
    if not isinstance(meta.get("TaskName"), str):
        raise RecordingFormatError(f"{json_path}: required field 'TaskName' is missing")

    channels_text = _read_text(channels_path, what="channels", root=root)
    all_channels = _channels_from_table(channels_path, *_table_from_lines(channels_path, _split_lines(channels_text)))
    names = all_channels["name"].tolist()
    text = _read_text(path, what="motion", max_bytes=MAX_TEXT_BYTES, root=root)
    data = text.encode("utf-8")
    lines = _split_lines(text)
    if text and not text.endswith("\n"):
        # the writer ends every line: this one was being written when the acquisition or the disk stopped
        raise RecordingFormatError(
            f"{path}, line {len(lines)}: the last line has no line end: the recording was cut short (an "
            f"interrupted acquisition, a full disk); 'limbkit repair {path.parent}' removes the incomplete line"
        )
    for number, line in enumerate(lines, start=1):
        # Counting tabs is much cheaper than splitting every line twice.
        if line.count("\t") != len(names) - 1:
            raise RecordingFormatError(
                f"{path}, line {number}: {line.count(chr(9)) + 1} values but {channels_path.name} lists "
                f"{len(names)} channels"
            )
    has_time = len(names) > 0 and all_channels["type"].iloc[0] == "LATENCY"
    if lines and not _numbers_screen(data):
        _locate_motion_problem(path, lines, names, has_time)
    columns = list(zip(*(line.split("\t") for line in lines))) if lines else [()] * len(names)
    if has_time:
        time_units = all_channels["units"].iloc[0]
        if time_units != "s":
            raise RecordingFormatError(f"{channels_path}, line 2: time base '{names[0]}' must be in 's', "
                                       f"got '{time_units}'")
        time_s = _parse_numbers(columns[0], path, f"column 1 ('{names[0]}')", 1, allow_inf=False,
                                screened=True).astype(np.float64)
        bad = np.flatnonzero(np.isnan(time_s))
        if len(bad):
            raise RecordingFormatError(f"{path}, line {bad[0] + 1}, column 1 ('{names[0]}'): time is missing")
        backwards = np.flatnonzero(np.diff(time_s) < 0)
        if len(backwards):
            k = int(backwards[0]) + 1
            raise RecordingFormatError(
                f"{path}, line {k + 1}: time goes backwards ({float(time_s[k])!r} s after {float(time_s[k - 1])!r} s)"
            )
        data_at = range(1, len(names))
    else:
        time_s = np.arange(len(lines), dtype=np.float64) / float(frequency)
        data_at = range(len(names))
    samples_data = {
        names[j]: _parse_numbers(columns[j], path, f"column {j + 1} ('{names[j]}')", 1, screened=True)
        for j in data_at
    }
    index = pd.Index(time_s, name="time", dtype="float64")
    samples = pd.DataFrame(samples_data, index=index) if samples_data else pd.DataFrame(index=index)
    channels = all_channels.iloc[1:] if has_time else all_channels
    channels = channels.reset_index(drop=True)
    channels_json_text = _optional_text(channels_json_path, "sidecar", root)
    channels_sidecar_obj = (_json_object(channels_json_text, channels_json_path) if channels_json_text is not None
                            else {})
    events_text = _optional_text(events_path, "events", root)
    events = (_events_from_table(events_path, *_table_from_lines(events_path, _split_lines(events_text)))
              if events_text is not None else _empty_events())
    events_json_text = _optional_text(events_json_path, "sidecar", root)
    events_sidecar = _json_object(events_json_text, events_json_path) if events_json_text is not None else {}
    recording = Recording(samples=samples, channels=channels, meta=meta, events=events,
                          tracksys=entities["tracksys"], channels_sidecar=channels_sidecar_obj,
                          events_sidecar=events_sidecar)
    files = _RecordingFiles(path, json_path, hashlib.sha256(data).hexdigest(), channels_text, channels_json_text,
                            events_text, events_json_text, sidecar, sidecar_text)
    return recording, files


def read_recording(motion_tsv: Path, *, root: Path | None = None, check_content_digest: bool = True) -> Recording:
    """Read one ``*_motion.tsv`` with the sidecars next to it.

    Reads ``<stem>_channels.tsv`` (required), ``<stem>_motion.json`` (required; ``SamplingFrequency`` and
    ``TaskName`` must be present), ``<stem>_channels.json``, ``<stem>_events.tsv`` and ``<stem>_events.json``
    (optional). When no channel is a LATENCY time base, times are ``k / SamplingFrequency``. The content digest
    (``meta["limbkit"]["content_sha256"]``, see :func:`recording_content_digest`) is checked last, after every
    format check, unless the sidecar says the acquisition is not complete (``limbkit.acquisition.complete``
    false: a recording being written, or interrupted and waiting for ``limbkit repair``); it is not part of the
    returned ``meta``.

    Parameters
    ----------
    root : Path, optional
        The dataset root: a file that a symbolic link takes outside it is refused.
    check_content_digest : bool
        False reads a recording whose files no longer match its digest; for tools that repair or re-stamp a
        recording (``limbkit repair``, :func:`restamp_recording`), never for analysis.

    Raises
    ------
    RecordingFormatError
        Naming the file, line and column of the first problem; :class:`RecordingChangedError` (a subclass) when
        the files do not match the content digest written with them.
    """
    recording, files = _read_recording_files(Path(motion_tsv), Path(root) if root is not None else None)
    if check_content_digest:
        _check_content_digest(files)
    return recording


def restamp_recording(motion_tsv: Path, *, root: Path | None = None) -> Path:
    """Record the present content of a recording as its digest, after an edit on purpose.

    The recording must pass every format check of :func:`read_recording`; its ``*_motion.json`` is rewritten with
    the new ``limbkit.content_sha256`` (its other content kept), so that reads accept the edited files.

    Returns
    -------
    Path
        The ``*_motion.json`` written.
    """
    _, files = _read_recording_files(Path(motion_tsv), Path(root) if root is not None else None)
    try:
        stamped = with_content_digest(files.sidecar, files.digest())
    except ValueError as exc:
        raise RecordingFormatError(f"{files.json_path}: {exc}") from None
    return atomic_write_text(files.json_path, _dump_json(stamped, files.json_path))


def _motion_files(root: Path) -> list[Path]:
    """The ``*_motion.tsv`` files of a dataset, sorted; one that a symbolic link takes outside ``root`` is an
    error (:func:`_inside_root`)."""
    root = Path(root)
    found = list(root.glob("sub-*/motion/*_motion.tsv")) + list(root.glob("sub-*/ses-*/motion/*_motion.tsv"))
    for path in found:
        _inside_root(path, root)
    return sorted(found)


def _session_key(entities: dict[str, str]) -> tuple[str, str | None, str, int | None] | None:
    """(subject, session, task, run) of a motion file limbkit can group; None for other entity sets."""
    if set(entities) - {"sub", "ses", "task", "tracksys", "run", "suffix", "extension"}:
        return None
    if not {"sub", "task", "tracksys"} <= set(entities):
        return None
    run = entities.get("run")
    if run is not None and not run.isdigit():
        return None
    return entities["sub"], entities.get("ses"), entities["task"], int(run) if run is not None else None


def list_sessions(root: Path) -> list[tuple[str, str | None, str, int | None]]:
    """All ``(subject, session, task, run)`` combinations with motion files under ``root``, sorted.

    Raises
    ------
    RecordingFormatError
        A motion file is a symbolic link to a file outside ``root``.
    """
    keys = set()
    for path in _motion_files(root):
        try:
            key = _session_key(parse_bids_filename(path.name))
        except ValueError:
            continue
        if key is not None:
            keys.add(key)
    return sorted(keys, key=lambda k: (k[0], k[1] or "", k[2], -1 if k[3] is None else k[3]))


def read_session(root: Path, subject: str, task: str, session: str | None = None,
                 run: int | None = None) -> Session:
    """Read every tracking system of one trial.

    Raises
    ------
    FileNotFoundError
        When no motion file matches.
    RecordingFormatError
        A file is not in the format, changed after it was written, or a symbolic link out of ``root``.
    """
    root = Path(root)
    folder = _session_dir(root, subject, session) / "motion"
    wanted = (subject, session, task, run)
    recordings: dict[str, Recording] = {}
    filenames = []
    for path in sorted(folder.glob("*_motion.tsv")):
        try:
            entities = parse_bids_filename(path.name)
        except ValueError:
            continue
        if _session_key(entities) == wanted:
            recording = read_recording(path, root=root)
            recordings[recording.tracksys] = recording
            filenames.append(f"motion/{path.name}")
    if not recordings:
        raise FileNotFoundError(f"{folder}: no motion files for sub-{subject} ses-{session} task-{task} run-{run}")
    acq_time = None
    scans_path = _scans_path(root, subject, session)
    if os.path.lexists(scans_path):
        _, rows = _read_scans(scans_path, root)
        times = {row["filename"]: row.get("acq_time", _NA) for row in rows}
        acq_time = next((times[f] for f in filenames if times.get(f, _NA) != _NA), None)
    return Session(subject=subject, task=task, session=session, run=run, recordings=recordings,
                   acq_time=acq_time)


# ----------------------------------------------------------------------------------------------------------------
# Dataset-level files
# ----------------------------------------------------------------------------------------------------------------

def write_dataset_description(root: Path, name: str, *, dataset_type: str = "raw",
                              generated_by: list[dict] | None = None, source_datasets: list[dict] | None = None,
                              license: str = "CC0", authors: list[str] | None = None) -> Path:
    """Write ``dataset_description.json``.

    Parameters
    ----------
    dataset_type : {"raw", "derivative"}
    generated_by : list of dict, optional
        BIDS ``GeneratedBy`` (``[{"Name": ..., "Version": ...}]``); required by BIDS for derivatives, so
        limbkit itself is named when it is omitted there.
    source_datasets : list of dict, optional
        BIDS ``SourceDatasets`` (``[{"URL": ...}]`` or ``[{"DOI": ...}]``).
    """
    if dataset_type not in ("raw", "derivative"):
        raise ValueError(f"dataset_type must be 'raw' or 'derivative', got {dataset_type!r}")
    description: dict[str, Any] = {"Name": name, "BIDSVersion": BIDS_VERSION, "DatasetType": dataset_type,
                                   "License": license}
    if authors:
        description["Authors"] = list(authors)
    if generated_by is None and dataset_type == "derivative":
        from limbkit import __version__

        generated_by = [{"Name": "limbkit", "Version": __version__}]
    if generated_by is not None:
        description["GeneratedBy"] = list(generated_by)
    if source_datasets is not None:
        description["SourceDatasets"] = list(source_datasets)
    path = Path(root) / "dataset_description.json"
    return atomic_write_text(path, _dump_json(description, path))


_PARTICIPANT_COLUMN_DESCRIPTIONS = {
    "participant_id": {"Description": "Participant label, 'sub-<label>'."},
    "age": {"Description": "Age of the participant.", "Units": "year"},
    "sex": {"Description": "Sex of the participant.",
            "Levels": {"M": "male", "F": "female", "O": "other"}},
    "handedness": {"Description": "Handedness of the participant.",
                   "Levels": {"R": "right", "L": "left", "A": "ambidextrous"}},
}


def write_participants(root: Path, rows: list[dict], descriptions: dict[str, dict] | None = None) -> Path:
    """Write ``participants.tsv`` and ``participants.json``.

    Parameters
    ----------
    rows : list of dict
        One dict per participant; ``participant_id`` is required (``"01"`` is written ``"sub-01"``). Columns
        are the union of the keys in first-seen order; absent values are ``n/a``.
    descriptions : dict, optional
        ``column -> {"Description": ...}`` for columns beyond ``participant_id age sex handedness``.

    Returns
    -------
    Path
        The ``participants.tsv`` path.
    """
    root = Path(root)
    path = root / "participants.tsv"
    if not rows:
        raise ValueError("participants: at least one row is needed")
    columns = ["participant_id"]
    for row in rows:
        if "participant_id" not in row:
            raise ValueError(f"participants row {row!r} has no 'participant_id'")
        columns.extend(k for k in row if k not in columns)
    normalised = []
    for row in rows:
        label = str(row["participant_id"])
        label = label if label.startswith("sub-") else f"sub-{label}"
        _check_label(label[4:], "subject")
        normalised.append({**row, "participant_id": label})
    cells = [_format_column(pd.Series([r.get(c) for r in normalised], dtype=object), path, f"column '{c}'")
             for c in columns]
    atomic_write_text(path, _join_tsv(cells, columns))
    sidecar = {}
    for column in columns:
        if descriptions and column in descriptions:
            sidecar[column] = descriptions[column]
        elif column in _PARTICIPANT_COLUMN_DESCRIPTIONS:
            sidecar[column] = _PARTICIPANT_COLUMN_DESCRIPTIONS[column]
    json_path = root / "participants.json"
    atomic_write_text(json_path, _dump_json(sidecar, json_path))
    return path


def write_readme(root: Path, text: str) -> Path:
    """Write the dataset's ``README.md`` (BIDS wants a README in the root)."""
    path = Path(root) / "README.md"
    return atomic_write_text(path, text if text.endswith("\n") else text + "\n")


# ----------------------------------------------------------------------------------------------------------------
# Validation
# ----------------------------------------------------------------------------------------------------------------

def _limbkit_checks(root: Path, report: ValidationReport) -> None:
    listed: dict[Path, set[str]] = {}
    found = list(root.glob("sub-*/motion/*_motion.tsv")) + list(root.glob("sub-*/ses-*/motion/*_motion.tsv"))
    for path in sorted(found):
        location = path.relative_to(root).as_posix()
        try:
            recording = read_recording(path, root=root)
        except RecordingChangedError as exc:
            report.add(ValidationIssue("limbkit", "RECORDING_CHANGED", str(exc), location))
            continue
        except RecordingFormatError as exc:
            report.add(ValidationIssue("limbkit", "UNREADABLE_RECORDING", str(exc), location))
            continue
        for row in recording.channels.itertuples(index=False):
            problem = channel_name_problem(row.name, row.type, row.tracked_point, row.component)
            if problem:
                report.add(ValidationIssue("limbkit", "CHANNEL_NAME", problem, location))
        own = recording.meta.get("limbkit")
        if not isinstance(own, dict) or "synthetic" not in own:
            report.add(ValidationIssue("limbkit", "PROVENANCE_MISSING",
                                       "meta['limbkit']['synthetic'] is absent: cannot tell simulated from "
                                       "recorded data", location, severity="warning"))
        elif not isinstance(own["synthetic"], bool):
            report.add(ValidationIssue("limbkit", "PROVENANCE_INVALID",
                                       f"meta['limbkit']['synthetic'] must be true or false, got "
                                       f"{own['synthetic']!r}", location))
        elif own["synthetic"]:
            missing = [key for key in ("generator", "seed") if key not in own]
            if missing:
                report.add(ValidationIssue("limbkit", "SYNTHETIC_PROVENANCE",
                                           f"synthetic recording lacks meta['limbkit'] key(s) {missing}", location))
        folder = path.parent.parent
        entities = parse_bids_filename(path.name)
        scans_path = _scans_path(root, entities["sub"], entities.get("ses"))
        if scans_path not in listed:
            try:
                listed[scans_path] = {row["filename"] for row in _read_scans(scans_path, root)[1]}
            except RecordingFormatError as exc:
                report.add(ValidationIssue("limbkit", "UNREADABLE_SCANS", str(exc),
                                           scans_path.relative_to(root).as_posix()))
                listed[scans_path] = set()
        if path.relative_to(folder).as_posix() not in listed[scans_path]:
            report.add(ValidationIssue("limbkit", "NOT_IN_SCANS",
                                       f"not listed in {scans_path.name}", location, severity="warning"))


def validate_dataset(root: Path, *, bids_validator: bool = True, max_rows: int = 1000) -> ValidationReport:
    """Validate a BIDS-motion dataset: the official validator plus limbkit's own checks.

    limbkit's checks: every ``*_motion.tsv`` is readable by :func:`read_recording` (``UNREADABLE_RECORDING``;
    ``RECORDING_CHANGED`` when its files do not match the content digest written with them; a symbolic link out
    of the dataset is unreadable); every channel follows
    ``<tracked_point>_<kind>_<component>`` (:func:`channel_name_problem`); recordings flagged
    ``meta["limbkit"]["synthetic"] = True`` name their ``generator`` and ``seed`` (a missing flag is a
    warning); every motion file is listed in its ``*_scans.tsv`` (warning).

    Parameters
    ----------
    root : Path
        Dataset root.
    bids_validator : bool
        Run the official ``bids-validator-deno`` (raises FileNotFoundError when it is not installed).
    max_rows : int
        Rows per TSV the official validator checks (-1: all).

    Returns
    -------
    ValidationReport
    """
    root = Path(root)
    report = ValidationReport(root=root)
    if bids_validator:
        issues, version = run_bids_validator(root, max_rows=max_rows)
        report.validator_version = version
        for issue in issues:
            report.add(issue)
    _limbkit_checks(root, report)
    return report

