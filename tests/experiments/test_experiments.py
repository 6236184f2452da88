"""The pieces the notebooks take from the package: angle helpers, goniometer poses, arm sessions, file names."""

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from limbkit import analysis, frames, tasks
from limbkit.experiments import arm_sessions, goniometer, recordings


def test_wrap_deg_maps_onto_half_open_circle():
    assert analysis.wrap_deg(np.array([190.0, -180.0, 540.0, 10.0])) == pytest.approx([-170.0, -180.0, -180.0, 10.0])


def test_euler_deg_reads_a_turn_about_the_vertical_as_yaw():
    q = frames.quat_from_axis_angle([0.0, 0.0, 1.0], np.radians(30.0))
    assert analysis.euler_deg(np.atleast_2d(q))[0] == pytest.approx([30.0, 0.0, 0.0], abs=1e-9)


def test_euler_at_times_interpolates_across_the_wrap_the_short_way():
    angles = np.array([[170.0, 0.0, 0.0], [-170.0, 0.0, 0.0]])
    middle = analysis.euler_at_times([0.0, 1.0], angles, [0.5])[0]
    assert abs(analysis.wrap_deg(middle[0] - 180.0)) == pytest.approx(0.0, abs=1e-9)


def test_unit_kind_strips_the_unit_number():
    assert [goniometer.unit_kind(u) for u in ("psmove2", "mtx1", "wiimote12")] == ["psmove", "mtx", "wiimote"]


def test_pose_masks_select_each_pose_in_increasing_angle():
    events = pd.DataFrame(
        {
            "onset": [4.0, 0.0, 2.0],
            "duration": [1.0, 1.0, 1.0],
            "trial_type": ["goniometer_roll_20deg", "goniometer_roll_0deg", "rest"],
        }
    )
    recording = SimpleNamespace(events=events, time=np.arange(0.0, 6.0, 0.5))
    masks = goniometer.pose_masks(recording, "roll")
    assert list(masks) == [0, 20]
    assert recording.time[masks[0]].tolist() == [0.0, 0.5]
    assert recording.time[masks[20]].tolist() == [4.0, 4.5]


def test_static_orientation_of_a_level_unit_without_magnetometer_has_no_tilt():
    n = 50
    acc = np.tile([0.0, 0.0, frames.GRAVITY_MPS2], (n, 1))
    recording = SimpleNamespace(
        samples=pd.DataFrame(columns=["wiimote1_acc_x", "wiimote1_acc_y", "wiimote1_acc_z"]),
        vectors=lambda unit, kind: acc,
        fs_hz=100.0,
    )
    euler = analysis.euler_deg(goniometer.static_orientation(recording, "wiimote1"))
    assert euler[:, 1:] == pytest.approx(np.zeros((n, 2)), abs=1e-9)


def test_motion_path_leaves_out_run_none_and_zero():
    assert (
        recordings.motion_path("m", "bench", "sixpos", "mtx1").name == "sub-bench_task-sixpos_tracksys-mtx1_motion.tsv"
    )
    assert recordings.motion_path("m", "bench", "sixpos", "mtx1", 0).name.endswith("tracksys-mtx1_motion.tsv")
    assert recordings.motion_path("m", "bench", "t", "x", 2).name == "sub-bench_task-t_tracksys-x_run-2_motion.tsv"


def _session(q_gt, q_upper, q_fore):
    n = len(q_upper)
    ori = {"upperarm": q_upper, "forearm": q_fore}
    truth = SimpleNamespace(
        time=np.arange(n) / 100.0,
        vectors=lambda segment, kind: ori[segment],
        meta={
            "limbkit": {
                "arm": {"q_global_trunk_wxyz": list(q_gt)},
                "mounts": {"psmove1": {"segment": "upperarm"}, "mtx1": {"segment": "forearm"}},
            }
        },
    )
    return SimpleNamespace(recordings={"mtx1": None, "psmove1": None, "truth": truth})


def test_true_segment_orientations_are_relative_to_the_trunk():
    q_gt = frames.quat_from_axis_angle([0.0, 0.0, 1.0], np.radians(40.0))
    q_rel = frames.quat_from_axis_angle([1.0, 0.0, 0.0], np.radians(25.0))
    q_upper = np.tile(frames.quat_multiply(q_gt, q_rel), (3, 1))
    _, upper, fore = arm_sessions.true_segment_orientations(_session(q_gt, q_upper, np.tile(q_gt, (3, 1))))
    assert np.abs(np.sum(upper * q_rel, axis=1)) == pytest.approx(np.ones(3))
    assert np.abs(fore[:, 0]) == pytest.approx(np.ones(3))


def test_devices_on_follow_the_mounts():
    session = _session([1.0, 0.0, 0.0, 0.0], np.zeros((1, 4)), np.zeros((1, 4)))
    assert arm_sessions.devices_on(session, "upperarm") == ["psmove1"]
    assert arm_sessions.devices_on(session, "forearm") == ["mtx1"]


def test_shoulder_elevation_grows_with_abduction():
    angles = np.radians([0.0, 45.0, 90.0])
    abducted = np.array([frames.quat_from_axis_angle([1.0, 0.0, 0.0], a) for a in angles])
    elevation = arm_sessions.shoulder_elevation_deg(abducted)
    assert elevation == pytest.approx([0.0, 45.0, 90.0], abs=1e-6)


def test_wise_trial_peaks_find_the_peaks_of_a_synthetic_elbow_trial():
    time = np.arange(0.0, 60.0, 0.1)
    angle = 90.0 - 60.0 * np.cos(2 * np.pi * time / 8.0)
    samples = pd.DataFrame({"kinect_left_elbow_flexion": angle, "imu_left_elbow_flexion": angle + 2.0}, index=time)
    result = tasks.wise_trial_peaks(samples, "kinect_left_elbow_flexion", "imu_left_elbow_flexion", "elbow_flexion")
    assert len(result.repetitions) >= 4
    assert result.kinect_peak_deg == pytest.approx(150.0, abs=0.5)
    assert result.imu_peak_deg == pytest.approx(152.0, abs=0.5)
