"""Regression of limbkit's filter at its registered defaults, recomputed from the code (never read from the stored
results): on real BROAD trials against their optical reference, and on a synthetic sensor whose truth is known.

The stored benchmark (``reports/results/broad_*.json``) and notebook 09 reprint numbers computed once; these tests
run the filter as the code stands, so that a change that makes it worse (for example the inertial-frame low-pass
of the accelerometer switched off, the ablation of notebook 09) fails here. The bounds are today's values plus a
stated margin; the values do not depend on the machine beyond ~1e-12 deg, so the margin is only there to let a
deliberate small change through (anything larger should update ``TODAY`` on purpose, with its reason).
"""

from __future__ import annotations

import numpy as np
import pytest

from limbkit import analysis, benchmark, datasets, frames
from limbkit import orientation as ori

# --- real data: BROAD -------------------------------------------------------------------------------------------

TRIALS = (6, 15, 24, 26, 29, 33)
"""One trial of each motion type in the shared copy: fast rotation, fast translation, tapping, vibration, stationary
magnet, attached magnet (2 cm)."""

TODAY = {  # trial -> (total, heading, inclination) RMSE in deg, limbkit filter at its registered defaults, 9D
    6: (2.261, 1.998, 1.057),
    15: (1.593, 1.529, 0.447),
    24: (1.904, 1.729, 0.797),
    26: (1.589, 1.488, 0.557),
    29: (1.947, 1.603, 1.105),
    33: (1.948, 1.814, 0.710),
}
"""Mean 1.874 / 1.694 / 0.779 deg. With the inertial low-pass disabled (``inertial_lowpass=False``) the same
trials give a mean total of 5.80 deg and inclination 4.38 deg (15: 14.8 deg, 29: 12.6 deg)."""

MEAN_MARGIN = 0.15
"""The mean over the trials may grow by 15 % before the test fails (total 1.87 -> 2.15 deg, heading 1.69 ->
1.95 deg, inclination 0.78 -> 0.90 deg)."""

TRIAL_MARGIN = 0.5
"""A single trial may grow by 50 % (a change that breaks one kind of motion only)."""


@pytest.fixture(scope="module")
def broad_trials():
    root = datasets.pytest_skip_if_missing("broad")
    return benchmark.load_broad(root, trials=TRIALS)


@pytest.fixture(scope="module")
def limbkit_on_broad(broad_trials):
    return benchmark.evaluate("limbkit", broad_trials)  # ESTIMATORS["limbkit"] with the defaults of the code


def test_limbkit_defaults_on_broad_are_no_worse_than_today(limbkit_on_broad):
    table = limbkit_on_broad
    assert sorted(table["number"]) == sorted(TRIALS)
    today = np.array([TODAY[n] for n in table["number"]])
    found = table[list(benchmark.METRICS)].to_numpy()
    bound = (1.0 + MEAN_MARGIN) * today.mean(axis=0)
    for metric, value, limit in zip(benchmark.METRICS, found.mean(axis=0), bound, strict=True):
        today_mean = limit / (1.0 + MEAN_MARGIN)
        assert value <= limit, f"mean {metric} {value:.3f} deg > {limit:.3f} deg (today {today_mean:.3f})"
    worse = {
        int(n): (round(float(f), 3), float(t))
        for n, f, t in zip(table["number"], found[:, 0], today[:, 0], strict=True)
        if f > (1.0 + TRIAL_MARGIN) * t
    }
    assert not worse, f"trials whose total RMSE grew by more than 50 % (found, today): {worse}"


def test_limbkit_inclination_on_broad_is_within_the_goal(limbkit_on_broad):
    """The goal of notebook 09: inclination at most 1 deg on average (today 0.78 deg on these trials)."""
    assert limbkit_on_broad["inclination_rmse_deg"].mean() <= 1.0


# --- synthetic: a tumbling, shaken sensor -----------------------------------------------------------------------

FS_HZ = 100.0


def shaken_tumble(n=3000, seed=7):
    """3 s at rest, then tumbling while shaken by 3 m/s^2 per axis at 0.8-1.7 Hz; gyroscope bias 0.02 rad/s."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS_HZ
    moving = t >= 3.0
    rates = np.where(
        moving[:, None],
        np.column_stack([0.8 * np.sin(0.7 * t), 0.6 * np.cos(0.5 * t), 0.4 * np.sin(0.3 * t + 1.0)]),
        0.0,
    )
    q_true = ori.gyro_fast(rates, None, fs_hz=FS_HZ, q0=frames.euler_zyx_to_quat(0.3, 0.2, -0.1))
    linear = (
        3.0
        * np.column_stack([np.sin(2 * np.pi * 1.1 * t), np.cos(2 * np.pi * 0.8 * t), np.sin(2 * np.pi * 1.7 * t)])
        * moving[:, None]
    )
    acc = frames.rotate_to_sensor(q_true, np.array([0.0, 0.0, frames.GRAVITY_MPS2]) + linear)
    mag = frames.rotate_to_sensor(q_true, [20.0, 0.0, -44.0])
    gyr = rates + np.array([0.01, -0.02, 0.015]) + rng.normal(0.0, 0.002, rates.shape)
    return gyr, acc + rng.normal(0.0, 0.02, acc.shape), mag + rng.normal(0.0, 0.1, mag.shape), q_true


def test_limbkit_defaults_keep_a_shaken_sensor_level():
    """Linear acceleration of 3 m/s^2 is 17 deg of apparent tilt; gravity low-passed in the strapdown frame keeps
    the inclination error at 0.23 deg (bound 0.5), the paper's blend at the same time constant 1.57 deg; the
    bias learnt at rest keeps the total at 0.60 deg (bound 1.0)."""
    gyr, acc, mag, q_true = shaken_tumble()
    q = ori.ESTIMATORS["limbkit"](gyr, acc, mag, fs_hz=FS_HZ)
    error = analysis.orientation_error(q[500:], q_true[500:])  # after 2 s of motion
    assert np.degrees(analysis.rmse(error.inclination_rad)) < 0.5
    assert np.degrees(analysis.rmse(error.total_rad)) < 1.0
