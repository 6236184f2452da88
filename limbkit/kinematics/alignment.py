"""Orientations in the trunk frame (paper eq. 15) and the sensor-to-segment alignment from a static reference pose."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.kinematics._common import SEGMENT_AXIS, as_quaternions, yaw_of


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
    q_gs = as_quaternions(q_gs, "q_gs")
    q_ss = as_quaternions(q_sensor_segment, "q_sensor_segment")
    q = frames.quat_multiply(q_gs, q_ss)
    if q_gt is not None:
        q = frames.quat_multiply(frames.quat_conjugate(as_quaternions(q_gt, "q_gt")), q)
    return frames.quat_normalize(q)


def mean_orientation(q) -> np.ndarray:
    """Average orientation of a quaternion series (the eigenvector of ``sum q q^T`` with the largest eigenvalue,
    Markley et al., J Guid Control Dyn 30:1193, 2007); insensitive to the sign of each quaternion.
    """
    q = as_quaternions(q, "q")
    q = q.reshape(-1, 4)
    if not np.all(np.isfinite(q)):
        raise ValueError("mean_orientation: the quaternions contain NaN or inf")
    _, vectors = np.linalg.eigh(q.T @ q)
    return frames.quat_canonical(vectors[:, -1])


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
        reference.update(
            {n: as_quaternions(q, f"q_t_segment_reference[{n!r}]") for n, q in q_t_segment_reference.items()}
        )
    mean_gs = {}
    nominal_g = {}
    for name in names:
        q = as_quaternions(q_gs_reference[name], f"q_gs_reference[{name!r}]")
        mean_gs[name] = mean_orientation(q) if q.ndim == 2 else frames.quat_normalize(q)
        q_s_seg = frames.quat_conjugate(
            as_quaternions(q_segment_sensor_nominal[name], f"q_segment_sensor_nominal[{name!r}]")
        )
        nominal_g[name] = frames.quat_multiply(mean_gs[name], q_s_seg)  # R_G,segment if mounted as intended
    own_gt = None
    if q_gt is None:
        headings = []
        for name in names:
            implied_gt = frames.quat_to_matrix(
                frames.quat_multiply(nominal_g[name], frames.quat_conjugate(reference[name]))
            )
            headings.append(yaw_of(implied_gt))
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
        q_gt_used = frames.quat_normalize(as_quaternions(q_gt, "q_gt"))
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
