"""What the Xsens twins put in MTData: one recording sample as the :class:`~limbkit.devices.xsens.MTDataSample` a
layout carries, with the twin's conventions for temperature and raw ADC counts.
"""

from __future__ import annotations

import numpy as np

from limbkit import frames
from limbkit.devices import xsens

TEMPERATURE_C = 25.0
"""Temperature the twin reports: the simulated session's (limbkit.sim.sensors reference temperature)."""

RAW_STEPS = {
    "acc": 100.0 / 65536.0,  # m/s^2 per count: +-50 m/s^2 full scale (MTx 5 g accelerometer)
    "gyr": np.deg2rad(2400.0) / 65536.0,  # rad/s per count: +-1200 deg/s full scale
    "mag": 4.0 / 65536.0,  # normalised field units per count: +-2
    "temp": 1.0 / 16.0,  # deg C per count
}
"""Twin convention for raw mode (0x4000): value per ADC count around the mid-scale count 32768."""


def mtdata_sample(layout: xsens.MTDataLayout, values: dict, counter: int | None) -> xsens.MTDataSample:
    """The MTDataSample ``layout`` carries for one recording sample (``values``: kind -> tuple, as
    :func:`~limbkit.devices.twins.source.sample_at` gives it); ``counter`` fills the sample counter field.
    """
    fields = {name for name, _, _ in layout.fields}
    out: dict = {}
    if "raw_acc" in fields:
        for kind, name in (("acc", "raw_acc"), ("gyr", "raw_gyr"), ("mag", "raw_mag")):
            out[name] = tuple(_raw_count(v, RAW_STEPS[kind]) for v in values[kind])
        out["raw_temperature"] = _raw_count(TEMPERATURE_C, RAW_STEPS["temp"])
    if "temperature_c" in fields:
        out["temperature_c"] = TEMPERATURE_C
    for kind, name in (("acc", "acc_mps2"), ("gyr", "gyr_rad_s"), ("mag", "mag")):
        if name in fields:
            out[name] = tuple(float(v) for v in values[kind])
    q = values["ori"]
    if "quaternion" in fields:
        out["quaternion"] = tuple(float(v) for v in q)
    if "euler_deg" in fields or "matrix" in fields:
        if "euler_deg" in fields:
            yaw, pitch, roll = np.rad2deg(frames.quat_to_euler_zyx(np.asarray(q, dtype=float)))
            out["euler_deg"] = (float(roll), float(pitch), float(yaw))
        if "matrix" in fields:
            out["matrix"] = tuple(float(v) for v in frames.quat_to_matrix(np.asarray(q, dtype=float)).ravel())
    if "sample_counter" in fields:
        out["sample_counter"] = counter
    return xsens.MTDataSample(**out)


def _raw_count(value: float, step: float) -> int:
    return int(min(max(32768 + round(value / step), 0), 65535))
