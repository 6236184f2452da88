"""The pieces notebook 08 (test-retest) takes from the package: a trial's repetitions as curves for the CMC, and the
elbow angle and repetitions of a WISE trial.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from limbkit import reliability
from limbkit.experiments import arm_sessions, wise_retest


def test_repetition_cycles_of_a_periodic_signal_are_identical_and_their_cmc_is_one():
    t = np.linspace(0.0, 3.0, 301)
    angle = 45.0 - 45.0 * np.cos(2 * np.pi * t)  # three repetitions, trough to trough every 100 samples
    cycles = reliability.repetition_cycles(angle, [0, 100, 200], [100, 200, 300], 51)
    assert cycles.shape == (3, 51)
    assert cycles[0] == pytest.approx(cycles[2], abs=1e-9)
    assert cycles[0, [0, 25, 50]] == pytest.approx([0.0, 90.0, 0.0], abs=1e-9)
    assert reliability.repetition_cmc(cycles) == pytest.approx(1.0, abs=1e-9)


def test_repetition_cmc_of_fewer_than_two_repetitions_is_nan():
    cycles = reliability.repetition_cycles(np.arange(10.0), [0], [9], 11)
    assert np.isnan(reliability.repetition_cmc(cycles))


def test_repetition_cycles_need_one_end_per_start():
    with pytest.raises(ValueError):
        reliability.repetition_cycles(np.arange(10.0), [0, 5], [4], 11)


def test_elbow_series_finds_the_repetitions_of_each_system():
    time = np.arange(0.0, 40.0, 0.05)
    flexion = 60.0 - 55.0 * np.cos(2 * np.pi * time / 5.0)  # peaks of 115 deg every 5 s
    samples = pd.DataFrame({"kinect_l_elbow": flexion, "imu_l_elbow": flexion + 2.0}, index=time)
    t, kinect, reps_kinect = wise_retest.elbow_series(samples, "kinect", "l_elbow")
    _, imu, reps_imu = wise_retest.elbow_series(samples, "imu", "l_elbow")
    assert 11.5 <= t[0] < 12.5  # the start of each WISE recording is skipped, to the first sample rounding to 12 s
    assert imu - kinect == pytest.approx(np.full(len(t), 2.0), abs=1e-9)
    assert len(reps_kinect.start_index) == len(reps_imu.start_index) >= 4


RAW = Path(__file__).resolve().parents[2] / "data" / "raw"
CALIBRATION = Path(__file__).resolve().parents[2] / "data" / "calibrated" / "calibration"


@pytest.mark.skipif(not CALIBRATION.is_dir(), reason="the twin's calibration files are not there (make data)")
def test_upper_arm_trials_start_at_the_motion_onset_and_reach_the_abduction_of_the_protocol():
    trials, source = arm_sessions.upper_arm_elevation_trials(
        RAW, "bench", "abductionHealthy", (1,), CALIBRATION.parent, (0.5, 3.0)
    )
    assert sorted(trials) == [("mtx", 1), ("psmove", 1)]
    assert source.startswith("limbkit twin")
    for time_s, elevation_deg in trials.values():
        assert time_s[0] == 0.0
        assert elevation_deg[0] < 20.0  # the arm hangs at the onset
        assert elevation_deg.max() == pytest.approx(140.0, abs=10.0)  # two cycles to 140 deg of abduction
