"""The elbow as a two-axis joint from two 6D IMUs, against the arm twin's truth (simulated data)."""

import warnings

import numpy as np
import pytest

from limbkit import frames
from limbkit.pipeline.elbow import ElbowZeroPose, elbow_from_imus
from limbkit.sim.joint_chain import simulate_arm_chain


def _axis_error_deg(a, b) -> float:
    return float(np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0))))


def _rms_deg(estimate, truth) -> float:
    difference = frames.wrap_angle(estimate - truth)
    return float(np.degrees(np.sqrt(np.nanmean(difference**2))))


def _run(recording, **kwargs):
    start, stop = recording.phases["static_start"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return elbow_from_imus(
            recording.gyr_rad_s[0],
            recording.acc_mps2[0],
            recording.gyr_rad_s[1],
            recording.acc_mps2[1],
            fs_hz=recording.fs_hz,
            zero_pose=ElbowZeroPose(start, stop, *recording.static_pose_angles_rad),
            flexion_window=recording.phases["flexion_extension"],
            pronation_window=recording.phases["pronation_supination"],
            axis_sign_reference=recording.joint_axes_sensor[0],
            **kwargs,
        )


# seed 4: a heading window whose true minimum lay between two points of the fit's grid once took the other
# heading, and the zero pose inherited it (36 deg of flexion RMS)
@pytest.mark.parametrize("seed", [0, 1, 2, 4])
def test_axes_and_angles_match_the_twin_without_soft_tissue(seed):
    recording = simulate_arm_chain(seed, lost_sample_fraction=0.01)
    result = _run(recording)
    truth = recording.joint_angles_true_rad
    assert _axis_error_deg(result.flexion_axis_upper, recording.joint_axes_sensor[0]) < 2.0
    assert _axis_error_deg(result.pronation_axis_fore, recording.pronation_axis_sensor) < 2.0  # sign included
    assert _rms_deg(result.flexion_rad, truth[:, 0]) < 1.0
    assert _rms_deg(result.pronation_rad, truth[:, 1]) < 1.0


def test_lost_rows_give_nan_and_are_counted():
    recording = simulate_arm_chain(0, lost_sample_fraction=0.02)
    result = _run(recording)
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
    filtered = _run(recording)
    unfiltered = _run(recording, lowpass_hz=None)
    assert _axis_error_deg(filtered.flexion_axis_upper, recording.joint_axes_sensor[0]) < 8.0
    assert _rms_deg(filtered.flexion_rad, truth[:, 0]) < 3.0
    assert _rms_deg(filtered.pronation_rad, truth[:, 1]) < 3.0
    assert _rms_deg(unfiltered.flexion_rad, truth[:, 0]) > 3.0 * _rms_deg(filtered.flexion_rad, truth[:, 0])
    with pytest.raises(ValueError, match="lowpass_hz"):
        _run(recording, lowpass_hz=-1.0)
