"""Simulated protocols: exact truth, device truth consistency, labelled sidecars, deterministic sessions."""

import numpy as np
import pytest

from limbkit import frames
from limbkit.sim import experiments as ex
from limbkit.sim import sensors
from limbkit.sim.site import site_field

G = 9.80665


@pytest.fixture(scope="module")
def rollsweep():
    return ex.simulate_session(ex.protocol("rollsweep"), seed=3)


@pytest.fixture(scope="module")
def turntable45():
    return ex.simulate_session(ex.protocol("turntable45", 1), seed=0)


def _event_mask(recording, label):
    events = recording.events[recording.events.trial_type == label]
    assert len(events), f"no event {label}"
    t = recording.time
    mask = np.zeros(len(t), bool)
    for onset, duration in zip(events.onset, events.duration, strict=True):
        mask |= (t >= onset - 1e-9) & (t <= onset + duration + 1e-9)
    return mask


def test_protocol_layout_matches_the_paper():
    by_task = {}
    for p in ex.protocols():
        by_task.setdefault(p.task, []).append(p)
    assert len(by_task["turntable33"]) == 5 and len(by_task["turntable45"]) == 5  # E1: 5 runs per speed
    gonio = ex.protocol("goniometerRoll")
    labels = [m.tracksys for m in gonio.mounts]
    assert labels == ["mtx1", "mtx2", "mtx3", "mtx4", "psmove1", "psmove2", "wiimote1", "wiimote2"]
    rates = gonio.device_rates_hz()
    assert rates["mtx1"] == 50.0 and rates["psmove1"] == 30.0 and rates["wiimote1"] == 50.0
    plan = gonio.plan()
    poses = [p for p in plan.phases() if p.label.startswith("goniometer_roll_")]
    assert [p.label for p in poses] == [f"goniometer_roll_{a}deg" for a in range(0, 81, 10)]
    assert all(p.duration_s == 30.0 for p in poses)
    assert {m.tracksys for m in ex.protocol("rollsweep").mounts} == {"mtx1", "psmove1"}
    assert "wiimote1" not in {m.tracksys for m in ex.protocol("magcal").mounts}  # no magnetometer


def test_truth_rate_is_a_multiple_of_every_device_rate():
    for p in ex.protocols():
        truth = p.truth_rate_hz()
        for rate in p.device_rates_hz().values():
            assert truth % rate == 0


@pytest.mark.parametrize("axis, index", [("roll", 2), ("pitch", 1), ("yaw", 0)])
def test_goniometer_truth_angles_are_exact(axis, index):
    plan = ex.goniometer_plan(axis)
    traj = plan.sample(10.0)
    for phase in plan.phases():
        if not phase.label.startswith("goniometer_"):
            continue
        nominal = np.radians(float(phase.label.split("_")[2].removesuffix("deg")))
        inside = (traj.time_s >= phase.onset_s) & (traj.time_s < phase.onset_s + phase.duration_s)
        euler = frames.quat_to_euler_zyx(traj.q_gb[inside])
        np.testing.assert_allclose(euler[:, index], nominal, atol=1e-12)
        others = [i for i in range(3) if i != index]
        np.testing.assert_allclose(euler[:, others], 0.0, atol=1e-12)
        assert np.all(traj.omega_b_rad_s[inside] == 0.0)


def test_sixpos_truth_reads_g_on_each_named_axis():
    plan = ex.sixpos_plan()
    traj = plan.sample(10.0)
    f = traj.specific_force()
    for label, up, _north in ex.SIXPOS_POSES:
        phase = next(p for p in plan.phases() if p.label == label)
        inside = (traj.time_s >= phase.onset_s) & (traj.time_s < phase.onset_s + phase.duration_s)
        expected = np.zeros(3)
        expected["xyz".index(up[1])] = G if up[0] == "+" else -G
        np.testing.assert_allclose(f[inside], np.tile(expected, (inside.sum(), 1)), atol=1e-12)


def test_magcal_axes_point_to_magnetic_north_and_south():
    plan = ex.magcal_plan()
    traj = plan.sample(10.0)
    field = site_field()
    m = traj.magnetic_field(field.field_nwu_ut)
    for label, sign in (("mag_x_north", 1), ("mag_x_south", -1)):
        phase = next(p for p in plan.phases() if p.label == label)
        inside = (traj.time_s >= phase.onset_s) & (traj.time_s < phase.onset_s + phase.duration_s)
        np.testing.assert_allclose(m[inside, 0], sign * field.horizontal_ut, rtol=1e-12)
    for label, axis in (("mag_y_north", 1), ("mag_z_north", 2)):
        phase = next(p for p in plan.phases() if p.label == label)
        inside = (traj.time_s >= phase.onset_s) & (traj.time_s < phase.onset_s + phase.duration_s)
        np.testing.assert_allclose(m[inside, axis], field.horizontal_ut, rtol=1e-12)
    tumble = next(p for p in plan.phases() if p.label == "tumble")
    inside = (traj.time_s >= tumble.onset_s) & (traj.time_s < tumble.onset_s + tumble.duration_s)
    directions = m[inside] / np.linalg.norm(m[inside], axis=1, keepdims=True)
    assert np.all(directions.max(axis=0) > 0.9) and np.all(directions.min(axis=0) < -0.9)


def test_turntable_truth_gyro_integrates_to_two_pi_per_revolution(turntable45):
    truth = turntable45.recordings["truth"]
    at_speed = _event_mask(truth, "turntable_45rpm")
    angle = np.trapezoid(truth.vectors("rig", "gyr")[at_speed, 2], truth.time[at_speed])
    assert angle / (2 * np.pi * ex.TURNTABLE_REVOLUTIONS) == pytest.approx(1.0, rel=5e-4)
    np.testing.assert_allclose(truth.vectors("rig", "gyr")[at_speed, 2], 45 * 2 * np.pi / 60, rtol=1e-12)


def test_device_truth_gives_the_centripetal_force_at_the_stated_radius(turntable45):
    truth = turntable45.recordings["truth"]
    device = ex.device_truth(truth, "phone1")
    rate = 45 * 2 * np.pi / 60
    at_speed = _event_mask(turntable45.recordings["phone1"], "turntable_45rpm")
    # Each device lies flat with its x axis pointing away from the spindle.
    np.testing.assert_allclose(device["acc_mps2"][at_speed, 0], -(rate**2) * ex.TURNTABLE_RADIUS_M, rtol=1e-9)
    np.testing.assert_allclose(device["acc_mps2"][at_speed, 2], G, rtol=1e-12)
    np.testing.assert_array_equal(device["time_s"], turntable45.recordings["phone1"].time)


def test_device_output_without_noise_is_its_truth_through_its_own_error_model(turntable45):
    p = ex.protocol("turntable45", 1)
    plan = p.plan()
    mount = next(m for m in p.mounts if m.tracksys == "mtx1")
    options = sensors.SimulationOptions(noise=False, quantize=False)
    recording = ex.simulate_device_recording(p, mount, plan, site_field(), 0, options)
    params = recording.meta["limbkit"]["true_parameters"]
    truth = ex.device_truth(turntable45.recordings["truth"], "mtx1")
    earth = frames.rotate_to_sensor(truth["q_gs"], site_field().earth_rate_nwu_rad_s())
    for kind, true_si in (("acc", truth["acc_mps2"]), ("gyr", truth["gyr_rad_s"] + earth)):
        gain = np.array(params[kind]["gain_matrix"])
        expected = true_si @ gain.T + params[kind]["offset_total"]
        np.testing.assert_allclose(recording.vectors("mtx1", kind), expected, atol=1e-12)
    mag = recording.vectors("mtx1", "mag") * params["mag"]["normalised_by_ut"]
    expected = truth["mag_ut"] @ np.array(params["mag"]["gain_matrix"]).T + params["mag"]["offset_total"]
    np.testing.assert_allclose(mag, expected, atol=1e-9)
    # The orientation output is the MTx's filter model on its own (noise-free here) calibrated data, and close to
    # the truth: what is left are the turn-on biases and misalignments the filter cannot see at once.
    from limbkit.sim import mtx_onboard

    q = recording.vectors("mtx1", "ori")
    expected = mtx_onboard.onboard_orientation(
        *(recording.vectors("mtx1", k) for k in ("acc", "gyr", "mag")),
        recording.fs_hz,
        sensors.onboard_filter_parameters(),
    )
    np.testing.assert_allclose(q, expected, atol=1e-12)
    assert np.degrees(frames.angle_between_quats(q, truth["q_gs"])).max() < 3.0


def test_sidecars_carry_the_synthetic_labels(rollsweep):
    for label, recording in rollsweep.recordings.items():
        own = recording.meta["limbkit"]
        assert own["synthetic"] is True
        assert own["generator"] == "limbkit.sim"
        assert own["seed"] == 3 and own["generator_version"] == ex.SIM_MODEL_VERSION
        assert "simulated" in recording.meta["TaskDescription"]
        assert recording.meta["TaskName"] == "rollsweep"
        if label != "truth":
            assert own["device"] in sensors.DEVICES and "true_parameters" in own
    assert set(rollsweep.recordings["truth"].meta["limbkit"]["mounts"]) == {"mtx1", "psmove1"}


def test_a_unit_keeps_its_parameters_across_protocols(rollsweep, turntable45):
    a = rollsweep.recordings["psmove1"].meta["limbkit"]["true_parameters"]
    b = turntable45.recordings["psmove1"].meta["limbkit"]["true_parameters"]
    seed0 = ex.simulate_session(ex.protocol("rollsweep"), seed=0).recordings["psmove1"].meta["limbkit"]
    assert seed0["true_parameters"]["unit"] == b["unit"]  # same unit, same seed, other protocol
    assert a["unit"] != b["unit"]  # another seed draws another unit
    assert seed0["true_parameters"]["power_up"] != b["power_up"]  # every session is a new power-up


def test_sessions_are_deterministic(rollsweep):
    again = ex.simulate_session(ex.protocol("rollsweep"), seed=3)
    other = ex.simulate_session(ex.protocol("rollsweep"), seed=4)
    for label, recording in rollsweep.recordings.items():
        assert recording.samples.equals(again.recordings[label].samples)
        assert recording.meta == again.recordings[label].meta
        assert recording.events.equals(again.recordings[label].events)
        if label != "truth":
            assert not recording.samples.equals(other.recordings[label].samples)
    assert rollsweep.recordings["truth"].samples.equals(other.recordings["truth"].samples)


def test_written_sessions_are_byte_identical(tmp_path, rollsweep):
    from limbkit.recording import read_recording, write_session

    first = write_session(rollsweep, tmp_path / "a")
    second = write_session(ex.simulate_session(ex.protocol("rollsweep"), seed=3), tmp_path / "b")
    assert [p.name for p in first] == [p.name for p in second]
    for a, b in zip(first, second, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name
    back = read_recording(next(p for p in first if p.name.endswith("tracksys-psmove1_motion.tsv")))
    assert back.samples.equals(rollsweep.recordings["psmove1"].samples)


def test_device_truth_refuses_unknown_devices_and_rates(rollsweep):
    truth = rollsweep.recordings["truth"]
    with pytest.raises(KeyError, match="no mount 'phone1'"):
        ex.device_truth(truth, "phone1")
    with pytest.raises(ValueError, match="does not divide"):
        ex.device_truth(truth, "mtx1", fs_hz=70.0)


def test_unknown_protocol_lists_the_known_ones():
    with pytest.raises(KeyError, match="sixpos"):
        ex.protocol("walking")
