"""The JSON sidecars a Recording is written with: ``*_motion.json`` (its ``meta`` with the counts derived from the
data) and ``*_channels.json`` (the descriptions of non-BIDS columns and of the reference frames).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from limbkit.recording.channels import (
    BIDS_CHANNEL_COLUMNS,
    CHANNEL_COLUMN_DESCRIPTIONS,
    MOTION_CHANNEL_TYPES,
    REFERENCE_FRAMES,
)
from limbkit.recording.digest import strip_content_digest
from limbkit.recording.errors import RecordingFormatError
from limbkit.recording.model import Recording
from limbkit.recording.text_io import NA

_MOTION_KEY_ORDER = (
    "TaskName",
    "TaskDescription",
    "Instructions",
    "TrackingSystemName",
    "Manufacturer",
    "ManufacturersModelName",
    "DeviceSerialNumber",
    "SoftwareVersions",
    "SamplingFrequency",
    "SamplingFrequencyEffective",
    "RecordingDuration",
    "RecordingType",
    "MissingValues",
    "SubjectArtefactDescription",
    "TrackedPointsCount",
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
    meta = strip_content_digest(recording.meta)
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
        "Manufacturer": NA,
        "ManufacturersModelName": NA,
        "MissingValues": NA,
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
            levels = sorted({v for v in recording.channels[column].tolist() if v != NA})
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
            entry: dict[str, Any] = {
                "LongName": "Reference frame",
                "Description": "Frame in which the channel's values are expressed.",
            }
            entry.update({k: v for k, v in given.items() if k != "Levels"})
            entry["Levels"] = out_levels
            sidecar[column] = entry
        elif column in custom:
            sidecar[column] = custom[column]
        elif column in CHANNEL_COLUMN_DESCRIPTIONS:
            sidecar[column] = CHANNEL_COLUMN_DESCRIPTIONS[column]
        elif column not in BIDS_CHANNEL_COLUMNS:
            raise RecordingFormatError(
                f"{path}: channels column '{column}' is not a BIDS column; describe it in "
                f"recording.channels_sidecar['{column}'] = {{'Description': ...}}"
            )
    for key, value in custom.items():
        sidecar.setdefault(key, value)
    return sidecar
