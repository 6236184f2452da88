"""The results registry: where reports live, what the notebooks record, and when two results agree.

A notebook records each key result with :func:`record`; the rows land in ``reports/results/<notebook>.json`` and
:func:`collect_results` gathers them. :func:`format_value` is how a number is shown; :func:`values_agree` is when a
rerun's results equal the published ones.

Where results go: the ``reports_dir`` argument, else ``$LIMBKIT_REPORTS``, else the ``reports/`` folder of the
repository the code runs in (the nearest folder above the working directory holding ``pyproject.toml``; a
notebook's working directory is its own folder).

Only ``limbkit reproduce`` (:func:`limbkit.reports.reproduce`) writes a repository's published ``reports/`` folder
(a ``reports`` folder beside a ``pyproject.toml``), and ``python -m limbkit.benchmark``, which computes the stored
benchmark results. Every other write aimed there (a notebook run by hand or by the tests, a test of broken code)
lands at the same place in the scratch folder ``$LIMBKIT_SCRATCH`` instead (default ``limbkit-scratch-<uid>`` in
the system's temporary folder), so the committed numbers change only when the results are published
(:func:`output_path`, :func:`publishing`). Reading is not redirected: a notebook reads the committed stored
results, or what this very process wrote into the scratch folder in their place (:func:`input_path`).
"""

from __future__ import annotations

import contextlib
import html
import json
import math
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path

from limbkit import paper as _paper
from limbkit._io import atomic_write_text
from limbkit.datasets import find_repo_root
from limbkit.manifest import floats_agree

REPORTS_ENV_VAR = "LIMBKIT_REPORTS"
"""Environment variable naming the reports folder (results go to ``$LIMBKIT_REPORTS/results/``)."""

PUBLISH_ENV_VAR = "LIMBKIT_PUBLISH"
"""Environment variable naming the published reports folder being written (set by :func:`publishing`)."""

SCRATCH_ENV_VAR = "LIMBKIT_SCRATCH"
"""Environment variable naming the scratch folder that takes writes aimed at a published reports folder."""

NOT_REPRODUCED = "not yet reproduced"

_KEY_FIELDS = ("experiment", "metric", "device", "data_source")


# ---------------------------------------------------------------------------------------------------------------
# Where reports live.
# ---------------------------------------------------------------------------------------------------------------


def reports_folder(reports_dir: Path | str | None = None) -> Path:
    """The reports folder: ``reports_dir``, else ``$LIMBKIT_REPORTS``, else ``<repository>/reports``.

    Raises
    ------
    FileNotFoundError
        When neither is given and no ``pyproject.toml`` is found above the working directory.
    """
    if reports_dir is not None:
        return Path(reports_dir)
    env = os.environ.get(REPORTS_ENV_VAR)
    if env:
        return Path(env)
    root = find_repo_root()
    if root is None:
        raise FileNotFoundError(
            f"no reports folder: pass reports_dir=, set ${REPORTS_ENV_VAR}, or run inside the repository "
            f"(no pyproject.toml found above {Path.cwd()})"
        )
    return root / "reports"


def published_folder(path: Path | str) -> Path | None:
    """The published reports folder holding ``path`` (a ``reports`` folder beside a ``pyproject.toml``, the
    folder itself included), or None.
    """
    resolved = Path(path).resolve()
    for folder in (resolved, *resolved.parents):
        if folder.name == "reports" and (folder.parent / "pyproject.toml").is_file():
            return folder
    return None


def is_publishing(folder: Path | str) -> bool:
    """Whether the published reports ``folder`` is being written now (inside :func:`publishing`)."""
    target = os.environ.get(PUBLISH_ENV_VAR)
    return bool(target) and Path(target).resolve() == Path(folder).resolve()


@contextlib.contextmanager
def publishing(folder: Path | str) -> Iterator[Path]:
    """Within the block, writes aimed at the published reports folder holding ``folder`` (or ``folder`` itself)
    land there, in this process and in the kernels and subprocesses it starts.
    """
    target = published_folder(folder) or Path(folder).resolve()
    with temporary_environment({PUBLISH_ENV_VAR: str(target)}):
        yield target


def scratch_folder() -> Path:
    """``$LIMBKIT_SCRATCH``, else ``limbkit-scratch-<uid>`` in the system's temporary folder."""
    env = os.environ.get(SCRATCH_ENV_VAR)
    if env:
        return Path(env)
    user = os.getuid() if hasattr(os, "getuid") else os.environ.get("USERNAME", "user")
    return Path(tempfile.gettempdir()) / f"limbkit-scratch-{user}"


_SCRATCH_WRITES: set[Path] = set()
"""Scratch files this process was directed to write in place of published ones (see :func:`input_path`)."""


def output_path(path: Path | str) -> Path:
    """Where a write aimed at ``path`` goes: ``path`` itself, unless it lies in a published reports folder that
    is not being published (:func:`publishing`); then the same place in :func:`scratch_folder`.
    """
    path = Path(path)
    folder = published_folder(path)
    if folder is None or is_publishing(folder):
        return path
    target = scratch_folder() / path.resolve().relative_to(folder)
    _SCRATCH_WRITES.add(target)
    return target


def input_path(path: Path | str) -> Path:
    """Where to read ``path``: its scratch stand-in when this process wrote one in its place
    (:func:`output_path`), else ``path``; so a computation followed by reading its result sees its own result.
    """
    path = Path(path)
    folder = published_folder(path)
    if folder is None or is_publishing(folder):
        return path
    stand_in = scratch_folder() / path.resolve().relative_to(folder)
    return stand_in if stand_in in _SCRATCH_WRITES and stand_in.is_file() else path


@contextlib.contextmanager
def temporary_environment(values: dict[str, str]) -> Iterator[None]:
    """Set environment variables for the block, restoring the earlier values (or their absence) after it."""
    previous = {name: os.environ.get(name) for name in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for name, value in previous.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _notebook_name(notebook: str | Path) -> str:
    """``"notebooks/02_turntable_gyro.ipynb"`` -> ``"02_turntable_gyro"``; rejects names that are no file stem."""
    name = Path(str(notebook)).name
    if name.endswith(".ipynb"):
        name = name[: -len(".ipynb")]
    if not name or name in (".", "..") or not re.fullmatch(r"[A-Za-z0-9_.+-]+", name):
        raise ValueError(f"notebook name {str(notebook)!r} is not usable as a file name (letters, digits, _ . + -)")
    return name


# ---------------------------------------------------------------------------------------------------------------
# Recording results.
# ---------------------------------------------------------------------------------------------------------------


def format_value(value: float | None, significant: int = 4) -> str:
    """A number for display: ``significant`` significant digits, no exponent for everyday magnitudes, no
    trailing zeros (``3.48791 -> "3.488"``, ``140.0 -> "140"``, ``0.000123456 -> "0.0001235"``).
    """
    if value is None:
        return ""
    if not math.isfinite(value):
        return str(value)
    if value == 0:
        return "0"
    magnitude = math.floor(math.log10(abs(value)))
    if magnitude >= 6 or magnitude < -6:
        return f"{value:.{significant - 1}e}"
    decimals = max(significant - 1 - magnitude, 0)
    text = f"{round(value, decimals):.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _as_float(value, field: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"record(): {field} must be a number, got {value!r}") from None
    if not math.isfinite(number):
        raise ValueError(f"record(): {field} must be finite, got {number!r}")
    return number


class RecordedResult(dict):
    """A stored result row (a plain ``dict``) that displays as one rounded, deterministic line in a notebook."""

    def summary_line(self) -> str:
        """One line, e.g. ``E2 turntable_rate_45rpm psmove: 4.712 rad/s (paper 4.71 ± 0.01; difference 0.0023)
        [synthetic: twin]``.
        """
        text = f"{self['experiment']} {self['metric']} {self['device']}: {format_value(self['value'])} {self['unit']}"
        if self.get("paper_value") is not None:
            paper_text = format_value(self["paper_value"])
            if self.get("paper_sd") is not None:
                paper_text += f" ± {format_value(self['paper_sd'])}"
            text += f" (paper {paper_text}; difference {format_value(self['difference'])})"
        kind = "synthetic" if self["synthetic"] else "real"
        return text + f" [{kind}: {self['data_source']}]"

    def __repr__(self) -> str:
        return self.summary_line()

    def _repr_html_(self) -> str:
        return f"<p><code>{html.escape(self.summary_line())}</code></p>"


def results_path(notebook: str | Path, reports_dir: Path | str | None = None) -> Path:
    """``<reports>/results/<notebook>.json``."""
    return reports_folder(reports_dir) / "results" / f"{_notebook_name(notebook)}.json"


def load_document(path: Path) -> dict:
    """The JSON object of a results file (``{}`` for another JSON value); invalid JSON raises ``ValueError``."""
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: line {exc.lineno}: not valid JSON ({exc.msg})") from None
    return document if isinstance(document, dict) else {}


def load_provenance(path: Path | str) -> dict | None:
    """The provenance stamped into a results file by :func:`limbkit.reports.reproduce`; None for a file without one."""
    stamp = load_document(Path(path)).get("provenance")
    return stamp if isinstance(stamp, dict) else None


def load_results(path: Path | str) -> list[dict]:
    """The rows of one results file; a malformed file raises ``ValueError`` naming it and the bad row.

    Other keys of the file (the ``provenance`` stamped by :func:`limbkit.reports.reproduce`; files written before
    it have none) are ignored.
    """
    path = Path(path)
    rows = load_document(path).get("results")
    if not isinstance(rows, list):
        raise ValueError(f"{path}: expected an object with a 'results' list")
    for number, row in enumerate(rows):
        missing = [f for f in (*_KEY_FIELDS, "value", "unit", "synthetic") if not isinstance(row, dict) or f not in row]
        if missing:
            raise ValueError(f"{path}: results[{number}]: missing field(s) {', '.join(missing)}")
    return rows


def write_json_atomic(path: Path, document: dict) -> None:
    """Write ``document`` as sorted, indented JSON to ``path`` (folders created), replacing it in one step."""
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(document, indent=1, sort_keys=True, ensure_ascii=False) + "\n")


def record(
    notebook: str | Path,
    *,
    experiment: str,
    metric: str,
    device: str,
    value: float,
    unit: str,
    data_source: str,
    paper: str | None = None,
    synthetic: bool,
    note: str = "",
    reports_dir: Path | str | None = None,
) -> dict:
    """Add or update one result in ``reports/results/<notebook>.json``.

    A row is identified by ``(experiment, metric, device, data_source)``: recording the same key again replaces
    the row, so re-running a notebook never duplicates results.

    The file is written into the published ``reports/`` folder only while it is being published
    (:func:`limbkit.reports.reproduce`); otherwise into its place in the scratch folder (:func:`output_path`).

    Parameters
    ----------
    notebook : str or path
        The notebook's name (``"02_turntable_gyro"``; a path or ``.ipynb`` suffix is stripped).
    experiment, metric, device : str
        What was measured; for a number of the paper use the keys of :mod:`limbkit.paper`
        (e.g. ``"E2", "turntable_rate_45rpm", "psmove"``). Results of experiments outside the paper
        (real-data validations) use their own experiment labels.
    value : float
        The result, stored in full precision (display is rounded, see :func:`format_value`).
    unit : str
        Unit of ``value``; with ``paper="auto"`` it must equal the paper's unit.
    data_source : str
        Where the data came from, e.g. ``"limbkit twin (data/raw, seed 0)"`` or ``"BROAD trials 01-23"``.
    paper : None or "auto"
        ``"auto"`` looks the paper's value up in :mod:`limbkit.paper` (an unknown key raises ``KeyError``);
        ``None`` records no paper value here (the summary still joins rows whose key the paper has).
    synthetic : bool
        True for data of the simulator, False for real recordings. Required, so no result is unlabelled.
    note : str
        Free text shown in the summary (method, what differs from the paper).
    reports_dir : path, optional
        Reports folder instead of ``$LIMBKIT_REPORTS`` or the repository's ``reports/``.

    Returns
    -------
    RecordedResult
        The stored row, a ``dict`` that displays as one rounded line in a notebook.
    """
    for field, text in (
        ("experiment", experiment),
        ("metric", metric),
        ("device", device),
        ("unit", unit),
        ("data_source", data_source),
    ):
        if not isinstance(text, str) or not text.strip():
            raise ValueError(f"record(): {field} must be a non-empty string, got {text!r}")
    if synthetic not in (True, False):  # numpy booleans are welcome, None or a string is not
        raise TypeError(f"record(): synthetic must be True or False, got {synthetic!r}")
    synthetic = bool(synthetic)
    number = _as_float(value, "value")
    row = {
        "notebook": _notebook_name(notebook),
        "experiment": experiment,
        "metric": metric,
        "device": device,
        "value": number,
        "value_display": format_value(number),
        "unit": unit,
        "data_source": data_source,
        "synthetic": synthetic,
        "note": note,
        "paper_value": None,
        "paper_sd": None,
        "paper_where": None,
        "difference": None,
    }
    if paper == "auto":
        reference = _paper.paper_value(experiment, metric, device)
        if reference.unit != unit:
            raise ValueError(
                f"record(): {experiment}/{metric}/{device} is in {unit!r} but the paper reports it in "
                f"{reference.unit!r}; convert the value first"
            )
        row.update(
            paper_value=reference.value,
            paper_sd=reference.sd,
            paper_where=reference.where,
            difference=number - reference.value,
        )
    elif paper is not None:
        raise ValueError(
            f"record(): paper must be None or 'auto', got {paper!r} (the paper's numbers live in limbkit.paper only)"
        )

    path = output_path(results_path(notebook, reports_dir))
    rows = load_results(path) if path.exists() else []
    key = tuple(row[f] for f in _KEY_FIELDS)
    for index, existing in enumerate(rows):
        if tuple(existing[f] for f in _KEY_FIELDS) == key:
            rows[index] = row
            break
    else:
        rows.append(row)
    write_json_atomic(path, {"notebook": row["notebook"], "results": rows})
    return RecordedResult(row)


def collect_results(results_dir: Path | str) -> list[dict]:
    """All rows recorded by the notebooks: the ``NN_<notebook>.json`` files in ``results_dir``, in name order.

    Other files there (a benchmark's stored grids and per-trial tables) are data, not result registries, and are
    left alone. Empty if the folder is absent.
    """
    results_dir = Path(results_dir)
    if not results_dir.is_dir():
        return []
    rows = []
    for path in sorted(results_dir.glob("[0-9][0-9]_*.json")):
        for row in load_results(path):
            rows.append({**row, "notebook": row.get("notebook") or path.stem})
    return rows


RESULTS_RTOL = 1e-6
"""Relative tolerance (absolute floor 1e-9) within which a rerun's results equal the published ones.

Results pass through filters, fits and searches, which can amplify the last-bit differences between processors
beyond a dataset's 1e-9 (:mod:`limbkit.manifest`); 1e-6 is still far below the digits any result is reported to.
"""


def values_agree(a, b) -> bool:
    """Whether two results documents (or values) agree: strings, flags and None exactly, floats within
    :data:`RESULTS_RTOL` (NaN equals NaN), dicts and lists element by element.
    """
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or a is None or b is None:
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        return floats_agree(a, b, RESULTS_RTOL)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(values_agree(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(values_agree(x, y) for x, y in zip(a, b, strict=True))
    return a == b


def results_provenance(results_dir: Path | str) -> dict[str, dict | None]:
    """Notebook -> the provenance of its results file (None when it has none)."""
    results_dir = Path(results_dir)
    if not results_dir.is_dir():
        return {}
    return {path.stem: load_provenance(path) for path in sorted(results_dir.glob("[0-9][0-9]_*.json"))}
