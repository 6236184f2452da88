"""The simulated devices' raw outputs: random streams, per-unit draws, and each device's measurement chain.

Every number used here is a row of the sourced table :data:`limbkit.sim.error_model.ERROR_MODEL` (its lookups
are re-exported here).

Measurement model (per sensor triad, physical units)::

    y = (I + diag(scale_error)) (I + cross_axis) x + offset + turn_on_bias + drift(t) + noise

with ``x`` the true quantity in the sensor frame (specific force, angular rate including the Earth's rotation,
magnetic field); for magnetometers ``(I + diag(scale)) (I + cross)`` is replaced by a symmetric soft-iron matrix
and ``offset`` is the hard-iron vector. Temperature terms (``offset += tc_offset * (T - 25 C)``, likewise the
scale) are applied for the session temperature (25 C, the datasheets' reference, unless a protocol says
otherwise). ``drift`` is a random walk starting at zero at power-up; ``noise`` is white at the output rate with
per-sample sigma ``ND * sqrt(fs / 2)`` for a noise density ``ND`` (SENSORS.md convention, no internal filter
modelled). Saturation clips at the range; then each device turns ``y`` into what it reports:

* ``psmove`` (Sony CECH-ZCM1): signed 16-bit counts for accelerometer and gyro (the 0x8000 zero removed), 12-bit
  signed magnetometer counts with the y axis negated (PROTOCOLS.md §1.3); rate 60/N Hz for N controllers.
* ``wiimote`` (Wii Remote + MotionPlus): 10-bit accelerometer counts (zero 512, Y and Z with LSB 0, clipped at
  the ±3 g range), 14-bit gyro counts (zero 8192) in the slow or the fast range per axis and sample, with a
  ``flag`` channel (1 = fast range); no magnetometer; 100 Hz for one remote, 50 Hz for two.
* ``phone`` (Samsung Galaxy S II): Android SI values (m/s^2, rad/s, uT) in Android axes, on the sensors' LSB
  grid, as float32 values written by a logging app; 100 Hz.
* ``mtx`` (Xsens MTx): calibrated SI acc and gyro, magnetometer normalised to the local field (|B| = 1), the
  on-board orientation quaternion (a model of the MTx's XKF-3 filter run on these same data,
  :mod:`limbkit.sim.mtx_filter`), rounded to 6 decimals as MT Manager exports them; 100 Hz (50 Hz in the
  goniometer test).

Per-unit parameters (the offset, scale, misalignment ... of one simulated unit) are drawn from the table's spreads
with the unit's random stream and returned as ``true_parameters`` for the recording's sidecar, so a calibration
can be checked against the truth.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from limbkit import device_facts, frames
from limbkit.sim import mtx_filter
from limbkit.sim.error_model import (  # noqa: F401  (re-exported: the table's names, where callers look them up)
    DEG,
    DEVICES,
    ERROR_MODEL,
    MTX_ACC_DISTURBANCE_DENSITY,
    MTX_FILTER_WARMUP_S,
    MTX_GYR_TURN_ON_RAD_S,
    PSMOVE_ACC_COUNTS_PER_MPS2,
    PSMOVE_GYR_COUNTS_PER_RAD_S,
    PSMOVE_MAG_UT_PER_COUNT,
    REFERENCE_TEMPERATURE_C,
    WIIMOTE_ACC_COUNTS_PER_G,
    WIIMOTE_GYR_FAST_COUNTS_PER_DEG_S,
    WIIMOTE_GYR_SLOW_COUNTS_PER_DEG_S,
    ErrorParameter,
    check_device,
    error_model_table,
    parameter,
    parameter_value,
    sample_rate_hz,
)


def _axes(value) -> np.ndarray:
    return np.broadcast_to(np.asarray(value, dtype=float), (3,)).copy()


# ----------------------------------------------------------------------------------------------------------------
# Random streams
# ----------------------------------------------------------------------------------------------------------------


def stream_key(*labels: str | int) -> tuple[int, ...]:
    """Stable integer key of a tuple of labels (CRC-32 of each string), for ``SeedSequence(spawn_key=...)``."""
    return tuple(int(x) if isinstance(x, (int, np.integer)) else zlib.crc32(str(x).encode("utf-8")) for x in labels)


def random_stream(seed: int, *labels: str | int) -> np.random.Generator:
    """An independent PCG64 stream for ``labels`` under ``seed``.

    The key is explicit (not the order of creation), so adding a protocol or a device never changes the numbers
    drawn for another one.
    """
    sequence = np.random.SeedSequence(entropy=int(seed), spawn_key=stream_key(*labels))
    return np.random.Generator(np.random.PCG64(sequence))


# ----------------------------------------------------------------------------------------------------------------
# Per-unit and per-power-up draws
# ----------------------------------------------------------------------------------------------------------------


def _draw(p: ErrorParameter, rng: np.random.Generator, shape=(3,)) -> np.ndarray:
    spread = np.broadcast_to(np.asarray(p.value, dtype=float), shape)
    if p.draw == "uniform":
        return rng.uniform(-1.0, 1.0, size=shape) * spread
    if p.draw == "normal":
        return rng.standard_normal(size=shape) * spread
    if p.draw == "fixed":
        return np.array(spread, dtype=float)
    raise ValueError(f"{p.device}/{p.sensor}/{p.parameter}: cannot draw a vector with rule {p.draw!r}")


def _draw_rotation(bound_deg: float, rng: np.random.Generator) -> np.ndarray:
    """Quaternion of a rotation about a uniformly random axis by an angle uniform in [0, bound_deg]."""
    axis = rng.standard_normal(3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0.0, 1.0) * bound_deg * DEG
    return frames.quat_canonical(frames.quat_from_axis_angle(axis, angle))


def _draw_cross_axis(p: ErrorParameter, rng: np.random.Generator) -> np.ndarray:
    """Off-diagonal misalignment matrix (zero diagonal), each term drawn by ``p``'s rule."""
    cross = _draw(p, rng, (3, 3)) if p.value else np.zeros((3, 3))
    np.fill_diagonal(cross, 0.0)
    return cross


def _draw_soft_iron(diag: ErrorParameter, off: ErrorParameter, rng: np.random.Generator) -> np.ndarray:
    """Symmetric soft-iron matrix ``I + E``."""
    e = np.zeros((3, 3))
    e[np.diag_indices(3)] = _draw(diag, rng)
    upper = _draw(off, rng)
    e[0, 1] = e[1, 0] = upper[0]
    e[0, 2] = e[2, 0] = upper[1]
    e[1, 2] = e[2, 1] = upper[2]
    return np.eye(3) + e


_UNIT_VECTOR_PARAMETERS = ("offset", "scale_error", "temp_offset_coefficient", "temp_scale_coefficient", "hard_iron")


def draw_unit(device: str, rng: np.random.Generator) -> dict:
    """Draw the per-unit parameters of one simulated unit of ``device``.

    The draws happen in the order of :data:`ERROR_MODEL`, so a given stream always gives the same unit.

    Returns
    -------
    dict
        ``{"mount_misalignment_wxyz": [...], "<sensor>": {"offset": [...], "scale_error": [...],
        "cross_axis": [[...]], "soft_iron": [[...]], ...}}`` in SI units (JSON-ready lists).
    """
    check_device(device)
    unit: dict[str, Any] = {}
    for p in ERROR_MODEL:
        if p.device != device or p.scope != "unit":
            continue
        if p.sensor == "device" and p.parameter == "mount_misalignment":
            unit["mount_misalignment_wxyz"] = _draw_rotation(float(p.value), rng).tolist()
            continue
        values = unit.setdefault(p.sensor, {})
        if p.parameter == "cross_axis":
            values["cross_axis"] = _draw_cross_axis(p, rng).tolist()
        elif p.parameter == "soft_iron_diagonal":
            off = parameter(device, p.sensor, "soft_iron_off_diagonal")
            values["soft_iron"] = _draw_soft_iron(p, off, rng).tolist()
        elif p.parameter == "soft_iron_off_diagonal":
            continue  # drawn with the diagonal
        elif p.parameter in _UNIT_VECTOR_PARAMETERS:
            values[p.parameter] = _draw(p, rng).tolist()
        else:
            raise AssertionError(f"no draw rule for {p.device}/{p.sensor}/{p.parameter}")
    unit.setdefault("mount_misalignment_wxyz", [1.0, 0.0, 0.0, 0.0])
    return unit


def draw_power_up(device: str, rng: np.random.Generator) -> dict:
    """Draw what changes at each power-up of a unit (the turn-on biases), SI units, JSON-ready."""
    check_device(device)
    out: dict[str, Any] = {}
    for p in ERROR_MODEL:
        if p.device == device and p.scope == "power-up":
            out.setdefault(p.sensor, {})[p.parameter] = _draw(p, rng).tolist()
    return out


# ----------------------------------------------------------------------------------------------------------------
# Simulation
# ----------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SensorTruth:
    """What the sensor frame S of one device truly experiences, at the device's sample times.

    Attributes
    ----------
    time_s : (N,) s
    q_gs : (N, 4) orientation R_GS
    omega_s_rad_s : (N, 3) angular rate of S relative to the Earth (G), S axes
    earth_rate_s_rad_s : (N, 3) the Earth's rotation seen in S axes (a gyro senses omega + this)
    specific_force_s_mps2 : (N, 3)
    field_s_ut : (N, 3) the Earth's field in S axes, uT
    field_magnitude_ut : float
    """

    time_s: np.ndarray
    q_gs: np.ndarray
    omega_s_rad_s: np.ndarray
    earth_rate_s_rad_s: np.ndarray
    specific_force_s_mps2: np.ndarray
    field_s_ut: np.ndarray
    field_magnitude_ut: float


def sensor_truth(trajectory, field) -> SensorTruth:
    """:class:`SensorTruth` of a sensor's :class:`~limbkit.sim.motion.Trajectory` at a site (``SiteField``)."""
    n = len(trajectory.time_s)
    return SensorTruth(
        time_s=trajectory.time_s,
        q_gs=trajectory.q_gb,
        omega_s_rad_s=trajectory.omega_b_rad_s,
        earth_rate_s_rad_s=frames.rotate_to_sensor(
            trajectory.q_gb, np.broadcast_to(field.earth_rate_nwu_rad_s(), (n, 3))
        ),
        specific_force_s_mps2=trajectory.specific_force(),
        field_s_ut=trajectory.magnetic_field(field.field_nwu_ut),
        field_magnitude_ut=float(field.magnitude_ut),
    )


@dataclass
class DeviceOutput:
    """One device's simulated recording content, ready for ``Recording.from_arrays``.

    Attributes
    ----------
    arrays : dict
        ``(tracked_point, kind) -> (N, 3)`` / ``(N, 4)`` arrays (int64 for counts, float64 otherwise).
    units, raw_units : dict
        ``kind -> units`` and ``kind -> raw unit`` (e.g. ``"count"``).
    reference_frame : dict
        ``kind -> "local" | "global"``.
    descriptions : dict
        ``kind -> text`` for the channels table's description column.
    true_parameters : dict
        Everything drawn for this unit and power-up, in SI, plus the model constants a decoder needs.
    manufacturer, model_name : str
    """

    arrays: dict
    units: dict
    raw_units: dict
    reference_frame: dict
    descriptions: dict
    true_parameters: dict
    manufacturer: str
    model_name: str
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class SimulationOptions:
    """Switches for tests and studies: ``noise=False`` gives the deterministic part only, ``quantize=False``
    the analogue value before the ADC (in the device's output units, unrounded).
    """

    noise: bool = True
    quantize: bool = True
    temperature_c: float = REFERENCE_TEMPERATURE_C
    mtx_onboard: Any = None
    """Parameters of the MTx's on-board filter model (:class:`limbkit.sim.mtx_filter.FilterParameters`) for
    sensitivity studies; None: the table's (:func:`onboard_filter_parameters`)."""


def noise_sigma_per_sample(device: str, sensor: str, fs_hz: float) -> np.ndarray:
    """Per-sample white-noise sigma (3,) in SI: ``ND * sqrt(fs/2)``, or the quoted sigma (MTx magnetometer)."""
    try:
        density = parameter(device, sensor, "noise_density").value
    except KeyError:
        return _axes(parameter(device, sensor, "noise_sigma").value)
    return _axes(density) * np.sqrt(fs_hz / 2.0)


def _child(seed_sequence: np.random.SeedSequence, label: str) -> np.random.Generator:
    sequence = np.random.SeedSequence(
        entropy=seed_sequence.entropy, spawn_key=tuple(seed_sequence.spawn_key) + stream_key(label)
    )
    return np.random.Generator(np.random.PCG64(sequence))


def _random_walk(k: np.ndarray, n: int, fs_hz: float, rng: np.random.Generator, enabled: bool) -> np.ndarray:
    """Random walk of density ``k`` (units/√s per axis) sampled at fs, zero at the first sample."""
    steps = rng.standard_normal((n, 3))
    if not enabled or n == 0:
        return np.zeros((n, 3))
    steps[0] = 0.0
    return np.cumsum(steps * (k / np.sqrt(fs_hz)), axis=0)


def _white(sigma: np.ndarray, n: int, rng: np.random.Generator, enabled: bool) -> np.ndarray:
    values = rng.standard_normal((n, 3))
    return values * sigma if enabled else np.zeros((n, 3))


def _triad(
    true_si: np.ndarray,
    device: str,
    sensor: str,
    fs_hz: float,
    unit: dict,
    power_up: dict,
    rng: np.random.Generator,
    options: SimulationOptions,
    *,
    clip_sensed: float | None = None,
) -> tuple:
    """The physical-unit measurement of one triad; returns (y, parameters used)."""
    n = len(true_si)
    values = unit.get(sensor, {})
    dt_c = options.temperature_c - REFERENCE_TEMPERATURE_C
    offset = (
        np.asarray(values.get("offset", [0.0, 0.0, 0.0]))
        + np.asarray(values.get("temp_offset_coefficient", [0.0, 0.0, 0.0])) * dt_c
    )
    if "soft_iron" in values:
        gain = np.asarray(values["soft_iron"])
        offset = offset + np.asarray(values.get("hard_iron", [0.0, 0.0, 0.0]))
    else:
        scale = (
            np.asarray(values.get("scale_error", [0.0, 0.0, 0.0]))
            + np.asarray(values.get("temp_scale_coefficient", [0.0, 0.0, 0.0])) * dt_c
        )
        cross = np.asarray(values.get("cross_axis", np.zeros((3, 3))))
        gain = np.diag(1.0 + scale) @ (np.eye(3) + cross)
    turn_on = np.asarray(power_up.get(sensor, {}).get("turn_on_bias", [0.0, 0.0, 0.0]))
    sigma = noise_sigma_per_sample(device, sensor, fs_hz)
    # Fixed draw order (noise, then drift) keeps streams reproducible whatever the switches say.
    noise = _white(sigma, n, rng, options.noise)
    try:
        k = _axes(parameter(device, sensor, "bias_random_walk").value)
    except KeyError:
        k = np.zeros(3)
    drift = _random_walk(k, n, fs_hz, rng, options.noise)
    sensed = true_si @ gain.T
    if clip_sensed is not None:
        sensed = np.clip(sensed, -clip_sensed, clip_sensed)
    y = sensed + offset + turn_on + drift + noise
    used = {
        "gain_matrix": gain.tolist(),
        "offset_total": (offset + turn_on).tolist(),
        "noise_sigma_per_sample": sigma.tolist(),
        "bias_random_walk": k.tolist(),
        "drift_end": drift[-1].tolist() if n else [0.0, 0.0, 0.0],
    }
    return y, used


def _round_counts(
    values: np.ndarray, options: SimulationOptions, low: float, high: float, step: np.ndarray | float = 1.0
) -> np.ndarray:
    """ADC: clip to the word range and round to the grid of ``step`` counts (int64); unrounded floats when
    quantisation is off.
    """
    values = np.clip(values, low, high)
    if not options.quantize:
        return values
    step = np.broadcast_to(np.asarray(step, dtype=float), (values.shape[-1],))
    return (np.round(values / step) * step).astype(np.int64)


def _round_to_step(values: np.ndarray, step: float, options: SimulationOptions) -> np.ndarray:
    return np.round(values / step) * step if options.quantize else values


def _as_logged_float32(values: np.ndarray) -> np.ndarray:
    """float32 values as a logging app writes them (shortest float32 decimal), read back as float64."""
    # + 0.0 turns -0.0 into 0.0 so that files do not carry signed zeros.
    return np.asarray(values, dtype=np.float32).astype(str).astype(np.float64) + 0.0


def _round_decimals(values: np.ndarray, decimals: int, options: SimulationOptions) -> np.ndarray:
    return np.round(values, decimals) + 0.0 if options.quantize else values


_SENSOR_MODEL_TEXT = (
    "y = (I + diag(scale_error)) (I + cross_axis) x + offset + turn_on_bias + drift(t) + noise; "
    "magnetometers: y = soft_iron x + hard_iron + noise; gain_matrix and offset_total are the "
    "combined terms (temperature included); x is the truth in the sensor frame S (gyros: "
    "rate relative to G plus the Earth's rotation)"
)


def simulate_device(
    device: str,
    truth: SensorTruth,
    fs_hz: float,
    unit: dict,
    power_up: dict,
    seed_sequence: np.random.SeedSequence,
    *,
    tracked_point: str,
    options: SimulationOptions = SimulationOptions(),
) -> DeviceOutput:
    """Simulate what one unit of ``device`` outputs for the motion ``truth`` (sampled at ``fs_hz``).

    Parameters
    ----------
    device : str
        One of :data:`DEVICES`.
    truth : SensorTruth
        The motion of the unit's sensor frame at its sample times.
    fs_hz : float
        Output rate.
    unit, power_up : dict
        From :func:`draw_unit` and :func:`draw_power_up`.
    seed_sequence : numpy.random.SeedSequence
        Root of this recording's noise streams (one child per sensor).
    tracked_point : str
        Tracked-point name of the channels.
    options : SimulationOptions
        Noise and quantisation switches.

    Returns
    -------
    DeviceOutput
    """
    check_device(device)
    rng = {s: _child(seed_sequence, s) for s in ("acc", "gyr", "mag", "ori", "warmup")}
    gyro_true = truth.omega_s_rad_s + truth.earth_rate_s_rad_s
    common = {
        "model": _SENSOR_MODEL_TEXT,
        "unit": unit,
        "power_up": power_up,
        "temperature_c": options.temperature_c,
        "sample_rate_hz": fs_hz,
    }
    if device == "psmove":
        return _simulate_psmove(truth, gyro_true, fs_hz, unit, power_up, rng, tracked_point, options, common)
    if device == "wiimote":
        return _simulate_wiimote(truth, gyro_true, fs_hz, unit, power_up, rng, tracked_point, options, common)
    if device == "phone":
        return _simulate_phone(truth, gyro_true, fs_hz, unit, power_up, rng, tracked_point, options, common)
    return _simulate_mtx(truth, gyro_true, fs_hz, unit, power_up, rng, tracked_point, options, common)


def _simulate_psmove(truth, gyro_true, fs_hz, unit, power_up, rng, point, options, common) -> DeviceOutput:
    acc_y, acc_used = _triad(
        truth.specific_force_s_mps2,
        "psmove",
        "acc",
        fs_hz,
        unit,
        power_up,
        rng["acc"],
        options,
        clip_sensed=parameter_value("psmove", "acc", "range"),
    )
    gyr_y, gyr_used = _triad(
        gyro_true,
        "psmove",
        "gyr",
        fs_hz,
        unit,
        power_up,
        rng["gyr"],
        options,
        clip_sensed=parameter_value("psmove", "gyr", "range"),
    )
    mag_y, mag_used = _triad(
        truth.field_s_ut,
        "psmove",
        "mag",
        fs_hz,
        unit,
        power_up,
        rng["mag"],
        options,
        clip_sensed=parameter_value("psmove", "mag", "range"),
    )
    acc = _round_counts(acc_y * PSMOVE_ACC_COUNTS_PER_MPS2, options, *device_facts.PSMOVE_RAW_RANGE)
    gyr = _round_counts(gyr_y * PSMOVE_GYR_COUNTS_PER_RAD_S, options, *device_facts.PSMOVE_RAW_RANGE)
    mag_counts = mag_y / PSMOVE_MAG_UT_PER_COUNT * np.array([1.0, -1.0, 1.0])  # raw y is flipped (§1.3)
    mag = _round_counts(mag_counts, options, -2048, 2047)
    true_parameters = {
        **common,
        "raw_axes": "acc and gyr words X, Y, Z (psmoveapi order) = sensor axes x, y, z; magnetometer words = "
        "(x, -y, z) (PROTOCOLS.md §1.3 y flip). Sensor frame S: x along the controller towards the "
        "sphere, y left and z out of the button face (twin convention)",
        "acc": {
            **acc_used,
            "counts_per_mps2": PSMOVE_ACC_COUNTS_PER_MPS2,
            "zero_counts": 0,
            "range_mps2": parameter_value("psmove", "acc", "range"),
        },
        "gyr": {
            **gyr_used,
            "counts_per_rad_s": PSMOVE_GYR_COUNTS_PER_RAD_S,
            "zero_counts": 0,
            "range_rad_s": parameter_value("psmove", "gyr", "range"),
        },
        "mag": {
            **mag_used,
            "ut_per_count": PSMOVE_MAG_UT_PER_COUNT,
            "raw_axis_signs": [1, -1, 1],
            "range_ut": parameter_value("psmove", "mag", "range"),
        },
    }
    return DeviceOutput(
        arrays={(point, "acc"): acc, (point, "gyr"): gyr, (point, "mag"): mag},
        units={"acc": "n/a", "gyr": "n/a", "mag": "n/a"},
        raw_units={"acc": "count", "gyr": "count", "mag": "count"},
        reference_frame={"acc": "local", "gyr": "local", "mag": "local"},
        descriptions=dict(device_facts.PSMOVE_CHANNEL_DESCRIPTIONS),
        true_parameters=true_parameters,
        manufacturer="Sony",
        model_name="PlayStation Move motion controller CECH-ZCM1 (simulated)",
    )


def _simulate_wiimote(truth, gyro_true, fs_hz, unit, power_up, rng, point, options, common) -> DeviceOutput:
    acc_range = parameter_value("wiimote", "acc", "range")
    acc_y, acc_used = _triad(
        truth.specific_force_s_mps2, "wiimote", "acc", fs_hz, unit, power_up, rng["acc"], options, clip_sensed=acc_range
    )
    counts_per_mps2 = parameter_value("wiimote", "acc", "counts_per_unit")
    zero = parameter_value("wiimote", "acc", "zero_counts")
    acc = _round_counts(
        zero + acc_y * counts_per_mps2,
        options,
        *device_facts.WIIMOTE_ACC_RAW_RANGE,
        step=parameter_value("wiimote", "acc", "quantisation_step"),
    )
    if options.quantize:
        acc[:, 1:] = np.minimum(acc[:, 1:], 1022)  # Y and Z words have LSB 0
    # Rate in the sensor frame; the MotionPlus picks slow or fast range per axis and sample.
    gyr_y, gyr_used = _triad(
        gyro_true,
        "wiimote",
        "gyr",
        fs_hz,
        unit,
        power_up,
        rng["gyr"],
        options,
        clip_sensed=parameter_value("wiimote", "gyr", "range"),
    )
    slow = parameter_value("wiimote", "gyr", "counts_per_unit_slow")
    fast = parameter_value("wiimote", "gyr", "counts_per_unit_fast")
    gyr_zero = parameter_value("wiimote", "gyr", "zero_counts")
    slow_counts = gyr_zero + gyr_y * slow
    in_slow = (slow_counts >= device_facts.MOTIONPLUS_RAW_RANGE[0]) & (
        slow_counts <= device_facts.MOTIONPLUS_RAW_RANGE[1]
    )
    raw = np.where(in_slow, slow_counts, gyr_zero + gyr_y * fast)
    gyr = _round_counts(raw, options, *device_facts.MOTIONPLUS_RAW_RANGE)
    fast_flag = (~in_slow).astype(np.int64)
    true_parameters = {
        **common,
        "raw_axes": "sensor frame S: x along the remote towards the IR camera, y left, z out of the button face "
        "(twin convention); acc and gyr channels are in S order (MotionPlus roll about x, pitch "
        "about y, yaw about z); the flag channel is 1 where a gyro axis is in the fast range",
        "acc": {
            **acc_used,
            "counts_per_mps2": counts_per_mps2,
            "zero_counts": zero,
            "range_mps2": acc_range,
            "lsb_counts": [1, 2, 2],
        },
        "gyr": {
            **gyr_used,
            "zero_counts": gyr_zero,
            "counts_per_rad_s_slow": slow,
            "counts_per_rad_s_fast": fast,
            "range_rad_s": parameter_value("wiimote", "gyr", "range"),
        },
    }
    return DeviceOutput(
        arrays={(point, "acc"): acc, (point, "gyr"): gyr, (point, "flag"): fast_flag},
        units={"acc": "n/a", "gyr": "n/a", "flag": "n/a"},
        raw_units={"acc": "count", "gyr": "count", "flag": "boolean"},
        reference_frame={"acc": "local", "gyr": "local", "flag": "local"},
        descriptions=dict(device_facts.WIIMOTE_CHANNEL_DESCRIPTIONS),
        true_parameters=true_parameters,
        manufacturer="Nintendo",
        model_name="Wii Remote RVL-CNT-01 with Wii MotionPlus RVL-035 (simulated)",
    )


def _simulate_phone(truth, gyro_true, fs_hz, unit, power_up, rng, point, options, common) -> DeviceOutput:
    out = {}
    used = {}
    for sensor, true_si in (("acc", truth.specific_force_s_mps2), ("gyr", gyro_true), ("mag", truth.field_s_ut)):
        full_scale = parameter_value("phone", sensor, "range")
        y, used[sensor] = _triad(
            true_si, "phone", sensor, fs_hz, unit, power_up, rng[sensor], options, clip_sensed=full_scale
        )
        step = parameter_value("phone", sensor, "quantisation_step")
        y = np.clip(_round_to_step(y, step, options), -full_scale, full_scale)
        out[sensor] = _as_logged_float32(y) if options.quantize else y
        used[sensor].update({"quantisation_step": step, "range": full_scale})
    true_parameters = {
        **common,
        "raw_axes": "Android device axes (x right, y up the screen, z out of the screen) = sensor frame S",
        **used,
    }
    return DeviceOutput(
        arrays={(point, "acc"): out["acc"], (point, "gyr"): out["gyr"], (point, "mag"): out["mag"]},
        units={"acc": "m/s^2", "gyr": "rad/s", "mag": "uT"},
        raw_units={},
        reference_frame={"acc": "local", "gyr": "local", "mag": "local"},
        descriptions={
            "acc": "Android TYPE_ACCELEROMETER (gravity included), float32 as logged",
            "gyr": "Android TYPE_GYROSCOPE, float32 as logged",
            "mag": "Android TYPE_MAGNETIC_FIELD (after the phone's own hard-iron calibration), float32 as logged",
        },
        true_parameters=true_parameters,
        manufacturer="Samsung",
        model_name="Galaxy S II GT-I9100 (simulated)",
    )


_ONBOARD_ROWS = {
    "gyr_noise_density_rad_s": "filter_gyr_noise_density",
    "gyr_bias_random_walk_rad_s": "filter_gyr_bias_random_walk",
    "gyr_bias_initial_sigma_rad_s": "filter_gyr_bias_initial_sigma",
    "acc_noise_density_mps2": "filter_acc_noise_density",
    "acc_disturbance_density_mps2": "filter_acc_disturbance_density",
    "mag_weight": "filter_mag_weight",
    "warmup_s": "filter_warmup",
}
""":class:`~limbkit.sim.mtx_filter.FilterParameters` field -> its ``mtx/ori`` row of :data:`ERROR_MODEL`."""


def onboard_filter_parameters():
    """The MTx on-board filter's parameters from :data:`ERROR_MODEL` (the ``mtx/ori/filter_*`` rows)."""
    return mtx_filter.FilterParameters(
        **{name: float(parameter_value("mtx", "ori", row)) for name, row in _ONBOARD_ROWS.items()}
    )


def _warmup_samples(
    true_first: np.ndarray,
    used: dict,
    n: int,
    rng: np.random.Generator,
    options: SimulationOptions,
    clip: float,
    step: float,
) -> np.ndarray:
    """What one triad reads over ``n`` samples at rest before the recording: its first true value through the
    same gain, offset and white noise (the in-run drift starts with the recording), clipped, on the ADC grid.
    """
    values = np.broadcast_to(true_first @ np.asarray(used["gain_matrix"]).T, (n, 3))
    values = np.clip(values, -clip, clip) + np.asarray(used["offset_total"])
    values = values + _white(np.asarray(used["noise_sigma_per_sample"]), n, rng, options.noise)
    return _round_to_step(values, step, options)


def _simulate_mtx(truth, gyro_true, fs_hz, unit, power_up, rng, point, options, common) -> DeviceOutput:
    decimals = int(parameter_value("mtx", "device", "export_decimals"))
    ranges = {s: parameter_value("mtx", s, "range") for s in ("acc", "gyr", "mag")}
    steps = {s: parameter_value("mtx", s, "quantisation_step") for s in ("acc", "gyr", "mag")}
    acc_y, acc_used = _triad(
        truth.specific_force_s_mps2, "mtx", "acc", fs_hz, unit, power_up, rng["acc"], options, clip_sensed=ranges["acc"]
    )
    gyr_y, gyr_used = _triad(
        gyro_true, "mtx", "gyr", fs_hz, unit, power_up, rng["gyr"], options, clip_sensed=ranges["gyr"]
    )
    mag_y, mag_used = _triad(
        truth.field_s_ut, "mtx", "mag", fs_hz, unit, power_up, rng["mag"], options, clip_sensed=ranges["mag"]
    )
    # The calibrated data as the MTx holds them: 16-bit ADC grid, before MT Manager's 6-decimal export.
    acc_si = _round_to_step(acc_y, steps["acc"], options)
    gyr_si = _round_to_step(gyr_y, steps["gyr"], options)
    mag_ut = _round_to_step(mag_y, steps["mag"], options)
    acc = _round_decimals(acc_si, decimals, options)
    gyr = _round_decimals(gyr_si, decimals, options)
    mag = _round_decimals(mag_ut / truth.field_magnitude_ut, decimals, options)
    # On-board orientation: the filter model on those data (after a warm-up at rest in the first pose, if any).
    parameters = options.mtx_onboard or onboard_filter_parameters()
    n = len(truth.time_s)
    n_warm = int(round(parameters.warmup_s * fs_hz)) if n else 0
    warmup = None
    if n_warm:
        firsts = {
            "acc": (truth.specific_force_s_mps2[0], acc_used),
            "gyr": (gyro_true[0], gyr_used),
            "mag": (truth.field_s_ut[0], mag_used),
        }
        warmup = tuple(
            _warmup_samples(first, used, n_warm, rng["warmup"], options, ranges[s], steps[s])
            for s, (first, used) in firsts.items()
        )
    q_filter = mtx_filter.onboard_orientation(acc_si, gyr_si, mag_ut, fs_hz, parameters, warmup=warmup)
    # The output stage's resolution (white, about G axes), then the export's 6 decimals.
    resolution_rad = _axes(parameter_value("mtx", "ori", "resolution")) * DEG
    fast_error = _white(resolution_rad, n, rng["ori"], options.noise)
    angle = np.linalg.norm(fast_error, axis=1)
    axis = np.where(angle[:, None] > 0, fast_error / np.where(angle > 0, angle, 1.0)[:, None], [0.0, 0.0, 1.0])
    q_out = frames.quat_canonical(frames.quat_multiply(frames.quat_from_axis_angle(axis, angle), q_filter))
    ori = _round_decimals(q_out, decimals, options)
    true_parameters = {
        **common,
        "raw_axes": "calibrated outputs in the MTx sensor frame S; orientation R_GS in NWU",
        "acc": {**acc_used, "range_mps2": ranges["acc"]},
        "gyr": {**gyr_used, "range_rad_s": ranges["gyr"]},
        "mag": {**mag_used, "normalised_by_ut": truth.field_magnitude_ut, "range_ut": ranges["mag"]},
        "ori": {
            "model": mtx_filter.MODEL_NAME + ", run on this recording's calibrated acc, gyr, mag (before "
            "the 6-decimal export) "
            + (
                f"after a warm-up of {parameters.warmup_s:g} s at rest in the first pose"
                if n_warm
                else "from its first sample"
            )
            + "; q_out = q(e) * q_filter, e white resolution noise, a rotation vector in G",
            "filter_parameters": parameters.as_dict(),
            "filter_parameter_sources": (
                {name: parameter("mtx", "ori", row).source for name, row in _ONBOARD_ROWS.items()}
                if options.mtx_onboard is None
                else "set by SimulationOptions"
            ),
            "tilt_time_constant_s": parameters.tilt_time_constant_s(),
            "resolution_sigma_rad": resolution_rad.tolist(),
        },
        "export_decimals": decimals,
    }
    return DeviceOutput(
        arrays={(point, "acc"): acc, (point, "gyr"): gyr, (point, "mag"): mag, (point, "ori"): ori},
        units={"acc": "m/s^2", "gyr": "rad/s", "mag": "n/a", "ori": "n/a"},
        raw_units={"mag": "a.u."},
        reference_frame={"acc": "local", "gyr": "local", "mag": "local", "ori": "global"},
        descriptions=dict(device_facts.XSENS_CHANNEL_DESCRIPTIONS),
        true_parameters=true_parameters,
        manufacturer="Xsens",
        model_name="MTx (simulated)",
    )
