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
maps ``G`` is rigid and this is the rule above, computed as before.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skinlab.core import _scalar
from skinlab.core import quaternion as quat
from skinlab.core._io import JsonSource, atomic_write_text, read_json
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
_ZERO = np.zeros(3)

SKELETON_FORMAT = "skinlab-skeleton"
SKELETON_VERSION = 3
"""The version :meth:`Skeleton.save` writes when a bone has a linear or pre-linear map; a
skeleton without them is written as version 2 when a bone has an offset or a frame rotation,
else as version 1, byte for byte as before."""

SKELETON_VERSIONS = (1, 2, 3)
"""The skeleton file versions :meth:`Skeleton.load` reads."""

_BONE_NAME = r'[{,]\s*("name")\s*:'
"""Where a bone's entry names it in a skeleton file (its k-th match is bone k)."""


def _polar(linear: np.ndarray):
    """Right polar decomposition ``L = Q U`` of (m, 3, 3) matrices with positive determinants.

    Returns the rotations ``Q`` (m, 3, 3), the symmetric positive definite stretches ``U``
    (m, 3, 3) and ``U``'s eigenvalues, the singular values of ``L`` (m, 3).
    """
    w, sigma, vt = np.linalg.svd(linear)
    return w @ vt, (np.swapaxes(vt, -1, -2) * sigma[..., None, :]) @ vt, sigma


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


@dataclass(frozen=True, eq=False)
class Pose:
    """World-space result of forward kinematics, immutable.

    The arrays are copied in on construction and read-only (``flags.writeable = False``):
    writing into them raises ``ValueError``. For another pose, pose the skeleton and call
    :meth:`Skeleton.forward_kinematics` again, or build a new ``Pose``.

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
        object.__setattr__(self, "names", tuple(self.names))
        object.__setattr__(self, "parents", tuple(self.parents))
        for name in ("heads", "tails", "orientations"):
            object.__setattr__(self, name, frozen_copy(getattr(self, name), np.float64))
        if self.joint_orientations is None:
            object.__setattr__(self, "joint_orientations", self.orientations)
        else:
            object.__setattr__(self, "joint_orientations", frozen_copy(self.joint_orientations, np.float64))
        if self.linear is not None:
            linear = frozen_copy(self.linear, np.float64)
            if linear.shape != (len(self.names), 3, 3):
                raise ValueError(f"linear: expected shape ({len(self.names)}, 3, 3), got {linear.shape}")
            object.__setattr__(self, "linear", linear)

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
        self._rotations: list[np.ndarray] = []
        self._offsets: list[np.ndarray | None] = []
        self._frames: list[np.ndarray | None] = []
        self._linear: list[np.ndarray | None] = []
        self._pre: list[np.ndarray | None] = []
        self._level_cache: tuple | None = None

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
        if not self._rotations:
            return np.zeros((0, 4))
        return np.array(self._rotations)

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
            return self._names.index(name)
        except ValueError:
            raise KeyError(f"name: no bone called {name!r}; bones are {self._names}") from None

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

    # ------------------------------------------------------------------- editing
    @staticmethod
    def _check_name(name) -> str:
        if not isinstance(name, str):
            raise TypeError(f"name: bone names are strings, got {type(name).__name__}")
        if not name.strip() or name != name.strip():
            raise ValueError(f"name: bone names must be non-empty without surrounding spaces, got {name!r}")
        return name

    @staticmethod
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
    def _check_rotation(rotation) -> np.ndarray:
        if rotation is None:
            return quat.identity()
        return quat.normalize(as_float_array(rotation, "rotation", last_dim=4, ndim=1), "rotation")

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
            Rotation relative to the parent, w-first; normalised here. Default identity: the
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
        if name in self._names:
            raise ValueError(f"name: duplicate bone name {name!r}")
        length = check_real(length, "length", low=0.0)
        rotation = self._check_rotation(rotation)
        offset = self._check_offset(offset)
        frame = self._check_frame_rotation(frame_rotation)
        linear = self._check_linear(linear)
        pre_linear = self._check_linear(pre_linear, "pre_linear")
        if parent is None and offset is not None:
            raise ValueError(f"offset: the root {name!r} takes no offset; set root_position instead")
        if parent is None:
            if -1 in self._parents:
                root = self._names[self._parents.index(-1)]
                raise ValueError(f"parent: the skeleton already has a root bone {root!r}; give {name!r} a parent")
            parent_index = -1
        else:
            if not isinstance(parent, str):
                raise TypeError(f"parent: expected a bone name, got {type(parent).__name__}")
            if parent not in self._names:
                raise ValueError(f"parent: no bone called {parent!r}; bones are {self._names}")
            parent_index = self._names.index(parent)
        self._names.append(name)
        self._parents.append(parent_index)
        self._lengths.append(length)
        self._rotations.append(rotation)
        self._offsets.append(offset)
        self._frames.append(frame)
        self._linear.append(linear)
        self._pre.append(pre_linear)
        return len(self._names) - 1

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
            Rotations relative to the parents, w-first; normalised here.
        offsets : array_like, shape (n, 3), optional
            Every non-root bone's head in its parent's joint frame (row 0, the root's, is not
            read: its head is ``root_position``); default the parent's tail for every bone.
        frame_rotations : array_like, shape (n, 4), optional
            Joint frame to bone frame, w-first, normalised here; default the identity.
        root_position : array_like, shape (3,)
        linear : sequence of (array_like of shape (3, 3) or None), length n, optional
            Each bone's static linear map (``None`` for the identity); default none.
        pre_linear : sequence of (array_like of shape (3, 3) or None), length n, optional
            Each bone's static pre-linear map (``None`` for the identity); default none.
        validate : bool
            ``False`` skips every check, for arrays a reader has checked itself. The caller
            then promises: ``names`` n unique valid names, ``parents`` n ints in topological
            order (``-1`` first), ``lengths (n,)`` finite and >= 0, ``rotations (n, 4)`` (and
            ``frame_rotations``) finite unit w-first quaternions, ``offsets (n, 3)`` finite,
            ``linear``/``pre_linear`` ``None`` or n entries each ``None`` or a (3, 3) float
            array with a positive determinant, not the identity.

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
        if not validate:
            n = len(names)
            return cls._from_checked(
                list(names),
                [int(p) for p in parents],
                np.asarray(lengths, dtype=np.float64),
                rotations,
                offsets,
                frame_rotations,
                cls(root_position),
                [None] * n if linear is None else list(linear),
                [None] * n if pre_linear is None else list(pre_linear),
            )
        names = [cls._check_name(name) for name in names]
        n = len(names)
        if n == 0:
            raise ValueError("names: a skeleton needs at least one bone")
        if len(set(names)) != n:
            duplicate = next(name for k, name in enumerate(names) if name in names[:k])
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
        return cls._from_checked(
            names,
            [int(p) for p in parents],
            lengths,
            rotations,
            offsets,
            frame_rotations,
            cls(root_position),
            cls._check_linear_list(linear, "linear", n),
            cls._check_linear_list(pre_linear, "pre_linear", n),
        )

    @classmethod
    def _from_checked(cls, names, parents, lengths, rotations, offsets, frames, skeleton, linear, pre) -> Skeleton:
        """:meth:`from_arrays` without its checks, for arrays a reader has checked itself.

        ``names`` a list of n valid unique names, ``parents`` a list of n ints in topological
        order, ``lengths (n,)`` finite and >= 0, ``rotations (n, 4)`` and ``frames (n, 4)`` unit
        w-first quaternions (``frames`` or ``offsets (n, 3)`` finite, may be ``None``),
        ``skeleton`` an empty skeleton at the root position, ``linear`` and ``pre`` lists of n
        (3, 3) maps or ``None``. The arrays are copied.
        """
        n = len(names)
        skeleton._names = names
        skeleton._parents = parents
        skeleton._lengths = lengths.tolist()
        skeleton._rotations = list(np.array(rotations, dtype=np.float64))
        skeleton._offsets = [None] * n if offsets is None else [None] + list(np.array(offsets[1:], dtype=np.float64))
        if frames is None:
            skeleton._frames = [None] * n
        else:
            frames = np.array(frames, dtype=np.float64)
            plain = np.all(frames == _IDENTITY, axis=1)
            skeleton._frames = [None if identity else f for identity, f in zip(plain.tolist(), frames)]
        skeleton._linear = linear
        skeleton._pre = pre
        return skeleton

    @classmethod
    def _check_linear_list(cls, maps, name: str, n: int) -> list:
        if maps is None:
            return [None] * n
        maps = list(maps)
        if len(maps) != n:
            raise ValueError(f"{name}: expected {n} entries (one per bone), got {len(maps)}")
        return [cls._check_linear(a, f"{name}[{b}]") for b, a in enumerate(maps)]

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
        self._parents = [new_index.get(self._parents[i], -1) for i in keep]
        self._names = [self._names[i] for i in keep]
        self._lengths = [self._lengths[i] for i in keep]
        self._rotations = [self._rotations[i] for i in keep]
        self._offsets = [self._offsets[i] for i in keep]
        self._frames = [self._frames[i] for i in keep]
        self._linear = [self._linear[i] for i in keep]
        self._pre = [self._pre[i] for i in keep]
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
        self._parents = [new_index[self._parents[i]] if self._parents[i] >= 0 else -1 for i in order]
        self._names = [self._names[i] for i in order]
        self._lengths = [self._lengths[i] for i in order]
        self._rotations = [self._rotations[i] for i in order]
        self._offsets = [self._offsets[i] for i in order]
        self._frames = [self._frames[i] for i in order]
        self._linear = [self._linear[i] for i in order]
        self._pre = [self._pre[i] for i in order]

    def set_rotation(self, name: str, q) -> None:
        """Set the rotation of bone ``name`` relative to its parent.

        Parameters
        ----------
        name : str
        q : array_like, shape (4,)
            w-first quaternion; normalised here (zero or NaN raise ``ValueError``).
        """
        i = self.index(name)
        self._rotations[i] = quat.normalize(as_float_array(q, "q", last_dim=4, ndim=1), "q")

    def set_rotations(self, rotations) -> None:
        """Set every bone's relative rotation at once (used by animations).

        Parameters
        ----------
        rotations : array_like, shape (n_bones, 4)
            w-first quaternions in bone order; normalised here.
        """
        rotations = as_float_array(rotations, "rotations", last_dim=4, ndim=2)
        if rotations.shape[0] != self.n_bones:
            raise ValueError(f"rotations: expected {self.n_bones} rotations (one per bone), got {rotations.shape[0]}")
        self._rotations = list(quat.normalize(rotations, "rotations"))

    def set_length(self, name: str, length: float) -> None:
        """Set the (zero or positive) length of bone ``name``."""
        self._lengths[self.index(name)] = check_real(length, "length", low=0.0)

    def copy(self) -> Skeleton:
        """An independent copy."""
        other = Skeleton(self._root_position)
        other._names = list(self._names)
        other._parents = list(self._parents)
        other._lengths = list(self._lengths)
        other._rotations = [r.copy() for r in self._rotations]
        other._offsets = [None if o is None else o.copy() for o in self._offsets]
        other._frames = [None if f is None else f.copy() for f in self._frames]
        other._linear = [None if a is None else a.copy() for a in self._linear]
        other._pre = [None if a is None else a.copy() for a in self._pre]
        return other

    # -------------------------------------------------------------- kinematics
    def _levels(self) -> list:
        """Bone indices grouped by depth in the tree (root first), as integer arrays.

        Kept for the tree they were computed for (the parents' tuple), which every edit that
        moves a bone changes; the arrays are never written to.
        """
        return self._tree()[0]

    def _jumps(self) -> list:
        """Ancestor tables for composing down the tree by doubling, shape (n + 1,) each.

        Table ``k`` maps each bone to its ``2**k``-th ancestor, and to ``n`` (a sentinel row
        after the bones) past the root; ``ceil(log2(depth + 1))`` tables reach every bone's
        root. Kept with :meth:`_levels`.
        """
        return self._tree()[1]

    def _tree(self) -> tuple:
        key = tuple(self._parents)
        if self._level_cache is not None and self._level_cache[0] == key:
            return self._level_cache[1]
        depth = []
        for p in self._parents:
            depth.append(0 if p < 0 else depth[p] + 1)
        order = np.argsort(np.array(depth), kind="stable")  # by depth, ascending within each
        ends = np.cumsum(np.bincount(depth)).tolist()
        levels = [order[start:end] for start, end in zip([0, *ends[:-1]], ends)]
        n = len(key)
        ancestor = np.array([n if p < 0 else p for p in key] + [n])
        jumps = []
        for _ in range(max(depth).bit_length()):  # 2**k ancestors up reach past the root: 2**k > depth
            jumps.append(ancestor)
            ancestor = ancestor[ancestor]
        self._level_cache = (key, (levels, jumps))
        return levels, jumps

    def forward_kinematics(self, root_position=None) -> Pose:
        """World heads, tails and orientations of all bones (thesis sections 3.3 and 3.5.1).

        Parameters
        ----------
        root_position : array_like, shape (3,), optional
            Where the root begins; default :attr:`root_position`.

        Returns
        -------
        Pose
            ``heads (n, 3)``, ``tails (n, 3)``, ``orientations (n, 4)``.
        """
        if self.n_bones == 0:
            raise ValueError("skeleton: has no bones; add a root bone first")
        root = (
            self._root_position
            if root_position is None
            else as_float_array(root_position, "root_position", last_dim=3, ndim=1)
        )
        levels = self._levels()
        if self.has_linear:
            return self._forward_kinematics_affine(root, levels)
        if self.has_offsets:
            return self._forward_kinematics_with_offsets(root, levels)
        n = self.n_bones
        parents = np.array(self._parents)
        rotations = np.array(self._rotations)
        lengths = np.array(self._lengths)[:, None]
        heads = np.empty((n, 3))
        tails = np.empty((n, 3))
        orientations = np.empty((n, 4))
        (root_bone,) = levels[0]
        orientations[root_bone] = rotations[root_bone]
        heads[root_bone] = root
        tails[root_bone] = root + quat.rotate(BONE_DIRECTION, rotations[root_bone]) * lengths[root_bone]
        # One tree level at a time: every bone of a level has its parent in the level before.
        for level in levels[1:]:
            parent = parents[level]
            orientations[level] = quat.normalize(quat.multiply(orientations[parent], rotations[level]))
            heads[level] = tails[parent]
            tails[level] = heads[level] + quat.rotate(BONE_DIRECTION, orientations[level]) * lengths[level]
        return Pose(self.names, self.parents, heads, tails, orientations)

    def ancestors(self, name: str) -> tuple:
        """Indices of the bones from the skeleton's root down to ``name`` (root first, ``name`` last)."""
        path = [self.index(name)]
        while self._parents[path[-1]] >= 0:
            path.append(self._parents[path[-1]])
        return tuple(reversed(path))

    def path_kinematics(self, name: str, root_position=None) -> Pose:
        """Forward kinematics of ``name`` and its ancestors only: cost proportional to the path.

        The same rule as :meth:`forward_kinematics`, walked down the one path from the root:
        the orientations bone by bone (each is its parent's times the relative rotation,
        normalised), then the bone directions and the tails (a running sum from the root's
        head) in one vectorised step each. Inverse kinematics reads its chain with this.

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
        path = self.ancestors(name)
        names, parents = tuple(self._names[i] for i in path), tuple(range(-1, len(path) - 1))
        if self.has_offsets or self.has_linear:  # offsets, frame rotations, linear maps: the rows of the full walk
            full, rows = self.forward_kinematics(root_position), list(path)
            return Pose(
                names,
                parents,
                full.heads[rows],
                full.tails[rows],
                full.orientations[rows],
                full.joint_orientations[rows],
                None if full.linear is None else full.linear[rows],
            )
        root = (
            self._root_position
            if root_position is None
            else as_float_array(root_position, "root_position", last_dim=3, ndim=1)
        )
        orientation = tuple(self._rotations[path[0]].tolist())
        orientations = [orientation]
        for i in path[1:]:
            orientation = _scalar.qnormalize(_scalar.qmul(orientation, self._rotations[i].tolist()))
            orientations.append(orientation)
        orientations = np.array(orientations)
        steps = quat.rotate(BONE_DIRECTION, orientations) * np.array([self._lengths[i] for i in path])[:, None]
        points = np.cumsum(np.vstack([root, steps]), axis=0)
        return Pose(names, parents, points[:-1], points[1:], orientations)

    def _forward_kinematics_with_offsets(self, root: np.ndarray, levels: list) -> Pose:
        """Forward kinematics with offsets and frame rotations (see the module documentation).

        The joint orientations and the heads compose down the tree by doubling (:meth:`_jumps`:
        ``ceil(log2(depth + 1))`` vectorised rounds over all bones); the bone frames, the steps
        from each parent's head and the tails are one vectorised step each over all bones.
        """
        n = self.n_bones
        parents = np.array(self._parents)
        rotations = np.array(self._rotations)
        lengths = np.array(self._lengths)[:, None]
        frames = np.array([_IDENTITY if f is None else f for f in self._frames])
        has_offset = np.array([o is not None for o in self._offsets])
        offsets = np.array([_ZERO if o is None else o for o in self._offsets])
        # by doubling: after round k each row is the product of its bone's rotations from 2**k
        # ancestors down (the sentinel row n the identity), after the last its joint orientation
        joints = np.vstack([rotations, _IDENTITY])
        jumps = self._jumps()
        for ancestor in jumps:  # (unit to rounding: normalised once, after)
            joints = quat._multiply_unchecked(joints[ancestor], joints)
        joints = quat._normalize_unchecked(joints[:n])
        orientations = quat._normalize_unchecked(quat._multiply_unchecked(joints, frames))
        along = quat._rotate_y_unit(orientations) * lengths  # BONE_DIRECTION is the y axis
        above = np.maximum(parents, 0)
        steps = np.zeros((n + 1, 3))  # each head from its parent's, world frame; the root's is root
        steps[:n] = np.where(has_offset[:, None], quat._rotate_unit(offsets, joints[above]), along[above])
        steps[levels[0]] = root
        for ancestor in jumps:
            steps = steps + steps[ancestor]
        heads = steps[:n]
        return Pose(self.names, self.parents, heads, heads + along, orientations, joints)

    def _forward_kinematics_affine(self, root: np.ndarray, levels: list) -> Pose:
        """Forward kinematics with linear maps: the joints' affine world matrices (module documentation)."""
        n = self.n_bones
        parents = np.array(self._parents)
        lengths = np.array(self._lengths)[:, None]
        frames = np.array([_IDENTITY if f is None else f for f in self._frames])
        local = quat.to_matrix(np.array(self._rotations))
        for b, (pre, a) in enumerate(zip(self._pre, self._linear)):
            if a is not None:
                local[b] = local[b] @ a
            if pre is not None:
                local[b] = pre @ local[b]
        along = quat._rotate_y_unit(frames) * lengths  # each bone's tail in its joint frame (BONE_DIRECTION: y)
        steps = np.array([along[max(p, 0)] if o is None else o for o, p in zip(self._offsets, self._parents)])
        world = np.empty((n, 3, 3))
        heads = np.empty((n, 3))
        world[levels[0]] = local[levels[0]]
        heads[levels[0]] = root
        for level in levels[1:]:
            parent = world[parents[level]]
            heads[level] = heads[parents[level]] + np.einsum("bij,bj->bi", parent, steps[level])
            world[level] = parent @ local[level]
        rotation, stretch, _ = _polar(world)
        joints = quat.from_matrix(rotation)
        orientations = quat._normalize_unchecked(quat._multiply_unchecked(joints, frames))
        tails = heads + np.einsum("bij,bj->bi", world, along)
        return Pose(self.names, self.parents, heads, tails, orientations, joints, stretch)

    # -------------------------------------------------------------------- files
    def to_dict(self) -> dict:
        """The JSON-ready description written by :meth:`save`.

        Version 1 when no bone has an offset, a frame rotation or a (pre-)linear map (the same
        text as before version 2 existed); version 2, whose bones may carry ``"offset"`` and
        ``"frame_rotation"``, when no bone has a (pre-)linear map (the same text as before
        version 3); else version 3, whose bones may also carry ``"linear"`` and ``"pre_linear"``
        (three rows of three each).
        """
        bones = []
        for name, p, length, rotation, offset, frame, linear, pre in zip(
            self._names,
            self._parents,
            self._lengths,
            self._rotations,
            self._offsets,
            self._frames,
            self._linear,
            self._pre,
        ):
            bone = {
                "name": name,
                "parent": None if p < 0 else self._names[p],
                "length": length,
                "rotation": [float(x) + 0.0 for x in rotation],
            }
            if offset is not None:
                bone["offset"] = [float(x) + 0.0 for x in offset]
            if frame is not None:
                bone["frame_rotation"] = [float(x) + 0.0 for x in frame]
            if linear is not None:
                bone["linear"] = [[float(x) + 0.0 for x in row] for row in linear]
            if pre is not None:
                bone["pre_linear"] = [[float(x) + 0.0 for x in row] for row in pre]
            bones.append(bone)
        return {
            "format": SKELETON_FORMAT,
            "version": SKELETON_VERSION if self.has_linear else 2 if self.has_offsets else 1,
            "root_position": [float(x) + 0.0 for x in self._root_position],
            "bones": bones,
        }

    def save(self, path) -> Path:
        """Write the skeleton as JSON, atomically (temporary file, then rename).

        The format (``docs/file_formats.md``)::

            {"format": "skinlab-skeleton", "version": 1, 2 or 3, "root_position": [x, y, z],
             "bones": [{"name": str, "parent": str | null, "length": float,
                        "rotation": [s, x, y, z],
                        "offset": [x, y, z], "frame_rotation": [s, x, y, z],
                        "linear": [[a, b, c], [d, e, f], [g, h, i]],
                        "pre_linear": [[a, b, c], [d, e, f], [g, h, i]]}, ...]}

        ``offset`` and ``frame_rotation`` (version 2 and later), ``linear`` and ``pre_linear``
        (version 3, row-major, for column vectors) are written for the bones that have them.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        pathlib.Path
        """
        return atomic_write_text(path, json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def from_dict(cls, data: dict, source: str = "skeleton data", text: str | None = None) -> Skeleton:
        """Build a skeleton from :meth:`to_dict` output; errors name ``source`` and the line."""
        doc = JsonSource(source, text)
        doc.check_header(data, SKELETON_FORMAT, SKELETON_VERSIONS, "skeleton")
        bones = data.get("bones")
        if not isinstance(bones, list) or not bones:
            doc.fail("'bones' must be a non-empty list")
        try:
            skeleton = cls(data.get("root_position", (0.0, 0.0, 0.0)))
        except (TypeError, ValueError) as exc:
            doc.fail(str(exc))
        entries = []
        for k, bone in enumerate(bones):
            if not isinstance(bone, dict) or "name" not in bone:
                doc.fail(f"bone {k} has no name", doc.find(_BONE_NAME, k))
            missing = {"parent", "length", "rotation"} - set(bone)
            if missing:
                doc.fail(f"bone {bone['name']!r} lacks {sorted(missing)}", doc.find(_BONE_NAME, k))
            newer = sorted({"offset", "frame_rotation"} & set(bone))
            if newer and data["version"] < 2:
                doc.fail(f"bone {bone['name']!r} has {newer}, which need version 2", doc.find(_BONE_NAME, k))
            maps = sorted({"linear", "pre_linear"} & set(bone))
            if maps and data["version"] < 3:
                doc.fail(f"bone {bone['name']!r} has {maps}, which need version 3", doc.find(_BONE_NAME, k))
            entries.append(bone)
        names = [b["name"] for b in entries]
        by_name = {}
        for k, name in enumerate(names):
            if name in by_name:
                doc.fail(f"duplicate bone name {name!r}", doc.find(_BONE_NAME, k))
            by_name[name] = k
        roots = [k for k, b in enumerate(entries) if b["parent"] is None]
        if len(roots) != 1:
            doc.fail(f"a skeleton needs exactly one root (a bone with parent null), found {len(roots)}")
        for k, b in enumerate(entries):
            if b["parent"] is not None and b["parent"] not in by_name:
                doc.fail(
                    f"bone {b['name']!r} has parent {b['parent']!r}, which does not exist", doc.find(_BONE_NAME, k)
                )
        order, placed, pending = [], set(), [roots[0]]
        while pending:
            k = pending.pop(0)
            order.append(k)
            placed.add(names[k])
            pending.extend(c for c, b in enumerate(entries) if b["parent"] == names[k])
        if len(order) != len(entries):
            stray = next(k for k in range(len(entries)) if names[k] not in placed)
            doc.fail(
                f"bone {names[stray]!r} is part of a parent cycle (not connected to the root)",
                doc.find(_BONE_NAME, stray),
            )
        if all(b["parent"] is None or by_name[b["parent"]] < k for k, b in enumerate(entries)):
            order = sorted(order)  # parents already come first: keep the file's order
        for k in order:
            b = entries[k]
            try:
                skeleton.add_bone(
                    b["name"],
                    b["parent"],
                    b["length"],
                    b["rotation"],
                    b.get("offset"),
                    b.get("frame_rotation"),
                    b.get("linear"),
                    b.get("pre_linear"),
                )
            except (TypeError, ValueError) as exc:
                doc.fail(f"bone {b['name']!r}: {exc}", doc.find(_BONE_NAME, k))
        return skeleton

    @classmethod
    def load(cls, path) -> Skeleton:
        """Read a skeleton written by :meth:`save`.

        Raises
        ------
        ValueError
            Malformed JSON, an unknown format version, bad bones, cycles or several roots;
            the message names the file and, where it can, the line.
        """
        data, text = read_json(path)
        return cls.from_dict(data, str(Path(path)), text)
