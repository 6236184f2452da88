"""BROAD trials as arrays and their errors as the benchmark defines them; one estimator over trials.

:func:`load_broad` reads the trials into :class:`BroadTrial`; :func:`trial_errors` scores an estimate (or a batch)
by the total, heading and inclination RMSE over the samples flagged ``movement``; :func:`evaluate` runs one
estimator with one parameter set over trials; :func:`group_means` averages a table of errors per group of trials.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from limbkit import analysis, datasets
from limbkit.orientation import ESTIMATORS, InputQualityWarning, peers_fast, prepare_inputs
from limbkit.orientation.reference import initial_orientation

METRICS = ("total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg")
"""The three scores of a trial, in this order wherever errors are stored as arrays."""

GROUPS = ("undisturbed", "acc_disturbed", "mag_disturbed")
"""limbkit's split of the trials: 01-23 undisturbed, 24-27 accelerometer disturbances, 28-39 magnetic ones."""


@dataclass(frozen=True, eq=False)
class BroadTrial:
    """One BROAD trial as arrays.

    Attributes
    ----------
    name : str
        e.g. ``"01_undisturbed_slow_rotation_A"``.
    number : int
        The trial number (1-39).
    group : str
        One of :data:`GROUPS`.
    description : str
        From ``trials.json`` (empty when absent).
    gyr, acc, mag : (N, 3) ndarray
        rad/s, m/s^2, uT, sensor frame.
    q_ref : (N, 4) ndarray
        Optical reference orientation R_GS, NWU (NaN where the optical system lost the body).
    movement : (N,) bool ndarray
        The samples the benchmark scores.
    fs_hz : float
        Sampling rate (285.714 Hz).
    labels : tuple of str
        BROAD's own groups of the trial (``trials.json``: e.g. ``("all_trials", "undisturbed", "rotation", "slow",
        "no_breaks")``); empty when the file is absent (:func:`motion_type` then reads the name).
    """

    name: str
    number: int
    group: str
    description: str
    gyr: np.ndarray
    acc: np.ndarray
    mag: np.ndarray
    q_ref: np.ndarray
    movement: np.ndarray
    fs_hz: float
    labels: tuple = ()

    @property
    def n_samples(self) -> int:
        """Samples of the IMU recording."""
        return len(self.gyr)

    @property
    def q0(self) -> np.ndarray:
        """The acc&mag orientation of the first usable sample: every filter's start, 9D or 6D (a 6D filter never
        sees the magnetometer afterwards, so its heading error measures drift, as for ``vqf_6d``).
        """
        return initial_orientation(prepare_inputs(self.gyr, self.acc, self.mag, warn=False))

    @property
    def duration_s(self) -> float:
        """Length of the recording in seconds."""
        return self.n_samples / self.fs_hz

    @classmethod
    def from_session(cls, session) -> BroadTrial:
        """From the :class:`~limbkit.recording.Session` of :func:`limbkit.datasets.load_broad_trial`."""
        imu, omc = session.recordings["imu"], session.recordings["omc"]
        info = imu.info
        return cls(
            name=info["trial"],
            number=int(info["trial"].split("_", 1)[0]),
            group=info["error_group"],
            description=info.get("description", ""),
            gyr=np.ascontiguousarray(imu.vectors("imu", "gyr"), dtype=float),
            acc=np.ascontiguousarray(imu.vectors("imu", "acc"), dtype=float),
            mag=np.ascontiguousarray(imu.vectors("imu", "mag"), dtype=float),
            q_ref=np.ascontiguousarray(omc.vectors("imu", "ori"), dtype=float),
            movement=omc.vectors("movement", "flag").astype(bool),
            fs_hz=imu.fs_hz,
            labels=tuple(info.get("groups", ())),
        )


def load_broad(root: Path | str | None = None, *, trials: Iterable[int | str] | None = None) -> list[BroadTrial]:
    """The BROAD trials found in ``root`` (default: :func:`limbkit.datasets.resolve` of ``"broad"``).

    Parameters
    ----------
    root : path, optional
        Folder of ``NN_*.mat`` (or ``.hdf5``) trial files.
    trials : iterable of int or str, optional
        Trial numbers or names to keep (default: all found).
    """
    root = datasets.resolve("broad", root) if root is None else Path(root)
    files = datasets.broad_trial_files(root)
    if trials is not None:
        wanted = {str(t) if isinstance(t, str) else int(t) for t in trials}
        files = [f for f in files if f.stem in wanted or int(f.stem.split("_", 1)[0]) in wanted]
    if not files:
        raise FileNotFoundError(f"no BROAD trial files (NN_*.mat) in {root}")
    return [BroadTrial.from_session(datasets.load_broad_trial(f)) for f in files]


def trial_errors(q_est, q_ref, movement) -> np.ndarray:
    """Total, heading and inclination RMSE (deg) of estimate(s) against the reference, over ``movement``.

    Parameters
    ----------
    q_est : (N, 4) or (B, N, 4) array_like
        Estimated R_GS, same global frame as ``q_ref``.
    q_ref : (N, 4) array_like
        Reference; NaN samples are ignored.
    movement : (N,) bool array_like
        Samples scored.

    Returns
    -------
    (3,) or (B, 3) ndarray
        ``[total, heading, inclination]`` RMSE in degrees (:data:`METRICS`).
    """
    q_est = np.asarray(q_est, dtype=float)
    movement = np.asarray(movement, dtype=bool)
    q_ref = np.asarray(q_ref, dtype=float)
    if q_est.shape[-2] != len(q_ref) or len(movement) != len(q_ref):
        raise ValueError(
            f"q_est {q_est.shape}, q_ref {q_ref.shape} and movement {movement.shape} must have the "
            "same number of samples"
        )
    # Only the scored samples are needed: compress first (a third of the work, less memory).
    e = analysis.orientation_error(np.compress(movement, q_est, axis=-2), q_ref[movement])
    axis = e.total_rad.ndim - 1
    values = [analysis.rmse(x, axis=axis) for x in (e.total_rad, e.heading_rad, e.inclination_rad)]
    return np.rad2deg(np.stack(np.broadcast_arrays(*values), axis=-1))


def resolve_estimator(estimator) -> tuple[str, Callable]:
    """``(label, function)`` of an estimator given by name (:data:`limbkit.orientation.ESTIMATORS`,
    ``"madgwick_fast"``, ``"mahony_fast"``) or as a function; an unknown name raises ``KeyError``.
    """
    if isinstance(estimator, str):
        extra = {"madgwick_fast": peers_fast.madgwick_fast, "mahony_fast": peers_fast.mahony_fast}
        if estimator in ESTIMATORS:
            return estimator, ESTIMATORS[estimator]
        if estimator in extra:
            return estimator, extra[estimator]
        raise KeyError(f"unknown estimator {estimator!r}; known: {', '.join([*ESTIMATORS, *extra])}")
    return getattr(estimator, "__name__", "estimator"), estimator


def quiet_input_warnings():
    """An entered ``warnings.catch_warnings`` that ignores :class:`~limbkit.orientation.InputQualityWarning`;
    the caller exits it.
    """
    manager = warnings.catch_warnings()
    manager.__enter__()
    # BROAD has no gaps in the IMU data; the optical NaNs never reach the filters. Any warning would come from a
    # user's data and is silenced here only to keep progress bars readable.
    warnings.simplefilter("ignore", InputQualityWarning)
    return manager


def evaluate(estimator, trials: Sequence[BroadTrial], *, use_mag: bool = True, progress: bool = False, **params):
    """One estimator, one parameter set, every trial: a table of errors.

    Parameters
    ----------
    estimator : str or callable
        A key of :data:`limbkit.orientation.ESTIMATORS` (or ``"madgwick_fast"``/``"mahony_fast"``), or a function
        with the estimator signature.
    trials : sequence of BroadTrial
    use_mag : bool
        Give the filter the magnetometer (9D) or not (6D). A 6D filter starts from :attr:`BroadTrial.q0` (the
        acc&mag orientation of the first sample) unless ``q0`` is among ``params``.
    progress : bool
        Show a progress bar over the trials.
    **params
        Passed to the estimator.

    Returns
    -------
    pandas.DataFrame
        One row per trial: ``trial``, ``number``, ``group``, :data:`METRICS`.
    """
    label, function = resolve_estimator(estimator)
    rows = []
    # Imported here: tqdm.auto warns at import in a kernel without ipywidgets, with the interpreter's path, and
    # the notebooks that only read the stored benchmark must not carry that line.
    from tqdm.auto import tqdm

    manager = quiet_input_warnings()
    try:
        for trial in tqdm(trials, desc=label, unit="trial", disable=not progress, leave=False):
            start = {} if use_mag or "q0" in params else {"q0": trial.q0}
            q = function(trial.gyr, trial.acc, trial.mag if use_mag else None, fs_hz=trial.fs_hz, **start, **params)
            rows.append((trial.name, trial.number, trial.group, *trial_errors(q, trial.q_ref, trial.movement)))
    finally:
        manager.__exit__(None, None, None)
    return pd.DataFrame(rows, columns=["trial", "number", "group", *METRICS])


def group_means(table) -> dict:
    """Mean of each metric over all trials and per group of :data:`GROUPS` present: ``{group: {metric: deg}}``."""
    out = {"all": {m: float(table[m].mean()) for m in METRICS}}
    for group in GROUPS:
        part = table[table["group"] == group]
        if len(part):
            out[group] = {m: float(part[m].mean()) for m in METRICS}
    return out


def json_scalar(value):
    """A JSON-friendly Python scalar."""
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating, float)):
        return float(value)
    return value


def table_records(table) -> list[dict]:
    """A table of errors as JSON-ready rows (one dict per trial)."""
    return [{k: json_scalar(v) for k, v in row.items()} for row in table.to_dict("records")]
