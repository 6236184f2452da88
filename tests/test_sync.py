"""Synchronisation: eq. 26 onsets on the arm twin, resampling, cross-correlation refinement within 5 ms."""

import math

import numpy as np
import pytest

from limbkit import frames, sync
from limbkit.sim import arm, sensors

DEG = math.pi / 180.0


def _plan():
    plan = arm.JointPlan(arm.hanging_posture(0.0))
    plan.hold(4.0, "rest")
    plan.move_to([0.0, 60 * DEG, 0.0, 30 * DEG, 0.0], 1.5, "abduction")
    plan.hold(1.0, "hold_abducted")
    plan.move_to(arm.hanging_posture(0.0), 1.5, "adduction")
    plan.hold(3.0, "rest")
    return plan


def _session(mounts, options):
    protocol = arm.ArmProtocol(
        "syncTest", None, "E5", "simulated sync test", mounts, lambda seed: _plan(), "2015-07-01T00:00:00"
    )
    return arm.simulate_arm_session(protocol, seed=11, options=options)


@pytest.fixture(scope="module")
def noise_free():
    options = sensors.SimulationOptions(noise=False, quantize=False)
    return _session(arm.two_segment_devices(), options), _session(arm.phone_devices(), options)


@pytest.fixture(scope="module")
def noisy():
    return _session(arm.two_segment_devices(), None), _session(arm.phone_devices(), None)


def rates(recording) -> np.ndarray:
    """Angular rate in rad/s: Move counts at the nominal scale (a 2 % scale error does not move an onset)."""
    gyr = recording.vectors(recording.tracksys, "gyr").astype(float)
    if recording.meta["limbkit"]["device"] == "psmove":
        gyr = gyr / sensors.PSMOVE_GYR_COUNTS_PER_RAD_S
    return gyr


def true_motion_samples(session, tracksys):
    """The first and last sample of the arm's motion on the device's clock (fractional sample numbers)."""
    truth = session.recordings["truth"]
    events = truth.events[truth.events.trial_type != "rest"]
    start, stop = events.onset.min(), (events.onset + events.duration).max()
    mount = truth.meta["limbkit"]["mounts"][tracksys]
    offset, fs = mount["clock_start_offset_s"], mount["sample_rate_hz"]
    return (start - offset) * fs, (stop - offset) * fs


def true_offset_s(session, a, b):
    mounts = session.recordings["truth"].meta["limbkit"]["mounts"]
    return mounts[b]["clock_start_offset_s"] - mounts[a]["clock_start_offset_s"]


def test_short_time_energy_is_eq_26_over_a_trailing_window():
    gyr = np.array([[0, 0, 0], [3, 4, 0], [0, 0, 1], [1, 0, 0], [0, 2, 0]], float)
    energy = sync.short_time_energy(gyr, 3)
    assert np.isnan(energy[:2]).all()
    assert energy[2:].tolist() == [0 + 5 + 1, 5 + 1 + 1, 1 + 1 + 2]
    assert sync.short_time_energy(gyr, 2, bias=[1, 0, 0])[1] == 1.0 + math.sqrt(4 + 16)


@pytest.mark.parametrize("tracksys", ["mtx1", "mtx2", "psmove1", "psmove2", "phone1"])
def test_noise_free_onset_within_one_sample(noise_free, tracksys):
    session = noise_free[1] if tracksys == "phone1" else noise_free[0]
    recording = session.recordings[tracksys]
    bounds = sync.motion_bounds(rates(recording), recording.fs_hz, time_s=recording.time)
    start, stop = true_motion_samples(session, tracksys)
    assert abs(bounds.onset_index - start) <= 1.0
    if recording.meta["limbkit"]["device"] == "psmove":
        # The strapped Move keeps rocking on the soft tissue after the arm stops: its own motion ends later.
        assert bounds.offset_index >= stop - 1.0
    else:
        assert abs(bounds.offset_index - stop) <= 1.0
    assert math.isclose(bounds.onset_s, recording.time[bounds.onset_index])


def test_noisy_onsets_fire_after_the_true_start(noisy):
    """Noise raises the threshold, so a smooth start is detected late, the noisier MTx gyro later than the Move's."""
    session = noisy[0]
    lags_s = {}
    for tracksys in ("mtx1", "psmove1"):
        recording = session.recordings[tracksys]
        bounds = sync.motion_bounds(rates(recording), recording.fs_hz, time_s=recording.time)
        start, stop = true_motion_samples(session, tracksys)
        lags_s[tracksys] = (bounds.onset_index - start) / recording.fs_hz
        assert bounds.offset_index < stop + 1.0
    assert 0.0 < lags_s["psmove1"] < lags_s["mtx1"] < 0.3


@pytest.mark.parametrize("pair", [("mtx1", "psmove1"), ("mtx2", "psmove2"), ("mtx1", "phone1")])
def test_refinement_brings_two_systems_within_5_ms(noisy, pair):
    a, b = pair
    session = noisy[1] if b == "phone1" else noisy[0]
    rec_a, rec_b = session.recordings[a], session.recordings[b]
    result = sync.synchronise(
        rec_a.time, rates(rec_a), rec_b.time, rates(rec_b), fs_a_hz=rec_a.fs_hz, fs_b_hz=rec_b.fs_hz
    )
    truth = true_offset_s(session, a, b)
    assert abs(result.offset_s - truth) < 0.005
    assert abs(result.refinement_s - (result.offset_s - result.onset_offset_s)) < 1e-12
    assert abs(result.residual_s) < 0.002 and result.peak_correlation > 0.99
    if b == "psmove1":  # the onsets alone are off by the difference of the detection lags
        assert abs(result.onset_offset_s - truth) > 0.02


def test_motion_at_the_start_is_refused():
    t = np.arange(0, 5, 0.01)
    moving = np.column_stack([np.sin(2 * t), np.zeros_like(t), np.zeros_like(t)])
    with pytest.raises(sync.NoRestPhaseError, match="no rest phase precedes the motion"):
        sync.motion_bounds(moving, 100.0)
    with pytest.raises(sync.NoRestPhaseError, match="needs at least"):
        sync.motion_bounds(np.zeros((50, 3)), 100.0, rest_s=0.1)
    still = np.random.default_rng(0).normal(0, 1e-3, (500, 3))
    with pytest.raises(sync.NoMotionError, match="no motion after the rest phase"):
        sync.motion_bounds(still, 100.0)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        sync.motion_bounds(np.zeros(100), 100.0)


def test_resampling_is_exact_for_linear_signals_and_constant_rate_turns():
    t = np.arange(0, 2, 1 / 30)
    values = np.column_stack([2 * t + 1, -t])
    grid = sync.common_time_base(t, t + 0.5, 100.0)
    assert grid[0] >= 0.5 - 1e-12 and grid[-1] <= t[-1] + 1e-12
    assert np.allclose(sync.resample(t, values, grid), np.column_stack([2 * grid + 1, -grid]), atol=1e-12)
    assert np.isnan(sync.resample(t, values, [5.0])).all()
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    q = frames.quat_from_axis_angle(np.tile(axis, (len(t), 1)), 1.7 * t)
    q_grid = sync.resample_quaternions(t, q, grid)
    expected = frames.quat_from_axis_angle(np.tile(axis, (len(grid), 1)), 1.7 * grid)
    assert np.max(frames.angle_between_quats(q_grid, expected)) < 1e-7
    with pytest.raises(ValueError, match="do not overlap"):
        sync.common_time_base([0, 1], [2, 3], 10.0)


def test_cross_correlation_finds_a_sub_sample_shift():
    fs = 100.0
    t = np.arange(0, 6, 1 / fs)
    bump = lambda c: np.exp(-(((t - c) / 0.3) ** 2))  # noqa: E731
    lag, peak = sync.cross_correlation_lag(bump(2.0), bump(2.0237), fs, max_lag_s=0.5)
    assert abs(lag - 0.0237) < 0.0005 and peak > 0.999


def test_regular_time_base_recovers_a_steady_clock_from_jittered_crowded_stamps():
    # A device sampling at 60 Hz, two samples per report; the host stamps each report on arrival with 0-40 ms of
    # latency and dates the older sample one nominal period earlier, clipped to keep the stamps non-decreasing
    # (what limbkit record writes). The device's own clock must come back to well below the jitter.
    rng = np.random.default_rng(3)
    period = 1 / 60
    true = 0.25 + np.arange(1200) * period
    arrival = true[1::2] + rng.uniform(0.0, 0.040, 600)
    stamps = np.empty(1200)
    stamps[1::2] = arrival
    stamps[0::2] = arrival - period
    stamps = np.maximum.accumulate(stamps)
    assert np.any(np.diff(stamps) == 0) or np.any(np.diff(stamps) < 0.2 * period)
    fitted = sync.regular_time_base(stamps)
    assert np.all(np.diff(fitted) > 0)
    assert abs(np.median(np.diff(fitted)) - period) < 1e-5
    # Mean latency (20 ms) is kept; the residual against the true clock is far below the 40 ms jitter.
    assert np.max(np.abs(fitted - true - 0.020)) < 0.004


def test_regular_time_base_restarts_after_missing_samples():
    period = 0.01
    true = np.concatenate([np.arange(500), np.arange(520, 1000)]) * period  # 20 samples lost at 5.0 s
    stamps = true + 0.003
    fitted = sync.regular_time_base(stamps, breaks_s=[5.2])
    assert np.allclose(fitted, stamps, atol=1e-9)
    # Without the break the step of 21 periods is found as a gap (more than 10 periods) all the same.
    assert np.allclose(sync.regular_time_base(stamps), stamps, atol=1e-9)


def test_regular_time_base_refuses_decreasing_times():
    with pytest.raises(ValueError, match="decreases at sample 2"):
        sync.regular_time_base([0.0, 0.1, 0.05, 0.2])


def test_regular_time_base_runs_through_a_latency_spike_when_the_gaps_are_known():
    # 100 Hz, nothing lost; the transport stalls for 150 ms at 4 s and then delivers the queued samples at once.
    period = 0.01
    true = np.arange(1000) * period
    stamps = true + 0.002
    stalled = (true >= 4.0) & (true < 4.15)
    stamps[stalled] = 4.152
    stamps = np.maximum.accumulate(stamps)
    # With the recorder's complete list of gaps (none), the spike is latency: the clock comes back.
    fitted = sync.regular_time_base(stamps, max_step_periods=None)
    assert np.max(np.abs(fitted - true - 0.002)) < 0.003
    # Without it, the 16-period step is taken for lost samples: the clock jumps there by almost a period.
    guessed = sync.regular_time_base(stamps)
    assert np.max(np.diff(guessed)) > 1.5 * period
