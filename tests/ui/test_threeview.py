"""The three.js view: bones as quaternions, following a panel, its camera, an imported rig."""

from __future__ import annotations

import time

import numpy as np
import pytest

import skinlab
from pixels import coverage, decode
from skinlab import quaternion as quat
from skinlab.render.camera import Camera
from skinlab.ui import BindingPanel
from skinlab.ui.threeview import ThreeView, apply_xyzw, bone_transform, camera_from_eye, influence_colors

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
        positions, _ = skinlab.skin(rig.binding, pose)  # baked on the CPU: pythreejs cannot set bone inverses
        np.testing.assert_allclose(view.mesh.geometry.attributes["position"].array, positions, atol=1e-4)
        for i, bone in enumerate(view.bone_objects):
            tip = np.asarray(bone.position) + apply_xyzw(np.asarray(bone.scale) * Y, np.asarray(bone.quaternion))
            np.testing.assert_allclose(tip, pose.tails[i], atol=1e-6)
        assert view.last_error is None
    finally:
        view.close()
