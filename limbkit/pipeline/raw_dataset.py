"""The raw dataset as ``limbkit calibrate`` sees it: its recordings (sidecars and events, not samples), grouped by
physical device unit (:func:`scan_dataset`), and what is to be done with each unit (calibrate, pass through, copy).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from limbkit.calibration import POSES, CalibrationError
from limbkit.calibration.turntable import TURN360_EVENT, TURNTABLE_EVENT
from limbkit.calibration.unit import (
    FACTORY_CALIBRATED,
    FACTORY_CALIBRATED_MANUFACTURERS,
    MAG_POSE_EVENT,
    SIXPOS_TASKS,
    device_id_of,
)
from limbkit.recording import RecordingFormatError, RecordingInfo, parse_bids_filename, read_json

_FILE_SUFFIXES = ("_motion.tsv", "_motion.json", "_channels.tsv", "_channels.json", "_events.tsv", "_events.json")


def recording_stem(motion_path: Path) -> str:
    """The BIDS stem of a recording: its motion file's name without ``_motion.tsv``."""
    return motion_path.name[: -len("_motion.tsv")]


def recording_files(motion_path: Path) -> list[Path]:
    """The files of one recording that exist (motion, channels, events, and their sidecars)."""
    stem = recording_stem(motion_path)
    return [
        motion_path.with_name(stem + suffix)
        for suffix in _FILE_SUFFIXES
        if motion_path.with_name(stem + suffix).exists()
    ]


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
        return self.with_events(lambda types: any(TURN360_EVENT.match(t) for t in types))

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
        found = self.with_events(lambda types: any(MAG_POSE_EVENT.match(t) for t in types))
        return found[0] if found else None

    @property
    def turntable(self) -> list[RecordingEntry]:
        """Turntable runs: an event ``turntable_<rpm>rpm``."""
        return self.with_events(lambda types: any(TURNTABLE_EVENT.match(t) for t in types))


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
    info = RecordingInfo(meta)
    if tracksys == "truth" or info.get("device") == "truth" or info.get("calibration_id"):
        return "copy"
    if info.get("device") in FACTORY_CALIBRATED or meta.get("Manufacturer") in FACTORY_CALIBRATED_MANUFACTURERS:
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
            meta = read_json(path.with_name(recording_stem(path) + "_motion.json"))
        except (ValueError, RecordingFormatError) as exc:
            raise CalibrationError(str(exc)) from None
        tracksys = entities.get("tracksys")
        if not tracksys:
            raise CalibrationError(f"{path}: file name has no tracksys-<label> entity")
        info = RecordingInfo(meta)
        device_id = device_id_of(meta, tracksys)
        entry = RecordingEntry(
            path=path,
            relative=path.relative_to(root).as_posix(),
            tracksys=tracksys,
            task=entities.get("task", ""),
            run=int(entities["run"]) if str(entities.get("run", "")).isdigit() else None,
            device_id=device_id,
            device=str(info.get("device", "")),
            model=str(meta.get("ManufacturersModelName", "")),
            trial_types=_read_trial_types(path.with_name(recording_stem(path) + "_events.tsv")),
            action=_action_of(tracksys, meta),
        )
        key = f"truth/{entry.relative}" if entry.action == "copy" and tracksys == "truth" else device_id
        unit = units.setdefault(
            key,
            DeviceUnit(
                device_id=device_id, tracksys=tracksys, device=entry.device, model=entry.model, action=entry.action
            ),
        )
        if unit.tracksys != tracksys:
            raise CalibrationError(
                f"{path}: device id {device_id!r} is also used by tracksys '{unit.tracksys}'; "
                f"each unit needs its own id (meta['limbkit']['device_id'] or "
                f"DeviceSerialNumber)"
            )
        if entry.action == "calibrate" and unit.action != "calibrate":
            unit.action = "calibrate"
        unit.recordings.append(entry)
    return units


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
