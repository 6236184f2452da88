"""What the text loaders share: the report of what a loader kept and dropped (:class:`LoadReport`), and the
reading of text lines and numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class DroppedRow:
    """A line of a data file that was not loaded: 1-based line number, number of fields, and why."""

    line: int
    fields: int
    reason: str


@dataclass(frozen=True)
class LoadReport:
    """What a loader kept, dropped and replaced.

    Attributes
    ----------
    path : str
        The file.
    layout : str
        The column mapping used, in words.
    header_fields, row_fields : int
        Names in the header; fields of the rows that were loaded.
    lines_read : int
        Data lines after the header (blank lines included).
    rows_loaded : int
        Rows in the returned table.
    dropped : tuple of DroppedRow
        Every line not loaded, with its reason.
    missing_values : dict
        Column -> number of values that were the missing-value code (666) and are NaN in the table.
    notes : tuple of str
        Anything else worth knowing (non-increasing time stamps, lines of other kinds that were skipped).
    """

    path: str
    layout: str
    header_fields: int
    row_fields: int
    lines_read: int
    rows_loaded: int
    dropped: tuple[DroppedRow, ...]
    missing_values: dict[str, int]
    notes: tuple[str, ...] = ()

    @property
    def n_missing(self) -> int:
        """Total number of missing values set to NaN."""
        return sum(self.missing_values.values())

    def summary(self) -> str:
        """One paragraph for a notebook or a log."""
        name = Path(self.path).name
        lines = [f"{name}: {self.rows_loaded} of {self.lines_read} data lines loaded ({self.layout})"]
        if self.dropped:
            shown = ", ".join(f"line {d.line} ({d.reason})" for d in self.dropped[:5])
            more = f" and {len(self.dropped) - 5} more" if len(self.dropped) > 5 else ""
            lines.append(f"dropped {len(self.dropped)}: {shown}{more}")
        missing = {k: v for k, v in self.missing_values.items() if v}
        if missing:
            lines.append("missing (666 -> NaN): " + ", ".join(f"{k} {v}" for k, v in missing.items()))
        lines.extend(self.notes)
        return "; ".join(lines)


def read_text_lines(path: Path) -> list[str]:
    """The lines of a UTF-8 text file; ValueError names the file and the first byte that is not UTF-8."""
    try:
        return path.read_text(encoding="utf-8", errors="strict").splitlines()
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not a text file (byte {exc.start} is not UTF-8)") from None


def is_number(text: str) -> bool:
    """Whether ``float(text)`` accepts ``text``."""
    try:
        float(text)
    except ValueError:
        return False
    return True
