"""What the device twins play: a simulated raw recording of one unit (labelled synthetic, like all sim output).

The twins of :mod:`limbkit.devices.twins` turn simulated samples into the bytes the real device would send. They
play one of two things:

* **The six-position session** (default): :func:`twin_recording`, the simulated six-position calibration session
  (rest, the six faces up, minimum-jerk turns between them; 92 s), so a recording made from a twin goes through
  ``limbkit calibrate`` like one from the bench. A twin asked to run longer than the session starts it again
  (see :func:`sample_at`). Its playback starts when the twin starts streaming.
* **An arm task** (``task=``): :func:`arm_playback`, the device alone strapped to the upper arm or the forearm of
  the simulated arm (:func:`limbkit.sim.arm.simulate_arm_device`, with the task's nominal mounting for a device of
  its kind on that segment) performing one of the simulated dataset's arm tasks, with the same joint plan as the
  dataset's session of that task and run under the twin's ``seed`` (``protocol.plan(seed)``: each cycle's peak
  and durations are drawn from the seed, :mod:`limbkit.sim.arm`). The motion is a function of the
  host clock: motion time ``host time - epoch`` (:class:`PlaybackEpoch`), the same for every twin of a recording
  (:func:`join_shared_epoch`: :data:`EPOCH_LEAD_S` after the first of them starts streaming), so twins recorded
  together play the same arm at the same host time whatever their configuration dialogues took. Before the
  epoch the arm holds the task's reference pose (arm hanging, elbow extended, thumb forward; the task itself
  begins with 5 s of it); after the task's end the task starts again.

The same physical unit
----------------------
A twin's unit is ``<device>1`` under its ``seed``: its drawn per-unit parameters (biases, scale errors,
misalignments, housing misalignment, the PS Move's factory calibration made from them) come from
``limbkit.sim.sensors.random_stream(seed, "unit", "<device>1")`` whether it plays the six-position session or an
arm task, on either segment. So ``sim-psmove:seed=N`` is one controller, and a calibration of its six-position
recording applies to its arm-task recordings. What changes from one session to the next is what changes at a
real power-up or strapping: the turn-on biases and noise (keyed by task, run and label), the attachment
misalignment and, for the PS Move, the soft-tissue stiffness.

The truth
---------
Nothing of it goes on the wire or into a recording. A test gets it from the twin:
:meth:`TaskPlayback.truth` (recording times and the recording's start on the host clock, e.g.
``RecordResult.start_monotonic``) or :meth:`TaskPlayback.truth_at_host` gives a
:class:`limbkit.sim.arm.ArmTruth`: ``R_T,upperarm`` and ``R_T,forearm`` in the trunk frame, the ISB joint
coordinates, ``R_GT`` and the trunk heading, the segment lengths and the device's own true orientation.
"""

from __future__ import annotations

import dataclasses
import math
import threading
import weakref
from functools import lru_cache

import numpy as np

TWIN_TASK = "sixpos"
TWIN_DEVICES = ("mtx", "psmove", "wiimote")
ARM_TWIN_DEVICES = ("mtx", "psmove")
"""Devices that can play an arm task (the arm tasks strap MTx and PS Move units to the arm)."""
PREROLL_S = 30.0
"""Seconds of the reference pose simulated before an arm task (the hold before the epoch; an earlier sample
repeats this stretch). Longer than any configuration dialogue (``limbkit record`` allows 30 s)."""
EPOCH_LEAD_S = 1.0
"""A shared playback epoch falls this long after the first twin of its group starts streaming: time for the other
twins of the recording to finish their configuration dialogues while the arm rests in the reference pose (the MTx
twin's dialogue takes about 0.1 s, the PS Move's a few milliseconds)."""


@lru_cache(maxsize=8)
def twin_recording(device: str, tracksys: str | None = None, seed: int = 0):
    """The simulated raw :class:`~limbkit.recording.Recording` a twin of ``device`` plays (six-position session).

    One unit of its kind streams alone, so it runs at the device's single-unit rate (PS Move 60 Hz, Wii Remote
    100 Hz, MTx 100 Hz; :func:`limbkit.sim.sensors.sample_rate_hz`). Cached: several twins of a test share it.
    Treat the returned object as read-only.
    """
    # limbkit.sim takes seconds to import: only a twin that plays needs it, not every 'limbkit record'
    from limbkit.sim import experiments
    from limbkit.sim.site import DEFAULT_SITE, site_field

    if device not in TWIN_DEVICES:
        raise ValueError(f"no twin for device '{device}'; twins exist for {TWIN_DEVICES}")
    tracksys = tracksys or f"{device}1"
    protocol = experiments.protocol(TWIN_TASK)
    assert isinstance(protocol, experiments.BenchProtocol)  # the six-position session is on the bench
    mount = experiments.Mount(tracksys, device)
    alone = dataclasses.replace(protocol, mounts=(mount,))
    plan = alone.plan()
    return experiments.simulate_device_recording(alone, mount, plan, site_field(DEFAULT_SITE), seed)


def sample_at(recording, index: int) -> dict:
    """Sample ``index`` (counting on past the end: the session repeats) as ``kind -> tuple`` of its values."""
    row = recording.samples.iloc[index % recording.n_samples]
    values: dict[str, list] = {}
    for name, value in row.items():
        kind = name.split("_")[1]
        values.setdefault(kind, []).append(value.item() if hasattr(value, "item") else value)
    return {kind: tuple(v) for kind, v in values.items()}


def _rows_of(recording) -> list[dict]:
    """Every sample of ``recording`` as :func:`sample_at` gives it (at once, for a twin that jumps about)."""
    kinds: dict[str, list[str]] = {}
    for name in recording.samples.columns:
        kinds.setdefault(name.split("_")[1], []).append(name)
    columns = {kind: recording.samples[names].to_numpy().tolist() for kind, names in kinds.items()}
    return [{kind: tuple(values[i]) for kind, values in columns.items()} for i in range(recording.n_samples)]


# ----------------------------------------------------------------------------------------------------------------
# Arm tasks
# ----------------------------------------------------------------------------------------------------------------


class ArmPlayback:
    """An arm task as one device twin plays it, on a grid of sample indices counted from the task's start.

    Sample ``k`` (``k / fs_hz`` s of motion time after the task's start; negative before it) is row
    :meth:`row` of :attr:`recording`: the task repeats after :attr:`task_duration_s`, and the reference pose
    held before the task repeats every :data:`PREROLL_S` before that.

    Attributes
    ----------
    session : limbkit.sim.arm.ArmDeviceSession
        The simulation (the device alone on the arm, :data:`PREROLL_S` of reference pose before the task).
    recording : Recording
        Its raw device recording (SIMULATED); ``meta["limbkit"]["true_parameters"]`` describes the unit.
    fs_hz : float
        The device's single-unit sample rate.
    """

    def __init__(self, session) -> None:
        self.session = session
        self.recording = session.recording
        self.fs_hz = float(session.fs_hz)
        self.lead_samples = session.lead_samples
        self.task_samples = session.task_samples
        self.task_duration_s = float(session.task_plan.duration_s)
        self.segment = session.setup.mount.segment
        self.task = session.protocol.task
        self._rows: list[dict] | None = None

    def row(self, k) -> np.ndarray | int:
        """Row of :attr:`recording` that plays grid sample ``k`` (int or integer array)."""
        k = np.asarray(k, dtype=np.int64)
        lead, n = self.lead_samples, self.task_samples
        in_task = lead + np.mod(k, n)
        out = in_task if lead == 0 else np.where(k >= 0, in_task, np.mod(k + lead, lead))
        return int(out) if out.ndim == 0 else out

    def sample(self, k: int) -> dict:
        """Grid sample ``k`` as ``kind -> tuple`` of its values (as :func:`sample_at` gives them)."""
        if self._rows is None:
            self._rows = _rows_of(self.recording)
        return self._rows[self.row(k)]

    def task_time(self, motion_time_s) -> np.ndarray:
        """Time in the task plan of motion times (wrapped after the task's end; negative: the reference pose)."""
        t = np.asarray(motion_time_s, dtype=float)
        return np.where(t >= 0, np.mod(t, self.task_duration_s), t)

    def truth(self, motion_time_s):
        """The arm (:class:`limbkit.sim.arm.ArmTruth`) at motion times (s from the task's start).

        Segment orientations and joint coordinates are exact at the given times; the device's own ``q_gs`` is
        that of its nearest sample (the soft-tissue wobble of a PS Move is simulated on the samples only).
        """
        t = np.atleast_1d(np.asarray(motion_time_s, dtype=float))
        rows = self.row(np.round(t * self.fs_hz).astype(np.int64))
        return self.session.truth(self.task_time(t), device_rows=np.atleast_1d(rows))


@lru_cache(maxsize=8)
def arm_playback(
    device: str, task: str, segment: str = "upperarm", seed: int = 0, run: int | None = None
) -> ArmPlayback:
    """What a twin of ``device`` plays for arm task ``task`` on ``segment`` (cached; treat it as read-only).

    The unit is ``<device>1`` under ``seed``, the same unit as :func:`twin_recording` ``(device, seed=seed)``.
    """
    from limbkit.sim import arm  # seconds to import; only an arm task needs it

    if device not in ARM_TWIN_DEVICES:
        raise ValueError(
            f"a {device} twin cannot play an arm task: the arm tasks strap "
            f"{', '.join(ARM_TWIN_DEVICES)} units to the arm"
        )
    return ArmPlayback(
        arm.simulate_arm_device(task, device, segment, seed, tracksys=f"{device}1", run=run, lead_s=PREROLL_S)
    )


class PlaybackEpoch:
    """The host time (s, on the twins' clock, ``time.monotonic`` by default) at which an arm task starts.

    Motion time is ``host time - epoch_s``. A shared epoch is unset (None) until the first twin of its group starts
    streaming (:meth:`start`). :meth:`set` may move it (e.g. to the start of a recording); a twin streaming then
    goes on with the motion at the new time (while the arm rests in the reference pose, as before the task's first
    movement, the move cannot be seen in the data).
    """

    def __init__(self, epoch_s: float | None, lead_s: float = EPOCH_LEAD_S) -> None:
        self.epoch_s = None if epoch_s is None else float(epoch_s)
        self.lead_s = float(lead_s)
        self._lock = threading.Lock()

    def set(self, epoch_s: float) -> None:
        """Move the epoch to ``epoch_s`` (host seconds)."""
        self.epoch_s = float(epoch_s)

    def start(self, now: float) -> float:
        """The epoch, set to ``now + lead_s`` if it is not set yet (a twin starts streaming at ``now``)."""
        with self._lock:
            if self.epoch_s is None:
                self.epoch_s = float(now) + self.lead_s
            return self.epoch_s

    def __repr__(self) -> str:
        return f"PlaybackEpoch({self.epoch_s!r})"


_shared_lock = threading.Lock()
_shared_epoch: PlaybackEpoch | None = None
_shared_members: weakref.WeakSet = weakref.WeakSet()


def join_shared_epoch(member, lead_s: float = EPOCH_LEAD_S) -> PlaybackEpoch:
    """The playback epoch of the twins open now, joined by twin ``member``; the first twin of the group to stream
    sets it ``lead_s`` ahead of its clock.

    A group lasts while any of its twins is open (a twin :func:`leave_shared_epoch` s when it closes, or when it
    is garbage-collected unclosed), so all the arm-task twins of one ``limbkit record`` (opened one after the
    other, closed at its end) share an epoch, and a later recording starts a new group.
    """
    global _shared_epoch
    with _shared_lock:
        if _shared_epoch is None or not len(_shared_members):
            _shared_epoch = PlaybackEpoch(None, lead_s)
        _shared_members.add(member)
        return _shared_epoch


def leave_shared_epoch(member) -> None:
    """Twin ``member`` has closed: it leaves the shared group (harmless if it is not in it)."""
    global _shared_epoch
    with _shared_lock:
        _shared_members.discard(member)
        if not len(_shared_members):
            _shared_epoch = None


def set_shared_epoch(epoch_s: float) -> bool:
    """Move the shared epoch of the twins open now (e.g. to a recording's start); False when none is open."""
    with _shared_lock:
        if _shared_epoch is None:
            return False
        _shared_epoch.set(epoch_s)
        return True


class TaskPlayback:
    """The arm-task side of a device twin (mixed into :class:`~limbkit.devices.twins.psmove.PSMoveTwin` and
    :class:`~limbkit.devices.twins.xsens.MTxTwin`).

    Attributes
    ----------
    playback : ArmPlayback or None
        What the twin plays (None: the six-position session).
    epoch : PlaybackEpoch or None
        Its playback epoch.
    sent_times_s : list of float
        In task mode, for each sample put on the wire (in the order of ``sent``; both samples of a ZCM1 report),
        the host time (twin clock) at which it was measured: ``epoch + k / fs`` for grid sample ``k``.
    """

    playback: ArmPlayback | None = None
    epoch: PlaybackEpoch | None = None

    def _init_task(
        self, device: str, task: str | None, segment: str | None, seed: int, run: int | None, epoch, clock, recording
    ) -> object:
        """Set up task mode when ``task`` is given; return the recording the twin plays."""
        self.sent_times_s: list[float] = []
        self._shared = False
        if task is None:
            if segment is not None or run is not None or epoch is not None:
                raise ValueError("segment, run and epoch apply to a twin playing an arm task (task=...)")
            return recording
        if recording is not None:
            raise ValueError("give either a recording or an arm task to play, not both")
        self.playback = arm_playback(device, task, segment or "upperarm", seed, run)
        if epoch is None:
            self.epoch, self._shared = join_shared_epoch(self), True
        else:
            self.epoch = epoch if isinstance(epoch, PlaybackEpoch) else PlaybackEpoch(float(epoch))
        return self.playback.recording

    def _release_epoch(self) -> None:
        if self._shared:
            leave_shared_epoch(self)
            self._shared = False

    @property
    def task(self) -> str | None:
        """The arm task the twin plays, or None for the six-position session."""
        return None if self.playback is None else self.playback.task

    def _task_epoch(self) -> PlaybackEpoch:
        """Task mode: the playback epoch (set with :attr:`playback`)."""
        assert self.epoch is not None, "only a twin playing an arm task has a playback epoch"
        return self.epoch

    def _started_epoch_s(self) -> float:
        """Task mode, once the twin streams: the epoch in host seconds (set by the first read's ``start``)."""
        epoch_s = self._task_epoch().epoch_s
        assert epoch_s is not None, "the playback epoch is set when the first twin of its group streams"
        return epoch_s

    def _grid_first(self, now: float, spacing_s: float, last_offset: int = 0) -> int:
        """The first grid step ``m`` (of ``spacing_s``) whose sample ``m * spacing + last_offset / fs`` is due at or
        after ``now`` (setting the epoch if this is the first twin of its group to stream).
        """
        epoch = self._task_epoch().start(now)
        assert self.playback is not None  # set with the epoch, in task mode
        fs = self.playback.fs_hz
        return math.ceil(((now - epoch) - last_offset / fs) / spacing_s - 1e-9)

    def truth_at_host(self, host_time_s):
        """The arm (:class:`limbkit.sim.arm.ArmTruth`) at host times on the twin's clock (``time.monotonic``)."""
        if self.playback is None:
            raise ValueError("this twin plays the six-position session, not an arm task: no arm truth")
        if self.epoch.epoch_s is None:
            raise ValueError("the twin's playback epoch is not set: no twin of its group has streamed yet")
        return self.playback.truth(np.asarray(host_time_s, dtype=float) - self.epoch.epoch_s)

    def truth(self, recording_time_s, recording_start_s: float):
        """The arm at a recording's ``time`` values (for a test, never for the pipeline).

        Parameters
        ----------
        recording_time_s : array_like
            The ``time`` column of a recording (s from its start: ``limbkit record`` stamps host receive times
            from the recording's common start).
        recording_start_s : float
            That start on the host's monotonic clock: ``RecordResult.start_monotonic``.

        Returns
        -------
        limbkit.sim.arm.ArmTruth
            ``q_t_upperarm``, ``q_t_forearm`` (``R_T,segment``, scalar-first), ``joints`` (ISB coordinates, rad;
            ``shoulder_elevation_deg``, ``elbow_flexion_deg``), ``q_global_trunk`` (``R_GT``),
            ``trunk_heading_deg``, ``upper_arm_m``, ``forearm_m``, and ``q_gs`` the device's true orientation. A
            received sample was measured up to the transport latency (milliseconds) before its ``time``.
        """
        return self.truth_at_host(float(recording_start_s) + np.asarray(recording_time_s, dtype=float))


def run_truth(run, recording_time_s, recording_start_s: float):
    """:meth:`TaskPlayback.truth` of the twin behind one ``RecordResult.runs`` entry (a ``DeviceRun``)."""
    twin = getattr(getattr(run, "device", None), "twin", None)
    if not isinstance(twin, TaskPlayback) or twin.playback is None:
        raise ValueError(f"{getattr(run, 'tracksys', run)}: not a device twin playing an arm task")
    return twin.truth(recording_time_s, recording_start_s)


__all__ = [
    "twin_recording",
    "sample_at",
    "arm_playback",
    "ArmPlayback",
    "PlaybackEpoch",
    "TaskPlayback",
    "join_shared_epoch",
    "leave_shared_epoch",
    "set_shared_epoch",
    "run_truth",
    "TWIN_TASK",
    "TWIN_DEVICES",
    "ARM_TWIN_DEVICES",
    "PREROLL_S",
    "EPOCH_LEAD_S",
]
