"""The one forward-kinematics walk behind :meth:`skinlab.core.skeleton.Skeleton.forward_kinematics`.

A private module with public names inside. The rules it follows are the skeleton module's
(offsets, frame rotations, linear maps). Each joint's world transform is its parent's times its
own, composed down the tree for all bones at once by doubling (:func:`down_the_tree`), its 3x3
part as a quaternion (rigid joints) or as a matrix (where a bone has a linear map); every head
is then the sum of the steps on its path from the root (each the bone's offset, else its
parent's bone, turned by the parent's joint), and every tail its head plus its bone turned by
its own joint. :class:`Tables` holds what :func:`walk` reads besides the rotations (built once
per edit of the skeleton's bones).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skinlab.core import _compiled as compiled
from skinlab.core import _kernels as kernels
from skinlab.core import quaternion as quat
from skinlab.core._pose import Pose, kinematics_pose

__all__ = ["IDENTITY", "Tables", "down_the_tree", "walk"]

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
"""The identity quaternion, w-first: the rotation of the sentinel row and of a plain frame."""


def down_the_tree(values: np.ndarray, jumps: list, compose) -> np.ndarray:
    """Every bone's row composed with its ancestors' rows, root first: the one tree walk.

    ``values`` holds one row per bone and, last, a sentinel row that ``compose`` keeps as it is
    (the identity, or zero for a sum). ``jumps[k]`` maps each row to its ``2**k``-th ancestor
    (the sentinel past the root), so after round ``k`` each row is ``compose`` of the ``2**k``
    rows from its ancestor down to itself, and after the last round of its whole path from the
    root. ``compose(above, rows)``: the quaternion product, the matrix product or the sum.
    """
    for ancestor in jumps:
        values = compose(values[ancestor], values)
    return values


@dataclass(frozen=True, eq=False)
class Tables:
    """What :func:`walk` reads besides the rotations (a skeleton keeps them until an edit).

    Rows run over the n bones and a sentinel row n (the root's parent).
    """

    names: tuple
    parents: tuple
    jumps: list
    """(n + 1,) ancestor tables for :func:`down_the_tree`, ``ceil(log2(depth + 1))`` of them."""
    vectors: np.ndarray
    """(2n, 3) each head's step from its parent's head in the parent's joint frame (zero for the
    root), then each tail's from its head in the bone's joint frame, ``rotate((0, length, 0), f)``."""
    turned: np.ndarray
    """(2n,) the joint whose world matrix turns each of ``vectors``: each step's parent (n, the
    identity sentinel, for the root), each bone's own."""
    paths: np.ndarray
    """The rows of ``vectors`` summed into each head (its path's steps from the root) and then
    each tail (those and its bone), one after another, ``starts (2n,)`` where each begins: twice
    the sum of the bones' depths plus 3n entries (about 600 for the humanoid)."""
    starts: np.ndarray
    frames: np.ndarray | None
    """(n, 4) the frame rotations, ``None`` when all are the identity."""
    pre: np.ndarray | None
    """(n + 1, 3, 3) the pre-linear maps (identities where absent), ``None`` for a rigid skeleton."""
    linear: np.ndarray | None
    """(n + 1, 3, 3) the linear maps, likewise."""

    @classmethod
    def of(cls, names: list, parents: list, lengths: list, offsets: list, frames: list, pre: list, linear: list):
        """The tables of a skeleton's bones, given as its per-bone lists (topological order).

        Parameters
        ----------
        names : list of str, length n
        parents : list of int, length n
            -1 for the root, else an earlier bone's index.
        lengths : list of float, length n
        offsets : list of (numpy.ndarray of shape (3,) or None), length n
            ``None`` where the head is the parent's tail.
        frames : list of (numpy.ndarray of shape (4,) or None), length n
            Frame rotations, w-first; ``None`` for the identity.
        pre, linear : list of (numpy.ndarray of shape (3, 3) or None), length n
            The static maps; ``None`` for the identity.

        Returns
        -------
        Tables
            Read-only arrays.
        """
        n = len(parents)
        depth = []
        for p in parents:
            depth.append(0 if p < 0 else depth[p] + 1)
        above = np.array([n if p < 0 else p for p in parents] + [n])
        jumps, ancestor = [], above
        for _ in range(max(depth).bit_length()):  # 2**k ancestors up reach past the root: 2**k > depth
            jumps.append(ancestor)
            ancestor = ancestor[ancestor]
        frame_rows = None
        along = np.zeros((n, 3))
        along[:, 1] = lengths  # BONE_DIRECTION * length
        if any(f is not None for f in frames):
            frame_rows = np.array([IDENTITY if f is None else f for f in frames])
            along = kernels.rotate(along, frame_rows)
        steps = np.zeros((n, 3))
        for i, (p, offset) in enumerate(zip(parents, offsets)):
            if p >= 0:
                steps[i] = along[p] if offset is None else offset
        paths: list = []  # each bone's path from the root, root first
        for i, p in enumerate(parents):
            paths.append([*(paths[p] if p >= 0 else []), i])
        rows = [*paths, *([*path, n + path[-1]] for path in paths)]
        starts = np.cumsum([0] + [len(r) for r in rows[:-1]])
        turned = np.concatenate([above[:n], np.arange(n)])
        paths = np.concatenate(rows)
        pre_rows = linear_rows = None
        if any(a is not None for a in (*pre, *linear)):
            pre_rows, linear_rows = (
                np.array([np.eye(3) if a is None else a for a in [*maps, None]]) for maps in (pre, linear)
            )
        vectors = np.vstack([steps, along])
        tables = cls(
            tuple(names), tuple(parents), jumps, vectors, turned, paths, starts, frame_rows, pre_rows, linear_rows
        )
        for array in (*jumps, vectors, turned, paths, starts, frame_rows, pre_rows, linear_rows):
            if array is not None:
                array.flags.writeable = False
        return tables


def walk(tables: Tables, rotations: np.ndarray, root: np.ndarray) -> Pose:
    """Forward kinematics of the bones ``tables`` describes, turned by ``rotations``.

    Parameters
    ----------
    tables : Tables
    rotations : numpy.ndarray, shape (n, 4)
        Each bone's unit rotation relative to its parent, w-first.
    root : numpy.ndarray, shape (3,)
        Where the root begins.

    Returns
    -------
    Pose
        ``heads (n, 3)``, ``tails (n, 3)``, ``orientations (n, 4)``; with linear maps also
        ``linear (n, 3, 3)``, each joint's stretch.
    """
    n = len(tables.names)
    kernel = compiled.walk_kernel() if tables.linear is None else None
    if kernel is not None:  # rigid joints, compiled: bone after bone
        return _compiled_walk(kernel, tables, rotations, root)
    if tables.linear is None:  # rigid joints: their quaternions compose, as 4x4 left-multiplication matrices
        left = np.empty((n + 1, 16))  # L(q) for each bone's rotation, then the sentinel row's identity
        np.matmul(rotations, kernels.LEFT, out=left[:n])
        left[n] = kernels.LEFT[0]
        joints = down_the_tree(left.reshape(n + 1, 4, 4), tables.jumps, np.matmul)[:, :, 0]  # unit to rounding
        world, joints, stretch = kernels.to_matrix(joints), joints[:n], None
    else:  # affine joints: their 3x3 matrices compose
        local = tables.pre @ kernels.to_matrix(np.vstack([rotations, IDENTITY])) @ tables.linear  # sentinel: identity
        world = down_the_tree(local, tables.jumps, np.matmul)
        rotation, stretch, _ = kernels.polar(world[:n])
        joints = quat.from_matrix(rotation)
    vectors = np.einsum("nij,nj->ni", world[tables.turned], tables.vectors)  # steps, then bones: world frame
    vectors[0] = root  # the root's step (zero) from the origin
    points = np.add.reduceat(vectors[tables.paths], tables.starts)  # each point: its path's vectors summed
    heads, tails = points[:n], points[n:]
    orientations = joints
    if tables.frames is not None:
        orientations = kernels.normalize(kernels.multiply(joints, tables.frames))
    return kinematics_pose(tables.names, tables.parents, heads, tails, orientations, joints, stretch)


_NO_FRAMES = np.empty((0, 4))
_NO_FRAMES.flags.writeable = False  # read-only as the tables' frames: one compiled version serves both


def _compiled_walk(kernel, tables: Tables, rotations: np.ndarray, root: np.ndarray) -> Pose:
    """:func:`walk` of rigid joints by :func:`skinlab.core._jit.rigid_walk` (the same numbers, to rounding)."""
    n = len(tables.names)
    joints, heads, tails = np.empty((n, 4)), np.empty((n, 3)), np.empty((n, 3))
    frames = _NO_FRAMES if tables.frames is None else tables.frames
    orientations = joints if tables.frames is None else np.empty((n, 4))
    kernel(rotations, tables.turned[:n], tables.vectors, frames, root, joints, orientations, heads, tails)
    return kinematics_pose(tables.names, tables.parents, heads, tails, orientations, joints, None)
