"""Xbus configuration and mode messages: the message ids, one builder per request (GoToConfig, SetOutputMode,
SetPeriod, ReqDID, ...) and decoders for the short replies.

The Configuration (0x0D) reply has a module of its own, :mod:`~limbkit.devices.xsens.configuration`.
"""

from __future__ import annotations

import enum
import struct

from limbkit.devices.errors import DecodeError
from limbkit.devices.xsens.framing import BID_MASTER, XbusFrame, encode_frame

PERIOD_CLOCK_HZ = 115200
"""SetPeriod counts in units of 1/115200 s (1152 = 100 Hz, the default)."""
DEFAULT_PERIOD = 1152


class MID(enum.IntEnum):
    """Message identifiers used with the MTx. A reply or acknowledge has the request's MID + 1; a request
    for a setting uses the Set MID with no data (e.g. ReqOutputMode = SetOutputMode with LEN 0).
    """

    REQ_DID = 0x00
    DEVICE_ID = 0x01
    SET_PERIOD = 0x04
    SET_PERIOD_ACK = 0x05
    REQ_DATA_LENGTH = 0x0A
    DATA_LENGTH = 0x0B
    REQ_CONFIGURATION = 0x0C
    CONFIGURATION = 0x0D
    GO_TO_MEASUREMENT = 0x10
    GO_TO_MEASUREMENT_ACK = 0x11
    REQ_FW_REV = 0x12
    FIRMWARE_REV = 0x13
    SET_BAUDRATE = 0x18
    SET_BAUDRATE_ACK = 0x19
    REQ_PRODUCT_CODE = 0x1C
    PRODUCT_CODE = 0x1D
    GO_TO_CONFIG = 0x30
    GO_TO_CONFIG_ACK = 0x31
    MTDATA = 0x32
    REQ_DATA = 0x34
    MTDATA2 = 0x36
    WAKE_UP = 0x3E
    WAKE_UP_ACK = 0x3F
    RESET = 0x40
    RESET_ACK = 0x41
    ERROR = 0x42
    RESET_ORIENTATION = 0xA4
    RESET_ORIENTATION_ACK = 0xA5
    SET_OUTPUT_CONFIGURATION = 0xC0
    SET_OUTPUT_CONFIGURATION_ACK = 0xC1
    SET_OUTPUT_MODE = 0xD0
    SET_OUTPUT_MODE_ACK = 0xD1
    SET_OUTPUT_SETTINGS = 0xD2
    SET_OUTPUT_SETTINGS_ACK = 0xD3
    SET_OUTPUT_SKIP_FACTOR = 0xD4
    SET_OUTPUT_SKIP_FACTOR_ACK = 0xD5
    SET_ERROR_MODE = 0xDA
    SET_ERROR_MODE_ACK = 0xDB


BAUDRATE_CODES = {
    0x00: 460800,
    0x01: 230400,
    0x02: 115200,
    0x04: 57600,
    0x05: 38400,
    0x07: 19200,
    0x09: 9600,
    0x80: 921600,
}
"""SetBaudrate codes of the MTx-era CMT code (0x02, 115200 Bd, is the default)."""


class ResetMethod(enum.IntEnum):
    """Argument of ResetOrientation (0xA4)."""

    STORE = 0
    HEADING = 1
    GLOBAL = 2
    OBJECT = 3
    ALIGN = 4


def pack_u16(value: int, name: str) -> bytes:
    """``value`` as a big-endian u16; ValueError naming ``name`` when it does not fit."""
    if not isinstance(value, int) or not 0 <= value <= 0xFFFF:
        raise ValueError(f"{name} must be an unsigned 16-bit integer, got {value!r}")
    return struct.pack(">H", value)


def _u32(value: int, name: str) -> bytes:
    if not isinstance(value, int) or not 0 <= value <= 0xFFFFFFFF:
        raise ValueError(f"{name} must be an unsigned 32-bit integer, got {value!r}")
    return struct.pack(">I", value)


def go_to_config() -> bytes:
    """``FA FF 30 00 D1``; send repeatedly while the device streams until GoToConfigAck (0x31) arrives."""
    return encode_frame(MID.GO_TO_CONFIG)


def go_to_measurement() -> bytes:
    """GoToMeasurement (0x10): start streaming MTData."""
    return encode_frame(MID.GO_TO_MEASUREMENT)


def req_device_id() -> bytes:
    """ReqDID (0x00); the reply is DeviceID (0x01), see :func:`decode_device_id`."""
    return encode_frame(MID.REQ_DID)


def req_product_code() -> bytes:
    """ReqProductCode (0x1C); see :func:`decode_product_code`."""
    return encode_frame(MID.REQ_PRODUCT_CODE)


def req_firmware_rev() -> bytes:
    """ReqFWRev (0x12); see :func:`decode_firmware_rev`."""
    return encode_frame(MID.REQ_FW_REV)


def req_configuration() -> bytes:
    """ReqConfiguration (0x0C); see :func:`~limbkit.devices.xsens.configuration.decode_configuration`."""
    return encode_frame(MID.REQ_CONFIGURATION)


def req_data_length() -> bytes:
    """ReqDataLength (0x0A): the MTData length the current settings give."""
    return encode_frame(MID.REQ_DATA_LENGTH)


def req_data() -> bytes:
    """Poll one MTData message."""
    return encode_frame(MID.REQ_DATA)


def reset() -> bytes:
    """Reset (0x40); the device acknowledges, then sends WakeUp."""
    return encode_frame(MID.RESET)


def wake_up_ack() -> bytes:
    """Answer to WakeUp (0x3E) that keeps the device in configuration mode."""
    return encode_frame(MID.WAKE_UP_ACK)


def req_period() -> bytes:
    """Request the period (SetPeriod with no data)."""
    return encode_frame(MID.SET_PERIOD)


def set_period(period: int) -> bytes:
    """SetPeriod in units of 1/115200 s (see :func:`period_for_rate`)."""
    return encode_frame(MID.SET_PERIOD, pack_u16(period, "period"))


def req_output_mode() -> bytes:
    """Request the output mode (SetOutputMode with no data)."""
    return encode_frame(MID.SET_OUTPUT_MODE)


def set_output_mode(mode: int) -> bytes:
    """SetOutputMode with the u16 output mode (``MODE_*`` bits)."""
    return encode_frame(MID.SET_OUTPUT_MODE, pack_u16(mode, "output mode"))


def req_output_settings() -> bytes:
    """Request the output settings (SetOutputSettings with no data)."""
    return encode_frame(MID.SET_OUTPUT_SETTINGS)


def set_output_settings(settings: int) -> bytes:
    """SetOutputSettings with the u32 output settings (``SETTINGS_*`` bits)."""
    return encode_frame(MID.SET_OUTPUT_SETTINGS, _u32(settings, "output settings"))


def req_output_skip_factor() -> bytes:
    """Request the output skip factor (SetOutputSkipFactor with no data)."""
    return encode_frame(MID.SET_OUTPUT_SKIP_FACTOR)


def set_output_skip_factor(skip_factor: int) -> bytes:
    """SetOutputSkipFactor: send every (skip factor + 1)-th sample."""
    return encode_frame(MID.SET_OUTPUT_SKIP_FACTOR, pack_u16(skip_factor, "skip factor"))


def req_baudrate() -> bytes:
    """Request the baud-rate code (SetBaudrate with no data)."""
    return encode_frame(MID.SET_BAUDRATE)


def set_baudrate(baudrate: int) -> bytes:
    """SetBaudrate for a rate in :data:`BAUDRATE_CODES` (e.g. 115200 -> ``FA FF 18 01 02 E6``)."""
    for code, rate in BAUDRATE_CODES.items():
        if rate == baudrate:
            return encode_frame(MID.SET_BAUDRATE, bytes([code]))
    raise ValueError(f"no MTx baud-rate code for {baudrate} Bd; supported: {sorted(BAUDRATE_CODES.values())}")


def set_error_mode(mode: int) -> bytes:
    """SetErrorMode with the u16 error mode."""
    return encode_frame(MID.SET_ERROR_MODE, pack_u16(mode, "error mode"))


def reset_orientation(method: ResetMethod | int) -> bytes:
    """ResetOrientation (0xA4) with a :class:`ResetMethod`."""
    return encode_frame(MID.RESET_ORIENTATION, pack_u16(int(ResetMethod(method)), "reset method"))


def set_output_configuration_legacy() -> bytes:
    """``FA FF C0 04 00 00 00 00 3D``: the Mark IV SetOutputConfiguration an MTx answers with Error 0x04;
    some drivers send it first and ignore that error.
    """
    return encode_frame(MID.SET_OUTPUT_CONFIGURATION, bytes(4))


def acknowledge(request_mid: int, data: bytes = b"", *, bid: int = BID_MASTER) -> bytes:
    """The reply a device sends to ``request_mid`` (MID + 1), for the device twin."""
    return encode_frame((request_mid + 1) & 0xFF, data, bid=bid)


def is_ack(frame: XbusFrame, request_mid: int) -> bool:
    """True if ``frame`` answers a request with MID ``request_mid``."""
    return frame.mid == (request_mid + 1) & 0xFF


def period_for_rate(rate_hz: float) -> int:
    """SetPeriod value for a sample rate; the rate must divide 115200 Hz into a whole number of ticks."""
    ticks = PERIOD_CLOCK_HZ / rate_hz
    period = round(ticks)
    if abs(ticks - period) > 1e-9 * ticks or not 1 <= period <= 0xFFFF:
        raise ValueError(f"{rate_hz} Hz is not 115200 Hz divided by an integer in 1..65535")
    return period


def rate_for_period(period: int) -> float:
    """Sample rate in Hz of a SetPeriod value (inverse of :func:`period_for_rate`)."""
    return PERIOD_CLOCK_HZ / period


def _expect(frame: XbusFrame, mid: int, length: int | None, what: str) -> bytes:
    if frame.mid == MID.ERROR:
        code = frame.data[0] if frame.data else None
        raise DecodeError(f"Xbus {what}: the device answered with Error (0x42), code {code}")
    if frame.mid != mid:
        raise DecodeError(f"Xbus {what}: expected MID 0x{mid:02X}, got 0x{frame.mid:02X}")
    if length is not None and len(frame.data) != length:
        raise DecodeError(f"Xbus {what}: expected {length} data bytes, got {len(frame.data)}")
    return frame.data


def decode_device_id(frame: XbusFrame) -> int:
    """Device id (u32) from a DeviceID (0x01) reply."""
    return struct.unpack(">I", _expect(frame, MID.DEVICE_ID, 4, "DeviceID"))[0]


def device_type(device_id: int) -> str:
    """``"mt"`` (MTi / MTx, id 0x003xxxxx), ``"xbus-master"`` (0x001xxxxx) or ``"unknown"``."""
    nibble = device_id >> 20 & 0xF
    return {0x3: "mt", 0x1: "xbus-master"}.get(nibble, "unknown")


def decode_product_code(frame: XbusFrame) -> str:
    """Product code (ASCII, at most 20 characters) from a ProductCode (0x1D) reply."""
    data = _expect(frame, MID.PRODUCT_CODE, None, "ProductCode")
    if len(data) > 20:
        raise DecodeError(f"Xbus ProductCode: at most 20 characters, got {len(data)}")
    try:
        return data.decode("ascii").rstrip("\0 ")
    except UnicodeDecodeError as error:
        raise DecodeError(f"Xbus ProductCode: not ASCII ({error})") from None


def decode_firmware_rev(frame: XbusFrame) -> tuple[int, int, int]:
    """(major, minor, revision) from a FirmwareRev (0x13) reply."""
    data = _expect(frame, MID.FIRMWARE_REV, 3, "FirmwareRev")
    return data[0], data[1], data[2]


def decode_u16_reply(frame: XbusFrame, mid: int) -> int:
    """A u16 setting from its reply (e.g. period: MID.SET_PERIOD_ACK, output mode: MID.SET_OUTPUT_MODE_ACK)."""
    return struct.unpack(">H", _expect(frame, mid, 2, f"reply 0x{mid:02X}"))[0]


def decode_output_settings_reply(frame: XbusFrame) -> int:
    """The u32 output settings from the reply to a settings request."""
    return struct.unpack(">I", _expect(frame, MID.SET_OUTPUT_SETTINGS_ACK, 4, "output settings reply"))[0]


def decode_error(frame: XbusFrame) -> int:
    """Error code of an Error (0x42) message."""
    if frame.mid != MID.ERROR:
        raise DecodeError(f"Xbus Error: expected MID 0x42, got 0x{frame.mid:02X}")
    data = frame.data
    if len(data) < 1:
        raise DecodeError("Xbus Error: no error code")
    return data[0]
