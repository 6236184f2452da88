"""Tests of limbkit.recording: the data model and its BIDS-motion files.

Round trips are checked bit for bit against the arrays the test itself made; file-format facts (no header,
``n/a`` for NaN, integer literals for counts, LATENCY time base) are checked on the raw text; every malformed
input must raise RecordingFormatError naming the file and the place.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from limbkit.recording import (
    CHANNEL_COLUMNS,
    CHANNEL_TYPES,
    Recording,
    RecordingFormatError,
    Session,
    bids_stem,
    channel_name_problem,
    list_sessions,
    parse_bids_filename,
    read_recording,
    read_session,
    restamp_recording,
    validate_dataset,
    write_dataset_description,
    write_participants,
    write_readme,
    write_session,
)

FS_HZ = 100.0
N = 40

# Float64 values whose text form is easy to get wrong: shortest-repr edge cases, signed zero, subnormals,
# the largest double, infinities.
AWKWARD_FLOATS = np.array(
    [
        0.1,
        1 / 3,
        -0.0,
        5e-324,
        2.2250738585072014e-308,
        1.7976931348623157e308,
        np.inf,
        -np.inf,
        np.pi * 1e-20,
        123456789.12345679,
        -2.5e16,
        1e22,
    ]
)


def _unit_quaternions(rng: np.random.Generator, n: int) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _raw_recording(rng: np.random.Generator) -> Recording:
    """A device in raw counts: int16-range accelerometer/gyro words, a 12-bit magnetometer, a counter."""
    time_s = np.arange(N) / FS_HZ
    arrays = {
        ("forearm", "acc"): rng.integers(-32768, 32768, size=(N, 3)),
        ("forearm", "gyr"): rng.integers(-32768, 32768, size=(N, 3)),
        ("forearm", "mag"): rng.integers(-2048, 2048, size=(N, 3)),
        ("forearm", "counter"): np.arange(N) % 16,
    }
    events = pd.DataFrame(
        {
            "onset": [0.0, 0.15],
            "duration": [0.15, 0.25],
            "trial_type": ["pose_x_up", "pose_x_down"],
        }
    )
    return Recording.from_arrays(
        "psmove1",
        FS_HZ,
        time_s,
        arrays,
        units={"acc": "n/a", "gyr": "n/a", "mag": "n/a", "counter": "n/a"},
        raw_units={"acc": "count", "gyr": "count", "mag": "count"},
        meta={
            "Manufacturer": "Sony",
            "ManufacturersModelName": "CECH-ZCM1",
            "limbkit": {
                "synthetic": True,
                "generator": "limbkit.sim",
                "generator_version": "0.1.0",
                "seed": 7,
                "device": "psmove",
                "true_parameters": {"acc_scale": [1.0, 0.99, 1.01]},
            },
        },
        events=events,
    )


def _truth_recording(rng: np.random.Generator) -> Recording:
    """SI floats with NaN gaps and awkward values, quaternions in the global frame, irregular times."""
    time_s = np.cumsum(rng.uniform(0.001, 0.02, size=N))
    acc = rng.normal(size=(N, 3)) * 9.81
    acc[: len(AWKWARD_FLOATS), 0] = AWKWARD_FLOATS
    acc[5, 1] = np.nan
    gyr = rng.normal(size=(N, 3))
    gyr[0, :] = np.nan
    events = pd.DataFrame(
        {
            "onset": [0.05, 0.2, 0.3],
            "duration": [0.1, np.nan, 0.0],
            "trial_type": ["turntable_45rpm", "rest", None],
            "speed_rpm": [45.0, np.nan, 33.3],
            "repetition": [1, 2, 3],
            "note": ["spin up", None, "spin down"],
        }
    )
    recording = Recording.from_arrays(
        "truth",
        FS_HZ,
        time_s,
        {
            ("forearm", "ori"): _unit_quaternions(rng, N),
            ("forearm", "acc"): acc,
            ("forearm", "gyr"): gyr,
            ("forearm", "temp"): np.full(N, 25.5),
        },
        units={"acc": "m/s^2", "gyr": "rad/s", "temp": "oC"},
        reference_frame={"ori": "global"},
        meta={
            "TaskDescription": "simulated turntable",
            "limbkit": {"synthetic": True, "generator": "limbkit.sim", "seed": 7},
        },
        events=events,
    )
    recording.events_sidecar = {"speed_rpm": {"Description": "turntable speed", "Units": "rpm"}}
    return recording


def _float_bits_equal(a: np.ndarray, b: np.ndarray) -> bool:
    """Same float64 bits everywhere, NaN matching NaN (NaN payloads are not kept by a text format)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
        return False
    keep = ~np.isnan(a)
    return np.array_equal(a[keep].view(np.uint64), b[keep].view(np.uint64))


def _assert_same_samples(original: Recording, read: Recording) -> None:
    assert list(read.samples.columns) == list(original.samples.columns)
    assert read.samples.index.name == "time"
    assert read.samples.index.dtype == np.float64
    assert _float_bits_equal(original.samples.index.to_numpy(), read.samples.index.to_numpy())
    for name in original.samples.columns:
        before, after = original.samples[name].to_numpy(), read.samples[name].to_numpy()
        if np.issubdtype(before.dtype, np.integer):
            assert after.dtype == np.int64, name
            assert np.array_equal(before, after), name
        else:
            assert after.dtype == np.float64, name
            assert _float_bits_equal(before, after), name


@pytest.fixture
def written(tmp_path):
    rng = np.random.default_rng(20200101)
    session = Session(
        subject="bench",
        task="calib",
        recordings={"psmove1": _raw_recording(rng), "truth": _truth_recording(rng)},
        acq_time="2020-03-01T09:30:00",
    )
    paths = write_session(session, tmp_path)
    return tmp_path, session, paths


# ---------------------------------------------------------------------------------------------------------------
# Round trips
# ---------------------------------------------------------------------------------------------------------------


def test_session_round_trip_is_lossless(written):
    root, session, _ = written
    back = read_session(root, "bench", "calib")
    assert sorted(back.recordings) == ["psmove1", "truth"]
    assert back.acq_time == "2020-03-01T09:30:00"
    for label, original in session.recordings.items():
        read = back.recordings[label]
        assert read.tracksys == label
        _assert_same_samples(original, read)
        pd.testing.assert_frame_equal(read.channels, original.channels)
        for key, value in original.meta.items():
            assert read.meta[key] == value, key
        assert read.meta["TaskName"] == "calib"  # filled from the session
        assert read.events_sidecar == original.events_sidecar


def test_events_round_trip_keeps_values_types_and_missing(written):
    root, session, _ = written
    original = session.recordings["truth"].events
    read = read_session(root, "bench", "calib").recordings["truth"].events
    assert list(read.columns) == ["onset", "duration", "trial_type", "speed_rpm", "repetition", "note"]
    assert _float_bits_equal(read["onset"], original["onset"])
    assert _float_bits_equal(read["duration"], original["duration"])
    assert _float_bits_equal(read["speed_rpm"], original["speed_rpm"])
    assert read["repetition"].dtype == np.int64 and read["repetition"].tolist() == [1, 2, 3]
    assert read["trial_type"].iloc[:2].tolist() == ["turntable_45rpm", "rest"]
    assert pd.isna(read["trial_type"].iloc[2])
    assert read["note"].iloc[0] == "spin up" and pd.isna(read["note"].iloc[1])


def test_meta_nested_limbkit_keys_survive(written):
    root, session, _ = written
    read = read_session(root, "bench", "calib").recordings["psmove1"]
    assert read.meta["limbkit"] == session.recordings["psmove1"].meta["limbkit"]
    assert read.meta["limbkit"]["true_parameters"]["acc_scale"] == [1.0, 0.99, 1.01]
    assert read.fs_hz == FS_HZ


def test_motion_json_channel_counts_match_the_channels(written):
    root, _, _ = written
    meta = json.loads((root / "sub-bench/motion/sub-bench_task-calib_tracksys-psmove1_motion.json").read_text())
    # 3 acc + 3 gyr + 3 mag + 1 counter, plus the time base.
    assert (meta["ACCELChannelCount"], meta["GYROChannelCount"], meta["MAGNChannelCount"]) == (3, 3, 3)
    assert meta["MISCChannelCount"] == 1 and meta["LATENCYChannelCount"] == 1
    assert meta["MotionChannelCount"] == 11
    assert meta["TrackedPointsCount"] == 1
    assert meta["SamplingFrequency"] == FS_HZ and meta["TaskName"] == "calib"
    assert meta["TrackingSystemName"] == "psmove1"
    assert meta["RecordingDuration"] == pytest.approx(N / FS_HZ)
    assert list(meta)[-1] == "limbkit"


def test_file_format_facts_on_the_raw_text(written):
    root, session, _ = written
    folder = root / "sub-bench" / "motion"
    truth = session.recordings["truth"]
    motion_lines = (folder / "sub-bench_task-calib_tracksys-truth_motion.tsv").read_text().splitlines()
    channel_lines = (folder / "sub-bench_task-calib_tracksys-truth_channels.tsv").read_text().splitlines()
    # No header: as many lines as samples, the first cell of the first line is the first time stamp.
    assert len(motion_lines) == N
    assert float(motion_lines[0].split("\t")[0]) == truth.time[0]
    # One column per channels row, the first row being the LATENCY time base in seconds.
    assert all(len(line.split("\t")) == len(channel_lines) - 1 for line in motion_lines)
    header = channel_lines[0].split("\t")
    assert header[:5] == ["name", "component", "type", "tracked_point", "units"]
    assert dict(zip(header, channel_lines[1].split("\t"), strict=True))["type"] == "LATENCY"
    assert channel_lines[1].split("\t")[:5] == ["time", "n/a", "LATENCY", "n/a", "s"]
    # NaN is written n/a (sample 0 has NaN gyro), never "nan".
    gyr_x_column = 1 + list(truth.samples.columns).index("forearm_gyr_x")
    assert motion_lines[0].split("\t")[gyr_x_column] == "n/a"
    assert "nan" not in "\n".join(motion_lines).lower().replace("n/a", "")
    # Counts are integer literals.
    raw_line = (folder / "sub-bench_task-calib_tracksys-psmove1_motion.tsv").read_text().splitlines()[1]
    assert all(cell.lstrip("-").isdigit() for cell in raw_line.split("\t")[1:])
    # raw_units is an extra column, so it is described in channels.json together with the frame levels.
    sidecar = json.loads((folder / "sub-bench_task-calib_tracksys-psmove1_channels.json").read_text())
    assert "raw_units" in sidecar
    assert set(sidecar["reference_frame"]["Levels"]) == {"local"}
    truth_sidecar = json.loads((folder / "sub-bench_task-calib_tracksys-truth_channels.json").read_text())
    assert set(truth_sidecar["reference_frame"]["Levels"]) == {"global", "local"}
    assert truth_sidecar["reference_frame"]["Levels"]["global"]["SpatialAxes"] == "FLU"  # north-west-up


def test_rewriting_what_was_read_gives_identical_files(written, tmp_path_factory):
    root, _, paths = written
    again = tmp_path_factory.mktemp("again")
    write_session(read_session(root, "bench", "calib"), again)
    for path in paths:
        relative = path.relative_to(root)
        assert (again / relative).read_bytes() == path.read_bytes(), relative


def test_scans_lists_every_recording_and_merges_later_writes(written):
    root, session, _ = written
    scans = root / "sub-bench" / "sub-bench_scans.tsv"
    lines = scans.read_text().splitlines()
    assert lines[0] == "filename\tacq_time"
    assert lines[1:] == [
        "motion/sub-bench_task-calib_tracksys-psmove1_motion.tsv\t2020-03-01T09:30:00",
        "motion/sub-bench_task-calib_tracksys-truth_motion.tsv\t2020-03-01T09:30:00",
    ]
    later = Session("bench", "turntable", run=2, recordings={"truth": session.recordings["truth"]})
    write_session(later, root)
    lines = scans.read_text().splitlines()
    assert len(lines) == 4
    assert "motion/sub-bench_task-turntable_tracksys-truth_run-2_motion.tsv\tn/a" in lines


def test_empty_events_still_write_a_header(tmp_path):
    rng = np.random.default_rng(1)
    recording = Recording.from_arrays(
        "mtx1", 50.0, np.arange(10) / 50.0, {("hand", "gyr"): rng.normal(size=(10, 3))}, units={"gyr": "rad/s"}
    )
    write_session(Session("01", "rest", recordings={"mtx1": recording}), tmp_path)
    events_file = tmp_path / "sub-01/motion/sub-01_task-rest_tracksys-mtx1_events.tsv"
    assert events_file.read_text() == "onset\tduration\ttrial_type\n"
    read = read_session(tmp_path, "01", "rest").recordings["mtx1"]
    assert len(read.events) == 0 and list(read.events.columns) == ["onset", "duration", "trial_type"]


def test_sessions_runs_and_listing(tmp_path):
    rng = np.random.default_rng(2)
    for subject, ses, task, run in [("01", "a", "elbow", 1), ("01", "a", "elbow", 2), ("02", None, "elbow", None)]:
        recording = Recording.from_arrays(
            "phone1", 100.0, np.arange(5) / 100.0, {("forearm", "acc"): rng.normal(size=(5, 3))}, units={"acc": "m/s^2"}
        )
        write_session(Session(subject, task, session=ses, run=run, recordings={"phone1": recording}), tmp_path)
    assert list_sessions(tmp_path) == [("01", "a", "elbow", 1), ("01", "a", "elbow", 2), ("02", None, "elbow", None)]
    assert (tmp_path / "sub-01/ses-a/motion/sub-01_ses-a_task-elbow_tracksys-phone1_run-2_motion.tsv").is_file()
    assert (tmp_path / "sub-01/ses-a/sub-01_ses-a_scans.tsv").is_file()
    assert read_session(tmp_path, "01", "elbow", session="a", run=2).run == 2
    with pytest.raises(FileNotFoundError):
        read_session(tmp_path, "01", "elbow", session="a", run=3)


# A float64 strategy that includes NaN, infinities, signed zeros and subnormals.
_any_float = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True, width=64)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.integers(min_value=1, max_value=12),
    data=st.data(),
)
def test_round_trip_property_random_arrays(n, data):
    floats = data.draw(hnp.arrays(np.float64, (n, 3), elements=_any_float))
    ints = data.draw(hnp.arrays(np.int64, (n, 3), elements=st.integers(-(2**63), 2**63 - 1)))
    steps = data.draw(hnp.arrays(np.float64, (n,), elements=st.floats(0.0, 1e6, allow_subnormal=True)))
    start = data.draw(st.floats(-1e9, 1e9))
    time_s = start + np.cumsum(steps)  # non-decreasing by construction (repeats allowed)
    recording = Recording.from_arrays(
        "dev1",
        60.0,
        time_s,
        {("hand", "acc"): floats, ("hand", "gyr"): ints},
        units={"acc": "m/s^2", "gyr": "n/a"},
        raw_units={"gyr": "count"},
    )
    with tempfile.TemporaryDirectory() as folder:
        write_session(Session("01", "prop", recordings={"dev1": recording}), Path(folder))
        read = read_session(Path(folder), "01", "prop").recordings["dev1"]
    assert read.n_samples == n
    _assert_same_samples(recording, read)
    pd.testing.assert_frame_equal(read.channels, recording.channels)


def test_single_sample_recording_round_trips_and_empty_one_is_refused(tmp_path):
    one = Recording.from_arrays(
        "dev1", 60.0, np.array([0.5]), {("hand", "acc"): np.array([[1.0, 2.0, 3.0]])}, units={"acc": "m/s^2"}
    )
    write_session(Session("01", "one", recordings={"dev1": one}), tmp_path)
    read = read_session(tmp_path, "01", "one").recordings["dev1"]
    _assert_same_samples(one, read)
    # SamplingFrequencyEffective cannot be measured from one time stamp, and BIDS wants a number or nothing.
    assert "SamplingFrequencyEffective" not in read.meta
    empty = Recording.from_arrays(
        "dev1", 60.0, np.array([]), {("hand", "acc"): np.zeros((0, 3))}, units={"acc": "m/s^2"}
    )
    with pytest.raises(RecordingFormatError, match=r"tracksys-dev1_motion\.tsv: the recording has no samples"):
        write_session(Session("01", "empty", recordings={"dev1": empty}), tmp_path)


# ---------------------------------------------------------------------------------------------------------------
# from_arrays and the accessors
# ---------------------------------------------------------------------------------------------------------------


def test_from_arrays_names_types_components_and_units():
    rng = np.random.default_rng(3)
    quats = _unit_quaternions(rng, 6)
    acc = rng.normal(size=(6, 3))
    counts = rng.integers(0, 1024, size=(6, 3))
    recording = Recording.from_arrays(
        "wiimote1",
        100.0,
        np.arange(6) / 100.0,
        {("upperarm", "ori"): quats, ("upperarm", "acc"): acc, ("hand", "gyr"): counts, ("hand", "temp"): np.ones(6)},
        units={"acc": "m/s^2", "gyr": "n/a", "temp": "oC"},
        raw_units={"gyr": "count"},
        reference_frame={"ori": "global"},
        task_name="goniometer",
    )
    channels = recording.channels
    assert channels["name"].tolist() == [
        "upperarm_ori_w",
        "upperarm_ori_x",
        "upperarm_ori_y",
        "upperarm_ori_z",
        "upperarm_acc_x",
        "upperarm_acc_y",
        "upperarm_acc_z",
        "hand_gyr_x",
        "hand_gyr_y",
        "hand_gyr_z",
        "hand_temp",
    ]
    assert channels["component"].tolist() == [
        "quat_w",
        "quat_x",
        "quat_y",
        "quat_z",
        "x",
        "y",
        "z",
        "x",
        "y",
        "z",
        "n/a",
    ]
    assert channels["type"].tolist() == ["ORNT"] * 4 + ["ACCEL"] * 3 + ["GYRO"] * 3 + ["MISC"]
    assert channels["tracked_point"].tolist() == ["upperarm"] * 7 + ["hand"] * 4
    assert channels["units"].tolist() == ["n/a"] * 4 + ["m/s^2"] * 3 + ["n/a"] * 3 + ["oC"]
    assert channels["raw_units"].tolist() == ["n/a"] * 7 + ["count"] * 3 + ["n/a"]
    assert channels["reference_frame"].tolist() == ["global"] * 4 + ["local"] * 7
    assert list(channels.columns) == list(CHANNEL_COLUMNS) + ["raw_units"]
    assert list(recording.samples.columns) == channels["name"].tolist()
    # Every generated channel obeys the naming convention checked by validate_dataset.
    for row in channels.itertuples():
        assert channel_name_problem(row.name, row.type, row.tracked_point, row.component) is None
    assert np.array_equal(recording.vectors("upperarm", "ori"), quats)
    assert np.array_equal(recording.vectors("upperarm", "acc"), acc)
    assert recording.vectors("hand", "gyr").dtype.kind == "i"
    assert np.array_equal(recording.vectors("hand", "gyr"), counts)
    assert recording.vectors("hand", "temp").shape == (6,)
    assert recording.units_of("upperarm_acc_y") == "m/s^2"
    assert recording.channel("hand_gyr_z")["raw_units"] == "count"
    assert recording.fs_hz == 100.0 and recording.meta["TaskName"] == "goniometer"
    assert np.array_equal(recording.time, np.arange(6) / 100.0)
    with pytest.raises(KeyError, match="hand_mag_x"):
        recording.vectors("hand", "mag")


def test_from_arrays_rejects_wrong_shapes_and_unknown_kinds():
    time_s = np.arange(4) / 10.0
    with pytest.raises(ValueError, match=r"\('arm', 'acc'\).*shape \(4, 4\)"):
        Recording.from_arrays("x1", 10.0, time_s, {("arm", "acc"): np.zeros((4, 4))}, units={"acc": "m/s^2"})
    with pytest.raises(ValueError, match=r"shape \(4, 3\)"):
        Recording.from_arrays("x1", 10.0, time_s, {("arm", "ori"): np.zeros((4, 3))}, units={})
    with pytest.raises(ValueError, match="unknown kind 'accel'"):
        Recording.from_arrays("x1", 10.0, time_s, {("arm", "accel"): np.zeros((4, 3))}, units={"accel": "g"})
    with pytest.raises(ValueError, match="no units given for kind 'gyr'"):
        Recording.from_arrays("x1", 10.0, time_s, {("arm", "gyr"): np.zeros((4, 3))}, units={})


def test_channel_types_cover_the_data_model_kinds():
    expected = {"acc": "ACCEL", "gyr": "GYRO", "mag": "MAGN", "ori": "ORNT", "pos": "POS", "temp": "MISC"}
    assert expected.items() <= CHANNEL_TYPES.items()


def test_channel_name_convention_checks():
    assert channel_name_problem("forearm_gyr_z", "GYRO", "forearm", "z") is None
    assert channel_name_problem("forearm_ori_w", "ORNT", "forearm", "quat_w") is None
    assert channel_name_problem("upper_arm_acc_x", "ACCEL", "upper_arm", "x") is None
    assert "kind 'gyro'" in channel_name_problem("forearm_gyro_z", "GYRO", "forearm", "z")
    assert "type ACCEL" in channel_name_problem("forearm_acc_z", "GYRO", "forearm", "z")
    assert "expected 'quat_w'" in channel_name_problem("forearm_ori_w", "ORNT", "forearm", "w")
    assert "tracked_point" in channel_name_problem("forearm_gyr_z", "GYRO", "hand", "z")
    assert "component" in channel_name_problem("forearm_gyr", "GYRO", "forearm", "n/a")


def test_bids_stem_and_filename_parsing():
    assert bids_stem("01", "calib", "psmove1") == "sub-01_task-calib_tracksys-psmove1"
    assert bids_stem("01", "calib", "mtx2", session="lab", run=3) == "sub-01_ses-lab_task-calib_tracksys-mtx2_run-3"
    with pytest.raises(ValueError, match="letters and digits"):
        bids_stem("sub-01", "calib", "mtx1")
    with pytest.raises(ValueError, match="letters and digits"):
        bids_stem("01", "six_position", "mtx1")
    entities = parse_bids_filename("sub-01_ses-lab_task-calib_tracksys-mtx2_run-3_motion.tsv")
    assert entities == {
        "sub": "01",
        "ses": "lab",
        "task": "calib",
        "tracksys": "mtx2",
        "run": "3",
        "suffix": "motion",
        "extension": ".tsv",
    }


def test_importing_limbkit_does_not_import_pandas_or_scipy():
    code = "import sys, limbkit; bad = {'pandas', 'scipy'} & set(sys.modules); assert not bad, bad"
    subprocess.run([sys.executable, "-c", code], check=True)
    subprocess.run([sys.executable, "-c", "import limbkit.recording"], check=True)


# ---------------------------------------------------------------------------------------------------------------
# Bad input: each error names the file and the place
# ---------------------------------------------------------------------------------------------------------------


@pytest.fixture
def one_recording(tmp_path):
    """A small SI recording on disk; returns (motion.tsv path, channels.tsv path, motion.json path)."""
    rng = np.random.default_rng(4)
    recording = Recording.from_arrays(
        "mtx1",
        100.0,
        np.arange(5) / 100.0,
        {("hand", "acc"): rng.normal(size=(5, 3)), ("hand", "gyr"): rng.normal(size=(5, 3))},
        units={"acc": "m/s^2", "gyr": "rad/s"},
    )
    write_session(Session("01", "calib", recordings={"mtx1": recording}), tmp_path)
    folder = tmp_path / "sub-01" / "motion"
    stem = "sub-01_task-calib_tracksys-mtx1"
    return folder / f"{stem}_motion.tsv", folder / f"{stem}_channels.tsv", folder / f"{stem}_motion.json"


def _edit_line(path: Path, line_number: int, edit) -> None:
    lines = path.read_text().split("\n")
    lines[line_number - 1] = edit(lines[line_number - 1])
    path.write_text("\n".join(lines))


def test_missing_motion_json_is_named(one_recording):
    motion, _, motion_json = one_recording
    motion_json.unlink()
    with pytest.raises(RecordingFormatError, match=r"tracksys-mtx1_motion\.json: required sidecar file is missing"):
        read_recording(motion)


def test_missing_channels_file_is_named(one_recording):
    motion, channels, _ = one_recording
    channels.unlink()
    with pytest.raises(RecordingFormatError, match=r"tracksys-mtx1_channels\.tsv: channels file is missing"):
        read_recording(motion)


def test_row_with_wrong_column_count_names_the_line(one_recording):
    motion, _, _ = one_recording
    _edit_line(motion, 3, lambda line: line + "\t1.0")
    with pytest.raises(RecordingFormatError, match=r"_motion\.tsv, line 3: 8 values but .*_channels\.tsv lists 7"):
        read_recording(motion)


def test_non_numeric_cell_names_line_column_and_channel(one_recording):
    motion, _, _ = one_recording
    _edit_line(motion, 2, lambda line: "\t".join(c if i != 2 else "abc" for i, c in enumerate(line.split("\t"))))
    with pytest.raises(
        RecordingFormatError, match=r"_motion\.tsv, line 2, column 3 \('hand_acc_y'\): 'abc' is not a number"
    ):
        read_recording(motion)


def test_unknown_channel_type_names_line_and_field(one_recording):
    motion, channels, _ = one_recording
    _edit_line(channels, 4, lambda line: line.replace("ACCEL", "ACCELEROMETER"))
    with pytest.raises(
        RecordingFormatError,
        match=r"_channels\.tsv, line 4, column 'type': unknown channel type 'ACCELEROMETER' "
        r"for channel 'hand_acc_y'",
    ):
        read_recording(motion)


def test_missing_sampling_frequency_is_named(one_recording):
    motion, _, motion_json = one_recording
    meta = json.loads(motion_json.read_text())
    del meta["SamplingFrequency"]
    motion_json.write_text(json.dumps(meta))
    with pytest.raises(RecordingFormatError, match=r"_motion\.json: required field 'SamplingFrequency' is missing"):
        read_recording(motion)


def test_invalid_json_names_line_and_column(one_recording):
    motion, _, motion_json = one_recording
    motion_json.write_text('{\n  "TaskName": "calib",\n  "SamplingFrequency": 100,,\n}')
    with pytest.raises(RecordingFormatError, match=r"_motion\.json, line 3, column \d+: invalid JSON"):
        read_recording(motion)


def test_duplicate_channel_names_are_named(one_recording):
    motion, channels, _ = one_recording
    _edit_line(channels, 6, lambda line: line.replace("hand_gyr_x", "hand_acc_x"))
    with pytest.raises(
        RecordingFormatError, match=r"_channels\.tsv, line 6: duplicate channel name 'hand_acc_x' \(first on line 3\)"
    ):
        read_recording(motion)


def test_time_going_backwards_names_the_line(one_recording):
    motion, _, _ = one_recording
    _edit_line(motion, 4, lambda line: "0.001\t" + line.split("\t", 1)[1])
    with pytest.raises(
        RecordingFormatError, match=r"_motion\.tsv, line 4: time goes backwards \(0\.001 s after 0\.02 s\)"
    ):
        read_recording(motion)


def test_writing_channels_that_do_not_match_samples_is_refused(tmp_path):
    rng = np.random.default_rng(5)
    recording = Recording.from_arrays(
        "mtx1", 100.0, np.arange(5) / 100.0, {("hand", "acc"): rng.normal(size=(5, 3))}, units={"acc": "m/s^2"}
    )
    swapped = recording.samples[["hand_acc_y", "hand_acc_x", "hand_acc_z"]]
    bad = Recording(swapped, recording.channels, recording.meta, recording.events, "mtx1")
    with pytest.raises(
        RecordingFormatError,
        match=r"tracksys-mtx1_motion\.tsv: channels row 0 is 'hand_acc_x' but samples column 0 "
        r"is 'hand_acc_y'",
    ):
        write_session(Session("01", "calib", recordings={"mtx1": bad}), tmp_path)
    short = Recording(recording.samples.iloc[:, :2], recording.channels, recording.meta, recording.events, "mtx1")
    with pytest.raises(
        RecordingFormatError, match=r"_motion\.tsv: channels table has 3 rows but samples has 2 columns"
    ):
        write_session(Session("01", "calib", recordings={"mtx1": short}), tmp_path)
    # Nothing of the refused recordings reached the disk.
    assert not any(tmp_path.rglob("*_motion.tsv"))


def test_writing_an_undescribed_extra_column_or_frame_is_refused(tmp_path):
    recording = Recording.from_arrays(
        "mtx1",
        100.0,
        np.arange(3) / 100.0,
        {("hand", "acc"): np.zeros((3, 3))},
        units={"acc": "m/s^2"},
        reference_frame="enu",
    )
    with pytest.raises(RecordingFormatError, match=r"_channels\.json: reference_frame level 'enu'"):
        write_session(Session("01", "calib", recordings={"mtx1": recording}), tmp_path)
    recording.channels_sidecar = {
        "reference_frame": {"Levels": {"enu": {"Description": "east-north-up", "SpatialAxes": "RFU"}}}
    }
    recording.channels["gain"] = "1"
    with pytest.raises(RecordingFormatError, match=r"channels column 'gain' is not a BIDS column"):
        write_session(Session("01", "calib", recordings={"mtx1": recording}), tmp_path)
    recording.channels_sidecar["gain"] = {"Description": "amplifier gain"}
    write_session(Session("01", "calib", recordings={"mtx1": recording}), tmp_path)
    read = read_session(tmp_path, "01", "calib").recordings["mtx1"]
    assert read.channels["gain"].tolist() == ["1", "1", "1"]
    assert read.channels_sidecar["reference_frame"]["Levels"]["enu"]["SpatialAxes"] == "RFU"


def test_writing_without_sampling_frequency_or_with_nan_time_is_refused(tmp_path):
    recording = Recording.from_arrays(
        "mtx1", 100.0, np.array([0.0, np.nan, 0.02]), {("hand", "acc"): np.zeros((3, 3))}, units={"acc": "m/s^2"}
    )
    with pytest.raises(RecordingFormatError, match=r"_motion\.tsv: time of sample 1 is nan"):
        write_session(Session("01", "calib", recordings={"mtx1": recording}), tmp_path)
    recording.samples.index = pd.Index([0.0, 0.01, 0.02], name="time")
    del recording.meta["SamplingFrequency"]
    with pytest.raises(RecordingFormatError, match=r"meta\['SamplingFrequency'\] must be a positive number"):
        write_session(Session("01", "calib", recordings={"mtx1": recording}), tmp_path)


# ---------------------------------------------------------------------------------------------------------------
# Dataset files and limbkit's own checks
# ---------------------------------------------------------------------------------------------------------------


def test_dataset_description_participants_readme(tmp_path):
    path = write_dataset_description(tmp_path, "limbkit digital twin (simulated)", authors=["A. Author", "B. Author"])
    description = json.loads(path.read_text())
    assert description["Name"] == "limbkit digital twin (simulated)"
    assert description["DatasetType"] == "raw" and description["License"] == "CC0"
    assert description["BIDSVersion"].count(".") == 2
    derivative = json.loads(
        write_dataset_description(
            tmp_path / "derivatives" / "calibrated", "calibrated", dataset_type="derivative"
        ).read_text()
    )
    assert derivative["DatasetType"] == "derivative" and derivative["GeneratedBy"][0]["Name"] == "limbkit"
    with pytest.raises(ValueError, match="dataset_type"):
        write_dataset_description(tmp_path, "x", dataset_type="processed")
    participants = write_participants(
        tmp_path, [{"participant_id": "bench", "age": None}, {"participant_id": "sub-02", "age": 31}]
    )
    assert participants.read_text().splitlines() == ["participant_id\tage", "sub-bench\tn/a", "sub-02\t31"]
    assert json.loads((tmp_path / "participants.json").read_text())["age"]["Units"] == "year"
    assert write_readme(tmp_path, "# Simulated dataset").read_text() == "# Simulated dataset\n"


def test_limbkit_checks_find_naming_provenance_and_unreadable_files(written):
    root, session, _ = written
    report = validate_dataset(root, bids_validator=False)
    assert report.errors == [] and report.ok
    # A channel that breaks the naming convention.
    channels = root / "sub-bench/motion/sub-bench_task-calib_tracksys-truth_channels.tsv"
    channels.write_text(channels.read_text().replace("forearm_gyr_x\t", "forearm_gyro_x\t"))
    # A synthetic recording that does not say which seed made it.
    meta_path = root / "sub-bench/motion/sub-bench_task-calib_tracksys-psmove1_motion.json"
    meta = json.loads(meta_path.read_text())
    del meta["limbkit"]["seed"]
    meta_path.write_text(json.dumps(meta))
    # Both edits are on purpose: their content is recorded again, so the checks look at what they changed.
    restamp_recording(channels.with_name(channels.name.replace("_channels.tsv", "_motion.tsv")))
    restamp_recording(meta_path.with_name(meta_path.name.replace("_motion.json", "_motion.tsv")))
    # A recording without any provenance flag, and one that cannot be read.
    other = Recording.from_arrays(
        "phone1", 100.0, np.arange(3) / 100.0, {("hand", "acc"): np.zeros((3, 3))}, units={"acc": "m/s^2"}
    )
    write_session(Session("bench", "other", recordings={"phone1": other}), root)
    broken = Recording.from_arrays(
        "phone2", 100.0, np.arange(3) / 100.0, {("hand", "acc"): np.zeros((3, 3))}, units={"acc": "m/s^2"}
    )
    write_session(Session("bench", "broken", recordings={"phone2": broken}), root)
    (root / "sub-bench/motion/sub-bench_task-broken_tracksys-phone2_motion.json").unlink()

    report = validate_dataset(root, bids_validator=False)
    codes = {(issue.code, issue.location.rsplit("/", 1)[-1]) for issue in report.errors}
    assert ("CHANNEL_NAME", "sub-bench_task-calib_tracksys-truth_motion.tsv") in codes
    assert ("SYNTHETIC_PROVENANCE", "sub-bench_task-calib_tracksys-psmove1_motion.tsv") in codes
    assert ("UNREADABLE_RECORDING", "sub-bench_task-broken_tracksys-phone2_motion.tsv") in codes
    assert len(report.errors) == 3
    assert [w.code for w in report.warnings] == ["PROVENANCE_MISSING"]
    text = report.format()
    assert "3 error(s)" in text and "forearm_gyro_x" in text


def test_written_files_are_readable_by_others_as_the_umask_allows(tmp_path):
    import os
    import stat

    from limbkit._io import atomic_write_text

    path = atomic_write_text(tmp_path / "a.json", "{}\n")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask
