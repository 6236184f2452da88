"""MTx live readers against the pseudo-terminal twins: dialogue, round trip, corruption, errors, baud rate, replay.

The twins (limbkit.devices.twins.xsens.MTxTwin, and XbusMasterTwin for XbusMasterReader) are real ptys, so these
tests run pyserial end to end. They use ``realtime=False`` (the twin sends as fast as the reader reads) except one
real-time check each, whose twin runs on a clock the test moves (:class:`DeviceClock`): what they assert is in
device time and counters, so a slow or busy host changes how long they take, not their outcome. Host-time limits
below only stop a test that would otherwise hang.
"""

from __future__ import annotations

import dataclasses
import json
import os
import struct
import time
import tty
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from limbkit.devices import xsens
from limbkit.devices.errors import DeviceDisconnected, DeviceProtocolError
from limbkit.devices.transport import (
    CaptureWriter,
    RecordKind,
    ReplayTransport,
    SerialTransport,
    TappedTransport,
    read_capture,
)
from limbkit.devices.twins.source import sample_at, twin_recording
from limbkit.devices.twins.xsens import MTxTwin, XbusMasterTwin
from limbkit.devices.xsens_reader import BAUDRATE_CANDIDATES, MTxReader, XbusMasterReader, find_baudrate

ROOT = Path(__file__).resolve().parents[2]


class DeviceClock:
    """A twin's clock that moves only when the test moves it: device time, whatever the host's speed."""

    def __init__(self, t: float = 1000.0) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t


def _read(reader: MTxReader, n: int, *, limit_s: float = 60.0) -> list:
    """Poll until ``n`` samples arrived (a generous bound only guards against a hang)."""
    samples: list = []
    end = time.monotonic() + limit_s
    while len(samples) < n and time.monotonic() < end:
        samples += reader.poll(0.2)
    assert len(samples) >= n, f"only {len(samples)} of {n} samples arrived"
    return samples


def _wait_for(condition, limit_s: float = 60.0) -> None:
    """Wait until ``condition()`` holds (the limit only guards against a hang)."""
    end = time.monotonic() + limit_s
    while not condition():
        assert time.monotonic() < end, "the twin did not get there"
        time.sleep(0.01)


def _wire_values(message: xsens.MTDataSample) -> dict:
    """The values a reader must return for an MTData message of the default mode (0x0006 / 0x00000001)."""
    return {
        "acc": message.acc_mps2,
        "gyr": message.gyr_rad_s,
        "mag": message.mag,
        "ori": message.quaternion,
        "counter": (message.sample_counter,),
    }


@pytest.fixture
def twin():
    with MTxTwin(realtime=False) as device:
        yield device


def _reader(port: str, **options) -> MTxReader:
    return MTxReader(SerialTransport(port), **options)


# ----------------------------------------------------------------------------------------------------------
# round trip and dialogue
# ----------------------------------------------------------------------------------------------------------


def test_round_trip_equals_what_the_twin_sent(twin):
    reader = _reader(twin.port)
    try:
        reader.configure()
        samples = _read(reader, 2000)
    finally:
        reader.close()
    assert reader.rate_hz == 100.0
    info = reader.info
    assert info["device_id"] == "00300123" and info["device_type"] == "mt"
    assert info["product_code"] == "MTx-28A53G25" and info["firmware"] == "2.6.1"
    assert info["period"] == 1152 and info["output_mode"] == "0x0006" and info["output_settings"] == "0x00000001"
    assert info["baudrate"] == 115200 and info["data_length"] == 54  # 13 float32 + u16 counter (PROTOCOLS 3.4)
    assert json.loads(json.dumps(info)) == info
    assert bytes.fromhex(info["configuration"])[98:106] == bytes.fromhex("00300123 0036 0006")  # DID, len, mode
    assert twin.error is None
    # every sample equals the message on the wire, in order, from counter 0
    assert [s.counter for s in samples] == list(range(len(samples)))
    for sample, (counter, message) in zip(samples, twin.sent, strict=False):
        assert sample.counter == counter
        assert sample.values == _wire_values(message)
        assert sample.missed == 0
    # and the wire carries the simulated recording's values as float32
    recording = twin_recording("mtx")
    for i in (0, 1, 999, len(samples) - 1):
        expected = sample_at(recording, i)
        for kind in ("acc", "gyr", "mag", "ori"):
            assert samples[i].values[kind] == tuple(float(np.float32(v)) for v in expected[kind])
    assert reader.stats.samples == len(samples) and reader.stats.missed == 0
    assert reader.stats.corrupt == 0 and reader.stats.skipped_bytes == 0
    assert not twin.measuring  # stop() sent GoToConfig


def test_dialogue_order_and_wakeup_answered(twin):
    reader = _reader(twin.port, baudrate=115200)  # a given rate: no probing, nothing discarded
    try:
        twin.wake_up()  # the unit powers up while the port is open
        reader.configure()
    finally:
        reader.close()
    M = xsens.MID
    requests = twin.requests
    # the twin announced itself with WakeUp; the reader answered WakeUpAck
    assert M.WAKE_UP_ACK in requests
    dialogue = [mid for mid in requests if mid not in (M.GO_TO_CONFIG, M.WAKE_UP_ACK)]
    assert dialogue[:9] == [
        M.REQ_DID,
        M.REQ_PRODUCT_CODE,
        M.REQ_FW_REV,
        M.SET_OUTPUT_MODE,
        M.SET_OUTPUT_SETTINGS,
        M.SET_PERIOD,
        M.SET_OUTPUT_SKIP_FACTOR,
        M.REQ_CONFIGURATION,
        M.GO_TO_MEASUREMENT,
    ]
    assert requests[0] == M.GO_TO_CONFIG


def test_channels_match_the_simulated_mtx_dataset(twin):
    reader = _reader(twin.port)
    try:
        channels = reader.channels()
    finally:
        reader.transport.close()
    table = pd.read_csv(
        sorted((ROOT / "data/raw/sub-bench/motion").glob("*tracksys-mtx1*_channels.tsv"))[0],
        sep="\t",
        keep_default_na=False,
    )
    for spec in channels[:-1]:
        rows = table[table["name"].str.contains(f"_{spec.kind}_")]
        assert len(rows) == spec.width
        assert set(rows["units"]) == {spec.units}
        assert set(rows["raw_units"]) == {spec.raw_units}
        assert set(rows["reference_frame"]) == {spec.reference_frame}
        assert set(rows["description"]) == {spec.description}
    assert [c.kind for c in channels] == ["acc", "gyr", "mag", "ori", "counter"]
    counter = channels[-1]
    assert (counter.width, counter.integer, counter.units, counter.raw_units) == (1, True, "n/a", "count")
    assert "65536" in counter.description


def test_configure_stops_a_streaming_device():
    # an MTx whose WakeUp nobody answered streams already: GoToConfig must be repeated over the MTData
    with MTxTwin(realtime=False, measuring_at_start=True) as device:
        reader = _reader(device.port)
        try:
            reader.configure()
            samples = _read(reader, 200)
        finally:
            reader.close()
        by_counter = dict(device.sent)
        first = samples[0].counter
        assert first > 0  # frames of the first measurement were discarded during the dialogue
        assert [s.counter for s in samples] == list(range(first, first + len(samples)))
        assert all(s.values == _wire_values(by_counter[s.counter]) for s in samples)
        assert reader.stats.ignored == 0 and reader.stats.corrupt == 0


@pytest.mark.parametrize(
    "mode, settings, kinds",
    [
        (0x0002, 0x00000041, ["acc", "gyr", "counter"]),  # calibrated, magnetometer omitted
        (0x0007, 0x00000101, ["acc", "gyr", "mag", "ori", "temp", "counter"]),  # + temperature, fixed 12.20
        (0x0004, 0x00000200, ["ori"]),  # orientation only, 16.32, no counter
        (0x0006, 0x00000301, ["acc", "gyr", "mag", "ori", "counter"]),  # float64
        (0x4000, 0x00000001, ["acc", "gyr", "mag", "temp", "counter"]),  # raw ADC counts
    ],
)
def test_other_output_modes_round_trip(mode, settings, kinds):
    with MTxTwin(realtime=False) as device:
        reader = _reader(device.port, output_mode=mode, output_settings=settings)
        try:
            reader.configure()
            samples = _read(reader, 50)
        finally:
            reader.close()
        layout = xsens.mtdata_layout(mode, settings)
        assert reader.info["data_length"] == layout.length
        assert [c.kind for c in reader.channels()] == kinds
        names = {
            "acc": ("acc_mps2", "raw_acc"),
            "gyr": ("gyr_rad_s", "raw_gyr"),
            "mag": ("mag", "raw_mag"),
            "ori": ("quaternion",),
            "temp": ("temperature_c", "raw_temperature"),
            "counter": ("sample_counter",),
        }
        for sample, (counter, message) in zip(samples, device.sent, strict=False):
            assert set(sample.values) == set(kinds)
            assert sample.counter == (counter if layout.sample_counter else None)
            for kind, value in sample.values.items():
                wire = next(getattr(message, n) for n in names[kind] if getattr(message, n) is not None)
                assert value == (wire if isinstance(wire, tuple) else (wire,))
                assert len(value) == next(c.width for c in reader.channels() if c.kind == kind)
        if mode == 0x4000:
            assert all(c.integer and c.raw_units == "count" for c in reader.channels())
            assert all(isinstance(v, int) and 0 <= v <= 65535 for s in samples for t in s.values.values() for v in t)


def test_unsupported_output_options_are_refused(twin):
    transport = SerialTransport(twin.port)
    try:
        with pytest.raises(ValueError, match="quaternion"):
            MTxReader(transport, output_settings=0x00000005)  # Euler angles
        with pytest.raises(ValueError, match="NED"):
            MTxReader(transport, output_settings=0x80000001)
        with pytest.raises(ValueError, match="auxiliary"):
            MTxReader(transport, output_mode=0x000E)
        with pytest.raises(ValueError, match="115200"):
            MTxReader(transport, rate_hz=7.0)
    finally:
        transport.close()


# ----------------------------------------------------------------------------------------------------------
# corruption, wrap, disconnect
# ----------------------------------------------------------------------------------------------------------


def test_one_percent_corruption_keeps_every_intact_frame():
    with MTxTwin(realtime=False, corrupt_fraction=0.01, corruption_seed=3) as device:
        reader = _reader(device.port)
        received: dict[int, dict] = {}
        samples = []
        try:
            reader.configure()
            target = 3000
            end = time.monotonic() + 120.0  # only against a hang
            while time.monotonic() < end and not any(s.counter >= target for s in samples[-20:]):
                samples += reader.poll(0.2)
        finally:
            reader.close()
        sent = {c: m for c, m in device.sent}
        last = max(s.counter for s in samples)
        assert last >= target
        for s in samples:
            received.setdefault(s.counter, s.values)
        corrupted = device.corrupted
        assert len(corrupted & set(range(last))) > 50  # about 1 in 2 frames of 59 bytes at 1 % per byte
        intact = [c for c in range(last) if c not in corrupted]
        assert all(c in received and received[c] == _wire_values(sent[c]) for c in intact)
        lost = [c for c in range(last) if c not in received]
        assert lost and set(lost) <= corrupted
        stats = reader.stats
        assert stats.corrupt + stats.skipped_bytes > 0
        # every sample received is a real one (nothing made up by the parser), and the counter gaps are the losses
        assert all(received[c] == _wire_values(sent[c]) for c in received if c not in corrupted)
        # (missed counts the gaps after the first sample received; frames lost before it are not gaps)
        first = samples[0].counter
        assert sum(s.missed for s in samples) == stats.missed == len([c for c in lost if c > first])


def test_counter_wraps_without_missed_samples():
    start = 65535 - 150
    with MTxTwin(realtime=False, counter_start=start) as device:
        reader = _reader(device.port)
        try:
            reader.configure()
            samples = _read(reader, 400)
        finally:
            reader.close()
    counters = [s.counter for s in samples]
    assert counters == [(start + i) % 65536 for i in range(len(samples))]
    assert 65535 in counters and 0 in counters
    assert all(s.missed == 0 for s in samples) and reader.stats.missed == 0


def test_disconnect_raises_device_disconnected():
    # pyserial reports a pty whose master closed as SerialException; SerialTransport turns it into
    # DeviceDisconnected, which poll() lets through
    clock = DeviceClock()
    with MTxTwin(realtime=False, disconnect_after_s=0.3, clock=clock) as device:
        reader = _reader(device.port)
        samples = []
        try:
            reader.configure()
            samples += _read(reader, 100)  # no device time has passed: the unit is still there
            assert not device.disconnected
            clock.t += 1.0  # 0.3 s of streaming are over: the unit goes away
            with pytest.raises(DeviceDisconnected, match="read failed"):
                end = time.monotonic() + 60.0  # only against a hang
                while time.monotonic() < end:
                    samples += reader.poll(0.2)
        finally:
            reader.transport.close()
        assert device.disconnected and len(samples) >= 100
        assert [s.counter for s in samples] == list(range(len(samples)))
        assert all(s.values == _wire_values(m) for s, (_, m) in zip(samples, device.sent, strict=False))


def test_realtime_twin_is_paced_by_its_clock():
    clock = DeviceClock()
    with MTxTwin(realtime=True, clock=clock) as device:
        reader = _reader(device.port)
        try:
            reader.configure()
            start = clock.t  # measurement began at this device time, which has not moved since
            assert device.measuring and device.sent == []
            samples = []
            # 30 steps of 50 ms of device time, read after each: exactly one message per 10 ms, never ahead
            # (the 5 ms offset keeps the clock off the due times)
            for step in range(1, 31):
                clock.t = start + 0.005 + 0.05 * step
                samples += _read_until_counter(reader, 5 * step - 1, limit_s=60.0)
                assert len(samples) == len(device.sent) == 5 * step
            assert device.dropped == 0
            # a host that does not read for a second of device time: the unit does not wait; what exceeds its
            # buffer is never sent, but its counter runs on, so the reader counts the loss
            clock.t += 1.0
            _wait_for(lambda: device.counter == 5 * 30 + 100)
            samples += _read_until_counter(reader, device.sent[-1][0], limit_s=60.0)
            clock.t += 0.05  # the first message after the gap is confirmed by the next one
            samples += _read_until_counter(reader, 5 * 30 + 100 + 5 - 1, limit_s=60.0)
        finally:
            reader.close()
        assert device.dropped > 0
        assert len(device.sent) + device.dropped == 5 * 30 + 100 + 5  # every 10 ms of device time used a counter
        assert [s.counter for s in samples] == [c for c, _ in device.sent]  # every message sent arrived, in order
        assert all(s.values == _wire_values(m) for s, (_, m) in zip(samples, device.sent, strict=True))
        assert sum(s.missed for s in samples) == reader.stats.missed == device.dropped


# ----------------------------------------------------------------------------------------------------------
# error paths
# ----------------------------------------------------------------------------------------------------------


def test_nothing_behind_the_port_fails_in_go_to_config():
    master, slave = os.openpty()
    tty.setraw(slave)
    try:
        reader = _reader(os.ttyname(slave), baudrate=115200, step_timeout_s=0.2, retries=2)
        try:
            with pytest.raises(DeviceProtocolError, match=r"GoToConfig.*nothing came back"):
                reader.configure()
        finally:
            reader.transport.close()
        # what the reader sent is GoToConfig, repeated (PROTOCOLS 3.5: FA FF 30 00 D1)
        os.set_blocking(master, False)
        sent = os.read(master, 4096)
        assert sent and sent == b"\xfa\xff\x30\x00\xd1" * (len(sent) // 5)
    finally:
        os.close(master)
        os.close(slave)


def test_silent_device_and_baud_detection_fail_naming_go_to_config():
    with MTxTwin(realtime=False, silent=True) as device:
        reader = _reader(device.port, step_timeout_s=0.2, retries=1)
        try:
            with pytest.raises(DeviceProtocolError, match=r"GoToConfig \(baud-rate detection\).*115200"):
                reader.configure()
        finally:
            reader.transport.close()


def test_data_length_mismatch_is_a_clear_error():
    with MTxTwin(realtime=False, config_data_length=60) as device:
        reader = _reader(device.port)
        try:
            with pytest.raises(DeviceProtocolError, match=r"ReqConfiguration.*60 MTData bytes.*give 54"):
                reader.configure()
        finally:
            reader.transport.close()


def test_error_message_is_decoded_and_names_the_step():
    with MTxTwin(realtime=False) as device:
        device._valid_mode = lambda mode: False  # this unit refuses every output mode with Error 0x21
        reader = _reader(device.port)
        try:
            with pytest.raises(
                DeviceProtocolError,
                match=r"SetOutputMode.*Error \(0x42\) code 0x21 \(invalid "
                r"parameter\)",
            ):
                reader.configure()
        finally:
            reader.transport.close()


def test_xbus_master_is_refused():
    with MTxTwin(realtime=False, device_id=0x00100456) as device:
        reader = _reader(device.port)
        try:
            with pytest.raises(DeviceProtocolError, match="ReqDID.*00100456.*Xbus Master"):
                reader.configure()
        finally:
            reader.transport.close()


def test_twin_answers_mark_iv_output_configuration_with_error_4(twin):
    transport = SerialTransport(twin.port)
    try:
        transport.write(xsens.set_output_configuration_legacy())
        parser = xsens.XbusStreamParser()
        frames = []
        end = time.monotonic() + 30.0  # only against a hang
        while time.monotonic() < end and not any(f.mid == xsens.MID.ERROR for f in frames):
            frames += parser.feed(transport.read(0.1))
    finally:
        transport.close()
    error = next(f for f in frames if f.mid == xsens.MID.ERROR)
    assert xsens.decode_error(error) == 0x04


# ----------------------------------------------------------------------------------------------------------
# baud rate
# ----------------------------------------------------------------------------------------------------------


def test_find_baudrate_returns_the_first_candidate_that_answers():
    with MTxTwin(realtime=False) as device:  # a pty has no line rate: the first candidate answers
        assert find_baudrate(device.port) == BAUDRATE_CANDIDATES[0] == 115200
    with MTxTwin(realtime=False, baudrate=921600) as device:  # a unit set to 921600 Bd answers only there
        assert find_baudrate(device.port, timeout_s=1.0) == 921600
        with pytest.raises(DeviceProtocolError, match="GoToConfig.*9600, 57600"):
            find_baudrate(device.port, (9600, 57600), timeout_s=0.15)


def test_configure_detects_the_baud_rate():
    with MTxTwin(realtime=False, baudrate=230400) as device:
        reader = _reader(device.port)
        try:
            reader.configure()
            samples = _read(reader, 20)
        finally:
            reader.close()
        assert reader.info["baudrate"] == 230400
        assert all(s.values == _wire_values(m) for s, (_, m) in zip(samples, device.sent, strict=False))


# ----------------------------------------------------------------------------------------------------------
# capture and replay
# ----------------------------------------------------------------------------------------------------------


def test_capture_replays_to_the_same_samples(tmp_path):
    path = tmp_path / "mtx.lkcap"
    with MTxTwin(realtime=False) as device:
        writer = CaptureWriter(path, device="mtx", packet=False, description="MTx twin")
        reader = MTxReader(TappedTransport(SerialTransport(device.port), writer))
        try:
            reader.configure()
            live = _read(reader, 500)
        finally:
            reader.close()
            writer.close()
    capture = read_capture(path)
    writes = [r.payload for r in capture.records if r.kind == RecordKind.WRITE]
    # the host's requests are the byte sequences of PROTOCOLS.md 3.5
    for expected in (
        "FA FF 30 00 D1",
        "FA FF 00 00 01",
        "FA FF D0 02 00 06 29",
        "FA FF D2 04 00 00 00 01 2A",
        "FA FF 04 02 04 80 77",
        "FA FF 0C 00 F5",
        "FA FF 10 00 F1",
    ):
        assert bytes.fromhex(expected) in writes
    assert any(r.kind == RecordKind.BAUDRATE and struct.unpack("<I", r.payload)[0] == 115200 for r in capture.records)

    def replay(configure: bool) -> tuple[list, MTxReader]:
        replayed = MTxReader(ReplayTransport(capture, speed=None))
        if configure:
            replayed.configure()  # the replies are in the capture, in order
        samples = []
        with pytest.raises(DeviceDisconnected, match="end of capture"):
            while True:
                samples += replayed.poll(0.1)
        return samples, replayed

    for configure in (True, False):
        samples, replayed = replay(configure)
        assert len(samples) >= len(live)  # the capture also holds what arrived while stop() waited
        assert [(s.counter, s.values) for s in samples[: len(live)]] == [(s.counter, s.values) for s in live]
        assert replayed.stats.corrupt == 0 and replayed.stats.missed == 0
    assert replay(True)[1].info["device_id"] == "00300123"
    # without the dialogue, its replies count as ignored frames: at least WakeUp and the ten acks / replies
    assert replay(False)[1].stats.ignored >= 11


class _ChunkTransport:
    """A serial stream delivered one chunk per read, then gone."""

    description = "chunks"
    packet = False

    def __init__(self, chunks):
        self.chunks = list(chunks)

    def read(self, timeout_s):
        from limbkit.devices.errors import DeviceDisconnected

        if not self.chunks:
            raise DeviceDisconnected("chunks: end")
        return self.chunks.pop(0)

    def write(self, data):
        pass

    def close(self):
        pass


def _mtdata_frame(counter, quaternion=(1.0, 0.0, 0.0, 0.0)):
    layout = xsens.mtdata_layout(0x0006, 0x00000001)
    sample = xsens.MTDataSample(
        acc_mps2=(0.0, 0.0, 9.8125),
        gyr_rad_s=(0.0, 0.0, 0.0),
        mag=(0.5, 0.0, -0.75),
        quaternion=quaternion,
        sample_counter=counter,
    )
    return xsens.encode_frame(xsens.MID.MTDATA, xsens.encode_mtdata(sample, layout))


def test_a_frame_whose_corrupted_counter_passed_the_checksum_is_dropped_and_real_gaps_kept():
    from limbkit.devices.errors import DeviceDisconnected

    # 40000 and 7 are counters corrupted so that the checksum still holds (1 corrupted frame in 256 does);
    # 110 follows a real loss of 101..109; the non-unit quaternion is corrupt values with a valid checksum;
    # 200 follows a real loss and is the last frame before the device goes away.
    counters = [100, 40000, 110, 111, 7, 112, 113, 200]
    chunks = (
        [_mtdata_frame(c) for c in counters[:4]]
        + [_mtdata_frame(114, (0.5, 0.5, 0.5, 0.0))]
        + [_mtdata_frame(c) for c in counters[4:]]
    )
    reader = MTxReader(_ChunkTransport(chunks))
    samples = []
    with pytest.raises(DeviceDisconnected):
        for _ in range(20):
            samples.extend(reader.poll(0.0))
    assert [s.counter for s in samples] == [100, 110, 111, 112, 113, 200]
    assert [s.missed for s in samples] == [0, 9, 0, 0, 0, 86]
    assert reader.stats.missed == 95
    assert reader.stats.corrupt == 3  # 40000, 7 and the quaternion of norm 0.87


# ----------------------------------------------------------------------------------------------------------
# Xbus Master with several MTx (XbusMasterReader, XbusMasterTwin)
# ----------------------------------------------------------------------------------------------------------

_KINDS = ("acc", "gyr", "mag", "ori")
_FIELDS = {"acc": "acc_mps2", "gyr": "gyr_rad_s", "mag": "mag", "ori": "quaternion"}


def _master_wire_values(counter: int, blocks: list) -> dict:
    """The values an XbusMasterReader must return for one master MTData of the default mode."""
    values = {
        f"mtx{i}_{kind}": getattr(block, _FIELDS[kind]) for i, block in enumerate(blocks, start=1) for kind in _KINDS
    }
    values["counter"] = (counter,)
    return values


def _read_until_counter(reader, target: int, limit_s: float = 120.0) -> list:
    """Poll until a sample with counter ``target`` or later arrived (the limit only guards against a hang)."""
    samples: list = []
    end = time.monotonic() + limit_s
    while time.monotonic() < end and not any(s.counter >= target for s in samples[-20:]):
        samples += reader.poll(0.2)
    return samples


@pytest.fixture(scope="module")
def master_recordings():
    # the four MTs' default recordings (cached by twin_recording), shared by the tests of this section
    return [twin_recording("mtx", tracksys=f"mtx{i}", seed=i - 1) for i in range(1, 5)]


def test_xbus_master_round_trip_four_mts(master_recordings):
    with XbusMasterTwin(4, realtime=False) as device:
        reader = XbusMasterReader(SerialTransport(device.port))
        try:
            reader.configure()
            samples = _read(reader, 800)
        finally:
            reader.close()
        assert device.error is None and not device.measuring  # stop() sent GoToConfig
        addressed = list(device.addressed)
        sent = list(device.sent)
    M = xsens.MID
    # per-MT settings go to bus ids 1..4, the period to the master (BID 0xFF)
    assert [(bid, mid) for bid, mid in addressed if mid in (M.SET_OUTPUT_MODE, M.SET_OUTPUT_SETTINGS)] == [
        (b, m) for b in (1, 2, 3, 4) for m in (M.SET_OUTPUT_MODE, M.SET_OUTPUT_SETTINGS)
    ]
    assert (0xFF, M.SET_PERIOD) in addressed and addressed[-1] == (0xFF, M.GO_TO_CONFIG)
    assert reader.rate_hz == 100.0 and reader.model_name == "Xbus Master with 4 MTx"
    assert reader.device == "xbus" and reader.counter_modulus == 65536 and reader.manufacturer == "Xsens"
    info = reader.info
    assert json.loads(json.dumps(info)) == info
    assert info["master_device_id"] == info["device_id"] == "00100321" and info["device_type"] == "xbus-master"
    assert info["mts"] == 4 and info["mt_device_types"] == ["mt"] * 4
    assert info["mt_device_ids"] == ["00300201", "00300202", "00300203", "00300204"]
    assert info["bus_ids"] == [1, 2, 3, 4] and info["period"] == 1152
    assert info["output_mode"] == "0x0006" and info["output_settings"] == "0x00000001"
    # PROTOCOLS 3.4: a block is 13 float32 (acc, gyr, mag, quaternion) = 52 bytes, no per-MT counter;
    # the master's message adds one u16 counter
    assert info["data_lengths"] == [52] * 4 and info["mtdata_length"] == 2 + 4 * 52
    assert "[unverified]" in info["mt_addressing"]
    configuration = bytes.fromhex(info["configuration"])
    assert len(configuration) == 98 + 20 * 4 and configuration[96:98] == b"\x00\x04"  # PROTOCOLS 3.2
    assert configuration[98 + 20 * 2 : 98 + 20 * 2 + 8] == bytes.fromhex("00300203 0034 0006")  # MT 3: DID, len, mode

    # channels: mtx1..mtx4 each acc, gyr, mag, ori, then the master's counter (tracked point None)
    channels = reader.channels()
    assert [(c.tracked_point, c.kind) for c in channels] == [(f"mtx{i}", k) for i in (1, 2, 3, 4) for k in _KINDS] + [
        (None, "counter")
    ]
    assert [c.key for c in channels][:2] == ["mtx1_acc", "mtx1_gyr"] and channels[-1].key == "counter"
    single = {c.kind: c for c in MTxReader(_ChunkTransport([])).channels()}
    for spec in channels[:-1]:
        assert dataclasses.replace(spec, tracked_point=None) == single[spec.kind]  # same units, descriptions
    counter = channels[-1]
    assert (counter.width, counter.integer, counter.units, counter.raw_units) == (1, True, "n/a", "count")
    assert "65536" in counter.description

    # every sample equals what the twin sent, for all four MTs, in order from counter 0
    assert [s.counter for s in samples] == list(range(len(samples)))
    for sample, (sent_counter, blocks) in zip(samples, sent, strict=False):
        assert sample.counter == sent_counter and sample.missed == 0
        assert sample.values == _master_wire_values(sent_counter, blocks)
        assert list(sample.values) == [c.key for c in channels]
    # the wire carries each MT's simulated recording as float32, and the MTs differ
    for i in (0, 1, 500, len(samples) - 1):
        for bus_id, recording in enumerate(master_recordings, start=1):
            expected = sample_at(recording, i)
            for kind in _KINDS:
                assert samples[i].values[f"mtx{bus_id}_{kind}"] == tuple(float(np.float32(v)) for v in expected[kind])
    assert len({samples[0].values[f"mtx{i}_acc"] for i in (1, 2, 3, 4)}) == 4
    assert reader.stats.samples == len(samples) and reader.stats.frames >= len(samples)
    assert reader.stats.corrupt == reader.stats.missed == reader.stats.skipped_bytes == 0


def test_xbus_master_reader_decodes_hand_built_master_mtdata():
    # PROTOCOLS 3.4 "Via an Xbus Master": FA FF 32 LEN | u16 counter | MT1 block | MT2 block | CS, each block
    # 13 big-endian float32 (acc, gyr, mag, q) with no counter of its own; built here with struct alone.
    def message(counter, mt1, mt2):
        payload = struct.pack(">H", counter) + struct.pack(">13f", *mt1) + struct.pack(">13f", *mt2)
        body = bytes([0xFF, 0x32, len(payload)]) + payload
        return b"\xfa" + body + bytes([-sum(body) & 0xFF])

    mt1 = (0.5, 0.25, 9.75, 0.125, -0.5, 1.0, 0.5, 0.0, -0.75, 1.0, 0.0, 0.0, 0.0)
    mt2 = (-1.5, 2.0, 9.5, 0.0, 0.0, -0.25, 0.25, 0.5, -0.5, 0.0, 1.0, 0.0, 0.0)
    bad_quaternion = mt2[:9] + (0.5, 0.5, 0.5, 0.0)  # norm 0.87 in MT 2: corrupt although the checksum holds
    chunks = [
        message(7, mt1, mt2),
        message(8, mt1, bad_quaternion),
        message(9, mt2, mt1),
        message(50000, mt1, mt2),  # a counter corrupted so that the checksum still holds
        message(10, mt1, mt2),
        message(12, mt1, mt2),
        message(13, mt1, mt2),
        xsens.encode_frame(xsens.MID.MTDATA, bytes(60)),
    ]  # wrong length for two MTs
    reader = XbusMasterReader(_ChunkTransport(chunks), mts=2)
    samples = []
    with pytest.raises(DeviceDisconnected):
        for _ in range(20):
            samples.extend(reader.poll(0.0))
    assert [s.counter for s in samples] == [7, 9, 10, 12, 13]
    assert [s.missed for s in samples] == [0, 1, 0, 1, 0]
    first, second = samples[0].values, samples[1].values
    assert first["mtx1_acc"] == (0.5, 0.25, 9.75) and first["mtx1_ori"] == (1.0, 0.0, 0.0, 0.0)
    assert first["mtx2_gyr"] == (0.0, 0.0, -0.25) and first["mtx2_mag"] == (0.25, 0.5, -0.5)
    assert second["mtx1_acc"] == (-1.5, 2.0, 9.5) and second["mtx2_ori"] == (1.0, 0.0, 0.0, 0.0)
    assert first["counter"] == (7,)
    assert reader.stats.corrupt == 3 and reader.stats.missed == 2  # quaternion, counter 50000, 60-byte frame


def test_plain_mtx_given_to_the_xbus_master_reader_is_a_clear_error():
    with MTxTwin(realtime=False) as device:
        reader = XbusMasterReader(SerialTransport(device.port))
        try:
            with pytest.raises(DeviceProtocolError, match=r"ReqDID.*00300123 is an MT.*not an Xbus Master.*mtx:PORT"):
                reader.configure()
        finally:
            reader.transport.close()


def test_xbus_master_given_to_the_mtx_reader_is_the_existing_clear_error():
    with XbusMasterTwin(2, realtime=False) as device:
        reader = _reader(device.port)
        try:
            with pytest.raises(DeviceProtocolError, match="MTx ReqDID.*00100321.*Xbus Master"):
                reader.configure()
        finally:
            reader.transport.close()


def test_xbus_master_data_length_mismatch_names_the_mt():
    with XbusMasterTwin(4, realtime=False, config_data_lengths={3: 54}) as device:
        reader = XbusMasterReader(SerialTransport(device.port))
        try:
            with pytest.raises(
                DeviceProtocolError, match=r"ReqConfiguration.*bus id 3 .*00300203.*54 MTData bytes.*give 52"
            ):
                reader.configure()
        finally:
            reader.transport.close()
        assert xsens.MID.GO_TO_MEASUREMENT not in device.requests


def test_xbus_master_with_another_mt_count_than_expected_is_an_error():
    with XbusMasterTwin(2, realtime=False) as device:
        reader = XbusMasterReader(SerialTransport(device.port), mts=4)
        try:
            with pytest.raises(DeviceProtocolError, match=r"ReqConfiguration.*2 MTs behind the master, 4 expected"):
                reader.configure()
        finally:
            reader.transport.close()


def test_xbus_master_one_percent_corruption_keeps_every_intact_frame(master_recordings):
    with XbusMasterTwin(4, master_recordings, realtime=False, corrupt_fraction=0.01, corruption_seed=5) as device:
        reader = XbusMasterReader(SerialTransport(device.port))
        try:
            reader.configure()
            samples = _read_until_counter(reader, 1500)
        finally:
            reader.close()
        sent = dict(device.sent)
        corrupted = set(device.corrupted)
    last = max(s.counter for s in samples)
    assert last >= 1500
    received: dict[int, dict] = {}
    for s in samples:
        received.setdefault(s.counter, s.values)
    # a 215-byte frame at 1 % per byte is intact with probability 0.99^215 = 0.12
    assert len(corrupted & set(range(last))) > last // 2
    intact = [c for c in range(last) if c not in corrupted]
    assert len(intact) > 50
    assert all(c in received and received[c] == _master_wire_values(c, sent[c]) for c in intact)
    lost = [c for c in range(last) if c not in received]
    assert set(lost) <= corrupted
    stats = reader.stats
    assert stats.corrupt > 0 and stats.corrupt + stats.skipped_bytes > len(lost) // 2
    first = samples[0].counter
    assert sum(s.missed for s in samples) == stats.missed == len([c for c in lost if c > first])


def test_xbus_master_realtime_twin_streams_in_order(master_recordings):
    clock = DeviceClock()
    with XbusMasterTwin(2, master_recordings[:2], realtime=True, clock=clock) as device:
        reader = XbusMasterReader(SerialTransport(device.port), baudrate=115200)
        try:
            reader.configure()
            start = clock.t
            samples = []
            for step in range(1, 13):  # 0.6 s of device time in steps of 50 ms
                clock.t = start + 0.005 + 0.05 * step
                samples += _read_until_counter(reader, 5 * step - 1, limit_s=60.0)
                assert len(samples) == len(device.sent) == 5 * step  # one master message per 10 ms
        finally:
            reader.close()
        assert device.dropped == 0
        assert [s.counter for s in samples] == list(range(len(samples)))
        assert all(
            s.values == _master_wire_values(c, blocks) for s, (c, blocks) in zip(samples, device.sent, strict=False)
        )


def test_xbus_master_poll_never_raises_on_garbage():
    from hypothesis import given, settings
    from hypothesis import strategies as st

    layout = xsens.mtdata_layout(0x0006, 0x00000001, sample_counter=False)
    block = xsens.MTDataSample(
        acc_mps2=(0.0, 0.0, 9.75), gyr_rad_s=(0.0, 0.0, 0.0), mag=(0.5, 0.0, -0.75), quaternion=(1.0, 0.0, 0.0, 0.0)
    )
    valid = xsens.encode_frame(
        xsens.MID.MTDATA, xsens.encode_master_mtdata(xsens.MasterMTData(3, (block,) * 3), [layout] * 3)
    )

    @settings(max_examples=60, deadline=None)
    @given(st.lists(st.one_of(st.binary(max_size=300), st.just(valid)), max_size=8))
    def check(chunks):
        reader = XbusMasterReader(_ChunkTransport(chunks), mts=3)
        samples = []
        with pytest.raises(DeviceDisconnected):
            for _ in range(len(chunks) + 2):
                samples.extend(reader.poll(0.0))
        for sample in samples:
            assert set(sample.values) == {c.key for c in reader.channels()}
            assert all(len(sample.values[c.key]) == c.width for c in reader.channels())
        assert reader.stats.samples == len(samples)

    check()


def test_xbus_master_capture_replays_to_the_same_samples(tmp_path):
    path = tmp_path / "xbus.lkcap"
    with XbusMasterTwin(3, realtime=False) as device:
        writer = CaptureWriter(path, device="xbus", packet=False, description="Xbus Master twin")
        reader = XbusMasterReader(TappedTransport(SerialTransport(device.port), writer))
        try:
            reader.configure()
            live = _read(reader, 200)
        finally:
            reader.close()
            writer.close()
    capture = read_capture(path)
    writes = [r.payload for r in capture.records if r.kind == RecordKind.WRITE]
    # per-MT SetOutputMode 0x0006 to bus id 2: FA 02 D0 02 00 06 | CS = -(02+D0+02+00+06) & 0xFF = 0x26
    assert bytes.fromhex("FA 02 D0 02 00 06 26") in writes
    assert bytes.fromhex("FA FF 04 02 04 80 77") in writes  # SetPeriod 1152 to the master (PROTOCOLS 3.5)
    for configure, mts in ((True, None), (False, 3)):  # without the dialogue, mts=3 says how to decode
        replayed = XbusMasterReader(ReplayTransport(capture, speed=None), mts=mts)
        if configure:
            replayed.configure()
            assert replayed.info["mt_device_ids"] == ["00300201", "00300202", "00300203"]
        samples = []
        with pytest.raises(DeviceDisconnected, match="end of capture"):
            while True:
                samples += replayed.poll(0.1)
        assert [(s.counter, s.values) for s in samples[: len(live)]] == [(s.counter, s.values) for s in live]
        assert replayed.stats.corrupt == 0 and replayed.stats.missed == 0
