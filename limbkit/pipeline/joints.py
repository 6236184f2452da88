"""A hinge joint's angle from two 6D IMUs: each segment's orientation without the magnetometer, the hinge axis
from the sensors' own data, the relative heading from the hinge constraint, and the angle about the axis.

This is the path for joints whose magnetometer cannot be trusted (indoors, near steel) or whose sensors have none:
nothing here reads the field. Each step is an algorithm of its own package; this module only chains them:

1. :data:`limbkit.orientation.ESTIMATORS` (default ``vqf_6d``): the orientation ``q_gs`` of each sensor in the
   global frame (North-West-Up); inclination is observed, heading drifts on its own in each sensor;
2. :func:`limbkit.kinematics.estimate_hinge_axis`: the hinge axis in each sensor's frame from gyroscope and
   accelerometer (skipped when the axes are given);
3. :func:`limbkit.kinematics.hinge_heading_offset`: the heading offset of the distal sensor that makes both see
   the same axis in the global frame;
4. :func:`limbkit.kinematics.hinge_angle`: the twist of the relative orientation about the axis, zero at a
   reference pose whose angle is known (it need not be straight).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.kinematics import (
    HingeAngle,
    JointAxisEstimate,
    RelativeHeading,
    estimate_hinge_axis,
    hinge_angle,
    hinge_heading_offset,
    mean_orientation,
)
from limbkit.orientation import ESTIMATORS, NEEDS_MAGNETOMETER, InputQualityWarning, as_vector_series


@dataclass(frozen=True)
class ZeroPose:
    """A stretch of samples where the hinge angle is known: the zero of the angle.

    Attributes
    ----------
    start, stop : int
        Sample indices ``[start, stop)`` of a static pose.
    angle_rad : float
        The hinge angle in that pose (rad), e.g. a goniometer reading; 0 for a straight pose.
    """

    start: int
    stop: int
    angle_rad: float = 0.0


@dataclass(frozen=True)
class HingeJointResult:
    """The hinge angle of a two-segment chain and what it was computed from.

    Attributes
    ----------
    angle_rad : numpy.ndarray
        (N,) hinge angle (rad), positive about ``axis_proximal``; NaN where a sample was lost.
    off_axis_rad : numpy.ndarray
        (N,) how far the relative orientation leaves a pure rotation about the axis (rad).
    axis_proximal, axis_distal : numpy.ndarray
        (3,) unit hinge axis in the proximal and distal sensor frames (same physical direction).
    axis_estimate : JointAxisEstimate or None
        The estimate of the axes, None when they were given.
    heading : RelativeHeading
        The distal sensor's heading offset (about global up) and its uncertainty.
    q_gs_proximal, q_gs_distal : numpy.ndarray
        (N, 4) each sensor's orientation (sensor -> global NWU); the distal one with the heading offset applied.
    lost_samples : int
        Samples where either sensor's gyroscope or accelerometer row was not finite.
    estimator : str
        The orientation estimator (a key of :data:`limbkit.orientation.ESTIMATORS`).
    """

    angle_rad: np.ndarray
    off_axis_rad: np.ndarray
    axis_proximal: np.ndarray
    axis_distal: np.ndarray
    axis_estimate: JointAxisEstimate | None
    heading: RelativeHeading
    q_gs_proximal: np.ndarray
    q_gs_distal: np.ndarray
    lost_samples: int
    estimator: str


def six_d_orientation(gyr_rad_s, acc_mps2, *, fs_hz: float, estimator: str = "vqf_6d") -> np.ndarray:
    """A sensor's orientation without its magnetometer, NaN where its input row was lost.

    Parameters
    ----------
    gyr_rad_s, acc_mps2 : array_like
        (N, 3) calibrated gyroscope (rad/s) and accelerometer (m/s^2) in the sensor frame; NaN rows are lost
        samples (the estimator bridges them, the output marks them NaN).
    fs_hz : float
        Sample rate (Hz).
    estimator : str
        A key of :data:`limbkit.orientation.ESTIMATORS` that runs without a magnetometer.

    Returns
    -------
    numpy.ndarray
        (N, 4) ``q_gs`` (sensor -> global NWU, scalar first); its heading is relative to the first sample's.
    """
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {sorted(ESTIMATORS)}, got {estimator!r}")
    if estimator in NEEDS_MAGNETOMETER:
        raise ValueError(f"estimator {estimator!r} needs a magnetometer; this path runs without one")
    gyr = as_vector_series(gyr_rad_s, "gyr_rad_s")
    acc = as_vector_series(acc_mps2, "acc_mps2")
    if gyr.shape != acc.shape:
        raise ValueError(f"gyr_rad_s {gyr.shape} and acc_mps2 {acc.shape} must have the same shape")
    lost = ~(np.isfinite(gyr).all(axis=1) & np.isfinite(acc).all(axis=1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputQualityWarning)  # lost rows are counted and marked by the caller
        estimate = ESTIMATORS[estimator]
        q = np.array(estimate(gyr, acc, None, fs_hz=fs_hz), dtype=np.float64)
    q[lost] = np.nan
    return q


def hinge_joint_from_imus(
    gyr_proximal_rad_s,
    acc_proximal_mps2,
    gyr_distal_rad_s,
    acc_distal_mps2,
    *,
    fs_hz: float,
    zero_pose: ZeroPose,
    axes=None,
    axis_sign_reference=None,
    estimator: str = "vqf_6d",
    heading_mode: str = "smoother",
    axis_lowpass_hz: float | None = None,
) -> HingeJointResult:
    """The angle of a hinge joint from a 6D IMU on each segment (no magnetometer).

    Parameters
    ----------
    gyr_proximal_rad_s, acc_proximal_mps2, gyr_distal_rad_s, acc_distal_mps2 : array_like
        (N, 3) calibrated gyroscope (rad/s) and accelerometer (m/s^2) of the proximal and the distal sensor, each in
        its own sensor frame, on one time base; NaN rows are lost samples.
    fs_hz : float
        Sample rate (Hz).
    zero_pose : ZeroPose
        A static stretch whose hinge angle is known (it need not be straight): it fixes the angle's zero.
    axes : tuple of two (3,) array_like, optional
        The hinge axis in the proximal and the distal sensor frames, if known; estimated from the data otherwise.
    axis_sign_reference : (3,) array_like, optional
        A direction in the proximal sensor frame the positive hinge axis points towards (e.g. the sensor axis
        roughly along the joint's flexion axis): it fixes the sign of an estimated axis, hence of the angle.
    estimator : str
        Orientation estimator per segment (a 6D key of :data:`limbkit.orientation.ESTIMATORS`).
    heading_mode : str
        ``"smoother"`` (offline, forward and backward) or ``"filter"`` (causal) for the heading offset.
    axis_lowpass_hz : float or None
        Low-pass cut-off (Hz) of the gyroscopes going into the axis estimate only (orientations use the raw
        rates): :data:`limbkit.kinematics.SOFT_TISSUE_LOWPASS_HZ` (4 Hz) for sensors strapped to skin, whose wobble
        breaks the rigid-hinge constraint; None (default) for rigid mounts.

    Returns
    -------
    HingeJointResult
    """
    gyr_1 = as_vector_series(gyr_proximal_rad_s, "gyr_proximal_rad_s")
    acc_1 = as_vector_series(acc_proximal_mps2, "acc_proximal_mps2")
    gyr_2 = as_vector_series(gyr_distal_rad_s, "gyr_distal_rad_s")
    acc_2 = as_vector_series(acc_distal_mps2, "acc_distal_mps2")
    n = len(gyr_1)
    if not all(len(a) == n for a in (acc_1, gyr_2, acc_2)):
        raise ValueError("the four input series must have the same number of samples")
    if not 0 <= zero_pose.start < zero_pose.stop <= n:
        raise ValueError(f"zero_pose [{zero_pose.start}, {zero_pose.stop}) is outside the {n} samples")
    q_1 = six_d_orientation(gyr_1, acc_1, fs_hz=fs_hz, estimator=estimator)
    q_2 = six_d_orientation(gyr_2, acc_2, fs_hz=fs_hz, estimator=estimator)
    lost = ~(np.isfinite(q_1).all(axis=1) & np.isfinite(q_2).all(axis=1))

    estimate = None
    if axes is None:
        estimate = estimate_hinge_axis(
            gyr_1, gyr_2, acc_1, acc_2, fs_hz=fs_hz, sign_reference=axis_sign_reference, lowpass_hz=axis_lowpass_hz
        )
        axis_1, axis_2 = estimate.axis_1, estimate.axis_2
    else:
        axis_1 = frames.unit_vector(axes[0], "axes[0]")
        axis_2 = frames.unit_vector(axes[1], "axes[1]")
        if axis_sign_reference is not None and float(np.dot(axis_1, axis_sign_reference)) < 0.0:
            axis_1, axis_2 = -axis_1, -axis_2

    heading = hinge_heading_offset(q_1, q_2, axis_1, axis_2, fs_hz=fs_hz, gyr_1=gyr_1, gyr_2=gyr_2, mode=heading_mode)
    axis_2 = axis_2 * heading.axis_2_sign
    q_2c = heading.q_gs2_corrected

    q_rel = frames.quat_multiply(frames.quat_conjugate(q_1), q_2c)
    window = q_rel[zero_pose.start : zero_pose.stop]
    window = window[np.isfinite(window).all(axis=1)]
    if len(window) == 0:
        raise ValueError(f"zero_pose [{zero_pose.start}, {zero_pose.stop}) holds no sample of both sensors")
    q_zero = mean_orientation(window)
    hinge: HingeAngle = hinge_angle(q_1, q_2c, axis_1, zero=q_zero)
    angle = hinge.angle_rad + zero_pose.angle_rad
    return HingeJointResult(
        angle_rad=angle,
        off_axis_rad=hinge.off_axis_rad,
        axis_proximal=axis_1,
        axis_distal=axis_2,
        axis_estimate=estimate,
        heading=heading,
        q_gs_proximal=q_1,
        q_gs_distal=q_2c,
        lost_samples=int(lost.sum()),
        estimator=estimator,
    )
