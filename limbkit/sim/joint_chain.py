"""Simulated two-segment joint chains with two inertial sensors: test data for joint kinematics (synthetic).

Two chains, both simulated (every result says ``synthetic=True`` and carries its seed and every parameter):

* :func:`simulate_hinge_chain`: a proximal segment turning in 3-D about a fixed proximal joint and a distal
  segment on a hinge about an axis fixed in the proximal segment;
* :func:`simulate_arm_chain`: upper arm and forearm with a moving 3-DoF shoulder and an elbow that flexes about
  an axis tilted by a carrying angle, optionally with pronation-supination about the forearm's long axis
  (a 2-DoF elbow), with flexion-extension and pronation-supination blocks for functional calibration.

One sensor sits on each segment at a lever arm, strapped on with a nominal mounting (one of the 24 axis-aligned
rotations, drawn per seed and sensor, or given) times a strap misalignment (a rotation by an angle drawn in
``strap_misalignment_deg`` about a random axis). Its gyroscope, accelerometer and magnetometer follow from the
sensor's one exact trajectory (:mod:`limbkit.sim.joint_chain_motion`, :meth:`limbkit.sim.motion.Trajectory.at_point`):
``gyr = omega_S``, ``acc = R_GS^T (a_G + g z_up)``, ``mag = R_GS^T B_G(p, t)``.

The outputs are what a user has after limbkit's calibration, in SI units in the sensor frames: the truth plus the
residual errors of the device's row of :data:`limbkit.sim.error_model.ERROR_MODEL` (``"psmove"`` or ``"mtx"``):

* ``noise``: white noise of the table's density at the output rate (``ND sqrt(fs/2)`` per sample), per sensor;
* ``bias``: the table's turn-on (power-up) bias, which a calibration from another session leaves, plus its bias
  random walk from zero at the first sample;
* ``quantize``: rounding to the table's quantisation step; values are clipped to the table's range.

Not modelled: the Earth's rotation (7.3e-5 rad/s, below the residual gyro biases), residual scale and
misalignment errors (no post-calibration rows in the table), the devices' own sample rates (``fs_hz`` is free).
Effects that are off by default: soft-tissue wobble (``soft_tissue_deg``), an indoor magnetic disturbance
(``magnetic_disturbance``) and lost samples (``lost_sample_fraction``, bursts of NaN rows, counted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit.sim import sensors
from limbkit.sim.arm.anthropometry import FOREARM_M, FOREARM_RADIUS_M, UPPER_ARM_M, UPPER_ARM_RADIUS_M
from limbkit.sim.arm.rotations import X_AXIS, Y_AXIS, Z_AXIS, axis_rotation, compose_rotations, trajectory_rotated
from limbkit.sim.error_model import parameter, parameter_value
from limbkit.sim.joint_chain_motion import (
    ARM_JOINTS,
    ARM_START_POSE_DEG,
    IndoorField,
    KnotPlan,
    arm_plan,
    constant_rotation,
    hinge_plan,
    motion_gate,
    random_rotation,
    soft_tissue_wobble,
)
from limbkit.sim.motion import Trajectory, sample_times
from limbkit.sim.site import site_field

CHAIN_DEVICES = ("psmove", "mtx")
"""Devices whose residual errors the chains can carry."""

HINGE_PROXIMAL_LENGTH_M = 0.30
HINGE_DISTAL_LENGTH_M = 0.25
HINGE_SKIN_OFFSET_M = 0.04
"""Hinge chain geometry (the twin's choice): segment lengths and the sensors' height above the long axis, m."""

SENSOR_AT_FRACTION = 0.6
"""Sensors of the hinge chain sit at this fraction of their segment's length from its proximal end."""

HINGE_AXIS_ELEVATION_DEG = (25.0, 50.0)
"""The hinge axis at rest points this far above the horizon (drawn), so it is neither vertical nor horizontal."""

CARRYING_ANGLE_DEG = (5.0, 15.0)
"""Range of the drawn carrying angle (deg): the elbow's flexion axis is the medial-lateral axis tilted by it."""

ARM_SENSOR_AT_FRACTION = (0.6, 0.75)
"""Upper-arm and forearm sensors at these fractions of their segment's length from its proximal joint."""

_OCTAHEDRAL = Rotation.create_group("O")


@dataclass(frozen=True)
class JointChainRecording:
    """A simulated two-segment chain with one sensor per segment (synthetic; calibrated SI units).

    Sensor 1 is on the proximal segment (upper arm), sensor 2 on the distal segment (forearm). Tuples hold
    ``(sensor 1, sensor 2)`` or ``(segment 1, segment 2)``.

    Attributes
    ----------
    time_s : numpy.ndarray
        (N,) sample times, s.
    fs_hz : float
        Sample rate, Hz.
    gyr_rad_s, acc_mps2, mag_ut : tuple of numpy.ndarray
        (N, 3) angular rate (rad/s), specific force (m/s^2) and magnetic field (uT) in each sensor's frame, NaN
        in lost rows.
    q_gs_true : tuple of numpy.ndarray
        (N, 4) true sensor orientations ``R_GS`` (scalar-first, G = NWU), soft-tissue wobble included.
    q_g_segment_true : tuple of numpy.ndarray
        (N, 4) true segment orientations ``R_G,segment``.
    q_segment_sensor : tuple of numpy.ndarray
        (4,) true mountings ``R_segment,S`` at rest (nominal times strap misalignment, without soft tissue).
    joint_axes_segment : numpy.ndarray
        (k, 3) unit joint axes: the hinge (flexion) axis in the proximal segment's frame and, for the 2-DoF
        elbow, the pronation axis in the forearm's frame.
    joint_axes_sensor : tuple of numpy.ndarray
        (3,) the hinge (flexion) axis in sensor 1's and in sensor 2's frame (mountings at rest), the same
        physical direction: ``R_GS1 j1 = R_GS2 j2`` (for the 2-DoF elbow, at zero pronation).
    joint_angles_true_rad : numpy.ndarray
        (N, k) hinge (flexion) angle, and pronation for the 2-DoF elbow, rad; zero in the straight pose where the
        segment frames coincide. ``R_1,2 = R_j1(flexion) R_j2(pronation)``.
    lost : tuple of numpy.ndarray
        (N,) bool, True where a sensor's sample was lost (its row is NaN).
    phases : dict
        Name -> (start, stop) sample indices, stop exclusive: ``static_start``, ``pause_<i>``, ``moving`` (hinge)
        or ``flexion_extension``, ``pronation_supination``, ``free`` (arm).
    static_pose_angles_rad : numpy.ndarray
        (k,) joint angles of the static starting pose, rad.
    description : dict
        Seed, every argument, everything drawn, the error-model rows used (value and source), lost counts.
    pronation_axis_sensor : numpy.ndarray or None
        (3,) the pronation axis in sensor 2's frame (2-DoF elbow), else None.
    joint_center_sensor_m : tuple of numpy.ndarray
        (3,) the joint centre (hinge point, elbow) relative to each sensor's origin, in that sensor's frame, m
        (mountings at rest).
    synthetic : bool
        Always True: these data are simulated.
    """

    time_s: np.ndarray
    fs_hz: float
    gyr_rad_s: tuple
    acc_mps2: tuple
    mag_ut: tuple
    q_gs_true: tuple
    q_g_segment_true: tuple
    q_segment_sensor: tuple
    joint_axes_segment: np.ndarray
    joint_axes_sensor: tuple
    joint_angles_true_rad: np.ndarray
    lost: tuple
    phases: dict
    static_pose_angles_rad: np.ndarray
    description: dict
    pronation_axis_sensor: np.ndarray | None = None
    joint_center_sensor_m: tuple = ()
    synthetic: bool = True

    @property
    def lost_counts(self) -> tuple[int, int]:
        """Number of lost samples of sensor 1 and sensor 2."""
        return int(self.lost[0].sum()), int(self.lost[1].sum())

    def phase_slice(self, name: str) -> slice:
        """The samples of phase ``name`` as a slice (KeyError naming the phases when absent)."""
        if name not in self.phases:
            raise KeyError(f"no phase {name!r}; phases: {sorted(self.phases)}")
        start, stop = self.phases[name]
        return slice(start, stop)


# ----------------------------------------------------------------------------------------------------------------
# Validation
# ----------------------------------------------------------------------------------------------------------------


def _check_common(
    duration_s, fs_hz, device, lost_sample_fraction, strap_misalignment_deg, soft_tissue_deg, static_start_s
) -> None:
    if device not in CHAIN_DEVICES:
        raise ValueError(f"device must be one of {CHAIN_DEVICES}, got {device!r}")
    if not (np.isfinite(fs_hz) and fs_hz > 0):
        raise ValueError(f"fs_hz must be a positive rate in Hz, got {fs_hz!r}")
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration_s must be positive, got {duration_s!r}")
    if not (np.isfinite(static_start_s) and 0.0 <= static_start_s < duration_s - 5.0):
        raise ValueError(f"static_start_s must be in [0, duration_s - 5 s), got {static_start_s!r}")
    if not (np.isfinite(lost_sample_fraction) and 0.0 <= lost_sample_fraction < 0.5):
        raise ValueError(f"lost_sample_fraction must be in [0, 0.5), got {lost_sample_fraction!r}")
    bounds = np.asarray(strap_misalignment_deg, dtype=float)
    if bounds.shape != (2,) or not np.all(np.isfinite(bounds)) or not 0.0 <= bounds[0] <= bounds[1] <= 180.0:
        raise ValueError(f"strap_misalignment_deg must be (low, high) with 0 <= low <= high <= 180, got {bounds}")
    if not (np.isfinite(soft_tissue_deg) and soft_tissue_deg >= 0):
        raise ValueError(f"soft_tissue_deg must be a non-negative RMS angle in deg, got {soft_tissue_deg!r}")
    sample_times(duration_s, fs_hz)  # raises when the duration is no whole number of samples


def _unit_axis(axis, name: str) -> np.ndarray:
    if isinstance(axis, str):
        if axis not in ("x", "y", "z"):
            raise ValueError(f"{name} must be 'x', 'y', 'z' or a unit vector (3,), got {axis!r}")
        return np.eye(3)["xyz".index(axis)]
    v = np.asarray(axis, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be 'x', 'y', 'z' or a finite (3,) vector, got shape {v.shape}")
    if abs(np.linalg.norm(v) - 1.0) > 1e-6:
        raise ValueError(f"{name} must be a unit vector, got norm {np.linalg.norm(v):.6g}")
    return v / np.linalg.norm(v)


def _nominal_mounts(nominal_mounts, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, list]:
    drawn = [int(i) for i in rng.integers(0, len(_OCTAHEDRAL), size=2)]
    if nominal_mounts is None:
        quats = [frames.quat_from_rotation(_OCTAHEDRAL[i]) for i in drawn]
        return quats[0], quats[1], drawn
    q = np.asarray(nominal_mounts, dtype=float)
    if q.shape != (2, 4) or not np.all(np.isfinite(q)) or np.any(np.abs(np.linalg.norm(q, axis=1) - 1.0) > 1e-6):
        raise ValueError(f"nominal_mounts must be two unit quaternions (2, 4) [w, x, y, z], got {q.tolist()}")
    return q[0], q[1], []


# ----------------------------------------------------------------------------------------------------------------
# Sensors
# ----------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Sensor:
    segment: Trajectory
    q_g_segment: np.ndarray
    lever_arm_m: np.ndarray
    skin_normal: np.ndarray
    q_segment_sensor: np.ndarray


def _error_row(device: str, sensor: str, name: str) -> dict:
    row = parameter(device, sensor, name)
    value = row.value if isinstance(row.value, (int, float, str)) else list(row.value)
    return {"value": value, "unit": row.unit, "source": row.source, "draw": row.draw, "scope": row.scope}


def _calibrated_triad(true_si, device, sensor, fs_hz, turn_on, rng, noise, bias, quantize):
    """Truth plus the residual errors of ``device``'s ``sensor`` after calibration; returns (y, rows used)."""
    n = len(true_si)
    rows = {}
    white = rng.standard_normal((n, 3)) * sensors.noise_sigma_per_sample(device, sensor, fs_hz)
    steps = rng.standard_normal((n, 3))
    for name in ("noise_density", "noise_sigma", "bias_random_walk", "turn_on_bias", "quantisation_step", "range"):
        try:
            rows[name] = _error_row(device, sensor, name)
        except KeyError:
            continue
    walk_density = np.broadcast_to(np.asarray(rows.get("bias_random_walk", {"value": 0.0})["value"], float), (3,))
    steps[0] = 0.0
    walk = np.cumsum(steps * walk_density / np.sqrt(fs_hz), axis=0)
    y = np.array(true_si, dtype=float)
    if bias:
        y = y + np.asarray(turn_on) + walk
    if noise:
        y = y + white
    limit = float(parameter_value(device, sensor, "range"))
    y = np.clip(y, -limit, limit)
    if quantize:
        step = float(parameter_value(device, sensor, "quantisation_step"))
        y = np.round(y / step) * step + 0.0
    return y, rows


LOST_BURST_SAMPLES = (1, 20)
"""Lost samples come in bursts of this many consecutive samples (drawn uniformly)."""


def _lost_mask(rng: np.random.Generator, n: int, fraction: float) -> np.ndarray:
    """Bursts of lost samples at random places, apart from each other, until ``fraction`` of ``n`` are lost."""
    lost = np.zeros(n, dtype=bool)
    remaining = int(round(fraction * n))
    low, high = LOST_BURST_SAMPLES
    for _ in range(100 * (remaining + 1)):
        if remaining <= 0:
            break
        length = min(int(rng.integers(low, high + 1)), remaining)
        start = int(rng.integers(0, n - length + 1))
        # A burst keeps one received sample on each side, so bursts never merge into longer ones.
        if lost[max(0, start - 1) : start + length + 1].any():
            continue
        lost[start : start + length] = True
        remaining -= length
    return lost


def _record(
    *,
    seed: int,
    chain: str,
    time_s: np.ndarray,
    fs_hz: float,
    device: str,
    plan: KnotPlan,
    sensors_: tuple[_Sensor, _Sensor],
    joint_center_segment_m: tuple[np.ndarray, np.ndarray],
    joint_axes_segment: np.ndarray,
    flexion_axis_segment: tuple[np.ndarray, np.ndarray],
    joint_angles: np.ndarray,
    static_pose: np.ndarray,
    magnetic_disturbance: bool,
    lost_sample_fraction: float,
    soft_tissue_deg: float,
    noise: bool,
    bias: bool,
    quantize: bool,
    description: dict,
) -> JointChainRecording:
    n = len(time_s)
    gate = motion_gate(time_s, plan.holds)
    field = IndoorField.draw(
        sensors.random_stream(seed, "joint_chain", chain, "magnetic"), site_field().field_nwu_ut, magnetic_disturbance
    )
    power_up = sensors.draw_power_up(device, sensors.random_stream(seed, "joint_chain", chain, "power_up"))
    gyr, acc, mag, q_gs, lost, wobbles = [], [], [], [], [], []
    errors: dict[str, dict] = {}
    for index, sensor in enumerate(sensors_, start=1):
        nominal = sensor.segment.at_point(sensor.lever_arm_m, sensor.q_segment_sensor)
        accel_segment = frames.rotate_to_sensor(sensor.q_g_segment, nominal.acc_g_mps2)
        drive = frames.rotate_to_sensor(sensor.q_segment_sensor, -np.cross(sensor.skin_normal, accel_segment))
        wobble = soft_tissue_wobble(
            sensors.random_stream(seed, "joint_chain", chain, "soft_tissue", index),
            time_s,
            fs_hz,
            gate,
            drive,
            soft_tissue_deg,
        )
        moving = trajectory_rotated(nominal, wobble.rotation) if soft_tissue_deg > 0 else nominal
        truth = {
            "gyr": moving.omega_b_rad_s,
            "acc": moving.specific_force(),
            "mag": frames.rotate_to_sensor(moving.q_gb, field.field(moving.pos_g_m, time_s)),
        }
        outputs = {}
        for kind, values in truth.items():
            rng = sensors.random_stream(seed, "joint_chain", chain, "errors", index, kind)
            turn_on = power_up.get(kind, {}).get("turn_on_bias", [0.0, 0.0, 0.0])
            outputs[kind], rows = _calibrated_triad(values, device, kind, fs_hz, turn_on, rng, noise, bias, quantize)
            errors.setdefault(kind, rows)
        sensor_lost = _lost_mask(
            sensors.random_stream(seed, "joint_chain", chain, "lost", index), n, lost_sample_fraction
        )
        for kind in outputs:
            outputs[kind][sensor_lost] = np.nan
        gyr.append(outputs["gyr"])
        acc.append(outputs["acc"])
        mag.append(outputs["mag"])
        q_gs.append(frames.quat_continuous(frames.quat_canonical(moving.q_gb)))
        lost.append(sensor_lost)
        wobbles.append(wobble.parameters)
    axes_sensor = tuple(
        frames.rotate_to_sensor(s.q_segment_sensor, axis)
        for s, axis in zip(sensors_, flexion_axis_segment, strict=True)
    )
    centers = tuple(
        frames.rotate_to_sensor(s.q_segment_sensor, c - s.lever_arm_m)
        for s, c in zip(sensors_, joint_center_segment_m, strict=True)
    )
    phases = {
        name: (int(round(start * fs_hz)), min(n, int(round(stop * fs_hz))))
        for name, (start, stop) in plan.phases.items()
    }
    description = {
        "synthetic": True,
        "simulated": f"limbkit.sim.joint_chain {chain} chain (no person or device was recorded)",
        "seed": int(seed),
        "chain": chain,
        "device": device,
        **description,
        "effects": {
            "noise": bool(noise),
            "bias": bool(bias),
            "quantize": bool(quantize),
            "soft_tissue_deg": float(soft_tissue_deg),
            "magnetic_disturbance": bool(magnetic_disturbance),
            "lost_sample_fraction": float(lost_sample_fraction),
        },
        "error_model": errors,
        "power_up": power_up,
        "not_modelled": "Earth's rotation; residual scale and misalignment errors; the device's own sample rate",
        "soft_tissue": wobbles,
        "magnetic_field": field.as_dict(),
        "knots": {"times_s": plan.times, "values_rad": np.array(plan.values).tolist()},
        "holds_s": [list(h) for h in plan.holds],
        "mounts": [
            {
                "q_segment_sensor_wxyz": s.q_segment_sensor.tolist(),
                "lever_arm_segment_m": s.lever_arm_m.tolist(),
                "skin_normal_segment": s.skin_normal.tolist(),
            }
            for s in sensors_
        ],
        "lost_samples": [int(m.sum()) for m in lost],
    }
    return JointChainRecording(
        time_s=time_s,
        fs_hz=float(fs_hz),
        gyr_rad_s=tuple(gyr),
        acc_mps2=tuple(acc),
        mag_ut=tuple(mag),
        q_gs_true=tuple(q_gs),
        q_g_segment_true=tuple(frames.quat_continuous(frames.quat_canonical(s.q_g_segment)) for s in sensors_),
        q_segment_sensor=tuple(frames.quat_canonical(s.q_segment_sensor) for s in sensors_),
        joint_axes_segment=np.asarray(joint_axes_segment, dtype=float),
        joint_axes_sensor=axes_sensor,
        joint_angles_true_rad=joint_angles,
        lost=tuple(lost),
        phases=phases,
        static_pose_angles_rad=np.asarray(static_pose, dtype=float),
        description=description,
        joint_center_sensor_m=centers,
    )


def _mounts(seed, chain, nominal_mounts, strap_misalignment_deg):
    rng = sensors.random_stream(seed, "joint_chain", chain, "mounts")
    nominal_1, nominal_2, drawn = _nominal_mounts(nominal_mounts, rng)
    straps = [random_rotation(rng, strap_misalignment_deg) for _ in range(2)]
    mounts = [
        frames.quat_canonical(frames.quat_multiply(q, s)) for q, s in zip((nominal_1, nominal_2), straps, strict=True)
    ]
    info = {
        "nominal_mounts_wxyz": [nominal_1.tolist(), nominal_2.tolist()],
        "nominal_mount_octahedral_index": drawn if nominal_mounts is None else None,
        "strap_misalignment_wxyz": [s.tolist() for s in straps],
        "strap_misalignment_angle_deg": [
            float(np.degrees(frames.angle_between_quats(s, [1, 0, 0, 0]))) for s in straps
        ],
    }
    return mounts, info


# ----------------------------------------------------------------------------------------------------------------
# The hinge chain
# ----------------------------------------------------------------------------------------------------------------


def simulate_hinge_chain(
    seed: int,
    *,
    hinge_axis="x",
    duration_s: float = 60.0,
    fs_hz: float = 100.0,
    device: str = "psmove",
    start_angle_rad: float = 0.5,
    angle_range_rad: tuple[float, float] = (-0.5 * math.pi, 0.5 * math.pi),
    magnetic_disturbance: bool = False,
    lost_sample_fraction: float = 0.0,
    strap_misalignment_deg: tuple[float, float] = (5.0, 10.0),
    soft_tissue_deg: float = 0.0,
    static_start_s: float = 3.0,
    noise: bool = True,
    bias: bool = True,
    quantize: bool = True,
    nominal_mounts=None,
) -> JointChainRecording:
    """Simulate a two-segment hinge chain with one sensor per segment (synthetic, calibrated SI units).

    The proximal segment turns about a fixed proximal joint at the origin of G: ``R_G1 = Rz(yaw) Ry(pitch)
    Rx(roll) R_rest`` with yaw, pitch, roll within ``HINGE_PROXIMAL_AMPLITUDE_DEG`` and a rest orientation that
    puts the hinge axis :data:`HINGE_AXIS_ELEVATION_DEG` above the horizon, so the axis changes direction in G.
    The distal segment hangs on the hinge: ``R_G2 = R_G1 R_j(theta)``. Each coordinate moves through knots
    (:func:`~limbkit.sim.joint_chain_motion.hinge_plan`, whose module holds the plans' constants); the hinge
    angle reverses at every knot, alternating between the upper and lower part of ``angle_range_rad`` and
    reaching both ends of it (twice each when the run is long enough). The run starts static for
    ``static_start_s`` at ``start_angle_rad`` and holds still in a few pauses (about one per ``PAUSE_EVERY_S`` of
    movement).

    Geometry (segment frames): the long axis ``d`` is the unit component of -z perpendicular to the hinge axis
    (of -x when the axis is near z); the hinge point is ``L1 d`` from the proximal joint. Sensor ``i`` sits at
    :data:`SENSOR_AT_FRACTION` of its segment's length along ``d`` and :data:`HINGE_SKIN_OFFSET_M` off the axis
    along ``(j + d x j) / sqrt(2)`` (its skin normal).

    Parameters
    ----------
    seed : int
        Seed of every random draw (plan, rest orientation, mounts, soft tissue, field, errors, lost samples; each
        from its own stream, so switching one effect changes no other draw).
    hinge_axis : {"x", "y", "z"} or array_like of shape (3,)
        The hinge axis in the proximal segment's frame (unit vector).
    duration_s : float
        Length of the run, s (a whole number of samples).
    fs_hz : float
        Sample rate, Hz.
    device : {"psmove", "mtx"}
        Whose residual errors the sensors carry (:mod:`limbkit.sim.error_model`).
    start_angle_rad : float
        Hinge angle of the static start, rad, within ``angle_range_rad`` (non-zero by default: not straight).
    angle_range_rad : tuple of float
        (low, high) hinge angles reached, rad.
    magnetic_disturbance : bool
        Replace the Earth's field (IGRF at :data:`limbkit.sim.site.DEFAULT_SITE`) by an indoor field
        (:class:`~limbkit.sim.joint_chain_motion.IndoorField`); changes only ``mag_ut``.
    lost_sample_fraction : float
        Fraction of samples lost per sensor, in bursts of 1-20 NaN rows, independent per sensor.
    strap_misalignment_deg : tuple of float
        (low, high) range of the strap misalignment angle, deg, about a uniformly random axis.
    soft_tissue_deg : float
        RMS angle of the soft-tissue wobble of each sensor, deg (0: rigid mounts);
        see :func:`~limbkit.sim.joint_chain_motion.soft_tissue_wobble`.
    static_start_s : float
        Duration of the static start, s, in ``[0, duration_s - 5 s)``.
    noise, bias, quantize : bool
        White noise; turn-on bias and bias random walk; quantisation (see the module's text).
    nominal_mounts : array_like of shape (2, 4), optional
        Nominal mountings ``R_segment,S`` (scalar-first); by default one of the 24 axis-aligned rotations per
        sensor, drawn from the seed.

    Returns
    -------
    JointChainRecording
        ``joint_axes_segment`` (1, 3), ``joint_angles_true_rad`` (N, 1), ``phases`` ``static_start``,
        ``pause_<i>``, ``moving``.
    """
    _check_common(
        duration_s, fs_hz, device, lost_sample_fraction, strap_misalignment_deg, soft_tissue_deg, static_start_s
    )
    axis = _unit_axis(hinge_axis, "hinge_axis")
    lo, hi = (float(v) for v in angle_range_rad)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi and hi - lo <= 2.0 * math.pi):
        raise ValueError(f"angle_range_rad must be (low, high) with low < high within 2 pi, got {angle_range_rad!r}")
    if not (np.isfinite(start_angle_rad) and lo <= start_angle_rad <= hi):
        raise ValueError(f"start_angle_rad={start_angle_rad!r} must lie within angle_range_rad ({lo}, {hi})")
    time_s = sample_times(duration_s, fs_hz)
    n = len(time_s)
    rng = sensors.random_stream(seed, "joint_chain", "hinge", "plan")
    plan = hinge_plan(rng, duration_s, fs_hz, static_start_s, float(start_angle_rad), (lo, hi))
    value, rate, accel = plan.profile().evaluate(time_s)

    geometry_rng = sensors.random_stream(seed, "joint_chain", "hinge", "geometry")
    elevation = np.radians(geometry_rng.uniform(*HINGE_AXIS_ELEVATION_DEG))
    azimuth = geometry_rng.uniform(0.0, 2.0 * np.pi)
    spin = geometry_rng.uniform(0.0, 2.0 * np.pi)
    axis_at_rest = np.array(
        [np.cos(elevation) * np.cos(azimuth), np.cos(elevation) * np.sin(azimuth), np.sin(elevation)]
    )
    align, _ = Rotation.align_vectors(axis_at_rest[None], axis[None])
    q_rest = frames.quat_from_rotation(align * Rotation.from_rotvec(spin * axis))

    yaw = axis_rotation(Z_AXIS, value[:, 0], rate[:, 0], accel[:, 0])
    pitch = axis_rotation(Y_AXIS, value[:, 1], rate[:, 1], accel[:, 1])
    roll = axis_rotation(X_AXIS, value[:, 2], rate[:, 2], accel[:, 2])
    proximal = compose_rotations(compose_rotations(compose_rotations(yaw, pitch), roll), constant_rotation(q_rest, n))
    hinge = axis_rotation(axis, value[:, 3], rate[:, 3], accel[:, 3])
    distal = compose_rotations(proximal, hinge)

    down = np.array([0.0, 0.0, -1.0]) if abs(axis[2]) < 0.9 else np.array([-1.0, 0.0, 0.0])
    long_axis = down - (down @ axis) * axis
    long_axis /= np.linalg.norm(long_axis)
    normal = axis + np.cross(long_axis, axis)
    normal /= np.linalg.norm(normal)
    hinge_point = HINGE_PROXIMAL_LENGTH_M * long_axis
    zeros = np.zeros((n, 3))
    segment_1 = Trajectory(time_s, proximal[0], proximal[1], proximal[2], zeros, zeros.copy())
    at_hinge = segment_1.at_point(hinge_point)
    segment_2 = Trajectory(time_s, distal[0], distal[1], distal[2], at_hinge.pos_g_m, at_hinge.acc_g_mps2)
    (mount_1, mount_2), mount_info = _mounts(seed, "hinge", nominal_mounts, strap_misalignment_deg)
    lever_1 = SENSOR_AT_FRACTION * HINGE_PROXIMAL_LENGTH_M * long_axis + HINGE_SKIN_OFFSET_M * normal
    lever_2 = SENSOR_AT_FRACTION * HINGE_DISTAL_LENGTH_M * long_axis + HINGE_SKIN_OFFSET_M * normal
    chain_sensors = (
        _Sensor(segment_1, proximal[0], lever_1, normal, mount_1),
        _Sensor(segment_2, distal[0], lever_2, normal, mount_2),
    )
    arguments = {
        "hinge_axis": axis.tolist(),
        "duration_s": float(duration_s),
        "fs_hz": float(fs_hz),
        "start_angle_rad": float(start_angle_rad),
        "angle_range_rad": [lo, hi],
        "strap_misalignment_deg": [float(v) for v in strap_misalignment_deg],
        "static_start_s": float(static_start_s),
    }
    drawn = {
        "q_rest_wxyz": q_rest.tolist(),
        "hinge_axis_elevation_at_rest_deg": float(np.degrees(elevation)),
        "segment_lengths_m": [HINGE_PROXIMAL_LENGTH_M, HINGE_DISTAL_LENGTH_M],
        "long_axis_segment": long_axis.tolist(),
        "hinge_point_proximal_m": hinge_point.tolist(),
        "coordinates": ["yaw", "pitch", "roll", "hinge"],
        **mount_info,
    }
    return _record(
        seed=seed,
        chain="hinge",
        time_s=time_s,
        fs_hz=fs_hz,
        device=device,
        plan=plan,
        sensors_=chain_sensors,
        joint_center_segment_m=(hinge_point, np.zeros(3)),
        joint_axes_segment=axis[None],
        flexion_axis_segment=(axis, axis),
        joint_angles=value[:, 3:4].copy(),
        static_pose=np.array([start_angle_rad]),
        magnetic_disturbance=magnetic_disturbance,
        lost_sample_fraction=lost_sample_fraction,
        soft_tissue_deg=soft_tissue_deg,
        noise=noise,
        bias=bias,
        quantize=quantize,
        description={"arguments": arguments, "drawn": drawn},
    )


# ----------------------------------------------------------------------------------------------------------------
# The arm chain
# ----------------------------------------------------------------------------------------------------------------


def simulate_arm_chain(
    seed: int,
    *,
    duration_s: float = 60.0,
    fs_hz: float = 100.0,
    device: str = "psmove",
    start_pose=None,
    pronation: bool = True,
    carrying_angle_deg: float | None = None,
    cycles: int = 5,
    magnetic_disturbance: bool = False,
    lost_sample_fraction: float = 0.0,
    strap_misalignment_deg: tuple[float, float] = (5.0, 10.0),
    soft_tissue_deg: float = 0.0,
    static_start_s: float = 3.0,
    noise: bool = True,
    bias: bool = True,
    quantize: bool = True,
    nominal_mounts=None,
) -> JointChainRecording:
    """Simulate a right arm (upper arm + forearm) with one sensor per segment (synthetic, calibrated SI units).

    Frames follow :mod:`limbkit.sim.arm`: the trunk T (x anterior, y left, z up) faces a heading drawn per seed,
    ``R_GT = Rz(heading)``; segment frames are parallel to T in the straight pose (arm hanging, elbow extended),
    z along the segment towards its proximal joint. Shoulder (3-DoF, at the origin of G):
    ``R_T,ua = Rz(plane) Rx(-elevation) Rz(axial)``. Elbow: ``R_ua,fa = R_jf(flexion) Rz(pronation)`` with the
    flexion axis ``jf = (0, -cos c, -sin c)`` (the medial-lateral axis tilted about the anterior axis by the
    carrying angle ``c``) in the upper-arm frame and the pronation axis z in the forearm frame; the forearm
    frame's origin is the elbow, ``(0, 0, -L_ua)`` in the upper arm. Lengths and radii:
    :mod:`limbkit.sim.arm.anthropometry`. Sensors on the lateral side (``-y``, the skin normal) at
    :data:`ARM_SENSOR_AT_FRACTION` of each segment.

    The run (:func:`~limbkit.sim.joint_chain_motion.arm_plan`, whose module holds the constants named here): a
    static start in a non-straight pose (``start_pose`` or drawn in ``ARM_START_POSE_DEG``: elbow flexed 20-60
    deg, shoulder elevated 30-60 deg); a move to pronation 0; ``flexion_extension``: ``cycles`` flexion cycles
    through ``FLEXION_BLOCK_DEG`` (15-130 deg) at zero pronation while the shoulder sways by up to
    ``ARM_SHOULDER_SWAY_DEG``; a pause; with ``pronation``, ``pronation_supination``: ``cycles`` cycles through
    ``PRONATION_BLOCK_DEG`` (+-70 deg) at ``PRONATION_BLOCK_FLEXION_DEG`` (90 deg) of flexion, held exactly, then
    a pause; ``free``: every joint through ``ARM_FREE_RANGE_DEG``, with pauses, to the end.

    Parameters
    ----------
    seed : int
        Seed of every random draw (each from its own stream).
    duration_s, fs_hz : float
        Length (s, a whole number of samples) and rate (Hz); the run must fit the calibration blocks.
    device : {"psmove", "mtx"}
        Whose residual errors the sensors carry.
    start_pose : array_like of shape (5,), optional
        ``(plane_of_elevation, elevation, axial_rotation, flexion, pronation)`` of the static start, rad; drawn
        when None. Pronation must be 0 when ``pronation`` is False.
    pronation : bool
        A 2-DoF elbow (flexion and pronation) when True, a hinge when False.
    carrying_angle_deg : float, optional
        Tilt of the flexion axis, deg; drawn in :data:`CARRYING_ANGLE_DEG` when None.
    cycles : int
        Cycles per calibration block (>= 1).
    magnetic_disturbance, lost_sample_fraction, strap_misalignment_deg, soft_tissue_deg, static_start_s
        As :func:`simulate_hinge_chain`.
    noise, bias, quantize : bool
        The residual-error switches (module text).
    nominal_mounts : array_like of shape (2, 4), optional
        Nominal mountings ``R_segment,S``; drawn among the 24 axis-aligned rotations when None.

    Returns
    -------
    JointChainRecording
        ``joint_axes_segment`` (2, 3) flexion axis (upper arm) and pronation axis (forearm), or (1, 3);
        ``joint_angles_true_rad`` (N, 2) flexion and pronation, or (N, 1); ``pronation_axis_sensor`` the
        pronation axis in sensor 2's frame (None without pronation); ``joint_axes_sensor[1]`` is the flexion axis
        in sensor 2's frame at zero pronation, as held in ``flexion_extension``.
    """
    _check_common(
        duration_s, fs_hz, device, lost_sample_fraction, strap_misalignment_deg, soft_tissue_deg, static_start_s
    )
    if int(cycles) != cycles or cycles < 1:
        raise ValueError(f"cycles must be a positive integer, got {cycles!r}")
    rng = sensors.random_stream(seed, "joint_chain", "arm", "geometry")
    heading = float(rng.uniform(0.0, 2.0 * np.pi))
    drawn_carrying = float(rng.uniform(*CARRYING_ANGLE_DEG))
    drawn_pose = np.radians([rng.uniform(*ARM_START_POSE_DEG[name]) for name in ARM_JOINTS])
    carrying = drawn_carrying if carrying_angle_deg is None else float(carrying_angle_deg)
    if not (np.isfinite(carrying) and abs(carrying) < 45.0):
        raise ValueError(f"carrying_angle_deg must be finite and within +-45 deg, got {carrying_angle_deg!r}")
    if start_pose is None:
        pose = drawn_pose if pronation else np.r_[drawn_pose[:4], 0.0]
    else:
        pose = np.asarray(start_pose, dtype=float)
        if pose.shape != (5,) or not np.all(np.isfinite(pose)):
            raise ValueError(f"start_pose must be 5 finite angles (rad) {ARM_JOINTS}, got shape {pose.shape}")
        if not pronation and pose[4] != 0.0:
            raise ValueError("start_pose must have zero pronation when pronation=False")
    time_s = sample_times(duration_s, fs_hz)
    n = len(time_s)
    plan = arm_plan(
        sensors.random_stream(seed, "joint_chain", "arm", "plan"),
        duration_s,
        fs_hz,
        static_start_s,
        pose,
        pronation,
        int(cycles),
    )
    q, qd, qdd = plan.profile().evaluate(time_s)
    c = np.radians(carrying)
    flexion_axis = np.array([0.0, -np.cos(c), -np.sin(c)])
    trunk = constant_rotation(frames.quat_from_axis_angle(Z_AXIS, heading), n)
    plane = axis_rotation(Z_AXIS, q[:, 0], qd[:, 0], qdd[:, 0])
    elevation = axis_rotation(X_AXIS, -q[:, 1], -qd[:, 1], -qdd[:, 1])
    axial = axis_rotation(Z_AXIS, q[:, 2], qd[:, 2], qdd[:, 2])
    upper_arm = compose_rotations(compose_rotations(compose_rotations(trunk, plane), elevation), axial)
    elbow = compose_rotations(
        axis_rotation(flexion_axis, q[:, 3], qd[:, 3], qdd[:, 3]), axis_rotation(Z_AXIS, q[:, 4], qd[:, 4], qdd[:, 4])
    )
    forearm = compose_rotations(upper_arm, elbow)
    zeros = np.zeros((n, 3))
    elbow_point = np.array([0.0, 0.0, -UPPER_ARM_M])
    segment_1 = Trajectory(time_s, upper_arm[0], upper_arm[1], upper_arm[2], zeros, zeros.copy())
    at_elbow = segment_1.at_point(elbow_point)
    segment_2 = Trajectory(time_s, forearm[0], forearm[1], forearm[2], at_elbow.pos_g_m, at_elbow.acc_g_mps2)
    (mount_1, mount_2), mount_info = _mounts(seed, "arm", nominal_mounts, strap_misalignment_deg)
    lateral = -Y_AXIS
    lever_1 = np.array([0.0, -UPPER_ARM_RADIUS_M, -ARM_SENSOR_AT_FRACTION[0] * UPPER_ARM_M])
    lever_2 = np.array([0.0, -FOREARM_RADIUS_M, -ARM_SENSOR_AT_FRACTION[1] * FOREARM_M])
    chain_sensors = (
        _Sensor(segment_1, upper_arm[0], lever_1, lateral, mount_1),
        _Sensor(segment_2, forearm[0], lever_2, lateral, mount_2),
    )
    k = 2 if pronation else 1
    arguments = {
        "duration_s": float(duration_s),
        "fs_hz": float(fs_hz),
        "start_pose_rad": None if start_pose is None else pose.tolist(),
        "pronation": bool(pronation),
        "carrying_angle_deg": carrying_angle_deg,
        "cycles": int(cycles),
        "strap_misalignment_deg": [float(v) for v in strap_misalignment_deg],
        "static_start_s": float(static_start_s),
    }
    drawn = {
        "trunk_heading_deg": float(np.degrees(heading)),
        "carrying_angle_deg": carrying,
        "start_pose_rad": dict(zip(ARM_JOINTS, pose.tolist(), strict=True)),
        "segment_lengths_m": [UPPER_ARM_M, FOREARM_M],
        "elbow_upper_arm_m": elbow_point.tolist(),
        "flexion_axis_upper_arm": flexion_axis.tolist(),
        "coordinates": list(ARM_JOINTS),
        **mount_info,
    }
    recording = _record(
        seed=seed,
        chain="arm",
        time_s=time_s,
        fs_hz=fs_hz,
        device=device,
        plan=plan,
        sensors_=chain_sensors,
        joint_center_segment_m=(elbow_point, np.zeros(3)),
        joint_axes_segment=np.array([flexion_axis, Z_AXIS])[:k],
        flexion_axis_segment=(flexion_axis, flexion_axis),
        joint_angles=q[:, 3 : 3 + k].copy(),
        static_pose=pose[3 : 3 + k],
        magnetic_disturbance=magnetic_disturbance,
        lost_sample_fraction=lost_sample_fraction,
        soft_tissue_deg=soft_tissue_deg,
        noise=noise,
        bias=bias,
        quantize=quantize,
        description={"arguments": arguments, "drawn": drawn},
    )
    if not pronation:
        return recording
    pronation_axis = frames.rotate_to_sensor(recording.q_segment_sensor[1], Z_AXIS)
    return replace(recording, pronation_axis_sensor=pronation_axis)
