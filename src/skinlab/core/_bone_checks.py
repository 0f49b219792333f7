"""The checks of a skeleton's per-bone values, one bone's (:meth:`Skeleton.add_bone`) or all at once
(:meth:`Skeleton.from_arrays`).

A private module with public names inside, for :mod:`skinlab.core.skeleton`. Each check returns
the value as the skeleton keeps it (float64 copies; ``None`` for an identity frame rotation or
map) or raises ``TypeError`` for a wrong type, ``ValueError`` for a wrong value, naming the
argument and, where it is one bone's, the bone.
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.validation import as_float_array

__all__ = [
    "check_name",
    "check_offset",
    "check_frame_rotation",
    "check_linear",
    "check_rotation",
    "check_linear_list",
    "parent_index",
    "checked_arrays",
    "maps_or_none",
]


def _per_bone(values, name: str, n: int, width: int) -> np.ndarray:
    """``values`` as a finite float array of shape (n, width), else a ``ValueError`` naming ``name``."""
    array = as_float_array(values, name, last_dim=width, ndim=2)
    if array.shape[0] != n:
        raise ValueError(f"{name}: expected {n} rows (one per bone), got {array.shape[0]}")
    return array


def maps_or_none(maps, n: int) -> list:
    """n static maps as float (3, 3) arrays, ``None`` for absent and identity ones (none: ``maps`` is ``None``)."""
    if maps is None:
        return [None] * n
    eye = np.eye(3)
    return [None if a is None or np.array_equal(a, eye) else np.array(a, dtype=np.float64) for a in maps]


def check_name(name) -> str:
    """A bone name: a string, non-empty and without surrounding spaces."""
    if not isinstance(name, str):
        raise TypeError(f"name: bone names are strings, got {type(name).__name__}")
    if not name.strip() or name != name.strip():
        raise ValueError(f"name: bone names must be non-empty without surrounding spaces, got {name!r}")
    return name


def check_offset(offset):
    """An offset as a float (3,) copy, or ``None`` (the head at the parent's tail)."""
    if offset is None:
        return None
    return as_float_array(offset, "offset", last_dim=3, ndim=1).copy()


def check_frame_rotation(frame_rotation):
    """A frame rotation, w-first, normalized: a (4,) array, or ``None`` for the identity."""
    if frame_rotation is None:
        return None
    frame = quat.normalize(as_float_array(frame_rotation, "frame_rotation", last_dim=4, ndim=1), "frame_rotation")
    return None if np.array_equal(frame, quat.identity()) else frame


def check_linear(linear, name: str = "linear"):
    """A static (pre-)linear map: a float (3, 3) copy with a positive determinant, or ``None`` for the identity."""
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


def check_rotation(rotation, name: str = "rotation") -> np.ndarray:
    """One quaternion, finite and normalized, as :func:`quaternion.normalize` does (in under half its time)."""
    if rotation is None:
        return quat.identity()
    q = as_float_array(rotation, name, last_dim=4, ndim=1)
    w, x, y, z = q.tolist()  # Python floats: an overflow is inf, without numpy's warning machinery
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if not 1e-150 < norm < 1e150:  # scaled first, as quaternion.normalize does
        return quat.normalize(q, name)
    return q / norm


def parent_index(name: str, parent, offset, names: list, parents: list, index_of: dict) -> int:
    """The index of a new bone ``name``'s ``parent`` (-1 for the root) in a skeleton of ``names``.

    ``parents`` are the skeleton's parent indices and ``index_of`` its name -> index map;
    ``offset`` is the new bone's (the root takes none).
    """
    if parent is None and offset is not None:
        raise ValueError(f"offset: the root {name!r} takes no offset; set root_position instead")
    if parent is None:
        if -1 in parents:
            root = names[parents.index(-1)]
            raise ValueError(f"parent: the skeleton already has a root bone {root!r}; give {name!r} a parent")
        return -1
    if not isinstance(parent, str):
        raise TypeError(f"parent: expected a bone name, got {type(parent).__name__}")
    index = index_of.get(parent)
    if index is None:
        raise ValueError(f"parent: no bone called {parent!r}; bones are {names}")
    return index


def checked_arrays(names, parents, lengths, rotations, offsets, frame_rotations) -> tuple:
    """:meth:`Skeleton.from_arrays`' arguments checked, rotations normalized (the maps are checked apart)."""
    names = [check_name(name) for name in names]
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


def check_linear_list(maps, name: str, n: int) -> list:
    """n static maps (``None`` for none), each checked by :func:`check_linear` and named ``name[b]``."""
    if maps is None:
        return [None] * n
    maps = list(maps)
    if len(maps) != n:
        raise ValueError(f"{name}: expected {n} entries (one per bone), got {len(maps)}")
    return [check_linear(a, f"{name}[{b}]") for b, a in enumerate(maps)]
