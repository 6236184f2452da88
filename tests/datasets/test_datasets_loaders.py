"""Loaders of the public datasets into Sessions and Recordings, on the real files; clear errors on broken ones."""

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from scipy.io import loadmat, savemat

from limbkit import datasets, frames

BROAD_TRIAL = "24_disturbed_tapping_A.mat"


def real(name: str, *parts: str) -> Path:
    """A path inside dataset ``name``, found by limbkit's resolution rule; skips the test when it is missing."""
    return datasets.pytest_skip_if_missing(name).joinpath(*parts)


# --- BROAD ------------------------------------------------------------------------------------------------------


def test_broad_trial_loads_as_a_session_with_the_optical_reference_in_nwu():
    trial = real("broad", BROAD_TRIAL)

    session = datasets.load_broad_trial(trial)
    raw = loadmat(trial)
    imu, omc = session.recordings["imu"], session.recordings["omc"]
    assert session.subject == "broad" and session.task == "trial24"
    assert imu.fs_hz == pytest.approx(285.714, abs=1e-3)
    np.testing.assert_array_equal(imu.vectors("imu", "gyr"), raw["imu_gyr"])
    assert imu.units_of("imu_mag_x") == "uT"
    # Physical: at rest the accelerometer reads +g along the direction the reference says is up (NWU z).
    q = omc.vectors("imu", "ori")
    first = np.flatnonzero(np.isfinite(q).all(axis=1))[:200]
    up_in_sensor = frames.rotate_to_sensor(q[first], [0.0, 0.0, 1.0])
    acc = imu.vectors("imu", "acc")[first]
    cosine = np.sum(up_in_sensor * acc, axis=1) / np.linalg.norm(acc, axis=1)
    assert np.median(cosine) > math.cos(math.radians(3.0))
    # NWU vs ENU: the same rotation, re-expressed with a -90 deg turn about the vertical
    q_enu = raw["opt_quat"][first]
    np.testing.assert_allclose(frames.quat_enu_from_nwu(q[first]), q_enu, atol=1e-12)
    # The movement flag and its events agree, and lost optical samples stay NaN.
    flag = omc.vectors("movement", "flag")
    np.testing.assert_array_equal(flag, raw["movement"].ravel())
    events = omc.events
    assert events["trial_type"].eq("movement").all()
    assert events["duration"].sum() * imu.fs_hz == pytest.approx(flag.sum(), abs=len(events))
    assert np.isnan(q).any(axis=1).sum() == np.isnan(raw["opt_quat"]).any(axis=1).sum()
    info = imu.meta["limbkit"]
    assert info["error_group"] == "acc_disturbed" and "tapping" in info["groups"]


def test_broad_groups_follow_the_trial_numbers():
    assert datasets.broad_group("01_undisturbed_slow_rotation_A") == "undisturbed"
    assert datasets.broad_group("27_disturbed_phone_vibration_B.mat") == "acc_disturbed"
    assert datasets.broad_group("39_disturbed_mixed") == "mag_disturbed"
    with pytest.raises(ValueError, match="BROAD trial name"):
        datasets.broad_group("trial_one")


def test_a_truncated_or_incomplete_broad_file_is_named_with_what_is_missing(tmp_path):
    trial = real("broad", BROAD_TRIAL)
    truncated = tmp_path / "24_disturbed_tapping_A.mat"
    truncated.write_bytes(trial.read_bytes()[:200_000])
    with pytest.raises(ValueError, match=r"24_disturbed_tapping_A\.mat.*(truncated|missing)"):
        datasets.load_broad_trial(truncated)
    with pytest.raises(FileNotFoundError, match="BROAD trial file not found"):
        datasets.load_broad_trial(tmp_path / "nope.mat")

    content = {k: v for k, v in loadmat(trial).items() if not k.startswith("__")}
    del content["opt_quat"]
    incomplete = tmp_path / "25_incomplete.mat"
    savemat(incomplete, content)
    with pytest.raises(ValueError, match="missing variable.*opt_quat"):
        datasets.load_broad_trial(incomplete)
    content = {k: v for k, v in loadmat(trial).items() if not k.startswith("__")}
    content["imu_acc"] = content["imu_acc"][:-5]
    short = tmp_path / "26_short.mat"
    savemat(short, content)
    with pytest.raises(ValueError, match="imu_acc has .* samples but imu_gyr has"):
        datasets.load_broad_trial(short)


def test_broad_hdf5_form_reads_the_same_variables(tmp_path):
    trial = real("broad", BROAD_TRIAL)
    h5py = pytest.importorskip("h5py", reason="h5py is needed for the .hdf5 form of BROAD")

    raw = {k: v for k, v in loadmat(trial).items() if not k.startswith("__") and k != "info"}
    path = tmp_path / "24_disturbed_tapping_A.hdf5"
    with h5py.File(path, "w") as handle:
        for name, value in raw.items():
            handle[name] = value
    from_hdf5 = datasets.load_broad_trial(path)
    from_mat = datasets.load_broad_trial(trial)
    np.testing.assert_array_equal(
        from_hdf5.recordings["omc"].samples.to_numpy(), from_mat.recordings["omc"].samples.to_numpy()
    )


def test_an_unknown_file_type_is_refused(tmp_path):
    path = tmp_path / "01_trial.csv"
    path.write_text("1,2,3\n")
    with pytest.raises(ValueError, match=r"\.mat or \.hdf5"):
        datasets.read_broad_arrays(path)


# --- tyrex --------------------------------------------------------------------------------------------------------


def test_tyrex_recording_loads_phone_and_motion_capture_on_one_clock():
    folder = real("tyrex", "android", "Guillaume_Nexus5_Dist_AR")
    session = datasets.load_tyrex_recording(folder)
    phone, qualisys = session.recordings["phone"], session.recordings["qualisys"]
    assert phone.fs_hz == pytest.approx(200.0, rel=0.02)
    assert qualisys.fs_hz == 60.0
    offset = float((folder / "timeAlignment.txt").read_text())
    assert qualisys.time[0] == pytest.approx(-offset)
    # Physical: the phone's gyroscope and the rigid body's rate agree in magnitude once on the same clock.
    q = qualisys.vectors("rigidbody", "ori")
    ok = np.isfinite(q).all(axis=1)
    rotation = frames.as_rotation(np.where(ok[:, None], q, [1.0, 0.0, 0.0, 0.0]))
    rate_body = np.linalg.norm((rotation[:-1].inv() * rotation[1:]).as_rotvec(), axis=1) * qualisys.fs_hz
    t_mid = qualisys.time[:-1] + 0.5 / qualisys.fs_hz
    gyr = phone.vectors("phone", "gyr")
    good = np.isfinite(gyr).all(axis=1)
    rate_phone = np.interp(t_mid, phone.time[good], np.linalg.norm(gyr[good], axis=1))
    inside = ok[:-1] & ok[1:] & (t_mid > phone.time[0]) & (t_mid < phone.time[-1])
    assert np.corrcoef(rate_body[inside], rate_phone[inside])[0, 1] > 0.9
    # Android's rotation vector, now NWU: at the start the phone is nearly still, so it agrees with gravity.
    ori = phone.vectors("phone", "ori")
    acc = phone.vectors("phone", "acc")
    first = np.flatnonzero(np.isfinite(ori).all(axis=1))[:50]
    up = frames.rotate_to_sensor(ori[first], [0.0, 0.0, 1.0])
    cosine = np.sum(up * acc[first], axis=1) / np.linalg.norm(acc[first], axis=1)
    assert np.median(cosine) > math.cos(math.radians(5.0))
    assert qualisys.channels["reference_frame"].eq("qualisys").all()


def test_tyrex_gaps_are_reported_and_left_as_nan():
    session = datasets.load_tyrex_recording(real("tyrex", "android", "Guillaume_Nexus5_NoDist_AR"))
    phone = session.recordings["phone"]
    gaps = phone.meta["limbkit"]["stream_gaps_s"]["gyr"]
    assert len(gaps) == 2 and gaps[0][1] - gaps[0][0] > 20.0  # the recording's own 24 s without gyroscope
    gyr = phone.vectors("phone", "gyr")
    inside = (phone.time > gaps[0][0] + 1.0) & (phone.time < gaps[0][1] - 1.0)
    assert np.isnan(gyr[inside]).all()
    assert np.isfinite(phone.vectors("phone", "acc")).all()


def test_tyrex_missing_files_are_named(tmp_path):
    tyrex = real("tyrex")
    source = tyrex / "android" / "Guillaume_Nexus5_Dist_AR"
    copy = tmp_path / "android" / source.name
    shutil.copytree(source, copy)
    (copy / "gyroscope-calibrated.txt").unlink()
    with pytest.raises(FileNotFoundError, match="gyroscope-calibrated.txt"):
        datasets.load_tyrex_recording(copy)
    shutil.copy(source / "gyroscope-calibrated.txt", copy / "gyroscope-calibrated.txt")
    with pytest.raises(FileNotFoundError, match="Qualisys export not found"):
        datasets.load_tyrex_recording(copy)
    lines = (source / "accelerometer.txt").read_text().splitlines()
    (copy / "accelerometer.txt").write_text("\n".join(lines[:100] + ["0.5 1.0 2.0"] + lines[100:200]) + "\n")
    with pytest.raises(ValueError, match=r"accelerometer\.txt:101"):
        datasets.load_tyrex_recording(copy, qualisys=tyrex / "qualisys" / f"{source.name}.mat")


# --- Xsens MT Manager ---------------------------------------------------------------------------------------------


def test_mtmanager_export_loads_with_a_unit_quaternion_that_agrees_with_gravity():
    recording = datasets.load_mtmanager(real("xsens-mtmanager", "data_xsens.txt"))
    assert recording.fs_hz == 50.0
    q = recording.vectors("imu", "ori")
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-3)
    acc = recording.vectors("imu", "acc")
    assert np.median(np.linalg.norm(acc, axis=1)) == pytest.approx(9.81, abs=0.2)
    # The Xsens global frame has z up: the accelerometer points along the up direction the quaternion gives
    up = frames.rotate_to_sensor(q / np.linalg.norm(q, axis=1, keepdims=True), [0.0, 0.0, 1.0])
    cosine = np.sum(up * acc, axis=1) / np.linalg.norm(acc, axis=1)
    assert np.median(cosine) > math.cos(math.radians(10.0))
    assert np.all(np.diff(recording.time) > 0)
    assert recording.units_of("imu_gyr_x") == "rad/s"


def test_mtmanager_bad_line_is_named(tmp_path):
    lines = real("xsens-mtmanager", "data_xsens.txt").read_text().splitlines()
    header_end = next(i for i, line in enumerate(lines) if not line.startswith("//")) + 1
    lines[header_end + 3] = lines[header_end + 3].replace("\t", "\tx", 1)
    path = tmp_path / "broken.txt"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=rf"broken\.txt:{header_end + 4}"):
        datasets.load_mtmanager(path)
    with pytest.raises(FileNotFoundError, match="MT Manager export not found"):
        datasets.load_mtmanager(tmp_path / "missing.txt")
