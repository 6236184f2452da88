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

Angles are radians; positions metres; quaternions scalar-first ``[w, x, y, z]``.

Modules
    :mod:`~limbkit.kinematics.alignment` (eq. 15 and the reference-pose alignment),
    :mod:`~limbkit.kinematics.positions` (eq. 16), :mod:`~limbkit.kinematics.joint_angles` (ISB),
    :mod:`~limbkit.kinematics.motion_range` (range of motion per repetition),
    :mod:`~limbkit.kinematics.functional_alignment` (the elbow's flexion axis from a movement); the axis conventions
    they share are in :mod:`~limbkit.kinematics._common`.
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
from limbkit.kinematics.joint_angles import (
    ElbowAngles,
    ShoulderAngles,
    elbow_angles,
    elbow_flexion,
    segment_inclination,
    shoulder_angles,
)
from limbkit.kinematics.motion_range import RangeOfMotion, range_of_motion
from limbkit.kinematics.positions import (
    ArmPositions,
    TwoSegmentArm,
    chain_positions,
    two_segment_positions,
    two_segment_positions_as_printed,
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
    "ArmPositions",
    "TwoSegmentArm",
    "chain_positions",
    "two_segment_positions",
    "two_segment_positions_as_printed",
    "RangeOfMotion",
    "range_of_motion",
]
