"""Figures of the orientation experiments (the turntable, E1 and E2; the goniometer, E3): one function per figure,
each taking the computed data and returning the matplotlib Figure.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from limbkit.experiments.goniometer import unit_kind
from limbkit.experiments.orientation_experiments_tables import TurntableScale
from limbkit.paper import PaperResult

_UNIT_MARKERS = {"1": "o", "2": "s", "3": "^", "4": "D"}


def goniometer_pose_errors(
    poses: pd.DataFrame,
    units: Sequence[str],
    colors: Mapping[str, str],
    comparisons: Sequence[str] = ("MTx-ref zeroed at 0 deg", "truth"),
) -> Figure:
    """Mean ± SD of each unit's error in each goniometer pose (Fig. 4): one row per comparison, one column per
    session axis; the points of one angle are spread sideways so that they can be told apart.

    Parameters
    ----------
    poses : pandas.DataFrame
        Per-pose statistics: ``axis``, ``unit``, ``comparison``, ``angle_deg``, ``mean_deg``, ``sd_deg``.
    units : sequence of str
        The units to draw, in legend order.
    colors : mapping
        Device type -> colour.
    comparisons : sequence of str
        The comparisons, one row of axes each.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = plt.subplots(len(comparisons), 3, figsize=(15, 7.5), sharex=True, squeeze=False)
    for row, comparison in enumerate(comparisons):
        for col, axis in enumerate(("roll", "pitch", "yaw")):
            ax = axes[row, col]
            chosen = poses[(poses.axis == axis) & (poses.comparison == comparison)]
            drawn = [u for u in units if u in set(chosen.unit)]
            for k, unit in enumerate(drawn):
                rows = chosen[chosen.unit == unit]
                offset = (k - (len(drawn) - 1) / 2) * 0.9
                ax.errorbar(
                    rows.angle_deg + offset,
                    rows.mean_deg,
                    yerr=rows.sd_deg,
                    fmt=_UNIT_MARKERS[unit[-1]],
                    ms=4,
                    lw=0.9,
                    capsize=2,
                    color=colors[unit_kind(unit)],
                    label=unit,
                )
            ax.axhline(0.0, color="0.5", lw=0.8)
            ax.set_title(f"{axis} session, error vs {comparison} (simulated)")
            ax.set_ylabel(f"{axis} error (deg)")
            if row == len(comparisons) - 1:
                ax.set_xlabel("goniometer angle (deg)")
            ax.set_xticks(range(0, 81, 10))
        axes[row, 0].legend(ncol=2, fontsize=8)
    return fig


def turntable_rate_runs(e1: Mapping[str, Mapping], paper: Mapping[str, PaperResult]) -> Figure:
    """The reference's per-run turntable rate minus the nominal rate, as recorded and with the rests removed, per
    speed, beside the paper's mean ± SD (E1).

    Parameters
    ----------
    e1 : mapping
        Task -> :func:`~limbkit.experiments.static_calibration.turntable_rate_check` of that speed.
    paper : mapping
        Task -> the paper's rate.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(7, 3.2))
    for index, (task, result) in enumerate(e1.items()):
        recorded, removed = result["values"]
        nominal = result["as recorded"].nominal_radps
        x = index + np.linspace(-0.15, 0.15, len(recorded))
        ax.plot(x - 0.05, recorded - nominal, "o", color="C0", label="MTx as recorded" if not index else None)
        ax.plot(x + 0.05, removed - nominal, "s", color="C1", label="MTx, rests removed" if not index else None)
        ax.errorbar(
            index + 0.3,
            paper[task].value - nominal,
            yerr=paper[task].sd,
            fmt="k_",
            capsize=4,
            label="paper (mean +- SD)" if not index else None,
        )
    ax.axhline(0.0, color="grey", lw=0.8)
    ax.set_xticks(range(len(e1)), [f"{r['rpm']:.2f} rpm" for r in e1.values()])
    ax.set_ylabel("rate - 2 pi rpm / 60 (rad/s)")
    ax.set_title("E1: turntable speed by the MTx, five runs per speed (twin, synthetic)")
    ax.legend()
    return fig


def calibrated_turntable_rates(
    scales: Mapping[str, TurntableScale], paper: Mapping[str, PaperResult], colors: Mapping[str, str]
) -> Figure:
    """Each low-cost device's calibrated rate (rad/s) in the 45 rpm runs, beside the paper's mean ± SD (E2).

    Parameters
    ----------
    scales : mapping
        Device -> its :class:`~limbkit.experiments.orientation_experiments_tables.TurntableScale`.
    paper : mapping
        Device -> the paper's 45 rpm rate.
    colors : mapping
        Device -> colour.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(7, 3.2))
    for index, (device, scale) in enumerate(scales.items()):
        reference = paper[device]
        x = index + np.linspace(-0.15, 0.15, len(scale.rates_45))
        ax.plot(x, scale.rates_45, "o", color=colors[device], label=f"{device} (twin)")
        ax.errorbar(
            index + 0.3,
            reference.value,
            yerr=reference.sd,
            fmt="k_",
            capsize=4,
            label="paper (mean +- SD)" if not index else None,
        )
    ax.axhline(2 * math.pi * 45 / 60, color="grey", lw=0.8, label="45 rpm")
    ax.set_xticks(range(len(scales)), list(scales))
    ax.set_ylabel("calibrated rate (rad/s)")
    ax.set_title("E2: 45 rpm after calibration (scale from the 33 1/3 rpm runs)")
    ax.legend(ncol=2)
    return fig
