"""Figures of the arm-task and benchmark notebooks (06 nine-hole peg, 07 bean bag, 08 test-retest, 09 BROAD,
10 smartphone): one function per figure, taking the data and returning the matplotlib ``Figure``.
"""

from __future__ import annotations

from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from limbkit import analysis

OWN_FUSION_LABELS = {
    "android_rotation_vector": "Android rotation vector",
    "ios_core_motion": "iOS Core Motion attitude",
}
"""How a phone's own orientation fusion is named in a legend."""


# ---------------------------------------------------------------------------------------------------------------
# 10: a smartphone against optical ground truth.
# ---------------------------------------------------------------------------------------------------------------


def smartphone_error_figure(time_s, estimates: Mapping[str, np.ndarray], q_ref, *, title: str) -> Figure:
    """Heading (top) and inclination (bottom) error over time of each estimate against the reference.

    Parameters
    ----------
    time_s : (n,) array_like
        Sample times (s).
    estimates : mapping of str to (n, 4) array
        Legend label to estimated orientation (scalar-first quaternions, in the reference's frame).
    q_ref : (n, 4) array_like
        Reference orientation.
    title : str
        Title of the top panel (the recording).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for label, q in estimates.items():
        error = analysis.orientation_error(q, q_ref)
        axes[0].plot(time_s, np.degrees(error.heading_rad), lw=1, label=label)
        axes[1].plot(time_s, np.degrees(error.inclination_rad), lw=1)
    axes[0].set_ylabel("heading error (deg)")
    axes[1].set_ylabel("inclination error (deg)")
    axes[1].set_xlabel("time (s)")
    axes[0].set_title(title)
    axes[0].legend()
    axes[1].set_ylim(0, 8)
    return fig


# ---------------------------------------------------------------------------------------------------------------
# 08: test-retest reliability, dynamic time warping then Pearson.
# ---------------------------------------------------------------------------------------------------------------


def twin_retest_figure(first_trial, second_trial, result, *, title: str) -> Figure:
    """Two trials of shoulder elevation by time (left) and along the DTW warping path (right).

    Parameters
    ----------
    first_trial, second_trial : tuple of (n,) arrays
        ``(time from motion onset (s), shoulder elevation (deg))`` of each trial.
    result : limbkit.reliability.DtwPearson
        The two trials' DTW + Pearson result (``before``, ``after``, ``alignment``).
    title : str
        Title of the figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    (t1, first), (t2, second) = first_trial, second_trial
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 3.4))
    ax.plot(t1, first, label="trial 1")
    ax.plot(t2, second, label="trial 2")
    ax.set_xlabel("time from motion onset (s)")
    ax.set_ylabel("shoulder elevation (deg)")
    ax.set_title(f"before warping (r = {result.before.r:.3f} on normalised time)")
    ax.legend()
    bx.plot(result.alignment.first_warped, label="trial 1")
    bx.plot(result.alignment.second_warped, ls="--", label="trial 2")
    bx.set_xlabel("warping-path step")
    bx.set_ylabel("shoulder elevation (deg)")
    bx.set_title(f"after DTW (r = {result.after.r:.5f})")
    fig.suptitle(title)
    return fig


def wise_retest_figure(grid_s, first, second, result, retest, *, subject: str) -> Figure:
    """One pair of WISE elbow trials before and after warping, and r before against after for every pair.

    Parameters
    ----------
    grid_s : (n,) array_like
        The common time grid of the two trials (s).
    first, second : (n,) array_like
        IMU elbow flexion (deg) of the trial with the arm by the side and of the one with the shoulder abducted.
    result : limbkit.reliability.DtwPearson
        The pair's DTW + Pearson result.
    retest : pandas.DataFrame
        Every pair's ``imu_r_before``, ``imu_r_after``, ``kinect_r_before``, ``kinect_r_after``.
    subject : str
        The subject of the pair shown.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.3), width_ratios=[1.4, 1.4, 1])
    axes[0].plot(grid_s, first, label="lelb (arm by the side)")
    axes[0].plot(grid_s, second, label="lelb1 (shoulder abducted)")
    axes[0].set_xlabel("time (s)")
    axes[0].set_ylabel("IMU elbow flexion (deg)")
    axes[0].set_title(f"subject {subject}: before warping (r = {result.before.r:.2f})")
    axes[0].legend(fontsize=7)
    axes[1].plot(result.alignment.first_warped)
    axes[1].plot(result.alignment.second_warped, ls="--")
    axes[1].set_xlabel("warping-path step")
    axes[1].set_ylabel("IMU elbow flexion (deg)")
    axes[1].set_title(f"after DTW (r = {result.after.r:.3f})")
    for system, marker, label in (("imu", "o", "IMU"), ("kinect", "s", "Kinect")):
        axes[2].plot(retest[f"{system}_r_before"], retest[f"{system}_r_after"], marker, mfc="none", label=label)
    axes[2].plot([0, 1], [0, 1], color="0.6", lw=0.8)
    axes[2].set_xlabel("r before warping")
    axes[2].set_ylabel("r after warping")
    axes[2].set_title("all pairs")
    axes[2].legend()
    fig.suptitle("WISE (real): repeated elbow trials, DTW then Pearson")
    return fig


# ---------------------------------------------------------------------------------------------------------------
# 06 and 07: the wrist in the trunk frame during the nine-hole peg and bean bag tests.
# ---------------------------------------------------------------------------------------------------------------


def wrist_trajectory_figure(
    wrist: Mapping[str, np.ndarray],
    clock: Mapping[str, np.ndarray],
    along_axis,
    *,
    colors: Mapping[str, str],
    labels: Mapping[str, str],
    along_label: str,
    title: str,
    height_top_cm: float,
) -> Figure:
    """The wrist along a trunk-frame direction (top) and its height (bottom), per system.

    Parameters
    ----------
    wrist : mapping of str to (n, 3) array
        System (``truth``, ``mtx``, ``psmove``; those present are drawn) to wrist position in the trunk frame (m).
    clock : mapping of str to (n,) array
        System to sample times on the MTx clock (s).
    along_axis : (3,) array_like
        Unit direction of the top panel (the series of holes, the transfer of the bags), trunk frame.
    colors, labels : mapping of str to str
        Line colour and legend label of each system.
    along_label : str
        What the top panel shows, without its unit (cm).
    title : str
        Title of the top panel.
    height_top_cm : float
        Upper limit of the height axis (cm); its lower limit is 3 cm below the truth's lowest wrist.

    Returns
    -------
    matplotlib.figure.Figure
    """
    axis = np.asarray(along_axis, float)
    fig, (ax_along, ax_height) = plt.subplots(2, 1, figsize=(8, 5.6), sharex=True)
    for system in ("truth", "mtx", "psmove"):
        if system not in wrist:
            continue
        truth = system == "truth"
        style = dict(color=colors[system], label=labels[system], lw=1.0 if truth else 1.4, ls="--" if truth else "-")
        ax_along.plot(clock[system], 100 * wrist[system] @ axis, **style)
        ax_height.plot(clock[system], 100 * wrist[system][:, 2], **style)
    ax_along.set_ylabel(f"{along_label} (cm)")
    ax_height.set_ylabel("wrist height $z_T$ (cm)")
    ax_height.set_xlabel("time on the MTx clock (s)")
    ax_along.set_title(title)
    ax_along.legend(ncol=1, loc="center left")
    if "truth" in wrist:
        ax_height.set_ylim(100 * wrist["truth"][:, 2].min() - 3, height_top_cm)
    return fig


def wrist_position_figure(time_s, wrist_m, *, title: str) -> Figure:
    """The three trunk-frame coordinates of a wrist path over time (cm).

    Parameters
    ----------
    time_s : (n,) array_like
        Sample times (s).
    wrist_m : (n, 3) array_like
        Wrist position in the trunk frame (m).
    title : str
        Title of the axes.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(8, 3))
    for k, axis in enumerate("xyz"):
        ax.plot(time_s, 100 * np.asarray(wrist_m)[:, k], label=f"wrist {axis}$_T$")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("wrist position (cm)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    return fig


# ---------------------------------------------------------------------------------------------------------------
# 09: the BROAD benchmark.
# ---------------------------------------------------------------------------------------------------------------


def out_of_fold_figure(oof_table, vqf_total_deg: float) -> Figure:
    """In-sample and out-of-fold mean total RMSE of each filter as horizontal bars, VQF 9D's as a line.

    Parameters
    ----------
    oof_table : pandas.DataFrame
        Indexed by filter, with columns ``in-sample`` and ``out-of-fold`` (deg); drawn top to bottom in its order.
    vqf_total_deg : float
        VQF 9D's mean total RMSE at its defaults (deg).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(8, 4.2))
    order = oof_table.index[::-1]
    y = np.arange(len(order))
    ax.barh(
        y + 0.2,
        oof_table.loc[order, "in-sample"],
        height=0.4,
        label="in-sample (tuned and scored on the same trials)",
        color="0.7",
    )
    ax.barh(
        y - 0.2,
        oof_table.loc[order, "out-of-fold"],
        height=0.4,
        label="out-of-fold (tuned without the held-out motion type)",
        color="C0",
    )
    ax.axvline(vqf_total_deg, color="C3", lw=1, ls="--", label="VQF 9D, defaults")
    ax.set_yticks(y, order)
    ax.set_xlabel("mean total RMSE over the 20 trials (deg), 9D")
    ax.set_xlim(0, 12)
    ax.legend(loc="upper right", fontsize=8)
    return fig


def broad_trial_error_figure(time_s, estimates: Mapping[str, np.ndarray], q_ref, movement, *, title: str) -> Figure:
    """Heading (top) and inclination (bottom) error over one trial of each estimate, the scored phase in grey.

    Parameters
    ----------
    time_s : (n,) array_like
        Sample times (s).
    estimates : mapping of str to (n, 4) array
        Legend label to estimated orientation (scalar-first quaternions).
    q_ref : (n, 4) array_like
        The optical reference orientation.
    movement : (n,) array of bool
        The scored movement phase.
    title : str
        Title of the top panel (the trial).

    Returns
    -------
    matplotlib.figure.Figure
    """
    time_s = np.asarray(time_s)
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for label, q in estimates.items():
        error = analysis.orientation_error(q, q_ref)
        axes[0].plot(time_s, np.degrees(error.heading_rad), label=label, lw=1)
        axes[1].plot(time_s, np.degrees(error.inclination_rad), lw=1)
    for ax in axes:
        ax.axvspan(time_s[movement][0], time_s[movement][-1], color="0.9", zorder=0)
    axes[0].set_ylabel("heading error (deg)")
    axes[1].set_ylabel("inclination error (deg)")
    axes[1].set_xlabel("time (s); grey: scored movement phase")
    axes[0].set_title(title)
    axes[0].legend(ncol=2)
    axes[0].set_ylim(0, 30)
    axes[1].set_ylim(0, 10)
    return fig


def tuning_landscape_figure(grids: Mapping, *, fs_hz: float = 285.714285714) -> Figure:
    """Mean total RMSE over the grid of the complementary filters (by time constant), the Kalman filter (gyroscope
    and accelerometer noise at the best magnetometer noise) and Madgwick (by beta, 9D and 6D).

    Parameters
    ----------
    grids : mapping of str to limbkit.benchmark.GridResult
        The searches ``complementary_tuned_9d``, ``complementary_quaternion_tuned_9d``, ``kalman_tuned_9d``,
        ``madgwick_tuned_9d`` and ``madgwick_tuned_6d``.
    fs_hz : float
        Sampling rate the complementary filters' blend factor is turned into a time constant with (Hz).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4))
    for name, label in (
        ("complementary_tuned_9d", "Euler (eq. 8)"),
        ("complementary_quaternion_tuned_9d", "quaternion form"),
    ):
        g = grids[name]
        tau_s = (1 - g.values[0]) / (g.values[0] * fs_hz)
        axes[0].semilogx(tau_s, g.landscape(), "o-", label=label)
    axes[0].set_xlabel("time constant (s)")
    axes[0].set_ylabel("mean total RMSE (deg)")
    axes[0].set_title("complementary")
    axes[0].legend()
    g = grids["kalman_tuned_9d"]
    best = np.unravel_index(g.best_index, g.shape)
    image = axes[1].imshow(g.landscape()[:, :, best[2]], origin="lower", aspect="auto", vmax=30)
    axes[1].set_xticks(range(len(g.values[1])), [f"{v:g}" for v in g.values[1]])
    axes[1].set_yticks(range(len(g.values[0])), [f"{v:g}" for v in g.values[0]])
    axes[1].set_xlabel("acc_noise_mps2 (m/s²)")
    axes[1].set_ylabel("gyr_noise_rps (rad/s)")
    axes[1].set_title(f"Kalman, mag_noise = {g.values[2][best[2]]:g}")
    fig.colorbar(image, ax=axes[1], label="mean total RMSE (deg)")
    g = grids["madgwick_tuned_9d"]
    axes[2].plot(g.values[0], g.landscape(), "o-", ms=3, label="9D")
    g6 = grids["madgwick_tuned_6d"]
    axes[2].plot(g6.values[0], g6.landscape()[:], "o-", ms=3, label="6D")
    axes[2].set_xlabel("beta (rad/s)")
    axes[2].set_ylabel("mean total RMSE (deg)")
    axes[2].set_title("Madgwick (ahrs)")
    axes[2].legend()
    return fig
