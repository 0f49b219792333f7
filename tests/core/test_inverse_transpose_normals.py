"""Skinned normals by the inverse transpose of the blended matrix, against a finite-difference normal.

The independent measure is ``finite_difference_normals`` of tests/deformation.py: mapped
tangents crossed, no inverse or cofactor.
"""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from deformation import degrees_between, finite_difference_normals, scaled_rig
from skinlab.core.skinning import blended_matrices, normal_matrices


@pytest.mark.parametrize("method", ["palette", "lbs"])
def test_skinned_normals_of_a_scaled_rig_match_the_finite_difference_normal(method):
    binding, pose = scaled_rig()
    _, normals = skinlab.skin(binding, pose, method=method)
    assert np.max(degrees_between(normals, finite_difference_normals(binding, pose))) < 1e-4


def test_the_blend_itself_tilts_normals_under_an_uneven_scale():
    binding, pose = scaled_rig()
    linear = blended_matrices(binding, pose)[:, :, :3]
    tilted = np.einsum("nij,nj->ni", linear, binding.mesh.normals)
    tilted /= np.linalg.norm(tilted, axis=1, keepdims=True)
    assert np.max(degrees_between(tilted, finite_difference_normals(binding, pose))) > 10.0


def test_normal_matrices_are_the_scaled_inverse_transpose_and_keep_the_outside_under_a_mirror():
    rng = np.random.default_rng(7)
    a = rng.normal(size=(50, 3, 3))
    m = normal_matrices(a)
    expected = np.abs(np.linalg.det(a))[:, None, None] * np.linalg.inv(a).transpose(0, 2, 1)
    np.testing.assert_allclose(m, expected, atol=1e-10)
    mirror = np.diag([-1.0, 1.0, 1.0])
    np.testing.assert_allclose(normal_matrices(mirror) @ [1.0, 0, 0], [-1.0, 0, 0])
