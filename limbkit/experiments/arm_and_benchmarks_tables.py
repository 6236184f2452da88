"""Tables of the arm-task and benchmark notebooks (06 nine-hole peg, 07 bean bag, 08 test-retest, 09 BROAD,
10 smartphone), built from stored or computed results and returned as DataFrames.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np
import pandas as pd

from limbkit import frames, tasks
from limbkit.experiments import broad_benchmark

# ---------------------------------------------------------------------------------------------------------------
# 10: a smartphone against optical ground truth (the tyrex benchmark document).
# ---------------------------------------------------------------------------------------------------------------

TYREX_COMPARED = ("own fusion", "vqf_9d", "limbkit")
"""The estimators set beside the paper's E6 claim: each recording's own fusion, VQF 9D and limbkit's filter."""


def tyrex_labels(recordings: Mapping) -> dict[str, str]:
    """Short label of each recording: its disturbance condition (``Dist`` / ``NoDist``), with the device where
    those repeat.
    """
    labels = {name: name.split("_")[2] for name in recordings}
    if len(set(labels.values())) < len(labels):
        labels = {name: "_".join(name.split("_")[1:3]) for name in recordings}
    return labels


def tyrex_own_fusion(recordings: Mapping, fusion_keys: Iterable[str]) -> dict[str, str]:
    """Each recording's own fusion: the first of its result keys among ``fusion_keys`` (the keys of the platforms'
    fusions, Android's rotation vector or iOS Core Motion's attitude).
    """
    own = set(fusion_keys)
    return {name: next(k for k in entry["results"] if k in own) for name, entry in recordings.items()}


def tyrex_error_table(recordings: Mapping, labels: Mapping[str, str]) -> pd.DataFrame:
    """Every error (deg) of every estimator, indexed by (recording label, estimator); columns without the
    ``_rmse_deg`` suffix (``total``, ``heading``, ``inclination``, ``roll``, ``pitch``, ``yaw``).
    """
    rows = [
        {"recording": labels[name], "estimator": estimator, **{k: v for k, v in result.items() if k.endswith("_deg")}}
        for name, entry in recordings.items()
        for estimator, result in entry["results"].items()
    ]
    errors = pd.DataFrame(rows).set_index(["recording", "estimator"])
    errors.columns = [c.removesuffix("_rmse_deg") for c in errors.columns]
    return errors


def tyrex_comparison_rows(recordings: Mapping, own_fusion: Mapping[str, str]) -> list[tuple[str, str, dict]]:
    """``(estimator key, recording, result)`` of the compared estimators (:data:`TYREX_COMPARED`), estimator by
    estimator; ``result`` is the stored dict of RMSEs.
    """
    rows = []
    for estimator in TYREX_COMPARED:
        for name, entry in recordings.items():
            key = own_fusion[name] if estimator == "own fusion" else estimator
            rows.append((key, name, entry["results"][key]))
    return rows


def tyrex_alignment_summary(name: str, entry: Mapping) -> str:
    """Three lines on one recording: its samples, the lab-to-earth rotation and the phone-to-body rotation (deg)."""
    a = entry["alignment"]
    body = np.degrees(frames.quat_to_euler_zyx(np.array(a["q_body_from_phone"])))
    return (
        f"{name}: {entry['n_samples']} phone samples at {entry['fs_hz']:.1f} Hz, {entry['scored_samples']} scored; "
        f"gyroscope missing for {entry['gyro_missing_s']:.1f} s\n"
        f"  lab -> earth: lab z {a['earth_tilt_deg']:.2f} deg from the vertical, lab x at heading "
        f"{a['earth_heading_deg']:.1f} deg ({a['n_field_samples']} field samples)\n"
        f"  phone -> body: yaw {body[0]:.2f}, pitch {body[1]:.2f}, roll {body[2]:.2f} deg; rate residual "
        f"{a['body_from_phone_residual_rps']:.3f} rad/s over {a['n_rate_samples']} samples"
    )


# ---------------------------------------------------------------------------------------------------------------
# 08: test-retest reliability of the WISE elbow trials.
# ---------------------------------------------------------------------------------------------------------------


def wise_retest_summary(retest: pd.DataFrame) -> pd.DataFrame:
    """Medians (and ranges) over the pairs of WISE elbow trials, one row per system (``imu``, ``kinect``).

    Columns: ``r_before_*`` and ``r_after_*`` (``median``, ``min``, ``max``: Pearson r by time and after DTW),
    ``all_p_after_below_1e-10``, ``r_mean_cycle_median``, ``cmc_mean_cycle_median`` (the two trials' mean
    repetitions), ``cmc_between_median`` with ``cmc_between_defined`` / ``cmc_between_undefined`` (pairs where the
    CMC of the two whole trials exists or not) and ``cmc_within_median`` (across a trial's repetitions, both trials).
    """
    rows = {}
    for system in ("imu", "kinect"):
        row = {}
        for when in ("before", "after"):
            r = retest[f"{system}_r_{when}"]
            row.update({f"r_{when}_median": r.median(), f"r_{when}_min": r.min(), f"r_{when}_max": r.max()})
        between = retest[f"{system}_cmc_between"]
        within = pd.concat([retest[f"{system}_cmc_within_1"], retest[f"{system}_cmc_within_2"]])
        rows[system] = {
            **row,
            "all_p_after_below_1e-10": bool((retest[f"{system}_p_after"] < 1e-10).all()),
            "r_mean_cycle_median": retest[f"{system}_r_mean_cycle"].median(),
            "cmc_mean_cycle_median": retest[f"{system}_cmc_mean_cycle"].median(),
            "cmc_between_median": between.median(),
            "cmc_between_defined": int(between.notna().sum()),
            "cmc_between_undefined": int(between.isna().sum()),
            "cmc_within_median": within.median(),
        }
    return pd.DataFrame.from_dict(rows, orient="index")


# ---------------------------------------------------------------------------------------------------------------
# 06 and 07: the transfers of the nine-hole peg and bean bag tests.
# ---------------------------------------------------------------------------------------------------------------

ARM_TASK_SYSTEMS = ("truth", "mtx", "psmove")
"""The systems of the nine-hole peg and bean bag tables, in their column order."""


def bag_transfer_distances(transfers: Mapping, bag_index, transfer_axis) -> pd.DataFrame:
    """Start-to-end distance (cm) of each bag transfer, indexed by bag (1...): ``<system> along`` (along the transfer
    axis) and ``<system> 3D`` per system of :data:`ARM_TASK_SYSTEMS`, and ``MTx - Move along``.

    Parameters
    ----------
    transfers : mapping of str to limbkit.tasks.Transfers
        Each system's transfers between pauses.
    bag_index : array of int
        Which transfers carry a bag.
    transfer_axis : (3,) array_like
        Unit direction the bags are carried, trunk frame.
    """
    axis = np.asarray(transfer_axis, float)
    along = {s: np.abs(transfers[s].displacement_m[bag_index] @ axis) * 100 for s in ARM_TASK_SYSTEMS}
    distance = {s: transfers[s].distance_m[bag_index] * 100 for s in ARM_TASK_SYSTEMS}
    rows = []
    for k in range(len(bag_index)):
        row = {"bag": k + 1}
        for system in ARM_TASK_SYSTEMS:
            row[f"{system} along"] = along[system][k]
            row[f"{system} 3D"] = distance[system][k]
        row["MTx - Move along"] = along["mtx"][k] - along["psmove"][k]
        rows.append(row)
    return pd.DataFrame(rows).set_index("bag")


def transfer_timing(
    transfers: Mapping, transfer_index, *, label: str = "bag", speed_peaks: bool = True
) -> pd.DataFrame:
    """Movement time (s), SPARC, LDLJ and (``speed_peaks``) number of speed peaks of the chosen transfers, indexed
    by ``label`` (1...), with columns ``<system> time (s)``, ``<system> SPARC``, ``<system> LDLJ``,
    ``<system> peaks`` per system of :data:`ARM_TASK_SYSTEMS`.
    """
    rows = []
    for k, index in enumerate(transfer_index):
        row = {label: k + 1}
        for system in ARM_TASK_SYSTEMS:
            found = transfers[system]
            row[f"{system} time (s)"] = found.movement_time_s[index]
            row[f"{system} SPARC"] = found.sparc[index]
            row[f"{system} LDLJ"] = found.log_dimensionless_jerk[index]
            if speed_peaks:
                row[f"{system} peaks"] = tasks.transfer_speed_peaks(found, index)
        rows.append(row)
    return pd.DataFrame(rows).set_index(label)


def transfer_smoothness(transfers) -> pd.DataFrame:
    """Movement time (s), SPARC and LDLJ of every transfer of one wrist path."""
    return pd.DataFrame(
        {
            "movement time (s)": transfers.movement_time_s,
            "SPARC": transfers.sparc,
            "LDLJ": transfers.log_dimensionless_jerk,
        }
    )


# ---------------------------------------------------------------------------------------------------------------
# 06: the nine-hole peg test.
# ---------------------------------------------------------------------------------------------------------------


def peg_spacing(placed: Mapping[str, np.ndarray], series, series_axis) -> pd.DataFrame:
    """Distance (cm) between successive pegs of each series, indexed by ``"<a>-<b>"``: ``<system> along series``
    and ``<system> 3D`` per system of :data:`ARM_TASK_SYSTEMS`.

    Parameters
    ----------
    placed : mapping of str to (9, 3) array
        Each system's wrist position (m) where peg 1, 2 ... was placed.
    series : sequence of sequences of int
        Pegs (1-based) whose holes lie in a row.
    series_axis : (3,) array_like
        Unit direction along a series, trunk frame.
    """
    rows = []
    for pegs in series:
        for a, b in zip(pegs[:-1], pegs[1:], strict=True):
            row = {"pegs": f"{a}-{b}"}
            for system in ARM_TASK_SYSTEMS:
                step = placed[system][b - 1] - placed[system][a - 1]
                row[f"{system} along series"] = 100 * float(step @ series_axis)
                row[f"{system} 3D"] = 100 * float(np.linalg.norm(step))
            rows.append(row)
    return pd.DataFrame(rows).set_index("pegs")


# ---------------------------------------------------------------------------------------------------------------
# 09: the BROAD benchmark (its stored runs).
# ---------------------------------------------------------------------------------------------------------------

BROAD_FILTER_LABELS = {
    "complementary_tuned": "paper: complementary (Euler, eq. 8)",
    "complementary_quaternion_tuned": "paper: complementary, quaternion form",
    "kalman_tuned": "paper: quaternion Kalman (eq. 9-14)",
    "madgwick_tuned": "Madgwick (ahrs), tuned",
    "mahony_tuned": "Mahony (ahrs), tuned",
    "vqf_9d_default": "VQF 9D, defaults",
    "vqf_6d_default": "VQF 6D, defaults",
    "imufusion_default": "Fusion (imufusion), defaults",
    "complementary_bias_default": "limbkit: complementary + bias + gates",
    "kalman_bias_default": "limbkit: Kalman + bias state",
    "limbkit_default": "limbkit filter",
}
"""How the ranking names each run (its key without the ``_9d`` / ``_6d`` suffix)."""

BROAD_TUNED_FILTERS = {
    "limbkit filter": ("limbkit_tuned_9d", "limbkit_default_9d"),
    "limbkit: Kalman + bias state": ("kalman_bias_tuned_9d", "kalman_bias_default_9d"),
    "limbkit: complementary + bias + gates": ("complementary_bias_tuned_9d", "complementary_bias_default_9d"),
    "Madgwick (ahrs), tuned": ("madgwick_tuned_9d", None),
    "Mahony (ahrs), tuned": ("mahony_tuned_9d", None),
    "paper: complementary (Euler, eq. 8)": ("complementary_tuned_9d", None),
    "paper: complementary, quaternion form": ("complementary_quaternion_tuned_9d", None),
    "paper: quaternion Kalman (eq. 9-14)": ("kalman_tuned_9d", None),
}
"""Label of each tuned filter -> (its search, its run at the registered defaults when it has some)."""

BROAD_UNTUNED_FILTERS = {
    "VQF 9D, defaults (not tuned)": "vqf_9d_default_9d",
    "Fusion, defaults (not tuned)": "imufusion_default_9d",
}
"""Label of each filter scored at its defaults only -> its run."""

PUBLISHED_RUNS = {
    "madgwick": ["madgwick_c_published", "madgwick_ahrs_published", "madgwick_fast_published"],
    "mahony": ["mahony_ahrs_published", "mahony_fast_published"],
}
"""The runs with the published parameters of each peer filter."""


def published_check(
    runs: Mapping, table: pd.DataFrame, published: Mapping, published_mean_deg: Mapping
) -> pd.DataFrame:
    """Each run with published parameters against the published per-trial total RMSE (deg) of the same trials.

    Parameters
    ----------
    runs : mapping
        The stored runs by key (those of :data:`PUBLISHED_RUNS` that are absent are left out).
    table : pandas.DataFrame
        The trials, with columns ``trial`` and ``number``.
    published : mapping
        Filter -> trial number -> published (total, ...) RMSE (``limbkit.benchmark.PUBLISHED``).
    published_mean_deg : mapping
        Filter -> published mean total RMSE over the 39 trials.
    """
    rows = []
    for name, keys in PUBLISHED_RUNS.items():
        reference = pd.Series({t: published[name][n][0] for t, n in zip(table["trial"], table["number"], strict=True)})
        for key in keys:
            if key not in runs:
                continue
            ours = broad_benchmark.per_trial(runs, key)
            rows.append(
                {
                    "run": key,
                    "mean total (deg)": ours.mean(),
                    "published, these trials": reference.mean(),
                    "published, 39 trials": published_mean_deg[name],
                    "max |per-trial difference|": (ours - reference[ours.index]).abs().max(),
                }
            )
    return pd.DataFrame(rows)


def published_per_trial(runs: Mapping, table: pd.DataFrame, published: Mapping) -> pd.DataFrame:
    """Per-trial total RMSE (deg) of the published Madgwick and Mahony and of their reruns, indexed by trial."""
    numbers = table["number"].tolist()
    return pd.DataFrame(
        {
            "published Madgwick": [published["madgwick"][n][0] for n in numbers],
            "Madgwick (C, half field ref.)": broad_benchmark.per_trial(runs, "madgwick_c_published").to_numpy(),
            "Madgwick (ahrs)": broad_benchmark.per_trial(runs, "madgwick_fast_published").to_numpy(),
            "published Mahony": [published["mahony"][n][0] for n in numbers],
            "Mahony (ahrs)": broad_benchmark.per_trial(runs, "mahony_fast_published").to_numpy(),
        },
        index=table["trial"],
    )


def filter_ranking(runs: Mapping, groups, metrics) -> pd.DataFrame:
    """Mean RMSE (deg) of every labelled run (:data:`BROAD_FILTER_LABELS`; not the fast peer ports) per trial group,
    indexed by (filter, ``9D`` / ``6D``), columns (group, ``total`` / ``heading`` / ``incl.``), best total first.

    Parameters
    ----------
    runs : mapping
        The stored runs by key.
    groups : sequence of str
        The trial groups after ``all`` (``limbkit.benchmark.GROUPS``).
    metrics : sequence of str
        Total, heading and inclination RMSE keys (``limbkit.benchmark.METRICS``).
    """
    rows = []
    for key, run in runs.items():
        stem = key.removesuffix("_9d").removesuffix("_6d")
        if stem not in BROAD_FILTER_LABELS or key.startswith(("madgwick_fast", "mahony_fast")):
            continue
        row = {"filter": BROAD_FILTER_LABELS[stem], "mag": "9D" if run["use_mag"] else "6D"}
        for group in ("all", *groups):
            for metric, short in zip(metrics, ("total", "heading", "incl."), strict=True):
                row[(group, short)] = run["means"][group][metric]
        rows.append(row)
    ranking = pd.DataFrame(rows).set_index(["filter", "mag"]).sort_values(("all", "total"))
    ranking.columns = pd.MultiIndex.from_tuples(ranking.columns)
    return ranking


def out_of_fold_table(runs: Mapping) -> pd.DataFrame:
    """Mean RMSE (deg, 9D) of each tuned filter in-sample, at its defaults, out of fold, over 5 folds, and its
    out-of-fold heading and inclination; the untuned filters with their one score in every column. Best
    out-of-fold first.
    """
    rows = []
    for label, (key, default) in BROAD_TUNED_FILTERS.items():
        run, oof = runs[key], runs[key]["out_of_fold"]["means"]["all"]
        rows.append(
            {
                "filter": label,
                "in-sample": run["means"]["all"]["total_rmse_deg"],
                "defaults, in-sample": runs[default]["means"]["all"]["total_rmse_deg"] if default else np.nan,
                "out-of-fold": oof["total_rmse_deg"],
                "5 folds": run["out_of_fold"]["check_5_folds_means"]["all"]["total_rmse_deg"],
                "oof heading": oof["heading_rmse_deg"],
                "oof incl.": oof["inclination_rmse_deg"],
            }
        )
    for label, key in BROAD_UNTUNED_FILTERS.items():
        means = runs[key]["means"]["all"]
        rows.append(
            {
                "filter": label,
                "in-sample": means["total_rmse_deg"],
                "defaults, in-sample": np.nan,
                "out-of-fold": means["total_rmse_deg"],
                "5 folds": means["total_rmse_deg"],
                "oof heading": means["heading_rmse_deg"],
                "oof incl.": means["inclination_rmse_deg"],
            }
        )
    return pd.DataFrame(rows).set_index("filter").sort_values("out-of-fold")


def fold_table(benchmark_document: Mapping, cross_validation: Mapping, runs: Mapping) -> pd.DataFrame:
    """Mean RMSE (deg) per held-out motion type: limbkit tuned in-sample and out of fold, VQF 9D, and both headings.

    Parameters
    ----------
    benchmark_document : mapping
        The stored benchmark (its ``trials`` name each trial's ``motion_type``).
    cross_validation : mapping
        The stored cross-validation (``estimators`` -> ``limbkit_tuned_9d`` -> fold means).
    runs : mapping
        The stored runs by key (``vqf_9d_default_9d``).
    """
    motion_of = {row["trial"]: row["motion_type"] for row in benchmark_document["trials"]}
    limbkit = cross_validation["estimators"]["limbkit_tuned_9d"]
    by_fold = pd.DataFrame(
        {
            "limbkit, in-sample": limbkit["in_sample"]["fold_means"],
            "limbkit, out-of-fold": limbkit["out_of_fold"]["fold_means"],
        }
    ).map(lambda means: means["total_rmse_deg"])
    vqf_rows = pd.DataFrame(runs["vqf_9d_default_9d"]["per_trial"])
    vqf_by_fold = vqf_rows.groupby(vqf_rows["trial"].map(motion_of))
    by_fold["VQF 9D"] = vqf_by_fold["total_rmse_deg"].mean()
    by_fold["limbkit oof heading"] = pd.Series(
        {fold: means["heading_rmse_deg"] for fold, means in limbkit["out_of_fold"]["fold_means"].items()}
    )
    by_fold["VQF heading"] = vqf_by_fold["heading_rmse_deg"].mean()
    return by_fold


def ablation_table(ablation) -> pd.DataFrame:
    """Mean total, heading and inclination RMSE (deg) of each ablation variant, and its total on the
    magnetically disturbed trials.
    """
    return pd.DataFrame(
        [
            {
                "variant": a["variant"],
                "total": a["means"]["all"]["total_rmse_deg"],
                "heading": a["means"]["all"]["heading_rmse_deg"],
                "inclination": a["means"]["all"]["inclination_rmse_deg"],
                "mag. disturbed, total": a["means"]["mag_disturbed"]["total_rmse_deg"],
            }
            for a in ablation
        ]
    )
