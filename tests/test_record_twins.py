"""limbkit record end to end through the device twins (SIMULATED data), the acceptance runs of the issue.

* ``sim-mtx`` for 60 s at 100 Hz over a real pseudo-terminal read by pyserial: 6000 +- 1 samples whose values
  are the ones the twin put on the wire;
* with 1 % of the bytes corrupted, every frame that arrived intact is kept and the losses are reported;
* ``kill -9`` during a recording leaves a readable recording, which ``limbkit repair`` closes;
* three devices at once, each file with the channels of the simulated dataset of its kind; a capture replays.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from limbkit.devices.recorder import record, repair
from limbkit.devices.transport import read_capture
from limbkit.devices.twins.source import sample_at, twin_recording
from limbkit.recording import read_recording, validate_dataset

RAW = Path(__file__).resolve().parents[1] / "data" / "raw" / "sub-bench" / "motion"


def _mtx_values(sample):
    return (*sample.acc_mps2, *sample.gyr_rad_s, *sample.mag, *sample.quaternion)


def _recorded_by_counter(recording, tracksys):
    counters = recording.samples[f"{tracksys}_counter"].to_numpy()
    values = recording.samples.drop(columns=[f"{tracksys}_counter"]).to_numpy()
    return dict(zip(counters.tolist(), map(tuple, values.tolist())))


@pytest.mark.slow
def test_sixty_seconds_of_mtx_at_100_hz_are_6000_samples_equal_to_the_twins(tmp_path):
    result = record(["sim-mtx"], 60.0, tmp_path)
    run = result.runs[0]
    recording = read_recording(run.writer.motion_path)
    assert abs(recording.n_samples - 6000) <= 1
    assert recording.meta["SamplingFrequency"] == 100.0
    twin = run.device.twin
    sent = {counter: _mtx_values(sample) for counter, sample in twin.sent}
    recorded = _recorded_by_counter(recording, "mtx1")
    assert len(recorded) == recording.n_samples  # no counter twice
    # every recorded sample is, value for value, one the twin sent (float32 on the wire, exact in the file)
    assert all(recorded[c] == sent[c] for c in recorded)
    counters = recording.samples["mtx1_counter"].to_numpy()
    assert np.all(np.diff(counters) == 1)  # consecutive: nothing lost in 60 s
    assert run.stats.missed == 0 and run.stats.corrupt == 0
    # host receive times: 60 s of them, at the device's rate
    assert recording.time[-1] - recording.time[0] == pytest.approx(60.0, abs=0.1)
    assert recording.meta["SamplingFrequencyEffective"] == pytest.approx(100.0, rel=0.005)
    assert recording.meta["limbkit"]["synthetic"] is True
    assert "SIMULATED" in recording.meta["TaskDescription"]
    # sourcedata: every byte received, and they decode to the same frames
    capture = read_capture(run.capture_path)
    assert capture.device == "mtx" and capture.truncated_bytes == 0
    from limbkit.devices import xsens

    frames, _ = xsens.split_frames(capture.received())
    assert sum(f.mid == xsens.MID.MTDATA for f in frames) >= recording.n_samples


@pytest.mark.slow
def test_one_percent_corrupted_bytes_keep_every_intact_frame_and_report_the_rest(tmp_path):
    result = record(["sim-mtx:corrupt=0.01"], 8.0, tmp_path)
    run = result.runs[0]
    twin = run.device.twin
    recording = read_recording(run.writer.motion_path)
    recorded = _recorded_by_counter(recording, "mtx1")
    counters = recording.samples["mtx1_counter"].to_numpy()
    window = range(int(counters[0]), int(counters[-1]) + 1)
    intact = [c for c in window if c not in twin.corrupted]
    assert len(intact) > 0.4 * len(window)  # about 0.99**59 of the 59-byte frames arrive untouched
    assert all(c in recorded for c in intact), "a frame that arrived intact was dropped"
    sent = {counter: _mtx_values(sample) for counter, sample in twin.sent}
    assert all(recorded[c] == sent[c] for c in recorded)  # nothing corrupted got through as data
    acquisition = recording.meta["limbkit"]["acquisition"]
    lost = len(window) - len(recorded)
    assert lost > 0
    assert acquisition["missed_samples"] >= lost  # the counter accounts for every frame lost in the window
    assert acquisition["corrupt_frames"] + acquisition["skipped_bytes"] > 0
    gaps = recording.events[recording.events["trial_type"] == "samples_missed"]
    assert gaps["missed"].astype(int).sum() == lost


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
    process = subprocess.Popen([sys.executable, "-m", "limbkit.cli", "record", "--device", "sim-mtx", "--device",
                                "sim-psmove", "--duration", "60", "--out", str(out), "--quiet"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        motion = out / "sub-01" / "motion" / "sub-01_task-recording_tracksys-mtx1_run-1_motion.tsv"
        _wait_for_samples(motion, 300, 60.0)
        time.sleep(0.3)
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
        counters = repaired.samples[f"{tracksys}_counter"].to_numpy()
        step = 16 if tracksys == "psmove1" else 65536
        assert np.all(np.isin(np.diff(counters) % step, (0, 1)))  # contiguous to the end: nothing half-written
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
        assert abs(recording.n_samples - 3.0 * rates[run.tracksys]) <= 2, run.tracksys
        assert recording.meta["limbkit"]["synthetic"] is True
        kind = run.tracksys[:-1]
        simulated = next(RAW.glob(f"*task-sixpos_tracksys-{kind}1_channels.tsv"))
        assert _channels_without_counter(run.writer.motion_path.with_name(
            run.writer.stem + "_channels.tsv")).equals(_channels_without_counter(simulated)), run.tracksys
    # the raw-count devices: each recorded sample equals a sample of the simulated session the twin plays
    for run in result.runs[1:]:
        recording = read_recording(run.writer.motion_path)
        kind = run.tracksys[:-1]
        source = twin_recording(kind)
        columns = [c for c in recording.samples.columns if not c.endswith("_counter") and "_mag_" not in c]
        rows = recording.samples[columns].to_numpy()
        offset = next(i for i in range(source.n_samples) if np.array_equal(
            np.concatenate([np.asarray(sample_at(source, i)[k]) for k in ("acc", "gyr", "flag")
                            if k in sample_at(source, i)]), rows[0]))
        for j in (1, len(rows) // 2, len(rows) - 1):
            expected = sample_at(source, offset + j)
            expected_row = np.concatenate([np.asarray(expected[k]) for k in ("acc", "gyr", "flag") if k in expected])
            assert np.array_equal(expected_row, rows[j]), (run.tracksys, j)
    assert not validate_dataset(tmp_path, bids_validator=False).errors


def test_a_recorded_capture_replays_into_the_same_samples(tmp_path):
    first = record(["sim-psmove"], 1.5, tmp_path / "a").runs[0]
    original = read_recording(first.writer.motion_path)
    again = record([f"replay:{first.capture_path}"], 5.0, tmp_path / "b").runs[0]
    replayed = read_recording(again.writer.motion_path)
    assert again.disconnected and "end of capture" in again.disconnected
    # the replay holds every report the device sent, including those before the first recording started
    columns = list(original.samples.columns)
    replayed_rows = {tuple(r) for r in replayed.samples[columns].to_numpy().tolist()}
    assert all(tuple(r) in replayed_rows for r in original.samples.to_numpy().tolist())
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
    result = record([raw], 0.5, tmp_path)
    assert result.ok()
    meta = read_recording(result.runs[0].writer.motion_path).meta
    assert meta["limbkit"]["device_info"]["calibration_blob"] is None


def test_an_mtx_whose_serial_line_goes_dead_is_marked_while_the_ps_move_records_on(tmp_path):
    result = record(["sim-mtx:disconnect=1.5", "sim-psmove"], 3.0, tmp_path)
    mtx, move = result.runs
    assert mtx.disconnected and "read failed" in mtx.disconnected
    assert move.disconnected is None
    mtx_rec, move_rec = read_recording(mtx.writer.motion_path), read_recording(move.writer.motion_path)
    assert abs(move_rec.n_samples - 180) <= 2
    assert 0 < mtx_rec.n_samples < 160
    gap = mtx_rec.events[mtx_rec.events["trial_type"] == "device_disconnected"]
    assert len(gap) == 1
    assert gap["onset"].iloc[0] + gap["duration"].iloc[0] == pytest.approx(3.0, abs=0.1)
    assert np.all(np.diff(mtx_rec.samples["mtx1_counter"].to_numpy()) == 1)  # intact up to the end


def test_four_mtx_behind_an_xbus_master_make_one_recording_with_four_tracked_points(tmp_path):
    result = record(["sim-xbus:mts=4"], 2.0, tmp_path, task="goniometer")
    run = result.runs[0]
    assert run.tracksys == "xbus1" and result.ok()
    recording = read_recording(run.writer.motion_path)
    assert recording.tracked_points() == ["mtx1", "mtx2", "mtx3", "mtx4", "xbus1"]
    assert abs(recording.n_samples - 200) <= 1
    twin = run.device.twin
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
