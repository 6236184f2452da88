"""File manifests: every file of a folder, checked by value so that a regenerated dataset passes on any processor.

A manifest is a tab-separated file with a header ``path size sha256 values``; paths are relative to the folder,
use forward slashes and are sorted, so the manifest itself is deterministic.

What "the same dataset" means
-----------------------------
Same seed, same machine: the same bytes. Same seed, another processor: numpy's SIMD loops for transcendental
functions, BLAS kernels and numba's code for the host CPU legitimately change the last bits of a float64 (measured
between AVX-512 and baseline SIMD: at most 6e-14 in absolute value, in the ground-truth files and sidecars; raw
device counts identical). So a file is compared in two parts:

* its **text with every float literal taken out** (the *skeleton*: names, integers, device counts, ``n/a``,
  units, ids) must be identical (SHA-256 of the skeleton);
* its **float literals** must agree within ``|a - b| <= ATOL + RTOL * scale`` with ``RTOL = ATOL = 1e-9``, where
  ``scale`` is the larger magnitude of the two values, and for the columns of a headerless ``*_motion.tsv`` the
  largest magnitude in that column. The absolute floor is in the file's own SI unit (m/s^2, rad/s, s, ...): no
  sensor resolves 1e-9 of any of them, while 1e-9 is still 10,000 times the largest cross-processor difference.

Small files keep every float in the manifest and are compared value by value. The columns of a motion file are
too many to keep (150 MB per dataset), so each keeps a fingerprint: count, largest magnitude, minimum, maximum
and three weighted sums ``sum(w_i x_i)`` (one with positive weights, two with pseudo-random signs; every weight
has magnitude in [1, 2) and is computed from the row index with integer arithmetic, so it is the same on every
machine). Values that all agree within tolerance keep every sum within ``2 n tol`` (the sums' own round-off is
orders of magnitude smaller); a real change is reported when it moves a sum or an extreme by more than that: a
uniform shift of a column by more than its tolerance, or one sample off by more than about ``n`` times it.

A file with no float literal (or not UTF-8 text) is compared by its SHA-256 alone. The SHA-256 and size of every
file are kept too: when they match, the file is identical and no parsing is needed.

A recording's content digest (``"content_sha256"`` in a ``*_motion.json``, see
:func:`limbkit.recording.recording_content_digest`) is a hash of the bytes of its other files, so it changes with
their last bits: the skeleton leaves it out, key and value (those files are compared by value themselves, and a
sidecar written before recordings carried a digest holds the same content). For the same
reason :func:`install_tree` keeps the old files of such a recording only when they are identical to the new ones:
a kept sidecar whose digest describes other bytes would make the recording unreadable.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import re
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from limbkit._io import sha256_file

if TYPE_CHECKING:
    from collections.abc import Sequence

    import numpy as np

MANIFEST_HEADER = ("path", "size", "sha256", "values")
_LEGACY_HEADER = ("path", "size", "sha256")

RTOL = 1e-9
"""Relative tolerance of a float, against the larger magnitude of the two (or of its motion-file column)."""
ATOL = 1e-9
"""Absolute floor of the tolerance, in the file's own unit."""

SMALL_FILE_FLOATS = 512
"""Files with at most this many float literals keep each of them in the manifest."""

# A float literal as Python's repr, JSON and the BIDS writers print it: a decimal point or an exponent, never part
# of a longer word or dotted token (so "0.1.0", "v1.2" and "run-1" stay text).
_FLOAT = r"[-+]?(?:\d+\.\d*|\.\d+|\d+(?=[eE]))(?:[eE][-+]?\d+)?"
FLOAT_TOKEN = re.compile(rf"(?<![\w.]){_FLOAT}(?![\w.])")
_SKELETON_MARK = "\x00"
# A recording's content digest, left out of the skeleton with its key (it hashes bytes compared by value, and a
# sidecar written before digests existed is the same content).
_CONTENT_DIGEST = re.compile(r',\s*"content_sha256"\s*:\s*"[0-9a-f]{64}"|"content_sha256"\s*:\s*"[0-9a-f]{64}"\s*,?')
_CONTENT_DIGEST_KEY = b'"content_sha256"'


@dataclass(frozen=True)
class ManifestEntry:
    """One line of a manifest: a file's relative path, size in bytes, SHA-256 and value fingerprint."""

    path: str
    size: int
    sha256: str
    values: str | None = None
    """The file's value fingerprint as compact JSON (see the module text), or None: compared by SHA-256 alone."""


# ---------------------------------------------------------------------------------------------------------------
# Fingerprints.
# ---------------------------------------------------------------------------------------------------------------


def _weights(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three weight vectors of magnitude in [1, 2), the same bits on every machine (integer hashing only)."""
    import numpy as np  # not at the top: limbkit.datasets imports this module and stays free of numpy

    index = np.arange(n, dtype=np.uint64)
    with np.errstate(over="ignore"):
        mixed = index * np.uint64(0x9E3779B97F4A7C15) + np.uint64(0xBF58476D1CE4E5B9)
        mixed ^= mixed >> np.uint64(31)
        mixed *= np.uint64(0x94D049BB133111EB)
        mixed ^= mixed >> np.uint64(29)
    magnitude = 1.0 + (mixed >> np.uint64(40)).astype(np.float64) / float(1 << 24)
    sign_a = np.where((mixed >> np.uint64(3)) & np.uint64(1), -1.0, 1.0)
    sign_b = np.where((mixed >> np.uint64(7)) & np.uint64(1), -1.0, 1.0)
    return magnitude, magnitude * sign_a, magnitude * sign_b


def group_fingerprint(values: np.ndarray | Sequence[float]) -> list:
    """``[n, largest magnitude, min, max, sum_1, sum_2, sum_3]`` of a float vector (see the module text)."""
    import numpy as np  # not at the top: limbkit.datasets imports this module and stays free of numpy

    values = np.asarray(values, dtype=np.float64)
    if values.size == 0:
        return [0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    sums = [float(np.dot(w, values)) for w in _weights(values.size)]
    return [int(values.size), float(np.max(np.abs(values))), float(values.min()), float(values.max()), *sums]


def _tolerance(scale: float, rtol: float = RTOL) -> float:
    return ATOL + rtol * scale


def floats_agree(a: float, b: float, rtol: float = RTOL) -> bool:
    """``|a - b| <= ATOL + rtol * max(|a|, |b|)``: the one float comparison of limbkit's reproducibility checks."""
    return a == b or abs(a - b) <= _tolerance(max(abs(a), abs(b)), rtol)


def _compare_groups(expected: list, actual: list, where: str) -> str | None:
    n = expected[0]
    if actual[0] != n:
        return f"{where}: {actual[0]} numbers instead of {n}"
    tol = _tolerance(max(abs(expected[1]), abs(actual[1])))
    for label, index in (("largest magnitude", 1), ("minimum", 2), ("maximum", 3)):
        if abs(expected[index] - actual[index]) > tol:
            return f"{where}: {label} {actual[index]!r} instead of {expected[index]!r} (tolerance {tol:.3g})"
    bound = 2.0 * n * tol
    for k in (4, 5, 6):
        if abs(expected[k] - actual[k]) > bound:
            return (
                f"{where}: weighted sum {k - 3} differs by {abs(expected[k] - actual[k]):.3g}, more than "
                f"{n} values within tolerance {tol:.3g} allow"
            )
    return None


def _is_motion_table(relative: str) -> bool:
    return relative.endswith("_motion.tsv")


def _text_fingerprint(text: str) -> dict | None:
    values: list[float] = []

    def take(match: re.Match) -> str:
        value = float(match.group())
        if value != value or value in (float("inf"), float("-inf")):  # "1e999": no number to compare, keep the text
            return match.group()
        values.append(value)
        return _SKELETON_MARK

    skeleton = FLOAT_TOKEN.sub(take, _CONTENT_DIGEST.sub("", text))
    if not values:
        return None
    document: dict[str, object] = {"skeleton": hashlib.sha256(skeleton.encode("utf-8")).hexdigest()[:32]}
    if len(values) <= SMALL_FILE_FLOATS:
        document["floats"] = values
    else:
        document["group"] = group_fingerprint(values)
    return document


def _table_fingerprint(text: str) -> dict | None:
    """A headerless tab-separated table: the skeleton, and one fingerprint per column of floats.

    Integer and text columns go into the skeleton as their text; a float column contributes its ``n/a`` and
    non-finite cells to the skeleton and its finite values to its fingerprint.
    """
    import numpy as np  # not at the top: limbkit.datasets imports this module and stays free of numpy
    import pandas as pd

    lines = text.count("\n")
    try:
        table = pd.read_csv(
            io.StringIO(text),
            sep="\t",
            header=None,
            keep_default_na=False,
            na_values=["n/a"],
            quoting=csv.QUOTE_NONE,
            low_memory=False,
        )
    except (pd.errors.ParserError, pd.errors.EmptyDataError):
        return _text_fingerprint(text)  # ragged or empty: not a table; compare it as text
    skeleton = hashlib.sha256(f"{lines} lines, {table.shape[0]}x{table.shape[1]}".encode())
    groups = {}
    for number in range(table.shape[1]):
        column = table.iloc[:, number]
        skeleton.update(f"\x1e{number}:{column.dtype.kind}:".encode())
        if column.dtype.kind == "f":
            values = column.to_numpy(dtype=np.float64)
            finite = np.isfinite(values)
            skeleton.update(np.packbits(finite).tobytes())
            skeleton.update(np.where(np.isnan(values[~finite]), 0, np.sign(values[~finite])).tobytes())
            groups[str(number)] = group_fingerprint(values[finite])
        else:
            skeleton.update("\t".join(column.astype(str).tolist()).encode())
    if not groups:
        return None
    return {"skeleton": skeleton.hexdigest()[:32], "columns": groups}


def fingerprint_bytes(content: bytes, relative: str) -> dict | None:
    """The value fingerprint of a file's content (None when it holds no float literal or is not UTF-8 text);
    ``relative`` is the file's name or path, which says whether it is a motion table.
    """
    try:
        text = content.decode("utf-8")
    except UnicodeDecodeError:
        return None
    return _table_fingerprint(text) if _is_motion_table(relative) else _text_fingerprint(text)


def fingerprint_file(path: Path, relative: str | None = None) -> dict | None:
    """:func:`fingerprint_bytes` of a file."""
    path = Path(path)
    return fingerprint_bytes(path.read_bytes(), relative or path.name)


def contents_agree(a: bytes, b: bytes, relative: str) -> bool:
    """Whether two versions of a file are identical, or equal by value within the tolerance of this module."""
    if a == b:
        return True
    expected = fingerprint_bytes(a, relative)
    return expected is not None and compare_fingerprints(expected, fingerprint_bytes(b, relative)) is None


def compare_fingerprints(expected: dict, actual: dict | None) -> str | None:
    """None when two fingerprints agree within tolerance, else what differs (one readable phrase)."""
    if actual is None:
        return "it holds no numbers where numbers were expected"
    if expected.get("skeleton") != actual.get("skeleton"):
        return "its text other than float values differs (names, integers, counts or layout)"
    if "floats" in expected or "floats" in actual:
        wanted, found = expected.get("floats"), actual.get("floats")
        if wanted is None or found is None or len(wanted) != len(found):
            return "the number of float values differs"
        for index, (a, b) in enumerate(zip(wanted, found, strict=True)):
            if not floats_agree(a, b):
                return f"float value {index + 1} is {b!r} instead of {a!r}"
        return None
    if "group" in expected:
        return _compare_groups(expected["group"], actual.get("group") or [0], "its float values")
    wanted, found = expected.get("columns", {}), actual.get("columns", {})
    if wanted.keys() != found.keys():
        return "its columns of float values differ"
    for column in sorted(wanted, key=int):
        problem = _compare_groups(wanted[column], found[column], f"column {int(column) + 1}")
        if problem:
            return problem
    return None


def files_agree(a: Path, b: Path, relative: str | None = None) -> bool:
    """Whether two files are identical, or equal by value within the tolerance of this module."""
    a, b = Path(a), Path(b)
    if a.stat().st_size == b.stat().st_size and sha256_file(a) == sha256_file(b):
        return True
    return contents_agree(a.read_bytes(), b.read_bytes(), relative or a.name)


# ---------------------------------------------------------------------------------------------------------------
# Manifests.
# ---------------------------------------------------------------------------------------------------------------


def _files(root: Path, exclude: frozenset[str]) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.is_file() and p.relative_to(root).as_posix() not in exclude)


def manifest_entry(path: Path, relative: str) -> ManifestEntry:
    """The manifest entry of the file at ``path``, listed as ``relative``."""
    fingerprint = fingerprint_file(path, relative)
    values = json.dumps(fingerprint, separators=(",", ":")) if fingerprint is not None else None
    return ManifestEntry(relative, path.stat().st_size, sha256_file(path), values)


def build_manifest(root: Path, exclude: frozenset[str] = frozenset()) -> list[ManifestEntry]:
    """Entries for every regular file below ``root``, sorted by relative path.

    ``exclude`` names relative paths that are bookkeeping rather than content (a tool's own state file).
    """
    root = Path(root)
    return [manifest_entry(p, p.relative_to(root).as_posix()) for p in _files(root, exclude)]


def write_manifest(entries: list[ManifestEntry], path: Path) -> Path:
    """Write ``entries`` as a manifest file at ``path`` (header first, one line per entry)."""
    path = Path(path)
    lines = ["\t".join(MANIFEST_HEADER)]
    lines += [f"{e.path}\t{e.size}\t{e.sha256}\t{e.values if e.values is not None else '-'}" for e in entries]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def read_manifest(path: Path) -> list[ManifestEntry]:
    """Read a manifest; a malformed line raises ``ValueError`` naming the file and line."""
    path = Path(path)
    lines = path.read_text(encoding="utf-8").splitlines()
    header = tuple(lines[0].split("\t")) if lines else ()
    if header not in (MANIFEST_HEADER, _LEGACY_HEADER):
        raise ValueError(f"{path}: line 1: expected the header {' '.join(MANIFEST_HEADER)!r}")
    entries = []
    for number, line in enumerate(lines[1:], start=2):
        fields = line.split("\t")
        if len(fields) != len(header) or not fields[1].isdigit() or len(fields[2]) != 64:
            raise ValueError(f"{path}: line {number}: expected '{'<TAB>'.join(header)}', got {line[:200]!r}")
        values = None
        if len(fields) == 4 and fields[3] != "-":
            try:
                values = fields[3]
                json.loads(values)
            except json.JSONDecodeError as exc:
                raise ValueError(f"{path}: line {number}: the values field is not JSON ({exc.msg})") from None
        entries.append(ManifestEntry(fields[0], int(fields[1]), fields[2], values))
    return entries


def compare_entry(path: Path, entry: ManifestEntry) -> str | None:
    """None when the file at ``path`` matches its manifest entry (by bytes, or by value), else why not."""
    path = Path(path)
    size, digest = path.stat().st_size, sha256_file(path)
    if size == entry.size and digest == entry.sha256:
        return None
    if entry.values is None:
        return f"size {size} vs {entry.size}, sha256 {digest[:12]}... vs {entry.sha256[:12]}..."
    return compare_fingerprints(json.loads(entry.values), fingerprint_file(path, entry.path))


def compare_manifest(root: Path, expected: list[ManifestEntry], exclude: frozenset[str] = frozenset()) -> list[str]:
    """Differences between the files below ``root`` and a manifest, one readable line each (empty: the same)."""
    root = Path(root)
    actual = {p.relative_to(root).as_posix() for p in _files(root, exclude)} if root.is_dir() else set()
    wanted = {e.path: e for e in expected}
    problems = [f"missing: {p}" for p in sorted(wanted.keys() - actual)]
    problems += [f"not in the manifest: {p}" for p in sorted(actual - wanted.keys())]
    for relative in sorted(wanted.keys() & actual):
        problem = compare_entry(root / relative, wanted[relative])
        if problem:
            problems.append(f"differs: {relative} ({problem})")
    return problems


def install_tree(staging: Path, target: Path, exclude: frozenset[str] = frozenset()) -> list[str]:
    """Make ``target`` hold what ``staging`` holds, keeping every file of ``target`` that already agrees.

    A file of ``target`` that equals its new version by value (:func:`files_agree`) is left as it is, so
    regenerating a dataset on another processor does not rewrite its committed sidecars with last-digit
    differences; the files of a recording with a content digest are left only when identical (see the module
    text). Files of ``target`` that ``staging`` lacks are removed, except ``exclude``d bookkeeping. The
    staging folder is consumed. Returns the relative paths that were replaced or added.
    """
    staging, target = Path(staging), Path(target)
    target.mkdir(parents=True, exist_ok=True)
    new = {p.relative_to(staging).as_posix(): p for p in _files(staging, frozenset())}
    # Recordings whose sidecar carries a content digest: their files are kept only when identical.
    digested = tuple(
        relative[: -len("motion.json")]
        for relative, source in new.items()
        if relative.endswith("_motion.json") and _CONTENT_DIGEST_KEY in source.read_bytes()
    )
    changed = []
    for relative, source in new.items():
        destination = target / relative
        if destination.is_file() and relative not in exclude:
            if relative.startswith(digested):
                if destination.stat().st_size == source.stat().st_size and sha256_file(destination) == sha256_file(
                    source
                ):
                    continue
            elif files_agree(destination, source, relative):
                continue
        destination.parent.mkdir(parents=True, exist_ok=True)
        os.replace(source, destination)
        changed.append(relative)
    for path in _files(target, exclude):
        if path.relative_to(target).as_posix() not in new:
            path.unlink()
    for folder in sorted((p for p in target.rglob("*") if p.is_dir()), key=lambda p: len(p.parts), reverse=True):
        if not any(folder.iterdir()):
            folder.rmdir()
    shutil.rmtree(staging, ignore_errors=True)
    return changed
