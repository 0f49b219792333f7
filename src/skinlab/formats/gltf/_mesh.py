"""The skinned mesh of one skin: its triangle primitives merged, with ``JOINTS_n``/``WEIGHTS_n``.

Weights are renormalized; more than four influences keep the four largest (with a warning).
"""

from __future__ import annotations

import warnings

import numpy as np

from skinlab.core.binding import MAX_BONES_PER_VERTEX
from skinlab.core.mesh import Mesh

from ._document import Document
from ._nodes import Nodes

__all__ = ["read_mesh"]


def read_mesh(file: Document, nodes: Nodes, skin: int, n_joints: int):
    """The merged triangle primitives of the first node using ``skin``, with JOINTS/WEIGHTS.

    Returns ``(mesh, joints, weights)``: the :class:`~skinlab.Mesh`, each vertex's four skin
    joint indices (v, 4) and weights (v, 4), sorted by weight, largest first, rows summing to 1.
    """
    users = [i for i, node in enumerate(nodes.nodes) if node.get("skin") == skin and "mesh" in node]
    if not users:
        file.fail(f"skins[{skin}]: no node with a mesh uses this skin")
    mesh_index = nodes.nodes[users[0]]["mesh"]
    mesh = file.item("meshes", mesh_index, f"nodes[{users[0]}].mesh")
    primitives = mesh.get("primitives")
    if not isinstance(primitives, list) or not primitives:
        file.fail(f"meshes[{mesh_index}].primitives: must be a non-empty list")
    parts, start = [], 0
    for p, primitive in enumerate(primitives):
        part = _primitive(file, primitive, f"meshes[{mesh_index}].primitives[{p}]", n_joints)
        if part[1] is None and any(earlier[1] is not None for earlier in parts):
            file.fail(f"meshes[{mesh_index}].primitives[{p}].attributes: has no NORMAL while earlier primitives do")
        parts.append((part[0], part[1], part[2] + start, part[3], part[4]))
        start += len(part[0])
    positions, normals, triangles, joints, weights = zip(*parts)
    joints, weights = _side_by_side(joints), _side_by_side(weights)
    positions, triangles = np.concatenate(positions), np.concatenate(triangles)
    given = [normal for normal in normals if normal is not None]
    if not given:  # positions finite (read so), indices in range (checked above), normals computed
        mesh = Mesh(positions, triangles, validate=False)
    else:
        try:
            mesh = Mesh(positions, triangles, np.concatenate(given))
        except ValueError as exc:  # a zero-length normal
            file.fail(f"meshes[{mesh_index}]: {exc}")
    indices, weights = _four_largest(file, joints, weights, f"meshes[{mesh_index}]")
    return mesh, indices, weights


def _primitive(file: Document, primitive, where: str, n_joints: int):
    """One triangle primitive (``where``): ``(positions (n, 3), normals (n, 3) or None,
    triangles (m, 3) int64, joints (n, 4k), weights (n, 4k))``."""
    if not isinstance(primitive, dict):
        file.fail(f"{where}: must be an object")
    if primitive.get("mode", 4) != 4:
        file.fail(f"{where}.mode: {primitive.get('mode')!r}; only triangles (4) are read")
    attributes = primitive.get("attributes")
    if not isinstance(attributes, dict) or "POSITION" not in attributes:
        file.fail(f"{where}.attributes: needs POSITION")
    position = file.get("accessor", attributes["POSITION"], f"{where}.attributes.POSITION")
    if position.shape[1] != 3 or position.dtype != np.float64:
        file.fail(f"{where}.attributes.POSITION: must be float VEC3")
    n = len(position)
    normal = None
    if "NORMAL" in attributes:
        normal = file.get("accessor", attributes["NORMAL"], f"{where}.attributes.NORMAL")
        if normal.shape != (n, 3):
            file.fail(f"{where}.attributes.NORMAL: must be VEC3 with one per vertex ({n})")
    triangles = _triangles(file, primitive, n, where)
    joints, weights = _influences(file, attributes, n, n_joints, where)
    return position, normal, triangles, joints, weights


def _triangles(file: Document, primitive: dict, n: int, where: str) -> np.ndarray:
    """The primitive's triangles (m, 3), int64 indices into its ``n`` vertices."""
    if "indices" in primitive:
        index = file.get("accessor", primitive["indices"], f"{where}.indices")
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


def _influences(file: Document, attributes: dict, n: int, n_joints: int, where: str):
    """The primitive's ``JOINTS_k``/``WEIGHTS_k`` sets side by side: joints (n, 4k) int64, weights (n, 4k)."""
    joints, weights = [], []
    k = 0
    while f"JOINTS_{k}" in attributes or f"WEIGHTS_{k}" in attributes:
        name = f"{where}.attributes"
        if f"JOINTS_{k}" not in attributes or f"WEIGHTS_{k}" not in attributes:
            file.fail(f"{name}: JOINTS_{k} and WEIGHTS_{k} come in pairs")
        j = file.get("accessor", attributes[f"JOINTS_{k}"], f"{name}.JOINTS_{k}")
        w = file.get("accessor", attributes[f"WEIGHTS_{k}"], f"{name}.WEIGHTS_{k}")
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


def _side_by_side(arrays: tuple) -> np.ndarray:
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
