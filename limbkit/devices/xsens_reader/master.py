"""The reader of an Xbus Master with several MTx daisy-chained behind it, on one serial line."""

from __future__ import annotations

import dataclasses
import struct

from limbkit.devices import xsens
from limbkit.devices.errors import DecodeError, DeviceProtocolError
from limbkit.devices.reader import ChannelSpec
from limbkit.devices.transport import Transport
from limbkit.devices.xsens_reader.channels import MASTER_COUNTER_CHANNEL, checked_layout, sensor_channels, sensor_values
from limbkit.devices.xsens_reader.dialogue import XbusReader, check_device_block
from limbkit.devices.xsens_reader.plausibility import plausible_mtdata

MT_ADDRESSING = "per-MT, BID = bus id 1..N [unverified]"
"""How :class:`XbusMasterReader` addresses SetOutputMode / SetOutputSettings (kept in its ``info``)."""


class XbusMasterReader(XbusReader):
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

    def __init__(
        self,
        transport: Transport,
        *,
        output_mode: int = 0x0006,
        output_settings: int = 0x00000001,
        rate_hz: float = 100.0,
        baudrate: int | None = None,
        skip_factor: int | None = 0,
        mts: int | None = None,
        step_timeout_s: float = 1.0,
        retries: int = 3,
    ) -> None:
        # during the dialogue the MTs answer through the master under their own bus ids (1..254); with the number
        # of MTs given, poll() may read a measurement stream without the dialogue, where only the master speaks
        # (configure() widens the bus ids again for its dialogue)
        super().__init__(
            transport,
            baudrate=baudrate,
            step_timeout_s=step_timeout_s,
            retries=retries,
            bids=range(1, 256) if mts is None else (xsens.BID_MASTER,),
        )
        checked_layout(output_mode, output_settings, "XbusMasterReader")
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
        with tracked point ``mtx<i>``, then one ``counter`` channel (tracked point None: the master's).
        """
        if not self._layouts:
            raise RuntimeError(
                "XbusMasterReader.channels(): the number of MTs is known after configure() (or give mts=N)"
            )
        specs = [
            dataclasses.replace(spec, tracked_point=f"mtx{bus_id}")
            for bus_id in range(1, len(self._layouts) + 1)
            for spec in sensor_channels(self.mt_layout)
        ]
        specs.append(MASTER_COUNTER_CHANNEL)
        return specs

    def _decode_data(self, data: bytes) -> tuple[dict, int | None, list]:
        if not self._layouts:
            raise DecodeError("Xbus Master MTData: the number of MTs is not known (configure() not run)")
        message = xsens.decode_master_mtdata(data, self._layouts)
        for bus_id, sample in enumerate(message.samples, start=1):
            if not plausible_mtdata(sample):
                raise DecodeError(f"Xbus Master MTData: MT {bus_id} has a value outside what the sensors can measure")
        values: dict = {}
        for bus_id, sample in enumerate(message.samples, start=1):
            values.update(sensor_values(sample, self._raw, f"mtx{bus_id}_"))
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
        self._step(
            "GoToConfig", xsens.go_to_config(), xsens.MID.GO_TO_CONFIG_ACK, resend=True, bids=(xsens.BID_MASTER,)
        )
        master_id = self._decode(
            "ReqDID",
            xsens.decode_device_id,
            self._step("ReqDID", xsens.req_device_id(), xsens.MID.DEVICE_ID, bids=(xsens.BID_MASTER,)),
        )
        kind = xsens.device_type(master_id)
        if kind == "mt":
            raise DeviceProtocolError(
                f"Xbus Master ReqDID: {where}: device id {master_id:08X} is an MT (MTi / MTx) connected directly, "
                "not an Xbus Master; read it with --device mtx:PORT (MTxReader)"
            )
        if kind != "xbus-master":
            raise DeviceProtocolError(
                f"Xbus Master ReqDID: {where}: device id {master_id:08X} has type nibble "
                f"0x{master_id >> 20 & 0xF:X}, not the Xbus Master's 0x1 (0x001xxxxx)"
            )
        first = self._configuration("ReqConfiguration")
        n = len(first.devices)
        if n == 0:
            raise DeviceProtocolError(
                f"Xbus Master ReqConfiguration: {where}: the master lists no MT; are the "
                "MTx plugged into it and is it powered?"
            )
        if self.mts is not None and n != self.mts:
            raise DeviceProtocolError(
                f"Xbus Master ReqConfiguration: {where}: {n} MTs behind the master, "
                f"{self.mts} expected (mts={self.mts})"
            )
        for bus_id in range(1, n + 1):
            # addressed to the MT's bus id; the ack may come from the MT or from the master [unverified]
            source = (bus_id, xsens.BID_MASTER)
            self._step(
                f"SetOutputMode (MT at bus id {bus_id})",
                xsens.encode_frame(xsens.MID.SET_OUTPUT_MODE, struct.pack(">H", self.output_mode), bid=bus_id),
                xsens.MID.SET_OUTPUT_MODE_ACK,
                bids=source,
            )
            self._step(
                f"SetOutputSettings (MT at bus id {bus_id})",
                xsens.encode_frame(xsens.MID.SET_OUTPUT_SETTINGS, struct.pack(">I", self.output_settings), bid=bus_id),
                xsens.MID.SET_OUTPUT_SETTINGS_ACK,
                bids=source,
            )
        self._step("SetPeriod", xsens.set_period(self.period), xsens.MID.SET_PERIOD_ACK, bids=(xsens.BID_MASTER,))
        if self.skip_factor is not None:
            self._step(
                "SetOutputSkipFactor",
                xsens.set_output_skip_factor(self.skip_factor),
                xsens.MID.SET_OUTPUT_SKIP_FACTOR_ACK,
                bids=(xsens.BID_MASTER,),
            )
        reply_data: list[bytes] = []
        configuration = self._configuration("ReqConfiguration (check)", reply_data)
        self._check_configuration(configuration, first)
        self._step(
            "GoToMeasurement", xsens.go_to_measurement(), xsens.MID.GO_TO_MEASUREMENT_ACK, bids=(xsens.BID_MASTER,)
        )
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
                "now (an MT was plugged in or out)"
            )
        expected = self.mt_layout.length
        for bus_id, mt in enumerate(configuration.devices, start=1):
            check_device_block(
                where,
                f"the MT at bus id {bus_id} (device id {mt.device_id:08X})",
                mt,
                expected,
                self.output_mode,
                self.output_settings,
                " (without a counter: the master sends one for all)",
            )
        if configuration.sample_period != self.period:
            raise DeviceProtocolError(
                f"{where}: the master reports period {configuration.sample_period} after being set to {self.period}"
            )
        if self.skip_factor is not None and configuration.output_skip_factor != self.skip_factor:
            raise DeviceProtocolError(
                f"{where}: the master reports skip factor {configuration.output_skip_factor} "
                f"after being set to {self.skip_factor}"
            )


def _ids(device_ids: list[int]) -> str:
    return "[" + ", ".join(f"{d:08X}" for d in device_ids) + "]"
