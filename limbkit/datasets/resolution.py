"""Resolution: which copy of a dataset to use, found by one rule and checked (:func:`resolve`, :func:`resolve_copy`).

Where a dataset is looked for, in order:

1. an explicit ``path`` given by the caller (e.g. a notebook's ``parameters`` cell);
2. ``$LIMBKIT_DATA/<name>``;
3. ``<repository>/data/external/<name>`` (where ``limbkit fetch-data NAME`` puts it);
4. ``<repository>/../shared/data/<name>`` (a copy kept beside the repository).

``<repository>`` is the folder holding limbkit's ``pyproject.toml``: the one above the imported package, then
the one above the current working directory. The package docstring (:mod:`limbkit.datasets`) says how a copy in
each place is checked.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path

from limbkit.datasets.errors import DatasetCopyError, DatasetCopyWarning, DatasetFallbackWarning, DatasetNotFound
from limbkit.datasets.model import DatasetInfo
from limbkit.datasets.registry import dataset_info
from limbkit.manifest import sha256_file

DATA_ENV_VAR = "LIMBKIT_DATA"
"""Environment variable naming a folder that holds datasets as sub-folders (``$LIMBKIT_DATA/<name>``)."""


def find_repo_root(start: Path | str | None = None) -> Path | None:
    """The nearest folder at or above ``start`` (default: the working directory) holding a ``pyproject.toml``."""
    folder = Path(start if start is not None else Path.cwd()).resolve()
    for candidate in (folder, *folder.parents):
        if (candidate / "pyproject.toml").is_file():
            return candidate
    return None


def repo_roots() -> list[Path]:
    """Repositories to look in: the one holding the imported package (an in-tree or editable install), then the
    one around the working directory.
    """
    roots = []
    package_root = Path(__file__).resolve().parents[2]
    if (package_root / "pyproject.toml").is_file():
        roots.append(package_root)
    cwd_root = find_repo_root()
    if cwd_root is not None and cwd_root not in roots:
        roots.append(cwd_root)
    return roots


def missing_files(name: str, root: Path | str) -> list[str]:
    """The dataset's files that do not exist below ``root`` (existence only; see :func:`verify`)."""
    root = Path(root)
    return [f.path for f in dataset_info(name).files if not (root / f.path).is_file()]


def candidate_folders(
    name: str, path: Path | str | None = None, *, repo: Path | str | None = None
) -> list[tuple[str, Path | None]]:
    """The folders :func:`resolve` tries, in order, as ``(label, folder or None when not applicable)``.

    Parameters
    ----------
    name : str
        Dataset name.
    path : path, optional
        The caller's explicit folder.
    repo : path, optional
        Repository root to use instead of the automatic ones (tests, unusual layouts).
    """
    dataset_info(name)
    candidates: list[tuple[str, Path | None]] = [("explicit path", Path(path) if path is not None else None)]
    env = os.environ.get(DATA_ENV_VAR)
    candidates.append((f"${DATA_ENV_VAR}/{name}", Path(env) / name if env else None))
    roots = [Path(repo)] if repo is not None else repo_roots()
    if not roots:
        candidates.append(("a repository (pyproject.toml) above the package or the working directory", None))
    for root in roots:
        candidates.append(("repository data/external", root / "data" / "external" / name))
        candidates.append(("shared data beside the repository", root.parent / "shared" / "data" / name))
    return candidates


def how_to_get(name: str) -> str:
    """Instructions for obtaining a dataset: the fetch command, the upstream URL, licence and citation."""
    info = dataset_info(name)
    return (
        f"Get it with `limbkit fetch-data {name}` ({info.total_bytes / 1e6:.1f} MB from {info.homepage} into "
        f"data/external/{name}/), or point ${DATA_ENV_VAR} at a folder holding {name}/.\n"
        f"Licence: {info.licence}. Please cite: {info.citation}."
    )


@dataclass(frozen=True)
class DatasetCopy:
    """A copy of a dataset as :func:`resolve_copy` found and checked it.

    Attributes
    ----------
    name : str
        Dataset name.
    path : pathlib.Path
        The folder.
    source : str
        Where it was found: ``"explicit path"``, ``"$LIMBKIT_DATA/<name>"``, ``"repository data/external"`` or
        ``"shared data beside the repository"``.
    checked : tuple of str
        Registered files present, each with its registered size and SHA-256.
    absent : tuple of str
        Registered files not present.
    unregistered : tuple of str
        Files present that the registry does not list (hidden files and download leftovers ``*.part`` aside);
        they are analysed like the others, but nobody has checked them.
    """

    name: str
    path: Path
    source: str
    checked: tuple[str, ...]
    absent: tuple[str, ...]
    unregistered: tuple[str, ...]

    @property
    def is_registered_copy(self) -> bool:
        """Every registered file present and checked, and nothing else."""
        return not self.absent and not self.unregistered

    @property
    def complete(self) -> bool:
        """Every registered file present and checked (other files may be present too)."""
        return not self.absent

    def note(self) -> str:
        """One paragraph: what this copy is; says plainly when it is not the registered copy."""
        info = dataset_info(self.name)
        total = len(info.files)
        if self.is_registered_copy:
            return (
                f"{self.name} at {self.path} ({self.source}): the registered copy, all {total} files checked "
                f"(SHA-256; {info.repository} @ {info.commit})."
            )
        extra = ""
        if self.unregistered:
            shown = ", ".join(self.unregistered[:3])
            more = f" and {len(self.unregistered) - 3} more" if len(self.unregistered) > 3 else ""
            extra = (
                f"{len(self.unregistered)} files not in the registry, analysed as found and checked by nobody "
                f"({shown}{more})"
            )
        if self.complete:
            return (
                f"{self.name} at {self.path} ({self.source}) holds the registered copy (all {total} files "
                f"checked, SHA-256) and more: {extra}. Results that include those files are results on this "
                "copy, not limbkit's published numbers."
            )
        parts = [
            f"{len(self.checked)} of its {total} registered files present and checked (SHA-256)",
            f"{len(self.absent)} absent (e.g. {self.absent[0]})",
        ] + ([extra] if extra else [])
        return (
            f"{self.name} at {self.path} ({self.source}) is NOT the registered copy: "
            + "; ".join(parts)
            + ". Results on it are results on this copy, not limbkit's published numbers."
        )


_SHA256_CACHE: dict[tuple[str, int, int], str] = {}


def _cached_sha256(path: Path) -> str:
    """SHA-256 of a file, remembered by (path, size, modification time) so a copy is hashed once per process."""
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key not in _SHA256_CACHE:
        _SHA256_CACHE[key] = sha256_file(path)
    return _SHA256_CACHE[key]


def _is_listed_file(relative: str) -> bool:
    """Whether a file below a dataset folder counts (hidden files, download leftovers and caches do not)."""
    parts = relative.split("/")
    return not any(part.startswith(".") or part == "__pycache__" for part in parts) and not relative.endswith(".part")


def _layout_files(info: DatasetInfo, folder: Path) -> list[str]:
    """Files below ``folder`` matching the dataset's layout patterns, relative, sorted."""
    found = set()
    for pattern in info.layout:
        for match in folder.glob(pattern):
            if match.is_file():
                relative = match.relative_to(folder).as_posix()
                if _is_listed_file(relative):
                    found.add(relative)
    return sorted(found)


def _expected_layout(info: DatasetInfo) -> str:
    example = next(
        (f.path for f in info.files if any(Path(f.path).match(p) for p in info.layout)),
        info.files[0].path if info.files else "",
    )
    layout = f"{info.layout_description} " if info.layout_description else ""
    return f"expected the {info.name} layout: {layout}(e.g. {example})"


def inspect_copy(name: str, folder: Path | str, source: str = "explicit path") -> DatasetCopy:
    """Check a folder as a copy of dataset ``name``: registered files against the registry, the rest listed.

    Parameters
    ----------
    name : str
        Dataset name.
    folder : path
        The folder (must exist).
    source : str
        Where it was found, for the messages.

    Returns
    -------
    DatasetCopy

    Raises
    ------
    DatasetCopyError
        A registered file present in ``folder`` has another size or SHA-256 than registered (names the file and
        both values).
    DatasetNotFound
        ``folder`` does not exist, or holds neither a registered file nor a file of the dataset's layout (the
        message names the layout expected).
    """
    info = dataset_info(name)
    folder = Path(folder)
    if not folder.is_dir():
        raise DatasetNotFound(f"dataset {name!r}: {source} {folder} does not exist.\n" + how_to_get(name))
    registered = {f.path: f for f in info.files}
    checked, absent = [], []
    for entry in info.files:
        target = folder / entry.path
        if not target.is_file():
            absent.append(entry.path)
            continue
        size = target.stat().st_size
        if size != entry.size_bytes:
            raise DatasetCopyError(
                f"{target}: {size} B, but the registered {name} file {entry.path} has "
                f"{entry.size_bytes} B ({info.repository} @ {info.commit}); it is another "
                "version of the file: restore it (`limbkit fetch-data "
                f"{name} --dest {folder}`) or give it another name"
            )
        sha256 = _cached_sha256(target)
        if sha256 != entry.sha256:
            raise DatasetCopyError(
                f"{target}: SHA-256 {sha256}, but the registered {name} file {entry.path} has "
                f"{entry.sha256} ({info.repository} @ {info.commit}); it is another version of "
                f"the file: restore it (`limbkit fetch-data {name} --dest {folder}`) or give it "
                "another name"
            )
        checked.append(entry.path)
    unregistered = []
    for item in folder.rglob("*"):
        if item.is_file():
            relative = item.relative_to(folder).as_posix()
            if relative not in registered and _is_listed_file(relative):
                unregistered.append(relative)
    unregistered.sort()
    if not checked and not _layout_files(info, folder):
        found = f"{len(unregistered)} other files (e.g. {unregistered[0]})" if unregistered else "no files"
        raise DatasetNotFound(
            f"dataset {name!r}: {source} {folder} holds none of the {name} files ({found}); "
            f"{_expected_layout(info)}.\n" + how_to_get(name)
        )
    return DatasetCopy(
        name=name,
        path=folder,
        source=source,
        checked=tuple(checked),
        absent=tuple(absent),
        unregistered=tuple(unregistered),
    )


def resolve_copy(
    name: str,
    path: Path | str | None = None,
    *,
    repo: Path | str | None = None,
    warn: bool = True,
    _stacklevel: int = 2,
) -> DatasetCopy:
    """The copy of dataset ``name`` to use, checked (see the module docstring for the rule).

    Tries, in order: ``path``, ``$LIMBKIT_DATA/<name>``, ``<repository>/data/external/<name>``,
    ``<repository>/../shared/data/<name>``.

    * ``path`` and ``$LIMBKIT_DATA/<name>``: the first that exists is used, whatever it holds of the dataset
      (:func:`inspect_copy`: registered files present are checked, others listed; a folder holding nothing of the
      layout is an error). When ``path`` is given but unusable, that is an error: a researcher who names a folder
      is never given another copy instead.
    * ``$LIMBKIT_DATA`` set without a ``<name>`` folder: a :class:`DatasetFallbackWarning` naming that folder and
      the copy used instead.
    * ``data/external/<name>`` and ``../shared/data/<name>`` count only when they hold every registered file.

    A copy that is not the registered copy (:attr:`DatasetCopy.is_registered_copy` false) raises a
    :class:`DatasetCopyWarning` with :meth:`DatasetCopy.note` (unless ``warn`` is false).

    Raises
    ------
    DatasetNotFound
        No usable copy; with every place looked, why it did not qualify, and how to get the dataset.
    DatasetCopyError
        A registered file of the copy is altered (names the file).
    KeyError
        For an unknown dataset name.
    """
    looked = []
    env_missing = None
    for label, folder in candidate_folders(name, path, repo=repo):
        if folder is None:
            reason = "not set" if label.startswith("$") else "not given" if label == "explicit path" else "none found"
            looked.append(f"  - {label}: {reason}")
            continue
        user_named = label == "explicit path" or label.startswith("$")
        if not folder.is_dir():
            if label == "explicit path":
                raise DatasetNotFound(
                    f"dataset {name!r}: the explicit path {folder} does not exist.\n" + how_to_get(name)
                )
            if label.startswith("$"):
                env_missing = folder
            looked.append(f"  - {label}: {folder}: does not exist")
            continue
        if user_named:
            copy = inspect_copy(name, folder, source=label)
        else:
            missing = missing_files(name, folder)
            if missing:
                total = len(dataset_info(name).files)
                looked.append(f"  - {label}: {folder}: {len(missing)} of {total} files missing (e.g. {missing[0]})")
                continue
            copy = inspect_copy(name, folder, source=label)
        if env_missing is not None:
            warnings.warn(
                f"${DATA_ENV_VAR} is set, but {env_missing} does not exist: {name} is taken from "
                f"{copy.path} ({copy.source}) instead. Put your copy at {env_missing} to use it.",
                DatasetFallbackWarning,
                stacklevel=_stacklevel,
            )
        if warn and not copy.is_registered_copy:
            warnings.warn(copy.note(), DatasetCopyWarning, stacklevel=_stacklevel)
        return copy
    raise DatasetNotFound(f"dataset {name!r} not found. Looked in:\n" + "\n".join(looked) + "\n" + how_to_get(name))


def resolve(name: str, path: Path | str | None = None, *, repo: Path | str | None = None) -> Path:
    """The folder holding dataset ``name``: :func:`resolve_copy` (same rule, checks and warnings), its path.

    Parameters
    ----------
    name : str
        Dataset name (a key of :data:`DATASETS`).
    path : path, optional
        An explicit folder. If it is given but unusable, that is an error: a researcher who names a folder
        must never be given another copy instead.
    repo : path, optional
        Repository root to use instead of the automatic ones.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    DatasetNotFound, DatasetCopyError, KeyError
        See :func:`resolve_copy`.
    """
    return resolve_copy(name, path, repo=repo, _stacklevel=3).path


def require(name: str, path: Path | str | None = None) -> Path:
    """:func:`resolve` for notebooks and scripts: the folder, or :class:`DatasetNotFound` saying how to get it."""
    return resolve(name, path)


def pytest_skip_if_missing(name: str, path: Path | str | None = None) -> Path:
    """:func:`resolve`, or skip the calling test with the :class:`DatasetNotFound` message."""
    try:
        return resolve(name, path)
    except DatasetNotFound as exc:
        import pytest  # only a test calls this; limbkit itself does not need pytest

        pytest.skip(str(exc))
