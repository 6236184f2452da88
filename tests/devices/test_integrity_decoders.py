"""Corrupted bytes from the MTx / Xbus Master, PS Move and Wii Remote become wrong samples only where no check can
tell them from real data.

The Xsens part runs a small version of ``benchmarks/corruption.py``: frames encoded from the twin's samples, each
byte replaced with probability p by a random different byte, read through the reader's ``poll`` on a byte stream
cut into reads of random length, and each recorded sample compared with the sent sample of the same counter.

What cannot be detected, and therefore is not asserted to be absent: two or more byte errors whose changes cancel
in the 8-bit Xbus checksum and leave every value plausible (a change in the low mantissa bytes of an
acceleration, rate of turn or field component, a change of the mantissa's top byte, or a sign or exponent change
that stays within the full scale). The benchmark measures how often that happens; here the wrong samples must stay
within the floor of such errors.
"""

import importlib.util
import math
import random
import struct
import sys
from pathlib import Path

import numpy as np
import pytest

from limbkit import datasets
from limbkit.devices import psmove, wiimote, xsens
from limbkit.devices.errors import DeviceDisconnected
from limbkit.devices.reader import Sample
from limbkit.devices.xsens_reader import MTxReader, plausible_mtdata

REPO = Path(__file__).resolve().parents[2]


def _benchmark():
    name = "limbkit_corruption_benchmark"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, REPO / "benchmarks" / "corruption.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]


def _floor_of_cancelling_errors(p: float, frame_length: int, frames: int) -> float:
    """Expected number of frames whose byte errors (two or more) cancel in the checksum: the 1/255 of them whose
    last changed byte happens to restore the sum."""
    at_most_one = (1 - p) ** frame_length + frame_length * p * (1 - p) ** (frame_length - 1)
    return frames * (1 - at_most_one) / 255


# ------------------------------------------------------------------------------------------------ Xsens streams


@pytest.mark.parametrize(
    "case, frames", [("mtx-calibrated-quaternion", 20_000), ("mtx-raw", 20_000), ("xbus-master-3-mtx", 10_000)]
)
@pytest.mark.parametrize("p", [0.01, 0.05])
def test_corrupted_bytes_are_recorded_as_samples_only_in_range_and_within_the_checksum_cancelling_floor(
    case, frames, p
):
    """No recorded sample has a wrong counter or an implausible value, and the wrong ones (beyond the noise) are
    no more than the expected number of frames whose errors cancel in the checksum, with its Poisson spread."""
    bench = _benchmark()
    tally = bench.run_xsens(bench.XSENS_CASES[case], frames, p, seed=7)
    assert tally.frames_corrupted > 0.2 * frames  # the test does corrupt
    assert tally.wrong_counter == 0  # every recorded sample sits at its own time
    # each sent sample recorded once (right or wrong) or lost, and no frame that arrived intact is lost
    assert tally.samples_accepted - tally.wrong_any_bit + tally.samples_lost == frames
    assert tally.intact_frames_lost <= 0.001 * frames
    mts = bench.XSENS_CASES[case].mts or 1
    length = 5 + (2 + mts * 52 if case.startswith("xbus") else (24 if case == "mtx-raw" else 54))
    floor = _floor_of_cancelling_errors(p, length, frames)
    # The twin's frames: every corrupted frame that is not recorded is counted, not lost silently
    assert tally.reader_corrupt + tally.reader_skipped_bytes > 0
    # wrong samples: at most the (Poisson) spread above the floor of errors that cancel in the checksum
    assert tally.wrong_beyond_noise <= floor + 4 * math.sqrt(floor) + 3, (tally.wrong_beyond_noise, floor)
    if not case.endswith("raw"):
        for example in tally.examples:
            recorded = example["recorded"]
            for key, value in recorded.items():
                kind = key.rsplit("_", 1)[-1]
                if kind == "ori":
                    assert abs(math.fsum(q * q for q in value) - 1) <= 1e-5
                limit = {"acc": 225.0, "gyr": 26.2, "mag": 4.5, "ori": 1.0 + 1e-5, "temp": 125.0}[kind]
                assert all(abs(v) <= limit for v in value)


def test_corrupted_bytes_at_one_percent_give_under_one_wrong_sample_in_2000_frames_none_moved_past_the_full_span():
    """At 1 % the wrong MTx samples are rare (under one in 2000 frames) and none moves a channel by more than the
    span of its full scale (100 m/s^2, 41.9 rad/s, 9 field units; a quaternion component by 2e-3)."""
    bench = _benchmark()
    tally = bench.run_xsens(bench.XSENS_CASES["mtx-calibrated-quaternion"], 20_000, 0.01, seed=11)
    assert tally.wrong_any_bit <= 20_000 / 2000
    for kind, change in tally.largest_change.items():
        assert change <= {"acc": 100.0, "gyr": 41.9, "mag": 9.0, "ori": 2e-3}[kind], kind


class _Reads:
    def __init__(self, chunks):
        self.chunks = list(chunks)
        self.packet = False
        self.description = "test stream"

    def read(self, timeout_s):
        if self.chunks:
            return self.chunks.pop(0)
        raise DeviceDisconnected("test stream: end")

    def write(self, data):
        pass


def _mtx_frame(
    counter, acc=(0.1, 0.2, 9.8), gyr=(0.01, 0.02, 0.03), mag=(0.3, 0.1, -0.8), quaternion=(1.0, 0.0, 0.0, 0.0)
) -> bytes:
    layout = xsens.mtdata_layout(0x0006, 0x00000001)
    sample = xsens.MTDataSample(acc_mps2=acc, gyr_rad_s=gyr, mag=mag, quaternion=quaternion, sample_counter=counter)
    return xsens.encode_frame(xsens.MID.MTDATA, xsens.encode_mtdata(sample, layout))


def _poll_all(reader) -> list[Sample]:
    samples = []
    while True:
        try:
            samples += reader.poll(0.0)
        except DeviceDisconnected:
            return samples


def test_frame_passing_the_checksum_with_impossible_values_is_dropped_and_counted():
    """Frames with a valid checksum whose values no MTx sends (rate of turn 9e37, NaN, acceleration beyond the
    widest range, a quaternion of norm 1.0005) become no sample; each is counted in ``stats.corrupt``."""
    bad = [
        _mtx_frame(1, gyr=(9e37, 0.0, 0.0)),
        _mtx_frame(2, acc=(float("nan"), 0.0, 9.8)),
        _mtx_frame(3, acc=(300.0, 0.0, 9.8)),
        _mtx_frame(4, quaternion=(1.00025, 0.0, 0.0, 0.0)),
        _mtx_frame(5, mag=(5.0, 0.0, 0.0)),
    ]
    stream = _mtx_frame(0) + b"".join(bad) + _mtx_frame(6) + _mtx_frame(7)
    reader = MTxReader(_Reads([stream, b""]))
    samples = _poll_all(reader)
    assert [s.counter for s in samples] == [0, 6, 7]
    assert reader.stats.corrupt == 5
    assert samples[1].missed == 5  # the dropped frames leave a gap, not a silent join


def test_counter_that_repeats_the_last_one_is_dropped():
    """A frame whose counter was corrupted into the previous value (its values are the next sample's) is dropped
    even though its successor follows it closely."""
    stream = _mtx_frame(10) + _mtx_frame(10, acc=(0.1, 0.2, 9.7)) + _mtx_frame(12) + _mtx_frame(13)
    reader = MTxReader(_Reads([stream, b""]))
    samples = _poll_all(reader)
    assert [s.counter for s in samples] == [10, 12, 13]
    assert reader.stats.corrupt == 1 and samples[1].missed == 1


def _axis_angle(angle_rad):
    return (math.cos(angle_rad / 2), 0.0, 0.0, math.sin(angle_rad / 2))


def test_orientation_jump_from_both_neighbours_is_dropped():
    """An orientation that turned 90 deg from the sample before and returns in the sample after (faster than
    the gyroscopes' full scale allows in 10 ms) is corrupt; a real jump that the next sample confirms (an
    orientation reset) is kept."""
    still = _axis_angle(0.1)
    spike = _axis_angle(0.1 + math.pi / 2)
    stream = (
        _mtx_frame(0, quaternion=still)
        + _mtx_frame(1, quaternion=spike)
        + _mtx_frame(2, quaternion=still)
        + _mtx_frame(3, quaternion=spike)
        + _mtx_frame(4, quaternion=spike)
    )
    reader = MTxReader(_Reads([stream, b""]))
    samples = _poll_all(reader)
    assert [s.counter for s in samples] == [0, 2, 3, 4]
    assert reader.stats.corrupt == 1


def test_real_mtx_quaternions_pass_the_strict_norm_check():
    """The MT Manager export of a real MTx (quaternions printed with 6 decimals) and the twin's float32
    quaternions are all of unit norm within the 1e-5 tolerance; so are 12.20 fixed-point ones."""
    export = xsens.read_mtmanager_txt(datasets.pytest_skip_if_missing("xsens-mtmanager") / "data_xsens.txt")
    for row in export["ori"].values:
        assert plausible_mtdata(xsens.MTDataSample(quaternion=tuple(float(v) for v in row)))
    from limbkit.devices.twins.source import twin_recording

    recording = twin_recording("mtx", seed=0)
    columns = [c for c in recording.samples.columns if c.endswith("_ori") or "_ori_" in c]
    quaternions = recording.samples[columns].to_numpy()
    for fmt in (xsens.FLOAT32, xsens.FIXED_1220):
        for row in quaternions[::7]:
            wire = tuple(xsens.decode_real(xsens.encode_real(float(v), fmt), fmt) for v in row)
            assert plausible_mtdata(xsens.MTDataSample(quaternion=wire)), (fmt, row)


def test_real_mtx_recordings_pass_the_range_checks():
    """Every sample of the real MT Manager exports (walking: heel strikes up to 22 m/s^2) is within range."""
    folder = datasets.pytest_skip_if_missing("xsens-mtmanager")
    for name in MTMANAGER_EXPORTS:
        export = xsens.read_mtmanager_txt(folder / name)
        for k in range(len(export["acc"].values)):
            sample = xsens.MTDataSample(
                acc_mps2=tuple(export["acc"].values[k]),
                gyr_rad_s=tuple(export["gyr"].values[k]),
                mag=tuple(export["mag"].values[k]),
            )
            assert plausible_mtdata(sample), (name, k)


MTMANAGER_EXPORTS = ("data_xsens.txt", "walking_xsens_lowerLeg.txt", "walking_xsens_upperLeg.txt")
"""The real MT Manager exports of the shared data (50 Hz with quaternions; two walking recordings at 120 Hz)."""


def test_twin_stream_without_corruption_records_every_sample_bit_equal():
    bench = _benchmark()
    for case in ("mtx-calibrated-quaternion", "xbus-master-3-mtx"):
        tally = bench.run_xsens(bench.XSENS_CASES[case], 3000, 0.0, seed=1)
        assert (tally.samples_accepted, tally.samples_lost, tally.wrong_any_bit, tally.reader_corrupt) == (
            3000,
            0,
            0,
            0,
        )


# ------------------------------------------------------------------------------------------------ Xbus splitter


def _frames(n, start=0):
    return [
        xsens.encode_frame(0x32, struct.pack(">H", k) + bytes((k * 7 + i) % 200 + 1 for i in range(52)))
        for k in range(start, start + n)
    ]


def _false_frame_tying_with_the_real_one():
    """Frames R0, R1', R2, ...: R1 corrupted so that a false frame F starting inside it, of the same bus id, MID
    and length as the real ones, passes its checksum and ends inside R2."""
    frames = _frames(8)
    inside = 20
    corrupted = bytearray(frames[1])
    corrupted[inside : inside + 4] = bytes([0xFA, 0xFF, 0x32, 54])
    false = bytes(corrupted[inside:]) + frames[2][:inside]
    corrupted[inside + 10] = (corrupted[inside + 10] - sum(false[1:])) & 0xFF
    false = bytes(corrupted[inside:]) + frames[2][:inside]
    xsens.decode_frame(false)  # passes its checksum
    assert len(false) == len(frames[2])
    return frames, bytes(corrupted), false


def test_splitter_tie_goes_to_the_real_frame():
    frames, corrupted, false = _false_frame_tying_with_the_real_one()
    stream = frames[0] + corrupted + b"".join(frames[2:])
    found, _ = xsens.split_frames(stream)
    assert [f.raw for f in found] == [frames[0]] + frames[2:]
    assert false not in [f.raw for f in found]


def _corrupted_stream(n, p, seed):
    rng = np.random.default_rng(seed)
    return _benchmark().corrupt(b"".join(_frames(n)), p, rng)[0]


def _fed(parser, stream, sizes):
    out, position = [], 0
    for size in sizes:
        if position >= len(stream):
            break
        out += parser.feed(stream[position : position + size])
        position += size
    return out + parser.close()


@pytest.mark.parametrize("p, n", [(0.01, 20_000), (0.05, 6_000)])
def test_splitter_byte_by_byte_equals_whole_stream(p, n):
    """The frames do not depend on how the stream is cut: whole, byte by byte and in random pieces."""
    stream = _corrupted_stream(n, p, seed=3)
    for bids in (None, (xsens.BID_MASTER,)):
        whole = [f.raw for f in _fed(xsens.XbusStreamParser(bids=bids), stream, [len(stream)])]
        assert len(whole) > 0.2 * n if p == 0.01 else len(whole) > 0.01 * n
        byte_by_byte = [f.raw for f in _fed(xsens.XbusStreamParser(bids=bids), stream, [1] * len(stream))]
        assert byte_by_byte == whole
        rng = random.Random(p)
        pieces = [rng.randint(1, 300) for _ in range(len(stream))]
        assert [f.raw for f in _fed(xsens.XbusStreamParser(bids=bids), stream, pieces)] == whole


def test_splitter_tie_byte_by_byte_equals_whole_stream():
    frames, corrupted, false = _false_frame_tying_with_the_real_one()
    stream = frames[0] + corrupted + b"".join(frames[2:])
    whole = [f.raw for f in xsens.split_frames(stream)[0]]
    assert [f.raw for f in _fed(xsens.XbusStreamParser(), stream, [1] * len(stream))] == whole


def test_idle_line_releases_a_reply_held_for_look_ahead():
    """A reply whose data holds a preamble that starts a longer candidate is held until that candidate could
    complete; an empty read (the line went idle) releases it, as the device has nothing more to send."""
    reply = xsens.encode_frame(xsens.MID.CONFIGURATION + 0, bytes([1, 2, 0xFA, 0xFF, 0x32, 40]) + bytes(10))
    parser = xsens.XbusStreamParser(bids=(xsens.BID_MASTER,))
    assert parser.feed(reply) == []
    assert [f.raw for f in parser.feed(b"")] == [reply]


# ------------------------------------------------------------------------------------------------ PS Move


def _psmove_reports(model, n, seed=0):
    from limbkit.devices.twins.psmove import PSMoveTwin

    twin = PSMoveTwin(model=model, realtime=False, seed=seed)
    from limbkit.devices.psmove_reader import PSMoveReader

    reader = PSMoveReader(twin)
    reader.configure()
    reports = []
    while len(reports) < n:
        report = twin.read(0.0)
        if report:
            reports.append((report, twin.sent[-1]))
    return reader, reports


CHECKED_PSMOVE_BYTES = {psmove.ZCM1: (0x00, 0x04, 0x0C, 0x25), psmove.ZCM2: (0x00, 0x04, 0x0C, 0x25, 0x27, 0x28)}
"""Bytes of an input report with redundancy: report id, sequence nibble (with buttons), battery code, the
temperature's high byte and, on a ZCM2, the timestamp copies. The sensor words have none (see
:func:`limbkit.devices.psmove.implausible_input`)."""


@pytest.mark.parametrize("model", [psmove.ZCM1, psmove.ZCM2])
def test_psmove_report_with_corrupted_bytes_is_refused_or_decodes_to_what_was_sent(model):
    reader, reports = _psmove_reports(model, 600)
    rng = random.Random(model)
    recorded = []
    corrupted_at = set()
    for index, (report, _sent) in enumerate(reports):
        data = bytearray(report)
        if index % 3 == 1:
            for position in rng.sample(CHECKED_PSMOVE_BYTES[model], rng.randint(1, 3)):
                data[position] = (data[position] + rng.randint(1, 255)) & 0xFF
            corrupted_at.add(index)
        recorded += [(index, s) for s in reader._decode(bytes(data), float(index))]
    recorded += [(None, s) for s in reader._flush_held()]
    sent_values = [
        {
            "acc": s.accel_frames[k],
            "gyr": s.gyro_frames[k],
            "counter": (s.sequence,),
            **({"mag": s.magnetometer} if model == psmove.ZCM1 else {}),
        }
        for _, s in reports
        for k in ((0, 1) if model == psmove.ZCM1 else (0,))
    ]
    got = [s.values for _, s in recorded]
    # every recorded sample is one that was sent, in order, and none twice
    positions = [sent_values.index(v) for v in got]
    assert positions == sorted(set(positions))
    assert reader.stats.corrupt > 0 and len(got) > 0.6 * len(sent_values)


def test_psmove_battery_temperature_and_timestamp_copy_are_checked():
    _, reports = _psmove_reports(psmove.ZCM2, 1)
    report, sent = reports[0]
    assert psmove.implausible_input(psmove.decode_input(report), report) is None
    for position, value in ((0x0C, 0x42), (0x25, 0x00), (0x25, 0xFF), (0x27, report[0x27] ^ 1)):
        bad = bytearray(report)
        bad[position] = value
        assert psmove.implausible_input(psmove.decode_input(bytes(bad)), bytes(bad)) is not None, hex(position)


def test_psmove_sequence_skip_is_held_until_its_successor_confirms_it():
    """A report after a lost one is kept once the next report follows it; a report whose sequence nibble was
    corrupted (5 read as 9) is dropped when the next report does not follow it, and counted."""
    reader, reports = _psmove_reports(psmove.ZCM2, 8)
    bogus = bytearray(reports[5][0])
    bogus[4] = (bogus[4] & 0xF0) | 9
    out = []
    for report in (
        reports[0][0],
        reports[1][0],
        reports[3][0],
        reports[4][0],
        bytes(bogus),
        reports[6][0],
        reports[7][0],
    ):
        out += [s.counter for s in reader._decode(report, 0.0)]
    assert out == [0, 1, 3, 4, 6, 7]
    assert reader.stats.corrupt == 1 and reader.stats.missed == 2


def test_psmove_report_held_for_its_sequence_is_kept_at_the_end_of_the_stream():
    reader, reports = _psmove_reports(psmove.ZCM2, 4)
    assert [s.counter for r in (0, 1, 3) for s in reader._decode(reports[r][0], 0.0)] == [0, 1]
    assert [s.counter for s in reader._flush_held()] == [3]


# ------------------------------------------------------------------------------------------------ Wii Remote


def _wiimote():
    from limbkit.devices.twins.wiimote import WiimoteTwin
    from limbkit.devices.wiimote_reader import WiimoteReader

    twin = WiimoteTwin(realtime=False)
    reader = WiimoteReader(twin)
    reader.configure()
    return twin, reader


def test_wiimote_report_with_corrupted_id_or_motionplus_flags_is_refused_or_decodes_to_what_was_sent():
    """The report id and the MotionPlus frame's flag bits (byte 5 bits 0-1) are the only redundancy of a Wii
    report: corrupting them gives no sample or the sample sent. The accelerometer and gyroscope bytes have none:
    any value is a possible reading."""
    twin, reader = _wiimote()
    rng = random.Random(5)
    checked = 0
    while checked < 400:
        before = len(twin.sent)
        report = twin.read(0.0)
        if not report or len(twin.sent) == before:
            continue
        truth = twin.sent[-1].values
        data = bytearray(report)
        if rng.random() < 0.5:
            data[0] = rng.choice([v for v in range(256) if v != data[0]])
        else:
            data[11] ^= rng.randint(1, 3)  # MotionPlus byte 5: the invalid-frame and MotionPlus-data bits
        sample = reader._handle(bytes(data), 0.0)
        assert sample is None or sample.values == truth
        checked += 1
    assert reader.stats.corrupt >= 350


def test_wiimote_data_report_of_another_mode_is_corrupt():
    twin, reader = _wiimote()
    before = reader.stats.corrupt
    assert reader._handle(wiimote.encode_input(wiimote.WiimoteData(0x31, 0, (512, 512, 512))), 0.0) is None
    assert reader.stats.corrupt == before + 1
