"""The elbow as a joint with two axes (flexion, pronation) from two 6D IMUs: each segment's orientation without the
magnetometer, both axes from the sensors' own data, the relative heading from the two-axis constraint, and the two
angles of ``q_rel = rot(j1, flexion) C rot(j2, pronation)``.

Like :mod:`limbkit.pipeline.joints` (the hinge path), nothing here reads the field, so an indoor magnetic
disturbance cannot reach the angles. The steps, each an algorithm of its own package:

1. :func:`~limbkit.pipeline.joints.six_d_orientation` per sensor: ``q_gs`` (sensor -> global NWU), heading
   drifting on its own in each sensor;
2. :func:`limbkit.kinematics.estimate_hinge_axis` on a flexion-extension movement held at one pronation: the
   flexion axis ``j1`` in the upper-arm sensor's frame (and in the forearm's);
3. :func:`limbkit.kinematics.pronation_axis_from_movement` on a pronation-supination movement: the forearm's long
   axis ``j2`` in the forearm sensor's frame. The upper arm moves during that movement, so the axis is fitted twice:
   first from the forearm's own rate, then from the relative rate once a first heading is known;
4. :func:`limbkit.kinematics.two_dof_heading_offset`: the forearm sensor's heading offset that keeps the angle
   between ``j1`` and ``j2`` constant;
5. :func:`limbkit.kinematics.joint_angles` (``"two_dof"``) with the zero ``C`` from a static pose of known flexion
   ``f0`` and pronation ``p0``: ``C = rot(j1, -f0) q_rel0 rot(j2, -p0)``.

Signs. Flexion is positive about ``j1``, whose sign is fixed by ``axis_sign_reference`` (a direction in the
upper-arm sensor's frame along which the flexion axis points, e.g. the sensor axis roughly lateral for a right
arm, whose flexion is a right-handed rotation about the lateral axis); without it the sign is a convention of
:func:`~limbkit.kinematics.estimate_hinge_axis` and flexion may come out negated. Pronation is positive about
``j2`` pointing proximally (from the wrist to the elbow): for a right arm that is pronation (ISB). Which end of the
long axis is proximal is told by ``pronation_sign_reference`` or, without it, by gravity in the zero pose: the
upper arm's long axis, the forearm's turned back by ``f0`` about the flexion axis, must point up towards the
shoulder (the shoulder above the elbow in the zero pose).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import uniform_filter1d

from limbkit import frames
from limbkit.kinematics import (
    SOFT_TISSUE_LOWPASS_HZ,
    JointAxisEstimate,
    PronationAxisFit,
    RelativeHeading,
    estimate_hinge_axis,
    heading_rotation,
    joint_angles,
    lowpass_rates,
    mean_orientation,
    pronation_axis_from_movement,
    relative_angular_velocity,
    two_dof_heading_offset,
)
from limbkit.orientation import as_vector_series
from limbkit.pipeline.joints import six_d_orientation

MIN_UPPER_ARM_VERTICAL = float(np.sin(np.radians(5.0)))
"""Smallest vertical component of the upper arm's long axis in the zero pose for gravity to tell which end of the
forearm's axis is proximal (the upper arm within 5 deg of horizontal cannot)."""


AXIS_LOWPASS_HZ: float | None = SOFT_TISSUE_LOWPASS_HZ
"""Default cut-off (Hz) of the zero-phase low-pass on the rates that enter the axis fits (the orientations take the
raw rates). Measured on the arm twin (seeds 0-9, 1 % lost; median / max): rigid mounts flexion RMS 0.37 / 0.72 deg
unfiltered, 0.36 / 0.74 at 4 Hz, flexion axis 0.34 / 1.51 and 0.35 / 1.71 deg; 1 deg soft tissue flexion RMS
16.3 / 120 unfiltered, 2.2 / 9.3 at 4 Hz, flexion axis 31 / 154 and 4.6 / 34 deg (held-out seeds 10-19: 9.5 / 94
and 3.0 / 87 deg flexion RMS)."""

REFINEMENT_ROUNDS = 3
"""Rounds of heading, then flexion and pronation axes from the relative rate (measured on the twin: the flexion
axis error stopped falling after the second or third)."""

HEADING_WINDOW_S = 2.0
"""Window (s) of the two-axis heading fit and of the spread that decides whether a stretch informs it."""

MIN_AXIS_SPREAD_RAD = float(np.radians(10.0))
"""Smallest RMS spread (rad) of the flexion axis or the long axis in the global frame over a heading window for its
samples to enter the two-axis heading fit. Below it (a static pose; pronation at a held flexion, where both axes
stay put while the forearm turns about its own axis) one window allows two headings almost equally well; the fit
then widens that window's variance to hold both, yet letting such windows in still cost accuracy, so those
samples are left out and the offset is carried across them from the neighbouring movement (measured on the arm
twin, seeds 0-9, rigid: without this gate 0.80 / 2.9 deg flexion RMS median / max, with it 0.37 / 0.72)."""


def _informative_rows(q_u, q_f, flexion_axis_upper, pronation_axis_fore, fs_hz: float, *, window_s: float):
    """Rows whose window sees the flexion axis or the long axis swing by at least :data:`MIN_AXIS_SPREAD_RAD`."""
    size = max(int(round(window_s * fs_hz)) | 1, 3)
    spreads = []
    for q, axis in ((q_u, flexion_axis_upper), (q_f, pronation_axis_fore)):
        finite = np.isfinite(q).all(axis=1)
        v = np.zeros((len(q), 3))
        v[finite] = frames.rotate_to_global(q[finite], axis)
        weight = uniform_filter1d(finite.astype(float), size, mode="nearest")
        with np.errstate(divide="ignore", invalid="ignore"):
            mean = uniform_filter1d(v, size, axis=0, mode="nearest") / weight[:, None]
            power = uniform_filter1d(np.sum(v * v, axis=1), size, mode="nearest") / weight
        spreads.append(np.sqrt(np.maximum(power - np.sum(mean * mean, axis=1), 0.0)))
    spread = np.nan_to_num(np.maximum(*spreads), nan=0.0)
    return spread >= np.sin(MIN_AXIS_SPREAD_RAD)


@dataclass(frozen=True)
class ElbowZeroPose:
    """A stretch of samples where both elbow angles are known: the zero of the angles.

    Attributes
    ----------
    start, stop : int
        Sample indices ``[start, stop)`` of a static pose.
    flexion_rad, pronation_rad : float
        Elbow flexion and pronation in that pose (rad), e.g. goniometer readings; need not be 0.
    """

    start: int
    stop: int
    flexion_rad: float = 0.0
    pronation_rad: float = 0.0


@dataclass(frozen=True)
class ElbowResult:
    """Elbow flexion and pronation from two 6D IMUs and what they were computed from.

    Attributes
    ----------
    flexion_rad, pronation_rad : numpy.ndarray
        (N,) elbow flexion (positive about ``flexion_axis_upper``) and pronation (positive about
        ``pronation_axis_fore``, which points proximally), rad; NaN where a sample was lost.
    residual_rad : numpy.ndarray
        (N,) angle (rad) of the relative rotation the two-axis model leaves unexplained (soft tissue, axis error).
    flexion_axis_upper, flexion_axis_fore : numpy.ndarray
        (3,) unit flexion axis in the upper-arm sensor's frame and in the forearm sensor's frame (the latter at the
        pronation held during the flexion movement).
    pronation_axis_fore : numpy.ndarray
        (3,) unit pronation (long) axis in the forearm sensor's frame, pointing proximally.
    zero : numpy.ndarray
        (4,) ``C``: the relative orientation (forearm sensor axes in upper-arm sensor axes) at zero flexion and
        pronation, scalar-first.
    flexion_estimate : JointAxisEstimate
        The flexion-axis fit on the flexion window.
    pronation_estimate : PronationAxisFit
        The pronation-axis fit (relative rate, second pass) on the pronation window.
    heading : RelativeHeading
        The forearm sensor's heading offset (about global up), its uncertainty and the axes' angle used.
    q_gs_upper, q_gs_fore : numpy.ndarray
        (N, 4) each sensor's orientation (sensor -> global NWU); the forearm's with the heading offset applied.
    pronation_sign_source : str
        ``"reference"`` or ``"gravity"``: what decided which end of the long axis is proximal.
    lost_samples : int
        Samples where either sensor's gyroscope or accelerometer row was not finite.
    estimator : str
        The orientation estimator (a key of :data:`limbkit.orientation.ESTIMATORS`).
    """

    flexion_rad: np.ndarray
    pronation_rad: np.ndarray
    residual_rad: np.ndarray
    flexion_axis_upper: np.ndarray
    flexion_axis_fore: np.ndarray
    pronation_axis_fore: np.ndarray
    zero: np.ndarray
    flexion_estimate: JointAxisEstimate
    pronation_estimate: PronationAxisFit
    heading: RelativeHeading
    q_gs_upper: np.ndarray
    q_gs_fore: np.ndarray
    pronation_sign_source: str
    lost_samples: int
    estimator: str


def _window(window, n: int, name: str) -> slice:
    try:
        start, stop = (int(v) for v in window)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a (start, stop) pair of sample indices, got {window!r}") from error
    if not 0 <= start < stop <= n:
        raise ValueError(f"{name} [{start}, {stop}) is outside the {n} samples")
    return slice(start, stop)


def _pronation_fit(gyr_f, gyr_u, rows: slice, fs_hz, flexion_axis_fore, q_u=None, q_f=None) -> PronationAxisFit:
    index = np.arange(rows.start, rows.stop)
    q_kw = {}
    if q_u is not None:
        # the relative rate needs both orientations: rows where either is lost are left out here, as the fit would
        index = index[np.isfinite(q_u[index]).all(axis=1) & np.isfinite(q_f[index]).all(axis=1)]
        q_kw = {"q_gs_fore": q_f[index], "q_gs_upper": q_u[index]}
    return pronation_axis_from_movement(
        gyr_f[index],
        gyr_u[index],
        fs_hz=fs_hz,
        flexion_axis_fore=flexion_axis_fore,
        name="pronation_window",
        **q_kw,
    )


def _flexion_axis_from_relative_rate(
    gyr_u, gyr_f, q_u, q_f, rows: slice, seel_axis: np.ndarray, sign_reference: np.ndarray | None = None
) -> np.ndarray:
    """The principal direction of the relative angular velocity in the upper-arm sensor's frame over ``rows``, signed
    towards ``sign_reference`` when given, else as ``seel_axis``; ``seel_axis`` when too few rows are finite.

    The user's reference decides the sign directly: on soft tissue the gyro fit of the axis in the upper-arm frame
    can be tens of degrees off, enough for its sign to disagree with the refined axis.
    """
    index = np.arange(rows.start, rows.stop)
    finite = np.isfinite(q_u[index]).all(axis=1) & np.isfinite(q_f[index]).all(axis=1)
    finite &= np.isfinite(gyr_u[index]).all(axis=1) & np.isfinite(gyr_f[index]).all(axis=1)
    index = index[finite]
    if len(index) < 10 or not np.all(np.isfinite(seel_axis)):
        return seel_axis
    w_upper, _ = relative_angular_velocity(gyr_u[index], gyr_f[index], q_u[index], q_f[index])
    _, vectors = np.linalg.eigh(w_upper.T @ w_upper)
    axis = vectors[:, -1]
    towards = seel_axis if sign_reference is None else sign_reference
    return axis if float(axis @ towards) >= 0.0 else -axis


def _static_relative(q_u: np.ndarray, q_f: np.ndarray, rows: slice) -> np.ndarray:
    q_rel = frames.quat_multiply(frames.quat_conjugate(q_u[rows]), q_f[rows])
    q_rel = q_rel[np.isfinite(q_rel).all(axis=1)]
    if len(q_rel) == 0:
        raise ValueError(f"zero_pose [{rows.start}, {rows.stop}) holds no sample of both sensors")
    return mean_orientation(q_rel)


def _proximal_by_gravity(
    q_u: np.ndarray, q_rel0: np.ndarray, flexion_axis_upper: np.ndarray, pronation_axis: np.ndarray, rows, flexion0
) -> float:
    """+1 when ``pronation_axis`` points proximally by gravity in the zero pose, -1 when distally.

    In the upper-arm sensor's frame the forearm's long axis is ``q_rel0 j2``; turned back by the pose's flexion
    about the flexion axis it is the upper arm's long axis, whose proximal end (the shoulder) is up.
    """
    q_static = q_u[rows]
    q_static = q_static[np.isfinite(q_static).all(axis=1)]
    up_upper = frames.rotate_to_sensor(mean_orientation(q_static), frames.UP)
    forearm_long = frames.rotate_to_global(q_rel0, pronation_axis)
    upper_long = frames.rotate_to_global(frames.quat_from_axis_angle(flexion_axis_upper, -flexion0), forearm_long)
    vertical = float(upper_long @ up_upper)
    if abs(vertical) < MIN_UPPER_ARM_VERTICAL:
        warnings.warn(
            "elbow_from_imus: the upper arm is within 5 deg of horizontal in the zero pose, so gravity cannot tell "
            "which end of the forearm's long axis is proximal: the sign of pronation is a guess (give "
            "pronation_sign_reference)",
            UserWarning,
            stacklevel=3,
        )
    return 1.0 if vertical >= 0.0 else -1.0


def elbow_from_imus(
    gyr_upper,
    acc_upper,
    gyr_fore,
    acc_fore,
    *,
    fs_hz: float,
    zero_pose: ElbowZeroPose,
    flexion_window,
    pronation_window,
    axis_sign_reference=None,
    pronation_sign_reference=None,
    estimator: str = "vqf_6d",
    heading_mode: str = "smoother",
    lowpass_hz: float | None = AXIS_LOWPASS_HZ,
) -> ElbowResult:
    """Elbow flexion and pronation (rad) from a 6D IMU on the upper arm and one on the forearm (no magnetometer).

    Parameters
    ----------
    gyr_upper, acc_upper, gyr_fore, acc_fore : array_like
        (N, 3) calibrated gyroscope (rad/s) and accelerometer (m/s^2, +9.81 up at rest) of the upper-arm and the
        forearm sensor, each in its own sensor frame, on one time base; NaN rows are lost samples.
    fs_hz : float
        Sample rate (Hz).
    zero_pose : ElbowZeroPose
        A static stretch whose flexion and pronation are known (neither need be 0): the zero of both angles.
    flexion_window : tuple of int
        ``(start, stop)`` samples of a flexion-extension movement with the forearm not pronating (the upper arm may
        move): the flexion axis is fitted there.
    pronation_window : tuple of int
        ``(start, stop)`` samples of a pronation-supination movement at a fixed flexion: the long axis is fitted
        there.
    axis_sign_reference : (3,) array_like, optional
        A direction in the upper-arm sensor's frame that the positive flexion axis points towards (the axis about
        which flexion is a right-handed rotation); without it the sign of flexion is a convention only.
    pronation_sign_reference : (3,) array_like, optional
        A direction in the forearm sensor's frame pointing roughly proximally along the forearm (wrist to elbow);
        without it gravity in the zero pose decides (the shoulder above the elbow).
    estimator : str
        Orientation estimator per segment (a 6D key of :data:`limbkit.orientation.ESTIMATORS`).
    heading_mode : str
        ``"smoother"`` (offline) or ``"filter"`` (causal) for the heading offset.
    lowpass_hz : float or None
        Cut-off (Hz) of the zero-phase low-pass of the gyroscopes before the axis fits (:data:`AXIS_LOWPASS_HZ`,
        chosen by measurement; None: unfiltered). The orientations always take the raw rates.

    Returns
    -------
    ElbowResult
        Flexion and pronation (rad, NaN for lost samples, counted in ``lost_samples``), the model residual, the
        axes (sensor frames), the zero and the heading.

    Raises
    ------
    ValueError
        On series that are not (N, 3) of one length, windows outside the samples, a zero pose without a sample
        of both sensors, a zero or non-finite sign reference, or a non-positive ``lowpass_hz``.
    """
    gyr_u = as_vector_series(gyr_upper, "gyr_upper")
    acc_u = as_vector_series(acc_upper, "acc_upper")
    gyr_f = as_vector_series(gyr_fore, "gyr_fore")
    acc_f = as_vector_series(acc_fore, "acc_fore")
    n = len(gyr_u)
    if not all(len(a) == n for a in (acc_u, gyr_f, acc_f)):
        raise ValueError("gyr_upper, acc_upper, gyr_fore and acc_fore must have the same number of samples")
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise ValueError(f"fs_hz must be a positive sample rate in Hz, got {fs_hz!r}")
    zero_rows = _window((zero_pose.start, zero_pose.stop), n, "zero_pose")
    flexion_rows = _window(flexion_window, n, "flexion_window")
    pronation_rows = _window(pronation_window, n, "pronation_window")
    reference_upper = (
        None if axis_sign_reference is None else frames.unit_vector(axis_sign_reference, "axis_sign_reference")
    )
    reference_fore = (
        None
        if pronation_sign_reference is None
        else frames.unit_vector(pronation_sign_reference, "pronation_sign_reference")
    )

    if lowpass_hz is not None and not (np.isfinite(lowpass_hz) and lowpass_hz > 0):
        raise ValueError(f"lowpass_hz must be a positive cut-off in Hz (or None), got {lowpass_hz!r}")

    q_u = six_d_orientation(gyr_u, acc_u, fs_hz=fs_hz, estimator=estimator)
    q_f = six_d_orientation(gyr_f, acc_f, fs_hz=fs_hz, estimator=estimator)
    lost = ~(np.isfinite(q_u).all(axis=1) & np.isfinite(q_f).all(axis=1))
    # the orientations take the raw rates; the axis fits take them low-passed, as the sensors' wobble on soft
    # tissue, not shared by the two, is faster than the movements that carry the axes
    rates_u, rates_f = gyr_u, gyr_f
    if lowpass_hz is not None:
        rates_u, rates_f = lowpass_rates(gyr_u, fs_hz, lowpass_hz), lowpass_rates(gyr_f, fs_hz, lowpass_hz)

    flexion_estimate = estimate_hinge_axis(
        rates_u[flexion_rows],
        rates_f[flexion_rows],
        acc_u[flexion_rows],
        acc_f[flexion_rows],
        fs_hz=fs_hz,
        sign_reference=reference_upper,
    )
    j1, j1_fore = flexion_estimate.axis_1, flexion_estimate.axis_2

    def heading_for(axis_upper: np.ndarray, axis_fore: np.ndarray) -> tuple[RelativeHeading, np.ndarray]:
        informative = _informative_rows(q_u, q_f, axis_upper, axis_fore, fs_hz, window_s=HEADING_WINDOW_S)
        gated_u, gated_f = q_u.copy(), q_f.copy()
        gated_u[~informative] = np.nan
        gated_f[~informative] = np.nan
        result = two_dof_heading_offset(
            gated_u, gated_f, axis_upper, axis_fore, fs_hz=fs_hz, mode=heading_mode, window_s=HEADING_WINDOW_S
        )
        # the offset is carried (held or smoothed) across the rows left out of the fit: apply it to every sample
        corrected = frames.quat_multiply(heading_rotation(result.delta_rad), q_f)
        corrected[lost] = np.nan
        return result, corrected

    # The upper arm turns during the pronation movement: its rate biases a fit on the forearm's own rate, so that
    # fit only seeds a first heading, and the axis is refitted on the relative rate that heading makes available.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        first = _pronation_fit(rates_f, rates_u, pronation_rows, fs_hz, j1_fore)
    j2 = first.axis
    # Seel's fit sees the flexion axis in the upper-arm frame only through the upper arm's own (small) rotation; with
    # the relative orientation known, the relative rate in that frame points along the axis itself. Heading and
    # axes are refined in turn, a few rounds.
    for _ in range(REFINEMENT_ROUNDS):
        _, first_corrected = heading_for(j1, j2)
        j1 = _flexion_axis_from_relative_rate(rates_u, rates_f, q_u, first_corrected, flexion_rows, j1, reference_upper)
        pronation_estimate = _pronation_fit(rates_f, rates_u, pronation_rows, fs_hz, j1_fore, q_u, first_corrected)
        j2 = pronation_estimate.axis
    if reference_fore is not None:
        sign, sign_source = (1.0 if float(j2 @ reference_fore) >= 0.0 else -1.0), "reference"
    else:
        q_rel0 = _static_relative(q_u, first_corrected, zero_rows)
        sign = _proximal_by_gravity(q_u, q_rel0, j1, j2, zero_rows, zero_pose.flexion_rad)
        sign_source = "gravity"
    j2 = sign * j2

    heading, q_fc = heading_for(j1, j2)
    q_rel0 = _static_relative(q_u, q_fc, zero_rows)
    zero = frames.quat_multiply(
        frames.quat_multiply(frames.quat_from_axis_angle(j1, -zero_pose.flexion_rad), q_rel0),
        frames.quat_from_axis_angle(j2, -zero_pose.pronation_rad),
    )
    angles = joint_angles("two_dof", q_u, q_fc, axes=[j1, j2], zero=zero, names=("flexion", "pronation"))
    return ElbowResult(
        flexion_rad=angles.angles_rad[:, 0],
        pronation_rad=angles.angles_rad[:, 1],
        residual_rad=np.asarray(angles.residual_rad),
        flexion_axis_upper=j1,
        flexion_axis_fore=j1_fore,
        pronation_axis_fore=j2,
        zero=frames.quat_canonical(zero),
        flexion_estimate=flexion_estimate,
        pronation_estimate=pronation_estimate,
        heading=heading,
        q_gs_upper=q_u,
        q_gs_fore=q_fc,
        pronation_sign_source=sign_source,
        lost_samples=int(np.count_nonzero(lost)),
        estimator=estimator,
    )
