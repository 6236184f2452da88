"""Acceptance of limbkit's calibration on the digital twin: recovered parameters against the twin's true ones.

The recordings are the twin's raw dataset (``data/raw``: six-position, magnetometer and turntable sessions); the
truth reaches the checks only as data, from each device sidecar's ``meta["limbkit"]["true_parameters"]`` (the
unit's drawn gain matrix ``G`` and offset, in SI; the raw output is ``zero + k (G x + offset)`` with ``k`` the
device's counts per SI unit) and from the ``truth`` recording. Where the raw data cannot support a bound (the Wii
Remote's 10-bit accelerometer), the test asserts what the data can support, says why, and shows with the same
code on the same session simulated without ADC rounding that the bound is then met.

Bounds: accelerometer scale within 0.2 % and offset within 0.02 m/s^2; gyro offset within 3 x its
noise floor for the recording length; gyro scale within 0.2 %; magnetometer field norm within 1 % of 1 over the
tumble after the ellipsoid calibration, with the paper's diagonal model beside it.
"""

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit.calibration import dataset as ds
from limbkit.calibration import magnetometer_scale_offset
from limbkit.frames import GRAVITY_MPS2
from limbkit.recording import read_recording
from limbkit.sim import experiments, sensors
from limbkit.sim.experiments import device_truth
from limbkit.sim.site import DEFAULT_SITE, site_field

RAW = Path(__file__).resolve().parents[2] / "data" / "raw"
MOTION = RAW / "sub-bench" / "motion"
SIXPOS = MOTION / "sub-bench_task-sixpos_tracksys-psmove1_motion.tsv"

pytestmark = pytest.mark.skipif(
    not SIXPOS.is_file(),
    reason=f"the twin's raw dataset is not in {RAW}; regenerate it with `make data` (limbkit simulate --out data/raw)",
)

UNITS = ("psmove1", "psmove2", "wiimote1", "wiimote2", "phone1")
ON_TURNTABLE = ("psmove1", "wiimote1", "phone1")
WITH_MAGNETOMETER = ("psmove1", "psmove2", "phone1")


@functools.cache
def load(task, tracksys, run=None):
    """A raw recording of the twin, read once per test session (the tests only read them)."""
    stem = f"sub-bench_task-{task}_tracksys-{tracksys}" + (f"_run-{run}" if run else "")
    return read_recording(MOTION / f"{stem}_motion.tsv")


@pytest.fixture(scope="module")
def calibrations():
    out = {}
    for unit in UNITS:
        turntable = (
            [
                (f"{task} run {run}", load(task, unit, run))
                for task in ("turntable33", "turntable45")
                for run in range(1, 6)
            ]
            if unit in ON_TURNTABLE
            else []
        )
        magcal = load("magcal", unit) if unit in WITH_MAGNETOMETER else None
        sixpos = load("sixpos", unit)
        out[unit] = (sixpos, ds.calibrate_unit(sixpos, turntable=turntable, magcal=magcal, date="2015-07-01"))
    return out


def truth_of(recording, kind):
    """(true sensitivity per axis in input units per SI unit, true raw bias, counts per SI, parameters)."""
    parameters = recording.meta["limbkit"]["true_parameters"][kind]
    gain = np.array(parameters["gain_matrix"])
    if kind == "gyr" and "counts_per_rad_s_slow" in parameters:
        per_si, zero = 180.0 / math.pi, 0.0  # limbkit decodes MotionPlus counts to deg/s first
    else:
        per_si = parameters.get(f"counts_per_{'mps2' if kind == 'acc' else 'rad_s'}", 1.0)
        zero = parameters.get("zero_counts", 0.0)
    sensitivity = np.linalg.norm(per_si * gain, axis=1)
    bias = zero + per_si * np.array(parameters["offset_total"])
    return sensitivity, bias, per_si, parameters


def acc_errors(recording, sensor):
    sensitivity, bias, _, _ = truth_of(recording, "acc")
    return sensor.sensitivity / sensitivity - 1.0, sensor.matrix @ (sensor.bias - bias)


@pytest.mark.parametrize("unit", ["psmove1", "psmove2", "phone1"])
def test_accelerometer_scale_within_0p2_percent_and_offset_within_0p02(calibrations, unit):
    recording, calibration = calibrations[unit]
    scale_error, offset_error = acc_errors(recording, calibration.sensors["acc"])
    assert np.all(np.abs(scale_error) < 0.002), scale_error
    assert np.all(np.abs(offset_error) < 0.02), offset_error


@pytest.mark.parametrize("unit", ["wiimote1", "wiimote2"])
def test_wiimote_accelerometer_within_what_its_10_bit_counts_allow(calibrations, unit):
    """The 0.2 % / 0.02 m/s^2 bounds are out of reach for the Wii Remote: what is asserted instead, and why.

    One count of the ADXL330 in the Wii is 1/102.4 g = 0.096 m/s^2, and the y and z words step by 2 counts
    (0.19 m/s^2); its noise (280-350 ug/sqrt(Hz), 0.014 m/s^2 per sample at 50 Hz) is a seventh of a count, so a
    face held still reads nearly one value throughout and averaging cannot remove the rounding: each face mean
    is off by up to half a step. The offset (mean of the up and down faces) is then off by up to half a step
    (0.048 m/s^2 on x, 0.096 on y and z) and the scale (their difference over 2 g) by up to one step over the
    span of 2 g (0.5 % on x, 1 % on y and z). Those are asserted, plus the averaged noise and the housing tilt
    (1 - cos 1 deg = 0.015 %). Measured: scale errors up to 0.38 % (wiimote2 z), offsets up to 0.039 m/s^2
    (wiimote1 y); with the rounding switched off the same code meets 0.2 % and 0.02 m/s^2
    (test_wiimote_without_adc_rounding_meets_the_bounds).
    """
    recording, calibration = calibrations[unit]
    scale_error, offset_error = acc_errors(recording, calibration.sensors["acc"])
    _, _, counts_per_mps2, parameters = truth_of(recording, "acc")
    step = np.array(parameters["lsb_counts"], dtype=float)
    n_per_face = min(b - a for a, b in calibration.segments.values())
    averaged_noise = 4.0 * np.array(parameters["noise_sigma_per_sample"]) * counts_per_mps2 / math.sqrt(n_per_face)
    span_counts = 2.0 * GRAVITY_MPS2 * counts_per_mps2 * np.diag(parameters["gain_matrix"])
    assert np.all(
        np.abs(offset_error) <= (step / 2 + averaged_noise) / (counts_per_mps2 * np.diag(parameters["gain_matrix"]))
    ), offset_error
    assert np.all(np.abs(scale_error) <= (step + 2 * averaged_noise) / span_counts + 2e-4), scale_error


def test_wiimote_without_adc_rounding_meets_the_bounds():
    """The same six-position session of both Wii Remotes simulated without rounding to counts: 0.2 %, 0.02 m/s^2.

    This shows that the looser Wii bounds above come from the 10-bit words, not from the method; the gyro scale
    from the moves between the poses (no turntable) meets 0.2 % here too.
    """
    protocol = experiments.protocol("sixpos")
    plan = protocol.plan()
    field = site_field(DEFAULT_SITE)
    for unit in ("wiimote1", "wiimote2"):
        mount = next(m for m in protocol.mounts if m.tracksys == unit)
        recording = experiments.simulate_device_recording(
            protocol, mount, plan, field, 0, sensors.SimulationOptions(quantize=False)
        )
        found = ds.six_position(recording)
        scale_error, offset_error = acc_errors(recording, found.acc)
        assert np.all(np.abs(scale_error) < 0.002), (unit, scale_error)
        assert np.all(np.abs(offset_error) < 0.02), (unit, offset_error)
        gyro = ds.gyro_calibration(recording, [], found)
        sensitivity, _, _, _ = truth_of(recording, "gyr")
        assert np.all(np.abs(gyro.sensitivity / sensitivity - 1.0) < 0.002), (unit, gyro.sensitivity / sensitivity)


def earth_rate_over_poses(recording, calibration, unit):
    """Mean Earth rate sensed by the unit's gyro over the six faces (rad/s, sensor axes), from the truth."""
    truth = load("sixpos", "truth")
    earth_nwu = np.array(truth.meta["limbkit"]["site"]["earth_rate_nwu_rad_s"])
    q_gs = device_truth(truth, unit)["q_gs"]
    samples = np.concatenate([np.arange(a, b) for a, b in calibration.segments.values()])
    return frames.rotate_to_sensor(q_gs[samples], np.broadcast_to(earth_nwu, (len(samples), 3))).mean(axis=0), samples


@pytest.mark.parametrize("unit", UNITS)
def test_gyro_offset_within_three_noise_floors(calibrations, unit):
    """Eq. 20 against the truth, within 3 x the noise floor of a recording this long.

    What the offset of eq. 20 measures is the zero-rate output during the faces: the unit's offset and turn-on
    bias (``offset_total``), plus the bias random walk since power-up (mean over the faces' samples), plus the
    Earth's rotation the gyro senses, averaged over the faces (about 3e-5 rad/s on x for this protocol; the
    offset is the calibration's, so it keeps it). The noise floor combines the white-noise standard error of the
    mean the calibration itself reports with the random walk's uncertainty: given its value at the end of the
    recording (``drift_end``), a random walk from zero is a Brownian bridge, whose mean over the face samples has
    the expectation ``drift_end * mean(t) / T`` and the variance ``K^2 mean_ij(min(t_i, t_j) - t_i t_j / T)``.
    """
    recording, calibration = calibrations[unit]
    gyro = calibration.sensors["gyr"]
    _, bias, per_si, parameters = truth_of(recording, "gyr")
    earth, samples = earth_rate_over_poses(recording, calibration, unit)
    time = recording.time[samples]
    end = recording.time[-1]
    expected_drift = np.array(parameters["drift_end"]) * time.mean() / end
    grid = time[:: max(1, len(time) // 400)]
    bridge = np.mean(np.minimum.outer(grid, grid) - np.outer(grid, grid) / end)
    random_walk_sd = np.array(parameters["bias_random_walk"]) * math.sqrt(bridge)
    white_sd = np.array(gyro.residuals["offset_standard_error"]) / per_si
    floor = np.sqrt(white_sd**2 + random_walk_sd**2)
    error = (gyro.bias - bias) / per_si - np.array(parameters["gain_matrix"]) @ earth - expected_drift
    assert np.all(np.abs(error) <= 3.0 * floor), (error, floor)
    # The floor is a few 1e-5 rad/s (a few thousandths of a deg/s), far below the offsets calibrated away.
    assert np.all(floor < 1e-4) and np.all(np.abs(np.array(parameters["offset_total"])) > 10 * floor)


@pytest.mark.parametrize("unit", ON_TURNTABLE)
def test_gyro_scale_on_the_turntable_axis_within_0p2_percent(calibrations, unit):
    recording, calibration = calibrations[unit]
    sensitivity, _, _, _ = truth_of(recording, "gyr")
    gyro = calibration.sensors["gyr"]
    assert "eq. 25" in gyro.method
    assert abs(gyro.sensitivity[2] / sensitivity[2] - 1.0) < 0.002
    # Physical check: every 33 1/3 and 45 rpm run, its own rest output removed, turns at the table's rate within
    # 0.2 %. (With the six-position offset instead, each run also carries the difference of its power-up's turn-on
    # bias, 0.1 % of 4.7 rad/s for one sigma: that is E2's spread, in notebook 02.)
    for task in ("turntable33", "turntable45"):
        for run in range(1, 6):
            measured = ds.measure_turntable_run(load(task, unit, run))
            rate = np.linalg.norm(gyro.matrix @ (measured.spin_mean - measured.rest_mean))
            assert abs(rate / measured.rate_radps - 1.0) < 0.002, (task, run, rate)


@pytest.mark.parametrize("unit", ["psmove1", "psmove2", "phone1"])
def test_gyro_scale_from_the_six_position_moves_within_0p2_percent(calibrations, unit):
    recording, calibration = calibrations[unit]
    sensitivity, _, _, _ = truth_of(recording, "gyr")
    gyro = calibration.sensors["gyr"]
    assert "gravity matching" in gyro.method
    np.testing.assert_array_less(np.abs(gyro.sensitivity / sensitivity - 1.0), 0.002)


@pytest.mark.parametrize("unit", ["wiimote1", "wiimote2"])
def test_wiimote_gyro_scale_from_the_moves_within_what_its_accelerometer_allows(calibrations, unit):
    """Gravity matching needs the direction of gravity in each pose; the Wii's rounded counts give it only to
    about half a step over 1 g (y, z: 1/102.4 rad = 0.56 deg), and a 90 deg move then carries up to 0.6 deg / 90 deg
    = 0.7 % into a scale. Asserted: 1 % on the axes calibrated by the moves (measured: up to 0.46 %, wiimote2 y);
    the turntable axis (wiimote1 z) meets 0.2 % above, and without the rounding every axis meets 0.2 %
    (test_wiimote_without_adc_rounding_meets_the_bounds).
    """
    recording, calibration = calibrations[unit]
    sensitivity, _, _, _ = truth_of(recording, "gyr")
    gyro = calibration.sensors["gyr"]
    moved = [0, 1] if unit in ON_TURNTABLE else [0, 1, 2]
    np.testing.assert_array_less(np.abs(gyro.sensitivity[moved] / sensitivity[moved] - 1.0), 0.01)


def _true_raw_field(recording, unit):
    """The unit's raw magnetometer output for the true field, without noise or rounding (input units)."""
    truth = load("magcal", "truth")
    parameters = recording.meta["limbkit"]["true_parameters"]["mag"]
    field = device_truth(truth, unit)["mag_ut"]
    raw = field @ np.array(parameters["gain_matrix"]).T + np.array(parameters["offset_total"])
    if "ut_per_count" in parameters:
        raw = raw / parameters["ut_per_count"] * np.array(parameters["raw_axis_signs"])
    return raw, field, truth.meta["limbkit"]["site"]


@pytest.mark.parametrize("unit", WITH_MAGNETOMETER)
def test_magnetometer_ellipsoid_field_norm_within_1_percent_over_the_tumble(calibrations, unit):
    """|m| after the ellipsoid calibration over the tumble, with the paper's diagonal model beside it.

    The calibration is judged on the true field through the unit's true soft and hard iron (what the sensor would
    read without noise), because the recorded samples carry 0.9 % (Move, 30 Hz) to 1.6 % (phone, 100 Hz) of white
    noise per sample, more than the bound itself; on the recorded samples the error is asserted to be that noise.
    The paper's model (eq. 21-24: per-axis scale and offset from each axis pointed north and south, normalised
    with the site's inclination from the IGRF) cannot undo the soft iron's coupling (off-diagonal terms of
    1.65 % RMS in the twin): its error is reported beside the ellipsoid's and must be larger.
    """
    magcal = load("magcal", unit)
    _, calibration = calibrations[unit]
    sensor = calibration.sensors["mag"]
    raw, field, site = _true_raw_field(magcal, unit)
    tumble = ds.event_mask(magcal, lambda t: t == "tumble")
    norms = np.linalg.norm(sensor.apply(raw[tumble]), axis=1)
    assert np.max(np.abs(norms - 1.0)) < 0.01
    # The calibrated field points the true way too (the axis reversed in the PS Move's words is found).
    cosine = np.sum(sensor.apply(raw[tumble]) * field[tumble], axis=1) / norms / np.linalg.norm(field[tumble], axis=1)
    assert np.degrees(np.arccos(np.clip(cosine, -1, 1))).max() < 0.5
    # On the recorded samples, the error is the sensor noise: sigma along the field, plus the rounding step.
    parameters = magcal.meta["limbkit"]["true_parameters"]["mag"]
    step_ut = parameters.get("ut_per_count", parameters.get("quantisation_step", 0.0))
    noise = math.hypot(parameters["noise_sigma_per_sample"][0], step_ut / math.sqrt(12)) / site["magnitude_uT"]
    assert sensor.residuals["field_norm_rms_error"] < 1.2 * noise
    # The paper's diagonal model on the same true field.
    signs = np.array(sensor.residuals["axis_signs"])
    readings = {}
    for axis, name in enumerate("xyz"):
        for direction in ("north", "south"):
            mask = ds.event_mask(magcal, lambda t, n=name, d=direction: t == f"mag_{n}_{d}")
            readings[(axis, direction)] = signs[axis] * raw[mask].mean(axis=0)[axis]
    paper = magnetometer_scale_offset(
        [readings[(a, "north")] for a in range(3)],
        [readings[(a, "south")] for a in range(3)],
        math.radians(site["inclination_deg"]),
    )
    paper_norms = np.linalg.norm(paper.apply(raw[tumble] * signs), axis=1)
    assert np.max(np.abs(paper_norms - 1.0)) > np.max(np.abs(norms - 1.0))


@pytest.mark.parametrize("unit", UNITS)
def test_the_moves_find_how_far_the_sensor_sits_askew_in_its_housing(calibrations, unit):
    """The rotation fitted between the gyro's axes and the Ferraris accelerometer's (the housing's faces) is the
    unit's mounting misalignment in its housing (the twin's truth: up to 1 deg for a Wii Remote, none for the Move
    and the phone), to within the Wii's accelerometer rounding (0.1 deg measured)."""
    truth = load("sixpos", "truth").meta["limbkit"]["mounts"][unit]
    q = frames.quat_multiply(
        frames.quat_conjugate(np.array(truth["q_rig_sensor_nominal_wxyz"])), np.array(truth["q_rig_sensor_wxyz"])
    )
    true_rotation = frames.as_rotation(q)
    _, calibration = calibrations[unit]
    fitted = Rotation.from_rotvec(calibration.sensors["gyr"].residuals["frame_rotation_vector_rad"])
    difference_deg = math.degrees((fitted * true_rotation.inv()).magnitude())
    assert difference_deg < (0.2 if unit.startswith("wiimote") else 0.05), difference_deg


def test_misalignment_method_expresses_the_gyro_in_the_accelerometers_frame():
    """``method="misalignment"``: the Ferraris accelerometer (housing frame) and the gyro turned into it by the
    fitted rotation; a rate about the housing's axis then reads on that axis alone."""
    sixpos = load("sixpos", "wiimote2")
    calibration = ds.calibrate_unit(sixpos, method="misalignment", date="2015-07-01")
    acc, gyr = calibration.sensors["acc"], calibration.sensors["gyr"]
    assert acc.model == "misalignment" and gyr.model == "misalignment"
    frame = gyr.matrix @ np.diag(gyr.sensitivity)  # matrix = F diag(1 / sensitivity)
    np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-12)  # a rotation
    # The rotation is the one fitted with the moves, and the scales those of the paper method's gravity matching.
    paper = ds.calibrate_unit(sixpos, method="paper", date="2015-07-01").sensors["gyr"]
    np.testing.assert_allclose(gyr.sensitivity, paper.sensitivity, rtol=1e-9)
