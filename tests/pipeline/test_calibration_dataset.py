"""``limbkit calibrate``: a raw dataset to its BIDS derivative, and the pieces it adds to limbkit.calibration.

The dataset tests run on a small copy of the twin's raw dataset (``data/raw``; skipped with a message when its
bulk files are absent): one PS Move, one Wii Remote, one MTx and the truth, in the six-position, magnetometer,
turntable and goniometer sessions. The algorithm tests (gravity matching, MotionPlus decoding) build their data
here with numpy and limbkit.frames.
"""

import json
import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import limbkit
from limbkit import cli, device_facts, frames
from limbkit.bids import find_bids_validator
from limbkit.calibration import (
    Calibration,
    CalibrationError,
    detect_static_segments,
    diagonal_sensor,
    summarise_segment,
)
from limbkit.calibration import dataset as ds
from limbkit.calibration.transitions import (
    detect_static_quantised,
    gravity_matching_gyro,
    integrate_rotation,
    quantisation_step,
)
from limbkit.devices import psmove, wiimote
from limbkit.frames import GRAVITY_MPS2
from limbkit.pipeline import calibrate as driver
from limbkit.recording import read_recording, restamp_recording, validate_dataset

RAW = Path(__file__).resolve().parents[2] / "data" / "raw"
MOTION = RAW / "sub-bench" / "motion"
STEMS = (
    "task-sixpos_tracksys-psmove1",
    "task-sixpos_tracksys-wiimote1",
    "task-sixpos_tracksys-mtx1",
    "task-sixpos_tracksys-truth",
    "task-magcal_tracksys-psmove1",
    "task-turntable45_tracksys-psmove1_run-1",
    "task-turntable45_tracksys-wiimote1_run-1",
    "task-turntable45_tracksys-truth_run-1",
    "task-goniometerRoll_tracksys-psmove1",
)
needs_raw = pytest.mark.skipif(
    not (MOTION / "sub-bench_task-sixpos_tracksys-psmove1_motion.tsv").is_file(),
    reason=f"the twin's raw dataset is not in {RAW}; regenerate it with `make data` (limbkit simulate --out data/raw)",
)


def make_raw(target: Path, stems=STEMS) -> Path:
    """A raw dataset holding only ``stems`` of the twin's (files copied, scans filtered)."""
    (target / "sub-bench" / "motion").mkdir(parents=True)
    for name in ("dataset_description.json", "README.md", "participants.tsv", "participants.json"):
        shutil.copyfile(RAW / name, target / name)
    kept = []
    for stem in stems:
        for path in MOTION.glob(f"sub-bench_{stem}_*"):
            shutil.copyfile(path, target / "sub-bench" / "motion" / path.name)
        kept.append(f"motion/sub-bench_{stem}_motion.tsv")
    lines = (RAW / "sub-bench" / "sub-bench_scans.tsv").read_text().splitlines()
    rows = [lines[0]] + [line for line in lines[1:] if line.split("\t")[0] in kept]
    (target / "sub-bench" / "sub-bench_scans.tsv").write_text("\n".join(rows) + "\n")
    return target


@pytest.fixture(scope="module")
def derivative(tmp_path_factory):
    """The small raw dataset and its derivative, written once by the command line with two workers."""
    root = tmp_path_factory.mktemp("calibrate")
    raw = make_raw(root / "raw")
    out = root / "calibrated"
    code = cli.main(["calibrate", str(raw), "--out", str(out), "--jobs", "2", "--quiet"])
    assert code == 0
    return raw, out


def motion(root, stem):
    return root / "sub-bench" / "motion" / f"sub-bench_{stem}_motion.tsv"


# -- the derivative ----------------------------------------------------------------------------------------------


@needs_raw
def test_the_derivative_is_described_as_one(derivative):
    raw, out = derivative
    description = json.loads((out / "dataset_description.json").read_text())
    assert description["DatasetType"] == "derivative"
    assert description["GeneratedBy"][0]["Name"] == "limbkit"
    assert description["GeneratedBy"][0]["Version"] == limbkit.__version__
    assert description["SourceDatasets"] == [{"URL": "../raw"}]
    assert (out / ".bidsignore").read_text().split() == [ds.CALIBRATION_FOLDER]
    # Every raw recording is in the derivative, under the same name.
    raw_names = sorted(p.name for p in (raw / "sub-bench" / "motion").glob("*_motion.tsv"))
    assert sorted(p.name for p in (out / "sub-bench" / "motion").glob("*_motion.tsv")) == raw_names


@needs_raw
def test_the_derivative_validates_with_no_bids_error(derivative):
    if find_bids_validator() is None:
        pytest.skip("bids-validator-deno is not installed")
    _, out = derivative
    report = validate_dataset(out)
    assert report.errors == [], report.format()


@needs_raw
def test_one_calibration_file_per_low_cost_unit_and_what_was_done_with_each(derivative):
    _, out = derivative
    folder = out / ds.CALIBRATION_FOLDER
    assert sorted(p.name for p in folder.glob("simulated*.json")) == ["simulatedpsmove1.json", "simulatedwiimote1.json"]
    move = Calibration.load(folder / "simulatedpsmove1.json")
    assert move.device_id == "simulated-psmove1" and move.date == "2015-07-01"  # the six-position acq_time
    assert set(move.sensors) == {"acc", "gyr", "mag"}
    wii = Calibration.load(folder / "simulatedwiimote1.json")
    assert set(wii.sensors) == {"acc", "gyr"} and wii.sensors["gyr"].input_units == "deg/s"
    rows = [line.split("\t") for line in (folder / "devices.tsv").read_text().splitlines()]
    actions = {row[0]: row[3] for row in rows[1:]}
    assert actions == {"mtx1": "pass-through", "psmove1": "calibrate", "wiimote1": "calibrate", "truth": "copy"}
    check = json.loads((folder / "checks.json").read_text())["devices"]["simulated-mtx1"]
    assert check["applied"] is False and len(check["gyro_offset_radps"]) == 3


@needs_raw
def test_truth_and_factory_calibrated_recordings_are_copied_unchanged(derivative):
    raw, out = derivative
    for stem in ("task-sixpos_tracksys-mtx1", "task-sixpos_tracksys-truth", "task-turntable45_tracksys-truth_run-1"):
        for path in (raw / "sub-bench" / "motion").glob(f"sub-bench_{stem}_*"):
            assert (out / "sub-bench" / "motion" / path.name).read_bytes() == path.read_bytes(), path.name


@needs_raw
def test_calibrated_recordings_are_si_and_physically_right(derivative):
    _, out = derivative
    # The goniometer recording is not a calibration input: the calibration reaches it too.
    roll = read_recording(motion(out, "task-goniometerRoll_tracksys-psmove1"))
    assert [roll.units_of(f"psmove1_{k}_x") for k in ("acc", "gyr", "mag")] == ["m/s^2", "rad/s", "a.u."]
    assert roll.meta["limbkit"]["calibration_id"].startswith("simulatedpsmove1_20150701_")
    time = roll.time
    first = (time >= 6.0) & (time < 34.0)  # the 0 deg pose: static
    acc = roll.vectors("psmove1", "acc")[first]
    assert abs(np.linalg.norm(acc.mean(axis=0)) - GRAVITY_MPS2) < 0.02
    # At rest the gyro reads the turn-on bias of this power-up only (0.2 deg/s = 3.5e-3 rad/s typical).
    assert np.all(np.abs(roll.vectors("psmove1", "gyr")[first].mean(axis=0)) < 0.015)
    assert abs(np.linalg.norm(roll.vectors("psmove1", "mag")[first], axis=1).mean() - 1.0) < 0.01
    # The Wii Remote on the turntable at 45 rpm turns at 4.712 rad/s about its z axis, within the turn-on bias.
    spin = read_recording(motion(out, "task-turntable45_tracksys-wiimote1_run-1"))
    steady = (spin.time >= 6.5) & (spin.time < 12.5)
    rate = spin.vectors("wiimote1", "gyr")[steady].mean(axis=0)
    assert abs(rate[2] - 2 * math.pi * 45 / 60) < 0.015 and np.all(np.abs(rate[:2]) < 0.1)
    assert (
        spin.units_of("wiimote1_gyr_z") == "rad/s"
        and "calibrated to rad/s" in spin.channel("wiimote1_gyr_z")["description"]
    )
    assert spin.channel("wiimote1_flag_z")["raw_units"] == "boolean"  # the range flags stay as they were


@pytest.mark.slow
@needs_raw
def test_a_rerun_skips_what_is_unchanged_and_redoes_what_changed(tmp_path):
    raw = make_raw(tmp_path / "raw")
    out = tmp_path / "calibrated"
    first = driver.calibrate_dataset(raw, out, jobs=1, progress=False)
    assert len(first.written) == len(STEMS) and not first.skipped
    second = driver.calibrate_dataset(raw, out, jobs=1, progress=False)
    assert second.written == [] and second.computed == [] and len(second.skipped) == len(STEMS)
    # A recording that is not a calibration input changes: only it is rewritten.
    sidecar = motion(raw, "task-goniometerRoll_tracksys-psmove1").with_name(
        "sub-bench_task-goniometerRoll_tracksys-psmove1_motion.json"
    )
    meta = json.loads(sidecar.read_text())
    meta["InstitutionName"] = "bench"
    sidecar.write_text(json.dumps(meta, indent=2))
    restamp_recording(motion(raw, "task-goniometerRoll_tracksys-psmove1"))  # an edit on purpose
    third = driver.calibrate_dataset(raw, out, jobs=1, progress=False)
    assert third.computed == [] and third.written == [
        "sub-bench/motion/sub-bench_task-goniometerRoll_tracksys-psmove1_motion.tsv"
    ]
    assert json.loads((out / sidecar.relative_to(raw)).read_text())["InstitutionName"] == "bench"
    # A calibration input changes (the Wii's six-position events): its calibration is recomputed.
    events = motion(raw, "task-sixpos_tracksys-wiimote1").with_name(
        "sub-bench_task-sixpos_tracksys-wiimote1_events.tsv"
    )
    events.write_text(events.read_text().replace("pose_x_up", "pose_x_up"))  # same text: nothing to redo
    assert driver.calibrate_dataset(raw, out, jobs=1, progress=False).computed == []
    events.write_text(events.read_text().replace("8.0\t10.0\tpose_x_up", "8.5\t9.0\tpose_x_up"))
    restamp_recording(motion(raw, "task-sixpos_tracksys-wiimote1"))
    fourth = driver.calibrate_dataset(raw, out, jobs=1, progress=False)
    assert fourth.computed == ["simulated-wiimote1"]
    assert "sub-bench/motion/sub-bench_task-turntable45_tracksys-wiimote1_run-1_motion.tsv" in fourth.written
    assert not any("psmove1" in path for path in fourth.written)
    # A damaged output is rewritten.
    damaged = motion(out, "task-sixpos_tracksys-psmove1")
    damaged.write_text("broken\n")
    fifth = driver.calibrate_dataset(raw, out, jobs=1, progress=False)
    assert fifth.written == ["sub-bench/motion/sub-bench_task-sixpos_tracksys-psmove1_motion.tsv"]
    assert read_recording(damaged).n_samples > 100


@pytest.mark.slow
@needs_raw
def test_serial_and_parallel_runs_write_identical_files(derivative, tmp_path_factory):
    raw, parallel = derivative
    serial = raw.parent / "serial"
    driver.calibrate_dataset(raw, serial, jobs=1, progress=False)
    assert driver.derivative_manifest(serial) == driver.derivative_manifest(parallel)


@needs_raw
def test_manifest_is_written_checked_and_differences_are_named(derivative, tmp_path, capsys):
    raw, out = derivative
    manifest = tmp_path / "calibrated.manifest.tsv"
    assert (
        cli.main(["calibrate", str(raw), "--out", str(out), "--quiet", "--manifest", str(manifest), "--write-manifest"])
        == 0
    )
    assert cli.main(["calibrate", str(raw), "--out", str(out), "--quiet", "--manifest", str(manifest)]) == 0
    assert "matches" in capsys.readouterr().out
    extra = out / ds.CALIBRATION_FOLDER / "notes.txt"
    extra.write_text("not produced by limbkit\n")
    try:
        assert cli.main(["calibrate", str(raw), "--out", str(out), "--quiet", "--manifest", str(manifest)]) == 1
        assert "not in the manifest: calibration/notes.txt" in capsys.readouterr().err
    finally:
        extra.unlink()


# -- bad input ---------------------------------------------------------------------------------------------------


def test_command_line_refuses_a_folder_that_is_not_a_dataset(tmp_path, capsys):
    assert cli.main(["calibrate", str(tmp_path), "--out", str(tmp_path / "out")]) == 2
    assert "is not a BIDS dataset" in capsys.readouterr().err
    assert cli.main(["calibrate", str(tmp_path), "--out", str(tmp_path / "out"), "--jobs", "0"]) == 2


@needs_raw
def test_output_folder_must_be_a_dataset_or_empty_and_outside_the_raw_one(tmp_path, capsys):
    raw = make_raw(tmp_path / "raw", stems=STEMS[:1])
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "thesis.tex").write_text("\\begin{document}")
    assert cli.main(["calibrate", str(raw), "--out", str(busy), "--quiet"]) == 1
    assert "is not empty and is not a dataset" in capsys.readouterr().err
    with pytest.raises(CalibrationError, match="must not be inside the raw dataset"):
        driver.calibrate_dataset(raw, raw / "derivatives" / "calibrated", progress=False)


@needs_raw
def test_a_unit_without_a_six_position_recording_is_named(tmp_path):
    raw = make_raw(tmp_path / "raw", stems=("task-goniometerRoll_tracksys-psmove1",))
    with pytest.raises(CalibrationError, match=r"device 'simulated-psmove1' \(tracksys 'psmove1'\): no six-position"):
        driver.calibrate_dataset(raw, tmp_path / "out", jobs=1, progress=False)


@needs_raw
def test_a_magnetometer_without_its_calibration_recording_is_left_raw_and_said_so(tmp_path):
    """The rest of the device is calibrated; the magnetometer stays in counts, marked in every place a reader looks."""
    raw = make_raw(tmp_path / "raw", stems=("task-sixpos_tracksys-psmove1",))
    out = tmp_path / "out"
    report = driver.calibrate_dataset(raw, out, jobs=1, progress=False)
    calibration = Calibration.load(out / report.calibrations["simulated-psmove1"])
    assert set(calibration.sensors) == {"acc", "gyr"}
    assert any(w.startswith("mag: NOT calibrated") for w in calibration.warnings)
    assert "warning: psmove1: mag: NOT calibrated" in report.format()
    recording = read_recording(motion(out, "task-sixpos_tracksys-psmove1"))
    assert list(recording.meta["limbkit"]["uncalibrated_sensors"]) == ["mag"]
    mag = recording.channels[recording.channels["type"] == "MAGN"]
    assert set(mag["raw_units"]) == {"count"} and set(mag["units"]) == {"n/a"}
    assert all(d.startswith("NOT calibrated") for d in mag["description"])
    raw_mag = read_recording(motion(raw, "task-sixpos_tracksys-psmove1")).vectors("psmove1", "mag")
    assert np.array_equal(recording.vectors("psmove1", "mag"), raw_mag)  # nothing lost or changed
    acc = recording.vectors("psmove1", "acc")
    assert abs(np.linalg.norm(acc[:100].mean(axis=0)) - GRAVITY_MPS2) < 0.05  # the first rest
    assert "Magnetometer not calibrated" in (out / "README.md").read_text()


@needs_raw
def test_two_tracking_systems_with_one_device_id_are_refused(tmp_path):
    raw = make_raw(tmp_path / "raw", stems=("task-sixpos_tracksys-psmove1", "task-sixpos_tracksys-wiimote1"))
    sidecar = raw / "sub-bench" / "motion" / "sub-bench_task-sixpos_tracksys-wiimote1_motion.json"
    meta = json.loads(sidecar.read_text())
    meta["DeviceSerialNumber"] = "simulated-psmove1"
    sidecar.write_text(json.dumps(meta))
    with pytest.raises(CalibrationError, match="device id 'simulated-psmove1' is also used by tracksys"):
        driver.scan_dataset(raw)


@needs_raw
def test_a_turntable_run_without_rests_or_speed_is_refused():
    recording = read_recording(MOTION / "sub-bench_task-turntable45_tracksys-psmove1_run-1_motion.tsv")
    no_rest = recording.events[recording.events["trial_type"] != "rest"]

    with pytest.raises(CalibrationError, match="no 'rest' events"):
        ds.measure_turntable_run(replace(recording, events=no_rest))
    no_speed = recording.events[~recording.events["trial_type"].str.endswith("rpm")]
    with pytest.raises(CalibrationError, match="expected one constant-speed event 'turntable_<rpm>rpm'"):
        ds.measure_turntable_run(replace(recording, events=no_speed))


@needs_raw
def test_a_calibration_refuses_another_units_recording(derivative):
    _, out = derivative
    move = Calibration.load(out / ds.CALIBRATION_FOLDER / "simulatedpsmove1.json")
    wii = read_recording(MOTION / "sub-bench_task-sixpos_tracksys-wiimote1_motion.tsv")
    with pytest.raises(CalibrationError, match="is from device 'simulated-wiimote1'"):
        ds.apply_calibration(move, wii)


# -- the pieces: decoding, speeds, device ids ----------------------------------------------------------------------


def test_motionplus_counts_decode_to_deg_s_in_either_range():
    counts = np.array([[8192 + 100 * 8192 / 440, 8192 + 1000 * 8192 / 2000, 8192.0]])
    flags = np.array([[0, 1, 0]])
    np.testing.assert_allclose(ds.decode_range_switched_gyro(counts, flags), [[100.0, 1000.0, 0.0]])
    with pytest.raises(CalibrationError, match="differ in shape"):
        ds.decode_range_switched_gyro(counts, flags[:, :2])
    with pytest.raises(CalibrationError, match="must be 0 \\(slow\\) or 1 \\(fast\\)"):
        ds.decode_range_switched_gyro(counts, np.array([[0, 2, 0]]))


def test_labelled_turntable_speeds_mean_the_record_speeds():
    assert ds.standard_speed_rpm(33.3) == 100.0 / 3.0
    assert ds.standard_speed_rpm(33.33) == 100.0 / 3.0
    assert ds.standard_speed_rpm(45.0) == 45.0
    assert ds.standard_speed_rpm(40.0) == 40.0  # not a record speed: taken as labelled


def test_device_id_from_limbkit_meta_then_serial_number_then_tracksys():
    assert (
        ds.device_id_of({"limbkit": {"device_id": "00:06:f7:aa"}, "DeviceSerialNumber": "x"}, "move") == "00:06:f7:aa"
    )
    assert ds.device_id_of({"DeviceSerialNumber": "SN-17"}, "move") == "SN-17"
    assert ds.device_id_of({"DeviceSerialNumber": "n/a"}, "move") == "tracksys-move"


def test_quantisation_step_is_the_least_significant_bit_used():
    rng = np.random.default_rng(1)
    counts = np.column_stack([rng.integers(0, 100, 500), 2 * rng.integers(0, 50, 500), np.full(500, 7)])
    np.testing.assert_array_equal(quantisation_step(counts), [1.0, 2.0, 0.0])


@needs_raw
def test_quantisation_aware_detection_finds_the_wiimote_faces_plain_detection_misses():
    wii = ds.prepare_recording(read_recording(MOTION / "sub-bench_task-sixpos_tracksys-wiimote1_motion.tsv"))
    gyr = wii.vectors("wiimote1", "gyr")
    acc = wii.vectors("wiimote1", "acc").astype(float)
    acc -= (np.percentile(acc, 1, axis=0) + np.percentile(acc, 99, axis=0)) / 2  # the faces span -g to +g
    plain = {s.label for s in detect_static_segments(gyr, acc, wii.fs_hz)}
    aware = [s for s in detect_static_quantised(gyr, acc, wii.fs_hz)]
    assert not {"y_up", "z_down"} <= plain  # one count flip ends a "rest" when the threshold is zero
    assert {s.label for s in aware} >= {"x_up", "x_down", "y_up", "y_down", "z_up", "z_down"}
    # Each segment found lies inside a true rest or pose (events), so no move leaks into a mean.
    still = [
        (row.onset, row.onset + row.duration)
        for row in wii.events.itertuples()
        if row.trial_type == "rest" or row.trial_type.startswith("pose_")
    ]
    for segment in aware:
        first, last = wii.time[segment.start], wii.time[segment.stop - 1]
        assert any(start <= first and last < stop for start, stop in still), (first, last)


# -- gravity matching on synthetic moves ---------------------------------------------------------------------------

FS = 200.0
FACES = {  # orientation R_GS of each face (sensor axis up), then back to level
    "z_up": frames.quat_from_axis_angle([1, 0, 0], 0.0),
    "x_up": frames.quat_from_axis_angle([0, 1, 0], -math.pi / 2),
    "x_down": frames.quat_from_axis_angle([0, 1, 0], math.pi / 2),
    "y_up": frames.quat_from_axis_angle([1, 0, 0], math.pi / 2),
    "y_down": frames.quat_from_axis_angle([1, 0, 0], -math.pi / 2),
    "z_down": frames.quat_from_axis_angle([1, 0, 0], math.pi),
    "z_up_turned": frames.quat_from_axis_angle([0, 0, 1], math.pi / 2),  # z up, turned about the vertical
}
SEQUENCE = ("z_up", "x_up", "x_down", "y_up", "y_down", "z_up", "z_down", "z_up")


def synthetic_six_position(sequence=SEQUENCE, rest_s=2.0, move_s=2.0):
    """True body rates (rad/s), specific-force directions and rest ranges of a sequence of faces.

    Each move turns about a fixed body axis with a minimum-jerk angle profile; the true orientation is sampled
    exactly, so the directions are those of the true attitude.
    """
    quats, rates, rests = [], [], []
    n = 0
    for index, face in enumerate(sequence):
        q = FACES[face]
        if index:
            previous = quats[-1][-1]
            rotvec = frames.as_rotation(frames.quat_multiply(frames.quat_conjugate(previous), q)).as_rotvec()
            angle = float(np.linalg.norm(rotvec))
            axis = rotvec / angle
            tau = np.arange(int(move_s * FS)) / (move_s * FS)
            s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
            ds_dt = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / move_s
            quats.append(
                frames.quat_multiply(previous, frames.quat_from_axis_angle(np.tile(axis, (len(tau), 1)), angle * s))
            )
            rates.append(np.outer(angle * ds_dt, axis))
            n += len(tau)
        count = int(rest_s * FS)
        quats.append(np.tile(q, (count, 1)))
        rates.append(np.zeros((count, 3)))
        rests.append((n + 10, n + count - 10))
        n += count
    q = np.concatenate(quats)
    return np.concatenate(rates), frames.rotate_to_sensor(q, [0.0, 0.0, 1.0]), rests


def segments_of(gyr, acc, rests):
    return [summarise_segment(gyr, acc, a, b) for a, b in rests]


IDENTITY_ACC = diagonal_sensor("acc", np.ones(3), np.zeros(3), method="identity", input_units="m/s^2")


@settings(max_examples=15, deadline=None)
@pytest.mark.slow
@given(
    scales=st.lists(st.floats(0.9, 1.1), min_size=3, max_size=3),
    biases=st.lists(st.floats(-0.05, 0.05), min_size=3, max_size=3),
    tilt=st.lists(st.floats(-0.03, 0.03), min_size=3, max_size=3),
)
def test_property_gravity_matching_recovers_random_gyro_scales(scales, biases, tilt):
    """raw = true rate / scale + bias, and the accelerometer frame turned by a small rotation: scales recovered."""
    rates, directions, rests = synthetic_six_position()
    scale = np.array(scales) * math.radians(1.0)  # rad/s per raw unit (a gyro in nominal deg/s)
    gyr = rates / scale + np.array(biases)

    frame = Rotation.from_rotvec(tilt)
    acc = frame.apply(directions) * GRAVITY_MPS2
    sensor = gravity_matching_gyro(
        gyr,
        FS,
        segments_of(gyr, acc, rests),
        IDENTITY_ACC,
        bias=biases,
        input_units="deg/s",
        initial_si_per_unit=math.radians(1.0),
    )
    np.testing.assert_allclose(sensor.scale_factor, scale, rtol=1e-5)
    assert sensor.residuals["frame_rotation_deg"] == pytest.approx(math.degrees(np.linalg.norm(tilt)), abs=1e-3)
    assert sensor.residuals["transition_direction_rms_error_deg"] < 1e-3


def test_gravity_matching_holds_fixed_axes_and_fits_the_others():
    rates, directions, rests = synthetic_six_position()
    scale = np.array([1.02, 0.97, 1.01]) * math.radians(1.0)
    gyr = rates / scale
    acc = directions * GRAVITY_MPS2
    sensor = gravity_matching_gyro(
        gyr,
        FS,
        segments_of(gyr, acc, rests),
        IDENTITY_ACC,
        bias=np.zeros(3),
        fixed_sensitivity={2: 1.0 / scale[2]},
        input_units="deg/s",
    )
    np.testing.assert_allclose(sensor.scale_factor, scale, rtol=1e-5)
    assert "axis x, y" in sensor.method


def test_integrating_a_constant_rate_gives_its_angle():
    rate = np.tile([0.0, 0.0, 1.3], (401, 1))  # 2 s at 200 Hz
    q = integrate_rotation(rate, FS)
    assert math.degrees(2 * math.acos(q[0])) == pytest.approx(math.degrees(1.3 * 2.0), abs=1e-9)
    np.testing.assert_allclose(q[1:] / np.linalg.norm(q[1:]), [0, 0, 1], atol=1e-12)


def test_gravity_matching_bad_input():
    rates, directions, rests = synthetic_six_position()
    gyr = rates / math.radians(1.0)
    acc = directions * GRAVITY_MPS2
    static = segments_of(gyr, acc, rests)
    with pytest.raises(CalibrationError, match="needs at least 3 moves"):
        gravity_matching_gyro(gyr, FS, static[:3], IDENTITY_ACC, bias=np.zeros(3))
    # Moves only about the vertical do not tilt gravity: none is usable.
    spin_rates, spin_directions, spin_rests = synthetic_six_position(("z_up", "z_up_turned") * 2 + ("z_up",))
    with pytest.raises(CalibrationError, match="found 0 among 5 static segment"):
        gravity_matching_gyro(
            spin_rates,
            FS,
            segments_of(spin_rates, spin_directions * GRAVITY_MPS2, spin_rests),
            IDENTITY_ACC,
            bias=np.zeros(3),
        )
    broken = gyr.copy()
    broken[rests[1][1] + 50] = np.nan
    with pytest.raises(CalibrationError, match="NaN gyro sample"):
        gravity_matching_gyro(broken, FS, static, IDENTITY_ACC, bias=np.zeros(3))
    with pytest.raises(CalibrationError, match="every gyro axis is fixed"):
        gravity_matching_gyro(
            gyr, FS, static, IDENTITY_ACC, bias=np.zeros(3), fixed_sensitivity={0: 1.0, 1: 1.0, 2: 1.0}
        )
    # Moves about x and y only (the faces x and y up and down from z up): z is not constrained.
    planar = ("z_up", "x_up", "z_up", "y_up", "z_up", "x_down", "z_up")
    p_rates, p_directions, p_rests = synthetic_six_position(planar)
    with pytest.raises(CalibrationError, match="do not constrain"):
        gravity_matching_gyro(
            p_rates,
            FS,
            segments_of(p_rates, p_directions * GRAVITY_MPS2, p_rests),
            IDENTITY_ACC,
            bias=np.zeros(3),
            fit_frame_rotation=False,
            initial_si_per_unit=1.0,
        )


def test_raw_count_facts_are_what_the_decoders_produce_from_all_zero_and_all_one_reports():
    def psmove_frames(byte):
        length = psmove.INPUT_REPORT_LENGTH[psmove.ZCM1]
        report = psmove.decode_input(bytes([psmove.INPUT_REPORT_ID]) + bytes([byte]) * (length - 1), psmove.ZCM1)
        return np.asarray(report.accel_frames).reshape(-1, 3), np.asarray(report.gyro_frames).reshape(-1, 3)

    for kind_index in (0, 1):
        low, high = psmove_frames(0x00)[kind_index], psmove_frames(0xFF)[kind_index]
        assert set(low.ravel()) == {device_facts.PSMOVE_RAW_RANGE[0]}
        assert set(high.ravel()) == {device_facts.PSMOVE_RAW_RANGE[1]}

    def wii_accel(byte):
        return np.asarray(wiimote.decode_input(bytes([wiimote.CORE_ACCEL]) + bytes([byte]) * 21).accel)

    assert wii_accel(0x00).tolist() == [low for low, _ in device_facts.WIIMOTE_ACC_RAW_RANGES]
    assert wii_accel(0xFF).tolist() == [high for _, high in device_facts.WIIMOTE_ACC_RAW_RANGES]
    assert (
        min(r[0] for r in device_facts.WIIMOTE_ACC_RAW_RANGES),
        max(r[1] for r in device_facts.WIIMOTE_ACC_RAW_RANGES),
    ) == device_facts.WIIMOTE_ACC_RAW_RANGE

    def motionplus(byte):
        frame = wiimote.decode_motionplus(bytes([byte] * 5 + [(byte & 0xFC) | 0x02]))
        return [frame.yaw, frame.roll, frame.pitch]

    assert motionplus(0x00) == [device_facts.MOTIONPLUS_RAW_RANGE[0]] * 3
    assert motionplus(0xFF) == [device_facts.MOTIONPLUS_RAW_RANGE[1]] * 3
    # The saturation limits calibration reads are the innermost of the three axes.
    assert [v.tolist() for v in ds.raw_count_limits("wiimote", "acc")] == [[0.0] * 3, [1022.0] * 3]
    assert [v.tolist() for v in ds.raw_count_limits("psmove", "gyr")] == [[-32768.0] * 3, [32767.0] * 3]
    assert [v.tolist() for v in ds.raw_count_limits("wiimote", "gyr")] == [[0.0] * 3, [16383.0] * 3]
