"""Reading the stored BROAD benchmark (notebook 09): one run's per-trial errors, its in-sample and out-of-fold
means, and the headline rows a filter contributes to the summary table.
"""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

OUT_OF_FOLD_NOTE = "out of fold: tuned without the held-out BROAD motion type, scored on it"
"""What an out-of-fold headline means, appended to its note."""


def per_trial(runs: Mapping, key: str, metric: str = "total_rmse_deg") -> pd.Series:
    """One run's ``metric`` per trial, indexed by the trial's name."""
    return pd.Series({row["trial"]: row[metric] for row in runs[key]["per_trial"]})


def in_sample(runs: Mapping, key: str, metric: str = "total_rmse_deg") -> float:
    """One run's mean ``metric`` over all trials (a tuned run: tuned and scored on the same trials)."""
    return runs[key]["means"]["all"][metric]


def out_of_fold(runs: Mapping, key: str, metric: str = "total_rmse_deg") -> float:
    """A search's mean ``metric`` over all trials, each scored with the parameters tuned without its motion type."""
    return runs[key]["out_of_fold"]["means"]["all"][metric]


def format_parameter(value: float) -> str:
    """A parameter value as the reports print it (4 significant digits)."""
    return f"{value:.4g}"


def headline_rows(runs: Mapping, metric: str, key: str, note: str, *, tuned: str | None = None) -> list[tuple]:
    """``(metric, value, note)`` of a filter's headline: for a tuned filter (``tuned``: its search) the out-of-fold
    mean, and the in-sample mean of run ``key`` as the separate metric ``<metric>_in_sample_*``; else run ``key``
    itself. Total, then inclination RMSE.
    """
    rows = []
    for short, name in (("total", "total_rmse_deg"), ("inclination", "inclination_rmse_deg")):
        if tuned is None:
            rows.append((f"{metric}_{short}_rmse", in_sample(runs, key, name), note))
        else:
            rows.append((f"{metric}_{short}_rmse", out_of_fold(runs, tuned, name), f"{note}; {OUT_OF_FOLD_NOTE}"))
            rows.append(
                (
                    f"{metric}_in_sample_{short}_rmse",
                    in_sample(runs, key, name),
                    f"{note}; in-sample: tuned and scored on the same trials",
                )
            )
    return rows
