"""Wii Remote reports: ids and memory map, input reports 0x20-0x37, output reports, the EEPROM calibration.

Pure functions only: :func:`decode_input` and :func:`encode_input` for what the remote sends,
:func:`encode_output` and :func:`decode_output` for what the host sends, :func:`decode_accel_calibration` for the
accelerometer calibration in EEPROM (checksum verified). Byte offsets include the report-id byte at offset 0.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from limbkit import device_facts
from limbkit.devices.errors import DecodeError

VENDOR_ID = 0x057E
PRODUCT_ID = 0x0306
"""RVL-CNT-01, the original remote (MotionPlus as a plug-in accessory)."""
PRODUCT_ID_TR = 0x0330
"""RVL-CNT-01-TR, MotionPlus built in."""

# Input report ids
STATUS = 0x20
READ_REPLY = 0x21
ACK = 0x22
CORE = 0x30
CORE_ACCEL = 0x31
CORE_ACCEL_EXT16 = 0x35
CORE_ACCEL_IR10_EXT6 = 0x37
DATA_REPORT_IDS = (CORE, CORE_ACCEL, CORE_ACCEL_EXT16, CORE_ACCEL_IR10_EXT6)

# Output report ids
SET_LEDS = 0x11
SET_REPORTING_MODE = 0x12
REQUEST_STATUS = 0x15
WRITE_MEMORY = 0x16
READ_MEMORY = 0x17

SPACE_EEPROM = 0x00
SPACE_REGISTERS = 0x04
"""Address spaces of memory reads and writes: the EEPROM, and the control registers (extensions live at
0xA4xxxx, an inactive MotionPlus at 0xA6xxxx)."""

ACCEL_CALIBRATION_ADDRESS = 0x0016
ACCEL_CALIBRATION_COPY_ADDRESS = 0x0020
ACCEL_CALIBRATION_LENGTH = 10

MOTIONPLUS_ID_ADDRESS = 0xA600FA
EXTENSION_ID_ADDRESS = 0xA400FA
MOTIONPLUS_CALIBRATION_ADDRESS = 0xA60020
"""32-byte MotionPlus calibration while inactive (0xA40020 once active)."""
ACTIVE_MOTIONPLUS_CALIBRATION_ADDRESS = 0xA40020
MOTIONPLUS_CALIBRATION_LENGTH = 32

_INPUT_LENGTH = {
    STATUS: 7,
    READ_REPLY: 22,
    ACK: 5,
    CORE: 3,
    CORE_ACCEL: 6,
    CORE_ACCEL_EXT16: 22,
    CORE_ACCEL_IR10_EXT6: 22,
}
"""Minimum length (report id included) of each supported input report."""


CHANNEL_DESCRIPTIONS = device_facts.WIIMOTE_CHANNEL_DESCRIPTIONS


class Button(enum.IntFlag):
    """Button word ``byte0 | byte1 << 8`` of every input report (kernel ``wiimod_keys_in_keys``)."""

    LEFT = 0x0001
    RIGHT = 0x0002
    DOWN = 0x0004
    UP = 0x0008
    PLUS = 0x0010
    TWO = 0x0100
    ONE = 0x0200
    B = 0x0400
    A = 0x0800
    MINUS = 0x1000
    HOME = 0x8000


BUTTON_MASK = 0x9F1F
"""Bits of the two button bytes that are buttons. Bits 0x60 of each byte carry accelerometer LSBs."""

Vec3 = tuple[int, int, int]


def check_range(name: str, value: int, low: int, high: int) -> int:
    """``value`` when it is an integer in ``[low, high]``; otherwise ValueError naming the field ``name``."""
    if not isinstance(value, int) or not low <= value <= high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    return value


def _buttons(report: bytes) -> int:
    return (report[1] | report[2] << 8) & BUTTON_MASK


# ----------------------------------------------------------------------------------------------------------
# Input reports
# ----------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WiimoteStatus:
    """Report 0x20 ``BB BB LF 00 00 VV``: buttons, flags, LEDs and battery.

    ``leds`` is a 4-bit mask (bit 0 = player 1 LED); ``battery_raw`` is 0..255 (the kernel reports
    ``battery_raw * 100 // 255`` percent).
    """

    buttons: int
    battery_low: bool
    extension_connected: bool
    speaker_enabled: bool
    ir_enabled: bool
    leds: int
    battery_raw: int

    @property
    def battery_fraction(self) -> float:
        """Battery level, 0 to 1 (the raw byte over 255)."""
        return self.battery_raw / 255.0


@dataclass(frozen=True)
class WiimoteReadReply:
    """Report 0x21 ``BB BB SE AA AA D*16``: up to 16 bytes read from memory.

    ``address`` is the low 16 bits of the address of the first byte; ``data`` holds the ``size`` valid bytes.
    ``error`` is 0 on success.
    """

    buttons: int
    error: int
    address: int
    data: bytes


@dataclass(frozen=True)
class WiimoteAck:
    """Report 0x22 ``BB BB RR EE``: output report ``report_id`` acknowledged with ``error`` (0 = success)."""

    buttons: int
    report_id: int
    error: int


@dataclass(frozen=True)
class WiimoteData:
    """A data report (0x30, 0x31, 0x35, 0x37).

    Attributes
    ----------
    report_id : int
    buttons : int
    accel : (x, y, z) or None
        10-bit accelerometer counts (about 512 at 0 g); y and z have 9 significant bits (bit 0 always 0).
        None for 0x30.
    ir : bytes
        The 10 IR camera bytes of 0x37 (undecoded), else empty.
    extension : bytes
        Extension bytes: 16 for 0x35, 6 for 0x37, else empty. A MotionPlus payload is ``extension[:6]``.
    """

    report_id: int
    buttons: int
    accel: Vec3 | None = None
    ir: bytes = b""
    extension: bytes = b""


WiimoteInput = WiimoteStatus | WiimoteReadReply | WiimoteAck | WiimoteData


def decode_input(report: bytes) -> WiimoteInput:
    """Decode one input report (report id at offset 0).

    Reports longer than their layout are accepted and the trailing bytes ignored, as the kernel driver does;
    shorter ones are rejected.

    Raises
    ------
    DecodeError
        Empty or short report, or an unsupported report id.
    """
    report = bytes(report)
    if not report:
        raise DecodeError("Wii Remote input report: empty")
    report_id = report[0]
    if report_id not in _INPUT_LENGTH:
        raise DecodeError(f"Wii Remote input report: unsupported report id 0x{report_id:02X}")
    if len(report) < _INPUT_LENGTH[report_id]:
        raise DecodeError(
            f"Wii Remote input report 0x{report_id:02X}: expected {_INPUT_LENGTH[report_id]} bytes, got {len(report)}"
        )
    buttons = _buttons(report)
    if report_id == STATUS:
        flags = report[3]
        return WiimoteStatus(
            buttons=buttons,
            battery_low=bool(flags & 0x01),
            extension_connected=bool(flags & 0x02),
            speaker_enabled=bool(flags & 0x04),
            ir_enabled=bool(flags & 0x08),
            leds=flags >> 4,
            battery_raw=report[6],
        )
    if report_id == READ_REPLY:
        size = (report[3] >> 4) + 1
        return WiimoteReadReply(
            buttons=buttons, error=report[3] & 0x0F, address=report[4] << 8 | report[5], data=report[6 : 6 + size]
        )
    if report_id == ACK:
        return WiimoteAck(buttons=buttons, report_id=report[3], error=report[4])
    if report_id == CORE:
        return WiimoteData(report_id=report_id, buttons=buttons)
    accel = (
        report[3] << 2 | (report[1] >> 5 & 0x03),
        report[4] << 2 | (report[2] >> 4 & 0x02),
        report[5] << 2 | (report[2] >> 5 & 0x02),
    )
    if report_id == CORE_ACCEL:
        return WiimoteData(report_id=report_id, buttons=buttons, accel=accel)
    if report_id == CORE_ACCEL_EXT16:
        return WiimoteData(report_id=report_id, buttons=buttons, accel=accel, extension=report[6:22])
    return WiimoteData(report_id=report_id, buttons=buttons, accel=accel, ir=report[6:16], extension=report[16:22])


def _button_bytes(buttons: int, accel: Vec3 | None = None) -> tuple[int, int]:
    if buttons & ~BUTTON_MASK:
        raise ValueError(f"buttons 0x{buttons:04X} has bits outside the button mask 0x{BUTTON_MASK:04X}")
    low, high = buttons & 0xFF, buttons >> 8
    if accel is not None:
        x, y, z = accel
        low |= (x & 0x03) << 5
        high |= (y & 0x02) << 4 | (z & 0x02) << 5
    return low, high


def encode_input(sample: WiimoteInput) -> bytes:
    """The input report a remote would send for ``sample`` (inverse of :func:`decode_input`).

    Raises
    ------
    ValueError
        A field out of range (e.g. an odd 10-bit y or z, which the report cannot carry).
    """
    if isinstance(sample, WiimoteStatus):
        low, high = _button_bytes(sample.buttons)
        check_range("leds", sample.leds, 0, 15)
        check_range("battery_raw", sample.battery_raw, 0, 255)
        flags = (
            sample.battery_low
            | sample.extension_connected << 1
            | sample.speaker_enabled << 2
            | sample.ir_enabled << 3
            | sample.leds << 4
        )
        return bytes([STATUS, low, high, flags, 0, 0, sample.battery_raw])
    if isinstance(sample, WiimoteReadReply):
        low, high = _button_bytes(sample.buttons)
        data = bytes(sample.data)
        if not 1 <= len(data) <= 16:
            raise ValueError(f"a read reply carries 1..16 bytes, got {len(data)}")
        check_range("error", sample.error, 0, 15)
        check_range("address", sample.address, 0, 0xFFFF)
        size_error = (len(data) - 1) << 4 | sample.error
        header = bytes([READ_REPLY, low, high, size_error, sample.address >> 8, sample.address & 0xFF])
        return header + data.ljust(16, b"\0")
    if isinstance(sample, WiimoteAck):
        low, high = _button_bytes(sample.buttons)
        check_range("report_id", sample.report_id, 0, 255)
        check_range("error", sample.error, 0, 255)
        return bytes([ACK, low, high, sample.report_id, sample.error])
    if not isinstance(sample, WiimoteData):
        raise TypeError(f"not a Wii Remote input sample: {type(sample).__name__}")
    if sample.report_id not in DATA_REPORT_IDS:
        raise ValueError(f"unsupported data report id 0x{sample.report_id:02X}")
    if sample.report_id == CORE:
        if sample.accel is not None or sample.ir or sample.extension:
            raise ValueError("report 0x30 carries buttons only")
        return bytes([CORE, *_button_bytes(sample.buttons)])
    if sample.accel is None:
        raise ValueError(f"report 0x{sample.report_id:02X} carries the accelerometer; accel is None")
    x, y, z = (check_range("accel", value, 0, 0x3FF) for value in sample.accel)
    if y & 1 or z & 1:
        raise ValueError("accelerometer y and z have 9 significant bits: bit 0 must be 0")
    header = bytes([sample.report_id, *_button_bytes(sample.buttons, sample.accel), x >> 2, y >> 2, z >> 2])
    ir, extension = bytes(sample.ir), bytes(sample.extension)
    expected = {CORE_ACCEL: (0, 0), CORE_ACCEL_EXT16: (0, 16), CORE_ACCEL_IR10_EXT6: (10, 6)}[sample.report_id]
    if (len(ir), len(extension)) != expected:
        raise ValueError(
            f"report 0x{sample.report_id:02X} carries {expected[0]} IR and {expected[1]} extension bytes, "
            f"got {len(ir)} and {len(extension)}"
        )
    return header + ir + extension


def needs_reporting_mode_resend(sample: WiimoteInput) -> bool:
    """True for a status report, after which the remote sends no data until 0x12 is sent again."""
    return isinstance(sample, WiimoteStatus)


def assemble_memory(replies: Iterable[WiimoteReadReply], address: int, size: int) -> bytes:
    """Join the 0x21 replies to one memory read of ``size`` bytes starting at ``address``.

    Raises
    ------
    DecodeError
        A reply with an error code, out of sequence (its address is not where the previous one ended), or too
        few / too many bytes in total.
    """
    data = bytearray()
    for index, reply in enumerate(replies):
        if reply.error:
            raise DecodeError(f"Wii Remote memory read at 0x{address:06X}: reply {index} reports error {reply.error}")
        expected = (address + len(data)) & 0xFFFF
        if reply.address != expected:
            raise DecodeError(
                f"Wii Remote memory read at 0x{address:06X}: reply {index} is for 0x{reply.address:04X}, "
                f"expected 0x{expected:04X}"
            )
        data += reply.data
        if len(data) > size:
            raise DecodeError(f"Wii Remote memory read at 0x{address:06X}: {len(data)} bytes received, {size} asked")
    if len(data) != size:
        raise DecodeError(f"Wii Remote memory read at 0x{address:06X}: {len(data)} bytes received, {size} asked")
    return bytes(data)


# ----------------------------------------------------------------------------------------------------------
# Output reports
# ----------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SetLeds:
    """0x11: player LEDs as a 4-bit mask (bit 0 = LED 1)."""

    leds: int
    rumble: bool = False


@dataclass(frozen=True)
class SetReportingMode:
    """0x12: send data report ``report_id``, continuously or only on change."""

    report_id: int
    continuous: bool = True
    rumble: bool = False


@dataclass(frozen=True)
class RequestStatus:
    """0x15: ask for a status report."""

    rumble: bool = False


@dataclass(frozen=True)
class WriteMemory:
    """0x16: write 1..16 bytes at a 24-bit ``address`` of ``space`` (EEPROM 0x00, registers 0x04)."""

    space: int
    address: int
    data: bytes
    rumble: bool = False


@dataclass(frozen=True)
class ReadMemory:
    """0x17: read ``size`` bytes at ``address`` of ``space``; the remote answers with 0x21 chunks."""

    space: int
    address: int
    size: int
    rumble: bool = False


WiimoteOutput = SetLeds | SetReportingMode | RequestStatus | WriteMemory | ReadMemory


def _check_space(space: int) -> int:
    check_range("space", space, 0, 0xFE)
    if space & 0x01:
        raise ValueError("bit 0 of the address-space byte is the rumble flag; space must be even")
    return space


def encode_output(command: WiimoteOutput) -> bytes:
    """The output report (report id first, as written with ``hid_write``) for ``command``.

    Bit 0 of byte 1 of every output report is the rumble flag.
    """
    rumble = 1 if command.rumble else 0
    if isinstance(command, SetLeds):
        check_range("leds", command.leds, 0, 15)
        return bytes([SET_LEDS, command.leds << 4 | rumble])
    if isinstance(command, SetReportingMode):
        if command.report_id not in range(0x30, 0x40):
            raise ValueError(f"data report ids are 0x30..0x3F, got 0x{command.report_id:02X}")
        return bytes([SET_REPORTING_MODE, (0x04 if command.continuous else 0) | rumble, command.report_id])
    if isinstance(command, RequestStatus):
        return bytes([REQUEST_STATUS, rumble])
    if isinstance(command, WriteMemory):
        space = _check_space(command.space)
        check_range("address", command.address, 0, 0xFFFFFF)
        data = bytes(command.data)
        if not 1 <= len(data) <= 16:
            raise ValueError(f"a memory write carries 1..16 bytes, got {len(data)}")
        header = bytes([WRITE_MEMORY, space | rumble]) + command.address.to_bytes(3, "big") + bytes([len(data)])
        return header + data.ljust(16, b"\0")
    if isinstance(command, ReadMemory):
        space = _check_space(command.space)
        check_range("address", command.address, 0, 0xFFFFFF)
        check_range("size", command.size, 1, 0xFFFF)
        address = command.address.to_bytes(3, "big")
        return bytes([READ_MEMORY, space | rumble]) + address + command.size.to_bytes(2, "big")
    raise TypeError(f"not a Wii Remote output command: {type(command).__name__}")


_OUTPUT_LENGTH = {SET_LEDS: 2, SET_REPORTING_MODE: 3, REQUEST_STATUS: 2, WRITE_MEMORY: 22, READ_MEMORY: 7}


def decode_output(report: bytes) -> WiimoteOutput:
    """Decode an output report the host sent (what the device twin receives).

    Raises
    ------
    DecodeError
        Unsupported report id, wrong length, or an invalid write length.
    """
    report = bytes(report)
    if not report:
        raise DecodeError("Wii Remote output report: empty")
    report_id = report[0]
    if report_id not in _OUTPUT_LENGTH:
        raise DecodeError(f"Wii Remote output report: unsupported report id 0x{report_id:02X}")
    if len(report) != _OUTPUT_LENGTH[report_id]:
        raise DecodeError(
            f"Wii Remote output report 0x{report_id:02X}: expected {_OUTPUT_LENGTH[report_id]} bytes, got {len(report)}"
        )
    rumble = bool(report[1] & 0x01)
    if report_id == SET_LEDS:
        return SetLeds(leds=report[1] >> 4, rumble=rumble)
    if report_id == SET_REPORTING_MODE:
        if not 0x30 <= report[2] <= 0x3F:
            raise DecodeError(f"Wii Remote reporting mode: 0x{report[2]:02X} is not a data report id")
        return SetReportingMode(report_id=report[2], continuous=bool(report[1] & 0x04), rumble=rumble)
    if report_id == REQUEST_STATUS:
        return RequestStatus(rumble=rumble)
    space = report[1] & 0xFE
    address = int.from_bytes(report[2:5], "big")
    if report_id == WRITE_MEMORY:
        length = report[5]
        if not 1 <= length <= 16:
            raise DecodeError(f"Wii Remote memory write: length {length} outside 1..16")
        return WriteMemory(space=space, address=address, data=report[6 : 6 + length], rumble=rumble)
    size = report[5] << 8 | report[6]
    if size == 0:
        raise DecodeError("Wii Remote memory read: size 0")
    return ReadMemory(space=space, address=address, size=size, rumble=rumble)


def encode_reporting_mode(report_id: int, *, continuous: bool = True, rumble: bool = False) -> bytes:
    """``12 TT MM``, e.g. ``12 04 37`` for continuous buttons + accelerometer + IR + 6 extension bytes."""
    return encode_output(SetReportingMode(report_id, continuous, rumble))


def encode_write_memory(address: int, data: bytes, *, space: int = SPACE_REGISTERS, rumble: bool = False) -> bytes:
    """A memory write output report (0x16) of up to 16 bytes."""
    return encode_output(WriteMemory(space, address, bytes(data), rumble))


def encode_read_memory(address: int, size: int, *, space: int = SPACE_REGISTERS, rumble: bool = False) -> bytes:
    """A memory read output report (0x17) of ``size`` bytes."""
    return encode_output(ReadMemory(space, address, size, rumble))


def read_accel_calibration_report(*, rumble: bool = False) -> bytes:
    """``17 00 00 00 16 00 0A``: read the 10 calibration bytes from the EEPROM."""
    return encode_read_memory(ACCEL_CALIBRATION_ADDRESS, ACCEL_CALIBRATION_LENGTH, space=SPACE_EEPROM, rumble=rumble)


# ----------------------------------------------------------------------------------------------------------
# EEPROM accelerometer calibration
# ----------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AccelCalibration:
    """The 10-byte accelerometer calibration at EEPROM 0x0016 (copy at 0x0020).

    ``zero`` and ``one`` are 10-bit readings at 0 g and +1 g per axis; ``g = (raw - zero) / (one - zero)``.
    """

    zero: Vec3
    one: Vec3
    motor: bool = False
    speaker_volume: int = 0

    def accel_g(self, raw):
        """Acceleration in g from 10-bit counts (array-like ``(..., 3)``)."""
        zero = np.asarray(self.zero, dtype=float)
        return (np.asarray(raw, dtype=float) - zero) / (np.asarray(self.one, dtype=float) - zero)


def _calibration_checksum(data: bytes | bytearray) -> int:
    return (0x55 + sum(data[:9])) & 0xFF


def _unpack_point(high: bytes, lsbs: int) -> Vec3:
    return high[0] << 2 | (lsbs >> 4 & 3), high[1] << 2 | (lsbs >> 2 & 3), high[2] << 2 | (lsbs & 3)


def decode_accel_calibration(data: bytes) -> AccelCalibration:
    """Decode the EEPROM accelerometer calibration and verify its checksum.

    Raises
    ------
    DecodeError
        Not 10 bytes, checksum mismatch, or +1 g equal to 0 g on an axis.
    """
    data = bytes(data)
    if len(data) != ACCEL_CALIBRATION_LENGTH:
        raise DecodeError(f"Wii Remote accelerometer calibration: expected 10 bytes, got {len(data)}")
    expected = _calibration_checksum(data)
    if data[9] != expected:
        raise DecodeError(f"Wii Remote accelerometer calibration: checksum 0x{data[9]:02X}, computed 0x{expected:02X}")
    zero = _unpack_point(data[0:3], data[3])
    one = _unpack_point(data[4:7], data[7])
    for axis, name in enumerate("xyz"):
        if zero[axis] == one[axis]:
            raise DecodeError(f"Wii Remote accelerometer calibration: axis {name} has one-g equal to zero-g")
    return AccelCalibration(zero=zero, one=one, motor=bool(data[8] & 0x80), speaker_volume=data[8] & 0x7F)


def encode_accel_calibration(calibration: AccelCalibration) -> bytes:
    """The 10 EEPROM bytes for ``calibration``, checksum included."""
    check_range("speaker_volume", calibration.speaker_volume, 0, 0x7F)
    out = bytearray()
    for point in (calibration.zero, calibration.one):
        x, y, z = (check_range("calibration point", value, 0, 0x3FF) for value in point)
        out += bytes([x >> 2, y >> 2, z >> 2, (x & 3) << 4 | (y & 3) << 2 | (z & 3)])
    out.append((0x80 if calibration.motor else 0) | calibration.speaker_volume)
    out.append(_calibration_checksum(out))
    return bytes(out)


__all__ = [
    "VENDOR_ID",
    "PRODUCT_ID",
    "PRODUCT_ID_TR",
    "STATUS",
    "READ_REPLY",
    "ACK",
    "CORE",
    "CORE_ACCEL",
    "CORE_ACCEL_EXT16",
    "CORE_ACCEL_IR10_EXT6",
    "DATA_REPORT_IDS",
    "SET_LEDS",
    "SET_REPORTING_MODE",
    "REQUEST_STATUS",
    "WRITE_MEMORY",
    "READ_MEMORY",
    "SPACE_EEPROM",
    "SPACE_REGISTERS",
    "ACCEL_CALIBRATION_ADDRESS",
    "ACCEL_CALIBRATION_COPY_ADDRESS",
    "ACCEL_CALIBRATION_LENGTH",
    "MOTIONPLUS_ID_ADDRESS",
    "EXTENSION_ID_ADDRESS",
    "MOTIONPLUS_CALIBRATION_ADDRESS",
    "ACTIVE_MOTIONPLUS_CALIBRATION_ADDRESS",
    "MOTIONPLUS_CALIBRATION_LENGTH",
    "CHANNEL_DESCRIPTIONS",
    "Button",
    "BUTTON_MASK",
    "Vec3",
    "check_range",
    "WiimoteStatus",
    "WiimoteReadReply",
    "WiimoteAck",
    "WiimoteData",
    "WiimoteInput",
    "decode_input",
    "encode_input",
    "needs_reporting_mode_resend",
    "assemble_memory",
    "SetLeds",
    "SetReportingMode",
    "RequestStatus",
    "WriteMemory",
    "ReadMemory",
    "WiimoteOutput",
    "encode_output",
    "decode_output",
    "encode_reporting_mode",
    "encode_write_memory",
    "encode_read_memory",
    "read_accel_calibration_report",
    "AccelCalibration",
    "decode_accel_calibration",
    "encode_accel_calibration",
]
