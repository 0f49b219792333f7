"""The live mixer panel without a browser: its controls drive the mixer, the image follows the time."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab.core.motion import Clip, Mixer, bone_mask
from skinlab.core.testing import assert_quaternions_equal
from skinlab.ui import MixerPanel


@pytest.fixture(scope="module")
def mixed():
    mesh, skeleton = models.humanoid(2000)
    binding = skinlab.bind(mesh, skeleton)
    mixer = Mixer(skeleton, phase_sync=False)
    mixer.add("walk", Clip(models.walk_cycle(skeleton), skeleton))
    mixer.add("faster", Clip(models.walk_cycle(skeleton, duration=0.7), skeleton), weight=0.0)
    mixer.add_layer("wave", Clip(models.wave(skeleton), skeleton), reference=skeleton.rotations)
    return binding, skeleton, mixer


@pytest.fixture
def panel(mixed, renderer, tmp_path):
    binding, skeleton, mixer = mixed
    masks = {"right arm": bone_mask(skeleton, "upper_arm_r")}
    p = MixerPanel(binding, mixer, masks=masks, renderer=renderer, export_dir=tmp_path, idle_delay=0.05)
    yield p
    p.close()


def test_the_controls_set_the_mixer(panel, mixed):
    _, skeleton, mixer = mixed
    assert list(panel.weights) == ["walk", "faster"] and list(panel.layer_boxes) == ["wave"]
    assert panel.root_motion.disabled  # the clips were made without root motion
    panel.layer_boxes["wave"].value = False
    panel.weights["walk"].value = 0.0
    panel.weights["faster"].value = 1.0
    panel.phase_sync.value = True
    assert mixer.phase_sync and float(mixer.layers["wave"].weight(0.3)) == 0.0
    assert_quaternions_equal(
        mixer.sample(0.3)[0],
        mixer.clips["faster"].clip.rotations_at(0.3)
        / np.linalg.norm(mixer.clips["faster"].clip.rotations_at(0.3), axis=-1, keepdims=True),
        atol=1e-3,
    )
    panel.time.value = 1.0
    panel.crossfade("walk", 0.5)
    assert mixer.weights(0.9).tolist() == [0.0, 1.0] and mixer.weights(1.6).tolist() == [1.0, 0.0]
    panel.mask.value = "right arm"
    assert np.array_equal(mixer.layers["wave"].mask, bone_mask(skeleton, "upper_arm_r"))


def test_the_image_moves_with_the_time(panel):
    assert panel.wait()
    first = panel.frame().copy()
    panel.time.value = 0.25
    assert panel.wait()
    assert first.shape == panel.frame().shape and np.mean(first != panel.frame()) > 0.001
