"""quaternion.normalize for every finite input, and the scipy Rotation bridge (scalar last)."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from skinlab import quaternion as Q

finite = st.floats(allow_nan=False, allow_infinity=False, allow_subnormal=True)
any_finite = arrays(np.float64, 4, elements=finite).filter(lambda q: np.any(q != 0.0))


def _exact_unit(q):
    """``q / |q|`` from exact rationals: divided by its largest component without rounding, the
    sum of squares lies in [1, 4], so one square root in floats gives the norm (an oracle that
    never overflows or underflows)."""
    exact = [Fraction(float(x)) for x in q]
    largest = max(abs(x) for x in exact)
    scaled = [x / largest for x in exact]
    root = float(sum(x * x for x in scaled)) ** 0.5
    return np.array([float(x) / root for x in scaled])


@given(any_finite)
def test_normalize_gives_the_unit_quaternion_for_any_finite_non_zero_input(q):
    unit = Q.normalize(q)
    assert np.all(np.isfinite(unit))
    np.testing.assert_allclose(np.linalg.norm(unit), 1.0, rtol=1e-12)
    np.testing.assert_allclose(unit, _exact_unit(q), atol=1e-12)


@pytest.mark.parametrize(
    ("q", "expected"),
    [
        ([1e200, 0.0, 0.0, 1e200], [2**-0.5, 0.0, 0.0, 2**-0.5]),
        ([1e308, 1e308, -1e308, 1e308], [0.5, 0.5, -0.5, 0.5]),
        ([5e-324, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]),
        ([0.0, 3e-310, 4e-310, 0.0], [0.0, 0.6, 0.8, 0.0]),
    ],
)
def test_normalize_scales_huge_and_subnormal_quaternions_first(q, expected):
    np.testing.assert_allclose(Q.normalize(q), expected, rtol=1e-9, atol=1e-12)


def test_normalize_refuses_zero_and_returns_unit_input_unchanged():
    with pytest.raises(ValueError, match="rest: zero quaternion has no rotation"):
        Q.normalize([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]], "rest")
    unit = Q.from_axis_angle(np.random.default_rng(3).normal(size=(50, 3)), np.linspace(0, 3, 50))
    np.testing.assert_array_equal(Q.normalize(unit), unit / np.linalg.norm(unit, axis=-1, keepdims=True))


def test_a_huge_key_rotation_is_kept_not_zeroed():
    import skinlab

    skeleton = skinlab.Skeleton()
    skeleton.add_bone("a")
    skeleton.add_bone("b", "a", 1.0, [1e300, 1e300, 0.0, 0.0])
    np.testing.assert_allclose(skeleton.rotations[1], [2**-0.5, 2**-0.5, 0.0, 0.0])
    assert np.all(np.isfinite(skeleton.forward_kinematics().heads))


# --------------------------------------------------------------------------- scipy
scipy_rotation = pytest.importorskip("scipy.spatial.transform").Rotation


def _seeded_rotations(n=64, seed=11):
    rng = np.random.default_rng(seed)
    return Q.normalize(rng.normal(size=(n, 4))), rng.normal(size=(n, 3))


def test_to_scipy_rotates_as_quaternion_rotate():
    q, vectors = _seeded_rotations()
    rotation = Q.to_scipy(q)
    np.testing.assert_allclose(rotation.apply(vectors), Q.rotate(vectors, q), atol=1e-12)
    np.testing.assert_allclose(rotation.as_matrix(), Q.to_matrix(q), atol=1e-12)


def test_from_scipy_is_scalar_first_and_inverts_to_scipy():
    rotation = scipy_rotation.from_rotvec([0.0, 0.0, 0.5])  # 0.5 rad about +z
    np.testing.assert_allclose(Q.from_scipy(rotation), [np.cos(0.25), 0.0, 0.0, np.sin(0.25)], atol=1e-15)
    q, _ = _seeded_rotations(seed=12)
    back = Q.from_scipy(Q.to_scipy(q))
    np.testing.assert_allclose(back, np.where(q[:, :1] < 0, -q, q), atol=1e-12)
    assert back.shape == (64, 4) and Q.from_scipy(Q.to_scipy(q[0])).shape == (4,)


def test_to_scipy_accepts_read_only_arrays():
    q, vectors = _seeded_rotations(seed=13)
    q.flags.writeable = False  # a Pose's orientations are read-only; scipy 1.17 refuses such arrays
    np.testing.assert_allclose(Q.to_scipy(q).apply(vectors), Q.rotate(vectors, q), atol=1e-12)


def test_from_scipy_refuses_other_types():
    with pytest.raises(TypeError, match="rotation: expected a scipy.spatial.transform.Rotation"):
        Q.from_scipy([1.0, 0.0, 0.0, 0.0])


def test_an_animation_keeps_a_huge_key_rotation_instead_of_zeroing_it():
    import skinlab

    skeleton = skinlab.Skeleton()
    skeleton.add_bone("a")
    animation = skinlab.SkeletonAnimation(skeleton.names)
    animation.add_key_rotations(0.0, [[1e300, 1e300, 0.0, 0.0]])
    np.testing.assert_allclose(animation.sample(0.0), [[2**-0.5, 2**-0.5, 0.0, 0.0]])
    keyed = skinlab.SkeletonAnimation(
        skeleton.names, times=[0.0, 1.0], rotations=[[[1e-310, 0, 0, 0]], [[0, 0, 0, 1e300]]]
    )
    np.testing.assert_allclose(keyed.rotations, [[[1.0, 0.0, 0.0, 0.0]], [[0.0, 0.0, 0.0, 1.0]]])
