"""Trial-agnostic parameter search: every point of a grid on every trial, and the benchmark's choice (TAGP).

:func:`grid_search` evaluates a parameter grid over trials, using the estimator's batch axis when it has one (the
compiled kernels of :mod:`limbkit.orientation`: a whole chunk of the grid per call); :class:`GridResult` holds every
trial's errors at every grid point and the point of least mean total RMSE.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from limbkit.benchmark.trials import (
    METRICS,
    BroadTrial,
    json_scalar,
    quiet_input_warnings,
    resolve_estimator,
    trial_errors,
)


@dataclass
class GridResult:
    """Errors of every trial at every point of a parameter grid, and the trial-agnostic choice.

    Attributes
    ----------
    estimator : str
    use_mag : bool
    names : list of str
        Parameter names, in grid order.
    values : list of ndarray
        The values of each parameter; the grid is their Cartesian product (last parameter fastest).
    trials : list of str
    groups : list of str
    errors : ndarray, shape (n_trials, n_points, 3)
        RMSE (deg) per trial, grid point and metric (:data:`METRICS`).
    fixed : dict
        Parameters held fixed during the search.
    """

    estimator: str
    use_mag: bool
    names: list
    values: list
    trials: list
    groups: list
    errors: np.ndarray
    fixed: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, ...]:
        """The number of values of each parameter."""
        return tuple(len(v) for v in self.values)

    @property
    def mean_errors(self) -> np.ndarray:
        """``(n_points, 3)``: mean over the trials (NaN ignored only if every trial is NaN... it never is)."""
        return self.errors.mean(axis=0)

    @property
    def best_index(self) -> int:
        """Flat index of the TAGP: the grid point of least mean total RMSE."""
        return int(np.argmin(self.mean_errors[:, 0]))

    def point(self, index: int) -> dict:
        """The parameters of flat grid index ``index`` (plus the fixed ones)."""
        multi = np.unravel_index(index, self.shape)
        chosen = {name: json_scalar(values[i]) for name, values, i in zip(self.names, self.values, multi, strict=True)}
        return {**self.fixed, **chosen}

    @property
    def best_params(self) -> dict:
        """The parameters of the TAGP (plus the fixed ones)."""
        return self.point(self.best_index)

    @property
    def best_mean(self) -> np.ndarray:
        """Mean [total, heading, inclination] RMSE (deg) at the TAGP."""
        return self.mean_errors[self.best_index]

    @property
    def on_edge(self) -> list[str]:
        """Parameters whose TAGP value is the first or last of its grid (the optimum may lie outside it)."""
        multi = np.unravel_index(self.best_index, self.shape)
        named = zip(self.names, self.values, multi, strict=True)
        return [n for n, v, i in named if len(v) > 2 and i in (0, len(v) - 1)]

    def table(self, index: int | None = None):
        """Per-trial errors at ``index`` (default the TAGP), as :func:`evaluate` returns them."""
        index = self.best_index if index is None else index
        rows = [
            (t, int(t.split("_", 1)[0]), g, *self.errors[i, index])
            for i, (t, g) in enumerate(zip(self.trials, self.groups, strict=True))
        ]
        return pd.DataFrame(rows, columns=["trial", "number", "group", *METRICS])

    def landscape(self, metric: str = "total_rmse_deg") -> np.ndarray:
        """Mean of ``metric`` over the trials, shaped like the grid."""
        return self.mean_errors[:, METRICS.index(metric)].reshape(self.shape)

    def subset(self, fixed: Mapping) -> GridResult:
        """The part of the grid where each parameter of ``fixed`` has the given value (one of its grid values):
        the search as it would have been with those parameters held there.
        """
        errors = self.errors.reshape(len(self.trials), *self.shape, 3)
        values = list(self.values)
        for name, value in fixed.items():
            axis = self.names.index(name)
            matches = np.flatnonzero(
                np.isclose(np.asarray(self.values[axis], dtype=float), float(value), rtol=1e-12, atol=0.0)
            )
            if len(matches) != 1:
                raise ValueError(f"{name}={value!r} is not a value of the grid ({list(self.values[axis])})")
            errors = np.take(errors, matches, axis=1 + axis)
            values[axis] = np.asarray(self.values[axis])[matches]
        return GridResult(
            estimator=self.estimator,
            use_mag=self.use_mag,
            names=list(self.names),
            values=values,
            trials=list(self.trials),
            groups=list(self.groups),
            errors=errors.reshape(len(self.trials), -1, 3),
            fixed=dict(self.fixed),
        )

    def to_dict(self) -> dict:
        """The stored form (errors rounded to 1e-6 deg), read back by :meth:`from_dict`."""
        return {
            "estimator": self.estimator,
            "use_mag": self.use_mag,
            "names": list(self.names),
            "values": [[json_scalar(v) for v in values] for values in self.values],
            "trials": list(self.trials),
            "groups": list(self.groups),
            "fixed": {k: json_scalar(v) for k, v in self.fixed.items()},
            "metrics": list(METRICS),
            "errors": np.round(self.errors, 6).tolist(),
            "best_params": self.best_params,
            "best_mean": [float(x) for x in self.best_mean],
        }

    @classmethod
    def from_dict(cls, document: Mapping) -> GridResult:
        """The result stored by :meth:`to_dict`."""
        return cls(
            estimator=document["estimator"],
            use_mag=bool(document["use_mag"]),
            names=list(document["names"]),
            values=[np.asarray(v) for v in document["values"]],
            trials=list(document["trials"]),
            groups=list(document["groups"]),
            errors=np.asarray(document["errors"], dtype=float),
            fixed=dict(document.get("fixed", {})),
        )


def grid_search(
    estimator,
    trials: Sequence[BroadTrial],
    grid: Mapping[str, Sequence],
    *,
    use_mag: bool = True,
    fixed: Mapping | None = None,
    batch: bool = True,
    chunk_size: int = 32,
    progress: bool = True,
) -> GridResult:
    """Evaluate every point of a parameter grid on every trial; the TAGP is :attr:`GridResult.best_params`.

    Parameters
    ----------
    estimator : str or callable
        As for :func:`evaluate`.
    trials : sequence of BroadTrial
    grid : mapping of str to sequence
        Parameter name -> values; every combination is evaluated.
    use_mag : bool
        9D (with magnetometer) or 6D.
    fixed : mapping, optional
        Further parameters, the same at every grid point.
    batch : bool
        The estimator takes 1-D parameter arrays (the compiled kernels): a chunk of ``chunk_size`` grid points is
        one call per trial. Otherwise one call per trial and point.
    chunk_size : int
        Grid points per call in batch mode (memory: ``chunk_size * N * 32`` bytes per call).
    progress : bool
        A progress bar over trials x chunks.

    Returns
    -------
    GridResult
    """
    label, function = resolve_estimator(estimator)
    names = list(grid)
    if not names:
        raise ValueError("grid must name at least one parameter")
    values = [np.atleast_1d(np.asarray(grid[n])) for n in names]
    if any(len(v) == 0 for v in values):
        counts = dict(zip(names, map(len, values), strict=True))
        raise ValueError(f"every grid parameter needs at least one value: {counts}")
    points = list(itertools.product(*[range(len(v)) for v in values]))
    columns = {n: np.array([v[p[i]] for p in points]) for i, (n, v) in enumerate(zip(names, values, strict=True))}
    fixed = dict(fixed or {})
    errors = np.empty((len(trials), len(points), 3))
    step = chunk_size if batch else 1
    chunks = [slice(s, min(s + step, len(points))) for s in range(0, len(points), step)]
    # Imported here: tqdm.auto warns at import in a kernel without ipywidgets, with the interpreter's path, and
    # the notebooks that only read the stored benchmark must not carry that line.
    from tqdm.auto import tqdm

    manager = quiet_input_warnings()
    try:
        with tqdm(
            total=len(trials) * len(chunks),
            desc=f"{label} {'9D' if use_mag else '6D'}",
            unit="call",
            disable=not progress,
            leave=False,
        ) as bar:
            for t, trial in enumerate(trials):
                mag = trial.mag if use_mag else None
                start = {} if use_mag or "q0" in fixed else {"q0": trial.q0}
                for part in chunks:
                    if batch:
                        chosen = {n: c[part] for n, c in columns.items()}
                        q = function(trial.gyr, trial.acc, mag, fs_hz=trial.fs_hz, **start, **fixed, **chosen)
                        if q.ndim == 2:
                            q = q[None]
                        errors[t, part] = trial_errors(q, trial.q_ref, trial.movement)
                    else:
                        chosen = {n: json_scalar(c[part.start]) for n, c in columns.items()}
                        q = function(trial.gyr, trial.acc, mag, fs_hz=trial.fs_hz, **start, **fixed, **chosen)
                        errors[t, part.start] = trial_errors(q, trial.q_ref, trial.movement)
                    bar.update(1)
    finally:
        manager.__exit__(None, None, None)
    return GridResult(
        estimator=label,
        use_mag=use_mag,
        names=names,
        values=values,
        trials=[t.name for t in trials],
        groups=[t.group for t in trials],
        errors=errors,
        fixed=fixed,
    )
