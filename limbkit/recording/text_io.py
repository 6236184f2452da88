"""Low-level text I/O of recording files: JSON sidecars and tab-separated tables read and written, every problem a
:class:`~limbkit.recording.errors.RecordingFormatError` naming the file (and the line or column where it applies).

The number grammar of the cells lives in :mod:`limbkit.recording.number_grammar`.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from limbkit._io import MAX_SIDECAR_BYTES, UnreadableFileError, parse_json_text, read_text_checked
from limbkit.recording.errors import RecordingFormatError

#: The text of a missing value in every table and sidecar (BIDS).


NA = "n/a"


def json_default(value: Any) -> Any:
    """Scalars and arrays of numpy as JSON values (the ``default`` of ``json.dumps``)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def dump_json(obj: Any, path: Path) -> str:
    """``obj`` as the JSON text of a sidecar (indented, strict: no NaN); ``path`` names the file in errors."""
    try:
        return json.dumps(obj, indent=2, ensure_ascii=False, allow_nan=False, default=json_default) + "\n"
    except (TypeError, ValueError) as exc:
        raise RecordingFormatError(f"{path}: cannot write JSON: {exc} (NaN/inf are not JSON; use null)") from exc


def check_inside_root(path: Path, root: Path | None) -> None:
    """Refuse a file that a symbolic link takes out of the dataset ``root`` (no check without a root)."""
    if root is None:
        return
    resolved = Path(os.path.realpath(path))
    base = Path(os.path.realpath(root))
    if resolved != base and base not in resolved.parents:
        raise RecordingFormatError(
            f"{path}: a symbolic link to {resolved}, outside the dataset {root}; only files "
            f"inside the dataset are read (copy the file into it)"
        )


def read_text(
    path: Path, *, what: str, max_bytes: int = MAX_SIDECAR_BYTES, root: Path | None = None, missing: str | None = None
) -> str:
    """The UTF-8 text of one file of a recording, every problem a RecordingFormatError naming the file."""
    check_inside_root(path, root)
    try:
        return read_text_checked(path, max_bytes=max_bytes, what=f"{what} file")
    except FileNotFoundError:
        raise RecordingFormatError(missing or f"{path}: {what} file is missing") from None
    except UnreadableFileError as exc:
        raise RecordingFormatError(str(exc)) from None
    except OSError as exc:  # no permission, an I/O error: still one line naming the file
        raise RecordingFormatError(f"{path}: cannot read the {what} file ({exc.strerror or exc})") from None


def json_object(text: str, path: Path) -> dict:
    """The JSON object of a sidecar's text; anything else is a RecordingFormatError naming ``path``."""
    try:
        obj = parse_json_text(text, path, what="JSON sidecar")
    except UnreadableFileError as exc:
        raise RecordingFormatError(str(exc)) from None
    if not isinstance(obj, dict):
        raise RecordingFormatError(f"{path}: top level must be a JSON object, got {type(obj).__name__}")
    return obj


def read_json_with_text(path: Path, root: Path | None = None) -> tuple[dict, str]:
    """A JSON sidecar (see :func:`read_json`) and its text as read."""
    text = read_text(path, what="sidecar", root=root, missing=f"{path}: required sidecar file is missing")
    return json_object(text, path), text


def read_json(path: Path, root: Path | None = None) -> dict:
    """A JSON sidecar (an object); missing, unreadable, invalid or too deep: RecordingFormatError naming it."""
    return read_json_with_text(path, root)[0]


def _check_cell_text(value: str, path: Path, where: str) -> str:
    if value == "" or any(c in value for c in "\t\n\r"):
        raise RecordingFormatError(
            f"{path}: {where}: value {value!r} is empty or contains a tab/newline (use 'n/a' for missing values)"
        )
    return value


def format_column(values: pd.Series | np.ndarray, path: Path, where: str) -> list[str]:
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
            cells = [NA if c == "nan" else c for c in cells]
        return cells
    if pd.api.types.is_numeric_dtype(dtype):
        raise RecordingFormatError(f"{path}: {where}: unsupported numeric dtype {dtype}")
    cells = []
    for value in series.tolist():
        if value is None or value is pd.NA or (isinstance(value, (float, np.floating)) and math.isnan(value)):
            cells.append(NA)
        elif isinstance(value, (bool, np.bool_)):
            raise RecordingFormatError(f"{path}: {where}: boolean values are not supported")
        elif isinstance(value, (float, np.floating)):
            cells.append(repr(float(value)))
        elif isinstance(value, (int, np.integer)):
            cells.append(str(int(value)))
        else:
            cells.append(_check_cell_text(str(value), path, where))
    return cells


def join_tsv(columns: list[list[str]], header: list[str] | None) -> str:
    """The text of a TSV from its columns of cells (and a header line unless None), every line ended."""
    lines = ["\t".join(header)] if header is not None else []
    lines.extend("\t".join(row) for row in zip(*columns, strict=True))
    return "\n".join(lines) + ("\n" if lines else "")


def split_lines(text: str) -> list[str]:
    """The lines of a text, without their line ends (LF or CR LF)."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return [line[:-1] if line.endswith("\r") else line for line in lines]


def _split_tsv_lines(
    path: Path, *, what: str, root: Path | None = None, max_bytes: int = MAX_SIDECAR_BYTES
) -> list[str]:
    return split_lines(read_text(path, what=what, max_bytes=max_bytes, root=root))


def table_from_lines(path: Path, lines: list[str]) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a TSV's lines; every row must have as many cells as the header."""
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


def read_table(path: Path, *, what: str, root: Path | None = None) -> tuple[list[str], list[list[str]]]:
    """Header and rows of a TSV with a header; every row must have as many cells as the header."""
    return table_from_lines(path, _split_tsv_lines(path, what=what, root=root))
