"""Upper-limb kinematics: segment orientations in the trunk frame, the paper's two-segment model, joint angles.

Frames
    Global G is North-West-Up (:mod:`limbkit.frames`). The trunk (shoulder) frame T has its origin at the shoulder
    (glenohumeral centre) and axes x anterior, y to the subject's left, z up: the ISB thorax axes (Wu et al.,
    J Biomech 38:981, 2005) relabelled as ``X_isb = x``, ``Y_isb = z``, ``Z_isb = -y`` so that T, like G, has z
    up. Each segment frame (upper arm, forearm) is parallel to T in the reference pose: arm hanging, elbow
    extended, thumb forward. Its z axis runs proximally along the segment (ISB Y), so the segment's distal joint
    is at ``length * (0, 0, -1)`` (:data:`SEGMENT_AXIS`) in segment axes.

Paper eq. 15-16 (Bai et al. 2020, Sec. III.B.2)
    (15) ``R_T,segment = R_TG R_GS R_S,segment``: a sensor's orientation ``R_GS`` taken into the trunk frame, times
    the sensor-to-segment alignment ``R_S,segment`` (:func:`segment_orientations`). The paper assumes the sensor x
    axis parallel to the segment, i.e. a known ``R_S,segment``; :func:`reference_pose_alignment` measures it from a
    static reference pose instead, since a strapped sensor is never exactly aligned.
    (16) ``P_elbow = R_T,upperarm (0, 0, -L1)``, ``P_wrist = R_T,forearm (0, 0, -L2) + P_elbow`` with the shoulder
    fixed at the origin (:func:`two_segment_positions`); :func:`two_segment_positions_as_printed` is the printed
    form with the sensor x axis along the segment, ``P(0) = (-L, 0, 0)`` in sensor axes. The chain is general
    (:func:`chain_positions`): a trunk sensor makes ``R_GT`` a series and adds a trunk segment whose end is the
    shoulder (a three-segment model) without changing anything else.

Joint angles (ISB recommendations, Wu et al. 2005)
    Shoulder (humerus relative to thorax), Y-X-Y: ``R = Ry(plane of elevation) Rx(-elevation) Ry(axial rotation)``
    in ISB axes; elevation is reported positive (ISB writes the rotation about X as a negative angle); plane 0 is
    abduction in the frontal plane, 90 deg forward flexion. At zero elevation plane and axial rotation are not
    separable (gimbal lock): there the plane is set to 0 and their sum is the axial rotation.
    Elbow (forearm relative to humerus), Z-X-Y: flexion about the humerus's Z (positive flexion, 0 with the elbow
    extended), carrying angle about the floating X, pronation about the forearm's Y (positive pronation).
    These are the right arm's conventions; for a left arm the lateral axis is mirrored (``side="left"``), so the
    same motion gives the same signs.

Joint angles for any joint (:mod:`~limbkit.kinematics.joints`)
    :func:`hinge_angle` is the rotation about a hinge axis fixed in the proximal body, by swing-twist decomposition
    of ``conj(q_proximal) * q_distal``: no gimbal lock at any angle, and the swing off the axis as a quality
    measure. :func:`joint_angles` picks a decomposition by name (:data:`JOINT_TYPES`): the ISB shoulder and elbow
    above, a hinge, a two-axis joint (``rot(j1, a1) zero rot(j2, a2)``, axes at any angle, e.g. flexion and
    pronation with a carrying angle) with the rotation it leaves unexplained, or a ball joint by Davenport or Euler
    angles with its gimbal-locked samples counted. A sample with a NaN gives NaN angles and is counted as lost.

Angles are radians; positions metres; quaternions scalar-first ``[w, x, y, z]``.

Modules
    :mod:`~limbkit.kinematics.alignment` (eq. 15 and the reference-pose alignment),
    :mod:`~limbkit.kinematics.positions` (eq. 16), :mod:`~limbkit.kinematics.isb_angles` (ISB),
    :mod:`~limbkit.kinematics.motion_range` (range of motion per repetition),
    :mod:`~limbkit.kinematics.functional_alignment` (the elbow's flexion axis from a movement); the axis conventions
    they share are in :mod:`~limbkit.kinematics._common`.

Hinge axis from raw inertial data
    :mod:`~limbkit.kinematics.joint_axis`: a hinge joint's axis in both sensor frames from the two gyroscopes
    (Seel et al. 2012) and, for its relative sign, the accelerometers (:func:`estimate_hinge_axis`), with
    uncertainty and an excitation verdict; no orientation or magnetometer needed.

Relative heading without a magnetometer
    :mod:`~limbkit.kinematics.heading_constraint`: the heading offset between two segments' 6D orientations from the
    joint's constraint (hinge: :func:`hinge_heading_offset`; two axes: :func:`two_dof_heading_offset`), fused by a
    Kalman filter or smoother; immune to magnetic disturbance, unobservable while the axis is vertical.

Sensor-to-segment calibration at any pose (:mod:`~limbkit.kinematics.segment_calibration`)
    :func:`arm_pose_orientations` inverts the ISB angles into segment orientations; :func:`known_pose_alignment`
    aligns the sensors in such a known (goniometer-measured, not necessarily straight) pose, with 6D sensors each
    one's heading fixed by the flexion axis; :func:`functional_segment_alignment` builds the segment frames from the
    flexion axis, the pronation axis (:func:`pronation_axis_from_movement`) and gravity in one static pose.
"""

from limbkit.kinematics._common import SEGMENT_AXIS, TRUNK_FROM_ISB
from limbkit.kinematics.alignment import (
    SegmentAlignment,
    mean_orientation,
    reference_pose_alignment,
    segment_orientations,
)
from limbkit.kinematics.functional_alignment import (
    FLEXION_AXIS_SEGMENT,
    MIN_FLEXION_RANGE_RAD,
    MIN_HINGE_FRACTION,
    HingeAxisError,
    HingeAxisFit,
    flexion_axis_in_sensors,
    functional_hinge_alignment,
    relative_angular_velocity,
)
from limbkit.kinematics.heading_constraint import (
    AMBIGUITY_EVIDENCE,
    RelativeHeading,
    heading_rotation,
    hinge_heading_offset,
    two_dof_heading_offset,
)
from limbkit.kinematics.isb_angles import (
    ElbowAngles,
    ShoulderAngles,
    elbow_angles,
    elbow_flexion,
    segment_inclination,
    shoulder_angles,
)
from limbkit.kinematics.joint_axis import (
    RESIDUAL_GYRO_BIAS_RAD_S,
    SOFT_TISSUE_LOWPASS_HZ,
    JointAxisEstimate,
    JointAxisWarning,
    estimate_hinge_axis,
    lowpass_rates,
)
from limbkit.kinematics.joints import (
    JOINT_TYPES,
    LOCK_TOLERANCE_RAD,
    HingeAngle,
    JointAngles,
    hinge_angle,
    joint_angles,
)
from limbkit.kinematics.motion_range import RangeOfMotion, range_of_motion
from limbkit.kinematics.positions import (
    ArmPositions,
    TwoSegmentArm,
    chain_positions,
    two_segment_positions,
    two_segment_positions_as_printed,
)
from limbkit.kinematics.segment_calibration import (
    ELBOW_FLEXION_RANGE_RAD,
    MIN_ANGLE_TO_FLEXION_RAD,
    MIN_PRONATION_RANGE_RAD,
    MIN_PRONATION_SHARE,
    PronationAxisFit,
    SegmentCalibration,
    arm_pose_orientations,
    functional_segment_alignment,
    known_pose_alignment,
    pronation_axis_from_movement,
)

__all__ = [
    "SEGMENT_AXIS",
    "TRUNK_FROM_ISB",
    "SegmentAlignment",
    "mean_orientation",
    "reference_pose_alignment",
    "segment_orientations",
    "FLEXION_AXIS_SEGMENT",
    "MIN_FLEXION_RANGE_RAD",
    "MIN_HINGE_FRACTION",
    "HingeAxisError",
    "HingeAxisFit",
    "flexion_axis_in_sensors",
    "functional_hinge_alignment",
    "relative_angular_velocity",
    "ElbowAngles",
    "ShoulderAngles",
    "elbow_angles",
    "elbow_flexion",
    "segment_inclination",
    "shoulder_angles",
    "JOINT_TYPES",
    "LOCK_TOLERANCE_RAD",
    "HingeAngle",
    "JointAngles",
    "hinge_angle",
    "joint_angles",
    "ArmPositions",
    "TwoSegmentArm",
    "chain_positions",
    "two_segment_positions",
    "two_segment_positions_as_printed",
    "RangeOfMotion",
    "range_of_motion",
    "RelativeHeading",
    "AMBIGUITY_EVIDENCE",
    "heading_rotation",
    "hinge_heading_offset",
    "two_dof_heading_offset",
    "ELBOW_FLEXION_RANGE_RAD",
    "MIN_ANGLE_TO_FLEXION_RAD",
    "MIN_PRONATION_RANGE_RAD",
    "MIN_PRONATION_SHARE",
    "PronationAxisFit",
    "SegmentCalibration",
    "arm_pose_orientations",
    "functional_segment_alignment",
    "known_pose_alignment",
    "pronation_axis_from_movement",
    "JointAxisEstimate",
    "JointAxisWarning",
    "estimate_hinge_axis",
    "lowpass_rates",
    "SOFT_TISSUE_LOWPASS_HZ",
    "RESIDUAL_GYRO_BIAS_RAD_S",
]
