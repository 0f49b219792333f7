"""Notebook 04's weights that cross from limb to limb on the humanoid: the left-calf/right-calf
problem of a rest pose with the legs together, and the leakage of the three binding methods.

Figures ``leg_crosstalk``, ``binding_methods`` and ``weight_leakage``; the crosstalk experiment
:func:`close_legs`, :func:`leg_vertices`, :func:`cross_influence` and :func:`leg_crosstalk_data`;
:func:`leakage_data`. Part of :mod:`skinlab.course.binding_weights`, which re-exports its public
names.
"""

from __future__ import annotations

import numpy as np

from skinlab.core.binding import BIND_METHODS, Binding, bind, point_segment_distance
from skinlab.core.mesh import Mesh
from skinlab.core.posing import joint_rotation
from skinlab.core.skeleton import Skeleton
from skinlab.core.skinning import skin
from skinlab.core.weights import quality as weight_quality
from skinlab.course._rendered import CLEAR, FIGURE_VERTICES, humanoid_binding, renderer, show_image
from skinlab.course._style import PALETTE, figure, new_figure
from skinlab.models import HUMANOID_PARTS
from skinlab.render import media

LEG_BONES = ("thigh", "shin", "foot", "toe")
"""The humanoid's leg bones, without the side suffix ``_l`` / ``_r``."""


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
