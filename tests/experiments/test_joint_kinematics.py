"""The hinge twin study's pieces against known values (simulated chains)."""

from __future__ import annotations

import numpy as np
import pytest

from limbkit.experiments.joint_kinematics import (
    angle_rms_rad,
    axis_error_rad,
    baseline_angles,
    hinge_study_summary,
    hinge_twin_study,
)
from limbkit.sim.joint_chain import simulate_hinge_chain


def test_axis_error_is_the_angle_between_the_axes_sign_included():
    assert axis_error_rad([1, 0, 0], [1, 0, 0]) == pytest.approx(0.0, abs=1e-12)
    assert np.degrees(axis_error_rad([1, 0, 0], [0, 2, 0])) == pytest.approx(90.0)
    assert np.degrees(axis_error_rad([1, 0, 0], [-1, 0, 0])) == pytest.approx(180.0)
    assert np.degrees(axis_error_rad([1, 1, 0], [1, 0, 0])) == pytest.approx(45.0)


def test_angle_rms_wraps_and_skips_lost_samples():
    truth = np.radians([179.0, -179.0, 0.0, 10.0])
    estimate = np.radians([-179.0, 179.0, np.nan, 13.0])  # 2 deg across the wrap, twice; 3 deg; one lost
    assert np.degrees(angle_rms_rad(estimate, truth)) == pytest.approx(np.sqrt((4 + 4 + 9) / 3))
    assert np.isnan(angle_rms_rad([np.nan], [0.0]))


def test_nine_d_baseline_is_good_in_a_clean_field_and_fails_in_the_disturbed_one():
    clean = simulate_hinge_chain(3, hinge_axis="y", magnetic_disturbance=False)
    disturbed = simulate_hinge_chain(3, hinge_axis="y", magnetic_disturbance=True)
    truth = clean.joint_angles_true_rad[:, 0]
    clean_rms = np.degrees(angle_rms_rad(baseline_angles(clean)["9d"], truth))
    disturbed_rms = np.degrees(angle_rms_rad(baseline_angles(disturbed)["9d"], truth))
    assert clean_rms < 2.0
    assert disturbed_rms > 3 * clean_rms


def test_study_rows_and_summary():
    study = hinge_twin_study([0], hinge_axes=("x",), magnetic_disturbance=(False,), baselines=False)
    assert list(study[["seed", "hinge_axis", "magnetic_disturbance"]].iloc[0]) == [0, "x", False]
    assert study["true_range_deg"].iloc[0] == pytest.approx(180.0, abs=1e-6)
    assert study["hinge_rms_deg"].iloc[0] < 1.0
    summary = hinge_study_summary(study)
    assert summary["chains"].iloc[0] == 1
    assert summary["hinge_rms_deg (max)"].iloc[0] == pytest.approx(study["hinge_rms_deg"].iloc[0])
