"""Live reader for the Xsens MTx over a serial port (Xbus protocol, legacy MTData 0x32).

:class:`MTxReader` runs the configuration dialogue of an MTx connected directly (BID 0xFF; one MT, no Xbus
Master), then turns the MTData stream into :class:`~limbkit.devices.reader.Sample` objects. The byte layouts
are those of :mod:`limbkit.devices.xsens` (PROTOCOLS.md section 3); this module only adds the dialogue:

1. GoToConfig (0x30), sent again every 0.1 s until GoToConfigAck (0x31) arrives: a streaming MTx may miss a
   single request, and the MTData frames that arrive meanwhile are discarded.
2. ReqDID (0x00), ReqProductCode (0x1C), ReqFWRev (0x12): identification, kept in :attr:`MTxReader.info`.
3. SetOutputMode (0xD0), SetOutputSettings (0xD2), SetPeriod (0x04), SetOutputSkipFactor (0xD4, optional).
4. ReqConfiguration (0x0C): the data length the device will send must equal the one the output mode and
   settings give (:func:`limbkit.devices.xsens.mtdata_layout`), otherwise decoding would be wrong.
5. GoToMeasurement (0x10) and its ack; MTData follows.

Every step waits about a second for its reply and retries a few times; when it fails, the
:class:`~limbkit.devices.errors.DeviceProtocolError` names the step and what came back instead (an Error
0x42 message is decoded with its meaning). A WakeUp (0x3E, the MTx was just powered or reset) is answered with
WakeUpAck (0x3F) during the dialogue so that the device stays in configuration mode.

Baud rate: when the reader is given no baud rate and its transport is a
:class:`~limbkit.devices.transport.SerialTransport` (possibly inside a
:class:`~limbkit.devices.transport.TappedTransport`), it tries the rates of :data:`BAUDRATE_CANDIDATES` in
turn with GoToConfig, like :func:`find_baudrate` does for a port name.

Units and frames of the samples: acceleration m/s^2 and rate of turn rad/s in the sensor frame S (fixed to the
housing), magnetic field normalised to the Earth field (|B| = 1, arbitrary units) in S, orientation as the
scalar-first quaternion R_GS rotating S to the MTx global frame (x magnetic north, y west, z up: NWU).
"""

from __future__ import annotations

import math
import time
from collections import deque
from typing import Iterable

from limbkit.devices import reader as _reader
from limbkit.devices import xsens
from limbkit.devices.errors import DecodeError, DeviceDisconnected, DeviceProtocolError, TransportError
from limbkit.devices.reader import ChannelSpec, Reader, Sample
from limbkit.devices.transport import SerialTransport, Transport

BAUDRATE_CANDIDATES = (115200, 460800, 921600, 230400, 57600, 38400, 19200, 9600)
"""Baud rates tried by :func:`find_baudrate`, most likely first (115200 is the MTx default; the order is that
of the ethz driver's ``find_baudrate``)."""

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

# how often GoToConfig is repeated while waiting for its ack
QUATERNION_NORM_TOLERANCE = 1e-3
"""A float32 unit quaternion's squared norm is within about 1e-7 of one; beyond this the frame is corrupt."""
_GO_TO_CONFIG_RESEND_S = 0.1
# the longest single transport read inside the dialogue (keeps deadlines accurate)
_DIALOGUE_READ_S = 0.05

# Channel descriptions: the same text as the simulated MTx dataset (limbkit.sim.sensors._simulate_mtx)
_ACC = ChannelSpec("acc", 3, "m/s^2", "n/a", "local", "calibrated acceleration (specific force)", False)
_GYR = ChannelSpec("gyr", 3, "rad/s", "n/a", "local", "calibrated rate of turn", False)
_MAG = ChannelSpec("mag", 3, "n/a", "a.u.", "local",
                   "calibrated magnetic field normalised to the local Earth field (|B| = 1)", False)
_ORI = ChannelSpec("ori", 4, "n/a", "n/a", "global", "orientation of the on-board Xsens filter, R_GS (NWU)", False)
_TEMP = ChannelSpec("temp", 1, "oC", "n/a", "n/a", "internal temperature of the MTx", False)
_RAW_ACC = ChannelSpec("acc", 3, "n/a", "count", "local", "raw accelerometer ADC output, unsigned 16-bit", True)
_RAW_GYR = ChannelSpec("gyr", 3, "n/a", "count", "local", "raw gyroscope ADC output, unsigned 16-bit", True)
_RAW_MAG = ChannelSpec("mag", 3, "n/a", "count", "local", "raw magnetometer ADC output, unsigned 16-bit", True)
_RAW_TEMP = ChannelSpec("temp", 1, "n/a", "count", "n/a", "raw temperature sensor ADC output, unsigned 16-bit",
                        True)
_COUNTER = ChannelSpec("counter", 1, "n/a", "count", "n/a",
                       "MTx sample counter as sent (one count per sample, wraps at 65536)", True)

_SUPPORTED_MODE_BITS = xsens.MODE_TEMP | xsens.MODE_CALIBRATED | xsens.MODE_ORIENTATION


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


def _serial_inside(transport: Transport) -> SerialTransport | None:
    """The :class:`SerialTransport` a transport is or wraps (TappedTransport keeps it in ``inner``)."""
    seen = 0
    while transport is not None and seen < 8:
        if isinstance(transport, SerialTransport):
            return transport
        transport = getattr(transport, "inner", None)
        seen += 1
    return None


def _probe_go_to_config(transport: Transport, timeout_s: float) -> bool:
    """Whether the device answers GoToConfig with its ack within ``timeout_s`` at the current baud rate."""
    parser = xsens.XbusStreamParser(bids=(xsens.BID_MASTER,))
    deadline = time.monotonic() + timeout_s
    next_send = 0.0
    while True:
        now = time.monotonic()
        if now >= deadline:
            return False
        if now >= next_send:
            transport.write(xsens.go_to_config())
            next_send = now + _GO_TO_CONFIG_RESEND_S
        data = transport.read(min(_DIALOGUE_READ_S, max(deadline - now, 0.001)))
        for frame in parser.feed(data):
            if xsens.is_ack(frame, xsens.MID.GO_TO_CONFIG):
                return True
            if frame.mid == xsens.MID.WAKE_UP:
                transport.write(xsens.wake_up_ack())  # keeps a device that just powered up in config mode


def _probe_transport(transport: Transport, candidates: Iterable[int], timeout_s: float) -> int:
    """Set each candidate rate on ``transport`` and return the first at which GoToConfig is acknowledged."""
    tried = []
    for baudrate in candidates:
        tried.append(baudrate)
        transport.set_baudrate(baudrate)
        inner = _serial_inside(transport)
        if inner is not None:
            inner.discard_input()  # bytes received at the previous rate are noise at this one
        if _probe_go_to_config(transport, timeout_s):
            return baudrate
    raise DeviceProtocolError(
        f"GoToConfig (baud-rate detection): {transport.description}: no GoToConfigAck at any of "
        f"{', '.join(str(b) for b in tried)} Bd. Is the MTx powered and connected to this port?")


def find_baudrate(port: str, candidates: Iterable[int] = BAUDRATE_CANDIDATES, *, timeout_s: float = 0.3) -> int:
    """The baud rate at which the MTx on ``port`` answers GoToConfig.

    Opens a :class:`~limbkit.devices.transport.SerialTransport` at each candidate rate in turn, sends
    GoToConfig (repeated every 0.1 s) and returns the first rate that brings GoToConfigAck within
    ``timeout_s``. The device is left in configuration mode.

    Parameters
    ----------
    port : str
        Serial device, e.g. ``/dev/ttyUSB0``.
    candidates : iterable of int
        Rates in Bd, tried in order (default :data:`BAUDRATE_CANDIDATES`).
    timeout_s : float
        How long to wait for the ack at each rate, in seconds.

    Raises
    ------
    DeviceNotFound
        The port cannot be opened.
    DeviceProtocolError
        No candidate rate brought an ack (the message lists the rates tried).
    """
    tried = []
    for baudrate in candidates:
        tried.append(baudrate)
        with SerialTransport(port, baudrate) as transport:
            transport.discard_input()
            if _probe_go_to_config(transport, timeout_s):
                return baudrate
    raise DeviceProtocolError(
        f"GoToConfig (baud-rate detection): serial {port}: no GoToConfigAck at any of "
        f"{', '.join(str(b) for b in tried)} Bd. Is the MTx powered and connected to this port?")


class MTxReader(Reader):
    """An Xsens MTx connected directly to a serial port: configuration dialogue, then MTData samples.

    Parameters
    ----------
    transport : Transport
        Usually a :class:`~limbkit.devices.transport.SerialTransport` (8N1); a
        :class:`~limbkit.devices.transport.ReplayTransport` of a capture also works (see :meth:`configure`).
    output_mode : int
        Xbus output mode (u16). Supported: any combination of 0x0001 temperature, 0x0002 calibrated data and
        0x0004 orientation, or 0x4000 raw ADC counts alone. Default 0x0006 (calibrated + orientation).
    output_settings : int
        Xbus output settings (u32). Orientation must be a quaternion (bits 3:2 = 00; Euler and matrix are
        refused because the ``ori`` channel is a quaternion); any data format (float32, 12.20, 16.32,
        float64); bit 0 = 1 adds the sample counter. The NED bit (31) is refused: the channels say NWU.
        Default 0x00000001 (sample counter, quaternion, float32, acc/gyr/mag all present).
    rate_hz : float
        Sample rate; must be 115200 Hz divided by an integer (100 Hz gives the default period 1152).
    baudrate : int or None
        Serial rate in Bd. None: detect it (serial transports only) by trying :data:`BAUDRATE_CANDIDATES`.
    skip_factor : int or None
        SetOutputSkipFactor value sent during configuration (0: every sample); None sends nothing.
    step_timeout_s : float
        Seconds to wait for the reply of each attempt of a dialogue step.
    retries : int
        Attempts per step before :class:`~limbkit.devices.errors.DeviceProtocolError`.

    Raises
    ------
    ValueError
        An output mode or settings this reader cannot record, or a rate the period cannot express.
    """

    device = "mtx"
    counter_modulus = xsens.COUNTER_MODULUS
    manufacturer = "Xsens"
    model_name = "MTx"

    def __init__(self, transport: Transport, *, output_mode: int = 0x0006, output_settings: int = 0x00000001,
                 rate_hz: float = 100.0, baudrate: int | None = None, skip_factor: int | None = 0,
                 step_timeout_s: float = 1.0, retries: int = 3) -> None:
        super().__init__(transport)
        self.layout = self._check_layout(output_mode, output_settings)
        self.output_mode = output_mode
        self.output_settings = output_settings
        self.period = xsens.period_for_rate(rate_hz)
        if skip_factor is not None and not 0 <= skip_factor <= 0xFFFF:
            raise ValueError(f"skip factor must be in 0..65535, got {skip_factor}")
        self.skip_factor = skip_factor
        self.baudrate = baudrate
        self.step_timeout_s = float(step_timeout_s)
        self.retries = max(int(retries), 1)
        # Until configure() has run, poll() decodes with the settings asked for (a replay without dialogue).
        self.rate_hz = xsens.rate_for_period(self.period) / ((skip_factor or 0) + 1)
        self._parser = xsens.XbusStreamParser(bids=(xsens.BID_MASTER,))
        self._pending: deque[tuple[xsens.XbusFrame, float]] = deque()
        self._baseline = (0, 0, 0)  # parser frames / bad checksums / skipped bytes before measurement
        self._mtdata_corrupt = 0
        self._ignored = 0
        self._previous_counter: int | None = None
        self._held: Sample | None = None  # a sample after a counter skip, waiting for its successor
        self._disconnect: DeviceDisconnected | None = None

    # ------------------------------------------------------------------------------------------------------
    # layout and channels
    # ------------------------------------------------------------------------------------------------------

    @staticmethod
    def _check_layout(output_mode: int, output_settings: int) -> xsens.MTDataLayout:
        try:
            layout = xsens.mtdata_layout(output_mode, output_settings)
        except DecodeError as error:
            raise ValueError(f"MTxReader: {error}") from None
        if output_mode & xsens.MODE_RAW:
            if output_mode != xsens.MODE_RAW:
                raise ValueError(f"MTxReader: output mode 0x{output_mode:04X}: raw mode is supported alone "
                                 "(0x4000); raw GPS is an MTi-G output")
            return layout
        if output_mode & ~_SUPPORTED_MODE_BITS:
            raise ValueError(
                f"MTxReader: output mode 0x{output_mode:04X} has bits 0x{output_mode & ~_SUPPORTED_MODE_BITS:04X} "
                "(auxiliary, position, velocity, status) that an MTx recording does not carry; use temperature "
                "0x0001, calibrated 0x0002, orientation 0x0004 or raw 0x4000")
        if (output_mode & xsens.MODE_ORIENTATION
                and output_settings & xsens.SETTINGS_ORIENTATION_MASK != xsens.SETTINGS_QUATERNION):
            raise ValueError(f"MTxReader: output settings 0x{output_settings:08X} ask for Euler angles or a "
                             "matrix; the 'ori' channel is a quaternion, so use quaternion output (bits 3:2 = 00)")
        if output_settings & xsens.SETTINGS_NED:
            raise ValueError(f"MTxReader: output settings 0x{output_settings:08X} ask for NED output; the "
                             "recording's global frame is NWU (MTx default), so clear bit 31")
        if not any(name in ("acc_mps2", "gyr_rad_s", "mag", "quaternion", "temperature_c")
                   for name, _, _ in layout.fields):
            raise ValueError(f"MTxReader: output mode 0x{output_mode:04X} / settings 0x{output_settings:08X} "
                             "give no sensor data")
        return layout

    def channels(self) -> list[ChannelSpec]:
        """Channels in file order: acc, gyr, mag, ori (those the output mode holds), temp, then counter."""
        present = {name for name, _, _ in self.layout.fields}
        if self.output_mode & xsens.MODE_RAW:
            specs = [_RAW_ACC, _RAW_GYR, _RAW_MAG, _RAW_TEMP]
        else:
            specs = [spec for name, spec in (("acc_mps2", _ACC), ("gyr_rad_s", _GYR), ("mag", _MAG),
                                             ("quaternion", _ORI), ("temperature_c", _TEMP)) if name in present]
        if self.layout.sample_counter:
            specs.append(_COUNTER)
        return specs

    def _values(self, sample: xsens.MTDataSample) -> dict:
        if self.output_mode & xsens.MODE_RAW:
            values = {"acc": tuple(sample.raw_acc), "gyr": tuple(sample.raw_gyr), "mag": tuple(sample.raw_mag),
                      "temp": (sample.raw_temperature,)}
        else:
            values = {}
            for name, kind in (("acc_mps2", "acc"), ("gyr_rad_s", "gyr"), ("mag", "mag"), ("quaternion", "ori")):
                value = getattr(sample, name)
                if value is not None:
                    values[kind] = tuple(value)
            if sample.temperature_c is not None:
                values["temp"] = (sample.temperature_c,)
        if self.layout.sample_counter:
            values["counter"] = (sample.sample_counter,)
        return values

    # ------------------------------------------------------------------------------------------------------
    # dialogue
    # ------------------------------------------------------------------------------------------------------

    def _next_frame(self, deadline: float) -> xsens.XbusFrame | None:
        """The next frame from the device before ``deadline`` (monotonic s), or None."""
        while not self._pending:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            data = self.transport.read(min(_DIALOGUE_READ_S, remaining))
            stamp = _reader.now()
            for frame in self._parser.feed(data):
                self._pending.append((frame, stamp))
        return self._pending.popleft()[0]

    def _wait_for(self, step: str, reply_mid: int, deadline: float, seen: list[str],
                  resend: bytes | None = None) -> xsens.XbusFrame | None:
        """Frames until one with ``reply_mid`` (returned) or an Error (raised); None at the deadline.

        MTData and stray replies of earlier requests are dropped (kept in ``seen`` for the error message);
        a WakeUp is answered with WakeUpAck. ``resend`` is written again every 0.1 s (GoToConfig).
        """
        next_resend = time.monotonic() + _GO_TO_CONFIG_RESEND_S
        while True:
            limit = min(deadline, next_resend) if resend is not None else deadline
            frame = self._next_frame(limit)
            if frame is None:
                if time.monotonic() >= deadline:
                    return None
                if resend is not None and time.monotonic() >= next_resend:
                    self.transport.write(resend)
                    next_resend = time.monotonic() + _GO_TO_CONFIG_RESEND_S
                continue
            if frame.mid == reply_mid:
                return frame
            if frame.mid == xsens.MID.WAKE_UP:
                # the device was reset or powered up: the ack keeps it in configuration mode
                self.transport.write(xsens.wake_up_ack())
                seen.append("WakeUp (answered with WakeUpAck)")
                continue
            if frame.mid == xsens.MID.ERROR:
                raise DeviceProtocolError(f"MTx {step}: {self.transport.description}: the device answered "
                                          f"{describe_frame(frame)}")
            seen.append(describe_frame(frame))

    def _step(self, step: str, message: bytes, reply_mid: int, *, resend: bool = False) -> xsens.XbusFrame:
        """Send ``message`` and return the reply with ``reply_mid``; retry, then raise naming the step."""
        seen: list[str] = []
        for _ in range(self.retries):
            self.transport.write(message)
            deadline = time.monotonic() + self.step_timeout_s
            frame = self._wait_for(step, reply_mid, deadline, seen, resend=message if resend else None)
            if frame is not None:
                return frame
        raise DeviceProtocolError(
            f"MTx {step}: {self.transport.description}: no {mid_name(reply_mid)} within "
            f"{self.retries} x {self.step_timeout_s:g} s; " + _summarise(seen))

    def _decode(self, step: str, decoder, frame: xsens.XbusFrame):
        try:
            return decoder(frame)
        except DecodeError as error:
            raise DeviceProtocolError(f"MTx {step}: {self.transport.description}: {error}") from None

    def configure(self) -> None:
        """Run the configuration dialogue and start measurement.

        Afterwards :attr:`rate_hz` is the sample rate, :attr:`info` holds ``device_id`` (8 hex digits),
        ``device_type``, ``product_code``, ``firmware`` ("major.minor.revision"), ``period`` (1/115200 s),
        ``skip_factor``, ``output_mode`` and ``output_settings`` (hex strings), ``data_length`` (bytes),
        ``baudrate`` (Bd, None when the transport has none) and ``configuration`` (the 0x0D reply, hex).

        On a :class:`~limbkit.devices.transport.ReplayTransport` the dialogue replays too: the replies are in
        the capture in the order they arrived, and each step takes the next frame with its reply MID.

        Raises
        ------
        DeviceProtocolError
            A step got no reply, an Error message, or a reply that contradicts the request; the message names
            the step (GoToConfig, ReqDID, ..., GoToMeasurement) and what came back.
        DeviceDisconnected
            The transport went away.
        """
        transport = self.transport
        serial = _serial_inside(transport)
        if self.baudrate is None and serial is not None:
            self.baudrate = _probe_transport(transport, BAUDRATE_CANDIDATES, min(self.step_timeout_s, 0.3))
        elif self.baudrate is not None:
            try:
                transport.set_baudrate(self.baudrate)
            except TransportError as error:
                raise DeviceProtocolError(f"MTx baud rate: {error}") from None
        self._step("GoToConfig", xsens.go_to_config(), xsens.MID.GO_TO_CONFIG_ACK, resend=True)
        device_id = self._decode("ReqDID", xsens.decode_device_id,
                                 self._step("ReqDID", xsens.req_device_id(), xsens.MID.DEVICE_ID))
        kind = xsens.device_type(device_id)
        if kind == "xbus-master":
            raise DeviceProtocolError(f"MTx ReqDID: device id {device_id:08X} is an Xbus Master; MTxReader reads "
                                      "one MTx connected directly")
        product_code = self._decode("ReqProductCode", xsens.decode_product_code,
                                    self._step("ReqProductCode", xsens.req_product_code(), xsens.MID.PRODUCT_CODE))
        firmware = self._decode("ReqFWRev", xsens.decode_firmware_rev,
                                self._step("ReqFWRev", xsens.req_firmware_rev(), xsens.MID.FIRMWARE_REV))
        self._step("SetOutputMode", xsens.set_output_mode(self.output_mode), xsens.MID.SET_OUTPUT_MODE_ACK)
        self._step("SetOutputSettings", xsens.set_output_settings(self.output_settings),
                   xsens.MID.SET_OUTPUT_SETTINGS_ACK)
        self._step("SetPeriod", xsens.set_period(self.period), xsens.MID.SET_PERIOD_ACK)
        if self.skip_factor is not None:
            self._step("SetOutputSkipFactor", xsens.set_output_skip_factor(self.skip_factor),
                       xsens.MID.SET_OUTPUT_SKIP_FACTOR_ACK)
        reply = self._step("ReqConfiguration", xsens.req_configuration(), xsens.MID.CONFIGURATION)
        try:
            configuration = xsens.decode_configuration(reply.data)
        except DecodeError as error:
            raise DeviceProtocolError(f"MTx ReqConfiguration: {transport.description}: {error}") from None
        self._check_configuration(configuration)
        self._step("GoToMeasurement", xsens.go_to_measurement(), xsens.MID.GO_TO_MEASUREMENT_ACK)

        inner_rate = getattr(serial, "baudrate", None) if serial is not None else None
        self.rate_hz = xsens.rate_for_period(self.period) / ((self.skip_factor or 0) + 1)
        self.info = {
            "device_id": f"{device_id:08X}",
            "device_type": kind,
            "product_code": product_code,
            "firmware": ".".join(str(v) for v in firmware),
            "period": self.period,
            "skip_factor": self.skip_factor,
            "output_mode": f"0x{self.output_mode:04X}",
            "output_settings": f"0x{self.output_settings:08X}",
            "data_length": self.layout.length,
            "baudrate": inner_rate if inner_rate is not None else self.baudrate,
            "configuration": reply.data.hex(),
        }
        # Measurement starts here: frames of the dialogue are not part of the statistics; MTData that came
        # in the same chunk as the GoToMeasurement ack stays queued for poll().
        self._baseline = (self._parser.frames - len(self._pending), self._parser.bad_checksums,
                          self._parser.bytes_skipped)
        self._ignored = 0
        self._mtdata_corrupt = 0
        self._previous_counter = None
        self._held = None
        self._disconnect = None
        self.stats = type(self.stats)()

    def _check_configuration(self, configuration: xsens.Configuration) -> None:
        where = f"MTx ReqConfiguration: {self.transport.description}"
        if not configuration.devices:
            raise DeviceProtocolError(f"{where}: the Configuration lists no MT")
        mt = configuration.devices[0]
        if len(configuration.devices) > 1:
            raise DeviceProtocolError(f"{where}: {len(configuration.devices)} MTs behind an Xbus Master; "
                                      "MTxReader reads one MTx connected directly")
        if mt.data_length != self.layout.length:
            raise DeviceProtocolError(
                f"{where}: the device will send {mt.data_length} MTData bytes per sample, but output mode "
                f"0x{self.output_mode:04X} / settings 0x{self.output_settings:08X} give {self.layout.length}; "
                "its firmware lays the data out differently, so it cannot be decoded")
        if mt.output_mode != self.output_mode or mt.output_settings != self.output_settings:
            raise DeviceProtocolError(
                f"{where}: the device reports output mode 0x{mt.output_mode:04X} / settings "
                f"0x{mt.output_settings:08X} after being set to 0x{self.output_mode:04X} / "
                f"0x{self.output_settings:08X}")
        if configuration.sample_period != self.period:
            raise DeviceProtocolError(f"{where}: the device reports period {configuration.sample_period} after "
                                      f"being set to {self.period}")

    # ------------------------------------------------------------------------------------------------------
    # measurement
    # ------------------------------------------------------------------------------------------------------

    def poll(self, timeout_s: float) -> list[Sample]:
        """Samples decoded from what arrived within ``timeout_s`` (monotonic host time of the read).

        Frames that are not MTData (acks, WakeUp, Error) are counted in ``stats.ignored``; MTData of the
        wrong length, frames failing their checksum and frames whose checksum passed by chance (see
        :meth:`_samples_of`) in ``stats.corrupt``; bytes the stream parser dropped in ``stats.skipped_bytes``.
        A sample that follows lost ones is returned one frame late, when its successor confirms it. ``Sample.missed`` is the number of counter values skipped since the
        previous sample (:func:`limbkit.devices.xsens.missed_samples`, modulo 65536).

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
                # the sample held back for its successor has none: it is genuine as far as anyone can tell
                self._disconnect = error
                held, self._held = self._held, None
                self._accept(held)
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

        An 8-bit checksum passes one corrupted frame in 256 whose errors happen to cancel, and a sample counter
        corrupted that way would claim thousands of lost samples. So a sample whose counter skips is held back
        until the next one: it is genuine if the next counter follows it at least as closely as it follows
        the last accepted one, and otherwise it is counted corrupt and dropped. A quaternion that is not of
        unit norm is corrupt at once.
        """
        if frame.mid != xsens.MID.MTDATA:
            self._ignored += 1
            return []
        try:
            decoded = xsens.decode_mtdata(frame.data, self.layout)
        except DecodeError:
            self._mtdata_corrupt += 1
            return []
        if decoded.quaternion is not None and abs(math.fsum(q * q for q in decoded.quaternion) - 1.0) > \
                QUATERNION_NORM_TOLERANCE:
            self._mtdata_corrupt += 1
            return []
        sample = Sample(host_time_s=stamp, values=self._values(decoded), counter=decoded.sample_counter)
        settled = []
        if self._held is not None and sample.counter is not None:
            held, self._held = self._held, None
            if xsens.missed_samples(held.counter, sample.counter) <= \
                    xsens.missed_samples(self._previous_counter, sample.counter):
                self._accept(held)
                settled.append(held)
            else:
                self._mtdata_corrupt += 1
        if sample.counter is not None and self._previous_counter is not None and \
                xsens.missed_samples(self._previous_counter, sample.counter) > 0:
            self._held = sample
            return settled
        self._accept(sample)
        settled.append(sample)
        return settled

    def _accept(self, sample: Sample) -> None:
        if sample.counter is not None:
            if self._previous_counter is not None:
                sample.missed = xsens.missed_samples(self._previous_counter, sample.counter)
            self._previous_counter = sample.counter
            self.stats.missed += sample.missed

    def _update_stats(self) -> None:
        frames0, bad0, skipped0 = self._baseline
        self.stats.frames = self._parser.frames - frames0 - len(self._pending)
        self.stats.corrupt = self._parser.bad_checksums - bad0 + self._mtdata_corrupt
        self.stats.skipped_bytes = self._parser.bytes_skipped - skipped0
        self.stats.ignored = self._ignored

    def stop(self) -> None:
        """Send GoToConfig (a few times over at most 0.5 s, until its ack) so the MTx stops streaming.

        Best effort: transport errors are ignored. Bytes read while waiting for the ack are dropped, so poll
        for everything you want before calling it.
        """
        try:
            _probe_go_to_config(self.transport, 0.5)
        except (TransportError, OSError):
            pass


def _summarise(seen: list[str]) -> str:
    """'got nothing' or 'got 12 x MTDATA (0x32) with 54 data bytes, 1 x ...' for an error message."""
    if not seen:
        return "nothing came back"
    counts: dict[str, int] = {}
    for item in seen:
        counts[item] = counts.get(item, 0) + 1
    return "got " + ", ".join(f"{n} x {what}" for what, n in counts.items())


__all__ = ["MTxReader", "find_baudrate", "BAUDRATE_CANDIDATES", "ERROR_CODES", "describe_frame", "mid_name"]
