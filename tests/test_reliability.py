"""Test-retest and agreement statistics: DTW against dtaidistance and a hand computation, ICC and Bland-Altman
against pingouin (an established implementation, used here only as a reference), CMC against a hand computation."""

import numpy as np
import pandas as pd
import pytest
from dtaidistance import dtw

from limbkit import reliability

# ---------------------------------------------------------------------------------------------------------------
# Dynamic time warping.
# ---------------------------------------------------------------------------------------------------------------


def dtw_by_hand(a, b):
    """Textbook DTW: cumulative squared differences over steps (1, 0), (0, 1), (1, 1); distance = sqrt(cost)."""
    n, m = len(a), len(b)
    cost = np.full((n + 1, m + 1), np.inf)
    cost[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            cost[i, j] = (a[i - 1] - b[j - 1]) ** 2 + min(cost[i - 1, j], cost[i, j - 1], cost[i - 1, j - 1])
    return np.sqrt(cost[n, m])


def test_dtw_distance_of_a_small_example_computed_by_hand():
    # a = [0, 2, 1], b = [0, 1, 2, 2, 0]: the cheapest paths cost 2 (squared differences), e.g. pairing
    # 0-0, 2-1, 2-2, 2-2, 1-0 -> 0 + 1 + 0 + 0 + 1, or 0-0, 0-1, 2-2, 2-2, 1-0 -> 0 + 1 + 0 + 0 + 1.
    alignment = reliability.dtw_align([0.0, 2.0, 1.0], [0.0, 1.0, 2.0, 2.0, 0.0])
    assert alignment.distance == pytest.approx(np.sqrt(2.0))
    assert alignment.path.tolist() in (
        [[0, 0], [1, 1], [1, 2], [1, 3], [2, 4]],
        [[0, 0], [0, 1], [1, 2], [1, 3], [2, 4]],
    )


def test_dtw_agrees_with_dtaidistance_and_with_the_textbook_recursion():
    rng = np.random.default_rng(3)
    for n, m in ((40, 55), (60, 60), (17, 9)):
        a = np.cumsum(rng.normal(size=n))
        b = np.cumsum(rng.normal(size=m))
        alignment = reliability.dtw_align(a, b)
        assert alignment.distance == dtw.distance_fast(a, b)
        assert alignment.path.tolist() == [list(p) for p in dtw.warping_path_fast(a, b)]
        assert alignment.distance == pytest.approx(dtw_by_hand(a, b), rel=1e-12)
        # The path's own cost is the distance.
        assert np.sqrt(np.sum((alignment.first_warped - alignment.second_warped) ** 2)) == pytest.approx(
            alignment.distance, rel=1e-12
        )


def test_dtw_window_is_dtaidistance_window():
    rng = np.random.default_rng(4)
    a, b = rng.normal(size=50), rng.normal(size=50)
    alignment = reliability.dtw_align(a, b, window=3)
    assert alignment.distance == dtw.distance_fast(a, b, window=3)
    assert np.max(np.abs(alignment.path[:, 0] - alignment.path[:, 1])) <= 3


def test_warping_raises_r_of_two_repetitions_with_different_timing():
    # The same abduction-adduction shape, the second repetition slower to rise and faster to return.
    t1 = np.linspace(0, 1, 120)
    t2 = np.linspace(0, 1, 150) ** 1.6
    first = 140 * np.sin(np.pi * t1) ** 2
    second = 138 * np.sin(np.pi * t2) ** 2
    result = reliability.dtw_pearson(first, second)
    assert result.before.n == 120 and result.after.n == len(result.alignment.path)
    assert result.after.r > 0.99 > result.before.r
    assert result.after.p < 1e-10


def test_identical_series_correlate_perfectly_before_and_after_warping():
    x = np.sin(np.linspace(0, 6, 80))
    result = reliability.dtw_pearson(x, x)
    assert result.before.r == pytest.approx(1.0)
    assert result.after.r == pytest.approx(1.0)
    assert result.alignment.distance == 0.0


def test_time_normalise_keeps_the_ends_and_interpolates_linearly():
    out = reliability.time_normalise([0.0, 10.0], 5)
    assert out.tolist() == [0.0, 2.5, 5.0, 7.5, 10.0]


def test_missing_samples_are_refused_by_name():
    with pytest.raises(ValueError, match="second holds a non-finite value at sample 2"):
        reliability.dtw_pearson([1.0, 2.0, 3.0, 4.0], [1.0, 2.0, np.nan, 4.0])


# ---------------------------------------------------------------------------------------------------------------
# Coefficient of multiple correlation.
# ---------------------------------------------------------------------------------------------------------------


def test_cmc_of_identical_curves_is_one():
    curve = np.sin(np.linspace(0, 2 * np.pi, 50))
    assert reliability.coefficient_of_multiple_correlation([curve, curve, curve]) == pytest.approx(1.0)


def test_cmc_of_a_small_example_computed_by_hand():
    # Y1 = [0, 2, 4], Y2 = [2, 2, 2]: frame means [1, 2, 3], within = (1+0+1+1+0+1) / (3 * 1) = 4/3;
    # grand mean 2, total = (4+0+4+0+0+0) / (2*3 - 1) = 8/5; CMC = sqrt(1 - (4/3) / (8/5)) = sqrt(1/6).
    assert reliability.coefficient_of_multiple_correlation([[0, 2, 4], [2, 2, 2]]) == pytest.approx(np.sqrt(1 / 6))


def test_cmc_falls_as_curves_differ_and_is_nan_when_undefined():
    rng = np.random.default_rng(5)
    curve = 60 * np.sin(np.linspace(0, np.pi, 100))
    values = [
        reliability.coefficient_of_multiple_correlation(curve + rng.normal(scale=s, size=(4, 100))) for s in (1, 5, 20)
    ]
    assert values[0] > values[1] > values[2]
    # Two curves in opposition: between-curve variance larger than the total -> square root of a negative.
    assert np.isnan(reliability.coefficient_of_multiple_correlation([[0, 1, 2, 3], [3, 2, 1, 0]]))


# ---------------------------------------------------------------------------------------------------------------
# ICC against pingouin.
# ---------------------------------------------------------------------------------------------------------------

PINGOUIN_TYPES = {
    "ICC(1,1)": "ICC(1,1)",
    "ICC(2,1)": "ICC(A,1)",
    "ICC(3,1)": "ICC(C,1)",
    "ICC(1,k)": "ICC(1,k)",
    "ICC(2,k)": "ICC(A,k)",
    "ICC(3,k)": "ICC(C,k)",
}


@pytest.fixture(scope="module")
def pingouin():
    pg = pytest.importorskip("pingouin", reason="pingouin (test-only reference) is not installed")
    previous = pg.options.get("round.column.CI95")
    pg.options["round.column.CI95"] = None  # pingouin rounds its intervals to 2 decimals by default
    yield pg
    pg.options["round.column.CI95"] = previous


@pytest.mark.filterwarnings("ignore:The inplace keyword")  # pingouin 0.7 on pandas 3, not ours
@pytest.mark.parametrize(
    "seed, n, k, offsets", [(1, 12, 3, (0.0, 1.5, -2.0)), (2, 30, 2, (0.0, 4.0)), (3, 7, 4, (0.0, 0.0, 0.0, 0.0))]
)
def test_icc_matches_pingouin(pingouin, seed, n, k, offsets):
    rng = np.random.default_rng(seed)
    ratings = rng.normal(size=(n, 1)) * 10 + rng.normal(size=(n, k)) * 3 + np.asarray(offsets)
    table = pd.DataFrame(
        [(i, j, ratings[i, j]) for i in range(n) for j in range(k)], columns=["target", "rater", "rating"]
    )
    reference = pingouin.intraclass_corr(table, targets="target", raters="rater", ratings="rating")
    reference = reference.set_index("Type")
    for kind, name in PINGOUIN_TYPES.items():
        ours = reliability.icc(ratings, kind)
        row = reference.loc[name]
        assert ours.kind == kind
        assert ours.value == pytest.approx(row["ICC"], rel=1e-10)
        assert ours.f == pytest.approx(row["F"], rel=1e-10)
        assert (ours.df1, ours.df2) == (row["df1"], row["df2"])
        assert ours.p == pytest.approx(row["pval"], rel=1e-8)
        assert [ours.ci95_low, ours.ci95_high] == pytest.approx(list(row["CI95"]), rel=1e-8)


def test_icc_types_differ_as_their_models_say():
    # Two systems that agree up to a constant offset: perfectly consistent, not in absolute agreement.
    truth = np.linspace(20, 160, 15)
    ratings = np.column_stack([truth, truth + 30.0 + 1e-6 * np.sin(truth)])
    assert reliability.icc(ratings, "ICC(3,1)").value == pytest.approx(1.0, abs=1e-6)
    assert reliability.icc(ratings, "ICC(2,1)").value < 0.9


def test_icc_refuses_unknown_kinds_incomplete_tables_and_exact_agreement():
    with pytest.raises(ValueError, match="unknown ICC kind"):
        reliability.icc(np.ones((3, 2)), "ICC(4,1)")
    with pytest.raises(ValueError, match="row 1"):
        reliability.icc([[1.0, 2.0], [np.nan, 3.0], [2.0, 2.5]])
    with pytest.raises(ValueError, match="no residual variance"):
        reliability.icc(np.column_stack([np.arange(5.0), np.arange(5.0) + 3.0]), "ICC(3,1)")


# ---------------------------------------------------------------------------------------------------------------
# Bland-Altman against pingouin.
# ---------------------------------------------------------------------------------------------------------------


def _span(patch):
    """Lower and upper y of an axhspan patch (a Rectangle or a Polygon, by matplotlib version)."""
    if hasattr(patch, "get_height"):
        return sorted((patch.get_y(), patch.get_y() + patch.get_height()))
    ys = np.asarray(patch.get_xy())[:, 1]
    return [ys.min(), ys.max()]


def test_bland_altman_matches_pingouin(pingouin):
    import matplotlib  # optional plotting dependency, loaded only by the test that draws

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(7)
    kinect = rng.uniform(100, 170, size=40)
    imu = kinect - 8.0 + rng.normal(scale=4.0, size=40)
    ours = reliability.bland_altman(imu, kinect, agreement=1.96, confidence=0.95)
    fig, ax = plt.subplots()
    try:
        pingouin.plot_blandaltman(imu, kinect, agreement=1.96, confidence=0.95, ax=ax)
        levels = sorted(line.get_ydata()[0] for line in ax.get_lines())  # zero, mean, upper, lower lines
        spans = [y for span in sorted(_span(p) for p in ax.patches) for y in span]
    finally:
        plt.close(fig)
    assert ours.n == 40
    expected_levels = sorted([0.0, ours.bias, ours.upper_loa, ours.lower_loa])
    assert levels == pytest.approx(expected_levels, rel=1e-12)
    expected_spans = [*ours.lower_loa_ci, *ours.bias_ci, *ours.upper_loa_ci]  # in increasing order of level
    assert spans == pytest.approx(expected_spans, rel=1e-12)


def test_bland_altman_of_a_constant_offset():
    a = np.array([10.0, 20.0, 35.0, 50.0])
    result = reliability.bland_altman(a, a - 2.0)
    assert result.bias == pytest.approx(2.0)
    assert result.sd == pytest.approx(0.0, abs=1e-12)
    assert result.lower_loa == pytest.approx(2.0) and result.upper_loa == pytest.approx(2.0)


def test_bland_altman_refuses_unpaired_input():
    with pytest.raises(ValueError, match="paired"):
        reliability.bland_altman([1.0, 2.0, 3.0], [1.0, 2.0, 3.0, 4.0])
