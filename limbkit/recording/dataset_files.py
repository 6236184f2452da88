"""The dataset-level files of a BIDS dataset: ``dataset_description.json``, ``participants.tsv`` /
``participants.json`` and ``README.md``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from limbkit._io import atomic_write_text
from limbkit._version import __version__
from limbkit.bids import BIDS_VERSION
from limbkit.recording.names import check_label
from limbkit.recording.text_io import dump_json, format_column, join_tsv


def write_dataset_description(
    root: Path,
    name: str,
    *,
    dataset_type: str = "raw",
    generated_by: list[dict] | None = None,
    source_datasets: list[dict] | None = None,
    license: str = "CC0",
    authors: list[str] | None = None,
) -> Path:
    """Write ``dataset_description.json``.

    Parameters
    ----------
    dataset_type : {"raw", "derivative"}
    generated_by : list of dict, optional
        BIDS ``GeneratedBy`` (``[{"Name": ..., "Version": ...}]``); required by BIDS for derivatives, so
        limbkit itself is named when it is omitted there.
    source_datasets : list of dict, optional
        BIDS ``SourceDatasets`` (``[{"URL": ...}]`` or ``[{"DOI": ...}]``).
    """
    if dataset_type not in ("raw", "derivative"):
        raise ValueError(f"dataset_type must be 'raw' or 'derivative', got {dataset_type!r}")
    description: dict[str, Any] = {
        "Name": name,
        "BIDSVersion": BIDS_VERSION,
        "DatasetType": dataset_type,
        "License": license,
    }
    if authors:
        description["Authors"] = list(authors)
    if generated_by is None and dataset_type == "derivative":
        generated_by = [{"Name": "limbkit", "Version": __version__}]
    if generated_by is not None:
        description["GeneratedBy"] = list(generated_by)
    if source_datasets is not None:
        description["SourceDatasets"] = list(source_datasets)
    path = Path(root) / "dataset_description.json"
    return atomic_write_text(path, dump_json(description, path))


_PARTICIPANT_COLUMN_DESCRIPTIONS: dict[str, dict[str, Any]] = {
    "participant_id": {"Description": "Participant label, 'sub-<label>'."},
    "age": {"Description": "Age of the participant.", "Units": "year"},
    "sex": {"Description": "Sex of the participant.", "Levels": {"M": "male", "F": "female", "O": "other"}},
    "handedness": {
        "Description": "Handedness of the participant.",
        "Levels": {"R": "right", "L": "left", "A": "ambidextrous"},
    },
}


def write_participants(root: Path, rows: list[dict], descriptions: dict[str, dict] | None = None) -> Path:
    """Write ``participants.tsv`` and ``participants.json``.

    Parameters
    ----------
    rows : list of dict
        One dict per participant; ``participant_id`` is required (``"01"`` is written ``"sub-01"``). Columns
        are the union of the keys in first-seen order; absent values are ``n/a``.
    descriptions : dict, optional
        ``column -> {"Description": ...}`` for columns beyond ``participant_id age sex handedness``.

    Returns
    -------
    Path
        The ``participants.tsv`` path.
    """
    root = Path(root)
    path = root / "participants.tsv"
    if not rows:
        raise ValueError("participants: at least one row is needed")
    columns = ["participant_id"]
    for row in rows:
        if "participant_id" not in row:
            raise ValueError(f"participants row {row!r} has no 'participant_id'")
        columns.extend(k for k in row if k not in columns)
    normalised = []
    for row in rows:
        label = str(row["participant_id"])
        label = label if label.startswith("sub-") else f"sub-{label}"
        check_label(label[4:], "subject")
        normalised.append({**row, "participant_id": label})
    cells = [
        format_column(pd.Series([r.get(c) for r in normalised], dtype=object), path, f"column '{c}'") for c in columns
    ]
    atomic_write_text(path, join_tsv(cells, columns))
    sidecar: dict[str, dict] = {}
    for column in columns:
        if descriptions and column in descriptions:
            sidecar[column] = descriptions[column]
        elif column in _PARTICIPANT_COLUMN_DESCRIPTIONS:
            sidecar[column] = _PARTICIPANT_COLUMN_DESCRIPTIONS[column]
    json_path = root / "participants.json"
    atomic_write_text(json_path, dump_json(sidecar, json_path))
    return path


def write_readme(root: Path, text: str) -> Path:
    """Write the dataset's ``README.md`` (BIDS wants a README in the root)."""
    path = Path(root) / "README.md"
    return atomic_write_text(path, text if text.endswith("\n") else text + "\n")
