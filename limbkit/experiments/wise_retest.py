"""The WISE elbow retest: each subject's two elbow trials per side (``lelb``/``lelb1``, ``relb``/``relb1``) compared
by DTW then Pearson, and by the CMC between and within the trials, for the IMU jacket and the Kinect.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from limbkit import datasets, reliability, tasks


def elbow_series(samples: pd.DataFrame, system: str, stem: str):
    """``(time_s, angle_deg, repetitions)`` of one system (``"imu"`` or ``"kinect"``) in one WISE trial: its smoothed
    elbow angle on the valid samples (:func:`limbkit.tasks.wise_repetition_peaks`) and the repetitions segmented on
    that system's angle.
    """
    result = tasks.wise_repetition_peaks(
        samples.index.to_numpy(),
        samples[f"kinect_{stem}"].to_numpy(),
        samples[f"imu_{stem}"].to_numpy(),
        joint="elbow_flexion",
    )
    angle = result.kinect_deg if system == "kinect" else result.imu_deg
    reps = tasks.segment_repetitions(angle, min_peak_deg=80.0, min_prominence_deg=50.0)
    return result.time_s, angle, reps


def elbow_retest(wise_root: Path | str, *, grid_s: float, cycle_frames: int):
    """The retest of every subject's two elbow trials per side.

    The two trials of a side are put on a common time grid (``grid_s`` from :data:`limbkit.tasks.WISE_SKIP_S` on,
    linear interpolation), compared by :func:`limbkit.reliability.dtw_pearson` and the CMC, and each trial's
    repetitions are time-normalised to ``cycle_frames`` frames for the CMC within a trial and the mean cycles.

    Returns
    -------
    retest : pandas.DataFrame
        One row per subject and side (median Kinect shoulder abduction of each trial, then per system r before and
        after warping, p after, CMC between, within each trial and of the mean cycles, r of the mean cycles).
    examples : dict
        ``(subject, side)`` -> ``(grid, [trial 1, trial 2] on the grid, DtwPearson)`` of the IMU.
    not_paired : list of str
        The sides left out for lack of one of the two trials.
    """
    trials_wise = datasets.wise_trials(wise_root)
    available = set(zip(trials_wise["subject"], trials_wise["exercise"], strict=True))
    path_of = {(r.subject, r.exercise): r.path for r in trials_wise.itertuples()}
    rows, examples, not_paired = [], {}, []
    for subject in sorted(trials_wise["subject"].unique(), key=int):
        for side, first_code in (("left", "lelb"), ("right", "relb")):
            second_code = first_code + "1"
            if not {(subject, first_code), (subject, second_code)} <= available:
                absent = sorted({first_code, second_code} - {c for s, c in available if s == subject})
                not_paired.append(f"{subject} {side}: no {' or '.join(absent)} trial")
                continue
            stem = datasets.WISE_EXERCISES[first_code][0]
            samples = {c: datasets.load_wise_trial(path_of[(subject, c)])[0] for c in (first_code, second_code)}
            abducted = {c: float(np.nanmedian(samples[c][f"kinect_{side}_shoulder_abduction"])) for c in samples}
            row = {
                "subject": subject,
                "side": side,
                "abduction_trial1_deg": abducted[first_code],
                "abduction_trial2_deg": abducted[second_code],
            }
            for system in ("imu", "kinect"):
                series = {c: elbow_series(samples[c], system, stem) for c in samples}
                end = min(series[c][0][-1] for c in series)
                grid = np.arange(tasks.WISE_SKIP_S, end, grid_s)
                on_grid = [np.interp(grid, series[c][0], series[c][1]) for c in (first_code, second_code)]
                result = reliability.dtw_pearson(*on_grid)
                cycles = {
                    c: reliability.repetition_cycles(
                        series[c][1], series[c][2].start_index, series[c][2].end_index, cycle_frames
                    )
                    for c in (first_code, second_code)
                }
                row[f"{system}_r_before"] = result.before.r
                row[f"{system}_r_after"] = result.after.r
                row[f"{system}_p_after"] = result.after.p
                row[f"{system}_cmc_between"] = reliability.coefficient_of_multiple_correlation(on_grid)
                row[f"{system}_cmc_within_1"] = reliability.repetition_cmc(cycles[first_code])
                row[f"{system}_cmc_within_2"] = reliability.repetition_cmc(cycles[second_code])
                # Without warping but cycle by cycle: the mean time-normalised repetition of each trial.
                mean_cycles = [cycles[c].mean(axis=0) for c in (first_code, second_code)]
                row[f"{system}_r_mean_cycle"] = reliability.pearson(*mean_cycles).r
                row[f"{system}_cmc_mean_cycle"] = reliability.coefficient_of_multiple_correlation(mean_cycles)
                if system == "imu":
                    examples[(subject, side)] = (grid, on_grid, result)
            rows.append(row)
    return pd.DataFrame(rows), examples, not_paired
