"""The static goniometer experiment (E3): per-pose masks and each unit's static orientation estimate."""

from __future__ import annotations

import numpy as np

from limbkit.orientation import acc_mag


def unit_kind(unit: str) -> str:
    """The device type of a tracking-system label: ``"psmove2"`` -> ``"psmove"``."""
    return unit.rstrip("0123456789")


def static_orientation(recording, unit: str) -> np.ndarray:
    """R_GS quaternions of ``unit``: its on-board orientation when it has one (the MTx), else the acc&mag estimate
    (paper eq. 1-3), roll and pitch only for a unit without a magnetometer.
    """
    columns = recording.samples.columns
    if f"{unit}_ori_w" in columns:
        return recording.vectors(unit, "ori")
    mag = recording.vectors(unit, "mag") if f"{unit}_mag_x" in columns else None
    return acc_mag(None, recording.vectors(unit, "acc"), mag, fs_hz=recording.fs_hz)


def pose_masks(recording, axis: str) -> dict[int, np.ndarray]:
    """Goniometer angle (deg) -> boolean mask of the samples of that pose, from the events
    ``goniometer_<axis>_<angle>deg``, in increasing angle.
    """
    masks = {}
    for onset, duration, label in recording.events[["onset", "duration", "trial_type"]].itertuples(index=False):
        if label.startswith(f"goniometer_{axis}_"):
            angle = int(label.rsplit("_", 1)[1].removesuffix("deg"))
            masks[angle] = (recording.time >= onset) & (recording.time < onset + duration)
    return dict(sorted(masks.items()))
