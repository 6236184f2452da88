"""One device's BIDS-motion files, written while it records: appended in whole lines, synced, never lost.

:class:`IncrementalRecording` queues the samples of one device and appends them to its ``*_motion.tsv`` at each
flush, with one ``write`` call of whole lines and an ``fsync``; its sidecars are replaced atomically after the rows,
the motion sidecar last, with the content digest of all that was written. :data:`ACQUISITION_EVENTS_SIDECAR`
describes the events acquisition writes (counter gaps, disconnections, interruptions).
"""

from __future__ import annotations

import collections
import copy
import hashlib
import json
import os
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
import pandas as pd

from limbkit._io import atomic_write_text
from limbkit.devices.errors import RecordError
from limbkit.recording import (
    CHANNEL_TYPES,
    Recording,
    dump_json,
    events_columns,
    format_motion_rows,
    join_tsv,
    motion_sidecar,
    recording_content_digest,
    with_content_digest,
    write_recording,
)

RECENT_SAMPLES = 4096
"""Samples per device kept in memory for a live view (about 40 s at 100 Hz)."""

ACQUISITION_EVENTS_SIDECAR: dict[str, dict[str, Any]] = {
    "trial_type": {
        "Description": "What happened during acquisition.",
        "Levels": {
            "samples_missed": "the device's sequence counter skipped: 'missed' samples or reports were lost",
            "device_disconnected": "the device stopped answering; no data from onset to the end of the recording",
            "recording_interrupted": "acquisition ended abruptly (crash or kill) and 'limbkit repair' closed the "
            "recording at its last complete sample",
        },
    },
    "missed": {
        "Description": "Number of samples (MTx) or reports (PS Move) the device counter says were lost; "
        "n/a for other events.",
        "Units": "count",
    },
}


def _channel_table(reader, tracksys: str, placement: str | None = None):
    """Recording.channels (and the integer flag per column) for a reader's channel list.

    With ``placement`` (:meth:`limbkit.placement.Placement.text`), the BIDS ``placement`` column holds it on every
    channel of the device.
    """
    rows, integer = [], []
    components = {1: ("",), 3: ("x", "y", "z"), 4: ("w", "x", "y", "z")}
    for spec in reader.channels():
        point = spec.tracked_point or tracksys
        for component in components[spec.width]:
            name = f"{point}_{spec.kind}_{component}" if component else f"{point}_{spec.kind}"
            bids_component = (f"quat_{component}" if spec.kind == "ori" else component) or "n/a"
            rows.append(
                {
                    "name": name,
                    "component": bids_component,
                    "type": CHANNEL_TYPES[spec.kind],
                    "tracked_point": point,
                    "units": spec.units,
                    "reference_frame": spec.reference_frame,
                    "raw_units": spec.raw_units,
                    "description": spec.description,
                }
            )
            integer.append(spec.integer)
    columns = ["name", "component", "type", "tracked_point", "units", "reference_frame", "raw_units", "description"]
    if placement is not None:
        columns.insert(5, "placement")
        for row in rows:
            row["placement"] = placement
    return pd.DataFrame({c: pd.Series([r[c] for r in rows], dtype="str") for c in columns}), integer


class IncrementalRecording:
    """The BIDS files of one device, appended to while it records.

    Parameters
    ----------
    root : Path
        Dataset root.
    stem : str
        BIDS stem, e.g. ``sub-01_task-recording_tracksys-mtx1_run-1``.
    folder : Path
        ``root/sub-<s>/[ses-<x>/]motion``.
    reader : Reader
        Configured reader (its channels, rate and device facts go into the sidecars).
    tracksys : str
    meta : dict
        ``*_motion.json`` content (TaskName, Manufacturer, ... and ``limbkit``).
    """

    def __init__(
        self,
        folder: Path,
        stem: str,
        reader,
        tracksys: str,
        meta: dict,
        *,
        placement: str | None = None,
        event_levels: dict | None = None,
    ) -> None:
        self.folder, self.stem, self.reader, self.tracksys = Path(folder), stem, reader, tracksys
        self.motion_path = self.folder / f"{stem}_motion.tsv"
        self.channels, self._integer = _channel_table(reader, tracksys, placement)
        self.events_sidecar = copy.deepcopy(ACQUISITION_EVENTS_SIDECAR)
        """The ``*_events.json`` content: the acquisition levels, and a protocol's (``event_levels``)."""
        self.events_sidecar["trial_type"]["Levels"].update(event_levels or {})
        self.names = self.channels["name"].tolist()
        self.meta = dict(meta)
        self._times: list[float] = []
        self._pending: list[tuple[float, list]] = []
        self.events: list[dict] = []
        self._events_dirty = True
        self._last_time = -np.inf
        self._file: BinaryIO | None = None
        self.samples_written = 0
        self.recent: collections.deque = collections.deque(maxlen=RECENT_SAMPLES)
        """The latest samples as (time, row), for a live view (:class:`LivePlot`)."""

    # -- samples and events ----------------------------------------------------------------------------------
    def add(self, time_s: float, values: dict) -> float:
        """Queue one sample (``values``: kind -> tuple); returns the time written (made non-decreasing)."""
        time_s = max(float(time_s), self._last_time)
        self._last_time = time_s
        row: list = []
        for spec in self.reader.channels():
            value = values[spec.key]
            row.extend(value if isinstance(value, (tuple, list)) else (value,))
        self._pending.append((time_s, row))
        self.recent.append((time_s, row))
        return time_s

    def add_event(self, onset_s: float, duration_s: float, trial_type: str, missed=None) -> dict:
        """Add an event (written at the next flush); returns it."""
        event = {
            "onset": float(onset_s),
            "duration": max(float(duration_s), 0.0),
            "trial_type": trial_type,
            "missed": missed,
        }
        self.events.append(event)
        self._events_dirty = True
        return event

    @property
    def samples_added(self) -> int:
        """Samples added so far: those written and those queued for the next flush."""
        return self.samples_written + len(self._pending)

    @property
    def latest_time(self) -> float | None:
        """The time of the latest sample added (written or queued), or None before the first one."""
        return self._last_time if self._times or self._pending else None

    def extend_disconnections(self, end_s: float) -> None:
        """Make every ``device_disconnected`` event last until ``end_s`` (the end of the recording)."""
        for event in self.events:
            if event["trial_type"] == "device_disconnected":
                event["duration"] = max(end_s - event["onset"], 0.0)
                self._events_dirty = True

    # -- writing ---------------------------------------------------------------------------------------------
    def _samples_frame(self, rows):
        data = {}
        columns = list(zip(*(row for _, row in rows), strict=True))
        for j, name in enumerate(self.names):
            dtype = np.int64 if self._integer[j] else np.float64
            data[name] = np.asarray(columns[j], dtype=dtype)
        times = np.asarray([t for t, _ in rows], dtype=np.float64)
        return times, pd.DataFrame(data, index=pd.Index(times, name="time"))

    def _recording(self, samples):
        events = pd.DataFrame(self.events, columns=["onset", "duration", "trial_type", "missed"])
        if len(events):
            events["missed"] = events["missed"].astype("object")
            # a protocol's pose is written when its rest ends, after later events such as a counter gap
            events = events.sort_values("onset", kind="stable").reset_index(drop=True)
        return Recording(
            samples=samples,
            channels=self.channels,
            meta=self.meta,
            events=events,
            tracksys=self.tracksys,
            events_sidecar=self.events_sidecar,
        )

    def flush(self, *, acquisition: dict) -> None:
        """Append the queued rows in one write, sync them, and refresh the sidecars.

        The motion sidecar is rewritten last, with the content digest of everything written so far
        (:func:`limbkit.recording.recording_content_digest`): a running SHA-256 of the motion file's bytes and the
        texts of the other files. A crash between the append and the sidecar leaves a recording marked
        incomplete, whose digest is not checked until ``limbkit repair`` closes it.
        """
        self.meta.setdefault("limbkit", {})["acquisition"] = acquisition
        rows, self._pending = self._pending, []
        if self._file is None:
            if not rows:
                return  # BIDS allows no empty motion file: the files appear with the first samples
            times, samples = self._samples_frame(rows)
            # Claimed before anything is written: a motion file that exists belongs to another recording (one
            # that took this run concurrently) and is never written over.
            try:
                os.close(os.open(self.motion_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            except FileExistsError:
                raise RecordError(
                    f"{self.motion_path} exists: another recording has this run; nothing was written over it"
                ) from None
            write_recording(self._recording(samples), self.folder, self.stem)
            self._motion_sha = hashlib.sha256(self.motion_path.read_bytes())
            self._texts = {
                suffix: self._text_of(suffix)
                for suffix in ("channels.tsv", "channels.json", "events.tsv", "events.json")
            }
            self._file = open(self.motion_path, "ab", buffering=0)  # noqa: SIM115 - appended to at each flush until close()
            self._times.extend(times.tolist())
            self.samples_written += len(rows)
            self._events_dirty = False
            return
        if rows:
            times, samples = self._samples_frame(rows)
            text = format_motion_rows(times, samples, self.motion_path)
            encoded = text.encode()
            data = memoryview(encoded)
            while data:  # unbuffered: one write call of whole lines, unless the disk takes only part of them
                data = data[self._file.write(data) :]
            os.fsync(self._file.fileno())
            self._motion_sha.update(encoded)
            self._times.extend(times.tolist())
            self.samples_written += len(rows)
        # the sidecar's duration and counts follow the data
        index = pd.Index(np.asarray(self._times, dtype=np.float64), name="time")
        shell = self._recording(pd.DataFrame(index=index))
        if self._events_dirty:
            events_path = self.folder / f"{self.stem}_events.tsv"
            header, cells = events_columns(shell.events, events_path)
            self._texts["events.tsv"] = atomic_write_text(events_path, join_tsv(cells, header)).read_text("utf-8")
            events_json = self.folder / f"{self.stem}_events.json"
            self._texts["events.json"] = atomic_write_text(
                events_json, dump_json(self.events_sidecar, events_json)
            ).read_text("utf-8")
            self._events_dirty = False
        json_path = self.folder / f"{self.stem}_motion.json"
        sidecar = json.loads(dump_json(motion_sidecar(shell), json_path))
        channels_text = self._texts["channels.tsv"]
        assert channels_text is not None  # write_recording always writes channels.tsv
        digest = recording_content_digest(
            self._motion_sha.hexdigest(),
            channels_text,
            self._texts["events.tsv"],
            sidecar,
            channels_json_text=self._texts["channels.json"],
            events_json_text=self._texts["events.json"],
        )
        atomic_write_text(json_path, dump_json(with_content_digest(sidecar, digest), json_path))

    def _text_of(self, suffix: str) -> str | None:
        path = self.folder / f"{self.stem}_{suffix}"
        return path.read_text(encoding="utf-8") if path.exists() else None

    def close(self) -> None:
        """Close the motion file (what was flushed stays)."""
        if self._file is not None:
            self._file.close()


def write_failure_message(error: BaseException, path: Path) -> str:
    """One line naming the file a write failed on (the error's own file name when it has one) and why."""
    if isinstance(error, OSError):
        return f"{error.filename or path}: {error.strerror or error}"
    return str(error)


__all__ = ["IncrementalRecording", "ACQUISITION_EVENTS_SIDECAR", "RECENT_SAMPLES", "write_failure_message"]
