"""Xsens MTx: Xbus framing, messages, MTData, the stream parser on real captures, MT Manager exports."""

import random
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from limbkit import datasets
from limbkit.devices import DecodeError, xsens


def _captures():
    xbus = datasets.pytest_skip_if_missing("xsens-xbus")
    out = []
    for folder in sorted(p for p in xbus.iterdir() if p.is_dir()):
        stream = (folder / "output.bin").read_bytes()
        golden = [bytes.fromhex(line) for line in (folder / "messages.golden").read_text().split()]
        out.append((folder.name, stream, golden))
    assert out, f"no capture folders in {xbus}"
    return out


# ---------------------------------------------------------------- framing and messages

WORKED = {
    "GoToConfig": (xsens.go_to_config, "FA FF 30 00 D1"),
    "GoToMeasurement": (xsens.go_to_measurement, "FA FF 10 00 F1"),
    "ReqDID": (xsens.req_device_id, "FA FF 00 00 01"),
    "ReqConfiguration": (xsens.req_configuration, "FA FF 0C 00 F5"),
    "Reset": (xsens.reset, "FA FF 40 00 C1"),
    "WakeUpAck": (xsens.wake_up_ack, "FA FF 3F 00 C2"),
    "ReqOutputMode": (xsens.req_output_mode, "FA FF D0 00 31"),
    "ReqOutputSettings": (xsens.req_output_settings, "FA FF D2 00 2F"),
    "SetOutputMode": (lambda: xsens.set_output_mode(0x0006), "FA FF D0 02 00 06 29"),
    "SetOutputSettings": (lambda: xsens.set_output_settings(0x00000001), "FA FF D2 04 00 00 00 01 2A"),
    "SetPeriod": (lambda: xsens.set_period(1152), "FA FF 04 02 04 80 77"),
    "SetBaudrate": (lambda: xsens.set_baudrate(115200), "FA FF 18 01 02 E6"),
    "SetOutputConfiguration": (xsens.set_output_configuration_legacy, "FA FF C0 04 00 00 00 00 3D"),
}


@pytest.mark.parametrize("name", sorted(WORKED))
def test_worked_message_bytes(name):
    build, expected = WORKED[name]
    assert build() == bytes.fromhex(expected)
    frame = xsens.decode_frame(bytes.fromhex(expected))
    assert frame.bid == 0xFF


def test_period_for_100_hz_is_1152():
    assert xsens.period_for_rate(100) == 1152
    assert xsens.rate_for_period(1152) == 100
    with pytest.raises(ValueError):
        xsens.period_for_rate(7)  # 115200 / 7 is not whole


@pytest.mark.parametrize("length", [255, 300, 600, 8192])
def test_extended_length(length):
    data = bytes(random.Random(length).randrange(256) for _ in range(length))
    message = xsens.encode_frame(xsens.MID.MTDATA, data)
    assert message[:4] == bytes([0xFA, 0xFF, 0x32, 0xFF])
    assert message[4:6] == length.to_bytes(2, "big")
    assert len(message) == 7 + length
    assert sum(message[1:]) % 256 == 0  # checksum: BID..CS sum to zero, the preamble is excluded
    assert xsens.decode_frame(message).data == data
    if length == 300:
        assert message[:6] == bytes.fromhex("FA FF 32 FF 01 2C")


def test_254_bytes_fit_the_short_length():
    message = xsens.encode_frame(0x32, bytes(254))
    assert message[3] == 254 and len(message) == 259


def test_frame_errors():
    good = xsens.go_to_config()
    with pytest.raises(DecodeError, match="checksum"):
        xsens.decode_frame(good[:-1] + bytes([good[-1] ^ 1]))
    with pytest.raises(DecodeError, match="preamble"):
        xsens.decode_frame(b"\xfb" + good[1:])
    with pytest.raises(DecodeError, match="length field"):
        xsens.decode_frame(good + b"\x00")


@given(st.integers(0, 255), st.integers(0, 255), st.binary(max_size=700))
@settings(max_examples=60)
def test_frame_round_trip(bid, mid, data):
    frame = xsens.decode_frame(xsens.encode_frame(mid, data, bid=bid))
    assert (frame.bid, frame.mid, frame.data) == (bid, mid, data)


def test_reply_decoders():
    reply = xsens.decode_frame(xsens.acknowledge(xsens.MID.REQ_DID, bytes.fromhex("00300123")))
    device_id = xsens.decode_device_id(reply)
    assert device_id == 0x00300123 and xsens.device_type(device_id) == "mt"
    assert xsens.device_type(0x00100001) == "xbus-master"
    fw = xsens.decode_frame(xsens.acknowledge(xsens.MID.REQ_FW_REV, bytes([2, 5, 1])))
    assert xsens.decode_firmware_rev(fw) == (2, 5, 1)
    code = xsens.decode_frame(xsens.acknowledge(xsens.MID.REQ_PRODUCT_CODE, b"MTx-49A53G25\0\0"))
    assert xsens.decode_product_code(code) == "MTx-49A53G25"
    period = xsens.decode_frame(xsens.acknowledge(xsens.MID.SET_PERIOD, b"\x04\x80"))
    assert xsens.decode_u16_reply(period, xsens.MID.SET_PERIOD_ACK) == 1152
    error = xsens.decode_frame(xsens.encode_frame(xsens.MID.ERROR, b"\x04"))
    assert xsens.decode_error(error) == 4
    with pytest.raises(DecodeError, match="Error \\(0x42\\), code 4"):
        xsens.decode_device_id(error)
    assert xsens.is_ack(xsens.decode_frame(xsens.acknowledge(xsens.MID.GO_TO_CONFIG)), xsens.MID.GO_TO_CONFIG)


def test_configuration_message_from_the_offset_table():
    data = bytearray(118)
    struct.pack_into(">I", data, 0, 0x00300123)
    struct.pack_into(">H", data, 4, 1152)
    struct.pack_into(">H", data, 6, 0)
    struct.pack_into(">H", data, 8, 3)
    struct.pack_into(">H", data, 10, 5)
    struct.pack_into(">I", data, 12, 77)
    data[16:24] = b"20261201"
    data[24:32] = b"12000000"
    struct.pack_into(">H", data, 96, 1)
    struct.pack_into(">IHHI", data, 98, 0x00300123, 54, 0x0006, 0x00000001)
    configuration = xsens.decode_configuration(bytes(data))
    assert configuration.master_device_id == 0x00300123 and configuration.sample_period == 1152
    assert (configuration.syncin_mode, configuration.syncin_skip_factor, configuration.syncin_offset) == (3, 5, 77)
    assert configuration.date == b"20261201"
    (device,) = configuration.devices
    assert (device.data_length, device.output_mode, device.output_settings) == (54, 6, 1)
    # The data length the device states equals the layout's payload length.
    assert configuration.layouts()[0].length == device.data_length
    assert xsens.encode_configuration(configuration) == bytes(data)
    with pytest.raises(DecodeError, match="2 devices need 138 bytes"):
        xsens.decode_configuration(bytes(data[:96]) + b"\x00\x02" + bytes(20))


u16 = st.integers(0, 0xFFFF)
u32 = st.integers(0, 0xFFFFFFFF)
devices = st.builds(xsens.DeviceConfiguration, u32, u16, u16, u32)


@given(
    u32,
    u16,
    u16,
    u16,
    u16,
    u32,
    st.binary(min_size=8, max_size=8),
    st.binary(min_size=8, max_size=8),
    st.lists(devices, max_size=5),
)
@settings(max_examples=60)
def test_configuration_round_trip(did, period, skip, sync_mode, sync_skip, sync_offset, date, time, blocks):
    configuration = xsens.Configuration(did, period, skip, sync_mode, sync_skip, sync_offset, date, time, tuple(blocks))
    data = xsens.encode_configuration(configuration)
    assert len(data) == 98 + 20 * len(blocks)
    assert xsens.decode_configuration(data) == configuration


@given(st.lists(st.builds(xsens.MTData2Item, u16, st.binary(max_size=255)), max_size=6))
@settings(max_examples=60)
def test_mtdata2_round_trip(items):
    assert xsens.decode_mtdata2(xsens.encode_mtdata2(items)) == items


# ---------------------------------------------------------------- MTData

MTDATA_VECTOR = bytes.fromhex(
    "FA FF 32 36 3D CC CC CD 3E 4C CC CD 41 1C F5 C3 3C 23 D7 0A BC A3 D7 0A 3C F5 C2 8F"
    " 3F 00 00 00 3D CC CC CD BF 4C CC CD 3F 80 00 00 00 00 00 00 00 00 00 00 00 00 00 00 04 D2 A3"
)


def test_mtdata_worked_vector():
    frame = xsens.decode_frame(MTDATA_VECTOR)
    layout = xsens.mtdata_layout(0x0006, 0x00000001)
    assert layout.length == 54
    sample = xsens.decode_mtdata_frame(frame, layout)
    f32 = lambda values: tuple(float(np.float32(v)) for v in values)  # noqa: E731
    assert sample.acc_mps2 == f32((0.1, 0.2, 9.81))
    assert sample.gyr_rad_s == f32((0.01, -0.02, 0.03))
    assert sample.mag == f32((0.5, 0.1, -0.8))
    assert sample.quaternion == (1.0, 0.0, 0.0, 0.0)
    assert sample.sample_counter == 1234
    assert sample.raw_acc is None and sample.euler_deg is None
    assert xsens.encode_frame(xsens.MID.MTDATA, xsens.encode_mtdata(sample, layout)) == MTDATA_VECTOR


def test_fixed_point_formats():
    assert xsens.decode_real(bytes.fromhex("00100000"), xsens.FIXED_1220) == 1.0
    assert xsens.decode_real(bytes.fromhex("FFF00000"), xsens.FIXED_1220) == -1.0
    assert xsens.decode_real(bytes.fromhex("00000001"), xsens.FIXED_1220) == 2.0**-20
    # 16.32: u32 fraction first, then the int16 integer part.
    assert xsens.decode_real(bytes.fromhex("80000000 0001"), xsens.FIXED_1632) == 1.5
    assert xsens.decode_real(bytes.fromhex("80000000 FFFF"), xsens.FIXED_1632) == -0.5
    assert xsens.decode_real(bytes.fromhex("00000001 0000"), xsens.FIXED_1632) == 2.0**-32
    assert xsens.encode_real(-0.5, xsens.FIXED_1632) == bytes.fromhex("80000000FFFF")
    with pytest.raises(ValueError):
        xsens.encode_real(2048.0, xsens.FIXED_1220)


@pytest.mark.parametrize(
    "mode, settings, length",
    [
        (0x4000, 0x0001, 22),  # raw: 10 u16 + counter
        (0x4000, 0x0000, 20),
        (0x0002, 0x0041, 6 * 4 + 2),  # calibrated without mag
        (0x0002, 0x0071, 2),  # everything omitted: counter only
        (0x0004, 0x0005, 3 * 4 + 2),  # Euler
        (0x0004, 0x0009, 9 * 4 + 2),  # matrix
        (0x0006, 0x0201, 13 * 6 + 2),  # 16.32 fixed point
        (0x0006, 0x0301, 13 * 8 + 2),  # float64
        (0x0807, 0x0101, 4 + 13 * 4 + 1 + 2),  # temp + calibrated + orientation + status, 12.20
    ],
)
def test_layout_lengths(mode, settings, length):
    assert xsens.mtdata_layout(mode, settings).length == length


@pytest.mark.parametrize("mode, settings", [(0x4002, 1), (0x0004, 0x000C), (0x0006, 0x0002), (0x0100, 0)])
def test_invalid_layouts(mode, settings):
    with pytest.raises(DecodeError):
        xsens.mtdata_layout(mode, settings)


def test_mtdata_wrong_length():
    with pytest.raises(DecodeError, match="give 54"):
        xsens.decode_mtdata(bytes(53), xsens.mtdata_layout(6, 1))


def test_sample_counter_wraps():
    assert xsens.unwrap_counter([65534, 65535, 0, 1]) == [65534, 65535, 65536, 65537]
    assert xsens.missed_samples(65535, 0) == 0
    assert xsens.missed_samples(65534, 1) == 2


MODES = [0x4000, 0x5000, 0x0001, 0x0002, 0x0004, 0x0006, 0x0007, 0x0827, 0x003F, 0x0808]


def _real(fmt):
    if fmt == xsens.FLOAT32:
        return st.floats(width=32, allow_nan=False)
    if fmt == xsens.FLOAT64:
        return st.floats(allow_nan=False)
    if fmt == xsens.FIXED_1220:
        return st.integers(-(2**31), 2**31 - 1).map(lambda n: n / 2**20)
    return st.integers(-(2**47), 2**47 - 1).map(lambda n: n / 2**32)


@st.composite
def layouts_and_samples(draw, sample_counter=None):
    mode = draw(st.sampled_from(MODES))
    settings = draw(st.integers(0, 1)) | draw(st.sampled_from([0, 4, 8])) | draw(st.integers(0, 0xF)) << 4
    settings |= draw(st.integers(0, 3)) << 8
    layout = xsens.mtdata_layout(mode, settings, sample_counter=sample_counter)
    values = {}
    real = _real(layout.real_format)
    for name, count, kind in layout.fields:
        if kind == "u16":
            items = tuple(draw(st.integers(0, 0xFFFF)) for _ in range(count))
        elif kind == "u8":
            items = (draw(st.integers(0, 255)),)
        elif kind == "bytes":
            values[name] = draw(st.binary(min_size=count, max_size=count))
            continue
        else:
            items = tuple(draw(real) for _ in range(count))
        values[name] = items[0] if name in ("raw_temperature", "temperature_c", "status", "sample_counter") else items
    return layout, xsens.MTDataSample(**values)


@given(layouts_and_samples())
@settings(max_examples=150)
def test_mtdata_round_trip(layout_and_sample):
    layout, sample = layout_and_sample
    data = xsens.encode_mtdata(sample, layout)
    assert len(data) == layout.length
    assert xsens.decode_mtdata(data, layout) == sample


def test_xbus_master_layout_has_one_counter_first():
    layout = xsens.mtdata_layout(0x0002, 0x0041)  # acc + gyr, float32, counter bit set
    mt1 = [1.0, 2.0, 3.0, 0.5, 0.25, -0.125]
    mt2 = [-1.0, -2.0, 9.75, 0.0, 1.5, -2.5]
    data = struct.pack(">H6f6f", 0xFFFE, *mt1, *mt2)
    message = xsens.decode_master_mtdata(data, [layout, layout])
    assert message.sample_counter == 0xFFFE
    assert message.samples[0].acc_mps2 == (1.0, 2.0, 3.0) and message.samples[0].gyr_rad_s == (0.5, 0.25, -0.125)
    assert message.samples[1].acc_mps2 == (-1.0, -2.0, 9.75) and message.samples[1].sample_counter is None
    assert xsens.encode_master_mtdata(message, [layout, layout]) == data
    with pytest.raises(DecodeError, match="layouts give 50"):
        xsens.decode_master_mtdata(data[:-1], [layout, layout])


@given(st.lists(layouts_and_samples(sample_counter=False), min_size=1, max_size=4), st.integers(0, 0xFFFF))
@settings(max_examples=60)
def test_xbus_master_round_trip(blocks, counter):
    layouts = [layout for layout, _ in blocks]
    message = xsens.MasterMTData(counter, tuple(sample for _, sample in blocks))
    assert xsens.decode_master_mtdata(xsens.encode_master_mtdata(message, layouts), layouts) == message


# ---------------------------------------------------------------- stream parser on the real captures


def test_parser_splits_the_real_captures_into_the_golden_frames():
    for name, stream, golden in _captures():
        frames, parser = xsens.split_frames(stream)
        assert [f.raw for f in frames] == golden, name
        assert (parser.bytes_skipped, parser.bad_checksums, parser.frames) == (0, 0, len(golden))


def test_parser_in_random_chunks():
    for name, stream, golden in _captures():
        rng = random.Random(name)
        parser, frames, position = xsens.XbusStreamParser(), [], 0
        while position < len(stream):
            size = rng.choice([1, 2, 3, 7, 50, 200, 1000])
            frames += parser.feed(stream[position : position + size])
            position += size
        frames += parser.feed(b"")  # the line goes idle after the last frame (a read times out)
        assert [f.raw for f in frames] == golden
        assert parser.pending == 0


def _garbage(rng, size, fake_headers=True):
    """Random bytes, with preambles and fake headers mixed in (``fake_headers``) so resynchronisation is
    actually exercised; drawn again in the rare case the bytes hold a complete valid frame of their own
    (then they are not garbage)."""
    while True:
        out = bytearray(rng.randrange(256) for _ in range(size))
        for _ in range(rng.randrange(0, 3) if fake_headers else 0):
            position = rng.randrange(len(out) + 1)
            out[position:position] = rng.choice([b"\xfa", b"\xfa\xff", b"\xfa\xff\x36", b"\xfa\xff\x32\xff\x01"])
        if not xsens.split_frames(bytes(out))[0]:
            return bytes(out)


def _with_garbage(golden, rng, fake_headers):
    noisy = bytearray(_garbage(rng, 20, fake_headers))
    inserted = len(noisy)
    for frame in golden:
        noisy += frame
        if rng.random() < 0.5:
            junk = _garbage(rng, rng.randrange(1, 40), fake_headers)
            noisy += junk
            inserted += len(junk)
    return bytes(noisy), inserted


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("fake_headers", [False, True])
def test_parser_resynchronises_after_garbage_between_frames(seed, fake_headers):
    for name, _stream, golden in _captures():
        noisy, inserted = _with_garbage(golden, random.Random(f"{seed}-{name}-{fake_headers}"), fake_headers)
        frames, parser = xsens.split_frames(noisy)
        assert [f.raw for f in frames] == golden, f"{name}, seed {seed}"
        assert parser.bytes_skipped == inserted


@pytest.mark.parametrize("seed", range(4))
def test_parser_keeps_every_intact_frame_of_a_corrupted_stream(seed):
    for name, stream, golden in _captures():
        rng = random.Random(f"corrupt-{seed}-{name}")
        corrupted = bytearray(stream)
        hit = set(rng.sample(range(len(stream)), len(stream) // 100))  # 1 % of the bytes
        for position in hit:
            corrupted[position] ^= rng.randrange(1, 256)
        starts = np.cumsum([0] + [len(f) for f in golden])
        spans = list(zip(starts[:-1], starts[1:], strict=True))
        intact = [f for f, (a, b) in zip(golden, spans, strict=True) if not hit.intersection(range(a, b))]
        # An 8-bit checksum cannot see every multi-byte corruption; such a frame is legitimately kept.
        still_valid = {bytes(corrupted[a:b]) for a, b in spans if sum(corrupted[a + 1 : b]) % 256 == 0}
        frames, parser = xsens.split_frames(bytes(corrupted))
        raws = [f.raw for f in frames]
        assert len(intact) < len(golden)
        assert [r for r in raws if r in set(intact)] == intact, f"{name}: an intact frame was lost"
        assert set(raws) <= set(golden) | still_valid, f"{name}: bytes that were never a frame were accepted"
        assert parser.bad_checksums >= 1


def test_mtdata2_items_of_the_real_captures():
    for name, _stream, golden in _captures():
        counters = []
        for raw in golden:
            frame = xsens.decode_frame(raw)
            assert frame.mid == xsens.MID.MTDATA2
            items = xsens.decode_mtdata2(frame.data)
            assert xsens.encode_mtdata2(items) == frame.data
            (counter,) = [item for item in items if item.data_id == xsens.MTDATA2_PACKET_COUNTER]
            counters.append(struct.unpack(">H", counter.data)[0])
        # One packet per message: the device's packet counter goes up by one from frame to frame.
        assert all(xsens.missed_samples(a, b) == 0 for a, b in zip(counters, counters[1:], strict=False)), name


def test_mtdata2_truncated_item():
    with pytest.raises(DecodeError, match="announces 4 bytes"):
        xsens.decode_mtdata2(bytes.fromhex("1020 04 0001"))


# ---------------------------------------------------------------- MT Manager exports (real files)


def _mtmanager(name):
    return xsens.read_mtmanager_txt(datasets.pytest_skip_if_missing("xsens-mtmanager") / name)


def _static(export, threshold_rad_s=0.05):
    return np.linalg.norm(export["gyr"].values, axis=1) < threshold_rad_s


def test_mtmanager_units_and_time():
    export = _mtmanager("data_xsens.txt")
    assert export.meta["fs_hz"] == 50.0
    assert export["acc"].units == "m/s^2" and export["gyr"].units == "rad/s"
    assert export["acc"].rate_hz == pytest.approx(50.0)
    assert len(export["acc"]) == 953
    static = _static(export)
    assert static.sum() >= 5
    # m/s^2, not g: at rest the specific force is one standard gravity.
    assert np.median(np.linalg.norm(export["acc"].values[static], axis=1)) == pytest.approx(9.81, abs=0.2)
    np.testing.assert_allclose(np.linalg.norm(export["ori"].values, axis=1), 1.0, atol=1e-4)


def test_mtmanager_quaternion_takes_gravity_up_and_the_field_north_in_nwu():
    from limbkit.frames import as_rotation

    export = _mtmanager("data_xsens.txt")
    rotation = as_rotation(export["ori"].values)
    static = _static(export)
    acc_global = np.median(rotation[static].apply(export["acc"].values[static]), axis=0)
    np.testing.assert_allclose(acc_global, [0.0, 0.0, 9.81], atol=0.3)  # R_GS, scalar first: gravity on +z
    mag_global = np.median(rotation.apply(export["mag"].values), axis=0)
    # North-West-Up: the horizontal field points along +x (north), none along y (west); it dips downwards.
    assert mag_global[0] > 0.1 and abs(mag_global[1]) < 0.3 * mag_global[0] and mag_global[2] < 0


def test_mtmanager_gyro_matches_the_quaternion_rate():
    from limbkit.frames import as_rotation

    export = _mtmanager("data_xsens.txt")
    rotation = as_rotation(export["ori"].values)
    body_rate = (rotation[:-1].inv() * rotation[1:]).as_rotvec() * export.meta["fs_hz"]
    gyro = 0.5 * (export["gyr"].values[:-1] + export["gyr"].values[1:])
    for axis in range(3):
        slope = np.polyfit(gyro[:, axis], body_rate[:, axis], 1)[0]
        assert slope == pytest.approx(1.0, abs=0.05), f"axis {axis}: rad/s in the sensor frame"


def test_mtmanager_walking_export_without_quaternion():
    export = _mtmanager("walking_xsens_lowerLeg.txt")
    assert export.meta["fs_hz"] == 120.0
    assert "ori" not in export and set(export.meta["columns"]) == {"Latitude", "Longitude", "Altitude"}
    counter = export.meta["counter"]
    np.testing.assert_allclose(export["acc"].time_s, (counter - counter[0]) / 120.0)
    static = _static(export, 0.03)
    assert np.median(np.linalg.norm(export["acc"].values[static], axis=1)) == pytest.approx(9.81, abs=0.3)


def test_mtmanager_bad_rows_name_the_line():
    text = "// Sample rate: 50.0Hz\nCounter\tAcc_X\tAcc_Y\tAcc_Z\t\n1\t0\t0\t9.8\t\n2\t0\tx\t9.8\t\n"
    with pytest.raises(DecodeError, match="export.txt:4, column 'Acc_Y': 'x' is not a decimal number"):
        xsens.parse_mtmanager_text(text, "export.txt")
    with pytest.raises(DecodeError, match="Sample rate"):
        xsens.parse_mtmanager_text("Counter\tAcc_X\tAcc_Y\tAcc_Z\n1\t0\t0\t9.8\n", "export.txt")
