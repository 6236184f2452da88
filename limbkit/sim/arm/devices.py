"""Devices on the arm in one session: attachment, clock offset, soft-tissue wobble, and each sensor's trajectory.

Everything drawn for a device in a session is a :class:`DeviceSetup`; :func:`session_motion` evaluates the arm and
every device's sensor frame on the session's truth grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal

from limbkit import frames
from limbkit.sim import sensors
from limbkit.sim.arm.anthropometry import (
    ATTACHMENT_MISALIGNMENT_DEG,
    CLOCK_START_OFFSET_MAX_S,
    WOBBLE,
    WOBBLE_INTEGRATION_FACTOR,
)
from limbkit.sim.arm.geometry import ArmMotion, arm_motion
from limbkit.sim.arm.joint_plans import JointPlan
from limbkit.sim.arm.mounts import ArmMount
from limbkit.sim.arm.rotations import X_AXIS, Y_AXIS, Z_AXIS, axis_rotation, compose_rotations, trajectory_rotated
from limbkit.sim.motion import Trajectory, sample_times
from limbkit.sim.protocol import Protocol


def attachment_rotation(seed: int, protocol: Protocol, mount: ArmMount) -> np.ndarray:
    """The attachment misalignment of a device in this session (scalar-first)."""
    rng = sensors.random_stream(seed, "attachment", protocol.task, protocol.run or 0, mount.tracksys)
    axis = rng.standard_normal(3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0.0, 1.0) * math.radians(ATTACHMENT_MISALIGNMENT_DEG[mount.device])
    return frames.quat_canonical(frames.quat_from_axis_angle(axis, angle))


def clock_start_offset_s(seed: int, protocol: Protocol, mount: ArmMount) -> float:
    """When the device's clock started, on the true clock: a multiple of the truth period in [0, max).

    Devices of one kind share one clock: the MTx units stream through one Xbus Master, the PS Moves into one
    host program, so the offset is drawn per kind (MTx, PS Move, phone), not per unit.
    """
    rng = sensors.random_stream(seed, "clock", protocol.task, protocol.run or 0, mount.device)
    ticks = int(rng.integers(0, int(CLOCK_START_OFFSET_MAX_S * protocol.truth_rate_hz())))
    return ticks / protocol.truth_rate_hz()


def wobble_stiffness_n_per_m(seed: int, protocol: Protocol, mount: ArmMount) -> float:
    """The tangential soft-tissue stiffness under a wobbling device in this session."""
    rng = sensors.random_stream(seed, "wobble", protocol.task, protocol.run or 0, mount.tracksys)
    low, high = WOBBLE.tangential_stiffness_n_per_m
    return float(rng.uniform(low, high))


@dataclass(frozen=True)
class DeviceSetup:
    """Everything fixed for one device in one session."""

    mount: ArmMount
    fs_hz: float
    unit: dict
    q_attachment: np.ndarray
    q_segment_sensor: np.ndarray
    start_offset_s: float
    stiffness_n_per_m: float | None

    @property
    def q_segment_housing(self) -> np.ndarray:
        """``R_segment,H`` of the attached housing (nominal mounting times the attachment misalignment)."""
        return frames.quat_multiply(np.asarray(self.mount.q_segment_sensor, float), self.q_attachment)

    @property
    def q_housing_sensor(self) -> np.ndarray:
        """The unit's own sensor-to-housing misalignment."""
        return np.asarray(self.unit["mount_misalignment_wxyz"], dtype=float)

    def wobble_parameters(self) -> dict | None:
        """The wobble model and this session's stiffness, for the sidecar (None for a rigid device)."""
        if self.stiffness_n_per_m is None:
            return None
        inertia = WOBBLE.inertia_about_contact()
        wn = math.sqrt(self.stiffness_n_per_m / WOBBLE.mass_kg)
        return {
            "model": "I_P theta'' + c theta' + K theta = -I_P alpha - m d x f_P - omega x (I_P omega), housing axes; "
            "theta = (theta_x, theta_y, theta_z) applied as Rx Ry Rz after the attachment",
            "mass_kg": WOBBLE.mass_kg,
            "length_m": WOBBLE.length_m,
            "diameter_m": WOBBLE.diameter_m,
            "com_offset_housing_m": WOBBLE.com_offset_m.tolist(),
            "inertia_about_contact_kg_m2": inertia.tolist(),
            "tangential_stiffness_n_per_m": self.stiffness_n_per_m,
            "natural_frequency_hz": wn / (2.0 * math.pi),
            "damping_ratio": WOBBLE.damping_ratio,
        }


def device_setup(seed: int, protocol: Protocol, mount: ArmMount) -> DeviceSetup:
    """Everything drawn for one device in one session (unit, attachment, clock offset, stiffness)."""
    unit = sensors.draw_unit(mount.device, sensors.random_stream(seed, "unit", mount.tracksys))
    q_attach = attachment_rotation(seed, protocol, mount)
    q_seg_s = frames.quat_canonical(
        frames.quat_multiply(
            frames.quat_multiply(np.asarray(mount.q_segment_sensor, float), q_attach),
            np.asarray(unit["mount_misalignment_wxyz"], float),
        )
    )
    return DeviceSetup(
        mount,
        protocol.device_rates_hz()[mount.tracksys],
        unit,
        q_attach,
        q_seg_s,
        clock_start_offset_s(seed, protocol, mount),
        wobble_stiffness_n_per_m(seed, protocol, mount) if mount.wobble else None,
    )


def _segment_of(motion: ArmMotion, segment: str) -> Trajectory:
    if segment == "upperarm":
        return motion.upperarm
    if segment == "forearm":
        return motion.forearm
    raise ValueError(f"unknown segment {segment!r}; known: upperarm, forearm")


def _second_order_response(drive: np.ndarray, wn: float, zeta: float, fs_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """``x'' + 2 zeta wn x' + wn^2 x = drive`` from equilibrium with ``drive[0]``: (x, x') at the samples.

    First-order-hold discretisation (exact for a piecewise-linear drive), run as an IIR filter.
    """
    a = np.array([[0.0, 1.0], [-wn * wn, -2.0 * zeta * wn]])
    b = np.array([[0.0], [1.0]])
    c = np.eye(2)
    d = np.zeros((2, 1))
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b, c, d), 1.0 / fs_hz, method="foh")
    u = drive - drive[0]
    out = []
    for row in range(2):
        num, den = signal.ss2tf(ad, bd, cd[row : row + 1], dd[row : row + 1])
        out.append(signal.lfilter(num[0], den, u))
    return drive[0] / (wn * wn) + out[0], out[1]


def wobble_rotation(housing: Trajectory, setup: DeviceSetup, fs_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Wobble angles, rates and accelerations (N, 3) of a housing whose nominal motion is ``housing``."""
    inertia = WOBBLE.inertia_about_contact()
    d = WOBBLE.com_offset_m
    f = housing.specific_force()
    w = housing.omega_b_rad_s
    torque = -inertia * housing.alpha_b_rad_s2 - WOBBLE.mass_kg * np.cross(d, f) - np.cross(w, inertia * w)
    wn = math.sqrt(setup.stiffness_n_per_m / WOBBLE.mass_kg)
    zeta = WOBBLE.damping_ratio
    angle = np.empty_like(torque)
    rate = np.empty_like(torque)
    for axis in range(3):
        angle[:, axis], rate[:, axis] = _second_order_response(torque[:, axis] / inertia[axis], wn, zeta, fs_hz)
    accel = torque / inertia - 2.0 * zeta * wn * rate - wn * wn * angle
    return angle, rate, accel


def _wobble_composition(angle, rate, accel):
    rx = axis_rotation(X_AXIS, angle[:, 0], rate[:, 0], accel[:, 0])
    ry = axis_rotation(Y_AXIS, angle[:, 1], rate[:, 1], accel[:, 1])
    rz = axis_rotation(Z_AXIS, angle[:, 2], rate[:, 2], accel[:, 2])
    return compose_rotations(compose_rotations(rx, ry), rz)


@dataclass(frozen=True)
class ArmSessionMotion:
    """The exact motion of a session on the truth grid, and each device's sensor trajectory on that grid."""

    protocol: Protocol
    truth_fs_hz: float
    motion: ArmMotion
    setups: dict
    sensor_trajectories: dict  # tracksys -> Trajectory of the sensor frame on the truth grid
    plan: JointPlan | None = None  # the plan the arm performed (protocol.plan(seed))


def session_motion(protocol: Protocol, seed: int = 0) -> ArmSessionMotion:
    """Evaluate a protocol's arm (its plan under ``seed``) and every device's sensor frame on the truth grid
    (wobble included).
    """
    plan = protocol.plan(seed)
    fs = protocol.truth_rate_hz()
    time_s = sample_times(plan.duration_s, fs)
    motion = arm_motion(plan, time_s)
    setups = {m.tracksys: device_setup(seed, protocol, m) for m in protocol.mounts}
    fine = None
    out = {}
    for tracksys, setup in setups.items():
        segment = _segment_of(motion, setup.mount.segment)
        if setup.stiffness_n_per_m is None:
            out[tracksys] = segment.at_point(setup.mount.lever_arm_m, setup.q_segment_sensor)
            continue
        if fine is None:
            fine_fs = fs * WOBBLE_INTEGRATION_FACTOR
            fine = (fine_fs, arm_motion(plan, sample_times(plan.duration_s, fine_fs)))
        fine_fs, fine_motion = fine
        housing_fine = _segment_of(fine_motion, setup.mount.segment).at_point(
            setup.mount.lever_arm_m, setup.q_segment_housing
        )
        angle, rate, accel = wobble_rotation(housing_fine, setup, fine_fs)
        keep = slice(None, None, WOBBLE_INTEGRATION_FACTOR)
        housing = segment.at_point(setup.mount.lever_arm_m, setup.q_segment_housing)
        wobbling = trajectory_rotated(housing, _wobble_composition(angle[keep], rate[keep], accel[keep]))
        out[tracksys] = wobbling.at_point(WOBBLE.com_offset_m, setup.q_housing_sensor)
    return ArmSessionMotion(protocol, fs, motion, setups, out, plan)


def trajectory_subset(trajectory: Trajectory, index: np.ndarray) -> Trajectory:
    """The samples ``index`` of a trajectory."""
    return Trajectory(
        trajectory.time_s[index],
        trajectory.q_gb[index],
        trajectory.omega_b_rad_s[index],
        trajectory.alpha_b_rad_s2[index],
        trajectory.pos_g_m[index],
        trajectory.acc_g_mps2[index],
    )


def device_sample_index(setup: DeviceSetup, truth_fs_hz: float, n_truth: int) -> np.ndarray:
    """Truth-grid indices of a device's samples: true times ``start_offset + k / fs`` within the session."""
    step = int(round(truth_fs_hz / setup.fs_hz))
    first = int(round(setup.start_offset_s * truth_fs_hz))
    return np.arange(first, n_truth, step)


def mount_description(setup: DeviceSetup) -> dict:
    """A device's mounting as the sidecars record it."""
    return {
        "segment": setup.mount.segment,
        "q_segment_sensor_wxyz": setup.q_segment_sensor.tolist(),
        "q_segment_sensor_nominal_wxyz": list(setup.mount.q_segment_sensor),
        "q_attachment_wxyz": setup.q_attachment.tolist(),
        "lever_arm_segment_m": list(setup.mount.lever_arm_m),
        "lever_arm_is": "skin contact point (the sensor is com_offset_housing_m above it)"
        if setup.mount.wobble
        else "sensor origin",
        "wobble": setup.wobble_parameters(),
    }
