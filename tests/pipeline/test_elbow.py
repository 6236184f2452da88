"""The elbow as a two-axis joint from two 6D IMUs, against the arm twin's truth (simulated data)."""

import numpy as np
import pytest

from limbkit.experiments.joint_kinematics import angle_rms_rad, axis_error_rad
from limbkit.experiments.joint_kinematics_arm import elbow_path
from limbkit.pipeline.elbow import ElbowZeroPose, elbow_from_imus
from limbkit.sim.joint_chain import simulate_arm_chain


def _axis_error_deg(estimated, truth) -> float:
    return float(np.degrees(axis_error_rad(estimated, truth)))


def _rms_deg(estimate, truth) -> float:
    return float(np.degrees(angle_rms_rad(estimate, truth)))


# seed 4: a heading window whose true minimum lay between two points of the fit's grid once took the other
# heading, and the zero pose inherited it (36 deg of flexion RMS)
@pytest.mark.parametrize("seed", [0, 1, 2, 4])
def test_axes_and_angles_match_the_twin_without_soft_tissue(seed):
    recording = simulate_arm_chain(seed, lost_sample_fraction=0.01)
    result = elbow_path(recording)
    truth = recording.joint_angles_true_rad
    assert _axis_error_deg(result.flexion_axis_upper, recording.joint_axes_sensor[0]) < 2.0
    assert _axis_error_deg(result.pronation_axis_fore, recording.pronation_axis_sensor) < 2.0  # sign included
    assert _rms_deg(result.flexion_rad, truth[:, 0]) < 1.0
    assert _rms_deg(result.pronation_rad, truth[:, 1]) < 1.0


def test_lost_rows_give_nan_and_are_counted():
    recording = simulate_arm_chain(0, lost_sample_fraction=0.02)
    result = elbow_path(recording)
    lost = recording.lost[0] | recording.lost[1]
    assert result.lost_samples == int(lost.sum()) > 0
    assert np.all(np.isnan(result.flexion_rad[lost])) and np.all(np.isnan(result.pronation_rad[lost]))
    assert np.all(np.isfinite(result.flexion_rad[~lost]))


def test_bad_windows_are_refused_by_name():
    recording = simulate_arm_chain(0)
    n = len(recording.time_s)
    with pytest.raises(ValueError, match="pronation_window"):
        elbow_from_imus(
            recording.gyr_rad_s[0],
            recording.acc_mps2[0],
            recording.gyr_rad_s[1],
            recording.acc_mps2[1],
            fs_hz=recording.fs_hz,
            zero_pose=ElbowZeroPose(0, 100),
            flexion_window=(100, 200),
            pronation_window=(n - 10, n + 10),
        )
    with pytest.raises(ValueError, match="gyr_fore"):
        elbow_from_imus(
            recording.gyr_rad_s[0],
            recording.acc_mps2[0],
            recording.gyr_rad_s[1][:, :2],
            recording.acc_mps2[1],
            fs_hz=recording.fs_hz,
            zero_pose=ElbowZeroPose(0, 100),
            flexion_window=(100, 200),
            pronation_window=(200, 300),
        )


def test_low_passed_axis_fits_hold_through_soft_tissue():
    # measured on this arm (1 deg of soft-tissue wobble per sensor): unfiltered 93 deg flexion RMS (flexion axis
    # 51 deg off), low-passed at 4 Hz 1.6 deg (axis 5.5 deg)
    recording = simulate_arm_chain(9, lost_sample_fraction=0.01, soft_tissue_deg=1.0)
    truth = recording.joint_angles_true_rad
    filtered = elbow_path(recording)
    unfiltered = elbow_path(recording, lowpass_hz=None)
    assert _axis_error_deg(filtered.flexion_axis_upper, recording.joint_axes_sensor[0]) < 8.0
    assert _rms_deg(filtered.flexion_rad, truth[:, 0]) < 3.0
    assert _rms_deg(filtered.pronation_rad, truth[:, 1]) < 3.0
    assert _rms_deg(unfiltered.flexion_rad, truth[:, 0]) > 3.0 * _rms_deg(filtered.flexion_rad, truth[:, 0])
    with pytest.raises(ValueError, match="lowpass_hz"):
        elbow_path(recording, lowpass_hz=-1.0)
