"""The files limbkit writes pass the official BIDS validator (bids-validator-deno) with no error.

This is the acceptance criterion for the simulated dataset, so the test dataset holds every feature it uses:
raw-count channels (units n/a + a described raw_units column), ORNT quaternion channels in the global frame,
events (with a described extra column), scans with acquisition times, sessions and runs, participants, README
and a derivative dataset_description.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from limbkit.bids import find_bids_validator, parse_validator_json
from limbkit.recording import (
    Recording,
    Session,
    validate_dataset,
    write_dataset_description,
    write_participants,
    write_readme,
    write_session,
)

needs_validator = pytest.mark.skipif(
    find_bids_validator() is None,
    reason="bids-validator-deno is not installed (pip install bids-validator-deno); BIDS validation not run",
)

README = """# limbkit validation test dataset (simulated)

Small simulated BIDS-motion dataset written by limbkit's own writer to check that its output passes the
official BIDS validator: raw device counts, calibrated SI channels, orientation quaternions, events and scans.
All values are random numbers; nothing here was recorded from a person or a device.
"""

SYNTHETIC = {"synthetic": True, "generator": "tests", "generator_version": "0", "seed": 11}


def _devices(rng: np.random.Generator, n: int, fs_hz: float) -> dict[str, Recording]:
    time_s = np.arange(n) / fs_hz
    quats = rng.normal(size=(n, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    events = pd.DataFrame(
        {
            "onset": [0.0, n / fs_hz / 2],
            "duration": [n / fs_hz / 2, n / fs_hz / 2],
            "trial_type": ["pose_z_up", "turntable_45rpm"],
            "speed_rpm": [0.0, 45.0],
        }
    )
    raw = Recording.from_arrays(
        "psmove1",
        fs_hz,
        time_s,
        {
            ("forearm", "acc"): rng.integers(-32768, 32768, (n, 3)),
            ("forearm", "gyr"): rng.integers(-32768, 32768, (n, 3)),
            ("forearm", "mag"): rng.integers(-2048, 2048, (n, 3)),
            ("forearm", "temp"): rng.integers(0, 4096, n),
            ("forearm", "counter"): np.arange(n) % 16,
        },
        units={"acc": "n/a", "gyr": "n/a", "mag": "n/a", "temp": "n/a", "counter": "n/a"},
        raw_units={"acc": "count", "gyr": "count", "mag": "count", "temp": "count"},
        meta={
            "Manufacturer": "Sony",
            "ManufacturersModelName": "CECH-ZCM1",
            "TaskDescription": "simulated",
            "limbkit": {**SYNTHETIC, "device": "psmove"},
        },
        events=events,
    )
    raw.events_sidecar = {"speed_rpm": {"Description": "Turntable speed", "Units": "rpm"}}
    mtx = Recording.from_arrays(
        "mtx1",
        fs_hz,
        time_s,
        {
            ("forearm", "acc"): rng.normal(size=(n, 3)),
            ("forearm", "gyr"): rng.normal(size=(n, 3)),
            ("forearm", "mag"): rng.normal(size=(n, 3)),
            ("forearm", "ori"): quats,
        },
        units={"acc": "m/s^2", "gyr": "rad/s", "mag": "n/a"},
        reference_frame={"ori": "global"},
        meta={
            "Manufacturer": "Xsens",
            "ManufacturersModelName": "MTx",
            "TaskDescription": "simulated",
            "limbkit": {**SYNTHETIC, "device": "mtx"},
        },
        events=events[["onset", "duration", "trial_type"]],
    )
    truth = Recording.from_arrays(
        "truth",
        fs_hz,
        time_s,
        {
            ("forearm", "ori"): quats,
            ("forearm", "pos"): rng.normal(size=(n, 3)),
            ("forearm", "gyr"): rng.normal(size=(n, 3)),
        },
        units={"pos": "m", "gyr": "rad/s"},
        reference_frame={"ori": "global", "pos": "global"},
        meta={"TaskDescription": "simulated ground truth", "limbkit": {**SYNTHETIC, "device": "truth"}},
    )
    truth.samples.iloc[3, 4] = np.nan  # a missing sample, written n/a
    return {"psmove1": raw, "mtx1": mtx, "truth": truth}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("bids")
    rng = np.random.default_rng(11)
    write_dataset_description(
        root,
        "limbkit validation test dataset (simulated)",
        authors=["limbkit contributors", "test suite"],
        generated_by=[{"Name": "limbkit", "Version": "0.1.0"}],
    )
    write_readme(root, README)
    write_participants(root, [{"participant_id": "bench"}, {"participant_id": "01", "age": 30, "sex": "F"}])
    write_session(
        Session("bench", "calib", session="lab", recordings=_devices(rng, 60, 100.0), acq_time="2020-03-01T09:30:00"),
        root,
    )
    for run in (1, 2):
        write_session(
            Session(
                "bench",
                "turntable",
                session="lab",
                run=run,
                recordings=_devices(rng, 40, 50.0),
                acq_time=f"2020-03-01T10:0{run}:00.250000",
            ),
            root,
        )
    write_session(Session("01", "elbow", session="lab", recordings=_devices(rng, 30, 100.0)), root)
    return root


@needs_validator
def test_written_dataset_has_no_bids_errors(dataset):
    report = validate_dataset(dataset, max_rows=-1)
    assert report.validator_version and "bids-validator" in report.validator_version
    assert report.bids_errors() == [], report.format()
    assert report.errors == [], report.format()


@needs_validator
def test_validator_errors_are_reported(dataset, tmp_path):
    # Negative control: without the channels.json that describes raw_units the official validator must
    # complain, and validate_dataset must surface that as an error.
    import shutil

    broken = tmp_path / "broken"
    shutil.copytree(dataset, broken)
    next(broken.rglob("*tracksys-psmove1_channels.json")).unlink()
    report = validate_dataset(broken)
    codes = {issue.code for issue in report.bids_errors()}
    assert "TSV_ADDITIONAL_COLUMNS_MUST_DEFINE" in codes, report.format()
    assert not report.ok


@needs_validator
def test_derivative_dataset_has_no_bids_errors(tmp_path):
    rng = np.random.default_rng(12)
    write_dataset_description(
        tmp_path,
        "limbkit calibrated recordings (simulated)",
        dataset_type="derivative",
        authors=["limbkit contributors", "test suite"],
        source_datasets=[{"URL": "../raw"}],
    )
    write_readme(tmp_path, README)
    write_participants(tmp_path, [{"participant_id": "bench"}])
    recordings = _devices(rng, 20, 100.0)
    write_session(Session("bench", "calib", recordings={"mtx1": recordings["mtx1"]}), tmp_path)
    report = validate_dataset(tmp_path)
    assert report.bids_errors() == [], report.format()


def test_parse_validator_json_keeps_errors_and_warnings_only():
    text = """{"issues": {"issues": [
        {"code": "A_ERROR", "severity": "error", "location": "/sub-01/x_motion.tsv", "line": 3},
        {"code": "B_WARN", "subCode": "Manufacturer", "severity": "warning", "location": "/sub-01/x_motion.json",
         "issueMessage": "Field description:\\n  Manufacturer name."},
        {"code": "C_IGNORED", "severity": "ignore", "location": "/x"}],
      "codeMessages": {"A_ERROR": "Something is\\nwrong.", "B_WARN": "A key is missing."}},
      "summary": {"schemaVersion": "1.2.7"}}"""
    issues, schema_version = parse_validator_json(text)
    assert schema_version == "1.2.7"
    assert [(i.code, i.severity, i.location) for i in issues] == [
        ("A_ERROR", "error", "sub-01/x_motion.tsv"),
        ("B_WARN", "warning", "sub-01/x_motion.json"),
    ]
    assert issues[0].message == "Something is wrong. (line 3)"
    assert "Manufacturer" in issues[1].message
    with pytest.raises(RuntimeError, match="not JSON"):
        parse_validator_json("deno: error")
