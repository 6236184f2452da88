"""Cross-validation of a grid search: parameters tuned on some trials, scored on the others.

:func:`cross_validate` turns one grid search into out-of-fold errors: for each fold of trials (by default leave one
BROAD motion type out, :func:`trial_folds`), the parameters chosen on the other folds (:func:`select_point`) score
the held-out trials; the TAGP on all trials gives the in-sample errors, which flatter a filter tuned on the very
trials it is scored on. :func:`defaults_check` asks, through the same errors, whether another value of a parameter
would do better out of fold than its registered default.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from limbkit.benchmark.grid import GridResult, grid_search
from limbkit.benchmark.trials import METRICS, BroadTrial, group_means, json_scalar, table_records

MOTION_TYPES = (
    "rotation",
    "translation",
    "combined",
    "tapping",
    "vibration",
    "stationary_magnet",
    "attached_magnet",
    "office_environment",
    "mixed",
)
"""BROAD's own second-level groups of a trial (``trials.json``): the kind of motion of an undisturbed trial, the
kind of disturbance of a disturbed one. Every trial has exactly one; they are the folds of
``cross_validate(..., folds="motion")``."""

_MOTION_TYPE_WORDS = (
    ("stationary_magnet", "stationary_magnet"),
    ("attached_magnet", "attached_magnet"),
    ("office", "office_environment"),
    ("mixed", "mixed"),
    ("tapping", "tapping"),
    ("vibration", "vibration"),
    ("rotation", "rotation"),
    ("translation", "translation"),
    ("combined", "combined"),
)

SELECTION_RULES = ("mean", "fold_mean", "worst_fold")
"""How a parameter point is chosen from errors on a set of trials (:func:`select_point`)."""


def motion_type(trial: BroadTrial) -> str:
    """The trial's motion type (one of :data:`MOTION_TYPES`): from BROAD's groups (``trials.json``) when the
    loader found them, else from the words of the trial's name.
    """
    found = [label for label in trial.labels if label in MOTION_TYPES]
    if len(found) == 1:
        return found[0]
    for word, kind in _MOTION_TYPE_WORDS:
        if word in trial.name:
            return kind
    raise ValueError(f"{trial.name}: no BROAD motion type ({', '.join(MOTION_TYPES)}) in its groups or its name")


def trial_folds(trials: Sequence[BroadTrial], folds="motion") -> dict[str, list[str]]:
    """A partition of the trials into folds: ``{fold name: [trial names]}``, in trial order.

    Parameters
    ----------
    trials : sequence of BroadTrial
    folds : ``"motion"``, ``"trial"``, int or mapping
        ``"motion"``: leave one motion type out, one fold per :func:`motion_type` present (BROAD's own grouping:
        rotation, translation, combined movements; tapping, vibration, stationary magnet, attached magnet,
        office, mixed disturbances). ``"trial"``: leave one trial out. An int ``k``: ``k`` folds by trial number,
        the ``i``-th trial (in number order) in fold ``i mod k`` (so each fold mixes the groups). A mapping: fold
        name -> trial names or numbers, used as given (it must cover every trial exactly once).
    """
    names = [t.name for t in trials]
    if isinstance(folds, str) and folds == "trial":
        return {name: [name] for name in names}
    if isinstance(folds, str):
        if folds != "motion":
            raise ValueError(f"folds must be 'motion', 'trial', a number of folds or a mapping, got {folds!r}")
        out: dict[str, list[str]] = {}
        for kind in MOTION_TYPES:
            members = [t.name for t in trials if motion_type(t) == kind]
            if members:
                out[kind] = members
        return out
    if isinstance(folds, (int, np.integer)):
        k = int(folds)
        if not 2 <= k <= len(trials):
            raise ValueError(f"{k} folds need 2 <= k <= {len(trials)} (the number of trials)")
        ordered = sorted(trials, key=lambda t: t.number)
        out = {f"fold{i + 1}": [] for i in range(k)}
        for i, trial in enumerate(ordered):
            out[f"fold{i % k + 1}"].append(trial.name)
        return {fold: [n for n in names if n in members] for fold, members in out.items()}
    by_number = {t.number: t.name for t in trials}
    out = {
        str(fold): [by_number.get(m, m) if isinstance(m, (int, np.integer)) else m for m in members]
        for fold, members in dict(folds).items()
    }
    listed = [n for members in out.values() for n in members]
    if sorted(listed) != sorted(names):
        missing, extra = set(names) - set(listed), set(listed) - set(names)
        raise ValueError(
            f"the folds must cover every trial once (missing: {sorted(missing)}, unknown: "
            f"{sorted(extra)}, repeated: {sorted({n for n in listed if listed.count(n) > 1})})"
        )
    return out


def select_point(errors: np.ndarray, fold_of_trial: Sequence[str], rule: str = "mean") -> int:
    """The flat grid index chosen from ``errors`` ``(n_trials, n_points, 3)`` of some trials.

    ``rule``:

    * ``"mean"``: least mean total RMSE over the trials (the benchmark's TAGP);
    * ``"fold_mean"``: least mean over the folds (``fold_of_trial``) of each fold's mean total RMSE: every kind of
      trial weighs the same, however many trials it has;
    * ``"worst_fold"``: least total RMSE of the worst fold: the point that is good on every kind of trial rather
      than on the most frequent one.

    Ties go to the first point in grid order.
    """
    total = np.asarray(errors, dtype=float)[..., 0]
    if rule == "mean":
        return int(np.argmin(total.mean(axis=0)))
    if rule in ("fold_mean", "worst_fold"):
        labels = np.asarray(fold_of_trial)
        fold_means = np.stack([total[labels == fold].mean(axis=0) for fold in dict.fromkeys(labels)])
        return int(np.argmin(fold_means.mean(axis=0) if rule == "fold_mean" else fold_means.max(axis=0)))
    raise ValueError(f"unknown selection rule {rule!r}; known: {', '.join(SELECTION_RULES)}")


@dataclass
class CrossValidation:
    """Out-of-fold and in-sample errors of one estimator tuned on a grid (:func:`cross_validate`).

    Attributes
    ----------
    grid : GridResult
        Every trial's errors at every grid point (the one grid search behind everything here).
    folds : dict
        Fold name -> trial names.
    rule : str
        The selection rule (:func:`select_point`) applied to the training trials of each fold, and to all trials
        for the in-sample choice.
    fold_index : dict
        Fold name -> flat grid index chosen without that fold's trials.
    in_sample_index : int
        Flat grid index chosen on all trials (what the estimator's defaults would be).
    """

    grid: GridResult
    folds: dict
    rule: str
    fold_index: dict
    in_sample_index: int

    @property
    def trials(self) -> list[str]:
        """The trial names, in the order of the grid's errors."""
        return list(self.grid.trials)

    @property
    def fold_of_trial(self) -> list[str]:
        """The fold of each trial, in trial order."""
        owner = {name: fold for fold, members in self.folds.items() for name in members}
        return [owner[name] for name in self.grid.trials]

    @property
    def out_of_fold(self) -> np.ndarray:
        """``(n_trials, 3)``: each trial's errors at the point chosen without its fold."""
        return np.stack([self.grid.errors[i, self.fold_index[fold]] for i, fold in enumerate(self.fold_of_trial)])

    @property
    def in_sample(self) -> np.ndarray:
        """``(n_trials, 3)``: each trial's errors at the point chosen on all trials (itself included)."""
        return self.grid.errors[:, self.in_sample_index]

    @property
    def fold_params(self) -> dict:
        """Fold -> the parameters chosen without that fold's trials."""
        return {fold: self.grid.point(index) for fold, index in self.fold_index.items()}

    @property
    def in_sample_params(self) -> dict:
        """The parameters chosen on all trials."""
        return self.grid.point(self.in_sample_index)

    def table(self, kind: str = "out_of_fold"):
        """Per-trial errors (``"out_of_fold"`` or ``"in_sample"``) as :func:`evaluate` returns them, plus ``fold``."""
        values = self.out_of_fold if kind == "out_of_fold" else self.in_sample if kind == "in_sample" else None
        if values is None:
            raise ValueError(f"kind must be 'out_of_fold' or 'in_sample', got {kind!r}")
        rows = [
            (t, int(t.split("_", 1)[0]), g, f, *values[i])
            for i, (t, g, f) in enumerate(zip(self.grid.trials, self.grid.groups, self.fold_of_trial, strict=True))
        ]
        return pd.DataFrame(rows, columns=["trial", "number", "group", "fold", *METRICS])

    def fold_means(self, kind: str = "out_of_fold") -> dict:
        """``{fold: {metric: deg}}``: mean over each fold's trials."""
        table = self.table(kind)
        return {fold: {m: float(part[m].mean()) for m in METRICS} for fold, part in table.groupby("fold", sort=False)}

    def agreement(self) -> dict:
        """``{parameter: [[value, number of folds whose training chose it], ...]}``, most chosen first."""
        out = {}
        for name in self.grid.names:
            counts: dict = {}
            for params in self.fold_params.values():
                counts[params[name]] = counts.get(params[name], 0) + 1
            out[name] = sorted(([value, n] for value, n in counts.items()), key=lambda pair: -pair[1])
        return out

    def to_dict(self) -> dict:
        """The stored form (without the grid's errors, which :meth:`GridResult.to_dict` stores)."""
        return {
            "estimator": self.grid.estimator,
            "use_mag": self.grid.use_mag,
            "rule": self.rule,
            "folds": {fold: list(members) for fold, members in self.folds.items()},
            "fold_params": self.fold_params,
            "in_sample_params": self.in_sample_params,
            "fold_on_grid_edge": {fold: _edge(self.grid, index) for fold, index in self.fold_index.items()},
            "out_of_fold": {
                "per_trial": table_records(self.table("out_of_fold")),
                "means": group_means(self.table("out_of_fold")),
                "fold_means": self.fold_means("out_of_fold"),
            },
            "in_sample": {
                "per_trial": table_records(self.table("in_sample")),
                "means": group_means(self.table("in_sample")),
                "fold_means": self.fold_means("in_sample"),
            },
        }


def _edge(grid: GridResult, index: int) -> list[str]:
    multi = np.unravel_index(index, grid.shape)
    return [n for n, v, i in zip(grid.names, grid.values, multi, strict=True) if len(v) > 2 and i in (0, len(v) - 1)]


def cross_validate(
    estimator,
    trials: Sequence[BroadTrial],
    grid: Mapping[str, Sequence] | None = None,
    *,
    folds="motion",
    rule: str = "mean",
    use_mag: bool = True,
    fixed: Mapping | None = None,
    result: GridResult | None = None,
    progress: bool = False,
) -> CrossValidation:
    """Tune on the training folds, score on the held-out fold, for every fold; and tune on all trials.

    The grid is searched once (:func:`grid_search`, or ``result`` when it is given: a search already run on the
    same ``trials``); then, for each fold, the point chosen by ``rule`` (:func:`select_point`) on the trials of the
    other folds gives the held-out trials their *out-of-fold* errors, and the point chosen on all trials their
    *in-sample* errors (the benchmark's TAGP when ``rule="mean"``, which scores the parameters on the trials they
    were tuned on). With ``rule="worst_fold"`` the training trials' own folds are what "every fold" means.

    Parameters
    ----------
    estimator : str or callable
        As for :func:`grid_search` (ignored when ``result`` is given).
    trials : sequence of BroadTrial
    grid : mapping, optional
        Parameter name -> values (not needed with ``result``).
    folds : ``"motion"``, int or mapping
        :func:`trial_folds`; default: leave one motion type out.
    rule : str
        :data:`SELECTION_RULES`.
    use_mag, fixed, progress
        As for :func:`grid_search`.

    Returns
    -------
    CrossValidation
    """
    names = [t.name for t in trials]
    if result is None:
        if grid is None:
            raise ValueError("cross_validate needs a grid or a GridResult")
        result = grid_search(estimator, trials, grid, use_mag=use_mag, fixed=fixed, progress=progress)
    elif list(result.trials) != names:
        raise ValueError("the GridResult was computed on other trials than those given")
    partition = trial_folds(trials, folds)
    if len(partition) < 2:
        raise ValueError(f"cross-validation needs at least two folds, got {list(partition)}")
    owner = {name: fold for fold, members in partition.items() for name in members}
    labels = np.array([owner[name] for name in names])
    fold_index = {}
    for fold in partition:
        train = labels != fold
        fold_index[fold] = select_point(result.errors[train], labels[train], rule)
    return CrossValidation(
        grid=result,
        folds=partition,
        rule=rule,
        fold_index=fold_index,
        in_sample_index=select_point(result.errors, labels, rule),
    )


DEFAULTS_FOLD_DEFINITIONS = ("motion", 5, "trial")
"""The fold definitions under which :func:`defaults_check` compares the values of a parameter."""

DEFAULTS_MARGIN_DEG = 0.1
"""How much lower (deg, mean total RMSE out of fold) another value must be, under every fold definition, to replace
a default. The out-of-fold error of one search differs by about 0.2 deg from one fold definition to another on the
20 shared trials, so smaller differences are not told apart."""


def defaults_check(
    result: GridResult,
    trials: Sequence[BroadTrial],
    registered: Mapping,
    *,
    fold_definitions: Sequence = DEFAULTS_FOLD_DEFINITIONS,
    rule: str = "mean",
    margin_deg: float = DEFAULTS_MARGIN_DEG,
) -> dict:
    """Should a registered default change? For each parameter of the grid whose registered value is on it.

    A fixed parameter set scored on the trials it was tuned on says nothing about other trials, so values are
    compared through the search they would leave: for each value ``v`` of parameter ``p``, the grid with ``p``
    held at ``v`` (:meth:`GridResult.subset`) is cross-validated (the other parameters tuned within the folds) under
    each of ``fold_definitions``. Another value is *better* when its mean out-of-fold total RMSE is lower than the
    registered value's by more than ``margin_deg`` under every fold definition; the best of those (least under the
    first definition) is the ``suggested`` value, else the registered one stays.

    Returns
    -------
    dict
        ``{parameter: {"registered": value, "out_of_fold": [[value, {definition: deg}], ...],
        "in_sample": [[value, deg], ...], "better": [values], "suggested": value}}``.
    """
    out = {}
    labels = [str(f) for f in fold_definitions]
    for name, values in zip(result.names, result.values, strict=True):
        if name not in registered or len(values) < 2:
            continue
        current = float(registered[name])
        if not np.isclose(np.asarray(values, dtype=float), current, rtol=1e-12, atol=0.0).any():
            continue
        table = []
        for value in values:
            part = result.subset({name: value})
            scores = {}
            for label, folds in zip(labels, fold_definitions, strict=True):
                cv = cross_validate(None, trials, folds=folds, rule=rule, result=part)
                scores[label] = float(cv.out_of_fold[:, 0].mean())
            table.append((json_scalar(value), scores, float(part.best_mean[0])))
        reference = next(scores for value, scores, _ in table if math.isclose(float(value), current, rel_tol=1e-12))
        better = [
            value
            for value, scores, _ in table
            if not math.isclose(float(value), current, rel_tol=1e-12)
            and all(scores[label] < reference[label] - margin_deg for label in labels)
        ]
        suggested = (
            min(better, key=lambda v: next(s[labels[0]] for x, s, _ in table if x == v))
            if better
            else json_scalar(registered[name])
        )
        out[name] = {
            "registered": json_scalar(registered[name]),
            "out_of_fold": [[v, s] for v, s, _ in table],
            "in_sample": [[v, i] for v, _, i in table],
            "better": better,
            "suggested": suggested,
        }
    return out
