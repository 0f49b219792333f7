"""The :class:`Pose`, forward kinematics' frozen world-space result, and the checks of one built by hand.

A private module with public names inside: :mod:`skinlab.core.skeleton` re-exports
:class:`Pose` (import it from there, or as ``skinlab.Pose``), and its forward kinematics builds
its poses with :func:`kinematics_pose`, without the checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.validation import as_float_array, frozen_copy

__all__ = ["Pose", "kinematics_pose", "chain_pose"]


@dataclass(frozen=True, eq=False)
class Pose:
    """World-space result of forward kinematics, immutable.

    The arrays are copied in on construction and read-only (``flags.writeable = False``):
    writing into them raises ``ValueError``. For another pose, pose the skeleton and call
    :meth:`Skeleton.forward_kinematics` again, or build a new ``Pose``.

    A ``Pose`` built by hand is checked: distinct string names, each parent ``-1`` or an
    earlier bone, arrays of the shapes below with finite numbers, orientations of unit norm
    (within 1e-6); a wrong type raises ``TypeError``, a wrong value ``ValueError`` naming the
    attribute. Forward kinematics builds its poses without these checks.

    Attributes
    ----------
    names : tuple of str, length n
        Bone names, in the skeleton's (topological) order.
    parents : tuple of int, length n
        Parent index of each bone, -1 for the root.
    heads : numpy.ndarray, shape (n, 3)
        Begin point B of each bone.
    tails : numpy.ndarray, shape (n, 3)
        End point E of each bone.
    orientations : numpy.ndarray, shape (n, 4)
        World orientation of each bone, w-first ``(s, x, y, z)``: it turns ``(0, 1, 0)`` into
        the bone's direction.
    joint_orientations : numpy.ndarray, shape (n, 4), optional
        World orientation of each bone's joint frame (``orientations`` times the inverse of the
        bone's frame rotation); by default equal to ``orientations``. A joint's world matrix,
        as glTF and BVH define it, is this rotation with the translation ``heads``.
    linear : numpy.ndarray, shape (n, 3, 3), optional
        The part of each joint's world matrix that is not rigid: the matrix's 3x3 part is
        ``to_matrix(joint_orientations) @ linear`` (for column vectors). ``None`` (the default)
        means the identity for every bone, a rigid pose; forward kinematics of a skeleton with
        linear maps gives each joint's symmetric stretch (see the module documentation).
    """

    names: tuple
    parents: tuple
    heads: np.ndarray
    tails: np.ndarray
    orientations: np.ndarray
    joint_orientations: np.ndarray | None = None
    linear: np.ndarray | None = None

    def joint_matrices(self) -> np.ndarray:
        """World 4x4 matrices of the joint frames, shape (n, 4, 4), for column vectors.

        ``M[:3, :3]`` is the rotation of :attr:`joint_orientations` (times :attr:`linear` when
        the pose has it), ``M[:3, 3]`` the head.
        """
        matrices = np.zeros((self.n_bones, 4, 4))
        matrices[:, :3, :3] = quat.to_matrix(self.joint_orientations)
        if self.linear is not None:
            matrices[:, :3, :3] = matrices[:, :3, :3] @ self.linear
        matrices[:, :3, 3] = self.heads
        matrices[:, 3, 3] = 1.0
        return matrices

    def __post_init__(self):
        names, parents = _pose_bones(self.names, self.parents)
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "parents", parents)
        n = len(names)
        for name, tail in (("heads", (3,)), ("tails", (3,)), ("orientations", (4,))):
            object.__setattr__(self, name, _pose_array(getattr(self, name), name, n, tail))
        if self.joint_orientations is None:
            object.__setattr__(self, "joint_orientations", self.orientations)
        else:
            joints = _pose_array(self.joint_orientations, "joint_orientations", n, (4,))
            object.__setattr__(self, "joint_orientations", joints)
        if self.linear is not None:
            object.__setattr__(self, "linear", _pose_array(self.linear, "linear", n, (3, 3)))

    def __repr__(self) -> str:
        shown = ", ".join(self.names[:6]) + (", ..." if self.n_bones > 6 else "")
        return f"Pose({self.n_bones} bones: {shown}{'' if self.rigid else '; with linear parts'})"

    @property
    def rigid(self) -> bool:
        """Whether every joint's world matrix is a rotation and a translation (no :attr:`linear`)."""
        return self.linear is None

    @property
    def n_bones(self) -> int:
        """Number of bones."""
        return len(self.names)

    @property
    def lengths(self) -> np.ndarray:
        """Bone lengths, shape (n,)."""
        return np.linalg.norm(self.tails - self.heads, axis=-1)

    def index(self, name: str) -> int:
        """Index of the bone called ``name``."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"name: no bone called {name!r}; bones are {list(self.names)}") from None


def kinematics_pose(names, parents, heads, tails, orientations, joint_orientations, linear) -> Pose:
    """A :class:`Pose` of arrays forward kinematics (or a reader's bind pose) has just computed and
    checked, and nothing else holds.

    What the caller promises, so that nothing is copied or checked: ``names`` and ``parents``
    tuples of n, ``heads`` and ``tails`` float64 (n, 3), ``orientations`` and
    ``joint_orientations`` unit float64 (n, 4) (``joint_orientations`` may be ``orientations``
    itself), ``linear`` float64 (n, 3, 3) or ``None``. The arrays are made read-only here.
    """
    for array in (heads, tails, orientations, joint_orientations, linear):
        if array is not None:
            array.setflags(write=False)
    pose = object.__new__(Pose)
    pose.__dict__.update(  # the frozen dataclass's fields, without a __setattr__ call each
        names=names,
        parents=parents,
        heads=heads,
        tails=tails,
        orientations=orientations,
        joint_orientations=joint_orientations,
        linear=linear,
    )
    return pose


def chain_pose(pose: Pose, rows: list, names: tuple) -> Pose:
    """The rows ``rows`` of ``pose`` (a path from the root, root first) as a pose of a chain.

    ``names`` are those bones' names; the chain's parents are ``(-1, 0, 1, ...)``. Built with
    :func:`kinematics_pose`, so ``pose`` must be forward kinematics' own.
    """
    orientations = pose.orientations[rows]
    joints = orientations if pose.joint_orientations is pose.orientations else pose.joint_orientations[rows]
    linear = None if pose.linear is None else pose.linear[rows]
    parents = tuple(range(-1, len(rows) - 1))
    return kinematics_pose(names, parents, pose.heads[rows], pose.tails[rows], orientations, joints, linear)


def _pose_bones(names, parents) -> tuple[tuple, tuple]:
    """A pose's ``names`` (distinct strings) and ``parents`` (-1 for a root, else an earlier
    bone's index: topological order), as tuples."""
    names, parents = tuple(names), tuple(parents)
    for i, name in enumerate(names):
        if not isinstance(name, str):
            raise TypeError(f"names: bone {i}'s name is a {type(name).__name__}, not a str")
    if len(set(names)) != len(names):
        raise ValueError(f"names: bone names repeat ({sorted(n for n in set(names) if names.count(n) > 1)[:5]})")
    if len(parents) != len(names):
        raise ValueError(f"parents: expected {len(names)} parents (one per bone), got {len(parents)}")
    for i, parent in enumerate(parents):
        if isinstance(parent, bool) or not isinstance(parent, (int, np.integer)):
            raise TypeError(f"parents: bone {i}'s parent is a {type(parent).__name__}, not an int")
        if not -1 <= parent < i:
            raise ValueError(f"parents: bone {i}'s parent {parent} is not -1 or an earlier bone (0..{i - 1})")
    return names, tuple(int(p) for p in parents)


_UNIT_TOLERANCE = 1e-6
"""How far from 1 the norm of a :class:`Pose`'s orientation may be."""


def _pose_array(value, name: str, n: int, tail: tuple) -> np.ndarray:
    """One of a pose's arrays as a read-only float64 copy of shape ``(n, *tail)``, finite, and for
    orientations (``tail == (4,)``) of unit norm."""
    array = as_float_array(value, name)
    if array.shape != (n, *tail):
        raise ValueError(f"{name}: expected shape {(n, *tail)}, got {array.shape}")
    if tail == (4,) and n:
        error = np.abs(np.linalg.norm(array, axis=1) - 1.0)
        if not np.all(error <= _UNIT_TOLERANCE):
            bone = int(np.argmax(~(error <= _UNIT_TOLERANCE)))
            raise ValueError(
                f"{name}: bone {bone}'s quaternion has norm {np.linalg.norm(array[bone]):.6g}, not 1 "
                "(normalize it: skinlab.quaternion.normalize)"
            )
    return frozen_copy(array)
