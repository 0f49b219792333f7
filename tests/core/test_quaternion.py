import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from skinlab import quaternion as Q
from strategies import angles, axes, quaternions, random_unit_quaternions, unit_quaternions, vectors


def rodrigues(v, axis, angle):
    """Independent check: Rodrigues' rotation formula."""
    k = axis / np.linalg.norm(axis)
    return v * np.cos(angle) + np.cross(k, v) * np.sin(angle) + k * np.dot(k, v) * (1 - np.cos(angle))


def test_basis_rules():
    one, i, j, k = np.eye(4)
    assert np.array_equal(Q.multiply(i, j), k)
    assert np.array_equal(Q.multiply(j, i), -k)
    assert np.array_equal(Q.multiply(j, k), i)
    assert np.array_equal(Q.multiply(k, j), -i)
    assert np.array_equal(Q.multiply(k, i), j)
    assert np.array_equal(Q.multiply(i, k), -j)
    for unit in (i, j, k):
        assert np.array_equal(Q.multiply(unit, unit), -one)
    assert np.array_equal(Q.identity(), one)


@given(quaternions, quaternions)
def test_component_form_equals_vector_form(p, q):
    np.testing.assert_allclose(Q.multiply(p, q), Q.multiply_vector_form(p, q), atol=1e-9)


@given(quaternions, quaternions)
def test_norm_is_multiplicative(p, q):
    assert np.isclose(Q.norm(Q.multiply(p, q)), Q.norm(p) * Q.norm(q), rtol=1e-9)


@given(quaternions, quaternions)
def test_conjugate_of_product_reverses_order(p, q):
    np.testing.assert_allclose(Q.conjugate(Q.multiply(p, q)), Q.multiply(Q.conjugate(q), Q.conjugate(p)), atol=1e-9)


@given(unit_quaternions, vectors)
def test_rotate_equals_matrix(q, v):
    np.testing.assert_allclose(Q.rotate(v, q), Q.to_matrix(q) @ v, atol=1e-9)


@given(unit_quaternions, vectors)
def test_q_and_minus_q_rotate_alike(q, v):
    np.testing.assert_allclose(Q.rotate(v, q), Q.rotate(v, -q), atol=1e-9)


@given(axes, angles, vectors)
def test_axis_angle_rotation_matches_rodrigues(axis, angle, v):
    np.testing.assert_allclose(Q.rotate(v, Q.from_axis_angle(axis, angle)), rodrigues(v, axis, angle), atol=1e-8)


@given(axes, st.floats(min_value=1e-3, max_value=np.pi - 1e-3))
def test_axis_angle_round_trip(axis, angle):
    back_axis, back_angle = Q.to_axis_angle(Q.from_axis_angle(axis, angle))
    assert np.isclose(back_angle, angle, atol=1e-9)
    np.testing.assert_allclose(back_axis, axis / np.linalg.norm(axis), atol=1e-9)


def test_axis_angle_is_two_arccos_s():
    q = Q.from_axis_angle([1.0, 2.0, 3.0], 2.5)
    assert np.isclose(Q.to_axis_angle(q)[1], 2 * np.arccos(q[0]))
    axis, angle = Q.to_axis_angle(Q.identity())
    assert angle == 0.0
    np.testing.assert_array_equal(axis, [0.0, 1.0, 0.0])


@given(unit_quaternions)
def test_matrix_round_trip_up_to_sign(q):
    back = Q.from_matrix(Q.to_matrix(q))
    assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-9
    assert back[0] >= 0


def test_matrix_is_proper_rotation():
    R = Q.to_matrix(random_unit_quaternions(np.random.default_rng(1), 50))
    np.testing.assert_allclose(np.swapaxes(R, 1, 2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


def test_from_matrix_rejects_non_rotations():
    with pytest.raises(ValueError, match="R: not a rotation"):
        Q.from_matrix(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="R: not a rotation"):
        Q.from_matrix(2 * np.eye(3))
    with pytest.raises(ValueError, match=r"R: expected shape \(\.\.\., 3, 3\)"):
        Q.from_matrix(np.eye(4))


def test_broadcasting_over_leading_axes():
    rng = np.random.default_rng(2)
    p = random_unit_quaternions(rng, 12).reshape(3, 4, 4)
    q = random_unit_quaternions(rng, 4)
    out = Q.multiply(p, q)
    assert out.shape == (3, 4, 4)
    np.testing.assert_allclose(out[2, 1], Q.multiply(p[2, 1], q[1]))
    v = rng.normal(size=(5, 1, 3))
    assert Q.rotate(v, q).shape == (5, 4, 3)
    assert Q.from_axis_angle([0, 0, 1], np.linspace(0, 1, 7)).shape == (7, 4)
    assert Q.from_axis_angle(rng.normal(size=(7, 3)), 0.5).shape == (7, 4)


@given(unit_quaternions, unit_quaternions)
def test_slerp_endpoints_and_shortest_path(q0, q1):
    np.testing.assert_allclose(Q.slerp(q0, q1, 0.0), q0, atol=1e-9)
    end = Q.slerp(q0, q1, 1.0)
    assert min(np.abs(end - q1).max(), np.abs(end + q1).max()) < 1e-9
    middle = Q.slerp(q0, q1, 0.5)
    assert np.dot(middle, q0) >= np.cos(np.pi / 4) - 1e-9


def test_slerp_has_constant_angular_speed():
    q0 = Q.from_axis_angle([0, 0, 1], 0.2)
    q1 = Q.from_axis_angle([1, 1, 0], 2.5)
    path = Q.slerp(q0, q1, np.linspace(0, 1, 11))
    steps = 2 * np.arccos(np.clip(np.abs(np.sum(path[1:] * path[:-1], axis=1)), -1, 1))
    np.testing.assert_allclose(steps, steps[0], rtol=1e-9)
    nsteps = Q.nlerp(q0, q1, np.linspace(0, 1, 11))
    nl = 2 * np.arccos(np.clip(np.abs(np.sum(nsteps[1:] * nsteps[:-1], axis=1)), -1, 1))
    assert nl.max() / nl.min() > 1.05


def test_slerp_takes_the_short_way_round():
    q0 = Q.from_axis_angle([0, 0, 1], 0.1)
    q1 = -Q.from_axis_angle([0, 0, 1], 0.3)
    _, angle = Q.to_axis_angle(Q.slerp(q0, q1, 0.5))
    assert np.isclose(angle, 0.2)
    _, angle = Q.to_axis_angle(Q.nlerp(q0, q1, 0.5))
    assert np.isclose(angle, 0.2)


def test_slerp_nearly_equal_rotations_are_finite():
    q = Q.from_axis_angle([0, 1, 0], 1.0)
    out = Q.slerp(q, q + 1e-12, np.array([0.0, 0.3, 1.0]))
    assert np.all(np.isfinite(out))
    np.testing.assert_allclose(out, np.broadcast_to(q, (3, 4)), atol=1e-9)


@given(quaternions)
def test_xyzw_round_trip(q):
    xyzw = Q.to_xyzw(q)
    assert xyzw[3] == q[0]
    np.testing.assert_array_equal(xyzw[:3], q[1:])
    np.testing.assert_array_equal(Q.from_xyzw(xyzw), q)


def test_from_two_vectors():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(2, 20, 3))
    q = Q.from_two_vectors(a, b)
    np.testing.assert_allclose(
        Q.rotate(a / np.linalg.norm(a, axis=1, keepdims=True), q),
        b / np.linalg.norm(b, axis=1, keepdims=True),
        atol=1e-12,
    )
    flipped = Q.from_two_vectors([0, 1, 0], [0, -1, 0])
    np.testing.assert_allclose(Q.rotate([0, 1, 0], flipped), [0, -1, 0], atol=1e-12)


def test_rotation_normalizes_drifted_input():
    q = Q.from_axis_angle([0, 0, 1], np.pi / 2)
    np.testing.assert_allclose(Q.rotate([1, 0, 0], 3 * q), [0, 1, 0], atol=1e-12)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: Q.normalize([0, 0, 0, 0]), "q: zero quaternion"),
        (lambda: Q.rotate([1, 0, 0], [0, 0, 0, 0]), "q: zero quaternion"),
        (lambda: Q.multiply([1, 0, 0], [1, 0, 0, 0]), r"p: expected shape \(\.\.\., 4\)"),
        (lambda: Q.rotate([1, 0], [1, 0, 0, 0]), r"v: expected shape \(\.\.\., 3\)"),
        (lambda: Q.to_matrix([np.nan, 0, 0, 1]), "q: contains NaN"),
        (lambda: Q.from_axis_angle([0, 0, 0], 1.0), "axis: zero-length"),
        (lambda: Q.slerp([1, 0, 0, 0], [0, 0, 0, 0], 0.5), "q1: zero quaternion"),
        (lambda: Q.slerp([1, 0, 0, 0], [1, 0, 0, 0], np.inf), "t: contains NaN or infinite"),
    ],
)
def test_bad_input_names_the_argument(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_non_numeric_input_is_a_type_error():
    with pytest.raises(TypeError, match="q: expected an array of numbers"):
        Q.conjugate("not a quaternion")


def _axis_matrix(axis, angle):
    """Independent check: the textbook matrix of a right-handed rotation about x, y or z."""
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


@given(angles, angles, angles)
def test_from_euler_is_yaw_pitch_roll_about_y_x_z(yaw, pitch, roll):
    expected = _axis_matrix(1, yaw) @ _axis_matrix(0, pitch) @ _axis_matrix(2, roll)
    np.testing.assert_allclose(Q.to_matrix(Q.from_euler(yaw, pitch, roll)), expected, atol=1e-12)


@given(unit_quaternions)
def test_to_euler_round_trips_every_rotation(q):
    yaw, pitch, roll = Q.to_euler(q)
    assert -np.pi / 2 <= pitch <= np.pi / 2
    back = Q.from_euler(yaw, pitch, roll)
    np.testing.assert_allclose(Q.to_matrix(back), Q.to_matrix(q), atol=1e-6)


def test_gimbal_lock_yaw_and_roll_turn_about_one_axis():
    locked = Q.from_euler(0.7, np.pi / 2, 0.0)
    np.testing.assert_allclose(Q.to_matrix(Q.from_euler(0.3, np.pi / 2, -0.4)), Q.to_matrix(locked), atol=1e-12)
    free = Q.from_euler(0.3, np.pi / 3, -0.4)
    assert not np.allclose(Q.to_matrix(free), Q.to_matrix(Q.from_euler(0.7, np.pi / 3, 0.0)), atol=1e-3)
    yaw, pitch, roll = Q.to_euler(Q.from_euler(0.3, np.pi / 2, 0.4))
    assert roll == 0.0
    assert np.isclose(pitch, np.pi / 2)
    assert np.isclose(yaw, 0.3 - 0.4)  # at pitch +90° only yaw - roll is determined


def test_euler_angles_broadcast_and_are_validated():
    q = Q.from_euler(np.zeros(5), 0.1, [0.0, 1.0, 2.0, 3.0, 4.0])
    assert q.shape == (5, 4)
    assert Q.to_euler(q).shape == (5, 3)
    with pytest.raises((TypeError, ValueError), match="pitch"):
        Q.from_euler(0.0, "up", 0.0)
