"""Smartphone imports: tyrex (real files), Sensor Logger zips and folders, phyphox, HyperIMU."""

import io
import zipfile

import numpy as np
import pytest

from limbkit import datasets
from limbkit.devices import DecodeError, phone
from limbkit.frames import as_rotation


def _tyrex(name):
    return phone.read_tyrex_android(datasets.pytest_skip_if_missing("tyrex") / "android" / name)


def _interp(stream, times):
    columns = range(stream.values.shape[1])
    return np.column_stack([np.interp(times, stream.time_s, stream.values[:, k]) for k in columns])


@pytest.mark.parametrize("recording", ["Guillaume_Nexus5_NoDist_AR", "Guillaume_Nexus5_Dist_AR"])
def test_tyrex_units_and_streams(recording):
    export = _tyrex(recording)
    assert {"acc", "gyr", "gyr_uncal", "mag", "mag_uncal", "ori", "lin_acc"} <= set(export.streams)
    assert export["acc"].units == "m/s^2" and export["gyr"].units == "rad/s" and export["mag"].units == "uT"
    assert export["gyr_uncal"].extra["bias"].shape == export["gyr_uncal"].values.shape
    assert export.meta["properties"]["Device"]["model"] == "Nexus 5"
    assert isinstance(export.meta["time_alignment_s"], float)
    # At rest (gyro below 0.03 rad/s) the specific force is one standard gravity: m/s^2, not g.
    at_rest = np.linalg.norm(_interp(export["gyr"], export["acc"].time_s), axis=1) < 0.03
    assert at_rest.sum() > 10
    assert np.median(np.linalg.norm(export["acc"].values[at_rest], axis=1)) == pytest.approx(9.81, abs=0.3)
    # The geomagnetic field is tens of uT.
    assert 20 < np.median(np.linalg.norm(export["mag"].values, axis=1)) < 70
    np.testing.assert_allclose(np.linalg.norm(export["ori"].values, axis=1), 1.0, atol=1e-3)


def test_tyrex_gravity_is_on_z_when_the_phone_lies_face_up():
    export = _tyrex("Guillaume_Nexus5_NoDist_AR")
    first = export["acc"].time_s < export["acc"].time_s[0] + 0.3
    mean = export["acc"].values[first].mean(axis=0)
    assert mean[2] > 9.5 and abs(mean[0]) < 1.5 and abs(mean[1]) < 1.5  # Android: z out of the screen


def test_tyrex_rotation_vector_takes_gravity_up_and_the_field_north():
    export = _tyrex("Guillaume_Nexus5_NoDist_AR")
    ori = export["ori"]
    rotation = as_rotation(ori.values)  # scalar first, device to East-North-Up
    acc_enu = np.median(rotation.apply(_interp(export["acc"], ori.time_s)), axis=0)
    np.testing.assert_allclose(acc_enu, [0.0, 0.0, 9.8], atol=0.3)
    mag_enu = np.median(rotation.apply(_interp(export["mag"], ori.time_s)), axis=0)
    # Grenoble, northern hemisphere: the field points north (+y in ENU), none east, and dips downwards.
    assert mag_enu[1] > 15 and abs(mag_enu[0]) < 0.2 * mag_enu[1] and mag_enu[2] < -20


def test_tyrex_gyroscope_matches_the_rotation_vector_rate():
    export = _tyrex("Guillaume_Nexus5_NoDist_AR")
    ori = export["ori"]
    rotation = as_rotation(ori.values)
    body_rate = (rotation[:-1].inv() * rotation[1:]).as_rotvec() / np.diff(ori.time_s)[:, None]
    gyro = _interp(export["gyr"], 0.5 * (ori.time_s[1:] + ori.time_s[:-1]))
    for axis in range(3):
        slope = np.polyfit(gyro[:, axis], body_rate[:, axis], 1)[0]
        assert slope == pytest.approx(1.0, abs=0.06), f"axis {axis}: rad/s about the device axes"


def test_tyrex_bad_line_names_file_and_line():
    with pytest.raises(DecodeError, match="accelerometer.txt:2: 'x'"):
        phone.parse_tyrex_text("0.1 1 2 3\n0.2 1 x 3\n", "accelerometer.txt")
    with pytest.raises(DecodeError, match=":2: 3 fields"):
        phone.parse_tyrex_text("0.1 1 2 3\n0.2 1 2\n", "accelerometer.txt")
    rv = phone.parse_tyrex_text("0.5 0 0 0.6 0.8\n", "rotation-vector.txt")
    np.testing.assert_allclose(rv.values, [[0.8, 0.0, 0.0, 0.6]])  # (x, y, z, w) -> (w, x, y, z)


# ---------------------------------------------------------------- Sensor Logger

ACCEL_CSV = "time,seconds_elapsed,z,y,x\n1700000000000000000,0.0,0.3,0.2,0.1\n1700000000010000000,0.01,0.6,0.5,0.4\n"
TOTAL_CSV = "time,seconds_elapsed,z,y,x\n1700000000000000000,0.0,9.8,0.2,0.1\n"
GYRO_CSV = "time,seconds_elapsed,z,y,x\n1700000000000000000,0.0,0.03,0.02,0.01\n"
ORIENT_CSV = "time,seconds_elapsed,qz,qy,qx,qw,roll,pitch,yaw\n1700000000000000000,0.0,0,0,0,1,0.1,0.2,0.3\n"


def _zip(members, path=None):
    buffer = io.BytesIO() if path is None else path
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, text in members.items():
            archive.writestr(name, text)
    if path is None:
        buffer.seek(0)
    return buffer


def test_sensor_logger_zip_reads_columns_by_name(tmp_path):
    path = tmp_path / "export.zip"
    _zip(
        {
            "rec/Accelerometer.csv": ACCEL_CSV,
            "rec/TotalAcceleration.csv": TOTAL_CSV,
            "rec/Gyroscope.csv": GYRO_CSV,
            "rec/Orientation.csv": ORIENT_CSV,
            "rec/Annotation.csv": "time,text\n",
            "rec/Camera/1.jpg": "x",
        },
        path,
    )
    export = phone.read_sensor_logger(path)
    np.testing.assert_allclose(export["lin_acc"].values, [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]])  # z,y,x -> x,y,z
    np.testing.assert_allclose(export["lin_acc"].time_s, [0.0, 0.01])
    assert export["lin_acc"].extra["time_epoch_ns"][1] == 1700000000010000000  # exact nanoseconds
    np.testing.assert_allclose(export["acc"].values, [[0.1, 0.2, 9.8]])
    assert export["gyr"].units == "rad/s"
    np.testing.assert_allclose(export["ori"].values, [[1, 0, 0, 0]])
    assert export["ori"].components == ("w", "x", "y", "z")
    assert export.meta["platform"] == "android"
    assert any("Annotation" in name for name in export.meta["ignored"])


def test_sensor_logger_ios_accelerations_are_converted_to_android_signs(tmp_path):
    metadata = "device name,platform,standardisation\nphone,ios,false\n"
    export = phone.read_sensor_logger(
        _zip({"Accelerometer.csv": ACCEL_CSV, "Gyroscope.csv": GYRO_CSV, "Metadata.csv": metadata})
    )
    np.testing.assert_allclose(export["lin_acc"].values[0], [-0.1, -0.2, -0.3])
    np.testing.assert_allclose(export["gyr"].values[0], [0.01, 0.02, 0.03])  # rates agree on both platforms
    assert export.meta["converted_to_android_convention"]
    standardised = metadata.replace("false", "true")
    export = phone.read_sensor_logger(_zip({"Accelerometer.csv": ACCEL_CSV, "Metadata.csv": standardised}))
    np.testing.assert_allclose(export["lin_acc"].values[0], [0.1, 0.2, 0.3])


def test_sensor_logger_folder(tmp_path):
    (tmp_path / "Accelerometer.csv").write_text(ACCEL_CSV)
    (tmp_path / "Gyroscope.csv").write_text(GYRO_CSV)
    export = phone.read_sensor_logger(tmp_path)
    assert set(export.streams) == {"lin_acc", "gyr"}


@pytest.mark.parametrize("name", ["../evil", "rec/../../evil.csv", "/etc/evil.csv", "..\\evil.csv", "C:/evil.csv"])
def test_sensor_logger_refuses_path_traversal(name):
    archive = _zip({"Accelerometer.csv": ACCEL_CSV, name: "x"})
    with pytest.raises(DecodeError, match="refusing"):
        phone.read_sensor_logger(archive)


def test_sensor_logger_refuses_a_decompression_bomb():
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("Accelerometer.csv", ACCEL_CSV)
        archive.writestr("Gyroscope.csv", b"0" * (20 * 2**20))  # 20 MiB of one byte: about 1000:1
    buffer.seek(0)
    with pytest.raises(DecodeError, match="decompression bomb"):
        phone.read_sensor_logger(buffer)
    buffer.seek(0)
    with pytest.raises(DecodeError, match="over the limit"):
        phone.read_sensor_logger(buffer, limits=phone.ArchiveLimits(max_member_bytes=2**20))


def test_sensor_logger_refuses_links_and_member_floods():
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        link = zipfile.ZipInfo("Gyroscope.csv")
        link.external_attr = (0o120777) << 16
        archive.writestr(link, "/etc/passwd")
    buffer.seek(0)
    with pytest.raises(DecodeError, match="symbolic link"):
        phone.read_sensor_logger(buffer)
    many = _zip({f"f{k}.txt": "" for k in range(20)})
    with pytest.raises(DecodeError, match="members"):
        phone.read_sensor_logger(many, limits=phone.ArchiveLimits(max_members=10))


def test_sensor_logger_corrupt_archive_and_bad_rows():
    with pytest.raises(DecodeError, match="not a readable zip"):
        phone.read_sensor_logger(io.BytesIO(b"PK\x03\x04 this is not a zip"))
    bad = ACCEL_CSV + "1700000000020000000,0.02,oops,0.1,0.1\n"
    with pytest.raises(DecodeError, match="Accelerometer.csv:4, column 'z'"):
        phone.read_sensor_logger(_zip({"Accelerometer.csv": bad}))
    with pytest.raises(DecodeError, match="no Sensor Logger sensor CSV"):
        phone.read_sensor_logger(_zip({"notes.txt": "hello"}))


# ---------------------------------------------------------------- phyphox

PHYPHOX_ACC = (
    '"Time (s)","Acceleration x (m/s^2)","Acceleration y (m/s^2)","Acceleration z (m/s^2)"\n'
    "0.000E0,1.0E-1,2.0E-1,9.8E0\n1.0E-2,1.1E-1,2.1E-1,9.7E0\n"
)


def test_phyphox_comma_csv():
    export = phone.parse_phyphox_csv(PHYPHOX_ACC, "Raw Data.csv")
    np.testing.assert_allclose(export["acc"].values, [[0.1, 0.2, 9.8], [0.11, 0.21, 9.7]])
    np.testing.assert_allclose(export["acc"].time_s, [0.0, 0.01])
    assert export["acc"].units == "m/s^2"


def test_phyphox_tab_and_decimal_comma_variants():
    tab = '"Time (s)"\t"Gyroscope x (rad/s)"\t"Gyroscope y (rad/s)"\t"Gyroscope z (rad/s)"\n0\t0.5\t-0.5\t1\n'
    assert phone.parse_phyphox_csv(tab)["gyr"].values.tolist() == [[0.5, -0.5, 1.0]]
    semicolon = (
        '"Time (s)";"Magnetic Field x (µT)";"Magnetic Field y (µT)";"Magnetic Field z (µT)"\n0,5;12,5;-3,25;40\n'
    )
    export = phone.parse_phyphox_csv(semicolon)
    assert export["mag"].units == "uT"
    np.testing.assert_allclose(export["mag"].time_s, [0.5])
    np.testing.assert_allclose(export["mag"].values, [[12.5, -3.25, 40.0]])


def test_phyphox_several_sensors_with_their_own_time_columns():
    text = (
        '"Time (s)","Acceleration x (m/s^2)","Acceleration y (m/s^2)","Acceleration z (m/s^2)",'
        '"Time (s)","Gyroscope x (rad/s)","Gyroscope y (rad/s)","Gyroscope z (rad/s)","Absolute (rad/s)"\n'
        "0,0,0,9.8,0,0.1,0,0,0.1\n0.01,0,0,9.8,,,,,\n"
    )
    export = phone.parse_phyphox_csv(text)
    assert len(export["acc"]) == 2 and len(export["gyr"]) == 1
    assert export["gyr"].extra["Absolute (rad/s)"].tolist() == [0.1]


def test_phyphox_unknown_unit_is_refused():
    with pytest.raises(DecodeError, match="unknown quantity or unit"):
        phone.parse_phyphox_csv('"Time (s)","Acceleration x (g)","Acceleration y (g)","Acceleration z (g)"\n0,0,0,1\n')


# ---------------------------------------------------------------- HyperIMU


def test_hyperimu_line_with_timestamp_mac_and_gps():
    line = "1500000000123,AA:BB:CC:DD:EE:FF,0.1,9.8,0.2,0.01,0.02,0.03,45.2,5.7,212.0\r\n"
    sample = phone.parse_hyperimu_line(line, 2, timestamp=True, mac=True, gps=True)
    assert sample.timestamp == 1500000000123 and sample.mac == "AA:BB:CC:DD:EE:FF"
    assert sample.values == ((0.1, 9.8, 0.2), (0.01, 0.02, 0.03))
    assert sample.gps == (45.2, 5.7, 212.0)
    with pytest.raises(DecodeError, match="2 sensors need 6"):
        phone.parse_hyperimu_line("1,2,3,4,5,6,7,8,9", 2)
    with pytest.raises(DecodeError, match="multiple of 3"):
        phone.parse_hyperimu_line("1,2,3,4")
    with pytest.raises(DecodeError, match="MAC"):
        phone.parse_hyperimu_line("1,zz,3,4,5", timestamp=True, mac=True)


def test_hyperimu_stream_split_on_hash():
    lines, rest = phone.split_hyperimu_stream("1,2,3#4,5,6#7,8", "#")
    assert lines == ["1,2,3", "4,5,6"] and rest == "7,8"


def test_hyperimu_file_log():
    text = (
        "@ HyperIMU\n@Sensors: Accelerometer - Gyroscope\n@ SamplingTime: 20ms\n"
        "0.1,9.8,0.2,0.01,0.02,0.03\n0.2,9.7,0.3,0.04,0.05,0.06\n"
    )
    export = phone.parse_hyperimu_text(text, "HIMU-test.csv")
    np.testing.assert_allclose(export["acc"].time_s, [0.0, 0.02])
    np.testing.assert_allclose(export["gyr"].values[1], [0.04, 0.05, 0.06])
    assert export["acc"].units == "m/s^2" and export["gyr"].units == "rad/s"
    with pytest.raises(DecodeError, match="HIMU-test.csv:5"):
        phone.parse_hyperimu_text(text.replace("0.04", "x"), "HIMU-test.csv")
