"""skinlab.core.testing: the shipped random cases and the quaternion comparison."""

import numpy as np
import pytest

from skinlab.core.testing import assert_quaternions_equal, random_skeleton, random_unit_quaternions


def test_random_unit_quaternions_are_unit_and_seeded():
    q = random_unit_quaternions(np.random.default_rng(5), 1000)
    assert q.shape == (1000, 4)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    np.testing.assert_array_equal(q, random_unit_quaternions(np.random.default_rng(5), 1000))
    assert random_unit_quaternions(np.random.default_rng(5), 0).shape == (0, 4)


def test_random_unit_quaternions_are_uniform_on_the_sphere():
    q = random_unit_quaternions(np.random.default_rng(8), 40000)
    # Uniform on S3: every component has mean 0 and mean square 1/4; the rotation angle
    # 2 arccos|w| has density (1 - cos a) / pi on [0, pi], so P(a < pi/2) = (pi/2 - 1) / pi.
    np.testing.assert_allclose(q.mean(axis=0), 0.0, atol=0.01)
    np.testing.assert_allclose((q * q).mean(axis=0), 0.25, atol=0.01)
    angles = 2.0 * np.arccos(np.clip(np.abs(q[:, 0]), 0.0, 1.0))
    assert abs(np.mean(angles < np.pi / 2) - (np.pi / 2 - 1) / np.pi) < 0.01


@pytest.mark.parametrize("n_bones", [1, 2, 7, 30])
def test_random_skeleton_is_a_seeded_tree(n_bones):
    skeleton = random_skeleton(np.random.default_rng(n_bones), n_bones, lengths=(0.5, 1.5), prefix="b")
    assert skeleton.names == tuple(f"b{i}" for i in range(n_bones))
    assert skeleton.parents[0] == -1 and all(0 <= p < i for i, p in enumerate(skeleton.parents) if i)
    assert np.all((skeleton.lengths >= 0.5) & (skeleton.lengths < 1.5))
    np.testing.assert_allclose(np.linalg.norm(skeleton.rotations, axis=1), 1.0)
    again = random_skeleton(np.random.default_rng(n_bones), n_bones, lengths=(0.5, 1.5), prefix="b")
    np.testing.assert_array_equal(again.rotations, skeleton.rotations)
    np.testing.assert_array_equal(again.root_position, skeleton.root_position)


def test_random_skeleton_of_many_bones_has_branches():
    parents = random_skeleton(np.random.default_rng(0), 40).parents
    assert len(set(parents)) < len(parents) - 5


@pytest.mark.parametrize(
    ("call", "error", "message"),
    [
        (lambda: random_skeleton(np.random.default_rng(0), 0), ValueError, "n_bones: expected at least 1"),
        (lambda: random_skeleton(np.random.default_rng(0), 2.0), TypeError, "n_bones: expected an integer"),
        (lambda: random_skeleton(0, 3), TypeError, r"rng: expected Generator \(numpy.random.default_rng"),
        (lambda: random_skeleton(np.random.default_rng(0), 3, lengths=(1.0, 0.5)), ValueError, "lengths"),
        (lambda: random_skeleton(np.random.default_rng(0), 3, lengths=(0.0, 0.5)), ValueError, "lengths"),
        (lambda: random_skeleton(np.random.default_rng(0), 3, lengths=(0.5,)), ValueError, "lengths"),
        (lambda: random_unit_quaternions(np.random.default_rng(0), -1), ValueError, "n: expected at least 0"),
    ],
)
def test_bad_arguments(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_quaternions_equal_up_to_sign():
    q = random_unit_quaternions(np.random.default_rng(3), 6)
    signs = np.array([1, -1, 1, -1, -1, 1])[:, None]
    assert_quaternions_equal(q * signs, q)
    assert_quaternions_equal(q + 1e-11, q)
    with pytest.raises(AssertionError, match=r"3 of 6 quaternions differ by more than 1e-10; first at index \(1,\)"):
        assert_quaternions_equal(q * signs, q, up_to_sign=False)


def test_quaternions_that_differ_are_named():
    q = random_unit_quaternions(np.random.default_rng(4), 12).reshape(3, 4, 4)
    other = q.copy()
    other[2, 1, 3] += 1e-6
    with pytest.raises(
        AssertionError, match=r"1 of 12 quaternions differ \(up to sign\) by more than 1e-07; first at index \(2, 1\)"
    ):
        assert_quaternions_equal(other, q, atol=1e-7)
    assert_quaternions_equal(other, q, atol=1e-6 + 1e-12)
    with pytest.raises(AssertionError):
        assert_quaternions_equal(-other, q, atol=1e-7)


def test_comparison_checks_shapes():
    with pytest.raises(ValueError, match="expected: shape"):
        assert_quaternions_equal(np.zeros((2, 4)), np.zeros((3, 4)))
    with pytest.raises(ValueError, match=r"actual: expected shape \(\.\.\., 4\)"):
        assert_quaternions_equal(np.zeros(3), np.zeros(3))
