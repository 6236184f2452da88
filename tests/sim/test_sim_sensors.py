"""Device error models: noise levels, ranges, raw formats, sourced parameters, deterministic draws."""

import numpy as np
import pytest

from limbkit import frames
from limbkit.sim import sensors
from limbkit.sim.motion import pose_quaternion, static_trajectory
from limbkit.sim.site import site_field

G = 9.80665
DEG = np.pi / 180
FIELD = site_field()

# Noise densities as SENSORS.md states them (SI), kept here independently of the simulator's table.
NOISE_DENSITY = {
    ("mtx", "acc"): (0.002,) * 3,
    ("mtx", "gyr"): (0.1 * DEG,) * 3,
    ("psmove", "acc"): (3.60e-3, 3.88e-3, 5.85e-3),
    ("psmove", "gyr"): (1.44e-4, 1.24e-4, 1.48e-4),
    ("psmove", "mag"): (0.11,) * 3,
    ("wiimote", "acc"): (280e-6 * G, 280e-6 * G, 350e-6 * G),
    ("wiimote", "gyr"): (1.44e-4, 1.24e-4, 1.48e-4),
    ("phone", "acc"): (220e-6 * G,) * 3,
    ("phone", "gyr"): (0.03 * DEG,) * 3,
    ("phone", "mag"): (0.11,) * 3,
}
MTX_MAG_SIGMA_UT = 0.05  # SENSORS.md §4d: 0.5 mGauss (1 sigma)
RATES = {"mtx": 100.0, "psmove": 30.0, "wiimote": 50.0, "phone": 100.0}
_DEFAULT_OPTIONS = sensors.SimulationOptions()


def _static_truth(n, fs_hz, q=(1.0, 0.0, 0.0, 0.0)):
    return sensors.sensor_truth(static_trajectory(np.arange(n) / fs_hz, q), FIELD)


def _simulate(device, truth, fs_hz, *, seed=0, options=_DEFAULT_OPTIONS):
    unit = sensors.draw_unit(device, sensors.random_stream(seed, "unit", device))
    power_up = sensors.draw_power_up(device, sensors.random_stream(seed, "power-up", device))
    noise = np.random.SeedSequence(seed, spawn_key=sensors.stream_key("noise", device))
    return sensors.simulate_device(device, truth, fs_hz, unit, power_up, noise, tracked_point="imu", options=options)


def _to_si(device, kind, values, params):
    """Device output -> SI with the nominal scales the sidecar documents (not the unit's true gain)."""
    values = np.asarray(values, dtype=float)
    if device == "psmove":
        scale = {
            "acc": params["acc"]["counts_per_mps2"],
            "gyr": params["gyr"]["counts_per_rad_s"],
            "mag": 1.0 / params["mag"]["ut_per_count"],
        }[kind]
        signs = np.array(params["mag"]["raw_axis_signs"]) if kind == "mag" else 1.0
        return values / scale * signs
    if device == "wiimote":
        if kind == "acc":
            return (values - params["acc"]["zero_counts"]) / params["acc"]["counts_per_mps2"]
        return (values - params["gyr"]["zero_counts"]) / params["gyr"]["counts_per_rad_s_slow"]
    if device == "mtx" and kind == "mag":
        return values * params["mag"]["normalised_by_ut"]
    return values


@pytest.mark.parametrize("device, kind", sorted(NOISE_DENSITY) + [("mtx", "mag")])
def test_static_noise_std_matches_density_times_sqrt_half_rate(device, kind):
    fs = RATES[device]
    out = _simulate(device, _static_truth(4000, fs), fs, options=sensors.SimulationOptions(quantize=False))
    y = _to_si(device, kind, out.arrays[("imu", kind)], out.true_parameters)
    std = (y - y.mean(axis=0)).std(axis=0)
    if (device, kind) == ("mtx", "mag"):
        expected = np.full(3, MTX_MAG_SIGMA_UT)
    else:
        expected = np.asarray(NOISE_DENSITY[device, kind]) * np.sqrt(fs / 2)
    np.testing.assert_allclose(std, expected, rtol=0.10)


QUANTISED = [
    ("mtx", "acc", 100.0 / 65536),
    ("mtx", "gyr", 2400 * DEG / 65536),
    ("phone", "acc", 1e-3 * G),
    ("phone", "gyr", 17.5e-3 * DEG),
    ("phone", "mag", 0.3),
    ("psmove", "acc", 6 * G / 32768),
    ("psmove", "gyr", 2000 * DEG / 32768),
    ("psmove", "mag", 1200 / 2048),
    ("wiimote", "gyr", 440 * DEG / 8192),
]


@pytest.mark.parametrize("device, kind, step", QUANTISED)
def test_quantised_noise_adds_one_twelfth_of_the_step_squared(device, kind, step):
    fs = {"psmove": 60.0, "wiimote": 100.0}.get(device, 100.0)
    out = _simulate(device, _static_truth(6000, fs), fs)
    y = _to_si(device, kind, out.arrays[("imu", kind)], out.true_parameters)
    sigma = np.asarray(NOISE_DENSITY[device, kind]) * np.sqrt(fs / 2)
    assert np.all(sigma >= step / 2), "the sqrt(sigma^2 + step^2/12) law needs sigma >= step/2"
    std = (y - y.mean(axis=0)).std(axis=0)
    np.testing.assert_allclose(std, np.sqrt(sigma**2 + step**2 / 12), rtol=0.10)


def test_wiimote_accelerometer_is_quantisation_limited_and_on_its_grid():
    out = _simulate("wiimote", _static_truth(2000, 100.0), 100.0)
    acc = out.arrays[("imu", "acc")]
    assert acc.dtype == np.int64
    assert np.all(acc[:, 1:] % 2 == 0), "Y and Z words have their LSB at 0"
    assert acc.min() >= 0 and acc.max() <= 1023


def test_mtx_orientation_is_its_onboard_filter_on_its_own_data_plus_the_resolution_noise():
    from limbkit.sim import mtx_onboard

    fs = 100.0
    truth = _static_truth(6000, fs, pose_quaternion("+y", "+x"))
    out = _simulate("mtx", truth, fs)
    q = out.arrays[("imu", "ori")]
    error = frames.as_rotation(frames.quat_multiply(q, frames.quat_conjugate(truth.q_gs))).as_rotvec()
    # White part: differences remove the slowly varying error; sigma = 0.05 deg per axis (MT0100P §4.2).
    np.testing.assert_allclose(np.diff(error, axis=0).std(axis=0) / np.sqrt(2), 0.05 * DEG, rtol=0.10)
    # Without noise and rounding the output is the filter model run on the device's own calibrated data.
    quiet = _simulate("mtx", truth, fs, options=sensors.SimulationOptions(noise=False, quantize=False))
    parameters = sensors.onboard_filter_parameters()
    assert parameters.warmup_s == 0.0
    expected = mtx_onboard.onboard_orientation(
        *(quiet.arrays[("imu", k)] for k in ("acc", "gyr", "mag")), fs, parameters
    )
    np.testing.assert_allclose(quiet.arrays[("imu", "ori")], expected, atol=1e-15)
    described = quiet.true_parameters["ori"]
    assert "EKF" in described["model"] and described["filter_parameters"] == parameters.as_dict()
    assert "[assumed]" in described["filter_parameter_sources"]["acc_disturbance_density_mps2"]


def test_wiimote_accelerometer_clips_at_its_three_g_range():
    fs = 100.0
    options = sensors.SimulationOptions(noise=False)
    base = _static_truth(6, fs)
    forces = np.array([[2.0, 0, 0], [2.5, 0, 0], [4.0, 0, 0], [6.0, 0, 0], [-4.0, 0, 0], [-6.0, 0, 0]]) * G
    truth = sensors.SensorTruth(
        base.time_s,
        base.q_gs,
        base.omega_s_rad_s,
        base.earth_rate_s_rad_s,
        forces,
        base.field_s_ut,
        base.field_magnitude_ut,
    )
    out = _simulate("wiimote", truth, fs, options=options)
    x = out.arrays[("imu", "acc")][:, 0]
    assert x[0] < x[1] < x[2]
    assert x[2] == x[3] and x[4] == x[5], "beyond 3 g the output no longer changes"
    params = out.true_parameters
    offset_g = params["acc"]["offset_total"][0] / G
    saturated_g = (x[[2, 4]] - params["acc"]["zero_counts"]) / (params["acc"]["counts_per_mps2"] * G) - offset_g
    np.testing.assert_allclose(saturated_g, [3.0, -3.0], atol=1.0 / 102.4)


def test_motionplus_switches_to_the_fast_range_beyond_440_deg_s():
    fs = 100.0
    base = _static_truth(4, fs)
    rates = np.array([[100.0, 0, 0], [400.0, 0, 0], [1000.0, 0, 0], [-1500.0, 0, 0]]) * DEG
    truth = sensors.SensorTruth(
        base.time_s,
        base.q_gs,
        rates,
        np.zeros((4, 3)),
        base.specific_force_s_mps2,
        base.field_s_ut,
        base.field_magnitude_ut,
    )
    out = _simulate("wiimote", truth, fs, options=sensors.SimulationOptions(noise=False))
    flag = out.arrays[("imu", "flag")][:, 0]
    counts = out.arrays[("imu", "gyr")][:, 0]
    np.testing.assert_array_equal(flag, [0, 0, 1, 1])
    scale = np.where(flag == 1, 8192 / 2000, 8192 / 440)
    rate_deg_s = (counts - 8192) / scale
    np.testing.assert_allclose(rate_deg_s, [100, 400, 1000, -1500], rtol=0.1)  # per-unit scale and offset inside
    assert counts.min() >= 0 and counts.max() <= 16383


def test_psmove_raw_words_are_signed_counts_with_the_magnetometer_y_axis_negated():
    fs = 60.0
    truth = _static_truth(50, fs)
    out = _simulate("psmove", truth, fs, options=sensors.SimulationOptions(noise=False))
    for kind in ("acc", "gyr", "mag"):
        assert out.arrays[("imu", kind)].dtype == np.int64
    mag = out.arrays[("imu", "mag")].astype(float)
    params = out.true_parameters["mag"]
    gain, offset = np.array(params["gain_matrix"]), np.array(params["offset_total"])
    expected_ut = truth.field_s_ut @ gain.T + offset
    np.testing.assert_allclose(mag * params["ut_per_count"] * [1, -1, 1], expected_ut, atol=params["ut_per_count"])
    assert np.all(np.abs(mag) <= 2048)
    acc = out.arrays[("imu", "acc")]
    # z up at rest: about one g of counts on z (offset and scale errors of a few % aside).
    assert acc[:, 2].mean() == pytest.approx(32768 / 6, rel=0.1)


def test_phone_values_are_float32_on_the_lsb_grid():
    out = _simulate("phone", _static_truth(300, 100.0), 100.0)
    for kind, step in (("acc", 1e-3 * G), ("gyr", 17.5e-3 * DEG), ("mag", 0.3)):
        values = out.arrays[("imu", kind)]
        # A logging app writes the float32 as its shortest decimal; reading that text gives these float64s.
        as_text = values.astype(np.float32).astype(str)
        np.testing.assert_array_equal(values, as_text.astype(np.float64))
        assert (
            max(len(t.lstrip("-").replace(".", "").lstrip("0")) for t in as_text.ravel()) <= 9
        )  # float32: <= 9 digits
        np.testing.assert_allclose(values / step, np.round(values / step), atol=1e-4)


def test_mtx_outputs_carry_six_decimals_and_a_unit_field():
    out = _simulate("mtx", _static_truth(200, 100.0), 100.0)
    for kind in ("acc", "gyr", "mag", "ori"):
        values = out.arrays[("imu", kind)]
        np.testing.assert_array_equal(values, np.round(values, 6))
    assert np.linalg.norm(out.arrays[("imu", "mag")], axis=1).mean() == pytest.approx(1.0, abs=0.01)
    np.testing.assert_allclose(np.linalg.norm(out.arrays[("imu", "ori")], axis=1), 1.0, atol=3e-6)


def test_static_gyro_reads_the_earth_rate_plus_its_bias_without_noise():
    fs = 100.0
    truth = _static_truth(10, fs)
    out = _simulate("mtx", truth, fs, options=sensors.SimulationOptions(noise=False, quantize=False))
    params = out.true_parameters["gyr"]
    expected = truth.earth_rate_s_rad_s @ np.array(params["gain_matrix"]).T + params["offset_total"]
    np.testing.assert_allclose(out.arrays[("imu", "gyr")], expected, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(truth.earth_rate_s_rad_s, axis=1), 7.292115e-5)


def test_error_model_table_rows_have_sources_and_known_draw_rules():
    table = sensors.error_model_table()
    assert list(table.columns[:6]) == ["device", "sensor", "parameter", "value", "unit", "source"]
    assert set(table["device"]) == set(sensors.DEVICES)
    assert table["source"].str.len().min() > 10
    assert set(table["draw"]) <= {"fixed", "uniform", "normal", "angle"}
    assert set(table["scope"]) <= {"model", "unit", "power-up", "sample"}
    assert not table.duplicated(["device", "sensor", "parameter"]).any()
    # A datasheet row SENSORS.md marks [unverified] keeps the tag; a measured stand-in says so.
    assert "[unverified]" in sensors.parameter("wiimote", "acc", "noise_density").source
    assert "[stand-in]" in sensors.parameter("psmove", "gyr", "noise_density").source
    assert "[assumed]" in sensors.parameter("psmove", "acc", "counts_per_unit").source
    assert "[stand-in]" in sensors.parameter("mtx", "gyr", "turn_on_bias").source
    assert "[assumed]" in sensors.parameter("mtx", "ori", "filter_acc_disturbance_density").source
    # Facts stated in SENSORS.md.
    assert sensors.parameter("mtx", "gyr", "noise_density").value == pytest.approx(0.1 * DEG)
    assert sensors.parameter("wiimote", "acc", "range").value == pytest.approx(3 * G)
    assert sensors.parameter("wiimote", "gyr", "counts_per_unit_slow").value == pytest.approx(8192 / 440 / DEG)


def test_every_stochastic_parameter_is_in_the_table():
    for device in sensors.DEVICES:
        unit = sensors.draw_unit(device, np.random.default_rng(0))
        table = sensors.error_model_table()
        own = table[(table.device == device) & (table.scope == "unit")]
        for sensor in {s for s in own.sensor if s != "device"}:
            assert sensor in unit


def test_per_unit_draws_are_deterministic_and_keyed():
    a = sensors.draw_unit("psmove", sensors.random_stream(7, "unit", "psmove1"))
    b = sensors.draw_unit("psmove", sensors.random_stream(7, "unit", "psmove1"))
    c = sensors.draw_unit("psmove", sensors.random_stream(7, "unit", "psmove2"))
    d = sensors.draw_unit("psmove", sensors.random_stream(8, "unit", "psmove1"))
    assert a == b
    assert a != c and a != d


def test_same_seed_same_output_and_different_seed_different_output():
    truth = _static_truth(500, 100.0, pose_quaternion("-x", "+z"))
    for device in sensors.DEVICES:
        one = _simulate(device, truth, 100.0, seed=3)
        two = _simulate(device, truth, 100.0, seed=3)
        other = _simulate(device, truth, 100.0, seed=4)
        for key in one.arrays:
            np.testing.assert_array_equal(one.arrays[key], two.arrays[key])
        assert any(not np.array_equal(one.arrays[k], other.arrays[k]) for k in one.arrays)
        assert one.true_parameters == two.true_parameters


def test_sample_rates_follow_the_paper():
    assert sensors.sample_rate_hz("psmove", 1) == 60.0
    assert sensors.sample_rate_hz("psmove", 2) == 30.0
    assert sensors.sample_rate_hz("wiimote", 1) == 100.0
    assert sensors.sample_rate_hz("wiimote", 2) == 50.0
    assert sensors.sample_rate_hz("mtx", 4, goniometer=True) == 50.0
    with pytest.raises(ValueError, match="unknown device"):
        sensors.sample_rate_hz("kinect")
