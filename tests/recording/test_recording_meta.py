"""Tests of Recording.info: the typed view of limbkit's own sidecar fields, meta["limbkit"]."""

import json
from pathlib import Path

import numpy as np
import pytest

from limbkit.recording import Recording, RecordingInfo, Session, read_recording, write_session

RAW_SIDECARS = sorted((Path(__file__).resolve().parents[2] / "data" / "raw").glob("sub-*/motion/*_motion.json"))

OWN = {
    "synthetic": True,
    "generator": "limbkit.sim",
    "generator_version": "1.1",
    "seed": 7,
    "twin": "sim-psmove",
    "device": "psmove",
    "device_id": "simulated-psmove1",
    "device_info": {"calibration_blob": None},
    "placement": {"segment": "forearm", "side": "right"},
    "acquisition": {"complete": True, "missed_samples": 0},
    "calibration_id": "simulatedpsmove1_20150701_0",
    "calibration_file": "calibration/simulated-psmove1.json",
    "calibration_source": "factory",
    "uncalibrated_sensors": {"mag": "no magnetometer calibration"},
    "true_parameters": {"acc": {"gain_matrix": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]}},
    "mounts": {"psmove1": {"sample_rate_hz": 100.0, "clock_start_offset_s": 0.25}},
    "site": {"inclination_deg": 66.3},
    "arm": {"side": "right"},
    "truth_definition": "what the truth channels mean",
    "gravity_mps2": 9.80665,
    "experiment": "E1",
}


def _recording(own: dict | None) -> Recording:
    time = np.arange(20) / 100.0
    gyr = np.random.default_rng(0).normal(size=(20, 3))
    meta = {} if own is None else {"limbkit": own}
    return Recording.from_arrays("psmove1", 100.0, time, {("hand", "gyr"): gyr}, {"gyr": "rad/s"}, meta=meta)


def _written_and_read(tmp_path, recording: Recording) -> Recording:
    write_session(Session(subject="01", task="calib", recordings={"psmove1": recording}), tmp_path)
    return read_recording(tmp_path / "sub-01" / "motion" / "sub-01_task-calib_tracksys-psmove1_motion.tsv")


def test_every_typed_field_reads_back_from_the_written_files(tmp_path):
    read = _written_and_read(tmp_path, _recording(json.loads(json.dumps(OWN))))
    info = read.info
    assert isinstance(info, RecordingInfo)
    for key, value in OWN.items():
        if hasattr(RecordingInfo, key):
            assert getattr(info, key) == value, key
    assert info.synthetic is True and info.seed == 7 and isinstance(info.gravity_mps2, float)
    assert info["experiment"] == "E1" and info.get("missing") is None  # fields without a property stay reachable
    assert dict(info) == read.meta["limbkit"] == OWN
    assert "content_sha256" not in info  # the digest belongs to the files, not to meta


def test_the_view_reads_meta_each_time():
    recording = _recording({"device": "psmove"})
    info = recording.info
    recording.meta["limbkit"]["device"] = "mtx"
    assert info.device == "mtx"
    recording.meta["limbkit"] = {"device": "wiimote", "seed": 3}
    assert info.device == "wiimote" and info.seed == 3 and len(info) == 2
    assert info.mounts is None
    recording.meta["limbkit"]["mounts"] = mounts = {"mtx1": {}}
    assert recording.info.mounts is mounts  # returned as stored, not copied


@pytest.mark.parametrize("own", [None, [1, 2], "text"])
def test_absent_or_not_an_object_is_an_empty_view(own):
    recording = _recording(None)
    if own is not None:
        recording.meta["limbkit"] = own
    info = recording.info
    assert len(info) == 0 and list(info) == [] and "synthetic" not in info
    assert info.synthetic is None and info.device is None and info.seed is None and info.gravity_mps2 is None


def test_a_null_field_reads_as_absent():
    assert _recording({"device_id": None, "synthetic": None}).info.device_id is None
    assert _recording({"synthetic": None}).info.synthetic is None


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("synthetic", "yes"),
        ("synthetic", 1),
        ("seed", True),
        ("seed", 1.5),
        ("device", 3),
        ("device_id", 12),
        ("mounts", []),
        ("placement", 5),
        ("gravity_mps2", "9.8"),
        ("gravity_mps2", False),
        ("acquisition", True),
    ],
)
def test_a_value_of_another_type_is_refused_naming_the_field(key, value):
    with pytest.raises(ValueError, match=rf"meta\['limbkit'\]\['{key}'\]"):
        getattr(_recording({key: value}).info, key)


def test_an_integer_gravity_reads_as_float_and_a_text_placement_as_text():
    info = _recording({"gravity_mps2": 10, "placement": "forearm"}).info
    assert info.gravity_mps2 == 10.0 and isinstance(info.gravity_mps2, float)
    assert info.placement == "forearm"


@pytest.mark.skipif(not RAW_SIDECARS, reason="data/raw is not in this checkout")
def test_the_raw_dataset_sidecars_read_with_types():
    devices = set()
    for path in RAW_SIDECARS:
        meta = json.loads(path.read_text(encoding="utf-8"))
        info = RecordingInfo(meta)
        assert info.synthetic is True and info.generator == "limbkit.sim", path.name
        assert isinstance(info.generator_version, str) and isinstance(info.seed, int), path.name
        devices.add(info.device)
        if info.device == "truth":
            assert isinstance(info.mounts, dict) and isinstance(info.site, dict), path.name
            assert info.gravity_mps2 > 9.0 and isinstance(info.truth_definition, str), path.name
            assert info.true_parameters is None, path.name
        else:
            assert isinstance(info.true_parameters, dict), path.name
        assert info.calibration_id is None and info.acquisition is None, path.name  # raw, simulated offline
        assert info["content_sha256"] == meta["limbkit"]["content_sha256"]  # as in the file, digest included
    assert {"truth", "mtx", "psmove"} <= devices
