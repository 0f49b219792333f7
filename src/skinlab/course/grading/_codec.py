"""Plain data between the grader and an answer's process: JSON with tagged arrays, bytes and tuples.

Both processes use this module; the answer's process loads it by its path (it
imports nothing but the standard library and numpy, so loading it there loads no skinlab).
What comes back from an answer's process is untrusted: :func:`decode` builds only numbers,
strings, lists, tuples, bytes and numeric numpy arrays, never runs code (no pickle) and bounds
the sizes. The grader's arguments may also carry a skeleton or a pose, which the answer's
process receives as :class:`SkeletonView` / :class:`PoseView`: their data and the read-only
methods the course uses, without any skinlab function (``forward_kinematics`` is not there).
"""

from __future__ import annotations

import base64
import json

import numpy as np

MAX_ELEMENTS = 10_000_000
"""Most numbers one message may carry."""
MAX_DEPTH = 20
"""Deepest nesting of lists and tuples in a message."""
_KINDS = frozenset("biufc")


class DecodeError(ValueError):
    """A message is not the plain data this codec carries."""


def _array(value: np.ndarray) -> dict:
    if value.dtype.kind not in _KINDS or value.dtype.hasobject:
        raise TypeError(f"an array of {value.dtype}")
    return {
        "$": "nd",
        "dtype": value.dtype.str,
        "shape": list(value.shape),
        "data": base64.b64encode(value.tobytes(order="C")).decode("ascii"),
    }


def _view(tag: str, value, fields) -> dict:
    return {"$": tag, **{field: encode(getattr(value, field)) for field in fields}}


_SKELETON_FIELDS = ("names", "parents", "rotations", "lengths", "root_position")
_POSE_FIELDS = ("names", "parents", "heads", "tails", "orientations")


def encode(value, depth: int = 0):
    """``value`` as JSON-able data; :class:`TypeError` names what cannot be sent.

    Numbers, strings, ``None``, lists, tuples, bytes, numeric numpy arrays and scalars (a
    float32 scalar stays float32), and objects shaped like skinlab's ``Skeleton`` and ``Pose``
    (by their fields; this module imports no skinlab).
    """
    if depth > MAX_DEPTH:
        raise TypeError("data nested too deeply")
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, np.generic):
        return _array(np.asarray(value)) | {"scalar": True}
    if isinstance(value, np.ndarray):
        return _array(value)
    if isinstance(value, (bytes, bytearray)):
        return {"$": "bytes", "data": base64.b64encode(bytes(value)).decode("ascii")}
    if isinstance(value, list):
        return [encode(v, depth + 1) for v in value]
    if isinstance(value, tuple):
        return {"$": "tuple", "items": [encode(v, depth + 1) for v in value]}
    kind = type(value).__name__
    if kind in ("Skeleton", "SkeletonView"):
        return _view("skeleton", value, _SKELETON_FIELDS)
    if kind in ("Pose", "PoseView"):
        return _view("pose", value, _POSE_FIELDS)
    raise TypeError(f"a {kind}")


def dumps(fields: dict) -> bytes:
    """One message, a JSON line: an object of ``fields``, each value :func:`encode`-d."""
    return json.dumps({str(k): encode(v) for k, v in fields.items()}, allow_nan=True).encode("utf-8") + b"\n"


def _decode_array(data: dict):
    try:
        dtype = np.dtype(data["dtype"])
        shape = tuple(int(n) for n in data["shape"])
        raw = base64.b64decode(data["data"], validate=True)
    except (KeyError, TypeError, ValueError) as error:
        raise DecodeError(f"a malformed array ({error})") from None
    if dtype.kind not in _KINDS or dtype.hasobject or any(n < 0 for n in shape):
        raise DecodeError(f"an array of {dtype}")
    count = int(np.prod(shape, dtype=np.int64))
    if count > MAX_ELEMENTS or count * dtype.itemsize != len(raw):
        raise DecodeError(f"an array of shape {shape} that does not match its {len(raw)} bytes")
    array = np.frombuffer(raw, dtype=dtype).reshape(shape).copy()
    return array[()] if data.get("scalar") else array


def decode(data, views: bool = False, depth: int = 0):
    """The value :func:`encode` made ``data`` from; :class:`DecodeError` for anything else.

    ``views`` allows skeletons and poses (only the grader sends those).
    """
    if depth > MAX_DEPTH:
        raise DecodeError("data nested too deeply")
    if data is None or isinstance(data, (bool, int, float, str)):
        return data
    if isinstance(data, list):
        return [decode(v, views, depth + 1) for v in data]
    if not isinstance(data, dict):
        raise DecodeError(f"a {type(data).__name__}")
    tag = data.get("$")
    if tag == "nd":
        return _decode_array(data)
    if tag == "tuple" and isinstance(data.get("items"), list):
        return tuple(decode(v, views, depth + 1) for v in data["items"])
    if tag == "bytes" and isinstance(data.get("data"), str):
        return base64.b64decode(data["data"], validate=True)
    if views and tag in ("skeleton", "pose"):
        fields = _SKELETON_FIELDS if tag == "skeleton" else _POSE_FIELDS
        parts = {field: decode(data[field], False, depth + 1) for field in fields}
        return SkeletonView(**parts) if tag == "skeleton" else PoseView(**parts)
    raise DecodeError(f"an object tagged {tag!r}")


def loads(line: bytes, views: bool = False) -> dict:
    """The fields of one message (:func:`dumps`), decoded; :class:`DecodeError` if it is not one."""
    try:
        data = json.loads(line)
    except (ValueError, RecursionError) as error:
        raise DecodeError(f"not JSON ({error})") from None
    if not isinstance(data, dict):
        raise DecodeError(f"a message that is a {type(data).__name__}")
    return {str(k): decode(v, views) for k, v in data.items()}


def _read_only(value) -> np.ndarray:
    array = np.array(value, dtype=np.float64)
    array.flags.writeable = False
    return array


class SkeletonView:
    """A skeleton as an answer's process sees it: its bones' data and the lookups of a ``Skeleton``.

    The lookups (``index``, ``parent``, ``children``, ``subtree``, ``ancestors``, ``rotation``,
    ``length``) behave as the skeleton's; what does forward kinematics is not there.

    Attributes
    ----------
    names : tuple of str
    parents : tuple of int
        Each bone's parent index, -1 for a root; parents come before their children.
    rotations : numpy.ndarray, shape (n, 4)
        Each bone's rotation relative to its parent, w-first.
    lengths : numpy.ndarray, shape (n,)
    root_position : numpy.ndarray, shape (3,)
    """

    def __init__(self, names, parents, rotations, lengths, root_position):
        self.names = tuple(str(n) for n in names)
        self.parents = tuple(int(p) for p in parents)
        self.rotations = _read_only(rotations).reshape(len(self.names), 4)
        self.lengths = _read_only(lengths).reshape(len(self.names))
        self.root_position = _read_only(root_position).reshape(3)

    @property
    def n_bones(self) -> int:
        """Number of bones."""
        return len(self.names)

    def index(self, name: str) -> int:
        """Index of bone ``name``."""
        return self.names.index(name)

    def parent(self, name: str):
        """Name of ``name``'s parent, ``None`` for a root."""
        parent = self.parents[self.index(name)]
        return None if parent < 0 else self.names[parent]

    def children(self, name: str) -> tuple:
        """Names of the bones whose parent is ``name``."""
        k = self.index(name)
        return tuple(n for n, p in zip(self.names, self.parents) if p == k)

    def subtree(self, name: str) -> tuple:
        """Names of ``name`` and all its descendants, in topological order."""
        inside = {self.index(name)}
        for k, p in enumerate(self.parents):
            if p in inside:
                inside.add(k)
        return tuple(self.names[k] for k in sorted(inside))

    def ancestors(self, name: str) -> tuple:
        """Indices of the bones from the root down to ``name`` (root first, ``name`` last)."""
        path = [self.index(name)]
        while self.parents[path[-1]] >= 0:
            path.append(self.parents[path[-1]])
        return tuple(reversed(path))

    def rotation(self, name: str) -> np.ndarray:
        """Rotation (4,) of bone ``name`` relative to its parent."""
        return self.rotations[self.index(name)]

    def length(self, name: str) -> float:
        """Length of bone ``name``."""
        return float(self.lengths[self.index(name)])


class PoseView:
    """A pose (forward kinematics' result) as an answer's process sees it: its arrays.

    Attributes
    ----------
    names, parents
        As in :class:`SkeletonView`.
    heads, tails : numpy.ndarray, shape (n, 3)
    orientations : numpy.ndarray, shape (n, 4)
        World orientations, w-first.
    """

    def __init__(self, names, parents, heads, tails, orientations):
        self.names = tuple(str(n) for n in names)
        self.parents = tuple(int(p) for p in parents)
        self.heads = _read_only(heads).reshape(len(self.names), 3)
        self.tails = _read_only(tails).reshape(len(self.names), 3)
        self.orientations = _read_only(orientations).reshape(len(self.names), 4)

    @property
    def n_bones(self) -> int:
        """Number of bones."""
        return len(self.names)
