"""Compile the estimators' numba kernels once, so that every later process loads them from numba's disk cache.

Compiling limbkit's own filter from nothing takes 12-15 s; loading it from the cache 1.5-2.5 s (importing numba
and its one-time target set-up; measured by ``benchmarks/first_call.py``). ``make setup`` runs
``python -m limbkit.orientation.warmup`` after installing, so the first call of an estimator in a fresh process
is a cache load. The kernels are compiled for the argument types real
calls pass: C-contiguous float64 arrays, with and without a magnetometer.

The cache sits beside the sources (``__pycache__``), or in ``$NUMBA_CACHE_DIR`` where those are read-only. It is
keyed by the source files and the CPU, so an edit or another processor recompiles on first use, correctly.
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np

from limbkit.orientation import ESTIMATORS, InputQualityWarning

COMPILED_ESTIMATORS = (
    "gyro",
    "gyro_small_angle",
    "complementary",
    "complementary_quaternion",
    "kalman",
    "complementary_bias",
    "kalman_bias",
    "limbkit",
)
"""The entries of :data:`limbkit.orientation.ESTIMATORS` that run numba kernels."""


def compile_kernels(names=COMPILED_ESTIMATORS) -> dict[str, float]:
    """Run each named estimator once on a short synthetic input (at rest, level), with and without a field.

    Returns
    -------
    dict
        Estimator name -> seconds its two calls took (compilation, or loading from the cache).
    """
    n = 16
    gyr = np.zeros((n, 3))
    acc = np.tile([0.0, 0.0, 9.81], (n, 1))
    mag = np.tile([0.5, 0.0, -0.85], (n, 1))
    seconds = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", InputQualityWarning)
        for name in names:
            start = time.perf_counter()
            ESTIMATORS[name](gyr, acc, mag, fs_hz=100.0)
            ESTIMATORS[name](gyr, acc, None, fs_hz=100.0)
            seconds[name] = time.perf_counter() - start
    return seconds


def main() -> int:
    """Compile (or load) every kernel and print how long each estimator took."""
    seconds = compile_kernels()
    for name, duration in seconds.items():
        print(f"  {name:<26s} {duration:6.2f} s")
    print(f"numba kernels ready for {len(seconds)} estimators ({sum(seconds.values()):.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
