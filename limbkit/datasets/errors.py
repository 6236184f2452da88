"""The errors and warnings of dataset resolution, verification and download."""

from __future__ import annotations


class DatasetNotFound(FileNotFoundError):
    """No usable copy of a dataset was found; the message says where limbkit looked and how to get it."""


class DatasetDownloadError(OSError):
    """A dataset file could not be downloaded."""


class DatasetChecksumError(DatasetDownloadError):
    """A downloaded file does not have the registered size or SHA-256 (the file has been deleted)."""


class DatasetCopyError(ValueError):
    """A file of a copy that the registry lists does not have its registered size or SHA-256 (names the file)."""


class DatasetCopyWarning(UserWarning):
    """The copy in use is not the registered copy: registered files are absent or other files are present."""


class DatasetFallbackWarning(UserWarning):
    """``$LIMBKIT_DATA`` is set but does not hold the dataset; another copy is used (both folders named)."""
