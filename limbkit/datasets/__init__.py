"""The public datasets limbkit is checked against: registry, one resolution rule, verification and download.

None of these recordings was made by the limbkit project. Each :class:`DatasetInfo` names the upstream
repository and commit, the licence, how to cite it, and every file with its size and SHA-256, so that a copy
can be verified byte for byte wherever it comes from.

Where a dataset is looked for (:func:`resolve`, :func:`resolve_copy`), in order:

1. an explicit ``path`` given by the caller (e.g. a notebook's ``parameters`` cell);
2. ``$LIMBKIT_DATA/<name>``;
3. ``<repository>/data/external/<name>`` (where ``limbkit fetch-data NAME`` puts it);
4. ``<repository>/../shared/data/<name>`` (a copy kept beside the repository).

``<repository>`` is the folder holding limbkit's ``pyproject.toml``: the one above the imported package, then
the one above the current working directory.

The two places a user names (1 and 2) are *used* whenever they exist, never passed over for another copy. Such a
folder may be anyone's copy in the registered layout: the whole upstream dataset, other subjects or recordings,
part of the registered files. Every registered file present there is checked against its registered size and
SHA-256 (a mismatch is a :class:`DatasetCopyError` naming the file); every other file is analysed too, and the
copy is reported as *not the registered copy* (a :class:`DatasetCopyWarning`, and the :class:`DatasetCopy` that
:func:`resolve_copy` returns says what was checked, absent and extra). A folder holding nothing of the dataset's
layout is an error naming what was expected. If ``$LIMBKIT_DATA`` is set but has no ``<name>`` folder, limbkit
says so loudly (a :class:`DatasetFallbackWarning` naming both folders) and goes on to the next place: one
``$LIMBKIT_DATA`` serves several datasets, and a user who keeps only some of them there still gets the others,
never silently. The places limbkit manages itself (3 and 4) count only when they hold every registered file.

The modules, each importable on its own (every name below is also importable from ``limbkit.datasets``):

=================  ==============================================================================================
``errors``         the errors and warnings (:class:`DatasetNotFound`, :class:`DatasetCopyError`, ...)
``model``          :class:`DatasetInfo`, :class:`DatasetFile`
``file_tables``    the file tables of the registered copies (path, size, SHA-256), one per dataset
``registry``       :data:`DATASETS`, :func:`dataset_info`
``resolution``     the resolution rule: :func:`resolve`, :func:`resolve_copy`, :func:`inspect_copy`, ...
``download``       :func:`verify` and :func:`fetch`
``load_report``    :class:`LoadReport` and :class:`DroppedRow`, what the text loaders share
``wise``           the WISE trials and peak tables, whose column layout needs explaining
``broad``          BROAD trials into Sessions
``tyrex``          the tyrex smartphone recordings into Sessions
``xsens_export``   Xsens MT Manager text exports into Recordings
=================  ==============================================================================================
"""

from __future__ import annotations

import importlib

from limbkit.datasets.download import DOWNLOAD_DEADLINE_S, fetch, verify
from limbkit.datasets.errors import (
    DatasetChecksumError,
    DatasetCopyError,
    DatasetCopyWarning,
    DatasetDownloadError,
    DatasetFallbackWarning,
    DatasetNotFound,
)
from limbkit.datasets.load_report import DroppedRow, LoadReport
from limbkit.datasets.model import RAW_URL, DatasetFile, DatasetInfo
from limbkit.datasets.registry import DATASETS, dataset_info
from limbkit.datasets.resolution import (
    DATA_ENV_VAR,
    DatasetCopy,
    candidate_folders,
    find_repo_root,
    how_to_get,
    inspect_copy,
    missing_files,
    pytest_skip_if_missing,
    require,
    resolve,
    resolve_copy,
)

_LOADERS = {
    "limbkit.datasets.wise": (
        "WISE_MISSING_VALUE",
        "WISE_HEADER",
        "WISE_ROW_FIELDS",
        "WISE_COLUMNS",
        "WISE_EXERCISES",
        "WiseSurvey",
        "load_wise_trial",
        "load_wise_peaks",
        "wise_survey",
        "wise_trials",
        "wise_peak_tables",
    ),
    "limbkit.datasets.broad": (
        "BROAD_VARIABLES",
        "broad_group",
        "read_broad_arrays",
        "load_broad_trial",
        "broad_trial_files",
    ),
    "limbkit.datasets.tyrex": (
        "TYREX_PHONE_STREAMS",
        "TYREX_RECORDING_FILES",
        "TYREX_IOS_RECORDING_FILES",
        "TYREX_REGISTERED_RECORDINGS",
        "STANDARD_GRAVITY_M_S2",
        "TyrexSurvey",
        "load_tyrex_recording",
        "tyrex_survey",
        "tyrex_recordings",
    ),
    "limbkit.datasets.xsens_export": ("load_mtmanager",),
}
"""Loader module -> the names it provides. The loaders need numpy, pandas and scipy; they are imported on first use
of one of their names so that importing the registry (``limbkit fetch-data``, a test's skip) stays light."""

_MODULE_OF = {name: module for module, names in _LOADERS.items() for name in names}

__all__ = [
    "DATASETS",
    "DATA_ENV_VAR",
    "DOWNLOAD_DEADLINE_S",
    "RAW_URL",
    "DatasetChecksumError",
    "DatasetCopy",
    "DatasetCopyError",
    "DatasetCopyWarning",
    "DatasetDownloadError",
    "DatasetFallbackWarning",
    "DatasetFile",
    "DatasetInfo",
    "DatasetNotFound",
    "DroppedRow",
    "LoadReport",
    "candidate_folders",
    "dataset_info",
    "fetch",
    "find_repo_root",
    "how_to_get",
    "inspect_copy",
    "missing_files",
    "pytest_skip_if_missing",
    "require",
    "resolve",
    "resolve_copy",
    "verify",
    *_MODULE_OF,
]


def __getattr__(name: str):
    module = _MODULE_OF.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_MODULE_OF))
