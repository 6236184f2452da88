"""MTData2 (0x36) of Mark IV devices such as the MTi-300: a message split into (data id, payload) items."""

from __future__ import annotations

import struct
from collections.abc import Iterable
from dataclasses import dataclass

from limbkit.devices.errors import DecodeError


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
    """The MTData2 payload for ``items`` (inverse of :func:`decode_mtdata2`)."""
    out = bytearray()
    for item in items:
        if not 0 <= item.data_id <= 0xFFFF or len(item.data) > 0xFF:
            raise ValueError(f"MTData2 item 0x{item.data_id:X}: id is 16 bits and payload at most 255 bytes")
        out += struct.pack(">HB", item.data_id, len(item.data)) + bytes(item.data)
    return bytes(out)


MTDATA2_PACKET_COUNTER = 0x1020
"""MTData2 data id of the 16-bit packet counter."""
