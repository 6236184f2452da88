"""Sony PlayStation Move motion controller (CECH-ZCM1 and CECH-ZCM2): bytes to samples and back.

Pure functions only: :func:`decode_input` turns one HID input report 0x01 into a :class:`PSMoveInput`,
:func:`decode_calibration_blob` turns the calibration read over USB (feature report 0x10) into a
:class:`PSMoveCalibrationData` whose :meth:`~PSMoveCalibrationData.conversion` gives g and rad/s, and
:func:`encode_led_report` builds the LED/rumble output report 0x06. Every decoder has an encoder, used by the
round-trip tests and by the device twin that produces the bytes a real controller would send.

Byte offsets include the report-id byte at offset 0, which is what ``hidapi`` returns on Linux. The layouts
follow the PROTOCOLS design note, section 1, whose facts come from psmoveapi (``psmove.c``,
``psmove_calibration.c``) and PSMoveService.

Raw sensor axes
---------------
Values are the controller's own axes exactly as psmoveapi reports them (no sign change, no permutation).
The factory calibration names a -1 g and a +1 g pose per raw axis, which is how :class:`PSMoveConversion`
scales them. The physical direction of each raw axis is not stated by the references and no capture from a
real controller was available, so the geometry below is **unverified**: raw y along the controller towards
the sphere, raw z out of the face with the buttons, raw x completing a right-handed frame. Under that
assumption the limbkit sensor frame (x along the controller) is ``x_S = y_raw, y_S = z_raw, z_S = x_raw``
(:data:`SENSOR_FROM_RAW`, a proper rotation). The magnetometer's y axis is flipped with respect to the
accelerometer and gyroscope (psmoveapi negates it in its normalised output); :func:`decode_input` returns
the unflipped register values.

Sample timing
-------------
A ZCM1 report carries two sensor half-frames (older first), so its sensor rate is twice the report rate
(psmoveapi assumes at least 120 Hz). A ZCM2 report carries one frame. The 4-bit sequence counter increments by
one per report; :func:`missed_reports` counts the reports lost between two received ones.
"""

from __future__ import annotations

import enum
import math
import struct
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from limbkit import device_facts
from limbkit.devices.errors import DecodeError

VENDOR_ID = 0x054C
"""Sony's USB vendor id."""
PRODUCT_ID_ZCM1 = 0x03D5
"""CECH-ZCM1 (PS3 controller, mini-USB; has a magnetometer and the EXT port)."""
PRODUCT_ID_ZCM2 = 0x0C5E
"""CECH-ZCM2 (PS4 controller, micro-USB; no magnetometer, one sensor frame per report)."""

ZCM1 = "ZCM1"
ZCM2 = "ZCM2"
MODELS = (ZCM1, ZCM2)

INPUT_REPORT_ID = 0x01
INPUT_REPORT_LENGTH = {ZCM1: 49, ZCM2: 44}
"""Length of input report 0x01 as ``hid_read`` returns it (psmoveapi accepts only these sizes)."""

CALIBRATION_REPORT_ID = 0x10
CALIBRATION_REPORT_LENGTH = 49
CALIBRATION_BLOCK_IDS = {ZCM1: (0x00, 0x01, 0x82), ZCM2: (0x00, 0x81)}
"""Block ids (byte 1 of each feature report 0x10) in blob order."""
CALIBRATION_BLOB_LENGTH = {ZCM1: 143, ZCM2: 96}
"""Block 0 whole, then bytes 2..48 of each further block."""

LED_REPORT_ID = 0x06
LED_REPORT_LENGTH = 9

BATTERY_FULL = 0x05
"""Battery levels 0x00..0x05 count up to full."""
BATTERY_CHARGING = 0xEE
BATTERY_CHARGED = 0xEF

SEQUENCE_MODULUS = 16

CHANNEL_DESCRIPTIONS = device_facts.PSMOVE_CHANNEL_DESCRIPTIONS

SENSOR_FROM_RAW = ((0, 1, 0), (0, 0, 1), (1, 0, 0))
"""Rows map raw (x, y, z) to the limbkit sensor frame: ``v_S = SENSOR_FROM_RAW @ v_raw``. Unverified on
hardware; see the module docstring."""

_OFFSET_BINARY = 0x8000
_ACCEL_FRAME_OFFSETS = (0x0D, 0x13)
_GYRO_FRAME_OFFSETS = (0x19, 0x1F)


class Button(enum.IntFlag):
    """Bits of the button word (psmoveapi ``PSMove_Button``)."""

    TRIANGLE = 1 << 4
    CIRCLE = 1 << 5
    CROSS = 1 << 6
    SQUARE = 1 << 7
    SELECT = 1 << 8
    START = 1 << 11
    PS = 1 << 16
    MOVE = 1 << 19
    T = 1 << 20


BUTTON_WORD_MASK = 0x0000FFFF | (1 << 16) | (0b111 << 18)
"""Bits of the button word that come from the report: bytes 2 and 1 whole, byte 3 bit 0, byte 4 bits 5..7.
Bit 17 (byte 4 bit 4) is the EXT-connected flag, kept apart in :attr:`PSMoveInput.ext_connected`."""

Vec3 = tuple[int, int, int]

_T = TypeVar("_T")


def _per_axis(value: Callable[[int], _T]) -> tuple[_T, _T, _T]:
    """``value(axis)`` for the x, y and z axis (0, 1, 2), as a triple."""
    return value(0), value(1), value(2)


def _as_xyz(values: Sequence[_T]) -> tuple[_T, _T, _T]:
    """The first three of per-axis ``values`` as an (x, y, z) triple."""
    return values[0], values[1], values[2]


def _require_model(model: str) -> str:
    if model not in MODELS:
        raise ValueError(f"PS Move model must be one of {MODELS}, got {model!r}")
    return model


# ----------------------------------------------------------------------------------------------------------
# Input report 0x01
# ----------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PSMoveInput:
    """One decoded input report 0x01.

    Attributes
    ----------
    model : str
        ``"ZCM1"`` or ``"ZCM2"``.
    buttons : int
        Button word (:class:`Button` bits, masked by :data:`BUTTON_WORD_MASK`).
    sequence : int
        4-bit report counter, 0..15.
    trigger_frames : tuple of int
        Analogue trigger 0..255 of the two half-frames (ZCM2: the one value twice).
    timestamp : int
        16-bit device timestamp (high byte at 0x0B, low byte at 0x2B).
    battery : int
        0..5 level, :data:`BATTERY_CHARGING` or :data:`BATTERY_CHARGED`.
    accel_frames, gyro_frames : tuple of two (x, y, z)
        Raw accelerometer and gyroscope counts of the older and the newer half-frame (signed, offset-binary
        removed). ZCM2 has one frame, repeated.
    temperature_raw : int
        12-bit temperature ADC value (no conversion: the psmoveapi lookup table is not part of the spec).
    magnetometer : (x, y, z) or None
        12-bit signed magnetometer counts (ZCM1 only), y not flipped.
    ext_connected : bool
        An EXT-port accessory is connected (ZCM1).
    ext_data : bytes
        The 5 EXT-port bytes (ZCM1), empty for ZCM2.
    """

    model: str
    buttons: int
    sequence: int
    trigger_frames: tuple[int, int]
    timestamp: int
    battery: int
    accel_frames: tuple[Vec3, Vec3]
    gyro_frames: tuple[Vec3, Vec3]
    temperature_raw: int
    magnetometer: Vec3 | None = None
    ext_connected: bool = False
    ext_data: bytes = b""

    @property
    def trigger(self) -> int:
        """Trigger value as psmoveapi reports it: the floor mean of both half-frames (ZCM2: the one value)."""
        return (self.trigger_frames[0] + self.trigger_frames[1]) // 2

    @property
    def accel(self) -> Vec3:
        """Psmoveapi's averaged accelerometer: ``floor((u1 + u2) / 2) - 0x8000`` per axis (ZCM2: frame 1)."""
        return _floor_mean(*self.accel_frames)

    @property
    def gyro(self) -> Vec3:
        """Psmoveapi's averaged gyroscope, same rule as :attr:`accel`."""
        return _floor_mean(*self.gyro_frames)

    @property
    def battery_charging(self) -> bool:
        """True while the battery byte says the controller is charging."""
        return self.battery == BATTERY_CHARGING


def _floor_mean(a: Vec3, b: Vec3) -> Vec3:
    # floor((u1 + u2) / 2) - 0x8000 with u = v + 0x8000 equals floor((v1 + v2) / 2): 0x10000 is even.
    return (a[0] + b[0]) // 2, (a[1] + b[1]) // 2, (a[2] + b[2]) // 2


def _s12(value: int) -> int:
    return value - 0x1000 if value & 0x800 else value


def _u16le(report: bytes, offset: int) -> int:
    return report[offset] | report[offset + 1] << 8


def _s16le(report: bytes, offset: int) -> int:
    value = report[offset] | report[offset + 1] << 8
    return value - 0x10000 if value & 0x8000 else value


def model_from_input_length(length: int) -> str:
    """The model whose input report 0x01 has ``length`` bytes (49: ZCM1, 44: ZCM2)."""
    for model, expected in INPUT_REPORT_LENGTH.items():
        if length == expected:
            return model
    raise DecodeError(f"PS Move input report: {length} bytes is neither a ZCM1 (49) nor a ZCM2 (44) report")


def decode_input(report: bytes, model: str | None = None) -> PSMoveInput:
    """Decode one input report 0x01 (report id included at offset 0).

    Parameters
    ----------
    report : bytes
        The bytes ``hid_read`` returned.
    model : {"ZCM1", "ZCM2"}, optional
        Expected model; by default it is told from the length (49 or 44 bytes).

    Raises
    ------
    DecodeError
        Wrong length for the model, or a report id other than 0x01.
    """
    report = bytes(report)
    if model is None:
        model = model_from_input_length(len(report))
    else:
        _require_model(model)
        if len(report) != INPUT_REPORT_LENGTH[model]:
            raise DecodeError(
                f"PS Move {model} input report: expected {INPUT_REPORT_LENGTH[model]} bytes, got {len(report)}"
            )
    if report[0] != INPUT_REPORT_ID:
        raise DecodeError(f"PS Move input report: report id 0x{report[0]:02X} at offset 0, expected 0x01")

    b1, b2, b3, b4 = report[1], report[2], report[3], report[4]
    buttons = (b2 | b1 << 8 | (b3 & 1) << 16 | (b4 & 0xF0) << 13) & BUTTON_WORD_MASK
    temperature_raw = report[0x25] << 4 | report[0x26] >> 4
    timestamp = report[0x0B] << 8 | report[0x2B]

    if model == ZCM1:

        def frame(base: int) -> Vec3:
            return _per_axis(lambda axis: _u16le(report, base + 2 * axis) - _OFFSET_BINARY)

        accel_frames = (frame(_ACCEL_FRAME_OFFSETS[0]), frame(_ACCEL_FRAME_OFFSETS[1]))
        gyro_frames = (frame(_GYRO_FRAME_OFFSETS[0]), frame(_GYRO_FRAME_OFFSETS[1]))
        magnetometer = (
            _s12((report[0x26] & 0x0F) << 8 | report[0x27]),
            _s12(report[0x28] << 4 | report[0x29] >> 4),
            _s12((report[0x29] & 0x0F) << 8 | report[0x2A]),
        )
        return PSMoveInput(
            model=model,
            buttons=buttons,
            sequence=b4 & 0x0F,
            trigger_frames=(report[5], report[6]),
            timestamp=timestamp,
            battery=report[0x0C],
            accel_frames=accel_frames,
            gyro_frames=gyro_frames,
            temperature_raw=temperature_raw,
            magnetometer=magnetometer,
            ext_connected=bool(b4 & 0x10),
            ext_data=report[0x2C:0x31],
        )

    # ZCM2: one frame of signed little-endian values; the second frame slot is ignored (psmoveapi:
    # "Only one frame on the ZCM2"), and so is the trigger byte 6.
    accel = _per_axis(lambda axis: _s16le(report, 0x0D + 2 * axis))
    gyro = _per_axis(lambda axis: _s16le(report, 0x19 + 2 * axis))
    return PSMoveInput(
        model=model,
        buttons=buttons,
        sequence=b4 & 0x0F,
        trigger_frames=(report[5], report[5]),
        timestamp=timestamp,
        battery=report[0x0C],
        accel_frames=(accel, accel),
        gyro_frames=(gyro, gyro),
        temperature_raw=temperature_raw,
        magnetometer=None,
        ext_connected=False,
        ext_data=b"",
    )


BATTERY_CODES = frozenset(range(BATTERY_FULL + 1)) | {BATTERY_CHARGING, BATTERY_CHARGED}
"""The values byte 0x0C takes (PROTOCOLS.md 1.2); any other is a corrupted byte."""
TEMPERATURE_RAW_LIMITS = (0x1F6 - 0x100, 0xD5A + 0x100)
"""Plausible 12-bit temperature words: psmoveapi's conversion table spans 0x1F6 (-10 deg C) to 0xD5A (70 deg C),
about 36 counts per deg C; 0x100 of margin (about 7 deg C) either side. A controller in a hand is not colder or
hotter than that."""
TEMPERATURE_RAW_STEP = 64
"""Largest plausible change of the temperature word between two reports (about 2 deg C at the table's slope):
the controller's internal temperature changes over seconds to minutes, so this leaves the ADC's noise and a
lost report or two a wide margin."""


def implausible_input(sample: PSMoveInput, report: bytes) -> str | None:
    """Why a decoded input report cannot be what a controller sent, or None when nothing says so.

    A PS Move input report has no checksum (the Bluetooth link has its own), so only the few bytes with a
    known set of values can reveal a corrupted report: the battery code (:data:`BATTERY_CODES`), the
    temperature word (:data:`TEMPERATURE_RAW_LIMITS`), and on a ZCM2 the copies of the timestamp at 0x27/0x28.
    The accelerometer and gyroscope words (any 16-bit value is a possible reading), the magnetometer (any
    12-bit value), the trigger and the buttons carry no redundancy: a corrupted byte there decodes to a
    plausible sample that no check can tell from a real one. The reader adds the sequence number and the
    temperature's continuity between reports (:class:`~limbkit.devices.psmove_reader.PSMoveReader`).
    """
    if sample.battery not in BATTERY_CODES:
        return f"battery byte 0x{sample.battery:02X} is no battery code"
    low, high = TEMPERATURE_RAW_LIMITS
    if not low <= sample.temperature_raw <= high:
        return f"temperature word 0x{sample.temperature_raw:03X} is outside 0x{low:03X}..0x{high:03X}"
    if sample.model == ZCM2 and (report[0x27] != report[0x0B] or report[0x28] != report[0x2B]):
        return "the timestamp and its copy at 0x27/0x28 differ"
    return None


def _check_range(name: str, value: int, low: int, high: int) -> int:
    if not isinstance(value, int) or not low <= value <= high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    return value


def encode_input(sample: PSMoveInput) -> bytes:
    """The input report 0x01 a controller would send for ``sample`` (inverse of :func:`decode_input`).

    Bytes the references leave unexplained (0x07-0x0A; ZCM2 0x29-0x2A) are written as zero.

    Raises
    ------
    ValueError
        A field out of its range, or ZCM1-only content (two different frames, magnetometer, EXT) for a ZCM2.
    """
    model = _require_model(sample.model)
    if sample.buttons & ~BUTTON_WORD_MASK:
        raise ValueError(f"buttons 0x{sample.buttons:X} has bits outside the report's button word")
    _check_range("sequence", sample.sequence, 0, 15)
    _check_range("timestamp", sample.timestamp, 0, 0xFFFF)
    _check_range("battery", sample.battery, 0, 0xFF)
    _check_range("temperature_raw", sample.temperature_raw, 0, 0xFFF)
    for trigger in sample.trigger_frames:
        _check_range("trigger", trigger, 0, 0xFF)
    report = bytearray(INPUT_REPORT_LENGTH[model])
    buttons = sample.buttons
    report[0] = INPUT_REPORT_ID
    report[1] = buttons >> 8 & 0xFF
    report[2] = buttons & 0xFF
    report[3] = buttons >> 16 & 0x01
    report[4] = (buttons >> 13 & 0xE0) | sample.sequence
    report[5] = sample.trigger_frames[0]
    report[0x0B] = sample.timestamp >> 8
    report[0x0C] = sample.battery
    report[0x25] = sample.temperature_raw >> 4
    report[0x26] = (sample.temperature_raw & 0x0F) << 4
    report[0x2B] = sample.timestamp & 0xFF

    if model == ZCM1:
        if sample.ext_connected:
            report[4] |= 0x10
        report[6] = sample.trigger_frames[1]
        for frames, bases in ((sample.accel_frames, _ACCEL_FRAME_OFFSETS), (sample.gyro_frames, _GYRO_FRAME_OFFSETS)):
            for frame, base in zip(frames, bases, strict=True):
                for axis, value in enumerate(frame):
                    _check_range("sensor value", value, -0x8000, 0x7FFF)
                    struct.pack_into("<H", report, base + 2 * axis, value + _OFFSET_BINARY)
        if sample.magnetometer is None:
            raise ValueError("a ZCM1 report carries a magnetometer reading; magnetometer is None")
        mx, my, mz = (_check_range("magnetometer", value, -0x800, 0x7FF) & 0xFFF for value in sample.magnetometer)
        report[0x26] |= mx >> 8
        report[0x27] = mx & 0xFF
        report[0x28] = my >> 4
        report[0x29] = (my & 0x0F) << 4 | mz >> 8
        report[0x2A] = mz & 0xFF
        ext = bytes(sample.ext_data)
        if len(ext) != 5:
            raise ValueError(f"ZCM1 EXT data is 5 bytes, got {len(ext)}")
        report[0x2C:0x31] = ext
        return bytes(report)

    if sample.accel_frames[0] != sample.accel_frames[1] or sample.gyro_frames[0] != sample.gyro_frames[1]:
        raise ValueError("a ZCM2 report carries one sensor frame; the two frames of the sample differ")
    if sample.trigger_frames[0] != sample.trigger_frames[1]:
        raise ValueError("a ZCM2 report carries one trigger value; the two trigger frames differ")
    if sample.magnetometer is not None or sample.ext_connected or sample.ext_data:
        raise ValueError("a ZCM2 has no magnetometer and no EXT port")
    for base, frame in ((0x0D, sample.accel_frames[0]), (0x19, sample.gyro_frames[0])):
        for axis, value in enumerate(frame):
            _check_range("sensor value", value, -0x8000, 0x7FFF)
            struct.pack_into("<h", report, base + 2 * axis, value)
            # The second frame slot exists in the struct but is ignored; a copy keeps the twin plausible.
            struct.pack_into("<h", report, base + 6 + 2 * axis, value)
    report[6] = sample.trigger_frames[0]
    report[0x27] = sample.timestamp >> 8
    report[0x28] = sample.timestamp & 0xFF
    return bytes(report)


def missed_reports(previous_sequence: int, sequence: int) -> int:
    """Reports lost between two received ones, from the 4-bit sequence counter (0 when consecutive).

    A gap of 16 or more reports is indistinguishable from a smaller one (the counter wraps at 16).
    """
    return (sequence - previous_sequence - 1) % SEQUENCE_MODULUS


# ----------------------------------------------------------------------------------------------------------
# Calibration feature report 0x10
# ----------------------------------------------------------------------------------------------------------


def assemble_calibration_blob(reports: Iterable[bytes], model: str) -> bytes:
    """Join the feature reports 0x10 read over USB into the calibration blob.

    ZCM1 sends three 49-byte blocks (ids 0x00, 0x01, 0x82) and ZCM2 two (0x00, 0x81); block 0 is kept whole
    (so blob offsets include its two header bytes) and bytes 2..48 of the others follow. The blocks may come
    in any order; each must appear exactly once.

    Raises
    ------
    DecodeError
        A report of the wrong length or id, an unknown or repeated block id, or a missing block.
    """
    _require_model(model)
    expected_ids = CALIBRATION_BLOCK_IDS[model]
    blocks: dict[int, bytes] = {}
    for index, report in enumerate(reports):
        report = bytes(report)
        if len(report) != CALIBRATION_REPORT_LENGTH:
            raise DecodeError(
                f"PS Move calibration report {index}: expected {CALIBRATION_REPORT_LENGTH} bytes, got {len(report)}"
            )
        if report[0] != CALIBRATION_REPORT_ID:
            raise DecodeError(f"PS Move calibration report {index}: report id 0x{report[0]:02X}, expected 0x10")
        block_id = report[1]
        if block_id not in expected_ids:
            raise DecodeError(
                f"PS Move {model} calibration report {index}: unknown block id 0x{block_id:02X} "
                f"(expected {', '.join(f'0x{b:02X}' for b in expected_ids)})"
            )
        if block_id in blocks:
            raise DecodeError(f"PS Move {model} calibration: block 0x{block_id:02X} received twice")
        blocks[block_id] = report
    missing = [b for b in expected_ids if b not in blocks]
    if missing:
        raise DecodeError(f"PS Move {model} calibration: missing block(s) {', '.join(f'0x{b:02X}' for b in missing)}")
    blob = bytearray(blocks[expected_ids[0]])
    for block_id in expected_ids[1:]:
        blob += blocks[block_id][2:]
    return bytes(blob)


def calibration_feature_reports(blob: bytes, model: str) -> list[bytes]:
    """Split a calibration blob back into the feature reports 0x10 a controller sends (inverse of
    :func:`assemble_calibration_blob`).
    """
    _require_model(model)
    blob = bytes(blob)
    if len(blob) != CALIBRATION_BLOB_LENGTH[model]:
        raise ValueError(f"a {model} calibration blob is {CALIBRATION_BLOB_LENGTH[model]} bytes, got {len(blob)}")
    if blob[0] != CALIBRATION_REPORT_ID or blob[1] != 0x00:
        raise ValueError("a calibration blob starts with the header of block 0: 10 00")
    reports = [blob[:CALIBRATION_REPORT_LENGTH]]
    payload = CALIBRATION_REPORT_LENGTH - 2
    for k, block_id in enumerate(CALIBRATION_BLOCK_IDS[model][1:]):
        start = CALIBRATION_REPORT_LENGTH + k * payload
        reports.append(bytes([CALIBRATION_REPORT_ID, block_id]) + blob[start : start + payload])
    return reports


# Which of the six factory poses reads -1 g / +1 g on each raw axis (PROTOCOLS section 1.4).
_POSE_MINUS_PLUS = {ZCM1: ((1, 3), (5, 4), (2, 0)), ZCM2: ((1, 0), (3, 2), (5, 4))}
_POSE_BASE = {ZCM1: 0x04, ZCM2: 0x02}
_ZCM1_GYRO_BIAS = 0x2A  # x, y, z at 0x2A, 0x2C, 0x2E
_ZCM1_GYRO_80RPM = 0x46  # x, y, z at 0x46, 0x50, 0x5A
_ZCM2_GYRO_DRIFT = 0x26  # x, y, z at 0x26, 0x28, 0x2A
_ZCM2_GYRO_MAX = 0x30  # x, y, z at 0x30, 0x38, 0x40 (+90 rpm)
_ZCM2_GYRO_MIN = 0x42  # x, y, z at 0x42, 0x4A, 0x52 (-90 rpm)

ZCM1_GYRO_REFERENCE_RAD_S = 80 * 2 * math.pi / 60
"""Rate of the ZCM1 factory gyro reference: +80 rpm."""
ZCM2_GYRO_SPAN_RAD_S = 2 * 90 * 2 * math.pi / 60
"""Span between the ZCM2 factory gyro references: -90 rpm to +90 rpm."""


@dataclass(frozen=True)
class PSMoveCalibrationData:
    """The factory calibration values stored in the controller (raw counts).

    Attributes
    ----------
    model : str
        ``"ZCM1"`` or ``"ZCM2"``.
    accel_poses : tuple of six (x, y, z)
        Accelerometer readings in the six factory poses.
    gyro_bias : (x, y, z)
        ZCM1: gyro reading at rest, used only for the gain. ZCM2: drift, subtracted from every reading.
    gyro_plus : (x, y, z)
        ZCM1: reading at +80 rpm about each axis. ZCM2: reading at +90 rpm.
    gyro_minus : (x, y, z) or None
        ZCM2: reading at -90 rpm; None for ZCM1.
    """

    model: str
    accel_poses: tuple[Vec3, Vec3, Vec3, Vec3, Vec3, Vec3]
    gyro_bias: Vec3
    gyro_plus: Vec3
    gyro_minus: Vec3 | None = None

    def accel_minus_plus(self) -> tuple[Vec3, Vec3]:
        """Raw readings at -1 g and at +1 g for the x, y and z axes."""
        pairs = _POSE_MINUS_PLUS[self.model]
        minus = _per_axis(lambda axis: self.accel_poses[pairs[axis][0]][axis])
        plus = _per_axis(lambda axis: self.accel_poses[pairs[axis][1]][axis])
        return minus, plus

    def conversion(self) -> PSMoveConversion:
        """The affine maps from raw counts to g and rad/s that this calibration defines.

        Raises
        ------
        DecodeError
            A degenerate calibration (+1 g equal to -1 g, or a gyro reference equal to its bias).
        """
        minus, plus = self.accel_minus_plus()
        accel_scale: list[float] = []
        accel_offset: list[float] = []
        for axis, name in enumerate("xyz"):
            span = plus[axis] - minus[axis]
            if span == 0:
                raise DecodeError(f"PS Move {self.model} calibration: accel {name} reads the same at -1 g and +1 g")
            scale = 2.0 / span
            accel_scale.append(scale)
            accel_offset.append(-scale * minus[axis] - 1.0)
        gyro_gain: list[float] = []
        gyro_offset: list[float] = []
        for axis, name in enumerate("xyz"):
            if self.model == ZCM1:
                span = self.gyro_plus[axis] - self.gyro_bias[axis]
                reference = ZCM1_GYRO_REFERENCE_RAD_S
                offset = 0  # psmoveapi subtracts no bias at run time for the ZCM1
            else:
                assert self.gyro_minus is not None, "a ZCM2 calibration carries its -90 rpm readings"
                span = self.gyro_plus[axis] - self.gyro_minus[axis]
                reference = ZCM2_GYRO_SPAN_RAD_S
                offset = self.gyro_bias[axis]
            if span == 0:
                raise DecodeError(f"PS Move {self.model} calibration: gyro {name} reference equals its baseline")
            gyro_gain.append(reference / span)
            gyro_offset.append(offset)
        return PSMoveConversion(
            accel_scale=_as_xyz(accel_scale),
            accel_offset_g=_as_xyz(accel_offset),
            gyro_gain_rad_s=_as_xyz(gyro_gain),
            gyro_offset_counts=_as_xyz(gyro_offset),
        )


@dataclass(frozen=True)
class PSMoveConversion:
    """Raw counts to physical units: ``a_g = raw * accel_scale + accel_offset_g`` and
    ``omega_rad_s = (raw - gyro_offset_counts) * gyro_gain_rad_s``, per raw axis.

    :meth:`identity` is psmoveapi's pass-through when no calibration is available.
    """

    accel_scale: tuple[float, float, float]
    accel_offset_g: tuple[float, float, float]
    gyro_gain_rad_s: tuple[float, float, float]
    gyro_offset_counts: tuple[float, float, float]

    @classmethod
    def identity(cls) -> PSMoveConversion:
        """The pass-through conversion (scale 1, offset 0), used when no calibration is available."""
        return cls((1.0, 1.0, 1.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))

    def accel_g(self, raw):
        """Accelerometer in g from raw counts (array-like ``(..., 3)``)."""
        return np.asarray(raw, dtype=float) * np.asarray(self.accel_scale) + np.asarray(self.accel_offset_g)

    def gyro_rad_s(self, raw):
        """Angular rate in rad/s from raw counts (array-like ``(..., 3)``)."""
        return (np.asarray(raw, dtype=float) - np.asarray(self.gyro_offset_counts)) * np.asarray(self.gyro_gain_rad_s)


def model_from_blob_length(length: int) -> str:
    for model, expected in CALIBRATION_BLOB_LENGTH.items():
        if length == expected:
            return model
    raise DecodeError(f"PS Move calibration blob: {length} bytes is neither ZCM1 (143) nor ZCM2 (96)")


def decode_calibration_blob(blob: bytes, model: str | None = None) -> PSMoveCalibrationData:
    """Read the factory calibration values out of an assembled calibration blob.

    ``model`` is told from the length (143: ZCM1, 96: ZCM2) unless given. A psmoveapi cache file
    (``~/.psmoveapi/<addr>.calibration``) is this blob followed by a 4-byte flags word; pass its first 143
    bytes (ZCM1) or 96 bytes (ZCM2).

    Raises
    ------
    DecodeError
        Wrong length, or a blob that does not start with the block-0 header ``10 00``.
    """
    blob = bytes(blob)
    if model is None:
        model = model_from_blob_length(len(blob))
    else:
        _require_model(model)
        if len(blob) != CALIBRATION_BLOB_LENGTH[model]:
            raise DecodeError(
                f"PS Move {model} calibration blob: expected {CALIBRATION_BLOB_LENGTH[model]} bytes, got {len(blob)}"
            )
    if blob[0] != CALIBRATION_REPORT_ID or blob[1] != 0x00:
        raise DecodeError(
            f"PS Move calibration blob: starts with {blob[0]:02X} {blob[1]:02X}, expected the block-0 header 10 00"
        )
    if model == ZCM1:
        read = lambda offset: _u16le(blob, offset) - _OFFSET_BINARY  # noqa: E731
    else:
        read = lambda offset: _s16le(blob, offset)  # noqa: E731
    base = _POSE_BASE[model]

    def pose_reading(pose: int) -> Vec3:
        return _per_axis(lambda axis: read(base + 6 * pose + 2 * axis))

    poses = (pose_reading(0), pose_reading(1), pose_reading(2), pose_reading(3), pose_reading(4), pose_reading(5))
    minus: Vec3 | None
    if model == ZCM1:
        bias = _per_axis(lambda axis: read(_ZCM1_GYRO_BIAS + 2 * axis))
        plus = _per_axis(lambda axis: read(_ZCM1_GYRO_80RPM + 10 * axis))
        minus = None
    else:
        bias = _per_axis(lambda axis: read(_ZCM2_GYRO_DRIFT + 2 * axis))
        plus = _per_axis(lambda axis: read(_ZCM2_GYRO_MAX + 8 * axis))
        minus = _per_axis(lambda axis: read(_ZCM2_GYRO_MIN + 8 * axis))
    return PSMoveCalibrationData(model=model, accel_poses=poses, gyro_bias=bias, gyro_plus=plus, gyro_minus=minus)


def encode_calibration_blob(data: PSMoveCalibrationData) -> bytes:
    """The calibration blob holding ``data`` (inverse of :func:`decode_calibration_blob`).

    Fields the decoder does not use (temperatures, floats of unknown meaning) are written as zero.
    """
    model = _require_model(data.model)
    blob = bytearray(CALIBRATION_BLOB_LENGTH[model])
    blob[0], blob[1] = CALIBRATION_REPORT_ID, 0x00

    def write(offset: int, value: int) -> None:
        _check_range("calibration value", value, -0x8000, 0x7FFF)
        if model == ZCM1:
            struct.pack_into("<H", blob, offset, value + _OFFSET_BINARY)
        else:
            struct.pack_into("<h", blob, offset, value)

    if len(data.accel_poses) != 6:
        raise ValueError(f"six accelerometer poses expected, got {len(data.accel_poses)}")
    base = _POSE_BASE[model]
    for pose, values in enumerate(data.accel_poses):
        for axis in range(3):
            write(base + 6 * pose + 2 * axis, values[axis])
    if model == ZCM1:
        if data.gyro_minus is not None:
            raise ValueError("the ZCM1 calibration has no -rpm gyro reference; gyro_minus must be None")
        for axis in range(3):
            write(_ZCM1_GYRO_BIAS + 2 * axis, data.gyro_bias[axis])
            write(_ZCM1_GYRO_80RPM + 10 * axis, data.gyro_plus[axis])
    else:
        if data.gyro_minus is None:
            raise ValueError("the ZCM2 calibration needs gyro_minus (the -90 rpm readings)")
        for axis in range(3):
            write(_ZCM2_GYRO_DRIFT + 2 * axis, data.gyro_bias[axis])
            write(_ZCM2_GYRO_MAX + 8 * axis, data.gyro_plus[axis])
            write(_ZCM2_GYRO_MIN + 8 * axis, data.gyro_minus[axis])
    return bytes(blob)


def decode_calibration_reports(reports: Sequence[bytes], model: str) -> PSMoveCalibrationData:
    """:func:`assemble_calibration_blob` then :func:`decode_calibration_blob`."""
    return decode_calibration_blob(assemble_calibration_blob(reports, model), model)


# ----------------------------------------------------------------------------------------------------------
# LED / rumble output report 0x06
# ----------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PSMoveLeds:
    """Sphere colour (0..255 per channel) and rumble strength (0..255) of output report 0x06."""

    red: int
    green: int
    blue: int
    rumble: int = 0


LED_REFRESH_S = 4.0
"""psmoveapi re-sends unchanged LEDs at least this often: the sphere goes dark without a refresh."""


def encode_led_report(leds: PSMoveLeds) -> bytes:
    """Output report ``06 00 R G B 00 RUMBLE 00 00`` (9 bytes, works on ZCM1 and ZCM2)."""
    values = [_check_range(name, getattr(leds, name), 0, 255) for name in ("red", "green", "blue", "rumble")]
    red, green, blue, rumble = values
    return bytes([LED_REPORT_ID, 0x00, red, green, blue, 0x00, rumble, 0x00, 0x00])


def decode_led_report(report: bytes) -> PSMoveLeds:
    """Inverse of :func:`encode_led_report` (used by the device twin to read what the host sent).

    Raises
    ------
    DecodeError
        Wrong length or report id.
    """
    report = bytes(report)
    if len(report) != LED_REPORT_LENGTH:
        raise DecodeError(f"PS Move LED report: expected {LED_REPORT_LENGTH} bytes, got {len(report)}")
    if report[0] != LED_REPORT_ID:
        raise DecodeError(f"PS Move LED report: report id 0x{report[0]:02X}, expected 0x06")
    return PSMoveLeds(red=report[2], green=report[3], blue=report[4], rumble=report[6])


__all__ = [
    "BATTERY_CHARGED",
    "BATTERY_CHARGING",
    "BATTERY_FULL",
    "BUTTON_WORD_MASK",
    "Button",
    "CALIBRATION_BLOB_LENGTH",
    "CALIBRATION_BLOCK_IDS",
    "INPUT_REPORT_LENGTH",
    "LED_REFRESH_S",
    "MODELS",
    "PRODUCT_ID_ZCM1",
    "PRODUCT_ID_ZCM2",
    "PSMoveCalibrationData",
    "PSMoveConversion",
    "PSMoveInput",
    "PSMoveLeds",
    "SENSOR_FROM_RAW",
    "VENDOR_ID",
    "ZCM1",
    "ZCM2",
    "assemble_calibration_blob",
    "calibration_feature_reports",
    "decode_calibration_blob",
    "decode_calibration_reports",
    "decode_input",
    "decode_led_report",
    "encode_calibration_blob",
    "encode_input",
    "encode_led_report",
    "missed_reports",
]
