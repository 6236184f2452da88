"""``limbkit repair``: close the recordings an acquisition did not finish (crash, ``kill -9``, power loss).

A recording interrupted between two flushes is readable up to the last one; :func:`repair` drops what a crash
left incomplete (a last line, a capture record), closes the recording at its last complete sample with a
``recording_interrupted`` event, and lists it in the ``*_scans.tsv`` it never reached.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from limbkit._io import read_json_checked
from limbkit.devices.errors import RecordError
from limbkit.devices.recording_files import ACQUISITION_EVENTS_SIDECAR, write_failure_message
from limbkit.devices.transport import read_capture
from limbkit.recording import (
    CONTENT_DIGEST_FIELD,
    RecordingInfo,
    parse_bids_filename,
    read_recording,
    read_scans,
    restamp_recording,
    scans_path,
    update_scans,
    write_recording,
)


@dataclass
class RepairAction:
    """One thing :func:`repair` did: the file and what was done to it."""

    path: Path
    what: str


def repair(root: str | os.PathLike) -> list[RepairAction]:
    """Close the recordings under ``root`` that acquisition did not finish (crash, ``kill -9``, power loss).

    For each ``*_motion.tsv`` whose sidecar says ``"complete": false``: drop an incomplete last line, recompute
    ``RecordingDuration`` and the effective rate, add a ``recording_interrupted`` event at the last sample and
    mark the sidecar complete. Capture files (``sourcedata/**/*.lkcap``) lose an incomplete last record. Every
    recording made by ``limbkit record`` that the subject's (or session's) ``*_scans.tsv`` does not list yet (an
    interrupted one never reached it) is added to it, with the ``acq_time`` of its sidecar. A recording already
    complete whose motion file was cut later (no line end after its last line) loses that incomplete line, and its
    content digest is re-stamped; other complete recordings are left alone. Returns what was done, file by file.

    ``root`` is the dataset folder, or a folder inside it (then only what is below it is repaired).

    Raises
    ------
    RecordError
        ``root`` is not a folder in a BIDS dataset (no ``dataset_description.json`` in it or above), or a file could not
        be written (a full disk, say): the message names the file; what was there is kept, and a second run
        after the cause is fixed finishes the work.
    """
    root = Path(root)
    if not root.exists():
        raise RecordError(f"{root}: no such folder; name the dataset folder that 'limbkit record --out' wrote")
    if not root.is_dir():
        raise RecordError(f"{root}: not a folder; name the dataset folder that 'limbkit record --out' wrote")
    # A folder inside a dataset (a subject's motion folder, say) repairs what is below it.
    dataset = next(
        (folder for folder in (root, *root.resolve().parents) if (folder / "dataset_description.json").is_file()), None
    )
    if dataset is None:
        raise RecordError(
            f"{root}: not a BIDS dataset (no dataset_description.json in it or above it); name the "
            f"dataset folder that 'limbkit record --out' wrote"
        )
    inside = root.resolve().relative_to(dataset.resolve()) if dataset is not root else Path()
    captures = root if "sourcedata" in inside.parts else dataset / "sourcedata" / inside
    actions: list[RepairAction] = []
    current = root
    try:
        for capture_path in sorted(captures.rglob("*.lkcap")) if captures.is_dir() else []:
            current = capture_path
            _repair_capture(capture_path, actions)
        scans: dict[Path, dict[str, str | None]] = {}
        for motion_path in sorted(root.rglob("*_motion.tsv")):
            if "sourcedata" in (inside / motion_path.relative_to(root)).parts:
                continue
            current = motion_path
            _repair_motion(dataset, motion_path, actions, scans)
        for scans_file, entries in scans.items():
            current = scans_file
            _update_scans_file(scans_file, entries, actions)
    except OSError as error:
        raise RecordError(
            f"{write_failure_message(error, current)}; nothing already there was lost: fix the cause (free "
            f"disk space), then run 'limbkit repair {root}' again"
        ) from None
    return actions


def _repair_capture(capture_path: Path, actions: list[RepairAction]) -> None:
    capture = read_capture(capture_path)
    if capture.truncated_bytes:
        size = capture_path.stat().st_size
        with open(capture_path, "r+b") as handle:
            handle.truncate(size - capture.truncated_bytes)
        actions.append(
            RepairAction(capture_path, f"removed an incomplete last record ({capture.truncated_bytes} bytes)")
        )


def _repair_motion(
    root: Path, motion_path: Path, actions: list[RepairAction], scans: dict[Path, dict[str, str | None]]
) -> None:
    json_path = motion_path.with_name(motion_path.name[: -len("_motion.tsv")] + "_motion.json")
    try:
        meta = read_json_checked(json_path, what="motion sidecar")
    except (OSError, ValueError):
        return
    info = RecordingInfo(meta if isinstance(meta, dict) else {})
    acquisition = info.get("acquisition")
    interrupted = isinstance(acquisition, dict) and not acquisition.get("complete", True)
    if not interrupted and _cut_last_line(motion_path, actions) and CONTENT_DIGEST_FIELD in info:
        # the file was cut after it was closed (a full disk, a crash while copying it): what is left is what
        # was written, less the incomplete line just removed
        restamp_recording(motion_path)
        actions.append(RepairAction(motion_path, "content digest re-stamped after removing the incomplete line"))
    if not isinstance(acquisition, dict):
        return  # not written by 'limbkit record'
    if interrupted:
        _cut_last_line(motion_path, actions)
        if not motion_path.stat().st_size:
            actions.append(RepairAction(motion_path, "no complete sample: the recording is empty; left as it is"))
            return
        # the sidecar's digest is of an earlier flush (or none yet): the recording is re-stamped when written below
        recording = read_recording(motion_path, check_content_digest=False)
        last = float(recording.time[-1])
        event = pd.DataFrame([{"onset": last, "duration": 0.0, "trial_type": "recording_interrupted", "missed": None}])
        events = recording.events
        if "missed" not in events.columns:
            events = events.assign(missed=None)
        recording.events = pd.concat([events, event], ignore_index=True) if len(events) else event
        recording.events["missed"] = recording.events["missed"].astype("object")
        levels = dict(((recording.events_sidecar or {}).get("trial_type") or {}).get("Levels") or {})
        recording.events_sidecar = json.loads(json.dumps(ACQUISITION_EVENTS_SIDECAR))
        recording.events_sidecar["trial_type"]["Levels"] = {
            **levels,
            **ACQUISITION_EVENTS_SIDECAR["trial_type"]["Levels"],
        }
        recording.meta = {
            k: v for k, v in recording.meta.items() if k not in ("RecordingDuration", "SamplingFrequencyEffective")
        }
        acquisition = dict(
            acquisition,
            complete=True,
            samples=recording.n_samples,
            repaired="closed by 'limbkit repair' after an interrupted acquisition",
        )
        recording.meta["limbkit"] = dict(recording.info, acquisition=acquisition)
        stem = motion_path.name[: -len("_motion.tsv")]
        write_recording(recording, motion_path.parent, stem)
        actions.append(
            RepairAction(
                motion_path,
                f"closed at its last complete sample ({recording.n_samples} "
                f"samples, {last:.3f} s); 'recording_interrupted' event added",
            )
        )
    elif not motion_path.stat().st_size:
        return
    _scans_entry(root, motion_path, info.get("acq_time"), scans)


def _cut_last_line(motion_path: Path, actions: list[RepairAction]) -> bool:
    """Remove an incomplete last line (no line end) from ``motion_path``; True when there was one."""
    size = motion_path.stat().st_size
    if not size:
        return False
    with open(motion_path, "r+b") as handle:
        handle.seek(size - 1)
        if handle.read(1) == b"\n":
            return False
        # the incomplete line is at most one line long: look back in blocks for the line end before it
        cut, block = 0, 1 << 16
        position = size
        while position > 0:
            start = max(0, position - block)
            handle.seek(start)
            chunk = handle.read(position - start)
            newline = chunk.rfind(b"\n")
            if newline >= 0:
                cut = start + newline + 1
                break
            position = start
        handle.truncate(cut)
    actions.append(RepairAction(motion_path, f"removed an incomplete last line ({size - cut} bytes)"))
    return True


def _scans_entry(root: Path, motion_path: Path, acq_time, scans: dict[Path, dict[str, str | None]]) -> None:
    """Note ``motion_path`` for its ``*_scans.tsv`` unless it is listed there already."""
    try:
        entities = parse_bids_filename(motion_path.name)
    except ValueError:
        return
    subject, session = entities.get("sub"), entities.get("ses")
    if subject is None:
        return
    scans_file = scans_path(root, subject, session)
    try:
        filename = motion_path.resolve().relative_to(scans_file.parent.resolve()).as_posix()
    except ValueError:  # not in the BIDS layout (sub-<s>/[ses-<x>/]motion): no scans table lists it
        return
    if scans_file.exists():
        _, rows = read_scans(scans_file)
        if any(row.get("filename") == filename for row in rows):
            return
    text = acq_time if isinstance(acq_time, str) and acq_time else None
    scans.setdefault(scans_file, {})[filename] = text[:19] if text else None


def _update_scans_file(scans_file: Path, entries: dict[str, str | None], actions: list[RepairAction]) -> None:
    update_scans(scans_file, entries)
    for filename in sorted(entries):
        actions.append(
            RepairAction(
                scans_file,
                f"listed {filename}"
                + (f" (acq_time {entries[filename]})" if entries[filename] else " (no acq_time in its sidecar)"),
            )
        )


__all__ = ["repair", "RepairAction"]
