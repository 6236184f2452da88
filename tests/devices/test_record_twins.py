"""limbkit record end to end through the device twins (SIMULATED data), the acceptance runs of the issue.

* ``sim-mtx`` at 100 Hz over a real pseudo-terminal read by pyserial: every frame the twin sent is in the
  recording with the values it put on the wire, or reported missed, or fell before the start or after the end;
* with 1 % of the bytes corrupted, every frame that arrived intact is kept and the losses are reported;
* ``kill -9`` during a recording leaves a readable recording, which ``limbkit repair`` closes;
* three devices at once, each file with the channels of the simulated dataset of its kind; a capture replays.

The twins run on the host's clock, so how many samples fall inside a recording depends on how fast the host
reads them. No test here counts samples per second: each compares what the twin sent (its ``sent`` list, by
device counter or in order) with what was recorded and requires every frame to be accounted for. Host-time
limits only stop a test that would otherwise hang.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from limbkit.devices.recorder import record, repair
from limbkit.devices.transport import read_capture
from limbkit.devices.twins.source import sample_at, twin_recording
from limbkit.recording import read_recording, validate_dataset

RAW = Path(__file__).resolve().parents[2] / "data" / "raw" / "sub-bench" / "motion"


def _mtx_values(sample):
    return (*sample.acc_mps2, *sample.gyr_rad_s, *sample.mag, *sample.quaternion)


def _mtx_sent(twin):
    return [(counter, _mtx_values(sample)) for counter, sample in twin.sent]


def _recorded_by_counter(recording, tracksys):
    counters = recording.samples[f"{tracksys}_counter"].to_numpy()
    values = recording.samples.drop(columns=[f"{tracksys}_counter"]).to_numpy()
    return dict(zip(counters.tolist(), map(tuple, values.tolist()), strict=True))


def _account_for_every_frame_sent(run, recording, tracksys, sent):
    """Check, by the device counter, that every frame the twin sent is accounted for; return the counters recorded.

    ``sent`` is ``[(counter, recorded values without the counter)]`` in the order the twin sent them (the
    counters of these runs stay below the wrap at 65536). A frame the twin sent is either recorded with exactly
    its values, or corrupted on the wire (``twin.corrupted``), or was received before the recording started
    (``samples_before_start``), or comes after the last one recorded (received after the end, or still on its
    way when the recording stopped). The counter values between the first and the last frame recorded that are
    not in the recording (corrupted frames, and samples the twin never sent because its buffer overflowed while
    the host was not reading) are reported as ``samples_missed`` events. How many frames fall inside the
    recording depends on how fast the host reads; that every one is accounted for does not.
    """
    twin = run.device.twin
    acquisition = recording.meta["limbkit"]["acquisition"]
    counters = recording.samples[f"{tracksys}_counter"].to_numpy().tolist()
    recorded = _recorded_by_counter(recording, tracksys)
    assert counters == sorted(recorded)  # in the order sent, no counter twice
    by_counter = dict(sent)
    # every recorded sample is, value for value, one the twin sent (float32 on the wire, exact in the file)
    assert all(recorded[c] == by_counter[c] for c in counters)
    first, last = counters[0], counters[-1]
    intact = [c for c, _ in sent if c not in twin.corrupted]
    before = [c for c in intact if c < first]
    assert len(before) == acquisition["samples_before_start"]  # received before the start, and counted there
    assert [c for c in intact if first <= c <= last] == counters  # no intact frame in between was left out
    # the other counter values in between are reported missed, one event per gap
    span_start = before[-1] + 1 if before else first
    missed = (last - span_start + 1) - len(counters)
    assert _reported_missed(recording) == missed
    assert acquisition["missed_samples"] >= missed
    return counters


def _reported_missed(recording) -> int:
    events = recording.events
    if not len(events):
        return 0
    return int(events.loc[events["trial_type"] == "samples_missed", "missed"].astype(int).sum())


def _sent_rows(run):
    """What a PS Move or Wii Remote twin put on the wire, one row per sample in the recording's column order."""
    twin = run.device.twin
    if run.device.kind == "psmove":
        return [
            (*report.accel_frames[k], *report.gyro_frames[k], *report.magnetometer, report.sequence)
            for report in twin.sent
            for k in range(len(report.accel_frames))
        ]
    return [(*sample.values["acc"], *sample.values["gyr"], *sample.values["flag"]) for sample in twin.sent]


def _account_for_every_sample_sent(run, recording):
    """The recording of a PS Move or Wii Remote twin is a run of what the twin sent, in order and without a gap.

    These twins lose nothing on the way (a late read gets the reports that fell due meanwhile), so the samples
    the reader delivered before the start (``samples_before_start``) are followed by the recorded ones, and
    everything after them came after the end.
    """
    rows = [tuple(row) for row in recording.samples.to_numpy().tolist()]
    start = recording.meta["limbkit"]["acquisition"]["samples_before_start"]
    sent = _sent_rows(run)
    assert rows == sent[start : start + len(rows)]
    assert recording.meta["limbkit"]["acquisition"]["missed_samples"] == run.stats.missed == 0


@pytest.mark.slow
def test_mtx_at_100_hz_records_every_frame_the_twin_sent_with_its_values(tmp_path):
    from limbkit.devices import xsens

    duration_s = 10.0  # a thousand frames, twenty flushes
    result = record(["sim-mtx"], duration_s, tmp_path)
    run = result.runs[0]
    recording = read_recording(run.writer.motion_path)
    assert recording.meta["SamplingFrequency"] == 100.0
    twin = run.device.twin
    sent = _mtx_sent(twin)
    counters = _account_for_every_frame_sent(run, recording, "mtx1", sent)
    assert run.stats.corrupt == 0 and not twin.corrupted
    # so the counter values missing in between are samples the twin never sent: its counter ran on while the
    # host did not read (on an idle host there are none)
    assert twin.dropped >= counters[-1] - counters[0] + 1 - len(counters)
    # the values on the wire are the simulated session's, rounded to float32
    by_counter = dict(sent)
    for counter in (counters[0], counters[len(counters) // 2], counters[-1]):
        expected = sample_at(twin.recording, counter)
        assert by_counter[counter] == tuple(
            float(np.float32(v)) for k in ("acc", "gyr", "mag", "ori") for v in expected[k]
        )
    # host receive times, from the common start, inside the recording
    assert np.all(np.diff(recording.time) >= 0)
    assert recording.time[0] >= 0.0 and recording.time[-1] < duration_s
    assert recording.meta["limbkit"]["synthetic"] is True
    assert "SIMULATED" in recording.meta["TaskDescription"]
    # sourcedata: every byte received; its frames are those the twin sent, in order, and hold all recorded
    capture = read_capture(run.capture_path)
    assert capture.device == "mtx" and capture.truncated_bytes == 0
    frames, _ = xsens.split_frames(capture.received())
    layout = xsens.mtdata_layout(0x0006, 0x00000001)
    received = [xsens.decode_mtdata(f.data, layout) for f in frames if f.mid == xsens.MID.MTDATA]
    assert [(m.sample_counter, _mtx_values(m)) for m in received] == sent[: len(received)]
    assert received[-1].sample_counter >= counters[-1]


@pytest.mark.slow
def test_one_percent_corrupted_bytes_keep_every_intact_frame_and_report_the_rest(tmp_path):
    result = record(["sim-mtx:corrupt=0.01"], 8.0, tmp_path)
    run = result.runs[0]
    twin = run.device.twin
    recording = read_recording(run.writer.motion_path)
    sent = _mtx_sent(twin)
    # every frame that arrived intact is kept with its values (nothing corrupted got through as data), and the
    # counter reports every frame lost between the first and the last recorded
    counters = _account_for_every_frame_sent(run, recording, "mtx1", sent)
    window = [c for c, _ in sent if counters[0] <= c <= counters[-1]]
    assert len(counters) > 0.4 * len(window)  # about 0.99**59 of the 59-byte frames arrive untouched
    lost = counters[-1] - counters[0] + 1 - len(counters)
    assert lost >= len(set(window) & twin.corrupted) > 0
    acquisition = recording.meta["limbkit"]["acquisition"]
    assert acquisition["corrupt_frames"] + acquisition["skipped_bytes"] > 0


def _wait_for_samples(path: Path, n: int, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and path.read_bytes().count(b"\n") >= n:
            return
        time.sleep(0.1)
    raise AssertionError(f"{path} did not reach {n} samples in {timeout_s} s")


@pytest.mark.slow
def test_kill_9_during_a_recording_leaves_a_readable_recording_that_repair_closes(tmp_path):
    out = tmp_path / "rec"
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "limbkit.cli",
            "record",
            "--device",
            "sim-mtx",
            "--device",
            "sim-psmove",
            "--duration",
            "600",
            "--out",
            str(out),
            "--quiet",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        # killed once both files hold samples, however long the host takes to get there
        for tracksys in ("mtx1", "psmove1"):
            motion = out / "sub-01" / "motion" / f"sub-01_task-recording_tracksys-{tracksys}_run-1_motion.tsv"
            _wait_for_samples(motion, 101, 300.0)  # the header line and 100 samples
    finally:
        process.send_signal(signal.SIGKILL)
        process.wait()
    assert process.returncode == -signal.SIGKILL
    for tracksys in ("mtx1", "psmove1"):
        path = out / "sub-01" / "motion" / f"sub-01_task-recording_tracksys-{tracksys}_run-1_motion.tsv"
        recording = read_recording(path)  # readable as it is, up to the last flush
        assert recording.n_samples >= 100
        assert recording.meta["limbkit"]["acquisition"]["complete"] is False
    actions = repair(out)
    closed = [a for a in actions if "closed at its last complete sample" in a.what]
    assert len(closed) == 2
    for tracksys in ("mtx1", "psmove1"):
        path = out / "sub-01" / "motion" / f"sub-01_task-recording_tracksys-{tracksys}_run-1_motion.tsv"
        repaired = read_recording(path)
        assert repaired.meta["limbkit"]["acquisition"]["complete"] is True
        assert list(repaired.events["trial_type"]).count("recording_interrupted") == 1
        # every row whole, to the end: nothing half-written
        assert not repaired.samples.isna().to_numpy().any()
        counters = repaired.samples[f"{tracksys}_counter"].to_numpy()
        if tracksys == "psmove1":  # its twin loses nothing: two samples per report, reports consecutive
            assert np.all(np.isin(np.diff(counters) % 16, (0, 1)))
        else:  # in order; a gap only where the twin dropped samples while the host did not read
            assert np.all(np.diff(counters) >= 1)
    for capture in (out / "sourcedata").rglob("*.lkcap"):
        assert read_capture(capture).truncated_bytes == 0  # repair removed any cut record


def _channels_without_counter(path):
    table = pd.read_csv(path, sep="\t", dtype=str)
    table = table[~table["name"].str.endswith("_counter")]
    return table.drop(columns=["name", "tracked_point"]).reset_index(drop=True)


def test_three_devices_at_once_give_the_simulated_datasets_channels_and_the_sims_values(tmp_path):
    result = record(["sim-mtx", "sim-psmove", "sim-wiimote"], 3.0, tmp_path, task="bench")
    assert result.ok()
    rates = {"mtx1": 100.0, "psmove1": 60.0, "wiimote1": 100.0}
    for run in result.runs:
        recording = read_recording(run.writer.motion_path)
        assert recording.meta["SamplingFrequency"] == rates[run.tracksys], run.tracksys
        # every sample each twin sent is recorded, or fell before the start or after the end
        if run.tracksys == "mtx1":
            _account_for_every_frame_sent(run, recording, "mtx1", _mtx_sent(run.device.twin))
        else:
            _account_for_every_sample_sent(run, recording)
        assert recording.time[0] >= 0.0 and recording.time[-1] < 3.0
        assert recording.meta["limbkit"]["synthetic"] is True
        kind = run.tracksys[:-1]
        simulated = next(RAW.glob(f"*task-sixpos_tracksys-{kind}1_channels.tsv"))
        assert _channels_without_counter(run.writer.motion_path.with_name(run.writer.stem + "_channels.tsv")).equals(
            _channels_without_counter(simulated)
        ), run.tracksys
    # the raw-count devices: each recorded sample equals a sample of the simulated session the twin plays
    for run in result.runs[1:]:
        recording = read_recording(run.writer.motion_path)
        kind = run.tracksys[:-1]
        source = twin_recording(kind)
        columns = [c for c in recording.samples.columns if not c.endswith("_counter") and "_mag_" not in c]
        rows = recording.samples[columns].to_numpy()
        offset = next(
            i
            for i in range(source.n_samples)
            if np.array_equal(
                np.concatenate(
                    [np.asarray(sample_at(source, i)[k]) for k in ("acc", "gyr", "flag") if k in sample_at(source, i)]
                ),
                rows[0],
            )
        )
        for j in (1, len(rows) // 2, len(rows) - 1):
            expected = sample_at(source, offset + j)
            expected_row = np.concatenate([np.asarray(expected[k]) for k in ("acc", "gyr", "flag") if k in expected])
            assert np.array_equal(expected_row, rows[j]), (run.tracksys, j)
    assert not validate_dataset(tmp_path, bids_validator=False).errors


def test_a_recorded_capture_replays_into_the_same_samples(tmp_path):
    from limbkit.devices.errors import DeviceDisconnected
    from limbkit.devices.psmove_reader import PSMoveReader
    from limbkit.devices.transport import ReplayTransport

    first = record(["sim-psmove"], 1.5, tmp_path / "a").runs[0]
    original = read_recording(first.writer.motion_path)
    # played in real time until the capture ends, which ends the recording (the duration only bounds it)
    again = record([f"replay:{first.capture_path}"], 600.0, tmp_path / "b").runs[0]
    replayed = read_recording(again.writer.motion_path)
    assert again.disconnected and "end of capture" in again.disconnected
    # every report the device sent, decoded from the capture at once: what the twin put on the wire
    reader = PSMoveReader(ReplayTransport(first.capture_path, speed=None))
    reader.configure()
    captured = []
    with pytest.raises(DeviceDisconnected, match="end of capture"):
        for _ in range(100_000):
            captured += reader.poll(0.0)
    rows = [tuple(v for spec in reader.channels() for v in sample.values[spec.key]) for sample in captured]
    assert rows == _sent_rows(first)
    # both recordings are runs of those samples: each begins after the ones its reader got before its start,
    # and the replay, which played to the end, holds all the rest (including what came after the first
    # recording's end)
    assert [tuple(r) for r in original.samples.to_numpy().tolist()] == rows[
        first.samples_before_start : first.samples_before_start + original.n_samples
    ]
    assert [tuple(r) for r in replayed.samples[list(original.samples.columns)].to_numpy().tolist()] == rows[
        again.samples_before_start :
    ]
    info = json.loads(again.writer.motion_path.with_name(again.writer.stem + "_motion.json").read_text())
    assert info["limbkit"]["device"] == "psmove"
    # a replay of a twin's capture is still simulated data, with the simulation that made it
    assert info["limbkit"]["synthetic"] is True
    assert info["limbkit"]["generator"] == "limbkit.sim" and info["limbkit"]["twin"] == "sim-psmove"
    assert "SIMULATED" in info["TaskDescription"]


def test_a_ps_move_over_bluetooth_without_its_calibration_says_how_to_record_anyway(tmp_path):
    from limbkit.devices.errors import DeviceProtocolError
    from limbkit.devices.psmove_reader import PSMoveReader
    from limbkit.devices.recorder import OpenDevice, RecordError
    from limbkit.devices.twins.psmove import PSMoveTwin

    twin = PSMoveTwin(bus="bluetooth", realtime=True)
    device = OpenDevice(PSMoveReader(twin), "psmove", True, "twin over Bluetooth", twin.close, twin)
    with pytest.raises(RecordError, match="psmove:calibration=none") as error:
        record([device], 1.0, tmp_path)
    assert isinstance(error.value.__cause__, DeviceProtocolError)
    assert "must be read once over USB" in str(error.value)
    assert not list((tmp_path / "sub-01" / "motion").glob("*_motion.tsv"))  # nothing half-written
    # recording raw counts without the calibration is the user's explicit choice
    raw = OpenDevice(PSMoveReader(PSMoveTwin(bus="bluetooth"), require_calibration=False), "psmove", True, "bt")
    stop = threading.Event()

    def stop_once_samples_are_in(runs):
        if runs[0].writer is not None and runs[0].writer.recent:
            stop.set()

    result = record([raw], 120.0, tmp_path, stop=stop, on_update=stop_once_samples_are_in)
    assert result.ok()
    meta = read_recording(result.runs[0].writer.motion_path).meta
    assert meta["limbkit"]["device_info"]["calibration_blob"] is None


def test_an_mtx_whose_serial_line_goes_dead_is_marked_while_the_ps_move_records_on(tmp_path):
    result = record(["sim-mtx:disconnect=1.5", "sim-psmove"], 3.0, tmp_path)
    mtx, move = result.runs
    assert mtx.disconnected and "read failed" in mtx.disconnected
    assert move.disconnected is None
    mtx_rec, move_rec = read_recording(mtx.writer.motion_path), read_recording(move.writer.motion_path)
    # the PS Move records on: a run of what its twin sent, up to the end
    _account_for_every_sample_sent(move, move_rec)
    # the MTx streamed for 1.5 s of its clock (at most 150 counter values at 100 Hz, sent or dropped): every
    # frame sent is recorded, received before the start, or after the last recorded (on its way when the line
    # went dead); gaps in between are reported
    twin = mtx.device.twin
    assert len(twin.sent) > 0 and len(twin.sent) + twin.dropped <= 150
    _account_for_every_frame_sent(mtx, mtx_rec, "mtx1", _mtx_sent(twin))
    gap = mtx_rec.events[mtx_rec.events["trial_type"] == "device_disconnected"]
    assert len(gap) == 1
    # the gap runs from the MTx's last sample to the end of the recording, when the PS Move stopped
    assert gap["onset"].iloc[0] == pytest.approx(mtx_rec.time[-1], abs=1e-5)
    assert gap["onset"].iloc[0] + gap["duration"].iloc[0] == pytest.approx(3.0, abs=1e-5)
    assert move_rec.time[-1] < 3.0


def test_four_mtx_behind_an_xbus_master_make_one_recording_with_four_tracked_points(tmp_path):
    result = record(["sim-xbus:mts=4"], 2.0, tmp_path, task="goniometer")
    run = result.runs[0]
    assert run.tracksys == "xbus1" and result.ok()
    recording = read_recording(run.writer.motion_path)
    assert recording.tracked_points() == ["mtx1", "mtx2", "mtx3", "mtx4", "xbus1"]
    twin = run.device.twin
    # every master message the twin sent is recorded, or fell before the start or after the end
    _account_for_every_frame_sent(
        run,
        recording,
        "xbus1",
        [(counter, tuple(v for m in mts for v in _mtx_values(m))) for counter, mts in twin.sent],
    )
    sent = {counter: mts for counter, mts in twin.sent}
    received = recording.samples
    for i in range(1, 5):  # every MT's every value is the float32 the twin sent
        ori = received[[f"mtx{i}_ori_{c}" for c in "wxyz"]].to_numpy()
        acc = received[[f"mtx{i}_acc_{c}" for c in "xyz"]].to_numpy()
        expected = [sent[int(c)][i - 1] for c in received["xbus1_counter"]]
        assert np.array_equal(ori, np.array([m.quaternion for m in expected]))
        assert np.array_equal(acc, np.array([m.acc_mps2 for m in expected]))
    meta = recording.meta
    assert meta["ManufacturersModelName"].startswith("Xbus Master with 4 MTx")
    assert len(meta["limbkit"]["device_info"]["mt_device_ids"]) == 4
    assert not validate_dataset(tmp_path, bids_validator=False).errors
