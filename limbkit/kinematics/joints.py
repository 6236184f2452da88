"""Joint angles for any joint: a hinge by swing-twist decomposition, a two-axis joint and a ball joint by Davenport
angles, and the ISB shoulder and elbow, chosen by name (:data:`JOINT_TYPES`).

Every function takes the orientations of the proximal and the distal body in one common frame (the global frame G
or the trunk frame T: only their relative orientation ``q_rel = conj(q_proximal) * q_distal``, the distal body's
axes expressed in the proximal body's axes, enters). Axes given "in the proximal frame" are fixed in the proximal
body, axes "in the distal frame" fixed in the distal body; at the zero pose (``q_rel = zero``, identity by default)
the two frames differ by ``zero`` alone. Angles are radians, right-handed about the stated axes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.kinematics._common import finite_quaternions
from limbkit.kinematics.isb_angles import elbow_angles, shoulder_angles

LOCK_TOLERANCE_RAD = 1e-7
"""How close (rad) the middle angle of a three-angle set may come to its gimbal lock before the first angle is set
to 0 (the tolerance :func:`~limbkit.kinematics.shoulder_angles` uses)."""

_PARALLEL_TOLERANCE = 1e-6
_ORTHOGONAL_TOLERANCE = 1e-7
_IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])

JOINT_TYPES: dict[str, str] = {
    "isb_shoulder": (
        "humerus relative to thorax, ISB Y-X-Y: plane of elevation, elevation (>= 0), axial rotation; q_proximal is "
        "the trunk's orientation"
    ),
    "isb_elbow": "forearm relative to humerus, ISB Z-X-Y: flexion, carrying angle, pronation",
    "hinge": "one axis (axes=[axis in the proximal frame]): the twist about it, the swing off it as the residual",
    "two_dof": (
        "two axes (axes=[j1 in the proximal frame, j2 in the distal frame], at any angle to each other): "
        "q_rel = rot(j1, a1) zero rot(j2, a2), the rotation the model leaves unexplained as the residual"
    ),
    "three_dof": (
        "ball joint, Davenport angles (axes=[j1 proximal, j2, j3 distal], j2 orthogonal to j1 and j3) or intrinsic "
        "Euler angles (sequence='ZXY' etc.): q_rel = rot(j1, a1) zero rot(j2, a2) rot(j3, a3); gimbal-locked "
        "samples counted"
    ),
}
"""The joint types :func:`joint_angles` knows: name -> what it computes."""

_ISB_NAMES = {
    "isb_shoulder": ("plane_of_elevation", "elevation", "axial_rotation"),
    "isb_elbow": ("flexion", "carrying_angle", "pronation"),
}
_EULER_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]), "Z": np.array([0.0, 0.0, 1.0])}


@dataclass(frozen=True)
class HingeAngle:
    """The rotation of a distal body about a hinge axis fixed in the proximal body.

    Attributes
    ----------
    angle_rad : numpy.ndarray
        (N,) rotation (rad) about the hinge axis, right-handed, 0 at the zero pose; unwrapped over the series for
        continuity or wrapped into ``(-pi, pi]`` (:func:`hinge_angle`'s ``unwrap``). NaN for a lost sample.
    off_axis_rad : numpy.ndarray
        (N,) angle (rad, ``[0, pi]``) of the swing: the part of the relative rotation about axes perpendicular to the
        hinge axis, i.e. how far the motion leaves a pure hinge. NaN for a lost sample.
    lost_samples : int
        Samples where either orientation had a non-finite value.
    """

    angle_rad: np.ndarray
    off_axis_rad: np.ndarray
    lost_samples: int


@dataclass(frozen=True)
class JointAngles:
    """Angles of one joint from :func:`joint_angles`.

    Attributes
    ----------
    joint : str
        The joint type (a key of :data:`JOINT_TYPES`).
    names : tuple of str
        The name of each angle, in column order.
    angles_rad : numpy.ndarray
        (N, k) angles (rad), column ``i`` named ``names[i]``; NaN rows for lost samples.
    residual_rad : numpy.ndarray or None
        (N,) angle (rad) of the rotation the joint model cannot explain (the swing off a hinge, the rotation left by
        a two-axis joint); None for a three-angle decomposition, which explains every rotation.
    lost_samples : int
        Samples where either orientation had a non-finite value.
    locked_samples : int
        Samples at gimbal lock (middle angle within :data:`LOCK_TOLERANCE_RAD` of its lock), where the first angle
        is set to 0 and the last one carries the rotation the two share (for ``isb_elbow`` the values are those of
        :func:`~limbkit.kinematics.elbow_angles`, which zeroes the last angle instead).
    """

    joint: str
    names: tuple[str, ...]
    angles_rad: np.ndarray
    residual_rad: np.ndarray | None
    lost_samples: int
    locked_samples: int = 0

    def as_dict(self) -> dict[str, np.ndarray]:
        """Each angle's name -> its (N,) series (rad)."""
        return {name: self.angles_rad[:, i] for i, name in enumerate(self.names)}


def _zero_rotation(zero) -> np.ndarray:
    if zero is None:
        return _IDENTITY
    q = np.asarray(zero, dtype=float)
    if q.shape != (4,):
        raise ValueError(f"zero must be one scalar-first quaternion of shape (4,), got {q.shape}")
    norm = float(np.linalg.norm(q))
    if not np.isfinite(norm) or norm == 0.0:
        raise ValueError(f"zero must be a finite non-zero quaternion, got {q.tolist()}")
    return q / norm


def _orientation_pair(q_proximal, q_distal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Both orientations as unit (N, 4) arrays (one (4,) input repeated), identity where lost, and the lost mask."""
    q_p, lost_p = finite_quaternions(q_proximal, "q_proximal")
    q_d, lost_d = finite_quaternions(q_distal, "q_distal")
    q_p, q_d = np.atleast_2d(q_p), np.atleast_2d(q_d)
    lost_p, lost_d = np.atleast_1d(lost_p), np.atleast_1d(lost_d)
    if len(q_p) != len(q_d) and 1 not in (len(q_p), len(q_d)):
        raise ValueError(f"q_proximal and q_distal must have the same number of rows, got {len(q_p)} and {len(q_d)}")
    n = max(len(q_p), len(q_d))
    q_p, q_d = np.broadcast_to(q_p, (n, 4)), np.broadcast_to(q_d, (n, 4))
    lost = np.broadcast_to(lost_p, (n,)) | np.broadcast_to(lost_d, (n,))
    q_p = q_p / np.linalg.norm(q_p, axis=1, keepdims=True)
    q_d = q_d / np.linalg.norm(q_d, axis=1, keepdims=True)
    return q_p, q_d, lost


def _relative(q_proximal, q_distal, zero) -> tuple[np.ndarray, np.ndarray]:
    """``conj(q_p) * q_d * conj(zero)`` (N, 4), identity where lost, and the lost mask."""
    q_p, q_d, lost = _orientation_pair(q_proximal, q_distal)
    q_rel = frames.quat_multiply(frames.quat_conjugate(q_p), q_d)
    if zero is not None:
        q_rel = frames.quat_multiply(q_rel, frames.quat_conjugate(_zero_rotation(zero)))
    return q_rel, lost


def _unwrap_finite(angle: np.ndarray) -> np.ndarray:
    finite = np.isfinite(angle)
    out = angle.copy()
    out[finite] = np.unwrap(angle[finite])  # across a gap of lost samples the series joins its neighbours
    return out


def hinge_angle(q_proximal, q_distal, axis_proximal, *, zero=None, unwrap: bool = True) -> HingeAngle:
    """The rotation of the distal body relative to the proximal one about a hinge axis, by swing-twist decomposition.

    The relative orientation ``q_rel = conj(q_proximal) * q_distal * conj(zero)`` (proximal axes) is split into a
    twist about the axis and a swing about an axis perpendicular to it; the twist's angle is the hinge angle. It is
    defined at every angle (no gimbal lock: a hinge about x, y or z at +-90 deg and beyond is fine); only a swing of
    exactly pi leaves the twist undefined, and there the angle is 0 and ``off_axis_rad`` is pi.

    Parameters
    ----------
    q_proximal, q_distal : array_like
        (4,) or (N, 4) scalar-first orientations of the proximal and distal body in one common frame (global or
        trunk); a single (4,) is used for every row of the other. Normalised here.
    axis_proximal : array_like
        (3,) hinge axis in the proximal body's frame (normalised here); zero or non-finite is a ValueError.
    zero : array_like, optional
        (4,) relative orientation ``conj(q_proximal) * q_distal`` that counts as angle 0 (default identity).
    unwrap : bool
        True (default): the angle series is unwrapped for continuity (it may pass +-pi); False: each angle is
        wrapped into ``(-pi, pi]``.

    Returns
    -------
    HingeAngle
        ``angle_rad`` (N,) and ``off_axis_rad`` (N,) in rad, NaN where either input row has a NaN
        (``lost_samples``); a (4,) pair gives N = 1.
    """
    axis = frames.unit_vector(axis_proximal, "axis_proximal")
    q_rel, lost = _relative(q_proximal, q_distal, zero)
    sign = np.where(q_rel[:, 0] < 0.0, -1.0, 1.0)  # q and -q are one rotation: take the half-angle in [-pi/2, pi/2]
    w = sign * q_rel[:, 0]
    vector = sign[:, None] * q_rel[:, 1:]
    along = vector @ axis
    across = np.linalg.norm(vector - along[:, None] * axis, axis=1)
    angle = -frames.wrap_angle(-2.0 * np.arctan2(along, w))  # into (-pi, pi]
    off_axis = 2.0 * np.arctan2(across, np.hypot(w, along))
    angle = np.where(lost, np.nan, angle)
    off_axis = np.where(lost, np.nan, off_axis)
    if unwrap:
        angle = _unwrap_finite(angle)
    return HingeAngle(angle, off_axis, int(np.count_nonzero(lost)))


def _davenport(q_rel: np.ndarray, axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Intrinsic Davenport angles (N, 3) of ``q_rel`` about ``axes`` (3, 3) with the lock handled, and the lock mask.

    At the lock ``rot(e2, t2) e3 = s e1`` (s = +-1), so ``rot(e1, t1) rot(e2, t2) rot(e3, t3) = rot(e2, t2)
    rot(e3, t3 + s t1)``: the first angle is set to 0 and the last carries the sum.
    """
    angles = frames.as_rotation(q_rel).as_davenport(axes, "intrinsic", suppress_warnings=True)
    e1, e2, e3 = axes
    lock_angle = np.arctan2(e2 @ np.cross(e3, e1), e3 @ e1)  # rot(e2, lock_angle) turns e3 onto e1
    offset = angles[:, 1] - lock_angle
    locked = np.abs(np.sin(offset)) < LOCK_TOLERANCE_RAD
    if np.any(locked):
        s = np.sign(np.cos(offset))
        angles[:, 2] = np.where(locked, frames.wrap_angle(angles[:, 2] + s * angles[:, 0]), angles[:, 2])
        angles[:, 0] = np.where(locked, 0.0, angles[:, 0])
    return angles, locked


def _three_axes(axes, sequence) -> np.ndarray:
    if (axes is None) == (sequence is None):
        raise ValueError("three_dof needs exactly one of axes (3 unit axes) or sequence (e.g. 'ZXY')")
    if sequence is not None:
        if not isinstance(sequence, str) or len(sequence) != 3 or any(c not in _EULER_AXES for c in sequence):
            raise ValueError(
                f"sequence must be three intrinsic Euler letters from 'XYZ' (e.g. 'ZXY'), got {sequence!r}"
            )
        if sequence[0] == sequence[1] or sequence[1] == sequence[2]:
            raise ValueError(f"sequence must not repeat an axis in consecutive places, got {sequence!r}")
        return np.array([_EULER_AXES[c] for c in sequence])
    if len(axes) != 3:
        raise ValueError(f"three_dof axes must be 3 axes [j1, j2, j3], got {len(axes)}")
    return np.array([frames.unit_vector(a, f"axes[{i}]") for i, a in enumerate(axes)])


def joint_angles(
    joint: str,
    q_proximal,
    q_distal,
    *,
    side: str = "right",
    axes=None,
    sequence: str | None = None,
    zero=None,
    names: tuple[str, ...] | None = None,
) -> JointAngles:
    """The angles of a joint between two bodies, by the decomposition that its type names (:data:`JOINT_TYPES`).

    Parameters
    ----------
    joint : str
        ``"isb_shoulder"``: humerus relative to thorax, ISB Y-X-Y (:func:`~limbkit.kinematics.shoulder_angles`);
        ``q_proximal`` is the trunk's orientation, whose segment frame follows :mod:`limbkit.kinematics`.
        ``"isb_elbow"``: forearm relative to humerus, ISB Z-X-Y (:func:`~limbkit.kinematics.elbow_angles`).
        ``"hinge"``: ``axes=[axis in the proximal frame]``, the angle of :func:`hinge_angle` (unwrapped) with its
        off-axis swing as the residual.
        ``"two_dof"``: ``axes=[j1 in the proximal frame, j2 in the distal frame]``, angles ``a1``, ``a2`` such that
        ``q_rel ~= rot(j1, a1) zero rot(j2, a2)``; j1 and j2 may be at any angle except parallel (an elbow's
        flexion and pronation axes with a carrying angle between them). The residual is the angle of the rotation
        between ``q_rel`` and the model at ``a1``, ``a2``.
        ``"three_dof"``: ``axes=[j1 in the proximal frame, j2, j3 in the distal frame]`` (j3 fixed in the distal
        body, j2 the floating axis, both as in the distal frame at the zero pose; j2 orthogonal to j1 and to j3,
        j1 and j3 at any angle) or ``sequence`` (three intrinsic Euler letters, e.g. ``"ZXY"``): angles such that
        ``q_rel = rot(j1, a1) zero rot(j2, a2) rot(j3, a3)``. Where the middle angle is within
        :data:`LOCK_TOLERANCE_RAD` of a gimbal lock the first angle is set to 0 and those samples are counted.
    q_proximal, q_distal : array_like
        (4,) or (N, 4) scalar-first orientations of the proximal and distal body in one common frame (global or
        trunk); a single (4,) is used for every row of the other.
    side : {"right", "left"}
        The arm, for the ISB joints (a left arm's lateral axis is mirrored so the same motion gives the same
        signs); the other types take their signs from the axes given.
    axes : sequence of array_like, optional
        Unit axes (normalised here) for ``hinge``, ``two_dof`` and ``three_dof``, as above.
    sequence : str, optional
        Intrinsic Euler sequence for ``three_dof`` instead of ``axes``.
    zero : array_like, optional
        (4,) relative orientation at which every angle is 0 (default identity); not for the ISB joints, whose
        zero is their reference pose.
    names : tuple of str, optional
        Names of the angles for ``hinge``, ``two_dof``, ``three_dof`` (default ``angle``, ``angle_1``, ...).

    Returns
    -------
    JointAngles
        (N, k) angles in rad (NaN for samples where either input row has a NaN, counted in ``lost_samples``), the
        residual (rad) where the model has one, and the number of gimbal-locked samples.
    """
    if joint not in JOINT_TYPES:
        raise ValueError(f"joint must be one of {sorted(JOINT_TYPES)}, got {joint!r}")
    if side not in ("right", "left"):
        raise ValueError(f"side must be 'right' or 'left', got {side!r}")
    if joint.startswith("isb_"):
        if axes is not None or sequence is not None or zero is not None or names is not None:
            raise ValueError(f"{joint} takes no axes, sequence, zero or names: its axes and zero are the ISB ones")
        return _isb_joint(joint, q_proximal, q_distal, side)
    if joint != "three_dof" and sequence is not None:
        raise ValueError(f"sequence is for three_dof only, not {joint}")
    if axes is None and joint != "three_dof":
        raise ValueError(f"{joint} needs axes")
    if joint == "hinge":
        if len(axes) != 1:
            raise ValueError(f"hinge axes must be [axis in the proximal frame], got {len(axes)} axes")
        hinge = hinge_angle(q_proximal, q_distal, axes[0], zero=zero)
        return JointAngles(joint, _names(names, 1), hinge.angle_rad[:, None], hinge.off_axis_rad, hinge.lost_samples, 0)
    q_rel, lost = _relative(q_proximal, q_distal, zero)
    q_zero = _zero_rotation(zero)
    if joint == "two_dof":
        if len(axes) != 2:
            raise ValueError(
                f"two_dof axes must be [j1 in the proximal frame, j2 in the distal frame], got {len(axes)}"
            )
        j1 = frames.unit_vector(axes[0], "axes[0]")
        j2 = frames.rotate_to_global(
            q_zero, frames.unit_vector(axes[1], "axes[1]")
        )  # in proximal axes at the zero pose
        normal = np.cross(j1, j2)
        if np.linalg.norm(normal) < _PARALLEL_TOLERANCE:
            raise ValueError("two_dof axes j1 and j2 must not be parallel (at the zero pose)")
        # rot(j1, a1) rot(n, r) rot(j2, a2), n orthogonal to both: r = 0 is the two-axis model, |r| what it misses.
        three = np.array([j1, normal / np.linalg.norm(normal), j2])
        angles, locked = _davenport(q_rel, three)
        residual = np.where(lost, np.nan, np.abs(angles[:, 1]))
        angles = np.where(lost[:, None], np.nan, angles[:, [0, 2]])
        return JointAngles(joint, _names(names, 2), angles, residual, int(np.count_nonzero(lost)), _count(locked, lost))
    three = _three_axes(axes, sequence)
    three[1:] = frames.rotate_to_global(q_zero, three[1:])  # the distal axes in proximal axes at the zero pose
    for other in (0, 2):
        cosine = float(three[1] @ three[other])
        if abs(cosine) > _ORTHOGONAL_TOLERANCE:
            raise ValueError(
                "three_dof axes[1] must be orthogonal to axes[0] and axes[2] (Davenport angles), "
                f"got a cosine of {cosine:.3g} with axes[{other}]"
            )
    angles, locked = _davenport(q_rel, three)
    angles = np.where(lost[:, None], np.nan, angles)
    return JointAngles(joint, _names(names, 3), angles, None, int(np.count_nonzero(lost)), _count(locked, lost))


def _names(names, k: int) -> tuple[str, ...]:
    if names is None:
        return ("angle",) if k == 1 else tuple(f"angle_{i + 1}" for i in range(k))
    names = tuple(names)
    if len(names) != k:
        raise ValueError(f"names must name {k} angle(s), got {names!r}")
    return names


def _count(locked: np.ndarray, lost: np.ndarray) -> int:
    return int(np.count_nonzero(locked & ~lost))


def _isb_joint(joint: str, q_proximal, q_distal, side: str) -> JointAngles:
    q_p, q_d, lost = _orientation_pair(q_proximal, q_distal)  # checks both inputs under their names here
    raw_p = np.broadcast_to(np.atleast_2d(np.asarray(q_proximal, dtype=float)), q_p.shape)
    raw_d = np.broadcast_to(np.atleast_2d(np.asarray(q_distal, dtype=float)), q_d.shape)
    if joint == "isb_shoulder":
        shoulder = shoulder_angles(frames.quat_multiply(frames.quat_conjugate(raw_p), raw_d), side)
        angles = np.column_stack([shoulder.plane_of_elevation_rad, shoulder.elevation_rad, shoulder.axial_rotation_rad])
        locked = np.sin(shoulder.elevation_rad) < LOCK_TOLERANCE_RAD
    else:
        elbow = elbow_angles(raw_p, raw_d, side)
        angles = np.column_stack([elbow.flexion_rad, elbow.carrying_angle_rad, elbow.pronation_rad])
        locked = np.abs(np.cos(elbow.carrying_angle_rad)) < LOCK_TOLERANCE_RAD
    return JointAngles(joint, _ISB_NAMES[joint], angles, None, int(np.count_nonzero(lost)), _count(locked, lost))
