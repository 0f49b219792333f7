"""Cubic (glTF CUBICSPLINE) rotation tracks never sample NaN: a spline through zero falls back."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import skinlab
from skinlab import quaternion as Q
from skinlab.core.tracks import Track


def _hermite(v0, b0, v1, a1, dt, u):
    """The glTF specification's cubic spline at fraction ``u``, in plain Python floats."""
    u2, u3 = u * u, u * u * u
    return [
        (2 * u3 - 3 * u2 + 1) * p + (u3 - 2 * u2 + u) * dt * b + (-2 * u3 + 3 * u2) * q + (u3 - u2) * dt * a
        for p, b, q, a in zip(v0, b0, v1, a1)
    ]


def _same_rotation(p, q):
    np.testing.assert_allclose(Q.to_matrix(p), Q.to_matrix(q), atol=1e-9)


def test_keys_q_and_minus_q_with_zero_tangents_sample_the_key_rotation_not_nan():
    q = Q.from_axis_angle([0.3, 1.0, 0.2], 0.8)
    zero = np.zeros((2, 4))
    track = Track([0.0, 1.0], [q, -q], "cubic", zero, zero)
    samples = track.sample(np.linspace(0.0, 1.0, 101))  # t = 0.5 is where the spline is exactly 0
    assert np.all(np.isfinite(samples))
    for sample in samples:
        _same_rotation(sample, q)


def test_the_review_file_s_animation_samples_finite_rotations():
    """The reviewer's glTF: output [[0,0,0,0],[0,0,0,1],[0,0,0,0],[0,0,0,0],[0,0,0,-1],[0,0,0,0]] (xyzw)."""
    zero = np.zeros((2, 4))
    values = Q.from_xyzw([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, -1.0]])
    animation = skinlab.SkeletonAnimation.from_tracks(
        ["root", "bone"],
        {"root": Track([0.0], [[1.0, 0.0, 0.0, 0.0]]), "bone": Track([0.0, 1.0], values, "cubic", zero, zero)},
    )
    rotations = animation.sample(0.5)
    np.testing.assert_allclose(np.abs(rotations), [[1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]])


def test_a_spline_that_overflows_samples_finite_unit_rotations():
    huge = np.full((2, 4), 1e308)
    track = Track([0.0, 2.0], [[1e300, 1e300, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]], "cubic", huge, huge)
    samples = track.sample(np.linspace(0.0, 2.0, 21))
    assert np.all(np.isfinite(samples))
    np.testing.assert_allclose(np.linalg.norm(samples, axis=1), 1.0, rtol=1e-12)


components = st.sampled_from([0.0, 1.0, -1.0, 0.5, 1e-300, 1e300, 3e38])
keys = arrays(np.float64, (3, 4), elements=components).filter(lambda v: np.all(np.any(v != 0.0, axis=1)))
tangents = arrays(np.float64, (3, 4), elements=components)


@settings(max_examples=40)
@given(keys, tangents, tangents, st.lists(st.floats(-1.0, 4.0), min_size=1, max_size=8))
def test_any_cubic_rotation_track_samples_unit_quaternions(values, in_tangents, out_tangents, times):
    track = Track([0.0, 1.0, 3.0], values, "cubic", in_tangents, out_tangents)
    samples = track.sample(times)
    assert np.all(np.isfinite(samples))
    np.testing.assert_allclose(np.linalg.norm(samples, axis=1), 1.0, rtol=1e-9)


@settings(max_examples=40)
@given(
    arrays(np.float64, (2, 4), elements=st.floats(-1.0, 1.0)).filter(lambda v: np.all(np.abs(v).max(axis=1) > 0.1)),
    arrays(np.float64, (2, 4), elements=st.floats(-2.0, 2.0)),
    st.floats(0.0, 1.0),
)
def test_a_regular_spline_is_the_specification_s_formula_normalized(values, tangents, u):
    point = np.array(_hermite(values[0], tangents[0], values[1], tangents[1], 2.0, u))
    if np.linalg.norm(point) < 1e-6:  # near zero the direction is rounding (the fallback's case)
        return
    track = Track([1.0, 3.0], values, "cubic", tangents, tangents)
    np.testing.assert_allclose(track.sample(1.0 + 2.0 * u), point / np.linalg.norm(point), atol=1e-9)
