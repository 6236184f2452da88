"""The paper's orientation estimators (eq. 1-14): physical recovery of known motions, conventions, bad input.

Truth is generated here with numpy and limbkit.frames only: a sensor at rest reads ``R_GS^T [0, 0, g]`` (specific
force) and ``R_GS^T B`` with the Earth's field ``B`` (north and down in NWU); a body rate ``w`` held over one sample
turns the orientation by ``q <- q * exp(w dt / 2)``. Rotating about the sensor's own origin adds no linear
acceleration, so noise-free data are exactly consistent.
"""

import inspect
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest

from limbkit import analysis, frames
from limbkit import orientation as ori
from limbkit.orientation import reference

FS_HZ = 100.0
DIP_RAD = np.deg2rad(64.0)
FIELD_NWU_UT = 49.0 * np.array([np.cos(DIP_RAD), 0.0, -np.sin(DIP_RAD)])


def body_step(rate_rps, dt_s):
    angle = np.linalg.norm(rate_rps) * dt_s
    if angle == 0:
        return np.array([1.0, 0.0, 0.0, 0.0])
    return frames.quat_from_axis_angle(rate_rps, angle)


def rotation_sequence(q_start, segments, fs_hz=FS_HZ):
    """Noise-free gyr/acc/mag and truth for segments ``(duration_s, body_rate_rps)`` of constant rate."""
    rates = np.concatenate([np.tile(np.asarray(w, float), (int(round(d * fs_hz)), 1)) for d, w in segments])
    rates[0] = 0.0  # sample 0 is the initial orientation
    truth = [np.asarray(q_start, float)]
    for w in rates[1:]:
        truth.append(frames.quat_multiply(truth[-1], body_step(w, 1.0 / fs_hz)))
    truth = np.array(truth)
    acc = frames.rotate_to_sensor(truth, [0.0, 0.0, frames.GRAVITY_MPS2])
    mag = frames.rotate_to_sensor(truth, FIELD_NWU_UT)
    return rates, acc, mag, truth


def static_pose(q, n=200):
    return rotation_sequence(q, [(n / FS_HZ, [0.0, 0.0, 0.0])])


def error_deg(q_est, q_ref):
    return np.rad2deg(analysis.orientation_error(q_est, q_ref).total_rad)


def inclination_deg(q_est, q_ref):
    return np.rad2deg(analysis.orientation_error(q_est, q_ref).inclination_rad)


def heading_deg(q_est, q_ref):
    return np.rad2deg(analysis.orientation_error(q_est, q_ref).heading_rad)


POSES = [  # (yaw, pitch, roll) rad: generic, near +-180 deg, near and at gimbal lock, upside down
    (0.4, -0.3, 0.8),
    (3.1, 0.2, -3.0),
    (-1.0, 1.5, 0.4),
    (-1.0, np.pi / 2, 0.4),
    (2.0, -np.pi / 2, -0.7),
    (0.3, 0.1, np.pi),
]
LIMBKIT_NAMES = ["acc_mag", "gyro", "complementary", "kalman", "gyro_small_angle", "complementary_quaternion"]


# --- acceptance: known rotation sequences ------------------------------------------------------------------


@pytest.mark.parametrize("pose", POSES)
@pytest.mark.parametrize("name", LIMBKIT_NAMES)
@pytest.mark.parametrize("with_mag", [True, False])
def test_static_pose_recovered_to_1e_6_deg(name, pose, with_mag):
    gyr, acc, mag, truth = static_pose(frames.euler_zyx_to_quat(*pose))
    out = ori.ESTIMATORS[name](gyr, acc, mag if with_mag else None, fs_hz=FS_HZ)
    # Without a magnetometer the heading is not observable (yaw starts at 0): compare the inclination.
    err = error_deg(out, truth) if with_mag else inclination_deg(out, truth)
    assert err.max() < 1e-6


SEQUENCE = [
    (1.0, [0.0, 0.0, 0.0]),
    (1.5, [0.6, -0.9, 1.2]),  # a turn about a skew body axis, 140 deg
    (20.0, [0.0, 0.0, 0.0]),
    (2.0, [0.0, 1.0, 0.0]),  # 115 deg about the sensor's y axis: through pitch = +-90 deg
    (40.0, [0.0, 0.0, 0.0]),
]


@pytest.fixture(scope="module")
def sequence():
    return rotation_sequence(frames.euler_zyx_to_quat(0.4, -0.3, 0.8), SEQUENCE)


def _static_ends():
    lengths = [int(round(d * FS_HZ)) for d, _ in SEQUENCE]
    return np.cumsum(lengths)[[0, 2, 4]] - 1


@pytest.mark.parametrize("name", ["gyro", "complementary", "complementary_quaternion", "acc_mag"])
def test_exact_estimators_track_a_rotation_sequence_throughout(sequence, name):
    # Exact propagation and exact measurements: nothing to blend away, the truth is tracked at every sample.
    gyr, acc, mag, truth = sequence
    assert error_deg(ori.ESTIMATORS[name](gyr, acc, mag, fs_hz=FS_HZ), truth).max() < 1e-6


def test_kalman_recovers_each_static_pose_of_a_rotation_sequence(sequence):
    gyr, acc, mag, truth = sequence
    err = error_deg(ori.kalman_fast(gyr, acc, mag, fs_hz=FS_HZ), truth)
    # The first-order transition (eq. 9) lags during the turns (angle error ~ (|w| dt)^3 / 12 per step) ...
    assert 1e-5 < err.max() < 0.01
    # ... and the measurements remove that error again at rest.
    assert err[_static_ends()[-1]] < 1e-6


def test_gyro_integration_of_a_constant_rate_turntable():
    # 45 rpm (4.712 rad/s, the paper's turntable) about a tilted body axis for 3 revolutions.
    rate = 45 * 2 * np.pi / 60 * np.array([0.6, 0.0, 0.8])
    gyr, acc, mag, truth = rotation_sequence(frames.euler_zyx_to_quat(0.2, 0.3, -0.4), [(4.0, rate)])
    assert error_deg(ori.gyro(gyr, acc, mag, fs_hz=FS_HZ), truth).max() < 0.01
    assert error_deg(ori.gyro_fast(gyr, acc, mag, fs_hz=FS_HZ), truth).max() < 0.01


def test_small_angle_step_turns_by_atan_of_the_step_angle():
    # The polar factor of I + [w dt]x is the rotation by atan(|w| dt) about w: after n steps about a fixed
    # axis the estimate lags the truth by exactly n (|w| dt - atan(|w| dt)).
    rate = np.array([0.0, 0.0, 4.712])
    n = 400
    gyr, acc, mag, truth = rotation_sequence([1.0, 0.0, 0.0, 0.0], [(n / FS_HZ, rate)])
    out = ori.gyro(gyr, acc, mag, fs_hz=FS_HZ, method="small_angle")
    step = 4.712 / FS_HZ
    expected_lag_rad = (np.arange(n) * (step - math.atan(step)))[1:]
    np.testing.assert_allclose(np.deg2rad(error_deg(out, truth))[1:], expected_lag_rad, rtol=1e-6, atol=1e-12)
    assert error_deg(out, truth)[-1] > 0.01  # the exponential variant is the one that meets 0.01 deg


def test_gyro_rate_is_a_body_rate_multiplied_on_the_right():
    # Sensor flat with x pointing west (yaw +90 deg); a right-hand turn of 90 deg about the *sensor* x axis
    # brings the sensor's y axis (initially pointing south) up. A global-frame (left) product would turn
    # about north instead.
    q_start = frames.euler_zyx_to_quat(np.pi / 2, 0.0, 0.0)
    gyr = np.zeros((101, 3))
    gyr[1:, 0] = (np.pi / 2) * FS_HZ / 100
    out = ori.gyro(gyr, None, fs_hz=FS_HZ, q0=q_start)
    np.testing.assert_allclose(frames.rotate_to_global(out[-1], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(frames.rotate_to_global(out[-1], [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-12)


def test_gyro_without_accelerometer_starts_at_identity():
    out = ori.gyro(np.zeros((5, 3)), None, fs_hz=FS_HZ)
    np.testing.assert_allclose(out, np.tile([1.0, 0.0, 0.0, 0.0], (5, 1)))


# --- eq. (1)-(3) ---------------------------------------------------------------------------------------------


def test_acc_mag_angles_of_hand_made_poses():
    g = frames.GRAVITY_MPS2
    # Flat, facing north: all zero.
    np.testing.assert_allclose(ori.acc_mag_angles([[0, 0, g]], [FIELD_NWU_UT]), [[0, 0, 0]], atol=1e-15)
    # x axis pointing up is a pitch of -90 deg in NWU (a positive pitch turns x down).
    np.testing.assert_allclose(ori.acc_mag_angles([[g, 0, 0]])[0, 1], -np.pi / 2, atol=1e-15)
    # Rolled +30 deg about x: gravity shows on +y.
    roll = np.deg2rad(30)
    np.testing.assert_allclose(ori.acc_mag_angles([[0, g * np.sin(roll), g * np.cos(roll)]])[0, 2], roll)
    # Flat, x pointing west (yaw +90 deg, measured from north towards west): the field's horizontal part
    # appears on the sensor's -y axis.
    h, v = FIELD_NWU_UT[0], FIELD_NWU_UT[2]
    np.testing.assert_allclose(ori.acc_mag_angles([[0, 0, g]], [[0, -h, v]])[0, 0], np.pi / 2)


def test_printed_eq_1_2_differ_from_the_consistent_form_as_documented():
    g = frames.GRAVITY_MPS2
    pitch, roll = np.deg2rad(40), np.deg2rad(30)
    acc = g * np.array([[-np.sin(pitch), np.cos(pitch) * np.sin(roll), np.cos(pitch) * np.cos(roll)]])
    yaw_c, pitch_c, roll_c = ori.acc_mag_angles(acc)[0]
    pitch_p, roll_p = ori.acc_tilt_angles_as_printed(acc)[0]
    np.testing.assert_allclose([pitch_c, roll_c], [pitch, roll], atol=1e-15)
    np.testing.assert_allclose(pitch_p, -pitch, atol=1e-15)  # the printed sign of eq. (2)
    # Eq. (1) as printed is the elevation of the y axis: asin(cos(pitch) sin(roll)) = 22.5 deg, not 30.
    np.testing.assert_allclose(roll_p, np.arcsin(np.cos(pitch) * np.sin(roll)), atol=1e-15)


@pytest.mark.parametrize("pose", POSES[:3])
def test_acc_mag_angles_invert_eq_6(pose):
    _, acc, mag, truth = static_pose(frames.euler_zyx_to_quat(*pose), n=1)
    np.testing.assert_allclose(ori.acc_mag_angles(acc, mag)[0], pose, atol=1e-12)


def test_heading_is_relative_to_magnetic_north_for_any_dip():
    for dip_deg in (0.0, 30.0, 75.0):
        dip = np.deg2rad(dip_deg)
        q = frames.euler_zyx_to_quat(-2.0, 0.5, 1.0)
        mag = frames.rotate_to_sensor(q, [np.cos(dip), 0.0, -np.sin(dip)])[None]
        acc = frames.rotate_to_sensor(q, [0, 0, 1.0])[None]
        np.testing.assert_allclose(ori.acc_mag_angles(acc, mag)[0], [-2.0, 0.5, 1.0], atol=1e-12)


# --- eq. (8) -------------------------------------------------------------------------------------------------


def _noisy_motion(seed=3, n=600):
    """A random smooth motion (rate random walk) with white sensor noise, and its truth."""
    rng = np.random.default_rng(seed)
    rates = np.cumsum(rng.normal(0, 0.05, (n, 3)), axis=0)
    q_start = frames.euler_zyx_to_quat(0.5, 0.4, -0.3)
    gyr, acc, mag, truth = rotation_sequence(q_start, [(1 / FS_HZ, w) for w in rates])
    gyr = gyr + rng.normal(0, 0.01, gyr.shape)
    acc = acc + rng.normal(0, 0.1, acc.shape)
    mag = mag + rng.normal(0, 1.0, mag.shape)
    return gyr, acc, mag, truth


@pytest.mark.parametrize("estimator", [ori.complementary, ori.complementary_quaternion])
def test_alpha_zero_is_gyro_integration_and_alpha_one_is_acc_mag(estimator):
    gyr, acc, mag, _ = _noisy_motion()
    np.testing.assert_allclose(
        estimator(gyr, acc, mag, fs_hz=FS_HZ, alpha=0.0), ori.gyro(gyr, acc, mag, fs_hz=FS_HZ), atol=1e-12
    )
    full = estimator(gyr, acc, mag, fs_hz=FS_HZ, alpha=1.0)
    assert error_deg(full[1:], ori.acc_mag(gyr, acc, mag, fs_hz=FS_HZ)[1:]).max() < 1e-9


def test_complementary_default_alpha_is_the_two_second_time_constant():
    gyr, acc, mag, _ = _noisy_motion(n=200)
    alpha = 1.0 / (1.0 + 2.0 * FS_HZ)
    np.testing.assert_array_equal(
        ori.complementary(gyr, acc, mag, fs_hz=FS_HZ), ori.complementary(gyr, acc, mag, fs_hz=FS_HZ, alpha=alpha)
    )
    assert ori.complementary_alpha(2.0, FS_HZ) == alpha


FILTERS = [ori.ESTIMATORS[name] for name in ("complementary", "complementary_quaternion", "kalman")]


@pytest.mark.parametrize("estimator", FILTERS)
def test_filters_converge_from_a_wrong_start(estimator):
    gyr, acc, mag, truth = static_pose(frames.euler_zyx_to_quat(0.4, -0.3, 0.8), n=1500)
    q_wrong = frames.quat_multiply(frames.quat_from_axis_angle([1, 2, 3], np.deg2rad(20)), truth[0])
    err = error_deg(estimator(gyr, acc, mag, fs_hz=FS_HZ, q0=q_wrong), truth)
    assert err[0] == pytest.approx(20.0)
    assert err[-1] < 0.05 and np.all(np.diff(err[::100]) < 0)


@pytest.mark.parametrize("estimator", FILTERS)
def test_without_magnetometer_heading_is_kept_and_tilt_corrected(estimator):
    gyr, acc, _, truth = static_pose(frames.euler_zyx_to_quat(0.4, -0.3, 0.8), n=1500)
    heading_off = frames.quat_multiply(frames.quat_from_axis_angle([0, 0, 1], np.deg2rad(20)), truth[0])
    q_wrong = frames.quat_multiply(frames.quat_from_axis_angle([1, -1, 0], np.deg2rad(10)), heading_off)
    out = estimator(gyr, acc, None, fs_hz=FS_HZ, q0=q_wrong)
    assert inclination_deg(out[-1], truth[-1]) < 0.05
    # Unobservable without a magnetometer: the heading error is neither corrected nor made worse.
    assert heading_deg(out[-1], truth[-1]) == pytest.approx(heading_deg(out[0], truth[0]), abs=1.0)
    assert heading_deg(out[-1], truth[-1]) > 15.0


def test_euler_blend_passes_through_gimbal_lock_and_wraps_at_180_deg():
    # A noisy slow tumble about y through pitch +-90 deg, starting near roll = yaw = 180 deg.
    rng = np.random.default_rng(5)
    gyr, acc, mag, truth = rotation_sequence(frames.euler_zyx_to_quat(3.1, 0.0, -3.1), [(6.0, [0.02, 0.8, 0.0])])
    acc = acc + rng.normal(0, 0.05, acc.shape)
    mag = mag + rng.normal(0, 0.3, mag.shape)
    for estimator in (ori.complementary, ori.complementary_quaternion):
        assert error_deg(estimator(gyr, acc, mag, fs_hz=FS_HZ), truth).max() < 1.0


# --- eq. (9)-(14) --------------------------------------------------------------------------------------------


def test_kalman_measurement_covariance_is_tilt_and_heading_noise_of_a_small_rotation():
    z = frames.quat_from_axis_angle([0.3, -0.2, 0.9], 1.1)
    tilt, heading = 0.02, 0.3
    # Build it from its definition: dq = 1/2 [0, d] * z for a global error rotation d.
    columns = [0.5 * frames.quat_multiply(np.r_[0.0, e], z) for e in np.eye(3)]
    gamma = np.column_stack(columns)
    expected = gamma @ np.diag([tilt**2, tilt**2, heading**2]) @ gamma.T + 0.25 * tilt**2 * np.outer(z, z)
    np.testing.assert_allclose(reference.kalman_measurement_covariance(z, tilt, heading), expected, atol=1e-15)


def test_omega_matrix_is_the_right_product_with_the_body_rate():
    w = np.array([0.3, -1.2, 0.7])
    q = frames.quat_from_axis_angle([1, 2, 3], 0.8)
    np.testing.assert_allclose(reference.omega_matrix(w) @ q, frames.quat_multiply(q, np.r_[0.0, w]), atol=1e-15)


def test_kalman_is_indifferent_to_the_sign_of_its_initial_quaternion():
    gyr, acc, mag, truth = _noisy_motion(n=300)
    q_start = ori.initial_orientation(ori.prepare_inputs(gyr, acc, mag))
    plus = ori.kalman(gyr, acc, mag, fs_hz=FS_HZ, q0=q_start)
    minus = ori.kalman(gyr, acc, mag, fs_hz=FS_HZ, q0=-q_start)
    np.testing.assert_allclose(plus, -minus, atol=1e-12)  # sign alignment of z keeps the same rotation


def test_kalman_trusts_the_gyroscope_more_when_its_noise_is_smaller():
    gyr, acc, mag, truth = _noisy_motion(n=600)
    acc = acc + np.random.default_rng(8).normal(0, 0.5, acc.shape)  # a poor accelerometer
    errors = [
        np.sqrt(np.mean(error_deg(ori.kalman_fast(gyr, acc, mag, fs_hz=FS_HZ, gyr_noise_rps=s), truth) ** 2))
        for s in (0.003, 1.0)
    ]
    assert errors[0] < errors[1]


# --- bad input -----------------------------------------------------------------------------------------------


def test_gyroscope_gaps_are_bridged_and_reported():
    rate = np.array([0.3, -0.2, 1.0])
    gyr, acc, mag, truth = rotation_sequence(frames.euler_zyx_to_quat(0.1, 0.2, 0.3), [(2.0, rate)])
    gyr[50:60] = np.nan  # a lost packet burst; the rate is constant, so interpolation is exact
    gyr[120, 1] = np.inf
    with pytest.warns(ori.InputQualityWarning, match=r"gyr: 11 non-finite sample\(s\).*index 50"):
        out = ori.gyro(gyr, acc, mag, fs_hz=FS_HZ)
    assert error_deg(out, truth).max() < 1e-9


@pytest.mark.parametrize("bad", [np.nan, 0.0, np.inf, 1e200])
def test_unusable_accelerometer_samples_are_skipped(bad):
    gyr, acc, mag, truth = _noisy_motion(n=200)
    clean = {name: ori.REFERENCE_ESTIMATORS[name](gyr, acc, mag, fs_hz=FS_HZ) for name in LIMBKIT_NAMES}
    acc[100:105] = bad
    with pytest.warns(ori.InputQualityWarning, match="acc: 5 unusable"):
        outputs = {name: ori.REFERENCE_ESTIMATORS[name](gyr, acc, mag, fs_hz=FS_HZ) for name in LIMBKIT_NAMES}
    for name, out in outputs.items():
        if name == "acc_mag":  # no memory: NaN exactly where there is no information
            assert np.isnan(out[100:105]).all() and np.isfinite(np.delete(out, range(100, 105), axis=0)).all()
            continue
        assert np.isfinite(out).all(), name
        np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-12)
        # Five samples without correction change the end result by far less than a degree.
        assert error_deg(out[-1], clean[name][-1]) < 0.1, name


def test_a_saturated_accelerometer_sample_does_not_crash_and_is_forgotten():
    gyr, acc, mag, truth = static_pose(frames.euler_zyx_to_quat(0.4, -0.3, 0.8), n=1500)
    acc[200:210] = np.clip(acc[200:210] * 50.0, -6 * 9.81, 6 * 9.81)  # a knock clipped at the +-6 g range
    for name in ("complementary", "complementary_quaternion", "kalman"):
        out = ori.ESTIMATORS[name](gyr, acc, mag, fs_hz=FS_HZ)
        assert np.isfinite(out).all()
        err = error_deg(out, truth)
        assert err[210] > 0.1  # the knock is felt ...
        assert err[-1] < err[210] / 10  # ... and forgotten


def test_unusable_magnetometer_samples_skip_only_the_heading():
    gyr, acc, mag, truth = static_pose(frames.euler_zyx_to_quat(0.4, -0.3, 0.8), n=400)
    mag[:] = 0.0
    mag[0] = frames.rotate_to_sensor(truth[0], FIELD_NWU_UT)
    q_wrong = frames.quat_multiply(frames.quat_from_axis_angle([0, 0, 1], np.deg2rad(10)), truth[0])
    with pytest.warns(ori.InputQualityWarning, match="mag: 399 unusable"):
        out = ori.complementary(gyr, acc, mag, fs_hz=FS_HZ, q0=q_wrong)
    assert heading_deg(out[-1], truth[-1]) == pytest.approx(10.0, abs=1e-9)


def test_all_gyroscope_samples_missing_integrates_zero_rate():
    gyr = np.full((20, 3), np.nan)
    with pytest.warns(ori.InputQualityWarning):
        out = ori.gyro(gyr, None, fs_hz=FS_HZ)
    np.testing.assert_allclose(out, np.tile([1.0, 0, 0, 0], (20, 1)))


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: ori.gyro(np.zeros((10, 4)), None, fs_hz=FS_HZ), r"gyr must have shape \(N, 3\)"),
        (lambda: ori.complementary(np.zeros((10, 3)), np.zeros((9, 3)), fs_hz=FS_HZ), "acc has 9 samples"),
        (lambda: ori.kalman(np.zeros((10, 3)), np.ones((10, 3)), np.ones((10, 2)), fs_hz=FS_HZ), "mag must have"),
        (lambda: ori.kalman(np.zeros((10, 3)), np.ones((10, 3)), fs_hz=0), "fs_hz must be"),
        (lambda: ori.complementary(np.zeros((10, 3)), np.ones((10, 3)), fs_hz=FS_HZ, alpha=1.5), "alpha must"),
        (lambda: ori.kalman(np.zeros((10, 3)), np.ones((10, 3)), fs_hz=FS_HZ, gyr_noise_rps=-1), "gyr_noise_rps"),
        (lambda: ori.gyro(np.zeros((10, 3)), None, fs_hz=FS_HZ, q0=[0, 0, 0, 0]), "q0 must be"),
        (lambda: ori.gyro(np.zeros((10, 3)), None, fs_hz=FS_HZ, method="euler"), "method must be"),
        (lambda: ori.gyro(np.zeros((0, 3)), None, fs_hz=FS_HZ), "gyr is empty"),
    ],
)
def test_bad_arguments_raise_naming_the_field(call, message):
    with pytest.raises(ValueError, match=message):
        call()


# --- timing --------------------------------------------------------------------------------------------------


def test_check_sampling_accepts_a_regular_time_vector_with_small_jitter():
    t = np.arange(1000) / 50.0 + np.random.default_rng(0).uniform(-0.001, 0.001, 1000)
    check = ori.check_sampling(t, 50.0)
    assert check.ok and check.n_gaps == 0
    assert check.fs_measured_hz == pytest.approx(50.0, rel=1e-2)
    assert "OK" in check.describe()


def test_check_sampling_reports_a_wrong_rate():
    t = np.arange(500) / 30.0  # two Move controllers share 60 Hz: 30 Hz each, not 60
    check = ori.check_sampling(t, 60.0)
    assert not check.ok and not check.rate_matches
    assert "fs_hz=60 but the timestamps say 30 Hz" in check.describe()
    with pytest.raises(ValueError, match="fs_hz=60 but"):
        ori.check_sampling(t, 60.0, raise_error=True)


def test_check_sampling_reports_jitter_beyond_10_percent_and_gaps():
    t = np.arange(300) / 100.0
    t[100:] += 0.02  # two samples lost after sample 99
    t[200] += 0.0015  # 15 % jitter on one sample
    check = ori.check_sampling(t, 100.0)
    assert not check.ok and check.rate_matches
    assert check.n_gaps == 1 and check.first_irregular_index == 99 and check.n_irregular == 3
    assert check.max_jitter_fraction == pytest.approx(2.0)
    alternating_9_percent = np.arange(300) / 100.0 + 0.0009 * (np.arange(300) % 2)
    assert ori.check_sampling(alternating_9_percent, 100.0).ok


def test_check_sampling_rejects_time_going_backwards():
    t = np.arange(10) / 100.0
    t[6] = t[4]
    with pytest.raises(ValueError, match=r"time_s\[6\] = 0.04 follows time_s\[5\] = 0.05"):
        ori.check_sampling(t, 100.0)
    with pytest.raises(ValueError, match="non-finite"):
        ori.check_sampling([0.0, np.nan, 0.02], 100.0)


# --- registry ------------------------------------------------------------------------------------------------


def test_every_registered_estimator_has_the_common_signature():
    assert set(ori.PAPER_ESTIMATORS) <= set(ori.ESTIMATORS)
    assert set(ori.REFERENCE_ESTIMATORS) <= set(ori.ESTIMATORS)
    for name, estimator in ori.ESTIMATORS.items():
        parameters = inspect.signature(estimator).parameters
        names = list(parameters)
        assert names[:3] == ["gyr", "acc", "mag"], name
        assert parameters["fs_hz"].kind is inspect.Parameter.KEYWORD_ONLY, name
        extra = [p for p in list(parameters.values())[3:] if p.kind is not inspect.Parameter.VAR_KEYWORD]
        assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in extra), name
        assert all(p.default is not inspect.Parameter.empty for p in extra if p.name != "fs_hz"), name


def test_every_registered_estimator_runs_on_short_data_with_its_defaults():
    gyr, acc, mag, truth = _noisy_motion(n=120)
    for name, estimator in ori.ESTIMATORS.items():
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # clean data: no input-quality warning
            out = estimator(gyr, acc, mag, fs_hz=FS_HZ)
        assert out.shape == (120, 4), name
        np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-6, err_msg=name)
        if name not in ori.NEEDS_MAGNETOMETER:
            assert ori.ESTIMATORS[name](gyr, acc, None, fs_hz=FS_HZ).shape == (120, 4), name
        else:
            with pytest.raises(ValueError, match="needs a magnetometer"):
                estimator(gyr, acc, None, fs_hz=FS_HZ)


def test_importing_orientation_loads_no_compiler_or_peer_library():
    code = (
        "import sys, limbkit.orientation; "
        "print(','.join(m for m in ('numba', 'filterpy', 'ahrs', 'vqf', 'imufusion') if m in sys.modules))"
    )
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert loaded == ""
