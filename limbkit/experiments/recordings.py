"""Where a notebook finds the recordings of a BIDS-motion dataset: one recording of a ``motion`` folder, and the
calibrated derivative of a raw dataset (built when missing).
"""

from __future__ import annotations

import json
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import limbkit
from limbkit.recording import Recording, read_recording


def motion_path(motion_dir: Path | str, subject: str, task: str, tracksys: str, run: int | None = None) -> Path:
    """``<motion_dir>/sub-<subject>_task-<task>_tracksys-<tracksys>[_run-<run>]_motion.tsv``; no run entity for
    ``run`` None or 0.
    """
    stem = f"sub-{subject}_task-{task}_tracksys-{tracksys}" + (f"_run-{run}" if run else "")
    return Path(motion_dir) / f"{stem}_motion.tsv"


def has_motion(motion_dir: Path | str, subject: str, task: str, tracksys: str, run: int | None = None) -> bool:
    """Whether the recording of :func:`motion_path` exists."""
    return motion_path(motion_dir, subject, task, tracksys, run).is_file()


def read_motion(motion_dir: Path | str, subject: str, task: str, tracksys: str, run: int | None = None) -> Recording:
    """The recording of :func:`motion_path`."""
    return read_recording(motion_path(motion_dir, subject, task, tracksys, run))


@dataclass(frozen=True)
class CalibratedMotion:
    """The folders a notebook on calibrated recordings reads (see :func:`calibrated_motion`)."""

    raw: str
    calibrated: str | None
    motion_dir: Path
    complete: bool
    """Whether every needed recording is there; when False nothing was calibrated."""


def calibrated_motion(
    raw: str, calibrated: str | None, subject: str, needed: Sequence[str], *, data_dir: str | None = None
) -> CalibratedMotion:
    """The ``motion`` folder of the calibrated derivative of ``raw``, built when it is missing.

    ``data_dir`` (a dataset of the user's own) replaces the twin's data: a calibrated derivative is read as it is; a
    raw dataset is calibrated into a temporary folder, never into ``data_dir`` or ``calibrated``. The derivative is
    built as ``limbkit calibrate RAW --out CALIBRATED`` does, and only when every file name in ``needed`` is in the
    subject's ``motion`` folder.
    """
    if data_dir is not None:
        if json.loads((Path(data_dir) / "dataset_description.json").read_text()).get("DatasetType") == "derivative":
            calibrated = data_dir
        else:
            raw, calibrated = data_dir, None
    motion = Path(calibrated or raw) / f"sub-{subject}" / "motion"
    is_built = bool(calibrated) and (Path(calibrated) / "dataset_description.json").is_file()
    found = motion if is_built else Path(raw) / f"sub-{subject}" / "motion"
    complete = all((found / name).is_file() for name in needed)
    if complete and not is_built:
        if calibrated is None:
            calibrated = str(Path(tempfile.mkdtemp(prefix="limbkit-")) / "calibrated")
            motion = Path(calibrated) / f"sub-{subject}" / "motion"
        print(f"{calibrated} is missing: calibrating {raw} into it (limbkit calibrate {raw} --out {calibrated})")
        limbkit.calibrate_dataset(raw, calibrated, progress=False)
    return CalibratedMotion(raw, calibrated, motion, complete)
