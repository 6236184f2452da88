"""The simulated dataset on another processor: the same values within limbkit.manifest's tolerance.

numpy limited to its baseline SIMD and numba compiling for a generic CPU change the last bits of transcendental
functions, as another processor does; the regenerated files must still match the committed manifest.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from limbkit import manifest

REPO = Path(__file__).resolve().parents[1]
MANIFEST = REPO / "data" / "raw.manifest.tsv"

# The features another x86-64 or ARM processor may lack; disabling one the machine does not have is harmless.
OTHER_CPU = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR ASIMDHP ASIMDDP ASIMDFHM SVE",
    "NUMBA_CPU_NAME": "generic",
}

REGENERATE = """
import json, sys
from pathlib import Path
import numpy as np
from limbkit.recording import write_session
from limbkit.sim import experiments

out = Path(sys.argv[1])
for task in sys.argv[2:]:
    write_session(experiments.simulate_session(experiments.protocol(task), seed=0), out)
simd = np.show_config(mode="dicts")["SIMD Extensions"]
print(json.dumps({"found": simd.get("found", []), "numba_cpu": __import__("numba").config.CPU_NAME}))
"""


@pytest.mark.slow
def test_a_bench_protocol_and_an_arm_task_regenerated_on_another_processor_match_the_manifest(tmp_path):
    if not MANIFEST.exists():
        pytest.skip(f"{MANIFEST.name} is absent")
    env = {**os.environ, **OTHER_CPU}
    run = subprocess.run(
        [sys.executable, "-c", REGENERATE, str(tmp_path), "rollsweep", "elbowExtension"],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    settings = json.loads(run.stdout.strip().splitlines()[-1])
    assert settings["numba_cpu"] == "generic"
    assert not set(OTHER_CPU["NPY_DISABLE_CPU_FEATURES"].split()) & set(settings["found"]), settings
    expected = {e.path: e for e in manifest.read_manifest(MANIFEST)}
    written = sorted(p for p in (tmp_path / "sub-bench" / "motion").iterdir() if p.is_file())
    tasks = {p.name.split("_")[1] for p in written}
    assert tasks == {"task-rollsweep", "task-elbowExtension"}
    truth_files = [p for p in written if "tracksys-truth" in p.name]
    assert truth_files, "no ground-truth file: the files most sensitive to the processor"
    for path in written:
        key = f"sub-bench/motion/{path.name}"
        assert manifest.compare_entry(path, expected[key]) is None, (
            f"{key}: {manifest.compare_entry(path, expected[key])}"
        )
