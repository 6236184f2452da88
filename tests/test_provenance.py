"""limbkit.provenance: what a results file says about the code, interpreter and CPU that produced it."""

import json
import os
import re
import subprocess
import sys
from datetime import UTC, datetime, timedelta

import numpy as np
import pytest

import limbkit
from limbkit import provenance as prov

VERSION = re.compile(r"\d+(\.\d+)+([.+\-]?\w+)*")


def test_every_field_is_there_and_has_a_sane_form():
    stamp = prov.provenance()
    assert set(stamp) >= {
        "limbkit",
        "git_commit",
        "git_dirty",
        "date_utc",
        "python",
        "numpy",
        "numpy_simd",
        "numpy_cpu_env",
        "numba",
        "numba_cpu",
        "machine",
    }
    for field in ("limbkit", "python", "numpy"):
        assert VERSION.fullmatch(stamp[field]), (field, stamp[field])
    assert stamp["limbkit"] == limbkit.__version__ and stamp["numpy"] == np.__version__
    assert stamp["python"] == ".".join(map(str, sys.version_info[:3]))
    assert stamp["git_commit"] == "unknown" or re.fullmatch(r"[0-9a-f]{4,40}", stamp["git_commit"])
    assert stamp["git_dirty"] in (True, False, None)
    assert (stamp["git_dirty"] is None) == (stamp["git_commit"] == "unknown")
    date = datetime.fromisoformat(stamp["date_utc"])
    assert date.utcoffset() == timedelta(0)
    assert abs(datetime.now(UTC) - date) < timedelta(minutes=5)
    simd = stamp["numpy_simd"]
    assert isinstance(simd["baseline"], list) and isinstance(simd["dispatch"], list)
    assert simd["highest"] == (simd["dispatch"] or simd["baseline"] or ["unknown"])[-1]
    assert all(re.fullmatch(r"[A-Z0-9_]+", t) for t in simd["baseline"] + simd["dispatch"])
    assert stamp["numba"] == "unknown" or VERSION.fullmatch(stamp["numba"])
    assert isinstance(stamp["numba_cpu"], str) and stamp["numba_cpu"]
    assert json.loads(json.dumps(stamp)) == stamp  # stored as JSON as it is


def test_a_folder_outside_git_has_an_unknown_commit(tmp_path):
    assert prov.git_state(tmp_path) == ("unknown", None)
    stamp = prov.provenance(tmp_path, now=datetime(2026, 5, 10, 9, 12, 44))
    assert stamp["git_commit"] == "unknown" and stamp["git_dirty"] is None
    assert stamp["date_utc"] == "2026-05-10T09:12:44+00:00"  # a naive time is taken as UTC


def test_a_git_checkout_names_its_commit_and_whether_it_was_changed(tmp_path):
    def git(*args):
        subprocess.run(["git", *args], cwd=tmp_path, check=True, capture_output=True)

    try:
        git("init", "-q")
    except (OSError, subprocess.CalledProcessError) as exc:
        pytest.skip(f"git is not usable here ({exc})")
    (tmp_path / "code.py").write_text("x = 1\n")
    (tmp_path / "reports").mkdir()
    (tmp_path / "reports" / "index.html").write_text("old\n")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@example.org", "commit", "-q", "-m", "one")
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=tmp_path, capture_output=True, text=True).stdout.strip()

    commit, dirty = prov.git_state(tmp_path)
    assert head.startswith(commit) and dirty is False
    (tmp_path / "reports" / "index.html").write_text("new\n")  # the outputs being produced do not count
    (tmp_path / "untracked.txt").write_text("scratch\n")
    assert prov.git_state(tmp_path) == (commit, False)
    (tmp_path / "code.py").write_text("x = 2\n")
    assert prov.git_state(tmp_path) == (commit, True)
    assert "(uncommitted changes)" in prov.provenance_line(prov.provenance(tmp_path))


def test_disabled_cpu_features_are_seen():
    simd = prov.numpy_simd()
    if not simd["dispatch"]:
        pytest.skip("numpy dispatches to no optional SIMD target on this CPU")
    top = simd["dispatch"][-1]
    code = (
        "import json; from limbkit import provenance as p; s = p.provenance(); "
        "print(json.dumps([s['numpy_simd'], s['numpy_cpu_env']]))"
    )
    env = {**os.environ, "NPY_DISABLE_CPU_FEATURES": top}
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    simd_off, cpu_env = json.loads(done.stdout)
    assert top not in simd_off["dispatch"] and simd_off["highest"] != top
    assert cpu_env == {"NPY_DISABLE_CPU_FEATURES": top}


def test_one_line_names_everything():
    stamp = {
        "limbkit": "0.1.0",
        "git_commit": "abc1234",
        "git_dirty": False,
        "date_utc": "2026-05-10T09:12:44+00:00",
        "python": "3.11.7",
        "numpy": "2.4.6",
        "numpy_simd": {"baseline": ["X86_V2"], "dispatch": ["X86_V3"], "highest": "X86_V3"},
        "numpy_cpu_env": {"NPY_DISABLE_CPU_FEATURES": "X86_V4"},
        "numba": "0.68.1",
        "numba_cpu": "skylake",
    }
    assert prov.provenance_line(stamp) == (
        "limbkit 0.1.0, commit abc1234, 2026-05-10T09:12:44+00:00, Python 3.11.7, numpy 2.4.6 (SIMD X86_V3; "
        "NPY_DISABLE_CPU_FEATURES=X86_V4), numba 0.68.1 (CPU skylake)"
    )
