"""The README's Python example runs as printed, on the twin's calibrated dataset, and finds the twin's arm."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _python_example(index: int = 0) -> str:
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(encoding="utf-8"), flags=re.S)
    assert len(blocks) > index, f"README.md has no ```python example number {index + 1}"
    return blocks[index]


def test_the_example_is_about_fifteen_lines():
    lines = [line for line in _python_example().splitlines() if line.strip()]
    assert len(lines) <= 20, f"the README example has {len(lines)} lines"


@pytest.mark.slow
def test_the_readme_example_runs_and_measures_the_abduction():
    if not (ROOT / "data" / "calibrated" / "dataset_description.json").is_file():
        pytest.skip("data/calibrated is missing: run `make data`")
    run = subprocess.run(
        [sys.executable, "-c", _python_example()],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**__import__("os").environ, "MPLBACKEND": "Agg"},
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    peaks = [float(v) for v in re.search(r"\(deg\): \[([^\]]*)\]", run.stdout).group(1).split()]
    # The twin's healthy abduction lifts the arm twice, to peaks drawn around 140 deg (limbkit.sim.arm; the truth
    # sidecar keeps the plan); the PS Move pair through limbkit's filter and the hanging-arm alignment must find
    # each within 3 deg (the bound).
    truth = json.loads(
        (
            ROOT
            / "data"
            / "raw"
            / "sub-bench"
            / "motion"
            / "sub-bench_task-abductionHealthy_tracksys-truth_run-1_motion.json"
        ).read_text()
    )
    planned = [cycle["peak_deg"] for cycle in truth["limbkit"]["plan_variation"]["cycles"]]
    assert len(peaks) == len(planned) == 2
    assert all(abs(p - q) <= 3.0 for p, q in zip(peaks, planned, strict=True)), (peaks, planned)


def test_the_joint_example_runs_and_recovers_the_simulated_hinge():
    run = subprocess.run(
        [sys.executable, "-c", _python_example(1)], cwd=ROOT, capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stderr
    found = re.search(r"hinge angle RMS error ([0-9.]+) deg, ([0-9]+) samples lost", run.stdout)
    assert found, run.stdout
    # The twin's chain is simulated with the PS Move's error model; the 6D path's acceptance bound is 1 deg RMS.
    assert float(found.group(1)) < 1.0
    assert int(found.group(2)) > 0
