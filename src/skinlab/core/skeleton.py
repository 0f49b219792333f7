"""Bones, skeletons and forward kinematics (thesis sections 3.1 and 3.3).

A skeleton is a tree of bones. Each bone has a name, a length and a rotation relative to its
parent (a w-first unit quaternion). In its own frame a bone points along ``(0, 1, 0)``. Forward
kinematics walks the tree once from the root (thesis sections 3.3 and 3.5.1)::

    orientation = parent orientation * relative rotation
    tail        = head + rotate((0, 1, 0), orientation) * length
    child head  = parent tail

Bones are kept in topological order: a parent always has a smaller index than its children.

Imported rigs (BVH, glTF) need two more things per bone, both optional, whose defaults are the
thesis's rule above:

* an **offset**: the bone's head in its parent's *joint frame* (origin at the parent's head),
  instead of the parent's tail, so that several children of one joint can sit at different
  places and a joint can sit at its parent's origin;
* a **frame rotation** ``f``: the fixed rotation from the bone's joint frame, in which the
  file gives rotations and offsets, to the bone's own frame, in which it points along
  ``(0, 1, 0)`` (its tail, drawn towards the child). With it::

      joint orientation = parent joint orientation * relative rotation
      orientation       = joint orientation * f
      head              = parent head + rotate(offset, parent joint orientation)

Without a frame rotation the joint frame is the bone's frame (``f`` is the identity).

A glTF rig with an uneven static scale above a joint that turns needs two more, both static 3x3
maps with positive determinants: a **linear map** ``L`` right of the bone's rotation (the
node's own scale) and a **pre-linear map** ``P`` left of it (a scale between the joint and its
parent joint), so that the joint's world matrix ``G`` is an affine map rather than a rigid one.
When any bone has one, forward kinematics composes the world matrices as glTF does
(``G_root = T(root_position) P R L``)::

    G_child = G_parent T(offset) P R L        (P, L the identity for a bone without them)
    head    = G's translation
    joint orientation = the rotation of G's 3x3 part (its polar factor Q, G = Q U)
    tail    = G applied to the bone's tail in its joint frame, rotate((0, length, 0), f)

and the :class:`Pose` carries each joint's stretch ``U`` as :attr:`Pose.linear`. Without linear
maps ``G`` is rigid and this is the rule above.

All of these are one walk (:meth:`Skeleton.forward_kinematics`): each joint's world transform
is its parent's times its own, composed down the tree for all bones at once by doubling, its
3x3 part as a quaternion (rigid joints) or as a matrix (where a bone has a linear map); every
head is then the sum of the steps on its path from the root (each the bone's offset, else its
parent's bone, turned by the parent's joint), and every tail its head plus its bone turned by
its own joint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core import quaternion as quat
from skinlab.core._io import warn_deprecated
from skinlab.core.validation import as_float_array, check_real, frozen_copy

__all__ = [
    "Skeleton",
    "Pose",
    "check_rigid_skeleton",
    "BONE_DIRECTION",
    "SKELETON_FORMAT",
    "SKELETON_VERSION",
    "SKELETON_VERSIONS",
]

BONE_DIRECTION = np.array([0.0, 1.0, 0.0])
"""A bone's rest direction in its own frame, ``(0, 1, 0)`` ("up")."""

_IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
SKELETON_FORMAT = "skinlab-skeleton"
SKELETON_VERSION = 3
"""The newest skeleton file version (:mod:`skinlab.formats.skinlab_json`): written when a bone
has a linear or pre-linear map; a skeleton without them is written as version 2 when a bone has
an offset or a frame rotation, else as version 1, byte for byte as before."""

SKELETON_VERSIONS = (1, 2, 3)
"""The skeleton file versions ``skinlab.load`` reads."""


def check_rigid_skeleton(skeleton: Skeleton, why: str) -> None:
    """Refuse a skeleton with linear maps (an affine skeleton) for work that moves rigid joints only.

    Parameters
    ----------
    skeleton : Skeleton
    why : str
        What cannot follow a shear, ending the message (``"inverse kinematics solves rigid
        chains only"``).

    Raises
    ------
    ValueError
        ``skeleton`` has linear maps: a glTF file's uneven static scale above a joint.
    """
    if skeleton.has_linear:
        raise ValueError(
            "skeleton: has linear maps (an affine skeleton, from a glTF file with an uneven static scale "
            f"above a joint); {why}"
        )


def _per_bone(values, name: str, n: int, width: int) -> np.ndarray:
    """``values`` as a finite float array of shape (n, width), else a ``ValueError`` naming ``name``."""
    array = as_float_array(values, name, last_dim=width, ndim=2)
    if array.shape[0] != n:
        raise ValueError(f"{name}: expected {n} rows (one per bone), got {array.shape[0]}")
    return array


def _maps_or_none(maps, n: int) -> list:
    """n static maps as float (3, 3) arrays, ``None`` for absent and identity ones (none: ``maps`` is ``None``)."""
    if maps is None:
        return [None] * n
    eye = np.eye(3)
    return [None if a is None or np.array_equal(a, eye) else np.array(a, dtype=np.float64) for a in maps]


def _down_the_tree(values: np.ndarray, jumps: list, compose) -> np.ndarray:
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
class _Tables:
    """What :meth:`Skeleton.forward_kinematics` reads besides the rotations (kept until an edit).

    Rows run over the n bones and a sentinel row n (the root's parent).
    """

    names: tuple
    parents: tuple
    jumps: list
    """(n + 1,) ancestor tables for :func:`_down_the_tree`, ``ceil(log2(depth + 1))`` of them."""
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
    def of(cls, skeleton: Skeleton) -> _Tables:
        """The tables of ``skeleton``'s bones as they are now."""
        parents, n = skeleton._parents, len(skeleton._parents)
        depth = []
        for p in parents:
            depth.append(0 if p < 0 else depth[p] + 1)
        above = np.array([n if p < 0 else p for p in parents] + [n])
        jumps, ancestor = [], above
        for _ in range(max(depth).bit_length()):  # 2**k ancestors up reach past the root: 2**k > depth
            jumps.append(ancestor)
            ancestor = ancestor[ancestor]
        frames = None
        along = np.zeros((n, 3))
        along[:, 1] = skeleton._lengths  # BONE_DIRECTION * length
        if any(f is not None for f in skeleton._frames):
            frames = np.array([_IDENTITY if f is None else f for f in skeleton._frames])
            along = kernels.rotate(along, frames)
        steps = np.zeros((n, 3))
        for i, (p, offset) in enumerate(zip(parents, skeleton._offsets)):
            if p >= 0:
                steps[i] = along[p] if offset is None else offset
        paths: list = []  # each bone's path from the root, root first
        for i, p in enumerate(parents):
            paths.append([*(paths[p] if p >= 0 else []), i])
        rows = [*paths, *([*path, n + path[-1]] for path in paths)]
        starts = np.cumsum([0] + [len(r) for r in rows[:-1]])
        turned = np.concatenate([above[:n], np.arange(n)])
        paths = np.concatenate(rows)
        pre = linear = None
        if skeleton.has_linear:
            pre, linear = (
                np.array([np.eye(3) if a is None else a for a in [*maps, None]])
                for maps in (skeleton._pre, skeleton._linear)
            )
        vectors = np.vstack([steps, along])
        tables = cls(tuple(skeleton._names), tuple(parents), jumps, vectors, turned, paths, starts, frames, pre, linear)
        for array in (*jumps, vectors, turned, paths, starts, frames, pre, linear):
            if array is not None:
                array.flags.writeable = False
        return tables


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

    @classmethod
    def _from_kinematics(cls, names, parents, heads, tails, orientations, joint_orientations, linear) -> Pose:
        """A pose of arrays forward kinematics has just computed and nothing else holds.

        What the caller promises, so that nothing is copied or checked: ``names`` and ``parents``
        tuples of n, ``heads`` and ``tails`` float64 (n, 3), ``orientations`` and
        ``joint_orientations`` unit float64 (n, 4) (``joint_orientations`` may be ``orientations``
        itself), ``linear`` float64 (n, 3, 3) or ``None``. The arrays are made read-only here.
        """
        for array in (heads, tails, orientations, joint_orientations, linear):
            if array is not None:
                array.setflags(write=False)
        pose = object.__new__(cls)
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


class Skeleton:
    """A tree of named bones with lengths and rotations relative to their parents.

    Parameters
    ----------
    root_position : array_like, shape (3,)
        Where the root bone begins; used by :meth:`forward_kinematics` by default.

    Examples
    --------
    >>> import skinlab
    >>> sk = skinlab.Skeleton()
    >>> sk.add_bone("upper_arm", length=1.0)
    0
    >>> sk.add_bone("forearm", parent="upper_arm", length=0.8)
    1
    >>> sk.forward_kinematics().tails[1]
    array([0. , 1.8, 0. ])
    """

    def __init__(self, root_position=(0.0, 0.0, 0.0)):
        self.root_position = root_position
        self._names: list[str] = []
        self._parents: list[int] = []
        self._lengths: list[float] = []
        self._rotations = np.zeros((0, 4))  # (n, 4), the one per-bone value a pose edit writes
        self._offsets: list[np.ndarray | None] = []
        self._frames: list[np.ndarray | None] = []
        self._linear: list[np.ndarray | None] = []
        self._pre: list[np.ndarray | None] = []
        self._kept: _Tables | None = None
        self._lookup: tuple | None = None  # (the names list it indexes, name -> index): _index_of
        self._rotation_rows: np.ndarray | None = None  # room add_bone appends rotations into

    # ----------------------------------------------------------------- properties
    @property
    def root_position(self) -> np.ndarray:
        """Begin point of the root bone, shape (3,)."""
        return self._root_position.copy()

    @root_position.setter
    def root_position(self, value) -> None:
        self._root_position = as_float_array(value, "root_position", last_dim=3, ndim=1).copy()

    @property
    def names(self) -> tuple:
        """Bone names in topological order."""
        return tuple(self._names)

    @property
    def parents(self) -> tuple:
        """Parent index of each bone, -1 for the root."""
        return tuple(self._parents)

    @property
    def lengths(self) -> np.ndarray:
        """Bone lengths, shape (n,)."""
        return np.array(self._lengths, dtype=np.float64)

    @property
    def rotations(self) -> np.ndarray:
        """Rotations relative to the parents, shape (n, 4), w-first (a copy)."""
        return self._rotations.copy()

    @property
    def n_bones(self) -> int:
        """Number of bones."""
        return len(self._names)

    def __len__(self) -> int:
        return len(self._names)

    def __repr__(self) -> str:
        return f"Skeleton({self.n_bones} bones: {', '.join(self._names[:6])}{', ...' if self.n_bones > 6 else ''})"

    def index(self, name: str) -> int:
        """Index of the bone called ``name``; :class:`KeyError` names the known bones."""
        if not isinstance(name, str):
            raise TypeError(f"name: bone names are strings, got {type(name).__name__}")
        try:
            return self._index_of()[name]
        except KeyError:
            raise KeyError(f"name: no bone called {name!r}; bones are {self._names}") from None

    def _index_of(self) -> dict:
        """Name -> index, kept while ``_names`` is the same list (an edit replaces it; add_bone extends both)."""
        if self._lookup is None or self._lookup[0] is not self._names or len(self._lookup[1]) != len(self._names):
            self._lookup = (self._names, {name: i for i, name in enumerate(self._names)})
        return self._lookup[1]

    def children(self, name: str) -> tuple:
        """Names of the direct children of bone ``name``."""
        i = self.index(name)
        return tuple(n for n, p in zip(self._names, self._parents) if p == i)

    def parent(self, name: str):
        """Name of the parent of bone ``name``, or ``None`` for the root."""
        p = self._parents[self.index(name)]
        return None if p < 0 else self._names[p]

    def subtree(self, name: str) -> tuple:
        """Names of ``name`` and all its descendants, in topological order."""
        inside = {self.index(name)}
        for i, p in enumerate(self._parents):
            if p in inside:
                inside.add(i)
        return tuple(self._names[i] for i in sorted(inside))

    def length(self, name: str) -> float:
        """Length of bone ``name``."""
        return self._lengths[self.index(name)]

    def rotation(self, name: str) -> np.ndarray:
        """Rotation of bone ``name`` relative to its parent, shape (4,), w-first."""
        return self._rotations[self.index(name)].copy()

    def offset(self, name: str):
        """Head of bone ``name`` in its parent's joint frame, shape (3,), or ``None``.

        ``None`` (the default) means the thesis's rule: the head is the parent's tail. The root
        has no offset; its head is :attr:`root_position`.
        """
        offset = self._offsets[self.index(name)]
        return None if offset is None else offset.copy()

    def frame_rotation(self, name: str) -> np.ndarray:
        """Fixed rotation from bone ``name``'s joint frame to its own frame, shape (4,), w-first.

        The identity (the default) makes the two frames one.
        """
        frame = self._frames[self.index(name)]
        return quat.identity() if frame is None else frame.copy()

    def linear(self, name: str):
        """Static linear map right of bone ``name``'s rotation, shape (3, 3), or ``None`` (the identity).

        See the module documentation: with linear maps the joints' world matrices are affine.
        """
        linear = self._linear[self.index(name)]
        return None if linear is None else linear.copy()

    def pre_linear(self, name: str):
        """Static linear map between bone ``name``'s offset and its rotation, shape (3, 3), or ``None``.

        ``None`` is the identity; see the module documentation.
        """
        pre = self._pre[self.index(name)]
        return None if pre is None else pre.copy()

    @property
    def has_linear(self) -> bool:
        """Whether any bone has a linear or pre-linear map (forward kinematics then gives a
        non-rigid :class:`Pose`)."""
        return any(a is not None for a in self._linear) or any(a is not None for a in self._pre)

    @property
    def has_offsets(self) -> bool:
        """Whether any bone has an offset or a frame rotation (an imported, not a thesis, rig)."""
        return any(o is not None for o in self._offsets) or any(f is not None for f in self._frames)

    def translation(self, name: str) -> np.ndarray:
        """Head of bone ``name`` in its parent's joint frame, shape (3,), whatever rule placed it.

        The root's is :attr:`root_position`; a bone without an offset sits at its parent's
        tail, ``rotate((0, length, 0), parent's frame rotation)`` in the parent's joint frame.
        """
        i = self.index(name)
        p = self._parents[i]
        if p < 0:
            return self.root_position
        if self._offsets[i] is not None:
            return self._offsets[i].copy()
        return quat.rotate(BONE_DIRECTION * self._lengths[p], self.frame_rotation(self._names[p]))

    def set_translation(self, name: str, translation) -> None:
        """Move bone ``name``'s head: the root's :attr:`root_position`, any other bone's offset.

        Parameters
        ----------
        name : str
        translation : array_like, shape (3,)
            In the parent's joint frame (world space for the root).
        """
        i = self.index(name)
        if self._parents[i] < 0:
            self.root_position = translation
        else:
            self._offsets[i] = self._check_offset(translation)
            self._kept = None

    # ------------------------------------------------------------------- editing
    @staticmethod
    def _check_name(name) -> str:
        if not isinstance(name, str):
            raise TypeError(f"name: bone names are strings, got {type(name).__name__}")
        if not name.strip() or name != name.strip():
            raise ValueError(f"name: bone names must be non-empty without surrounding spaces, got {name!r}")
        return name

    @staticmethod
    def _check_offset(offset):
        if offset is None:
            return None
        return as_float_array(offset, "offset", last_dim=3, ndim=1).copy()

    @staticmethod
    def _check_frame_rotation(frame_rotation):
        if frame_rotation is None:
            return None
        frame = quat.normalize(as_float_array(frame_rotation, "frame_rotation", last_dim=4, ndim=1), "frame_rotation")
        return None if np.array_equal(frame, quat.identity()) else frame

    @staticmethod
    def _check_linear(linear, name: str = "linear"):
        if linear is None:
            return None
        matrix = as_float_array(linear, name, ndim=2)
        if matrix.shape != (3, 3):
            raise ValueError(f"{name}: expected a 3x3 matrix, got shape {matrix.shape}")
        with np.errstate(over="ignore"):  # a huge map's determinant is +inf: it keeps orientation
            determinant = np.linalg.det(matrix)
        if not determinant > 0:
            raise ValueError(f"{name}: must keep orientation and volume (determinant > 0), got {determinant:.3g}")
        return None if np.array_equal(matrix, np.eye(3)) else matrix.copy()

    @staticmethod
    def _check_rotation(rotation, name: str = "rotation") -> np.ndarray:
        """One quaternion, finite and normalized, as :func:`quaternion.normalize` does (in under half its time)."""
        if rotation is None:
            return quat.identity()
        q = as_float_array(rotation, name, last_dim=4, ndim=1)
        w, x, y, z = q.tolist()  # Python floats: an overflow is inf, without numpy's warning machinery
        norm = math.sqrt(w * w + x * x + y * y + z * z)
        if not 1e-150 < norm < 1e150:  # scaled first, as quaternion.normalize does
            return quat.normalize(q, name)
        return q / norm

    def add_bone(
        self,
        name: str,
        parent: str | None = None,
        length: float = 1.0,
        rotation=None,
        offset=None,
        frame_rotation=None,
        linear=None,
        pre_linear=None,
    ) -> int:
        """Add a bone and return its index.

        Parameters
        ----------
        name : str
            Unique, non-empty name.
        parent : str, optional
            Name of an existing bone. ``None`` makes the root; a skeleton has exactly one.
        length : float
            Length, zero or positive (a zero-length bone is a joint drawn as a point).
        rotation : array_like, shape (4,), optional
            Rotation relative to the parent, w-first; normalized here. Default identity: the
            bone continues in its parent's direction (the root points along ``(0, 1, 0)``).
        offset : array_like, shape (3,), optional
            The head in the parent's joint frame; default ``None``, the parent's tail. The
            root takes none (its head is :attr:`root_position`).
        frame_rotation : array_like, shape (4,), optional
            Fixed rotation from the bone's joint frame to its own frame, w-first; default the
            identity (see the module documentation).
        linear : array_like, shape (3, 3), optional
            Static linear map right of the bone's rotation, with a positive determinant;
            default ``None``, the identity (see the module documentation).
        pre_linear : array_like, shape (3, 3), optional
            Static linear map left of the bone's rotation (after its offset), with a positive
            determinant; default ``None``, the identity.

        Returns
        -------
        int
            Index of the new bone (bones are appended, so parents come first).
        """
        name = self._check_name(name)
        index_of = self._index_of()
        if name in index_of:
            raise ValueError(f"name: duplicate bone name {name!r}")
        length = check_real(length, "length", low=0.0)
        rotation = self._check_rotation(rotation)
        offset = self._check_offset(offset)
        frame = self._check_frame_rotation(frame_rotation)
        linear = self._check_linear(linear)
        pre_linear = self._check_linear(pre_linear, "pre_linear")
        parent_index = self._parent_index(name, parent, offset)
        self._append_rotation(rotation)
        index_of[name] = len(self._names)
        self._names.append(name)
        self._parents.append(parent_index)
        self._lengths.append(length)
        self._offsets.append(offset)
        self._frames.append(frame)
        self._linear.append(linear)
        self._pre.append(pre_linear)
        self._kept = None
        return len(self._names) - 1

    def _append_rotation(self, rotation: np.ndarray) -> None:
        """Append a row to ``_rotations``, a view of room that doubles when full (so n adds copy O(n) rows)."""
        n, room = len(self._rotations), self._rotation_rows
        if room is None or self._rotations.base is not room or n == len(room):
            room = self._rotation_rows = np.empty((max(8, 2 * n), 4))
            room[:n] = self._rotations
        room[n] = rotation
        self._rotations = room[: n + 1]

    def _parent_index(self, name: str, parent, offset) -> int:
        """The index of the new bone ``name``'s ``parent`` (-1 for the root), checked."""
        if parent is None and offset is not None:
            raise ValueError(f"offset: the root {name!r} takes no offset; set root_position instead")
        if parent is None:
            if -1 in self._parents:
                root = self._names[self._parents.index(-1)]
                raise ValueError(f"parent: the skeleton already has a root bone {root!r}; give {name!r} a parent")
            return -1
        if not isinstance(parent, str):
            raise TypeError(f"parent: expected a bone name, got {type(parent).__name__}")
        index = self._index_of().get(parent)
        if index is None:
            raise ValueError(f"parent: no bone called {parent!r}; bones are {self._names}")
        return index

    @classmethod
    def from_arrays(
        cls,
        names,
        parents,
        lengths,
        rotations,
        offsets=None,
        frame_rotations=None,
        root_position=(0.0, 0.0, 0.0),
        linear=None,
        pre_linear=None,
        validate: bool = True,
    ) -> Skeleton:
        """A skeleton from per-bone arrays, checked in one pass (the file readers build rigs so).

        The same skeleton as :meth:`add_bone` called bone by bone with these values, at the
        cost of a few numpy calls instead of a few per bone.

        Parameters
        ----------
        names : sequence of str, length n
            Unique, non-empty bone names.
        parents : sequence of int, length n
            Each bone's parent index, smaller than its own (topological order); ``-1`` for the
            root, which is bone 0 and the only one.
        lengths : array_like, shape (n,)
            Zero or positive.
        rotations : array_like, shape (n, 4)
            Rotations relative to the parents, w-first; normalized here.
        offsets : array_like, shape (n, 3), optional
            Every non-root bone's head in its parent's joint frame (row 0, the root's, is not
            read: its head is ``root_position``); default the parent's tail for every bone.
        frame_rotations : array_like, shape (n, 4), optional
            Joint frame to bone frame, w-first, normalized here; default the identity.
        root_position : array_like, shape (3,)
        linear : sequence of (array_like of shape (3, 3) or None), length n, optional
            Each bone's static linear map (``None`` for the identity); default none.
        pre_linear : sequence of (array_like of shape (3, 3) or None), length n, optional
            Each bone's static pre-linear map (``None`` for the identity); default none.
        validate : bool
            ``False`` skips every check and normalization but ``root_position``'s, for arrays the
            caller has checked itself (a file reader). The caller then promises: ``names`` n
            unique strings, non-empty without surrounding spaces; ``parents`` n integers,
            ``-1`` first and each later one an earlier index; ``lengths`` finite and >= 0;
            ``rotations`` and ``frame_rotations`` unit (to rounding) finite float quaternions;
            ``offsets`` finite; every (pre-)linear map ``None`` or a finite 3x3 float matrix
            with a positive determinant. What it breaks of this is undefined behaviour, not an
            error. The arrays are copied either way.

        Returns
        -------
        Skeleton

        Raises
        ------
        TypeError
            A name is not a string or a parent not an integer.
        ValueError
            Duplicate or empty names, parents out of order, more than one root, a negative
            length, a zero quaternion, NaN or wrong shapes; the message names the argument and,
            where it is one bone's, the bone.
        """
        if validate:
            names, parents, lengths, rotations, offsets, frame_rotations = cls._checked_arrays(
                names, parents, lengths, rotations, offsets, frame_rotations
            )
            linear = cls._check_linear_list(linear, "linear", len(names))
            pre_linear = cls._check_linear_list(pre_linear, "pre_linear", len(names))
        skeleton = cls(root_position)
        n = len(names)
        skeleton._names = list(names)
        skeleton._parents = [int(p) for p in parents]
        skeleton._lengths = np.asarray(lengths, dtype=np.float64).tolist()
        skeleton._rotations = np.array(rotations, dtype=np.float64)
        skeleton._offsets = [None] * n if offsets is None else [None, *np.array(offsets[1:], dtype=np.float64)]
        skeleton._frames = [None] * n
        if frame_rotations is not None:
            frames = np.array(frame_rotations, dtype=np.float64)
            plain = np.all(frames == _IDENTITY, axis=1).tolist()
            skeleton._frames = [None if identity else f for identity, f in zip(plain, frames)]
        skeleton._linear = _maps_or_none(linear, n)
        skeleton._pre = _maps_or_none(pre_linear, n)
        return skeleton

    @classmethod
    def _checked_arrays(cls, names, parents, lengths, rotations, offsets, frame_rotations) -> tuple:
        """:meth:`from_arrays`' arguments checked, rotations normalized (the maps are checked apart)."""
        names = [cls._check_name(name) for name in names]
        n = len(names)
        if n == 0:
            raise ValueError("names: a skeleton needs at least one bone")
        if len(set(names)) != n:
            seen: set = set()
            duplicate = next(name for name in names if name in seen or seen.add(name))
            raise ValueError(f"names: duplicate bone name {duplicate!r}")
        parents = list(parents)
        if len(parents) != n:
            raise ValueError(f"parents: expected {n} parent indices (one per name), got {len(parents)}")
        for i, p in enumerate(parents):
            if type(p) is not int and not isinstance(p, np.integer):
                raise TypeError(f"parents: bone {names[i]!r} has parent {p!r}, expected an integer index")
            if (i == 0 and p != -1) or (i > 0 and not 0 <= p < i):
                rule = "-1 (bone 0 is the root)" if i == 0 else f"an index from 0 to {i - 1} (parents come first)"
                raise ValueError(f"parents: bone {names[i]!r} has parent {p!r}, expected {rule}")
        lengths = as_float_array(lengths, "lengths", ndim=1)
        if lengths.shape != (n,):
            raise ValueError(f"lengths: expected shape ({n},), got {lengths.shape}")
        if np.any(lengths < 0):
            raise ValueError(f"lengths: bone {names[int(np.argmax(lengths < 0))]!r} has a negative length")
        rotations = quat.normalize(_per_bone(rotations, "rotations", n, 4), "rotations")
        if offsets is not None:
            offsets = _per_bone(offsets, "offsets", n, 3)
        if frame_rotations is not None:
            frame_rotations = quat.normalize(_per_bone(frame_rotations, "frame_rotations", n, 4), "frame_rotations")
        return names, parents, lengths, rotations, offsets, frame_rotations

    @classmethod
    def _check_linear_list(cls, maps, name: str, n: int) -> list:
        if maps is None:
            return [None] * n
        maps = list(maps)
        if len(maps) != n:
            raise ValueError(f"{name}: expected {n} entries (one per bone), got {len(maps)}")
        return [cls._check_linear(a, f"{name}[{b}]") for b, a in enumerate(maps)]

    def _keep_only(self, order: list, parents: list) -> None:
        """Keep the bones ``order`` (old indices), in that order, with the new ``parents``."""
        self._parents = parents
        self._names = [self._names[i] for i in order]
        self._lengths = [self._lengths[i] for i in order]
        self._rotations = self._rotations[order].reshape(len(order), 4)
        self._offsets = [self._offsets[i] for i in order]
        self._frames = [self._frames[i] for i in order]
        self._linear = [self._linear[i] for i in order]
        self._pre = [self._pre[i] for i in order]
        self._kept = None

    def remove_bone(self, name: str) -> tuple:
        """Remove bone ``name`` and its whole subtree.

        Returns
        -------
        tuple of str
            The names removed. The remaining bones keep their order; indices are compacted.
        """
        removed = self.subtree(name)
        keep = [i for i, n in enumerate(self._names) if n not in removed]
        new_index = {old: new for new, old in enumerate(keep)}
        self._keep_only(keep, [new_index.get(self._parents[i], -1) for i in keep])
        return removed

    def set_parent(self, name: str, parent: str) -> None:
        """Re-attach bone ``name`` (with its subtree) under ``parent``.

        Raises
        ------
        ValueError
            If ``parent`` is ``name`` itself or one of its descendants (a cycle), or ``name``
            is the root.
        """
        i = self.index(name)
        j = self.index(parent)
        if self._parents[i] < 0:
            raise ValueError(f"name: {name!r} is the root and cannot get a parent")
        if parent in self.subtree(name):
            raise ValueError(f"parent: making {parent!r} the parent of {name!r} would create a cycle")
        self._parents[i] = j
        self._reorder()

    def _reorder(self) -> None:
        order: list[int] = []
        pending = [i for i, p in enumerate(self._parents) if p < 0]
        while pending:
            i = pending.pop(0)
            order.append(i)
            pending.extend(c for c, p in enumerate(self._parents) if p == i)
        new_index = {old: new for new, old in enumerate(order)}
        self._keep_only(order, [new_index[self._parents[i]] if self._parents[i] >= 0 else -1 for i in order])

    def set_rotation(self, name: str, q) -> None:
        """Set the rotation of bone ``name`` relative to its parent.

        Parameters
        ----------
        name : str
        q : array_like, shape (4,)
            w-first quaternion; normalized here (zero or NaN raise ``ValueError``).
        """
        self._rotations[self.index(name)] = self._check_rotation(q, "q")

    def set_rotations(self, rotations) -> None:
        """Set every bone's relative rotation at once (used by animations).

        Parameters
        ----------
        rotations : array_like, shape (n_bones, 4)
            w-first quaternions in bone order; normalized here.
        """
        rotations = as_float_array(rotations, "rotations", last_dim=4, ndim=2)
        if rotations.shape[0] != self.n_bones:
            raise ValueError(f"rotations: expected {self.n_bones} rotations (one per bone), got {rotations.shape[0]}")
        self._rotations = quat.normalize(rotations, "rotations")

    def set_length(self, name: str, length: float) -> None:
        """Set the (zero or positive) length of bone ``name``."""
        self._lengths[self.index(name)] = check_real(length, "length", low=0.0)
        self._kept = None

    def copy(self) -> Skeleton:
        """An independent copy."""
        other = Skeleton(self._root_position)
        other._names = list(self._names)
        other._parents = list(self._parents)
        other._lengths = list(self._lengths)
        other._rotations = self._rotations.copy()
        other._offsets = [None if o is None else o.copy() for o in self._offsets]
        other._frames = [None if f is None else f.copy() for f in self._frames]
        other._linear = [None if a is None else a.copy() for a in self._linear]
        other._pre = [None if a is None else a.copy() for a in self._pre]
        other._kept = self._kept  # read-only tables of the same bones
        return other

    # -------------------------------------------------------------- kinematics
    def _tables(self) -> _Tables:
        """What forward kinematics reads besides the rotations, kept until an edit changes it."""
        if self._kept is None:
            self._kept = _Tables.of(self)
        return self._kept

    def forward_kinematics(self, root_position=None) -> Pose:
        """World heads, tails and orientations of all bones (thesis sections 3.3 and 3.5.1).

        One walk for every skeleton (the module documentation's rules): each joint's world
        transform is its parent's times its own, composed down the tree by doubling
        (``ceil(log2(depth + 1))`` vectorised rounds over all bones); its linear part is a unit
        quaternion, or a 3x3 matrix where a bone has a (pre-)linear map. Each head is then the
        sum of the steps on its path from the root (a step: the bone's offset, else its parent's
        bone, turned by the parent's joint), each tail its head plus its bone turned by its own
        joint.

        Parameters
        ----------
        root_position : array_like, shape (3,), optional
            Where the root begins; default :attr:`root_position`.

        Returns
        -------
        Pose
            ``heads (n, 3)``, ``tails (n, 3)``, ``orientations (n, 4)``; with linear maps also
            ``linear (n, 3, 3)``, each joint's stretch.
        """
        if self.n_bones == 0:
            raise ValueError("skeleton: has no bones; add a root bone first")
        root = (
            self._root_position
            if root_position is None
            else as_float_array(root_position, "root_position", last_dim=3, ndim=1)
        )
        tables = self._tables()
        n = len(tables.names)
        if tables.linear is None:  # rigid joints: their quaternions compose, as 4x4 left-multiplication matrices
            left = np.empty((n + 1, 16))  # L(q) for each bone's rotation, then the sentinel row's identity
            np.matmul(self._rotations, kernels.LEFT, out=left[:n])
            left[n] = kernels.LEFT[0]
            joints = _down_the_tree(left.reshape(n + 1, 4, 4), tables.jumps, np.matmul)[:, :, 0]  # unit to rounding
            world, joints, stretch = kernels.to_matrix(joints), joints[:n], None
        else:  # affine joints: their 3x3 matrices compose
            rotations = np.vstack([self._rotations, _IDENTITY])  # the sentinel row: the root's parent
            local = tables.pre @ kernels.to_matrix(rotations) @ tables.linear
            world = _down_the_tree(local, tables.jumps, np.matmul)
            rotation, stretch, _ = kernels.polar(world[:n])
            joints = quat.from_matrix(rotation)
        vectors = np.einsum("nij,nj->ni", world[tables.turned], tables.vectors)  # steps, then bones: world frame
        vectors[0] = root  # the root's step (zero) from the origin
        points = np.add.reduceat(vectors[tables.paths], tables.starts)  # each point: its path's vectors summed
        heads, tails = points[:n], points[n:]
        orientations = joints
        if tables.frames is not None:
            orientations = kernels.normalize(kernels.multiply(joints, tables.frames))
        return Pose._from_kinematics(tables.names, tables.parents, heads, tails, orientations, joints, stretch)

    def ancestors(self, name: str) -> tuple:
        """Indices of the bones from the skeleton's root down to ``name`` (root first, ``name`` last)."""
        path = [self.index(name)]
        while self._parents[path[-1]] >= 0:
            path.append(self._parents[path[-1]])
        return tuple(reversed(path))

    def path_kinematics(self, name: str, root_position=None) -> Pose:
        """Forward kinematics of ``name`` and its ancestors only.

        The rows of :meth:`forward_kinematics` for those bones (one walk for every question:
        the whole tree costs a few vectorised rounds, no more than the path). Inverse
        kinematics reads its chain with this.

        Parameters
        ----------
        name : str
            The last bone of the path.
        root_position : array_like, shape (3,), optional
            Where the root begins; default :attr:`root_position`.

        Returns
        -------
        Pose
            The path's bones only, root first (``parents`` ``(-1, 0, 1, ...)``):
            ``heads (m, 3)``, ``tails (m, 3)``, ``orientations (m, 4)``, equal to the rows of
            :meth:`forward_kinematics` for those bones.
        """
        rows = list(self.ancestors(name))
        full = self.forward_kinematics(root_position)
        orientations = full.orientations[rows]
        joints = orientations if full.joint_orientations is full.orientations else full.joint_orientations[rows]
        return Pose._from_kinematics(
            tuple(self._names[i] for i in rows),
            tuple(range(-1, len(rows) - 1)),
            full.heads[rows],
            full.tails[rows],
            orientations,
            joints,
            None if full.linear is None else full.linear[rows],
        )

    # -------------------------------------------------------------------- files
    # Deprecated for one release: skeleton files are a format (skinlab.formats.skinlab_json),
    # read and written by skinlab.load/skinlab.save. These shims import that module when called,
    # the one upward import the layers contract allows (its ignored_imports), until they go.
    def to_dict(self) -> dict:
        """Deprecated: ``skinlab.formats.skinlab_json.skeleton_to_dict(skeleton)``, the same dict."""
        from skinlab.formats.skinlab_json import skeleton_to_dict

        warn_deprecated("Skeleton.to_dict()", "skinlab.formats.skinlab_json.skeleton_to_dict(skeleton)")
        return skeleton_to_dict(self)

    def save(self, path) -> Path:
        """Deprecated: ``skinlab.save(path, skeleton)`` writes the same file (``docs/file_formats.md``)."""
        from skinlab.formats.skinlab_json import save_skinlab_json

        warn_deprecated("Skeleton.save(path)", "skinlab.save(path, skeleton)")
        return save_skinlab_json(path, self)

    @classmethod
    def from_dict(cls, data: dict, source: str = "skeleton data", text: str | None = None) -> Skeleton:
        """Deprecated: ``skinlab.formats.skinlab_json.skeleton_from_dict(data, source, text)``."""
        from skinlab.formats.skinlab_json import skeleton_from_dict

        warn_deprecated("Skeleton.from_dict(data)", "skinlab.formats.skinlab_json.skeleton_from_dict(data)")
        return skeleton_from_dict(data, source, text)

    @classmethod
    def load(cls, path) -> Skeleton:
        """Deprecated: ``skinlab.load(path).skeleton`` reads the same skeleton, errors naming the file and line."""
        from skinlab.formats.skinlab_json import load_skeleton

        warn_deprecated("Skeleton.load(path)", "skinlab.load(path).skeleton")
        return load_skeleton(path)
