"""Sensor-to-segment calibration (limbkit.kinematics.segment_calibration): a pose's ISB angles inverted exactly,
random strap misalignments recovered from a non-straight known pose (shared, trunk-given and 6D headings), and the
functional frames from simulated flexion-extension and pronation-supination with gyro noise."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbkit import frames, kinematics

FS = 100.0
DEG = np.pi / 180.0
# Nominal mounting R_segment,S: sensor x along the segment towards the distal joint, sensor z anterior.
NOMINAL = Rotation.from_matrix(np.column_stack([[0, 0, -1.0], [0, 1.0, 0], [1.0, 0, 0]]))


def _q(rotation: Rotation) -> np.ndarray:
    return frames.quat_from_rotation(rotation)


def _r(q) -> Rotation:
    return frames.as_rotation(q)


def _mounts(seed: int) -> dict[str, Rotation]:
    """True R_segment,S: the nominal mount turned 5-10 deg about a random axis (the strap's misalignment)."""
    rng = np.random.default_rng(seed)
    mounts = {}
    for segment in ("upperarm", "forearm"):
        axis = rng.normal(size=3)
        tilt = Rotation.from_rotvec(axis / np.linalg.norm(axis) * rng.uniform(5.0, 10.0) * DEG)
        mounts[segment] = tilt * NOMINAL
    return mounts


def _sensors(q_t: dict, mounts: dict, r_gt: Rotation) -> dict[str, np.ndarray]:
    """R_GS = R_GT R_T,segment R_segment,S for each segment."""
    return {s: _q(r_gt * _r(q_t[s]) * mounts[s]) for s in mounts}


def _noisy_window(q: np.ndarray, n: int, sd_deg: float, rng) -> np.ndarray:
    """n samples of a static orientation, each turned by a random small rotation (sd per axis)."""
    jitter = Rotation.from_rotvec(rng.normal(0.0, sd_deg * DEG, (n, 3)))
    return _q(_r(q) * jitter)


def _body_rates(q_gs: np.ndarray, fs_hz: float) -> np.ndarray:
    """Angular velocity in the sensor frame, from the orientation series (central differences)."""
    r = _r(q_gs)
    step = (r[:-1].inv() * r[1:]).as_rotvec() * fs_hz
    rates = np.empty((len(q_gs), 3))
    rates[1:-1] = 0.5 * (step[:-1] + step[1:])
    rates[0], rates[-1] = step[0], step[-1]
    return rates


def _worst_deg(a, b) -> float:
    """Largest angle (deg) between two orientation series; scipy's magnitude keeps 1e-12 precision near zero."""
    return float(np.degrees(np.max((_r(a).inv() * _r(b)).magnitude())))


def _angle_deg(a, b) -> float:
    return float(np.degrees(np.arccos(np.clip(abs(np.dot(a, b)) / np.linalg.norm(a) / np.linalg.norm(b), 0, 1))))


# --- ISB angles -> segment orientations ----------------------------------------------------------------------


@pytest.mark.parametrize("side", ["right", "left"])
def test_pose_orientations_invert_the_isb_angles(side):
    rng = np.random.default_rng(11)
    n = 200
    plane, axial, flexion, pronation = rng.uniform(-3.1, 3.1, (4, n))
    elevation = rng.uniform(0.05, 3.09, n)
    carrying = rng.uniform(-1.4, 1.4, n)
    q_upper, q_fore = kinematics.arm_pose_orientations(plane, elevation, axial, flexion, carrying, pronation, side=side)
    shoulder = kinematics.shoulder_angles(q_upper, side=side)
    elbow = kinematics.elbow_angles(q_upper, q_fore, side=side)
    for got, want in (
        (shoulder.plane_of_elevation_rad, plane),
        (shoulder.elevation_rad, elevation),
        (shoulder.axial_rotation_rad, axial),
        (elbow.flexion_rad, flexion),
        (elbow.carrying_angle_rad, carrying),
        (elbow.pronation_rad, pronation),
    ):
        assert np.max(np.abs(frames.wrap_angle(got - want))) < 1e-9
    # And the other way round: any orientations, through the angles and back (gimbal lock included).
    r_upper, r_fore = Rotation.random(n, random_state=3), Rotation.random(n, random_state=4)
    r_upper = Rotation.concatenate([r_upper, Rotation.from_rotvec([0, 0, 0.7])])  # hanging, rotated: elevation 0
    r_fore = Rotation.concatenate([r_fore, Rotation.from_rotvec([0, -0.5, 0])])
    s = kinematics.shoulder_angles(_q(r_upper), side=side)
    e = kinematics.elbow_angles(_q(r_upper), _q(r_fore), side=side)
    back_upper, back_fore = kinematics.arm_pose_orientations(
        s.plane_of_elevation_rad,
        s.elevation_rad,
        s.axial_rotation_rad,
        e.flexion_rad,
        e.carrying_angle_rad,
        e.pronation_rad,
        side=side,
    )
    assert _worst_deg(back_upper, _q(r_upper)) < 1e-6 and _worst_deg(back_fore, _q(r_fore)) < 1e-6


def test_pose_orientations_of_hand_made_poses_and_nan():
    hanging_upper, hanging_fore = kinematics.arm_pose_orientations(0.0, 0.0, 0.0, 0.0)
    assert _worst_deg(hanging_upper, [1, 0, 0, 0]) < 1e-12 and _worst_deg(hanging_fore, [1, 0, 0, 0]) < 1e-12
    # Forward flexion 90 deg (plane 90), elbow flexed 90: the upper arm points forward, the forearm up.
    q_upper, q_fore = kinematics.arm_pose_orientations(np.pi / 2, np.pi / 2, -np.pi / 2, np.pi / 2)
    distal_upper = frames.rotate_to_global(q_upper, kinematics.SEGMENT_AXIS)
    distal_fore = frames.rotate_to_global(q_fore, kinematics.SEGMENT_AXIS)
    assert np.allclose(distal_upper, [1, 0, 0], atol=1e-12) and np.allclose(distal_fore, [0, 0, 1], atol=1e-12)
    q_upper, q_fore = kinematics.arm_pose_orientations([0.1, np.nan], 0.3, 0.0, [0.2, 0.4])
    assert np.all(np.isfinite(q_upper[0])) and np.all(np.isnan(q_upper[1])) and np.all(np.isnan(q_fore[1]))
    with pytest.raises(ValueError, match="side must be"):
        kinematics.arm_pose_orientations(0, 0, 0, 0, side="middle")
    with pytest.raises(ValueError, match="one length"):
        kinematics.arm_pose_orientations([0, 1], [0, 1, 2], 0, 0)


# --- known pose ------------------------------------------------------------------------------------------------

POSE_DEG = {"plane": 30.0, "elevation": 20.0, "axial": 10.0, "flexion": 45.0, "carrying": 0.0, "pronation": 15.0}


def _pose(**changes) -> dict[str, np.ndarray]:
    angles = {**POSE_DEG, **changes}
    q_upper, q_fore = kinematics.arm_pose_orientations(*(np.radians(angles[k]) for k in POSE_DEG))
    return {"upperarm": q_upper, "forearm": q_fore}


def _movement(seed: int, n: int = 60) -> dict[str, np.ndarray]:
    """Random arm poses in T (the segment orientations the calibration must give back)."""
    rng = np.random.default_rng(seed)
    q_upper, q_fore = kinematics.arm_pose_orientations(
        rng.uniform(-1.5, 2.5, n),
        rng.uniform(0.0, 2.0, n),
        rng.uniform(-1.0, 1.0, n),
        rng.uniform(0.0, 2.4, n),
        0.0,
        rng.uniform(-1.2, 1.2, n),
    )
    return {"upperarm": q_upper, "forearm": q_fore}


def _recovered_error_deg(alignment, q_gs_moving: dict, q_t_moving: dict) -> float:
    worst = 0.0
    for s in ("upperarm", "forearm"):
        q_t = kinematics.segment_orientations(q_gs_moving[s], alignment.q_sensor_segment[s], alignment.trunk_of(s))
        worst = max(worst, _worst_deg(q_t, q_t_moving[s]))
    return worst


def _flexion_axes(pose: dict, mounts: dict) -> dict[str, np.ndarray]:
    """The true flexion axis in each sensor's frame in the pose."""
    hinge_t = frames.rotate_to_global(pose["upperarm"], kinematics.FLEXION_AXIS_SEGMENT)
    return {s: (_r(pose[s]) * mounts[s]).inv().apply(hinge_t) for s in mounts}


def test_known_flexed_pose_recovers_the_segments_with_the_trunk_given():
    mounts = _mounts(1)
    r_gt = Rotation.from_euler("ZYX", [50.0, 4.0, -3.0], degrees=True)  # a trunk sensor, slightly leaning
    pose, moving = _pose(), _movement(2)
    static = _sensors(pose, mounts, r_gt)
    q_gs_moving = _sensors(moving, mounts, r_gt)
    exact = kinematics.known_pose_alignment(
        static["upperarm"], static["forearm"], pose["upperarm"], pose["forearm"], q_gt=_q(r_gt)
    )
    assert exact.mode == "known_pose" and exact.samples == {"upperarm": 1, "forearm": 1}
    for s in mounts:
        assert _worst_deg(exact.q_sensor_segment[s], _q(mounts[s].inv())) < 1e-9
    assert _recovered_error_deg(exact, q_gs_moving, moving) < 1e-9
    # 300 noisy samples per sensor (0.5 deg per axis), two of them lost: the average is still within 0.5 deg.
    rng = np.random.default_rng(3)
    window = {s: _noisy_window(static[s], 300, 0.5, rng) for s in static}
    window["forearm"][[5, 77]] = np.nan
    noisy = kinematics.known_pose_alignment(
        window["upperarm"], window["forearm"], pose["upperarm"], pose["forearm"], q_gt=_q(r_gt)
    )
    assert noisy.samples_lost == {"upperarm": 0, "forearm": 2} and noisy.samples["forearm"] == 298
    assert _recovered_error_deg(noisy, q_gs_moving, moving) < 0.5


def test_known_flexed_pose_finds_the_trunk_heading_from_the_flexion_axis():
    mounts = _mounts(4)
    r_gt = Rotation.from_rotvec([0, 0, 1.1])
    pose, moving = _pose(), _movement(5)
    static = _sensors(pose, mounts, r_gt)
    axes = _flexion_axes(pose, mounts)
    alignment = kinematics.known_pose_alignment(
        static["upperarm"],
        static["forearm"],
        pose["upperarm"],
        pose["forearm"],
        flexion_axis_upper=axes["upperarm"],
        flexion_axis_fore=axes["forearm"],
    )
    assert _worst_deg(alignment.q_gt, _q(r_gt)) < 1e-9 and alignment.heading_spread_rad < 1e-9
    assert max(alignment.residual_rad.values()) < 1e-9
    assert _recovered_error_deg(alignment, _sensors(moving, mounts, r_gt), moving) < 1e-9
    with pytest.raises(ValueError, match="trunk heading is unknown"):
        kinematics.known_pose_alignment(static["upperarm"], static["forearm"], pose["upperarm"], pose["forearm"])


def test_known_pose_with_6d_headings_fixes_each_sensor_by_its_flexion_axis():
    """Each sensor's 6D orientation carries its own heading offset: only its inclination is used, and its rotation
    about the vertical comes from the flexion axis; the segment orientations in T are then the true ones."""
    mounts = _mounts(6)
    r_gt = Rotation.from_rotvec([0, 0, -0.4])
    pose, moving = _pose(), _movement(7)
    offsets = {"upperarm": Rotation.from_rotvec([0, 0, 1.3]), "forearm": Rotation.from_rotvec([0, 0, -2.2])}
    static = {s: _q(offsets[s] * _r(q)) for s, q in _sensors(pose, mounts, r_gt).items()}
    q_gs_moving = {s: _q(offsets[s] * _r(q)) for s, q in _sensors(moving, mounts, r_gt).items()}
    axes = _flexion_axes(pose, mounts)
    args = (static["upperarm"], static["forearm"], pose["upperarm"], pose["forearm"])
    six_d = kinematics.known_pose_alignment(
        *args, six_d=True, flexion_axis_upper=axes["upperarm"], flexion_axis_fore=axes["forearm"]
    )
    assert six_d.mode == "known_pose_6d" and np.isnan(six_d.heading_spread_rad)
    for s in mounts:
        assert _worst_deg(six_d.q_sensor_segment[s], _q(mounts[s].inv())) < 1e-9
    assert _recovered_error_deg(six_d, q_gs_moving, moving) < 1e-9
    # Trusting the headings instead is wrong by the offsets' difference (3.5 rad about the vertical).
    shared = kinematics.known_pose_alignment(
        *args, flexion_axis_upper=axes["upperarm"], flexion_axis_fore=axes["forearm"]
    )
    assert _recovered_error_deg(shared, q_gs_moving, moving) > 30.0
    assert np.degrees(shared.heading_spread_rad) > 100.0  # and it says so
    with pytest.raises(ValueError, match="rotation of each sensor about the vertical is undetermined"):
        kinematics.known_pose_alignment(*args, six_d=True, flexion_axis_upper=axes["upperarm"])


def test_the_straight_pose_is_the_reference_pose_alignment():
    mounts = _mounts(8)
    r_gt = Rotation.from_euler("ZYX", [-70.0, 2.0, 5.0], degrees=True)
    straight = _pose(plane=0.0, elevation=0.0, axial=0.0, flexion=0.0, pronation=0.0)
    assert all(_worst_deg(q, [1, 0, 0, 0]) < 1e-12 for q in straight.values())
    rng = np.random.default_rng(9)
    window = {s: _noisy_window(q, 50, 0.5, rng) for s, q in _sensors(straight, mounts, r_gt).items()}
    ours = kinematics.known_pose_alignment(
        window["upperarm"], window["forearm"], straight["upperarm"], straight["forearm"], q_gt=_q(r_gt)
    )
    nominal = {s: _q(NOMINAL) for s in mounts}
    theirs = kinematics.reference_pose_alignment(window, nominal, q_gt=_q(r_gt))
    for s in mounts:
        assert _worst_deg(ours.q_sensor_segment[s], theirs.q_sensor_segment[s]) < 1e-12


def test_known_pose_nan_in_nan_out_and_bad_input():
    pose = _pose()
    lost = np.full((20, 4), np.nan)
    result = kinematics.known_pose_alignment(lost, [1, 0, 0, 0], pose["upperarm"], pose["forearm"], q_gt=[1, 0, 0, 0])
    assert np.all(np.isnan(result.q_sensor_segment["upperarm"])) and result.samples_lost["upperarm"] == 20
    with pytest.raises(ValueError, match="q_t_forearm must be one orientation"):
        kinematics.known_pose_alignment(
            [1, 0, 0, 0], [1, 0, 0, 0], pose["upperarm"], np.zeros((2, 4)), q_gt=[1, 0, 0, 0]
        )
    with pytest.raises(ValueError, match="flexion_axis_upper must be a non-zero"):
        kinematics.known_pose_alignment(
            [1, 0, 0, 0], [1, 0, 0, 0], pose["upperarm"], pose["forearm"], flexion_axis_upper=[0, 0, 0]
        )
    with pytest.raises(ValueError, match="q_gt cannot be used with six_d"):
        kinematics.known_pose_alignment(
            [1, 0, 0, 0], [1, 0, 0, 0], pose["upperarm"], pose["forearm"], q_gt=[1, 0, 0, 0], six_d=True
        )


# --- functional -----------------------------------------------------------------------------------------------


def _play(q_t: dict, mounts: dict, r_gt: Rotation, rng, gyro_sd: float = 0.01):
    """Sensor orientations and noisy gyros of a movement given by segment orientations in T."""
    q_gs = _sensors(q_t, mounts, r_gt)
    gyr = {s: _body_rates(q, FS) + rng.normal(0.0, gyro_sd, (len(q), 3)) for s, q in q_gs.items()}
    return q_gs, gyr


def _functional_session(seed: int, *, elevation_deg: float, plane_deg: float = 30.0):
    """A static pose (elbow 45 deg, upper arm elevated in a plane, no rotation about the vertical), a flexion-extension
    movement from it, and a pronation-supination movement with the elbow at 90 deg; 0.01 rad/s gyro noise."""
    rng = np.random.default_rng(seed)
    mounts = _mounts(seed)
    r_gt = Rotation.from_rotvec([0, 0, 0.8])
    t = np.arange(int(8 * FS)) / FS
    wobble = 2.0 * DEG * np.sin(2 * np.pi * 0.3 * t)  # the shoulder is never perfectly still
    ramp = np.clip((t - 1.5) / 0.5, 0.0, 1.0)
    flexion = 45.0 * DEG + 85.0 * DEG * ramp * 0.5 * (1 - np.cos(2 * np.pi * 0.4 * np.maximum(t - 1.5, 0.0)))
    plane = plane_deg * DEG
    flex_q = kinematics.arm_pose_orientations(plane, elevation_deg * DEG + wobble, -plane, flexion)
    flex_gs, flex_gyr = _play({"upperarm": flex_q[0], "forearm": flex_q[1]}, mounts, r_gt, rng)
    pronation = 70.0 * DEG * np.sin(2 * np.pi * 0.5 * t)
    pron_q = kinematics.arm_pose_orientations(plane, 15.0 * DEG + wobble, -plane, 90.0 * DEG, 0.0, pronation)
    pron_gs, pron_gyr = _play({"upperarm": pron_q[0], "forearm": pron_q[1]}, mounts, r_gt, rng)
    static = {s: flex_gs[s][:100] for s in flex_gs}
    return mounts, r_gt, static, (flex_gs, flex_gyr), (pron_gs, pron_gyr)


def test_pronation_axis_is_recovered_from_noisy_rates():
    mounts, _, _, _, (q_gs, gyr) = _functional_session(21, elevation_deg=20.0)
    true_long = mounts["forearm"].inv().apply([0, 0, 1.0])
    fit = kinematics.pronation_axis_from_movement(
        gyr["forearm"], gyr["upperarm"], fs_hz=FS, q_gs_fore=q_gs["forearm"], q_gs_upper=q_gs["upperarm"]
    )
    axis, std = fit
    assert fit.excited and _angle_deg(axis, true_long) < 2.0 and std < np.radians(5.0)
    assert abs(np.degrees(fit.rotation_range_rad) - 140.0) < 10.0
    # Gyros alone: the upper arm's 2 deg wobble is small beside the pronation, so the forearm's own rate serves.
    gyro_only = kinematics.pronation_axis_from_movement(gyr["forearm"], gyr["upperarm"], fs_hz=FS)
    assert gyro_only.excited and _angle_deg(gyro_only.axis, true_long) < 2.0
    holed = gyr["forearm"].copy()
    holed[100:110] = np.nan
    assert kinematics.pronation_axis_from_movement(holed, fs_hz=FS).samples_lost == 10


def test_a_movement_without_pronation_warns():
    mounts, _, _, (q_gs, gyr), _ = _functional_session(22, elevation_deg=20.0)
    flexion_fore = (
        _r(q_gs["forearm"][0])
        .inv()
        .apply(_r(q_gs["upperarm"][0]).apply(mounts["upperarm"].inv().apply(kinematics.FLEXION_AXIS_SEGMENT)))
    )
    with pytest.warns(UserWarning, match=r"does not excite forearm pronation.*from the flexion axis"):
        fit = kinematics.pronation_axis_from_movement(
            gyr["forearm"],
            gyr["upperarm"],
            fs_hz=FS,
            q_gs_fore=q_gs["forearm"],
            q_gs_upper=q_gs["upperarm"],
            flexion_axis_fore=flexion_fore,
        )
    assert not fit.excited and np.degrees(fit.angle_to_flexion_rad) < 5.0
    still = np.random.default_rng(0).normal(0.0, 0.01, (500, 3))
    with pytest.warns(UserWarning, match="rotation range"):
        assert not kinematics.pronation_axis_from_movement(still, fs_hz=FS).excited


def _functional_alignment(session, **kwargs):
    mounts, r_gt, static, (flex_gs, flex_gyr), (pron_gs, pron_gyr) = session
    hinge = kinematics.flexion_axis_in_sensors(
        flex_gyr["upperarm"], flex_gyr["forearm"], flex_gs["upperarm"], flex_gs["forearm"], reference_index=50
    )
    pron = kinematics.pronation_axis_from_movement(
        pron_gyr["forearm"],
        pron_gyr["upperarm"],
        fs_hz=FS,
        q_gs_fore=pron_gs["forearm"],
        q_gs_upper=pron_gs["upperarm"],
    )
    return kinematics.functional_segment_alignment(
        hinge.axis_upper, hinge.axis_fore_reference, pron.axis, static["upperarm"], static["forearm"], **kwargs
    )


def test_functional_frames_are_recovered_with_the_static_elbow_flexion():
    session = _functional_session(23, elevation_deg=20.0)
    mounts, r_gt = session[0], session[1]
    alignment = _functional_alignment(session, static_elbow_flexion_rad=np.radians(45.0))
    assert alignment.mode == "functional" and alignment.samples == {"upperarm": 100, "forearm": 100}
    for s in mounts:
        error = _worst_deg(alignment.q_sensor_segment[s], _q(mounts[s].inv()))
        assert error < 2.0, (s, error)
    assert _worst_deg(alignment.q_gt, _q(r_gt)) < 2.0  # upright, facing the upper arm's heading
    assert np.degrees(max(alignment.residual_rad.values())) < 2.0
    # Without the flexion the upper arm is assumed hanging: raised 20 deg forward (about the flexion axis), its
    # frame is off by the elevation, and the forearm's inclination is read as the elbow flexion.
    assumed = _functional_alignment(_functional_session(23, elevation_deg=20.0, plane_deg=90.0))
    assert "hanging vertically" in assumed.assumption
    off = _worst_deg(assumed.q_sensor_segment["upperarm"], _q(mounts["upperarm"].inv()))
    assert 17.0 < off < 23.0
    assert abs(np.degrees(assumed.static_elbow_flexion_rad) - 65.0) < 2.0  # forearm inclination read as flexion


def test_functional_frames_of_a_hanging_pose_without_the_flexion():
    session = _functional_session(24, elevation_deg=0.0)
    mounts = session[0]
    alignment = _functional_alignment(session)
    for s in mounts:
        assert _worst_deg(alignment.q_sensor_segment[s], _q(mounts[s].inv())) < 2.0
    assert abs(np.degrees(alignment.static_elbow_flexion_rad) - 45.0) < 2.0


def test_functional_alignment_nan_and_bad_input():
    axis = np.array([0.0, 1.0, 0.0])
    long = np.array([1.0, 0.0, 0.0])
    nan = kinematics.functional_segment_alignment([np.nan] * 3, axis, long, [1, 0, 0, 0], [1, 0, 0, 0])
    assert np.all(np.isnan(nan.q_sensor_segment["forearm"]))
    with pytest.raises(ValueError, match="pronation_axis_fore is within 20 deg"):
        kinematics.functional_segment_alignment(axis, axis, axis, [1, 0, 0, 0], [1, 0, 0, 0])
    with pytest.raises(ValueError, match="flexion axis is within 20 deg of the vertical"):
        kinematics.functional_segment_alignment([0, 0, 1.0], [0, 0, 1.0], long, [1, 0, 0, 0], [1, 0, 0, 0])
    with pytest.raises(ValueError, match="pronation_axis_fore must be a 3-vector"):
        kinematics.functional_segment_alignment(axis, axis, [1, 0], [1, 0, 0, 0], [1, 0, 0, 0])
