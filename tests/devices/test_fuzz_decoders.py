"""Property-based fuzzing of every device decoder and text importer (hypothesis, bounded time).

``tests/devices/test_devices_fuzz.py`` runs a seeded mutation campaign of more than 100 000 inputs over the same
decoders; this file adds what a mutation run cannot state: properties over generated inputs. Every binary decoder
raises only :class:`~limbkit.devices.errors.DecodeError` and returns within a bounded time; the Xbus splitter
returns the same frames however its input is cut; a text export with corrupted numbers (``inf``, ``nan``,
``1e400``, non-ASCII digits, underscores) is refused with a message naming the file and line, or parses to exactly
the numbers it contains.
"""

import contextlib
import math
import re
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from limbkit.devices import DecodeError, phone, psmove, wiimote, xsens
from limbkit.devices.xsens_reader import plausible_mtdata

FAST = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SLOW = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
TIME_LIMIT_S = 1.0
"""A decoder given at most a few kilobytes must answer well within this (it never hangs)."""


def _only_decode_errors(decode, data):
    started = time.perf_counter()
    with contextlib.suppress(DecodeError):
        decode(data)
    assert time.perf_counter() - started < TIME_LIMIT_S, f"{decode} took too long on {bytes(data)[:64].hex()}"


# ------------------------------------------------------------------------------------------------ binary decoders

MTDATA_LAYOUTS = [
    xsens.mtdata_layout(m, s) for m, s in ((6, 1), (0x4000, 1), (0x0004, 0x0209), (0x0807, 0x0105), (0x0006, 0x0301))
]
MASTER_LAYOUTS = [xsens.mtdata_layout(6, 0, sample_counter=False)] * 3


def _mtdata_with_any_layout(data):
    for layout in MTDATA_LAYOUTS:
        try:
            sample = xsens.decode_mtdata(data, layout)
        except DecodeError:
            continue
        plausible_mtdata(sample)


def _psmove(data):
    psmove.implausible_input(psmove.decode_input(data), bytes(data))


def _psmove_blob(data):
    psmove.decode_calibration_blob(data).conversion()


def _motionplus_calibration(data):
    wiimote.decode_motionplus_calibration(data, verify_crc=False)
    wiimote.decode_motionplus_calibration(data)


def _configuration_layouts(data):
    for layout in xsens.decode_configuration(data).layouts():
        assert layout.length >= 0


BINARY = {
    "xsens.decode_frame": xsens.decode_frame,
    "xsens.decode_mtdata": _mtdata_with_any_layout,
    "xsens.decode_master_mtdata": lambda d: xsens.decode_master_mtdata(d, MASTER_LAYOUTS),
    "xsens.decode_mtdata2": xsens.decode_mtdata2,
    "xsens.decode_configuration": _configuration_layouts,
    "psmove.decode_input": _psmove,
    "psmove.decode_calibration_blob": _psmove_blob,
    "wiimote.decode_input": wiimote.decode_input,
    "wiimote.decode_motionplus": wiimote.decode_motionplus,
    "wiimote.decode_accel_calibration": wiimote.decode_accel_calibration,
    "wiimote.decode_motionplus_calibration": _motionplus_calibration,
    "wiimote.decode_output": wiimote.decode_output,
}

SIZES = {
    "psmove.decode_input": [49, 44],
    "psmove.decode_calibration_blob": [143, 96],
    "wiimote.decode_motionplus_calibration": [32],
    "wiimote.decode_accel_calibration": [10],
    "xsens.decode_master_mtdata": [2 + 3 * 52],
    "xsens.decode_configuration": [118, 138],
}


@pytest.mark.parametrize("name", sorted(BINARY))
@FAST
@given(data=st.data())
def test_binary_decoder_raises_only_its_decode_error(name, data):
    sizes = SIZES.get(name)
    if sizes and data.draw(st.booleans()):
        blob = data.draw(st.binary(min_size=min(sizes), max_size=max(sizes)))
    else:
        blob = data.draw(st.binary(max_size=400))
    if name == "psmove.decode_input" and blob and data.draw(st.booleans()):
        blob = b"\x01" + blob[1:]
    _only_decode_errors(BINARY[name], blob)


def _frame_stream():
    payload = st.binary(max_size=300)
    frame = st.builds(
        lambda mid, data, bid: xsens.encode_frame(mid, data, bid=bid),
        st.integers(0, 255),
        payload,
        st.sampled_from([0xFF, 1, 2]),
    )
    garbage = st.binary(max_size=40)
    return st.lists(st.one_of(frame, garbage, st.just(b"\xfa")), max_size=12).map(b"".join)


def _split(stream, cuts, bids):
    parser = xsens.XbusStreamParser(bids=bids)
    out, position = [], 0
    for cut in sorted(set(cuts)) + [len(stream)]:
        out += parser.feed(stream[position:cut])
        position = max(position, cut)
    return [f.raw for f in out + parser.close()], parser


@SLOW
@given(stream=_frame_stream(), cuts=st.lists(st.integers(0, 4000), max_size=30), bids=st.sampled_from([None, (0xFF,)]))
def test_stream_parser_frames_do_not_depend_on_how_the_stream_is_cut(stream, cuts, bids):
    started = time.perf_counter()
    whole, parser = _split(stream, [], bids)
    cut, _ = _split(stream, [c for c in cuts if c < len(stream)], bids)
    assert cut == whole
    for raw in whole:
        xsens.decode_frame(raw)  # every frame returned is a valid frame
    assert parser.pending == 0
    assert time.perf_counter() - started < 5 * TIME_LIMIT_S


@SLOW
@given(stream=_frame_stream())
def test_stream_parser_fed_byte_by_byte_equals_whole(stream):
    whole, _ = _split(stream, [], None)
    assert _split(stream, list(range(len(stream))), None)[0] == whole


# ------------------------------------------------------------------------------------------------ text importers

BAD_NUMBERS = [
    "inf",
    "-inf",
    "nan",
    "NaN",
    "1e400",
    "-1e999",
    "1_000",
    "\uff11",
    "\u0663",
    "0x10",
    "1e",
    ".",
    "--1",
    "Infinity",
    "\u00b2",
    "1\u20072",
]
"""Field contents no export writes: Python's float() takes several of them."""

MTM = (
    "// Start Time: 0\n// Sample rate: 50.0Hz\n"
    "Counter\tAcc_X\tAcc_Y\tAcc_Z\tGyr_X\tGyr_Y\tGyr_Z\tMag_X\tMag_Y\tMag_Z\tQuat_w\tQuat_x\tQuat_y\tQuat_z\t\n"
    + "".join(
        f" {2552 + k}\t4.374240\t8.578849\t-1.814515\t0.059158\t-0.030138\t0.050860\t-0.484053\t"
        f"-1.107940\t0.265724\t0.567189\t0.769786\t0.003829\t0.292765\t\n"
        for k in range(4)
    )
)
PHYPHOX = '"Time (s)","Acceleration x (m/s^2)","Acceleration y (m/s^2)","Acceleration z (m/s^2)"\n' + "".join(
    f"{k * 0.01:.3E},1.0E-1,2.0E-1,9.8E0\n" for k in range(4)
)
HYPERIMU = "@Sensors: Accelerometer - Gyroscope\n@ SamplingTime: 20ms\n" + "".join(
    "0.1,9.8,0.2,0.01,0.02,0.03\n" for _ in range(4)
)
TYREX = "".join(f"0.{487953008 + k} 0.42486572 0.31829834 9.779709\n" for k in range(4))
LOGGER = "time,seconds_elapsed,z,y,x\n" + "".join(f"17000000000{k}0000000,0.0{k},0.3,0.2,0.1\n" for k in range(4))

IMPORTERS = {
    "mtmanager": (MTM, lambda text: xsens.parse_mtmanager_text(text, "export.txt")),
    "phyphox": (PHYPHOX, lambda text: phone.parse_phyphox_csv(text, "export.txt")),
    "hyperimu": (HYPERIMU, lambda text: phone.parse_hyperimu_text(text, "export.txt")),
    "tyrex": (TYREX, lambda text: phone.parse_tyrex_text(text, "accelerometer.txt", "export.txt")),
    "logger": (
        LOGGER,
        lambda text: phone.parse_sensor_logger_csv(text, "Accelerometer", "export.txt", platform="android"),
    ),
}
NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


def _numbers_in(text):
    return {float(m.group(0)) for m in NUMBER.finditer(text)}


def _values_of(export):
    streams = export.streams.values() if hasattr(export, "streams") else [export]
    for stream in streams:
        yield from np.asarray(stream.values, dtype=float).ravel()


@st.composite
def _mutated(draw, text):
    lines = text.split("\n")
    for _ in range(draw(st.integers(1, 3))):
        row = draw(st.integers(0, len(lines) - 1))
        fields = re.split(r"([\t, ])", lines[row])
        index = draw(st.integers(0, len(fields) - 1))
        choice = draw(st.integers(0, 3))
        if choice == 0:
            fields[index] = draw(st.sampled_from(BAD_NUMBERS))
        elif choice == 1:
            fields[index] = fields[index] + draw(st.sampled_from(BAD_NUMBERS))
        elif choice == 2:
            fields[index] = draw(st.text(max_size=6))
        else:
            fields.insert(index, draw(st.sampled_from(["\t", ",", " ", "\n", "\r", "//", "@"])))
        lines[row] = "".join(fields)
    return "\n".join(lines)


@pytest.mark.parametrize("name", sorted(IMPORTERS))
@FAST
@given(data=st.data())
def test_mutated_export_is_refused_naming_file_or_parses_to_numbers_it_contains(name, data):
    text, parse = IMPORTERS[name]
    parse(text)  # the unmutated export parses
    mutated = data.draw(_mutated(text))
    started = time.perf_counter()
    try:
        export = parse(mutated)
    except DecodeError as error:
        message = str(error)
        assert message.startswith("export.txt"), message
        assert "\n" not in message.strip(), message
    else:
        contained = _numbers_in(mutated)
        for value in _values_of(export):
            assert math.isnan(value) or (math.isfinite(value) and value in contained), (value, mutated)
    assert time.perf_counter() - started < TIME_LIMIT_S


@pytest.mark.parametrize("bad", BAD_NUMBERS)
def test_export_field_python_would_read_but_no_export_writes_is_an_error_naming_file_and_line(bad):
    lines = MTM.split("\n")
    lines[4] = lines[4].replace("8.578849", bad, 1)
    with pytest.raises(DecodeError, match=r"^export\.txt:5, column 'Acc_Y': "):
        xsens.parse_mtmanager_text("\n".join(lines), "export.txt")
    with pytest.raises(DecodeError, match=r"^export\.txt:2, column 'Acceleration y"):
        phone.parse_phyphox_csv(PHYPHOX.replace("2.0E-1", bad, 2), "export.txt")
