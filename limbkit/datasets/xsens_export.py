"""Xsens MT Manager text exports loaded into a :class:`~limbkit.recording.Recording` (:func:`load_mtmanager`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from limbkit.devices import xsens
from limbkit.devices.errors import DecodeError
from limbkit.recording import Recording


def load_mtmanager(path: Path | str, *, fs_hz: float | None = None):
    """An Xsens MT Manager text export as a :class:`~limbkit.recording.Recording` (tracksys ``xsens``).

    Channels ``imu_acc_*`` (m/s^2), ``imu_gyr_*`` (rad/s), ``imu_mag_*`` (normalised to the earth field: units
    ``n/a``, raw unit ``a.u.``) and ``imu_ori_*`` (the Xsens on-board orientation, sensor to the Xsens global frame:
    x magnetic north, z up, i.e. NWU) -- those the file has -- on the time base of the unwrapped sample counter
    divided by the sample rate (read from the header unless ``fs_hz`` is given).

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        The file is not an MT Manager export or a line is malformed (the message names the line).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"MT Manager export not found: {path}")
    try:
        export = xsens.read_mtmanager_txt(path, fs_hz=fs_hz)
    except DecodeError as exc:
        raise ValueError(str(exc)) from None
    arrays, units, raw_units, frames_of = {}, {}, {}, {}
    for kind, unit in (("acc", "m/s^2"), ("gyr", "rad/s"), ("mag", "n/a"), ("ori", "n/a")):
        if kind in export:
            arrays[("imu", kind)] = np.asarray(export[kind].values, dtype=float)
            units[kind] = unit
            raw_units[kind] = "a.u." if kind == "mag" else "n/a"
            frames_of[kind] = "global" if kind == "ori" else "local"
    if not arrays:
        raise ValueError(f"{path}: no acc/gyr/mag/ori columns")
    time_s = np.asarray(next(iter(export.streams.values())).time_s, dtype=float)
    meta = {
        "limbkit": {
            "synthetic": False,
            "dataset": "xsens-mtmanager",
            "source": path.name,
            "header": export.meta.get("header", {}),
        }
    }
    return Recording.from_arrays(
        "xsens",
        export.meta["fs_hz"],
        time_s,
        arrays,
        units=units,
        raw_units=raw_units,
        reference_frame=frames_of,
        meta=meta,
    )
