"""Xbus framing: one message ``FA BID MID LEN [LENH LENL] DATA CS`` as bytes and back.

The length is one byte, or 0xFF then a 2-byte big-endian length for more than 254 data bytes; the checksum makes
the sum of BID..CS 0 mod 256. :mod:`~limbkit.devices.xsens.stream_parser` finds frames in a byte stream.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from limbkit.devices.errors import DecodeError

PREAMBLE = 0xFA
BID_MASTER = 0xFF
"""Bus id of the host / master; a directly connected MT also uses it. MTs behind an Xbus Master are 1, 2, ..."""
EXTENDED_LENGTH = 0xFF
MAX_SHORT_LENGTH = 254
MAX_DATA_LENGTH = 8192
"""Largest data length the Xsens CMT code accepts; the stream parser's default limit."""


@dataclass(frozen=True)
class XbusFrame:
    """One Xbus message. ``raw`` is the bytes as received (empty for frames built in code); it does not take
    part in comparisons.
    """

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
