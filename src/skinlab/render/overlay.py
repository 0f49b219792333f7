"""World-space overlay geometry: bones (octahedra or lines), joint spheres and axes.

The overlay is drawn as instances of a few unit meshes (:data:`UNIT_MESHES`: a sphere, an
octahedral bone and its edges, a segment, three axes), uploaded once to the GPU. Per frame the
caller's thread builds, in numpy, one small array of instances per unit mesh (an
:class:`Overlay`): per instance an offset, a rotation quaternion, a uniform scale and an RGBA
colour (:data:`INSTANCE_FLOATS` floats). ``overlay.vert`` places every vertex of the unit mesh
at ``offset + rotate(scale * position, rotation)``, rotates its normal and multiplies its
colour by the instance's; :func:`instance_vertices` is the same in numpy (the reference the
tests compare the GPU with).

A unit mesh's vertices are arrays of shape ``(k, 10)``: per vertex the position (3), normal
(3) and RGBA colour (4). Triangles are lit, lines are not (their normals are zero).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.skeleton import Pose

__all__ = [
    "AXIS_COLORS",
    "INSTANCE_FLOATS",
    "UNIT_MESHES",
    "Overlay",
    "bone_overlay",
    "instance_vertices",
    "joint_spheres",
    "world_axes",
]

AXIS_COLORS = np.array([[0.86, 0.20, 0.18], [0.22, 0.66, 0.26], [0.20, 0.40, 0.86]])
"""X, Y, Z axis colours (red, green, blue; sRGB in 0..1, shape (3, 3))."""

INSTANCE_FLOATS = 12
"""Floats per instance: offset (3), rotation quaternion (s, x, y, z) (4), scale (1), RGBA (4)."""

_JOINT_COLOR = np.array([0.26, 0.27, 0.31])
_EDGE_COLOR = np.array([0.12, 0.13, 0.16])
_WHITE = np.ones(4)
_IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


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


def _vertices(positions: np.ndarray, normals: np.ndarray | None = None, colors: np.ndarray | None = None) -> np.ndarray:
    """A unit mesh's vertex array (k, 10), read-only: zero normals and white unless given."""
    k = len(positions)
    normals = np.zeros((k, 3)) if normals is None else normals
    colors = np.tile(_WHITE, (k, 1)) if colors is None else colors
    vertices = np.concatenate([positions, normals, colors], axis=1)
    vertices.flags.writeable = False
    return vertices


_OCTAHEDRON_FACES, _OCTAHEDRON_EDGES = _octahedron()
_SPHERE = _icosphere(1)
_AXES = np.stack([np.zeros((3, 3)), np.eye(3)], axis=1).reshape(-1, 3)

UNIT_MESHES = {
    "sphere": (_vertices(_SPHERE, _SPHERE), False),
    "octahedron": (_vertices(_OCTAHEDRON_FACES[:, :3], _OCTAHEDRON_FACES[:, 3:]), False),
    "octahedron_edges": (_vertices(_OCTAHEDRON_EDGES), True),
    "segment": (_vertices(np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])), True),
    "axes": (
        _vertices(_AXES, colors=np.concatenate([np.repeat(AXIS_COLORS, 2, axis=0), np.ones((6, 1))], axis=1)),
        True,
    ),
}
"""The overlay's unit meshes: name -> (vertices (k, 10), True for lines (in pairs) or False for
triangles). A unit sphere (normals = positions); a bone of length 1 along +Y (head at 0, tail at
(0, 1, 0)) as an octahedron, its edges, or a segment; the X, Y, Z axes of length 1 in their
colours. All others are white: their instances give the colour."""


@dataclass(frozen=True)
class Overlay:
    """The overlay of one frame: instances of :data:`UNIT_MESHES`, in drawing order.

    Attributes
    ----------
    triangles, lines : tuple of (str, numpy.ndarray)
        Pairs of a unit mesh's name and its instances, shape (n, :data:`INSTANCE_FLOATS`),
        float32: offset, rotation (unit quaternion), scale, RGBA. The triangles are drawn
        first and lit, the lines after them, blended.
    """

    triangles: tuple = ()
    lines: tuple = ()

    def __add__(self, other: Overlay) -> Overlay:
        return Overlay(self.triangles + other.triangles, self.lines + other.lines)


def _instances(offsets, rotations, scales, colors, alpha: float = 1.0) -> np.ndarray:
    """Instance rows (n, INSTANCE_FLOATS), float32; ``colors`` RGB (n, 3) or one RGB (3,)."""
    n = len(offsets)
    rgba = np.concatenate([np.broadcast_to(colors, (n, 3)), np.full((n, 1), alpha)], axis=1)
    rows = np.concatenate([offsets, np.broadcast_to(rotations, (n, 4)), np.reshape(scales, (n, 1)), rgba], axis=1)
    return rows.astype(np.float32)


def instance_vertices(name: str, instances: np.ndarray) -> np.ndarray:
    """The vertices of instances of a unit mesh, in numpy: what ``overlay.vert`` computes.

    Parameters
    ----------
    name : str
        A key of :data:`UNIT_MESHES`.
    instances : numpy.ndarray, shape (n, INSTANCE_FLOATS)
        Offset, rotation (unit quaternion), scale, RGBA per instance.

    Returns
    -------
    numpy.ndarray, shape (n * k, 10), float64
        Position ``offset + rotate(scale * p, rotation)``, normal ``rotate(normal, rotation)``
        and colour (the vertex's times the instance's), instance after instance.
    """
    vertices, _ = UNIT_MESHES[name]
    rows = np.asarray(instances, dtype=np.float64)
    n, k = len(rows), len(vertices)
    q = np.repeat(rows[:, None, 3:7], k, axis=1)
    positions = rows[:, None, 0:3] + quat.rotate(rows[:, 7, None, None] * vertices[None, :, 0:3], q)
    normals = quat.rotate(np.broadcast_to(vertices[None, :, 3:6], (n, k, 3)), q)
    colors = vertices[None, :, 6:10] * rows[:, None, 8:12]
    return np.concatenate([positions, normals, colors], axis=2).reshape(n * k, 10)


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


def bone_overlay(pose: Pose, colors: np.ndarray, style: str, axes: bool) -> Overlay:
    """The overlay of a pose's bones.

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
        Also every bone's local axes at its head, 0.3 of its length long (X red, Y green,
        Z blue).

    Returns
    -------
    Overlay
        Triangles: the joint spheres, then the octahedra; lines: the octahedra's edges or the
        segments, then the axes.
    """
    keep = pose.lengths > 1e-12
    heads, tails, lengths = pose.heads[keep], pose.tails[keep], pose.lengths[keep]
    if not len(lengths):
        return Overlay()
    q, colors = quat.normalize(pose.orientations[keep]), colors[keep]
    centres, radii = joint_spheres(heads, tails, lengths)
    triangles = [("sphere", _instances(centres, _IDENTITY, radii, _JOINT_COLOR))]
    bones = _instances(heads, q, lengths, colors)
    if style == "octahedral":
        triangles.append(("octahedron", bones))
        lines = [("octahedron_edges", _instances(heads, q, lengths, _EDGE_COLOR, 0.8))]
    else:
        lines = [("segment", bones)]
    if axes:
        lines.append(("axes", _instances(heads, q, 0.3 * lengths, np.ones(3))))
    return Overlay(tuple(triangles), tuple(lines))


def world_axes(length: float) -> Overlay:
    """The world X, Y, Z axes from the origin (red X, green Y, blue Z).

    Parameters
    ----------
    length : float
        Length of each axis.

    Returns
    -------
    Overlay
        One instance of the ``"axes"`` unit mesh.
    """
    return Overlay(lines=(("axes", _instances(np.zeros((1, 3)), _IDENTITY, [length], np.ones(3))),))
