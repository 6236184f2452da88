"""Sensor-to-segment calibration from a known static pose that need not be straight, and from functional movements.

A known pose (:func:`known_pose_alignment`): the subject holds a pose whose ISB angles were measured (a goniometer,
a jig), :func:`arm_pose_orientations` turns those angles into the segments' orientations in the trunk frame, and
each sensor's mean orientation in the pose gives its ``R_S,segment``. This generalises the straight reference pose
of :func:`~limbkit.kinematics.alignment.reference_pose_alignment`.

Functional (:func:`functional_segment_alignment`, OpenSense-like): the elbow's flexion axis from a flexion-extension
movement (:func:`~limbkit.kinematics.functional_alignment.flexion_axis_in_sensors`), the forearm's long axis from a
pronation-supination movement (:func:`pronation_axis_from_movement`) and gravity in one static pose. Segment frames
follow the package convention: the flexion axis is :data:`~limbkit.kinematics.FLEXION_AXIS_SEGMENT` (segment -y),
the long axis is z (proximal), x completes the right-handed frame.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit.kinematics._common import TRUNK_FROM_ISB, as_quaternions, yaw_of
from limbkit.kinematics.alignment import SegmentAlignment, mean_orientation
from limbkit.kinematics.functional_alignment import FLEXION_AXIS_SEGMENT, relative_angular_velocity

MIN_PRONATION_RANGE_RAD = float(np.radians(30.0))
"""Default: a pronation-supination movement whose rotation about the fitted axis spans less than this (1st-99th
percentile) does not excite the axis."""
MIN_PRONATION_SHARE = 0.8
"""Default: the share of the relative rotation (sum of squared rates) along the fitted axis below which the movement
is not a rotation about one axis."""
MIN_ANGLE_TO_FLEXION_RAD = float(np.radians(60.0))
"""Default: a fitted pronation axis closer than this to the flexion axis is the flexion axis (flexion, not
pronation, dominated the movement)."""
ELBOW_FLEXION_RANGE_RAD = (float(np.radians(-20.0)), float(np.radians(160.0)))
"""The elbow's range: the one of the two opposite forearm axes whose implied flexion falls here is taken."""

_MIN_OFF_AXIS_SINE = float(np.sin(np.radians(20.0)))  # below this an axis is too close to another to fix a rotation
_MIRROR_ISB_Z = np.diag([1.0, 1.0, -1.0])
_SEGMENTS = ("upperarm", "forearm")


@dataclass(frozen=True)
class SegmentCalibration(SegmentAlignment):
    """A :class:`~limbkit.kinematics.SegmentAlignment` with what the calibration used and how well it agreed.

    Attributes
    ----------
    samples : dict
        Segment name -> static samples averaged (finite rows).
    samples_lost : dict
        Segment name -> static rows left out because they held NaN or inf.
    residual_rad : dict
        Segment name -> a consistency angle (rad), NaN when not measured. Known pose: the angle between the flexion
        axis measured in the sensor and the pose's, after the heading fit (0 when pose, axes and inclinations
        agree). Functional: ``"upperarm"`` the difference of the flexion axis's inclination seen by the two sensors
        (the same axis, so 0 when the axes and the static pose agree), ``"forearm"`` how far the pronation and
        flexion axes are from perpendicular (the carrying angle and estimation error).
    static_elbow_flexion_rad : float
        Elbow flexion (rad) of the static pose: given, or implied by the axes and gravity (functional); NaN for a
        known pose (read it from the pose's angles).
    assumption : str
        What was assumed to fix what the measurements cannot, in words.
    """

    samples: dict = field(default_factory=dict)
    samples_lost: dict = field(default_factory=dict)
    residual_rad: dict = field(default_factory=dict)
    static_elbow_flexion_rad: float = float("nan")
    assumption: str = ""


@dataclass(frozen=True)
class PronationAxisFit:
    """The forearm's long (pronation) axis fitted from a pronation-supination movement.

    Unpacks as ``(axis, std_rad)``: ``axis, std = pronation_axis_from_movement(...)``.

    Attributes
    ----------
    axis : numpy.ndarray
        (3,) unit axis in the forearm sensor's frame. Its sign is not fixed by the movement (the largest component is
        made positive); :func:`functional_segment_alignment` makes it point proximally. NaN when too few samples.
    std_rad : float
        Rate-weighted RMS angle (rad) between the relative angular velocity and the axis: 0 for a rotation about
        one fixed axis, larger with noise, flexion or upper-arm motion mixed in.
    rotation_range_rad : float
        Range (1st-99th percentile) of the rotation angle about the axis (the rate integrated over the samples).
    axis_share : float
        Share of the relative rotation (sum of squared rates) along the axis.
    angle_to_flexion_rad : float
        Angle between the axis (either sign) and the flexion axis when that was given, else NaN.
    samples, samples_lost : int
        Rows used, and rows left out because they held NaN or inf.
    excited : bool
        Whether range, share and angle to the flexion axis pass the thresholds.
    reason : str
        What was measured against the thresholds, in words.
    """

    axis: np.ndarray
    std_rad: float
    rotation_range_rad: float
    axis_share: float
    angle_to_flexion_rad: float
    samples: int
    samples_lost: int
    excited: bool
    reason: str

    def __iter__(self):
        """``(axis, std_rad)``, so the fit unpacks as a pair."""
        return iter((self.axis, self.std_rad))


def arm_pose_orientations(
    shoulder_plane_rad,
    shoulder_elevation_rad,
    shoulder_axial_rad,
    elbow_flexion_rad,
    elbow_carrying_rad=0.0,
    elbow_pronation_rad=0.0,
    *,
    side: str = "right",
) -> tuple[np.ndarray, np.ndarray]:
    """The segments' orientations in the trunk frame of a pose given by its ISB angles.

    The inverse of :func:`~limbkit.kinematics.shoulder_angles` (Y-X-Y: ``Ry(plane) Rx(-elevation) Ry(axial)`` in
    ISB axes) and :func:`~limbkit.kinematics.elbow_angles` (Z-X-Y: flexion, carrying angle, pronation of the forearm
    relative to the humerus): feeding the result back gives the angles again (at zero elevation only the sum of
    plane and axial rotation is defined, as there).

    Parameters
    ----------
    shoulder_plane_rad, shoulder_elevation_rad, shoulder_axial_rad : float or (N,) array_like
        Plane of elevation (0 abduction, pi/2 forward flexion), elevation (0 hanging), axial rotation; rad.
    elbow_flexion_rad, elbow_carrying_rad, elbow_pronation_rad : float or (N,) array_like
        Flexion (0 extended), carrying angle, pronation (0 thumb forward in the reference pose); rad.
    side : {"right", "left"}
        The arm; a left arm's lateral axis is mirrored so that the same motion has the same signs.

    Returns
    -------
    q_t_upperarm, q_t_forearm : numpy.ndarray
        ``R_T,upperarm`` and ``R_T,forearm`` (segment axes -> trunk axes), scalar-first, (4,) for scalar angles or
        (N, 4); rows with a non-finite angle are NaN.

    Raises
    ------
    ValueError
        On an unknown side or angles that are not scalars or (N,) arrays of one length.
    """
    if side not in ("right", "left"):
        raise ValueError(f"side must be 'right' or 'left', got {side!r}")
    names = (
        "shoulder_plane_rad",
        "shoulder_elevation_rad",
        "shoulder_axial_rad",
        "elbow_flexion_rad",
        "elbow_carrying_rad",
        "elbow_pronation_rad",
    )
    values = [
        np.asarray(v, dtype=float)
        for v in (
            shoulder_plane_rad,
            shoulder_elevation_rad,
            shoulder_axial_rad,
            elbow_flexion_rad,
            elbow_carrying_rad,
            elbow_pronation_rad,
        )
    ]
    for name, value in zip(names, values, strict=True):
        if value.ndim > 1:
            raise ValueError(f"{name} must be a scalar or an (N,) array, got shape {value.shape}")
    try:
        broadcast = np.broadcast_arrays(*values)
    except ValueError as error:
        shapes = ", ".join(f"{n} {v.shape}" for n, v in zip(names, values, strict=True))
        raise ValueError(f"the angles must be scalars or (N,) arrays of one length, got {shapes}") from error
    scalar = broadcast[0].ndim == 0
    plane, elevation, axial, flexion, carrying, pronation = (np.atleast_1d(v) for v in broadcast)
    finite = np.all(np.isfinite(np.stack([plane, elevation, axial, flexion, carrying, pronation])), axis=0)
    clean = [np.where(finite, v, 0.0) for v in (plane, elevation, axial, flexion, carrying, pronation)]
    shoulder_isb = Rotation.from_euler("YXY", np.column_stack([clean[0], -clean[1], clean[2]])).as_matrix()
    elbow_isb = Rotation.from_euler("ZXY", np.column_stack(clean[3:])).as_matrix()
    if side == "left":
        shoulder_isb = _MIRROR_ISB_Z @ shoulder_isb @ _MIRROR_ISB_Z
        elbow_isb = _MIRROR_ISB_Z @ elbow_isb @ _MIRROR_ISB_Z
    r_t_upper = TRUNK_FROM_ISB @ shoulder_isb @ TRUNK_FROM_ISB.T
    r_upper_fore = TRUNK_FROM_ISB @ elbow_isb @ TRUNK_FROM_ISB.T
    q_upper = frames.quat_from_matrix(r_t_upper)
    q_fore = frames.quat_from_matrix(r_t_upper @ r_upper_fore)
    q_upper[~finite] = np.nan
    q_fore[~finite] = np.nan
    if scalar:
        return q_upper[0], q_fore[0]
    return q_upper, q_fore


def _static_mean(q, name: str) -> tuple[np.ndarray, int, int]:
    """Mean orientation of the finite rows of a static window, the rows used and the rows left out."""
    q = as_quaternions(q, name).reshape(-1, 4)
    ok = np.all(np.isfinite(q), axis=1)
    if not ok.any():
        return np.full(4, np.nan), 0, len(q)
    return mean_orientation(q[ok]), int(ok.sum()), int((~ok).sum())


def _axis(v, name: str) -> np.ndarray:
    """``v`` as a unit 3-vector; NaN stays NaN (a failed estimate), a wrong shape or a zero vector is refused."""
    v = np.asarray(v, dtype=float)
    if v.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        return np.full(3, np.nan)
    norm = float(np.linalg.norm(v))
    if norm < 1e-9:
        raise ValueError(f"{name} must be a non-zero 3-vector, got {v!r}")
    return v / norm


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), a @ b))


def _heading_fit(measured_g: list[np.ndarray], predicted_t: list[np.ndarray], names: list[str]) -> float:
    """The rotation about the vertical taking the trunk-frame directions onto the measured global ones (least
    squares over the pairs).
    """
    cross = dot = 0.0
    for m, p, name in zip(measured_g, predicted_t, names, strict=True):
        horizontal = float(np.hypot(m[0], m[1]) * np.hypot(p[0], p[1]))
        if horizontal < _MIN_OFF_AXIS_SINE**2:
            raise ValueError(
                f"{name}: the flexion axis is within 20 deg of the vertical in the pose; it cannot fix the rotation "
                "about the vertical (choose a pose with the elbow's axis closer to horizontal)"
            )
        cross += p[0] * m[1] - p[1] * m[0]
        dot += p[0] * m[0] + p[1] * m[1]
    return float(np.arctan2(cross, dot))


def _nan_calibration(mode: str, samples: dict, lost: dict, assumption: str) -> SegmentCalibration:
    nan_q = np.full(4, np.nan)
    return SegmentCalibration(
        nan_q,
        {s: nan_q.copy() for s in _SEGMENTS},
        {s: float("nan") for s in _SEGMENTS},
        float("nan"),
        mode,
        None,
        samples,
        lost,
        {s: float("nan") for s in _SEGMENTS},
        float("nan"),
        assumption,
    )


def _z_rotation(angle_rad: float) -> np.ndarray:
    return frames.quat_from_axis_angle([0.0, 0.0, 1.0], angle_rad)


def known_pose_alignment(
    q_gs_upper,
    q_gs_fore,
    q_t_upperarm,
    q_t_forearm,
    *,
    q_gt=None,
    six_d: bool = False,
    flexion_axis_upper=None,
    flexion_axis_fore=None,
) -> SegmentCalibration:
    """Sensor-to-segment alignment from a static window at a known pose that need not be straight.

    With the pose's segment orientations ``R_T,segment`` (e.g. :func:`arm_pose_orientations` of goniometer angles:
    elbow flexed 40 deg, shoulder elevated 20 deg) and each sensor's mean orientation ``R_GS`` in the pose,
    ``R_S,segment = R_GS^T R_GT R_T,segment``. ``R_GT`` is given (a trunk sensor) or the trunk is taken upright, and
    then its heading (the rotation about the vertical) is the one thing the pose does not give: it is fitted so that
    the elbow's flexion axis, measured in the sensor frames, points where the pose puts it
    (``R_GS a_sensor = Rz(heading) R_T,upperarm FLEXION_AXIS_SEGMENT``).

    ``six_d=True``: the sensors' headings are not trusted (6D estimates: each starts wherever its filter put it), so
    only each sensor's inclination (gravity in its frame) is taken from the window, and each sensor's rotation about
    the vertical is unknown, one angle per sensor. Each is fixed by that sensor's flexion axis (both axes are then
    required): every segment gets its own upright trunk frame in its sensor's global frame
    (``q_gt_segment``, use :meth:`~SegmentAlignment.trunk_of`), so each sensor's arbitrary heading cancels. Nothing
    then remains undetermined, unless the flexion axis is near vertical in the pose (refused).

    Parameters
    ----------
    q_gs_upper, q_gs_fore : (N, 4) or (4,) array_like
        ``R_GS`` of the upper-arm and forearm sensors during the static pose (averaged; rows with NaN left out and
        counted).
    q_t_upperarm, q_t_forearm : (4,) array_like
        ``R_T,upperarm``, ``R_T,forearm`` of the pose (segment axes -> trunk axes).
    q_gt : (4,) array_like, optional
        Trunk orientation ``R_GT`` in the sensors' global frame; not with ``six_d``.
    six_d : bool
        The sensors share no heading reference (see above).
    flexion_axis_upper, flexion_axis_fore : (3,) array_like, optional
        The elbow's flexion axis (positive rotation = flexion) in the upper-arm sensor's frame and in the forearm
        sensor's frame *in this pose* (e.g. ``HingeAxisFit.axis_upper`` and ``axis_fore_reference`` with the
        reference sample in the pose): they fix the heading when ``q_gt`` is not given (one of them suffices with
        a shared heading; both with ``six_d``).

    Returns
    -------
    SegmentCalibration
        ``mode`` ``"known_pose"`` or ``"known_pose_6d"``; ``residual_rad`` the flexion axes' disagreement with the
        pose after the heading fit (NaN without axes); ``heading_spread_rad`` the difference of the headings the two
        axes give alone (0 with ``q_gt``, NaN with ``six_d`` or one axis). All NaN when a window has no finite row
        or an axis is NaN.

    Raises
    ------
    ValueError
        On bad shapes, ``q_gt`` with ``six_d``, no heading reference (neither ``q_gt`` nor a flexion axis; both axes
        with ``six_d``), or a flexion axis within 20 deg of the vertical in the pose.
    """
    mode = "known_pose_6d" if six_d else "known_pose"
    mean_gs, samples, lost = {}, {}, {}
    for name, q in zip(_SEGMENTS, (q_gs_upper, q_gs_fore), strict=True):
        mean_gs[name], samples[name], lost[name] = _static_mean(q, f"q_gs_{'upper' if name == 'upperarm' else 'fore'}")
    pose = {}
    for name, q in zip(_SEGMENTS, (q_t_upperarm, q_t_forearm), strict=True):
        q = as_quaternions(q, f"q_t_{name}")
        if q.ndim != 1:
            raise ValueError(f"q_t_{name} must be one orientation (4,), got shape {q.shape}")
        pose[name] = frames.quat_normalize(q) if np.all(np.isfinite(q)) else np.full(4, np.nan)
    axes_given = {
        name: _axis(v, arg)
        for name, v, arg in (
            ("upperarm", flexion_axis_upper, "flexion_axis_upper"),
            ("forearm", flexion_axis_fore, "flexion_axis_fore"),
        )
        if v is not None
    }
    if six_d and q_gt is not None:
        raise ValueError("q_gt cannot be used with six_d=True: 6D sensors share no global heading with a trunk")
    if six_d and len(axes_given) < 2:
        raise ValueError(
            "six_d=True needs flexion_axis_upper and flexion_axis_fore: without a direction known in each sensor "
            "the rotation of each sensor about the vertical is undetermined"
        )
    if q_gt is None and not axes_given:
        raise ValueError(
            "the trunk heading is unknown: give q_gt (a trunk sensor) or the flexion axis in the sensor frames "
            "(flexion_axis_upper, flexion_axis_fore); with nominal mountings use reference_pose_alignment with "
            "q_t_segment_reference"
        )
    q_gt_given = None if q_gt is None else as_quaternions(q_gt, "q_gt")
    if q_gt_given is not None and q_gt_given.ndim != 1:
        raise ValueError(f"q_gt must be one orientation (4,), got shape {q_gt_given.shape}")
    inputs = [*mean_gs.values(), *pose.values(), *axes_given.values()]
    if q_gt_given is not None:
        inputs.append(q_gt_given)
    if not all(np.all(np.isfinite(v)) for v in inputs):
        return _nan_calibration(mode, samples, lost, "a static window without a finite row, or a NaN input")
    hinge_t = frames.rotate_to_global(pose["upperarm"], FLEXION_AXIS_SEGMENT)  # the pose's flexion axis in T
    measured = {name: frames.rotate_to_global(mean_gs[name], a) for name, a in axes_given.items()}
    own_gt = None
    if six_d:
        headings = {name: _heading_fit([measured[name]], [hinge_t], [name]) for name in _SEGMENTS}
        own_gt = {name: _z_rotation(h) for name, h in headings.items()}
        mean_heading = float(
            np.arctan2(np.mean(np.sin(list(headings.values()))), np.mean(np.cos(list(headings.values()))))
        )
        q_gt_used, spread = _z_rotation(mean_heading), float("nan")
        assumption = "trunk upright; each sensor's rotation about the vertical from its flexion axis"
    elif q_gt_given is not None:
        q_gt_used, spread = frames.quat_normalize(q_gt_given), 0.0
        assumption = "trunk orientation given"
    else:
        names = list(axes_given)
        heading = _heading_fit([measured[n] for n in names], [hinge_t] * len(names), names)
        q_gt_used = _z_rotation(heading)
        if len(names) == 2:
            alone = [_heading_fit([measured[n]], [hinge_t], [n]) for n in names]
            spread = float(abs(frames.wrap_angle(alone[0] - alone[1])))
        else:
            spread = float("nan")
        assumption = "trunk upright; its heading from the flexion axis"
    alignment, residual = {}, {}
    for name in _SEGMENTS:
        trunk = own_gt[name] if own_gt is not None else q_gt_used
        target_g = frames.quat_multiply(trunk, pose[name])
        alignment[name] = frames.quat_canonical(frames.quat_multiply(frames.quat_conjugate(mean_gs[name]), target_g))
        if name in measured:
            residual[name] = _angle(measured[name], frames.rotate_to_global(trunk, hinge_t))
        else:
            residual[name] = float("nan")
    return SegmentCalibration(
        q_gt_used,
        alignment,
        {s: float("nan") for s in _SEGMENTS},
        spread,
        mode,
        own_gt,
        samples,
        lost,
        residual,
        float("nan"),
        assumption,
    )


def pronation_axis_from_movement(
    gyr_fore,
    gyr_upper=None,
    *,
    fs_hz: float,
    q_gs_fore=None,
    q_gs_upper=None,
    flexion_axis_fore=None,
    min_range_rad: float = MIN_PRONATION_RANGE_RAD,
    min_share: float = MIN_PRONATION_SHARE,
    min_angle_to_flexion_rad: float = MIN_ANGLE_TO_FLEXION_RAD,
    name: str = "the movement",
) -> PronationAxisFit:
    """The forearm's long (pronation) axis in the forearm sensor's frame, from a pronation-supination movement.

    Pronation turns the forearm about its long axis relative to the humerus, so in the forearm sensor's frame the
    relative angular velocity points along one fixed direction: its principal direction (the eigenvector of
    ``sum w w^T`` with the largest eigenvalue). With both sensors' orientations the relative rate is exact
    (:func:`~limbkit.kinematics.relative_angular_velocity`); with gyros alone the forearm's own rate is used, which
    is the relative rate only while the upper arm is still (checked against ``gyr_upper`` when given).

    A :class:`UserWarning` says when the movement does not excite the axis: rotation range below ``min_range_rad``,
    share along the axis below ``min_share``, or (``flexion_axis_fore`` given) an axis within
    ``min_angle_to_flexion_rad`` of the flexion axis, i.e. flexion rather than pronation, or (gyros alone, with
    ``gyr_upper``) an upper arm turning at more than a quarter of the forearm's RMS rate.

    Parameters
    ----------
    gyr_fore : (N, 3) array_like
        Forearm angular rate (rad/s, offset removed) in the forearm sensor's frame.
    gyr_upper : (N, 3) array_like, optional
        Upper-arm angular rate (rad/s) in its sensor's frame on the same samples.
    fs_hz : float
        Sample rate (Hz), for the rotation range.
    q_gs_fore, q_gs_upper : (N, 4) array_like, optional
        Both sensors' orientations ``R_GS`` on the same samples (with ``gyr_upper``): the exact relative rate.
    flexion_axis_fore : (3,) array_like, optional
        The flexion axis in the forearm sensor's frame, to tell flexion from pronation.
    min_range_rad, min_share, min_angle_to_flexion_rad : float
        Excitation thresholds (:data:`MIN_PRONATION_RANGE_RAD`, :data:`MIN_PRONATION_SHARE`,
        :data:`MIN_ANGLE_TO_FLEXION_RAD`).
    name : str
        The movement's name in messages.

    Returns
    -------
    PronationAxisFit
        Unpacks as ``(axis, std_rad)``. Rows with NaN are left out and counted; fewer than 10 finite rows give a NaN
        axis (with a warning).

    Raises
    ------
    ValueError
        On shapes that do not match, a non-positive ``fs_hz``, or orientations without ``gyr_upper``.
    """
    g_f = np.asarray(gyr_fore, dtype=float)
    if g_f.ndim != 2 or g_f.shape[1] != 3:
        raise ValueError(f"gyr_fore must be (N, 3) rad/s, got shape {g_f.shape}")
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise ValueError(f"fs_hz must be a positive sample rate, got {fs_hz!r}")
    if (q_gs_fore is None) != (q_gs_upper is None):
        raise ValueError("give both q_gs_fore and q_gs_upper, or neither")
    g_u = None if gyr_upper is None else np.asarray(gyr_upper, dtype=float)
    if g_u is not None and g_u.shape != g_f.shape:
        raise ValueError(f"gyr_upper must be (N, 3) on the samples of gyr_fore {g_f.shape}, got {g_u.shape}")
    upper_note = ""
    if q_gs_fore is not None:
        if g_u is None:
            raise ValueError("q_gs_fore and q_gs_upper need gyr_upper for the relative angular velocity")
        w = relative_angular_velocity(g_u, g_f, q_gs_upper, q_gs_fore)[1]
    else:
        w = g_f
    ok = np.all(np.isfinite(w), axis=1)
    used, lost = int(ok.sum()), int((~ok).sum())
    flexion = None if flexion_axis_fore is None else _axis(flexion_axis_fore, "flexion_axis_fore")
    if used < 10:
        reason = f"{used} finite samples ({lost} left out); the fit needs at least 10"
        warnings.warn(f"{name}: {reason}", UserWarning, stacklevel=2)
        nan = float("nan")
        return PronationAxisFit(np.full(3, np.nan), nan, nan, nan, nan, used, lost, False, reason)
    if g_u is not None and q_gs_fore is None:
        both = ok & np.all(np.isfinite(g_u), axis=1)
        ratio = float(
            np.sqrt(np.mean(np.sum(g_u[both] ** 2, axis=1)) / max(np.mean(np.sum(g_f[both] ** 2, axis=1)), 1e-30))
        )
        if ratio > 0.25:
            upper_note = (
                f"; the upper arm turned at {100 * ratio:.0f} % of the forearm's RMS rate, which biases the axis "
                "(give q_gs_fore and q_gs_upper for the relative rate)"
            )
    rates = w[ok]
    values, vectors = np.linalg.eigh(rates.T @ rates)
    trace = float(np.sum(values))
    axis = vectors[:, -1]
    if axis[np.argmax(np.abs(axis))] < 0:
        axis = -axis
    share = float(values[-1] / trace) if trace > 0 else 0.0
    std = float(np.arctan2(np.sqrt(max(values[0] + values[1], 0.0)), np.sqrt(max(values[-1], 0.0))))
    angle = np.cumsum(rates @ axis) / fs_hz
    low, high = np.percentile(angle, [1, 99])
    rotation_range = float(high - low)
    to_flexion = float("nan")
    if flexion is not None and np.all(np.isfinite(flexion)):
        to_flexion = float(np.arccos(np.clip(abs(axis @ flexion), 0.0, 1.0)))
    excited = bool(
        rotation_range >= min_range_rad
        and share >= min_share
        and not (np.isfinite(to_flexion) and to_flexion < min_angle_to_flexion_rad)
        and not upper_note
    )
    reason = (
        f"rotation range {np.degrees(rotation_range):.1f} deg (needs {np.degrees(min_range_rad):.0f}), "
        f"{100 * share:.1f} % of the rotation along the axis (needs {100 * min_share:.0f} %)"
    )
    if np.isfinite(to_flexion):
        needed = np.degrees(min_angle_to_flexion_rad)
        reason += f", {np.degrees(to_flexion):.1f} deg from the flexion axis (needs {needed:.0f})"
    reason += f", {used} samples ({lost} left out){upper_note}"
    if not excited:
        warnings.warn(
            f"{name}: the movement does not excite forearm pronation-supination enough to fit its axis: {reason}",
            UserWarning,
            stacklevel=2,
        )
    return PronationAxisFit(axis, std, rotation_range, share, to_flexion, used, lost, excited, reason)


def _frame(y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """``R_S,segment`` of the orthonormal segment axes y, z given in sensor coordinates."""
    return frames.quat_canonical(frames.quat_from_matrix(np.column_stack([np.cross(y, z), y, z])))


def _vertical_in_plane(up: np.ndarray, normal: np.ndarray, name: str) -> np.ndarray:
    v = up - (up @ normal) * normal
    norm = float(np.linalg.norm(v))
    if norm < _MIN_OFF_AXIS_SINE:
        raise ValueError(
            f"{name}: the flexion axis is within 20 deg of the vertical in the static pose; gravity cannot fix the "
            "rotation about it (choose a static pose with the elbow's axis closer to horizontal)"
        )
    return v / norm


def functional_segment_alignment(
    flexion_axis_upper,
    flexion_axis_fore,
    pronation_axis_fore,
    q_gs_upper_static,
    q_gs_fore_static,
    *,
    static_elbow_flexion_rad: float | None = None,
    q_gt=None,
    shared_heading: bool = True,
) -> SegmentCalibration:
    """Sensor-to-segment alignment from functional movements and one static pose (OpenSense-like).

    Forearm: z is the pronation axis (:func:`pronation_axis_from_movement`), y minus the flexion axis made
    perpendicular to it; so the pose's forearm rotation is the zero of pronation. Upper arm: y is minus the flexion
    axis, z (its long axis) the direction perpendicular to it that gravity and the elbow flexion fix. In the plane
    perpendicular to the flexion axis, both sensors see the same vertical, and the forearm's long axis is the
    upper arm's turned by the elbow flexion about the flexion axis. So, with ``static_elbow_flexion_rad`` given,
    the upper arm's long axis is the forearm's (measured) turned back by it, whatever the upper arm's elevation;
    the end of the forearm axis that leaves the upper arm below horizontal is proximal. Without it the upper arm is
    assumed to hang vertically in the static pose (its long axis is the vertical made perpendicular to the flexion
    axis), and the end of the forearm axis that puts the implied elbow flexion inside
    :data:`ELBOW_FLEXION_RANGE_RAD` is proximal; a raised upper arm then tilts the upper arm's frame by its
    elevation about the flexion axis.

    Only the sensors' inclinations are used for the segment frames, so 6D orientations serve as well (then
    ``shared_heading=False``). The trunk T is upright and faces the upper arm's heading in the static pose (the
    rotation about the vertical nearest to ``R_G,upperarm``, as the forearm sensor sees it through the elbow
    flexion too): exact when the upper arm's rotation from hanging is about a horizontal axis; give ``q_gt``
    otherwise, or use :func:`known_pose_alignment` when the whole pose is known.

    Parameters
    ----------
    flexion_axis_upper : (3,) array_like
        The elbow's flexion axis in the upper-arm sensor's frame, positive rotation = flexion
        (``HingeAxisFit.axis_upper``).
    flexion_axis_fore : (3,) array_like
        The same axis in the forearm sensor's frame in the static pose (``HingeAxisFit.axis_fore_reference`` with
        the reference sample in the pose), same sign.
    pronation_axis_fore : (3,) array_like
        The forearm's long axis in the forearm sensor's frame, either sign.
    q_gs_upper_static, q_gs_fore_static : (N, 4) or (4,) array_like
        ``R_GS`` of both sensors in the static pose (averaged; rows with NaN left out and counted).
    static_elbow_flexion_rad : float, optional
        Elbow flexion of the static pose (rad, e.g. a goniometer's), with no carrying angle.
    q_gt : (4,) array_like, optional
        Trunk orientation ``R_GT`` when known (shared heading only).
    shared_heading : bool
        False for 6D orientations: each segment gets its own trunk frame in its sensor's global frame.

    Returns
    -------
    SegmentCalibration
        ``mode="functional"``, with the static elbow flexion (given or implied), the residuals and the assumption
        made; all NaN when an axis is NaN or a static window has no finite row.

    Raises
    ------
    ValueError
        On bad shapes or zero axes, the pronation axis within 20 deg of the flexion axis, the flexion axis within
        20 deg of the vertical in the static pose, or (flexion given) an upper arm within 5 deg of horizontal.
    """
    h_u = _axis(flexion_axis_upper, "flexion_axis_upper")
    h_f = _axis(flexion_axis_fore, "flexion_axis_fore")
    p_f = _axis(pronation_axis_fore, "pronation_axis_fore")
    mean_gs, samples, lost = {}, {}, {}
    for name, q, arg in (
        ("upperarm", q_gs_upper_static, "q_gs_upper_static"),
        ("forearm", q_gs_fore_static, "q_gs_fore_static"),
    ):
        mean_gs[name], samples[name], lost[name] = _static_mean(q, arg)
    if q_gt is not None and not shared_heading:
        raise ValueError("q_gt cannot be used with shared_heading=False: the sensors share no heading with a trunk")
    given_flexion = None if static_elbow_flexion_rad is None else float(static_elbow_flexion_rad)
    inputs = [h_u, h_f, p_f, *mean_gs.values()]
    if given_flexion is not None:
        inputs.append(np.array([given_flexion]))
    if not all(np.all(np.isfinite(v)) for v in inputs):
        return _nan_calibration(
            "functional", samples, lost, "a NaN axis or flexion, or a static window without a finite row"
        )
    long_f = p_f - (p_f @ h_f) * h_f
    if float(np.linalg.norm(long_f)) < _MIN_OFF_AXIS_SINE:
        raise ValueError(
            "pronation_axis_fore is within 20 deg of flexion_axis_fore: the pronation movement was dominated by "
            "flexion, or the axes are not from the same forearm"
        )
    long_f = long_f / np.linalg.norm(long_f)
    up_u = frames.rotate_to_sensor(mean_gs["upperarm"], frames.UP)
    up_f = frames.rotate_to_sensor(mean_gs["forearm"], frames.UP)
    v_u = _vertical_in_plane(up_u, h_u, "upperarm")
    v_f = _vertical_in_plane(up_f, h_f, "forearm")
    forearm_angle = float(np.arctan2(np.cross(v_f, long_f) @ h_f, v_f @ long_f))  # about the flexion axis, from up
    if given_flexion is not None:
        upper_angle = float(frames.wrap_angle(forearm_angle - given_flexion))
        if abs(np.cos(upper_angle)) < np.sin(np.radians(5.0)):
            raise ValueError(
                "the upper arm is within 5 deg of horizontal in the static pose: gravity cannot tell which end of "
                "the forearm axis is proximal"
            )
        proximal_sign = 1.0 if np.cos(upper_angle) > 0 else -1.0
        if proximal_sign < 0:
            upper_angle = float(frames.wrap_angle(upper_angle + np.pi))
        flexion = given_flexion
        assumption = "upper arm's long axis from the forearm's and the given elbow flexion; upper arm below horizontal"
    else:
        upper_angle = 0.0
        low, high = ELBOW_FLEXION_RANGE_RAD
        flexion = float((forearm_angle - low) % (2 * np.pi) + low)
        proximal_sign = 1.0
        if flexion >= high:
            proximal_sign, flexion = -1.0, float((forearm_angle + np.pi - low) % (2 * np.pi) + low)
        assumption = "upper arm hanging vertically in the static pose (no elbow flexion given)"
    z_u = np.cos(upper_angle) * v_u + np.sin(upper_angle) * np.cross(h_u, v_u)
    z_f = proximal_sign * p_f
    y_f = -(h_f - (h_f @ z_f) * z_f)
    alignment = {"upperarm": _frame(-h_u, z_u), "forearm": _frame(y_f / np.linalg.norm(y_f), z_f)}
    residual = {
        "upperarm": abs(_angle(h_u, up_u) - _angle(h_f, up_f)),
        "forearm": abs(_angle(p_f, h_f) - 0.5 * np.pi),
    }
    elbow = frames.quat_from_axis_angle(FLEXION_AXIS_SEGMENT, flexion)  # R_upperarm,forearm of the static pose
    implied_upper = {
        "upperarm": frames.quat_multiply(mean_gs["upperarm"], alignment["upperarm"]),
        "forearm": frames.quat_multiply(
            frames.quat_multiply(mean_gs["forearm"], alignment["forearm"]), frames.quat_conjugate(elbow)
        ),
    }
    headings = [yaw_of(frames.quat_to_matrix(implied_upper[s])) for s in _SEGMENTS]
    own = None
    if q_gt is not None:
        q_gt_used = frames.quat_normalize(as_quaternions(q_gt, "q_gt"))
        spread = 0.0
    else:
        mean_heading = float(np.arctan2(np.mean(np.sin(headings)), np.mean(np.cos(headings))))
        q_gt_used = _z_rotation(mean_heading)
        if shared_heading:
            spread = float(abs(frames.wrap_angle(headings[0] - headings[1])))
        else:
            own = {s: _z_rotation(h) for s, h in zip(_SEGMENTS, headings, strict=True)}
            spread = float("nan")
    return SegmentCalibration(
        q_gt_used,
        alignment,
        {s: float("nan") for s in _SEGMENTS},
        spread,
        "functional",
        own,
        samples,
        lost,
        residual,
        float(flexion),
        assumption,
    )
