"""The BROAD evaluation harness: errors as the benchmark defines them, trial-agnostic parameter search, results.

BROAD (Laidig, Caruso, Cereatti, Seel, "BROAD - A Benchmark for Robust Inertial Orientation Estimation", Data
6(7):72, 2021; CC BY 4.0) scores an orientation filter per trial by the error quaternion ``q_est * conj(q_opt)``
in the earth frame, with no further alignment, split into total, heading and inclination angles
(:func:`limbkit.analysis.orientation_error`), and their RMSE over the samples flagged ``movement``, NaN ignored,
in degrees. A filter is ranked by **one** parameter set for all trials, the one minimising the mean total RMSE
over the trials used (the benchmark's "trial-agnostic" choice, TAGP); its mean over the trials is its score.
Frames: the loader (:func:`limbkit.datasets.load_broad_trial`) converts BROAD's ENU reference to NWU once; the
error angles do not depend on which of the two the pair shares.

* :func:`load_broad` reads the trials into :class:`BroadTrial` arrays; :func:`trial_errors` scores one
  estimate (or a batch); :func:`evaluate` runs one estimator with one parameter set over trials.
* :func:`grid_search` evaluates a parameter grid over trials, using the estimator's batch axis when it has one
  (the compiled kernels of :mod:`limbkit.orientation`: a whole chunk of the grid per call), with a progress
  bar; :class:`GridResult` holds every trial's errors at every grid point and the TAGP.
* :func:`cross_validate` turns one grid search into out-of-fold errors: for each fold of trials (by default
  leave one BROAD motion type out, :func:`trial_folds`), the parameters chosen on the other folds
  (:func:`select_point`) score the held-out trials; the TAGP on all trials gives the in-sample errors, which
  flatter a filter tuned on the very trials it is scored on. :func:`defaults_check` asks, through the same
  errors, whether another value of a parameter would do better out of fold than its registered default.
* :data:`PUBLISHED` holds the benchmark's own per-trial results for Madgwick (beta 0.12) and Mahony (Kp 0.74,
  Ki 0.0012) at their TAGP on all 39 trials (upstream ``example_code/out/results_*_average_rmse.json``), for the
  harness check :func:`published_comparison`.
* :func:`run_broad_benchmark` does the full study (harness check, tuned and cross-validated paper filters, peers,
  limbkit's filters and the check of their defaults, ablation) and writes ``reports/results/broad_*.json``;
  :func:`load_stored` reads them back. It takes about 20 minutes on one core, so the notebook loads the stored
  results unless asked to recompute
  (``python -m limbkit.benchmark --broad``; the ``ahrs`` runs of the harness check, slower still, with
  ``--ahrs madgwick`` and ``--ahrs mahony`` in parallel processes; ``--tyrex`` for the smartphone study).
  That command publishes the stored results; called from anywhere else (a notebook, a test), the functions
  write into the scratch folder instead of the repository's ``reports/`` (:func:`limbkit.results.output_path`).
* :func:`tyrex_alignment` and :func:`run_tyrex_benchmark` do the same for the smartphone recordings.

Modules, bottom up: :mod:`.trials` (trials, errors, one estimator over trials), :mod:`.published` (the benchmark's
own results, the harness check), :mod:`.grid` (grid search), :mod:`.crossval` (cross-validation, the defaults
check), :mod:`.stored` (the stored results files), :mod:`.broad_study` (the full BROAD study), :mod:`.tyrex` (the
smartphone study), :mod:`.command` (``python -m limbkit.benchmark``). Every name is importable from here.
"""

from limbkit.benchmark.broad_study import (
    CV_CHECK_FOLDS,
    CV_FOLDS,
    CV_RULE,
    DEFAULTS_CHECKED,
    FOLD_DEFINITION,
    MAGNETIC_PARAMETERS,
    run_ahrs_check,
    run_broad_benchmark,
)
from limbkit.benchmark.command import main
from limbkit.benchmark.crossval import (
    DEFAULTS_FOLD_DEFINITIONS,
    DEFAULTS_MARGIN_DEG,
    MOTION_TYPES,
    SELECTION_RULES,
    CrossValidation,
    cross_validate,
    defaults_check,
    motion_type,
    select_point,
    trial_folds,
)
from limbkit.benchmark.grid import GridResult, grid_search
from limbkit.benchmark.published import (
    BROAD_CITATION,
    PUBLISHED,
    PUBLISHED_MEAN_TOTAL_DEG,
    PUBLISHED_PARAMETERS,
    published_comparison,
    published_subset_mean,
)
from limbkit.benchmark.stored import RESULT_FILES, TYREX_RESULT_FILES, load_stored, runs_table, write_json
from limbkit.benchmark.trials import (
    GROUPS,
    METRICS,
    BroadTrial,
    evaluate,
    group_means,
    json_scalar,
    load_broad,
    quiet_input_warnings,
    resolve_estimator,
    table_records,
    trial_errors,
)
from limbkit.benchmark.tyrex import (
    TYREX_ESTIMATORS,
    TYREX_OWN_FUSION,
    TyrexAlignment,
    phone_arrays,
    qualisys_on,
    run_tyrex_benchmark,
    tyrex_alignment,
    tyrex_errors,
)

__all__ = [
    "BROAD_CITATION",
    "CV_CHECK_FOLDS",
    "CV_FOLDS",
    "CV_RULE",
    "DEFAULTS_CHECKED",
    "DEFAULTS_FOLD_DEFINITIONS",
    "DEFAULTS_MARGIN_DEG",
    "FOLD_DEFINITION",
    "GROUPS",
    "MAGNETIC_PARAMETERS",
    "METRICS",
    "MOTION_TYPES",
    "PUBLISHED",
    "PUBLISHED_MEAN_TOTAL_DEG",
    "PUBLISHED_PARAMETERS",
    "RESULT_FILES",
    "SELECTION_RULES",
    "TYREX_ESTIMATORS",
    "TYREX_OWN_FUSION",
    "TYREX_RESULT_FILES",
    "BroadTrial",
    "CrossValidation",
    "GridResult",
    "TyrexAlignment",
    "cross_validate",
    "defaults_check",
    "evaluate",
    "grid_search",
    "group_means",
    "json_scalar",
    "load_broad",
    "load_stored",
    "main",
    "motion_type",
    "phone_arrays",
    "published_comparison",
    "published_subset_mean",
    "qualisys_on",
    "quiet_input_warnings",
    "resolve_estimator",
    "run_ahrs_check",
    "run_broad_benchmark",
    "run_tyrex_benchmark",
    "runs_table",
    "select_point",
    "table_records",
    "trial_errors",
    "trial_folds",
    "tyrex_alignment",
    "tyrex_errors",
    "write_json",
]
