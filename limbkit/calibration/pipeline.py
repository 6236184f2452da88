"""One call from the raw samples of a calibration recording to a :class:`~limbkit.calibration.Calibration`.

:func:`calibrate_imu` finds (or takes) the six faces and the three turns, then computes the accelerometer and
gyro calibration by the paper's method (``method="paper"``: eq. 17-20, gyro scale from turntable runs by eq. 25
or from the turns) or with cross-axis misalignment (``method="misalignment"``: Ferraris 3 x 3 models).
:func:`calibrate_from_segments` does the second half on segments already chosen (e.g. the first half of every
face, for an out-of-sample check). The calibration of a device unit from its raw recordings is
:func:`limbkit.calibration.unit.calibrate_unit`.
"""

from __future__ import annotations

import math
import warnings as _warnings
from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np

from limbkit.calibration._common import (
    CalibrationError,
    CalibrationWarning,
    as_vectors,
    check_fs,
    nan_rows,
    unit_factor,
)
from limbkit.calibration.extended import (
    ferraris_accel,
    ferraris_gyro,
    known_angle_gyro_scale,
    turn_angle_residuals,
)
from limbkit.calibration.model import Calibration, diagonal_sensor, today
from limbkit.calibration.paper import TurntableRun, gyro_offset, six_position_accel, turntable_gyro_calibration
from limbkit.calibration.segments import (
    TURNS,
    Segment,
    detect_static_segments,
    six_position_segments,
    turn_segments,
)
from limbkit.frames import GRAVITY_MPS2

METHODS = ("paper", "misalignment")


def calibrate_from_segments(
    poses: Mapping[str, Segment],
    fs_hz: float,
    *,
    device_id: str,
    turns: Mapping[str, Segment] | None = None,
    turntable: Sequence[TurntableRun] | None = None,
    method: str = "paper",
    acc_units: str = "count",
    gyr_units: str = "count",
    gyr_si_per_unit: float | None = None,
    turn_angle_rad: float = 2.0 * math.pi,
    turn_sign=None,
    g_mps2: float = GRAVITY_MPS2,
    device_model: str = "",
    date: str | None = None,
    source_recording: str | None = None,
    warnings: Sequence[str] = (),
) -> Calibration:
    """Accelerometer and gyro calibration from the six faces (and turns or turntable runs).

    Parameters
    ----------
    poses : dict
        The six faces (:data:`~limbkit.calibration.POSES`) as Segments.
    fs_hz : float
        Sampling frequency (Hz).
    device_id : str
        Serial number or Bluetooth address of the device.
    turns : dict, optional
        ``x_rot``, ``y_rot``, ``z_rot`` -> Segment: turns through ``turn_angle_rad``.
    turntable : sequence of TurntableRun, optional
        Turntable runs covering every axis (paper eq. 25; ``method="paper"`` only).
    method : {"paper", "misalignment"}
        ``paper``: accelerometer eq. 17-19 (diagonal), gyro offset eq. 20, gyro scale from the turntable
        (eq. 25) or, without one, from the turns per axis. ``misalignment``: Ferraris 3 x 3 accelerometer from
        the faces and 3 x 3 gyro from the turns, gyro bias by eq. 20.
    acc_units, gyr_units : str
        Units of the raw values (``count``, or a physical unit such as ``m/s^2`` or ``deg/s`` for an
        uncalibrated sensor that reports them).
    gyr_si_per_unit : float, optional
        Nominal rad/s per gyro unit, for raw counts when neither turns nor a turntable give the scale.
    turn_angle_rad, turn_sign
        Angle and direction of the turns (see :func:`~limbkit.calibration.ferraris_gyro`).
    g_mps2 : float
        The specific force of a static pose.
    device_model, date, source_recording
        Provenance for the file (``date`` defaults to today).
    warnings : sequence of str
        Warnings to keep with the result (e.g. from detection).

    Returns
    -------
    Calibration
        With sensors ``acc`` and ``gyr``.
    """
    fs = check_fs(fs_hz)
    if method not in METHODS:
        raise CalibrationError(f"method must be one of {METHODS}, got {method!r}")
    notes = list(warnings)
    for segment in list(poses.values()) + list((turns or {}).values()):
        notes.extend(segment.warnings)
    if method == "paper":
        acc = six_position_accel(poses, g_mps2=g_mps2, input_units=acc_units)
    else:
        acc = ferraris_accel(poses, g_mps2=g_mps2, input_units=acc_units)
    offset = gyro_offset(poses)
    nominal = gyr_si_per_unit if gyr_si_per_unit is not None else unit_factor("gyr", gyr_units)
    if turntable and method == "misalignment":
        raise CalibrationError(
            "turntable runs give per-axis gyro scales (eq. 25): use method='paper', or turns for the misalignment model"
        )
    if turntable:
        gyr = turntable_gyro_calibration(turntable, offset.offset, input_units=gyr_units)
    elif turns:
        calibrate = ferraris_gyro if method == "misalignment" else known_angle_gyro_scale
        gyr = calibrate(turns, fs, offset.offset, angle_rad=turn_angle_rad, turn_sign=turn_sign, input_units=gyr_units)
    elif nominal is not None:
        gyr = diagonal_sensor(
            "gyr",
            np.full(3, nominal),
            offset.offset,
            input_units=gyr_units,
            method=f"offset from static phases, paper eq. 20; nominal scale {nominal:.6g} "
            f"rad/s per {gyr_units} (scale not calibrated)",
        )
        notes.append(
            "gyroscope scale not calibrated: no turns or turntable runs, so the nominal scale of "
            f"'{gyr_units}' is used and only the offset (eq. 20) is calibrated"
        )
    else:
        raise CalibrationError(
            f"the gyroscope in '{gyr_units}' has no known scale: give turns about each axis, turntable runs, "
            f"or a nominal gyr_si_per_unit"
        )
    residuals = dict(gyr.residuals)
    residuals.update(
        {
            "offset_standard_error": offset.standard_error.tolist(),
            "offset_spread_over_poses": offset.spread.tolist(),
            "offset_units": gyr_units,
            "offset_n_samples": offset.n_samples,
        }
    )
    if turns and "turn_angle_deg" not in residuals:
        residuals.update(turn_angle_residuals(gyr, turns, fs, turn_angle_rad))
    gyr = replace(
        gyr, method=gyr.method + ("; offset paper eq. 20" if "eq. 20" not in gyr.method else ""), residuals=residuals
    )
    segments = {label: (s.start, s.stop) for label, s in poses.items()}
    segments.update({label: (s.start, s.stop) for label, s in (turns or {}).items()})
    result = Calibration(
        device_id=device_id,
        device_model=device_model,
        date=date or today(),
        method=method,
        sensors={"acc": acc, "gyr": gyr},
        source_recording=source_recording,
        g_mps2=g_mps2,
        segments=segments,
        warnings=tuple(dict.fromkeys(notes)),
    )
    for note in result.warnings:
        _warnings.warn(note, CalibrationWarning, stacklevel=2)
    return result


def calibrate_imu(
    gyr,
    acc,
    fs_hz: float,
    *,
    device_id: str,
    method: str = "paper",
    acc_units: str = "count",
    gyr_units: str = "count",
    ranges: Mapping[str, tuple[int, int]] | None = None,
    turns: bool | None = None,
    turntable: Sequence[TurntableRun] | None = None,
    turn_angle_rad: float = 2.0 * math.pi,
    turn_sign=None,
    gyr_si_per_unit: float | None = None,
    g_mps2: float = GRAVITY_MPS2,
    acc_saturation=None,
    gyr_saturation=None,
    nan_policy: str = "raise",
    max_tilt_deg: float = 20.0,
    device_model: str = "",
    date: str | None = None,
    source_recording: str | None = None,
    **detect_options,
) -> Calibration:
    """Calibrate an IMU's accelerometer and gyro from one raw six-position (+ turns) recording.

    Parameters
    ----------
    gyr, acc : array_like, shape (N, 3)
        Raw gyro and accelerometer samples of the calibration recording.
    fs_hz : float
        Sampling frequency (Hz).
    device_id : str
        Serial number or Bluetooth address.
    method : {"paper", "misalignment"}
        See :func:`calibrate_from_segments`.
    acc_units, gyr_units : str
        Raw units.
    ranges : dict, optional
        Explicit sample ranges ``label -> (start, stop)`` for the poses (and turns), e.g. from
        :func:`~limbkit.calibration.ranges_from_section_list`; without them everything is detected.
    turns : bool, optional
        True: turns are required; False: not used; None (default): used when the ranges contain them or,
        without ranges, when detection finds all three (otherwise a warning says the gyro scale was not
        calibrated from turns).
    turntable : sequence of TurntableRun, optional
        Turntable runs for eq. 25 (``method="paper"``).
    turn_angle_rad, turn_sign, gyr_si_per_unit, g_mps2
        See :func:`calibrate_from_segments`.
    acc_saturation, gyr_saturation : float or (3,), optional
        Saturation limits (raw units): a pose or turn that reaches one is refused.
    nan_policy : {"raise", "omit"}
        NaN samples in an explicit pose range: refuse, or leave out with a warning in the result. Automatic
        detection never puts a NaN sample in a segment; how many there were is reported as a warning.
    max_tilt_deg : float
        Largest tilt of a face from its axis.
    device_model, date, source_recording
        Provenance.
    **detect_options
        Passed to :func:`~limbkit.calibration.detect_static_segments` (``window_s``, ``min_duration_s``,
        thresholds).

    Returns
    -------
    Calibration
    """
    fs = check_fs(fs_hz)
    gyr = as_vectors(gyr, "gyr")
    acc = as_vectors(acc, "acc")
    if len(gyr) != len(acc):
        raise CalibrationError(f"gyr has {len(gyr)} samples but acc has {len(acc)}; they must be simultaneous")
    notes: list[str] = []
    checks = dict(acc_saturation=acc_saturation, gyr_saturation=gyr_saturation)
    nominal = gyr_si_per_unit if gyr_si_per_unit is not None else unit_factor("gyr", gyr_units)
    if ranges is not None:
        poses = six_position_segments(
            gyr, acc, fs, ranges=ranges, max_tilt_deg=max_tilt_deg, nan_policy=nan_policy, **checks
        )
        has_turns = all(turn in ranges for turn in TURNS)
        if turns and not has_turns:
            missing = [turn for turn in TURNS if turn not in ranges]
            raise CalibrationError(f"turn(s) {', '.join(missing)} missing from the given sample ranges")
        found_turns = (
            turn_segments(gyr, acc, fs, ranges=ranges, gyr_saturation=gyr_saturation)
            if has_turns and turns is not False
            else None
        )
    else:
        n_bad = len(np.union1d(nan_rows(gyr), nan_rows(acc)))
        if n_bad:
            notes.append(f"{n_bad} sample(s) with NaN were excluded from static detection")
        static = detect_static_segments(gyr, acc, fs, max_tilt_deg=max_tilt_deg, **detect_options)
        poses = six_position_segments(
            gyr, acc, fs, segments=static, max_tilt_deg=max_tilt_deg, nan_policy=nan_policy, **checks
        )
        found_turns = None
        if turns is not False:
            bias = gyro_offset(poses).offset
            try:
                found_turns = turn_segments(
                    gyr,
                    acc,
                    fs,
                    static=static,
                    gyr_bias=bias,
                    angle_rad=turn_angle_rad,
                    gyr_si_per_unit=nominal,
                    gyr_saturation=gyr_saturation,
                )
            except CalibrationError as exc:
                if turns:
                    raise
                if "saturation" in str(exc):
                    raise
                notes.append(f"no turns used: {exc}")
    return calibrate_from_segments(
        poses,
        fs,
        device_id=device_id,
        turns=found_turns,
        turntable=turntable,
        method=method,
        acc_units=acc_units,
        gyr_units=gyr_units,
        gyr_si_per_unit=gyr_si_per_unit,
        turn_angle_rad=turn_angle_rad,
        turn_sign=turn_sign,
        g_mps2=g_mps2,
        device_model=device_model,
        date=date,
        source_recording=source_recording,
        warnings=notes,
    )
