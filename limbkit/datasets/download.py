"""Verification and download: a copy checked byte for byte against the registry (:func:`verify`), and
:func:`fetch`, which downloads what is missing or altered and checks every file before it is put in place.
"""

from __future__ import annotations

import hashlib
import http.client
import os
import tempfile
import time
import urllib.request
from collections.abc import Callable
from pathlib import Path

from limbkit._io import FolderLock
from limbkit.datasets.errors import DatasetChecksumError, DatasetDownloadError
from limbkit.datasets.model import DatasetFile, DatasetInfo
from limbkit.datasets.registry import dataset_info
from limbkit.datasets.resolution import repo_roots
from limbkit.manifest import sha256_file

_CHUNK_BYTES = 1 << 16
_DOWNLOAD_TIMEOUT_S = 60.0
"""Longest wait for one network operation (connect, one read) of the standard opener, s."""
DOWNLOAD_DEADLINE_S = 7200.0
"""Default limit of one whole :func:`fetch`, s: a server trickling bytes just faster than the per-read timeout
still ends (``limbkit fetch-data --deadline``)."""
_PROCESS_START = time.time()
"""Wall-clock time this module was imported: a ``.part`` file older than that is no download of this process."""
_DOWNLOAD_ERRORS = (OSError, http.client.HTTPException, ValueError)
"""What a failed request or a malformed reply raises: socket and SSL errors and timeouts are ``OSError``;
``http.client`` raises ``IncompleteRead``, ``BadStatusLine``, ``InvalidURL`` ... (``HTTPException``); urllib raises
``ValueError`` for a URL it cannot parse."""


def _problem(root: Path, entry: DatasetFile) -> str | None:
    """Why ``root/entry.path`` is not the registered file, or None when it is."""
    target = root / entry.path
    if not target.is_file():
        return f"{entry.path}: missing"
    size = target.stat().st_size
    if size != entry.size_bytes:
        return f"{entry.path}: size {size} B, expected {entry.size_bytes} B"
    sha256 = sha256_file(target)
    if sha256 != entry.sha256:
        return f"{entry.path}: SHA-256 {sha256}, expected {entry.sha256}"
    return None


def verify(name: str, root: Path | str) -> list[str]:
    """Check a copy of dataset ``name`` below ``root`` against the registry.

    Returns
    -------
    list of str
        One line per problem (missing file, size mismatch, SHA-256 mismatch), each starting with the file's path;
        empty when the copy is exact. Files not in the registry are ignored.
    """
    root = Path(root)
    return [p for entry in dataset_info(name).files if (p := _problem(root, entry)) is not None]


def _open(opener: Callable, url: str, timeout_s: float = _DOWNLOAD_TIMEOUT_S):
    # The standard opener gets a timeout so a stalled server cannot hang a download forever; a test's fake
    # opener is called with the URL only.
    if opener is urllib.request.urlopen:
        return opener(url, timeout=timeout_s)
    return opener(url)


def _reason(exc: BaseException) -> str:
    """An exception as one line with its kind (``IncompleteRead``'s text alone says little)."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _download(
    info: DatasetInfo,
    entry: DatasetFile,
    target: Path,
    url: str,
    opener: Callable,
    bar,
    deadline: tuple[float, float] | None = None,
) -> None:
    """Download ``url`` to ``target`` through a temporary file in the same folder, checking size and SHA-256
    before the atomic rename; on any failure the temporary file is removed.

    ``deadline`` is ``(time.monotonic() limit, the limit in s as given)``: passing it is a
    :class:`DatasetDownloadError`, checked before the request and between reads.
    """
    target.parent.mkdir(parents=True, exist_ok=True)
    # Closed by the `with handle:` below; opened before the `try` so that `finally` can always remove it.
    handle = tempfile.NamedTemporaryFile(  # noqa: SIM115
        dir=target.parent, prefix=f".{target.name}.", suffix=".part", delete=False
    )
    temporary = Path(handle.name)
    try:
        digest = hashlib.sha256()
        received = 0

        def check_deadline() -> float:
            if deadline is None:
                return _DOWNLOAD_TIMEOUT_S
            remaining = deadline[0] - time.monotonic()
            if remaining <= 0:
                raise DatasetDownloadError(
                    f"{info.name}: downloading {entry.path} from {url} passed the deadline of {deadline[1]:g} s "
                    f"({received} of {entry.size_bytes} B of this file received); run 'limbkit fetch-data "
                    f"{info.name}' again (files already verified are kept) or give a longer --deadline"
                )
            return min(_DOWNLOAD_TIMEOUT_S, remaining)

        with handle:
            try:
                with _open(opener, url, check_deadline()) as response:
                    # Read one byte more than expected at most: enough to know the file is too long.
                    while received <= entry.size_bytes:
                        check_deadline()
                        chunk = response.read(_CHUNK_BYTES)
                        if not chunk:
                            break
                        handle.write(chunk)
                        digest.update(chunk)
                        received += len(chunk)
                        bar.update(len(chunk))
                check_deadline()
            except DatasetDownloadError:
                raise
            except _DOWNLOAD_ERRORS as exc:
                raise DatasetDownloadError(
                    f"{info.name}: could not download {entry.path} from {url}: {_reason(exc)}"
                ) from exc
        sha256 = digest.hexdigest()
        if received != entry.size_bytes or sha256 != entry.sha256:
            size_note = (
                ""
                if received == entry.size_bytes
                else (
                    f"; received {received}{'+' if received > entry.size_bytes else ''} B, "
                    f"expected {entry.size_bytes} B"
                )
            )
            raise DatasetChecksumError(
                f"{info.name}: {entry.path} downloaded from {url} has SHA-256 {sha256}, expected {entry.sha256}"
                f"{size_note}; the download was deleted"
            )
        os.replace(temporary, target)
    finally:
        if temporary.exists():
            temporary.unlink()


def _remove_stale_parts(info: DatasetInfo, dest: Path) -> list[Path]:
    """Remove the temporary ``.<name>.*.part`` files of this dataset's files that a killed fetch left.

    Called with the folder locked, so no other fetch of this folder is writing; a file modified since this process
    started is kept all the same (a fetch that does not lock, of an older limbkit, may still be writing it).
    """
    removed = []
    for entry in info.files:
        target = dest / entry.path
        if not target.parent.is_dir():
            continue
        for part in target.parent.glob(f".{target.name}.*.part"):
            try:
                if part.is_file() and part.stat().st_mtime < _PROCESS_START:
                    part.unlink()
                    removed.append(part)
            except FileNotFoundError:  # removed meanwhile
                continue
    return removed


def fetch(
    name: str,
    dest: Path | str | None = None,
    *,
    progress: bool = True,
    opener: Callable = urllib.request.urlopen,
    base_url: str | None = None,
    deadline_s: float = DOWNLOAD_DEADLINE_S,
) -> Path:
    """Download dataset ``name`` and verify every file.

    Files already present with the registered size and SHA-256 are skipped; every other file is downloaded to a
    temporary file beside its target, checked, then renamed into place (so an interrupted download never leaves
    a file that looks complete). Temporary files that a killed fetch left behind are removed first. Concurrent
    fetches into one folder take turns.

    Parameters
    ----------
    name : str
        Dataset name.
    dest : path, optional
        Folder to hold the dataset's files (default ``<repository>/data/external/<name>``).
    progress : bool
        Show a progress bar in bytes.
    opener : callable
        ``opener(url)`` returns a readable binary context manager; ``urllib.request.urlopen`` by default (any
        object with ``read(n)`` and ``with`` support serves for tests).
    base_url : str, optional
        A mirror: files are fetched from ``base_url/<upstream path>`` instead of raw.githubusercontent.com.
    deadline_s : float
        Longest time the whole fetch may take, s (default :data:`DOWNLOAD_DEADLINE_S`); files verified before
        it passes are kept.

    Returns
    -------
    pathlib.Path
        The dataset folder.

    Raises
    ------
    DatasetChecksumError
        A download does not match the registry: names the file and both hashes; the bad file is deleted.
    DatasetDownloadError
        A file could not be downloaded (a failed request, a malformed or cut reply, a timeout, the deadline
        passed): one line naming the file and URL.
    """
    info = dataset_info(name)
    if not deadline_s > 0:
        raise ValueError(f"deadline_s must be positive, got {deadline_s}")
    deadline = (time.monotonic() + deadline_s, deadline_s)
    if dest is None:
        roots = repo_roots()
        if not roots:
            raise DatasetDownloadError(
                f"{name}: no repository (pyproject.toml) found above the package or the working directory; "
                "give a destination folder"
            )
        dest = roots[0] / "data" / "external" / name
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)

    from tqdm import tqdm  # imported here to keep `import limbkit.datasets` light

    with FolderLock(dest):
        _remove_stale_parts(info, dest)
        todo = [entry for entry in info.files if _problem(dest, entry) is not None]
        with tqdm(
            total=sum(e.size_bytes for e in todo),
            unit="B",
            unit_scale=True,
            unit_divisor=1024,
            desc=f"{name}",
            disable=not progress,
        ) as bar:
            for entry in todo:
                bar.set_postfix_str(entry.path, refresh=False)
                _download(info, entry, dest / entry.path, info.url(entry, base_url), opener, bar, deadline)
    return dest
