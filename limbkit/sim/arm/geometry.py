"""Forward and inverse kinematics of the twin's arm: segment trajectories from joint coordinates, and back.

The twin has its own kinematics and imports no algorithm (ARCHITECTURE.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.sim.arm.anthropometry import FOREARM_M, PRONATION_AT_TABLE_DEG, SWIVEL_DEG, TRUNK_HEADING_DEG, UPPER_ARM_M
from limbkit.sim.arm.joint_plans import JointPlan, JointState
from limbkit.sim.arm.rotations import X_AXIS, Y_AXIS, Z_AXIS, axis_rotation, compose_rotations
from limbkit.sim.motion import Trajectory


@dataclass(frozen=True)
class ArmGeometry:
    """Segment lengths (m) and the trunk's orientation ``R_GT`` (scalar-first)."""

    upper_arm_m: float = UPPER_ARM_M
    forearm_m: float = FOREARM_M
    q_gt: tuple = tuple(frames.quat_from_axis_angle(Z_AXIS, math.radians(TRUNK_HEADING_DEG)).tolist())


@dataclass(frozen=True)
class ArmMotion:
    """The exact motion of the arm on a time base.

    ``upperarm`` and ``forearm`` are segment trajectories in G (origins at the shoulder and the elbow);
    ``q_t_upperarm`` / ``q_t_forearm`` the orientations in T; ``elbow_t_m`` / ``wrist_t_m`` positions in T.
    """

    joints: JointState
    upperarm: Trajectory
    forearm: Trajectory
    q_t_upperarm: np.ndarray
    q_t_forearm: np.ndarray
    elbow_t_m: np.ndarray
    wrist_t_m: np.ndarray


def segment_rotations(joints: JointState):
    """``(q, omega_b, alpha_b)`` of the humerus and the forearm relative to T, from the joint state."""
    q, qd, qdd = joints.q, joints.qd, joints.qdd
    plane = axis_rotation(Z_AXIS, q[:, 0], qd[:, 0], qdd[:, 0])
    elevation = axis_rotation(X_AXIS, -q[:, 1], -qd[:, 1], -qdd[:, 1])
    axial = axis_rotation(Z_AXIS, q[:, 2], qd[:, 2], qdd[:, 2])
    flexion = axis_rotation(-Y_AXIS, q[:, 3], qd[:, 3], qdd[:, 3])
    pronation = axis_rotation(Z_AXIS, q[:, 4], qd[:, 4], qdd[:, 4])
    humerus = compose_rotations(compose_rotations(plane, elevation), axial)
    forearm = compose_rotations(humerus, compose_rotations(flexion, pronation))
    return humerus, forearm


def arm_motion(plan: JointPlan, time_s, geometry: ArmGeometry = ArmGeometry()) -> ArmMotion:
    """Evaluate the arm at ``time_s``: segment trajectories in G, joint positions in T."""
    joints = plan.evaluate(time_s)
    humerus, forearm = segment_rotations(joints)
    n = len(joints.time_s)
    q_gt = np.asarray(geometry.q_gt, dtype=float)
    zeros = np.zeros((n, 3))
    upper = Trajectory(
        joints.time_s, frames.quat_multiply(q_gt, humerus[0]), humerus[1], humerus[2], zeros, zeros.copy()
    )
    elbow = upper.at_point((0.0, 0.0, -geometry.upper_arm_m))
    fore = Trajectory(
        joints.time_s, frames.quat_multiply(q_gt, forearm[0]), forearm[1], forearm[2], elbow.pos_g_m, elbow.acc_g_mps2
    )
    wrist = fore.at_point((0.0, 0.0, -geometry.forearm_m))
    to_trunk = lambda v: frames.rotate_to_sensor(np.broadcast_to(q_gt, (n, 4)), v)  # noqa: E731
    return ArmMotion(joints, upper, fore, humerus[0], forearm[0], to_trunk(elbow.pos_g_m), to_trunk(wrist.pos_g_m))


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def shoulder_coordinates(r_t_humerus: np.ndarray, reference_plane_rad: float = 0.0) -> tuple[float, float, float]:
    """``(plane, elevation, axial)`` with ``R = Rz(plane) Rx(-elevation) Rz(axial)``; at zero elevation the plane
    is set to ``reference_plane_rad`` (only ``plane + axial`` is defined there).
    """
    r = np.asarray(r_t_humerus, dtype=float)
    elevation = math.acos(float(np.clip(r[2, 2], -1.0, 1.0)))
    if math.sin(elevation) < 1e-9:
        plane = reference_plane_rad
        total = math.atan2(r[1, 0], r[0, 0])
        return plane, elevation, total - plane
    plane = math.atan2(-r[0, 2], r[1, 2])
    axial = math.atan2(-r[2, 0], -r[2, 1])
    return plane, elevation, axial


def wrist_posture(
    target_t_m,
    *,
    swivel_rad: float = math.radians(SWIVEL_DEG),
    pronation_rad: float = math.radians(PRONATION_AT_TABLE_DEG),
    geometry: ArmGeometry = ArmGeometry(),
) -> np.ndarray:
    """Inverse kinematics: the joint coordinates that put the wrist at ``target_t_m`` (trunk frame).

    The elbow flexion follows from the shoulder-wrist distance (law of cosines); the elbow lies on the circle
    of possible positions, ``swivel_rad`` lateral of its lowest point; the humerus's axial rotation makes the
    elbow flex in the plane of the upper arm and the forearm.
    """
    p = np.asarray(target_t_m, dtype=float)
    l1, l2 = geometry.upper_arm_m, geometry.forearm_m
    d = float(np.linalg.norm(p))
    if not abs(l1 - l2) < d < l1 + l2:
        raise ValueError(f"wrist target {p.tolist()} m is out of reach ({abs(l1 - l2):.3f} < |p| < {l1 + l2:.3f} m)")
    flexion = math.acos((d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2))
    w = p / d
    beta = math.acos((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d))
    down = np.array([0.0, 0.0, -1.0])
    n0 = _unit(down - (down @ w) * w)
    n1 = np.cross(w, n0)
    if n1 @ np.array([0.0, -1.0, 0.0]) < 0:  # lateral is -y for the right arm
        n1 = -n1
    n = math.cos(swivel_rad) * n0 + math.sin(swivel_rad) * n1
    elbow = l1 * math.cos(beta) * w + l1 * math.sin(beta) * n
    z_h = -elbow / l1
    v = (p - elbow) / l2
    x_h = _unit(v + math.cos(flexion) * z_h)
    y_h = np.cross(z_h, x_h)
    plane, elevation, axial = shoulder_coordinates(np.column_stack([x_h, y_h, z_h]))
    return np.array([plane, elevation, axial, flexion, pronation_rad])


def nearest_branch(posture: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """The same posture with plane and axial angles shifted by 2 pi to lie nearest to ``previous``."""
    out = posture.copy()
    for j in (0, 2):
        out[j] = previous[j] + frames.wrap_angle(out[j] - previous[j])
    return out


def hanging_posture(plane_rad: float = 0.0) -> np.ndarray:
    """The reference pose (arm hanging, elbow extended, thumb forward) written with a chosen plane of elevation."""
    return np.array([plane_rad, 0.0, -plane_rad, 0.0, 0.0])
