"""Task segmentation on trajectories whose transfers, distances and timing are known by construction."""

import numpy as np
import pytest

from limbkit import tasks

FS_HZ = 100.0
BOWL = np.array([0.35, -0.20, 0.0])
# Nine-hole peg board: 3 x 3 holes 3 cm apart on the table (z = 0), as in the paper's set-up.
HOLES = np.array([[0.25 + 0.03 * col, 0.03 * row, 0.0] for row in range(3) for col in range(3)])


def minimum_jerk(p0, p1, n_intervals: int) -> np.ndarray:
    """Minimum-jerk path from p0 to p1 over n_intervals sample intervals, both ends included."""
    tau = np.arange(n_intervals + 1) / n_intervals
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    return p0 + np.outer(s, p1 - p0)


def peg_test(fs_hz: float, seed: int = 0):
    """Wrist path of a nine-hole peg test: bowl -> hole -> bowl for each hole, minimum-jerk moves of random
    duration separated by random pauses. Returns positions (N, 3), the movement durations (s), the sample
    index where each movement starts."""
    rng = np.random.default_rng(seed)
    pieces = [np.repeat(BOWL[None], int(0.6 * fs_hz), axis=0)]
    durations, starts = [], []
    current, count = BOWL, len(pieces[0])
    for hole in HOLES:
        for target in (hole, BOWL):
            n = int(round(rng.uniform(0.6, 1.2) * fs_hz))
            starts.append(count - 1)
            durations.append(n / fs_hz)
            move = minimum_jerk(current, target, n)[1:]
            pause = np.repeat(target[None], int(rng.uniform(0.4, 0.8) * fs_hz), axis=0)
            pieces += [move, pause]
            count += len(move) + len(pause)
            current = target
    return np.vstack(pieces), np.array(durations), np.array(starts)


def test_moving_average_shrinks_its_window_at_the_ends():
    x = np.array([1.0, 4.0, 2.0, 8.0, 5.0, 7.0])
    expected = [1.0, 7 / 3, 20 / 5, 26 / 5, 20 / 3, 7.0]  # spans 1, 3, 5, 5, 3, 1
    assert tasks.moving_average(x, 5) == pytest.approx(expected)
    assert tasks.moving_average(x, 4) == pytest.approx(tasks.moving_average(x, 3))  # even span -> odd
    assert tasks.moving_average(x, 1).tolist() == x.tolist()


def test_peg_transfers_found_with_their_distances_and_movement_times():
    position, durations, starts = peg_test(FS_HZ)
    transfers = tasks.segment_transfers(position, FS_HZ, lowpass_hz=None)
    assert len(transfers) == 18
    # Movement time: the true number of sample intervals of each movement.
    assert transfers.movement_time_s == pytest.approx(durations, abs=1e-9)
    assert transfers.start_index.tolist() == starts.tolist()
    # Placement points: the ends of the bowl -> hole transfers; successive holes are 3 cm apart along a row.
    placed = transfers.end_point_m[::2]
    assert placed == pytest.approx(HOLES, abs=1e-12)
    gaps = tasks.successive_distances(placed)
    expected_gaps = np.linalg.norm(np.diff(HOLES, axis=0), axis=1)
    assert gaps == pytest.approx(expected_gaps, abs=1e-12)
    assert np.sum(np.isclose(gaps, 0.03)) == 6
    assert transfers.distance_m[::2] == pytest.approx(np.linalg.norm(HOLES - BOWL, axis=1), abs=1e-12)
    # A straight minimum-jerk move travels exactly its distance.
    assert transfers.path_length_m == pytest.approx(transfers.distance_m, rel=1e-9)
    assert len(transfers.pause_start_index) == 19


def test_peg_transfers_of_a_noisy_slow_sensor():
    # A PS Move-like recording: 30 Hz, 2 mm of white position noise.
    fs_hz = 30.0
    position, durations, _ = peg_test(fs_hz, seed=1)
    noisy = position + np.random.default_rng(2).normal(scale=0.002, size=position.shape)
    transfers = tasks.segment_transfers(noisy, fs_hz, lowpass_hz=5.0)
    assert len(transfers) == 18
    # The slow start and end of each movement sink into the noise: movement times come out a little short.
    error_s = transfers.movement_time_s - durations
    assert np.all(error_s <= 3 / fs_hz) and np.all(error_s > -0.25)
    assert np.mean(np.abs(error_s)) < 0.1
    placed_error = np.linalg.norm(transfers.end_point_m[::2] - HOLES, axis=1)
    assert np.max(placed_error) < 0.003  # the median over the pause averages the noise down


def test_smoothness_of_each_transfer_is_that_of_a_minimum_jerk_movement():
    position, _, _ = peg_test(400.0)
    transfers = tasks.segment_transfers(position, 400.0, lowpass_hz=None)
    # Analytic LDLJ of a minimum-jerk movement: -ln(204.8) = -5.322 (see test_smoothness); SPARC is the same
    # for every duration because the measure is dimensionless.
    assert transfers.log_dimensionless_jerk == pytest.approx(-np.log(204.8), abs=0.03)
    assert np.ptp(transfers.sparc) < 0.02


def test_bean_bag_transfers_of_30_cm_with_a_lift():
    start, end = np.array([0.30, -0.15, 0.0]), np.array([0.30, 0.15, 0.0])
    pieces = [np.repeat(start[None], 50, axis=0)]
    for a, b in ((start, end), (end, start)) * 3:
        path = minimum_jerk(a, b, 90)
        progress = np.linalg.norm(path - a, axis=1) / np.linalg.norm(b - a)
        path[:, 2] += 0.10 * np.sin(np.pi * progress)  # lifted over the box wall, smoothly
        pieces += [path[1:], np.repeat(b[None], 60, axis=0)]
    transfers = tasks.segment_transfers(np.vstack(pieces), FS_HZ, lowpass_hz=None)
    assert len(transfers) == 6
    assert transfers.distance_m == pytest.approx(0.30, abs=1e-12)
    assert np.all(transfers.path_length_m > 0.30)
    assert transfers.movement_time_s == pytest.approx(0.9, abs=1e-9)


def test_baseline_wander_of_a_drifting_height():
    position, _, _ = peg_test(FS_HZ)
    drift_m = 0.02 * np.arange(len(position)) / len(position)  # 2 cm over the test
    drifted = position.copy()
    drifted[:, 2] += drift_m
    transfers = tasks.segment_transfers(drifted, FS_HZ, lowpass_hz=None)
    wander = tasks.baseline_wander(drifted[:, 2], FS_HZ, transfers.pause_start_index, transfers.pause_end_index)
    first_pause = drift_m[transfers.pause_start_index[0] : transfers.pause_end_index[0] + 1]
    last_pause = drift_m[transfers.pause_start_index[-1] : transfers.pause_end_index[-1] + 1]
    assert wander.half_range_m == pytest.approx((np.median(last_pause) - np.median(first_pause)) / 2, rel=1e-9)
    # From the middle of the first rest phase to the middle of the last, the baseline is the (linear) drift:
    # the median of a linear ramp over a pause is its value at the pause's middle.
    first_mid = (transfers.pause_start_index[0] + transfers.pause_end_index[0]) // 2
    last_mid = (transfers.pause_start_index[-1] + transfers.pause_end_index[-1]) // 2
    middle = slice(first_mid + 1, last_mid)
    assert wander.baseline_m[middle] == pytest.approx(drift_m[middle], abs=1e-12)


def test_a_still_trajectory_has_no_transfers_to_segment():
    with pytest.raises(ValueError, match="does not move"):
        tasks.segment_transfers(np.zeros((100, 3)), FS_HZ, lowpass_hz=None)


def test_bad_trajectories_are_refused_with_the_sample():
    position, _, _ = peg_test(FS_HZ)
    position[17, 1] = np.nan
    with pytest.raises(ValueError, match="sample 17"):
        tasks.segment_transfers(position, FS_HZ)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        tasks.segment_transfers(np.zeros((100, 2)), FS_HZ)


def test_repetitions_of_a_joint_angle():
    # Five abductions to known peaks with a 10 deg wobble near the top of the third (not a repetition).
    peaks_deg = np.array([140.0, 132.0, 137.0, 125.0, 141.0])
    angle = [np.full(20, 10.0)]
    for j, peak in enumerate(peaks_deg):
        rise = 10 + (peak - 10) * np.sin(np.linspace(0, np.pi, 61)) ** 2
        if j == 2:
            rise[22:28] -= 10 * np.sin(np.linspace(0, np.pi, 6))
        angle += [rise[1:], np.full(15, 10.0)]
    angle = np.concatenate(angle)
    reps = tasks.segment_repetitions(angle, min_peak_deg=80, min_prominence_deg=50)
    assert len(reps) == 5
    assert reps.peak_deg == pytest.approx(peaks_deg, abs=0.05)
    assert reps.arc_deg == pytest.approx(peaks_deg - 10.0, abs=0.05)
    assert np.all(reps.start_index < reps.peak_index) and np.all(reps.peak_index < reps.end_index)
    assert np.all(reps.end_index[:-1] <= reps.start_index[1:])
    # A second system 3 samples late and 5 deg low: its peak in each repetition window.
    other = np.roll(angle, 3) - 5.0
    assert tasks.peaks_per_repetition(other, reps) == pytest.approx(peaks_deg - 5.0, abs=0.05)
    assert len(tasks.segment_repetitions(angle, min_peak_deg=80, min_prominence_deg=50, max_repetitions=3)) == 3
    troughs = tasks.find_troughs(angle, max_trough_deg=40, min_prominence_deg=50)
    assert len(troughs) == 4 and np.all(angle[troughs] == 10.0)


def test_wise_protocol_on_a_synthetic_trial():
    # 65 s at 3.6 Hz, rest until 12 s, then 6 elbow flexions; an IMU wrap-around sample (250 deg) and a gap.
    t = np.arange(0, 65, 1 / 3.6)
    kinect = np.full_like(t, 20.0)
    peaks = [120.0, 130.0, 125.0, 135.0, 128.0, 132.0]
    for j, peak in enumerate(peaks):
        on = (t >= 14 + 8 * j) & (t < 20 + 8 * j)
        kinect[on] = 20 + (peak - 20) * np.sin(np.pi * (t[on] - 14 - 8 * j) / 6) ** 2
    imu = kinect - 10.0
    imu[100] = 250.0
    imu[150] = np.nan
    result = tasks.wise_repetition_peaks(t, kinect, imu, joint="elbow_flexion")
    assert len(result.repetitions) == 6
    assert result.dropped_samples == 2
    assert result.time_s[0] == t[tasks.wise_start_index(t)]
    # Peaks of the smoothed angles: below the raw peaks by at most the 3-sample average's loss.
    assert np.all(result.kinect_peak_deg <= np.array(peaks)) and np.all(result.kinect_peak_deg > np.array(peaks) - 8)
    assert result.imu_peak_deg == pytest.approx(result.kinect_peak_deg - 10.0, abs=1e-9)
    with pytest.raises(ValueError, match="unknown joint"):
        tasks.wise_repetition_peaks(t, kinect, imu, joint="knee")
