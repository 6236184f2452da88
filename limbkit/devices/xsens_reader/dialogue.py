"""What the MTx and Xbus Master readers share: the request / reply steps of the Xbus dialogue, baud-rate
set-up, the checks of a Configuration reply, and the MTData stream (statistics, counter gaps, rejection of
corrupt frames).
"""

from __future__ import annotations

import contextlib
import time
from collections import deque
from collections.abc import Collection, Iterable

from limbkit.devices import reader as _reader
from limbkit.devices import xsens
from limbkit.devices.errors import DecodeError, DeviceDisconnected, DeviceProtocolError, TransportError
from limbkit.devices.reader import Reader, Sample
from limbkit.devices.transport import SerialTransport, Transport
from limbkit.devices.xsens_reader.baudrate import (
    BAUDRATE_CANDIDATES,
    DIALOGUE_READ_S,
    GO_TO_CONFIG_RESEND_S,
    probe_go_to_config,
    probe_transport,
    serial_inside,
)
from limbkit.devices.xsens_reader.plausibility import orientation_step_allowed, rotation_angle

ERROR_CODES = {
    0x03: "invalid period",
    0x04: "invalid message",
    0x1E: "timer overflow",
    0x20: "invalid baud rate",
    0x21: "invalid parameter",
    0x28: "device error, try updating the firmware",
}
"""Meaning of the Error (0x42) codes (ethz ``mtdef.py : MID.ErrorCodes``)."""

_MID_NAMES = {int(m): m.name for m in xsens.MID}


def mid_name(mid: int) -> str:
    """Readable name of an Xbus MID (``"MTDATA (0x32)"``) for messages."""
    return f"{_MID_NAMES.get(mid, 'unknown')} (0x{mid:02X})"


def describe_frame(frame: xsens.XbusFrame) -> str:
    """A frame as an error message should show it: MID name, Error code meaning, data length."""
    if frame.mid == xsens.MID.ERROR:
        if not frame.data:
            return "Error (0x42) without a code"
        code = frame.data[0]
        return f"Error (0x42) code 0x{code:02X} ({ERROR_CODES.get(code, 'unknown error code')})"
    return f"{mid_name(frame.mid)} with {len(frame.data)} data bytes"


class XbusReader(Reader):
    """What :class:`MTxReader` and :class:`XbusMasterReader` share: the request / reply steps of the Xbus
    dialogue, baud-rate set-up, and the MTData stream (statistics, counter gaps, corrupt-frame rejection).

    Subclasses set :attr:`_label` (how error messages name the device) and implement :meth:`_decode_data`.
    """

    _label = "Xbus"

    def __init__(
        self, transport: Transport, *, baudrate: int | None, step_timeout_s: float, retries: int, bids: Iterable[int]
    ) -> None:
        super().__init__(transport)
        self.baudrate = baudrate
        self.step_timeout_s = float(step_timeout_s)
        self.retries = max(int(retries), 1)
        self._parser = xsens.XbusStreamParser(bids=bids)
        self._pending: deque[tuple[xsens.XbusFrame, float]] = deque()
        self._baseline = (0, 0, 0)  # parser frames / bad checksums / skipped bytes before measurement
        self._mtdata_corrupt = 0
        self._ignored = 0
        self._previous_counter: int | None = None
        self._held: Sample | None = None  # a sample after a counter skip or a jump, waiting for its successor
        self._held_quaternions: list = []
        self._held_for_jump = False  # the held sample jumped from its predecessor (not only a counter skip)
        self._previous_quaternions: list | None = None  # of the last accepted sample
        self._disconnect: DeviceDisconnected | None = None

    # -- dialogue --------------------------------------------------------------------------------------------

    def _set_up_line(self) -> SerialTransport | None:
        """Detect or set the baud rate; returns the serial transport inside (None for a replay)."""
        serial = serial_inside(self.transport)
        if self.baudrate is None and serial is not None:
            self.baudrate = probe_transport(
                self.transport, BAUDRATE_CANDIDATES, min(self.step_timeout_s, 0.3), self._label
            )
        elif self.baudrate is not None:
            try:
                self.transport.set_baudrate(self.baudrate)
            except TransportError as error:
                raise DeviceProtocolError(f"{self._label} baud rate: {error}") from None
        return serial

    def _line_rate(self, serial: SerialTransport | None) -> int | None:
        inner_rate = getattr(serial, "baudrate", None) if serial is not None else None
        return inner_rate if inner_rate is not None else self.baudrate

    def _next_frame(self, deadline: float) -> xsens.XbusFrame | None:
        """The next frame from the device before ``deadline`` (monotonic s), or None."""
        while not self._pending:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            data = self.transport.read(min(DIALOGUE_READ_S, remaining))
            stamp = _reader.now()
            for frame in self._parser.feed(data):
                self._pending.append((frame, stamp))
        return self._pending.popleft()[0]

    def _wait_for(
        self,
        step: str,
        reply_mid: int,
        deadline: float,
        seen: list[str],
        resend: bytes | None = None,
        bids: Collection[int] | None = None,
    ) -> xsens.XbusFrame | None:
        """Frames until one with ``reply_mid`` (returned) or an Error (raised); None at the deadline.

        MTData and stray replies of earlier requests are dropped (kept in ``seen`` for the error message);
        a WakeUp is answered with WakeUpAck. ``resend`` is written again every 0.1 s (GoToConfig). With
        ``bids``, a reply counts only when it comes from one of these bus ids.
        """
        next_resend = time.monotonic() + GO_TO_CONFIG_RESEND_S
        while True:
            limit = min(deadline, next_resend) if resend is not None else deadline
            frame = self._next_frame(limit)
            if frame is None:
                if time.monotonic() >= deadline:
                    return None
                if resend is not None and time.monotonic() >= next_resend:
                    self.transport.write(resend)
                    next_resend = time.monotonic() + GO_TO_CONFIG_RESEND_S
                continue
            if frame.mid == reply_mid and (bids is None or frame.bid in bids):
                return frame
            if frame.mid == xsens.MID.WAKE_UP:
                # the device was reset or powered up: the ack keeps it in configuration mode
                self.transport.write(xsens.wake_up_ack())
                seen.append("WakeUp (answered with WakeUpAck)")
                continue
            if frame.mid == xsens.MID.ERROR:
                source = "" if frame.bid == xsens.BID_MASTER else f" (from bus id {frame.bid})"
                raise DeviceProtocolError(
                    f"{self._label} {step}: {self.transport.description}: the device "
                    f"answered {describe_frame(frame)}{source}"
                )
            seen.append(
                describe_frame(frame) if frame.mid != reply_mid else f"{describe_frame(frame)} from bus id {frame.bid}"
            )

    def _step(
        self, step: str, message: bytes, reply_mid: int, *, resend: bool = False, bids: Collection[int] | None = None
    ) -> xsens.XbusFrame:
        """Send ``message`` and return the reply with ``reply_mid``; retry, then raise naming the step."""
        seen: list[str] = []
        for _ in range(self.retries):
            self.transport.write(message)
            deadline = time.monotonic() + self.step_timeout_s
            frame = self._wait_for(step, reply_mid, deadline, seen, resend=message if resend else None, bids=bids)
            if frame is not None:
                return frame
        raise DeviceProtocolError(
            f"{self._label} {step}: {self.transport.description}: no {mid_name(reply_mid)} within "
            f"{self.retries} x {self.step_timeout_s:g} s; " + _summarise(seen)
        )

    def _decode(self, step: str, decoder, frame_or_data):
        try:
            return decoder(frame_or_data)
        except DecodeError as error:
            raise DeviceProtocolError(f"{self._label} {step}: {self.transport.description}: {error}") from None

    def _begin_measurement(self) -> None:
        """Reset the statistics once GoToMeasurement is acknowledged.

        Frames of the dialogue are not part of the statistics; MTData that came in the same chunk as the
        GoToMeasurement ack stays queued for poll().
        """
        self._baseline = (
            self._parser.frames - len(self._pending),
            self._parser.bad_checksums,
            self._parser.bytes_skipped,
        )
        self._ignored = 0
        self._mtdata_corrupt = 0
        self._previous_counter = None
        self._held = None
        self._held_quaternions = []
        self._held_for_jump = False
        self._previous_quaternions = None
        self._disconnect = None
        self.stats = type(self.stats)()

    # -- measurement -----------------------------------------------------------------------------------------

    def _decode_data(self, data: bytes) -> tuple[dict, int | None, list]:
        """An MTData payload as (values by channel key, sample counter or None, quaternions to check).

        Raises DecodeError for a payload that does not fit the configured layout or whose values no MTx could
        send (:func:`plausible_mtdata`).
        """
        raise NotImplementedError

    def poll(self, timeout_s: float) -> list[Sample]:
        """Samples decoded from what arrived within ``timeout_s`` (monotonic host time of the read).

        Frames that are not MTData (acks, WakeUp, Error) are counted in ``stats.ignored``; MTData of the
        wrong length, frames failing their checksum and frames whose checksum passed by chance (see
        :meth:`_samples_of`) in ``stats.corrupt``; bytes the stream parser dropped in ``stats.skipped_bytes``.
        A sample that follows lost ones is returned one frame late, when its successor confirms it.
        ``Sample.missed`` is the number of counter values skipped since the previous sample
        (:func:`limbkit.devices.xsens.missed_samples`, modulo 65536).

        Raises
        ------
        DeviceDisconnected
            The transport went away.
        """
        if self._disconnect is not None:
            raise self._disconnect
        queued = list(self._pending)
        self._pending.clear()
        if queued:
            frames = queued  # left over from the dialogue: decode them before reading on
        else:
            try:
                data = self.transport.read(timeout_s)
            except DeviceDisconnected as error:
                if self._held is None:
                    raise
                self._disconnect = error
                held, self._held = self._held, None
                if self._held_for_jump:
                    # it jumped from its predecessor and no successor can vouch for it
                    self._mtdata_corrupt += 1
                    self._update_stats()
                    raise
                # the sample held back for its counter has no successor: genuine as far as anyone can tell
                self._accept(held, self._held_quaternions)
                self.stats.samples += 1
                return [held]
            stamp = _reader.now()
            frames = [(frame, stamp) for frame in self._parser.feed(data)]
        samples = []
        for frame, stamp in frames:
            samples.extend(self._samples_of(frame, stamp))
        self._update_stats()
        self.stats.samples += len(samples)
        return samples

    def _samples_of(self, frame: xsens.XbusFrame, stamp: float) -> list[Sample]:
        """The samples one frame settles: none, itself, or a sample held back and then itself.

        An 8-bit checksum passes one corrupted frame in 256 whose errors happen to cancel, so a frame that
        passes it is still checked before it becomes a sample, and one that fails is dropped and counted in
        ``stats.corrupt``:

        * its values must be ones an MTx can send (:func:`plausible_mtdata`: each channel within full scale
          with a margin, a unit quaternion);
        * its counter: a sample whose counter skips (a corrupted counter would claim thousands of lost
          samples) is held back until the next one, and is genuine if its counter lies between the last
          accepted one and the next one (a repeat of the last counter does not);
        * continuity: a sample whose orientation turned further since the last accepted one than the fastest
          rotation the gyroscopes can measure allows (:func:`orientation_step_allowed`) is held back too, and
          kept only if its successor is continuous with it (then the jump was real, e.g. an orientation
          reset) -- otherwise it is dropped. The accelerations, rates of turn and field get no such test: at
          100 Hz the sensors' bandwidths (30, 40 and 10 Hz) let a full-scale signal cross its whole range
          between two samples, so any step within range is physically possible.

        What no check can see: errors that cancel in the checksum and change only the low mantissa bytes of a
        float (a relative change below 2^-15) leave a plausible value; such a sample is recorded as sent
        apart from that change (see ``benchmarks/corruption.py`` for how often and how large).
        """
        if frame.mid != xsens.MID.MTDATA:
            self._ignored += 1
            return []
        try:
            values, counter, quaternions = self._decode_data(frame.data)
        except DecodeError:
            self._mtdata_corrupt += 1
            return []
        sample = Sample(host_time_s=stamp, values=values, counter=counter)
        settled = []
        if self._held is not None:
            held, self._held = self._held, None
            if self._confirms(held, self._held_quaternions, sample, quaternions, self._held_for_jump):
                self._accept(held, self._held_quaternions)
                settled.append(held)
            else:
                self._mtdata_corrupt += 1
        skips = (
            sample.counter is not None
            and self._previous_counter is not None
            and xsens.missed_samples(self._previous_counter, sample.counter) > 0
        )
        jumps = self._jumps(self._previous_quaternions, quaternions, self._steps_since_previous(sample))
        if skips or jumps:
            self._held, self._held_quaternions, self._held_for_jump = sample, quaternions, jumps
            return settled
        self._accept(sample, quaternions)
        settled.append(sample)
        return settled

    def _steps_since_previous(self, sample: Sample) -> int:
        if sample.counter is None or self._previous_counter is None:
            return 1
        return xsens.missed_samples(self._previous_counter, sample.counter) + 1

    def _jumps(self, before: list | None, after: list, steps: int) -> bool:
        """Whether any MT's orientation turned further in ``steps`` sample periods than it can."""
        if before is None:
            return False
        period_s = 1.0 / self.rate_hz if self.rate_hz > 0 else 0.01
        allowed = orientation_step_allowed(steps, period_s)
        return any(
            q0 is not None and q1 is not None and rotation_angle(q0, q1) > allowed
            for q0, q1 in zip(before, after, strict=True)
        )

    def _confirms(self, held: Sample, held_quaternions: list, sample: Sample, quaternions: list, jumped: bool) -> bool:
        """Whether ``sample``, the successor of the held sample, vouches for it: the held counter lies between
        the last accepted one and the successor's, and, when the held sample was held for a jump of its
        orientation, the successor's orientation is continuous with it (a real jump, such as an orientation
        reset, persists; a corrupted value does not).
        """
        steps = 1
        if held.counter is not None and sample.counter is not None:
            steps = xsens.missed_samples(held.counter, sample.counter) + 1
            if self._previous_counter is not None:
                # the held counter must lie on the way from the last accepted one to the successor's (a counter
                # corrupted into a repeat of the last one, or one from the future, does not)
                before = xsens.missed_samples(self._previous_counter, held.counter) + 1
                if before + steps != xsens.missed_samples(self._previous_counter, sample.counter) + 1:
                    return False
        return not jumped or not self._jumps(held_quaternions, quaternions, steps)

    def _accept(self, sample: Sample, quaternions: list | None = None) -> None:
        if sample.counter is not None:
            if self._previous_counter is not None:
                sample.missed = xsens.missed_samples(self._previous_counter, sample.counter)
            self._previous_counter = sample.counter
            self.stats.missed += sample.missed
        if quaternions is not None and any(q is not None for q in quaternions):
            self._previous_quaternions = quaternions

    def _update_stats(self) -> None:
        frames0, bad0, skipped0 = self._baseline
        self.stats.frames = self._parser.frames - frames0 - len(self._pending)
        self.stats.corrupt = self._parser.bad_checksums - bad0 + self._mtdata_corrupt
        self.stats.skipped_bytes = self._parser.bytes_skipped - skipped0
        self.stats.ignored = self._ignored

    def stop(self) -> None:
        """Send GoToConfig (a few times over at most 0.5 s, until its ack) so the device stops streaming.

        Best effort: transport errors are ignored. Bytes read while waiting for the ack are dropped, so poll
        for everything you want before calling it.
        """
        with contextlib.suppress(TransportError, OSError):
            probe_go_to_config(self.transport, 0.5)


def check_device_block(
    where: str, who: str, mt, expected_length: int, output_mode: int, output_settings: int, note: str = ""
) -> None:
    """One device block of a Configuration (0x0D) reply against what the reader set."""
    if mt.data_length != expected_length:
        raise DeviceProtocolError(
            f"{where}: {who} will send {mt.data_length} MTData bytes per sample, but output mode "
            f"0x{output_mode:04X} / settings 0x{output_settings:08X} give {expected_length}{note}; its firmware "
            "lays the data out differently, so it cannot be decoded"
        )
    if mt.output_mode != output_mode or mt.output_settings != output_settings:
        raise DeviceProtocolError(
            f"{where}: {who} reports output mode 0x{mt.output_mode:04X} / settings 0x{mt.output_settings:08X} "
            f"after being set to 0x{output_mode:04X} / 0x{output_settings:08X}"
        )


def _summarise(seen: list[str]) -> str:
    """'got nothing' or 'got 12 x MTDATA (0x32) with 54 data bytes, 1 x ...' for an error message."""
    if not seen:
        return "nothing came back"
    counts: dict[str, int] = {}
    for item in seen:
        counts[item] = counts.get(item, 0) + 1
    return "got " + ", ".join(f"{n} x {what}" for what, n in counts.items())
