"""Hinge-axis estimation from raw gyro and accelerometer data (limbkit.kinematics.estimate_hinge_axis): known axes
of a simulated rigid two-segment hinge recovered in both sensor frames, the relative sign from gravity, honest
uncertainties, lost samples, the warning on a motion that does not excite the axis, and the qmt peer."""

from __future__ import annotations

import contextlib
import io
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbkit import kinematics
from limbkit.kinematics import JointAxisEstimate, JointAxisWarning, estimate_hinge_axis

FS = 100.0
GRAVITY = 9.81


def _sum_of_sines(rng, t, amplitude, terms=4):
    """(N, 3) smooth random signal: a few sinusoids of 0.15-0.8 Hz per component, RMS about ``amplitude``."""
    out = np.zeros((len(t), 3))
    for _ in range(terms):
        freq = rng.uniform(0.15, 0.8, size=3)
        phase = rng.uniform(0.0, 2 * np.pi, size=3)
        out += rng.normal(size=3) * np.sin(2 * np.pi * freq * t[:, None] + phase)
    return amplitude * out / np.sqrt(terms)


def _body_rates(r: Rotation) -> np.ndarray:
    """Angular velocity in the rotating frame, from an orientation series (central differences)."""
    step = (r[:-1].inv() * r[1:]).as_rotvec() * FS
    rates = np.empty((len(r), 3))
    rates[1:-1] = 0.5 * (step[:-1] + step[1:])
    rates[0], rates[-1] = step[0], step[-1]
    return rates


def _random_unit(rng) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _hinge(
    seed=0,
    *,
    n=1500,
    hinge_axis=(0.0, 1.0, 0.0),
    proximal="random",
    proximal_rad_s=1.0,
    gyro_noise=0.0,
    gyro_bias=0.0,
    acc_noise=0.0,
):
    """A rigid two-segment hinge: segment 1 turns about its fixed proximal end (shoulder at the origin), segment 2
    about the hinge axis ``j`` (segment axes; the segment frames coincide at zero hinge angle) at 0.3 m. Each
    sensor has a random mounting ``R_seg,S``: ``g1 = R_S,seg1 w1``, ``g2 = R_S,seg2 (R_seg2,seg1 w1 + thetadot j)``,
    the specific force that of the sensor's point (lever arms of 12-15 cm) plus gravity.

    proximal: "random" (smooth 3-D rotation), "about_axis" (segment 1 turns about the hinge axis only),
    "horizontal" (yaw about the vertical and pitch about the axis: the axis stays horizontal).
    """
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    j = np.asarray(hinge_axis, dtype=float)
    j = j / np.linalg.norm(j)
    r_seg1_s1 = Rotation.random(random_state=int(rng.integers(1 << 31)))
    r_seg2_s2 = Rotation.random(random_state=int(rng.integers(1 << 31)))
    freq = rng.uniform(0.2, 0.6, size=3)
    phase = rng.uniform(0.0, 2 * np.pi, size=3)
    theta = 0.8 * np.sum(np.sin(2 * np.pi * freq * t[:, None] + phase), axis=1) / np.sqrt(3)
    theta_rate = 0.8 * np.sum(2 * np.pi * freq * np.cos(2 * np.pi * freq * t[:, None] + phase), axis=1) / np.sqrt(3)
    if proximal == "horizontal":
        up = np.array([0.0, 0.0, 1.0])
        j = j - (j @ up) * up
        j /= np.linalg.norm(j)
        yaw = 0.8 * np.sin(2 * np.pi * 0.3 * t) + 0.5 * np.sin(2 * np.pi * 0.55 * t + 1.0)
        pitch = 0.7 * np.sin(2 * np.pi * 0.4 * t + 0.3) + 0.4 * np.sin(2 * np.pi * 0.7 * t)
        r_g1 = Rotation.from_rotvec(yaw[:, None] * up) * Rotation.from_rotvec(pitch[:, None] * j)
    else:
        w = _sum_of_sines(rng, t, proximal_rad_s)
        if proximal == "about_axis":
            w = w[:, :1] * j
        steps = Rotation.from_rotvec(0.5 * (w[:-1] + w[1:]) / FS)
        rots = [Rotation.identity()]
        for step in steps:
            rots.append(rots[-1] * step)
        r_g1 = Rotation.concatenate(rots)
    r_seg1_seg2 = Rotation.from_rotvec(theta[:, None] * j)
    r_g2 = r_g1 * r_seg1_seg2
    w1 = _body_rates(r_g1)
    w2 = r_seg1_seg2.inv().apply(w1) + theta_rate[:, None] * j
    elbow = r_g1.apply([0.0, 0.0, -0.30])
    p1 = r_g1.apply([0.03, 0.02, -0.15])
    p2 = elbow + r_g2.apply([0.02, -0.03, -0.12])

    def specific_force(p, r):
        acc = np.gradient(np.gradient(p, 1 / FS, axis=0), 1 / FS, axis=0)
        return r.inv().apply(acc + np.array([0.0, 0.0, GRAVITY]))

    g1, g2 = r_seg1_s1.inv().apply(w1), r_seg2_s2.inv().apply(w2)
    a1 = r_seg1_s1.inv().apply(specific_force(p1, r_g1))
    a2 = r_seg2_s2.inv().apply(specific_force(p2, r_g2))
    g1 = g1 + gyro_noise * rng.normal(size=g1.shape) + gyro_bias * _random_unit(rng)
    g2 = g2 + gyro_noise * rng.normal(size=g2.shape) + gyro_bias * _random_unit(rng)
    a1 = a1 + acc_noise * rng.normal(size=a1.shape)
    a2 = a2 + acc_noise * rng.normal(size=a2.shape)
    return {
        "gyr_1": g1,
        "gyr_2": g2,
        "acc_1": a1,
        "acc_2": a2,
        "axis_1": r_seg1_s1.inv().apply(j),
        "axis_2": r_seg2_s2.inv().apply(j),
    }


def _errors_deg(est: JointAxisEstimate, data) -> tuple[float, float]:
    """Angle of each estimated axis from the truth (deg), the overall sign taken from axis 1 and the relative sign
    as estimated: a wrong relative sign shows as an error near 180 deg on axis 2."""
    sign = np.sign(est.axis_1 @ data["axis_1"])
    return tuple(
        float(np.degrees(np.arccos(np.clip(est_axis @ (sign * true_axis), -1.0, 1.0))))
        for est_axis, true_axis in ((est.axis_1, data["axis_1"]), (est.axis_2, data["axis_2"]))
    )


def _fit(data, **kwargs) -> JointAxisEstimate:
    return estimate_hinge_axis(data["gyr_1"], data["gyr_2"], data["acc_1"], data["acc_2"], fs_hz=FS, **kwargs)


def test_public_names_exported():
    for name in ("estimate_hinge_axis", "JointAxisEstimate", "JointAxisWarning"):
        assert name in kinematics.__all__


@pytest.mark.parametrize("hinge_axis", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)])
def test_noise_free_axes_recovered_with_relative_sign(hinge_axis):
    data = _hinge(11, hinge_axis=hinge_axis)
    with warnings.catch_warnings():
        warnings.simplefilter("error", JointAxisWarning)
        est = _fit(data)
    err_1, err_2 = _errors_deg(est, data)
    assert err_1 < 0.01 and err_2 < 0.01, (err_1, err_2)
    assert est.sign_resolved and est.excited, est.reason
    assert est.lost_samples == 0 and est.samples_used > 1000
    assert abs(np.linalg.norm(est.axis_1) - 1) < 1e-12 and abs(np.linalg.norm(est.axis_2) - 1) < 1e-12
    assert est.residual_rms_rad_s < 1e-9


def test_noisy_biased_gyro_errors_and_honest_uncertainty():
    """Gyro white noise 0.01 rad/s and an offset of 0.01 rad/s per sensor, 20 seeds: every axis within 2 deg, and
    the error / reported std ratio of order 1 (for a 2-D Gaussian error and std = sqrt(trace) its 90th percentile
    is 1.5). The offset is declared (gyro_bias_rad_s) so that the std covers it."""
    errors, ratios = [], []
    for seed in range(20):
        data = _hinge(100 + seed, n=1000, gyro_noise=0.01, gyro_bias=0.01, acc_noise=0.1)
        est = _fit(data, gyro_bias_rad_s=0.01)
        assert est.excited and est.sign_resolved, est.reason
        err = _errors_deg(est, data)
        errors += err
        ratios += [err[0] / np.degrees(est.std_rad_1), err[1] / np.degrees(est.std_rad_2)]
    assert max(errors) < 2.0, max(errors)
    assert np.percentile(ratios, 90) < 3.0, np.percentile(ratios, 90)
    assert np.percentile(ratios, 50) > 0.3, np.percentile(ratios, 50)  # not absurdly pessimistic either


def test_white_noise_uncertainty_from_residuals_is_honest():
    """White gyro noise only, std from the residuals alone (no offset declared): 30 noise draws on one motion, the
    RMS angular error within 30 % of the mean reported std."""
    data = _hinge(105, n=1000)
    rng = np.random.default_rng(5)
    errors, stds = [], []
    for _ in range(30):
        noisy = dict(data)
        noisy["gyr_1"] = data["gyr_1"] + 0.01 * rng.normal(size=data["gyr_1"].shape)
        noisy["gyr_2"] = data["gyr_2"] + 0.01 * rng.normal(size=data["gyr_2"].shape)
        est = _fit(noisy, initial_axes=[data["axis_1"], data["axis_2"]], gyro_bias_rad_s=0.0)
        errors.append(_errors_deg(est, data))
        stds.append(np.degrees([est.std_rad_1, est.std_rad_2]))
    ratio = np.sqrt(np.mean(np.square(errors), axis=0)) / np.mean(stds, axis=0)
    assert np.all((ratio > 0.7) & (ratio < 1.3)), ratio


def test_lost_samples_counted_and_tolerated():
    data = _hinge(7, gyro_noise=0.01)
    rng = np.random.default_rng(0)
    rows = rng.choice(len(data["gyr_1"]), size=75, replace=False)  # 5 %
    gyr_1, acc_2 = data["gyr_1"].copy(), data["acc_2"].copy()
    gyr_1[rows[:40]] = np.nan
    acc_2[rows[40:], 1] = np.nan
    est = estimate_hinge_axis(gyr_1, data["gyr_2"], data["acc_1"], acc_2, fs_hz=FS)
    assert est.lost_samples == 75
    assert est.samples_used <= len(gyr_1) - 75
    assert max(_errors_deg(est, data)) < 0.5
    assert est.sign_resolved and est.excited


def test_all_lost_gives_nan_not_an_exception():
    data = _hinge(7, n=200)
    gyr_1 = np.full_like(data["gyr_1"], np.nan)
    with pytest.warns(JointAxisWarning):
        est = estimate_hinge_axis(gyr_1, data["gyr_2"], fs_hz=FS)
    assert np.all(np.isnan(est.axis_1)) and np.all(np.isnan(est.axis_2))
    assert est.lost_samples == 200 and est.samples_used == 0 and not est.excited


def test_without_accelerometers_the_relative_sign_is_not_resolved():
    data = _hinge(12)
    est = estimate_hinge_axis(data["gyr_1"], data["gyr_2"], fs_hz=FS)
    unsigned = [
        np.degrees(np.arccos(min(abs(est.axis_1 @ data["axis_1"]), 1.0))),
        np.degrees(np.arccos(min(abs(est.axis_2 @ data["axis_2"]), 1.0))),
    ]
    assert max(unsigned) < 0.01
    assert not est.sign_resolved and est.excited and np.isnan(est.sign_agreement)


def test_horizontal_axis_leaves_the_sign_unresolved():
    data = _hinge(4, proximal="horizontal", gyro_noise=0.01, acc_noise=0.1)
    with pytest.warns(JointAxisWarning, match="NOT resolved"):
        est = _fit(data)
    assert est.excited and not est.sign_resolved
    assert est.axis_gravity_rms_m_s2 < 1.0
    unsigned = [
        np.degrees(np.arccos(min(abs(est.axis_1 @ data["axis_1"]), 1.0))),
        np.degrees(np.arccos(min(abs(est.axis_2 @ data["axis_2"]), 1.0))),
    ]
    assert max(unsigned) < 0.5


@pytest.mark.parametrize("gyro_noise", [0.0, 0.01])
def test_rotation_about_the_axis_only_is_not_excited(gyro_noise):
    data = _hinge(3, proximal="about_axis", gyro_noise=gyro_noise)
    with pytest.warns(JointAxisWarning, match="not excited"):
        est = _fit(data)
    assert not est.excited
    assert max(est.perpendicular_rate_rad_s) < 0.05


def test_still_proximal_segment_is_not_excited():
    """Only the hinge moves: the proximal sensor sees noise only, its axis is undetermined."""
    data = _hinge(5, proximal_rad_s=0.0, gyro_noise=0.01)
    with pytest.warns(JointAxisWarning, match="not excited"):
        est = _fit(data)
    assert not est.excited and est.std_rad_1 > np.radians(2.0)


def test_accelerometer_residual_option():
    """Olsson's second residual at qmt's relative weight (1/50): the lever arms bias it, the robust loss keeps the
    noise-free fit on the gyro constraint's exact solution."""
    data = _hinge(12)
    est = _fit(data, acc_weight=0.02)
    assert "accelerometer" in est.method
    assert max(_errors_deg(est, data)) < 0.01
    with pytest.raises(ValueError, match="acc_weight"):
        _fit(data, acc_weight=-1.0)


def test_overall_sign_conventions():
    data = _hinge(13)
    est = _fit(data)
    assert est.axis_1[np.argmax(np.abs(est.axis_1))] > 0
    reference = -est.axis_1 + 0.3 * _random_unit(np.random.default_rng(1))
    flipped = _fit(data, sign_reference=reference)
    assert flipped.axis_1 @ reference > 0
    np.testing.assert_allclose(flipped.axis_1, -est.axis_1, atol=1e-9)
    np.testing.assert_allclose(flipped.axis_2, -est.axis_2, atol=1e-9)


def test_deterministic_and_initial_axes():
    data = _hinge(14, gyro_noise=0.01)
    first, second = _fit(data), _fit(data)
    np.testing.assert_array_equal(first.axis_1, second.axis_1)
    np.testing.assert_array_equal(first.axis_2, second.axis_2)
    started = _fit(data, initial_axes=[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    assert "1 start pairs" in started.method
    assert max(_errors_deg(started, data)) < 0.5 or started.residual_rms_rad_s > first.residual_rms_rad_s


def test_bad_input_raises_naming_the_argument():
    data = _hinge(15, n=100)
    g1, g2, a1 = data["gyr_1"], data["gyr_2"], data["acc_1"]
    with pytest.raises(ValueError, match="gyr_2"):
        estimate_hinge_axis(g1, g2[:50], fs_hz=FS)
    with pytest.raises(ValueError, match="gyr_1"):
        estimate_hinge_axis(g1[:, :2], g2, fs_hz=FS)
    with pytest.raises(ValueError, match="acc_1 and acc_2"):
        estimate_hinge_axis(g1, g2, a1, fs_hz=FS)
    with pytest.raises(ValueError, match="sign_reference"):
        estimate_hinge_axis(g1, g2, fs_hz=FS, sign_reference=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="initial_axes"):
        estimate_hinge_axis(g1, g2, fs_hz=FS, initial_axes=[1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="fs_hz"):
        estimate_hinge_axis(g1, g2, fs_hz=0.0)


def test_agrees_with_qmt_olsson_peer():
    """qmt's port of Olsson et al. 2020 (gyro and accelerometer residuals, Gauss-Newton) on the same data: the axes
    agree up to sign within 1.5 deg, and both are within 1 deg of the truth."""
    qmt = pytest.importorskip("qmt")
    for seed, hinge_axis in enumerate([(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]):
        data = _hinge(400 + seed, hinge_axis=hinge_axis, gyro_noise=0.01, gyro_bias=0.01, acc_noise=0.1)
        ours = _fit(data)
        with contextlib.redirect_stdout(io.StringIO()):  # qmt prints its Gauss-Newton steps
            peer_1, peer_2 = qmt.jointAxisEstHingeOlsson(data["acc_1"], data["acc_2"], data["gyr_1"], data["gyr_2"])
        peer_1, peer_2 = np.ravel(peer_1), np.ravel(peer_2)
        for mine, theirs, truth in ((ours.axis_1, peer_1, data["axis_1"]), (ours.axis_2, peer_2, data["axis_2"])):
            assert np.degrees(np.arccos(min(abs(mine @ theirs), 1.0))) < 1.5
            assert np.degrees(np.arccos(min(abs(theirs @ truth), 1.0))) < 1.0
        assert max(_errors_deg(ours, data)) < 1.0


def _worse_axis_error_deg(est: JointAxisEstimate, recording) -> float:
    errors = [
        np.degrees(np.arccos(np.clip(abs(axis @ truth), 0.0, 1.0)))
        for axis, truth in zip((est.axis_1, est.axis_2), recording.joint_axes_sensor, strict=True)
    ]
    return float(max(errors))


def test_lowpass_recovers_the_axis_through_soft_tissue_without_hurting_rigid_mounts():
    from limbkit.kinematics.joint_axis import SOFT_TISSUE_LOWPASS_HZ
    from limbkit.sim.joint_chain import simulate_hinge_chain

    errors = {}
    for tissue in (0.0, 2.0):
        recording = simulate_hinge_chain(0, soft_tissue_deg=tissue, lost_sample_fraction=0.01)
        for cutoff in (None, SOFT_TISSUE_LOWPASS_HZ):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", JointAxisWarning)
                est = estimate_hinge_axis(
                    *recording.gyr_rad_s,
                    *recording.acc_mps2,
                    fs_hz=recording.fs_hz,
                    sign_reference=recording.joint_axes_sensor[0],
                    lowpass_hz=cutoff,
                )
            assert est.lost_samples == int((recording.lost[0] | recording.lost[1]).sum()) > 0
            errors[tissue, cutoff] = _worse_axis_error_deg(est, recording)
    # measured: rigid 0.03 / 0.06 deg, 2 deg of soft tissue 6.47 / 3.75 deg
    assert errors[0.0, SOFT_TISSUE_LOWPASS_HZ] < errors[0.0, None] + 0.1
    assert errors[2.0, SOFT_TISSUE_LOWPASS_HZ] < 5.0 < errors[2.0, None]


def test_lowpass_is_refused_when_not_a_positive_cutoff_and_a_no_op_above_nyquist():
    data = _hinge(11)
    with pytest.raises(ValueError, match="lowpass_hz"):
        _fit(data, lowpass_hz=0.0)
    unfiltered = _fit(data, lowpass_hz=None)
    above_nyquist = _fit(data, lowpass_hz=FS)
    np.testing.assert_allclose(above_nyquist.axis_1, unfiltered.axis_1)
    np.testing.assert_allclose(above_nyquist.axis_2, unfiltered.axis_2)
