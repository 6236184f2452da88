"""The bench protocols of the paper (calibration, turntable, goniometer) as simulated sessions.

Every protocol mounts a set of devices on one rigid rig (a calibration block, the turntable's platter, the
goniometer arm) and moves the rig through a :class:`~limbkit.sim.motion.MotionPlan`. A protocol becomes one
:class:`~limbkit.recording.Session` with one Recording per device (tracksys ``mtx1``..``mtx4``, ``psmove1``,
``psmove2``, ``wiimote1``, ``wiimote2``, ``phone1``) and one ``truth`` Recording.

The truth recording
    is the rig itself, noise-free, at a rate that is a multiple of every device rate of the session (so each
    device sample instant is a truth sample instant): tracked point ``rig`` with the orientation ``R_GR``
    (``rig_ori``), the angular rate and angular acceleration in rig axes (``rig_gyr``, ``rig_angacc``), the specific
    force at the rig's origin (``rig_acc``) and the Earth's field in rig axes in uT (``rig_mag``). Its sidecar
    stores, for every device, the fixed rotation ``R_RS`` of the device's sensor frame in the rig (nominal
    mounting times the unit's own housing misalignment) and its lever arm. :func:`limbkit.sim.truth.device_truth`
    turns the two into
    the exact truth of one device (orientation, rate, specific force, field). Device gyros additionally sense the
    Earth's rotation (``meta["limbkit"]["site"]["earth_rate_nwu_rad_s"]``); the truth's rates are relative to G.

Random numbers
    come from PCG64 streams keyed explicitly by labels under the dataset seed
    (:func:`limbkit.sim.sensors.random_stream`): a unit's parameters by ``("unit", tracksys)`` (the same physical
    unit in every protocol), its turn-on biases by ``("power-up", task, run, tracksys)`` and its noise by
    ``("noise", task, run, tracksys)``. Adding a protocol or a device changes nothing that was drawn for the others.

Protocol constants below are the twin's; where the paper states a value (speeds, angles, the 30 s goniometer
poses, 5 runs per speed, 3 revolutions) it is used, everything else is marked as the twin's choice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.recording import Recording, Session
from limbkit.sim import sensors
from limbkit.sim.motion import MotionPlan, pose_quaternion, tumble_orientations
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
from limbkit.sim.site import DEFAULT_SITE, Site, SiteField, site_field

REST_S = 5.0
"""Rest before and after every protocol (the twin's choice; the paper asks for rest before each test)."""
POSE_S = 10.0
"""Duration of each static calibration pose (the twin's choice)."""
TRANSITION_S = 3.0
"""Duration of a minimum-jerk move between two poses (the twin's choice)."""
TUMBLE_ORIENTATIONS = 24
TUMBLE_MOVE_S = 4.0
GONIOMETER_ANGLES_DEG = tuple(range(0, 81, 10))
"""Paper E3: 0 to 80 deg in 10 deg steps (9 orientations)."""
GONIOMETER_POSE_S = 30.0
"""Paper E3: 30 s static in each orientation (1500 MTx samples at 50 Hz)."""
ROLL_SWEEP_DEG = 60.0
"""Paper E4: the goniometer arm rotated through 60 deg."""
ROLL_SWEEP_CYCLES = 3
ROLL_SWEEP_MOVE_S = 3.0
ROLL_SWEEP_HOLD_S = 5.0
TURNTABLE_SPEEDS_RPM = {"turntable33": 100.0 / 3.0, "turntable45": 45.0}
"""A DJ turntable's two speeds. The paper writes 33.3 rpm (3.487 rad/s); the record standard and the platter run
at 33 1/3 rpm (3.491 rad/s), which the twin uses: a 0.1 % difference the E1 notebook should keep in mind."""
TURNTABLE_RUNS = 5
"""Paper E1: 5 runs per speed."""
TURNTABLE_REVOLUTIONS = 5
"""Revolutions at constant speed per run (paper E2: at least 3)."""
TURNTABLE_RAMP_S = 1.0
"""Spin-up and spin-down time (the twin's choice)."""
TURNTABLE_RADIUS_M = 0.10
"""Distance of each device's sensor from the spindle (the paper states none; a 12-inch platter has r = 0.15 m)."""

SIXPOS_POSES = (
    ("pose_x_up", "+x", "-z"),
    ("pose_x_down", "-x", "+z"),
    ("pose_y_up", "+y", "+x"),
    ("pose_y_down", "-y", "+x"),
    ("pose_z_up", "+z", "+x"),
    ("pose_z_down", "-z", "+x"),
)
"""Six-position calibration: (event label, rig axis pointing up, rig axis pointing north)."""

MAGCAL_POSES = (
    ("mag_x_north", "+z", "+x"),
    ("mag_x_south", "+z", "-x"),
    ("mag_y_north", "+z", "+y"),
    ("mag_y_south", "+z", "-y"),
    ("mag_z_north", "+x", "+z"),
    ("mag_z_south", "+x", "-z"),
    ("mag_x_up", "+x", "-z"),
    ("mag_x_down", "-x", "+z"),
    ("mag_y_up", "+y", "+x"),
    ("mag_y_down", "-y", "+x"),
    ("mag_z_up", "+z", "+x"),
    ("mag_z_down", "-z", "+x"),
)
"""Magnetometer calibration (paper eq. 22-24): each axis horizontal to magnetic north and south, then vertical."""


@dataclass(frozen=True)
class Mount:
    """A device on the rig.

    Attributes
    ----------
    tracksys : str
        BIDS tracksys label, e.g. ``"psmove1"``; it names the physical unit (same label = same unit).
    device : str
        One of :data:`limbkit.sim.sensors.DEVICES`.
    q_rig_sensor : tuple
        Nominal mounting rotation ``R_RS`` (sensor -> rig), scalar-first.
    lever_arm_m : tuple
        Position of the sensor's origin in rig axes, m.
    """

    tracksys: str
    device: str
    q_rig_sensor: tuple = (1.0, 0.0, 0.0, 0.0)
    lever_arm_m: tuple = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class BenchProtocol(Protocol):
    """A bench session: units on one rigid rig moved by ``plan()``, a :class:`~limbkit.sim.motion.MotionPlan`."""

    def simulate_session(
        self,
        seed: int = 0,
        *,
        field: SiteField | None = None,
        options: sensors.SimulationOptions | None = None,
        site: Site | None = None,
    ):
        """One Recording per mounted unit plus ``truth`` (``field`` may be passed to skip its computation)."""
        field = field if field is not None else site_field(site or DEFAULT_SITE)
        plan = self.plan()
        recordings = {m.tracksys: simulate_device_recording(self, m, plan, field, seed, options) for m in self.mounts}
        recordings["truth"] = simulate_truth_recording(self, plan, field, seed)
        return Session(subject=SUBJECT, task=self.task, run=self.run, recordings=recordings, acq_time=self.acq_time)


# ----------------------------------------------------------------------------------------------------------------
# Motion plans
# ----------------------------------------------------------------------------------------------------------------


def _finish(plan: MotionPlan) -> MotionPlan:
    """Return to the level reference pose if needed, rest, and pad to a whole number of seconds."""
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    if frames.angle_between_quats(plan.orientation, identity) > 1e-12:
        plan.rotate_to(identity, TRANSITION_S + 1.0, "transition")
    plan.hold(REST_S, "rest")
    plan.hold_until(math.ceil(plan.duration_s - 1e-9), "rest")
    return plan


def sixpos_plan() -> MotionPlan:
    """Six static poses (each rig axis up and down) between rests, minimum-jerk transitions."""
    plan = MotionPlan()
    plan.hold(REST_S, "rest")
    for label, up, north in SIXPOS_POSES:
        plan.rotate_to(pose_quaternion(up, north), TRANSITION_S, "transition")
        plan.hold(POSE_S, label)
    return _finish(plan)


def magcal_plan() -> MotionPlan:
    """Each axis horizontal to magnetic north and south, each axis vertical, then a slow tumble."""
    plan = MotionPlan()
    plan.hold(REST_S, "rest")
    for label, up, north in MAGCAL_POSES:
        plan.rotate_to(pose_quaternion(up, north), TRANSITION_S, "transition")
        plan.hold(POSE_S, label)
    for q in tumble_orientations(TUMBLE_ORIENTATIONS):
        plan.rotate_to(q, TUMBLE_MOVE_S, "tumble")
    return _finish(plan)


def turntable_plan(rpm: float, label: str) -> MotionPlan:
    """Rest, spin-up, whole revolutions at ``rpm`` about the vertical, spin-down, rest."""
    rate = rpm * 2.0 * np.pi / 60.0
    plan = MotionPlan()
    plan.hold(REST_S, "rest")
    plan.spin(
        [0.0, 0.0, 1.0],
        rate,
        TURNTABLE_REVOLUTIONS * 60.0 / rpm,
        TURNTABLE_RAMP_S,
        ("turntable_spinup", label, "turntable_spindown"),
    )
    plan.hold(REST_S, "rest")
    plan.hold_until(math.ceil(plan.duration_s - 1e-9), "rest")
    return plan


_GONIOMETER_AXES = {"roll": [1.0, 0.0, 0.0], "pitch": [0.0, 1.0, 0.0], "yaw": [0.0, 0.0, 1.0]}


def goniometer_plan(axis: str) -> MotionPlan:
    """Steps of 10 deg from 0 to 80 deg about the rig's roll, pitch or yaw axis, 30 s static each."""
    axis_g = _GONIOMETER_AXES[axis]
    plan = MotionPlan()
    plan.hold(REST_S, "rest")
    previous = 0.0
    for angle in GONIOMETER_ANGLES_DEG:
        if angle != previous:
            plan.rotate_about(axis_g, np.radians(angle - previous), TRANSITION_S, "transition")
        plan.hold(GONIOMETER_POSE_S, f"goniometer_{axis}_{angle}deg")
        previous = angle
    return _finish(plan)


def roll_sweep_plan() -> MotionPlan:
    """The goniometer arm rolled from 0 to 60 deg and back, three times, with holds at both ends."""
    plan = MotionPlan()
    plan.hold(2.0 * REST_S, "rest")
    for _ in range(ROLL_SWEEP_CYCLES):
        plan.rotate_about([1.0, 0.0, 0.0], np.radians(ROLL_SWEEP_DEG), ROLL_SWEEP_MOVE_S, "roll_sweep_up")
        plan.hold(ROLL_SWEEP_HOLD_S, f"goniometer_roll_{ROLL_SWEEP_DEG:.0f}deg")
        plan.rotate_about([1.0, 0.0, 0.0], -np.radians(ROLL_SWEEP_DEG), ROLL_SWEEP_MOVE_S, "roll_sweep_down")
        plan.hold(ROLL_SWEEP_HOLD_S, "goniometer_roll_0deg")
    return _finish(plan)


# ----------------------------------------------------------------------------------------------------------------
# Protocols
# ----------------------------------------------------------------------------------------------------------------

ALL_UNITS = (
    ("mtx1", "mtx"),
    ("mtx2", "mtx"),
    ("mtx3", "mtx"),
    ("mtx4", "mtx"),
    ("psmove1", "psmove"),
    ("psmove2", "psmove"),
    ("wiimote1", "wiimote"),
    ("wiimote2", "wiimote"),
    ("phone1", "phone"),
)


def _row_of(units, spacing_m: float = 0.06) -> tuple[Mount, ...]:
    """Units side by side along the rig's y axis, aligned with the rig."""
    offset = 0.5 * spacing_m * (len(units) - 1)
    return tuple(
        Mount(label, device, lever_arm_m=(0.0, spacing_m * i - offset, 0.0)) for i, (label, device) in enumerate(units)
    )


def _on_platter(units) -> tuple[Mount, ...]:
    """Units lying flat on the platter at TURNTABLE_RADIUS_M, evenly around the spindle, x pointing outwards."""
    mounts = []
    for i, (label, device) in enumerate(units):
        azimuth = 2.0 * np.pi * i / len(units)
        q = frames.quat_from_axis_angle([0.0, 0.0, 1.0], azimuth)
        arm = (TURNTABLE_RADIUS_M * np.cos(azimuth), TURNTABLE_RADIUS_M * np.sin(azimuth), 0.0)
        mounts.append(Mount(label, device, tuple(float(v) for v in q), tuple(float(v) for v in arm)))
    return tuple(mounts)


def bench_protocols() -> tuple[BenchProtocol, ...]:
    """The bench protocols of the simulated dataset, in writing order."""
    magnetometer_units = tuple(u for u in ALL_UNITS if u[1] != "wiimote")
    gonio_units = tuple(u for u in ALL_UNITS if u[1] != "phone")
    platter_units = (("mtx1", "mtx"), ("psmove1", "psmove"), ("wiimote1", "wiimote"), ("phone1", "phone"))
    out = [
        BenchProtocol(
            "sixpos",
            None,
            "calibration",
            "simulated six-position static calibration: every device on one block, each block axis up and "
            "down for 10 s, minimum-jerk transitions, rest before and after",
            _row_of(ALL_UNITS),
            sixpos_plan,
            f"{ACQ_DATE}T09:00:00",
        ),
        BenchProtocol(
            "magcal",
            None,
            "calibration",
            "simulated magnetometer calibration: each axis horizontal towards magnetic north and south, each "
            "axis vertical (10 s each), then a slow tumble through 24 orientations",
            _row_of(magnetometer_units),
            magcal_plan,
            f"{ACQ_DATE}T09:30:00",
        ),
    ]
    hour = 10
    for task, rpm in TURNTABLE_SPEEDS_RPM.items():
        label = f"turntable_{rpm:.1f}rpm".replace(".0rpm", "rpm")
        for run in range(1, TURNTABLE_RUNS + 1):
            out.append(
                BenchProtocol(
                    task,
                    run,
                    "E1 E2",
                    f"simulated turntable run at {rpm:.2f} rpm: MTx, PS Move, Wii Remote and phone lying on the "
                    f"platter "
                    f"{TURNTABLE_RADIUS_M} m from the spindle; rest, spin-up, {TURNTABLE_REVOLUTIONS} revolutions, "
                    f"spin-down, rest",
                    _on_platter(platter_units),
                    (lambda rpm=rpm, label=label: turntable_plan(rpm, label)),
                    f"{ACQ_DATE}T{hour:02d}:{5 * (run - 1):02d}:00",
                )
            )
        hour += 1
    for minute, axis in ((0, "roll"), (30, "pitch")):
        out.append(_goniometer_protocol(axis, gonio_units, f"{ACQ_DATE}T13:{minute:02d}:00"))
    out.append(_goniometer_protocol("yaw", gonio_units, f"{ACQ_DATE}T14:00:00"))
    out.append(
        BenchProtocol(
            "rollsweep",
            None,
            "E4",
            "simulated goniometer roll sweep: MTx and PS Move together on the goniometer arm, rolled 0 -> 60 -> 0 deg "
            "three times with 5 s holds",
            _row_of((("mtx1", "mtx"), ("psmove1", "psmove"))),
            roll_sweep_plan,
            f"{ACQ_DATE}T14:30:00",
        )
    )
    return tuple(out)


def _goniometer_protocol(axis: str, units, acq_time: str) -> BenchProtocol:
    return BenchProtocol(
        f"goniometer{axis.capitalize()}",
        None,
        "E3",
        f"simulated goniometer accuracy test about {axis}: 4 MTx, 2 PS Move and 2 Wii Remotes on the arm, "
        f"0 to 80 deg in 10 deg steps, 30 s static each",
        _row_of(units),
        (lambda axis=axis: goniometer_plan(axis)),
        acq_time,
        goniometer=True,
    )


# ----------------------------------------------------------------------------------------------------------------
# Sessions
# ----------------------------------------------------------------------------------------------------------------


def actual_mount_rotation(mount: Mount, unit: dict) -> np.ndarray:
    """``R_RS`` of a unit: the nominal mounting rotation times the unit's own housing misalignment."""
    return frames.quat_canonical(
        frames.quat_multiply(np.asarray(mount.q_rig_sensor, float), np.asarray(unit["mount_misalignment_wxyz"], float))
    )


def simulate_device_recording(
    protocol: BenchProtocol,
    mount: Mount,
    plan: MotionPlan,
    field: SiteField,
    seed: int,
    options: sensors.SimulationOptions | None = None,
):
    """One device's Recording for a protocol (see :meth:`BenchProtocol.simulate_session`)."""
    options = options or sensors.SimulationOptions(temperature_c=TEMPERATURE_C)
    fs_hz = protocol.device_rates_hz()[mount.tracksys]
    unit = sensors.draw_unit(mount.device, sensors.random_stream(seed, "unit", mount.tracksys))
    power_up = sensors.draw_power_up(
        mount.device, sensors.random_stream(seed, "power-up", protocol.task, protocol.run or 0, mount.tracksys)
    )
    noise = np.random.SeedSequence(
        entropy=int(seed), spawn_key=sensors.stream_key("noise", protocol.task, protocol.run or 0, mount.tracksys)
    )
    rig = plan.sample(fs_hz)
    q_rs = actual_mount_rotation(mount, unit)
    truth = sensors.sensor_truth(rig.at_point(mount.lever_arm_m, q_rs), field)
    output = sensors.simulate_device(
        mount.device, truth, fs_hz, unit, power_up, noise, tracked_point=mount.tracksys, options=options
    )
    meta = {
        "TaskDescription": protocol.description,
        "Manufacturer": output.manufacturer,
        "ManufacturersModelName": output.model_name,
        "DeviceSerialNumber": f"simulated-{mount.tracksys}",
        "SoftwareVersions": f"{GENERATOR} {SIM_MODEL_VERSION}",
        "limbkit": provenance(
            seed,
            mount.device,
            true_parameters={
                **output.true_parameters,
                "mount": {"q_rig_sensor_wxyz": q_rs.tolist(), "lever_arm_rig_m": list(mount.lever_arm_m)},
            },
        ),
    }
    recording = Recording.from_arrays(
        mount.tracksys,
        fs_hz,
        rig.time_s,
        output.arrays,
        output.units,
        raw_units=output.raw_units or None,
        reference_frame=output.reference_frame,
        meta=meta,
        events=events_table(plan.phases()),
        task_name=protocol.task,
    )
    describe_channels(recording, output.descriptions)
    return recording


def simulate_truth_recording(protocol: BenchProtocol, plan: MotionPlan, field: SiteField, seed: int):
    """The noise-free ``truth`` Recording of a protocol's rig."""
    fs_hz = protocol.truth_rate_hz()
    rig = plan.sample(fs_hz)
    rates = protocol.device_rates_hz()
    mounts = {}
    for mount in protocol.mounts:
        unit = sensors.draw_unit(mount.device, sensors.random_stream(seed, "unit", mount.tracksys))
        mounts[mount.tracksys] = {
            "device": mount.device,
            "sample_rate_hz": rates[mount.tracksys],
            "q_rig_sensor_wxyz": actual_mount_rotation(mount, unit).tolist(),
            "q_rig_sensor_nominal_wxyz": list(mount.q_rig_sensor),
            "lever_arm_rig_m": list(mount.lever_arm_m),
        }
    meta = {
        "TaskDescription": protocol.description + " (noise-free ground truth of the rig)",
        "Manufacturer": "limbkit",
        "ManufacturersModelName": "simulated ground truth",
        "DeviceSerialNumber": "simulated-truth",
        "SoftwareVersions": f"{GENERATOR} {SIM_MODEL_VERSION}",
        "limbkit": provenance(
            seed,
            "truth",
            truth_definition=(
                "rig_ori: R_GR (rig -> NWU); rig_gyr, rig_angacc: angular rate / acceleration of the rig relative to "
                "G in rig axes; rig_acc: specific force R_GR^T (a_G + g z_up) at the rig origin; rig_mag: the Earth's "
                "field in rig axes (uT). A device with mounting R_RS = q_rig_sensor_wxyz at lever arm r: "
                "q_GS = q_GR q_RS, omega_S = R_RS^T omega_R, "
                "f_S = R_RS^T (f_R + alpha_R x r + omega_R x (omega_R x r)), "
                "m_S = R_RS^T m_R (limbkit.sim.experiments.device_truth); its gyro also senses the Earth's rotation."
            ),
            gravity_mps2=frames.GRAVITY_MPS2,
            site=field.as_dict(),
            mounts=mounts,
            experiment=protocol.experiment,
        ),
    }
    arrays = {
        ("rig", "ori"): rig.q_gb + 0.0,  # + 0.0: no signed zeros in the files
        ("rig", "gyr"): rig.omega_b_rad_s + 0.0,
        ("rig", "angacc"): rig.alpha_b_rad_s2 + 0.0,
        ("rig", "acc"): rig.specific_force() + 0.0,
        ("rig", "mag"): rig.magnetic_field(field.field_nwu_ut) + 0.0,
    }
    units = {"ori": "n/a", "gyr": "rad/s", "angacc": "rad/s^2", "acc": "m/s^2", "mag": "uT"}
    recording = Recording.from_arrays(
        "truth",
        fs_hz,
        rig.time_s,
        arrays,
        units,
        reference_frame={"ori": "global"},
        meta=meta,
        events=events_table(plan.phases()),
        task_name=protocol.task,
    )
    describe_channels(
        recording,
        {
            "ori": "true orientation R_GR of the rig",
            "gyr": "true angular rate of the rig (relative to G)",
            "angacc": "true angular acceleration of the rig",
            "acc": "true specific force at the rig origin",
            "mag": "the Earth's field (IGRF) in rig axes",
        },
    )
    return recording
