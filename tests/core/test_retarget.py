"""Retargeting a motion onto another skeleton (skinlab.core.retarget)."""

import numpy as np
import pytest

import skinlab
from skinlab import quaternion as Q
from skinlab.core.retarget import leg_length, retarget
from skinlab.core.tracks import Track
from strategies import sheared_fox

CMU = skinlab.models.samples.sample_path("cmu_01_02")


def _poses(animation, skeleton):
    posed = skeleton.copy()
    for t in animation.times:
        animation.apply(posed, float(t), loop=False)
        yield posed.forward_kinematics()


def _own_timings():
    """A chain whose bones and root translation each have their own key times (as glTF files do)."""
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("root", length=0.5, rotation=Q.from_axis_angle([0, 0, 1], np.pi))  # a leg: tail below
    skeleton.add_bone("arm", parent="root", length=0.4, offset=[0.1, 0.5, 0.0])
    rng = np.random.default_rng(5)
    rotations = {
        "root": Track([0.0, 0.4, 1.0], Q.normalize(rng.normal(size=(3, 4))), "step"),
        "arm": Track([0.3, 0.7], Q.normalize(rng.normal(size=(2, 4)))),
    }
    translations = {"root": Track([0.1, 0.9], rng.normal(size=(2, 3)), "linear")}
    return skeleton, skinlab.SkeletonAnimation.from_tracks(skeleton.names, rotations, translations)


@pytest.mark.parametrize("which", ["cmu", "humanoid", "own timings"])
def test_retargeting_onto_the_same_skeleton_is_the_identity(which):
    if which == "cmu":
        rig = skinlab.load_bvh(CMU)
        skeleton, animation = rig.skeleton, rig.animation
    elif which == "own timings":  # the result is keyed together at every track's key times
        skeleton, animation = _own_timings()
    else:
        _, skeleton = skinlab.models.humanoid(2000)
        animation = skinlab.walk_cycle(skeleton)
    same = retarget(animation, skeleton, skeleton, {n: n for n in skeleton.names})
    np.testing.assert_array_equal(same.times, animation.times)
    assert same.translated == animation.translated
    for expected, got in zip(_poses(animation, skeleton), _poses(same, skeleton)):
        np.testing.assert_allclose(got.heads, expected.heads, atol=1e-9)
        np.testing.assert_allclose(np.abs(np.sum(got.orientations * expected.orientations, axis=1)), 1.0, atol=1e-9)


def test_a_motion_moves_between_a_sheared_rig_and_its_rigid_twin_unchanged(tmp_path):
    # the spine's uneven scale is a static linear map: it changes neither the joints' rest
    # rotations nor the bones' offsets, so retargeting either way keeps every joint's rotation
    plain = skinlab.load_gltf(skinlab.models.sample_path("fox_gltf"))
    sheared = skinlab.load_gltf(sheared_fox(tmp_path))
    assert sheared.skeleton.has_linear and not plain.skeleton.has_linear
    names = {n: n for n in plain.skeleton.names}
    expected = list(_poses(plain.animations["Run"], plain.skeleton))
    for source, target in ((sheared, plain), (plain, sheared)):
        moved = retarget(source.animations["Run"], source.skeleton, target.skeleton, names)
        for want, got in zip(expected, _poses(moved, target.skeleton)):
            np.testing.assert_allclose(np.abs(np.sum(got.joint_orientations * want.joint_orientations, axis=1)), 1.0)
            np.testing.assert_allclose(got.heads[0], want.heads[0], atol=1e-9)
    stretched = sheared.skeleton.forward_kinematics()  # the target's own shear shows in its pose
    assert stretched.linear is not None and not np.allclose(stretched.heads, plain.skeleton.forward_kinematics().heads)


def _arm(rest_angle):
    """A shoulder with an arm pointing sideways (+X) turned down by ``rest_angle`` at rest."""
    skeleton = skinlab.Skeleton(root_position=(0.0, 1.0, 0.0))
    skeleton.add_bone("body", length=0.5)
    sideways = Q.from_axis_angle([0, 0, 1], -np.pi / 2 - rest_angle)
    skeleton.add_bone("arm", parent="body", length=0.6, rotation=sideways)
    return skeleton


def test_a_t_pose_motion_drives_an_a_pose_skeleton_by_direction():
    source, target = _arm(0.0), _arm(np.radians(45.0))
    animation = skinlab.SkeletonAnimation(source.names)
    for k, down in enumerate(np.radians([0.0, 30.0, 90.0])):
        posed = source.copy()
        posed.set_rotation("arm", Q.multiply(source.rotation("arm"), Q.from_axis_angle([0, 0, 1], -down)))
        animation.add_key(float(k), posed)
    moved = retarget(animation, source, target, {"body": "body", "arm": "arm"})
    for a, b in zip(_poses(animation, source), _poses(moved, target)):
        np.testing.assert_allclose(_arm_direction(b), _arm_direction(a), atol=1e-12)


def _arm_direction(pose):
    return (pose.tails[1] - pose.heads[1]) / np.linalg.norm(pose.tails[1] - pose.heads[1])


def test_root_motion_scales_with_leg_length():
    rig = skinlab.load_bvh(CMU)
    source, animation = rig.skeleton, rig.animation
    bigger = skinlab.load_bvh(CMU, scale=2.0).skeleton
    moved = retarget(animation, source, bigger, {n: n for n in source.names})
    np.testing.assert_allclose(leg_length(bigger), 2 * leg_length(source))
    np.testing.assert_allclose(moved.translations, 2 * animation.translations, atol=1e-9)


def test_a_mocap_clip_drives_the_humanoid():
    rig = skinlab.load_bvh(CMU)
    source, animation = rig.skeleton, rig.animation
    _, humanoid = skinlab.models.humanoid(2000)
    names = {
        "Hips": "hips", "LowerBack": "spine", "Spine1": "chest", "Neck1": "neck", "Head": "head",
        "LeftUpLeg": "thigh_l", "LeftLeg": "shin_l", "LeftFoot": "foot_l",
        "RightUpLeg": "thigh_r", "RightLeg": "shin_r", "RightFoot": "foot_r",
        "LeftArm": "upper_arm_l", "LeftForeArm": "forearm_l", "RightArm": "upper_arm_r", "RightForeArm": "forearm_r",
    }  # fmt: skip
    moved = retarget(animation, source, humanoid, names)
    assert moved.names == humanoid.names and moved.translated == ("hips",)
    poses = list(_poses(moved, humanoid))
    assert all(np.all(np.isfinite(p.heads)) for p in poses)
    np.testing.assert_allclose(np.linalg.norm(moved.rotations, axis=2), 1.0)


def test_bad_maps():
    rig = skinlab.load_bvh(CMU)
    skeleton, animation = rig.skeleton, rig.animation
    with pytest.raises(KeyError, match="no bone called 'Tail'"):
        retarget(animation, skeleton, skeleton, {"Tail": "Hips"})
    with pytest.raises(ValueError, match="two source bones map to the same target bone"):
        retarget(animation, skeleton, skeleton, {"Hips": "Hips", "LowerBack": "Hips"})
    with pytest.raises(TypeError, match="names"):
        retarget(animation, skeleton, skeleton, [("Hips", "Hips")])


def test_a_source_standing_on_its_root_moves_the_target_root_unscaled():
    """A chain whose root is its lowest joint has no leg length: the root moves as the source's does."""
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("root", length=1.0)
    skeleton.add_bone("top", parent="root", length=1.0)
    translations = {"root": Track([0.0, 1.0], [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]], "linear")}
    still = {name: Track([0.0, 1.0], [Q.identity(), Q.identity()]) for name in skeleton.names}
    animation = skinlab.SkeletonAnimation.from_tracks(skeleton.names, still, translations)
    assert leg_length(skeleton) == 0.0
    moved = retarget(animation, skeleton, skeleton.copy(), {"root": "root", "top": "top"})
    posed = skeleton.copy()
    moved.apply(posed, 1.0, loop=False)
    np.testing.assert_allclose(posed.forward_kinematics().heads[0], [0.5, 0.0, 0.0], atol=1e-12)
