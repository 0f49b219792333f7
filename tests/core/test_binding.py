import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skinlab
from skinlab import quaternion as Q
from strategies import random_mesh_around, random_skeleton


def brute_force_distance(p, a, b):
    """Independent check: sample the segment densely."""
    s = np.linspace(0.0, 1.0, 20001)[:, None]
    return np.min(np.linalg.norm(a + s * (b - a) - p, axis=1))


def test_point_segment_distance_against_sampling():
    rng = np.random.default_rng(7)
    points = rng.normal(size=(20, 3))
    heads = rng.normal(size=(5, 3))
    tails = rng.normal(size=(5, 3))
    d = skinlab.point_segment_distance(points, heads, tails)
    expected = np.array([[brute_force_distance(p, a, b) for a, b in zip(heads, tails)] for p in points])
    np.testing.assert_allclose(d, expected, atol=1e-4)


def test_point_segment_distance_cases():
    d = skinlab.point_segment_distance([[0, 0.5, 0], [0, 2, 0], [3, -4, 0], [1, 0.5, 0]], [[0, 0, 0]], [[0, 1, 0]])
    np.testing.assert_allclose(d[:, 0], [0.0, 1.0, 5.0, 1.0])
    assert skinlab.point_segment_distance([[1, 1, 1]], [[1, 1, 0]], [[1, 1, 0]])[0, 0] == 1.0


@settings(deadline=None, max_examples=25)
@given(st.integers(1, 4), st.floats(0.25, 8.0), st.integers(0, 2**32 - 1))
def test_weights_sum_to_one_and_respect_bones_per_vertex(k, exponent, seed):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, 6)
    binding = skinlab.bind(random_mesh_around(rng, skeleton, 200), skeleton, bones_per_vertex=k, exponent=exponent)
    assert binding.weights.shape == (200, k) and binding.bone_indices.shape == (200, k)
    np.testing.assert_allclose(binding.weights.sum(axis=1), 1.0)
    assert np.all(binding.weights >= 0)
    assert np.all(np.diff(binding.weights, axis=1) <= 1e-15)
    assert np.all([len(set(row)) == k for row in binding.bone_indices])


def test_weights_follow_inverse_distance_power():
    rng = np.random.default_rng(8)
    skeleton = random_skeleton(rng, 8)
    mesh = random_mesh_around(rng, skeleton, 300)
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=3, exponent=1.5)
    pose = skeleton.forward_kinematics()
    d = skinlab.point_segment_distance(mesh.positions, pose.heads, pose.tails)
    nearest = np.argsort(d, axis=1)[:, :3]
    np.testing.assert_array_equal(np.sort(binding.bone_indices, axis=1), np.sort(nearest, axis=1))
    raw = np.take_along_axis(d, binding.bone_indices.astype(int), axis=1) ** -1.5
    np.testing.assert_allclose(binding.weights, raw / raw.sum(axis=1, keepdims=True), rtol=1e-12)


def test_vertex_on_a_bone_gets_weight_one_never_nan():
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("a", length=1.0)
    skeleton.add_bone("b", parent="a", length=1.0, rotation=Q.from_axis_angle([0, 0, 1], np.pi / 2))
    mesh = skinlab.Mesh([[0, 0.5, 0], [-0.5, 1, 0], [0, 1, 0], [0.3, 0.3, 0.3]], [[0, 1, 2], [1, 2, 3]])
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=2)
    assert np.all(np.isfinite(binding.weights))
    assert binding.bone_indices[0, 0] == 0 and binding.weights[0, 0] == 1.0
    assert binding.bone_indices[1, 0] == 1 and binding.weights[1, 0] == 1.0
    np.testing.assert_allclose(binding.weights[2], [0.5, 0.5])


def test_local_positions_rebuild_the_mesh():
    rng = np.random.default_rng(9)
    skeleton = random_skeleton(rng, 6)
    mesh = random_mesh_around(rng, skeleton, 100)
    binding = skinlab.bind(mesh, skeleton)
    pose = binding.bind_pose
    for i in range(4):
        bone = binding.bone_indices[:, i]
        rebuilt = Q.rotate(binding.local_positions[:, i], pose.orientations[bone]) + pose.heads[bone]
        np.testing.assert_allclose(rebuilt, mesh.positions, atol=1e-12)
        np.testing.assert_allclose(
            Q.rotate(binding.local_normals[:, i], pose.orientations[bone]), mesh.normals, atol=1e-12
        )


def test_bone_weights_and_padding():
    rng = np.random.default_rng(10)
    skeleton = random_skeleton(rng, 5)
    binding = skinlab.bind(random_mesh_around(rng, skeleton, 50), skeleton, bones_per_vertex=2)
    total = sum(binding.bone_weights(name) for name in binding.names)
    np.testing.assert_allclose(total, 1.0)
    indices, weights, positions, normals = binding.padded(4)
    assert indices.shape == (50, 4) and positions.shape == (50, 4, 3)
    assert np.all(weights[:, 2:] == 0) and indices.dtype == np.int32
    np.testing.assert_array_equal(binding.dominant_bones(), binding.bone_indices[:, 0])


def test_bones_per_vertex_capped_at_bone_count():
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("only")
    binding = skinlab.bind(skinlab.Mesh([[1, 0, 0], [0, 1, 1], [0, 0, 1]], [[0, 1, 2]]), skeleton, bones_per_vertex=4)
    assert binding.bones_per_vertex == 1
    np.testing.assert_array_equal(binding.weights, 1.0)


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        ({"bones_per_vertex": 0}, ValueError, "bones_per_vertex: expected at least 1, got 0"),
        ({"bones_per_vertex": 5}, ValueError, "bones_per_vertex: expected at most 4, got 5"),
        ({"bones_per_vertex": 2.0}, TypeError, "bones_per_vertex: expected an integer"),
        ({"exponent": 0}, ValueError, "exponent: expected a positive number, got 0"),
        ({"exponent": -1.0}, ValueError, "exponent: expected a positive number, got -1"),
        ({"exponent": float("nan")}, ValueError, "exponent: expected a finite number"),
        ({"exponent": "two"}, TypeError, "exponent: expected a number, got str"),
        ({"exponent": "2"}, TypeError, "exponent: expected a number, got str"),
        ({"exponent": True}, TypeError, "exponent: expected a number, got bool"),
    ],
)
def test_bad_bind_arguments(kwargs, error, message):
    rng = np.random.default_rng(11)
    skeleton = random_skeleton(rng, 3)
    with pytest.raises(error, match=message):
        skinlab.bind(random_mesh_around(rng, skeleton, 10), skeleton, **kwargs)


def test_bind_type_errors():
    rng = np.random.default_rng(12)
    skeleton = random_skeleton(rng, 3)
    with pytest.raises(
        TypeError, match=r"mesh: expected Mesh \(from skinlab.load_obj or skinlab.models\), got ndarray"
    ):
        skinlab.bind(np.zeros((3, 3)), skeleton)
    with pytest.raises(TypeError, match="skeleton: expected Skeleton, got str"):
        skinlab.bind(random_mesh_around(rng, skeleton, 10), "skeleton")
