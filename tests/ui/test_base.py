"""What every panel does (ui/_base.py): latest value wins, JPEG while moving and PNG at rest, export, errors.

Slider values are set programmatically, as the browser would; the panels' images are decoded
with Pillow and checked with numpy. The ``panel`` fixture (tests/ui/conftest.py) is a PosePanel
of the tube.
"""

from __future__ import annotations

import io
import threading
import time
from pathlib import Path

import numpy as np
from PIL import Image

import skinlab
from pixels import decode
from skinlab.ui import PosePanel, next_free_path
from skinlab.ui.panels import encode_frame


class SlowRenderer:
    """A Renderer that takes at least ``delay`` seconds per image and counts them."""

    def __init__(self, renderer, delay: float = 0.05):
        self._renderer = renderer
        self.delay = delay
        self.calls = 0
        self.threads = set()

    def __getattr__(self, name):
        return getattr(self._renderer, name)

    def render(self, *args, **kwargs):
        self.calls += 1
        self.threads.add(threading.current_thread().name)
        time.sleep(self.delay)
        return self._renderer.render(*args, **kwargs)


def test_jpeg_of_an_opaque_frame_is_libjpegs_jpeg_of_its_rgb_pixels():
    y, x = np.mgrid[0:40, 0:64]
    frame = np.stack([4 * x, 6 * y, (x * y) % 256, np.full_like(x, 255)], axis=-1).astype(np.uint8)
    for image in (frame, frame[:, ::-1]):  # also a view that is not contiguous
        expected = io.BytesIO()
        Image.fromarray(np.array(image[..., :3])).save(expected, format="JPEG", quality=85)
        assert encode_frame(image, "jpeg") == expected.getvalue()


def test_latest_value_wins_and_final_frame_is_exact(tube, tube_binding, renderer, tmp_path):
    _, skeleton = tube
    slow = SlowRenderer(renderer, delay=0.05)
    panel = PosePanel(tube_binding, skeleton, bones=["bone1"], renderer=slow, export_dir=tmp_path, idle_delay=0.05)
    try:
        slider = panel.controls.sliders["bone1"]["bend_x"]
        first = slow.calls
        for value in range(1, 61):
            slider.value = float(value)
        assert panel.wait(10)
        renders = slow.calls - first
        assert panel.request_count == 60
        assert 1 <= renders <= 12
        assert panel.render_count == renders
        assert slow.threads == {"MainThread", "skinlab-pose"}
        direct = renderer.render(
            tube_binding,
            panel.controls.pose_for(panel.controls.rotations()),
            panel.camera(),
            color="influence",
            show_bones=True,
        )
        assert np.array_equal(decode(panel.image.value), direct)
    finally:
        panel.close()


def test_dragging_sends_jpeg_then_png(tube, tube_binding, renderer, tmp_path):
    _, skeleton = tube
    formats = []
    panel = PosePanel(tube_binding, skeleton, bones=["bone1"], renderer=renderer, export_dir=tmp_path, idle_delay=0.3)
    panel.image.observe(lambda change: formats.append(panel.image.format), names="value")
    try:
        slider = panel.controls.sliders["bone1"]["bend_x"]
        for value in range(5, 50, 5):
            slider.value = float(value)
            time.sleep(0.03)
        assert panel.wait(10)
        assert "jpeg" in formats
        assert formats[-1] == "png"
        assert np.array_equal(decode(panel.image.value), panel.render()[0])
    finally:
        panel.close()


def test_export_writes_the_image_and_says_where(panel, tmp_path):
    panel.controls.set_angles("bone2", bend_z=45.0)
    assert panel.wait(10)
    panel.export_button.click()
    path = tmp_path / "pose-001.png"
    assert path.is_file()
    assert str(path) in panel.status.value
    assert np.array_equal(decode(path.read_bytes()), decode(panel.image.value))
    second = panel.export()
    assert second == tmp_path / "pose-002.png"
    pdf = panel.export(tmp_path / "pose.pdf")
    assert pdf.read_bytes().startswith(b"%PDF")


def test_export_failure_is_shown_in_the_status_line(panel, tmp_path):
    blocker = tmp_path / "blocked"
    blocker.write_text("a file, not a folder")
    panel.export_dir = blocker / "inside"
    panel.export_button.click()
    assert "export failed" in panel.status.value


def test_next_free_path_counts_up(tmp_path):
    first = next_free_path(tmp_path / "new", "shot", ".png")
    assert first == (tmp_path / "new" / "shot-001.png")
    first.write_bytes(b"x")
    assert next_free_path(tmp_path / "new", "shot", ".png").name == "shot-002.png"


def test_render_errors_appear_in_the_status_line(panel):
    panel._display["color"] = ("weight", "no_such_bone")
    panel.update()
    assert panel.wait(10)
    assert panel.last_error is not None
    assert "no_such_bone" in panel.status.value


def test_default_panels_move_without_msaa_and_rest_with_it(tube, tube_binding, tmp_path):
    _, skeleton = tube
    panel = PosePanel(
        tube_binding, skeleton, bones=["bone1"], width=160, height=120, export_dir=tmp_path, idle_delay=0.3
    )
    quick_frames = []
    panel.image.observe(
        lambda change: quick_frames.append(decode(change["new"])) if panel.image.format == "jpeg" else None,
        names="value",
    )
    try:
        assert (panel.renderer.samples, panel.quick_renderer.samples) == (4, 0)
        assert panel.renderer is skinlab.shared_renderer(160, 120)
        panel.controls.set_angles("bone1", bend_z=70.0)
        assert panel.wait(10)
        assert panel.image.format == "png"
        assert np.array_equal(decode(panel.image.value), panel.render()[0])
        quick = panel.render(quick=True)[0]
        assert not np.array_equal(quick, panel.render()[0])
        assert np.abs(quick_frames[-1].astype(int) - quick[..., :3].astype(int)).mean() < 4.0
    finally:
        panel.close()


def test_panel_displays_as_its_widget(panel):
    bundle = panel._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle
    assert bundle["application/vnd.jupyter.widget-view+json"]["model_id"] == panel.widget.model_id
    assert Path(panel.export_dir).is_dir()
