"""The gyro sensitivity of one axis from a rotation of known rate or angle: turntable runs and 360 deg turns.

A *turntable* run (an event ``turntable_<rpm>rpm`` with rests around it) gives the sensitivity of the axis along
the spin by eq. 25 (:func:`measure_turntable_run`), its offset taken from the run's own rests (every power-up has
its own turn-on bias). A *360 deg turn* on a table (events ``turn360_<axis>``, :func:`measure_turn360`) gives the
sensitivity of the vertical axis from the rate integrated over one full turn.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from limbkit.calibration._common import AXES, CalibrationError
from limbkit.calibration.data_checks import check_saturation_spans
from limbkit.calibration.paper import turntable_gyro_scale, turntable_run
from limbkit.calibration.raw_channels import event_mask, event_spans, only_point, prepare_recording, recording_name

STANDARD_SPEEDS_RPM = (100.0 / 3.0, 45.0, 78.0)
"""Record-player speeds. Event labels round them (``turntable_33.3rpm``); a labelled speed within
:data:`SPEED_ROUNDING` of a standard speed is taken as that speed (33.3 rpm is 33 1/3 rpm, 3.491 rad/s)."""
SPEED_ROUNDING = 0.005

TURNTABLE_EVENT = re.compile(r"^turntable_(\d+(?:\.\d+)?)rpm$")
"""The ``trial_type`` of a turntable run's constant-speed event; group 1 is the labelled speed (rpm)."""
TURN360_EVENT = re.compile(r"^turn360_([xyz])$")
"""The ``trial_type`` of a 360 deg turn on a table; group 1 is the sensor axis turned about."""


def standard_speed_rpm(labelled_rpm: float) -> float:
    """The turntable speed a label means: a standard record speed when within 0.5 % of it (33.3 -> 33 1/3)."""
    for speed in STANDARD_SPEEDS_RPM:
        if abs(labelled_rpm - speed) <= SPEED_ROUNDING * speed:
            return speed
    return float(labelled_rpm)


def turntable_speed_of(recording) -> tuple[str, float]:
    """``(trial_type, rpm)`` of a turntable run's constant-speed event (``turntable_<rpm>rpm``)."""
    labels = [t for t in recording.events.get("trial_type", []) if isinstance(t, str) and TURNTABLE_EVENT.match(t)]
    if len(set(labels)) != 1:
        raise CalibrationError(
            f"recording '{recording.tracksys}' (task {recording.meta.get('TaskName')}): expected "
            f"one constant-speed event 'turntable_<rpm>rpm', found {sorted(set(labels))}"
        )
    return labels[0], standard_speed_rpm(float(TURNTABLE_EVENT.match(labels[0]).group(1)))


@dataclass(frozen=True)
class TurntableMeasurement:
    """One turntable run of one device, its own rest output removed (input units).

    Attributes
    ----------
    label : str
        ``<task> run <n>``.
    rpm, rate_radps : float
        Speed (standard speed, see :func:`standard_speed_rpm`) and ``2 pi rpm / 60``.
    axis, direction : int
        Sensor axis along the spin and the sense of the turn about it (+1 right-handed).
    spin_mean, rest_mean : numpy.ndarray
        (3,) gyro output during the constant speed and at rest (input units).
    sensitivity : float
        Eq. 25 on ``axis``: ``(spin - rest) / (direction * rate)``, input units per rad/s.
    n_samples : int
    """

    label: str
    rpm: float
    rate_radps: float
    axis: int
    direction: int
    spin_mean: np.ndarray
    rest_mean: np.ndarray
    sensitivity: float
    n_samples: int
    kind: str = "turntable"
    """``turntable`` (eq. 25, constant speed) or ``turn360`` (one hand turn on a table, :func:`measure_turn360`)."""


TURN360_MIN_ALIGNMENT = 0.95
"""Share of the integrated rotation a 360 deg turn must have about one sensor axis (within 18 deg of it)."""


def measure_turn360(
    recording, *, label: str | None = None, min_alignment: float = TURN360_MIN_ALIGNMENT
) -> list[TurntableMeasurement]:
    """The gyro sensitivity of the vertical axis from 360 deg turns on a table (``limbkit record --protocol turn360``).

    The device rests on a table with one face up (events ``rest``), is turned by hand one full turn about the
    vertical (event ``turn360_<axis>``, the sensor axis that points up or down) and rests again on the same face,
    back at its starting mark. Whatever the speed profile, the rate integrated over the turn, less the mean of the
    rests (this power-up's offset), is the sensitivity times the angle: ``sum((w - w_rest) dt) = s * 2 pi``, so
    ``s = |integral| / (2 pi)`` (input units per rad/s; positive, as eq. 25 takes the turn's sense from the data).

    Precision: a turn that ends ``e`` degrees off its mark gives a relative error ``e / 360`` (1 deg: 0.3 %); an
    axis tilted ``b`` from the vertical gives ``1 - cos b`` (5 deg: 0.4 %); a turn whose integrated rotation is
    less than :data:`TURN360_MIN_ALIGNMENT` about one axis (tilted more than 18 deg) is refused. The other two
    gyro axes are not excited and keep the six-position or
    factory scale. A horizontal magnetometer calibration (a circle in the horizontal plane) would also need the
    vertical axis, so the magnetometer is calibrated from the tumble (``magcal``) only.

    Returns
    -------
    list of TurntableMeasurement
        One per ``turn360_<axis>`` event, ``kind="turn360"``; ``rpm`` and ``rate_radps`` are the turn's mean
        speed.
    """
    name = label or f"360 deg turn of '{recording.tracksys}'"
    point = only_point(recording)
    # A turn integrates the rate, and its rests give the offset: a clipped sample in either is a wrong angle.
    spans = event_spans(recording, lambda t: bool(TURN360_EVENT.match(t)), "the turn") + event_spans(
        recording, lambda t: t == "rest", "the rest"
    )
    check_saturation_spans(recording, point, "gyr", spans, name=recording_name(recording, label))
    recording = prepare_recording(recording)
    gyr = recording.vectors(point, "gyr").astype(np.float64)
    rest = event_mask(recording, lambda t: t == "rest")
    if rest.sum() < 2:
        raise CalibrationError(f"{name}: no 'rest' events; the turn's offset comes from the rests before and after it")
    bias = gyr[rest].mean(axis=0)
    events = [
        (float(o), float(d), str(t))
        for o, d, t in zip(
            recording.events["onset"], recording.events["duration"], recording.events["trial_type"], strict=False
        )
        if isinstance(t, str) and TURN360_EVENT.match(t)
    ]
    if not events:
        raise CalibrationError(f"{name}: no event 'turn360_<axis>'")
    fs = recording.fs_hz
    out = []
    for number, (onset, duration, trial_type) in enumerate(events, start=1):
        start = int(np.searchsorted(recording.time, onset, side="left"))
        stop = int(np.searchsorted(recording.time, onset + duration, side="left"))
        if stop - start < 2:
            raise CalibrationError(f"{name}: event {trial_type} at {onset:.2f} s covers no sample")
        block = gyr[start:stop]
        if not np.all(np.isfinite(block)):
            raise CalibrationError(
                f"{name}: event {trial_type} at {onset:.2f} s holds missing gyro samples; a lost sample is a lost angle"
            )
        integral = (block - bias).sum(axis=0) / fs
        axis = int(np.argmax(np.abs(integral)))
        norm = float(np.linalg.norm(integral))
        if norm == 0 or abs(integral[axis]) < min_alignment * norm:
            raise CalibrationError(
                f"{name}: the turn {trial_type} at {onset:.2f} s is not about one sensor axis "
                f"(integrated {integral.tolist()}); turn the device flat on the table"
            )
        labelled = "xyz".index(TURN360_EVENT.match(trial_type).group(1))
        if axis != labelled:
            raise CalibrationError(
                f"{name}: event {trial_type} at {onset:.2f} s names axis {AXES[labelled]} but the "
                f"device turned about {AXES[axis]}"
            )
        seconds = (stop - start) / fs
        out.append(
            TurntableMeasurement(
                label=f"{name} turn {number}",
                rpm=60.0 / seconds,
                rate_radps=2.0 * np.pi / seconds,
                axis=axis,
                direction=1 if integral[axis] > 0 else -1,
                spin_mean=block.mean(axis=0),
                rest_mean=bias,
                sensitivity=abs(float(integral[axis])) / (2.0 * np.pi),
                n_samples=stop - start,
                kind="turn360",
            )
        )
    return out


def measure_turntable_run(
    recording, *, label: str | None = None, min_alignment: float = 0.99, precision: float = 1e-3
) -> TurntableMeasurement:
    """Eq. 25 for one turntable run: gyro output at constant speed minus the run's rests, on the spin axis.

    The sensor axis along the spin is the one carrying the rate; it must carry at least ``min_alignment`` of the
    rate's norm (within 8 deg of the spin axis), else the run does not calibrate a single axis.
    """
    name = label or f"turntable run of '{recording.tracksys}'"
    trial_type, rpm = turntable_speed_of(recording)
    point = only_point(recording)
    spans = event_spans(recording, lambda t: t == trial_type, "the spin") + event_spans(
        recording, lambda t: t == "rest", "the rest"
    )
    check_saturation_spans(recording, point, "gyr", spans, name=recording_name(recording, label))
    recording = prepare_recording(recording)
    gyr = recording.vectors(point, "gyr").astype(np.float64)
    spin = event_mask(recording, lambda t: t == trial_type)
    rest = event_mask(recording, lambda t: t == "rest")
    if rest.sum() < 2:
        raise CalibrationError(f"{name}: no 'rest' events; eq. 25 needs the gyro output at rest of the same run")
    rest_mean = gyr[rest].mean(axis=0)
    net = gyr[spin] - rest_mean
    mean = net.mean(axis=0)
    axis = int(np.argmax(np.abs(mean)))
    if abs(mean[axis]) < min_alignment * float(np.linalg.norm(mean)):
        raise CalibrationError(
            f"{name}: the spin axis is not along one sensor axis (rate {mean.tolist()}); "
            f"eq. 25 calibrates one axis per run"
        )
    direction = 1 if mean[axis] > 0 else -1
    run = turntable_run(net, recording.fs_hz, axis=axis, rpm=rpm, direction=direction, label=name, precision=precision)
    sensitivity = float(turntable_gyro_scale(run.mean_output[axis], 0.0, run.rate_ideal_radps))
    return TurntableMeasurement(
        label=name,
        rpm=rpm,
        rate_radps=abs(run.rate_ideal_radps),
        axis=axis,
        direction=direction,
        spin_mean=gyr[spin].mean(axis=0),
        rest_mean=rest_mean,
        sensitivity=sensitivity,
        n_samples=run.n_samples,
    )
