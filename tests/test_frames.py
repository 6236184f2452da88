"""Frames and conventions: the paper's eq. (6), (7), (11) against scipy, NWU/ENU, quaternion signs."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from limbkit import frames

angle = st.floats(-np.pi, np.pi, allow_nan=False)
# Pitch away from +-90 deg, where yaw and roll stop being separable (gimbal lock).
pitch_angle = st.floats(-1.55, 1.55, allow_nan=False)
unit_quat = (
    st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4)
    .filter(lambda v: np.linalg.norm(v) > 0.1)
    .map(lambda v: np.asarray(v) / np.linalg.norm(v))
)


def random_euler(n, seed=1):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.5, 1.5, n), rng.uniform(-np.pi, np.pi, n)


def test_eq6_matrix_equals_scipy_intrinsic_zyx():
    yaw, pitch, roll = random_euler(1000)
    expected = Rotation.from_euler("ZYX", np.column_stack([yaw, pitch, roll])).as_matrix()
    np.testing.assert_allclose(frames.euler_zyx_to_matrix(yaw, pitch, roll), expected, atol=1e-12)


def test_eq6_is_rz_ry_rx_product_of_elementary_rotations():
    yaw, pitch, roll = 0.3, -0.7, 1.1
    rz = Rotation.from_rotvec([0, 0, yaw]).as_matrix()
    ry = Rotation.from_rotvec([0, pitch, 0]).as_matrix()
    rx = Rotation.from_rotvec([roll, 0, 0]).as_matrix()
    np.testing.assert_allclose(frames.euler_zyx_to_matrix(yaw, pitch, roll), rz @ ry @ rx, atol=1e-12)


def test_eq7_recovers_angles_and_matches_scipy():
    yaw, pitch, roll = random_euler(1000, seed=2)
    matrices = Rotation.from_euler("ZYX", np.column_stack([yaw, pitch, roll])).as_matrix()
    recovered = frames.matrix_to_euler_zyx(matrices)
    np.testing.assert_allclose(recovered, np.column_stack([yaw, pitch, roll]), atol=1e-12)
    np.testing.assert_allclose(recovered, Rotation.from_matrix(matrices).as_euler("ZYX"), atol=1e-12)


def test_eq11_quaternion_equals_scipy():
    yaw, pitch, roll = random_euler(1000, seed=3)
    scipy_xyzw = Rotation.from_euler("ZYX", np.column_stack([yaw, pitch, roll])).as_quat()
    ours = frames.euler_zyx_to_quat(yaw, pitch, roll)
    aligned = frames.quat_align_sign(scipy_xyzw[:, [3, 0, 1, 2]], ours)
    np.testing.assert_allclose(ours, aligned, atol=1e-12)


def test_scalar_first_boundary():
    # A 90 deg right-hand turn about z: w = x... = cos(45 deg), z = sin(45 deg).
    q = frames.quat_from_axis_angle([0, 0, 1], np.pi / 2)
    np.testing.assert_allclose(q, [np.sqrt(0.5), 0, 0, np.sqrt(0.5)], atol=1e-15)
    np.testing.assert_allclose(frames.rotate_to_global(q, [1.0, 0, 0]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(frames.as_rotation(q).as_rotvec(), [0, 0, np.pi / 2], atol=1e-15)


def test_static_accelerometer_sees_gravity_on_up_axis():
    # Sensor x axis pointing up (pitch = -90 deg): the specific force g*UP appears on +x.
    q = frames.euler_zyx_to_quat(0.0, -np.pi / 2, 0.0)
    f_sensor = frames.rotate_to_sensor(q, frames.GRAVITY_MPS2 * frames.UP)
    np.testing.assert_allclose(f_sensor, [frames.GRAVITY_MPS2, 0, 0], atol=1e-12)


def test_nwu_enu_vectors():
    east, north, up = np.eye(3)
    np.testing.assert_allclose(frames.vec_nwu_from_enu(north), [1, 0, 0])
    np.testing.assert_allclose(frames.vec_nwu_from_enu(east), [0, -1, 0])  # east is minus west
    np.testing.assert_allclose(frames.vec_nwu_from_enu(up), [0, 0, 1])
    np.testing.assert_allclose(frames.NWU_FROM_ENU @ east, [0, -1, 0])


def test_nwu_enu_orientation_moves_the_frame_not_the_sensor():
    rng = np.random.default_rng(4)
    q_enu = frames.quat_from_rotation(Rotation.random(50, random_state=5))
    v_sensor = rng.normal(size=(50, 3))
    v_enu = frames.rotate_to_global(q_enu, v_sensor)
    q_nwu = frames.quat_nwu_from_enu(q_enu)
    np.testing.assert_allclose(frames.rotate_to_global(q_nwu, v_sensor), frames.vec_nwu_from_enu(v_enu), atol=1e-12)
    np.testing.assert_allclose(frames.quat_align_sign(frames.quat_enu_from_nwu(q_nwu), q_enu), q_enu, atol=1e-12)


def test_quaternion_sign_handling():
    q = frames.quat_from_axis_angle([1, 2, 3], 0.4)
    assert frames.angle_between_quats(q, -q) == pytest.approx(0.0, abs=1e-7)
    np.testing.assert_allclose(frames.quat_canonical(-q), q)
    np.testing.assert_allclose(frames.quat_align_sign(-q, q), q)
    pure = np.array([0.0, -0.6, 0.8, 0.0])
    np.testing.assert_allclose(frames.quat_canonical(pure), [0, 0.6, -0.8, 0])
    series = np.array([q, -q, q, -q])
    np.testing.assert_allclose(frames.quat_continuous(series), np.tile(q, (4, 1)))


def test_quat_normalize_rejects_zero():
    with pytest.raises(ValueError, match="zero quaternion"):
        frames.quat_normalize([0, 0, 0, 0])


def test_wrap_angle():
    np.testing.assert_allclose(frames.wrap_angle([3 * np.pi / 2, -3 * np.pi / 2, 0.1]), [-np.pi / 2, np.pi / 2, 0.1])


@settings(max_examples=200, deadline=None)
@given(angle, pitch_angle, angle)
def test_property_euler_round_trip(yaw, pitch, roll):
    q = frames.euler_zyx_to_quat(yaw, pitch, roll)
    np.testing.assert_allclose(np.linalg.norm(q), 1.0, atol=1e-12)
    back = frames.quat_to_euler_zyx(q)
    again = frames.euler_zyx_to_quat(*back)
    assert frames.angle_between_quats(q, again) < 1e-7


@settings(max_examples=200, deadline=None)
@given(unit_quat, unit_quat)
def test_property_quaternion_product_is_matrix_product(p, q):
    product = frames.quat_to_matrix(frames.quat_multiply(p, q))
    np.testing.assert_allclose(product, frames.quat_to_matrix(p) @ frames.quat_to_matrix(q), atol=1e-12)
    identity = frames.quat_multiply(q, frames.quat_conjugate(q))
    np.testing.assert_allclose(identity, [1, 0, 0, 0], atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(unit_quat)
def test_property_scipy_round_trip_and_enu_round_trip(q):
    back = frames.quat_from_rotation(frames.as_rotation(q))
    np.testing.assert_allclose(back, frames.quat_canonical(q), atol=1e-12)
    round_trip = frames.quat_enu_from_nwu(frames.quat_nwu_from_enu(q))
    np.testing.assert_allclose(round_trip, q, atol=1e-12)
