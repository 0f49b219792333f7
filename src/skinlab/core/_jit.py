"""The compiled kernels behind :mod:`skinlab.core._compiled`: numba compiles them on first use.

Imported by :mod:`skinlab.core._compiled` only, never with skinlab (numba takes about 0.5 s to
import); each kernel is compiled once per machine (``cache=True`` keeps the machine code beside
this file, or in the user's cache folder where that is read-only). They trust their caller, as
:mod:`skinlab.core._kernels` does: float64 arrays of the documented shapes, int32 indices in range.

The module is private (``_jit``), its names are public.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["blend", "rigid_walk", "rotated", "unit_rows"]

compiled = numba.njit(cache=True, nogil=True)


@compiled
def blend(affine, indices, weights, rest, rest_normals, normals_mode, positions, normals):
    """Blend and apply every vertex's map.

    ``affine (b, 3, 4)`` the bones' maps for column vectors, ``indices (n, k)`` int32 and ``weights
    (n, k)`` the influences, ``rest (n, 3)`` and ``rest_normals (n, 3)`` the rest mesh;
    ``normals_mode`` 0 for positions only, 1 to move normals by ``A``, 2 by ``sign(det A) cof(A)``;
    writes ``positions (n, 3)`` and, unless ``normals_mode`` is 0, ``normals (n, 3)``, normalized
    (a zero one becomes ``(0, 1, 0)``, as :func:`skinlab.core._kernels.unit_rows` makes it).
    """
    n, k = weights.shape
    for v in range(n):
        a00 = a01 = a02 = a03 = a10 = a11 = a12 = a13 = a20 = a21 = a22 = a23 = 0.0
        for i in range(k):
            w, m = weights[v, i], affine[indices[v, i]]
            a00 += w * m[0, 0]
            a01 += w * m[0, 1]
            a02 += w * m[0, 2]
            a03 += w * m[0, 3]
            a10 += w * m[1, 0]
            a11 += w * m[1, 1]
            a12 += w * m[1, 2]
            a13 += w * m[1, 3]
            a20 += w * m[2, 0]
            a21 += w * m[2, 1]
            a22 += w * m[2, 2]
            a23 += w * m[2, 3]
        x, y, z = rest[v, 0], rest[v, 1], rest[v, 2]
        positions[v, 0] = a00 * x + a01 * y + a02 * z + a03
        positions[v, 1] = a10 * x + a11 * y + a12 * z + a13
        positions[v, 2] = a20 * x + a21 * y + a22 * z + a23
        if normals_mode == 0:
            continue
        if normals_mode == 2:  # the rows of cof(A) are cross products of A's rows; det A = a0 . (a1 x a2)
            c00, c01, c02 = a11 * a22 - a12 * a21, a12 * a20 - a10 * a22, a10 * a21 - a11 * a20
            c10, c11, c12 = a21 * a02 - a22 * a01, a22 * a00 - a20 * a02, a20 * a01 - a21 * a00
            c20, c21, c22 = a01 * a12 - a02 * a11, a02 * a10 - a00 * a12, a00 * a11 - a01 * a10
            if a00 * c00 + a01 * c01 + a02 * c02 < 0.0:
                c00, c01, c02, c10, c11, c12, c20, c21, c22 = -c00, -c01, -c02, -c10, -c11, -c12, -c20, -c21, -c22
            a00, a01, a02, a10, a11, a12, a20, a21, a22 = c00, c01, c02, c10, c11, c12, c20, c21, c22
        x, y, z = rest_normals[v, 0], rest_normals[v, 1], rest_normals[v, 2]
        nx, ny, nz = a00 * x + a01 * y + a02 * z, a10 * x + a11 * y + a12 * z, a20 * x + a21 * y + a22 * z
        length = (nx * nx + ny * ny + nz * nz) ** 0.5
        if length < 1e-300:
            nx, ny, nz, length = 0.0, 1.0, 0.0, 1.0
        normals[v, 0], normals[v, 1], normals[v, 2] = nx / length, ny / length, nz / length


@compiled
def unit_rows(q, out):
    """``out = q / |q|`` row by row for ``q (m, 4)``, the squares summed in order as
    :func:`skinlab.core.quaternion.normalize` sums them (the same numbers); ``False``, ``out`` unfinished,
    at the first row that is not finite or whose squared norm is outside ``(1e-300, 1e300)``."""
    for r in range(q.shape[0]):
        squares = q[r, 0] * q[r, 0] + q[r, 1] * q[r, 1] + q[r, 2] * q[r, 2] + q[r, 3] * q[r, 3]
        if not 1e-300 < squares < 1e300:  # also NaN
            return False
        norm = squares**0.5
        for i in range(4):
            out[r, i] = q[r, i] / norm
    return True


@compiled
def rigid_walk(rotations, above, vectors, frames, root, joints, orientations, heads, tails):
    """Forward kinematics of rigid joints, bone after bone (parents first), as
    :func:`skinlab.core._kinematics.walk` computes it for all bones at once.

    ``rotations (n, 4)`` unit, w-first, relative to the parents; ``above (n,)`` each bone's parent
    (``n`` for the root); ``vectors (2n, 3)`` each head's step in its parent's joint frame, then each
    tail's from its head in its own; ``frames (n, 4)`` the frame rotations, or shape (0, 4) for none;
    ``root (3,)``. Writes ``joints``, ``orientations`` (unless there are no frames: then the caller
    uses ``joints``), ``heads`` and ``tails``.
    """
    n = rotations.shape[0]
    for b in range(n):
        w, x, y, z = rotations[b, 0], rotations[b, 1], rotations[b, 2], rotations[b, 3]
        p = above[b]
        if p < n:  # the parent's joint times this bone's rotation (the Hamilton product)
            pw, px, py, pz = joints[p, 0], joints[p, 1], joints[p, 2], joints[p, 3]
            w, x, y, z = (
                pw * w - px * x - py * y - pz * z,
                pw * x + px * w + py * z - pz * y,
                pw * y - px * z + py * w + pz * x,
                pw * z + px * y - py * x + pz * w,
            )
            head = heads[p] + rotated(joints[p], vectors[b])
            heads[b, 0], heads[b, 1], heads[b, 2] = head[0], head[1], head[2]
        else:
            heads[b, 0], heads[b, 1], heads[b, 2] = root[0], root[1], root[2]
        joints[b, 0], joints[b, 1], joints[b, 2], joints[b, 3] = w, x, y, z
        tail = heads[b] + rotated(joints[b], vectors[n + b])
        tails[b, 0], tails[b, 1], tails[b, 2] = tail[0], tail[1], tail[2]
        if frames.shape[0]:  # the bone's orientation: its joint times its frame, normalized
            fw, fx, fy, fz = frames[b, 0], frames[b, 1], frames[b, 2], frames[b, 3]
            ow, ox, oy, oz = (
                w * fw - x * fx - y * fy - z * fz,
                w * fx + x * fw + y * fz - z * fy,
                w * fy - x * fz + y * fw + z * fx,
                w * fz + x * fy - y * fx + z * fw,
            )
            norm = (ow * ow + ox * ox + oy * oy + oz * oz) ** 0.5
            orientations[b, 0], orientations[b, 1] = ow / norm, ox / norm
            orientations[b, 2], orientations[b, 3] = oy / norm, oz / norm


@compiled
def rotated(q, v):
    """``v`` turned by the unit quaternion ``q``: ``R(q) v`` (the matrix of :func:`skinlab.core._kernels.to_matrix`)."""
    s, x, y, z = q[0], q[1], q[2], q[3]
    out = np.empty(3)
    out[0] = (1 - 2 * (y * y + z * z)) * v[0] + 2 * (x * y - s * z) * v[1] + 2 * (x * z + s * y) * v[2]
    out[1] = 2 * (x * y + s * z) * v[0] + (1 - 2 * (x * x + z * z)) * v[1] + 2 * (y * z - s * x) * v[2]
    out[2] = 2 * (x * z - s * y) * v[0] + 2 * (y * z + s * x) * v[1] + (1 - 2 * (x * x + y * y)) * v[2]
    return out
