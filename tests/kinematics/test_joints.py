"""Joint angles for any joint (limbkit.kinematics.hinge_angle, joint_angles): known hinge, two-axis and ball-joint
rotations recovered, the ISB joints by name equal to the ISB functions, gimbal lock detected and counted, NaN rows
giving NaN and their count."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit import kinematics as kin

DEG = math.pi / 180.0
OBLIQUE = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])


def rot(axis, angle_rad):
    return frames.quat_from_axis_angle(np.asarray(axis, float), angle_rad)


def random_quats(n, seed):
    return frames.quat_from_rotation(Rotation.random(n, random_state=seed))


def matrix_gap(p, q) -> float:
    """Largest element difference of the rotation matrices (free of arccos's loss of precision near 0)."""
    return float(np.max(np.abs(frames.quat_to_matrix(p) - frames.quat_to_matrix(q))))


def hinge_pair(axis, angle_rad, seed=1):
    """A proximal body in an arbitrary orientation and the distal body turned about ``axis`` (proximal axes)."""
    q_p = random_quats(1, seed)[0]
    return q_p, frames.quat_multiply(q_p, rot(axis, angle_rad))


def middle_range(e1, e2, e3) -> tuple[float, float]:
    """The interval of pi that holds the middle Davenport angle: between the two locks, where ``rot(e2, t) e3`` is
    ``+-e1``, on the side scipy chooses (the one containing 0 when e1 and e3 are neither parallel nor opposite)."""
    lock = math.atan2(e2 @ np.cross(e3, e1), e3 @ e1)
    return (lock, lock + math.pi) if lock <= 0 else (lock - math.pi, lock)


ANGLES = np.concatenate([np.linspace(-179.0, 179.0, 359), [90.0, -90.0, 0.0]]) * DEG


# --- hinge_angle -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], OBLIQUE], ids=["x", "y", "z", "oblique"])
def test_hinge_angle_recovers_a_known_rotation_at_every_angle_including_90_deg(axis):
    q_p, q_d = hinge_pair(axis, ANGLES)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no gimbal-lock or invalid-value warning anywhere
        wrapped = kin.hinge_angle(q_p, q_d, axis, unwrap=False)
        unwrapped = kin.hinge_angle(np.tile(q_p, (len(ANGLES), 1)), q_d, 3.0 * np.asarray(axis, float))
    assert np.max(np.abs(wrapped.angle_rad - ANGLES)) < 1e-9
    assert np.max(wrapped.off_axis_rad) < 1e-9
    assert wrapped.lost_samples == 0 and np.all(np.isfinite(wrapped.angle_rad))
    # -179..179 deg in 1 deg steps, then 90, -90, 0: unwrapping keeps every step under pi, so only the jump from
    # 179 deg back to 90 deg is continuous either way.
    assert np.max(np.abs(unwrapped.angle_rad - ANGLES)) < 1e-9


def test_the_hinge_angle_does_not_depend_on_the_common_frame():
    q_p, q_d = hinge_pair(OBLIQUE, ANGLES, seed=2)
    common = random_quats(len(ANGLES), seed=3)  # a different global rotation at every sample
    moved = kin.hinge_angle(frames.quat_multiply(common, q_p), frames.quat_multiply(common, q_d), OBLIQUE)
    assert np.max(np.abs(moved.angle_rad - ANGLES)) < 1e-9
    assert np.max(moved.off_axis_rad) < 1e-9


@pytest.mark.parametrize("swing_deg", [5.0, 30.0, 120.0])
def test_a_swing_off_the_hinge_axis_is_measured_and_leaves_the_angle_unchanged(swing_deg):
    rng = np.random.default_rng(4)
    perpendicular = np.cross(OBLIQUE, rng.normal(size=3))
    swing = rot(perpendicular, swing_deg * DEG)
    q_p = random_quats(1, 5)[0]
    for twist_first in (True, False):  # the swing before or after the twist: the same decomposition
        parts = (rot(OBLIQUE, ANGLES), swing) if twist_first else (swing, rot(OBLIQUE, ANGLES))
        q_d = frames.quat_multiply(q_p, frames.quat_multiply(*parts))
        hinge = kin.hinge_angle(q_p, q_d, OBLIQUE, unwrap=False)
        assert np.max(np.abs(hinge.off_axis_rad - swing_deg * DEG)) < 1e-9
        assert np.max(np.abs(hinge.angle_rad - ANGLES)) < 1e-9


def test_hinge_angle_is_unwrapped_past_pi_or_wrapped_into_minus_pi_to_pi():
    sweep = np.linspace(0.0, 400.0, 801) * DEG  # more than a full turn
    q_p, q_d = hinge_pair([0, 0, 1], sweep)
    assert np.max(np.abs(kin.hinge_angle(q_p, q_d, [0, 0, 1]).angle_rad - sweep)) < 1e-9
    wrapped = kin.hinge_angle(q_p, q_d, [0, 0, 1], unwrap=False).angle_rad
    assert np.all(wrapped > -math.pi) and np.all(wrapped <= math.pi)
    assert np.max(np.abs(frames.wrap_angle(wrapped - sweep))) < 1e-9
    # Exactly pi reads +pi, whichever sign the quaternions carry.
    half_turn = kin.hinge_angle([1, 0, 0, 0], -rot([0, 0, 1], math.pi), [0, 0, 1], unwrap=False).angle_rad
    assert half_turn[0] == pytest.approx(math.pi, abs=1e-12)


def test_hinge_angle_counts_from_the_zero_pose():
    zero = rot([0.3, -1.0, 0.2], 0.7)  # the bodies' relative orientation at angle 0
    q_p = random_quats(1, 6)[0]
    q_d = frames.quat_multiply(q_p, frames.quat_multiply(rot(OBLIQUE, ANGLES), zero))
    hinge = kin.hinge_angle(q_p, q_d, OBLIQUE, zero=zero, unwrap=False)
    assert np.max(np.abs(hinge.angle_rad - ANGLES)) < 1e-9 and np.max(hinge.off_axis_rad) < 1e-9
    assert np.min(kin.hinge_angle(q_p, q_d, OBLIQUE).off_axis_rad) > 0.1  # without the zero it is no hinge


def test_hinge_angle_gives_nan_for_lost_rows_and_counts_them():
    q_p, q_d = hinge_pair([0, 1, 0], ANGLES)
    q_p = np.tile(q_p, (len(ANGLES), 1))
    q_p[10] = np.nan
    q_d[[20, 21]] = [np.nan, 0.0, 0.0, 0.0]
    q_d[30, 3] = np.inf
    hinge = kin.hinge_angle(q_p, q_d, [0, 1, 0])
    lost = np.zeros(len(ANGLES), bool)
    lost[[10, 20, 21, 30]] = True
    assert hinge.lost_samples == 4
    assert np.all(np.isnan(hinge.angle_rad[lost])) and np.all(np.isnan(hinge.off_axis_rad[lost]))
    assert np.max(np.abs(hinge.angle_rad[~lost] - ANGLES[~lost])) < 1e-9


@settings(max_examples=80, deadline=None)
@given(
    st.floats(-3.14, 3.14),
    st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4),
    st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
)
def test_a_random_hinge_angle_under_a_random_common_rotation_is_recovered(angle, common, axis):
    common, axis = np.array(common), np.array(axis)
    assume(np.linalg.norm(common) > 0.1 and np.linalg.norm(axis) > 0.1)
    q_p = frames.quat_multiply(common / np.linalg.norm(common), rot([0.2, 0.9, -0.4], 1.1))
    q_d = frames.quat_multiply(q_p, rot(axis, angle))
    hinge = kin.hinge_angle(q_p, q_d, axis)
    assert abs(float(hinge.angle_rad[0]) - angle) < 1e-9
    assert float(hinge.off_axis_rad[0]) < 1e-7


def test_hinge_angle_rejects_bad_axes_and_inputs():
    for bad in ([0, 0, 0], [np.nan, 0, 1], [np.inf, 0, 0]):
        with pytest.raises(ValueError, match="axis_proximal must be a finite non-zero"):
            kin.hinge_angle([1, 0, 0, 0], [1, 0, 0, 0], bad)
    with pytest.raises(ValueError, match="axis_proximal must be a 3-vector"):
        kin.hinge_angle([1, 0, 0, 0], [1, 0, 0, 0], [1, 0])
    with pytest.raises(ValueError, match=r"q_distal has a zero quaternion \(row 2\)"):
        kin.hinge_angle([1, 0, 0, 0], [[1, 0, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0]], [0, 0, 1])
    with pytest.raises(ValueError, match="same number of rows"):
        kin.hinge_angle(np.tile([1.0, 0, 0, 0], (3, 1)), np.tile([1.0, 0, 0, 0], (4, 1)), [0, 0, 1])
    with pytest.raises(ValueError, match="zero must be"):
        kin.hinge_angle([1, 0, 0, 0], [1, 0, 0, 0], [0, 0, 1], zero=[0, 0, 0, 0])


# --- joint_angles: the ISB joints by name ---------------------------------------------------------------------


def test_isb_names_give_the_numbers_of_the_isb_functions():
    q_gt = random_quats(300, 7)  # a trunk moving arbitrarily in G
    q_t_humerus = random_quats(300, 8)
    q_t_humerus[:3] = [[1, 0, 0, 0], rot([0, 0, 1], 0.4), rot([1, 0, 0], math.pi)]  # 0 and 180 deg elevation
    q_t_forearm = random_quats(300, 9)
    q_g_humerus = frames.quat_multiply(q_gt, q_t_humerus)
    q_g_forearm = frames.quat_multiply(q_gt, q_t_forearm)
    for side in ("right", "left"):
        expected = kin.shoulder_angles(q_t_humerus, side)
        by_name = kin.joint_angles("isb_shoulder", q_gt, q_g_humerus, side=side)
        columns = [expected.plane_of_elevation_rad, expected.elevation_rad, expected.axial_rotation_rad]
        assert by_name.names == ("plane_of_elevation", "elevation", "axial_rotation")
        assert np.max(np.abs(frames.wrap_angle(by_name.angles_rad - np.column_stack(columns)))) < 1e-9
        assert by_name.locked_samples == 3 and by_name.residual_rad is None and by_name.lost_samples == 0
        # With the trunk at the identity the relative orientation is the input itself: the same bits.
        same = kin.joint_angles("isb_shoulder", [1, 0, 0, 0], q_t_humerus, side=side).as_dict()
        assert np.array_equal(same["elevation"], expected.elevation_rad)
        assert np.array_equal(same["plane_of_elevation"], expected.plane_of_elevation_rad)

        elbow = kin.elbow_angles(q_t_humerus, q_t_forearm, side)
        by_name = kin.joint_angles("isb_elbow", q_g_humerus, q_g_forearm, side=side)
        columns = [elbow.flexion_rad, elbow.carrying_angle_rad, elbow.pronation_rad]
        assert by_name.names == ("flexion", "carrying_angle", "pronation")
        assert np.max(np.abs(frames.wrap_angle(by_name.angles_rad - np.column_stack(columns)))) < 1e-9
        exact = kin.joint_angles("isb_elbow", q_t_humerus, q_t_forearm, side=side)
        assert np.array_equal(exact.angles_rad, np.column_stack(columns))


def test_isb_elbow_counts_a_carrying_angle_of_90_deg_as_locked():
    # ISB X is the segment's x: a turn of 90 deg about it is a carrying angle of 90 deg, the lock of Z-X-Y.
    q_fore = np.array([rot([1, 0, 0], math.pi / 2), rot([1, 0, 0], 0.3), rot([0, 0, 1], math.pi / 2)])
    angles = kin.joint_angles("isb_elbow", [1, 0, 0, 0], q_fore)
    assert angles.locked_samples == 1
    assert angles.as_dict()["carrying_angle"][:2] == pytest.approx([math.pi / 2, 0.3], abs=1e-12)


# --- joint_angles: hinge, two axes, ball joint ----------------------------------------------------------------


def test_hinge_by_name_is_hinge_angle_with_the_swing_as_residual():
    q_p, q_d = hinge_pair(OBLIQUE, ANGLES)
    swing = rot(np.cross(OBLIQUE, [0, 0, 1]), 0.2)
    q_d = frames.quat_multiply(q_d, swing)
    angles = kin.joint_angles("hinge", q_p, q_d, axes=[OBLIQUE], names=("flexion",))
    assert angles.names == ("flexion",) and angles.angles_rad.shape == (len(ANGLES), 1)
    unwrapped = np.unwrap(ANGLES)  # the series is unwrapped: 90 -> -90 deg may be read as 90 -> 270 deg
    assert np.max(np.abs(frames.wrap_angle(angles.as_dict()["flexion"] - unwrapped))) < 1e-9
    assert np.max(np.abs(np.diff(angles.as_dict()["flexion"]))) <= math.pi + 1e-9
    assert np.max(np.abs(angles.residual_rad - 0.2)) < 1e-9


def _elbow_axes(carrying_deg):
    """Flexion about the humerus's -y; pronation about the forearm's z tilted by the carrying angle about x."""
    j1 = np.array([0.0, -1.0, 0.0])
    j2 = frames.rotate_to_global(rot([1, 0, 0], carrying_deg * DEG), [0.0, 0.0, 1.0])
    return j1, j2


@pytest.mark.parametrize("with_zero", [False, True])
def test_two_dof_with_a_10_deg_carrying_angle_recovers_both_angles(with_zero):
    rng = np.random.default_rng(10)
    n = 400
    flexion = np.concatenate([rng.uniform(-math.pi, math.pi, n - 4), [math.pi / 2, -math.pi / 2, 0.0, 3.0]])
    pronation = np.concatenate([rng.uniform(-math.pi, math.pi, n - 4), [math.pi / 2, 0.0, -math.pi / 2, -3.0]])
    j1, j2 = _elbow_axes(10.0)
    assert abs(math.degrees(math.acos(j1 @ j2)) - 80.0) < 1e-9  # not orthogonal: 90 deg less the carrying angle
    zero = rot([0.4, 0.1, 1.0], 0.5) if with_zero else None
    middle = zero if with_zero else [1.0, 0, 0, 0]
    q_rel = frames.quat_multiply(frames.quat_multiply(rot(j1, flexion), middle), rot(j2, pronation))
    q_p = random_quats(n, 11)
    q_d = frames.quat_multiply(q_p, q_rel)
    angles = kin.joint_angles("two_dof", q_p, q_d, axes=[j1, j2], zero=zero, names=("flexion", "pronation"))
    assert np.max(np.abs(frames.wrap_angle(angles.as_dict()["flexion"] - flexion))) < 1e-9
    assert np.max(np.abs(frames.wrap_angle(angles.as_dict()["pronation"] - pronation))) < 1e-9
    assert np.max(angles.residual_rad) < 1e-9 and angles.locked_samples == 0


def test_two_dof_with_non_orthogonal_axes_at_60_deg_and_a_known_violation():
    """j1 and j2 at 60 deg; a rotation about their common normal between the two is the constraint violation."""
    j1 = np.array([0.0, 0.0, 1.0])
    j2 = np.array([math.sin(60 * DEG), 0.0, math.cos(60 * DEG)])
    normal = np.cross(j1, j2) / np.linalg.norm(np.cross(j1, j2))
    rng = np.random.default_rng(12)
    a1, a2 = rng.uniform(-3.0, 3.0, 200), rng.uniform(-3.0, 3.0, 200)
    violation = rng.uniform(-0.3, 0.3, 200)
    q_rel = frames.quat_multiply(frames.quat_multiply(rot(j1, a1), rot(normal, violation)), rot(j2, a2))
    angles = kin.joint_angles("two_dof", [1, 0, 0, 0], q_rel, axes=[j1, j2])
    assert np.max(np.abs(frames.wrap_angle(angles.angles_rad - np.column_stack([a1, a2])))) < 1e-9
    assert np.max(np.abs(angles.residual_rad - np.abs(violation))) < 1e-9
    assert angles.names == ("angle_1", "angle_2")


def test_three_dof_recovers_intrinsic_euler_angles():
    rng = np.random.default_rng(13)
    for sequence, middle_range in (("ZXY", (-1.5, 1.5)), ("YXY", (0.05, 3.1)), ("XYZ", (-1.5, 1.5))):
        truth = np.column_stack(
            [rng.uniform(-3.1, 3.1, 300), rng.uniform(*middle_range, 300), rng.uniform(-3.1, 3.1, 300)]
        )
        q_rel = frames.quat_from_rotation(Rotation.from_euler(sequence, truth))
        q_p = random_quats(300, 14)
        angles = kin.joint_angles("three_dof", q_p, frames.quat_multiply(q_p, q_rel), sequence=sequence)
        assert np.max(np.abs(angles.angles_rad - truth)) < 1e-9, sequence
        assert angles.residual_rad is None and angles.locked_samples == 0


def test_three_dof_with_davenport_axes_and_a_zero_pose():
    """j1 proximal, j2 orthogonal to j1 and j3, j3 at 70 deg to j1; q_rel = rot(j1, a1) zero rot(j2, a2) rot(j3, a3)."""
    j1 = np.array([0.0, 0.0, 1.0])
    j2 = np.array([1.0, 0.0, 0.0])
    j3 = np.array([0.0, math.sin(70 * DEG), math.cos(70 * DEG)])
    rng = np.random.default_rng(15)
    low, high = middle_range(j1, j2, j3)
    truth = np.column_stack(
        [rng.uniform(-3.1, 3.1, 300), rng.uniform(low + 0.05, high - 0.05, 300), rng.uniform(-3.1, 3.1, 300)]
    )
    for zero in (None, rot([0.0, 0.0, 1.0], 0.6)):  # a turn about j1 keeps C j2 orthogonal to j1
        middle = [1.0, 0, 0, 0] if zero is None else zero
        q_rel = frames.quat_multiply(
            frames.quat_multiply(frames.quat_multiply(rot(j1, truth[:, 0]), middle), rot(j2, truth[:, 1])),
            rot(j3, truth[:, 2]),
        )
        angles = kin.joint_angles("three_dof", [1, 0, 0, 0], q_rel, axes=[j1, j2, j3], zero=zero)
        assert np.max(np.abs(angles.angles_rad - truth)) < 1e-9


@pytest.mark.parametrize(
    "axes",
    [
        "YXY",
        "ZXY",
        [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, math.sin(70 * DEG), math.cos(70 * DEG)]],
    ],
    ids=["YXY", "ZXY", "davenport-70deg"],
)
def test_gimbal_lock_is_detected_counted_and_the_first_angle_set_to_zero(axes):
    if isinstance(axes, str):
        e1, e2, e3 = (np.eye(3)["XYZ".index(c)] for c in axes)
        kwargs = {"sequence": axes}
    else:
        e1, e2, e3 = (np.asarray(a) for a in axes)
        kwargs = {"axes": axes}
    low, high = middle_range(e1, e2, e3)  # the two locks
    rng = np.random.default_rng(16)
    n = 40
    middle = np.concatenate([np.full(5, low), np.full(5, high), rng.uniform(low + 0.3, high - 0.3, n - 10)])
    first, last = rng.uniform(-3.0, 3.0, n), rng.uniform(-3.0, 3.0, n)
    q_rel = frames.quat_multiply(frames.quat_multiply(rot(e1, first), rot(e2, middle)), rot(e3, last))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        angles = kin.joint_angles("three_dof", [1, 0, 0, 0], q_rel, **kwargs)
    assert angles.locked_samples == 10
    assert np.all(angles.angles_rad[:10, 0] == 0.0) and np.all(angles.angles_rad[10:, 0] != 0.0)
    a = angles.angles_rad
    rebuilt = frames.quat_multiply(frames.quat_multiply(rot(e1, a[:, 0]), rot(e2, a[:, 1])), rot(e3, a[:, 2]))
    assert matrix_gap(rebuilt, q_rel) < 1e-9  # the locked angles still describe the same rotation
    assert np.max(np.abs(frames.wrap_angle(a[10:] - np.column_stack([first, middle, last])[10:]))) < 1e-9


def test_the_shoulder_by_three_dof_equals_isb_apart_from_the_sign_convention():
    """ISB Y-X-Y through the generic Davenport route, with the ISB axes written in trunk axes."""
    q_t_humerus = random_quats(200, 17)
    isb = kin.shoulder_angles(q_t_humerus)
    y_isb, x_isb = kin.TRUNK_FROM_ISB[:, 1], kin.TRUNK_FROM_ISB[:, 0]
    generic = kin.joint_angles("three_dof", [1, 0, 0, 0], q_t_humerus, axes=[y_isb, x_isb, y_isb])
    # The middle angle b is in [0, pi]: R = Ry(a) Rx(b) Ry(c) = Ry(a + pi) Rx(-b) Ry(c + pi), ISB's form.
    a, b, c = generic.angles_rad.T
    assert np.max(np.abs(b - isb.elevation_rad)) < 1e-9
    assert np.max(np.abs(frames.wrap_angle(a + math.pi - isb.plane_of_elevation_rad))) < 1e-9
    assert np.max(np.abs(frames.wrap_angle(c + math.pi - isb.axial_rotation_rad))) < 1e-9


# --- NaN rows and bad input -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "joint, kwargs",
    [
        ("isb_shoulder", {}),
        ("isb_elbow", {}),
        ("hinge", {"axes": [OBLIQUE]}),
        ("two_dof", {"axes": list(_elbow_axes(10.0))}),
        ("three_dof", {"sequence": "ZXY"}),
        ("three_dof", {"axes": [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}),
    ],
)
def test_every_joint_type_gives_nan_for_lost_rows_and_counts_them(joint, kwargs):
    q_p, q_d = random_quats(50, 18), random_quats(50, 19)
    clean = kin.joint_angles(joint, q_p, q_d, **kwargs)
    q_p[3] = np.nan
    q_d[[7, 8], 2] = np.nan
    q_d[9] = [np.nan, 0, 0, 0]
    lossy = kin.joint_angles(joint, q_p, q_d, **kwargs)
    lost = np.zeros(50, bool)
    lost[[3, 7, 8, 9]] = True
    assert lossy.lost_samples == 4 and clean.lost_samples == 0
    assert np.all(np.isnan(lossy.angles_rad[lost]))
    if lossy.residual_rad is not None:
        assert np.all(np.isnan(lossy.residual_rad[lost]))
        assert np.max(np.abs(lossy.residual_rad[~lost] - clean.residual_rad[~lost])) < 1e-12
    gap = frames.wrap_angle(lossy.angles_rad[~lost] - clean.angles_rad[~lost])
    assert np.max(np.abs(gap)) < 1e-12  # hinge: the unwrapped series may differ by whole turns only after the gap


def test_a_single_pair_of_orientations_is_one_sample():
    angles = kin.joint_angles("three_dof", [1, 0, 0, 0], rot([0, 0, 1], 0.3), sequence="ZXY")
    assert angles.angles_rad.shape == (1, 3) and angles.angles_rad[0, 0] == pytest.approx(0.3, abs=1e-12)
    assert set(kin.JOINT_TYPES) == {"isb_shoulder", "isb_elbow", "hinge", "two_dof", "three_dof"}


def test_joint_angles_rejects_bad_input_by_name():
    one = [1.0, 0, 0, 0]
    cases = [
        (dict(joint="knee"), "joint must be one of"),
        (dict(joint="isb_elbow", side="middle"), "side must be"),
        (dict(joint="isb_shoulder", axes=[[0, 0, 1]]), "takes no axes"),
        (dict(joint="hinge"), "hinge needs axes"),
        (dict(joint="hinge", axes=[[0, 0, 1], [1, 0, 0]]), "hinge axes must be"),
        (dict(joint="hinge", axes=[[0, 0, 1]], sequence="ZXY"), "sequence is for three_dof only"),
        (dict(joint="two_dof", axes=[[0, 0, 1], [0, 0, -2]]), "must not be parallel"),
        (dict(joint="two_dof", axes=[[0, 0, 1], [0, 0, 0]]), r"axes\[1\] must be a finite non-zero"),
        (dict(joint="three_dof"), "exactly one of axes"),
        (dict(joint="three_dof", sequence="zxy"), "intrinsic Euler letters"),
        (dict(joint="three_dof", sequence="ZZY"), "must not repeat"),
        (dict(joint="three_dof", axes=[[0, 0, 1], [1, 0, 0.1], [0, 1, 0]]), r"axes\[1\] must be orthogonal"),
        (dict(joint="three_dof", sequence="ZXY", names=("a", "b")), "names must name 3"),
    ]
    for kwargs, message in cases:
        joint = kwargs.pop("joint")
        with pytest.raises(ValueError, match=message):
            kin.joint_angles(joint, one, one, **kwargs)
    with pytest.raises(ValueError, match=r"q_proximal has a zero quaternion \(row 1\)"):
        kin.joint_angles("isb_shoulder", [one, [0, 0, 0, 0]], [one, one])
