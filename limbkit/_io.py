"""Writing files so that a reader never sees half of one (temporary file beside it, then an atomic rename)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


def temporary_beside(path: Path, suffix: str = ".tmp") -> tuple[int, str]:
    """An open descriptor and name of a new temporary file in ``path``'s folder, with ordinary permissions.

    ``mkstemp`` creates files private (0600); the file gets what a plain ``open()`` would give it instead, so
    datasets and reports written by limbkit stay readable by the people they are shared with.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.fchmod(handle, 0o666 & ~_UMASK)
    return handle, name


def atomic_write_text(path: Path, text: str) -> Path:
    """Write ``text`` (UTF-8, ``\\n`` line ends) to ``path`` atomically."""
    path = Path(path)
    handle, name = temporary_beside(path)
    try:
        with os.fdopen(handle, "w", encoding="utf-8", newline="\n") as stream:
            stream.write(text)
        os.replace(name, path)
    except BaseException:
        if os.path.exists(name):
            os.unlink(name)
        raise
    return path


def write_text_digest(path: Path, text: str) -> str:
    """:func:`atomic_write_text`, returning the SHA-256 of what was written (for a rerun's state file)."""
    import hashlib

    atomic_write_text(path, text)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def read_state(path: Path, version: int) -> dict:
    """A rerun state file (JSON with ``state_version``): its contents, or {} when absent, unreadable or older."""
    import json

    try:
        state = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return state if isinstance(state, dict) and state.get("state_version") == version else {}


def outputs_intact(root: Path, files) -> bool:
    """True when every ``relative path -> SHA-256`` of ``files`` is there under ``root`` with that digest."""
    from limbkit.manifest import sha256_file

    return bool(files) and all((root / rel).is_file() and sha256_file(root / rel) == sha for rel, sha in files.items())
