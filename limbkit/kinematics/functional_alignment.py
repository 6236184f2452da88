"""Functional alignment: the elbow's flexion axis from a flexion-extension movement, and the sensor-to-segment
alignment it fixes together with a static pose.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.kinematics._common import SEGMENT_AXIS, as_quaternions, finite_quaternions, yaw_of
from limbkit.kinematics.alignment import SegmentAlignment, mean_orientation

FLEXION_AXIS_SEGMENT = np.array([0.0, -1.0, 0.0])
"""Direction (segment axes) of the elbow's flexion axis: positive rotation about it is flexion (the distal end of
the forearm moves anteriorly from the hanging arm), the same for a right and a left arm (ISB Z of the right arm)."""

MIN_FLEXION_RANGE_RAD = float(np.radians(30.0))
"""Default: a fit whose flexion angle spans less than this (1st-99th percentile) is not excited."""
MIN_HINGE_FRACTION = 0.9
"""Default: the share of the (pronation-free) relative rotation along the fitted axis below which it is refused."""


class HingeAxisError(ValueError):
    """The movement does not excite the flexion axis enough to fit it; the message names the movement."""


@dataclass(frozen=True)
class HingeAxisFit:
    """The elbow flexion axis fitted from a movement (:func:`flexion_axis_in_sensors`).

    Attributes
    ----------
    axis_upper : numpy.ndarray
        (3,) unit flexion axis in the upper-arm sensor's frame (positive rotation about it = flexion).
    axis_fore_reference : numpy.ndarray
        (3,) the same axis in the forearm sensor's frame at the reference sample (elbow extended): the forearm's
        flexion axis at its reference forearm rotation.
    hinge_fraction : float
        Share of the relative rotation (sum of squared rates, the forearm long-axis part removed when given)
        along the axis: 1 for a pure hinge, about 1/3 for rotation in every direction.
    flexion_share : float
        Share of the whole relative rotation (pronation included) along the axis.
    flexion_range_rad : float
        Range (1st-99th percentile) of the flexion angle about the axis, from the reference sample.
    flexion_rad : numpy.ndarray
        (N,) flexion angle about the fitted axis relative to the reference sample, NaN where a row was not finite.
    samples : int
        Samples used in the fit (finite rows).
    excited : bool
        Whether the range and the hinge fraction pass the thresholds.
    reason : str
        What was measured against the thresholds, in words.
    """

    axis_upper: np.ndarray
    axis_fore_reference: np.ndarray
    hinge_fraction: float
    flexion_share: float
    flexion_range_rad: float
    flexion_rad: np.ndarray
    samples: int
    excited: bool
    reason: str


def relative_angular_velocity(gyr_upper, gyr_fore, q_gs_upper, q_gs_fore, *, return_lost: bool = False) -> tuple:
    """Angular velocity of the forearm relative to the upper arm, ``(in the upper-arm sensor frame, in the forearm
    sensor frame)``: ``w_U = R_UF w_F - w_U`` and ``w_F = w_F - R_UF^T w_U`` with ``R_UF = R_GS,upper^T R_GS,fore``.

    Parameters
    ----------
    gyr_upper, gyr_fore : array_like
        (N, 3) angular rates, rad/s, each in its own sensor frame.
    q_gs_upper, q_gs_fore : array_like
        (N, 4) scalar-first orientations (sensor -> global) on the same samples.
    return_lost : bool
        Also return the number of lost rows.

    Returns
    -------
    tuple
        ``(w_upper, w_fore)``, each (N, 3) rad/s in the upper-arm and in the forearm sensor's frame, NaN on the rows
        where any input holds a non-finite value; with ``return_lost`` a third item, the count of those rows.

    Raises
    ------
    ValueError
        On shapes that do not match, or a quaternion row of zeros (no orientation at all).
    """
    g_u = np.asarray(gyr_upper, dtype=float)
    g_f = np.asarray(gyr_fore, dtype=float)
    q_u = as_quaternions(q_gs_upper, "q_gs_upper")
    q_f = as_quaternions(q_gs_fore, "q_gs_fore")
    if not (
        g_u.shape == g_f.shape
        and g_u.ndim == 2
        and g_u.shape[1] == 3
        and q_u.shape == q_f.shape
        and q_u.shape[0] == g_u.shape[0]
    ):
        raise ValueError(
            f"gyr_upper, gyr_fore must be (N, 3) and q_gs_upper, q_gs_fore (N, 4) on the same samples, got "
            f"{g_u.shape}, {g_f.shape}, {q_u.shape}, {q_f.shape}"
        )
    q_u, lost_u = finite_quaternions(q_u, "q_gs_upper")
    q_f, lost_f = finite_quaternions(q_f, "q_gs_fore")
    lost = lost_u | lost_f | ~np.isfinite(g_u).all(axis=1) | ~np.isfinite(g_f).all(axis=1)
    in_upper = np.full(g_u.shape, np.nan)
    in_fore = np.full(g_u.shape, np.nan)
    kept = ~lost
    if np.any(kept):
        q_uf = frames.quat_multiply(frames.quat_conjugate(q_u[kept]), q_f[kept])
        in_upper[kept] = frames.rotate_to_global(q_uf, g_f[kept]) - g_u[kept]
        in_fore[kept] = g_f[kept] - frames.rotate_to_global(frames.quat_conjugate(q_uf), g_u[kept])
    if return_lost:
        return in_upper, in_fore, int(np.count_nonzero(lost))
    return in_upper, in_fore


def _unit_vector(v, name: str) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(v)) if v.shape == (3,) else 0.0
    if v.shape != (3,) or not np.isfinite(n) or n < 1e-9:
        raise ValueError(f"{name} must be a non-zero 3-vector, got {v!r}")
    return v / n


def flexion_axis_in_sensors(
    gyr_upper,
    gyr_fore,
    q_gs_upper,
    q_gs_fore,
    *,
    forearm_axis_fore=None,
    reference_index: int = 0,
    min_range_rad: float = MIN_FLEXION_RANGE_RAD,
    min_hinge_fraction: float = MIN_HINGE_FRACTION,
    require: bool = True,
    name: str = "the movement",
) -> HingeAxisFit:
    """The elbow's flexion axis in both sensors' frames, from a flexion-extension movement.

    The flexion axis is fixed in the humerus, so in the upper-arm sensor's frame the relative angular velocity
    :func:`relative_angular_velocity` of a hinge points along one fixed direction: its principal direction (the
    eigenvector of ``sum w w^T`` with the largest eigenvalue; the method of e.g. Seel et al., Sensors 14:6891, 2014,
    in its closed form for known orientations). Forearm rotation (pronation) turns about the forearm's long axis,
    which is fixed in the forearm and perpendicular to the flexion axis; given that axis (``forearm_axis_fore``,
    e.g. gravity in the hanging-arm pose), its component is removed first, so the fit holds for the two-degree-of-
    freedom elbow. The sign is chosen so that the flexion angle (the forearm long axis turning about the axis from
    the reference sample, elbow extended) moves mostly positive: flexion from the extended arm.

    Parameters
    ----------
    gyr_upper, gyr_fore : (N, 3) array_like
        Angular rates (rad/s, offset removed) in each sensor's frame.
    q_gs_upper, q_gs_fore : (N, 4) array_like
        The sensors' orientations ``R_GS`` on the same samples (rows with NaN are left out).
    forearm_axis_fore : (3,) array_like, optional
        The forearm's long axis (towards the elbow) in the forearm sensor's frame. Without it the elbow is taken as
        a pure hinge and the sign of the flexion angle is judged on the forearm sensor's z axis.
    reference_index : int
        A sample with the elbow extended (the start of the static pose): the zero of the flexion angle.
    min_range_rad, min_hinge_fraction : float
        Excitation thresholds (:data:`MIN_FLEXION_RANGE_RAD`, :data:`MIN_HINGE_FRACTION`).
    require : bool
        Raise :class:`HingeAxisError` when the movement does not excite the axis (else return with
        ``excited=False``).
    name : str
        The movement's name in messages (session, sensors).

    Returns
    -------
    HingeAxisFit

    Raises
    ------
    HingeAxisError
        ``require`` and the fit is not excited (flexion range or hinge fraction below the thresholds).
    ValueError
        On shapes that do not match, fewer than 10 finite samples, or a reference sample that is not finite.
    """
    w_upper, w_fore = relative_angular_velocity(gyr_upper, gyr_fore, q_gs_upper, q_gs_fore)
    q_u = as_quaternions(q_gs_upper, "q_gs_upper")
    q_f = as_quaternions(q_gs_fore, "q_gs_fore")
    n = len(w_upper)
    ok = np.all(np.isfinite(w_upper), axis=1) & np.all(np.isfinite(q_u), axis=1) & np.all(np.isfinite(q_f), axis=1)
    if ok.sum() < 10:
        raise ValueError(f"{name}: {int(ok.sum())} finite samples; the flexion-axis fit needs at least 10")
    reference_index = int(reference_index)
    if not (0 <= reference_index < n and ok[reference_index]):
        raise ValueError(f"{name}: reference_index {reference_index} is outside the {n} samples or not finite")
    q_uf = frames.quat_normalize(frames.quat_multiply(frames.quat_conjugate(q_u[ok]), q_f[ok]))
    w = w_upper[ok]
    total = float(np.sum(w * w))
    long_fore = None if forearm_axis_fore is None else _unit_vector(forearm_axis_fore, "forearm_axis_fore")
    probe = long_fore if long_fore is not None else np.array([0.0, 0.0, 1.0])
    long_upper = frames.rotate_to_global(q_uf, np.broadcast_to(probe, (len(q_uf), 3)))  # (M, 3) in upper frame
    if long_fore is not None:
        w = w - np.sum(w * long_upper, axis=1, keepdims=True) * long_upper
    scatter = w.T @ w
    values, vectors = np.linalg.eigh(scatter)
    trace = float(np.trace(scatter))
    axis = vectors[:, -1]
    hinge_fraction = float(values[-1] / trace) if trace > 0 else 0.0
    flexion_share = float(np.sum((w_upper[ok] @ axis) ** 2) / total) if total > 0 else 0.0
    # Flexion angle: the (forearm long) axis turning about `axis`, from the reference sample.
    k = int(np.flatnonzero(ok).searchsorted(reference_index))
    plane = long_upper - np.outer(long_upper @ axis, axis)
    p0 = plane[k]
    angle = np.arctan2(np.cross(p0, plane) @ axis, plane @ p0)
    if np.linalg.norm(p0) < 1e-6:
        angle = np.zeros(len(plane))
    angle = np.unwrap(angle)
    low, high = np.percentile(angle, [1, 99])
    if abs(low) > abs(high):  # flexion from the extended elbow is the larger excursion
        axis, angle, low, high = -axis, -angle, -high, -low
    flexion_range = float(high - low)
    flexion = np.full(n, np.nan)
    flexion[ok] = angle
    axis_fore = frames.rotate_to_global(frames.quat_conjugate(q_uf[k]), axis)
    excited = bool(flexion_range >= min_range_rad and hinge_fraction >= min_hinge_fraction)
    reason = (
        f"flexion range {np.degrees(flexion_range):.1f} deg (needs {np.degrees(min_range_rad):.0f}), "
        f"{100 * hinge_fraction:.1f} % of the relative rotation{' without pronation' if long_fore is not None else ''} "
        f"along the axis (needs {100 * min_hinge_fraction:.0f} %), {int(ok.sum())} samples"
    )
    if require and not excited:
        raise HingeAxisError(f"{name}: the movement does not excite the elbow flexion axis enough to fit it: {reason}")
    return HingeAxisFit(
        axis / np.linalg.norm(axis),
        axis_fore / np.linalg.norm(axis_fore),
        hinge_fraction,
        flexion_share,
        flexion_range,
        flexion,
        int(ok.sum()),
        excited,
        reason,
    )


def _frame_from_axes(z_sensor: np.ndarray, flexion_sensor: np.ndarray, name: str) -> np.ndarray:
    """``R_S,segment`` (as a quaternion) whose segment z is ``z_sensor`` and whose flexion axis (segment -y) is
    ``flexion_sensor`` made perpendicular to z.
    """
    z = _unit_vector(z_sensor, f"{name} long axis")
    y = -(flexion_sensor - (flexion_sensor @ z) * z)
    norm = float(np.linalg.norm(y))
    if norm < np.sin(np.radians(20.0)):
        raise HingeAxisError(
            f"segment {name!r}: the flexion axis is within 20 deg of the segment's long axis "
            f"({np.degrees(np.arcsin(min(norm, 1.0))):.1f} deg off it); it cannot fix the rotation "
            f"about the segment"
        )
    y = y / norm
    return frames.quat_from_matrix(np.column_stack([np.cross(y, z), y, z]))


def functional_hinge_alignment(
    q_gs_reference: Mapping[str, np.ndarray],
    fit: HingeAxisFit,
    q_segment_sensor_nominal: Mapping[str, np.ndarray] | None = None,
    *,
    shared_heading: bool = True,
) -> SegmentAlignment:
    """Sensor-to-segment alignment from a static pose (the segment long axes, by gravity) and a functional
    flexion-extension movement (the flexion axis, :func:`flexion_axis_in_sensors`).

    Each segment's z (proximal) is the vertical of its sensor in the static pose (arm hanging, elbow extended);
    its y is minus the flexion axis made perpendicular to z; x completes the right-handed frame. So the rotation
    of each sensor about its segment is measured, not assumed from the nominal strap direction or a "thumb
    forward" pose: the upper arm's frame follows the humerus's flexion axis, the forearm's the same axis as seen
    from the forearm in the static pose (its forearm rotation there is the zero of pronation). The trunk T is
    upright and faces the segments' mean heading in the pose.

    Parameters
    ----------
    q_gs_reference : dict
        ``"upperarm"`` and ``"forearm"`` -> the sensor orientations ``R_GS`` in the static pose ((M, 4) or (4,)).
    fit : HingeAxisFit
        The flexion axis in both sensor frames.
    q_segment_sensor_nominal : dict, optional
        Nominal mountings ``R_segment,S``; used only to report how far the nominal segment axis was off
        (``tilt_correction_rad``).
    shared_heading : bool
        False for 6D sensor orientations: each segment's trunk then faces that segment's own heading in the pose
        (see :func:`reference_pose_alignment`).

    Returns
    -------
    SegmentAlignment
        With ``mode="functional"``.
    """
    missing = [s for s in ("upperarm", "forearm") if s not in q_gs_reference]
    if missing:
        raise ValueError(f"functional_hinge_alignment needs the upper-arm and forearm static poses; missing {missing}")
    axes = {"upperarm": fit.axis_upper, "forearm": fit.axis_fore_reference}
    alignment, headings, tilt = {}, [], {}
    mean_gs = {}
    for name in ("upperarm", "forearm"):
        q = as_quaternions(q_gs_reference[name], f"q_gs_reference[{name!r}]")
        mean_gs[name] = mean_orientation(q) if q.ndim == 2 else frames.quat_normalize(q)
        up_sensor = frames.rotate_to_global(frames.quat_conjugate(mean_gs[name]), np.array([0.0, 0.0, 1.0]))
        alignment[name] = frames.quat_canonical(_frame_from_axes(up_sensor, np.asarray(axes[name], float), name))
        r_g_segment = frames.quat_to_matrix(frames.quat_multiply(mean_gs[name], alignment[name]))
        headings.append(yaw_of(r_g_segment))
        if q_segment_sensor_nominal is not None and name in q_segment_sensor_nominal:
            nominal = frames.quat_conjugate(as_quaternions(q_segment_sensor_nominal[name], f"nominal[{name!r}]"))
            nominal_axis = frames.rotate_to_global(frames.quat_multiply(mean_gs[name], nominal), SEGMENT_AXIS)
            tilt[name] = float(np.arccos(np.clip(-nominal_axis[2], -1.0, 1.0)))
        else:
            tilt[name] = float("nan")
    mean_heading = float(np.arctan2(np.mean(np.sin(headings)), np.mean(np.cos(headings))))
    deviation = frames.wrap_angle(np.array(headings) - mean_heading)
    q_gt = frames.quat_from_axis_angle([0.0, 0.0, 1.0], mean_heading)
    if not shared_heading:
        own = {
            name: frames.quat_from_axis_angle([0.0, 0.0, 1.0], h)
            for name, h in zip(("upperarm", "forearm"), headings, strict=True)
        }
        return SegmentAlignment(q_gt, alignment, tilt, float("nan"), "functional", own)
    return SegmentAlignment(q_gt, alignment, tilt, float(np.max(deviation) - np.min(deviation)), "functional")
