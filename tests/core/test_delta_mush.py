"""Delta mush against its vertex-by-vertex reference, its invariants, and the joint measures of notebook 07."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core import artifacts
from skinlab.core.delta_mush import DeltaMush, skin_delta_mush, skin_delta_mush_reference, smooth
from strategies import random_pose


@pytest.fixture(scope="module")
def tube():
    mesh, skeleton = models.tube(rings_per_bone=6, segments=10)
    return skinlab.bind(mesh, skeleton), skeleton


def test_the_fast_path_equals_the_vertex_by_vertex_reference(tube):
    binding, skeleton = tube
    rng = np.random.default_rng(11)
    for _ in range(2):
        _, pose = random_pose(rng, skeleton)
        fast = skin_delta_mush(binding, pose)
        reference = skin_delta_mush_reference(binding, pose)
        np.testing.assert_allclose(fast[0], reference[0], atol=1e-10)
        np.testing.assert_allclose(fast[1], reference[1], atol=1e-10)


@pytest.mark.parametrize("iterations", [1, 5, 40])
def test_the_bind_pose_gives_the_rest_mesh_back_whatever_the_smoothing(tube, iterations):
    binding, skeleton = tube
    positions = DeltaMush(binding, iterations=iterations).skin(skeleton.forward_kinematics(), normals=False)
    np.testing.assert_allclose(positions, binding.mesh.positions, atol=1e-12)


def test_a_rigid_motion_of_the_whole_skeleton_moves_the_mesh_rigidly(tube):
    binding, skeleton = tube
    rng = np.random.default_rng(3)
    moved = skeleton.copy()
    rotation = quat.normalize(rng.normal(size=4))
    moved.set_rotation(skeleton.names[0], quat.multiply(rotation, skeleton.rotations[0]))
    moved.root_position = rng.normal(size=3)
    positions = skin_delta_mush(binding, moved.forward_kinematics(), normals=False)
    rest = skeleton.forward_kinematics()
    expected = quat.rotate(binding.mesh.positions - rest.heads[0], rotation) + moved.root_position
    np.testing.assert_allclose(positions, expected, atol=1e-10)


def test_no_smoothing_is_linear_blend_skinning(tube):
    binding, skeleton = tube
    _, pose = random_pose(np.random.default_rng(5), skeleton)
    unsmoothed = DeltaMush(binding, iterations=0).skin(pose, normals=False)
    np.testing.assert_allclose(unsmoothed, skinlab.skin(binding, pose, normals=False), atol=1e-12)


def test_smoothing_a_flat_grid_keeps_it_in_its_plane_and_shrinks_its_bumps():
    xs, zs = np.meshgrid(np.arange(8.0), np.arange(8.0))
    heights = np.where((xs + zs) % 2 == 0, 0.1, -0.1)
    points = np.stack([xs.ravel(), heights.ravel(), zs.ravel()], axis=1)
    index = np.arange(64).reshape(8, 8)
    quads = np.stack([index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]], axis=-1).reshape(-1, 4)
    triangles = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    smoothed = smooth(points, triangles, iterations=20)
    interior = (xs.ravel() % 7 != 0) & (zs.ravel() % 7 != 0)
    assert np.max(np.abs(smoothed[interior, 1])) < 0.2 * 0.1


def test_delta_mush_keeps_more_of_the_twisted_tube_than_linear_blend_skinning():
    mesh, skeleton = models.tube()
    angles = np.radians([180.0])
    lbs = artifacts.twist_sweep(mesh, skeleton, "bone1", angles, method="lbs")
    mush = artifacts.twist_sweep(mesh, skeleton, "bone1", angles, method="delta_mush")
    assert lbs.radius_ratio[0] < 0.05 and mush.radius_ratio[0] > 0.3
    assert mush.volume_ratio[0] > lbs.volume_ratio[0] + 0.1


def test_a_sweep_measures_any_deforming_function(tube):
    binding, skeleton = tube
    by_name = artifacts.bend_sweep(binding, skeleton, "bone1", np.radians([45.0]), method="lbs")
    by_function = artifacts.bend_sweep(
        binding, skeleton, "bone1", np.radians([45.0]), method=lambda b, p: skinlab.skin(b, p, normals=False)
    )
    np.testing.assert_allclose(by_function.volume, by_name.volume)


def test_bad_arguments_are_named(tube):
    binding, skeleton = tube
    with pytest.raises(ValueError, match="step"):
        DeltaMush(binding, step=1.5)
    with pytest.raises(ValueError, match="iterations"):
        DeltaMush(binding, iterations=-1)
    with pytest.raises(ValueError, match="skinning"):
        DeltaMush(binding, skinning="delta_mush")
    with pytest.raises(ValueError, match="skinned"):
        DeltaMush(binding).apply(np.zeros((3, 3)))
    with pytest.raises(TypeError, match="binding"):
        skin_delta_mush(skeleton, skeleton.forward_kinematics())
