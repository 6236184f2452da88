"""Cycle-to-cycle and trial-to-trial variability of the arm twin's repeated movements (SIMULATED data), and the
measurement on real data (WISE) its spreads come from.

The twin draws each cycle's peak and phase durations from the seed (:func:`limbkit.sim.arm.draw_cycles`) with the
spreads of :data:`limbkit.sim.arm.ABDUCTION_CYCLE_VARIATION` and :data:`~limbkit.sim.arm.ELBOW_CYCLE_VARIATION`.
:func:`wise_cycle_spreads` measures them on the real WISE recordings; the first test checks that the constants in
``limbkit/sim/arm.py`` are that measurement (so they are measured, not tuned), and prints it::

    .venv/bin/python -m pytest -p no:cacheprovider -q -s tests/sim/test_sim_arm_variability.py -k measured
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from limbkit import datasets, reliability, tasks
from limbkit.sim import arm

PHASES = ("up", "top", "down", "bottom")
WISE_MOVEMENTS = {"abduction": ("lbd", "rbd"), "elbow": ("lelb", "relb")}
"""The WISE trials of each twin movement: shoulder abduction, and elbow flexion with the upper arm by the side (the
``lelb1``/``relb1`` trials, with the shoulder abducted, are another posture and are not used), left and right."""


# ----------------------------------------------------------------------------------------------------------------
# The measurement on WISE
# ----------------------------------------------------------------------------------------------------------------


def _crossing(t, y, level, lo, hi, rising):
    """The first time in samples ``lo..hi`` at which ``y`` crosses ``level`` (linear interpolation), or NaN."""
    for n in range(lo, hi):
        a, b = y[n], y[n + 1]
        if (a < level <= b) if rising else (a > level >= b):
            return t[n] + (level - a) / (b - a) * (t[n + 1] - t[n])
    return math.nan


def repetition_phases(time_s, angle_deg, repetitions, count):
    """Peak and phase durations (s) of the first ``count`` repetitions of a joint angle.

    Levels are 10 % and 90 % of each repetition's rise (from its start trough to its peak) and fall (peak to end
    trough): ``up`` 10 -> 90 % rising, ``top`` the time above 90 % (rising 90 % to falling 90 %), ``down`` 90 -> 10 %
    falling, ``bottom`` the time below 10 % between the falling crossing of a repetition and the rising one of the
    next (NaN for the last). The peak is the largest sample in the repetition. Crossings are interpolated linearly.
    """
    t, y = np.asarray(time_s, float), np.asarray(angle_deg, float)
    rows = []
    for j in range(count):
        s, e = int(repetitions.start_index[j]), int(repetitions.end_index[j])
        p = s + int(np.argmax(y[s : e + 1]))
        peak = y[p]
        rise, fall = peak - y[s], peak - y[e]
        rows.append(
            [
                peak,
                _crossing(t, y, y[s] + 0.1 * rise, s, p, True),
                _crossing(t, y, y[s] + 0.9 * rise, s, p, True),
                _crossing(t, y, y[e] + 0.9 * fall, p, e, False),
                _crossing(t, y, y[e] + 0.1 * fall, p, e, False),
            ]
        )
    peak, up10, up90, down90, down10 = np.array(rows).T
    bottom = np.append(up10[1:] - down10[:-1], math.nan)
    return {"peak": peak, "up": up90 - up10, "top": down90 - up90, "down": down10 - down90, "bottom": bottom}


def _covariance(a, b):
    ok = np.isfinite(a) & np.isfinite(b)
    return float(np.cov(a[ok], b[ok])[0, 1]) if ok.sum() >= 3 else math.nan


def _median_sd(per_subject, key):
    """Median over the subjects of the square root of each subject's ``key`` (a variance; negative ones count 0)."""
    return float(np.median([math.sqrt(max(s[key], 0.0)) for s in per_subject]))


def wise_cycle_spreads(root) -> dict:
    """Within-trial spreads of repeated shoulder abductions and elbow flexions of the WISE subjects.

    For each subject with a ``<subject>_true.txt`` table, each trial of :data:`WISE_MOVEMENTS` and the repetitions
    that table lists (its first seven): the peaks are the table's (Kinect and IMU, the authors' smoothed angles);
    the phase durations are measured (:func:`repetition_phases`) on each system's raw angle in the repetitions
    limbkit's segmentation finds (:func:`limbkit.tasks.wise_repetition_peaks`, the authors' protocol, which
    reproduces every tabulated peak). The spread of the movement itself is the part both systems see: the
    square root of the within-trial covariance of the Kinect and the IMU values (each system's own error, being
    independent of the other's, drops out), pooled over a subject's trials (mean covariance), then the median over
    subjects. Durations are relative: the covariance of the two systems' durations over the product of their
    means, i.e. a coefficient of variation. Each system's own spread (its within-trial SD, pooled the same way) is
    returned beside it (``*_kinect``, ``*_imu``): the movement's spread plus that system's error.

    Returns
    -------
    dict
        Movement (``abduction``, ``elbow``) -> ``subjects`` (N), ``peak_sd_deg``, ``peak_sd_deg_kinect``,
        ``peak_sd_deg_imu``, ``peak_median_deg`` (median over subjects of the mean tabulated peak, both systems),
        ``<phase>_cv``, ``<phase>_cv_kinect``, ``<phase>_cv_imu`` and ``<phase>_mean_s`` (median over subjects of
        the mean duration, Kinect) for the phases ``up top down bottom``.
    """
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", datasets.DatasetCopyWarning)
        trials = datasets.wise_trials(root)
        tables = datasets.wise_peak_tables(root, trials)
    path_of = {(r.subject, r.exercise): r.path for r in trials.itertuples()}
    out = {}
    for movement, exercises in WISE_MOVEMENTS.items():
        per_subject = []
        for subject, table in sorted(tables.items()):
            values: dict[str, list] = {}
            for exercise in exercises:
                rows = table[table["exercise"] == exercise]
                if rows.empty or (subject, exercise) not in path_of:
                    continue
                stem = datasets.WISE_EXERCISES[exercise][0]
                joint = stem.split("_", 1)[1]
                samples, _ = datasets.load_wise_trial(path_of[(subject, exercise)])
                t = samples.index.to_numpy()
                raw = {system: samples[f"{system}_{stem}"].to_numpy() for system in ("kinect", "imu")}
                found = tasks.wise_repetition_peaks(t, raw["kinect"], raw["imu"], joint=joint)
                # The samples the segmentation kept (the same rule), unsmoothed.
                keep = (
                    (np.arange(len(t)) >= tasks.wise_start_index(t))
                    & np.isfinite(raw["kinect"])
                    & np.isfinite(raw["imu"])
                )
                if joint == "elbow_flexion":
                    keep &= (raw["kinect"] < tasks.WISE_ELBOW_VALID_BELOW_DEG) & (
                        raw["imu"] < tasks.WISE_ELBOW_VALID_BELOW_DEG
                    )
                count = int(rows["repetition"].max())
                phases = {
                    system: repetition_phases(t[keep], raw[system][keep], found.repetitions, count) for system in raw
                }
                kinect, imu = rows["kinect_peak_deg"].to_numpy(), rows["imu_peak_deg"].to_numpy()
                values.setdefault("peak_cov", []).append(_covariance(kinect, imu))
                values.setdefault("peak_var_kinect", []).append(np.var(kinect, ddof=1))
                values.setdefault("peak_var_imu", []).append(np.var(imu, ddof=1))
                values.setdefault("peak_mean", []).append(0.5 * (kinect.mean() + imu.mean()))
                for phase in PHASES:
                    a, b = phases["kinect"][phase], phases["imu"][phase]
                    ma, mb = np.nanmean(a), np.nanmean(b)
                    values.setdefault(f"{phase}_cov", []).append(_covariance(a, b) / (ma * mb))
                    values.setdefault(f"{phase}_var_kinect", []).append(np.nanvar(a, ddof=1) / ma**2)
                    values.setdefault(f"{phase}_var_imu", []).append(np.nanvar(b, ddof=1) / mb**2)
                    values.setdefault(f"{phase}_mean", []).append(ma)
            if values:
                per_subject.append({k: float(np.mean(v)) for k, v in values.items()})

        result = {
            "subjects": len(per_subject),
            "peak_sd_deg": _median_sd(per_subject, "peak_cov"),
            "peak_sd_deg_kinect": _median_sd(per_subject, "peak_var_kinect"),
            "peak_sd_deg_imu": _median_sd(per_subject, "peak_var_imu"),
            "peak_median_deg": float(np.median([s["peak_mean"] for s in per_subject])),
        }
        for phase in PHASES:
            result[f"{phase}_cv"] = _median_sd(per_subject, f"{phase}_cov")
            result[f"{phase}_cv_kinect"] = _median_sd(per_subject, f"{phase}_var_kinect")
            result[f"{phase}_cv_imu"] = _median_sd(per_subject, f"{phase}_var_imu")
            result[f"{phase}_mean_s"] = float(np.median([s[f"{phase}_mean"] for s in per_subject]))
        out[movement] = result
    return out


def test_the_twins_spreads_are_the_ones_measured_on_wise():
    root = datasets.pytest_skip_if_missing("wise")
    measured = wise_cycle_spreads(root)
    for movement, variation in (("abduction", arm.ABDUCTION_CYCLE_VARIATION), ("elbow", arm.ELBOW_CYCLE_VARIATION)):
        m = measured[movement]
        print(f"\n{movement}: " + ", ".join(f"{k} {v:.4g}" for k, v in m.items()))
        assert m["subjects"] == variation.subjects == 9
        # The constants are the measurement, rounded to 3 significant digits.
        assert variation.peak_sd_deg == pytest.approx(m["peak_sd_deg"], rel=5e-3)
        assert variation.reference_peak_deg == pytest.approx(m["peak_median_deg"], rel=5e-3)
        for phase in PHASES:
            assert getattr(variation, f"{phase}_cv") == pytest.approx(m[f"{phase}_cv"], rel=5e-3), phase
            # Each system alone sees at least about as much (its own error adds to the movement's spread).
            assert min(m[f"{phase}_cv_kinect"], m[f"{phase}_cv_imu"]) > 0.7 * m[f"{phase}_cv"], phase
        assert min(m["peak_sd_deg_kinect"], m["peak_sd_deg_imu"]) > m["peak_sd_deg"]
        # The source string quotes the numbers it stands for.
        assert f"{variation.peak_sd_deg:g} deg" in variation.source and "9 subjects" in variation.source


def test_phase_durations_of_a_sampled_minimum_jerk_cycle():
    # A cycle of known phases sampled at WISE's 3.6 Hz: the crossings find them (10-90 % of a minimum-jerk
    # movement of duration D take 0.5068 D).
    from limbkit.sim.motion import minimum_jerk

    def blend(x):
        return minimum_jerk(np.clip(x, 0.0, 1.0))[0]

    t = np.arange(0.0, 30.0, 1 / 3.6)
    y = np.zeros_like(t)
    for start in (2.0, 12.0):
        y += 150 * blend((t - start) / 3.0) - 150 * blend((t - start - 4.0) / 2.0)
    found = tasks.segment_repetitions(y, min_peak_deg=80.0, min_prominence_deg=50.0)
    phases = repetition_phases(t, y, found, 2)
    tau10 = 0.2466  # s(0.2466) = 0.1 for the minimum-jerk blend
    # Linear interpolation between samples 0.28 s apart: within 0.06 s.
    assert phases["up"] == pytest.approx(3.0 * (1 - 2 * tau10), abs=0.06)
    assert phases["down"] == pytest.approx(2.0 * (1 - 2 * tau10), abs=0.06)
    assert phases["top"] == pytest.approx(4.0 - 3.0 * (1 - tau10) + 2.0 * tau10, abs=0.06)
    assert phases["bottom"][0] == pytest.approx(12.0 + 3.0 * tau10 - (6.0 + 2.0 * (1 - tau10)), abs=0.06)
    assert np.isnan(phases["bottom"][1])
    assert phases["peak"] == pytest.approx(150.0, abs=0.1)


# ----------------------------------------------------------------------------------------------------------------
# The twin's plans
# ----------------------------------------------------------------------------------------------------------------


def _elevation_deg(plan, fs_hz=100.0):
    t = np.arange(0.0, plan.duration_s, 1.0 / fs_hz)
    return t, np.degrees(plan.evaluate(t).q[:, 1])


def _moving(plan, fs_hz=100.0):
    """The elevation from the end of the first rest to the end of the last movement (as notebook 08 cuts it)."""
    t, elevation = _elevation_deg(plan, fs_hz)
    end = max(s.start_s + s.duration_s for s in plan._subs)
    inside = (t >= arm.REST_S) & (t <= end)
    return elevation[inside]


def _retest_r(seed):
    """Pearson r after DTW of the truth elevation of the two healthy trials at 100 Hz (the MTx rate)."""
    first = _moving(arm.arm_protocol("abductionHealthy", 1).plan(seed))
    second = _moving(arm.arm_protocol("abductionHealthy", 2).plan(seed))
    return reliability.dtw_pearson(first, second).after.r


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_two_healthy_trials_differ_after_time_warping(seed):
    r = _retest_r(seed)
    # Warping no longer makes the truth of the two trials identical (it did: r = 1 by construction) ...
    assert r < 0.9999, r
    # ... but they remain two trials of the same movement.
    assert r > 0.99, r


def test_time_warping_equalises_only_the_nominal_trials():
    # The nominal plans (no variation) differ only in timing: warping makes them equal but for the sampling.
    nominal = reliability.dtw_pearson(_moving(arm.abduction_healthy_plan(1)), _moving(arm.abduction_healthy_plan(2)))
    floor = 1.0 - nominal.after.r
    assert floor < 1e-5
    # Every seed's trials stay further from r = 1 than that. Where both runs happen to draw close peaks the two
    # come near (of seeds 0-7, seeds 5 and 6 give r = 0.99998), still 4 times further from 1 than the floor.
    distances = np.array([1.0 - _retest_r(seed) for seed in range(8)])
    assert np.all(distances > 3.0 * floor), distances
    assert np.median(distances) > 1e-4, distances


def _cycle_peaks(plan, low_deg):
    """The peak of each cycle (between the crossings of ``low_deg``) of a plan's elevation or elbow flexion."""
    t = np.arange(0.0, plan.duration_s, 0.01)
    q = np.degrees(plan.evaluate(t).q)
    angle = q[:, 3] if np.ptp(q[:, 1]) < 1e-9 else q[:, 1]
    above = angle > low_deg
    edges = np.flatnonzero(np.diff(above.astype(int)))
    return np.array([angle[a : b + 1].max() for a, b in zip(edges[::2], edges[1::2], strict=False)])


def test_every_cycle_peak_is_drawn_with_the_measured_spread():
    seeds = range(40)
    cases = (
        ("abductionHealthy", 1, arm.ABDUCTION_HEALTHY_DEG, arm.ABDUCTION_CYCLE_VARIATION),
        ("elbowExtension", None, arm.ELBOW_FLEXION_DEG, arm.ELBOW_CYCLE_VARIATION),
    )
    for task, run, nominal, variation in cases:
        protocol = arm.arm_protocol(task, run)
        peaks = np.array([_cycle_peaks(protocol.plan(seed), 10.0) for seed in seeds])
        assert peaks.shape == (len(seeds), 2)
        assert not np.any(peaks[:, 0] == peaks[:, 1])  # no two cycles alike
        # The cycles' spread about the nominal is the measured one (80 draws: within about 25 %).
        spread = np.sqrt(np.mean((peaks - nominal) ** 2))
        assert 0.75 * variation.peak_sd_deg < spread < 1.25 * variation.peak_sd_deg, (task, spread)
        assert abs(peaks.mean() - nominal) < 1.5 * variation.peak_sd_deg / math.sqrt(peaks.size) * 3
        # Truncated at 3 sigma.
        assert np.all(np.abs(peaks - nominal) <= arm.CYCLE_DRAW_TRUNCATION_SD * variation.peak_sd_deg + 1e-9)


def test_phase_durations_are_drawn_with_the_measured_relative_spread():
    variation = arm.ABDUCTION_CYCLE_VARIATION
    nominal = arm.ABDUCTION_TIMING_S[1]
    draws = [
        arm.draw_cycles(variation, arm.ABDUCTION_HEALTHY_DEG, nominal, 2, arm.plan_rng(seed, "x", 1))
        for seed in range(200)
    ]
    for phase in PHASES:
        ratio = np.array([[c[f"{phase}_s"] / nominal[phase] for c in d] for d in draws])
        assert np.std(ratio) == pytest.approx(getattr(variation, f"{phase}_cv"), rel=0.15), phase
        assert np.all(ratio > 0)
    assert (
        arm.draw_cycles(variation, 140.0, nominal, 2, None)
        == [{"peak_deg": 140.0, **{f"{p}_s": nominal[p] for p in PHASES}}] * 2
    )


def test_seed_0_is_a_sensible_tour_dataset():
    healthy = [_cycle_peaks(arm.arm_protocol("abductionHealthy", run).plan(0), 10.0) for run in (1, 2)]
    elbow = _cycle_peaks(arm.arm_protocol("elbowExtension").plan(0), 10.0)
    patient = _cycle_peaks(arm.arm_protocol("abductionPatient").plan(0), 5.0)
    print(f"\nseed 0 peaks: healthy run 1 {healthy[0]}, run 2 {healthy[1]}, elbow {elbow}, patient {patient}")
    # The draws of seed 0 (not chosen: the first of the plan's stream): within the healthy range of abduction
    # and elbow flexion, the patient's restricted.
    assert np.all((healthy[0] > 130.0) & (healthy[0] < 150.0)) and np.all((healthy[1] > 130.0) & (healthy[1] < 150.0))
    assert np.all((elbow > 145.0) & (elbow < 155.0))
    assert np.all(np.abs(patient - 29.0) < 2.0)
    assert len({*healthy[0], *healthy[1]}) == 4 and len(set(elbow)) == 2 and len(set(patient)) == 2
    # The nominal duration stays (the final rest takes up the difference) unless the cycles run over.
    for task, run, seconds in (
        ("abductionHealthy", 1, 26.0),
        ("abductionHealthy", 2, 27.0),
        ("elbowExtension", None, 26.0),
        ("abductionPatient", None, None),
    ):
        protocol = arm.arm_protocol(task, run)
        assert protocol.plan(None).duration_s == (seconds or protocol.plan(None).duration_s)
        print(f"{task} run {run}: {protocol.plan(0).duration_s:g} s (nominal {protocol.plan(None).duration_s:g} s)")


def test_the_plan_is_the_seeds_and_only_the_seeds():
    for task, run in (
        ("abductionHealthy", 1),
        ("abductionHealthy", 2),
        ("abductionPatient", None),
        ("elbowExtension", None),
    ):
        protocol = arm.arm_protocol(task, run)
        a, b, c = protocol.plan(3), protocol.plan(3), protocol.plan(4)
        t = np.arange(0.0, min(a.duration_s, c.duration_s), 0.05)
        assert np.array_equal(a.evaluate(t).q, b.evaluate(t).q) and a.phases() == b.phases()
        assert not np.array_equal(a.evaluate(t).q, c.evaluate(t).q), task
        # It rests in the reference pose first and last, for at least REST_S, and ends on a whole second.
        assert a.phases()[0].label == "rest" and a.phases()[0].duration_s == arm.REST_S
        assert a.phases()[-1].label == "rest" and a.phases()[-1].duration_s >= arm.REST_S - 1e-9
        assert a.duration_s == math.ceil(a.duration_s) and a.duration_s >= protocol.plan(None).duration_s
    # The two runs of the healthy abduction draw their cycles independently.
    one, two = (arm.arm_protocol("abductionHealthy", run).plan(0) for run in (1, 2))
    assert one.variation["cycles"] != two.variation["cycles"]
    # The table tasks do not vary (not measured).
    peg = arm.arm_protocol("ninePeg")
    t = np.arange(0.0, peg.plan(1).duration_s, 0.05)
    assert np.array_equal(peg.plan(1).evaluate(t).q, peg.plan(2).evaluate(t).q) and peg.plan(1).variation is None


def test_a_twin_plays_the_sessions_plan_for_the_same_seed():
    from limbkit.devices.twins.source import PREROLL_S, arm_playback

    seed = 5
    protocol = arm.arm_protocol("abductionHealthy", 2)
    plan = protocol.plan(seed)
    playback = arm_playback("mtx", "abductionHealthy", "upperarm", seed, 2)
    assert playback.task_duration_s == plan.duration_s
    t = np.arange(0.0, plan.duration_s, 0.1)
    assert np.array_equal(playback.truth(t).joints, arm.arm_motion(plan, t).joints.q)
    # The session's own truth recording is driven by the same plan: its elevation agrees at the samples.
    state = arm.session_motion(protocol, seed)
    assert np.array_equal(state.motion.joints.q, arm.arm_motion(plan, state.motion.joints.time_s).joints.q)
    assert PREROLL_S > 0
