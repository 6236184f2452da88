"""Where a set of results came from: code version, commit, date, interpreter, numpy and the CPU it ran on.

:func:`provenance` gathers it as a plain, JSON-ready ``dict``; :func:`provenance_line` says it in one line.
``limbkit reproduce`` stamps it into every results file it writes and into ``summary.md`` and ``index.html``.

The CPU matters: numpy picks its SIMD kernels at run time (``numpy.show_config(mode="dicts")["SIMD
Extensions"]``: the baseline it was built for and the dispatch targets this CPU enables, fewer when
``NPY_DISABLE_CPU_FEATURES`` names some), and numba compiles for the host CPU (``numba.config.CPU_NAME``, set by
``NUMBA_CPU_NAME``, else llvmlite's host CPU name), so the last digits of a result can differ between machines.
"""

from __future__ import annotations

import os
import platform
import subprocess
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

import limbkit

UNKNOWN = "unknown"
"""The commit (and any other field) that could not be determined."""

NUMPY_CPU_ENV_VARS = ("NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES")
"""Environment variables by which numpy is told to use fewer SIMD features than the CPU has."""


def _git(root: Path, *args: str) -> str | None:
    try:
        done = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True, timeout=30, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def git_state(root: Path | str | None = None) -> tuple[str, bool | None]:
    """``(short commit hash, dirty)`` of the git checkout holding ``root`` (default: the one holding limbkit).

    ``dirty`` is True when tracked files differ from that commit, not counting the ``reports/`` folder (the
    outputs being produced); ``("unknown", None)`` outside a git checkout or without git.
    """
    root = Path(root) if root is not None else Path(__file__).resolve().parent.parent
    if not root.is_dir():
        return UNKNOWN, None
    commit = _git(root, "rev-parse", "--short", "HEAD")
    if not commit:
        return UNKNOWN, None
    status = _git(root, "status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)reports")
    return commit, (None if status is None else bool(status))


def numpy_simd() -> dict:
    """Numpy's SIMD support on this CPU: ``{"baseline": [...], "dispatch": [...], "highest": "X86_V4"}``.

    ``baseline`` is what numpy was compiled to require, ``dispatch`` the optional targets this CPU enables
    (in numpy's order, lowest first; those switched off by ``NPY_DISABLE_CPU_FEATURES`` are not enabled), and
    ``highest`` the last of them, else the last baseline target.
    """
    try:
        simd = np.show_config(mode="dicts").get("SIMD Extensions", {})
    except Exception:  # a numpy build without the configuration record
        simd = {}
    baseline = [str(t) for t in simd.get("baseline", [])]
    dispatch = [str(t) for t in simd.get("found", [])]
    highest = (dispatch or baseline or [UNKNOWN])[-1]
    return {"baseline": baseline, "dispatch": dispatch, "highest": highest}


def numba_cpu() -> tuple[str, str]:
    """``(numba version, CPU name numba compiles for)``; ``"unknown"`` for what cannot be found."""
    try:  # numba and llvmlite are heavy and may be absent (the fields then say "unknown")
        import numba
        from llvmlite import binding
    except ImportError:
        return UNKNOWN, UNKNOWN
    name = numba.config.CPU_NAME
    if not name:
        try:
            name = binding.get_host_cpu_name()
        except Exception:  # an llvmlite without a usable host target
            name = UNKNOWN
    return str(numba.__version__), str(name or UNKNOWN)


def provenance(root: Path | str | None = None, *, now: datetime | None = None) -> dict:
    """Where results produced now, here, come from.

    Parameters
    ----------
    root : path, optional
        A folder of the git checkout whose commit is recorded (default: the one holding limbkit).
    now : datetime, optional
        The time to record (default: now); a naive datetime is taken as UTC.

    Returns
    -------
    dict
        ``limbkit`` (version), ``git_commit`` (short hash or ``"unknown"``), ``git_dirty`` (bool, None when
        unknown), ``date_utc`` (ISO 8601, seconds, ``+00:00``), ``python``, ``numpy``, ``numpy_simd``
        (:func:`numpy_simd`), ``numpy_cpu_env`` (those of :data:`NUMPY_CPU_ENV_VARS` that are set), ``numba``,
        ``numba_cpu``, ``machine`` (``platform.machine()``).
    """
    now = now or datetime.now(UTC)
    now = now.replace(tzinfo=UTC) if now.tzinfo is None else now.astimezone(UTC)
    commit, dirty = git_state(root)
    numba_version, cpu = numba_cpu()
    return {
        "limbkit": limbkit.__version__,
        "git_commit": commit,
        "git_dirty": dirty,
        "date_utc": now.isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numpy_simd": numpy_simd(),
        "numpy_cpu_env": {name: os.environ[name] for name in NUMPY_CPU_ENV_VARS if os.environ.get(name)},
        "numba": numba_version,
        "numba_cpu": cpu,
        "machine": platform.machine() or UNKNOWN,
    }


def provenance_line(record: dict) -> str:
    """One line for a page footer, e.g. ``limbkit 0.1.0, commit d063053 (uncommitted changes),
    2026-05-10T09:12:44+00:00, Python 3.11.7, numpy 2.4.6 (SIMD X86_V4), numba 0.68.1 (CPU skylake-avx512)``.
    """
    commit = record.get("git_commit", UNKNOWN)
    if record.get("git_dirty"):
        commit += " (uncommitted changes)"
    simd = record.get("numpy_simd") or {}
    numpy_text = f"numpy {record.get('numpy', UNKNOWN)} (SIMD {simd.get('highest', UNKNOWN)}"
    for name, value in sorted((record.get("numpy_cpu_env") or {}).items()):
        numpy_text += f"; {name}={value}"
    numpy_text += ")"
    return (
        f"limbkit {record.get('limbkit', UNKNOWN)}, commit {commit}, {record.get('date_utc', UNKNOWN)}, "
        f"Python {record.get('python', UNKNOWN)}, {numpy_text}, numba {record.get('numba', UNKNOWN)} "
        f"(CPU {record.get('numba_cpu', UNKNOWN)})"
    )
