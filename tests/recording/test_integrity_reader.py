"""The BIDS-motion reader accepts exactly what the writer writes and refuses a changed recording.

Each test writes a small recording with :func:`limbkit.recording.write_recording`, corrupts one file the way a
crash, a careless edit or a hostile file would, and checks that reading refuses it with one line naming the file
and the place (line, column, field) -- or, for what the writer itself writes, that it comes back bit-equal.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from limbkit._io import MAX_SIDECAR_BYTES
from limbkit.recording import (
    CONTENT_DIGEST_FIELD,
    NUMBER_GRAMMAR,
    Recording,
    RecordingChangedError,
    RecordingFormatError,
    Session,
    list_sessions,
    read_recording,
    read_session,
    recording_content_digest,
    restamp_recording,
    validate_dataset,
    write_recording,
    write_session,
)
from limbkit.recording.number_grammar import numbers_screen

STEM = "sub-01_task-calib_tracksys-psmove1"
N = 12


def _recording() -> Recording:
    """Raw counts (integer), a float channel with NaN, events with an extra column."""
    rng = np.random.default_rng(3)
    arrays = {
        ("hand", "acc"): rng.integers(-4096, 4096, size=(N, 3)),
        ("hand", "gyr"): rng.normal(size=(N, 3)),
        ("hand", "counter"): np.arange(N) * 41 + 7,
    }
    arrays[("hand", "gyr")][4, 1] = np.nan
    events = pd.DataFrame({"onset": [0.0, 0.05], "duration": [0.05, 0.03], "trial_type": ["pose_x_up", "rest"]})
    return Recording.from_arrays(
        "psmove1",
        100.0,
        np.arange(N) / 100.0,
        arrays,
        units={"acc": "n/a", "gyr": "rad/s", "counter": "n/a"},
        raw_units={"acc": "count"},
        task_name="calib",
        events=events,
        meta={"limbkit": {"synthetic": True, "generator": "test", "seed": 1}},
    )


@pytest.fixture
def written(tmp_path):
    """A recording on disk: (folder, motion.tsv path)."""
    folder = tmp_path / "motion"
    write_recording(_recording(), folder, STEM)
    return folder, folder / f"{STEM}_motion.tsv"


@pytest.fixture
def dataset(tmp_path):
    """A one-recording dataset: (root, motion.tsv path)."""
    root = tmp_path / "ds"
    write_session(Session("01", "calib", recordings={"psmove1": _recording()}), root)
    return root, root / "sub-01" / "motion" / f"{STEM}_motion.tsv"


def _file(folder: Path, suffix: str) -> Path:
    return folder / f"{STEM}_{suffix}"


def _set_cell(path: Path, line: int, column: int, value: str) -> None:
    """Replace one cell (1-based line and column) of a headerless motion file, keeping its line ends."""
    lines = path.read_text(encoding="utf-8").split("\n")
    cells = lines[line - 1].split("\t")
    cells[column - 1] = value
    lines[line - 1] = "\t".join(cells)
    path.write_text("\n".join(lines), encoding="utf-8")


def _channels_lines(folder: Path) -> list[str]:
    return _file(folder, "channels.tsv").read_text().splitlines()


# ---------------------------------------------------------------------------------------------------------------
# 1. A motion file cut inside its last cell
# ---------------------------------------------------------------------------------------------------------------


def test_truncated_last_cell_is_an_error_pointing_to_repair(written):
    folder, motion = written
    data = motion.read_bytes()
    assert data.endswith(b"\n")
    motion.write_bytes(data[:-2])  # "...\t119\n" -> "...\t11": a counter that reads as another number
    with pytest.raises(
        RecordingFormatError,
        match=rf"_motion\.tsv, line {N}: the last line has no line end: the recording was cut short.*"
        rf"'limbkit repair {re.escape(str(folder))}'",
    ):
        read_recording(motion)


def test_truncated_last_cell_is_reported_by_validate(dataset):
    root, motion = dataset
    motion.write_bytes(motion.read_bytes()[:-1])  # only the line end is lost: the values look complete
    report = validate_dataset(root, bids_validator=False)
    (issue,) = [i for i in report.errors if i.location.endswith("_motion.tsv")]
    assert issue.code == "UNREADABLE_RECORDING"
    assert f"line {N}: the last line has no line end" in issue.message and "limbkit repair" in issue.message


# ---------------------------------------------------------------------------------------------------------------
# 2. One number grammar
# ---------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("cell", "column", "message"),
    [
        ("1e400", 5, r"'1e400' is not a number"),  # the writer's exponent always has a sign
        ("1e+400", 5, r"'1e\+400' is beyond the float64 range"),
        ("1e-400", 5, r"'1e-400' is below the float64 range"),
        ("\u0661\u0662\u0663", 2, r"'\u0661\u0662\u0663' is not a number"),  # Arabic-Indic 123, which int() takes
        ("1_000", 2, r"'1_000' is not a number"),
        (" 5", 2, r"' 5' is not a number"),
        ("5 ", 5, r"'5 ' is not a number"),
        ("+5", 2, r"'\+5' is not a number"),
        ("007", 2, r"'007' is not a number"),
        ("nan", 5, r"'nan' is not a number"),
        ("Infinity", 5, r"'Infinity' is not a number"),
        (".5", 5, r"'\.5' is not a number"),
        ("", 5, r"empty value"),
    ],
)
def test_numbers_outside_the_writer_grammar_are_errors_naming_line_and_column(written, cell, column, message):
    _, motion = written
    _set_cell(motion, 3, column, cell)
    with pytest.raises(RecordingFormatError, match=rf"_motion\.tsv, line 3, column {column} \('[a-z_]+'\): {message}"):
        read_recording(motion)


def test_a_5000_digit_integer_is_an_error_not_a_float(written):
    _, motion = written
    _set_cell(motion, 6, 8, "9" * 5000)  # the counter column: integer counts
    with pytest.raises(
        RecordingFormatError,
        match=r"_motion\.tsv, line 6, column 8 \('hand_counter'\): the integer '9{30}'\.\.\. is "
        r"beyond the int64 range",
    ):
        read_recording(motion)
    _set_cell(motion, 6, 8, str(2**63))
    with pytest.raises(RecordingFormatError, match=r"line 6, column 8 \('hand_counter'\): .* beyond the int64 range"):
        read_recording(motion)


def test_numbers_outside_the_grammar_in_events_and_channels_are_errors(written):
    folder, motion = written
    events = _file(folder, "events.tsv")
    original = events.read_text()
    events.write_text(original.replace("0.05\t0.03", "0.05\t\u0660.03"))
    with pytest.raises(RecordingFormatError, match=r"_events\.tsv, line 3, column 'duration': .* is not a number"):
        read_recording(motion)
    events.write_text(original.replace("0.05\t0.03", "inf\t0.03"))
    with pytest.raises(
        RecordingFormatError,
        match=r"_events\.tsv, line 3, column 'onset': 'inf': the value must "
        r"be finite",
    ):
        read_recording(motion)


@settings(max_examples=300, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True, width=64), st.integers(-(2**63), 2**63 - 1))
def test_every_cell_the_writer_writes_is_in_the_grammar(value, integer):
    """The other direction: what the writer writes is read, so the grammar refuses nothing of limbkit's."""
    float_cell = "n/a" if value != value else repr(value)
    for cell in (float_cell, str(integer)):
        assert re.fullmatch(NUMBER_GRAMMAR, cell)
        assert numbers_screen(f"0.0\t{cell}\n".encode())


@settings(max_examples=400, deadline=None)
@given(st.text(alphabet="0123456789.-+eE naif/_\u0661x", min_size=1, max_size=8))
def test_the_fast_screen_is_the_grammar(cell):
    """The whole-file screen plus Python's number parsing accepts a cell exactly when the grammar does."""
    try:
        parses = cell == "n/a" or (float(cell), True)[1]
    except ValueError:
        parses = False
    assert (numbers_screen(cell.encode()) and parses) == bool(re.fullmatch(NUMBER_GRAMMAR, cell))


# ---------------------------------------------------------------------------------------------------------------
# 3. A changed value is never accepted silently
# ---------------------------------------------------------------------------------------------------------------


def test_a_changed_value_is_refused_as_changed_after_writing(written):
    folder, motion = written
    original = read_recording(motion)
    assert CONTENT_DIGEST_FIELD not in original.meta.get("limbkit", {})  # the digest is the file's, not meta's
    cell = motion.read_text().split("\n")[2].split("\t")[4]  # a gyro value in its shortest form
    changed = cell[:-1] + ("1" if cell[-1] != "1" else "2")
    _set_cell(motion, 3, 5, changed)  # still a valid number: only the digest can tell
    with pytest.raises(
        RecordingChangedError,
        match=rf"{re.escape(str(motion))}: the recording changed after it was written: .* "
        rf"'limbkit\.content_sha256' in {STEM}_motion\.json; if its acquisition was interrupted, "
        rf"'limbkit repair .*'limbkit restamp ",
    ):
        read_recording(motion)
    # A researcher who meant the edit records it, and the edited value is read.
    restamp_recording(motion)
    edited = read_recording(motion)
    assert edited.samples.iloc[2, 3] == float(changed) != original.samples.iloc[2, 3]


@pytest.mark.parametrize("suffix", ["channels.tsv", "events.tsv", "motion.json", "channels.json", "events.json"])
def test_a_changed_sidecar_is_refused_as_changed_after_writing(tmp_path, suffix):
    recording = _recording()
    recording.events_sidecar = {"trial_type": {"Description": "pose", "Levels": {"rest": "resting"}}}
    folder = tmp_path / "motion"
    write_recording(recording, folder, STEM)
    path = _file(folder, suffix)
    text = path.read_text()
    edits = {
        "channels.tsv": ("rad/s", "deg/s"),
        "events.tsv": ("rest", "pose"),
        "motion.json": ('"seed": 1', '"seed": 2'),
        "channels.json": ("Raw device units", "Raw units"),
        "events.json": ("resting", "at rest"),
    }
    old, new = edits[suffix]
    assert old in text
    path.write_text(text.replace(old, new))
    with pytest.raises(RecordingChangedError, match=r"changed after it was written"):
        read_recording(folder / f"{STEM}_motion.tsv")


def test_a_damaged_digest_key_is_not_taken_for_a_file_without_digest(written):
    folder, motion = written
    sidecar = _file(folder, "motion.json")
    text = sidecar.read_text()
    for old, new in (('"limbkit":', '"limbkat":'), (f'"{CONTENT_DIGEST_FIELD}"', '"content_sha257"')):
        sidecar.write_text(text.replace(old, new))
        with pytest.raises(
            RecordingChangedError, match=r"_motion\.json: the content digest .* is damaged or misplaced"
        ):
            read_recording(motion)


def test_a_recording_without_digest_is_read_as_before(written):
    folder, motion = written
    sidecar = _file(folder, "motion.json")
    meta = json.loads(sidecar.read_text())
    del meta["limbkit"][CONTENT_DIGEST_FIELD]
    sidecar.write_text(json.dumps(meta, indent=2) + "\n")
    _set_cell(motion, 3, 2, "17")  # nothing records the original: read as it is now
    assert read_recording(motion).samples.iloc[2, 0] == 17


def test_the_digest_is_one_equation_for_writer_and_incremental_writers(written):
    folder, motion = written
    sidecar = json.loads(_file(folder, "motion.json").read_text())
    import hashlib

    expected = recording_content_digest(
        hashlib.sha256(motion.read_bytes()).hexdigest(),
        _file(folder, "channels.tsv").read_text(),
        _file(folder, "events.tsv").read_text(),
        sidecar,  # a digest field in the sidecar is ignored
        channels_json_text=_file(folder, "channels.json").read_text(),
        events_json_text=None,
    )
    assert sidecar["limbkit"][CONTENT_DIGEST_FIELD] == expected


def test_validate_reports_a_changed_recording_for_its_file(dataset):
    root, motion = dataset
    _set_cell(motion, 2, 2, "1")
    report = validate_dataset(root, bids_validator=False)
    (issue,) = [i for i in report.errors if i.code == "RECORDING_CHANGED"]
    assert issue.location == f"sub-01/motion/{STEM}_motion.tsv" and "changed after it was written" in issue.message


def test_a_round_trip_keeps_meta_without_the_digest(written):
    folder, motion = written
    first = read_recording(motion)
    write_recording(first, folder, STEM)
    second = read_recording(motion)
    assert second.meta == first.meta
    assert json.loads(_file(folder, "motion.json").read_text())["limbkit"][CONTENT_DIGEST_FIELD]


# ---------------------------------------------------------------------------------------------------------------
# 4. Finite, non-decreasing time
# ---------------------------------------------------------------------------------------------------------------


def test_inf_time_is_an_error_naming_line_and_column(written):
    _, motion = written
    _set_cell(motion, N, 1, "inf")
    with pytest.raises(
        RecordingFormatError,
        match=rf"_motion\.tsv, line {N}, column 1 \('time'\): 'inf': the value "
        rf"must be finite",
    ):
        read_recording(motion)
    _set_cell(motion, N, 1, "n/a")
    with pytest.raises(RecordingFormatError, match=rf"line {N}, column 1 \('time'\): time is missing"):
        read_recording(motion)


def test_equal_consecutive_times_are_accepted_and_backwards_time_refused(tmp_path):
    recording = _recording()
    time_s = np.arange(N) / 100.0
    time_s[5] = time_s[4]  # host times that tie, as the recorder writes them
    recording.samples.index = pd.Index(time_s, name="time")
    write_recording(recording, tmp_path, STEM)
    motion = tmp_path / f"{STEM}_motion.tsv"
    np.testing.assert_array_equal(read_recording(motion).time, time_s)
    _set_cell(motion, 7, 1, "0.01")
    with pytest.raises(
        RecordingFormatError, match=r"_motion\.tsv, line 7: time goes backwards \(0\.01 s after 0\.04 s\)"
    ):
        read_recording(motion)


# ---------------------------------------------------------------------------------------------------------------
# 5. The time channel is where BIDS puts it
# ---------------------------------------------------------------------------------------------------------------


def _swap_motion_columns(motion: Path, a: int, b: int) -> None:
    lines = motion.read_text().split("\n")[:-1]
    out = []
    for line in lines:
        cells = line.split("\t")
        cells[a], cells[b] = cells[b], cells[a]
        out.append("\t".join(cells))
    motion.write_text("\n".join(out) + "\n")


def test_time_row_not_first_is_an_error_naming_the_channels_line(written):
    folder, motion = written
    lines = _channels_lines(folder)
    lines[1], lines[2] = lines[2], lines[1]  # the time row moved below the first data channel
    _file(folder, "channels.tsv").write_text("\n".join(lines) + "\n")
    _swap_motion_columns(motion, 0, 1)
    with pytest.raises(
        RecordingFormatError,
        match=r"_channels\.tsv, line 3, column 'type': channel 'time' is a LATENCY time base but not "
        r"the first channel",
    ):
        read_recording(motion)


def test_misc_time_is_an_error_naming_the_channels_line(written):
    folder, motion = written
    lines = _channels_lines(folder)
    lines[1] = lines[1].replace("LATENCY", "MISC")
    _file(folder, "channels.tsv").write_text("\n".join(lines) + "\n")
    with pytest.raises(
        RecordingFormatError,
        match=r"_channels\.tsv, line 2, column 'type': channel 'time' \(units 's'\) looks like the time "
        r"base but is of type MISC",
    ):
        read_recording(motion)


def test_a_recording_without_time_channel_gets_times_from_the_rate(written):
    folder, motion = written
    lines = _channels_lines(folder)
    _file(folder, "channels.tsv").write_text("\n".join(lines[:1] + lines[2:]) + "\n")
    text = motion.read_text().split("\n")[:-1]
    motion.write_text("\n".join(line.split("\t", 1)[1] for line in text) + "\n")
    restamp_recording(motion)  # a file of another tool: no time column, on purpose
    np.testing.assert_array_equal(read_recording(motion).time, np.arange(N) / 100.0)


# ---------------------------------------------------------------------------------------------------------------
# 6. Sizes bounded and checked before reading; no devices, FIFOs or links out of the dataset
# ---------------------------------------------------------------------------------------------------------------


def test_a_1_gib_channels_file_is_refused_by_its_size_before_reading(written):
    folder, motion = written
    channels = _file(folder, "channels.tsv")
    subprocess.run(["truncate", "-s", "1G", str(channels)], check=True)  # sparse: nothing is written
    assert channels.stat().st_size == 1024**3 > MAX_SIDECAR_BYTES
    with pytest.raises(
        RecordingFormatError,
        match=rf"_channels\.tsv: the channels file is {1024**3} bytes, more than the "
        rf"{MAX_SIDECAR_BYTES} bytes limbkit reads for it",
    ):
        read_recording(motion)


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_a_symlink_to_dev_zero_is_refused(written):
    folder, motion = written
    sidecar = _file(folder, "motion.json")
    sidecar.unlink()
    sidecar.symlink_to("/dev/zero")
    with pytest.raises(RecordingFormatError, match=r"_motion\.json: the sidecar file is a device; only regular files"):
        read_recording(motion)


def test_a_fifo_is_refused_without_blocking(written):
    folder, motion = written
    events = _file(folder, "events.tsv")
    events.unlink()
    os.mkfifo(events)  # opening it would wait for a writer forever
    with pytest.raises(RecordingFormatError, match=r"_events\.tsv: the events file is a FIFO; only regular files"):
        read_recording(motion)


def test_a_link_out_of_the_dataset_is_refused(dataset, tmp_path):
    root, motion = dataset
    outside = tmp_path / "elsewhere_channels.tsv"
    channels = motion.with_name(f"{STEM}_channels.tsv")
    outside.write_bytes(channels.read_bytes())
    channels.unlink()
    channels.symlink_to(outside)
    assert read_recording(motion).n_samples == N  # without a root the link is followed
    with pytest.raises(
        RecordingFormatError,
        match=r"_channels\.tsv: a symbolic link to .*elsewhere_channels\.tsv, "
        r"outside the dataset",
    ):
        read_session(root, "01", "calib")
    report = validate_dataset(root, bids_validator=False)
    assert any("outside the dataset" in i.message and i.location.endswith("_motion.tsv") for i in report.errors)
    # a motion file linked from outside is refused where sessions are listed
    moved = tmp_path / f"{STEM}_motion.tsv"
    moved.write_bytes(motion.read_bytes())
    motion.unlink()
    motion.symlink_to(moved)
    with pytest.raises(RecordingFormatError, match=r"_motion\.tsv: a symbolic link to .*, outside the dataset"):
        list_sessions(root)


# ---------------------------------------------------------------------------------------------------------------
# 7. Every decoding problem names the file and the place
# ---------------------------------------------------------------------------------------------------------------


def test_bad_utf8_names_file_line_and_column(written):
    folder, motion = written
    channels = _file(folder, "channels.tsv")
    data = channels.read_bytes().split(b"\n")
    data[3] = b"\xff" + data[3]
    channels.write_bytes(b"\n".join(data))
    with pytest.raises(
        RecordingFormatError,
        match=r"_channels\.tsv, line 4, column 1: the channels file is not UTF-8 "
        r"text \(byte 0xff\)",
    ):
        read_recording(motion)
    data = motion.read_bytes().split(b"\n")
    data[1] = data[1][:3] + b"\xc3" + data[1][3:]
    motion.write_bytes(b"\n".join(data))
    channels.write_bytes(b"\n".join(d for d in channels.read_bytes().split(b"\n")).replace(b"\xff", b""))
    with pytest.raises(RecordingFormatError, match=r"_motion\.tsv, line 2, column 4: the motion file is not UTF-8"):
        read_recording(motion)


def test_deep_json_names_the_file_without_recursion_error(written):
    folder, motion = written
    _file(folder, "motion.json").write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(RecordingFormatError, match=r"_motion\.json: the JSON sidecar nests more than 64 levels deep"):
        read_recording(motion)
    _file(folder, "events.json").write_text('{"onset": {"Description": NaN}}')
    write_recording(_recording(), folder, STEM)  # a fresh sidecar; removes the stray events.json too
    _file(folder, "channels.json").write_text('{"onset": NaN}')
    with pytest.raises(
        RecordingFormatError,
        match=r"_channels\.json: invalid JSON in the JSON sidecar: NaN is not "
        r"JSON",
    ):
        read_recording(motion)


def test_a_dataset_regenerated_on_another_processor_stays_readable_and_agrees_by_value(tmp_path):
    """The digest hashes bytes that differ in their last bits between processors: installing the regenerated
    files must not keep an old sidecar whose digest describes other bytes, and the manifest still agrees."""
    from limbkit import manifest

    target, staging = tmp_path / "target", tmp_path / "staging"
    first = _recording()
    write_session(Session("01", "calib", recordings={"psmove1": first}), target)
    entries = manifest.build_manifest(target)
    other = _recording()
    gyro = other.samples["hand_gyr_x"].to_numpy()
    other.samples["hand_gyr_x"] = np.nextafter(gyro, np.inf)  # one ulp: another processor's last bit
    write_session(Session("01", "calib", recordings={"psmove1": other}), staging)
    assert manifest.compare_manifest(staging, entries) == []  # the same dataset by value, digest aside
    manifest.install_tree(staging, target)
    motion = target / "sub-01" / "motion" / f"{STEM}_motion.tsv"
    np.testing.assert_array_equal(
        read_recording(motion).samples["hand_gyr_x"].to_numpy(), other.samples["hand_gyr_x"].to_numpy()
    )


def test_a_recording_still_being_acquired_is_read_without_its_digest_and_checked_once_complete(written):
    """The recorder appends rows before it rewrites the sidecar: while ``complete`` is false the digest of the last
    flush may lag behind the rows (a reader in between, or a crash there, must not see a changed recording)."""
    folder, motion = written
    sidecar = _file(folder, "motion.json")
    meta = json.loads(sidecar.read_text())
    meta["limbkit"]["acquisition"] = {"complete": True}
    sidecar.write_text(json.dumps(meta, indent=2) + "\n")
    restamp_recording(motion)
    stamped = sidecar.read_text()
    sidecar.write_text(stamped.replace('"complete": true', '"complete": false'))
    with open(motion, "a") as handle:  # the next flush's rows, before its sidecar
        handle.write(motion.read_text().splitlines()[-1].replace("0.11\t", "0.12\t", 1) + "\n")
    assert read_recording(motion).n_samples == N + 1
    sidecar.write_text(stamped)  # marked complete again: the extra row is what differs from the digest
    with pytest.raises(RecordingChangedError, match="changed after it was written"):
        read_recording(motion)
