"""Xsens MTx (Xbus protocol): framing, configuration messages, MTData, a stream parser, MT Manager exports.

Pure functions and one incremental parser; the only I/O is reading an export file the caller names. Every name
below is importable from this package (``from limbkit.devices import xsens; xsens.decode_mtdata(...)``):

* :mod:`~limbkit.devices.xsens.framing`: :func:`encode_frame` / :func:`decode_frame` for
  ``FA BID MID LEN [LENH LENL] DATA CS``, with the extended length (LEN = 0xFF then a 2-byte big-endian length)
  and the checksum (sum of BID..CS = 0 mod 256).
* :mod:`~limbkit.devices.xsens.stream_parser`: :class:`XbusStreamParser`: feed it bytes as they arrive, get
  complete frames; it resynchronises after garbage or a bad checksum and counts what it skipped.
* :mod:`~limbkit.devices.xsens.messages`: configuration and mode messages (GoToConfig, GoToMeasurement,
  SetOutputMode, SetOutputSettings, SetPeriod, ReqDID, ...): one builder per message, and decoders for the
  replies; :mod:`~limbkit.devices.xsens.configuration`: the 0x0D Configuration reply.
* :mod:`~limbkit.devices.xsens.mtdata`: legacy MTData (0x32) for every output mode and settings an MTx
  supports: raw ADC counts, calibrated data, quaternion / Euler / matrix orientation, in float32, 12.20 or 16.32
  fixed point or float64, with the 16-bit sample counter (see :func:`unwrap_counter` for its wrap-around), for
  a single MT or an Xbus Master carrying several.
* :mod:`~limbkit.devices.xsens.mtdata2`: MTData2 (0x36, Mark IV devices such as the MTi-300 of the public
  captures): split into (data id, payload) items.
* :mod:`~limbkit.devices.xsens.mtmanager`: :func:`read_mtmanager_txt`, the tab-separated text export of Xsens
  MT Manager.

All multi-byte values are big-endian. The layouts follow the PROTOCOLS design note, section 3 (ethz
``mtdevice.py``, the Xsens CMT code in MRPT, einride/xsens-go captures).

Frames
------
The sensor frame S is fixed to the housing; the MTx global frame is North-West-Up (x magnetic north, y west,
z up), the same as limbkit's. Quaternions are scalar first and rotate S to G (``v_G = R_GS v_S``), which is
limbkit's convention, so MTx orientation needs no conversion. Euler angles arrive as (roll, pitch, yaw) in
degrees of the Z-Y'-X'' sequence. The matrix arrives as nine values a..i; :attr:`MTDataSample.matrix` keeps the
wire order, and whether Xsens means rows or columns is unverified on hardware (see the design note).
"""

from __future__ import annotations

from limbkit import device_facts
from limbkit.devices.errors import DecodeError
from limbkit.devices.xsens.configuration import (
    Configuration,
    DeviceConfiguration,
    decode_configuration,
    encode_configuration,
)
from limbkit.devices.xsens.framing import (
    BID_MASTER,
    EXTENDED_LENGTH,
    MAX_DATA_LENGTH,
    MAX_SHORT_LENGTH,
    PREAMBLE,
    XbusFrame,
    checksum,
    decode_frame,
    encode_frame,
)
from limbkit.devices.xsens.messages import (
    BAUDRATE_CODES,
    DEFAULT_PERIOD,
    MID,
    PERIOD_CLOCK_HZ,
    ResetMethod,
    acknowledge,
    decode_device_id,
    decode_error,
    decode_firmware_rev,
    decode_output_settings_reply,
    decode_product_code,
    decode_u16_reply,
    device_type,
    go_to_config,
    go_to_measurement,
    is_ack,
    period_for_rate,
    rate_for_period,
    req_baudrate,
    req_configuration,
    req_data,
    req_data_length,
    req_device_id,
    req_firmware_rev,
    req_output_mode,
    req_output_settings,
    req_output_skip_factor,
    req_period,
    req_product_code,
    reset,
    reset_orientation,
    set_baudrate,
    set_error_mode,
    set_output_configuration_legacy,
    set_output_mode,
    set_output_settings,
    set_output_skip_factor,
    set_period,
    wake_up_ack,
)
from limbkit.devices.xsens.mtdata import (
    COUNTER_MODULUS,
    FIXED_1220,
    FIXED_1632,
    FLOAT32,
    FLOAT64,
    MODE_AUXILIARY,
    MODE_CALIBRATED,
    MODE_ORIENTATION,
    MODE_POSITION,
    MODE_RAW,
    MODE_RAW_GPS,
    MODE_STATUS,
    MODE_TEMP,
    MODE_VELOCITY,
    RAW_GPS_LENGTH,
    REAL_SIZE,
    SETTINGS_EULER,
    SETTINGS_FIXED_1220,
    SETTINGS_FIXED_1632,
    SETTINGS_FLOAT32,
    SETTINGS_FLOAT64,
    SETTINGS_FORMAT_MASK,
    SETTINGS_MATRIX,
    SETTINGS_NED,
    SETTINGS_NO_ACC,
    SETTINGS_NO_AIN1,
    SETTINGS_NO_AIN2,
    SETTINGS_NO_GYR,
    SETTINGS_NO_MAG,
    SETTINGS_ORIENTATION_MASK,
    SETTINGS_QUATERNION,
    SETTINGS_SAMPLE_COUNTER,
    SETTINGS_TIMESTAMP_MASK,
    MasterMTData,
    MTDataLayout,
    MTDataSample,
    decode_master_mtdata,
    decode_mtdata,
    decode_mtdata_frame,
    decode_real,
    encode_master_mtdata,
    encode_mtdata,
    encode_real,
    missed_samples,
    mtdata_layout,
    unwrap_counter,
)
from limbkit.devices.xsens.mtdata2 import (
    MTDATA2_PACKET_COUNTER,
    MTData2Item,
    decode_mtdata2,
    encode_mtdata2,
)
from limbkit.devices.xsens.mtmanager import (
    parse_mtmanager_text,
    read_mtmanager_txt,
)
from limbkit.devices.xsens.stream_parser import (
    XbusStreamParser,
    split_frames,
)

CHANNEL_DESCRIPTIONS = device_facts.XSENS_CHANNEL_DESCRIPTIONS


__all__ = [
    "BAUDRATE_CODES",
    "BID_MASTER",
    "Configuration",
    "DeviceConfiguration",
    "FIXED_1220",
    "FIXED_1632",
    "FLOAT32",
    "FLOAT64",
    "MID",
    "MTData2Item",
    "MTDataLayout",
    "MTDataSample",
    "MasterMTData",
    "ResetMethod",
    "XbusFrame",
    "XbusStreamParser",
    "acknowledge",
    "checksum",
    "decode_configuration",
    "decode_device_id",
    "decode_error",
    "decode_firmware_rev",
    "decode_frame",
    "decode_master_mtdata",
    "decode_mtdata",
    "decode_mtdata2",
    "decode_mtdata_frame",
    "decode_output_settings_reply",
    "decode_product_code",
    "decode_real",
    "decode_u16_reply",
    "device_type",
    "encode_configuration",
    "encode_frame",
    "encode_master_mtdata",
    "encode_mtdata",
    "encode_mtdata2",
    "encode_real",
    "go_to_config",
    "go_to_measurement",
    "is_ack",
    "missed_samples",
    "mtdata_layout",
    "parse_mtmanager_text",
    "period_for_rate",
    "rate_for_period",
    "read_mtmanager_txt",
    "req_baudrate",
    "req_configuration",
    "req_data",
    "req_data_length",
    "req_device_id",
    "req_firmware_rev",
    "req_output_mode",
    "req_output_settings",
    "req_output_skip_factor",
    "req_period",
    "req_product_code",
    "reset",
    "reset_orientation",
    "set_baudrate",
    "set_error_mode",
    "set_output_configuration_legacy",
    "set_output_mode",
    "set_output_settings",
    "set_output_skip_factor",
    "set_period",
    "split_frames",
    "unwrap_counter",
    "wake_up_ack",
    # constants and the error type, re-exported from the modules above
    "CHANNEL_DESCRIPTIONS",
    "COUNTER_MODULUS",
    "DEFAULT_PERIOD",
    "DecodeError",
    "EXTENDED_LENGTH",
    "MAX_DATA_LENGTH",
    "MAX_SHORT_LENGTH",
    "MODE_AUXILIARY",
    "MODE_CALIBRATED",
    "MODE_ORIENTATION",
    "MODE_POSITION",
    "MODE_RAW",
    "MODE_RAW_GPS",
    "MODE_STATUS",
    "MODE_TEMP",
    "MODE_VELOCITY",
    "MTDATA2_PACKET_COUNTER",
    "PERIOD_CLOCK_HZ",
    "PREAMBLE",
    "RAW_GPS_LENGTH",
    "REAL_SIZE",
    "SETTINGS_EULER",
    "SETTINGS_FIXED_1220",
    "SETTINGS_FIXED_1632",
    "SETTINGS_FLOAT32",
    "SETTINGS_FLOAT64",
    "SETTINGS_FORMAT_MASK",
    "SETTINGS_MATRIX",
    "SETTINGS_NED",
    "SETTINGS_NO_ACC",
    "SETTINGS_NO_AIN1",
    "SETTINGS_NO_AIN2",
    "SETTINGS_NO_GYR",
    "SETTINGS_NO_MAG",
    "SETTINGS_ORIENTATION_MASK",
    "SETTINGS_QUATERNION",
    "SETTINGS_SAMPLE_COUNTER",
    "SETTINGS_TIMESTAMP_MASK",
]
