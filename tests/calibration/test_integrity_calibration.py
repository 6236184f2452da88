"""A calibration refuses what it cannot trust: saturated or moving poses, too short poses, mixed raw units, and
calibration files that were edited, damaged or cannot be read.

The inputs are the twin's calibration recordings (``data/raw``: six-position and turntable sessions; skipped with
a message when the bulk files are absent), corrupted as a careless session or a hostile edit would: an axis
clipped to its ADC limit, a rotation during a static pose, a pose cut to one sample, a session's raw units
changed. Each corruption must be an error naming the recording, the pose (or rotation) and the axis; the
untouched sessions, and the real NilsPod session of imucal, must still pass.
"""

from __future__ import annotations

import copy
import functools
import json
import os
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from limbkit import calibration as cal
from limbkit import datasets
from limbkit.calibration import Calibration, CalibrationError, model
from limbkit.calibration import dataset as ds
from limbkit.recording import read_recording

ROOT = Path(__file__).resolve().parents[2]
MOTION = ROOT / "data" / "raw" / "sub-bench" / "motion"
COMMITTED = ROOT / "data" / "calibrated" / "calibration"
needs_raw = pytest.mark.skipif(
    not (MOTION / "sub-bench_task-sixpos_tracksys-psmove1_motion.tsv").is_file(),
    reason="the twin's raw dataset is not in data/raw; regenerate it with `make data` (limbkit simulate)",
)


@functools.cache
def _load(task, tracksys, run=None):
    stem = f"sub-bench_task-{task}_tracksys-{tracksys}" + (f"_run-{run}" if run else "")
    return read_recording(MOTION / f"{stem}_motion.tsv")


def load(task, tracksys, run=None):
    """A deep copy of a raw twin recording (read once), free to corrupt."""
    recording = _load(task, tracksys, run)
    return replace(
        recording,
        samples=recording.samples.copy(),
        channels=recording.channels.copy(),
        meta=copy.deepcopy(recording.meta),
        events=recording.events.copy(),
    )


def event_range(recording, trial_type):
    row = recording.events[recording.events["trial_type"] == trial_type].iloc[0]
    start = int(np.searchsorted(recording.time, row["onset"], side="left"))
    stop = int(np.searchsorted(recording.time, row["onset"] + row["duration"], side="left"))
    return start, stop


def set_column(recording, name, start, stop, values):
    column = recording.samples[name].to_numpy().copy()
    column[start:stop] = values
    recording.samples[name] = column


def turntable(unit="psmove1"):
    return [(f"turntable45 run {run}", load("turntable45", unit, run)) for run in (1, 2)]


# -- the untouched sessions still calibrate ----------------------------------------------------------------------


@needs_raw
@pytest.mark.parametrize("unit", ["psmove1", "wiimote1", "phone1"])
def test_untouched_twin_sessions_pass_every_check(unit):
    calibration = ds.calibrate_unit(load("sixpos", unit), turntable=turntable(unit), date="2015-07-01")
    assert set(calibration.sensors) >= {"acc", "gyr"} and len(calibration.segments) == 6


def test_the_real_nilspod_session_is_still_long_enough_and_still_in_every_pose():
    root = datasets.pytest_skip_if_missing("imucal")
    data = pd.read_csv(root / "example_ferraris_session.csv")
    gyr, acc = data[["gyr_x", "gyr_y", "gyr_z"]].to_numpy(), data[["acc_x", "acc_y", "acc_z"]].to_numpy()
    ranges = cal.ranges_from_section_list(root / "example_ferraris_session_list.json")
    poses = cal.six_position_segments(gyr, acc, 102.4, ranges={p: ranges[p] for p in cal.POSES})
    for kind, values in (("gyr", gyr), ("acc", acc)):
        motion = ds.pose_motion(values, poses, 102.4)
        assert max(m["ratio"] for m in motion.values()) < 0.8, kind  # measured 0.36 (gyro) and 0.47 (acc) of 1
        ds.check_static_poses(values, poses, 102.4, kind=kind, name="imucal")
    ds.check_pose_precision(acc, poses, 102.4, name="imucal")


# -- 1. saturation -------------------------------------------------------------------------------------------------


@needs_raw
def test_saturated_gyro_during_a_turntable_spin_is_an_error_naming_the_run_and_the_axis():
    runs = turntable()
    label, run = runs[0]
    start, stop = event_range(run, "turntable_45rpm")
    gyr = run.vectors("psmove1", "gyr")[start:stop]
    axis = "xyz"[int(np.argmax(np.abs(gyr.mean(axis=0))))]
    limit = int(ds.raw_count_limits("psmove", "gyr")[1][0])
    assert limit == 32767  # the PS Move's signed 16-bit word, as its decoder reads it
    # The ADC clips the spin axis for a second of the run.
    set_column(run, f"psmove1_gyr_{axis}", start + 30, start + 60, limit * np.sign(gyr[:, "xyz".index(axis)].mean()))
    with pytest.raises(
        CalibrationError,
        match=rf"'{label}'.*gyroscope axis {axis} is saturated during the spin "
        rf"'turntable_45rpm'.*ADC limit",
    ):
        ds.calibrate_unit(load("sixpos", "psmove1"), turntable=runs, date="2015-07-01")


@needs_raw
@pytest.mark.parametrize(
    "unit, kind, axis, offset",
    [
        ("wiimote1", "acc", "x", 0),  # the Wii Remote's 10-bit accelerometer at its top count
        ("wiimote1", "acc", "z", -1),  # within a count of the limit (Y and Z lack their LSB: 1022 is the top)
        ("psmove1", "gyr", "y", 0),
    ],
)
def test_saturated_sensor_during_a_pose_is_an_error_naming_the_recording_the_pose_and_the_axis(
    unit, kind, axis, offset
):
    sixpos = load("sixpos", unit)
    start, stop = event_range(sixpos, "pose_y_up")
    device = sixpos.meta["limbkit"]["device"]
    high = ds.raw_count_limits(device, kind)[1][0]
    set_column(sixpos, f"{unit}_{kind}_{axis}", start + 50, start + 80, high + offset)
    sensor = {"acc": "accelerometer", "gyr": "gyroscope"}[kind]
    with pytest.raises(
        CalibrationError,
        match=rf"recording 'sixpos-file.tsv': {sensor} axis {axis} is saturated "
        rf"during pose y_up",
    ):
        ds.calibrate_unit(sixpos, date="2015-07-01", source_recording="sixpos-file.tsv")


@needs_raw
def test_saturated_gyro_during_a_move_between_poses_is_an_error_naming_the_move():
    sixpos = load("sixpos", "psmove1")
    start, _ = event_range(sixpos, "transition")
    set_column(sixpos, "psmove1_gyr_x", start + 40, start + 45, -32768)
    with pytest.raises(CalibrationError, match=r"gyroscope axis x is saturated during the move from .* to "):
        ds.calibrate_unit(sixpos, date="2015-07-01")


# -- 2. motion during a static pose -------------------------------------------------------------------------------


@needs_raw
def test_a_rotation_during_a_static_pose_is_an_error_naming_the_pose_and_the_axis():
    sixpos = load("sixpos", "psmove1")
    start, stop = event_range(sixpos, "pose_y_up")
    fs = sixpos.fs_hz
    # A 20 deg turn about y over 1 s in the middle of the pose (half-sine rate, PS Move about 939 counts per rad/s),
    # the pose's events unchanged.
    n = int(fs)
    bump = np.sin(np.pi * np.arange(n) / n) * np.radians(20.0) * np.pi / 2.0 * 939.0
    middle = (start + stop) // 2
    set_column(
        sixpos,
        "psmove1_gyr_y",
        middle,
        middle + n,
        sixpos.samples["psmove1_gyr_y"].to_numpy()[middle : middle + n] + np.round(bump).astype(int),
    )
    with pytest.raises(
        CalibrationError,
        match=r"the gyroscope moved during pose y_up .*axis y departs from its "
        r"rest",
    ):
        ds.calibrate_unit(sixpos, turntable=turntable(), date="2015-07-01")


@needs_raw
def test_a_tilt_during_a_static_pose_is_an_error_naming_the_accelerometer_axis():
    sixpos = load("sixpos", "wiimote1")
    start, stop = event_range(sixpos, "pose_z_down")
    # The last 3 s of the pose tilted 5 deg about y: x reads about sin(5 deg) g more (about 102 counts per g).
    values = sixpos.samples["wiimote1_acc_x"].to_numpy()
    set_column(sixpos, "wiimote1_acc_x", stop - 150, stop, values[stop - 150 : stop] + 9)
    with pytest.raises(CalibrationError, match=r"accelerometer moved during pose z_down .*axis x departs"):
        ds.calibrate_unit(sixpos, date="2015-07-01")


# -- 3. too short --------------------------------------------------------------------------------------------------


@needs_raw
@pytest.mark.parametrize("samples", [1, 3])
def test_a_pose_cut_to_a_few_samples_is_an_error_naming_the_pose(samples):
    sixpos = load("sixpos", "psmove1")
    events = sixpos.events.copy()
    row = events.index[events["trial_type"] == "pose_z_up"][0]
    events.loc[row, "duration"] = (samples - 0.5) / sixpos.fs_hz
    sixpos = replace(sixpos, events=events)
    with pytest.raises(
        CalibrationError,
        match=rf"pose z_up \(samples \d+-\d+\) holds {samples} sample\(s\); a "
        rf"static pose needs at least {ds.MIN_POSE_SAMPLES}",
    ):
        ds.calibrate_unit(sixpos, date="2015-07-01")


@needs_raw
def test_a_pose_too_short_for_the_precision_of_its_mean_is_an_error_naming_the_pose():
    # The Wii Remote's y and z accelerometer counts step by 2 (of about 102 per g): their quantisation noise
    # alone needs more than 10 samples for a mean within 1e-3 g.
    sixpos = load("sixpos", "wiimote1")
    events = sixpos.events.copy()
    row = events.index[events["trial_type"] == "pose_x_down"][0]
    events.loc[row, "duration"] = 9.5 / sixpos.fs_hz
    with pytest.raises(
        CalibrationError,
        match=r"pose x_down \(samples \d+-\d+\) holds 10 sample\(s\); at this "
        r"accelerometer's noise .* only over \d+ samples",
    ):
        ds.calibrate_unit(replace(sixpos, events=events), date="2015-07-01")


# -- 4. mixed raw units --------------------------------------------------------------------------------------------


def _with_units(recording, kind, units, raw_units):
    channels = recording.channels.copy()
    rows = channels["name"].str.contains(f"_{kind}_")
    channels.loc[rows, "units"] = units
    channels.loc[rows, "raw_units"] = raw_units
    return replace(recording, channels=channels)


@needs_raw
def test_sessions_in_different_raw_units_are_an_error_naming_both_recordings_and_the_channel():
    runs = turntable()
    label, run = runs[1]
    runs[1] = (label, _with_units(run, "gyr", "rad/s", "n/a"))
    with pytest.raises(
        CalibrationError,
        match=rf"recording '{label}': channel 'psmove1_gyr_x' is in 'rad/s' but "
        rf"recording 'sixpos-file.tsv' has 'psmove1_gyr_x' in 'psmove counts'",
    ):
        ds.calibrate_unit(
            load("sixpos", "psmove1"), turntable=runs, date="2015-07-01", source_recording="sixpos-file.tsv"
        )


@needs_raw
def test_two_devices_count_conventions_are_not_combined():
    # A Wii Remote turntable run passed off as the PS Move's (same id): both in counts, but MotionPlus counts
    # switch range with their flags.
    run = load("turntable45", "wiimote1", 1)
    run.meta["limbkit"]["device_id"] = "simulated-psmove1"
    run.meta["DeviceSerialNumber"] = "simulated-psmove1"
    with pytest.raises(
        CalibrationError,
        match=r"recording 'wii run': channel 'wiimote1_gyr_x' is in 'wiimote counts "
        r"with range flags \(MotionPlus\)' but recording .*'psmove1_gyr_x' in "
        r"'psmove counts'",
    ):
        ds.calibrate_unit(load("sixpos", "psmove1"), turntable=[("wii run", run)], date="2015-07-01")


@needs_raw
def test_a_magnetometer_session_in_other_units_is_refused():
    magcal = _with_units(load("magcal", "psmove1"), "mag", "uT", "n/a")
    with pytest.raises(CalibrationError, match=r"channel 'psmove1_mag_x' is in 'uT' but .* in 'psmove counts'"):
        ds.calibrate_unit(load("sixpos", "psmove1"), magcal=magcal, date="2015-07-01")


# -- 5. the file's identity covers its content ---------------------------------------------------------------------


def _calibration():
    acc = cal.diagonal_sensor(
        "acc",
        [1.77e-3, 1.79e-3, 1.84e-3],
        [-190.4, -182.1, 325.4],
        method="six-position",
        input_units="count",
        residuals={"face_norm_max_error_mps2": 2.0e-6},
    )
    gyr = cal.diagonal_sensor(
        "gyr", [1.07e-3, 1.05e-3, 1.03e-3], [14.7, -2.9, 9.6], method="turntable", input_units="count"
    )
    return Calibration(
        device_id="simulated-psmove1",
        device_model="PS Move",
        date="2015-07-01",
        method="paper",
        sensors={"acc": acc, "gyr": gyr},
        segments={"x_up": (240, 540)},
        warnings=("a note",),
    )


def _write(path, document):
    path.write_text(json.dumps(document, indent=2), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    "edit",
    [
        lambda d: (d["sensors"]["acc"]["bias"].__setitem__(0, -191.0), d.pop("calibration_id")),
        lambda d: d.pop("calibration_id"),
    ],
)
def test_a_file_whose_id_was_deleted_after_an_edit_is_refused_as_edited(tmp_path, edit):
    document = json.loads(_calibration().to_json())
    edit(document)
    path = _write(tmp_path / "psmove1.json", document)
    with pytest.raises(
        CalibrationError,
        match=r"psmove1\.json: field 'calibration_id' is missing.*edited or "
        r"damaged",
    ):
        Calibration.load(path)


@pytest.mark.parametrize(
    "edit",
    [
        lambda d: d["sensors"]["acc"]["residuals"].update(face_norm_max_error_mps2=1e-9),  # not in the id
        lambda d: d.update(warnings=[]),
        lambda d: d["segments"].update(x_up=[0, 1]),
        lambda d: d.update(source_recording="another.tsv"),
    ],
)
def test_an_edit_the_id_does_not_see_is_refused_by_the_content_digest(tmp_path, edit):
    document = json.loads(_calibration().to_json())
    edit(document)
    path = _write(tmp_path / "psmove1.json", document)
    with pytest.raises(
        CalibrationError,
        match=r"psmove1\.json: field 'content_sha256' does not match the file's "
        r"content; the file was edited by hand or damaged",
    ):
        Calibration.load(path)


def test_a_current_file_without_its_digest_is_refused(tmp_path):
    document = json.loads(_calibration().to_json())
    assert document["schema_version"] == model.SCHEMA_VERSION == 2
    del document["content_sha256"]
    path = _write(tmp_path / "psmove1.json", document)
    with pytest.raises(
        CalibrationError,
        match=r"psmove1\.json: field 'content_sha256' is missing .*edited or "
        r"damaged",
    ):
        Calibration.load(path)


def test_the_digest_is_exact_and_the_id_stays_processor_independent(tmp_path):
    original = _calibration()
    document = json.loads(original.to_json())
    assert document["content_sha256"] == model.content_digest(document)
    # A last-bit difference (another processor) keeps the id but is another content.
    nudged = original.with_sensor(
        cal.diagonal_sensor(
            "acc",
            np.diag(original.sensors["acc"].matrix) * (1 + 1e-13),
            original.sensors["acc"].bias,
            method="six-position",
            input_units="count",
            residuals=original.sensors["acc"].residuals,
        )
    )
    assert nudged.calibration_id == original.calibration_id
    assert json.loads(nudged.to_json())["content_sha256"] != document["content_sha256"]
    # The layout of the file is not its content: the same object written compactly loads.
    path = tmp_path / "compact.json"
    path.write_text(json.dumps(document, separators=(",", ":")), encoding="utf-8")
    assert Calibration.load(path).to_json() == original.to_json()


def test_a_legacy_file_without_digest_loads_when_its_id_matches_and_is_refused_without_id(tmp_path):
    document = json.loads(_calibration().to_json())
    del document["content_sha256"]
    document["schema_version"] = 1
    legacy = _write(tmp_path / "legacy.json", document)
    loaded = Calibration.load(legacy)
    assert loaded.schema_version == 1 and loaded.calibration_id == _calibration().calibration_id
    document["sensors"]["gyr"]["bias"][1] = -3.0
    with pytest.raises(CalibrationError, match=r"legacy\.json: field 'calibration_id' is .* but the parameters"):
        Calibration.load(_write(tmp_path / "legacy.json", document))
    del document["calibration_id"]
    with pytest.raises(CalibrationError, match=r"legacy\.json: field 'calibration_id' is missing"):
        Calibration.load(_write(tmp_path / "legacy.json", document))


@pytest.mark.skipif(not COMMITTED.is_dir(), reason="no committed calibration files in data/calibrated")
def test_the_committed_calibration_files_still_load():
    files = sorted(p for p in COMMITTED.glob("*.json") if p.name != "checks.json")
    assert files
    for path in files:
        loaded = Calibration.load(path)
        document = json.loads(path.read_text(encoding="utf-8"))
        assert loaded.calibration_id == document["calibration_id"], path.name


# -- 6. files read through the checked reader, written atomically --------------------------------------------------


def test_unreadable_calibration_files_are_errors_naming_the_file(tmp_path):
    text = _calibration().to_json()
    fifo = tmp_path / "fifo.json"
    os.mkfifo(fifo)
    with pytest.raises(CalibrationError, match=r"fifo\.json: the calibration file is a FIFO"):
        Calibration.load(fifo)
    huge = tmp_path / "huge.json"
    with open(huge, "wb") as stream:
        stream.truncate(model.MAX_SIDECAR_BYTES + 1)
    with pytest.raises(CalibrationError, match=r"huge\.json: the calibration file is \d+ bytes, more than"):
        Calibration.load(huge)
    bad = tmp_path / "latin1.json"
    bad.write_bytes(text.replace('"a note"', '"a n\xf6te"').encode("latin-1"))
    with pytest.raises(
        CalibrationError,
        match=r"latin1\.json, line \d+, column \d+: the calibration file is not "
        r"UTF-8",
    ):
        Calibration.load(bad)
    deep = tmp_path / "deep.json"
    deep.write_text(text.replace('"a note"', '"a note", ' + "[" * 100 + "]" * 100), encoding="utf-8")
    with pytest.raises(CalibrationError, match=r"deep\.json: the calibration file nests more than 64 levels"):
        Calibration.load(deep)
    nan = tmp_path / "nan.json"
    nan.write_text(text.replace("2e-06", "NaN"), encoding="utf-8")
    with pytest.raises(CalibrationError, match=r"nan\.json: invalid JSON in the calibration file: NaN"):
        Calibration.load(nan)
    with pytest.raises(CalibrationError, match=r"folder: the calibration file is a folder"):
        Calibration.load(tmp_path.joinpath("folder").mkdir() or tmp_path / "folder")


def test_save_writes_atomically_so_a_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    path = _calibration().save(tmp_path / "psmove1.json")
    before = path.read_bytes()
    changed = replace(_calibration(), warnings=("another note",))

    def fail(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("limbkit._io.os.replace", fail)
    with pytest.raises(OSError, match="No space left"):
        changed.save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["psmove1.json"]  # no temporary file left
    monkeypatch.undo()
    changed.save(path)
    assert Calibration.load(path).warnings == ("another note",)
