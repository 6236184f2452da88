"""Failure modes of the 6D hinge path, on small simulated chains (SIMULATED data)."""

import numpy as np
import pytest

from limbkit.experiments import joint_kinematics_failures as failures


def test_the_vertical_chain_is_what_it_claims():
    chain = failures.vertical_hinge_chain(0, duration_s=20.0)
    # The axis is global up: the accelerometer (gravity only, plus noise) lies along it in both sensors.
    for acc, axis in zip(chain.acc_mps2, chain.axes_sensor, strict=True):
        along = acc @ axis / np.linalg.norm(acc, axis=1)
        assert np.all(along > 0.99)
    assert chain.angle_true_rad[: chain.static_samples] == pytest.approx(failures.VERTICAL_START_ANGLE_RAD)
    assert np.ptp(chain.angle_true_rad) > np.radians(100.0)


def test_a_vertical_axis_is_reported_unobservable():
    row = failures.vertical_axis_study([0], durations_s=(20.0,)).iloc[0]
    assert row["unobservable_fraction"] > 0.99
    assert row["heading_std_max_deg"] > 30.0


def test_a_still_chain_is_not_excited_and_warns():
    cases = failures.excitation_cases(0)
    still = cases.loc["chain still (the 3 s static start only)"]
    ordinary = cases.loc["ordinary motion (180 deg of hinge range)"]
    assert not still["excited"] and still["warned"]
    assert ordinary["excited"] and ordinary["axis_error_proximal_deg"] < 1.0


def test_a_hinge_that_barely_moves_is_not_excited_and_its_uncertainty_covers_its_error():
    # 2.3 deg of hinge range while the proximal segment swings: the axis is ill-determined (12 deg off on this
    # seed); the default declared gyro offset (a low-cost gyro's turn-on spread) makes the 1-sigma say so.
    nearly_still = failures.excitation_cases(0).loc["hinge nearly still (2.3 deg of range), proximal segment moving"]
    assert not nearly_still["excited"] and nearly_still["warned"]
    assert nearly_still["axis_error_proximal_deg"] < 3.0 * nearly_still["axis_std_proximal_deg"]
