"""limbkit.paper against the paper (numbers typed by hand from Bai et al. 2020 / PAPER.md, not read from the module)."""

import dataclasses
import math

import pytest

from limbkit import paper
from limbkit.paper import EXPERIMENT_NOTEBOOKS, EXPERIMENTS, PAPER_RESULTS, paper_value


def rpm_to_rad_s(rpm):
    return rpm * 2 * math.pi / 60


@pytest.mark.parametrize(
    "experiment, metric, device, value, sd, unit",
    [
        ("E1", "turntable_rate_33rpm", "mtx", 3.488, 0.012, "rad/s"),
        ("E1", "turntable_rate_45rpm", "mtx", 4.716, 0.014, "rad/s"),
        ("E2", "turntable_rate_45rpm", "wiimote", 4.71, 0.03, "rad/s"),
        ("E2", "turntable_rate_45rpm", "psmove", 4.71, 0.01, "rad/s"),
        ("E2", "turntable_rate_45rpm", "phone", 4.71, 0.01, "rad/s"),
        ("E3", "static_error_roll", "psmove", 0.63, None, "deg"),
        ("E3", "static_error_pitch", "psmove", 1.19, None, "deg"),
        ("E3", "static_error_yaw", "psmove", 2.35, None, "deg"),
        ("E3", "static_error_roll", "mtx", 0.5, None, "deg"),
        ("E3", "static_error_pitch", "mtx", 0.5, None, "deg"),
        ("E3", "static_error_yaw", "mtx", 1.0, None, "deg"),
        ("E4", "roll_error_acc_mag", "mtx", 0.30, None, "deg"),
        ("E4", "roll_error_gyro", "mtx", 1.60, None, "deg"),
        ("E4", "roll_error_complementary", "mtx", 0.20, None, "deg"),
        ("E4", "roll_error_kalman", "mtx", 0.60, None, "deg"),
        ("E4", "roll_error_acc_mag", "psmove", 1.6, None, "deg"),
        ("E4", "roll_error_gyro", "psmove", 4.1, None, "deg"),
        ("E4", "roll_error_complementary", "psmove", 0.5, None, "deg"),
        ("E4", "roll_error_kalman", "psmove", 3.1, None, "deg"),
        ("E5", "shoulder_abduction_rom_healthy", "mtx", 140, None, "deg"),
        ("E5", "shoulder_abduction_rom_healthy", "psmove", 138, None, "deg"),
        ("E5", "shoulder_abduction_rom_patient", "mtx", 30, None, "deg"),
        ("E6", "elbow_extension_rom_difference", "phone", 5, None, "deg"),
        ("E6", "elbow_extension_rom", "mtx", 150, None, "deg"),
        ("E7", "baseline_wander", "mtx", 1, None, "cm"),
        ("E7", "baseline_wander", "psmove", 2, None, "cm"),
        ("E7", "position_error_over_10cm", "psmove", 0.5, None, "cm"),
        ("E8", "bag_transfer_distance", "mtx", 27, None, "cm"),
        ("E8", "bag_transfer_distance", "psmove", 26, None, "cm"),
        ("E8", "bag_transfer_distance", "truth", 30, None, "cm"),
        ("E9", "test_retest_pearson_r", "psmove", 0.997, None, "1"),
    ],
)
def test_spot_checks_against_the_paper(experiment, metric, device, value, sd, unit):
    result = paper_value(experiment, metric, device)
    assert result.value == pytest.approx(value, abs=1e-12)
    assert result.sd == sd if sd is None else result.sd == pytest.approx(sd, abs=1e-12)
    assert result.unit == unit
    assert result.where  # every number says where in the paper it is


def test_e1_rates_agree_with_the_turntable_within_a_tenth_of_a_percent():
    # Sec. IV.A.2: the DJ-2500SQ turns at 33.3 and 45 rpm and the MTx reads "within 0.1 %" of that.
    for metric, rpm in (("turntable_rate_33rpm", 33.3), ("turntable_rate_45rpm", 45.0)):
        measured = paper_value("E1", metric, "mtx").value
        assert abs(measured - rpm_to_rad_s(rpm)) / rpm_to_rad_s(rpm) < 0.001


def test_e2_rates_agree_with_45_rpm_within_two_tenths_of_a_percent():
    for device in ("wiimote", "psmove", "phone"):
        measured = paper_value("E2", "turntable_rate_45rpm", device).value
        assert abs(measured - rpm_to_rad_s(45)) / rpm_to_rad_s(45) < 0.002


def test_e4_has_the_eight_numbers_and_complementary_is_best_on_both_devices():
    e4 = paper.paper_results("E4")
    assert len(e4) == 8
    for device in ("mtx", "psmove"):
        errors = {r.metric: r.value for r in e4 if r.device == device}
        assert len(errors) == 4
        assert min(errors, key=errors.get) == "roll_error_complementary"  # Sec. IV.C.1: best for both


def test_e8_mtx_and_move_agree_within_the_stated_2_cm_and_fall_short_of_the_layout():
    mtx = paper_value("E8", "bag_transfer_distance", "mtx").value
    move = paper_value("E8", "bag_transfer_distance", "psmove").value
    layout = paper_value("E8", "bag_transfer_distance", "truth").value
    assert abs(mtx - move) <= paper_value("E8", "bag_transfer_difference", "psmove").value
    assert mtx < layout and move < layout


def test_every_experiment_has_results_and_a_notebook():
    assert list(EXPERIMENTS) == [f"E{i}" for i in range(1, 10)]
    assert {r.experiment for r in PAPER_RESULTS} == set(EXPERIMENTS)
    assert EXPERIMENT_NOTEBOOKS == {
        "E1": "02_turntable_gyro",
        "E2": "02_turntable_gyro",
        "E3": "03_goniometer_accuracy",
        "E4": "04_roll_filter_comparison",
        "E5": "05_range_of_motion",
        "E6": "05_range_of_motion",
        "E7": "06_nine_hole_peg",
        "E8": "07_bean_bag",
        "E9": "08_test_retest",
    }
    assert all(title for title in EXPERIMENTS.values())


def test_keys_are_unique_and_devices_and_units_are_known():
    keys = [r.key for r in PAPER_RESULTS]
    assert len(keys) == len(set(keys))
    assert {r.device for r in PAPER_RESULTS} <= {"mtx", "psmove", "wiimote", "phone", "truth"}
    assert {r.unit for r in PAPER_RESULTS} <= {"rad/s", "deg", "cm", "1"}


def test_results_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PAPER_RESULTS[0].value = 0.0


def test_unknown_metric_lists_the_experiments_known_keys():
    with pytest.raises(KeyError) as info:
        paper_value("E2", "turntable_rate_33rpm", "psmove")
    message = str(info.value)
    for pair in ("turntable_rate_45rpm/wiimote", "turntable_rate_45rpm/psmove", "turntable_rate_45rpm/phone"):
        assert pair in message


def test_unknown_experiment_lists_the_experiments():
    with pytest.raises(KeyError) as info:
        paper_value("E10", "anything", "mtx")
    assert "E10" in str(info.value) and "E1" in str(info.value) and "E9" in str(info.value)
    with pytest.raises(KeyError):
        paper.paper_results("E0")
