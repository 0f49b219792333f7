"""Writing a rigid rig as glTF 2.0 (``.gltf`` with an embedded buffer, or ``.glb``).

One node per bone (its joint frame: the bone's rotation and :meth:`~skinlab.Skeleton.translation`),
the skin's inverse bind matrices from the binding's bind pose, the mesh with
``JOINTS_0``/``WEIGHTS_0``, and each animation's tracks as samplers with their own key times (one
input accessor per distinct times). What it writes passes the Khronos validator without errors
or warnings.
"""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path

import numpy as np

from skinlab._version import __version__
from skinlab.core import quaternion as quat
from skinlab.core._io import atomic_write_bytes
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.binding import MAX_BONES_PER_VERTEX, Binding
from skinlab.core.mesh import Mesh
from skinlab.core.morph import MorphTargets
from skinlab.core.skeleton import Skeleton
from skinlab.core.tracks import TIME_TOLERANCE, Track
from skinlab.core.validation import check_instance

from ._document import CHUNK_BIN, CHUNK_JSON, COMPONENTS, GLB_MAGIC

__all__ = ["save_gltf"]

_INTERPOLATIONS = {"step": "STEP", "cubic": "CUBICSPLINE"}
"""The glTF sampler interpolation of a skinlab one (the others: LINEAR)."""


class _Buffer:
    """Accumulates one binary buffer with its views and accessors."""

    def __init__(self):
        self.data = bytearray()
        self.views: list = []
        self.accessors: list = []

    def add(self, array: np.ndarray, component: int, kind: str, target: int | None = None, bounds: bool = False):
        """Append ``array`` as ``component`` values in a view of its own; the new accessor's index."""
        while len(self.data) % 4:
            self.data.append(0)
        raw = np.ascontiguousarray(array, dtype=COMPONENTS[component])
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": raw.nbytes}
        if target is not None:
            view["target"] = target
        self.data.extend(raw.tobytes())
        self.views.append(view)
        accessor = {"bufferView": len(self.views) - 1, "componentType": component, "count": len(raw), "type": kind}
        if bounds:
            flat = raw.reshape(len(raw), -1)
            accessor["min"] = [_json_number(x) for x in flat.min(axis=0)]
            accessor["max"] = [_json_number(x) for x in flat.max(axis=0)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1


def _json_number(x):
    return int(x) if np.issubdtype(type(x), np.integer) else float(x)


def _unit_float32(q: np.ndarray) -> np.ndarray:
    q = q.astype(np.float32)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _normalized_weights(weights: np.ndarray) -> np.ndarray:
    """float32 weights whose rows sum to 1 in float32 (the largest takes the rounding)."""
    w = weights.astype(np.float32)
    w[:, 0] = np.float32(1.0) - w[:, 1:].sum(axis=1, dtype=np.float32)
    return w


def save_gltf(
    path,
    mesh: Mesh,
    skeleton: Skeleton,
    binding: Binding,
    animations: dict | None = None,
    *,
    morph_targets: MorphTargets | None = None,
) -> Path:
    """Write a skinned mesh, its skeleton and animations as glTF 2.0, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        ``.glb`` writes the binary container; any other suffix (normally ``.gltf``) JSON with
        the buffer embedded as a base64 data URI.
    mesh : Mesh
        The mesh to write; normally ``binding.mesh`` (the same number of vertices).
    skeleton : Skeleton
        The bound skeleton in the pose the file should show (its rotations and translations
        become the nodes' TRS).
    binding : Binding
        Gives ``JOINTS_0``/``WEIGHTS_0`` (padded to 4) and the inverse bind matrices (the
        inverse of :meth:`Pose.joint_matrices` of its bind pose).
    animations : dict of str to SkeletonAnimation, optional
        Written as glTF animations by name; each needs the skeleton's bone names.
    morph_targets : MorphTargets, optional
        The mesh's morph targets (:attr:`skinlab.Rig.morph_targets`), written as the primitive's
        ``targets`` with ``mesh.weights`` (the default weights) and ``mesh.extras.targetNames``;
        each of their animations becomes a ``weights`` channel of the mesh node, in the glTF
        animation of the same name (a new one where ``animations`` has none).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        The skeleton has linear maps or the binding's bind pose a linear part (a rig loaded from
        a file with an uneven static scale above a joint): a node's TRS cannot hold a general
        linear map, so such a rig is not written (the file it came from holds it). Or an
        animation's weight tracks differ in key times and interpolation in a way one glTF
        ``weights`` channel cannot hold exactly (cubic ones, or linear beside step ones).

    Notes
    -----
    Every track is written with its own key times: LINEAR samplers for ``"slerp"`` and
    ``"nlerp"`` (shortest-path slerp in glTF), STEP for ``"step"``, CUBICSPLINE (its values,
    in- and out-tangents) for ``"cubic"``; skinlab's ``"linear"`` for rotations (no sign flip)
    has no glTF equivalent and is written as LINEAR. A looping animation's ``loop_gap`` becomes
    keys that close the cycle (each track held to the last key time, then back to its first
    value). Weight tracks are clamped after their last key, not looped.
    """
    animations = _checked(mesh, skeleton, binding, animations)
    if morph_targets is not None:
        check_instance(morph_targets, "morph_targets", MorphTargets)
        if morph_targets.n_vertices != mesh.n_vertices:
            raise ValueError(f"morph_targets: move {morph_targets.n_vertices} vertices, the mesh has {mesh.n_vertices}")
    buffer = _Buffer()
    n = skeleton.n_bones
    root = skeleton.parents.index(-1)
    inverse_bind = np.linalg.inv(binding.bind_pose.joint_matrices()).transpose(0, 2, 1).reshape(n, 16)
    inverse_bind[:, [3, 7, 11]] = 0.0
    inverse_bind[:, 15] = 1.0
    ibm = buffer.add(inverse_bind, 5126, "MAT4")
    primitive = _primitive(buffer, mesh, binding)
    doc = {
        "asset": {"version": "2.0", "generator": f"skinlab {__version__}"},
        "scene": 0,
        "scenes": [{"nodes": [root, n]}],
        "nodes": _bone_nodes(skeleton) + [{"name": "mesh", "mesh": 0, "skin": 0}],
        "meshes": [{"name": "mesh", "primitives": [primitive]}],
        "skins": [{"joints": list(range(n)), "inverseBindMatrices": ibm, "skeleton": root}],
    }
    weights = {}
    if morph_targets is not None:
        doc["meshes"][0].update(_targets(buffer, primitive, morph_targets))
        weights = morph_targets.animations
    names = list(animations) + [name for name in weights if name not in animations]
    if names:
        doc["animations"] = [
            _animation(buffer, name, animations.get(name), skeleton, (morph_targets, n)) for name in names
        ]
    doc["accessors"] = buffer.accessors
    doc["bufferViews"] = buffer.views
    return atomic_write_bytes(Path(path), _encoded(doc, buffer, Path(path).suffix.lower() == ".glb"))


def _checked(mesh, skeleton, binding, animations) -> dict:
    """:func:`save_gltf`'s arguments checked; the animations as a dict (``{}`` for ``None``)."""
    check_instance(mesh, "mesh", Mesh)
    check_instance(skeleton, "skeleton", Skeleton)
    check_instance(binding, "binding", Binding)
    if mesh.n_vertices != binding.n_vertices:
        raise ValueError(f"mesh: has {mesh.n_vertices} vertices, the binding {binding.n_vertices}")
    if skeleton.names != binding.names:
        raise ValueError("skeleton: its bones differ from the binding's; bind again after editing bones")
    if skeleton.has_linear or not binding.bind_pose.rigid:
        which = "skeleton: has linear maps" if skeleton.has_linear else "binding: its bind pose has a linear part"
        raise ValueError(
            f"{which} (the shear of an uneven static scale above a joint), which glTF nodes' "
            "translation, rotation and scale cannot hold; save_gltf writes rigid rigs only"
        )
    animations = {} if animations is None else animations
    if not isinstance(animations, dict):
        raise TypeError(f"animations: expected a dict of name to SkeletonAnimation, got {type(animations).__name__}")
    for name, animation in animations.items():
        if not isinstance(name, str) or not name:
            raise TypeError(f"animations: names are non-empty strings, got {name!r}")
        check_instance(animation, f"animations[{name!r}]", SkeletonAnimation)
        if set(animation.names) != set(skeleton.names):
            raise ValueError(f"animations[{name!r}]: its bones differ from the skeleton's")
    return animations


def _bone_nodes(skeleton: Skeleton) -> list:
    """One node per bone: its rotation and translation, its children."""
    nodes = []
    for i, name in enumerate(skeleton.names):
        node = {
            "name": name,
            "rotation": [float(x) for x in _unit_float32(quat.to_xyzw(skeleton.rotation(name)))],
            "translation": [float(x) for x in skeleton.translation(name)],
        }
        children = [c for c, p in enumerate(skeleton.parents) if p == i]
        if children:
            node["children"] = children
        nodes.append(node)
    return nodes


def _primitive(buffer: _Buffer, mesh: Mesh, binding: Binding) -> dict:
    """The mesh's one triangle primitive, with ``JOINTS_0``/``WEIGHTS_0`` from the binding."""
    indices, weights, _, _ = binding.padded(MAX_BONES_PER_VERTEX)
    attributes = {
        "POSITION": buffer.add(mesh.positions, 5126, "VEC3", 34962, bounds=True),
        "NORMAL": buffer.add(mesh.normals / np.linalg.norm(mesh.normals, axis=1, keepdims=True), 5126, "VEC3", 34962),
        "JOINTS_0": buffer.add(
            np.where(weights > 0, indices, 0), 5121 if binding.n_bones <= 256 else 5123, "VEC4", 34962
        ),
        "WEIGHTS_0": buffer.add(_normalized_weights(weights), 5126, "VEC4", 34962),
    }
    triangles = mesh.triangles.ravel()
    index = buffer.add(triangles, 5123 if mesh.n_vertices < 65536 else 5125, "SCALAR", 34963)
    return {"attributes": attributes, "indices": index, "mode": 4}


def _encoded(doc: dict, buffer: _Buffer, glb: bool) -> bytes:
    """The file's bytes: a GLB container, or JSON with the buffer as a base64 data URI."""
    while len(buffer.data) % 4:
        buffer.data.append(0)
    data = bytes(buffer.data)
    if glb:
        doc["buffers"] = [{"byteLength": len(data)}]
        text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
        text += b" " * (-len(text) % 4)
        body = struct.pack("<II", len(text), CHUNK_JSON) + text + struct.pack("<II", len(data), CHUNK_BIN) + data
        return GLB_MAGIC + struct.pack("<II", 2, 12 + len(body)) + body
    uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode("ascii")
    doc["buffers"] = [{"byteLength": len(data), "uri": uri}]
    return json.dumps(doc).encode("utf-8")


def _targets(buffer: _Buffer, primitive: dict, targets: MorphTargets) -> dict:
    """Add the morph ``targets`` to ``primitive``; the mesh's ``weights`` and ``extras`` for them."""
    primitive["targets"] = []
    for t in range(targets.n_targets):
        target = {"POSITION": buffer.add(targets.positions[t], 5126, "VEC3", 34962, bounds=True)}
        if targets.normals is not None:
            target["NORMAL"] = buffer.add(targets.normals[t], 5126, "VEC3", 34962)
        primitive["targets"].append(target)
    return {"weights": [float(w) for w in targets.default_weights], "extras": {"targetNames": list(targets.names)}}


def _animation(buffer: _Buffer, name: str, animation, skeleton: Skeleton, morph: tuple) -> dict:
    """One glTF animation: a sampler per track of ``animation`` (a SkeletonAnimation or ``None``),
    with the track's own times and interpolation, and one for the weights of ``morph``
    (``(MorphTargets or None, the mesh node's index)``) if it animates them under ``name``."""
    inputs: dict = {}  # one time accessor per distinct key times
    samplers, channels = [], []

    def add(times, values, interpolation, node, path):
        if times.tobytes() not in inputs:
            inputs[times.tobytes()] = buffer.add(times, 5126, "SCALAR", bounds=True)
        kind = "SCALAR" if path == "weights" else f"VEC{values.shape[1]}"
        samplers.append(
            {"input": inputs[times.tobytes()], "output": buffer.add(values, 5126, kind), "interpolation": interpolation}
        )
        channels.append({"sampler": len(samplers) - 1, "target": {"node": node, "path": path}})

    if animation is not None:
        _joint_channels(name, animation, skeleton, add)
    targets, node = morph
    if targets is not None and name in targets.animations:
        add(*_weights_arrays(name, targets), node, "weights")
    return {"name": name, "samplers": samplers, "channels": channels}


def _joint_channels(name: str, animation: SkeletonAnimation, skeleton: Skeleton, add) -> None:
    """``add(times, values, interpolation, node, path)`` each rotation and translation track of ``animation``."""
    if animation.n_keys == 0:
        raise ValueError(f"animations[{name!r}]: has no keys")
    end = float(animation.times[-1])
    for path, bones in (("rotation", animation.names), ("translation", animation.translated)):
        for bone in bones:
            track = animation.rotation_track(bone) if path == "rotation" else animation.translation_track(bone)
            method = track.method(None, animation.interpolation)
            times, values = _sampler_arrays(track, method, end, animation.loop_gap)
            add(times, values, _INTERPOLATIONS.get(method, "LINEAR"), skeleton.index(bone), path)


def _weights_arrays(name: str, targets: MorphTargets):
    """The one ``weights`` sampler of the animation ``name``'s weight tracks: ``(times (k,) float32,
    output (k T, 1) or (3 k T, 1) float32, interpolation)``; targets without a track keep their
    default weights. Tracks sharing key times and interpolation are written as they are; linear
    (or step) ones with different key times are sampled at the union of their key times, which
    holds them exactly."""
    tracks = targets.animations[name]
    kinds = {track.interpolation for track in tracks}
    shared = len(kinds) == 1 and all(np.array_equal(track.times, tracks[0].times) for track in tracks)
    if not shared and kinds not in ({"linear"}, {"step"}):
        raise ValueError(
            f"morph_targets.animations[{name!r}]: weight tracks with different key times and interpolations "
            f"{sorted(kinds)} cannot be written as one glTF weights channel exactly"
        )
    method = kinds.pop()
    times = tracks[0].times if shared else np.unique(np.concatenate([track.times for track in tracks]))
    values = np.tile(targets.default_weights, (len(times), 1))
    tangents = [np.zeros_like(values), np.zeros_like(values)]
    for track in tracks:
        values[:, track.targets] = track.values if shared else np.array([track.sample(t) for t in times])
        if method == "cubic":
            tangents[0][:, track.targets], tangents[1][:, track.targets] = track.in_tangents, track.out_tangents
    if method == "cubic":
        values = np.stack([tangents[0], values, tangents[1]], axis=1)
    return times.astype(np.float32), values.reshape(-1, 1), _INTERPOLATIONS.get(method, "LINEAR")


def _sampler_arrays(track: Track, method: str, end: float, gap: float):
    """A track's sampler ``input`` (k,) float32 and ``output`` (k or 3k, width): glTF x, y, z, w
    rotations, cubic ones as in-tangent, value, out-tangent per key."""
    times, values, in_tangents, out_tangents = _closed(track, end, gap)
    if values.shape[1] == 4:
        values = quat.to_xyzw(values)
        if method != "cubic":  # neighbouring keys in one hemisphere: the written shortest paths are skinlab's
            for k in range(1, len(values)):
                if values[k] @ values[k - 1] < 0:
                    values[k] = -values[k]
            values = _unit_float32(values)
        else:  # a spline runs through its values as they are, normalized after
            in_tangents, out_tangents = quat.to_xyzw(in_tangents), quat.to_xyzw(out_tangents)
    if method == "cubic":
        values = np.stack([in_tangents, values, out_tangents], axis=1).reshape(-1, values.shape[1])
    return times.astype(np.float32), values


def _closed(track: Track, end: float, gap: float):
    """A track's times, values and tangents with a looping animation's close written as keys.

    With ``gap > 0`` the track holds its last value until the animation's last key time
    ``end`` (a flat segment) and returns to its first value at ``end + gap``, as
    :meth:`SkeletonAnimation.sample` loops; tangents are ``None`` unless the track is cubic.
    """
    times, values = track.times, track.values
    in_tangents, out_tangents = track.in_tangents, track.out_tangents
    if gap == 0:
        return times, values, in_tangents, out_tangents
    hold = times[-1] < end - TIME_TOLERANCE
    times = np.concatenate([times, [end] if hold else [], [end + gap]])
    values = np.concatenate([values, *([values[-1:]] if hold else []), values[:1]])
    if in_tangents is not None:
        flat = np.zeros_like(values[:1])
        leaving = out_tangents.copy()
        if hold:
            leaving[-1] = 0.0
            in_tangents = np.concatenate([in_tangents, flat, in_tangents[:1]])
            out_tangents = np.concatenate([leaving, out_tangents[-1:], flat])
        else:
            in_tangents = np.concatenate([in_tangents, in_tangents[:1]])
            out_tangents = np.concatenate([out_tangents, flat])
    return times, values, in_tangents, out_tangents
