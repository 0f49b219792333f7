"""The node tree and the skeleton of one skin: joint order, names, folded static scale, bone frames.

The file's world matrix of joint ``j`` is written ``G_j = F_j A_j``: a rigid joint frame
``F_j`` (the skeleton's) times a static linear map ``A_j``. With ``F_p``, ``A_p`` of the parent
joint and the nodes between them (above the root joint, for the root) gathered in ``N`` and the
joint's own ``T R S``::

    G_j = F_p A_p N T R S = F_p T(A_p (N t)) (A_p N_linear) R S

so the bone's offset is ``A_p (N t)`` (exact for any scale), ``A_p N_linear = Rot U`` (polar)
gives the relative rotation ``Rot R`` and ``A_j = R^T U R S``. Where ``U`` is one scale (no
uneven scale above the joint) this holds for any animated ``R``: the skeleton is rigid, its
joints' frames are the ``F_j``. Where an uneven ``U`` sits above a joint (the joint is
"sheared"), ``A_j`` would change as ``R`` turns, so the skeleton is built affine instead
(:func:`_affine`): every bone keeps its linear map and forward kinematics composes the file's
``G_j`` itself.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core import quaternion as quat
from skinlab.core.skeleton import Skeleton

from ._document import Document

__all__ = ["Nodes", "Statics", "read_skeleton", "unique_names", "SCALE_TOLERANCE"]

SCALE_TOLERANCE = 1e-5
"""Relative spread of a scale's components (or an animated scale's values) still read as uniform/static."""


class Nodes:
    """The file's node tree, checked (objects, children indices, one parent each, no cycles),
    and the nodes' rest transforms."""

    def __init__(self, file: Document):
        self.file = file
        self.nodes = file.items("nodes")
        self.parent = self._parents()
        done: set = set()  # nodes whose ancestors are known to end at a scene root
        for i in range(len(self.nodes)):
            path, j = {}, i  # (a dict: ordered, and its membership test is O(1))
            while j not in done:
                if j in path:
                    file.fail(f"nodes[{i}]: its ancestors form a cycle through node {j}")
                path[j] = None
                if j not in self.parent:
                    break
                j = self.parent[j]
            done.update(path)

    def _parents(self) -> dict:
        """Each child node's parent, checking that every node is an object with valid children."""
        file, count = self.file, len(self.nodes)
        parent: dict = {}
        for i, node in enumerate(self.nodes):
            if type(node) is not dict:
                file.fail(f"nodes[{i}]: must be an object")
            children = node.get("children", [])
            if type(children) is not list:
                file.fail(f"nodes[{i}].children: must be a list")
            for k, child in enumerate(children):
                if type(child) is not int or not 0 <= child < count:
                    file.fail(f"nodes[{i}].children[{k}]: {child!r} is not an index into nodes (0..{count - 1})")
                if child in parent:
                    file.fail(f"nodes[{i}].children[{k}]: node {child} already has parent {parent[child]}")
                parent[child] = i
        return parent

    def name(self, i: int) -> str:
        """Node ``i``'s name, stripped, or ``node<i>`` when it has none."""
        name = self.nodes[i].get("name")
        return name.strip() if isinstance(name, str) and name.strip() else f"node{i}"

    def parts(self, i: int):
        """Node ``i``'s rest transform ``T R S`` as ``(t, q, stretch)``.

        ``t`` is a (3,) tuple, ``q`` a w-first unit quaternion tuple, ``stretch`` the (3, 3)
        matrix ``S`` or ``None`` for the identity: a TRS node's ``diag(scale)``, a matrix node's
        symmetric factor of its polar decomposition (its ``R`` the rotation factor).
        """
        node, where = self.nodes[i], f"nodes[{i}]"
        return self._matrix_parts(node, where) if "matrix" in node else self._trs_parts(node, where)

    def _matrix_parts(self, node: dict, where: str):
        file = self.file
        m = np.array(file.floats(node, "matrix", where, 16, ())).reshape(4, 4).T
        if m[3, 0] != 0 or m[3, 1] != 0 or m[3, 2] != 0 or m[3, 3] != 1:
            file.fail(f"{where}.matrix: the last row must be (0, 0, 0, 1)")
        determinant = np.linalg.det(m[:3, :3])
        if not math.isfinite(determinant) or determinant <= 0:
            file.fail(f"{where}.matrix: mirrors, collapses or overflows space (determinant {determinant:.3g})")
        rotation, stretch, sigma = kernels.polar(m[:3, :3][None])
        try:
            q = tuple(quat.from_matrix(rotation[0]).tolist())
        except ValueError:  # the polar factor of a matrix too badly scaled for float64
            file.fail(f"{where}.matrix: its scale is out of float64's reach")
        identity = np.abs(sigma - 1.0).max() <= 1e-12
        return tuple(m[:3, 3].tolist()), q, None if identity else stretch[0]

    def _trs_parts(self, node: dict, where: str):
        file = self.file
        t = file.floats(node, "translation", where, 3, (0.0, 0.0, 0.0))
        x, y, z, w = file.floats(node, "rotation", where, 4, (0.0, 0.0, 0.0, 1.0))
        size = math.sqrt(x * x + y * y + z * z + w * w)
        if not size > 1e-6:
            file.fail(f"{where}.rotation: the zero quaternion is no rotation")
        if not math.isfinite(size):
            file.fail(f"{where}.rotation: its length overflows")
        s = file.floats(node, "scale", where, 3, (1.0, 1.0, 1.0))
        if not s[0] * s[1] * s[2] > 0:
            file.fail(f"{where}.scale: {list(s)} mirrors or collapses space")
        return t, (w / size, x / size, y / size, z / size), None if s == (1.0, 1.0, 1.0) else np.diag(s)

    def local(self, i: int) -> np.ndarray:
        """Node ``i``'s rest transform as a 4x4 matrix for column vectors."""
        t, q, stretch = self.parts(i)
        m = np.eye(4)
        m[:3, :3] = quat.to_matrix(np.array(q))
        if stretch is not None:
            m[:3, :3] = m[:3, :3] @ stretch
        m[:3, 3] = t
        return m

    def placed(self, i: int) -> np.ndarray:
        """Node ``i``'s rest transform (4, 4) as the file writes it, for column vectors, where one
        that mirrors space is allowed too (a static mesh's nodes; joints refuse it, :meth:`parts`)."""
        node, where = self.nodes[i], f"nodes[{i}]"
        if "matrix" in node:
            m = np.array(self.file.floats(node, "matrix", where, 16, ())).reshape(4, 4).T
            if m[3, 0] != 0 or m[3, 1] != 0 or m[3, 2] != 0 or m[3, 3] != 1:
                self.file.fail(f"{where}.matrix: the last row must be (0, 0, 0, 1)")
        else:
            s = self.file.floats(node, "scale", where, 3, (1.0, 1.0, 1.0))
            if not s[0] * s[1] * s[2] != 0:
                self.file.fail(f"{where}.scale: {list(s)} collapses space")
            t, q, _ = self._trs_parts({**node, "scale": [abs(x) for x in s]}, where)  # (checked, signs apart)
            m = np.eye(4)
            m[:3, :3] = quat.to_matrix(np.array(q)) * np.array(s)
            m[:3, 3] = t
        determinant = np.linalg.det(m[:3, :3])
        if not (math.isfinite(determinant) and determinant != 0):
            self.file.fail(f"{where}: its transform collapses or overflows space (determinant {determinant:.3g})")
        return m

    def world(self, i: int) -> np.ndarray:
        """Node ``i``'s world matrix at rest (4, 4), for column vectors: its ancestors' transforms
        times its own (:meth:`placed`: mirrors allowed)."""
        world = self.placed(i)
        while i in self.parent:
            i = self.parent[i]
            world = self.placed(i) @ world
        if not np.isfinite(world).all():
            self.file.fail(f"nodes[{i}]: the world transform of a node below it overflows")
        return world

    def moves(self, i: int) -> bool:
        """Whether node ``i``'s rest transform is not the identity."""
        t, q, stretch = self.parts(i)
        return stretch is not None or t != (0.0, 0.0, 0.0) or q != (1.0, 0.0, 0.0, 0.0)

    def between(self, ancestor: int | None, node: int) -> list:
        """Nodes strictly below ``ancestor`` down to ``node`` (inclusive), top first."""
        chain = [node]
        while chain[-1] in self.parent and self.parent[chain[-1]] != ancestor:
            chain.append(self.parent[chain[-1]])
        return list(reversed(chain))

    def moving_between(self, ancestor: int | None, node: int) -> list:
        """The nodes strictly between ``ancestor`` and ``node`` whose rest transform moves, top first."""
        return [j for j in self.between(ancestor, node)[:-1] if self.moves(j)]


class Statics(NamedTuple):
    """How the file's static scale is held, per bone (see :func:`read_skeleton`).

    ``linear[b]`` is the static linear map (3, 3) right of bone ``b``'s rigid joint frame in the
    file's world matrix, ``None`` for the identity, folded into the rigid skeleton (unused when
    ``affine``: the affine skeleton holds its linear maps itself). ``folds[b]`` is
    ``(fixed, turn)``: the affine 4x4 an animated translation of the joint passes through
    (``None``: none) and the rotation an animated rotation is turned by (w-first, ``None``: none).
    ``pre`` holds an affine skeleton's pre-linear maps (``None`` when rigid).
    """

    linear: list
    folds: list
    affine: bool
    pre: list | None


class _Joints(NamedTuple):
    """A skin's joints in bone order: ``nodes[b]`` is bone ``b``'s node, ``skin[b]`` its index in
    ``skins[i].joints``, ``parents[b]`` its parent bone (-1 for the root), ``parent_node`` maps a
    joint node to its parent joint's node (``None`` for the root), ``where`` names the skin."""

    nodes: list
    skin: list
    parents: list
    parent_node: dict
    where: str

    def name(self, b: int) -> str:
        """Bone ``b``'s joint, named for a message."""
        return f"nodes[{self.nodes[b]}] (joint {self.skin[b]} of {self.where})"


def read_skeleton(file: Document, nodes: Nodes, joints: list, where: str, affine: bool = False):
    """The skeleton of a skin's ``joints`` (node indices) at the nodes' rest transforms.

    ``affine=True`` builds the affine skeleton even where no uneven scale sits above a joint
    (for inverse bind matrices that bind joints at different scales).

    Returns ``(skeleton, order, statics, frames)``: the :class:`~skinlab.Skeleton`, the bone
    order (``order[b]`` the index into ``joints`` of bone ``b``, parents first), how static scale
    is held (:class:`Statics`) and the bones' frame rotations (n, 4), w-first. ``where`` names
    the skin (``skins[0]``).
    """
    bones = _joint_order(file, nodes, joints, where)
    names = unique_names([nodes.name(node) for node in bones.nodes])
    rotations, offsets, statics = _affine(file, nodes, bones) if affine else _fold_static_scale(file, nodes, bones)
    bad = ~(np.isfinite(rotations).all(axis=1) & np.isfinite(offsets).all(axis=1))
    if bad.any():
        file.fail(f"{bones.name(int(np.argmax(bad)))}: its transform overflows")
    lengths, frames = _bone_frames(file, bones, rotations, offsets)
    rotations = kernels.normalize(rotations)  # unit, finite (checked above)
    if not statics.affine:
        skeleton = Skeleton.from_arrays(
            names, bones.parents, lengths, rotations, offsets, frames, offsets[0], validate=False
        )
        return skeleton, np.array(bones.skin), statics, frames
    try:  # checked: an affine skeleton's (pre-)linear map may have a determinant that underflows
        skeleton = Skeleton.from_arrays(
            names, bones.parents, lengths, rotations, offsets, frames, offsets[0], statics.linear, statics.pre
        )
    except ValueError as exc:
        file.fail(f"{where}.joints: a joint's static scale is out of float64's reach ({exc})")
    return skeleton, np.array(bones.skin), statics, frames


def _joint_order(file: Document, nodes: Nodes, joints: list, where: str) -> _Joints:
    """The joints in bone order (skin order, each after its parent joint), refusing more than one root."""
    parent_node = _joint_parents(nodes, joints)
    roots = [k for k, node in enumerate(joints) if parent_node[node] is None]
    if len(roots) != 1:
        names = [nodes.name(joints[k]) for k in roots]
        file.fail(f"{where}.joints: the joints form {len(roots)} trees (roots {names}); skinlab needs one root joint")
    order = _parents_first(joints, parent_node)
    bone_of = {joints[k]: b for b, k in enumerate(order)}
    parents = [-1 if parent_node[joints[k]] is None else bone_of[parent_node[joints[k]]] for k in order]
    return _Joints([joints[k] for k in order], order, parents, parent_node, where)


def _joint_parents(nodes: Nodes, joints: list) -> dict:
    """Each joint node's nearest joint ancestor (``None`` for none); every node above a joint is walked once."""
    joint_set, above = set(joints), {}  # above[j]: the nearest joint strictly above node j
    for node in joints:
        path, j = [], node
        while j in nodes.parent and j not in above:
            path.append(j)
            j = nodes.parent[j]
            if j in joint_set:
                break
        if path:  # j is path[-1]'s parent: a joint, a node already walked, or a root
            found = j if j in joint_set else above.get(j)
            for walked in reversed(path):
                above[walked] = found
                found = walked if walked in joint_set else found
    return {node: above.get(node) for node in joints}


def _parents_first(joints: list, parent_node: dict) -> list:
    """Indices into ``joints``, each after its parent joint's: repeated passes over the skin in its
    order, each placing the joints whose parent is placed, computed in one walk down the tree.

    A joint is placed in its parent's pass when it comes after its parent in the skin, else in the
    next one; the order is by pass, then by skin order.
    """
    children: dict = {}
    for k, node in enumerate(joints):
        children.setdefault(parent_node[node], []).append(k)
    walk = list(children.get(None, ()))
    passes = dict.fromkeys(walk, 0)
    for k in walk:  # (walk grows as it is read: breadth first)
        for child in children.get(joints[k], ()):
            passes[child] = passes[k] + (child < k)
            walk.append(child)
    return sorted(passes, key=lambda k: (passes[k], k))


def unique_names(names: list) -> list:
    """``names`` with repeats made unique: the second ``"a"`` becomes ``"a.2"``, the third ``"a.3"``."""
    unique, seen = [], set()
    for name in names:
        base, n = name, 1
        while name in seen:
            n += 1
            name = f"{base}.{n}"
        seen.add(name)
        unique.append(name)
    return unique


def _fold_static_scale(file: Document, nodes: Nodes, bones: _Joints):
    """The bones' rotations (n, 4), near unit, and offsets (n, 3) with the static transforms of
    the nodes between joints and the parent joints' static linear maps folded in (module
    documentation), and how static scale is held; the affine skeleton's (:func:`_affine`) where
    a joint is sheared."""
    n = len(bones.nodes)
    parts = [nodes.parts(node) for node in bones.nodes]
    rotations = np.array([q for _, q, _ in parts])  # the joints' own, where no node sits between two
    offsets = np.array([t for t, _, _ in parts])
    linear: list = [stretch for _, _, stretch in parts]
    folds: list = [(None, None)] * n
    sheared = False
    for b, node in enumerate(bones.nodes):
        above = None if bones.parents[b] < 0 else linear[bones.parents[b]]
        parent = bones.parent_node[node]
        if above is None and nodes.parent.get(node) == parent:
            continue  # its node's parent is its parent joint's, unscaled: the joint's own transform
        chain = nodes.moving_between(parent, node)
        if not chain and above is None:
            continue
        t, q, stretch = parts[b]
        fixed, turn, uneven, sigma = _folded(file, nodes, chain, above, bones.name(b))
        rotations[b] = quat.multiply(turn, q)
        offsets[b] = fixed[:3, :3] @ t + fixed[:3, 3]
        folds[b] = (fixed, turn)
        sheared = sheared or sigma.max() - sigma.min() > SCALE_TOLERANCE * sigma.max()  # an uneven scale above
        r = quat.to_matrix(np.array(q))
        linear[b] = r.T @ uneven @ r if stretch is None else r.T @ uneven @ r @ stretch
    if sheared:
        return _affine(file, nodes, bones)
    return rotations, offsets, Statics(linear, folds, False, None)


def _folded(file: Document, nodes: Nodes, chain: list, above, where: str):
    """The fixed transform of the non-joint nodes ``chain`` between a joint (named by ``where``)
    and its parent joint, and its polar factors.

    Returns ``(fixed, turn, stretch, sigma)``: the 4x4 affine product of the nodes' local
    matrices, with the parent's static linear map ``above`` (3, 3) left of it unless ``None``;
    its 3x3 part's rotation as a w-first quaternion, its symmetric stretch (3, 3) and that
    stretch's eigenvalues (3,).
    """
    fixed = np.eye(4)
    for j in chain:
        fixed = fixed @ nodes.local(j)
    if above is not None:
        fixed[:3] = above @ fixed[:3]
    if not np.isfinite(fixed).all():
        file.fail(f"{where}: the transforms above it overflow")
    turn, stretch, sigma = kernels.polar(fixed[:3, :3][None])
    if not sigma.min() > 0:
        file.fail(f"{where}: the transforms above it collapse space")
    try:
        turn = quat.from_matrix(turn[0])
    except ValueError:  # the polar factor of a matrix too badly scaled for float64
        file.fail(f"{where}: the scale above it is out of float64's reach")
    return fixed, turn, stretch[0], sigma[0]


def _affine(file: Document, nodes: Nodes, bones: _Joints):
    """Rotations, offsets and (pre-)linear maps of an affine skeleton whose world matrices are the file's.

    With the nodes between joint ``j`` and its parent joint (above the root joint, for the root)
    gathered in ``N`` and the joint's own ``T R S``::

        G_j = G_p N T R S = G_p T(N t) N_linear R S,   N_linear = Rot U = (Rot U Rot^T) Rot (polar)

    so the offset, in the parent's affine frame, is ``N t``, the relative rotation ``Rot R``,
    the linear map ``S`` and the pre-linear map ``Rot U Rot^T``, exact for any animated ``R``
    (``None`` where ``U`` is the identity). Returns ``(rotations (n, 4) w-first, offsets (n, 3),
    folded)``, the lists of maps with ``None`` for the identity, the folds as :class:`Statics`
    holds them.
    """
    n = len(bones.nodes)
    rotations = np.empty((n, 4))
    offsets = np.empty((n, 3))
    linear: list = [None] * n
    pre: list = [None] * n
    folds: list = [(None, None)] * n
    for b, node in enumerate(bones.nodes):
        t, q, stretch = nodes.parts(node)
        chain = nodes.moving_between(bones.parent_node[node], node)
        if not chain:
            rotations[b], offsets[b], linear[b] = q, t, stretch
            continue
        fixed, turn, _, sigma = _folded(file, nodes, chain, None, bones.name(b))
        rotations[b] = quat.multiply(turn, q)
        offsets[b] = fixed[:3, :3] @ t + fixed[:3, 3]
        folds[b] = (fixed, turn)
        linear[b] = stretch
        if np.abs(sigma - 1.0).max() > 1e-12:
            pre[b] = fixed[:3, :3] @ quat.to_matrix(quat.conjugate(turn))  # N_linear Rot^T = Rot U Rot^T
    return rotations, offsets, Statics(linear, folds, True, pre)


def _bone_frames(file: Document, bones: _Joints, rotations: np.ndarray, offsets: np.ndarray):
    """Each bone's length (n,) and frame rotation (n, 4), w-first: the bone, drawn from its head
    towards its tail (:func:`_tails`), points along ``(0, 1, 0)`` (skeleton.BONE_DIRECTION) in it."""
    tails = _tails(np.array(bones.parents), rotations, offsets)
    lengths = np.sqrt(np.einsum("ij,ij->i", tails, tails))
    if not np.isfinite(lengths).all():
        file.fail(f"{bones.name(int(np.argmax(~np.isfinite(lengths))))}: its bone's length overflows")
    frames = np.zeros((len(lengths), 4))
    frames[:, 0] = 1.0  # the identity, for a bone of length zero
    drawn = lengths > 0
    if drawn.any():
        frames[drawn] = kernels.from_y_axis(tails[drawn] / lengths[drawn, None])
    return lengths, frames


def _tails(parents: np.ndarray, rotations: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """Each bone's tail in its joint frame (n, 3): the mean of its children's offsets; for a leaf,
    on in its parent's direction at half the parent's length (zero for a lone root)."""
    n = len(parents)
    children = np.bincount(parents[1:], minlength=n)
    slots = (parents[1:, None] * 3 + np.arange(3)).ravel()
    sums = np.bincount(slots, offsets[1:].ravel(), minlength=3 * n).reshape(n, 3)
    tails = sums / np.maximum(children, 1)[:, None]  # (a leaf's sum is zero)
    leaves = children == 0
    leaves[0] = False
    if leaves.any():  # the rotations are unit quaternions: their conjugates undo them
        direction = kernels.rotate(offsets[leaves], kernels.conjugate(rotations[leaves]))
        size = np.sqrt(np.einsum("ij,ij->i", direction, direction))
        above = tails[parents[leaves]]
        length = 0.5 * np.sqrt(np.einsum("ij,ij->i", above, above))
        usable = (size > 0) & (length > 0)
        tails[leaves] = np.where(usable[:, None], direction * (length / np.where(usable, size, 1.0))[:, None], 0.0)
    return tails
