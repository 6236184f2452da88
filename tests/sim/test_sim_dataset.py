"""The whole simulated dataset, written once into a temporary folder (the one slow test of limbkit.sim)."""

import json

import pytest

from limbkit.recording import list_sessions, parse_bids_filename, read_recording
from limbkit.sim import experiments as ex


@pytest.fixture(scope="module")
def dataset(simulated_dataset):
    return simulated_dataset


@pytest.mark.slow
def test_dataset_has_every_protocol_and_device(dataset):
    root, files = dataset
    assert all(path.exists() for path in files)
    sessions = list_sessions(root)
    expected = {(p.task, p.run) for p in ex.protocols()}
    assert {(task, run) for _sub, _ses, task, run in sessions} == expected
    tracksys = {}
    for path in (root / "sub-bench" / "motion").glob("*_motion.tsv"):
        entities = parse_bids_filename(path.name)
        tracksys.setdefault(entities["task"], set()).add(entities["tracksys"])
    for p in ex.protocols():
        assert tracksys[p.task] == {m.tracksys for m in p.mounts} | {"truth"}


@pytest.mark.slow
def test_dataset_files_are_labelled_synthetic(dataset):
    root, _ = dataset
    description = json.loads((root / "dataset_description.json").read_text())
    assert "simulated" in description["Name"]
    assert "Synthetic data" in (root / "README.md").read_text()
    assert "bench" in (root / "participants.tsv").read_text()
    sidecars = sorted((root / "sub-bench" / "motion").glob("*_motion.json"))
    assert len(sidecars) == sum(len(p.mounts) + 1 for p in ex.protocols())
    for path in sidecars:
        meta = json.loads(path.read_text())
        own = meta["limbkit"]
        assert own["synthetic"] is True and own["generator"] == "limbkit.sim" and own["seed"] == 0, path.name
        assert "simulated" in meta["TaskDescription"], path.name


@pytest.mark.slow
def test_goniometer_mtx_has_1500_samples_per_pose(dataset):
    root, _ = dataset
    recording = read_recording(root / "sub-bench" / "motion" / "sub-bench_task-goniometerRoll_tracksys-mtx1_motion.tsv")
    assert recording.fs_hz == 50.0
    pose = recording.events[recording.events.trial_type == "goniometer_roll_40deg"].iloc[0]
    inside = (recording.time >= pose.onset) & (recording.time < pose.onset + pose.duration)
    assert inside.sum() == 1500  # paper E3: 1500 samples in 30 s
