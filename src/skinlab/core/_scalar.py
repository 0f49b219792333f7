"""3-vectors and w-first quaternions as tuples of Python floats, for short sequential loops.

On chains of a few bones numpy's per-call cost dominates, so these helpers are some ten times
faster than :mod:`skinlab.core.quaternion` for one vector or one quaternion at a time; the
tests check them against it. Quaternions are ``(w, x, y, z)``.
"""

from __future__ import annotations

import math

TINY = 1e-12


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def add_scaled(a, b, s):
    """``a + s b``."""
    return (a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def qmul(p, q):
    """Hamilton product ``p q`` of two w-first quaternions."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    )


def qconj(q):
    return (q[0], -q[1], -q[2], -q[3])


def qnormalize(q):
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def qrotate(v, q):
    """Rotate ``v`` by the unit quaternion ``q``: ``v + 2 w (u x v) + 2 u x (u x v)``."""
    w, ux, uy, uz = q
    tx = 2.0 * (uy * v[2] - uz * v[1])
    ty = 2.0 * (uz * v[0] - ux * v[2])
    tz = 2.0 * (ux * v[1] - uy * v[0])
    return (
        v[0] + w * tx + uy * tz - uz * ty,
        v[1] + w * ty + uz * tx - ux * tz,
        v[2] + w * tz + ux * ty - uy * tx,
    )


def qaxis_angle(axis, angle):
    """Rotation by ``angle`` radians about the unit vector ``axis``."""
    s = math.sin(0.5 * angle)
    return (math.cos(0.5 * angle), s * axis[0], s * axis[1], s * axis[2])


def qbetween(a, b):
    """Shortest-arc unit quaternion turning direction ``a`` into direction ``b``; ``None`` if undefined.

    Undefined when either vector is (nearly) zero or they point in opposite directions, where
    no single shortest arc exists.
    """
    na, nb = norm(a), norm(b)
    if na < TINY or nb < TINY:
        return None
    c = cross(a, b)
    w = na * nb + dot(a, b)
    if w < 1e-12 * na * nb:
        return None
    n = math.sqrt(w * w + dot(c, c))
    return (w / n, c[0] / n, c[1] / n, c[2] / n)


def wrap(angle):
    """``angle`` in ``(-pi, pi]``."""
    return angle - 2.0 * math.pi * math.ceil((angle - math.pi) / (2.0 * math.pi))
