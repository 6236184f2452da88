"""Fuzzing: random and mutated inputs make every decoder raise DecodeError or succeed, nothing else.

Each case mutates a few valid inputs (bit flips, replaced, inserted, deleted and duplicated bytes,
truncation) and mixes in purely random ones; more than 100 000 inputs in total, seeded, so a failure is
reproducible from the printed input.
"""

import contextlib
import io
import random
import zipfile

import pytest

from limbkit.devices import DecodeError, phone, psmove, wiimote, xsens

INTERESTING = (0x00, 0x01, 0x7F, 0x80, 0xFA, 0xFE, 0xFF)


def mutate(seed: bytes, rng: random.Random) -> bytes:
    data = bytearray(seed)
    for _ in range(rng.randint(1, 4)):
        choice = rng.randrange(7)
        position = rng.randrange(len(data) + 1)
        if choice == 0 and data:
            data[min(position, len(data) - 1)] ^= 1 << rng.randrange(8)
        elif choice == 1 and data:
            data[min(position, len(data) - 1)] = rng.choice(INTERESTING) if rng.random() < 0.5 else rng.randrange(256)
        elif choice == 2:
            data[position:position] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
        elif choice == 3:
            del data[position : position + rng.randint(1, 8)]
        elif choice == 4:
            del data[position:]
        elif choice == 5 and data:
            a = rng.randrange(len(data))
            data[position:position] = data[a : a + rng.randint(1, 16)]
        elif choice == 6:
            data += bytes(rng.randrange(256) for _ in range(rng.randint(1, 32)))
    return bytes(data)


def inputs(seeds, count, rng, max_random=64):
    for _ in range(count):
        if rng.random() < 0.2:
            yield bytes(rng.randrange(256) for _ in range(rng.randrange(max_random + 1)))
        else:
            yield mutate(rng.choice(seeds), rng)


def run(decode, seeds, count, name):
    rng = random.Random(f"fuzz-{name}")
    for data in inputs(seeds, count, rng):
        try:
            decode(data)
        except DecodeError:
            pass
        except Exception as error:  # noqa: BLE001 - the point of the test
            pytest.fail(f"{name} raised {type(error).__name__}: {error} on input {data.hex()}")
    return count


# ---------------------------------------------------------------- seeds

ZCM1 = bytes.fromhex(
    "01 00 10 01 c5 c8 64 00 00 00 00 12 05 64 80 38 7f a0 8f 66 80 3a 7f a2 8f 0a 80 ec 7f 1e 80 0b 80 eb 7f"
    " 1f 80 56 7f 9c 12 3a bc 34 00 00 00 00 00"
)
ZCM2 = psmove.encode_input(psmove.PSMoveInput("ZCM2", 0x10, 3, (9, 9), 77, 5, ((1, -2, 3),) * 2, ((4, 5, -6),) * 2, 99))
POSES = tuple((100 + 7 * p, -200 + 11 * p, 300 - 13 * p) for p in range(6))  # distinct on every axis
BLOB1 = psmove.encode_calibration_blob(psmove.PSMoveCalibrationData("ZCM1", POSES, (1, 2, 3), (7000, 6900, 7100)))
BLOB2 = psmove.encode_calibration_blob(
    psmove.PSMoveCalibrationData("ZCM2", POSES, (1, 2, 3), (8000, 8000, 8000), (-8000, -8000, -8000))
)
WIIMOTE_INPUTS = [
    bytes.fromhex("20 00 80 1A 00 00 C8"),
    bytes([0x21, 0, 0, 0x90, 0x00, 0x16]) + bytes(range(16)),
    bytes.fromhex("22 00 00 16 00"),
    bytes.fromhex("30 00 08"),
    bytes.fromhex("31 60 58 80 81 9A"),
    bytes([0x35, 0, 0, 0x80, 0x80, 0x80]) + bytes.fromhex("10 20 30 87 7E 82") + bytes(10),
    bytes([0x37, 0, 0, 0x80, 0x80, 0x80]) + bytes(10) + bytes.fromhex("10 20 30 87 7E 82"),
]
WIIMOTE_OUTPUTS = [
    bytes.fromhex("11 10"),
    bytes.fromhex("12 04 37"),
    bytes.fromhex("15 00"),
    bytes.fromhex("17 00 00 00 16 00 0A"),
    *wiimote.motionplus_activation_reports(),
]
ACCEL_CAL = wiimote.encode_accel_calibration(wiimote.AccelCalibration((0x200, 0x200, 0x200), (0x266, 0x264, 0x26A)))
MP_RANGE = wiimote.MotionPlusCalibrationRange(0x7C00, 0x7D00, 0x7E00, 0xB000, 0xB100, 0xB200, 45)
MP_CAL = wiimote.encode_motionplus_calibration(wiimote.MotionPlusCalibration(MP_RANGE, MP_RANGE, 1, 2))
MTDATA_LAYOUTS = [xsens.mtdata_layout(m, s) for m, s in ((6, 1), (0x4000, 1), (0x0004, 0x0209), (0x0807, 0x0105))]
MTDATA = [bytes(layout.length) for layout in MTDATA_LAYOUTS] + [
    bytes.fromhex(
        "3DCCCCCD3E4CCCCD411CF5C33C23D70ABCA3D70A3CF5C28F3F0000003DCCCCCDBF4CCCCD3F8000000000000000000000000000000004D2"
    )
]
MASTER_LAYOUTS = [xsens.mtdata_layout(2, 0x41), xsens.mtdata_layout(2, 0x41)]
CONFIG = xsens.encode_configuration(
    xsens.Configuration(
        0x00300123,
        1152,
        0,
        0,
        0,
        0,
        b"20261201",
        b"12000000",
        (xsens.DeviceConfiguration(0x00300123, 54, 6, 1), xsens.DeviceConfiguration(0x00300124, 22, 0x4000, 1)),
    )
)
FRAMES = [
    xsens.go_to_config(),
    xsens.set_output_mode(6),
    xsens.set_period(1152),
    xsens.encode_frame(0x32, MTDATA[-1]),
    xsens.encode_frame(0x32, bytes(300)),
    xsens.acknowledge(xsens.MID.REQ_DID, b"\x00\x30\x01\x23"),
]
MTDATA2 = bytes.fromhex("1020 02 a986 1060 04 0314ed53 4020 0c bc8e5466c0e82f10bf9ad29e")

TEXT = {
    "mtmanager": "// Sample rate: 50.0Hz\nCounter\tAcc_X\tAcc_Y\tAcc_Z\tQuat_w\tQuat_x\tQuat_y\tQuat_z\t\n"
    "65535\t0.1\t0.2\t9.8\t1\t0\t0\t0\t\n0\t0.1\t0.2\t9.8\t1\t0\t0\t0\t\n",
    "hyperimu": "@Sensors: Accelerometer - Gyroscope\n@ SamplingTime: 20ms\n0.1,9.8,0.2,0.01,0.02,0.03\n1,2,3,4,5,6\n",
    "phyphox": '"Time (s)","Acceleration x (m/s^2)","Acceleration y (m/s^2)","Acceleration z (m/s^2)"\n'
    "0.000E0,1.0E-1,2.0E-1,9.8E0\n1.0E-2,1.1E-1,2.1E-1,9.7E0\n",
    "tyrex": "0.487953008 0.42486572 0.31829834 9.779709\n0.492988409 0.45877075 0.30358887 9.70488\n",
    "tyrex-rv": "0.416114629 0.029551007 -0.013426517 0.75656736 0.6531097 0.17453292\n",
    "logger": "time,seconds_elapsed,z,y,x\n1700000000000000000,0.0,0.3,0.2,0.1\n1700000000010000000,0.01,0.6,0.5,0.4\n",
}


def _zip_seed():
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("rec/Accelerometer.csv", TEXT["logger"])
        archive.writestr("rec/Metadata.csv", "platform,standardisation\nios,false\n")
    return buffer.getvalue()


def _text(decode):
    return lambda data: decode(data.decode("latin-1"))


def _calibration_and_conversion(data):
    psmove.decode_calibration_blob(data).conversion()


def _blocks(data):
    psmove.assemble_calibration_blob([data[k : k + 49] for k in range(0, len(data), 49)], "ZCM1")


def _stream(data):
    rng = random.Random(len(data))
    parser, position = xsens.XbusStreamParser(), 0
    while position < len(data):
        size = rng.randint(1, 40)
        parser.feed(data[position : position + size])
        position += size
    parser.close()


def _mtdata(data):
    for layout in MTDATA_LAYOUTS:
        with contextlib.suppress(DecodeError):
            xsens.decode_mtdata(data, layout)


def _layout(data):
    data = data.ljust(6, b"\0")
    xsens.mtdata_layout(int.from_bytes(data[:2], "big"), int.from_bytes(data[2:6], "big"))


def _replies(data):
    frame = xsens.XbusFrame(0xFF, data[0] if data else 0, data[1:])
    for decode in (
        xsens.decode_device_id,
        xsens.decode_product_code,
        xsens.decode_firmware_rev,
        xsens.decode_error,
        xsens.decode_output_settings_reply,
        lambda f: xsens.decode_u16_reply(f, xsens.MID.SET_PERIOD_ACK),
    ):
        with contextlib.suppress(DecodeError):
            decode(frame)


def _mp_calibration(data):
    wiimote.decode_motionplus_calibration(data, verify_crc=len(data) % 2 == 0)


CASES = {
    "psmove.decode_input": (psmove.decode_input, [ZCM1, ZCM2], 12000),
    "psmove.decode_calibration_blob": (_calibration_and_conversion, [BLOB1, BLOB2], 4000),
    "psmove.assemble_calibration_blob": (_blocks, [b"".join(psmove.calibration_feature_reports(BLOB1, "ZCM1"))], 3000),
    "psmove.decode_led_report": (psmove.decode_led_report, [bytes.fromhex("06 00 ff 10 01 00 80 00 00")], 2000),
    "wiimote.decode_input": (wiimote.decode_input, WIIMOTE_INPUTS, 12000),
    "wiimote.decode_output": (wiimote.decode_output, WIIMOTE_OUTPUTS, 6000),
    "wiimote.decode_accel_calibration": (wiimote.decode_accel_calibration, [ACCEL_CAL], 3000),
    "wiimote.decode_motionplus": (wiimote.decode_motionplus, [bytes.fromhex("10 20 30 87 7E 82")], 4000),
    "wiimote.decode_motionplus_calibration": (_mp_calibration, [MP_CAL], 3000),
    "wiimote.identify_extension": (wiimote.identify_extension, [bytes.fromhex("0000A4200405")], 1000),
    "xsens.decode_frame": (xsens.decode_frame, FRAMES, 10000),
    "xsens.XbusStreamParser": (_stream, [b"".join(FRAMES), b"".join(FRAMES[::-1]) * 2], 3000),
    "xsens.decode_mtdata": (_mtdata, MTDATA, 8000),
    "xsens.decode_master_mtdata": (lambda d: xsens.decode_master_mtdata(d, MASTER_LAYOUTS), [bytes(50)], 3000),
    "xsens.decode_configuration": (xsens.decode_configuration, [CONFIG], 3000),
    "xsens.decode_mtdata2": (xsens.decode_mtdata2, [MTDATA2], 5000),
    "xsens.mtdata_layout": (_layout, [bytes.fromhex("0006 00000001"), bytes.fromhex("4000 00000309")], 3000),
    "xsens reply decoders": (_replies, FRAMES, 3000),
    "xsens.parse_mtmanager_text": (_text(xsens.parse_mtmanager_text), [TEXT["mtmanager"].encode()], 3000),
    "phone.parse_hyperimu_line": (phone.parse_hyperimu_line, [b"0.1,9.8,0.2,0.01,0.02,0.03\r\n"], 5000),
    "phone.parse_hyperimu_text": (_text(phone.parse_hyperimu_text), [TEXT["hyperimu"].encode()], 2000),
    "phone.parse_phyphox_csv": (_text(phone.parse_phyphox_csv), [TEXT["phyphox"].encode()], 3000),
    "phone.parse_tyrex_text": (
        lambda d: phone.parse_tyrex_text(d.decode("latin-1"), "rotation-vector.txt" if len(d) % 2 else "gyroscope.txt"),
        [TEXT["tyrex"].encode(), TEXT["tyrex-rv"].encode()],
        3000,
    ),
    "phone.parse_sensor_logger_csv": (
        lambda d: phone.parse_sensor_logger_csv(d.decode("latin-1"), "Accelerometer", "fuzz.csv", platform="ios"),
        [TEXT["logger"].encode()],
        3000,
    ),
    "phone.read_sensor_logger (zip)": (lambda d: phone.read_sensor_logger(io.BytesIO(d)), [_zip_seed()], 1500),
}


def test_fuzz_budget_is_at_least_100000_inputs():
    assert sum(count for _, _, count in CASES.values()) >= 100_000


@pytest.mark.parametrize("name", sorted(CASES))
def test_only_decode_errors(name):
    decode, seeds, count = CASES[name]
    for seed in seeds:  # the seeds themselves are valid input
        try:
            decode(seed)
        except DecodeError as error:
            if name not in ("xsens.decode_master_mtdata",):
                pytest.fail(f"{name}: a seed does not decode: {error}")
    assert run(decode, seeds, count, name) == count
