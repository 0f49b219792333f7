"""Mesh, Pose and Binding arrays are read-only copies: writes raise, results never go stale."""

import dataclasses

import numpy as np
import pytest

import skinlab
from skinlab.core.binding import WEIGHT_BLOCK_ROWS
from skinlab.core.skeleton import Pose
from strategies import cube, random_mesh_around, random_pose, random_skeleton

BINDING_ARRAYS = ("bone_indices", "weights", "local_positions", "local_normals")


@pytest.fixture
def scene():
    rng = np.random.default_rng(42)
    skeleton = random_skeleton(rng, 6)
    mesh = random_mesh_around(rng, skeleton, 300)
    _, pose = random_pose(rng, skeleton)
    return mesh, skeleton, skinlab.bind(mesh, skeleton), pose


def _write_raises(array):
    with pytest.raises(ValueError, match="read-only"):
        array[0] = 1
    with pytest.raises(ValueError, match="read-only"):
        array += 1


def test_mesh_arrays_are_read_only_copies():
    positions, triangles, _ = cube()
    normals = positions - 0.5
    mesh = skinlab.Mesh(positions, triangles, normals)
    for array in (mesh.positions, mesh.triangles, mesh.normals):
        _write_raises(array)
    for given in (positions, triangles, normals):
        assert given.flags.writeable
    positions[0] = 9.0
    triangles[0] = 0
    assert np.all(mesh.positions <= 1.0) and mesh.triangles[0].tolist() == [0, 1, 3]
    with pytest.raises(AttributeError):
        mesh.positions = positions


def test_mesh_copy_is_equal_and_read_only():
    positions, triangles, _ = cube()
    mesh = skinlab.Mesh(positions, triangles)
    copy = mesh.copy()
    np.testing.assert_array_equal(copy.positions, mesh.positions)
    np.testing.assert_array_equal(copy.triangles, mesh.triangles)
    np.testing.assert_allclose(copy.normals, mesh.normals, atol=1e-15)
    _write_raises(copy.positions)


def test_pose_arrays_are_read_only_copies(scene):
    _, skeleton, _, _ = scene
    pose = skeleton.forward_kinematics()
    for array in (pose.heads, pose.tails, pose.orientations):
        _write_raises(array)
    heads = pose.heads.copy()
    built = Pose(pose.names, list(pose.parents), heads, pose.tails, pose.orientations)
    assert heads.flags.writeable and isinstance(built.parents, tuple)
    heads[:] = 7.0
    np.testing.assert_array_equal(built.heads, pose.heads)
    with pytest.raises(dataclasses.FrozenInstanceError):
        pose.heads = heads


def test_binding_arrays_are_read_only_copies(scene):
    _, _, binding, _ = scene
    for name in BINDING_ARRAYS:
        _write_raises(getattr(binding, name))
    weights = binding.weights.copy()
    rebuilt = dataclasses.replace(binding, weights=weights)
    weights[:] = 0.0
    np.testing.assert_array_equal(rebuilt.weights, binding.weights)
    assert rebuilt.bone_indices.dtype == np.int32
    with pytest.raises(dataclasses.FrozenInstanceError):
        binding.weights = weights


@pytest.mark.parametrize("method", skinlab.SKINNING_METHODS)
def test_failed_writes_leave_skinning_unchanged(scene, method):
    mesh, skeleton, binding, pose = scene
    before = skinlab.skin(binding, pose, method)
    for array in (
        mesh.positions,
        mesh.normals,
        pose.heads,
        pose.orientations,
        *map(binding.__getattribute__, BINDING_ARRAYS),
    ):
        with pytest.raises(ValueError):
            array[...] = 0
    after = skinlab.skin(binding, pose, method)
    fresh = skinlab.skin(skinlab.bind(mesh, skeleton), pose, method)
    for a, b, c in zip(before, after, fresh):
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)


def test_weight_blocks_are_the_weight_matrix_in_row_blocks(scene):
    _, _, binding, _ = scene
    dense = np.zeros((binding.n_vertices, binding.n_bones))
    for v in range(binding.n_vertices):
        for bone, weight in zip(binding.bone_indices[v], binding.weights[v]):
            dense[v, bone] += weight
    blocks = binding.weight_blocks
    assert [(start, stop) for start, stop, _ in blocks] == [(0, binding.n_vertices)]
    np.testing.assert_array_equal(blocks[0][2].toarray(), dense)
    assert binding.weight_blocks is blocks


def test_weight_blocks_split_large_meshes():
    n = WEIGHT_BLOCK_ROWS + 5
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("a")
    skeleton.add_bone("b", parent="a")
    rng = np.random.default_rng(3)
    positions = rng.uniform(-0.5, 2.5, size=(n, 3))
    binding = skinlab.bind(skinlab.Mesh(positions, np.zeros((0, 3), int)), skeleton, bones_per_vertex=2)
    blocks = binding.weight_blocks
    assert [(start, stop) for start, stop, _ in blocks] == [(0, WEIGHT_BLOCK_ROWS), (WEIGHT_BLOCK_ROWS, n)]
    stacked = np.concatenate([matrix.toarray() for _, _, matrix in blocks])
    np.testing.assert_allclose(stacked.sum(axis=1), 1.0)
    np.testing.assert_array_equal(stacked[np.arange(n), binding.bone_indices[:, 0]], binding.weights[:, 0])
