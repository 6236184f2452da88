"""The compiled kernels equal the readable references to 1e-9, on synthetic and on real (BROAD) data; batches.

Synthetic data here are deliberately hostile: fast noisy motion, samples near pitch = +-90 deg and roll/yaw
= 180 deg, gyroscope gaps, unusable accelerometer and magnetometer samples.
"""

import warnings

import numpy as np
import pytest
from scipy.io import loadmat

from limbkit import datasets, frames
from limbkit import orientation as ori

FS_HZ = 100.0
TOLERANCE = 1e-9

PAIRS = {  # name: (reference, fast, extra parameters)
    "gyro": (ori.gyro, ori.gyro_fast, {}),
    "gyro_small_angle": (ori.gyro_small_angle, ori.gyro_small_angle_fast, {}),
    "complementary": (ori.complementary, ori.complementary_fast, {}),
    "complementary_strong": (ori.complementary, ori.complementary_fast, {"alpha": 0.2}),
    "complementary_quaternion": (ori.complementary_quaternion, ori.complementary_quaternion_fast, {}),
    "kalman": (ori.kalman, ori.kalman_fast, {}),
    "kalman_tuned": (
        ori.kalman,
        ori.kalman_fast,
        {"gyr_noise_rps": 0.1, "acc_noise_mps2": 0.05, "mag_noise": 0.005, "initial_std_rad": 1.0},
    ),
}


def hostile_motion(n=800, seed=11):
    """Noisy tumbling through gimbal lock and +-180 deg, with gaps and bad samples."""
    rng = np.random.default_rng(seed)
    dt = 1.0 / FS_HZ
    rates = np.cumsum(rng.normal(0, 0.15, (n, 3)), axis=0) + np.array([0.0, 1.2, 0.0])
    q = [frames.euler_zyx_to_quat(3.1, 1.2, -3.1)]
    for w in rates[1:]:
        q.append(frames.quat_multiply(q[-1], frames.quat_from_axis_angle(w, np.linalg.norm(w) * dt)))
    q = np.array(q)
    field = 49.0 * np.array([np.cos(1.1), 0.0, -np.sin(1.1)])
    gyr = rates + rng.normal(0, 0.02, (n, 3))
    acc = frames.rotate_to_sensor(q, [0, 0, 9.81]) + rng.normal(0, 0.3, (n, 3))
    mag = frames.rotate_to_sensor(q, field) + rng.normal(0, 2.0, (n, 3))
    gyr[n // 5 : n // 5 + 10] = np.nan
    acc[n // 3 : n // 3 + 3] = 0.0
    acc[n // 2] = np.nan
    mag[3 * n // 5 : 2 * n // 3] = np.nan
    return gyr, acc, mag


@pytest.fixture(scope="module")
def hostile():
    return hostile_motion()


@pytest.mark.parametrize("name", list(PAIRS))
@pytest.mark.parametrize("with_mag", [True, False])
def test_fast_equals_reference_on_hostile_synthetic_data(hostile, name, with_mag):
    gyr, acc, mag = hostile
    reference, fast, params = PAIRS[name]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ori.InputQualityWarning)
        expected = reference(gyr, acc, mag if with_mag else None, fs_hz=FS_HZ, **params)
        actual = fast(gyr, acc, mag if with_mag else None, fs_hz=FS_HZ, **params)
    assert np.abs(actual - expected).max() < TOLERANCE


def test_hostile_data_really_crosses_gimbal_lock_and_180_deg(hostile):
    # Guard for the test above: the motion visits the places where the Euler blend needs care.
    gyr, acc, mag = hostile
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ori.InputQualityWarning)
        yaw, pitch, roll = ori.acc_mag_angles(acc, mag).T
    assert np.nanmax(np.abs(pitch)) > ori.PITCH_LIMIT_RAD  # the Euler filter enters its gimbal-lock band
    assert np.nanmax(np.abs(np.diff(np.unwrap(roll[np.isfinite(roll)]) - roll[np.isfinite(roll)]))) > 1


@pytest.fixture(scope="module")
def broad_slices():
    broad = datasets.pytest_skip_if_missing("broad")

    slices = []
    for trial in ("06_undisturbed_fast_rotation_A.mat", "28_disturbed_stationary_magnet_A.mat"):
        data = loadmat(broad / trial)
        part = slice(6000, 7000)  # 3.5 s of motion
        slices.append(
            (data["imu_gyr"][part], data["imu_acc"][part], data["imu_mag"][part], float(data["sampling_rate"][0, 0]))
        )
    return slices


@pytest.mark.parametrize("name", ["gyro", "gyro_small_angle", "complementary", "complementary_quaternion", "kalman"])
def test_fast_equals_reference_on_real_broad_data(broad_slices, name):
    reference, fast, params = PAIRS[name]
    for gyr, acc, mag, fs_hz in broad_slices:
        for magnetometer in (mag, None):
            expected = reference(gyr, acc, magnetometer, fs_hz=fs_hz, **params)
            actual = fast(gyr, acc, magnetometer, fs_hz=fs_hz, **params)
            assert np.abs(actual - expected).max() < TOLERANCE


def test_kernel_measurement_without_trigonometry_equals_eq_11_of_eq_1_to_3():
    from limbkit.orientation import _kernels  # numba: compiled on first use, only by the tests that need it

    rng = np.random.default_rng(2)
    edge = [(0.0, 0.0, 9.8), (0.0, -0.0, -9.8), (-9.8, 0.0, -0.0), (1.0, 0.0, -3.0), (0.0, 1e-300, -3.0)]
    accs = edge + [tuple(v) for v in rng.normal(size=(2000, 3))]
    mags = [(30.0, 0.0, -40.0), (0.0, -30.0, 0.0), (-30.0, -0.0, 0.1)] + [tuple(v) for v in rng.normal(size=(2000, 3))]
    # mags is two rows shorter than accs: the last two accelerations go unpaired, as they always have.
    for a, m in zip(accs, mags[: len(accs)], strict=False):
        if np.linalg.norm(np.cross(a, m)) < 1e-6 * np.linalg.norm(a) * np.linalg.norm(m):
            continue  # a field parallel to gravity has no heading
        yaw, pitch, roll = ori.acc_mag_angles([a], [m])[0]
        expected = frames.euler_zyx_to_quat(yaw, pitch, roll)
        actual = np.array(_kernels.acc_mag_quaternion(*a, *m)[:4])
        np.testing.assert_allclose(frames.quat_align_sign(actual, expected), expected, atol=1e-13)


# --- batches -------------------------------------------------------------------------------------------------


def test_a_parameter_sweep_equals_single_calls(hostile):
    gyr, acc, mag = (x[:600] for x in hostile)
    alphas = np.linspace(0.0, 0.3, 7)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ori.InputQualityWarning)
        swept = ori.complementary_fast(gyr, acc, mag, fs_hz=FS_HZ, alpha=alphas)
        assert swept.shape == (7, 600, 4)
        for i, alpha in enumerate(alphas):
            np.testing.assert_array_equal(swept[i], ori.complementary_fast(gyr, acc, mag, fs_hz=FS_HZ, alpha=alpha))
        noise = np.array([0.001, 0.01, 0.1])
        swept = ori.kalman_fast(gyr, acc, mag, fs_hz=FS_HZ, gyr_noise_rps=noise)
        for i, value in enumerate(noise):
            np.testing.assert_array_equal(swept[i], ori.kalman_fast(gyr, acc, mag, fs_hz=FS_HZ, gyr_noise_rps=value))


def test_two_hundred_alphas_in_one_call(hostile):
    gyr, acc, mag = (x[:200] for x in hostile)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ori.InputQualityWarning)
        out = ori.complementary_quaternion_fast(gyr, acc, mag, fs_hz=FS_HZ, alpha=np.linspace(0, 1, 200))
    assert out.shape == (200, 200, 4) and np.isfinite(out).all()


def test_a_batch_of_recordings_equals_single_calls():
    recordings = [hostile_motion(n=400, seed=s) for s in (1, 2, 3)]
    gyr, acc, mag = (np.stack([r[i] for r in recordings]) for i in range(3))
    q0 = np.array([frames.quat_from_axis_angle([1, 0, 0], a) for a in (0.1, 0.2, 0.3)])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ori.InputQualityWarning)
        for fast in (ori.gyro_fast, ori.complementary_fast, ori.complementary_quaternion_fast, ori.kalman_fast):
            batch = fast(gyr, acc, mag, fs_hz=FS_HZ)
            assert batch.shape == (3, 400, 4)
            for i in range(3):
                np.testing.assert_array_equal(batch[i], fast(gyr[i], acc[i], mag[i], fs_hz=FS_HZ))
            with_q0 = fast(gyr, acc, mag, fs_hz=FS_HZ, q0=q0)
            np.testing.assert_array_equal(with_q0[1], fast(gyr[1], acc[1], mag[1], fs_hz=FS_HZ, q0=q0[1]))


@pytest.mark.filterwarnings("ignore::limbkit.orientation.InputQualityWarning")
def test_mismatched_batch_sizes_are_refused():
    gyr, acc, mag = hostile_motion(n=50)
    with pytest.raises(ValueError, match="batch sizes disagree"):
        ori.complementary_fast(np.stack([gyr] * 2), np.stack([acc] * 2), None, fs_hz=FS_HZ, alpha=[0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="so acc must too"):
        ori.kalman_fast(np.stack([gyr] * 2), acc, None, fs_hz=FS_HZ)
    with pytest.raises(ValueError, match="alpha must lie in"):
        ori.complementary_fast(gyr, acc, fs_hz=FS_HZ, alpha=[0.1, 1.1])
