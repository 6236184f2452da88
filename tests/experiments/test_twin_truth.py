"""The pieces notebooks 00-02 take from the package: a table's numbers for reading, the twin's true sensor
parameters in raw units, and the tilt error of a calibration at the goniometer's static poses.
"""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from limbkit.calibration.dataset import six_position
from limbkit.experiments import twin_truth
from limbkit.experiments.display import readable_value
from limbkit.experiments.recordings import read_motion


def test_readable_value_rounds_numbers_to_four_significant_digits():
    assert readable_value(3.14159265) == "3.142"
    assert readable_value((1234567, 0.000123456)) == "1.235e+06 / 0.0001235"
    assert readable_value(np.float32(2.5)) == "2.5"
    assert readable_value(True) == "True"
    assert readable_value("Allan") == "Allan"


def _recording(parameters):
    return SimpleNamespace(meta={"limbkit": {"true_parameters": parameters}})


def test_true_sensor_of_an_ideal_accelerometer_is_its_nominal_scale_and_zero():
    acc = {
        "gain_matrix": np.eye(3).tolist(),
        "offset_total": [0.1, 0.0, -0.2],
        "counts_per_mps2": 4.0,
        "zero_counts": 512.0,
    }
    sensitivity, bias, per_si, p = twin_truth.true_sensor(_recording({"acc": acc}), "acc")
    assert sensitivity == pytest.approx([4.0, 4.0, 4.0])
    assert bias == pytest.approx([512.4, 512.0, 511.2])
    assert per_si == 4.0 and p is acc


def test_a_motionplus_gyro_is_read_in_degrees_per_second():
    gyr = {"gain_matrix": (1.01 * np.eye(3)).tolist(), "offset_total": [0.0, 0.0, 0.01], "counts_per_rad_s_slow": 8.0}
    sensitivity, bias, per_si, _ = twin_truth.true_sensor(_recording({"gyr": gyr}), "gyr")
    assert per_si == pytest.approx(180.0 / math.pi)
    assert sensitivity == pytest.approx(np.full(3, 1.01 * 180.0 / math.pi))
    assert bias[2] == pytest.approx(0.01 * 180.0 / math.pi)
    assert twin_truth.true_z_gyro_sensitivity(_recording({"gyr": gyr})) == pytest.approx(1.01 * 180.0 / math.pi)


def test_true_z_gyro_sensitivity_is_the_norm_of_the_gain_matrix_z_row():
    gain = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.03, 0.04, 1.0]]
    gyr = {"gain_matrix": gain, "offset_total": [0.0, 0.0, 0.0], "counts_per_rad_s": 100.0}
    assert twin_truth.true_z_gyro_sensitivity(_recording({"gyr": gyr})) == pytest.approx(100.0 * math.sqrt(1.0025))


def test_goniometer_tilt_errors_without_goniometer_sessions_are_empty(tmp_path):
    assert twin_truth.goniometer_tilt_errors(tmp_path, "bench", "psmove1", sensor=None).size == 0


RAW_MOTION = Path(__file__).resolve().parents[2] / "data" / "raw" / "sub-bench" / "motion"


@pytest.mark.skipif(
    not (RAW_MOTION / "sub-bench_task-goniometerRoll_tracksys-truth_motion.tsv").is_file(),
    reason="the twin's data/raw is not there (make data)",
)
def test_a_six_position_calibration_tilts_the_move_by_hundredths_of_a_degree_at_the_27_goniometer_poses():
    sixpos = read_motion(RAW_MOTION, "bench", "sixpos", "psmove1")
    sensor = six_position(sixpos, method="paper").acc
    errors = twin_truth.goniometer_tilt_errors(RAW_MOTION, "bench", "psmove1", sensor)
    assert errors.shape == (27,)
    assert 0.0 < np.sqrt(np.mean(errors**2)) < 0.1
