"""Live reader for the Sony PlayStation Move motion controller (CECH-ZCM1 and CECH-ZCM2) over HID.

:class:`PSMoveReader` runs the controller's dialogue over a :class:`~limbkit.devices.transport.Transport`
(a :class:`~limbkit.devices.transport.HidTransport`, a replayed capture, or the twin
:class:`limbkit.devices.twins.psmove.PSMoveTwin`) and turns input reports 0x01 into :class:`Sample` objects.
Every byte layout comes from :mod:`limbkit.devices.psmove` (PROTOCOLS.md section 1); this module only holds the
dialogue and the bookkeeping.

Dialogue (:meth:`PSMoveReader.configure`)
-----------------------------------------
1. Model: from the HID product id (0x03D5 ZCM1, 0x0C5E ZCM2) when the transport knows it, else from the ids of
   the calibration blocks (0x01/0x82: ZCM1, 0x81: ZCM2), else from the length of the first input report
   (49: ZCM1, 44: ZCM2).
2. Calibration: feature report 0x10 is read repeatedly; the controller answers with its blocks in turn
   (ZCM1 0x00, 0x01, 0x82; ZCM2 0x00, 0x81), which are joined by :func:`psmove.assemble_calibration_blob`.
   Sensors stream only over Bluetooth while the calibration is read over USB (PROTOCOLS.md 1.1), so the
   blocks can come from a second transport (``usb_transport``, the same controller on a USB cable) or from a
   blob saved earlier (``calibration=``, e.g. ``info["calibration_blob"]`` of a previous recording or a
   psmoveapi cache file ``~/.psmoveapi/<address>.calibration``).
3. Controller address: feature report 0x04 (best effort, kept in ``info["bt_address"]``).
4. LEDs: output report 0x06 with the sphere colour. The sphere goes dark when the report is not repeated,
   so :meth:`PSMoveReader.poll` re-sends it every ``led_refresh_s`` (3 s; psmoveapi's limit is 4 s, PROTOCOLS.md
   1.5).

Samples
-------
Channels ``acc`` and ``gyr`` (and ``mag`` for the ZCM1) are raw counts exactly as in the simulated dataset
(``data/raw/*tracksys-psmove*``): signed 16-bit words with the 0x8000 zero removed, the 12-bit magnetometer as
the controller sends it (y negated with respect to acc/gyro). A ``counter`` channel holds the 4-bit report
sequence. A ZCM1 report gives two samples (the older half-frame first, stamped one sample period earlier);
the magnetometer is read once per report, so both samples of a report carry the same ``mag`` value.
:attr:`Sample.missed` and ``stats.missed`` count *reports* lost (what the 4-bit counter measures); multiply by
:attr:`PSMoveReader.samples_per_report` for samples.

Sample rate
-----------
:attr:`PSMoveReader.rate_hz` is the nominal *sample* rate of the simulated dataset and the twin:
``limbkit.sim.sensors.sample_rate_hz("psmove", 1)`` = 60 Hz, i.e. 30 reports/s for the ZCM1 (two half-frames
per report) and 60 reports/s for the ZCM2. [unverified] The paper gives 60/N Hz per controller; psmoveapi
assumes at least 120 samples/s (PROTOCOLS.md 1.3) and measures the real rate, so a real controller may well
stream faster. The reader measures the report rate and, after :data:`RATE_MEASURE_AFTER_S` of streaming, keeps
it in ``info["measured_report_rate_hz"]`` and ``info["measured_sample_rate_hz"]``.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable

from limbkit import device_facts
from limbkit.devices import psmove
from limbkit.devices import reader as reader_module
from limbkit.devices.errors import DecodeError, DeviceDisconnected, DeviceProtocolError, TransportError
from limbkit.devices.reader import ChannelSpec, Reader, Sample
from limbkit.devices.transport import Transport

MODEL_NAMES = {
    psmove.ZCM1: "PlayStation Move motion controller CECH-ZCM1",
    psmove.ZCM2: "PlayStation Move motion controller CECH-ZCM2",
}
PRODUCT_IDS = {psmove.PRODUCT_ID_ZCM1: psmove.ZCM1, psmove.PRODUCT_ID_ZCM2: psmove.ZCM2}

SAMPLES_PER_REPORT = {psmove.ZCM1: 2, psmove.ZCM2: 1}
"""Sensor frames per input report (ZCM1: two half-frames; ZCM2: one frame)."""

LED_REFRESH_S = 3.0
"""How often :meth:`PSMoveReader.poll` re-sends the LED report; below psmoveapi's 4 s limit
(:data:`limbkit.devices.psmove.LED_REFRESH_S`) with margin for a poll that returns late."""

MAX_CALIBRATION_READS = 8
"""Feature-report 0x10 reads before giving up (a ZCM1 needs 3, a ZCM2 2; the extra reads allow for a device
that repeats a block before moving on)."""

FIRST_REPORT_TIMEOUT_S = 2.0
"""How long :meth:`PSMoveReader.configure` waits for an input report when it needs one to tell the model."""

RATE_MEASURE_AFTER_S = 3.0
"""Streaming time after which the measured report rate is put in ``info``."""

BT_ADDRESS_REPORT_ID = 0x04
BT_ADDRESS_REPORT_LENGTH = 16

# Units and raw units of the simulated dataset (limbkit.sim.sensors._simulate_psmove), so that a recording from
# a controller goes through `limbkit calibrate` like a simulated one.
_ACC = ChannelSpec("acc", 3, "n/a", "count", "local", psmove.CHANNEL_DESCRIPTIONS["acc"], True)
_GYR = ChannelSpec("gyr", 3, "n/a", "count", "local", psmove.CHANNEL_DESCRIPTIONS["gyr"], True)
_MAG = ChannelSpec("mag", 3, "n/a", "count", "local", psmove.CHANNEL_DESCRIPTIONS["mag"], True)
_COUNTER = ChannelSpec(
    "counter",
    1,
    "n/a",
    "count",
    "n/a",
    "PS Move input report sequence counter (byte 4 bits 0-3), modulo 16, +1 per report as the controller sent "
    "it; both half-frames of a ZCM1 report carry the same value",
    True,
)


def _transport_chain(transport) -> list:
    """The transport and the ones it wraps (TappedTransport.inner ...), outermost first."""
    chain, seen = [], set()
    while transport is not None and id(transport) not in seen:
        chain.append(transport)
        seen.add(id(transport))
        transport = getattr(transport, "inner", None)
    return chain


def model_of_transport(transport) -> str | None:
    """The PS Move model a transport says it is connected to, or None when it does not say.

    Looks (through wrapping transports) for a ``model`` attribute (the twin) or an ``info.product_id``
    (:class:`~limbkit.devices.transport.HidTransport`'s :class:`~limbkit.devices.transport.HidDeviceInfo`).
    """
    for layer in _transport_chain(transport):
        model = getattr(layer, "model", None)
        if model in psmove.MODELS:
            return model
        product_id = getattr(getattr(layer, "info", None), "product_id", None)
        if product_id in PRODUCT_IDS:
            return PRODUCT_IDS[product_id]
    return None


def _model_from_block_ids(block_ids) -> str | None:
    for block_id in block_ids:
        for model, ids in psmove.CALIBRATION_BLOCK_IDS.items():
            if block_id != 0x00 and block_id in ids:
                return model
    return None


def _blob_for_model(data: bytes, model: str | None) -> tuple[bytes, str]:
    """A saved calibration (bare blob or psmoveapi cache file = blob + 4-byte flags) cut to the model's blob."""
    data = bytes(data)
    lengths = psmove.CALIBRATION_BLOB_LENGTH
    if model is None:
        if len(data) in (lengths[psmove.ZCM2], lengths[psmove.ZCM2] + 4):
            model = psmove.ZCM2
        elif len(data) in (lengths[psmove.ZCM1], lengths[psmove.ZCM1] + 4):
            model = psmove.ZCM1
        else:
            raise DecodeError(
                f"PS Move calibration: {len(data)} bytes is neither a ZCM1 (143) nor a ZCM2 (96) "
                "blob nor a psmoveapi cache file (blob + 4 bytes)"
            )
    wanted = lengths[model]
    # psmoveapi sizes its cache buffer for the ZCM1 (143 bytes) whatever the model, then adds 4 flag bytes.
    if len(data) not in (wanted, wanted + 4, lengths[psmove.ZCM1], lengths[psmove.ZCM1] + 4):
        raise DecodeError(
            f"PS Move {model} calibration: {len(data)} bytes, expected a {wanted}-byte blob or a psmoveapi cache file"
        )
    return data[:wanted], model


class PSMoveReader(Reader):
    """Reads one PS Move controller: calibration, LEDs, then raw acc/gyr(/mag) counts and the sequence counter.

    Parameters
    ----------
    transport : Transport
        The controller's HID connection (Bluetooth for streaming), a replayed capture or the twin.
    model : {"ZCM1", "ZCM2"}, optional
        Force the model; by default it is told from the transport, the calibration blocks or the first report.
    leds : (int, int, int)
        Sphere colour, 0..255 per channel.
    calibration : bytes, optional
        A calibration blob saved earlier (143 bytes ZCM1, 96 bytes ZCM2, or a psmoveapi cache file); used
        instead of reading feature report 0x10.
    usb_transport : Transport, optional
        The same controller connected by USB: feature report 0x10 is read there (over Bluetooth the sensors
        stream but the calibration is read over USB, PROTOCOLS.md 1.1).
    require_calibration : bool
        When no calibration can be had, raise (True, the default) or carry on with raw counts only (False;
        ``info["calibration_blob"]`` is then None).
    led_refresh_s : float
        Interval of the LED refresh in :meth:`poll` (must stay below 4 s).
    max_reports_per_poll : int
        Reports one :meth:`poll` reads at most (the first waits up to ``timeout_s``, the others do not wait).
    clock : callable, optional
        Host clock in seconds for time stamps and the LED refresh (default :func:`limbkit.devices.reader.now`).
    nominal_rate_hz : float, optional
        Override :attr:`rate_hz` (samples/s); default: the simulated dataset's single-controller rate.

    Attributes
    ----------
    model : str or None
        ``"ZCM1"`` or ``"ZCM2"`` once known.
    calibration : PSMoveCalibrationData or None
        The decoded factory calibration.
    conversion : PSMoveConversion
        Raw counts to g and rad/s (identity when there is no calibration, as in psmoveapi).
    samples_per_report : int
        2 for a ZCM1 (two half-frames), 1 for a ZCM2.
    """

    device = "psmove"
    counter_modulus = psmove.SEQUENCE_MODULUS
    manufacturer = "Sony"

    def __init__(
        self,
        transport: Transport,
        *,
        model: str | None = None,
        leds=(255, 0, 0),
        calibration: bytes | None = None,
        usb_transport: Transport | None = None,
        require_calibration: bool = True,
        led_refresh_s: float = LED_REFRESH_S,
        max_reports_per_poll: int = 32,
        clock: Callable[[], float] | None = None,
        nominal_rate_hz: float | None = None,
    ) -> None:
        super().__init__(transport)
        if model is not None and model not in psmove.MODELS:
            raise ValueError(f"PS Move model must be one of {psmove.MODELS}, got {model!r}")
        if not 0 < led_refresh_s < psmove.LED_REFRESH_S:
            raise ValueError(
                f"led_refresh_s must be in (0, {psmove.LED_REFRESH_S}) s: the sphere goes dark "
                f"without a refresh; got {led_refresh_s}"
            )
        if max_reports_per_poll < 1:
            raise ValueError(f"max_reports_per_poll must be >= 1, got {max_reports_per_poll}")
        red, green, blue = leds
        self.leds = psmove.PSMoveLeds(int(red), int(green), int(blue))
        psmove.encode_led_report(self.leds)  # range check now, not mid-recording
        self.model: str | None = model
        self._saved_calibration = None if calibration is None else bytes(calibration)
        self.usb_transport = usb_transport
        self.require_calibration = require_calibration
        self.led_refresh_s = float(led_refresh_s)
        self.max_reports_per_poll = int(max_reports_per_poll)
        self.now: Callable[[], float] = clock or reader_module.now
        self._nominal_rate_hz = nominal_rate_hz
        self.calibration: psmove.PSMoveCalibrationData | None = None
        self.conversion = psmove.PSMoveConversion.identity()
        self.model_name = MODEL_NAMES[model] if model else ""
        self._configured = False
        self._pending: list[tuple[float, bytes]] = []  # reports read by configure (to tell the model)
        self._pending_error: DeviceDisconnected | None = None
        self._last_led_s: float | None = None
        self._previous_sequence: int | None = None
        self._previous_temperature: int | None = None
        self._held: tuple[psmove.PSMoveInput, float, bool] | None = None
        self._first_report_s: float | None = None
        self._reports_seen = 0
        self.led_writes = 0

    # ------------------------------------------------------------------------------------------------ dialogue

    @property
    def samples_per_report(self) -> int:
        """Samples in one input report (ZCM1: 2, ZCM2: 1), 0 while the model is unknown."""
        return SAMPLES_PER_REPORT[self.model] if self.model else 0

    def configure(self) -> None:
        """Tell the model, read the calibration, set the LEDs (see the module docstring).

        Raises
        ------
        DeviceProtocolError
            Naming the step that failed: the calibration read (no or bad blocks, or Bluetooth without a
            calibration), the LED report, or no input report to tell the model from.
        """
        if self.model is None:
            self.model = model_of_transport(self.transport)
        self._read_calibration()
        if self.model is None:
            self._model_from_first_report()
        assert self.model is not None  # _model_from_first_report sets it or raises
        self.model_name = MODEL_NAMES[self.model]
        self._read_bt_address()
        self._send_leds("set the sphere LEDs (output report 0x06)")
        if self._nominal_rate_hz is not None:
            self.rate_hz = float(self._nominal_rate_hz)
            rate_source = "given by the caller"
        else:
            self.rate_hz = device_facts.PSMOVE_SAMPLE_RATE_ONE_CONTROLLER_HZ
            rate_source = (
                "nominal: limbkit.device_facts.PSMOVE_SAMPLE_RATE_ONE_CONTROLLER_HZ (paper: 60/N Hz per "
                "controller) [unverified on hardware; psmoveapi assumes >= 120 samples/s]"
            )
        conversion = self.conversion
        self.info.update(
            {
                "model": self.model,
                "model_name": self.model_name,
                "vendor_id": f"0x{psmove.VENDOR_ID:04x}",
                "product_id": f"0x{[p for p, m in PRODUCT_IDS.items() if m == self.model][0]:04x}",
                "transport": self.transport.description,
                "samples_per_report": self.samples_per_report,
                "nominal_sample_rate_hz": self.rate_hz,
                "nominal_report_rate_hz": self.rate_hz / self.samples_per_report,
                "rate_source": rate_source,
                "leds_rgb": [self.leds.red, self.leds.green, self.leds.blue],
                "led_refresh_s": self.led_refresh_s,
                "counter_counts": "input reports (one report = samples_per_report samples)",
                "conversion": {
                    "accel_scale_g_per_count": list(conversion.accel_scale),
                    "accel_offset_g": list(conversion.accel_offset_g),
                    "gyro_gain_rad_s_per_count": list(conversion.gyro_gain_rad_s),
                    "gyro_offset_counts": list(conversion.gyro_offset_counts),
                    "formula": "a_g = raw * accel_scale + accel_offset; omega_rad_s = (raw - gyro_offset) * gyro_gain "
                    "(psmoveapi psmove_calibration_map_*; identity without calibration)",
                },
            }
        )
        self._previous_sequence = None
        self._previous_temperature = None
        self._held = None  # (decoded report, host time, jumped) waiting for its successor
        self._configured = True

    def _read_calibration(self) -> None:
        """Fill :attr:`calibration`, :attr:`conversion` and the calibration entries of :attr:`info`."""
        blob, source, failures = None, None, []
        if self._saved_calibration is not None:
            try:
                blob, self.model = _blob_for_model(self._saved_calibration, self.model)
                source = "blob given by the caller"
            except DecodeError as error:
                raise DeviceProtocolError(f"PS Move configure, step 'use the saved calibration': {error}") from None
        else:
            candidates = ([(self.usb_transport, "USB transport")] if self.usb_transport is not None else []) + [
                (self.transport, "main transport")
            ]
            for transport, label in candidates:
                try:
                    blob = self._read_calibration_blocks(transport)
                    source = f"feature report 0x10 over the {label} ({transport.description})"
                    break
                except (TransportError, DecodeError) as error:
                    if isinstance(error, DeviceProtocolError) and label == "USB transport":
                        raise  # a USB controller that answers wrongly is a real fault, not a Bluetooth limit
                    failures.append(f"{label} ({transport.description}): {error}")
        if blob is None:
            message = (
                "PS Move configure, step 'read the calibration (feature report 0x10)' failed: "
                + "; ".join(failures)
                + ". Over Bluetooth the controller streams its sensors but the "
                "calibration must be read once over USB: connect it by USB and pass that transport as "
                "usb_transport, or pass a saved blob as calibration= (a previous recording's "
                "info['calibration_blob'], or psmoveapi's cache ~/.psmoveapi/<address>.calibration); "
                "require_calibration=False records raw counts without it."
            )
            if self.require_calibration:
                raise DeviceProtocolError(message)
            self.info.update({"calibration_blob": None, "calibration_source": None, "calibration_error": message})
            return
        try:
            data = psmove.decode_calibration_blob(blob, self.model)
            conversion = data.conversion()
        except DecodeError as error:
            raise DeviceProtocolError(f"PS Move configure, step 'decode the calibration blob': {error}") from None
        self.model = data.model
        self.calibration, self.conversion = data, conversion
        minus, plus = data.accel_minus_plus()
        self.info.update(
            {
                "calibration_blob": blob.hex(),
                "calibration_source": source,
                "calibration": {
                    "accel_poses_counts": [list(p) for p in data.accel_poses],
                    "accel_minus_1g_counts": list(minus),
                    "accel_plus_1g_counts": list(plus),
                    ("gyro_bias_counts" if self.model == psmove.ZCM1 else "gyro_drift_counts"): list(data.gyro_bias),
                    ("gyro_plus_80rpm_counts" if self.model == psmove.ZCM1 else "gyro_plus_90rpm_counts"): list(
                        data.gyro_plus
                    ),
                    **({"gyro_minus_90rpm_counts": list(data.gyro_minus)} if data.gyro_minus is not None else {}),
                },
            }
        )

    def _read_calibration_blocks(self, transport: Transport) -> bytes:
        """Repeat get-feature 0x10 until every block of the model is in; the blob (PROTOCOLS.md 1.4)."""
        blocks: dict[int, bytes] = {}
        model = self.model
        for _ in range(MAX_CALIBRATION_READS):
            reply = bytes(transport.get_feature_report(psmove.CALIBRATION_REPORT_ID, psmove.CALIBRATION_REPORT_LENGTH))
            if len(reply) != psmove.CALIBRATION_REPORT_LENGTH or reply[0] != psmove.CALIBRATION_REPORT_ID:
                raise DecodeError(
                    f"feature report 0x10 reply of {len(reply)} bytes starting "
                    f"{reply[:1].hex() or 'empty'}, expected 49 bytes starting 10"
                )
            block_id = reply[1]
            known = (
                set(psmove.CALIBRATION_BLOCK_IDS[model])
                if model
                else set(psmove.CALIBRATION_BLOCK_IDS[psmove.ZCM1]) | set(psmove.CALIBRATION_BLOCK_IDS[psmove.ZCM2])
            )
            if block_id not in known:
                raise DeviceProtocolError(
                    f"PS Move configure, step 'read the calibration': block id "
                    f"0x{block_id:02X} is not a {model or 'PS Move'} calibration block"
                )
            blocks.setdefault(block_id, reply)  # a repeated block is the device cycling; keep the first
            if model is None:
                model = _model_from_block_ids(blocks)
            if model is not None and all(b in blocks for b in psmove.CALIBRATION_BLOCK_IDS[model]):
                self.model = model
                return psmove.assemble_calibration_blob([blocks[b] for b in psmove.CALIBRATION_BLOCK_IDS[model]], model)
        raise DeviceProtocolError(
            f"PS Move configure, step 'read the calibration': after {MAX_CALIBRATION_READS} reads of feature "
            f"report 0x10 only block(s) {', '.join(f'0x{b:02X}' for b in sorted(blocks)) or 'none'} arrived"
        )

    def _model_from_first_report(self) -> None:
        """Wait for one input report and tell the model from its length (kept for the first :meth:`poll`)."""
        # Bounded by the number of reads, not by self.now(): an injected test clock need not advance.
        for _ in range(int(FIRST_REPORT_TIMEOUT_S / 0.25)):
            try:
                report = self.transport.read(0.25)
            except DeviceDisconnected as error:
                raise DeviceProtocolError(
                    f"PS Move configure, step 'read a first input report to tell the "
                    f"model': the device went away ({error})"
                ) from None
            if not report:
                continue
            self._pending.append((self.now(), report))
            try:
                self.model = psmove.model_from_input_length(len(report))
                return
            except DecodeError:
                continue  # a malformed report; poll will count it as corrupt
        raise DeviceProtocolError(
            f"PS Move configure, step 'read a first input report to tell the model': no input report within "
            f"{FIRST_REPORT_TIMEOUT_S} s on {self.transport.description}. Over USB a PS Move does not stream its "
            "sensors: connect it over Bluetooth (press PS after pairing), or pass model='ZCM1'/'ZCM2'."
        )

    def _read_bt_address(self) -> None:
        """Feature report 0x04: the controller's Bluetooth address at bytes 1..6, reversed (best effort)."""
        for transport in ([self.usb_transport] if self.usb_transport is not None else []) + [self.transport]:
            try:
                reply = bytes(transport.get_feature_report(BT_ADDRESS_REPORT_ID, BT_ADDRESS_REPORT_LENGTH))
            except TransportError:
                continue
            if len(reply) >= 7 and reply[0] == BT_ADDRESS_REPORT_ID:
                self.info["bt_address"] = ":".join(f"{b:02x}" for b in reversed(reply[1:7]))
                return

    def _send_leds(self, step: str | None) -> None:
        try:
            self.transport.write(psmove.encode_led_report(self.leds))
        except DeviceDisconnected:
            if step is None:
                raise
            raise DeviceProtocolError(f"PS Move configure, step '{step}': the device went away") from None
        except TransportError as error:
            if step is not None:
                raise DeviceProtocolError(f"PS Move configure, step '{step}': {error}") from None
            return  # a refresh that fails is retried at the next interval
        self._last_led_s = self.now()
        self.led_writes += 1

    # ------------------------------------------------------------------------------------------------- samples

    def channels(self) -> list[ChannelSpec]:
        """``acc``, ``gyr`` (, ``mag`` for the ZCM1), ``counter``; raw counts as in the simulated dataset."""
        if self.model is None:
            raise DeviceProtocolError("PS Move: the model is not known yet; call configure() first")
        return [_ACC, _GYR] + ([_MAG] if self.model == psmove.ZCM1 else []) + [_COUNTER]

    def poll(self, timeout_s: float) -> list[Sample]:
        """Samples of the reports that arrive within ``timeout_s`` (at most ``max_reports_per_poll`` reports).

        Reports of the wrong length or id are counted in ``stats.corrupt``; the LED report is re-sent when
        ``led_refresh_s`` has passed. Raises :class:`DeviceDisconnected` when the transport does (after
        returning the samples already read in this call).
        """
        if not self._configured:
            raise DeviceProtocolError("PS Move: poll() before configure()")
        if self._pending_error is not None:
            error, self._pending_error = self._pending_error, None
            raise error
        samples: list[Sample] = []
        reports = 0
        while self._pending and reports < self.max_reports_per_poll:
            host_time, report = self._pending.pop(0)
            samples.extend(self._decode(report, host_time))
            reports += 1
        wait = timeout_s
        while reports < self.max_reports_per_poll:
            try:
                report = self.transport.read(wait)
            except DeviceDisconnected as error:
                samples.extend(self._flush_held())
                if samples:
                    self._pending_error = error
                    break
                raise
            if not report:
                break
            samples.extend(self._decode(bytes(report), self.now()))
            reports += 1
            wait = 0.0
        if self._last_led_s is None or self.now() - self._last_led_s >= self.led_refresh_s:
            self._send_leds(None)
        return samples

    def _decode(self, report: bytes, host_time: float) -> list[Sample]:
        """The samples one report settles: none, its own, or those of a held report and then its own.

        A report that does not decode, or whose battery code, temperature or (ZCM2) timestamp copy no controller
        sends (:func:`limbkit.devices.psmove.implausible_input`), is counted in ``stats.corrupt``. A report whose
        sequence number skips, or whose temperature jumps by more than
        :data:`~limbkit.devices.psmove.TEMPERATURE_RAW_STEP`, is held back until the next one: it is kept when
        the next report follows it (sequence + 1, temperature continuous), and otherwise counted corrupt. The
        sensor words themselves carry no redundancy (see :func:`~limbkit.devices.psmove.implausible_input`).
        """
        try:
            data = psmove.decode_input(report, self.model)
        except DecodeError:
            self.stats.corrupt += 1
            return []
        if psmove.implausible_input(data, report) is not None:
            self.stats.corrupt += 1
            return []
        settled: list[Sample] = []
        if self._held is not None:
            held, held_time, _ = self._held
            self._held = None
            if (
                data.sequence == (held.sequence + 1) % psmove.SEQUENCE_MODULUS
                and abs(data.temperature_raw - held.temperature_raw) <= psmove.TEMPERATURE_RAW_STEP
            ):
                settled.extend(self._accept(held, held_time))
            else:
                self.stats.corrupt += 1
        skips = (
            self._previous_sequence is not None and psmove.missed_reports(self._previous_sequence, data.sequence) > 0
        )
        jumps = (
            self._previous_temperature is not None
            and abs(data.temperature_raw - self._previous_temperature) > psmove.TEMPERATURE_RAW_STEP
        )
        if skips or jumps:
            self._held = (data, host_time, jumps)
            return settled
        settled.extend(self._accept(data, host_time))
        return settled

    def _flush_held(self) -> list[Sample]:
        """At the end of the stream: a report held for its sequence number is genuine as far as anyone can
        tell; one held for a jump has no successor to vouch for it and is counted corrupt.
        """
        if self._held is None:
            return []
        held, held_time, jumped = self._held
        self._held = None
        if jumped:
            self.stats.corrupt += 1
            return []
        return self._accept(held, held_time)

    def _accept(self, data: psmove.PSMoveInput, host_time: float) -> list[Sample]:
        self.stats.frames += 1
        self._measure_rate(host_time)
        missed = 0 if self._previous_sequence is None else psmove.missed_reports(self._previous_sequence, data.sequence)
        self._previous_sequence = data.sequence
        self._previous_temperature = data.temperature_raw
        self.stats.missed += missed
        counter = (data.sequence,)
        if self.model == psmove.ZCM1:
            period = 1.0 / self.rate_hz if self.rate_hz > 0 else 0.0
            samples = [
                Sample(
                    host_time_s=host_time - period * (1 - k),
                    values={
                        "acc": data.accel_frames[k],
                        "gyr": data.gyro_frames[k],
                        "mag": data.magnetometer,
                        "counter": counter,
                    },
                    counter=data.sequence,
                    missed=missed if k == 0 else 0,
                )
                for k in (0, 1)
            ]
        else:
            samples = [
                Sample(
                    host_time_s=host_time,
                    values={"acc": data.accel_frames[0], "gyr": data.gyro_frames[0], "counter": counter},
                    counter=data.sequence,
                    missed=missed,
                )
            ]
        self.stats.samples += len(samples)
        return samples

    def _measure_rate(self, host_time: float) -> None:
        self._reports_seen += 1
        if self._first_report_s is None:
            self._first_report_s = host_time
            return
        elapsed = host_time - self._first_report_s
        if elapsed >= RATE_MEASURE_AFTER_S:
            # reports received plus reports the counter says were lost, over the time they span
            rate = (self._reports_seen - 1 + self.stats.missed) / elapsed
            if math.isfinite(rate):
                self.info["measured_report_rate_hz"] = round(rate, 3)
                self.info["measured_sample_rate_hz"] = round(rate * self.samples_per_report, 3)

    def stop(self) -> None:
        """Turn the sphere and rumble off (the controller has no stop-streaming command); errors ignored."""
        # stopping must never fail: the device may already be gone
        with contextlib.suppress(Exception):
            self.transport.write(psmove.encode_led_report(psmove.PSMoveLeds(0, 0, 0, 0)))

    # ------------------------------------------------------------------------------------------------ helpers

    def to_physical(self, sample: Sample) -> dict:
        """``acc`` in g and ``gyr`` in rad/s of one sample, through :attr:`conversion` (raw axes)."""
        return {
            "acc": tuple(float(v) for v in self.conversion.accel_g(sample.values["acc"])),
            "gyr": tuple(float(v) for v in self.conversion.gyro_rad_s(sample.values["gyr"])),
        }


__all__ = [
    "PSMoveReader",
    "MODEL_NAMES",
    "PRODUCT_IDS",
    "SAMPLES_PER_REPORT",
    "LED_REFRESH_S",
    "MAX_CALIBRATION_READS",
    "model_of_transport",
]
