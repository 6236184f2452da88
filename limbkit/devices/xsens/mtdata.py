"""Legacy MTData (0x32): output mode and settings bits, the layout they give, the real-number formats, and the
samples of a single MT or of an Xbus Master carrying several, with the 16-bit sample counter.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from limbkit.devices.errors import DecodeError
from limbkit.devices.xsens.framing import XbusFrame
from limbkit.devices.xsens.messages import MID, pack_u16

COUNTER_MODULUS = 65536
"""The 16-bit sample counter wraps here."""

MODE_TEMP = 0x0001
MODE_CALIBRATED = 0x0002
MODE_ORIENTATION = 0x0004
MODE_AUXILIARY = 0x0008
MODE_POSITION = 0x0010
MODE_VELOCITY = 0x0020
MODE_STATUS = 0x0800
MODE_RAW_GPS = 0x1000
MODE_RAW = 0x4000
_KNOWN_MODE_BITS = (
    MODE_TEMP
    | MODE_CALIBRATED
    | MODE_ORIENTATION
    | MODE_AUXILIARY
    | MODE_POSITION
    | MODE_VELOCITY
    | MODE_STATUS
    | MODE_RAW_GPS
    | MODE_RAW
)

SETTINGS_TIMESTAMP_MASK = 0x0003
SETTINGS_SAMPLE_COUNTER = 0x0001
SETTINGS_ORIENTATION_MASK = 0x000C
SETTINGS_QUATERNION = 0x0000
SETTINGS_EULER = 0x0004
SETTINGS_MATRIX = 0x0008
SETTINGS_NO_ACC = 0x0010
SETTINGS_NO_GYR = 0x0020
SETTINGS_NO_MAG = 0x0040
SETTINGS_FORMAT_MASK = 0x0300
SETTINGS_FLOAT32 = 0x0000
SETTINGS_FIXED_1220 = 0x0100
SETTINGS_FIXED_1632 = 0x0200
SETTINGS_FLOAT64 = 0x0300
SETTINGS_NO_AIN1 = 0x0400
SETTINGS_NO_AIN2 = 0x0800
SETTINGS_NED = 0x80000000
"""Output settings bits. AIN1/AIN2 follow the ethz driver (the CMT code disagrees; irrelevant for the MTx)."""

FLOAT32 = "float32"
FIXED_1220 = "fixed12.20"
FIXED_1632 = "fixed16.32"
FLOAT64 = "float64"
_FORMATS = {
    SETTINGS_FLOAT32: FLOAT32,
    SETTINGS_FIXED_1220: FIXED_1220,
    SETTINGS_FIXED_1632: FIXED_1632,
    SETTINGS_FLOAT64: FLOAT64,
}
REAL_SIZE = {FLOAT32: 4, FIXED_1220: 4, FIXED_1632: 6, FLOAT64: 8}

RAW_GPS_LENGTH = 44


def decode_real(data: bytes, fmt: str) -> float:
    """One real number in ``fmt``: IEEE float32 or float64, 12.20 fixed point (int32 / 2^20), or 16.32 fixed
    point (6 bytes: u32 fraction then int16 integer part, value = (int * 2^32 + frac) / 2^32).
    """
    if len(data) != REAL_SIZE[fmt]:
        raise DecodeError(f"{fmt} value: expected {REAL_SIZE[fmt]} bytes, got {len(data)}")
    if fmt == FLOAT32:
        return struct.unpack(">f", data)[0]
    if fmt == FIXED_1220:
        return struct.unpack(">i", data)[0] / 1048576.0
    if fmt == FIXED_1632:
        fraction, integer = struct.unpack(">Ih", data)
        return (integer * 4294967296 + fraction) / 4294967296.0
    return struct.unpack(">d", data)[0]


def encode_real(value: float, fmt: str) -> bytes:
    """Inverse of :func:`decode_real`; fixed point rounds to the nearest step.

    Raises
    ------
    ValueError
        A value the format cannot hold (out of range, or not finite for fixed point).
    """
    try:
        if fmt == FLOAT32:
            return struct.pack(">f", value)
        if fmt == FLOAT64:
            return struct.pack(">d", value)
        if fmt == FIXED_1220:
            steps = round(value * 1048576)
            if not -(1 << 31) <= steps < 1 << 31:
                raise ValueError(f"{value} is outside the 12.20 range [-2048, 2048)")
            return struct.pack(">i", steps)
        if fmt == FIXED_1632:
            steps = round(value * 4294967296)
            if not -(1 << 47) <= steps < 1 << 47:
                raise ValueError(f"{value} is outside the 16.32 range [-32768, 32768)")
            return struct.pack(">Ih", steps & 0xFFFFFFFF, steps >> 32)
    except (OverflowError, struct.error) as error:
        raise ValueError(f"{value!r} cannot be encoded as {fmt}: {error}") from None
    raise ValueError(f"unknown real format {fmt!r}; one of {sorted(REAL_SIZE)}")


@dataclass(frozen=True)
class MTDataLayout:
    """Which fields an MTData message holds, in order, for an output mode and settings.

    Build it with :func:`mtdata_layout`. ``fields`` lists ``(name, count, kind)`` with kind ``"u16"``,
    ``"u8"``, ``"real"`` or ``"bytes"``; ``length`` is the payload length in bytes.
    """

    output_mode: int
    output_settings: int
    real_format: str
    sample_counter: bool
    fields: tuple[tuple[str, int, str], ...]
    length: int


def mtdata_layout(output_mode: int, output_settings: int, *, sample_counter: bool | None = None) -> MTDataLayout:
    """The MTData layout for ``output_mode`` (u16) and ``output_settings`` (u32).

    ``sample_counter`` overrides the counter bit of the settings (an MT's block inside an Xbus Master message
    carries no counter of its own).

    Raises
    ------
    DecodeError
        Unknown mode bits, RAW combined with anything but RAW GPS, an unsupported timestamp setting (only the
        sample counter is an MTx option), or orientation bits 11.
    """
    if not 0 <= output_mode <= 0xFFFF or not 0 <= output_settings <= 0xFFFFFFFF:
        raise DecodeError(f"output mode 0x{output_mode:X} or settings 0x{output_settings:X} out of range")
    if output_mode & ~_KNOWN_MODE_BITS:
        raise DecodeError(f"output mode 0x{output_mode:04X} has unknown bits 0x{output_mode & ~_KNOWN_MODE_BITS:04X}")
    if output_mode & MODE_RAW and output_mode & ~(MODE_RAW | MODE_RAW_GPS):
        raise DecodeError(f"output mode 0x{output_mode:04X}: RAW excludes every mode but RAW GPS")
    timestamp = output_settings & SETTINGS_TIMESTAMP_MASK
    if timestamp not in (0, SETTINGS_SAMPLE_COUNTER):
        raise DecodeError(f"output settings 0x{output_settings:08X}: timestamp option {timestamp} is not supported")
    orientation = output_settings & SETTINGS_ORIENTATION_MASK
    if orientation == SETTINGS_ORIENTATION_MASK:
        raise DecodeError(f"output settings 0x{output_settings:08X}: orientation bits 11 are undefined")
    fmt = _FORMATS[output_settings & SETTINGS_FORMAT_MASK]
    size = REAL_SIZE[fmt]
    fields: list[tuple[str, int, str]] = []
    if output_mode & MODE_RAW:
        fields += [("raw_acc", 3, "u16"), ("raw_gyr", 3, "u16"), ("raw_mag", 3, "u16"), ("raw_temperature", 1, "u16")]
    if output_mode & MODE_RAW_GPS:
        fields.append(("raw_gps", RAW_GPS_LENGTH, "bytes"))
    if output_mode & MODE_TEMP:
        fields.append(("temperature_c", 1, "real"))
    if output_mode & MODE_CALIBRATED:
        for name, omit in (("acc_mps2", SETTINGS_NO_ACC), ("gyr_rad_s", SETTINGS_NO_GYR), ("mag", SETTINGS_NO_MAG)):
            if not output_settings & omit:
                fields.append((name, 3, "real"))
    if output_mode & MODE_ORIENTATION:
        fields.append(
            {
                SETTINGS_QUATERNION: ("quaternion", 4, "real"),
                SETTINGS_EULER: ("euler_deg", 3, "real"),
                SETTINGS_MATRIX: ("matrix", 9, "real"),
            }[orientation]
        )
    if output_mode & MODE_AUXILIARY:
        count = (not output_settings & SETTINGS_NO_AIN1) + (not output_settings & SETTINGS_NO_AIN2)
        if count:
            fields.append(("aux", count, "u16"))
    if output_mode & MODE_POSITION:
        fields.append(("position_lla", 3, "real"))
    if output_mode & MODE_VELOCITY:
        fields.append(("velocity_mps", 3, "real"))
    if output_mode & MODE_STATUS:
        fields.append(("status", 1, "u8"))
    with_counter = timestamp == SETTINGS_SAMPLE_COUNTER if sample_counter is None else sample_counter
    if with_counter:
        fields.append(("sample_counter", 1, "u16"))
    item_size = {"u16": 2, "u8": 1, "bytes": 1, "real": size}
    length = sum(count * item_size[kind] for _, count, kind in fields)
    return MTDataLayout(output_mode, output_settings, fmt, with_counter, tuple(fields), length)


@dataclass(frozen=True)
class MTDataSample:
    """One MT's data from a legacy MTData message; a field is None when the output mode leaves it out.

    Units: ``raw_*`` ADC counts; ``temperature_c`` deg C; ``acc_mps2`` m/s^2; ``gyr_rad_s`` rad/s; ``mag``
    normalised to the earth field (arbitrary units); ``quaternion`` (w, x, y, z) rotating sensor to global
    (NWU); ``euler_deg`` (roll, pitch, yaw) in degrees; ``matrix`` nine values a..i in wire order;
    ``aux`` the enabled analogue inputs; ``sample_counter`` 0..65535 (wraps).
    """

    raw_acc: tuple[int, int, int] | None = None
    raw_gyr: tuple[int, int, int] | None = None
    raw_mag: tuple[int, int, int] | None = None
    raw_temperature: int | None = None
    raw_gps: bytes | None = None
    temperature_c: float | None = None
    acc_mps2: tuple[float, float, float] | None = None
    gyr_rad_s: tuple[float, float, float] | None = None
    mag: tuple[float, float, float] | None = None
    quaternion: tuple[float, float, float, float] | None = None
    euler_deg: tuple[float, float, float] | None = None
    matrix: tuple[float, ...] | None = None
    aux: tuple[int, ...] | None = None
    position_lla: tuple[float, float, float] | None = None
    velocity_mps: tuple[float, float, float] | None = None
    status: int | None = None
    sample_counter: int | None = None


_SCALAR_FIELDS = {"raw_temperature", "temperature_c", "status", "sample_counter"}


def _decode_fields(data: bytes, offset: int, layout: MTDataLayout, *, include_counter: bool) -> tuple[dict, int]:
    values: dict = {}
    size = REAL_SIZE[layout.real_format]
    fmt = layout.real_format
    for name, count, kind in layout.fields:
        if name == "sample_counter" and not include_counter:
            continue
        if kind == "u16":
            items = struct.unpack_from(f">{count}H", data, offset)
            offset += 2 * count
        elif kind == "u8":
            items = (data[offset],)
            offset += 1
        elif kind == "bytes":
            values[name] = bytes(data[offset : offset + count])
            offset += count
            continue
        else:
            items = tuple(decode_real(data[offset + k * size : offset + (k + 1) * size], fmt) for k in range(count))
            offset += size * count
        values[name] = items[0] if name in _SCALAR_FIELDS else tuple(items)
    return values, offset


def decode_mtdata(data: bytes, layout: MTDataLayout) -> MTDataSample:
    """Decode the data of one MTData (0x32) message from a single MT.

    Raises
    ------
    DecodeError
        A payload length other than the layout's.
    """
    data = bytes(data)
    if len(data) != layout.length:
        raise DecodeError(
            f"MTData: {len(data)} data bytes, but output mode 0x{layout.output_mode:04X} / settings "
            f"0x{layout.output_settings:08X} give {layout.length}"
        )
    values, _ = _decode_fields(data, 0, layout, include_counter=True)
    return MTDataSample(**values)


def decode_mtdata_frame(frame: XbusFrame, layout: MTDataLayout) -> MTDataSample:
    """:func:`decode_mtdata` of an MTData frame, checking its MID."""
    if frame.mid != MID.MTDATA:
        raise DecodeError(f"MTData: expected MID 0x32, got 0x{frame.mid:02X}")
    return decode_mtdata(frame.data, layout)


def _encode_fields(sample: MTDataSample, layout: MTDataLayout, *, include_counter: bool) -> bytes:
    out = bytearray()
    present = {name for name, _, _ in layout.fields}
    for name in MTDataSample.__dataclass_fields__:
        if name == "sample_counter" and not include_counter:
            continue
        if name not in present and getattr(sample, name) is not None:
            raise ValueError(f"MTData layout (mode 0x{layout.output_mode:04X}) has no {name}, but the sample sets it")
    for name, count, kind in layout.fields:
        if name == "sample_counter" and not include_counter:
            continue
        value = getattr(sample, name)
        if value is None:
            raise ValueError(f"MTData layout (mode 0x{layout.output_mode:04X}) needs {name}, the sample has None")
        items = (value,) if name in _SCALAR_FIELDS else tuple(value)
        if kind == "bytes":
            if len(value) != count:
                raise ValueError(f"{name} is {count} bytes, got {len(value)}")
            out += value
            continue
        if len(items) != count:
            raise ValueError(f"{name} has {count} values, got {len(items)}")
        for item in items:
            if kind == "u16":
                out += pack_u16(item, name)
            elif kind == "u8":
                if not isinstance(item, int) or not 0 <= item <= 0xFF:
                    raise ValueError(f"{name} must be a byte, got {item!r}")
                out.append(item)
            else:
                out += encode_real(item, layout.real_format)
    return bytes(out)


def encode_mtdata(sample: MTDataSample, layout: MTDataLayout) -> bytes:
    """The MTData payload for ``sample`` (inverse of :func:`decode_mtdata`)."""
    return _encode_fields(sample, layout, include_counter=True)


@dataclass(frozen=True)
class MasterMTData:
    """An Xbus Master's MTData: one sample counter, then one :class:`MTDataSample` per MT in bus-id order."""

    sample_counter: int
    samples: tuple[MTDataSample, ...]


def decode_master_mtdata(data: bytes, layouts: Sequence[MTDataLayout]) -> MasterMTData:
    """Decode an Xbus Master MTData: a u16 sample counter first, then each MT's block without a counter.

    Raises
    ------
    DecodeError
        A payload length other than 2 + the sum of the MT blocks.
    """
    data = bytes(data)
    expected = 2 + sum(layout.length - 2 * layout.sample_counter for layout in layouts)
    if len(data) != expected:
        raise DecodeError(f"Xbus Master MTData: {len(data)} data bytes, the {len(layouts)} MT layouts give {expected}")
    counter = struct.unpack_from(">H", data)[0]
    offset, samples = 2, []
    for layout in layouts:
        values, offset = _decode_fields(data, offset, layout, include_counter=False)
        samples.append(MTDataSample(**values))
    return MasterMTData(counter, tuple(samples))


def encode_master_mtdata(message: MasterMTData, layouts: Sequence[MTDataLayout]) -> bytes:
    """The Xbus Master MTData payload for ``message`` (inverse of :func:`decode_master_mtdata`)."""
    if len(message.samples) != len(layouts):
        raise ValueError(f"{len(message.samples)} samples for {len(layouts)} layouts")
    out = pack_u16(message.sample_counter, "sample counter")
    for sample, layout in zip(message.samples, layouts, strict=True):
        if sample.sample_counter is not None:
            raise ValueError("an MT block inside an Xbus Master message has no sample counter of its own")
        out += _encode_fields(sample, layout, include_counter=False)
    return out


def missed_samples(previous_counter: int, counter: int, modulus: int = COUNTER_MODULUS) -> int:
    """Samples lost between two received counters (0 when consecutive), across the wrap at 65536."""
    return (counter - previous_counter - 1) % modulus


def unwrap_counter(counters: Iterable[int], modulus: int = COUNTER_MODULUS) -> list[int]:
    """Make a wrapping counter monotonic: 65534, 65535, 0, 1 -> 65534, 65535, 65536, 65537.

    Each step is taken as the smallest forward step modulo ``modulus`` (a repeated value is a step of 0).
    """
    out: list[int] = []
    for value in counters:
        if not out:
            out.append(int(value))
            continue
        step = (int(value) - out[-1]) % modulus
        out.append(out[-1] + step)
    return out
