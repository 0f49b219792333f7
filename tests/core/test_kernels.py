"""The unchecked kernels against independent computations: the checked quaternion module's
component forms, numpy's cross product, scipy's rotations and polar decomposition, loops."""

import numpy as np
import pytest
from scipy.linalg import polar as scipy_polar
from scipy.spatial.transform import Rotation

from skinlab import quaternion as Q
from skinlab.core import _kernels as kernels
from skinlab.core.dual_quaternion import dual_quaternion_from_rotation_translation
from strategies import random_unit_quaternions


def scipy_matrices(q):
    """Rotation matrices of w-first quaternions by scipy (which stores them scalar last)."""
    return Rotation.from_quat(Q.to_xyzw(q)).as_matrix()


def test_the_left_matrix_product_is_the_hamilton_product():
    rng = np.random.default_rng(21)
    p, q = rng.normal(size=(2, 50, 4))
    np.testing.assert_allclose(kernels.multiply(p, q), Q.multiply_vector_form(p, q), atol=1e-12)
    one, i, j, k = np.eye(4)
    np.testing.assert_array_equal(kernels.multiply(np.array([i, j, k]), np.array([j, k, i])), [k, i, j])
    np.testing.assert_array_equal(kernels.LEFT[0].reshape(4, 4), np.eye(4))


def test_conjugate_and_normalize_rows():
    rng = np.random.default_rng(22)
    q = rng.normal(size=(30, 4))
    np.testing.assert_array_equal(kernels.conjugate(q), np.column_stack([q[:, 0], -q[:, 1:]]))
    unit = kernels.normalize(q)
    np.testing.assert_allclose(unit * np.linalg.norm(q, axis=1)[:, None], q, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(unit, axis=1), 1.0, atol=1e-15)


def test_cross_is_numpys_cross_bit_for_bit():
    rng = np.random.default_rng(3)
    for a_shape, b_shape in [((3,), (3,)), ((43, 3), (43, 3)), ((5, 1, 3), (4, 3)), ((100_000, 3), (1, 3))]:
        a, b = rng.normal(size=a_shape), rng.normal(size=b_shape)
        np.testing.assert_array_equal(kernels.cross(a, b), np.cross(a, b))


@pytest.mark.parametrize("count", [1, 24, kernels.FEW, kernels.FEW + 1, 1000])
def test_both_forms_of_the_rotation_matrix_are_scipys(count):
    # up to FEW quaternions the matrix is a product of outer products; beyond, entry by entry
    rng = np.random.default_rng(count)
    q = random_unit_quaternions(rng, count)
    np.testing.assert_allclose(kernels.to_matrix(q), scipy_matrices(q), atol=1e-14)
    np.testing.assert_allclose(kernels.to_matrix(q[:, None])[:, 0], scipy_matrices(q), atol=1e-14)  # (m, 1, 4)


def test_rotate_is_the_quaternion_sandwich():
    rng = np.random.default_rng(24)
    q = random_unit_quaternions(rng, 40)
    v = rng.normal(size=(40, 3))
    sandwich = Q.multiply(Q.multiply(q, np.column_stack([np.zeros(40), v])), Q.conjugate(q))  # q (0, v) q*
    np.testing.assert_allclose(kernels.rotate(v, q), sandwich[:, 1:], atol=1e-12)
    np.testing.assert_allclose(kernels.rotate(v[:, None], q[0])[:, 0], (scipy_matrices(q[:1])[0] @ v.T).T, atol=1e-12)


def test_the_rotated_y_axis_is_the_rotation_matrix_second_column():
    q = random_unit_quaternions(np.random.default_rng(25), 50)
    np.testing.assert_allclose(kernels.rotate_y(q), scipy_matrices(q)[:, :, 1], atol=1e-12)


def test_from_matrix_inverts_scipys_matrices_with_a_non_negative_scalar():
    rng = np.random.default_rng(26)
    q = random_unit_quaternions(rng, 200)
    q[:4] = np.eye(4)  # the identity and half turns about x, y and z: each pivot of Shepperd's method
    got = kernels.from_matrix(scipy_matrices(q))
    expected = np.where(q[:, :1] < 0, -q, q)
    np.testing.assert_allclose(got, expected, atol=1e-12)
    assert np.all(got[:, 0] >= 0)


def test_the_shortest_arc_from_the_y_axis_is_from_two_vectors():
    rng = np.random.default_rng(23)
    b = rng.normal(size=(50, 3))
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    b[0] = (0.0, -1.0, 0.0)  # opposite the y axis: half a turn
    b[1] = (0.0, 1.0, 0.0)  # along it: no turn
    q = kernels.from_y_axis(b)
    np.testing.assert_allclose(Q.rotate([0.0, 1.0, 0.0], q), b, atol=1e-12)
    np.testing.assert_allclose(q, Q.from_two_vectors([0.0, 1.0, 0.0], b * 3.0), atol=1e-12)
    np.testing.assert_array_equal(q[1], [1.0, 0.0, 0.0, 0.0])


def test_polar_is_scipys_right_polar_decomposition():
    rng = np.random.default_rng(27)
    linear = scipy_matrices(random_unit_quaternions(rng, 20)) @ (np.eye(3) + 0.3 * rng.normal(size=(20, 3, 3)))
    linear[np.linalg.det(linear) < 0] *= -1.0  # positive determinants, as the kernel requires
    rotation, stretch, sigma = kernels.polar(linear)
    for L, R, U, s in zip(linear, rotation, stretch, sigma):
        expected_R, expected_U = scipy_polar(L, side="right")
        np.testing.assert_allclose(R, expected_R, atol=1e-12)
        np.testing.assert_allclose(U, expected_U, atol=1e-12)
        np.testing.assert_allclose(np.sort(s), np.linalg.eigvalsh(expected_U), atol=1e-12)


def test_unit_rows_normalizes_and_falls_back_to_up_for_zero_rows():
    rng = np.random.default_rng(28)
    v = rng.normal(size=(10, 3))
    v[3] = 0.0
    unit = kernels.unit_rows(v)
    others = np.arange(10) != 3
    np.testing.assert_allclose(unit[others], v[others] / np.linalg.norm(v[others], axis=1)[:, None], atol=1e-15)
    np.testing.assert_array_equal(unit[3], [0.0, 1.0, 0.0])
    assert np.all(v[3] == 0.0)  # the input is left alone


def test_dual_translation_recovers_the_translation_of_a_rigid_motion():
    rng = np.random.default_rng(29)
    r, t = random_unit_quaternions(rng, 30), rng.normal(size=(30, 3))
    np.testing.assert_allclose(kernels.dual_translation(dual_quaternion_from_rotation_translation(r, t)), t, atol=1e-12)


def test_blend_dual_flips_each_influence_into_the_first_ones_hemisphere():
    rng = np.random.default_rng(30)
    bones = dual_quaternion_from_rotation_translation(random_unit_quaternions(rng, 6), rng.normal(size=(6, 3)))
    indices = rng.integers(0, 6, size=(40, 3))
    weights = rng.uniform(0.0, 1.0, size=(40, 3))
    expected = np.zeros((40, 8))
    for n in range(40):  # one vertex at a time, the sign written out
        first = bones[indices[n, 0], :4]
        for i in range(3):
            dq = bones[indices[n, i]]
            expected[n] += weights[n, i] * (dq if np.dot(dq[:4], first) >= 0 else -dq)
    np.testing.assert_allclose(kernels.blend_dual(bones, indices, weights), expected, atol=1e-12)
