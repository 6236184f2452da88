"""The 6D hinge path against the twin's truth (simulated chains): joint axes, hinge angle, lost samples, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from limbkit import frames
from limbkit.experiments.joint_kinematics import (
    angle_rms_rad,
    axis_error_rad,
    chain_zero_pose,
    hinge_path,
    hinge_twin_study,
)
from limbkit.pipeline.joints import ZeroPose, hinge_joint_from_imus, six_d_orientation
from limbkit.sim.joint_chain import simulate_hinge_chain

AXIS_LIMIT_DEG = 2.0
HINGE_RMS_LIMIT_DEG = 1.0


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_a_hinge_about_each_axis_is_recovered_through_plus_minus_90_deg(axis):
    chain = simulate_hinge_chain(7, hinge_axis=axis, lost_sample_fraction=0.01)
    truth = chain.joint_angles_true_rad[:, 0]
    assert np.degrees(truth.min()) == pytest.approx(-90.0, abs=1e-6)
    assert np.degrees(truth.max()) == pytest.approx(90.0, abs=1e-6)
    result = hinge_path(chain)
    for estimated, true_axis in zip((result.axis_proximal, result.axis_distal), chain.joint_axes_sensor, strict=True):
        assert np.degrees(axis_error_rad(estimated, true_axis)) < AXIS_LIMIT_DEG
    lost = chain.lost[0] | chain.lost[1]
    assert result.lost_samples == int(lost.sum()) > 0
    assert np.all(np.isnan(result.angle_rad[lost]))
    assert np.all(np.isfinite(result.angle_rad[~lost]))  # no singular output anywhere, +-90 deg included
    assert np.degrees(angle_rms_rad(result.angle_rad, truth)) < HINGE_RMS_LIMIT_DEG
    near_90 = np.abs(np.abs(truth) - np.pi / 2) < np.radians(2.0)
    assert near_90.sum() > 10
    assert np.degrees(np.nanmax(np.abs(result.angle_rad[near_90] - truth[near_90]))) < 3.0


def test_the_path_never_reads_the_field():
    quiet = simulate_hinge_chain(2, hinge_axis="y", magnetic_disturbance=False)
    disturbed = simulate_hinge_chain(2, hinge_axis="y", magnetic_disturbance=True)
    assert not np.allclose(quiet.mag_ut[0], disturbed.mag_ut[0])
    np.testing.assert_array_equal(hinge_path(quiet).angle_rad, hinge_path(disturbed).angle_rad)


def test_a_non_straight_start_pose_sets_the_zero():
    chain = simulate_hinge_chain(4, hinge_axis="x", start_angle_rad=np.radians(35.0))
    zero = chain_zero_pose(chain)
    assert np.degrees(zero.angle_rad) == pytest.approx(35.0)
    result = hinge_path(chain)
    start = slice(zero.start, zero.stop)
    np.testing.assert_allclose(np.degrees(result.angle_rad[start]), 35.0, atol=0.5)
    # A wrong pose reading shifts the whole series by the same amount: the zero is the only use of the reading.
    shifted = hinge_joint_from_imus(
        chain.gyr_rad_s[0],
        chain.acc_mps2[0],
        chain.gyr_rad_s[1],
        chain.acc_mps2[1],
        fs_hz=chain.fs_hz,
        zero_pose=ZeroPose(zero.start, zero.stop, zero.angle_rad + 0.1),
        axes=(result.axis_proximal, result.axis_distal),
    )
    np.testing.assert_allclose(shifted.angle_rad - result.angle_rad, 0.1, atol=1e-9)


def test_given_axes_skip_the_estimate_and_a_flipped_distal_axis_is_resolved():
    chain = simulate_hinge_chain(5, hinge_axis="z")
    result = hinge_path(chain, axes=(chain.joint_axes_sensor[0], -chain.joint_axes_sensor[1]))
    assert result.axis_estimate is None
    assert np.degrees(axis_error_rad(result.axis_distal, chain.joint_axes_sensor[1])) < 1e-6
    assert np.degrees(angle_rms_rad(result.angle_rad, chain.joint_angles_true_rad[:, 0])) < HINGE_RMS_LIMIT_DEG


def test_six_d_orientation_marks_lost_rows_and_refuses_a_nine_d_estimator():
    chain = simulate_hinge_chain(1, hinge_axis="x", lost_sample_fraction=0.02)
    q = six_d_orientation(chain.gyr_rad_s[0], chain.acc_mps2[0], fs_hz=chain.fs_hz)
    assert np.all(np.isnan(q[chain.lost[0]]))
    np.testing.assert_allclose(np.linalg.norm(q[~chain.lost[0]], axis=1), 1.0, atol=1e-9)
    # Inclination is observed without the field: the sensor's up axis agrees with the truth's.
    up_est = frames.rotate_to_sensor(q[~chain.lost[0]], frames.UP)
    up_true = frames.rotate_to_sensor(chain.q_gs_true[0][~chain.lost[0]], frames.UP)
    tilt_error = np.degrees(np.arccos(np.clip(np.sum(up_est * up_true, axis=1), -1, 1)))
    assert np.sqrt(np.mean(tilt_error**2)) < 2.0
    with pytest.raises(ValueError, match="magnetometer"):
        six_d_orientation(chain.gyr_rad_s[0], chain.acc_mps2[0], fs_hz=chain.fs_hz, estimator="vqf_9d")
    with pytest.raises(ValueError, match="estimator"):
        six_d_orientation(chain.gyr_rad_s[0], chain.acc_mps2[0], fs_hz=chain.fs_hz, estimator="no such")


def test_bad_input_names_the_argument():
    chain = simulate_hinge_chain(1, hinge_axis="x", duration_s=20.0)
    g1, g2 = chain.gyr_rad_s
    a1, a2 = chain.acc_mps2
    with pytest.raises(ValueError, match="zero_pose"):
        hinge_joint_from_imus(g1, a1, g2, a2, fs_hz=chain.fs_hz, zero_pose=ZeroPose(0, 10**6))
    with pytest.raises(ValueError, match="gyr_distal_rad_s"):
        hinge_joint_from_imus(g1, a1, g2[:, :2], a2, fs_hz=chain.fs_hz, zero_pose=ZeroPose(0, 100))
    with pytest.raises(ValueError, match=r"axes\[0\]"):
        hinge_joint_from_imus(
            g1, a1, g2, a2, fs_hz=chain.fs_hz, zero_pose=ZeroPose(0, 100), axes=([0, 0, 0], [1, 0, 0])
        )


@pytest.mark.slow
def test_twin_acceptance_ten_seeds_every_axis_with_and_without_magnetic_disturbance():
    study = hinge_twin_study(range(10), baselines=False)
    assert len(study) == 60
    assert study["axis_error_proximal_deg"].max() < AXIS_LIMIT_DEG
    assert study["axis_error_distal_deg"].max() < AXIS_LIMIT_DEG
    assert study["hinge_rms_deg"].max() < HINGE_RMS_LIMIT_DEG
    assert study["axis_excited"].all()
