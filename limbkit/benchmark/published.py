"""BROAD's own published per-trial results, and the harness check of limbkit's errors against them.

:data:`PUBLISHED` holds the benchmark's results for Madgwick (beta 0.12) and Mahony (Kp 0.74, Ki 0.0012) at their
TAGP on all 39 trials (upstream ``example_code/out/results_*_average_rmse.json``); :func:`published_comparison`
sets a table of :func:`limbkit.benchmark.evaluate` beside them.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

from limbkit.benchmark.trials import METRICS

# ---------------------------------------------------------------------------------------------------------------
# The benchmark's published per-trial results (TAGP, all 39 trials), total / heading / inclination RMSE in deg.
# Source: dlaidig/broad, example_code/out/results_madgwick_average_rmse.json and results_mahony_average_rmse.json
# (commit afbaa4d), computed by the benchmark's own C++ Madgwick and Mahony; values rounded to 1e-6 deg.
# ---------------------------------------------------------------------------------------------------------------

_MADGWICK_PUBLISHED = """
01 2.309603 2.174349 0.778809
02 1.496821 1.263737 0.802167
03 2.470696 2.287089 0.934705
04 1.531075 1.367122 0.689339
05 1.785863 1.632849 0.723292
06 2.306991 1.767920 1.482194
07 4.996321 4.326588 2.499323
08 3.904665 3.527102 1.675318
09 2.484151 1.646669 1.860047
10 3.568876 1.706618 3.134493
11 4.240924 2.607899 3.344587
12 3.339739 1.929910 2.725804
13 2.166070 1.133945 1.845570
14 3.095406 1.596861 2.651805
15 12.304310 11.408647 4.621700
16 4.824798 3.702794 3.093830
17 8.233335 6.810280 4.630453
18 4.461444 2.868569 3.417449
19 2.243584 0.925727 2.043727
20 2.346977 1.076549 2.085549
21 7.158392 5.544467 4.530021
22 8.422429 7.773700 3.244091
23 8.866898 8.188307 3.404985
24 1.768429 1.242518 1.258393
25 3.916111 2.758356 2.780094
26 2.903749 2.264449 1.817806
27 10.616954 10.501216 1.565462
28 8.328644 7.461340 3.702851
29 9.159425 8.404104 3.647292
30 5.565958 1.806521 5.264757
31 3.488581 2.353367 2.575511
32 15.762033 14.963540 4.971220
33 7.087644 5.116731 4.906241
34 5.373849 4.253104 3.285365
35 3.266656 1.143784 3.059916
36 3.129826 1.558770 2.714121
37 6.816233 6.188451 2.858389
38 4.521334 3.381705 3.001520
39 3.124674 2.224155 2.194861
"""

_MAHONY_PUBLISHED = """
01 3.422245 3.220450 1.158178
02 2.966195 2.890894 0.664190
03 2.928203 2.796133 0.869582
04 5.365520 5.141526 1.534744
05 4.008737 3.932621 0.777626
06 4.288908 3.843740 1.903114
07 5.232809 4.898511 1.840892
08 6.851725 6.413552 2.412235
09 4.519886 4.243859 1.555660
10 2.764165 1.496159 2.324302
11 5.627840 5.172970 2.217286
12 4.817993 4.587401 1.473085
13 7.456461 7.173908 2.034541
14 4.984850 4.716946 1.612642
15 9.199700 6.946282 6.036279
16 20.277264 17.672061 10.008400
17 7.113515 4.807538 5.244436
18 29.068284 24.745816 15.463115
19 1.528735 0.966947 1.184094
20 1.565790 0.921116 1.266210
21 12.443791 9.648893 7.867533
22 7.082086 5.588310 4.352593
23 6.164182 3.656126 4.963743
24 2.146202 1.892329 1.012599
25 6.040144 5.625965 2.199108
26 2.265990 1.889247 1.251255
27 8.689517 8.458696 1.991338
28 6.329652 4.496792 4.455785
29 8.557688 6.437290 5.641671
30 10.933813 7.385140 8.069994
31 6.331510 3.705635 5.134931
32 41.005138 39.850165 9.923839
33 10.961664 8.387673 7.067009
34 5.725551 4.391397 3.674657
35 3.710578 2.361889 2.861937
36 4.000880 2.591100 3.048741
37 4.235687 3.333551 2.613461
38 4.282651 3.261230 2.776204
39 7.167827 6.126563 3.726301
"""


def _parse_published(text: str) -> dict[int, tuple[float, float, float]]:
    rows = {}
    for line in text.strip().splitlines():
        number, *values = line.split()
        rows[int(number)] = tuple(float(v) for v in values)
    return rows


PUBLISHED: dict[str, dict[int, tuple[float, float, float]]] = {
    "madgwick": _parse_published(_MADGWICK_PUBLISHED),
    "mahony": _parse_published(_MAHONY_PUBLISHED),
}
"""Filter -> trial number -> (total, heading, inclination) RMSE in deg, as the benchmark published them."""

PUBLISHED_PARAMETERS = {"madgwick": {"gain": 0.12}, "mahony": {"k_p": 0.74, "k_i": 0.0012}}
"""The TAGP of the published results, in the parameter names of limbkit's adapters (Madgwick's beta = gain)."""

PUBLISHED_MEAN_TOTAL_DEG = {"madgwick": 4.958704, "mahony": 7.488805}
"""The published mean total RMSE over all 39 trials (the benchmark's score of each filter)."""

BROAD_CITATION = (
    'Laidig D., Caruso M., Cereatti A., Seel T., "BROAD - A Benchmark for Robust Inertial Orientation '
    'Estimation", Data 6(7):72, 2021, doi:10.3390/data6070072 (CC BY 4.0)'
)


def published_comparison(filter_name: str, table) -> object:
    """Per-trial comparison of a table of :func:`evaluate` with :data:`PUBLISHED` for ``madgwick`` or ``mahony``.

    Returns
    -------
    pandas.DataFrame
        ``trial``, ``group``, then for each metric ``<metric>`` (ours), ``<metric>_published`` and
        ``<metric>_difference`` (ours - published), one row per trial of ``table``.
    """
    published = PUBLISHED[filter_name]
    rows = []
    for _, row in table.iterrows():
        reference = published[int(row["number"])]
        entry = {"trial": row["trial"], "group": row["group"]}
        for metric, value in zip(METRICS, reference, strict=True):
            entry[metric] = float(row[metric])
            entry[f"{metric}_published"] = value
            entry[f"{metric}_difference"] = float(row[metric]) - value
        rows.append(entry)
    return pd.DataFrame(rows)


def published_subset_mean(filter_name: str, numbers: Iterable[int]) -> np.ndarray:
    """The published [total, heading, inclination] mean over a subset of trials: what the 39-trial score becomes
    on the trials at hand (the expected value of our mean, if the harness is right).
    """
    rows = [PUBLISHED[filter_name][int(n)] for n in numbers]
    return np.mean(np.array(rows), axis=0)
