"""The Configuration (0x0D) reply: 98 bytes of master settings, then a 20-byte block per MT."""

from __future__ import annotations

import struct
from dataclasses import dataclass

from limbkit.devices.errors import DecodeError
from limbkit.devices.xsens.mtdata import MTDataLayout, mtdata_layout


@dataclass(frozen=True)
class DeviceConfiguration:
    """Per-MT block of the Configuration message: id, MTData length, output mode and settings."""

    device_id: int
    data_length: int
    output_mode: int
    output_settings: int


@dataclass(frozen=True)
class Configuration:
    """Configuration (0x0D) reply: 98 bytes of master settings, then 20 bytes per MT."""

    master_device_id: int
    sample_period: int
    output_skip_factor: int
    syncin_mode: int
    syncin_skip_factor: int
    syncin_offset: int
    date: bytes
    time: bytes
    devices: tuple[DeviceConfiguration, ...]

    def layouts(self) -> list[MTDataLayout]:
        """MTData layout of each MT (as a direct connection would send it)."""
        return [mtdata_layout(d.output_mode, d.output_settings) for d in self.devices]


_CONFIG_MASTER = struct.Struct(">IHHHHI8s8s64xH")
_CONFIG_DEVICE = struct.Struct(">IHHI8x")


def decode_configuration(data: bytes) -> Configuration:
    """Decode the data of a Configuration (0x0D) message.

    Raises
    ------
    DecodeError
        A length other than 98 + 20 * (number of devices).
    """
    data = bytes(data)
    if len(data) < _CONFIG_MASTER.size:
        raise DecodeError(f"Xbus Configuration: {len(data)} bytes, at least {_CONFIG_MASTER.size} expected")
    device_id, period, skip, syncin_mode, syncin_skip, syncin_offset, date, time, count = _CONFIG_MASTER.unpack_from(
        data
    )
    expected = _CONFIG_MASTER.size + _CONFIG_DEVICE.size * count
    if len(data) != expected:
        raise DecodeError(f"Xbus Configuration: {count} devices need {expected} bytes, got {len(data)}")
    devices = tuple(
        DeviceConfiguration(*_CONFIG_DEVICE.unpack_from(data, _CONFIG_MASTER.size + _CONFIG_DEVICE.size * i))
        for i in range(count)
    )
    return Configuration(
        master_device_id=device_id,
        sample_period=period,
        output_skip_factor=skip,
        syncin_mode=syncin_mode,
        syncin_skip_factor=syncin_skip,
        syncin_offset=syncin_offset,
        date=date,
        time=time,
        devices=devices,
    )


def encode_configuration(configuration: Configuration) -> bytes:
    """Data of the Configuration message for ``configuration`` (reserved bytes zero)."""
    c = configuration
    if len(c.date) != 8 or len(c.time) != 8:
        raise ValueError("date and time are 8 bytes each")
    try:
        out = _CONFIG_MASTER.pack(
            c.master_device_id,
            c.sample_period,
            c.output_skip_factor,
            c.syncin_mode,
            c.syncin_skip_factor,
            c.syncin_offset,
            bytes(c.date),
            bytes(c.time),
            len(c.devices),
        )
        for d in c.devices:
            out += _CONFIG_DEVICE.pack(d.device_id, d.data_length, d.output_mode, d.output_settings)
    except struct.error as error:
        raise ValueError(f"configuration field out of range: {error}") from None
    return out
