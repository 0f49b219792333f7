"""Notebook 04, binding weights (thesis section 3.2): influence zones, falloff, the legs' crosstalk.

Figures ``influence_zones`` (thesis figure 7), ``falloff_exponents``, ``leg_crosstalk``, and
for the weights that follow the body ``binding_methods`` (the three methods rendered side by
side) and ``weight_leakage`` (their leakage between limbs); the crosstalk experiment
:func:`close_legs`, :func:`leg_vertices`, :func:`cross_influence` and
:func:`leg_crosstalk_data`; the planar test skeletons :func:`upper_body_2d` and
:func:`strip_2d`; exercises ``point_segment_distance``, ``binding_weights``,
``nearest_bones``, ``cotangent_weight`` and ``heat_jacobi_step``, and the prediction
``winning_bone``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import robust_laplacian

from skinlab.core import quaternion as quat
from skinlab.core.binding import BIND_METHODS, Binding, bind, point_segment_distance, weights_from_distances
from skinlab.core.mesh import Mesh
from skinlab.core.posing import joint_rotation
from skinlab.core.skeleton import Pose, Skeleton
from skinlab.core.skinning import skin
from skinlab.core.weights import quality as weight_quality
from skinlab.course._checking import (
    agree,
    call,
    check_callable,
    check_prediction,
    exercise,
    make_cases,
    not_predicted,
    prediction_choice,
    printer,
    run,
    unpredicted,
)
from skinlab.course._rendered import CLEAR, FIGURE_VERTICES, humanoid_binding, renderer, show_image
from skinlab.course._style import PALETTE, figure, new_figure
from skinlab.models import HUMANOID_PARTS
from skinlab.render import media
from skinlab.render.colors import bone_colors

_Z = np.array([0.0, 0.0, 1.0])


LEG_BONES = ("thigh", "shin", "foot", "toe")
"""The humanoid's leg bones, without the side suffix ``_l`` / ``_r``."""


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


@figure(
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
    fig, (left, right) = new_figure(1, 2, width=10.0, height=3.8)
    labels = [f"{a:g}°" for a in data["angles"]]
    bars = left.bar(labels, data["bound"], color=PALETTE["highlight"])
    left.bar_label(bars, [f"{c}" for c in data["bound"]])
    left.set_ylabel(f"left-leg vertices with\nright-leg weight > {threshold:g}")
    left.set_title(f"of {data['n_left']} left-leg vertices (4 bones per vertex)", fontsize=9)
    bars = right.bar(labels, 100 * data["max_shift"], color=PALETTE["c1"], label="largest")
    right.bar_label(bars, [f"{100 * v:.1f}" for v in data["max_shift"]])
    right.plot(labels, 100 * data["mean_shift"], "o-", color=PALETTE["c2"], label="mean")
    right.set_ylabel("left-leg movement (cm)")
    right.set_title(f"the right thigh kicks {kick:g}° forward; the left leg should stay still", fontsize=9)
    right.legend(loc="upper left")
    for ax in (left, right):
        ax.set_xlabel("each thigh turned inwards before binding")
    return fig


def _point_segment_distance_reference(point, head, tail):
    """Distance from ``point`` to the segment ``[head, tail]``: clamp the projection to [0, 1]."""
    axis = tail - head
    length2 = axis @ axis
    s = 0.0 if length2 == 0 else float(np.clip((point - head) @ axis / length2, 0.0, 1.0))
    return float(np.linalg.norm(point - (head + s * axis)))


def _binding_weights_reference(distances, exponent):
    """Weights ``∝ 1 / d**exponent``, normalized to sum to 1 (a zero distance takes all the weight)."""
    distances = np.asarray(distances, dtype=np.float64)
    if np.any(distances == 0):
        weights = (distances == 0).astype(np.float64)
    else:
        weights = distances**-exponent
    return weights / weights.sum()


@exercise(
    "point_segment_distance",
    "04",
    "distance from a point to a bone's segment [B, E]",
    _point_segment_distance_reference,
    forbidden=(point_segment_distance,),
)
def check_point_segment_distance(
    point_segment_distance, n_cases: int = 25, seed: int = 7, verbose: bool = True
) -> bool:
    """Check ``point_segment_distance(point, head, tail) -> float`` (all inputs shape (3,)).

    Parameters
    ----------
    point_segment_distance : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    origin, up = np.zeros(3), np.array([0.0, 1.0, 0.0])
    fixed = [
        (np.array([1.0, 0.5, 0.0]), origin, up),
        (np.array([0.0, 3.0, 0.0]), origin, up),
        (np.array([0.0, -2.0, 1.0]), origin, up),
    ]
    cases = make_cases(n_cases, seed, fixed, lambda rng: tuple(rng.normal(size=(3, 3))))

    def unclamped(args, expected, got):
        point, head, tail = args
        axis = tail - head
        s = (point - head) @ axis / (axis @ axis)
        if agree(got, np.linalg.norm(point - (head + s * axis))):
            return "that is the distance to the infinite line; clamp the projection parameter to [0, 1]"
        return None

    def head_only(args, expected, got):
        point, head, _ = args
        return "that is the distance to the head B only" if agree(got, np.linalg.norm(point - head)) else None

    return run(
        "point_segment_distance",
        point_segment_distance,
        cases,
        _point_segment_distance_reference,
        ("point", "head", "tail"),
        (unclamped, head_only),
        verbose,
    )


@exercise(
    "binding_weights",
    "04",
    "inverse-distance weights normalized to sum to 1",
    _binding_weights_reference,
    forbidden=(weights_from_distances, bind),
)
def check_binding_weights(binding_weights, n_cases: int = 25, seed: int = 8, verbose: bool = True) -> bool:
    """Check ``binding_weights(distances, exponent) -> (k,)``: ``1 / d**exponent`` normalized.

    Parameters
    ----------
    binding_weights : callable
        Your function: positive distances of shape (k,) and an exponent in, shape (k,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    fixed = [(np.array([1.0, 1.0]), 2.0), (np.array([1.0, 2.0, 4.0]), 2.0), (np.array([0.5, 1.5]), 1.0)]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (rng.uniform(0.05, 3.0, int(rng.integers(1, 5))), float(rng.choice([0.5, 1.0, 2.0, 4.0]))),
    )

    def not_normalized(args, expected, got):
        distances, exponent = args
        if agree(got, distances**-exponent):
            return "divide by the sum so the weights add up to 1"
        return None

    def not_inverse(args, expected, got):
        distances, exponent = args
        w = distances**exponent
        if agree(got, w / w.sum()):
            return "nearer bones must weigh more: use 1 / d**exponent, not d**exponent"
        return None

    return run(
        "binding_weights",
        binding_weights,
        cases,
        _binding_weights_reference,
        ("distances", "exponent"),
        (not_normalized, not_inverse),
        verbose,
    )


def _nearest_bones_reference(distances, k):
    """Indices of the ``k`` smallest distances, nearest first.

    Parameters
    ----------
    distances : numpy.ndarray, shape (b,)
        Distances from one vertex to each bone.
    k : int
        1 <= k <= b.

    Returns
    -------
    numpy.ndarray of int, shape (k,)
    """
    return np.argsort(np.asarray(distances), kind="stable")[: int(k)]


@exercise(
    "nearest_bones",
    "04",
    "indices of the k nearest bones, nearest first",
    _nearest_bones_reference,
    forbidden=(weights_from_distances, bind),
)
def check_nearest_bones(nearest_bones: Callable, n_cases: int = 20, seed: int = 21, verbose: bool = True) -> bool:
    """Check ``nearest_bones(distances, k) -> (k,)``: indices of the k nearest bones, nearest first.

    Parameters
    ----------
    nearest_bones : callable
        Your function: ``distances`` shape (b,) (one vertex to each bone) and ``k`` in.
    n_cases : int
        Random cases.
    seed : int
        Seed of the cases (the same every run).
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
    """
    name = "nearest_bones"
    check_callable(name, nearest_bones)
    say = printer(verbose)

    def random_case(rng):
        b = int(rng.integers(1, 12))
        return rng.uniform(0.01, 3.0, b), int(rng.integers(1, min(b, 4) + 1))

    cases = make_cases(n_cases, seed, [(np.array([0.3, 0.1, 0.7, 0.2]), 2), (np.array([2.0, 1.0]), 2)], random_case)
    for number, (distances, k) in enumerate(cases, start=1):
        inputs = f"   distances = {np.round(distances, 4).tolist()}, k = {k}"
        ok, got = call(name, nearest_bones, (distances, k), number, say, [inputs])
        if not ok or not _nearest_agree(name, f"case {number} of {len(cases)}", distances, k, got, inputs, say):
            return False
        del got  # the next case's call finds no earlier result here
    say(f"✓ {name}: all {len(cases)} cases agree with the reference.")
    return True


def _nearest_agree(name: str, where: str, distances, k: int, got, inputs: str, say) -> bool:
    """Whether ``got`` are the ``k`` nearest bones; the reference is computed now, after the call."""
    got = np.asarray(got)
    if got.shape != (k,) or not np.issubdtype(got.dtype, np.number):
        say(f"✗ {name}: {where.split(' of ')[0]}: expected {k} bone indices (shape ({k},)), got shape {got.shape}")
        say(inputs)
        return False
    expected = _nearest_bones_reference(distances, k)
    if np.array_equal(got, expected):
        return True
    say(f"✗ {name}: {where} differs from the reference")
    say(inputs)
    say(f"   expected: {expected.tolist()}")
    say(f"   got:      {got.tolist()}")
    if np.array_equal(np.sort(got), np.sort(expected)):
        say("   hint: the right bones in the wrong order; sort them nearest first")
    elif np.allclose(got, np.sort(distances)[:k]):
        say("   hint: those are the distances; return the bone indices (np.argsort)")
    elif np.array_equal(got, np.argsort(distances)[::-1][:k]):
        say("   hint: those are the farthest bones; argsort sorts ascending")
    return False


# ----------------------------------------------------------------- weights that follow the body
METHOD_TITLES = {"distance": "distance (thesis)", "geodesic": "along the body", "heat": "bone heat"}
"""Short titles of the binding methods in the figures."""


@figure(
    "binding_methods",
    "The humanoid bound three ways: straight-line distance (the thesis's), distance along the "
    "body and bone heat; top: influence zones, bottom: the inner half of the left leg seen from "
    "the right, coloured by its weight on the right leg's bones (the leak)",
)
def binding_methods(n_vertices: int = FIGURE_VERTICES, leak_scale: float = 0.2):
    """Influence colours and the left leg's weight on the right leg for each binding method.

    Parameters
    ----------
    n_vertices : int
        Humanoid resolution.
    leak_scale : float
        Weight at the top of the bottom row's colour scale.

    Returns
    -------
    matplotlib.figure.Figure
    """
    render = renderer(360, 520)
    bindings = [humanoid_binding(n_vertices, method)[0] for method in BIND_METHODS]
    front = render.camera_for(bindings[0], azimuth=15.0, elevation=5.0)
    images = media.crop_to_content([render.render(b, camera=front, background=CLEAR) for b in bindings])
    parts = HUMANOID_PARTS
    pose = bindings[0].bind_pose
    positions = bindings[0].mesh.positions
    nearest = np.argmin(point_segment_distance(positions, pose.heads, pose.tails), axis=1)
    left_leg = np.isin(nearest, [pose.index(b) for b in parts["leg_l"]])
    centre = np.median(positions[left_leg, 0])
    inner = np.flatnonzero(left_leg & (positions[:, 0] < centre))
    right_leg = [pose.index(b) for b in parts["leg_r"]]
    fig, axes = new_figure(2, len(bindings), width=6.4, height=7.0)
    for method, binding, image, top, bottom in zip(BIND_METHODS, bindings, images, axes[0], axes[1]):
        show_image(top, image, METHOD_TITLES[method])
        leak = weight_quality.weight_matrix(binding)[inner][:, right_leg].sum(axis=1)
        order = np.argsort(positions[inner, 0])[::-1]  # the innermost vertices drawn last, on top
        dots = bottom.scatter(
            positions[inner[order], 2],
            positions[inner[order], 1],
            c=leak[order],
            s=3,
            cmap="inferno",
            vmin=0.0,
            vmax=leak_scale,
        )
        bottom.set_aspect("equal")
        bottom.set_title(f"mean {100 * leak.mean():.2f} %, max {100 * leak.max():.0f} %", fontsize=8)
        bottom.set_xticks([])
        bottom.set_yticks([])
    fig.colorbar(dots, ax=list(axes[1]), shrink=0.8, label="left-leg weight on right-leg bones")
    return fig


def leakage_data(n_vertices: int = 6000) -> dict:
    """Leakage of each of the humanoid's leaks (:data:`skinlab.models.HUMANOID_PARTS`) for each method.

    Parameters
    ----------
    n_vertices : int
        Humanoid resolution.

    Returns
    -------
    dict
        ``"leaks"``: the labels ``"part -> others"``; ``method -> numpy.ndarray`` of shares
        (one per leak) for each of :data:`skinlab.BIND_METHODS`.
    """
    parts = HUMANOID_PARTS
    result = {"leaks": [f"{part} -> {' + '.join(others)}" for part, others in parts.leaks]}
    for method in BIND_METHODS:
        binding = humanoid_binding(n_vertices, method)[0]
        result[method] = np.array(
            [
                weight_quality.leakage(binding, parts[part], [b for other in others for b in parts[other]])
                for part, others in parts.leaks
            ]
        )
    return result


@figure(
    "weight_leakage",
    "Leakage between the humanoid's limbs for the three binding methods: the share of a part's "
    "weight that belongs to the bones of other parts, in the rest pose",
)
def weight_leakage(n_vertices: int = 6000):
    """Grouped bars of :func:`leakage_data`.

    Parameters
    ----------
    n_vertices : int

    Returns
    -------
    matplotlib.figure.Figure
    """
    data = leakage_data(n_vertices)
    fig, ax = new_figure(width=7.0, height=3.6)
    x = np.arange(len(data["leaks"]))
    width = 0.27
    for i, (method, colour) in enumerate(zip(BIND_METHODS, (PALETTE["highlight"], PALETTE["c2"], PALETTE["c1"]))):
        bars = ax.bar(x + (i - 1) * width, 100 * data[method], width, color=colour, label=METHOD_TITLES[method])
        ax.bar_label(bars, [f"{100 * v:.1f}" for v in data[method]], fontsize=6)
    ax.set_xticks(x, [label.replace(" -> ", "\n-> ") for label in data["leaks"]], fontsize=7)
    ax.set_ylabel("leaked weight (%)")
    ax.legend()
    return fig


def _cot(apex, u, v) -> float:
    """Cotangent of the angle at ``apex`` of the triangle (apex, u, v): cos / sin from the dot and cross products."""
    e1, e2 = np.asarray(u) - apex, np.asarray(v) - apex
    return float(e1 @ e2 / np.linalg.norm(np.cross(e1, e2)))


def _cotangent_weight_reference(p, q, a, b):
    return 0.5 * (_cot(np.asarray(a), p, q) + _cot(np.asarray(b), p, q))


def _tetrahedron_pair(rng):
    while True:
        p, q, a, b = rng.normal(size=(4, 3))
        if min(np.linalg.norm(np.cross(q - p, a - p)), np.linalg.norm(np.cross(q - p, b - p))) > 0.2:
            return p, q, a, b


@exercise(
    "cotangent_weight",
    "04",
    "the cotangent weight of the edge [p, q] between triangles (p, q, a) and (q, p, b)",
    _cotangent_weight_reference,
    forbidden=(robust_laplacian.mesh_laplacian,),
    forbidden_modules=("robust_laplacian",),
)
def check_cotangent_weight(cotangent_weight, n_cases: int = 25, seed: int = 41, verbose: bool = True) -> bool:
    """Check ``cotangent_weight(p, q, a, b) -> float``: ``(cot α + cot β) / 2``.

    ``α`` is the angle at ``a`` of the triangle ``(p, q, a)``, ``β`` the angle at ``b`` of
    ``(q, p, b)``: the weight of the edge ``[p, q]`` in the cotangent Laplacian.

    Parameters
    ----------
    cotangent_weight : callable
        Your function: four points of shape (3,) in, a float out.
    n_cases, seed, verbose
        As in :func:`check_point_segment_distance`.

    Returns
    -------
    bool
    """
    h = math.sqrt(3.0) / 2
    fixed = [
        # two equilateral triangles: cot 60° = 1 / sqrt(3)
        (np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0.5, h, 0]), np.array([0.5, -h, 0])),
        # a unit square split along [p, q]: two right angles, cot 90° = 0
        (np.array([0.0, 0, 0]), np.array([1.0, 1, 0]), np.array([1.0, 0, 0]), np.array([0.0, 1, 0])),
    ]
    cases = make_cases(n_cases, seed, fixed, _tetrahedron_pair)

    def no_half(args, expected, got):
        return "the weight is half the sum of the two cotangents" if agree(got, 2 * expected) else None

    def tangent(args, expected, got):
        p, q, a, b = args
        cotangents = _cot(a, p, q), _cot(b, p, q)
        if 0.0 in cotangents:
            return None
        tangents = 0.5 * (1 / cotangents[0] + 1 / cotangents[1])
        return "cot = cos / sin, not sin / cos" if agree(got, tangents) else None

    def wrong_corner(args, expected, got):
        p, q, a, b = args
        return (
            "the angles are the ones opposite the edge, at a and b"
            if agree(got, 0.5 * (_cot(p, q, a) + _cot(p, q, b)))
            else None
        )

    return run(
        "cotangent_weight",
        cotangent_weight,
        cases,
        _cotangent_weight_reference,
        ("p", "q", "a", "b"),
        (no_half, tangent, wrong_corner),
        verbose,
    )


def _heat_jacobi_step_reference(cot, mass, heat, source, w):
    cot, mass, heat, source, w = (np.asarray(v, dtype=np.float64) for v in (cot, mass, heat, source, w))
    pull = mass * heat
    return (pull * source + cot @ w) / (cot.sum(axis=1) + pull)


def _heat_case(rng):
    n = int(rng.integers(3, 8))
    upper = np.triu(rng.uniform(0.0, 1.5, (n, n)) * (rng.random((n, n)) < 0.7), 1)
    cot = upper + upper.T
    heat = rng.uniform(0.0, 20.0, n) * (rng.random(n) < 0.8)
    heat[cot.sum(axis=1) == 0] += 1.0  # every vertex has a neighbour or heat: the step is defined
    return (
        cot,
        rng.uniform(0.1, 1.0, n),
        heat,
        (rng.random(n) < 0.5).astype(float),
        rng.uniform(0.0, 1.0, n),
    )


@exercise(
    "heat_jacobi_step",
    "04",
    "one Jacobi step of the bone-heat equation (L + M H) w = M H p",
    _heat_jacobi_step_reference,
)
def check_heat_jacobi_step(heat_jacobi_step, n_cases: int = 25, seed: int = 42, verbose: bool = True) -> bool:
    """Check ``heat_jacobi_step(cot, mass, heat, source, w) -> (n,)``: one Jacobi sweep.

    The system is ``(L + M H) w = M H p`` with ``L_ii = Σ_j cot_ij`` and ``L_ij = -cot_ij``;
    one Jacobi step computes every new ``w_i`` from the old values of its neighbours:
    ``w_i ← (m_i h_i p_i + Σ_j cot_ij w_j) / (Σ_j cot_ij + m_i h_i)``.

    Parameters
    ----------
    heat_jacobi_step : callable
        Your function: ``cot`` (n, n) symmetric edge weights (0 where there is no edge, 0 on
        the diagonal), ``mass`` (n,), ``heat`` (n,) the ``H_ii``, ``source`` (n,) the ``p_i``
        and the current weights ``w`` (n,) in, the new weights (n,) out.
    n_cases, seed, verbose
        As in :func:`check_point_segment_distance`.

    Returns
    -------
    bool
    """
    chain = np.diag([1.0, 1.0], 1)
    fixed = [
        # three vertices in a row, the first on the bone (p = 1), heat only there
        (chain + chain.T, np.ones(3), np.array([4.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.zeros(3)),
    ]
    cases = make_cases(n_cases, seed, fixed, _heat_case)

    def gauss_seidel(args, expected, got):
        cot, mass, heat, source, w = (np.array(v, dtype=float) for v in args)
        for i in range(len(w)):
            w[i] = (mass[i] * heat[i] * source[i] + cot[i] @ w) / (cot[i].sum() + mass[i] * heat[i])
        return "use the old w for every vertex (Jacobi), not the ones already updated" if agree(got, w) else None

    def no_mass(args, expected, got):
        cot, mass, heat, source, w = args
        return (
            "H is multiplied by the mass m_i"
            if agree(got, _heat_jacobi_step_reference(cot, 1.0, heat, source, w))
            else None
        )

    return run(
        "heat_jacobi_step",
        heat_jacobi_step,
        cases,
        _heat_jacobi_step_reference,
        ("cot", "mass", "heat", "source", "w"),
        (gauss_seidel, no_mass),
        verbose,
    )


WINNING_BONE_SETUP = {
    "vertex": (0.5, 1.8, 0.0),
    "bones": {"arm": ((0.0, 0.0, 0.0), (0.0, 2.0, 0.0)), "hand": ((0.0, 2.0, 0.0), (0.0, 2.2, 0.0))},
}
"""The prediction ``winning_bone``: one vertex and two bones (name -> (head, tail))."""


def _winning_bone_reference():
    """The bone of :data:`WINNING_BONE_SETUP` with the larger inverse-distance weight: the nearer segment."""
    vertex = np.array(WINNING_BONE_SETUP["vertex"])
    distances = {
        name: _point_segment_distance_reference(vertex, np.array(head), np.array(tail))
        for name, (head, tail) in WINNING_BONE_SETUP["bones"].items()
    }
    return min(distances, key=distances.get)


@exercise(
    "winning_bone",
    "04",
    "predict which of two bones gets the larger weight of a vertex",
    _winning_bone_reference,
    kind="predict",
)
def check_winning_bone(winning_bone, verbose: bool = True) -> bool:
    """Check the prediction ``winning_bone``: ``"arm"`` or ``"hand"`` (:data:`WINNING_BONE_SETUP`).

    The vertex ``(0.5, 1.8, 0)`` lies beside the long ``arm`` bone from ``(0, 0, 0)`` to
    ``(0, 2, 0)``, close to the short ``hand`` bone from ``(0, 2, 0)`` to ``(0, 2.2, 0)``.

    Parameters
    ----------
    winning_bone : str
        Your pick, ``"arm"`` or ``"hand"``, or ``...`` while you think.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool

    Raises
    ------
    TypeError
        ``winning_bone`` is not a str.
    ValueError
        It names neither bone.
    """
    if not_predicted(winning_bone):
        return unpredicted("winning_bone", verbose)
    picked = prediction_choice(winning_bone, "winning_bone", tuple(WINNING_BONE_SETUP["bones"]))
    hint = (
        "the weight falls with the distance to the bone's segment (its nearest point), not to its head or its "
        "middle: measure both with your point_segment_distance"
    )
    return check_prediction("winning_bone", winning_bone, picked == _winning_bone_reference(), (hint,), verbose)
