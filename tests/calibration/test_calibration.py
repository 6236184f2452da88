"""limbkit.calibration on synthetic sensors built here from numpy and limbkit.frames (not limbkit.sim).

Each synthetic sensor has known true parameters: ``raw = S @ true + b + noise``, quantised to counts; the true
specific force and rate come from orientations built with limbkit.frames. Standard gravity
``frames.GRAVITY_MPS2 = 9.80665`` is the 1 g throughout this file.
"""

import math
import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from limbkit import calibration as cal
from limbkit import frames
from limbkit.calibration import CalibrationError, CalibrationWarning

G = frames.GRAVITY_MPS2
FS = 100.0
UP_FORCE = np.array([0.0, 0.0, G])  # specific force of a body at rest in NWU: +g up

# Nominal sensitivities of a typical 16-bit MEMS IMU (+-16 g, +-2000 deg/s).
ACC_COUNTS_PER_MPS2 = 2048.0 / G
GYR_COUNTS_PER_RADPS = 16.4 * 180.0 / math.pi
# White noise measured on the real imucal unit (SENSORS.md 5b): ~0.014 m/s^2 and ~0.05 deg/s per sample.
ACC_NOISE_MPS2 = 0.014
GYR_NOISE_RADPS = math.radians(0.05)

FACE_BASE = {  # rotation (axis, angle) whose sensor axis points up or down
    "x_up": ([0, 1, 0], -math.pi / 2),
    "x_down": ([0, 1, 0], math.pi / 2),
    "y_up": ([1, 0, 0], math.pi / 2),
    "y_down": ([1, 0, 0], -math.pi / 2),
    "z_up": ([1, 0, 0], 0.0),
    "z_down": ([1, 0, 0], math.pi),
}


# -- synthetic sensor and session -----------------------------------------------------------------------------


def face_quat(label, rng, tilt_deg=0.5, yaw_rad=None):
    """Orientation R_GS of a face: the base rotation, a random heading, and a small tilt of the table."""
    axis, angle = FACE_BASE[label]
    base = frames.quat_from_axis_angle(axis, angle)
    yaw = frames.quat_from_axis_angle([0, 0, 1], rng.uniform(-math.pi, math.pi) if yaw_rad is None else yaw_rad)
    direction = rng.uniform(0, 2 * math.pi)
    tilt = frames.quat_from_axis_angle(
        [math.cos(direction), math.sin(direction), 0.0], math.radians(rng.uniform(0, tilt_deg))
    )
    return frames.quat_multiply(tilt, frames.quat_multiply(yaw, base))


def body_rotation(q0, axis_body, angle_rad, duration_s):
    """A turn about a body axis with a raised-cosine rate; the samples of the rate sum to exactly the angle."""
    n = int(round(duration_s * FS))
    period = n / FS
    t = (np.arange(n) + 0.5) / FS
    rate = angle_rad / period * (1.0 - np.cos(2 * math.pi * t / period))
    phase = angle_rad / period * (t - period / (2 * math.pi) * np.sin(2 * math.pi * t / period))
    axis = np.asarray(axis_body, dtype=float) / np.linalg.norm(axis_body)
    q = frames.quat_multiply(q0, frames.quat_from_axis_angle(np.tile(axis, (n, 1)), phase))
    return q, rate[:, None] * axis


def rest(q, duration_s):
    n = int(round(duration_s * FS))
    return np.tile(q, (n, 1)), np.zeros((n, 3))


def transition(q_from, q_to, duration_s=1.5):
    relative = frames.quat_multiply(frames.quat_conjugate(q_from), q_to)
    rotvec = frames.as_rotation(relative).as_rotvec()
    angle = float(np.linalg.norm(rotvec))
    return body_rotation(q_from, rotvec / angle if angle > 0 else [1, 0, 0], angle, duration_s)


class Sensor:
    """True parameters of a synthetic IMU: raw = S @ true + b + noise, rounded to counts."""

    def __init__(self, rng, misalignment=0.0, scale_error=0.02):
        def sensing(nominal):
            skew = rng.uniform(-misalignment, misalignment, (3, 3))
            np.fill_diagonal(skew, 0.0)
            return nominal * (np.diag(1 + rng.uniform(-scale_error, scale_error, 3)) + skew)

        self.rng = rng
        self.s_acc = sensing(ACC_COUNTS_PER_MPS2)
        self.b_acc = rng.uniform(-120, 120, 3)  # counts, ~ +-0.6 m/s^2 as on the real unit
        self.s_gyr = sensing(GYR_COUNTS_PER_RADPS)
        self.b_gyr = rng.uniform(-12, 12, 3)  # counts, ~ +-0.7 deg/s

    def read(self, acc_true, gyr_true, noise=True):
        acc = acc_true @ self.s_acc.T + self.b_acc
        gyr = gyr_true @ self.s_gyr.T + self.b_gyr
        if noise:
            acc = acc + self.rng.normal(0, ACC_NOISE_MPS2 * ACC_COUNTS_PER_MPS2, acc.shape)
            gyr = gyr + self.rng.normal(0, GYR_NOISE_RADPS * GYR_COUNTS_PER_RADPS, gyr.shape)
        return np.round(gyr), np.round(acc)


def session(sensor, rng, *, faces=cal.POSES, rest_s=5.0, turns=True, tilt_deg=0.5, face_override=None):
    """A six-position + three-turn calibration session: raw (gyr, acc) counts and the true rest ranges."""
    pieces, truth = [], {}
    q_prev = None
    n = 0
    for label in faces:
        q = face_override.get(label) if face_override and label in face_override else face_quat(label, rng, tilt_deg)
        if q_prev is not None:
            pieces.append(transition(q_prev, q))
            n += len(pieces[-1][0])
        pieces.append(rest(q, rest_s))
        truth[label] = (n, n + len(pieces[-1][0]))
        n += len(pieces[-1][0])
        q_prev = q
    if turns:
        for axis_index, (turn, face) in enumerate(zip(cal.TURNS, ("x_up", "y_up", "z_up"), strict=True)):
            q = face_quat(face, rng, tilt_deg)
            pieces.append(transition(q_prev, q))
            n += len(pieces[-1][0])
            pieces.append(rest(q, 2.0))
            n += len(pieces[-1][0])
            axis = np.eye(3)[axis_index]
            pieces.append(body_rotation(q, axis, -2 * math.pi, 3.0))  # clockwise, as imucal's protocol
            truth[turn] = (n, n + len(pieces[-1][0]))
            n += len(pieces[-1][0])
            pieces.append(rest(pieces[-1][0][-1], 2.0))
            n += len(pieces[-1][0])
            q_prev = pieces[-1][0][-1]
    q = np.concatenate([p[0] for p in pieces])
    w = np.concatenate([p[1] for p in pieces])
    acc_true = frames.rotate_to_sensor(q, UP_FORCE)
    gyr, acc = sensor.read(acc_true, w)
    return gyr, acc, truth


@pytest.fixture(scope="module")
def diagonal_session():
    rng = np.random.default_rng(20)
    sensor = Sensor(rng)
    gyr, acc, truth = session(sensor, rng)
    return sensor, gyr, acc, truth


@pytest.fixture(scope="module")
def misaligned_session():
    rng = np.random.default_rng(21)
    sensor = Sensor(rng, misalignment=0.01)
    gyr, acc, truth = session(sensor, rng, tilt_deg=0.2)
    return sensor, gyr, acc, truth


# -- static detection ---------------------------------------------------------------------------------------------


def test_detection_labels_each_face_and_stays_inside_the_true_rest(diagonal_session):
    _, gyr, acc, truth = diagonal_session
    poses = cal.six_position_segments(gyr, acc, FS)
    assert list(poses) == list(cal.POSES)
    for label, segment in poses.items():
        start, stop = truth[label]
        assert start <= segment.start < segment.stop <= stop, label
        assert segment.n_samples > 0.8 * (stop - start), label  # only about half a window lost at each end
        assert segment.nearest_pose == label and segment.tilt_deg < 5.0


def test_detected_turns_contain_the_true_turns(diagonal_session):
    sensor, gyr, acc, truth = diagonal_session
    turns = cal.turn_segments(gyr, acc, FS, gyr_si_per_unit=1 / GYR_COUNTS_PER_RADPS)
    for label, segment in turns.items():
        start, stop = truth[label]
        assert segment.start <= start and stop <= segment.stop, label


def test_moving_std_of_white_noise_is_its_standard_deviation():
    rng = np.random.default_rng(3)
    x = rng.normal(0, 2.0, (20000, 3))
    moving = cal.moving_std(x, 200)
    inner = moving[np.isfinite(moving)]
    assert abs(np.median(inner) - 2.0 * math.sqrt(3)) < 0.05  # norm over three axes of sigma = 2
    assert np.isinf(moving[:50]).all() and np.isinf(moving[-50:]).all()


def test_moving_std_marks_windows_with_nan_as_not_static():
    x = np.zeros((100, 3))
    x[50, 1] = np.nan
    moving = cal.moving_std(x, 10)
    assert np.isinf(moving[46:55]).all() and moving[20] == 0.0 and moving[80] == 0.0


def test_label_names_from_imucal_bids_and_limbkit():
    assert cal.label_from_name("x_p") == "x_up" and cal.label_from_name("z_a") == "z_down"
    assert cal.label_from_name("pose_y_up") == "y_up" and cal.label_from_name("Y_DOWN") == "y_down"
    assert cal.label_from_name("x_rot") == "x_rot" and cal.label_from_name("turn_z") == "z_rot"
    assert cal.label_from_name("rotation_y") == "y_rot"
    assert cal.label_from_name("walk") is None and cal.label_from_name("x_left") is None


def test_ranges_from_events_follow_the_time_axis():
    events = pd.DataFrame(
        {"onset": [1.0, 3.0, 0.5], "duration": [1.5, 0.25, 9.0], "trial_type": ["pose_x_up", "turn_z", "rest"]}
    )
    assert cal.ranges_from_events(events, 100.0) == {"x_up": (100, 250), "z_rot": (300, 325)}
    time = np.arange(1000) / 100.0 + 0.5  # the recording starts 0.5 s after the event clock
    assert cal.ranges_from_events(events, 100.0, time=time) == {"x_up": (50, 200), "z_rot": (250, 275)}


# -- the paper's equations -----------------------------------------------------------------------------------------


def test_eq17_adc_conversion_of_a_12_bit_converter():
    # Half of the 4096 codes of a 12-bit ADC spanning 12 g is 6 g.
    assert cal.adc_to_range_units(2048, 12.0, adc_bits=12) == pytest.approx(6.0)
    np.testing.assert_allclose(cal.apply_scale_offset([1.0, 2.0], [2.0, 3.0], [0.5, -1.0]), [2.5, 5.0])


def test_eq18_19_map_the_two_poses_onto_plus_and_minus_g():
    x_max, x_min = np.array([2100.0, 1990.0, 2050.0]), np.array([-1980.0, -2110.0, -2000.0])
    scale = cal.accel_scale_factor(x_max, x_min)
    offset = cal.accel_offset(x_max, x_min, scale)
    np.testing.assert_allclose(cal.apply_scale_offset(x_max, scale, offset), G, rtol=1e-14)
    np.testing.assert_allclose(cal.apply_scale_offset(x_min, scale, offset), -G, rtol=1e-14)


def test_printed_eq19_is_not_the_offset_of_the_eq17_model():
    x_max, x_min = np.array([2100.0, 1990.0, 2050.0]), np.array([-1980.0, -2110.0, -2000.0])
    scale = cal.accel_scale_factor(x_max, x_min)
    consistent = cal.accel_offset(x_max, x_min, scale)
    printed = cal.accel_offset_as_printed(x_max, x_min)
    np.testing.assert_allclose(printed * consistent, G**2, rtol=1e-12)  # printed = g^2 / consistent
    # With the printed offset the up pose does not read +g, off by metres per second squared.
    assert np.all(np.abs(cal.apply_scale_offset(x_max, scale, printed) - G) > 1.0)
    # A sensor without offset: the consistent offset is zero, the printed one infinite.
    assert cal.accel_offset([2048.0], [-2048.0], [G / 2048.0])[0] == 0.0
    assert np.isinf(cal.accel_offset_as_printed([2048.0], [-2048.0])[0])


def test_turntable_speeds_are_the_papers_rates():
    assert cal.turntable_rate_radps(33.3) == pytest.approx(3.487, abs=5e-4)
    assert cal.turntable_rate_radps(45) == pytest.approx(4.712, abs=5e-4)


def test_six_position_accel_recovers_scale_and_offset_with_realistic_noise(diagonal_session):
    sensor, gyr, acc, _ = diagonal_session
    poses = cal.six_position_segments(gyr, acc, FS)
    result = cal.six_position_accel(poses, input_units="count")
    true_scale = 1.0 / np.diag(sensor.s_acc)  # m/s^2 per count
    true_offset = -true_scale * sensor.b_acc  # eq. 17's offset, m/s^2
    np.testing.assert_allclose(result.scale_factor, true_scale, rtol=2e-3)
    np.testing.assert_allclose(result.offset, true_offset, atol=0.02)
    assert result.residuals["face_norm_max_error_mps2"] < 0.02


def test_gyro_offset_within_three_times_its_noise_floor(diagonal_session):
    sensor, gyr, acc, _ = diagonal_session
    poses = cal.six_position_segments(gyr, acc, FS)
    offset = cal.gyro_offset(poses)
    sigma_counts = GYR_NOISE_RADPS * GYR_COUNTS_PER_RADPS
    n_total = sum(s.n_samples for s in poses.values())
    floor = sigma_counts / math.sqrt(n_total)  # white-noise limit for this much static data
    assert np.all(np.abs(offset.offset - sensor.b_gyr) < 3 * floor), (offset.offset - sensor.b_gyr) / floor
    # The reported standard error is that floor (the poses are of similar length).
    np.testing.assert_allclose(offset.standard_error, floor, rtol=0.15)


def turntable_output(sensor, rng, axis, rpm, direction, revolutions=3, wobble_radps=0.0):
    rate = direction * cal.turntable_rate_radps(rpm)
    n = int(round(revolutions * 60.0 / rpm * FS))
    t = np.arange(n) / FS
    spin = np.zeros((n, 3))
    # The sensor sits 1 deg off the spin axis; a wheel-like error repeats once per revolution.
    tilt = math.radians(1.0)
    spin[:, axis] = rate * math.cos(tilt) + wobble_radps * np.sin(rate * t)
    spin[:, (axis + 1) % 3] = rate * math.sin(tilt)
    gyr, _ = sensor.read(np.zeros((n, 3)), spin)
    return gyr


def test_eq25_turntable_gyro_scale_within_0p2_percent():
    rng = np.random.default_rng(5)
    sensor = Sensor(rng)
    runs = [
        cal.turntable_run(
            turntable_output(sensor, rng, axis, rpm, direction, wobble_radps=0.03),
            FS,
            axis=axis,
            rpm=rpm,
            direction=direction,
        )
        for axis in range(3)
        for rpm in (33.3, 45.0)
        for direction in (1, -1)
    ]
    result = cal.turntable_gyro_calibration(runs, sensor.b_gyr, input_units="count")
    np.testing.assert_allclose(result.sensitivity, np.diag(sensor.s_gyr), rtol=2e-3)
    # After calibration the 45 rpm rate is the nominal 4.712 rad/s within 0.2 % (paper E2).
    rate = result.apply(turntable_output(sensor, rng, 2, 45.0, 1))[:, 2].mean()
    assert rate == pytest.approx(cal.turntable_rate_radps(45) * math.cos(math.radians(1.0)), rel=2e-3)


def test_eq25_fitted_offset_recovers_offset_from_both_directions():
    rng = np.random.default_rng(6)
    sensor = Sensor(rng)
    runs = [
        cal.turntable_run(
            turntable_output(sensor, rng, axis, 45.0, direction), FS, axis=axis, rpm=45.0, direction=direction
        )
        for axis in range(3)
        for direction in (1, -1)
    ]
    result = cal.turntable_gyro_calibration(runs, np.zeros(3), input_units="count", fit_offset=True)
    np.testing.assert_allclose(result.bias, sensor.b_gyr, atol=0.5)  # counts; the rates are ~4400 counts


def test_turntable_check_against_the_reference_sensor():
    rng = np.random.default_rng(7)
    # Five runs of a reference on a turntable 0.03 % fast, run-to-run spread as the paper's MTx.
    good = cal.check_turntable_rate(3.4882 + rng.normal(0, 0.012, 5), 33.3)
    assert good.within_tolerance and good.n == 5 and good.sd_radps > 0
    fast = cal.check_turntable_rate(np.full(5, cal.turntable_rate_radps(45) * 1.005), 45.0)
    assert not fast.within_tolerance and fast.relative_error == pytest.approx(0.005)
    assert "rad/s" in good.format() and "NOT within" in fast.format()
    spin = np.tile([0.0, 0.3, 4.7], (100, 1))
    assert cal.mean_rate_radps(spin) == pytest.approx(math.hypot(0.3, 4.7))


# -- magnetometer -----------------------------------------------------------------------------------------------

INCLINATION_RAD = math.radians(66.5)  # north-west England, near the paper's site
FIELD_NWU = np.array([math.cos(INCLINATION_RAD), 0.0, -math.sin(INCLINATION_RAD)])  # unit field, pointing down


def random_quats(n, rng):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def magnetometer(rng, soft_coupling):
    scale = 300.0 * (1 + rng.uniform(-0.1, 0.1, 3))
    coupling = rng.uniform(-soft_coupling, soft_coupling, (3, 3))
    soft = np.diag(scale) @ (np.eye(3) + (coupling + coupling.T) / 2 - np.diag(np.diag(coupling)))
    hard = rng.uniform(-80, 80, 3)
    return soft, hard


def test_eq22_field_components():
    horizontal, vertical = cal.field_components(INCLINATION_RAD, 50.0)
    assert math.hypot(horizontal, vertical) == pytest.approx(50.0)
    assert horizontal == pytest.approx(50.0 * math.cos(INCLINATION_RAD))
    np.testing.assert_allclose(cal.normalise_field([[30.0, 40.0, 0.0]], 50.0), [[0.6, 0.8, 0.0]])


def test_paper_magnetometer_from_north_and_south_poses_recovers_the_diagonal_model():
    rng = np.random.default_rng(8)
    soft, hard = magnetometer(rng, 0.0)
    north = {0: ([0, 0, 1], 0.0), 1: ([0, 0, 1], -math.pi / 2), 2: ([0, 1, 0], math.pi / 2)}
    m_max, m_min = np.zeros(3), np.zeros(3)
    for axis, (rot_axis, angle) in north.items():
        q_north = frames.quat_from_axis_angle(rot_axis, angle)
        q_south = frames.quat_multiply(frames.quat_from_axis_angle([0, 0, 1], math.pi), q_north)
        for q, out in ((q_north, m_max), (q_south, m_min)):
            field = frames.rotate_to_sensor(q, FIELD_NWU)
            out[axis] = (soft @ field + hard)[axis]
    result = cal.magnetometer_scale_offset(m_max, m_min, INCLINATION_RAD)
    np.testing.assert_allclose(result.scale_factor, 1 / np.diag(soft), rtol=1e-9)
    np.testing.assert_allclose(result.bias, hard, atol=1e-9)
    field = frames.rotate_to_sensor(random_quats(200, rng), FIELD_NWU)
    np.testing.assert_allclose(np.linalg.norm(result.apply(field @ soft.T + hard), axis=1), 1.0, atol=1e-9)


def test_paper_magnetometer_from_down_and_up_poses_uses_the_vertical_field():
    rng = np.random.default_rng(17)
    soft, hard = magnetometer(rng, 0.0)
    readings = {
        label: soft @ frames.rotate_to_sensor(face_quat(label, rng, 0.0), FIELD_NWU) + hard for label in cal.POSES
    }
    # The field points down (positive inclination): each axis reads most when it points down.
    m_max = np.array([readings[f"{a}_down"][i] for i, a in enumerate("xyz")])
    m_min = np.array([readings[f"{a}_up"][i] for i, a in enumerate("xyz")])
    result = cal.magnetometer_scale_offset(m_max, m_min, INCLINATION_RAD, along="vertical")
    np.testing.assert_allclose(result.scale_factor, 1 / np.diag(soft), rtol=1e-9)
    np.testing.assert_allclose(result.bias, hard, atol=1e-9)


def test_ellipsoid_calibration_brings_the_field_norm_within_1_percent():
    rng = np.random.default_rng(9)
    soft, hard = magnetometer(rng, 0.08)
    field = frames.rotate_to_sensor(random_quats(600, rng), FIELD_NWU)
    raw = field @ soft.T + hard + rng.normal(0, 0.003 * 300.0, (600, 3))
    ellipsoid = cal.magnetometer_ellipsoid(raw)
    diagonal = cal.magnetometer_axis_aligned(raw)
    test_field = frames.rotate_to_sensor(random_quats(600, rng), FIELD_NWU)
    test_raw = test_field @ soft.T + hard
    norms = np.linalg.norm(ellipsoid.apply(test_raw), axis=1)
    assert np.max(np.abs(norms - 1.0)) < 0.01
    assert ellipsoid.residuals["field_norm_rms_error"] < 0.005
    # The diagonal (paper-style) model cannot follow the soft-iron coupling: its residual is reported, and larger.
    compared = cal.compare_magnetometer_models(test_raw, [diagonal, ellipsoid])
    errors = {key.split(":")[0]: value["field_norm_rms_error"] for key, value in compared.items()}
    assert errors["diagonal"] > 3 * errors["ellipsoid"]
    np.testing.assert_allclose(ellipsoid.bias, hard, atol=2.0)


# -- beyond the paper: misalignment and known-angle gyro -----------------------------------------------------------


def test_ferraris_recovers_misaligned_accelerometer_and_gyro(misaligned_session):
    sensor, gyr, acc, _ = misaligned_session
    calibration = cal.calibrate_imu(gyr, acc, FS, device_id="synthetic-1", method="misalignment", date="2026-12-01")
    acc_model, gyr_model = calibration.sensors["acc"], calibration.sensors["gyr"]
    np.testing.assert_allclose(np.linalg.inv(acc_model.matrix), sensor.s_acc, rtol=0, atol=2e-3 * ACC_COUNTS_PER_MPS2)
    np.testing.assert_allclose(acc_model.sensitivity, np.linalg.norm(sensor.s_acc, axis=1), rtol=2e-3)
    np.testing.assert_allclose(gyr_model.sensitivity, np.linalg.norm(sensor.s_gyr, axis=1), rtol=2e-3)
    assert acc_model.residuals["face_norm_max_error_mps2"] < 0.005
    for angle in gyr_model.residuals["turn_angle_deg"].values():
        assert angle == pytest.approx(360.0, abs=0.5)
    # The paper's diagonal model on the same data leaves the misalignment in the faces' cross axes.
    paper = cal.calibrate_imu(gyr, acc, FS, device_id="synthetic-1", method="paper", date="2026-12-01")
    face = cal.six_position_segments(gyr, acc, FS)["x_up"].mean_acc
    assert np.linalg.norm(paper.sensors["acc"].apply(face)[1:]) > 5 * np.linalg.norm(acc_model.apply(face)[1:])


def test_known_angle_gyro_scale_within_0p2_percent(diagonal_session):
    sensor, gyr, acc, _ = diagonal_session
    calibration = cal.calibrate_imu(gyr, acc, FS, device_id="synthetic-2", date="2026-12-01")
    np.testing.assert_allclose(calibration.sensors["gyr"].scale_factor, 1 / np.diag(sensor.s_gyr), rtol=2e-3)
    assert "per-axis" in calibration.sensors["gyr"].method


def test_least_squares_over_many_static_poses_recovers_the_norm_and_the_shape():
    rng = np.random.default_rng(10)
    sensor = Sensor(rng, misalignment=0.01)
    attitudes = random_quats(30, rng)
    true_force = frames.rotate_to_sensor(attitudes, UP_FORCE)
    means = true_force @ sensor.s_acc.T + sensor.b_acc + rng.normal(0, 0.5, (30, 3))  # pose means, counts
    result = cal.fit_accel_static_poses(means)
    assert result.residuals["pose_norm_max_error_mps2"] < 0.005
    # T @ S must be a rotation: the fit recovers the sensor up to the orientation the norm cannot see.
    product = result.matrix @ sensor.s_acc
    np.testing.assert_allclose(product @ product.T, np.eye(3), atol=3e-3)
    np.testing.assert_allclose(result.bias, sensor.b_acc, atol=3.0)  # counts (~0.015 m/s^2)


# -- property tests: calibrate(apply(inverse model)) recovers random parameters ------------------------------------

positive_scale = st.floats(0.5, 2.0)
bias_counts = st.floats(-300.0, 300.0)
small = st.floats(-0.05, 0.05)


def segment(label, mean_acc=(0.0, 0.0, 0.0), mean_gyr=(0.0, 0.0, 0.0), n=500):
    return cal.Segment(
        start=0,
        stop=n,
        label=label,
        mean_acc=np.asarray(mean_acc, float),
        mean_gyr=np.asarray(mean_gyr, float),
        std_acc=np.zeros(3),
        std_gyr=np.zeros(3),
        n_valid=n,
    )


def face_means(truth):
    out = {}
    for i, axis in enumerate("xyz"):
        out[f"{axis}_up"] = truth.invert(G * np.eye(3)[i])
        out[f"{axis}_down"] = truth.invert(-G * np.eye(3)[i])
    return out


@settings(max_examples=40, deadline=None)
@given(st.lists(positive_scale, min_size=3, max_size=3), st.lists(bias_counts, min_size=3, max_size=3))
def test_property_six_position_accel_recovers_a_random_diagonal_model(scales, biases):
    truth = cal.diagonal_sensor(
        "acc", np.array(scales) / ACC_COUNTS_PER_MPS2, biases, method="truth", input_units="count"
    )
    result = cal.six_position_accel(face_means(truth), input_units="count")
    np.testing.assert_allclose(result.matrix, truth.matrix, rtol=1e-10, atol=1e-16)
    np.testing.assert_allclose(result.bias, truth.bias, atol=1e-8)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(positive_scale, min_size=3, max_size=3),
    st.lists(small, min_size=9, max_size=9),
    st.lists(bias_counts, min_size=3, max_size=3),
)
def test_property_ferraris_accel_recovers_a_random_misaligned_model(scales, coupling, biases):
    sensing = ACC_COUNTS_PER_MPS2 * np.diag(scales) @ (np.eye(3) + np.reshape(coupling, (3, 3)))
    truth = cal.SensorCalibration("acc", "misalignment", "truth", np.linalg.inv(sensing), biases, "count", "m/s^2")
    result = cal.ferraris_accel(face_means(truth), input_units="count")
    np.testing.assert_allclose(result.matrix, truth.matrix, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(result.bias, truth.bias, atol=1e-7)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(positive_scale, min_size=3, max_size=3),
    st.lists(small, min_size=9, max_size=9),
    st.lists(st.floats(-20.0, 20.0), min_size=3, max_size=3),
    st.sampled_from([-1, 1]),
)
def test_property_turn_calibrations_recover_random_gyro_models(scales, coupling, biases, direction):
    sensing = GYR_COUNTS_PER_RADPS * np.diag(scales) @ (np.eye(3) + np.reshape(coupling, (3, 3)))
    truth = cal.SensorCalibration("gyr", "misalignment", "truth", np.linalg.inv(sensing), biases, "count", "rad/s")
    n = 300  # a 3 s turn at 100 Hz: the mean true rate is the angle over the duration
    turns = {
        turn: segment(turn, mean_gyr=truth.invert(direction * 2 * math.pi * np.eye(3)[i] * FS / n), n=n)
        for i, turn in enumerate(cal.TURNS)
    }
    full = cal.ferraris_gyro(turns, FS, truth.bias, input_units="count")
    np.testing.assert_allclose(full.matrix, truth.matrix, rtol=1e-9, atol=1e-13)
    with pytest.raises(CalibrationError, match="the other way"):
        cal.ferraris_gyro(turns, FS, truth.bias, turn_sign=-direction)
    diagonal_truth = cal.diagonal_sensor("gyr", 1 / np.diag(sensing), biases, method="truth", input_units="count")
    turns = {
        turn: segment(turn, mean_gyr=diagonal_truth.invert(direction * 2 * math.pi * np.eye(3)[i] * FS / n), n=n)
        for i, turn in enumerate(cal.TURNS)
    }
    per_axis = cal.known_angle_gyro_scale(turns, FS, biases, turn_sign=direction, input_units="count")
    np.testing.assert_allclose(per_axis.matrix, diagonal_truth.matrix, rtol=1e-9, atol=1e-15)


@settings(max_examples=30, deadline=None)
@given(
    st.lists(positive_scale, min_size=3, max_size=3),
    st.lists(st.floats(-0.2, 0.2), min_size=3, max_size=3),
    st.lists(bias_counts, min_size=3, max_size=3),
)
def test_property_ellipsoid_fit_recovers_random_hard_and_soft_iron(scales, shear, biases):
    # A symmetric positive definite soft-iron map is recovered exactly (the symmetric square root is unique).
    soft = np.diag(scales) + np.array([[0, shear[0], shear[1]], [shear[0], 0, shear[2]], [shear[1], shear[2], 0]])
    soft = (soft + soft.T) / 2
    if np.linalg.eigvalsh(soft).min() < 0.3 or np.linalg.cond(soft) > 1.8:
        return  # outside the Li-Griffiths ellipsoid guarantee (shortest axis >= half the longest) with margin
    truth = cal.SensorCalibration("mag", "ellipsoid", "truth", np.linalg.inv(300.0 * soft), biases, "count", "a.u.")
    k = np.arange(300) + 0.5  # Fibonacci sphere: points spread evenly over all orientations
    polar, azimuth = np.arccos(1 - 2 * k / 300), math.pi * (1 + 5**0.5) * k
    sphere = np.column_stack([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), np.cos(polar)])
    result = cal.magnetometer_ellipsoid(truth.invert(sphere), input_units="count")
    np.testing.assert_allclose(result.matrix, truth.matrix, rtol=1e-7, atol=1e-11)
    np.testing.assert_allclose(result.bias, truth.bias, atol=1e-6)


@settings(max_examples=30, deadline=None)
@given(st.lists(positive_scale, min_size=3, max_size=3), st.lists(st.floats(-20.0, 20.0), min_size=3, max_size=3))
def test_property_turntable_recovers_random_sensitivity(scales, biases):
    sensitivity = GYR_COUNTS_PER_RADPS * np.array(scales)
    runs = []
    for axis in range(3):
        rate = cal.turntable_rate_radps(45.0)
        output = np.tile(np.asarray(biases, dtype=float), (400, 1))
        output[:, axis] += sensitivity[axis] * rate
        output[:, axis] += np.where(np.arange(400) % 2 == 0, 1.0, -1.0)  # zero-mean noise for the precision check
        runs.append(cal.turntable_run(output, FS, axis=axis, rpm=45.0, precision=1e-3))
    result = cal.turntable_gyro_calibration(runs, biases, input_units="count")
    np.testing.assert_allclose(result.sensitivity, sensitivity, rtol=1e-12)


@settings(max_examples=20, deadline=None)
@given(
    st.lists(positive_scale, min_size=3, max_size=3),
    st.lists(small, min_size=3, max_size=3),
    st.lists(bias_counts, min_size=3, max_size=3),
    st.integers(0, 2**31),
)
def test_property_static_pose_fit_recovers_a_random_lower_triangular_model(scales, coupling, biases, seed):
    matrix = np.diag(scales) / ACC_COUNTS_PER_MPS2
    matrix[1, 0], matrix[2, 0], matrix[2, 1] = np.array(coupling) / ACC_COUNTS_PER_MPS2
    truth = cal.SensorCalibration("acc", "misalignment", "truth", matrix, biases, "count", "m/s^2")
    attitudes = random_quats(24, np.random.default_rng(seed))
    means = truth.invert(frames.rotate_to_sensor(attitudes, UP_FORCE))
    result = cal.fit_accel_static_poses(means)
    np.testing.assert_allclose(result.matrix, truth.matrix, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(result.bias, truth.bias, atol=1e-4)


# -- bad input: each case with its message ----------------------------------------------------------------------


def test_missing_pose_is_named():
    rng = np.random.default_rng(11)
    sensor = Sensor(rng)
    faces = [f for f in cal.POSES if f != "y_down"]
    gyr, acc, _ = session(sensor, rng, faces=faces, turns=False)
    with pytest.raises(CalibrationError, match="pose y_down is missing: no static segment has y down"):
        cal.six_position_segments(gyr, acc, FS)


def test_ambiguous_pose_is_named_with_the_segment_that_came_closest():
    rng = np.random.default_rng(12)
    sensor = Sensor(rng)
    tilted = frames.quat_multiply(
        frames.quat_from_axis_angle([1, 0, 0], math.radians(30)), face_quat("z_down", rng, 0.0)
    )
    gyr, acc, truth = session(sensor, rng, turns=False, face_override={"z_down": tilted})
    with pytest.raises(
        CalibrationError,
        match=r"pose z_down is ambiguous: the closest static segment\(s\) "
        r"samples \d+-\d+ \((2[5-9]|3[0-5]) deg from z_down\)",
    ):
        # (about 30 deg: the raw tilt includes the uncalibrated sensor's own few degrees)
        cal.six_position_segments(gyr, acc, FS)


def test_too_few_static_phases():
    rng = np.random.default_rng(13)
    t = np.arange(2000) / FS
    gyr = np.column_stack([np.sin(t), np.cos(2 * t), np.sin(3 * t)]) + rng.normal(0, 0.01, (2000, 3))
    acc = np.column_stack([np.cos(t), np.sin(t), np.zeros_like(t)]) * G
    acc[:300] = [0, 0, G]
    gyr[:300] = rng.normal(0, 0.001, (300, 3))
    with pytest.raises(CalibrationError, match=r"Found 1 static segment\(s\) with faces z_up"):
        cal.six_position_segments(gyr, acc, FS)


def test_explicit_range_showing_another_face_is_refused(diagonal_session):
    _, gyr, acc, truth = diagonal_session
    ranges = dict(truth)
    ranges["x_up"], ranges["x_down"] = truth["x_down"], truth["x_up"]
    with pytest.raises(CalibrationError, match=r"pose x_up \(samples \d+-\d+\): the data show x_down"):
        cal.six_position_segments(gyr, acc, FS, ranges=ranges)


def test_explicit_ranges_missing_a_pose(diagonal_session):
    _, gyr, acc, truth = diagonal_session
    ranges = {k: v for k, v in truth.items() if k != "z_up"}
    with pytest.raises(CalibrationError, match=r"pose\(s\) z_up missing from the given sample ranges"):
        cal.six_position_segments(gyr, acc, FS, ranges=ranges)


def test_saturated_axis_during_a_pose_is_refused(diagonal_session):
    _, gyr, acc, truth = diagonal_session
    clipped = np.clip(acc, -1800, 1800)  # a range below 1 g: every face along an axis touches the limit
    with pytest.raises(
        CalibrationError,
        match=r"accelerometer axis x reaches its saturation limit \+-1800 in "
        r"x_up \(samples",
    ):
        cal.six_position_segments(gyr, clipped, FS, ranges=truth, acc_saturation=1800)


def test_saturated_gyro_during_a_turn_is_refused(diagonal_session):
    _, gyr, acc, truth = diagonal_session
    with pytest.raises(CalibrationError, match=r"gyroscope axis x reaches its saturation limit \+-1000 in x_rot"):
        cal.turn_segments(np.clip(gyr, -1000, 1000), acc, FS, ranges=truth, gyr_saturation=1000)


def test_turntable_run_too_short_for_the_precision():
    rng = np.random.default_rng(14)
    output = 4000.0 + rng.normal(0, 40.0, (400, 3))
    with pytest.raises(
        CalibrationError,
        match=r"too short for a relative precision of 0\.01%: 4\.00 s \(400 samples\) "
        r"give \+-0\.05% on axis z; at least .* s .* are needed",
    ):
        cal.turntable_run(output, FS, axis="z", rpm=45, precision=1e-4)
    with pytest.raises(CalibrationError, match=r"too short: 0\.50 s is 0\.38 revolution\(s\) at 45 rpm"):
        cal.turntable_run(output[:50], FS, axis="z", rpm=45)


def test_turntable_calibration_needs_a_run_about_every_axis():
    runs = [cal.turntable_run(np.tile([0.0, 0.0, 4000.0], (400, 1)) + np.arange(400)[:, None] % 2, FS, axis=2, rpm=45)]
    with pytest.raises(CalibrationError, match="no run about axis x, y"):
        cal.turntable_gyro_calibration(runs, np.zeros(3))


def test_nan_in_a_pose_raises_or_is_omitted_with_a_warning(diagonal_session):
    _, gyr, acc, truth = diagonal_session
    broken = acc.copy()
    start = truth["y_up"][0]
    broken[start + 10 : start + 13, 1] = np.nan
    with pytest.raises(
        CalibrationError,
        match=rf"y_up \(samples {start}-\d+\): 3 NaN sample\(s\) in acc, the "
        rf"first at sample {start + 10}",
    ):
        cal.calibrate_imu(gyr, broken, FS, device_id="d", ranges=truth, date="2026-12-01")
    with pytest.warns(CalibrationWarning, match="left out of the means"):
        result = cal.calibrate_imu(gyr, broken, FS, device_id="d", ranges=truth, nan_policy="omit", date="2026-12-01")
    assert any("3 NaN sample(s) in acc" in w for w in result.warnings)
    assert result.sensors["acc"].residuals["face_norm_max_error_mps2"] < 0.02


def test_nan_samples_in_automatic_detection_are_reported(diagonal_session):
    _, gyr, acc, truth = diagonal_session
    broken = gyr.copy()
    broken[truth["z_up"][0] + 100, 0] = np.nan
    with pytest.warns(CalibrationWarning, match="1 sample"):
        result = cal.calibrate_imu(broken, acc, FS, device_id="d", date="2026-12-01")
    assert "1 sample(s) with NaN were excluded from static detection" in result.warnings


def test_missing_turn_is_named(diagonal_session):
    _, gyr, acc, truth = diagonal_session
    still = gyr.copy()
    start, stop = truth["z_rot"]
    still[start:stop] = np.median(gyr[truth["z_up"][0] : truth["z_up"][1]], axis=0)  # the z turn never happened
    with pytest.raises(CalibrationError, match=r"turn\(s\) z_rot missing: no motion between two rests"):
        cal.turn_segments(still, acc, FS)
    with pytest.raises(CalibrationError, match=r"turn\(s\) z_rot missing"):
        cal.calibrate_imu(still, acc, FS, device_id="d", turns=True, date="2026-12-01")


def test_gyro_in_counts_without_turns_has_no_scale(diagonal_session):
    _, gyr, acc, truth = diagonal_session
    poses = {k: v for k, v in truth.items() if k in cal.POSES}
    with pytest.raises(CalibrationError, match="the gyroscope in 'count' has no known scale"):
        cal.calibrate_imu(gyr, acc, FS, device_id="d", ranges=poses, date="2026-12-01")
    with pytest.warns(CalibrationWarning, match="gyroscope scale not calibrated"):
        result = cal.calibrate_imu(gyr, acc, FS, device_id="d", ranges=poses, gyr_si_per_unit=1e-3, date="2026-12-01")
    assert "scale not calibrated" in result.sensors["gyr"].method


def test_swapped_up_and_down_readings_are_refused():
    with pytest.raises(CalibrationError, match="accelerometer axis y: the reading pointing up must exceed"):
        cal.accel_scale_factor([2000.0, -2000.0, 2000.0], [-2000.0, 2000.0, -2000.0])


def test_static_pose_fit_needs_enough_poses_spread_over_the_sphere():
    rng = np.random.default_rng(15)
    with pytest.raises(CalibrationError, match="needs at least 9 static poses in different attitudes; got 6"):
        cal.fit_accel_static_poses(rng.normal(size=(6, 3)))
    yaw_only = [
        frames.quat_multiply(frames.quat_from_axis_angle([0, 0, 1], a), frames.quat_from_axis_angle([1, 0, 0], 0.3))
        for a in np.linspace(0, 6, 12)
    ]
    with pytest.raises(CalibrationError, match="do not constrain all 9 accelerometer parameters"):
        cal.fit_accel_static_poses(frames.rotate_to_sensor(np.array(yaw_only), UP_FORCE) * 200 + 5)


def test_ellipsoid_bad_input():
    with pytest.raises(CalibrationError, match="at least 10 samples"):
        cal.fit_ellipsoid(np.ones((5, 3)))
    points = np.random.default_rng(16).normal(size=(50, 3))
    points[7, 2] = np.nan
    with pytest.raises(CalibrationError, match="1 NaN sample\\(s\\), the first at sample 7"):
        cal.magnetometer_ellipsoid(points)
    with pytest.raises(CalibrationError, match=r"must be an \(N, 3\) array"):
        cal.fit_ellipsoid(np.ones((20, 2)))


def test_magnetometer_bad_input():
    with pytest.raises(CalibrationError, match="too small to scale by"):
        cal.magnetometer_scale_offset([1, 1, 1], [-1, -1, -1], math.radians(89), along="horizontal")
    with pytest.raises(CalibrationError, match="inclination must be within"):
        cal.field_components(math.radians(120))


def test_section_list_bad_input(tmp_path):
    with pytest.raises(CalibrationError, match="section 'x_left' is not a pose or turn name"):
        cal.ranges_from_section_list({"x_left": {"start": 0, "end": 10}})
    with pytest.raises(CalibrationError, match=r"section 'x_p': 'end' \(5\) must be after 'start' \(10\)"):
        cal.ranges_from_section_list({"x_p": {"start": 10, "end": 5}})
    with pytest.raises(CalibrationError, match="section 'y_a' needs fields 'start' and 'end'"):
        cal.ranges_from_section_list({"y_a": {"begin": 10}})
    broken = tmp_path / "broken_list.json"
    broken.write_text('{"x_p": {"start": 1,}}')
    with pytest.raises(CalibrationError, match=r"broken_list\.json: not valid JSON \(line 1"):
        cal.ranges_from_section_list(broken)
    with pytest.raises(CalibrationError, match="section list file not found"):
        cal.ranges_from_section_list(tmp_path / "absent.json")


def test_events_bad_input():
    events = pd.DataFrame({"onset": [1.0], "duration": [0.0], "trial_type": ["pose_x_up"]})
    with pytest.raises(
        CalibrationError,
        match=r"events row 1 \(trial_type 'pose_x_up'\): needs a finite onset "
        r"and a positive duration",
    ):
        cal.ranges_from_events(events, 100.0)
    with pytest.raises(CalibrationError, match="column 'trial_type' is missing"):
        cal.ranges_from_events(events.drop(columns="trial_type"), 100.0)


def test_wrong_shapes_and_rates_are_refused():
    with pytest.raises(CalibrationError, match="fs_hz must be a positive number"):
        cal.static_mask(np.zeros((10, 3)), np.zeros((10, 3)), 0.0)
    with pytest.raises(CalibrationError, match="gyr has 10 samples but acc has 9"):
        cal.static_mask(np.zeros((10, 3)), np.zeros((9, 3)), 100.0)
    with pytest.raises(CalibrationError, match="unknown sensor|must be one of"):
        cal.SensorCalibration("baro", "diagonal", "m", np.eye(3), np.zeros(3), "count", "Pa")
    with pytest.raises(CalibrationError, match="matrix is singular"):
        cal.SensorCalibration("acc", "diagonal", "m", np.zeros((3, 3)), np.zeros(3), "count", "m/s^2")


def test_detection_warning_free_on_clean_data(diagonal_session):
    _, gyr, acc, _ = diagonal_session
    with warnings.catch_warnings():
        warnings.simplefilter("error", CalibrationWarning)
        result = cal.calibrate_imu(gyr, acc, FS, device_id="d", date="2026-12-01")
    assert result.warnings == ()
    assert set(result.segments) == set(cal.POSES + cal.TURNS)
