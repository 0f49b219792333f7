"""The three.js view: bones as quaternions, following a panel, its camera, an imported rig."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from ipywidgets import Widget

import skinlab
from pixels import coverage, decode
from skinlab import quaternion as quat
from skinlab.render.camera import Camera
from skinlab.ui import BindingPanel
from skinlab.ui.threeview import ThreeView, apply_xyzw, bone_transform, camera_from_eye, influence_colors
from threejs import shown_positions

Y = np.eye(3)[1]
"""The bones' own axis."""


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
    view = ThreeView(tube_binding, skeleton, bones=["bone1"], skinning="vertices", export_dir=tmp_path, idle_delay=0.05)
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
        np.testing.assert_allclose(shown_positions(view), positions, atol=1e-5)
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
    view = ThreeView(panel, export_dir=tmp_path, follow_delay=0.4, skinning="vertices")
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


def test_camera_from_eye_inverts_the_orbit_camera():
    camera = Camera(azimuth=-70.0, elevation=25.0, distance=3.0, target=(0.1, 0.9, -0.2))
    again = camera_from_eye(camera.eye, camera.target, camera.fov)
    assert again.azimuth == pytest.approx(-70.0)
    assert again.elevation == pytest.approx(25.0)
    assert again.distance == pytest.approx(3.0)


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
        positions, _ = skinlab.skin(rig.binding, pose)
        np.testing.assert_allclose(shown_positions(view), positions, atol=1e-4)
        for i, bone in enumerate(view.bone_objects):
            tip = np.asarray(bone.position) + apply_xyzw(np.asarray(bone.scale) * Y, np.asarray(bone.quaternion))
            np.testing.assert_allclose(tip, pose.tails[i], atol=1e-6)
        assert view.last_error is None
    finally:
        view.close()


def test_a_skinned_mesh_view_sends_bones_not_vertices_and_three_js_draws_the_skinned_mesh(tube, tube_binding, tmp_path):
    _, skeleton = tube
    view = ThreeView(tube_binding, skeleton, bones=["bone1", "bone2"], export_dir=tmp_path, idle_delay=0.05)
    try:
        assert view.skinning == "bones" and len(view.skin_bones) == skeleton.n_bones
        rest = np.asarray(view.mesh.geometry.attributes["position"].array)
        sent = []
        for bone in view.skin_bones:
            bone.observe(lambda change: sent.append(change["name"]), names=["position", "quaternion"])
        view.mesh.geometry.attributes["position"].observe(lambda change: sent.append("vertices"), names="array")
        view.controls.set_angles("bone1", bend_x=40.0, bend_z=-30.0, twist=25.0)
        view.controls.set_angles("bone2", bend_z=60.0)
        assert view.wait(10)
        assert "vertices" not in sent and 0 < len(sent) <= 2 * skeleton.n_bones
        np.testing.assert_array_equal(view.mesh.geometry.attributes["position"].array, rest)
        expected = skinlab.skin(tube_binding, view.controls.pose(), normals=False)
        np.testing.assert_allclose(shown_positions(view), expected, atol=1e-5)
        assert view.last_error is None
    finally:
        view.close()


def test_an_affine_rig_keeps_sending_vertices(tmp_path):
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("upper", length=1.0, linear=np.diag([1.5, 0.8, 1.2]))
    skeleton.add_bone("lower", parent="upper", length=1.0, offset=(0.0, 1.0, 0.0))
    mesh, _ = skinlab.models.tube(n_bones=2)
    binding = skinlab.bind(mesh, skeleton)
    view = ThreeView(binding, skeleton, export_dir=tmp_path)
    try:
        assert view.skinning == "vertices" and view.skin_bones == []
        with pytest.raises(ValueError, match="rigid bind pose"):
            ThreeView(binding, skeleton, skinning="bones", export_dir=tmp_path)
    finally:
        view.close()


def _bytes_per_step(view, bone: str, monkeypatch) -> int:
    """JSON and binary bytes of every widget message one slider step sends (what goes over the comm)."""
    sent = []

    def counting(widget, msg, buffers=None):
        sent.append(len(json.dumps(msg, default=str)) + sum(memoryview(b).nbytes for b in buffers or []))

    monkeypatch.setattr(Widget, "_send", counting)
    view.controls.set_angles(bone, bend_x=35.0)
    assert view.wait(10)
    monkeypatch.undo()
    return sum(sent)


def test_a_slider_step_of_the_skinned_mesh_sends_a_fraction_of_the_vertex_bytes(
    tube, tube_binding, tmp_path, monkeypatch
):
    _, skeleton = tube
    views = {
        mode: ThreeView(tube_binding, skeleton, bones=["bone1"], skinning=mode, export_dir=tmp_path)
        for mode in ("vertices", "bones")
    }
    try:
        sizes = {mode: _bytes_per_step(view, "bone1", monkeypatch) for mode, view in views.items()}
        assert sizes["vertices"] > 12 * tube_binding.n_vertices  # float32 positions and int8 normals
        assert sizes["bones"] < sizes["vertices"] / 5
    finally:
        for view in views.values():
            view.close()
