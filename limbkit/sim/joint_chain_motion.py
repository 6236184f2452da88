"""Exact motion of the simulated two-segment joint chains (:mod:`limbkit.sim.joint_chain`).

Everything here is simulated truth, with rates and accelerations known in closed form (or, for the
acceleration-driven soft-tissue wobble, as the exact solution of a linear ODE for a drive that is linear between
samples), so that gyroscope, accelerometer and magnetometer of a simulated sensor all follow from one trajectory:

* :class:`KnotProfile`: joint coordinates passing through knots, quintic Hermite pieces with zero acceleration at
  every knot (C2). A coordinate stops at a knot that is a local extremum (a reversal, so the knot values bound
  the coordinate) and keeps moving through the others (Catmull-Rom rates, limited to the neighbouring secants so
  that every piece is monotone). Two equal consecutive knots of every coordinate are a static pause.
* :class:`KnotPlan`, :func:`hinge_plan`, :func:`arm_plan`: the knots of the two chains' runs (static start,
  movements, pauses, the arm's calibration blocks), with the constants that bound them.
* :func:`motion_gate`: 1 while the chain moves, 0 in its static pauses, with minimum-jerk ramps (for the
  soft-tissue wobble, which must stop when the segment stops).
* :func:`soft_tissue_wobble`: a small rotation of a sensor relative to its segment, about the sensor's origin.
* :class:`IndoorField`: the Earth's field disturbed near ferrous furniture, a smooth function of position and
  (slowly) of time.

Frames: G is NWU (:mod:`limbkit.frames`); rotations are scalar-first quaternions; angles rad, rates rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit.sim.arm.rotations import X_AXIS, Y_AXIS, Z_AXIS, axis_rotation, compose_rotations
from limbkit.sim.motion import minimum_jerk

SOFT_TISSUE_BAND_HZ = (2.0, 8.0)
"""[assumed] Frequency band of the soft-tissue wobble: its band-limited part has components uniform in this band,
and the natural frequency of its acceleration-driven part is drawn in it (the twin's choice)."""

SOFT_TISSUE_DAMPING_RATIO = 0.3
"""[assumed] Damping ratio of the acceleration-driven wobble: the value of the arm twin's
:class:`limbkit.sim.arm.anthropometry.WobbleModel` (soft tissue strongly but not critically damped)."""

SOFT_TISSUE_ACCELERATION_SHARE = 0.5
"""[assumed] Share of the wobble's mean-square angle that comes from its acceleration-driven part."""

SOFT_TISSUE_COMPONENTS = 12
"""Sinusoids per axis in the band-limited part of the wobble."""

GATE_RAMP_S = 0.3
"""Duration of the minimum-jerk ramps of :func:`motion_gate` (s)."""

MAGNETIC_DIRECTION_BOUND_DEG = (10.0, 60.0)
"""[assumed] Bound of the disturbed field's deviation from the Earth's direction: drawn per run in this range
(indoor fields near ferrous furniture; the twin's choice)."""

MAGNETIC_MAGNITUDE_BOUND = 0.30
"""[assumed] The disturbed field's magnitude stays within +-30 % of the Earth's (the twin's choice)."""

MAGNETIC_WAVELENGTH_M = (0.4, 1.2)
"""[assumed] Spatial wavelengths of the disturbance: the field changes over tens of centimetres, so a moving
segment sees it change within seconds."""

MAGNETIC_DRIFT_HZ = (0.01, 0.05)
"""[assumed] Slow temporal change of the disturbance (people, doors, chairs moving), Hz."""

MAGNETIC_WAVES = 3

HINGE_PROXIMAL_AMPLITUDE_DEG = (60.0, 35.0, 35.0)
"""Bounds of the proximal segment's yaw, pitch and roll about its rest orientation (the twin's choice)."""

MOVE_DURATION_S = (1.0, 2.0)
"""Duration of one movement between knots (drawn), s."""

PAUSE_DURATION_S = (1.5, 2.5)
"""Duration of a static pause (drawn), s."""

PAUSE_EVERY_S = 15.0
"""About one static pause per this much movement."""

ARM_START_POSE_DEG = {
    "plane_of_elevation": (20.0, 60.0),
    "elevation": (30.0, 60.0),
    "axial_rotation": (-20.0, 20.0),
    "flexion": (20.0, 60.0),
    "pronation": (-30.0, 30.0),
}
"""Ranges of the drawn non-straight starting pose of the arm, deg (the twin's choice)."""

ARM_FREE_RANGE_DEG = {
    "plane_of_elevation": (0.0, 90.0),
    "elevation": (15.0, 110.0),
    "axial_rotation": (-40.0, 40.0),
    "flexion": (10.0, 140.0),
    "pronation": (-70.0, 70.0),
}
"""Ranges of the arm's free movement, deg (the twin's choice)."""

ARM_SHOULDER_SWAY_DEG = 15.0
"""During the calibration blocks the shoulder angles sway within this bound of the starting pose."""

FLEXION_BLOCK_DEG = (15.0, 130.0)
PRONATION_BLOCK_DEG = (-70.0, 70.0)
PRONATION_BLOCK_FLEXION_DEG = 90.0
"""Flexion-extension block between these flexions; pronation-supination block between these pronations at this
flexion (deg)."""

ARM_JOINTS = ("plane_of_elevation", "elevation", "axial_rotation", "flexion", "pronation")


# ----------------------------------------------------------------------------------------------------------------
# Joint profiles
# ----------------------------------------------------------------------------------------------------------------


def knot_rates(knot_times_s: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Rates at the knots: zero at the ends and at local extrema, else Catmull-Rom limited to the secants.

    Parameters
    ----------
    knot_times_s : numpy.ndarray
        (K,) strictly increasing knot times, s.
    values : numpy.ndarray
        (K, m) coordinate values at the knots (rad).

    Returns
    -------
    numpy.ndarray
        (K, m) rates (rad/s). A knot next to a pause (equal neighbouring values) counts as an extremum, so the
        coordinate stops there.
    """
    t = np.asarray(knot_times_s, dtype=float)
    p = np.asarray(values, dtype=float)
    rates = np.zeros_like(p)
    if len(t) < 3:
        return rates
    secant = np.diff(p, axis=0) / np.diff(t)[:, None]
    left, right = secant[:-1], secant[1:]
    central = (p[2:] - p[:-2]) / (t[2:] - t[:-2])[:, None]
    limit = np.minimum(np.abs(left), np.abs(right))
    passing = left * right > 0
    rates[1:-1] = np.where(passing, np.sign(central) * np.minimum(np.abs(central), limit), 0.0)
    return rates


@dataclass(frozen=True)
class KnotProfile:
    """Coordinates through knots: quintic Hermite pieces, zero acceleration at each knot.

    Attributes
    ----------
    knot_times_s : numpy.ndarray
        (K,) increasing knot times, s.
    values : numpy.ndarray
        (K, m) coordinates at the knots, rad.
    rates : numpy.ndarray
        (K, m) rates at the knots, rad/s (:func:`knot_rates`).
    """

    knot_times_s: np.ndarray
    values: np.ndarray
    rates: np.ndarray

    @classmethod
    def through(cls, knot_times_s, values) -> KnotProfile:
        """The profile through ``values`` (K, m) at ``knot_times_s`` (K,) with :func:`knot_rates`."""
        t = np.asarray(knot_times_s, dtype=float)
        p = np.asarray(values, dtype=float)
        if p.ndim != 2 or len(p) != len(t) or len(t) < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("knots need increasing times (K,) and values (K, m), K >= 2")
        return cls(t, p, knot_rates(t, p))

    def evaluate(self, time_s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Coordinates (rad), rates (rad/s) and accelerations (rad/s^2), each (N, m), at ``time_s`` (N,) s.

        Outside the knots the coordinates hold the end values.
        """
        t = np.asarray(time_s, dtype=float)
        k = np.clip(np.searchsorted(self.knot_times_s, t, side="right") - 1, 0, len(self.knot_times_s) - 2)
        t0 = self.knot_times_s[k]
        h = (self.knot_times_s[k + 1] - t0)[:, None]
        x = np.clip((t - t0)[:, None] / h, 0.0, 1.0)
        outside = ((t < self.knot_times_s[0]) | (t > self.knot_times_s[-1]))[:, None]
        p0, p1 = self.values[k], self.values[k + 1]
        v0, v1 = self.rates[k] * h, self.rates[k + 1] * h
        s, ds, dds = minimum_jerk(x)
        y = 1.0 - x
        # Hermite bases of the end rates, with their derivatives in x.
        h1 = x - 6.0 * x**3 + 8.0 * x**4 - 3.0 * x**5
        dh1 = y**2 * (1.0 + 2.0 * x - 15.0 * x**2)
        ddh1 = -36.0 * x + 96.0 * x**2 - 60.0 * x**3
        h4 = -(x**3) * (4.0 - 7.0 * x + 3.0 * x**2)
        dh4 = x**2 * (1.0 + 2.0 * y - 15.0 * y**2)
        ddh4 = -24.0 * x + 84.0 * x**2 - 60.0 * x**3
        delta = p1 - p0
        value = p0 + delta * s + v0 * h1 + v1 * h4
        rate = (delta * ds + v0 * dh1 + v1 * dh4) / h
        accel = (delta * dds + v0 * ddh1 + v1 * ddh4) / h**2
        return value, np.where(outside, 0.0, rate), np.where(outside, 0.0, accel)


def motion_gate(time_s, holds_s, ramp_s: float = GATE_RAMP_S) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """1 while the chain moves, 0 during its static holds, minimum-jerk ramps of ``ramp_s`` outside each hold.

    Parameters
    ----------
    time_s : array_like
        (N,) times, s.
    holds_s : sequence of (float, float)
        Static intervals (start, stop), s, separated by at least ``2 ramp_s``.
    ramp_s : float
        Ramp duration, s.

    Returns
    -------
    tuple of numpy.ndarray
        The gate (N,), its first (1/s) and second (1/s^2) time derivatives.
    """
    t = np.asarray(time_s, dtype=float)
    gate, rate, accel = np.ones_like(t), np.zeros_like(t), np.zeros_like(t)
    for start, stop in holds_s:
        gate[(t >= start) & (t <= stop)] = 0.0
        down = (t > start - ramp_s) & (t < start)
        s, ds, dds = minimum_jerk((t[down] - (start - ramp_s)) / ramp_s)
        gate[down], rate[down], accel[down] = 1.0 - s, -ds / ramp_s, -dds / ramp_s**2
        up = (t > stop) & (t < stop + ramp_s)
        s, ds, dds = minimum_jerk((t[up] - stop) / ramp_s)
        gate[up], rate[up], accel[up] = s, ds / ramp_s, dds / ramp_s**2
    return gate, rate, accel


# ----------------------------------------------------------------------------------------------------------------
# Plans
# ----------------------------------------------------------------------------------------------------------------


class KnotPlan:
    """A plan of knots being built, from a static start.

    Parameters
    ----------
    start : numpy.ndarray
        (m,) coordinates of the start, rad.
    static_start_s : float
        Duration of the static start (phase ``static_start``), s; 0 for none.
    fs_hz : float
        Sample rate, Hz: knot times fall on sample instants ``k / fs_hz``.

    Attributes
    ----------
    times : list of float
        Knot times, s.
    values : list of numpy.ndarray
        Coordinates at the knots, rad.
    holds : list of (float, float)
        Static intervals (start, stop), s.
    phases : dict
        Name -> (start, stop) in s.
    """

    def __init__(self, start: np.ndarray, static_start_s: float, fs_hz: float):
        self.fs_hz = float(fs_hz)
        self.times = [0.0]
        self.values = [np.asarray(start, dtype=float)]
        self.holds: list[tuple[float, float]] = []
        self.phases: dict[str, tuple[float, float]] = {}
        if static_start_s > 0:
            self.hold(static_start_s, "static_start")
        else:
            self.phases["static_start"] = (0.0, 0.0)

    @property
    def t(self) -> float:
        """Time of the last knot, s."""
        return self.times[-1]

    def move(self, value, duration_s: float) -> None:
        """A movement to coordinates ``value`` (m,) rad lasting ``duration_s`` (rounded to whole samples)."""
        # Knots on sample instants: a coordinate's extreme value and every phase boundary fall on a sample.
        ticks = max(1, int(round(float(duration_s) * self.fs_hz)))
        self.times.append(self.t + ticks / self.fs_hz)
        self.values.append(np.asarray(value, dtype=float))

    def hold(self, duration_s: float, name: str) -> None:
        """Stay still for ``duration_s``; the hold is phase ``name``."""
        start = self.t
        self.move(self.values[-1], duration_s)
        self.holds.append((start, self.t))
        self.phases[name] = (start, self.t)

    def pause(self, duration_s: float) -> None:
        """A static pause, phase ``pause_<i>`` (numbered from 1)."""
        self.hold(duration_s, f"pause_{sum(name.startswith('pause_') for name in self.phases) + 1}")

    def profile(self) -> KnotProfile:
        """The coordinates' :class:`KnotProfile` through the knots."""
        return KnotProfile.through(np.array(self.times), np.array(self.values))


def move_durations(rng: np.random.Generator, available_s: float) -> np.ndarray:
    """Movement durations drawn in :data:`MOVE_DURATION_S`, scaled to fill ``available_s`` exactly."""
    durations: list[float] = []
    while sum(durations) < available_s:
        durations.append(float(rng.uniform(*MOVE_DURATION_S)))
    if len(durations) > 1 and sum(durations) - available_s > 0.5 * durations[-1]:
        durations.pop()
    out = np.array(durations)
    return out * (available_s / out.sum())


def pause_count(moving_s: float) -> int:
    """How many static pauses go into ``moving_s`` of movement: one per :data:`PAUSE_EVERY_S`, none if short."""
    return max(1, int(round(moving_s / PAUSE_EVERY_S))) if moving_s > 4.0 * MOVE_DURATION_S[1] else 0


def hinge_plan(rng, duration_s, fs_hz, static_start_s, start_angle, angle_range) -> KnotPlan:
    """Knots of a hinge chain: coordinates ``(yaw, pitch, roll, hinge)``, rad.

    After the static start at ``(0, 0, 0, start_angle)``, movements of :data:`MOVE_DURATION_S` fill
    ``duration_s`` (s) with pauses between them. The hinge alternates between the upper and the lower 45 % of
    ``angle_range`` (rad, low and high) and is set to each end at two knots (fewer on a short run); yaw, pitch
    and roll are uniform within :data:`HINGE_PROXIMAL_AMPLITUDE_DEG`. Phases: ``static_start``, ``pause_<i>``,
    ``moving`` (everything after the static start).
    """
    lo, hi = angle_range
    mid = 0.5 * (lo + hi)
    knots = KnotPlan(np.array([0.0, 0.0, 0.0, start_angle]), static_start_s, fs_hz)
    moving_s = duration_s - knots.t
    pauses = [float(rng.uniform(*PAUSE_DURATION_S)) for _ in range(pause_count(moving_s))]
    durations = move_durations(rng, moving_s - sum(pauses))
    count = len(durations)
    high_side = start_angle < mid
    sides = np.array([(i % 2 == 0) == high_side for i in range(count)])
    fraction = rng.uniform(0.0, 0.45, size=count)
    hinge = np.where(sides, hi - fraction * (hi - lo), lo + fraction * (hi - lo))
    for side, end in ((True, hi), (False, lo)):
        candidates = np.flatnonzero(sides == side)
        hinge[rng.choice(candidates, size=min(2, len(candidates)), replace=False)] = end
    amplitude = np.radians(HINGE_PROXIMAL_AMPLITUDE_DEG)
    proximal = rng.uniform(-1.0, 1.0, size=(count, 3)) * amplitude
    pause_after = set(np.round(np.linspace(0, count, len(pauses) + 2)[1:-1]).astype(int) - 1) if pauses else set()
    pause_durations = iter(pauses)
    for i in range(count):
        knots.move(np.append(proximal[i], hinge[i]), durations[i])
        if i in pause_after:
            knots.pause(next(pause_durations))
    knots.phases["moving"] = (knots.phases["static_start"][1], duration_s)
    return knots


def arm_plan(rng, duration_s, fs_hz, static_start_s, start_pose, pronation, cycles) -> KnotPlan:
    """Knots of the arm: coordinates :data:`ARM_JOINTS`, rad.

    The static start in ``start_pose`` (5,); a move to zero pronation; ``flexion_extension``: ``cycles`` cycles
    through :data:`FLEXION_BLOCK_DEG` at zero pronation while the shoulder sways within
    :data:`ARM_SHOULDER_SWAY_DEG` of the start; a pause; with ``pronation``, a move to
    :data:`PRONATION_BLOCK_FLEXION_DEG` of flexion and ``pronation_supination``: ``cycles`` cycles through
    :data:`PRONATION_BLOCK_DEG` at that flexion (held exactly), back to zero, a pause; ``free``: every joint
    uniform in :data:`ARM_FREE_RANGE_DEG` (pronation 0 without ``pronation``), with pauses, to ``duration_s``.
    ValueError naming ``duration_s`` when the run is too short for the blocks.
    """
    start = np.asarray(start_pose, dtype=float)
    knots = KnotPlan(start, static_start_s, fs_hz)

    def sway():
        return start[:3] + np.radians(ARM_SHOULDER_SWAY_DEG) * rng.uniform(-1.0, 1.0, size=3)

    flex_lo, flex_hi = np.radians(FLEXION_BLOCK_DEG)
    knots.move(np.r_[sway(), flex_lo, 0.0], rng.uniform(*MOVE_DURATION_S))
    block_start = knots.t
    for i in range(2 * cycles):
        knots.move(np.r_[sway(), flex_hi if i % 2 == 0 else flex_lo, 0.0], rng.uniform(*MOVE_DURATION_S))
    knots.phases["flexion_extension"] = (block_start, knots.t)
    knots.pause(float(rng.uniform(*PAUSE_DURATION_S)))
    if pronation:
        pron_lo, pron_hi = np.radians(PRONATION_BLOCK_DEG)
        elbow = np.radians(PRONATION_BLOCK_FLEXION_DEG)
        knots.move(np.r_[sway(), elbow, 0.0], rng.uniform(*MOVE_DURATION_S))
        block_start = knots.t
        for i in range(2 * cycles):
            knots.move(np.r_[sway(), elbow, pron_hi if i % 2 == 0 else pron_lo], rng.uniform(*MOVE_DURATION_S))
        knots.move(np.r_[sway(), elbow, 0.0], 0.5 * sum(MOVE_DURATION_S))
        knots.phases["pronation_supination"] = (block_start, knots.t)
        knots.pause(float(rng.uniform(*PAUSE_DURATION_S)))
    free_s = duration_s - knots.t
    if free_s < 2.0 * MOVE_DURATION_S[1]:
        raise ValueError(
            f"duration_s={duration_s} s is too short for the calibration blocks of {cycles} cycles; it needs at "
            f"least {math.ceil(knots.t + 2.0 * MOVE_DURATION_S[1])} s"
        )
    free_start = knots.t
    pauses = [float(rng.uniform(*PAUSE_DURATION_S)) for _ in range(pause_count(free_s))]
    durations = move_durations(rng, free_s - sum(pauses))
    ranges = np.radians(np.array([ARM_FREE_RANGE_DEG[name] for name in ARM_JOINTS]))
    pause_after = set(np.round(np.linspace(0, len(durations), len(pauses) + 2)[1:-1]).astype(int) - 1)
    pause_durations = iter(pauses)
    for i, duration in enumerate(durations):
        value = rng.uniform(ranges[:, 0], ranges[:, 1])
        if not pronation:
            value[4] = 0.0
        knots.move(value, duration)
        if i in pause_after and pauses:
            knots.pause(next(pause_durations))
    knots.phases["free"] = (free_start, duration_s)
    return knots


# ----------------------------------------------------------------------------------------------------------------
# Rotations
# ----------------------------------------------------------------------------------------------------------------


def constant_rotation(q, n: int):
    """``(q, omega, alpha)`` of a fixed rotation ``q`` (4,) over ``n`` samples (zero rates)."""
    zeros = np.zeros((n, 3))
    return np.tile(np.asarray(q, dtype=float), (n, 1)), zeros, zeros.copy()


def euler_xyz_rotation(angle, rate, accel):
    """``Rx(a0) Ry(a1) Rz(a2)`` of small angles (N, 3) rad, with body rates and accelerations (exact)."""
    rx = axis_rotation(X_AXIS, angle[:, 0], rate[:, 0], accel[:, 0])
    ry = axis_rotation(Y_AXIS, angle[:, 1], rate[:, 1], accel[:, 1])
    rz = axis_rotation(Z_AXIS, angle[:, 2], rate[:, 2], accel[:, 2])
    return compose_rotations(compose_rotations(rx, ry), rz)


def random_unit_vector(rng: np.random.Generator) -> np.ndarray:
    """A direction uniform on the sphere."""
    v = rng.standard_normal(3)
    return v / np.linalg.norm(v)


def random_rotation(rng: np.random.Generator, angle_range_deg) -> np.ndarray:
    """Quaternion of a rotation about a uniformly random axis by an angle uniform in ``angle_range_deg`` (deg)."""
    axis = random_unit_vector(rng)
    angle = np.radians(rng.uniform(*angle_range_deg))
    return frames.quat_canonical(frames.quat_from_axis_angle(axis, angle))


# ----------------------------------------------------------------------------------------------------------------
# Soft tissue
# ----------------------------------------------------------------------------------------------------------------


def second_order_lowpass(drive: np.ndarray, natural_rad_s: float, damping: float, fs_hz: float):
    """``x'' + 2 zeta wn x' + wn^2 x = wn^2 u`` from rest, per column of ``drive`` (N, 3).

    The drive is taken linear between samples (first-order hold), for which the discretisation is exact: the
    returned samples lie on one continuous solution. Returns ``(x, x', x'')`` at the samples, each (N, 3).
    """
    a = np.array([[0.0, 1.0], [-(natural_rad_s**2), -2.0 * damping * natural_rad_s]])
    b = np.array([[0.0], [natural_rad_s**2]])
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b, np.eye(2), np.zeros((2, 1))), 1.0 / fs_hz, method="foh")
    u = np.asarray(drive, dtype=float)
    out = []
    for row in range(2):
        num, den = signal.ss2tf(ad, bd, cd[row : row + 1], dd[row : row + 1])
        out.append(signal.lfilter(num[0], den, u, axis=0))
    x, xd = out
    xdd = natural_rad_s**2 * (u - x) - 2.0 * damping * natural_rad_s * xd
    return x, xd, xdd


@dataclass(frozen=True)
class Wobble:
    """A sensor's soft-tissue rotation relative to its mount, and what it was drawn from.

    Attributes
    ----------
    rotation : tuple of numpy.ndarray
        ``(q, omega, alpha)``: (N, 4) rotation ``R_mount,sensor`` (scalar-first), (N, 3) its rate (rad/s) and
        (N, 3) angular acceleration (rad/s^2) in sensor axes.
    parameters : dict
        JSON-ready: frequencies, natural frequency, damping, scales and the achieved RMS angle (deg).
    """

    rotation: tuple
    parameters: dict


def soft_tissue_wobble(
    rng: np.random.Generator,
    time_s: np.ndarray,
    fs_hz: float,
    gate,
    drive_s: np.ndarray,
    rms_deg: float,
) -> Wobble:
    """Soft-tissue wobble of a strapped sensor: a small rotation about its origin, relative to its mount.

    ``theta = c_b g(t) sum_k sin(2 pi f_k t + phi_k) + c_a x(t)`` per sensor axis, applied as
    ``Rx Ry Rz(theta)`` after the mount: a band-limited part (components uniform in :data:`SOFT_TISSUE_BAND_HZ`,
    switched on only while the segment moves by the gate ``g``) and an acceleration-driven part ``x``, the
    response of a damped oscillator (natural frequency drawn in the band, damping
    :data:`SOFT_TISSUE_DAMPING_RATIO`) to ``drive_s``. The scales ``c_b``, ``c_a`` make the RMS over the run of
    ``|theta|`` equal ``rms_deg``, :data:`SOFT_TISSUE_ACCELERATION_SHARE` of its mean square from ``x``.

    Parameters
    ----------
    rng : numpy.random.Generator
        The sensor's soft-tissue stream.
    time_s : numpy.ndarray
        (N,) s.
    fs_hz : float
        Sample rate, Hz.
    gate : tuple of numpy.ndarray
        :func:`motion_gate` output.
    drive_s : numpy.ndarray
        (N, 3) the housing's inertial drive in sensor axes (``-n x a``: skin normal ``n`` crossed with the
        segment point's linear acceleration, m/s^2).
    rms_deg : float
        RMS wobble angle, deg (0: no wobble).
    """
    n = len(time_s)
    frequencies = rng.uniform(*SOFT_TISSUE_BAND_HZ, size=(SOFT_TISSUE_COMPONENTS, 3))
    phases = rng.uniform(0.0, 2.0 * np.pi, size=(SOFT_TISSUE_COMPONENTS, 3))
    natural_hz = float(rng.uniform(*SOFT_TISSUE_BAND_HZ))
    parameters = {
        "rms_deg": float(rms_deg),
        "band_hz": list(SOFT_TISSUE_BAND_HZ),
        "band_frequencies_hz": frequencies.T.tolist(),
        "natural_frequency_hz": natural_hz,
        "damping_ratio": SOFT_TISSUE_DAMPING_RATIO,
        "acceleration_share": SOFT_TISSUE_ACCELERATION_SHARE,
        "model": "theta = c_b g(t) sum_k sin(2 pi f_k t + phi_k) + c_a x(t), x'' + 2 zeta wn x' + wn^2 x = wn^2 "
        "(-n x a), applied as Rx Ry Rz(theta) about the sensor's origin after the mount (sensor axes)",
    }
    if rms_deg == 0.0:
        return Wobble(constant_rotation([1.0, 0.0, 0.0, 0.0], n), parameters)
    w = 2.0 * np.pi * frequencies
    arg = 2.0 * np.pi * frequencies[None] * np.asarray(time_s)[:, None, None] + phases[None]
    band = np.sin(arg).sum(axis=1)
    band_d = (w[None] * np.cos(arg)).sum(axis=1)
    band_dd = (-(w[None] ** 2) * np.sin(arg)).sum(axis=1)
    g, gd, gdd = (np.asarray(v)[:, None] for v in gate)
    b = g * band
    bd = gd * band + g * band_d
    bdd = gdd * band + 2.0 * gd * band_d + g * band_dd
    x, xd, xdd = second_order_lowpass(drive_s, 2.0 * np.pi * natural_hz, SOFT_TISSUE_DAMPING_RATIO, fs_hz)
    target_ms = np.radians(rms_deg) ** 2
    ms_band = float(np.mean(np.sum(b**2, axis=1)))
    ms_acc = float(np.mean(np.sum(x**2, axis=1)))
    share = SOFT_TISSUE_ACCELERATION_SHARE if ms_acc > 0 and ms_band > 0 else (1.0 if ms_acc > 0 else 0.0)
    c_b = np.sqrt((1.0 - share) * target_ms / ms_band) if ms_band > 0 else 0.0
    c_a = np.sqrt(share * target_ms / ms_acc) if ms_acc > 0 else 0.0
    rotation = euler_xyz_rotation(c_b * b + c_a * x, c_b * bd + c_a * xd, c_b * bdd + c_a * xdd)
    achieved = frames.angle_between_quats(rotation[0], np.array([1.0, 0.0, 0.0, 0.0]))
    parameters.update(
        band_scale_rad=float(c_b),
        acceleration_scale_rad_per_mps2=float(c_a),
        achieved_rms_deg=float(np.degrees(np.sqrt(np.mean(achieved**2)))),
        achieved_max_deg=float(np.degrees(achieved.max())),
    )
    return Wobble(rotation, parameters)


# ----------------------------------------------------------------------------------------------------------------
# Magnetic field
# ----------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class IndoorField:
    """The Earth's field near ferrous furniture: its direction and magnitude vary smoothly with position and time.

    ``B(p, t) = (1 + m tanh(sum_k c_k sin(kappa'_k . p + 2 pi nu'_k t + phi'_k))) R(rho) B_earth`` with the
    rotation vector ``rho = A tanh(|v|) v / |v|``, ``v = sum_k e_k sin(kappa_k . p + 2 pi nu_k t + phi_k)``: the
    direction deviates from the Earth's by less than ``A`` and the magnitude by less than ``m``
    (:data:`MAGNETIC_MAGNITUDE_BOUND`). Wave vectors have wavelengths in :data:`MAGNETIC_WAVELENGTH_M`, drifts
    frequencies in :data:`MAGNETIC_DRIFT_HZ`. One field fills the room: two sensors see different fields because
    they are in different places.

    Attributes
    ----------
    earth_nwu_ut : numpy.ndarray
        (3,) the undisturbed field in G (NWU), uT.
    direction_bound_rad : float
        ``A``, rad (0: the undisturbed field everywhere).
    waves : dict
        The drawn wave vectors (rad/m), frequencies (Hz), phases (rad), directions and weights.
    """

    earth_nwu_ut: np.ndarray
    direction_bound_rad: float
    waves: dict

    @classmethod
    def draw(cls, rng: np.random.Generator, earth_nwu_ut, disturbed: bool) -> IndoorField:
        """A field from ``rng`` (drawn whether or not ``disturbed``, so the switch changes no other draw)."""
        waves = {}
        for part in ("direction", "magnitude"):
            wavelength = rng.uniform(*MAGNETIC_WAVELENGTH_M, size=MAGNETIC_WAVES)
            vectors = np.array([random_unit_vector(rng) for _ in range(MAGNETIC_WAVES)])
            waves[part] = {
                "wave_vectors_rad_per_m": (vectors * (2.0 * np.pi / wavelength)[:, None]).tolist(),
                "frequencies_hz": rng.uniform(*MAGNETIC_DRIFT_HZ, size=MAGNETIC_WAVES).tolist(),
                "phases_rad": rng.uniform(0.0, 2.0 * np.pi, size=MAGNETIC_WAVES).tolist(),
            }
        waves["direction"]["directions"] = [random_unit_vector(rng).tolist() for _ in range(MAGNETIC_WAVES)]
        waves["magnitude"]["weights"] = rng.uniform(0.5, 1.0, size=MAGNETIC_WAVES).tolist()
        bound = np.radians(rng.uniform(*MAGNETIC_DIRECTION_BOUND_DEG))
        return cls(np.asarray(earth_nwu_ut, dtype=float), float(bound) if disturbed else 0.0, waves)

    @staticmethod
    def _sines(part: dict, pos_g_m: np.ndarray, time_s: np.ndarray) -> np.ndarray:
        kappa = np.asarray(part["wave_vectors_rad_per_m"])
        arg = pos_g_m @ kappa.T + 2.0 * np.pi * np.asarray(time_s)[:, None] * np.asarray(part["frequencies_hz"])
        return np.sin(arg + np.asarray(part["phases_rad"]))

    def field(self, pos_g_m, time_s) -> np.ndarray:
        """(N, 3) field in G (uT) at positions ``pos_g_m`` (N, 3) m and times ``time_s`` (N,) s."""
        pos = np.asarray(pos_g_m, dtype=float)
        earth = np.broadcast_to(self.earth_nwu_ut, pos.shape)
        if self.direction_bound_rad == 0.0:
            return np.array(earth)
        v = self._sines(self.waves["direction"], pos, time_s) @ np.asarray(self.waves["direction"]["directions"])
        norm = np.linalg.norm(v, axis=1, keepdims=True)
        rho = self.direction_bound_rad * np.tanh(norm) * v / np.maximum(norm, 1e-300)
        rotated = frames.rotate_to_global(frames.quat_from_rotation(Rotation.from_rotvec(rho)), earth)
        weights = np.asarray(self.waves["magnitude"]["weights"])
        magnitude = 1.0 + MAGNETIC_MAGNITUDE_BOUND * np.tanh(
            self._sines(self.waves["magnitude"], pos, time_s) @ weights
        )
        return rotated * magnitude[:, None]

    def as_dict(self) -> dict:
        """JSON-ready description."""
        return {
            "disturbed": self.direction_bound_rad > 0.0,
            "earth_nwu_uT": self.earth_nwu_ut.tolist(),
            "direction_bound_deg": float(np.degrees(self.direction_bound_rad)),
            "magnitude_bound": MAGNETIC_MAGNITUDE_BOUND if self.direction_bound_rad > 0.0 else 0.0,
            "waves": self.waves,
            "model": "B = (1 + m tanh(sum c_k sin(kappa'_k.p + 2 pi nu'_k t + phi'_k))) R(A tanh|v| v/|v|) B_earth, "
            "v = sum e_k sin(kappa_k.p + 2 pi nu_k t + phi_k)",
        }
