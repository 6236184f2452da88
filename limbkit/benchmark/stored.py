"""The benchmark results stored in ``reports/results/``: their file names, how they are written and read back.

The BROAD study writes ``broad_*.json`` (:data:`RESULT_FILES`), the smartphone study ``tyrex_benchmark.json``
(:data:`TYREX_RESULT_FILES`); :func:`load_stored` reads either back and :func:`runs_table` ranks the runs.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path

import pandas as pd

from limbkit.benchmark.trials import METRICS
from limbkit.results import input_path, output_path, reports_folder

RESULT_FILES = {
    "benchmark": "broad_benchmark.json",
    "grids": "broad_grids.json",
    "tuned": "broad_tuned_parameters.json",
    "cross_validation": "broad_cross_validation.json",
}
# plus broad_ahrs_madgwick.json and broad_ahrs_mahony.json from run_ahrs_check
"""What :func:`run_broad_benchmark` writes into the results folder."""


TYREX_RESULT_FILES = {"benchmark": "tyrex_benchmark.json"}
"""What :func:`limbkit.benchmark.run_tyrex_benchmark` writes into the results folder."""


def write_json(path: Path, document) -> None:
    """Write ``document`` to ``path`` atomically (into the scratch folder instead when ``path`` is in a published
    reports folder not being published, see :func:`limbkit.results.output_path`).
    """
    path = output_path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(json.dumps(document, indent=1, sort_keys=False, allow_nan=False) + "\n", encoding="utf-8")
    os.replace(temporary, path)


def load_stored(results_dir: Path | str | None = None, prefix: str = "broad") -> dict:
    """The documents written by :func:`run_broad_benchmark` (``prefix="broad"``) or :func:`run_tyrex_benchmark`
    (``prefix="tyrex"``): ``{"benchmark": ..., "grids": ..., "tuned": ...}`` for the files that exist.

    Raises
    ------
    FileNotFoundError
        When none exists (the message says how to compute them).
    """
    results_dir = Path(results_dir) if results_dir is not None else reports_folder() / "results"
    files = dict(RESULT_FILES) if prefix == "broad" else dict(TYREX_RESULT_FILES)
    if prefix == "broad":
        files.update({f"ahrs_{name}": f"broad_ahrs_{name}.json" for name in ("madgwick", "mahony")})
    out = {}
    for key, name in files.items():
        path = input_path(results_dir / name)
        if path.is_file():
            try:
                out[key] = json.loads(path.read_text(encoding="utf-8"))
            except json.JSONDecodeError as exc:
                raise ValueError(f"{path}: line {exc.lineno}: not valid JSON ({exc.msg})") from None
    if not out:
        raise FileNotFoundError(
            f"no stored {prefix} results in {results_dir}; compute them with "
            f"`python -m limbkit.benchmark --{prefix} --out {results_dir}`"
        )
    return out


def runs_table(document: Mapping, keys: Iterable[str] | None = None):
    """A ranking table from a stored ``broad_benchmark.json``: one row per run, mean total / heading /
    inclination RMSE over all trials and per group, sorted by the mean total RMSE.
    """
    rows = []
    for key, run in document["runs"].items():
        if keys is not None and key not in keys:
            continue
        row = {"run": key, "estimator": run["estimator"], "mag": "9D" if run["use_mag"] else "6D"}
        for group, means in run["means"].items():
            for metric in METRICS:
                row[f"{group}_{metric}"] = means[metric]
        rows.append(row)
    table = pd.DataFrame(rows)
    return table.sort_values("all_total_rmse_deg").reset_index(drop=True) if len(table) else table
