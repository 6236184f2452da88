"""The real-data numbers the notebooks print, recomputed here with limbkit as the notebooks compute them.

The notebook cells that print them are not output-checked by nbval: their output depends on whether the optional
public dataset is present (a clone without it prints how to get the data instead). These tests hold the same
numbers instead, and skip when the dataset is absent (:func:`limbkit.datasets.pytest_skip_if_missing`).

Tolerances: a printed number is matched to within about one unit of its last printed digit (half a unit of
rounding, plus room for floating-point differences between processors); counts are exact. Each test takes a few
seconds at most.
"""

import functools
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from limbkit import calibration as cal
from limbkit import datasets, reliability, tasks

RESULTS = Path(__file__).resolve().parents[1] / "reports" / "results"

# --- imucal: notebooks 01 (six positions) and 02 (hand turns) ---------------------------------------------------

FS_IMUCAL = 102.4


@functools.lru_cache(maxsize=1)
def _imucal(folder):
    session = pd.read_csv(folder / "example_ferraris_session.csv")
    gyr = session[["gyr_x", "gyr_y", "gyr_z"]].to_numpy()
    acc = session[["acc_x", "acc_y", "acc_z"]].to_numpy()
    ranges = cal.ranges_from_section_list(folder / "example_ferraris_session_list.json")
    calibrations = {
        method: cal.calibrate_imu(
            gyr,
            acc,
            FS_IMUCAL,
            device_id="nilspod-example",
            method=method,
            ranges=ranges,
            acc_units="m/s^2",
            gyr_units="deg/s",
            date="2020-01-01",
        )
        for method in ("paper", "misalignment")
    }
    return session, gyr, acc, ranges, calibrations


@pytest.fixture
def imucal():
    folder = datasets.pytest_skip_if_missing("imucal")
    return (folder, *_imucal(folder))


def test_01_imucal_face_norms_after_calibration(imucal):
    _, _, _, acc, ranges, real = imucal
    printed = {  # face: raw, paper eq. 17-19, Ferraris (limbkit), m/s^2
        "x_up": (10.341, 9.807, 9.806),
        "x_down": (9.270, 9.808, 9.807),
        "y_up": (9.235, 9.808, 9.807),
        "y_down": (10.478, 9.808, 9.807),
        "z_up": (10.467, 9.807, 9.806),
        "z_down": (9.682, 9.807, 9.807),
    }
    columns = (lambda a: a, real["paper"].sensors["acc"].apply, real["misalignment"].sensors["acc"].apply)
    for face, expected in printed.items():
        found = [float(np.linalg.norm(apply(acc[slice(*ranges[face])]).mean(axis=0))) for apply in columns]
        assert found == pytest.approx(expected, abs=1e-3), face
    assert real["paper"].sensors["acc"].residuals["face_norm_max_error_mps2"] == pytest.approx(0.0017, abs=1e-4)
    assert real["misalignment"].sensors["acc"].residuals["face_norm_max_error_mps2"] == pytest.approx(0.0006, abs=1e-4)


def test_01_imucal_parameters_beside_the_imucal_package(imucal):
    imucal_package = pytest.importorskip("imucal", reason="the imucal package gives the reference column")
    from limbkit.frames import GRAVITY_MPS2

    folder, session, _, acc, ranges, real = imucal
    sections = pd.DataFrame(json.loads((folder / "example_ferraris_session_list.json").read_text())).T
    regions = imucal_package.ferraris_regions_from_section_list(session.set_index("n_samples"), sections)
    reference = imucal_package.FerrarisCalibration().compute(regions, FS_IMUCAL, "m/s^2", "deg/s")
    for face, expected in {"x_up": 9.810, "y_down": 9.810, "z_down": 9.811}.items():
        a = acc[slice(*ranges[face])]
        calibrated = reference.calibrate(a, np.zeros_like(a), "m/s^2", "deg/s")[0]
        assert float(np.linalg.norm(calibrated.mean(axis=0))) == pytest.approx(expected, abs=1e-3), face
    imucal_acc = np.diag(reference.K_a) * 9.81 / GRAVITY_MPS2
    np.testing.assert_allclose(imucal_acc, [0.9971, 1.0028, 1.0237], atol=1e-4)
    np.testing.assert_allclose(reference.b_a, [0.5371, -0.6162, 0.3989], atol=1e-4)
    sensitivity_pct = {"paper": [-0.014, -0.004, -0.009], "misalignment": [0.0, 0.0, 0.0]}
    for method, expected in sensitivity_pct.items():
        sensors = real[method].sensors
        np.testing.assert_allclose((sensors["acc"].sensitivity / imucal_acc - 1) * 100, expected, atol=1e-3)
        np.testing.assert_allclose(sensors["acc"].bias - reference.b_a, 0.0, atol=1e-4)
        np.testing.assert_allclose(sensors["gyr"].bias - reference.b_g, [-0.0004, 0.0004, 0.0003], atol=1e-4)
    ferraris = real["misalignment"].sensors["acc"]
    np.testing.assert_allclose(ferraris.misalignment_deg, [0.952, 0.503, 0.772], atol=1e-3)
    imucal_misalignment = np.degrees(np.arccos(np.clip(np.abs(np.diag(reference.R_a)), 0, 1)))
    np.testing.assert_allclose(imucal_misalignment, [0.952, 0.503, 0.772], atol=1e-3)


def test_01_imucal_out_of_sample_face_norms(imucal):
    _, _, gyr, acc, ranges, _ = imucal
    poses = cal.six_position_segments(gyr, acc, FS_IMUCAL, ranges=ranges)
    turns = cal.turn_segments(gyr, acc, FS_IMUCAL, ranges=ranges)
    halves = {pose: cal.segment_halves(segment, gyr, acc) for pose, segment in poses.items()}
    printed = {"paper": (0.0017, 0.0039), "misalignment": (0.0006, 0.0032)}  # in sample, out of sample (m/s^2)
    for method, (in_sample, out_of_sample) in printed.items():
        first_half = cal.calibrate_from_segments(
            {p: h[0] for p, h in halves.items()},
            FS_IMUCAL,
            device_id="nilspod-example",
            turns=turns,
            method=method,
            acc_units="m/s^2",
            gyr_units="deg/s",
            date="2020-01-01",
        )
        first = cal.face_norm_residuals(first_half.sensors["acc"], {p: h[0] for p, h in halves.items()})
        second = cal.face_norm_residuals(first_half.sensors["acc"], {p: h[1] for p, h in halves.items()})
        assert first["face_norm_max_error_mps2"] == pytest.approx(in_sample, abs=1e-4), method
        assert second["face_norm_max_error_mps2"] == pytest.approx(out_of_sample, abs=1e-4), method


def test_02_imucal_hand_turn_angles(imucal):
    from limbkit.calibration.transitions import detect_static_quantised, gravity_matching_gyro

    _, _, gyr, acc, ranges, real = imucal
    turns = cal.turn_segments(gyr, acc, FS_IMUCAL, ranges=ranges)
    poses = cal.six_position_segments(gyr, acc, FS_IMUCAL, ranges=ranges)
    matched = gravity_matching_gyro(
        gyr,
        FS_IMUCAL,
        detect_static_quantised(gyr, acc, FS_IMUCAL),
        cal.ferraris_accel(poses, input_units="m/s^2"),
        bias=cal.gyro_offset(poses).offset,
        input_units="deg/s",
        initial_si_per_unit=math.pi / 180,
    )
    angles = {
        "raw": {
            t: math.degrees(np.linalg.norm(gyr[slice(*ranges[t])].sum(axis=0) / FS_IMUCAL * math.pi / 180))
            for t in cal.TURNS
        },
        "per-axis": real["paper"].sensors["gyr"].residuals["turn_angle_deg"],
        "Ferraris": real["misalignment"].sensors["gyr"].residuals["turn_angle_deg"],
        "gravity matching": cal.turn_angle_residuals(matched, turns, FS_IMUCAL)["turn_angle_deg"],
    }
    printed = {
        "raw": (371.94, 354.84, 359.18),
        "per-axis": (360.02, 360.01, 360.01),
        "Ferraris": (360.00, 360.00, 360.00),
        "gravity matching": (361.19, 355.88, 360.85),
    }  # deg, x y z
    for name, expected in printed.items():
        assert [angles[name][t] for t in cal.TURNS] == pytest.approx(expected, abs=0.01), name


# --- WISE: notebooks 05 (range of motion) and 08 (test-retest) --------------------------------------------------

PEAK_TOLERANCE_DEG = 1.0


@functools.lru_cache(maxsize=1)
def _wise(root):
    trials = datasets.wise_trials(root)
    loaded = {(row.subject, row.exercise): datasets.load_wise_trial(row.path) for row in trials.itertuples()}
    tables = {
        s: datasets.load_wise_peaks(root / s / f"{s}_true.txt")[0]
        for s in trials["subject"].unique()
        if (root / s / f"{s}_true.txt").is_file()
    }
    return trials, loaded, tables


def _peaks(samples, kinect_column, imu_column, joint):
    return tasks.wise_repetition_peaks(
        samples.index.to_numpy(), samples[kinect_column].to_numpy(), samples[imu_column].to_numpy(), joint=joint
    )


@functools.lru_cache(maxsize=1)
def _wise_comparison(root):
    """Notebook 05's table of the authors' tabulated repetitions beside limbkit's, and limbkit's results."""
    _, loaded, tables = _wise(root)
    rows, results = [], {}
    for subject, table in tables.items():
        for exercise, tab in table.groupby("exercise", sort=False):
            stem = datasets.WISE_EXERCISES[exercise][0]
            result = _peaks(loaded[(subject, exercise)][0], f"kinect_{stem}", f"imu_{stem}", stem.split("_", 1)[1])
            results[(subject, exercise)] = result
            for r in tab.itertuples():
                j = r.repetition - 1
                found = j < len(result.repetitions)
                rows.append(
                    {
                        "subject": subject,
                        "exercise": exercise,
                        "repetition": r.repetition,
                        "kinect_error_deg": result.kinect_peak_deg[j] - r.kinect_peak_deg if found else np.nan,
                        "imu_error_deg": result.imu_peak_deg[j] - r.imu_peak_deg if found else np.nan,
                    }
                )
    comparison = pd.DataFrame(rows)
    comparison["match"] = (comparison["kinect_error_deg"].abs() <= PEAK_TOLERANCE_DEG) & (
        comparison["imu_error_deg"].abs() <= PEAK_TOLERANCE_DEG
    )
    return comparison, results


@pytest.fixture
def wise():
    return datasets.pytest_skip_if_missing("wise")


def test_05_wise_files_and_column_mapping(wise):
    trials, loaded, _ = _wise(wise)
    reports = [report for _, report in loaded.values()]
    assert (len(trials), trials["subject"].nunique()) == (96, 10)
    assert {r.header_fields for r in reports} == {19} and {r.row_fields for r in reports} == {17}
    assert sum(r.rows_loaded for r in reports) == sum(r.lines_read for r in reports) == 22184
    assert sum(len(r.dropped) for r in reports) == 0
    missing = pd.Series({c: sum(r.missing_values[c] for r in reports) for c in datasets.WISE_COLUMNS[1:]})
    assert missing[missing > 0].to_dict() == {
        "kinect_left_shoulder_rotation": 17920,
        "imu_left_shoulder_rotation": 17826,
        "kinect_right_shoulder_rotation": 18097,
        "imu_right_shoulder_rotation": 18001,
    }
    assert (missing == 0).sum() == 12 and len(missing) == 16


def test_05_wise_true_mapping_reproduces_the_tables_and_the_header_names_do_not(wise):
    _, loaded, tables = _wise(wise)
    by_header = {name: datasets.WISE_COLUMNS[i] for i, name in enumerate(datasets.WISE_HEADER[:17])}
    header_names = {
        "ref": "RightShoulder_Ext.-Flex.",
        "rbd": "RightShoulder_Abd.-Add.",
        "rie": "RightShoulder_Int.-Ext.",
    }
    counts = {}
    for mapping in ("true", "header"):
        total = matched = 0
        for subject, table in tables.items():
            for exercise, name in header_names.items():
                rows = table[table["exercise"] == exercise]
                stem = datasets.WISE_EXERCISES[exercise][0]
                columns = (
                    (f"kinect_{stem}", f"imu_{stem}")
                    if mapping == "true"
                    else (by_header[f"Kinect_{name}"], by_header[f"IMU_{name}"])
                )
                total += len(rows)
                try:
                    result = _peaks(loaded[(subject, exercise)][0], *columns, stem.split("_", 1)[1])
                except ValueError:
                    continue
                for r in rows.itertuples():
                    j = r.repetition - 1
                    matched += int(
                        j < len(result.repetitions)
                        and abs(result.kinect_peak_deg[j] - r.kinect_peak_deg) <= PEAK_TOLERANCE_DEG
                        and abs(result.imu_peak_deg[j] - r.imu_peak_deg) <= PEAK_TOLERANCE_DEG
                    )
        counts[mapping] = (matched, total)
    assert counts == {"true": (181, 184), "header": (0, 184)}


def test_05_wise_tabulated_peaks_found_by_limbkit(wise):
    comparison, results = _wise_comparison(wise)
    assert len(comparison) == 624 and comparison["kinect_error_deg"].notna().sum() == 624
    assert (comparison["kinect_error_deg"].abs() <= PEAK_TOLERANCE_DEG).sum() == 624
    assert comparison["kinect_error_deg"].abs().max() < 5e-5  # printed 0.00003 deg
    assert (comparison["imu_error_deg"].abs() <= PEAK_TOLERANCE_DEG).sum() == 621
    assert int(comparison["match"].sum()) == 621
    misses = comparison.loc[~comparison["match"], ["subject", "exercise", "repetition"]]
    assert misses.values.tolist() == [["2064", "rie", 5], ["2064", "rie", 6], ["2064", "rie", 7]]
    # The tables' fifth column is a local minimum of the smoothed Kinect angle.
    _, _, tables = _wise(wise)
    total = troughs = 0
    for (subject, exercise), result in results.items():
        k = result.kinect_deg
        inner = np.arange(1, len(k) - 1)
        minima = k[inner[(k[inner] <= k[inner - 1]) & (k[inner] <= k[inner + 1])]]
        for trough in tables[subject][tables[subject]["exercise"] == exercise]["kinect_trough_deg"]:
            total += 1
            troughs += int(np.min(np.abs(minima - trough)) <= 0.01)
    assert (troughs, total) == (623, 624)


def test_05_wise_agreement_of_the_jacket_with_the_kinect(wise):
    _, results = _wise_comparison(wise)
    peaks = pd.DataFrame(
        [
            {
                "joint": datasets.WISE_EXERCISES[exercise][0].split("_", 1)[1],
                "kinect_deg": result.kinect_peak_deg[j],
                "imu_deg": result.imu_peak_deg[j],
            }
            for (_, exercise), result in results.items()
            for j in range(len(result.repetitions))
        ]
    )
    printed = {  # n, bias, lower and upper LoA (deg), ICC(2,1) with its 95 % interval, ICC(3,1)
        "all": (725, -2.4, -20.5, 15.7, 0.98, 0.97, 0.98, 0.98),
        "shoulder_flexion": (145, -6.0, -17.7, 5.8, 0.85, 0.36, 0.94, 0.92),
        "shoulder_abduction": (143, 3.5, -11.8, 18.8, 0.83, 0.72, 0.89, 0.85),
        "elbow_flexion": (293, -3.9, -22.6, 14.8, 0.51, 0.36, 0.62, 0.54),
        "shoulder_rotation": (144, -1.6, -21.0, 17.8, 0.64, 0.54, 0.73, 0.65),
    }
    for joint, (n, bias, low, high, icc2, icc2_low, icc2_high, icc3) in printed.items():
        group = peaks if joint == "all" else peaks[peaks["joint"] == joint]
        ba = reliability.bland_altman(group["imu_deg"], group["kinect_deg"])
        i2 = reliability.icc(group[["imu_deg", "kinect_deg"]].to_numpy(), "ICC(2,1)")
        i3 = reliability.icc(group[["imu_deg", "kinect_deg"]].to_numpy(), "ICC(3,1)")
        assert ba.n == n, joint
        assert [ba.bias, ba.lower_loa, ba.upper_loa] == pytest.approx([bias, low, high], abs=0.1), joint
        assert [i2.value, i2.ci95_low, i2.ci95_high, i3.value] == pytest.approx(
            [icc2, icc2_low, icc2_high, icc3], abs=0.01
        ), joint


def test_08_wise_elbow_test_retest(wise):
    grid_s, cycle_frames = 0.25, 101
    trials, loaded, _ = _wise(wise)
    available = set(loaded)

    def prepared(samples, system, stem):
        result = tasks.wise_repetition_peaks(
            samples.index.to_numpy(),
            samples[f"kinect_{stem}"].to_numpy(),
            samples[f"imu_{stem}"].to_numpy(),
            joint="elbow_flexion",
        )
        angle = result.kinect_deg if system == "kinect" else result.imu_deg
        return result.time_s, angle, tasks.segment_repetitions(angle, min_peak_deg=80.0, min_prominence_deg=50.0)

    def cycles_of(angle, reps):
        return np.array(
            [
                reliability.time_normalise(angle[s : e + 1], cycle_frames)
                for s, e in zip(reps.start_index, reps.end_index, strict=True)
            ]
        )

    rows = []
    for subject in sorted(trials["subject"].unique(), key=int):
        for side, first in (("left", "lelb"), ("right", "relb")):
            second = first + "1"
            if not {(subject, first), (subject, second)} <= available:
                continue
            stem = datasets.WISE_EXERCISES[first][0]
            samples = {c: loaded[(subject, c)][0] for c in (first, second)}
            row = {"subject": subject, "side": side}
            row.update(
                {
                    f"abduction_{i}": float(np.nanmedian(samples[c][f"kinect_{side}_shoulder_abduction"]))
                    for i, c in enumerate((first, second))
                }
            )
            for system in ("imu", "kinect"):
                series = {c: prepared(samples[c], system, stem) for c in samples}
                end = min(series[c][0][-1] for c in series)
                grid = np.arange(tasks.WISE_SKIP_S, end, grid_s)
                on_grid = [np.interp(grid, series[c][0], series[c][1]) for c in (first, second)]
                result = reliability.dtw_pearson(*on_grid)
                mean_cycles = [cycles_of(series[c][1], series[c][2]).mean(axis=0) for c in (first, second)]
                row.update(
                    {
                        f"{system}_r_before": result.before.r,
                        f"{system}_r_after": result.after.r,
                        f"{system}_p_after": result.after.p,
                        f"{system}_cmc_between": reliability.coefficient_of_multiple_correlation(on_grid),
                        f"{system}_r_mean_cycle": reliability.pearson(*mean_cycles).r,
                    }
                )
            rows.append(row)
    retest = pd.DataFrame(rows)
    assert len(retest) == 19 and retest["subject"].nunique() == 10
    assert [retest["abduction_0"].median(), retest["abduction_1"].median()] == pytest.approx([13, 89], abs=1)
    # Median r before warping (min, max), after (min, max), median r of the mean cycles; CMC pairs. With the
    # authors' start rule (tasks.wise_start_index: the trial starts after the first sample that rounds to 12 s,
    # usually at 11.9 s, not at 12.0 s) the first repetition window of 29 of the 76 elbow series segmented here
    # moves (its start, the lowest sample before the first peak, up to 1.4 s earlier or 0.3 s later), which moves
    # the IMU's median r of the mean cycles from 0.930 to 0.923 and the Kinect's smallest r before warping from
    # -0.619 to -0.620; the other numbers here and those tested for notebook 05 stay.
    printed = {
        "imu": (0.104, -0.617, 0.322, 0.985, 0.843, 0.994, 0.923, 11),
        "kinect": (0.104, -0.620, 0.355, 0.977, 0.869, 0.993, 0.971, 10),
    }
    for system, (before, before_min, before_max, after, after_min, after_max, mean_cycle, defined) in printed.items():
        r_before, r_after = retest[f"{system}_r_before"], retest[f"{system}_r_after"]
        assert [r_before.median(), r_before.min(), r_before.max()] == pytest.approx(
            [before, before_min, before_max], abs=1e-3
        ), system
        assert [r_after.median(), r_after.min(), r_after.max()] == pytest.approx(
            [after, after_min, after_max], abs=1e-3
        ), system
        assert retest[f"{system}_r_mean_cycle"].median() == pytest.approx(mean_cycle, abs=1e-3), system
        assert bool((retest[f"{system}_p_after"] < 1e-10).all())
        assert int(retest[f"{system}_cmc_between"].notna().sum()) == defined, system


# --- BROAD: notebook 09 ------------------------------------------------------------------------------------------


def test_09_broad_trials_and_samples():
    from limbkit import benchmark

    trials = benchmark.load_broad(datasets.pytest_skip_if_missing("broad"))
    stored = json.loads((RESULTS / "broad_benchmark.json").read_text(encoding="utf-8"))
    assert [t.name for t in trials] == [row["trial"] for row in stored["trials"]]
    assert sum(t.n_samples for t in trials) == 1078060
    assert sum(int(t.movement.sum()) for t in trials) == 617751
    assert trials[0].fs_hz == pytest.approx(285.714, abs=1e-3)


# --- tyrex: notebook 10 ------------------------------------------------------------------------------------------


def test_10_tyrex_benchmark_reproduces_the_stored_results(tmp_path):
    """The notebook prints the stored results without the data and the recomputed ones with it: the same, here."""
    from limbkit import benchmark

    root = datasets.pytest_skip_if_missing("tyrex")
    stored = json.loads((RESULTS / "tyrex_benchmark.json").read_text(encoding="utf-8"))
    tuned = json.loads((RESULTS / "broad_tuned_parameters.json").read_text(encoding="utf-8"))
    document = benchmark.run_tyrex_benchmark(root, tmp_path, broad_tuned=tuned, log=lambda text: None)
    assert list(document["recordings"]) == list(stored["recordings"])
    for name, expected in stored["recordings"].items():
        found = document["recordings"][name]
        for key in ("n_samples", "scored_samples", "n_rate_samples", "n_field_samples"):
            source = (found, expected) if key in expected else (found["alignment"], expected["alignment"])
            assert source[0][key] == source[1][key], (name, key)
        assert found["fs_hz"] == pytest.approx(expected["fs_hz"], abs=0.05)
        assert found["gyro_missing_s"] == pytest.approx(expected["gyro_missing_s"], abs=0.05)
        alignment, reference = found["alignment"], expected["alignment"]
        assert alignment["earth_tilt_deg"] == pytest.approx(reference["earth_tilt_deg"], abs=0.005), name
        assert alignment["earth_heading_deg"] == pytest.approx(reference["earth_heading_deg"], abs=0.05), name
        assert alignment["body_from_phone_residual_rps"] == pytest.approx(
            reference["body_from_phone_residual_rps"], abs=5e-4
        ), name
        assert set(found["results"]) == set(expected["results"])
        for estimator, result in expected["results"].items():
            for metric, value in result.items():
                if metric.endswith("_deg"):
                    assert found["results"][estimator][metric] == pytest.approx(value, abs=0.01), (
                        name,
                        estimator,
                        metric,
                    )
    # The E6 comparison the notebook records: the limbkit filter on the recording with complete data.
    complete = document["recordings"]["Guillaume_Nexus5_Dist_AR"]["results"]["limbkit"]
    assert complete["inclination_rmse_deg"] == pytest.approx(1.478, abs=1e-3)
    assert complete["heading_rmse_deg"] == pytest.approx(5.906, abs=1e-3)


def test_10_tyrex_benchmark_set_is_the_registered_one_and_the_stored_one():
    """Needs no data: the recordings the benchmark scores by default are those the stored results cover."""
    stored = json.loads((RESULTS / "tyrex_benchmark.json").read_text(encoding="utf-8"))
    assert tuple(sorted(stored["recordings"])) == datasets.TYREX_REGISTERED_RECORDINGS
