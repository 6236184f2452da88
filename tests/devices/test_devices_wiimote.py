"""Wii Remote and MotionPlus decoders: worked vectors, hand-built reports, round trips."""

import math
import zlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from limbkit.devices import DecodeError, wiimote

MP_VECTOR = bytes.fromhex("10 20 30 87 7E 82")  # protocol notes, section 2.6


def test_motionplus_worked_vector():
    sample = wiimote.decode_motionplus(MP_VECTOR)
    assert (sample.yaw, sample.roll, sample.pitch) == (8464, 7968, 8240)
    assert sample.yaw_slow and sample.roll_slow and sample.pitch_slow
    assert not sample.extension_connected


def test_motionplus_worked_vector_rates_with_both_documented_constants():
    sample = wiimote.decode_motionplus(MP_VECTOR)
    kernel = wiimote.MotionPlusScale.kernel().rates_deg_s(sample)
    np.testing.assert_allclose(kernel, [14.61, -12.03, 2.58], atol=0.005)
    wiiuse = wiimote.MotionPlusScale.wiiuse().rates_deg_s(sample)
    np.testing.assert_allclose(wiiuse, [13.6, -11.2, 2.4], atol=1e-9)
    rad = wiimote.MotionPlusScale.kernel().rates_rad_s(sample)
    np.testing.assert_allclose(rad, np.radians(kernel))


def test_fast_range_flag_uses_the_fast_sensitivity():
    fast = wiimote.decode_motionplus(bytes([0x10, 0x20, 0x30, 0x84, 0x7C, 0x82]))
    assert not (fast.yaw_slow or fast.roll_slow or fast.pitch_slow)
    # 272 counts above zero are 272 / (8192 / 2000) deg/s in the fast range.
    assert wiimote.MotionPlusScale.kernel().rates_deg_s(fast)[0] == pytest.approx(272 * 2000 / 8192)


def test_pass_through_and_invalid_frames():
    frame = wiimote.decode_motionplus(bytes([1, 2, 3, 4, 5, 0xFC]))
    assert isinstance(frame, wiimote.PassThroughFrame)
    with pytest.raises(DecodeError, match="invalid frame"):
        wiimote.decode_motionplus(bytes([1, 2, 3, 4, 5, 0x03]))
    with pytest.raises(DecodeError, match="6 bytes"):
        wiimote.decode_motionplus(b"\x00" * 5)


def test_accelerometer_ten_bits_from_the_button_bytes():
    # 0x31 report: BB0 bits 5-6 are x bits 1-0; BB1 bit 5 is y bit 1, bit 6 is z bit 1.
    report = bytes([0x31, 0x60 | 0x10, 0x20 | 0x40 | 0x08, 0x80, 0x81, 0x9A])
    sample = wiimote.decode_input(report)
    assert sample.accel == (0x80 << 2 | 3, 0x81 << 2 | 2, 0x9A << 2 | 2)
    assert sample.buttons == wiimote.Button.PLUS | wiimote.Button.A


def test_extension_bytes_of_0x35_and_0x37():
    core = bytes([0x00, 0x00, 0x80, 0x80, 0x80])
    r35 = bytes([0x35]) + core + MP_VECTOR + bytes(10)
    r37 = bytes([0x37]) + core + bytes(range(10)) + MP_VECTOR
    for report in (r35, r37):
        sample = wiimote.decode_input(report)
        assert wiimote.decode_motionplus(sample.extension[:6]).yaw == 8464
    assert wiimote.decode_input(r37).ir == bytes(range(10))
    assert len(wiimote.decode_input(r35).extension) == 16


def test_status_read_reply_and_ack():
    status = wiimote.decode_input(bytes([0x20, 0x00, 0x80, 0x1A, 0x00, 0x00, 0xC8]))
    assert status.buttons == wiimote.Button.HOME
    assert status.extension_connected and status.ir_enabled and not status.battery_low
    assert status.leds == 0x1 and status.battery_raw == 200
    assert wiimote.needs_reporting_mode_resend(status)
    payload = bytes(range(1, 11))
    reply = wiimote.decode_input(bytes([0x21, 0, 0, 0x90, 0x00, 0x16]) + payload + bytes(6))
    assert (reply.error, reply.address, reply.data) == (0, 0x0016, payload)
    ack = wiimote.decode_input(bytes([0x22, 0, 0, 0x16, 0x00]))
    assert (ack.report_id, ack.error) == (0x16, 0)


def test_input_errors():
    with pytest.raises(DecodeError, match="unsupported report id 0x3E"):
        wiimote.decode_input(b"\x3e" + bytes(21))
    with pytest.raises(DecodeError, match="expected 22 bytes"):
        wiimote.decode_input(b"\x37" + bytes(10))
    with pytest.raises(DecodeError, match="empty"):
        wiimote.decode_input(b"")


def test_output_reports_exact_bytes():
    assert wiimote.encode_reporting_mode(0x31) == bytes.fromhex("12 04 31")
    assert wiimote.encode_reporting_mode(0x35) == bytes.fromhex("12 04 35")
    assert wiimote.encode_reporting_mode(0x37) == bytes.fromhex("12 04 37")
    assert wiimote.encode_reporting_mode(0x37, rumble=True) == bytes.fromhex("12 05 37")
    assert wiimote.read_accel_calibration_report() == bytes.fromhex("17 00 00 00 16 00 0A")
    assert wiimote.encode_output(wiimote.SetLeds(0b0001)) == bytes.fromhex("11 10")
    assert wiimote.encode_output(wiimote.RequestStatus()) == bytes.fromhex("15 00")
    assert wiimote.motionplus_detect_report() == bytes.fromhex("17 04 A6 00 FA 00 06")


def test_motionplus_activation_sequence():
    reports = wiimote.motionplus_activation_reports()
    expected = [("A600F0", 0x55), ("A600FB", 0x00), ("A600FE", 0x04)]
    assert len(reports) == 3
    for report, (address, value) in zip(reports, expected, strict=True):
        assert len(report) == 22
        assert report[:6] == bytes([0x16, 0x04]) + bytes.fromhex(address) + b"\x01"
        assert report[6] == value and report[7:] == bytes(15)
    with_ext = wiimote.motionplus_activation_reports(wiimote.MotionPlusMode.NUNCHUK_PASSTHROUGH, init_extension=True)
    assert [r[2:5].hex() for r in with_ext] == ["a400f0", "a400fb", "a600f0", "a600fb", "a600fe"]
    assert with_ext[-1][6] == 0x05
    assert wiimote.motionplus_activation_reports(wiimote.MotionPlusMode.CLASSIC_PASSTHROUGH)[-1][6] == 0x07


def test_identify_extension():
    assert wiimote.identify_extension(bytes.fromhex("0000A6200005")) == "motionplus-inactive"
    assert wiimote.identify_extension(bytes.fromhex("0100A4200005")) == "motionplus-inactive"
    assert wiimote.identify_extension(bytes.fromhex("0000A4200405")) == "motionplus"
    assert wiimote.identify_extension(bytes.fromhex("0000A4200505")) == "motionplus-nunchuk"
    assert wiimote.identify_extension(bytes.fromhex("0000A4200705")) == "motionplus-classic"
    assert wiimote.identify_extension(bytes.fromhex("0000A4200000")) == "unknown"


# ---------------------------------------------------------------- EEPROM calibration


def test_accel_calibration_decoding_and_conversion():
    zero = (0x201, 0x1FE, 0x203)
    one = (0x266, 0x263, 0x26A)
    data = bytearray(
        [
            zero[0] >> 2,
            zero[1] >> 2,
            zero[2] >> 2,
            (zero[0] & 3) << 4 | (zero[1] & 3) << 2 | zero[2] & 3,
            one[0] >> 2,
            one[1] >> 2,
            one[2] >> 2,
            (one[0] & 3) << 4 | (one[1] & 3) << 2 | one[2] & 3,
            0x80 | 0x21,
        ]
    )
    data.append((0x55 + sum(data)) & 0xFF)
    calibration = wiimote.decode_accel_calibration(bytes(data))
    assert calibration.zero == zero and calibration.one == one
    assert calibration.motor and calibration.speaker_volume == 0x21
    np.testing.assert_allclose(calibration.accel_g([zero, one]), [[0, 0, 0], [1, 1, 1]])
    data[9] ^= 0xFF
    with pytest.raises(DecodeError, match="checksum"):
        wiimote.decode_accel_calibration(bytes(data))


@given(
    st.tuples(*[st.integers(0, 0x3FF)] * 3),
    st.tuples(*[st.integers(0, 0x3FF)] * 3),
    st.booleans(),
    st.integers(0, 0x7F),
)
def test_accel_calibration_round_trip(zero, one, motor, volume):
    calibration = wiimote.AccelCalibration(zero, one, motor, volume)
    encoded = wiimote.encode_accel_calibration(calibration)
    if any(z == o for z, o in zip(zero, one, strict=True)):
        with pytest.raises(DecodeError):
            wiimote.decode_accel_calibration(encoded)
    else:
        assert wiimote.decode_accel_calibration(encoded) == calibration


# ---------------------------------------------------------------- MotionPlus calibration block

u16 = st.integers(0, 0xFFFF)


@st.composite
def mp_ranges(draw):
    zeros = [draw(u16) for _ in range(3)]
    scales = [draw(u16.filter(lambda s, z=z: s != z)) for z in zeros]
    return wiimote.MotionPlusCalibrationRange(*zeros, *scales, draw(st.integers(1, 255)))


@given(mp_ranges(), mp_ranges(), st.integers(0, 255), st.integers(0, 255))
def test_motionplus_calibration_round_trip(fast, slow, uid1, uid2):
    calibration = wiimote.MotionPlusCalibration(fast, slow, uid1, uid2)
    block = wiimote.encode_motionplus_calibration(calibration)
    assert len(block) == 32
    # CRC-32 of bytes 0x00-0x0D followed by 0x10-0x1D, high half at 0x0E, low half at 0x1E.
    crc = zlib.crc32(block[0:14] + block[16:30])
    assert block[14:16] == (crc >> 16).to_bytes(2, "big") and block[30:32] == (crc & 0xFFFF).to_bytes(2, "big")
    assert wiimote.decode_motionplus_calibration(block) == calibration


def test_motionplus_calibration_crc_is_verified():
    rng = wiimote.MotionPlusCalibrationRange(0x7C00, 0x7D00, 0x7E00, 0xB000, 0xB100, 0xB200, 45)
    block = bytearray(wiimote.encode_motionplus_calibration(wiimote.MotionPlusCalibration(rng, rng)))
    block[3] ^= 1
    with pytest.raises(DecodeError, match="CRC"):
        wiimote.decode_motionplus_calibration(bytes(block))
    wiimote.decode_motionplus_calibration(bytes(block), verify_crc=False)


def test_scale_from_calibration_block():
    # At raw14 = zero16 / 4 the rate is 0; at raw14 = scale16 / 4 it is degrees_div_6 * 6 deg/s.
    fast = wiimote.MotionPlusCalibrationRange(0x8000, 0x8004, 0x7FF8, 0xC000, 0xC004, 0xBFF8, 200)
    slow = wiimote.MotionPlusCalibrationRange(0x8010, 0x8014, 0x8018, 0xA010, 0xA014, 0xA018, 45)
    scale = wiimote.motionplus_scale(wiimote.MotionPlusCalibration(fast, slow))
    at_zero = wiimote.MotionPlusSample(0x8010 // 4, 0x8014 // 4, 0x8018 // 4, True, True, True)
    np.testing.assert_allclose(scale.rates_deg_s(at_zero), 0.0, atol=1e-12)
    at_scale = wiimote.MotionPlusSample(0xC000 // 4, 0xC004 // 4, 0xBFF8 // 4, False, False, False)
    np.testing.assert_allclose(scale.rates_deg_s(at_scale), [1200.0] * 3)
    assert wiimote.motionplus_scale(None).source.startswith("linux")


# ---------------------------------------------------------------- memory reads


def test_assemble_memory_from_two_replies():
    first = wiimote.WiimoteReadReply(0, 0, 0x0020, bytes(range(16)))
    second = wiimote.WiimoteReadReply(0, 0, 0x0030, bytes(range(16, 32)))
    assert wiimote.assemble_memory([first, second], 0xA40020, 32) == bytes(range(32))
    with pytest.raises(DecodeError, match="expected 0x0020"):
        wiimote.assemble_memory([second, first], 0xA40020, 32)
    with pytest.raises(DecodeError, match="error 8"):
        wiimote.assemble_memory([wiimote.WiimoteReadReply(0, 8, 0x0020, b"\0")], 0xA40020, 32)
    with pytest.raises(DecodeError, match="16 bytes received"):
        wiimote.assemble_memory([first], 0xA40020, 32)


# ---------------------------------------------------------------- round trips

buttons = st.integers(0, 0xFFFF).map(lambda b: b & wiimote.BUTTON_MASK)
even_ten_bit = st.integers(0, 0x1FF).map(lambda v: 2 * v)  # y and z have 9 significant bits
accel = st.tuples(st.integers(0, 0x3FF), even_ten_bit, even_ten_bit)
data_reports = st.one_of(
    st.builds(wiimote.WiimoteData, st.just(0x30), buttons),
    st.builds(wiimote.WiimoteData, st.just(0x31), buttons, accel),
    st.builds(wiimote.WiimoteData, st.just(0x35), buttons, accel, st.just(b""), st.binary(min_size=16, max_size=16)),
    st.builds(
        wiimote.WiimoteData,
        st.just(0x37),
        buttons,
        accel,
        st.binary(min_size=10, max_size=10),
        st.binary(min_size=6, max_size=6),
    ),
)
inputs = st.one_of(
    data_reports,
    st.builds(
        wiimote.WiimoteStatus,
        buttons,
        st.booleans(),
        st.booleans(),
        st.booleans(),
        st.booleans(),
        st.integers(0, 15),
        st.integers(0, 255),
    ),
    st.builds(
        wiimote.WiimoteReadReply,
        buttons,
        st.integers(0, 15),
        st.integers(0, 0xFFFF),
        st.binary(min_size=1, max_size=16),
    ),
    st.builds(wiimote.WiimoteAck, buttons, st.integers(0, 255), st.integers(0, 255)),
)


@given(inputs)
def test_input_round_trip(sample):
    assert wiimote.decode_input(wiimote.encode_input(sample)) == sample


space = st.sampled_from([wiimote.SPACE_EEPROM, wiimote.SPACE_REGISTERS])
outputs = st.one_of(
    st.builds(wiimote.SetLeds, st.integers(0, 15), st.booleans()),
    st.builds(wiimote.SetReportingMode, st.integers(0x30, 0x3F), st.booleans(), st.booleans()),
    st.builds(wiimote.RequestStatus, st.booleans()),
    st.builds(wiimote.WriteMemory, space, st.integers(0, 0xFFFFFF), st.binary(min_size=1, max_size=16), st.booleans()),
    st.builds(wiimote.ReadMemory, space, st.integers(0, 0xFFFFFF), st.integers(1, 0xFFFF), st.booleans()),
)


@given(outputs)
def test_output_round_trip(command):
    report = wiimote.encode_output(command)
    assert bool(report[1] & 1) == command.rumble  # byte 1 bit 0 is always the rumble flag
    assert wiimote.decode_output(report) == command


mp_frames = st.one_of(
    st.builds(wiimote.MotionPlusSample, *[st.integers(0, 0x3FFF)] * 3, *[st.booleans()] * 4),
    st.builds(wiimote.PassThroughFrame, st.binary(min_size=6, max_size=6).map(lambda b: b[:5] + bytes([b[5] & 0xFC]))),
)


@given(mp_frames)
def test_motionplus_round_trip(frame):
    assert wiimote.decode_motionplus(wiimote.encode_motionplus(frame)) == frame


def test_motionplus_rate_is_zero_at_the_kernel_zero():
    rest = wiimote.MotionPlusSample(8192, 8192, 8192, True, False, True)
    assert wiimote.MotionPlusScale.kernel().rates_rad_s(rest) == (0.0, 0.0, 0.0)
    assert math.isclose(wiimote.MotionPlusScale.kernel().slow.counts_per_deg_s[0], 8192 / 440)
