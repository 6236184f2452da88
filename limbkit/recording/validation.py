"""Validation of a BIDS-motion dataset: the official validator plus limbkit's own checks (every recording readable
and unchanged, channel names, provenance of simulated data, the scans tables).
"""

from __future__ import annotations

from pathlib import Path

from limbkit.bids import ValidationIssue, ValidationReport, run_bids_validator
from limbkit.recording.channels import channel_name_problem
from limbkit.recording.errors import RecordingChangedError, RecordingFormatError
from limbkit.recording.names import parse_bids_filename, scans_path
from limbkit.recording.reading import read_recording
from limbkit.recording.scans import read_scans


def _limbkit_checks(root: Path, report: ValidationReport) -> None:
    listed: dict[Path, set[str]] = {}
    found = list(root.glob("sub-*/motion/*_motion.tsv")) + list(root.glob("sub-*/ses-*/motion/*_motion.tsv"))
    for path in sorted(found):
        location = path.relative_to(root).as_posix()
        try:
            recording = read_recording(path, root=root)
        except RecordingChangedError as exc:
            report.add(ValidationIssue("limbkit", "RECORDING_CHANGED", str(exc), location))
            continue
        except RecordingFormatError as exc:
            report.add(ValidationIssue("limbkit", "UNREADABLE_RECORDING", str(exc), location))
            continue
        for row in recording.channels.itertuples(index=False):
            problem = channel_name_problem(row.name, row.type, row.tracked_point, row.component)
            if problem:
                report.add(ValidationIssue("limbkit", "CHANNEL_NAME", problem, location))
        info = recording.info
        if "synthetic" not in info:
            report.add(
                ValidationIssue(
                    "limbkit",
                    "PROVENANCE_MISSING",
                    "meta['limbkit']['synthetic'] is absent: cannot tell simulated from recorded data",
                    location,
                    severity="warning",
                )
            )
        elif not isinstance(info["synthetic"], bool):
            report.add(
                ValidationIssue(
                    "limbkit",
                    "PROVENANCE_INVALID",
                    f"meta['limbkit']['synthetic'] must be true or false, got {info['synthetic']!r}",
                    location,
                )
            )
        elif info["synthetic"]:
            missing = [key for key in ("generator", "seed") if key not in info]
            if missing:
                report.add(
                    ValidationIssue(
                        "limbkit",
                        "SYNTHETIC_PROVENANCE",
                        f"synthetic recording lacks meta['limbkit'] key(s) {missing}",
                        location,
                    )
                )
        folder = path.parent.parent
        entities = parse_bids_filename(path.name)
        scans_file = scans_path(root, entities["sub"], entities.get("ses"))
        if scans_file not in listed:
            try:
                listed[scans_file] = {row["filename"] for row in read_scans(scans_file, root)[1]}
            except RecordingFormatError as exc:
                report.add(
                    ValidationIssue("limbkit", "UNREADABLE_SCANS", str(exc), scans_file.relative_to(root).as_posix())
                )
                listed[scans_file] = set()
        if path.relative_to(folder).as_posix() not in listed[scans_file]:
            report.add(
                ValidationIssue(
                    "limbkit", "NOT_IN_SCANS", f"not listed in {scans_file.name}", location, severity="warning"
                )
            )


def validate_dataset(root: Path, *, bids_validator: bool = True, max_rows: int = 1000) -> ValidationReport:
    """Validate a BIDS-motion dataset: the official validator plus limbkit's own checks.

    limbkit's checks: every ``*_motion.tsv`` is readable by :func:`read_recording` (``UNREADABLE_RECORDING``;
    ``RECORDING_CHANGED`` when its files do not match the content digest written with them; a symbolic link out
    of the dataset is unreadable); every channel follows
    ``<tracked_point>_<kind>_<component>`` (:func:`channel_name_problem`); recordings flagged
    ``meta["limbkit"]["synthetic"] = True`` name their ``generator`` and ``seed`` (a missing flag is a
    warning); every motion file is listed in its ``*_scans.tsv`` (warning).

    Parameters
    ----------
    root : Path
        Dataset root.
    bids_validator : bool
        Run the official ``bids-validator-deno`` (raises FileNotFoundError when it is not installed).
    max_rows : int
        Rows per TSV the official validator checks (-1: all).

    Returns
    -------
    ValidationReport
    """
    root = Path(root)
    report = ValidationReport(root=root)
    if bids_validator:
        issues, version = run_bids_validator(root, max_rows=max_rows)
        report.validator_version = version
        for issue in issues:
            report.add(issue)
    _limbkit_checks(root, report)
    return report
