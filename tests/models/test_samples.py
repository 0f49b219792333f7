"""The shipped sample rigs and clips (skinlab.models.samples), loaded by name."""

import numpy as np
import pytest

import skinlab
from skinlab.models import samples


def test_the_samples_are_the_models_layers_and_the_flat_name_is_the_same_function():
    assert skinlab.models.sample is samples.sample
    assert skinlab.sample is samples.sample
    assert samples.DATA == skinlab.models.sample_path("fox").parent
    assert samples.DATA.parts[-2:] == ("models", "data")


def test_a_gltf_sample_is_a_rig_and_a_bvh_sample_a_rig_without_a_mesh():
    rig = skinlab.models.sample("simple_skin")
    assert isinstance(rig, skinlab.Rig) and rig.skeleton.n_bones == 2
    clip = skinlab.models.sample("bvh_example")
    assert clip.parts == ("skeleton", "animations") and list(clip.animations) == ["example"]
    assert isinstance(clip.animation, skinlab.SkeletonAnimation) and clip.animation.names == clip.skeleton.names
    with pytest.warns(DeprecationWarning, match="use rig.skeleton and rig.animation"):
        skeleton, motion = clip  # the pair sample returned before, for one release
    assert skeleton is clip.skeleton and motion is clip.animation


def test_a_scale_goes_to_the_bvh_reader_and_a_gltf_sample_refuses_one():
    clip, small = skinlab.models.sample("bvh_example"), skinlab.models.sample("bvh_example", scale=0.5)
    np.testing.assert_allclose(small.skeleton.lengths, clip.skeleton.lengths * 0.5)
    with pytest.raises(TypeError, match="scale"):
        skinlab.models.sample("simple_skin", scale=2.0)


def test_an_unknown_sample_name_is_a_value_error_naming_the_argument():
    with pytest.raises(ValueError, match="name: expected one of"):
        skinlab.models.sample("dragon")
    with pytest.raises(ValueError, match="name: expected one of"):
        skinlab.models.sample_path("dragon")


def _walk():
    rig = skinlab.models.sample("cmu_walk")
    return rig.skeleton, rig.animation


def test_the_cmu_walk_is_three_seconds_at_30_frames_per_second_after_its_t_pose():
    skeleton, walk = _walk()
    assert skeleton.n_bones == 31 and walk.translated == ("Hips",)
    assert walk.n_keys == 91 and walk.frame_time == 0.0333332  # four of the source's 0.0083333 s frames
    np.testing.assert_allclose(walk.times, np.arange(91) * 0.0333332)
    # frame 0 is the conversion's T-pose, the same rotations as the 16-frame CMU clip's frame 0
    other = skinlab.models.sample("cmu_01_02").animation
    np.testing.assert_allclose(np.abs(np.sum(walk.rotations[0] * other.rotations[0], axis=1)), 1.0, atol=1e-12)
    # the captured frames move: the hips travel about 68 file units (3.4 m) forward, along +Z
    hips = walk.translations[:, 0]
    assert 60 < hips[-1, 2] - hips[1, 2] < 75 and np.all(np.diff(hips[1:, 2]) > 0)


def _heads(skeleton, animation, bones):
    posed, rows = skeleton.copy(), []
    for t in animation.times:
        animation.apply(posed, float(t), loop=False)
        heads = posed.forward_kinematics().heads
        rows.append([heads[skeleton.index(b)] for b in bones])
    return np.array(rows)  # (keys, bones, 3)


def _crossings(ahead):
    """Keys where the sign of ``ahead`` (left foot's lead over the right foot) flips."""
    return np.flatnonzero(np.diff(np.sign(ahead)) != 0)


def test_the_walk_retargeted_onto_the_humanoid_walks_forward_with_the_feet_taking_turns():
    source, walk = _walk()
    t_pose = source.copy()
    walk.apply(t_pose, walk.times[0], loop=False)
    _, humanoid = skinlab.models.humanoid(2000)
    moved = skinlab.retarget(walk, t_pose, humanoid, samples.CMU_TO_HUMANOID)
    target = _heads(humanoid, moved, ["hips", "foot_l", "foot_r"])[1:]  # the captured frames
    hips, left, right = target[:, 0], target[:, 1], target[:, 2]
    speed = (hips[-1, 2] - hips[0, 2]) / (moved.times[-1] - moved.times[1])
    assert 0.8 < speed < 1.6  # metres per second: a walk, forward (+Z, where the humanoid faces)
    assert np.ptp(hips[:, 0]) < 0.15 and np.ptp(hips[:, 1]) < 0.1  # straight, at a steady height
    ahead = left[:, 2] - right[:, 2]
    assert ahead.max() > 0.4 and ahead.min() < -0.4  # each foot a stride in front in turn
    # the feet change places at the same frames as the captured subject's (within one frame)
    captured = _heads(source, walk, ["LeftFoot", "RightFoot"])[1:]
    expected = _crossings(captured[:, 0, 2] - captured[:, 1, 2])
    got = _crossings(ahead)
    assert len(expected) >= 4 and len(got) == len(expected)
    assert np.all(np.abs(got - expected) <= 1)
