"""Smoothness measures against published reference values, an analytic value and the properties a smoothness
measure must have (Balasubramanian et al., J NeuroEng Rehabil 12:112, 2015)."""

import numpy as np
import pytest

from limbkit import smoothness

FS_HZ = 100.0
# The Gaussian speed profile of the reference code's examples: exp(-5 t^2), t = -1 .. 0.99 s at 100 Hz.
T_GAUSS = np.arange(-1, 1, 1 / FS_HZ)
GAUSSIAN = np.exp(-5 * T_GAUSS**2)


def minimum_jerk_speed(fs_hz: float, duration_s: float = 1.0, distance: float = 1.0) -> np.ndarray:
    """Speed of a minimum-jerk point-to-point movement, sampled at the middle of each sample interval."""
    tau = (np.arange(int(round(duration_s * fs_hz))) + 0.5) / (duration_s * fs_hz)
    return 30 * tau**2 * (1 - tau) ** 2 * distance / duration_s


def test_reference_values_of_the_authors_code():
    # Values printed in the docstrings of the authors' reference implementation, siva82kb/smoothness
    # (python/smoothness.py and smoothness.py: spectral_arclength, dimensionless_jerk, log_dimensionless_jerk),
    # with its defaults pad level 4, 10 Hz maximum cut-off, amplitude threshold 0.05.
    assert smoothness.sparc(GAUSSIAN, FS_HZ) == pytest.approx(-1.41403126171, abs=5e-11)
    assert smoothness.dimensionless_jerk(GAUSSIAN, FS_HZ) == pytest.approx(-335.746837033, abs=5e-9)
    assert smoothness.log_dimensionless_jerk(GAUSSIAN, FS_HZ) == pytest.approx(-5.81635741476, abs=5e-11)


def test_minimum_jerk_dimensionless_jerk_converges_to_the_analytic_value():
    # For v = 30 tau^2 (1 - tau)^2 D/T: v_peak = 1.875 D/T and integral (d2v/dt2)^2 dt = 720 D^2 / T^5, so
    # DLJ = -720 / 1.875^2 = -204.8 exactly, whatever D and T.
    # The discretisation error is first order in the sample interval: 4 times the rate, a quarter of the error.
    errors = [abs(smoothness.dimensionless_jerk(minimum_jerk_speed(fs), fs) + 204.8) for fs in (500, 2000, 8000)]
    assert errors[0] / errors[1] == pytest.approx(4, rel=0.02)
    assert errors[1] / errors[2] == pytest.approx(4, rel=0.02)
    assert errors[2] / 204.8 < 1.5e-3
    ldlj = smoothness.log_dimensionless_jerk(minimum_jerk_speed(8000.0, duration_s=0.7, distance=0.3), 8000.0)
    assert ldlj == pytest.approx(-np.log(204.8), abs=2e-3)


@pytest.mark.parametrize("measure", [smoothness.sparc, smoothness.dimensionless_jerk])
def test_independent_of_amplitude(measure):
    assert measure(7.5 * GAUSSIAN, FS_HZ) == pytest.approx(measure(GAUSSIAN, FS_HZ), rel=1e-12)


@pytest.mark.parametrize("measure", [smoothness.sparc, smoothness.dimensionless_jerk])
def test_independent_of_duration(measure):
    # The same samples at twice the rate are the same movement in half the time.
    assert measure(GAUSSIAN, 2 * FS_HZ) == pytest.approx(measure(GAUSSIAN, FS_HZ), rel=1e-12)


def test_two_submovements_are_less_smooth_than_one():
    t = np.arange(-2, 2, 1 / FS_HZ)
    one = np.exp(-5 * (t / 2) ** 2)
    two = np.exp(-5 * (t + 0.8) ** 2) + np.exp(-5 * (t - 0.8) ** 2)
    assert smoothness.sparc(two, FS_HZ) < smoothness.sparc(one, FS_HZ) - 0.5
    assert smoothness.log_dimensionless_jerk(two, FS_HZ) < smoothness.log_dimensionless_jerk(one, FS_HZ) - 1.0


def test_velocity_vectors_along_one_direction_give_the_speed_result():
    direction = np.array([0.6, -0.8, 0.0])
    velocity = GAUSSIAN[:, None] * direction
    assert smoothness.dimensionless_jerk(velocity, FS_HZ) == pytest.approx(
        smoothness.dimensionless_jerk(GAUSSIAN, FS_HZ), rel=1e-12
    )


def test_sparc_spectrum_is_normalised_and_cut_where_it_falls_below_the_threshold():
    result = smoothness.sparc_spectrum(GAUSSIAN, FS_HZ)
    assert result.magnitude[0] == pytest.approx(1.0)
    assert result.freq_hz[-1] <= 10.0
    above = result.freq_hz[result.magnitude >= 0.05]
    assert result.cutoff_hz == above[-1]
    # The Gaussian's spectrum is exp(-pi^2 f^2 / 5): it falls to 0.05 at f = sqrt(5 ln 20) / pi = 0.78 Hz.
    assert result.cutoff_hz == pytest.approx(np.sqrt(5 * np.log(20)) / np.pi, abs=100 / 2**12)


def test_speed_from_positions_of_a_uniform_straight_line():
    t = np.arange(50) / FS_HZ
    position = np.outer(t, [0.3, 0.4, 0.0])  # 0.5 m/s
    assert np.allclose(smoothness.speed_from_positions(position, FS_HZ), 0.5)


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.zeros(50), "zero everywhere"),
        (np.array([0.0, 1.0]), "N >= 3"),
        (np.array([0.0, 1.0, np.nan, 0.5]), "sample 2"),
    ],
)
def test_bad_profiles_are_refused_with_a_reason(bad, message):
    with pytest.raises(ValueError, match=message):
        smoothness.sparc(bad, FS_HZ)
    with pytest.raises(ValueError, match=message):
        smoothness.dimensionless_jerk(bad, FS_HZ)


def test_bad_sampling_rate_is_refused():
    with pytest.raises(ValueError, match="fs_hz"):
        smoothness.sparc(GAUSSIAN, 0.0)
