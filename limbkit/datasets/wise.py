"""WISE (rashwinr/WISE): the IMU-jacket and Kinect joint-angle trials, the per-repetition peak tables, and which
files of a copy are trials (:func:`wise_survey`, :func:`wise_trials`, :func:`wise_peak_tables`).
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from limbkit.datasets.errors import DatasetCopyWarning
from limbkit.datasets.load_report import DroppedRow, LoadReport, is_number, read_text_lines

_LOG = logging.getLogger(__package__)  # "limbkit.datasets", the logger the docstrings name

# The column mapping. Every trial file starts with a header of 19 names (Timestamp, then Kinect/IMU pairs for
# shoulder flexion, abduction and rotation and for the elbow, per side, with an extra "IMU_<side>Elbow_Pro.-Sup."
# after each elbow pair), but every data row of the published files has 17 fields. The rows are the header
# WITHOUT the two pronation/supination names: time, then (Kinect, IMU) for left shoulder flexion, abduction,
# internal/external rotation and elbow flexion, then the same for the right side. Evidence:
#   1. limbkit's segmentation of the columns read this way finds all 624 repetitions tabulated in the nine
#      `<subject>_true.txt` tables, their Kinect peaks within 4e-5 deg (the tables print 4-5 digits) and their
#      IMU peaks within 1 deg for 621 (99.5 %); read by the header's names, every right-side angle is the field
#      one place to its left, none of the 184 tabulated right-shoulder repetitions is reproduced, and the right
#      elbow's IMU angle (the 18th name) does not exist.
#   2. The missing-value code 666 occurs only in fields 6-7 and 14-15, i.e. in both systems' shoulder rotation
#      for each side under this mapping (the rotation is computed only in some arm postures); under the header's
#      names the right side's 666 would straddle "IMU abduction" and "Kinect rotation".
#   3. The WISE recording script writes 17 values per row in this order (`final_routine.m`, one `fprintf` of
#      17 fields per sample), while the function that opens the file (`TitleUpdate_red.m`) writes the 19 names.

WISE_MISSING_VALUE = 666.0
"""The value the WISE recorder writes when an angle is not available."""

_WISE_JOINTS = (
    ("Shoulder_Ext.-Flex.", "shoulder_flexion"),
    ("Shoulder_Abd.-Add.", "shoulder_abduction"),
    ("Shoulder_Int.-Ext.", "shoulder_rotation"),
    ("Elbow_Ext.-Flex.", "elbow_flexion"),
)


def _wise_layouts() -> tuple[tuple[str, ...], tuple[str, ...], tuple[str, ...], tuple[str, ...]]:
    """(header names, header columns, row names, row columns) of the WISE files."""
    header_names, header_columns, row_names, row_columns = ["Timestamp"], ["time"], ["Timestamp"], ["time"]
    for side, side_name in (("Left", "left"), ("Right", "right")):
        for file_name, column in _WISE_JOINTS:
            for system in ("Kinect", "IMU"):
                name = f"{system}_{side}{file_name}"
                header_names.append(name)
                header_columns.append(f"{system.lower()}_{side_name}_{column}")
                row_names.append(name)
                row_columns.append(f"{system.lower()}_{side_name}_{column}")
        header_names.append(f"IMU_{side}Elbow_Pro.-Sup.")
        header_columns.append(f"imu_{side_name}_forearm_pronation")
    return tuple(header_names), tuple(header_columns), tuple(row_names), tuple(row_columns)


WISE_HEADER, _WISE_HEADER_COLUMNS, WISE_ROW_FIELDS, WISE_COLUMNS = _wise_layouts()
"""``WISE_HEADER``: the 19 names of the files' first line. ``WISE_ROW_FIELDS``: the 17 fields every data row
actually holds (the header without the two pronation/supination names). ``WISE_COLUMNS``: limbkit's names of
those 17 fields (``time`` in s, then ``<system>_<side>_<joint>_<motion>`` in deg, e.g. ``imu_left_elbow_flexion``);
the columns of :func:`load_wise_trial`."""

WISE_EXERCISES: dict[str, tuple[str, str]] = {
    "lef": ("left_shoulder_flexion", "left shoulder flexion-extension"),
    "lbd": ("left_shoulder_abduction", "left shoulder abduction-adduction"),
    "lelb": ("left_elbow_flexion", "left elbow flexion-extension, upper arm by the side"),
    "lelb1": ("left_elbow_flexion", "left elbow flexion-extension with the shoulder abducted (about 90 deg)"),
    "lie": ("left_shoulder_rotation", "left shoulder internal-external rotation"),
    "ref": ("right_shoulder_flexion", "right shoulder flexion-extension"),
    "rbd": ("right_shoulder_abduction", "right shoulder abduction-adduction"),
    "relb": ("right_elbow_flexion", "right elbow flexion-extension, upper arm by the side"),
    "relb1": ("right_elbow_flexion", "right elbow flexion-extension with the shoulder abducted (about 90 deg)"),
    "rie": ("right_shoulder_rotation", "right shoulder internal-external rotation"),
}
"""Exercise code (file-name suffix) -> (joint column stem: ``kinect_<stem>`` and ``imu_<stem>``, description).
The ``1`` elbow trials are not plain repeats: the shoulder abduction columns show the arm raised to about 90 deg
(the WISE analysis scripts title them "with abduction")."""


def load_wise_trial(path: Path | str):
    """Read one WISE trial file into a table of joint angles (deg) indexed by time (s).

    The header's 19 names and the rows' 17 fields disagree in every published file; rows are read by the true
    17-field mapping (see :data:`WISE_ROW_FIELDS` and the evidence in the comment above it). A row with the
    header's 19 fields (pronation/supination included) is read by the header's names. Any other row is
    dropped and reported rather than shifted; a field that is not a number drops its row too. ``666`` (the
    recorder's missing-value code) becomes NaN and is counted per column. Values are not otherwise altered
    (e.g. elbow angles of 200 deg and more, an IMU angle wrap, are kept; the analysis decides).

    Parameters
    ----------
    path : path
        A ``<subject>_WISE+KINECT_testing_<date time>_<exercise>.txt`` file.

    Returns
    -------
    samples : pandas.DataFrame
        Index ``time`` (s, as recorded, from the start of the trial); columns :data:`WISE_COLUMNS` without
        ``time`` (plus ``imu_<side>_forearm_pronation`` when any row carries them), float64, deg.
    report : LoadReport

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        The file is empty, not text, or its first line is not the WISE header (names the line and the first
        unexpected name).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"WISE trial file not found: {path}")
    lines = read_text_lines(path)
    if not lines:
        raise ValueError(f"{path}: empty file, expected the WISE header on line 1")
    header = [name.strip() for name in lines[0].lstrip("\ufeff").split(",")]
    if tuple(header) != WISE_HEADER:
        position = next(
            (i for i, (a, b) in enumerate(zip(header, WISE_HEADER, strict=False)) if a != b),
            min(len(header), len(WISE_HEADER)),
        )
        found = header[position] if position < len(header) else "<end of line>"
        expected = WISE_HEADER[position] if position < len(WISE_HEADER) else "<end of line>"
        raise ValueError(
            f"{path}, line 1: not a WISE trial header: field {position + 1} is {found!r}, expected "
            f"{expected!r} ({len(header)} names, expected {len(WISE_HEADER)})"
        )
    layouts = {len(WISE_ROW_FIELDS): WISE_COLUMNS, len(WISE_HEADER): _WISE_HEADER_COLUMNS}
    rows: dict[int, list[list[float]]] = {n: [] for n in layouts}
    row_lines: dict[int, list[int]] = {n: [] for n in layouts}
    dropped: list[DroppedRow] = []
    for number, line in enumerate(lines[1:], start=2):
        text = line.strip()
        if not text:
            dropped.append(DroppedRow(number, 0, "empty line"))
            continue
        fields = text.split(",")
        if len(fields) not in layouts:
            dropped.append(
                DroppedRow(
                    number,
                    len(fields),
                    f"{len(fields)} fields, expected {len(WISE_ROW_FIELDS)} (or the header's {len(WISE_HEADER)})",
                )
            )
            continue
        names = layouts[len(fields)]
        try:
            values = [float(v) for v in fields]
        except ValueError:
            bad = next(i for i, v in enumerate(fields) if not is_number(v))
            dropped.append(
                DroppedRow(number, len(fields), f"field {bad + 1} ({names[bad]}) is {fields[bad]!r}, not a number")
            )
            continue
        rows[len(fields)].append(values)
        row_lines[len(fields)].append(number)

    used = [n for n in layouts if rows[n]]
    columns = list(WISE_COLUMNS[1:])
    if len(WISE_HEADER) in used:
        columns += [c for c in _WISE_HEADER_COLUMNS if c not in WISE_COLUMNS]
    all_columns = ["time", *columns]
    blocks, block_lines = [], []
    for n_fields, names in layouts.items():
        if rows[n_fields]:
            block = np.full((len(rows[n_fields]), len(all_columns)), np.nan)
            block[:, [all_columns.index(c) for c in names]] = np.asarray(rows[n_fields], dtype=float)
            blocks.append(block)
            block_lines.append(np.asarray(row_lines[n_fields], dtype=int))
    values = np.vstack(blocks) if blocks else np.empty((0, len(all_columns)))
    source_lines = np.concatenate(block_lines) if block_lines else np.empty(0, dtype=int)
    order = np.argsort(source_lines, kind="stable")
    values, source_lines = values[order], source_lines[order]
    is_missing = values[:, 1:] == WISE_MISSING_VALUE
    missing = {column: int(count) for column, count in zip(columns, is_missing.sum(axis=0), strict=True)}
    values[:, 1:][is_missing] = np.nan
    table = pd.DataFrame(values, columns=all_columns)
    table.insert(0, "_line", source_lines)
    notes = []
    times = table["time"].to_numpy(dtype=float)
    steps = np.diff(times)
    if np.any(steps <= 0):
        first = int(np.flatnonzero(steps <= 0)[0])
        notes.append(
            f"time does not increase at line {int(table['_line'].iloc[first + 1])} "
            f"({times[first]:g} s -> {times[first + 1]:g} s)"
        )
    samples = table.drop(columns="_line").set_index("time").astype(float)
    samples.index = samples.index.astype(float)
    samples.index.name = "time"
    if used == [len(WISE_ROW_FIELDS)] or not used:
        layout = (
            f"rows of {len(WISE_ROW_FIELDS)} fields = the header's {len(WISE_HEADER)} names without the two "
            "IMU pronation/supination names"
        )
    elif used == [len(WISE_HEADER)]:
        layout = f"rows of {len(WISE_HEADER)} fields read by the header's names"
    else:
        layout = (
            f"mixed: rows of {len(WISE_ROW_FIELDS)} fields (header without pronation/supination) and of "
            f"{len(WISE_HEADER)} fields (by the header)"
        )
    report = LoadReport(
        path=str(path),
        layout=layout,
        header_fields=len(header),
        row_fields=len(WISE_ROW_FIELDS) if used != [len(WISE_HEADER)] else len(WISE_HEADER),
        lines_read=len(lines) - 1,
        rows_loaded=len(samples),
        dropped=tuple(dropped),
        missing_values=missing,
        notes=tuple(notes),
    )
    return samples, report


def load_wise_peaks(path: Path | str):
    """Read a WISE per-repetition peak table (``<subject>_true.txt``, ``_dtw*.txt``, ``_Mean_*SD.txt`` or
    ``<subject>.txt``).

    Two formats exist. The ``_true``-style tables (written by the WISE authors' ``dataanalysis_individual.m``)
    hold, per exercise, rows ``<exercise>,P<j>,<kinect peak>,<imu peak>,<fifth>``, segment rows
    ``<exercise>,R<j>,<rmse>`` and a summary ``<exercise>,RMSE signal: ,<rmse>,RMSE peaks: ,<rmse>``. The fifth
    field of a ``P`` row is not a difference: it is the negated j-th trough of the smoothed Kinect angle (the
    script's ``findpeaks`` of ``-angle``; limbkit's troughs reproduce it). The ``<subject>.txt`` tables hold
    ``<exercise>,<j>,<kinect peak>,<imu peak>,<rmse of the whole trial>``.

    Parameters
    ----------
    path : path
        The table.

    Returns
    -------
    peaks : pandas.DataFrame
        One row per tabulated repetition: ``exercise``, ``repetition`` (1-based), ``kinect_peak_deg``,
        ``imu_peak_deg``, ``kinect_trough_deg`` (NaN in the ``<subject>.txt`` format), ``signal_rmse_deg`` (the
        table's RMSE between the two systems' angles over the trial, NaN when the table has none).
    report : LoadReport
        Lines not understood are dropped and listed; the segment (``R``) rows are counted in the notes.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"WISE peak table not found: {path}")
    lines = read_text_lines(path)
    records, dropped, rmse = [], [], {}
    segment_rows = 0
    for number, line in enumerate(lines, start=1):
        text = line.strip()
        if not text:
            dropped.append(DroppedRow(number, 0, "empty line"))
            continue
        fields = [f.strip() for f in text.split(",")]
        exercise, kind = fields[0], fields[1] if len(fields) > 1 else ""
        if kind.startswith("RMSE signal") and len(fields) >= 3 and is_number(fields[2]):
            rmse[exercise] = float(fields[2])
            continue
        if len(fields) == 3 and kind.startswith("R") and kind[1:].isdigit() and is_number(fields[2]):
            segment_rows += 1
            continue
        if len(fields) == 5 and all(is_number(v) for v in fields[2:]):
            if kind.startswith("P") and kind[1:].isdigit():
                records.append(
                    (
                        number,
                        exercise,
                        int(kind[1:]),
                        float(fields[2]),
                        float(fields[3]),
                        -float(fields[4]),
                        float("nan"),
                    )
                )
                continue
            if kind.isdigit():
                records.append(
                    (number, exercise, int(kind), float(fields[2]), float(fields[3]), float("nan"), float(fields[4]))
                )
                continue
        dropped.append(DroppedRow(number, len(fields), "not a peak, segment or summary row"))
    peaks = pd.DataFrame(
        records,
        columns=[
            "_line",
            "exercise",
            "repetition",
            "kinect_peak_deg",
            "imu_peak_deg",
            "kinect_trough_deg",
            "signal_rmse_deg",
        ],
    )
    from_summary = peaks["exercise"].map(rmse)
    peaks["signal_rmse_deg"] = peaks["signal_rmse_deg"].fillna(from_summary)
    peaks = peaks.drop(columns="_line").reset_index(drop=True)
    notes = (f"{segment_rows} segment RMSE rows (R<j>) not returned",) if segment_rows else ()
    report = LoadReport(
        path=str(path),
        layout="WISE peak table",
        header_fields=0,
        row_fields=5,
        lines_read=len(lines),
        rows_loaded=len(peaks),
        dropped=tuple(dropped),
        missing_values={},
        notes=notes,
    )
    return peaks, report


_WISE_TABLE_SUFFIXES = ("", "_true", "_dtw", "_dtw_normalized", "_Mean_2SD", "_Mean_3SD")
"""File-name endings (after ``<subject>``) of the WISE authors' per-subject result tables."""


@dataclass(frozen=True)
class WiseSurvey:
    """What a WISE folder holds, as :func:`wise_survey` found it.

    Attributes
    ----------
    trials : pandas.DataFrame
        The trial files used: ``subject``, ``exercise``, ``path`` (see :func:`wise_trials`).
    skipped : tuple of (str, str)
        Every folder or file below the root that is neither a trial used nor an expected companion (the licence,
        the authors' result tables), as ``(relative path, reason)``.
    """

    trials: object
    skipped: tuple[tuple[str, str], ...]

    def note(self) -> str:
        """One line per skipped folder or file with the reason; empty when nothing was skipped."""
        if not self.skipped:
            return ""
        lines = [f"WISE: {len(self.skipped)} folder(s)/file(s) skipped, not analysed:"]
        lines += [f"  - {path}: {reason}" for path, reason in self.skipped]
        return "\n".join(lines)


def _wise_trial_name(name: str, subject: str) -> tuple[str | None, str | None]:
    """(exercise, None) for a trial file of ``subject``, else (None, why it is not one); (None, None) for an
    expected companion file (a result table).
    """
    stem = name[:-4] if name.endswith(".txt") else None
    if stem is None:
        return None, "not a WISE text file"
    if stem in {f"{subject}{suffix}" for suffix in _WISE_TABLE_SUFFIXES}:
        return None, None
    parts = stem.split("_")
    if len(parts) >= 2 and parts[1] == "WISE+KINECT":
        if parts[0] != subject:
            return None, f"a recording of subject {parts[0]!r}, not of the folder's subject {subject!r}"
        if len(parts) < 5 or parts[2] != "testing":
            kind = parts[2] if len(parts) > 2 else "unnamed"
            return (
                None,
                f"a WISE+KINECT {kind} recording, not an exercise trial (<subject>_WISE+KINECT_testing_"
                "<date time>_<exercise>.txt)",
            )
        return parts[-1], None
    return None, "not a WISE trial (<subject>_WISE+KINECT_testing_<date time>_<exercise>.txt) or result table"


def wise_survey(root: Path | str) -> WiseSurvey:
    """The WISE trial files below ``root`` and everything skipped, with the reason.

    A subject is a folder whose name is a number (the WISE subject ids); other folders (the upstream ``data_old``,
    ``final``, ...) are skipped. In a subject folder, a trial is ``<subject>_WISE+KINECT_testing_<date time>_
    <exercise>.txt``; the authors' result tables (``<subject>.txt``, ``_true``, ``_dtw``, ``_dtw_normalized``,
    ``_Mean_2SD``, ``_Mean_3SD``) are expected companions; any other file is skipped (offset recordings, files of
    another subject, stray files). Where a subject has several recordings of one exercise, the last recorded
    (latest date and time in the name) is used and the others are skipped. Files directly in ``root`` other
    than the licence and read-me files are skipped.

    Raises
    ------
    FileNotFoundError
        ``root`` is not a folder.
    """
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"WISE folder not found: {root}")
    rows, skipped = [], []
    for item in sorted(root.iterdir()):
        if item.name.startswith("."):
            continue
        if item.is_file():
            if item.name.upper().startswith(("LICENSE", "LICENCE", "README", "UPSTREAM_README")):
                continue
            skipped.append((item.name, "a file beside the subject folders, not in one"))
            continue
        if not item.name.isdigit():
            skipped.append((f"{item.name}/", "not a subject folder (its name is not a numeric subject id)"))
            continue
        for file in sorted(item.iterdir()):
            if file.name.startswith("."):
                continue
            relative = f"{item.name}/{file.name}"
            if file.is_dir():
                skipped.append((f"{relative}/", "a folder inside a subject folder"))
                continue
            exercise, reason = _wise_trial_name(file.name, item.name)
            if exercise is not None:
                rows.append((item.name, exercise, file))
            elif reason is not None:
                skipped.append((relative, reason))
    table = pd.DataFrame(rows, columns=["subject", "exercise", "path"])

    # Several recordings of one exercise: keep the last recorded (date and time in the name; same format in all).
    def recorded(path: Path) -> tuple:
        parts = path.stem.split("_")
        stamp = parts[3] if len(parts) >= 5 else ""
        try:
            date, clock = stamp.split(" ")
            month, day, year = date.split("-")
            return (year, month, day, clock, path.name)
        except ValueError:
            return ("", "", "", "", path.name)

    keep = []
    for _, group in table.groupby(["subject", "exercise"], sort=False):
        ordered = sorted(group.index, key=lambda i: recorded(table.at[i, "path"]))
        keep.append(ordered[-1])
        for i in ordered[:-1]:
            skipped.append(
                (
                    f"{table.at[i, 'subject']}/{table.at[i, 'path'].name}",
                    f"an earlier recording of {table.at[i, 'exercise']!r}; the last one, "
                    f"{table.at[ordered[-1], 'path'].name}, is used",
                )
            )
    table = table.loc[sorted(keep)] if keep else table
    order = {code: i for i, code in enumerate(WISE_EXERCISES)}
    table = table.assign(_order=table["exercise"].map(order).fillna(len(order)))
    table = table.sort_values(["subject", "_order"]).drop(columns="_order").reset_index(drop=True)
    return WiseSurvey(trials=table, skipped=tuple(sorted(skipped)))


def wise_trials(root: Path | str, *, log: Callable[[str], None] | None = None):
    """The WISE trial files below ``root`` (a folder holding one folder per subject).

    What :func:`wise_survey` skipped (non-subject folders such as ``data_old``, stray files, offset recordings,
    earlier recordings of an exercise) is never dropped silently: it is logged (logger ``limbkit.datasets``, level
    WARNING), passed to ``log`` when given, and raised as a :class:`DatasetCopyWarning` (so a notebook shows it).

    Returns
    -------
    pandas.DataFrame
        Columns ``subject`` (str), ``exercise`` (the file-name suffix, a key of :data:`WISE_EXERCISES` for the
        published trials), ``path``; sorted by subject (as text) and exercise order of :data:`WISE_EXERCISES`.
        ``table.attrs["skipped"]`` holds the skipped ``(relative path, reason)`` pairs.
    """
    survey = wise_survey(root)
    table = survey.trials
    table.attrs["skipped"] = list(survey.skipped)
    if survey.skipped:
        note = f"{root}: " + survey.note()
        _LOG.warning(note)
        if log is not None:
            log(note)
        warnings.warn(note, DatasetCopyWarning, stacklevel=2)
    return table


def wise_peak_tables(root: Path | str, trials=None, *, log: Callable[[str], None] | None = None) -> dict:
    """The authors' per-repetition peak tables (``<subject>/<subject>_true.txt``), restricted to what can be
    compared: rows of exercises with a trial file in ``trials`` and a code in :data:`WISE_EXERCISES`.

    Rows left out (an exercise whose trial file is absent, an unknown exercise code) are named with the reason:
    logged (level WARNING), passed to ``log``, and raised as a :class:`DatasetCopyWarning`. Subjects without a
    ``_true`` table are simply absent from the result (not every subject has one).

    Parameters
    ----------
    root : path
        The WISE folder.
    trials : pandas.DataFrame, optional
        :func:`wise_trials` of ``root`` (computed when not given).

    Returns
    -------
    dict
        Subject -> the table of :func:`load_wise_peaks` (index reset).
    """
    root = Path(root)
    if trials is None:
        trials = wise_trials(root, log=log)
    available = set(zip(trials["subject"], trials["exercise"], strict=True))
    tables, left_out = {}, []
    for subject in trials["subject"].unique():
        path = root / subject / f"{subject}_true.txt"
        if not path.is_file():
            continue
        table, _ = load_wise_peaks(path)
        usable = []
        for exercise in table["exercise"]:
            usable.append(exercise in WISE_EXERCISES and (subject, exercise) in available)
        for exercise, rows in table[[not u for u in usable]].groupby("exercise", sort=False):
            why = (
                "not a WISE exercise code"
                if exercise not in WISE_EXERCISES
                else "no trial file of this exercise in the subject's folder"
            )
            left_out.append(f"  - {subject}/{path.name}: {exercise} ({len(rows)} rows): {why}")
        tables[subject] = table[usable].reset_index(drop=True)
    if left_out:
        note = f"{root}: WISE peak-table rows left out of the comparison:\n" + "\n".join(left_out)
        _LOG.warning(note)
        if log is not None:
            log(note)
        warnings.warn(note, DatasetCopyWarning, stacklevel=2)
    return tables
