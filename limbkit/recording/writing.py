"""Writing Recordings and Sessions as BIDS-motion files: every value checked and formatted before the first file is
touched, each file replaced atomically, the content digest stamped in the sidecar.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

from limbkit._io import atomic_write_text
from limbkit.recording.channels import CHANNEL_COLUMNS, MOTION_CHANNEL_TYPES, TIME_CHANNEL_NAMES
from limbkit.recording.digest import recording_content_digest, sha256_hex, with_content_digest
from limbkit.recording.errors import RecordingFormatError
from limbkit.recording.model import Recording, Session, empty_events
from limbkit.recording.names import bids_stem, check_label, scans_path, session_dir
from limbkit.recording.scans import update_scans
from limbkit.recording.sidecars import channels_sidecar, motion_sidecar
from limbkit.recording.text_io import NA, dump_json, format_column, join_tsv

_ACQ_TIME_RE = re.compile(r"^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d{1,6})?Z?$")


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
    for position, (name, column) in enumerate(zip(names, columns, strict=True)):
        if name != column:
            raise RecordingFormatError(
                f"{motion_path}: channels row {position} is '{name}' but samples column {position} is "
                f"'{column}' (the channels table must list the samples columns in the same order)"
            )
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise RecordingFormatError(f"{motion_path}: duplicate channel name(s) {duplicates}")
    reserved = [n for n in names if isinstance(n, str) and n.lower() in TIME_CHANNEL_NAMES]
    if reserved:
        raise RecordingFormatError(
            f"{motion_path}: channel name '{reserved[0]}' is reserved for the time base (the samples index)"
        )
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
    check_label(recording.tracksys, "tracksys")
    return time_s


def events_columns(events: pd.DataFrame, path: Path) -> tuple[list[str], list[list[str]]]:
    """Header and columns of cells of an events table (``onset``, ``duration`` first), checked for writing."""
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
    cells = [format_column(events[c], path, f"events column '{c}'") for c in order]
    return [str(c) for c in order], cells


def format_motion_rows(time_s: np.ndarray, samples: pd.DataFrame, path: Path) -> str:
    """``*_motion.tsv`` lines (time base first, then every ``samples`` column), as :func:`write_recording`
    writes them; used as is by writers that append rows while recording (:mod:`limbkit.devices.recorder`).
    """
    cells = [format_column(np.asarray(time_s, dtype=np.float64), path, "time")]
    for name in samples.columns:
        cells.append(format_column(samples[name], path, f"channel '{name}'"))
    return join_tsv(cells, None)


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
        recording = Recording(
            recording.samples,
            recording.channels,
            {**recording.meta, "TaskName": task_name},
            recording.events,
            recording.tracksys,
            recording.channels_sidecar,
            recording.events_sidecar,
        )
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
    time_row = {"name": "time", "component": NA, "type": "LATENCY", "tracked_point": NA, "units": "s"}
    channel_cells = []
    for column in header:
        cells = format_column(channel_table[column].reset_index(drop=True), channels_path, f"column '{column}'")
        channel_cells.append([time_row.get(column, NA)] + cells)
    channels_text = join_tsv(channel_cells, header)
    channels_json_text = dump_json(channels_sidecar(recording, channels_json_path), channels_json_path)
    # An events file is written even without events: the validator expects one per task recording, and a
    # header-only file keeps the events columns.
    events = recording.events if recording.events is not None else empty_events()
    events_header, events_cells = events_columns(events.reset_index(drop=True), events_path)
    events_text = join_tsv(events_cells, events_header)
    events_json_text = dump_json(recording.events_sidecar, events_json_path) if recording.events_sidecar else None
    motion_text = format_motion_rows(time_s, recording.samples, motion_path)
    sidecar = json.loads(dump_json(motion_sidecar(recording), json_path))  # as a reader will see it
    digest = recording_content_digest(
        sha256_hex(motion_text),
        channels_text,
        events_text,
        sidecar,
        channels_json_text=channels_json_text,
        events_json_text=events_json_text,
    )
    try:
        motion_json_text = dump_json(with_content_digest(sidecar, digest), json_path)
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
    check_label(session.subject, "subject")
    check_label(session.task, "task")
    if session.session is not None:
        check_label(session.session, "session")
    if session.acq_time is not None and not _ACQ_TIME_RE.match(session.acq_time):
        raise ValueError(f"acq_time must look like YYYY-MM-DDThh:mm:ss[.ffffff][Z], got {session.acq_time!r}")
    if not session.recordings:
        raise ValueError(f"session sub-{session.subject} task-{session.task} has no recordings")
    folder = session_dir(root, session.subject, session.session) / "motion"
    written: list[Path] = []
    scans: dict[str, str | None] = {}
    for label, recording in session.recordings.items():
        if recording.tracksys != label:
            raise ValueError(
                f"session.recordings key '{label}' differs from its recording's tracksys '{recording.tracksys}'"
            )
        stem = bids_stem(session.subject, session.task, label, session.session, session.run)
        written.extend(write_recording(recording, folder, stem, task_name=session.task))
        scans[f"motion/{stem}_motion.tsv"] = session.acq_time
    written.append(update_scans(scans_path(root, session.subject, session.session), scans))
    return written
