"""Joint kinematics of the arm on the twin (simulated data): the elbow as a two-axis joint from two 6D IMUs.

Every figure here comes from :func:`limbkit.sim.joint_chain.simulate_arm_chain`, a simulated right arm whose elbow
flexes about an axis tilted by a carrying angle and pronates about the forearm's long axis, with the error model's
sensor errors; nothing is tuned to a result. The path under test is :func:`limbkit.pipeline.elbow.elbow_from_imus`
(no magnetometer). Beside it: the hinge path (:func:`limbkit.pipeline.joints.hinge_joint_from_imus` on the whole
run, which takes pronation for motion off the hinge axis), and each segment's 9D orientation (magnetometer used)
with the true axes, so that only the heading handling differs. And the sensor-to-segment calibration in the twin's
non-straight start pose, against the twin's mounts.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Iterable

import numpy as np
import pandas as pd

from limbkit import frames
from limbkit.experiments.joint_kinematics import angle_rms_rad, axis_error_rad
from limbkit.kinematics import (
    arm_pose_orientations,
    functional_segment_alignment,
    joint_angles,
    known_pose_alignment,
    mean_orientation,
)
from limbkit.orientation import ESTIMATORS
from limbkit.pipeline.elbow import AXIS_LOWPASS_HZ, ElbowResult, ElbowZeroPose, elbow_from_imus
from limbkit.pipeline.joints import ZeroPose, hinge_joint_from_imus
from limbkit.sim.joint_chain import JointChainRecording, simulate_arm_chain


def arm_zero_pose(recording: JointChainRecording) -> ElbowZeroPose:
    """The arm's static starting pose as the zero of flexion and pronation (its true angles are the readings)."""
    start, stop = recording.phases["static_start"]
    flexion, pronation = (float(v) for v in recording.static_pose_angles_rad[:2])
    return ElbowZeroPose(int(start), int(stop), flexion, pronation)


def elbow_path(
    recording: JointChainRecording, *, estimator: str = "vqf_6d", lowpass_hz: float | None = AXIS_LOWPASS_HZ
) -> ElbowResult:
    """The 6D elbow path on a simulated arm; the flexion axis's sign is referred to the upper-arm sensor's true
    axis, as a user refers it to the sensor axis that points roughly along the elbow's flexion axis.
    ``lowpass_hz``: the gyroscopes' cut-off (Hz) for the axis fits, None for none.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # excitation verdicts are in the result; the study reports the errors
        return elbow_from_imus(
            recording.gyr_rad_s[0],
            recording.acc_mps2[0],
            recording.gyr_rad_s[1],
            recording.acc_mps2[1],
            fs_hz=recording.fs_hz,
            zero_pose=arm_zero_pose(recording),
            flexion_window=recording.phases["flexion_extension"],
            pronation_window=recording.phases["pronation_supination"],
            axis_sign_reference=recording.joint_axes_sensor[0],
            estimator=estimator,
            lowpass_hz=lowpass_hz,
        )


def hinge_path_flexion(recording: JointChainRecording) -> np.ndarray:
    """Flexion (rad) by the hinge path on the whole run (pronation counted as off-axis motion)."""
    zero = arm_zero_pose(recording)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = hinge_joint_from_imus(
            recording.gyr_rad_s[0],
            recording.acc_mps2[0],
            recording.gyr_rad_s[1],
            recording.acc_mps2[1],
            fs_hz=recording.fs_hz,
            zero_pose=ZeroPose(zero.start, zero.stop, zero.flexion_rad),
            axis_sign_reference=recording.joint_axes_sensor[0],
        )
    return result.angle_rad


def nine_d_angles(recording: JointChainRecording) -> np.ndarray:
    """(N, 2) flexion and pronation (rad) from each segment's 9D orientation with the true axes."""
    q = []
    for i in (0, 1):
        gyr, acc, mag = recording.gyr_rad_s[i], recording.acc_mps2[i], recording.mag_ut[i]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            estimate = np.array(ESTIMATORS["vqf_9d"](gyr, acc, mag, fs_hz=recording.fs_hz), dtype=float)
        estimate[~(np.isfinite(gyr).all(axis=1) & np.isfinite(acc).all(axis=1))] = np.nan
        q.append(estimate)
    zero = arm_zero_pose(recording)
    j1, j2 = recording.joint_axes_sensor[0], recording.pronation_axis_sensor
    q_rel = frames.quat_multiply(frames.quat_conjugate(q[0]), q[1])[zero.start : zero.stop]
    q_rel0 = mean_orientation(q_rel[np.isfinite(q_rel).all(axis=1)])
    c = frames.quat_multiply(
        frames.quat_multiply(frames.quat_from_axis_angle(j1, -zero.flexion_rad), q_rel0),
        frames.quat_from_axis_angle(j2, -zero.pronation_rad),
    )
    return joint_angles("two_dof", q[0], q[1], axes=[j1, j2], zero=c).angles_rad


def _rotation_error_deg(q_a, q_b) -> float:
    d = frames.quat_multiply(frames.quat_conjugate(np.asarray(q_a, float)), np.asarray(q_b, float))
    return float(np.degrees(2.0 * np.arccos(np.clip(abs(d[0]), 0.0, 1.0))))


def arm_segment_calibration_errors(recording: JointChainRecording, result: ElbowResult | None = None) -> dict:
    """Sensor-to-segment calibration in the twin's (non-straight) start pose against the twin's mounts, in deg.

    ``known_pose``: :func:`~limbkit.kinematics.known_pose_alignment` (6D) with the pose's ISB angles (the twin's
    start pose, carrying angle 0 as a goniometer would read it) and the flexion axes of the elbow path;
    ``functional``: :func:`~limbkit.kinematics.functional_segment_alignment` from the elbow path's axes, gravity
    and the pose's flexion. Both give ``R_S,segment`` (segment -> sensor axes); the twin's mounts
    ``q_segment_sensor`` are ``R_segment,S``, so the truth is their conjugate. Both methods put the flexion axis
    on the segment's -y axis, whereas the twin's upper-arm frame has it tilted by the carrying angle, which the
    errors include (``carrying_angle_deg`` is returned alongside).

    Returns
    -------
    dict
        ``known_pose_upperarm_deg``, ``known_pose_forearm_deg``, ``functional_upperarm_deg``,
        ``functional_forearm_deg`` (rotation angle between estimated and true alignment, deg) and
        ``carrying_angle_deg``.
    """
    result = elbow_path(recording) if result is None else result
    zero = arm_zero_pose(recording)
    rows = slice(zero.start, zero.stop)
    q_u, q_f = result.q_gs_upper[rows], result.q_gs_fore[rows]
    ok = np.isfinite(q_u).all(axis=1) & np.isfinite(q_f).all(axis=1)
    q_rel0 = mean_orientation(frames.quat_multiply(frames.quat_conjugate(q_u[ok]), q_f[ok]))
    flexion_fore_pose = frames.rotate_to_sensor(q_rel0, result.flexion_axis_upper)
    pose = recording.description["drawn"]["start_pose_rad"]
    q_t_upper, q_t_fore = arm_pose_orientations(
        pose["plane_of_elevation"], pose["elevation"], pose["axial_rotation"], pose["flexion"], 0.0, pose["pronation"]
    )
    truth = [frames.quat_conjugate(recording.q_segment_sensor[i]) for i in (0, 1)]
    known = known_pose_alignment(
        q_u[ok],
        q_f[ok],
        q_t_upper,
        q_t_fore,
        six_d=True,
        flexion_axis_upper=result.flexion_axis_upper,
        flexion_axis_fore=flexion_fore_pose,
    )
    functional = functional_segment_alignment(
        result.flexion_axis_upper,
        flexion_fore_pose,
        result.pronation_axis_fore,
        q_u[ok],
        q_f[ok],
        static_elbow_flexion_rad=zero.flexion_rad,
        shared_heading=False,
    )
    errors = {}
    for name, alignment in (("known_pose", known), ("functional", functional)):
        for i, segment in enumerate(("upperarm", "forearm")):
            errors[f"{name}_{segment}_deg"] = _rotation_error_deg(alignment.q_sensor_segment[segment], truth[i])
    errors["carrying_angle_deg"] = float(recording.description["drawn"]["carrying_angle_deg"])
    return errors


def arm_study_row(
    recording: JointChainRecording, *, baselines: bool = True, lowpass_hz: float | None = AXIS_LOWPASS_HZ
) -> dict:
    """One simulated arm: axis errors (deg), flexion and pronation RMS (deg) of the path and of the baselines;
    ``lowpass_hz`` (Hz, None for none) as :func:`elbow_path`.
    """
    started = time.perf_counter()
    result = elbow_path(recording, lowpass_hz=lowpass_hz)
    seconds = time.perf_counter() - started
    truth = recording.joint_angles_true_rad
    row = {
        "flexion_axis_error_deg": np.degrees(axis_error_rad(result.flexion_axis_upper, recording.joint_axes_sensor[0])),
        "pronation_axis_error_deg": np.degrees(
            axis_error_rad(result.pronation_axis_fore, recording.pronation_axis_sensor)
        ),
        "flexion_rms_deg": np.degrees(angle_rms_rad(result.flexion_rad, truth[:, 0])),
        "pronation_rms_deg": np.degrees(angle_rms_rad(result.pronation_rad, truth[:, 1])),
        "residual_median_deg": float(np.degrees(np.nanmedian(result.residual_rad))),
        "lost_samples": result.lost_samples,
        "path_seconds": seconds,
    }
    if baselines:
        row["flexion_rms_hinge_path_deg"] = np.degrees(angle_rms_rad(hinge_path_flexion(recording), truth[:, 0]))
        nine = nine_d_angles(recording)
        row["flexion_rms_9d_deg"] = np.degrees(angle_rms_rad(nine[:, 0], truth[:, 0]))
        row["pronation_rms_9d_deg"] = np.degrees(angle_rms_rad(nine[:, 1], truth[:, 1]))
    return row


def arm_twin_study(
    seeds: Iterable[int],
    *,
    soft_tissue_deg: Iterable[float] = (0.0,),
    magnetic_disturbance: Iterable[bool] = (False, True),
    lost_sample_fraction: float = 0.01,
    device: str = "psmove",
    baselines: bool = True,
    progress: bool = False,
    lowpass_hz: float | None = AXIS_LOWPASS_HZ,
) -> pd.DataFrame:
    """Simulated arms (every seed x soft tissue x disturbance) through the 6D elbow path, one row each.

    Parameters
    ----------
    seeds : iterable of int
        Twin seeds; each draws its own mounts, pose, carrying angle, motion and sensor errors.
    soft_tissue_deg : iterable of float
        RMS soft-tissue wobble of each sensor, deg.
    magnetic_disturbance : iterable of bool
        With and/or without the indoor field disturbance (it reaches only the 9D baseline).
    lost_sample_fraction : float
        Share of samples lost in bursts, per sensor.
    device : str
        Error model of the twin's sensors.
    baselines : bool
        Also compute the hinge path and the 9D baseline.
    progress : bool
        Show a progress bar.
    lowpass_hz : float or None
        Cut-off (Hz) of the gyroscopes' low-pass for the elbow path's axis fits (None: unfiltered).

    Returns
    -------
    pandas.DataFrame
        One row per arm: ``seed, soft_tissue_deg, magnetic_disturbance`` and the columns of :func:`arm_study_row`
        (degrees; ``path_seconds`` the elbow path's run time, s). Simulated data.
    """
    cases = [(s, t, d) for s in seeds for t in soft_tissue_deg for d in magnetic_disturbance]
    if progress:
        from tqdm.auto import tqdm  # only where a bar is asked for: tqdm.auto probes the notebook front end

        cases = tqdm(cases, desc="simulated arms", unit="arm")
    rows = []
    for seed, tissue, disturbed in cases:
        recording = simulate_arm_chain(
            seed,
            device=device,
            magnetic_disturbance=disturbed,
            lost_sample_fraction=lost_sample_fraction,
            soft_tissue_deg=tissue,
        )
        rows.append(
            {
                "seed": seed,
                "soft_tissue_deg": float(tissue),
                "magnetic_disturbance": disturbed,
                **arm_study_row(recording, baselines=baselines, lowpass_hz=lowpass_hz),
            }
        )
    return pd.DataFrame(rows)


def arm_study_summary(study: pd.DataFrame) -> pd.DataFrame:
    """Per soft tissue and disturbance: the median and worst axis errors and angle RMS (deg) over the seeds."""
    keys = ["soft_tissue_deg", "magnetic_disturbance"]
    value_columns = [c for c in study.columns if c.endswith("_deg") and c not in keys]
    summary = study.groupby(keys)[value_columns].agg(["median", "max"])
    summary.columns = [f"{column} ({statistic})" for column, statistic in summary.columns]
    summary.insert(0, "arms", study.groupby(keys).size())
    return summary
