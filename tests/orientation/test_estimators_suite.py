"""The suite every entry of ``limbkit.orientation.ESTIMATORS`` must pass: registering an estimator tests it.

Each test states a physical truth about the common signature ``f(gyr, acc, mag=None, *, fs_hz) -> (N, 4)``
(``R_GS``, sensor to North-West-Up, scalar first): a static sensor in a known orientation is recovered, a
constant rate about a known axis is integrated, the output is a unit quaternion per sample, a lost gyroscope
sample is bridged and reported, and the same input gives the same output.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit.orientation import ESTIMATORS, NEEDS_MAGNETOMETER, InputQualityWarning

FS_HZ = 100.0
GRAVITY_G = np.array([0.0, 0.0, frames.GRAVITY_MPS2])
"""Specific force of a sensor at rest, in G (NWU): +g up."""
INCLINATION_RAD = np.deg2rad(60.0)
FIELD_G = np.array([np.cos(INCLINATION_RAD), 0.0, -np.sin(INCLINATION_RAD)])
"""A unit Earth field in G: north and down, inclination 60 deg (mid-latitudes)."""

PEER_MODULES = {"madgwick": "ahrs", "mahony": "ahrs", "vqf_6d": "vqf", "vqf_9d": "vqf", "imufusion": "imufusion"}
HEADING_NOT_FROM_FIELD = frozenset({"vqf_6d"})
"""Estimators whose heading never comes from the magnetometer, not even at the start (vqf_6d starts at heading 0).
The gyro-only estimators take their initial heading from the acc&mag estimate of the first sample, like the rest."""

# Orientations R_GS of the static tests: level, tilted about each axis, upside down, and a general one. Pitch stays
# clear of +-90 deg, where the Euler angles of eq. 1-3 (acc_mag, complementary) are singular by construction.
STATIC_POSES_DEG = {
    "level": (0.0, 0.0, 0.0),
    "roll 40": (0.0, 0.0, 40.0),
    "pitch -35": (0.0, -35.0, 0.0),
    "yaw 120": (120.0, 0.0, 0.0),
    "general": (-70.0, 25.0, -130.0),
}


def estimator(name):
    if name in PEER_MODULES:
        pytest.importorskip(PEER_MODULES[name], reason=f"{name} needs the peer library {PEER_MODULES[name]}")
    return ESTIMATORS[name]


def run(name, gyr, acc, mag):
    """Estimate with the registry's defaults; input-quality warnings are a subject of their own test."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputQualityWarning)
        return np.asarray(estimator(name)(gyr, acc, mag, fs_hz=FS_HZ))


def static_inputs(r_gs: Rotation, n: int):
    acc = np.tile(r_gs.inv().apply(GRAVITY_G), (n, 1))
    mag = np.tile(r_gs.inv().apply(FIELD_G), (n, 1))
    return np.zeros((n, 3)), acc, mag


def inclination_error_rad(q_est, r_true: Rotation) -> np.ndarray:
    """Angle between the estimated and the true direction of up, seen in the sensor frame."""
    up_est = frames.as_rotation(q_est).inv().apply([0.0, 0.0, 1.0])
    up_true = r_true.inv().apply([0.0, 0.0, 1.0])
    return np.arccos(np.clip(np.sum(up_est * up_true, axis=-1), -1.0, 1.0))


def heading_error_rad(q_est, r_true: Rotation) -> np.ndarray:
    """Heading of the sensor's x axis (or y where x is near vertical) in G, estimated minus true, wrapped."""
    r_est = frames.as_rotation(q_est)
    axis = [1.0, 0.0, 0.0] if abs(r_true.apply([1.0, 0.0, 0.0])[2]) < 0.9 else [0.0, 1.0, 0.0]
    est, true = r_est.apply(axis), r_true.apply(axis)
    diff = np.arctan2(est[..., 1], est[..., 0]) - np.arctan2(true[1], true[0])
    return np.angle(np.exp(1j * diff))


@pytest.fixture(params=sorted(ESTIMATORS))
def name(request):
    return request.param


@pytest.mark.parametrize("pose", sorted(STATIC_POSES_DEG))
def test_a_static_sensor_is_recovered(name, pose):
    r_gs = Rotation.from_euler("ZYX", STATIC_POSES_DEG[pose], degrees=True)
    gyr, acc, mag = static_inputs(r_gs, 300)
    q = run(name, gyr, acc, mag)
    # Noise-free, consistent inputs: every estimator starts at (or converges to) the truth. 0.5 deg leaves room for
    # peers that start level and converge (3 s at their default gains) and nothing for a wrong axis or sign.
    assert np.rad2deg(inclination_error_rad(q[-1], r_gs)) < 0.5
    # Heading: the magnetometer fixes it for the estimators that read it; the others keep their initial heading,
    # which limbkit's estimators take from the acc&mag estimate of the first sample.
    if name not in HEADING_NOT_FROM_FIELD:
        assert abs(np.rad2deg(heading_error_rad(q[-1], r_gs))) < 0.5


def test_without_a_magnetometer_the_inclination_is_still_recovered(name):
    if name in NEEDS_MAGNETOMETER:
        with pytest.raises((ValueError, TypeError)):
            run(name, *static_inputs(Rotation.identity(), 10)[:2], None)
        return
    r_gs = Rotation.from_euler("ZYX", STATIC_POSES_DEG["general"], degrees=True)
    gyr, acc, _ = static_inputs(r_gs, 300)
    q = run(name, gyr, acc, None)
    assert np.rad2deg(inclination_error_rad(q[-1], r_gs)) < 0.5


def test_a_constant_rate_about_up_is_integrated(name):
    """0.5 rad/s about G's z for 4 s, gravity and field consistent with the turn: the heading turns by 2 rad."""
    rate_rad_s, duration_s = 0.5, 4.0
    n = int(duration_s * FS_HZ) + 1
    t = np.arange(n) / FS_HZ
    start = Rotation.from_euler("ZYX", (10.0, 20.0, -15.0), degrees=True)
    truth = Rotation.from_rotvec(np.outer(rate_rad_s * t, [0.0, 0.0, 1.0])) * start
    # Body rate of R_GS(t) = Rz(w t) R0: omega_S = R_GS^T omega_G, constant in G.
    gyr = truth.inv().apply([0.0, 0.0, rate_rad_s])
    acc = truth.inv().apply(GRAVITY_G)
    mag = truth.inv().apply(FIELD_G)
    q = run(name, gyr, acc, mag)
    # 1 deg over a 115 deg turn: a filter that integrates with the wrong sign, axis or dt is off by tens of degrees.
    heading_err = np.rad2deg(heading_error_rad(q[-1], truth[-1]))
    assert abs(heading_err) < 1.0, f"{name}: heading {heading_err:.2f} deg off after a 2 rad turn"
    assert np.rad2deg(inclination_error_rad(q[-1], truth[-1])) < 0.5


def test_without_a_magnetometer_a_turn_about_up_is_integrated(name, request):
    """The same turn with gyroscope and accelerometer only: the heading must turn by rate x time from its start."""
    if name in NEEDS_MAGNETOMETER:
        pytest.skip(f"{name} needs a magnetometer")
    if name == "acc_mag":
        pytest.skip("acc_mag is stateless and reads no gyroscope: without a magnetometer it has no heading")
    if name == "imufusion":
        # Measured: imufusion 1.3.3 holds its 6D heading still during its 3 s initialisation (gain ramp), so a turn
        # made then is lost: 28.9 deg of 114.6 deg after 4 s. A limitation of the peer, kept visible here.
        request.applymarker(pytest.mark.xfail(strict=True, reason="imufusion freezes 6D heading while initialising"))
    rate_rad_s, duration_s = 0.5, 4.0
    t = np.arange(int(duration_s * FS_HZ) + 1) / FS_HZ
    truth = Rotation.from_rotvec(np.outer(rate_rad_s * t, [0.0, 0.0, 1.0])) * Rotation.from_euler(
        "ZYX", (10.0, 20.0, -15.0), degrees=True
    )
    q = run(name, truth.inv().apply([0.0, 0.0, rate_rad_s]), truth.inv().apply(GRAVITY_G), None)
    x_axis = frames.as_rotation(q).apply([1.0, 0.0, 0.0])
    turned = np.unwrap(np.arctan2(x_axis[:, 1], x_axis[:, 0]))
    # The heading of the x axis turns with the body about G's z at exactly the rate (a turn about the vertical).
    assert abs(np.rad2deg(turned[-1] - turned[0] - rate_rad_s * duration_s)) < 1.0


def test_the_output_is_one_unit_quaternion_per_sample(name):
    rng = np.random.default_rng(3)
    r_gs = Rotation.from_euler("ZYX", STATIC_POSES_DEG["general"], degrees=True)
    gyr, acc, mag = static_inputs(r_gs, 200)
    gyr = gyr + rng.normal(0.0, 0.01, gyr.shape)  # noise of a MEMS gyro, rad/s
    acc = acc + rng.normal(0.0, 0.05, acc.shape)  # m/s^2
    q = run(name, gyr, acc, mag)
    assert q.shape == (200, 4)
    assert q.dtype == np.float64
    assert np.all(np.isfinite(q))
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)


def test_a_lost_gyroscope_sample_is_bridged_and_reported(name):
    r_gs = Rotation.from_euler("ZYX", STATIC_POSES_DEG["roll 40"], degrees=True)
    gyr, acc, mag = static_inputs(r_gs, 200)
    gyr[50] = np.nan
    if name == "acc_mag":  # stateless: it never reads the gyroscope, so nothing is bridged
        q = run(name, gyr, acc, mag)
    else:
        with pytest.warns(InputQualityWarning, match="(?i)gyr"):
            q = estimator(name)(gyr, acc, mag, fs_hz=FS_HZ)
    assert np.all(np.isfinite(q))
    assert np.rad2deg(inclination_error_rad(q[-1], r_gs)) < 0.5


def test_the_same_input_gives_the_same_output(name):
    rng = np.random.default_rng(11)
    gyr = rng.normal(0.0, 0.3, (150, 3))
    acc = GRAVITY_G + rng.normal(0.0, 0.3, (150, 3))
    mag = FIELD_G + rng.normal(0.0, 0.02, (150, 3))
    np.testing.assert_array_equal(run(name, gyr, acc, mag), run(name, gyr, acc, mag))


def test_the_suite_names_only_registered_estimators():
    """A renamed estimator must not silently drop out of the special cases above."""
    assert set(PEER_MODULES) | HEADING_NOT_FROM_FIELD | NEEDS_MAGNETOMETER <= set(ESTIMATORS)
