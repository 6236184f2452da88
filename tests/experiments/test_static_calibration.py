"""The pieces notebooks 01 and 02 take from the package: calibrating the twin's units and the units of a raw dataset
as ``limbkit calibrate`` finds them, and the turntable rate and gyro scale measured on the runs that are there.
"""

import shutil
from pathlib import Path

import numpy as np
import pytest

from limbkit.experiments import static_calibration
from limbkit.experiments.recordings import read_motion

RAW = Path(__file__).resolve().parents[2] / "data" / "raw"
MOTION = RAW / "sub-bench" / "motion"

needs_twin = pytest.mark.skipif(
    not (MOTION / "sub-bench_task-turntable45_tracksys-mtx1_run-1_motion.tsv").is_file(),
    reason="the twin's data/raw is not there (make data)",
)


@needs_twin
def test_the_mtx_measures_the_turntable_speed_within_a_tenth_of_a_percent_once_its_rests_are_removed():
    recordings = [read_motion(MOTION, "bench", "turntable45", "mtx1", run) for run in range(1, 6)]
    check = static_calibration.turntable_rate_check(recordings, "mtx1", 45.0)
    assert check["rest removed"].nominal_radps == pytest.approx(2 * np.pi * 45.0 / 60.0)
    assert check["rest removed"].within_tolerance
    assert check["values"][0].shape == check["values"][1].shape == (5,)


@needs_twin
def test_the_twin_units_are_calibrated_with_their_gyro_and_magnetometer():
    calibrations, sixpos, lines = static_calibration.calibrate_twin_units(MOTION, "bench", ("psmove1",), method="paper")
    assert sorted(calibrations["psmove1"].sensors) == ["acc", "gyr", "mag"]
    assert lines == [f"psmove1 {calibrations['psmove1'].calibration_id} ['acc', 'gyr', 'mag']"]
    assert sixpos["psmove1"].fs_hz > 0


@needs_twin
def test_a_raw_dataset_is_calibrated_as_limbkit_calibrate_finds_it(tmp_path):
    motion = tmp_path / "sub-bench" / "motion"
    motion.mkdir(parents=True)
    shutil.copy(RAW / "dataset_description.json", tmp_path)
    for tracksys in ("mtx1", "psmove1"):
        for path in MOTION.glob(f"sub-bench_task-sixpos_tracksys-{tracksys}_*"):
            shutil.copy(path, motion)
    calibrations, sixpos, lines = static_calibration.calibrate_dataset_units(tmp_path, method="paper")
    assert list(calibrations) == list(sixpos) == ["psmove1"]
    assert "mtx1: factory-calibrated (mtx), passed through as `limbkit calibrate` does" in lines
    assert calibrations["psmove1"].sensors["acc"].residuals["face_norm_max_error_mps2"] < 0.05
    measured, lines = static_calibration.measure_gyro_scale_runs(tmp_path)
    assert measured == [] and lines == []  # no turntable run, no 360 deg turn
