"""The interactive panels without a browser (issue 4): pose, binding, comparison, figure and echo panels.

Slider values are set programmatically, as the browser would; the panels' images are decoded
with Pillow and checked with numpy. nbclient and these tests call widget callbacks on the main
thread; tests below also drive them from other threads, as JupyterLab's kernel subshells do.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest
from matplotlib.figure import Figure

import skinlab
from pixels import changed_fraction, coverage, decode
from skinlab.ui import BindingPanel, CameraControls, ComparisonPanel, EchoPanel, FigurePanel, PoseControls, PosePanel
from skinlab.ui.panels import encode_frame


def test_slider_change_updates_the_image(panel):
    before = decode(panel.image.value)
    assert before.shape[:2] == (panel.renderer.height, panel.renderer.width)
    assert coverage(before) > 0.02
    panel.controls.sliders["bone1"]["bend_z"].value = 60.0
    assert panel.wait(10)
    after = decode(panel.image.value)
    assert panel.image.format == "png"
    assert changed_fraction(before, after) > 0.02
    assert coverage(after) > 0.02
    assert panel.last_error is None
    assert np.array_equal(after, panel.render()[0])


def test_callbacks_from_other_threads(panel):
    """JupyterLab >= 4.4 runs widget callbacks on kernel subshell threads."""
    sliders = panel.controls.sliders

    def drag(slider, values):
        for v in values:
            slider.value = float(v)

    threads = [
        threading.Thread(target=drag, args=(sliders["bone1"]["bend_x"], range(0, 50, 2))),
        threading.Thread(target=drag, args=(sliders["bone2"]["twist"], range(0, -90, -3))),
        threading.Thread(target=drag, args=(panel.camera_controls.azimuth, range(20, 60, 2))),
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10)
    panel.update()
    assert panel.wait(10)
    assert panel.last_error is None
    assert panel.controls.angles("bone1")[0] == 48.0
    shown = decode(panel.image.value)
    assert coverage(shown) > 0.02
    assert np.array_equal(shown, panel.render()[0])


def test_reset_button_restores_the_rest_pose(panel):
    rest = decode(panel.image.value)
    panel.controls.set_angles("bone1", bend_x=70.0, twist=40.0)
    assert panel.wait(10)
    assert changed_fraction(rest, decode(panel.image.value)) > 0.01
    panel.controls.reset_button.click()
    assert panel.wait(10)
    assert np.array_equal(decode(panel.image.value), rest)


def test_camera_sliders_turn_and_zoom(panel):
    front = decode(panel.image.value)
    panel.camera_controls.zoom.value = 2.0
    assert panel.wait(10)
    zoomed = decode(panel.image.value)
    assert coverage(zoomed) > 1.5 * coverage(front)
    assert panel.camera().distance == pytest.approx(panel._base_camera.distance / 2.0)
    panel.camera_controls.azimuth.value = 110.0
    assert panel.wait(10)
    assert panel.camera().azimuth == 110.0


def test_binding_panel_switches_method(tube, renderer, tmp_path):
    mesh, skeleton = tube
    panel = BindingPanel(mesh, skeleton, bones=["bone1"], renderer=renderer, export_dir=tmp_path, idle_delay=0.05)
    try:
        panel.controls.set_angles("bone1", bend_z=80.0)
        assert panel.wait(10)
        distance = decode(panel.image.value)
        panel.binding_controls.method.value = "heat"
        assert panel.wait(20)
        assert panel.current_binding().method == "heat"
        assert changed_fraction(distance, decode(panel.image.value)) > 0.001
        assert panel.last_error is None
    finally:
        panel.close()


def test_binding_panel_rebinds_and_recolours(tube, renderer, tmp_path):
    mesh, skeleton = tube
    panel = BindingPanel(mesh, skeleton, bones=["bone1"], renderer=renderer, export_dir=tmp_path, idle_delay=0.05)
    try:
        panel.controls.set_angles("bone1", bend_z=80.0)
        assert panel.wait(10)
        k4 = decode(panel.image.value)
        panel.binding_controls.bones_per_vertex.value = 1
        assert panel.wait(10)
        k1 = decode(panel.image.value)
        assert changed_fraction(k4, k1) > 0.005
        assert panel.current_binding().bones_per_vertex == 1
        panel.binding_controls.exponent.value = 0.25
        assert panel.wait(10)
        assert panel.current_binding().exponent == 0.25
        panel.binding_controls.color.value = "weight"
        panel.binding_controls.weight_bone.value = "bone2"
        assert panel.wait(10)
        heat = decode(panel.image.value)
        reference = renderer.render(
            panel.current_binding(), panel.controls.pose(), panel.camera(), color=("weight", "bone2"), show_bones=True
        )
        assert np.array_equal(heat, reference)
        panel.binding_controls.wireframe.value = True
        panel.binding_controls.show_bones.value = False
        assert panel.wait(10)
        assert np.array_equal(decode(panel.image.value), panel.render()[0])
        assert panel.last_error is None
    finally:
        panel.close()


def test_rebinding_the_12k_humanoid_reuses_cached_bindings(humanoid, tmp_path):
    """Changing the exponent rebinds once per new value and redraws; times are in benchmarks/."""
    mesh, skeleton = humanoid
    assert mesh.n_vertices == 12000
    panel = BindingPanel(
        mesh, skeleton, bones=["forearm_l", "shin_l"], width=320, height=320, export_dir=tmp_path, idle_delay=0.05
    )
    try:
        exponent = panel.binding_controls.exponent
        images, bindings = {}, {}
        for value in (1.0, 0.5, 2.0, 1.0):
            exponent.value = value
            assert panel.wait(10)
            images.setdefault(value, decode(panel.image.value))
            bindings.setdefault(value, []).append(panel.cache.get(4, value))
        assert panel.cache.misses == 3
        assert panel.cache.hits >= 2
        assert bindings[1.0][0] is bindings[1.0][1]
        np.testing.assert_allclose(bindings[0.5][0].weights.sum(axis=1), 1.0)
        assert not np.array_equal(images[0.5], images[2.0])
        panel.controls.set_angles("forearm_l", bend_z=-60.0)
        assert panel.wait(10)
        assert not np.array_equal(decode(panel.image.value), images[1.0])
        assert coverage(decode(panel.image.value)) > 0.05
        assert panel.last_error is None
    finally:
        panel.close()


def test_comparison_panel_shows_one_to_four_bones(tube, renderer, tmp_path):
    mesh, skeleton = tube
    panel = ComparisonPanel(
        mesh, skeleton, bones=["bone1"], renderer=renderer, export_dir=tmp_path, idle_delay=0.05, wireframe=False
    )
    try:
        assert len(panel.images) == 4
        panel.controls.set_angles("bone1", bend_z=90.0)
        assert panel.wait(10)
        images = [decode(image.value) for image in panel.images]
        assert all(coverage(image) > 0.02 for image in images)
        assert changed_fraction(images[0], images[1]) > 0.003
        for got, expected in zip(images, panel.render()):
            assert np.array_equal(got, expected)
        assert [b.bones_per_vertex for b in panel.bindings()] == [1, 2, 3, 3]
        path = panel.export()
        combined = decode(path.read_bytes())
        assert combined.shape[1] == 4 * renderer.width
        assert np.array_equal(combined[:, : renderer.width], images[0])
    finally:
        panel.close()


def test_panels_share_one_set_of_pose_sliders(tube, tube_binding, renderer, tmp_path):
    mesh, skeleton = tube
    controls = PoseControls(skeleton, bones=["bone1"])
    camera = CameraControls()
    pose_panel = PosePanel(tube_binding, controls=controls, camera=camera, renderer=renderer, export_dir=tmp_path)
    comparison = ComparisonPanel(
        mesh, skeleton, controls=controls, camera=camera, renderer=renderer, export_dir=tmp_path
    )
    try:
        before = [decode(pose_panel.image.value), decode(comparison.images[3].value)]
        controls.set_angles("bone1", bend_x=75.0)
        assert pose_panel.wait(10) and comparison.wait(10)
        after = [decode(pose_panel.image.value), decode(comparison.images[3].value)]
        assert all(changed_fraction(a, b) > 0.01 for a, b in zip(before, after))
    finally:
        pose_panel.close()
        comparison.close()


def sine_figure(offset: float = 0.25) -> Figure:
    """A small matplotlib figure that depends on its argument (for the FigurePanel tests)."""
    figure = Figure(figsize=(3, 2))
    x = np.linspace(0.0, 6.0, 50)
    figure.add_subplot().plot(x, np.sin(x + 4.0 * offset))
    return figure


def test_figure_panel_redraws_and_exports_three_formats(tmp_path):
    import ipywidgets as w

    panel = FigurePanel(
        sine_figure,
        {"offset": w.FloatSlider(value=0.25, min=0.05, max=1.0)},
        name="falloff",
        export_dir=tmp_path,
        idle_delay=0.05,
    )
    try:
        first = decode(panel.image.value)
        panel.arguments["offset"].value = 0.8
        assert panel.wait(20)
        assert changed_fraction(first, decode(panel.image.value)) > 0.005
        panel.export_button.click()
        for suffix in ("png", "svg", "pdf"):
            assert (tmp_path / f"falloff-001.{suffix}").is_file()
            assert f"falloff-001.{suffix}" in panel.status.value
    finally:
        panel.close()


def test_echo_panel_swaps_the_panels_frame_and_its_mirror_without_drawing(panel):
    echo = EchoPanel(panel, "bone2")
    try:
        frame = decode(echo.image.value)
        shown = panel.frame()[..., :3]
        assert frame.shape == shown.shape
        assert np.abs(frame.astype(int) - shown).mean() < 3  # JPEG of the frame on show
        drawn, requested = panel.render_count, panel.request_count
        images = []
        for angle in (10.0, 20.0):
            echo.controls.sliders["bone2"]["bend_x"].value = angle
            assert echo.wait(10)
            images.append(decode(echo.image.value))
        assert echo.render_count == 2
        assert echo.image.format == "jpeg"
        assert np.abs(images[0].astype(int) - frame[:, ::-1]).mean() < 3
        assert np.array_equal(images[1], frame)
        assert (panel.render_count, panel.request_count) == (drawn, requested)
        assert echo.controls.angles("bone2") == (20.0, 0.0, 0.0)
        assert panel.controls.angles("bone2") == (0.0, 0.0, 0.0)
    finally:
        echo.close()


def test_the_echo_sends_jpegs_of_the_frame_a_moving_slider_sends(tube, tube_binding, tmp_path):
    _, skeleton = tube
    panel = PosePanel(tube_binding, skeleton, bones=["bone1"], width=96, height=80, export_dir=tmp_path)
    try:
        panel.controls.set_angles("bone1", bend_x=50.0)
        assert panel.wait(20) and panel.shown_format == "png"
        (quick,) = panel.render(quick=True)
        assert not np.array_equal(quick, panel.frame())  # the PNG on show is antialiased
        echo = EchoPanel(panel)
        try:
            assert echo.image.value == encode_frame(quick, "jpeg")
        finally:
            echo.close()
    finally:
        panel.close()


def test_pose_panel_requires_a_matching_skeleton(tube_binding, renderer):
    other = skinlab.Skeleton()
    other.add_bone("only")
    with pytest.raises(ValueError, match="differ"):
        PosePanel(tube_binding, other, renderer=renderer)
    with pytest.raises(TypeError, match="Binding"):
        PosePanel("not a binding", other, renderer=renderer)
