"""The twin over many seeds: every synthetic result of the notebooks as a distribution (SIMULATED data).

One seed of the digital twin is one draw of everything random in it: each unit's error parameters, each power-up's
biases, the noise, the strap misalignment, the soft-tissue wobble, the clocks. A number from seed 0 alone says
nothing of how far another draw would move it. :func:`run_study` therefore simulates the whole twin dataset for
each of ``seeds`` (``limbkit simulate`` with that seed), calibrates it (``limbkit calibrate``) and executes the
paper's notebooks on it with papermill, their ``RAW``/``CALIBRATED`` parameters pointing at that seed's data. The
notebooks are the experiments: what they record for seed 0 (the tour dataset in ``data/raw``) is exactly what
they record for every other seed, by the same code. Seeds run in parallel worker processes (one notebook kernel
each); each seed's rows are kept in ``reports/results/seed_study/seed-<n>.json`` as they finish, so an interrupted
study resumes where it stopped and a rerun with unchanged code only fills in missing seeds.

:func:`summarise` turns the rows into one distribution per (experiment, metric, device): mean, SD, and the 2.5 and
97.5 percentiles of the seeds (the 95 % interval of a new draw of the twin), and whether the paper's value is in
it. Rows recorded from real data (the same on every seed) are not part of the study.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import tempfile
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from limbkit.provenance import provenance
from limbkit.results import (
    PUBLISH_ENV_VAR,
    REPORTS_ENV_VAR,
    SCRATCH_ENV_VAR,
    collect_results,
    output_path,
    values_agree,
    write_json_atomic,
)

STUDY_NOTEBOOKS = (
    "01_static_calibration",
    "02_turntable_gyro",
    "03_goniometer_accuracy",
    "04_roll_filter_comparison",
    "05_range_of_motion",
    "06_nine_hole_peg",
    "07_bean_bag",
    "08_test_retest",
)
"""The notebooks whose synthetic rows the study repeats (00 describes the dataset, 09-10 are real data only)."""

DEFAULT_SEEDS = tuple(range(1, 20))
"""The seeds the study runs; seed 0 is the tour dataset (``data/raw``), whose rows are the published notebooks'
own, so that with it every synthetic number has 20 draws."""

STUDY_FOLDER = "seed_study"
"""Sub-folder of the results folder holding one file per seed."""


_SEEDED = ("05_range_of_motion", "06_nine_hole_peg", "07_bean_bag", "08_test_retest")
"""Notebooks with a ``SEED`` parameter (they simulate an arm session in memory when the data lacks it)."""


def _parameters(notebook: str, raw: Path, calibrated: Path, seed: int) -> dict:
    """Papermill parameters that point a notebook at one seed's dataset (its twin mode: ``data_dir`` stays None)."""
    common = {"SEED": seed} if notebook in _SEEDED else {}
    if notebook in ("06_nine_hole_peg", "07_bean_bag"):
        return {**common, "DATA_ROOT": str(raw), "CALIBRATION_DIR": str(calibrated / "calibration")}
    parameters = {**common, "RAW": str(raw), "CALIBRATED": str(calibrated)}
    if notebook == "01_static_calibration":
        parameters.pop("CALIBRATED")
    return parameters


def _synthetic(rows: Iterable[dict]) -> list[dict]:
    return [row for row in rows if row.get("synthetic")]


def run_seed(
    seed: int,
    notebooks_dir: Path | str,
    work_dir: Path | str,
    *,
    notebooks: Sequence[str] = STUDY_NOTEBOOKS,
    kernel_name: str = "python3",
    timeout_s: float = 1800.0,
) -> dict:
    """Simulate, calibrate and run the notebooks for one seed; return ``{"seed", "rows", "seconds", "failed"}``.

    ``rows`` are the synthetic rows the notebooks recorded (as :func:`limbkit.results.record` writes them). A
    notebook that fails is named in ``failed`` with its error's first line; the others still run.
    """
    import papermill  # a peer library, needed only to run the study

    from limbkit.pipeline.calibrate import calibrate_dataset

    # The simulator is heavy and only a seed run needs it; every notebook imports this module through reports.
    from limbkit.sim.experiments import simulate_dataset

    started = time.monotonic()
    work = Path(work_dir) / f"seed-{seed}"
    if work.exists():
        shutil.rmtree(work)
    raw, calibrated, reports, scratch, executed = (
        work / "raw",
        work / "calibrated",
        work / "reports",
        work / "scratch",
        work / "executed",
    )
    for folder in (reports / "results", scratch, executed):
        folder.mkdir(parents=True)
    simulate_dataset(raw, seed=seed, progress=False)
    calibrate_dataset(raw, calibrated, jobs=1, progress=False)
    # The kernels inherit this process's environment: their record() calls land in this seed's own reports folder
    # (not a published one: no pyproject.toml beside it), never in the repository's reports/.
    # The kernels' own chatter (connection warnings) goes to a log of this seed, not to the terminal running the
    # study's progress bar: a worker process owns its stderr.
    log = open(work / "kernels.log", "ab")  # noqa: SIM115 (kept open for the kernels' lifetime, closed below)
    saved_stderr = os.dup(2)
    os.dup2(log.fileno(), 2)
    saved = {name: os.environ.get(name) for name in (REPORTS_ENV_VAR, PUBLISH_ENV_VAR, SCRATCH_ENV_VAR)}
    os.environ[REPORTS_ENV_VAR] = str(reports)
    os.environ[SCRATCH_ENV_VAR] = str(scratch)
    os.environ.pop(PUBLISH_ENV_VAR, None)
    failed = {}
    try:
        for name in notebooks:
            try:
                papermill.execute_notebook(
                    str(Path(notebooks_dir) / f"{name}.ipynb"),
                    str(executed / f"{name}.ipynb"),
                    parameters=_parameters(name, raw, calibrated, seed),
                    cwd=str(notebooks_dir),
                    kernel_name=kernel_name,
                    progress_bar=False,
                    log_output=False,
                    execution_timeout=timeout_s,
                )
            except Exception as exc:  # one broken notebook must not lose the seed's other rows
                failed[name] = (
                    f"{exc.ename}: {exc.evalue}" if hasattr(exc, "ename") else f"{type(exc).__name__}: {exc}"
                )[:500]
    finally:
        os.dup2(saved_stderr, 2)
        os.close(saved_stderr)
        log.close()
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
    rows = _synthetic(collect_results(reports / "results"))
    shutil.rmtree(work, ignore_errors=True)
    return {"seed": seed, "rows": rows, "seconds": round(time.monotonic() - started, 1), "failed": failed}


def has_study_notebooks(notebooks_dir: Path | str) -> bool:
    """Whether ``notebooks_dir`` holds every notebook of :data:`STUDY_NOTEBOOKS` (a repository of limbkit)."""
    return all((Path(notebooks_dir) / f"{name}.ipynb").is_file() for name in STUDY_NOTEBOOKS)


def code_version(repo_root: Path | str) -> str:
    """A digest of what a seed's results depend on: the package's source, the code cells of the study's
    notebooks and the pinned environment. A stored seed of another digest is recomputed.
    """
    root = Path(repo_root)
    digest = hashlib.sha256()
    for path in sorted((root / "limbkit").rglob("*.py")) + [root / "environment.txt"]:
        if path.is_file():
            digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    for name in STUDY_NOTEBOOKS:
        notebook = json.loads((root / "notebooks" / f"{name}.ipynb").read_text(encoding="utf-8"))
        for cell in notebook["cells"]:
            if cell["cell_type"] == "code":
                digest.update("".join(cell["source"]).encode() + b"\0")
    return digest.hexdigest()[:16]


def study_folder(results_dir: Path | str) -> Path:
    """``<results_dir>/seed_study``: where the seeds' rows are stored."""
    return Path(results_dir) / STUDY_FOLDER


def _seed_file(results_dir: Path | str, seed: int) -> Path:
    return study_folder(results_dir) / f"seed-{seed}.json"


def load_seed_results(results_dir: Path | str) -> list[dict]:
    """Every stored seed's document, in seed order."""
    folder = study_folder(results_dir)
    documents = [json.loads(path.read_text(encoding="utf-8")) for path in folder.glob("seed-*.json")]
    return sorted(documents, key=lambda d: d["seed"])


def sentinel_agrees(results_dir: Path | str, seed0_rows: Sequence[dict]) -> bool:
    """Whether the stored seed study's own seed-0 run (``seed-0.json``, computed with the stored seeds' code) found
    exactly the synthetic rows the notebooks find now (``seed0_rows``, within the results' tolerance).

    Seed 0 is the sentinel: when the code changed (another digest) but seed 0 still gives the same values for every
    row, the change does not touch what the study measures, and the stored seeds stand.
    """
    path = _seed_file(results_dir, 0)
    if not path.is_file():
        return False
    stored = {
        (r["experiment"], r["metric"], r["device"]): r.get("value")
        for r in json.loads(path.read_text(encoding="utf-8"))["rows"]
    }
    now = {(r["experiment"], r["metric"], r["device"]): r.get("value") for r in _synthetic(seed0_rows)}
    return stored.keys() == now.keys() and all(values_agree(now[key], stored[key]) for key in now)


def run_study(
    results_dir: Path | str,
    notebooks_dir: Path | str,
    *,
    seeds: Iterable[int] = DEFAULT_SEEDS,
    jobs: int | None = None,
    code_version: str = "",
    force: bool = False,
    progress: bool = True,
    kernel_name: str = "python3",
    seed0_rows: Sequence[dict] | None = None,
) -> list[dict]:
    """Run :func:`run_seed` for each seed not yet stored with this ``code_version``, ``jobs`` at a time.

    Parameters
    ----------
    results_dir : path
        The results folder (``reports/results``); seeds are stored under ``seed_study/``.
    notebooks_dir : path
        The folder of the notebooks.
    seeds : iterable of int
        The seeds (default 0-19).
    jobs : int, optional
        Seeds at a time (default: the number of cores).
    code_version : str
        What the stored seeds must have been computed with (e.g. the git commit of the code and notebooks); a
        stored seed of another version is recomputed.
    force : bool
        Recompute every seed.
    seed0_rows : sequence of dict, optional
        The rows the notebooks recorded for seed 0 just now. When the stored seed-0 run agrees with them
        (:func:`sentinel_agrees`), stored seeds of another ``code_version`` are kept; otherwise they are recomputed
        (with seed 0 again, the next run's sentinel).

    Returns
    -------
    list of dict
        Every seed's document (stored and new), in seed order.
    """
    seeds = sorted(set(int(s) for s in seeds))
    trusted = seed0_rows is not None and sentinel_agrees(results_dir, seed0_rows)
    if seed0_rows is not None and not trusted:
        seeds = sorted({0, *seeds})  # the new sentinel
    todo = []
    for seed in seeds:
        path = _seed_file(results_dir, seed)
        if force or not path.is_file():
            todo.append(seed)
            continue
        stored = json.loads(path.read_text(encoding="utf-8"))
        if (stored.get("code_version") != code_version and not trusted) or stored.get("failed"):
            todo.append(seed)
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(todo) or 1))
    commit = provenance(Path(notebooks_dir).resolve().parent).get("git_commit", "unknown")
    with tempfile.TemporaryDirectory(prefix="limbkit-study-") as work, ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {
            pool.submit(run_seed, seed, Path(notebooks_dir).resolve(), work, kernel_name=kernel_name): seed
            for seed in todo
        }
        for future in tqdm(
            as_completed(futures), total=len(futures), desc="seed study", unit="seed", disable=not progress
        ):
            document = {**future.result(), "code_version": code_version, "git_commit": commit}
            write_json_atomic(output_path(_seed_file(results_dir, document["seed"])), document)
    return [d for d in load_seed_results(results_dir) if d["seed"] in seeds]


@dataclass(frozen=True)
class Distribution:
    """One synthetic result over the seeds of the twin.

    Attributes
    ----------
    experiment, metric, device, unit : str
        As recorded by the notebook.
    values : tuple of float
        One value per seed (seeds where the notebook recorded it), in seed order.
    seeds : tuple of int
        The seeds of ``values``.
    """

    experiment: str
    metric: str
    device: str
    unit: str
    values: tuple[float, ...]
    seeds: tuple[int, ...]

    @property
    def n(self) -> int:
        """Number of seeds."""
        return len(self.values)

    @property
    def mean(self) -> float:
        """Mean over the seeds (NaN without any)."""
        return float(np.mean(self.values)) if self.values else math.nan

    @property
    def sd(self) -> float:
        """Sample SD over the seeds (NaN with fewer than two)."""
        return float(np.std(self.values, ddof=1)) if self.n > 1 else math.nan

    @property
    def interval(self) -> tuple[float, float]:
        """The 2.5 and 97.5 percentiles of the seeds (linear interpolation): where 95 % of new draws fall."""
        if not self.values:
            return (math.nan, math.nan)
        low, high = np.percentile(self.values, [2.5, 97.5])
        return (float(low), float(high))

    def contains(self, value: float, sd: float | None = None) -> bool:
        """Whether ``value`` (or ``value +- sd``, the paper's spread) overlaps the 95 % interval."""
        low, high = self.interval
        spread = sd or 0.0
        return value + spread >= low and value - spread <= high


def summarise(documents: Iterable[dict]) -> dict[tuple[str, str, str], Distribution]:
    """``(experiment, metric, device) -> Distribution`` over the seeds' rows."""
    values: dict[tuple[str, str, str], list[tuple[int, float, str]]] = {}
    for document in documents:
        for row in document["rows"]:
            value = row.get("value")
            if value is None or not math.isfinite(float(value)):
                continue
            key = (row["experiment"], row["metric"], row["device"])
            values.setdefault(key, []).append((int(document["seed"]), float(value), row.get("unit", "")))
    out = {}
    for key, entries in values.items():
        entries.sort()
        out[key] = Distribution(
            *key, unit=entries[0][2], values=tuple(v for _, v, _ in entries), seeds=tuple(s for s, _, _ in entries)
        )
    return out
