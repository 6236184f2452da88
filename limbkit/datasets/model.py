"""What a registered dataset is: a :class:`DatasetInfo` (source, terms, layout) and its :class:`DatasetFile` entries."""

from __future__ import annotations

import urllib.parse
from dataclasses import dataclass

RAW_URL = "https://raw.githubusercontent.com/{repository}/{commit}/{path}"
"""Upstream raw-file URL pattern."""


@dataclass(frozen=True)
class DatasetFile:
    """One file of a dataset.

    Attributes
    ----------
    path : str
        Path inside the dataset folder, forward slashes.
    size_bytes : int
        Exact size.
    sha256 : str
        Hex SHA-256 of the content.
    upstream_path : str
        Path of the same file in the upstream repository at :attr:`DatasetInfo.commit`.
    """

    path: str
    size_bytes: int
    sha256: str
    upstream_path: str


@dataclass(frozen=True)
class DatasetInfo:
    """A public dataset: where it comes from, its terms, and its files.

    Attributes
    ----------
    name : str
        limbkit's name for it, also the folder name (``data/external/<name>``).
    repository : str
        Upstream GitHub repository, ``owner/name``.
    commit : str
        Upstream commit the files were taken from.
    upstream_folder : str
        The upstream folder most files come from (for people browsing the repository).
    licence : str
        Licence of the data (the upstream licence file is one of :attr:`files`).
    citation : str
        How to cite the source.
    description : str
        What it is and what limbkit checks with it.
    files : tuple of DatasetFile
        Every file limbkit expects, licence file included.
    layout : tuple of str
        Glob patterns (relative to the dataset folder) of the data files of the dataset's layout, registered or
        not: a folder holding none of them and none of the registered files is not a copy of the dataset.
    layout_description : str
        The layout in words, for messages.
    """

    name: str
    repository: str
    commit: str
    upstream_folder: str
    licence: str
    citation: str
    description: str
    files: tuple[DatasetFile, ...]
    layout: tuple[str, ...] = ()
    layout_description: str = ""

    @property
    def total_bytes(self) -> int:
        """Sum of the file sizes."""
        return sum(f.size_bytes for f in self.files)

    @property
    def homepage(self) -> str:
        """The upstream folder at the pinned commit, on GitHub."""
        return f"https://github.com/{self.repository}/tree/{self.commit}/{urllib.parse.quote(self.upstream_folder)}"

    def url(self, file: DatasetFile, base_url: str | None = None) -> str:
        """Download URL of ``file``: the raw upstream URL, or ``base_url`` + upstream path for a mirror."""
        quoted = urllib.parse.quote(file.upstream_path)
        if base_url is not None:
            return base_url.rstrip("/") + "/" + quoted
        return RAW_URL.format(repository=self.repository, commit=self.commit, path=quoted)

    def file(self, path: str) -> DatasetFile:
        """The registered file at ``path`` (inside the dataset folder)."""
        for entry in self.files:
            if entry.path == path:
                return entry
        raise KeyError(f"dataset {self.name!r} has no file {path!r}")
