"""Ground-truth trajectories: physical truths of the twin's motions."""

import numpy as np
import pytest
from scipy.integrate import quad

from limbkit import frames
from limbkit.sim.motion import (
    MotionPlan,
    minimum_jerk,
    minimum_jerk_integral,
    pose_quaternion,
    static_trajectory,
    tumble_orientations,
)

G = 9.80665


@pytest.mark.parametrize(
    "up, north",
    [("+x", "-z"), ("-x", "+z"), ("+y", "+x"), ("-y", "+x"), ("+z", "+x"), ("-z", "+x"), ("+x", "+y"), ("+z", "-y")],
)
def test_pose_points_the_named_axes_up_and_north(up, north):
    q = pose_quaternion(up, north)
    axis = {"x": 0, "y": 1, "z": 2}
    body_up = np.zeros(3)
    body_up[axis[up[1]]] = 1.0 if up[0] == "+" else -1.0
    body_north = np.zeros(3)
    body_north[axis[north[1]]] = 1.0 if north[0] == "+" else -1.0
    np.testing.assert_allclose(frames.rotate_to_global(q, body_up), [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(frames.rotate_to_global(q, body_north), [1, 0, 0], atol=1e-15)


def test_pose_rejects_parallel_axes():
    with pytest.raises(ValueError, match="perpendicular"):
        pose_quaternion("+x", "-x")


def test_static_specific_force_has_norm_g_and_points_up_in_g():
    quats = np.vstack([tumble_orientations(24), [pose_quaternion("+x", "-z"), pose_quaternion("-z", "+x")]])
    for q in quats:
        traj = static_trajectory(np.arange(10) / 100.0, q)
        f_s = traj.specific_force()
        np.testing.assert_allclose(np.linalg.norm(f_s, axis=1), G, rtol=1e-14)
        np.testing.assert_allclose(frames.rotate_to_global(traj.q_gb, f_s), np.tile([0, 0, G], (10, 1)), atol=1e-12)


def test_static_holds_of_a_plan_read_g_up_and_zero_rate():
    plan = MotionPlan()
    plan.hold(1.0, "rest")
    plan.rotate_to(pose_quaternion("+y", "+x"), 2.0, "transition")
    plan.hold(2.0, "pose_y_up")
    traj = plan.sample(200.0)
    in_pose = traj.time_s >= 3.0
    np.testing.assert_allclose(traj.specific_force()[in_pose], np.tile([0, G, 0], (in_pose.sum(), 1)), atol=1e-12)
    assert np.all(traj.omega_b_rad_s[in_pose] == 0.0)


def test_minimum_jerk_blend_starts_and_stops_smoothly():
    s, ds, dds = minimum_jerk(np.array([0.0, 1.0]))
    np.testing.assert_array_equal(s, [0.0, 1.0])
    np.testing.assert_array_equal(ds, [0.0, 0.0])
    np.testing.assert_array_equal(dds, [0.0, 0.0])
    assert minimum_jerk(np.array([0.5]))[1][0] == pytest.approx(1.875)  # peak speed of a minimum-jerk move
    for x in (0.3, 0.7, 1.0):
        assert minimum_jerk_integral(np.array([x]))[0] == pytest.approx(quad(lambda u: minimum_jerk(u)[0], 0, x)[0])


def test_rate_is_the_exact_derivative_of_the_orientation():
    plan = MotionPlan()
    plan.hold(0.5)
    plan.rotate_to(tumble_orientations(5)[2], 2.0)
    plan.spin([0.3, -0.2, 0.9], 4.0, 1.0, 0.5)
    plan.hold(0.5)
    traj = plan.sample(2000.0)
    dt = 1.0 / 2000.0
    # Central difference of q: omega_B = 2 * vec(conj(q_k) * q_(k+1)) / dt at the midpoint, O(dt^2) accurate.
    dq = frames.quat_multiply(frames.quat_conjugate(traj.q_gb[:-1]), traj.q_gb[1:])
    omega_fd = (
        2.0
        * np.arcsin(np.linalg.norm(dq[:, 1:], axis=1, keepdims=True))
        * dq[:, 1:]
        / np.maximum(np.linalg.norm(dq[:, 1:], axis=1, keepdims=True), 1e-300)
        / dt
    )
    omega_mid = 0.5 * (traj.omega_b_rad_s[1:] + traj.omega_b_rad_s[:-1])
    np.testing.assert_allclose(omega_fd, omega_mid, atol=2e-5)
    alpha_fd = np.diff(traj.omega_b_rad_s, axis=0) / dt
    alpha_mid = 0.5 * (traj.alpha_b_rad_s2[1:] + traj.alpha_b_rad_s2[:-1])
    np.testing.assert_allclose(alpha_fd, alpha_mid, atol=2e-3)


@pytest.mark.parametrize("rpm", [100.0 / 3.0, 45.0])
def test_integrated_turntable_rate_gives_two_pi_per_revolution(rpm):
    rate = rpm * 2 * np.pi / 60
    revolutions = 5
    plan = MotionPlan()
    plan.hold(2.0, "rest")
    plan.spin([0, 0, 1], rate, revolutions * 60.0 / rpm, 1.0, ("up", "at_speed", "down"))
    plan.hold(2.0, "rest")
    plan.hold_until(np.ceil(plan.duration_s))
    traj = plan.sample(300.0)
    phase = {p.label: p for p in traj.phases}["at_speed"]
    inside = (traj.time_s >= phase.onset_s - 1e-9) & (traj.time_s <= phase.onset_s + phase.duration_s + 1e-9)
    angle = np.trapezoid(traj.omega_b_rad_s[inside, 2], traj.time_s[inside])
    assert angle / (2 * np.pi * revolutions) == pytest.approx(1.0, rel=5e-4)
    # Over the whole run (ramps included) the integral equals the turned angle read from the orientation.
    total = np.trapezoid(traj.omega_b_rad_s[:, 2], traj.time_s)
    yaw = np.unwrap(frames.quat_to_euler_zyx(traj.q_gb)[:, 0])
    assert total == pytest.approx(yaw[-1] - yaw[0], rel=5e-4)
    assert (yaw[-1] - yaw[0]) == pytest.approx(2 * np.pi * revolutions + rate * 1.0, rel=1e-9)


def test_off_axis_point_on_a_turntable_feels_the_centripetal_acceleration():
    rate, radius = 4.712, 0.1
    plan = MotionPlan()
    plan.spin([0, 0, 1], rate, 3.0, 0.5)
    traj = plan.sample(100.0)
    point = traj.at_point([radius, 0, 0])
    steady = (traj.time_s > 0.6) & (traj.time_s < 3.4)
    f = point.specific_force()[steady]
    np.testing.assert_allclose(f[:, 0], -(rate**2) * radius, rtol=1e-12)  # towards the spindle
    np.testing.assert_allclose(f[:, 1], 0.0, atol=1e-12)  # no tangential acceleration at constant rate
    np.testing.assert_allclose(f[:, 2], G, rtol=1e-14)
    np.testing.assert_allclose(np.linalg.norm(point.pos_g_m, axis=1), radius, rtol=1e-12)


def test_mounting_rotation_re_expresses_rate_and_force_in_the_sensor_frame():
    plan = MotionPlan()
    plan.spin([0, 0, 1], 2.0, 1.0, 0.5)
    traj = plan.sample(100.0)
    q_bs = pose_quaternion("+x", "-z")  # sensor x along the body's z
    sensor = traj.at_point([0, 0, 0], q_bs)
    np.testing.assert_allclose(sensor.omega_b_rad_s[:, 0], traj.omega_b_rad_s[:, 2], atol=1e-15)
    np.testing.assert_allclose(sensor.specific_force()[:, 0], G, rtol=1e-14)


def test_plan_phases_cover_the_plan_and_merge_repeated_labels():
    plan = MotionPlan()
    plan.hold(1.0, "rest")
    for q in tumble_orientations(3):
        plan.rotate_to(q, 1.0, "tumble")
    plan.hold(1.0, "rest")
    phases = plan.phases()
    assert [p.label for p in phases] == ["rest", "tumble", "rest"]
    assert phases[1].duration_s == pytest.approx(3.0)
    assert sum(p.duration_s for p in phases) == pytest.approx(plan.duration_s)


def test_bad_plans_are_refused():
    plan = MotionPlan()
    with pytest.raises(ValueError, match="empty"):
        plan.sample(100.0)
    with pytest.raises(ValueError, match="positive duration"):
        plan.hold(0.0, "rest")
    plan.hold(1.05)
    with pytest.raises(ValueError, match="whole number of samples"):
        plan.sample(1.0)
