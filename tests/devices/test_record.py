"""limbkit record's writer, with a scripted device: files readable while recording, gaps, disconnects, repair.

The device here is a reader of the test's own (a counter and a ramp, 200 Hz), so these tests are about the
recorder alone; the end-to-end runs through the device twins are in test_record_twins.py.

The ramp stamps each sample with its own schedule (``start + k / rate``), so which samples fall inside a recording
does not depend on how fast the host runs. Gaps and disconnects are set off from ``on_update`` (called only once
the recording has started) and such recordings are ended with ``stop`` once the event is in, rather than
expected to happen within some number of seconds; host-time limits only stop a test that would otherwise hang.
"""

from __future__ import annotations

import json
import math
import threading
import time

import numpy as np
import pytest

from limbkit.devices.errors import DeviceDisconnected
from limbkit.devices.reader import ChannelSpec, Reader, Sample
from limbkit.devices.recorder import OpenDevice, RecordError, record, repair
from limbkit.devices.transport import Transport, read_capture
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

    def __init__(self, *, rate_hz=200.0):
        super().__init__(ScriptTransport())
        self.rate_hz = rate_hz
        self.skip_at, self.skip, self.skipped = None, 0, False
        self.disconnect_after = None
        self.k = 0
        self.start = None
        self.sent = []

    def configure(self):
        self.start = time.monotonic()
        self.info = {"serial_number": "ramp-0"}

    def channels(self):
        return [
            ChannelSpec("acc", 3, "m/s^2", "n/a", "local", "specific force", False),
            ChannelSpec("counter", 1, "n/a", "count", "local", "report counter, modulo 16", True),
        ]

    def time_of(self, k):
        """Sample ``k``'s time stamp (host monotonic seconds): the ramp's own schedule."""
        return self.start + k / self.rate_hz

    def upcoming(self, margin=20):
        """A sample index that has not been produced yet and is due after now (``margin`` samples on)."""
        return max(self.k, math.ceil((time.monotonic() - self.start) * self.rate_hz)) + margin

    def poll(self, timeout_s):
        time.sleep(timeout_s / 5)
        now = time.monotonic()
        if self.disconnect_after is not None and self.k > self.disconnect_after:
            raise DeviceDisconnected("ramp: unplugged")
        samples = []
        while self.start + self.k / self.rate_hz <= now:
            if self.disconnect_after is not None and self.k > self.disconnect_after:
                break  # the last sample before the plug was pulled
            missed = 0
            if self.skip_at is not None and self.k >= self.skip_at and not self.skipped:
                self.k += self.skip  # these never arrive
                missed, self.skipped = self.skip, True
            k = self.k
            values = {"acc": (float(k), float(-k), 9.81), "counter": (k % 16,)}
            samples.append(Sample(self.start + k / self.rate_hz, values, counter=k % 16, missed=missed))
            self.sent.append(values)
            self.stats.samples += 1
            self.stats.missed += missed
            self.k += 1
        return samples


def _device(reader):
    return OpenDevice(
        reader,
        "ramp",
        simulated=True,
        transport_description="script",
        provenance={"generator": "tests/devices/test_record.py ramp", "seed": 0},
    )


def _produced(reader):
    """Ramp indices of the samples the reader produced, in order."""
    return [int(values["acc"][0]) for values in reader.sent]


def _ramp(recording):
    """Ramp indices of the recorded samples, in order."""
    return recording.vectors(recording.tracksys, "acc")[:, 0].astype(int).tolist()


def test_recording_has_every_sample_in_the_window_and_reads_back(tmp_path):
    reader = RampReader()
    result = record([_device(reader)], 1.5, tmp_path, task="ramp")
    run = result.runs[0]
    recording = read_recording(run.writer.motion_path)
    n = recording.n_samples
    # every sample produced up to the end of the recording is in it, in order, after those the reader delivered
    # before the start (counted as such): the window is the device's schedule, however busy the host was
    t_end = result.start_monotonic + result.duration_s
    due = [k for k in _produced(reader) if reader.time_of(k) < t_end]
    assert _ramp(recording) == due[run.samples_before_start :]
    assert recording.meta["limbkit"]["acquisition"]["samples_before_start"] == run.samples_before_start
    np.testing.assert_allclose(
        recording.time, [reader.time_of(k) - result.start_monotonic for k in _ramp(recording)], rtol=0, atol=2e-6
    )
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
    reader = RampReader()
    stop = threading.Event()

    def on_update(runs):
        if reader.skip_at is None:  # the recording has started: 7 samples a little later will be lost
            reader.skip, reader.skip_at = 7, reader.upcoming()
        elif reader.skipped and reader.k > reader.skip_at + 7 + 20:
            stop.set()  # the gap and the samples after it are in

    result = record([_device(reader)], 120.0, tmp_path, stop=stop, on_update=on_update)
    assert stop.is_set() and reader.skipped
    recording = read_recording(result.runs[0].writer.motion_path)
    events = recording.events
    gaps = events[events["trial_type"] == "samples_missed"]
    assert len(gaps) == 1
    assert int(gaps["missed"].iloc[0]) == 7
    assert gaps["duration"].iloc[0] == pytest.approx(7 / 200)
    acc = recording.vectors("ramp1", "acc")[:, 0]
    assert np.count_nonzero(np.diff(acc) == 8.0) == 1  # the one jump in the ramp is the gap
    assert recording.meta["limbkit"]["acquisition"]["missed_samples"] == 7
    assert "missed" in json.loads(
        result.runs[0].writer.motion_path.with_name(result.runs[0].writer.stem + "_events.json").read_text()
    )


def test_a_device_that_disconnects_is_reported_while_the_other_keeps_recording(tmp_path):
    steady, flaky = RampReader(), RampReader()
    stop = threading.Event()

    def on_update(runs):
        if flaky.disconnect_after is None:  # the recording has started: the flaky one goes away a little later
            flaky.disconnect_after = flaky.upcoming()
        elif (
            runs[1].disconnected
            and steady.sent
            and steady.time_of(_produced(steady)[-1]) > flaky.time_of(flaky.k - 1) + 0.1
        ):
            stop.set()  # the steady one recorded on for a while after the other was gone

    result = record([_device(steady), _device(flaky)], 120.0, tmp_path, stop=stop, on_update=on_update)
    returned = time.monotonic()
    assert stop.is_set()
    steady_run, flaky_run = result.runs
    assert flaky_run.disconnected and "unplugged" in flaky_run.disconnected
    assert steady_run.disconnected is None
    steady_rec = read_recording(steady_run.writer.motion_path)
    flaky_rec = read_recording(flaky_run.writer.motion_path)
    # each holds, in order, the samples its reader produced after those delivered before the start: the flaky
    # one all of them, up to the last before it went away; the steady one went on after that
    assert _ramp(flaky_rec) == _produced(flaky)[flaky_run.samples_before_start :]
    start = steady_run.samples_before_start
    assert _ramp(steady_rec) == _produced(steady)[start : start + steady_rec.n_samples]
    assert steady_rec.time[-1] > flaky_rec.time[-1] + 0.1
    event = flaky_rec.events[flaky_rec.events["trial_type"] == "device_disconnected"]
    assert len(event) == 1
    # the gap runs from the last sample to the end of the recording, which came after the steady one's last
    assert event["onset"].iloc[0] == pytest.approx(flaky_rec.time[-1], abs=1e-5)
    end = event["onset"].iloc[0] + event["duration"].iloc[0]
    assert steady_rec.time[-1] - 1e-5 <= end <= returned - result.start_monotonic


def test_files_are_readable_during_the_recording(tmp_path):
    from limbkit.devices.recorder import FLUSH_INTERVAL_S

    reader = RampReader()
    stop = threading.Event()
    seen = []

    def peek():
        # read the files as soon as they appear, and again once they have grown; then end the recording
        try:
            folder = tmp_path / "sub-01" / "motion"
            deadline = time.monotonic() + 120.0  # only against a hang
            while len(seen) < 2 and time.monotonic() < deadline:
                path = next(folder.glob("*_motion.tsv"), None) if folder.exists() else None
                # The motion file is claimed (created empty, O_EXCL) before its sidecars are written: a recording
                # is there to read once its sidecar is.
                if path is not None and not path.with_name(path.name[: -len(".tsv")] + ".json").exists():
                    path = None
                if path is not None and (not seen or path.read_bytes().count(b"\n") > seen[-1].n_samples + 1):
                    seen.append(read_recording(path))
                time.sleep(0.05)
        finally:
            stop.set()

    spy = threading.Thread(target=peek)
    spy.start()
    result = record([_device(reader)], 120.0, tmp_path, stop=stop)
    spy.join()
    assert FLUSH_INTERVAL_S <= 1.0  # the files are flushed at least once a second while recording
    assert len(seen) == 2 and 0 < seen[0].n_samples < seen[1].n_samples
    final = read_recording(result.runs[0].writer.motion_path)
    for partial in seen:
        # readable while recording: the samples up to the last flush, the recording not marked complete
        assert partial.meta["limbkit"]["acquisition"]["complete"] is False
        assert np.array_equal(partial.samples.to_numpy(), final.samples.to_numpy()[: partial.n_samples])
    assert final.meta["limbkit"]["acquisition"]["complete"] is True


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

    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "limbkit.cli",
            "record",
            "--device",
            "sim-psmove",
            "--duration",
            "600",
            "--out",
            str(tmp_path),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    motion = tmp_path / "sub-01" / "motion" / "sub-01_task-recording_tracksys-psmove1_run-1_motion.tsv"
    deadline = time.monotonic() + 300  # only against a hang
    while not (motion.exists() and motion.read_bytes().count(b"\n") > 30) and time.monotonic() < deadline:
        time.sleep(0.1)
    process.send_signal(signal.SIGINT)  # once 30 samples are on disk, however long that took
    out, err = process.communicate(timeout=300)
    assert process.returncode == 0, err
    assert "psmove1 (sim-psmove):" in out
    recording = read_recording(motion)
    assert recording.meta["limbkit"]["acquisition"]["complete"] is True
    assert 30 <= recording.n_samples < 600 * 60  # ended early: less than the 600 s asked for at 60 Hz
    assert repair(tmp_path) == []


def test_the_hid_wiimote_driver_is_named_as_a_problem_only_when_loaded(tmp_path):
    from limbkit.devices.recorder import hid_wiimote_problem

    assert hid_wiimote_problem(tmp_path / "absent") is None
    (tmp_path / "hid_wiimote").mkdir()
    message = hid_wiimote_problem(tmp_path / "hid_wiimote")
    assert "modprobe -r hid_wiimote" in message and "reporting mode" in message
