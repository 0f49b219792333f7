"""Weighted averages of several rotations (skinlab.core.motion.averaging) against scipy and the geodesic mean."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from skinlab import quaternion as Q
from skinlab.core.motion import averaging
from skinlab.core.motion.curves import log
from skinlab.core.testing import assert_quaternions_equal, random_unit_quaternions


def _cluster(seed, m=5, n=4, spread=0.5):
    """``m`` rotations per track within ``spread`` rad of a random centre, with random signs."""
    rng = np.random.default_rng(seed)
    centre = random_unit_quaternions(rng, n)
    offsets = Q.from_axis_angle(rng.normal(size=(m, n, 3)), rng.uniform(0.0, spread, (m, n)))
    q = Q.multiply(offsets, centre[None])
    return q * rng.choice([-1.0, 1.0], size=(m, n, 1)), rng.uniform(0.1, 1.0, (m, n))


def test_markley_average_is_scipys_weighted_mean():
    q, w = _cluster(0)
    found = averaging.average(q, w, "markley")
    for b in range(q.shape[1]):
        expected = Rotation.from_quat(Q.to_xyzw(q[:, b]).copy()).mean(weights=w[:, b].copy()).as_quat()
        assert_quaternions_equal(found[b], Q.from_xyzw(expected), atol=1e-10)


def test_power_iteration_reaches_markleys_eigenvector():
    q, w = _cluster(1)
    assert_quaternions_equal(averaging.average(q, w, "power", steps=30), averaging.average(q, w, "markley"), atol=1e-10)
    # the mixer's few steps: within a microradian for rotations half a radian apart
    error = averaging.average(q, w, "power") - averaging.average(q, w, "markley")
    assert np.max(np.abs(error)) < 1e-6


def test_the_average_ignores_signs_and_per_component_lerp_does_not():
    q, w = _cluster(2)
    flipped = q * np.where(np.arange(q.shape[0]) % 2 == 0, 1.0, -1.0)[:, None, None]
    for method in averaging.AVERAGE_METHODS:
        assert_quaternions_equal(averaging.average(flipped, w, method), averaging.average(q, w, method), atol=1e-10)
    lerp = Q.normalize(np.einsum("mn,mni->ni", w, flipped))
    assert np.max(np.abs(np.abs(np.sum(lerp * averaging.average(q, w), axis=-1)) - 1.0)) > 1e-3


def test_two_rotations_of_equal_weight_average_to_the_slerp_midpoint():
    rng = np.random.default_rng(3)
    a, b = random_unit_quaternions(rng, 6), random_unit_quaternions(rng, 6)
    for method in averaging.AVERAGE_METHODS:
        assert_quaternions_equal(averaging.average(np.stack([a, b]), None, method), Q.slerp(a, b, 0.5), atol=1e-10)


def test_errors_against_the_geodesic_mean_are_small_and_grow_with_the_spread():
    errors = {}
    for spread in (0.2, 0.8):
        q, w = _cluster(4, m=6, n=50, spread=spread)
        assert np.max(averaging.average_error(q, w, "geodesic")) < 1e-12
        errors[spread] = {m: averaging.average_error(q, w, m).max() for m in ("markley", "normalized")}
    assert errors[0.2]["markley"] < 1e-3 and errors[0.8]["markley"] < 2e-2
    assert errors[0.8]["markley"] > errors[0.2]["markley"]
    geodesic = averaging.average(*_cluster(4, m=6, n=50, spread=0.8), method="geodesic")
    q, w = _cluster(4, m=6, n=50, spread=0.8)
    # the Karcher mean's condition: the weighted logs of the rotations relative to it sum to zero
    relative = Q.multiply(Q.conjugate(geodesic)[None], q)
    relative[relative[..., 0] < 0] *= -1.0
    np.testing.assert_allclose(np.einsum("mn,mni->ni", w / w.sum(0), log(relative)), 0.0, atol=1e-12)


def test_weights_are_checked():
    q, _ = _cluster(5)
    with pytest.raises(ValueError, match="weights"):
        averaging.average(q, -np.ones(q.shape[0]))
    with pytest.raises(ValueError, match="weights"):
        averaging.average(q, np.zeros(q.shape[0]))
    with pytest.raises(ValueError, match="method"):
        averaging.average(q, method="lerp")
