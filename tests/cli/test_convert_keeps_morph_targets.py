"""Nothing lost: morph targets are a part of the rig, kept by convert and refused by formats that cannot hold them."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab.cli import main
from skinlab.core.morph import MorphTargets
from skinlab.core.rig import Rig


@pytest.fixture
def morphed(tmp_path):
    mesh, skeleton = models.tube(n_bones=2)
    binding = skinlab.bind(mesh, skeleton)
    targets = MorphTargets(np.stack([0.1 * mesh.normals]), names=("fat",), default_weights=[0.5])
    return skinlab.save(tmp_path / "morphed.glb", Rig(mesh, skeleton, binding, morph_targets=targets)), targets


def test_convert_writes_the_morph_targets_back(morphed, tmp_path, capsys):
    path, targets = morphed
    assert main(["convert", str(path), str(tmp_path / "again.glb")]) == 0
    again = skinlab.load(tmp_path / "again.glb")
    assert "morph_targets" in again.parts and again.morph_targets.names == ("fat",)
    np.testing.assert_allclose(again.morph_targets.positions, targets.positions, atol=1e-6)
    np.testing.assert_allclose(again.morph_targets.default_weights, [0.5])


def test_a_format_without_morph_targets_refuses_the_rig_instead_of_dropping_them(morphed, tmp_path):
    rig = skinlab.load(morphed[0])
    with pytest.raises(ValueError, match="morph_targets"):
        skinlab.save(tmp_path / "flat.obj", rig)
