"""The live inverse-kinematics panel without a browser: sliders set as the browser would, images checked with numpy."""

from __future__ import annotations

import re

import numpy as np
import pytest

import skinlab
from pixels import decode
from skinlab import models
from skinlab.ui import IKControls, IKPanel, ThreeView
from skinlab.ui.threeview import bone_transform
from strategies import sheared_fox
from threejs import shown_positions

RAISED_HAND = (0.5, 1.3, 0.3)
"""In front of the left shoulder, within the arm's reach and its limits."""
HAND_ON_HIP = (0.3, 0.95, 0.12)
"""The left hand lowered to the hip: the arm moves across the image (the camera looks at the front)."""


@pytest.fixture(scope="module")
def humanoid():
    mesh, skeleton = models.humanoid(2000)
    return skinlab.bind(mesh, skeleton), skeleton, models.humanoid_limits(skeleton)


@pytest.fixture
def panel(humanoid, renderer, tmp_path):
    binding, skeleton, limits = humanoid
    p = IKPanel(binding, skeleton, limits=limits, renderer=renderer, export_dir=tmp_path, idle_delay=0.05)
    yield p
    p.close()


def near_segments(points_a, points_b, shape, radius):
    """Pixels within ``radius`` of the 2-D segments ``a[i] -> b[i]``, shape (h, w) bool."""
    rows, cols = np.mgrid[0 : shape[0], 0 : shape[1]]
    pixels = np.stack([cols + 0.5, rows + 0.5], axis=-1).reshape(-1, 1, 2)
    a, b = points_a[None], points_b[None]
    ab = b - a
    s = np.clip(np.sum((pixels - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-12), 0, 1)
    distance = np.linalg.norm(pixels - (a + s[..., None] * ab), axis=-1).min(axis=1)
    return (distance <= radius).reshape(shape)


def arm_region(panel, pose, shape, radius):
    """Pixels within ``radius`` of the left arm's bones (upper arm to the fingers' tips) in ``pose``."""
    arm = [
        i
        for i, name in enumerate(pose.names)
        if name.endswith("_l") and name in panel.controls.skeleton.subtree("upper_arm_l")
    ]
    camera = panel.camera()
    heads = camera.project(pose.heads[arm], shape[1], shape[0])
    tails = camera.project(pose.tails[arm], shape[1], shape[0])
    return near_segments(heads, tails, shape, radius)


def test_the_panel_follows_a_target_slider_where_the_arm_is(panel):
    before = decode(panel.image.value)
    pose_before = panel.controls.pose()
    panel.controls.set_target(*HAND_ON_HIP)
    assert panel.wait(20)
    assert panel.last_error is None and panel.image.format == "png"
    after = decode(panel.image.value)
    pose_after = panel.controls.pose()
    changed = np.any(np.abs(after[..., :3].astype(int) - before[..., :3].astype(int)) > 40, axis=-1)
    # the arm moved: a visible share of the image changed, and (almost) all of it where the
    # left arm was or is now; the legs and the right arm, far from both, did not change
    assert changed.mean() > 0.01
    arm = arm_region(panel, pose_before, changed.shape, 14) | arm_region(panel, pose_after, changed.shape, 14)
    assert changed[arm].sum() > 0.95 * changed.sum()
    hand_tip = pose_after.tails[pose_after.index("hand_l")]
    np.testing.assert_allclose(hand_tip, HAND_ON_HIP, atol=1e-6)
    camera = panel.camera()
    for bone in ("shin_r", "forearm_r", "thigh_l"):
        i = pose_after.index(bone)
        middle = camera.project(0.5 * (pose_after.heads[i : i + 1] + pose_after.tails[i : i + 1]), *changed.shape[::-1])
        c, r = middle[0].astype(int)
        assert not changed[max(r - 3, 0) : r + 4, max(c - 3, 0) : c + 4].any()


def test_the_readout_gives_the_solvers_iterations_and_error(panel, humanoid):
    _, skeleton, limits = humanoid
    controls = panel.controls
    controls.method.value = "ccd"
    controls.set_target(*RAISED_HAND)
    text = re.sub("<[^>]+>", "", controls.readout.value)
    # an independent solve of the same chain from the bind pose gives the numbers shown
    solved = skeleton.copy()
    expected = skinlab.ik.solve(solved, "hand_l", RAISED_HAND, chain_length=3, method="ccd", limits=limits)
    end = solved.forward_kinematics().tails[solved.index("hand_l")]
    assert expected.error == pytest.approx(np.linalg.norm(end - RAISED_HAND), abs=1e-15)
    shown = re.search(r"ccd with limits: (\d+) iterations?, error ([0-9.e+-]+), reached", text)
    assert shown is not None
    assert int(shown.group(1)) == expected.iterations
    assert float(shown.group(2)) == pytest.approx(expected.error, rel=0.01, abs=1e-18)
    assert "upper_arm_l → forearm_l → hand_l" in text
    controls.use_limits.value = False
    controls.set_target(x=-0.9, y=2.2, z=0.9)
    text = re.sub("<[^>]+>", "", controls.readout.value)
    assert text.startswith("ccd: 1 iteration, ") and "out of reach" in text


def test_limits_switch_and_solver_choice_reach_the_skeleton(panel, humanoid):
    _, _, limits = humanoid
    controls = panel.controls
    controls.effector.value = "left foot"
    bind = controls.skeleton.forward_kinematics()
    np.testing.assert_allclose(controls.target(), bind.tails[bind.index("foot_l")])
    assert controls.result().iterations == 0 and controls.result().reached
    for method in ("fabrik", "ccd", "two_bone"):
        controls.method.value = method
        controls.set_target(x=0.15, y=0.3, z=0.3)
        result = controls.result()
        assert result.reached
        assert result.bones == (("thigh_l", "shin_l") if method == "two_bone" else ("thigh_l", "shin_l", "foot_l"))
        rotations = controls.rotations()
        names = controls.skeleton.names
        for bone in result.bones:
            assert limits[bone].violation(rotations[names.index(bone)]) < 1e-7
        # with limits the knee folds the natural way: the shin's hinge angle is negative
        assert limits["shin_l"].angle(rotations[names.index("shin_l")]) < 0.0


def test_the_three_view_follows_the_ik_panel(panel, tmp_path):
    view = ThreeView(panel, export_dir=tmp_path, idle_delay=0.05)
    try:
        assert view.controls is panel.controls
        panel.controls.set_target(*RAISED_HAND)
        assert view.wait(20) and panel.wait(20)
        pose = panel.controls.pose()
        positions, _ = skinlab.skin(panel.current_binding(), pose)
        np.testing.assert_allclose(shown_positions(view), positions, atol=1e-5)
        i = pose.index("forearm_l")
        assert view.bone_objects[i].quaternion == bone_transform(pose, i)[1]
    finally:
        view.close()


def test_controls_check_their_arguments(humanoid):
    _, skeleton, _ = humanoid
    with pytest.raises(TypeError, match="skeleton: expected Skeleton"):
        IKControls("humanoid")
    with pytest.raises(ValueError, match="method: expected one of"):
        IKControls(skeleton, method="jacobian")
    with pytest.raises(ValueError, match="chain_length: 'hand_l' has only"):
        IKControls(skeleton, {"hand": ("hand_l", 12)})
    controls = IKControls(skeleton)
    assert controls.use_limits.disabled and not controls.use_limits.value


def test_a_rig_that_is_not_the_humanoid_needs_its_own_effectors_and_a_rigid_skeleton(tmp_path):
    rig = skinlab.load_gltf(models.sample_path("fox_gltf"))
    with pytest.raises(ValueError, match=re.escape("effectors: the default effectors are the humanoid's")):
        IKControls(rig.skeleton)
    controls = IKControls(rig.skeleton, {"front paw": ("b_LeftHand_011", 3)})
    assert controls.effectors == {"front paw": ("b_LeftHand_011", 3)}
    sheared = skinlab.load_gltf(sheared_fox(tmp_path))
    with pytest.raises(ValueError, match="skeleton: has linear maps"):
        IKControls(sheared.skeleton, {"front paw": ("b_LeftHand_011", 3)})
