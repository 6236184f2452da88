"""Smartphone sensor files: Sensor Logger, phyphox, HyperIMU and the tyrex Android text format.

Every importer returns a :class:`SensorExport`: a dict of :class:`SensorStream` (time in seconds, an
``(N, k)`` array of values, their components, units and frame) plus the file's metadata. A later step turns
streams into Recordings. Nothing is ever unpickled or evaluated: files are read as text and parsed as numbers.

Units are SI as Android defines them (m/s^2, rad/s, uT) unless a stream says otherwise. Stream kinds:
``acc`` specific force including gravity, ``lin_acc`` acceleration without gravity, ``gravity``, ``gyr``,
``mag``, ``gyr_uncal`` / ``mag_uncal`` (uncalibrated, with the estimated bias under ``extra["bias"]`` when the
file has it), ``ori`` a unit quaternion (w, x, y, z).

Frames
------
Android's device frame: x to the right of the screen, y up along the screen, z out of the screen; a phone
lying face up reads +9.81 m/s^2 on z; rates are positive counter-clockwise (right-hand rule). Android's
rotation vector rotates the device frame into East-North-Up; limbkit's global frame is North-West-Up
(:data:`limbkit.frames.NWU_FROM_ENU` converts). Sensor Logger files from iOS are converted to the Android
convention (iOS accelerations have the opposite sign) unless the export says "Standardise Units & Frames" was
on, in which case they already follow it.

Zip archives (Sensor Logger) are read member by member in memory, never extracted; an archive with an
absolute or ``..`` member path, a link, an encrypted member, too many members, or members that decompress
beyond :class:`ArchiveLimits` is refused with :class:`~limbkit.devices.errors.DecodeError`
(:mod:`limbkit.devices.archive_safety`). Text and numbers are read by :mod:`limbkit.devices.exported_text`.

The Xsens MT Manager text export is read by :func:`limbkit.devices.xsens.read_mtmanager_txt` into the same
types.
"""

from __future__ import annotations

import configparser
import contextlib
import csv
import io
import os
import re
import zipfile
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

import numpy as np

from limbkit.devices.archive_safety import ArchiveLimits, check_member_name, read_member, safe_zip_members
from limbkit.devices.errors import DecodeError
from limbkit.devices.exported_text import parse_number, read_text
from limbkit.frames import GRAVITY_MPS2 as STANDARD_GRAVITY_MPS2  # iOS exports accelerations in g

ANDROID_DEVICE_FRAME = "android-device: x right, y up the screen, z out of the screen"
ENU_FROM_ANDROID_DEVICE = "R_GS android-device to East-North-Up"


@dataclass(frozen=True, eq=False)
class SensorStream:
    """One sensor's samples from an exported file.

    Attributes
    ----------
    name : str
        Stream name in its :class:`SensorExport` (usually the kind).
    kind : str
        ``acc``, ``lin_acc``, ``gravity``, ``gyr``, ``mag``, ``gyr_uncal``, ``mag_uncal``, ``ori``, ...
    time_s : ndarray, shape (N,)
        Sample times in seconds (the file's own time base; see ``source`` / the export's meta).
    values : ndarray, shape (N, k)
    components : tuple of str
        Names of the k columns, e.g. ``("x", "y", "z")`` or ``("w", "x", "y", "z")``.
    units : str
        ``m/s^2``, ``rad/s``, ``uT``, ``1`` (quaternion), ...
    frame : str
        The frame the values are expressed in.
    source : str
        File (and archive member) the stream came from.
    extra : dict of ndarray
        Further per-sample columns (bias estimates, epoch times, accuracies).
    """

    name: str
    kind: str
    time_s: np.ndarray
    values: np.ndarray
    components: tuple[str, ...]
    units: str
    frame: str
    source: str
    extra: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.time_s)

    @property
    def rate_hz(self) -> float:
        """Median sample rate (NaN with fewer than two samples)."""
        if len(self.time_s) < 2:
            return float("nan")
        return float(1.0 / np.median(np.diff(self.time_s)))


@dataclass(frozen=True, eq=False)
class SensorExport:
    """The streams of one exported recording, and its metadata."""

    streams: dict[str, SensorStream]
    meta: dict
    source: str

    def __getitem__(self, name: str) -> SensorStream:
        try:
            return self.streams[name]
        except KeyError:
            raise KeyError(f"{self.source} has no stream {name!r}; it has {sorted(self.streams)}") from None

    def __contains__(self, name: str) -> bool:
        return name in self.streams


def _stream(name, kind, time_s, values, components, units, frame, source, extra=None) -> SensorStream:
    return SensorStream(
        name=name,
        kind=kind,
        time_s=np.asarray(time_s, dtype=float),
        values=np.asarray(values, dtype=float),
        components=tuple(components),
        units=units,
        frame=frame,
        source=source,
        extra=dict(extra or {}),
    )


def _quaternion_wxyz_from_vector(xyz_w: np.ndarray) -> np.ndarray:
    """Android rotation-vector values (x, y, z[, w]) as scalar-first quaternions; w from the norm if absent."""
    xyz = xyz_w[:, :3]
    w = xyz_w[:, 3] if xyz_w.shape[1] >= 4 else np.sqrt(np.clip(1.0 - np.sum(xyz**2, axis=1), 0.0, None))
    return np.column_stack([w, xyz])


# ----------------------------------------------------------------------------------------------------------
# CSV helpers
# ----------------------------------------------------------------------------------------------------------


def _csv_rows(text: str, source: str, delimiters: str = ",\t;") -> tuple[list[str], list[list[str]], str]:
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise DecodeError(f"{source}: empty file or empty header line")
    first = lines[0]
    counts = {d: first.count(d) for d in delimiters}
    delimiter = max(counts, key=counts.__getitem__)
    if counts[delimiter] == 0:
        delimiter = delimiters[0]
    try:
        rows = list(csv.reader(lines, delimiter=delimiter, quotechar='"', strict=True))
    except csv.Error as error:
        raise DecodeError(f"{source}: malformed CSV ({error})") from None
    header = [name.strip() for name in rows[0]]
    return header, rows[1:], delimiter


def _numeric_columns(
    rows: list[list[str]],
    header: list[str],
    wanted: Sequence[int],
    source: str,
    *,
    decimal_comma: bool = False,
    first_line: int = 2,
) -> np.ndarray:
    out = np.empty((len(rows), len(wanted)), dtype=float)
    for r, row in enumerate(rows):
        if len(row) != len(header):
            raise DecodeError(f"{source}:{r + first_line}: {len(row)} fields, the header names {len(header)}")
        for c, k in enumerate(wanted):
            cell = row[k].strip()
            if decimal_comma:
                cell = cell.replace(",", ".")
            out[r, c] = parse_number(cell, f"{source}:{r + first_line}, column {header[k]!r}") if cell else np.nan
    return out


# ----------------------------------------------------------------------------------------------------------
# Sensor Logger
# ----------------------------------------------------------------------------------------------------------

# file stem -> (stream name, units, whether iOS reports it with the opposite sign, whether iOS reports it in g)
_SENSOR_LOGGER = {
    "TotalAcceleration": ("acc", "m/s^2", False, False),
    "Accelerometer": ("lin_acc", "m/s^2", True, False),
    "AccelerometerUncalibrated": ("acc_uncal", "m/s^2", True, True),
    "Gravity": ("gravity", "m/s^2", True, False),
    "Gyroscope": ("gyr", "rad/s", False, False),
    "GyroscopeUncalibrated": ("gyr_uncal", "rad/s", False, False),
    "Magnetometer": ("mag", "uT", False, False),
    "MagnetometerUncalibrated": ("mag_uncal", "uT", False, False),
    "Orientation": ("ori", "1", False, False),
}


def _truthy(value: str) -> bool:
    return value.strip().lower() in ("1", "true", "yes", "on")


def _sensor_logger_metadata(text: str, source: str) -> dict[str, str]:
    header, rows, _ = _csv_rows(text, source, ",")
    if not rows:
        return {}
    return {name: (rows[0][k] if k < len(rows[0]) else "") for k, name in enumerate(header)}


def parse_sensor_logger_csv(
    text: str, stem: str, source: str, *, platform: str = "android", standardised: bool = False
) -> SensorStream:
    """Parse one Sensor Logger per-sensor CSV (``time,seconds_elapsed,z,y,x`` or the Orientation columns).

    Columns are found by name. ``time`` is UTC epoch nanoseconds (kept in ``extra["time_epoch_ns"]``);
    ``time_s`` is ``seconds_elapsed`` (which may be negative) or, without it, seconds since the first row.
    For ``platform="ios"`` and not ``standardised``, accelerations and gravity are negated (and the
    uncalibrated accelerometer converted from g) to the Android convention.
    """
    if stem not in _SENSOR_LOGGER:
        raise DecodeError(f"{source}: {stem!r} is not a Sensor Logger sensor file this importer reads")
    name, units, ios_negated, ios_in_g = _SENSOR_LOGGER[stem]
    header, rows, _ = _csv_rows(text, source, ",")
    index = {column: k for k, column in enumerate(header)}
    components = ("w", "x", "y", "z") if name == "ori" else ("x", "y", "z")
    columns = ("qw", "qx", "qy", "qz") if name == "ori" else ("x", "y", "z")
    missing = [c for c in columns if c not in index]
    if missing:
        raise DecodeError(f"{source}: missing column(s) {missing}; header is {header}")
    values = _numeric_columns(rows, header, [index[c] for c in columns], source)
    extra: dict[str, np.ndarray] = {}
    if "time" in index:
        epoch_ns = np.empty(len(rows), dtype=np.int64)
        for r, row in enumerate(rows):
            cell = row[index["time"]].strip()
            try:
                if cell.isascii() and cell.lstrip("-").isdigit():
                    epoch_ns[r] = int(cell)
                else:
                    epoch_ns[r] = int(parse_number(cell, f"{source}:{r + 2}, column 'time'"))
            except (ValueError, OverflowError):
                raise DecodeError(f"{source}:{r + 2}, column 'time': {cell[:40]!r} is not epoch nanoseconds") from None
        extra["time_epoch_ns"] = epoch_ns
    if "seconds_elapsed" in index:
        time_s = _numeric_columns(rows, header, [index["seconds_elapsed"]], source)[:, 0]
    elif "time" in index:
        time_s = (extra["time_epoch_ns"] - (extra["time_epoch_ns"][0] if len(rows) else 0)) * 1e-9
    else:
        raise DecodeError(f"{source}: neither a 'seconds_elapsed' nor a 'time' column; header is {header}")
    if name == "ori":
        for angle in ("roll", "pitch", "yaw"):
            if angle in index:
                extra[f"{angle}_rad"] = _numeric_columns(rows, header, [index[angle]], source)[:, 0]
        frame = "Sensor Logger orientation reference (see its COORDINATES.md), not converted"
    else:
        frame = ANDROID_DEVICE_FRAME
    if platform == "ios" and not standardised:
        if ios_in_g:
            values = values * STANDARD_GRAVITY_MPS2
        if ios_negated:
            values = -values
    return _stream(name, name, time_s, values, components, units, frame, source, extra)


def read_sensor_logger(path: str | os.PathLike | BinaryIO, *, limits: ArchiveLimits = ArchiveLimits()) -> SensorExport:  # noqa: B008 (frozen)
    """Read a Sensor Logger export: a zip, or a folder, of per-sensor CSV files.

    Recognised files (by name, in any sub-folder of the zip): ``TotalAcceleration`` (``acc``, with gravity;
    Android), ``Accelerometer`` (``lin_acc``: Sensor Logger's accelerometer excludes gravity on both
    platforms), ``AccelerometerUncalibrated``, ``Gravity``, ``Gyroscope``, ``GyroscopeUncalibrated``,
    ``Magnetometer``, ``MagnetometerUncalibrated``, ``Orientation`` (quaternion), and ``Metadata`` (platform and
    the standardisation flag). Other files are listed in ``meta["ignored"]``.

    Parameters
    ----------
    path : path-like or binary file object
        A ``.zip`` file, an open binary zip, or a folder.
    limits : ArchiveLimits

    Raises
    ------
    DecodeError
        An unsafe or corrupt archive, or a malformed CSV (the message names the member and line).
    """
    members: dict[str, tuple[str, bytes]] = {}
    ignored: list[str] = []
    if not hasattr(path, "read") and Path(path).is_dir():
        label = str(path)
        for child in sorted(Path(path).iterdir()):
            if child.is_file() and child.suffix.lower() == ".csv":
                members[child.stem] = (str(child), child.read_bytes())
            elif child.is_file():
                ignored.append(child.name)
    else:
        label = getattr(path, "name", None) or ("<zip stream>" if hasattr(path, "read") else str(path))
        with contextlib.ExitStack() as opened:
            # a path or an open binary file (anything the folder test above did not take is one of the two)
            handle = opened.enter_context(open(path, "rb")) if isinstance(path, (str, os.PathLike)) else path
            try:
                with zipfile.ZipFile(handle) as archive:
                    for info in safe_zip_members(archive, label, limits):
                        member = check_member_name(info.filename, label)
                        if member.suffix.lower() != ".csv":
                            ignored.append(info.filename)
                            continue
                        if member.stem in members:
                            raise DecodeError(f"{label}: two members are named {member.name!r}")
                        members[member.stem] = (f"{label}!{info.filename}", read_member(archive, info, label))
            except DecodeError:
                raise
            except (
                zipfile.BadZipFile,
                zipfile.LargeZipFile,
                zlib.error,
                EOFError,
                NotImplementedError,
                OSError,
                RuntimeError,
                ValueError,
                KeyError,
                IndexError,
                OverflowError,
            ) as error:
                raise DecodeError(f"{label}: not a readable zip archive ({type(error).__name__}: {error})") from None

    metadata: dict[str, str] = {}
    if "Metadata" in members:
        source, data = members.pop("Metadata")
        metadata = _sensor_logger_metadata(read_text(Path(source), data), source)
    lowered = {key.lower(): value for key, value in metadata.items()}
    platform = lowered.get("platform", "android").strip().lower() or "android"
    standardised = any(_truthy(value) for key, value in lowered.items() if "standardis" in key or "standardiz" in key)
    streams: dict[str, SensorStream] = {}
    for stem, (source, data) in sorted(members.items()):
        if stem not in _SENSOR_LOGGER:
            ignored.append(source)
            continue
        stream = parse_sensor_logger_csv(
            read_text(Path(source), data), stem, source, platform=platform, standardised=standardised
        )
        streams[stream.name] = stream
    if not streams:
        raise DecodeError(f"{label}: no Sensor Logger sensor CSV found (looked for {sorted(_SENSOR_LOGGER)})")
    meta = {
        "format": "sensor-logger",
        "platform": platform,
        "standardised": standardised,
        "converted_to_android_convention": platform == "ios" and not standardised,
        "metadata": metadata,
        "ignored": ignored,
    }
    return SensorExport(streams=streams, meta=meta, source=label)


# ----------------------------------------------------------------------------------------------------------
# phyphox "Raw Data" CSV
# ----------------------------------------------------------------------------------------------------------

_PHYPHOX_COLUMN = re.compile(r"^(?P<quantity>.*?)\s+(?P<axis>[xyz])\s*\((?P<unit>[^)]*)\)$")
_PHYPHOX_QUANTITY = {
    "acceleration": "acc",
    "linear acceleration": "lin_acc",
    "gyroscope": "gyr",
    "magnetic field": "mag",
    "gravity": "gravity",
}
_PHYPHOX_UNIT = {"m/s^2": "m/s^2", "m/s²": "m/s^2", "rad/s": "rad/s", "µt": "uT", "μt": "uT", "ut": "uT"}


def parse_phyphox_csv(text: str, source: str = "<phyphox csv>") -> SensorExport:
    """Parse a phyphox "Raw Data" CSV export.

    Headers look like ``"Time (s)","Acceleration x (m/s^2)",...``; ``Gyroscope x (rad/s)``;
    ``Magnetic Field x (µT)``. Comma, tab or semicolon delimited; a decimal comma is accepted with the tab or
    semicolon variants. A file may hold several sensors, each group starting with its own ``Time (s)``
    column; rows where a group's time is empty are dropped from that group. ``Absolute ...`` columns go to
    ``extra``.
    """
    header, rows, delimiter = _csv_rows(text, source)
    decimal_comma = delimiter != "," and any("," in cell for row in rows[:20] for cell in row)
    groups: list[dict] = []
    for k, column in enumerate(header):
        if re.fullmatch(r"Time\s*\(s\)", column, flags=re.IGNORECASE):
            groups.append({"time": k, "axes": {}, "extra": {}})
            continue
        if not groups:
            raise DecodeError(f"{source}: column {column!r} comes before any 'Time (s)' column")
        match = _PHYPHOX_COLUMN.match(column)
        if match:
            quantity = match.group("quantity").strip().lower()
            unit = _PHYPHOX_UNIT.get(match.group("unit").strip().lower())
            kind = _PHYPHOX_QUANTITY.get(quantity)
            if kind is None or unit is None:
                raise DecodeError(f"{source}: column {column!r} has an unknown quantity or unit")
            group = groups[-1]
            if group.setdefault("kind", kind) != kind or group.setdefault("unit", unit) != unit:
                raise DecodeError(f"{source}: column {column!r} mixes sensors within one time group")
            group["axes"][match.group("axis")] = k
        else:
            groups[-1]["extra"][column] = k
    streams: dict[str, SensorStream] = {}
    for group in groups:
        if "kind" not in group:
            continue
        if sorted(group["axes"]) != ["x", "y", "z"]:
            raise DecodeError(f"{source}: {group['kind']} needs x, y and z columns, found {sorted(group['axes'])}")
        wanted = [group["time"], group["axes"]["x"], group["axes"]["y"], group["axes"]["z"], *group["extra"].values()]
        table = _numeric_columns(rows, header, wanted, source, decimal_comma=decimal_comma)
        keep = ~np.isnan(table[:, 0])
        table = table[keep]
        kind = group["kind"]
        name = kind if kind not in streams else f"{kind}_{len(streams)}"
        extra = {column: table[:, 4 + j] for j, column in enumerate(group["extra"])}
        streams[name] = _stream(
            name, kind, table[:, 0], table[:, 1:4], "xyz", group["unit"], ANDROID_DEVICE_FRAME, source, extra
        )
    if not streams:
        raise DecodeError(f"{source}: no phyphox sensor columns (e.g. 'Acceleration x (m/s^2)') found in {header}")
    return SensorExport(
        streams=streams,
        meta={"format": "phyphox-csv", "delimiter": delimiter, "decimal_comma": decimal_comma},
        source=source,
    )


def read_phyphox_csv(path: str | os.PathLike) -> SensorExport:
    """:func:`parse_phyphox_csv` of a file."""
    return parse_phyphox_csv(read_text(Path(path)), str(path))


# ----------------------------------------------------------------------------------------------------------
# tyrex Android text format
# ----------------------------------------------------------------------------------------------------------

# file -> (stream name, units, value columns after time, name of the extra columns block)
_TYREX = {
    "accelerometer.txt": ("acc", "m/s^2", 3, None),
    "linear-acceleration.txt": ("lin_acc", "m/s^2", 3, None),
    "gravity.txt": ("gravity", "m/s^2", 3, None),
    "gyroscope-calibrated.txt": ("gyr", "rad/s", 3, None),
    "gyroscope.txt": ("gyr_uncal", "rad/s", 3, "bias"),
    "magnetometer-calibrated.txt": ("mag", "uT", 3, None),
    "magnetometer.txt": ("mag_uncal", "uT", 3, "bias"),
    "rotation-vector.txt": ("ori", "1", 4, "heading_accuracy_rad"),
}


def _parse_numeric_lines(text: str, source: str) -> np.ndarray:
    """Whitespace-separated numbers, the same count on every line; DecodeError names the first bad line."""
    numbered = [(lineno, line.split()) for lineno, line in enumerate(text.splitlines(), start=1)]
    numbered = [(lineno, fields) for lineno, fields in numbered if fields]
    if not numbered:
        raise DecodeError(f"{source}: no samples")
    width = len(numbered[0][1])
    rows = []
    for lineno, fields in numbered:
        if len(fields) != width:
            raise DecodeError(f"{source}:{lineno}: {len(fields)} fields, earlier lines have {width}")
        rows.append([parse_number(value, f"{source}:{lineno}") for value in fields])
    return np.array(rows, dtype=float)


def parse_tyrex_text(text: str, filename: str, source: str | None = None) -> SensorStream:
    """Parse one tyrex Android text file (space-separated; time in s, then the sensor's values).

    ``filename`` selects the layout: ``accelerometer.txt`` (m/s^2), ``gyroscope-calibrated.txt`` (rad/s),
    ``gyroscope.txt`` (uncalibrated rad/s, then the bias estimate), ``magnetometer-calibrated.txt`` (uT),
    ``magnetometer.txt`` (uncalibrated, then bias), ``linear-acceleration.txt``, ``rotation-vector.txt``
    (x, y, z, w of the rotation device to ENU, then the heading accuracy in rad).
    """
    source = source or filename
    if filename not in _TYREX:
        raise DecodeError(f"{source}: {filename!r} is not a tyrex sensor file ({sorted(_TYREX)})")
    name, units, n_values, extra_name = _TYREX[filename]
    if not text.strip():
        raise DecodeError(f"{source}: no samples")
    try:
        # numpy's C reader is fast; on any problem the slow path below finds and names the bad line
        table = np.loadtxt(io.StringIO(text), dtype=float, comments=None, ndmin=2)
    except ValueError:
        table = None
    if table is None or table.size == 0 or not np.all(np.isfinite(table)) or not text.isascii():
        # numpy also reads inf, nan, 1e400 and non-ASCII digits, which the files never hold: the strict reader
        # names the line
        table = _parse_numeric_lines(text, source)
    width = table.shape[1]
    if name == "ori":
        if width not in (4, 5, 6):
            raise DecodeError(f"{source}:1: a rotation vector line has 4 to 6 fields, got {width}")
    elif width not in (1 + n_values, 1 + 2 * n_values if extra_name else 1 + n_values):
        raise DecodeError(
            f"{source}:1: {width} fields, expected time and {n_values} values"
            + (f" (or {2 * n_values} with the bias)" if extra_name else "")
        )
    time_s = table[:, 0]
    extra = {}
    if name == "ori":
        values = _quaternion_wxyz_from_vector(table[:, 1:5])
        if width == 6:
            extra[extra_name] = table[:, 5]
        return _stream(name, name, time_s, values, "wxyz", units, ENU_FROM_ANDROID_DEVICE, source, extra)
    values = table[:, 1 : 1 + n_values]
    if extra_name and width == 1 + 2 * n_values:
        extra[extra_name] = table[:, 1 + n_values :]
    return _stream(name, name, time_s, values, "xyz", units, ANDROID_DEVICE_FRAME, source, extra)


def read_tyrex_android(folder: str | os.PathLike) -> SensorExport:
    """Read one recording folder of the tyrex smartphone benchmark (``android/<recording>/``).

    Every known sensor file present becomes a stream (see :func:`parse_tyrex_text`). ``record.properties``
    (device make, model, Android version, start time) goes to ``meta["properties"]`` and
    ``timeAlignment.txt`` (the phone-to-Qualisys time offset in s) to ``meta["time_alignment_s"]``.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: not a folder")
    streams: dict[str, SensorStream] = {}
    ignored: list[str] = []
    for child in sorted(folder.iterdir()):
        if child.name in _TYREX:
            stream = parse_tyrex_text(read_text(child), child.name, str(child))
            streams[stream.name] = stream
        elif child.name not in ("record.properties", "timeAlignment.txt"):
            ignored.append(child.name)
    if not streams:
        raise DecodeError(f"{folder}: no tyrex sensor file ({sorted(_TYREX)})")
    meta: dict = {"format": "tyrex-android", "ignored": ignored}
    properties = folder / "record.properties"
    if properties.is_file():
        parser = configparser.ConfigParser(interpolation=None)
        try:
            parser.read_string(read_text(properties), source=str(properties))
        except configparser.Error as error:
            raise DecodeError(f"{properties}: unreadable properties ({error})") from None
        meta["properties"] = {section: dict(parser[section]) for section in parser.sections()}
    alignment = folder / "timeAlignment.txt"
    if alignment.is_file():
        fields = read_text(alignment).split()
        if len(fields) != 1:
            raise DecodeError(f"{alignment}: expected one number, got {len(fields)} fields")
        meta["time_alignment_s"] = parse_number(fields[0], str(alignment))
    return SensorExport(streams=streams, meta=meta, source=str(folder))


# ----------------------------------------------------------------------------------------------------------
# HyperIMU
# ----------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class HyperImuSample:
    """One HyperIMU line: optional timestamp and MAC address, three values per sensor, optional GPS."""

    values: tuple[tuple[float, float, float], ...]
    timestamp: float | None = None
    mac: str | None = None
    gps: tuple[float, ...] | None = None


_MAC = re.compile(r"^[0-9A-Fa-f]{2}(:[0-9A-Fa-f]{2}){5}$")


def parse_hyperimu_line(
    line: str | bytes, n_sensors: int | None = None, *, timestamp: bool = False, mac: bool = False, gps: bool = False
) -> HyperImuSample:
    """Parse one HyperIMU CSV line (terminated by CR LF or ``#``, terminator optional here).

    Values come three per enabled sensor in the app's settings order; the timestamp and MAC address, when
    enabled, come first, and GPS (latitude, longitude, altitude) last.

    Raises
    ------
    DecodeError
        A field that is not a number, a malformed MAC address, or a value count that does not fit.
    """
    if isinstance(line, (bytes, bytearray)):
        try:
            line = bytes(line).decode("ascii")
        except UnicodeDecodeError:
            raise DecodeError("HyperIMU line: not ASCII text") from None
    text = line.strip().rstrip("#").strip()
    if not text:
        raise DecodeError("HyperIMU line: empty")
    fields = [f.strip() for f in text.split(",")]
    position = 0
    stamp = None
    if timestamp:
        stamp = parse_number(fields[0], "HyperIMU line, timestamp")
        position = 1
    address = None
    if mac:
        if position >= len(fields) or not _MAC.match(fields[position]):
            raise DecodeError(f"HyperIMU line: expected a MAC address at field {position + 1}")
        address = fields[position]
        position += 1
    rest = fields[position:]
    location = None
    if gps:
        if len(rest) < 3:
            raise DecodeError("HyperIMU line: GPS enabled but fewer than 3 trailing fields")
        location = tuple(parse_number(v, "HyperIMU line, GPS") for v in rest[-3:])
        rest = rest[:-3]
    if len(rest) % 3 or not rest:
        raise DecodeError(f"HyperIMU line: {len(rest)} sensor values is not a positive multiple of 3")
    if n_sensors is not None and len(rest) != 3 * n_sensors:
        raise DecodeError(f"HyperIMU line: {len(rest)} sensor values, {n_sensors} sensors need {3 * n_sensors}")
    numbers = [parse_number(v, f"HyperIMU line, field {position + k + 1}") for k, v in enumerate(rest)]
    values = tuple((numbers[k], numbers[k + 1], numbers[k + 2]) for k in range(0, len(numbers), 3))
    return HyperImuSample(values=values, timestamp=stamp, mac=address, gps=location)


def split_hyperimu_stream(buffer: str, terminator: str = "\r\n") -> tuple[list[str], str]:
    """Split received stream text into complete lines and the incomplete rest (``terminator`` CR LF or ``#``)."""
    parts = buffer.split(terminator)
    return [p for p in parts[:-1] if p.strip()], parts[-1]


def _hyperimu_kind(sensor: str) -> tuple[str, str]:
    lowered = sensor.lower()
    if "linear" in lowered:
        return "lin_acc", "m/s^2"
    if "gravity" in lowered:
        return "gravity", "m/s^2"
    if "accel" in lowered:
        return "acc", "m/s^2"
    if "gyro" in lowered:
        return "gyr", "rad/s"
    if "magnet" in lowered:
        return "mag", "uT"
    return re.sub(r"[^a-z0-9]+", "_", lowered).strip("_") or "sensor", "unknown"


def parse_hyperimu_text(
    text: str,
    source: str = "<hyperimu>",
    *,
    sensors: Sequence[str] | None = None,
    sampling_time_s: float | None = None,
    timestamp: bool = False,
    mac: bool = False,
    gps: bool = False,
) -> SensorExport:
    """Parse a HyperIMU file log: ``@`` header lines (``@Sensors: A - B``, ``@ SamplingTime: 100ms``), then one
    CSV line per sample.

    Sensor names come from ``@Sensors`` unless given; time is the timestamp column (assumed milliseconds,
    unverified) when ``timestamp`` is set, else the line index times the sampling time.
    """
    header: dict[str, str] = {}
    samples: list[HyperImuSample] = []
    n_sensors = len(sensors) if sensors is not None else None
    for lineno, line in enumerate(re.split(r"\r\n|\n|#", text), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("@"):
            key, sep, value = stripped[1:].partition(":")
            if sep:
                header[key.strip().lower()] = value.strip()
            continue
        if sensors is None and "sensors" in header:
            sensors = [name.strip() for name in header["sensors"].split(" - ") if name.strip()]
            n_sensors = len(sensors)
        try:
            samples.append(parse_hyperimu_line(stripped, n_sensors, timestamp=timestamp, mac=mac, gps=gps))
        except DecodeError as error:
            raise DecodeError(f"{source}:{lineno}: {error}") from None
        n_sensors = len(samples[0].values)
    if not samples:
        raise DecodeError(f"{source}: no HyperIMU samples")
    n_sensors = len(samples[0].values)
    if sensors is None:
        sensors = [f"sensor{k + 1}" for k in range(n_sensors)]
    if len(sensors) != n_sensors:
        raise DecodeError(f"{source}: {len(sensors)} sensor names for {n_sensors} sensors per line")
    if timestamp:
        stamps = np.array([s.timestamp for s in samples], dtype=float)
        time_s = (stamps - stamps[0]) / 1000.0
    else:
        if sampling_time_s is None:
            match = re.match(r"([0-9.]+)\s*ms", header.get("samplingtime", ""))
            if not match:
                raise DecodeError(f"{source}: no '@ SamplingTime: ...ms' header line; pass sampling_time_s")
            sampling_time_s = parse_number(match.group(1), f"{source}: '@ SamplingTime' header") / 1000.0
        time_s = np.arange(len(samples)) * sampling_time_s
    streams = {}
    for k, sensor in enumerate(sensors):
        kind, units = _hyperimu_kind(sensor)
        name = kind if kind not in streams else f"{kind}_{k + 1}"
        values = np.array([s.values[k] for s in samples], dtype=float)
        streams[name] = _stream(name, kind, time_s, values, "xyz", units, ANDROID_DEVICE_FRAME, f"{source} [{sensor}]")
    meta = {"format": "hyperimu", "header": header, "sensors": list(sensors)}
    return SensorExport(streams=streams, meta=meta, source=source)


def read_hyperimu_file(path: str | os.PathLike, **options) -> SensorExport:
    """:func:`parse_hyperimu_text` of a file."""
    return parse_hyperimu_text(read_text(Path(path)), str(path), **options)


__all__ = [
    "ANDROID_DEVICE_FRAME",
    "ArchiveLimits",
    "HyperImuSample",
    "SensorExport",
    "SensorStream",
    "check_member_name",
    "parse_hyperimu_line",
    "parse_hyperimu_text",
    "parse_phyphox_csv",
    "parse_sensor_logger_csv",
    "parse_tyrex_text",
    "read_hyperimu_file",
    "read_phyphox_csv",
    "read_sensor_logger",
    "read_tyrex_android",
    "safe_zip_members",
    "split_hyperimu_stream",
]
