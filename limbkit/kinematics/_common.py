"""What the kinematics modules share: the segment and ISB axis conventions, the quaternion input checks (and the
rows a NaN makes unusable) and the heading of a rotation.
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


def finite_quaternions(q, name: str) -> tuple[np.ndarray, np.ndarray]:
    """``q`` checked as by :func:`as_quaternions`, with the rows that hold a non-finite value replaced by the identity.

    Returns the filled quaternions and the boolean mask of the replaced rows (shape ``q.shape[:-1]``), so that a
    computation can run on every row and the caller puts NaN back where the mask is set. A row of zeros is no
    orientation at all (rather than a lost sample): it is a ValueError naming ``name`` and the row.
    """
    q = as_quaternions(q, name)
    lost = ~np.all(np.isfinite(q), axis=-1)
    zero = np.all(q == 0.0, axis=-1)
    if np.any(zero):
        row = int(np.flatnonzero(np.atleast_1d(zero))[0])
        where = f"row {row}" if q.ndim == 2 else "the quaternion"
        raise ValueError(f"{name} has a zero quaternion ({where}): not a rotation")
    if np.any(lost):
        q = np.where(lost[..., None], np.array([1.0, 0.0, 0.0, 0.0]), q)
    return q, lost


def yaw_of(matrix: np.ndarray) -> float:
    """The rotation angle about z of the z-rotation nearest to ``matrix`` (Frobenius norm)."""
    return float(np.arctan2(matrix[1, 0] - matrix[0, 1], matrix[0, 0] + matrix[1, 1]))
