"""limbkit.calibration on a real uncalibrated IMU: the imucal example session (NilsPod, 102.4 Hz, MIT licence).

The reference is the imucal package's own Ferraris calibration of the same data (a test-only dependency), run
here. imucal scales to g = 9.81 m/s^2; limbkit to standard gravity 9.80665 m/s^2 (frames.GRAVITY_MPS2). Each
check says which g it uses; scale factors are compared after converting imucal's to 9.80665.
"""

import json
import math

import numpy as np
import pytest

from limbkit import calibration as cal
from limbkit import datasets
from limbkit.frames import GRAVITY_MPS2

SESSION = "example_ferraris_session.csv"
SECTIONS = "example_ferraris_session_list.json"
ANNOTATED = "annotated_session.csv"
FS_HZ = 102.4
IMUCAL_G = 9.81


@pytest.fixture(scope="module")
def imucal_data():
    """The folder of the imucal example data, found by limbkit's resolution rule (or the test is skipped)."""
    return datasets.pytest_skip_if_missing("imucal")


@pytest.fixture(scope="module")
def session(imucal_data):
    pd = pytest.importorskip("pandas")
    data = pd.read_csv(imucal_data / SESSION)
    gyr = data[["gyr_x", "gyr_y", "gyr_z"]].to_numpy()  # deg/s, uncalibrated
    acc = data[["acc_x", "acc_y", "acc_z"]].to_numpy()  # m/s^2, uncalibrated
    return data, gyr, acc, cal.ranges_from_section_list(imucal_data / SECTIONS)


@pytest.fixture(scope="module")
def imucal_reference(imucal_data, session):
    imucal = pytest.importorskip("imucal", reason="imucal (test-only reference) is not installed")
    pd = pytest.importorskip("pandas")
    data, gyr, acc, _ = session
    sections = pd.DataFrame(json.loads((imucal_data / SECTIONS).read_text())).T
    regions = imucal.ferraris_regions_from_section_list(data.set_index("n_samples"), sections)
    info = imucal.FerrarisCalibration().compute(regions, FS_HZ, "m/s^2", "deg/s")
    acc_cal, gyr_cal = info.calibrate(acc, gyr, "m/s^2", "deg/s")
    return info, acc_cal, gyr_cal


def calibrate(session, method, **options):
    _, gyr, acc, ranges = session
    options.setdefault("ranges", ranges)
    return cal.calibrate_imu(
        gyr,
        acc,
        FS_HZ,
        device_id="nilspod-example",
        device_model="NilsPod",
        method=method,
        acc_units="m/s^2",
        gyr_units="deg/s",
        date="2020-01-01",
        source_recording=SESSION,
        **options,
    )


def face_norms(session, sensor):
    _, gyr, acc, ranges = session
    return {pose: float(np.linalg.norm(sensor.apply(acc[slice(*ranges[pose])].mean(axis=0)))) for pose in cal.POSES}


def turn_angles_deg(session, sensor):
    _, gyr, _, ranges = session
    return {
        turn: math.degrees(float(np.linalg.norm(sensor.apply(gyr[slice(*ranges[turn])]).sum(axis=0) / FS_HZ)))
        for turn in cal.TURNS
    }


def test_the_raw_data_is_the_uncalibrated_session_described(session):
    _, gyr, acc, ranges = session
    norms = [np.linalg.norm(acc[slice(*ranges[p])].mean(axis=0)) for p in cal.POSES]
    turns = [np.linalg.norm(gyr[slice(*ranges[t])].sum(axis=0) / FS_HZ) for t in cal.TURNS]
    assert min(norms) == pytest.approx(9.24, abs=0.01) and max(norms) == pytest.approx(10.48, abs=0.01)
    assert min(turns) == pytest.approx(354.8, abs=0.1) and max(turns) == pytest.approx(371.9, abs=0.1)


def test_imucal_reference_gives_9p810_and_360_deg(session, imucal_reference):
    _, acc_cal, gyr_cal = imucal_reference
    _, _, _, ranges = session
    for pose in cal.POSES:
        assert np.linalg.norm(acc_cal[slice(*ranges[pose])].mean(axis=0)) == pytest.approx(IMUCAL_G, abs=0.001)
    for turn in cal.TURNS:
        assert np.linalg.norm(gyr_cal[slice(*ranges[turn])].sum(axis=0) / FS_HZ) == pytest.approx(360.0, abs=0.05)


def test_paper_method_brings_every_face_within_0p05_of_g(session):
    result = calibrate(session, "paper")
    norms = face_norms(session, result.sensors["acc"])
    for pose, norm in norms.items():
        assert abs(norm - GRAVITY_MPS2) < 0.05, (pose, norm)  # g = 9.80665
    assert result.sensors["acc"].model == "diagonal"
    # The hand turns calibrate the per-axis gyro scale; the cross-axis remainder is small.
    for turn, angle in turn_angles_deg(session, result.sensors["gyr"]).items():
        assert abs(angle - 360.0) < 0.5, (turn, angle)


def test_misalignment_model_within_0p005_on_every_face_and_0p5_deg_on_every_turn(session):
    result = calibrate(session, "misalignment")
    for pose, norm in face_norms(session, result.sensors["acc"]).items():
        assert abs(norm - GRAVITY_MPS2) < 0.005, (pose, norm)  # g = 9.80665
    for turn, angle in turn_angles_deg(session, result.sensors["gyr"]).items():
        assert abs(angle - 360.0) < 0.5, (turn, angle)
    # The residuals stored with the calibration are the same numbers.
    stored = result.sensors["acc"].residuals["face_norm_mps2"]
    assert stored == pytest.approx(face_norms(session, result.sensors["acc"]), abs=1e-9)


@pytest.mark.parametrize("method", ["paper", "misalignment"])
def test_scale_factors_and_offsets_match_imucal(session, imucal_reference, method):
    info, _, _ = imucal_reference
    result = calibrate(session, method)
    acc, gyr = result.sensors["acc"], result.sensors["gyr"]
    # imucal's K is raw units per true unit at g = 9.81; limbkit scaled to 9.80665.
    imucal_acc_sensitivity = np.diag(info.K_a) * IMUCAL_G / GRAVITY_MPS2
    np.testing.assert_allclose(acc.sensitivity, imucal_acc_sensitivity, rtol=0.01)
    np.testing.assert_allclose(acc.bias, info.b_a, atol=0.1)  # m/s^2
    # Gyro: limbkit's sensitivity is deg/s per rad/s; imucal's K_g deg/s per deg/s.
    np.testing.assert_allclose(gyr.sensitivity * math.pi / 180.0, np.diag(info.K_g), rtol=0.01)
    np.testing.assert_allclose(gyr.bias, info.b_g, atol=0.02)  # deg/s
    if method == "misalignment":
        np.testing.assert_allclose(acc.sensing_axes, info.R_a, atol=2e-3)
        np.testing.assert_allclose(gyr.sensing_axes, info.R_g, atol=2e-3)


def test_automatic_detection_finds_the_faces_and_turns_and_meets_the_same_bounds(session):
    _, gyr, acc, ranges = session
    result = calibrate(session, "misalignment", ranges=None)
    for label, (start, stop) in result.segments.items():
        if label in cal.TURNS:  # the detected turn holds the whole annotated turn
            assert start <= ranges[label][0] and ranges[label][1] <= stop, label
        else:  # the detected rest is on the same face as the annotated one
            segment = cal.summarise_segment(gyr, acc, start, stop)
            assert segment.nearest_pose == label and segment.tilt_deg < 10, label
    poses = {p: cal.summarise_segment(gyr, acc, *result.segments[p], p) for p in cal.POSES}
    for pose, norm in cal.face_norm_residuals(result.sensors["acc"], poses)["face_norm_mps2"].items():
        assert abs(norm - GRAVITY_MPS2) < 0.005, (pose, norm)
    for turn, angle in result.sensors["gyr"].residuals["turn_angle_deg"].items():
        assert abs(angle - 360.0) < 0.5, (turn, angle)


def test_out_of_sample_first_half_calibrates_the_second_half(session):
    _, gyr, acc, ranges = session
    poses = cal.six_position_segments(gyr, acc, FS_HZ, ranges=ranges)
    turns = cal.turn_segments(gyr, acc, FS_HZ, ranges=ranges)
    halves = {pose: cal.segment_halves(segment, gyr, acc) for pose, segment in poses.items()}
    first = {pose: h[0] for pose, h in halves.items()}
    second = {pose: h[1] for pose, h in halves.items()}
    worst = {}
    for method in ("paper", "misalignment"):
        result = cal.calibrate_from_segments(
            first,
            FS_HZ,
            device_id="nilspod-example",
            turns=turns,
            method=method,
            acc_units="m/s^2",
            gyr_units="deg/s",
            date="2020-01-01",
        )
        errors = cal.face_norm_residuals(result.sensors["acc"], second)["face_norm_mps2"]
        worst[method] = max(abs(norm - GRAVITY_MPS2) for norm in errors.values())
    # Measured: paper 0.0039, misalignment 0.0032 m/s^2 (in-sample 0.0017 and 0.0006): drift within a face,
    # not the model, limits both out of sample.
    assert worst["paper"] < 0.01 and worst["misalignment"] < 0.01


def test_ranges_from_bids_events_equal_the_section_list(session):
    pd = pytest.importorskip("pandas")
    _, _, _, ranges = session
    names = {"x_rot": "turn_x", "y_rot": "turn_y", "z_rot": "turn_z"}
    events = pd.DataFrame(
        {
            "onset": [start / FS_HZ for start, _ in ranges.values()],
            "duration": [(stop - start) / FS_HZ for start, stop in ranges.values()],
            "trial_type": [names.get(label, f"pose_{label}") for label in ranges],
        }
    )
    time = np.arange(10376) / FS_HZ
    assert cal.ranges_from_events(events, FS_HZ, time=time) == ranges


def test_raw_count_session_calibrates_to_g_and_360_deg(imucal_data):
    pd = pytest.importorskip("pandas")
    data = pd.read_csv(imucal_data / ANNOTATED)
    gyr = data[["gyr_x", "gyr_y", "gyr_z"]].to_numpy()
    acc = data[["acc_x", "acc_y", "acc_z"]].to_numpy()
    parts = data["part"].to_numpy()
    ranges = {}
    for part in pd.unique(parts):  # each part is one contiguous block of rows
        rows = np.flatnonzero(parts == part)
        ranges[cal.label_from_name(part)] = (int(rows[0]), int(rows[-1]) + 1)
    result = cal.calibrate_imu(
        gyr,
        acc,
        204.8,
        device_id="nilspod-annotated",
        method="misalignment",
        ranges=ranges,
        acc_units="count",
        gyr_units="count",
        date="2020-01-01",
    )
    assert result.sensors["acc"].residuals["face_norm_max_error_mps2"] < 0.005
    assert result.sensors["gyr"].residuals["turn_angle_max_error_deg"] < 0.5
    # About 2048 counts per g (+-16 g, 16 bit) and 16.4 counts per deg/s (+-2000 deg/s, 16 bit), within 5 %.
    np.testing.assert_allclose(result.sensors["acc"].sensitivity * GRAVITY_MPS2, 2048.0, rtol=0.05)
    np.testing.assert_allclose(result.sensors["gyr"].sensitivity * math.pi / 180.0, 16.4, rtol=0.05)


def test_calibration_applied_to_the_session_as_a_recording(session):
    recording_module = pytest.importorskip("limbkit.recording")
    _, gyr, acc, ranges = session
    recording = recording_module.Recording.from_arrays(
        "nilspod1",
        FS_HZ,
        np.arange(len(acc)) / FS_HZ,
        {("imu", "acc"): acc, ("imu", "gyr"): gyr},
        units={"acc": "m/s^2", "gyr": "deg/s"},
        meta={"limbkit": {"device_id": "nilspod-example"}},
    )
    result = calibrate(session, "misalignment")
    calibrated = result.apply(recording)
    assert calibrated.units_of("imu_gyr_x") == "rad/s" and calibrated.units_of("imu_acc_x") == "m/s^2"
    si_acc, si_gyr = calibrated.vectors("imu", "acc"), calibrated.vectors("imu", "gyr")
    for pose in cal.POSES:
        assert abs(np.linalg.norm(si_acc[slice(*ranges[pose])].mean(axis=0)) - GRAVITY_MPS2) < 0.005, pose
    for turn in cal.TURNS:
        angle = np.linalg.norm(si_gyr[slice(*ranges[turn])].sum(axis=0) / FS_HZ)
        assert abs(math.degrees(angle) - 360.0) < 0.5, turn
    with pytest.raises(cal.CalibrationError, match="is from device 'another-unit'"):
        result.apply(
            recording_module.Recording.from_arrays(
                "nilspod2",
                FS_HZ,
                np.arange(10) / FS_HZ,
                {("imu", "acc"): acc[:10], ("imu", "gyr"): gyr[:10]},
                units={"acc": "m/s^2", "gyr": "deg/s"},
                meta={"limbkit": {"device_id": "another-unit"}},
            )
        )
