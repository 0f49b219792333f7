"""The file's animations of one skin's joints, channel by channel, as skinlab tracks.

Every joint's rotation and translation channel becomes a :class:`~skinlab.core.tracks.Track`
with the channel's own key times, values and interpolation (STEP as ``"step"``, LINEAR as
``"slerp"`` for rotations and ``"linear"`` for translations, CUBICSPLINE as ``"cubic"`` with its
in- and out-tangents), its values passed through the static transforms folded into the joint
(:class:`._nodes.Statics`). Channels of other nodes below the root joint and of morph weights are
skipped, a static scale channel is checked and skipped; a channel of a node above the root
joint, two channels for one node and path, or anything malformed raise ``ValueError`` naming the
place. An animation without a joint's rotation or translation is left out.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.morph import WeightTrack
from skinlab.core.skeleton import Skeleton
from skinlab.core.tracks import Track

from ._document import ZERO_QUATERNION, Document
from ._nodes import SCALE_TOLERANCE, Nodes, Statics

__all__ = ["read_animations", "read_weight_animations"]

_METHODS = {
    "rotation": {"STEP": "step", "LINEAR": "slerp", "CUBICSPLINE": "cubic"},
    "translation": {"STEP": "step", "LINEAR": "linear", "CUBICSPLINE": "cubic"},
    "scale": {"STEP": "step", "LINEAR": "linear", "CUBICSPLINE": "cubic"},
}
"""The Track interpolation of each glTF sampler interpolation, by the channel's path."""
_PATHS = ("translation", "rotation", "scale", "weights")
"""The glTF animation channel paths."""


class _Skin(NamedTuple):
    """What reading a channel needs to know of the skin: ``bone_of`` maps a joint's node to its
    bone, ``above`` holds the nodes above the root joint, ``folds`` is :attr:`Statics.folds`."""

    file: Document
    nodes: Nodes
    bone_of: dict
    above: set
    folds: list


class _Keys(NamedTuple):
    """One joint channel's keys as read: its ``path``, ``bone``, key ``times`` (k,), ``values``
    (the output accessor's, checked in shape), Track ``method``, the sampler's ``interpolation``
    and ``where`` it is (``animations[0].samplers[3]``)."""

    path: str
    bone: int
    times: np.ndarray
    values: np.ndarray
    method: str
    interpolation: str
    where: str


def read_animations(file: Document, nodes: Nodes, skeleton: Skeleton, joint_nodes: list, statics: Statics) -> dict:
    """The file's animations of the skin's joints: name -> :class:`~skinlab.SkeletonAnimation`.

    ``joint_nodes[b]`` is bone ``b``'s node (module documentation).
    """
    listed = file.items("animations")
    if not listed:
        return {}
    above = set()  # every node above a joint; a walk up stops where an earlier one went on
    for node in joint_nodes:
        j = node
        while j in nodes.parent and nodes.parent[j] not in above:
            j = nodes.parent[j]
            above.add(j)
    skin = _Skin(file, nodes, {node: b for b, node in enumerate(joint_nodes)}, above - set(joint_nodes), statics.folds)
    rest = skeleton.rotations  # (n, 4): the rotation of a joint without a rotation channel
    rest.flags.writeable = False  # (its one-key tracks share rows of it)
    result = {}
    for a, (animation, name) in enumerate(zip(listed, _names(listed))):
        keys = _channels(skin, animation, f"animations[{a}]")
        if keys:  # a channel of a joint's rotation or translation
            result[name] = _animation(keys, _tracks(skin, keys), rest, skeleton.names)
    return result


def _names(listed: list) -> list:
    """Each animation's name: its own (``"<name>.<a>"`` for a repeat), else ``"animation<a>"``."""
    names: list = []
    for a, animation in enumerate(listed):
        name = animation.get("name") if isinstance(animation, dict) else None
        name = name if isinstance(name, str) and name.strip() else f"animation{a}"
        names.append(f"{name}.{a}" if name in names else name)
    return names


def read_weight_animations(file: Document, slices: dict) -> dict:
    """The ``weights`` channels of the mesh nodes in ``slices`` (node -> ``(first target, count)``):
    animation name -> tuple of :class:`~skinlab.WeightTrack`, one per channel."""
    listed = file.items("animations")
    result = {}
    for a, (animation, name) in enumerate(zip(listed, _names(listed))):
        where = f"animations[{a}]"
        if not isinstance(animation, dict) or not isinstance(animation.get("channels"), list):
            file.fail(f"{where}: needs 'samplers' and 'channels' lists")
        tracks = []
        for c, channel in enumerate(animation["channels"]):
            target = channel.get("target") if isinstance(channel, dict) else None
            node = target.get("node") if isinstance(target, dict) else None
            if type(node) is int and node in slices and target.get("path") == "weights":
                first, count = slices[node]
                tracks.append(_weight_track(file, animation, channel, first, count, f"{where}.channels[{c}]"))
        if tracks:
            result[name] = tuple(tracks)
    return result


def _weight_track(file: Document, animation: dict, channel: dict, first: int, count: int, where: str):
    """The :class:`~skinlab.WeightTrack` of a ``weights`` channel of a node with ``count`` targets from ``first``."""
    samplers, index = animation.get("samplers"), channel.get("sampler")
    if not isinstance(samplers, list) or type(index) is not int or not 0 <= index < len(samplers):
        file.fail(f"{where}.sampler: {index!r} is not an index into the animation's samplers")
    sampler, place = samplers[index], f"{where[: where.rindex('.channels')]}.samplers[{index}]"
    if not isinstance(sampler, dict):
        file.fail(f"{place}: must be an object")
    interpolation = sampler.get("interpolation", "LINEAR")
    method = (
        {"LINEAR": "linear", "STEP": "step", "CUBICSPLINE": "cubic"}.get(interpolation)
        if type(interpolation) is str
        else None
    )
    if method is None:
        file.fail(f"{place}.interpolation: {interpolation!r} is not LINEAR, STEP or CUBICSPLINE")
    times = file.get("times", sampler.get("input"), place)
    values = file.get("accessor", sampler.get("output"), f"{place}.output")
    per_key = 3 if method == "cubic" else 1
    if values.dtype != np.float64 or values.shape != (len(times) * per_key * count, 1):
        file.fail(
            f"{place}.output: weights need {len(times) * per_key * count} float SCALAR values ({len(times)} keys x "
            f"{count} targets, {interpolation}), got {values.shape[0]} of width {values.shape[1]}"
        )
    values = values.reshape(len(times), per_key, count)
    targets = np.arange(first, first + count)
    if method != "cubic":
        return WeightTrack(targets, times, values[:, 0], method)
    return WeightTrack(targets, times, values[:, 1], method, values[:, 0], values[:, 2])


def _channels(skin: _Skin, animation, where: str) -> list:
    """The :class:`_Keys` of each of ``animation``'s channels that moves a joint."""
    file = skin.file
    if not isinstance(animation, dict):
        file.fail(f"{where}: must be an object")
    samplers, channels = animation.get("samplers"), animation.get("channels")
    if not isinstance(samplers, list) or not isinstance(channels, list):
        file.fail(f"{where}: needs 'samplers' and 'channels' lists")
    read, seen = [], set()
    for c, channel in enumerate(channels):
        target = _target(skin, channel, f"{where}.channels[{c}]")
        if target is None:
            continue
        path, node, bone = target
        index = channel.get("sampler")
        sampler = samplers[index] if type(index) is int and 0 <= index < len(samplers) else None
        if type(sampler) is not dict:
            if type(index) is not int:
                file.fail(f"{where}.channels[{c}].sampler: expected an index into {where}.samplers")
            file.fail(f"{where}.channels[{c}].sampler: {index} is not an index into {where}.samplers")
        keys = _keys(skin, sampler, path, node, bone, f"{where}.samplers[{index}]", f"{where}.channels[{c}]")
        if keys is None:
            continue
        if (path, bone) in seen:
            file.fail(f"{where}.channels[{c}].target: a second channel for node {node}'s {path}")
        seen.add((path, bone))
        read.append(keys)
    return read


def _target(skin: _Skin, channel, where: str):
    """A channel's ``(path, node, bone)``, or ``None`` for a channel that moves no joint
    (``bone`` is ``None`` for a scale channel of a node that is no joint)."""
    file = skin.file
    target = channel.get("target") if type(channel) is dict else None
    if type(target) is not dict:
        file.fail(f"{where}: needs a 'target' object")
    path = target.get("path")
    if path not in _PATHS:
        file.fail(f"{where}.target.path: {path!r} is not a glTF animation path")
    node = target.get("node")
    bone = skin.bone_of.get(node) if type(node) is int else None
    if bone is not None and path != "weights":
        return path, node, bone
    if path == "weights" or "node" not in target:
        return None
    if type(node) is not int or not 0 <= node < len(skin.nodes.nodes):
        file.item("nodes", node, f"{where}.target.node")  # fails naming it
    if node in skin.above:
        file.fail(f"{where}.target.node: animates {skin.nodes.name(node)!r} above the root joint; not supported")
    return None


def _keys(skin: _Skin, sampler: dict, path: str, node: int, bone: int, where: str, channel: str):
    """The :class:`_Keys` of a joint's channel (``channel``) from its sampler (``where``);
    ``None`` for a scale channel, which is checked to be static."""
    file = skin.file
    interpolation = sampler.get("interpolation", "LINEAR")
    method = _METHODS[path].get(interpolation) if type(interpolation) is str else None
    if method is None:
        file.fail(f"{where}.interpolation: {interpolation!r} is not LINEAR, STEP or CUBICSPLINE")
    times = file.get("times", sampler.get("input"), where)
    # LINEAR and STEP rotation keys are read w-first and unit (a cubic spline's are its control points, as they are)
    kind = "rotations" if path == "rotation" and method != "cubic" else "accessor"
    values = file.get(kind, sampler.get("output"), f"{where}.output")
    width = 4 if path == "rotation" else 3
    per_key = 3 if method == "cubic" else 1
    if values.dtype != np.float64:
        file.fail(f"{where}.output: {path} values must be float (or normalized integers for rotations)")
    if values.shape != (len(times) * per_key, width):
        file.fail(
            f"{where}.output: {path} needs {len(times) * per_key} VEC{width} values for "
            f"{len(times)} keys ({interpolation}), got {values.shape[0]} of width {values.shape[1]}"
        )
    if path == "scale":
        _static_scale(skin, node, values[1::3] if per_key == 3 else values, channel)
        return None
    return _Keys(path, bone, times, values, method, interpolation, where)


def _tracks(skin: _Skin, channels: list) -> list:
    """The :class:`Track` of each channel's :class:`_Keys`, its values passed through the joint's folds."""
    tracks = []
    for keys in channels:
        fixed, turn = skin.folds[keys.bone]
        values = keys.values
        if keys.method == "cubic":
            tracks.append(_cubic(skin.file, values, keys.times, keys.path, (fixed, turn), keys.where))
            continue
        if keys.path == "rotation":  # (unit and w-first: Document's "rotations")
            if turn is not None:
                values = kernels.normalize(quat.multiply(turn, values))
        elif fixed is not None:  # the fixed nodes above the joint move its translation
            values = values @ fixed[:3, :3].T + fixed[:3, 3]
        tracks.append(Track(keys.times, values, keys.method, validate=False))
    return tracks


def _static_scale(skin: _Skin, node: int, values: np.ndarray, where: str) -> None:
    """Refuse a scale channel (``where``) of ``node`` whose key ``values`` (k, 3) leave its rest scale."""
    file, nodes = skin.file, skin.nodes
    rest = np.array(file.floats(nodes.nodes[node], "scale", f"nodes[{node}]", 3, (1.0, 1.0, 1.0)))
    spread = np.abs(values - rest).max()
    if spread > SCALE_TOLERANCE * max(1.0, np.abs(rest).max()):
        file.fail(f"{where}: animated scale of node {nodes.name(node)!r} (changes by {spread:.3g}) is not supported")


def _cubic(file: Document, values: np.ndarray, times: np.ndarray, path: str, fold: tuple, where: str) -> Track:
    """The ``"cubic"`` track of a CUBICSPLINE sampler (``where``): its ``values`` (3k, width) are
    in-tangent, value and out-tangent per key (rotations x, y, z, w); ``fold`` is the joint's
    ``(fixed, turn)`` (:class:`Statics`). A cubic rotation's spline runs through the values as
    given, normalized after sampling."""
    parts = [values[0::3], values[1::3], values[2::3]]
    fixed, turn = fold
    if path == "rotation":
        keys = parts[1]
        if np.einsum("ij,ij->i", keys, keys).min() < ZERO_QUATERNION**2:
            file.fail(f"{where}.output: a rotation key is the zero quaternion")
        parts = [p[:, [3, 0, 1, 2]] for p in parts]
        if turn is not None:
            parts = [quat.multiply(turn, p) for p in parts]
    elif fixed is not None:
        parts = [p @ fixed[:3, :3].T for p in parts]
        parts[1] = parts[1] + fixed[:3, 3]  # the fixed offset moves the values, not the tangents
    return Track(times, parts[1], "cubic", parts[0], parts[2], validate=False)


def _animation(channels: list, tracks: list, rest: np.ndarray, names: tuple) -> SkeletonAnimation:
    """One SkeletonAnimation of the :class:`_Keys` ``channels`` and their ``tracks``, keeping every
    channel's own key times, values and interpolation.

    A joint without a rotation channel gets a one-key track of its rest rotation (``rest (n,
    4)``, unit, a skeleton's) at the animation's first key time; ``names`` are the bones'.
    """
    by_bone = {"rotation": {}, "translation": {}}  # path -> bone -> Track
    for keys, track in zip(channels, tracks):
        by_bone[keys.path][keys.bone] = track
    start = np.array([min(float(keys.times[0]) for keys in channels)])
    rotations = {}
    for b, name in enumerate(names):
        track = by_bone["rotation"].get(b)
        rotations[name] = Track(start, rest[b : b + 1], validate=False) if track is None else track
    translations = {names[b]: track for b, track in sorted(by_bone["translation"].items())}
    interpolation = "step" if {keys.interpolation for keys in channels} == {"STEP"} else "slerp"
    return SkeletonAnimation.from_tracks(names, rotations, translations, interpolation=interpolation, validate=False)
