"""Morph targets in core: weight tracks sample as glTF's samplers do, skin() morphs before every method.

The expected numbers are the formulas written out here (the cubic Hermite spline of glTF 2.0
Appendix C with tangents scaled by the key interval), not skinlab's code.
"""

import numpy as np
import pytest

import skinlab
from skinlab.core.skinning import METHODS

RNG = np.random.default_rng(7)


def test_a_cubic_weight_track_is_the_specifications_hermite_spline():
    times = np.array([0.0, 0.4, 1.5])
    values, a, b = (RNG.normal(size=(3, 2)) for _ in range(3))  # keys, in- and out-tangents
    track = skinlab.WeightTrack([0, 2], times, values, "cubic", a, b)
    for t in (0.1, 0.4, 0.77, 1.2):
        k = int(np.searchsorted(times, t, side="right")) - 1
        dt = times[k + 1] - times[k]
        s = (t - times[k]) / dt
        expected = (
            (2 * s**3 - 3 * s**2 + 1) * values[k]
            + (s**3 - 2 * s**2 + s) * dt * b[k]
            + (-2 * s**3 + 3 * s**2) * values[k + 1]
            + (s**3 - s**2) * dt * a[k + 1]
        )
        np.testing.assert_allclose(track.sample(t), expected, atol=1e-12)
    np.testing.assert_array_equal(track.sample(-1.0), values[0])  # clamped
    np.testing.assert_array_equal(track.sample(9.0), values[-1])


def test_step_and_linear_weight_tracks():
    step = skinlab.WeightTrack([0], [0.0, 1.0], [[0.2], [0.9]], "step")
    linear = skinlab.WeightTrack([0], [0.0, 1.0], [[0.2], [0.9]])
    assert step.sample(0.999)[0] == 0.2 and step.sample(1.0)[0] == 0.9
    assert linear.sample(0.25)[0] == pytest.approx(0.2 + 0.25 * 0.7)


def test_four_targets_are_not_taken_for_a_quaternion():
    """Tracks of width 4 are rotations elsewhere; four weights interpolate linearly, unnormalized."""
    track = skinlab.WeightTrack([0, 1, 2, 3], [0.0, 1.0], [[0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0]])
    np.testing.assert_allclose(track.sample(0.5), [0.5] * 4)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (lambda: skinlab.WeightTrack([0], [0.0, 1.0], [[0.0]]), r"values: expected shape \(2, 1\)"),
        (lambda: skinlab.WeightTrack([0], [1.0, 0.5], [[0.0], [1.0]]), "times: unsorted key times"),
        (lambda: skinlab.WeightTrack([0], [0.0], [[0.0]], "cubic"), "in_tangents: needed for 'cubic'"),
        (lambda: skinlab.WeightTrack([0], [0.0], [[0.0]], "slerp"), "interpolation: expected one of"),
        (lambda: skinlab.MorphTargets(np.zeros((0, 3, 3))), r"positions: expected shape \(T, V, 3\)"),
        (lambda: skinlab.MorphTargets(np.zeros((2, 3, 3)), names=("a",)), "names: expected 2 strings"),
        (lambda: skinlab.MorphTargets(np.full((1, 3, 3), np.nan)), "positions: contains NaN"),
        (
            lambda: skinlab.MorphTargets(
                np.zeros((1, 3, 3)), animations={"x": (skinlab.WeightTrack([1], [0.0], [[0.0]]),)}
            ),
            r"animations\['x'\]: expected WeightTracks of targets 0..0",
        ),
    ],
)
def test_bad_morph_data_names_the_argument(build, message):
    with pytest.raises(ValueError, match=message):
        build()


@pytest.fixture(scope="module")
def bound():
    mesh, skeleton = skinlab.models.tube()
    binding = skinlab.bind(mesh, skeleton)
    targets = skinlab.MorphTargets(
        RNG.normal(size=(2, mesh.n_vertices, 3)) * 0.05, RNG.normal(size=(2, mesh.n_vertices, 3)) * 0.3
    )
    posed = skeleton.copy()
    posed.set_rotation(skeleton.names[1], skinlab.quaternion.from_axis_angle([1, 0, 0], 0.7))
    return mesh, skeleton, binding, targets, posed.forward_kinematics()


@pytest.mark.parametrize("method", list(METHODS))
def test_skin_morphs_the_rest_mesh_before_every_method(bound, method):
    """skin(morph_targets=) equals skinning a binding of the morphed mesh with the same weights."""
    mesh, skeleton, binding, targets, pose = bound
    weights = np.array([0.8, -0.4])
    morphed_mesh = skinlab.Mesh(
        skinlab.apply_morph(mesh.positions, targets.positions, weights),
        mesh.triangles,
        skinlab.apply_morph(mesh.normals, targets.normals, weights),
    )
    morphed = skinlab.Binding(
        morphed_mesh, binding.bind_pose, binding.bone_indices, binding.weights, binding.bones_per_vertex, 2.0
    )
    expected = METHODS[method].reference(morphed, pose)
    got = skinlab.skin(binding, pose, method, morph_targets=targets, morph_weights=weights)
    for a, b in zip(got, expected):
        np.testing.assert_allclose(a, b, atol=1e-9)
    unmorphed = skinlab.skin(binding, pose, method, morph_targets=targets)  # default weights: zeros
    np.testing.assert_array_equal(unmorphed[0], skinlab.skin(binding, pose, method)[0])


def test_morph_arguments_are_checked(bound):
    _, _, binding, targets, pose = bound
    with pytest.raises(ValueError, match=r"morph_weights: expected shape \(2,\)"):
        skinlab.skin(binding, pose, morph_targets=targets, morph_weights=[1.0])
    with pytest.raises(ValueError, match="morph_weights: given without morph_targets"):
        skinlab.skin(binding, pose, morph_weights=[1.0, 0.0])
    with pytest.raises(TypeError, match="morph_targets"):
        skinlab.skin(binding, pose, morph_targets=np.zeros((2, 3, 3)))
    with pytest.raises(ValueError, match="animation: 'walk' is not one of"):
        targets.weights("walk", 0.0)
