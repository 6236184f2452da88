"""Functional alignment (limbkit.kinematics.flexion_axis_in_sensors, functional_hinge_alignment): a known elbow
flexion axis recovered from simulated angular rates with noise, the sign of flexion, the refusal of a movement
that does not excite the axis, and the full sensor-to-segment rotation without the nominal strap direction."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbkit import frames, kinematics

FS = 100.0


def _body_rates(q_gs: np.ndarray, fs_hz: float) -> np.ndarray:
    """Angular velocity in the sensor frame, from the orientation series (central differences of R^T dR)."""
    r = Rotation.from_quat(q_gs[:, [1, 2, 3, 0]])
    step = (r[:-1].inv() * r[1:]).as_rotvec() * fs_hz  # rate over each interval, sensor frame
    rates = np.empty((len(q_gs), 3))
    rates[1:-1] = 0.5 * (step[:-1] + step[1:])
    rates[0], rates[-1] = step[0], step[-1]
    return rates


def _arm(
    seed: int = 1, *, flexion_deg: float = 120.0, pronation_deg: float = 60.0, shoulder_deg: float = 40.0, n: int = 3000
):
    """Sensor orientations and rates of a two-segment arm with known mountings.

    Upper arm: a still hanging pose for 2 s, then shoulder flexion/abduction/rotation; elbow: flexion about the
    humerus's -y and pronation about the forearm's z, both from 0 in the pose."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    ramp = np.clip((t - 2.0) / 1.0, 0.0, 1.0)
    phase = 2 * np.pi * 0.25 * np.maximum(t - 2.0, 0.0)
    flex = np.radians(flexion_deg) * ramp * 0.5 * (1 - np.cos(phase))
    pron = np.radians(pronation_deg) * ramp * 0.5 * (1 - np.cos(phase + 0.7))
    shoulder = (
        np.radians(shoulder_deg)
        * ramp[:, None]
        * np.stack([np.sin(0.31 * phase), np.sin(0.23 * phase + 1.0), np.sin(0.17 * phase + 2.0)], axis=1)
    )
    q_gt = frames.quat_from_axis_angle([0, 0, 1], 0.6)
    r_t_upper = Rotation.from_rotvec(shoulder)
    r_upper_fore = Rotation.from_rotvec(np.outer(flex, kinematics.FLEXION_AXIS_SEGMENT)) * Rotation.from_rotvec(
        np.outer(pron, [0, 0, 1])
    )
    r_gt = Rotation.from_quat(q_gt[[1, 2, 3, 0]])
    mounts = {s: Rotation.random(random_state=int(rng.integers(1 << 30))) for s in ("upperarm", "forearm")}  # R_seg,S
    r_g_seg = {"upperarm": r_gt * r_t_upper, "forearm": r_gt * r_t_upper * r_upper_fore}
    q_gs = {s: frames.quat_canonical((r_g_seg[s] * mounts[s]).as_quat()[:, [3, 0, 1, 2]]) for s in mounts}
    gyr = {s: _body_rates(q, FS) + rng.normal(0, 0.01, (n, 3)) for s, q in q_gs.items()}  # 0.01 rad/s noise
    true_axis = {s: mounts[s].inv().apply(kinematics.FLEXION_AXIS_SEGMENT) for s in mounts}
    long_fore = mounts["forearm"].inv().apply([0, 0, 1.0])
    return t, q_gs, gyr, true_axis, long_fore, mounts, flex


def _angle_deg(a, b) -> float:
    return float(np.degrees(np.arccos(np.clip(np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))))


def test_known_axis_is_recovered_from_noisy_rates_with_pronation():
    t, q, gyr, true_axis, long_fore, _, flex = _arm()
    fit = kinematics.flexion_axis_in_sensors(
        gyr["upperarm"],
        gyr["forearm"],
        q["upperarm"],
        q["forearm"],
        forearm_axis_fore=long_fore,
        reference_index=100,
        name="synthetic",
    )
    assert fit.excited
    assert _angle_deg(fit.axis_upper, true_axis["upperarm"]) < 0.5
    assert _angle_deg(fit.axis_fore_reference, true_axis["forearm"]) < 0.5  # pronation 0 at the reference
    assert fit.hinge_fraction > 0.99
    # The flexion angle about the fitted axis is the true flexion (sign included: positive flexion).
    assert np.max(np.abs(fit.flexion_rad - flex)) < np.radians(0.5)
    assert abs(np.degrees(fit.flexion_range_rad) - 120.0) < 3.0


def test_pronation_biases_the_fit_when_the_forearm_axis_is_not_given():
    """Without removing the rotation about the forearm's long axis, coupled pronation pulls the principal direction
    off the flexion axis: the reason the pipeline gives the long axis."""
    _, q, gyr, true_axis, long_fore, _, _ = _arm(pronation_deg=80.0)
    plain = kinematics.flexion_axis_in_sensors(
        gyr["upperarm"], gyr["forearm"], q["upperarm"], q["forearm"], reference_index=100, require=False
    )
    full = kinematics.flexion_axis_in_sensors(
        gyr["upperarm"], gyr["forearm"], q["upperarm"], q["forearm"], forearm_axis_fore=long_fore, reference_index=100
    )
    assert (
        _angle_deg(full.axis_upper, true_axis["upperarm"]) < 0.5 < _angle_deg(plain.axis_upper, true_axis["upperarm"])
    )


def test_pure_hinge_needs_no_forearm_axis():
    _, q, gyr, true_axis, _, _, _ = _arm(seed=3, pronation_deg=0.0)
    fit = kinematics.flexion_axis_in_sensors(
        gyr["upperarm"], gyr["forearm"], q["upperarm"], q["forearm"], reference_index=100
    )
    assert _angle_deg(fit.axis_upper, true_axis["upperarm"]) < 0.5


def test_a_movement_without_elbow_flexion_is_refused_with_its_name():
    _, q, gyr, _, long_fore, _, _ = _arm(seed=2, flexion_deg=0.0, pronation_deg=0.0, shoulder_deg=90.0)
    with pytest.raises(kinematics.HingeAxisError, match=r"sub-01_task-abduction mtxjoints \(mtx1.*flexion range"):
        kinematics.flexion_axis_in_sensors(
            gyr["upperarm"],
            gyr["forearm"],
            q["upperarm"],
            q["forearm"],
            forearm_axis_fore=long_fore,
            reference_index=100,
            name="sub-01_task-abduction mtxjoints (mtx1 upper arm, mtx2 forearm)",
        )
    fit = kinematics.flexion_axis_in_sensors(
        gyr["upperarm"],
        gyr["forearm"],
        q["upperarm"],
        q["forearm"],
        forearm_axis_fore=long_fore,
        reference_index=100,
        require=False,
    )
    assert not fit.excited and np.degrees(fit.flexion_range_rad) < 5.0


def test_small_flexion_is_refused():
    _, q, gyr, _, long_fore, _, _ = _arm(seed=4, flexion_deg=10.0)
    with pytest.raises(kinematics.HingeAxisError, match="needs 30"):
        kinematics.flexion_axis_in_sensors(
            gyr["upperarm"],
            gyr["forearm"],
            q["upperarm"],
            q["forearm"],
            forearm_axis_fore=long_fore,
            reference_index=100,
        )


def test_bad_input_is_named():
    _, q, gyr, _, _, _, _ = _arm(n=400)
    with pytest.raises(ValueError, match="same samples"):
        kinematics.flexion_axis_in_sensors(gyr["upperarm"][:-1], gyr["forearm"], q["upperarm"], q["forearm"])
    with pytest.raises(ValueError, match="reference_index 999"):
        kinematics.flexion_axis_in_sensors(
            gyr["upperarm"], gyr["forearm"], q["upperarm"], q["forearm"], reference_index=999
        )
    with pytest.raises(ValueError, match="forearm_axis_fore"):
        kinematics.flexion_axis_in_sensors(
            gyr["upperarm"], gyr["forearm"], q["upperarm"], q["forearm"], forearm_axis_fore=[0, 0, 0]
        )


def test_functional_alignment_recovers_the_mounting_whatever_the_nominal_strap():
    """Segment z from gravity in the still pose, y from the flexion axis: the full R_S,segment of both sensors,
    while the nominal mounting given is wrong by 90 deg about the segment axis."""
    t, q, gyr, _, long_fore, mounts, _ = _arm(seed=5)
    fit = kinematics.flexion_axis_in_sensors(
        gyr["upperarm"], gyr["forearm"], q["upperarm"], q["forearm"], forearm_axis_fore=long_fore, reference_index=150
    )
    rest = t < 1.5
    wrong = {
        s: frames.quat_multiply(frames.quat_from_axis_angle([0, 0, 1], np.pi / 2), mounts[s].as_quat()[[3, 0, 1, 2]])
        for s in mounts
    }
    alignment = kinematics.functional_hinge_alignment({s: q[s][rest] for s in q}, fit, wrong)
    assert alignment.mode == "functional"
    for segment in ("upperarm", "forearm"):
        true_s_seg = mounts[segment].inv().as_quat()[[3, 0, 1, 2]]
        error = np.degrees(frames.angle_between_quats(alignment.q_sensor_segment[segment], true_s_seg))
        assert error < 0.5, (segment, error)
    assert np.degrees(alignment.heading_spread_rad) < 0.5
    # The trunk heading of the arm (0.6 rad) is found too, so the segment orientations in T are the true ones.
    assert abs(np.degrees(frames.wrap_angle(2 * np.arctan2(alignment.q_gt[3], alignment.q_gt[0]) - 0.6))) < 0.5


def test_functional_alignment_needs_both_segments():
    _, q, gyr, _, long_fore, _, _ = _arm(n=600)
    fit = kinematics.flexion_axis_in_sensors(
        gyr["upperarm"],
        gyr["forearm"],
        q["upperarm"],
        q["forearm"],
        forearm_axis_fore=long_fore,
        reference_index=50,
        require=False,
    )
    with pytest.raises(ValueError, match="missing \\['forearm'\\]"):
        kinematics.functional_hinge_alignment({"upperarm": q["upperarm"][:100]}, fit)


def test_relative_angular_velocity_gives_nan_on_lost_rows_and_counts_them():
    rng = np.random.default_rng(7)
    n = 50
    q_u = frames.quat_from_rotation(Rotation.random(n, random_state=rng))
    q_f = frames.quat_from_rotation(Rotation.random(n, random_state=rng))
    w_fore_true = rng.normal(size=(n, 3))
    # the upper arm turns with the forearm's rate expressed in its own frame: no relative rotation at all
    r_uf = Rotation.from_quat(frames.quat_multiply(frames.quat_conjugate(q_u), q_f)[:, [1, 2, 3, 0]])
    g_u = r_uf.apply(w_fore_true)
    g_f = w_fore_true.copy()
    q_u[3] = np.nan
    g_f[10, 1] = np.nan
    q_f[20, 0] = np.inf
    w_upper, w_fore, lost = kinematics.relative_angular_velocity(g_u, g_f, q_u, q_f, return_lost=True)
    bad = np.zeros(n, bool)
    bad[[3, 10, 20]] = True
    assert lost == 3
    assert np.all(np.isnan(w_upper[bad])) and np.all(np.isnan(w_fore[bad]))
    np.testing.assert_allclose(w_upper[~bad], 0.0, atol=1e-12)
    np.testing.assert_allclose(w_fore[~bad], 0.0, atol=1e-12)
    assert len(kinematics.relative_angular_velocity(g_u, g_f, q_u, q_f)) == 2
