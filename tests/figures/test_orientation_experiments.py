"""The figures and tables of the orientation experiments, on small synthetic data."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")  # before pyplot is imported: no display

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from limbkit.calibration import check_turntable_rate  # noqa: E402
from limbkit.experiments import orientation_experiments_tables as tables  # noqa: E402
from limbkit.figures.orientation_experiments import (  # noqa: E402
    calibrated_turntable_rates,
    goniometer_pose_errors,
    turntable_rate_runs,
)
from limbkit.paper import paper_value  # noqa: E402


def _poses() -> pd.DataFrame:
    rows = []
    for axis in ("roll", "pitch", "yaw"):
        for unit in ("mtx2", "psmove1", "wiimote1"):
            if unit == "wiimote1" and axis == "yaw":
                continue
            for comparison in ("MTx-ref zeroed at 0 deg", "truth"):
                for angle in (0, 10, 20):
                    rows.append(
                        {
                            "axis": axis,
                            "unit": unit,
                            "comparison": comparison,
                            "angle_deg": angle,
                            "mean_deg": angle / 100.0,
                            "sd_deg": 0.5,
                            "n": 30,
                        }
                    )
    return pd.DataFrame(rows)


def test_goniometer_pose_errors_draws_one_panel_per_comparison_and_axis_with_units():
    colors = {"mtx": "#0072B2", "psmove": "#D55E00", "wiimote": "#009E73"}
    fig = goniometer_pose_errors(_poses(), ("mtx2", "psmove1", "wiimote1"), colors)
    axes = np.array(fig.axes).reshape(2, 3)
    assert [ax.get_ylabel() for ax in axes[0]] == ["roll error (deg)", "pitch error (deg)", "yaw error (deg)"]
    assert all(ax.get_xlabel() == "goniometer angle (deg)" for ax in axes[1])
    assert axes[0, 0].get_title() == "roll session, error vs MTx-ref zeroed at 0 deg (simulated)"
    assert [t.get_text() for t in axes[0, 0].get_legend().get_texts()] == ["mtx2", "psmove1", "wiimote1"]
    assert len(axes[0, 2].containers) == 2  # no Wii Remote in yaw
    plt.close(fig)


def _overall() -> pd.DataFrame:
    return pd.DataFrame(
        [
            {"axis": "roll", "unit": "mtx2", "comparison": "truth", "rms_deg": 0.25},
            {"axis": "yaw", "unit": "mtx2", "comparison": "truth", "rms_deg": 1.5},
            {"axis": "roll", "unit": "psmove1", "comparison": "truth", "rms_deg": 0.125},
        ]
    )


def test_overall_error_table_and_text():
    table = tables.overall_error_table(_overall(), ("mtx2", "psmove1"), ("truth",))
    assert table.loc["mtx2", ("truth", "roll")] == 0.25
    assert table.loc["mtx2", ("truth", "yaw")] == 1.5
    assert np.isnan(table.loc["psmove1", ("truth", "pitch")])
    lines = tables.overall_error_text(table).splitlines()
    assert lines[2] == "unit        roll  pitch    yaw  "
    assert lines[3] == "mtx2         0.25    -     1.50  "
    assert lines[4] == "psmove1      0.12    -      -    "


def test_device_type_error_table_pools_the_units_of_a_type():
    errors = {
        ("roll", "psmove1", "truth"): np.array([1.0, np.nan]),
        ("roll", "psmove2", "truth"): np.array([3.0]),
    }
    summary = tables.device_type_error_table(errors, ("truth",), ("roll", "pitch", "yaw")).set_index(
        ["device", "comparison", "axis"]
    )
    assert summary.rms_deg[("psmove", "truth", "roll")] == pytest.approx(math.sqrt(5.0))
    assert np.isnan(summary.rms_deg[("psmove", "truth", "pitch")])
    assert np.isnan(summary.rms_deg[("mtx", "truth", "roll")])


def test_pose_error_table_shows_mean_and_sd():
    wide = tables.pose_error_table(_poses(), "truth", ("psmove1", "mtx2", "wiimote1"))
    assert list(wide.columns) == ["psmove1", "mtx2", "wiimote1"]
    assert wide.loc[("roll", 10), "mtx2"] == "+0.10 ± 0.50"
    assert wide.loc[("yaw", 0), "wiimote1"] == "-"


def test_reference_decomposition_table_zeroes_each_term_at_the_first_pose():
    mask0 = np.array([True, True, False, False])
    parts = {
        ("roll", "psmove1"): {
            "unit vs its truth": np.array([1.0, 1.0, 2.0, 2.0]),
            "MTx-ref vs its truth": np.zeros(4),
            "mounting geometry": np.array([0.0, 0.0, 0.0, 1.0]),
            "mask0": mask0,
            "inside": np.ones(4, dtype=bool),
        }
    }
    table = tables.reference_decomposition_table(parts, ("psmove1", "psmove2"))
    assert len(table) == 1
    row = table.iloc[0]
    assert row["unit vs its truth"] == pytest.approx(math.sqrt(0.5))
    assert row["MTx-ref vs its truth"] == 0.0
    assert row["mounting geometry"] == pytest.approx(0.5)
    assert row["total"] == pytest.approx(math.sqrt((1 + 4) / 4))
    assert tables.reference_decomposition_text(table).splitlines()[2] == (
        "roll  psmove1                  0.71                  0.00               0.50    1.12"
    )


def test_error_by_reference_and_tilt_leak_texts():
    by_reference = pd.DataFrame(
        {"roll": [0.214], "pitch": [0.5], "yaw": [1.0]}, index=pd.Index(["mtx1"], name="reference")
    )
    assert tables.error_by_reference_text(by_reference).splitlines()[2] == "mtx1          0.21    0.50    1.00"
    tilt = pd.DataFrame(
        [{"heading_deg": 10.0, "about_x_deg": 2.0, "tan_i_cos": 2.25, "about_y_deg": -0.5, "minus_tan_i_sin": -0.4}]
    )
    assert (
        tables.tilt_leak_text(tilt).splitlines()[2]
        == "    10.0            2.00        2.25            -0.50        -0.40"
    )


def test_site_field_and_yaw_noise():
    site = {"magnitude_uT": 50.0, "inclination_deg": 60.0}
    assert tables.site_field_text(site) == (
        "site field 50.00 uT, inclination 60.0 deg, horizontal 25.00 uT; tan(I) = 1.73"
    )
    poses = pd.DataFrame(
        [
            {"axis": "yaw", "unit": "psmove1", "comparison": "truth", "mean_deg": m, "sd_deg": s}
            for m, s in ((3.0, 1.0), (-4.0, 7.0))
        ]
    )
    table = tables.yaw_noise_table(site, {"psmove1": 30.0}, poses)
    row = table.iloc[0]
    assert row.measured_sd_deg == pytest.approx(5.0)
    assert row.mean_offset_rms_deg == pytest.approx(math.sqrt(12.5))
    assert row.predicted_yaw_noise_deg == pytest.approx(math.degrees(row.mag_noise_uT / 25.0))


def test_goniometer_result_table_names_the_headline_and_the_other_comparisons():
    summary = pd.DataFrame(
        [
            {
                "device": device,
                "comparison": comparison,
                "axis": axis,
                "rms_deg": 1.0 if device != "wiimote" else np.nan,
            }
            for device in ("mtx", "psmove", "wiimote")
            for comparison in ("MTx-ref zeroed at 0 deg", "truth")
            for axis in ("roll", "pitch", "yaw")
        ]
    )
    results = tables.goniometer_result_table(summary)
    first = results.iloc[0]
    assert (first.metric, first.device, first.paper) == ("static_error_roll", "psmove", "auto")
    assert list(results.metric[:4]) == [
        "static_error_roll",
        "static_error_roll_vs_truth",
        "static_error_roll_vs_mtx_ref_zeroed",
        "static_error_roll",
    ]
    assert results.paper[1] is None
    assert results.note[3].endswith("RMS over 9 poses x 30 s, all four units")
    assert len(results) == 12


def _e1() -> dict:
    e1 = {}
    for task, rpm in (("turntable33", 100.0 / 3.0), ("turntable45", 45.0)):
        nominal = 2 * math.pi * rpm / 60
        recorded, removed = nominal * np.array([0.999, 1.0, 1.001]), np.full(3, nominal)
        e1[task] = {
            "as recorded": check_turntable_rate(recorded, rpm),
            "rest removed": check_turntable_rate(removed, rpm),
            "rpm": rpm,
            "values": (recorded, removed),
        }
    return e1


def test_turntable_rate_text_figure_and_results():
    e1 = _e1()
    paper = {task: paper_value("E1", tables.TURNTABLE_RATE_METRIC[task], "mtx") for task in e1}
    lines = tables.turntable_rate_text(e1, paper).splitlines()
    assert lines[0].startswith("turntable33: nominal 3.491 rad/s (33.33 rpm); paper 3.488 +- 0.012")
    assert lines[2] == "   MTx rest removed  3.4907 +- 0.0000 rad/s (+0.00% of nominal, within 0.1 %)"
    results = tables.turntable_rate_result_table(e1)
    assert list(results.metric) == [
        "turntable_rate_33rpm",
        "turntable_rate_33rpm_rests_removed",
        "turntable_rate_45rpm",
        "turntable_rate_45rpm_rests_removed",
    ]
    assert list(results.paper) == ["auto", None, "auto", None]
    assert results.value[2] == pytest.approx(1.5 * math.pi)
    fig = turntable_rate_runs(e1, paper)
    (ax,) = fig.axes
    assert ax.get_ylabel() == "rate - 2 pi rpm / 60 (rad/s)"
    assert [t.get_text() for t in ax.get_xticklabels()] == ["33.33 rpm", "45.00 rpm"]
    plt.close(fig)


def _scales() -> dict:
    nominal = 1.5 * math.pi
    return {
        device: tables.TurntableScale(
            unit=f"{device}1",
            per_run_error=np.array([-1e-5, 2e-5]),
            scale_error=5e-6,
            rates_45=nominal * np.array([0.999, 1.0, 1.001]),
            nominal_45=nominal,
            units="count",
            sensitivity=967.5,
        )
        for device in ("psmove", "wiimote")
    }


def test_turntable_scale_text_results_and_figure():
    scales = _scales()
    lines = tables.turntable_scale_text(scales).splitlines()
    assert lines[1] == (
        "psmove   sensitivity 967.5000 count per rad/s; error per run -0.0010 .. +0.0020 %;   calibrated +0.0005 %"
    )
    assert lines[3] == ""
    assert lines[5].startswith("psmove   4.712 +- 0.005 rad/s (+0.00% of 4.712); paper 4.71 +- ")
    results = tables.turntable_scale_result_table(scales)
    assert list(results.unit) == ["rad/s", "%", "rad/s", "%"]
    assert results.value[1] == pytest.approx(5e-4)
    assert list(results.paper) == ["auto", None, "auto", None]
    paper = {device: paper_value("E2", "turntable_rate_45rpm", device) for device in scales}
    fig = calibrated_turntable_rates(scales, paper, {"psmove": "#D55E00", "wiimote": "#009E73"})
    (ax,) = fig.axes
    assert ax.get_ylabel() == "calibrated rate (rad/s)"
    assert [t.get_text() for t in ax.get_xticklabels()] == ["psmove", "wiimote"]
    plt.close(fig)


def test_calibrated_turntable_rate_and_turn_angle_texts():
    rates = pd.DataFrame([{"device": "psmove", "mean_radps": 4.7138, "sd_radps": 0.0071}])
    assert tables.calibrated_turntable_rate_text(rates) == "psmove   data/calibrated, 45 rpm: 4.714 +- 0.007 rad/s"
    angles = pd.DataFrame(
        [[371.944, 354.84, 359.18]], index=["raw (nominal deg/s)"], columns=["x_rot", "y_rot", "z_rot"]
    )
    assert tables.turn_angle_text(angles).splitlines() == [
        "integrated turn (deg)                        x_rot    y_rot    z_rot",
        "raw (nominal deg/s)                        371.94   354.84   359.18",
    ]
