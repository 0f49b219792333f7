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

All of these are one walk, :meth:`Skeleton.forward_kinematics` (how it runs: the private
module ``skinlab.core._kinematics``).
"""

from __future__ import annotations

import numpy as np

from skinlab.core import _bone_checks as checks
from skinlab.core import _compiled as compiled
from skinlab.core import quaternion as quat
from skinlab.core._kinematics import IDENTITY, Tables, walk
from skinlab.core._pose import Pose, chain_pose
from skinlab.core._skeleton_files import DeprecatedSkeletonFiles
from skinlab.core.validation import as_float_array, check_real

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


class Skeleton(DeprecatedSkeletonFiles):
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
        self._kept: Tables | None = None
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
            self._offsets[i] = checks.check_offset(translation)
            self._kept = None

    # ------------------------------------------------------------------- editing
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
        name = checks.check_name(name)
        index_of = self._index_of()
        if name in index_of:
            raise ValueError(f"name: duplicate bone name {name!r}")
        length = check_real(length, "length", low=0.0)
        rotation = checks.check_rotation(rotation)
        offset = checks.check_offset(offset)
        frame = checks.check_frame_rotation(frame_rotation)
        linear = checks.check_linear(linear)
        pre_linear = checks.check_linear(pre_linear, "pre_linear")
        parent_index = checks.parent_index(name, parent, offset, self._names, self._parents, index_of)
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
            names, parents, lengths, rotations, offsets, frame_rotations = checks.checked_arrays(
                names, parents, lengths, rotations, offsets, frame_rotations
            )
            linear = checks.check_linear_list(linear, "linear", len(names))
            pre_linear = checks.check_linear_list(pre_linear, "pre_linear", len(names))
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
            plain = np.all(frames == IDENTITY, axis=1).tolist()
            skeleton._frames = [None if identity else f for identity, f in zip(plain, frames)]
        skeleton._linear = checks.maps_or_none(linear, n)
        skeleton._pre = checks.maps_or_none(pre_linear, n)
        return skeleton

    def _keep_only(self, order: list, parents: list) -> None:
        """Keep the bones ``order`` (old indices), in that order, with the new ``parents``."""
        self._parents = parents
        self._rotations = self._rotations[order].reshape(len(order), 4)
        for field in ("_names", "_lengths", "_offsets", "_frames", "_linear", "_pre"):  # the other per-bone lists
            values = getattr(self, field)
            setattr(self, field, [values[i] for i in order])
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
        self._rotations[self.index(name)] = checks.check_rotation(q, "q")

    def set_rotations(self, rotations) -> None:
        """Set every bone's relative rotation at once (used by animations).

        Parameters
        ----------
        rotations : array_like, shape (n_bones, 4)
            w-first quaternions in bone order; normalized here.
        """
        unit = compiled.unit_quaternions(rotations, self.n_bones)  # the same numbers, compiled, for a frame loop
        if unit is None:
            unit = quat.normalize(rotations, "rotations")
            if unit.shape != (self.n_bones, 4):
                got = unit.shape[0] if unit.ndim == 2 else f"shape {unit.shape}"
                raise ValueError(f"rotations: expected {self.n_bones} rotations (one per bone), got {got}")
        self._rotations = unit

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
    def _tables(self) -> Tables:
        """What forward kinematics reads besides the rotations, kept until an edit changes it."""
        if self._kept is None:
            self._kept = Tables.of(
                self._names, self._parents, self._lengths, self._offsets, self._frames, self._pre, self._linear
            )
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
        return walk(self._tables(), self._rotations, root)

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
        return chain_pose(self.forward_kinematics(root_position), rows, tuple(self._names[i] for i in rows))
