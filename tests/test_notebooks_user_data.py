"""The notebooks on a dataset of the user's own, recorded from the device twins (SIMULATED).

`limbkit record` writes a guided six-position session of a PS Move twin and an MTx twin into a temporary folder,
then an elbow extension with the PS Move on the forearm and the MTx on the upper arm (placements given): no twin
truth (no tracksys ``truth`` recording, no ``limbkit.true_parameters``) and none of the bench or arm
sessions. Each notebook is run on it with papermill (``data_dir``) and must run to the end, say which sections it
leaves out and why, calibrate what is there (notebook 01), and record nothing of the twin's. The real-data
notebooks (09 BROAD, 10 tyrex) and the twin-only 11 stop early with a message naming the folder as not theirs.

Recording takes about two minutes of host time (the twins play in real time), once for the module.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"

# notebook -> lines its output must contain on the recorded folder
EXPECTED = {
    "00_dataset": [
        "not the twin's dataset",
        "the error model table is left out",
        "no truth recordings (tracksys truth): the physical sanity checks",
        "BIDS and limbkit errors: 0",
    ],
    "01_static_calibration": [
        "the comparisons with the truth are left out",
        "psmove1 sub-01/motion/",
        "mtx1: factory-calibrated",
        "largest ||acc| - g| over the six faces",
        "the gyro scale compared with the truth is left out",
        "the twin's results are not recorded",
    ],
    "02_turntable_gyro": [
        "no turntable session (task turntable*",
        "the gyro-scale section is left out",
        "E2 is left out",
        "E1 and E2 are not recorded",
    ],
    "03_goniometer_accuracy": [
        "no goniometer sessions with truth",
        "left out: Table 1 beside the paper",
        "the results are not recorded",
    ],
    "04_roll_filter_comparison": [
        "no roll-test session with truth",
        "left out: Peer filters on the same data",
        "the results are not recorded",
    ],
    "07_bean_bag": [
        "data_dir has no bean bag session",
        "left out: Transfer distances (Table 4)",
        "the results are not recorded",
    ],
    "08_test_retest": ["the twin's test-retest (E9) is left out", "E9 is not recorded"],
    "05_range_of_motion": [
        "the sections that compare with the twin's truth (E5, E6) are left out",
        "elbow_jntang_flexion",
        "joint angles, repetitions and HTML reports in",
    ],
    "06_nine_hole_peg": [
        "data_dir has no twin truth for task ninePeg",
        "transfers between pauses (SIMULATED)",
        "joint angles and HTML reports in",
    ],
    "09_broad_benchmark": ["data_dir is not a BROAD dataset", "stops here"],
    "10_smartphone_benchmark": ["data_dir is not a tyrex dataset", "stops here"],
    "11_joint_kinematics": ["is not used", "this notebook stops here"],
}


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    """A guided six-position session of sim-psmove and sim-mtx, as a user would record it (SIMULATED data)."""
    out = tmp_path_factory.mktemp("user-data") / "recorded"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "limbkit.cli",
            "record",
            "--device",
            "sim-psmove",
            "--device",
            "sim-mtx",
            "--protocol",
            "six-position",
            "--duration",
            "180",
            "--out",
            str(out),
            "--quiet",
        ],
        check=True,
        capture_output=True,
        text=True,
        timeout=400,
    )
    subprocess.run(
        [
            sys.executable,
            "-m",
            "limbkit.cli",
            "record",
            "--device",
            "sim-psmove:task=elbowExtension,segment=forearm",
            "--device",
            "sim-mtx:task=elbowExtension,segment=upperarm",
            "--task",
            "elbowExtension",
            "--duration",
            "28",
            "--placement",
            "psmove1=forearm",
            "--placement",
            "mtx1=upperarm",
            "--out",
            str(out),
            "--quiet",
        ],
        check=True,
        capture_output=True,
        text=True,
        timeout=200,
    )
    assert list(out.glob("sub-*/motion/*_tracksys-psmove1_*_motion.tsv"))
    assert not list(out.rglob("*_tracksys-truth_*"))
    return out


PARAMETERS = {"06_nine_hole_peg": {"UPPER_ARM_M": 0.33, "FOREARM_M": 0.26}}
"""Parameters a notebook needs on a user's data beyond data_dir (the measured segment lengths)."""


def _text(notebook) -> str:
    parts = []
    for cell in notebook.cells:
        for output in cell.get("outputs", []):
            if output.get("output_type") == "error":
                raise AssertionError(f"cell raised {output.get('ename')}: {output.get('evalue')}")
            parts.append(
                output.get("text", "")
                if output.get("output_type") == "stream"
                else output.get("data", {}).get("text/plain", "")
            )
    return "".join(parts)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_notebook_runs_to_the_end_on_a_recorded_folder(name, recorded, tmp_path, monkeypatch):
    papermill = pytest.importorskip("papermill")
    results = tmp_path / "scratch"
    monkeypatch.setenv("LIMBKIT_SCRATCH", str(results))
    out = papermill.execute_notebook(
        str(NOTEBOOKS / f"{name}.ipynb"),
        str(tmp_path / f"{name}.ipynb"),
        parameters={"data_dir": str(recorded), **PARAMETERS.get(name, {})},
        cwd=str(NOTEBOOKS),
        kernel_name="limbkit",
        progress_bar=False,
    )
    text = _text(out)
    for line in EXPECTED[name]:
        assert line in text, f"{name}: {line!r} not in its output"
    if name == "05_range_of_motion":
        _check_the_elbow(text)
    # Nothing of the twin's is recorded from the user's folder: no results row says it came from the twin.
    for path in results.rglob(f"{name}.json"):
        rows = json.loads(path.read_text())["results"]
        assert not any("twin" in row["data_source"] for row in rows), path


def _check_the_elbow(text: str) -> None:
    # The twin's elbow extension flexes to about 150 deg twice (limbkit.sim.arm; each cycle's peak drawn from the
    # seed, 0 for the twins here); notebook 05's table of the user's repetitions must show two repetitions of
    # elbow flexion near those peaks (the RMS error over the whole task is checked against the twin's truth in
    # test_end_to_end.py, within 3 deg); the PS Move rocks on the forearm's soft tissue, so a peak may read a few
    # degrees off: 5 deg here tells a measured peak from a broken pipeline.
    from limbkit.sim import arm

    played = [cycle["peak_deg"] for cycle in arm.arm_protocol("elbowExtension").plan(0).variation["cycles"]]
    rows = [line.split() for line in text.splitlines() if "tracksys-joints" in line and "flexion" in line]
    peaks = [float(row[3]) for row in rows]
    assert len(peaks) == 2, rows
    assert all(abs(p - true) <= 5.0 for p, true in zip(peaks, played, strict=True)), (peaks, played)
