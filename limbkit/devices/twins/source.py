"""What the device twins play: a simulated raw recording of one unit (labelled synthetic, like all sim output).

The twins of :mod:`limbkit.devices.twins` turn the samples of :func:`twin_recording` into the bytes the real
device would send. The motion is the simulated six-position calibration session (rest, the six faces up,
minimum-jerk turns between them; 92 s), so a recording made from a twin goes through ``limbkit calibrate`` like
one from the bench. A twin asked to run longer than the session starts it again (see :func:`sample_at`).
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

TWIN_TASK = "sixpos"
TWIN_DEVICES = ("mtx", "psmove", "wiimote")


@lru_cache(maxsize=8)
def twin_recording(device: str, tracksys: str | None = None, seed: int = 0):
    """The simulated raw :class:`~limbkit.recording.Recording` a twin of ``device`` plays.

    One unit of its kind streams alone, so it runs at the device's single-unit rate (PS Move 60 Hz, Wii Remote
    100 Hz, MTx 100 Hz; :func:`limbkit.sim.sensors.sample_rate_hz`). Cached: several twins of a test share it.
    Treat the returned object as read-only.
    """
    from limbkit.sim import experiments
    from limbkit.sim.site import DEFAULT_SITE, site_field

    if device not in TWIN_DEVICES:
        raise ValueError(f"no twin for device '{device}'; twins exist for {TWIN_DEVICES}")
    tracksys = tracksys or f"{device}1"
    protocol = experiments.protocol(TWIN_TASK)
    mount = experiments.Mount(tracksys, device)
    alone = dataclasses.replace(protocol, mounts=(mount,))
    plan = alone.plan()
    return experiments.simulate_device_recording(alone, mount, plan, site_field(DEFAULT_SITE), seed)


def sample_at(recording, index: int) -> dict:
    """Sample ``index`` (counting on past the end: the session repeats) as ``kind -> tuple`` of its values."""
    row = recording.samples.iloc[index % recording.n_samples]
    values: dict[str, list] = {}
    for name, value in row.items():
        kind = name.split("_")[1]
        values.setdefault(kind, []).append(value.item() if hasattr(value, "item") else value)
    return {kind: tuple(v) for kind, v in values.items()}


__all__ = ["twin_recording", "sample_at", "TWIN_TASK", "TWIN_DEVICES"]
