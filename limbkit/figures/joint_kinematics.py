"""Figures of notebook 11 (joint kinematics): one function per figure, taking the data and returning the Figure."""

from __future__ import annotations

from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

BASELINE_LABELS = {
    "6d_no_heading_correction": "6D per segment, no heading correction",
    "9d": "9D per segment (magnetometer)",
}
"""How the baselines of :func:`limbkit.experiments.joint_kinematics.baseline_angles` are named in a legend."""


def hinge_chain_figure(time_s, truth_rad, estimate_rad, baselines: Mapping[str, np.ndarray], *, title: str) -> Figure:
    """One chain's hinge angle: truth, the 6D hinge path and the baselines (top), and each one's error (bottom).

    Parameters
    ----------
    time_s : (n,) array_like
        Sample times, s.
    truth_rad, estimate_rad : (n,) array_like
        True and estimated hinge angle, rad (drawn in deg).
    baselines : mapping of str to (n,) array
        Baseline name (a key of :data:`BASELINE_LABELS` or a label) to its hinge angle, rad.
    title : str
        Title of the top panel.

    Returns
    -------
    matplotlib.figure.Figure
    """
    time_s = np.asarray(time_s, dtype=float)
    truth = np.degrees(np.asarray(truth_rad, dtype=float))
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True, height_ratios=(3, 2))
    axes[0].plot(time_s, truth, color="black", lw=2.0, label="truth")
    curves = {"6D hinge path (this work)": estimate_rad}
    curves.update({BASELINE_LABELS.get(k, k): v for k, v in baselines.items()})
    for label, angle in curves.items():
        angle_deg = np.degrees(np.asarray(angle, dtype=float))
        axes[0].plot(time_s, angle_deg, lw=1.0, label=label)
        error = (angle_deg - truth + 180.0) % 360.0 - 180.0
        axes[1].plot(time_s, error, lw=1.0)
    for level in (-90.0, 90.0):
        axes[0].axhline(level, color="grey", lw=0.6, ls=":")
    axes[0].set_ylabel("hinge angle (deg)")
    axes[1].set_ylabel("error (deg)")
    axes[1].set_xlabel("time (s)")
    axes[0].set_title(title)
    axes[0].legend(fontsize=8, loc="upper right")
    return fig


def per_seed_errors_figure(study: pd.DataFrame, *, title: str = "SIMULATED: per-seed errors") -> Figure:
    """Axis errors and hinge-angle RMS per seed, hinge axis and disturbance, with the baselines' RMS (log scale).

    Parameters
    ----------
    study : pandas.DataFrame
        :func:`limbkit.experiments.joint_kinematics.hinge_twin_study` output (deg columns).
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    cases = list(study.groupby(["hinge_axis", "magnetic_disturbance"], sort=True))
    positions = np.arange(len(cases))
    labels = [f"{axis}, {'disturbed' if disturbed else 'clean'}" for (axis, disturbed), _ in cases]
    columns = [
        ("axis_error_proximal_deg", "axis error, proximal", "o"),
        ("axis_error_distal_deg", "axis error, distal", "s"),
    ]
    for offset, (column, label, marker) in zip((-0.12, 0.12), columns, strict=True):
        for i, (_, group) in enumerate(cases):
            axes[0].scatter(
                np.full(len(group), i + offset),
                group[column],
                marker=marker,
                s=14,
                color=f"C{0 if offset < 0 else 1}",
                label=label if i == 0 else None,
            )
    axes[0].set_ylabel("axis error (deg)")
    rms_columns = [("hinge_rms_deg", "6D hinge path")]
    rms_columns += [(f"{k}_rms_deg", v) for k, v in BASELINE_LABELS.items() if f"{k}_rms_deg" in study.columns]
    for j, (column, label) in enumerate(rms_columns):
        for i, (_, group) in enumerate(cases):
            axes[1].scatter(
                np.full(len(group), i + 0.12 * (j - 1)),
                group[column],
                s=14,
                color=f"C{j + 2}",
                label=label if i == 0 else None,
            )
    axes[1].set_yscale("log")
    axes[1].set_ylabel("hinge angle RMS error (deg)")
    for ax in axes:
        ax.set_xticks(positions, labels, rotation=30, ha="right")
        ax.set_xlabel("hinge axis (proximal segment frame), magnetic field")
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return fig


def wise_elbow_trial_figure(series, repetitions: pd.DataFrame, *, title: str) -> Figure:
    """One WISE elbow trial: both systems' raw elbow flexion over time, the compared samples, and each
    repetition's peaks (top); IMU minus Kinect (bottom).

    Parameters
    ----------
    series : limbkit.experiments.wise_elbow.ElbowSeries
        The trial (angles deg, time s).
    repetitions : pandas.DataFrame
        That trial's rows of :attr:`limbkit.experiments.wise_elbow.WiseElbowComparison.repetitions`.
    title : str
        Title (the subject and exercise; REAL data).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True, height_ratios=(3, 2))
    axes[0].plot(series.time_s, series.kinect_deg, color="C0", lw=1.2, label="Kinect")
    axes[0].plot(series.time_s, series.imu_deg, color="C1", lw=1.2, label="IMU jacket")
    axes[0].scatter(
        repetitions["peak_time_s"],
        repetitions["kinect_peak_deg"],
        color="C0",
        marker="v",
        zorder=3,
        label="repetition peak, Kinect (smoothed)",
    )
    axes[0].scatter(
        repetitions["peak_time_s"],
        repetitions["imu_peak_deg"],
        color="C1",
        marker="^",
        zorder=3,
        label="repetition peak, IMU (smoothed)",
    )
    compared = series.compared
    if compared.any():
        axes[0].axvspan(series.time_s[compared][0], series.time_s[compared][-1], color="grey", alpha=0.08)
    difference = np.where(compared, series.imu_deg - series.kinect_deg, np.nan)
    axes[1].plot(series.time_s, difference, color="C3", lw=1.0)
    axes[1].axhline(0.0, color="grey", lw=0.6)
    axes[0].set_ylabel("elbow flexion (deg)")
    axes[1].set_ylabel("IMU - Kinect (deg)")
    axes[1].set_xlabel("time (s)")
    axes[0].set_title(title)
    axes[0].legend(fontsize=8)
    return fig


def wise_elbow_peaks_figure(repetitions: pd.DataFrame, *, title: str = "REAL (WISE): elbow peaks") -> Figure:
    """Per-repetition peaks of all elbow trials: IMU against Kinect (left) and their difference per exercise (right).

    Parameters
    ----------
    repetitions : pandas.DataFrame
        :attr:`limbkit.experiments.wise_elbow.WiseElbowComparison.repetitions` (deg).
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained")
    exercises = list(dict.fromkeys(repetitions["exercise"]))
    for i, exercise in enumerate(exercises):
        rows = repetitions[repetitions["exercise"] == exercise]
        axes[0].scatter(rows["kinect_peak_deg"], rows["imu_peak_deg"], s=12, color=f"C{i}", label=exercise)
        axes[1].scatter(
            np.full(len(rows), i) + np.linspace(-0.2, 0.2, len(rows)), rows["peak_difference_deg"], s=12, color=f"C{i}"
        )
    low = float(np.nanmin(repetitions[["kinect_peak_deg", "imu_peak_deg"]].to_numpy())) if len(repetitions) else 0.0
    high = float(np.nanmax(repetitions[["kinect_peak_deg", "imu_peak_deg"]].to_numpy())) if len(repetitions) else 1.0
    axes[0].plot([low, high], [low, high], color="grey", lw=0.8, ls="--", label="identity")
    axes[0].set_xlabel("Kinect peak elbow flexion (deg)")
    axes[0].set_ylabel("IMU peak elbow flexion (deg)")
    axes[0].legend(fontsize=8)
    axes[1].axhline(0.0, color="grey", lw=0.6)
    axes[1].set_xticks(range(len(exercises)), exercises)
    axes[1].set_xlabel("exercise")
    axes[1].set_ylabel("peak difference, IMU - Kinect (deg)")
    fig.suptitle(title)
    return fig


def soft_tissue_figure(study: pd.DataFrame, *, title: str = "SIMULATED: soft-tissue wobble") -> Figure:
    """Axis error and hinge RMS against the soft-tissue wobble's RMS angle, per chain (deg on both axes).

    Parameters
    ----------
    study : pandas.DataFrame
        :func:`limbkit.experiments.joint_kinematics_failures.soft_tissue_study` output.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
    for i, (axis, group) in enumerate(study.groupby("hinge_axis")):
        jitter = 0.05 * (i - 1)
        worst_axis = group[["axis_error_proximal_deg", "axis_error_distal_deg"]].max(axis=1)
        axes[0].scatter(group["soft_tissue_deg"] + jitter, worst_axis, s=16, color=f"C{i}", label=f"hinge {axis}")
        axes[1].scatter(group["soft_tissue_deg"] + jitter, group["hinge_rms_deg"], s=16, color=f"C{i}")
    axes[0].set_ylabel("worse of the two axis errors (deg)")
    axes[1].set_ylabel("hinge angle RMS error (deg)")
    for ax in axes:
        ax.set_xlabel("soft-tissue wobble, RMS per sensor (deg)")
        ax.set_yscale("log")
    axes[0].legend(fontsize=8)
    fig.suptitle(title)
    return fig
