"""Test-retest reliability and agreement between two systems.

- :func:`dtw_pearson`: the paper's test-retest measure (Bai et al. 2020, Sec. IV.E): align two repetitions by
  dynamic time warping, then Pearson's r and p of the aligned samples. Reported *before and after* warping,
  because warping inflates r: it pairs each sample with the most similar one of the other series, and repeats
  samples to do so, so the aligned pairs are neither independent (the p value after warping is optimistic) nor
  the pairs a clinician would compare. DTW is ``dtaidistance`` (its C core), not a re-implementation.
- :func:`coefficient_of_multiple_correlation`: the CMC of Kadaba et al. (J Orthop Res 7, 1989), in the
  within-session form of Ferrari et al. (Gait Posture 31, 2010), a second reliability measure that needs no
  warping: how similar several curves sampled on a common (time-normalised) base are. :func:`repetition_cycles`
  cuts a trial's repetitions into such curves, :func:`repetition_cmc` is the CMC of one trial's own repetitions.
- :func:`icc`: intraclass correlation coefficients, the type always stated: Shrout & Fleiss (1979) ICC(1,1),
  ICC(2,1), ICC(3,1) and their average-measure forms, which are McGraw & Wong's (1996) ICC(1), ICC(A,1) and
  ICC(C,1); F test and 95 % confidence interval after McGraw & Wong (1996).
- :func:`bland_altman`: bias and limits of agreement (Bland & Altman, Lancet 1986), with confidence intervals
  of the bias (t) and of each limit (standard error ``sqrt(3 s^2 / n)``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _series(values, name: str, *, min_samples: int = 2) -> np.ndarray:
    series = np.asarray(values, dtype=float)
    if series.ndim != 1 or len(series) < min_samples:
        raise ValueError(f"{name} must be a 1-D series of at least {min_samples} samples, got shape {series.shape}")
    if not np.all(np.isfinite(series)):
        bad = int(np.flatnonzero(~np.isfinite(series))[0])
        raise ValueError(f"{name} holds a non-finite value at sample {bad}; drop or fill missing samples first")
    return series


# ---------------------------------------------------------------------------------------------------------------
# DTW + Pearson (test-retest as in the paper).
# ---------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DtwAlignment:
    """Dynamic time warping of ``second`` onto ``first`` (computed by ``dtaidistance``).

    Attributes
    ----------
    distance : float
        dtaidistance's DTW distance: the square root of the summed squared differences along the optimal path
        (same unit as the series).
    path : (K, 2) ndarray of int
        The optimal warping path: pairs ``(i, j)`` of indices into ``first`` and ``second``, from ``(0, 0)`` to
        ``(len(first) - 1, len(second) - 1)``.
    first_warped, second_warped : (K,) ndarray
        ``first[path[:, 0]]`` and ``second[path[:, 1]]``: the aligned series.
    """

    distance: float
    path: np.ndarray
    first_warped: np.ndarray
    second_warped: np.ndarray


def dtw_align(first, second, *, window: int | None = None) -> DtwAlignment:
    """Align two series by dynamic time warping with ``dtaidistance``.

    Parameters
    ----------
    first, second : (N,), (M,) array_like
        The two series (e.g. two repetitions of a joint angle in deg), finite.
    window : int, optional
        Sakoe-Chiba band: the largest allowed ``|i - j|`` (dtaidistance's ``window``); None = unconstrained.

    Returns
    -------
    DtwAlignment
    """
    from dtaidistance import dtw

    a = np.ascontiguousarray(_series(first, "first"))
    b = np.ascontiguousarray(_series(second, "second"))
    options = {} if window is None else {"window": int(window)}
    use_c = dtw.try_import_c(verbose=False)
    distance = dtw.distance(a, b, use_c=use_c, **options)
    path = np.asarray(dtw.warping_path(a, b, use_c=use_c, **options), dtype=int).reshape(-1, 2)
    return DtwAlignment(distance=float(distance), path=path, first_warped=a[path[:, 0]], second_warped=b[path[:, 1]])


@dataclass(frozen=True)
class PearsonResult:
    """Pearson's correlation coefficient, its two-sided p value and the number of pairs."""

    r: float
    p: float
    n: int


def pearson(first, second) -> PearsonResult:
    """Pearson's r and two-sided p (scipy) of two equally long series."""
    from scipy import stats

    a = _series(first, "first", min_samples=3)
    b = _series(second, "second", min_samples=3)
    if len(a) != len(b):
        raise ValueError(f"pearson needs equally long series, got {len(a)} and {len(b)} samples")
    if np.ptp(a) == 0 or np.ptp(b) == 0:
        raise ValueError("pearson: a constant series has no correlation")
    result = stats.pearsonr(a, b)
    return PearsonResult(r=float(result.statistic), p=float(result.pvalue), n=len(a))


def time_normalise(series, n_samples: int) -> np.ndarray:
    """Resample a series linearly onto ``n_samples`` points spanning the same start and end (0..100 % time)."""
    values = _series(series, "series")
    if n_samples < 2:
        raise ValueError(f"n_samples must be >= 2, got {n_samples}")
    return np.interp(np.linspace(0.0, 1.0, int(n_samples)), np.linspace(0.0, 1.0, len(values)), values)


@dataclass(frozen=True)
class DtwPearson:
    """Test-retest correlation of two repetitions before and after dynamic time warping.

    Attributes
    ----------
    before : PearsonResult
        Pearson of the two series paired by relative time (``second`` linearly time-normalised to the length
        of ``first`` when the lengths differ): what the correlation is without warping.
    after : PearsonResult
        Pearson of the DTW-aligned pairs (the paper's measure). Its p value treats the repeated pairs of the
        warping path as independent and is therefore optimistic.
    alignment : DtwAlignment
        The warping.
    """

    before: PearsonResult
    after: PearsonResult
    alignment: DtwAlignment


def dtw_pearson(first, second, *, window: int | None = None) -> DtwPearson:
    """The paper's test-retest measure: DTW with ``dtaidistance``, then Pearson's r and p (Sec. IV.E, Fig. 10).

    Parameters
    ----------
    first, second : array_like
        Two repetitions of the same measure (e.g. shoulder abduction angle in deg), evenly sampled at the same
        rate, each finite.
    window : int, optional
        Sakoe-Chiba band for the warping, samples.

    Returns
    -------
    DtwPearson
        r and p before and after warping.
    """
    a = _series(first, "first", min_samples=3)
    b = _series(second, "second", min_samples=3)
    b_same_length = b if len(b) == len(a) else time_normalise(b, len(a))
    alignment = dtw_align(a, b, window=window)
    return DtwPearson(
        before=pearson(a, b_same_length),
        after=pearson(alignment.first_warped, alignment.second_warped),
        alignment=alignment,
    )


# ---------------------------------------------------------------------------------------------------------------
# Coefficient of multiple correlation.
# ---------------------------------------------------------------------------------------------------------------


def coefficient_of_multiple_correlation(curves) -> float:
    """Coefficient of multiple correlation (CMC) of M curves on a common base of N frames.

    ``CMC = sqrt(1 - [sum_mn (Y_mn - Ybar_n)^2 / (N (M - 1))] / [sum_mn (Y_mn - Ybar)^2 / (M N - 1)])`` with
    ``Ybar_n`` the mean of frame n over the curves and ``Ybar`` the grand mean (Kadaba et al. 1989, within-
    session form as in Ferrari et al. 2010). 1 for identical curves; it falls as the curves differ in shape,
    offset or amplitude relative to their own variation over the cycle.

    Parameters
    ----------
    curves : (M, N) array_like
        M >= 2 curves (e.g. repetitions time-normalised to N frames with :func:`time_normalise`).

    Returns
    -------
    float
        In ``[0, 1]``, or NaN where the between-curve variance exceeds the total variance (the square root of a
        negative number: the curves are so dissimilar that the CMC is undefined; Ferrari et al. report it so).
    """
    y = np.asarray(curves, dtype=float)
    if y.ndim != 2 or y.shape[0] < 2 or y.shape[1] < 2:
        raise ValueError(f"curves must be (M, N) with M >= 2 curves and N >= 2 frames, got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        raise ValueError("curves hold non-finite values")
    m, n = y.shape
    within = np.sum((y - y.mean(axis=0)) ** 2) / (n * (m - 1))
    total = np.sum((y - y.mean()) ** 2) / (m * n - 1)
    if total == 0:
        raise ValueError("curves are constant and identical: the CMC is undefined")
    ratio = 1.0 - within / total
    return float(np.sqrt(ratio)) if ratio >= 0 else float("nan")


def repetition_cycles(series, start_index, end_index, n_frames: int) -> np.ndarray:
    """Each repetition of ``series``, from its start to its end sample (both included), time-normalised to
    ``n_frames`` frames (:func:`time_normalise`): the ``(repetitions, n_frames)`` curves of a CMC.
    """
    return np.array([time_normalise(series[s : e + 1], n_frames) for s, e in zip(start_index, end_index, strict=True)])


def repetition_cmc(cycles) -> float:
    """The CMC of a trial's own repetitions (:func:`repetition_cycles`), NaN with fewer than two."""
    return coefficient_of_multiple_correlation(cycles) if len(cycles) >= 2 else np.nan


# ---------------------------------------------------------------------------------------------------------------
# Intraclass correlation.
# ---------------------------------------------------------------------------------------------------------------

ICC_KINDS: dict[str, str] = {
    "ICC(1,1)": "one-way random effects, absolute agreement, single measurement (McGraw & Wong ICC(1))",
    "ICC(2,1)": "two-way random effects, absolute agreement, single measurement (McGraw & Wong ICC(A,1))",
    "ICC(3,1)": "two-way mixed effects, consistency, single measurement (McGraw & Wong ICC(C,1))",
    "ICC(1,k)": "one-way random effects, absolute agreement, mean of k measurements (McGraw & Wong ICC(k))",
    "ICC(2,k)": "two-way random effects, absolute agreement, mean of k measurements (McGraw & Wong ICC(A,k))",
    "ICC(3,k)": "two-way mixed effects, consistency, mean of k measurements (McGraw & Wong ICC(C,k))",
}
"""The ICC types :func:`icc` computes (Shrout & Fleiss notation) and what each assumes."""


@dataclass(frozen=True)
class ICCResult:
    """An intraclass correlation coefficient with its type, F test and 95 % confidence interval.

    Attributes
    ----------
    kind : str
        Shrout & Fleiss notation, a key of :data:`ICC_KINDS`.
    description : str
        The model in words (and McGraw & Wong's name).
    value : float
        The ICC.
    f, df1, df2, p : float
        F statistic of the test of ICC = 0, its degrees of freedom and p value.
    ci95_low, ci95_high : float
        95 % confidence interval (McGraw & Wong 1996).
    n_targets, n_raters : int
        Subjects (rows) and raters / systems / sessions (columns).
    """

    kind: str
    description: str
    value: float
    f: float
    df1: float
    df2: float
    p: float
    ci95_low: float
    ci95_high: float
    n_targets: int
    n_raters: int


def icc(ratings, kind: str = "ICC(2,1)") -> ICCResult:
    """Intraclass correlation coefficient of an ``(n targets, k raters)`` table, type stated.

    Parameters
    ----------
    ratings : (n, k) array_like
        One row per target (e.g. a repetition's peak angle), one column per rater (e.g. IMU, Kinect), complete.
    kind : str
        A key of :data:`ICC_KINDS`. ``"ICC(2,1)"`` (absolute agreement, the raters a random sample) suits two
        measuring systems that should give the same number; ``"ICC(3,1)"`` ignores a constant offset between
        them.

    Returns
    -------
    ICCResult
    """
    from scipy import stats

    if kind not in ICC_KINDS:
        raise ValueError(f"unknown ICC kind {kind!r}; known: {', '.join(ICC_KINDS)}")
    x = np.asarray(ratings, dtype=float)
    if x.ndim != 2 or x.shape[0] < 2 or x.shape[1] < 2:
        raise ValueError(f"ratings must be (n targets, k raters) with n, k >= 2, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        row = int(np.flatnonzero(~np.all(np.isfinite(x), axis=1))[0])
        raise ValueError(f"ratings row {row} holds a missing value; the ICC needs a complete table")
    n, k = x.shape
    grand = x.mean()
    ss_total = np.sum((x - grand) ** 2)
    ss_rows = k * np.sum((x.mean(axis=1) - grand) ** 2)
    ss_cols = n * np.sum((x.mean(axis=0) - grand) ** 2)
    ss_error = ss_total - ss_rows - ss_cols
    ms_rows = ss_rows / (n - 1)
    ms_cols = ss_cols / (k - 1)
    ms_error = ss_error / ((n - 1) * (k - 1))
    ms_within = (ss_cols + ss_error) / (n * (k - 1))
    one_way = kind.startswith("ICC(1")
    if (ms_within if one_way else ms_error) == 0:
        agreement = "exactly" if one_way else "exactly up to constant offsets"
        raise ValueError(
            f"ratings have no residual variance (the raters agree {agreement}); {kind} has no F test or interval"
        )
    average = kind.endswith(",k)")
    model = kind[4]
    q = 1 - 0.05 / 2

    if model == "1":
        df1, df2 = n - 1, n * (k - 1)
        f = ms_rows / ms_within
        value = (ms_rows - ms_within) / ms_rows if average else (ms_rows - ms_within) / (ms_rows + (k - 1) * ms_within)
    else:
        df1, df2 = n - 1, (n - 1) * (k - 1)
        f = ms_rows / ms_error
        if model == "2":
            single = (ms_rows - ms_error) / (ms_rows + (k - 1) * ms_error + k * (ms_cols - ms_error) / n)
            value = (ms_rows - ms_error) / (ms_rows + (ms_cols - ms_error) / n) if average else single
        else:
            value = (ms_rows - ms_error) / ms_rows if average else (ms_rows - ms_error) / (ms_rows + (k - 1) * ms_error)
    p = float(stats.f.sf(f, df1, df2))

    if model in ("1", "3"):
        f_low = f / stats.f.ppf(q, df1, df2)
        f_high = f * stats.f.ppf(q, df2, df1)
        if average:
            low, high = 1 - 1 / f_low, 1 - 1 / f_high
        else:
            low, high = (f_low - 1) / (f_low + k - 1), (f_high - 1) / (f_high + k - 1)
    else:
        # McGraw & Wong (1996), Table 7, case 2A: Satterthwaite degrees of freedom for the denominator.
        rho = single
        a = k * rho / (n * (1 - rho))
        b = 1 + k * rho * (n - 1) / (n * (1 - rho))
        v = (a * ms_cols + b * ms_error) ** 2 / ((a * ms_cols) ** 2 / (k - 1) + (b * ms_error) ** 2 / df2)
        f_star_high = stats.f.ppf(q, n - 1, v)
        f_star_low = stats.f.ppf(q, v, n - 1)
        c = k * ms_cols + (k * n - k - n) * ms_error
        low = n * (ms_rows - f_star_high * ms_error) / (f_star_high * c + n * ms_rows)
        high = n * (f_star_low * ms_rows - ms_error) / (c + n * f_star_low * ms_rows)
        if average:
            low, high = low * k / (1 + low * (k - 1)), high * k / (1 + high * (k - 1))
    return ICCResult(
        kind=kind,
        description=ICC_KINDS[kind],
        value=float(value),
        f=float(f),
        df1=float(df1),
        df2=float(df2),
        p=p,
        ci95_low=float(low),
        ci95_high=float(high),
        n_targets=n,
        n_raters=k,
    )


# ---------------------------------------------------------------------------------------------------------------
# Bland-Altman.
# ---------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BlandAltman:
    """Agreement of two measurements of the same quantity (Bland & Altman 1986), in their unit.

    Attributes
    ----------
    bias : float
        Mean of ``a - b``.
    sd : float
        Sample standard deviation of ``a - b`` (ddof 1).
    lower_loa, upper_loa : float
        Limits of agreement ``bias -/+ agreement * sd``.
    agreement : float
        The multiplier (1.96 for 95 % limits).
    bias_ci, lower_loa_ci, upper_loa_ci : tuple of float
        Confidence intervals (t distribution, n - 1 degrees of freedom; standard error ``sd / sqrt(n)`` for the
        bias and ``sqrt(3 sd^2 / n)`` for each limit).
    confidence : float
        Level of those intervals.
    n : int
        Number of pairs.
    """

    bias: float
    sd: float
    lower_loa: float
    upper_loa: float
    agreement: float
    bias_ci: tuple[float, float]
    lower_loa_ci: tuple[float, float]
    upper_loa_ci: tuple[float, float]
    confidence: float
    n: int


def bland_altman(a, b, *, agreement: float = 1.96, confidence: float = 0.95) -> BlandAltman:
    """Bland-Altman bias and limits of agreement of ``a - b``.

    Parameters
    ----------
    a, b : (n,) array_like
        Paired measurements (e.g. IMU and Kinect peak angles, deg), n >= 3, finite.
    agreement : float
        Multiplier of the SD for the limits (1.96: 95 % of differences expected inside).
    confidence : float
        Level of the confidence intervals, in (0, 1).

    Returns
    -------
    BlandAltman
    """
    from scipy import stats

    x = _series(a, "a", min_samples=3)
    y = _series(b, "b", min_samples=3)
    if len(x) != len(y):
        raise ValueError(f"bland_altman needs paired measurements, got {len(x)} and {len(y)} values")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    diff = x - y
    n = len(diff)
    bias = float(np.mean(diff))
    sd = float(np.std(diff, ddof=1))
    upper, lower = bias + agreement * sd, bias - agreement * sd
    t = float(stats.t.ppf(0.5 + confidence / 2, n - 1))
    se_bias = sd / np.sqrt(n)
    se_limit = np.sqrt(3 * sd**2 / n)
    return BlandAltman(
        bias=bias,
        sd=sd,
        lower_loa=lower,
        upper_loa=upper,
        agreement=float(agreement),
        bias_ci=(float(bias - t * se_bias), float(bias + t * se_bias)),
        lower_loa_ci=(float(lower - t * se_limit), float(lower + t * se_limit)),
        upper_loa_ci=(float(upper - t * se_limit), float(upper + t * se_limit)),
        confidence=float(confidence),
        n=n,
    )
