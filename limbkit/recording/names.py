"""BIDS file names and folders: the labels, the stem ``sub-<s>[_ses-<x>]_task-<t>_tracksys-<k>[_run-<n>]``, its
parsing, and where a subject's (or session's) files and ``*_scans.tsv`` go.
"""

from __future__ import annotations

import re
from pathlib import Path

_LABEL_RE = re.compile(r"^[0-9a-zA-Z]+$")


def check_label(value: str, entity: str) -> str:
    """``value`` when it is a BIDS label (letters and digits only), else ``ValueError`` naming ``entity``."""
    if not isinstance(value, str) or not _LABEL_RE.match(value):
        raise ValueError(f"BIDS {entity} label must be letters and digits only (no prefix), got {value!r}")
    return value


def bids_stem(subject: str, task: str, tracksys: str, session: str | None = None, run: int | None = None) -> str:
    """File-name stem ``sub-<s>[_ses-<x>]_task-<t>_tracksys-<k>[_run-<n>]`` (BIDS entity order)."""
    parts = [f"sub-{check_label(subject, 'subject')}"]
    if session is not None:
        parts.append(f"ses-{check_label(session, 'session')}")
    parts.append(f"task-{check_label(task, 'task')}")
    parts.append(f"tracksys-{check_label(tracksys, 'tracksys')}")
    if run is not None:
        if isinstance(run, bool) or int(run) != run or run < 0:
            raise ValueError(f"BIDS run must be a non-negative integer, got {run!r}")
        parts.append(f"run-{int(run)}")
    return "_".join(parts)


def parse_bids_filename(filename: str) -> dict[str, str]:
    """Split a BIDS file name into its entities, suffix and extension.

    ``"sub-01_task-x_tracksys-mtx1_run-2_motion.tsv"`` -> ``{"sub": "01", "task": "x", "tracksys": "mtx1",
    "run": "2", "suffix": "motion", "extension": ".tsv"}``.
    """
    name = Path(filename).name
    base, dot, extension = name.partition(".")
    parts = base.split("_")
    entities: dict[str, str] = {}
    for part in parts[:-1]:
        key, sep, value = part.partition("-")
        if not sep or not value or key in entities:
            raise ValueError(f"{filename}: '{part}' is not a BIDS key-value entity")
        entities[key] = value
    entities["suffix"] = parts[-1]
    entities["extension"] = dot + extension
    return entities


def session_dir(root: Path, subject: str, session: str | None) -> Path:
    """The folder ``<root>/sub-<s>[/ses-<x>]`` of one subject (and session)."""
    folder = Path(root) / f"sub-{subject}"
    return folder / f"ses-{session}" if session is not None else folder


def scans_path(root: Path, subject: str, session: str | None) -> Path:
    """The ``sub-<s>[_ses-<x>]_scans.tsv`` file of one subject (and session)."""
    prefix = f"sub-{subject}" + (f"_ses-{session}" if session is not None else "")
    return session_dir(root, subject, session) / f"{prefix}_scans.tsv"
