"""Live reader for a Nintendo Wii Remote with Wii MotionPlus over HID (hidapi, ``hid-wiimote`` unbound).

:class:`WiimoteReader` runs the dialogue of the PROTOCOLS design note, sections 2.2-2.6, with the pure encoders
and decoders of :mod:`limbkit.devices.wiimote` (no byte layout is repeated here):

1. player LEDs (output report 0x11);
2. status request (0x15) and its 0x20 reply (battery, LEDs, extension flag);
3. the EEPROM accelerometer calibration: 10 bytes at 0x0016, checksum verified;
4. with ``motionplus``: the inactive MotionPlus id at 0xA600FA (or an already active one at 0xA400FA), its
   initialisation (0x55 to 0xA600F0, 0x00 to 0xA600FB), its 32-byte calibration block at 0xA60020 (CRC
   verified), its activation (0x04 to 0xA600FE), the 0x20 status that follows, and the active id at 0xA400FA;
5. the reporting mode ``12 04 35`` (continuous buttons + accelerometer + 16 extension bytes).

Every memory write waits for its 0x22 acknowledge and checks its error code; every memory read assembles its
0x21 replies (:func:`~limbkit.devices.wiimote.assemble_memory`) after checking each reply's error nibble. A step
that times out or gets a wrong answer raises :class:`~limbkit.devices.errors.DeviceProtocolError` naming it.

Samples
-------
Channels are those of the simulated Wii Remote dataset (``limbkit.sim.sensors``; ``data/raw/*wiimote*``):

* ``acc`` (x, y, z): the 10-bit accelerometer counts as the report carries them (raw x, y, z; y and z have 9
  significant bits). The sim quantises its x channel to 1 count and y, z to 2 counts, which is exactly the raw
  report's x, y, z, so the report axes go to the channels unchanged.
* ``gyr`` (x, y, z) = MotionPlus (roll, pitch, yaw) 14-bit counts: the sim's ``raw_axes`` convention
  ("MotionPlus roll about x, pitch about y, yaw about z").
* ``flag`` (x, y, z) = 1 where that gyro axis is in the fast range, i.e. the complement of the report's
  roll / pitch / yaw "slow" bits.

The remote has no sequence counter, so :attr:`Sample.counter` is None and losses cannot be counted from the
data. After any 0x20 status report the remote sends no data until the reporting mode is sent again (PROTOCOLS
2.3); :meth:`WiimoteReader.poll` re-sends it at once and counts it in ``info["mode_resends"]``.
"""

from __future__ import annotations

import contextlib
import time

from limbkit.devices import wiimote
from limbkit.devices.errors import DecodeError, DeviceDisconnected, DeviceProtocolError
from limbkit.devices.reader import ChannelSpec, Reader, Sample, now
from limbkit.devices.transport import Transport

RATE_HZ = 100.0
"""Nominal data-report rate in continuous mode: the sim's single-remote rate. PROTOCOLS 2.6 says "about 100 Hz"
(WiimoteApi comments say 95 Hz) [unverified without hardware]."""

MODEL_NAME = "Wii Remote RVL-CNT-01 with Wii MotionPlus RVL-035"
MODEL_NAME_TR = "Wii Remote Plus RVL-CNT-01-TR (Wii MotionPlus built in)"
MODEL_NAME_NO_MP = "Wii Remote RVL-CNT-01"

ACC_DESCRIPTION = wiimote.CHANNEL_DESCRIPTIONS["acc"]
GYR_DESCRIPTION = wiimote.CHANNEL_DESCRIPTIONS["gyr"]
FLAG_DESCRIPTION = wiimote.CHANNEL_DESCRIPTIONS["flag"]
"""Channel descriptions: the ones the simulated dataset uses too (one table, in :mod:`limbkit.devices.wiimote`)."""

READ_ERRORS = {7: "no device at that address or a write-only register", 8: "address does not exist"}
"""Meaning of the error nibble of a 0x21 read reply (WiiBrew) [unverified]."""

_VERIFY_RETRIES = 4
_VERIFY_RETRY_S = 0.15
"""Failed reads of the active MotionPlus id are retried this many times, this far apart, before the last try."""

_MAX_REPORTS_PER_POLL = 64
"""A poll drains at most this many reports, so a device that floods never starves the caller."""


def _mp_values(mp: wiimote.MotionPlusSample) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
    """(gyr, flag) channel values of a MotionPlus frame: gyr = (roll, pitch, yaw), flag = fast = not slow."""
    gyr = (mp.roll, mp.pitch, mp.yaw)
    flag = (int(not mp.roll_slow), int(not mp.pitch_slow), int(not mp.yaw_slow))
    return gyr, flag


def _product_id(transport) -> int | None:
    """The HID product id of the device behind ``transport`` (looking through wrappers), if it tells one."""
    seen = 0
    while transport is not None and seen < 8:
        info = getattr(transport, "info", None)
        product_id = getattr(info, "product_id", None)
        if isinstance(product_id, int):
            return product_id
        transport = getattr(transport, "inner", None)
        seen += 1
    return None


class WiimoteReader(Reader):
    """A Wii Remote (+ MotionPlus) streaming 10-bit accelerometer and 14-bit gyro counts.

    Parameters
    ----------
    transport : Transport
        A packet transport (:class:`~limbkit.devices.transport.HidTransport`, a replay, or the twin).
    report_id : int
        Data report to ask for: 0x35 (buttons, accelerometer, 16 extension bytes; default) or 0x37 (..., 10 IR
        bytes, 6 extension bytes). 0x31 (no extension) is accepted when ``motionplus`` is False.
    motionplus : bool
        Detect, initialise and activate a MotionPlus and stream its rates. False reads the accelerometer only.
    leds : int
        The LED byte of report 0x11 as PROTOCOLS 2.2 writes it: 0x10 player 1, 0x20 P2, 0x40 P3, 0x80 P4, or a
        combination.
    timeout_s : float
        How long each dialogue step waits for its reply.

    Attributes
    ----------
    rate_hz : float
        100 Hz after :meth:`configure` (nominal; see :data:`RATE_HZ`).
    info : dict
        After :meth:`configure`: ``product_id`` (when the transport knows it), ``status`` (battery, LEDs,
        extension flag), ``accel_calibration_hex`` and its decoded ``accel_calibration`` (zero-g and one-g
        10-bit counts per axis), ``motionplus_id_hex``, ``motionplus_calibration_hex`` and decoded
        ``motionplus_calibration``, ``motionplus_active_id_hex``, ``reporting_mode``; while streaming,
        ``status_reports`` and ``mode_resends`` count the status reports seen and the mode re-sends they caused.
    accel_calibration : AccelCalibration or None
    motionplus_calibration : MotionPlusCalibration or None
    """

    device = "wiimote"
    counter_modulus = None
    manufacturer = "Nintendo"
    model_name = MODEL_NAME

    def __init__(
        self,
        transport: Transport,
        *,
        report_id: int = wiimote.CORE_ACCEL_EXT16,
        motionplus: bool = True,
        leds: int = 0x10,
        timeout_s: float = 2.0,
    ) -> None:
        super().__init__(transport)
        allowed = (wiimote.CORE_ACCEL_EXT16, wiimote.CORE_ACCEL_IR10_EXT6) + (
            () if motionplus else (wiimote.CORE_ACCEL,)
        )
        if report_id not in allowed:
            raise ValueError(
                f"report_id must be one of {', '.join(f'0x{r:02X}' for r in allowed)}"
                f"{' with motionplus' if motionplus else ''}, got 0x{report_id:02X}"
            )
        if not isinstance(leds, int) or not 0 <= leds <= 0xF0 or leds & 0x0F:
            raise ValueError(f"leds is the 0x11 LED byte (0x10 P1, 0x20 P2, 0x40 P3, 0x80 P4), got {leds!r}")
        self.report_id = report_id
        self.motionplus = motionplus
        self.leds = leds
        self.timeout_s = float(timeout_s)
        self.accel_calibration: wiimote.AccelCalibration | None = None
        self.motionplus_calibration: wiimote.MotionPlusCalibration | None = None
        self.model_name = MODEL_NAME if motionplus else MODEL_NAME_NO_MP
        self._mode_report = wiimote.encode_reporting_mode(report_id, continuous=True)
        self._pending_disconnect: DeviceDisconnected | None = None
        self._configured = False

    # ------------------------------------------------------------------------------------------------------
    # Dialogue
    # ------------------------------------------------------------------------------------------------------

    def configure(self) -> None:
        """Run the whole dialogue (module docstring, steps 1-5); the remote streams when it returns.

        Raises
        ------
        DeviceProtocolError
            A step got no reply within ``timeout_s``, an error code, a bad checksum / CRC, or an unexpected id;
            the message names the step.
        DeviceDisconnected
            The transport went away.
        """
        self.info = {"status_reports": 0, "mode_resends": 0, "ignored_during_configure": 0}
        self._configured = False
        product_id = _product_id(self.transport)
        if product_id is not None:
            self.info["product_id"] = f"0x{product_id:04x}"

        step = "set LEDs"
        self._write(wiimote.encode_output(wiimote.SetLeds(self.leds >> 4)), step)

        step = "request status"
        self._write(wiimote.encode_output(wiimote.RequestStatus()), step)
        status = self._await(lambda r: isinstance(r, wiimote.WiimoteStatus), step, "a 0x20 status report")
        self.info["status"] = self._status_info(status)

        step = "read accelerometer calibration (EEPROM 0x0016)"
        raw = self._read_memory(
            wiimote.ACCEL_CALIBRATION_ADDRESS, wiimote.ACCEL_CALIBRATION_LENGTH, wiimote.SPACE_EEPROM, step
        )
        self.info["accel_calibration_hex"] = raw.hex()
        try:
            self.accel_calibration = wiimote.decode_accel_calibration(raw)
        except DecodeError as error:
            raise self._error(step, str(error)) from error
        cal = self.accel_calibration
        self.info["accel_calibration"] = {
            "zero_counts": list(cal.zero),
            "one_g_counts": list(cal.one),
            "motor": cal.motor,
            "speaker_volume": cal.speaker_volume,
        }

        built_in = product_id == wiimote.PRODUCT_ID_TR
        if self.motionplus:
            built_in = self._configure_motionplus() or built_in
            self.model_name = MODEL_NAME_TR if built_in else MODEL_NAME

        step = "set reporting mode"
        self._write(self._mode_report, step)
        self.info["reporting_mode"] = f"0x{self.report_id:02x} continuous"
        self.info["ignored_during_configure"] = self.stats.ignored
        self.rate_hz = RATE_HZ
        self._configured = True

    def _configure_motionplus(self) -> bool:
        """Detect, initialise, calibrate and activate the MotionPlus; True when it is a built-in one (-TR)."""
        step = "detect MotionPlus (read 0xA600FA)"
        inactive_id = self._read_memory(wiimote.MOTIONPLUS_ID_ADDRESS, 6, wiimote.SPACE_REGISTERS, step, errors_ok=True)
        if inactive_id is not None and wiimote.identify_extension(inactive_id) == "motionplus-inactive":
            self.info["motionplus_id_hex"] = inactive_id.hex()
            # The built-in MotionPlus of the -TR answers "xx 00 A4 20 00 05" (PROTOCOLS 2.5, step 2).
            built_in = inactive_id[2] == 0xA4
            init_f0, init_fb, activate = wiimote.motionplus_activation_reports(wiimote.MotionPlusMode.MOTIONPLUS_ONLY)
            self._write_memory(init_f0, "initialise MotionPlus (0x55 to 0xA600F0)")
            self._write_memory(init_fb, "initialise MotionPlus (0x00 to 0xA600FB)")
            self._read_motionplus_calibration(wiimote.MOTIONPLUS_CALIBRATION_ADDRESS)
            step = "activate MotionPlus (0x04 to 0xA600FE)"
            statuses = self.info["status_reports"]
            self._write_memory(activate, step)
            if self.info["status_reports"] == statuses:  # the status may come before or after the ack
                self._await(
                    lambda r: isinstance(r, wiimote.WiimoteStatus),
                    step,
                    "the 0x20 status report that follows activation",
                )
            self.info["motionplus_was_active"] = False
        else:
            # Not at 0xA600FA: it may already be active (an earlier session) and sit at 0xA400FA.
            step = "detect MotionPlus (read 0xA600FA, then 0xA400FA)"
            active_id = self._read_memory(
                wiimote.EXTENSION_ID_ADDRESS, 6, wiimote.SPACE_REGISTERS, step, errors_ok=True
            )
            if active_id is None or wiimote.identify_extension(active_id) != "motionplus":
                seen = ", ".join(
                    f"{name} {value.hex(' ')}"
                    for name, value in (("0xA600FA", inactive_id), ("0xA400FA", active_id))
                    if value is not None
                )
                raise self._error(
                    step,
                    "no Wii MotionPlus found (neither an inactive one at 0xA600FA nor an "
                    "active one at 0xA400FA"
                    + (f"; read {seen}" if seen else "; both reads failed")
                    + "). Plug the MotionPlus in, or use motionplus=False.",
                )
            self.info["motionplus_was_active"] = True
            self.info["motionplus_id_hex"] = active_id.hex()
            self._read_motionplus_calibration(wiimote.ACTIVE_MOTIONPLUS_CALIBRATION_ADDRESS)
            built_in = False
        step = "verify active MotionPlus (read 0xA400FA)"
        # wiiuse waits 500 ms after activation before talking to the MotionPlus; rather than always waiting,
        # retry a failed read a few times (a real MotionPlus may still be moving to its new address).
        for _ in range(_VERIFY_RETRIES):
            active_id = self._read_memory(
                wiimote.EXTENSION_ID_ADDRESS, 6, wiimote.SPACE_REGISTERS, step, errors_ok=True
            )
            if active_id is not None:
                break
            time.sleep(_VERIFY_RETRY_S)
        else:
            active_id = self._read_memory(wiimote.EXTENSION_ID_ADDRESS, 6, wiimote.SPACE_REGISTERS, step)
        kind = wiimote.identify_extension(active_id)
        self.info["motionplus_active_id_hex"] = active_id.hex()
        if kind != "motionplus":
            raise self._error(
                step,
                f"the extension id is {active_id.hex(' ')} ({kind}), expected "
                "00 00 a4 20 04 05 (MotionPlus active, no pass-through)",
            )
        return built_in

    def _read_motionplus_calibration(self, address: int) -> None:
        step = f"read MotionPlus calibration (0x{address:06X})"
        block = self._read_memory(address, wiimote.MOTIONPLUS_CALIBRATION_LENGTH, wiimote.SPACE_REGISTERS, step)
        self.info["motionplus_calibration_hex"] = block.hex()
        try:
            cal = wiimote.decode_motionplus_calibration(block)
        except DecodeError as error:
            raise self._error(step, str(error)) from error
        self.motionplus_calibration = cal

        def half(rng: wiimote.MotionPlusCalibrationRange) -> dict:
            return {
                "zero_16bit": [rng.yaw_zero, rng.roll_zero, rng.pitch_zero],
                "scale_16bit": [rng.yaw_scale, rng.roll_scale, rng.pitch_scale],
                "degrees_per_s": rng.degrees_div_6 * 6,
            }

        self.info["motionplus_calibration"] = {
            "axes": "yaw, roll, pitch",
            "fast": half(cal.fast),
            "slow": half(cal.slow),
            "uid": [cal.uid_1, cal.uid_2],
        }

    # ------------------------------------------------------------------------------------------------------
    # Dialogue primitives
    # ------------------------------------------------------------------------------------------------------

    def _error(self, step: str, what: str) -> DeviceProtocolError:
        return DeviceProtocolError(f"Wii Remote on {self.transport.description}: step '{step}' failed: {what}")

    def _write(self, report: bytes, step: str) -> None:
        self.transport.write(report)

    def _await(self, wanted, step: str, what: str):
        """Read reports until one satisfies ``wanted``; handle everything else as the stream would."""
        deadline = time.monotonic() + self.timeout_s
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise self._error(step, f"waited {self.timeout_s:g} s for {what}; it did not come")
            data = self.transport.read(min(remaining, 0.1))
            if not data:
                continue
            try:
                report = wiimote.decode_input(data)
            except DecodeError:
                self.stats.corrupt += 1
                continue
            self.stats.frames += 1
            if isinstance(report, wiimote.WiimoteStatus):
                # Counted here too so a status arriving before the activation ack is not waited for twice.
                self.info["status_reports"] += 1
                self.info["status"] = self._status_info(report)
            if wanted(report):
                return report
            # Data reports (a mode left over from an earlier session), stray acks and replies carry nothing
            # this step needs.
            self.stats.ignored += 1

    def _write_memory(self, report: bytes, step: str) -> None:
        """Send a 0x16 write and wait for its 0x22 acknowledge; a non-zero error code fails the step."""
        self._write(report, step)
        ack = self._await(
            lambda r: isinstance(r, wiimote.WiimoteAck) and r.report_id == wiimote.WRITE_MEMORY,
            step,
            "the 0x22 acknowledge of the memory write",
        )
        if ack.error:
            raise self._error(step, f"the remote acknowledged the memory write with error code {ack.error}")

    def _read_memory(self, address: int, size: int, space: int, step: str, *, errors_ok: bool = False):
        """Send a 0x17 read of ``size`` bytes and assemble the 0x21 replies.

        A reply with a non-zero error nibble fails the step (or returns None with ``errors_ok``, for probes
        whose failure is an answer, like "no MotionPlus at 0xA600FA").
        """
        self._write(wiimote.encode_read_memory(address, size, space=space), step)
        first = address & 0xFFFF
        replies: list[wiimote.WiimoteReadReply] = []
        received = 0

        def ours(report) -> bool:
            # A 0x21 reply carries only the low 16 bits of its address: keep the ones inside this read.
            return isinstance(report, wiimote.WiimoteReadReply) and (
                report.error != 0 or 0 <= ((report.address - first) & 0xFFFF) < size
            )

        while received < size:
            reply = self._await(
                ours, step, f"the 0x21 reply for bytes {received}..{size - 1} of the read at 0x{address:06X}"
            )
            if reply.error:
                if errors_ok:
                    return None
                meaning = READ_ERRORS.get(reply.error, "unknown error")
                raise self._error(
                    step,
                    f"the remote answered the read of {size} bytes at 0x{address:06X} with "
                    f"error code {reply.error} ({meaning})",
                )
            replies.append(reply)
            received += len(reply.data)
        try:
            return wiimote.assemble_memory(replies, address, size)
        except DecodeError as error:
            raise self._error(step, str(error)) from error

    @staticmethod
    def _status_info(status: wiimote.WiimoteStatus) -> dict:
        return {
            "battery_raw": status.battery_raw,
            "battery_low": status.battery_low,
            "extension_connected": status.extension_connected,
            "leds": status.leds,
        }

    # ------------------------------------------------------------------------------------------------------
    # Streaming
    # ------------------------------------------------------------------------------------------------------

    def channels(self) -> list[ChannelSpec]:
        """``acc`` (3, 10-bit counts), and with the MotionPlus ``gyr`` (3, 14-bit counts: roll, pitch, yaw)
        and ``flag`` (3, 1 = fast range); all in the remote's local frame, as the simulated dataset.
        """
        specs = [ChannelSpec("acc", 3, "n/a", "count", "local", ACC_DESCRIPTION, True)]
        if self.motionplus:
            specs += [
                ChannelSpec("gyr", 3, "n/a", "count", "local", GYR_DESCRIPTION, True),
                ChannelSpec("flag", 3, "n/a", "boolean", "local", FLAG_DESCRIPTION, True),
            ]
        return specs

    def poll(self, timeout_s: float) -> list[Sample]:
        """Samples of the reports that arrived within ``timeout_s`` (then whatever is already waiting).

        One data report gives one sample. A status report (0x20) makes the reader re-send the reporting mode,
        because the remote stops data after it. Acks, read replies and buttons-only reports count as
        ``stats.ignored``; reports that do not decode, invalid MotionPlus frames, and what the configured mode
        cannot send (a data report of another mode, a MotionPlus pass-through frame while the MotionPlus runs
        alone) as ``stats.corrupt``.

        Wii reports carry no checksum and no sequence number (the Bluetooth link has its own CRC), so those
        checks of the report id and the MotionPlus flag bits are all a corrupted report can fail: a corrupted
        accelerometer or gyroscope byte gives a plausible 10- or 14-bit count (every value is one the ADC can
        give, and the ADXL330's bandwidth of up to 1.6 kHz, like the gyroscopes', lets a reading change
        arbitrarily between two 100 Hz reports), which is recorded as if sent.

        Raises
        ------
        DeviceDisconnected
            The transport went away (after the samples read before it have been returned).
        """
        if self._pending_disconnect is not None:
            error, self._pending_disconnect = self._pending_disconnect, None
            raise error
        samples: list[Sample] = []
        wait = timeout_s
        for _ in range(_MAX_REPORTS_PER_POLL):
            try:
                data = self.transport.read(wait)
            except DeviceDisconnected as error:
                if not samples:
                    raise
                self._pending_disconnect = error  # raised on the next poll, so no sample is dropped
                break
            if not data:
                break
            sample = self._handle(data, now())
            if sample is not None:
                samples.append(sample)
            wait = 0.0
        return samples

    def _handle(self, data: bytes, host_time: float) -> Sample | None:
        try:
            report = wiimote.decode_input(data)
        except DecodeError:
            self.stats.corrupt += 1
            return None
        if isinstance(report, wiimote.WiimoteStatus):
            self.stats.frames += 1
            self.stats.ignored += 1
            self.info["status_reports"] = self.info.get("status_reports", 0) + 1
            self.info["status"] = self._status_info(report)
            # PROTOCOLS 2.3: after any status report the remote sends no data until 0x12 comes again.
            self.transport.write(self._mode_report)
            self.info["mode_resends"] = self.info.get("mode_resends", 0) + 1
            return None
        if not isinstance(report, wiimote.WiimoteData) or report.accel is None:
            self.stats.frames += 1
            self.stats.ignored += 1
            return None
        if self._configured and report.report_id != self.report_id:
            # a data report with the accelerometer in another mode than the one set: its id byte is corrupt
            self.stats.corrupt += 1
            return None
        values = {"acc": report.accel}
        if self.motionplus:
            if len(report.extension) < 6:
                self.stats.frames += 1
                self.stats.ignored += 1  # a data report without extension bytes (another mode)
                return None
            try:
                frame = wiimote.decode_motionplus(report.extension)
            except DecodeError:
                self.stats.corrupt += 1  # byte 5 bit 0 set: an invalid frame (the kernel drops these too)
                return None
            if isinstance(frame, wiimote.PassThroughFrame):
                # the MotionPlus is activated alone (mode 0x04), which sends no pass-through frames: the
                # MotionPlus-data bit (byte 5 bit 1) was corrupted
                self.stats.corrupt += 1
                return None
            self.stats.frames += 1
            values["gyr"], values["flag"] = _mp_values(frame)
        else:
            self.stats.frames += 1
        self.stats.samples += 1
        return Sample(host_time_s=host_time, values=values)

    def stop(self) -> None:
        """Ask for buttons-only reports on change (``12 00 30``): the closest the remote has to "stop"."""
        # stopping is best effort: the device may already be gone
        with contextlib.suppress(Exception):
            self.transport.write(wiimote.encode_reporting_mode(wiimote.CORE, continuous=False))


__all__ = ["WiimoteReader", "RATE_HZ", "MODEL_NAME", "MODEL_NAME_TR", "MODEL_NAME_NO_MP"]
