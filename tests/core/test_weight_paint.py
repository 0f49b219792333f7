"""Weight painting strokes: local, normalised, four influences at most, and what each mode promises."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skinlab
from skinlab import models
from skinlab.core.weights.paint import brush_strength, paint_stroke
from skinlab.core.weights.quality import largest_weight_jump, weight_matrix


@pytest.fixture(scope="module")
def tube():
    mesh, skeleton = models.tube(n_bones=3)
    return skinlab.bind(mesh, skeleton, bones_per_vertex=2), skeleton


def joint_vertex(binding):
    """A vertex on the tube's surface near the joint between bone0 and bone1."""
    head = binding.bind_pose.heads[1]
    return int(np.argmin(np.linalg.norm(binding.mesh.positions - head, axis=1)))


@settings(max_examples=25, deadline=None)
@given(
    st.sampled_from(["add", "subtract", "smooth"]),
    st.integers(0, 2),
    st.floats(0.05, 0.8),
    st.floats(0.0, 1.0),
    st.integers(0, 10**6),
)
def test_a_stroke_is_local_and_leaves_a_valid_binding(tube, mode, bone, radius, strength, seed):
    binding, _ = tube
    vertex = seed % binding.n_vertices
    painted = paint_stroke(binding, bone, vertex, radius, strength, mode)
    assert painted.bones_per_vertex == binding.bones_per_vertex and painted.method == "painted"
    np.testing.assert_allclose(painted.weights.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(painted.weights >= 0) and np.all(np.diff(painted.weights, axis=1) <= 1e-15)
    far = np.linalg.norm(binding.mesh.positions - binding.mesh.positions[vertex], axis=1) >= radius
    np.testing.assert_array_equal(painted.weights[far], binding.weights[far])
    np.testing.assert_array_equal(painted.bone_indices[far], binding.bone_indices[far])


def test_adding_raises_the_bone_and_subtracting_lowers_it_most_at_the_centre(tube):
    binding, _ = tube
    vertex = joint_vertex(binding)
    before = weight_matrix(binding)[:, 1]
    added = weight_matrix(paint_stroke(binding, "bone1", vertex, 0.4, 0.8, "add"))[:, 1]
    taken = weight_matrix(paint_stroke(binding, "bone1", vertex, 0.4, 0.8, "subtract"))[:, 1]
    assert np.all(added >= before - 1e-12) and np.all(taken <= before + 1e-12)
    # the painted bone keeps what the stroke gave it, the others share the rest (auto-normalize)
    assert added[vertex] == pytest.approx(before[vertex] + 0.8 * (1 - before[vertex]), abs=1e-12)
    assert taken[vertex] == pytest.approx(before[vertex] * 0.2, abs=1e-12)


def test_smoothing_a_hard_border_lowers_the_largest_jump(tube):
    mesh, skeleton = models.tube(n_bones=2)
    rigid = skinlab.bind(mesh, skeleton, bones_per_vertex=1)
    indices = np.concatenate([rigid.bone_indices, 1 - rigid.bone_indices], axis=1)
    weights = np.concatenate([rigid.weights, np.zeros_like(rigid.weights)], axis=1)
    two = skinlab.Binding(mesh, rigid.bind_pose, indices, weights, 2, rigid.exponent)
    assert largest_weight_jump(two) == pytest.approx(1.0)
    smoothed = two
    for _ in range(4):  # the brush covers the whole ring of the joint
        smoothed = paint_stroke(smoothed, "bone1", joint_vertex(two), 1.0, 1.0, "smooth")
    assert largest_weight_jump(smoothed) < 0.8


def test_the_brush_falls_off_smoothly_to_zero_at_its_rim():
    points = np.array([[0.0, 0, 0], [0.5, 0, 0], [1.0, 0, 0], [2.0, 0, 0]])
    np.testing.assert_allclose(brush_strength(points, [0, 0, 0], 1.0, 0.5), [0.5, 0.5 * 0.75**2, 0.0, 0.0])


def test_bad_strokes_are_named(tube):
    binding, _ = tube
    with pytest.raises(ValueError, match="mode"):
        paint_stroke(binding, 0, 0, 0.1, mode="blur")
    with pytest.raises(ValueError, match="bone"):
        paint_stroke(binding, "elbow", 0, 0.1)
    with pytest.raises(ValueError, match="vertex"):
        paint_stroke(binding, 0, binding.n_vertices, 0.1)
    with pytest.raises(ValueError, match="radius"):
        paint_stroke(binding, 0, 0, 0.0)
    with pytest.raises(ValueError, match="strength"):
        paint_stroke(binding, 0, 0, 0.1, strength=1.5)


def test_the_weight_matrix_adds_a_bone_listed_twice_as_glTF_pads_it():
    mesh, skeleton = models.tube(n_bones=3)
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=3)
    padded = skinlab.Binding(
        mesh,
        binding.bind_pose,
        np.concatenate([binding.bone_indices, np.zeros((binding.n_vertices, 1), np.int32)], axis=1),
        np.concatenate([binding.weights, np.zeros((binding.n_vertices, 1))], axis=1),
        4,
        binding.exponent,
    )
    np.testing.assert_allclose(weight_matrix(padded), weight_matrix(binding), atol=0)
    np.testing.assert_allclose(weight_matrix(padded).sum(axis=1), 1.0)
