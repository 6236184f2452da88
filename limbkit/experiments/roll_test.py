"""The roll test (E4): one device's sensors over the goniometer's roll sweep with MTx-ref and the truth at its
sample times, the change in roll it is scored on, and the estimators and sensitivity inputs the notebook compares.
"""

from __future__ import annotations

import numpy as np

from limbkit import frames
from limbkit.analysis import unwrapped_roll_deg
from limbkit.calibration import rest_gyro_offset
from limbkit.orientation import ESTIMATORS, complementary_fast, kalman_fast
from limbkit.orientation.steady_state import steady_state_kalman_gain
from limbkit.sim.truth import device_truth


class RollTrial:
    """One device's sensors in the roll test, with MTx-ref and the truth at its sample times.

    Every roll series is taken relative to its mean over the initial rest (the samples before ``rest_end_s``):
    the paper scores the change in orientation.

    Parameters
    ----------
    unit : str
        The device's tracking system (``"psmove1"``).
    recording : Recording
        Its calibrated recording.
    reference_time_s, reference_roll_deg : array_like
        MTx-ref: the reference's sample times and its unwrapped roll (deg).
    truth : Recording
        The twin's truth recording of the session.
    rest_end_s : float
        End of the initial rest (device clock).
    every : int
        Keep every n-th sample (a lower output rate).
    """

    def __init__(self, unit, recording, *, reference_time_s, reference_roll_deg, truth, rest_end_s, every=1):
        keep = slice(None, None, every)
        self.unit, self.device = unit, unit.rstrip("0123456789")
        self.fs_hz = recording.fs_hz / every
        self.time = recording.time[keep]
        self.gyr, self.acc, self.mag = (recording.vectors(unit, kind)[keep] for kind in ("gyr", "acc", "mag"))
        self.rest = self.time < rest_end_s
        self.test = ~self.rest
        self.ref_change = self._change(np.interp(self.time, reference_time_s, reference_roll_deg))
        self.true_change = self._change(unwrapped_roll_deg(device_truth(truth, unit)["q_gs"])[keep])
        # the gyro offset of the day: the mean rate over the initial rest (paper eq. 20 on that one phase)
        self.rest_offset = rest_gyro_offset(self.gyr, self.time, rest_s=rest_end_s - self.time[0], acc=self.acc)
        self.rest_bias_rps = self.rest_offset.offset

    def _change(self, roll):
        return roll - roll[..., self.rest].mean(axis=-1, keepdims=True)

    def change(self, q) -> np.ndarray:
        """The change in roll (deg) of the orientations ``q`` (``(..., N, 4)``) from their mean over the rest."""
        return self._change(unwrapped_roll_deg(q))

    def error(self, q, against: str = "MTx-ref") -> np.ndarray:
        """The change in roll of ``q`` minus that of MTx-ref (or of the truth, ``against="truth"``), deg."""
        return self.change(q) - (self.ref_change if against == "MTx-ref" else self.true_change)

    def rms(self, q, against: str = "MTx-ref"):
        """RMS of :meth:`error` over the test (the samples after the initial rest), deg."""
        return np.sqrt(np.mean(self.error(q, against)[..., self.test] ** 2, axis=-1))


def run_estimators(trial: RollTrial, names, *, remove_rest_bias: bool = False) -> dict[str, np.ndarray]:
    """Each estimator of :data:`limbkit.orientation.ESTIMATORS` in ``names`` on the trial's sensors, with its
    defaults; ``remove_rest_bias`` subtracts the gyro offset of the day first.
    """
    gyr = trial.gyr - trial.rest_bias_rps if remove_rest_bias else trial.gyr
    return {name: ESTIMATORS[name](gyr, trial.acc, trial.mag, fs_hz=trial.fs_hz) for name in names}


def kalman_and_complementary(
    trial: RollTrial, *, gyr=None, mag=None, gyr_scale: float = 1.0, **kalman
) -> tuple[np.ndarray, np.ndarray]:
    """The Kalman filter (with ``kalman`` parameters, fed ``gyr_scale`` times the rate) and the complementary filter
    (defaults) on the trial's sensors, ``gyr`` or ``mag`` replacing the recorded ones when given.
    """
    gyr = trial.gyr if gyr is None else gyr
    mag = trial.mag if mag is None else mag
    q_kf = kalman_fast(gyr_scale * gyr, trial.acc, mag, fs_hz=trial.fs_hz, **kalman)
    q_cf = complementary_fast(gyr, trial.acc, mag, fs_hz=trial.fs_hz)
    return q_kf, q_cf


def lever_arm_specific_force(truth, trial: RollTrial, distance_m: float) -> np.ndarray:
    """Specific force (sensor frame, m/s^2) added by moving the trial's sensor ``distance_m`` further out along the
    arm (rig y): ``alpha x r + omega x (omega x r)`` from the truth's rig rate and angular acceleration.
    """
    mount = truth.meta["limbkit"]["mounts"][trial.unit]
    step = int(round(truth.fs_hz / trial.fs_hz))
    rate, angular_acc = truth.vectors("rig", "gyr")[::step], truth.vectors("rig", "angacc")[::step]
    arm = np.array([0.0, distance_m, 0.0])
    extra = np.cross(angular_acc, arm) + np.cross(rate, np.cross(rate, arm))
    return frames.rotate_to_sensor(np.asarray(mount["q_rig_sensor_wxyz"], float), extra)


def gain_sweep(trial: RollTrial, alphas, gyr_noise_rps, tilt_std_rad: float) -> dict[str, np.ndarray]:
    """The complementary filter over ``alphas`` and the Kalman filter over ``gyr_noise_rps`` (one batched call of
    each compiled kernel): ``{"cf": RMS per alpha, "kf": RMS per sigma_w, "kf_gain": its steady-state gain}``.
    """
    q_cf = complementary_fast(trial.gyr, trial.acc, trial.mag, fs_hz=trial.fs_hz, alpha=alphas)
    q_kf = kalman_fast(trial.gyr, trial.acc, trial.mag, fs_hz=trial.fs_hz, gyr_noise_rps=gyr_noise_rps)
    kf_gain = steady_state_kalman_gain(gyr_noise_rps, trial.fs_hz, tilt_std_rad)
    return {"cf": trial.rms(q_cf), "kf": trial.rms(q_kf), "kf_gain": kf_gain}


def kalman_hypothesis(case: str, trial: RollTrial, **inputs) -> dict:
    """One candidate explanation of the paper's Kalman result: :func:`kalman_and_complementary` with ``inputs``,
    as ``{"case", "unit", "kalman", "complementary", "q_kf", "trial"}`` (the two RMS errors against MTx-ref).
    """
    q_kf, q_cf = kalman_and_complementary(trial, **inputs)
    return {
        "case": case,
        "unit": f"{trial.unit} ({trial.fs_hz:g} Hz)",
        "kalman": float(trial.rms(q_kf)),
        "complementary": float(trial.rms(q_cf)),
        "q_kf": q_kf,
        "trial": trial,
    }


RECORDED_HYPOTHESES = {
    "H1 Q omitted (eq. 10 as printed)": "q_omitted",
    "H2 dt/2 missing (eq. 9), default Q": "without_half_dt",
}
"""The hypotheses whose Kalman error is recorded, by case label, with the metric's suffix."""


def roll_results(
    trials: dict[str, RollTrial],
    *,
    estimates: dict,
    estimates_rest: dict,
    peers: dict,
    gyro_rest_offset: dict,
    hypotheses: list[dict],
    reference: str,
    reference_vs_truth,
) -> list[dict]:
    """The roll test's results as the keyword arguments of :func:`limbkit.results.record` that vary (``metric``,
    ``device``, ``value`` in deg, ``note``, ``paper``), in the order they are recorded.

    Per trial: each paper estimator as described (against the paper's value), with the rest bias removed and against
    the truth; each peer filter; gyro only with the offset of the day. Then the recorded Kalman hypotheses and
    MTx-ref itself against the truth over the test (``reference_vs_truth``, the reference trial's error series).
    """
    rows = []

    def add(metric, trial, value, note, paper=None):
        rows.append({"metric": metric, "device": trial.device, "value": float(value), "note": note, "paper": paper})

    for unit, trial in trials.items():
        for name in estimates[unit]:
            add(
                f"roll_error_{name}",
                trial,
                trial.rms(estimates[unit][name]),
                f"limbkit {name}, default parameters, {trial.fs_hz:g} Hz; RMS of the change in roll minus MTx-ref "
                "over the test",
                paper="auto",
            )
            add(
                f"roll_error_{name}_rest_bias_removed",
                trial,
                trial.rms(estimates_rest[unit][name]),
                "as roll_error_*, gyro offset of the day from the initial 10 s rest removed first",
            )
            add(
                f"roll_error_{name}_vs_truth",
                trial,
                trial.rms(estimates[unit][name], "truth"),
                "as roll_error_*, against the device's true orientation (not measurable in the paper)",
            )
        for name in peers[unit]:
            add(
                f"roll_error_{name}",
                trial,
                trial.rms(peers[unit][name]),
                f"peer filter {name}, library defaults, same data and metric",
            )
        add(
            "roll_error_gyro_rest_offset",
            trial,
            trial.rms(gyro_rest_offset[unit]),
            "gyro only with the offset of the day (mean rate over the initial rest, "
            "limbkit.calibration.rest_gyro_offset) subtracted; RMS of the change in roll minus MTx-ref over the test",
        )
    for row in hypotheses:
        if row["case"] in RECORDED_HYPOTHESES:
            add(
                f"roll_error_kalman_{RECORDED_HYPOTHESES[row['case']]}",
                row["trial"],
                row["kalman"],
                f"Kalman filter, {row['case']}",
            )
    add(
        "roll_error_mtx_ref_vs_truth",
        trials[reference],
        np.sqrt(np.mean(reference_vs_truth[trials[reference].test] ** 2)),
        "the reference itself: MTx on-board orientation vs truth, the floor of every MTx-ref comparison",
    )
    return rows
