"""Rotations with their rates: elementary rotations about fixed axes and their exact composition."""

from __future__ import annotations

import numpy as np

from limbkit import frames
from limbkit.sim.motion import Trajectory

X_AXIS = np.array([1.0, 0.0, 0.0])


Y_AXIS = np.array([0.0, 1.0, 0.0])


Z_AXIS = np.array([0.0, 0.0, 1.0])


def axis_rotation(axis, angle_rad, rate_rad_s, accel_rad_s2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A rotation about a fixed unit axis with its body rate and acceleration: ``(q, omega_b, alpha_b)``.

    For a rotation about a fixed axis the body and space rates coincide: ``omega = u theta'``,
    ``alpha = u theta''``.
    """
    u = np.asarray(axis, dtype=float)
    angle = np.asarray(angle_rad, dtype=float)
    q = frames.quat_from_axis_angle(np.broadcast_to(u, angle.shape + (3,)), angle)
    return q, np.asarray(rate_rad_s, float)[:, None] * u, np.asarray(accel_rad_s2, float)[:, None] * u


def compose_rotations(parent, child) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``R = R1 R2`` with body rates: ``omega = R2^T omega1 + omega2``,
    ``alpha = R2^T alpha1 + alpha2 + (R2^T omega1) x omega2``.

    Each argument is ``(q, omega_b, alpha_b)`` with the rates in that rotation's own (body) axes; the child's
    rates are relative to the parent. The acceleration formula is the time derivative of the rate formula
    (``d(R2^T)/dt = -[omega2]x R2^T``).
    """
    q1, w1, a1 = parent
    q2, w2, a2 = child
    w1_in_2 = frames.rotate_to_sensor(q2, w1)
    a1_in_2 = frames.rotate_to_sensor(q2, a1)
    return (frames.quat_multiply(q1, q2), w1_in_2 + w2, a1_in_2 + a2 + np.cross(w1_in_2, w2))


def trajectory_rotated(trajectory: Trajectory, relative) -> Trajectory:
    """A body frame rotating relative to ``trajectory``'s frame about its origin (same position, acceleration)."""
    q, w, a = compose_rotations((trajectory.q_gb, trajectory.omega_b_rad_s, trajectory.alpha_b_rad_s2), relative)
    return Trajectory(trajectory.time_s, q, w, a, trajectory.pos_g_m, trajectory.acc_g_mps2, trajectory.phases)
