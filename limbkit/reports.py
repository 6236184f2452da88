"""Notebook execution, HTML rendering and ``limbkit reproduce``; the figure style of the notebooks.

``limbkit reproduce`` (:func:`reproduce`) executes every ``notebooks/NN_*.ipynb`` in place, renders each to
``reports/<name>.html`` and writes ``reports/summary.md`` and ``reports/index.html`` (:func:`write_summary`):
one table with a row for every number of the paper (:mod:`limbkit.paper`) beside what limbkit measured, and a
second table for results the paper does not have (validations on real public data).

What the notebooks record, where results go and when two results agree is :mod:`limbkit.results` (its names are
importable from here too: ``reports.record``, ``reports.output_path`` ...). The judging summary is
:mod:`limbkit.summary`, the seed study :mod:`limbkit.study`, the offline pages :mod:`limbkit.report_assets`.

Provenance (:mod:`limbkit.provenance`: limbkit version, git commit, date, Python, numpy and its SIMD level, the
CPU numba compiles for) is stamped by :func:`reproduce` into every results file it writes and shown in
``summary.md`` and ``index.html``.

Heavy modules (nbclient, nbconvert, matplotlib) are imported only by the functions that need them.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from limbkit import report_assets, study, summary
from limbkit.manifest import contents_agree
from limbkit.provenance import provenance
from limbkit.results import (
    NOT_REPRODUCED,
    PUBLISH_ENV_VAR,
    REPORTS_ENV_VAR,
    RESULTS_RTOL,
    SCRATCH_ENV_VAR,
    RecordedResult,
    collect_results,
    format_value,
    input_path,
    is_publishing,
    load_document,
    load_provenance,
    load_results,
    output_path,
    published_folder,
    publishing,
    record,
    reports_folder,
    results_path,
    results_provenance,
    scratch_folder,
    temporary_environment,
    values_agree,
    write_json_atomic,
)

__all__ = [
    "NOT_REPRODUCED",
    "PUBLISH_ENV_VAR",
    "REPORTS_ENV_VAR",
    "RESULTS_RTOL",
    "SCRATCH_ENV_VAR",
    "RecordedResult",
    "collect_results",
    "format_value",
    "input_path",
    "is_publishing",
    "load_provenance",
    "load_results",
    "output_path",
    "published_folder",
    "publishing",
    "record",
    "reports_folder",
    "results_path",
    "results_provenance",
    "scratch_folder",
    "values_agree",
    "write_json_atomic",
    "NOTEBOOK_PATTERN",
    "NotebookExecutionError",
    "execute_notebooks",
    "render_html",
    "write_summary",
    "ReproduceResult",
    "reproduce",
    "DEVICE_COLORS",
    "use_style",
]

NOTEBOOK_PATTERN = "[0-9][0-9]_*.ipynb"
"""The notebooks :func:`reproduce` runs, in name order."""


class NotebookExecutionError(RuntimeError):
    """A notebook failed to execute; the message names the notebook and the cell."""

    def __init__(self, message: str, *, notebook: Path, cell_index: int | None):
        super().__init__(message)
        self.notebook = notebook
        self.cell_index = cell_index


# ---------------------------------------------------------------------------------------------------------------
# Executing and rendering notebooks.
# ---------------------------------------------------------------------------------------------------------------


def _first_line(source: str) -> str:
    for line in source.splitlines():
        if line.strip():
            return line.strip()[:80]
    return ""


def _execute_one(path: Path, timeout_s: float) -> None:
    """Execute one notebook in place in its own folder with the ``python3`` kernel."""
    # nbformat and nbclient are heavy: loaded by the functions that run notebooks, not by record().
    import nbformat
    from nbclient import NotebookClient

    path = Path(path).resolve()
    try:
        notebook = nbformat.read(path, as_version=4)
    except Exception as exc:  # nbformat raises several unrelated types for a broken file
        raise NotebookExecutionError(
            f"{path.name}: cannot read the notebook: {exc}", notebook=path, cell_index=None
        ) from exc
    current = {"index": None}

    def on_cell_start(cell, cell_index, **_):
        current["index"] = cell_index

    client = NotebookClient(
        notebook,
        timeout=timeout_s,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
        on_cell_start=on_cell_start,
        record_timing=False,  # no execution timestamps in committed notebooks: re-running must not churn them
        coalesce_streams=True,  # one stdout output per cell, however the kernel happened to flush it
    )
    try:
        client.execute()
    except Exception as exc:
        index = current["index"]
        if index is None:
            where = "before the first cell (kernel start-up)"
        else:
            where = f"cell {index} (0-based; starts {_first_line(notebook.cells[index].source)!r})"
        # The notebook on disk is left as it was: a failed run must not replace committed outputs.
        raise NotebookExecutionError(f"{path.name}: {where} failed:\n{exc}", notebook=path, cell_index=index) from exc
    nbformat.write(notebook, path)


def execute_notebooks(paths: Iterable[Path | str], *, timeout_s: float = 1800, progress: bool = True) -> list[Path]:
    """Execute notebooks in place, in the order given.

    Each runs in a fresh ``python3`` kernel (the ipykernel of the running interpreter) with its own folder as
    working directory. On the first failure execution stops.

    Parameters
    ----------
    paths : iterable of path
        Notebooks (``.ipynb``).
    timeout_s : float
        Per-cell timeout.
    progress : bool
        Show a progress bar over the notebooks.

    Returns
    -------
    list of pathlib.Path
        The executed notebooks.

    Raises
    ------
    NotebookExecutionError
        Naming the notebook and the failing cell (index and first line), with the kernel's traceback.
    """
    paths = [Path(p) for p in paths]
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        raise FileNotFoundError(f"notebook(s) not found: {', '.join(missing)}")
    with tqdm(paths, unit="notebook", desc="executing", disable=not progress) as bar:
        for path in bar:
            bar.set_postfix_str(path.name)
            _execute_one(path, timeout_s)
    return paths


def render_html(notebook_path: Path | str, out_dir: Path | str) -> Path:
    """Render a (executed) notebook to ``<out_dir>/<name>.html`` with nbconvert, images embedded and what the page
    loads (MathJax) copied into ``<out_dir>/assets/``, so it opens offline (:mod:`limbkit.report_assets`); a
    published reports folder only while publishing, see :func:`output_path`.

    Returns
    -------
    pathlib.Path
        The HTML file.
    """
    import nbformat

    notebook_path = Path(notebook_path)
    out_dir = output_path(out_dir)
    notebook = nbformat.read(notebook_path, as_version=4)
    exporter = report_assets.html_exporter()
    body, _ = exporter.from_notebook_node(
        notebook, resources={"metadata": {"name": notebook_path.stem, "path": str(notebook_path.parent)}}
    )
    out_dir.mkdir(parents=True, exist_ok=True)
    report_assets.copy_assets(out_dir)
    target = out_dir / f"{notebook_path.stem}.html"
    target.write_text(report_assets.make_offline(body), encoding="utf-8")
    return target


# ---------------------------------------------------------------------------------------------------------------
# The summary.
# ---------------------------------------------------------------------------------------------------------------


def write_summary(
    results_dir: Path | str, out_dir: Path | str, *, provenance_record: dict | None = None
) -> tuple[Path, Path]:
    """Write ``summary.md`` and ``index.html``: the paper's numbers judged against limbkit's
    (:func:`limbkit.summary.write_summary`, which documents the table, the verdicts and the forest plot).
    """
    return summary.write_summary(results_dir, out_dir, provenance_record=provenance_record)


# ---------------------------------------------------------------------------------------------------------------
# Reproduce everything.
# ---------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ReproduceResult:
    """What :func:`reproduce` produced."""

    notebooks: tuple[Path, ...]
    html: tuple[Path, ...]
    summary_md: Path
    index_html: Path


def _select_notebooks(root: Path, notebooks: Sequence[str | Path] | None) -> list[Path]:
    folder = root / "notebooks"
    if notebooks is None:
        return sorted(folder.glob(NOTEBOOK_PATTERN))
    chosen = []
    for item in notebooks:
        candidate = Path(item)
        if not candidate.is_absolute() and not candidate.is_file():
            name = candidate.name if candidate.suffix == ".ipynb" else f"{candidate.name}.ipynb"
            candidate = folder / name
        if not candidate.is_file():
            available = ", ".join(p.stem for p in sorted(folder.glob(NOTEBOOK_PATTERN))) or "none"
            raise FileNotFoundError(f"notebook {str(item)!r} not found in {folder}; available: {available}")
        chosen.append(candidate)
    return chosen


def _execute_fresh(path: Path, results_file: Path, timeout_s: float, provenance_record: dict | None = None) -> None:
    """Execute one notebook so that its results file holds exactly what this run recorded, stamped with
    ``provenance_record`` (when given and the notebook recorded anything).

    Rows recorded by an earlier run (say under another data source) would otherwise linger in the summary. The
    old file is kept aside and put back if the notebook fails, so a failed run loses nothing.
    """
    kept = results_file.with_name(results_file.name + ".previous")
    if results_file.exists():
        results_file.replace(kept)
    try:
        _execute_one(path, timeout_s)
    except BaseException:
        if kept.exists():
            kept.replace(results_file)
        raise
    kept.unlink(missing_ok=True)
    if provenance_record is not None and results_file.is_file():
        write_json_atomic(results_file, {**load_document(results_file), "provenance": provenance_record})


def reproduce(
    repo_root: Path | str,
    *,
    notebooks: Sequence[str | Path] | None = None,
    progress: bool = True,
    timeout_s: float = 1800,
    seeds: int = 20,
    jobs: int | None = None,
) -> ReproduceResult:
    """Execute the notebooks, render them into ``reports/`` and write the summary.

    The one writer of the published ``reports/`` folder (:func:`publishing`). The provenance of the run
    (:func:`limbkit.provenance.provenance`, gathered before the first notebook starts) is stamped into each
    results file written and shown in ``summary.md`` and ``index.html``.

    Parameters
    ----------
    repo_root : path
        The repository (holding ``notebooks/`` and ``reports/``).
    notebooks : sequence of str or path, optional
        Only these (names such as ``"02_turntable_gyro"`` or paths); default every ``notebooks/NN_*.ipynb``
        in name order.
    progress : bool
        Progress bar over the notebooks.
    timeout_s : float
        Per-cell timeout.
    seeds : int
        Seeds of the twin in the seed study (:mod:`limbkit.study`), seed 0 (the notebooks' own run) included;
        1 runs no study. Seeds stored under ``reports/results/seed_study/`` by the same code are reused. The study
        runs only with every notebook (``notebooks`` None).
    jobs : int, optional
        Seeds at a time (default: every core).

    Returns
    -------
    ReproduceResult
    """
    root = Path(repo_root).resolve()
    reports = root / "reports"
    chosen = _select_notebooks(root, notebooks)
    rendered = []
    stamp = provenance(root)
    # The kernels inherit the environment: point record() at this repository's reports whatever the caller's
    # working directory or own $LIMBKIT_REPORTS, and let it write there; figures go inline into the notebooks
    # whatever backend the caller chose for itself (make exports Agg for the tests).
    kernel_environment = {
        REPORTS_ENV_VAR: str(reports),
        PUBLISH_ENV_VAR: str(reports),
        "MPLBACKEND": "module://matplotlib_inline.backend_inline",
    }
    with (
        temporary_environment(kernel_environment),
        tqdm(chosen, unit="notebook", desc="reproduce", disable=not progress) as bar,
    ):
        for path in bar:
            bar.set_postfix_str(path.name)
            results_file = results_path(path, reports)
            html_file = reports / f"{path.stem}.html"
            stored = sorted((reports / "results").glob("*.json"))
            before = {p: p.read_bytes() for p in (path, html_file, results_file, *stored) if p.is_file()}
            _execute_fresh(path, results_file, timeout_s, stamp)
            rendered.append(render_html(path, reports))
            _keep_what_agrees(before, path, results_file)
    if notebooks is None and seeds > 1 and study.has_study_notebooks(root / "notebooks"):
        with publishing(reports):
            study.run_study(
                reports / "results",
                root / "notebooks",
                seeds=range(1, seeds),
                jobs=jobs,
                code_version=study.code_version(root),
                progress=progress,
                seed0_rows=collect_results(reports / "results"),
            )
    with temporary_environment(kernel_environment):
        summary_md, index_html = write_summary(
            reports / "results", reports, provenance_record=_newest_provenance(reports / "results", stamp)
        )
    return ReproduceResult(tuple(chosen), tuple(rendered), summary_md, index_html)


def _cell_sources(notebook: bytes) -> list | None:
    try:
        return [(c.get("cell_type"), c.get("source")) for c in json.loads(notebook.decode("utf-8"))["cells"]]
    except (ValueError, KeyError, TypeError):
        return None


def _keep_what_agrees(before: dict[Path, bytes], notebook: Path, results_file: Path) -> None:
    """Put back each published file whose new version says the same (a rerun on the same or another processor).

    A results file is kept when its rows agree within :data:`RESULTS_RTOL` and it carries a provenance, which then
    still names the run that produced those numbers; a stored result the notebook recomputed (a benchmark of
    ``reports/results/``) when all its values agree within that tolerance. The executed notebook and its page are
    kept when the notebook's cells are the same and the outputs agree by value within :mod:`limbkit.manifest`'s
    tolerance (the same text, its numbers equal). So rerunning ``reproduce`` on an unchanged tree leaves
    ``git status`` clean.
    """
    same_cells = notebook in before and _cell_sources(before[notebook]) == _cell_sources(notebook.read_bytes())
    for path, old in before.items():
        if not path.is_file():
            continue
        if path.suffix == ".json" and path != results_file:  # a stored result the notebook recomputed
            try:
                if values_agree(json.loads(old.decode("utf-8")), load_document(path)):
                    path.write_bytes(old)
            except ValueError:
                pass
            continue
        if path != results_file and not same_cells:
            continue
        if path == results_file:
            previous = json.loads(old.decode("utf-8"))
            current = load_document(path)
            if (
                isinstance(previous.get("provenance"), dict)
                and values_agree(previous.get("results"), current.get("results"))
                and previous.get("notebook") == current.get("notebook")
            ):
                path.write_bytes(old)
            continue
        if contents_agree(old, path.read_bytes(), path.name):
            path.write_bytes(old)


def _newest_provenance(results_dir: Path, fallback: dict) -> dict:
    """The provenance of the most recently produced results file (the run's own when none has one)."""
    stamps = [s for s in results_provenance(results_dir).values() if s and s.get("date_utc")]
    return max(stamps, key=lambda s: s["date_utc"]) if stamps else fallback


# ---------------------------------------------------------------------------------------------------------------
# Figure style.
# ---------------------------------------------------------------------------------------------------------------

DEVICE_COLORS: dict[str, str] = {
    "truth": "#000000",
    "mtx": "#0072B2",
    "psmove": "#D55E00",
    "wiimote": "#009E73",
    "phone": "#CC79A7",
}
"""One colour per tracking system (Okabe-Ito palette, readable with colour-vision deficiencies)."""

_CYCLE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")


def use_style() -> None:
    """Set readable matplotlib defaults for limbkit's figures (size, fonts, grid, colour-blind-safe colours).

    Deterministic SVG output (fixed hash salt) keeps re-executed notebooks free of spurious diffs. Labelling
    axes with units remains each figure's job.
    """
    import matplotlib as mpl  # heavy: only notebooks that draw set the style
    from cycler import cycler

    mpl.rcParams.update(
        {
            "figure.figsize": (7.0, 4.0),
            "figure.dpi": 110,
            "savefig.dpi": 150,
            "figure.constrained_layout.use": True,
            "font.size": 10,
            "axes.titlesize": 11,
            "axes.labelsize": 10,
            "legend.fontsize": 9,
            "axes.grid": True,
            "grid.alpha": 0.3,
            "axes.spines.top": False,
            "axes.spines.right": False,
            "axes.prop_cycle": cycler(color=list(_CYCLE)),
            "lines.linewidth": 1.4,
            "legend.frameon": False,
            "svg.hashsalt": "limbkit",
            "image.cmap": "viridis",
        }
    )
