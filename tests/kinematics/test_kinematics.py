"""Upper-limb kinematics: the two-segment model against the arm twin, ISB joint angles, alignment, ROM."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from limbkit import frames, kinematics
from limbkit import kinematics as kin
from limbkit.sim import arm

DEG = math.pi / 180.0


def rot(axis, angle_deg):
    return frames.quat_from_axis_angle(np.asarray(axis, float), angle_deg * DEG)


@pytest.fixture(scope="module")
def moving_arm():
    """Every joint of the twin's arm moving at once, sampled at 100 Hz (exact analytic truth)."""
    plan = arm.JointPlan(arm.hanging_posture(0.4))
    plan.hold(1.0, "rest")
    plan.move_to([0.9, 1.6, -0.3, 1.9, 1.2], 2.0, "move")
    plan.move_to([-0.2, 0.7, 0.5, 0.4, -0.6], 1.5, "move", overlap_s=0.5)
    plan.hold(0.5, "rest")
    time_s = np.arange(0.0, plan.duration_s, 0.01)
    return plan, arm.arm_motion(plan, time_s)


def test_noise_free_twin_orientations_give_true_elbow_and_wrist_to_1e9_m(moving_arm):
    _, motion = moving_arm
    q_gt = np.asarray(arm.ArmGeometry().q_gt)
    q_t_upper = kin.segment_orientations(motion.upperarm.q_gb, [1, 0, 0, 0], q_gt)
    q_t_fore = kin.segment_orientations(motion.forearm.q_gb, [1, 0, 0, 0], q_gt)
    positions = kin.two_segment_positions(q_t_upper, q_t_fore, upper_arm_m=arm.UPPER_ARM_M, forearm_m=arm.FOREARM_M)
    assert np.max(np.abs(positions.elbow_m - motion.elbow_t_m)) < 1e-9
    assert np.max(np.abs(positions.wrist_m - motion.wrist_t_m)) < 1e-9
    assert np.all(positions.shoulder_m == 0.0)


def test_sensor_orientations_with_alignment_from_the_hanging_pose_give_true_positions(moving_arm):
    """Sensors strapped on with arbitrary misalignments: the reference-pose alignment makes eq. 15-16 exact."""
    _, motion = moving_arm
    rng = np.random.default_rng(5)
    nominal = {"upperarm": rot([0, 1, 0], -90.0), "forearm": rot([0, 1, 0], -90.0)}  # sensor x proximal
    actual = {
        k: frames.quat_multiply(q, frames.quat_from_axis_angle(rng.normal(size=3), 0.2)) for k, q in nominal.items()
    }
    q_gs = {
        "upperarm": frames.quat_multiply(motion.upperarm.q_gb, actual["upperarm"]),
        "forearm": frames.quat_multiply(motion.forearm.q_gb, actual["forearm"]),
    }
    rest = slice(0, 100)  # the first second: arm hanging, the reference pose
    q_gt = np.asarray(arm.ArmGeometry().q_gt)  # the trunk's heading known (a trunk sensor, a marked chair)
    alignment = kin.reference_pose_alignment({k: v[rest] for k, v in q_gs.items()}, nominal, q_gt=q_gt)
    q_t = {k: kin.segment_orientations(q_gs[k], alignment.q_sensor_segment[k], alignment.q_gt) for k in q_gs}
    positions = kin.two_segment_positions(
        q_t["upperarm"], q_t["forearm"], upper_arm_m=arm.UPPER_ARM_M, forearm_m=arm.FOREARM_M
    )
    assert np.max(np.abs(positions.wrist_m - motion.wrist_t_m)) < 1e-9
    assert np.max(np.abs(positions.elbow_m - motion.elbow_t_m)) < 1e-9
    # The misalignment was 0.2 rad about a random axis: the tilt the alignment had to correct is at most that.
    assert all(0.0 < t <= 0.2 + 1e-12 for t in alignment.tilt_correction_rad.values())

    model = kin.TwoSegmentArm.from_reference_pose(
        q_gs["upperarm"][rest],
        q_gs["forearm"][rest],
        upper_arm_m=arm.UPPER_ARM_M,
        forearm_m=arm.FOREARM_M,
        nominal_upperarm=nominal["upperarm"],
        nominal_forearm=nominal["forearm"],
        q_gt=q_gt,
    )
    assert np.max(np.abs(model.positions(q_gs["upperarm"], q_gs["forearm"]).wrist_m - motion.wrist_t_m)) < 1e-9

    # Without the trunk's heading, T faces the segments' mean nominal heading, which the misalignment shifts:
    # the arm's shape and heights are still exact, the whole trajectory is turned about the vertical.
    free = kin.reference_pose_alignment({k: v[rest] for k, v in q_gs.items()}, nominal)
    q_t = {k: kin.segment_orientations(q_gs[k], free.q_sensor_segment[k], free.q_gt) for k in q_gs}
    turned = kin.two_segment_positions(
        q_t["upperarm"], q_t["forearm"], upper_arm_m=arm.UPPER_ARM_M, forearm_m=arm.FOREARM_M
    )
    heading_error = frames.quat_multiply(frames.quat_conjugate(free.q_gt), q_gt)
    assert 1e-3 < frames.angle_between_quats(free.q_gt, q_gt) < 0.2
    assert np.max(np.abs(turned.wrist_m - frames.rotate_to_global(heading_error, motion.wrist_t_m))) < 1e-9
    assert np.max(np.abs(turned.wrist_m[:, 2] - motion.wrist_t_m[:, 2])) < 1e-9


def test_tilt_mode_corrects_only_the_segment_axis():
    nominal = rot([0, 1, 0], -90.0)
    misalignment = rot([1, 0.5, 0.2], 8.0)
    q_gt = rot([0, 0, 1], 35.0)
    q_gs = frames.quat_multiply(q_gt, frames.quat_multiply(nominal, misalignment))  # arm hanging, R_T,seg = I
    alignment = kin.reference_pose_alignment({"upperarm": q_gs}, {"upperarm": nominal}, q_gt=q_gt, mode="tilt")
    q_t = kin.segment_orientations(q_gs, alignment.q_sensor_segment["upperarm"], q_gt)
    axis = frames.rotate_to_global(q_t, kin.SEGMENT_AXIS)
    assert np.allclose(axis, [0, 0, -1], atol=1e-12)  # the segment points straight down, as in the pose
    # What is left is a rotation about the segment's own axis.
    residual = frames.quat_canonical(q_t)
    assert np.allclose(residual[1:3], 0.0, atol=1e-12) and abs(residual[3]) > 1e-4


def test_the_printed_equation_16_is_the_special_case_of_sensor_x_along_the_segment(moving_arm):
    _, motion = moving_arm
    q_gt = np.asarray(arm.ArmGeometry().q_gt)
    q_seg_sensor = frames.quat_from_matrix(np.column_stack([[0, 0, 1], [0, 1, 0], [-1, 0, 0]]))  # x_S = z_seg
    q_t = [kin.segment_orientations(seg.q_gb, [1, 0, 0, 0], q_gt) for seg in (motion.upperarm, motion.forearm)]
    q_sh_s = [frames.quat_multiply(q, q_seg_sensor) for q in q_t]
    printed = kin.two_segment_positions_as_printed(*q_sh_s, upper_arm_m=0.3, forearm_m=0.25)
    model = kin.two_segment_positions(*q_t, upper_arm_m=0.3, forearm_m=0.25)
    assert np.max(np.abs(printed.wrist_m - model.wrist_m)) < 1e-12


def test_chain_with_a_moving_origin_is_a_three_segment_model(moving_arm):
    """A trunk segment (length 0.5 m, tilted forward 30 deg) carries the shoulder: positions shift by it."""
    _, motion = moving_arm
    q_t = [
        kin.segment_orientations(seg.q_gb, [1, 0, 0, 0], np.asarray(arm.ArmGeometry().q_gt))
        for seg in (motion.upperarm, motion.forearm)
    ]
    trunk = np.tile(rot([0, 1, 0], 180.0 + 30.0), (len(q_t[0]), 1))  # segment axis pointing up and forward
    hip, shoulder, elbow, wrist = kin.chain_positions([trunk] + q_t, [0.5, arm.UPPER_ARM_M, arm.FOREARM_M])
    expected_shoulder = 0.5 * np.array([math.sin(30 * DEG), 0.0, math.cos(30 * DEG)])
    assert np.allclose(shoulder, expected_shoulder, atol=1e-12) and np.all(hip == 0)
    assert np.allclose(wrist - shoulder, motion.wrist_t_m, atol=1e-12)


def test_joint_angles_of_the_twin_are_its_joint_coordinates(moving_arm):
    _, motion = moving_arm
    q_gt = np.asarray(arm.ArmGeometry().q_gt)
    q_t_upper = kin.segment_orientations(motion.upperarm.q_gb, [1, 0, 0, 0], q_gt)
    q_t_fore = kin.segment_orientations(motion.forearm.q_gb, [1, 0, 0, 0], q_gt)
    shoulder = kin.shoulder_angles(q_t_upper)
    elbow = kin.elbow_angles(q_t_upper, q_t_fore)
    joints = motion.joints.q
    raised = joints[:, 1] > 1e-3
    assert np.max(np.abs(shoulder.elevation_rad - joints[:, 1])) < 1e-9
    assert np.max(np.abs(frames.wrap_angle(shoulder.plane_of_elevation_rad - joints[:, 0])[raised])) < 1e-9
    assert np.max(np.abs(frames.wrap_angle(shoulder.axial_rotation_rad - joints[:, 2])[raised])) < 1e-9
    assert np.max(np.abs(elbow.flexion_rad - joints[:, 3])) < 1e-9
    assert np.max(np.abs(elbow.carrying_angle_rad)) < 1e-9
    assert np.max(np.abs(frames.wrap_angle(elbow.pronation_rad - joints[:, 4]))) < 1e-9
    assert np.max(np.abs(kin.segment_inclination(q_t_upper) - joints[:, 1])) < 1e-9


def test_shoulder_angles_of_hand_made_poses():
    # Right arm straight out to the side (distal axis -y): abduction, elevation 90 deg in the frontal plane.
    side = kin.shoulder_angles(rot([1, 0, 0], -90.0))
    assert math.isclose(side.elevation_rad, math.pi / 2, abs_tol=1e-12)
    assert math.isclose(side.plane_of_elevation_rad, 0.0, abs_tol=1e-12)
    # Straight forward (distal axis +x): forward flexion, plane of elevation 90 deg.
    forward = kin.shoulder_angles(rot([0, -1, 0], 90.0))
    assert math.isclose(forward.elevation_rad, math.pi / 2, abs_tol=1e-12)
    assert math.isclose(forward.plane_of_elevation_rad, math.pi / 2, abs_tol=1e-12)
    # Hanging but rotated 30 deg about the humerus (internal rotation turns the anterior axis medially, +y).
    hanging = kin.shoulder_angles(rot([0, 0, 1], 30.0))
    assert hanging.elevation_rad < 1e-12 and hanging.plane_of_elevation_rad == 0.0
    assert math.isclose(hanging.axial_rotation_rad, 30 * DEG, abs_tol=1e-12)
    # The left arm out to its side (distal axis +y) reads the same as the right arm out to its side.
    left = kin.shoulder_angles(rot([1, 0, 0], 90.0), side="left")
    assert math.isclose(left.elevation_rad, math.pi / 2, abs_tol=1e-12)
    assert math.isclose(left.plane_of_elevation_rad, 0.0, abs_tol=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.floats(-3.0, 3.0), st.floats(0.02, 3.1), st.floats(-3.0, 3.0))
def test_shoulder_angles_invert_the_isb_sequence(plane, elevation, axial):
    # Built in ISB axes with scipy-free elementary matrices, then expressed in trunk axes.
    def ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rx(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    r_isb = ry(plane) @ rx(-elevation) @ ry(axial)
    r_trunk = kin.TRUNK_FROM_ISB @ r_isb @ kin.TRUNK_FROM_ISB.T
    angles = kin.shoulder_angles(frames.quat_from_matrix(r_trunk))
    assert math.isclose(float(angles.elevation_rad), elevation, abs_tol=1e-9)
    assert abs(frames.wrap_angle(float(angles.plane_of_elevation_rad) - plane)) < 1e-7
    assert abs(frames.wrap_angle(float(angles.axial_rotation_rad) - axial)) < 1e-7


def test_elbow_flexion_of_a_right_angle_points_the_forearm_forward():
    q_upper = np.array([1.0, 0, 0, 0])
    q_fore = rot([0, -1, 0], 90.0)
    assert math.isclose(float(kin.elbow_flexion(q_upper, q_fore)), math.pi / 2, abs_tol=1e-12)
    positions = kin.two_segment_positions(q_upper, q_fore, upper_arm_m=0.3, forearm_m=0.25)
    assert np.allclose(positions.elbow_m, [0, 0, -0.3]) and np.allclose(positions.wrist_m, [0.25, 0, -0.3])


def test_mean_orientation_ignores_quaternion_signs():
    q = rot([0.2, 0.3, 0.9], 40.0)
    series = np.array([q, -q, q])
    assert frames.angle_between_quats(kin.mean_orientation(series), q) < 1e-12


def test_range_of_motion_per_repetition():
    t = np.linspace(0, 4, 401)
    angle = 0.5 * (1 - np.cos(np.pi * t)) * np.where(t < 2, 1.0, 0.8)  # peaks 1.0 at t=1, 0.8 at t=3
    rom = kin.range_of_motion(angle, [(0, 200), (200, 401)])
    assert np.allclose(rom.peak_rad, [1.0, 0.8]) and np.allclose(rom.arc_rad, [1.0, 0.8])
    assert list(rom.peak_index) == [100, 300]
    assert math.isclose(rom.mean_peak_rad, 0.9) and math.isclose(rom.sd_peak_rad, math.sqrt(0.02))
    assert math.isnan(kin.range_of_motion(angle, [(0, 200)]).sd_peak_rad)


def test_bad_input_gets_clear_errors():
    with pytest.raises(ValueError, match="outside the series"):
        kin.range_of_motion(np.zeros(10), [(5, 20)])
    with pytest.raises(ValueError, match="at least one repetition"):
        kin.range_of_motion(np.zeros(10), [])
    with pytest.raises(ValueError, match="positive length"):
        kin.two_segment_positions([1, 0, 0, 0], [1, 0, 0, 0], upper_arm_m=-0.3, forearm_m=0.25)
    with pytest.raises(ValueError, match=r"shape \(4,\) or \(N, 4\)"):
        kin.segment_orientations(np.zeros((5, 3)), [1, 0, 0, 0])
    with pytest.raises(ValueError, match="no nominal mounting"):
        kin.reference_pose_alignment({"forearm": [1, 0, 0, 0]}, {"upperarm": [1, 0, 0, 0]})
    with pytest.raises(ValueError, match="side must be"):
        kin.shoulder_angles([1, 0, 0, 0], side="middle")


def test_arm_animation_plays_as_html(moving_arm):
    from limbkit import plots  # matplotlib, loaded only by the test that draws

    _, motion = moving_arm
    movie = plots.arm_animation(motion.joints.time_s, motion.elbow_t_m, motion.wrist_t_m, max_frames=4)
    html = plots.animation_html(movie)
    assert "<script" in html and html.count("data:image/png;base64") == 4


def test_6d_sensors_with_arbitrary_headings_give_the_true_elbow_in_an_abduction():
    # Arm hanging, then abducted 120 deg in the frontal plane with the elbow straight: the elbow angles stay 0.
    # Each sensor's 6D estimate carries its own arbitrary heading offset (60 and -45 deg about the vertical).
    # With one trunk frame for both, the forearm's abduction is turned by the heading difference about the
    # vertical and read as flexion; with a trunk frame per segment (shared_heading=False) each offset cancels.
    angles = np.radians(np.linspace(0.0, 120.0, 50))
    q_gt = frames.quat_from_axis_angle([0, 0, 1], np.radians(20.0))
    nominal = {
        "upperarm": frames.quat_from_matrix(np.column_stack([[0, 0, 1], [-1, 0, 0], [0, -1, 0]])),
        "forearm": frames.quat_from_matrix(np.column_stack([[0, 0, 1], [-1, 0, 0], [0, -1, 0]])),
    }
    abduction = np.array([frames.quat_from_axis_angle([1, 0, 0], -a) for a in angles])  # about anterior x
    offsets = {"upperarm": np.radians(60.0), "forearm": np.radians(-45.0)}
    q_gs = {}
    for segment in ("upperarm", "forearm"):
        q_g_segment = frames.quat_multiply(q_gt, abduction)
        true_gs = frames.quat_multiply(q_g_segment, frames.quat_conjugate(nominal[segment]))
        q_gs[segment] = frames.quat_multiply(frames.quat_from_axis_angle([0, 0, 1], offsets[segment]), true_gs)
    reference = {segment: q[:1] for segment, q in q_gs.items()}
    for shared, expect_ok in ((False, True), (True, False)):
        alignment = kinematics.reference_pose_alignment(reference, nominal, shared_heading=shared)
        q_t = {
            s: kinematics.segment_orientations(q_gs[s], alignment.q_sensor_segment[s], alignment.trunk_of(s))
            for s in q_gs
        }
        elbow = kinematics.elbow_angles(q_t["upperarm"], q_t["forearm"])
        elevation = kinematics.shoulder_angles(q_t["upperarm"]).elevation_rad
        largest = np.degrees(np.max(np.abs(elbow.flexion_rad)))
        assert np.allclose(np.degrees(elevation), np.degrees(angles), atol=1e-6)  # one segment: always right
        assert (largest < 1e-6) == expect_ok, (shared, largest)
    assert np.isnan(kinematics.reference_pose_alignment(reference, nominal, shared_heading=False).heading_spread_rad)


def test_isb_angles_give_nan_for_lost_rows_and_leave_the_others_bit_identical():
    """A NaN row (a lost sample) gives NaN and is counted; the finite rows keep exactly the values they had."""
    q_upper = frames.quat_from_rotation(Rotation.random(60, random_state=21))
    q_fore = frames.quat_from_rotation(Rotation.random(60, random_state=22))
    q_upper[0] = [1, 0, 0, 0]  # hanging: the gimbal-locked branch runs too
    lossy_upper, lossy_fore = q_upper.copy(), q_fore.copy()
    lossy_upper[[4, 5]] = np.nan
    lossy_fore[9, 1] = np.nan
    lossy_fore[12] = [np.inf, 0, 0, 0]
    lost = np.zeros(60, bool)
    lost[[4, 5, 9, 12]] = True
    for side in ("right", "left"):
        clean, lossy = kin.shoulder_angles(q_upper, side), kin.shoulder_angles(lossy_upper, side)
        assert clean.lost_samples == 0 and lossy.lost_samples == 2
        for field in ("plane_of_elevation_rad", "elevation_rad", "axial_rotation_rad"):
            assert np.all(np.isnan(getattr(lossy, field)[[4, 5]]))
            assert np.array_equal(getattr(lossy, field)[~lost], getattr(clean, field)[~lost])
        clean, lossy = kin.elbow_angles(q_upper, q_fore, side), kin.elbow_angles(lossy_upper, lossy_fore, side)
        assert clean.lost_samples == 0 and lossy.lost_samples == 4
        for field in ("flexion_rad", "carrying_angle_rad", "pronation_rad"):
            assert np.all(np.isnan(getattr(lossy, field)[lost]))
            assert np.array_equal(getattr(lossy, field)[~lost], getattr(clean, field)[~lost])
        flexion = kin.elbow_flexion(lossy_upper, lossy_fore, side)
        assert np.all(np.isnan(flexion[lost])) and np.array_equal(flexion[~lost], clean.flexion_rad[~lost])
    inclination = kin.segment_inclination(lossy_upper)
    assert np.all(np.isnan(inclination[[4, 5]]))
    assert np.array_equal(inclination[~lost], kin.segment_inclination(q_upper)[~lost])
    # One lost orientation on its own: NaN, not the "zero norm" error scipy would raise.
    single = kin.elbow_angles([np.nan, 0, 0, 0], rot([0, -1, 0], 90.0))
    assert math.isnan(single.flexion_rad) and single.lost_samples == 1
    assert math.isnan(kin.shoulder_angles([np.nan] * 4).elevation_rad)


def test_a_zero_quaternion_is_an_error_naming_the_argument_and_the_row():
    rows = np.tile([1.0, 0, 0, 0], (5, 1))
    rows[3] = 0.0
    with pytest.raises(ValueError, match=r"q_t_forearm has a zero quaternion \(row 3\)"):
        kin.elbow_angles(np.tile([1.0, 0, 0, 0], (5, 1)), rows)
    with pytest.raises(ValueError, match=r"q_t_humerus has a zero quaternion \(row 3\)"):
        kin.shoulder_angles(rows)
    with pytest.raises(ValueError, match=r"q_t_segment has a zero quaternion"):
        kin.segment_inclination([0.0, 0, 0, 0])
    # The old positional construction still works; lost_samples defaults to 0.
    assert kin.ElbowAngles(np.zeros(1), np.zeros(1), np.zeros(1)).lost_samples == 0
