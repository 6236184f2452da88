"""limbkit record's writer, with a scripted device: files readable while recording, gaps, disconnects, repair.

The device here is a reader of the test's own (a counter and a ramp, 200 Hz), so these tests are about the
recorder alone; the end-to-end runs through the device twins are in test_record_twins.py.
"""

from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest

from limbkit.devices.errors import DeviceDisconnected
from limbkit.devices.reader import ChannelSpec, Reader, Sample
from limbkit.devices.transport import Transport, read_capture
from limbkit.devices.recorder import OpenDevice, RecordError, record, repair
from limbkit.recording import read_recording, validate_dataset


class ScriptTransport(Transport):
    description = "script"
    packet = True

    def read(self, timeout_s):
        return b""

    def write(self, data):
        pass


class RampReader(Reader):
    """200 Hz samples: acc = (k, -k, 9.81) m/s^2, a mod-16 counter; optional gaps and a disconnect."""

    device = "ramp"
    counter_modulus = 16
    manufacturer = "test"
    model_name = "ramp"

    def __init__(self, *, rate_hz=200.0, skip_at=None, skip=0, disconnect_after_s=None):
        super().__init__(ScriptTransport())
        self.rate_hz = rate_hz
        self.skip_at, self.skip = skip_at, skip
        self.disconnect_after_s = disconnect_after_s
        self.k = 0
        self.start = None
        self.sent = []

    def configure(self):
        self.start = time.monotonic()
        self.info = {"serial_number": "ramp-0"}

    def channels(self):
        return [ChannelSpec("acc", 3, "m/s^2", "n/a", "local", "specific force", False),
                ChannelSpec("counter", 1, "n/a", "count", "local", "report counter, modulo 16", True)]

    def poll(self, timeout_s):
        time.sleep(timeout_s / 5)
        now = time.monotonic()
        if self.disconnect_after_s is not None and now - self.start > self.disconnect_after_s:
            raise DeviceDisconnected("ramp: unplugged")
        samples = []
        while self.start + self.k / self.rate_hz <= now:
            missed = 0
            if self.skip_at is not None and self.k == self.skip_at:
                self.k += self.skip  # these never arrive
                missed = self.skip
            k = self.k
            values = {"acc": (float(k), float(-k), 9.81), "counter": (k % 16,)}
            samples.append(Sample(self.start + k / self.rate_hz, values, counter=k % 16, missed=missed))
            self.sent.append(values)
            self.stats.samples += 1
            self.stats.missed += missed
            self.k += 1
        return samples


def _device(reader):
    return OpenDevice(reader, "ramp", simulated=True, transport_description="script",
                      provenance={"generator": "tests/test_record.py ramp", "seed": 0})


def test_recording_has_every_sample_in_the_window_and_reads_back(tmp_path):
    reader = RampReader()
    result = record([_device(reader)], 1.5, tmp_path, task="ramp")
    run = result.runs[0]
    recording = read_recording(run.writer.motion_path)
    n = recording.n_samples
    assert abs(n - 1.5 * 200) <= 2
    acc = recording.vectors("ramp1", "acc")
    # consecutive samples of the ramp: nothing dropped, nothing repeated, values exactly as sent
    assert np.all(np.diff(acc[:, 0]) == 1.0)
    assert np.array_equal(acc[:, 1], -acc[:, 0])
    assert recording.samples["ramp1_counter"].dtype == np.int64
    assert np.array_equal(recording.samples["ramp1_counter"].to_numpy(), acc[:, 0].astype(int) % 16)
    assert np.all(np.diff(recording.time) >= 0)
    assert recording.time[0] >= 0 and recording.time[-1] < 1.5
    acquisition = recording.meta["limbkit"]["acquisition"]
    assert acquisition["complete"] is True and acquisition["samples"] == n
    assert recording.meta["limbkit"]["synthetic"] is True
    assert recording.meta["SamplingFrequency"] == 200.0
    assert recording.units_of("ramp1_acc_x") == "m/s^2"
    # every device write and the dialogue are in sourcedata; the dataset is valid BIDS
    assert run.capture_path.exists() and read_capture(run.capture_path).device == "ramp"
    scans = (tmp_path / "sub-01" / "sub-01_scans.tsv").read_text()
    assert "motion/sub-01_task-ramp_tracksys-ramp1_run-1_motion.tsv" in scans
    report = validate_dataset(tmp_path, bids_validator=False)
    assert not report.errors, report.errors


def test_counter_gap_is_counted_and_marked_as_an_event(tmp_path):
    reader = RampReader(skip_at=100, skip=7)
    result = record([_device(reader)], 1.0, tmp_path)
    recording = read_recording(result.runs[0].writer.motion_path)
    events = recording.events
    gaps = events[events["trial_type"] == "samples_missed"]
    assert len(gaps) == 1
    assert int(gaps["missed"].iloc[0]) == 7
    assert gaps["duration"].iloc[0] == pytest.approx(7 / 200)
    acc = recording.vectors("ramp1", "acc")[:, 0]
    assert np.count_nonzero(np.diff(acc) == 8.0) == 1  # the one jump in the ramp is the gap
    assert recording.meta["limbkit"]["acquisition"]["missed_samples"] == 7
    assert "missed" in json.loads(result.runs[0].writer.motion_path.with_name(
        result.runs[0].writer.stem + "_events.json").read_text())


def test_a_device_that_disconnects_is_reported_while_the_other_keeps_recording(tmp_path):
    steady, flaky = RampReader(), RampReader(disconnect_after_s=0.6)
    result = record([_device(steady), _device(flaky)], 1.5, tmp_path)
    steady_run, flaky_run = result.runs
    assert flaky_run.disconnected and "unplugged" in flaky_run.disconnected
    assert steady_run.disconnected is None
    steady_rec = read_recording(steady_run.writer.motion_path)
    flaky_rec = read_recording(flaky_run.writer.motion_path)
    assert abs(steady_rec.n_samples - 300) <= 2
    assert flaky_rec.n_samples < 200
    event = flaky_rec.events[flaky_rec.events["trial_type"] == "device_disconnected"]
    assert len(event) == 1
    # the gap runs from the last sample to the end of the recording
    assert event["onset"].iloc[0] == pytest.approx(flaky_rec.time[-1], abs=0.02)
    assert event["onset"].iloc[0] + event["duration"].iloc[0] == pytest.approx(1.5, abs=0.1)


def test_files_are_readable_during_the_recording(tmp_path):
    reader = RampReader()
    seen = {}

    def peek():
        time.sleep(1.2)
        path = next((tmp_path / "sub-01" / "motion").glob("*_motion.tsv"))
        seen["recording"] = read_recording(path)

    spy = threading.Thread(target=peek)
    spy.start()
    record([_device(reader)], 2.0, tmp_path)
    spy.join()
    partial = seen["recording"]
    # flushed at least once a second: by 1.2 s at least 0.7 s of data are on disk
    assert partial.n_samples >= 0.7 * 200
    assert partial.meta["limbkit"]["acquisition"]["complete"] is False


def test_repair_closes_an_interrupted_recording(tmp_path):
    reader = RampReader()
    result = record([_device(reader)], 0.5, tmp_path)
    motion = result.runs[0].writer.motion_path
    sidecar = motion.with_name(result.runs[0].writer.stem + "_motion.json")
    # make it look like a crash in the middle of writing a line: not complete, half a line at the end
    meta = json.loads(sidecar.read_text())
    meta["limbkit"]["acquisition"]["complete"] = False
    sidecar.write_text(json.dumps(meta))
    n = read_recording(motion).n_samples
    with open(motion, "ab") as handle:
        handle.write(b"0.51\t1.0\t-1")
    with pytest.raises(ValueError, match="limbkit repair"):
        read_recording(motion)
    actions = repair(tmp_path)
    assert any("incomplete last line" in a.what for a in actions)
    repaired = read_recording(motion)
    assert repaired.n_samples == n
    assert repaired.meta["limbkit"]["acquisition"]["complete"] is True
    assert "recording_interrupted" in set(repaired.events["trial_type"])
    assert repair(tmp_path) == []  # nothing left to do


def test_bad_requests_are_refused_with_a_reason(tmp_path):
    with pytest.raises(RecordError, match="unknown device 'kinect'"):
        record(["kinect"], 1.0, tmp_path)
    with pytest.raises(RecordError, match="--duration must be positive"):
        record(["sim-mtx"], 0.0, tmp_path)
    with pytest.raises(RecordError, match="subject label"):
        record(["sim-mtx"], 1.0, tmp_path, subject="01_bad")
    with pytest.raises(RecordError, match="name the serial port"):
        record(["mtx"], 1.0, tmp_path)


def test_live_plot_draws_each_devices_latest_samples(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from limbkit.devices.recorder import LivePlot

    plot = LivePlot("acc", window_s=0.5)
    result = record([_device(RampReader())], 1.0, tmp_path, on_update=plot)
    ax = plot.figure.axes[0]
    x_line = ax.get_lines()[0]
    times, values = x_line.get_data()
    assert [line.get_label() for line in ax.get_lines()] == ["x", "y", "z"]
    assert times[-1] - times[0] <= 0.5 and len(times) > 50
    assert np.array_equal(values, np.arange(values[0], values[0] + len(values)))  # the ramp, in order
    assert "m/s^2" in ax.get_ylabel() and "SIMULATED" in ax.get_title()
    assert result.ok()


def test_a_second_recording_into_the_same_dataset_takes_the_next_run(tmp_path):
    first = record([_device(RampReader())], 0.3, tmp_path)
    second = record([_device(RampReader())], 0.3, tmp_path)
    assert first.runs[0].writer.stem.endswith("_run-1") and second.runs[0].writer.stem.endswith("_run-2")
    with pytest.raises(RecordError, match="run-2_motion.tsv exists; choose another --run"):
        record([_device(RampReader())], 0.3, tmp_path, run=2)
    scans = (tmp_path / "sub-01" / "sub-01_scans.tsv").read_text().splitlines()
    assert len(scans) == 3  # header and both runs


def test_ctrl_c_ends_the_recording_early_and_cleanly(tmp_path):
    import signal
    import subprocess
    import sys

    process = subprocess.Popen([sys.executable, "-m", "limbkit.cli", "record", "--device", "sim-psmove",
                                "--duration", "60", "--out", str(tmp_path)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    motion = tmp_path / "sub-01" / "motion" / "sub-01_task-recording_tracksys-psmove1_run-1_motion.tsv"
    deadline = time.monotonic() + 30
    while not motion.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(0.5)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=30)
    assert process.returncode == 0, err
    assert "psmove1 (sim-psmove):" in out
    recording = read_recording(motion)
    assert recording.meta["limbkit"]["acquisition"]["complete"] is True
    assert 30 <= recording.n_samples < 60 * 30
    assert repair(tmp_path) == []


def test_the_hid_wiimote_driver_is_named_as_a_problem_only_when_loaded(tmp_path):
    from limbkit.devices.recorder import hid_wiimote_problem

    assert hid_wiimote_problem(tmp_path / "absent") is None
    (tmp_path / "hid_wiimote").mkdir()
    message = hid_wiimote_problem(tmp_path / "hid_wiimote")
    assert "modprobe -r hid_wiimote" in message and "reporting mode" in message
