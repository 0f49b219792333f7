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


def _nearest_bone_only(given):
    """A toy weight method: weight 1 on the nearest bone in a straight line."""
    nearest = np.argmin(given.distances, axis=1)
    return nearest[:, None], np.ones((len(nearest), 1))


def test_a_weight_method_is_one_entry_of_the_table(monkeypatch):
    from skinlab.core.weights import WEIGHT_METHODS, WeightMethod

    monkeypatch.setitem(WEIGHT_METHODS, "nearest", WeightMethod("nearest", _nearest_bone_only, uses_exponent=False))
    assert skinlab.BIND_METHODS == ("distance", "geodesic", "heat", "nearest") and "nearest" in skinlab.BIND_METHODS
    rng = np.random.default_rng(21)
    skeleton = random_skeleton(rng, 5)
    mesh = random_mesh_around(rng, skeleton, 60)
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=3, method="nearest")
    assert binding.method == "nearest" and binding.bones_per_vertex == 1
    np.testing.assert_array_equal(binding.weights, 1.0)
    # independently: the sampled distance to the chosen bone is the smallest sampled distance
    pose = skeleton.forward_kinematics()
    sampled = np.array(
        [[brute_force_distance(p, a, b) for a, b in zip(pose.heads, pose.tails)] for p in mesh.positions]
    )
    chosen = sampled[np.arange(len(sampled)), binding.bone_indices[:, 0]]
    np.testing.assert_allclose(chosen, sampled.min(axis=1), atol=1e-3)
    # each vertex then moves rigidly with its one bone
    skeleton.set_rotation(skeleton.names[1], Q.from_axis_angle((1.0, 0.0, 0.0), 0.7))
    moved = skeleton.forward_kinematics()
    bone = binding.bone_indices[:, 0]
    rest = Q.rotate(mesh.positions - pose.heads[bone], Q.conjugate(pose.orientations[bone]))
    expected = Q.rotate(rest, moved.orientations[bone]) + moved.heads[bone]
    np.testing.assert_allclose(skinlab.skin(binding, moved)[0], expected, atol=1e-9)
    monkeypatch.undo()
    assert skinlab.BIND_METHODS == ("distance", "geodesic", "heat")
    with pytest.raises(ValueError, match="method"):
        skinlab.bind(mesh, skeleton, method="nearest")


def test_a_dense_weight_method_keeps_the_strongest_bones(monkeypatch):
    from skinlab.core.weights import WEIGHT_METHODS, WeightMethod

    def inverse_square(given):
        return 1.0 / np.maximum(given.distances, 1e-12) ** 2

    monkeypatch.setitem(WEIGHT_METHODS, "dense", WeightMethod("dense", inverse_square, dense=True))
    rng = np.random.default_rng(22)
    skeleton = random_skeleton(rng, 6)
    mesh = random_mesh_around(rng, skeleton, 80)
    dense = skinlab.bind(mesh, skeleton, bones_per_vertex=2, method="dense")
    # 1 / d**2 of the two nearest bones, renormalized, is the thesis's method with exponent 2
    thesis = skinlab.bind(mesh, skeleton, bones_per_vertex=2, exponent=2.0)
    np.testing.assert_array_equal(dense.bone_indices, thesis.bone_indices)
    np.testing.assert_allclose(dense.weights, thesis.weights, rtol=1e-12)


@pytest.mark.parametrize(
    ("result", "message"),
    [
        (lambda n: (np.zeros((n, 2), int), np.ones((n, 3))), "indices"),
        (lambda n: (np.zeros((n - 1, 1), int), np.ones((n - 1, 1))), "n = "),
        (lambda n: (np.zeros((n, 3), int), np.ones((n, 3)) / 3), "3 bones per vertex, expected 1 to 2"),
    ],
)
def test_a_method_returning_the_wrong_shapes_is_named(monkeypatch, result, message):
    from skinlab.core.weights import WEIGHT_METHODS, WeightMethod

    monkeypatch.setitem(WEIGHT_METHODS, "broken", WeightMethod("broken", lambda given: result(len(given.positions))))
    mesh, skeleton = skinlab.models.tube()
    with pytest.raises(ValueError, match=f"method 'broken'.*{message}"):
        skinlab.bind(mesh, skeleton, bones_per_vertex=2, method="broken")


@settings(deadline=None, max_examples=30)
@given(st.integers(0, 2**32 - 1))
def test_closest_points_lie_on_the_segment_at_the_point_segment_distance(seed):
    from skinlab.core.weights import closest_points_on_segment

    rng = np.random.default_rng(seed)
    points, heads, tails = rng.normal(size=(3, 40, 3))
    tails[0] = heads[0]  # a zero-length segment is its head
    distances = skinlab.point_segment_distance(points, heads, tails)
    pairs = closest_points_on_segment(points, heads, tails)  # one segment per point
    np.testing.assert_allclose(np.linalg.norm(points - pairs, axis=1), np.diag(distances), atol=1e-12)
    for b in (0, 7):
        one = closest_points_on_segment(points, heads[b], tails[b])  # one segment for every point
        np.testing.assert_allclose(np.linalg.norm(points - one, axis=1), distances[:, b], atol=1e-12)
        # on the segment: the two pieces to its ends add up to its length
        pieces = np.linalg.norm(one - heads[b], axis=1) + np.linalg.norm(tails[b] - one, axis=1)
        np.testing.assert_allclose(pieces, np.linalg.norm(tails[b] - heads[b]), atol=1e-12)
