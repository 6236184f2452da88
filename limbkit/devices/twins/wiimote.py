"""A Wii Remote + MotionPlus twin: a :class:`~limbkit.devices.transport.Transport` that answers like the remote.

It stands where :class:`~limbkit.devices.transport.HidTransport` would (hidapi on hidraw, ``hid-wiimote`` unbound;
no kernel HID emulation exists here) and speaks the byte protocol of the PROTOCOLS design note, section 2, with
the encoders and decoders of :mod:`limbkit.devices.wiimote`:

* output reports written to it are decoded (:func:`~limbkit.devices.wiimote.decode_output`) and kept in
  :attr:`WiimoteTwin.received`: 0x11 LEDs; 0x12 reporting mode (data starts or resumes); 0x15 status request
  (a 0x20 status is queued and data stops until the next 0x12); 0x16 memory write (a 0x22 acknowledge is
  queued; the MotionPlus registers run their state machine); 0x17 memory read (0x21 replies in 16-byte chunks
  from the memory map, error nibble 7 or 8 where nothing is mapped);
* :meth:`WiimoteTwin.read` returns the queued replies first, then, while a mode is set and data is not paused,
  one data report per call (0x35, 0x37, 0x31 or 0x30) built from the sim recording's next sample.

Memory map
----------
EEPROM (space 0x00): the accelerometer calibration at 0x0016 and its copy at 0x0020 (10 bytes each,
:func:`~limbkit.devices.wiimote.encode_accel_calibration`). The sim's accelerometer model is
``counts = zero + (G x + offset) * k`` per axis (``true_parameters["acc"]``: ``gain_matrix`` G, ``offset_total``
in m/s^2, ``counts_per_mps2`` k, ``zero_counts``), so the reading at 0 g is ``zero + offset_i k`` and the
reading with +1 g along axis i is ``zero + (G_ii g + offset_i) k``; both are rounded to 10-bit counts. That is
what a factory calibration of this simulated unit would have measured (noise aside). Without those parameters
the nominal zero 512 and +1 g 512 + 102.4 counts are used. Everything else in the EEPROM is unmapped (error 8).

Registers (space 0x04): the MotionPlus's 256-byte register block sits at 0xA600xx while inactive and moves to
0xA400xx once activated (0x04, 0x05 or 0x07 written to 0xA600FE; 0x55 to 0xA400F0 moves it back). It holds the
id at 0xFA (``00 00 A6 20 00 05`` inactive, ``00 00 A4 20 04 05`` active; the built-in MotionPlus of the -TR
answers ``01 00 A4 20 00 05`` while inactive) and the 32-byte calibration block at 0x20
(:func:`~limbkit.devices.wiimote.encode_motionplus_calibration`). The block is consistent with the sim's scale,
which is the Linux ``hid-wiimote`` one: zeros 8192 counts (32768 at the block's 16-bit precision); the slow
range's scale value is 6144 counts above zero at 330 deg/s (``degrees_div_6`` 55) and the fast range's 6144
counts at 1500 deg/s (``degrees_div_6`` 250), i.e. exactly 8192/440 and 8192/2000 counts per deg/s, so
:meth:`~limbkit.devices.wiimote.MotionPlusScale.from_calibration` of the block equals
:meth:`~limbkit.devices.wiimote.MotionPlusScale.kernel`. A read of the block's address range with no MotionPlus
there answers error 7 (no device); a read outside every mapped range answers error 8 [unverified: the codes
are WiiBrew's].

Samples on the wire
-------------------
The sim's Wii Remote channels are ``acc`` x, y, z (10-bit counts, y and z with LSB 0: the report's raw x, y, z
as they are), ``gyr`` x, y, z = MotionPlus (roll, pitch, yaw) 14-bit counts, and ``flag`` x, y, z = 1 in the
fast range (the report's slow bit is its complement), per the recording's ``true_parameters["raw_axes"]``. The
6 MotionPlus bytes are the first 6 extension bytes of 0x35 (the other 10 are 0) and the 6 extension bytes of
0x37 (whose 10 IR bytes are 0xFF, no IR point). Buttons are never pressed. Before the MotionPlus is active the
extension bytes are zeros (no extension data).

Time
----
The twin's clock starts when data first starts. With ``realtime=True`` it is ``time.monotonic`` and sample i is
due at ``start + i / rate``; while data is paused (after a status report) samples keep falling due and are lost,
as on the real remote, and counted in :attr:`WiimoteTwin.skipped`. With ``realtime=False`` the clock is virtual
(``samples sent / rate``), every read returns a report at once, and a pause loses nothing.
``status_every_s`` and ``disconnect_after_s`` are measured on this clock.
"""

from __future__ import annotations

import collections
import math
import time
from dataclasses import dataclass

from limbkit.devices import wiimote
from limbkit.devices.errors import DecodeError, DeviceDisconnected
from limbkit.devices.transport import HidDeviceInfo, Transport
from limbkit.devices.twins.source import sample_at, twin_recording
from limbkit.frames import GRAVITY_MPS2

MP_ID_INACTIVE = bytes.fromhex("0000A6200005")
MP_ID_INACTIVE_BUILTIN = bytes.fromhex("0100A4200005")
MP_ID_ACTIVE = bytes.fromhex("0000A4200405")
MP_ID_PASSTHROUGH = {0x05: bytes.fromhex("0000A4200505"), 0x07: bytes.fromhex("0000A4200705")}

INACTIVE_BASE = 0xA60000
ACTIVE_BASE = 0xA40000

ERROR_NO_DEVICE = 7
ERROR_BAD_ADDRESS = 8

NOMINAL_ACC_ZERO = 512.0
NOMINAL_ACC_COUNTS_PER_G = 102.4

MP_ZERO_16 = 8192 * 4
"""MotionPlus zero rate, 8192 counts at the calibration block's 16-bit precision."""
MP_SLOW_CAL = (330, 6144)
MP_FAST_CAL = (1500, 6144)
"""(deg/s, 14-bit counts above zero) of the block's scale values: 8192/440 and 8192/2000 counts per deg/s."""

BATTERY_RAW = 0xC0


@dataclass(frozen=True)
class SentSample:
    """One data report the twin put on the wire.

    Attributes
    ----------
    index : int
        Sample index into the recording (:func:`~limbkit.devices.twins.source.sample_at`; counts on past the end).
    values : dict
        ``kind -> tuple`` of the recording's sample as sent: ``acc`` (and with an active MotionPlus ``gyr`` and
        ``flag``), the channel values a reader must return.
    data : WiimoteData
        The data report as the decoder would read it back.
    motionplus : MotionPlusSample or None
        The MotionPlus frame in it (None before activation or in modes without extension bytes).
    report : bytes
        The bytes on the wire.
    """

    index: int
    values: dict
    data: wiimote.WiimoteData
    motionplus: wiimote.MotionPlusSample | None
    report: bytes


def accel_calibration_for(recording) -> wiimote.AccelCalibration:
    """The EEPROM accelerometer calibration of the sim unit behind ``recording`` (module docstring)."""
    acc = (recording.info.get("true_parameters", {}) or {}).get("acc") or {}
    try:
        gain = acc["gain_matrix"]
        offset = acc["offset_total"]
        k = float(acc["counts_per_mps2"])
        zero = float(acc["zero_counts"])
    except (KeyError, TypeError):
        zero_g = one_g = None
    else:
        zero_g = tuple(zero + offset[i] * k for i in range(3))
        one_g = tuple(zero + (gain[i][i] * GRAVITY_MPS2 + offset[i]) * k for i in range(3))
    if zero_g is None:
        zero_g = (NOMINAL_ACC_ZERO,) * 3
        one_g = (NOMINAL_ACC_ZERO + NOMINAL_ACC_COUNTS_PER_G,) * 3

    def counts(values) -> tuple[int, int, int]:
        x, y, z = (min(max(int(round(v)), 0), 0x3FF) for v in values)
        return x, y, z

    return wiimote.AccelCalibration(zero=counts(zero_g), one=counts(one_g), motor=True, speaker_volume=0x40)


def motionplus_calibration_for(seed: int = 0) -> wiimote.MotionPlusCalibration:
    """The MotionPlus calibration block of the twin (the sim's nominal scale; module docstring)."""

    def half(deg_s: int, counts: int) -> wiimote.MotionPlusCalibrationRange:
        scale = MP_ZERO_16 + 4 * counts
        return wiimote.MotionPlusCalibrationRange(MP_ZERO_16, MP_ZERO_16, MP_ZERO_16, scale, scale, scale, deg_s // 6)

    return wiimote.MotionPlusCalibration(
        fast=half(*MP_FAST_CAL), slow=half(*MP_SLOW_CAL), uid_1=(0x5A + seed) & 0xFF, uid_2=(0xA5 + seed) & 0xFF
    )


class WiimoteTwin(Transport):
    """A simulated Wii Remote (+ MotionPlus) behind the HID transport interface.

    Parameters
    ----------
    recording : Recording or None
        The sim recording to play (``acc``, ``gyr``, ``flag`` channels of one Wii Remote); None plays
        :func:`~limbkit.devices.twins.source.twin_recording` ``("wiimote", seed=seed)``.
    seed : int
        Seed of the default recording; also varies the calibration block's uid bytes.
    realtime : bool
        True paces data reports by ``time.monotonic`` at the recording's rate (100 Hz); False returns one at
        every read (fast tests).
    status_every_s : float or None
        Send an unsolicited 0x20 status (which stops data until 0x12 comes again) every so many seconds of
        streaming.
    disconnect_after_s : float or None
        After so many seconds of streaming, every read and write raises :class:`DeviceDisconnected`.
    tr : bool
        Be an RVL-CNT-01-TR (product id 0x0330, MotionPlus built in) rather than an RVL-CNT-01 with a plugged-in
        MotionPlus.

    Attributes
    ----------
    sent : list of SentSample
        Every data report put on the wire, in order.
    received : list
        Every output report written to the twin, decoded (``wiimote.SetLeds`` ...), in order.
    rejected : list of bytes
        Output reports the twin could not decode or does not support (a correct host sends none).
    statuses : int
        Status reports sent (solicited and not).
    skipped : int
        Samples that fell due while data was paused (realtime only): lost, as on the real remote.
    eeprom, registers : dict
        The memory map, ``address -> byte`` (tests may alter it to make a read fail or a checksum wrong).
    """

    packet = True

    def __init__(
        self,
        recording=None,
        *,
        seed: int = 0,
        realtime: bool = True,
        status_every_s: float | None = None,
        disconnect_after_s: float | None = None,
        tr: bool = False,
    ) -> None:
        self.recording = recording if recording is not None else twin_recording("wiimote", seed=seed)
        self.rate_hz = float(self.recording.fs_hz)
        self.realtime = realtime
        self.status_every_s = status_every_s
        self.disconnect_after_s = disconnect_after_s
        self.tr = tr
        product_id = wiimote.PRODUCT_ID_TR if tr else wiimote.PRODUCT_ID
        self.info = HidDeviceInfo(
            path=b"twin:wiimote",
            vendor_id=wiimote.VENDOR_ID,
            product_id=product_id,
            serial_number=f"twin-wiimote-{seed}",
            product="Nintendo RVL-CNT-01" + ("-TR" if tr else "") + " (limbkit twin)",
            interface_number=-1,
        )
        self.description = f"Wii Remote twin ({self.info.vendor_id:04x}:{product_id:04x}, simulated)"
        self.accel_calibration = accel_calibration_for(self.recording)
        self.motionplus_calibration = motionplus_calibration_for(seed)
        self.eeprom: dict[int, int] = {}
        block = wiimote.encode_accel_calibration(self.accel_calibration)
        for base in (wiimote.ACCEL_CALIBRATION_ADDRESS, wiimote.ACCEL_CALIBRATION_COPY_ADDRESS):
            self.eeprom.update({base + i: b for i, b in enumerate(block)})
        # The MotionPlus register block (offsets 0x00-0xFF); where it appears depends on activation.
        self.registers: dict[int, int] = {offset: 0 for offset in range(0x100)}
        mp_block = wiimote.encode_motionplus_calibration(self.motionplus_calibration)
        self.registers.update({0x20 + i: b for i, b in enumerate(mp_block)})
        self._set_id(MP_ID_INACTIVE_BUILTIN if tr else MP_ID_INACTIVE)
        self.mp_active = False
        self.mp_mode: int | None = None
        self.mp_initialised = False
        self.leds = 0
        self.mode: wiimote.SetReportingMode | None = None
        self.paused = False
        self.sent: list[SentSample] = []
        self.received: list = []
        self.rejected: list[bytes] = []
        self.statuses = 0
        self.skipped = 0
        self._queue: collections.deque[bytes] = collections.deque()
        self._next_index = 0
        self._start: float | None = None
        self._next_status: float | None = status_every_s
        self._disconnected = False
        self._closed = False

    # ------------------------------------------------------------------------------------------------------
    # Transport interface
    # ------------------------------------------------------------------------------------------------------

    def read(self, timeout_s: float) -> bytes:
        """The next input report (a queued reply or status first), ``b""`` when none is due within ``timeout_s``."""
        self._check_connected()
        if self._queue:
            return self._queue.popleft()
        if not self._streaming():
            if self.realtime and timeout_s > 0:
                time.sleep(timeout_s)
            return b""
        if self.realtime:
            assert self._start is not None  # set by _resume, which streaming needs
            due = self._start + self._next_index / self.rate_hz
            wait = due - time.monotonic()
            if wait > timeout_s:
                if timeout_s > 0:
                    time.sleep(timeout_s)
                self._check_connected()
                return self._queue.popleft() if self._queue else b""
            if wait > 0:
                time.sleep(wait)
        self._check_connected()
        if self._queue:  # a status fell due while waiting
            return self._queue.popleft()
        return self._data_report()

    def write(self, data: bytes) -> None:
        """Act on an output report as the remote would (a malformed one is kept in :attr:`rejected`)."""
        self._check_connected()
        data = bytes(data)
        try:
            command = wiimote.decode_output(data)
        except DecodeError:
            self.rejected.append(data)
            return
        self.received.append(command)
        if isinstance(command, wiimote.SetLeds):
            self.leds = command.leds
        elif isinstance(command, wiimote.SetReportingMode):
            if command.report_id not in wiimote.DATA_REPORT_IDS:
                self.rejected.append(data)  # a mode this twin does not produce
                return
            self._resume(command)
        elif isinstance(command, wiimote.RequestStatus):
            self._queue_status()
        elif isinstance(command, wiimote.WriteMemory):
            self._write_memory(command)
        elif isinstance(command, wiimote.ReadMemory):
            self._read_memory(command)

    def close(self) -> None:
        """Close the twin: every later read or write raises DeviceDisconnected."""
        self._closed = True

    def inject(self, report: bytes) -> None:
        """Queue an arbitrary input report (a test's way to send pass-through frames or garbage)."""
        self._queue.append(bytes(report))

    # ------------------------------------------------------------------------------------------------------
    # Behaviour
    # ------------------------------------------------------------------------------------------------------

    def _elapsed(self) -> float:
        """Seconds on the twin's clock since data first started (module docstring)."""
        if self._start is None:
            return 0.0
        if self.realtime:
            return time.monotonic() - self._start
        return self._next_index / self.rate_hz

    def _check_connected(self) -> None:
        if self._closed:
            raise DeviceDisconnected(f"{self.description}: closed")
        if (
            not self._disconnected
            and self.disconnect_after_s is not None
            and self._start is not None
            and self._elapsed() >= self.disconnect_after_s
        ):
            self._disconnected = True
        if self._disconnected:
            raise DeviceDisconnected(
                f"{self.description}: disconnected after {self.disconnect_after_s:g} s (simulated)"
            )

    def _streaming(self) -> bool:
        if self.mode is None or self.paused:
            return False
        if not self.mode.continuous and self.mode.report_id == wiimote.CORE:
            return False  # buttons only on change, and the twin never presses a button
        if self._next_status is not None and self._elapsed() >= self._next_status:
            assert self.status_every_s is not None  # _next_status starts at it
            self._next_status += self.status_every_s
            self._queue_status()
            return False
        return True

    def _resume(self, command: wiimote.SetReportingMode) -> None:
        self.mode = command
        self.paused = False
        if self._start is None:
            self._start = time.monotonic()
        elif self.realtime:
            # The remote does not buffer what fell due while it was paused.
            due_now = math.ceil((time.monotonic() - self._start) * self.rate_hz)
            if due_now > self._next_index:
                self.skipped += due_now - self._next_index
                self._next_index = due_now

    def _queue_status(self) -> None:
        status = wiimote.WiimoteStatus(
            buttons=0,
            battery_low=False,
            extension_connected=self.mp_active,
            speaker_enabled=False,
            ir_enabled=False,
            leds=self.leds,
            battery_raw=BATTERY_RAW,
        )
        self._queue.append(wiimote.encode_input(status))
        self.statuses += 1
        self.paused = True  # PROTOCOLS 2.3: no data after a status until 0x12 comes again

    def _set_id(self, identifier: bytes) -> None:
        self.registers.update({0xFA + i: b for i, b in enumerate(identifier)})

    def _mp_base(self) -> int:
        return ACTIVE_BASE if self.mp_active else INACTIVE_BASE

    def _register_offset(self, address: int) -> int | None:
        """Offset into the MotionPlus block of a register address, or None when no device answers there."""
        base = address & 0xFFFF00
        return address & 0xFF if base == self._mp_base() else None

    def _write_memory(self, command: wiimote.WriteMemory) -> None:
        error = 0
        if command.space == wiimote.SPACE_EEPROM:
            addresses = range(command.address, command.address + len(command.data))
            if all(a in self.eeprom for a in addresses):
                self.eeprom.update(zip(addresses, command.data, strict=True))
            else:
                error = ERROR_BAD_ADDRESS
        else:
            offset = self._register_offset(command.address)
            if offset is None or offset + len(command.data) > 0x100:
                error = ERROR_NO_DEVICE
            else:
                for i, value in enumerate(command.data):
                    self.registers[offset + i] = value
        self._queue.append(wiimote.encode_input(wiimote.WiimoteAck(0, wiimote.WRITE_MEMORY, error)))
        if error or command.space != wiimote.SPACE_REGISTERS:
            return
        first = command.data[0]
        if not self.mp_active:
            if command.address == 0xA600F0 and first == 0x55:
                self.mp_initialised = True
            elif command.address == 0xA600FE and first in (0x04, 0x05, 0x07):
                # Activation: the MotionPlus moves from I2C 0x53 to 0x52 (0xA6xxxx to 0xA4xxxx), and the remote
                # reports the new extension with a status report.
                self.mp_active = True
                self.mp_mode = first
                self._set_id(MP_ID_ACTIVE if first == 0x04 else MP_ID_PASSTHROUGH[first])
                self._queue_status()
        elif command.address == 0xA400F0 and first == 0x55:
            self.mp_active = False
            self.mp_mode = None
            self._set_id(MP_ID_INACTIVE_BUILTIN if self.tr else MP_ID_INACTIVE)
            self._queue_status()

    def _read_memory(self, command: wiimote.ReadMemory) -> None:
        if command.space == wiimote.SPACE_EEPROM:

            def byte(address):
                return self.eeprom.get(address)
        else:

            def byte(address):
                offset = self._register_offset(address)
                return None if offset is None else self.registers.get(offset)

        for start in range(command.address, command.address + command.size, 16):
            chunk = [byte(a) for a in range(start, min(start + 16, command.address + command.size))]
            if any(value is None for value in chunk):
                # One error reply ends the read, as on the remote.
                error = (
                    ERROR_NO_DEVICE
                    if command.space != wiimote.SPACE_EEPROM and self._register_offset(start) is None
                    else ERROR_BAD_ADDRESS
                )
                reply = wiimote.WiimoteReadReply(0, error, start & 0xFFFF, b"\0")
                self._queue.append(wiimote.encode_input(reply))
                return
            reply = wiimote.WiimoteReadReply(0, 0, start & 0xFFFF, bytes(chunk))
            self._queue.append(wiimote.encode_input(reply))

    def _data_report(self) -> bytes:
        index = self._next_index
        self._next_index += 1
        values = sample_at(self.recording, index)
        x, y, z = (int(v) for v in values["acc"])
        accel = (x, y, z)
        assert self.mode is not None  # data reports are made only while streaming, which needs a mode
        report_id = self.mode.report_id
        motionplus = None
        sent_values = {"acc": accel}
        if self.mp_active and report_id in (wiimote.CORE_ACCEL_EXT16, wiimote.CORE_ACCEL_IR10_EXT6):
            roll, pitch, yaw = (int(v) for v in values["gyr"])
            fast_roll, fast_pitch, fast_yaw = (bool(v) for v in values["flag"])
            motionplus = wiimote.MotionPlusSample(
                yaw=yaw,
                roll=roll,
                pitch=pitch,
                yaw_slow=not fast_yaw,
                roll_slow=not fast_roll,
                pitch_slow=not fast_pitch,
            )
            ext6 = wiimote.encode_motionplus(motionplus)
            sent_values["gyr"] = (roll, pitch, yaw)
            sent_values["flag"] = (int(fast_roll), int(fast_pitch), int(fast_yaw))
        else:
            ext6 = bytes(6)
        if report_id == wiimote.CORE:
            data = wiimote.WiimoteData(report_id, 0)
            sent_values = {}
        elif report_id == wiimote.CORE_ACCEL:
            data = wiimote.WiimoteData(report_id, 0, accel)
        elif report_id == wiimote.CORE_ACCEL_EXT16:
            data = wiimote.WiimoteData(report_id, 0, accel, extension=ext6 + bytes(10))
        else:
            data = wiimote.WiimoteData(report_id, 0, accel, ir=b"\xff" * 10, extension=ext6)
        report = wiimote.encode_input(data)
        self.sent.append(SentSample(index, sent_values, data, motionplus, report))
        return report


__all__ = ["WiimoteTwin", "SentSample", "accel_calibration_for", "motionplus_calibration_for"]
