"""ISB joint angles (Wu et al. 2005): shoulder Y-X-Y, elbow Z-X-Y, and the inclination of a segment."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit.kinematics._common import SEGMENT_AXIS, TRUNK_FROM_ISB, finite_quaternions

_MIRROR_ISB_Z = np.diag([1.0, 1.0, -1.0])


def _isb_matrices(q, side: str) -> np.ndarray:
    if side not in ("right", "left"):
        raise ValueError(f"side must be 'right' or 'left', got {side!r}")
    r = frames.quat_to_matrix(q)
    r_isb = TRUNK_FROM_ISB.T @ r @ TRUNK_FROM_ISB
    if side == "left":
        r_isb = _MIRROR_ISB_Z @ r_isb @ _MIRROR_ISB_Z
    return r_isb


def _nan_where(lost: np.ndarray, angle):
    """``angle`` with NaN in the lost rows (a scalar stays a scalar); untouched when no row is lost."""
    return np.where(lost, np.nan, angle)[()] if np.any(lost) else angle


@dataclass(frozen=True)
class ShoulderAngles:
    """ISB Y-X-Y angles of the humerus relative to the thorax (rad); see the module docstring.

    ``lost_samples`` counts the input rows with a non-finite value, whose angles are NaN.
    """

    plane_of_elevation_rad: np.ndarray
    elevation_rad: np.ndarray
    axial_rotation_rad: np.ndarray
    lost_samples: int = 0


@dataclass(frozen=True)
class ElbowAngles:
    """ISB Z-X-Y angles of the forearm relative to the humerus (rad).

    ``lost_samples`` counts the samples where either input row has a non-finite value; their angles are NaN.
    """

    flexion_rad: np.ndarray
    carrying_angle_rad: np.ndarray
    pronation_rad: np.ndarray
    lost_samples: int = 0


_LOCK_TOLERANCE = 1e-7


def shoulder_angles(q_t_humerus, side: str = "right") -> ShoulderAngles:
    """Shoulder angles (ISB Y-X-Y) from the upper-arm orientation in the trunk frame.

    Elevation is in ``[0, pi]`` (0 with the arm hanging); plane of elevation and axial rotation in
    ``[-pi, pi)``. Where the elevation is within 1e-7 rad of 0 or pi the plane is set to 0. A row with a NaN gives
    NaN angles (counted in ``lost_samples``); a row of zeros is a ValueError.
    """
    q, lost = finite_quaternions(q_t_humerus, "q_t_humerus")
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
    return ShoulderAngles(
        _nan_where(lost, plane), _nan_where(lost, b), _nan_where(lost, axial), int(np.count_nonzero(lost))
    )


def elbow_angles(q_t_humerus, q_t_forearm, side: str = "right") -> ElbowAngles:
    """Elbow angles (ISB Z-X-Y) of the forearm relative to the humerus: flexion, carrying angle, pronation.

    A sample where either orientation has a NaN gives NaN angles (counted in ``lost_samples``); a row of zeros is a
    ValueError.
    """
    q_humerus, lost_humerus = finite_quaternions(q_t_humerus, "q_t_humerus")
    q_forearm, lost_forearm = finite_quaternions(q_t_forearm, "q_t_forearm")
    q_rel = frames.quat_multiply(frames.quat_conjugate(q_humerus), q_forearm)
    lost = np.logical_or(lost_humerus, lost_forearm)
    r_isb = _isb_matrices(q_rel, side)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        flexion, carrying, pronation = np.moveaxis(Rotation.from_matrix(r_isb).as_euler("ZXY"), -1, 0)
    return ElbowAngles(
        _nan_where(lost, flexion),
        _nan_where(lost, carrying),
        _nan_where(lost, pronation),
        int(np.count_nonzero(lost)),
    )


def elbow_flexion(q_t_humerus, q_t_forearm, side: str = "right") -> np.ndarray:
    """Elbow flexion (rad, ISB Z-X-Y first angle): 0 with the elbow extended, positive in flexion; NaN where lost."""
    return elbow_angles(q_t_humerus, q_t_forearm, side).flexion_rad


def segment_inclination(q_t_segment) -> np.ndarray:
    """Angle (rad) between a segment's proximal-to-distal axis and straight down: 0 hanging, pi/2 horizontal.

    For the upper arm it equals the ISB elevation; unlike a decomposition it has no singularity. A row with a NaN
    gives NaN.
    """
    q, lost = finite_quaternions(q_t_segment, "q_t_segment")
    axis = frames.rotate_to_global(q, SEGMENT_AXIS)
    return _nan_where(lost, np.arccos(np.clip(-axis[..., 2], -1.0, 1.0)))
