"""Notebook 04's planar pictures of the weights: a stick figure and a strip of triangles, the
nearest bones of one vertex and the influence zones of every point (thesis figure 7), and the
falloff exponent across a joint.

Figures ``influence_zones`` and ``falloff_exponents``; the planar test skeletons
:func:`upper_body_2d` and :func:`strip_2d`; :func:`influence_rgb` and :func:`draw_bones`, which
notebook 05's figures draw with too. Part of :mod:`skinlab.course.binding_weights`, which
re-exports its public names.
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.binding import point_segment_distance, weights_from_distances
from skinlab.core.mesh import Mesh
from skinlab.core.skeleton import Pose, Skeleton
from skinlab.course._style import PALETTE, figure, new_figure
from skinlab.render.colors import bone_colors

_Z = np.array([0.0, 0.0, 1.0])


def upper_body_2d() -> Skeleton:
    """A planar stick figure of 6 bones in the x-y plane (spine, neck, two arms of two bones).

    Returns
    -------
    Skeleton
        ``spine`` (root, from the origin up), ``neck``, ``upper_arm_l``, ``forearm_l``,
        ``upper_arm_r``, ``forearm_r``; the arms start at the spine's tail.
    """
    skeleton = Skeleton()
    z = lambda degrees: quat.from_axis_angle(_Z, math.radians(degrees))  # noqa: E731
    skeleton.add_bone("spine", length=1.0)
    skeleton.add_bone("neck", "spine", 0.45)
    skeleton.add_bone("upper_arm_l", "spine", 0.75, z(-110.0))
    skeleton.add_bone("forearm_l", "upper_arm_l", 0.7, z(25.0))
    skeleton.add_bone("upper_arm_r", "spine", 0.75, z(110.0))
    skeleton.add_bone("forearm_r", "upper_arm_r", 0.7, z(-25.0))
    return skeleton


def strip_2d(n_bones: int = 4, length: float = 1.0, width: float = 0.5, columns_per_bone: int = 8, rows: int = 5):
    """A flat strip of triangles along +X around a chain of bones (for bending experiments).

    Parameters
    ----------
    n_bones : int
        Bones in the chain ``b0 -> b1 -> ...``, all along +X.
    length : float
        Length of each bone.
    width : float
        Width of the strip (in y).
    columns_per_bone, rows : int
        Grid resolution: vertex columns per bone and vertex rows across the strip.

    Returns
    -------
    mesh : Mesh
        In the plane z = 0, normals +Z.
    skeleton : Skeleton
        The chain; the root starts at the origin and points along +X.
    """
    skeleton = Skeleton()
    parent = None
    for i in range(n_bones):
        rotation = quat.from_axis_angle(_Z, -math.pi / 2) if parent is None else None
        skeleton.add_bone(f"b{i}", parent, length, rotation)
        parent = f"b{i}"
    xs = np.linspace(0.0, n_bones * length, n_bones * columns_per_bone + 1)
    ys = np.linspace(-width / 2, width / 2, rows)
    grid_x, grid_y = np.meshgrid(xs, ys, indexing="ij")
    positions = np.stack([grid_x.ravel(), grid_y.ravel(), np.zeros(grid_x.size)], axis=1)
    index = np.arange(grid_x.size).reshape(grid_x.shape)
    a, b = index[:-1, :-1].ravel(), index[1:, :-1].ravel()
    c, d = index[1:, 1:].ravel(), index[:-1, 1:].ravel()
    triangles = np.concatenate([np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)])
    return Mesh(positions, triangles, np.tile(_Z, (len(positions), 1))), skeleton


def influence_rgb(bone_indices: np.ndarray, weights: np.ndarray, n_bones: int) -> np.ndarray:
    """Colour of each vertex, shape (n, 3): its bones' colours (:func:`bone_colors`) blended by weight.

    ``bone_indices`` and ``weights`` have shape (n, k), as :meth:`Binding.padded` gives them.
    """
    palette = bone_colors(n_bones)
    return np.einsum("nk,nkc->nc", weights, palette[bone_indices])


def draw_bones(ax, pose: Pose, colors) -> None:
    """Draw a planar pose's bones as outlined segments in ``colors`` (one per bone), heads as dots."""
    for i, name in enumerate(pose.names):
        head, tail = pose.heads[i, :2], pose.tails[i, :2]
        ax.plot(*np.stack([head, tail]).T, color="black", lw=4.5, solid_capstyle="round", zorder=4)
        ax.plot(*np.stack([head, tail]).T, color=colors[i], lw=3.0, solid_capstyle="round", zorder=5, label=name)
        ax.plot(*head, "o", color="black", ms=4, zorder=6)


@figure(
    "influence_zones",
    "Nearest bones k1..k4 of a vertex at distances d1..d4 (left) and the influence zones they give every point (right)",
    thesis_figure=7,
)
def influence_zones(exponent: float = 2.0, bones_per_vertex: int = 4, point=(0.3, 0.6), resolution: int = 220):
    """Thesis figure 7: a point's nearest bones and the influence zones of a planar skeleton.

    Parameters
    ----------
    exponent : float
        Falloff: weight ``∝ 1 / d**exponent``.
    bones_per_vertex : int
        ``k``, the nearest bones that share a point (1 to 4).
    point : tuple of 2 float
        The vertex whose distances are drawn on the left.
    resolution : int
        Grid points along x of the zone image.

    Returns
    -------
    matplotlib.figure.Figure
    """
    skeleton = upper_body_2d()
    pose = skeleton.forward_kinematics()
    colors = bone_colors(pose.n_bones)
    fig, (left, right) = new_figure(1, 2, width=10.0, height=4.6)
    _draw_nearest_bones(left, pose, colors, np.array([point[0], point[1], 0.0]), exponent, bones_per_vertex)
    lo, hi, rgb = _influence_zone_image(pose, exponent, int(bones_per_vertex), int(resolution))
    for ax in (left, right):
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.grid(False)
    right.imshow(rgb, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), interpolation="bilinear")
    draw_bones(right, pose, colors)
    right.set_title(
        f"influence zones: colours blended by the weights (k = {int(bones_per_vertex)}),\n"
        "dark lines: where the nearest bone changes",
        fontsize=9,
    )
    return fig


def _draw_nearest_bones(ax, pose, colors, p: np.ndarray, exponent: float, bones_per_vertex) -> None:
    """The left panel of :func:`influence_zones`: vertex ``p`` (shape (3,)), the distances
    d1..dk to its k nearest bones k1..kk, dashed to the closest point of each, and their weights."""
    distances = point_segment_distance(p[None], pose.heads, pose.tails)[0]
    order = np.argsort(distances)[: max(1, min(int(bones_per_vertex), pose.n_bones))]
    _, weights = weights_from_distances(distances[None], len(order), exponent)
    lines = []
    for rank, bone in enumerate(order, start=1):
        _draw_distance(ax, p, pose.heads[bone], pose.tails[bone], f"d{rank}", colors[bone])
        lines.append(f"k{rank} {pose.names[bone]}: d{rank} {distances[bone]:.2f}, w{rank} {weights[0, rank - 1]:.2f}")
    draw_bones(ax, pose, colors)
    ax.figure.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncol=pose.n_bones, fontsize=8)
    ax.plot(*p[:2], "o", color=PALETTE["highlight"], ms=8, zorder=8)
    ax.annotate(
        "vertex",
        p[:2],
        xytext=(8, -6),
        textcoords="offset points",
        ha="left",
        va="top",
        color=PALETTE["highlight"],
    )
    ax.text(
        0.02,
        0.98,
        "\n".join(lines),
        transform=ax.transAxes,
        fontsize=8,
        va="top",
        ha="left",
        bbox={"fc": "white", "ec": "0.8", "alpha": 0.9},
    )
    ax.set_title(f"the {len(order)} nearest bones, w ∝ 1/d^{exponent:g}")


def _draw_distance(ax, p: np.ndarray, head: np.ndarray, tail: np.ndarray, label: str, color) -> None:
    """A dashed line from ``p`` to the closest point of the bone ``head``-``tail``, labelled beside its middle."""
    axis = tail - head
    s = np.clip((p - head) @ axis / (axis @ axis), 0.0, 1.0)
    closest = head + s * axis
    ax.plot([p[0], closest[0]], [p[1], closest[1]], ls="--", lw=1.4, color=color, zorder=3)
    middle = 0.5 * (p + closest)[:2]
    direction = (closest - p)[:2] / max(float(np.linalg.norm((closest - p)[:2])), 1e-12)
    normal = 9.0 * np.array([-direction[1], direction[0]])
    ax.annotate(
        label,
        middle,
        xytext=tuple(normal),
        textcoords="offset points",
        color="black",
        fontsize=9,
        ha="center",
        va="center",
    )


def _influence_zone_image(pose, exponent: float, bones_per_vertex: int, nx: int):
    """The right panel's image of :func:`influence_zones`: every grid point coloured by its
    weights, darkened where the nearest bone changes.

    Returns
    -------
    lo, hi : numpy.ndarray, shape (2,)
        Corners (x, y) of the grid, 0.35 beyond the bones.
    rgb : numpy.ndarray, shape (ny, nx, 3)
    """
    lo = np.minimum(pose.heads.min(axis=0), pose.tails.min(axis=0))[:2] - 0.35
    hi = np.maximum(pose.heads.max(axis=0), pose.tails.max(axis=0))[:2] + 0.35
    ny = max(2, int(round(nx * (hi[1] - lo[1]) / (hi[0] - lo[0]))))
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], nx), np.linspace(lo[1], hi[1], ny))
    grid = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
    d = point_segment_distance(grid, pose.heads, pose.tails)
    indices, w = weights_from_distances(d, bones_per_vertex, exponent)
    rgb = influence_rgb(indices, w, pose.n_bones).reshape(ny, nx, 3)
    dominant = indices[:, 0].reshape(ny, nx)
    border = np.zeros_like(dominant, dtype=bool)
    border[1:, :] |= dominant[1:, :] != dominant[:-1, :]
    border[:, 1:] |= dominant[:, 1:] != dominant[:, :-1]
    rgb[border] *= 0.35
    return lo, hi, rgb


@figure(
    "falloff_exponents",
    "Weight of the first bone along a line across the joint of two "
    "bones, for falloff exponents 0.5, 1, 2 (the thesis's three) and 4",
)
def falloff_exponents(exponents=(0.5, 1.0, 2.0, 4.0), offset: float = 0.25):
    """A bone's weight across a joint for several falloff exponents.

    Two bones of length 1 lie along the x axis, the joint at x = 1; the points sit at height
    ``offset`` above them.

    Parameters
    ----------
    exponents : sequence of float
    offset : float
        Distance of the line of points from the bones.

    Returns
    -------
    matplotlib.figure.Figure
    """
    mesh, skeleton = strip_2d(n_bones=2)
    pose = skeleton.forward_kinematics()
    x = np.linspace(0.0, 2.0, 401)
    points = np.stack([x, np.full_like(x, offset), np.zeros_like(x)], axis=1)
    d = point_segment_distance(points, pose.heads, pose.tails)
    fig, ax = new_figure(width=6.4, height=3.8)
    for exponent in exponents:
        indices, weights = weights_from_distances(d, 2, float(exponent))
        first = np.sum(np.where(indices == 0, weights, 0.0), axis=1)
        ax.plot(x, first, label=f"exponent {float(exponent):g}")
    ax.axvline(1.0, color=PALETTE["muted"], ls=":", lw=1)
    ax.text(1.02, 0.95, "joint", color=PALETTE["muted"])
    ax.set_xlabel(f"x along the bones (points {offset:g} above them)")
    ax.set_ylabel("weight of bone b0")
    ax.set_ylim(-0.03, 1.03)
    ax.legend(loc="upper right")
    return fig
