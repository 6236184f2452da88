"""Device twins playing an arm task (SIMULATED data): physics, the same unit, the shared clock, the truth.

A twin given ``task=`` plays one of the simulated dataset's arm tasks with its unit strapped to the upper arm or
the forearm (:mod:`limbkit.devices.twins.source`). These tests check what a person with the device would see:

* at rest in the reference pose (arm hanging, segment axis vertical) a unit strapped along the segment reads
  gravity along the axis its nominal placement puts along the segment, with the magnitude of g;
* the MTx twin's orientation output agrees with the arm's truth within the MTx's stated static accuracy, and a
  rigidly strapped MTx stays fixed on its segment in that truth;
* ``sim-psmove:seed=N`` is one controller whatever it plays (same drawn errors, same factory calibration);
* two twins streaming together move at the same host time, whenever each started streaming.

The fast tests inject a clock (the twins' ``clock``) and read the twins unpaced (``realtime=False``), so they
count samples, never seconds. Only the ``slow`` test records in real time, as ``limbkit record`` does.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from limbkit import frames
from limbkit.devices.psmove_reader import PSMoveReader
from limbkit.devices.transport import SerialTransport
from limbkit.devices.twins import nominal_placement, open_twin, run_truth
from limbkit.devices.twins.psmove import PSMoveTwin
from limbkit.devices.twins.source import PlaybackEpoch, arm_playback, twin_recording
from limbkit.devices.twins.xsens import MTxTwin
from limbkit.devices.xsens_reader import MTxReader
from limbkit.placement import parse_placement

G = 9.80665
"""Standard gravity (m/s^2)."""
REST_BEFORE_TASK_S = 5.0
"""Every arm task starts with 5 s at rest in the reference pose (limbkit.sim.arm.REST_S)."""
MTX_STATIC_ACCURACY_DEG = (0.5, 0.5, 1.0)
"""Xsens MTx static accuracy: roll/pitch 0.5 deg, heading 1 deg (MTx user manual MT0100P, section 4.2)."""


class Clock:
    """A clock the test moves by hand (the twins' ``clock``)."""

    def __init__(self, now: float = 0.0) -> None:
        self.now = now

    def __call__(self) -> float:
        return self.now


def _mtx_samples(twin: MTxTwin, count: int) -> list:
    """``count`` samples read through the MTx reader over the twin's pseudo-terminal (configure included)."""
    reader = MTxReader(SerialTransport(twin.port))
    reader.configure()
    samples = []
    for _ in range(100 * count):
        samples += reader.poll(0.05)
        if len(samples) >= count:
            break
    reader.close()
    return samples[:count]


def _psmove_samples(twin: PSMoveTwin, count: int) -> tuple[list, object]:
    reader = PSMoveReader(twin)
    reader.configure()
    samples = []
    while len(samples) < count:
        samples += reader.poll(0.0)
    return samples[:count], reader.conversion


def _predicted_gravity_axis(device: str, task: str, segment: str) -> np.ndarray:
    """The sensor axis pointing up in the reference pose, from the nominal placement (segment z is up there)."""
    q_segment_sensor = parse_placement(nominal_placement(device, task, segment), device).q_segment_sensor
    return frames.rotate_to_sensor(q_segment_sensor, [0.0, 0.0, 1.0])


def _angle_deg(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0))))


# ------------------------------------------------------------------------------------------------------------
# options
# ------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kind, options, message",
    [
        ("psmove", {"task": "juggling"}, "not an arm task"),
        ("mtx", {"task": "elbowExtension", "segment": "hand"}, "upperarm, forearm"),
        ("psmove", {"segment": "forearm"}, "task="),
        ("wiimote", {"task": "elbowExtension"}, "sim-mtx and sim-psmove only"),
        ("xbus", {"task": "elbowExtension"}, "sim-mtx and sim-psmove only"),
        ("mtx", {"task": "elbowExtension", "run": "2"}, "no run"),
    ],
)
def test_arm_task_options_that_cannot_be_played_are_refused_with_what_can(kind, options, message):
    with pytest.raises(ValueError, match=message):
        open_twin(kind, **options)


def test_the_nominal_placement_of_a_twin_is_along_the_segment():
    # MTx and PS Move are strapped with x along the segment towards the proximal joint; on the forearm the flat
    # MTx lies on the thumb side (z anterior in the reference pose), the round PS Move on the lateral side
    assert nominal_placement("mtx", "elbowExtension", "forearm") == "forearm,x=proximal,z=anterior,side=right"
    assert nominal_placement("mtx", "elbowExtension", "upperarm") == "upperarm,x=proximal,z=lateral,side=right"
    assert nominal_placement("psmove", "abductionHealthy", "forearm") == "forearm,x=proximal,z=lateral,side=right"


# ------------------------------------------------------------------------------------------------------------
# physics
# ------------------------------------------------------------------------------------------------------------


def test_an_mtx_on_the_forearm_at_rest_in_the_reference_pose_reads_g_along_the_segment():
    clock = Clock(0.5)  # streaming starts 0.5 s into the task's first rest
    with MTxTwin(task="elbowExtension", segment="forearm", realtime=False, epoch=0.0, clock=clock) as twin:
        samples = _mtx_samples(twin, 200)  # 2 s at 100 Hz, all in the rest
    assert max(twin.sent_times_s[:200]) < REST_BEFORE_TASK_S
    acc = np.array([s.values["acc"] for s in samples])
    mean = acc.mean(axis=0)
    assert abs(np.linalg.norm(mean) - G) < 0.1  # SI: the magnitude of gravity (MTx bias within 0.1 m/s^2)
    up = _predicted_gravity_axis("mtx", "elbowExtension", "forearm")
    assert np.allclose(up, [1.0, 0.0, 0.0], atol=1e-12)  # x along the forearm, pointing to the elbow: up
    # strapped by eye (<= 5 deg) with the unit's own housing misalignment (<= 1 deg or so): within 8 deg
    assert _angle_deg(mean, up) < 8.0
    # at rest: no rotation beyond the gyro bias (MTx bias stability 1 deg/s, 1 sigma; within 5 deg/s)
    assert np.all(np.abs(np.array([s.values["gyr"] for s in samples]).mean(axis=0)) < np.radians(5.0))


def test_a_ps_move_on_the_forearm_at_rest_reads_one_g_along_its_length_through_its_factory_calibration():
    twin = PSMoveTwin(task="elbowExtension", segment="forearm", realtime=False, epoch=0.0, clock=Clock(1.0))
    samples, conversion = _psmove_samples(twin, 120)  # 2 s at 60 Hz
    twin.close()
    assert max(twin.sent_times_s) < REST_BEFORE_TASK_S
    acc_g = conversion.accel_g(np.array([s.values["acc"] for s in samples])).mean(axis=0)
    assert abs(np.linalg.norm(acc_g) - 1.0) < 0.03  # factory-calibrated: 1 g within the blob's accuracy
    up = _predicted_gravity_axis("psmove", "elbowExtension", "forearm")
    assert np.allclose(up, [1.0, 0.0, 0.0], atol=1e-12)  # towards the sphere, proximal
    # strapped by eye (<= 10 deg for the round controller), housing misalignment, soft tissue sagging
    assert _angle_deg(acc_g, up) < 14.0


def test_the_mtx_orientation_output_agrees_with_the_arm_truth_within_its_stated_accuracy():
    # 4 s from 4.5 s into elbowExtension: the end of the rest and the first flexion to 150 deg
    clock = Clock(4.5)
    with MTxTwin(task="elbowExtension", segment="forearm", realtime=False, epoch=0.0, clock=clock) as twin:
        samples = _mtx_samples(twin, 400)
    counters = [s.counter for s in samples]
    assert counters == list(range(400))  # counter n carries the n-th sample sent
    times = np.asarray(twin.sent_times_s[:400])
    assert np.allclose(np.diff(times), 0.01)
    truth = twin.truth_at_host(times)
    assert np.ptp(truth.elbow_flexion_deg) > 140.0  # the elbow did move through the flexion
    q_out = np.array([s.values["ori"] for s in samples])
    error = frames.quat_multiply(q_out, frames.quat_conjugate(truth.q_gs))  # rotation in G: output o truth^-1
    error = frames.quat_align_sign(error, [1.0, 0.0, 0.0, 0.0])
    rotvec_deg = np.degrees(2.0 * error[:, 1:] * np.sign(error[:, :1]))  # small angles
    # every sample within 3 sigma of the stated static accuracy (roll/pitch about G x, y; heading about G z)
    assert np.all(np.abs(rotvec_deg) < 3.0 * np.asarray(MTX_STATIC_ACCURACY_DEG) + 0.2)
    # a rigidly strapped MTx stays fixed on the forearm: R_segment,S = (R_GT R_T,forearm)^-1 R_GS is constant
    q_g_forearm = frames.quat_multiply(
        np.broadcast_to(truth.q_global_trunk, truth.q_t_forearm.shape), truth.q_t_forearm
    )
    q_seg_s = frames.quat_multiply(frames.quat_conjugate(q_g_forearm), truth.q_gs)
    assert np.all(frames.angle_between_quats(q_seg_s, q_seg_s[0]) < 1e-6)  # arccos: rounding near 1
    nominal = parse_placement(nominal_placement("mtx", "elbowExtension", "forearm"), "mtx").q_segment_sensor
    assert np.degrees(frames.angle_between_quats(q_seg_s[0], nominal)) < 8.0
    # the trunk faces its stated heading, and the segment lengths are a human arm's
    assert np.isclose(
        np.degrees(2.0 * np.arctan2(truth.q_global_trunk[3], truth.q_global_trunk[0])), truth.trunk_heading_deg
    )
    assert 0.25 < truth.upper_arm_m < 0.40 and 0.20 < truth.forearm_m < 0.32


# ------------------------------------------------------------------------------------------------------------
# the same physical unit
# ------------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "device, sessions",
    [
        ("psmove", (("elbowExtension", "forearm"), ("abductionHealthy", "upperarm"))),
        ("mtx", (("elbowExtension", "upperarm"), ("ninePeg", "forearm"))),
    ],
)
def test_a_twin_unit_has_the_same_drawn_errors_in_the_six_position_session_and_every_arm_task(device, sessions):
    seed = 3
    unit = twin_recording(device, seed=seed).meta["limbkit"]["true_parameters"]["unit"]
    power_ups = [twin_recording(device, seed=seed).meta["limbkit"]["true_parameters"]["power_up"]]
    for task, segment in sessions:
        params = arm_playback(device, task, segment, seed).recording.meta["limbkit"]["true_parameters"]
        assert params["unit"] == unit
        power_ups.append(params["power_up"])
    # each session is a new power-up of that unit: its turn-on biases differ
    assert all(p != power_ups[0] for p in power_ups[1:])
    # another seed is another unit
    assert twin_recording(device, seed=seed + 1).meta["limbkit"]["true_parameters"]["unit"] != unit


def test_a_ps_move_twin_sends_the_same_factory_calibration_whatever_it_plays():
    six = PSMoveTwin(seed=3, realtime=False)
    arm = PSMoveTwin(seed=3, realtime=False, task="elbowExtension", segment="forearm", epoch=0.0)
    other = PSMoveTwin(seed=4, realtime=False)
    assert arm.calibration_blob == six.calibration_blob != other.calibration_blob
    for twin in (six, arm, other):
        twin.close()


# ------------------------------------------------------------------------------------------------------------
# the shared clock
# ------------------------------------------------------------------------------------------------------------


def _onset(times: np.ndarray, rate_rad_s: np.ndarray, threshold_rad_s: float = 0.3, hold_s: float = 0.1) -> float:
    """First time from which the angular speed (bias at rest removed) stays above ``threshold_rad_s`` for
    ``hold_s``: a movement starts slowly (minimum jerk), so near the threshold the gyro noise (about 0.01 rad/s)
    can lift a single sample over it a few samples early."""
    rest = times < times[0] + 2.0
    speed = np.linalg.norm(rate_rad_s - rate_rad_s[rest].mean(axis=0), axis=1)
    above = speed > threshold_rad_s
    for i in np.flatnonzero(above):
        window = (times >= times[i]) & (times <= times[i] + hold_s)
        if above[window].all():
            return float(times[i])
    raise AssertionError(f"the speed never stays above {threshold_rad_s} rad/s for {hold_s} s")


def _truth_onset(twin, times: np.ndarray, threshold_rad_s: float = 0.3) -> float:
    """First of ``times`` at which the true angular speed of the twin's segment exceeds the threshold."""
    fine = np.arange(times[0], times[-1], 1e-3)
    truth = twin.truth_at_host(fine)
    q = truth.q_t_upperarm if truth.segment == "upperarm" else truth.q_t_forearm
    speed = frames.angle_between_quats(q[1:], q[:-1]) / 1e-3
    moving = fine[1:][speed > threshold_rad_s][0]
    return float(times[np.searchsorted(times, moving)])


def test_two_twins_streaming_together_move_at_the_same_host_time_whenever_each_started():
    # abduction: upper arm and forearm rise together (elbow extended), so both units start turning at once
    clock = Clock(100.0)
    epoch = PlaybackEpoch(None)  # a group's epoch: set by the first twin that streams
    psmove_twin = PSMoveTwin(task="abductionHealthy", segment="forearm", realtime=False, epoch=epoch, clock=clock)
    psmove_samples, conversion = _psmove_samples(psmove_twin, 8 * 60)  # the PS Move streams first, at 100.0 s
    psmove_twin.close()
    assert epoch.epoch_s is not None and epoch.epoch_s >= 100.0
    clock.now = 100.7  # the MTx's dialogue ends 0.7 s later
    with MTxTwin(task="abductionHealthy", segment="upperarm", realtime=False, epoch=epoch, clock=clock) as mtx_twin:
        mtx_samples = _mtx_samples(mtx_twin, 800)
    psmove_times = np.asarray(psmove_twin.sent_times_s[: len(psmove_samples)])
    mtx_times = np.asarray(mtx_twin.sent_times_s[: len(mtx_samples)])
    assert psmove_times[0] < mtx_times[0]  # they did start at different times
    psmove_rate = conversion.gyro_rad_s(np.array([s.values["gyr"] for s in psmove_samples]))
    mtx_rate = np.array([s.values["gyr"] for s in mtx_samples])
    psmove_onset = _onset(psmove_times, psmove_rate)
    mtx_onset = _onset(mtx_times, mtx_rate)
    # the task's first movement starts after its 5 s rest, on the shared epoch
    assert epoch.epoch_s + REST_BEFORE_TASK_S < psmove_onset < epoch.epoch_s + REST_BEFORE_TASK_S + 1.0
    assert abs(psmove_onset - mtx_onset) <= 1.0 / 60.0 + 1e-9  # within one PS Move sample period
    # and the truth of each twin, at that twin's own sample times, says the same
    assert abs(_truth_onset(psmove_twin, psmove_times) - psmove_onset) <= 1.0 / 60.0 + 1e-9
    assert abs(_truth_onset(mtx_twin, mtx_times) - mtx_onset) <= 1.0 / 100.0 + 1e-9


@pytest.mark.slow
def test_twins_recorded_together_share_the_clock_and_the_truth_lines_up_with_the_written_time(tmp_path):
    """``limbkit record`` with two arm-task twins, as short as the physics allows: the rest before the task's
    first movement (5 s after the shared epoch, which falls about a second after the first twin streams), then
    about a second of abduction."""
    from limbkit.devices.recorder import record
    from limbkit.recording import read_recording

    result = record(
        ["sim-psmove:task=abductionHealthy,segment=forearm", "sim-mtx:task=abductionHealthy,segment=upperarm"],
        8.0,
        tmp_path,
        task="abductionHealthy",
    )
    assert result.ok()
    psmove_run, mtx_run = result.runs
    psmove = read_recording(psmove_run.writer.motion_path)
    mtx = read_recording(mtx_run.writer.motion_path)
    conversion = psmove_run.device.reader.conversion
    psmove_rate = conversion.gyro_rad_s(psmove.vectors("psmove1", "gyr"))
    psmove_onset = _onset(psmove.time, psmove_rate)
    mtx_onset = _onset(mtx.time, mtx.vectors("mtx1", "gyr"))
    assert 3.0 < mtx_onset < 7.5  # the movement was recorded, after a rest
    # the recorder stamps host receive times: the two devices' onsets agree to a sample (plus the latency of
    # two transports, a few milliseconds on an idle host)
    assert abs(psmove_onset - mtx_onset) <= 1.0 / 60.0 + 0.01
    # the truth at the written time column: the MTx's orientation output is the truth's within its accuracy
    truth = run_truth(mtx_run, mtx.time, result.start_monotonic)
    moving = mtx.time > mtx_onset - 0.5
    error = np.degrees(frames.angle_between_quats(mtx.vectors("mtx1", "ori"), truth.q_gs))
    assert np.sqrt(np.mean(error[moving] ** 2)) < 3.0 * np.linalg.norm(MTX_STATIC_ACCURACY_DEG)
    assert np.ptp(truth.shoulder_elevation_deg[moving]) > 10.0
    # nothing of the truth went into the dataset: no mount, no true parameters, no plan, no epoch
    for path in Path(tmp_path).rglob("*"):
        if path.is_file():
            text = path.read_bytes().decode("utf-8", errors="replace")
            for word in (
                "true_parameters",
                "q_segment",
                "mount",
                "wobble",
                "epoch",
                "forearm",
                "upperarm",
                "attachment",
                "clock_start",
            ):
                assert word not in text, (path.name, word)
    meta = json.loads(
        psmove_run.writer.motion_path.with_name(
            psmove_run.writer.motion_path.name.replace("_motion.tsv", "_motion.json")
        ).read_text()
    )
    assert meta["limbkit"]["synthetic"] is True and meta["limbkit"]["twin"] == "sim-psmove"


def test_arm_task_twins_open_together_share_one_epoch_and_a_later_recording_gets_its_own():
    psmove_twin, _, close_psmove = open_twin("psmove", task="elbowExtension", segment="forearm")
    mtx_twin, _, close_mtx = open_twin("mtx", task="elbowExtension", segment="upperarm")
    six_position, _, close_six = open_twin("psmove")  # no task: plays as before, on its own clock
    assert psmove_twin.epoch is mtx_twin.epoch and six_position.epoch is None
    close_psmove()
    assert open_twin("psmove", task="elbowExtension", segment="forearm")[0].epoch is mtx_twin.epoch  # still open
    close_mtx()
    close_six()
    import gc

    gc.collect()  # the twin opened and dropped above leaves the group too
    later, _, close_later = open_twin("psmove", task="elbowExtension", segment="forearm")
    assert later.epoch is not mtx_twin.epoch
    close_later()


def test_moving_the_epoch_while_streaming_neither_bursts_nor_repeats_reports():
    # e.g. a recorder that moves the shared epoch to its start: the twin goes on with the motion at the new time
    clock = Clock(10.0)

    def sleep(seconds: float) -> None:
        clock.now += max(seconds, 0.0)

    epoch = PlaybackEpoch(None)
    twin = PSMoveTwin(task="elbowExtension", segment="forearm", realtime=True, epoch=epoch, clock=clock, sleep=sleep)
    delivered = []
    for i in range(60):
        if i == 30:
            epoch.set(clock.now - 0.5)  # half a second earlier than the first read set it
        assert twin.read(1.0)
        delivered.append(clock.now)
    twin.close()
    assert np.all(np.diff(delivered) > 1.0 / 60.0)  # one report at a time, at the report rate or slower
    newer = np.asarray(twin.sent_times_s[1::2])  # each ZCM1 report is due when its newer sample was measured
    assert np.allclose(newer, delivered)
    indices = np.asarray(twin.sent_sample_indices)
    assert np.all(np.diff(indices[:30, 1]) == 2) and np.all(np.diff(indices[30:, 1]) == 2)
    # after the move the samples are those of the new motion time
    assert np.allclose((np.asarray(delivered[30:]) - epoch.epoch_s) * 60.0, indices[30:, 1])
