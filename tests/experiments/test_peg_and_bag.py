"""The pieces notebooks 06, 07, 09 and 10 take from the package: the two-system arm pipeline of the peg and bag
sessions, a transfer's submovements, an animation window, the stored BROAD benchmark's headlines.
"""

from pathlib import Path

import numpy as np
import pytest

from limbkit import frames, plots, tasks
from limbkit.experiments import broad_benchmark, peg_and_bag
from limbkit.orientation import ESTIMATORS
from limbkit.recording import list_sessions, read_session

REPO = Path(__file__).resolve().parents[2]
RAW = REPO / "data" / "raw"
CALIBRATION_DIR = REPO / "data" / "calibrated" / "calibration"
SYSTEMS = {"mtx": ("mtx1", "mtx2"), "psmove": ("psmove1", "psmove2")}
NOMINAL_AXES = {
    "mtx1": ("proximal", "lateral"),
    "mtx2": ("proximal", "anterior"),
    "psmove1": ("proximal", "lateral"),
    "psmove2": ("proximal", "lateral"),
}


def test_nominal_mounting_points_the_sensor_axes_the_named_ways():
    q = peg_and_bag.nominal_mounting("proximal", "lateral")
    x, z = frames.rotate_to_global(q, np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]))
    assert x == pytest.approx([0.0, 0.0, 1.0], abs=1e-12)  # along a right arm's segment, proximally
    assert z == pytest.approx([0.0, -1.0, 0.0], abs=1e-12)  # out of its lateral side, -y


def _minimum_jerk(n: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def test_transfer_speed_peaks_counts_the_submovements():
    fs_hz = 100.0
    rest = np.zeros(100)
    one = _minimum_jerk(100)
    # One smooth 20 cm movement, a pause, then 20 cm in two overlapping 10 cm submovements (the second starts
    # when the first is 70 % done, so the speed dips between them but never to a pause).
    two = 0.1 * np.concatenate([one, np.ones(70)]) + 0.1 * np.concatenate([np.zeros(70), one])
    path = np.concatenate([rest, 0.2 * one, 0.2 + rest, 0.2 + two, 0.4 + rest])
    position = np.column_stack([path, np.zeros_like(path), np.zeros_like(path)])
    found = tasks.segment_transfers(position, fs_hz, lowpass_hz=None)
    assert len(found) == 2
    assert [tasks.transfer_speed_peaks(found, k) for k in range(2)] == [1, 2]


def test_arm_animation_between_keeps_only_the_window():
    time_s = np.arange(10.0)
    elbow = np.column_stack([np.zeros(10), np.zeros(10), -0.3 * np.ones(10)])
    wrist = elbow + np.column_stack([0.01 * time_s, np.zeros(10), -0.25 * np.ones(10)])
    window = plots.arm_animation_between(time_s, elbow, wrist, 2.0, 5.0, max_frames=2)
    by_hand = plots.arm_animation(time_s[2:6], elbow[2:6], wrist[2:6], max_frames=2)
    assert plots.animation_html(window) == plots.animation_html(by_hand)


def test_headline_rows_of_a_tuned_filter_are_out_of_fold_then_in_sample():
    means = {"all": {"total_rmse_deg": 3.0, "inclination_rmse_deg": 1.0}}
    runs = {
        "f_default": {"means": means, "per_trial": [{"trial": "01", "total_rmse_deg": 3.0}]},
        "f_tuned": {
            "means": means,
            "out_of_fold": {"means": {"all": {"total_rmse_deg": 4.0, "inclination_rmse_deg": 1.5}}},
        },
    }
    rows = broad_benchmark.headline_rows(runs, "f", "f_default", "note", tuned="f_tuned")
    assert [(m, v) for m, v, _ in rows] == [
        ("f_total_rmse", 4.0),
        ("f_in_sample_total_rmse", 3.0),
        ("f_inclination_rmse", 1.5),
        ("f_in_sample_inclination_rmse", 1.0),
    ]
    assert rows[0][2] == f"note; {broad_benchmark.OUT_OF_FOLD_NOTE}"
    assert [m for m, _, _ in broad_benchmark.headline_rows(runs, "f", "f_default", "n")] == [
        "f_total_rmse",
        "f_inclination_rmse",
    ]
    assert broad_benchmark.per_trial(runs, "f_default").to_dict() == {"01": 3.0}
    assert broad_benchmark.format_parameter(0.00123456) == "0.001235"


@pytest.mark.skipif(
    not RAW.is_dir()
    or not CALIBRATION_DIR.is_dir()
    or not any(task == "ninePeg" for _s, _ses, task, _r in list_sessions(RAW)),
    reason="needs the twin's nine-hole peg session and the PS Move calibrations (make data)",
)
def test_the_two_systems_recover_the_twins_clock_offset_and_wrist_path():
    session = read_session(RAW, "bench", "ninePeg")
    truth = session.recordings["truth"]
    devices = peg_and_bag.calibrated_devices(session.recordings, SYSTEMS, CALIBRATION_DIR)
    clocks = peg_and_bag.synchronise_systems(devices, SYSTEMS)
    mounts = truth.meta["limbkit"]["mounts"]
    true_offset = mounts["psmove1"]["clock_start_offset_s"] - mounts["mtx1"]["clock_start_offset_s"]
    assert clocks.offset_s["psmove"] == pytest.approx(true_offset, abs=0.01)  # within a sample or so at 100 Hz
    q_gs = peg_and_bag.device_orientations(devices, clocks, ESTIMATORS["complementary_quaternion"])
    paths = peg_and_bag.arm_paths(
        devices,
        q_gs,
        clocks,
        SYSTEMS,
        NOMINAL_AXES,
        upper_arm_m=None,
        forearm_m=None,
        reference_pose_margin_s=0.5,
        truth=truth,
    )
    for system in SYSTEMS:
        error = np.linalg.norm(paths.wrist[system] - paths.true_wrist[system], axis=1)
        assert np.sqrt(np.mean(error**2)) < 0.03  # a few cm over the task: the paper's order
    # The wrist hangs one arm length below the shoulder in the reference pose.
    arm = truth.meta["limbkit"]["arm"]
    assert np.linalg.norm(paths.wrist["truth"][0]) == pytest.approx(arm["upper_arm_m"] + arm["forearm_m"], rel=0.02)
