"""World-space overlay geometry: bones (octahedra or lines), joint spheres and axes.

Everything here is numpy on the caller's thread; the GL thread only uploads the result. An
overlay is a pair ``(triangles, lines)`` of vertex arrays, shape ``(k, 10)`` and ``(l, 10)``,
float64: per vertex the position (3), normal (3) and RGBA colour (4). Triangles are lit, lines
are not (their normals are zero).
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.skeleton import Pose

__all__ = ["AXIS_COLORS", "bone_overlay", "joint_spheres", "world_axes"]

AXIS_COLORS = np.array([[0.86, 0.20, 0.18], [0.22, 0.66, 0.26], [0.20, 0.40, 0.86]])
"""X, Y, Z axis colours (red, green, blue; sRGB in 0..1, shape (3, 3))."""

_JOINT_COLOR = np.array([0.26, 0.27, 0.31])
_EDGE_COLOR = np.array([0.12, 0.13, 0.16])
_EMPTY = np.zeros((0, 10))


def _octahedron() -> tuple[np.ndarray, np.ndarray]:
    """A bone of length 1 along +Y: head at 0, tail at (0, 1, 0); flat triangles and edges."""
    w, h = 0.1, 0.1
    ring = np.array([[w, h, 0.0], [0.0, h, -w], [-w, h, 0.0], [0.0, h, w]])
    head, tail = np.zeros(3), np.array([0.0, 1.0, 0.0])
    faces = []
    for i in range(4):
        a, b = ring[i], ring[(i + 1) % 4]
        faces += [(head, b, a), (tail, a, b)]
    triangles = np.array(faces)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    centre = np.array([0.0, 0.3, 0.0])
    outward = np.sum(normals * (triangles.mean(axis=1) - centre), axis=1) < 0
    normals[outward] *= -1
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    edges = [(head, r) for r in ring] + [(tail, r) for r in ring] + [(ring[i], ring[(i + 1) % 4]) for i in range(4)]
    return (
        np.concatenate([triangles.reshape(-1, 3), np.repeat(normals, 3, axis=0)], axis=1),
        np.array(edges).reshape(-1, 3),
    )


def _icosphere(subdivisions: int = 1) -> np.ndarray:
    """Unit sphere as flat-listed triangle corners, shape (k, 3) (also its normals)."""
    t = (1.0 + math.sqrt(5.0)) / 2.0
    vertices = [
        np.array(v, dtype=float)
        for v in [
            (-1, t, 0),
            (1, t, 0),
            (-1, -t, 0),
            (1, -t, 0),
            (0, -1, t),
            (0, 1, t),
            (0, -1, -t),
            (0, 1, -t),
            (t, 0, -1),
            (t, 0, 1),
            (-t, 0, -1),
            (-t, 0, 1),
        ]
    ]
    faces = [
        (0, 11, 5),
        (0, 5, 1),
        (0, 1, 7),
        (0, 7, 10),
        (0, 10, 11),
        (1, 5, 9),
        (5, 11, 4),
        (11, 10, 2),
        (10, 7, 6),
        (7, 1, 8),
        (3, 9, 4),
        (3, 4, 2),
        (3, 2, 6),
        (3, 6, 8),
        (3, 8, 9),
        (4, 9, 5),
        (2, 4, 11),
        (6, 2, 10),
        (8, 6, 7),
        (9, 8, 1),
    ]
    triangles = np.array([[vertices[i] for i in f] for f in faces])
    for _ in range(subdivisions):
        a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
        ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
        triangles = np.concatenate([np.stack(f, axis=1) for f in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))])
    corners = triangles.reshape(-1, 3)
    return corners / np.linalg.norm(corners, axis=1, keepdims=True)


_OCTAHEDRON_TRIANGLES, _OCTAHEDRON_EDGES = _octahedron()
_SPHERE = _icosphere(1)


def _rgba(colors: np.ndarray, count: int, alpha: float = 1.0) -> np.ndarray:
    """Repeat per-item colours ``(b, 3)`` for ``count`` vertices each: (b * count, 4)."""
    rgba = np.concatenate([colors, np.full((len(colors), 1), alpha)], axis=1)
    return np.repeat(rgba, count, axis=0)


def joint_spheres(heads: np.ndarray, tails: np.ndarray, lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The joint markers of a pose: one sphere per joint, the largest of the concentric ones.

    Every bone gets a sphere of radius ``0.07 * length`` at its head and ``0.05 * length`` at
    its tail. Where a child's head meets its parent's tail the two spheres are concentric, so
    only the larger one can show: the others are dropped (a chain of b bones draws b + 1
    spheres, not 2b).

    Parameters
    ----------
    heads, tails : numpy.ndarray, shape (b, 3)
        World positions of the bones' ends.
    lengths : numpy.ndarray, shape (b,)
        The bones' lengths.

    Returns
    -------
    centres : numpy.ndarray, shape (j, 3)
        One per distinct joint position.
    radii : numpy.ndarray, shape (j,)
    """
    centres = np.concatenate([heads, tails])
    radius = np.concatenate([0.07 * lengths, 0.05 * lengths])
    scale = max(float(np.max(np.abs(centres))), 1.0)
    keys = np.round(centres / (1e-9 * scale)).astype(np.int64)
    _, first, group = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    largest = np.zeros(len(first))
    np.maximum.at(largest, group.reshape(-1), radius)
    return centres[first], largest


def _spheres(centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    corners = centres[:, None, :] + radii[:, None, None] * _SPHERE[None]
    normals = np.broadcast_to(_SPHERE, corners.shape)
    colors = _rgba(np.tile(_JOINT_COLOR, (len(centres), 1)), len(_SPHERE))
    return np.concatenate([corners.reshape(-1, 3), normals.reshape(-1, 3), colors], axis=1)


def _octahedra(heads, q, lengths, colors) -> tuple[np.ndarray, np.ndarray]:
    """Octahedral bones: their faces (triangles) and dark edges (lines)."""
    b, k, e = len(lengths), len(_OCTAHEDRON_TRIANGLES), len(_OCTAHEDRON_EDGES)
    local = _OCTAHEDRON_TRIANGLES[None, :, :3] * lengths[:, None, None]
    qs = np.repeat(q[:, None, :], k, axis=1)
    points = heads[:, None, :] + quat.rotate(local, qs)
    normals = quat.rotate(np.broadcast_to(_OCTAHEDRON_TRIANGLES[None, :, 3:], local.shape), qs)
    faces = np.concatenate([points.reshape(-1, 3), normals.reshape(-1, 3), _rgba(colors, k)], axis=1)
    ends = heads[:, None, :] + quat.rotate(
        _OCTAHEDRON_EDGES[None] * lengths[:, None, None], np.repeat(q[:, None, :], e, axis=1)
    )
    edge_colors = _rgba(np.tile(_EDGE_COLOR, (b, 1)), e, 0.8)
    edges = np.concatenate([ends.reshape(-1, 3), np.zeros((b * e, 3)), edge_colors], axis=1)
    return faces, edges


def _segments(heads, tails, colors) -> np.ndarray:
    points = np.stack([heads, tails], axis=1).reshape(-1, 3)
    return np.concatenate([points, np.zeros((len(points), 3)), _rgba(colors, 2)], axis=1)


def _bone_axes(heads, q, lengths) -> np.ndarray:
    """Every bone's local X, Y, Z axes at its head, 0.3 of its length long."""
    b = len(lengths)
    local = np.eye(3)[None] * (0.3 * lengths)[:, None, None]
    ends = heads[:, None, :] + quat.rotate(local, np.repeat(q[:, None, :], 3, axis=1))
    starts = np.repeat(heads[:, None, :], 3, axis=1)
    points = np.stack([starts, ends], axis=2).reshape(-1, 3)
    return np.concatenate([points, np.zeros((len(points), 3)), _rgba(np.tile(AXIS_COLORS, (b, 1)), 2)], axis=1)


def bone_overlay(pose: Pose, colors: np.ndarray, style: str, axes: bool) -> tuple[np.ndarray, np.ndarray]:
    """The overlay geometry of a pose's bones.

    Parameters
    ----------
    pose : Pose
        ``b`` bones; bones of zero length are left out.
    colors : numpy.ndarray, shape (b, 3)
        Each bone's colour, sRGB in 0..1.
    style : {"octahedral", "lines"}
        Bones as octahedra (with dark edges) or as line segments head to tail; both with
        :func:`joint_spheres`.
    axes : bool
        Also every bone's local axes at its head (X red, Y green, Z blue).

    Returns
    -------
    triangles : numpy.ndarray, shape (k, 10), float64
    lines : numpy.ndarray, shape (l, 10), float64
        Vertices: position (3), normal (3), RGBA (4); ``lines`` in pairs.
    """
    keep = pose.lengths > 1e-12
    heads, tails, q = pose.heads[keep], pose.tails[keep], pose.orientations[keep]
    lengths, colors = pose.lengths[keep], colors[keep]
    if not len(lengths):
        return _EMPTY, _EMPTY
    triangles = [_spheres(*joint_spheres(heads, tails, lengths))]
    lines = []
    if style == "octahedral":
        faces, edges = _octahedra(heads, q, lengths, colors)
        triangles.append(faces)
        lines.append(edges)
    else:
        lines.append(_segments(heads, tails, colors))
    if axes:
        lines.append(_bone_axes(heads, q, lengths))
    return np.concatenate(triangles), np.concatenate(lines)


def world_axes(length: float) -> np.ndarray:
    """The world X, Y, Z axes from the origin, as overlay lines.

    Parameters
    ----------
    length : float
        Length of each axis.

    Returns
    -------
    numpy.ndarray, shape (6, 10), float64
        Three segments (red X, green Y, blue Z): position, zero normal, RGBA.
    """
    ends = np.eye(3) * length
    segments = np.stack([np.zeros((3, 3)), ends], axis=1).reshape(-1, 3)
    return np.concatenate([segments, np.zeros((6, 3)), _rgba(AXIS_COLORS, 2)], axis=1)
