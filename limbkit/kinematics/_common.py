"""What the kinematics modules share: the segment and ISB axis conventions, the quaternion input check and the
heading of a rotation.
"""

from __future__ import annotations

import numpy as np

SEGMENT_AXIS = np.array([0.0, 0.0, -1.0])
"""Unit vector from a segment's proximal to its distal joint, in segment axes."""

TRUNK_FROM_ISB = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
"""Columns: the ISB X, Y, Z axes in trunk (T) coordinates (``X = x``, ``Y = z``, ``Z = -y``)."""


def as_quaternions(q, name: str) -> np.ndarray:
    """``q`` as a float array of scalar-first quaternions, (4,) or (N, 4); a ValueError naming ``name`` otherwise."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != 4 or q.ndim not in (1, 2):
        raise ValueError(f"{name} must be scalar-first quaternions of shape (4,) or (N, 4), got {q.shape}")
    return q


def yaw_of(matrix: np.ndarray) -> float:
    """The rotation angle about z of the z-rotation nearest to ``matrix`` (Frobenius norm)."""
    return float(np.arctan2(matrix[1, 0] - matrix[0, 1], matrix[0, 0] + matrix[1, 1]))
