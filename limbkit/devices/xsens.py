"""Xsens MTx (Xbus protocol): framing, configuration messages, MTData, a stream parser, MT Manager exports.

Pure functions and one incremental parser; the only I/O is reading an export file the caller names:

* Framing: :func:`encode_frame` / :func:`decode_frame` for ``FA BID MID LEN [LENH LENL] DATA CS``, with the
  extended length (LEN = 0xFF then a 2-byte big-endian length) and the checksum (sum of BID..CS = 0 mod 256).
* :class:`XbusStreamParser`: feed it bytes as they arrive, get complete frames; it resynchronises after
  garbage or a bad checksum and counts what it skipped.
* Configuration and mode messages (GoToConfig, GoToMeasurement, SetOutputMode, SetOutputSettings, SetPeriod,
  ReqDID, ...): one builder per message, and decoders for the replies, including the 0x0D Configuration.
* Legacy MTData (0x32) for every output mode and settings an MTx supports: raw ADC counts, calibrated data,
  quaternion / Euler / matrix orientation, in float32, 12.20 or 16.32 fixed point or float64, with the
  16-bit sample counter (see :func:`unwrap_counter` for its wrap-around), for a single MT or an Xbus Master
  carrying several.
* MTData2 (0x36, Mark IV devices such as the MTi-300 of the public captures): split into (data id, payload)
  items.
* :func:`read_mtmanager_txt`: the tab-separated text export of Xsens MT Manager.

All multi-byte values are big-endian. The layouts follow the PROTOCOLS design note, section 3 (ethz
``mtdevice.py``, the Xsens CMT code in MRPT, einride/xsens-go captures).

Frames
------
The sensor frame S is fixed to the housing; the MTx global frame is North-West-Up (x magnetic north, y west,
z up), the same as limbkit's. Quaternions are scalar first and rotate S to G (``v_G = R_GS v_S``), which is
limbkit's convention, so MTx orientation needs no conversion. Euler angles arrive as (roll, pitch, yaw) in
degrees of the Z-Y'-X'' sequence. The matrix arrives as nine values a..i; :attr:`MTDataSample.matrix` keeps the
wire order, and whether Xsens means rows or columns is unverified on hardware (see the design note).
"""

from __future__ import annotations

import bisect
import enum
import re
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

from limbkit import device_facts
from limbkit.devices.errors import DecodeError

PREAMBLE = 0xFA
BID_MASTER = 0xFF
"""Bus id of the host / master; a directly connected MT also uses it. MTs behind an Xbus Master are 1, 2, ..."""
EXTENDED_LENGTH = 0xFF
MAX_SHORT_LENGTH = 254
MAX_DATA_LENGTH = 8192
"""Largest data length the Xsens CMT code accepts; the stream parser's default limit."""

PERIOD_CLOCK_HZ = 115200
"""SetPeriod counts in units of 1/115200 s (1152 = 100 Hz, the default)."""
DEFAULT_PERIOD = 1152
COUNTER_MODULUS = 65536

CHANNEL_DESCRIPTIONS = device_facts.XSENS_CHANNEL_DESCRIPTIONS


class MID(enum.IntEnum):
    """Message identifiers used with the MTx. A reply or acknowledge has the request's MID + 1; a request
    for a setting uses the Set MID with no data (e.g. ReqOutputMode = SetOutputMode with LEN 0)."""

    REQ_DID = 0x00
    DEVICE_ID = 0x01
    SET_PERIOD = 0x04
    SET_PERIOD_ACK = 0x05
    REQ_DATA_LENGTH = 0x0A
    DATA_LENGTH = 0x0B
    REQ_CONFIGURATION = 0x0C
    CONFIGURATION = 0x0D
    GO_TO_MEASUREMENT = 0x10
    GO_TO_MEASUREMENT_ACK = 0x11
    REQ_FW_REV = 0x12
    FIRMWARE_REV = 0x13
    SET_BAUDRATE = 0x18
    SET_BAUDRATE_ACK = 0x19
    REQ_PRODUCT_CODE = 0x1C
    PRODUCT_CODE = 0x1D
    GO_TO_CONFIG = 0x30
    GO_TO_CONFIG_ACK = 0x31
    MTDATA = 0x32
    REQ_DATA = 0x34
    MTDATA2 = 0x36
    WAKE_UP = 0x3E
    WAKE_UP_ACK = 0x3F
    RESET = 0x40
    RESET_ACK = 0x41
    ERROR = 0x42
    RESET_ORIENTATION = 0xA4
    RESET_ORIENTATION_ACK = 0xA5
    SET_OUTPUT_CONFIGURATION = 0xC0
    SET_OUTPUT_CONFIGURATION_ACK = 0xC1
    SET_OUTPUT_MODE = 0xD0
    SET_OUTPUT_MODE_ACK = 0xD1
    SET_OUTPUT_SETTINGS = 0xD2
    SET_OUTPUT_SETTINGS_ACK = 0xD3
    SET_OUTPUT_SKIP_FACTOR = 0xD4
    SET_OUTPUT_SKIP_FACTOR_ACK = 0xD5
    SET_ERROR_MODE = 0xDA
    SET_ERROR_MODE_ACK = 0xDB


BAUDRATE_CODES = {
    0x00: 460800, 0x01: 230400, 0x02: 115200, 0x04: 57600, 0x05: 38400, 0x07: 19200, 0x09: 9600, 0x80: 921600
}
"""SetBaudrate codes of the MTx-era CMT code (0x02, 115200 Bd, is the default)."""


class ResetMethod(enum.IntEnum):
    """Argument of ResetOrientation (0xA4)."""

    STORE = 0
    HEADING = 1
    GLOBAL = 2
    OBJECT = 3
    ALIGN = 4


# ----------------------------------------------------------------------------------------------------------
# Framing
# ----------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class XbusFrame:
    """One Xbus message. ``raw`` is the bytes as received (empty for frames built in code); it does not take
    part in comparisons."""

    bid: int
    mid: int
    data: bytes = b""
    raw: bytes = field(default=b"", compare=False, repr=False)

    def to_bytes(self) -> bytes:
        """The bytes received, or the canonical encoding for a frame built in code."""
        return self.raw or encode_frame(self.mid, self.data, bid=self.bid)


def checksum(body: bytes) -> int:
    """Checksum byte for ``body`` = BID..last data byte: the sum of body and checksum is 0 mod 256."""
    return -sum(body) & 0xFF


def encode_frame(mid: int, data: bytes = b"", *, bid: int = BID_MASTER) -> bytes:
    """Encode one Xbus message; data longer than 254 bytes uses the extended length.

    Raises
    ------
    ValueError
        BID or MID outside 0..255, or more than 65535 data bytes.
    """
    data = bytes(data)
    if not 0 <= bid <= 0xFF or not 0 <= mid <= 0xFF:
        raise ValueError(f"BID and MID are single bytes, got BID {bid!r} MID {mid!r}")
    if len(data) <= MAX_SHORT_LENGTH:
        body = bytes([bid, mid, len(data)]) + data
    elif len(data) <= 0xFFFF:
        body = bytes([bid, mid, EXTENDED_LENGTH, len(data) >> 8, len(data) & 0xFF]) + data
    else:
        raise ValueError(f"an Xbus message carries at most 65535 data bytes, got {len(data)}")
    return bytes([PREAMBLE]) + body + bytes([checksum(body)])


def decode_frame(message: bytes) -> XbusFrame:
    """Decode exactly one Xbus message.

    Raises
    ------
    DecodeError
        Missing preamble, a length that does not match the bytes given, or a bad checksum.
    """
    message = bytes(message)
    if len(message) < 5:
        raise DecodeError(f"Xbus message: {len(message)} bytes is shorter than the 5-byte minimum")
    if message[0] != PREAMBLE:
        raise DecodeError(f"Xbus message: starts with 0x{message[0]:02X}, expected the preamble 0xFA")
    length, header = message[3], 4
    if length == EXTENDED_LENGTH:
        if len(message) < 7:
            raise DecodeError("Xbus message: extended length announced but the message is too short to hold it")
        length, header = message[4] << 8 | message[5], 6
    if len(message) != header + length + 1:
        raise DecodeError(
            f"Xbus message MID 0x{message[2]:02X}: length field says {length} data bytes, "
            f"the message holds {len(message) - header - 1}"
        )
    if sum(message[1:]) & 0xFF:
        raise DecodeError(
            f"Xbus message MID 0x{message[2]:02X}: bad checksum 0x{message[-1]:02X} "
            f"(expected 0x{checksum(message[1:-1]):02X})"
        )
    return XbusFrame(bid=message[1], mid=message[2], data=message[header:-1], raw=message)


class XbusStreamParser:
    """Incremental Xbus parser: :meth:`feed` it bytes as they arrive and it returns the complete frames.

    It searches for the preamble, reads the (possibly extended) length, waits until the whole frame has
    arrived and keeps it when the checksum holds. On a bad checksum it skips the preamble byte only, since a
    real frame may start inside the rejected bytes, and searches again.

    An 8-bit checksum lets about one in 256 random candidates pass. To keep such a candidate from
    swallowing real frames, a valid frame is accepted at once only when no other valid frame starts inside
    it and the next bytes begin another valid (or still incomplete) frame, or nothing follows yet (a reply
    to a request is usually the last thing the device sent). Otherwise the parser looks at a fixed window of
    bytes after the frame and keeps it only if that explains at least as many frames as skipping it, ties
    broken by how familiar the frames look (bus id, MID, length seen before) and then by how many of them sit
    back to back (real frames follow one another without gaps; a false frame made of the tail of a corrupted
    frame and the head of the next one does not end where a real frame starts).

    The frames returned do not depend on how the bytes are split into calls to :meth:`feed`: a complete frame
    inside which another candidate starts that has not fully arrived yet is held back until that candidate
    has arrived, and an ambiguous frame until its whole look-ahead window has. Feeding ``b""`` says the line
    has been idle (a read that timed out with nothing): the frames held back only for look-ahead are then
    decided with the bytes present, so a reply that ends what the device sent is not held back. :meth:`close`
    does the same at the end of a stream. An incomplete candidate whose announced length spans two
    consecutive valid frames is dropped without waiting for its end, and an extended length below 255 (which
    no device sends) marks garbage.

    Parameters
    ----------
    max_data_length : int
        Longer announced lengths are treated as garbage at once instead of waiting for that many bytes.
    bids : iterable of int, optional
        Accept only these bus ids. The default accepts 0x01..0xFF: 0xFF is the master / a direct MT and
        0x01.. the MTs behind an Xbus Master, while 0x00 addresses nothing. (Rejecting it matters: a
        corrupted byte turning into 0xFA before four zero bytes, common in MTData payloads, would otherwise
        read as a valid empty frame ``FA 00 00 00 00``.)

    Attributes
    ----------
    frames : int
        Frames returned so far.
    bytes_skipped : int
        Bytes discarded because they belong to no valid frame.
    bad_checksums : int
        Complete candidate frames rejected for their checksum (a corrupted frame, or garbage that looked like
        a header).
    """

    def __init__(self, *, max_data_length: int = MAX_DATA_LENGTH, bids: Iterable[int] | None = None) -> None:
        if not 0 <= max_data_length <= 0xFFFF:
            raise ValueError(f"max_data_length must be in 0..65535, got {max_data_length}")
        self.max_data_length = max_data_length
        self.bids = frozenset(range(1, 256)) if bids is None else frozenset(bids)
        self._buffer = bytearray()
        self._last_stall_scan = -64
        self._seen: dict[tuple[int, int], set[int]] = {}
        self._last_end = -1  # buffer index where the last accepted frame ended (-1: not in the buffer)
        self.frames = 0
        self.bytes_skipped = 0
        self.bad_checksums = 0

    @property
    def pending(self) -> int:
        """Bytes held back, waiting for the rest of a frame."""
        return len(self._buffer)

    def _frame_at(self, buf: bytearray, start: int) -> int | None:
        """End index of the frame whose preamble is at ``start``: None if it has not fully arrived yet,
        -1 if its header is not acceptable (bus id, length limit), -2 if its checksum fails."""
        available = len(buf) - start
        if available < 4:
            return None
        if buf[start + 1] not in self.bids:
            return -1
        length, header = buf[start + 3], 4
        if length == EXTENDED_LENGTH:
            if available < 6:
                return None
            length, header = buf[start + 4] << 8 | buf[start + 5], 6
            if length <= MAX_SHORT_LENGTH:
                return -1  # devices use the extended form only when they must; this is garbage
        if length > self.max_data_length:
            return -1
        end = start + header + length + 1
        if end > len(buf):
            return None
        return end if not sum(buf[start + 1 : end]) & 0xFF else -2

    def _confirmed(self, buf: bytearray, end: int) -> bool:
        """Whether what follows a frame ending at ``end`` looks like the start of the next one: nothing yet,
        or a preamble that begins a valid (or still incomplete) frame."""
        if end >= len(buf):
            return True
        if buf[end] != PREAMBLE:
            return False
        following = self._frame_at(buf, end)
        return following is None or following > 0

    def _pending_inside(self, buf: bytearray, start: int, end: int) -> bool:
        """Whether a candidate that has not fully arrived (nor been refused by its header) starts inside
        (start, end): deciding before it completes would depend on where the stream was cut."""
        position = buf.find(PREAMBLE, start + 1, end)
        while position >= 0:
            if self._frame_at(buf, position) is None:
                return True
            position = buf.find(PREAMBLE, position + 1, end)
        return False

    @staticmethod
    def _window_end(start: int, end: int) -> int:
        """End of the look-ahead window of an ambiguous frame [start, end): one maximal short frame beyond it."""
        return end + max(MAX_SHORT_LENGTH + 8, end - start)

    def _valid_frame_inside(self, buf: bytearray, start: int, end: int) -> bool:
        """Whether a complete valid frame starts inside (start, end)."""
        position = buf.find(PREAMBLE, start + 1, end)
        while position >= 0:
            inner_end = self._frame_at(buf, position)
            if inner_end is not None and inner_end > 0:
                return True
            position = buf.find(PREAMBLE, position + 1, end)
        return False

    def _accept_ambiguous(self, buf: bytearray, start: int, end: int) -> bool:
        """Decide on a valid frame [start, end) that is not followed by another frame, or that has another
        valid frame starting inside it.

        Compares, over the look-ahead window (one maximal short frame beyond ``end``, or what is buffered at
        the end of the stream or after an idle line), the best tiling with non-overlapping valid frames that
        keeps this frame against the best one that skips it: most frames first, then frames whose bus id, MID
        and length look like those already received, then most frames that start where the previous one
        ended (the frame at ``start`` counts when it starts where the last accepted frame ended), then most
        bytes covered. A false candidate that swallowed the start of real frames loses to the tiling that
        keeps them; a real frame followed by garbage wins; a false frame that ties with a real one on count
        and looks loses on contiguity, since it cannot both start and end where real frames do.
        """
        window_end = min(len(buf), self._window_end(start, end))
        positions = []
        position = buf.find(PREAMBLE, start, window_end)
        while position >= 0:
            positions.append(position)
            position = buf.find(PREAMBLE, position + 1, window_end)
        zero = (0, 0, 0, 0)
        best: dict[int, tuple[int, int, int, int]] = {}  # best tiling of the bytes from a preamble on
        first: dict[int, tuple[int, int, int, int] | None] = {}  # best tiling whose first frame is there

        def best_from(index: int) -> tuple[int, int, int, int]:
            # best score of the bytes from index on: that of the first preamble at or after it
            k = bisect.bisect_left(positions, index)
            return best[positions[k]] if k < len(positions) else zero

        for p in reversed(positions):
            skip = best_from(p + 1)
            frame_end = end if p == start else self._frame_at(buf, p)
            take = None
            if frame_end is not None and 0 < frame_end <= window_end:
                rest = best_from(frame_end)
                adjacent = first.get(frame_end)
                if adjacent is not None:
                    # the next frame starts exactly where this one ends: one more contiguous pair
                    joined = (adjacent[0], adjacent[1], adjacent[2] + 1, adjacent[3])
                    rest = max(rest, joined)
                after = p == start and start == self._last_end
                take = (1 + rest[0], self._familiarity(buf, p, frame_end) + rest[1], rest[2] + after,
                        frame_end - p + rest[3])
            first[p] = take
            best[p] = max(skip, take) if take is not None else skip
        take, skip = first[start], best_from(start + 1)
        return take >= skip

    def _familiarity(self, buf: bytearray, start: int, end: int) -> int:
        """2 if frames with this bus id, MID and length were accepted before, 1 for the bus id and MID only."""
        key = (buf[start + 1], buf[start + 2])
        if key not in self._seen:
            return 0
        return 2 if end - start in self._seen[key] else 1

    def _stalled_by_garbage(self, buf: bytearray, start: int) -> bool:
        """Whether the incomplete candidate at ``start`` is most likely garbage: two consecutive valid frames
        already sit inside the bytes it would span. (A corrupted length byte can otherwise hold frames back
        until up to ``max_data_length`` bytes have arrived.)"""
        if len(buf) - self._last_stall_scan < 64:
            return False  # rescan only after some new bytes, so byte-by-byte feeding stays linear
        self._last_stall_scan = len(buf)
        position = start + 1
        while True:
            position = buf.find(PREAMBLE, position)
            if position < 0:
                return False
            end = self._frame_at(buf, position)
            if end is not None and end > 0:
                following = self._frame_at(buf, end) if end < len(buf) and buf[end] == PREAMBLE else None
                if following is not None and following > 0:
                    return True
            position += 1

    def _parse(self, final: bool, idle: bool = False) -> list[XbusFrame]:
        buf = self._buffer
        out: list[XbusFrame] = []
        position = 0
        while True:
            start = buf.find(PREAMBLE, position)
            if start < 0:
                self.bytes_skipped += len(buf) - position
                position = len(buf)
                break
            self.bytes_skipped += start - position
            position = start
            end = self._frame_at(buf, start)
            if end is None:
                if not final and not self._stalled_by_garbage(buf, start):
                    break  # wait for the rest of the frame
                end = -1  # it can never complete (end of stream) or is garbage: skip its preamble
            if end < 0:
                if end == -2:
                    self.bad_checksums += 1
                # Skip the preamble byte only: a real frame may begin inside the rejected bytes.
                self.bytes_skipped += 1
                position = start + 1
                continue
            if not (final or idle) and self._pending_inside(buf, start, end):
                break  # a candidate inside has not arrived yet: decide once it has
            ambiguous = not self._confirmed(buf, end) or self._valid_frame_inside(buf, start, end)
            if ambiguous and not (final or idle) and len(buf) < self._window_end(start, end):
                break  # decide with the whole look-ahead window, as if the bytes had come in one piece
            if ambiguous and not self._accept_ambiguous(buf, start, end):
                self.bytes_skipped += 1
                position = start + 1
                continue
            raw = bytes(buf[start:end])
            header = 6 if raw[3] == EXTENDED_LENGTH else 4
            out.append(XbusFrame(bid=raw[1], mid=raw[2], data=raw[header:-1], raw=raw))
            lengths = self._seen.setdefault((raw[1], raw[2]), set())
            if len(lengths) < 64:  # bounded memory on a stream of ever-changing lengths
                lengths.add(len(raw))
            self.frames += 1
            position = end
            self._last_end = end
        del buf[:position]
        self._last_end = self._last_end - position if self._last_end >= position else -1
        self._last_stall_scan = max(self._last_stall_scan - position, -64)
        return out

    def feed(self, data: bytes) -> list[XbusFrame]:
        """Add received bytes; return the frames completed by them, in order. Never raises on bad input.

        ``b""`` means the line was idle (a read timed out with nothing): frames held back only for look-ahead
        or for a candidate starting inside them are decided with the bytes present, while a frame that has
        not fully arrived is still waited for.
        """
        if data:
            self._buffer += data
            return self._parse(final=False)
        return self._parse(final=False, idle=True)

    def close(self) -> list[XbusFrame]:
        """End of stream: return the frames still held back behind a candidate that can no longer complete;
        the bytes of a truncated last frame count as skipped."""
        frames = self._parse(final=True)
        self.bytes_skipped += len(self._buffer)
        self._buffer.clear()
        return frames


def split_frames(stream: bytes) -> tuple[list[XbusFrame], XbusStreamParser]:
    """Parse a whole captured byte stream; return the frames and the parser (for its counters)."""
    parser = XbusStreamParser()
    frames = parser.feed(stream)
    frames += parser.close()
    return frames, parser


# ----------------------------------------------------------------------------------------------------------
# Configuration and mode messages
# ----------------------------------------------------------------------------------------------------------


def _u16(value: int, name: str) -> bytes:
    if not isinstance(value, int) or not 0 <= value <= 0xFFFF:
        raise ValueError(f"{name} must be an unsigned 16-bit integer, got {value!r}")
    return struct.pack(">H", value)


def _u32(value: int, name: str) -> bytes:
    if not isinstance(value, int) or not 0 <= value <= 0xFFFFFFFF:
        raise ValueError(f"{name} must be an unsigned 32-bit integer, got {value!r}")
    return struct.pack(">I", value)


def go_to_config() -> bytes:
    """``FA FF 30 00 D1``; send repeatedly while the device streams until GoToConfigAck (0x31) arrives."""
    return encode_frame(MID.GO_TO_CONFIG)


def go_to_measurement() -> bytes:
    return encode_frame(MID.GO_TO_MEASUREMENT)


def req_device_id() -> bytes:
    return encode_frame(MID.REQ_DID)


def req_product_code() -> bytes:
    return encode_frame(MID.REQ_PRODUCT_CODE)


def req_firmware_rev() -> bytes:
    return encode_frame(MID.REQ_FW_REV)


def req_configuration() -> bytes:
    return encode_frame(MID.REQ_CONFIGURATION)


def req_data_length() -> bytes:
    return encode_frame(MID.REQ_DATA_LENGTH)


def req_data() -> bytes:
    """Poll one MTData message."""
    return encode_frame(MID.REQ_DATA)


def reset() -> bytes:
    return encode_frame(MID.RESET)


def wake_up_ack() -> bytes:
    """Answer to WakeUp (0x3E) that keeps the device in configuration mode."""
    return encode_frame(MID.WAKE_UP_ACK)


def req_period() -> bytes:
    return encode_frame(MID.SET_PERIOD)


def set_period(period: int) -> bytes:
    """SetPeriod in units of 1/115200 s (see :func:`period_for_rate`)."""
    return encode_frame(MID.SET_PERIOD, _u16(period, "period"))


def req_output_mode() -> bytes:
    return encode_frame(MID.SET_OUTPUT_MODE)


def set_output_mode(mode: int) -> bytes:
    return encode_frame(MID.SET_OUTPUT_MODE, _u16(mode, "output mode"))


def req_output_settings() -> bytes:
    return encode_frame(MID.SET_OUTPUT_SETTINGS)


def set_output_settings(settings: int) -> bytes:
    return encode_frame(MID.SET_OUTPUT_SETTINGS, _u32(settings, "output settings"))


def req_output_skip_factor() -> bytes:
    return encode_frame(MID.SET_OUTPUT_SKIP_FACTOR)


def set_output_skip_factor(skip_factor: int) -> bytes:
    return encode_frame(MID.SET_OUTPUT_SKIP_FACTOR, _u16(skip_factor, "skip factor"))


def req_baudrate() -> bytes:
    return encode_frame(MID.SET_BAUDRATE)


def set_baudrate(baudrate: int) -> bytes:
    """SetBaudrate for a rate in :data:`BAUDRATE_CODES` (e.g. 115200 -> ``FA FF 18 01 02 E6``)."""
    for code, rate in BAUDRATE_CODES.items():
        if rate == baudrate:
            return encode_frame(MID.SET_BAUDRATE, bytes([code]))
    raise ValueError(f"no MTx baud-rate code for {baudrate} Bd; supported: {sorted(BAUDRATE_CODES.values())}")


def set_error_mode(mode: int) -> bytes:
    return encode_frame(MID.SET_ERROR_MODE, _u16(mode, "error mode"))


def reset_orientation(method: ResetMethod | int) -> bytes:
    return encode_frame(MID.RESET_ORIENTATION, _u16(int(ResetMethod(method)), "reset method"))


def set_output_configuration_legacy() -> bytes:
    """``FA FF C0 04 00 00 00 00 3D``: the Mark IV SetOutputConfiguration an MTx answers with Error 0x04;
    some drivers send it first and ignore that error."""
    return encode_frame(MID.SET_OUTPUT_CONFIGURATION, bytes(4))


def acknowledge(request_mid: int, data: bytes = b"", *, bid: int = BID_MASTER) -> bytes:
    """The reply a device sends to ``request_mid`` (MID + 1), for the device twin."""
    return encode_frame((request_mid + 1) & 0xFF, data, bid=bid)


def is_ack(frame: XbusFrame, request_mid: int) -> bool:
    """True if ``frame`` answers a request with MID ``request_mid``."""
    return frame.mid == (request_mid + 1) & 0xFF


def period_for_rate(rate_hz: float) -> int:
    """SetPeriod value for a sample rate; the rate must divide 115200 Hz into a whole number of ticks."""
    ticks = PERIOD_CLOCK_HZ / rate_hz
    period = round(ticks)
    if abs(ticks - period) > 1e-9 * ticks or not 1 <= period <= 0xFFFF:
        raise ValueError(f"{rate_hz} Hz is not 115200 Hz divided by an integer in 1..65535")
    return period


def rate_for_period(period: int) -> float:
    return PERIOD_CLOCK_HZ / period


def _expect(frame: XbusFrame, mid: int, length: int | None, what: str) -> bytes:
    if frame.mid == MID.ERROR:
        code = frame.data[0] if frame.data else None
        raise DecodeError(f"Xbus {what}: the device answered with Error (0x42), code {code}")
    if frame.mid != mid:
        raise DecodeError(f"Xbus {what}: expected MID 0x{mid:02X}, got 0x{frame.mid:02X}")
    if length is not None and len(frame.data) != length:
        raise DecodeError(f"Xbus {what}: expected {length} data bytes, got {len(frame.data)}")
    return frame.data


def decode_device_id(frame: XbusFrame) -> int:
    """Device id (u32) from a DeviceID (0x01) reply."""
    return struct.unpack(">I", _expect(frame, MID.DEVICE_ID, 4, "DeviceID"))[0]


def device_type(device_id: int) -> str:
    """``"mt"`` (MTi / MTx, id 0x003xxxxx), ``"xbus-master"`` (0x001xxxxx) or ``"unknown"``."""
    nibble = device_id >> 20 & 0xF
    return {0x3: "mt", 0x1: "xbus-master"}.get(nibble, "unknown")


def decode_product_code(frame: XbusFrame) -> str:
    data = _expect(frame, MID.PRODUCT_CODE, None, "ProductCode")
    if len(data) > 20:
        raise DecodeError(f"Xbus ProductCode: at most 20 characters, got {len(data)}")
    try:
        return data.decode("ascii").rstrip("\0 ")
    except UnicodeDecodeError as error:
        raise DecodeError(f"Xbus ProductCode: not ASCII ({error})") from None


def decode_firmware_rev(frame: XbusFrame) -> tuple[int, int, int]:
    data = _expect(frame, MID.FIRMWARE_REV, 3, "FirmwareRev")
    return data[0], data[1], data[2]


def decode_u16_reply(frame: XbusFrame, mid: int) -> int:
    """A u16 setting from its reply (e.g. period: MID.SET_PERIOD_ACK, output mode: MID.SET_OUTPUT_MODE_ACK)."""
    return struct.unpack(">H", _expect(frame, mid, 2, f"reply 0x{mid:02X}"))[0]


def decode_output_settings_reply(frame: XbusFrame) -> int:
    return struct.unpack(">I", _expect(frame, MID.SET_OUTPUT_SETTINGS_ACK, 4, "output settings reply"))[0]


def decode_error(frame: XbusFrame) -> int:
    """Error code of an Error (0x42) message."""
    if frame.mid != MID.ERROR:
        raise DecodeError(f"Xbus Error: expected MID 0x42, got 0x{frame.mid:02X}")
    data = frame.data
    if len(data) < 1:
        raise DecodeError("Xbus Error: no error code")
    return data[0]


@dataclass(frozen=True)
class DeviceConfiguration:
    """Per-MT block of the Configuration message: id, MTData length, output mode and settings."""

    device_id: int
    data_length: int
    output_mode: int
    output_settings: int


@dataclass(frozen=True)
class Configuration:
    """Configuration (0x0D) reply: 98 bytes of master settings, then 20 bytes per MT."""

    master_device_id: int
    sample_period: int
    output_skip_factor: int
    syncin_mode: int
    syncin_skip_factor: int
    syncin_offset: int
    date: bytes
    time: bytes
    devices: tuple[DeviceConfiguration, ...]

    def layouts(self) -> list["MTDataLayout"]:
        """MTData layout of each MT (as a direct connection would send it)."""
        return [mtdata_layout(d.output_mode, d.output_settings) for d in self.devices]


_CONFIG_MASTER = struct.Struct(">IHHHHI8s8s64xH")
_CONFIG_DEVICE = struct.Struct(">IHHI8x")


def decode_configuration(data: bytes) -> Configuration:
    """Decode the data of a Configuration (0x0D) message.

    Raises
    ------
    DecodeError
        A length other than 98 + 20 * (number of devices).
    """
    data = bytes(data)
    if len(data) < _CONFIG_MASTER.size:
        raise DecodeError(f"Xbus Configuration: {len(data)} bytes, at least {_CONFIG_MASTER.size} expected")
    master = _CONFIG_MASTER.unpack_from(data)
    count = master[-1]
    expected = _CONFIG_MASTER.size + _CONFIG_DEVICE.size * count
    if len(data) != expected:
        raise DecodeError(f"Xbus Configuration: {count} devices need {expected} bytes, got {len(data)}")
    devices = tuple(
        DeviceConfiguration(*_CONFIG_DEVICE.unpack_from(data, _CONFIG_MASTER.size + _CONFIG_DEVICE.size * i))
        for i in range(count)
    )
    return Configuration(*master[:-1], devices=devices)


def encode_configuration(configuration: Configuration) -> bytes:
    """Data of the Configuration message for ``configuration`` (reserved bytes zero)."""
    c = configuration
    if len(c.date) != 8 or len(c.time) != 8:
        raise ValueError("date and time are 8 bytes each")
    try:
        out = _CONFIG_MASTER.pack(
            c.master_device_id, c.sample_period, c.output_skip_factor, c.syncin_mode, c.syncin_skip_factor,
            c.syncin_offset, bytes(c.date), bytes(c.time), len(c.devices),
        )
        for d in c.devices:
            out += _CONFIG_DEVICE.pack(d.device_id, d.data_length, d.output_mode, d.output_settings)
    except struct.error as error:
        raise ValueError(f"configuration field out of range: {error}") from None
    return out


# ----------------------------------------------------------------------------------------------------------
# Output mode / settings and legacy MTData (0x32)
# ----------------------------------------------------------------------------------------------------------

MODE_TEMP = 0x0001
MODE_CALIBRATED = 0x0002
MODE_ORIENTATION = 0x0004
MODE_AUXILIARY = 0x0008
MODE_POSITION = 0x0010
MODE_VELOCITY = 0x0020
MODE_STATUS = 0x0800
MODE_RAW_GPS = 0x1000
MODE_RAW = 0x4000
_KNOWN_MODE_BITS = (
    MODE_TEMP | MODE_CALIBRATED | MODE_ORIENTATION | MODE_AUXILIARY | MODE_POSITION | MODE_VELOCITY
    | MODE_STATUS | MODE_RAW_GPS | MODE_RAW
)

SETTINGS_TIMESTAMP_MASK = 0x0003
SETTINGS_SAMPLE_COUNTER = 0x0001
SETTINGS_ORIENTATION_MASK = 0x000C
SETTINGS_QUATERNION = 0x0000
SETTINGS_EULER = 0x0004
SETTINGS_MATRIX = 0x0008
SETTINGS_NO_ACC = 0x0010
SETTINGS_NO_GYR = 0x0020
SETTINGS_NO_MAG = 0x0040
SETTINGS_FORMAT_MASK = 0x0300
SETTINGS_FLOAT32 = 0x0000
SETTINGS_FIXED_1220 = 0x0100
SETTINGS_FIXED_1632 = 0x0200
SETTINGS_FLOAT64 = 0x0300
SETTINGS_NO_AIN1 = 0x0400
SETTINGS_NO_AIN2 = 0x0800
SETTINGS_NED = 0x80000000
"""Output settings bits. AIN1/AIN2 follow the ethz driver (the CMT code disagrees; irrelevant for the MTx)."""

FLOAT32 = "float32"
FIXED_1220 = "fixed12.20"
FIXED_1632 = "fixed16.32"
FLOAT64 = "float64"
_FORMATS = {
    SETTINGS_FLOAT32: FLOAT32,
    SETTINGS_FIXED_1220: FIXED_1220,
    SETTINGS_FIXED_1632: FIXED_1632,
    SETTINGS_FLOAT64: FLOAT64,
}
REAL_SIZE = {FLOAT32: 4, FIXED_1220: 4, FIXED_1632: 6, FLOAT64: 8}

RAW_GPS_LENGTH = 44


def decode_real(data: bytes, fmt: str) -> float:
    """One real number in ``fmt``: IEEE float32 or float64, 12.20 fixed point (int32 / 2^20), or 16.32 fixed
    point (6 bytes: u32 fraction then int16 integer part, value = (int * 2^32 + frac) / 2^32)."""
    if len(data) != REAL_SIZE[fmt]:
        raise DecodeError(f"{fmt} value: expected {REAL_SIZE[fmt]} bytes, got {len(data)}")
    if fmt == FLOAT32:
        return struct.unpack(">f", data)[0]
    if fmt == FIXED_1220:
        return struct.unpack(">i", data)[0] / 1048576.0
    if fmt == FIXED_1632:
        fraction, integer = struct.unpack(">Ih", data)
        return (integer * 4294967296 + fraction) / 4294967296.0
    return struct.unpack(">d", data)[0]


def encode_real(value: float, fmt: str) -> bytes:
    """Inverse of :func:`decode_real`; fixed point rounds to the nearest step.

    Raises
    ------
    ValueError
        A value the format cannot hold (out of range, or not finite for fixed point).
    """
    try:
        if fmt == FLOAT32:
            return struct.pack(">f", value)
        if fmt == FLOAT64:
            return struct.pack(">d", value)
        if fmt == FIXED_1220:
            steps = round(value * 1048576)
            if not -(1 << 31) <= steps < 1 << 31:
                raise ValueError(f"{value} is outside the 12.20 range [-2048, 2048)")
            return struct.pack(">i", steps)
        if fmt == FIXED_1632:
            steps = round(value * 4294967296)
            if not -(1 << 47) <= steps < 1 << 47:
                raise ValueError(f"{value} is outside the 16.32 range [-32768, 32768)")
            return struct.pack(">Ih", steps & 0xFFFFFFFF, steps >> 32)
    except (OverflowError, struct.error) as error:
        raise ValueError(f"{value!r} cannot be encoded as {fmt}: {error}") from None
    raise ValueError(f"unknown real format {fmt!r}; one of {sorted(REAL_SIZE)}")


@dataclass(frozen=True)
class MTDataLayout:
    """Which fields an MTData message holds, in order, for an output mode and settings.

    Build it with :func:`mtdata_layout`. ``fields`` lists ``(name, count, kind)`` with kind ``"u16"``,
    ``"u8"``, ``"real"`` or ``"bytes"``; ``length`` is the payload length in bytes.
    """

    output_mode: int
    output_settings: int
    real_format: str
    sample_counter: bool
    fields: tuple[tuple[str, int, str], ...]
    length: int


def mtdata_layout(output_mode: int, output_settings: int, *, sample_counter: bool | None = None) -> MTDataLayout:
    """The MTData layout for ``output_mode`` (u16) and ``output_settings`` (u32).

    ``sample_counter`` overrides the counter bit of the settings (an MT's block inside an Xbus Master message
    carries no counter of its own).

    Raises
    ------
    DecodeError
        Unknown mode bits, RAW combined with anything but RAW GPS, an unsupported timestamp setting (only the
        sample counter is an MTx option), or orientation bits 11.
    """
    if not 0 <= output_mode <= 0xFFFF or not 0 <= output_settings <= 0xFFFFFFFF:
        raise DecodeError(f"output mode 0x{output_mode:X} or settings 0x{output_settings:X} out of range")
    if output_mode & ~_KNOWN_MODE_BITS:
        raise DecodeError(f"output mode 0x{output_mode:04X} has unknown bits 0x{output_mode & ~_KNOWN_MODE_BITS:04X}")
    if output_mode & MODE_RAW and output_mode & ~(MODE_RAW | MODE_RAW_GPS):
        raise DecodeError(f"output mode 0x{output_mode:04X}: RAW excludes every mode but RAW GPS")
    timestamp = output_settings & SETTINGS_TIMESTAMP_MASK
    if timestamp not in (0, SETTINGS_SAMPLE_COUNTER):
        raise DecodeError(f"output settings 0x{output_settings:08X}: timestamp option {timestamp} is not supported")
    orientation = output_settings & SETTINGS_ORIENTATION_MASK
    if orientation == SETTINGS_ORIENTATION_MASK:
        raise DecodeError(f"output settings 0x{output_settings:08X}: orientation bits 11 are undefined")
    fmt = _FORMATS[output_settings & SETTINGS_FORMAT_MASK]
    size = REAL_SIZE[fmt]
    fields: list[tuple[str, int, str]] = []
    if output_mode & MODE_RAW:
        fields += [("raw_acc", 3, "u16"), ("raw_gyr", 3, "u16"), ("raw_mag", 3, "u16"), ("raw_temperature", 1, "u16")]
    if output_mode & MODE_RAW_GPS:
        fields.append(("raw_gps", RAW_GPS_LENGTH, "bytes"))
    if output_mode & MODE_TEMP:
        fields.append(("temperature_c", 1, "real"))
    if output_mode & MODE_CALIBRATED:
        for name, omit in (("acc_mps2", SETTINGS_NO_ACC), ("gyr_rad_s", SETTINGS_NO_GYR), ("mag", SETTINGS_NO_MAG)):
            if not output_settings & omit:
                fields.append((name, 3, "real"))
    if output_mode & MODE_ORIENTATION:
        fields.append({SETTINGS_QUATERNION: ("quaternion", 4, "real"), SETTINGS_EULER: ("euler_deg", 3, "real"),
                       SETTINGS_MATRIX: ("matrix", 9, "real")}[orientation])
    if output_mode & MODE_AUXILIARY:
        count = (not output_settings & SETTINGS_NO_AIN1) + (not output_settings & SETTINGS_NO_AIN2)
        if count:
            fields.append(("aux", count, "u16"))
    if output_mode & MODE_POSITION:
        fields.append(("position_lla", 3, "real"))
    if output_mode & MODE_VELOCITY:
        fields.append(("velocity_mps", 3, "real"))
    if output_mode & MODE_STATUS:
        fields.append(("status", 1, "u8"))
    with_counter = timestamp == SETTINGS_SAMPLE_COUNTER if sample_counter is None else sample_counter
    if with_counter:
        fields.append(("sample_counter", 1, "u16"))
    item_size = {"u16": 2, "u8": 1, "bytes": 1, "real": size}
    length = sum(count * item_size[kind] for _, count, kind in fields)
    return MTDataLayout(output_mode, output_settings, fmt, with_counter, tuple(fields), length)


@dataclass(frozen=True)
class MTDataSample:
    """One MT's data from a legacy MTData message; a field is None when the output mode leaves it out.

    Units: ``raw_*`` ADC counts; ``temperature_c`` deg C; ``acc_mps2`` m/s^2; ``gyr_rad_s`` rad/s; ``mag``
    normalised to the earth field (arbitrary units); ``quaternion`` (w, x, y, z) rotating sensor to global
    (NWU); ``euler_deg`` (roll, pitch, yaw) in degrees; ``matrix`` nine values a..i in wire order;
    ``aux`` the enabled analogue inputs; ``sample_counter`` 0..65535 (wraps).
    """

    raw_acc: tuple[int, int, int] | None = None
    raw_gyr: tuple[int, int, int] | None = None
    raw_mag: tuple[int, int, int] | None = None
    raw_temperature: int | None = None
    raw_gps: bytes | None = None
    temperature_c: float | None = None
    acc_mps2: tuple[float, float, float] | None = None
    gyr_rad_s: tuple[float, float, float] | None = None
    mag: tuple[float, float, float] | None = None
    quaternion: tuple[float, float, float, float] | None = None
    euler_deg: tuple[float, float, float] | None = None
    matrix: tuple[float, ...] | None = None
    aux: tuple[int, ...] | None = None
    position_lla: tuple[float, float, float] | None = None
    velocity_mps: tuple[float, float, float] | None = None
    status: int | None = None
    sample_counter: int | None = None


_SCALAR_FIELDS = {"raw_temperature", "temperature_c", "status", "sample_counter"}


def _decode_fields(data: bytes, offset: int, layout: MTDataLayout, *, include_counter: bool) -> tuple[dict, int]:
    values: dict = {}
    size = REAL_SIZE[layout.real_format]
    fmt = layout.real_format
    for name, count, kind in layout.fields:
        if name == "sample_counter" and not include_counter:
            continue
        if kind == "u16":
            items = struct.unpack_from(f">{count}H", data, offset)
            offset += 2 * count
        elif kind == "u8":
            items = (data[offset],)
            offset += 1
        elif kind == "bytes":
            values[name] = bytes(data[offset : offset + count])
            offset += count
            continue
        else:
            items = tuple(decode_real(data[offset + k * size : offset + (k + 1) * size], fmt) for k in range(count))
            offset += size * count
        values[name] = items[0] if name in _SCALAR_FIELDS else tuple(items)
    return values, offset


def decode_mtdata(data: bytes, layout: MTDataLayout) -> MTDataSample:
    """Decode the data of one MTData (0x32) message from a single MT.

    Raises
    ------
    DecodeError
        A payload length other than the layout's.
    """
    data = bytes(data)
    if len(data) != layout.length:
        raise DecodeError(
            f"MTData: {len(data)} data bytes, but output mode 0x{layout.output_mode:04X} / settings "
            f"0x{layout.output_settings:08X} give {layout.length}"
        )
    values, _ = _decode_fields(data, 0, layout, include_counter=True)
    return MTDataSample(**values)


def decode_mtdata_frame(frame: XbusFrame, layout: MTDataLayout) -> MTDataSample:
    """:func:`decode_mtdata` of an MTData frame, checking its MID."""
    if frame.mid != MID.MTDATA:
        raise DecodeError(f"MTData: expected MID 0x32, got 0x{frame.mid:02X}")
    return decode_mtdata(frame.data, layout)


def _encode_fields(sample: MTDataSample, layout: MTDataLayout, *, include_counter: bool) -> bytes:
    out = bytearray()
    present = {name for name, _, _ in layout.fields}
    for name in MTDataSample.__dataclass_fields__:
        if name == "sample_counter" and not include_counter:
            continue
        if name not in present and getattr(sample, name) is not None:
            raise ValueError(f"MTData layout (mode 0x{layout.output_mode:04X}) has no {name}, but the sample sets it")
    for name, count, kind in layout.fields:
        if name == "sample_counter" and not include_counter:
            continue
        value = getattr(sample, name)
        if value is None:
            raise ValueError(f"MTData layout (mode 0x{layout.output_mode:04X}) needs {name}, the sample has None")
        items = (value,) if name in _SCALAR_FIELDS else tuple(value)
        if kind == "bytes":
            if len(value) != count:
                raise ValueError(f"{name} is {count} bytes, got {len(value)}")
            out += value
            continue
        if len(items) != count:
            raise ValueError(f"{name} has {count} values, got {len(items)}")
        for item in items:
            if kind == "u16":
                out += _u16(item, name)
            elif kind == "u8":
                if not isinstance(item, int) or not 0 <= item <= 0xFF:
                    raise ValueError(f"{name} must be a byte, got {item!r}")
                out.append(item)
            else:
                out += encode_real(item, layout.real_format)
    return bytes(out)


def encode_mtdata(sample: MTDataSample, layout: MTDataLayout) -> bytes:
    """The MTData payload for ``sample`` (inverse of :func:`decode_mtdata`)."""
    return _encode_fields(sample, layout, include_counter=True)


@dataclass(frozen=True)
class MasterMTData:
    """An Xbus Master's MTData: one sample counter, then one :class:`MTDataSample` per MT in bus-id order."""

    sample_counter: int
    samples: tuple[MTDataSample, ...]


def decode_master_mtdata(data: bytes, layouts: Sequence[MTDataLayout]) -> MasterMTData:
    """Decode an Xbus Master MTData: a u16 sample counter first, then each MT's block without a counter.

    Raises
    ------
    DecodeError
        A payload length other than 2 + the sum of the MT blocks.
    """
    data = bytes(data)
    expected = 2 + sum(layout.length - 2 * layout.sample_counter for layout in layouts)
    if len(data) != expected:
        raise DecodeError(f"Xbus Master MTData: {len(data)} data bytes, the {len(layouts)} MT layouts give {expected}")
    counter = struct.unpack_from(">H", data)[0]
    offset, samples = 2, []
    for layout in layouts:
        values, offset = _decode_fields(data, offset, layout, include_counter=False)
        samples.append(MTDataSample(**values))
    return MasterMTData(counter, tuple(samples))


def encode_master_mtdata(message: MasterMTData, layouts: Sequence[MTDataLayout]) -> bytes:
    if len(message.samples) != len(layouts):
        raise ValueError(f"{len(message.samples)} samples for {len(layouts)} layouts")
    out = _u16(message.sample_counter, "sample counter")
    for sample, layout in zip(message.samples, layouts):
        if sample.sample_counter is not None:
            raise ValueError("an MT block inside an Xbus Master message has no sample counter of its own")
        out += _encode_fields(sample, layout, include_counter=False)
    return out


def missed_samples(previous_counter: int, counter: int, modulus: int = COUNTER_MODULUS) -> int:
    """Samples lost between two received counters (0 when consecutive), across the wrap at 65536."""
    return (counter - previous_counter - 1) % modulus


def unwrap_counter(counters: Iterable[int], modulus: int = COUNTER_MODULUS) -> list[int]:
    """Make a wrapping counter monotonic: 65534, 65535, 0, 1 -> 65534, 65535, 65536, 65537.

    Each step is taken as the smallest forward step modulo ``modulus`` (a repeated value is a step of 0).
    """
    out: list[int] = []
    for value in counters:
        if not out:
            out.append(int(value))
            continue
        step = (int(value) - out[-1]) % modulus
        out.append(out[-1] + step)
    return out


# ----------------------------------------------------------------------------------------------------------
# MTData2 (0x36), Mark IV devices
# ----------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MTData2Item:
    """One MTData2 packet: a 16-bit data id (group, type, format bits) and its payload."""

    data_id: int
    data: bytes


def decode_mtdata2(data: bytes) -> list[MTData2Item]:
    """Split the data of an MTData2 (0x36) message into items ``DATAID(2) SIZE(1) PAYLOAD(SIZE)``.

    Raises
    ------
    DecodeError
        An item that runs past the end of the data.
    """
    data = bytes(data)
    items, offset = [], 0
    while offset < len(data):
        if len(data) - offset < 3:
            raise DecodeError(f"MTData2: {len(data) - offset} trailing bytes at offset {offset} are not an item header")
        data_id = data[offset] << 8 | data[offset + 1]
        size = data[offset + 2]
        end = offset + 3 + size
        if end > len(data):
            raise DecodeError(
                f"MTData2: item 0x{data_id:04X} at offset {offset} announces {size} bytes, "
                f"{len(data) - offset - 3} remain"
            )
        items.append(MTData2Item(data_id, data[offset + 3 : end]))
        offset = end
    return items


def encode_mtdata2(items: Iterable[MTData2Item]) -> bytes:
    out = bytearray()
    for item in items:
        if not 0 <= item.data_id <= 0xFFFF or len(item.data) > 0xFF:
            raise ValueError(f"MTData2 item 0x{item.data_id:X}: id is 16 bits and payload at most 255 bytes")
        out += struct.pack(">HB", item.data_id, len(item.data)) + bytes(item.data)
    return bytes(out)


MTDATA2_PACKET_COUNTER = 0x1020
"""MTData2 data id of the 16-bit packet counter."""


# ----------------------------------------------------------------------------------------------------------
# MT Manager text export
# ----------------------------------------------------------------------------------------------------------

_MTM_GROUPS = {
    "acc": (("Acc_X", "Acc_Y", "Acc_Z"), "m/s^2"),
    "gyr": (("Gyr_X", "Gyr_Y", "Gyr_Z"), "rad/s"),
    "mag": (("Mag_X", "Mag_Y", "Mag_Z"), "a.u. (normalised to the earth field)"),
    "ori": (("Quat_w", "Quat_x", "Quat_y", "Quat_z"), "1"),
    "euler": (("Roll", "Pitch", "Yaw"), "deg"),
}
_MTM_FRAME = {
    "acc": "xsens-sensor",
    "gyr": "xsens-sensor",
    "mag": "xsens-sensor",
    "ori": "R_GS sensor to Xsens global (NWU for the MTx)",
    "euler": "Z-Y'-X'' (roll, pitch, yaw), Xsens global",
}


def read_mtmanager_txt(path, *, fs_hz: float | None = None):
    """Read an Xsens MT Manager text export (see :func:`parse_mtmanager_text`)."""
    from limbkit.devices import phone  # numpy lives there; keep this module import-light

    return parse_mtmanager_text(phone._read_text(Path(path)), str(path), fs_hz=fs_hz)


def parse_mtmanager_text(text: str, source: str = "<mt manager export>", *, fs_hz: float | None = None):
    """Parse the text of an Xsens MT Manager export.

    The file has ``// key: value`` header lines (start time, sample rate, scenario, firmware), then a
    tab-separated header naming the columns (``Counter Acc_X .. Gyr_X .. Mag_X .. Quat_w .. Quat_z``, and
    optionally ``Roll Pitch Yaw``, ``Latitude`` ...), then one row per sample.

    Parameters
    ----------
    text : str
    source : str
        Name used in error messages and in the streams.
    fs_hz : float, optional
        Sample rate; by default read from the ``// Sample rate: 50.0Hz`` header line.

    Returns
    -------
    limbkit.devices.phone.SensorExport
        Streams ``acc`` (m/s^2), ``gyr`` (rad/s), ``mag`` (normalised), ``ori`` (scalar-first quaternion,
        sensor to global), ``euler`` (deg) -- those present -- with ``time_s`` from the unwrapped counter
        divided by the sample rate (gaps in the counter stay gaps in time). ``meta`` holds the header values,
        the unwrapped ``counter`` and any other numeric columns under ``"columns"``.

    Raises
    ------
    DecodeError
        No column header, no sample rate, a row with the wrong number of fields or a non-numeric value
        (the message names the line), a counter that is not a non-negative integer.
    """
    from limbkit.devices import phone

    import numpy as np

    header: dict[str, str] = {}
    columns: list[str] | None = None
    rows: list[list[float]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("//"):
            key, sep, value = stripped[2:].partition(":")
            if sep:
                header[key.strip()] = value.strip()
            continue
        fields = line.split("\t")
        while fields and not fields[-1].strip():
            fields.pop()  # MT Manager ends every line with a tab
        if columns is None:
            columns = [name.strip() for name in fields]
            if len(set(columns)) != len(columns):
                raise DecodeError(f"{source}:{lineno}: repeated column names in the header")
            continue
        if len(fields) != len(columns):
            raise DecodeError(f"{source}:{lineno}: {len(fields)} fields, the header names {len(columns)}")
        rows.append([phone._float(value, f"{source}:{lineno}, column {columns[k]!r}")
                     for k, value in enumerate(fields)])
    if columns is None:
        raise DecodeError(f"{source}: no column header line found")
    if fs_hz is None:
        match = re.fullmatch(r"([0-9]+(?:\.[0-9]*)?)\s*Hz", header.get("Sample rate", ""))
        if not match:
            raise DecodeError(f"{source}: no '// Sample rate: ...Hz' header line; pass fs_hz")
        fs_hz = float(match.group(1))
    if not fs_hz > 0 or fs_hz == float("inf"):
        raise DecodeError(f"{source}: sample rate {fs_hz} Hz is not a positive number")
    table = np.array(rows, dtype=float).reshape(len(rows), len(columns))
    index = {name: k for k, name in enumerate(columns)}
    counter_name = next((n for n in ("Counter", "PacketCounter") if n in index), None)
    if counter_name is not None:
        raw_counter = table[:, index[counter_name]]
        whole = np.isfinite(raw_counter) & (raw_counter >= 0) & (raw_counter == np.round(raw_counter))
        if not np.all(whole):
            raise DecodeError(f"{source}: column {counter_name!r} holds values that are not non-negative integers")
        counter = np.array(unwrap_counter(int(v) % COUNTER_MODULUS for v in raw_counter), dtype=np.int64)
        time_s = (counter - (counter[0] if len(counter) else 0)) / fs_hz
    else:
        counter = None
        time_s = np.arange(len(rows)) / fs_hz
    streams = {}
    used = {counter_name}
    for kind, (names, units) in _MTM_GROUPS.items():
        if all(name in index for name in names):
            components = ("roll", "pitch", "yaw") if kind == "euler" else tuple(n.split("_")[-1].lower() for n in names)
            streams[kind] = phone.SensorStream(
                name=kind,
                kind=kind,
                time_s=time_s,
                values=table[:, [index[name] for name in names]],
                components=components,
                units=units,
                frame=_MTM_FRAME[kind],
                source=source,
            )
            used.update(names)
    if not streams:
        raise DecodeError(f"{source}: none of the Acc_/Gyr_/Mag_/Quat_ column groups is present ({columns[:20]})")
    other = {name: table[:, k] for name, k in index.items() if name not in used}
    meta = {"format": "xsens-mtmanager-txt", "header": header, "fs_hz": fs_hz, "counter": counter, "columns": other}
    return phone.SensorExport(streams=streams, meta=meta, source=source)


__all__ = [
    "BAUDRATE_CODES",
    "BID_MASTER",
    "Configuration",
    "DeviceConfiguration",
    "FIXED_1220",
    "FIXED_1632",
    "FLOAT32",
    "FLOAT64",
    "MID",
    "MTData2Item",
    "MTDataLayout",
    "MTDataSample",
    "MasterMTData",
    "ResetMethod",
    "XbusFrame",
    "XbusStreamParser",
    "acknowledge",
    "checksum",
    "decode_configuration",
    "decode_device_id",
    "decode_error",
    "decode_firmware_rev",
    "decode_frame",
    "decode_master_mtdata",
    "decode_mtdata",
    "decode_mtdata2",
    "decode_mtdata_frame",
    "decode_output_settings_reply",
    "decode_product_code",
    "decode_real",
    "decode_u16_reply",
    "device_type",
    "encode_configuration",
    "encode_frame",
    "encode_master_mtdata",
    "encode_mtdata",
    "encode_mtdata2",
    "encode_real",
    "go_to_config",
    "go_to_measurement",
    "is_ack",
    "missed_samples",
    "mtdata_layout",
    "parse_mtmanager_text",
    "period_for_rate",
    "rate_for_period",
    "read_mtmanager_txt",
    "req_baudrate",
    "req_configuration",
    "req_data",
    "req_data_length",
    "req_device_id",
    "req_firmware_rev",
    "req_output_mode",
    "req_output_settings",
    "req_output_skip_factor",
    "req_period",
    "req_product_code",
    "reset",
    "reset_orientation",
    "set_baudrate",
    "set_error_mode",
    "set_output_configuration_legacy",
    "set_output_mode",
    "set_output_settings",
    "set_output_skip_factor",
    "set_period",
    "split_frames",
    "unwrap_counter",
    "wake_up_ack",
]
