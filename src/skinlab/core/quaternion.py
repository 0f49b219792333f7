"""Unit quaternions as rotations, w-first like the thesis (section 1.3.2).

A quaternion ``q = s + x i + y j + z k`` is stored as a float64 array ``(..., 4)`` in the order
``(s, x, y, z)``: scalar first, then the vector part. Products are Hamilton products
(``ij = k``). Every function broadcasts over leading axes: a quaternion argument (``q``, ``p``,
``q0``, ``q1``) is array_like of shape ``(..., 4)`` and a quaternion result a ``numpy.ndarray``
of shape ``(..., 4)``; a docstring without a Parameters or Returns section takes and gives just
that.
Functions that interpret a quaternion as a rotation (:func:`rotate`, :func:`to_matrix`,
:func:`to_axis_angle`, :func:`slerp`, :func:`nlerp`) normalize their input first, so a slightly
drifted quaternion still rotates without scaling (any finite size, :func:`normalize`); zero, NaN
or infinite quaternions raise :class:`ValueError`.

three.js and pythreejs store ``(x, y, z, w)``: convert with :func:`to_xyzw` / :func:`from_xyzw`
at that edge only; scipy's ``Rotation`` is scalar last too: :func:`to_scipy` / :func:`from_scipy`.
See ``docs/conventions.md``.

The module reads in the course's order: the Hamilton product, the conjugate and the norm, the
rotation ``q v q*``, axis and angle, the rotation matrix, interpolation (nlerp, slerp), then
Euler angles. Each function checks its input and then computes the formula it names, some
through the unchecked kernels the rest of the package shares (:mod:`skinlab.core._kernels`).
"""

from __future__ import annotations

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core.validation import as_float_array

__all__ = [
    "identity",
    "multiply",
    "multiply_vector_form",
    "conjugate",
    "norm",
    "normalize",
    "from_axis_angle",
    "to_axis_angle",
    "from_two_vectors",
    "rotate",
    "to_matrix",
    "from_matrix",
    "slerp",
    "nlerp",
    "to_xyzw",
    "from_xyzw",
    "to_scipy",
    "from_scipy",
    "from_euler",
    "to_euler",
    "from_euler_angles",
    "to_euler_angles",
]

_ZERO_NORM = 1e-12
_SAFE_NORM = (1e-150, 1e150)
"""Norms between these are computed exactly enough without scaling (their squares neither
overflow nor become subnormal); :func:`normalize` scales others by their largest component first."""


def _as_quaternion(q, name: str = "q") -> np.ndarray:
    return as_float_array(q, name, last_dim=4)


def identity() -> np.ndarray:
    """The identity rotation.

    Returns
    -------
    numpy.ndarray, shape (4,)
        ``(1, 0, 0, 0)`` as ``(s, x, y, z)``.
    """
    return np.array([1.0, 0.0, 0.0, 0.0])


def multiply(p, q) -> np.ndarray:
    """Hamilton product ``p q`` in component form (thesis eq. 2).

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions ``(s, x, y, z)``; any norm. Leading axes broadcast.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        The product. Applied to a vector, ``p q`` rotates by ``q`` first, then by ``p``.
    """
    p = _as_quaternion(p, "p")
    q = _as_quaternion(q, "q")
    u0, u1, u2, u3 = np.moveaxis(p, -1, 0)
    v0, v1, v2, v3 = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            u0 * v0 - u1 * v1 - u2 * v2 - u3 * v3,
            u0 * v1 + u1 * v0 + u2 * v3 - u3 * v2,
            u0 * v2 + u2 * v0 + u3 * v1 - u1 * v3,
            u0 * v3 + u3 * v0 + u1 * v2 - u2 * v1,
        ],
        axis=-1,
    )


def multiply_vector_form(p, q) -> np.ndarray:
    """Hamilton product in the scalar-vector form the shader uses (thesis eq. 3).

    ``(s1, v1)(s2, v2) = (s1 s2 - v1 . v2,  s1 v2 + s2 v1 + v1 x v2)``. Equal to :func:`multiply`.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions ``(s, x, y, z)``.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        The product ``p q``.
    """
    p = _as_quaternion(p, "p")
    q = _as_quaternion(q, "q")
    s1, v1 = p[..., 0], p[..., 1:]
    s2, v2 = q[..., 0], q[..., 1:]
    scalar = s1 * s2 - np.sum(v1 * v2, axis=-1)
    vector = s1[..., None] * v2 + s2[..., None] * v1 + np.cross(v1, v2)
    return np.concatenate([scalar[..., None], vector], axis=-1)


def conjugate(q) -> np.ndarray:
    """Conjugate ``q* = (s, -v)``; for a unit quaternion, the inverse rotation."""
    return kernels.conjugate(_as_quaternion(q))


def norm(q) -> np.ndarray:
    """Euclidean norm ``|q| = sqrt(s² + x² + y² + z²)``, a ``numpy.ndarray`` of shape ``(...)``."""
    return np.linalg.norm(_as_quaternion(q), axis=-1)


def normalize(q, name: str = "q") -> np.ndarray:
    """Scale ``q`` to unit length.

    Safe for any finite, non-zero input: a quaternion whose norm is above 1e150 or below 1e-150
    is first divided by its largest absolute component, so neither the squares of huge
    components (above about 1e154) overflow nor those of tiny ones (down to subnormals)
    underflow; others are divided by their norm directly (unit input is returned unchanged, to
    rounding of the norm).

    Parameters
    ----------
    q : array_like, shape (..., 4)
    name : str
        Argument name used in the error message.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``q / |q|``, of norm 1 to rounding.

    Raises
    ------
    ValueError
        If any quaternion is zero (every component 0), or has a NaN or infinite component.
    """
    q = _as_quaternion(q, name)
    with np.errstate(over="ignore", under="ignore"):
        n = np.sqrt(np.add.reduce(q * q, axis=-1, keepdims=True))
    plain = (n > _SAFE_NORM[0]) & (n < _SAFE_NORM[1])
    if not plain.all():  # scaled first where the squares overflow or lose their digits
        scale = np.max(np.abs(q), axis=-1, keepdims=True)
        if np.any(scale == 0.0):
            raise ValueError(f"{name}: zero quaternion has no rotation (norm 0)")
        q = np.where(plain, q, q / scale)
        n = np.sqrt(np.add.reduce(q * q, axis=-1, keepdims=True))
    return q / n


def rotate(v, q) -> np.ndarray:
    """Rotate vectors by quaternions: the vector part of ``q (0, v) q*`` (thesis eq. 4).

    Computed in the expanded form ``v + 2 w (u x v) + 2 u x (u x v)`` of that product for the
    normalized ``q = (w, u)`` (two cross products instead of two quaternion products).

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Vectors ``(x, y, z)``.
    q : array_like, shape (..., 4)
        Rotations ``(s, x, y, z)``; normalized first. Leading axes broadcast with ``v``.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
    """
    return kernels.rotate(as_float_array(v, "v", last_dim=3), normalize(q))


def _unit_axis(axis, name: str = "axis") -> np.ndarray:
    axis = as_float_array(axis, name, last_dim=3)
    n = np.linalg.norm(axis, axis=-1, keepdims=True)
    if np.any(n < _ZERO_NORM):
        raise ValueError(f"{name}: zero-length rotation axis")
    return axis / n


def from_axis_angle(axis, angle) -> np.ndarray:
    """Rotation by ``angle`` radians about ``axis`` (right-hand rule).

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Rotation axis ``(x, y, z)``; normalized here, must not be zero.
    angle : array_like, shape (...)
        Angle in radians. Broadcasts with ``axis[..., 0]``.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``(cos(angle/2), sin(angle/2) * axis)``.
    """
    axis = _unit_axis(axis)
    angle = as_float_array(angle, "angle")
    lead = np.broadcast_shapes(axis.shape[:-1], angle.shape)
    half = 0.5 * np.broadcast_to(angle, lead)[..., None]
    vector = np.sin(half) * np.broadcast_to(axis, lead + (3,))
    return np.concatenate([np.cos(half), vector], axis=-1)


def to_axis_angle(q):
    """Axis and angle of the rotation ``q``.

    The angle is ``2 arccos(s)`` of the normalized quaternion (computed as
    ``2 atan2(|v|, s)``, the same value with better precision near 0), in ``[0, 2π]``.
    For the identity the axis is arbitrary; skinlab returns the bone direction ``(0, 1, 0)``.

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    axis : numpy.ndarray, shape (..., 3)
        Unit axis.
    angle : numpy.ndarray, shape (...)
        Angle in radians.
    """
    q = normalize(q)
    v = q[..., 1:]
    sin_half = np.linalg.norm(v, axis=-1)
    angle = 2.0 * np.arctan2(sin_half, q[..., 0])
    safe = sin_half > 1e-15
    axis = np.where(safe[..., None], v / np.where(safe, sin_half, 1.0)[..., None], [0.0, 1.0, 0.0])
    return axis, angle


def from_two_vectors(a, b) -> np.ndarray:
    """Shortest-arc rotation that turns direction ``a`` into direction ``b``.

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        Non-zero vectors; only their directions matter.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        Unit quaternion ``q`` with ``rotate(a/|a|, q) == b/|b|``. For opposite vectors the
        rotation is by π about an axis perpendicular to ``a``.
    """
    a = _unit_axis(a, "a")
    b = _unit_axis(b, "b")
    a, b = np.broadcast_arrays(a, b)
    q = np.empty(a.shape[:-1] + (4,))
    q[..., 0] = 1.0 + np.sum(a * b, axis=-1)
    q[..., 1:] = kernels.cross(a, b)
    opposite = q[..., 0] < 1e-12
    if np.any(opposite):
        helper = np.where(np.abs(a[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
        perpendicular = kernels.cross(a, helper)
        perpendicular /= np.linalg.norm(perpendicular, axis=-1, keepdims=True)
        q[opposite] = np.concatenate([np.zeros(perpendicular.shape[:-1] + (1,)), perpendicular], axis=-1)[opposite]
    return q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True))  # |q| >= 1e-6: no zero quaternion


def to_matrix(q) -> np.ndarray:
    """Rotation matrix of ``q``, acting on column vectors: ``rotate(v, q) == R @ v``.

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
    """
    return kernels.to_matrix(normalize(q))


def from_matrix(R, tolerance: float = 1e-6) -> np.ndarray:
    """Unit quaternion of a rotation matrix (Shepperd's method).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Proper rotation matrices for column vectors.
    tolerance : float
        Allowed deviation of ``R^T R`` from the identity and of ``det R`` from 1.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``(s, x, y, z)`` with ``s >= 0``.

    Raises
    ------
    ValueError
        If a matrix is not orthonormal or is a reflection.
    """
    R = as_float_array(R, "R")
    if R.ndim < 2 or R.shape[-2:] != (3, 3):
        raise ValueError(f"R: expected shape (..., 3, 3), got shape {R.shape}")
    gram = np.swapaxes(R, -1, -2) @ R
    if np.any(np.abs(gram - np.eye(3)) > tolerance) or np.any(np.abs(np.linalg.det(R) - 1.0) > tolerance):
        raise ValueError("R: not a rotation matrix (must be orthonormal with determinant +1)")
    return kernels.from_matrix(R)


def _shortest(q0, q1):
    q0 = normalize(q0, "q0")
    q1 = normalize(q1, "q1")
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    return q0, np.where(dot < 0, -q1, q1), np.abs(dot)


def nlerp(q0, q1, t) -> np.ndarray:
    """Normalized linear interpolation along the shorter arc.

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        End rotations; ``q1`` is negated where ``q0 . q1 < 0`` (same rotation, shorter path).
    t : array_like, shape (...)
        Interpolation parameter, 0 gives ``q0`` and 1 gives ``q1``.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``normalize((1 - t) q0 + t q1)``. Same path as :func:`slerp`, not at constant speed.
    """
    q0, q1, _ = _shortest(q0, q1)
    t = as_float_array(t, "t")[..., None]
    return normalize((1.0 - t) * q0 + t * q1)


def slerp(q0, q1, t) -> np.ndarray:
    """Spherical linear interpolation along the shorter arc, at constant angular speed.

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        End rotations.
    t : array_like, shape (...)
        Interpolation parameter in [0, 1] (values outside extrapolate along the great circle).

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``(sin((1-t)θ) q0 + sin(tθ) q1) / sin θ`` with ``cos θ = |q0 . q1|``; falls back to
        :func:`nlerp` when the two are closer than 1e-6 rad.
    """
    q0, q1, dot = _shortest(q0, q1)
    t = as_float_array(t, "t")[..., None]
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    sin_theta = np.sin(theta)
    close = sin_theta < 1e-6
    safe = np.where(close, 1.0, sin_theta)
    a = np.where(close, 1.0 - t, np.sin((1.0 - t) * theta) / safe)
    b = np.where(close, t, np.sin(t * theta) / safe)
    return normalize(a * q0 + b * q1)


def to_xyzw(q) -> np.ndarray:
    """Reorder w-first ``(s, x, y, z)`` to three.js's ``(x, y, z, w)``."""
    return np.roll(_as_quaternion(q), -1, axis=-1)


def from_xyzw(q) -> np.ndarray:
    """Reorder three.js's ``(x, y, z, w)`` to skinlab's w-first ``(s, x, y, z)``."""
    return np.roll(_as_quaternion(q), 1, axis=-1)


def to_scipy(q):
    """The rotations of w-first quaternions as a :class:`scipy.spatial.transform.Rotation`.

    scipy stores quaternions scalar last, ``(x, y, z, w)``; the order is converted here, and
    scipy gets a fresh writeable array (scipy 1.17 refuses read-only ones, scipy#24751).

    Parameters
    ----------
    q : array_like, shape (4,) or (n, 4)
        Rotations ``(s, x, y, z)``, normalized first (:func:`normalize`).

    Returns
    -------
    scipy.spatial.transform.Rotation
        One rotation for ``q`` of shape (4,), a stack of ``n`` for (n, 4).
    """
    from scipy.spatial.transform import Rotation

    q = normalize(q)
    if q.ndim > 2:
        raise ValueError(f"q: expected shape (4,) or (n, 4), got {q.shape}")
    return Rotation.from_quat(np.array(np.roll(q, -1, axis=-1), copy=True))


def from_scipy(rotation) -> np.ndarray:
    """The w-first unit quaternions of a :class:`scipy.spatial.transform.Rotation`.

    Parameters
    ----------
    rotation : scipy.spatial.transform.Rotation
        One rotation or a stack.

    Returns
    -------
    numpy.ndarray, shape (4,) or (n, 4)
        ``(s, x, y, z)`` with ``s >= 0`` (scipy's canonical sign of each rotation).
    """
    from scipy.spatial.transform import Rotation

    if not isinstance(rotation, Rotation):
        raise TypeError(f"rotation: expected a scipy.spatial.transform.Rotation, got {type(rotation).__name__}")
    q = np.roll(np.array(rotation.as_quat(), dtype=np.float64), 1, axis=-1)
    return np.where(q[..., :1] < 0.0, -q, q)


def from_euler(yaw, pitch, roll) -> np.ndarray:
    """Rotation of the Euler angles yaw (about y), pitch (about x) and roll (about z).

    The rotations are applied to column vectors as ``R = R_y(yaw) R_x(pitch) R_z(roll)``:
    roll first, then pitch, then yaw, each about a fixed world axis (equivalently yaw, pitch,
    roll about the turning body's own axes; three.js's Euler order ``"YXZ"``). At
    ``pitch = ±π/2`` yaw and roll turn about the same world axis (gimbal lock). Other orders:
    :func:`from_euler_angles`.

    Parameters
    ----------
    yaw, pitch, roll : array_like, shape (...)
        Angles in radians (right-hand rule); they broadcast together.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``q_y(yaw) q_x(pitch) q_z(roll)``, w-first.
    """
    yaw, pitch, roll = (as_float_array(a, name) for a, name in ((yaw, "yaw"), (pitch, "pitch"), (roll, "roll")))
    return from_euler_angles(np.stack(np.broadcast_arrays(yaw, pitch, roll), axis=-1), "YXZ")


def to_euler(q) -> np.ndarray:
    """Euler angles ``(yaw, pitch, roll)`` of the rotation ``q``; the inverse of :func:`from_euler`.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations, w-first (normalized here).

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``(yaw, pitch, roll)`` in radians, yaw and roll in ``[-π, π]``, pitch in
        ``[-π/2, π/2]``. At gimbal lock (``|cos pitch|`` below 1e-9) only yaw and roll together
        are determined; skinlab then returns ``roll = 0`` and puts the whole turn into yaw.
    """
    return to_euler_angles(q, "YXZ")


_AXIS_INDEX = {"X": 0, "Y": 1, "Z": 2}
_GIMBAL_LOCK = 1e-9


def _euler_order(order, complete: bool) -> str:
    """``order`` checked: letters of ``XYZ``, none twice in a row; three of them, two alike only first and last
    (``complete``), or also one or two (the channels a BVH joint may have)."""
    if not isinstance(order, str):
        raise TypeError(f"order: expected a string such as 'ZXY', got {type(order).__name__}")
    lengths = (3,) if complete else (1, 2, 3)
    if (
        len(order) not in lengths
        or not set(order) <= set("XYZ")
        or any(a == b for a, b in zip(order, order[1:]))
        or (len(order) == 3 and order[0] != order[2] and len(set(order)) != 3)
    ):
        shapes = "three" if complete else "one to three"
        raise ValueError(
            f"order: expected {shapes} letters of 'XYZ' (such as 'ZXY', or 'ZXZ' with the first axis again "
            f"last), none twice in a row, got {order!r}"
        )
    return order


def from_euler_angles(angles, order: str) -> np.ndarray:
    """Rotation of Euler angles about the axes ``order`` names: ``R = R_order[0] R_order[1] R_order[2]``.

    Column vectors: the last axis turns first, about the fixed world axes (equivalently the first
    axis first, about the turning body's axes). :func:`from_euler` is the order ``"YXZ"``; a BVH
    joint's rotation channels list theirs (``Zrotation Xrotation Yrotation`` is ``"ZXY"``).

    Parameters
    ----------
    angles : array_like, shape (..., len(order))
        Radians (right-hand rule), the ``k``-th about axis ``order[k]``.
    order : str
        Tait-Bryan (``"XYZ"``, ``"YZX"``, ``"ZXY"``, ``"XZY"``, ``"ZYX"``, ``"YXZ"``), proper Euler
        (``"XYX"``, ``"XZX"``, ``"YXY"``, ``"YZY"``, ``"ZXZ"``, ``"ZYZ"``), or one or two distinct
        letters (the missing angles are 0).

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        The w-first unit quaternions ``q_order[0] q_order[1] q_order[2]``.
    """
    order = _euler_order(order, complete=False)
    angles = as_float_array(angles, "angles")
    if angles.shape[-1:] != (len(order),):
        raise ValueError(f"angles: expected shape (..., {len(order)}) for order {order!r}, got {angles.shape}")
    half = 0.5 * angles
    turns = np.zeros(angles.shape + (4,))  # turns[..., k, :] is the rotation about axis order[k]
    turns[..., 0] = np.cos(half)
    for k, letter in enumerate(order):
        turns[..., k, 1 + _AXIS_INDEX[letter]] = np.sin(half[..., k])
    q = turns[..., 0, :]
    for k in range(1, len(order)):
        q = multiply(q, turns[..., k, :])
    return q


def to_euler_angles(q, order: str) -> np.ndarray:
    """Euler angles of the rotation ``q`` about the axes ``order`` names; the inverse of :func:`from_euler_angles`.

    Read off the rotation matrix ``R = R_i(a) R_j(b) R_k(c)`` (``i, j, k`` the axes of ``order``,
    ``s = +1`` when ``i, j, k`` run cyclically ``X -> Y -> Z``, else ``-1``). Tait-Bryan:
    ``b = asin(s R[i, k])``, ``a = atan2(-s R[j, k], R[k, k])``, ``c = atan2(-s R[i, j], R[i, i])``.
    Proper Euler (``k = i``, ``m`` the third axis, ``s`` the sign of ``i, j, m``):
    ``b = acos(R[i, i])``, ``a = atan2(R[j, i], -s R[m, i])``, ``c = atan2(R[i, j], s R[i, m])``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Rotations, w-first (normalized here).
    order : str
        One of the six Tait-Bryan or six proper Euler orders of :func:`from_euler_angles`.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Radians: the first and last in ``[-π, π]``, the middle in ``[-π/2, π/2]`` (Tait-Bryan)
        or ``[0, π]`` (proper Euler). At gimbal lock (the cosine, or for proper Euler the sine,
        of the middle angle below 1e-9) only the first and last together are determined; the
        last is then 0 and the first takes the whole turn.
    """
    order = _euler_order(order, complete=True)
    i, j = _AXIS_INDEX[order[0]], _AXIS_INDEX[order[1]]
    m = 3 - i - j  # the axis not in order[:2]
    s = 1.0 if (j - i) % 3 == 1 else -1.0
    R = to_matrix(q)
    if order[2] == order[0]:
        middle = np.arccos(np.clip(R[..., i, i], -1.0, 1.0))
        locked = np.hypot(R[..., i, j], R[..., i, m]) < _GIMBAL_LOCK
        first = np.arctan2(R[..., j, i], -s * R[..., m, i])
        last = np.arctan2(R[..., i, j], s * R[..., i, m])
    else:
        middle = np.arcsin(np.clip(s * R[..., i, m], -1.0, 1.0))
        locked = np.hypot(R[..., i, j], R[..., i, i]) < _GIMBAL_LOCK
        first = np.arctan2(-s * R[..., j, m], R[..., m, m])
        last = np.arctan2(-s * R[..., i, j], R[..., i, i])
    first = np.where(locked, np.arctan2(s * R[..., m, j], R[..., j, j]), first)
    return np.stack([first, middle, np.where(locked, 0.0, last)], axis=-1)
