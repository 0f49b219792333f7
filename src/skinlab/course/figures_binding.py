"""Figures and experiments of binding (thesis section 3.2): figures 7 and 8, falloff, legs.

Registered in :data:`skinlab.figures.FIGURES`:

- ``influence_zones`` (thesis Fig. 7): a point's nearest bones at distances d1..d4, and the
  influence zones of a planar skeleton;
- ``falloff_exponents``: a bone's weight across a joint for the falloff exponents 0.5, 1, 2
  (the three the thesis tried) and 4;
- ``bones_per_vertex`` (thesis Fig. 8): a strip bent at a joint, skinned with 1, 2, 3 and 4
  bones per vertex;
- ``leg_crosstalk``: how many left-leg vertices the right leg moves, legs apart vs together.

The helpers :func:`close_legs`, :func:`leg_vertices` and :func:`cross_influence` are the
experiment behind the last figure (the left-calf/right-calf problem).
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.collections import PolyCollection

from skinlab.core import quaternion as quat
from skinlab.core.binding import Binding, bind, point_segment_distance, weights_from_distances
from skinlab.core.mesh import Mesh
from skinlab.core.posing import joint_rotation
from skinlab.core.skeleton import Pose, Skeleton
from skinlab.core.skinning import skin
from skinlab.course import figures
from skinlab.render.renderer import bone_colors

__all__ = [
    "upper_body_2d",
    "strip_2d",
    "influence_zones",
    "falloff_exponents",
    "bones_per_vertex",
    "folded_triangles",
    "close_legs",
    "leg_vertices",
    "cross_influence",
    "leg_crosstalk_data",
    "leg_crosstalk",
    "LEG_BONES",
]

_Z = np.array([0.0, 0.0, 1.0])

LEG_BONES = ("thigh", "shin", "foot", "toe")
"""The humanoid's leg bones, without the side suffix ``_l`` / ``_r``."""


# ------------------------------------------------------------------ test objects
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


def _influence_rgb(bone_indices: np.ndarray, weights: np.ndarray, n_bones: int) -> np.ndarray:
    palette = bone_colors(n_bones)
    return np.einsum("nk,nkc->nc", weights, palette[bone_indices])


def _draw_bones(ax, pose: Pose, colors) -> None:
    for i, name in enumerate(pose.names):
        head, tail = pose.heads[i, :2], pose.tails[i, :2]
        ax.plot(*np.stack([head, tail]).T, color="black", lw=4.5, solid_capstyle="round", zorder=4)
        ax.plot(*np.stack([head, tail]).T, color=colors[i], lw=3.0, solid_capstyle="round", zorder=5, label=name)
        ax.plot(*head, "o", color="black", ms=4, zorder=6)


# ------------------------------------------------------------------------ fig 7
@figures.register(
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
    fig, (left, right) = figures.new_figure(1, 2, width=10.0, height=4.6)
    p = np.array([point[0], point[1], 0.0])
    distances = point_segment_distance(p[None], pose.heads, pose.tails)[0]
    order = np.argsort(distances)[: max(1, min(int(bones_per_vertex), pose.n_bones))]
    _, weights = weights_from_distances(distances[None], len(order), exponent)
    axis = pose.tails - pose.heads
    lines = []
    for rank, bone in enumerate(order, start=1):
        s = np.clip((p - pose.heads[bone]) @ axis[bone] / (axis[bone] @ axis[bone]), 0.0, 1.0)
        closest = pose.heads[bone] + s * axis[bone]
        left.plot([p[0], closest[0]], [p[1], closest[1]], ls="--", lw=1.4, color=colors[bone], zorder=3)
        middle = 0.5 * (p + closest)[:2]
        direction = (closest - p)[:2] / max(float(np.linalg.norm((closest - p)[:2])), 1e-12)
        normal = 9.0 * np.array([-direction[1], direction[0]])
        left.annotate(
            f"d{rank}",
            middle,
            xytext=tuple(normal),
            textcoords="offset points",
            color="black",
            fontsize=9,
            ha="center",
            va="center",
        )
        lines.append(f"k{rank} {pose.names[bone]}: d{rank} {distances[bone]:.2f}, w{rank} {weights[0, rank - 1]:.2f}")
    _draw_bones(left, pose, colors)
    fig.legend(*left.get_legend_handles_labels(), loc="outside lower center", ncol=pose.n_bones, fontsize=8)
    left.plot(*p[:2], "o", color=figures.PALETTE["highlight"], ms=8, zorder=8)
    left.annotate(
        "vertex",
        p[:2],
        xytext=(8, -6),
        textcoords="offset points",
        ha="left",
        va="top",
        color=figures.PALETTE["highlight"],
    )
    left.text(
        0.02,
        0.98,
        "\n".join(lines),
        transform=left.transAxes,
        fontsize=8,
        va="top",
        ha="left",
        bbox={"fc": "white", "ec": "0.8", "alpha": 0.9},
    )
    left.set_title(f"the {len(order)} nearest bones, w ∝ 1/d^{exponent:g}")

    lo = np.minimum(pose.heads.min(axis=0), pose.tails.min(axis=0))[:2] - 0.35
    hi = np.maximum(pose.heads.max(axis=0), pose.tails.max(axis=0))[:2] + 0.35
    nx = int(resolution)
    ny = max(2, int(round(nx * (hi[1] - lo[1]) / (hi[0] - lo[0]))))
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], nx), np.linspace(lo[1], hi[1], ny))
    grid = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=1)
    d = point_segment_distance(grid, pose.heads, pose.tails)
    indices, w = weights_from_distances(d, int(bones_per_vertex), exponent)
    rgb = _influence_rgb(indices, w, pose.n_bones).reshape(ny, nx, 3)
    dominant = indices[:, 0].reshape(ny, nx)
    border = np.zeros_like(dominant, dtype=bool)
    border[1:, :] |= dominant[1:, :] != dominant[:-1, :]
    border[:, 1:] |= dominant[:, 1:] != dominant[:, :-1]
    rgb[border] *= 0.35
    for ax in (left, right):
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.grid(False)
    right.imshow(rgb, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), interpolation="bilinear")
    _draw_bones(right, pose, colors)
    right.set_title(
        f"influence zones: colours blended by the weights (k = {int(bones_per_vertex)}),\n"
        "dark lines: where the nearest bone changes",
        fontsize=9,
    )
    return fig


# --------------------------------------------------------------------- falloff
@figures.register(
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
    fig, ax = figures.new_figure(width=6.4, height=3.8)
    for exponent in exponents:
        indices, weights = weights_from_distances(d, 2, float(exponent))
        first = np.sum(np.where(indices == 0, weights, 0.0), axis=1)
        ax.plot(x, first, label=f"exponent {float(exponent):g}")
    ax.axvline(1.0, color=figures.PALETTE["muted"], ls=":", lw=1)
    ax.text(1.02, 0.95, "joint", color=figures.PALETTE["muted"])
    ax.set_xlabel(f"x along the bones (points {offset:g} above them)")
    ax.set_ylabel("weight of bone b0")
    ax.set_ylim(-0.03, 1.03)
    ax.legend(loc="upper right")
    return fig


# ------------------------------------------------------------------------ fig 8
def folded_triangles(positions, triangles) -> int:
    """Triangles of a planar mesh whose orientation flipped (pushed into one another).

    Parameters
    ----------
    positions : array_like, shape (n, 2) or (n, 3)
        Only x and y are used.
    triangles : array_like of int, shape (m, 3)

    Returns
    -------
    int
        Number of triangles with a non-positive signed area in the x-y plane.
    """
    p = np.asarray(positions, dtype=np.float64)[:, :2]
    t = np.asarray(triangles)
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    area = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    return int(np.count_nonzero(area <= 0))


@figures.register(
    "bones_per_vertex",
    "One, two, three and four bones per vertex at a joint bent by "
    "90 degrees: one bone tears and folds, more bones blend",
    thesis_figure=8,
)
def bones_per_vertex(angle: float = 90.0, exponent: float = 2.0, joint: str = "b1"):
    """Thesis figure 8: the same bend skinned with 1, 2, 3 and 4 bones per vertex.

    Parameters
    ----------
    angle : float
        Bend of ``joint`` in degrees (counter-clockwise).
    exponent : float
        Falloff exponent of the binding.
    joint : str
        Bone of :func:`strip_2d` that is bent relative to its parent.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per count, triangles coloured by the influence zones, with the number of
        folded (flipped) triangles and the largest edge stretch.
    """
    mesh, skeleton = strip_2d(n_bones=4, columns_per_bone=10, rows=6)
    posed = skeleton.copy()
    posed.set_rotation(joint, joint_rotation(skeleton.rotation(joint), bend_z=angle))
    pose = posed.forward_kinematics()
    colors = bone_colors(skeleton.n_bones)
    edges = np.concatenate([mesh.triangles[:, [0, 1]], mesh.triangles[:, [1, 2]], mesh.triangles[:, [2, 0]]])
    rest_length = np.linalg.norm(mesh.positions[edges[:, 0]] - mesh.positions[edges[:, 1]], axis=1)
    fig, axes = figures.new_figure(1, 4, width=12.0, height=3.9)
    for k, ax in zip((1, 2, 3, 4), axes):
        binding = bind(mesh, skeleton, bones_per_vertex=k, exponent=exponent)
        positions, _ = skin(binding, pose)
        rgb = _influence_rgb(binding.bone_indices, binding.weights, skeleton.n_bones)
        faces = positions[mesh.triangles][:, :, :2]
        collection = PolyCollection(
            faces, facecolors=rgb[mesh.triangles].mean(axis=1), edgecolors="0.15", linewidths=0.3, alpha=0.85
        )
        ax.add_collection(collection)
        _draw_bones(ax, pose, colors)
        stretch = np.linalg.norm(positions[edges[:, 0]] - positions[edges[:, 1]], axis=1) / rest_length
        ax.set_title(
            f"{k} bone{'s' if k > 1 else ''} per vertex\n"
            f"folded triangles: {folded_triangles(positions, mesh.triangles)}, "
            f"max stretch ×{stretch.max():.2f}",
            fontsize=9,
        )
        ax.set_aspect("equal")
        ax.set_axis_off()
        everything = np.concatenate([positions[:, :2], pose.tails[:, :2], pose.heads[:, :2]])
        ax.set_xlim(everything[:, 0].min() - 0.2, everything[:, 0].max() + 0.2)
        ax.set_ylim(everything[:, 1].min() - 0.2, everything[:, 1].max() + 0.2)
    return fig


# -------------------------------------------------------------- the legs problem
def close_legs(mesh: Mesh, skeleton: Skeleton, angle: float = 8.0, side_suffixes=("_l", "_r")):
    """A new rest pose of the humanoid with each thigh turned ``angle`` degrees towards the other.

    The mesh is skinned into that pose with a binding made in the original (legs apart) rest
    pose, so the result is the same character standing with its legs together: a rest pose
    the thesis advises against.

    Parameters
    ----------
    mesh : Mesh
        The humanoid in its original rest pose (:func:`skinlab.models.humanoid`).
    skeleton : Skeleton
        Its skeleton.
    angle : float
        Degrees each leg turns inwards about its thigh's local Z axis (forward).
    side_suffixes : tuple of 2 str
        Suffixes of the left (+X) and right (-X) side.

    Returns
    -------
    mesh : Mesh
        The mesh with legs together (same triangles, new positions and normals).
    skeleton : Skeleton
        The skeleton in that pose: bind this pair to see the problem.
    """
    left, right = side_suffixes
    posed = skeleton.copy()
    for suffix, sign in ((left, -1.0), (right, 1.0)):
        name = f"thigh{suffix}"
        posed.set_rotation(name, joint_rotation(skeleton.rotation(name), bend_z=sign * float(angle)))
    positions, normals = skin(bind(mesh, skeleton), posed.forward_kinematics())
    return Mesh(positions, mesh.triangles.copy(), normals), posed


def leg_vertices(binding: Binding, suffix: str = "_l") -> np.ndarray:
    """Vertices whose strongest bone is a leg bone of one side.

    Parameters
    ----------
    binding : Binding
        Of the humanoid (best the original, legs-apart binding).
    suffix : str
        ``"_l"`` or ``"_r"``.

    Returns
    -------
    numpy.ndarray of int, shape (m,)
        Vertex indices.
    """
    bones = [binding.bind_pose.index(f"{b}{suffix}") for b in LEG_BONES if f"{b}{suffix}" in binding.names]
    return np.flatnonzero(np.isin(binding.bone_indices[:, 0], bones))


def cross_influence(binding: Binding, vertices, bones, threshold: float = 0.01) -> int:
    """How many of ``vertices`` have a total weight above ``threshold`` on ``bones``.

    Parameters
    ----------
    binding : Binding
    vertices : array_like of int, shape (m,)
    bones : sequence of str
        Bone names.
    threshold : float

    Returns
    -------
    int
    """
    vertices = np.asarray(vertices, dtype=np.int64)
    total = np.zeros(binding.n_vertices)
    for bone in bones:
        total += binding.bone_weights(bone)
    return int(np.count_nonzero(total[vertices] > threshold))


def leg_crosstalk_data(
    angles=(0.0, 3.0, 6.0, 9.0),
    target_vertices: int = 6000,
    threshold: float = 0.05,
    exponent: float = 2.0,
    kick: float = 60.0,
) -> dict:
    """Measure the left-calf/right-calf problem for rest poses with the legs closed by ``angles``.

    For each angle the humanoid is re-posed with both thighs turned inwards (:func:`close_legs`),
    bound in that pose with 4 bones per vertex, and then the right thigh kicks forward by
    ``kick`` degrees. The left leg does not move, so every left-leg vertex that moves does so
    only through weights on right-leg bones.

    Parameters
    ----------
    angles : sequence of float
        Degrees each thigh turns inwards before binding (0 = the humanoid's own rest pose, legs
        6 degrees apart; 6 makes them parallel, more presses them together).
    target_vertices : int
        Humanoid resolution.
    threshold : float
        A left-leg vertex counts as "bound to the right leg" above this total weight.
    exponent : float
        Falloff exponent of the bindings.
    kick : float
        Forward bend of the right thigh in degrees (about its local X axis).

    Returns
    -------
    dict
        ``angles`` (a,), ``n_left`` (int, left-leg vertices), ``bound`` (a,) counts above
        ``threshold``, ``mean_weight`` (a,) mean right-leg weight, ``max_shift`` (a,) and
        ``mean_shift`` (a,) displacement of the left-leg vertices in model units (metres for
        the 1.8 m tall humanoid).
    """
    from skinlab.models.shapes import humanoid

    mesh, skeleton = humanoid(target_vertices)
    left = leg_vertices(bind(mesh, skeleton), "_l")
    right_bones = [f"{b}_r" for b in LEG_BONES]
    result = {
        "angles": np.asarray(angles, dtype=np.float64),
        "n_left": int(len(left)),
        "bound": [],
        "mean_weight": [],
        "max_shift": [],
        "mean_shift": [],
    }
    for angle in angles:
        rest_mesh, rest_skeleton = close_legs(mesh, skeleton, angle) if angle else (mesh, skeleton)
        binding = bind(rest_mesh, rest_skeleton, exponent=exponent)
        weight = sum(binding.bone_weights(bone) for bone in right_bones)[left]
        posed = rest_skeleton.copy()
        posed.set_rotation("thigh_r", joint_rotation(rest_skeleton.rotation("thigh_r"), bend_x=kick))
        positions, _ = skin(binding, posed.forward_kinematics())
        shift = np.linalg.norm(positions[left] - rest_mesh.positions[left], axis=1)
        result["bound"].append(int(np.count_nonzero(weight > threshold)))
        result["mean_weight"].append(float(weight.mean()))
        result["max_shift"].append(float(shift.max()))
        result["mean_shift"].append(float(shift.mean()))
    for key in ("bound", "mean_weight", "max_shift", "mean_shift"):
        result[key] = np.asarray(result[key])
    return result


@figures.register(
    "leg_crosstalk",
    "The left-calf/right-calf problem: left-leg vertices bound to right-leg "
    "bones, and how far they move when the right leg kicks, for rest poses with the legs "
    "apart (0°) or closer together",
)
def leg_crosstalk(
    angles=(0.0, 3.0, 6.0, 9.0), target_vertices: int = 6000, threshold: float = 0.05, kick: float = 60.0
):
    """Bar charts of :func:`leg_crosstalk_data`.

    Parameters
    ----------
    angles, target_vertices, threshold, kick
        See :func:`leg_crosstalk_data`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    data = leg_crosstalk_data(angles, target_vertices, threshold, kick=kick)
    fig, (left, right) = figures.new_figure(1, 2, width=10.0, height=3.8)
    labels = [f"{a:g}°" for a in data["angles"]]
    bars = left.bar(labels, data["bound"], color=figures.PALETTE["highlight"])
    left.bar_label(bars, [f"{c}" for c in data["bound"]])
    left.set_ylabel(f"left-leg vertices with\nright-leg weight > {threshold:g}")
    left.set_title(f"of {data['n_left']} left-leg vertices (4 bones per vertex)", fontsize=9)
    bars = right.bar(labels, 100 * data["max_shift"], color=figures.PALETTE["c1"], label="largest")
    right.bar_label(bars, [f"{100 * v:.1f}" for v in data["max_shift"]])
    right.plot(labels, 100 * data["mean_shift"], "o-", color=figures.PALETTE["c2"], label="mean")
    right.set_ylabel("left-leg movement (cm)")
    right.set_title(f"the right thigh kicks {kick:g}° forward; the left leg should stay still", fontsize=9)
    right.legend(loc="upper left")
    for ax in (left, right):
        ax.set_xlabel("each thigh turned inwards before binding")
    return fig
