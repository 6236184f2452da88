"""Calibration files (versioned JSON per device) and Calibration.apply on limbkit Recordings."""

import json
import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from limbkit import calibration as cal
from limbkit.calibration import Calibration, CalibrationError
from limbkit.frames import GRAVITY_MPS2

recording_module = pytest.importorskip("limbkit.recording")
Recording = recording_module.Recording

DEVICE = "00:06:f7:12:34:56"  # a PS Move's Bluetooth address
FS = 100.0


def make_calibration(device_id=DEVICE, date="2026-12-01"):
    acc = cal.diagonal_sensor(
        "acc",
        [GRAVITY_MPS2 / 2048.0, GRAVITY_MPS2 / 2050.0, GRAVITY_MPS2 / 2040.0],
        [12.0, -30.0, 7.0],
        method="six-position, paper eq. 17-19",
        input_units="count",
        residuals={"face_norm_max_error_mps2": 0.0012},
    )
    gyr = cal.SensorCalibration(
        "gyr",
        "misalignment",
        "three turns, Ferraris 3 x 3 model",
        np.array([[1.1e-3, 1e-5, -2e-5], [3e-6, 1.05e-3, 1e-6], [0.0, -4e-6, 1.0e-3]]),
        [-10.0, 6.0, 1.0],
        "count",
        "rad/s",
        {"turn_angle_deg": {"x_rot": 360.0}},
    )
    mag = cal.SensorCalibration(
        "mag",
        "ellipsoid",
        "ellipsoid fit",
        np.eye(3) / 300.0 + 1e-5,
        [40.0, -20.0, 15.0],
        "count",
        "a.u.",
        {"field_norm_rms_error": 0.003},
    )
    return Calibration(
        device_id=device_id,
        device_model="PS Move",
        date=date,
        method="misalignment",
        sensors={"acc": acc, "gyr": gyr, "mag": mag},
        source_recording="sub-01_task-calib_motion.tsv",
        segments={"x_up": (0, 500), "x_rot": (600, 900)},
        warnings=("an example warning",),
    )


def raw_recording(device_id=DEVICE, n=50, seed=0, units="count"):
    rng = np.random.default_rng(seed)
    arrays = {
        ("hand", "acc"): rng.integers(-2100, 2100, (n, 3)),
        ("hand", "gyr"): rng.integers(-80, 80, (n, 3)),
        ("hand", "mag"): rng.integers(-300, 300, (n, 3)),
        ("hand", "temp"): rng.normal(30.0, 0.1, n),
    }
    meta = {"limbkit": {"synthetic": True, "generator": "test", "seed": seed}}
    if device_id is not None:
        meta["limbkit"]["device_id"] = device_id
    events = pd.DataFrame({"onset": [0.1], "duration": [0.2], "trial_type": ["pose_x_up"]})
    return Recording.from_arrays(
        "psmove1",
        FS,
        np.arange(n) / FS,
        arrays,
        units={"acc": "n/a", "gyr": "n/a", "mag": "n/a", "temp": "degC"},
        raw_units={"acc": units, "gyr": units, "mag": units},
        meta=meta,
        events=events,
        task_name="calib",
    )


# -- the file -----------------------------------------------------------------------------------------------------


def test_file_holds_every_field_of_the_schema():
    data = json.loads(make_calibration().to_json())
    assert data["schema"] == "limbkit-calibration" and data["schema_version"] == cal.SCHEMA_VERSION
    assert data["device"] == {"id": DEVICE, "model": "PS Move"}
    assert data["date"] == "2026-12-01" and data["method"] == "misalignment"
    assert data["source_recording"] == "sub-01_task-calib_motion.tsv"
    assert data["model_equation"] == "si = matrix @ (raw - bias)"
    acc = data["sensors"]["acc"]
    assert acc["input_units"] == "count" and acc["output_units"] == "m/s^2"
    assert data["sensors"]["gyr"]["output_units"] == "rad/s" and data["sensors"]["mag"]["output_units"] == "a.u."
    assert np.asarray(acc["matrix"]).shape == (3, 3) and len(acc["bias"]) == 3
    assert acc["residuals"] == {"face_norm_max_error_mps2": 0.0012}
    assert data["segments"] == {"x_up": [0, 500], "x_rot": [600, 900]}
    assert data["warnings"] == ["an example warning"] and data["generator"]["name"] == "limbkit"
    assert data["calibration_id"].startswith("0006f7123456_20261201_")


def test_round_trip_is_exact(tmp_path):
    original = make_calibration()
    path = original.save(tmp_path / "psmove.calibration.json")
    loaded = Calibration.load(path)
    assert loaded.calibration_id == original.calibration_id
    for kind, sensor in original.sensors.items():
        assert np.array_equal(loaded.sensors[kind].matrix, sensor.matrix)
        assert np.array_equal(loaded.sensors[kind].bias, sensor.bias)
        assert loaded.sensors[kind].residuals == sensor.residuals
    assert loaded.segments == original.segments and loaded.warnings == original.warnings
    assert loaded.to_json() == original.to_json()


finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(1e-6, 1e3), min_size=3, max_size=3),
    st.lists(finite, min_size=3, max_size=3),
    st.lists(st.floats(-1e-3, 1e-3), min_size=6, max_size=6),
)
def test_property_json_round_trip_keeps_float64_bits(scales, bias, coupling):
    matrix = np.diag(scales)
    matrix[np.triu_indices(3, 1)] = np.array(coupling[:3]) * min(scales)
    matrix[np.tril_indices(3, -1)] = np.array(coupling[3:]) * min(scales)
    sensor = cal.SensorCalibration("acc", "misalignment", "random", matrix, bias, "count", "m/s^2")
    original = Calibration(device_id="dev", device_model="", date="2026-01-31", method="x", sensors={"acc": sensor})
    loaded = Calibration.from_json(original.to_json())
    assert np.array_equal(loaded.sensors["acc"].matrix, matrix) and np.array_equal(loaded.sensors["acc"].bias, bias)


def test_calibration_id_changes_with_the_parameters():
    first = make_calibration()
    changed = first.with_sensor(cal.diagonal_sensor("acc", [0.0048] * 3, [0.0] * 3, method="m", input_units="count"))
    assert changed.calibration_id != first.calibration_id
    assert changed.calibration_id.split("_")[:2] == first.calibration_id.split("_")[:2]


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda d: d.update(schema="other"), "field 'schema' must be 'limbkit-calibration'"),
        (lambda d: d.update(schema_version=99), "schema_version 99 is not supported"),
        (lambda d: d.pop("sensors"), "required field 'sensors' is missing"),
        (lambda d: d["sensors"]["acc"].pop("bias"), "sensors.acc: required field 'bias' is missing"),
        (lambda d: d["sensors"]["acc"].update(matrix=[[1, 0], [0, 1]]), r"sensors.acc.matrix must be 3 rows of 3"),
        (lambda d: d["sensors"].update(baro={}), "sensors.baro: unknown sensor"),
        (lambda d: d["sensors"]["gyr"].update(model="quadratic"), "gyr: model must be one of"),
        (lambda d: d.update(date="1 Dec 2026"), "calibration date must be an ISO date"),
        (
            lambda d: d["sensors"]["acc"]["bias"].__setitem__(0, 13.0),
            "field 'calibration_id' is .* but the parameters give",
        ),
        (lambda d: d.update(device={"model": "x"}), "field 'device' must be an object with a string 'id'"),
    ],
)
def test_bad_files_are_refused_naming_the_field(tmp_path, edit, message):
    data = json.loads(make_calibration().to_json())
    edit(data)
    path = tmp_path / "device.calibration.json"
    path.write_text(json.dumps(data))
    with pytest.raises(CalibrationError, match=rf"device\.calibration\.json: .*{message}"):
        Calibration.load(path)


def test_unreadable_files_are_refused(tmp_path):
    path = tmp_path / "broken.json"
    path.write_text('{"schema": "limbkit-calibration",\n "schema_version": }')
    with pytest.raises(CalibrationError, match=r"broken\.json: not valid JSON \(line 2, column"):
        Calibration.load(path)
    with pytest.raises(CalibrationError, match="calibration file not found"):
        Calibration.load(tmp_path / "absent.json")
    with pytest.raises(CalibrationError, match="needs a device id"):
        Calibration(device_id=" ", device_model="", date="2026-12-01", method="paper", sensors={})


# -- application to a Recording -------------------------------------------------------------------------------


def test_apply_converts_every_calibrated_sensor_to_si_and_copies_the_rest():
    raw = raw_recording()
    calibration = make_calibration()
    calibrated = calibration.apply(raw)
    for kind, units in (("acc", "m/s^2"), ("gyr", "rad/s"), ("mag", "a.u.")):
        sensor = calibration.sensors[kind]
        # The model as documented, si = matrix @ (raw - bias), written out here rather than asked of apply().
        expected = (raw.vectors("hand", kind) - np.asarray(sensor.bias)) @ np.asarray(sensor.matrix).T
        np.testing.assert_allclose(calibrated.vectors("hand", kind), expected, rtol=0, atol=1e-12)
        for axis in "xyz":
            assert calibrated.units_of(f"hand_{kind}_{axis}") == units
            assert calibrated.channel(f"hand_{kind}_{axis}")["raw_units"] == "n/a"
    np.testing.assert_array_equal(calibrated.vectors("hand", "temp"), raw.vectors("hand", "temp"))
    assert calibrated.units_of("hand_temp") == "degC"
    assert calibrated.meta["limbkit"]["calibration_id"] == calibration.calibration_id
    assert calibrated.events.equals(raw.events) and calibrated.tracksys == raw.tracksys
    # The input is left as it was.
    assert "calibration_id" not in raw.meta["limbkit"] and raw.units_of("hand_acc_x") == "n/a"
    assert raw.vectors("hand", "acc").dtype.kind == "i"


def test_apply_gives_physical_values_on_a_static_pose():
    # A raw reading built from the inverse model of x up comes out as +g on x.
    calibration = make_calibration()
    acc = calibration.sensors["acc"].invert(np.tile([GRAVITY_MPS2, 0.0, 0.0], (20, 1)))
    gyr = calibration.sensors["gyr"].invert(np.tile([0.0, 0.0, 2 * math.pi], (20, 1)))
    raw = Recording.from_arrays(
        "mtx1",
        FS,
        np.arange(20) / FS,
        {("arm", "acc"): acc, ("arm", "gyr"): gyr},
        units={"acc": "n/a", "gyr": "n/a"},
        raw_units={"acc": "count", "gyr": "count"},
        meta={"limbkit": {"device_id": DEVICE}},
    )
    out = calibration.apply(raw)
    np.testing.assert_allclose(out.vectors("arm", "acc"), np.tile([GRAVITY_MPS2, 0, 0], (20, 1)), atol=1e-9)
    np.testing.assert_allclose(out.vectors("arm", "gyr"), np.tile([0, 0, 2 * math.pi], (20, 1)), atol=1e-12)


def test_apply_refuses_another_device():
    with pytest.raises(
        CalibrationError,
        match=r"recording 'psmove1' is from device '00:06:f7:99:99:99' but "
        r"calibration .* is of device '00:06:f7:12:34:56'",
    ):
        make_calibration().apply(raw_recording(device_id="00:06:f7:99:99:99"))


def test_apply_refuses_a_recording_without_device_id():
    with pytest.raises(CalibrationError, match=r"has no meta\['limbkit'\]\['device_id'\]"):
        make_calibration().apply(raw_recording(device_id=None))


def test_apply_refuses_other_raw_units():
    with pytest.raises(
        CalibrationError,
        match=r"channel 'hand_acc_x' is in 'mg' but the accelerometer calibration "
        r".* expects raw 'count'",
    ):
        make_calibration().apply(raw_recording(units="mg"))


def test_apply_refuses_a_calibrated_recording():
    calibration = make_calibration()
    once = calibration.apply(raw_recording())
    with pytest.raises(CalibrationError, match="is already calibrated"):
        calibration.apply(once)


def test_apply_refuses_to_leave_raw_sensor_channels_unless_asked():
    calibration = make_calibration()
    without_mag = Calibration(
        device_id=DEVICE,
        device_model="PS Move",
        date="2026-12-01",
        method="paper",
        sensors={k: v for k, v in calibration.sensors.items() if k != "mag"},
    )
    with pytest.raises(
        CalibrationError,
        match=r"channel\(s\) \['hand_mag_x', 'hand_mag_y', 'hand_mag_z'\] would stay "
        r"in raw device units",
    ):
        without_mag.apply(raw_recording())
    partial = without_mag.apply(raw_recording(), allow_partial=True)
    assert partial.units_of("hand_mag_x") == "n/a" and partial.units_of("hand_acc_x") == "m/s^2"


def test_apply_refuses_a_recording_with_nothing_to_convert():
    recording = Recording.from_arrays(
        "phone1",
        FS,
        np.arange(5) / FS,
        {("hand", "temp"): np.ones(5)},
        units={"temp": "degC"},
        meta={"limbkit": {"device_id": DEVICE}},
    )
    with pytest.raises(CalibrationError, match="has no channel this calibration converts"):
        make_calibration().apply(recording)


def test_apply_after_reading_from_disk(tmp_path):
    raw = raw_recording()
    session = recording_module.Session(subject="01", task="calib", recordings={"psmove1": raw})
    recording_module.write_session(session, tmp_path)
    reread = recording_module.read_recording(
        tmp_path / "sub-01" / "motion" / "sub-01_task-calib_tracksys-psmove1_motion.tsv"
    )
    calibrated = make_calibration().apply(reread)
    np.testing.assert_array_equal(
        calibrated.vectors("hand", "acc"), make_calibration().sensors["acc"].apply(raw.vectors("hand", "acc"))
    )
    assert calibrated.units_of("hand_gyr_z") == "rad/s"


def test_calibrated_recording_is_valid_bids(tmp_path):
    bids = pytest.importorskip("limbkit.bids")
    if bids.find_bids_validator() is None:
        pytest.skip("bids-validator-deno executable not found")
    calibrated = make_calibration().apply(raw_recording())
    recording_module.write_dataset_description(
        tmp_path, "calibrated", dataset_type="derivative", generated_by=[{"Name": "limbkit"}]
    )
    recording_module.write_readme(tmp_path, "Calibrated recordings.")
    recording_module.write_participants(tmp_path, [{"participant_id": "01"}])
    recording_module.write_session(
        recording_module.Session(subject="01", task="calib", recordings={"psmove1": calibrated}), tmp_path
    )
    report = recording_module.validate_dataset(tmp_path)
    assert report.errors == [], report.format()


def test_calibrate_imu_from_a_recordings_units_and_event_ranges():
    rng = np.random.default_rng(1)
    truth = make_calibration()
    faces, ranges, rows = [], {}, 0
    for i, axis in enumerate("xyz"):
        for sign, name in ((1, "up"), (-1, "down")):
            force = np.tile(sign * GRAVITY_MPS2 * np.eye(3)[i], (200, 1))
            faces.append(np.column_stack([force, rng.normal(0, 1e-3, (200, 3))]))
            ranges[f"pose_{axis}_{name}"] = (rows, rows + 200)
            rows += 200
    block = np.concatenate(faces)
    acc = np.round(truth.sensors["acc"].invert(block[:, :3]))
    gyr = np.round(truth.sensors["gyr"].invert(block[:, 3:]))
    events = pd.DataFrame(
        {"onset": [r[0] / FS for r in ranges.values()], "duration": [200 / FS] * 6, "trial_type": list(ranges)}
    )
    raw = Recording.from_arrays(
        "psmove1",
        FS,
        np.arange(rows) / FS,
        {("hand", "acc"): acc, ("hand", "gyr"): gyr},
        units={"acc": "n/a", "gyr": "n/a"},
        raw_units={"acc": "count", "gyr": "count"},
        meta={"limbkit": {"device_id": DEVICE, "device": "PS Move"}},
        events=events,
    )
    event_ranges = cal.ranges_from_events(raw.events, raw.fs_hz, time=raw.time)
    with pytest.warns(cal.CalibrationWarning, match="gyroscope scale not calibrated"):
        result = cal.calibrate_imu(
            raw.vectors("hand", "gyr"),
            raw.vectors("hand", "acc"),
            raw.fs_hz,
            device_id=DEVICE,
            device_model="PS Move",
            ranges=event_ranges,
            acc_units=cal.raw_units_of(raw, "hand", "acc"),
            gyr_units=cal.raw_units_of(raw, "hand", "gyr"),
            date="2026-12-01",
            gyr_si_per_unit=1e-3,
        )
    assert result.device_id == DEVICE and result.device_model == "PS Move"
    assert result.sensors["acc"].input_units == "count"
    assert result.segments["y_down"] == (600, 800)
    np.testing.assert_allclose(result.sensors["acc"].scale_factor, truth.sensors["acc"].scale_factor, rtol=1e-3)
    np.testing.assert_allclose(result.sensors["gyr"].bias, truth.sensors["gyr"].bias, atol=0.1)
    calibrated = result.apply(raw)
    assert calibrated.meta["limbkit"]["calibration_id"] == result.calibration_id
    with pytest.raises(CalibrationError, match="already calibrated"):
        result.apply(calibrated)


def test_calibration_id_is_the_same_for_last_digit_differences_and_changes_beyond_them():
    first = make_calibration()
    nudged = {}
    for kind, sensor in first.sensors.items():
        # What another processor's BLAS and SIMD loops do to a least-squares calibration: ~1e-13 relative.
        matrix = sensor.matrix * (1.0 + 3e-13 * np.sign(sensor.matrix + 0.5))
        nudged[kind] = cal.SensorCalibration(
            kind,
            sensor.model,
            sensor.method,
            matrix,
            sensor.bias * (1 + 1e-13),
            sensor.input_units,
            sensor.output_units,
            sensor.residuals,
        )
    assert not np.array_equal(nudged["gyr"].matrix, first.sensors["gyr"].matrix)
    same = Calibration(
        device_id=first.device_id, device_model=first.device_model, date=first.date, method=first.method, sensors=nudged
    )
    assert same.calibration_id == first.calibration_id
    acc = first.sensors["acc"]
    scaled = cal.SensorCalibration(
        "acc",
        acc.model,
        acc.method,
        acc.matrix * (1 + 1e-4),
        acc.bias,
        acc.input_units,
        acc.output_units,
        acc.residuals,
    )
    assert first.with_sensor(scaled).calibration_id != first.calibration_id


def test_a_file_with_an_id_of_the_full_precision_hash_still_loads():
    # Files written before ids were processor-independent carry the hash of the full-precision floats.
    calibration = make_calibration()
    document = json.loads(calibration.to_json())
    document["calibration_id"] = calibration._legacy_calibration_id()
    assert document["calibration_id"] != calibration.calibration_id
    loaded = Calibration.from_json(json.dumps(document))
    assert loaded.calibration_id == calibration.calibration_id


def test_the_id_is_of_the_parameters_not_of_the_fit_residuals():
    # An ill-conditioned fit's residuals (diagnostics) differ in the 8th digit between processors (measured: the
    # gyro's transition-direction errors, AVX-512 against AVX2); the parameters do not, and only they name the id.
    calibration = make_calibration()
    gyr = calibration.sensors["gyr"]
    residuals = {**gyr.residuals, "transition_direction_error_deg": [0.0114186493, 0.0131256910]}
    other = cal.SensorCalibration(
        "gyr", gyr.model, gyr.method, gyr.matrix, gyr.bias, gyr.input_units, gyr.output_units, residuals
    )
    assert calibration.with_sensor(other).calibration_id == calibration.calibration_id
    bias = cal.SensorCalibration(
        "gyr",
        gyr.model,
        gyr.method,
        gyr.matrix,
        np.asarray(gyr.bias) + 1e-3,
        gyr.input_units,
        gyr.output_units,
        gyr.residuals,
    )
    assert calibration.with_sensor(bias).calibration_id != calibration.calibration_id


def test_a_file_with_an_id_that_hashed_the_residuals_still_loads():
    calibration = make_calibration()
    document = json.loads(calibration.to_json())
    document["calibration_id"] = calibration._residual_calibration_id()
    loaded = Calibration.from_json(json.dumps(document))
    assert loaded.calibration_id == calibration.calibration_id
