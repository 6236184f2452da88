"""One device unit's calibration from its raw calibration recordings, and its application to a raw recording.

:func:`calibrate_unit` computes the :class:`~limbkit.calibration.Calibration` of one unit (what ``limbkit
calibrate`` does per device, :mod:`limbkit.pipeline.calibrate` walking the dataset):

- the *six-position* recording (events naming the six faces, ``pose_x_up`` ..., or faces detected at rest):
  accelerometer by the paper's eq. 17-19 (``method="paper"``) or the Ferraris 3 x 3 model
  (``method="misalignment"``), gyro offset by eq. 20 (:func:`six_position`);
- *turntable* runs and *360 deg turns* (:mod:`~limbkit.calibration.turntable`): the gyro sensitivity of the axis
  along the spin (eq. 25), each run's offset from its own rests;
- the gyro axes no run covered: the scale from the moves between the six-position poses (gravity matching,
  :func:`~limbkit.calibration.transitions.gravity_matching_gyro`), beyond the paper. The gyro model is diagonal in
  the gyro's own axes (``method="paper"``), or, with ``method="misalignment"``, turned into the Ferraris
  accelerometer's (housing) frame by the rotation the gravity matching fits, so that both sensors share one frame
  (:func:`gyro_calibration`);
- the *magnetometer* recording (events ``mag_<axis>_north`` / ``_south`` ..., a tumble): hard and soft iron by an
  ellipsoid fit (Li and Griffiths 2004), the sign of each axis from the poses pointing it north and south, output
  normalised to |B| = 1 (:func:`magnetometer_calibration`). Without one, a magnetometer in raw units is left
  uncalibrated and the calibration's warnings say so (:data:`MAG_UNCALIBRATED_WARNING`).

:func:`apply_calibration` converts a raw recording of the unit: range-switched MotionPlus gyros decoded first
(:func:`~limbkit.calibration.raw_channels.prepare_recording`), then :meth:`Calibration.apply
<limbkit.calibration.Calibration.apply>`, then the channel descriptions and sidecar say what was done
(:func:`describe_calibration`).

Raw ADC counts with a large zero (the Wii's 512) are centred before the poses are named: the centre is the
midpoint of the 1st and 99th percentiles of each axis over the six-position recording (its poses span -g to +g),
and is added back to the bias, so the calibration applies to the raw counts. The data must support the
calibration (:mod:`~limbkit.calibration.data_checks`).
"""

from __future__ import annotations

import copy
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from limbkit.calibration._common import AXES, CalibrationError, unit_factor
from limbkit.calibration.data_checks import (
    check_pose_lengths,
    check_pose_precision,
    check_same_units,
    check_saturation_spans,
    check_static_poses,
)
from limbkit.calibration.extended import ferraris_accel, field_norm_errors, fit_ellipsoid, magnetometer_axis_aligned
from limbkit.calibration.model import Calibration, SensorCalibration, diagonal_sensor, today
from limbkit.calibration.paper import gyro_offset, six_position_accel
from limbkit.calibration.pipeline import METHODS
from limbkit.calibration.raw_channels import (
    event_mask,
    only_point,
    prepare_recording,
    raw_units_of,
    recording_name,
)
from limbkit.calibration.segments import POSES, Segment, ranges_from_events, six_position_segments
from limbkit.calibration.transitions import detect_static_quantised, gravity_matching_gyro
from limbkit.calibration.turntable import TurntableMeasurement, measure_turn360, measure_turntable_run
from limbkit.frames import GRAVITY_MPS2
from limbkit.recording import RecordingInfo

CALIBRATION_FOLDER = "calibration"
"""Folder of the derivative holding the calibration files (listed in ``.bidsignore``: not BIDS data)."""

FACTORY_CALIBRATED = {
    "mtx": "Xsens MTx: calibrated SI outputs from its factory calibration (Xsens MT0100P), magnetometer normalised "
    "to the local field",
}
"""Devices (``meta["limbkit"]["device"]``) whose outputs are SI already: passed through unchanged."""
FACTORY_CALIBRATED_MANUFACTURERS = ("Xsens",)

SIXPOS_TASKS = ("sixpos", "sixposition", "6pos", "sixpose", "calibsixpos")
"""Task labels (lower case, BIDS labels have no hyphen) that make a recording a six-position candidate even
without events: ``limbkit record --protocol six-position`` writes ``sixpos``."""
MAG_POSE_EVENT = re.compile(r"^mag_([xyz])_(north|south)$")
"""The ``trial_type`` of a magnetometer calibration pose: axis ``x``, ``y`` or ``z`` pointing north or south."""

FACTORY_METHOD = "factory"
"""``Calibration.method`` of a calibration made from the device's own factory calibration data
(:mod:`limbkit.devices.factory`)."""

MAG_UNCALIBRATED_WARNING = (
    "mag: NOT calibrated -- no magnetometer calibration recording (events "
    "mag_<axis>_north/south, a tumble); the magnetometer channels stay in raw counts"
)
"""The warning a calibration without a magnetometer carries for a device that has one (in raw units)."""


def device_id_of(meta: Mapping, tracksys: str) -> str:
    """The id of the physical unit of a recording: ``meta["limbkit"]["device_id"]``, else ``DeviceSerialNumber``.

    Falls back to ``tracksys-<label>`` (a tracksys label names one unit within a dataset).
    """
    for value in (RecordingInfo(meta).get("device_id"), meta.get("DeviceSerialNumber")):
        if isinstance(value, str) and value.strip() and value != "n/a":
            return value.strip()
    return f"tracksys-{tracksys}"


def _centre(values: np.ndarray) -> np.ndarray:
    finite = values[np.all(np.isfinite(values), axis=1)]
    return (np.percentile(finite, 1.0, axis=0) + np.percentile(finite, 99.0, axis=0)) / 2.0


def _shift(segment: Segment, acc_shift: np.ndarray) -> Segment:
    return replace(segment, mean_acc=segment.mean_acc + acc_shift)


@dataclass(frozen=True, eq=False)
class SixPosition:
    """What a six-position recording gives (:func:`six_position`).

    Attributes
    ----------
    acc : SensorCalibration
        The accelerometer calibration of the chosen method (eq. 17-19, or Ferraris).
    acc_directions : SensorCalibration
        The Ferraris 3 x 3 accelerometer calibration, whatever the method: the gyro scale from the moves needs
        the directions of gravity, and the diagonal model leaves the cross-axis error in them (the Wii Remote's
        ADXL330 has up to 1 %, i.e. 0.6 deg).
    offset : GyroOffset
        Gyro offset, paper eq. 20.
    poses : dict of Segment
        The six faces (raw means).
    static : tuple of Segment
        Every static segment found (raw means), for the moves between them.
    acc_units, gyr_units : str
        Raw units (``deg/s`` for a decoded MotionPlus).
    fs_hz : float
    """

    acc: SensorCalibration
    acc_directions: SensorCalibration
    offset: object
    poses: Mapping[str, Segment]
    static: tuple
    acc_units: str
    gyr_units: str
    fs_hz: float
    method: str = "paper"


def six_position(recording, *, method: str = "paper", name: str | None = None) -> SixPosition:
    """Accelerometer calibration and gyro offset (eq. 20) from a raw six-position recording.

    The faces are taken from the events when they name all six (``pose_x_up`` ...), else detected
    (:func:`~limbkit.calibration.transitions.detect_static_quantised`); every static segment is kept for the
    gyro scale from the moves.

    The data must support the calibration, else a CalibrationError names the recording (``name``, default its
    tracksys and task), the pose or move and the axis: no raw count at the device's ADC limits in a pose, a static
    segment or a move between them (:func:`check_saturation_spans`), no motion during a pose
    (:func:`check_static_poses`), every pose long enough for the precision of its mean
    (:func:`check_pose_lengths`, :func:`check_pose_precision`).
    """
    if method not in METHODS:
        raise CalibrationError(f"method must be one of {METHODS}, got {method!r}")
    name = name or recording_name(recording)
    raw = recording
    recording = prepare_recording(recording)
    point = only_point(recording)
    acc = recording.vectors(point, "acc").astype(np.float64)
    gyr = recording.vectors(point, "gyr").astype(np.float64)
    acc_units = raw_units_of(recording, point, "acc")
    gyr_units = raw_units_of(recording, point, "gyr")
    fs = recording.fs_hz
    centre = _centre(acc)
    centred = acc - centre
    static = detect_static_quantised(gyr, centred, fs)
    ranges = ranges_from_events(recording.events, fs, time=recording.time) if len(recording.events) else {}
    if all(pose in ranges for pose in POSES):
        pose_ranges = {p: ranges[p] for p in POSES}
        check_pose_lengths(pose_ranges, name=name)
        _check_six_position_saturation(raw, point, pose_ranges, static, name)
        poses = six_position_segments(gyr, centred, fs, ranges=pose_ranges)
    else:
        poses = six_position_segments(gyr, centred, fs, segments=static)
        _check_six_position_saturation(
            raw, point, {label: (s.start, s.stop) for label, s in poses.items()}, static, name
        )
    check_static_poses(gyr, poses, fs, kind="gyr", name=name)
    check_static_poses(acc, poses, fs, kind="acc", name=name)
    check_pose_precision(centred, poses, fs, name=name)
    full = ferraris_accel(poses, input_units=acc_units)
    chosen = six_position_accel(poses, input_units=acc_units) if method == "paper" else full
    return SixPosition(
        acc=replace(chosen, bias=chosen.bias + centre),
        acc_directions=replace(full, bias=full.bias + centre),
        offset=gyro_offset(poses),
        poses={label: _shift(segment, centre) for label, segment in poses.items()},
        static=tuple(_shift(segment, centre) for segment in static),
        acc_units=acc_units,
        gyr_units=gyr_units,
        fs_hz=fs,
        method=method,
    )


def _check_six_position_saturation(raw, point: str, poses: Mapping[str, tuple[int, int]], static, name: str) -> None:
    """:func:`check_saturation_spans` over what the six-position fit uses: the poses and the static segments (both
    sensors), and the moves between consecutive static segments (the gyro, integrated by the gravity matching).
    """
    spans = [(f"pose {label}", start, stop) for label, (start, stop) in poses.items()]
    spans += [(f"the static segment near {s.nearest_pose}", s.start, s.stop) for s in static]
    ordered = sorted(static, key=lambda s: s.start)
    moves = [
        (f"the move from {a.nearest_pose} to {b.nearest_pose}", a.stop, b.start)
        for a, b in zip(ordered[:-1], ordered[1:], strict=False)
        if b.start > a.stop
    ]
    check_saturation_spans(raw, point, "acc", spans, name=name)
    check_saturation_spans(raw, point, "gyr", spans + moves, name=name)


def gyro_calibration(sixpos, turntable_runs: Sequence[TurntableMeasurement], found: SixPosition) -> SensorCalibration:
    """The gyro: offset (eq. 20), eq. 25 sensitivities of the turntable axes, gravity matching for the others.

    With ``found.method == "misalignment"`` the result is expressed in the Ferraris accelerometer's (housing)
    frame: ``matrix = F diag(scale)`` with ``F`` the rotation between the gyro axes and that frame fitted with the
    gravity matching, so that both sensors of the calibrated recording share one frame. Otherwise it is diagonal,
    in the gyro's own axes (as the paper's per-axis accelerometer model is in the accelerometer's).

    Parameters
    ----------
    sixpos : Recording
        The raw six-position recording.
    turntable_runs : sequence of TurntableMeasurement
        The unit's turntable runs (:func:`measure_turntable_run`), possibly none.
    found : SixPosition
        :func:`six_position` of the same recording.
    """
    sixpos = prepare_recording(sixpos)
    point = only_point(sixpos)
    gyr = sixpos.vectors(point, "gyr").astype(np.float64)
    offset, gyr_units = found.offset, found.gyr_units
    by_axis: dict[int, list[TurntableMeasurement]] = {}
    for run in turntable_runs:
        by_axis.setdefault(run.axis, []).append(run)
    fixed = {axis: float(np.mean([r.sensitivity for r in runs])) for axis, runs in by_axis.items()}
    residuals = {
        "offset_standard_error": offset.standard_error.tolist(),
        "offset_spread_over_poses": offset.spread.tolist(),
        "offset_units": gyr_units,
        "offset_n_samples": offset.n_samples,
    }
    frame = np.eye(3)
    if len(fixed) < 3:
        try:
            nominal = unit_factor("gyr", gyr_units)
            matched = gravity_matching_gyro(
                gyr,
                sixpos.fs_hz,
                found.static,
                found.acc_directions,
                bias=offset.offset,
                fixed_sensitivity=fixed,
                input_units=gyr_units,
                initial_si_per_unit=nominal,
                express_in_accelerometer_frame=found.method == "misalignment",
            )
        except CalibrationError as exc:
            raise CalibrationError(
                f"gyro axes {', '.join(AXES[a] for a in range(3) if a not in fixed)} have no "
                f"turntable run and the six-position moves do not calibrate them: {exc}"
            ) from None
        scale = 1.0 / matched.sensitivity
        if matched.model == "misalignment":
            frame = matched.matrix @ np.diag(1.0 / scale)
        residuals.update(matched.residuals)
        moved = [AXES[a] for a in range(3) if a not in fixed]
        method = (
            f"offset paper eq. 20; scale of axis {', '.join(moved)} by gravity matching over the "
            f"six-position moves (Tedaldi et al. 2014, beyond the paper: no turntable run about "
            f"{'it' if len(moved) == 1 else 'them'})"
        )
    else:
        scale = np.zeros(3)
        method = "offset paper eq. 20"
    for axis, sensitivity in fixed.items():
        scale[axis] = 1.0 / sensitivity
    turned = sorted({r.axis for r in turntable_runs if r.kind == "turntable"})
    by_hand = sorted({r.axis for r in turntable_runs if r.kind == "turn360"})
    if turned:
        method += (
            f"; scale of axis {', '.join(AXES[a] for a in turned)} from turntable runs, paper eq. 25 "
            f"(each run's offset from its own rests)"
        )
    if by_hand:
        method += (
            f"; scale of axis {', '.join(AXES[a] for a in by_hand)} from 360 deg turns on a table (rate "
            f"integrated over the turn = 2 pi, offset from the rests around it)"
        )
    if fixed:
        residuals["turntable_sensitivity_per_radps"] = {
            r.label: r.sensitivity for runs in by_axis.values() for r in runs
        }
    if found.method == "misalignment" and len(fixed) < 3:
        sensor = SensorCalibration(
            kind="gyr",
            model="misalignment",
            input_units=gyr_units,
            output_units="rad/s",
            method=method + "; expressed in the Ferraris accelerometer's frame by the rotation "
            "fitted with the gravity matching",
            matrix=frame @ np.diag(scale),
            bias=offset.offset,
            residuals=residuals,
        )
    else:
        sensor = diagonal_sensor("gyr", scale, offset.offset, input_units=gyr_units, method=method, residuals=residuals)
    if turntable_runs:
        rates = {r.label: float(np.linalg.norm(sensor.apply(r.spin_mean))) for r in turntable_runs}
        sensor = replace(
            sensor,
            residuals={
                **sensor.residuals,
                "turntable_rate_radps": rates,
                "turntable_nominal_rate_radps": {r.label: r.rate_radps for r in turntable_runs},
            },
        )
    return sensor


def magnetometer_calibration(recording) -> SensorCalibration:
    """Hard and soft iron by an ellipsoid fit over a magnetometer calibration recording, output |B| = 1.

    The ellipsoid's symmetric transform cannot reverse an axis, so each axis's sign comes from the poses that
    point it north and south (events ``mag_<axis>_north`` / ``mag_<axis>_south``): pointing north, the
    calibrated axis must read the positive horizontal field. Residuals (``a.u.``): the field-norm errors over the
    tumble (events ``tumble``; all samples without them) and, beside them, those of the diagonal (axis-aligned)
    model fitted to the same samples, the model of the paper's eq. 23-24.
    """
    point = only_point(recording)
    mag = recording.vectors(point, "mag").astype(np.float64)
    units = raw_units_of(recording, point, "mag")
    finite = np.all(np.isfinite(mag), axis=1)
    if finite.sum() < 10:
        raise CalibrationError(f"recording '{recording.tracksys}': fewer than 10 finite magnetometer samples")
    fit = fit_ellipsoid(mag[finite])
    signs = np.ones(3)
    notes = []
    for axis, name in enumerate(AXES):
        north = event_mask(recording, lambda t, n=name: t == f"mag_{n}_north") & finite
        south = event_mask(recording, lambda t, n=name: t == f"mag_{n}_south") & finite
        if north.sum() == 0 or south.sum() == 0:
            notes.append(f"axis {name}: no mag_{name}_north/south poses, its sign is assumed as wired")
            continue
        reading = (fit.transform @ (mag[north].mean(axis=0) - fit.center))[axis] - (
            fit.transform @ (mag[south].mean(axis=0) - fit.center)
        )[axis]
        if reading < 0:
            signs[axis] = -1.0
    tumble = event_mask(recording, lambda t: t == "tumble") & finite
    evaluate = tumble if tumble.sum() >= 10 else finite
    matrix = np.diag(signs) @ fit.transform
    reversed_axes = [AXES[a] for a in range(3) if signs[a] < 0]
    method = (
        f"ellipsoid fit (Li and Griffiths 2004) to {int(finite.sum())} samples, hard and soft iron, "
        f"normalised to |B| = 1"
        + (
            f"; raw axis {', '.join(reversed_axes)} reads against the field and is reversed (found from the "
            f"north/south poses)"
            if reversed_axes
            else ""
        )
    )
    sensor = SensorCalibration(
        kind="mag",
        model="ellipsoid",
        method=method,
        matrix=matrix,
        bias=fit.center,
        input_units=units,
        output_units="a.u.",
    )
    diagonal = magnetometer_axis_aligned(mag[finite], input_units=units)
    residuals = {f"{key}": value for key, value in field_norm_errors(sensor.apply(mag[evaluate])).items()}
    residuals.update(
        {f"diagonal_model_{key}": value for key, value in field_norm_errors(diagonal.apply(mag[evaluate])).items()}
    )
    residuals.update(
        {
            "evaluated_on": "tumble" if evaluate is tumble else "all samples",
            "n_evaluated": int(evaluate.sum()),
            "axis_signs": signs.tolist(),
            "notes": notes,
            "radii_input_units": fit.radii.tolist(),
        }
    )
    return replace(sensor, residuals=residuals)


def calibrate_unit(
    sixpos,
    *,
    turntable: Iterable = (),
    magcal=None,
    method: str = "paper",
    device_id: str | None = None,
    date: str | None = None,
    source_recording: str | None = None,
    turn360: Iterable = (),
) -> Calibration:
    """The calibration of one device from its six-position, turntable and magnetometer recordings.

    Parameters
    ----------
    sixpos : Recording
        The raw six-position recording (accelerometer, gyro offset, gyro scale of axes without a turntable run).
    turntable : iterable of Recording or (label, Recording)
        Raw turntable runs of the same unit (eq. 25 on the axis along the spin).
    magcal : Recording, optional
        Raw magnetometer calibration recording. Without it a magnetometer in raw units is left uncalibrated
        (no ``mag`` sensor in the calibration) and the calibration's warnings say so
        (:data:`MAG_UNCALIBRATED_WARNING`).
    method : {"paper", "misalignment"}
        Accelerometer model: eq. 17-19 (diagonal) or Ferraris (3 x 3). The gyro is diagonal either way (the
        six-position moves cannot determine its cross-axis terms); the magnetometer is an ellipsoid either way.
    device_id : str, optional
        Default: the six-position recording's (:func:`device_id_of`).
    date : str, optional
        ISO date of the calibration; default today.
    source_recording : str, optional
        File name of the six-position recording, for the file's provenance.
    turn360 : iterable of Recording or (label, Recording)
        Raw recordings of 360 deg turns on a table (:func:`measure_turn360`): the gyro scale of the vertical axis.

    Returns
    -------
    Calibration
    """
    device_id = device_id or device_id_of(sixpos.meta, sixpos.tracksys)
    sixpos_name = recording_name(sixpos, source_recording)
    turntable, turn360 = list(turntable), list(turn360)
    # Every recording's raw units must be those of the six-position recording, before anything is computed.
    for what, items in (("turntable run", turntable), ("360 deg turn", turn360)):
        for item in items:
            label, recording = item if isinstance(item, tuple) else (None, item)
            if device_id_of(recording.meta, recording.tracksys) != device_id:
                raise CalibrationError(
                    f"{what} '{label or recording.tracksys}' is from device "
                    f"{device_id_of(recording.meta, recording.tracksys)!r}, not {device_id!r}"
                )
            check_same_units(sixpos, sixpos_name, recording, recording_name(recording, label), ("gyr",))
    if magcal is not None:
        if device_id_of(magcal.meta, magcal.tracksys) != device_id:
            raise CalibrationError(
                f"magnetometer recording '{magcal.tracksys}' is from device "
                f"{device_id_of(magcal.meta, magcal.tracksys)!r}, not {device_id!r}"
            )
        check_same_units(sixpos, sixpos_name, magcal, recording_name(magcal), ("mag",))
    found = six_position(sixpos, method=method, name=sixpos_name)
    runs = []
    for item in turntable:
        label, recording = item if isinstance(item, tuple) else (None, item)
        if device_id_of(recording.meta, recording.tracksys) != device_id:
            raise CalibrationError(
                f"turntable run '{label or recording.tracksys}' is from device "
                f"{device_id_of(recording.meta, recording.tracksys)!r}, not {device_id!r}"
            )
        runs.append(measure_turntable_run(recording, label=label))
    for item in turn360:
        label, recording = item if isinstance(item, tuple) else (None, item)
        if device_id_of(recording.meta, recording.tracksys) != device_id:
            raise CalibrationError(
                f"360 deg turn '{label or recording.tracksys}' is from device "
                f"{device_id_of(recording.meta, recording.tracksys)!r}, not {device_id!r}"
            )
        runs.extend(measure_turn360(recording, label=label))
    sensors = {"acc": found.acc, "gyr": gyro_calibration(sixpos, runs, found)}
    point = only_point(sixpos)
    has_raw_mag = f"{point}_mag_x" in sixpos.samples.columns and raw_units_of(sixpos, point, "mag") not in ("a.u.",)
    if magcal is not None:
        if device_id_of(magcal.meta, magcal.tracksys) != device_id:
            raise CalibrationError(
                f"magnetometer recording '{magcal.tracksys}' is from device "
                f"{device_id_of(magcal.meta, magcal.tracksys)!r}, not {device_id!r}"
            )
        sensors["mag"] = magnetometer_calibration(magcal)
    model = str(sixpos.meta.get("ManufacturersModelName") or sixpos.info.get("device", ""))
    segments = {label: (s.start, s.stop) for label, s in found.poses.items()}
    warnings = tuple(sensors["mag"].residuals.get("notes", ())) if "mag" in sensors else ()
    if "mag" not in sensors and has_raw_mag:
        warnings += (MAG_UNCALIBRATED_WARNING,)
    return Calibration(
        device_id=device_id,
        device_model=model,
        date=date or today(),
        method=method,
        sensors=sensors,
        source_recording=source_recording,
        g_mps2=GRAVITY_MPS2,
        segments=segments,
        warnings=warnings,
    )


def apply_calibration(calibration: Calibration, recording):
    """A raw recording of the device in SI units: decoded (:func:`prepare_recording`), then calibrated.

    The channel descriptions of the converted channels say what was done; ``meta["limbkit"]["device_id"]`` is
    set from :func:`device_id_of` when the sidecar has none.
    """
    meta = copy.deepcopy(recording.meta)
    meta.setdefault("limbkit", {}).setdefault("device_id", device_id_of(recording.meta, recording.tracksys))
    prepared = prepare_recording(replace(recording, meta=meta))
    uncalibrated = uncalibrated_kinds(calibration, prepared)
    # Only a magnetometer may stay raw (no magnetometer recording); any other raw sensor is refused by apply().
    calibrated = calibration.apply(prepared, allow_partial=uncalibrated == ["mag"])
    return describe_calibration(calibration, recording, calibrated, uncalibrated)


def describe_calibration(calibration: Calibration, raw_recording, calibrated, uncalibrated: Sequence[str]):
    """``calibrated`` with its channel descriptions and sidecar saying which calibration made it from ``raw_recording``.

    Each converted channel's description names the calibration (and a factory calibration's source) and the
    channel's raw unit; a magnetometer left raw (``uncalibrated``) is described as NOT calibrated and listed in
    ``limbkit.uncalibrated_sensors``; ``limbkit.calibration_file`` names the file in the derivative.
    """
    factory = calibration.method == FACTORY_METHOD
    channels = calibrated.channels.copy()
    if "description" in channels.columns:
        table = raw_recording.channels
        raws = table["raw_units"].tolist() if "raw_units" in table.columns else ["n/a"] * len(table)
        raw_units = {
            name: raw if raw != "n/a" else units
            for name, units, raw in zip(table["name"], table["units"], raws, strict=False)
        }
        column = channels.columns.get_loc("description")
        for row, (name, kind_type) in enumerate(zip(channels["name"], channels["type"], strict=False)):
            kind = str(name).split("_")[1] if str(name).count("_") >= 2 else ""
            if kind in calibration.sensors and kind_type in ("ACCEL", "GYRO", "MAGN"):
                units = channels.iloc[row, channels.columns.get_loc("units")]
                factory_source = calibration.sensors[kind].method[len("factory calibration: ") :]
                source = f"the device's factory calibration, {factory_source}; " if factory else ""
                channels.iloc[row, column] = (
                    f"calibrated to {units} by limbkit ({source}calibration "
                    f"{calibration.calibration_id}) from: {channels.iloc[row, column]} "
                    f"[{raw_units.get(name, 'n/a')}]"
                )
            elif kind in uncalibrated and kind_type == "MAGN":
                channels.iloc[row, column] = (
                    f"NOT calibrated (no magnetometer calibration recording; raw "
                    f"{raw_units.get(name, 'n/a')}): {channels.iloc[row, column]}"
                )
    calibrated = replace(calibrated, channels=channels)
    if factory:
        calibrated.meta["limbkit"]["calibration_source"] = "factory"
    if uncalibrated:
        calibrated.meta["limbkit"]["uncalibrated_sensors"] = {
            kind: "no magnetometer calibration recording: channels left in raw device units" for kind in uncalibrated
        }
    calibrated.meta["limbkit"]["calibration_file"] = f"{CALIBRATION_FOLDER}/{calibration_file_name(calibration)}"
    return calibrated


def uncalibrated_kinds(calibration: Calibration, recording) -> list[str]:
    """Sensor kinds (``acc``, ``gyr``, ``mag``) with raw-unit channels in ``recording`` that ``calibration`` lacks."""
    channels = recording.channels
    if "raw_units" not in channels.columns:
        return []
    kinds = []
    for name, kind_type, units, raw in zip(
        channels["name"], channels["type"], channels["units"], channels["raw_units"], strict=False
    ):
        kind = str(name).split("_")[1] if str(name).count("_") >= 2 else ""
        if (
            kind_type in ("ACCEL", "GYRO", "MAGN")
            and units == "n/a"
            and raw != "n/a"
            and kind not in calibration.sensors
            and kind not in kinds
        ):
            kinds.append(kind)
    return kinds


def calibration_file_name(calibration: Calibration | str) -> str:
    """``<device id with only letters and digits>.json``."""
    device_id = calibration.device_id if isinstance(calibration, Calibration) else str(calibration)
    return (re.sub(r"[^0-9A-Za-z]+", "", device_id) or "device") + ".json"


def gyro_offset_check(recording) -> dict:
    """The static gyro offset (eq. 20) and face |acc| of a factory-calibrated device's six-position recording.

    A check only: it is the turn-on bias of that power-up (for the MTx up to about 1 deg/s, its bias stability),
    which changes at every power-up, so it is reported and not applied.
    """
    point = only_point(recording)
    gyr = recording.vectors(point, "gyr").astype(np.float64)
    acc = recording.vectors(point, "acc").astype(np.float64)
    ranges = ranges_from_events(recording.events, recording.fs_hz, time=recording.time)
    poses = six_position_segments(gyr, acc, recording.fs_hz, ranges={p: ranges[p] for p in POSES})
    offset = gyro_offset(poses)
    norms = {pose: float(np.linalg.norm(s.mean_acc)) for pose, s in poses.items()}
    return {
        "gyro_offset_radps": offset.offset.tolist(),
        "gyro_offset_deg_s": np.degrees(offset.offset).tolist(),
        "gyro_offset_standard_error_radps": offset.standard_error.tolist(),
        "face_norm_mps2": norms,
        "face_norm_max_error_mps2": max(abs(n - GRAVITY_MPS2) for n in norms.values()),
        "applied": False,
    }
