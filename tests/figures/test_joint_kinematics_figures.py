"""The figures of notebook 11 build from small data, with units on every axis."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from limbkit.experiments.wise_elbow import ElbowSeries  # noqa: E402
from limbkit.figures import joint_kinematics as figures  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _units_everywhere(fig):
    for ax in fig.axes:
        assert "(deg)" in ax.get_ylabel() or "(s)" in ax.get_ylabel(), ax.get_ylabel()


def _study():
    rows = []
    for seed in range(2):
        for axis in ("x", "z"):
            for disturbed in (False, True):
                rows.append(
                    {
                        "seed": seed,
                        "hinge_axis": axis,
                        "magnetic_disturbance": disturbed,
                        "axis_error_proximal_deg": 0.1,
                        "axis_error_distal_deg": 0.05,
                        "hinge_rms_deg": 0.5,
                        "axis_std_proximal_deg": 0.02,
                        "axis_std_distal_deg": 0.01,
                        "axis_excited": True,
                        "6d_no_heading_correction_rms_deg": 40.0,
                        "9d_rms_deg": 30.0 if disturbed else 0.5,
                        "soft_tissue_deg": float(seed),
                    }
                )
    return pd.DataFrame(rows)


def test_hinge_chain_figure_draws_the_errors_it_is_given():
    t = np.linspace(0.0, 10.0, 200)
    truth = np.radians(80.0) * np.sin(t)
    fig = figures.hinge_chain_figure(
        t, truth, truth + np.radians(1.0), {"9d": truth + np.radians(10.0)}, title="SIMULATED"
    )
    _units_everywhere(fig)
    errors = [line.get_ydata() for line in fig.axes[1].get_lines() if len(line.get_ydata()) == len(t)]
    assert np.allclose(errors[0], 1.0) and np.allclose(errors[1], 10.0)


def test_study_figures_build_with_units():
    study = _study()
    for fig in (figures.per_seed_errors_figure(study), figures.soft_tissue_figure(study)):
        _units_everywhere(fig)
        assert all(ax.get_xlabel() for ax in fig.axes)


def test_wise_figures_build_with_units():
    t = np.arange(0.0, 30.0, 1.0 / 3.6)
    kinect = 80.0 + 50.0 * np.sin(t)
    series = ElbowSeries(t, kinect, kinect + 2.0, t > 12.0, 0, 0, int((t <= 12.0).sum()))
    reps = pd.DataFrame(
        {
            "subject": "1",
            "exercise": ["lelb", "relb"],
            "repetition": [1, 1],
            "kinect_peak_deg": [130.0, 128.0],
            "imu_peak_deg": [132.0, 131.0],
            "peak_difference_deg": [2.0, 3.0],
            "peak_time_s": [14.0, 20.0],
        }
    )
    fig = figures.wise_elbow_trial_figure(series, reps, title="REAL")
    _units_everywhere(fig)
    difference = fig.axes[1].get_lines()[0].get_ydata()
    assert np.allclose(difference[t > 12.0], 2.0)
    _units_everywhere(figures.wise_elbow_peaks_figure(reps))
