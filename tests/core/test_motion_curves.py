"""Rotation curves beyond slerp (skinlab.core.motion.curves): Hermite against glTF's formula,
squad and Hermite C1 at keys against slerp and against scipy's C2 RotationSpline."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, RotationSpline

from skinlab import quaternion as Q
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.motion import curves
from skinlab.core.testing import assert_quaternions_equal, random_unit_quaternions


def _wobbly_keys(seed=0, n_keys=7, n_bones=3, spread=0.6):
    """Key rotations that wander (each a random turn of up to ``spread`` rad from the last)."""
    rng = np.random.default_rng(seed)
    keys = [random_unit_quaternions(rng, n_bones)]
    for _ in range(n_keys - 1):
        step = Q.from_axis_angle(rng.normal(size=(n_bones, 3)), rng.uniform(0.1, spread, n_bones))
        keys.append(Q.multiply(step, keys[-1]))
    return np.stack(keys)


def _animation(times, keys):
    return SkeletonAnimation([f"b{i}" for i in range(keys.shape[1])], times=times, rotations=keys)


def test_hermite_follows_the_gltf_cubicspline_formula_with_catmull_rom_tangents():
    times = np.array([0.0, 0.4, 1.0, 1.3, 2.0])
    keys = _wobbly_keys(n_keys=5)
    spline = curves.hermite(_animation(times, keys))
    # the spec (glTF 2.0, Appendix C) in matrix form, tangents by Catmull-Rom written out here
    aligned = keys.copy()
    for k in range(1, len(aligned)):
        aligned[k] *= np.where(np.sum(aligned[k] * aligned[k - 1], axis=-1) < 0, -1.0, 1.0)[:, None]
    m = np.empty_like(aligned)
    m[0] = (aligned[1] - aligned[0]) / (times[1] - times[0])
    m[-1] = (aligned[-1] - aligned[-2]) / (times[-1] - times[-2])
    for k in range(1, len(times) - 1):
        m[k] = (aligned[k + 1] - aligned[k - 1]) / (times[k + 1] - times[k - 1])
    basis = np.array([[2, -2, 1, 1], [-3, 3, -2, -1], [0, 0, 1, 0], [1, 0, 0, 0]], dtype=float)
    for t in np.linspace(0.0, 2.0, 23):
        k = min(int(np.searchsorted(times, t, side="right")) - 1, len(times) - 2)
        td = times[k + 1] - times[k]
        s = (t - times[k]) / td
        weights = np.array([s**3, s**2, s, 1.0]) @ basis
        p = weights[0] * aligned[k] + weights[1] * aligned[k + 1] + weights[2] * td * m[k] + weights[3] * td * m[k + 1]
        expected = p / np.linalg.norm(p, axis=-1, keepdims=True)
        assert_quaternions_equal(spline.sample(t, loop=False), expected, atol=1e-12)


def test_squad_goes_through_the_keys_and_its_controls_follow_shoemake():
    times = np.arange(6) * 0.25
    keys = curves.align_hemispheres(_wobbly_keys(seed=1, n_keys=6))
    assert_quaternions_equal(curves.sample_squad(times, keys, times), keys, atol=1e-12)
    s = curves.squad_controls(keys)
    # s_k is where q_k's tangent points: log(q_k^-1 s_k) = -(log(q_k^-1 q_{k+1}) + log(q_k^-1 q_{k-1})) / 4,
    # checked through scipy's rotation vectors (= 2 log)
    for k in range(1, 5):
        inverse = Rotation.from_quat(Q.to_xyzw(keys[k])).inv()
        after = (inverse * Rotation.from_quat(Q.to_xyzw(keys[k + 1]))).as_rotvec()
        before = (inverse * Rotation.from_quat(Q.to_xyzw(keys[k - 1]))).as_rotvec()
        control = (inverse * Rotation.from_quat(Q.to_xyzw(s[k]))).as_rotvec()
        np.testing.assert_allclose(control, -(after + before) / 4.0, atol=1e-12)


def test_log_and_exp_invert_each_other():
    rng = np.random.default_rng(2)
    q = random_unit_quaternions(rng, 50)
    q[q[:, 0] < 0] *= -1.0
    assert_quaternions_equal(curves.exp(curves.log(q)), q, atol=1e-12)
    angle = np.linalg.norm(curves.log(q), axis=-1) * 2.0
    np.testing.assert_allclose(angle, Q.to_axis_angle(q)[1], atol=1e-12)


def _scipy_spline(times, keys):
    """scipy's C2 RotationSpline through one track's keys; copies (scipy 1.17 refuses read-only arrays)."""
    spline = RotationSpline(np.array(times, copy=True), Rotation.from_quat(Q.to_xyzw(keys).copy()))
    return lambda t: Q.from_xyzw(spline(np.array(t, copy=True)).as_quat())[:, None]


def test_hermite_and_squad_are_c1_at_keys_where_slerp_jumps_as_a_c2_spline_shows():
    times = np.arange(8) * 0.2  # evenly spaced: squad's C1 condition
    keys = _wobbly_keys(seed=3, n_keys=8)
    animation = _animation(times, keys)
    spline = curves.hermite(animation)
    slerp = curves.velocity_jumps(lambda t: animation.sample(t, loop=False), times)
    hermite = curves.velocity_jumps(lambda t: spline.sample(t, loop=False), times)
    squad = curves.velocity_jumps(lambda t: curves.sample_squad(times, keys, t), times)
    scipy_c2 = np.stack(
        [curves.velocity_jumps(_scipy_spline(times, keys[:, b]), times)[:, 0] for b in range(keys.shape[1])], axis=1
    )
    # the measure itself: a C2 curve's jump is of the order of h * angular acceleration
    assert scipy_c2.max() < 0.05
    assert slerp.min() > 0.1 and np.median(slerp) > 50 * scipy_c2.max()
    # C1 curves sit with the C2 spline, far below slerp
    assert hermite.max() < 5 * scipy_c2.max() + 0.02 and squad.max() < 5 * scipy_c2.max() + 0.02
    # halving h halves the C1 curves' jump (O(h)), not slerp's
    half = curves.velocity_jumps(lambda t: spline.sample(t, loop=False), times, h=5e-5)
    np.testing.assert_allclose(half, hermite / 2, rtol=0.05, atol=1e-6)
    np.testing.assert_allclose(
        curves.velocity_jumps(lambda t: animation.sample(t, loop=False), times, h=5e-5), slerp, rtol=1e-3
    )


def test_hermite_keeps_a_cubic_track_and_rejects_non_animations():
    times = np.array([0.0, 1.0, 2.0])
    spline = curves.hermite(_animation(times, _wobbly_keys(n_keys=3)))
    again = curves.hermite(spline)
    track, kept = spline.rotation_track("b0"), again.rotation_track("b0")
    assert kept.interpolation == "cubic" and kept.in_tangents is track.in_tangents
    with pytest.raises(TypeError, match="animation"):
        curves.hermite("walk")


def test_angular_velocity_of_a_steady_turn_is_its_rate():
    t = np.linspace(0.0, 1.0, 11)
    q = Q.from_axis_angle([0.0, 1.0, 0.0], 2.0 * t)
    np.testing.assert_allclose(curves.angular_velocity(q, 0.1), np.tile([0.0, 2.0, 0.0], (10, 1)), atol=1e-12)
    np.testing.assert_allclose(curves.angular_velocity(-q, 0.1), np.tile([0.0, 2.0, 0.0], (10, 1)), atol=1e-12)
