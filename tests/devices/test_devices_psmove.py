"""PS Move decoders: the worked vector of the protocol notes, hand-built reports, round trips."""

import math
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from limbkit.devices import DecodeError, psmove

# Synthetic ZCM1 input report from the protocol notes (section 5), with its expected values.
ZCM1_VECTOR = bytes.fromhex(
    "01 00 10 01 c5 c8 64 00 00 00 00 12 05 64 80 38 7f a0 8f 66 80 3a 7f a2 8f 0a 80 ec 7f 1e 80 0b 80 eb 7f"
    " 1f 80 56 7f 9c 12 3a bc 34 00 00 00 00 00"
)


def test_zcm1_worked_vector():
    sample = psmove.decode_input(ZCM1_VECTOR)
    assert sample.model == "ZCM1"
    assert sample.accel == (101, -199, 4001)
    assert sample.accel_frames == ((100, -200, 4000), (102, -198, 4002))
    assert sample.gyro == (10, -21, 30)  # floor of (-20 + -21) / 2, not -20
    assert sample.magnetometer == (-100, 291, -1348)
    assert sample.buttons == 0x190010
    assert sample.buttons == psmove.Button.T | psmove.Button.MOVE | psmove.Button.PS | psmove.Button.TRIANGLE
    assert sample.sequence == 5
    assert not sample.ext_connected
    assert sample.trigger == 150
    assert sample.temperature_raw == 0x567
    assert sample.timestamp == 0x1234
    assert sample.battery == 5


def test_zcm1_worked_vector_encodes_back_to_the_same_bytes():
    assert psmove.encode_input(psmove.decode_input(ZCM1_VECTOR)) == ZCM1_VECTOR


def test_zcm2_hand_built_report():
    # Built from the byte table directly: int16 LE accel at 0x0D, gyro at 0x19, one frame only.
    report = bytearray(44)
    report[0] = 0x01
    report[1] = 0x08  # START
    report[2] = 0x80  # SQUARE
    report[4] = 0x80 | 0x0B  # T, sequence 11
    report[5] = 77
    report[0x0B] = 0xAB
    report[0x0C] = psmove.BATTERY_CHARGING
    struct.pack_into("<3h", report, 0x0D, -300, 12, 8191)
    struct.pack_into("<3h", report, 0x19, -32768, 0, 32767)
    report[0x25], report[0x26] = 0x12, 0x30
    report[0x2B] = 0xCD
    sample = psmove.decode_input(bytes(report))
    assert sample.model == "ZCM2"
    assert sample.accel == (-300, 12, 8191)
    assert sample.gyro == (-32768, 0, 32767)
    assert sample.buttons == psmove.Button.START | psmove.Button.SQUARE | psmove.Button.T
    assert sample.sequence == 11
    assert sample.trigger == 77
    assert sample.timestamp == 0xABCD
    assert sample.battery_charging
    assert sample.temperature_raw == 0x123
    assert sample.magnetometer is None


def test_ext_flag_is_not_a_button():
    report = bytearray(ZCM1_VECTOR)
    report[4] |= 0x10
    sample = psmove.decode_input(bytes(report))
    assert sample.ext_connected
    assert sample.buttons == 0x190010


@pytest.mark.parametrize("length", [0, 1, 43, 45, 48, 50])
def test_wrong_length_is_a_decode_error(length):
    with pytest.raises(DecodeError, match="bytes"):
        psmove.decode_input(bytes([1]) + bytes(max(length - 1, 0)) if length else b"")


def test_wrong_report_id_and_model_mismatch():
    with pytest.raises(DecodeError, match="report id"):
        psmove.decode_input(b"\x02" + ZCM1_VECTOR[1:])
    with pytest.raises(DecodeError, match="ZCM2"):
        psmove.decode_input(ZCM1_VECTOR, model="ZCM2")


def test_missed_reports_counts_across_the_wrap():
    assert psmove.missed_reports(4, 5) == 0
    assert psmove.missed_reports(15, 0) == 0
    assert psmove.missed_reports(14, 1) == 2


# ---------------------------------------------------------------- round trips

int16 = st.integers(-0x8000, 0x7FFF)
vec3 = st.tuples(int16, int16, int16)
byte = st.integers(0, 255)
buttons = st.integers(0, 0x1FFFFF).map(lambda b: b & psmove.BUTTON_WORD_MASK)


@st.composite
def zcm1_inputs(draw):
    return psmove.PSMoveInput(
        model="ZCM1",
        buttons=draw(buttons),
        sequence=draw(st.integers(0, 15)),
        trigger_frames=(draw(byte), draw(byte)),
        timestamp=draw(st.integers(0, 0xFFFF)),
        battery=draw(byte),
        accel_frames=(draw(vec3), draw(vec3)),
        gyro_frames=(draw(vec3), draw(vec3)),
        temperature_raw=draw(st.integers(0, 0xFFF)),
        magnetometer=draw(st.tuples(*[st.integers(-2048, 2047)] * 3)),
        ext_connected=draw(st.booleans()),
        ext_data=draw(st.binary(min_size=5, max_size=5)),
    )


@st.composite
def zcm2_inputs(draw):
    accel, gyro, trigger = draw(vec3), draw(vec3), draw(byte)
    return psmove.PSMoveInput(
        model="ZCM2",
        buttons=draw(buttons),
        sequence=draw(st.integers(0, 15)),
        trigger_frames=(trigger, trigger),
        timestamp=draw(st.integers(0, 0xFFFF)),
        battery=draw(byte),
        accel_frames=(accel, accel),
        gyro_frames=(gyro, gyro),
        temperature_raw=draw(st.integers(0, 0xFFF)),
    )


@given(st.one_of(zcm1_inputs(), zcm2_inputs()))
def test_input_round_trip(sample):
    report = psmove.encode_input(sample)
    assert len(report) == psmove.INPUT_REPORT_LENGTH[sample.model]
    assert psmove.decode_input(report) == sample


@given(zcm1_inputs())
def test_averaged_values_are_floor_means_of_the_offset_binary_words(sample):
    report = psmove.encode_input(sample)
    for base, averaged in ((0x0D, sample.accel), (0x19, sample.gyro)):
        for axis in range(3):
            older = struct.unpack_from("<H", report, base + 2 * axis)[0]
            newer = struct.unpack_from("<H", report, base + 6 + 2 * axis)[0]
            assert averaged[axis] == (older + newer) // 2 - 0x8000


def test_zcm2_refuses_two_different_frames():
    sample = psmove.PSMoveInput("ZCM2", 0, 0, (0, 0), 0, 0, ((1, 2, 3), (1, 2, 4)), ((0, 0, 0),) * 2, 0)
    with pytest.raises(ValueError, match="one sensor frame"):
        psmove.encode_input(sample)


# ---------------------------------------------------------------- calibration


def _zcm1_blob(poses, bias, ref80):
    """A ZCM1 blob written from the offset table (u16 LE with the 0x8000 offset)."""
    blob = bytearray(143)
    blob[0], blob[1] = 0x10, 0x00
    for pose, values in enumerate(poses):
        for axis, value in enumerate(values):
            struct.pack_into("<H", blob, 0x04 + 6 * pose + 2 * axis, value + 0x8000)
    for axis, offset in enumerate((0x2A, 0x2C, 0x2E)):
        struct.pack_into("<H", blob, offset, bias[axis] + 0x8000)
    for axis, offset in enumerate((0x46, 0x50, 0x5A)):
        struct.pack_into("<H", blob, offset, ref80[axis] + 0x8000)
    return bytes(blob)


ZCM1_POSES = [(10 * p + 1, 10 * p + 2, 10 * p + 3) for p in range(6)]
# x: -1 g in pose 1, +1 g in pose 3; y: -1 g in pose 5, +1 g in pose 4; z: -1 g in pose 2, +1 g in pose 0.
ZCM1_POSES[1] = (-4100, 0, 0)
ZCM1_POSES[3] = (4300, 0, 0)
ZCM1_POSES[5] = (0, -4000, 0)
ZCM1_POSES[4] = (0, 4200, 0)
ZCM1_POSES[2] = (0, 0, -3900)
ZCM1_POSES[0] = (0, 0, 4050)


def test_zcm1_calibration_maps_the_factory_poses_to_plus_and_minus_one_g():
    blob = _zcm1_blob(ZCM1_POSES, bias=(5, -7, 3), ref80=(5 + 7000, -7 + 6800, 3 + 7100))
    data = psmove.decode_calibration_blob(blob)
    assert data.model == "ZCM1"
    conversion = data.conversion()
    minus = np.array([-4100, -4000, -3900])
    plus = np.array([4300, 4200, 4050])
    np.testing.assert_allclose(conversion.accel_g(np.diag(minus)).diagonal(), [-1, -1, -1], atol=1e-12)
    np.testing.assert_allclose(conversion.accel_g(np.diag(plus)).diagonal(), [1, 1, 1], atol=1e-12)
    # +80 rpm reads (reference - bias) counts above zero rate; ZCM1 applies no run-time bias.
    rate = conversion.gyro_rad_s([7000, 6800, 7100])
    np.testing.assert_allclose(rate, [80 * 2 * math.pi / 60] * 3, rtol=1e-12)
    np.testing.assert_allclose(conversion.gyro_rad_s([0, 0, 0]), 0.0)


def test_zcm2_calibration_spans_minus_to_plus_90_rpm():
    blob = bytearray(96)
    blob[0], blob[1] = 0x10, 0x00
    poses = [(0, 0, 0)] * 6
    poses = [list(p) for p in poses]
    # x: -1 g pose1.x (0x08) / +1 g pose0.x (0x02); y: pose3.y / pose2.y; z: pose5.z / pose4.z.
    poses[1][0], poses[0][0] = -4000, 4100
    poses[3][1], poses[2][1] = -4020, 4080
    poses[5][2], poses[4][2] = -3990, 4010
    for pose, values in enumerate(poses):
        struct.pack_into("<3h", blob, 0x02 + 6 * pose, *values)
    struct.pack_into("<h", blob, 0x26, 11)
    struct.pack_into("<h", blob, 0x28, -12)
    struct.pack_into("<h", blob, 0x2A, 13)
    for axis, (hi, lo) in enumerate(((8011, -7989), (7988, -8012), (8113, -8087))):
        struct.pack_into("<h", blob, 0x30 + 8 * axis, hi)
        struct.pack_into("<h", blob, 0x42 + 8 * axis, lo)
    conversion = psmove.decode_calibration_blob(bytes(blob)).conversion()
    np.testing.assert_allclose(conversion.accel_g([-4000, -4020, -3990]), [-1, -1, -1], atol=1e-12)
    np.testing.assert_allclose(conversion.accel_g([4100, 4080, 4010]), [1, 1, 1], atol=1e-12)
    # The drift is subtracted: the raw drift reads zero rate, and max - min spans 180 rpm.
    np.testing.assert_allclose(conversion.gyro_rad_s([11, -12, 13]), 0.0, atol=1e-15)
    span = conversion.gyro_rad_s([8011, 7988, 8113]) - conversion.gyro_rad_s([-7989, -8012, -8087])
    np.testing.assert_allclose(span, [180 * 2 * math.pi / 60] * 3, rtol=1e-12)


def test_uncalibrated_conversion_is_a_pass_through():
    identity = psmove.PSMoveConversion.identity()
    np.testing.assert_array_equal(identity.accel_g([1, -2, 3]), [1, -2, 3])
    np.testing.assert_array_equal(identity.gyro_rad_s([4, 5, -6]), [4, 5, -6])


def test_degenerate_calibration_is_refused():
    poses = [(0, 0, 0)] * 6
    data = psmove.decode_calibration_blob(_zcm1_blob(poses, (0, 0, 0), (1, 1, 1)))
    with pytest.raises(DecodeError, match="same at -1 g and \\+1 g"):
        data.conversion()


def test_calibration_blocks_assemble_in_any_order():
    blob = _zcm1_blob(ZCM1_POSES, (1, 2, 3), (100, 200, 300))
    reports = psmove.calibration_feature_reports(blob, "ZCM1")
    assert [len(r) for r in reports] == [49, 49, 49]
    assert [r[:2] for r in reports] == [b"\x10\x00", b"\x10\x01", b"\x10\x82"]
    # Block 1 carries blob bytes 49..95, block 2 bytes 96..142 (after their 2-byte headers).
    assert reports[1][2:] == blob[49:96] and reports[2][2:] == blob[96:143]
    assert psmove.assemble_calibration_blob(reports[::-1], "ZCM1") == blob


def test_calibration_block_errors():
    reports = psmove.calibration_feature_reports(bytes([0x10, 0]) + bytes(94), "ZCM2")
    with pytest.raises(DecodeError, match="missing"):
        psmove.assemble_calibration_blob(reports[:1], "ZCM2")
    with pytest.raises(DecodeError, match="twice"):
        psmove.assemble_calibration_blob([reports[0], reports[0], reports[1]], "ZCM2")
    with pytest.raises(DecodeError, match="unknown block id 0x01"):
        psmove.assemble_calibration_blob([reports[0], b"\x10\x01" + bytes(47)], "ZCM2")
    with pytest.raises(DecodeError, match="49 bytes"):
        psmove.assemble_calibration_blob([reports[0][:48], reports[1]], "ZCM2")


@st.composite
def calibrations(draw):
    model = draw(st.sampled_from(psmove.MODELS))
    poses = tuple(draw(vec3) for _ in range(6))
    return psmove.PSMoveCalibrationData(
        model=model,
        accel_poses=poses,
        gyro_bias=draw(vec3),
        gyro_plus=draw(vec3),
        gyro_minus=draw(vec3) if model == "ZCM2" else None,
    )


@given(calibrations())
def test_calibration_round_trip(data):
    blob = psmove.encode_calibration_blob(data)
    assert len(blob) == psmove.CALIBRATION_BLOB_LENGTH[data.model]
    assert psmove.decode_calibration_blob(blob) == data
    reports = psmove.calibration_feature_reports(blob, data.model)
    assert psmove.decode_calibration_reports(reports, data.model) == data


# ---------------------------------------------------------------- LEDs


def test_led_report_layout():
    report = psmove.encode_led_report(psmove.PSMoveLeds(red=0xFF, green=0x10, blue=0x01, rumble=0x80))
    assert report == bytes.fromhex("06 00 ff 10 01 00 80 00 00")


@given(byte, byte, byte, byte)
@settings(max_examples=50)
def test_led_round_trip(red, green, blue, rumble):
    leds = psmove.PSMoveLeds(red, green, blue, rumble)
    assert psmove.decode_led_report(psmove.encode_led_report(leds)) == leds


def test_led_errors():
    with pytest.raises(DecodeError):
        psmove.decode_led_report(bytes(9))
    with pytest.raises(DecodeError):
        psmove.decode_led_report(b"\x06" + bytes(9))
    with pytest.raises(ValueError):
        psmove.encode_led_report(psmove.PSMoveLeds(256, 0, 0))


def test_sensor_frame_mapping_is_a_proper_rotation():
    matrix = np.array(psmove.SENSOR_FROM_RAW)
    np.testing.assert_array_equal(matrix @ matrix.T, np.eye(3))
    assert np.linalg.det(matrix) == pytest.approx(1.0)
