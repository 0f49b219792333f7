"""The shipped bone maps onto the humanoid (skinlab.models.bone_maps), checked by retargeting with them."""

import numpy as np
import pytest

import skinlab
from skinlab import quaternion as Q
from skinlab.core.retarget import retarget
from skinlab.core.skeleton import BONE_DIRECTION
from skinlab.models.bone_maps import BONE_MAPS, CMU_TO_HUMANOID, MIXAMO_TO_HUMANOID, bone_map_for


@pytest.fixture(scope="module")
def humanoid():
    return skinlab.models.humanoid(600)[1]


def _world(animation, skeleton, bones):
    """(keys, bones, 4) world orientations of ``bones`` with ``animation`` played on ``skeleton``."""
    posed, rows = skeleton.copy(), []
    for t in animation.times:
        animation.apply(posed, float(t), loop=False)
        pose = posed.forward_kinematics()
        rows.append([pose.orientations[skeleton.index(b)] for b in bones])
    return np.array(rows)


def _directions(orientations):
    return Q.rotate(np.broadcast_to(BONE_DIRECTION, orientations.shape[:-1] + (3,)), orientations)


def test_every_map_names_distinct_humanoid_bones(humanoid):
    for bone_map in BONE_MAPS.values():
        assert set(bone_map.names.values()) <= set(humanoid.names)
        assert len(set(bone_map.names.values())) == len(bone_map.names)
    assert len(CMU_TO_HUMANOID) == 21 and len(MIXAMO_TO_HUMANOID) == 41


@pytest.mark.parametrize("clip", ["cmu_walk", "cmu_01_02"])
def test_the_cmu_clips_retarget_onto_the_humanoid_with_every_mapped_bone_found(clip, humanoid):
    rig = skinlab.sample(clip)
    name, names = bone_map_for(rig.skeleton.names, humanoid.names)
    assert name == "cmu" and names == CMU_TO_HUMANOID  # every entry found, in the clip's own spelling
    start = rig.skeleton.copy()
    rig.animation.apply(start, float(rig.animation.times[0]), loop=False)
    moved = retarget(rig.animation, start, humanoid, names)
    # each mapped humanoid bone points where its CMU joint points, at every key (a bone of length 0,
    # such as the CMU hands and hips, has no direction to follow: it keeps its rest correction)
    pointing = {s: t for s, t in names.items() if start.length(s) > 0 and humanoid.length(t) > 0}
    assert len(pointing) >= 17
    source = _directions(_world(rig.animation, rig.skeleton, list(pointing)))
    target = _directions(_world(moved, humanoid, list(pointing.values())))
    np.testing.assert_allclose(target, source, atol=1e-9)


def _mixamo_humanoid(humanoid):
    """The humanoid's skeleton with the bones the Mixamo map names spelled as Mixamo exports do."""
    spelled = {t: f"mixamorig:{s}" for s, t in MIXAMO_TO_HUMANOID.items()}
    names = [spelled.get(n, n) for n in humanoid.names]
    offsets = [humanoid.offset(n) for n in humanoid.names] if humanoid.has_offsets else None
    skeleton = skinlab.Skeleton.from_arrays(
        names,
        humanoid.parents,
        humanoid.lengths,
        humanoid.rotations,
        offsets=offsets,
        frame_rotations=[humanoid.frame_rotation(n) for n in humanoid.names],
        root_position=humanoid.root_position,
    )
    return skeleton, dict(zip(humanoid.names, names))


def test_a_mixamo_rig_is_recognised_and_moves_the_humanoid_as_it_moves(humanoid):
    mixamo, renamed = _mixamo_humanoid(humanoid)
    walk = skinlab.models.walk_cycle(humanoid)
    np.testing.assert_allclose(mixamo.forward_kinematics().heads, humanoid.forward_kinematics().heads)
    clip = retarget(walk, humanoid, mixamo, renamed)  # the walk, on the Mixamo-named copy
    name, names = bone_map_for(mixamo.names, humanoid.names)
    assert name == "mixamo" and len(names) == len(MIXAMO_TO_HUMANOID)
    assert bone_map_for(humanoid.names, humanoid.names) is None  # the humanoid itself has no signature
    moved = retarget(clip, mixamo, humanoid, names)
    # the same skeleton under other names: every mapped bone turns as in the original walk
    bones = list(names.values())
    got, expected = _world(moved, humanoid, bones), _world(walk, humanoid, bones)
    np.testing.assert_allclose(np.abs(np.sum(got * expected, axis=-1)), 1.0, atol=1e-9)
