"""limbkit process: functional sensor-to-segment alignment and the per-task measures (transfers) of the nine-hole
peg task, against the twin's truth (data/calibrated, data/raw: ``make data``).

The truth recording is read here only to score: the true flexion axis in each sensor's frame (the mounting in the
truth sidecar), the true elbow flexion, and the transfers of the true wrist path found the same way
(:func:`limbkit.tasks.segment_transfers` on the truth's wrist positions, as notebook 06 does). The segment lengths
given to the pipeline are the twin's (what a user measures with a tape).
"""

from __future__ import annotations

import numpy as np
import pytest
from test_pipeline import CALIBRATED, PLACEMENTS, _copy_sessions, _rms_against_truth

from limbkit import frames, kinematics, tasks
from limbkit.bids import find_bids_validator
from limbkit.cli import main
from limbkit.pipeline import PipelineError, process
from limbkit.recording import read_recording, validate_dataset

STRAP_ERROR = dict(
    PLACEMENTS,
    mtx2="forearm,x=proximal,z=lateral",  # really z=anterior: 90 deg about the forearm
    psmove2="forearm,x=proximal,z=anterior",
)  # really z=lateral: 90 deg about the forearm
PEG = "sub-bench_task-ninePeg_tracksys-X"
CHAINS = {"mtxjoints": ("mtx1", "mtx2"), "psmovejoints": ("psmove1", "psmove2")}


def _truth(source):
    return read_recording(source / "sub-bench" / "motion" / "sub-bench_task-ninePeg_tracksys-truth_motion.tsv")


def _lengths(truth) -> dict:
    arm = truth.meta["limbkit"]["arm"]
    return {"upperarm": arm["upper_arm_m"], "forearm": arm["forearm_m"]}


@pytest.fixture(scope="module")
def peg(tmp_path_factory):
    root = tmp_path_factory.mktemp("tasks")
    source = _copy_sessions(CALIBRATED, root / "in", ["*task-ninePeg_*"])
    lengths = _lengths(_truth(source))
    outs = {}
    for name, alignment in (("pose", "pose"), ("functional", "functional")):
        outs[name] = root / name
        report = process(
            source,
            outs[name],
            placements=STRAP_ERROR,
            jobs=2,
            progress=False,
            alignment=alignment,
            segment_lengths=lengths,
        )
        assert report.ok, report.format()
    return source, outs


def _joints(out, chain):
    return read_recording(out / "sub-bench" / "motion" / f"sub-bench_task-ninePeg_tracksys-{chain}_motion.tsv")


def _angle_deg(a, b) -> float:
    return float(np.degrees(np.arccos(np.clip(np.dot(a, b) / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0))))


@pytest.mark.slow
def test_functional_alignment_finds_the_flexion_axis_despite_the_strap_error(peg):
    source, outs = peg
    mounts = _truth(source).meta["limbkit"]["mounts"]
    lines = []
    for chain, (upper, fore) in CHAINS.items():
        block = _joints(outs["functional"], chain).meta["limbkit"]["alignment"]
        fit = block["functional_alignment"]
        assert block["method"].startswith("functional") and fit["used"] and fit["excited"]
        errors = []
        for tracksys, key in ((upper, "axis_upperarm_sensor"), (fore, "axis_forearm_sensor_reference")):
            true_axis = frames.rotate_to_global(
                frames.quat_conjugate(mounts[tracksys]["q_segment_sensor_wxyz"]), kinematics.FLEXION_AXIS_SEGMENT
            )
            errors.append(_angle_deg(fit[key], true_axis))
        lines.append(
            f"{chain}: flexion axis error upper arm {errors[0]:.2f} deg, forearm {errors[1]:.2f} deg, "
            f"hinge fraction {fit['hinge_fraction']:.4f}, flexion range {fit['flexion_range_deg']:.1f} deg"
        )
        assert max(errors) <= 2.0, lines[-1]
    print("\n".join(lines))


@pytest.mark.slow
def test_functional_alignment_keeps_the_elbow_flexion_within_3_deg(peg):
    source, outs = peg
    rms = {(mode, chain): _rms_against_truth(outs[mode], source, PEG, chain) for mode in outs for chain in CHAINS}
    print(
        "ninePeg with a 90 deg strap error about each forearm: RMS shoulder elevation / elbow flexion (deg): "
        + ", ".join(f"{mode} {chain} {e:.2f} / {f:.2f}" for (mode, chain), (e, f) in rms.items())
    )
    for chain in CHAINS:
        assert max(rms[("functional", chain)]) <= 3.0
        # The control: the static pose takes the trunk heading from the nominal straps and cannot see the error.
        assert rms[("pose", chain)][1] > 3.0
        heading = _joints(outs["pose"], chain).meta["limbkit"]["alignment"]["heading_spread_deg"]
        assert heading > 45.0  # the only trace of the strap error in pose mode


@pytest.mark.slow
def test_nine_peg_transfers_agree_with_the_truth(peg):
    source, outs = peg
    truth = _truth(source)
    true = tasks.segment_transfers(truth.vectors("wrist", "pos"), truth.fs_hz, lowpass_hz=None)
    assert len(true) == 19  # reach, 9 transfers, 8 returns, retraction (notebook 06)
    for chain in CHAINS:
        angles = _joints(outs["functional"], chain)
        events = angles.events[angles.events.trial_type == "transfer"]
        measures = angles.meta["limbkit"]["task_measures"]
        assert measures["status"] == "computed" and measures["transfers"] == len(events) == 19
        times = events.movement_time_s.to_numpy(dtype=float)
        error = times - true.movement_time_s
        offset = truth.meta["limbkit"]["mounts"][CHAINS[chain][0]]["clock_start_offset_s"]
        onset_error = events.onset.to_numpy(dtype=float) + offset - true.start_s - truth.time[0]
        inner = slice(1, 18)  # the 9 peg transfers and 8 returns, between pauses at the table
        print(
            f"{chain}: 19 transfers; movement time error mean {error.mean():+.3f} s, max |error| "
            f"{np.abs(error[inner]).max():.3f} s over the 17 at the table, reach {error[0]:+.3f} s, retraction "
            f"{error[-1]:+.3f} s; onset error max |{np.abs(onset_error).max():.3f}| s"
        )
        assert np.abs(error[inner]).max() <= 0.1
        # The reach from the hanging arm and the retraction to it: the largest rotations of the task, after
        # which the estimated wrist settles more slowly than the true one (MTx reach ends 0.12 s late).
        assert np.abs(error).max() <= 0.15
        assert np.abs(onset_error).max() <= 0.15
        assert np.all(np.isfinite(events.sparc.to_numpy(dtype=float)))
        assert np.all(np.isfinite(events.ldlj.to_numpy(dtype=float)))
    html = (outs["functional"] / "reports" / "sub-bench_task-ninePeg.html").read_text()
    assert "Task measures" in html and "19 transfers" in html


@pytest.mark.slow
def test_elbow_still_session_is_refused_or_falls_back(tmp_path):
    """abductionHealthy keeps the elbow extended: nothing excites the flexion axis."""
    source = _copy_sessions(CALIBRATED, tmp_path / "in", ["*task-abductionHealthy_*run-1_*"], tracksys=("mtx1", "mtx2"))
    refused = process(
        source, tmp_path / "functional", placements=PLACEMENTS, jobs=1, progress=False, alignment="functional"
    )
    (items,) = refused.left_out.values()
    assert any(
        "sub-bench_task-abductionHealthy_run-1 mtxjoints (mtx1 upper arm, mtx2 forearm)" in item
        and "does not excite the elbow flexion axis" in item
        for item in items
    ), items
    assert not list((tmp_path / "functional").rglob("*mtxjoints*"))
    auto = process(source, tmp_path / "auto", placements=PLACEMENTS, jobs=1, progress=False, alignment="auto")
    assert auto.ok
    angles = read_recording(
        tmp_path
        / "auto"
        / "sub-bench"
        / "motion"
        / "sub-bench_task-abductionHealthy_tracksys-mtxjoints_run-1_motion.tsv"
    )
    block = angles.meta["limbkit"]["alignment"]
    assert block["method"].startswith("static reference pose") and block["requested"] == "auto"
    assert (
        block["functional_alignment"]["used"] is False
        and "static reference pose used" in block["functional_alignment"]["note"]
    )
    process(source, tmp_path / "pose", placements=PLACEMENTS, jobs=1, progress=False)
    name = "sub-bench/motion/sub-bench_task-abductionHealthy_tracksys-mtxjoints_run-1_motion.tsv"
    assert (tmp_path / "auto" / name).read_bytes() == (tmp_path / "pose" / name).read_bytes()  # same angles
    assert "task_measures" not in angles.meta["limbkit"]  # not a peg or bag task


@pytest.mark.slow
def test_peg_without_segment_lengths_says_why(tmp_path):
    source = _copy_sessions(CALIBRATED, tmp_path / "in", ["*task-ninePeg_*"], tracksys=("mtx1", "mtx2"))
    report = process(source, tmp_path / "out", placements=PLACEMENTS, jobs=1, progress=False)
    assert report.ok
    angles = _joints(tmp_path / "out", "mtxjoints")
    measures = angles.meta["limbkit"]["task_measures"]
    assert measures["status"] == "left out" and "segment lengths" in measures["reason"]
    assert not (angles.events.trial_type == "transfer").any() and "transfer" not in angles.events.columns
    assert "Transfers left out" in (tmp_path / "out" / "reports" / "sub-bench_task-ninePeg.html").read_text()


def test_bad_alignment_and_lengths_are_named(tmp_path):
    (tmp_path / "ds").mkdir()
    (tmp_path / "ds" / "dataset_description.json").write_text('{"Name": "x", "BIDSVersion": "1.11.1"}')
    with pytest.raises(PipelineError, match="unknown alignment 'hinge'.*functional"):
        process(tmp_path / "ds", tmp_path / "out", alignment="hinge", progress=False)
    with pytest.raises(PipelineError, match=r"segment_lengths: no length for the forearm"):
        process(tmp_path / "ds", tmp_path / "out", segment_lengths={"upperarm": 0.3}, progress=False)
    with pytest.raises(PipelineError, match=r"segment_lengths\['forearm'\]: 25.0 m is not a plausible"):
        process(tmp_path / "ds", tmp_path / "out", segment_lengths={"upperarm": 0.3, "forearm": 25.0}, progress=False)


def test_cli_alignment_and_lengths(tmp_path, capsys):
    (tmp_path / "ds").mkdir()
    (tmp_path / "ds" / "dataset_description.json").write_text('{"Name": "x", "BIDSVersion": "1.11.1"}')
    assert main(["process", str(tmp_path / "ds"), "--out", str(tmp_path / "o"), "--upper-arm-m", "0.3", "--quiet"]) == 2
    assert "--upper-arm-m and --forearm-m go together" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["process", str(tmp_path / "ds"), "--out", str(tmp_path / "o"), "--alignment", "hinge"])
    assert "invalid choice: 'hinge'" in capsys.readouterr().err
    assert (
        main(
            [
                "process",
                str(tmp_path / "ds"),
                "--out",
                str(tmp_path / "o"),
                "--alignment",
                "auto",
                "--upper-arm-m",
                "0.3",
                "--forearm-m",
                "0.25",
                "--quiet",
            ]
        )
        == 2
    )
    assert "no recording" in capsys.readouterr().err  # the options got through to the dataset check


@pytest.mark.slow
def test_functional_derivative_with_transfers_is_valid_bids(peg):
    if find_bids_validator() is None:
        pytest.skip("bids-validator-deno is not installed")
    report = validate_dataset(peg[1]["functional"])
    assert not report.errors, report.format()
