"""Simulated joint chains: the truth they carry is physically consistent with what their sensors read."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit.sim import joint_chain, sensors
from limbkit.sim.joint_chain import simulate_arm_chain, simulate_hinge_chain

G = frames.GRAVITY_MPS2
IDEAL = {"noise": False, "bias": False, "quantize": False}


def integrate_gyro(q0, gyr_rad_s, fs_hz):
    """Orientation from body rates: 4th-order Magnus steps on a cubic spline of the rates."""
    n = len(gyr_rad_s)
    t = np.arange(n) / fs_hz
    dt = 1.0 / fs_hz
    spline = CubicSpline(t, gyr_rad_s, axis=0)
    offset = np.sqrt(3.0) / 6.0
    w1 = spline(t[:-1] + (0.5 - offset) * dt)
    w2 = spline(t[:-1] + (0.5 + offset) * dt)
    steps = Rotation.from_rotvec(0.5 * dt * (w1 + w2) + np.sqrt(3.0) / 12.0 * dt**2 * np.cross(w1, w2))
    step_q = frames.quat_from_rotation(steps)
    out = np.empty((n, 4))
    out[0] = q0
    for k in range(n - 1):
        out[k + 1] = frames.quat_multiply(out[k], step_q[k])
    return out


@pytest.fixture(scope="module")
def ideal_hinge():
    return simulate_hinge_chain(3, hinge_axis="y", **IDEAL)


@pytest.fixture(scope="module")
def ideal_arm():
    return simulate_arm_chain(3, **IDEAL)


def test_integrated_gyro_reproduces_the_true_orientation_over_60_s(ideal_hinge, ideal_arm):
    for recording in (ideal_hinge, ideal_arm):
        assert recording.time_s[-1] == pytest.approx(59.99)
        for gyr, q_true in zip(recording.gyr_rad_s, recording.q_gs_true, strict=True):
            q = integrate_gyro(q_true[0], gyr, recording.fs_hz)
            error_deg = np.degrees(frames.angle_between_quats(q, q_true))
            assert error_deg.max() < 0.05


def test_static_sensors_read_gravity_in_the_true_up_direction_and_no_rate(ideal_hinge, ideal_arm):
    for recording in (ideal_hinge, ideal_arm):
        for name, (start, stop) in recording.phases.items():
            if name != "static_start" and not name.startswith("pause_"):
                continue
            for acc, gyr, q in zip(recording.acc_mps2, recording.gyr_rad_s, recording.q_gs_true, strict=True):
                up_in_sensor = frames.rotate_to_sensor(q[start:stop], [0.0, 0.0, G])
                np.testing.assert_allclose(acc[start:stop], up_in_sensor, atol=1e-6)
                np.testing.assert_allclose(gyr[start:stop], 0.0, atol=1e-12)
        assert recording.phases["static_start"] == (0, 300)


@pytest.mark.parametrize("axis", ["x", "y", "z", (0.6, 0.0, 0.8)])
def test_segments_turn_relative_to_each_other_about_the_hinge_axis_by_the_true_angle(axis):
    recording = simulate_hinge_chain(5, hinge_axis=axis, duration_s=20.0, **IDEAL)
    q1, q2 = recording.q_g_segment_true
    relative = frames.quat_multiply(frames.quat_conjugate(q1), q2)
    angle = recording.joint_angles_true_rad[:, 0]
    expected = frames.quat_from_axis_angle(np.broadcast_to(recording.joint_axes_segment[0], (len(angle), 3)), angle)
    np.testing.assert_allclose(frames.quat_align_sign(relative, expected), expected, atol=1e-9)
    # The axis moves in G: neither always vertical nor always horizontal.
    axis_g = frames.rotate_to_global(q1, recording.joint_axes_segment[0])
    elevation_deg = np.degrees(np.arcsin(np.clip(axis_g[:, 2], -1.0, 1.0)))
    assert np.ptp(elevation_deg) > 30.0
    assert 10.0 < np.mean(np.abs(elevation_deg)) < 80.0


def test_the_arm_elbow_is_flexion_about_the_tilted_axis_then_pronation(ideal_arm):
    q1, q2 = ideal_arm.q_g_segment_true
    relative = frames.quat_multiply(frames.quat_conjugate(q1), q2)
    flexion, pronation = ideal_arm.joint_angles_true_rad.T
    n = len(flexion)
    flexion_axis, pronation_axis = ideal_arm.joint_axes_segment
    expected = frames.quat_multiply(
        frames.quat_from_axis_angle(np.broadcast_to(flexion_axis, (n, 3)), flexion),
        frames.quat_from_axis_angle(np.broadcast_to(pronation_axis, (n, 3)), pronation),
    )
    np.testing.assert_allclose(frames.quat_align_sign(relative, expected), expected, atol=1e-9)
    carrying_deg = np.degrees(np.arccos(abs(flexion_axis @ [0.0, 1.0, 0.0])))
    assert 5.0 <= carrying_deg <= 15.0
    np.testing.assert_allclose(pronation_axis, [0.0, 0.0, 1.0])


def test_sensor_frame_axes_are_one_physical_direction(ideal_hinge, ideal_arm):
    j1, j2 = ideal_hinge.joint_axes_sensor
    q_s1, q_s2 = ideal_hinge.q_gs_true
    np.testing.assert_allclose(frames.rotate_to_global(q_s1, j1), frames.rotate_to_global(q_s2, j2), atol=1e-9)
    np.testing.assert_allclose([np.linalg.norm(j1), np.linalg.norm(j2)], 1.0, atol=1e-12)
    # The 2-DoF elbow: the flexion axes agree while pronation is zero (the flexion-extension block); the pronation
    # axis in sensor 2 is the forearm's long axis in G.
    block = ideal_arm.phase_slice("flexion_extension")
    np.testing.assert_allclose(ideal_arm.joint_angles_true_rad[block, 1], 0.0, atol=1e-12)
    a1, a2 = ideal_arm.joint_axes_sensor
    q_a1, q_a2 = (q[block] for q in ideal_arm.q_gs_true)
    np.testing.assert_allclose(frames.rotate_to_global(q_a1, a1), frames.rotate_to_global(q_a2, a2), atol=1e-9)
    np.testing.assert_allclose(
        frames.rotate_to_global(ideal_arm.q_gs_true[1], ideal_arm.pronation_axis_sensor),
        frames.rotate_to_global(ideal_arm.q_g_segment_true[1], [0.0, 0.0, 1.0]),
        atol=1e-9,
    )


def test_the_joint_centre_seen_from_both_sensors_is_one_point():
    # A rigid chain: the joint centre's acceleration follows from each sensor's own readings and lever arm,
    # a_J = a_S + alpha x o + omega x (omega x o) in sensor axes, and is the same point seen from both.
    fs = 1000.0
    recording = simulate_hinge_chain(9, duration_s=10.0, fs_hz=fs, **IDEAL)

    # Away from the knots, where the angular acceleration has a kink that the finite difference would blur.
    knots = np.asarray(recording.description["knots"]["times_s"])
    smooth = np.min(np.abs(recording.time_s[:, None] - knots[None]), axis=1) > 3.0 / fs
    smooth[:5] = smooth[-5:] = False

    def joint_force_in_g(shift_m):
        out = []
        for gyr, acc, q, o in zip(
            recording.gyr_rad_s, recording.acc_mps2, recording.q_gs_true, recording.joint_center_sensor_m, strict=True
        ):
            o = o + shift_m
            alpha = np.gradient(gyr, 1.0 / fs, axis=0)
            f_joint = acc + np.cross(alpha, o) + np.cross(gyr, np.cross(gyr, o))
            out.append(frames.rotate_to_global(q, f_joint)[smooth])
        return out

    first, second = joint_force_in_g(0.0)
    assert np.abs(first - second).max() < 1e-4
    assert np.abs(first - [0.0, 0.0, G]).max() > 1.0
    first, second = joint_force_in_g(np.array([0.01, 0.0, 0.0]))
    assert np.abs(first - second).max() > 0.02  # a lever arm 1 cm off breaks it


def test_without_soft_tissue_the_mounts_are_constant(ideal_hinge, ideal_arm):
    for recording in (ideal_hinge, ideal_arm):
        for q_segment, q_sensor, mount in zip(
            recording.q_g_segment_true, recording.q_gs_true, recording.q_segment_sensor, strict=True
        ):
            relative = frames.quat_multiply(frames.quat_conjugate(q_segment), q_sensor)
            mounts = np.broadcast_to(mount, relative.shape)
            np.testing.assert_allclose(frames.quat_align_sign(relative, mounts), mounts, atol=1e-12)


def test_the_mount_is_a_nominal_axis_aligned_rotation_times_a_strap_misalignment_in_range():
    axes_seen = set()
    for seed in range(8):
        recording = simulate_hinge_chain(seed, duration_s=10.0, **IDEAL)
        drawn = recording.description["drawn"]
        for nominal, mount, angle in zip(
            drawn["nominal_mounts_wxyz"], recording.q_segment_sensor, drawn["strap_misalignment_angle_deg"], strict=True
        ):
            matrix = frames.quat_to_matrix(nominal)
            np.testing.assert_allclose(np.abs(matrix).sum(axis=0), 1.0, atol=1e-12)  # axis-aligned
            assert 5.0 <= np.degrees(frames.angle_between_quats(mount, nominal)) <= 10.0 + 1e-9
            assert 5.0 <= angle <= 10.0
        hinge_in_sensor = frames.rotate_to_sensor(drawn["nominal_mounts_wxyz"][0], recording.joint_axes_segment[0])
        axes_seen.add(int(np.argmax(np.abs(hinge_in_sensor))))
    assert axes_seen == {0, 1, 2}


def test_soft_tissue_wobble_is_consistent_in_gyro_acc_and_mag():
    fs = 1000.0
    options = {"duration_s": 12.0, "fs_hz": fs, "magnetic_disturbance": True, **IDEAL}
    rigid = simulate_hinge_chain(4, **options)
    soft = simulate_hinge_chain(4, soft_tissue_deg=2.0, **options)
    for i in range(2):
        relative = frames.quat_multiply(frames.quat_conjugate(soft.q_g_segment_true[i]), soft.q_gs_true[i])
        wobble_deg = np.degrees(frames.angle_between_quats(relative, soft.q_segment_sensor[i]))
        assert np.sqrt(np.mean(wobble_deg**2)) == pytest.approx(2.0, rel=0.01)
        assert wobble_deg[: soft.phases["static_start"][1]].max() == 0.0
        # The gyro follows the wobbling frame...
        q = integrate_gyro(soft.q_gs_true[i][0], soft.gyr_rad_s[i], fs)
        assert np.degrees(frames.angle_between_quats(q, soft.q_gs_true[i])).max() < 0.05
        # ... and the wobble turns the sensor about its origin: in G, its specific force and field are unchanged.
        for kind in ("acc_mps2", "mag_ut"):
            in_g_soft = frames.rotate_to_global(soft.q_gs_true[i], getattr(soft, kind)[i])
            in_g_rigid = frames.rotate_to_global(rigid.q_gs_true[i], getattr(rigid, kind)[i])
            np.testing.assert_allclose(in_g_soft, in_g_rigid, atol=1e-9)
        assert np.abs(soft.gyr_rad_s[i] - rigid.gyr_rad_s[i]).max() > 0.1
    # Part of the wobble lies in its 2-8 Hz band.
    relative = frames.quat_multiply(frames.quat_conjugate(soft.q_g_segment_true[0]), soft.q_gs_true[0])
    wobble = Rotation.from_quat(
        frames.quat_multiply(frames.quat_conjugate(soft.q_segment_sensor[0]), relative)[:, [1, 2, 3, 0]]
    )
    spectrum = np.abs(np.fft.rfft(wobble.as_rotvec(), axis=0)) ** 2
    frequency = np.fft.rfftfreq(len(soft.time_s), 1.0 / fs)
    band = (frequency >= 2.0) & (frequency <= 8.0)
    assert spectrum[band].sum() > 0.3 * spectrum.sum()


def test_lost_samples_are_nan_bursts_counted_independently_per_sensor():
    recording = simulate_hinge_chain(6, lost_sample_fraction=0.05)
    n = len(recording.time_s)
    for kind in ("gyr_rad_s", "acc_mps2", "mag_ut"):
        for values, lost in zip(getattr(recording, kind), recording.lost, strict=True):
            assert np.array_equal(np.isnan(values).any(axis=1), lost)
            assert np.array_equal(np.isnan(values).all(axis=1), lost)
    assert recording.lost_counts == (round(0.05 * n), round(0.05 * n))
    assert recording.description["lost_samples"] == list(recording.lost_counts)
    assert not np.array_equal(*recording.lost)
    for lost in recording.lost:
        edges = np.diff(np.r_[0, lost.astype(int), 0])
        lengths = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
        assert lengths.min() >= 1 and lengths.max() <= 20 and len(lengths) > 10
    clean = simulate_hinge_chain(6)
    for kind in ("gyr_rad_s", "acc_mps2", "mag_ut"):
        for with_loss, without, lost in zip(
            getattr(recording, kind), getattr(clean, kind), recording.lost, strict=True
        ):
            np.testing.assert_array_equal(with_loss[~lost], without[~lost])


def test_the_hinge_reaches_both_ends_of_the_range_and_stays_within_it():
    recording = simulate_hinge_chain(7, angle_range_rad=(-np.pi / 2, np.pi / 2), start_angle_rad=-0.7, **IDEAL)
    angle = recording.joint_angles_true_rad[:, 0]
    assert angle.max() == pytest.approx(np.pi / 2, abs=1e-12)
    assert angle.min() == pytest.approx(-np.pi / 2, abs=1e-12)
    assert np.all(angle[: recording.phases["static_start"][1]] == -0.7)
    np.testing.assert_allclose(recording.static_pose_angles_rad, [-0.7])
    narrow = simulate_hinge_chain(7, angle_range_rad=(0.2, 1.2), start_angle_rad=0.5, duration_s=30.0, **IDEAL)
    assert narrow.joint_angles_true_rad.max() == pytest.approx(1.2, abs=1e-12)
    assert narrow.joint_angles_true_rad.min() == pytest.approx(0.2, abs=1e-12)


def test_same_seed_gives_identical_arrays_and_other_seeds_differ():
    first, again, other = (simulate_arm_chain(s, duration_s=45.0, lost_sample_fraction=0.02) for s in (11, 11, 12))
    for kind in ("gyr_rad_s", "acc_mps2", "mag_ut", "q_gs_true", "q_g_segment_true"):
        for a, b, c in zip(getattr(first, kind), getattr(again, kind), getattr(other, kind), strict=True):
            np.testing.assert_array_equal(a, b)
            assert not np.allclose(a, c, equal_nan=True)
    np.testing.assert_array_equal(first.joint_angles_true_rad, again.joint_angles_true_rad)
    assert first.description == again.description
    assert first.synthetic and first.description["synthetic"] and first.description["seed"] == 11


def test_magnetic_disturbance_changes_only_the_magnetometer():
    quiet = simulate_hinge_chain(8)
    disturbed = simulate_hinge_chain(8, magnetic_disturbance=True)
    for kind in ("gyr_rad_s", "acc_mps2", "q_gs_true"):
        for a, b in zip(getattr(quiet, kind), getattr(disturbed, kind), strict=True):
            np.testing.assert_array_equal(a, b)
    field = disturbed.description["magnetic_field"]
    bound = field["direction_bound_deg"]
    assert 10.0 <= bound <= 60.0
    ideal_quiet = simulate_hinge_chain(8, **IDEAL)
    ideal_disturbed = simulate_hinge_chain(8, magnetic_disturbance=True, **IDEAL)
    earth = np.asarray(field["earth_nwu_uT"])
    in_g = []
    for q, quiet_mag, mag in zip(ideal_quiet.q_gs_true, ideal_quiet.mag_ut, ideal_disturbed.mag_ut, strict=True):
        np.testing.assert_allclose(
            frames.rotate_to_global(q, quiet_mag), np.broadcast_to(earth, quiet_mag.shape), atol=1e-12
        )
        b = frames.rotate_to_global(q, mag)
        cos = b @ earth / (np.linalg.norm(b, axis=1) * np.linalg.norm(earth))
        deviation_deg = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        ratio = np.linalg.norm(b, axis=1) / np.linalg.norm(earth)
        assert deviation_deg.max() <= bound + 1e-9 and deviation_deg.max() > 0.3 * bound
        assert np.all(np.abs(ratio - 1.0) <= 0.3) and np.ptp(ratio) > 0.1
        moving = slice(*disturbed.phases["moving"])
        assert np.ptp(deviation_deg[moving]) > 0.2 * bound  # the field changes as the segment moves
        in_g.append(b)
    between_deg = np.degrees(
        frames.angle_between_quats(  # the two sensors sit in different fields
            frames.quat_from_rotation(Rotation.align_vectors(in_g[0][:1], in_g[1][:1])[0]), [1.0, 0.0, 0.0, 0.0]
        )
    )
    assert between_deg > 0.5


def test_residual_errors_follow_the_error_model_at_rest():
    recording = simulate_hinge_chain(10, duration_s=60.0, static_start_s=40.0, device="psmove")
    still = recording.phase_slice("static_start")
    truth = simulate_hinge_chain(10, duration_s=60.0, static_start_s=40.0, device="psmove", **IDEAL)
    sigma = sensors.noise_sigma_per_sample("psmove", "gyr", 100.0)
    turn_on = np.asarray(recording.description["power_up"]["gyr"]["turn_on_bias"])
    for i in range(2):
        error = recording.gyr_rad_s[i][still] - truth.gyr_rad_s[i][still]
        np.testing.assert_allclose(np.std(np.diff(error, axis=0), axis=0) / np.sqrt(2.0), sigma, rtol=0.2)
        assert np.abs(error.mean(axis=0) - turn_on).max() < 2e-3  # the random walk stays small over 40 s
        step = 1.0 / sensors.PSMOVE_GYR_COUNTS_PER_RAD_S
        np.testing.assert_allclose(recording.gyr_rad_s[i] / step, np.round(recording.gyr_rad_s[i] / step), atol=1e-6)
    mtx = simulate_hinge_chain(10, duration_s=20.0, device="mtx")
    assert mtx.description["error_model"]["gyr"]["noise_density"]["value"] == pytest.approx(0.1 * np.pi / 180.0)


def test_the_arm_starts_bent_and_has_calibration_blocks(ideal_arm):
    flexion, pronation = ideal_arm.joint_angles_true_rad.T
    static = ideal_arm.phase_slice("static_start")
    assert 20.0 <= np.degrees(ideal_arm.static_pose_angles_rad[0]) <= 60.0
    np.testing.assert_allclose(flexion[static], ideal_arm.static_pose_angles_rad[0], atol=0)
    pose = ideal_arm.description["drawn"]["start_pose_rad"]
    assert 30.0 <= np.degrees(pose["elevation"]) <= 60.0
    block = ideal_arm.phase_slice("flexion_extension")
    assert np.degrees(flexion[block].min()) == pytest.approx(15.0)
    assert np.degrees(flexion[block].max()) == pytest.approx(130.0)
    turning = ideal_arm.phase_slice("pronation_supination")
    np.testing.assert_allclose(flexion[turning], np.radians(90.0), atol=1e-12)
    assert np.degrees(pronation[turning].min()) == pytest.approx(-70.0)
    assert np.degrees(pronation[turning].max()) == pytest.approx(70.0)
    assert block.stop <= turning.start < turning.stop <= ideal_arm.phase_slice("free").start
    # The upper arm moves during the blocks, so both segments rotate.
    assert np.abs(ideal_arm.gyr_rad_s[0][block]).max() > 0.2
    hinge_only = simulate_arm_chain(3, pronation=False, **IDEAL)
    assert hinge_only.joint_angles_true_rad.shape[1] == 1 and hinge_only.pronation_axis_sensor is None
    assert "pronation_supination" not in hinge_only.phases
    j1, j2 = hinge_only.joint_axes_sensor
    np.testing.assert_allclose(
        frames.rotate_to_global(hinge_only.q_gs_true[0], j1),
        frames.rotate_to_global(hinge_only.q_gs_true[1], j2),
        atol=1e-9,
    )


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"hinge_axis": (1.0, 1.0, 0.0)}, "hinge_axis"),
        ({"hinge_axis": "w"}, "hinge_axis"),
        ({"device": "wiimote"}, "device"),
        ({"start_angle_rad": 2.0}, "start_angle_rad"),
        ({"angle_range_rad": (1.0, -1.0)}, "angle_range_rad"),
        ({"lost_sample_fraction": 0.7}, "lost_sample_fraction"),
        ({"soft_tissue_deg": -1.0}, "soft_tissue_deg"),
        ({"strap_misalignment_deg": (10.0, 5.0)}, "strap_misalignment_deg"),
        ({"nominal_mounts": [[1.0, 0.0, 0.0, 0.0]]}, "nominal_mounts"),
    ],
)
def test_bad_arguments_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        simulate_hinge_chain(0, **kwargs)


def test_arm_arguments_are_checked():
    with pytest.raises(ValueError, match="duration_s"):
        simulate_arm_chain(0, duration_s=20.0)
    with pytest.raises(ValueError, match="start_pose"):
        simulate_arm_chain(0, start_pose=(0.1, 0.2, 0.3))
    with pytest.raises(ValueError, match="start_pose"):
        simulate_arm_chain(0, pronation=False, start_pose=(0.1, 0.5, 0.0, 0.6, 0.3))


def test_given_nominal_mounts_are_used():
    mounts = np.array([[1.0, 0.0, 0.0, 0.0], frames.quat_from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)])
    recording = simulate_hinge_chain(2, duration_s=10.0, nominal_mounts=mounts, strap_misalignment_deg=(0.0, 0.0))
    for expected, mount in zip(mounts, recording.q_segment_sensor, strict=True):
        assert frames.angle_between_quats(expected, mount) < 1e-12
    assert joint_chain.CHAIN_DEVICES == ("psmove", "mtx")
