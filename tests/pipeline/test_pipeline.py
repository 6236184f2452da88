"""limbkit process (limbkit.pipeline): joint angles against the twin's truth, BIDS validity, reruns, bad input,
and the same files from a local pool and a Dask cluster.

The data are the simulated (synthetic) twin sessions of ``data/raw`` / ``data/calibrated`` (``make data``); a few
sessions are copied into a temporary dataset. The truth recording is never given to the pipeline's results: the
test reads it on its own to score them.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from limbkit import frames, kinematics, sync
from limbkit.pipeline import PipelineError, process
from limbkit.recording import read_recording

REPO = Path(__file__).resolve().parents[2]
RAW = REPO / "data" / "raw"
CALIBRATED = REPO / "data" / "calibrated"
PLACEMENTS = {
    "psmove1": "upperarm",
    "psmove2": "forearm",
    "mtx1": "upperarm",
    "mtx2": "forearm,x=proximal,z=anterior",
}  # how the twin strapped them (the protocol, not its truth)


def _copy_sessions(source: Path, target: Path, patterns: list[str], *, tracksys: tuple[str, ...] | None = None) -> Path:
    """A small BIDS dataset with the files of ``source`` whose names match ``patterns``."""
    files = [p for pattern in patterns for p in sorted((source / "sub-bench" / "motion").glob(pattern))]
    if tracksys is not None:
        files = [p for p in files if any(f"_tracksys-{t}_" in p.name for t in tracksys)]
    if not any(p.name.endswith("_motion.tsv") for p in files):
        pytest.skip(f"{source} has no recordings matching {patterns}: run `make data`")
    (target / "sub-bench" / "motion").mkdir(parents=True)
    for name in ("dataset_description.json", "README.md", "participants.tsv", "participants.json"):
        shutil.copyfile(source / name, target / name)
    if (source / "calibration").is_dir():
        shutil.copytree(source / "calibration", target / "calibration")
    for path in files:
        shutil.copyfile(path, target / "sub-bench" / "motion" / path.name)
    names = {f"motion/{p.name}" for p in files if p.name.endswith("_motion.tsv")}
    lines = (source / "sub-bench" / "sub-bench_scans.tsv").read_text().splitlines()
    kept = [lines[0]] + [line for line in lines[1:] if line.split("\t")[0] in names]
    (target / "sub-bench" / "sub-bench_scans.tsv").write_text("\n".join(kept) + "\n")
    return target


@pytest.fixture(scope="module")
def calibrated_dataset(tmp_path_factory):
    return _copy_sessions(
        CALIBRATED, tmp_path_factory.mktemp("pipeline") / "in", ["*task-abductionHealthy_*run-1_*", "*task-ninePeg_*"]
    )


@pytest.fixture(scope="module")
def processed(calibrated_dataset, tmp_path_factory):
    out = tmp_path_factory.mktemp("pipeline") / "out"
    report = process(calibrated_dataset, out, placements=PLACEMENTS, jobs=2, progress=False)
    return out, report


def _true_angles(truth, time_true_s):
    """The twin's ISB angles at the given true times, from its segment orientations and trunk orientation."""
    q_gt = np.array(truth.meta["limbkit"]["arm"]["q_global_trunk_wxyz"])

    def in_trunk(segment):
        q = frames.quat_multiply(frames.quat_conjugate(q_gt), truth.vectors(segment, "ori"))
        return sync.resample_quaternions(truth.time, q, time_true_s)

    upper, fore = in_trunk("upperarm"), in_trunk("forearm")
    inside = np.isfinite(upper[:, 0])
    elevation = np.full(len(time_true_s), np.nan)
    flexion = np.full(len(time_true_s), np.nan)
    elevation[inside] = kinematics.shoulder_angles(upper[inside]).elevation_rad
    flexion[inside] = kinematics.elbow_angles(upper[inside], fore[inside]).flexion_rad
    return np.degrees(elevation), np.degrees(flexion)


def _rms_against_truth(out: Path, source: Path, stem: str, chain: str) -> tuple[float, float]:
    folder = out / "sub-bench" / "motion"
    angles = read_recording(folder / f"{stem.replace('_tracksys-X', f'_tracksys-{chain}')}_motion.tsv")
    truth = read_recording(
        source / "sub-bench" / "motion" / f"{stem.replace('_tracksys-X', '_tracksys-truth')}_motion.tsv"
    )
    upper = angles.meta["limbkit"]["sensors"]["upperarm"]["tracksys"]
    offset = truth.meta["limbkit"]["mounts"][upper]["clock_start_offset_s"]  # device clock -> true clock
    true_elevation, true_flexion = _true_angles(truth, angles.time + offset)
    errors = []
    for name, true in (("shoulder_jntang_elevation", true_elevation), ("elbow_jntang_flexion", true_flexion)):
        measured = angles.samples[name].to_numpy()
        both = np.isfinite(measured) & np.isfinite(true)
        assert both.mean() > 0.95, f"{chain} {name}: only {both.mean():.0%} of the samples compared"
        errors.append(float(np.sqrt(np.mean((measured[both] - true[both]) ** 2))))
    return errors[0], errors[1]


@pytest.mark.slow
@pytest.mark.parametrize(
    "stem", ["sub-bench_task-abductionHealthy_tracksys-X_run-1", "sub-bench_task-ninePeg_tracksys-X"]
)
def test_joint_angles_agree_with_the_twin_truth(processed, calibrated_dataset, stem):
    out, report = processed
    assert report.ok, report.format()
    rms = {chain: _rms_against_truth(out, calibrated_dataset, stem, chain) for chain in ("mtxjoints", "psmovejoints")}
    print(
        f"{stem}: RMS shoulder elevation / elbow flexion (deg): "
        + ", ".join(f"{c} {e:.2f} / {f:.2f}" for c, (e, f) in rms.items())
    )
    assert max(rms["mtxjoints"]) <= 3.0
    assert max(rms["psmovejoints"]) <= 3.0


@pytest.mark.slow
def test_repetitions_of_the_abduction(processed, calibrated_dataset):
    """Two abduction cycles to about 140 deg (the twin's protocol, in its sidecar's TaskDescription; each cycle's
    peak drawn from the seed): each repetition's peak within 3 deg of the truth's peak in that repetition."""
    out, _ = processed
    angles = read_recording(
        out / "sub-bench" / "motion" / "sub-bench_task-abductionHealthy_tracksys-mtxjoints_run-1_motion.tsv"
    )
    events = angles.events
    reps = events[events.trial_type == "repetition"]
    assert len(reps) == 2
    truth = read_recording(
        calibrated_dataset / "sub-bench" / "motion" / "sub-bench_task-abductionHealthy_tracksys-truth_run-1_motion.tsv"
    )
    upper = angles.meta["limbkit"]["sensors"]["upperarm"]["tracksys"]
    offset = truth.meta["limbkit"]["mounts"][upper]["clock_start_offset_s"]  # device clock -> true clock
    true_elevation, _ = _true_angles(truth, angles.time + offset)
    for rep in reps.itertuples():
        inside = (angles.time >= rep.onset) & (angles.time <= rep.onset + rep.duration)
        assert abs(float(rep.peak_deg) - np.nanmax(true_elevation[inside])) < 3.0, rep
    assert np.all(np.isfinite(reps.sparc.to_numpy(dtype=float)))
    assert (events.trial_type == "reference_pose").sum() == 1


@pytest.mark.slow
def test_derivative_is_valid_bids(processed):
    from limbkit.bids import find_bids_validator
    from limbkit.recording import validate_dataset

    if find_bids_validator() is None:
        pytest.skip("bids-validator-deno is not installed")
    out, _ = processed
    report = validate_dataset(out)
    assert not report.errors, report.format()


@pytest.mark.slow
def test_outputs_are_complete_and_labelled(processed):
    out, report = processed
    assert sorted(report.processed) == ["sub-bench_task-abductionHealthy_run-1", "sub-bench_task-ninePeg"]
    angles = read_recording(out / "sub-bench" / "motion" / "sub-bench_task-ninePeg_tracksys-psmovejoints_motion.tsv")
    jntang = angles.channels[angles.channels.type == "JNTANG"]
    assert set(jntang.units) == {"deg"}
    assert len(jntang) == 6 and all(d != "n/a" for d in jntang.description)
    own = angles.meta["limbkit"]
    assert own["synthetic"] is True and own["estimator"] == "limbkit"
    assert own["calibration_ids"]["psmove1"].startswith("simulatedpsmove1")
    assert own["alignment"]["method"].startswith("static reference pose")
    html = (out / "reports" / "sub-bench_task-ninePeg.html").read_text()
    assert (
        "SIMULATED" in html
        and "data:image/png;base64," in html
        and "http" not in html.replace("https://", "").split("<body>")[0]
    )
    for check in ("gaps", "saturation", "magnetic disturbance", "calibration age"):
        assert check in html
    assert "sub-bench_task-ninePeg.html" in (out / "reports" / "index.html").read_text()
    assert (out / "sub-bench" / "motion" / "sub-bench_task-ninePeg_tracksys-mtx2_motion.tsv").is_file()  # ORNT


@pytest.mark.slow
def test_rerun_recomputes_only_what_changed(processed, calibrated_dataset, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(processed[0], out)
    again = process(calibrated_dataset, out, placements=PLACEMENTS, jobs=1, progress=False)
    assert again.processed == [] and len(again.unchanged) == 2
    changed = dict(PLACEMENTS, psmove2="forearm,x=proximal,z=anterior")  # a different placement of one sensor
    third = process(calibrated_dataset, out, placements=changed, jobs=1, progress=False)
    assert len(third.processed) == 2 and third.unchanged == []


@pytest.mark.slow
def test_local_pool_and_dask_cluster_write_the_same_files(calibrated_dataset, processed, tmp_path):
    distributed = pytest.importorskip("distributed")
    pool_out = processed[0]
    dask_out = tmp_path / "dask"
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        report = process(calibrated_dataset, dask_out, placements=PLACEMENTS, scheduler=client, progress=False)
    assert report.executor.startswith("Dask") and len(report.processed) == 2
    files = sorted(p.relative_to(pool_out).as_posix() for p in pool_out.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(dask_out).as_posix() for p in dask_out.rglob("*") if p.is_file())
    different = [
        f for f in files if f != ".limbkit-process.json" and (pool_out / f).read_bytes() != (dask_out / f).read_bytes()
    ]
    assert different == []
    for name in files:
        if name.endswith("_motion.tsv"):
            a = read_recording(pool_out / name).samples.to_numpy()
            b = read_recording(dask_out / name).samples.to_numpy()
            np.testing.assert_array_equal(a, b)


# ----------------------------------------------------------------------------------------------------------------
# Raw input: calibrated on the way
# ----------------------------------------------------------------------------------------------------------------


@pytest.mark.slow
def test_raw_dataset_is_calibrated_then_processed(tmp_path):
    source = _copy_sessions(
        RAW,
        tmp_path / "raw",
        ["*task-sixpos_*", "*task-magcal_*", "*task-turntable*", "*task-abductionHealthy_*run-1_*"],
        tracksys=("psmove1", "psmove2", "mtx1", "mtx2"),
    )
    out = tmp_path / "out"
    report = process(source, out, placements=PLACEMENTS, jobs=2, progress=False)
    assert report.ok, report.format()
    assert report.calibrated is not None and (out / "derivatives" / "calibrated" / "calibration").is_dir()
    assert report.processed == ["sub-bench_task-abductionHealthy_run-1"]
    assert all("calibration protocol" in reason for reason in report.skipped.values())
    angles = read_recording(
        out / "sub-bench" / "motion" / "sub-bench_task-abductionHealthy_tracksys-psmovejoints_run-1_motion.tsv"
    )
    assert angles.meta["limbkit"]["calibration_ids"]["psmove1"]
    peak = np.nanmax(angles.samples["shoulder_jntang_elevation"].to_numpy())
    # The twin's protocol: abduction to about 140 deg; the truth's highest cycle peak.
    truth = read_recording(
        RAW / "sub-bench" / "motion" / "sub-bench_task-abductionHealthy_tracksys-truth_run-1_motion.tsv"
    )
    true_peak = np.nanmax(_true_angles(truth, truth.time)[0])
    assert abs(peak - true_peak) < 3.0


# ----------------------------------------------------------------------------------------------------------------
# Bad input: errors name the file and what is wrong
# ----------------------------------------------------------------------------------------------------------------


def _minimal(tmp_path) -> Path:
    root = tmp_path / "ds"
    root.mkdir()
    (root / "dataset_description.json").write_text(json.dumps({"Name": "x", "BIDSVersion": "1.11.1"}))
    return root


def test_not_a_dataset(tmp_path):
    with pytest.raises(PipelineError, match="dataset_description.json"):
        process(tmp_path, tmp_path / "out", progress=False)
    with pytest.raises(PipelineError, match="no such folder"):
        process(tmp_path / "missing", tmp_path / "out", progress=False)


def test_no_recordings(tmp_path):
    root = _minimal(tmp_path)
    with pytest.raises(PipelineError, match=r"no recording.*motion\.tsv"):
        process(root, tmp_path / "out", progress=False)


def test_unknown_estimator_and_bad_placement(tmp_path):
    root = _minimal(tmp_path)
    with pytest.raises(PipelineError, match="unknown estimator 'nope'.*limbkit"):
        process(root, tmp_path / "out", estimator="nope", progress=False)
    with pytest.raises(PipelineError, match="placement for psmove1.*elbow"):
        process(root, tmp_path / "out", placements={"psmove1": "elbow"}, progress=False)
    with pytest.raises(PipelineError, match="truth"):
        process(root, tmp_path / "out", placements={"truth": "upperarm"}, progress=False)


def test_output_folder_must_not_be_the_dataset_or_foreign(tmp_path):
    root = _minimal(tmp_path)
    with pytest.raises(PipelineError, match="must not be the dataset"):
        process(root, root, progress=False)
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("mine")
    with pytest.raises(PipelineError, match="not empty and is not a dataset"):
        process(root, foreign, progress=False)


def test_missing_channels_table_is_named(tmp_path):
    root = _minimal(tmp_path)
    folder = root / "sub-01" / "motion"
    folder.mkdir(parents=True)
    (folder / "sub-01_task-x_tracksys-imu1_motion.tsv").write_text("0.0\t1.0\n")
    with pytest.raises(PipelineError, match=r"sub-01_task-x_tracksys-imu1_channels\.tsv: missing"):
        process(root, tmp_path / "out", progress=False)


def test_broken_session_is_reported_with_its_file(tmp_path):
    """A damaged motion file fails its session (named, with the line), the other sessions are still written."""
    root = _copy_sessions(CALIBRATED, tmp_path / "in", ["*task-abductionHealthy_*run-1_*"], tracksys=("mtx1", "mtx2"))
    broken = root / "sub-bench" / "motion" / "sub-bench_task-abductionHealthy_tracksys-mtx2_run-1_motion.tsv"
    lines = broken.read_text().splitlines()
    lines[5] = lines[5].replace("\t", "\tabc\t", 1).rsplit("\t", 1)[0]
    broken.write_text("\n".join(lines) + "\n")
    report = process(root, tmp_path / "out", placements=PLACEMENTS, jobs=1, progress=False)
    assert not report.ok
    (error,) = report.failed.values()
    assert "tracksys-mtx2_run-1_motion.tsv" in error


def test_session_without_placements_says_why(tmp_path):
    root = _copy_sessions(
        CALIBRATED, tmp_path / "in", ["*task-abductionHealthy_*run-1_*"], tracksys=("mtx1", "mtx2", "truth")
    )
    report = process(root, tmp_path / "out", jobs=1, progress=False)
    assert report.ok
    left = report.left_out["sub-bench_task-abductionHealthy_run-1"]
    assert any(item.startswith("mtx1: no placement") for item in left)
    assert not list((tmp_path / "out").rglob("*joints*"))
    assert (
        tmp_path / "out" / "sub-bench" / "motion" / "sub-bench_task-abductionHealthy_tracksys-mtx1_run-1_motion.tsv"
    ).is_file()  # orientation still written


def test_cli_errors_are_one_line(tmp_path, capsys):
    from limbkit.cli import main

    root = _minimal(tmp_path)
    cases = [
        ([str(tmp_path / "nothing"), "--out", str(tmp_path / "o")], "no such folder"),
        ([str(root), "--out", str(tmp_path / "o")], "no recording"),
        ([str(root), "--out", str(tmp_path / "o"), "--estimator", "nope"], "unknown estimator 'nope'"),
        ([str(root), "--out", str(tmp_path / "o"), "--placement", "psmove1"], "TRACKSYS=SEGMENT"),
        ([str(root), "--out", str(tmp_path / "o"), "--placement", "psmove1=knee"], "unknown segment 'knee'"),
    ]
    for argv, message in cases:
        assert main(["process", *argv, "--quiet"]) != 0
        err = capsys.readouterr().err
        assert err.startswith("error: ") and message in err and "Traceback" not in err, err


# ----------------------------------------------------------------------------------------------------------------
# Quality flags and the truth's absence
# ----------------------------------------------------------------------------------------------------------------


def test_quality_flags_see_what_was_put_in():
    import pandas as pd

    from limbkit.pipeline import quality
    from limbkit.recording import Recording

    fs = 100.0
    time_s = np.arange(1000) / fs
    time_s[500:] += 0.5  # a 0.5 s hole
    acc = np.tile([0.0, 0.0, 9.80665], (1000, 1))
    field = np.tile([0.4, 0.0, -0.9], (1000, 1))
    recording = Recording.from_arrays(
        "imu1",
        fs,
        time_s,
        {("imu1", "acc"): acc, ("imu1", "gyr"): np.zeros((1000, 3))},
        {"acc": "m/s^2", "gyr": "rad/s"},
    )
    recording.samples.iloc[10, 0] = np.nan
    recording.events = pd.DataFrame({"onset": [3.0], "duration": [0.1], "trial_type": ["samples_missed"]})
    gaps = quality.gaps(recording)
    assert gaps.status == "warning" and gaps.values["time_gaps"] == 1 and gaps.values["nan_samples"] == 1
    assert gaps.values["gap_events"] == 1 and abs(gaps.values["longest_step_s"] - 0.51) < 1e-9
    clean = quality.magnetic_disturbance(acc, field, mag_norm_tol=0.05, mag_dip_tol_rad=np.radians(3))
    assert clean.status == "ok"
    disturbed = field.copy()
    disturbed[300:400] *= 1.3  # a steel table: the norm grows by 30 % for 1 s
    assert (
        quality.magnetic_disturbance(acc, disturbed, mag_norm_tol=0.05, mag_dip_tol_rad=np.radians(3)).status
        == "warning"
    )
    assert quality.calibration_age("2015-07-01", "2015-09-01T10:00:00", source="x").status == "warning"
    assert quality.calibration_age("2015-07-01", "2015-07-02", source="x").values["age_days"] == 1
    assert quality.calibration_age(None, "2015-07-02", source="x").status == "n/a"
    counts = Recording.from_arrays(
        "imu1",
        fs,
        np.arange(5) / fs,
        {("imu1", "acc"): np.array([[0, 1, 2], [32767, 1, 2], [32767, 1, 2], [5, 1, 2], [6, 1, 2]], dtype=np.int64)},
        {"acc": "n/a"},
        raw_units={"acc": "count"},
    )
    assert quality.saturation(counts, counts).values["saturated_samples"] == {"imu1_acc_x": 2}


def test_truth_is_never_used(tmp_path):
    with_truth = _copy_sessions(
        CALIBRATED, tmp_path / "a", ["*task-abductionHealthy_*run-1_*"], tracksys=("mtx1", "mtx2", "truth")
    )
    without = _copy_sessions(CALIBRATED, tmp_path / "b", ["*task-abductionHealthy_*run-1_*"], tracksys=("mtx1", "mtx2"))
    for root in (with_truth, without):
        process(root, root.parent / f"{root.name}-out", placements=PLACEMENTS, jobs=1, progress=False)
    name = "sub-bench/motion/sub-bench_task-abductionHealthy_tracksys-mtxjoints_run-1_motion.tsv"
    assert (tmp_path / "a-out" / name).read_bytes() == (tmp_path / "b-out" / name).read_bytes()
    assert not list((tmp_path / "a-out").rglob("*tracksys-truth*"))
