"""Morph targets on the GPU (morph.glsl, then the palette) against numpy's morph-then-skin, by transform feedback."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab.core.morph import MorphTargets
from skinlab.render.morph import MORPH_WIDTH, pack_morph_targets
from strategies import random_pose


def tube_targets(binding, with_normals=True):
    """A bulge along the normals and a sideways shear: two smooth targets of the tube."""
    positions, normals = binding.mesh.positions, binding.mesh.normals
    bulge = 0.1 * np.sin(np.pi * positions[:, 1:2] / 2.0) * normals
    shear = np.zeros_like(positions)
    shear[:, 0] = 0.2 * positions[:, 1] ** 2
    normal_offsets = np.stack([0.3 * normals, np.zeros_like(normals)]) if with_normals else None
    return MorphTargets(np.stack([bulge, shear]), normal_offsets, names=("bulge", "shear"))


@pytest.fixture(scope="module")
def rig():
    mesh, skeleton = models.tube(n_bones=3)
    binding = skinlab.bind(mesh, skeleton)
    _, pose = random_pose(np.random.default_rng(8), skeleton)
    return binding, pose


@pytest.mark.parametrize("with_normals", [True, False])
def test_morph_then_skin_on_the_gpu_is_numpys(renderer, rig, with_normals):
    binding, pose = rig
    targets = tube_targets(binding, with_normals)
    weights = np.array([0.7, -0.4])
    gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, morph_targets=targets, morph_weights=weights)
    positions, normals = skinlab.skin(binding, pose, "palette", morph_targets=targets, morph_weights=weights)
    unmorphed = skinlab.skin(binding, pose, "palette", normals=False)
    assert np.max(np.abs(positions - unmorphed)) > 0.05  # the targets move the mesh visibly
    assert np.max(np.abs(gpu_positions - positions)) < 1e-5
    assert np.max(np.abs(gpu_normals - normals)) < 1e-4


def test_zero_weights_leave_the_mesh_and_the_image_as_without_targets(renderer, rig):
    binding, pose = rig
    targets = tube_targets(binding)
    plain = renderer.render(binding, pose, method="palette", antialias=False)
    zero = renderer.render(binding, pose, morph_targets=targets, morph_weights=[0.0, 0.0], antialias=False)
    morphed = renderer.render(binding, pose, morph_targets=targets, morph_weights=[1.0, 1.0], antialias=False)
    assert np.max(np.abs(zero.astype(int) - plain)) <= 1  # the normals renormalized: rounding only
    assert np.mean(np.any(morphed != plain, axis=-1)) > 0.01


def test_a_mesh_wider_than_a_texture_row_wraps_onto_more_rows():
    n = MORPH_WIDTH + 10
    offsets = np.random.default_rng(1).normal(size=(2, n, 3)).astype(np.float32)
    packed = pack_morph_targets(MorphTargets(offsets))
    assert packed.rows == 2 and packed.data.shape == (2 * 2, MORPH_WIDTH, 4)
    v = MORPH_WIDTH + 3
    np.testing.assert_array_equal(packed.data[1 * packed.rows + v // MORPH_WIDTH, v % MORPH_WIDTH, :3], offsets[1, v])


def test_the_quaternion_shaders_refuse_morph_targets(renderer, rig):
    binding, pose = rig
    with pytest.raises(ValueError, match="palette"):
        renderer.skin_on_gpu(binding, pose, method="lbs", morph_targets=tube_targets(binding))
    with pytest.raises(ValueError, match="morph_weights"):
        renderer.skin_on_gpu(binding, pose, morph_weights=[1.0])
