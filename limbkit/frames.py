"""Frames, rotations and angle conventions: the one place where limbkit converts between them.

Conventions (ARCHITECTURE.md, "Frames and units"):

* Global frame G is North-West-Up (NWU): x to magnetic north, y to local west, z up, as in the paper and the
  Xsens MTx. A static accelerometer reads +g on the axis pointing up (specific force).
* An orientation is the rotation ``R_GS`` that takes sensor-frame vectors into G: ``v_G = R_GS @ v_S``.
* Quaternions are scalar-first ``[w, x, y, z]`` (Hamilton product) in files and in the public API; inside,
  ``scipy.spatial.transform.Rotation`` does the work. Conversion between the two orders happens only here.
* Euler angles are the aerospace Z-Y'-X'' sequence: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (paper eq. 6),
  which is scipy's intrinsic ``"ZYX"``. Arrays of Euler angles are ordered ``[yaw, pitch, roll]`` (the order of
  the sequence), in radians.

The paper's equations (6), (7) and (11) are written out by hand below so that each can be read beside the
paper; the tests check them against scipy to 1e-12.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

GRAVITY_MPS2 = 9.80665
"""Standard gravity (m/s^2), the value the simulator and the calibrations use for 1 g."""

UP = np.array([0.0, 0.0, 1.0])
"""The up direction of the global NWU frame."""

NWU_FROM_ENU = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
"""Matrix taking East-North-Up coordinates into North-West-Up ones: a -90 deg rotation about z."""

_Q_NWU_FROM_ENU = np.array([np.sqrt(0.5), 0.0, 0.0, -np.sqrt(0.5)])


def _as_quat_array(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != 4:
        raise ValueError(f"a quaternion array must end in 4 components [w, x, y, z], got shape {q.shape}")
    return q


def as_rotation(q_wxyz) -> Rotation:
    """The scipy ``Rotation`` of scalar-first quaternion(s) ``[w, x, y, z]`` (shape ``(4,)`` or ``(N, 4)``)."""
    q = _as_quat_array(q_wxyz)
    return Rotation.from_quat(q[..., [1, 2, 3, 0]])


def quat_from_rotation(rotation: Rotation) -> np.ndarray:
    """Scalar-first quaternion(s) ``[w, x, y, z]`` of a scipy ``Rotation``, with ``w >= 0``."""
    return quat_canonical(rotation.as_quat()[..., [3, 0, 1, 2]])


def quat_from_matrix(matrix) -> np.ndarray:
    """Scalar-first quaternion(s) of rotation matrix(es) ``(3, 3)`` or ``(N, 3, 3)``."""
    return quat_from_rotation(Rotation.from_matrix(np.asarray(matrix, dtype=float)))


def quat_to_matrix(q_wxyz) -> np.ndarray:
    """Rotation matrix(es) ``R_GS`` of scalar-first quaternion(s)."""
    return as_rotation(q_wxyz).as_matrix()


def quat_multiply(p, q) -> np.ndarray:
    """Hamilton product ``p * q`` of scalar-first quaternions (broadcasting over leading axes).

    As rotations, ``p * q`` applies ``q`` first, then ``p`` (matrix product ``R(p) @ R(q)``).
    """
    p = _as_quat_array(p)
    q = _as_quat_array(q)
    pw, px, py, pz = np.moveaxis(p, -1, 0)
    qw, qx, qy, qz = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ],
        axis=-1,
    )


def quat_conjugate(q) -> np.ndarray:
    """Conjugate ``[w, -x, -y, -z]``: the inverse rotation of a unit quaternion."""
    return _as_quat_array(q) * np.array([1.0, -1.0, -1.0, -1.0])


def quat_normalize(q) -> np.ndarray:
    """Unit quaternion(s); raises ``ValueError`` on a zero quaternion instead of returning NaN silently."""
    q = _as_quat_array(q)
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm == 0):
        raise ValueError("cannot normalise a zero quaternion")
    return q / norm


def quat_canonical(q) -> np.ndarray:
    """The sign of each quaternion chosen so that ``w >= 0`` (q and -q are the same rotation).

    For ``w == 0`` the first non-zero vector component is made positive, so the choice is unique.
    """
    q = np.array(_as_quat_array(q), dtype=float, copy=True)
    flat = q.reshape(-1, 4)
    nonzero = flat != 0
    first = np.argmax(nonzero, axis=1)
    leading = flat[np.arange(len(flat)), first]
    flat[leading < 0] *= -1.0
    return flat.reshape(q.shape)


def quat_align_sign(q, reference) -> np.ndarray:
    """``q`` with its sign flipped wherever it points away from ``reference`` (negative 4D dot product).

    This is what a filter does before blending a measured quaternion with its prediction.
    """
    q = _as_quat_array(q)
    dot = np.sum(q * _as_quat_array(reference), axis=-1, keepdims=True)
    return np.where(dot < 0, -q, q)


def quat_continuous(q) -> np.ndarray:
    """A quaternion series ``(N, 4)`` with signs chosen so that successive samples do not jump to ``-q``."""
    q = np.array(_as_quat_array(q), dtype=float, copy=True)
    if q.ndim != 2:
        raise ValueError(f"quat_continuous needs an (N, 4) series, got shape {q.shape}")
    dots = np.sum(q[1:] * q[:-1], axis=1)
    flips = np.concatenate([[False], dots < 0])
    sign = np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0)
    return q * sign[:, None]


def quat_from_axis_angle(axis, angle_rad) -> np.ndarray:
    """Quaternion(s) of a right-hand rotation by ``angle_rad`` about ``axis`` (normalised here)."""
    axis = np.asarray(axis, dtype=float)
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    half = 0.5 * np.asarray(angle_rad, dtype=float)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axis], axis=-1)


def unit_vector(vector, name: str) -> np.ndarray:
    """``vector`` (3,) scaled to unit length, in whatever frame it was given; a ValueError naming ``name`` when it is
    not a 3-vector, or is zero or not finite.
    """
    vector = np.asarray(vector, dtype=float)
    if vector.shape != (3,):
        raise ValueError(f"{name} must be a 3-vector, got shape {vector.shape}")
    norm = float(np.linalg.norm(vector))
    if not np.isfinite(norm) or norm < 1e-12:
        raise ValueError(f"{name} must be a finite non-zero 3-vector, got {vector.tolist()}")
    return vector / norm


def rotate_to_global(q_gs, v_sensor) -> np.ndarray:
    """``v_G = R_GS v_S`` for quaternion(s) ``q_gs`` and vector(s) ``v_sensor`` (shapes broadcast)."""
    return np.einsum("...ij,...j->...i", quat_to_matrix(q_gs), np.asarray(v_sensor, dtype=float))


def rotate_to_sensor(q_gs, v_global) -> np.ndarray:
    """``v_S = R_GS^T v_G``: a global vector (gravity, the Earth's field) seen in the sensor frame."""
    return np.einsum("...ji,...j->...i", quat_to_matrix(q_gs), np.asarray(v_global, dtype=float))


# --- the paper's Euler equations -----------------------------------------------------------------------------


def euler_zyx_to_matrix(yaw, pitch, roll) -> np.ndarray:
    """Paper eq. (6): ``R_GS = Rz(yaw) Ry(pitch) Rx(roll)``, angles in rad, result ``(..., 3, 3)``."""
    yaw, pitch, roll = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (yaw, pitch, roll)))
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    rows = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def matrix_to_euler_zyx(matrix) -> np.ndarray:
    """Paper eq. (7): ``[yaw, pitch, roll]`` (rad) of rotation matrix(es) ``R_GS``.

    ``roll = atan2(R32, R33)``, ``pitch = -asin(R31)``, ``yaw = atan2(R21, R11)`` (1-based indices as printed;
    the two-argument arctangent gives the full +-180 deg range the printed ``atan`` of a ratio cannot). Near
    ``pitch = +-90 deg`` yaw and roll are not separable (gimbal lock); there the formulas still return finite
    angles whose sum or difference is the meaningful quantity.
    """
    r = np.asarray(matrix, dtype=float)
    yaw = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    pitch = -np.arcsin(np.clip(r[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    return np.stack([yaw, pitch, roll], axis=-1)


def euler_zyx_to_quat(yaw, pitch, roll) -> np.ndarray:
    """Paper eq. (11): scalar-first quaternion of the Z-Y'-X'' Euler angles (rad).

    ``w = c(yaw/2) c(pitch/2) c(roll/2) + s(yaw/2) s(pitch/2) s(roll/2)`` and likewise for x, y, z; the result
    is the quaternion of eq. (6)'s matrix, sign as the formula gives it (``w >= 0`` for |angles| <= 180 deg).
    """
    yaw, pitch, roll = (0.5 * np.asarray(a, dtype=float) for a in (yaw, pitch, roll))
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    return np.stack(
        np.broadcast_arrays(
            cy * cp * cr + sy * sp * sr,
            cy * cp * sr - sy * sp * cr,
            cy * sp * cr + sy * cp * sr,
            sy * cp * cr - cy * sp * sr,
        ),
        axis=-1,
    )


def quat_to_euler_zyx(q_wxyz) -> np.ndarray:
    """``[yaw, pitch, roll]`` (rad) of scalar-first quaternion(s), through eq. (7)."""
    return matrix_to_euler_zyx(quat_to_matrix(q_wxyz))


def wrap_angle(angle_rad):
    """Angle(s) wrapped into ``[-pi, pi)``."""
    return (np.asarray(angle_rad, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


# --- NWU and ENU ---------------------------------------------------------------------------------------------


def vec_nwu_from_enu(v_enu) -> np.ndarray:
    """Global vector(s) from East-North-Up to North-West-Up coordinates: ``(n, w, u) = (y, -x, z)``."""
    v = np.asarray(v_enu, dtype=float)
    return np.stack([v[..., 1], -v[..., 0], v[..., 2]], axis=-1)


def vec_enu_from_nwu(v_nwu) -> np.ndarray:
    """Global vector(s) from North-West-Up to East-North-Up coordinates: ``(e, n, u) = (-w, n, u)``."""
    v = np.asarray(v_nwu, dtype=float)
    return np.stack([-v[..., 1], v[..., 0], v[..., 2]], axis=-1)


def quat_nwu_from_enu(q_enu_s) -> np.ndarray:
    """Orientation(s) ``R_ENU,S`` re-expressed as ``R_NWU,S`` (left-multiplied by the frame change)."""
    return quat_multiply(_Q_NWU_FROM_ENU, _as_quat_array(q_enu_s))


def quat_enu_from_nwu(q_nwu_s) -> np.ndarray:
    """Orientation(s) ``R_NWU,S`` re-expressed as ``R_ENU,S``."""
    return quat_multiply(quat_conjugate(_Q_NWU_FROM_ENU), _as_quat_array(q_nwu_s))


def angle_between_quats(p, q) -> np.ndarray:
    """Rotation angle (rad, in ``[0, pi]``) of ``p * conj(q)``: how far apart two orientations are."""
    w = np.abs(np.sum(_as_quat_array(p) * _as_quat_array(q), axis=-1))
    return 2.0 * np.arccos(np.clip(w, 0.0, 1.0))
