"""skinlab.ui.timeline: the timeline panel (record keys, play) and the frame player."""

from __future__ import annotations

import json

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab.core.validation import MAX_FPS
from skinlab.render import media
from skinlab.ui.timeline import FramePlayer, TimelinePanel
from strategies import sheared_fox


@pytest.fixture
def tube():
    mesh, skeleton = models.tube()
    return skinlab.bind(mesh, skeleton), skeleton


@pytest.fixture
def panel(renderer, tube, tmp_path):
    binding, skeleton = tube
    panel = TimelinePanel(
        binding, skeleton, bones=["bone1"], length=2.0, fps=10, renderer=renderer, export_dir=tmp_path
    )
    yield panel
    panel.close()


def test_the_panel_starts_with_the_slider_pose_and_no_keys(panel):
    assert panel.showing == "pose"
    assert panel.animation.n_keys == 0
    assert "no keys yet" in panel.keys.value
    assert panel.frame().shape == (256, 256, 4)
    assert panel.play.max == 19 and panel.time_slider.max == 2.0


def test_record_keys_and_play_them_back(panel):
    panel.record_key(0.0)
    panel.controls.set_angles("bone1", bend_z=90.0)
    assert panel.showing == "pose"
    panel.set_time(1.0)
    panel.record_key()
    assert panel.animation.times.tolist() == [0.0, 1.0]
    assert panel.animation.loop_gap == pytest.approx(1.0)
    assert "keys at 0.00, 1.00 s" in panel.keys.value
    panel.set_time(0.5)
    assert panel.wait()
    assert panel.showing == "animation"
    halfway = panel.rotations_at(0.5)[1]
    assert np.allclose(halfway, skinlab.quaternion.from_axis_angle([0, 0, 1], np.radians(45)))
    assert "animation at 0.50 s (slerp)" in panel.keys.value
    assert panel.image.format == "png" and panel.status.value.startswith("recorded")
    rest = panel.rotations_at(2.0)[1]
    assert np.allclose(rest, [1, 0, 0, 0])


def test_the_play_widget_moves_the_time(panel):
    panel.record_key(0.0)
    panel.play.value = 5
    assert panel.time == pytest.approx(0.5)
    panel.time_slider.value = 1.2
    assert panel.play.value == 12
    assert panel.wait()


def test_recording_at_an_existing_time_replaces_the_key(panel):
    panel.record_key(0.5)
    panel.controls.set_angles("bone1", twist=30.0)
    panel.record_key(0.5)
    assert panel.animation.n_keys == 1
    assert np.allclose(panel.animation.rotations[0, 1], panel.controls.rotation("bone1"))


def test_delete_save_and_export(panel, tmp_path):
    panel.record_key(0.0)
    panel.record_key(1.0)
    panel.delete_key(1.0)
    assert panel.animation.times.tolist() == [0.0]
    saved = panel.save()
    assert saved.name == "timeline-001.json"
    assert json.loads(saved.read_text())["format"] == "skinlab-animation"
    exported = panel.export()
    assert exported.read_bytes().startswith(b"\x89PNG")


def test_button_errors_are_shown_not_raised(panel):
    panel.delete_button.click()
    assert "ValueError" in panel.status.value and "no key" in panel.status.value


def test_an_existing_animation_sets_the_timeline(renderer):
    mesh, skeleton = models.humanoid(600)
    binding = skinlab.bind(mesh, skeleton)
    walk = skinlab.walk_cycle(skeleton, duration=1.5)
    panel = TimelinePanel(binding, skeleton, walk, bones=["thigh_l"], renderer=renderer)
    try:
        assert panel.length == 1.5
        panel.set_time(0.3)
        panel.wait()
        assert panel.showing == "animation"
        assert panel.animation is walk and walk.n_keys == 8
    finally:
        panel.close()


def test_the_panel_rejects_mismatched_inputs(renderer, tube):
    binding, skeleton = tube
    other = skinlab.Skeleton()
    other.add_bone("arm")
    with pytest.raises(ValueError, match="bones differ"):
        TimelinePanel(binding, other, renderer=renderer)
    with pytest.raises(ValueError, match="bones differ"):
        TimelinePanel(binding, skeleton, skinlab.SkeletonAnimation(["arm"]), renderer=renderer)
    with pytest.raises(ValueError, match="fps"):
        TimelinePanel(binding, skeleton, fps=0, renderer=renderer)
    with pytest.raises(TypeError, match="fps"):
        TimelinePanel(binding, skeleton, fps="24", renderer=renderer)
    with pytest.raises(TypeError, match="length"):
        TimelinePanel(binding, skeleton, length="2", renderer=renderer)
    with pytest.raises(ValueError, match="interpolation"):
        TimelinePanel(binding, skeleton, interpolation="cubic", renderer=renderer)


def test_frame_player_swaps_pre_rendered_frames():
    frames = [np.full((8, 8, 3), value, dtype=np.uint8) for value in (0, 100, 200)]
    player = FramePlayer(frames, fps=5, labels=["a", "b", "c"])
    first = player.image.value
    player.slider.value = 2
    assert player.caption.value == "c" and player.image.value != first
    player.show(0)
    assert player.slider.value == 0 and player.image.value == first
    assert player.n_frames == 3 and player.play.max == 2 and player.play.interval == 200
    with pytest.raises(IndexError):
        player.show(3)
    with pytest.raises(ValueError):
        FramePlayer(frames, labels=["a"])
    with pytest.raises(ValueError):
        FramePlayer([])


def test_players_and_writers_share_one_frame_rate_limit(tmp_path):
    """FramePlayer, TimelinePanel and the GIF writer accept the same rates (core.validation.MAX_FPS)."""
    frames = [np.full((8, 8, 3), value, dtype=np.uint8) for value in (0, 200)]
    assert FramePlayer(frames, fps=MAX_FPS).play.interval == round(1000 / MAX_FPS)
    media.save_gif(frames, tmp_path / "fast.gif", fps=MAX_FPS)
    for write in (
        lambda fps: FramePlayer(frames, fps=fps),
        lambda fps: media.save_gif(frames, tmp_path / "x.gif", fps),
    ):
        with pytest.raises(ValueError, match="fps"):
            write(MAX_FPS * 1.01)
        with pytest.raises(ValueError, match="fps"):
            write(0)
        with pytest.raises(TypeError, match="fps"):
            write("12")


def test_an_imported_animation_plays_with_its_tracks_own_timing(renderer):
    rig = skinlab.sample("fox")
    walk = rig.animations["Walk"]
    panel = TimelinePanel(rig.binding, rig.skeleton, walk, renderer=renderer, loop=False)
    assert panel.interpolation.value == "own"
    for t in (0.0, 0.31, 0.7, 5.0):
        posed = rig.skeleton.copy()
        walk.apply(posed, t, loop=False)  # the Fox's skeleton has the animation's bone order
        np.testing.assert_allclose(panel.rotations_at(t), posed.rotations, rtol=0, atol=1e-15)
    panel.interpolation.value = "step"
    stepped = walk.sample(0.31, loop=False, interpolation="step")
    np.testing.assert_allclose(panel.rotations_at(0.31), stepped, rtol=0, atol=1e-15)


def test_the_timeline_draws_an_imported_animations_root_motion(renderer):
    rig = skinlab.sample("fox")
    walk = rig.animations["Walk"]
    assert walk.translated == ("b_Hip_01",)
    panel = TimelinePanel(rig.binding, rig.skeleton, walk, renderer=renderer, loop=False)
    panel.set_time(0.3)
    assert panel.wait() and panel.showing == "animation"
    posed = rig.skeleton.copy()
    walk.apply(posed, 0.3, loop=False)
    np.testing.assert_allclose(panel.skeleton_at(0.3).translation("b_Hip_01"), posed.translation("b_Hip_01"))
    camera = panel.camera_controls.camera(renderer.camera_for(rig.binding))
    expected = renderer.render(rig.binding, posed.forward_kinematics(), camera, color="influence", show_bones=True)
    np.testing.assert_array_equal(panel.render(), expected)
    still = rig.skeleton.copy()  # the same rotations with the hip at rest differ: the hip's motion is drawn
    still.set_rotations(posed.rotations)
    assert np.any(
        renderer.render(rig.binding, still.forward_kinematics(), camera, color="influence", show_bones=True) != expected
    )


def test_the_panel_plays_a_sheared_glTF_rig_with_the_palette_shader(renderer, tmp_path):
    rig = skinlab.load_gltf(sheared_fox(tmp_path))
    assert rig.skeleton.has_linear  # an affine rig: the quaternion shaders refuse it
    panel = TimelinePanel(rig.binding, rig.skeleton, rig.animations["Run"], renderer=renderer, export_dir=tmp_path)
    try:
        panel.set_time(0.3)
        posed = rig.skeleton.copy()
        rig.animations["Run"].apply(posed, 0.3)
        expected = renderer.render(
            rig.binding, posed.forward_kinematics(), panel._state()["camera"], method="palette", show_bones=True
        )
        np.testing.assert_array_equal(panel.render(), expected)
    finally:
        panel.close()
