"""The tab-separated text export of Xsens MT Manager, read into :class:`limbkit.devices.phone.SensorExport`."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from limbkit.devices import phone
from limbkit.devices.errors import DecodeError
from limbkit.devices.exported_text import parse_number, read_text
from limbkit.devices.xsens.mtdata import COUNTER_MODULUS, unwrap_counter

_MTM_GROUPS = {
    "acc": (("Acc_X", "Acc_Y", "Acc_Z"), "m/s^2"),
    "gyr": (("Gyr_X", "Gyr_Y", "Gyr_Z"), "rad/s"),
    "mag": (("Mag_X", "Mag_Y", "Mag_Z"), "a.u. (normalised to the earth field)"),
    "ori": (("Quat_w", "Quat_x", "Quat_y", "Quat_z"), "1"),
    "euler": (("Roll", "Pitch", "Yaw"), "deg"),
}
_MTM_FRAME = {
    "acc": "xsens-sensor",
    "gyr": "xsens-sensor",
    "mag": "xsens-sensor",
    "ori": "R_GS sensor to Xsens global (NWU for the MTx)",
    "euler": "Z-Y'-X'' (roll, pitch, yaw), Xsens global",
}


def read_mtmanager_txt(path, *, fs_hz: float | None = None):
    """Read an Xsens MT Manager text export (see :func:`parse_mtmanager_text`)."""
    return parse_mtmanager_text(read_text(Path(path)), str(path), fs_hz=fs_hz)


def parse_mtmanager_text(text: str, source: str = "<mt manager export>", *, fs_hz: float | None = None):
    """Parse the text of an Xsens MT Manager export.

    The file has ``// key: value`` header lines (start time, sample rate, scenario, firmware), then a
    tab-separated header naming the columns (``Counter Acc_X .. Gyr_X .. Mag_X .. Quat_w .. Quat_z``, and
    optionally ``Roll Pitch Yaw``, ``Latitude`` ...), then one row per sample.

    Parameters
    ----------
    text : str
    source : str
        Name used in error messages and in the streams.
    fs_hz : float, optional
        Sample rate; by default read from the ``// Sample rate: 50.0Hz`` header line.

    Returns
    -------
    limbkit.devices.phone.SensorExport
        Streams ``acc`` (m/s^2), ``gyr`` (rad/s), ``mag`` (normalised), ``ori`` (scalar-first quaternion,
        sensor to global), ``euler`` (deg) -- those present -- with ``time_s`` from the unwrapped counter
        divided by the sample rate (gaps in the counter stay gaps in time). ``meta`` holds the header values,
        the unwrapped ``counter`` and any other numeric columns under ``"columns"``.

    Raises
    ------
    DecodeError
        No column header, no sample rate, a row with the wrong number of fields or a non-numeric value
        (the message names the line), a counter that is not a non-negative integer.
    """
    header: dict[str, str] = {}
    columns: list[str] | None = None
    rows: list[list[float]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("//"):
            key, sep, value = stripped[2:].partition(":")
            if sep:
                header[key.strip()] = value.strip()
            continue
        fields = line.split("\t")
        while fields and not fields[-1].strip():
            fields.pop()  # MT Manager ends every line with a tab
        if columns is None:
            columns = [name.strip() for name in fields]
            if len(set(columns)) != len(columns):
                raise DecodeError(f"{source}:{lineno}: repeated column names in the header")
            continue
        if len(fields) != len(columns):
            raise DecodeError(f"{source}:{lineno}: {len(fields)} fields, the header names {len(columns)}")
        rows.append(
            [parse_number(value, f"{source}:{lineno}, column {columns[k]!r}") for k, value in enumerate(fields)]
        )
    if columns is None:
        raise DecodeError(f"{source}: no column header line found")
    if fs_hz is None:
        match = re.fullmatch(r"([0-9]+(?:\.[0-9]*)?)\s*Hz", header.get("Sample rate", ""))
        if not match:
            raise DecodeError(f"{source}: no '// Sample rate: ...Hz' header line; pass fs_hz")
        fs_hz = float(match.group(1))
    if not fs_hz > 0 or fs_hz == float("inf"):
        raise DecodeError(f"{source}: sample rate {fs_hz} Hz is not a positive number")
    table = np.array(rows, dtype=float).reshape(len(rows), len(columns))
    index = {name: k for k, name in enumerate(columns)}
    counter_name = next((n for n in ("Counter", "PacketCounter") if n in index), None)
    if counter_name is not None:
        raw_counter = table[:, index[counter_name]]
        whole = np.isfinite(raw_counter) & (raw_counter >= 0) & (raw_counter == np.round(raw_counter))
        if not np.all(whole):
            raise DecodeError(f"{source}: column {counter_name!r} holds values that are not non-negative integers")
        counter = np.array(unwrap_counter(int(v) % COUNTER_MODULUS for v in raw_counter), dtype=np.int64)
        time_s = (counter - (counter[0] if len(counter) else 0)) / fs_hz
    else:
        counter = None
        time_s = np.arange(len(rows)) / fs_hz
    streams = {}
    used: set[str | None] = {counter_name}
    for kind, (names, units) in _MTM_GROUPS.items():
        if all(name in index for name in names):
            components = ("roll", "pitch", "yaw") if kind == "euler" else tuple(n.split("_")[-1].lower() for n in names)
            streams[kind] = phone.SensorStream(
                name=kind,
                kind=kind,
                time_s=time_s,
                values=table[:, [index[name] for name in names]],
                components=components,
                units=units,
                frame=_MTM_FRAME[kind],
                source=source,
            )
            used.update(names)
    if not streams:
        raise DecodeError(f"{source}: none of the Acc_/Gyr_/Mag_/Quat_ column groups is present ({columns[:20]})")
    other = {name: table[:, k] for name, k in index.items() if name not in used}
    meta = {"format": "xsens-mtmanager-txt", "header": header, "fs_hz": fs_hz, "counter": counter, "columns": other}
    return phone.SensorExport(streams=streams, meta=meta, source=source)
