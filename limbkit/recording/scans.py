"""The ``*_scans.tsv`` table of a subject (or session): which motion files there are and when each was acquired."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from limbkit._io import atomic_write_text
from limbkit.recording.errors import RecordingFormatError
from limbkit.recording.text_io import NA, join_tsv, read_table


def read_scans(path: Path, root: Path | None = None) -> tuple[list[str], list[dict[str, str]]]:
    """Header and rows (``column -> cell``) of a scans table; a missing file is an empty table."""
    if not os.path.lexists(path):
        return ["filename", "acq_time"], []
    header, rows = read_table(path, what="scans", root=root)
    if "filename" not in header:
        raise RecordingFormatError(f"{path}, line 1: scans table needs a 'filename' column")
    return header, [dict(zip(header, row, strict=True)) for row in rows]


def update_scans(path: Path, entries: Mapping[str, str | None]) -> Path:
    """Add or update the rows ``filename -> acq_time`` (None: ``n/a``) of a scans table, sorted by file name."""
    header, rows = read_scans(path)
    if "acq_time" not in header:
        header.insert(1, "acq_time")
    by_name = {row["filename"]: row for row in rows}
    for filename, acq_time in entries.items():
        row = by_name.setdefault(filename, {c: NA for c in header})
        row["filename"] = filename
        row["acq_time"] = acq_time if acq_time is not None else NA
    ordered = [by_name[name] for name in sorted(by_name)]
    columns = [[row.get(c, NA) for row in ordered] for c in header]
    return atomic_write_text(path, join_tsv(columns, header))
