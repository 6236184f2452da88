"""Figures of the dataset tour (00), the static-calibration (01) and the range-of-motion (05) notebooks: one
function per figure, taking the data and returning the matplotlib ``Figure``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from limbkit import calibration as cal
from limbkit import datasets, frames
from limbkit.frames import GRAVITY_MPS2
from limbkit.recording import Recording

SENSOR_KINDS = (("acc", "accelerometer"), ("gyr", "gyroscope"), ("mag", "magnetometer"))
"""Channel kind and its name, one row of :func:`raw_sensor_figure` each."""


# ---------------------------------------------------------------------------------------------------------------
# 00: the dataset tour.
# ---------------------------------------------------------------------------------------------------------------


def channel_unit(channel) -> str:
    """A channel's unit: ``units``, or ``raw_units`` for raw counts (``units`` ``n/a``)."""
    unit = channel["units"]
    return channel.get("raw_units", unit) if unit == "n/a" else unit


def raw_sensor_figure(recordings: Sequence[tuple[str, Recording]]) -> Figure:
    """Each device's raw accelerometer, gyroscope and magnetometer channels (rows) over time, one column per
    device, in the device's own units, with the static poses shaded.

    Parameters
    ----------
    recordings : sequence of (str, Recording)
        Tracked point (the channel prefix) and its recording.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(
        len(SENSOR_KINDS), len(recordings), figsize=(4 * len(recordings), 8), sharex=True, squeeze=False
    )
    for col, (name, rec) in enumerate(recordings):
        poses = rec.events[rec.events.trial_type.str.startswith("pose_")] if len(rec.events) else rec.events
        for row, (kind, label) in enumerate(SENSOR_KINDS):
            ax = axes[row, col]
            for _, ev in poses.iterrows():
                ax.axvspan(ev.onset, ev.onset + ev.duration, color="0.92", lw=0)
            channels = rec.channels[rec.channels.name.str.startswith(f"{name}_{kind}_")]
            if channels.empty:
                ax.text(0.5, 0.5, f"no {label}", transform=ax.transAxes, ha="center", va="center")
            for _, ch in channels.iterrows():
                ax.plot(rec.time, rec.samples[ch["name"]], lw=0.8, label=ch["component"])
            if not channels.empty:
                ax.set_ylabel(f"{label} ({channel_unit(channels.iloc[0])})")
                ax.legend(loc="upper right", fontsize=7, ncol=3)
            if row == 0:
                simulated = " — simulated" if rec.info.synthetic else ""
                ax.set_title(f"{name} ({rec.fs_hz:g} Hz){simulated}")
            if row == len(SENSOR_KINDS) - 1:
                ax.set_xlabel("time (s)")
    return fig


def turntable_and_goniometer_figure(turntable: Mapping[str, Recording], mtx: Recording, truth: Recording) -> Figure:
    """Left: each device's z rate on the turntable, minus its rest level (first 2 s) and scaled to its maximum.
    Right: the MTx's on-board roll angle (Z-Y'-X'' Euler) in the goniometer roll test beside the true rig roll.

    Parameters
    ----------
    turntable : mapping of str to Recording
        Tracked point to its turntable recording (45 rpm).
    mtx : Recording
        The ``mtx1`` goniometer roll recording.
    truth : Recording
        The true motion of the same session (tracked point ``rig``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(15, 4))
    for name, rec in turntable.items():
        gz = rec.samples[f"{name}_gyr_z"].to_numpy(dtype=float)
        gz = gz - gz[rec.time < 2.0].mean()  # the rest level: raw counts have their zero near 8192 (Wii), not 0
        unit = channel_unit(rec.channels.set_index("name").loc[f"{name}_gyr_z"])
        ax1.plot(rec.time, gz / np.abs(gz).max(), lw=0.8, label=f"{name} ({unit}, scaled)")
    ax1.set_xlabel("time (s)")
    ax1.set_ylabel("z rate minus rest level, / its maximum")
    ax1.legend(fontsize=8)
    ax1.set_title("turntable 45 rpm, run 1 — simulated")

    roll_mtx = np.degrees(frames.quat_to_euler_zyx(mtx.vectors("mtx1", "ori"))[:, 2])
    roll_truth = np.degrees(frames.quat_to_euler_zyx(truth.vectors("rig", "ori"))[:, 2])
    ax2.plot(mtx.time, roll_mtx, lw=0.8, label="mtx1 on-board roll")
    ax2.plot(truth.time, roll_truth, lw=0.8, ls="--", label="true rig roll")
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("roll (deg)")
    ax2.legend(fontsize=8)
    ax2.set_title("goniometer roll, 0 to 80 deg — simulated")
    return fig


# ---------------------------------------------------------------------------------------------------------------
# 01: static calibration.
# ---------------------------------------------------------------------------------------------------------------


def face_norm_figure(calibrations: Mapping, sixpos: Mapping[str, Recording], units, method: str) -> Figure:
    """Static |acc| - g per face of the six-position recording, per unit (columns): with the nominal scale only
    (top, m/s^2, from the unit's true ``zero_counts`` and ``counts_per_mps2``) and calibrated (bottom, mm/s^2).

    Parameters
    ----------
    calibrations : mapping of str to calibration
        Unit to its calibration (``segments`` per face, ``sensors["acc"]``).
    sixpos : mapping of str to Recording
        Unit to its six-position recording (with ``limbkit.true_parameters``).
    units : sequence of str
        The units, in column order.
    method : str
        The accelerometer model, for the label.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(2, len(units), figsize=(11, 5.0), sharex=True, sharey="row", squeeze=False)
    faces = cal.POSES
    x = np.arange(len(faces))
    for column, unit in enumerate(units):
        calibration = calibrations[unit]
        p = sixpos[unit].info.true_parameters["acc"]
        raw = sixpos[unit].vectors(unit, "acc").astype(float)
        nominal = (raw - p.get("zero_counts", 0.0)) / p.get("counts_per_mps2", 1.0)
        segments = [slice(*calibration.segments[f]) for f in faces]
        before = [np.linalg.norm(nominal[s].mean(axis=0)) - GRAVITY_MPS2 for s in segments]
        after = [np.linalg.norm(calibration.sensors["acc"].apply(raw[s].mean(axis=0))) - GRAVITY_MPS2 for s in segments]
        axes[0, column].bar(x, before, 0.6, color="C0")
        axes[1, column].bar(x, 1000 * np.array(after), 0.6, color="C1")
        axes[0, column].set_title(unit)
        axes[1, column].set_xticks(x, faces, rotation=60)
    axes[0, 0].set_ylabel("nominal scale:\n|acc| - g (m/s²)")
    axes[1, 0].set_ylabel(f"calibrated ({method}):\n|acc| - g (mm/s²)")
    fig.suptitle("Static |acc| per face of the six-position recording, twin (synthetic)")
    return fig


def field_norm_figure(norms: Mapping[tuple[str, str], np.ndarray], times: Mapping[str, np.ndarray]) -> Figure:
    """Calibrated field norm |m| - 1 (%) over the magnetometer tumble, per unit and model (ellipsoid solid).

    Parameters
    ----------
    norms : mapping of (str, str) to (n,) array
        ``(unit, model)`` to |m| - 1 over the tumble (a fraction).
    times : mapping of str to (n,) array
        Unit to time since the start of the tumble (s).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(7, 3.2))
    for (unit, name), values in norms.items():
        ax.plot(times[unit], 100 * values, label=f"{unit}, {name}", lw=1.0, ls="-" if name == "ellipsoid" else "--")
    ax.set_xlabel("time in the tumble (s)")
    ax.set_ylabel("|m| - 1 (%)")
    ax.set_title("Calibrated field norm on the noise-free field, twin (synthetic)")
    ax.legend(ncol=2)
    return fig


# ---------------------------------------------------------------------------------------------------------------
# 05: range of motion.
# ---------------------------------------------------------------------------------------------------------------


def abduction_figure(curves_by_kind: Mapping[str, Mapping[str, tuple]], colors: Mapping[str, str]) -> Figure:
    """Shoulder elevation over time, one panel per kind of abduction, each device on its own clock, the truth
    dashed.

    Parameters
    ----------
    curves_by_kind : mapping of str to mapping of str to (t, angle, repetitions)
        Kind (``"healthy"``) to device (or ``"truth"``) to its time (s) and elevation (deg).
    colors : mapping of str to str
        Device to its colour.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(1, len(curves_by_kind), figsize=(10, 3.4))
    for ax, (kind, curves) in zip(axes, curves_by_kind.items(), strict=True):
        for name, (t, angle, _) in curves.items():
            style = {"color": "k", "lw": 0.8, "ls": "--"} if name == "truth" else {"color": colors[name]}
            ax.plot(t, angle, label=name, **style)
        ax.set_title(f"{kind} shoulder abduction (twin, synthetic)")
        ax.set_xlabel("time on each device's clock (s)")
    axes[0].set_ylabel("shoulder elevation (deg)")
    axes[0].legend()
    return fig


def elbow_phone_figure(time_s, flexion_mtx, flexion_phone, bound_deg: float, colors: Mapping[str, str]) -> Figure:
    """Elbow flexion of the phone (on the MTx's clock) against the MTx's (top) and their difference with the
    paper's bound (bottom).

    Parameters
    ----------
    time_s : (n,) array_like
        The MTx's sample times (s).
    flexion_mtx, flexion_phone : (n,) array_like
        Elbow flexion (deg) by the MTx and by the phone resampled to the MTx's clock (NaN outside its recording).
    bound_deg : float
        The paper's bound on the difference (deg).
    colors : mapping of str to str
        ``"mtx"`` and ``"phone"`` to their colours.

    Returns
    -------
    matplotlib.figure.Figure
    """
    time_s, flexion_mtx, flexion_phone = np.asarray(time_s), np.asarray(flexion_mtx), np.asarray(flexion_phone)
    both = np.isfinite(flexion_phone)
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(8, 4.6), sharex=True, height_ratios=[3, 1.3])
    ax.plot(time_s, flexion_mtx, color=colors["mtx"], label="MTx")
    ax.plot(time_s[both], flexion_phone[both], color=colors["phone"], ls="--", label="phone (clock aligned)")
    ax.set_ylabel("elbow flexion (deg)")
    ax.set_title("E6: elbow extension, phone against MTx on the forearm (twin, synthetic)")
    ax.legend()
    bx.plot(time_s[both], flexion_phone[both] - flexion_mtx[both], color="k", lw=0.8)
    bx.axhspan(-bound_deg, bound_deg, color="0.9", label=f"paper's bound +-{bound_deg:.0f} deg")
    bx.set_ylabel("phone - MTx (deg)")
    bx.set_xlabel("time on the MTx's clock (s)")
    bx.legend(loc="upper right")
    return fig


def joint_angle_figure(recording: Recording, title: str) -> Figure:
    """The elevation and flexion angles of a joint-angle recording over time, its repetitions shaded.

    Parameters
    ----------
    recording : Recording
        Joint angles (channels ``*_jntang_*``, deg) with ``repetition`` events.
    title : str
        The panel's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(8, 3))
    for name in [c for c in recording.samples.columns if "_jntang_" in c]:
        if name.endswith(("elevation", "flexion")):
            ax.plot(recording.time, recording.samples[name], label=name)
    reps = recording.events[recording.events["trial_type"] == "repetition"]
    for onset, duration in zip(reps["onset"], reps["duration"], strict=True):
        ax.axvspan(onset, onset + duration, color="0.92", lw=0)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("angle (deg)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    return fig


def wise_trials_figure(results: Mapping, peak_tables: Mapping[str, pd.DataFrame], shown) -> Figure:
    """WISE trials (one panel each): the smoothed Kinect and IMU angles, limbkit's repetitions (alternating bands)
    and peaks, and the authors' tabulated peaks.

    Parameters
    ----------
    results : mapping of (str, str) to tasks.WiseRepetitions
        ``(subject, exercise)`` to limbkit's segmentation of the trial.
    peak_tables : mapping of str to pandas.DataFrame
        Subject to the authors' peak table (``exercise``, ``repetition``, ``kinect_peak_deg``, ``imu_peak_deg``).
    shown : sequence of (str, str)
        The trials to draw.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(len(shown), 1, figsize=(8, 3.1 * len(shown)), sharex=False, squeeze=False)
    axes = axes[:, 0]
    for ax, (subject, exercise) in zip(axes, shown, strict=True):
        result = results[(subject, exercise)]
        tab = peak_tables[subject][peak_tables[subject]["exercise"] == exercise]
        reps = result.repetitions
        for r, (s, e) in enumerate(zip(reps.start_index, reps.end_index, strict=True)):
            ax.axvspan(result.time_s[s], result.time_s[e], color="0.88" if r % 2 else "0.95", lw=0)
        ax.plot(result.time_s, result.kinect_deg, color="C0", label="Kinect (smoothed)")
        ax.plot(result.time_s, result.imu_deg, color="C1", label="IMU (smoothed)")
        peak_t = result.time_s[reps.peak_index]
        ax.plot(peak_t, result.kinect_peak_deg, "o", color="C0", mfc="none", label="limbkit: Kinect peak")
        imu_peak_t = [
            result.time_s[s + int(np.argmax(result.imu_deg[s : e + 1]))]
            for s, e in zip(reps.start_index, reps.end_index, strict=True)
        ]
        ax.plot(imu_peak_t, result.imu_peak_deg, "s", color="C1", mfc="none", label="limbkit: IMU peak")
        j = tab["repetition"].to_numpy() - 1
        ax.plot(peak_t[j], tab["kinect_peak_deg"], "x", color="k", label="table: Kinect peak")
        ax.plot(peak_t[j], tab["imu_peak_deg"], "+", color="C3", ms=9, label="table: IMU peak (rank j)")
        ax.set_title(f"subject {subject}, {datasets.WISE_EXERCISES[exercise][1]}")
        ax.set_ylabel("angle (deg)")
    axes[-1].set_xlabel("time (s)")
    fig.legend(*axes[0].get_legend_handles_labels(), ncol=3, fontsize=8, loc="outside lower center")
    return fig


def bland_altman_figure(peaks: pd.DataFrame, agreement: Mapping[str, tuple]) -> Figure:
    """Bland-Altman of IMU against Kinect per-repetition peaks, one panel per joint (solid: bias, dashed: limits).

    Parameters
    ----------
    peaks : pandas.DataFrame
        ``joint``, ``imu_deg``, ``kinect_deg`` per repetition.
    agreement : mapping of str to tuple
        Joint (and ``"all"``, not drawn) to a tuple whose first item is its Bland-Altman result.

    Returns
    -------
    matplotlib.figure.Figure
    """
    joints = [j for j in agreement if j != "all"]
    fig, axes = plt.subplots(1, len(joints), figsize=(10, 3.2), sharey=True)
    for ax, joint in zip(axes, joints, strict=True):
        group = peaks[peaks["joint"] == joint]
        ba = agreement[joint][0]
        mean = (group["imu_deg"] + group["kinect_deg"]) / 2
        ax.scatter(mean, group["imu_deg"] - group["kinect_deg"], s=8, alpha=0.6)
        ax.axhline(ba.bias, color="k")
        for level in (ba.lower_loa, ba.upper_loa):
            ax.axhline(level, color="k", ls="--", lw=1)
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set_title(joint.replace("_", " "))
        ax.set_xlabel("mean of the two (deg)")
    axes[0].set_ylabel("IMU - Kinect peak (deg)")
    fig.suptitle("WISE (real): Bland-Altman of per-repetition peaks, 9 subjects (solid: bias, dashed: 95 % limits)")
    return fig
