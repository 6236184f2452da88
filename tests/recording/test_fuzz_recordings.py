"""Mutated recordings are refused or read back equal: a changed value is never accepted silently.

Recordings of several devices are written with :func:`limbkit.recording.write_recording`; then one file of one
recording at a time (motion.tsv, channels.tsv, channels.json, motion.json, events.tsv, events.json) gets one
mutation -- a bit flip, a digit changed to another, bytes inserted or deleted, a truncation, a duplicated or
swapped line, two cells swapped -- and is read in this process. The outcome must be a
:class:`~limbkit.recording.RecordingFormatError` (its subclass :class:`~limbkit.recording.RecordingChangedError`
included) or a recording whose samples, channels, meta, events and sidecars equal the original's bit for bit: no
other exception, no silent change.
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from limbkit.recording import Recording, RecordingFormatError, read_recording, write_recording

RAW = Path(__file__).resolve().parents[2] / "data" / "raw" / "sub-bench" / "motion"
ROWS = 40
SEEDED_MUTATIONS = 480
HYPOTHESIS_MUTATIONS = 120
SUFFIXES = ("motion.tsv", "channels.tsv", "channels.json", "motion.json", "events.tsv", "events.json")


def _raw_device() -> Recording:
    """Raw counts, a counter, events with an extra column and its description."""
    rng = np.random.default_rng(11)
    time_s = np.arange(ROWS) / 30.0
    time_s[7] = time_s[6]  # tied host times
    events = pd.DataFrame(
        {
            "onset": [0.0, 0.4],
            "duration": [0.4, 0.0],
            "trial_type": ["pose_z_up", "samples_missed"],
            "missed": pd.Series([None, 3], dtype="object"),
        }
    )
    recording = Recording.from_arrays(
        "psmove1",
        30.0,
        time_s,
        {
            ("hand", "acc"): rng.integers(-32768, 32768, size=(ROWS, 3)),
            ("hand", "gyr"): rng.integers(-32768, 32768, size=(ROWS, 3)),
            ("hand", "counter"): np.arange(ROWS) % 16,
        },
        units={"acc": "n/a", "gyr": "n/a", "counter": "n/a"},
        raw_units={"acc": "count", "gyr": "count"},
        meta={"Manufacturer": "Sony", "limbkit": {"synthetic": False, "device": "psmove"}},
        events=events,
        task_name="sixpos",
    )
    recording.events_sidecar = {
        "missed": {"Description": "samples lost before this event"},
        "trial_type": {"Levels": {"pose_z_up": "z axis up", "samples_missed": "a gap"}},
    }
    return recording


def _si_device() -> Recording:
    """Physical units with NaN, infinities and awkward floats, a quaternion in a described frame."""
    rng = np.random.default_rng(12)
    gyr = rng.normal(size=(ROWS, 3))
    gyr[3] = [np.nan, np.inf, -0.0]
    gyr[4] = [5e-324, 1.7976931348623157e308, 2.2250738585072014e-308]
    q = rng.normal(size=(ROWS, 4))
    recording = Recording.from_arrays(
        "mtx1",
        100.0,
        np.arange(ROWS) / 100.0,
        {
            ("forearm", "gyr"): gyr,
            ("forearm", "ori"): q / np.linalg.norm(q, axis=1, keepdims=True),
            ("forearm", "temp"): rng.normal(30.0, 1.0, size=ROWS),
        },
        units={"gyr": "rad/s", "temp": "oC"},
        reference_frame={"ori": "enu"},
        events=pd.DataFrame({"onset": [0.1], "duration": [np.inf], "trial_type": ["rest"]}),
        meta={"limbkit": {"synthetic": True, "generator": "test", "seed": 12, "values": [0.1, 1e-05]}},
        task_name="turn",
    )
    recording.channels_sidecar = {
        "reference_frame": {"Levels": {"enu": {"Description": "east-north-up", "SpatialAxes": "RFU"}}}
    }
    return recording


def _from_data_raw(tracksys: str) -> Recording | None:
    """The first rows of a simulated six-position recording of ``data/raw``, when the dataset is there."""
    path = RAW / f"sub-bench_task-sixpos_tracksys-{tracksys}_motion.tsv"
    if not path.is_file():
        return None
    recording = read_recording(path)
    recording.samples = recording.samples.iloc[:ROWS]
    recording.events = recording.events[recording.events["onset"] <= recording.time[-1]].reset_index(drop=True)
    return recording


@dataclass
class Source:
    motion: Path
    original: Recording
    files: dict[str, bytes]


@pytest.fixture(scope="module")
def sources(tmp_path_factory) -> list[Source]:
    folder = tmp_path_factory.mktemp("fuzz")
    recordings = [_raw_device(), _si_device()] + [
        r for r in map(_from_data_raw, ("mtx1", "wiimote1", "phone1")) if r is not None
    ]
    out = []
    for number, recording in enumerate(recordings):
        stem = f"sub-01_task-fuzz_tracksys-{recording.tracksys}_run-{number}"
        write_recording(recording, folder, stem)
        motion = folder / f"{stem}_motion.tsv"
        files = {
            suffix: (folder / f"{stem}_{suffix}").read_bytes()
            for suffix in SUFFIXES
            if (folder / f"{stem}_{suffix}").exists()
        }
        out.append(Source(motion, read_recording(motion), files))
    return out


def _bits_equal(a: np.ndarray, b: np.ndarray) -> bool:
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype.kind == "f":
        return np.array_equal(a.view(np.int64), b.view(np.int64))
    return np.array_equal(a, b)


def same_recording(a: Recording, b: Recording) -> bool:
    """Equal samples (bits, dtypes, times), channels, meta, events and sidecars."""
    return (
        a.tracksys == b.tracksys
        and list(a.samples.columns) == list(b.samples.columns)
        and _bits_equal(a.time, b.time)
        and all(_bits_equal(a.samples[c].to_numpy(), b.samples[c].to_numpy()) for c in a.samples.columns)
        and a.channels.equals(b.channels)
        and a.meta == b.meta
        and a.events.equals(b.events)
        and list(a.events.dtypes) == list(b.events.dtypes)
        and a.channels_sidecar == b.channels_sidecar
        and a.events_sidecar == b.events_sidecar
    )


_INSERTABLE = b'0123456789.-+e\t\n n/a{}[]",:'
MUTATIONS = ("flip", "digit", "insert", "delete", "truncate", "duplicate_line", "swap_lines", "swap_cells")


def mutate(data: bytes, kind: str, rng: random.Random) -> bytes:
    """One mutation of ``data`` (may return ``data`` unchanged when the kind does not apply)."""
    if not data:
        return data
    at = rng.randrange(len(data))
    if kind == "flip":
        return data[:at] + bytes([data[at] ^ (1 << rng.randrange(8))]) + data[at + 1 :]
    if kind == "digit":  # "0.2487" -> "0.2411": still a number, another value
        digits = [k for k, byte in enumerate(data) if 48 <= byte <= 57]
        if not digits:
            return data
        k = rng.choice(digits)
        return data[:k] + bytes([48 + (data[k] - 48 + rng.randrange(1, 10)) % 10]) + data[k + 1 :]
    if kind == "insert":
        extra = bytes(
            rng.choice(_INSERTABLE) if rng.random() < 0.8 else rng.randrange(256) for _ in range(rng.randint(1, 8))
        )
        return data[:at] + extra + data[at:]
    if kind == "delete":
        return data[:at] + data[at + rng.randint(1, 8) :]
    if kind == "truncate":
        return data[:at]
    lines = data.split(b"\n")
    if kind == "duplicate_line":
        k = rng.randrange(len(lines))
        return b"\n".join(lines[: k + 1] + [lines[k]] + lines[k + 1 :])
    if kind == "swap_lines":
        if len(lines) < 3:
            return data
        i, j = rng.sample(range(len(lines) - 1), 2)
        lines[i], lines[j] = lines[j], lines[i]
        return b"\n".join(lines)
    if kind == "swap_cells":
        k = rng.randrange(len(lines))
        cells = lines[k].split(b"\t")
        if len(cells) < 2:
            return data
        i, j = rng.sample(range(len(cells)), 2)
        cells[i], cells[j] = cells[j], cells[i]
        lines[k] = b"\t".join(cells)
        return b"\n".join(lines)
    raise ValueError(kind)


def read_mutated(source: Source, suffix: str, kind: str, rng: random.Random) -> str:
    """Apply one mutation, read, restore; returns "refused", "equal" or "unchanged" (the mutation was a no-op)."""
    path = source.motion.with_name(source.motion.name.replace("motion.tsv", suffix))
    original = source.files[suffix]
    mutated = mutate(original, kind, rng)
    if mutated == original:
        return "unchanged"
    path.write_bytes(mutated)
    try:
        recording = read_recording(source.motion)
    except RecordingFormatError:
        return "refused"
    finally:
        path.write_bytes(original)
    assert same_recording(recording, source.original), (
        f"silent change: {kind} of {path.name} was read as a different recording ({mutated[:200]!r}...)"
    )
    return "equal"


def run_seeded(sources: list[Source], count: int, seed: int) -> dict[str, int]:
    rng = random.Random(seed)
    outcomes = {"refused": 0, "equal": 0, "unchanged": 0}
    done = 0
    while done < count:
        source = rng.choice(sources)
        suffix = rng.choice(sorted(source.files))
        outcome = read_mutated(source, suffix, rng.choice(MUTATIONS), rng)
        outcomes[outcome] += 1
        done += outcome != "unchanged"
    return outcomes


def test_seeded_mutations_are_refused_or_read_back_equal(sources):
    outcomes = run_seeded(sources, SEEDED_MUTATIONS, seed=20261222)
    print(
        f"\n{SEEDED_MUTATIONS} mutated recordings: {outcomes['refused']} refused, {outcomes['equal']} read back "
        f"equal, 0 silent changes"
    )
    assert outcomes["refused"] + outcomes["equal"] == SEEDED_MUTATIONS
    assert outcomes["refused"] > 0.9 * SEEDED_MUTATIONS  # nearly every byte change changes what is read
    for source in sources:  # every file was restored
        assert same_recording(read_recording(source.motion), source.original)


@settings(max_examples=HYPOTHESIS_MUTATIONS, deadline=None)
@given(
    which=st.integers(0, 99),
    suffix=st.sampled_from(SUFFIXES),
    kind=st.sampled_from(MUTATIONS),
    seed=st.integers(0, 2**32 - 1),
)
def test_hypothesis_mutations_are_refused_or_read_back_equal(sources, which, suffix, kind, seed):
    source = sources[which % len(sources)]
    if suffix not in source.files:
        suffix = "motion.tsv"
    read_mutated(source, suffix, kind, random.Random(seed))


def test_the_mutation_sources_cover_several_devices(sources):
    assert {s.original.tracksys for s in sources} >= {"psmove1", "mtx1"}
    assert all(source.original.n_samples == ROWS for source in sources)
