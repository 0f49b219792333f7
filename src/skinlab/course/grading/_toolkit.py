"""The quaternion functions an answer's process offers as ``quat``, each standing alone.

The notebooks import skinlab's quaternion module as ``quat`` and some answers use it
(``quat.rotate`` in ``skin_vertex``, ``quat.multiply`` in ``tail_position``). An answer's
process has no skinlab, so it gets these instead: the same functions (w-first, leading axes
broadcast), each compiled on its own with only numpy in its globals, so that one offered
function never leads to another an exercise forbids (no shared module globals, no private
kernels). :data:`NAMES` lists them; tests compare them with skinlab's.
"""

import numpy as np


def identity():
    """The identity rotation ``(1, 0, 0, 0)``, shape (4,)."""
    return np.array([1.0, 0.0, 0.0, 0.0])


def multiply(p, q):
    """Hamilton product ``p q``, shape (..., 4)."""
    p, q = np.asarray(p, dtype=np.float64), np.asarray(q, dtype=np.float64)
    s1, v1, s2, v2 = p[..., :1], p[..., 1:], q[..., :1], q[..., 1:]
    scalar = s1 * s2 - np.sum(v1 * v2, axis=-1, keepdims=True)
    return np.concatenate([scalar, s1 * v2 + s2 * v1 + np.cross(v1, v2)], axis=-1)


def multiply_vector_form(p, q):
    """Hamilton product ``p q`` from ``(s1 s2 - v1 . v2, s1 v2 + s2 v1 + v1 x v2)``, shape (..., 4)."""
    p, q = np.asarray(p, dtype=np.float64), np.asarray(q, dtype=np.float64)
    s1, v1, s2, v2 = p[..., :1], p[..., 1:], q[..., :1], q[..., 1:]
    scalar = s1 * s2 - np.sum(v1 * v2, axis=-1, keepdims=True)
    return np.concatenate([scalar, s1 * v2 + s2 * v1 + np.cross(v1, v2)], axis=-1)


def conjugate(q):
    """``(s, -v)``, shape (..., 4)."""
    return np.asarray(q, dtype=np.float64) * np.array([1.0, -1.0, -1.0, -1.0])


def norm(q):
    """``|q|``, shape (...)."""
    q = np.asarray(q, dtype=np.float64)
    return np.sqrt(np.sum(q * q, axis=-1))


def normalize(q, name="q"):
    """``q`` scaled to unit length, shape (..., 4) (``name`` as skinlab's, unused)."""
    q = np.asarray(q, dtype=np.float64)
    return q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True))


def rotate(v, q):
    """``v`` (..., 3) rotated by the unit quaternions ``q`` (..., 4): ``v + 2 s (u x v) + 2 u x (u x v)``."""
    v, q = np.asarray(v, dtype=np.float64), np.asarray(q, dtype=np.float64)
    u = q[..., 1:]
    uv = np.cross(u, v)
    return v + 2.0 * q[..., :1] * uv + 2.0 * np.cross(u, uv)


def from_axis_angle(axis, angle):
    """The rotation by ``angle`` radians about ``axis`` (any length), shape (..., 4)."""
    axis = np.asarray(axis, dtype=np.float64)
    axis = axis / np.sqrt(np.sum(axis * axis, axis=-1, keepdims=True))
    half = 0.5 * np.asarray(angle, dtype=np.float64)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axis], axis=-1)


def to_matrix(q):
    """The rotation matrix (..., 3, 3) of ``q`` (normalized first), acting on column vectors."""
    q = np.asarray(q, dtype=np.float64)
    s, x, y, z = np.moveaxis(q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True)), -1, 0)
    rows = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - s * z), 2 * (x * z + s * y)],
        [2 * (x * y + s * z), 1 - 2 * (x * x + z * z), 2 * (y * z - s * x)],
        [2 * (x * z - s * y), 2 * (y * z + s * x), 1 - 2 * (x * x + y * y)],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


NAMES = (
    "identity", "multiply", "multiply_vector_form", "conjugate", "norm", "normalize", "rotate", "from_axis_angle",
    "to_matrix",
)  # fmt: skip
"""The functions offered, by their names in :mod:`skinlab.core.quaternion`."""
