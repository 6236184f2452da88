"""Reading Recordings and Sessions from BIDS-motion files: every format check, then the content digest; and the
sessions a dataset holds.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from limbkit._io import MAX_TEXT_BYTES, atomic_write_text
from limbkit.recording.channels import (
    CHANNEL_COLUMNS,
    MOTION_CHANNEL_TYPES,
    NUMERIC_CHANNEL_COLUMNS,
    TIME_CHANNEL_NAMES,
)
from limbkit.recording.digest import RecordingFiles, strip_content_digest, verify_content_digest, with_content_digest
from limbkit.recording.errors import RecordingFormatError
from limbkit.recording.model import Recording, Session, empty_events
from limbkit.recording.names import parse_bids_filename, scans_path, session_dir
from limbkit.recording.number_grammar import cell_problem, numbers_screen, parse_numbers
from limbkit.recording.scans import read_scans
from limbkit.recording.text_io import (
    NA,
    check_inside_root,
    dump_json,
    json_object,
    read_json_with_text,
    read_text,
    split_lines,
    table_from_lines,
)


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
        if channel_type != "LATENCY" and (name.lower() in TIME_CHANNEL_NAMES or (number == 2 and units == "s")):
            raise RecordingFormatError(
                f"{path}, line {number}, column 'type': channel '{name}' (units '{units}') looks like the time "
                f"base but is of type {channel_type}; the time base is channel 'time' of type LATENCY in 's' "
                f"on the first channel line"
            )
    data: dict[str, Any] = {}
    for j, column in enumerate(header):
        cells = [row[j] for row in rows]
        if column in NUMERIC_CHANNEL_COLUMNS:
            data[column] = pd.Series(
                parse_numbers(cells, path, f"column '{column}'", 2, allow_int=False), dtype="float64"
            )
        else:
            data[column] = pd.Series(cells, dtype="str")
    return pd.DataFrame(data)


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
            values = parse_numbers(cells, path, label, 2, allow_int=False, allow_inf=column != "onset")
            if column == "onset" and np.isnan(values).any():
                raise RecordingFormatError(
                    f"{path}, line {int(np.flatnonzero(np.isnan(values))[0]) + 2}, "
                    f"column 'onset': onset must be a number"
                )
            data[column] = pd.Series(values, dtype="float64")
        elif column == "trial_type":
            data[column] = pd.Series([None if c == NA else c for c in cells], dtype="str")
        else:
            try:
                values = parse_numbers(cells, path, label, 2)
                data[column] = pd.Series(values)
            except RecordingFormatError:
                data[column] = pd.Series([None if c == NA else c for c in cells], dtype="str")
    return pd.DataFrame(data)


def _locate_motion_problem(path: Path, lines: list[str], names: list[str], has_time: bool) -> None:
    """The first cell of the motion file outside the number grammar, as an error (the slow path)."""
    for number, line in enumerate(lines, start=1):
        for j, token in enumerate(line.split("\t")):
            problem = cell_problem(token, allow_inf=not (has_time and j == 0))
            if problem:
                raise RecordingFormatError(f"{path}, line {number}, column {j + 1} ('{names[j]}'): {problem}")


def _optional_text(path: Path, what: str, root: Path | None) -> str | None:
    return read_text(path, what=what, root=root) if os.path.lexists(path) else None


def _read_recording_files(motion_tsv: Path, root: Path | None) -> tuple[Recording, RecordingFiles]:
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

    sidecar, sidecar_text = read_json_with_text(json_path, root)
    meta = strip_content_digest(sidecar)
    if "SamplingFrequency" not in meta:
        raise RecordingFormatError(f"{json_path}: required field 'SamplingFrequency' is missing")
    frequency = meta["SamplingFrequency"]
    if isinstance(frequency, bool) or not isinstance(frequency, (int, float)) or not frequency > 0:
        raise RecordingFormatError(
            f"{json_path}: field 'SamplingFrequency' must be a positive number, got {frequency!r}"
        )
    if not isinstance(meta.get("TaskName"), str):
        raise RecordingFormatError(f"{json_path}: required field 'TaskName' is missing")

    channels_text = read_text(channels_path, what="channels", root=root)
    all_channels = _channels_from_table(channels_path, *table_from_lines(channels_path, split_lines(channels_text)))
    names = all_channels["name"].tolist()
    text = read_text(path, what="motion", max_bytes=MAX_TEXT_BYTES, root=root)
    data = text.encode("utf-8")
    lines = split_lines(text)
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
    if lines and not numbers_screen(data):
        _locate_motion_problem(path, lines, names, has_time)
    columns = list(zip(*(line.split("\t") for line in lines), strict=True)) if lines else [()] * len(names)
    if has_time:
        time_units = all_channels["units"].iloc[0]
        if time_units != "s":
            raise RecordingFormatError(
                f"{channels_path}, line 2: time base '{names[0]}' must be in 's', got '{time_units}'"
            )
        time_s = parse_numbers(columns[0], path, f"column 1 ('{names[0]}')", 1, allow_inf=False, screened=True).astype(
            np.float64
        )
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
        names[j]: parse_numbers(columns[j], path, f"column {j + 1} ('{names[j]}')", 1, screened=True) for j in data_at
    }
    index = pd.Index(time_s, name="time", dtype="float64")
    samples = pd.DataFrame(samples_data, index=index) if samples_data else pd.DataFrame(index=index)
    channels = all_channels.iloc[1:] if has_time else all_channels
    channels = channels.reset_index(drop=True)
    channels_json_text = _optional_text(channels_json_path, "sidecar", root)
    channels_sidecar_obj = json_object(channels_json_text, channels_json_path) if channels_json_text is not None else {}
    events_text = _optional_text(events_path, "events", root)
    events = (
        _events_from_table(events_path, *table_from_lines(events_path, split_lines(events_text)))
        if events_text is not None
        else empty_events()
    )
    events_json_text = _optional_text(events_json_path, "sidecar", root)
    events_sidecar = json_object(events_json_text, events_json_path) if events_json_text is not None else {}
    recording = Recording(
        samples=samples,
        channels=channels,
        meta=meta,
        events=events,
        tracksys=entities["tracksys"],
        channels_sidecar=channels_sidecar_obj,
        events_sidecar=events_sidecar,
    )
    files = RecordingFiles(
        path,
        json_path,
        hashlib.sha256(data).hexdigest(),
        channels_text,
        channels_json_text,
        events_text,
        events_json_text,
        sidecar,
        sidecar_text,
    )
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
        verify_content_digest(files)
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
    return atomic_write_text(files.json_path, dump_json(stamped, files.json_path))


def _motion_files(root: Path) -> list[Path]:
    """The ``*_motion.tsv`` files of a dataset, sorted; one that a symbolic link takes outside ``root`` is an
    error (:func:`check_inside_root`).
    """
    root = Path(root)
    found = list(root.glob("sub-*/motion/*_motion.tsv")) + list(root.glob("sub-*/ses-*/motion/*_motion.tsv"))
    for path in found:
        check_inside_root(path, root)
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


def read_session(root: Path, subject: str, task: str, session: str | None = None, run: int | None = None) -> Session:
    """Read every tracking system of one trial.

    Raises
    ------
    FileNotFoundError
        When no motion file matches.
    RecordingFormatError
        A file is not in the format, changed after it was written, or a symbolic link out of ``root``.
    """
    root = Path(root)
    folder = session_dir(root, subject, session) / "motion"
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
    scans_file = scans_path(root, subject, session)
    if os.path.lexists(scans_file):
        _, rows = read_scans(scans_file, root)
        times = {row["filename"]: row.get("acq_time", NA) for row in rows}
        acq_time = next((times[f] for f in filenames if times.get(f, NA) != NA), None)
    return Session(subject=subject, task=task, session=session, run=run, recordings=recordings, acq_time=acq_time)
