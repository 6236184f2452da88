"""The figures and tables of the arm-task and benchmark notebooks, on small synthetic data."""

from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from limbkit import reliability  # noqa: E402
from limbkit.experiments import arm_and_benchmarks_tables as tables  # noqa: E402
from limbkit.figures import arm_and_benchmarks as figures  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _labels(ax):
    return ax.get_xlabel(), ax.get_ylabel()


def _yaw_quaternions(angle_rad):
    half = np.asarray(angle_rad) / 2
    return np.column_stack([np.cos(half), np.zeros_like(half), np.zeros_like(half), np.sin(half)])


# -- 10: smartphone -----------------------------------------------------------------------------------------------


def test_smartphone_error_figure_draws_heading_and_inclination_per_estimate():
    t = np.linspace(0, 1, 20)
    q_ref = _yaw_quaternions(np.zeros(20))
    fig = figures.smartphone_error_figure(
        t, {"a": _yaw_quaternions(np.full(20, np.radians(3))), "b": q_ref}, q_ref, title="rec"
    )
    heading, inclination = fig.axes
    assert heading.get_ylabel() == "heading error (deg)"
    assert _labels(inclination) == ("time (s)", "inclination error (deg)")
    assert heading.get_title() == "rec"
    assert [line.get_label() for line in heading.lines] == ["a", "b"]
    np.testing.assert_allclose(heading.lines[0].get_ydata(), 3.0)
    np.testing.assert_allclose(inclination.lines[0].get_ydata(), 0.0, atol=1e-12)


def _tyrex_recordings():
    result = {"total_rmse_deg": 2.0, "heading_rmse_deg": 1.5, "inclination_rmse_deg": 0.5, "n": 7}
    return {
        "Guillaume_Nexus5_Dist_AR": {
            "results": {"android_rotation_vector": result, "vqf_9d": result, "limbkit": result}
        },
        "Guillaume_Nexus5_NoDist_AR": {
            "results": {"android_rotation_vector": result, "vqf_9d": result, "limbkit": result}
        },
    }


def test_tyrex_labels_and_own_fusion():
    recordings = _tyrex_recordings()
    assert tables.tyrex_labels(recordings) == {
        "Guillaume_Nexus5_Dist_AR": "Dist",
        "Guillaume_Nexus5_NoDist_AR": "NoDist",
    }
    assert tables.tyrex_labels({"a_Nexus5_Dist_AR": {}, "b_Pixel_Dist_AR": {}}) == {
        "a_Nexus5_Dist_AR": "Nexus5_Dist",
        "b_Pixel_Dist_AR": "Pixel_Dist",
    }
    own = tables.tyrex_own_fusion(recordings, ["android_rotation_vector", "ios_core_motion"])
    assert set(own.values()) == {"android_rotation_vector"}


def test_tyrex_error_table_and_comparison_rows():
    recordings = _tyrex_recordings()
    errors = tables.tyrex_error_table(recordings, tables.tyrex_labels(recordings))
    assert list(errors.columns) == ["total", "heading", "inclination"]
    assert errors.loc[("NoDist", "limbkit"), "heading"] == 1.5
    assert len(errors) == 6
    rows = tables.tyrex_comparison_rows(recordings, tables.tyrex_own_fusion(recordings, ["android_rotation_vector"]))
    assert [(key, name.split("_")[2]) for key, name, _ in rows] == [
        ("android_rotation_vector", "Dist"),
        ("android_rotation_vector", "NoDist"),
        ("vqf_9d", "Dist"),
        ("vqf_9d", "NoDist"),
        ("limbkit", "Dist"),
        ("limbkit", "NoDist"),
    ]


def test_tyrex_alignment_summary():
    entry = {
        "n_samples": 100,
        "fs_hz": 200.0,
        "scored_samples": 90,
        "gyro_missing_s": 0.05,
        "alignment": {
            "q_body_from_phone": [np.cos(np.radians(5)), 0.0, 0.0, np.sin(np.radians(5))],
            "earth_tilt_deg": 0.1,
            "earth_heading_deg": -85.5,
            "n_field_samples": 80,
            "body_from_phone_residual_rps": 0.1634,
            "n_rate_samples": 70,
        },
    }
    lines = tables.tyrex_alignment_summary("rec", entry).splitlines()
    assert lines[:2] == [
        "rec: 100 phone samples at 200.0 Hz, 90 scored; gyroscope missing for 0.1 s",
        "  lab -> earth: lab z 0.10 deg from the vertical, lab x at heading -85.5 deg (80 field samples)",
    ]
    assert lines[2].startswith("  phone -> body: yaw 10.00, pitch ")
    assert lines[2].endswith(" deg; rate residual 0.163 rad/s over 70 samples")


# -- 08: test-retest ----------------------------------------------------------------------------------------------


def _dtw_example():
    t = np.linspace(0, 1, 40)
    first = 100 * np.sin(np.pi * t)
    second = 100 * np.sin(np.pi * t**1.3)
    return t, first, second, reliability.dtw_pearson(first, second)


def test_twin_retest_figure_has_time_and_warping_panels():
    t, first, second, result = _dtw_example()
    fig = figures.twin_retest_figure((t, first), (t, second), result, title="E9")
    before, after = fig.axes
    assert _labels(before) == ("time from motion onset (s)", "shoulder elevation (deg)")
    assert _labels(after) == ("warping-path step", "shoulder elevation (deg)")
    assert len(after.lines[0].get_ydata()) == len(result.alignment.first_warped)
    assert fig._suptitle.get_text() == "E9"


def test_wise_retest_figure_plots_every_pair():
    t, first, second, result = _dtw_example()
    retest = pd.DataFrame(
        {
            "imu_r_before": [0.1, 0.2],
            "imu_r_after": [0.9, 0.95],
            "kinect_r_before": [0.0, 0.3],
            "kinect_r_after": [0.8, 0.9],
        }
    )
    fig = figures.wise_retest_figure(t, first, second, result, retest, subject="2064")
    pair, warped, scatter = fig.axes
    assert _labels(pair) == ("time (s)", "IMU elbow flexion (deg)")
    assert _labels(warped) == ("warping-path step", "IMU elbow flexion (deg)")
    assert _labels(scatter) == ("r before warping", "r after warping")
    assert [line.get_label() for line in scatter.lines[:2]] == ["IMU", "Kinect"]
    np.testing.assert_array_equal(scatter.lines[1].get_xdata(), [0.0, 0.3])


def test_wise_retest_summary():
    retest = pd.DataFrame(
        {
            f"{system}_{column}": values
            for system in ("imu", "kinect")
            for column, values in {
                "r_before": [0.1, 0.3, -0.2],
                "r_after": [0.9, 0.95, 0.97],
                "p_after": [1e-12, 1e-20, 1e-11],
                "r_mean_cycle": [0.8, 0.9, 1.0],
                "cmc_mean_cycle": [0.7, 0.8, 0.9],
                "cmc_between": [0.5, np.nan, 0.4],
                "cmc_within_1": [0.6, 0.7, 0.8],
                "cmc_within_2": [0.9, 1.0, 0.5],
            }.items()
        }
    )
    summary = tables.wise_retest_summary(retest)
    assert list(summary.index) == ["imu", "kinect"]
    imu = summary.loc["imu"]
    assert (imu["r_before_median"], imu["r_before_min"], imu["r_before_max"]) == (0.1, -0.2, 0.3)
    assert imu["r_after_median"] == 0.95
    assert bool(imu["all_p_after_below_1e-10"]) is True
    assert imu["cmc_between_median"] == pytest.approx(0.45)
    assert (imu["cmc_between_defined"], imu["cmc_between_undefined"]) == (2, 1)
    assert imu["cmc_within_median"] == pytest.approx(0.75)


# -- 07: bean bag -------------------------------------------------------------------------------------------------


def test_wrist_trajectory_figure_draws_each_system():
    clock = {s: np.linspace(0, 2, 10) for s in ("truth", "mtx")}
    wrist = {s: np.column_stack([np.zeros(10), -np.linspace(0, 0.3, 10), np.full(10, -0.5)]) for s in clock}
    fig = figures.wrist_trajectory_figure(
        wrist,
        clock,
        (0, -1, 0),
        colors={"truth": "k", "mtx": "r"},
        labels={"truth": "truth", "mtx": "MTx"},
        along_label="wrist along the transfer",
        title="Fig. 9",
        height_top_cm=-10,
    )
    along, height = fig.axes
    assert along.get_ylabel() == "wrist along the transfer (cm)"
    assert _labels(height) == ("time on the MTx clock (s)", "wrist height $z_T$ (cm)")
    assert along.get_title() == "Fig. 9"
    assert [line.get_label() for line in along.lines] == ["truth", "MTx"]
    assert along.lines[0].get_ydata()[-1] == pytest.approx(30.0)
    assert height.get_ylim() == pytest.approx((-53.0, -10.0))


def test_wrist_position_figure_draws_three_coordinates():
    wrist = np.column_stack([np.full(5, 0.1), np.full(5, 0.2), np.full(5, -0.3)])
    fig = figures.wrist_position_figure(np.arange(5) / 10, wrist, title="task x")
    (ax,) = fig.axes
    assert _labels(ax) == ("time (s)", "wrist position (cm)")
    assert [line.get_label() for line in ax.lines] == ["wrist x$_T$", "wrist y$_T$", "wrist z$_T$"]
    np.testing.assert_allclose(ax.lines[2].get_ydata(), -30.0)


def _transfers(scale):
    speed = np.array([0, 1, 0.2, 1, 0, 1, 0, 0.5, 0.2, 0.5, 0])
    return SimpleNamespace(
        displacement_m=scale * np.array([[0, -0.3, 0], [0, 0.3, 0], [0, -0.2, 0.1]]),
        distance_m=scale * np.array([0.3, 0.3, np.hypot(0.2, 0.1)]),
        movement_time_s=scale * np.array([1.0, 2.0, 3.0]),
        sparc=np.array([-1.5, -1.6, -1.7]),
        log_dimensionless_jerk=np.array([-5.0, -6.0, -7.0]),
        speed_m_s=speed,
        start_index=np.array([0, 4, 6]),
        end_index=np.array([4, 6, 10]),
    )


def test_bag_transfer_distances():
    transfers = {"truth": _transfers(1.0), "mtx": _transfers(1.0), "psmove": _transfers(0.5)}
    table = tables.bag_transfer_distances(transfers, np.array([0, 2]), (0.0, -1.0, 0.0))
    assert list(table.index) == [1, 2]
    assert list(table.columns) == [
        "truth along",
        "truth 3D",
        "mtx along",
        "mtx 3D",
        "psmove along",
        "psmove 3D",
        "MTx - Move along",
    ]
    np.testing.assert_allclose(table["mtx along"], [30.0, 20.0])
    np.testing.assert_allclose(table["psmove 3D"], [15.0, 50 * np.hypot(0.2, 0.1)])
    np.testing.assert_allclose(table["MTx - Move along"], [15.0, 10.0])


def test_transfer_timing():
    transfers = {"truth": _transfers(1.0), "mtx": _transfers(2.0), "psmove": _transfers(1.0)}
    table = tables.transfer_timing(transfers, np.array([0, 2]))
    assert table.index.name == "bag"
    assert table.loc[2, "mtx time (s)"] == 6.0
    assert table.loc[1, "truth SPARC"] == -1.5
    assert table.loc[2, "psmove LDLJ"] == -7.0
    assert list(table["truth peaks"]) == [2, 2]
    pegs = tables.transfer_timing(transfers, np.array([1]), label="peg", speed_peaks=False)
    assert pegs.index.name == "peg"
    assert "mtx peaks" not in pegs.columns
    assert pegs.loc[1, "mtx time (s)"] == 4.0


def test_transfer_smoothness():
    table = tables.transfer_smoothness(_transfers(1.0))
    assert list(table.columns) == ["movement time (s)", "SPARC", "LDLJ"]
    assert list(table["LDLJ"]) == [-5.0, -6.0, -7.0]


def test_peg_spacing():
    placed = {s: np.array([[0.0, 0.0, 0.0], [0.0, -0.03, 0.0], [0.0, -0.06, 0.04]]) for s in ("truth", "mtx", "psmove")}
    table = tables.peg_spacing(placed, ((1, 2, 3),), np.array([0.0, -1.0, 0.0]))
    assert list(table.index) == ["1-2", "2-3"]
    np.testing.assert_allclose(table["mtx along series"], [3.0, 3.0])
    np.testing.assert_allclose(table["psmove 3D"], [3.0, 5.0])


# -- 09: BROAD ----------------------------------------------------------------------------------------------------

_METRICS = ("total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg")


def _means(total, heading=1.0, inclination=0.5):
    return dict(zip(_METRICS, (total, heading, inclination), strict=True))


def _broad_runs():
    runs = {}
    for key, _ in tables.BROAD_TUNED_FILTERS.values():
        runs[key] = {
            "use_mag": True,
            "means": {"all": _means(2.0)},
            "out_of_fold": {"means": {"all": _means(3.0)}, "check_5_folds_means": {"all": _means(3.5)}},
        }
    for key in ("limbkit_default_9d", "kalman_bias_default_9d", "complementary_bias_default_9d"):
        runs[key] = {"use_mag": True, "means": {"all": _means(1.5)}}
    runs["vqf_9d_default_9d"] = {
        "use_mag": True,
        "means": {"all": _means(2.5)},
        "per_trial": [
            {"trial": "01_a", "total_rmse_deg": 2.0, "heading_rmse_deg": 1.0},
            {"trial": "02_b", "total_rmse_deg": 4.0, "heading_rmse_deg": 3.0},
        ],
    }
    runs["imufusion_default_9d"] = {"use_mag": True, "means": {"all": _means(4.0)}}
    runs["madgwick_fast_published"] = {"per_trial": [{"trial": "01_a", "total_rmse_deg": 5.0}]}
    return runs


def test_out_of_fold_table_and_figure():
    table = tables.out_of_fold_table(_broad_runs())
    assert table.loc["limbkit filter", "defaults, in-sample"] == 1.5
    assert np.isnan(table.loc["Madgwick (ahrs), tuned", "defaults, in-sample"])
    assert table.loc["Fusion, defaults (not tuned)", "out-of-fold"] == 4.0
    assert list(table["out-of-fold"]) == sorted(table["out-of-fold"])
    fig = figures.out_of_fold_figure(table, 2.5)
    (ax,) = fig.axes
    assert ax.get_xlabel() == "mean total RMSE over the 20 trials (deg), 9D"
    assert [t.get_text() for t in ax.get_yticklabels()] == list(table.index[::-1])


def test_filter_ranking():
    runs = {
        "limbkit_default_9d": {"use_mag": True, "means": {"all": _means(1.5), "g": _means(1.0)}},
        "vqf_6d_default_6d": {"use_mag": False, "means": {"all": _means(1.0), "g": _means(2.0)}},
        "madgwick_fast_default": {"use_mag": True, "means": {"all": _means(0.1), "g": _means(0.1)}},
    }
    ranking = tables.filter_ranking(runs, ("g",), _METRICS)
    assert list(ranking.index) == [("VQF 6D, defaults", "6D"), ("limbkit filter", "9D")]
    assert ranking.loc[("limbkit filter", "9D"), ("g", "total")] == 1.0
    assert ranking.loc[("VQF 6D, defaults", "6D"), ("all", "incl.")] == 0.5


def test_published_tables():
    runs = _broad_runs()
    runs["madgwick_c_published"] = {"per_trial": [{"trial": "01_a", "total_rmse_deg": 4.5}]}
    runs["mahony_fast_published"] = {"per_trial": [{"trial": "01_a", "total_rmse_deg": 7.0}]}
    table = pd.DataFrame({"trial": ["01_a"], "number": [1]})
    published = {"madgwick": {1: (5.25, 0, 0)}, "mahony": {1: (7.5, 0, 0)}}
    check = tables.published_check(runs, table, published, {"madgwick": 4.96, "mahony": 7.49})
    assert list(check["run"]) == ["madgwick_c_published", "madgwick_fast_published", "mahony_fast_published"]
    assert list(check["max |per-trial difference|"]) == [0.75, 0.25, 0.5]
    assert check.loc[2, "published, 39 trials"] == 7.49
    per_trial = tables.published_per_trial(runs, table, published)
    assert per_trial.loc["01_a"].tolist() == [5.25, 4.5, 5.0, 7.5, 7.0]


def test_fold_table():
    document = {"trials": [{"trial": "01_a", "motion_type": "rotation"}, {"trial": "02_b", "motion_type": "tapping"}]}
    folds = {"rotation": _means(1.0, heading=0.8), "tapping": _means(2.0, heading=1.6)}
    cv = {
        "estimators": {"limbkit_tuned_9d": {"in_sample": {"fold_means": folds}, "out_of_fold": {"fold_means": folds}}}
    }
    by_fold = tables.fold_table(document, cv, _broad_runs())
    assert by_fold.loc["tapping", "VQF 9D"] == 4.0
    assert by_fold.loc["rotation", "limbkit oof heading"] == 0.8
    assert by_fold.loc["rotation", "VQF heading"] == 1.0


def test_ablation_table():
    ablation = [{"variant": "no gate", "means": {"all": _means(2.0), "mag_disturbed": _means(3.0)}}]
    table = tables.ablation_table(ablation)
    assert table.iloc[0].tolist() == ["no gate", 2.0, 1.0, 0.5, 3.0]


def test_broad_trial_error_figure_and_tuning_landscape():
    t = np.linspace(0, 1, 10)
    q_ref = _yaw_quaternions(np.zeros(10))
    movement = (t > 0.2) & (t < 0.8)
    fig = figures.broad_trial_error_figure(t, {"x": _yaw_quaternions(np.full(10, 0.1))}, q_ref, movement, title="29")
    heading, inclination = fig.axes
    assert heading.get_ylabel() == "heading error (deg)"
    assert _labels(inclination) == ("time (s); grey: scored movement phase", "inclination error (deg)")
    np.testing.assert_allclose(heading.lines[0].get_ydata(), np.degrees(0.1))

    def grid(values, landscape):
        return SimpleNamespace(
            values=values,
            landscape=lambda: np.asarray(landscape),
            best_index=0,
            shape=np.shape(landscape),
        )

    grids = {
        "complementary_tuned_9d": grid([np.array([0.01, 0.1])], [3.0, 2.0]),
        "complementary_quaternion_tuned_9d": grid([np.array([0.01, 0.1])], [3.5, 2.5]),
        "kalman_tuned_9d": grid([[0.1, 0.2], [0.3, 0.4], [1.0]], np.ones((2, 2, 1))),
        "madgwick_tuned_9d": grid([np.array([0.05, 0.1])], [5.0, 4.0]),
        "madgwick_tuned_6d": grid([np.array([0.05, 0.1])], [6.0, 5.0]),
    }
    fig = figures.tuning_landscape_figure(grids)
    complementary, kalman, madgwick, colorbar = fig.axes
    assert _labels(complementary) == ("time constant (s)", "mean total RMSE (deg)")
    assert _labels(kalman) == ("acc_noise_mps2 (m/s²)", "gyr_noise_rps (rad/s)")
    assert _labels(madgwick) == ("beta (rad/s)", "mean total RMSE (deg)")
    assert colorbar.get_ylabel() == "mean total RMSE (deg)"
    np.testing.assert_allclose(complementary.lines[0].get_xdata(), [0.99 / (0.01 * 285.714285714), 0.9 / 28.5714285714])
