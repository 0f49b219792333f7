"""The palette's bone texture: a 200-bone rig (past the uniform arrays' MAX_BONES) renders as numpy skins it."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.render.uniforms import MAX_BONES


@pytest.fixture(scope="module")
def long_rig():
    mesh, _ = models.tube(n_bones=2, length=4.0, radius=0.1, rings_per_bone=200, segments=8)
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("b0", length=0.02)
    for k in range(1, 200):
        skeleton.add_bone(f"b{k}", parent=f"b{k - 1}", length=0.02, offset=(0.0, 0.02, 0.0))
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=2)
    posed = skeleton.copy()
    bend = quat.from_axis_angle((0.0, 0.0, 1.0), np.radians(1.5))
    for name in skeleton.names[1:]:
        posed.set_rotation(name, bend)  # 199 small bends curl the bones' first 4 units into 300 degrees of a circle
    return binding, posed.forward_kinematics()


def test_a_rig_past_max_bones_skins_on_the_gpu_as_numpy_does(renderer, long_rig):
    binding, pose = long_rig
    assert binding.n_bones == 200 > MAX_BONES
    gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, method="palette")
    positions, normals = skinlab.skin(binding, pose, method="palette")
    assert np.max(np.abs(gpu_positions - positions)) < 1e-4
    assert np.max(np.abs(gpu_normals - normals)) < 1e-3
    with pytest.raises(ValueError, match="MAX_BONES = 64"):
        renderer.skin_on_gpu(binding, pose, method="lbs")


def silhouette(image):
    return np.any(image != image[0, 0], axis=-1)


def test_its_image_is_the_image_of_the_mesh_numpy_skinned(renderer, long_rig):
    binding, pose = long_rig
    positions, normals = skinlab.skin(binding, pose, method="palette")
    mesh = skinlab.Mesh(positions, binding.mesh.triangles, normals)
    camera = renderer.camera_for(mesh)
    gpu = renderer.render(binding, pose, method="palette", camera=camera, antialias=False)
    cpu = renderer.render(mesh, camera=camera, antialias=False)
    assert 0.02 < silhouette(gpu).mean() < 0.9
    assert np.mean(silhouette(gpu) != silhouette(cpu)) < 0.002
