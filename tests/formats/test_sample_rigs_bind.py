"""The body-aware binding methods on the shipped rigs, bound afresh as if their files had no weights."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab


@pytest.mark.parametrize("method", skinlab.core.binding.BIND_METHODS)
def test_the_fox_binds_with_every_method_as_if_it_had_no_weights(method):
    """The Fox's mesh has a seam at every triangle (1728 corners, 576 triangles): heat welds it."""
    rig = skinlab.sample("fox")
    binding = skinlab.bind(rig.mesh, rig.skeleton, method=method)
    assert binding.weights.shape == (rig.mesh.n_vertices, 4)
    assert np.all(np.isfinite(binding.weights))
    np.testing.assert_allclose(binding.weights.sum(axis=1), 1.0)
    positions, _ = skinlab.skin(binding, rig.skeleton.forward_kinematics())
    np.testing.assert_allclose(positions, rig.mesh.positions, atol=1e-9)
    file_binding = rig.binding
    rows = np.arange(rig.mesh.n_vertices)
    artist = file_binding.bone_indices[rows, file_binding.weights.argmax(axis=1)]
    # the artist's dominant joint is the bound one for most corners (0.67 measured for all three)
    assert (binding.bone_indices[:, 0] == artist).mean() > 0.6
