"""The arm tasks' joint plans: abduction (healthy and patient), elbow extension, nine-hole peg, bean bag.

In the cyclic tasks each cycle's peak and phase durations are drawn from the seed (:func:`draw_cycles`,
:func:`plan_rng`) with cycle-to-cycle spreads measured on WISE; ``seed=None`` gives the nominal plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.sim import sensors
from limbkit.sim.arm.anthropometry import (
    BAG_COUNT,
    BAG_END_T_M,
    BAG_SPREAD_M,
    BAG_START_T_M,
    LIFT_M,
    PEG_BOARD_FIRST_HOLE_T_M,
    PEG_BOWL_RADIUS_M,
    PEG_BOWL_T_M,
    PEG_SPACING_M,
    PRONATION_AT_TABLE_DEG,
    TABLE_EDGE_VIA_T_M,
    TABLE_Z_M,
    WRIST_ABOVE_TABLE_M,
)
from limbkit.sim.arm.geometry import ArmGeometry, hanging_posture, nearest_branch, segment_rotations, wrist_posture
from limbkit.sim.arm.joint_plans import JointPlan, JointState

REST_S = 5.0
"""Rest in the reference pose before and after each task (the paper asks subjects to stay still)."""


ABDUCTION_HEALTHY_DEG = 140.0
"""Paper E5: the healthy volunteer's ROM, 140 deg (MTx): the nominal peak of every healthy abduction cycle."""


ABDUCTION_TIMING_S = {
    1: {"up": 3.0, "top": 1.0, "down": 3.0, "bottom": 1.5},
    2: {"up": 2.4, "top": 1.6, "down": 3.6, "bottom": 1.0},
}
"""Nominal timing of the two healthy trials (different on purpose: test-retest needs time warping, paper E9); each
cycle's durations are drawn around it (:data:`ABDUCTION_CYCLE_VARIATION`)."""


ABDUCTION_CYCLES = 2


PATIENT_PLANE_DEG = 20.0
"""The patient abducts slightly in front of the frontal plane (the twin's choice)."""


PATIENT_UP_SUBMOVEMENTS = ((12.0, 1.2, 0.0), (9.0, 1.0, 0.3), (-3.0, 0.5, 0.1), (11.0, 1.1, 0.2))
"""(elevation change deg, duration s, overlap with the previous s): a restricted abduction to 29 deg in pieces,
with a small reversal (the twin's choice, after the segmented movements of patients in Rohrer et al. 2002)."""


PATIENT_DOWN_SUBMOVEMENTS = ((-17.0, 1.3, 0.0), (-12.0, 1.2, 0.3))


PATIENT_HOLD_S = 1.5
"""The patient's holds, abducted and between the two cycles (nominal)."""


PATIENT_ELBOW_FLEXION_DEG = 25.0
"""The patient's elbow flexes with the abduction (flexor synergy after stroke; the twin's amount)."""


ELBOW_FLEXION_DEG = 150.0
"""Paper E6: elbow extension through 150 deg: the nominal peak of every elbow cycle."""


ELBOW_TIMING_S = {"flex": 3.0, "top": 1.0, "extend": 3.0, "bottom": 1.5}


ELBOW_CYCLES = 2


# Cycle-to-cycle variability of a person's repetitions, measured on WISE (tests/sim/test_sim_arm_variability.py,
# wise_cycle_spreads, recomputes every number and checks these constants against it).
_S_WISE_METHOD = (
    "on the 7 tabulated repetitions of each trial (<subject>_true.txt); the spread of the movement itself is the "
    "part both systems see: sqrt of the within-trial covariance of the Kinect and IMU values, pooled over the "
    "subject's left and right trials, median over subjects. Durations are coefficients of variation (covariance "
    "over the product of the means), of the 10-90 % rise time (up), time above 90 % (top), 90-10 % fall time "
    "(down) and time below 10 % before the next repetition (bottom), measured on the raw 3.6 Hz angles (linear "
    "interpolation; 3.6 Hz sampling with 1 deg noise alone gives 0.03 s on a minimum-jerk rise of 1.5 s). WISE "
    "subjects repeat at a steady pace (a repetition every 5.9 s), so a self-paced person may vary more in time"
)


_S_WISE_ABDUCTION = (
    "measured on WISE (rashwinr/WISE 535a8ad, shoulder abduction trials lbd and rbd): median over 9 subjects of "
    "the within-trial SD of the repetition peaks, 3.46 deg (each system alone: Kinect 4.51, IMU 4.12 deg, the "
    "movement's spread plus the system's error), around a median peak of 173 deg; of the durations (CV) up 0.0911, "
    "top 0.109, down 0.125, bottom 0.108 (Kinect alone 0.102 / 0.126 / 0.125 / 0.109, mean durations 1.44 / 0.92 / "
    "1.49 / 2.09 s); " + _S_WISE_METHOD
)


_S_WISE_ELBOW = (
    "measured on WISE (rashwinr/WISE 535a8ad, elbow flexion with the upper arm by the side, lelb and relb): median "
    "over 9 subjects of the within-trial SD of the repetition peaks, 1.79 deg (each system alone: Kinect 2.75, IMU "
    "2.57 deg), around a median peak of 136 deg; of the durations (CV) up 0.141, top 0.155, down 0.112, bottom "
    "0.130 (Kinect alone 0.143 / 0.177 / 0.111 / 0.139, mean durations 1.32 / 1.05 / 1.13 / 2.45 s); " + _S_WISE_METHOD
)


_S_PATIENT = (
    "[stand-in: no patient data] the healthy abduction's spreads measured on WISE (ABDUCTION_CYCLE_VARIATION), the "
    "peak's SD scaled to the patient's 29 deg as a fraction of the healthy median peak (3.46 deg x 29 / 173); a "
    "patient after stroke is likely more variable"
)


@dataclass(frozen=True)
class CycleVariation:
    """Cycle-to-cycle spreads (1 sigma) of a repeated joint movement, with where they come from.

    Attributes
    ----------
    peak_sd_deg : float
        SD of a cycle's peak angle, deg (absolute: drawn as ``nominal + peak_sd_deg * z``).
    up_cv, top_cv, down_cv, bottom_cv : float
        Relative SDs (coefficients of variation) of the movement up (abduction, flexion), the hold at the top, the
        movement down and the hold at the bottom before the next cycle: a duration is drawn as
        ``nominal * (1 + cv * z)`` (timing variability grows with the interval timed).
    reference_peak_deg : float
        The typical peak the spreads were measured around (median over subjects).
    subjects : int
        Number of subjects of the measurement (0 for a stand-in).
    source : str
        Where the numbers come from.
    """

    peak_sd_deg: float
    up_cv: float
    top_cv: float
    down_cv: float
    bottom_cv: float
    reference_peak_deg: float
    subjects: int
    source: str

    def spreads(self) -> dict:
        """The spreads alone (for the truth sidecar)."""
        return {
            "peak_sd_deg": self.peak_sd_deg,
            "up_cv": self.up_cv,
            "top_cv": self.top_cv,
            "down_cv": self.down_cv,
            "bottom_cv": self.bottom_cv,
        }


ABDUCTION_CYCLE_VARIATION = CycleVariation(
    peak_sd_deg=3.46,
    up_cv=0.0911,
    top_cv=0.109,
    down_cv=0.125,
    bottom_cv=0.108,
    reference_peak_deg=173.0,
    subjects=9,
    source=_S_WISE_ABDUCTION,
)
"""Healthy shoulder abduction: every cycle of both ``abductionHealthy`` runs."""


ELBOW_CYCLE_VARIATION = CycleVariation(
    peak_sd_deg=1.79,
    up_cv=0.141,
    top_cv=0.155,
    down_cv=0.112,
    bottom_cv=0.130,
    reference_peak_deg=136.0,
    subjects=9,
    source=_S_WISE_ELBOW,
)
"""Elbow flexion and extension with the upper arm still: every cycle of ``elbowExtension``."""


_PATIENT_PEAK_DEG = sum(step for step, _, _ in PATIENT_UP_SUBMOVEMENTS)


PATIENT_CYCLE_VARIATION = CycleVariation(
    peak_sd_deg=(
        ABDUCTION_CYCLE_VARIATION.peak_sd_deg * _PATIENT_PEAK_DEG / ABDUCTION_CYCLE_VARIATION.reference_peak_deg
    ),
    up_cv=ABDUCTION_CYCLE_VARIATION.up_cv,
    top_cv=ABDUCTION_CYCLE_VARIATION.top_cv,
    down_cv=ABDUCTION_CYCLE_VARIATION.down_cv,
    bottom_cv=ABDUCTION_CYCLE_VARIATION.bottom_cv,
    reference_peak_deg=_PATIENT_PEAK_DEG,
    subjects=0,
    source=_S_PATIENT,
)
"""The patient's restricted abduction (``abductionPatient``): a stand-in."""


CYCLE_DRAW_TRUNCATION_SD = 3.0
"""The cycle draws are standard normal, truncated at 3 sigma (so every drawn duration stays positive)."""


CYCLE_PHASES = ("up", "top", "down", "bottom")


def plan_rng(seed: int, task: str, run: int | None = None) -> np.random.Generator:
    """The random stream of a task's plan under ``seed`` (keyed by task and run, like every other arm draw)."""
    return sensors.random_stream(seed, "plan", task, run or 0)


def draw_cycles(
    variation: CycleVariation, peak_deg: float, timing: dict, cycles: int, rng: np.random.Generator | None
) -> list[dict]:
    """Each cycle's peak and phase durations, drawn around the nominal ones (nominal when ``rng`` is None).

    Parameters
    ----------
    variation : CycleVariation
        The spreads.
    peak_deg : float
        Nominal peak.
    timing : dict
        Nominal durations (s) ``up``, ``top``, ``down``, ``bottom``.
    cycles : int
    rng : numpy.random.Generator or None
        One ``(cycles, 5)`` draw of standard normals (peak, up, top, down, bottom per cycle), truncated at
        :data:`CYCLE_DRAW_TRUNCATION_SD`.

    Returns
    -------
    list of dict
        Per cycle ``peak_deg``, ``up_s``, ``top_s``, ``down_s``, ``bottom_s`` (the hold after the cycle, before the
        next one; the last cycle's is drawn but not used).
    """
    z = (
        np.zeros((cycles, 5))
        if rng is None
        else np.clip(rng.standard_normal((cycles, 5)), -CYCLE_DRAW_TRUNCATION_SD, CYCLE_DRAW_TRUNCATION_SD)
    )
    cvs = [getattr(variation, f"{phase}_cv") for phase in CYCLE_PHASES]
    out = []
    for row in z:
        cycle = {"peak_deg": float(peak_deg + variation.peak_sd_deg * row[0])}
        for k, phase in enumerate(CYCLE_PHASES):
            cycle[f"{phase}_s"] = float(timing[phase] * (1.0 + cvs[k] * row[k + 1]))
        out.append(cycle)
    return out


def _variation_record(variation: CycleVariation, cycles: list[dict], task: str, run: int | None) -> dict:
    return {
        "cycles": cycles,
        "spreads": variation.spreads(),
        "truncation_sd": CYCLE_DRAW_TRUNCATION_SD,
        "cycles_are": "per cycle: peak (deg), durations (s) of the movement up, the hold at the top, the movement "
        "down and the hold before the next cycle (the last cycle's bottom_s is drawn, not used)",
        "source": variation.source,
        "drawn_from": f"limbkit.sim.arm.plan_rng(seed, {task!r}, {run!r}) (limbkit.sim.sensors.random_stream)",
    }


def _finish(plan: JointPlan, *, over_table_edge: bool = False, at_least_s: float = 0.0) -> JointPlan:
    """Return to the reference pose if needed (lifting the hand back over the table edge), rest, pad to whole
    seconds and to at least ``at_least_s`` (a varied plan lasts as long as its nominal one unless it runs over).
    """
    end = plan.posture
    reference = nearest_branch(hanging_posture(end[0]), end)
    if (
        np.max(np.abs(end[1:4] - reference[1:4])) > 1e-12
        or abs(end[4]) > 1e-12
        or abs(frames.wrap_angle(end[0] + end[2])) > 1e-12
    ):
        if over_table_edge:
            via = nearest_branch(wrist_posture(TABLE_EDGE_VIA_T_M, pronation_rad=0.5 * end[4]), end)
            plan.move_to(via, 1.0, "retract")
            reference = nearest_branch(hanging_posture(via[0]), via)
            plan.move_to(reference, 1.2, "retract", overlap_s=0.4)
        else:
            plan.move_to(reference, 2.0, "retract")
    plan.hold(REST_S, "rest")
    plan.hold_until(max(math.ceil(plan.duration_s - 1e-9), at_least_s), "rest")
    return plan


def abduction_healthy_plan(run: int, seed: int | None = None) -> JointPlan:
    """Two abduction/adduction cycles in the frontal plane to about 140 deg, elbow extended.

    Each cycle's peak and durations are drawn under ``seed`` around :data:`ABDUCTION_HEALTHY_DEG` and
    ``ABDUCTION_TIMING_S[run]`` (:data:`ABDUCTION_CYCLE_VARIATION`); ``seed=None``: the nominal cycles.
    """
    timing = ABDUCTION_TIMING_S[run]
    rng = None if seed is None else plan_rng(seed, "abductionHealthy", run)
    cycles = draw_cycles(ABDUCTION_CYCLE_VARIATION, ABDUCTION_HEALTHY_DEG, timing, ABDUCTION_CYCLES, rng)
    plan = JointPlan(hanging_posture(0.0))
    plan.hold(REST_S, "rest")
    for n, cycle in enumerate(cycles):
        plan.move_to([0.0, math.radians(cycle["peak_deg"]), 0.0, 0.0, 0.0], cycle["up_s"], "abduction")
        plan.hold(cycle["top_s"], "hold_abducted")
        plan.move_to(hanging_posture(0.0), cycle["down_s"], "adduction")
        if n < len(cycles) - 1:
            plan.hold(cycle["bottom_s"], "hold_adducted")
    nominal = 0.0 if seed is None else abduction_healthy_plan(run).duration_s
    plan = _finish(plan, at_least_s=nominal)
    if seed is not None:
        plan.variation = _variation_record(ABDUCTION_CYCLE_VARIATION, cycles, "abductionHealthy", run)
    return plan


def _span_s(submovements) -> float:
    """Start of the first to end of the last of chained submovements ``(step, duration, overlap)`` (each ends after
    the one before it, as the patient's do).
    """
    return sum(d for _, d, _ in submovements) - sum(o for _, _, o in submovements[1:])


PATIENT_TIMING_S = {
    "up": _span_s(PATIENT_UP_SUBMOVEMENTS),
    "top": PATIENT_HOLD_S,
    "down": _span_s(PATIENT_DOWN_SUBMOVEMENTS),
    "bottom": PATIENT_HOLD_S,
}
"""The patient's nominal cycle: up 3.2 s and down 2.2 s (the submovements' spans), holds 1.5 s."""


def abduction_patient_plan(seed: int | None = None) -> JointPlan:
    """Two restricted abductions to about 30 deg, in overlapping submovements, with elbow flexion synergy.

    Under ``seed`` each cycle's submovement amplitudes are scaled to its drawn peak, the durations and overlaps of
    its up and down submovements to its drawn up and down spans, its holds drawn (:data:`PATIENT_CYCLE_VARIATION`).
    """
    plane = math.radians(PATIENT_PLANE_DEG)
    rng = None if seed is None else plan_rng(seed, "abductionPatient", None)
    cycles = draw_cycles(PATIENT_CYCLE_VARIATION, _PATIENT_PEAK_DEG, PATIENT_TIMING_S, 2, rng)
    plan = JointPlan(hanging_posture(plane))
    plan.hold(REST_S, "rest")
    for n, cycle in enumerate(cycles):
        size = cycle["peak_deg"] / _PATIENT_PEAK_DEG
        pace = {phase: cycle[f"{phase}_s"] / PATIENT_TIMING_S[phase] for phase in ("up", "down")}
        elevation = 0.0
        for step, duration, overlap in PATIENT_UP_SUBMOVEMENTS:
            elevation += size * step
            flexion = math.radians(PATIENT_ELBOW_FLEXION_DEG) * elevation / _PATIENT_PEAK_DEG
            plan.move_to(
                [plane, math.radians(elevation), -plane, flexion, 0.0],
                pace["up"] * duration,
                "abduction",
                overlap_s=pace["up"] * overlap,
            )
        plan.hold(cycle["top_s"], "hold_abducted")
        for k, (step, duration, overlap) in enumerate(PATIENT_DOWN_SUBMOVEMENTS):
            last = k == len(PATIENT_DOWN_SUBMOVEMENTS) - 1
            elevation = 0.0 if last else elevation + size * step  # back to exactly the hanging arm
            flexion = math.radians(PATIENT_ELBOW_FLEXION_DEG) * max(elevation, 0.0) / _PATIENT_PEAK_DEG
            plan.move_to(
                [plane, math.radians(elevation), -plane, flexion, 0.0],
                pace["down"] * duration,
                "adduction",
                overlap_s=pace["down"] * overlap,
            )
        if n < len(cycles) - 1:
            plan.hold(cycle["bottom_s"], "hold_adducted")
    nominal = 0.0 if seed is None else abduction_patient_plan().duration_s
    plan = _finish(plan, at_least_s=nominal)
    if seed is not None:
        plan.variation = _variation_record(PATIENT_CYCLE_VARIATION, cycles, "abductionPatient", None)
    return plan


def elbow_extension_plan(seed: int | None = None) -> JointPlan:
    """Upper arm hanging still; the elbow flexes to about 150 deg and extends back, twice.

    Each cycle's peak and durations are drawn under ``seed`` around :data:`ELBOW_FLEXION_DEG` and
    :data:`ELBOW_TIMING_S` (:data:`ELBOW_CYCLE_VARIATION`); ``seed=None``: the nominal cycles.
    """
    timing = {
        "up": ELBOW_TIMING_S["flex"],
        "top": ELBOW_TIMING_S["top"],
        "down": ELBOW_TIMING_S["extend"],
        "bottom": ELBOW_TIMING_S["bottom"],
    }
    rng = None if seed is None else plan_rng(seed, "elbowExtension", None)
    cycles = draw_cycles(ELBOW_CYCLE_VARIATION, ELBOW_FLEXION_DEG, timing, ELBOW_CYCLES, rng)
    plan = JointPlan(hanging_posture(0.0))
    plan.hold(REST_S, "rest")
    for n, cycle in enumerate(cycles):
        plan.move_to([0.0, 0.0, 0.0, math.radians(cycle["peak_deg"]), 0.0], cycle["up_s"], "elbow_flexion")
        plan.hold(cycle["top_s"], "hold_flexed")
        plan.move_to(hanging_posture(0.0), cycle["down_s"], "elbow_extension")
        if n < len(cycles) - 1:
            plan.hold(cycle["bottom_s"], "hold_extended")
    nominal = 0.0 if seed is None else elbow_extension_plan().duration_s
    plan = _finish(plan, at_least_s=nominal)
    if seed is not None:
        plan.variation = _variation_record(ELBOW_CYCLE_VARIATION, cycles, "elbowExtension", None)
    return plan


def peg_holes_t_m() -> np.ndarray:
    """(9, 3) trunk-frame positions of the wrist above holes 1..9 (series 1-3, 4-6, 7-9 along -y)."""
    x0, y0 = PEG_BOARD_FIRST_HOLE_T_M
    z = TABLE_Z_M + WRIST_ABOVE_TABLE_M
    return np.array([[x0 + PEG_SPACING_M * (n // 3), y0 - PEG_SPACING_M * (n % 3), z] for n in range(9)])


def peg_pickups_t_m() -> np.ndarray:
    """(9, 3) wrist positions where pegs 1..9 are picked up: a golden-angle spiral within the bowl radius."""
    golden = math.pi * (3.0 - math.sqrt(5.0))
    z = TABLE_Z_M + WRIST_ABOVE_TABLE_M
    out = []
    for n in range(9):
        radius = PEG_BOWL_RADIUS_M * math.sqrt((n + 0.5) / 9.0)
        out.append(
            [PEG_BOWL_T_M[0] + radius * math.cos(n * golden), PEG_BOWL_T_M[1] + radius * math.sin(n * golden), z]
        )
    return np.array(out)


def bag_places_t_m() -> tuple[np.ndarray, np.ndarray]:
    """(BAG_COUNT, 3) wrist positions where bags are picked up and put down (a fixed pattern of offsets)."""
    z = TABLE_Z_M + WRIST_ABOVE_TABLE_M
    angles = np.arange(BAG_COUNT) * math.pi * (3.0 - math.sqrt(5.0))
    offsets = (
        BAG_SPREAD_M
        * np.column_stack([np.cos(angles), np.sin(angles)])
        * np.sqrt((np.arange(BAG_COUNT) + 0.5) / BAG_COUNT)[:, None]
    )
    start = np.column_stack([BAG_START_T_M[0] + offsets[:, 0], BAG_START_T_M[1] + offsets[:, 1], np.full(BAG_COUNT, z)])
    end = np.column_stack([BAG_END_T_M[0] - offsets[::-1, 1], BAG_END_T_M[1] + offsets[::-1, 0], np.full(BAG_COUNT, z)])
    return start, end


def _transfer(
    plan: JointPlan,
    target_t_m,
    label: str,
    *,
    duration_s: float,
    lift_m: float = LIFT_M,
    pieces: int = 2,
    overlap: float = 0.35,
) -> None:
    """Move the wrist to ``target_t_m`` over a lifted via point in ``pieces`` overlapping submovements."""
    start_posture = plan.posture
    geometry = ArmGeometry()
    start_wrist = _wrist_of(start_posture, geometry)
    target = np.asarray(target_t_m, dtype=float)
    piece_s = duration_s / (pieces - (pieces - 1) * overlap)
    previous = start_posture
    for k in range(1, pieces + 1):
        fraction = k / pieces
        point = start_wrist + fraction * (target - start_wrist)
        if k < pieces:
            point = point + np.array([0.0, 0.0, lift_m * 4.0 * fraction * (1.0 - fraction)])
        posture = nearest_branch(wrist_posture(point, geometry=geometry), previous)
        plan.move_to(posture, piece_s, label, overlap_s=0.0 if k == 1 else overlap * piece_s)
        previous = posture


def _wrist_of(posture: np.ndarray, geometry: ArmGeometry) -> np.ndarray:
    joints = JointState(np.zeros(1), posture[None, :], np.zeros((1, 5)), np.zeros((1, 5)))
    humerus, forearm = segment_rotations(joints)
    elbow = frames.rotate_to_global(humerus[0][0], [0.0, 0.0, -geometry.upper_arm_m])
    return elbow + frames.rotate_to_global(forearm[0][0], [0.0, 0.0, -geometry.forearm_m])


def _start_for(target_t_m) -> JointPlan:
    """A plan resting in the reference pose, written in the plane of elevation of the first table posture."""
    first = wrist_posture(TABLE_EDGE_VIA_T_M)
    return JointPlan(hanging_posture(first[0]))


def _reach(plan: JointPlan, target_t_m, label: str, duration_s: float) -> None:
    """From the hanging arm over the table edge to ``target_t_m``, in two overlapping submovements."""
    via = nearest_branch(
        wrist_posture(TABLE_EDGE_VIA_T_M, pronation_rad=0.5 * math.radians(PRONATION_AT_TABLE_DEG)), plan.posture
    )
    plan.move_to(via, 0.55 * duration_s, label)
    plan.move_to(nearest_branch(wrist_posture(target_t_m), via), 0.6 * duration_s, label, overlap_s=0.15 * duration_s)


def nine_peg_plan() -> JointPlan:
    """Nine-hole peg test: reach the bowl, then for each peg: grasp, transfer, place, return to the bowl."""
    holes, pickups = peg_holes_t_m(), peg_pickups_t_m()
    plan = _start_for(pickups[0])
    plan.hold(REST_S, "rest")
    _reach(plan, pickups[0], "reach", 1.8)
    for n in range(9):
        plan.hold(0.4, f"grasp_peg{n + 1}")
        _transfer(plan, holes[n], f"transfer_peg{n + 1}", duration_s=1.1)
        plan.hold(0.4, f"place_peg{n + 1}")
        if n < 8:
            _transfer(plan, pickups[n + 1], f"return_peg{n + 1}", duration_s=1.0)
    return _finish(plan, over_table_edge=True)


def bean_bag_plan() -> JointPlan:
    """Bean bag test: five bags carried 30 cm, slowly and in three pieces (a patient's transfer)."""
    starts, ends = bag_places_t_m()
    plan = _start_for(starts[0])
    plan.hold(REST_S, "rest")
    _reach(plan, starts[0], "reach", 2.0)
    for n in range(BAG_COUNT):
        plan.hold(0.8, f"grasp_bag{n + 1}")
        _transfer(plan, ends[n], f"transfer_bag{n + 1}", duration_s=2.2, lift_m=0.08, pieces=3, overlap=0.3)
        plan.hold(0.6, f"release_bag{n + 1}")
        if n < BAG_COUNT - 1:
            _transfer(plan, starts[n + 1], f"return_bag{n + 1}", duration_s=1.6, lift_m=0.04)
    return _finish(plan, over_table_edge=True)
