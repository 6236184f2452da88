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
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from limbkit import frames

SEGMENT_AXIS = np.array([0.0, 0.0, -1.0])
"""Unit vector from a segment's proximal to its distal joint, in segment axes."""

TRUNK_FROM_ISB = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
"""Columns: the ISB X, Y, Z axes in trunk (T) coordinates (``X = x``, ``Y = z``, ``Z = -y``)."""

_MIRROR_ISB_Z = np.diag([1.0, 1.0, -1.0])


def _quats(q, name: str) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != 4 or q.ndim not in (1, 2):
        raise ValueError(f"{name} must be scalar-first quaternions of shape (4,) or (N, 4), got {q.shape}")
    return q


def _check_length(value: float, name: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a positive length in metres, got {value!r}")
    return value


# ----------------------------------------------------------------------------------------------------------------
# Orientations in the trunk frame (eq. 15) and the sensor-to-segment alignment
# ----------------------------------------------------------------------------------------------------------------


def segment_orientations(q_gs, q_sensor_segment, q_gt=None) -> np.ndarray:
    """Paper eq. 15 with the alignment: ``R_T,segment = R_GT^T R_GS R_S,segment``.

    Parameters
    ----------
    q_gs : (N, 4) or (4,) array_like
        Sensor orientation ``R_GS``.
    q_sensor_segment : (4,) array_like
        Alignment ``R_S,segment`` (segment axes -> sensor axes), e.g. from :func:`reference_pose_alignment`.
    q_gt : (4,) or (N, 4) array_like, optional
        Trunk orientation ``R_GT``: constant for a still trunk, a series from a trunk sensor. Identity when
        omitted (then the result is the segment orientation in G).

    Returns
    -------
    numpy.ndarray
        ``R_T,segment`` with the shape of ``q_gs``.
    """
    q_gs = _quats(q_gs, "q_gs")
    q_ss = _quats(q_sensor_segment, "q_sensor_segment")
    q = frames.quat_multiply(q_gs, q_ss)
    if q_gt is not None:
        q = frames.quat_multiply(frames.quat_conjugate(_quats(q_gt, "q_gt")), q)
    return frames.quat_normalize(q)


def mean_orientation(q) -> np.ndarray:
    """Average orientation of a quaternion series (the eigenvector of ``sum q q^T`` with the largest eigenvalue,
    Markley et al., J Guid Control Dyn 30:1193, 2007); insensitive to the sign of each quaternion.
    """
    q = _quats(q, "q")
    q = q.reshape(-1, 4)
    if not np.all(np.isfinite(q)):
        raise ValueError("mean_orientation: the quaternions contain NaN or inf")
    _, vectors = np.linalg.eigh(q.T @ q)
    return frames.quat_canonical(vectors[:, -1])


def _yaw_of(matrix: np.ndarray) -> float:
    """The rotation angle about z of the z-rotation nearest to ``matrix`` (Frobenius norm)."""
    return float(np.arctan2(matrix[1, 0] - matrix[0, 1], matrix[0, 0] + matrix[1, 1]))


@dataclass(frozen=True)
class SegmentAlignment:
    """Sensor-to-segment alignment measured in a static reference pose.

    Attributes
    ----------
    q_gt : numpy.ndarray
        (4,) trunk orientation ``R_GT`` (given, or the upright frame facing the segments' mean heading).
    q_sensor_segment : dict
        Segment name -> (4,) ``R_S,segment``.
    tilt_correction_rad : dict
        Segment name -> angle between the segment axis the nominal mounting predicts and the reference pose's:
        how far off the nominal mounting was, in the part gravity reveals.
    heading_spread_rad : float
        Largest difference between the headings the segments give for the trunk (0 for one segment; NaN when the
        sensors share no heading reference, where the difference means nothing).
    mode : str
        ``"pose"`` or ``"tilt"`` (see :func:`reference_pose_alignment`).
    q_gt_segment : dict or None
        Segment name -> the trunk orientation in *that sensor's* global frame, when the sensors share no heading
        reference (6D estimates: each heading starts wherever its filter put it); None when they share one (a
        magnetometer, or one trunk given). Use :meth:`trunk_of`.
    """

    q_gt: np.ndarray
    q_sensor_segment: dict
    tilt_correction_rad: dict
    heading_spread_rad: float
    mode: str
    q_gt_segment: dict | None = None

    def trunk_of(self, segment: str) -> np.ndarray:
        """``R_GT`` to take ``segment``'s sensor orientation into the trunk frame (eq. 15)."""
        if self.q_gt_segment is not None:
            return self.q_gt_segment[segment]
        return self.q_gt


def reference_pose_alignment(
    q_gs_reference: Mapping[str, np.ndarray],
    q_segment_sensor_nominal: Mapping[str, np.ndarray],
    *,
    q_t_segment_reference: Mapping[str, np.ndarray] | None = None,
    q_gt=None,
    mode: str = "pose",
    shared_heading: bool = True,
) -> SegmentAlignment:
    """Sensor-to-segment alignment from a static reference pose (arm hanging by default).

    Parameters
    ----------
    q_gs_reference : dict
        Segment name -> the sensor orientations ``R_GS`` during the static pose ((M, 4); averaged here) or their
        mean (4,).
    q_segment_sensor_nominal : dict
        Segment name -> nominal mounting ``R_segment,S`` (how the sensor was meant to be strapped on, e.g. x along
        the segment towards the proximal joint); it fixes what gravity cannot in ``mode="tilt"`` and gives the
        first guess of the trunk heading.
    q_t_segment_reference : dict, optional
        Segment name -> ``R_T,segment`` in the reference pose; identity (arm hanging, elbow extended, thumb
        forward) by default. Another pose (e.g. the arm abducted to 90 deg) is given here.
    q_gt : (4,) array_like, optional
        Trunk orientation when it is known (a trunk sensor); otherwise T is upright and faces the mean heading
        of the segments' nominal orientations.
    mode : {"pose", "tilt"}
        ``"pose"``: the subject holds the reference pose exactly, so ``R_S,segment = R_GS^T R_GT R_T,segment``
        (corrects every axis, including rotations about the segment's long axis; valid when the pose is
        well-defined, like the hanging arm with the thumb forward). ``"tilt"``: only the direction of the segment
        axis is corrected (the smallest rotation taking the nominal segment axis onto the reference pose's);
        rotations about the segment axis stay as nominal.
    shared_heading : bool
        True when the sensors' orientations share one heading reference (magnetic north: 9D estimates, the MTx's
        own). False for 6D estimates, whose headings each start wherever the filter put them: then every segment
        gets its own trunk frame (``q_gt_segment``), upright and facing that segment's own heading in the pose,
        so that each sensor's arbitrary heading cancels. With one common trunk a heading offset ``H`` between two
        sensors would turn the axes of every later rotation of one segment by ``H`` about the vertical (an
        abduction read as elbow flexion). Ignored when ``q_gt`` is given.

    Returns
    -------
    SegmentAlignment

    Raises
    ------
    ValueError
        On an unknown mode, a segment without a nominal mounting, or (tilt mode) a segment whose nominal axis is
        opposite to the reference axis (the smallest rotation is then not unique).
    """
    if mode not in ("pose", "tilt"):
        raise ValueError(f"mode must be 'pose' or 'tilt', got {mode!r}")
    names = list(q_gs_reference)
    if not names:
        raise ValueError("reference_pose_alignment needs at least one segment")
    missing = [n for n in names if n not in q_segment_sensor_nominal]
    if missing:
        raise ValueError(f"no nominal mounting for segment(s) {missing}; give q_segment_sensor_nominal[...] for each")
    reference = {n: np.array([1.0, 0.0, 0.0, 0.0]) for n in names}
    if q_t_segment_reference is not None:
        reference.update({n: _quats(q, f"q_t_segment_reference[{n!r}]") for n, q in q_t_segment_reference.items()})
    mean_gs = {}
    nominal_g = {}
    for name in names:
        q = _quats(q_gs_reference[name], f"q_gs_reference[{name!r}]")
        mean_gs[name] = mean_orientation(q) if q.ndim == 2 else frames.quat_normalize(q)
        q_s_seg = frames.quat_conjugate(_quats(q_segment_sensor_nominal[name], f"q_segment_sensor_nominal[{name!r}]"))
        nominal_g[name] = frames.quat_multiply(mean_gs[name], q_s_seg)  # R_G,segment if mounted as intended
    own_gt = None
    if q_gt is None:
        headings = []
        for name in names:
            implied_gt = frames.quat_to_matrix(
                frames.quat_multiply(nominal_g[name], frames.quat_conjugate(reference[name]))
            )
            headings.append(_yaw_of(implied_gt))
        mean_heading = float(np.arctan2(np.mean(np.sin(headings)), np.mean(np.cos(headings))))
        deviation = frames.wrap_angle(np.array(headings) - mean_heading)
        spread = float(np.max(deviation) - np.min(deviation))
        q_gt_used = frames.quat_from_axis_angle([0.0, 0.0, 1.0], mean_heading)
        if not shared_heading:
            own_gt = {
                name: frames.quat_from_axis_angle([0.0, 0.0, 1.0], h) for name, h in zip(names, headings, strict=True)
            }
            spread = float("nan")
    else:
        q_gt_used = frames.quat_normalize(_quats(q_gt, "q_gt"))
        spread = 0.0
    alignment, tilt = {}, {}
    for name in names:
        trunk = own_gt[name] if own_gt is not None else q_gt_used
        target_g = frames.quat_multiply(trunk, reference[name])  # R_G,segment in the reference pose
        measured_axis = frames.rotate_to_global(nominal_g[name], SEGMENT_AXIS)
        target_axis = frames.rotate_to_global(target_g, SEGMENT_AXIS)
        tilt[name] = float(np.arccos(np.clip(measured_axis @ target_axis, -1.0, 1.0)))
        if mode == "pose":
            corrected_g = target_g
        else:
            corrected_g = frames.quat_multiply(_smallest_rotation(measured_axis, target_axis, name), nominal_g[name])
        alignment[name] = frames.quat_canonical(frames.quat_multiply(frames.quat_conjugate(mean_gs[name]), corrected_g))
    return SegmentAlignment(q_gt_used, alignment, tilt, spread, mode, own_gt)


def _smallest_rotation(a: np.ndarray, b: np.ndarray, name: str) -> np.ndarray:
    axis = np.cross(a, b)
    s, c = float(np.linalg.norm(axis)), float(a @ b)
    if s < 1e-12:
        if c > 0:
            return np.array([1.0, 0.0, 0.0, 0.0])
        raise ValueError(
            f"segment {name!r}: the nominal segment axis is opposite to the reference pose's; the "
            "nominal mounting is wrong by 180 deg"
        )
    return frames.quat_from_axis_angle(axis / s, np.arctan2(s, c))


# ----------------------------------------------------------------------------------------------------------------
# Positions (eq. 16)
# ----------------------------------------------------------------------------------------------------------------


def chain_positions(q_t_segments: Sequence, lengths_m: Sequence[float], origin_m=None) -> list[np.ndarray]:
    """Joint positions of a serial chain of segments: ``P_(k+1) = P_k + R_k (L_k SEGMENT_AXIS)``.

    Parameters
    ----------
    q_t_segments : sequence of (N, 4) or (4,)
        Orientation of each segment in the chain's frame, proximal first.
    lengths_m : sequence of float
        Length of each segment, m.
    origin_m : (3,) or (N, 3) array_like, optional
        Position of the first segment's proximal joint (the shoulder in the two-segment model, which the paper
        fixes at the origin; a moving point in a three-segment model). Zero by default.

    Returns
    -------
    list of numpy.ndarray
        ``len(q_t_segments) + 1`` position arrays: the origin, then each segment's distal joint.
    """
    if len(q_t_segments) != len(lengths_m):
        raise ValueError(f"{len(q_t_segments)} segment orientations but {len(lengths_m)} lengths")
    qs = [_quats(q, f"q_t_segments[{i}]") for i, q in enumerate(q_t_segments)]
    shape = np.broadcast_shapes(*(q.shape[:-1] for q in qs)) + (3,)
    position = np.broadcast_to(np.zeros(3) if origin_m is None else np.asarray(origin_m, dtype=float), shape)
    out = [np.array(position, dtype=float)]
    for i, (q, length) in enumerate(zip(qs, lengths_m, strict=True)):
        vector = _check_length(length, f"lengths_m[{i}]") * SEGMENT_AXIS
        position = position + frames.rotate_to_global(q, np.broadcast_to(vector, q.shape[:-1] + (3,)))
        out.append(position)
    return out


@dataclass(frozen=True)
class ArmPositions:
    """Shoulder, elbow and wrist positions (N, 3) in the trunk frame, m."""

    shoulder_m: np.ndarray
    elbow_m: np.ndarray
    wrist_m: np.ndarray


def two_segment_positions(
    q_t_upperarm, q_t_forearm, *, upper_arm_m: float, forearm_m: float, shoulder_m=None
) -> ArmPositions:
    """Paper eq. 16: elbow and wrist from the two segment orientations, the shoulder fixed (at the origin).

    Parameters
    ----------
    q_t_upperarm, q_t_forearm : (N, 4) array_like
        ``R_T,segment`` from :func:`segment_orientations`.
    upper_arm_m, forearm_m : float
        Measured segment lengths (shoulder to elbow axis, elbow axis to wrist), m.
    shoulder_m : (3,) or (N, 3) array_like, optional
        Shoulder position in T; the origin by default.
    """
    shoulder, elbow, wrist = chain_positions([q_t_upperarm, q_t_forearm], [upper_arm_m, forearm_m], shoulder_m)
    return ArmPositions(shoulder, elbow, wrist)


def two_segment_positions_as_printed(
    q_sh_s_upper, q_sh_s_fore, *, upper_arm_m: float, forearm_m: float
) -> ArmPositions:
    """Paper eq. 16 as printed: ``P_elbow = R^sh_s,elbow (-L1, 0, 0)``, ``P_wrist = R^sh_s,wrist (-L2, 0, 0) +
    P_elbow`` with ``R^sh_s`` the sensors' own orientations in the shoulder frame (eq. 15 without alignment).

    Valid when each sensor's x axis points exactly along its segment towards the proximal joint; it equals
    :func:`two_segment_positions` with the alignment that maps segment z onto sensor x.
    """
    l1 = _check_length(upper_arm_m, "upper_arm_m")
    l2 = _check_length(forearm_m, "forearm_m")
    q1 = _quats(q_sh_s_upper, "q_sh_s_upper")
    q2 = _quats(q_sh_s_fore, "q_sh_s_fore")
    elbow = frames.rotate_to_global(q1, np.broadcast_to([-l1, 0.0, 0.0], q1.shape[:-1] + (3,)))
    wrist = frames.rotate_to_global(q2, np.broadcast_to([-l2, 0.0, 0.0], q2.shape[:-1] + (3,))) + elbow
    return ArmPositions(np.zeros_like(elbow), elbow, wrist)


@dataclass(frozen=True)
class TwoSegmentArm:
    """The paper's two-segment model with its sensor-to-segment alignment: eq. 15 and 16 in one object.

    Build it from a static reference pose with :meth:`from_reference_pose`, then turn sensor orientations into
    segment orientations (:meth:`segment_orientations`) and joint positions (:meth:`positions`). Both sensors'
    orientations must be on one time base (synchronise them first, :mod:`limbkit.sync`).

    Attributes
    ----------
    upper_arm_m, forearm_m : float
        Segment lengths, m.
    alignment : SegmentAlignment
        ``R_GT`` and each segment's ``R_S,segment`` (keys ``"upperarm"``, ``"forearm"``).
    """

    upper_arm_m: float
    forearm_m: float
    alignment: SegmentAlignment

    @classmethod
    def from_reference_pose(
        cls,
        q_gs_upperarm,
        q_gs_forearm,
        *,
        upper_arm_m: float,
        forearm_m: float,
        nominal_upperarm,
        nominal_forearm,
        q_gt=None,
        mode: str = "pose",
        shared_heading: bool = True,
    ) -> TwoSegmentArm:
        """Align both sensors in a static reference pose (see :func:`reference_pose_alignment`).

        ``q_gs_*`` are the sensor orientations during the pose ((M, 4) or their mean); ``nominal_*`` the nominal
        mountings ``R_segment,S``; ``shared_heading=False`` for 6D orientations (no magnetometer), whose headings
        are each arbitrary.
        """
        alignment = reference_pose_alignment(
            {"upperarm": q_gs_upperarm, "forearm": q_gs_forearm},
            {"upperarm": nominal_upperarm, "forearm": nominal_forearm},
            q_gt=q_gt,
            mode=mode,
            shared_heading=shared_heading,
        )
        return cls(_check_length(upper_arm_m, "upper_arm_m"), _check_length(forearm_m, "forearm_m"), alignment)

    def segment_orientations(self, q_gs_upperarm, q_gs_forearm) -> tuple[np.ndarray, np.ndarray]:
        """Eq. 15: ``(R_T,upperarm, R_T,forearm)`` from the two sensors' ``R_GS``."""
        a = self.alignment
        return (
            segment_orientations(q_gs_upperarm, a.q_sensor_segment["upperarm"], a.trunk_of("upperarm")),
            segment_orientations(q_gs_forearm, a.q_sensor_segment["forearm"], a.trunk_of("forearm")),
        )

    def positions(self, q_gs_upperarm, q_gs_forearm) -> ArmPositions:
        """Eq. 16: shoulder (origin), elbow and wrist in the trunk frame."""
        q_upper, q_fore = self.segment_orientations(q_gs_upperarm, q_gs_forearm)
        return two_segment_positions(q_upper, q_fore, upper_arm_m=self.upper_arm_m, forearm_m=self.forearm_m)


# ----------------------------------------------------------------------------------------------------------------
# Joint angles (ISB)
# ----------------------------------------------------------------------------------------------------------------


def _isb_matrices(q, side: str) -> np.ndarray:
    if side not in ("right", "left"):
        raise ValueError(f"side must be 'right' or 'left', got {side!r}")
    r = frames.quat_to_matrix(q)
    r_isb = TRUNK_FROM_ISB.T @ r @ TRUNK_FROM_ISB
    if side == "left":
        r_isb = _MIRROR_ISB_Z @ r_isb @ _MIRROR_ISB_Z
    return r_isb


@dataclass(frozen=True)
class ShoulderAngles:
    """ISB Y-X-Y angles of the humerus relative to the thorax (rad); see the module docstring."""

    plane_of_elevation_rad: np.ndarray
    elevation_rad: np.ndarray
    axial_rotation_rad: np.ndarray


@dataclass(frozen=True)
class ElbowAngles:
    """ISB Z-X-Y angles of the forearm relative to the humerus (rad)."""

    flexion_rad: np.ndarray
    carrying_angle_rad: np.ndarray
    pronation_rad: np.ndarray


_LOCK_TOLERANCE = 1e-7


def shoulder_angles(q_t_humerus, side: str = "right") -> ShoulderAngles:
    """Shoulder angles (ISB Y-X-Y) from the upper-arm orientation in the trunk frame.

    Elevation is in ``[0, pi]`` (0 with the arm hanging); plane of elevation and axial rotation in
    ``[-pi, pi)``. Where the elevation is within 1e-7 rad of 0 or pi the plane is set to 0.
    """
    q = _quats(q_t_humerus, "q_t_humerus")
    r_isb = _isb_matrices(q, side)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy's gimbal-lock warning: handled below
        a, b, c = np.moveaxis(Rotation.from_matrix(r_isb).as_euler("YXY"), -1, 0)
    # R = Ry(a) Rx(b) Ry(c) = Ry(a + pi) Rx(-b) Ry(c + pi): ISB's negative elevation, reported as b >= 0.
    plane = frames.wrap_angle(a + np.pi)
    axial = frames.wrap_angle(c + np.pi)
    locked = np.sin(b) < _LOCK_TOLERANCE
    if np.any(locked):
        # Ry(a) Rx(0) Ry(c) = Ry(a + c) and Ry(a) Rx(pi) Ry(c) = Ry(a - c) Rx(pi) = Rx(-pi) Ry(c - a): with the
        # plane set to 0 the rest is axial rotation.
        plane = np.where(locked, 0.0, plane)
        axial = np.where(locked, frames.wrap_angle(np.where(b < 0.5 * np.pi, a + c, c - a)), axial)
    return ShoulderAngles(plane, b, axial)


def elbow_angles(q_t_humerus, q_t_forearm, side: str = "right") -> ElbowAngles:
    """Elbow angles (ISB Z-X-Y) of the forearm relative to the humerus: flexion, carrying angle, pronation."""
    q_rel = frames.quat_multiply(
        frames.quat_conjugate(_quats(q_t_humerus, "q_t_humerus")), _quats(q_t_forearm, "q_t_forearm")
    )
    r_isb = _isb_matrices(q_rel, side)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        flexion, carrying, pronation = np.moveaxis(Rotation.from_matrix(r_isb).as_euler("ZXY"), -1, 0)
    return ElbowAngles(flexion, carrying, pronation)


def elbow_flexion(q_t_humerus, q_t_forearm, side: str = "right") -> np.ndarray:
    """Elbow flexion (rad, ISB Z-X-Y first angle): 0 with the elbow extended, positive in flexion."""
    return elbow_angles(q_t_humerus, q_t_forearm, side).flexion_rad


def segment_inclination(q_t_segment) -> np.ndarray:
    """Angle (rad) between a segment's proximal-to-distal axis and straight down: 0 hanging, pi/2 horizontal.

    For the upper arm it equals the ISB elevation; unlike a decomposition it has no singularity.
    """
    axis = frames.rotate_to_global(_quats(q_t_segment, "q_t_segment"), SEGMENT_AXIS)
    return np.arccos(np.clip(-axis[..., 2], -1.0, 1.0))


# ----------------------------------------------------------------------------------------------------------------
# Range of motion per repetition
# ----------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RangeOfMotion:
    """Range of motion of a joint angle, per repetition.

    Attributes
    ----------
    peak_rad : numpy.ndarray
        (K,) largest angle of each repetition.
    trough_rad : numpy.ndarray
        (K,) smallest angle of each repetition.
    arc_rad : numpy.ndarray
        (K,) ``peak - trough``: the arc travelled.
    peak_index : numpy.ndarray
        (K,) sample index of each peak (in the whole series).
    bounds : tuple
        The repetition boundaries used, ``(start, stop)`` sample indices (stop exclusive).
    """

    peak_rad: np.ndarray
    trough_rad: np.ndarray
    arc_rad: np.ndarray
    peak_index: np.ndarray
    bounds: tuple = field(default=())

    @property
    def mean_peak_rad(self) -> float:
        """Mean of the peaks, rad."""
        return float(np.mean(self.peak_rad))

    @property
    def sd_peak_rad(self) -> float:
        """Sample standard deviation (n - 1) of the peaks; NaN for one repetition."""
        return float(np.std(self.peak_rad, ddof=1)) if len(self.peak_rad) > 1 else float("nan")

    @property
    def mean_arc_rad(self) -> float:
        """Mean of the arcs (peak minus trough), rad."""
        return float(np.mean(self.arc_rad))

    @property
    def sd_arc_rad(self) -> float:
        """Sample standard deviation (n - 1) of the arcs; NaN for one repetition."""
        return float(np.std(self.arc_rad, ddof=1)) if len(self.arc_rad) > 1 else float("nan")


def range_of_motion(angle_rad, bounds: Sequence[tuple[int, int]]) -> RangeOfMotion:
    """Peak, trough and arc of a joint angle in each repetition.

    Parameters
    ----------
    angle_rad : (N,) array_like
        The joint angle (e.g. shoulder elevation, elbow flexion), rad. NaN samples are ignored.
    bounds : sequence of (start, stop)
        Sample index range of each repetition (stop exclusive), e.g. from a repetition segmentation.

    Raises
    ------
    ValueError
        On an empty list, a range outside the series or empty, or a repetition without a finite sample.
    """
    angle = np.asarray(angle_rad, dtype=float)
    if angle.ndim != 1:
        raise ValueError(f"angle_rad must be a 1-D series, got shape {angle.shape}")
    bounds = tuple((int(a), int(b)) for a, b in bounds)
    if not bounds:
        raise ValueError("range_of_motion needs at least one repetition (start, stop)")
    peaks, troughs, index = [], [], []
    for k, (start, stop) in enumerate(bounds):
        if not 0 <= start < stop <= len(angle):
            raise ValueError(
                f"repetition {k}: range ({start}, {stop}) is empty or outside the series of {len(angle)} samples"
            )
        part = angle[start:stop]
        if not np.any(np.isfinite(part)):
            raise ValueError(f"repetition {k}: no finite sample in ({start}, {stop})")
        peaks.append(np.nanmax(part))
        troughs.append(np.nanmin(part))
        index.append(start + int(np.nanargmax(part)))
    peaks, troughs = np.array(peaks), np.array(troughs)
    return RangeOfMotion(peaks, troughs, peaks - troughs, np.array(index), bounds)


# ----------------------------------------------------------------------------------------------------------------
# Functional alignment: the elbow's flexion axis from a flexion-extension movement
# ----------------------------------------------------------------------------------------------------------------

FLEXION_AXIS_SEGMENT = np.array([0.0, -1.0, 0.0])
"""Direction (segment axes) of the elbow's flexion axis: positive rotation about it is flexion (the distal end of
the forearm moves anteriorly from the hanging arm), the same for a right and a left arm (ISB Z of the right arm)."""

MIN_FLEXION_RANGE_RAD = float(np.radians(30.0))
"""Default: a fit whose flexion angle spans less than this (1st-99th percentile) is not excited."""
MIN_HINGE_FRACTION = 0.9
"""Default: the share of the (pronation-free) relative rotation along the fitted axis below which it is refused."""


class HingeAxisError(ValueError):
    """The movement does not excite the flexion axis enough to fit it; the message names the movement."""


@dataclass(frozen=True)
class HingeAxisFit:
    """The elbow flexion axis fitted from a movement (:func:`flexion_axis_in_sensors`).

    Attributes
    ----------
    axis_upper : numpy.ndarray
        (3,) unit flexion axis in the upper-arm sensor's frame (positive rotation about it = flexion).
    axis_fore_reference : numpy.ndarray
        (3,) the same axis in the forearm sensor's frame at the reference sample (elbow extended): the forearm's
        flexion axis at its reference forearm rotation.
    hinge_fraction : float
        Share of the relative rotation (sum of squared rates, the forearm long-axis part removed when given)
        along the axis: 1 for a pure hinge, about 1/3 for rotation in every direction.
    flexion_share : float
        Share of the whole relative rotation (pronation included) along the axis.
    flexion_range_rad : float
        Range (1st-99th percentile) of the flexion angle about the axis, from the reference sample.
    flexion_rad : numpy.ndarray
        (N,) flexion angle about the fitted axis relative to the reference sample, NaN where a row was not finite.
    samples : int
        Samples used in the fit (finite rows).
    excited : bool
        Whether the range and the hinge fraction pass the thresholds.
    reason : str
        What was measured against the thresholds, in words.
    """

    axis_upper: np.ndarray
    axis_fore_reference: np.ndarray
    hinge_fraction: float
    flexion_share: float
    flexion_range_rad: float
    flexion_rad: np.ndarray
    samples: int
    excited: bool
    reason: str


def relative_angular_velocity(gyr_upper, gyr_fore, q_gs_upper, q_gs_fore) -> tuple[np.ndarray, np.ndarray]:
    """Angular velocity of the forearm relative to the upper arm, ``(in the upper-arm sensor frame, in the forearm
    sensor frame)``: ``w_U = R_UF w_F - w_U`` and ``w_F = w_F - R_UF^T w_U`` with ``R_UF = R_GS,upper^T R_GS,fore``.

    Both gyro series (N, 3) rad/s in their own sensor frames, both orientations ``R_GS`` (N, 4) on the same samples.
    """
    g_u = np.asarray(gyr_upper, dtype=float)
    g_f = np.asarray(gyr_fore, dtype=float)
    q_u = _quats(q_gs_upper, "q_gs_upper")
    q_f = _quats(q_gs_fore, "q_gs_fore")
    if not (
        g_u.shape == g_f.shape
        and g_u.ndim == 2
        and g_u.shape[1] == 3
        and q_u.shape == q_f.shape
        and q_u.shape[0] == g_u.shape[0]
    ):
        raise ValueError(
            f"gyr_upper, gyr_fore must be (N, 3) and q_gs_upper, q_gs_fore (N, 4) on the same samples, got "
            f"{g_u.shape}, {g_f.shape}, {q_u.shape}, {q_f.shape}"
        )
    q_uf = frames.quat_multiply(frames.quat_conjugate(q_u), q_f)
    in_upper = frames.rotate_to_global(q_uf, g_f) - g_u
    in_fore = g_f - frames.rotate_to_global(frames.quat_conjugate(q_uf), g_u)
    return in_upper, in_fore


def _unit_vector(v, name: str) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(v)) if v.shape == (3,) else 0.0
    if v.shape != (3,) or not np.isfinite(n) or n < 1e-9:
        raise ValueError(f"{name} must be a non-zero 3-vector, got {v!r}")
    return v / n


def flexion_axis_in_sensors(
    gyr_upper,
    gyr_fore,
    q_gs_upper,
    q_gs_fore,
    *,
    forearm_axis_fore=None,
    reference_index: int = 0,
    min_range_rad: float = MIN_FLEXION_RANGE_RAD,
    min_hinge_fraction: float = MIN_HINGE_FRACTION,
    require: bool = True,
    name: str = "the movement",
) -> HingeAxisFit:
    """The elbow's flexion axis in both sensors' frames, from a flexion-extension movement.

    The flexion axis is fixed in the humerus, so in the upper-arm sensor's frame the relative angular velocity
    :func:`relative_angular_velocity` of a hinge points along one fixed direction: its principal direction (the
    eigenvector of ``sum w w^T`` with the largest eigenvalue; the method of e.g. Seel et al., Sensors 14:6891, 2014,
    in its closed form for known orientations). Forearm rotation (pronation) turns about the forearm's long axis,
    which is fixed in the forearm and perpendicular to the flexion axis; given that axis (``forearm_axis_fore``,
    e.g. gravity in the hanging-arm pose), its component is removed first, so the fit holds for the two-degree-of-
    freedom elbow. The sign is chosen so that the flexion angle (the forearm long axis turning about the axis from
    the reference sample, elbow extended) moves mostly positive: flexion from the extended arm.

    Parameters
    ----------
    gyr_upper, gyr_fore : (N, 3) array_like
        Angular rates (rad/s, offset removed) in each sensor's frame.
    q_gs_upper, q_gs_fore : (N, 4) array_like
        The sensors' orientations ``R_GS`` on the same samples (rows with NaN are left out).
    forearm_axis_fore : (3,) array_like, optional
        The forearm's long axis (towards the elbow) in the forearm sensor's frame. Without it the elbow is taken as
        a pure hinge and the sign of the flexion angle is judged on the forearm sensor's z axis.
    reference_index : int
        A sample with the elbow extended (the start of the static pose): the zero of the flexion angle.
    min_range_rad, min_hinge_fraction : float
        Excitation thresholds (:data:`MIN_FLEXION_RANGE_RAD`, :data:`MIN_HINGE_FRACTION`).
    require : bool
        Raise :class:`HingeAxisError` when the movement does not excite the axis (else return with
        ``excited=False``).
    name : str
        The movement's name in messages (session, sensors).

    Returns
    -------
    HingeAxisFit

    Raises
    ------
    HingeAxisError
        ``require`` and the fit is not excited (flexion range or hinge fraction below the thresholds).
    ValueError
        On shapes that do not match, fewer than 10 finite samples, or a reference sample that is not finite.
    """
    w_upper, w_fore = relative_angular_velocity(gyr_upper, gyr_fore, q_gs_upper, q_gs_fore)
    q_u = _quats(q_gs_upper, "q_gs_upper")
    q_f = _quats(q_gs_fore, "q_gs_fore")
    n = len(w_upper)
    ok = np.all(np.isfinite(w_upper), axis=1) & np.all(np.isfinite(q_u), axis=1) & np.all(np.isfinite(q_f), axis=1)
    if ok.sum() < 10:
        raise ValueError(f"{name}: {int(ok.sum())} finite samples; the flexion-axis fit needs at least 10")
    reference_index = int(reference_index)
    if not (0 <= reference_index < n and ok[reference_index]):
        raise ValueError(f"{name}: reference_index {reference_index} is outside the {n} samples or not finite")
    q_uf = frames.quat_normalize(frames.quat_multiply(frames.quat_conjugate(q_u[ok]), q_f[ok]))
    w = w_upper[ok]
    total = float(np.sum(w * w))
    long_fore = None if forearm_axis_fore is None else _unit_vector(forearm_axis_fore, "forearm_axis_fore")
    probe = long_fore if long_fore is not None else np.array([0.0, 0.0, 1.0])
    long_upper = frames.rotate_to_global(q_uf, np.broadcast_to(probe, (len(q_uf), 3)))  # (M, 3) in upper frame
    if long_fore is not None:
        w = w - np.sum(w * long_upper, axis=1, keepdims=True) * long_upper
    scatter = w.T @ w
    values, vectors = np.linalg.eigh(scatter)
    trace = float(np.trace(scatter))
    axis = vectors[:, -1]
    hinge_fraction = float(values[-1] / trace) if trace > 0 else 0.0
    flexion_share = float(np.sum((w_upper[ok] @ axis) ** 2) / total) if total > 0 else 0.0
    # Flexion angle: the (forearm long) axis turning about `axis`, from the reference sample.
    k = int(np.flatnonzero(ok).searchsorted(reference_index))
    plane = long_upper - np.outer(long_upper @ axis, axis)
    p0 = plane[k]
    angle = np.arctan2(np.cross(p0, plane) @ axis, plane @ p0)
    if np.linalg.norm(p0) < 1e-6:
        angle = np.zeros(len(plane))
    angle = np.unwrap(angle)
    low, high = np.percentile(angle, [1, 99])
    if abs(low) > abs(high):  # flexion from the extended elbow is the larger excursion
        axis, angle, low, high = -axis, -angle, -high, -low
    flexion_range = float(high - low)
    flexion = np.full(n, np.nan)
    flexion[ok] = angle
    axis_fore = frames.rotate_to_global(frames.quat_conjugate(q_uf[k]), axis)
    excited = bool(flexion_range >= min_range_rad and hinge_fraction >= min_hinge_fraction)
    reason = (
        f"flexion range {np.degrees(flexion_range):.1f} deg (needs {np.degrees(min_range_rad):.0f}), "
        f"{100 * hinge_fraction:.1f} % of the relative rotation{' without pronation' if long_fore is not None else ''} "
        f"along the axis (needs {100 * min_hinge_fraction:.0f} %), {int(ok.sum())} samples"
    )
    if require and not excited:
        raise HingeAxisError(f"{name}: the movement does not excite the elbow flexion axis enough to fit it: {reason}")
    return HingeAxisFit(
        axis / np.linalg.norm(axis),
        axis_fore / np.linalg.norm(axis_fore),
        hinge_fraction,
        flexion_share,
        flexion_range,
        flexion,
        int(ok.sum()),
        excited,
        reason,
    )


def _frame_from_axes(z_sensor: np.ndarray, flexion_sensor: np.ndarray, name: str) -> np.ndarray:
    """``R_S,segment`` (as a quaternion) whose segment z is ``z_sensor`` and whose flexion axis (segment -y) is
    ``flexion_sensor`` made perpendicular to z.
    """
    z = _unit_vector(z_sensor, f"{name} long axis")
    y = -(flexion_sensor - (flexion_sensor @ z) * z)
    norm = float(np.linalg.norm(y))
    if norm < np.sin(np.radians(20.0)):
        raise HingeAxisError(
            f"segment {name!r}: the flexion axis is within 20 deg of the segment's long axis "
            f"({np.degrees(np.arcsin(min(norm, 1.0))):.1f} deg off it); it cannot fix the rotation "
            f"about the segment"
        )
    y = y / norm
    return frames.quat_from_matrix(np.column_stack([np.cross(y, z), y, z]))


def functional_hinge_alignment(
    q_gs_reference: Mapping[str, np.ndarray],
    fit: HingeAxisFit,
    q_segment_sensor_nominal: Mapping[str, np.ndarray] | None = None,
    *,
    shared_heading: bool = True,
) -> SegmentAlignment:
    """Sensor-to-segment alignment from a static pose (the segment long axes, by gravity) and a functional
    flexion-extension movement (the flexion axis, :func:`flexion_axis_in_sensors`).

    Each segment's z (proximal) is the vertical of its sensor in the static pose (arm hanging, elbow extended);
    its y is minus the flexion axis made perpendicular to z; x completes the right-handed frame. So the rotation
    of each sensor about its segment is measured, not assumed from the nominal strap direction or a "thumb
    forward" pose: the upper arm's frame follows the humerus's flexion axis, the forearm's the same axis as seen
    from the forearm in the static pose (its forearm rotation there is the zero of pronation). The trunk T is
    upright and faces the segments' mean heading in the pose.

    Parameters
    ----------
    q_gs_reference : dict
        ``"upperarm"`` and ``"forearm"`` -> the sensor orientations ``R_GS`` in the static pose ((M, 4) or (4,)).
    fit : HingeAxisFit
        The flexion axis in both sensor frames.
    q_segment_sensor_nominal : dict, optional
        Nominal mountings ``R_segment,S``; used only to report how far the nominal segment axis was off
        (``tilt_correction_rad``).
    shared_heading : bool
        False for 6D sensor orientations: each segment's trunk then faces that segment's own heading in the pose
        (see :func:`reference_pose_alignment`).

    Returns
    -------
    SegmentAlignment
        With ``mode="functional"``.
    """
    missing = [s for s in ("upperarm", "forearm") if s not in q_gs_reference]
    if missing:
        raise ValueError(f"functional_hinge_alignment needs the upper-arm and forearm static poses; missing {missing}")
    axes = {"upperarm": fit.axis_upper, "forearm": fit.axis_fore_reference}
    alignment, headings, tilt = {}, [], {}
    mean_gs = {}
    for name in ("upperarm", "forearm"):
        q = _quats(q_gs_reference[name], f"q_gs_reference[{name!r}]")
        mean_gs[name] = mean_orientation(q) if q.ndim == 2 else frames.quat_normalize(q)
        up_sensor = frames.rotate_to_global(frames.quat_conjugate(mean_gs[name]), np.array([0.0, 0.0, 1.0]))
        alignment[name] = frames.quat_canonical(_frame_from_axes(up_sensor, np.asarray(axes[name], float), name))
        r_g_segment = frames.quat_to_matrix(frames.quat_multiply(mean_gs[name], alignment[name]))
        headings.append(_yaw_of(r_g_segment))
        if q_segment_sensor_nominal is not None and name in q_segment_sensor_nominal:
            nominal = frames.quat_conjugate(_quats(q_segment_sensor_nominal[name], f"nominal[{name!r}]"))
            nominal_axis = frames.rotate_to_global(frames.quat_multiply(mean_gs[name], nominal), SEGMENT_AXIS)
            tilt[name] = float(np.arccos(np.clip(-nominal_axis[2], -1.0, 1.0)))
        else:
            tilt[name] = float("nan")
    mean_heading = float(np.arctan2(np.mean(np.sin(headings)), np.mean(np.cos(headings))))
    deviation = frames.wrap_angle(np.array(headings) - mean_heading)
    q_gt = frames.quat_from_axis_angle([0.0, 0.0, 1.0], mean_heading)
    if not shared_heading:
        own = {
            name: frames.quat_from_axis_angle([0.0, 0.0, 1.0], h)
            for name, h in zip(("upperarm", "forearm"), headings, strict=True)
        }
        return SegmentAlignment(q_gt, alignment, tilt, float("nan"), "functional", own)
    return SegmentAlignment(q_gt, alignment, tilt, float(np.max(deviation) - np.min(deviation)), "functional")
