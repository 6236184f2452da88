"""False-accept rate of the device readers on corrupted bytes: Xsens MTx and Xbus Master, PS Move, Wii Remote.

Frames are generated offline from the twins' sample values (the six-position session a twin plays), without
real-time pacing: each one encoded as the device sends it, every byte replaced with probability ``p`` by a
random different byte (as the twins' ``corrupt_fraction`` does), and the result fed through the same reader path
the recorder uses (``Reader.poll`` on a transport). For the Xsens devices the byte stream is cut into reads of
random length, as a serial port delivers it; PS Move and Wii reports arrive one per read, as HID delivers them.
Each accepted sample is matched to the sent sample with the same counter (the MTx's 16-bit sample counter; for
the HID devices the position in the report sequence, the 4-bit PS Move sequence number and the Wii report order
being too short to identify a sample) and compared under three criteria:

(a) any bit differs;
(b) some channel differs by more than the device's resolution: one ADC count of the sensor (MTx calibrated data:
    the 16-bit ADC over the full scale, +-50 m/s^2, +-1200 deg/s, +-2 field units; raw counts, PS Move, Wii: one
    count), for the MTx orientation one float32 step of a component (2^-23);
(c) some channel differs by more than the sensor's per-sample noise (1 sigma, SENSORS.md: MTx accelerometer
    0.002 m/s^2/sqrt(Hz) over its 30 Hz bandwidth, gyroscope 0.1 deg/s/sqrt(Hz) over 40 Hz, magnetometer 0.5 mGauss
    of a 500 mGauss field, orientation 0.05 deg angular resolution; in counts for raw data, PS Move and Wii),
    i.e. a change a plausibility check could see at all.

For the wrong samples it also reports which bytes of the changed float32 values differ (only the lowest mantissa
byte, the two lowest, or higher) and the largest change per channel.

Usage: ``python benchmarks/corruption.py [--frames N] [--rates 0.01 0.05] [--only NAME ...] [--out FILE]``.
Prints a table and writes the figures as JSON (default ``reports/results/corruption_decoders.json``). It takes
several minutes at the default 10^6 frames per case; never part of the tests
(``tests/devices/test_integrity_decoders.py`` runs a small version of the same code).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import struct
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

# The imports below need the repository on sys.path (set just above) when run as a script.
from limbkit.devices import psmove, xsens  # noqa: E402
from limbkit.devices.errors import DeviceDisconnected  # noqa: E402
from limbkit.devices.psmove_reader import PSMoveReader  # noqa: E402
from limbkit.devices.transport import Transport  # noqa: E402
from limbkit.devices.twins.psmove import PSMoveTwin  # noqa: E402
from limbkit.devices.twins.source import _rows_of, twin_recording  # noqa: E402
from limbkit.devices.twins.wiimote import WiimoteTwin  # noqa: E402
from limbkit.devices.twins.xsens import mtdata_sample  # noqa: E402
from limbkit.devices.wiimote_reader import WiimoteReader  # noqa: E402
from limbkit.devices.xsens_reader import MTxReader, XbusMasterReader  # noqa: E402

DEFAULT_OUT = REPO / "reports" / "results" / "corruption_decoders.json"

# (b) resolution and (c) per-sample noise of each MTx channel kind (calibrated units, or counts in raw mode)
MTX_RESOLUTION = {
    "acc": 100.0 / 65536.0,  # m/s^2: 16-bit ADC over +-50 m/s^2
    "gyr": math.radians(2400.0) / 65536.0,  # rad/s: 16-bit ADC over +-1200 deg/s
    "mag": 4.0 / 65536.0,  # field units: 16-bit ADC over +-2
    "ori": 2.0**-23,  # one float32 step of a component in [0.5, 1)
    "temp": 1.0 / 16.0,
    "counter": 0.0,
}
MTX_NOISE = {
    "acc": 0.002 * math.sqrt(1.57 * 30.0),  # 0.0137 m/s^2
    "gyr": math.radians(0.1) * math.sqrt(1.57 * 40.0),  # 0.0138 rad/s
    "mag": 0.5 / 500.0,  # 1e-3 of the normalised field
    "ori": math.radians(0.05) / 2.0,  # a component moves by half the angle
    "temp": 0.5,
    "counter": 0.0,
}
RAW_RESOLUTION = {"acc": 1.0, "gyr": 1.0, "mag": 1.0, "temp": 1.0, "counter": 0.0}
RAW_NOISE = {
    kind: MTX_NOISE[kind] / step
    for kind, step in (("acc", 100.0 / 65536.0), ("gyr", math.radians(2400.0) / 65536.0), ("mag", 4.0 / 65536.0))
}
RAW_NOISE.update({"temp": 1.0, "counter": 0.0})


class ChunkTransport(Transport):
    """A transport that plays a list of reads, then one empty read (the line goes idle), then goes away."""

    def __init__(self, reads, *, packet: bool) -> None:
        self._reads = iter(reads)
        self.packet = packet
        self.description = "corruption benchmark"
        self._idle_given = False

    def read(self, timeout_s: float) -> bytes:
        for chunk in self._reads:
            return chunk
        if not self._idle_given:
            self._idle_given = True
            return b""
        raise DeviceDisconnected("corruption benchmark: end of the generated stream")

    def write(self, data: bytes) -> None:
        pass


def corrupt(data: bytes, p: float, rng: np.random.Generator) -> tuple[bytes, np.ndarray]:
    """Each byte replaced with probability ``p`` by a different random byte; returns the bytes and the hit
    positions."""
    array = np.frombuffer(data, dtype=np.uint8).copy()
    hit = np.flatnonzero(rng.random(array.size) < p)
    array[hit] = (array[hit].astype(np.int64) + rng.integers(1, 256, size=hit.size)) & 0xFF
    return array.tobytes(), hit


@dataclass
class Tally:
    """What one case at one byte-error rate gave."""

    frames_sent: int = 0
    frames_corrupted: int = 0
    samples_accepted: int = 0
    samples_lost: int = 0
    intact_frames_lost: int = 0
    """Frames with no byte corrupted that were not recorded (a false frame swallowed them)."""
    wrong_any_bit: int = 0
    wrong_beyond_resolution: int = 0
    wrong_beyond_noise: int = 0
    wrong_counter: int = 0
    reader_corrupt: int = 0
    reader_skipped_bytes: int = 0
    wrong_bytes: dict = field(
        default_factory=lambda: {
            "lowest mantissa byte only": 0,
            "two lowest bytes": 0,
            "higher bytes": 0,
            "integer or counter": 0,
        }
    )
    largest_change: dict = field(default_factory=dict)
    examples: list = field(default_factory=list)
    seconds: float = 0.0

    def as_dict(self, p: float) -> dict:
        sent = max(self.frames_sent, 1)
        out = {"byte_error_rate": p, **{k: v for k, v in self.__dict__.items() if k != "seconds"}}
        out["wrong_per_million_frames"] = {
            "any_bit": 1e6 * self.wrong_any_bit / sent,
            "beyond_resolution": 1e6 * self.wrong_beyond_resolution / sent,
            "beyond_noise": 1e6 * self.wrong_beyond_noise / sent,
        }
        out["seconds"] = round(self.seconds, 1)
        return out


def _changed_bytes(got: float, sent: float) -> str:
    a, b = struct.pack(">f", got), struct.pack(">f", sent)
    differing = [k for k in range(4) if a[k] != b[k]]
    if differing == [3]:
        return "lowest mantissa byte only"
    if differing and min(differing) >= 2:
        return "two lowest bytes"
    return "higher bytes"


def compare(values: dict, truth: dict, resolution: dict, noise: dict, tally: Tally, floats: bool) -> None:
    """Add one accepted sample's comparison with what was sent to ``tally``."""
    if values == truth:
        return
    tally.wrong_any_bit += 1
    beyond_resolution = beyond_noise = False
    worst_class = None
    for key, got in values.items():
        sent = truth[key]
        if got == sent:
            continue
        kind = key.rsplit("_", 1)[-1]
        if kind == "counter":
            tally.wrong_counter += 1
            beyond_resolution = beyond_noise = True
            worst_class = "integer or counter"
            continue
        change = max(abs(g - s) for g, s in zip(got, sent, strict=True))
        previous = tally.largest_change.get(kind, 0.0)
        tally.largest_change[kind] = max(previous, change)
        beyond_resolution |= change > resolution[kind]
        beyond_noise |= change > noise[kind]
        if floats:
            for g, s in zip(got, sent, strict=True):
                if g != s:
                    klass = _changed_bytes(g, s)
                    if (
                        worst_class is None
                        or klass == "higher bytes"
                        or (klass == "two lowest bytes" and worst_class == "lowest mantissa byte only")
                    ):
                        worst_class = klass
        else:
            worst_class = "integer or counter"
    tally.wrong_bytes[worst_class or "higher bytes"] += 1
    tally.wrong_beyond_resolution += beyond_resolution
    tally.wrong_beyond_noise += beyond_noise
    if len(tally.examples) < 5:
        tally.examples.append(
            {"sent": {k: list(v) for k, v in truth.items()}, "recorded": {k: list(v) for k, v in values.items()}}
        )


# ----------------------------------------------------------------------------------------------------------------
# Xsens MTx and Xbus Master
# ----------------------------------------------------------------------------------------------------------------


@dataclass
class XsensCase:
    name: str
    output_mode: int
    mts: int | None  # None: one MTx connected directly

    def reader(self, transport):
        if self.mts is None:
            return MTxReader(transport, output_mode=self.output_mode, output_settings=0x00000001)
        return XbusMasterReader(transport, output_mode=self.output_mode, output_settings=0x00000001, mts=self.mts)

    def templates(self):
        """Per sample of the session: the payload with counter 0, the counter's offset, and the values the
        reader gives for it (without the counter)."""
        mts = 1 if self.mts is None else self.mts
        recordings = [twin_recording("mtx", seed=0)] + [
            twin_recording("mtx", tracksys=f"mtx{i}", seed=i - 1) for i in range(2, mts + 1)
        ]
        rows = [_rows_of(recording) for recording in recordings]
        n = min(len(r) for r in rows)
        decoder = self.reader(ChunkTransport([], packet=False))
        if self.mts is None:
            layout = xsens.mtdata_layout(self.output_mode, 0x00000001)

            def payload(k, counter):
                return xsens.encode_mtdata(mtdata_sample(layout, rows[0][k], counter), layout)
        else:
            layout = xsens.mtdata_layout(self.output_mode, 0x00000001, sample_counter=False)

            def payload(k, counter):
                blocks = tuple(mtdata_sample(layout, rows[i][k], None) for i in range(mts))
                return xsens.encode_master_mtdata(xsens.MasterMTData(counter, blocks), [layout] * mts)

        zero, one = payload(0, 0), payload(0, 0x0101)
        offset = next(i for i in range(len(zero)) if zero[i] != one[i])
        templates, truths = [], []
        for k in range(n):
            body = payload(k, 0)
            values, _, _ = decoder._decode_data(body)
            values.pop("counter", None)
            templates.append(body)
            truths.append(values)
        return templates, offset, truths


def run_xsens(case: XsensCase, n_frames: int, p: float, seed: int) -> Tally:
    """Generate, corrupt and read ``n_frames`` MTData frames of ``case`` at byte-error rate ``p``."""
    started = time.perf_counter()
    templates, offset, truths = _templates(case)
    raw = case.output_mode & xsens.MODE_RAW
    resolution, noise = (RAW_RESOLUTION, RAW_NOISE) if raw else (MTX_RESOLUTION, MTX_NOISE)
    rng = np.random.default_rng(seed)
    tally = Tally(frames_sent=n_frames)
    n_rows = len(templates)

    def frames():
        for k in range(n_frames):
            body = bytearray(templates[k % n_rows])
            body[offset : offset + 2] = (k % 65536).to_bytes(2, "big")
            yield xsens.encode_frame(xsens.MID.MTDATA, bytes(body))

    hit_frames: set[int] = set()

    def reads():
        block, first = [], 0
        for k, frame in enumerate(frames()):
            block.append(frame)
            if len(block) == 4096:
                yield from _cut(block, first)
                block, first = [], k + 1
        if block:
            yield from _cut(block, first)

    def _cut(block, first):
        data = b"".join(block)
        corrupted, hit = corrupt(data, p, rng)
        length = len(block[0])
        hit_frames.update((first + np.unique(hit // length)).tolist())
        tally.frames_corrupted += len(np.unique(hit // length))
        position = 0
        sizes = rng.integers(1, 513, size=len(corrupted) // 64 + 2)
        for size in sizes:
            if position >= len(corrupted):
                break
            yield corrupted[position : position + int(size)]
            position += int(size)

    reader = case.reader(ChunkTransport(reads(), packet=False))
    last_k = -1
    matched = set()
    while True:
        try:
            samples = reader.poll(0.0)
        except DeviceDisconnected:
            break
        for sample in samples:
            tally.samples_accepted += 1
            counter = sample.counter
            k = last_k + 1 + ((counter - (last_k + 1)) % 65536)
            values = dict(sample.values)
            values.pop("counter", None)
            if k >= n_frames:
                tally.wrong_any_bit += 1
                tally.wrong_beyond_resolution += 1
                tally.wrong_beyond_noise += 1
                tally.wrong_counter += 1
                continue
            before = tally.wrong_any_bit
            compare(values, truths[k % n_rows], resolution, noise, tally, floats=not raw)
            if tally.wrong_any_bit == before:
                last_k = k
                matched.add(k)
    tally.samples_lost = n_frames - len(matched)
    tally.intact_frames_lost = sum(1 for k in range(n_frames) if k not in matched and k not in hit_frames)
    tally.reader_corrupt = reader.stats.corrupt
    tally.reader_skipped_bytes = reader.stats.skipped_bytes
    tally.seconds = time.perf_counter() - started
    return tally


_TEMPLATE_CACHE: dict = {}


def _templates(case: XsensCase):
    key = (case.output_mode, case.mts)
    if key not in _TEMPLATE_CACHE:
        _TEMPLATE_CACHE[key] = case.templates()
    return _TEMPLATE_CACHE[key]


XSENS_CASES = {
    "mtx-calibrated-quaternion": XsensCase("mtx-calibrated-quaternion", 0x0006, None),
    "mtx-raw": XsensCase("mtx-raw", xsens.MODE_RAW, None),
    "xbus-master-3-mtx": XsensCase("xbus-master-3-mtx", 0x0006, 3),
}


# ----------------------------------------------------------------------------------------------------------------
# PS Move and Wii Remote (HID: one report per read)
# ----------------------------------------------------------------------------------------------------------------

HID_RESOLUTION = {"acc": 1.0, "gyr": 1.0, "mag": 1.0, "flag": 0.0, "counter": 0.0}
"""Counts: one ADC count is the resolution of every HID channel."""
HID_NOISE = {"acc": 2.0, "gyr": 2.0, "mag": 2.0, "flag": 0.0, "counter": 0.0}
"""Per-sample noise in counts [stand-in: SENSORS.md has no noise figure for the PS Move's or the MotionPlus's
parts, and the ADXL330's 280 ug/sqrt(Hz) over a 50 Hz band is about 0.2 count; 2 counts is taken for all]."""


def run_psmove(model: str, n_reports: int, p: float, seed: int) -> Tally:
    """PS Move input reports of the twin, corrupted, through the reader's report handling (``_decode``, what
    ``poll`` calls for each report it reads); a sample is matched to the report and half-frame it came from."""
    started = time.perf_counter()
    twin = PSMoveTwin(model=model, realtime=False)
    reader = PSMoveReader(twin)
    reader.configure()
    reader.rate_hz = 2.0  # host times below are report indices: half-frame 0 lands on index - 0.5
    rng = np.random.default_rng(seed)
    tally = Tally(frames_sent=n_reports)
    truths, matched = [], set()
    for index in range(n_reports):
        report = b""
        while not report:
            report = twin.read(0.0)
        truths.append(twin.sent[-1])
        corrupted, hit = corrupt(report, p, rng)
        tally.frames_corrupted += bool(hit.size)
        for sample in reader._decode(corrupted, float(index)):
            tally.samples_accepted += 1
            k = math.ceil(sample.host_time_s)
            frame = 1 if model == psmove.ZCM1 and sample.host_time_s == k else 0
            sent = truths[k]
            truth = {"acc": sent.accel_frames[frame], "gyr": sent.gyro_frames[frame]}
            if model == psmove.ZCM1:
                truth["mag"] = sent.magnetometer
            truth["counter"] = (sent.sequence,)
            before = tally.wrong_any_bit
            compare(sample.values, truth, HID_RESOLUTION, HID_NOISE, tally, floats=False)
            if tally.wrong_any_bit == before:
                matched.add((k, frame))
    per_report = 2 if model == psmove.ZCM1 else 1
    tally.samples_lost = n_reports * per_report - len(matched)
    tally.reader_corrupt = reader.stats.corrupt
    tally.seconds = time.perf_counter() - started
    return tally


def run_wiimote(n_reports: int, p: float, seed: int) -> Tally:
    """Wii Remote + MotionPlus data reports (0x35) of the twin, corrupted, through the reader's report handling
    (``_handle``, what ``poll`` calls for each report it reads)."""
    started = time.perf_counter()
    twin = WiimoteTwin(realtime=False)
    reader = WiimoteReader(twin)
    reader.configure()
    rng = np.random.default_rng(seed)
    tally = Tally(frames_sent=n_reports)
    matched = set()
    index = 0
    while index < n_reports:
        sent_before = len(twin.sent)
        report = twin.read(0.0)
        if not report or len(twin.sent) == sent_before:
            continue  # a status report or a reply, not a data report
        truth = twin.sent[-1].values
        corrupted, hit = corrupt(report, p, rng)
        tally.frames_corrupted += bool(hit.size)
        sample = reader._handle(corrupted, float(index))
        if sample is not None:
            tally.samples_accepted += 1
            before = tally.wrong_any_bit
            compare(sample.values, truth, HID_RESOLUTION, HID_NOISE, tally, floats=False)
            if tally.wrong_any_bit == before:
                matched.add(index)
        index += 1
    tally.samples_lost = n_reports - len(matched)
    tally.reader_corrupt = reader.stats.corrupt
    tally.seconds = time.perf_counter() - started
    return tally


HID_CASES = {
    "psmove-zcm1": lambda n, p, seed: run_psmove("ZCM1", n, p, seed),
    "psmove-zcm2": lambda n, p, seed: run_psmove("ZCM2", n, p, seed),
    "wiimote-motionplus": run_wiimote,
}


# ----------------------------------------------------------------------------------------------------------------
# main
# ----------------------------------------------------------------------------------------------------------------


def run_case(name: str, n_frames: int, p: float, seed: int = 1) -> Tally:
    if name in XSENS_CASES:
        return run_xsens(XSENS_CASES[name], n_frames, p, seed)
    return HID_CASES[name](n_frames, p, seed)


def all_cases() -> list[str]:
    return list(XSENS_CASES) + list(HID_CASES)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--frames", type=int, default=1_000_000, help="frames (reports) per case and rate")
    parser.add_argument("--hid-frames", type=int, default=200_000, help="reports per PS Move / Wii case and rate")
    parser.add_argument("--rates", type=float, nargs="+", default=[0.01, 0.05], help="byte error probabilities")
    parser.add_argument("--only", action="append", metavar="NAME", help=f"cases to run, of {all_cases()}")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="JSON file of the figures")
    args = parser.parse_args(argv)
    names = args.only or all_cases()
    results = {"description": __doc__.split("\n\n")[0], "python": platform.python_version(), "cases": {}}
    print(
        f"{'case':28s} {'p':>5s} {'sent':>9s} {'accepted':>9s} {'lost':>8s} {'wrong(a)':>9s} {'wrong(b)':>9s} "
        f"{'wrong(c)':>9s} {'s':>6s}"
    )
    for name in names:
        n = args.frames if name in XSENS_CASES else args.hid_frames
        for p in args.rates:
            tally = run_case(name, n, p, args.seed)
            results["cases"].setdefault(name, []).append(tally.as_dict(p))
            print(
                f"{name:28s} {p:5.2f} {tally.frames_sent:9d} {tally.samples_accepted:9d} {tally.samples_lost:8d} "
                f"{tally.wrong_any_bit:9d} {tally.wrong_beyond_resolution:9d} {tally.wrong_beyond_noise:9d} "
                f"{tally.seconds:6.0f}",
                flush=True,
            )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1, default=float) + "\n")
    print(f"figures written to {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
