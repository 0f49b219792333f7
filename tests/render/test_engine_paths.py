"""Pre-skinning by a compute shader and the instanced crowd, read back and compared with numpy and the other path."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.render._engine import WORK_GROUP, work_groups
from strategies import random_pose


@pytest.fixture(scope="module")
def posed_tube():
    mesh, skeleton = models.tube(n_bones=3)
    binding = skinlab.bind(mesh, skeleton)
    _, pose = random_pose(np.random.default_rng(4), skeleton)
    return binding, skeleton, pose


def test_the_compute_shader_skins_as_numpy_does(renderer, posed_tube):
    binding, _, pose = posed_tube
    positions, normals = renderer.skin_with_compute(binding, pose)
    expected_positions, expected_normals = skinlab.skin(binding, pose, method="palette")
    assert positions.dtype == np.float32 and positions.shape == expected_positions.shape
    assert np.max(np.abs(positions - expected_positions)) < 1e-5
    assert np.max(np.abs(normals - expected_normals)) < 1e-4


def test_every_vertex_is_covered_when_the_count_is_not_a_multiple_of_the_work_group(renderer):
    mesh, skeleton = models.tube(rings_per_bone=3, segments=5)
    assert mesh.n_vertices % WORK_GROUP != 0
    assert (
        work_groups(mesh.n_vertices) * WORK_GROUP >= mesh.n_vertices > (work_groups(mesh.n_vertices) - 1) * WORK_GROUP
    )
    binding = skinlab.bind(mesh, skeleton)
    positions, _ = renderer.skin_with_compute(binding)
    np.testing.assert_allclose(positions, mesh.positions, atol=1e-6)


def test_pre_skinned_views_are_the_vertex_shader_views(renderer, posed_tube):
    binding, _, pose = posed_tube
    cameras = [renderer.camera_for(binding.mesh, azimuth=a) for a in (0.0, 90.0, 200.0)]
    pre = renderer.render_views(binding, pose, cameras, pre_skin=True, antialias=False)
    per_draw = renderer.render_views(binding, pose, cameras, pre_skin=False, antialias=False)
    assert len(pre) == 3
    for a, b in zip(pre, per_draw):
        assert np.any(a != a[0, 0])
        assert np.mean(np.any(np.abs(a.astype(int) - b) > 2, axis=-1)) < 0.001


def test_an_instanced_crowd_is_the_image_of_one_draw_per_character(renderer, posed_tube):
    binding, skeleton, _ = posed_tube
    poses = []
    for k in range(6):
        posed = skeleton.copy()
        posed.set_rotation("bone1", quat.from_axis_angle((0.0, 0.0, 1.0), 0.3 * k))
        poses.append(posed.forward_kinematics())
    offsets = np.array([[3.0 * k, 0.0, 0.0] for k in range(6)])
    one_call = renderer.render_crowd(binding, poses, offsets, antialias=False)
    many_calls = renderer.render_crowd(binding, poses, offsets, instanced=False, antialias=False)
    np.testing.assert_array_equal(one_call, many_calls)
    covered = np.any(one_call != one_call[0, 0], axis=-1)
    columns = np.nonzero(covered.any(axis=0))[0]
    gaps = np.count_nonzero(np.diff(columns) > 1)
    assert gaps == 5  # six characters side by side, apart


def test_crowd_arguments_are_checked(renderer, posed_tube):
    binding, _, pose = posed_tube
    with pytest.raises(ValueError, match="offsets"):
        renderer.render_crowd(binding, [pose, pose], np.zeros((3, 3)))
