"""What an arm did: repetitions of its main angle (range of motion, SPARC) and the transfers of its wrist path.

The repetitions and their range of motion come from :func:`limbkit.tasks.segment_repetitions` and
:func:`limbkit.kinematics.range_of_motion`; the transfers of the nine-hole peg and bean-bag tasks from the wrist
path of the two-segment model (:func:`limbkit.kinematics.two_segment_positions`) and
:func:`limbkit.tasks.segment_transfers`.
"""

from __future__ import annotations

import re

import numpy as np

from limbkit import kinematics, smoothness, sync, tasks
from limbkit.pipeline.chains import Chain
from limbkit.pipeline.errors import SessionError

PLANE_MIN_ELEVATION_DEG = 20.0
"""Plane of elevation and axial rotation enter the range of motion only above this elevation (gimbal lock at 0)."""

TRANSFER_TASKS = re.compile(r"peg|bag", re.IGNORECASE)
"""Tasks whose wrist path is split into transfers (nine-hole peg, bean bag)."""
TRANSFER_MIN_RATE_HZ = 100.0
"""The wrist path is segmented on a time base of at least this rate (segment orientations slerped onto an integer
multiple of the chain's rate): at 30 Hz a sample is 33 ms, and the segmentation's boundary rules move each end of a
transfer by a sample."""


def check_segment_lengths(segment_lengths, where: str = "segment_lengths") -> dict | None:
    """``{"upperarm": m, "forearm": m}`` checked (positive, finite, both given), or None."""
    if segment_lengths is None:
        return None
    if not isinstance(segment_lengths, dict):
        raise SessionError(f"{where} must be a mapping {{'upperarm': m, 'forearm': m}}, got {segment_lengths!r}")
    unknown = sorted(set(segment_lengths) - {"upperarm", "forearm"})
    if unknown:
        raise SessionError(f"{where}: unknown segment(s) {unknown}; give 'upperarm' and 'forearm' in metres")
    out = {}
    for segment in ("upperarm", "forearm"):
        if segment not in segment_lengths:
            raise SessionError(f"{where}: no length for the {segment} (the wrist path needs both, in metres)")
        try:
            value = float(segment_lengths[segment])
        except (TypeError, ValueError):
            raise SessionError(
                f"{where}[{segment!r}]: {segment_lengths[segment]!r} is not a length in metres"
            ) from None
        if not (np.isfinite(value) and 0.05 <= value <= 1.0):
            raise SessionError(f"{where}[{segment!r}]: {value!r} m is not a plausible segment length (0.05-1 m)")
        out[segment] = value
    return out


def transfers_of(chain: Chain, task: str, segment_lengths: dict | None, source: str = "given") -> None:
    """Transfers of the wrist path of a nine-hole peg or bean-bag session (:data:`TRANSFER_TASKS`).

    The wrist by the two-segment model (:func:`limbkit.kinematics.two_segment_positions`, the shoulder fixed) on
    the chain's samples where both segments are finite, its transfers by :func:`limbkit.tasks.segment_transfers`
    (defaults: 5 Hz low-pass, threshold 10 % of the 99th-percentile speed), on a time base of at least
    :data:`TRANSFER_MIN_RATE_HZ`. Sets ``chain.transfers`` (one dict
    per transfer) and ``chain.task_measures`` (what was done, or what was left out and why).
    """
    if not TRANSFER_TASKS.search(task):
        return
    if not {"upperarm", "forearm"} <= set(chain.q_t):
        chain.task_measures = {"status": "left out", "reason": "the wrist path needs an upper-arm and a forearm sensor"}
        return
    if segment_lengths is None:
        chain.task_measures = {
            "status": "left out",
            "reason": "no segment lengths given (process(..., "
            "segment_lengths={'upperarm': m, 'forearm': m}), --upper-arm-m/--forearm-m, or "
            "participants.tsv columns upper_arm_m, forearm_m): the wrist path needs them",
        }
        return
    q_up, q_fore = chain.q_t["upperarm"], chain.q_t["forearm"]
    ok = np.all(np.isfinite(q_up), axis=1) & np.all(np.isfinite(q_fore), axis=1)
    if ok.sum() < 5 * chain.fs_hz:
        chain.task_measures = {"status": "left out", "reason": f"only {int(ok.sum())} samples with both segments"}
        return
    factor = int(np.ceil(TRANSFER_MIN_RATE_HZ / chain.fs_hz - 1e-9))
    fs = chain.fs_hz * factor
    known = chain.time_s[ok]
    grid = np.arange(int(np.ceil(known[0] * fs - 1e-9)), int(np.floor(known[-1] * fs + 1e-9)) + 1) / fs
    inside = np.ones(len(grid), dtype=bool)
    for k in np.flatnonzero(np.diff(known) > 1.5 / chain.fs_hz):  # no path across a sensor's gap
        inside &= ~((grid > known[k]) & (grid < known[k + 1]))
    grid = grid[inside]
    q_up, q_fore = (sync.resample_quaternions(known, q[ok], grid) for q in (q_up, q_fore))
    wrist = kinematics.two_segment_positions(
        q_up, q_fore, upper_arm_m=segment_lengths["upperarm"], forearm_m=segment_lengths["forearm"]
    ).wrist_m
    found = tasks.segment_transfers(wrist, fs)
    time_s = grid
    for k in range(len(found)):
        chain.transfers.append(
            {
                "transfer": k + 1,
                "start_s": float(time_s[found.start_index[k]]),
                "end_s": float(time_s[found.end_index[k]]),
                "movement_time_s": float(found.movement_time_s[k]),
                "distance_m": float(found.distance_m[k]),
                "path_length_m": float(found.path_length_m[k]),
                "peak_speed_m_s": float(found.peak_speed_m_s[k]),
                "sparc": float(found.sparc[k]),
                "log_dimensionless_jerk": float(found.log_dimensionless_jerk[k]),
            }
        )
    chain.task_measures = {
        "status": "computed",
        "transfers": len(found),
        "segment_lengths_m": dict(segment_lengths),
        "segment_lengths_source": source,
        "method": "wrist path by the two-segment model (limbkit.kinematics.two_segment_positions, shoulder fixed), "
        "transfers by limbkit.tasks.segment_transfers (5 Hz low-pass, threshold 10 % of the 99th-percentile "
        f"speed, {found.threshold_m_s:.4f} m/s) on a {fs:g} Hz time base"
        + (f" (segment orientations slerped from {chain.fs_hz:g} Hz)" if factor > 1 else ""),
        "samples_left_out": int((~ok).sum()),
    }


def main_angle_of(task: str, angles: dict) -> str | None:
    """The angle a task is about: elbow tasks -> elbow flexion; otherwise shoulder elevation when there is one;
    else the angle with the largest range.
    """
    if not angles:
        return None
    if "elbow" in task.lower() and "elbow_flexion" in angles:
        return "elbow_flexion"
    if "shoulder_elevation" in angles:
        if (
            "elbow_flexion" in angles
            and "elbow" not in task.lower()
            and not re.search(r"abduct|flex|elev|shoulder|reach", task, re.IGNORECASE)
        ):
            spans = {
                k: np.nanpercentile(angles[k], 99) - np.nanpercentile(angles[k], 1)
                for k in ("shoulder_elevation", "elbow_flexion")
            }
            return max(spans, key=spans.get)
        return "shoulder_elevation"
    return next(iter(angles))


def repetitions_of(chain: Chain, task: str) -> None:
    """Repetitions of the chain's main angle, with the range of motion of every angle and SPARC per repetition.

    Plane of elevation and axial rotation count only where the elevation is at least
    :data:`PLANE_MIN_ELEVATION_DEG`. A repetition is a peak rising above the middle of the angle's range
    (1st-99th percentile) by a prominence of at least 30 % of that range (and 5 deg): a choice that finds one peak
    per cycle in the twin's tasks.
    """
    name = main_angle_of(task, chain.angles_rad)
    chain.main_angle = name
    if name is None:
        return
    angle_deg = np.degrees(chain.angles_rad[name])
    finite = np.flatnonzero(np.isfinite(angle_deg))
    if len(finite) < 10:
        chain.notes.append(f"{name}: too few finite samples for repetitions")
        return
    low, high = np.percentile(angle_deg[finite], [1, 99])
    span = float(high - low)
    if span < 10.0:
        chain.notes.append(f"{name}: range {span:.1f} deg (1st-99th percentile) is below 10 deg; no repetitions")
        return
    found = tasks.segment_repetitions(
        angle_deg[finite], min_peak_deg=float(low + 0.5 * span), min_prominence_deg=max(0.3 * span, 5.0)
    )
    if not len(found):
        chain.notes.append(f"{name}: no repetition found")
        return
    bounds = [(int(finite[a]), int(finite[b]) + 1) for a, b in zip(found.start_index, found.end_index, strict=True)]
    series = dict(chain.angles_rad)
    if "shoulder_elevation" in series:
        # Plane of elevation and axial rotation are not separable near zero elevation: their range of motion
        # counts only the samples where the arm is raised.
        low_arm = series["shoulder_elevation"] < np.radians(PLANE_MIN_ELEVATION_DEG)
        for key in ("shoulder_plane", "shoulder_rotation"):
            series[key] = np.where(low_arm, np.nan, series[key])
    rom = {
        key: kinematics.range_of_motion(values, bounds)
        for key, values in series.items()
        if all(np.isfinite(values[a:b]).any() for a, b in bounds)
    }
    dt = 1.0 / chain.fs_hz
    for k, (a, b) in enumerate(bounds):
        part = chain.angles_rad[name][a:b]
        speed = np.abs(np.gradient(np.degrees(part), dt)) if b - a > 2 else np.array([])
        good = np.isfinite(speed)
        value = float(smoothness.sparc(speed[good], chain.fs_hz)) if good.sum() >= 8 and speed[good].max() > 0 else None
        row = {
            "repetition": k + 1,
            "start_s": float(chain.time_s[a]),
            "end_s": float(chain.time_s[b - 1]),
            "peak_s": float(chain.time_s[rom[name].peak_index[k]]),
            "angle": name,
            "sparc": value,
        }
        for key, result in rom.items():
            row[f"{key}_peak_deg"] = float(np.degrees(result.peak_rad[k]))
            row[f"{key}_arc_deg"] = float(np.degrees(result.arc_rad[k]))
        chain.repetitions.append(row)
