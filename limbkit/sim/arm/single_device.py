"""One device alone on the arm: what a device twin plays (:mod:`limbkit.devices.twins.source`), and the arm's truth.

:func:`simulate_arm_device` straps one unit to the upper arm or the forearm with the task's :func:`nominal_mount`
and simulates it at its single-unit rate; :meth:`ArmDeviceSession.truth` gives the arm at any task time.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from limbkit.sim import sensors
from limbkit.sim.arm.anthropometry import TRUNK_HEADING_DEG
from limbkit.sim.arm.devices import DeviceSetup, session_motion
from limbkit.sim.arm.geometry import ArmGeometry, arm_motion
from limbkit.sim.arm.joint_plans import JOINTS, JointPlan, delayed_plan
from limbkit.sim.arm.mounts import SEGMENTS, ArmMount, two_segment_devices
from limbkit.sim.arm.sessions import ArmProtocol, arm_protocol, device_recording
from limbkit.sim.motion import Trajectory
from limbkit.sim.protocol import TEMPERATURE_C
from limbkit.sim.site import DEFAULT_SITE, site_field


def nominal_mount(protocol: ArmProtocol, device: str, segment: str, tracksys: str | None = None) -> ArmMount:
    """The nominal mounting of a ``device`` on ``segment`` in ``protocol``, for the unit ``tracksys``.

    It is the protocol's own mount of a device of that kind on that segment (the first one), else the two-segment
    set-up's (:func:`two_segment_devices`): e.g. an MTx on the upper arm in ``elbowExtension``, where the protocol
    has none, is strapped as in the abduction tasks. Only the label changes (``tracksys``, default
    ``<device>1``): the label names the physical unit (its drawn parameters), the mount where it sits.
    """
    if segment not in SEGMENTS:
        raise ValueError(f"unknown segment {segment!r}; segments: {', '.join(SEGMENTS)}")
    for mount in tuple(protocol.mounts) + two_segment_devices():
        if mount.device == device and mount.segment == segment:
            return ArmMount(
                tracksys or f"{device}1", device, segment, mount.q_segment_sensor, mount.lever_arm_m, mount.wobble
            )
    raise ValueError(
        f"no nominal mounting of a {device} on the {segment}: the arm tasks strap "
        f"{sorted({m.device for m in two_segment_devices()})}"
    )


@dataclass(frozen=True)
class ArmTruth:
    """The exact arm at given times (what a test compares a pipeline's joint angles with; never the pipeline's).

    Attributes
    ----------
    task_time_s : (N,) s
        Time in the task plan at which the arm was evaluated (0 = the task's start; the reference pose before it).
    q_t_upperarm, q_t_forearm : (N, 4)
        Segment orientations ``R_T,segment`` in the trunk frame T (x anterior, y left, z up), scalar-first.
    joints : (N, 5) rad
        The ISB joint coordinates :data:`JOINTS` (plane of elevation, elevation, axial rotation, elbow flexion,
        pronation), as :func:`segment_rotations` composes them.
    elbow_t_m, wrist_t_m : (N, 3) m
        Joint positions in T (shoulder at the origin).
    q_gs : (N, 4)
        The device's true sensor orientation ``R_GS`` (soft-tissue wobble included for a PS Move), scalar-first.
    q_global_trunk : (4,)
        ``R_GT``: the trunk frame in the global NWU frame (a rotation about z by ``trunk_heading_deg``).
    trunk_heading_deg : float
        The trunk's heading, degrees west of magnetic north.
    upper_arm_m, forearm_m : float
        Segment lengths.
    segment : str
        The segment the device is strapped to.
    """

    task_time_s: np.ndarray
    q_t_upperarm: np.ndarray
    q_t_forearm: np.ndarray
    joints: np.ndarray
    elbow_t_m: np.ndarray
    wrist_t_m: np.ndarray
    q_gs: np.ndarray
    q_global_trunk: np.ndarray
    trunk_heading_deg: float
    upper_arm_m: float
    forearm_m: float
    segment: str
    joint_names: tuple = JOINTS

    @property
    def shoulder_elevation_deg(self) -> np.ndarray:
        """Shoulder elevation, deg."""
        return np.degrees(self.joints[:, 1])

    @property
    def elbow_flexion_deg(self) -> np.ndarray:
        """Elbow flexion, deg."""
        return np.degrees(self.joints[:, 3])


@dataclass(frozen=True)
class ArmDeviceSession:
    """One device alone on the arm performing a task after ``lead_s`` s in the reference pose.

    ``recording`` is the device's raw Recording (SIMULATED), sampled at the device's single-unit rate from motion
    time ``-lead_s`` (its row ``lead_samples`` is the task's start); ``sensor_trajectory`` the device's exact
    sensor frame on the same samples. The unit is ``mount.tracksys`` under ``seed`` (:func:`device_setup`: the
    same label and seed give the same drawn unit parameters in every task and on either segment); the session's
    own draws (turn-on biases, noise, attachment misalignment, soft-tissue stiffness) are keyed by the task, run
    and label like every arm session's. The arm performs the task's plan under ``seed``, the same plan as the
    simulated dataset's session of that task and run under that seed (:func:`plan_rng` is keyed by seed, task and
    run only). The device's clock starts at motion time ``-lead_s`` (no clock offset).
    """

    protocol: ArmProtocol
    setup: DeviceSetup
    task_plan: JointPlan
    lead_s: float
    recording: object
    sensor_trajectory: Trajectory
    geometry: ArmGeometry

    @property
    def fs_hz(self) -> float:
        """The device's rate, Hz."""
        return self.setup.fs_hz

    @property
    def lead_samples(self) -> int:
        """Samples before the task's start."""
        return int(round(self.lead_s * self.fs_hz))

    @property
    def task_samples(self) -> int:
        """Samples of the task itself."""
        return int(round(self.task_plan.duration_s * self.fs_hz))

    def truth(self, task_time_s, device_rows=None) -> ArmTruth:
        """The arm at task times ``task_time_s`` (the reference pose before 0, the last posture after the end);
        ``q_gs`` from the device's samples ``device_rows`` (rows of :attr:`recording`; default the nearest row).
        """
        t = np.atleast_1d(np.asarray(task_time_s, dtype=float))
        motion = arm_motion(self.task_plan, t, self.geometry)
        if device_rows is None:
            device_rows = np.clip(
                np.round((t + self.lead_s) * self.fs_hz).astype(int), 0, len(self.sensor_trajectory.time_s) - 1
            )
        q_gt = np.asarray(self.geometry.q_gt, dtype=float)
        return ArmTruth(
            task_time_s=t,
            q_t_upperarm=motion.q_t_upperarm,
            q_t_forearm=motion.q_t_forearm,
            joints=motion.joints.q,
            elbow_t_m=motion.elbow_t_m,
            wrist_t_m=motion.wrist_t_m,
            q_gs=self.sensor_trajectory.q_gb[np.asarray(device_rows, dtype=int)],
            q_global_trunk=q_gt,
            trunk_heading_deg=TRUNK_HEADING_DEG,
            upper_arm_m=self.geometry.upper_arm_m,
            forearm_m=self.geometry.forearm_m,
            segment=self.setup.mount.segment,
        )


def simulate_arm_device(
    task: str,
    device: str,
    segment: str = "upperarm",
    seed: int = 0,
    *,
    tracksys: str | None = None,
    run: int | None = None,
    lead_s: float = 0.0,
    field=None,
    options=None,
) -> ArmDeviceSession:
    """Simulate one ``device`` alone, strapped to ``segment`` with its :func:`nominal_mount`, performing ``task``.

    Streaming alone, the device runs at its single-unit rate (:func:`limbkit.sim.sensors.sample_rate_hz`); the
    session's truth grid is its own samples (the wobble is integrated :data:`WOBBLE_INTEGRATION_FACTOR` times
    finer). ``lead_s`` (a whole number of samples) of the reference pose come before the task, whose plan is
    ``protocol.plan(seed)``, as in the simulated session of that task under ``seed``. Adds nothing to the
    simulated dataset and draws nothing any of its sessions uses but the unit's parameters and that plan.
    """
    base = arm_protocol(task, run)
    mount = nominal_mount(base, device, segment, tracksys)
    task_plan = base.plan(seed)  # the same plan as the simulated session's under this seed
    protocol = dataclasses.replace(base, mounts=(mount,), plan=lambda s: delayed_plan(base.plan(s), lead_s))
    fs = protocol.truth_rate_hz()
    if abs(lead_s * fs - round(lead_s * fs)) > 1e-9:
        raise ValueError(f"lead_s={lead_s} is not a whole number of samples at {fs} Hz")
    field = field if field is not None else site_field(DEFAULT_SITE)
    options = options or sensors.SimulationOptions(temperature_c=TEMPERATURE_C)
    state = session_motion(protocol, seed)
    setup = dataclasses.replace(state.setups[mount.tracksys], start_offset_s=0.0)
    trajectory = state.sensor_trajectories[mount.tracksys]
    recording = device_recording(protocol, setup, trajectory, field, options, seed)
    return ArmDeviceSession(protocol, setup, task_plan, float(lead_s), recording, trajectory, ArmGeometry())
