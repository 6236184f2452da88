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

The package, in the order a reader meets it:

=====================  ==================================================================================
:mod:`.model`          Recording, Session (the data model); :mod:`.info`: RecordingInfo, ``meta["limbkit"]``
                       with types
:mod:`.channels`       the channel vocabulary: kinds, BIDS types, reference frames, the naming convention
:mod:`.names`          BIDS file names and folders
:mod:`.text_io`        JSON and TSV text read and written; :mod:`.number_grammar`: the numbers in the cells
:mod:`.sidecars`       ``*_motion.json`` and ``*_channels.json`` content
:mod:`.digest`         the content digest stamped on write and checked on read
:mod:`.writing`        write_recording, write_session; :mod:`.scans`: the ``*_scans.tsv`` tables
:mod:`.reading`        read_recording, read_session, list_sessions, restamp_recording
:mod:`.dataset_files`  dataset_description.json, participants, README
:mod:`.validation`     validate_dataset
:mod:`.errors`         RecordingFormatError, RecordingChangedError
=====================  ==================================================================================
"""

from __future__ import annotations

from limbkit.bids import BIDS_VERSION, ValidationIssue, ValidationReport
from limbkit.recording.channels import (
    CHANNEL_COLUMN_DESCRIPTIONS,
    CHANNEL_COLUMNS,
    CHANNEL_TYPES,
    MOTION_CHANNEL_TYPES,
    REFERENCE_FRAMES,
    channel_name_problem,
)
from limbkit.recording.dataset_files import write_dataset_description, write_participants, write_readme
from limbkit.recording.digest import CONTENT_DIGEST_FIELD, recording_content_digest, with_content_digest
from limbkit.recording.errors import RecordingChangedError, RecordingFormatError
from limbkit.recording.info import RecordingInfo
from limbkit.recording.model import Recording, Session
from limbkit.recording.names import bids_stem, check_label, parse_bids_filename, scans_path
from limbkit.recording.number_grammar import NUMBER_GRAMMAR
from limbkit.recording.reading import list_sessions, read_recording, read_session, restamp_recording
from limbkit.recording.scans import read_scans, update_scans
from limbkit.recording.sidecars import channels_sidecar, motion_sidecar
from limbkit.recording.text_io import dump_json, join_tsv, read_json
from limbkit.recording.validation import validate_dataset
from limbkit.recording.writing import events_columns, format_motion_rows, write_recording, write_session

__all__ = [
    "BIDS_VERSION",
    "CHANNEL_COLUMN_DESCRIPTIONS",
    "CHANNEL_COLUMNS",
    "CHANNEL_TYPES",
    "MOTION_CHANNEL_TYPES",
    "REFERENCE_FRAMES",
    "CONTENT_DIGEST_FIELD",
    "NUMBER_GRAMMAR",
    "Recording",
    "RecordingChangedError",
    "RecordingFormatError",
    "RecordingInfo",
    "Session",
    "ValidationIssue",
    "ValidationReport",
    "bids_stem",
    "channel_name_problem",
    "channels_sidecar",
    "format_motion_rows",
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
    # Helpers of the file format that the live recorder and the calibration pipeline write and read with.
    "check_label",
    "dump_json",
    "events_columns",
    "join_tsv",
    "read_json",
    "read_scans",
    "scans_path",
    "update_scans",
]
