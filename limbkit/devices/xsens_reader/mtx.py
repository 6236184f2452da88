"""The reader of one MTx connected directly to a serial port (BID 0xFF, no Xbus Master)."""

from __future__ import annotations

from limbkit.devices import xsens
from limbkit.devices.errors import DecodeError, DeviceProtocolError
from limbkit.devices.reader import ChannelSpec
from limbkit.devices.transport import Transport
from limbkit.devices.xsens_reader.channels import COUNTER_CHANNEL, checked_layout, sensor_channels, sensor_values
from limbkit.devices.xsens_reader.dialogue import XbusReader, check_device_block
from limbkit.devices.xsens_reader.plausibility import plausible_mtdata


class MTxReader(XbusReader):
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

    def __init__(
        self,
        transport: Transport,
        *,
        output_mode: int = 0x0006,
        output_settings: int = 0x00000001,
        rate_hz: float = 100.0,
        baudrate: int | None = None,
        skip_factor: int | None = 0,
        step_timeout_s: float = 1.0,
        retries: int = 3,
    ) -> None:
        super().__init__(
            transport, baudrate=baudrate, step_timeout_s=step_timeout_s, retries=retries, bids=(xsens.BID_MASTER,)
        )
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
        return checked_layout(output_mode, output_settings, "MTxReader")

    def channels(self) -> list[ChannelSpec]:
        """Channels in file order: acc, gyr, mag, ori (those the output mode holds), temp, then counter."""
        specs = sensor_channels(self.layout)
        if self.layout.sample_counter:
            specs.append(COUNTER_CHANNEL)
        return specs

    def _values(self, sample: xsens.MTDataSample) -> dict:
        values = sensor_values(sample, bool(self.output_mode & xsens.MODE_RAW))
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
        device_id = self._decode(
            "ReqDID", xsens.decode_device_id, self._step("ReqDID", xsens.req_device_id(), xsens.MID.DEVICE_ID)
        )
        kind = xsens.device_type(device_id)
        if kind == "xbus-master":
            raise DeviceProtocolError(
                f"MTx ReqDID: device id {device_id:08X} is an Xbus Master; MTxReader reads one MTx connected directly"
            )
        product_code = self._decode(
            "ReqProductCode",
            xsens.decode_product_code,
            self._step("ReqProductCode", xsens.req_product_code(), xsens.MID.PRODUCT_CODE),
        )
        firmware = self._decode(
            "ReqFWRev",
            xsens.decode_firmware_rev,
            self._step("ReqFWRev", xsens.req_firmware_rev(), xsens.MID.FIRMWARE_REV),
        )
        self._step("SetOutputMode", xsens.set_output_mode(self.output_mode), xsens.MID.SET_OUTPUT_MODE_ACK)
        self._step(
            "SetOutputSettings", xsens.set_output_settings(self.output_settings), xsens.MID.SET_OUTPUT_SETTINGS_ACK
        )
        self._step("SetPeriod", xsens.set_period(self.period), xsens.MID.SET_PERIOD_ACK)
        if self.skip_factor is not None:
            self._step(
                "SetOutputSkipFactor",
                xsens.set_output_skip_factor(self.skip_factor),
                xsens.MID.SET_OUTPUT_SKIP_FACTOR_ACK,
            )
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
            raise DeviceProtocolError(
                f"{where}: {len(configuration.devices)} MTs behind an Xbus Master; "
                "MTxReader reads one MTx connected directly"
            )
        check_device_block(where, "the device", mt, self.layout.length, self.output_mode, self.output_settings)
        if configuration.sample_period != self.period:
            raise DeviceProtocolError(
                f"{where}: the device reports period {configuration.sample_period} after being set to {self.period}"
            )
