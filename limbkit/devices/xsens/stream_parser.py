"""The incremental Xbus stream parser: bytes as they arrive in, complete frames out, resynchronising after
garbage or a bad checksum.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable

from limbkit.devices.xsens.framing import (
    EXTENDED_LENGTH,
    MAX_DATA_LENGTH,
    MAX_SHORT_LENGTH,
    PREAMBLE,
    XbusFrame,
)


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
        -1 if its header is not acceptable (bus id, length limit), -2 if its checksum fails.
        """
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
        or a preamble that begins a valid (or still incomplete) frame.
        """
        if end >= len(buf):
            return True
        if buf[end] != PREAMBLE:
            return False
        following = self._frame_at(buf, end)
        return following is None or following > 0

    def _pending_inside(self, buf: bytearray, start: int, end: int) -> bool:
        """Whether a candidate that has not fully arrived (nor been refused by its header) starts inside
        (start, end): deciding before it completes would depend on where the stream was cut.
        """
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
                take = (
                    1 + rest[0],
                    self._familiarity(buf, p, frame_end) + rest[1],
                    rest[2] + after,
                    frame_end - p + rest[3],
                )
            first[p] = take
            best[p] = max(skip, take) if take is not None else skip
        kept = first[start]
        assert kept is not None  # the frame at start ends at end, inside the window
        return kept >= best_from(start + 1)

    def _familiarity(self, buf: bytearray, start: int, end: int) -> int:
        """2 if frames with this bus id, MID and length were accepted before, 1 for the bus id and MID only."""
        key = (buf[start + 1], buf[start + 2])
        if key not in self._seen:
            return 0
        return 2 if end - start in self._seen[key] else 1

    def _stalled_by_garbage(self, buf: bytearray, start: int) -> bool:
        """Whether the incomplete candidate at ``start`` is most likely garbage: two consecutive valid frames
        already sit inside the bytes it would span; a corrupted length byte could otherwise hold frames back
        until up to ``max_data_length`` bytes have arrived.
        """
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
        the bytes of a truncated last frame count as skipped.
        """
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
