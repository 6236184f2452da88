"""Live readers for the Xsens MTx over a serial port (Xbus protocol, legacy MTData 0x32).

Two readers share one implementation of the Xbus dialogue and of the MTData stream handling:

* :class:`MTxReader` -- one MTx connected directly (BID 0xFF; no Xbus Master).
* :class:`XbusMasterReader` -- an Xbus Master with several MTx daisy-chained behind it, on one serial line
  (the MTx-era way to run four units at once, as in the paper's static test).

The byte layouts are those of :mod:`limbkit.devices.xsens` (PROTOCOLS.md section 3); this module only adds
the dialogues. The MTx dialogue:

1. GoToConfig (0x30), sent again every 0.1 s until GoToConfigAck (0x31) arrives: a streaming MTx may miss a
   single request, and the MTData frames that arrive meanwhile are discarded.
2. ReqDID (0x00), ReqProductCode (0x1C), ReqFWRev (0x12): identification, kept in :attr:`MTxReader.info`.
3. SetOutputMode (0xD0), SetOutputSettings (0xD2), SetPeriod (0x04), SetOutputSkipFactor (0xD4, optional).
4. ReqConfiguration (0x0C): the data length the device will send must equal the one the output mode and
   settings give (:func:`limbkit.devices.xsens.mtdata_layout`), otherwise decoding would be wrong.
5. GoToMeasurement (0x10) and its ack; MTData follows.

The Xbus Master dialogue (:meth:`XbusMasterReader.configure`): GoToConfig to the master (BID 0xFF, repeated
until acknowledged); ReqDID of the master (it must have the Xbus Master type nibble, 0x001xxxxx);
ReqConfiguration, whose per-device blocks (PROTOCOLS.md 3.2) give the number of MTs and their device ids, the
MT in block ``i`` (0-based) having bus id ``i + 1``; SetOutputMode and SetOutputSettings for each MT;
SetPeriod (and SetOutputSkipFactor) on the master; ReqConfiguration again, checking each MT's data length;
GoToMeasurement. The per-MT Set messages are addressed with BID = the MT's bus id (1..N), and their acks are
accepted from that bus id or from the master (0xFF) [unverified: PROTOCOLS.md does not say whether a real
master expects per-MT addressing or broadcasts a BID 0xFF setting to every MT, nor which BID the ack carries].
Each MT's data length in the Configuration is expected to be its block length without a sample counter
(:func:`~limbkit.devices.xsens.mtdata_layout` with ``sample_counter=False``), since the master's MTData holds a
single counter of its own [unverified on hardware]. SetPeriod and SetOutputSkipFactor go to the master, which
paces the bus [unverified].

Every step waits about a second for its reply and retries a few times; when it fails, the
:class:`~limbkit.devices.errors.DeviceProtocolError` names the step and what came back instead (an Error
0x42 message is decoded with its meaning). A WakeUp (0x3E, the device was just powered or reset) is answered
with WakeUpAck (0x3F) during the dialogue so that the device stays in configuration mode.

Baud rate: when the reader is given no baud rate and its transport is a
:class:`~limbkit.devices.transport.SerialTransport` (possibly inside a
:class:`~limbkit.devices.transport.TappedTransport`), it tries the rates of :data:`BAUDRATE_CANDIDATES` in
turn with GoToConfig, like :func:`find_baudrate` does for a port name.

Units and frames of the samples: acceleration m/s^2 and rate of turn rad/s in the sensor frame S (fixed to the
housing), magnetic field normalised to the Earth field (|B| = 1, arbitrary units) in S, orientation as the
scalar-first quaternion R_GS rotating S to the MTx global frame (x magnetic north, y west, z up: NWU).
"""

from __future__ import annotations

import dataclasses
import math
import struct
import time
from collections import deque
from collections.abc import Collection, Iterable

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

QUATERNION_NORM_TOLERANCE = 1e-5
"""Largest accepted deviation of a quaternion's squared norm from one.

The MTx sends its orientation normalised; rounding each float32 component (relative error 2^-24) moves the
squared norm by at most about 2.4e-7, the twin's by at most 3e-7, 12.20 fixed point (step 2^-20) by at most 2e-6,
and the real MT Manager exports of the shared data (components printed with 6 decimals) stay within 1.5e-6.
1e-5 keeps a factor of five over the coarsest of these while a corrupted byte of any component's upper three
bytes moves the norm by far more (a change of 2^-15 relative in a component of 0.5 already gives 1.5e-5)."""

ACC_LIMIT_MPS2 = 225.0
"""Largest plausible calibrated acceleration component, m/s^2: the MTx's widest accelerometer option is
+-180 m/s^2 (SENSORS.md 4c; the default +-50), plus 25 % for the per-unit gain and misalignment of the factory
calibration, which can put a saturated ADC beyond the nominal full scale. The range option is not something the
Xbus dialogue reports, so the widest one is assumed."""
GYR_LIMIT_RAD_S = 26.2
"""Largest plausible calibrated rate of turn component, rad/s: +-1200 deg/s (20.9 rad/s, the MTx's widest and
default gyroscope range, SENSORS.md 4b) plus 25 % calibration margin."""
MAG_LIMIT = 4.5
"""Largest plausible normalised magnetic field component (|B| = 1 at calibration): the +-750 mGauss full scale
(SENSORS.md 4d) over the weakest geomagnetic field on Earth (about 220 mGauss) is 3.4, plus 25 % margin."""
TEMPERATURE_LIMITS_C = (-55.0, 125.0)
"""Plausible internal temperature, deg C: the usual limits of an on-board silicon temperature sensor."""
ORIENTATION_STEP_RAD = math.sqrt(3.0) * math.radians(1200.0)
"""Largest rotation rate the orientation output can follow, rad/s: every gyroscope axis at its +-1200 deg/s full
scale at once. Between two samples ``dt`` apart the on-board orientation turns by at most this times ``dt``."""
ORIENTATION_CORRECTION_RAD = math.radians(5.0)
"""Largest correction the on-board filter may add in one sample on top of the integrated rate, rad: the MTx's
dynamic accuracy is 2 deg RMS (SENSORS.md 4a), so a step of more than 5 deg beyond what the rate allows is not
a filter update."""
# how often GoToConfig is repeated while waiting for its ack
_GO_TO_CONFIG_RESEND_S = 0.1
# the longest single transport read inside the dialogue (keeps deadlines accurate)
_DIALOGUE_READ_S = 0.05

# Units and frames of the simulated MTx dataset (limbkit.sim.sensors._simulate_mtx); one description text for both
_ACC = ChannelSpec("acc", 3, "m/s^2", "n/a", "local", xsens.CHANNEL_DESCRIPTIONS["acc"], False)
_GYR = ChannelSpec("gyr", 3, "rad/s", "n/a", "local", xsens.CHANNEL_DESCRIPTIONS["gyr"], False)
_MAG = ChannelSpec("mag", 3, "n/a", "a.u.", "local", xsens.CHANNEL_DESCRIPTIONS["mag"], False)
_ORI = ChannelSpec("ori", 4, "n/a", "n/a", "global", xsens.CHANNEL_DESCRIPTIONS["ori"], False)
_TEMP = ChannelSpec("temp", 1, "oC", "n/a", "n/a", "internal temperature of the MTx", False)
_RAW_ACC = ChannelSpec("acc", 3, "n/a", "count", "local", "raw accelerometer ADC output, unsigned 16-bit", True)
_RAW_GYR = ChannelSpec("gyr", 3, "n/a", "count", "local", "raw gyroscope ADC output, unsigned 16-bit", True)
_RAW_MAG = ChannelSpec("mag", 3, "n/a", "count", "local", "raw magnetometer ADC output, unsigned 16-bit", True)
_RAW_TEMP = ChannelSpec("temp", 1, "n/a", "count", "n/a", "raw temperature sensor ADC output, unsigned 16-bit",
                        True)
_COUNTER = ChannelSpec("counter", 1, "n/a", "count", "n/a",
                       "MTx sample counter as sent (one count per sample, wraps at 65536)", True)
_MASTER_COUNTER = ChannelSpec("counter", 1, "n/a", "count", "n/a",
                              "Xbus Master sample counter as sent (one count per sample of all its MTx, wraps at "
                              "65536)", True)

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


def _probe_transport(transport: Transport, candidates: Iterable[int], timeout_s: float,
                     device: str = "MTx") -> int:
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
        f"{', '.join(str(b) for b in tried)} Bd. Is the {device} powered and connected to this port?")


def find_baudrate(port: str, candidates: Iterable[int] = BAUDRATE_CANDIDATES, *, timeout_s: float = 0.3) -> int:
    """The baud rate at which the MTx (or Xbus Master) on ``port`` answers GoToConfig.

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


# ----------------------------------------------------------------------------------------------------------
# output mode, channels and values: shared by both readers (one MT's part of a sample)
# ----------------------------------------------------------------------------------------------------------

def _checked_layout(output_mode: int, output_settings: int, who: str) -> xsens.MTDataLayout:
    """The MTData layout of an output mode and settings a recording can hold; ValueError naming ``who``."""
    try:
        layout = xsens.mtdata_layout(output_mode, output_settings)
    except DecodeError as error:
        raise ValueError(f"{who}: {error}") from None
    if output_mode & xsens.MODE_RAW:
        if output_mode != xsens.MODE_RAW:
            raise ValueError(f"{who}: output mode 0x{output_mode:04X}: raw mode is supported alone "
                             "(0x4000); raw GPS is an MTi-G output")
        return layout
    if output_mode & ~_SUPPORTED_MODE_BITS:
        raise ValueError(
            f"{who}: output mode 0x{output_mode:04X} has bits 0x{output_mode & ~_SUPPORTED_MODE_BITS:04X} "
            "(auxiliary, position, velocity, status) that an MTx recording does not carry; use temperature "
            "0x0001, calibrated 0x0002, orientation 0x0004 or raw 0x4000")
    if (output_mode & xsens.MODE_ORIENTATION
            and output_settings & xsens.SETTINGS_ORIENTATION_MASK != xsens.SETTINGS_QUATERNION):
        raise ValueError(f"{who}: output settings 0x{output_settings:08X} ask for Euler angles or a "
                         "matrix; the 'ori' channel is a quaternion, so use quaternion output (bits 3:2 = 00)")
    if output_settings & xsens.SETTINGS_NED:
        raise ValueError(f"{who}: output settings 0x{output_settings:08X} ask for NED output; the "
                         "recording's global frame is NWU (MTx default), so clear bit 31")
    if not any(name in ("acc_mps2", "gyr_rad_s", "mag", "quaternion", "temperature_c")
               for name, _, _ in layout.fields):
        raise ValueError(f"{who}: output mode 0x{output_mode:04X} / settings 0x{output_settings:08X} "
                         "give no sensor data")
    return layout


def _sensor_channels(layout: xsens.MTDataLayout) -> list[ChannelSpec]:
    """One MT's sensor channels in file order (acc, gyr, mag, ori, temp: those the layout holds; no counter)."""
    if layout.output_mode & xsens.MODE_RAW:
        return [_RAW_ACC, _RAW_GYR, _RAW_MAG, _RAW_TEMP]
    present = {name for name, _, _ in layout.fields}
    return [spec for name, spec in (("acc_mps2", _ACC), ("gyr_rad_s", _GYR), ("mag", _MAG),
                                    ("quaternion", _ORI), ("temperature_c", _TEMP)) if name in present]


def _sensor_values(sample: xsens.MTDataSample, raw: bool, prefix: str = "") -> dict:
    """One MT's values as ``prefix + kind -> tuple`` (the keys of :func:`_sensor_channels`; no counter)."""
    if raw:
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
    return {prefix + kind: value for kind, value in values.items()} if prefix else values


def _unit_quaternion(quaternion) -> bool:
    return quaternion is None or abs(math.fsum(q * q for q in quaternion) - 1.0) <= QUATERNION_NORM_TOLERANCE


def _within(values, limit: float) -> bool:
    """Every value finite and within +-limit (NaN fails the comparison)."""
    return values is None or all(-limit <= v <= limit for v in values)


def plausible_mtdata(sample: xsens.MTDataSample) -> bool:
    """Whether one MT's decoded MTData could have come from an MTx: every calibrated channel finite and within
    the sensor's full scale with a margin (:data:`ACC_LIMIT_MPS2`, :data:`GYR_LIMIT_RAD_S`, :data:`MAG_LIMIT`,
    :data:`TEMPERATURE_LIMITS_C`), the quaternion of unit norm (:data:`QUATERNION_NORM_TOLERANCE`), Euler
    angles within +-180 deg (pitch +-90) and a rotation matrix's entries within +-1.

    Raw ADC counts (output mode 0x4000) are unsigned 16-bit words: every value is one the ADC can give, so raw
    mode has no range to check (corruption is then caught only by the checksum and the counter).
    """
    if not (_within(sample.acc_mps2, ACC_LIMIT_MPS2) and _within(sample.gyr_rad_s, GYR_LIMIT_RAD_S)
            and _within(sample.mag, MAG_LIMIT)):
        return False
    if sample.temperature_c is not None:
        low, high = TEMPERATURE_LIMITS_C
        if not low <= sample.temperature_c <= high:
            return False
    if sample.quaternion is not None and not (_within(sample.quaternion, 1.0 + QUATERNION_NORM_TOLERANCE)
                                              and _unit_quaternion(sample.quaternion)):
        return False
    if sample.euler_deg is not None:
        roll, pitch, yaw = sample.euler_deg
        if not (-180.0 <= roll <= 180.0 and -90.0 <= pitch <= 90.0 and -180.0 <= yaw <= 180.0):
            return False
    if sample.matrix is not None and not _within(sample.matrix, 1.0 + QUATERNION_NORM_TOLERANCE):
        return False
    return True


def _rotation_angle(q1, q2) -> float:
    """Angle in rad of the rotation between two unit quaternions (either sign)."""
    dot = abs(sum(a * b for a, b in zip(q1, q2)))
    return 2.0 * math.acos(min(dot, 1.0))


def orientation_step_allowed(steps: int, period_s: float) -> float:
    """Largest plausible rotation of the on-board orientation over ``steps`` sample periods, rad (see
    :data:`ORIENTATION_STEP_RAD` and :data:`ORIENTATION_CORRECTION_RAD`); pi (anything) when it exceeds that."""
    return min(math.pi, steps * (ORIENTATION_STEP_RAD * period_s + ORIENTATION_CORRECTION_RAD))


# ----------------------------------------------------------------------------------------------------------
# the shared reader: dialogue steps and the MTData stream
# ----------------------------------------------------------------------------------------------------------

class _XbusReader(Reader):
    """What :class:`MTxReader` and :class:`XbusMasterReader` share: the request / reply steps of the Xbus
    dialogue, baud-rate set-up, and the MTData stream (statistics, counter gaps, corrupt-frame rejection).

    Subclasses set :attr:`_label` (how error messages name the device) and implement :meth:`_decode_data`.
    """

    _label = "Xbus"

    def __init__(self, transport: Transport, *, baudrate: int | None, step_timeout_s: float, retries: int,
                 bids: Iterable[int]) -> None:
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
        serial = _serial_inside(self.transport)
        if self.baudrate is None and serial is not None:
            self.baudrate = _probe_transport(self.transport, BAUDRATE_CANDIDATES, min(self.step_timeout_s, 0.3),
                                             self._label)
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
            data = self.transport.read(min(_DIALOGUE_READ_S, remaining))
            stamp = _reader.now()
            for frame in self._parser.feed(data):
                self._pending.append((frame, stamp))
        return self._pending.popleft()[0]

    def _wait_for(self, step: str, reply_mid: int, deadline: float, seen: list[str],
                  resend: bytes | None = None, bids: Collection[int] | None = None) -> xsens.XbusFrame | None:
        """Frames until one with ``reply_mid`` (returned) or an Error (raised); None at the deadline.

        MTData and stray replies of earlier requests are dropped (kept in ``seen`` for the error message);
        a WakeUp is answered with WakeUpAck. ``resend`` is written again every 0.1 s (GoToConfig). With
        ``bids``, a reply counts only when it comes from one of these bus ids.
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
            if frame.mid == reply_mid and (bids is None or frame.bid in bids):
                return frame
            if frame.mid == xsens.MID.WAKE_UP:
                # the device was reset or powered up: the ack keeps it in configuration mode
                self.transport.write(xsens.wake_up_ack())
                seen.append("WakeUp (answered with WakeUpAck)")
                continue
            if frame.mid == xsens.MID.ERROR:
                source = "" if frame.bid == xsens.BID_MASTER else f" (from bus id {frame.bid})"
                raise DeviceProtocolError(f"{self._label} {step}: {self.transport.description}: the device "
                                          f"answered {describe_frame(frame)}{source}")
            seen.append(describe_frame(frame) if frame.mid != reply_mid
                        else f"{describe_frame(frame)} from bus id {frame.bid}")

    def _step(self, step: str, message: bytes, reply_mid: int, *, resend: bool = False,
              bids: Collection[int] | None = None) -> xsens.XbusFrame:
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
            f"{self.retries} x {self.step_timeout_s:g} s; " + _summarise(seen))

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
        self._baseline = (self._parser.frames - len(self._pending), self._parser.bad_checksums,
                          self._parser.bytes_skipped)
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
        skips = sample.counter is not None and self._previous_counter is not None and \
            xsens.missed_samples(self._previous_counter, sample.counter) > 0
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
        return any(q0 is not None and q1 is not None and _rotation_angle(q0, q1) > allowed
                   for q0, q1 in zip(before, after))

    def _confirms(self, held: Sample, held_quaternions: list, sample: Sample, quaternions: list,
                  jumped: bool) -> bool:
        """Whether ``sample``, the successor of the held sample, vouches for it: the held counter lies between
        the last accepted one and the successor's, and, when the held sample was held for a jump of its
        orientation, the successor's orientation is continuous with it (a real jump, such as an orientation
        reset, persists; a corrupted value does not)."""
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
        try:
            _probe_go_to_config(self.transport, 0.5)
        except (TransportError, OSError):
            pass


# ----------------------------------------------------------------------------------------------------------
# one MTx connected directly
# ----------------------------------------------------------------------------------------------------------

class MTxReader(_XbusReader):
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
    _label = "MTx"

    def __init__(self, transport: Transport, *, output_mode: int = 0x0006, output_settings: int = 0x00000001,
                 rate_hz: float = 100.0, baudrate: int | None = None, skip_factor: int | None = 0,
                 step_timeout_s: float = 1.0, retries: int = 3) -> None:
        super().__init__(transport, baudrate=baudrate, step_timeout_s=step_timeout_s, retries=retries,
                         bids=(xsens.BID_MASTER,))
        self.layout = self._check_layout(output_mode, output_settings)
        self.output_mode = output_mode
        self.output_settings = output_settings
        self.period = xsens.period_for_rate(rate_hz)
        if skip_factor is not None and not 0 <= skip_factor <= 0xFFFF:
            raise ValueError(f"skip factor must be in 0..65535, got {skip_factor}")
        self.skip_factor = skip_factor
        # Until configure() has run, poll() decodes with the settings asked for (a replay without dialogue).
        self.rate_hz = xsens.rate_for_period(self.period) / ((skip_factor or 0) + 1)

    # ------------------------------------------------------------------------------------------------------
    # layout and channels
    # ------------------------------------------------------------------------------------------------------

    @staticmethod
    def _check_layout(output_mode: int, output_settings: int) -> xsens.MTDataLayout:
        return _checked_layout(output_mode, output_settings, "MTxReader")

    def channels(self) -> list[ChannelSpec]:
        """Channels in file order: acc, gyr, mag, ori (those the output mode holds), temp, then counter."""
        specs = _sensor_channels(self.layout)
        if self.layout.sample_counter:
            specs.append(_COUNTER)
        return specs

    def _values(self, sample: xsens.MTDataSample) -> dict:
        values = _sensor_values(sample, bool(self.output_mode & xsens.MODE_RAW))
        if self.layout.sample_counter:
            values["counter"] = (sample.sample_counter,)
        return values

    def _decode_data(self, data: bytes) -> tuple[dict, int | None, list]:
        decoded = xsens.decode_mtdata(data, self.layout)
        if not plausible_mtdata(decoded):
            raise DecodeError("MTx MTData: a value outside what the sensors can measure")
        return self._values(decoded), decoded.sample_counter, [decoded.quaternion]

    # ------------------------------------------------------------------------------------------------------
    # dialogue
    # ------------------------------------------------------------------------------------------------------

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
        serial = self._set_up_line()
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
        configuration = self._decode("ReqConfiguration", xsens.decode_configuration, reply.data)
        self._check_configuration(configuration)
        self._step("GoToMeasurement", xsens.go_to_measurement(), xsens.MID.GO_TO_MEASUREMENT_ACK)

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
            "baudrate": self._line_rate(serial),
            "configuration": reply.data.hex(),
        }
        self._begin_measurement()

    def _check_configuration(self, configuration: xsens.Configuration) -> None:
        where = f"MTx ReqConfiguration: {self.transport.description}"
        if not configuration.devices:
            raise DeviceProtocolError(f"{where}: the Configuration lists no MT")
        mt = configuration.devices[0]
        if len(configuration.devices) > 1:
            raise DeviceProtocolError(f"{where}: {len(configuration.devices)} MTs behind an Xbus Master; "
                                      "MTxReader reads one MTx connected directly")
        _check_device_block(where, "the device", mt, self.layout.length, self.output_mode, self.output_settings)
        if configuration.sample_period != self.period:
            raise DeviceProtocolError(f"{where}: the device reports period {configuration.sample_period} after "
                                      f"being set to {self.period}")


def _check_device_block(where: str, who: str, mt, expected_length: int, output_mode: int, output_settings: int,
                        note: str = "") -> None:
    """One device block of a Configuration (0x0D) reply against what the reader set."""
    if mt.data_length != expected_length:
        raise DeviceProtocolError(
            f"{where}: {who} will send {mt.data_length} MTData bytes per sample, but output mode "
            f"0x{output_mode:04X} / settings 0x{output_settings:08X} give {expected_length}{note}; its firmware "
            "lays the data out differently, so it cannot be decoded")
    if mt.output_mode != output_mode or mt.output_settings != output_settings:
        raise DeviceProtocolError(
            f"{where}: {who} reports output mode 0x{mt.output_mode:04X} / settings 0x{mt.output_settings:08X} "
            f"after being set to 0x{output_mode:04X} / 0x{output_settings:08X}")


# ----------------------------------------------------------------------------------------------------------
# an Xbus Master with several MTx
# ----------------------------------------------------------------------------------------------------------

MT_ADDRESSING = "per-MT, BID = bus id 1..N [unverified]"
"""How :class:`XbusMasterReader` addresses SetOutputMode / SetOutputSettings (kept in its ``info``)."""


class XbusMasterReader(_XbusReader):
    """An Xsens Xbus Master with N MTx daisy-chained behind it, on one serial port.

    The master sends one MTData (BID 0xFF) per sample period: a u16 sample counter, then each MT's block in
    bus-id order, without per-MT counters (PROTOCOLS.md 3.4). Every MT is set to the same output mode and
    settings. A :class:`~limbkit.devices.reader.Sample` carries each MT's channels keyed
    ``"mtx<i>_<kind>"`` (``i`` = bus id 1..N, the tracked point of the recording) and the master's counter
    under ``"counter"``.

    Parameters
    ----------
    transport : Transport
        Usually a :class:`~limbkit.devices.transport.SerialTransport` (8N1) on the master's port.
    output_mode, output_settings : int
        Set on every MT; the same choices as :class:`MTxReader` (default 0x0006 calibrated + orientation,
        0x00000001 quaternion, float32). The master's sample counter is part of every master MTData whatever
        the counter bit (PROTOCOLS.md 3.4), so the ``counter`` channel is always there; the bit is sent to
        the MTs as given.
    rate_hz : float
        Sample rate of the bus; 115200 Hz divided by an integer (100 Hz gives period 1152).
    baudrate : int or None
        Serial rate in Bd. None: detect it (serial transports only) by trying :data:`BAUDRATE_CANDIDATES`.
    skip_factor : int or None
        SetOutputSkipFactor value sent to the master (0: every sample); None sends nothing.
    mts : int or None
        How many MTs must be behind the master (configure() refuses another count); None accepts any.
        Giving it also lets :meth:`poll` decode a replayed capture without running the dialogue.
    step_timeout_s : float
        Seconds to wait for the reply of each attempt of a dialogue step.
    retries : int
        Attempts per step before :class:`~limbkit.devices.errors.DeviceProtocolError`.

    Raises
    ------
    ValueError
        An output mode or settings this reader cannot record, a rate the period cannot express, or ``mts``
        outside 1..254.
    """

    device = "xbus"
    counter_modulus = xsens.COUNTER_MODULUS
    manufacturer = "Xsens"
    model_name = "Xbus Master"
    _label = "Xbus Master"

    def __init__(self, transport: Transport, *, output_mode: int = 0x0006, output_settings: int = 0x00000001,
                 rate_hz: float = 100.0, baudrate: int | None = None, skip_factor: int | None = 0,
                 mts: int | None = None, step_timeout_s: float = 1.0, retries: int = 3) -> None:
        # during the dialogue the MTs answer through the master under their own bus ids (1..254); with the number
        # of MTs given, poll() may read a measurement stream without the dialogue, where only the master speaks
        # (configure() widens the bus ids again for its dialogue)
        super().__init__(transport, baudrate=baudrate, step_timeout_s=step_timeout_s, retries=retries,
                         bids=range(1, 256) if mts is None else (xsens.BID_MASTER,))
        _checked_layout(output_mode, output_settings, "XbusMasterReader")
        # one MT's block inside the master's MTData: the layout without a counter of its own
        self.mt_layout = xsens.mtdata_layout(output_mode, output_settings, sample_counter=False)
        self.output_mode = output_mode
        self.output_settings = output_settings
        self.period = xsens.period_for_rate(rate_hz)
        if skip_factor is not None and not 0 <= skip_factor <= 0xFFFF:
            raise ValueError(f"skip factor must be in 0..65535, got {skip_factor}")
        if mts is not None and not 1 <= mts <= 254:
            raise ValueError(f"mts must be in 1..254 (bus ids 1..N), got {mts}")
        self.skip_factor = skip_factor
        self.mts = mts
        self.rate_hz = xsens.rate_for_period(self.period) / ((skip_factor or 0) + 1)
        self._layouts: list[xsens.MTDataLayout] = [self.mt_layout] * (mts or 0)
        self._raw = bool(output_mode & xsens.MODE_RAW)
        if mts is not None:
            self.model_name = f"Xbus Master with {mts} MTx"

    # ------------------------------------------------------------------------------------------------------
    # channels and values
    # ------------------------------------------------------------------------------------------------------

    def channels(self) -> list[ChannelSpec]:
        """For each MT ``i`` in bus order its channels (acc, gyr, mag, ori, temp as the output mode holds)
        with tracked point ``mtx<i>``, then one ``counter`` channel (tracked point None: the master's)."""
        if not self._layouts:
            raise RuntimeError("XbusMasterReader.channels(): the number of MTs is known after configure() "
                               "(or give mts=N)")
        specs = [dataclasses.replace(spec, tracked_point=f"mtx{bus_id}")
                 for bus_id in range(1, len(self._layouts) + 1) for spec in _sensor_channels(self.mt_layout)]
        specs.append(_MASTER_COUNTER)
        return specs

    def _decode_data(self, data: bytes) -> tuple[dict, int | None, list]:
        if not self._layouts:
            raise DecodeError("Xbus Master MTData: the number of MTs is not known (configure() not run)")
        message = xsens.decode_master_mtdata(data, self._layouts)
        for bus_id, sample in enumerate(message.samples, start=1):
            if not plausible_mtdata(sample):
                raise DecodeError(f"Xbus Master MTData: MT {bus_id} has a value outside what the sensors can "
                                  "measure")
        values: dict = {}
        for bus_id, sample in enumerate(message.samples, start=1):
            values.update(_sensor_values(sample, self._raw, f"mtx{bus_id}_"))
        values["counter"] = (message.sample_counter,)
        return values, message.sample_counter, [sample.quaternion for sample in message.samples]

    # ------------------------------------------------------------------------------------------------------
    # dialogue
    # ------------------------------------------------------------------------------------------------------

    def configure(self) -> None:
        """Run the Xbus Master dialogue (module docstring) and start measurement.

        Afterwards :attr:`rate_hz` is the sample rate, :attr:`model_name` is ``"Xbus Master with N MTx"`` and
        :attr:`info` holds ``master_device_id`` (8 hex digits; also as ``device_id``), ``device_type``
        ("xbus-master"), ``mts`` (N),
        ``mt_device_ids`` (8 hex digits each, bus order), ``bus_ids`` (1..N), ``period`` (1/115200 s),
        ``skip_factor``, ``output_mode`` and ``output_settings`` (hex strings, the same for every MT),
        ``data_lengths`` (each MT's block in bytes, as the Configuration reports it), ``mtdata_length``
        (bytes of one master MTData: 2 + the blocks), ``mt_addressing`` (:data:`MT_ADDRESSING`), ``baudrate``
        (Bd, None when the transport has none) and ``configuration`` (the last 0x0D reply, hex).

        Raises
        ------
        DeviceProtocolError
            A step got no reply, an Error message, or a reply that contradicts the request; the message names
            the step (for per-MT steps, the MT's bus id) and what came back. The device answering ReqDID is
            a plain MT: the message says to read it with ``--device mtx:PORT``.
        DeviceDisconnected
            The transport went away.
        """
        self._parser.bids = frozenset(range(1, 256))  # a second configure() after measurement
        serial = self._set_up_line()
        where = self.transport.description
        self._step("GoToConfig", xsens.go_to_config(), xsens.MID.GO_TO_CONFIG_ACK, resend=True,
                   bids=(xsens.BID_MASTER,))
        master_id = self._decode("ReqDID", xsens.decode_device_id,
                                 self._step("ReqDID", xsens.req_device_id(), xsens.MID.DEVICE_ID,
                                            bids=(xsens.BID_MASTER,)))
        kind = xsens.device_type(master_id)
        if kind == "mt":
            raise DeviceProtocolError(
                f"Xbus Master ReqDID: {where}: device id {master_id:08X} is an MT (MTi / MTx) connected directly, "
                "not an Xbus Master; read it with --device mtx:PORT (MTxReader)")
        if kind != "xbus-master":
            raise DeviceProtocolError(
                f"Xbus Master ReqDID: {where}: device id {master_id:08X} has type nibble "
                f"0x{master_id >> 20 & 0xF:X}, not the Xbus Master's 0x1 (0x001xxxxx)")
        first = self._configuration("ReqConfiguration")
        n = len(first.devices)
        if n == 0:
            raise DeviceProtocolError(f"Xbus Master ReqConfiguration: {where}: the master lists no MT; are the "
                                      "MTx plugged into it and is it powered?")
        if self.mts is not None and n != self.mts:
            raise DeviceProtocolError(f"Xbus Master ReqConfiguration: {where}: {n} MTs behind the master, "
                                      f"{self.mts} expected (mts={self.mts})")
        for bus_id in range(1, n + 1):
            # addressed to the MT's bus id; the ack may come from the MT or from the master [unverified]
            source = (bus_id, xsens.BID_MASTER)
            self._step(f"SetOutputMode (MT at bus id {bus_id})",
                       xsens.encode_frame(xsens.MID.SET_OUTPUT_MODE, struct.pack(">H", self.output_mode),
                                          bid=bus_id),
                       xsens.MID.SET_OUTPUT_MODE_ACK, bids=source)
            self._step(f"SetOutputSettings (MT at bus id {bus_id})",
                       xsens.encode_frame(xsens.MID.SET_OUTPUT_SETTINGS, struct.pack(">I", self.output_settings),
                                          bid=bus_id),
                       xsens.MID.SET_OUTPUT_SETTINGS_ACK, bids=source)
        self._step("SetPeriod", xsens.set_period(self.period), xsens.MID.SET_PERIOD_ACK, bids=(xsens.BID_MASTER,))
        if self.skip_factor is not None:
            self._step("SetOutputSkipFactor", xsens.set_output_skip_factor(self.skip_factor),
                       xsens.MID.SET_OUTPUT_SKIP_FACTOR_ACK, bids=(xsens.BID_MASTER,))
        reply_data: list[bytes] = []
        configuration = self._configuration("ReqConfiguration (check)", reply_data)
        self._check_configuration(configuration, first)
        self._step("GoToMeasurement", xsens.go_to_measurement(), xsens.MID.GO_TO_MEASUREMENT_ACK,
                   bids=(xsens.BID_MASTER,))
        # In measurement only the master speaks (BID 0xFF): a corrupted byte that makes a header of another
        # bus id must not count as a frame.
        self._parser.bids = frozenset((xsens.BID_MASTER,))

        self._layouts = [self.mt_layout] * n
        self.model_name = f"Xbus Master with {n} MTx"
        self.rate_hz = xsens.rate_for_period(self.period) / ((self.skip_factor or 0) + 1)
        self.info = {
            "master_device_id": f"{master_id:08X}",
            "device_id": f"{master_id:08X}",  # the key the recorder (and MTxReader) use for the unit's id
            "device_type": kind,
            "mts": n,
            "mt_device_ids": [f"{d.device_id:08X}" for d in configuration.devices],
            "mt_device_types": [xsens.device_type(d.device_id) for d in configuration.devices],
            "bus_ids": list(range(1, n + 1)),
            "period": self.period,
            "skip_factor": self.skip_factor,
            "output_mode": f"0x{self.output_mode:04X}",
            "output_settings": f"0x{self.output_settings:08X}",
            "data_lengths": [d.data_length for d in configuration.devices],
            "mtdata_length": 2 + n * self.mt_layout.length,
            "mt_addressing": MT_ADDRESSING,
            "baudrate": self._line_rate(serial),
            "configuration": reply_data[0].hex(),
        }
        self._begin_measurement()

    def _configuration(self, step: str, keep: list | None = None) -> xsens.Configuration:
        reply = self._step(step, xsens.req_configuration(), xsens.MID.CONFIGURATION, bids=(xsens.BID_MASTER,))
        if keep is not None:
            keep.append(reply.data)
        return self._decode(step, xsens.decode_configuration, reply.data)

    def _check_configuration(self, configuration: xsens.Configuration, first: xsens.Configuration) -> None:
        where = f"Xbus Master ReqConfiguration (check): {self.transport.description}"
        before = [d.device_id for d in first.devices]
        now = [d.device_id for d in configuration.devices]
        if now != before:
            raise DeviceProtocolError(
                f"{where}: the MTs changed during configuration: device ids {_ids(before)} before, {_ids(now)} "
                "now (an MT was plugged in or out)")
        expected = self.mt_layout.length
        for bus_id, mt in enumerate(configuration.devices, start=1):
            _check_device_block(where, f"the MT at bus id {bus_id} (device id {mt.device_id:08X})", mt, expected,
                                self.output_mode, self.output_settings,
                                " (without a counter: the master sends one for all)")
        if configuration.sample_period != self.period:
            raise DeviceProtocolError(f"{where}: the master reports period {configuration.sample_period} after "
                                      f"being set to {self.period}")
        if self.skip_factor is not None and configuration.output_skip_factor != self.skip_factor:
            raise DeviceProtocolError(f"{where}: the master reports skip factor {configuration.output_skip_factor} "
                                      f"after being set to {self.skip_factor}")


def _ids(device_ids: list[int]) -> str:
    return "[" + ", ".join(f"{d:08X}" for d in device_ids) + "]"


def _summarise(seen: list[str]) -> str:
    """'got nothing' or 'got 12 x MTDATA (0x32) with 54 data bytes, 1 x ...' for an error message."""
    if not seen:
        return "nothing came back"
    counts: dict[str, int] = {}
    for item in seen:
        counts[item] = counts.get(item, 0) + 1
    return "got " + ", ".join(f"{n} x {what}" for what, n in counts.items())


__all__ = ["MTxReader", "XbusMasterReader", "find_baudrate", "BAUDRATE_CANDIDATES", "ERROR_CODES", "MT_ADDRESSING",
           "describe_frame", "mid_name", "plausible_mtdata", "orientation_step_allowed", "QUATERNION_NORM_TOLERANCE",
           "ACC_LIMIT_MPS2", "GYR_LIMIT_RAD_S", "MAG_LIMIT", "TEMPERATURE_LIMITS_C"]
