"""Retargeting: a motion of one skeleton played by another, matched bone by bone by name.

For every key time (every track's, merged) and every mapped bone, the source bone's world
rotation away from its rest orientation, ``D = O_source(t) O_source(rest)^-1``, is applied to
the target bone after the target's rest pose has been turned onto the source's rest
directions::

    C = from_two_vectors(direction_target(rest), direction_source(rest))   (the rest-pose correction)
    O_target(t) = D C O_target(rest)

so a T-pose clip drives an A-pose character (its arms first lifted onto the T, then moved as the
clip moves them). Unmapped target bones keep their rest rotation relative to their parent. The
root's translation follows the source root's, relative to its rest position and scaled by the
ratio of the two skeletons' leg lengths (the root's height above the lowest joint at rest; 1
when the source's root is its lowest joint, as a chain standing on its root).

Names are matched exactly or loosely (:func:`bone_key`, :func:`match_bone_names`): case,
separators, namespace prefixes such as Mixamo's ``mixamorig:`` and the spellings of a side
(``Left``/``L``/``_l``/``.L``) do not count, so ``mixamorig:LeftForeArm`` matches
``left_fore_arm`` and ``ForeArm.L``. Maps between differently named skeletons (the CMU clips or
Mixamo rigs onto the humanoid) are model knowledge and live in :mod:`skinlab.models.bone_maps`.
"""

from __future__ import annotations

import re

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.skeleton import BONE_DIRECTION, Skeleton
from skinlab.core.validation import check_instance

__all__ = ["retarget", "leg_length", "bone_key", "match_bone_names", "resolve_names"]

_WORDS = re.compile(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|[0-9]+")
_SIDES = {"l": "left", "left": "left", "r": "right", "right": "right"}
_PREFIX = re.compile(r"^(?i:mixamorig\d*|bip0*1|def|org|mch)(?:[\s_.\-]+|(?=[A-Z0-9]))")


def bone_key(name: str) -> str:
    """A bone name with case, separators, namespace, rig prefix and the spelling of its side removed.

    Parameters
    ----------
    name : str
        A bone name, e.g. ``"mixamorig:LeftForeArm"``, ``"forearm_L"`` or ``"Armature|L_ForeArm"``.

    Returns
    -------
    str
        ``"<side>:<words>"``: the side (``left``, ``right`` or empty) from a word ``L``, ``Left``,
        ``R`` or ``Right`` anywhere in the name, then the other words lower case and joined
        (numbers without leading zeros), after the text up to the last ``:`` or ``|`` and a
        leading rig prefix (``mixamorig``, ``Bip01``, ``Bip001``, Rigify's ``DEF-``, ``ORG-``,
        ``MCH-``) are dropped. All three
        examples give ``"left:forearm"``.
    """
    check_instance(name, "name", str)
    words = [w.lower() for w in _WORDS.findall(_PREFIX.sub("", re.split(r"[:|]", name)[-1]))]
    sides = [_SIDES[w] for w in words if w in _SIDES]
    rest = [str(int(w)) if w.isdigit() else w for w in words if w not in _SIDES]
    side = sides[0] if len(set(sides)) == 1 and rest else ""
    if not side:
        rest = [str(int(w)) if w.isdigit() else w for w in words]
    return f"{side}:{''.join(rest)}"


def _keyed(names) -> dict:
    """key -> name for the names whose :func:`bone_key` no other name shares."""
    keys = {}
    for name in names:
        keys.setdefault(bone_key(name), []).append(name)
    return {key: found[0] for key, found in keys.items() if len(found) == 1}


def match_bone_names(source_names, target_names) -> dict:
    """Pair the bones of two skeletons by name: equal names first, then equal :func:`bone_key`.

    Parameters
    ----------
    source_names, target_names : sequence of str
        The bone names of the two skeletons.

    Returns
    -------
    dict of str to str
        Source name -> target name, one to one, in source order; a name whose key two bones of
        its skeleton share is matched only exactly.
    """
    target_names = list(target_names)
    exact = {name: name for name in source_names if name in target_names}
    source_keys = _keyed(n for n in source_names if n not in exact)
    target_keys = _keyed(n for n in target_names if n not in exact.values())
    loose = {source_keys[k]: target_keys[k] for k in source_keys if k in target_keys}
    return {name: exact.get(name, loose.get(name)) for name in source_names if name in exact or name in loose}


def resolve_names(names: dict, source_names, target_names) -> dict:
    """A bone map written for other spellings, applied to two skeletons' own names by :func:`bone_key`.

    Parameters
    ----------
    names : dict of str to str
        Source bone -> target bone as a map writes them (``"LeftArm": "upper_arm_l"``).
    source_names, target_names : sequence of str
        The skeletons' bone names (``"mixamorig:LeftArm"``, ``"upper_arm_l"``).

    Returns
    -------
    dict of str to str
        The entries whose both bones were found (exactly, or else by a key no other bone of the
        skeleton shares), in the skeletons' spelling, one to one.
    """
    check_instance(names, "names", dict)
    source_names, target_names = list(source_names), list(target_names)
    source_keys, target_keys = _keyed(source_names), _keyed(target_names)
    found = {}
    for source, target in names.items():
        s = source if source in source_names else source_keys.get(bone_key(source))
        t = target if target in target_names else target_keys.get(bone_key(target))
        if s is not None and t is not None and s not in found and t not in found.values():
            found[s] = t
    return found


def leg_length(skeleton: Skeleton) -> float:
    """Height of the root's head above the lowest head or tail of the skeleton's current pose."""
    pose = skeleton.forward_kinematics()
    lowest = min(pose.heads[:, 1].min(), pose.tails[:, 1].min())
    return float(pose.heads[skeleton.parents.index(-1), 1] - lowest)


def retarget(animation: SkeletonAnimation, source: Skeleton, target: Skeleton, names: dict) -> SkeletonAnimation:
    """Transfer ``animation`` from ``source`` onto ``target`` by a bone-name map.

    Parameters
    ----------
    animation : SkeletonAnimation
        A motion of ``source`` (its bone names).
    source : Skeleton
        In the pose the animation's motion is measured from: its rest pose, or for a motion
        capture clip whose first frame is a T-pose, the skeleton posed at that frame (the root
        then moves from where the clip starts).
    target : Skeleton
        In its rest pose; the result animates its bones.
    names : dict of str to str
        Source bone name -> target bone name, one to one. Target bones not named keep their
        rest rotations relative to their parents.

    Returns
    -------
    SkeletonAnimation
        Target bone names, keyed together at the animation's key times (:attr:`~SkeletonAnimation.times`:
        every track's, merged), its loop gap, frame time and interpolation; a translation track
        for the target root when the source root moves and is mapped.

    Notes
    -----
    A target bone's rotation depends on the source bones above it, so the result is sampled at
    the merged key times: tracks with their own times (a glTF file's) are exact there, and
    between them the result moves with the animation's :attr:`~SkeletonAnimation.interpolation`
    (a cubic track's curve between its keys is not carried over).

    Retargeting a skeleton onto itself with the identity map gives back the animation's poses
    (the same world heads and orientations at every key).
    """
    check_instance(animation, "animation", SkeletonAnimation)
    check_instance(source, "source", Skeleton)
    check_instance(target, "target", Skeleton)
    check_instance(names, "names", dict)
    for source_name, target_name in names.items():
        source.index(source_name)
        target.index(target_name)
    if len(set(names.values())) != len(names):
        raise ValueError("names: two source bones map to the same target bone")
    source_rest = source.forward_kinematics()
    target_rest = target.forward_kinematics()
    mapped = {target.index(t): source.index(s) for s, t in names.items()}
    corrections = {}
    for t, s in mapped.items():
        if source_rest.lengths[s] > 0 and target_rest.lengths[t] > 0:
            source_direction = quat.rotate(BONE_DIRECTION, source_rest.orientations[s])
            target_direction = quat.rotate(BONE_DIRECTION, target_rest.orientations[t])
            corrections[t] = quat.from_two_vectors(target_direction, source_direction)
        else:
            corrections[t] = quat.identity()
    source_root, target_root = source.parents.index(-1), target.parents.index(-1)
    root_moves = source.names[source_root] in animation.translated and mapped.get(target_root) == source_root
    source_legs = leg_length(source) if root_moves else 0.0
    scale = leg_length(target) / source_legs if source_legs > 0 else 1.0
    frames = np.array([target.frame_rotation(name) for name in target.names])
    posed = source.copy()
    rotations = np.empty((animation.n_keys, target.n_bones, 4))
    translations = np.empty((animation.n_keys, 1 if root_moves else 0, 3))
    rest_rotations = target.rotations
    parents = target.parents
    for k, time in enumerate(animation.times):
        animation.apply(posed, float(time), loop=False)
        pose = posed.forward_kinematics()
        joints = np.empty((target.n_bones, 4))
        for i in range(target.n_bones):
            p = parents[i]
            if i in mapped:
                s = mapped[i]
                delta = quat.multiply(pose.orientations[s], quat.conjugate(source_rest.orientations[s]))
                bone = quat.multiply(quat.multiply(delta, corrections[i]), target_rest.orientations[i])
                joints[i] = quat.normalize(quat.multiply(bone, quat.conjugate(frames[i])))
            else:
                above = quat.identity() if p < 0 else joints[p]
                joints[i] = quat.normalize(quat.multiply(above, rest_rotations[i]))
            above = quat.identity() if p < 0 else joints[p]
            rotations[k, i] = quat.normalize(quat.multiply(quat.conjugate(above), joints[i]))
        if root_moves:
            moved = pose.heads[source_root] - source_rest.heads[source_root]
            translations[k, 0] = target_rest.heads[target_root] + scale * moved
    return SkeletonAnimation(
        target.names,
        loop_gap=animation.loop_gap,
        times=animation.times,
        rotations=rotations,
        translated=[target.names[target_root]] if root_moves else [],
        translations=translations,
        frame_time=animation.frame_time,
        interpolation=animation.interpolation,
    )
