"""Ground-truth motion of the simulated bench: orientation, angular rate, specific force, magnetic field.

A motion is built as a :class:`MotionPlan`, a chain of segments. Each segment rotates the rig about one axis that
is fixed in the global frame G (a static hold is a rotation by zero), with an angle profile known in closed form:
a minimum-jerk move between two orientations, a constant rate, or a smooth change of rate (turntable spin-up and
spin-down). Because the axis is fixed, the orientation, the angular rate and the angular acceleration of every
sample are exact analytic values, not finite differences:

* ``q_GB(t) = q(u, theta(t)) * q_GB(t0)``  (u the unit axis in G, theta the profile angle)
* ``omega_B = R_GB(t0)^T u * dtheta/dt``  (the axis does not move in the body while the body turns about it)
* ``alpha_B = R_GB(t0)^T u * d2theta/dt2``

A :class:`Trajectory` is the plan sampled on a uniform time base. :meth:`Trajectory.at_point` carries it to a
sensor mounted on the rig at a lever arm and with a fixed mounting rotation (rigid-body kinematics, so a sensor
off the turntable's axis feels the centripetal and tangential accelerations), and
:meth:`Trajectory.specific_force` / :meth:`Trajectory.magnetic_field` give what an ideal accelerometer and
magnetometer read: ``f_S = R_GS^T (a_G + g z_up)`` and ``m_S = R_GS^T B_G``.

Frames and conventions are limbkit's (:mod:`limbkit.frames`): G is NWU (x magnetic north, y west, z up),
orientation is ``R_GS`` as a scalar-first quaternion, angles in radians. Other motions (a two-segment arm driven
by minimum-jerk joint trajectories) produce a :class:`Trajectory` directly; everything downstream only needs the
arrays of a Trajectory.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from limbkit import frames

IDENTITY_QUAT = np.array([1.0, 0.0, 0.0, 0.0])


# ----------------------------------------------------------------------------------------------------------------
# Scalar profiles
# ----------------------------------------------------------------------------------------------------------------


def minimum_jerk(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Minimum-jerk blend ``s(x) = 10x^3 - 15x^4 + 6x^5`` on ``x`` in [0, 1] and its first two derivatives.

    ``s`` goes from 0 to 1 with zero velocity and acceleration at both ends (Flash & Hogan, 1985).
    """
    x = np.asarray(x, dtype=float)
    s = x**3 * (10.0 - 15.0 * x + 6.0 * x**2)
    ds = 30.0 * x**2 * (1.0 - x) ** 2
    dds = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)
    return s, ds, dds


def minimum_jerk_integral(x: np.ndarray) -> np.ndarray:
    """``integral_0^x s(u) du = 2.5 x^4 - 3 x^5 + x^6`` for the minimum-jerk blend (used by rate ramps)."""
    x = np.asarray(x, dtype=float)
    return x**4 * (2.5 - 3.0 * x + x**2)


@dataclass(frozen=True)
class _Segment:
    """One rotation about a global axis ``axis_g`` from ``q_start``.

    ``kind`` selects the angle profile on local time ``tau`` in [0, duration_s]:

    * ``"minjerk"``: ``theta = angle * s(tau/T)``;
    * ``"ramp"``: the rate goes smoothly (minimum-jerk) from ``rate_from`` to ``rate_to``;
    * ``"constant"``: ``theta = rate_from * tau``.
    """

    start_s: float
    duration_s: float
    axis_g: np.ndarray
    q_start: np.ndarray
    kind: str
    angle_rad: float = 0.0
    rate_from_rad_s: float = 0.0
    rate_to_rad_s: float = 0.0
    label: str | None = None

    def profile(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Angle (rad), rate (rad/s) and angular acceleration (rad/s^2) at local times ``tau``."""
        T = self.duration_s
        if self.kind == "minjerk":
            s, ds, dds = minimum_jerk(np.clip(tau / T, 0.0, 1.0))
            return self.angle_rad * s, self.angle_rad * ds / T, self.angle_rad * dds / T**2
        if self.kind == "ramp":
            x = np.clip(tau / T, 0.0, 1.0)
            s, ds, _ = minimum_jerk(x)
            change = self.rate_to_rad_s - self.rate_from_rad_s
            angle = self.rate_from_rad_s * tau + change * T * minimum_jerk_integral(x)
            return angle, self.rate_from_rad_s + change * s, change * ds / T
        if self.kind == "constant":
            return self.rate_from_rad_s * tau, np.full_like(tau, self.rate_from_rad_s), np.zeros_like(tau)
        raise ValueError(f"unknown segment kind {self.kind!r}")

    def end_angle_rad(self) -> float:
        angle, _, _ = self.profile(np.array([self.duration_s]))
        return float(angle[0])

    def end_rate_rad_s(self) -> float:
        return self.rate_to_rad_s if self.kind == "ramp" else (self.rate_from_rad_s if self.kind == "constant" else 0.0)


@dataclass(frozen=True)
class Phase:
    """A labelled stretch of a motion (becomes one BIDS event)."""

    label: str
    onset_s: float
    duration_s: float


# ----------------------------------------------------------------------------------------------------------------
# Trajectory
# ----------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Trajectory:
    """Exact kinematics of one body (a rig or a sensor) on a time base.

    Attributes
    ----------
    time_s : numpy.ndarray
        (N,) sample times, s.
    q_gb : numpy.ndarray
        (N, 4) orientation ``R_GB`` (scalar-first, body -> global).
    omega_b_rad_s : numpy.ndarray
        (N, 3) angular rate of the body relative to G, in body axes.
    alpha_b_rad_s2 : numpy.ndarray
        (N, 3) angular acceleration, body axes (the time derivative of ``omega_b``).
    pos_g_m : numpy.ndarray
        (N, 3) position of the body's origin in G.
    acc_g_mps2 : numpy.ndarray
        (N, 3) linear acceleration of that origin in G (without gravity).
    phases : tuple of Phase
        Labelled stretches (static poses, transitions, turntable phases).
    """

    time_s: np.ndarray
    q_gb: np.ndarray
    omega_b_rad_s: np.ndarray
    alpha_b_rad_s2: np.ndarray
    pos_g_m: np.ndarray
    acc_g_mps2: np.ndarray
    phases: tuple[Phase, ...] = ()

    def __len__(self) -> int:
        return len(self.time_s)

    def specific_force(self, gravity_mps2: float = frames.GRAVITY_MPS2) -> np.ndarray:
        """(N, 3) what an ideal accelerometer in body axes reads: ``R_GB^T (a_G + g z_up)`` (m/s^2)."""
        return frames.rotate_to_sensor(self.q_gb, self.acc_g_mps2 + gravity_mps2 * frames.UP)

    def magnetic_field(self, field_g: np.ndarray) -> np.ndarray:
        """(N, 3) a constant global field vector (e.g. the Earth's, in uT) seen in body axes."""
        return frames.rotate_to_sensor(self.q_gb, np.broadcast_to(np.asarray(field_g, float), (len(self), 3)))

    def at_point(self, lever_arm_b_m=(0.0, 0.0, 0.0), q_bs=IDENTITY_QUAT) -> Trajectory:
        """The trajectory of a sensor frame S fixed to this body.

        Parameters
        ----------
        lever_arm_b_m : array_like, shape (3,)
            Position of the sensor's origin in body axes, m.
        q_bs : array_like, shape (4,)
            Fixed mounting rotation ``R_BS`` (sensor -> body).

        Returns
        -------
        Trajectory
            ``q_GS = q_GB * q_BS``; ``omega_S = R_BS^T omega_B``; the point's acceleration
            ``a_G + R_GB (alpha_B x r + omega_B x (omega_B x r))`` (rigid body).
        """
        r = np.asarray(lever_arm_b_m, dtype=float)
        q_bs = frames.quat_normalize(np.asarray(q_bs, dtype=float))
        w, a = self.omega_b_rad_s, self.alpha_b_rad_s2
        relative_acc_b = np.cross(a, r) + np.cross(w, np.cross(w, r))
        pos = self.pos_g_m + frames.rotate_to_global(self.q_gb, np.broadcast_to(r, w.shape))
        acc = self.acc_g_mps2 + frames.rotate_to_global(self.q_gb, relative_acc_b)
        return Trajectory(
            time_s=self.time_s,
            q_gb=frames.quat_multiply(self.q_gb, q_bs),
            omega_b_rad_s=frames.rotate_to_sensor(q_bs, w),
            alpha_b_rad_s2=frames.rotate_to_sensor(q_bs, a),
            pos_g_m=pos,
            acc_g_mps2=acc,
            phases=self.phases,
        )

    def euler_zyx(self) -> np.ndarray:
        """(N, 3) ``[yaw, pitch, roll]`` (rad) of the orientation (paper eq. 7)."""
        return frames.quat_to_euler_zyx(self.q_gb)


def static_trajectory(time_s: np.ndarray, q_gb=IDENTITY_QUAT, pos_g_m=(0.0, 0.0, 0.0)) -> Trajectory:
    """A body at rest in one orientation."""
    time_s = np.asarray(time_s, dtype=float)
    n = len(time_s)
    zeros = np.zeros((n, 3))
    return Trajectory(
        time_s,
        np.tile(np.asarray(q_gb, float), (n, 1)),
        zeros,
        zeros.copy(),
        np.tile(np.asarray(pos_g_m, float), (n, 1)),
        zeros.copy(),
    )


def sample_times(duration_s: float, fs_hz: float) -> np.ndarray:
    """Uniform time base ``k / fs_hz`` covering ``[0, duration_s)``.

    ``duration_s * fs_hz`` must be an integer (to 1e-9): recordings of one session at different rates then share
    their sample instants wherever the rates allow.
    """
    count = duration_s * fs_hz
    n = int(round(count))
    if abs(count - n) > 1e-6:
        raise ValueError(f"duration {duration_s!r} s is not a whole number of samples at {fs_hz!r} Hz")
    return np.arange(n, dtype=float) / float(fs_hz)


# ----------------------------------------------------------------------------------------------------------------
# Plans
# ----------------------------------------------------------------------------------------------------------------

_AXES = {"x": 0, "y": 1, "z": 2}


def _signed_axis(spec: str) -> np.ndarray:
    if len(spec) != 2 or spec[0] not in "+-" or spec[1] not in _AXES:
        raise ValueError(f"axis must look like '+x' or '-z', got {spec!r}")
    v = np.zeros(3)
    v[_AXES[spec[1]]] = 1.0 if spec[0] == "+" else -1.0
    return v


def pose_quaternion(up: str, north: str) -> np.ndarray:
    """Orientation ``q_GB`` that points body axis ``up`` (e.g. ``"+x"``) up and body axis ``north`` north.

    ``pose_quaternion("+z", "+x")`` is the identity (body aligned with NWU).
    """
    b_up, b_north = _signed_axis(up), _signed_axis(north)
    if abs(b_up @ b_north) > 0:
        raise ValueError(f"the up axis {up!r} and the north axis {north!r} must be perpendicular")
    # Columns of R_GB are the images of the body axes: body 'north' -> G x, body 'up' -> G z.
    b_west = np.cross(b_up, b_north)  # body vector that maps to G y = z x x
    body_of_global = np.stack([b_north, b_west, b_up])  # rows: body vectors of G x, y, z  (= R_GB)
    return frames.quat_from_matrix(body_of_global)


def tumble_orientations(count: int) -> np.ndarray:
    """``count`` orientations spread over SO(3) without randomness, for a magnetometer tumble.

    The body z axis visits a spherical Fibonacci set of directions (even coverage of the sphere), and the rotation
    about it advances by the golden angle, so the field seen in body axes covers every direction too.
    """
    golden = np.pi * (3.0 - np.sqrt(5.0))
    k = np.arange(count) + 0.5
    pitch = np.arcsin(1.0 - 2.0 * k / count)  # of the body z axis above the horizon
    azimuth = np.arange(count) * golden
    spin = np.arange(count) * golden * 1.5
    quats = []
    for az, el, sp in zip(azimuth, pitch, spin, strict=True):
        z_dir = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
        to_dir = _minimal_rotation(np.array([0.0, 0.0, 1.0]), z_dir)
        quats.append(frames.quat_multiply(to_dir, frames.quat_from_axis_angle([0.0, 0.0, 1.0], sp)))
    return frames.quat_canonical(np.array(quats))


def _minimal_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Quaternion of the smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    axis = np.cross(a, b)
    s, c = np.linalg.norm(axis), float(a @ b)
    if s < 1e-12:
        if c > 0:
            return IDENTITY_QUAT.copy()
        perpendicular = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        return frames.quat_from_axis_angle(perpendicular, np.pi)
    return frames.quat_from_axis_angle(axis, np.arctan2(s, c))


class MotionPlan:
    """A chain of single-axis rotation segments of a rig, starting at rest in ``q_start``.

    Examples
    --------
    >>> plan = MotionPlan()
    >>> plan.hold(5.0, "rest")
    >>> plan.rotate_to(pose_quaternion("+x", "+z"), 3.0, "transition")
    >>> plan.hold(10.0, "pose_x_up")
    >>> trajectory = plan.sample(100.0)
    """

    def __init__(self, q_start=IDENTITY_QUAT):
        self._segments: list[_Segment] = []
        self._q_end = frames.quat_normalize(np.asarray(q_start, dtype=float))
        self._t_end = 0.0
        self._rate_end = 0.0
        self._axis_end = np.array([0.0, 0.0, 1.0])

    # -- state --------------------------------------------------------------------------------------------------
    @property
    def duration_s(self) -> float:
        """Total duration planned so far, s."""
        return self._t_end

    @property
    def orientation(self) -> np.ndarray:
        """Orientation ``q_GB`` at the end of the plan."""
        return self._q_end.copy()

    def _append(self, segment: _Segment) -> None:
        if not segment.duration_s > 0:
            raise ValueError(f"segment '{segment.label}' needs a positive duration, got {segment.duration_s!r}")
        self._segments.append(segment)
        turn = frames.quat_from_axis_angle(segment.axis_g, segment.end_angle_rad())
        self._q_end = frames.quat_normalize(frames.quat_multiply(turn, segment.q_start))
        self._t_end = segment.start_s + segment.duration_s
        self._rate_end = segment.end_rate_rad_s()
        self._axis_end = segment.axis_g

    def _require_rest(self, what: str) -> None:
        if self._rate_end != 0.0:
            raise ValueError(f"{what} needs the rig at rest; the plan ends turning at {self._rate_end} rad/s")

    # -- building blocks ---------------------------------------------------------------------------------------
    def hold(self, duration_s: float, label: str | None = None) -> None:
        """Stay still for ``duration_s``."""
        self._require_rest("hold")
        self._append(
            _Segment(
                self._t_end,
                float(duration_s),
                np.array([0.0, 0.0, 1.0]),
                self._q_end,
                "minjerk",
                angle_rad=0.0,
                label=label,
            )
        )

    def hold_until(self, total_s: float, label: str | None = None) -> None:
        """Hold still until the plan lasts ``total_s`` (pads a final rest to a whole-second duration)."""
        remaining = total_s - self._t_end
        if remaining < -1e-9:
            raise ValueError(f"the plan already lasts {self._t_end} s > {total_s} s")
        if remaining > 1e-9:
            self.hold(remaining, label)

    def rotate_about(self, axis_g, angle_rad: float, duration_s: float, label: str | None = None) -> None:
        """Minimum-jerk rotation by ``angle_rad`` about the global axis ``axis_g`` (right-hand rule)."""
        self._require_rest("rotate_about")
        axis = np.asarray(axis_g, dtype=float)
        axis = axis / np.linalg.norm(axis)
        self._append(
            _Segment(
                self._t_end, float(duration_s), axis, self._q_end, "minjerk", angle_rad=float(angle_rad), label=label
            )
        )

    def rotate_about_body(self, axis_b, angle_rad: float, duration_s: float, label: str | None = None) -> None:
        """Minimum-jerk rotation about an axis given in the rig's current body frame (e.g. a goniometer axis)."""
        axis_g = frames.rotate_to_global(self._q_end, np.asarray(axis_b, dtype=float))
        self.rotate_about(axis_g, angle_rad, duration_s, label)

    def rotate_to(self, q_target, duration_s: float, label: str | None = None) -> None:
        """Minimum-jerk move along the shortest single-axis rotation to orientation ``q_target``."""
        self._require_rest("rotate_to")
        delta = frames.quat_canonical(
            frames.quat_multiply(np.asarray(q_target, float), frames.quat_conjugate(self._q_end))
        )
        vector_norm = float(np.linalg.norm(delta[1:]))
        angle = 2.0 * np.arctan2(vector_norm, delta[0])
        axis = delta[1:] / vector_norm if vector_norm > 1e-15 else np.array([0.0, 0.0, 1.0])
        self._append(
            _Segment(
                self._t_end,
                float(duration_s),
                axis,
                self._q_end,
                "minjerk",
                angle_rad=float(angle) if vector_norm > 1e-15 else 0.0,
                label=label,
            )
        )

    def spin(
        self,
        axis_g,
        rate_rad_s: float,
        at_speed_s: float,
        ramp_s: float,
        labels: tuple[str | None, str | None, str | None] = (None, None, None),
    ) -> None:
        """Turntable run: smooth spin-up to ``rate_rad_s``, constant rate for ``at_speed_s``, smooth spin-down.

        The rate follows a minimum-jerk blend during the ramps, so the angular acceleration is continuous.
        """
        self._require_rest("spin")
        axis = np.asarray(axis_g, dtype=float)
        axis = axis / np.linalg.norm(axis)
        up, steady, down = labels
        self._append(
            _Segment(
                self._t_end,
                float(ramp_s),
                axis,
                self._q_end,
                "ramp",
                rate_from_rad_s=0.0,
                rate_to_rad_s=float(rate_rad_s),
                label=up,
            )
        )
        self._append(
            _Segment(
                self._t_end,
                float(at_speed_s),
                axis,
                self._q_end,
                "constant",
                rate_from_rad_s=float(rate_rad_s),
                label=steady,
            )
        )
        self._append(
            _Segment(
                self._t_end,
                float(ramp_s),
                axis,
                self._q_end,
                "ramp",
                rate_from_rad_s=float(rate_rad_s),
                rate_to_rad_s=0.0,
                label=down,
            )
        )

    # -- output ------------------------------------------------------------------------------------------------
    def phases(self) -> tuple[Phase, ...]:
        """Labelled stretches; consecutive segments with the same label merge into one phase."""
        out: list[Phase] = []
        for segment in self._segments:
            if segment.label is None:
                continue
            if (
                out
                and out[-1].label == segment.label
                and abs(out[-1].onset_s + out[-1].duration_s - segment.start_s) < 1e-9
            ):
                last = out.pop()
                out.append(Phase(last.label, last.onset_s, segment.start_s + segment.duration_s - last.onset_s))
            else:
                out.append(Phase(segment.label, segment.start_s, segment.duration_s))
        return tuple(out)

    def sample(self, fs_hz: float) -> Trajectory:
        """The rig's exact trajectory at ``k / fs_hz`` over the whole plan (position fixed at the origin)."""
        if not self._segments:
            raise ValueError("the plan is empty")
        time_s = sample_times(self._t_end, fs_hz)
        return self.evaluate(time_s)

    def evaluate(self, time_s: np.ndarray) -> Trajectory:
        """The rig's exact trajectory at arbitrary times within the plan."""
        time_s = np.asarray(time_s, dtype=float)
        n = len(time_s)
        starts = np.array([s.start_s for s in self._segments])
        which = np.clip(np.searchsorted(starts, time_s, side="right") - 1, 0, len(self._segments) - 1)
        q = np.empty((n, 4))
        omega = np.empty((n, 3))
        alpha = np.empty((n, 3))
        for index, segment in enumerate(self._segments):
            mask = which == index
            if not mask.any():
                continue
            tau = time_s[mask] - segment.start_s
            angle, rate, accel = segment.profile(tau)
            turn = frames.quat_from_axis_angle(np.broadcast_to(segment.axis_g, (len(tau), 3)), angle)
            q[mask] = frames.quat_multiply(turn, segment.q_start)
            axis_b = frames.rotate_to_sensor(segment.q_start, segment.axis_g)
            omega[mask] = rate[:, None] * axis_b
            alpha[mask] = accel[:, None] * axis_b
        zeros = np.zeros((n, 3))
        return Trajectory(time_s, frames.quat_continuous(q), omega, alpha, zeros, zeros.copy(), self.phases())


def with_phases(trajectory: Trajectory, phases: tuple[Phase, ...]) -> Trajectory:
    """A copy of ``trajectory`` with other phase labels."""
    return replace(trajectory, phases=tuple(phases))
