"""The pieces notebook 04 (roll filter comparison) takes from the package: the Kalman filter's steady-state gain,
reading a parameter sweep, the lever-arm specific force and the roll trial's change in roll.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from limbkit import analysis, frames
from limbkit.experiments import roll_test
from limbkit.orientation.steady_state import steady_state_kalman_gain


def test_steady_state_gain_is_the_fixed_point_of_the_riccati_recursion():
    gyr_noise, fs_hz, tilt_std = 0.01, 100.0, 0.02
    q = (gyr_noise / fs_hz) ** 2
    r = tilt_std**2
    p = r  # any start: the recursion converges to the fixed point
    for _ in range(100_000):
        predicted = p + q
        gain = predicted / (predicted + r)
        p = (1.0 - gain) * predicted
    assert float(steady_state_kalman_gain(gyr_noise, fs_hz, tilt_std)) == pytest.approx(gain, rel=1e-9)


def test_steady_state_gain_is_about_the_square_root_of_q_over_r_when_q_is_small():
    gain = steady_state_kalman_gain(np.array([1e-6, 1e-5]), 100.0, 0.02)
    assert gain == pytest.approx([1e-6 / 100.0 / 0.02, 1e-5 / 100.0 / 0.02], rel=1e-3)


def test_range_within_gives_the_first_and_last_parameter_at_or_below_the_limit():
    parameters = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    errors = np.array([3.0, 1.0, 0.5, 1.0, 3.0])
    assert analysis.range_within(parameters, errors, 1.0) == (2.0, 4.0)
    assert analysis.range_within(parameters, errors, 0.1) is None


def test_log_crossings_are_exact_for_an_error_linear_in_the_logarithm():
    parameters = np.logspace(-3, 0, 7)
    errors = np.log10(parameters)  # crosses -1.25 once, between two sweep points
    crossings = analysis.log_crossings(parameters, errors, -1.25)
    assert crossings == pytest.approx([10**-1.25], rel=1e-12)
    assert analysis.log_crossings(parameters, errors, 5.0) == []


def test_lever_arm_force_of_a_steady_turn_is_centripetal():
    rate = 2.0  # rad/s about the rig's x axis
    n = 4
    vectors = {"gyr": np.tile([rate, 0.0, 0.0], (n, 1)), "angacc": np.zeros((n, 3))}
    identity = [1.0, 0.0, 0.0, 0.0]
    truth = SimpleNamespace(
        fs_hz=100.0,
        meta={"limbkit": {"mounts": {"psmove1": {"q_rig_sensor_wxyz": identity}}}},
        vectors=lambda name, kind: vectors[kind],
    )
    trial = SimpleNamespace(unit="psmove1", fs_hz=50.0)
    extra = roll_test.lever_arm_specific_force(truth, trial, 0.5)
    assert extra.shape == (2, 3)  # every second truth sample: the trial's rate
    assert extra == pytest.approx(np.tile([0.0, -(rate**2) * 0.5, 0.0], (2, 1)))


def test_roll_trial_scores_the_change_in_roll_from_the_rest(monkeypatch):
    fs_hz, n = 10.0, 100
    time = np.arange(n) / fs_hz
    true_roll = np.where(time < 4.0, 5.0, 35.0)  # 5 deg at rest, then a 30 deg turn
    q_true = frames.quat_from_axis_angle([1.0, 0.0, 0.0], np.radians(true_roll))
    monkeypatch.setattr(roll_test, "device_truth", lambda truth, unit: {"q_gs": q_true})
    recording = SimpleNamespace(
        fs_hz=fs_hz,
        time=time,
        vectors=lambda unit, kind: np.tile([0.0, 0.0, 9.81], (n, 1)) if kind == "acc" else np.zeros((n, 3)),
    )
    trial = roll_test.RollTrial(
        "psmove1", recording, reference_time_s=time, reference_roll_deg=true_roll - 5.0, truth=None, rest_end_s=4.0
    )
    assert trial.test.sum() == 60
    assert trial.rest_bias_rps == pytest.approx([0.0, 0.0, 0.0])
    # an estimate off by a constant has the true change in roll: no error against either reference
    q_offset = frames.quat_from_axis_angle([1.0, 0.0, 0.0], np.radians(true_roll + 20.0))
    assert trial.rms(q_offset) == pytest.approx(0.0, abs=1e-9)
    assert trial.rms(q_offset, "truth") == pytest.approx(0.0, abs=1e-9)
    # one degree too much over the test: RMS 1 deg
    q_over = frames.quat_from_axis_angle([1.0, 0.0, 0.0], np.radians(true_roll + np.where(time < 4.0, 0.0, 1.0)))
    assert trial.rms(q_over) == pytest.approx(1.0, rel=1e-9)
    assert trial.change(q_over)[-1] == pytest.approx(31.0, rel=1e-9)


def test_roll_results_name_each_estimator_and_hypothesis_once_per_device():
    fake = {
        unit: SimpleNamespace(
            device=unit.rstrip("1"), fs_hz=60.0, test=np.array([False, True]), rms=lambda q, a="": 1.0
        )
        for unit in ("mtx1", "psmove1")
    }
    estimates = {unit: {"gyro": None, "kalman": None} for unit in fake}
    hypotheses = [
        {"case": "H1 Q omitted (eq. 10 as printed)", "trial": fake["psmove1"], "kalman": 2.9},
        {"case": "H3 30 Hz", "trial": fake["psmove1"], "kalman": 0.25},
    ]
    rows = roll_test.roll_results(
        fake,
        estimates=estimates,
        estimates_rest=estimates,
        peers={unit: {"vqf_9d": None} for unit in fake},
        gyro_rest_offset={unit: None for unit in fake},
        hypotheses=hypotheses,
        reference="mtx1",
        reference_vs_truth=np.array([0.0, 3.0]),
    )
    metrics = [(row["device"], row["metric"]) for row in rows]
    assert len(metrics) == len(set(metrics)) == 2 * (2 * 3 + 1 + 1) + 1 + 1
    assert [row["metric"] for row in rows if row["paper"] == "auto"] == ["roll_error_gyro", "roll_error_kalman"] * 2
    assert rows[-2] == pytest.approx(
        {
            "metric": "roll_error_kalman_q_omitted",
            "device": "psmove",
            "value": 2.9,
            "note": rows[-2]["note"],
            "paper": None,
        }
    )
    assert rows[-1]["metric"] == "roll_error_mtx_ref_vs_truth" and rows[-1]["value"] == pytest.approx(3.0)
