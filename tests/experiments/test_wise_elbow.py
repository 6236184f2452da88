"""WISE elbow flexion, jacket against Kinect: on a written trial whose difference is known, and on the real copy."""

import numpy as np
import pytest

from limbkit import datasets
from limbkit.datasets.wise import WISE_COLUMNS, WISE_HEADER
from limbkit.experiments import wise_elbow

FS_HZ = 3.6
CYCLE_S = 6.0
OFFSET_DEG = 3.0


def _write_trial(path, *, missing_at=(), wrapped_at=()):
    """A left-elbow trial: the Kinect flexes 20 -> 140 deg every 6 s after a 12 s rest, the IMU reads 3 deg more;
    666 (missing) and a wrapped 250 deg written into the IMU column at the given sample indices."""
    time_s = np.arange(0.0, 65.0, 1.0 / FS_HZ)
    kinect = 20.0 + 60.0 * (1.0 - np.cos(2.0 * np.pi * np.clip(time_s - 13.0, 0.0, None) / CYCLE_S))
    imu = kinect + OFFSET_DEG
    imu[list(missing_at)] = 666.0
    imu[list(wrapped_at)] = 250.0
    rows = np.zeros((len(time_s), len(WISE_COLUMNS)))
    rows[:, 0] = time_s
    rows[:, WISE_COLUMNS.index("kinect_left_elbow_flexion")] = kinect
    rows[:, WISE_COLUMNS.index("imu_left_elbow_flexion")] = imu
    lines = [",".join(WISE_HEADER)] + [",".join(f"{v:.4f}" for v in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return time_s


def test_a_constant_offset_is_the_bias_and_the_rms_and_every_peak_difference(tmp_path):
    path = tmp_path / "9_WISE+KINECT_testing_2020-01-01 10-00-00_lelb.txt"
    time_s = _write_trial(path, missing_at=(100, 101), wrapped_at=(150,))
    samples, _ = datasets.load_wise_trial(path)
    series = wise_elbow.elbow_series(samples, "lelb")
    row = wise_elbow.elbow_trial_row(series)
    assert row["missing_666"] == 2 and row["wrapped_200deg"] == 1
    assert row["compared"] + row["missing_666"] + row["wrapped_200deg"] + row["skipped_rest"] == len(time_s)
    assert row["bias_deg"] == pytest.approx(OFFSET_DEG, abs=1e-3)
    assert row["rms_difference_deg"] == pytest.approx(OFFSET_DEG, abs=1e-3)
    repetitions = wise_elbow.elbow_repetition_rows(series)
    full_cycles = int((time_s[-1] - 13.0) // CYCLE_S)
    assert full_cycles - 1 <= len(repetitions) <= full_cycles + 1
    kinect_peaks = np.array([r["kinect_peak_deg"] for r in repetitions])
    assert np.all((kinect_peaks > 120.0) & (kinect_peaks <= 140.0))  # 3-sample smoothing lowers the 140 deg peaks
    differences = [r["peak_difference_deg"] for r in repetitions if abs(r["peak_time_s"] - time_s[150]) > 2.0]
    assert differences and np.allclose(differences, OFFSET_DEG, atol=1e-3)


def test_a_trial_without_the_elbow_columns_or_of_another_exercise_is_refused(tmp_path):
    path = tmp_path / "9_WISE+KINECT_testing_2020-01-01 10-00-00_lelb.txt"
    _write_trial(path)
    samples, _ = datasets.load_wise_trial(path)
    with pytest.raises(ValueError, match="exercise"):
        wise_elbow.elbow_series(samples, "lbd")
    with pytest.raises(ValueError, match="no column"):
        wise_elbow.elbow_series(samples.drop(columns="imu_left_elbow_flexion"), "lelb")


def test_the_comparison_over_a_copy_finds_each_subjects_trial(tmp_path):
    for subject in ("7", "8"):
        (tmp_path / subject).mkdir()
        _write_trial(tmp_path / subject / f"{subject}_WISE+KINECT_testing_2020-01-01 10-00-00_lelb.txt")
    comparison = wise_elbow.wise_elbow_comparison(tmp_path)
    assert sorted(comparison.trials["subject"]) == ["7", "8"]
    assert comparison.trials["bias_deg"].to_numpy() == pytest.approx([OFFSET_DEG] * 2, abs=1e-3)
    summary = wise_elbow.wise_elbow_summary(comparison)
    assert summary.loc["lelb", "trials"] == 2
    assert summary.loc["lelb", "peak_difference_mean_deg"] == pytest.approx(OFFSET_DEG, abs=1e-3)


def test_the_real_copy_numbers_notebook_11_prints():
    root = datasets.pytest_skip_if_missing("wise")
    comparison = wise_elbow.wise_elbow_comparison(root)
    trials = comparison.trials
    assert len(trials) == 38 and trials["subject"].nunique() == 10
    assert int(trials["missing_666"].sum()) == 0 and int(trials["wrapped_200deg"].sum()) == 8
    assert int(trials["compared"].sum()) == 7164
    assert float(trials["rms_difference_deg"].median()) == pytest.approx(10.77, abs=0.01)
    assert float(comparison.repetitions["peak_difference_deg"].mean()) == pytest.approx(-4.296, abs=0.001)
