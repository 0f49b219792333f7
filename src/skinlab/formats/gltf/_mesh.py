"""The mesh of one skin (or of a file without skins): every mesh node merged, with its parts and morph targets.

Skinned: every node with a mesh that uses the skin is read (its triangle primitives merged, with
``JOINTS_n``/``WEIGHTS_n``) and the nodes are merged in node order, each a *part* (its vertices
carry its part id; the part's name is the node's), in the skin's space: a skinned mesh node's own
transform is ignored, as the specification says. Mesh nodes with another skin or none (a prop
under a joint) are left out and named in a warning. Weights are renormalized; more than four
influences keep the four largest (with a warning).

Without skins (a static model): every node with a mesh is read, moved by its world matrix (its
normals and normal offsets by the inverse transpose; a mirroring one's triangles turned round),
and merged the same way.

Morph targets (``primitives[i].targets``: ``POSITION`` and ``NORMAL`` offsets) of every part are
stacked: a part's targets move its own vertices and are zero on the others'. Their default
weights are ``node.weights``, else ``mesh.weights``, else zeros; their names
``mesh.extras.targetNames`` when given (three.js's convention), else ``target<t>``.

Attributes are read from accessors, integer ones (``KHR_mesh_quantization``) as floats, or decoded
from a ``KHR_draco_mesh_compression`` bitstream (:mod:`._draco`) when the POSITION accessor has
no buffer view of its own.
"""

from __future__ import annotations

import warnings
from typing import NamedTuple

import numpy as np

from skinlab.core.binding import MAX_BONES_PER_VERTEX
from skinlab.core.mesh import Mesh, compute_normals

from . import _draco as draco
from ._document import Document
from ._nodes import Nodes, unique_names

__all__ = ["read_mesh", "read_static_mesh", "MeshRead", "Morph", "MAX_MERGED_ELEMENTS"]

MAX_MERGED_ELEMENTS = 2**27
"""Most numbers the merged mesh's positions (3 per vertex) or its morph offsets (3 per target and
vertex) may hold: many nodes sharing one mesh (or one morph target) would otherwise make a small
file allocate its product of nodes, vertices and targets. 2**27 float64 numbers are 1 GiB."""


class Morph(NamedTuple):
    """The merged mesh's morph targets as read: offsets ``positions`` and ``normals`` (T, V, 3)
    float32 (``normals`` ``None`` when no target has NORMAL), ``names`` (T,), ``defaults`` (T,),
    and ``slices``: each mesh node's ``(first target, count)``, for the ``weights`` channels."""

    positions: np.ndarray
    normals: np.ndarray | None
    names: list
    defaults: np.ndarray
    slices: dict


class MeshRead(NamedTuple):
    """What :func:`read_mesh` reads: the :class:`~skinlab.Mesh`, each vertex's skin joints and
    weights (v, 4) (``None`` for a static mesh), part ids (v,) int32, part names, and the
    :class:`Morph` (``None`` without morph targets)."""

    mesh: Mesh
    joints: np.ndarray | None
    weights: np.ndarray | None
    part_ids: np.ndarray
    part_names: tuple
    morph: Morph | None


class _Piece(NamedTuple):
    """One primitive or node as read: positions (n, 3), normals (n, 3) or None, triangles (m, 3),
    joints and weights (n, 4k) or None, target offsets (T, n, 3) and normal offsets (or None)."""

    positions: np.ndarray
    normals: np.ndarray | None
    triangles: np.ndarray
    joints: np.ndarray | None
    weights: np.ndarray | None
    targets: np.ndarray
    target_normals: np.ndarray | None


def read_mesh(file: Document, nodes: Nodes, skin: int, n_joints: int) -> MeshRead:
    """Every mesh node using ``skin`` merged, with JOINTS/WEIGHTS (module documentation).

    The joints (v, 4) are skin joint indices, the weights (v, 4) sorted by weight, largest
    first, rows summing to 1.
    """
    users = [i for i, node in enumerate(nodes.nodes) if "mesh" in node and node.get("skin") == skin]
    if not users:
        file.fail(f"skins[{skin}]: no node with a mesh uses this skin")
    others = [i for i, node in enumerate(nodes.nodes) if "mesh" in node and node.get("skin") != skin]
    if others:
        skins = {i: f"skin {nodes.nodes[i]['skin']!r}" if "skin" in nodes.nodes[i] else "no skin" for i in others}
        listed = ", ".join(f"nodes[{i}] {nodes.name(i)!r} ({skins[i]})" for i in others)
        warnings.warn(
            f"{file.source}: left out the mesh nodes that use other skins or none: {listed}; "
            "load_gltf(skin=...) reads another skin's",
            UserWarning,
            stacklevel=3,
        )
    pieces = _pieces(file, nodes, users, n_joints)
    read = _merged(file, nodes, users, pieces)
    joints, weights = _four_largest(file, _side_by_side([p.joints for p in pieces]), read.weights, "meshes")
    return read._replace(joints=joints, weights=weights)


def read_static_mesh(file: Document, nodes: Nodes) -> MeshRead:
    """Every node with a mesh, moved by its world matrix and merged (a file without skins)."""
    users = [i for i, node in enumerate(nodes.nodes) if "mesh" in node]
    if not users:
        file.fail("nodes: no node has a mesh (the file has neither a skin nor a mesh to load)")
    pieces = [_moved(file, i, piece, nodes.world(i)) for i, piece in zip(users, _pieces(file, nodes, users, None))]
    return _merged(file, nodes, users, pieces)._replace(weights=None)


def _pieces(file: Document, nodes: Nodes, users: list, n_joints) -> list:
    """The mesh of each node of ``users`` (each mesh read once however many nodes share it), their
    merged size checked against :data:`MAX_MERGED_ELEMENTS` before anything is merged."""
    meshes: dict = {}
    for i in users:
        file.item("meshes", nodes.nodes[i]["mesh"], f"nodes[{i}].mesh")  # an index (a key below), or it fails
        if nodes.nodes[i]["mesh"] not in meshes:
            meshes[nodes.nodes[i]["mesh"]] = _node_mesh(file, nodes, i, n_joints)
    pieces = [meshes[nodes.nodes[i]["mesh"]] for i in users]
    vertices = sum(len(p.positions) for p in pieces)
    offsets = sum(len(p.targets) for p in pieces) * vertices
    for what, count in (("vertices", vertices), ("morph target offsets (targets x vertices)", offsets)):
        if 3 * count > MAX_MERGED_ELEMENTS:
            file.fail(
                f"nodes: the {len(users)} mesh nodes merged hold {count} {what}, more than the "
                f"{MAX_MERGED_ELEMENTS // 3} this reader allocates (MAX_MERGED_ELEMENTS)"
            )
    return pieces


def _merged(file: Document, nodes: Nodes, users: list, pieces: list) -> MeshRead:
    """The nodes ``users``' ``pieces`` as one mesh with part ids (weights side by side, unsorted)."""
    counts = [len(p.positions) for p in pieces]
    positions = np.concatenate([p.positions for p in pieces])
    starts = np.cumsum([0] + counts)
    triangles = np.concatenate([p.triangles + start for p, start in zip(pieces, starts)])
    if all(p.normals is None for p in pieces):
        mesh = Mesh(positions, triangles, validate=False)  # positions finite, indices in range: checked
    else:
        normals = [compute_normals(p.positions, p.triangles) if p.normals is None else p.normals for p in pieces]
        try:
            mesh = Mesh(positions, triangles, np.concatenate(normals))
        except ValueError as exc:  # a zero-length normal
            file.fail(f"nodes[{users[0]}].mesh: {exc}")
    part_ids = np.repeat(np.arange(len(users), dtype=np.int32), counts)
    part_ids.flags.writeable = False
    names = tuple(unique_names([nodes.name(i) for i in users]))
    weights = None if pieces[0].weights is None else _side_by_side([p.weights for p in pieces])
    return MeshRead(mesh, None, weights, part_ids, names, _morph(file, nodes, users, pieces, starts))


def _node_mesh(file: Document, nodes: Nodes, node: int, n_joints) -> _Piece:
    """The triangle primitives of node ``node``'s mesh merged (``n_joints`` ``None``: unskinned)."""
    mesh_index = nodes.nodes[node]["mesh"]
    mesh = file.item("meshes", mesh_index, f"nodes[{node}].mesh")
    where = f"meshes[{mesh_index}]"
    primitives = mesh.get("primitives")
    if not isinstance(primitives, list) or not primitives:
        file.fail(f"{where}.primitives: must be a non-empty list")
    pieces = [
        _primitive(file, primitive, f"{where}.primitives[{p}]", n_joints) for p, primitive in enumerate(primitives)
    ]
    if len({len(p.targets) for p in pieces}) > 1:
        file.fail(f"{where}.primitives: every primitive needs the same number of morph targets")
    if len(pieces) == 1:
        return pieces[0]
    starts = np.cumsum([0] + [len(p.positions) for p in pieces])
    normals = None
    if any(p.normals is not None for p in pieces):
        normals = np.concatenate(
            [compute_normals(p.positions, p.triangles) if p.normals is None else p.normals for p in pieces]
        )
    target_normals = None
    if any(p.target_normals is not None for p in pieces):
        target_normals = np.concatenate(
            [np.zeros_like(p.targets) if p.target_normals is None else p.target_normals for p in pieces], axis=1
        )
    return _Piece(
        np.concatenate([p.positions for p in pieces]),
        normals,
        np.concatenate([p.triangles + start for p, start in zip(pieces, starts)]),
        None if n_joints is None else _side_by_side([p.joints for p in pieces]),
        None if n_joints is None else _side_by_side([p.weights for p in pieces]),
        np.concatenate([p.targets for p in pieces], axis=1),
        target_normals,
    )


def _moved(file: Document, node: int, piece: _Piece, world: np.ndarray) -> _Piece:
    """Static node ``node``'s ``piece`` moved by its world matrix ``world`` (4, 4): positions and
    offsets by it, normals and normal offsets by its inverse transpose; where it mirrors space (a
    negative determinant, whose triangles the specification reads clockwise) the triangles are
    turned round, counter-clockwise again. Fails where the moved numbers overflow (the offsets:
    float32)."""
    linear, normal_map = world[:3, :3], np.linalg.inv(world[:3, :3]).T
    normals = piece.normals
    if normals is None and piece.target_normals is not None:  # the offsets are relative to these
        normals = compute_normals(piece.positions, piece.triangles)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        moved = [piece.positions @ linear.T + world[:3, 3], piece.targets.astype(np.float64) @ linear.T]
        normals, target_normals = _normal_offsets(normals, piece.target_normals, normal_map)
    limit = float(np.finfo(np.float32).max)
    for array, largest in ((moved[0], np.inf), (normals, np.inf), (moved[1], limit), (target_normals, limit)):
        if array is not None and not np.abs(array).max(initial=0.0) < largest:
            file.fail(f"nodes[{node}]: its world transform carries the mesh or its morph offsets past float's range")
    triangles = piece.triangles if np.linalg.det(linear) > 0 else piece.triangles[:, ::-1]
    return piece._replace(
        positions=moved[0],
        normals=normals,
        triangles=triangles,
        targets=moved[1].astype(np.float32),
        target_normals=None if target_normals is None else target_normals.astype(np.float32),
    )


def _normal_offsets(normals, offsets, normal_map: np.ndarray):
    """Unit ``normals`` (n, 3) (or ``None``) and their morph ``offsets`` (T, n, 3) (or ``None``)
    moved by ``normal_map`` (3, 3, for column vectors) and divided by each moved normal's length:
    the base normal stays unit and ``normalize(n + Σ w dn)`` turns as the file's does."""
    if normals is None:
        return None, None
    moved = normals @ normal_map.T
    length = np.sqrt(np.einsum("ij,ij->i", moved, moved))[:, None]
    if offsets is None:
        return moved / length, None
    return moved / length, (offsets.astype(np.float64) @ normal_map.T) / length


def _attributes(file: Document, primitive: dict, where: str):
    """The primitive's ``attributes``, their lookup ``get(name, where) -> array`` and its indices
    (3m, 1) or ``None``; a primitive whose POSITION accessor has no buffer view but a Draco
    extension is decoded."""
    attributes = primitive.get("attributes")
    if not isinstance(attributes, dict) or "POSITION" not in attributes:
        file.fail(f"{where}.attributes: needs POSITION")
    position, accessors = attributes["POSITION"], file.items("accessors")
    accessor = accessors[position] if type(position) is int and 0 <= position < len(accessors) else None
    if draco.is_compressed(primitive) and isinstance(accessor, dict) and "bufferView" not in accessor:
        decoded, indices = draco.decoded(file, primitive, where)

        def get(name, place):
            if name not in decoded:
                file.fail(f"{place}: not in the primitive's Draco attributes")
            return decoded[name]

        return attributes, get, indices

    def get(name, place):
        return file.get("accessor", attributes[name], place)

    indices = file.get("accessor", primitive["indices"], f"{where}.indices") if "indices" in primitive else None
    return attributes, get, indices


def _floats(file: Document, values: np.ndarray, n: int, where: str) -> np.ndarray:
    """An attribute's ``values`` as float VEC3, one per vertex (``n``); integers (KHR_mesh_quantization) as they are."""
    if values.shape != (n, 3):
        file.fail(f"{where}: must be VEC3 with one per vertex ({n})")
    return values if values.dtype == np.float64 else values.astype(np.float64)


def _primitive(file: Document, primitive, where: str, n_joints) -> _Piece:
    """One triangle primitive (``where``), with its morph targets."""
    if not isinstance(primitive, dict):
        file.fail(f"{where}: must be an object")
    if type(primitive.get("mode", 4)) is not int or primitive.get("mode", 4) != 4:
        file.fail(f"{where}.mode: {primitive.get('mode')!r}; only triangles (4) are read")
    attributes, get, indices = _attributes(file, primitive, where)
    position = get("POSITION", f"{where}.attributes.POSITION")
    if position.shape[1] != 3:
        file.fail(f"{where}.attributes.POSITION: must be VEC3")
    n = len(position)
    position = _floats(file, position, n, f"{where}.attributes.POSITION")
    normal = None
    if "NORMAL" in attributes:
        normal = _floats(file, get("NORMAL", f"{where}.attributes.NORMAL"), n, f"{where}.attributes.NORMAL")
    triangles = _triangles(file, indices, n, where)
    joints = weights = None
    if n_joints is not None:
        joints, weights = _influences(file, attributes, get, n, n_joints, where)
    targets, target_normals = _targets(file, primitive, n, where)
    return _Piece(position, normal, triangles, joints, weights, targets, target_normals)


def _targets(file: Document, primitive: dict, n: int, where: str):
    """The primitive's morph target offsets (T, n, 3) float32 and normal offsets (or ``None``)."""
    targets = primitive.get("targets", [])
    if type(targets) is not list:
        file.fail(f"{where}.targets: must be a list")
    positions = np.zeros((len(targets), n, 3), np.float32)
    normals = None
    for t, target in enumerate(targets):
        if type(target) is not dict:
            file.fail(f"{where}.targets[{t}]: must be an object")
        if "POSITION" in target:
            place = f"{where}.targets[{t}].POSITION"
            positions[t] = _floats(file, file.get("accessor", target["POSITION"], place), n, place)
        if "NORMAL" in target:
            place = f"{where}.targets[{t}].NORMAL"
            if normals is None:
                normals = np.zeros_like(positions)
            normals[t] = _floats(file, file.get("accessor", target["NORMAL"], place), n, place)
    if not np.isfinite(positions).all() or (normals is not None and not np.isfinite(normals).all()):
        file.fail(f"{where}.targets: an offset overflows float32")
    return positions, normals


def _triangles(file: Document, index, n: int, where: str) -> np.ndarray:
    """The primitive's triangles (m, 3), int64 indices into its ``n`` vertices (``index`` (3m, 1) or None)."""
    if index is not None:
        if index.shape[1] != 1 or index.dtype.kind != "u":
            file.fail(f"{where}.indices: must be an unsigned integer SCALAR accessor")
        index = index[:, 0].astype(np.int64)
    else:
        index = np.arange(n)
    if len(index) % 3:
        file.fail(f"{where}.indices: {len(index)} indices are not whole triangles")
    if len(index) and index.max() >= n:
        file.fail(f"{where}.indices: index {int(index.max())} is past the {n} vertices")
    return index.reshape(-1, 3)


def _influences(file: Document, attributes: dict, get, n: int, n_joints: int, where: str):
    """The primitive's ``JOINTS_k``/``WEIGHTS_k`` sets side by side: joints (n, 4k) int64, weights (n, 4k)."""
    joints, weights = [], []
    k = 0
    while f"JOINTS_{k}" in attributes or f"WEIGHTS_{k}" in attributes:
        name = f"{where}.attributes"
        if f"JOINTS_{k}" not in attributes or f"WEIGHTS_{k}" not in attributes:
            file.fail(f"{name}: JOINTS_{k} and WEIGHTS_{k} come in pairs")
        j = get(f"JOINTS_{k}", f"{name}.JOINTS_{k}")
        w = get(f"WEIGHTS_{k}", f"{name}.WEIGHTS_{k}")
        if j.shape != (n, 4) or j.dtype.kind != "u":
            file.fail(f"{name}.JOINTS_{k}: must be unsigned integer VEC4, one per vertex")
        if w.shape != (n, 4) or w.dtype != np.float64:
            file.fail(f"{name}.WEIGHTS_{k}: must be float or normalized VEC4, one per vertex")
        if j.size and j.max() >= n_joints:
            row = int(np.argmax(j.max(axis=1)))
            file.fail(f"{name}.JOINTS_{k}: vertex {row} names joint {int(j[row].max())}, the skin has {n_joints}")
        if np.any(w < 0):
            file.fail(f"{name}.WEIGHTS_{k}: vertex {int(np.argwhere(w < 0)[0, 0])} has a negative weight")
        joints.append(j.astype(np.int64))
        weights.append(w)
        k += 1
    if not joints:
        file.fail(f"{where}.attributes: needs JOINTS_0 and WEIGHTS_0 to be skinned")
    return np.concatenate(joints, axis=1), np.concatenate(weights, axis=1)


def _morph(file: Document, nodes: Nodes, users: list, pieces: list, starts: np.ndarray) -> Morph | None:
    """The parts' morph targets stacked (module documentation); ``None`` when no part has any."""
    total = sum(len(p.targets) for p in pieces)
    if not total:
        return None
    positions = np.zeros((total, starts[-1], 3), np.float32)
    normals = None if all(p.target_normals is None for p in pieces) else np.zeros_like(positions)
    names, defaults, slices, first = [], [], {}, 0
    for node, piece, start in zip(users, pieces, starts):
        count = len(piece.targets)
        if not count:
            continue
        rows, columns = slice(first, first + count), slice(start, start + len(piece.positions))
        positions[rows, columns] = piece.targets
        if piece.target_normals is not None:
            normals[rows, columns] = piece.target_normals
        part_names, part_defaults = _target_names_and_weights(file, nodes, node, count)
        names += part_names
        defaults.append(part_defaults)
        slices[node] = (first, count)
        first += count
    return Morph(positions, normals, unique_names(names), np.concatenate(defaults), slices)


def _target_names_and_weights(file: Document, nodes: Nodes, node: int, count: int):
    """Node ``node``'s ``count`` target names and default weights (``node.weights``, ``mesh.weights`` or zeros)."""
    mesh_index = nodes.nodes[node]["mesh"]
    mesh = file.item("meshes", mesh_index, f"nodes[{node}].mesh")
    extras = mesh.get("extras")
    names = extras.get("targetNames") if isinstance(extras, dict) else None
    if not (type(names) is list and len(names) == count and all(isinstance(x, str) and x for x in names)):
        names = [f"target{t}" for t in range(count)]
    if "weights" in nodes.nodes[node]:
        weights = file.floats(nodes.nodes[node], "weights", f"nodes[{node}]", count, ())
    else:
        weights = file.floats(mesh, "weights", f"meshes[{mesh_index}]", count, (0.0,) * count)
    return names, np.array(weights, dtype=np.float64)


def _side_by_side(arrays: list) -> np.ndarray:
    """The primitives' joints or weights (n_p, 4k_p) one after another, zero-padded to the widest."""
    width = max(a.shape[1] for a in arrays)
    return np.concatenate([a if a.shape[1] == width else np.pad(a, ((0, 0), (0, width - a.shape[1]))) for a in arrays])


def _four_largest(file: Document, joints: np.ndarray, weights: np.ndarray, where: str):
    """Merge repeated joints, keep the four largest weights per vertex, renormalize, sort descending."""
    totals = weights.sum(axis=1)
    if (totals <= 1e-12).any():
        file.fail(f"{where}: vertex {int(np.argmax(totals <= 1e-12))} has no weight on any joint")
    weights = weights / totals[:, None]
    if not (weights[:, :-1] >= weights[:, 1:]).all():  # exporters mostly write them sorted already
        order = np.argsort(-weights, axis=1, kind="stable")
        joints = np.take_along_axis(joints, order, axis=1)
        weights = np.take_along_axis(weights, order, axis=1)
    k = MAX_BONES_PER_VERTEX
    if weights.shape[1] > k:
        dropped = weights[:, k:].sum(axis=1)
        changed = int(np.count_nonzero(dropped > 0))
        if changed:
            warnings.warn(
                f"{file.source}: {changed} vertices have more than {k} influences; kept the {k} largest "
                f"and renormalized (the largest weight dropped from one vertex was {dropped.max():.6g})",
                UserWarning,
                stacklevel=4,
            )
        joints, weights = joints[:, :k], weights[:, :k]
        weights = weights / weights.sum(axis=1, keepdims=True)
    if weights.shape[1] < k:
        pad = k - weights.shape[1]
        joints = np.pad(joints, ((0, 0), (0, pad)))
        weights = np.pad(weights, ((0, 0), (0, pad)))
    return joints, weights
