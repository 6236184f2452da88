"""The paper's calibration (Bai et al. 2020, Sec. IV.A), one function per equation (17-25).

All models here are diagonal: each axis has its own scale factor and offset, and cross-axis misalignment is
ignored (see :mod:`limbkit.calibration.extended` for the 3 x 3 models). Where the printed equations are not the
offset of the model they belong to (eq. 19 and eq. 24), the physically consistent form is implemented and the
difference is derived in the docstring.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from limbkit.calibration._common import (
    AXES,
    CalibrationError,
    as_vector3,
    as_vectors,
    check_fs,
    check_saturation,
    describe_range,
    nan_rows,
)
from limbkit.calibration.model import SensorCalibration, diagonal_sensor
from limbkit.calibration.segments import POSES, Segment, summarise_segment
from limbkit.frames import GRAVITY_MPS2

# -- eq. 17-19: accelerometer, six positions --------------------------------------------------------------------


def adc_to_range_units(adc_counts, full_scale: float, *, adc_bits: int = 12) -> np.ndarray:
    """Paper eq. 17 (input side): ``x = ADC / 2^bits * range``, an ADC reading in the units of its range.

    Parameters
    ----------
    adc_counts : array_like
        Raw converter output.
    full_scale : float
        The span the converter covers (e.g. 12 g for a +-6 g accelerometer), in the unit wanted for ``x``.
    adc_bits : int
        Converter resolution (12 in the paper).
    """
    return np.asarray(adc_counts, dtype=np.float64) / float(2 ** int(adc_bits)) * float(full_scale)


def apply_scale_offset(x, scale_factor, offset) -> np.ndarray:
    """Paper eq. 17: ``y = scalefactor * x + offset`` per axis (broadcast over the samples)."""
    return np.asarray(x, dtype=np.float64) * np.asarray(scale_factor, dtype=np.float64) + np.asarray(
        offset, dtype=np.float64
    )


def accel_scale_factor(x_max, x_min, g_mps2: float = GRAVITY_MPS2) -> np.ndarray:
    """Paper eq. 18: ``scalefactor = 2 g / (x_max - x_min)`` per axis.

    ``x_max`` is the mean reading of an axis pointing up (true value +g), ``x_min`` pointing down (-g); the
    scale factor maps the span of the two readings onto the true span 2 g.
    """
    x_max = np.asarray(x_max, dtype=np.float64)
    x_min = np.asarray(x_min, dtype=np.float64)
    span = x_max - x_min
    if np.any(span <= 0):
        bad = AXES[int(np.flatnonzero(np.atleast_1d(span) <= 0)[0])]
        raise CalibrationError(
            f"accelerometer axis {bad}: the reading pointing up must exceed the reading "
            f"pointing down (x_max - x_min = {np.atleast_1d(span).tolist()}); are the up "
            f"and down poses swapped?"
        )
    return 2.0 * g_mps2 / span


def accel_offset(x_max, x_min, scale_factor) -> np.ndarray:
    """Paper eq. 19, physically consistent form: ``offset = -(x_max + x_min) / 2 * scalefactor``.

    Derivation from eq. 17's model ``y = s x + o`` with the two poses of one axis: ``+g = s x_max + o`` and
    ``-g = s x_min + o``. Their difference gives eq. 18, ``s = 2 g / (x_max - x_min)``; their sum gives
    ``0 = s (x_max + x_min) + 2 o``, so ``o = -s (x_max + x_min) / 2`` (equivalently
    ``o = (x_max + x_min) / (x_min - x_max) * g``).

    The paper prints ``offset = (x_min - x_max) / (x_max + x_min) * g``: the same ratio upside down. With
    ``D = x_max - x_min`` and ``S = x_max + x_min`` the consistent offset is ``-g S / D`` and the printed one is
    ``-g D / S``, so ``printed = g^2 / consistent``. The printed offset is therefore not the offset of eq. 17's
    model: it grows without bound as the sensor's true offset goes to zero (``S -> 0``), and it is right only in
    the degenerate case ``|S| = |D|`` (one of the two readings exactly zero). :func:`accel_offset_as_printed`
    keeps it for comparison; limbkit uses this function.
    """
    x_max = np.asarray(x_max, dtype=np.float64)
    x_min = np.asarray(x_min, dtype=np.float64)
    return -(x_max + x_min) / 2.0 * np.asarray(scale_factor, dtype=np.float64)


def accel_offset_as_printed(x_max, x_min, g_mps2: float = GRAVITY_MPS2) -> np.ndarray:
    """Paper eq. 19 exactly as printed, ``(x_min - x_max) / (x_max + x_min) * g``: for comparison only.

    It equals ``g^2 / accel_offset(...)`` (see :func:`accel_offset`) and is not the offset of eq. 17's model;
    a zero true offset makes it infinite.
    """
    x_max = np.asarray(x_max, dtype=np.float64)
    x_min = np.asarray(x_min, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (x_min - x_max) / (x_max + x_min) * g_mps2


def _pose_means(poses: Mapping, attribute: str, name: str) -> dict[str, np.ndarray]:
    missing = [pose for pose in POSES if pose not in poses]
    if missing:
        raise CalibrationError(f"{name} needs all six poses; missing: {', '.join(missing)}")
    out = {}
    for pose in POSES:
        value = poses[pose]
        vector = getattr(value, attribute) if isinstance(value, Segment) else value
        if vector is None:
            raise CalibrationError(f"{name}: pose {pose} has no {attribute}")
        out[pose] = as_vector3(vector, f"{name}: pose {pose}")
    return out


def face_extremes(poses: Mapping) -> tuple[np.ndarray, np.ndarray]:
    """``(x_max, x_min)``: each axis's mean accelerometer reading pointing up and pointing down.

    ``poses`` maps the labels of :data:`POSES` to Segments or to mean readings (3,).
    """
    means = _pose_means(poses, "mean_acc", "six-position accelerometer calibration")
    x_max = np.array([means[f"{axis}_up"][i] for i, axis in enumerate(AXES)])
    x_min = np.array([means[f"{axis}_down"][i] for i, axis in enumerate(AXES)])
    return x_max, x_min


def six_position_accel(
    poses: Mapping,
    *,
    g_mps2: float = GRAVITY_MPS2,
    input_units: str = "count",
) -> SensorCalibration:
    """The paper's accelerometer calibration from six static positions (eq. 17-19).

    Parameters
    ----------
    poses : dict
        ``label -> Segment`` (or mean reading (3,)) for the six labels of :data:`POSES`.
    g_mps2 : float
        The true specific force of a static pose (1 g).
    input_units : str
        Units of the readings (``count`` for ADC counts, eq. 17's ``x`` otherwise).

    Returns
    -------
    SensorCalibration
        Diagonal: ``matrix = diag(scalefactor)`` (eq. 18), ``bias = (x_max + x_min) / 2`` so that the offset
        of eq. 17 is ``-scalefactor * bias`` (eq. 19, consistent form). Residuals: the norm of each calibrated
        face mean and its largest error against ``g_mps2``.
    """
    x_max, x_min = face_extremes(poses)
    scale = accel_scale_factor(x_max, x_min, g_mps2)
    offset = accel_offset(x_max, x_min, scale)
    bias = -offset / scale
    sensor = diagonal_sensor(
        "acc",
        scale,
        bias,
        method="six-position, paper eq. 17-19 (offset in its physically consistent form)",
        input_units=input_units,
    )
    return _with_face_residuals(sensor, poses, g_mps2)


def _with_face_residuals(sensor: SensorCalibration, poses: Mapping, g_mps2: float) -> SensorCalibration:
    residuals = dict(sensor.residuals)
    residuals.update(face_norm_residuals(sensor, poses, g_mps2))
    return replace(sensor, residuals=residuals)


def face_norm_residuals(sensor: SensorCalibration, poses: Mapping, g_mps2: float = GRAVITY_MPS2) -> dict:
    """``|acc|`` of each calibrated face mean (m/s^2) and the largest ``||acc| - g|``, for residual reports."""
    means = _pose_means(poses, "mean_acc", "face residuals")
    norms = {pose: float(np.linalg.norm(sensor.apply(mean))) for pose, mean in means.items()}
    return {
        "face_norm_mps2": norms,
        "face_norm_max_error_mps2": max(abs(n - g_mps2) for n in norms.values()),
        "g_mps2": g_mps2,
    }


# -- eq. 20: gyro offset -----------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class GyroOffset:
    """Gyro zero-rate output from static phases (paper eq. 20).

    Attributes
    ----------
    offset : numpy.ndarray
        (3,) input units.
    standard_error : numpy.ndarray
        (3,) the white-noise standard error of ``offset`` for the samples used (input units): the noise floor
        an offset from a recording of this length can reach.
    spread : numpy.ndarray
        (3,) standard deviation of the pose means about the offset (input units): Earth rate, g-sensitivity
        and drift, which a single number cannot follow.
    n_poses, n_samples : int
        Static phases and samples used.
    """

    offset: np.ndarray
    standard_error: np.ndarray
    spread: np.ndarray
    n_poses: int
    n_samples: int


def gyro_offset(static: Mapping | Sequence) -> GyroOffset:
    """Paper eq. 20: the gyro offset per axis from the zero-input output in the static positions.

    The paper averages each axis's output over opposite faces, ``(w_x + w_-x) / 2`` and so on; here the
    offset is the mean of the pose means over all given static phases (with the six faces this is the mean of
    the three opposite-face averages). Averaging opposite faces cancels what flips sign with the attitude:
    a linear g-sensitivity and, for the vertical axis, the vertical Earth rate.

    Parameters
    ----------
    static : dict or sequence of Segment
        Static phases (e.g. the six faces from :func:`~limbkit.calibration.six_position_segments`).

    Returns
    -------
    GyroOffset
    """
    segments = list(static.values()) if isinstance(static, Mapping) else list(static)
    if not segments:
        raise CalibrationError("gyro offset (eq. 20) needs at least one static phase")
    means = np.array([s.mean_gyr for s in segments])
    variances = np.array([s.std_gyr**2 / s.n_valid for s in segments])
    k = len(segments)
    return GyroOffset(
        offset=means.mean(axis=0),
        standard_error=np.sqrt(variances.sum(axis=0)) / k,
        spread=means.std(axis=0, ddof=1) if k > 1 else np.zeros(3),
        n_poses=k,
        n_samples=int(sum(s.n_valid for s in segments)),
    )


def rest_gyro_offset(gyr, time_s, *, rest_s: float, acc=None, max_rest_sd: float | None = 0.1):
    """The gyro offset of the day: the mean rate over a recording's initial rest (paper eq. 20 on one phase).

    A gyro's offset changes at each power-up (its turn-on bias), so a factory or calibration-day offset leaves
    this power-up's part in the data; a subject at rest before a test (the paper asks for one) shows it. The rest
    is the samples with ``time_s < time_s[0] + rest_s``, summarised by
    :func:`~limbkit.calibration.segments.summarise_segment` and turned into
    an offset by :func:`gyro_offset` (eq. 20) with that single static phase. Subtract the
    returned ``offset`` from the recording's rates.

    Parameters
    ----------
    gyr : array_like, shape (N, 3)
        Angular rate (calibrated, e.g. rad/s, or raw counts).
    time_s : array_like, shape (N,)
        The recording's time base (s).
    rest_s : float
        Length of the initial rest (s), e.g. up to the first motion onset (:func:`limbkit.sync.motion_bounds`)
        or the end of the first ``rest`` event.
    acc : array_like, shape (N, 3), optional
        Accelerometer samples, kept in the segment's statistics only.
    max_rest_sd : float or None
        Largest per-axis standard deviation of the rate over the rest (input units) that still counts as rest;
        None: no check.

    Returns
    -------
    GyroOffset
        ``offset`` (3,) in the input units, its white-noise ``standard_error``, ``n_poses`` 1.

    Raises
    ------
    CalibrationError
        When the rest holds fewer than 2 samples or NaN rates, or moves more than ``max_rest_sd``.
    """
    gyr = as_vectors(gyr, "gyr")
    time_s = np.asarray(time_s, dtype=np.float64)
    if time_s.shape != (len(gyr),):
        raise CalibrationError(f"time_s has shape {time_s.shape}, expected ({len(gyr)},) like gyr")
    if not rest_s > 0:
        raise CalibrationError(f"rest_s must be positive, got {rest_s}")
    stop = int(np.searchsorted(time_s, time_s[0] + float(rest_s), side="left")) if len(time_s) else 0
    acc = np.zeros_like(gyr) if acc is None else acc
    rest = summarise_segment(gyr, acc, 0, stop, "initial rest")
    if max_rest_sd is not None and np.any(rest.std_gyr > max_rest_sd):
        raise CalibrationError(
            f"initial rest ({describe_range(0, stop)}): the rate varies by "
            f"{np.round(rest.std_gyr, 4).tolist()} (SD per axis) > {max_rest_sd}; it is not "
            "at rest (pass a shorter rest_s)"
        )
    return gyro_offset([rest])


# -- eq. 21-24: magnetometer ------------------------------------------------------------------------------------


def normalise_field(mag, field_norm: float) -> np.ndarray:
    """Paper eq. 21: the magnetometer divided by the local field magnitude ``sqrt(b_par^2 + b_perp^2)``.

    ``field_norm`` is the local total intensity (from a field model, in the magnetometer's units); the result
    has ``|m| = 1`` in an undisturbed field.
    """
    norm = float(field_norm)
    if not norm > 0:
        raise CalibrationError(f"field_norm must be positive, got {field_norm!r}")
    return np.asarray(mag, dtype=np.float64) / norm


def field_components(inclination_rad: float, field_norm: float = 1.0) -> tuple[float, float]:
    """Paper eq. 22: horizontal and vertical field ``(mH, mV) = (cos(I) m, sin(I) m)``.

    ``inclination_rad`` is the dip angle I of the site (positive when the field points down, northern
    hemisphere), from a geomagnetic model; ``m = sqrt(mH^2 + mV^2)`` is the total field (1 after eq. 21).
    """
    inclination = float(inclination_rad)
    if not -math.pi / 2 <= inclination <= math.pi / 2:
        raise CalibrationError(f"inclination must be within +-90 deg, got {math.degrees(inclination):.1f} deg")
    return math.cos(inclination) * field_norm, math.sin(inclination) * field_norm


def magnetometer_scale_factor(m_max, m_min, reference_field: float) -> np.ndarray:
    """Paper eq. 23: ``scalefactor = 2 mH / (m_max - m_min)`` per axis.

    ``m_max`` is an axis's reading when it points along the reference field component (magnetic north for
    ``mH``), ``m_min`` when it points the opposite way; ``reference_field`` is that component (``mH``, or ``mV``
    when the axis is pointed down and up instead).
    """
    m_max = np.asarray(m_max, dtype=np.float64)
    m_min = np.asarray(m_min, dtype=np.float64)
    span = m_max - m_min
    if np.any(span <= 0):
        bad = AXES[int(np.flatnonzero(np.atleast_1d(span) <= 0)[0])]
        raise CalibrationError(
            f"magnetometer axis {bad}: the reading along the field must exceed the reading "
            f"against it (m_max - m_min = {np.atleast_1d(span).tolist()}); poses swapped?"
        )
    return 2.0 * float(reference_field) / span


def magnetometer_offset(m_max, m_min, scale_factor) -> np.ndarray:
    """Paper eq. 24, physically consistent form: ``offset = -(m_max + m_min) / 2 * scalefactor``.

    The printed ``(m_min - m_max) / (m_max + m_min) * mH`` has the same upside-down ratio as eq. 19: it equals
    ``mH^2 / offset`` of the model ``m = scalefactor * raw + offset`` (the derivation of
    :func:`accel_offset` with g replaced by mH), so limbkit uses the consistent form.
    """
    m_max = np.asarray(m_max, dtype=np.float64)
    m_min = np.asarray(m_min, dtype=np.float64)
    return -(m_max + m_min) / 2.0 * np.asarray(scale_factor, dtype=np.float64)


def magnetometer_scale_offset(
    m_max,
    m_min,
    inclination_rad: float,
    *,
    along: str = "horizontal",
    input_units: str = "count",
) -> SensorCalibration:
    """The paper's magnetometer calibration (eq. 21-24), normalised so that the calibrated field has ``|m| = 1``.

    Parameters
    ----------
    m_max, m_min : (3,)
        Mean reading of each axis pointing along / against the reference field component: magnetic north /
        south with the axis horizontal (``along="horizontal"``, reference ``mH = cos I``), or down / up
        (``along="vertical"``, reference ``mV = |sin I|``; where the inclination is negative the field points up,
        so ``m_max`` is then the axis pointing up).
    inclination_rad : float
        Magnetic inclination of the site (from a geomagnetic model; limbkit does not compute it here).
    along : {"horizontal", "vertical"}
        Which field component the poses use.
    input_units : str
        Units of the readings.

    Returns
    -------
    SensorCalibration
        Diagonal, output ``a.u.`` (unit field).
    """
    horizontal, vertical = field_components(inclination_rad, 1.0)
    if along == "horizontal":
        reference = horizontal
    elif along == "vertical":
        reference = abs(vertical)
    else:
        raise CalibrationError(f"along must be 'horizontal' or 'vertical', got {along!r}")
    if reference < 0.05:
        raise CalibrationError(
            f"the {along} field component is only {reference:.3f} of the total at an "
            f"inclination of {math.degrees(inclination_rad):.1f} deg: too small to scale "
            f"by; use the other component"
        )
    m_max = as_vector3(m_max, "m_max")
    m_min = as_vector3(m_min, "m_min")
    scale = magnetometer_scale_factor(m_max, m_min, reference)
    offset = magnetometer_offset(m_max, m_min, scale)
    return diagonal_sensor(
        "mag",
        scale,
        -offset / scale,
        input_units=input_units,
        method=f"axis pointed along/against the {along} field, paper eq. 21-24 (offset in "
        f"its physically consistent form)",
        residuals={"inclination_deg": math.degrees(inclination_rad), "reference_field": reference},
    )


# -- eq. 25: turntable gyro scale -------------------------------------------------------------------------------


def turntable_rate_radps(rpm: float) -> float:
    """The angular rate of a turntable at ``rpm`` revolutions per minute: ``2 pi rpm / 60`` (rad/s).

    33.3 rpm gives 3.487 rad/s and 45 rpm 4.712 rad/s, the paper's two speeds.
    """
    return 2.0 * math.pi * float(rpm) / 60.0


def turntable_gyro_scale(w_output, offset, w_ideal_radps) -> np.ndarray:
    """Paper eq. 25: ``scalefactor = (w_output - offset) / w_ideal``.

    Note the direction: this scale factor is the gyro's sensitivity (output units per rad/s), the inverse of
    eq. 17's accelerometer scale factor (SI per input unit); the calibrated rate is
    ``(w_output - offset) / scalefactor``.
    """
    ideal = np.asarray(w_ideal_radps, dtype=np.float64)
    if np.any(ideal == 0):
        raise CalibrationError("eq. 25 needs a non-zero ideal rate")
    return (np.asarray(w_output, dtype=np.float64) - np.asarray(offset, dtype=np.float64)) / ideal


@dataclass(frozen=True, eq=False)
class TurntableRun:
    """One turntable run: the sensor at rest on a table turning at a known rate about one sensor axis.

    Attributes
    ----------
    label : str
        Names the run in messages.
    axis : int
        Sensor axis (0, 1, 2) along the turntable's spin axis.
    rpm : float
        Nominal speed.
    rate_ideal_radps : float
        Signed true rate about ``+axis``: ``direction * 2 pi rpm / 60``.
    mean_output, std_output, standard_error : numpy.ndarray
        (3,) statistics of the gyro output (input units); the standard error assumes white noise.
    duration_s, revolutions : float
        Length of the run.
    n_samples : int
    """

    label: str
    axis: int
    rpm: float
    rate_ideal_radps: float
    mean_output: np.ndarray
    std_output: np.ndarray
    standard_error: np.ndarray
    duration_s: float
    revolutions: float
    n_samples: int


def turntable_run(
    gyr,
    fs_hz: float,
    *,
    axis: int | str,
    rpm: float,
    direction: int = 1,
    label: str | None = None,
    precision: float = 1e-3,
    min_revolutions: float = 1.0,
    gyr_saturation=None,
) -> TurntableRun:
    """Summarise one turntable run, refusing one too short for the requested precision.

    Parameters
    ----------
    gyr : array_like, shape (N, 3)
        Gyro output during the steady part of the run (input units).
    fs_hz : float
        Sampling frequency.
    axis : int or {"x", "y", "z"}
        Sensor axis along the spin axis.
    rpm : float
        Nominal turntable speed (e.g. 33.3 or 45).
    direction : {+1, -1}
        +1 when the table turns right-handed about ``+axis`` (the axis points up on a table turning
        counter-clockwise seen from above), -1 otherwise.
    precision : float
        Required relative precision of the measured rate: the white-noise standard error of the mean output on
        ``axis`` divided by its magnitude must not exceed it.
    min_revolutions : float
        Least number of revolutions: once-per-revolution errors (e.g. the Wii's) average out over whole turns only.
    gyr_saturation : float or (3,), optional
        Saturation limit of the gyro (input units).

    Raises
    ------
    CalibrationError
        When the run is too short (naming the duration needed), saturated, or holds NaN samples.
    """
    fs = check_fs(fs_hz)
    gyr = as_vectors(gyr, "gyr")
    index = AXES.index(axis) if isinstance(axis, str) else int(axis)
    if index not in (0, 1, 2):
        raise CalibrationError(f"axis must be 0, 1, 2 or 'x', 'y', 'z', got {axis!r}")
    if direction not in (1, -1):
        raise CalibrationError(f"direction must be +1 or -1, got {direction!r}")
    name = label or f"{AXES[index]} axis at {rpm:g} rpm"
    bad = nan_rows(gyr)
    if len(bad):
        raise CalibrationError(
            f"turntable run '{name}': {len(bad)} NaN sample(s), the first at sample "
            f"{int(bad[0])}; cut the run to a clean stretch"
        )
    if len(gyr) < 2:
        raise CalibrationError(f"turntable run '{name}': fewer than 2 samples")
    check_saturation(gyr, gyr_saturation, sensor="gyroscope", where=f"turntable run '{name}'")
    rate = direction * turntable_rate_radps(rpm)
    n = len(gyr)
    duration = n / fs
    revolutions = duration * abs(rate) / (2.0 * math.pi)
    mean = gyr.mean(axis=0)
    std = gyr.std(axis=0, ddof=1)
    error = std / math.sqrt(n)
    if revolutions < min_revolutions:
        raise CalibrationError(
            f"turntable run '{name}' is too short: {duration:.2f} s is {revolutions:.2f} revolution(s) at "
            f"{rpm:g} rpm, and at least {min_revolutions:g} are needed ({min_revolutions * 60.0 / rpm:.2f} s) so "
            f"that once-per-revolution errors average out"
        )
    magnitude = abs(float(mean[index]))
    relative = float(error[index]) / magnitude if magnitude > 0 else math.inf
    if relative > precision:
        needed_n = (float(std[index]) / (precision * magnitude)) ** 2 if magnitude > 0 else math.inf
        raise CalibrationError(
            f"turntable run '{name}' is too short for a relative precision of {precision:.2%}: {duration:.2f} s "
            f"({n} samples) give +-{relative:.2%} on axis {AXES[index]}; at least {needed_n / fs:.1f} s "
            f"({math.ceil(needed_n)} samples) are needed at this noise level"
        )
    return TurntableRun(
        label=name,
        axis=index,
        rpm=float(rpm),
        rate_ideal_radps=rate,
        mean_output=mean,
        std_output=std,
        standard_error=error,
        duration_s=duration,
        revolutions=revolutions,
        n_samples=n,
    )


def turntable_gyro_calibration(
    runs: Sequence[TurntableRun],
    offset,
    *,
    input_units: str = "count",
    fit_offset: bool = False,
) -> SensorCalibration:
    """Gyro scale factors from turntable runs (paper eq. 25), as a diagonal calibration.

    Parameters
    ----------
    runs : sequence of TurntableRun
        At least one run for each sensor axis; several runs of an axis are averaged.
    offset : (3,)
        Gyro offset (input units), e.g. from eq. 20 (:func:`gyro_offset`).
    input_units : str
        Units of the gyro output.
    fit_offset : bool
        When an axis has runs at two or more different signed rates, fit ``output = scalefactor * rate + offset``
        by least squares instead of using the given offset on that axis (Earth rate and g-sensitivity then
        land in the fitted offset instead of biasing the scale).

    Returns
    -------
    SensorCalibration
        ``matrix = diag(1 / scalefactor)`` (eq. 25's scale factor is a sensitivity), ``bias = offset``;
        residuals: per-axis sensitivity and, with several runs, their spread.
    """
    offset = as_vector3(offset, "gyro offset")
    by_axis: dict[int, list[TurntableRun]] = {0: [], 1: [], 2: []}
    for run in runs:
        by_axis[run.axis].append(run)
    missing = [AXES[a] for a, axis_runs in by_axis.items() if not axis_runs]
    if missing:
        raise CalibrationError(
            f"turntable gyro calibration: no run about axis {', '.join(missing)}; each sensor "
            f"axis needs at least one run with it along the spin axis"
        )
    sensitivity = np.zeros(3)
    bias = offset.copy()
    spread = {}
    for a, axis_runs in by_axis.items():
        outputs = np.array([r.mean_output[a] for r in axis_runs])
        rates = np.array([r.rate_ideal_radps for r in axis_runs])
        if fit_offset and len(np.unique(rates)) >= 2:
            design = np.column_stack([rates, np.ones_like(rates)])
            (sensitivity[a], bias[a]), *_ = np.linalg.lstsq(design, outputs, rcond=None)
            per_run = turntable_gyro_scale(outputs, bias[a], rates)
        else:
            per_run = turntable_gyro_scale(outputs, offset[a], rates)
            sensitivity[a] = per_run.mean()
        spread[AXES[a]] = float(per_run.std(ddof=1)) if len(per_run) > 1 else 0.0
    if np.any(sensitivity <= 0):
        bad = AXES[int(np.flatnonzero(sensitivity <= 0)[0])]
        raise CalibrationError(
            f"turntable gyro calibration: axis {bad} has a non-positive scale factor "
            f"({sensitivity.tolist()}); is a run's direction wrong?"
        )
    return diagonal_sensor(
        "gyr",
        1.0 / sensitivity,
        bias,
        input_units=input_units,
        method="turntable runs at known rates, paper eq. 25" + (" with fitted offset" if fit_offset else ""),
        residuals={
            "sensitivity_per_radps": sensitivity.tolist(),
            "sensitivity_spread_per_radps": spread,
            "runs": [r.label for r in runs],
        },
    )


@dataclass(frozen=True)
class TurntableRateCheck:
    """The turntable's rate measured by a reference sensor against its nominal rate (the paper's E1 check).

    Attributes
    ----------
    rpm, nominal_radps : float
        Nominal speed and ``2 pi rpm / 60``.
    mean_radps, sd_radps : float
        Mean and standard deviation of the reference's measured rates (one per run, or per sample).
    n : int
        How many rates.
    relative_error : float
        ``(mean - nominal) / nominal``.
    tolerance : float
        The relative tolerance checked.
    within_tolerance : bool
    """

    rpm: float
    nominal_radps: float
    mean_radps: float
    sd_radps: float
    n: int
    relative_error: float
    tolerance: float
    within_tolerance: bool

    def format(self) -> str:
        """``3.488 +- 0.012 rad/s against 3.487 rad/s (+0.03 %, within 0.1 %)``."""
        verdict = "within" if self.within_tolerance else "NOT within"
        return (
            f"{self.mean_radps:.3f} +- {self.sd_radps:.3f} rad/s against {self.nominal_radps:.3f} rad/s at "
            f"{self.rpm:g} rpm ({self.relative_error:+.2%}, {verdict} {self.tolerance:.1%})"
        )


def mean_rate_radps(gyr_radps) -> float:
    """Magnitude of the mean rate vector of a calibrated gyro (rad/s): a run's rate whatever the mounting."""
    return float(np.linalg.norm(as_vectors(gyr_radps, "gyr").mean(axis=0)))


def check_turntable_rate(rates_radps, rpm: float, *, tolerance: float = 1e-3) -> TurntableRateCheck:
    """Check a turntable's speed with a calibrated reference sensor (paper E1: the MTx, 5 runs per speed).

    Parameters
    ----------
    rates_radps : array_like
        The reference's measured rates (rad/s, magnitudes), e.g. :func:`mean_rate_radps` of each run.
    rpm : float
        Nominal speed.
    tolerance : float
        Largest accepted relative deviation of the mean from ``2 pi rpm / 60`` (the paper: within 0.1 %).
    """
    rates = np.abs(np.asarray(rates_radps, dtype=np.float64).ravel())
    if len(rates) == 0 or not np.all(np.isfinite(rates)):
        raise CalibrationError("check_turntable_rate needs at least one finite measured rate")
    nominal = turntable_rate_radps(rpm)
    mean = float(rates.mean())
    relative = (mean - nominal) / nominal
    return TurntableRateCheck(
        rpm=float(rpm),
        nominal_radps=nominal,
        mean_radps=mean,
        sd_radps=float(rates.std(ddof=1)) if len(rates) > 1 else 0.0,
        n=len(rates),
        relative_error=relative,
        tolerance=float(tolerance),
        within_tolerance=bool(abs(relative) <= tolerance),
    )
