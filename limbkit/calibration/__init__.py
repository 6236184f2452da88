"""Calibration of low-cost IMUs: raw device output to SI units (paper Sec. IV.A and beyond).

Functions take numpy arrays (``(N, 3)`` samples in the device's raw units) and return small frozen dataclasses;
every sensor calibration has the form ``si = matrix @ (raw - bias)`` (:class:`SensorCalibration`), and the
calibration of one device (:class:`Calibration`) is a versioned JSON file that converts a raw
:class:`~limbkit.recording.Recording` of that device, and only of that device, to SI units.

Static poses and turns (:mod:`~limbkit.calibration.segments`)
    :func:`detect_static_segments`, :func:`six_position_segments`, :func:`turn_segments`,
    :func:`ranges_from_section_list` (imucal's ``*_list.json``), :func:`ranges_from_events` (BIDS events).
The paper's method, one function per equation (:mod:`~limbkit.calibration.paper`)
    eq. 17 :func:`adc_to_range_units` / :func:`apply_scale_offset`, eq. 18 :func:`accel_scale_factor`, eq. 19
    :func:`accel_offset` (physically consistent; :func:`accel_offset_as_printed` for comparison), together
    :func:`six_position_accel`; eq. 20 :func:`gyro_offset` and :func:`rest_gyro_offset` (the gyro offset of the
    day from a recording's initial rest); eq. 21 :func:`normalise_field`, eq. 22
    :func:`field_components`, eq. 23 :func:`magnetometer_scale_factor`, eq. 24 :func:`magnetometer_offset`,
    together :func:`magnetometer_scale_offset`; eq. 25 :func:`turntable_gyro_scale` with
    :func:`turntable_rate_radps`, :func:`turntable_run`, :func:`turntable_gyro_calibration`, and the
    reference check :func:`check_turntable_rate`.
Beyond the paper (:mod:`~limbkit.calibration.extended`)
    :func:`ferraris_accel`, :func:`ferraris_gyro` (3 x 3 with misalignment), :func:`fit_accel_static_poses`,
    :func:`known_angle_gyro_scale` (360 deg hand turn), :func:`fit_ellipsoid` / :func:`magnetometer_ellipsoid`
    (hard + soft iron), :func:`magnetometer_axis_aligned`, :func:`field_norm_errors`.
All at once from arrays (:mod:`~limbkit.calibration.pipeline`)
    :func:`calibrate_imu`, :func:`calibrate_from_segments`.
One device unit from its raw recordings (:mod:`~limbkit.calibration.unit`)
    :func:`~limbkit.calibration.unit.calibrate_unit` computes a unit's :class:`Calibration` from its six-position,
    turntable, 360 deg turn and magnetometer recordings; :func:`~limbkit.calibration.unit.apply_calibration` (or
    :meth:`Calibration.apply`) converts a raw recording of the unit, MotionPlus range flags decoded first
    (:mod:`~limbkit.calibration.raw_channels`). Turntable runs and table turns are measured in
    :mod:`~limbkit.calibration.turntable`, what the data must be checked in :mod:`~limbkit.calibration.data_checks`.
    The dataset driver (``limbkit calibrate``) is :mod:`limbkit.pipeline.calibrate`.
"""

from limbkit.calibration._common import (
    OUTPUT_UNITS,
    UNIT_TO_SI,
    CalibrationError,
    CalibrationWarning,
    unit_factor,
)
from limbkit.calibration.extended import (
    EllipsoidFit,
    compare_magnetometer_models,
    ferraris_accel,
    ferraris_gyro,
    field_norm_errors,
    fit_accel_static_poses,
    fit_ellipsoid,
    known_angle_gyro_scale,
    magnetometer_axis_aligned,
    magnetometer_ellipsoid,
    turn_angle_residuals,
    turn_integrals,
)
from limbkit.calibration.model import (
    MODEL_EQUATION,
    SCHEMA_NAME,
    SCHEMA_VERSION,
    SENSOR_MODELS,
    Calibration,
    SensorCalibration,
    diagonal_sensor,
)
from limbkit.calibration.paper import (
    GyroOffset,
    TurntableRateCheck,
    TurntableRun,
    accel_offset,
    accel_offset_as_printed,
    accel_scale_factor,
    adc_to_range_units,
    apply_scale_offset,
    check_turntable_rate,
    face_extremes,
    face_norm_residuals,
    field_components,
    gyro_offset,
    magnetometer_offset,
    magnetometer_scale_factor,
    magnetometer_scale_offset,
    mean_rate_radps,
    normalise_field,
    rest_gyro_offset,
    six_position_accel,
    turntable_gyro_calibration,
    turntable_gyro_scale,
    turntable_rate_radps,
    turntable_run,
)
from limbkit.calibration.pipeline import (
    METHODS,
    calibrate_from_segments,
    calibrate_imu,
)
from limbkit.calibration.raw_channels import raw_units_of
from limbkit.calibration.segments import (
    IMUCAL_SECTION_NAMES,
    POSES,
    TURNS,
    Segment,
    StaticMask,
    detect_static_segments,
    label_from_name,
    moving_std,
    ranges_from_events,
    ranges_from_section_list,
    segment_halves,
    six_position_segments,
    static_mask,
    summarise_segment,
    turn_segments,
)

__all__ = [
    "IMUCAL_SECTION_NAMES",
    "METHODS",
    "MODEL_EQUATION",
    "OUTPUT_UNITS",
    "POSES",
    "SCHEMA_NAME",
    "SCHEMA_VERSION",
    "SENSOR_MODELS",
    "TURNS",
    "UNIT_TO_SI",
    "Calibration",
    "CalibrationError",
    "CalibrationWarning",
    "EllipsoidFit",
    "GyroOffset",
    "Segment",
    "SensorCalibration",
    "StaticMask",
    "TurntableRateCheck",
    "TurntableRun",
    "accel_offset",
    "accel_offset_as_printed",
    "accel_scale_factor",
    "adc_to_range_units",
    "apply_scale_offset",
    "calibrate_from_segments",
    "calibrate_imu",
    "check_turntable_rate",
    "compare_magnetometer_models",
    "detect_static_segments",
    "diagonal_sensor",
    "face_extremes",
    "face_norm_residuals",
    "ferraris_accel",
    "ferraris_gyro",
    "field_components",
    "field_norm_errors",
    "fit_accel_static_poses",
    "fit_ellipsoid",
    "gyro_offset",
    "known_angle_gyro_scale",
    "label_from_name",
    "magnetometer_axis_aligned",
    "magnetometer_ellipsoid",
    "magnetometer_offset",
    "magnetometer_scale_factor",
    "magnetometer_scale_offset",
    "mean_rate_radps",
    "moving_std",
    "normalise_field",
    "ranges_from_events",
    "ranges_from_section_list",
    "raw_units_of",
    "rest_gyro_offset",
    "segment_halves",
    "six_position_accel",
    "six_position_segments",
    "static_mask",
    "summarise_segment",
    "turn_angle_residuals",
    "turn_integrals",
    "turn_segments",
    "turntable_gyro_calibration",
    "turntable_gyro_scale",
    "turntable_rate_radps",
    "turntable_run",
    "unit_factor",
]
