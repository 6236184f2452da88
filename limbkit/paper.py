"""The results reported by Bai et al., IEEE Access 8, 2020 (pp. 54254-54268), as data.

This module is the only place in limbkit that holds the paper's numbers. Notebooks look them up with
:func:`paper_value` (or ``limbkit.reports.record(..., paper="auto")``) so that a typo in one notebook cannot
make a reproduction look better or worse than it is.

Keys
----
Every result is identified by ``(experiment, metric, device)``:

- ``experiment``: ``"E1"`` .. ``"E9"``, the experiments of the paper's Sec. IV as numbered in limbkit's
  design notes (see :data:`EXPERIMENTS`).
- ``metric``: a snake_case name of what was measured (units are in :attr:`PaperResult.unit`, not in the name).
- ``device``: the tracking-system label used throughout limbkit (BIDS ``tracksys``): ``"mtx"``,
  ``"psmove"``, ``"wiimote"``, ``"phone"``; ``"truth"`` for the nominal value of the test set-up
  (e.g. the bean-bag distance the layout prescribes).

Where the paper gives an approximate value ("approximately 30 deg", "~27 cm") or a bound ("within 5 deg"),
the value is the printed number and :attr:`PaperResult.note` says which kind it is.
"""

from __future__ import annotations

from dataclasses import dataclass

PAPER_CITATION = (
    'Bai L., Pepper M. G., Yan Y., Phillips M., Sakel M., "Low Cost Inertial Sensors for the Motion Tracking '
    'and Orientation Estimation of Human Upper Limbs in Neurological Rehabilitation", IEEE Access 8, 2020, '
    "pp. 54254-54268"
)


@dataclass(frozen=True)
class PaperResult:
    """One number reported in the paper.

    Attributes
    ----------
    experiment : str
        ``"E1"`` .. ``"E9"``.
    metric : str
        What was measured, snake_case.
    device : str
        Tracking-system label (``mtx``, ``psmove``, ``wiimote``, ``phone``, ``truth``).
    value : float
        The printed value, in :attr:`unit`.
    sd : float or None
        The printed standard deviation (the "+-" part), or None when the paper gives none.
    unit : str
        ``"rad/s"``, ``"deg"``, ``"cm"`` or ``"1"`` (dimensionless).
    where : str
        Section, table or figure of the paper the number comes from.
    note : str
        What kind of number it is (measured mean, specification, bound, approximate reading) and its context.
    """

    experiment: str
    metric: str
    device: str
    value: float
    sd: float | None
    unit: str
    where: str
    note: str = ""

    @property
    def key(self) -> tuple[str, str, str]:
        """``(experiment, metric, device)``."""
        return (self.experiment, self.metric, self.device)


EXPERIMENTS: dict[str, str] = {
    "E1": "Turntable check of the reference (Xsens MTx)",
    "E2": "Gyroscope rate on a turntable (Wii, Move, smartphone)",
    "E3": "Static orientation accuracy on a goniometer (Table 1, Fig. 4)",
    "E4": "Roll filter comparison: acc&mag, gyro, complementary, Kalman (Fig. 5)",
    "E5": "Shoulder abduction range of motion, two-segment model (Fig. 6)",
    "E6": "Smartphone elbow extension (Fig. 7)",
    "E7": "Nine-hole peg test, wrist position (Fig. 8, Table 3)",
    "E8": "Bean bag test, hand transfer distance (Fig. 9, Table 4)",
    "E9": "Test-retest reliability, DTW then Pearson (Fig. 10)",
}
"""Experiment id -> title."""

EXPERIMENT_NOTEBOOKS: dict[str, str] = {
    "E1": "02_turntable_gyro",
    "E2": "02_turntable_gyro",
    "E3": "03_goniometer_accuracy",
    "E4": "04_roll_filter_comparison",
    "E5": "05_range_of_motion",
    "E6": "05_range_of_motion",
    "E7": "06_nine_hole_peg",
    "E8": "07_bean_bag",
    "E9": "08_test_retest",
}
"""Experiment id -> the notebook (``notebooks/<name>.ipynb``) that reproduces it."""

_TURNTABLE = "turntable DJ-2500SQ"
_E4_NOTE = (
    "error of the estimated change in roll over a 60 deg goniometer rotation; reference = the MTx's "
    "internal Kalman filter (MTx-ref)"
)

PAPER_RESULTS: tuple[PaperResult, ...] = (
    # E1 -- Sec. IV.A.2: five runs per speed, the MTx taken as the calibrated reference.
    PaperResult(
        "E1",
        "turntable_rate_33rpm",
        "mtx",
        3.488,
        0.012,
        "rad/s",
        "Sec. IV.A.2",
        f"mean +- SD of 5 runs, {_TURNTABLE} at 33.3 rpm (nominal 3.487 rad/s); within 0.1 % of nominal",
    ),
    PaperResult(
        "E1",
        "turntable_rate_45rpm",
        "mtx",
        4.716,
        0.014,
        "rad/s",
        "Sec. IV.A.2",
        f"mean +- SD of 5 runs, {_TURNTABLE} at 45 rpm (nominal 4.712 rad/s); within 0.1 % of nominal",
    ),
    # E2 -- Sec. IV.B: 45 rpm, 3 revolutions in about 4 s.
    PaperResult(
        "E2",
        "turntable_rate_45rpm",
        "wiimote",
        4.71,
        0.03,
        "rad/s",
        "Sec. IV.B",
        "45 rpm (4.712 rad/s), 3 revolutions in ~4 s; within 0.2 %; once-per-revolution noise seen",
    ),
    PaperResult(
        "E2",
        "turntable_rate_45rpm",
        "psmove",
        4.71,
        0.01,
        "rad/s",
        "Sec. IV.B",
        "45 rpm (4.712 rad/s), 3 revolutions in ~4 s; within 0.2 %",
    ),
    PaperResult(
        "E2",
        "turntable_rate_45rpm",
        "phone",
        4.71,
        0.01,
        "rad/s",
        "Sec. IV.B",
        "45 rpm (4.712 rad/s), 3 revolutions in ~4 s; within 0.2 %",
    ),
    # E3 -- Sec. IV.B, Table 1, Fig. 4: goniometer 0..80 deg (accuracy 0.25 deg), 9 orientations, 30 s each.
    PaperResult(
        "E3",
        "static_error_roll",
        "psmove",
        0.63,
        None,
        "deg",
        "Sec. IV.B, Table 1",
        "static roll error of the Move (acc&mag angles) on a goniometer, 0..80 deg",
    ),
    PaperResult(
        "E3",
        "static_error_pitch",
        "psmove",
        1.19,
        None,
        "deg",
        "Sec. IV.B, Table 1",
        "static pitch error of the Move (acc&mag angles) on a goniometer, 0..80 deg",
    ),
    PaperResult(
        "E3",
        "static_error_yaw",
        "psmove",
        2.35,
        None,
        "deg",
        "Sec. IV.B, Table 1",
        "static yaw error of the Move (tilt-compensated heading); cause left open by the paper",
    ),
    PaperResult(
        "E3",
        "static_error_roll",
        "mtx",
        0.5,
        None,
        "deg",
        "Sec. IV.B",
        "manufacturer's specification quoted by the paper, not a measurement",
    ),
    PaperResult(
        "E3",
        "static_error_pitch",
        "mtx",
        0.5,
        None,
        "deg",
        "Sec. IV.B",
        "manufacturer's specification quoted by the paper, not a measurement",
    ),
    PaperResult(
        "E3",
        "static_error_yaw",
        "mtx",
        1.0,
        None,
        "deg",
        "Sec. IV.B",
        "manufacturer's specification quoted by the paper, not a measurement",
    ),
    # E4 -- Sec. IV.C.1, Fig. 5 (b) MTx and (c) Move.
    PaperResult("E4", "roll_error_acc_mag", "mtx", 0.30, None, "deg", "Sec. IV.C.1, Fig. 5(b)", _E4_NOTE),
    PaperResult("E4", "roll_error_gyro", "mtx", 1.60, None, "deg", "Sec. IV.C.1, Fig. 5(b)", _E4_NOTE),
    PaperResult("E4", "roll_error_complementary", "mtx", 0.20, None, "deg", "Sec. IV.C.1, Fig. 5(b)", _E4_NOTE),
    PaperResult("E4", "roll_error_kalman", "mtx", 0.60, None, "deg", "Sec. IV.C.1, Fig. 5(b)", _E4_NOTE),
    PaperResult("E4", "roll_error_acc_mag", "psmove", 1.6, None, "deg", "Sec. IV.C.1, Fig. 5(c)", _E4_NOTE),
    PaperResult("E4", "roll_error_gyro", "psmove", 4.1, None, "deg", "Sec. IV.C.1, Fig. 5(c)", _E4_NOTE),
    PaperResult("E4", "roll_error_complementary", "psmove", 0.5, None, "deg", "Sec. IV.C.1, Fig. 5(c)", _E4_NOTE),
    PaperResult(
        "E4",
        "roll_error_kalman",
        "psmove",
        3.1,
        None,
        "deg",
        "Sec. IV.C.1, Fig. 5(c)",
        _E4_NOTE + "; the Kalman filter did worse than the complementary filter on the Move",
    ),
    # E5 -- Sec. IV.C.2, Fig. 6.
    PaperResult(
        "E5",
        "shoulder_abduction_rom_healthy",
        "mtx",
        140.0,
        None,
        "deg",
        "Sec. IV.C.2, Fig. 6(b)",
        "healthy volunteer, two-segment model in the trunk frame",
    ),
    PaperResult(
        "E5",
        "shoulder_abduction_rom_healthy",
        "psmove",
        138.0,
        None,
        "deg",
        "Sec. IV.C.2, Fig. 6(b)",
        "healthy volunteer; drift at the end attributed to the Move moving on the arm",
    ),
    PaperResult(
        "E5",
        "shoulder_abduction_rom_difference",
        "psmove",
        2.0,
        None,
        "deg",
        "Sec. IV.C.2, Fig. 6(b)",
        "derived from the paper's two numbers: |138 - 140| deg, the Move against the MTx on the same abduction",
    ),
    PaperResult(
        "E5",
        "shoulder_abduction_rom_patient",
        "mtx",
        30.0,
        None,
        "deg",
        "Sec. IV.C.2, Fig. 6(c)",
        "approximate ('approximately 30 deg'); patient with a different movement morphology; the text "
        "does not say which system, Fig. 6(c) shows both",
    ),
    # E6 -- Sec. IV.C.3, Fig. 7, Sec. V.D and the conclusion (Sec. VI).
    PaperResult(
        "E6",
        "elbow_extension_rom",
        "mtx",
        150.0,
        None,
        "deg",
        "Sec. IV.C.3, Fig. 7",
        "approximate range of the elbow extension, phone strapped to the forearm, upper arm still",
    ),
    PaperResult(
        "E6",
        "elbow_extension_rom_difference",
        "phone",
        5.0,
        None,
        "deg",
        "Sec. IV.C.3, Sec. V.D",
        "bound: the phone is 'within 5 deg' of the MTx over a 150 deg range of motion",
    ),
    PaperResult(
        "E6",
        "orientation_error_roll_pitch",
        "phone",
        1.0,
        None,
        "deg",
        "Sec. VI",
        "approximate ('within 1 degree'), preliminary conclusion for the phone",
    ),
    PaperResult(
        "E6",
        "orientation_error_yaw",
        "phone",
        2.0,
        None,
        "deg",
        "Sec. VI",
        "approximate ('within 2 deg'), preliminary conclusion for the phone",
    ),
    # E7 -- Sec. IV.D.1, Fig. 8, Table 3, Sec. V.C; peg spacing 3 cm (series 1-3, 4-6, 7-9).
    PaperResult(
        "E7",
        "baseline_wander",
        "mtx",
        1.0,
        None,
        "cm",
        "Sec. V.C, Fig. 8",
        "bound (+-), wrist z-position in the trunk frame during the nine-hole peg test",
    ),
    PaperResult(
        "E7",
        "baseline_wander",
        "psmove",
        2.0,
        None,
        "cm",
        "Sec. V.C, Fig. 8",
        "bound (+-), wrist z-position in the trunk frame; partially masks the 3 cm peg spacing",
    ),
    PaperResult(
        "E7",
        "position_error_over_10cm",
        "psmove",
        0.5,
        None,
        "cm",
        "Abstract, Sec. VI",
        "bound: position tracked 'to within 0.5 cm over a 10 cm movement'",
    ),
    # E8 -- Sec. IV.D.2, Fig. 9, Table 4.
    PaperResult(
        "E8",
        "bag_transfer_distance",
        "mtx",
        27.0,
        None,
        "cm",
        "Sec. IV.D.2, Fig. 9(c)",
        "approximate, z-movement of the wrist/hand per bag transfer, two-sensor model",
    ),
    PaperResult(
        "E8",
        "bag_transfer_distance",
        "psmove",
        26.0,
        None,
        "cm",
        "Sec. IV.D.2, Fig. 9(c)",
        "approximate, z-movement of the wrist/hand per bag transfer, two-sensor model",
    ),
    PaperResult(
        "E8",
        "bag_transfer_distance",
        "truth",
        30.0,
        None,
        "cm",
        "Table 4 caption",
        "expected distance of the test layout ('expected ~30cm')",
    ),
    PaperResult(
        "E8",
        "bag_transfer_difference",
        "psmove",
        2.0,
        None,
        "cm",
        "Sec. IV.D.2, Table 4",
        "bound: the distances estimated for each bag transfer agree 'within 2 cm' (MTx vs Move)",
    ),
    # E9 -- Sec. IV.E, Fig. 10.
    PaperResult(
        "E9",
        "test_retest_pearson_r",
        "psmove",
        0.997,
        None,
        "1",
        "Sec. IV.E, Fig. 10",
        "Pearson r after dynamic time warping of two shoulder abduction/adduction trials of a healthy "
        "volunteer, P < 0.001; the paper does not name the system, the low-cost one is assumed",
    ),
)
"""Every number of the paper's experiments, in the order of :data:`EXPERIMENTS`."""


class UnknownPaperResult(KeyError):
    """The paper reports no such number. A ``KeyError`` whose message prints without repr quotes."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


_BY_KEY: dict[tuple[str, str, str], PaperResult] = {r.key: r for r in PAPER_RESULTS}
if len(_BY_KEY) != len(PAPER_RESULTS):  # a duplicated key would silently hide a number
    raise RuntimeError("limbkit.paper: duplicate (experiment, metric, device) in PAPER_RESULTS")


def paper_results(experiment: str | None = None) -> tuple[PaperResult, ...]:
    """The paper's results, all of them or those of one experiment.

    Parameters
    ----------
    experiment : str, optional
        ``"E1"`` .. ``"E9"``.

    Raises
    ------
    UnknownPaperResult
        (a ``KeyError``) if ``experiment`` is not one of :data:`EXPERIMENTS`.
    """
    if experiment is None:
        return PAPER_RESULTS
    if experiment not in EXPERIMENTS:
        raise UnknownPaperResult(f"unknown experiment {experiment!r}; known: {', '.join(EXPERIMENTS)}")
    return tuple(r for r in PAPER_RESULTS if r.experiment == experiment)


def paper_value(experiment: str, metric: str, device: str) -> PaperResult:
    """The paper's result for ``(experiment, metric, device)``.

    Parameters
    ----------
    experiment : str
        ``"E1"`` .. ``"E9"``.
    metric : str
        e.g. ``"turntable_rate_45rpm"``.
    device : str
        e.g. ``"psmove"``.

    Returns
    -------
    PaperResult

    Raises
    ------
    UnknownPaperResult
        (a ``KeyError``) when the paper reports no such number; the message lists the known keys (those of
        the experiment when the experiment exists, otherwise the experiments).

    Examples
    --------
    >>> paper_value("E2", "turntable_rate_45rpm", "wiimote").sd
    0.03
    """
    try:
        return _BY_KEY[(experiment, metric, device)]
    except KeyError:
        pass
    if experiment in EXPERIMENTS:
        known = "; ".join(f"{r.metric}/{r.device}" for r in paper_results(experiment))
        message = (
            f"the paper reports no {metric!r} for device {device!r} in {experiment}; "
            f"known metric/device pairs in {experiment}: {known}"
        )
    else:
        message = f"unknown experiment {experiment!r}; known: {', '.join(EXPERIMENTS)}"
    raise UnknownPaperResult(message)
