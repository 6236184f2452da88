"""A user's session end to end, on device twins (SIMULATED data): record -> calibrate -> process -> joint angles.

The PS Move twin is strapped to the forearm and the MTx twin to the upper arm. Both are first recorded through
the guided six-position protocol, then through two arm tasks (a healthy shoulder abduction and an elbow
extension), exactly as a user would with ``limbkit record``. ``limbkit calibrate`` and ``limbkit process`` see only
the written dataset: nothing of the twins' truth (mounts, plans, drawn errors) is in it. The truth is asked of
the twins afterwards, in this process, at the times of the written joint-angle recordings, and the shoulder
elevation and elbow flexion must agree within 3 deg RMS (the issue's bound).

The recordings run in real time (about 2.5 minutes in all), so the module is marked slow; what the recorder
accepts depends on the data, never on the host's speed (its times are the recording's own time base).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from limbkit import cli
from limbkit.recording import read_recording

pytestmark = pytest.mark.slow

PLACEMENTS = ["psmove1=forearm,x=proximal,z=lateral", "mtx1=upperarm,x=proximal,z=lateral"]
TASK_S = {"abductionHealthy": 28.0, "elbowExtension": 28.0}  # task length + the twins' 1 s lead (the twins' docs)
RMS_BOUND_DEG = 3.0


@pytest.fixture(scope="module")
def user_study(tmp_path_factory):
    from limbkit.devices.guide import ProtocolGuide
    from limbkit.devices.recorder import record
    from limbkit.devices.twins.source import run_truth

    root = tmp_path_factory.mktemp("study")
    raw = root / "recorded"
    guide = ProtocolGuide("six-position", hold_s=3.0)
    six = record(["sim-psmove", "sim-mtx"], 200.0, raw, task="sixpos", protocol=guide)
    assert all(device.complete for device in guide.devices.values()), {t: d.missing() for t, d in guide.devices.items()}
    assert not any(run.disconnected for run in six.runs)
    truths = {}
    for task, duration in TASK_S.items():
        result = record(
            [f"sim-psmove:task={task},segment=forearm", f"sim-mtx:task={task},segment=upperarm"],
            duration,
            raw,
            task=task,
            placements=PLACEMENTS,
        )
        runs = {run.tracksys: run for run in result.runs}
        assert set(runs) == {"psmove1", "mtx1"}
        for run in runs.values():
            assert not run.disconnected, run.tracksys
            # Both cores saturated by other processes can make the twins' real-time streams lose reports (seen: 150
            # of 2,807 MTx frames with nine processes on two cores). How many is the host's speed, not limbkit's;
            # what limbkit owes is that every loss is counted (samples_missed events, gaps for `process`). The MTx's
            # 16-bit counter sees every lost frame, so recorded + missed frames must make up the task's duration.
            # A loss that would starve the angle check below (over 10 %) still fails here, with its figure.
            assert run.stats.missed <= 0.10 * max(run.stats.samples, 1), (run.tracksys, run.stats)
            if run.tracksys.startswith("mtx"):
                expected = duration * run.device.reader.rate_hz
                accounted = run.stats.samples + run.stats.missed
                assert abs(accounted - expected) <= 0.01 * expected, (run.tracksys, run.stats, expected)
        # The truth as a function of recording time (the same origin as every written `time` column).
        truths[task] = lambda times, run=runs["mtx1"], start=result.start_monotonic: run_truth(
            run, np.asarray(times, dtype=float), start
        )
    calibrated = root / "calibrated"
    assert cli.main(["calibrate", str(raw), "--out", str(calibrated), "--quiet"]) == 0
    processed = root / "processed"
    assert cli.main(["process", str(calibrated), "--out", str(processed), "--quiet"]) == 0
    return raw, calibrated, processed, truths


def _joints(processed, task):
    found = sorted(processed.glob(f"sub-01/motion/*task-{task}_*joints*_motion.tsv"))
    assert len(found) == 1, f"{task}: joint-angle recordings {found}"
    return read_recording(found[0])


def _rms(a, b):
    ok = np.isfinite(a) & np.isfinite(b)
    assert ok.mean() > 0.95, f"only {ok.mean():.0%} of the samples have both"
    return float(np.sqrt(np.mean((a[ok] - b[ok]) ** 2)))


MAX_LAG_S = 0.3


def _rms_after_lag(time_s, measured, truth_of, angle):
    """RMS error against the truth at the recorded times, and at the lag that minimises it.

    The recorder stamps samples when they arrive, so the written times trail the twins' by the transport's mean
    latency (a few ms idle, more on a loaded machine); the lag, like a clock offset between two systems, is not
    an error of the angle. It is found over +-0.3 s in 5 ms steps and reported with both figures.
    """
    at_zero = _rms(measured, getattr(truth_of(time_s), angle))
    lags = np.arange(-MAX_LAG_S, MAX_LAG_S + 1e-9, 0.005)
    errors = [_rms(measured, getattr(truth_of(time_s - lag), angle)) for lag in lags]
    best = int(np.argmin(errors))
    return at_zero, float(errors[best]), float(lags[best])


def test_nothing_of_the_truth_is_in_the_recorded_dataset(user_study):
    raw, _calibrated, _processed, _truths = user_study
    for path in raw.rglob("*.json"):
        own = (
            json.loads(path.read_text(encoding="utf-8")).get("limbkit", {})
            if path.name.endswith("_motion.json")
            else {}
        )
        assert own.get("synthetic") is True or not path.name.endswith("_motion.json"), path
        assert not ({"true_parameters", "mount", "mounts", "truth"} & set(own)), f"{path}: {sorted(own)}"
    assert not list(raw.rglob("*tracksys-truth*"))


def test_shoulder_elevation_within_three_degrees_of_the_truth(user_study):
    _raw, _calibrated, processed, truths = user_study
    joints = _joints(processed, "abductionHealthy")
    truth = truths["abductionHealthy"](joints.time)
    measured = joints.samples["shoulder_jntang_elevation"].to_numpy()
    at_zero, rms, lag = _rms_after_lag(joints.time, measured, truths["abductionHealthy"], "shoulder_elevation_deg")
    print(
        f"shoulder elevation RMS error against the twin's truth: {at_zero:.2f} deg at the recorded times, "
        f"{rms:.2f} deg with the samples {1e3 * lag:+.0f} ms later (MTx on the upper arm)"
    )
    assert rms <= RMS_BOUND_DEG and abs(lag) < MAX_LAG_S
    # The elbow stays nearly straight while the whole arm abducts: a 6D PS Move (no magnetometer calibration)
    # whose heading is arbitrary must not turn the forearm's abduction into flexion.
    rms_elbow = _rms(joints.samples["elbow_jntang_flexion"].to_numpy(), truth.elbow_flexion_deg)
    print(f"elbow flexion during the abduction: RMS error {rms_elbow:.2f} deg")
    assert rms_elbow <= RMS_BOUND_DEG
    # Two abductions to about the twin's 140 deg (each cycle's peak drawn from the seed): both repetitions found,
    # each peak near the truth's peak in that repetition.
    reps = joints.events[joints.events["trial_type"] == "repetition"]
    assert len(reps) == 2, reps
    for rep in reps.itertuples():
        inside = (joints.time >= rep.onset) & (joints.time <= rep.onset + rep.duration)
        true_peak = np.nanmax(truth.shoulder_elevation_deg[inside])
        assert abs(float(rep.peak_deg) - true_peak) < RMS_BOUND_DEG, (rep, true_peak)


def test_elbow_flexion_within_three_degrees_of_the_truth(user_study):
    _raw, _calibrated, processed, truths = user_study
    joints = _joints(processed, "elbowExtension")
    measured = joints.samples["elbow_jntang_flexion"].to_numpy()
    at_zero, rms, lag = _rms_after_lag(joints.time, measured, truths["elbowExtension"], "elbow_flexion_deg")
    print(
        f"elbow flexion RMS error against the twin's truth: {at_zero:.2f} deg at the recorded times, "
        f"{rms:.2f} deg with the samples {1e3 * lag:+.0f} ms later (PS Move on the forearm, MTx above)"
    )
    assert rms <= RMS_BOUND_DEG and abs(lag) < MAX_LAG_S


def test_the_derivatives_validate_with_no_bids_error(user_study):
    from limbkit.recording import validate_dataset

    _raw, calibrated, processed, _truths = user_study
    for folder in (calibrated, processed):
        report = validate_dataset(folder)
        assert not report.errors, report.format()


def test_the_session_report_shows_the_repetitions_and_flags(user_study):
    _raw, _calibrated, processed, _truths = user_study
    pages = {p.name: p.read_text(encoding="utf-8") for p in (processed / "reports").glob("*.html")}
    assert "index.html" in pages
    page = next(text for name, text in pages.items() if "abductionHealthy" in name)
    assert "SIMULATED" in page
    assert re.search(r"<img[^>]+data:image/png;base64,", page), "figures are embedded"
    assert "http://" not in page and "https://" not in page, "the report loads nothing from the network"
