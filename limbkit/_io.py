"""Files in and out: writing so that a reader never sees half of one (temporary file beside it, then an atomic
rename), and reading only what a dataset can hold (regular files of bounded size, UTF-8 text, JSON of bounded
depth), with errors that name the file."""

from __future__ import annotations

import hashlib
import json
import os
import stat
import tempfile
from pathlib import Path

MAX_TEXT_BYTES = 4 * 1024**3
"""Largest text file (motion TSV) read (4 GiB): about 20 h of a 9-channel recording at 1 kHz."""
MAX_SIDECAR_BYTES = 16 * 1024**2
"""Largest JSON sidecar, calibration file, channels/events/scans table read (16 MiB)."""
MAX_JSON_DEPTH = 64
"""Deepest nesting of JSON objects and arrays accepted (limbkit's own files nest at most 5 deep)."""


class UnreadableFileError(ValueError):
    """A file that is not a regular file, too large, not UTF-8, or not valid JSON; the message names the file."""


def check_regular_file(path: Path, *, max_bytes: int, what: str = "file") -> int:
    """The size in bytes of ``path``, after checking it is a regular file of at most ``max_bytes``.

    A FIFO would block a reader forever and a device such as ``/dev/zero`` never ends, so both are refused
    before they are opened (a symbolic link is followed; what it points to is checked).

    Raises
    ------
    FileNotFoundError
        There is no such file.
    UnreadableFileError
        Not a regular file, or larger than ``max_bytes``.
    """
    info = os.stat(path)
    if not stat.S_ISREG(info.st_mode):
        kind = (
            "a FIFO"
            if stat.S_ISFIFO(info.st_mode)
            else "a device"
            if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode)
            else "a folder"
            if stat.S_ISDIR(info.st_mode)
            else "not a regular file"
        )
        raise UnreadableFileError(f"{path}: the {what} is {kind}; only regular files are read")
    if info.st_size > max_bytes:
        raise UnreadableFileError(
            f"{path}: the {what} is {info.st_size} bytes, more than the {max_bytes} bytes limbkit reads for it"
        )
    return info.st_size


def read_text_checked(path: Path, *, max_bytes: int = MAX_SIDECAR_BYTES, what: str = "file") -> str:
    """The UTF-8 text of a regular file of at most ``max_bytes`` (see :func:`check_regular_file`).

    Raises
    ------
    FileNotFoundError
        There is no such file.
    UnreadableFileError
        Not a regular file, too large, or not UTF-8 (the message gives the line and column of the first bad byte).
    """
    check_regular_file(path, max_bytes=max_bytes, what=what)
    with open(path, "rb") as stream:
        data = stream.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise UnreadableFileError(f"{path}: the {what} grew beyond {max_bytes} bytes while being read")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise UnreadableFileError(
            f"{path}, line {line}, column {column}: the {what} is not UTF-8 text (byte 0x{data[exc.start]:02x})"
        ) from None


def _json_depth(text: str) -> int:
    """Deepest nesting of brackets outside strings (a scan, so no recursion can overflow)."""
    depth = deepest = 0
    in_string = escaped = False
    for char in text:
        if in_string:
            if escaped:
                escaped = False
            elif char == "\\":
                escaped = True
            elif char == '"':
                in_string = False
        elif char == '"':
            in_string = True
        elif char in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > MAX_JSON_DEPTH:
                    return deepest
        elif char in "]}":
            depth -= 1
    return deepest


def _reject_constant(name: str):
    raise ValueError(f"{name} is not JSON (use null)")


def parse_json_text(text: str, source: str | Path, *, what: str = "JSON file") -> object:
    """The value of JSON ``text`` (strict JSON: no NaN/Infinity, nesting at most :data:`MAX_JSON_DEPTH`).

    Raises
    ------
    UnreadableFileError
        Invalid JSON (with line and column) or nested too deep; the message names ``source``.
    """
    if len(text) > MAX_JSON_DEPTH and _json_depth(text) > MAX_JSON_DEPTH:
        raise UnreadableFileError(f"{source}: the {what} nests more than {MAX_JSON_DEPTH} levels deep")
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise UnreadableFileError(
            f"{source}, line {exc.lineno}, column {exc.colno}: invalid JSON in the {what}: {exc.msg}"
        ) from None
    except ValueError as exc:
        raise UnreadableFileError(f"{source}: invalid JSON in the {what}: {exc}") from None


def read_json_checked(path: Path, *, max_bytes: int = MAX_SIDECAR_BYTES, what: str = "JSON file") -> object:
    """:func:`read_text_checked` then :func:`parse_json_text`: every problem an :class:`UnreadableFileError`
    naming the file (a missing file is still ``FileNotFoundError``)."""
    return parse_json_text(read_text_checked(path, max_bytes=max_bytes, what=what), path, what=what)


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


class FolderLock:
    """An exclusive ``flock`` on a folder while the ``with`` block runs: processes that take it on one folder take
    turns (a run number chosen and claimed, a download into a dataset folder). A no-op where ``fcntl`` does not
    exist; the callers also create their files with ``O_EXCL``, which refuses a taken name everywhere."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self._fd: int | None = None

    def __enter__(self) -> FolderLock:
        try:
            import fcntl  # POSIX only: imported where the lock is taken, so that importing this module works everywhere
        except ImportError:
            return self
        self._fd = fd = os.open(self.folder, os.O_RDONLY)
        fcntl.flock(fd, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing the descriptor releases the lock
            self._fd = None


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


def sha256_file(path: Path, chunk_bytes: int = 1 << 20) -> str:
    """Hex SHA-256 of a file, read in chunks."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        while chunk := handle.read(chunk_bytes):
            digest.update(chunk)
    return digest.hexdigest()


def write_text_digest(path: Path, text: str) -> str:
    """:func:`atomic_write_text`, returning the SHA-256 of what was written (for a rerun's state file)."""
    atomic_write_text(path, text)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def read_state(path: Path, version: int) -> dict:
    """A rerun state file (JSON with ``state_version``): its contents, or {} when absent, unreadable or older."""
    try:
        state = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return state if isinstance(state, dict) and state.get("state_version") == version else {}


def outputs_intact(root: Path, files) -> bool:
    """True when every ``relative path -> SHA-256`` of ``files`` is there under ``root`` with that digest."""
    return bool(files) and all((root / rel).is_file() and sha256_file(root / rel) == sha for rel, sha in files.items())
