"""Wii MotionPlus: activation reports, the 6-byte payload, counts to angular rate, and its calibration block.

Pure functions only. :func:`motionplus_activation_reports` activates it, :func:`decode_motionplus` decodes its
payload, :class:`MotionPlusScale` converts counts to rad/s, preferably from the device's own calibration block
(:func:`decode_motionplus_calibration`), otherwise with documented constants.
"""

from __future__ import annotations

import enum
import math
import struct
import zlib
from collections.abc import Callable
from dataclasses import dataclass

from limbkit import device_facts
from limbkit.devices.errors import DecodeError
from limbkit.devices.wiimote.reports import (
    EXTENSION_ID_ADDRESS,
    MOTIONPLUS_CALIBRATION_LENGTH,
    MOTIONPLUS_ID_ADDRESS,
    check_range,
    encode_read_memory,
    encode_write_memory,
)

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
    yaw, roll, pitch = (check_range(name, getattr(frame, name), 0, 0x3FFF) for name in ("yaw", "roll", "pitch"))
    return bytes(
        [
            yaw & 0xFF,
            roll & 0xFF,
            pitch & 0xFF,
            (yaw >> 6 & 0xFC) | frame.yaw_slow << 1 | frame.pitch_slow,
            (roll >> 6 & 0xFC) | frame.roll_slow << 1 | frame.extension_connected,
            (pitch >> 6 & 0xFC) | 0x02,
        ]
    )


def _per_axis(value: Callable[[int], float]) -> tuple[float, float, float]:
    """``value(axis)`` for the yaw, roll and pitch axis (0, 1, 2), as a triple."""
    return value(0), value(1), value(2)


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
    def kernel(cls) -> MotionPlusScale:
        """Linux ``hid-wiimote``'s constants."""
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
    def wiiuse(cls, zero_counts: tuple[float, float, float] = (8192.0, 8192.0, 8192.0)) -> MotionPlusScale:
        """The wiiuse library's constants, with ``zero_counts``."""
        zero = (zero_counts[0], zero_counts[1], zero_counts[2])
        return cls(
            slow=MotionPlusRange(zero, (20.0,) * 3),
            fast=MotionPlusRange(zero, (4.0,) * 3),
            source="wiiuse constants (20 and 4 counts per deg/s)",
        )

    @classmethod
    def from_calibration(cls, calibration: MotionPlusCalibration) -> MotionPlusScale:
        """Dolphin's conversion: ``(raw14 * 4 - zero16) / (scale16 - zero16) * degrees_div_6 * 6`` deg/s."""

        def range_of(block: MotionPlusCalibrationRange) -> MotionPlusRange:
            zero16 = (block.yaw_zero, block.roll_zero, block.pitch_zero)
            scale16 = (block.yaw_scale, block.roll_scale, block.pitch_scale)
            deg_s = block.degrees_div_6 * 6.0
            return MotionPlusRange(
                _per_axis(lambda axis: zero16[axis] / 4.0),
                _per_axis(lambda axis: (scale16[axis] - zero16[axis]) / 4.0 / deg_s),
            )

        return cls(
            slow=range_of(calibration.slow), fast=range_of(calibration.fast), source="MotionPlus calibration block"
        )

    def rates_deg_s(self, sample: MotionPlusSample) -> tuple[float, float, float]:
        """(yaw, roll, pitch) in deg/s, each axis scaled with its own range flag."""
        raw = (sample.yaw, sample.roll, sample.pitch)
        flags = (sample.yaw_slow, sample.roll_slow, sample.pitch_slow)

        def rate(axis: int) -> float:
            rng = self.slow if flags[axis] else self.fast
            return (raw[axis] - rng.zero_counts[axis]) / rng.counts_per_deg_s[axis]

        return _per_axis(rate)

    def rates_rad_s(self, sample: MotionPlusSample) -> tuple[float, float, float]:
        """(yaw, roll, pitch) in rad/s."""
        yaw, roll, pitch = self.rates_deg_s(sample)
        return math.radians(yaw), math.radians(roll), math.radians(pitch)


def motionplus_scale(calibration: MotionPlusCalibration | None = None) -> MotionPlusScale:
    """The device calibration's scale when there is one, else the kernel constants."""
    return MotionPlusScale.from_calibration(calibration) if calibration is not None else MotionPlusScale.kernel()


@dataclass(frozen=True)
class MotionPlusCalibrationRange:
    """One half of the MotionPlus calibration block: 16-bit-precision zeros and scales, and the rate (in units
    of 6 deg/s) that the scale values correspond to.
    """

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


def _motionplus_crc(block: bytes | bytearray) -> int:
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
            check_range("calibration value", value, 0, 0xFFFF)
        check_range("degrees_div_6", rng.degrees_div_6, 0, 0xFF)
        check_range("uid", uid, 0, 0xFF)
        struct.pack_into(">6HBB", block, offset, *values, rng.degrees_div_6, uid)
    crc = _motionplus_crc(block)
    struct.pack_into(">H", block, 0x0E, crc >> 16)
    struct.pack_into(">H", block, 0x1E, crc & 0xFFFF)
    return bytes(block)


__all__ = [
    "MotionPlusMode",
    "motionplus_activation_reports",
    "motionplus_deactivation_reports",
    "motionplus_detect_report",
    "extension_id_report",
    "identify_extension",
    "MotionPlusSample",
    "PassThroughFrame",
    "decode_motionplus",
    "encode_motionplus",
    "MotionPlusRange",
    "MotionPlusScale",
    "motionplus_scale",
    "MotionPlusCalibrationRange",
    "MotionPlusCalibration",
    "decode_motionplus_calibration",
    "encode_motionplus_calibration",
]
