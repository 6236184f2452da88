"""Throughput of ``limbkit process``: recordings per minute against the number of workers, local pool and Dask.

The arm-task sessions of the simulated dataset (``data/calibrated``, synthetic; ``make data``) are copied into a
temporary dataset and processed from scratch (``force=True``) with a local process pool of 1 and 2 workers and
with a ``distributed.LocalCluster`` of 1 and 2 worker processes. One untimed run first fills numba's cache. A
recording is one sensor recording of a session (the truth is not counted: it is never processed).

Usage: ``python benchmarks/process.py [--data DIR] [--workers 1 2] [--repeats N] [--markdown FILE]``.
Never part of the tests; the figures depend on the machine (and on what else runs on it). One local worker runs
in this process, already warm; a pool or a cluster pays for starting its workers (imports, numba's cache) in
every timed run, which is most of the difference on a small dataset.
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

from limbkit.pipeline import process

REPO = Path(__file__).resolve().parents[1]
TASKS = ("abductionHealthy", "abductionPatient", "ninePeg", "beanBag")
PLACEMENTS = {"psmove1": "upperarm", "psmove2": "forearm", "mtx1": "upperarm", "mtx2": "forearm,x=proximal,z=anterior"}


def make_dataset(source: Path, target: Path) -> tuple[int, int]:
    """Copy the arm-task sessions; returns the numbers of sensor recordings (truth excluded) and of sessions."""
    motion = source / "sub-bench" / "motion"
    files = [p for task in TASKS for p in sorted(motion.glob(f"*_task-{task}_*"))]
    if not files:
        sys.exit(f"{source} has no arm-task recordings: run `make data`")
    (target / "sub-bench" / "motion").mkdir(parents=True)
    for name in (
        "dataset_description.json",
        "README.md",
        "participants.tsv",
        "participants.json",
        "sub-bench/sub-bench_scans.tsv",
    ):
        if (source / name).is_file():
            shutil.copyfile(source / name, target / name)
    if (source / "calibration").is_dir():
        shutil.copytree(source / "calibration", target / "calibration")
    for path in files:
        shutil.copyfile(path, target / "sub-bench" / "motion" / path.name)
    motions = [p.name for p in files if p.name.endswith("_motion.tsv")]
    sessions = {name.replace(name.split("_tracksys-")[1].split("_")[0], "") for name in motions}
    return sum(1 for name in motions if "_tracksys-truth" not in name), len(sessions)


def timed(function, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=REPO / "data" / "calibrated")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--repeats", type=int, default=1, help="best of N runs per row")
    parser.add_argument("--markdown", type=Path, help="also write the table here")
    args = parser.parse_args(argv)

    import distributed  # optional (the dask extra), needed only by this benchmark

    rows = []
    with tempfile.TemporaryDirectory(prefix="limbkit-bench-process-") as tmp:
        dataset = Path(tmp) / "in"
        n_recordings, n_sessions = make_dataset(args.data, dataset)
        process(dataset, Path(tmp) / "warm", placements=PLACEMENTS, jobs=1, progress=False)  # numba cache
        for workers in args.workers:
            out = Path(tmp) / f"pool{workers}"
            run = functools.partial(
                process, dataset, out, placements=PLACEMENTS, jobs=workers, progress=False, force=True
            )
            seconds = timed(run, args.repeats)
            rows.append(("local process pool", workers, seconds))
        for workers in args.workers:
            out = Path(tmp) / f"dask{workers}"
            with (
                distributed.LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
                ) as cluster,
                distributed.Client(cluster) as client,
            ):
                client.run(lambda: __import__("limbkit.pipeline.run"))
                run = functools.partial(
                    process, dataset, out, placements=PLACEMENTS, scheduler=client, progress=False, force=True
                )
                seconds = timed(run, args.repeats)
            rows.append(("Dask LocalCluster", workers, seconds))

    header = (
        f"limbkit process: {n_recordings} sensor recordings in {n_sessions} sessions (simulated twin), "
        f"{os.cpu_count()} cores, {platform.processor() or platform.machine()}, Python "
        f"{platform.python_version()}"
    )
    base = {kind: seconds for kind, workers, seconds in rows if workers == min(args.workers)}
    lines = [header, "", "| executor | workers | time (s) | recordings / min | speed-up |", "|---|---:|---:|---:|---:|"]
    for kind, workers, seconds in rows:
        lines.append(
            f"| {kind} | {workers} | {seconds:.1f} | {60 * n_recordings / seconds:.1f} | {base[kind] / seconds:.2f} |"
        )
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        args.markdown.write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
