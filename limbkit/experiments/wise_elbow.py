"""WISE elbow flexion, IMU jacket against Kinect, per trial and per repetition (real data, joint angles only).

The published WISE trials (:mod:`limbkit.datasets.wise`) hold the joint angles each system computed, about 3.6
samples per second: no gyroscope, accelerometer or orientation. They can therefore compare the jacket's elbow angle
with the Kinect's, but cannot feed a path that needs raw inertial data (the 6D hinge path of
:mod:`limbkit.pipeline.joints`).

Both angles are in degrees, as the files give them (elbow flexion, 0 = extended). Samples are compared after the
trial's rest (:func:`limbkit.tasks.wise_start_index`, the authors' 12 s rule), and only where both systems give a
number below :data:`limbkit.tasks.WISE_ELBOW_VALID_BELOW_DEG` (200 deg: above it the jacket's angle has wrapped).
Every sample left out is counted: missing (the recorder's ``666``, read as NaN) or wrapped.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from limbkit import tasks
from limbkit.datasets import load_wise_trial, wise_trials
from limbkit.datasets.wise import WISE_EXERCISES

WISE_ELBOW_EXERCISES = tuple(code for code, (stem, _) in WISE_EXERCISES.items() if stem.endswith("elbow_flexion"))
"""Exercise codes of the elbow flexion trials (``lelb``, ``lelb1``, ``relb``, ``relb1``)."""


@dataclass(frozen=True)
class ElbowSeries:
    """One WISE trial's elbow flexion from both systems, raw (unsmoothed), on the file's time base.

    Attributes
    ----------
    time_s : numpy.ndarray
        (N,) sample times from the start of the trial, s.
    kinect_deg, imu_deg : numpy.ndarray
        (N,) elbow flexion of the Kinect and of the IMU jacket, deg; NaN where the file holds ``666``.
    compared : numpy.ndarray
        (N,) bool: after the rest, both finite, both below 200 deg.
    missing : int
        Samples after the rest where either system holds ``666`` (NaN).
    wrapped : int
        Samples after the rest, both finite, where either angle is at or above 200 deg.
    skipped_rest : int
        Samples of the rest at the start (up to the first that rounds to 12 s), not compared.
    """

    time_s: np.ndarray
    kinect_deg: np.ndarray
    imu_deg: np.ndarray
    compared: np.ndarray
    missing: int
    wrapped: int
    skipped_rest: int


def elbow_series(samples: pd.DataFrame, exercise: str) -> ElbowSeries:
    """The elbow flexion of an elbow trial, both systems, with which samples can be compared and why not.

    Parameters
    ----------
    samples : pandas.DataFrame
        A trial as :func:`limbkit.datasets.load_wise_trial` returns it (index time in s, angles in deg).
    exercise : str
        The trial's exercise code, one of :data:`WISE_ELBOW_EXERCISES`.

    Returns
    -------
    ElbowSeries
    """
    if exercise not in WISE_ELBOW_EXERCISES:
        raise ValueError(f"exercise must be one of {', '.join(WISE_ELBOW_EXERCISES)}, got {exercise!r}")
    stem = WISE_EXERCISES[exercise][0]
    for column in (f"kinect_{stem}", f"imu_{stem}"):
        if column not in samples.columns:
            raise ValueError(f"samples has no column {column!r}: not a WISE trial table")
    time_s = samples.index.to_numpy(dtype=float)
    kinect = samples[f"kinect_{stem}"].to_numpy(dtype=float)
    imu = samples[f"imu_{stem}"].to_numpy(dtype=float)
    after_rest = np.arange(len(time_s)) >= tasks.wise_start_index(time_s) if len(time_s) else np.zeros(0, bool)
    finite = np.isfinite(kinect) & np.isfinite(imu)
    limit = tasks.WISE_ELBOW_VALID_BELOW_DEG
    in_range = np.zeros(len(time_s), dtype=bool)
    in_range[finite] = (kinect[finite] < limit) & (imu[finite] < limit)
    compared = after_rest & finite & in_range
    return ElbowSeries(
        time_s=time_s,
        kinect_deg=kinect,
        imu_deg=imu,
        compared=compared,
        missing=int(np.count_nonzero(after_rest & ~finite)),
        wrapped=int(np.count_nonzero(after_rest & finite & ~in_range)),
        skipped_rest=int(np.count_nonzero(~after_rest)),
    )


def elbow_trial_row(series: ElbowSeries) -> dict:
    """Agreement of the jacket with the Kinect over one trial's compared samples (deg).

    Returns
    -------
    dict
        ``samples`` (in the file), ``skipped_rest``, ``missing_666``, ``wrapped_200deg``, ``compared``;
        ``bias_deg`` (mean of IMU - Kinect), ``rms_difference_deg`` (RMS of IMU - Kinect), ``sd_difference_deg``,
        ``max_abs_difference_deg``; NaN when no sample can be compared.
    """
    difference = series.imu_deg[series.compared] - series.kinect_deg[series.compared]
    some = len(difference) > 0
    return {
        "samples": len(series.time_s),
        "skipped_rest": series.skipped_rest,
        "missing_666": series.missing,
        "wrapped_200deg": series.wrapped,
        "compared": len(difference),
        "bias_deg": float(np.mean(difference)) if some else np.nan,
        "rms_difference_deg": float(np.sqrt(np.mean(difference**2))) if some else np.nan,
        "sd_difference_deg": float(np.std(difference, ddof=1)) if len(difference) > 1 else np.nan,
        "max_abs_difference_deg": float(np.max(np.abs(difference))) if some else np.nan,
    }


def elbow_repetition_rows(series: ElbowSeries) -> list[dict]:
    """Each repetition's peak in both systems (deg), segmented as the WISE authors did
    (:func:`limbkit.tasks.wise_repetition_peaks`: 3-sample smoothing, repetitions on the Kinect angle).

    Returns
    -------
    list of dict
        ``repetition`` (1-based), ``kinect_peak_deg``, ``imu_peak_deg``, ``peak_difference_deg`` (IMU - Kinect),
        ``peak_time_s`` (time of the Kinect peak); empty when the trial has too few valid samples.
    """
    try:
        found = tasks.wise_repetition_peaks(series.time_s, series.kinect_deg, series.imu_deg, joint="elbow_flexion")
    except ValueError:
        return []
    return [
        {
            "repetition": r + 1,
            "kinect_peak_deg": float(k),
            "imu_peak_deg": float(i),
            "peak_difference_deg": float(i - k),
            "peak_time_s": float(found.time_s[found.repetitions.peak_index[r]]),
        }
        for r, (k, i) in enumerate(zip(found.kinect_peak_deg, found.imu_peak_deg, strict=True))
    ]


@dataclass(frozen=True)
class WiseElbowComparison:
    """Jacket against Kinect on every WISE elbow trial of a copy (real data, deg).

    Attributes
    ----------
    trials : pandas.DataFrame
        One row per trial: ``subject``, ``exercise`` and the columns of :func:`elbow_trial_row`, plus
        ``repetitions`` and ``mean_peak_difference_deg`` / ``max_abs_peak_difference_deg`` over them.
    repetitions : pandas.DataFrame
        One row per repetition: ``subject``, ``exercise`` and the columns of :func:`elbow_repetition_rows`.
    series : dict
        ``(subject, exercise)`` -> :class:`ElbowSeries`, for figures.
    """

    trials: pd.DataFrame
    repetitions: pd.DataFrame
    series: dict


def wise_elbow_comparison(root: Path | str, exercises=WISE_ELBOW_EXERCISES) -> WiseElbowComparison:
    """Compare the jacket's elbow flexion with the Kinect's on every elbow trial below ``root``.

    Parameters
    ----------
    root : path
        A WISE copy (:func:`limbkit.datasets.resolve` ``("wise")``).
    exercises : iterable of str
        Exercise codes to compare, a subset of :data:`WISE_ELBOW_EXERCISES`.

    Returns
    -------
    WiseElbowComparison
    """
    exercises = tuple(exercises)
    unknown = [e for e in exercises if e not in WISE_ELBOW_EXERCISES]
    if unknown:
        raise ValueError(f"exercises must be among {', '.join(WISE_ELBOW_EXERCISES)}, got {unknown}")
    trial_rows, repetition_rows, series = [], [], {}
    listed = wise_trials(root)
    for row in listed[listed["exercise"].isin(exercises)].itertuples():
        samples, _report = load_wise_trial(row.path)
        one = elbow_series(samples, row.exercise)
        key = {"subject": row.subject, "exercise": row.exercise}
        series[(row.subject, row.exercise)] = one
        repetitions = elbow_repetition_rows(one)
        differences = np.array([r["peak_difference_deg"] for r in repetitions])
        trial_rows.append(
            {
                **key,
                **elbow_trial_row(one),
                "repetitions": len(repetitions),
                "mean_peak_difference_deg": float(differences.mean()) if len(differences) else np.nan,
                "max_abs_peak_difference_deg": float(np.abs(differences).max()) if len(differences) else np.nan,
            }
        )
        repetition_rows += [{**key, **r} for r in repetitions]
    repetition_columns = ["subject", "exercise", "repetition", "kinect_peak_deg", "imu_peak_deg"]
    repetition_columns += ["peak_difference_deg", "peak_time_s"]
    return WiseElbowComparison(
        trials=pd.DataFrame(trial_rows),
        repetitions=pd.DataFrame(repetition_rows, columns=repetition_columns),
        series=series,
    )


def wise_elbow_summary(comparison: WiseElbowComparison) -> pd.DataFrame:
    """Per exercise: trials, samples compared and lost, median and worst trial RMS difference and bias, and the
    bias and spread of the per-repetition peak differences (deg).
    """
    trials = comparison.trials
    if trials.empty:
        return pd.DataFrame()
    grouped = trials.groupby("exercise", sort=False)
    summary = grouped.agg(
        trials=("subject", "size"),
        compared=("compared", "sum"),
        missing_666=("missing_666", "sum"),
        wrapped_200deg=("wrapped_200deg", "sum"),
        rms_difference_median_deg=("rms_difference_deg", "median"),
        rms_difference_max_deg=("rms_difference_deg", "max"),
        bias_median_deg=("bias_deg", "median"),
    )
    peaks = comparison.repetitions.groupby("exercise", sort=False)["peak_difference_deg"]
    summary["repetitions"] = peaks.size()
    summary["peak_difference_mean_deg"] = peaks.mean()
    summary["peak_difference_sd_deg"] = peaks.std(ddof=1)
    return summary
