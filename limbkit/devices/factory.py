"""A device's own factory calibration, decoded from what its sidecar keeps, as a
:class:`~limbkit.calibration.Calibration`: the fallback of ``limbkit calibrate`` for a unit that has no
calibration session, and the nominal units of ``limbkit record``'s protocol guide.

What ``limbkit record`` keeps of each device under ``limbkit.device_info`` in the ``*_motion.json`` sidecar:

* **PS Move** (``calibration_blob``, hex; :func:`limbkit.devices.psmove.decode_calibration_blob`): the
  accelerometer readings in six factory poses give per axis the readings at -1 g and +1 g, hence a diagonal
  scale and offset (psmoveapi's ``psmove_calibration_map_accelerometer``); the gyro references give the gain
  (ZCM1: the reading at +80 rpm minus the reading at rest; ZCM2: the span between -90 and +90 rpm). The gyro
  bias is the factory's reading at rest (ZCM1 ``gyro_bias``, ZCM2 drift). psmoveapi subtracts no bias for the
  ZCM1 at run time; limbkit subtracts the factory rest reading, which is nearer the truth than zero. Neither is
  the turn-on bias of a given power-up: expect a residual gyro offset of that size at rest (an orientation filter
  or a rest at the start of a test removes it).
* **Wii Remote** (``accel_calibration_hex``: the 10 EEPROM bytes at 0x0016,
  :func:`limbkit.devices.wiimote.decode_accel_calibration`): the 10-bit readings at 0 g and +1 g per axis,
  ``g = (raw - zero) / (one - zero)``. Both are whole counts, so the scale is known to about 1 count in 100
  (1 %) and the offset to half a count (0.05 m/s^2).
* **Wii MotionPlus** (``motionplus_calibration_hex``: the 32-byte block,
  :func:`limbkit.devices.wiimote.decode_motionplus_calibration`): zero and scale per axis and range. A
  calibrated recording's gyro is first decoded with the Linux ``hid-wiimote`` constants of each sample's range
  (:func:`limbkit.calibration.raw_channels.prepare_recording`); the factory calibration maps that to rad/s with the
  block's *slow* range (the range of every rest and of moderate motion). Where the block's fast range disagrees
  with the kernel's ratio of the two ranges, samples in the fast range (above 440 deg/s) keep that difference.

A magnetometer has no factory calibration on these devices; see :func:`factory_calibration`.

The calibration's ``method`` is :data:`FACTORY_METHOD`, and each sensor's ``method`` says which factory data
it comes from, so a calibrated derivative tells a factory calibration from one measured in a session.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from limbkit.calibration import Calibration, CalibrationError, diagonal_sensor
from limbkit.calibration.unit import FACTORY_METHOD, MAG_UNCALIBRATED_WARNING
from limbkit.devices import psmove, wiimote
from limbkit.devices.errors import DecodeError
from limbkit.frames import GRAVITY_MPS2
from limbkit.recording import RecordingInfo

FACTORY_TOLERANCE_MPS2 = {"psmove": 0.05, "wiimote": 0.25}
"""Largest error of the static |acc| (m/s^2) a factory calibration of each device allows, as stated in the
tests: PS Move (ZCM1/ZCM2): the poses are 16-bit readings of about 5500 counts per g, so the scale is known to
1e-4 and the offset to 1e-3 g; what is left is the accelerometer's drift since the factory and its cross-axis
error, which the diagonal model ignores (0.05 m/s^2 = 0.5 %). Wii Remote (ADXL330): zero and +1 g are whole
10-bit counts (about 100 per g) -- 1 % of scale and 0.05 m/s^2 of offset per axis -- and the ADXL330's cross-axis
sensitivity (up to 1 %) is not in the EEPROM (0.25 m/s^2 = 2.5 %)."""


def _field(meta: Mapping, where: str) -> dict:
    info = RecordingInfo(meta).get("device_info")
    if info is None:
        return {}
    if not isinstance(info, Mapping):
        raise CalibrationError(f"{where}: field limbkit.device_info must be an object, got {type(info).__name__}")
    return dict(info)


def _hex(info: Mapping, key: str, where: str) -> bytes | None:
    value = info.get(key)
    if value in (None, ""):
        return None
    if not isinstance(value, str):
        raise CalibrationError(
            f"{where}: field limbkit.device_info.{key} must be a hex text, got {type(value).__name__}"
        )
    try:
        return bytes.fromhex(value)
    except ValueError:
        raise CalibrationError(
            f"{where}: field limbkit.device_info.{key} is not hexadecimal ({value[:20]!r}...)"
        ) from None


def has_factory_calibration(meta: Mapping, device: str) -> bool:
    """True when the sidecar holds the factory calibration data of a device of kind ``device``."""
    info = RecordingInfo(meta).get("device_info")
    if not isinstance(info, Mapping):
        return False
    if device == "psmove":
        return bool(info.get("calibration_blob"))
    if device == "wiimote":
        return bool(info.get("accel_calibration_hex"))
    return False


def psmove_sensors(meta: Mapping, *, where: str) -> dict:
    """``{"acc", "gyr"}`` SensorCalibrations from a PS Move's calibration blob (module docstring)."""
    info = _field(meta, where)
    blob = _hex(info, "calibration_blob", where)
    if blob is None:
        raise CalibrationError(
            f"{where}: no PS Move factory calibration (field limbkit.device_info.calibration_blob is missing or null)"
        )
    model = info.get("model") if info.get("model") in psmove.MODELS else None
    try:
        data = psmove.decode_calibration_blob(blob, model)
        conversion = data.conversion()
    except DecodeError as error:
        raise CalibrationError(
            f"{where}: field limbkit.device_info.calibration_blob does not decode: {error}"
        ) from None
    scale = np.asarray(conversion.accel_scale, dtype=np.float64)
    offset_g = np.asarray(conversion.accel_offset_g, dtype=np.float64)
    # a_g = raw * scale + offset  <=>  a = (g * scale) (raw - (-offset / scale))
    acc = diagonal_sensor(
        "acc",
        GRAVITY_MPS2 * scale,
        -offset_g / scale,
        input_units="count",
        method=f"factory calibration: PS Move {data.model} calibration blob (six factory poses, "
        f"-1 g and +1 g per axis; psmoveapi psmove_calibration_map_accelerometer)",
        residuals={"source_field": "limbkit.device_info.calibration_blob"},
    )
    gain = np.asarray(conversion.gyro_gain_rad_s, dtype=np.float64)
    reference = (
        "reading at +80 rpm minus the reading at rest" if data.model == psmove.ZCM1 else "span between -90 and +90 rpm"
    )
    gyr = diagonal_sensor(
        "gyr",
        gain,
        np.asarray(data.gyro_bias, dtype=np.float64),
        input_units="count",
        method=f"factory calibration: PS Move {data.model} calibration blob (gain from the "
        f"{reference}; bias: the factory reading at rest, not this power-up's)",
        residuals={"source_field": "limbkit.device_info.calibration_blob"},
    )
    return {"acc": acc, "gyr": gyr}


def wiimote_sensors(meta: Mapping, *, where: str, with_gyro: bool = True) -> dict:
    """``{"acc"[, "gyr"]}`` from a Wii Remote's EEPROM and MotionPlus calibration block (module docstring)."""
    info = _field(meta, where)
    raw = _hex(info, "accel_calibration_hex", where)
    if raw is None:
        raise CalibrationError(
            f"{where}: no Wii Remote factory calibration (field limbkit.device_info.accel_calibration_hex is missing)"
        )
    try:
        accel = wiimote.decode_accel_calibration(raw)
    except DecodeError as error:
        raise CalibrationError(
            f"{where}: field limbkit.device_info.accel_calibration_hex does not decode: {error}"
        ) from None
    zero = np.asarray(accel.zero, dtype=np.float64)
    one = np.asarray(accel.one, dtype=np.float64)
    sensors = {
        "acc": diagonal_sensor(
            "acc",
            GRAVITY_MPS2 / (one - zero),
            zero,
            input_units="count",
            method="factory calibration: Wii Remote EEPROM accelerometer calibration (0x0016: 0 g and +1 g readings "
            "per axis)",
            residuals={"source_field": "limbkit.device_info.accel_calibration_hex"},
        )
    }
    if not with_gyro:
        return sensors
    block = _hex(info, "motionplus_calibration_hex", where)
    if block is None:
        raise CalibrationError(
            f"{where}: the MotionPlus gyro has no factory calibration (field "
            f"limbkit.device_info.motionplus_calibration_hex is missing)"
        )
    try:
        scale = wiimote.MotionPlusScale.from_calibration(wiimote.decode_motionplus_calibration(block))
    except DecodeError as error:
        raise CalibrationError(
            f"{where}: field limbkit.device_info.motionplus_calibration_hex does not decode: {error}"
        ) from None
    kernel = wiimote.MotionPlusScale.kernel()
    # file axes x, y, z = MotionPlus roll, pitch, yaw; the block's order is yaw, roll, pitch
    order = (1, 2, 0)
    zero_slow = np.array([scale.slow.zero_counts[i] for i in order])
    per_deg_slow = np.array([scale.slow.counts_per_deg_s[i] for i in order])
    k_slow = np.array([kernel.slow.counts_per_deg_s[i] for i in order])
    k_zero = np.array([kernel.slow.zero_counts[i] for i in order])
    # kernel-decoded d = (c - z_k) / k  ->  true deg/s = (c - z) / s = (k / s) (d - (z - z_k) / k)
    ratio_fast = np.array(
        [
            (kernel.fast.counts_per_deg_s[i] / scale.fast.counts_per_deg_s[i])
            / (kernel.slow.counts_per_deg_s[i] / scale.slow.counts_per_deg_s[i])
            for i in order
        ]
    )
    sensors["gyr"] = diagonal_sensor(
        "gyr",
        (k_slow / per_deg_slow) * math.pi / 180.0,
        (zero_slow - k_zero) / k_slow,
        input_units="deg/s",
        method="factory calibration: Wii MotionPlus calibration block (slow range zero and scale), applied to the "
        "gyro decoded with the hid-wiimote constants",
        residuals={
            "source_field": "limbkit.device_info.motionplus_calibration_hex",
            "fast_range_scale_ratio_to_slow": ratio_fast.tolist(),
        },
    )
    return sensors


def factory_calibration(
    meta: Mapping,
    device: str,
    *,
    device_id: str,
    date: str,
    where: str,
    has_gyro: bool = True,
    has_raw_mag: bool = False,
    source_recording: str | None = None,
) -> Calibration:
    """The calibration a device's factory data define (module docstring), with :data:`FACTORY_METHOD`.

    Parameters
    ----------
    meta : dict
        A recording's ``*_motion.json`` content (``limbkit.device_info`` as ``limbkit record`` writes it).
    device : {"psmove", "wiimote"}
    where : str
        The sidecar's file name, for messages.
    has_raw_mag : bool
        The device has a magnetometer in raw units: it stays uncalibrated, which the calibration's warnings say.

    Raises
    ------
    CalibrationError
        Naming ``where`` and the field: no factory data, or data that do not decode.
    """
    if device == "psmove":
        sensors = psmove_sensors(meta, where=where)
    elif device == "wiimote":
        sensors = wiimote_sensors(meta, where=where, with_gyro=has_gyro)
    else:
        raise CalibrationError(
            f"{where}: device '{device}' has no factory calibration limbkit can read (PS Move and Wii Remote only)"
        )
    warnings = ["no calibration session (six-position recording): the device's factory calibration is used"]
    if has_raw_mag:
        warnings.append(MAG_UNCALIBRATED_WARNING)
    model = str(meta.get("ManufacturersModelName") or device)
    return Calibration(
        device_id=device_id,
        device_model=model,
        date=date,
        method=FACTORY_METHOD,
        sensors=sensors,
        source_recording=source_recording,
        warnings=tuple(warnings),
    )


__all__ = [
    "factory_calibration",
    "has_factory_calibration",
    "psmove_sensors",
    "wiimote_sensors",
    "FACTORY_METHOD",
    "FACTORY_TOLERANCE_MPS2",
    "MAG_UNCALIBRATED_WARNING",
]
