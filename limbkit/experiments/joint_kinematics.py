"""Joint kinematics on the twin (simulated data): the 6D hinge path against the chain's truth, per seed.

Every figure here comes from :mod:`limbkit.sim.joint_chain`, a simulated chain whose sensor errors are the error
model's (:mod:`limbkit.sim.error_model`); nothing is tuned to a result. The path under test is
:func:`limbkit.pipeline.joints.hinge_joint_from_imus` (no magnetometer). Beside it, two baselines a user would
otherwise run: each segment's 6D orientation with no heading correction, and each segment's 9D orientation
(magnetometer used), both with the true axis, so that only the heading handling differs.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

from limbkit import frames
from limbkit.kinematics import hinge_angle, mean_orientation
from limbkit.orientation import ESTIMATORS
from limbkit.pipeline.joints import HingeJointResult, ZeroPose, hinge_joint_from_imus, six_d_orientation
from limbkit.sim.joint_chain import JointChainRecording, simulate_hinge_chain


def axis_error_rad(estimated, truth) -> float:
    """Angle (rad) between an estimated unit axis and the true one, sign included (0 .. pi)."""
    estimated = np.asarray(estimated, dtype=float)
    truth = np.asarray(truth, dtype=float)
    cos = float(np.dot(estimated, truth) / (np.linalg.norm(estimated) * np.linalg.norm(truth)))
    return float(np.arccos(np.clip(cos, -1.0, 1.0)))


def angle_rms_rad(angle_rad, truth_rad) -> float:
    """RMS (rad) of the wrapped difference between two angle series over the samples where both are finite."""
    difference = frames.wrap_angle(np.asarray(angle_rad, dtype=float) - np.asarray(truth_rad, dtype=float))
    difference = difference[np.isfinite(difference)]
    return float(np.sqrt(np.mean(difference**2))) if len(difference) else float("nan")


def chain_zero_pose(recording: JointChainRecording) -> ZeroPose:
    """The chain's static starting pose as the zero of the hinge angle (its true angle is the pose's reading)."""
    start, stop = recording.phases["static_start"]
    return ZeroPose(int(start), int(stop), float(recording.static_pose_angles_rad[0]))


def hinge_path(
    recording: JointChainRecording, *, estimator: str = "vqf_6d", axes=None, axis_lowpass_hz: float | None = None
) -> HingeJointResult:
    """The 6D hinge path on a simulated chain; the axis sign is referred to the proximal sensor's true axis, as a
    user refers it to the sensor axis that points roughly along the joint's axis.
    """
    return hinge_joint_from_imus(
        recording.gyr_rad_s[0],
        recording.acc_mps2[0],
        recording.gyr_rad_s[1],
        recording.acc_mps2[1],
        fs_hz=recording.fs_hz,
        zero_pose=chain_zero_pose(recording),
        axes=axes,
        axis_sign_reference=recording.joint_axes_sensor[0],
        estimator=estimator,
        axis_lowpass_hz=axis_lowpass_hz,
    )


def _angle_without_correction(recording: JointChainRecording, q_1: np.ndarray, q_2: np.ndarray) -> np.ndarray:
    zero = chain_zero_pose(recording)
    q_rel = frames.quat_multiply(frames.quat_conjugate(q_1), q_2)[zero.start : zero.stop]
    q_zero = mean_orientation(q_rel[np.isfinite(q_rel).all(axis=1)])
    return hinge_angle(q_1, q_2, recording.joint_axes_sensor[0], zero=q_zero).angle_rad + zero.angle_rad


def baseline_angles(recording: JointChainRecording, *, estimator_6d: str = "vqf_6d") -> dict[str, np.ndarray]:
    """The hinge angle (rad) with the true axis but no heading correction: 6D per segment, and 9D per segment."""
    q6 = [
        six_d_orientation(recording.gyr_rad_s[i], recording.acc_mps2[i], fs_hz=recording.fs_hz, estimator=estimator_6d)
        for i in (0, 1)
    ]
    q9 = []
    for i in (0, 1):
        gyr, acc, mag = recording.gyr_rad_s[i], recording.acc_mps2[i], recording.mag_ut[i]
        estimate = ESTIMATORS["vqf_9d"]
        q = np.array(estimate(gyr, acc, mag, fs_hz=recording.fs_hz), dtype=np.float64)
        q[~(np.isfinite(gyr).all(axis=1) & np.isfinite(acc).all(axis=1))] = np.nan
        q9.append(q)
    return {
        "6d_no_heading_correction": _angle_without_correction(recording, *q6),
        "9d": _angle_without_correction(recording, *q9),
    }


def hinge_study_row(
    recording: JointChainRecording,
    *,
    estimator: str = "vqf_6d",
    baselines: bool = True,
    axis_lowpass_hz: float | None = None,
) -> dict:
    """One simulated chain: axis errors (deg), hinge-angle RMS (deg) of the path and of the baselines."""
    result = hinge_path(recording, estimator=estimator, axis_lowpass_hz=axis_lowpass_hz)
    truth = recording.joint_angles_true_rad[:, 0]
    estimate = result.axis_estimate
    row = {
        "axis_error_proximal_deg": np.degrees(axis_error_rad(result.axis_proximal, recording.joint_axes_sensor[0])),
        "axis_error_distal_deg": np.degrees(axis_error_rad(result.axis_distal, recording.joint_axes_sensor[1])),
        "axis_std_proximal_deg": np.degrees(estimate.std_rad_1) if estimate is not None else np.nan,
        "axis_std_distal_deg": np.degrees(estimate.std_rad_2) if estimate is not None else np.nan,
        "axis_excited": bool(estimate.excited) if estimate is not None else True,
        "hinge_rms_deg": np.degrees(angle_rms_rad(result.angle_rad, truth)),
        "hinge_max_error_deg": float(np.degrees(np.nanmax(np.abs(frames.wrap_angle(result.angle_rad - truth))))),
        "true_range_deg": float(np.degrees(np.ptp(truth))),
        "lost_samples": result.lost_samples,
        "unobservable_fraction": float(result.heading.unobservable_fraction),
    }
    if baselines:
        for name, angle in baseline_angles(recording).items():
            row[f"{name}_rms_deg"] = np.degrees(angle_rms_rad(angle, truth))
    return row


def hinge_twin_study(
    seeds: Iterable[int],
    *,
    hinge_axes: Iterable[str] = ("x", "y", "z"),
    magnetic_disturbance: Iterable[bool] = (False, True),
    lost_sample_fraction: float = 0.01,
    device: str = "psmove",
    estimator: str = "vqf_6d",
    baselines: bool = True,
    progress: bool = False,
) -> pd.DataFrame:
    """Simulated hinge chains (every seed x hinge axis x disturbance) through the 6D path, one row each.

    Parameters
    ----------
    seeds : iterable of int
        Twin seeds; each draws its own mounts, motion and sensor errors.
    hinge_axes : iterable of str
        Hinge axes of the proximal segment frame ("x", "y", "z").
    magnetic_disturbance : iterable of bool
        With and/or without the indoor field disturbance (it reaches only the 9D baseline).
    lost_sample_fraction : float
        Share of samples lost in bursts, per sensor.
    device : str
        Error model of the twin's sensors.
    estimator : str
        6D orientation estimator of the path.
    baselines : bool
        Also compute the 6D-without-correction and 9D baselines.
    progress : bool
        Show a progress bar.

    Returns
    -------
    pandas.DataFrame
        One row per chain: ``seed, hinge_axis, magnetic_disturbance`` and the columns of :func:`hinge_study_row`
        (degrees). Simulated data.
    """
    cases = [(s, a, d) for s in seeds for a in hinge_axes for d in magnetic_disturbance]
    if progress:
        from tqdm.auto import tqdm  # only where a bar is asked for: tqdm.auto probes the notebook front end

        cases = tqdm(cases, desc="simulated hinge chains", unit="chain")
    rows = []
    for seed, axis, disturbed in cases:
        recording = simulate_hinge_chain(
            seed,
            hinge_axis=axis,
            device=device,
            magnetic_disturbance=disturbed,
            lost_sample_fraction=lost_sample_fraction,
        )
        rows.append(
            {
                "seed": seed,
                "hinge_axis": axis,
                "magnetic_disturbance": disturbed,
                **hinge_study_row(recording, estimator=estimator, baselines=baselines),
            }
        )
    return pd.DataFrame(rows)


def hinge_study_summary(study: pd.DataFrame) -> pd.DataFrame:
    """Per hinge axis and disturbance: the worst and median axis error and hinge RMS (deg) over the seeds."""
    value_columns = [c for c in study.columns if c.endswith("_deg") and not c.startswith("true_range")]
    grouped = study.groupby(["hinge_axis", "magnetic_disturbance"])[value_columns]
    summary = grouped.agg(["median", "max"])
    summary.columns = [f"{column} ({statistic})" for column, statistic in summary.columns]
    summary.insert(0, "chains", study.groupby(["hinge_axis", "magnetic_disturbance"]).size())
    return summary
