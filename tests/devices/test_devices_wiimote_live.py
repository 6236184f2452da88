"""Wii Remote + MotionPlus live reader against its HID twin: dialogue, round trip, status re-send, errors, replay."""

import json
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from limbkit.devices import wiimote
from limbkit.devices.errors import DeviceDisconnected, DeviceProtocolError
from limbkit.devices.reader import Sample
from limbkit.devices.transport import CaptureWriter, ReplayTransport, TappedTransport, Transport
from limbkit.devices.twins.source import sample_at, twin_recording
from limbkit.devices.twins.wiimote import WiimoteTwin
from limbkit.devices.wiimote_reader import WiimoteReader
from limbkit.recording import Recording


def collect(reader, n, timeout_s=0.05, max_polls=100_000):
    out = []
    for _ in range(max_polls):
        if len(out) >= n:
            break
        out += reader.poll(timeout_s)
    return out


def configured(**twin_options):
    twin = WiimoteTwin(realtime=False, **twin_options)
    reader = WiimoteReader(twin)
    reader.configure()
    return twin, reader


# ------------------------------------------------------------------------------------------------------------
# Dialogue
# ------------------------------------------------------------------------------------------------------------


def test_configure_sends_the_documented_reports_in_order():
    twin = WiimoteTwin(realtime=False)
    reader = WiimoteReader(twin)
    reader.configure()
    wire = [wiimote.encode_output(c) for c in twin.received]
    # Byte strings of PROTOCOLS 2.2 / 2.4 / 2.5, written out by hand: LEDs P1, status, EEPROM calibration read,
    # MotionPlus detect, init (0x55 -> A600F0, 0x00 -> A600FB), calibration read, activate (0x04 -> A600FE),
    # verify at A400FA, continuous 0x35 mode.
    pad = bytes(15)
    expected = [
        bytes.fromhex("11 10"),
        bytes.fromhex("15 00"),
        bytes.fromhex("17 00 00 00 16 00 0A"),
        bytes.fromhex("17 04 A6 00 FA 00 06"),
        bytes.fromhex("16 04 A6 00 F0 01 55") + pad,
        bytes.fromhex("16 04 A6 00 FB 01 00") + pad,
        bytes.fromhex("17 04 A6 00 20 00 20"),
        bytes.fromhex("16 04 A6 00 FE 01 04") + pad,
        bytes.fromhex("17 04 A4 00 FA 00 06"),
        bytes.fromhex("12 04 35"),
    ]
    assert wire == expected
    assert twin.rejected == []
    # The activation made the twin send a status (and pause data); the mode came after it.
    assert twin.statuses == 2 and twin.mp_active and not twin.paused
    assert reader.info["status_reports"] == 2
    assert reader.rate_hz == 100.0
    assert reader.manufacturer == "Nintendo"
    assert reader.model_name == "Wii Remote RVL-CNT-01 with Wii MotionPlus RVL-035"
    assert reader.info["product_id"] == "0x0306"
    assert reader.info["motionplus_id_hex"] == "0000a6200005"
    assert reader.info["motionplus_active_id_hex"] == "0000a4200405"
    assert reader.info["status"]["leds"] == 0b0001 and reader.info["status"]["extension_connected"]
    json.dumps(reader.info)  # the recorder keeps it in the sidecar


def test_configure_reads_and_verifies_both_calibration_blocks():
    twin, reader = configured()
    eeprom = bytes.fromhex(reader.info["accel_calibration_hex"])
    assert eeprom == bytes(twin.eeprom[0x16 + i] for i in range(10))
    assert eeprom[9] == (0x55 + sum(eeprom[:9])) & 0xFF  # Dolphin's checksum, computed here independently
    block = bytes.fromhex(reader.info["motionplus_calibration_hex"])
    assert len(block) == 32
    crc = zlib.crc32(block[0x10:0x1E], zlib.crc32(block[:0x0E]))
    assert int.from_bytes(block[0x0E:0x10], "big") == crc >> 16
    assert int.from_bytes(block[0x1E:0x20], "big") == crc & 0xFFFF
    # The twin's block says what the sim does: the hid-wiimote scale (8192/440 and 8192/2000 counts per deg/s).
    scale = wiimote.MotionPlusScale.from_calibration(reader.motionplus_calibration)
    kernel = wiimote.MotionPlusScale.kernel()
    assert scale.slow == kernel.slow and scale.fast == kernel.fast
    # The EEPROM calibration turns the first (resting) sample into about 1 g.
    first = sample_at(twin.recording, 0)["acc"]
    g = reader.accel_calibration.accel_g(first)
    assert np.linalg.norm(g) == pytest.approx(1.0, abs=0.05)
    assert reader.info["accel_calibration"]["zero_counts"] == list(reader.accel_calibration.zero)


def test_data_reports_during_the_dialogue_are_ignored():
    twin = WiimoteTwin(realtime=False)
    stray = wiimote.encode_input(wiimote.WiimoteData(0x31, 0, (512, 512, 512)))
    twin.inject(stray)
    twin.inject(stray)
    reader = WiimoteReader(twin)
    reader.configure()
    assert reader.info["ignored_during_configure"] == 2
    assert [s.values for s in collect(reader, 5)][:5] == [sample_at(twin.recording, i) for i in range(5)]


def test_already_active_motionplus_and_the_built_in_tr():
    twin, reader = configured()
    first = len(twin.received)
    again = WiimoteReader(twin)
    again.configure()  # the MotionPlus now answers at 0xA400FA only (0xA600FA gives an error reply)
    second = twin.received[first:]
    assert again.info["motionplus_was_active"] is True
    assert not any(isinstance(c, wiimote.WriteMemory) for c in second)  # no second activation
    assert wiimote.ReadMemory(4, 0xA40020, 32) in second
    assert again.info["motionplus_calibration_hex"] == reader.info["motionplus_calibration_hex"]
    assert collect(again, 3)[0].values == sample_at(twin.recording, 0)

    tr_twin, tr_reader = configured(tr=True)
    assert tr_reader.info["product_id"] == "0x0330"
    assert tr_reader.info["motionplus_id_hex"] == "0100a4200005"  # xx 00 A4 20 00 05: built in
    assert "RVL-CNT-01-TR" in tr_reader.model_name


# ------------------------------------------------------------------------------------------------------------
# Round trip
# ------------------------------------------------------------------------------------------------------------


def test_channels_match_the_simulated_dataset():
    twin, reader = configured()
    sim = twin_recording("wiimote").channels
    specs = {c.kind: c for c in reader.channels()}
    assert list(specs) == ["acc", "gyr", "flag"]
    for kind, spec in specs.items():
        rows = sim[sim["name"].str.startswith(f"wiimote1_{kind}_")]
        assert spec.width == len(rows) == 3
        assert set(rows["units"]) == {spec.units}
        assert set(rows["raw_units"]) == {spec.raw_units}
        assert set(rows["reference_frame"]) == {spec.reference_frame}
        assert set(rows["description"]) == {spec.description}
        assert spec.integer
    for sample in collect(reader, 10):
        assert {k: len(v) for k, v in sample.values.items()} == {k: s.width for k, s in specs.items()}


def test_samples_equal_the_sim_recording_sample_by_sample():
    twin, reader = configured()
    samples = collect(reader, 1500)[:1500]
    recording = twin.recording
    assert [s.values for s in samples] == [sample_at(recording, i) for i in range(1500)]
    assert [s.values for s in samples] == [s.values for s in twin.sent[:1500]]
    assert all(isinstance(s, Sample) and s.counter is None and s.missed == 0 for s in samples)
    assert reader.stats.samples >= 1500 and reader.stats.corrupt == 0


def _random_recording(n=200, seed=3):
    rng = np.random.default_rng(seed)
    acc = np.column_stack([rng.integers(0, 1024, n), rng.integers(0, 512, n) * 2, rng.integers(0, 512, n) * 2])
    gyr = rng.integers(0, 16384, (n, 3))
    flag = rng.integers(0, 2, (n, 3))
    return Recording.from_arrays(
        "wiimote1",
        100.0,
        np.arange(n) / 100.0,
        {("wiimote1", "acc"): acc, ("wiimote1", "gyr"): gyr, ("wiimote1", "flag"): flag},
        units={"acc": "n/a", "gyr": "n/a", "flag": "n/a"},
        raw_units={"acc": "count", "gyr": "count", "flag": "boolean"},
    )


def test_axis_mapping_on_the_wire_follows_the_sim_convention():
    # Every 10-bit count, 14-bit rate and range flag, not just the slow ones of the sixpos session.
    recording = _random_recording()
    twin = WiimoteTwin(recording, realtime=False)
    reader = WiimoteReader(twin)
    reader.configure()
    samples = collect(reader, 200)[:200]
    assert [s.values for s in samples] == [sample_at(recording, i) for i in range(200)]
    for sent in twin.sent[:200]:
        truth = sample_at(recording, sent.index)
        report = sent.report
        assert report[0] == 0x35 and len(report) == 22
        # PROTOCOLS 2.4 accelerometer bits, unpacked here by hand.
        x = report[3] << 2 | (report[1] >> 5 & 3)
        y = report[4] << 2 | (report[2] >> 4 & 2)
        z = report[5] << 2 | (report[2] >> 5 & 2)
        assert (x, y, z) == truth["acc"]
        # PROTOCOLS 2.6 MotionPlus bytes (first 6 extension bytes, payload[5]).
        e = report[6:12]
        yaw, roll, pitch = e[0] | (e[3] & 0xFC) << 6, e[1] | (e[4] & 0xFC) << 6, e[2] | (e[5] & 0xFC) << 6
        assert (roll, pitch, yaw) == truth["gyr"]  # sim raw_axes: roll about x, pitch about y, yaw about z
        slow_yaw, slow_roll, slow_pitch = e[3] >> 1 & 1, e[4] >> 1 & 1, e[3] & 1
        assert (1 - slow_roll, 1 - slow_pitch, 1 - slow_yaw) == truth["flag"]
        assert e[5] & 0x03 == 0x02  # MotionPlus data, valid frame


def test_report_0x37_gives_the_same_samples():
    twin = WiimoteTwin(realtime=False)
    reader = WiimoteReader(twin, report_id=0x37)
    reader.configure()
    assert wiimote.encode_output(twin.received[-1]) == bytes.fromhex("12 04 37")
    samples = collect(reader, 50)[:50]
    assert [s.values for s in samples] == [sample_at(twin.recording, i) for i in range(50)]


def test_accelerometer_only_reader():
    twin = WiimoteTwin(realtime=False)
    reader = WiimoteReader(twin, report_id=0x31, motionplus=False, leds=0x90)
    reader.configure()
    assert [c.kind for c in reader.channels()] == ["acc"]
    assert not any(isinstance(c, wiimote.WriteMemory) for c in twin.received)
    assert wiimote.encode_output(twin.received[0]) == bytes.fromhex("11 90")
    samples = collect(reader, 20)[:20]
    assert [s.values for s in samples] == [{"acc": sample_at(twin.recording, i)["acc"]} for i in range(20)]


# ------------------------------------------------------------------------------------------------------------
# Status reports, stray frames, disconnects
# ------------------------------------------------------------------------------------------------------------


def test_unsolicited_status_mid_stream_makes_the_reader_resend_the_mode():
    twin, reader = configured(status_every_s=0.25)
    modes_before = sum(isinstance(c, wiimote.SetReportingMode) for c in twin.received)
    samples = collect(reader, 400)
    n = len(samples)
    statuses_in_stream = twin.statuses - 2  # minus the requested one and the one after activation
    assert statuses_in_stream >= 15  # one every 25 samples
    resends = reader.info["mode_resends"]
    assert resends == reader.info["status_reports"] - 2
    # Every status the reader read was answered; the twin may have queued one more that is not read yet.
    assert statuses_in_stream - resends in (0, 1)
    modes = [c for c in twin.received if isinstance(c, wiimote.SetReportingMode)]
    assert len(modes) - modes_before == resends
    assert all(m == wiimote.SetReportingMode(0x35, True) for m in modes)
    # The twin paused without losing samples (virtual clock): the stream is complete and in order.
    assert twin.skipped == 0
    assert [s.values for s in samples] == [sample_at(twin.recording, i) for i in range(n)]


def test_realtime_twin_with_status_reports_loses_only_what_it_paused():
    twin = WiimoteTwin(realtime=True, status_every_s=0.1)
    reader = WiimoteReader(twin)
    reader.configure()
    samples = collect(reader, 40, timeout_s=0.02, max_polls=2000)
    # What arrived is what was sent, in order; the only gaps in the sample index are the paused samples.
    assert [s.values for s in samples] == [s.values for s in twin.sent[: len(samples)]]
    assert len(samples) >= 40
    assert twin.sent[-1].index + 1 == len(twin.sent) + twin.skipped
    assert [s.values for s in twin.sent] == [sample_at(twin.recording, s.index) for s in twin.sent]
    times = [s.host_time_s for s in samples]
    assert times == sorted(times)


def test_pass_through_invalid_and_garbage_frames_are_corrupt():
    twin, reader = configured()
    collect(reader, 5)
    before = (reader.stats.ignored, reader.stats.corrupt, reader.stats.samples)
    passthrough = wiimote.encode_input(
        wiimote.WiimoteData(0x35, 0, (512, 512, 512), extension=bytes([1, 2, 3, 4, 5, 0xFC]) + bytes(10))
    )
    invalid = wiimote.encode_input(
        wiimote.WiimoteData(0x35, 0, (512, 512, 512), extension=bytes([1, 2, 3, 4, 5, 0x03]) + bytes(10))
    )
    for report in (passthrough, invalid, b"\x99\x00\x00", b"\x35\x00"):
        twin.inject(report)
    samples = reader.poll(0.05)
    # the MotionPlus runs alone (mode 0x04), which sends no pass-through frames: that one has a corrupted flag bit
    assert reader.stats.ignored - before[0] == 0
    assert reader.stats.corrupt - before[1] == 4  # pass-through frame, invalid MP frame, unknown id, short report
    # Data carries on right after them, nothing skipped.
    first_index = reader.stats.samples - len(samples)
    assert samples and [s.values for s in samples] == [
        sample_at(twin.recording, first_index + i) for i in range(len(samples))
    ]
    assert first_index == before[2]


class _ListTransport(Transport):
    """Returns the given reports one per read, then nothing."""

    def __init__(self, reports):
        self.reports = list(reports)
        self.written = []
        self.description = "list"

    def read(self, timeout_s):
        return self.reports.pop(0) if self.reports else b""

    def write(self, data):
        self.written.append(bytes(data))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.binary(min_size=1, max_size=30), min_size=1, max_size=30))
def test_poll_never_raises_on_malformed_reports(blobs):
    reader = WiimoteReader(_ListTransport(blobs))
    samples = collect(reader, len(blobs), max_polls=len(blobs) + 2)
    assert reader.stats.frames + reader.stats.corrupt == len(blobs)
    assert len(samples) == reader.stats.samples <= reader.stats.frames
    statuses = sum(1 for b in blobs if b[0] == 0x20 and len(b) >= 7)
    assert reader.transport.written == [bytes.fromhex("12 04 35")] * statuses


def test_disconnect_after_streaming_time_keeps_every_sample():
    twin, reader = configured(disconnect_after_s=1.0)
    samples = []
    with pytest.raises(DeviceDisconnected, match="disconnected"):
        for _ in range(1000):
            samples += reader.poll(0.05)
    assert len(samples) == len(twin.sent) == 100  # 1 s at 100 Hz, all delivered before the error
    with pytest.raises(DeviceDisconnected):
        twin.write(b"\x15\x00")


def test_stop_asks_for_buttons_only_and_the_data_stops():
    twin, reader = configured()
    collect(reader, 3)
    reader.stop()
    assert wiimote.encode_output(twin.received[-1]) == bytes.fromhex("12 00 30")
    assert reader.poll(0.01) == []
    reader.close()
    with pytest.raises(DeviceDisconnected):
        twin.read(0.01)


# ------------------------------------------------------------------------------------------------------------
# Dialogue failures
# ------------------------------------------------------------------------------------------------------------


def test_bad_eeprom_checksum_is_a_protocol_error():
    twin = WiimoteTwin(realtime=False)
    twin.eeprom[0x16 + 9] ^= 0xFF
    with pytest.raises(DeviceProtocolError, match=r"accelerometer calibration.*checksum"):
        WiimoteReader(twin).configure()


def test_bad_motionplus_crc_is_a_protocol_error():
    twin = WiimoteTwin(realtime=False)
    twin.registers[0x20] ^= 0x01
    with pytest.raises(DeviceProtocolError, match=r"MotionPlus calibration \(0xA60020\).*CRC"):
        WiimoteReader(twin).configure()


def test_read_error_nibble_names_the_step_and_code():
    twin = WiimoteTwin(realtime=False)
    del twin.registers[0x30]  # a hole in the calibration block: the remote answers error 8
    with pytest.raises(DeviceProtocolError, match=r"MotionPlus calibration.*error code 8"):
        WiimoteReader(twin).configure()
    twin = WiimoteTwin(realtime=False)
    del twin.eeprom[0x16]
    with pytest.raises(DeviceProtocolError, match=r"EEPROM 0x0016.*0x000016 with error code 8"):
        WiimoteReader(twin).configure()


def test_no_motionplus_is_a_clear_error():
    twin = WiimoteTwin(realtime=False)
    twin.registers.clear()
    with pytest.raises(DeviceProtocolError, match=r"no Wii MotionPlus found.*motionplus=False"):
        WiimoteReader(twin).configure()


def test_write_error_and_timeout_name_the_step():
    class Refusing(WiimoteTwin):
        def _write_memory(self, command):
            self._queue.append(wiimote.encode_input(wiimote.WiimoteAck(0, wiimote.WRITE_MEMORY, 4)))

    with pytest.raises(DeviceProtocolError, match=r"0x55 to 0xA600F0.*error code 4"):
        WiimoteReader(Refusing(realtime=False)).configure()
    with pytest.raises(DeviceProtocolError, match=r"'request status' failed: waited 0.05 s for a 0x20 status report"):
        WiimoteReader(_ListTransport([]), timeout_s=0.05).configure()


# ------------------------------------------------------------------------------------------------------------
# Capture and replay
# ------------------------------------------------------------------------------------------------------------


def test_capture_then_replay_gives_identical_samples(tmp_path):
    path = tmp_path / "wiimote.lkcap"
    twin = WiimoteTwin(realtime=False, status_every_s=0.5)
    writer = CaptureWriter(path, device="wiimote", packet=True, description=twin.description)
    live = WiimoteReader(TappedTransport(twin, writer))
    live.configure()
    recorded = collect(live, 300)
    writer.close()

    replay = ReplayTransport(path, speed=None)
    again = WiimoteReader(replay)
    again.configure()
    replayed = []
    with pytest.raises(DeviceDisconnected, match="end of capture"):
        for _ in range(10_000):
            replayed += again.poll(0.05)
    assert [s.values for s in replayed] == [s.values for s in recorded]
    assert again.info["accel_calibration_hex"] == live.info["accel_calibration_hex"]
    assert again.info["motionplus_calibration_hex"] == live.info["motionplus_calibration_hex"]
    # The fresh reader made the same decisions: it wrote what the live one wrote.
    assert replay.written == [wiimote.encode_output(c) for c in twin.received]


def test_status_before_ack_and_a_slow_motionplus_are_tolerated():
    class Slow(WiimoteTwin):
        """Sends the activation status before the ack, and fails the first read of the moved MotionPlus."""

        failures = 1

        def _write_memory(self, command):
            super()._write_memory(command)
            if command.address == 0xA600FE:
                status, ack = self._queue.pop(), self._queue.pop()
                self._queue.extend([status, ack])

        def _read_memory(self, command):
            if command.address == 0xA400FA and self.mp_active and self.failures:
                self.failures -= 1
                self._queue.append(wiimote.encode_input(wiimote.WiimoteReadReply(0, 7, 0x00FA, b"\0")))
                return
            super()._read_memory(command)

    twin = Slow(realtime=False)
    reader = WiimoteReader(twin)
    reader.configure()
    reads = [c for c in twin.received if isinstance(c, wiimote.ReadMemory) and c.address == 0xA400FA]
    assert len(reads) == 2 and twin.failures == 0
    assert reader.info["status_reports"] == 2
    assert collect(reader, 3)[0].values == sample_at(twin.recording, 0)
