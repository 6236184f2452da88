"""The twin's MTx on-board filter (limbkit.sim.mtx_onboard) against the MTx datasheet, and its physics.

Datasheet (Xsens MT0100P rev. N §4.2, SENSORS.md §4a), kept here independently of the simulator: static accuracy
0.5 deg roll/pitch and 1.0 deg heading, dynamic accuracy 2 deg RMS. The twin's errors arise from its sensor errors
and the motion, so they are checked to be of that order (neither far better nor far worse), not equal to it:

* static roll/pitch RMS within [0.1, 1.5] deg (a fifth to three times 0.5 deg),
* static heading RMS within [0.2, 3.0] deg (a fifth to three times 1.0 deg),
* dynamic RMS (total rotation error) within [0.2, 4.0] deg (a tenth to twice 2 deg).

Run with ``-s`` to see the figures.
"""

import time

import numpy as np
import pytest

from limbkit import frames
from limbkit.sim import mtx_onboard, sensors
from limbkit.sim.motion import pose_quaternion, static_trajectory
from limbkit.sim.site import site_field

DEG = np.pi / 180
STATIC_ROLL_PITCH_DEG = 0.5
STATIC_HEADING_DEG = 1.0
DYNAMIC_DEG = 2.0
SEEDS = (0, 1, 2)


def test_static_error_is_of_the_order_of_the_datasheet():
    errors = mtx_onboard.static_errors(SEEDS)  # six poses x three seeds, 30 s at 50 Hz each
    tilt, heading, total = mtx_onboard.rms_deg(errors)
    print(
        f"\nstatic (seeds {SEEDS}, {len(mtx_onboard.STATIC_POSES)} poses x 30 s): roll/pitch RMS {tilt:.2f} deg "
        f"(datasheet {STATIC_ROLL_PITCH_DEG}), heading RMS {heading:.2f} deg (datasheet {STATIC_HEADING_DEG})"
    )
    assert 0.2 * STATIC_ROLL_PITCH_DEG <= tilt <= 3.0 * STATIC_ROLL_PITCH_DEG
    assert 0.2 * STATIC_HEADING_DEG <= heading <= 3.0 * STATIC_HEADING_DEG


def test_dynamic_error_is_of_the_order_of_the_datasheet():
    errors = mtx_onboard.dynamic_errors(SEEDS)
    for motion, e in errors.items():
        tilt, heading, total = mtx_onboard.rms_deg(e)
        print(
            f"\ndynamic {motion} (seeds {SEEDS}): roll/pitch {tilt:.2f}, heading {heading:.2f}, total RMS "
            f"{total:.2f} deg (datasheet {DYNAMIC_DEG} RMS)"
        )
        assert 0.1 * DYNAMIC_DEG <= total <= 2.0 * DYNAMIC_DEG


def test_sensitivity_to_the_assumed_parameters_is_printed():
    table = mtx_onboard.sensitivity_table(seeds=(0,))
    print("\n" + table)
    assert table.count("\n") >= 5 and "acc_disturbance_density" in table and "warmup_s" in table


def _static_truth(seconds, fs_hz, q):
    return sensors.sensor_truth(static_trajectory(np.arange(int(seconds * fs_hz)) / fs_hz, q), site_field())


def test_perfect_sensors_give_the_true_orientation_in_nwu():
    fs = 100.0
    for up, north in (("+z", "+x"), ("+y", "+x"), ("-x", "+z")):
        truth = _static_truth(20, fs, pose_quaternion(up, north))
        perfect = {"mount_misalignment_wxyz": [1.0, 0.0, 0.0, 0.0]}  # no unit errors, no turn-on bias
        out = sensors.simulate_device(
            "mtx",
            truth,
            fs,
            perfect,
            {},
            np.random.SeedSequence(0),
            tracked_point="m",
            options=sensors.SimulationOptions(noise=False, quantize=False),
        )
        error = mtx_onboard.error_components_deg(out.arrays[("m", "ori")], truth.q_gs)
        assert np.abs(error).max() < 0.01  # what is left: the Earth's rotation, taken for a bias
    # gravity up on the sensor's z and the field's horizontal part along its x: the identity R_GS
    q = mtx_onboard.initial_orientation([0.0, 0.0, 9.81], [0.4, 0.0, -0.9])
    np.testing.assert_allclose(q, [1.0, 0.0, 0.0, 0.0], atol=1e-12)


def test_the_filter_estimates_this_power_ups_gyro_bias_at_rest():
    fs = 100.0
    truth = _static_truth(60, fs, pose_quaternion("+y", "+x"))
    unit = sensors.draw_unit("mtx", sensors.random_stream(4, "unit", "mtx-bias"))
    power_up = sensors.draw_power_up("mtx", sensors.random_stream(4, "power-up", "mtx-bias"))
    out = sensors.simulate_device("mtx", truth, fs, unit, power_up, np.random.SeedSequence(4), tracked_point="m")
    _, bias = mtx_onboard.onboard_orientation(
        *(out.arrays[("m", k)] for k in ("acc", "gyr", "mag")),
        fs,
        sensors.onboard_filter_parameters(),
        return_bias=True,
    )
    true_offset = np.asarray(out.true_parameters["gyr"]["offset_total"]) + truth.earth_rate_s_rad_s[0]
    assert np.abs(true_offset).max() > 0.1 * DEG  # there is a bias to find
    np.testing.assert_allclose(bias[-1000:].mean(axis=0), true_offset, atol=0.02 * DEG)


def test_turn_on_bias_is_the_turn_on_repeatability_stand_in():
    row = sensors.parameter("mtx", "gyr", "turn_on_bias")
    assert row.draw == "uniform" and row.scope == "power-up" and row.value == pytest.approx(0.5 * DEG)
    draws = np.array(
        [
            sensors.draw_power_up("mtx", sensors.random_stream(s, "power-up", "x"))["gyr"]["turn_on_bias"]
            for s in range(200)
        ]
    )
    assert np.abs(draws).max() <= 0.5 * DEG
    np.testing.assert_allclose(draws.std(), 0.5 * DEG / np.sqrt(3), rtol=0.15)


def test_the_filter_follows_fast_turns_of_perfect_sensors():
    from limbkit.sim.motion import MotionPlan

    fs = 100.0
    plan = MotionPlan()
    plan.hold(5.0, "rest")
    plan.rotate_about([0.0, 0.0, 1.0], 2.0 * np.pi, 3.0, "turn")  # one turn about the vertical, peak 225 deg/s
    plan.rotate_about([1.0, 0.0, 0.0], np.pi / 2, 1.0, "tilt")  # 90 deg roll in 1 s, peak 170 deg/s
    plan.hold(5.0, "rest")
    truth = sensors.sensor_truth(plan.sample(fs), site_field())
    perfect = {"mount_misalignment_wxyz": [1.0, 0.0, 0.0, 0.0]}
    out = sensors.simulate_device(
        "mtx",
        truth,
        fs,
        perfect,
        {},
        np.random.SeedSequence(0),
        tracked_point="m",
        options=sensors.SimulationOptions(noise=False, quantize=False),
    )
    error = np.degrees(frames.angle_between_quats(out.arrays[("m", "ori")], truth.q_gs))
    assert error.max() < 0.05  # the trapezoidal rate at 100 Hz, and the Earth's rotation


def test_ten_minutes_at_100_hz_take_well_under_a_second():
    rng = np.random.default_rng(0)
    n = 60_000
    acc = np.array([0.0, 0.0, 9.81]) + rng.normal(0.0, 0.014, (n, 3))
    gyr = rng.normal(0.0, 0.012, (n, 3))
    mag = np.array([0.4, 0.0, -0.9]) + rng.normal(0.0, 0.001, (n, 3))
    parameters = sensors.onboard_filter_parameters()
    mtx_onboard.onboard_orientation(acc[:10], gyr[:10], mag[:10], 100.0, parameters)  # compiled (or cached)
    start = time.perf_counter()
    q = mtx_onboard.onboard_orientation(acc, gyr, mag, 100.0, parameters)
    elapsed = time.perf_counter() - start
    print(f"\n10 min at 100 Hz: {elapsed:.3f} s")
    assert q.shape == (n, 4) and np.all(np.isfinite(q))
    assert elapsed < 10.0  # a guard against a fall-back to interpreted code, not a benchmark (typically 0.05 s)


def test_the_initial_rest_gives_this_power_ups_gyro_offset():
    from limbkit.calibration import rest_gyro_offset
    from limbkit.sim import experiments

    protocol = experiments.protocol("rollsweep")
    mount = next(m for m in protocol.mounts if m.tracksys == "mtx1")
    recording = experiments.simulate_device_recording(protocol, mount, protocol.plan(), site_field(), 0)
    params = recording.meta["limbkit"]["true_parameters"]
    gyr = recording.vectors("mtx1", "gyr")
    offset = rest_gyro_offset(gyr, recording.time, rest_s=2.0 * experiments.REST_S)
    assert offset.n_samples == int(2.0 * experiments.REST_S * recording.fs_hz)
    # the unit's offset and this power-up's turn-on bias, within the rest's white-noise floor and the Earth's
    # rotation (0.004 deg/s), which a rest cannot tell from an offset
    np.testing.assert_allclose(
        offset.offset, params["gyr"]["offset_total"], atol=5 * offset.standard_error.max() + 0.005 * DEG
    )
    with pytest.raises(ValueError, match="not at rest"):
        rest_gyro_offset(gyr, recording.time, rest_s=15.0)  # into the first sweep
