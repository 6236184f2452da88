"""Peer filters (ahrs Madgwick/Mahony, vqf, imufusion) adapted to limbkit's signature and NWU frame.

The adaptation is tested physically: a sensor held in a known orientation must give that orientation from
every estimator, a filter started away from it must converge to it (a frame mix-up, NWU vs ENU or NED, would
converge to a rotated orientation instead), and a known turn must be followed (wrong gyroscope units or a
wrong multiplication side would not).
"""

import numpy as np
import pytest

from limbkit import analysis, frames
from limbkit import orientation as ori

DIP_RAD = np.deg2rad(64.0)
FIELD_NWU_UT = 49.0 * np.array([np.cos(DIP_RAD), 0.0, -np.sin(DIP_RAD)])
PEERS = ["madgwick", "mahony", "vqf_6d", "vqf_9d", "imufusion"]
POSES = [(0.4, -0.3, 0.8), (3.1, 0.2, -3.0), (-1.0, 1.4, 0.4)]


def rotation_sequence(q_start, segments, fs_hz):
    """Noise-free gyr/acc/mag and truth for segments ``(duration_s, body_rate_rps)`` of constant rate."""
    rates = np.concatenate([np.tile(np.asarray(w, float), (int(round(d * fs_hz)), 1)) for d, w in segments])
    rates[0] = 0.0
    truth = [np.asarray(q_start, float)]
    for w in rates[1:]:
        step = frames.quat_from_axis_angle(w, np.linalg.norm(w) / fs_hz) if w.any() else np.array([1.0, 0, 0, 0])
        truth.append(frames.quat_multiply(truth[-1], step))
    truth = np.array(truth)
    acc = frames.rotate_to_sensor(truth, [0.0, 0.0, frames.GRAVITY_MPS2])
    mag = frames.rotate_to_sensor(truth, FIELD_NWU_UT)
    return rates, acc, mag, truth


def total_deg(q_est, q_ref):
    return np.rad2deg(analysis.orientation_error(q_est, q_ref).total_rad)


def inclination_deg(q_est, q_ref):
    return np.rad2deg(analysis.orientation_error(q_est, q_ref).inclination_rad)


@pytest.mark.parametrize("pose", POSES)
def test_a_static_pose_gives_the_same_quaternion_from_every_estimator(pose):
    gyr, acc, mag, truth = rotation_sequence(frames.euler_zyx_to_quat(*pose), [(2.0, [0, 0, 0])], 100.0)
    for name, estimator in ori.ESTIMATORS.items():
        tolerance_deg = 2e-5 if name == "imufusion" else 1e-6  # Fusion computes in single precision
        assert total_deg(estimator(gyr, acc, mag, fs_hz=100.0), truth).max() < tolerance_deg, name
        if name not in ori.NEEDS_MAGNETOMETER:
            assert inclination_deg(estimator(gyr, acc, None, fs_hz=100.0), truth).max() < tolerance_deg, name


@pytest.fixture(scope="module")
def still_sensor():
    """60 s at rest at 50 Hz, with a gyroscope noise of 1e-6 rad/s (the ahrs filters skip exact zeros)."""
    fs_hz = 50.0
    gyr, acc, mag, truth = rotation_sequence(frames.euler_zyx_to_quat(0.4, -0.3, 0.8), [(60.0, [0, 0, 0])], fs_hz)
    gyr = gyr + np.random.default_rng(0).normal(0.0, 1e-6, gyr.shape)
    q_wrong = frames.quat_multiply(frames.quat_from_axis_angle([1.0, -2.0, 0.5], np.deg2rad(5.0)), truth[0])
    return gyr, acc, mag, truth, q_wrong, fs_hz


@pytest.mark.parametrize("name", PEERS)
def test_peers_converge_to_a_known_orientation_from_a_wrong_start(still_sensor, name):
    gyr, acc, mag, truth, q_wrong, fs_hz = still_sensor
    estimator = ori.ESTIMATORS[name]
    assert total_deg(q_wrong, truth[0]) == pytest.approx(5.0)
    out = estimator(gyr, acc, mag, fs_hz=fs_hz, q0=q_wrong)
    if name == "vqf_6d":  # no magnetometer: the inclination converges, the heading error stays
        assert inclination_deg(out[-1], truth[-1]) < 0.1
        assert total_deg(out[-1], truth[-1]) > 0.5
    else:
        assert total_deg(out[-1], truth[-1]) < 0.1
    if name not in ori.NEEDS_MAGNETOMETER:
        assert inclination_deg(estimator(gyr, acc, None, fs_hz=fs_hz, q0=q_wrong)[-1], truth[-1]) < 0.1


@pytest.mark.parametrize("name", PEERS)
def test_peers_follow_a_known_turn(name):
    # 1 s at 1.6 rad/s about a skew body axis. VQF propagates before it corrects and follows exactly; the
    # ahrs filters and Fusion correct the previous estimate with the current measurement, a lag of one
    # sample (|w| / fs = 0.9 deg here). Wrong gyroscope units or frames would be off by tens of degrees.
    fs_hz = 100.0
    rate = np.array([0.6, -0.9, 1.2])
    gyr, acc, mag, truth = rotation_sequence(frames.euler_zyx_to_quat(0.4, -0.3, 0.8), [(1.0, rate)], fs_hz)
    out = ori.ESTIMATORS[name](gyr, acc, mag, fs_hz=fs_hz)
    one_sample_deg = np.rad2deg(np.linalg.norm(rate) / fs_hz)
    limit_deg = 0.05 if name.startswith("vqf") else 1.2 * one_sample_deg
    error = total_deg(out, truth) if name != "vqf_6d" else inclination_deg(out, truth)
    assert error.max() < limit_deg


@pytest.mark.parametrize("name", ["madgwick", "mahony"])
def test_ahrs_filters_do_not_correct_when_the_gyroscope_reads_exactly_zero(still_sensor, name):
    # A property of ahrs 0.4 (documented in limbkit.orientation.peers): with gyr == 0 the update returns
    # the previous quaternion untouched, so a perfectly still simulated sensor is never corrected.
    _, acc, mag, truth, q_wrong, fs_hz = still_sensor
    out = ori.ESTIMATORS[name](np.zeros_like(acc), acc, mag, fs_hz=fs_hz, q0=q_wrong)
    assert total_deg(out[-1], truth[-1]) == pytest.approx(5.0)


def test_peers_skip_unusable_samples_like_limbkit_filters(still_sensor):
    gyr, acc, mag, truth, _, fs_hz = still_sensor
    acc, mag = acc.copy(), mag.copy()
    acc[100:110] = np.nan
    mag[200:220] = 0.0
    for name in PEERS:
        with pytest.warns(ori.InputQualityWarning):
            out = ori.ESTIMATORS[name](gyr[:400], acc[:400], mag[:400], fs_hz=fs_hz)
        assert np.isfinite(out).all(), name
        error = total_deg(out, truth[:400]) if name != "vqf_6d" else inclination_deg(out, truth[:400])
        assert error.max() < 0.1, name
