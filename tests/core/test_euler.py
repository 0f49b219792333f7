"""Euler angles in every order, once in the core (quaternion.from_euler_angles / to_euler_angles)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from skinlab.core import quaternion as Q
from skinlab.formats import bvh
from strategies import unit_quaternions

TAIT_BRYAN = ("XYZ", "YZX", "ZXY", "XZY", "ZYX", "YXZ")
PROPER = ("XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ")
ORDERS = TAIT_BRYAN + PROPER

angle = st.floats(min_value=-3.1, max_value=3.1, allow_nan=False)


def _axis_matrix(letter, a):
    """Independent check: the textbook right-handed rotation matrix about x, y or z."""
    c, s = np.cos(a), np.sin(a)
    return {
        "X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[letter]


def _matrix(order, angles):
    matrix = np.eye(3)
    for letter, a in zip(order, angles):
        matrix = matrix @ _axis_matrix(letter, a)
    return matrix


@pytest.mark.parametrize("order", ORDERS)
@given(a=angle, b=angle, c=angle)
def test_angles_compose_as_the_product_of_axis_matrices_in_the_order_named(order, a, b, c):
    q = Q.from_euler_angles([a, b, c], order)
    assert np.isclose(np.linalg.norm(q), 1.0)
    np.testing.assert_allclose(Q.to_matrix(q), _matrix(order, (a, b, c)), atol=1e-12)


@pytest.mark.parametrize("order", ORDERS)
@given(q=unit_quaternions)
def test_every_rotation_comes_back_from_its_angles_within_their_ranges(order, q):
    first, middle, last = Q.to_euler_angles(q, order)
    assert -np.pi <= first <= np.pi and -np.pi <= last <= np.pi
    if order in TAIT_BRYAN:
        assert -np.pi / 2 <= middle <= np.pi / 2
    else:
        assert 0.0 <= middle <= np.pi
    np.testing.assert_allclose(_matrix(order, (first, middle, last)), Q.to_matrix(q), atol=1e-6)


@pytest.mark.parametrize("order", ORDERS)
def test_angles_inside_the_ranges_are_read_back_as_they_were(order):
    rng = np.random.default_rng(11)
    angles = rng.uniform(-3.0, 3.0, size=(200, 3))
    angles[:, 1] = rng.uniform(-1.5, 1.5, 200) if order in TAIT_BRYAN else rng.uniform(0.05, 3.09, 200)
    np.testing.assert_allclose(Q.to_euler_angles(Q.from_euler_angles(angles, order), order), angles, atol=1e-9)


@pytest.mark.parametrize("order", ORDERS)
def test_at_gimbal_lock_the_last_angle_is_zero_and_the_rotation_is_kept(order):
    middle = np.pi / 2 if order in TAIT_BRYAN else 0.0
    for b in (middle, -middle if order in TAIT_BRYAN else np.pi):
        q = Q.from_euler_angles([0.3, b, 0.4], order)
        first, got_middle, last = Q.to_euler_angles(q, order)
        assert last == 0.0 and np.isclose(got_middle, b)
        np.testing.assert_allclose(_matrix(order, (first, got_middle, last)), Q.to_matrix(q), atol=1e-9)


@pytest.mark.parametrize("order", ["X", "Y", "Z", "XY", "YX", "ZX", "XZ", "YZ", "ZY"])
def test_one_or_two_axes_compose_like_their_matrices_and_broadcast(order):
    angles = np.random.default_rng(4).uniform(-3.0, 3.0, size=(5, 7, len(order)))
    q = Q.from_euler_angles(angles, order)
    assert q.shape == (5, 7, 4)
    for a, quaternion in zip(angles.reshape(-1, len(order)), q.reshape(-1, 4)):
        np.testing.assert_allclose(Q.to_matrix(quaternion), _matrix(order, a), atol=1e-12)


def test_from_euler_and_to_euler_are_the_yxz_order_and_bvh_uses_the_core():
    rng = np.random.default_rng(2)
    yaw, pitch, roll = rng.uniform(-3, 3, (3, 10))
    np.testing.assert_array_equal(
        Q.from_euler(yaw, pitch, roll), Q.from_euler_angles(np.stack([yaw, pitch, roll], -1), "YXZ")
    )
    q = Q.from_euler(yaw, pitch, roll)
    np.testing.assert_array_equal(Q.to_euler(q), Q.to_euler_angles(q, "YXZ"))
    assert bvh.euler_to_quaternion is Q.from_euler_angles and bvh.quaternion_to_euler is Q.to_euler_angles


@pytest.mark.parametrize("order", ["", "XX", "XYY", "XYZX", "xyz", "XXY", "ABC"])
def test_an_order_that_names_no_rotation_is_a_value_error(order):
    with pytest.raises(ValueError, match="order: expected"):
        Q.from_euler_angles(np.zeros(max(len(order), 1)), order)


def test_inverse_needs_three_axes_and_angles_match_the_order():
    with pytest.raises(ValueError, match="order: expected three letters"):
        Q.to_euler_angles([1.0, 0.0, 0.0, 0.0], "XY")
    with pytest.raises(ValueError, match=r"angles: expected shape \(\.\.\., 3\)"):
        Q.from_euler_angles([0.1, 0.2], "ZXY")
    with pytest.raises(TypeError, match="order: expected a string"):
        Q.from_euler_angles([0.1, 0.2, 0.3], ["Z", "X", "Y"])
