"""The morph panel: its sliders' weights reach the GPU's morph targets, and the image is the renderer's."""

from __future__ import annotations

import numpy as np
import pytest

from pixels import decode
from skinlab.core.morph import MorphTargets
from skinlab.ui import MorphPanel


@pytest.fixture
def morph(tube, tube_binding, renderer, tmp_path):
    _, skeleton = tube
    normals = tube_binding.mesh.normals
    targets = MorphTargets(np.stack([0.1 * normals, np.roll(0.05 * normals, 1, axis=1)]), names=("fat", "odd"))
    panel = MorphPanel(
        tube_binding, skeleton, targets, bones=["bone1"], renderer=renderer, export_dir=tmp_path, idle_delay=0.05
    )
    yield panel
    panel.close()


def test_a_weight_slider_morphs_the_image(morph, tube_binding):
    assert [s.description for s in morph.weight_sliders] == ["fat", "odd"]
    assert morph.wait(10)
    before = decode(morph.image.value)
    morph.weight_sliders[0].value = 1.0
    assert morph.wait(10)
    assert np.mean(np.any(decode(morph.image.value) != before, axis=-1)) > 0.01
    np.testing.assert_array_equal(morph.morph_weights(), [1.0, 0.0])
    expected = morph.renderer.render(
        tube_binding, morph.controls.pose(), morph.camera(), morph_targets=morph.morph_targets, morph_weights=[1.0, 0.0]
    )
    assert np.mean(np.abs(decode(morph.image.value).astype(int) - expected)) < 1.0


def test_targets_of_another_mesh_are_refused(tube, tube_binding):
    _, skeleton = tube
    with pytest.raises(ValueError, match="morph_targets"):
        MorphPanel(tube_binding, skeleton, MorphTargets(np.zeros((1, 3, 3))))
