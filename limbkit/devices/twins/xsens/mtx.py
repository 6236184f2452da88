"""The MTx twin: a simulated MTx connected directly (BID 0xFF) on a pseudo-terminal."""

from __future__ import annotations

import contextlib
import os
import queue
import select
import struct
import termios
import threading
import time
import tty

import numpy as np

from limbkit.devices import xsens
from limbkit.devices.errors import DecodeError
from limbkit.devices.twins.source import TaskPlayback, sample_at, twin_recording
from limbkit.devices.twins.xsens.samples import mtdata_sample

DEFAULT_DEVICE_ID = 0x00300123
"""An MTx-type device id (type nibble 0x3, ``CMT_DID_TYPEH_MT``)."""
DEFAULT_PRODUCT_CODE = "MTx-28A53G25"
DEFAULT_FIRMWARE = (2, 6, 1)
"""Reported by ReqFWRev; a plausible MTx firmware number, not taken from a device."""

ERROR_INVALID_PERIOD = 0x03
ERROR_INVALID_MESSAGE = 0x04
ERROR_INVALID_BAUDRATE = 0x20
ERROR_INVALID_PARAMETER = 0x21

_PRODUCIBLE_MODE_BITS = xsens.MODE_TEMP | xsens.MODE_CALIBRATED | xsens.MODE_ORIENTATION
MEASUREMENT_MIDS = (xsens.MID.GO_TO_CONFIG, xsens.MID.RESET, xsens.MID.RESET_ORIENTATION, xsens.MID.WAKE_UP_ACK)
"""Requests the twin acts on in measurement mode; it ignores the others."""
# realtime: a device does not wait for a host that stops reading; beyond this many unsent bytes it drops samples
_REALTIME_BACKLOG_BYTES = 4096
# as-fast-as-possible: produce new frames only while fewer bytes than this wait to be written
_FAST_BACKLOG_BYTES = 256


def _termios_speed(baudrate: int) -> int | None:
    return getattr(termios, f"B{baudrate}", None)


class MTxTwin(TaskPlayback):
    """An MTx on a pseudo-terminal; open :attr:`port` with a SerialTransport after :meth:`start`.

    Parameters
    ----------
    recording : limbkit.recording.Recording, optional
        What to play; default :func:`twin_recording("mtx", seed=seed) <twin_recording>`.
    seed : int
        The simulated unit (``mtx1`` under this seed) and seed of the default recording.
    task : str, optional
        Play this arm task (``elbowExtension``, ``abductionHealthy``, ...) instead of the six-position session.
    segment : {"upperarm", "forearm"}
        With ``task``: the segment the MTx is strapped to (default upper arm), with the task's nominal mounting of
        an MTx there (x along the segment towards the proximal joint; z out of the lateral side on the upper arm,
        out of the anterior side, the thumb side in the reference pose, on the forearm).
    run : int, optional
        With ``task``: the run of a task that has several (``abductionHealthy`` 1 or 2; default 1).
    epoch : PlaybackEpoch or float, optional
        With ``task``: when the task starts on ``clock``; default the epoch shared by the twins open now.
    corrupt_fraction : float
        Probability that each byte of the measurement stream (MTData messages) is replaced by a random
        different byte. Replies to the dialogue are never corrupted.
    corruption_seed : int
        Seed of the numpy Generator that chooses the corrupted bytes.
    realtime : bool
        True: one message per output period, paced by ``clock`` (for ``limbkit record``); a host that
        stops reading makes the twin drop samples (see :attr:`dropped`) as a real device would overrun.
        False: messages as fast as the host reads them, in order, never dropped (for fast tests).
    device_id : int
        Answer to ReqDID (an MTx has type nibble 3: 0x003xxxxx).
    disconnect_after_s : float, optional
        Close the master side this many seconds after entering measurement: the host then sees the device
        go away (pyserial raises SerialException, which SerialTransport turns into DeviceDisconnected).
    counter_start : int
        First sample counter (0..65535), to test the wrap at 65536.
    product_code, firmware :
        Answers to ReqProductCode and ReqFWRev.
    baudrate : int, optional
        Emulate a device fixed at this rate: while the host's port is set to another rate (the pty's termios
        speed, which the master sees), bytes from the host are discarded as a UART would garble them. None:
        any rate works (a pty has no line rate).
    measuring_at_start : bool
        Stream from the start (after WakeUp) with the default configuration, as an MTx does when nobody
        answers its WakeUp.
    config_data_length : int, optional
        Data length to report in ReqConfiguration instead of the true one (to test the reader's check).
    silent : bool
        Never answer anything (a dead or absent device); nothing is sent, not even WakeUp.
    output_mode, output_settings, period, skip_factor : int
        Initial configuration (MTx defaults after the reader's usual setup: calibrated + orientation,
        sample counter, quaternion, float32, 100 Hz).
    clock : callable
        The device's time source in seconds (default ``time.monotonic``): it paces the realtime stream and
        measures ``disconnect_after_s``. A test can pass a clock of its own to make device time pass at will.

    Attributes
    ----------
    port : str
        The slave device path (``/dev/pts/N``) after :meth:`start`.
    sent : list of (int, MTDataSample)
        Every MTData message put on the wire, in order: its counter and its decoded (uncorrupted) content.
    sent_times_s : list of float
        With ``task``: the host time (``clock``) at which each message's sample was measured, in the order of
        ``sent``.
    corrupted : set of int
        Counters of the messages with at least one corrupted byte.
    dropped : int
        Samples not sent because a realtime host stopped reading (the counter still advanced).
    requests : list of int
        MIDs of the host messages received, in order.
    disconnected : bool
        True once ``disconnect_after_s`` closed the master.
    """

    def __init__(
        self,
        recording=None,
        *,
        seed: int = 0,
        corrupt_fraction: float = 0.0,
        corruption_seed: int = 0,
        realtime: bool = True,
        device_id: int = DEFAULT_DEVICE_ID,
        disconnect_after_s: float | None = None,
        counter_start: int = 0,
        product_code: str = DEFAULT_PRODUCT_CODE,
        firmware: tuple[int, int, int] = DEFAULT_FIRMWARE,
        baudrate: int | None = None,
        measuring_at_start: bool = False,
        config_data_length: int | None = None,
        silent: bool = False,
        output_mode: int = 0x0006,
        output_settings: int = 0x00000001,
        period: int = xsens.DEFAULT_PERIOD,
        skip_factor: int = 0,
        clock=time.monotonic,
        task: str | None = None,
        segment: str | None = None,
        run: int | None = None,
        epoch=None,
    ) -> None:
        if not 0.0 <= corrupt_fraction <= 1.0:
            raise ValueError(f"corrupt_fraction must be in [0, 1], got {corrupt_fraction}")
        if not 0 <= counter_start < xsens.COUNTER_MODULUS:
            raise ValueError(f"counter_start must be in 0..65535, got {counter_start}")
        if baudrate is not None and _termios_speed(baudrate) is None:
            raise ValueError(f"{baudrate} Bd is not a termios speed")
        recording = self._init_task("mtx", task, segment, seed, run, epoch, clock, recording)
        self.recording = recording if recording is not None else twin_recording("mtx", seed=seed)
        self.corrupt_fraction = float(corrupt_fraction)
        self._rng = np.random.default_rng(corruption_seed)
        self.realtime = bool(realtime)
        self._clock = clock
        self.device_id = int(device_id)
        self.disconnect_after_s = disconnect_after_s
        self.counter_start = int(counter_start)
        self.product_code = product_code
        self.firmware = tuple(firmware)
        self.baudrate = baudrate
        self.measuring_at_start = measuring_at_start
        self.config_data_length = config_data_length
        self.silent = silent
        self.output_mode = output_mode
        self.output_settings = output_settings
        self.period = period
        self.skip_factor = skip_factor
        self.baudrate_code = 0x02
        self.error_mode = 0x0001
        self.layout = xsens.mtdata_layout(output_mode, output_settings)

        self.port: str | None = None
        self.sent: list[tuple[int, xsens.MTDataSample]] = []
        self.corrupted: set[int] = set()
        self.dropped = 0
        self.requests: list[int] = []
        self.disconnected = False
        self.error: BaseException | None = None

        self._master: int | None = None
        self._slave: int | None = None
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._out = bytearray()
        self._parser = xsens.XbusStreamParser(bids=(xsens.BID_MASTER,))
        self._measuring = False
        self._index = 0  # messages generated so far (sample index and counter offset)
        self._grid_next = 0  # task mode: grid step of the next message (due at epoch + step * output period)
        self._epoch_seen: float | None = None
        self._next_due = 0.0
        self._measurement_started = 0.0
        self._commands: queue.SimpleQueue = queue.SimpleQueue()  # work for the device thread from other threads

    # ------------------------------------------------------------------------------------------------------
    # life cycle
    # ------------------------------------------------------------------------------------------------------

    def start(self) -> MTxTwin:
        """Open the pseudo-terminal, set it raw (bytes pass unchanged) and start answering; returns self."""
        if self._thread is not None:
            raise RuntimeError("MTxTwin already started")
        self._master, self._slave = os.openpty()
        # Raw mode: no echo, no CR/LF translation, no XON/XOFF, 8 bits; pyserial sets the same when it opens.
        tty.setraw(self._slave)
        os.set_blocking(self._master, False)
        self.port = os.ttyname(self._slave)
        if not self.silent:
            self._out += xsens.encode_frame(xsens.MID.WAKE_UP)
            if self.measuring_at_start:
                self._enter_measurement()
        self._thread = threading.Thread(target=self._run, name=f"MTxTwin {self.port}", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """End the thread and close both ends of the pseudo-terminal. Stopping twice is harmless."""
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=5.0)
        self._release_epoch()
        self._close_master()
        if self._slave is not None:
            with contextlib.suppress(OSError):
                os.close(self._slave)
            self._slave = None

    def __enter__(self) -> MTxTwin:
        return self.start() if self._thread is None else self

    def __exit__(self, *exc) -> None:
        self.stop()

    def _close_master(self) -> None:
        if self._master is not None:
            with contextlib.suppress(OSError):
                os.close(self._master)
            self._master = None

    def wake_up(self) -> None:
        """Simulate a power cycle now: the twin leaves measurement and sends WakeUp (0x3E) again.

        Use it after the host has opened the port: pyserial discards what arrived before it opened the port,
        so the WakeUp sent by :meth:`start` is usually gone, as it is with a real MTx powered before the host
        opened the port.
        """
        self._commands.put(self._power_up)

    def _power_up(self) -> None:
        self._measuring = False
        self._out += xsens.encode_frame(xsens.MID.WAKE_UP)

    @property
    def measuring(self) -> bool:
        """Whether the twin is in measurement mode (streaming MTData)."""
        return self._measuring

    @property
    def counter(self) -> int:
        """Sample counter of the next message."""
        return (self.counter_start + self._index) % xsens.COUNTER_MODULUS

    # ------------------------------------------------------------------------------------------------------
    # the device thread
    # ------------------------------------------------------------------------------------------------------

    def _run(self) -> None:
        try:
            while not self._stop.is_set():
                if not self._step_once():
                    break
        except BaseException as error:  # kept for tests; the host sees the device go silent
            self.error = error
        finally:
            if self.disconnected:
                self._close_master()

    def _output_interval_s(self) -> float:
        return self.period * (self.skip_factor + 1) / xsens.PERIOD_CLOCK_HZ

    def _step_once(self) -> bool:
        master = self._master
        assert master is not None  # the device thread runs between start() and stop()
        while not self._commands.empty():
            self._commands.get_nowait()()
        now = self._clock()
        if self._measuring:
            if self.disconnect_after_s is not None and now - self._measurement_started >= self.disconnect_after_s:
                self.disconnected = True
                return False
            self._produce(now)
        if self._measuring and self.realtime:
            timeout = min(max(self._next_due - self._clock(), 0.0), 0.02)
        elif self._measuring and len(self._out) < _FAST_BACKLOG_BYTES:
            timeout = 0.0
        else:
            timeout = 0.02
        writable = [master] if self._out else []
        readable, ready_to_write, _ = select.select([master], writable, [], timeout)
        if readable:
            try:
                data = os.read(master, 4096)
            except BlockingIOError:
                data = b""
            except OSError:
                return False  # the pty went away
            if data and not self.silent:
                self._receive(data)
        if ready_to_write and self._out:
            try:
                written = os.write(master, self._out)
            except BlockingIOError:
                written = 0
            except OSError:
                return False
            del self._out[:written]
        return True

    def _host_rate_matches(self) -> bool:
        if self.baudrate is None:
            return True
        assert self._master is not None  # asked while answering the host, with the pty open
        try:
            speed = termios.tcgetattr(self._master)[4]
        except termios.error:
            return True
        return speed == _termios_speed(self.baudrate)

    # ------------------------------------------------------------------------------------------------------
    # measurement stream
    # ------------------------------------------------------------------------------------------------------

    def _enter_measurement(self) -> None:
        self.layout = xsens.mtdata_layout(self.output_mode, self.output_settings)
        self._measuring = True
        self._measurement_started = self._clock()
        self._next_due = self._measurement_started + self._output_interval_s()
        self._epoch_seen = None
        self._align_to_epoch(self._measurement_started)

    def _align_to_epoch(self, now: float) -> None:
        """Task mode: the next message is the first grid step due at or after ``now`` (on entering measurement,
        and again when the epoch has moved).
        """
        if self.playback is None or self._epoch_seen == self._task_epoch().start(now):
            return
        interval = self._output_interval_s()
        self._grid_next = self._grid_first(now, interval)
        self._next_due = self._started_epoch_s() + self._grid_next * interval
        self._epoch_seen = self._started_epoch_s()

    def _task_values(self) -> dict:
        """Task mode: the values of the next message's grid step (and move on to the next step)."""
        interval = self._output_interval_s()
        step = self._grid_next
        self._grid_next += 1
        self.sent_times_s.append(self._started_epoch_s() + step * interval)
        playback = self.playback
        assert playback is not None  # task mode
        return playback.sample(int(round(step * interval * playback.fs_hz)))

    def _produce(self, now: float) -> None:
        if self.realtime:
            if self.playback is not None:
                self._align_to_epoch(now)
            while self._measuring and now >= self._next_due:
                if self.playback is not None:
                    self._next_due = self._started_epoch_s() + (self._grid_next + 1) * self._output_interval_s()
                else:
                    self._next_due += self._output_interval_s()
                if len(self._out) > _REALTIME_BACKLOG_BYTES:
                    self._index += 1  # the device's counter runs on; the sample never reaches the wire
                    self._grid_next += 1
                    self.dropped += 1
                    continue
                self._emit()
        else:
            while self._measuring and len(self._out) < _FAST_BACKLOG_BYTES:
                self._emit()

    def _emit(self) -> None:
        counter = self.counter
        values = self._task_values() if self.playback is not None else sample_at(self.recording, self._index)
        sample = self._mtdata_sample(values, counter)
        payload = xsens.encode_mtdata(sample, self.layout)
        self.sent.append((counter, xsens.decode_mtdata(payload, self.layout)))
        self._put_measurement(xsens.encode_frame(xsens.MID.MTDATA, payload), counter)

    def _put_measurement(self, message: bytes, counter: int) -> None:
        """Queue one measurement message, its bytes corrupted at ``corrupt_fraction``; advance the index."""
        frame = bytearray(message)
        if self.corrupt_fraction > 0.0:
            hit = np.flatnonzero(self._rng.random(len(frame)) < self.corrupt_fraction)
            if hit.size:
                # add 1..255 modulo 256: always a different byte, uniformly among the other 255 values
                shifts = self._rng.integers(1, 256, size=hit.size)
                for position, shift in zip(hit.tolist(), shifts.tolist(), strict=True):
                    frame[position] = (frame[position] + shift) & 0xFF
                self.corrupted.add(counter)
        self._out += frame
        self._index += 1

    def _mtdata_sample(self, values: dict, counter: int) -> xsens.MTDataSample:
        """The MTDataSample the current layout carries for one recording sample."""
        return mtdata_sample(self.layout, values, counter)

    # ------------------------------------------------------------------------------------------------------
    # configuration dialogue
    # ------------------------------------------------------------------------------------------------------

    def _receive(self, data: bytes) -> None:
        if not self._host_rate_matches():
            return  # at the wrong line rate the UART would deliver garbage: nothing is understood
        for frame in self._parser.feed(data):
            self.requests.append(frame.mid)
            if self._measuring and frame.mid not in MEASUREMENT_MIDS:
                continue
            self._answer(frame)

    def _reply(self, request_mid: int, data: bytes = b"", bid: int = xsens.BID_MASTER) -> None:
        self._out += xsens.acknowledge(request_mid, data, bid=bid)

    def _error(self, code: int, bid: int = xsens.BID_MASTER) -> None:
        self._out += xsens.encode_frame(xsens.MID.ERROR, bytes([code]), bid=bid)

    def _answer(self, frame: xsens.XbusFrame) -> None:
        mid, data = frame.mid, frame.data
        M = xsens.MID
        if mid == M.GO_TO_CONFIG:
            self._measuring = False
            self._reply(mid)
        elif mid == M.GO_TO_MEASUREMENT:
            self._reply(mid)
            self._enter_measurement()
        elif mid == M.WAKE_UP_ACK:
            pass  # stays in configuration mode; nothing is sent back
        elif mid == M.RESET:
            self._measuring = False
            self._reply(mid)
            self._out += xsens.encode_frame(M.WAKE_UP)
        elif mid == M.REQ_DID:
            self._reply(mid, struct.pack(">I", self.device_id))
        elif mid == M.REQ_PRODUCT_CODE:
            self._reply(mid, self.product_code.encode("ascii"))
        elif mid == M.REQ_FW_REV:
            self._reply(mid, bytes(self.firmware))
        elif mid == M.SET_OUTPUT_MODE:
            self._setting_u16(frame, "output_mode", self._valid_mode)
        elif mid == M.SET_OUTPUT_SETTINGS:
            if not data:
                self._reply(mid, struct.pack(">I", self.output_settings))
            elif len(data) == 4:
                value = struct.unpack(">I", data)[0]
                if self._valid_layout(self.output_mode, value):
                    self.output_settings = value
                    self._reply(mid)
                else:
                    self._error(ERROR_INVALID_PARAMETER)
            else:
                self._error(ERROR_INVALID_MESSAGE)
        elif mid == M.SET_PERIOD:
            self._setting_u16(frame, "period", lambda v: v > 0, ERROR_INVALID_PERIOD)
        elif mid == M.SET_OUTPUT_SKIP_FACTOR:
            self._setting_u16(frame, "skip_factor", lambda v: True)
        elif mid == M.SET_ERROR_MODE:
            self._setting_u16(frame, "error_mode", lambda v: v <= 3)
        elif mid == M.SET_BAUDRATE:
            if not data:
                self._reply(mid, bytes([self.baudrate_code]))
            elif len(data) == 1 and data[0] in xsens.BAUDRATE_CODES:
                self.baudrate_code = data[0]  # takes effect after a reset on a real MTx; not emulated
                self._reply(mid)
            else:
                self._error(ERROR_INVALID_BAUDRATE)
        elif mid == M.REQ_DATA_LENGTH:
            self._reply(mid, struct.pack(">H", self._current_layout().length))
        elif mid == M.REQ_CONFIGURATION:
            self._reply(mid, xsens.encode_configuration(self.configuration()))
        elif mid == M.RESET_ORIENTATION and len(data) == 2:
            self._reply(mid)
        else:
            # SetOutputConfiguration (0xC0) is Mark IV only: an MTx answers Error 0x04 (PROTOCOLS.md 3.2)
            self._error(ERROR_INVALID_MESSAGE)

    def _setting_u16(self, frame: xsens.XbusFrame, attribute: str, valid, error_code: int = ERROR_INVALID_PARAMETER):
        if not frame.data:
            self._reply(frame.mid, struct.pack(">H", getattr(self, attribute)))
        elif len(frame.data) == 2:
            value = struct.unpack(">H", frame.data)[0]
            if valid(value):
                setattr(self, attribute, value)
                self._reply(frame.mid)
            else:
                self._error(error_code)
        else:
            self._error(ERROR_INVALID_MESSAGE)

    def _valid_mode(self, mode: int) -> bool:
        return self._producible_mode(mode, self.output_settings)

    @classmethod
    def _producible_mode(cls, mode: int, settings: int) -> bool:
        """Whether the twin can produce output ``mode`` with ``settings`` (MTx outputs only)."""
        if mode & xsens.MODE_RAW:
            return mode == xsens.MODE_RAW and cls._valid_layout(mode, settings)
        return not mode & ~_PRODUCIBLE_MODE_BITS and cls._valid_layout(mode, settings)

    @staticmethod
    def _valid_layout(mode: int, settings: int) -> bool:
        try:
            xsens.mtdata_layout(mode, settings)
        except DecodeError:
            return False
        return True

    def _current_layout(self) -> xsens.MTDataLayout:
        return xsens.mtdata_layout(self.output_mode, self.output_settings)

    def configuration(self) -> xsens.Configuration:
        """The Configuration (0x0D) the twin reports now (one MT; date and time fields are fixed ASCII)."""
        length = self._current_layout().length if self.config_data_length is None else self.config_data_length
        return xsens.Configuration(
            master_device_id=self.device_id,
            sample_period=self.period,
            output_skip_factor=self.skip_factor,
            syncin_mode=0,
            syncin_skip_factor=0,
            syncin_offset=0,
            date=b"20200101",
            time=b"12000000",
            devices=(xsens.DeviceConfiguration(self.device_id, length, self.output_mode, self.output_settings),),
        )
