"""The humanoid's example clips (skinlab.models.clips): a walk and a wave, checked on two humanoids."""

import math

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab import quaternion as Q
from skinlab.models.clips import walk_cycle, wave


def two_bone_skeleton():
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("a", length=1.0)
    skeleton.add_bone("b", parent="a", length=0.5)
    return skeleton


def stick_humanoid():
    """A humanoid skeleton with the model's bone names, arms 30 degrees below horizontal and
    legs 6 degrees apart (as models.humanoid), built independently from head/tail points."""
    points = {
        "hips": (None, (0, 0.95, 0), (0, 1.04, 0)),
        "spine": ("hips", None, (0, 1.22, 0)),
        "chest": ("spine", None, (0, 1.42, 0)),
        "neck": ("chest", None, (0, 1.54, 0)),
        "head": ("neck", None, (0, 1.75, 0)),
    }
    arm = np.array([math.cos(math.radians(30)), -math.sin(math.radians(30)), 0.0])
    leg = np.array([math.sin(math.radians(6)), -math.cos(math.radians(6)), 0.0])
    for side, sign in (("_l", 1.0), ("_r", -1.0)):
        flip = np.array([sign, 1.0, 1.0])
        shoulder = np.array([0.165, 1.405, 0.0])
        hip = np.array([0.09, 0.9, 0.0])
        ankle = hip + 0.82 * leg
        points[f"clavicle{side}"] = ("chest", None, shoulder * flip)
        points[f"upper_arm{side}"] = (f"clavicle{side}", None, (shoulder + 0.28 * arm) * flip)
        points[f"forearm{side}"] = (f"upper_arm{side}", None, (shoulder + 0.54 * arm) * flip)
        points[f"hand{side}"] = (f"forearm{side}", None, (shoulder + 0.64 * arm) * flip)
        points[f"pelvis{side}"] = ("hips", None, hip * flip)
        points[f"thigh{side}"] = (f"pelvis{side}", None, (hip + 0.42 * leg) * flip)
        points[f"shin{side}"] = (f"thigh{side}", None, ankle * flip)
        points[f"foot{side}"] = (f"shin{side}", None, (np.array([ankle[0], 0.03, 0.125])) * flip)
    skeleton = skinlab.Skeleton((0.0, 0.95, 0.0))
    world, tails = {}, {}
    for name, (parent, head, tail) in points.items():
        head = np.asarray(head, float) if parent is None else tails[parent]
        tail = np.asarray(tail, float)
        orientation = Q.from_two_vectors([0.0, 1.0, 0.0], tail - head)
        relative = orientation if parent is None else Q.multiply(Q.conjugate(world[parent]), orientation)
        skeleton.add_bone(name, parent, float(np.linalg.norm(tail - head)), relative)
        world[name] = orientation
        tails[name] = tail
    return skeleton


@pytest.fixture(params=["stick", "model"], scope="module")
def humanoid_skeleton(request):
    """The test's own stick humanoid and skinlab.models.humanoid's skeleton."""
    return stick_humanoid() if request.param == "stick" else models.humanoid()[1]


def world_tails(skeleton):
    pose = skeleton.forward_kinematics()
    return {name: pose.tails[i] for i, name in enumerate(pose.names)}


def test_walk_cycle_alternates_legs_and_counter_swings_arms(humanoid_skeleton):
    skeleton = humanoid_skeleton.copy()
    walk = walk_cycle(skeleton)
    assert walk.duration == pytest.approx(1.0)
    assert walk.n_keys == 8
    rest = skeleton.copy()
    feet, hands = {}, {}
    for t in (0.25, 0.75):
        walk.apply(skeleton, t)
        tails = world_tails(skeleton)
        feet[t] = {side: tails[f"shin{side}"][2] for side in ("_l", "_r")}
        hands[t] = {side: tails[f"forearm{side}"][2] for side in ("_l", "_r")}
    # Left foot forward (+Z) while the right is back, then the other way round.
    assert feet[0.25]["_l"] > 0.2 > -0.2 > feet[0.25]["_r"]
    assert feet[0.75]["_r"] > 0.2 > -0.2 > feet[0.75]["_l"]
    # Each arm swings opposite to the leg on its side.
    assert hands[0.25]["_r"] > hands[0.25]["_l"] + 0.2
    assert hands[0.75]["_l"] > hands[0.75]["_r"] + 0.2
    # The hands hang below the shoulders; bones that are not animated keep their rest rotation.
    assert max(world_tails(skeleton)[f"hand{s}"][1] for s in ("_l", "_r")) < 1.0
    for name in ("head", "neck", "hand_l", "clavicle_r", "spine"):
        np.testing.assert_allclose(skeleton.rotation(name), rest.rotation(name), atol=1e-12)
    # Bone lengths never change: the knee stays 0.42 below the hip joint.
    pose = skeleton.forward_kinematics()
    np.testing.assert_allclose(pose.lengths, rest.forward_kinematics().lengths)


def test_walk_composes_with_the_rest_rotations():
    """Same walk in world terms, whatever the skeleton's rest rolls about the bone axes."""
    skeleton = stick_humanoid()
    rolled = stick_humanoid()
    rng = np.random.default_rng(3)
    rolls = Q.from_axis_angle([0.0, 1.0, 0.0], rng.uniform(-np.pi, np.pi, rolled.n_bones))
    world = Q.multiply(rolled.forward_kinematics().orientations, rolls)
    parents = np.array(rolled.parents)
    relative = np.where((parents < 0)[:, None], world, Q.multiply(Q.conjugate(world[np.maximum(parents, 0)]), world))
    rolled.set_rotations(relative)
    np.testing.assert_allclose(rolled.forward_kinematics().tails, skeleton.forward_kinematics().tails, atol=1e-12)
    for t in np.linspace(0, 1, 5):
        walk_cycle(skeleton).apply(skeleton, t)
        walk_cycle(rolled).apply(rolled, t)
        np.testing.assert_allclose(rolled.forward_kinematics().tails, skeleton.forward_kinematics().tails, atol=1e-9)


def test_wave_raises_the_right_arm_and_waves_the_forearm(humanoid_skeleton):
    skeleton = humanoid_skeleton.copy()
    animation = wave(skeleton)
    head_top = world_tails(skeleton)["head"][1]
    wrists = []
    for t in np.linspace(0.0, 1.0, 8, endpoint=False):
        animation.apply(skeleton, t)
        tails = world_tails(skeleton)
        assert tails["forearm_r"][1] > head_top - 0.1
        assert tails["upper_arm_r"][1] > tails["clavicle_r"][1]
        assert tails["forearm_l"][1] < 1.0
        wrists.append(tails["forearm_r"][0])
    assert np.ptp(wrists) > 0.15  # the hand moves side to side


def test_the_clips_check_their_arguments():
    with pytest.raises(ValueError, match=r"skeleton: walk_cycle needs the humanoid's bones.*missing \['hips'"):
        walk_cycle(two_bone_skeleton())
    with pytest.raises(ValueError, match="skeleton: wave needs the humanoid's bones"):
        wave(two_bone_skeleton())
    with pytest.raises(ValueError, match="n_keys: expected at least 2, got 1"):
        walk_cycle(stick_humanoid(), n_keys=1)
    with pytest.raises(TypeError, match="n_keys: expected an integer"):
        wave(stick_humanoid(), n_keys=2.5)


def test_the_flat_names_are_the_models_clips():
    assert skinlab.walk_cycle is walk_cycle and skinlab.wave is wave
    assert models.walk_cycle is walk_cycle and models.wave is wave
