"""Gyro scale from the moves between static poses: gravity matching, no turntable needed.

The paper calibrates the gyro scale on a turntable (eq. 25), one sensor axis per run. A device that has lain on
the turntable only flat has its vertical axis calibrated that way and nothing else; the moves between the poses of
its six-position recording calibrate the other axes. Between two consecutive static segments A and B the body
turns through ``dR = R_A^T R_B``; the accelerometer, already calibrated, measures the direction of the specific
force in both, ``u_A`` and ``u_B``, and since the specific force is fixed in the global frame::

    u_B = dR^T u_A,        dR = prod_k exp([M (w_k - b_AB)]_x dt)   (body-frame increments, in time order)

with ``w_k`` the raw gyro samples of the move, ``b_AB`` the gyro output at rest (mean of the two segments, which
follows turn-on bias and drift) and ``M = diag(scale)`` the calibration (rad/s per input unit). Least squares over
all moves gives the per-axis scales. This is the gyro part of Tedaldi, Pretto and
Menegatti, "A robust and easy to implement method for IMU calibration without external equipments", ICRA 2014.

A rotation about the vertical does not change the direction of gravity, so each move constrains the two
components of the rotation perpendicular to it; the moves of a six-position recording (90 and 180 deg about
different horizontal axes) constrain all three axes. :func:`gravity_matching_gyro` refuses moves that leave an
axis unconstrained. Its precision is set by the accelerometer directions: about 1e-4 rad for a 16-bit
accelerometer averaged over seconds, but up to 1e-2 rad for the Wii Remote's 10-bit one, whose noise is below one
count so that averaging does not remove the rounding (a scale error up to about 0.5 % then).

Static segments of heavily quantised sensors are found with :func:`detect_static_quantised`, which never lets the
detection thresholds fall below one quantisation step (a window in which the count flips once is still at rest).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from limbkit.calibration._common import AXES, CalibrationError, as_vectors, check_fs, nan_rows
from limbkit.calibration.model import SensorCalibration, diagonal_sensor
from limbkit.calibration.segments import Segment, detect_static_segments, static_mask
from limbkit.frames import quat_multiply


def quantisation_step(values) -> np.ndarray:
    """Per-axis quantisation step of samples: the smallest non-zero difference between two samples (0 if none).

    For ADC counts this is the least significant bit actually used (1 count, or 2 for the Wii Remote's y and z
    accelerometer axes); for float data it is the resolution of the logged values.
    """
    x = as_vectors(values, "values")
    finite = x[np.all(np.isfinite(x), axis=1)]
    steps = np.zeros(3)
    if len(finite) < 2:
        return steps
    differences = np.abs(np.diff(np.sort(finite, axis=0), axis=0))
    for axis in range(3):
        positive = differences[:, axis][differences[:, axis] > 0]
        steps[axis] = float(positive.min()) if len(positive) else 0.0
    return steps


def detect_static_quantised(
    gyr, acc, fs_hz: float, *, threshold_factor: float = 3.0, noise_percentile: float = 10.0, **options
) -> tuple[Segment, ...]:
    """:func:`~limbkit.calibration.detect_static_segments` with thresholds of at least one quantisation step.

    The default thresholds are a multiple of the quietest windows' moving standard deviation; when the noise is
    below one count, those windows read one value throughout and the threshold collapses to nothing, so a single
    count flip would end a rest. Here each threshold is at least the norm of the per-axis quantisation steps
    (:func:`quantisation_step`). Other options are passed on (``window_s``, ``min_duration_s``, ``max_tilt_deg``).
    """
    fs = check_fs(fs_hz)
    window_s = options.get("window_s", 0.5)
    mask = static_mask(
        gyr, acc, fs, window_s=window_s, threshold_factor=threshold_factor, noise_percentile=noise_percentile
    )
    gyr_threshold = options.pop("gyr_threshold", None)
    acc_threshold = options.pop("acc_threshold", None)
    if gyr_threshold is None:
        gyr_threshold = max(mask.gyr_threshold, float(np.linalg.norm(quantisation_step(gyr))))
    if acc_threshold is None:
        acc_threshold = max(mask.acc_threshold, float(np.linalg.norm(quantisation_step(acc))))
    return detect_static_segments(
        gyr,
        acc,
        fs,
        gyr_threshold=gyr_threshold,
        acc_threshold=acc_threshold,
        threshold_factor=threshold_factor,
        noise_percentile=noise_percentile,
        **options,
    )


@dataclass(frozen=True, eq=False)
class Transition:
    """The move between two consecutive static segments.

    Attributes
    ----------
    before, after : Segment
        The static segments on either side.
    start, stop : int
        Samples integrated, ``[start, stop)``: from the last sample of ``before`` to the first of ``after``.
    direction_before, direction_after : numpy.ndarray
        (3,) unit specific-force direction in each segment (calibrated accelerometer frame).
    bias : numpy.ndarray
        (3,) gyro output at rest for this move (mean of the two segments' means, input units).
    tilt_change_deg : float
        Angle between the two directions: how much of the move gravity sees.
    """

    before: Segment
    after: Segment
    start: int
    stop: int
    direction_before: np.ndarray
    direction_after: np.ndarray
    bias: np.ndarray
    tilt_change_deg: float


def static_transitions(
    gyr, static: Sequence[Segment], acc_calibration: SensorCalibration, *, min_tilt_change_deg: float = 10.0
) -> list[Transition]:
    """The moves between consecutive static segments whose gravity direction changes by at least a threshold.

    Parameters
    ----------
    gyr : array_like, shape (N, 3)
        Raw gyro samples of the recording (input units).
    static : sequence of Segment
        Static segments in time order, with ``mean_acc`` and ``mean_gyr`` in raw units (e.g. from
        :func:`detect_static_quantised`).
    acc_calibration : SensorCalibration
        The accelerometer calibration that turns the segments' raw ``mean_acc`` into directions.
    min_tilt_change_deg : float
        Moves that change the direction of gravity less than this are left out (they constrain little).

    Raises
    ------
    CalibrationError
        When a move holds NaN samples (a lost sample is a lost angle).
    """
    gyr = as_vectors(gyr, "gyr")
    ordered = sorted(static, key=lambda s: s.start)
    moves = []
    for before, after in zip(ordered[:-1], ordered[1:], strict=False):
        start, stop = before.stop - 1, after.start + 1
        if stop - start < 2:
            continue
        directions = []
        for segment in (before, after):
            specific_force = acc_calibration.apply(segment.mean_acc)
            directions.append(specific_force / np.linalg.norm(specific_force))
        change = math.degrees(math.acos(float(np.clip(directions[0] @ directions[1], -1.0, 1.0))))
        if change < min_tilt_change_deg:
            continue
        bad = nan_rows(gyr[start:stop])
        if len(bad):
            raise CalibrationError(
                f"the move between samples {before.stop - 1} and {after.start} has a NaN gyro "
                f"sample at {start + int(bad[0])}; a move must be integrated over every sample"
            )
        moves.append(
            Transition(
                before=before,
                after=after,
                start=start,
                stop=stop,
                direction_before=directions[0],
                direction_after=directions[1],
                bias=(before.mean_gyr + after.mean_gyr) / 2.0,
                tilt_change_deg=change,
            )
        )
    return moves


def _rotation_quaternions(rotation_vectors: np.ndarray) -> np.ndarray:
    angle = np.linalg.norm(rotation_vectors, axis=-1, keepdims=True)
    half = 0.5 * angle
    # sin(x/2)/x -> 1/2 at 0; the series keeps full precision for the tiny increments of one sample.
    factor = np.where(angle > 1e-8, np.sin(half) / np.where(angle > 1e-8, angle, 1.0), 0.5 - angle**2 / 48.0)
    return np.concatenate([np.cos(half), factor * rotation_vectors], axis=-1)


def integrate_rotation(rates_radps, fs_hz: float) -> np.ndarray:
    """Quaternion ``[w, x, y, z]`` of the rotation ``R_start^T R_end`` from body-frame rates sampled at ``fs_hz``.

    Each sample interval turns by ``exp((w_k + w_(k+1)) / 2 dt)`` (trapezoidal rule; exact for a constant axis
    and accurate to second order otherwise), and the increments are composed in time order (a pairwise tree of
    Hamilton products, so the work is vectorised).
    """
    rates = as_vectors(rates_radps, "rates")
    if len(rates) < 2:
        return np.array([1.0, 0.0, 0.0, 0.0])
    dt = 1.0 / check_fs(fs_hz)
    q = _rotation_quaternions((rates[1:] + rates[:-1]) * (0.5 * dt))
    while len(q) > 1:
        if len(q) % 2:
            q = np.concatenate([q, [[1.0, 0.0, 0.0, 0.0]]])
        q = quat_multiply(q[0::2], q[1::2])
    return q[0] / np.linalg.norm(q[0])


def _rotate_to_end(q: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``R(q)^T v``: a direction fixed in the global frame, seen in the body frame at the end of the move."""
    w, xyz = q[0], q[1:]
    # R^T v = v - 2 w (xyz x v) + 2 xyz x (xyz x v)  (rotation by the conjugate quaternion)
    t = np.cross(xyz, vector)
    return vector - 2.0 * w * t + 2.0 * np.cross(xyz, t)


def gravity_matching_gyro(
    gyr,
    fs_hz: float,
    static: Sequence[Segment],
    acc_calibration: SensorCalibration,
    *,
    bias,
    initial_si_per_unit=None,
    fixed_sensitivity: Mapping[int, float] | None = None,
    input_units: str = "count",
    fit_frame_rotation: bool = True,
    express_in_accelerometer_frame: bool = False,
    min_transitions: int = 3,
    min_tilt_change_deg: float = 10.0,
) -> SensorCalibration:
    """Per-axis gyro scale by matching the gravity direction across the moves between static poses.

    The model is diagonal (one scale per axis). A full 3 x 3 model is not offered: the moves of a six-position
    recording include 180 deg flips, and a half turn about *any* horizontal axis takes up to down, so the flips
    fix the angle but not the axis, and the cross-axis terms stay undetermined. What is fitted besides the scales
    (``fit_frame_rotation``) is the small rotation between the gyro's axes and the frame of the accelerometer
    calibration: a Ferraris accelerometer calibration is in the frame of the housing's faces, which differs from
    the sensor's own axes by the mounting misalignment (up to 1 deg for a Wii Remote), and a half turn about an
    axis tilted by d moves gravity by up to 2 d, which the scales would otherwise absorb. The rotation is
    reported (``frame_rotation_deg``), not applied: the gyro calibration stays in the gyro's own axes.

    Parameters
    ----------
    gyr : array_like, shape (N, 3)
        Raw gyro samples (input units) of a recording with static poses and moves between them (a six-position
        calibration recording).
    fs_hz : float
        Sampling frequency (Hz).
    static : sequence of Segment
        Static segments (raw means), e.g. :func:`detect_static_quantised`.
    acc_calibration : SensorCalibration
        Calibration of the same device's accelerometer (e.g. the six-position one).
    bias : (3,)
        The gyro offset of the result (input units; e.g. paper eq. 20). The fit itself uses each move's own rest
        output (:attr:`Transition.bias`).
    initial_si_per_unit : float or (3,), optional
        Starting scale (rad/s per input unit), e.g. a nominal one. Default: the scale that makes the largest move
        turn gravity through the angle it shows.
    fixed_sensitivity : dict, optional
        ``axis -> sensitivity`` (input units per rad/s) of axes already calibrated, e.g. on a turntable (eq. 25);
        they are held fixed and the others fitted.
    input_units : str
        Units of the raw gyro.
    fit_frame_rotation : bool
        Fit the rotation between the gyro axes and the accelerometer calibration's frame (three more unknowns).
    express_in_accelerometer_frame : bool
        Return ``matrix = F diag(scale)`` with ``F`` the fitted rotation (model ``misalignment``), so that the
        calibrated rate is in the accelerometer calibration's frame (the housing's, for a Ferraris one) and an
        orientation filter fuses the two in one frame. Default: the diagonal model in the gyro's own axes.
    min_transitions : int
        Fewest usable moves.
    min_tilt_change_deg : float
        See :func:`static_transitions`.

    Returns
    -------
    SensorCalibration
        Diagonal (or rotation times diagonal, see ``express_in_accelerometer_frame``); residuals: each move's
        direction error after the fit (deg), their RMS, the number of moves and their sample ranges, and the
        fitted frame rotation (angle in deg, and rotation vector in rad taking gyro axes into the accelerometer
        calibration's frame).

    Raises
    ------
    CalibrationError
        With too few moves, or moves that leave an axis unconstrained (e.g. all about the vertical).
    """
    fs = check_fs(fs_hz)
    gyr = as_vectors(gyr, "gyr")
    bias = np.asarray(bias, dtype=np.float64).reshape(3)
    fixed = {int(a): float(v) for a, v in (fixed_sensitivity or {}).items()}
    if any(a not in (0, 1, 2) or not v > 0 for a, v in fixed.items()):
        raise CalibrationError(f"fixed_sensitivity must map axes 0, 1, 2 to positive sensitivities, got {fixed}")
    free = [a for a in range(3) if a not in fixed]
    if not free:
        raise CalibrationError("every gyro axis is fixed; nothing to fit")
    moves = static_transitions(gyr, static, acc_calibration, min_tilt_change_deg=min_tilt_change_deg)
    if len(moves) < min_transitions:
        raise CalibrationError(
            f"gyro calibration from the moves between static poses needs at least {min_transitions} moves that "
            f"tilt gravity by {min_tilt_change_deg:g} deg or more; found {len(moves)} among {len(static)} static "
            f"segment(s). Record more poses (e.g. the six faces) with a rest of a second or more between moves"
        )
    blocks = [gyr[m.start : m.stop] - m.bias for m in moves]
    if initial_si_per_unit is None:
        largest = max(range(len(moves)), key=lambda i: moves[i].tilt_change_deg)
        raw_angle = float(np.linalg.norm(blocks[largest].sum(axis=0))) / fs
        initial = np.full(3, math.radians(moves[largest].tilt_change_deg) / raw_angle if raw_angle > 0 else 1.0)
    else:
        initial = np.broadcast_to(np.asarray(initial_si_per_unit, dtype=np.float64), (3,)).copy()
    if not np.all(initial > 0):
        raise CalibrationError(f"initial_si_per_unit must be positive, got {initial.tolist()}")

    def scales_of(params: np.ndarray) -> np.ndarray:
        scale = np.array([1.0 / fixed[a] if a in fixed else 0.0 for a in range(3)])
        scale[free] = params
        return scale

    n_free = len(free)

    def frame_of(params: np.ndarray) -> np.ndarray:
        if not fit_frame_rotation:
            return np.eye(3)
        return Rotation.from_rotvec(params[n_free:]).as_matrix()

    def predictions(params: np.ndarray) -> list[np.ndarray]:
        scale = scales_of(params[:n_free])
        frame = frame_of(params)
        return [
            _rotate_to_end(integrate_rotation((block * scale) @ frame.T, fs), move.direction_before)
            for move, block in zip(moves, blocks, strict=False)
        ]

    def residuals(params: np.ndarray) -> np.ndarray:
        return np.concatenate([p - m.direction_after for p, m in zip(predictions(params), moves, strict=False)])

    start = np.concatenate([initial[free], np.zeros(3 if fit_frame_rotation else 0)])
    typical = np.concatenate([initial[free], np.full(3 if fit_frame_rotation else 0, 1e-2)])
    result = least_squares(
        residuals,
        start,
        x_scale=typical,
        method="lm",
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
        max_nfev=200 * (len(start) + 1),
    )
    singular = np.linalg.svd(result.jac * typical, compute_uv=False)
    if singular[-1] <= 1e-6 * singular[0]:
        raise CalibrationError(
            f"the {len(moves)} moves between static poses do not constrain the scale of every "
            f"gyro axis {', '.join(AXES[a] for a in free)}"
            f"{' and the gyro-to-accelerometer rotation' if fit_frame_rotation else ''}; the "
            f"moves must turn about each axis while it is horizontal"
        )
    scale = scales_of(result.x[:n_free])
    if not np.all(scale > 0):
        raise CalibrationError(
            f"the gravity-matching gyro fit gave a non-positive scale ({scale.tolist()}); is a "
            f"gyro axis wired in the opposite sense to the accelerometer's?"
        )
    # atan2 of |p x m| and p . m, not acos(p . m): a small angle stays exact to the last bits, so the residuals
    # agree across processors (acos near 1 turns a 1e-16 difference of the cosine into 1e-8 deg).
    errors_deg = [
        math.degrees(math.atan2(float(np.linalg.norm(np.cross(p, m.direction_after))), float(p @ m.direction_after)))
        for p, m in zip(predictions(result.x), moves, strict=False)
    ]
    method = (
        f"gravity matching over {len(moves)} moves between static poses (Tedaldi et al. 2014), per-axis "
        f"scale of axis {', '.join(AXES[a] for a in free)}"
    )
    residual = {
        "transition_direction_error_deg": errors_deg,
        "transition_direction_rms_error_deg": float(np.sqrt(np.mean(np.square(errors_deg)))),
        "n_transitions": len(moves),
        "transition_samples": [[m.start, m.stop] for m in moves],
        "frame_rotation_deg": (math.degrees(float(np.linalg.norm(result.x[n_free:]))) if fit_frame_rotation else None),
        "frame_rotation_vector_rad": result.x[n_free:].tolist() if fit_frame_rotation else None,
    }
    if express_in_accelerometer_frame:
        if not fit_frame_rotation:
            raise CalibrationError("express_in_accelerometer_frame needs fit_frame_rotation=True")
        return SensorCalibration(
            kind="gyr",
            model="misalignment",
            input_units=input_units,
            output_units="rad/s",
            method=method + "; expressed in the accelerometer calibration's frame by the fitted rotation",
            matrix=frame_of(result.x) @ np.diag(scale),
            bias=bias,
            residuals=residual,
        )
    return diagonal_sensor("gyr", scale, bias, input_units=input_units, method=method, residuals=residual)
