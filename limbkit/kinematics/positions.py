"""Joint positions (paper eq. 16): a serial chain of segments and the paper's two-segment arm."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.kinematics._common import SEGMENT_AXIS, as_quaternions
from limbkit.kinematics.alignment import SegmentAlignment, reference_pose_alignment, segment_orientations


def _check_length(value: float, name: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a positive length in metres, got {value!r}")
    return value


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
    qs = [as_quaternions(q, f"q_t_segments[{i}]") for i, q in enumerate(q_t_segments)]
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
    q1 = as_quaternions(q_sh_s_upper, "q_sh_s_upper")
    q2 = as_quaternions(q_sh_s_fore, "q_sh_s_fore")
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
