"""Nintendo Wii Remote (RVL-CNT-01, -TR) and Wii MotionPlus: bytes to samples and back.

Pure functions only. Input reports (remote to host): :func:`decode_input` handles 0x20 status, 0x21 memory
read reply, 0x22 acknowledge and the data reports 0x30, 0x31, 0x35 and 0x37. Output reports (host to remote):
``encode_*`` build LEDs 0x11, reporting mode 0x12, status request 0x15, memory write 0x16 and read 0x17, and
:func:`decode_output` reads them back (for the device twin). The accelerometer is decoded at its full 10 bits
and converted with the EEPROM calibration (:func:`decode_accel_calibration`, checksum verified). The
MotionPlus is activated by :func:`motionplus_activation_reports`, its 6-byte payload is decoded by
:func:`decode_motionplus`, and :class:`MotionPlusScale` converts it to rad/s -- preferably from the device's
own calibration block (:func:`decode_motionplus_calibration`), otherwise with a documented constant.

Byte offsets include the report-id byte at offset 0 (as ``hidapi`` returns them); the layouts follow the
PROTOCOLS design note, section 2 (Linux ``hid-wiimote``, Dolphin, wiiuse, cwiid).

Raw sensor axes
---------------
Accelerometer: raw z points out of the face with the buttons (a remote lying flat, buttons up, reads about
+1 g on z, e.g. Dolphin's resting value 616 against the 512 zero) and raw y points along the remote towards
the IR camera (held upright, camera up, it reads +1 g on y). The sign of raw x (left or right) is
**unverified**: the references disagree on the handedness of the remote's axes. MotionPlus rates are returned
as yaw, roll and pitch counts exactly as the kernel, Dolphin and cwiid label them; their signs with respect to
the accelerometer axes are **unverified** without hardware. limbkit's sensor frame for the remote is
x along the remote towards the camera (raw y), z out of the button face (raw z), y = z cross x (to the left
when the buttons face up).

After any 0x20 status report the remote stops sending data reports until the reporting mode (0x12) is sent
again; a reader must re-send it (see :func:`needs_reporting_mode_resend`).
"""

from __future__ import annotations

import enum
import math
import struct
import zlib
from dataclasses import dataclass
from typing import Iterable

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
    STATUS: 7, READ_REPLY: 22, ACK: 5, CORE: 3, CORE_ACCEL: 6, CORE_ACCEL_EXT16: 22, CORE_ACCEL_IR10_EXT6: 22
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


def _check_range(name: str, value: int, low: int, high: int) -> int:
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
        _check_range("leds", sample.leds, 0, 15)
        _check_range("battery_raw", sample.battery_raw, 0, 255)
        flags = (
            sample.battery_low | sample.extension_connected << 1 | sample.speaker_enabled << 2
            | sample.ir_enabled << 3 | sample.leds << 4
        )
        return bytes([STATUS, low, high, flags, 0, 0, sample.battery_raw])
    if isinstance(sample, WiimoteReadReply):
        low, high = _button_bytes(sample.buttons)
        data = bytes(sample.data)
        if not 1 <= len(data) <= 16:
            raise ValueError(f"a read reply carries 1..16 bytes, got {len(data)}")
        _check_range("error", sample.error, 0, 15)
        _check_range("address", sample.address, 0, 0xFFFF)
        size_error = (len(data) - 1) << 4 | sample.error
        header = bytes([READ_REPLY, low, high, size_error, sample.address >> 8, sample.address & 0xFF])
        return header + data.ljust(16, b"\0")
    if isinstance(sample, WiimoteAck):
        low, high = _button_bytes(sample.buttons)
        _check_range("report_id", sample.report_id, 0, 255)
        _check_range("error", sample.error, 0, 255)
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
    x, y, z = (_check_range("accel", value, 0, 0x3FF) for value in sample.accel)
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
    _check_range("space", space, 0, 0xFE)
    if space & 0x01:
        raise ValueError("bit 0 of the address-space byte is the rumble flag; space must be even")
    return space


def encode_output(command: WiimoteOutput) -> bytes:
    """The output report (report id first, as written with ``hid_write``) for ``command``.

    Bit 0 of byte 1 of every output report is the rumble flag.
    """
    rumble = 1 if command.rumble else 0
    if isinstance(command, SetLeds):
        _check_range("leds", command.leds, 0, 15)
        return bytes([SET_LEDS, command.leds << 4 | rumble])
    if isinstance(command, SetReportingMode):
        if command.report_id not in range(0x30, 0x40):
            raise ValueError(f"data report ids are 0x30..0x3F, got 0x{command.report_id:02X}")
        return bytes([SET_REPORTING_MODE, (0x04 if command.continuous else 0) | rumble, command.report_id])
    if isinstance(command, RequestStatus):
        return bytes([REQUEST_STATUS, rumble])
    if isinstance(command, WriteMemory):
        space = _check_space(command.space)
        _check_range("address", command.address, 0, 0xFFFFFF)
        data = bytes(command.data)
        if not 1 <= len(data) <= 16:
            raise ValueError(f"a memory write carries 1..16 bytes, got {len(data)}")
        header = bytes([WRITE_MEMORY, space | rumble]) + command.address.to_bytes(3, "big") + bytes([len(data)])
        return header + data.ljust(16, b"\0")
    if isinstance(command, ReadMemory):
        space = _check_space(command.space)
        _check_range("address", command.address, 0, 0xFFFFFF)
        _check_range("size", command.size, 1, 0xFFFF)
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
    return encode_output(WriteMemory(space, address, bytes(data), rumble))


def encode_read_memory(address: int, size: int, *, space: int = SPACE_REGISTERS, rumble: bool = False) -> bytes:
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
        import numpy as np

        zero = np.asarray(self.zero, dtype=float)
        return (np.asarray(raw, dtype=float) - zero) / (np.asarray(self.one, dtype=float) - zero)


def _calibration_checksum(data: bytes) -> int:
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
        raise DecodeError(
            f"Wii Remote accelerometer calibration: checksum 0x{data[9]:02X}, computed 0x{expected:02X}"
        )
    zero = _unpack_point(data[0:3], data[3])
    one = _unpack_point(data[4:7], data[7])
    for axis, name in enumerate("xyz"):
        if zero[axis] == one[axis]:
            raise DecodeError(f"Wii Remote accelerometer calibration: axis {name} has one-g equal to zero-g")
    return AccelCalibration(zero=zero, one=one, motor=bool(data[8] & 0x80), speaker_volume=data[8] & 0x7F)


def encode_accel_calibration(calibration: AccelCalibration) -> bytes:
    """The 10 EEPROM bytes for ``calibration``, checksum included."""
    _check_range("speaker_volume", calibration.speaker_volume, 0, 0x7F)
    out = bytearray()
    for point in (calibration.zero, calibration.one):
        x, y, z = (_check_range("calibration point", value, 0, 0x3FF) for value in point)
        out += bytes([x >> 2, y >> 2, z >> 2, (x & 3) << 4 | (y & 3) << 2 | (z & 3)])
    out.append((0x80 if calibration.motor else 0) | calibration.speaker_volume)
    out.append(_calibration_checksum(out))
    return bytes(out)


# ----------------------------------------------------------------------------------------------------------
# MotionPlus: activation, payload, scaling, calibration block
# ----------------------------------------------------------------------------------------------------------


class MotionPlusMode(enum.IntEnum):
    """Value written to 0xA600FE to activate the MotionPlus."""

    MOTIONPLUS_ONLY = 0x04
    NUNCHUK_PASSTHROUGH = 0x05
    CLASSIC_PASSTHROUGH = 0x07


def motionplus_activation_reports(
    mode: MotionPlusMode = MotionPlusMode.MOTIONPLUS_ONLY, *, init_extension: bool = False, rumble: bool = False
) -> list[bytes]:
    """The memory-write output reports that activate an (inactive) MotionPlus, in order.

    With ``init_extension`` the sequence starts by initialising and unencrypting a normal extension
    (0x55 to 0xA400F0, 0x00 to 0xA400FB). Then: 0x55 to 0xA600F0 and 0x00 to 0xA600FB (init, no encryption),
    and ``mode`` to 0xA600FE (activate). The remote answers each write with an ack (0x22), and the activation
    with a status report (0x20) after which the reporting mode must be sent again. Detect the MotionPlus first
    with :func:`motionplus_detect_report` and verify it afterwards with :func:`extension_id_report`.
    """
    mode = MotionPlusMode(mode)
    writes: list[tuple[int, int]] = []
    if init_extension:
        writes += [(0xA400F0, 0x55), (0xA400FB, 0x00)]
    writes += [(0xA600F0, 0x55), (0xA600FB, 0x00), (0xA600FE, int(mode))]
    return [encode_write_memory(address, bytes([value]), rumble=rumble) for address, value in writes]


def motionplus_deactivation_reports(*, rumble: bool = False) -> list[bytes]:
    """Deactivate an active MotionPlus (0x55 to 0xA400F0)."""
    return [encode_write_memory(0xA400F0, b"\x55", rumble=rumble)]


def motionplus_detect_report(*, rumble: bool = False) -> bytes:
    """Read the 6 identification bytes of an inactive MotionPlus at 0xA600FA."""
    return encode_read_memory(MOTIONPLUS_ID_ADDRESS, 6, rumble=rumble)


def extension_id_report(*, rumble: bool = False) -> bytes:
    """Read the 6 identification bytes of the active extension at 0xA400FA."""
    return encode_read_memory(EXTENSION_ID_ADDRESS, 6, rumble=rumble)


def identify_extension(identifier: bytes) -> str:
    """Name the 6 identification bytes read at 0xA600FA or 0xA400FA.

    Returns ``"motionplus-inactive"`` (``00 00 A6 20 00 05``, or ``xx 00 A4 20 00 05`` built in),
    ``"motionplus"`` (``00 00 A4 20 04 05``), ``"motionplus-nunchuk"`` (``.. 05 05``), ``"motionplus-classic"``
    (``.. 07 05``), or ``"unknown"``.
    """
    identifier = bytes(identifier)
    if len(identifier) != 6:
        raise DecodeError(f"Wii extension id: expected 6 bytes, got {len(identifier)}")
    if identifier in (bytes.fromhex("0000A6200005"),) or identifier[1:] == bytes.fromhex("00A4200005"):
        return "motionplus-inactive"
    if identifier[:4] == bytes.fromhex("0000A420") and identifier[5] == 0x05:
        names = {0x04: "motionplus", 0x05: "motionplus-nunchuk", 0x07: "motionplus-classic"}
        return names.get(identifier[4], "unknown")
    return "unknown"


@dataclass(frozen=True)
class MotionPlusSample:
    """One MotionPlus frame: 14-bit unsigned rates (about 8192 at rest) and their range flags.

    ``*_slow`` True means the slow, high-precision range. ``extension_connected`` reports an accessory on the
    pass-through port.
    """

    yaw: int
    roll: int
    pitch: int
    yaw_slow: bool
    roll_slow: bool
    pitch_slow: bool
    extension_connected: bool = False


@dataclass(frozen=True)
class PassThroughFrame:
    """An extension frame interleaved with MotionPlus frames in pass-through mode (byte 5 bit 1 clear).

    ``data`` is the 6 bytes as received (re-packed by the MotionPlus; not decoded here).
    """

    data: bytes


def decode_motionplus(extension: bytes) -> MotionPlusSample | PassThroughFrame:
    """Decode the 6-byte MotionPlus payload (``WiimoteData.extension[:6]`` of a 0x35 or 0x37 report).

    Raises
    ------
    DecodeError
        Fewer than 6 bytes, or byte 5 bit 0 set (an invalid frame, sent e.g. during hot-plugging; the kernel
        drops these).
    """
    data = bytes(extension)
    if len(data) < 6:
        raise DecodeError(f"MotionPlus payload: expected 6 bytes, got {len(data)}")
    data = data[:6]
    if data[5] & 0x01:
        raise DecodeError("MotionPlus payload: invalid frame (byte 5 bit 0 set)")
    if not data[5] & 0x02:
        return PassThroughFrame(data)
    return MotionPlusSample(
        yaw=data[0] | (data[3] & 0xFC) << 6,
        roll=data[1] | (data[4] & 0xFC) << 6,
        pitch=data[2] | (data[5] & 0xFC) << 6,
        yaw_slow=bool(data[3] & 0x02),
        roll_slow=bool(data[4] & 0x02),
        pitch_slow=bool(data[3] & 0x01),
        extension_connected=bool(data[4] & 0x01),
    )


def encode_motionplus(frame: MotionPlusSample | PassThroughFrame) -> bytes:
    """The 6 payload bytes for ``frame`` (inverse of :func:`decode_motionplus`)."""
    if isinstance(frame, PassThroughFrame):
        data = bytes(frame.data)
        if len(data) != 6 or data[5] & 0x03:
            raise ValueError("a pass-through frame is 6 bytes with byte 5 bits 0 and 1 clear")
        return data
    yaw, roll, pitch = (_check_range(name, getattr(frame, name), 0, 0x3FFF) for name in ("yaw", "roll", "pitch"))
    return bytes([
        yaw & 0xFF,
        roll & 0xFF,
        pitch & 0xFF,
        (yaw >> 6 & 0xFC) | frame.yaw_slow << 1 | frame.pitch_slow,
        (roll >> 6 & 0xFC) | frame.roll_slow << 1 | frame.extension_connected,
        (pitch >> 6 & 0xFC) | 0x02,
    ])


@dataclass(frozen=True)
class MotionPlusRange:
    """Zero (14-bit counts) and sensitivity (counts per deg/s) of one MotionPlus range, per (yaw, roll, pitch)."""

    zero_counts: tuple[float, float, float]
    counts_per_deg_s: tuple[float, float, float]


@dataclass(frozen=True)
class MotionPlusScale:
    """MotionPlus counts to angular rate, one :class:`MotionPlusRange` per speed range.

    The references disagree on the sensitivity, so it is a parameter. Prefer
    :meth:`from_calibration` (the device's own block); :meth:`kernel` (Linux ``hid-wiimote``: 8192/440 slow,
    8192/2000 fast counts per deg/s, zero 8192) and :meth:`wiiuse` (20 and 4 counts per deg/s) are the
    documented fallbacks.
    """

    slow: MotionPlusRange
    fast: MotionPlusRange
    source: str

    @classmethod
    def kernel(cls) -> "MotionPlusScale":
        return cls(
            slow=MotionPlusRange(
                (device_facts.MOTIONPLUS_ZERO_COUNTS,) * 3, (device_facts.MOTIONPLUS_SLOW_COUNTS_PER_DEG_S,) * 3
            ),
            fast=MotionPlusRange(
                (device_facts.MOTIONPLUS_ZERO_COUNTS,) * 3, (device_facts.MOTIONPLUS_FAST_COUNTS_PER_DEG_S,) * 3
            ),
            source="linux hid-wiimote constants (+-440 deg/s slow, +-2000 deg/s fast)",
        )

    @classmethod
    def wiiuse(cls, zero_counts: tuple[float, float, float] = (8192.0, 8192.0, 8192.0)) -> "MotionPlusScale":
        return cls(
            slow=MotionPlusRange(tuple(zero_counts), (20.0,) * 3),
            fast=MotionPlusRange(tuple(zero_counts), (4.0,) * 3),
            source="wiiuse constants (20 and 4 counts per deg/s)",
        )

    @classmethod
    def from_calibration(cls, calibration: "MotionPlusCalibration") -> "MotionPlusScale":
        """Dolphin's conversion: ``(raw14 * 4 - zero16) / (scale16 - zero16) * degrees_div_6 * 6`` deg/s."""
        ranges = []
        for block in (calibration.slow, calibration.fast):
            zero16 = (block.yaw_zero, block.roll_zero, block.pitch_zero)
            scale16 = (block.yaw_scale, block.roll_scale, block.pitch_scale)
            deg_s = block.degrees_div_6 * 6.0
            ranges.append(MotionPlusRange(
                tuple(z / 4.0 for z in zero16),
                tuple((s - z) / 4.0 / deg_s for z, s in zip(zero16, scale16)),
            ))
        return cls(slow=ranges[0], fast=ranges[1], source="MotionPlus calibration block")

    def rates_deg_s(self, sample: MotionPlusSample) -> tuple[float, float, float]:
        """(yaw, roll, pitch) in deg/s, each axis scaled with its own range flag."""
        raw = (sample.yaw, sample.roll, sample.pitch)
        flags = (sample.yaw_slow, sample.roll_slow, sample.pitch_slow)
        out = []
        for axis in range(3):
            rng = self.slow if flags[axis] else self.fast
            out.append((raw[axis] - rng.zero_counts[axis]) / rng.counts_per_deg_s[axis])
        return tuple(out)

    def rates_rad_s(self, sample: MotionPlusSample) -> tuple[float, float, float]:
        """(yaw, roll, pitch) in rad/s."""
        return tuple(math.radians(value) for value in self.rates_deg_s(sample))


def motionplus_scale(calibration: "MotionPlusCalibration | None" = None) -> MotionPlusScale:
    """The device calibration's scale when there is one, else the kernel constants."""
    return MotionPlusScale.from_calibration(calibration) if calibration is not None else MotionPlusScale.kernel()


@dataclass(frozen=True)
class MotionPlusCalibrationRange:
    """One half of the MotionPlus calibration block: 16-bit-precision zeros and scales, and the rate (in units
    of 6 deg/s) that the scale values correspond to."""

    yaw_zero: int
    roll_zero: int
    pitch_zero: int
    yaw_scale: int
    roll_scale: int
    pitch_scale: int
    degrees_div_6: int


@dataclass(frozen=True)
class MotionPlusCalibration:
    """The 32-byte MotionPlus calibration block (Dolphin ``MotionPlus::CalibrationData`` layout)."""

    fast: MotionPlusCalibrationRange
    slow: MotionPlusCalibrationRange
    uid_1: int = 0
    uid_2: int = 0


def _motionplus_crc(block: bytes) -> int:
    # CRC-32 (zlib) over bytes 0x00-0x0D, continued over 0x10-0x1D.
    return zlib.crc32(block[0x10:0x1E], zlib.crc32(block[0x00:0x0E]))


def decode_motionplus_calibration(block: bytes, *, verify_crc: bool = True) -> MotionPlusCalibration:
    """Decode the 32-byte calibration read at 0xA60020 (inactive) or 0xA40020 (active).

    Raises
    ------
    DecodeError
        Not 32 bytes, CRC mismatch (unless ``verify_crc`` is False), or a degenerate range (scale equal to zero
        or a zero rate).
    """
    block = bytes(block)
    if len(block) != MOTIONPLUS_CALIBRATION_LENGTH:
        raise DecodeError(f"MotionPlus calibration: expected 32 bytes, got {len(block)}")
    if verify_crc:
        stored = struct.unpack_from(">H", block, 0x0E)[0] << 16 | struct.unpack_from(">H", block, 0x1E)[0]
        computed = _motionplus_crc(block)
        if stored != computed:
            raise DecodeError(f"MotionPlus calibration: CRC 0x{stored:08X} stored, 0x{computed:08X} computed")
    ranges = []
    for name, offset in (("fast", 0x00), ("slow", 0x10)):
        values = struct.unpack_from(">6HB", block, offset)
        rng = MotionPlusCalibrationRange(*values)
        if rng.degrees_div_6 == 0:
            raise DecodeError(f"MotionPlus calibration: {name} range has a zero reference rate")
        for axis in ("yaw", "roll", "pitch"):
            if getattr(rng, f"{axis}_scale") == getattr(rng, f"{axis}_zero"):
                raise DecodeError(f"MotionPlus calibration: {name} {axis} scale equals its zero")
        ranges.append(rng)
    return MotionPlusCalibration(fast=ranges[0], slow=ranges[1], uid_1=block[0x0D], uid_2=block[0x1D])


def encode_motionplus_calibration(calibration: MotionPlusCalibration) -> bytes:
    """The 32-byte block for ``calibration``, CRC included."""
    block = bytearray(MOTIONPLUS_CALIBRATION_LENGTH)
    for rng, offset, uid in ((calibration.fast, 0x00, calibration.uid_1), (calibration.slow, 0x10, calibration.uid_2)):
        values = [rng.yaw_zero, rng.roll_zero, rng.pitch_zero, rng.yaw_scale, rng.roll_scale, rng.pitch_scale]
        for value in values:
            _check_range("calibration value", value, 0, 0xFFFF)
        _check_range("degrees_div_6", rng.degrees_div_6, 0, 0xFF)
        _check_range("uid", uid, 0, 0xFF)
        struct.pack_into(">6HBB", block, offset, *values, rng.degrees_div_6, uid)
    crc = _motionplus_crc(block)
    struct.pack_into(">H", block, 0x0E, crc >> 16)
    struct.pack_into(">H", block, 0x1E, crc & 0xFFFF)
    return bytes(block)


__all__ = [
    "ACCEL_CALIBRATION_ADDRESS",
    "AccelCalibration",
    "Button",
    "MotionPlusCalibration",
    "MotionPlusCalibrationRange",
    "MotionPlusMode",
    "MotionPlusRange",
    "MotionPlusSample",
    "MotionPlusScale",
    "PassThroughFrame",
    "ReadMemory",
    "RequestStatus",
    "SetLeds",
    "SetReportingMode",
    "WiimoteAck",
    "WiimoteData",
    "WiimoteReadReply",
    "WiimoteStatus",
    "WriteMemory",
    "assemble_memory",
    "decode_accel_calibration",
    "decode_input",
    "decode_motionplus",
    "decode_motionplus_calibration",
    "decode_output",
    "encode_accel_calibration",
    "encode_input",
    "encode_motionplus",
    "encode_motionplus_calibration",
    "encode_output",
    "encode_read_memory",
    "encode_reporting_mode",
    "encode_write_memory",
    "extension_id_report",
    "identify_extension",
    "motionplus_activation_reports",
    "motionplus_deactivation_reports",
    "motionplus_detect_report",
    "motionplus_scale",
    "needs_reporting_mode_resend",
    "read_accel_calibration_report",
]
