"""The interactive widgets without a browser (issue 4).

Slider values are set programmatically, as the browser would; the panels' images are decoded
with Pillow and checked with numpy. nbclient and these tests call widget callbacks on the main
thread; tests below also drive them from other threads, as JupyterLab's kernel subshells do.
"""

from __future__ import annotations

import io
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from PIL import Image

import skinlab
from skinlab import joint_rotation
from skinlab import quaternion as quat
from skinlab.render.camera import Camera
from skinlab.ui import (
    BindingCache,
    BindingControls,
    BindingPanel,
    CameraControls,
    ComparisonPanel,
    EchoPanel,
    FigurePanel,
    LatestValueWorker,
    PoseControls,
    PosePanel,
    format_quaternion,
    next_free_path,
)
from skinlab.ui.panels import encode_frame
from skinlab.ui.threeview import ThreeView, apply_xyzw, bone_transform, camera_from_eye, influence_colors

X, Y, Z = np.eye(3)


def decode(data: bytes) -> np.ndarray:
    """PNG/JPEG bytes -> (h, w, c) uint8."""
    return np.array(Image.open(io.BytesIO(data)))


def coverage(image: np.ndarray) -> float:
    """Fraction of pixels that differ from the white background."""
    return float(np.mean(np.any(image[..., :3].astype(int) < 245, axis=-1)))


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.any(np.abs(a[..., :3].astype(int) - b[..., :3].astype(int)) > 24, axis=-1)))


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


@pytest.fixture
def panel(tube, tube_binding, renderer, tmp_path):
    mesh, skeleton = tube
    p = PosePanel(
        tube_binding, skeleton, bones=["bone1", "bone2"], renderer=renderer, export_dir=tmp_path, idle_delay=0.05
    )
    yield p
    p.close()


# ------------------------------------------------------------- quaternions shown
def test_joint_rotation_is_rest_times_bend_times_twist():
    rest = quat.from_axis_angle((0.3, 1.0, -0.2), 0.7)
    q = joint_rotation(rest, bend_x=30.0, bend_z=-45.0, twist=80.0)
    bend = quat.multiply(quat.from_axis_angle(X, np.radians(30.0)), quat.from_axis_angle(Z, np.radians(-45.0)))
    twist = quat.from_axis_angle(Y, np.radians(80.0))
    np.testing.assert_allclose(q, quat.multiply(quat.multiply(rest, bend), twist), atol=1e-12)
    np.testing.assert_allclose(quat.norm(q), 1.0)
    # the twist turns the bone about its own axis: the bone direction ignores it
    direction = quat.rotate(Y, q)
    np.testing.assert_allclose(direction, quat.rotate(Y, quat.multiply(rest, bend)), atol=1e-12)


def test_format_quaternion_is_w_first_without_negative_zero():
    assert format_quaternion([1.0, -0.0, 0.0004, -0.25]) == "(1.000, 0.000, 0.000, -0.250)"


def test_readout_shows_the_composed_quaternion(tube):
    _, skeleton = tube
    controls = PoseControls(skeleton, bones=["bone1"])
    controls.set_angles("bone1", bend_x=20.0, bend_z=10.0, twist=-35.0)
    expected = joint_rotation(skeleton.rotation("bone1"), 20.0, 10.0, -35.0)
    np.testing.assert_allclose(controls.rotation("bone1"), expected)
    html = controls.readouts["bone1"].value
    assert format_quaternion(expected) in html
    assert format_quaternion(skeleton.rotation("bone1")) in html
    rotations = controls.rotations()
    np.testing.assert_allclose(rotations[skeleton.index("bone1")], expected)
    np.testing.assert_allclose(rotations[skeleton.index("bone0")], skeleton.rotation("bone0"))
    posed = skeleton.copy()
    posed.set_rotation("bone1", expected)
    np.testing.assert_allclose(controls.pose().tails, posed.forward_kinematics().tails, atol=1e-12)


def test_rotations_follow_every_slider_move_of_every_bone(tube):
    _, skeleton = tube
    bones = ["bone1", "bone2"]
    controls = PoseControls(skeleton, bones=bones)
    rng = np.random.default_rng(4)
    for step in range(16):
        bone = bones[step % 2]
        if step % 4 == 3:  # a single slider, moved back to where it was two steps ago
            slider = controls.sliders[bone]["twist"]
            slider.value = slider.value + 5.0
            slider.value = slider.value - 5.0
        else:
            controls.set_angles(bone, *rng.uniform(-170.0, 170.0, 3).round())
        rotations = controls.rotations()
        for name in bones:
            expected = joint_rotation(skeleton.rotation(name), *controls.angles(name))
            np.testing.assert_allclose(rotations[skeleton.index(name)], expected, atol=1e-12)
            np.testing.assert_allclose(controls.rotation(name), expected, atol=1e-12)
        rotations[:] = 0.0  # the caller's array is a copy
        np.testing.assert_allclose(quat.norm(controls.rotations()), 1.0)


def test_jpeg_of_an_opaque_frame_is_libjpegs_jpeg_of_its_rgb_pixels():
    y, x = np.mgrid[0:40, 0:64]
    frame = np.stack([4 * x, 6 * y, (x * y) % 256, np.full_like(x, 255)], axis=-1).astype(np.uint8)
    for image in (frame, frame[:, ::-1]):  # also a view that is not contiguous
        expected = io.BytesIO()
        Image.fromarray(np.array(image[..., :3])).save(expected, format="JPEG", quality=85)
        assert encode_frame(image, "jpeg") == expected.getvalue()


def test_pose_controls_reject_unknown_bones(tube):
    _, skeleton = tube
    with pytest.raises(KeyError, match="nose"):
        PoseControls(skeleton, bones=["nose"])


def test_observers_run_once_per_set_angles_and_reset(tube):
    _, skeleton = tube
    controls = PoseControls(skeleton)
    calls = []
    controls.observe(lambda: calls.append(1))
    controls.set_angles("bone1", 10.0, 20.0, 30.0)
    controls.reset()
    assert len(calls) == 2
    assert controls.angles("bone1") == (0.0, 0.0, 0.0)


# ----------------------------------------------------------------- the worker
def test_worker_coalesces_to_the_latest_state():
    seen = []
    started = threading.Event()

    def work(state):
        started.set()
        time.sleep(0.05)
        seen.append(state)

    worker = LatestValueWorker(work, idle_delay=0.0)
    try:
        worker.submit(0)
        started.wait(5)
        for i in range(1, 50):
            worker.submit(i)
        assert worker.wait(10)
        assert seen[-1] == 49
        assert len(seen) <= 3
        assert worker.submitted == 50
        assert worker.runs == len(seen)
    finally:
        worker.close()


def test_worker_sharpens_once_the_requests_rest():
    log = []
    worker = LatestValueWorker(
        lambda s: (log.append(("run", s)), time.sleep(0.02)), on_idle=lambda: log.append(("idle",)), idle_delay=0.2
    )
    try:
        worker.submit("first")
        assert worker.wait(5)
        assert log == [("run", "first"), ("idle",)]
        worker.submit("a")
        time.sleep(0.05)
        worker.submit("b")
        assert worker.wait_drawn(5)
        assert log[-1] == ("run", "b")
        assert not worker.idle()
        assert worker.wait(5)
        assert log[2:] == [("run", "a"), ("run", "b"), ("idle",)]
    finally:
        worker.close()


def test_busy_factor_is_the_load_average_per_core_and_at_least_one(monkeypatch):
    from skinlab.ui import _worker

    monkeypatch.setattr(_worker.os, "cpu_count", lambda: 2)
    for load, factor in [(10.0, 5.0), (3.0, 1.5), (0.4, 1.0)]:
        monkeypatch.setattr(_worker.os, "getloadavg", lambda load=load: (load, 0.0, 0.0))
        assert _worker.busy_factor() == factor

    def unknown():
        raise OSError("no load average here")

    monkeypatch.setattr(_worker.os, "getloadavg", unknown)
    assert _worker.busy_factor() == 1.0


def test_on_a_busy_machine_the_sharp_frame_waits_longer(monkeypatch):
    from skinlab.ui import _worker

    monkeypatch.setattr(_worker, "busy_factor", lambda: 6.0)
    ran, idled = [], []
    worker = LatestValueWorker(lambda s: ran.append(time.monotonic()), on_idle=lambda: idled.append(time.monotonic()))
    try:
        worker.submit("step")
        assert worker.wait(10)
        assert idled[0] - ran[0] >= 6.0 * 0.25 - 0.01  # the default idle_delay, stretched
    finally:
        worker.close()


def test_worker_reports_errors_and_keeps_going():
    errors = []

    def work(state):
        if state == "bad":
            raise ValueError("broken state")

    worker = LatestValueWorker(work, on_error=lambda exc, text: errors.append((exc, text)), idle_delay=0.0)
    try:
        worker.submit("bad")
        assert worker.wait(5)
        worker.submit("good")
        assert worker.wait(5)
        assert worker.runs == 2
        assert isinstance(worker.last_error, ValueError)
        assert "broken state" in errors[0][1]
        worker.close()
        with pytest.raises(RuntimeError, match="closed"):
            worker.submit("late")
    finally:
        worker.close()


# ----------------------------------------------------------------- pose panel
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


# --------------------------------------------------------------- binding panel
def test_binding_controls_ranges_and_colour_spec():
    controls = BindingControls(["a", "b"], exponent=2.0)
    assert controls.exponent.min == -2 and controls.exponent.max == 3 and controls.exponent.base == 2
    assert 2.0**controls.exponent.min == 0.25 and 2.0**controls.exponent.max == 8.0
    stops = 2.0 ** np.arange(controls.exponent.min, controls.exponent.max + 1e-9, controls.exponent.step)
    for thesis_exponent in (0.5, 1.0, 2.0):
        assert thesis_exponent in stops
    assert controls.weight_bone.disabled
    controls.color.value = "weight"
    controls.weight_bone.value = "b"
    assert not controls.weight_bone.disabled
    assert controls.color_spec() == ("weight", "b")
    assert controls.options()["bones_per_vertex"] == 4


def test_binding_cache_memoises_by_k_and_exponent(tube):
    mesh, skeleton = tube
    cache = BindingCache(mesh, skeleton, maxsize=2)
    a = cache.get(2, 1.0)
    assert cache.get(2, 1.0000000000001) is a
    b = cache.get(4, 2.0)
    assert (a.bones_per_vertex, a.exponent, b.bones_per_vertex) == (2, 1.0, 3)
    cache.get(1, 0.5)
    assert len(cache) == 2
    assert cache.get(2, 1.0) is not a
    assert (cache.hits, cache.misses) == (1, 4)


def test_binding_cache_keys_on_the_method(tube):
    mesh, skeleton = tube
    cache = BindingCache(mesh, skeleton)
    distance, heat = cache.get(4, 2.0), cache.get(4, 2.0, "heat")
    assert (distance.method, heat.method) == ("distance", "heat")
    assert not np.array_equal(distance.weights, heat.weights)
    assert cache.get(4, 0.5, "heat") is heat  # bone heat has no exponent
    assert cache.get(4, 2.0, "geodesic").method == "geodesic"
    with pytest.raises(ValueError, match="method: expected one of 'distance', 'geodesic', 'heat', got 'bbw'"):
        cache.get(4, 2.0, "bbw")


def test_binding_controls_method_dropdown_disables_the_exponent_for_heat():
    controls = BindingControls(["a", "b"], method="geodesic")
    assert controls.options()["method"] == "geodesic" and not controls.exponent.disabled
    seen = []
    controls.observe(lambda: seen.append(controls.options()["method"]))
    controls.method.value = "heat"
    assert controls.exponent.disabled and seen == ["heat"]
    with pytest.raises(ValueError, match="method: expected one of"):
        BindingControls(["a"], method="nearest")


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


# ------------------------------------------------------------ comparison panel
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


# ------------------------------------------------------------------ three view
def test_xyzw_round_trip_and_three_js_rotation():
    rng = np.random.default_rng(4)
    q = quat.normalize(rng.normal(size=(50, 4)))
    xyzw = quat.to_xyzw(q)
    np.testing.assert_array_equal(xyzw[:, 3], q[:, 0])
    np.testing.assert_array_equal(quat.from_xyzw(xyzw), q)
    v = rng.normal(size=(50, 3))
    np.testing.assert_allclose(apply_xyzw(v, xyzw), quat.rotate(v, q), atol=1e-12)


def test_three_view_bones_use_quaternions(tube, tube_binding, tmp_path):
    _, skeleton = tube
    view = ThreeView(tube_binding, skeleton, bones=["bone1"], export_dir=tmp_path, idle_delay=0.05)
    try:
        view.controls.set_angles("bone1", bend_x=40.0, bend_z=-30.0, twist=25.0)
        assert view.wait(10)
        pose = view.controls.pose()
        for i, bone in enumerate(view.bone_objects):
            position, quaternion, scale = bone_transform(pose, i)
            np.testing.assert_allclose(bone.quaternion, quat.to_xyzw(pose.orientations[i]), atol=1e-12)
            np.testing.assert_allclose(quat.from_xyzw(bone.quaternion), pose.orientations[i], atol=1e-12)
            np.testing.assert_allclose(bone.position, pose.heads[i], atol=1e-12)
            # what three.js computes for the tip of the unit bone shape lands on the bone's tail
            tip = np.asarray(bone.position) + apply_xyzw(np.asarray(bone.scale) * Y, np.asarray(bone.quaternion))
            np.testing.assert_allclose(tip, pose.tails[i], atol=1e-9)
            assert tuple(bone.rotation[:3]) == (0.0, 0.0, 0.0)
        positions, normals = skinlab.skin(tube_binding, pose)
        np.testing.assert_allclose(view.mesh.geometry.attributes["position"].array, positions, atol=1e-6)
        packed = view.mesh.geometry.attributes["normal"]
        assert packed.normalized and packed.array.dtype == np.int8
        np.testing.assert_allclose(packed.array / 127.0, normals, atol=0.5 / 127 + 1e-12)
        colors = view.mesh.geometry.attributes["color"].array
        np.testing.assert_allclose(colors, influence_colors(tube_binding))
        assert view.last_error is None
    finally:
        view.close()


def test_three_view_follows_a_binding_panel(tube, renderer, tmp_path):
    mesh, skeleton = tube
    panel = BindingPanel(mesh, skeleton, bones=["bone1"], renderer=renderer, export_dir=tmp_path)
    view = ThreeView(panel, export_dir=tmp_path, idle_delay=0.05)
    try:
        assert view.controls is panel.controls
        panel.binding_controls.bones_per_vertex.value = 1
        panel.controls.set_angles("bone1", bend_z=50.0)
        assert view.wait(10) and panel.wait(10)
        binding = panel.current_binding()
        positions, _ = skinlab.skin(binding, panel.controls.pose())
        np.testing.assert_allclose(view.mesh.geometry.attributes["position"].array, positions, atol=1e-6)
        np.testing.assert_allclose(view.mesh.geometry.attributes["color"].array, influence_colors(binding))
        view.show_bones.value = False
        assert not any(bone.visible for bone in view.bone_objects)
        path = view.export()
        assert path.name == "three-001.png" and str(path) in view.status.value
        assert coverage(decode(path.read_bytes())) > 0.02
    finally:
        view.close()
        panel.close()


def test_three_view_sends_its_update_follow_delay_after_the_panels_image(panel, tmp_path):
    with pytest.raises(ValueError, match="follow_delay"):
        ThreeView(panel, export_dir=tmp_path, follow_delay=-1.0)
    view = ThreeView(panel, export_dir=tmp_path, follow_delay=0.4)
    sent = {}
    panel.image.observe(lambda _: sent.setdefault("image", time.monotonic()), names="value")
    view._position.observe(lambda _: sent.setdefault("view", time.monotonic()), names="array")
    try:
        panel.controls.sliders["bone1"]["bend_z"].value = 40.0
        assert view.wait(10) and panel.wait(10)
        assert sent["view"] - sent["image"] >= 0.4
        np.testing.assert_allclose(
            view._position.array, skinlab.skin(panel.current_binding(), panel.controls.pose())[0], atol=1e-5
        )
    finally:
        view.close()


def test_three_view_camera_looks_at_the_model_centre(tube, tube_binding, tmp_path):
    mesh, skeleton = tube
    view = ThreeView(tube_binding, skeleton, export_dir=tmp_path)
    try:
        lower, upper = mesh.bounds()
        centre = 0.5 * (lower + upper)
        np.testing.assert_allclose(view.model.position, -centre)
        assert tuple(view.orbit.target) == (0.0, 0.0, 0.0)
        forward = apply_xyzw(np.array([0.0, 0.0, -1.0]), np.asarray(view.camera.quaternion))
        to_centre = -np.asarray(view.camera.position) / np.linalg.norm(view.camera.position)
        np.testing.assert_allclose(forward, to_centre, atol=1e-9)
        camera = view.view_camera()
        np.testing.assert_allclose(camera.target, centre, atol=1e-12)
        np.testing.assert_allclose(camera.eye, np.asarray(view.camera.position) + centre, atol=1e-9)
    finally:
        view.close()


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


def test_camera_from_eye_inverts_the_orbit_camera():
    camera = Camera(azimuth=-70.0, elevation=25.0, distance=3.0, target=(0.1, 0.9, -0.2))
    again = camera_from_eye(camera.eye, camera.target, camera.fov)
    assert again.azimuth == pytest.approx(-70.0)
    assert again.elevation == pytest.approx(25.0)
    assert again.distance == pytest.approx(3.0)


# ----------------------------------------------------------------- figures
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


def test_panel_displays_as_its_widget(panel):
    bundle = panel._repr_mimebundle_()
    assert "application/vnd.jupyter.widget-view+json" in bundle
    assert bundle["application/vnd.jupyter.widget-view+json"]["model_id"] == panel.widget.model_id
    assert Path(panel.export_dir).is_dir()


def test_three_view_and_pose_sliders_work_on_an_imported_rig(tmp_path):
    rig = skinlab.sample("fox")
    view = ThreeView(
        rig.binding, rig.skeleton, bones=["b_Neck_04", "b_Tail01_012"], export_dir=tmp_path, idle_delay=0.05
    )
    try:
        view.controls.set_angles("b_Tail01_012", bend_x=30.0, twist=20.0)
        assert view.wait(10)
        pose = view.controls.pose()
        assert not np.allclose(pose.tails, rig.skeleton.forward_kinematics().tails)
        positions, _ = skinlab.skin(rig.binding, pose)  # baked on the CPU: pythreejs cannot set bone inverses
        np.testing.assert_allclose(view.mesh.geometry.attributes["position"].array, positions, atol=1e-4)
        for i, bone in enumerate(view.bone_objects):
            tip = np.asarray(bone.position) + apply_xyzw(np.asarray(bone.scale) * Y, np.asarray(bone.quaternion))
            np.testing.assert_allclose(tip, pose.tails[i], atol=1e-6)
        assert view.last_error is None
    finally:
        view.close()
