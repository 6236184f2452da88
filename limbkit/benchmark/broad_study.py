"""The full BROAD study: harness check, tuned and cross-validated filters, peers, defaults check, ablation.

:func:`run_broad_benchmark` runs it on every trial found and writes ``reports/results/broad_*.json``
(:mod:`limbkit.benchmark.stored`); about 20 minutes on one core. :func:`run_ahrs_check` runs the slow ``ahrs``
adapters of the harness check, each in its own process.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from limbkit.benchmark.crossval import (
    DEFAULTS_FOLD_DEFINITIONS,
    DEFAULTS_MARGIN_DEG,
    SELECTION_RULES,
    CrossValidation,
    cross_validate,
    defaults_check,
    motion_type,
    trial_folds,
)
from limbkit.benchmark.grid import GridResult, grid_search
from limbkit.benchmark.published import BROAD_CITATION, PUBLISHED_PARAMETERS
from limbkit.benchmark.stored import RESULT_FILES, write_json
from limbkit.benchmark.trials import METRICS, evaluate, group_means, json_scalar, load_broad, table_records
from limbkit.orientation import limbkit_filter
from limbkit.results import output_path, reports_folder


def _grids() -> dict:
    """The parameter grids of the trial-agnostic searches: estimator -> (grid, fixed).

    limbkit's filters are searched over every parameter that decides their heading with a magnetic disturbance
    and their inclination (about 9, 5 and 6 minutes on one core for the 729, 324 and 216 points of ``limbkit``,
    ``complementary_bias`` and ``kalman_bias``); the rest detector is held at its defaults (one-at-a-time sweeps
    moved the mean by less than 0.1 deg, mostly on the one tapping trial). 6D searches leave out the magnetic
    parameters (:func:`_grid_for`).
    """
    deg = np.deg2rad
    taus = np.array([0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0])
    fs = 285.714285714
    return {
        "madgwick_fast": ({"gain": np.round(np.arange(0.01, 0.300001, 0.01), 8)}, {}),
        "mahony_fast": (
            {
                "k_p": np.round(np.array([0.1, 0.2, 0.35, 0.5, 0.74, 1.0, 1.4, 2.0]), 8),
                "k_i": np.round(np.array([0.0, 0.0006, 0.0012, 0.0024, 0.005, 0.02]), 8),
            },
            {},
        ),
        "complementary": ({"alpha": 1.0 / (1.0 + taus * fs)}, {}),
        "complementary_quaternion": ({"alpha": 1.0 / (1.0 + taus * fs)}, {}),
        "kalman": (
            {
                "gyr_noise_rps": [0.001, 0.003, 0.01, 0.03],
                "acc_noise_mps2": [0.1, 0.3, 1.0, 3.0],
                "mag_noise": [0.01, 0.03, 0.1, 0.3],
            },
            {},
        ),
        "complementary_bias": (
            {
                "tau_acc_s": [2.0, 4.0, 8.0],
                "tau_mag_s": [10.0, 20.0, 40.0, 80.0],
                "acc_gate_mps2": [0.25, 0.5, 1.0],
                "bias_tau_s": [0.0, 300.0, 1000.0],
                "mag_norm_tol": [0.03, 0.05, 0.08],
            },
            {},
        ),
        "kalman_bias": (
            {
                "tau_acc_s": [0.5, 1.0, 2.0],
                "acc_noise_mps2": [0.3, 1.0, 3.0],
                "mag_noise": [0.03, 0.1, 0.3],
                "mag_dip_tol_rad": deg([3.0, 10.0]),
                "mag_reject_timeout_s": [5.0, 600.0],
                "mag_ref_tau_s": [10.0, 30.0],
            },
            {},
        ),
        "limbkit": (
            {
                "tau_acc_s": [1.5, 2.0, 3.0],
                "tau_mag_s": [5.0, 10.0, 20.0],
                "mag_norm_tol": [0.03, 0.05, 0.08],
                "mag_dip_tol_rad": deg([2.0, 3.0, 6.0]),
                "mag_reject_timeout_s": [5.0, 20.0, 60.0],
                "mag_ref_tau_s": [3.0, 10.0, 30.0],
            },
            {},
        ),
    }


MAGNETIC_PARAMETERS = frozenset(
    {"mag_noise", "tau_mag_s", "mag_norm_tol", "mag_dip_tol_rad", "mag_reject_timeout_s", "mag_ref_tau_s"}
)
"""Parameters that act only through the magnetometer (no effect in 6D)."""


def _grid_for(grid: Mapping, use_mag: bool) -> dict:
    """``grid`` without the :data:`MAGNETIC_PARAMETERS` for a 6D search (they change nothing there), unless that
    would leave it empty.
    """
    if use_mag:
        return dict(grid)
    kept = {name: values for name, values in grid.items() if name not in MAGNETIC_PARAMETERS}
    return kept or dict(grid)


CV_FOLDS = "motion"
"""The folds of the stored cross-validation (:func:`trial_folds`): leave one BROAD motion type out."""

CV_CHECK_FOLDS = 5
"""A second fold definition stored beside it as a check: 5 folds by trial number."""

CV_RULE = "mean"
"""The selection rule of the stored tuning (the benchmark's TAGP); the others of :data:`SELECTION_RULES` are
cross-validated beside it."""

DEFAULTS_CHECKED = {
    "limbkit": "LIMBKIT_DEFAULTS",
    "complementary_bias": "COMPLEMENTARY_BIAS_DEFAULTS",
    "kalman_bias": "KALMAN_BIAS_DEFAULTS",
}
"""limbkit's tuned estimators -> the name of their registered defaults in :mod:`limbkit.orientation.limbkit_filter`,
whose values :func:`defaults_check` tests."""

FOLD_DEFINITION = (
    "Leave one motion type out: one fold per BROAD motion type among the trials (BROAD's own second-level groups "
    "in trials.json: rotation, translation, combined movements for the undisturbed trials; tapping, vibration, "
    "stationary magnet, attached magnet, office, mixed for the disturbed ones). For each fold the parameters are "
    "tuned (least mean total RMSE, the TAGP) on the trials of the other folds and scored on the held-out fold's "
    "trials; every trial is held out once. In-sample: tuned on all trials, scored on the same trials."
)


def _ablation(defaults: dict) -> list[tuple[str, dict]]:
    """Limbkit's filter with one addition taken away at a time (the tuned defaults otherwise)."""
    return [
        ("limbkit (tuned defaults)", {}),
        ("without the inertial-frame low-pass (paper blend)", {"inertial_lowpass": False}),
        ("without rest detection (no bias at rest)", {"rest_time_s": 0.0}),
        ("without magnetic gating", {"mag_norm_tol": 0.0}),
        ("heading time constant = inclination time constant", {"tau_mag_s": defaults["tau_acc_s"]}),
        ("with bias feedback during motion (bias_tau_s = 300 s)", {"bias_tau_s": 300.0}),
        ("with accelerometer gating (2 m/s^2)", {"acc_gate_mps2": 2.0}),
    ]


def run_ahrs_check(
    filter_name: str,
    root: Path | str | None = None,
    out_dir: Path | str | None = None,
    *,
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> dict:
    """The ``ahrs`` adapter of ``madgwick`` or ``mahony`` at the published TAGP and at its defaults, 9D, every
    trial; written to ``broad_ahrs_<filter>.json``. Slow (a few thousand samples per second, pure Python): about
    4 (Madgwick) and 8 (Mahony) minutes per run on the 20 trials.
    """
    out_dir = Path(out_dir) if out_dir is not None else reports_folder() / "results"
    trials = load_broad(root)
    document = {"filter": filter_name, "runs": {}}
    for label, params in (("published", PUBLISHED_PARAMETERS[filter_name]), ("default", {})):
        t0 = time.perf_counter()
        table = evaluate(filter_name, trials, use_mag=True, progress=progress, **params)
        document["runs"][f"{filter_name}_ahrs_{label}"] = {
            "estimator": filter_name,
            "use_mag": True,
            "params": params,
            "note": f"ahrs adapter, {label} parameters",
            "per_trial": table_records(table),
            "means": group_means(table),
            "seconds": round(time.perf_counter() - t0, 1),
        }
        log(f"  {filter_name} ahrs {label}: mean total {table['total_rmse_deg'].mean():.3f} deg")
    write_json(out_dir / f"broad_ahrs_{filter_name}.json", document)
    return document


def run_broad_benchmark(
    root: Path | str | None = None,
    out_dir: Path | str | None = None,
    *,
    progress: bool = True,
    log: Callable[[str], None] = print,
) -> dict:
    """Run the whole BROAD study and write ``broad_benchmark.json``, ``broad_grids.json``,
    ``broad_tuned_parameters.json`` and ``broad_cross_validation.json`` into ``out_dir`` (default
    ``<repository>/reports/results``).

    What it runs, on every trial found:

    1. the harness check with the compiled twins of the ``ahrs`` Madgwick and Mahony adapters at the published
       parameters and at their defaults, and Madgwick as the benchmark's C code computes it (the ``ahrs`` runs
       themselves, slow, are :func:`run_ahrs_check`);
    2. trial-agnostic grid searches (9D and 6D) of Madgwick and Mahony (twins), the paper's ``complementary``
       (Euler), ``complementary_quaternion``, ``kalman``, and limbkit's ``complementary_bias``, ``kalman_bias``,
       ``limbkit``, each cross-validated (:func:`cross_validate`, folds :data:`CV_FOLDS`, and
       :data:`CV_CHECK_FOLDS` as a check): every tuned run stores its in-sample errors (``means``, ``per_trial``:
       tuned and scored on the same trials) and its out-of-fold ones (``out_of_fold``);
    3. the defaults check of limbkit's tuned filters (:data:`DEFAULTS_CHECKED`, :func:`defaults_check`): a value
       of the grid that would do better out of fold than the registered default is logged (the default should
       then change);
    4. the peers at their defaults: VQF 6D and 9D, imufusion (9D and 6D), and every limbkit filter at its
       registered defaults (9D and 6D);
    5. the ablation of the limbkit filter.

    About 20 minutes on one core (the three searches of limbkit's filters most of it).

    Returns
    -------
    dict
        The ``broad_benchmark.json`` document.
    """
    out_dir = Path(out_dir) if out_dir is not None else reports_folder() / "results"
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    trials = load_broad(root)
    log(f"{len(trials)} BROAD trials loaded")
    folds = trial_folds(trials, CV_FOLDS)
    check_folds = trial_folds(trials, CV_CHECK_FOLDS)
    document: dict = {
        "source": BROAD_CITATION,
        "trials": [
            {
                "trial": t.name,
                "number": t.number,
                "group": t.group,
                "motion_type": motion_type(t),
                "description": t.description,
                "n_samples": t.n_samples,
                "movement_samples": int(t.movement.sum()),
                "duration_s": t.duration_s,
            }
            for t in trials
        ],
        "metrics": list(METRICS),
        "cross_validation": {
            "definition": FOLD_DEFINITION,
            "folds": folds,
            "rule": CV_RULE,
            "check_folds": check_folds,
            "check_definition": f"{CV_CHECK_FOLDS} folds by trial number (the i-th trial in "
            f"number order in fold i mod {CV_CHECK_FOLDS})",
        },
        "runs": {},
    }
    cv_document: dict = {
        "definition": FOLD_DEFINITION,
        "folds": folds,
        "rule": CV_RULE,
        "rules": list(SELECTION_RULES),
        "check_folds": check_folds,
        "estimators": {},
        "defaults_check": {},
    }

    def store(
        key: str,
        estimator: str,
        use_mag: bool,
        params: dict,
        table,
        note: str = "",
        seconds=None,
        cv: CrossValidation | None = None,
        check: CrossValidation | None = None,
    ):
        run = document["runs"][key] = {
            "estimator": estimator,
            "use_mag": use_mag,
            "params": {k: json_scalar(v) for k, v in params.items()},
            "note": note,
            "per_trial": table_records(table),
            "means": group_means(table),
            "seconds": None if seconds is None else round(seconds, 1),
        }
        line = f"  {key:44s} mean total {table['total_rmse_deg'].mean():7.3f} deg"
        if cv is not None:
            out_of_fold = cv.table("out_of_fold")
            run["out_of_fold"] = {
                "folds": CV_FOLDS,
                "rule": cv.rule,
                "means": group_means(out_of_fold),
                "per_trial": table_records(out_of_fold),
                f"check_{CV_CHECK_FOLDS}_folds_means": group_means(check.table("out_of_fold")),
            }
            line += f" in-sample, {out_of_fold['total_rmse_deg'].mean():7.3f} out-of-fold"
        log(line)

    def run(key, estimator, use_mag, params, note=""):
        t0 = time.perf_counter()
        table = evaluate(estimator, trials, use_mag=use_mag, progress=progress, **params)
        store(key, estimator, use_mag, params, table, note, time.perf_counter() - t0)
        return table

    # 1. harness check (the slow ahrs runs themselves: run_ahrs_check, in its own process)
    for name, fast_name in (("madgwick", "madgwick_fast"), ("mahony", "mahony_fast")):
        published = PUBLISHED_PARAMETERS[name]
        run(f"{name}_fast_published", fast_name, True, published, "compiled twin of the ahrs adapter, published TAGP")
        run(f"{name}_fast_default", fast_name, True, {}, "compiled twin of the ahrs adapter, ahrs defaults")
    run(
        "madgwick_c_published",
        "madgwick_fast",
        True,
        {**PUBLISHED_PARAMETERS["madgwick"], "field_reference_scale": 0.5},
        "Madgwick as the benchmark ran it (original C code: half field reference), published TAGP",
    )

    # 2. grid searches (each kept in a checkpoint file as it finishes, so an interrupted run resumes), each
    #    cross-validated from the same errors
    checkpoint = output_path(out_dir / ".broad_grids_partial.json")
    done = json.loads(checkpoint.read_text(encoding="utf-8")) if checkpoint.is_file() else {}
    grids_document = {}
    tuned = {}
    validations = {}
    for estimator, (grid, fixed) in _grids().items():
        for use_mag in (True, False):
            t0 = time.perf_counter()
            grid_used = _grid_for(grid, use_mag)
            dims = "9d" if use_mag else "6d"
            key = f"{estimator.removesuffix('_fast')}_tuned_{dims}"
            previous = done.get(key)
            same_grid = (
                previous is not None
                and previous["names"] == list(grid_used)
                and previous["values"]
                == [[json_scalar(v) for v in np.atleast_1d(np.asarray(grid_used[n]))] for n in grid_used]
                and previous["trials"] == [t.name for t in trials]
            )
            if same_grid:
                result = GridResult.from_dict(previous)
            else:
                result = grid_search(estimator, trials, grid_used, use_mag=use_mag, fixed=fixed, progress=progress)
                done[key] = result.to_dict()
                write_json(checkpoint, done)
            cv = cross_validate(estimator, trials, folds=CV_FOLDS, rule=CV_RULE, result=result)
            check = cross_validate(estimator, trials, folds=CV_CHECK_FOLDS, rule=CV_RULE, result=result)
            validations[key] = cv
            rules = {}
            for rule in SELECTION_RULES:
                other = (
                    cv
                    if rule == CV_RULE
                    else cross_validate(estimator, trials, folds=CV_FOLDS, rule=rule, result=result)
                )
                rules[rule] = {
                    "in_sample": group_means(other.table("in_sample"))["all"],
                    "out_of_fold": group_means(other.table("out_of_fold"))["all"],
                    "in_sample_params": other.in_sample_params,
                }
            cv_document["estimators"][key] = {
                **cv.to_dict(),
                "agreement": cv.agreement(),
                "rules": rules,
                f"check_{CV_CHECK_FOLDS}_folds": {
                    "fold_params": check.fold_params,
                    "means": group_means(check.table("out_of_fold")),
                },
            }
            grids_document[key] = result.to_dict()
            tuned[key] = {
                "estimator": estimator,
                "use_mag": use_mag,
                "params": result.best_params,
                "mean_deg": dict(zip(METRICS, map(float, result.best_mean), strict=True)),
                "out_of_fold_mean_deg": dict(zip(METRICS, map(float, cv.out_of_fold.mean(axis=0)), strict=True)),
                "on_grid_edge": result.on_edge,
            }
            store(
                key,
                estimator,
                use_mag,
                result.best_params,
                result.table(),
                "trial-agnostic grid search",
                time.perf_counter() - t0,
                cv=cv,
                check=check,
            )

    # 3. the registered defaults of limbkit's filters: would another value of the grid do better out of fold?
    for estimator, name in DEFAULTS_CHECKED.items():
        cv = validations[f"{estimator}_tuned_9d"]
        registered = getattr(limbkit_filter, name)
        check = defaults_check(cv.grid, trials, registered)
        change = {
            p: {"registered": entry["registered"], "suggested": entry["suggested"]}
            for p, entry in check.items()
            if entry["better"]
        }
        cv_document["defaults_check"][estimator] = {
            "defaults": f"limbkit.orientation.limbkit_filter.{name}",
            "fold_definitions": [str(f) for f in DEFAULTS_FOLD_DEFINITIONS],
            "margin_deg": DEFAULTS_MARGIN_DEG,
            "parameters": check,
            "change": change,
        }
        log(f"  defaults check: {name} " + (f"should change: {change}" if change else "stays"))

    # 4. defaults (VQF and Fusion were not tuned here: their scores are out-of-sample by nature)
    for estimator in ("vqf_9d", "vqf_6d", "imufusion", "complementary_bias", "kalman_bias", "limbkit"):
        for use_mag in (True, False):
            if estimator == "vqf_9d" and not use_mag:
                continue
            if estimator == "vqf_6d" and use_mag:
                continue
            key = f"{estimator}_default_{'9d' if use_mag else '6d'}"
            run(key, estimator, use_mag, {}, "registered defaults")
            if estimator in DEFAULTS_CHECKED:
                # the defaults are chosen on these trials: their out-of-sample estimate is their search's
                document["runs"][key]["out_of_fold_of"] = f"{estimator}_tuned_{'9d' if use_mag else '6d'}"

    # 5. ablation
    defaults = limbkit_filter.LIMBKIT_DEFAULTS
    document["ablation"] = []
    for label, change in _ablation(defaults):
        table = evaluate("limbkit", trials, use_mag=True, progress=progress, **change)
        means = group_means(table)
        document["ablation"].append(
            {
                "variant": label,
                "change": {k: json_scalar(v) for k, v in change.items()},
                "means": means,
                "per_trial_total": [float(x) for x in table[METRICS[0]]],
            }
        )
        log(f"  ablation: {label:55s} {means['all'][METRICS[0]]:7.3f} deg")

    document["seconds"] = round(time.perf_counter() - start, 1)
    write_json(out_dir / RESULT_FILES["benchmark"], document)
    write_json(out_dir / RESULT_FILES["grids"], grids_document)
    write_json(out_dir / RESULT_FILES["tuned"], tuned)
    write_json(out_dir / RESULT_FILES["cross_validation"], cv_document)
    checkpoint.unlink(missing_ok=True)
    log(f"written to {output_path(out_dir)} in {document['seconds']:.0f} s")
    return document
