"""BROAD (Laidig et al. 2021, dlaidig/broad): the trial files read and checked (:func:`read_broad_arrays`) and
loaded into a :class:`~limbkit.recording.Session` of the IMU and its optical reference (:func:`load_broad_trial`).

Frames: every orientation limbkit returns is R_GS in NWU. BROAD's optical quaternions refer to ENU and are converted
here, once, with :mod:`limbkit.frames` (the only place that knows ENU).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.io import loadmat

from limbkit import frames
from limbkit.recording import Recording, Session

BROAD_VARIABLES: dict[str, int] = {
    "imu_gyr": 3,
    "imu_acc": 3,
    "imu_mag": 3,
    "opt_quat": 4,
    "opt_pos": 3,
    "movement": 1,
    "sampling_rate": 1,
}
"""Variables every BROAD trial file holds (``.mat`` or ``.hdf5``), with their number of columns."""

_BROAD_GROUPS_OF_NUMBER = (
    (range(1, 24), "undisturbed"),
    (range(24, 28), "acc_disturbed"),
    (range(28, 40), "mag_disturbed"),
)


def broad_group(trial: str) -> str:
    """``undisturbed`` (trials 01-23), ``acc_disturbed`` (24-27: tapping, vibration) or ``mag_disturbed`` (28-39),
    from the number that starts a BROAD trial name (e.g. ``"28_disturbed_stationary_magnet_A"``).
    """
    head = Path(str(trial)).name.split("_", 1)[0]
    if not head.isdigit():
        raise ValueError(f"{trial!r} is not a BROAD trial name (NN_<group>_<description>)")
    number = int(head)
    for numbers, group in _BROAD_GROUPS_OF_NUMBER:
        if number in numbers:
            return group
    raise ValueError(f"{trial!r}: BROAD trials are numbered 01-39")


def _read_broad_mat(path: Path) -> dict:
    try:
        content = loadmat(path)
    except Exception as exc:  # scipy raises ValueError, OSError, zlib.error, ... for a damaged file
        raise ValueError(
            f"{path}: not a readable MATLAB file, perhaps truncated ({type(exc).__name__}: {exc}); "
            "fetch it again with `limbkit fetch-data broad`"
        ) from None
    return {k: v for k, v in content.items() if not k.startswith("__")}


def _read_broad_hdf5(path: Path) -> dict:
    try:
        import h5py  # optional: only the .hdf5 form of the trials needs it
    except ImportError:
        raise ImportError(
            f"{path}: reading BROAD .hdf5 files needs the h5py package (pip install h5py); the .mat "
            "files of the same trials need only scipy"
        ) from None

    try:
        with h5py.File(path, "r") as handle:
            content = {name: np.asarray(handle[name]) for name in handle if isinstance(handle[name], h5py.Dataset)}
            for name, value in handle.attrs.items():  # a scalar such as the sampling rate may be an attribute
                content.setdefault(name, np.asarray(value))
    except OSError as exc:
        raise ValueError(f"{path}: not a readable HDF5 file, perhaps truncated ({exc}); fetch it again") from None
    return content


def read_broad_arrays(path: Path | str) -> dict:
    """The variables of one BROAD trial file as float arrays, checked.

    Returns
    -------
    dict
        ``imu_gyr``, ``imu_acc``, ``imu_mag``, ``opt_quat`` (ENU, as stored), ``opt_pos`` (N, k) float arrays,
        ``movement`` (N,) bool, ``sampling_rate`` float (Hz).

    Raises
    ------
    FileNotFoundError
        The file does not exist.
    ValueError
        The file is unreadable or truncated, a variable is missing, has the wrong number of columns or a length
        that differs from ``imu_gyr`` (the message names the file and the variable).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"BROAD trial file not found: {path}")
    suffix = path.suffix.lower()
    if suffix == ".mat":
        content = _read_broad_mat(path)
    elif suffix in (".hdf5", ".h5"):
        content = _read_broad_hdf5(path)
    else:
        raise ValueError(f"{path}: a BROAD trial is a .mat or .hdf5 file, not {suffix or 'a file without suffix'}")
    missing = [name for name in BROAD_VARIABLES if name not in content]
    if missing:
        raise ValueError(
            f"{path}: missing variable(s) {', '.join(missing)} (a BROAD trial holds "
            f"{', '.join(BROAD_VARIABLES)}); the file may be truncated"
        )
    arrays = {}
    n_samples = None
    for name, width in BROAD_VARIABLES.items():
        value = np.asarray(content[name], dtype=float)
        if name == "sampling_rate":
            if value.size != 1 or not np.isfinite(value).all() or value.ravel()[0] <= 0:
                raise ValueError(f"{path}: sampling_rate must be one positive number, got {value.ravel()[:3]}")
            arrays[name] = float(value.ravel()[0])
            continue
        if value.ndim == 1 and width == 1:
            value = value[:, None]
        if value.ndim == 2 and value.shape[1] != width and value.shape[0] == width:
            value = value.T  # HDF5 written from MATLAB's column-major order
        if value.ndim != 2 or value.shape[1] != width:
            raise ValueError(f"{path}: variable {name} must have {width} column(s), got shape {value.shape}")
        if n_samples is None:
            n_samples = len(value)
        elif len(value) != n_samples:
            raise ValueError(
                f"{path}: variable {name} has {len(value)} samples but imu_gyr has {n_samples}; the "
                "file may be truncated"
            )
        arrays[name] = np.ascontiguousarray(value)
    if n_samples == 0:
        raise ValueError(f"{path}: the trial holds no samples")
    movement = arrays["movement"][:, 0]
    if not np.isin(movement, (0.0, 1.0)).all():
        raise ValueError(f"{path}: variable movement must hold only 0 and 1")
    arrays["movement"] = movement.astype(bool)
    return arrays


def _segments(mask):
    """Half-open ``(start, stop)`` index ranges where a boolean mask is True."""
    padded = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    return list(zip(edges[::2], edges[1::2], strict=True))


def _broad_trial_info(path: Path) -> dict:
    """Description and groups of a trial from the ``trials.json`` beside it (empty if there is none)."""
    index = path.parent / "trials.json"
    if not index.is_file():
        return {}
    try:
        document = json.loads(index.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{index}: line {exc.lineno}: not valid JSON ({exc.msg})") from None
    return document.get("trials", {}).get(path.stem, {})


def load_broad_trial(path: Path | str):
    """One BROAD trial (Laidig et al. 2021) as a :class:`~limbkit.recording.Session`.

    Parameters
    ----------
    path : path
        A trial file, ``NN_<group>_<description>.mat`` (as in ``../shared/data/broad/`` and upstream
        ``data_mat/``) or ``.hdf5`` (upstream ``data_hdf5/``, same variables; needs ``h5py``).

    Returns
    -------
    Session
        Subject ``broad``, task ``trialNN``, two recordings on the same time base ``k / sampling_rate``:

        * ``imu``: ``imu_gyr_*`` (rad/s), ``imu_acc_*`` (m/s^2), ``imu_mag_*`` (uT), sensor frame;
        * ``omc``: the optical reference, ``imu_ori_*`` (R_GS of the IMU frame, **NWU**, converted from BROAD's
          ENU), ``imu_pos_*`` (m, NWU), and ``movement_flag`` (1 where the benchmark scores the sample); lost
          optical samples stay NaN. Its events are the movement phases.

        ``meta["limbkit"]`` of each holds the trial name, description, groups (from ``trials.json`` beside the
        file, when present), limbkit's error group (:func:`broad_group`) and the source file.

    Raises
    ------
    FileNotFoundError, ValueError
        See :func:`read_broad_arrays`.
    """
    path = Path(path)
    arrays = read_broad_arrays(path)
    fs_hz = arrays["sampling_rate"]
    n_samples = len(arrays["imu_gyr"])
    time_s = np.arange(n_samples) / fs_hz
    info = _broad_trial_info(path)
    number = path.stem.split("_", 1)[0]
    task = f"trial{number}" if number.isdigit() else "trial"
    meta = {
        "limbkit": {
            "synthetic": False,
            "dataset": "broad",
            "trial": path.stem,
            "description": info.get("description", ""),
            "groups": list(info.get("groups", [])),
            "error_group": broad_group(path.stem) if number.isdigit() else "",
            "source": path.name,
        }
    }
    imu = Recording.from_arrays(
        "imu",
        fs_hz,
        time_s,
        {("imu", "acc"): arrays["imu_acc"], ("imu", "gyr"): arrays["imu_gyr"], ("imu", "mag"): arrays["imu_mag"]},
        units={"acc": "m/s^2", "gyr": "rad/s", "mag": "uT"},
        reference_frame="local",
        meta=meta,
        task_name=task,
    )
    movement = arrays["movement"]
    phases = _segments(movement)
    events = pd.DataFrame(
        {
            "onset": pd.Series([start / fs_hz for start, _ in phases], dtype="float64"),
            "duration": pd.Series([(stop - start) / fs_hz for start, stop in phases], dtype="float64"),
            "trial_type": pd.Series(["movement"] * len(phases), dtype="str"),
        }
    )
    omc = Recording.from_arrays(
        "omc",
        fs_hz,
        time_s,
        {
            ("imu", "ori"): frames.quat_nwu_from_enu(arrays["opt_quat"]),
            ("imu", "pos"): frames.vec_nwu_from_enu(arrays["opt_pos"]),
            ("movement", "flag"): movement.astype(np.int64),
        },
        units={"ori": "n/a", "pos": "m", "flag": "n/a"},
        reference_frame={"ori": "global", "pos": "global", "flag": "n/a"},
        meta=meta,
        events=events,
        task_name=task,
    )
    return Session(subject="broad", task=task, recordings={"imu": imu, "omc": omc})


def broad_trial_files(root: Path | str) -> list[Path]:
    """The BROAD trial files (``NN_*.mat``, else ``NN_*.hdf5``) in ``root``, in trial order."""
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"BROAD folder not found: {root}")
    files = sorted(p for p in root.glob("[0-9][0-9]_*.mat"))
    if not files:
        files = sorted(p for p in root.glob("[0-9][0-9]_*.hdf5"))
    return files
