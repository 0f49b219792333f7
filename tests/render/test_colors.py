"""Bone and weight colours: the ramp, the palette handed out as copies, argument errors."""

from __future__ import annotations

import numpy as np
import pytest

from skinlab.render.colors import WEIGHT_RAMP, bone_colors, weight_colors
from skinlab.render.uniforms import MAX_BONES


def test_weight_colors_match_the_ramp():
    assert np.allclose(weight_colors([0.0, 0.25, 1.0]), WEIGHT_RAMP[[0, 1, 4]])
    assert np.allclose(weight_colors(0.125), 0.5 * (WEIGHT_RAMP[0] + WEIGHT_RAMP[1]))
    colors = bone_colors(MAX_BONES)
    assert colors.shape == (MAX_BONES, 3) and len(np.unique(np.round(colors, 3), axis=0)) == MAX_BONES


def test_bone_colors_are_computed_once_but_handed_out_as_copies():
    first = bone_colors(43)
    first[:] = 0.0
    again = bone_colors(43)
    assert again.flags.writeable
    np.testing.assert_array_equal(again[:18], bone_colors(18))
    assert np.all(again.max(axis=1) > 0.3)  # no bone is black: the caller's change did not leak


def test_colour_arguments_raise_type_and_value_errors():
    with pytest.raises(TypeError, match="n"):
        bone_colors("3")
    with pytest.raises(ValueError, match="n"):
        bone_colors(-1)
    with pytest.raises(ValueError, match="weights"):
        weight_colors([0.5, np.nan])
