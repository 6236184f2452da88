"""The arm-task twin: exact kinematics, task layouts, wobble physics, device clocks, labelling, determinism."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit.sim import arm, mtx_onboard, sensors
from limbkit.sim import experiments as ex

DEG = math.pi / 180.0
G = 9.80665
REPO = Path(__file__).resolve().parents[2]


def _short_plan():
    plan = arm.JointPlan(arm.hanging_posture(0.3))
    plan.hold(3.0, "rest")
    plan.move_to([0.3, 70 * DEG, -0.1, 60 * DEG, 40 * DEG], 1.5, "move")
    plan.move_to(arm.hanging_posture(0.3), 1.5, "move", overlap_s=0.3)
    plan.hold(2.0, "rest")
    return plan


SHORT = arm.ArmProtocol(
    "armTest",
    None,
    "E5",
    "simulated arm test",
    arm.two_segment_devices(),
    lambda seed: _short_plan(),
    "2015-07-01T00:00:00",
)


@pytest.fixture(scope="module")
def session():
    return arm.simulate_arm_session(SHORT, seed=2)


@pytest.fixture(scope="module")
def quiet_session():
    return arm.simulate_arm_session(SHORT, seed=2, options=sensors.SimulationOptions(noise=False, quantize=False))


def test_segment_rates_and_accelerations_are_the_derivatives_of_orientation_and_position():
    plan = _short_plan()
    h = 1e-5
    t = np.linspace(3.2, 5.5, 25)
    m0, mp, mm = (arm.arm_motion(plan, t + d) for d in (0.0, h, -h))
    for name in ("upperarm", "forearm"):
        seg0, segp, segm = (getattr(m, name) for m in (m0, mp, mm))
        # omega_b = 2 conj(q) dq/dt (vector part) by central differences.
        dq = (segp.q_gb - segm.q_gb) / (2 * h)
        omega = 2.0 * frames.quat_multiply(frames.quat_conjugate(seg0.q_gb), dq)[:, 1:]
        assert np.max(np.abs(omega - seg0.omega_b_rad_s)) < 1e-6
        alpha = (segp.omega_b_rad_s - segm.omega_b_rad_s) / (2 * h)
        assert np.max(np.abs(alpha - seg0.alpha_b_rad_s2)) < 1e-4
    acc = (mp.forearm.pos_g_m - 2 * m0.forearm.pos_g_m + mm.forearm.pos_g_m) / h**2
    assert np.max(np.abs(acc - m0.forearm.acc_g_mps2)) < 1e-3  # the elbow's acceleration


def test_truth_keeps_the_segment_lengths(session):
    truth = session.recordings["truth"]
    elbow, wrist = truth.vectors("elbow", "pos"), truth.vectors("wrist", "pos")
    assert np.allclose(np.linalg.norm(elbow, axis=1), arm.UPPER_ARM_M, atol=1e-12)
    assert np.allclose(np.linalg.norm(wrist - elbow, axis=1), arm.FOREARM_M, atol=1e-12)
    # Hanging at the start: elbow and wrist straight below the shoulder.
    assert np.allclose(wrist[0], [0, 0, -(arm.UPPER_ARM_M + arm.FOREARM_M)], atol=1e-12)
    assert truth.fs_hz == 300.0 and truth.meta["limbkit"]["arm"]["side"] == "right"


def _humerus_elevation_deg(motion):
    axis = frames.rotate_to_global(motion.q_t_upperarm, [0.0, 0.0, -1.0])
    return np.degrees(np.arccos(np.clip(-axis[:, 2], -1, 1)))


def test_abduction_reaches_140_deg_healthy_and_about_30_deg_for_the_patient():
    for run in (1, 2):
        for seed in (None, 0):
            plan = ex.protocol("abductionHealthy", run).plan(seed)
            motion = arm.arm_motion(plan, np.arange(0, plan.duration_s, 0.01))
            # The humerus reaches the highest drawn cycle peak (140 deg exactly in the nominal plan).
            highest = 140.0 if seed is None else max(c["peak_deg"] for c in plan.variation["cycles"])
            assert math.isclose(_humerus_elevation_deg(motion).max(), highest, abs_tol=1e-6)
            assert abs(highest - 140.0) <= arm.CYCLE_DRAW_TRUNCATION_SD * arm.ABDUCTION_CYCLE_VARIATION.peak_sd_deg
            # Frontal plane: the elbow never leaves the plane x = 0.
            assert np.max(np.abs(motion.elbow_t_m[:, 0])) < 1e-12
    plan = ex.protocol("abductionPatient").plan(0)
    motion = arm.arm_motion(plan, np.arange(0, plan.duration_s, 0.01))
    assert 25.0 < _humerus_elevation_deg(motion).max() < 35.0
    speed = np.linalg.norm(motion.upperarm.omega_b_rad_s, axis=1)
    local_max = np.flatnonzero((speed[1:-1] > speed[:-2]) & (speed[1:-1] > speed[2:])) + 1
    t = motion.joints.time_s[local_max]
    assert np.sum((t > 5.0) & (t < 8.5)) >= 3  # a segmented movement: several speed peaks in the first abduction


def test_elbow_extension_spans_150_deg_with_the_upper_arm_still():
    for seed in (None, 0):
        plan = ex.protocol("elbowExtension").plan(seed)
        motion = arm.arm_motion(plan, np.arange(0, plan.duration_s, 0.01))
        assert np.max(np.abs(motion.upperarm.omega_b_rad_s)) == 0.0
        forearm_axis = frames.rotate_to_global(motion.q_t_forearm, [0.0, 0.0, -1.0])
        angle = np.degrees(np.arccos(np.clip(-forearm_axis[:, 2], -1, 1)))  # from hanging
        # The highest drawn cycle peak (150 deg exactly in the nominal plan).
        highest = 150.0 if seed is None else max(c["peak_deg"] for c in plan.variation["cycles"])
        assert math.isclose(angle.max(), highest, abs_tol=1e-6)
        assert abs(highest - 150.0) <= arm.CYCLE_DRAW_TRUNCATION_SD * arm.ELBOW_CYCLE_VARIATION.peak_sd_deg
    assert {m.device for m in ex.protocol("elbowExtension").mounts} == {"mtx", "phone"}


def _phase_samples(plan, time_s, label):
    phase = next(p for p in plan.phases() if p.label == label)
    return (time_s >= phase.onset_s + 1e-9) & (time_s <= phase.onset_s + phase.duration_s - 1e-9)


def test_nine_hole_peg_layout_and_wrist_paths():
    holes = arm.peg_holes_t_m()
    within_series = np.linalg.norm(np.diff(holes.reshape(3, 3, 3), axis=1), axis=2)
    assert np.allclose(within_series, 0.03)  # paper: holes 3 cm apart in series 1-3, 4-6, 7-9
    plan = ex.protocol("ninePeg").plan(0)
    t = np.arange(0, plan.duration_s, 0.01)
    motion = arm.arm_motion(plan, t)
    for n in range(9):
        inside = _phase_samples(plan, t, f"place_peg{n + 1}")
        assert inside.sum() > 20 and np.max(np.abs(motion.wrist_t_m[inside] - holes[n])) < 1e-9
        grasp = _phase_samples(plan, t, f"grasp_peg{n + 1}")
        assert np.linalg.norm(motion.wrist_t_m[grasp][0, :2] - arm.PEG_BOWL_T_M) <= arm.PEG_BOWL_RADIUS_M + 1e-12
    # Over the board the wrist stays above the table top.
    over_board = motion.wrist_t_m[:, 0] > 0.2
    assert motion.wrist_t_m[over_board, 2].min() >= arm.TABLE_Z_M + arm.WRIST_ABOVE_TABLE_M - 1e-9


def test_bean_bags_travel_about_30_cm():
    starts, ends = arm.bag_places_t_m()
    distance = np.linalg.norm(ends - starts, axis=1)
    assert np.all((distance > 0.28) & (distance < 0.32)) and len(distance) == arm.BAG_COUNT
    plan = ex.protocol("beanBag").plan(0)
    t = np.arange(0, plan.duration_s, 0.01)
    motion = arm.arm_motion(plan, t)
    for n in range(arm.BAG_COUNT):
        release = _phase_samples(plan, t, f"release_bag{n + 1}")
        assert np.max(np.abs(motion.wrist_t_m[release] - ends[n])) < 1e-9


def test_device_samples_are_truth_samples_on_their_own_clock(quiet_session):
    truth = quiet_session.recordings["truth"]
    for tracksys in ("mtx1", "mtx2"):
        recording = quiet_session.recordings[tracksys]
        exact = arm.device_truth(truth, tracksys)
        offset = recording.meta["limbkit"]["true_parameters"]["clock"]["start_offset_s"]
        assert 0.0 <= offset < arm.CLOCK_START_OFFSET_MAX_S
        assert np.allclose(exact["time_true_s"], recording.time + offset, atol=1e-9)
        assert recording.time[0] == 0.0 and len(recording.time) == len(exact["time_s"])
        # Noise-free MTx: the on-board orientation is its filter model on its own data (close to the true one:
        # the turn-on biases and misalignments remain), the gyro the true rate + the Earth's rotation.
        q = recording.vectors(tracksys, "ori")
        expected = mtx_onboard.onboard_orientation(
            *(recording.vectors(tracksys, k) for k in ("acc", "gyr", "mag")),
            recording.fs_hz,
            sensors.onboard_filter_parameters(),
        )
        np.testing.assert_allclose(q, expected, atol=1e-12)
        assert np.degrees(np.max(frames.angle_between_quats(q, exact["q_gs"]))) < 3.0
        earth = frames.rotate_to_sensor(exact["q_gs"], truth.meta["limbkit"]["site"]["earth_rate_nwu_rad_s"])
        gain = np.asarray(recording.meta["limbkit"]["true_parameters"]["gyr"]["gain_matrix"])
        offset_total = np.asarray(recording.meta["limbkit"]["true_parameters"]["gyr"]["offset_total"])
        assert np.allclose(
            recording.vectors(tracksys, "gyr"), (exact["gyr_rad_s"] + earth) @ gain.T + offset_total, atol=1e-9
        )
    # At rest a noise-free accelerometer feels 1 g.
    acc = quiet_session.recordings["mtx1"].vectors("mtx1", "acc")[:50]
    gain = np.asarray(quiet_session.recordings["mtx1"].meta["limbkit"]["true_parameters"]["acc"]["gain_matrix"])
    bias = np.asarray(quiet_session.recordings["mtx1"].meta["limbkit"]["true_parameters"]["acc"]["offset_total"])
    assert np.allclose(np.linalg.norm((acc - bias) @ np.linalg.inv(gain).T, axis=1), G, atol=1e-9)


def test_the_move_sags_under_gravity_at_rest_as_the_spring_predicts(session):
    """At rest the wobble is the static equilibrium: K theta = -m d x f with f = g up, in housing axes."""
    truth = session.recordings["truth"]
    model = arm.WOBBLE
    for tracksys in ("psmove1", "psmove2"):
        mount = truth.meta["limbkit"]["mounts"][tracksys]
        wobble = mount["wobble"]
        q_housing = frames.quat_multiply(
            frames.quat_multiply(
                truth.vectors(mount["segment"], "ori"), np.asarray(mount["q_segment_sensor_nominal_wxyz"])
            ),
            np.asarray(mount["q_attachment_wxyz"]),
        )
        q_wobble = frames.quat_multiply(frames.quat_conjugate(q_housing), truth.vectors(tracksys, "ori"))
        angles = Rotation.from_quat(q_wobble[:, [1, 2, 3, 0]]).as_euler("XYZ")  # theta applied as Rx Ry Rz
        f_housing = frames.rotate_to_sensor(q_housing[0], [0.0, 0.0, G])
        stiffness = (
            np.asarray(wobble["inertia_about_contact_kg_m2"]) * (2 * math.pi * wobble["natural_frequency_hz"]) ** 2
        )
        expected = -model.mass_kg * np.cross(model.com_offset_m, f_housing) / stiffness
        rest = truth.time < 2.5
        assert np.max(np.abs(angles[rest] - expected)) < 1e-9
        assert 1e-4 < np.max(np.abs(expected)) < 0.15
        # Moving, the housing rocks on the tissue, by a few degrees at most.
        assert 0.0 < np.degrees(np.max(np.abs(angles - expected))) < 8.0
        assert math.isclose(
            wobble["natural_frequency_hz"],
            math.sqrt(wobble["tangential_stiffness_n_per_m"] / model.mass_kg) / (2 * math.pi),
        )
        assert 330.0 <= wobble["tangential_stiffness_n_per_m"] <= 1900.0


def test_recordings_are_labelled_synthetic_and_devices_carry_no_task_events(session):
    for tracksys, recording in session.recordings.items():
        own = recording.meta["limbkit"]
        assert own["synthetic"] is True and own["seed"] == 2 and own["arm_model_version"] == arm.ARM_MODEL_VERSION
        assert "simulated" in recording.meta["TaskDescription"]
        if tracksys == "truth":
            assert {"rest", "move"} <= set(recording.events.trial_type)
        else:
            assert len(recording.events) == 0
            mount = own["true_parameters"]["mount"]
            misalignment = frames.angle_between_quats(mount["q_attachment_wxyz"], [1, 0, 0, 0])
            assert misalignment <= arm.ATTACHMENT_MISALIGNMENT_DEG[own["device"]] * DEG + 1e-12


def test_same_seed_same_session_other_seed_other_noise(session):
    again = arm.simulate_arm_session(SHORT, seed=2)
    other = arm.simulate_arm_session(SHORT, seed=3)
    for tracksys in session.recordings:
        assert session.recordings[tracksys].samples.equals(again.recordings[tracksys].samples)
    assert not session.recordings["mtx1"].samples.equals(other.recordings["mtx1"].samples)


def test_arm_session_round_trips_through_bids_files(session, tmp_path):
    from limbkit.recording import read_session, write_session

    write_session(session, tmp_path)
    back = read_session(tmp_path, "bench", "armTest")
    for tracksys, recording in session.recordings.items():
        assert np.array_equal(back.recordings[tracksys].samples.to_numpy(), recording.samples.to_numpy())
    assert back.recordings["truth"].channels_sidecar["reference_frame"]["Levels"]["trunk"]["SpatialAxes"] == "FLU"


def test_arm_tasks_are_appended_and_leave_the_bench_protocols_unchanged(tmp_path):
    tasks = [(p.task, p.run) for p in ex.protocols()]
    arm_tasks = [(p.task, p.run) for p in arm.arm_protocols()]
    assert tasks[-len(arm_tasks) :] == arm_tasks
    assert arm_tasks == [
        ("abductionHealthy", 1),
        ("abductionHealthy", 2),
        ("abductionPatient", None),
        ("elbowExtension", None),
        ("ninePeg", None),
        ("beanBag", None),
    ]
    for p in arm.arm_protocols():
        assert all(p.truth_rate_hz() % r == 0 for r in p.device_rates_hz().values())
    manifest_path = REPO / "data" / "raw.manifest.tsv"
    if not manifest_path.exists():
        pytest.skip("data/raw.manifest.tsv is absent: cannot compare the bench protocol's files")
    from limbkit.manifest import compare_entry, read_manifest
    from limbkit.recording import write_session

    expected = {e.path: e for e in read_manifest(manifest_path)}
    write_session(ex.simulate_session(ex.protocol("rollsweep"), seed=0), tmp_path)
    written = sorted((tmp_path / "sub-bench" / "motion").glob("*"))
    assert written
    for path in written:
        key = f"sub-bench/motion/{path.name}"
        assert compare_entry(path, expected[key]) is None, key
