"""The arm-task protocols (:class:`ArmProtocol`, :func:`arm_protocols`) and their simulated sessions."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.recording import Recording, Session
from limbkit.sim import sensors
from limbkit.sim.arm.anthropometry import BAG_COUNT, BODY_HEIGHT_M, TRUNK_HEADING_DEG
from limbkit.sim.arm.devices import (
    ArmSessionMotion,
    DeviceSetup,
    device_sample_index,
    mount_description,
    session_motion,
    trajectory_subset,
)
from limbkit.sim.arm.geometry import ArmGeometry
from limbkit.sim.arm.mounts import phone_devices, two_segment_devices
from limbkit.sim.arm.task_plans import (
    ABDUCTION_CYCLES,
    ABDUCTION_HEALTHY_DEG,
    ABDUCTION_TIMING_S,
    ELBOW_CYCLES,
    ELBOW_FLEXION_DEG,
    abduction_healthy_plan,
    abduction_patient_plan,
    bean_bag_plan,
    elbow_extension_plan,
    nine_peg_plan,
)
from limbkit.sim.motion import Trajectory
from limbkit.sim.protocol import (
    ACQ_DATE,
    GENERATOR,
    SIM_MODEL_VERSION,
    SUBJECT,
    TEMPERATURE_C,
    Protocol,
    describe_channels,
    events_table,
    provenance,
)
from limbkit.sim.site import DEFAULT_SITE, site_field

ARM_MODEL_VERSION = "1.1"
"""Version of the arm-task twin (in every arm sidecar); it changes whenever the simulated arm numbers change."""


@dataclass(frozen=True)
class ArmProtocol(Protocol):
    """An arm-task session: units strapped to the arm (``mounts``: :class:`~limbkit.sim.arm.mounts.ArmMount`).

    ``plan(seed)`` is the task's :class:`~limbkit.sim.arm.joint_plans.JointPlan` under ``seed`` (``plan(None)``:
    the nominal plan); deterministic.
    """

    def simulate_session(self, seed: int = 0, *, field=None, options=None, site=None):
        """See :func:`simulate_arm_session`."""
        return simulate_arm_session(self, seed, field=field, options=options, site=site)


_SYNTHETIC = "simulated two-segment arm (limbkit arm-task twin): "


def arm_protocols() -> tuple[ArmProtocol, ...]:
    """The arm-task protocols, in writing order (appended to :func:`limbkit.sim.experiments.protocols`)."""
    four = two_segment_devices()
    out = []
    varied = "each cycle's peak and durations vary about the nominal with spreads measured on real repetitions (WISE)"
    for run in (1, 2):
        t = ABDUCTION_TIMING_S[run]
        out.append(
            ArmProtocol(
                "abductionHealthy",
                run,
                "E5 E9",
                _SYNTHETIC + f"healthy shoulder abduction/adduction in the frontal plane to about "
                f"{ABDUCTION_HEALTHY_DEG:.0f} deg, {ABDUCTION_CYCLES} cycles (nominal up {t['up']} s, "
                f"hold {t['top']} s, "
                f"down {t['down']} s), elbow extended; MTx and PS Move on the upper arm and the forearm; runs 1 and 2 "
                f"differ in nominal timing (test-retest); {varied}",
                four,
                (lambda seed, run=run: abduction_healthy_plan(run, seed)),
                f"{ACQ_DATE}T15:{10 * (run - 1):02d}:00",
            )
        )
    out.append(
        ArmProtocol(
            "abductionPatient",
            None,
            "E5",
            _SYNTHETIC + "patient's restricted shoulder abduction to about 30 deg in overlapping submovements with a "
            "small reversal and elbow flexion synergy, 2 cycles; MTx and PS Move on the upper arm and the forearm; "
            + varied.replace("(WISE)", "of healthy people (WISE, a stand-in)"),
            four,
            abduction_patient_plan,
            f"{ACQ_DATE}T15:30:00",
        )
    )
    out.append(
        ArmProtocol(
            "elbowExtension",
            None,
            "E6",
            _SYNTHETIC + f"elbow flexion to about {ELBOW_FLEXION_DEG:.0f} deg and extension, {ELBOW_CYCLES} cycles, "
            f"upper arm hanging still; one MTx and the phone strapped to the forearm; {varied}",
            phone_devices(),
            elbow_extension_plan,
            f"{ACQ_DATE}T15:40:00",
        )
    )
    out.append(
        ArmProtocol(
            "ninePeg",
            None,
            "E7",
            _SYNTHETIC + "nine-hole peg test: 3 x 3 holes 3 cm apart, pegs picked from a bowl, one wrist path per peg "
            "(grasp, lifted transfer, place, return); MTx and PS Move on the upper arm and the forearm",
            four,
            (lambda seed: nine_peg_plan()),
            f"{ACQ_DATE}T15:50:00",
        )
    )
    out.append(
        ArmProtocol(
            "beanBag",
            None,
            "E8",
            _SYNTHETIC + f"bean bag test: {BAG_COUNT} bags carried 30 cm across the table in three-piece transfers "
            "(a patient's movement); MTx and PS Move on the upper arm and the forearm",
            four,
            (lambda seed: bean_bag_plan()),
            f"{ACQ_DATE}T16:00:00",
        )
    )
    return tuple(out)


ARM_TASKS = ("abductionHealthy", "abductionPatient", "elbowExtension", "ninePeg", "beanBag")
"""The arm tasks of the simulated dataset (:func:`arm_protocols`)."""


def arm_protocol(task: str, run: int | None = None) -> ArmProtocol:
    """The arm-task protocol of ``task`` (``run`` 1 by default for ``abductionHealthy``, the only task with runs)."""
    candidates = [p for p in arm_protocols() if p.task == task]
    if not candidates:
        raise ValueError(f"unknown arm task {task!r}; arm tasks: {', '.join(ARM_TASKS)}")
    runs = sorted(p.run for p in candidates if p.run is not None)
    if run is None:
        run = runs[0] if runs else None
    for p in candidates:
        if p.run == run:
            return p
    raise ValueError(f"arm task {task!r} has no run {run!r}; runs: {runs or 'none'}")


_TRUNK_FRAME_LEVEL = {
    "SpatialAxes": "FLU",
    "RotationRule": "right-hand",
    "RotationOrder": "n/a",
    "Description": "Trunk frame T of the simulated subject: origin at the right shoulder (glenohumeral centre), x "
    "anterior, y to the subject's left, z up (ISB thorax axes relabelled X = x, Y = z, Z = -y); "
    "R_GT is meta['limbkit']['arm']['q_global_trunk_wxyz'].",
}


JOINT_CONVENTION = (
    "R_T,humerus = Rz(plane_of_elevation) Rx(-elevation) Rz(axial_rotation) (ISB Y-X-Y, Wu et al. 2005, with ISB "
    "Y = trunk z, X = trunk x); R_humerus,forearm = R_-y(elbow_flexion) Rz(pronation) (ISB Z-X-Y, carrying angle "
    "0); segment frames parallel to T with the arm hanging, elbow extended, thumb forward; segment z proximal, "
    "the distal joint at (0, 0, -length)"
)


def simulate_arm_session(protocol: Protocol, seed: int = 0, *, field=None, options=None, site=None):
    """Simulate one arm-task protocol: a Session with every device's Recording plus ``truth``."""
    field = field if field is not None else site_field(site or DEFAULT_SITE)
    options = options or sensors.SimulationOptions(temperature_c=TEMPERATURE_C)
    state = session_motion(protocol, seed)
    plan_phases = state.plan.phases()
    n_truth = len(state.motion.joints.time_s)
    recordings = {}
    for tracksys, setup in state.setups.items():
        index = device_sample_index(setup, state.truth_fs_hz, n_truth)
        trajectory = trajectory_subset(state.sensor_trajectories[tracksys], index)
        recordings[tracksys] = device_recording(protocol, setup, trajectory, field, options, seed)
    recordings["truth"] = _truth_recording(protocol, state, plan_phases, field, seed)
    return Session(
        subject=SUBJECT, task=protocol.task, run=protocol.run, recordings=recordings, acq_time=protocol.acq_time
    )


def device_recording(protocol: ArmProtocol, setup: DeviceSetup, trajectory: Trajectory, field, options, seed: int):
    """One device's raw Recording from its sensor trajectory at its own samples (device clock from 0)."""
    mount = setup.mount
    tracksys = mount.tracksys
    truth = sensors.sensor_truth(trajectory, field)
    power_up = sensors.draw_power_up(
        mount.device, sensors.random_stream(seed, "power-up", protocol.task, protocol.run or 0, tracksys)
    )
    noise = np.random.SeedSequence(
        entropy=int(seed), spawn_key=sensors.stream_key("noise", protocol.task, protocol.run or 0, tracksys)
    )
    output = sensors.simulate_device(
        mount.device, truth, setup.fs_hz, setup.unit, power_up, noise, tracked_point=tracksys, options=options
    )
    device_time = np.arange(len(trajectory.time_s), dtype=float) / setup.fs_hz
    meta = {
        "TaskDescription": protocol.description,
        "Manufacturer": output.manufacturer,
        "ManufacturersModelName": output.model_name,
        "DeviceSerialNumber": f"simulated-{tracksys}",
        "SoftwareVersions": f"{GENERATOR} {SIM_MODEL_VERSION}",
        "limbkit": provenance(
            seed,
            mount.device,
            arm_model_version=ARM_MODEL_VERSION,
            true_parameters={
                **output.true_parameters,
                "mount": mount_description(setup),
                "clock": {
                    "start_offset_s": setup.start_offset_s,
                    "definition": "device time t_device = t_true - start_offset_s (the device started "
                    "recording start_offset_s after the truth's time zero)",
                },
            },
        ),
    }
    recording = Recording.from_arrays(
        tracksys,
        setup.fs_hz,
        device_time,
        output.arrays,
        output.units,
        raw_units=output.raw_units or None,
        reference_frame=output.reference_frame,
        meta=meta,
        events=None,
        task_name=protocol.task,
    )
    describe_channels(recording, output.descriptions)
    return recording


def _truth_recording(protocol: ArmProtocol, state: ArmSessionMotion, phases, field, seed: int):
    motion = state.motion
    geometry = ArmGeometry()
    arrays = {
        ("upperarm", "ori"): motion.upperarm.q_gb + 0.0,
        ("upperarm", "gyr"): motion.upperarm.omega_b_rad_s + 0.0,
        ("forearm", "ori"): motion.forearm.q_gb + 0.0,
        ("forearm", "gyr"): motion.forearm.omega_b_rad_s + 0.0,
        ("elbow", "pos"): motion.elbow_t_m + 0.0,
        ("wrist", "pos"): motion.wrist_t_m + 0.0,
    }
    wobbling = [t for t, s in state.setups.items() if s.mount.wobble]
    for tracksys in wobbling:
        arrays[(tracksys, "ori")] = state.sensor_trajectories[tracksys].q_gb + 0.0
        arrays[(tracksys, "gyr")] = state.sensor_trajectories[tracksys].omega_b_rad_s + 0.0
    mounts = {}
    for tracksys, setup in state.setups.items():
        mounts[tracksys] = {
            "device": setup.mount.device,
            "sample_rate_hz": setup.fs_hz,
            "clock_start_offset_s": setup.start_offset_s,
            **mount_description(setup),
        }
    meta = {
        "TaskDescription": protocol.description + " (noise-free ground truth of the arm)",
        "Manufacturer": "limbkit",
        "ManufacturersModelName": "simulated ground truth",
        "DeviceSerialNumber": "simulated-truth",
        "SoftwareVersions": f"{GENERATOR} {SIM_MODEL_VERSION}",
        "limbkit": provenance(
            seed,
            "truth",
            arm_model_version=ARM_MODEL_VERSION,
            truth_definition=(
                "true clock; upperarm_ori / forearm_ori: R_G,segment (segment -> NWU); upperarm_gyr / forearm_gyr: "
                "segment rate relative to G in segment axes; elbow_pos / wrist_pos: joint positions in the trunk frame "
                "T (m, shoulder at the origin); <tracksys>_ori / _gyr: the true R_GS and rate of a device with "
                "soft-tissue wobble. A rigid device: q_GS = q_G,segment q_segment_sensor, omega_S = R^T omega_segment "
                "(limbkit.sim.arm.device_truth); its samples are at true times clock_start_offset_s + k / "
                "sample_rate_hz; its gyro also senses the Earth's rotation."
            ),
            arm={
                "upper_arm_m": geometry.upper_arm_m,
                "forearm_m": geometry.forearm_m,
                "body_height_m": BODY_HEIGHT_M,
                "side": "right",
                "q_global_trunk_wxyz": list(geometry.q_gt),
                "trunk_heading_deg": TRUNK_HEADING_DEG,
                "joint_convention": JOINT_CONVENTION,
                "reference_pose": "arm hanging, elbow extended, thumb forward (segment frames parallel to T); "
                "held during the first rest",
            },
            gravity_mps2=frames.GRAVITY_MPS2,
            site=field.as_dict(),
            mounts=mounts,
            experiment=protocol.experiment,
            **({"plan_variation": state.plan.variation} if state.plan is not None and state.plan.variation else {}),
        ),
    }
    units = {"ori": "n/a", "gyr": "rad/s", "pos": "m"}
    recording = Recording.from_arrays(
        "truth",
        state.truth_fs_hz,
        motion.joints.time_s,
        arrays,
        units,
        reference_frame={"ori": "global", "gyr": "local", "pos": "trunk"},
        meta=meta,
        events=events_table(phases),
        task_name=protocol.task,
    )
    recording.channels_sidecar["reference_frame"] = {"Levels": {"trunk": _TRUNK_FRAME_LEVEL}}
    descriptions = {
        "ori": "true orientation R_G,segment (or R_GS of a wobbling device)",
        "gyr": "true angular rate relative to G, own axes",
        "pos": "true joint position, trunk frame",
    }
    describe_channels(recording, descriptions)
    return recording
