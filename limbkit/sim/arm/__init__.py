"""Digital twin of the upper-limb tasks of the paper (E5-E9): a two-segment arm moved by minimum-jerk joints.

The arm
    A right arm of a seated subject whose trunk does not move. The shoulder (glenohumeral centre) is the origin of
    the trunk frame T: x anterior, y to the subject's left, z up (ISB thorax axes relabelled: X_isb = x,
    Y_isb = z, Z_isb = -y). T is upright and faces :data:`TRUNK_HEADING_DEG` west of magnetic north, so
    ``R_GT = Rz(heading)``. Upper arm and forearm are rigid segments of lengths :data:`UPPER_ARM_M` and
    :data:`FOREARM_M` (Winter's segment-length fractions of body height). Each segment frame is parallel to T in
    the reference pose (arm hanging, elbow extended, thumb forward); its z axis runs proximally along the
    segment, so the distal joint is at ``(0, 0, -L)`` in segment axes.

Joint coordinates (ISB, Wu et al., J Biomech 38:981, 2005)
    ``q = (plane_of_elevation, elevation, axial_rotation, elbow_flexion, pronation)`` in radians:
    ``R_T,humerus = Rz(plane) Rx(-elevation) Rz(axial)`` (ISB Y-X-Y with ISB's negative elevation, written in T's
    axes) and ``R_humerus,forearm = R_-y(flexion) Rz(pronation)`` (ISB Z-X-Y with zero carrying angle). Each
    coordinate is a sum of minimum-jerk submovements (Flash and Hogan 1985; overlapping submovements model the
    segmented, less smooth movement of a patient, as in Rohrer et al., J Neurosci 22:8297, 2002), so joint
    angles, rates and accelerations are analytic; segment angular rates and accelerations follow exactly from the
    composition of the elementary rotations (:func:`compose_rotations`), positions and accelerations from rigid-body
    kinematics.

The devices
    MTx, PS Move and phone units are the bench's units (the same tracksys label is the same physical unit with
    the same drawn parameters, :func:`limbkit.sim.sensors.draw_unit`), strapped to the segments with

    * an attachment misalignment per session and device: a rotation about a random axis by up to
      :data:`ATTACHMENT_MISALIGNMENT_DEG` (an assumption: placement by eye; no source measures it);
    * for the bulky PS Move (145 g, 200 x 46 mm), soft-tissue wobble: the housing is a rigid body rocking about
      its skin contact on a spring-damper (:class:`WobbleModel`), driven by the segment's motion and by gravity
      acting on its centre of mass 23 mm above the skin. Its stiffness comes from the tangential soft-tissue
      stiffness measured under skin markers (330-1900 N/m, Karlsson and Tranberg, Hum Mov Sci 18:627, 1999),
      drawn per session. The light, flat MTx (30 g) and the phone are modelled as rigidly attached;
    * a clock start offset per session and kind of device (:data:`CLOCK_START_OFFSET_MAX_S`; the two MTx share
      their Xbus Master's clock, the two Moves their host program's): each system's time starts when it was
      started, ``t_device = t_true - start_offset_s``, which is what :mod:`limbkit.sync` must undo. The offset is
      a multiple of the truth period, so every device sample instant is a truth sample instant.

The truth recording (tracksys ``truth``, at the least common multiple of the device rates, on the true clock)
    ``upperarm_ori`` / ``forearm_ori``: segment orientations ``R_G,segment``; ``upperarm_gyr`` / ``forearm_gyr``:
    their angular rates relative to G in segment axes; ``elbow_pos`` / ``wrist_pos``: joint positions in the
    trunk frame T (shoulder at the origin); for every wobbling device ``<tracksys>_ori`` / ``<tracksys>_gyr``:
    the true orientation ``R_GS`` and rate of its sensor frame. The sidecar gives the geometry, ``R_GT``, every
    device's segment, static mounting ``R_segment,S``, lever arm, clock offset and wobble parameters;
    :func:`device_truth` turns them into one device's exact orientation and rate at its own samples.

Tasks (subject ``bench``; the arm is simulated, no person was recorded)
    ``abductionHealthy`` runs 1 and 2 (E5 healthy ROM and E9 test-retest: two trials of two abduction/adduction
    cycles to about 140 deg with different timing), ``abductionPatient`` (E5: restricted, segmented abduction to
    about 30 deg), ``elbowExtension`` (E6: phone and MTx on the forearm, elbow through about 150 deg, upper arm
    still), ``ninePeg`` (E7: nine-hole peg test, 3 x 3 holes 3 cm apart, one wrist path per peg from a bowl) and
    ``beanBag`` (E8: five bags moved about 30 cm).

A person's repetitions (the plan depends on the seed)
    A protocol's plan is ``protocol.plan(seed)``. In the three cyclic tasks (both healthy abduction runs, the
    patient's abduction, the elbow extension) every cycle's peak angle and the durations of its movement up, its
    hold, its movement down and the hold before the next cycle are drawn around the nominal ones
    (:func:`draw_cycles`, a stream :func:`plan_rng` keyed by seed, task and run), with the cycle-to-cycle spreads
    of real people's repeated abductions and elbow flexions measured on the WISE recordings
    (:data:`ABDUCTION_CYCLE_VARIATION`, :data:`ELBOW_CYCLE_VARIATION`; the patient: :data:`PATIENT_CYCLE_VARIATION`,
    a stand-in). So no two cycles, and not the two test-retest runs, are alike; the runs' nominal timings still
    differ. Not modelled (not measurable on WISE, one trial per exercise and side): a change of the movement's
    shape from one trial to the next (velocity profile, plane of elevation). The peg and bag plans do not vary.
    ``plan(None)`` is the nominal plan (every cycle the same). The drawn cycles are in the truth sidecar
    (``limbkit.plan_variation``).

One device alone (for the device twins, :mod:`limbkit.devices.twins`)
    :func:`simulate_arm_device` straps one unit to the upper arm or the forearm with the task's nominal mounting of
    a device of its kind there (:func:`nominal_mount`), at its single-unit rate, optionally after a longer rest in
    the reference pose; :meth:`ArmDeviceSession.truth` gives the arm (:class:`ArmTruth`) at any task time. The arm
    performs the plan of the dataset's session of that task under the same seed. It adds nothing to the simulated
    dataset: the dataset's sessions draw exactly what they drew before.

Modules: :mod:`~limbkit.sim.arm.anthropometry` (the subject, the table, the attachment and wobble model),
:mod:`~limbkit.sim.arm.rotations`, :mod:`~limbkit.sim.arm.joint_plans`, :mod:`~limbkit.sim.arm.geometry` (forward
and inverse kinematics), :mod:`~limbkit.sim.arm.task_plans`, :mod:`~limbkit.sim.arm.mounts`,
:mod:`~limbkit.sim.arm.devices` (a device's set-up and sensor trajectory in a session),
:mod:`~limbkit.sim.arm.sessions` (the protocols and their sessions) and :mod:`~limbkit.sim.arm.single_device`;
their public names are importable from here. A device's exact truth is :func:`limbkit.sim.truth.device_truth`
(also ``limbkit.sim.arm.device_truth``).

The arm imports no algorithm (ARCHITECTURE.md): it has its own forward and inverse kinematics.
"""

from limbkit.sim.arm.anthropometry import (
    ATTACHMENT_MISALIGNMENT_DEG,
    BAG_COUNT,
    BAG_END_T_M,
    BAG_SPREAD_M,
    BAG_START_T_M,
    BODY_HEIGHT_M,
    CLOCK_START_OFFSET_MAX_S,
    FOREARM_M,
    FOREARM_RADIUS_M,
    LIFT_M,
    PEG_BOARD_FIRST_HOLE_T_M,
    PEG_BOWL_RADIUS_M,
    PEG_BOWL_T_M,
    PEG_SPACING_M,
    PRONATION_AT_TABLE_DEG,
    SWIVEL_DEG,
    TABLE_EDGE_VIA_T_M,
    TABLE_Z_M,
    TRUNK_HEADING_DEG,
    UPPER_ARM_M,
    UPPER_ARM_RADIUS_M,
    WOBBLE,
    WOBBLE_INTEGRATION_FACTOR,
    WRIST_ABOVE_TABLE_M,
    WobbleModel,
)
from limbkit.sim.arm.devices import (
    ArmSessionMotion,
    DeviceSetup,
    attachment_rotation,
    clock_start_offset_s,
    device_sample_index,
    device_setup,
    mount_description,
    session_motion,
    trajectory_subset,
    wobble_rotation,
    wobble_stiffness_n_per_m,
)
from limbkit.sim.arm.geometry import (
    ArmGeometry,
    ArmMotion,
    arm_motion,
    hanging_posture,
    nearest_branch,
    segment_rotations,
    shoulder_coordinates,
    wrist_posture,
)
from limbkit.sim.arm.joint_plans import (
    JOINTS,
    JointPlan,
    JointState,
    Submovement,
    delayed_plan,
)
from limbkit.sim.arm.mounts import (
    SEGMENTS,
    ArmMount,
    phone_devices,
    two_segment_devices,
)
from limbkit.sim.arm.rotations import (
    X_AXIS,
    Y_AXIS,
    Z_AXIS,
    axis_rotation,
    compose_rotations,
    trajectory_rotated,
)
from limbkit.sim.arm.sessions import (
    ARM_MODEL_VERSION,
    ARM_TASKS,
    JOINT_CONVENTION,
    ArmProtocol,
    arm_protocol,
    arm_protocols,
    device_recording,
    simulate_arm_session,
)
from limbkit.sim.arm.single_device import (
    ArmDeviceSession,
    ArmTruth,
    nominal_mount,
    simulate_arm_device,
)
from limbkit.sim.arm.task_plans import (
    ABDUCTION_CYCLE_VARIATION,
    ABDUCTION_CYCLES,
    ABDUCTION_HEALTHY_DEG,
    ABDUCTION_TIMING_S,
    CYCLE_DRAW_TRUNCATION_SD,
    CYCLE_PHASES,
    ELBOW_CYCLE_VARIATION,
    ELBOW_CYCLES,
    ELBOW_FLEXION_DEG,
    ELBOW_TIMING_S,
    PATIENT_CYCLE_VARIATION,
    PATIENT_DOWN_SUBMOVEMENTS,
    PATIENT_ELBOW_FLEXION_DEG,
    PATIENT_HOLD_S,
    PATIENT_PLANE_DEG,
    PATIENT_TIMING_S,
    PATIENT_UP_SUBMOVEMENTS,
    REST_S,
    CycleVariation,
    abduction_healthy_plan,
    abduction_patient_plan,
    bag_places_t_m,
    bean_bag_plan,
    draw_cycles,
    elbow_extension_plan,
    nine_peg_plan,
    peg_holes_t_m,
    peg_pickups_t_m,
    plan_rng,
)
from limbkit.sim.truth import device_truth

__all__ = [
    "BODY_HEIGHT_M",
    "UPPER_ARM_M",
    "FOREARM_M",
    "UPPER_ARM_RADIUS_M",
    "FOREARM_RADIUS_M",
    "TRUNK_HEADING_DEG",
    "TABLE_Z_M",
    "WRIST_ABOVE_TABLE_M",
    "LIFT_M",
    "SWIVEL_DEG",
    "PRONATION_AT_TABLE_DEG",
    "TABLE_EDGE_VIA_T_M",
    "PEG_SPACING_M",
    "PEG_BOARD_FIRST_HOLE_T_M",
    "PEG_BOWL_T_M",
    "PEG_BOWL_RADIUS_M",
    "BAG_START_T_M",
    "BAG_END_T_M",
    "BAG_SPREAD_M",
    "BAG_COUNT",
    "ATTACHMENT_MISALIGNMENT_DEG",
    "CLOCK_START_OFFSET_MAX_S",
    "WobbleModel",
    "WOBBLE",
    "WOBBLE_INTEGRATION_FACTOR",
    "X_AXIS",
    "Y_AXIS",
    "Z_AXIS",
    "axis_rotation",
    "compose_rotations",
    "trajectory_rotated",
    "JOINTS",
    "Submovement",
    "JointState",
    "JointPlan",
    "delayed_plan",
    "ArmGeometry",
    "ArmMotion",
    "segment_rotations",
    "arm_motion",
    "shoulder_coordinates",
    "wrist_posture",
    "nearest_branch",
    "hanging_posture",
    "REST_S",
    "ABDUCTION_HEALTHY_DEG",
    "ABDUCTION_TIMING_S",
    "ABDUCTION_CYCLES",
    "PATIENT_PLANE_DEG",
    "PATIENT_UP_SUBMOVEMENTS",
    "PATIENT_DOWN_SUBMOVEMENTS",
    "PATIENT_HOLD_S",
    "PATIENT_ELBOW_FLEXION_DEG",
    "ELBOW_FLEXION_DEG",
    "ELBOW_TIMING_S",
    "ELBOW_CYCLES",
    "CycleVariation",
    "ABDUCTION_CYCLE_VARIATION",
    "ELBOW_CYCLE_VARIATION",
    "PATIENT_CYCLE_VARIATION",
    "CYCLE_DRAW_TRUNCATION_SD",
    "CYCLE_PHASES",
    "plan_rng",
    "draw_cycles",
    "abduction_healthy_plan",
    "PATIENT_TIMING_S",
    "abduction_patient_plan",
    "elbow_extension_plan",
    "peg_holes_t_m",
    "peg_pickups_t_m",
    "bag_places_t_m",
    "nine_peg_plan",
    "bean_bag_plan",
    "ArmMount",
    "two_segment_devices",
    "phone_devices",
    "SEGMENTS",
    "attachment_rotation",
    "clock_start_offset_s",
    "wobble_stiffness_n_per_m",
    "DeviceSetup",
    "device_setup",
    "wobble_rotation",
    "ArmSessionMotion",
    "session_motion",
    "trajectory_subset",
    "device_sample_index",
    "mount_description",
    "ARM_MODEL_VERSION",
    "ArmProtocol",
    "arm_protocols",
    "ARM_TASKS",
    "arm_protocol",
    "JOINT_CONVENTION",
    "simulate_arm_session",
    "device_recording",
    "nominal_mount",
    "ArmTruth",
    "ArmDeviceSession",
    "simulate_arm_device",
    "device_truth",
]
