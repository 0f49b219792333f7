"""The GPU palette shader moves normals by the inverse transpose, as the CPU (read back by transform feedback)."""

from __future__ import annotations

import numpy as np

import skinlab
from deformation import degrees_between, finite_difference_normals, scaled_rig


def test_gpu_palette_normals_of_a_scaled_rig_match_the_finite_difference_normal(renderer):
    binding, pose = scaled_rig()
    gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, method="palette")
    positions, normals = skinlab.skin(binding, pose, method="palette")
    assert np.max(np.abs(gpu_positions - positions)) < 1e-5
    assert np.max(degrees_between(gpu_normals.astype(float), finite_difference_normals(binding, pose))) < 0.1  # float32
    assert np.max(np.abs(gpu_normals - normals)) < 1e-4
