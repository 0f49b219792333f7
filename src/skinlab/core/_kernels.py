"""Unchecked quaternion, matrix and dual quaternion kernels: the package's inner loops.

Every function here trusts its caller: float64 arrays of the documented shapes, unit quaternions
where it says so, nothing zero, NaN or infinite. Nothing is validated, so a bad input gives a
wrong answer, not an error. The checked, teaching versions are in :mod:`skinlab.core.quaternion`
(whose public functions check their input and then call these or the plain formula) and
:mod:`skinlab.core.dual_quaternion`; the tests compare each kernel with them.

The module is private (``_kernels``), its names are public: modules of the package import them
(``from skinlab.core import _kernels as kernels``), nothing outside it should. Quaternions are
w-first ``(w, x, y, z)``, matrices act on column vectors.
"""

from __future__ import annotations

import numpy as np

LEFT = np.array(
    [
        [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],  # L(1), the identity
        [[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 0, -1], [0, 0, 1, 0]],  # L(i)
        [[0, 0, -1, 0], [0, 0, 0, 1], [1, 0, 0, 0], [0, -1, 0, 0]],  # L(j)
        [[0, 0, 0, -1], [0, 0, -1, 0], [0, 1, 0, 0], [1, 0, 0, 0]],  # L(k)
    ],
    dtype=np.float64,
).reshape(4, 16)
"""Left multiplication by each of ``1, i, j, k`` as a 4x4 matrix, flattened, shape (4, 16).

``L(q)``, the matrix of left multiplication by ``q`` (``L(p) q = p q``), is linear in ``q``:
``q @ LEFT`` is ``w L(1) + x L(i) + y L(j) + z L(k)``, rows ``(w, -x, -y, -z)``, ``(x, w, -z, y)``,
``(y, z, w, -x)``, ``(z, -y, x, w)``. So ``L(p) L(q) = L(p q)``, and ``L(q)``'s first column is ``q``."""

_CONJUGATE_SIGN = np.array([1.0, -1.0, -1.0, -1.0])


def multiply(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton products ``p q`` of float arrays ``p, q (m, 4)``, shape (m, 4), as ``L(p) q``.

    Three numpy calls for any ``m`` (:data:`LEFT`), for loops over the levels of a tree where
    numpy's per-call cost dominates.
    """
    return np.matmul((p @ LEFT).reshape(-1, 4, 4), q[:, :, None])[:, :, 0]


def conjugate(q: np.ndarray) -> np.ndarray:
    """Conjugates ``(w, -x, -y, -z)`` of a float array ``q (..., 4)``."""
    return q * _CONJUGATE_SIGN


def normalize(q: np.ndarray) -> np.ndarray:
    """``q / |q|`` row by row for a float array ``(m, 4)`` of non-zero quaternions."""
    return q / np.sqrt(np.einsum("ij,ij->i", q, q))[:, None]


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``numpy.cross`` of float arrays ``(..., 3)`` (broadcasting), component by component.

    Three products of differences into one output array: a third of ``numpy.cross``'s time on a
    few vectors, half of it on a million (it skips ``numpy.cross``'s axis handling and copies);
    with ``numpy.cross`` instead, loading and skinning the glTF Fox and :func:`compute_normals
    <skinlab.core.mesh.compute_normals>` of the 12,000-vertex humanoid take 5 % longer.
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def rotate(v: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Float vectors ``v (..., 3)`` rotated by unit quaternions ``q (..., 4)`` (broadcasting).

    ``q (0, v) q*`` expanded for a unit ``q = (w, u)``: ``v + 2 w (u x v) + 2 u x (u x v)``.
    """
    w, u = q[..., :1], q[..., 1:]
    uv = cross(u, v)
    return v + 2.0 * w * uv + 2.0 * cross(u, uv)


def rotate_y(q: np.ndarray) -> np.ndarray:
    """The y axis ``(0, 1, 0)`` rotated by unit quaternions ``q (m, 4)``, shape (m, 3): the second
    column of :func:`to_matrix`, ``(2(xy - wz), 1 - 2(x^2 + z^2), 2(yz + wx))``."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    out = np.empty((len(q), 3))
    out[:, 0] = 2.0 * (x * y - w * z)
    out[:, 1] = 1.0 - 2.0 * (x * x + z * z)
    out[:, 2] = 2.0 * (y * z + w * x)
    return out


def _quadratic_map() -> np.ndarray:
    """The (16, 9) map from the outer product ``q q^T`` of a unit quaternion (flattened, w-first)
    to its rotation matrix (flattened, row-major): each entry is a quadratic form of ``q``, the
    diagonal written ``w^2 + x^2 - y^2 - z^2`` and so on (equal to ``1 - 2 (y^2 + z^2)`` for a unit ``q``)."""
    w, x, y, z = range(4)
    entries = [  # R[i][j] as {(a, b): coefficient of q_a q_b}
        {(w, w): 1, (x, x): 1, (y, y): -1, (z, z): -1},
        {(x, y): 2, (w, z): -2},
        {(x, z): 2, (w, y): 2},
        {(x, y): 2, (w, z): 2},
        {(w, w): 1, (x, x): -1, (y, y): 1, (z, z): -1},
        {(y, z): 2, (w, x): -2},
        {(x, z): 2, (w, y): -2},
        {(y, z): 2, (w, x): 2},
        {(w, w): 1, (x, x): -1, (y, y): -1, (z, z): 1},
    ]
    quadratic = np.zeros((16, 9))
    for k, entry in enumerate(entries):
        for (a, b), coefficient in entry.items():  # split evenly over q_a q_b and q_b q_a
            quadratic[4 * a + b, k] += coefficient / 2
            quadratic[4 * b + a, k] += coefficient / 2
    return quadratic


_QUADRATIC = _quadratic_map()
FEW = 256
"""Up to this many quaternions in an (m, 4) array :func:`to_matrix` takes its three-call form."""


def to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``q (..., 4)``.

    For at most :data:`FEW` quaternions in an (m, 4) array, one product of their outer products
    with ``_QUADRATIC`` (three numpy calls; numpy's per-call cost dominates on a skeleton's
    bones, and forward kinematics of the 43-bone humanoid takes a fifth less time); for more,
    the nine entries one by one (less memory traffic).
    """
    if q.ndim == 2 and len(q) <= FEW:
        m = len(q)
        return ((q[:, :, None] * q[:, None, :]).reshape(m, 16) @ _QUADRATIC).reshape(m, 3, 3)
    s, x, y, z = np.moveaxis(q, -1, 0)
    xx, yy, zz, xy, xz, yz, sx, sy, sz = x * x, y * y, z * z, x * y, x * z, y * z, s * x, s * y, s * z
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = 1 - 2 * (yy + zz), 2 * (xy - sz), 2 * (xz + sy)
    R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = 2 * (xy + sz), 1 - 2 * (xx + zz), 2 * (yz - sx)
    R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = 2 * (xz - sy), 2 * (yz + sx), 1 - 2 * (xx + yy)
    return R


def _shepperd_maps() -> tuple:
    """The linear maps of Shepperd's method on ``x = (1, R00, R01, ..., R22)`` (10 numbers).

    ``CANDIDATES @ x`` gives the four candidate quaternions (4 q_k times a unit quaternion
    each, rows of a 4x4), ``PIVOTS @ x`` the four numbers ``(trace, R00, R11, R22)`` whose
    largest picks the candidate with the best-conditioned division.
    """

    def entry(*terms):  # terms: (coefficient, "1" or "ij")
        row = np.zeros(10)
        for coefficient, where in terms:
            row[0 if where == "1" else 1 + 3 * int(where[0]) + int(where[1])] += coefficient
        return row

    trace = ((1, "00"), (1, "11"), (1, "22"))
    neg_trace = tuple((-c, w) for c, w in trace)
    candidates = [
        [
            entry((1, "1"), *trace),
            entry((1, "21"), (-1, "12")),
            entry((1, "02"), (-1, "20")),
            entry((1, "10"), (-1, "01")),
        ],
        [
            entry((1, "21"), (-1, "12")),
            entry((1, "1"), (2, "00"), *neg_trace),
            entry((1, "01"), (1, "10")),
            entry((1, "02"), (1, "20")),
        ],
        [
            entry((1, "02"), (-1, "20")),
            entry((1, "01"), (1, "10")),
            entry((1, "1"), (2, "11"), *neg_trace),
            entry((1, "12"), (1, "21")),
        ],
        [
            entry((1, "10"), (-1, "01")),
            entry((1, "02"), (1, "20")),
            entry((1, "12"), (1, "21")),
            entry((1, "1"), (2, "22"), *neg_trace),
        ],
    ]
    pivots = [entry(*trace), entry((1, "00")), entry((1, "11")), entry((1, "22"))]
    return np.array(candidates).reshape(16, 10).T.copy(), np.array(pivots).T.copy()


_SHEPPERD_CANDIDATES, _SHEPPERD_PIVOTS = _shepperd_maps()


def from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(..., 4)``, ``w >= 0``, of float rotation matrices ``R (..., 3, 3)`` (Shepperd).

    Shepperd's four candidates are one matrix product with ``_SHEPPERD_CANDIDATES``; the one
    whose pivot (``trace`` or a diagonal entry) is largest is normalized. (The candidates written
    out entry by entry, 16 stacked differences, make the sheared Fox's forward kinematics 1.35x
    slower.)
    """
    x = np.concatenate([np.ones(R.shape[:-2] + (1,)), R.reshape(R.shape[:-2] + (9,))], axis=-1)
    candidates = (x @ _SHEPPERD_CANDIDATES).reshape(R.shape[:-2] + (4, 4))
    best = np.argmax(x @ _SHEPPERD_PIVOTS, axis=-1)
    q = np.take_along_axis(candidates, best[..., None, None], axis=-2)[..., 0, :]
    q = q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True))
    return np.where(q[..., :1] < 0, -q, q)


def from_y_axis(b: np.ndarray) -> np.ndarray:
    """Shortest-arc rotations ``(m, 4)`` from the y axis ``(0, 1, 0)`` to unit vectors ``b (m, 3)``.

    ``(1 + b_y, b_z, 0, -b_x)`` normalized, and half a turn about ``-z`` for ``b`` opposite the
    axis (the perpendicular :func:`skinlab.core.quaternion.from_two_vectors` picks).
    """
    q = np.zeros((len(b), 4))
    q[:, 0] = 1.0 + b[:, 1]
    q[:, 1] = b[:, 2]
    q[:, 3] = -b[:, 0]
    opposite = q[:, 0] < 1e-12
    if opposite.any():
        q[opposite] = (0.0, 0.0, 0.0, -1.0)
    return normalize(q)


def polar(linear: np.ndarray) -> tuple:
    """Right polar decomposition ``L = Q U`` of float (m, 3, 3) matrices with positive determinants.

    Returns the rotations ``Q`` (m, 3, 3), the symmetric positive definite stretches ``U``
    (m, 3, 3) and ``U``'s eigenvalues, the singular values of ``L`` (m, 3).
    """
    w, sigma, vt = np.linalg.svd(linear)
    return w @ vt, (np.swapaxes(vt, -1, -2) * sigma[..., None, :]) @ vt, sigma


_FALLBACK_NORMAL = np.array([0.0, 1.0, 0.0])


def unit_rows(v: np.ndarray) -> np.ndarray:
    """The rows of a float array ``v (n, 3)`` normalized; a zero row becomes ``(0, 1, 0)``."""
    # the squares' columns added: numpy.linalg.norm makes skin() at 12,000 vertices 1.2x slower, and a
    # product with ones runs numpy 1.26's OpenBLAS gemv on a second thread, which on a loaded machine
    # made skin()'s 12k frame 3x longer (einsum and .sum(axis=1) take 3x and 7x as long)
    squares = v * v
    length = np.sqrt(squares[:, 0] + squares[:, 1] + squares[:, 2])
    empty = length < 1e-300
    if empty.any():
        v = v.copy()
        v[empty] = _FALLBACK_NORMAL
        length[empty] = 1.0
    return v / length[:, None]


def dual_translation(dq: np.ndarray) -> np.ndarray:
    """Translations ``(..., 3)`` of float dual quaternions ``dq (..., 8)`` with unit real parts ``r``.

    The vector part of ``2 d r*``: with ``r = (w, u)`` and ``d = (d0, e)``,
    ``2 (w e - d0 u + u x e)``, written out per component.
    """
    w, x, y, z, d0, ex, ey, ez = np.moveaxis(dq, -1, 0)
    t = np.empty(dq.shape[:-1] + (3,))
    t[..., 0] = w * ex - d0 * x + y * ez - z * ey
    t[..., 1] = w * ey - d0 * y + z * ex - x * ez
    t[..., 2] = w * ez - d0 * z + x * ey - y * ex
    return 2.0 * t


def blend_dual(bone_dqs: np.ndarray, indices: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Hemisphere-checked weighted sums ``(n, 8)`` of unit dual quaternions, not normalized.

    ``bone_dqs (b, 8)``, ``indices (n, k)`` integer bone indices in range and ``weights (n, k)``
    floats; each influence's sign is that of its real part's dot with influence 0's, read off
    the (b, b) table of real-part dots.
    """
    dots = bone_dqs[:, :4] @ bone_dqs[:, :4].T
    signs = np.where(dots[indices, indices[:, :1]] < 0, -1.0, 1.0)
    signed = weights * signs
    blended = signed[:, :1] * bone_dqs[indices[:, 0]]
    for i in range(1, indices.shape[1]):
        blended += signed[:, i : i + 1] * bone_dqs[indices[:, i]]
    return blended
