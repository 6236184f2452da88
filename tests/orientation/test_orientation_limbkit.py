"""limbkit's own filters: compiled kernels equal their readable references; physical behaviour; the registry.

Also the compiled twins of the ahrs Madgwick and Mahony adapters against ahrs itself.
"""

import inspect
import warnings

import numpy as np
import pytest
from scipy.io import loadmat

from limbkit import analysis, datasets, frames
from limbkit import orientation as ori
from limbkit.orientation import limbkit_filter as lf
from limbkit.orientation import peers_fast

TOLERANCE = 1e-9
FS_HZ = 100.0
FIELD_UT = np.array([20.0, 0.0, -44.0])  # NWU: north and down, dip about 65 deg


def synthetic(n=1500, seed=3, rest_s=3.0, bias_rps=(0.01, -0.02, 0.015), linear_acc=0.0):
    """A sensor at rest, then tumbling; gyroscope with a constant bias, accelerometer with optional shaking."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS_HZ
    moving = t >= rest_s
    rates = np.where(
        moving[:, None],
        np.column_stack([0.8 * np.sin(0.7 * t), 0.6 * np.cos(0.5 * t), 0.4 * np.sin(0.3 * t + 1.0)]),
        0.0,
    )
    q_true = ori.gyro_fast(rates, None, fs_hz=FS_HZ, q0=frames.euler_zyx_to_quat(0.3, 0.2, -0.1))
    acc = frames.rotate_to_sensor(q_true, [0.0, 0.0, frames.GRAVITY_MPS2])
    acc = acc + linear_acc * np.column_stack([np.sin(9.0 * t), np.cos(7.0 * t), np.sin(5.0 * t)]) * moving[:, None]
    mag = frames.rotate_to_sensor(q_true, FIELD_UT)
    gyr = rates + np.asarray(bias_rps) + rng.normal(0.0, 0.002, rates.shape)
    return gyr, acc + rng.normal(0.0, 0.02, acc.shape), mag + rng.normal(0.0, 0.1, mag.shape), q_true


PAIRS = {  # name: (reference, fast, parameters)
    "limbkit": (lf.limbkit_reference, lf.limbkit_fast, {}),
    "limbkit_all_additions": (
        lf.limbkit_reference,
        lf.limbkit_fast,
        {
            "bias_tau_s": 20.0,
            "acc_gate_mps2": 1.0,
            "mag_norm_tol": 0.02,
            "mag_dip_tol_rad": 0.05,
            "mag_reject_timeout_s": 2.0,
        },
    ),
    "complementary_bias": (lf.complementary_bias_reference, lf.complementary_bias_fast, {}),
    "kalman_bias": (lf.kalman_bias_reference, lf.kalman_bias_fast, {}),
    "kalman_bias_raw_acc": (lf.kalman_bias_reference, lf.kalman_bias_fast, {"tau_acc_s": 0.0, "acc_gate_mps2": 0.0}),
}


@pytest.mark.parametrize("name", PAIRS)
@pytest.mark.parametrize("with_mag", [True, False])
def test_fast_kernel_equals_reference_on_synthetic_data(name, with_mag):
    reference, fast, params = PAIRS[name]
    gyr, acc, mag, _ = synthetic(n=700, rest_s=2.0, linear_acc=3.0)
    m = mag if with_mag else None
    np.testing.assert_allclose(
        fast(gyr, acc, m, fs_hz=FS_HZ, **params), reference(gyr, acc, m, fs_hz=FS_HZ, **params), atol=TOLERANCE, rtol=0
    )


@pytest.mark.parametrize("name", ["limbkit", "complementary_bias", "kalman_bias"])
def test_fast_kernel_equals_reference_on_a_real_disturbed_broad_trial(name):
    path = datasets.pytest_skip_if_missing("broad") / "28_disturbed_stationary_magnet_A.mat"

    data = loadmat(path)
    # 12 s from the end of the rest phase into the motion (rest detection, gates and low-pass all at work)
    part = slice(8000, 9200)
    gyr, acc, mag = (np.ascontiguousarray(data[k][part]) for k in ("imu_gyr", "imu_acc", "imu_mag"))
    fs_hz = float(data["sampling_rate"][0, 0])
    reference, fast, params = PAIRS[name]
    np.testing.assert_allclose(
        fast(gyr, acc, mag, fs_hz=fs_hz), reference(gyr, acc, mag, fs_hz=fs_hz), atol=TOLERANCE, rtol=0
    )


def test_with_every_addition_off_the_filter_is_the_papers_quaternion_complementary_filter():
    gyr, acc, mag, _ = synthetic(n=600, linear_acc=2.0)
    q_paper = ori.complementary_quaternion_fast(gyr, acc, mag, fs_hz=FS_HZ, alpha=ori.complementary_alpha(1.5, FS_HZ))
    q_limbkit = lf.limbkit_fast(
        gyr,
        acc,
        mag,
        fs_hz=FS_HZ,
        inertial_lowpass=False,
        tau_acc_s=1.5,
        tau_mag_s=1.5,
        rest_time_s=0.0,
        mag_norm_tol=0.0,
        acc_gate_mps2=0.0,
        bias_tau_s=0.0,
    )
    np.testing.assert_allclose(q_limbkit, q_paper, atol=1e-12, rtol=0)


def test_batch_axis_gives_each_parameter_set_its_own_run():
    gyr, acc, mag, _ = synthetic(n=500)
    taus = np.array([1.0, 3.0, 10.0])
    batch = lf.limbkit_fast(gyr, acc, mag, fs_hz=FS_HZ, tau_mag_s=taus)
    assert batch.shape == (3, 500, 4)
    for i, tau in enumerate(taus):
        np.testing.assert_allclose(batch[i], lf.limbkit_fast(gyr, acc, mag, fs_hz=FS_HZ, tau_mag_s=tau), atol=1e-15)
    kalman = lf.kalman_bias_fast(gyr, acc, mag, fs_hz=FS_HZ, mag_noise=np.array([0.01, 0.1]))
    assert kalman.shape == (2, 500, 4)


def _error_deg(q_est, q_true):
    return np.degrees(frames.angle_between_quats(q_est, q_true))


def test_rest_detection_learns_the_gyroscope_bias_and_stops_the_drift():
    """Without a magnetometer, heading is integrated: a 0.02 rad/s bias about z drifts ~1 deg/s unless learnt."""
    gyr, acc, _, q_true = synthetic(n=3000, rest_s=5.0, bias_rps=(0.0, 0.0, 0.02))
    start = q_true[0]  # without a magnetometer the heading cannot be found: give the true start
    with_rest = _error_deg(lf.limbkit_fast(gyr, acc, None, fs_hz=FS_HZ, q0=start), q_true)
    without = _error_deg(lf.limbkit_fast(gyr, acc, None, fs_hz=FS_HZ, q0=start, rest_time_s=0.0), q_true)
    # 25 s of tumbling after the rest: the bias about the sensor's z axis, partly vertical, drifts the heading by
    # several degrees unless it is learnt at rest
    # (the first 0.2 s before rest is detected, and the bias's settling, leave about 1.4 deg)
    assert without[-1] > 3.0 * with_rest[-1]
    assert with_rest[-1] < 2.0
    assert with_rest[-1] - with_rest[int(5.0 * FS_HZ)] < 0.2  # after the rest phase the error no longer grows


def test_the_inertial_low_pass_rejects_linear_acceleration_better_than_the_paper_blend():
    gyr, acc, mag, q_true = synthetic(n=3000, rest_s=2.0, linear_acc=4.0, bias_rps=(0.0, 0.0, 0.0))

    def inclination_deg(q):
        return np.degrees(analysis.rmse(analysis.orientation_error(q[500:], q_true[500:]).inclination_rad))

    blend = lf.limbkit_fast(gyr, acc, mag, fs_hz=FS_HZ, inertial_lowpass=False, tau_acc_s=2.0)
    lowpass = lf.limbkit_fast(gyr, acc, mag, fs_hz=FS_HZ, inertial_lowpass=True, tau_acc_s=2.0)
    assert inclination_deg(lowpass) < 0.5 * inclination_deg(blend)


def test_a_magnetic_disturbance_is_rejected_and_does_not_turn_the_heading():
    gyr, acc, mag, q_true = synthetic(n=3000, rest_s=3.0, bias_rps=(0.0, 0.0, 0.0))
    disturbed = mag.copy()
    # 10 s near iron: the field is 30 % stronger and turned by 40 deg about the sensor's z axis
    turn = frames.quat_from_axis_angle([0.0, 0.0, 1.0], np.radians(40.0))
    disturbed[1000:2000] = 1.3 * frames.rotate_to_global(turn, mag[1000:2000])
    gated = _error_deg(lf.limbkit_fast(gyr, acc, disturbed, fs_hz=FS_HZ, tau_mag_s=2.0), q_true)
    ungated = _error_deg(lf.limbkit_fast(gyr, acc, disturbed, fs_hz=FS_HZ, tau_mag_s=2.0, mag_norm_tol=0.0), q_true)
    assert gated[1000:2000].max() < 1.0
    assert ungated[1000:2000].max() > 10.0


def test_a_static_sensor_reports_its_true_orientation():
    q_true = frames.euler_zyx_to_quat(1.0, -0.4, 0.7)
    n = 400
    acc = np.tile(frames.rotate_to_sensor(q_true, [0.0, 0.0, frames.GRAVITY_MPS2]), (n, 1))
    mag = np.tile(frames.rotate_to_sensor(q_true, FIELD_UT), (n, 1))
    gyr = np.zeros((n, 3))
    for estimator in (lf.limbkit_fast, lf.complementary_bias_fast, lf.kalman_bias_fast):
        q = estimator(gyr, acc, mag, fs_hz=FS_HZ)
        assert _error_deg(q, q_true).max() < 1e-6


def test_bad_samples_are_handled_and_bad_parameters_named():
    gyr, acc, mag, _ = synthetic(n=300)
    gyr[50:55] = np.nan
    acc[100] = 0.0
    mag[120] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ori.InputQualityWarning)
        for estimator in (lf.limbkit_fast, lf.kalman_bias_fast):
            assert np.isfinite(estimator(gyr, acc, mag, fs_hz=FS_HZ)).all()
        with pytest.raises(ValueError, match="tau_acc_s"):
            lf.limbkit_fast(gyr, acc, mag, fs_hz=FS_HZ, tau_acc_s=0.0)
        with pytest.raises(ValueError, match="mag_noise"):
            lf.kalman_bias_fast(gyr, acc, mag, fs_hz=FS_HZ, mag_noise=-1.0)
        with pytest.raises(TypeError, match="unexpected"):
            lf.complementary_bias_fast(gyr, acc, mag, fs_hz=FS_HZ, alpha=0.1)


def test_registered_under_their_names_with_the_tuned_defaults():
    assert ori.ESTIMATORS["limbkit"] is lf.limbkit_fast
    assert ori.ESTIMATORS["complementary_bias"] is lf.complementary_bias_fast
    assert ori.ESTIMATORS["kalman_bias"] is lf.kalman_bias_fast

    signature = inspect.signature(lf.limbkit_fast)
    for name, value in lf.LIMBKIT_DEFAULTS.items():
        assert signature.parameters[name].default == value


@pytest.mark.parametrize("with_mag", [True, False])
def test_madgwick_and_mahony_twins_equal_the_ahrs_adapters(with_mag):
    gyr, acc, mag, _ = synthetic(n=400, linear_acc=1.0)
    m = mag if with_mag else None
    gyr[10] = 0.0  # ahrs returns the estimate unchanged for an exactly zero rate
    for params in ({}, {"gain": 0.12}):
        np.testing.assert_allclose(
            peers_fast.madgwick_fast(gyr, acc, m, fs_hz=FS_HZ, **params),
            ori.madgwick(gyr, acc, m, fs_hz=FS_HZ, **params),
            atol=TOLERANCE,
            rtol=0,
        )
    for params in ({}, {"k_p": 0.74, "k_i": 0.0012}):
        np.testing.assert_allclose(
            peers_fast.mahony_fast(gyr, acc, m, fs_hz=FS_HZ, **params),
            ori.mahony(gyr, acc, m, fs_hz=FS_HZ, **params),
            atol=TOLERANCE,
            rtol=0,
        )


def test_the_halved_field_reference_changes_only_the_magnetometer_term():
    gyr, acc, mag, _ = synthetic(n=400)
    halved = peers_fast.madgwick_fast(gyr, acc, None, fs_hz=FS_HZ, gain=0.1, field_reference_scale=0.5)
    np.testing.assert_array_equal(halved, peers_fast.madgwick_fast(gyr, acc, None, fs_hz=FS_HZ, gain=0.1))
    assert not np.allclose(
        peers_fast.madgwick_fast(gyr, acc, mag, fs_hz=FS_HZ, gain=0.1, field_reference_scale=0.5),
        peers_fast.madgwick_fast(gyr, acc, mag, fs_hz=FS_HZ, gain=0.1),
    )


# The compiled kalman_bias before its prediction and updates were written out by blocks with P kept exactly symmetric
# (twice as fast): its output on a whole BROAD trial (33, attached magnet 2 cm, 48279 samples) at the defaults of that
# time, at a few samples and averaged over the trial. The rewrite must give the same to 1e-9.
KALMAN_BIAS_BEFORE_PARAMS = {
    "gyr_noise_rps": 0.01,
    "acc_noise_mps2": 1.0,
    "mag_noise": 0.1,
    "bias_noise_rps": 1e-06,
    "initial_std_rad": 0.1,
    "initial_bias_std_rps": 0.01,
    "tau_acc_s": 1.0,
    "rest_gyr_rps": 0.10471975511965978,
    "rest_acc_mps2": 0.5,
    "rest_time_s": 0.5,
    "rest_noise_rps": 0.001,
    "acc_gate_mps2": 0.0,
    "mag_norm_tol": 0.05,
    "mag_dip_tol_rad": 0.17453292519943295,
    "mag_reject_timeout_s": 600.0,
    "mag_ref_tau_s": 10.0,
}
KALMAN_BIAS_BEFORE_SAMPLES = (1000, 10000, 20000, 30000, 40000, 48278)
KALMAN_BIAS_BEFORE = {
    "9d": (
        [
            [0.6793695438811012, 0.006733117990326654, -0.0018037622030415237, -0.7337632005019247],
            [0.6797323129564891, 0.006200953679189445, -0.0027358021778704626, -0.7334289647148753],
            [-0.7240535828599924, -0.4184882701392437, 0.32608198747602174, 0.44077717085525087],
            [0.042352754599277065, -0.09635696387895033, -0.3558730164707859, -0.9285881626630116],
            [0.671681428813356, 0.006142542085478898, -0.006145365998970513, -0.7407891480311487],
            [0.677761222938557, 0.006608439188393547, -0.005108238538727221, -0.735234628612769],
        ],
        [16627.43662488478, 66.10113068884188, 372.61899608860745, -19567.079654502257],
    ),
    "6d": (
        [
            [0.999975701896234, 0.005898300125189056, 0.003714885679056961, -7.278158354240534e-05],
            [0.9999770310888451, 0.006221710670246892, 0.0026882491961080267, -3.0452165635635625e-05],
            [-0.8137351000047877, -0.5229659515152515, -0.08920561376952284, -0.23745348817810308],
            [0.7186378188207406, 0.20012490580040454, -0.30965318483484827, -0.5895969916481791],
            [0.9976695528808606, 0.00864485613046161, -0.00016855595830155896, -0.06768087843605776],
            [0.9976747568518668, 0.008284430898152536, 0.0008315219700423905, -0.06764433691356453],
        ],
        [25474.293468631968, -217.54914943106212, 323.986394371554, -1535.2552653856264],
    ),
}


@pytest.mark.parametrize("dims", ["9d", "6d"])
def test_kalman_bias_kernel_gives_what_it_gave_before_the_speed_up(dims):
    data = loadmat(datasets.pytest_skip_if_missing("broad") / "33_disturbed_attached_magnet_2cm.mat")
    gyr, acc, mag = (np.ascontiguousarray(data[k], dtype=float) for k in ("imu_gyr", "imu_acc", "imu_mag"))
    fs_hz = float(data["sampling_rate"][0, 0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ori.InputQualityWarning)
        q = lf.kalman_bias_fast(gyr, acc, mag if dims == "9d" else None, fs_hz=fs_hz, **KALMAN_BIAS_BEFORE_PARAMS)
    samples, sums = KALMAN_BIAS_BEFORE[dims]
    assert len(q) == 48279
    np.testing.assert_allclose(q[list(KALMAN_BIAS_BEFORE_SAMPLES)], samples, atol=1e-9, rtol=0)
    np.testing.assert_allclose(q.mean(axis=0), np.array(sums) / len(q), atol=1e-9, rtol=0)
