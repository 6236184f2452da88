"""One MT's part of a reader sample: the output modes a recording can hold, the channels they give and the
channel values of a decoded MTData sample.
"""

from __future__ import annotations

from limbkit import device_facts
from limbkit.devices import xsens
from limbkit.devices.errors import DecodeError
from limbkit.devices.reader import ChannelSpec

# Units and frames of the simulated MTx dataset (limbkit.sim.sensors._simulate_mtx); one description text for both
_ACC = ChannelSpec("acc", 3, "m/s^2", "n/a", "local", device_facts.XSENS_CHANNEL_DESCRIPTIONS["acc"], False)
_GYR = ChannelSpec("gyr", 3, "rad/s", "n/a", "local", device_facts.XSENS_CHANNEL_DESCRIPTIONS["gyr"], False)
_MAG = ChannelSpec("mag", 3, "n/a", "a.u.", "local", device_facts.XSENS_CHANNEL_DESCRIPTIONS["mag"], False)
_ORI = ChannelSpec("ori", 4, "n/a", "n/a", "global", device_facts.XSENS_CHANNEL_DESCRIPTIONS["ori"], False)
_TEMP = ChannelSpec("temp", 1, "oC", "n/a", "n/a", "internal temperature of the MTx", False)
_RAW_ACC = ChannelSpec("acc", 3, "n/a", "count", "local", "raw accelerometer ADC output, unsigned 16-bit", True)
_RAW_GYR = ChannelSpec("gyr", 3, "n/a", "count", "local", "raw gyroscope ADC output, unsigned 16-bit", True)
_RAW_MAG = ChannelSpec("mag", 3, "n/a", "count", "local", "raw magnetometer ADC output, unsigned 16-bit", True)
_RAW_TEMP = ChannelSpec("temp", 1, "n/a", "count", "n/a", "raw temperature sensor ADC output, unsigned 16-bit", True)
COUNTER_CHANNEL = ChannelSpec(
    "counter", 1, "n/a", "count", "n/a", "MTx sample counter as sent (one count per sample, wraps at 65536)", True
)
MASTER_COUNTER_CHANNEL = ChannelSpec(
    "counter",
    1,
    "n/a",
    "count",
    "n/a",
    "Xbus Master sample counter as sent (one count per sample of all its MTx, wraps at 65536)",
    True,
)

_SUPPORTED_MODE_BITS = xsens.MODE_TEMP | xsens.MODE_CALIBRATED | xsens.MODE_ORIENTATION


def checked_layout(output_mode: int, output_settings: int, who: str) -> xsens.MTDataLayout:
    """The MTData layout of an output mode and settings a recording can hold; ValueError naming ``who``."""
    try:
        layout = xsens.mtdata_layout(output_mode, output_settings)
    except DecodeError as error:
        raise ValueError(f"{who}: {error}") from None
    if output_mode & xsens.MODE_RAW:
        if output_mode != xsens.MODE_RAW:
            raise ValueError(
                f"{who}: output mode 0x{output_mode:04X}: raw mode is supported alone "
                "(0x4000); raw GPS is an MTi-G output"
            )
        return layout
    if output_mode & ~_SUPPORTED_MODE_BITS:
        raise ValueError(
            f"{who}: output mode 0x{output_mode:04X} has bits 0x{output_mode & ~_SUPPORTED_MODE_BITS:04X} "
            "(auxiliary, position, velocity, status) that an MTx recording does not carry; use temperature "
            "0x0001, calibrated 0x0002, orientation 0x0004 or raw 0x4000"
        )
    if (
        output_mode & xsens.MODE_ORIENTATION
        and output_settings & xsens.SETTINGS_ORIENTATION_MASK != xsens.SETTINGS_QUATERNION
    ):
        raise ValueError(
            f"{who}: output settings 0x{output_settings:08X} ask for Euler angles or a "
            "matrix; the 'ori' channel is a quaternion, so use quaternion output (bits 3:2 = 00)"
        )
    if output_settings & xsens.SETTINGS_NED:
        raise ValueError(
            f"{who}: output settings 0x{output_settings:08X} ask for NED output; the "
            "recording's global frame is NWU (MTx default), so clear bit 31"
        )
    if not any(name in ("acc_mps2", "gyr_rad_s", "mag", "quaternion", "temperature_c") for name, _, _ in layout.fields):
        raise ValueError(
            f"{who}: output mode 0x{output_mode:04X} / settings 0x{output_settings:08X} give no sensor data"
        )
    return layout


def sensor_channels(layout: xsens.MTDataLayout) -> list[ChannelSpec]:
    """One MT's sensor channels in file order (acc, gyr, mag, ori, temp: those the layout holds; no counter)."""
    if layout.output_mode & xsens.MODE_RAW:
        return [_RAW_ACC, _RAW_GYR, _RAW_MAG, _RAW_TEMP]
    present = {name for name, _, _ in layout.fields}
    return [
        spec
        for name, spec in (
            ("acc_mps2", _ACC),
            ("gyr_rad_s", _GYR),
            ("mag", _MAG),
            ("quaternion", _ORI),
            ("temperature_c", _TEMP),
        )
        if name in present
    ]


def sensor_values(sample: xsens.MTDataSample, raw: bool, prefix: str = "") -> dict:
    """One MT's values as ``prefix + kind -> tuple`` (the keys of :func:`sensor_channels`; no counter)."""
    values: dict[str, tuple] = {}
    if raw:
        # the raw output mode always carries the three raw vectors and the raw temperature
        assert sample.raw_acc is not None and sample.raw_gyr is not None and sample.raw_mag is not None
        values = {
            "acc": tuple(sample.raw_acc),
            "gyr": tuple(sample.raw_gyr),
            "mag": tuple(sample.raw_mag),
            "temp": (sample.raw_temperature,),
        }
    else:
        for name, kind in (("acc_mps2", "acc"), ("gyr_rad_s", "gyr"), ("mag", "mag"), ("quaternion", "ori")):
            value = getattr(sample, name)
            if value is not None:
                values[kind] = tuple(value)
        if sample.temperature_c is not None:
            values["temp"] = (sample.temperature_c,)
    return {prefix + kind: value for kind, value in values.items()} if prefix else values
