"""Throughput of every orientation estimator on one long real recording, with ratios to VQF 9D.

A BROAD trial (Laidig et al., Data 6(7):72, 2021; CC BY 4.0) is repeated end to end to at least one million
samples and given to every estimator of ``limbkit.orientation``: limbkit's readable references, limbkit's
compiled kernels, and the peers (ahrs Madgwick and Mahony, vqf, imufusion). The slow per-sample Python
implementations (limbkit references, ahrs) are timed on the first ``--reference-samples`` samples of the
same input and their rate extrapolated; everything else runs on the full input, best of ``--repeats``. The
compiled kernels are compiled (or loaded from numba's cache) before timing. The table also reports the
largest difference between each compiled kernel and its reference on the reference slice (9D and 6D).

Usage: ``python benchmarks/orientation.py [--data DIR] [--trial NAME] [--samples N] [--markdown FILE]
[--only NAME ...]`` (``--only kalman_bias``: that estimator and VQF 9D, in one run).
Run by ``make bench``; never part of the tests.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
import warnings
from pathlib import Path

import numba
import numpy as np
import scipy
from scipy.io import loadmat

from limbkit import frames
from limbkit import orientation as ori

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DATA = REPO.parent / "shared" / "data" / "broad"
DEFAULT_TRIAL = "01_undisturbed_slow_rotation_A.mat"

ROWS = [  # (registry name, implementation, timed on the reference slice only)
    ("acc_mag", "limbkit (NumPy, vectorised)", False),
    ("gyro", "limbkit reference", True),
    ("gyro", "limbkit fast", False),
    ("gyro_small_angle", "limbkit reference", True),
    ("gyro_small_angle", "limbkit fast", False),
    ("complementary", "limbkit reference", True),
    ("complementary", "limbkit fast", False),
    ("complementary_quaternion", "limbkit reference", True),
    ("complementary_quaternion", "limbkit fast", False),
    ("kalman", "limbkit reference (filterpy)", True),
    ("kalman", "limbkit fast", False),
    ("complementary_bias", "limbkit reference", True),
    ("complementary_bias", "limbkit fast", False),
    ("kalman_bias", "limbkit reference", True),
    ("kalman_bias", "limbkit fast", False),
    ("limbkit", "limbkit reference", True),
    ("limbkit", "limbkit fast", False),
    ("madgwick", "ahrs", True),
    ("mahony", "ahrs", True),
    ("vqf_6d", "vqf (C++)", False),
    ("vqf_9d", "vqf (C++)", False),
    ("imufusion", "imufusion (C, per-sample calls)", False),
]

COMPILED = (
    "gyro",
    "gyro_small_angle",
    "complementary",
    "complementary_quaternion",
    "kalman",
    "complementary_bias",
    "kalman_bias",
    "limbkit",
)
"""The estimators with a compiled kernel and a readable reference (compiled before timing, compared after)."""


def load_input(data_dir: Path, trial: str, n_samples: int):
    """gyr, acc, mag, fs_hz and a description of the source, repeated to at least ``n_samples``."""
    path = data_dir / trial
    if path.exists():
        data = loadmat(path)
        gyr, acc, mag = (np.asarray(data[k], dtype=float) for k in ("imu_gyr", "imu_acc", "imu_mag"))
        fs_hz = float(data["sampling_rate"][0, 0])
        source = f"BROAD trial {trial} ({len(gyr)} samples at {fs_hz:.3f} Hz)"
    else:
        # Without the real data, a synthetic slow tumble keeps the benchmark runnable; say so loudly.
        print(f"WARNING: {path} not found; timing on synthetic data instead", file=sys.stderr)
        fs_hz = 100.0
        t = np.arange(60000) / fs_hz
        gyr = np.column_stack([0.5 * np.sin(0.3 * t), 0.4 * np.cos(0.2 * t), 0.3 * np.sin(0.1 * t)])
        q = ori.gyro_fast(gyr, None, fs_hz=fs_hz)
        acc = frames.rotate_to_sensor(q, [0, 0, frames.GRAVITY_MPS2])
        mag = frames.rotate_to_sensor(q, [20.0, 0.0, -44.0])
        source = f"SYNTHETIC tumble ({len(gyr)} samples at {fs_hz:.0f} Hz; BROAD not found)"
    repeats = int(np.ceil(n_samples / len(gyr)))
    return (
        *(np.ascontiguousarray(np.tile(x, (repeats, 1))) for x in (gyr, acc, mag)),
        fs_hz,
        f"{source}, repeated {repeats} times",
    )


def samples_per_second(function, n_samples: int, repeats: int):
    """Best rate over ``repeats`` calls, and the output of the last call."""
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        output = function()
        best = min(best, time.perf_counter() - start)
    return n_samples / best, output


def machine_description() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{cpu}, {os.cpu_count()} logical cores, {platform.system()} {platform.machine()}; "
        f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, "
        f"numba {numba.__version__}; single-threaded"
    )


def run(args) -> str:
    gyr, acc, mag, fs_hz, source = load_input(args.data, args.trial, args.samples)
    n_total = len(gyr)
    n_ref = min(args.reference_samples, n_total)
    warnings.simplefilter("ignore", ori.InputQualityWarning)  # BROAD has a few gaps; same for everyone

    rows = [row for row in ROWS if not args.only or row[0] in args.only or row[0] == "vqf_9d"]
    compiled = [name for name in COMPILED if any(row[0] == name for row in rows)]
    for name in compiled:
        ori.ESTIMATORS[name](gyr[:100], acc[:100], mag[:100], fs_hz=fs_hz)  # compile or load the kernels
        ori.ESTIMATORS[name](gyr[:100], acc[:100], None, fs_hz=fs_hz)

    results = {}
    reference_outputs = {}
    for name, implementation, slow in rows:
        if implementation.startswith("limbkit reference"):
            estimator = ori.REFERENCE_ESTIMATORS[name]
        else:
            estimator = ori.ESTIMATORS[name]
        n = n_ref if slow else n_total
        repeats = 1 if slow else args.repeats
        rates = []
        for magnetometer in (mag, None):
            if magnetometer is None and name in ori.NEEDS_MAGNETOMETER:
                rates.append(np.nan)
                continue
            if name == "vqf_6d" and magnetometer is not None:
                rates.append(np.nan)  # the 6D filter ignores the magnetometer: one column is enough
                continue
            m = None if magnetometer is None else magnetometer[:n]

            def call(estimator=estimator, n=n, m=m):
                return estimator(gyr[:n], acc[:n], m, fs_hz=fs_hz)

            rate, output = samples_per_second(call, n, repeats)
            rates.append(rate)
            if implementation.startswith("limbkit reference"):
                reference_outputs[(name, magnetometer is not None)] = output
        results[(name, implementation)] = (rates, n)
        print(f"  timed {name:26s} {implementation:32s} on {n} samples", file=sys.stderr, flush=True)

    vqf_9d_rate = results[("vqf_9d", "vqf (C++)")][0][0]
    equivalence = {}
    for name in compiled:
        errors = []
        for magnetometer in (mag[:n_ref], None):
            reference = reference_outputs[(name, magnetometer is not None)]
            fast = ori.ESTIMATORS[name](gyr[:n_ref], acc[:n_ref], magnetometer, fs_hz=fs_hz)
            errors.append(float(np.abs(fast - reference).max()))
        equivalence[name] = errors

    def fmt(rate):
        return "-" if not np.isfinite(rate) else f"{rate:,.0f}"

    lines = [
        "## Orientation estimators: throughput",
        "",
        f"Input: {source}: {n_total:,} samples (9D = with magnetometer, 6D = without).",
        f"Machine: {machine_description()}.",
        f"Per-sample Python implementations timed on the first {n_ref} samples (rate extrapolated); the others on "
        f"all {n_total}, best of {args.repeats}. Ratio = 9D rate (6D where there is no 9D) / VQF 9D rate.",
        "",
        "| estimator | implementation | samples/s 9D | samples/s 6D | ratio to vqf 9D | timed on |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for name, implementation, _ in rows:
        (rate_9d, rate_6d), n = results[(name, implementation)]
        headline = rate_9d if np.isfinite(rate_9d) else rate_6d
        lines.append(
            f"| {name} | {implementation} | {fmt(rate_9d)} | {fmt(rate_6d)} | {headline / vqf_9d_rate:.3g} | {n:,} |"
        )
    lines += [
        "",
        f"Largest |fast - reference| over the {n_ref}-sample slice (quaternion components):",
        "",
        "| estimator | 9D | 6D |",
        "|---|---:|---:|",
    ]
    for name, (error_9d, error_6d) in equivalence.items():
        lines.append(f"| {name} | {error_9d:.1e} | {error_6d:.1e} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA, help="folder of the BROAD .mat trials")
    parser.add_argument("--trial", default=DEFAULT_TRIAL, help="trial file name")
    parser.add_argument("--samples", type=int, default=1_000_000, help="minimum length of the long input")
    parser.add_argument("--reference-samples", type=int, default=10_000, help="slice for the slow implementations")
    parser.add_argument("--repeats", type=int, default=3, help="timing repeats (best kept) for the fast ones")
    parser.add_argument("--markdown", type=Path, help="also write the table to this file")
    parser.add_argument(
        "--only",
        action="append",
        metavar="NAME",
        help="time only this estimator (repeatable; VQF 9D, the yardstick, is always timed)",
    )
    args = parser.parse_args(argv)
    table = run(args)
    print(table)
    if args.markdown:
        args.markdown.write_text(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
