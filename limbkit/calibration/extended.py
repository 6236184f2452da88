"""Calibrations beyond the paper: cross-axis misalignment, gyro scale from a known angle, magnetometer ellipsoid.

* :func:`ferraris_accel` and :func:`ferraris_gyro`: full 3 x 3 models from the six faces and three turns
  (Ferraris, Grimaldi and Parvis 1995; the method imucal implements).
* :func:`fit_accel_static_poses`: least squares over many static poses in unknown attitudes, where only
  ``|acc| = g`` is known (as in Tedaldi, Pretto and Menegatti 2014).
* :func:`known_angle_gyro_scale`: per-axis gyro scale from a turn through a known angle (a 360 deg hand turn)
  when no turntable exists.
* :func:`fit_ellipsoid` / :func:`magnetometer_ellipsoid`: hard and soft iron from an algebraic ellipsoid fit
  (Li and Griffiths 2004) and the transform that maps the ellipsoid onto the unit sphere;
  :func:`magnetometer_axis_aligned` is the diagonal model fitted the same way, for comparison.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from limbkit.calibration._common import AXES, CalibrationError, as_vector3, as_vectors, check_fs, nan_rows
from limbkit.calibration.model import SensorCalibration, diagonal_sensor
from limbkit.calibration.paper import face_norm_residuals
from limbkit.calibration.segments import POSES, TURNS, Segment
from limbkit.frames import GRAVITY_MPS2

# -- accelerometer -----------------------------------------------------------------------------------------------


def ferraris_accel(poses: Mapping, *, g_mps2: float = GRAVITY_MPS2, input_units: str = "count") -> SensorCalibration:
    """Accelerometer scale, offset and cross-axis misalignment from the six faces (Ferraris et al. 1995).

    Model: ``raw = S @ a + b`` with a full sensing matrix S (scale and misalignment) and bias b. On face
    ``i_up`` the true specific force is ``+g e_i``, on ``i_down`` ``-g e_i``, so with the face means as columns
    ``U+ = g S + b 1^T`` and ``U- = -g S + b 1^T``: ``S = (U+ - U-) / (2 g)``, and ``b_i`` is the i-th component
    of the mean of the two faces of axis i. Those on-axis components are used because a small tilt of a face
    changes the on-axis reading only to second order (``g cos(tilt)``) but the cross-axis ones to first order.
    The calibrated frame is the frame of the housing's faces.

    Returns
    -------
    SensorCalibration
        ``model="misalignment"``, ``matrix = inv(S)``, residuals as :func:`~limbkit.calibration.six_position_accel`.
    """
    means = _pose_vectors(poses, "mean_acc")
    up = np.column_stack([means[f"{axis}_up"] for axis in AXES])
    down = np.column_stack([means[f"{axis}_down"] for axis in AXES])
    sensing = (up - down) / (2.0 * g_mps2)
    bias = np.diag((up + down) / 2.0).copy()
    _check_invertible(sensing, "accelerometer six-face sensing matrix")
    sensor = SensorCalibration(
        kind="acc",
        model="misalignment",
        method="six faces, Ferraris 3 x 3 model",
        matrix=np.linalg.inv(sensing),
        bias=bias,
        input_units=input_units,
        output_units="m/s^2",
    )
    return replace(sensor, residuals=face_norm_residuals(sensor, poses, g_mps2))


def _pose_vectors(poses: Mapping, attribute: str) -> dict[str, np.ndarray]:
    missing = [pose for pose in POSES if pose not in poses]
    if missing:
        raise CalibrationError(f"six-face calibration needs all six poses; missing: {', '.join(missing)}")
    return {
        pose: as_vector3(
            getattr(poses[pose], attribute) if isinstance(poses[pose], Segment) else poses[pose], f"pose {pose}"
        )
        for pose in POSES
    }


def _check_invertible(matrix: np.ndarray, what: str) -> None:
    if not np.all(np.isfinite(matrix)) or np.linalg.cond(matrix) > 1e8:
        raise CalibrationError(
            f"{what} is singular (condition number {np.linalg.cond(matrix):.3g}); the poses or "
            f"turns do not span all three axes"
        )


def fit_accel_static_poses(
    pose_means,
    *,
    g_mps2: float = GRAVITY_MPS2,
    model: str = "misalignment",
    input_units: str = "count",
) -> SensorCalibration:
    """Accelerometer calibration by least squares over static poses in unknown attitudes: ``|T (x - b)| = g``.

    Parameters
    ----------
    pose_means : array_like, shape (K, 3)
        Mean reading of each static pose (input units), in as many different attitudes as possible.
    g_mps2 : float
        The true specific force of every pose.
    model : {"misalignment", "diagonal"}
        ``misalignment``: T lower triangular (3 scales and 3 cross-axis terms; the calibrated x axis is the
        sensing direction of raw x and the calibrated y axis lies in the plane of raw x and y, which fixes the
        rotation the norm cannot see); 9 unknowns with the bias, so K >= 9. ``diagonal``: 6 unknowns, K >= 6.

    Returns
    -------
    SensorCalibration
        Residuals: RMS and largest ``||a| - g|`` over the poses (m/s^2).

    Raises
    ------
    CalibrationError
        With too few poses, or poses that do not constrain every parameter (e.g. all in one plane).
    """
    means = as_vectors(pose_means, "pose_means")
    if len(nan_rows(means)):
        raise CalibrationError(f"pose_means: pose {int(nan_rows(means)[0])} is not finite")
    if model not in ("misalignment", "diagonal"):
        raise CalibrationError(f"model must be 'misalignment' or 'diagonal', got {model!r}")
    n_params = 9 if model == "misalignment" else 6
    if len(means) < n_params:
        raise CalibrationError(
            f"a {model} accelerometer fit has {n_params} unknowns and needs at least "
            f"{n_params} static poses in different attitudes; got {len(means)}"
        )
    low, high = means.min(axis=0), means.max(axis=0)
    span = np.where(high - low > 0, high - low, 1.0)
    bias0 = (high + low) / 2.0
    scale0 = 2.0 * g_mps2 / span
    rows, cols = np.tril_indices(3)

    def unpack(params):
        bias = params[:3]
        matrix = np.zeros((3, 3))
        if model == "diagonal":
            matrix[np.diag_indices(3)] = params[3:]
        else:
            matrix[rows, cols] = params[3:]
        return matrix, bias

    def residual(params):
        matrix, bias = unpack(params)
        return np.linalg.norm((means - bias) @ matrix.T, axis=1) - g_mps2

    start = np.concatenate([bias0, scale0 if model == "diagonal" else np.diag(scale0)[rows, cols]])
    result = least_squares(
        residual, start, x_scale="jac", method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000
    )
    jac = result.jac
    singular = np.linalg.svd(jac, compute_uv=False)
    if singular[-1] <= 1e-8 * singular[0]:
        raise CalibrationError(
            f"the {len(means)} static poses do not constrain all {n_params} accelerometer "
            f"parameters (they need attitudes spread over the sphere, not in one plane)"
        )
    matrix, bias = unpack(result.x)
    if np.linalg.det(matrix) < 0:
        # The norm cannot tell T from -T; keep the sign that leaves each axis's scale positive.
        matrix = -matrix
    errors = residual(result.x)
    return SensorCalibration(
        kind="acc",
        model="misalignment" if model == "misalignment" else "diagonal",
        method=f"least squares |T (x - b)| = g over {len(means)} static poses ({model})",
        matrix=matrix,
        bias=bias,
        input_units=input_units,
        output_units="m/s^2",
        residuals={
            "pose_norm_rms_error_mps2": float(np.sqrt(np.mean(errors**2))),
            "pose_norm_max_error_mps2": float(np.max(np.abs(errors))),
            "n_poses": len(means),
            "g_mps2": g_mps2,
        },
    )


# -- gyroscope ---------------------------------------------------------------------------------------------------


def turn_integrals(turns: Mapping, fs_hz: float, bias) -> dict[str, np.ndarray]:
    """Integrated bias-free gyro output ``sum(gyr - bias) / fs`` over each turn (input units x s).

    ``turns`` maps the labels of :data:`TURNS` to Segments (their mean and length give the integral).
    """
    fs = check_fs(fs_hz)
    bias = as_vector3(bias, "gyro bias")
    missing = [turn for turn in TURNS if turn not in turns]
    if missing:
        raise CalibrationError(
            f"gyro calibration from turns needs a turn about each axis; missing: {', '.join(missing)}"
        )
    out = {}
    for turn in TURNS:
        segment = turns[turn]
        if segment.n_valid != segment.n_samples:
            raise CalibrationError(f"turn {turn} lost samples (NaN); a turn must be integrated over every sample")
        out[turn] = (segment.mean_gyr - bias) * segment.n_samples / fs
    return out


def _turn_signs(integrals: Mapping[str, np.ndarray], turn_sign) -> np.ndarray:
    on_axis = np.array([integrals[turn][i] for i, turn in enumerate(TURNS)])
    if turn_sign is None:
        return np.where(on_axis >= 0, 1.0, -1.0)
    signs = np.broadcast_to(np.asarray(turn_sign, dtype=np.float64), (3,)).copy()
    if not np.all(np.isin(signs, (-1.0, 1.0))):
        raise CalibrationError(f"turn_sign must be +1, -1 or one of them per axis, got {turn_sign!r}")
    for i, turn in enumerate(TURNS):
        if np.sign(on_axis[i]) != signs[i]:
            raise CalibrationError(
                f"turn {turn} integrates to {'+' if on_axis[i] >= 0 else '-'} about {AXES[i]}, but a "
                f"{'positive' if signs[i] > 0 else 'negative'} turn was expected: it went the other way, or the "
                f"axis is wired backwards"
            )
    return signs


def ferraris_gyro(
    turns: Mapping,
    fs_hz: float,
    bias,
    *,
    angle_rad: float = 2.0 * math.pi,
    turn_sign=None,
    input_units: str = "deg/s",
) -> SensorCalibration:
    """Gyro scale and cross-axis misalignment from one turn about each axis through a known angle (Ferraris).

    Model ``raw = S @ w + b``. Over a turn through angle ``theta_i`` about body axis i the integral of the
    true rate is ``theta_i e_i``, so the bias-free integral of the output is ``theta_i S e_i``: column i of S
    is that integral divided by ``theta_i``.

    Parameters
    ----------
    turns : dict
        ``x_rot``, ``y_rot``, ``z_rot`` -> Segment, each starting and ending at rest.
    fs_hz : float
        Sampling frequency.
    bias : (3,)
        Gyro offset (input units), e.g. from eq. 20 on the static faces.
    angle_rad : float
        Magnitude of each turn (default one revolution).
    turn_sign : None, +1, -1 or (3,)
        Direction of each turn about its axis; None takes it from the data (assuming no axis is wired
        backwards, which a hand turn of unknown direction cannot reveal). imucal's convention, a clockwise
        turn seen from the positive axis, is ``turn_sign=-1``.
    input_units : str
        Units of the gyro output.

    Returns
    -------
    SensorCalibration
        ``model="misalignment"``; residuals: each turn's calibrated angle (deg).
    """
    integrals = turn_integrals(turns, fs_hz, bias)
    signs = _turn_signs(integrals, turn_sign)
    sensing = np.column_stack([integrals[turn] / (signs[i] * angle_rad) for i, turn in enumerate(TURNS)])
    _check_invertible(sensing, "gyro turn sensing matrix")
    sensor = SensorCalibration(
        kind="gyr",
        model="misalignment",
        method=f"three turns of {math.degrees(angle_rad):.0f} deg, Ferraris 3 x 3 model",
        matrix=np.linalg.inv(sensing),
        bias=bias,
        input_units=input_units,
        output_units="rad/s",
    )
    return replace(sensor, residuals=turn_angle_residuals(sensor, turns, fs_hz, angle_rad))


def known_angle_gyro_scale(
    turns: Mapping,
    fs_hz: float,
    bias,
    *,
    angle_rad: float = 2.0 * math.pi,
    turn_sign=None,
    input_units: str = "deg/s",
) -> SensorCalibration:
    """Per-axis gyro scale from a turn through a known angle about each axis (no turntable needed).

    The diagonal counterpart of :func:`ferraris_gyro` and the hand-turn stand-in for eq. 25: the scale factor
    of axis i is ``theta_i / integral_i`` (rad per input unit x s), the integral taken on axis i only.
    Parameters as :func:`ferraris_gyro`.
    """
    integrals = turn_integrals(turns, fs_hz, bias)
    signs = _turn_signs(integrals, turn_sign)
    on_axis = np.array([integrals[turn][i] for i, turn in enumerate(TURNS)])
    if np.any(on_axis == 0):
        raise CalibrationError("a turn integrates to zero on its own axis")
    scale = signs * angle_rad / on_axis
    sensor = diagonal_sensor(
        "gyr",
        scale,
        bias,
        input_units=input_units,
        method=f"three turns of {math.degrees(angle_rad):.0f} deg, per-axis scale",
    )
    return replace(sensor, residuals=turn_angle_residuals(sensor, turns, fs_hz, angle_rad))


def turn_angle_residuals(
    sensor: SensorCalibration, turns: Mapping, fs_hz: float, angle_rad: float = 2.0 * math.pi
) -> dict:
    """Each turn's calibrated angle (deg, the norm of the integrated calibrated rate) and the largest error."""
    fs = check_fs(fs_hz)
    angles = {}
    for turn in TURNS:
        if turn not in turns:
            continue
        segment = turns[turn]
        integral = sensor.matrix @ (segment.mean_gyr - sensor.bias) * segment.n_samples / fs
        angles[turn] = math.degrees(float(np.linalg.norm(integral)))
    return {
        "turn_angle_deg": angles,
        "turn_angle_max_error_deg": max(abs(a - math.degrees(angle_rad)) for a in angles.values()) if angles else None,
        "expected_turn_angle_deg": math.degrees(angle_rad),
    }


# -- magnetometer ------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class EllipsoidFit:
    """An ellipsoid ``(x - center)^T Q (x - center) = 1`` fitted to magnetometer samples.

    Attributes
    ----------
    center : numpy.ndarray
        (3,) hard-iron offset (input units).
    shape : numpy.ndarray
        (3, 3) symmetric positive definite Q.
    transform : numpy.ndarray
        (3, 3) symmetric square root of Q: ``transform @ (x - center)`` lies on the unit sphere (the soft-iron
        correction; any rotation of it would do as well, the symmetric one rotates least).
    radii : numpy.ndarray
        (3,) semi-axes (input units), ascending.
    """

    center: np.ndarray
    shape: np.ndarray
    transform: np.ndarray
    radii: np.ndarray


def _prepare_points(samples) -> np.ndarray:
    points = as_vectors(samples, "mag")
    bad = nan_rows(points)
    if len(bad):
        raise CalibrationError(
            f"mag: {len(bad)} NaN sample(s), the first at sample {int(bad[0])}; drop them before fitting"
        )
    return points


def fit_ellipsoid(samples) -> EllipsoidFit:
    """Algebraic least-squares ellipsoid fit with Li and Griffiths' (2004) ellipsoid-specific constraint.

    The quadric ``a x^2 + b y^2 + c z^2 + 2f yz + 2g xz + 2h xy + 2p x + 2q y + 2r z + d = 0`` is fitted to the
    points under the constraint ``4J - I^2 = 1`` (``I = a + b + c``, ``J = ab + bc + ac - f^2 - g^2 - h^2``; k = 4
    in the paper), which guarantees an ellipsoid when the shortest semi-axis is at least half the longest (true
    of any magnetometer's soft iron). The constraint turns the fit into a generalised eigenproblem; the
    solution is its one eigenvector that satisfies the constraint with a positive sign. Points are centred and
    scaled before the fit for conditioning (raw counts are large), and the result mapped back.

    Parameters
    ----------
    samples : array_like, shape (N, 3)
        At least 10 points spread over the ellipsoid (the more orientations the better).
    """
    points = _prepare_points(samples)
    if len(points) < 10:
        raise CalibrationError(f"an ellipsoid fit needs at least 10 samples (10 coefficients), got {len(points)}")
    mean = points.mean(axis=0)
    spread = float(np.sqrt(np.mean(np.sum((points - mean) ** 2, axis=1))))
    if spread == 0:
        raise CalibrationError("mag: all samples are identical; rotate the sensor through many orientations")
    x, y, z = ((points - mean) / spread).T
    design = np.column_stack(
        [x * x, y * y, z * z, 2 * y * z, 2 * x * z, 2 * x * y, 2 * x, 2 * y, 2 * z, np.ones_like(x)]
    )
    scatter = design.T @ design
    s11, s12, s22 = scatter[:6, :6], scatter[:6, 6:], scatter[6:, 6:]
    k = 4.0
    constraint = np.zeros((6, 6))
    constraint[:3, :3] = k / 2.0 - 1.0
    np.fill_diagonal(constraint[:3, :3], -1.0)
    constraint[3:, 3:] = -k * np.eye(3)
    try:
        s22_inv_s21 = np.linalg.solve(s22, s12.T)
    except np.linalg.LinAlgError:
        raise CalibrationError("mag: the samples do not determine an ellipsoid (degenerate scatter)") from None
    reduced = np.linalg.solve(constraint, s11 - s12 @ s22_inv_s21)
    _, eigenvectors = np.linalg.eig(reduced)
    eigenvectors = np.real(eigenvectors)
    # The eigenvalue is ||D v||^2 / (v^T C v) with a positive numerator, and C has one positive direction, so the
    # ellipsoid is the one eigenvector with v^T C v > 0 (its eigenvalue is the fit residual: zero for exact data,
    # where choosing by the eigenvalue's sign would hinge on rounding).
    constraint_values = np.einsum("ij,ik,kj->j", eigenvectors, constraint, eigenvectors)
    best = int(np.argmax(constraint_values))
    if not constraint_values[best] > 0:
        raise CalibrationError("mag: no ellipsoid fits the samples; are they spread over many orientations?")
    v1 = eigenvectors[:, best]
    v2 = -s22_inv_s21 @ v1
    a, b, c, f, g, h = v1
    p, q, r, d = v2
    shape = np.array([[a, h, g], [h, b, f], [g, f, c]])
    linear = np.array([p, q, r])
    if np.trace(shape) < 0:
        shape, linear, d = -shape, -linear, -d
    try:
        center_n = -np.linalg.solve(shape, linear)
    except np.linalg.LinAlgError:
        raise CalibrationError("mag: the fitted quadric has no centre; the samples are degenerate") from None
    level = float(center_n @ shape @ center_n - d)
    shape_n = shape / level
    eig_q, vec_q = np.linalg.eigh(shape_n)
    if not np.all(eig_q > 0):
        raise CalibrationError(
            "mag: the fitted quadric is not an ellipsoid; the samples do not cover enough orientations"
        )
    # Undo the normalisation: x_n = (x - mean) / spread.
    shape_raw = shape_n / spread**2
    center = mean + spread * center_n
    eig_raw, vec_raw = np.linalg.eigh(shape_raw)
    transform = vec_raw @ np.diag(np.sqrt(eig_raw)) @ vec_raw.T
    return EllipsoidFit(center=center, shape=shape_raw, transform=transform, radii=np.sort(1.0 / np.sqrt(eig_raw)))


def field_norm_errors(calibrated) -> dict:
    """How far calibrated field samples are from the unit sphere: RMS, mean and largest ``||m| - 1|``."""
    norms = np.linalg.norm(as_vectors(calibrated, "calibrated mag"), axis=1)
    errors = norms - 1.0
    return {
        "field_norm_rms_error": float(np.sqrt(np.mean(errors**2))),
        "field_norm_mean_error": float(np.mean(errors)),
        "field_norm_max_error": float(np.max(np.abs(errors))),
    }


def magnetometer_ellipsoid(samples, *, input_units: str = "count") -> SensorCalibration:
    """Magnetometer hard and soft iron from an ellipsoid fit (:func:`fit_ellipsoid`), output normalised to 1.

    Returns
    -------
    SensorCalibration
        ``model="ellipsoid"``, ``matrix`` the ellipsoid-to-sphere transform, ``bias`` the centre; residuals
        :func:`field_norm_errors` over the samples.
    """
    points = _prepare_points(samples)
    fit = fit_ellipsoid(points)
    sensor = SensorCalibration(
        kind="mag",
        model="ellipsoid",
        method=f"ellipsoid fit (Li and Griffiths 2004) to {len(points)} samples",
        matrix=fit.transform,
        bias=fit.center,
        input_units=input_units,
        output_units="a.u.",
    )
    return replace(sensor, residuals=field_norm_errors(sensor.apply(points)))


def magnetometer_axis_aligned(samples, *, input_units: str = "count") -> SensorCalibration:
    """The diagonal magnetometer model (per-axis offset and scale, no soft-iron coupling) fitted to samples.

    Linear least squares of the axis-aligned ellipsoid ``A x^2 + B y^2 + C z^2 + 2P x + 2Q y + 2R z = 1``; the
    same model as the paper's eq. 23-24, but from free rotations instead of poses pointed north and south.
    """
    points = _prepare_points(samples)
    if len(points) < 6:
        raise CalibrationError(f"an axis-aligned fit needs at least 6 samples, got {len(points)}")
    mean = points.mean(axis=0)
    spread = float(np.sqrt(np.mean(np.sum((points - mean) ** 2, axis=1))))
    if spread == 0:
        raise CalibrationError("mag: all samples are identical; rotate the sensor through many orientations")
    normalised = (points - mean) / spread
    design = np.column_stack([normalised**2, 2.0 * normalised])
    coefficients, *_ = np.linalg.lstsq(design, np.ones(len(points)), rcond=None)
    quadratic, linear = coefficients[:3], coefficients[3:]
    if not np.all(quadratic > 0):
        raise CalibrationError(
            "mag: the axis-aligned fit is not an ellipsoid; the samples do not cover enough orientations"
        )
    center_n = -linear / quadratic
    level = 1.0 + float(np.sum(quadratic * center_n**2))
    scale = np.sqrt(quadratic / level) / spread
    sensor = diagonal_sensor(
        "mag",
        scale,
        mean + spread * center_n,
        input_units=input_units,
        output_units="a.u.",
        method=f"axis-aligned ellipsoid fit (diagonal model) to {len(points)} samples",
    )
    return replace(sensor, residuals=field_norm_errors(sensor.apply(points)))


def compare_magnetometer_models(samples, models: Sequence[SensorCalibration]) -> dict[str, dict]:
    """Field-norm errors of several magnetometer calibrations on the same samples, keyed by model and method."""
    points = _prepare_points(samples)
    return {f"{m.model}: {m.method}": field_norm_errors(m.apply(points)) for m in models}
