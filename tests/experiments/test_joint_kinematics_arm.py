"""The arm twin study: the elbow path beats the hinge path on a 2-DoF elbow; calibration in a known pose."""

import numpy as np

from limbkit.experiments.joint_kinematics_arm import arm_segment_calibration_errors, arm_study_summary, arm_twin_study
from limbkit.sim.joint_chain import simulate_arm_chain


def test_study_rows_and_the_hinge_path_comparison():
    study = arm_twin_study([0], magnetic_disturbance=(False, True))
    assert len(study) == 2
    assert np.all(study["flexion_rms_deg"] < 1.0)
    assert np.all(study["flexion_rms_hinge_path_deg"] > 5.0 * study["flexion_rms_deg"])  # pronation breaks a hinge
    assert np.all(study["lost_samples"] > 0)
    summary = arm_study_summary(study)
    assert list(summary["arms"]) == [1, 1]
    assert "flexion_rms_deg (max)" in summary.columns


def test_known_pose_alignment_recovers_the_upper_arm_mount():
    errors = arm_segment_calibration_errors(simulate_arm_chain(0))
    assert errors["known_pose_upperarm_deg"] < 2.0
    assert set(errors) >= {"functional_upperarm_deg", "functional_forearm_deg", "known_pose_forearm_deg"}
