"""Which folders of a tyrex copy are benchmark recordings: the loadable ones are listed, the others named with why."""

import logging
from pathlib import Path

import numpy as np
import pytest

from limbkit import benchmark, datasets, frames

SENSOR_FILES = (
    "accelerometer.txt",
    "gyroscope-calibrated.txt",
    "gyroscope.txt",
    "magnetometer-calibrated.txt",
    "magnetometer.txt",
    "rotation-vector.txt",
    "record.properties",
)


def _layout(root, folders):
    """A tyrex-shaped tree of empty files: ``{relative folder: file names}``."""
    for folder, names in folders.items():
        (root / folder).mkdir(parents=True, exist_ok=True)
        for name in names:
            (root / folder / name).write_text("")
    return root


@pytest.fixture
def copy(tmp_path):
    return _layout(
        tmp_path / "tyrex",
        {
            "android/Anna_Nexus5_NoDist_AR": (*SENSOR_FILES, "timeAlignment.txt"),
            "android/Bert_Nexus5_Dist_AR": (*SENSOR_FILES, "timeAlignment.txt"),  # no Qualisys export
            "android/calib_acc_Nexus5_d1": SENSOR_FILES,  # calibration session: no time alignment, no export
            "android/Carl_Nexus5_NoDist_AR": [
                f for f in (*SENSOR_FILES, "timeAlignment.txt") if f != "rotation-vector.txt"
            ],
            "ios/Anna_iPhone4S_NoDist_AR": ("accelerometer.txt", "attitude.txt", "gyroscope.txt", "timeAlignment.txt"),
            "qualisys": ("Anna_Nexus5_NoDist_AR.mat", "Carl_Nexus5_NoDist_AR.mat", "Anna_iPhone4S_NoDist_AR.mat"),
        },
    )


def test_only_loadable_recordings_are_listed_and_the_rest_is_named_with_the_reason(copy, caplog):
    notes = []
    with caplog.at_level(logging.INFO, logger="limbkit.datasets"):
        listed = datasets.tyrex_recordings(copy, log=notes.append)
    assert [p.name for p in listed] == ["Anna_Nexus5_NoDist_AR"]
    skipped = dict(datasets.tyrex_survey(copy).skipped)
    assert list(skipped) == [
        "android/Bert_Nexus5_Dist_AR",
        "android/Carl_Nexus5_NoDist_AR",
        "android/calib_acc_Nexus5_d1",
        "ios/Anna_iPhone4S_NoDist_AR",
    ]
    assert "no Qualisys export qualisys/Bert_Nexus5_Dist_AR.mat" in skipped["android/Bert_Nexus5_Dist_AR"]
    assert skipped["android/Carl_Nexus5_NoDist_AR"] == "no rotation-vector.txt"
    assert "calibration session" in skipped["android/calib_acc_Nexus5_d1"]
    assert "timeAlignment.txt" in skipped["android/calib_acc_Nexus5_d1"]
    assert skipped["ios/Anna_iPhone4S_NoDist_AR"] == "no magnetometer-calibrated.txt, description.txt"
    assert len(notes) == 1 and all(folder in notes[0] for folder in skipped)
    assert notes[0] in caplog.text


def test_nothing_skipped_says_nothing(tmp_path):
    root = _layout(
        tmp_path / "tyrex",
        {
            "android/Anna_Nexus5_NoDist_AR": (*SENSOR_FILES, "timeAlignment.txt"),
            "qualisys": ("Anna_Nexus5_NoDist_AR.mat",),
        },
    )
    notes = []
    assert [p.name for p in datasets.tyrex_recordings(root, log=notes.append)] == ["Anna_Nexus5_NoDist_AR"]
    assert notes == [] and datasets.tyrex_survey(root).note() == ""


def test_a_copy_without_android_folder_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"no android/ sub-folder \(nor ios/\)"):
        datasets.tyrex_recordings(tmp_path)


def test_the_benchmark_refuses_a_recording_it_cannot_load_and_says_why(copy):
    with pytest.raises(FileNotFoundError, match=r"calib_acc_Nexus5_d1 \(a sensor calibration session"):
        benchmark.run_tyrex_benchmark(
            copy, copy / "out", broad_tuned={}, recordings=["calib_acc_Nexus5_d1"], log=lambda text: None
        )
    with pytest.raises(FileNotFoundError, match=r"Guillaume_Nexus5_Dist_AR \(not in the copy\)"):
        benchmark.run_tyrex_benchmark(copy, copy / "out", broad_tuned={}, log=lambda text: None)


def test_the_default_recordings_are_registered_whole():
    # The stored results' recordings must be fetchable and checked: every file the loader needs is registered.
    paths = {f.path for f in datasets.DATASETS["tyrex"].files}
    for name in datasets.TYREX_REGISTERED_RECORDINGS:
        assert {f"android/{name}/{file}" for file in datasets.TYREX_RECORDING_FILES} <= paths, name
        assert f"qualisys/{name}.mat" in paths, name
    ios = {p.split("/")[1] for p in paths if p.startswith("ios/")}
    assert ios and all({f"ios/{n}/{file}" for file in datasets.TYREX_IOS_RECORDING_FILES} <= paths for n in ios)


def test_every_listed_recording_of_the_real_copy_loads():
    root = datasets.pytest_skip_if_missing("tyrex")
    survey = datasets.tyrex_survey(root)
    names = [p.name for p in survey.recordings]
    assert set(datasets.TYREX_REGISTERED_RECORDINGS) <= set(names)
    assert not any(name.startswith("calib_") for name in names)
    assert all(reason for _, reason in survey.skipped)
    for folder in survey.recordings:
        session = datasets.load_tyrex_recording(folder)
        assert set(session.recordings) == {"phone", "qualisys"}


# --- the iOS recordings (iPhone 4S, Core Motion) ------------------------------------------------------------------

IOS_RECORDINGS = ("Guillaume_iPhone4S_Dist_AR", "Guillaume_iPhone4S_NoDist_AR")


@pytest.fixture(scope="module")
def ios_sessions():
    root = datasets.pytest_skip_if_missing("tyrex")
    if not all((root / "ios" / name).is_dir() for name in IOS_RECORDINGS):
        pytest.skip(f"{root} has no ios/ recordings {IOS_RECORDINGS}")
    return {name: datasets.load_tyrex_recording(root / "ios" / name) for name in IOS_RECORDINGS}


def test_ios_recordings_are_listed_as_loadable_and_calibration_sessions_are_not():
    root = datasets.pytest_skip_if_missing("tyrex")
    survey = datasets.tyrex_survey(root)
    names = [p.name for p in survey.recordings]
    assert set(IOS_RECORDINGS) <= set(names) or not (root / "ios").is_dir()
    assert all(p.parent.name == "ios" for p in survey.recordings if "iPhone" in p.name)
    calibration = [folder for folder, _ in survey.skipped if "calib_" in folder]
    assert all("calibration session" in reason for folder, reason in survey.skipped if folder in calibration)


def test_ios_channels_units_and_frames(ios_sessions):
    for session in ios_sessions.values():
        phone = session.recordings["phone"]
        units = dict(zip(phone.channels["name"], phone.channels["units"], strict=True))
        assert units["phone_acc_x"] == "m/s^2" and units["phone_gyr_x"] == "rad/s" and units["phone_mag_x"] == "uT"
        frame = dict(zip(phone.channels["name"], phone.channels["reference_frame"], strict=True))
        assert frame["phone_acc_x"] == "local" and frame["phone_ori_w"] == "global"
        meta = phone.meta["limbkit"]
        assert meta["platform"] == "ios" and "Core Motion" in meta["own_fusion"]
        assert 100.0 < phone.fs_hz < 115.0  # the device-motion stream, 107.5 Hz
        # The phone clock minus BootTime: the recording starts within a second of 0, like the Android files.
        assert 0.0 <= phone.time[0] < 1.0


def test_ios_static_specific_force_is_one_g_upward(ios_sessions):
    for name, session in ios_sessions.items():
        phone = session.recordings["phone"]
        acc, gyr = phone.vectors("phone", "acc"), phone.vectors("phone", "gyr")
        ok = np.isfinite(acc).all(axis=1) & np.isfinite(gyr).all(axis=1)
        # Where the hand-held phone is nearly still (rate below 0.1 rad/s over 0.5 s), |a| is gravity: 9.81 m/s^2
        # within the accelerometer's scale error (measured 9.92-9.93 m/s^2 on this phone, 1.1-1.3 % high).
        rate = np.convolve(np.linalg.norm(np.where(ok[:, None], gyr, 0.0), axis=1), np.ones(54) / 54, mode="same")
        still = ok & (rate < 0.1)
        assert still.sum() > 100, name
        norm = np.linalg.norm(acc[still], axis=1)
        assert np.median(norm) == pytest.approx(9.81, rel=0.03), name
        # The specific force points up: Core Motion's attitude (R_GS, NWU) takes it onto +z.
        q = phone.vectors("phone", "ori")
        good = still & np.isfinite(q).all(axis=1)
        up = frames.rotate_to_global(q[good], acc[good])
        assert np.median(up[:, 2] / np.linalg.norm(up, axis=1)) > 0.995, name


def test_ios_attitude_is_nwu_the_field_points_north_and_down(ios_sessions):
    for name, session in ios_sessions.items():
        phone = session.recordings["phone"]
        q, mag = phone.vectors("phone", "ori"), phone.vectors("phone", "mag")
        good = np.isfinite(q).all(axis=1) & np.isfinite(mag).all(axis=1)
        field = frames.rotate_to_global(q[good], mag[good])
        direction = np.median(field / np.linalg.norm(field, axis=1, keepdims=True), axis=0)
        assert direction[0] > 0.4 and abs(direction[1]) < 0.05 and direction[2] < -0.75, (name, direction)
        assert 35.0 < np.median(np.linalg.norm(mag[good], axis=1)) < 55.0  # uT: the Earth's field, indoors


def test_ios_gyroscope_agrees_with_the_motion_capture(ios_sessions):
    # The time base and its alignment with the Qualisys clock: the body rates match the phone's gyroscope after
    # one constant rotation as well as on the Android recordings (residual below 0.2 rad/s).
    for name, session in ios_sessions.items():
        alignment = benchmark.tyrex_alignment(session)
        assert alignment.body_from_phone_residual_rps < 0.2, name
        assert alignment.earth_tilt_deg < 1.0, name
        assert alignment.n_rate_samples > 1000, name


def test_an_ios_file_with_a_bad_line_is_named(tmp_path):
    root = datasets.pytest_skip_if_missing("tyrex")
    source = root / "ios" / IOS_RECORDINGS[0]
    if not source.is_dir():
        pytest.skip(f"no {source}")
    folder = tmp_path / "ios" / IOS_RECORDINGS[0]
    folder.mkdir(parents=True)
    for file in source.iterdir():
        (folder / file.name).write_bytes(file.read_bytes())
    lines = (folder / "gyroscope.txt").read_text().splitlines()
    lines[4] = lines[4].replace(" ", " x", 1)
    (folder / "gyroscope.txt").write_text("\n".join(lines) + "\n")
    (tmp_path / "qualisys").mkdir()
    (tmp_path / "qualisys" / f"{IOS_RECORDINGS[0]}.mat").write_bytes(
        (root / "qualisys" / f"{IOS_RECORDINGS[0]}.mat").read_bytes()
    )
    with pytest.raises(ValueError, match=r"gyroscope\.txt, line 5: 'x"):
        datasets.load_tyrex_recording(folder)
    (folder / "description.txt").unlink()
    with pytest.raises(FileNotFoundError, match="missing description.txt"):
        datasets.load_tyrex_recording(folder)


@pytest.mark.slow
def test_notebook_10_runs_on_the_ios_recordings(tmp_path):
    papermill = pytest.importorskip("papermill")
    root = datasets.pytest_skip_if_missing("tyrex")
    if not all((root / "ios" / name).is_dir() for name in IOS_RECORDINGS):
        pytest.skip(f"{root} has no ios/ recordings")
    notebooks = Path(__file__).resolve().parents[2] / "notebooks"
    out = papermill.execute_notebook(
        str(notebooks / "10_smartphone_benchmark.ipynb"),
        str(tmp_path / "10.ipynb"),
        parameters={"TYREX_RECORDINGS": list(IOS_RECORDINGS)},
        kernel_name="limbkit",
        cwd=str(notebooks),
        progress_bar=False,
    )
    text = "\n".join("".join(o.get("text", "")) for c in out["cells"] for o in c.get("outputs", []))
    assert "ios_core_motion" in text and "Guillaume_iPhone4S_Dist_AR" in text
    assert "E6 comparison left out" in text
