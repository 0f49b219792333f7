"""The weight-painting panel: strokes change the image, the measures and the 3D view; undo; save and load back."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from pixels import decode
from skinlab.core.weights.parts import BodyParts
from skinlab.core.weights.quality import largest_weight_jump
from skinlab.ui import ThreeView, WeightPaintPanel
from threejs import shown_positions


@pytest.fixture
def paint(tube, tube_binding, renderer, tmp_path):
    _, skeleton = tube
    parts = BodyParts({"lower": ("bone0",), "upper": ("bone2",)}, leaks=(("lower", ("upper",)),))
    panel = WeightPaintPanel(
        tube_binding,
        skeleton,
        bone="bone1",
        parts=parts,
        bones=["bone1"],
        renderer=renderer,
        export_dir=tmp_path,
        idle_delay=0.05,
    )
    yield panel
    panel.close()


def middle_vertex(binding):
    head = binding.bind_pose.heads[1]
    return int(np.argmin(np.linalg.norm(binding.mesh.positions - head, axis=1)))


def test_a_stroke_repaints_the_image_and_the_measures_and_undo_takes_it_back(paint, tube_binding):
    paint.controls.set_angles("bone1", bend_x=60.0)
    assert paint.wait(10)
    before_image, before_text = decode(paint.image.value), paint.measures.value
    paint.radius.value, paint.strength.value, paint.mode.value = 0.3, 1.0, "add"
    painted = paint.stroke(middle_vertex(tube_binding))
    assert paint.wait(10)
    assert paint.current_binding() is painted and paint.history == [tube_binding]
    assert np.mean(np.any(decode(paint.image.value) != before_image, axis=-1)) > 0.01
    assert f"{largest_weight_jump(painted):.3f}" in paint.measures.value and paint.measures.value != before_text
    assert "leak of lower into upper" in paint.measures.value
    paint.undo()
    assert paint.wait(10)
    assert paint.current_binding() is tube_binding and paint.history == []


def test_the_brush_settings_reach_the_stroke(paint, tube_binding):
    paint.radius.value, paint.strength.value, paint.mode.value = 0.25, 0.7, "subtract"
    paint.vertex.value = middle_vertex(tube_binding)
    paint.paint_button.click()
    expected = skinlab.core.weights.paint.paint_stroke(tube_binding, "bone1", paint.vertex.value, 0.25, 0.7, "subtract")
    np.testing.assert_array_equal(paint.current_binding().weights, expected.weights)


def test_a_double_click_on_the_three_view_paints_at_the_nearest_vertex(paint, tube_binding, tmp_path):
    view = ThreeView(paint, export_dir=tmp_path, idle_delay=0.05)
    try:
        paint.attach(view)
        target = middle_vertex(tube_binding)
        shown = skinlab.skin(tube_binding, view.controls.pose(), normals=False)[target]
        paint.picker.point = tuple(float(v) for v in shown - view._centre + 1e-4)  # the scene's coordinates
        assert paint.vertex.value == target and len(paint.history) == 1
        assert view.wait(10)
        painted = paint.current_binding()
        positions, _ = skinlab.skin(painted, view.controls.pose())
        np.testing.assert_allclose(shown_positions(view), positions, atol=1e-5)
    finally:
        view.close()


def test_the_painted_rig_saves_as_gltf_and_loads_back_with_its_weights(paint, tube_binding, tmp_path):
    paint.strength.value = 1.0
    painted = paint.stroke(middle_vertex(tube_binding))
    path = paint.save(tmp_path / "painted.glb")
    loaded = skinlab.load(path)
    np.testing.assert_allclose(
        skinlab.core.weights.quality.weight_matrix(loaded.binding),
        skinlab.core.weights.quality.weight_matrix(painted),
        atol=1e-6,
    )
