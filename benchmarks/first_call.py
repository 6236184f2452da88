"""The first call of an estimator in a fresh process: limbkit's numba filter from an empty cache, from the cache
that `make setup` builds, and a peer (ahrs Madgwick, pure NumPy) in the same run, as ratios.

Each figure is one new Python process that imports limbkit, builds a 10 s input at 100 Hz and times the first
call; the import is timed apart. Run: `python benchmarks/first_call.py [--repeat N]`.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

PROBE = r"""
import json, sys, time, warnings
start = time.perf_counter()
import numpy as np
from limbkit.orientation import ESTIMATORS, InputQualityWarning
imported = time.perf_counter()
rng = np.random.default_rng(0)
n = 1000
gyr = rng.normal(0.0, 0.1, (n, 3))
acc = np.array([0.0, 0.0, 9.81]) + rng.normal(0.0, 0.1, (n, 3))
mag = np.array([0.5, 0.0, -0.85]) + rng.normal(0.0, 0.01, (n, 3))
with warnings.catch_warnings():
    warnings.simplefilter("ignore", InputQualityWarning)
    called = time.perf_counter()
    ESTIMATORS[sys.argv[1]](gyr, acc, mag, fs_hz=100.0)
done = time.perf_counter()
print(json.dumps({"import_s": imported - start, "first_call_s": done - called}))
"""


def first_call(estimator: str, env: dict) -> dict:
    out = subprocess.run(
        [sys.executable, "-c", PROBE, estimator], env=env, check=True, capture_output=True, text=True
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    base = dict(os.environ)
    rows = {}
    for label, estimator, empty_cache in (
        ("limbkit, empty numba cache", "limbkit", True),
        ("limbkit, cache from make setup", "limbkit", False),
        ("madgwick (ahrs, no compilation)", "madgwick", False),
    ):
        runs = []
        for _ in range(args.repeat):
            # A new empty cache folder for every cold run: numba caches there, so a shared one is warm after one run.
            with tempfile.TemporaryDirectory() as empty:
                env = {**base, "NUMBA_CACHE_DIR": empty} if empty_cache else base
                runs.append(first_call(estimator, env))
        rows[label] = {key: statistics.median(run[key] for run in runs) for key in runs[0]}
    peer = rows["madgwick (ahrs, no compilation)"]["first_call_s"]
    print(f"first call in a fresh process, median of {args.repeat} (10 s of data at 100 Hz):")
    for label, row in rows.items():
        print(
            f"  {label:<34s} import {row['import_s']:5.2f} s   first call {row['first_call_s']:6.2f} s"
            f"   x{row['first_call_s'] / peer:6.1f} the peer's"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
