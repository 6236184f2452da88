"""PS Move live reader against its HID twin: calibration dialogue, sample round trips, counters, LEDs, replay."""

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from limbkit.devices import psmove
from limbkit.devices import psmove_reader as reader_module
from limbkit.devices.errors import DeviceDisconnected, DeviceProtocolError
from limbkit.devices.psmove_reader import PSMoveReader, model_of_transport
from limbkit.devices.transport import CaptureWriter, ReplayTransport, TappedTransport, Transport
from limbkit.devices.twins.psmove import PSMoveTwin
from limbkit.devices.twins.source import sample_at, twin_recording

REPO = Path(__file__).resolve().parents[2]
G = 9.80665
BLOCKS = {"ZCM1": 3, "ZCM2": 2}


@pytest.fixture(scope="module")
def recording():
    return twin_recording("psmove")


def _poll_reports(reader, reports):
    """Poll until ``reports`` input reports have been decoded (the non-realtime twin answers at once)."""
    samples = []
    while reader.stats.frames + reader.stats.corrupt < reports:
        reader.max_reports_per_poll = min(
            reader.max_reports_per_poll, reports - reader.stats.frames - reader.stats.corrupt
        )
        samples += reader.poll(0.05)
    return samples


class Hidden(Transport):
    """A transport that hides the twin's model and product id (like a replay or an unknown HID node)."""

    def __init__(self, inner):
        self._inner = inner
        self.description = "hidden " + inner.description
        self.packet = True

    def read(self, timeout_s):
        return self._inner.read(timeout_s)

    def write(self, data):
        self._inner.write(data)

    def get_feature_report(self, report_id, length):
        return self._inner.get_feature_report(report_id, length)


class Corrupting(Hidden):
    """Puts malformed reports between the twin's reports: a truncated one and one with a wrong report id."""

    def __init__(self, inner, bad):
        super().__init__(inner)
        self.bad = list(bad)  # (after this many good reports, bad bytes)
        self.good = 0
        self.model = inner.model

    def read(self, timeout_s):
        if self.bad and self.bad[0][0] == self.good:
            return self.bad.pop(0)[1]
        self.good += 1
        return self._inner.read(timeout_s)


# ------------------------------------------------------------------------------------------------ configure


@pytest.mark.parametrize("model", ["ZCM1", "ZCM2"])
def test_configure_reads_every_calibration_block(model, recording):
    twin = PSMoveTwin(recording, model=model, realtime=False)
    reader = PSMoveReader(twin)
    reader.configure()
    calibration_reads = [r for r in twin.feature_requests if r[0] == 0x10]
    assert calibration_reads == [(0x10, 49)] * BLOCKS[model]  # 49-byte reads, one per block (PROTOCOLS 1.4)
    blob = bytes.fromhex(reader.info["calibration_blob"])
    assert len(blob) == {"ZCM1": 143, "ZCM2": 96}[model]
    assert blob == twin.calibration_blob
    assert reader.model == model
    assert reader.model_name == f"PlayStation Move motion controller CECH-{model}"
    assert reader.manufacturer == "Sony" and reader.counter_modulus == 16
    assert reader.info["product_id"] == {"ZCM1": "0x03d5", "ZCM2": "0x0c5e"}[model]
    assert reader.info["bt_address"] == "00:06:f7:00:00:01"
    assert twin.leds == psmove.PSMoveLeds(255, 0, 0)  # configure set the sphere colour
    assert json.loads(json.dumps(reader.info)) == reader.info  # JSON-able, for the recording's sidecar


@pytest.mark.parametrize("model", ["ZCM1", "ZCM2"])
def test_decoded_calibration_maps_the_units_plus_minus_1g_to_plus_minus_1g(model, recording):
    reader = PSMoveReader(PSMoveTwin(recording, model=model, realtime=False))
    reader.configure()
    params = recording.meta["limbkit"]["true_parameters"]
    k = params["acc"]["counts_per_mps2"]
    gain = 1 + np.array(params["unit"]["acc"]["scale_error"])
    offset = np.array(params["unit"]["acc"]["offset"])
    # What the simulated unit reads with +-1 g along each axis (the sim model y = gain x + offset, in counts).
    plus = np.round(k * (gain * G + offset))
    minus = np.round(k * (-gain * G + offset))
    half_count_g = 1 / (k * G)  # rounding to counts moves the result by at most about half a count each end
    np.testing.assert_allclose(reader.conversion.accel_g(plus), 1.0, atol=half_count_g)
    np.testing.assert_allclose(reader.conversion.accel_g(minus), -1.0, atol=half_count_g)
    # Gravity at rest: the first second of the six-position session is at rest, so |a| = 1 g.
    samples = _poll_reports(reader, 60 // reader.samples_per_report)
    rest = np.mean([reader.to_physical(s)["acc"] for s in samples[:60]], axis=0)
    assert np.linalg.norm(rest) == pytest.approx(1.0, abs=0.01)
    # Gyro: the factory reference rate maps back to itself (+80 rpm ZCM1, +90 rpm ZCM2).
    rpm = 80 if model == "ZCM1" else 90
    k_g = params["gyr"]["counts_per_rad_s"]
    g_gain = 1 + np.array(params["unit"]["gyr"]["scale_error"])
    g_off = np.array(params["unit"]["gyr"]["offset"])
    rate = rpm * 2 * math.pi / 60
    counts = np.round(k_g * (g_gain * rate + g_off))
    expected = rate + (g_off if model == "ZCM1" else 0)  # psmoveapi subtracts no bias for the ZCM1 (1.4)
    np.testing.assert_allclose(reader.conversion.gyro_rad_s(counts), expected, atol=2e-3)


# ------------------------------------------------------------------------------------------------ samples


def test_channels_match_the_simulated_dataset():
    path = next((REPO / "data/raw/sub-bench/motion").glob("*tracksys-psmove1*_channels.tsv"))
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle, delimiter="\t"))
    by_kind = {}
    for row in rows[1:]:
        by_kind.setdefault(row["name"].split("_")[1], []).append(row)
    for model, kinds in (("ZCM1", ["acc", "gyr", "mag", "counter"]), ("ZCM2", ["acc", "gyr", "counter"])):
        reader = PSMoveReader(PSMoveTwin(model=model, realtime=False))
        reader.configure()
        specs = reader.channels()
        assert [s.kind for s in specs] == kinds
        for spec in specs:
            if spec.kind == "counter":
                assert (spec.width, spec.units, spec.raw_units, spec.integer) == (1, "n/a", "count", True)
                assert "16" in spec.description
                continue
            dataset = by_kind[spec.kind]
            assert spec.width == len(dataset) == 3
            assert {(r["units"], r["raw_units"], r["reference_frame"], r["description"]) for r in dataset} == {
                (spec.units, spec.raw_units, spec.reference_frame, spec.description)
            }


def test_zcm1_samples_equal_the_sim_recording_both_half_frames(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=False)
    reader = PSMoveReader(twin)
    reader.configure()
    reports = 40  # past two counter wraps
    samples = _poll_reports(reader, reports)
    assert len(samples) == 2 * reports and reader.stats.samples == 2 * reports
    widths = {s.kind: s.width for s in reader.channels()}
    for i, sample in enumerate(samples):
        truth = sample_at(recording, i)
        assert {k: len(v) for k, v in sample.values.items()} == widths
        assert sample.values["acc"] == truth["acc"]
        assert sample.values["gyr"] == truth["gyr"]
        # one magnetometer reading per report: the newer half-frame's (documented in the twin)
        assert sample.values["mag"] == sample_at(recording, i | 1)["mag"]
        assert sample.counter == sample.values["counter"][0] == (i // 2) % 16
        assert sample.missed == 0
    for older, newer in zip(samples[::2], samples[1::2], strict=False):
        assert newer.host_time_s - older.host_time_s == pytest.approx(1 / reader.rate_hz)
    assert reader.stats.frames == reports and reader.stats.missed == reader.stats.corrupt == 0
    assert [s.values["acc"] for s in samples[::2]] == [r.accel_frames[0] for r in twin.sent]


def test_zcm2_samples_equal_the_sim_recording(recording):
    twin = PSMoveTwin(recording, model="ZCM2", realtime=False)
    reader = PSMoveReader(twin)
    reader.configure()
    samples = _poll_reports(reader, 40)
    assert len(samples) == 40
    for i, sample in enumerate(samples):
        truth = sample_at(recording, i)
        assert set(sample.values) == {"acc", "gyr", "counter"}
        assert (sample.values["acc"], sample.values["gyr"]) == (truth["acc"], truth["gyr"])
        assert sample.counter == i % 16


def test_dropped_reports_are_counted_exactly(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=False, drop_every=7)
    reader = PSMoveReader(twin)
    reader.configure()
    samples = _poll_reports(reader, 100)
    assert twin.dropped == 100 // 6  # one in seven produced reports never arrives
    assert reader.stats.missed == twin.dropped
    assert sum(s.missed for s in samples) == twin.dropped
    # every sample still equals the sim sample it was made from
    indices = [i for pair in twin.sent_sample_indices for i in pair]
    assert [s.values["gyr"] for s in samples] == [sample_at(recording, i)["gyr"] for i in indices]
    # the gap shows on the older half-frame of the report after each lost one
    numbers = [first // 2 for first, _ in twin.sent_sample_indices]  # report numbers the twin delivered
    expected = [0] + [b - a - 1 for a, b in zip(numbers, numbers[1:], strict=False)]
    assert [s.missed for s in samples[::2]] == expected and not any(s.missed for s in samples[1::2])
    assert [s.counter for s in samples[::2]] == [n % 16 for n in numbers]


def test_corrupt_reports_are_counted_not_raised(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=False)
    good = psmove.encode_input(PSMoveTwin(recording, realtime=False)._build_report(0)[0])
    bad = [
        (3, good[:44]),  # a ZCM2-length report from a ZCM1
        (5, b"\x02" + good[1:]),  # wrong report id
        (5, bytes(3)),
    ]  # a scrap
    reader = PSMoveReader(Corrupting(twin, bad))
    reader.configure()
    samples = _poll_reports(reader, 13)
    assert reader.stats.corrupt == 3
    assert reader.stats.frames == 10 and len(samples) == 20
    assert [s.values["acc"] for s in samples] == [sample_at(recording, i)["acc"] for i in range(20)]
    assert reader.stats.missed == 0


def test_led_report_is_resent_within_4_s_of_device_time(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=False)
    reader = PSMoveReader(twin, leds=(0, 40, 255), clock=lambda: twin.device_time_s, max_reports_per_poll=3)
    reader.configure()
    _poll_reports(reader, 30 * 20)  # 20 s of device time at 30 reports/s
    times = [t for t, _ in twin.led_history]
    assert times[0] == 0.0 and times[-1] >= 20 - 4
    assert max(np.diff(times)) <= 4.0  # PROTOCOLS 1.5: psmoveapi refreshes at least every 4000 ms
    assert all(leds == psmove.PSMoveLeds(0, 40, 255) for _, leds in twin.led_history)
    assert all(w == bytes([6, 0, 0, 40, 255, 0, 0, 0, 0]) for w in twin.written)
    reader.stop()
    assert twin.leds == psmove.PSMoveLeds(0, 0, 0)


def test_measured_rate_goes_into_info(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=False, drop_every=4)
    reader = PSMoveReader(twin, clock=lambda: twin.device_time_s)
    reader.configure()
    assert reader.rate_hz == 60.0 and reader.info["nominal_report_rate_hz"] == 30.0
    _poll_reports(reader, 150)
    assert reader.info["measured_report_rate_hz"] == pytest.approx(30.0, rel=0.02)  # lost reports counted
    assert reader.info["measured_sample_rate_hz"] == pytest.approx(60.0, rel=0.02)


def test_realtime_twin_for_about_a_second(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=True, disconnect_after_s=1.0)
    reader = PSMoveReader(twin)
    reader.configure()
    samples = []
    with pytest.raises(DeviceDisconnected):
        while True:
            samples += reader.poll(0.1)
    # every report that fell due in its second of streaming arrives, however late the host reads (the twin
    # does not wait for the host, nor does it drop what is due)
    assert len(twin.sent) == 30 and len(samples) == 2 * 30
    assert [s.values["acc"] for s in samples] == [sample_at(recording, i)["acc"] for i in range(len(samples))]
    # reports are stamped in the order they were read; the older half-frame is dated one period before the
    # newer (so after a late read it can precede the previous report's newer one: the recorder orders them)
    newer = [s.host_time_s for s in samples[1::2]]
    assert newer == sorted(newer)
    assert all(
        o.host_time_s == pytest.approx(n.host_time_s - 1 / reader.rate_hz)
        for o, n in zip(samples[::2], samples[1::2], strict=False)
    )


def test_disconnect_returns_what_was_read_then_raises(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=False, disconnect_after_s=1.0)
    reader = PSMoveReader(twin, max_reports_per_poll=7)
    reader.configure()
    samples = []
    with pytest.raises(DeviceDisconnected):
        while True:
            samples += reader.poll(0.1)
    assert len(samples) == 2 * 30  # one second of device time at 30 reports/s, nothing lost


# ------------------------------------------------------------------------------------------------ Bluetooth


def test_bluetooth_without_calibration_says_to_read_it_over_usb(recording):
    reader = PSMoveReader(PSMoveTwin(recording, model="ZCM1", realtime=False, bus="bluetooth"))
    with pytest.raises(DeviceProtocolError) as error:
        reader.configure()
    message = str(error.value)
    assert "read the calibration" in message and "over USB" in message
    assert "usb_transport" in message and "calibration=" in message and "require_calibration=False" in message


def test_bluetooth_without_calibration_continues_only_when_asked(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=False, bus="bluetooth")
    reader = PSMoveReader(twin, require_calibration=False)
    reader.configure()
    assert reader.info["calibration_blob"] is None and "over USB" in reader.info["calibration_error"]
    assert reader.conversion == psmove.PSMoveConversion.identity()
    samples = _poll_reports(reader, 5)
    assert samples[3].values["acc"] == sample_at(recording, 3)["acc"]


@pytest.mark.parametrize("model", ["ZCM1", "ZCM2"])
def test_calibration_read_over_a_usb_transport(model, recording):
    bluetooth = PSMoveTwin(recording, model=model, realtime=False, bus="bluetooth")
    usb = PSMoveTwin(recording, model=model, realtime=False, bus="usb")
    assert usb.read(0.01) == b""  # sensors do not stream over USB
    reader = PSMoveReader(bluetooth, usb_transport=usb)
    reader.configure()
    assert [r for r in usb.feature_requests if r[0] == 0x10] == [(0x10, 49)] * BLOCKS[model]
    assert not [r for r in bluetooth.feature_requests if r[0] == 0x10]
    assert reader.info["calibration_blob"] == usb.calibration_blob.hex()
    assert "USB" in reader.info["calibration_source"]
    assert _poll_reports(reader, 2)[0].values["gyr"] == sample_at(recording, 0)["gyr"]


def test_saved_blob_and_psmoveapi_cache_file(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=False, bus="bluetooth")
    cache = twin.calibration_blob + (1).to_bytes(4, "little")  # psmoveapi: blob then int flags (1 = HaveUSB)
    for saved in (twin.calibration_blob, cache):
        reader = PSMoveReader(PSMoveTwin(recording, model="ZCM1", realtime=False, bus="bluetooth"), calibration=saved)
        reader.configure()
        assert reader.info["calibration_blob"] == twin.calibration_blob.hex()
    with pytest.raises(DeviceProtocolError, match="saved calibration"):
        PSMoveReader(twin, calibration=b"\x10\x00" + bytes(50)).configure()


def test_model_told_from_blocks_or_first_report_when_the_transport_does_not_say(recording):
    for model in ("ZCM1", "ZCM2"):
        hidden = Hidden(PSMoveTwin(recording, model=model, realtime=False))
        assert model_of_transport(hidden) is None
        reader = PSMoveReader(hidden)
        reader.configure()
        assert reader.model == model  # from the calibration block ids (0x01/0x82 or 0x81)
        no_calibration = PSMoveReader(
            Hidden(PSMoveTwin(recording, model=model, realtime=False, bus="bluetooth")), require_calibration=False
        )
        no_calibration.configure()
        assert no_calibration.model == model  # from the first report's length (49 or 44)
        first = _poll_reports(no_calibration, 1)
        assert first[0].values["acc"] == sample_at(recording, 0)["acc"]  # the report read to tell the model


# ------------------------------------------------------------------------------------------------ replay


@pytest.mark.parametrize("model", ["ZCM1", "ZCM2"])
def test_replayed_capture_gives_identical_samples(model, recording, tmp_path):
    path = tmp_path / "psmove.lkcap"
    writer = CaptureWriter(path, device="psmove", packet=True, description="twin")
    twin = PSMoveTwin(recording, model=model, realtime=False, drop_every=9)
    tapped = TappedTransport(twin, writer)
    assert model_of_transport(tapped) == model
    live = PSMoveReader(tapped)
    live.configure()
    recorded = _poll_reports(live, 50)
    writer.close()

    replay = ReplayTransport(path, speed=None)
    again = PSMoveReader(replay)
    again.configure()  # the feature reports come from the capture
    replayed = []
    with pytest.raises(DeviceDisconnected):
        while True:
            replayed += again.poll(0.05)
    assert again.model == model and again.info["calibration_blob"] == live.info["calibration_blob"]
    assert [(s.values, s.counter, s.missed) for s in replayed] == [(s.values, s.counter, s.missed) for s in recorded]
    assert again.stats.missed == live.stats.missed == twin.dropped > 0
    assert replay.written[0] == psmove.encode_led_report(psmove.PSMoveLeds(255, 0, 0))


def test_poll_before_configure_and_bad_arguments():
    with pytest.raises(DeviceProtocolError, match="configure"):
        PSMoveReader(PSMoveTwin(realtime=False)).poll(0.01)
    with pytest.raises(ValueError, match="led_refresh_s"):
        PSMoveReader(PSMoveTwin(realtime=False), led_refresh_s=5.0)
    with pytest.raises(ValueError):
        PSMoveReader(PSMoveTwin(realtime=False), leds=(300, 0, 0))
    assert reader_module.LED_REFRESH_S < psmove.LED_REFRESH_S


def test_calibration_read_gives_up_after_a_bounded_number_of_reads(recording):
    twin = PSMoveTwin(recording, model="ZCM1", realtime=False)

    class StuckOnBlock0(Hidden):
        model = "ZCM1"
        reads = 0

        def get_feature_report(self, report_id, length):
            self.reads += 1
            return psmove.calibration_feature_reports(twin.calibration_blob, "ZCM1")[0]

    stuck = StuckOnBlock0(twin)
    with pytest.raises(DeviceProtocolError, match="only block"):
        PSMoveReader(stuck).configure()
    assert 3 <= stuck.reads <= reader_module.MAX_CALIBRATION_READS + 1  # + the best-effort 0x04 read
