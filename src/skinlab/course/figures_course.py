"""Figures of the course's second half: poses, the helix, artifacts, interpolation, speed.

Registered in :data:`skinlab.figures.FIGURES` (so ``skinlab figures`` writes them):

- ``lbs_vs_dqs`` (thesis Fig. 11): flattening at a bent joint and the candy wrapper at a 180
  degree twist, linear blend against dual quaternion skinning, on the tube and the arm;
- ``humanoid_bound`` (Fig. 13) and ``humanoid_posing`` (Fig. 14): the bound humanoid in its
  influence colours, and posing it with its skeleton;
- ``pose_walk``, ``pose_wave``, ``pose_cheer``, ``pose_squat``, ``pose_reach``, ``pose_kick``,
  ``pose_side_bend`` (Figs. 15-21): poses of the humanoid in wireframe and solid;
- ``helix_animation`` (Fig. 22): the DNA double helix twisted by its skeleton;
- ``artifact_sweeps_tube``, ``artifact_sweeps_arm``: cross-section area, minimum radius and
  volume against the twist and bend angle, LBS against DQS (:mod:`skinlab.artifacts`);
- ``blend_collapse``: why blending rotated vectors collapses;
- ``helper_joint``: the thesis's cited remedy, a 180 degree twist split over two joints;
- ``interpolation_angle``: slerp, nlerp and linear-then-normalise between two keys;
- ``speed``: time per frame against vertices, the thesis against this machine.

Rendered images are drawn offscreen by :class:`~skinlab.rendering.Renderer` and placed in
matplotlib figures. The humanoid poses are built by :func:`humanoid_pose` from world-space
aims (:func:`aim_bones`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MultipleLocator

from skinlab.core import artifacts
from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation, helix_twist, walk_cycle, wave
from skinlab.core.binding import Binding, bind
from skinlab.core.skeleton import BONE_DIRECTION, Skeleton
from skinlab.core.skinning import skin
from skinlab.course import figures, speed
from skinlab.course.figures import PALETTE, new_figure, register
from skinlab.models import shapes as models
from skinlab.render import media
from skinlab.render.camera import Camera

__all__ = [
    "FIGURE_VERTICES",
    "HUMANOID_POSES",
    "aim_bones",
    "humanoid_pose",
    "humanoid_binding",
    "renderer",
    "pose_figure",
    "pose_walk",
    "pose_wave",
    "pose_cheer",
    "pose_squat",
    "pose_reach",
    "pose_kick",
    "pose_side_bend",
    "lbs_vs_dqs",
    "humanoid_bound",
    "humanoid_posing",
    "helix_animation",
    "sweep_data",
    "plot_sweeps",
    "artifact_sweeps_tube",
    "artifact_sweeps_arm",
    "blend_collapse",
    "HelperJointResult",
    "helper_joint_sweep",
    "helper_joint",
    "interpolation_curves",
    "interpolation_angle",
    "speed_plot",
]

FIGURE_VERTICES = 11735
"""Vertices of the humanoid in the figures: the size of the thesis's original model."""

_METHOD_COLORS = {"lbs": PALETTE["highlight"], "dqs": PALETTE["c1"]}
_METHOD_NAMES = {"lbs": "LBS", "dqs": "DQS"}
_PANEL = (520, 680)


# ----------------------------------------------------------------------- helpers
def renderer(width: int = _PANEL[0], height: int = _PANEL[1]):
    """The offscreen renderer the figures draw with (one per size, shared with the widgets).

    Parameters
    ----------
    width, height : int
        Image size in pixels.

    Returns
    -------
    Renderer
        4x MSAA.
    """
    from skinlab.render.pool import shared_renderer

    return shared_renderer(width, height, samples=4)


@functools.lru_cache(maxsize=4)
def _bound_humanoid(n_vertices: int):
    mesh, skeleton = models.humanoid(n_vertices)
    return bind(mesh, skeleton), skeleton


def humanoid_binding(n_vertices: int = FIGURE_VERTICES):
    """The humanoid bound with the thesis's settings (4 bones per vertex, exponent 2), cached.

    Parameters
    ----------
    n_vertices : int
        500 to 100,000.

    Returns
    -------
    binding : Binding
        Shared between calls: do not modify it.
    skeleton : Skeleton
        A fresh copy of the bound skeleton in its rest pose.
    """
    binding, skeleton = _bound_humanoid(int(n_vertices))
    return binding, skeleton.copy()


def _unit(vector) -> np.ndarray:
    vector = np.asarray(vector, dtype=np.float64)
    return vector / np.linalg.norm(vector)


def aim_bones(skeleton: Skeleton, aims=None, turns=None) -> Skeleton:
    """Pose a skeleton from world-space intentions: point bones, turn bones.

    Bones are visited parents first. A bone in ``turns`` is rotated about a world axis at its
    head (its subtree follows); then a bone in ``aims`` is turned by the shortest rotation
    that points it in the given world direction. Other bones keep their rotation relative to
    the parent, so they follow their parent.

    Parameters
    ----------
    skeleton : Skeleton
        Not modified.
    aims : dict, optional
        ``{bone: direction}``, directions as 3-vectors in world space (any length).
    turns : dict, optional
        ``{bone: (axis, degrees)}``, world axis and angle.

    Returns
    -------
    Skeleton
        A posed copy.
    """
    aims, turns = dict(aims or {}), dict(turns or {})
    unknown = sorted(name for name in set(aims) | set(turns) if name not in skeleton.names)
    if unknown:
        raise ValueError(f"aims, turns: no bones called {unknown}")
    posed = skeleton.copy()
    for index, name in enumerate(posed.names):
        if name not in aims and name not in turns:
            continue
        pose = posed.forward_kinematics()
        orientation = pose.orientations[index]
        if name in turns:
            axis, degrees = turns[name]
            orientation = quat.multiply(quat.from_axis_angle(_unit(axis), math.radians(degrees)), orientation)
        if name in aims:
            current = quat.rotate(BONE_DIRECTION, orientation)
            orientation = quat.multiply(quat.from_two_vectors(current, aims[name]), orientation)
        parent = posed.parents[index]
        above = quat.identity() if parent < 0 else pose.orientations[parent]
        posed.set_rotation(name, quat.normalize(quat.multiply(quat.conjugate(above), orientation)))
    return posed


def _mirror(aims: dict) -> dict:
    """Left-side aims copied to the right side (x negated)."""
    mirrored = dict(aims)
    for name, direction in aims.items():
        if name.endswith("_l"):
            mirrored[name[:-2] + "_r"] = np.asarray(direction, dtype=np.float64) * [-1.0, 1.0, 1.0]
    return mirrored


_X, _Y, _Z = np.eye(3)

HUMANOID_POSES = {
    "walk": ("walking (the walk cycle a quarter of the way through)", 15, 25.0),
    "wave": ("waving (the wave animation)", 16, 20.0),
    "cheer": ("both arms raised", 17, 20.0),
    "squat": ("squatting, arms forward", 18, 50.0),
    "reach": ("reaching forward with the right hand", 19, -55.0),
    "kick": ("kicking with the right leg, arms out for balance", 20, -60.0),
    "side_bend": ("bending to the side, the left arm over the head", 21, 15.0),
}
"""Pose name -> (description, thesis figure number, azimuth in degrees of its figure) of
:func:`humanoid_pose`."""


def humanoid_pose(skeleton: Skeleton, name: str) -> Skeleton:
    """One of the example poses of the humanoid (:data:`HUMANOID_POSES`).

    Parameters
    ----------
    skeleton : Skeleton
        The humanoid's skeleton in its rest pose (:func:`skinlab.models.humanoid`); not
        modified.
    name : str
        A key of :data:`HUMANOID_POSES`.

    Returns
    -------
    Skeleton
        A posed copy (the root may be moved, e.g. lowered for the squat).
    """
    if name not in HUMANOID_POSES:
        raise ValueError(f"name: no pose called {name!r}; poses are {list(HUMANOID_POSES)}")
    if name in ("walk", "wave"):
        animation = walk_cycle(skeleton) if name == "walk" else wave(skeleton)
        posed = skeleton.copy()
        animation.apply(posed, 0.25 * animation.duration)
        return posed
    if name == "cheer":
        return aim_bones(
            skeleton, _mirror({"upper_arm_l": (0.45, 1.0, 0.1), "forearm_l": (0.2, 1.0, 0.25)}), {"head": (_X, -12.0)}
        )
    if name == "squat":
        posed = aim_bones(
            skeleton,
            _mirror(
                {
                    "thigh_l": (0.25, -0.2, 1.0),
                    "shin_l": (0.1, -1.0, -0.25),
                    "foot_l": (0.1, -0.35, 1.0),
                    "upper_arm_l": (0.25, 0.05, 1.0),
                    "forearm_l": (0.05, 0.1, 1.0),
                }
            ),
            {"hips": (_X, 25.0), "neck": (_X, -20.0)},
        )
        posed.root_position = skeleton.root_position - [0.0, 0.36, 0.0]
        return posed
    if name == "reach":
        return aim_bones(
            skeleton,
            {
                "upper_arm_r": (-0.15, 0.35, 1.0),
                "forearm_r": (-0.05, 0.4, 1.0),
                "upper_arm_l": (0.35, -1.0, -0.05),
                "forearm_l": (0.3, -1.0, 0.25),
                "thigh_r": (-0.1, -1.0, -0.2),
            },
            {"chest": (_Y, 25.0), "spine": (_X, 10.0)},
        )
    if name == "kick":
        return aim_bones(
            skeleton,
            {
                "thigh_r": (-0.1, -0.3, 1.0),
                "shin_r": (-0.1, -0.1, 1.0),
                "foot_r": (-0.05, 0.6, 0.8),
                "thigh_l": (0.08, -1.0, -0.1),
                "shin_l": (0.05, -1.0, -0.05),
                "upper_arm_l": (1.0, 0.15, -0.2),
                "forearm_l": (1.0, 0.25, -0.1),
                "upper_arm_r": (-1.0, 0.15, -0.2),
                "forearm_r": (-1.0, 0.25, -0.1),
            },
            {"hips": (_X, -10.0)},
        )
    return aim_bones(
        skeleton,
        {
            "upper_arm_l": (-0.05, 1.0, 0.05),
            "forearm_l": (-0.75, 0.65, 0.05),
            "upper_arm_r": (-0.35, -1.0, 0.05),
            "forearm_r": (-0.1, -1.0, 0.3),
        },
        {"spine": (_Z, 14.0), "chest": (_Z, 14.0), "neck": (_Z, -10.0)},
    )


def _show_image(ax, image: np.ndarray, title: str | None = None) -> None:
    ax.imshow(image)
    ax.set_axis_off()
    if title:
        ax.set_title(title)


def _image_row(images, titles, height: float):
    """A figure of renders side by side, cropped alike (:func:`skinlab.media.crop_to_content`).

    Parameters
    ----------
    images : sequence of numpy.ndarray, each shape (height, width, 4)
        RGBA renders of one size, left to right.
    titles : sequence of str
        One title for each image.
    height : float
        Figure height in inches; the width is 6.4.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(1, len(images), width=6.4, height=height)
    for ax, image, title in zip(np.atleast_1d(axes), media.crop_to_content(images), titles):
        _show_image(ax, image, title)
    return fig


def _camera_for_points(points: np.ndarray, render, azimuth: float, elevation: float, margin: float = 1.15) -> Camera:
    return Camera.frame(
        points.min(axis=0),
        points.max(axis=0),
        azimuth=azimuth,
        elevation=elevation,
        aspect=render.width / render.height,
        margin=margin,
    )


_CLEAR = (1.0, 1.0, 1.0, 0.0)


# ------------------------------------------------------------- thesis figure 11
@functools.lru_cache(maxsize=2)
def _arm_binding(n_vertices: int = 6000):
    mesh, skeleton = models.humanoid(n_vertices)
    return bind(mesh, skeleton), skeleton


def _arm_points(binding: Binding, positions: np.ndarray) -> np.ndarray:
    bones = [binding.names.index(name) for name in ("upper_arm_l", "forearm_l", "hand_l")]
    return positions[np.isin(binding.dominant_bones(), bones)]


@register(
    "lbs_vs_dqs",
    "Flattening at a bent joint and the candy wrapper at a 180 degree twist: "
    "linear blend skinning (top) against dual quaternion skinning (bottom)",
    thesis_figure=11,
)
def lbs_vs_dqs(bend_degrees: float = 120.0, twist_degrees: float = 180.0):
    """The tube and the humanoid's arm, bent and twisted, with LBS and with DQS.

    Columns: the tube bent at its joint, the tube twisted, the arm bent at the elbow, the
    forearm twisted. Each panel gives the joint's minimum radius relative to the rest pose
    (:func:`skinlab.artifacts.bend_sweep` and :func:`~skinlab.artifacts.twist_sweep`).
    DQS is drawn on the GPU if the shaders implement it, else skinned in numpy
    (:func:`skinlab.media.render_skinned`).

    Parameters
    ----------
    bend_degrees, twist_degrees : float
        The bend and twist angles.

    Returns
    -------
    matplotlib.figure.Figure
    """
    bend, twist = math.radians(bend_degrees), math.radians(twist_degrees)
    tube_mesh, tube_skeleton = models.tube()
    tube_binding = bind(tube_mesh, tube_skeleton)
    arm_binding, arm_skeleton = _arm_binding()
    cases = [
        ("tube bent", tube_binding, tube_skeleton, "bone1", "bend", (0.0, 0.0, 1.0), bend, 0.0),
        ("tube twisted", tube_binding, tube_skeleton, "bone1", "twist", None, twist, 25.0),
        ("elbow bent", arm_binding, arm_skeleton, "forearm_l", "bend", (1.0, 0.0, 0.0), bend, 35.0),
        ("forearm twisted", arm_binding, arm_skeleton, "forearm_l", "twist", None, twist, 20.0),
    ]
    render = renderer(420, 420)
    fig, axes = new_figure(2, len(cases), width=7.2, height=4.6)
    for column, (label, binding, skeleton, bone, kind, axis, angle, azimuth) in enumerate(cases):
        posed = skeleton.copy()
        offset_axis = BONE_DIRECTION if kind == "twist" else np.asarray(axis)
        posed.set_rotation(bone, quat.multiply(skeleton.rotation(bone), quat.from_axis_angle(offset_axis, angle)))
        pose = posed.forward_kinematics()
        skinned = [skin(binding, pose, method=m)[0] for m in ("lbs", "dqs")]
        if binding is not tube_binding:
            skinned = [_arm_points(binding, positions) for positions in skinned]
        points = np.concatenate(skinned)
        camera = _camera_for_points(points, render, azimuth, 12.0)
        images = [
            media.render_skinned(
                render, binding, pose, method=method, camera=camera, color="plain", wireframe=True, background=_CLEAR
            )
            for method in ("lbs", "dqs")
        ]
        for row, (method, image) in enumerate(zip(("lbs", "dqs"), media.crop_to_content(images))):
            if kind == "twist":
                result = artifacts.twist_sweep(binding, skeleton, bone, [angle], method=method)
            else:
                result = artifacts.bend_sweep(binding, skeleton, bone, [angle], method=method, axis=axis)
            ax = axes[row, column]
            _show_image(ax, image)
            ax.set_title(
                f"{_METHOD_NAMES[method]}: {label} {math.degrees(angle):.0f}°\n"
                f"min radius {result.radius_ratio[0]:.2f} × rest",
                fontsize=8.5,
            )
    return fig


# --------------------------------------------------------- thesis figures 13 and 14
@register(
    "humanoid_bound",
    "After binding: every vertex coloured by the influence zones of its bones, front and back",
    thesis_figure=13,
)
def humanoid_bound(n_vertices: int = FIGURE_VERTICES):
    """The bound humanoid in its rest pose, influence colours, seen from the front and the back.

    Parameters
    ----------
    n_vertices : int

    Returns
    -------
    matplotlib.figure.Figure
    """
    binding, _ = humanoid_binding(n_vertices)
    render = renderer(680, 560)
    images = [
        render.render(binding, camera=render.camera_for(binding, azimuth=azimuth, elevation=5.0), background=_CLEAR)
        for azimuth in (15.0, 195.0)
    ]
    return _image_row(images, ("front", "back"), height=3.4)


@register(
    "humanoid_posing",
    "Editing rotations after binding: the left forearm's weights on the rest pose, "
    "then the skeleton posed and the mesh following it",
    thesis_figure=14,
)
def humanoid_posing(n_vertices: int = FIGURE_VERTICES):
    """The forearm's weight heat map in the rest pose, and a posed humanoid with its bones.

    Parameters
    ----------
    n_vertices : int

    Returns
    -------
    matplotlib.figure.Figure
    """
    binding, skeleton = humanoid_binding(n_vertices)
    posed = aim_bones(
        skeleton,
        {
            "upper_arm_l": (1.0, 0.5, 0.35),
            "forearm_l": (0.1, 1.0, 0.3),
            "upper_arm_r": (-0.4, -1.0, 0.2),
            "forearm_r": (-0.1, -0.6, 1.0),
            "thigh_l": (0.1, -0.8, 0.6),
            "shin_l": (0.1, -1.0, -0.1),
        },
        {"neck": (_Y, 25.0)},
    )
    render = renderer(680, 560)
    camera = render.camera_for(binding, azimuth=20.0, elevation=8.0)
    images = [
        render.render(binding, camera=camera, color=("weight", "forearm_l"), show_bones=True, background=_CLEAR),
        render.render(
            binding, posed.forward_kinematics(), camera=camera, color="influence", show_bones=True, background=_CLEAR
        ),
    ]
    return _image_row(images, ("weight of forearm_l (rest pose)", "posed: bones and mesh"), height=3.4)


# ---------------------------------------------------------- thesis figures 15 to 22
@figures.styled
def pose_figure(
    name: str,
    n_vertices: int = FIGURE_VERTICES,
    wire_vertices: int = 2501,
    azimuth: float | None = None,
    elevation: float = 8.0,
):
    """One humanoid pose side by side in wireframe and solid (influence colours).

    Parameters
    ----------
    name : str
        A key of :data:`HUMANOID_POSES`.
    n_vertices : int
        Size of the solid humanoid.
    wire_vertices : int
        Size of the humanoid drawn in wireframe; default the thesis's reduced 2,501-vertex
        model, whose edges stay apart at figure size (every size has the same skeleton, so
        the pose is the same).
    azimuth : float, optional
        Degrees about the vertical (0 looks at the character's front, positive from its
        left); default the pose's own from :data:`HUMANOID_POSES`.
    elevation : float
        Degrees above the horizontal.

    Returns
    -------
    matplotlib.figure.Figure
    """
    azimuth = HUMANOID_POSES[name][2] if azimuth is None else azimuth
    binding, skeleton = humanoid_binding(n_vertices)
    wire_binding, _ = humanoid_binding(wire_vertices)
    pose = humanoid_pose(skeleton, name).forward_kinematics()
    render = renderer()
    positions, _ = skin(binding, pose)
    camera = _camera_for_points(positions, render, azimuth, elevation)
    images = [
        render.render(wire_binding, pose, camera=camera, color="plain", wireframe="only", background=_CLEAR),
        render.render(binding, pose, camera=camera, color="influence", background=_CLEAR),
    ]
    titles = (
        f"wireframe ({wire_binding.n_vertices:,} vertices)",
        f"solid, influence zones ({binding.n_vertices:,} vertices)",
    )
    return _image_row(images, titles, height=4.8)


def _register_pose(name: str):
    description, number, _ = HUMANOID_POSES[name]

    def figure(
        n_vertices: int = FIGURE_VERTICES,
        wire_vertices: int = 2501,
        azimuth: float | None = None,
        elevation: float = 8.0,
    ):
        return pose_figure(name, n_vertices, wire_vertices, azimuth, elevation)

    figure.__name__ = figure.__qualname__ = f"pose_{name}"
    figure.__doc__ = f"""The humanoid {description}, in wireframe and solid (thesis figure {number}).

    Parameters
    ----------
    n_vertices, wire_vertices : int
        Sizes of the solid and the wireframe humanoid, see :func:`pose_figure`.
    azimuth : float, optional
        Degrees about the vertical; default {HUMANOID_POSES[name][2]:g}.
    elevation : float
        Degrees above the horizontal.

    Returns
    -------
    matplotlib.figure.Figure
    """
    return register(f"pose_{name}", f"Pose of the humanoid: {description}; wireframe and solid", thesis_figure=number)(
        figure
    )


pose_walk = _register_pose("walk")
pose_wave = _register_pose("wave")
pose_cheer = _register_pose("cheer")
pose_squat = _register_pose("squat")
pose_reach = _register_pose("reach")
pose_kick = _register_pose("kick")
pose_side_bend = _register_pose("side_bend")


@register(
    "helix_animation",
    "Skinning is not only for characters: the DNA double helix twisted by a chain "
    "of 12 bones, at four times of its animation",
    thesis_figure=22,
)
def helix_animation(times=(0.0, 0.25, 0.5, 1.5)):
    """Four frames of :func:`skinlab.helix_twist` on :func:`skinlab.models.helix`.

    Parameters
    ----------
    times : sequence of float
        Seconds into the 2-second cycle.

    Returns
    -------
    matplotlib.figure.Figure
    """
    mesh, skeleton = models.helix()
    binding = bind(mesh, skeleton)
    animation = helix_twist(skeleton)
    render = renderer(360, 720)
    camera = render.camera_for(binding, azimuth=10.0, elevation=12.0)
    frames = media.animation_frames(render, binding, skeleton, animation, times, camera=camera, background=_CLEAR)
    posed = skeleton.copy()
    titles = []
    for time in times:
        animation.apply(posed, time)
        top = posed.forward_kinematics().orientations[-1]
        top_twist = math.degrees(2.0 * math.atan2(float(top[2]), float(top[0])))
        titles.append(f"t = {time:g} s\ntop turned {top_twist:+.0f}°")
    return _image_row(frames, titles, height=4.2)


# ----------------------------------------------------------------------- artifacts
def sweep_data(model: str = "tube", twist_degrees=None, bend_degrees=None) -> dict:
    """Twist and bend sweeps of one joint with LBS and DQS (:mod:`skinlab.artifacts`).

    Parameters
    ----------
    model : {"tube", "arm"}
        ``"tube"``: joint ``bone1`` of :func:`skinlab.models.tube`, bent about Z; ``"arm"``:
        the left elbow (``forearm_l``) of a 6000-vertex humanoid, bent about the forearm's
        own X axis.
    twist_degrees, bend_degrees : array_like, optional
        Angles in degrees; default 0..180 and 0..150 in steps of 10.

    Returns
    -------
    dict
        ``{("twist" | "bend", "lbs" | "dqs"): SweepResult}``.
    """
    twist = np.radians(np.arange(0.0, 181.0, 10.0) if twist_degrees is None else twist_degrees)
    bend = np.radians(np.arange(0.0, 151.0, 10.0) if bend_degrees is None else bend_degrees)
    if model == "tube":
        mesh, skeleton = models.tube()
        binding, bone, axis = bind(mesh, skeleton), "bone1", (0.0, 0.0, 1.0)
    elif model == "arm":
        binding, skeleton = _arm_binding()
        bone, axis = "forearm_l", (1.0, 0.0, 0.0)
    else:
        raise ValueError(f"model: expected 'tube' or 'arm', got {model!r}")
    results = {}
    for method in artifacts.SWEEP_METHODS:
        results["twist", method] = artifacts.twist_sweep(binding, skeleton, bone, twist, method=method)
        results["bend", method] = artifacts.bend_sweep(binding, skeleton, bone, bend, method=method, axis=axis)
    return results


@figures.styled
def plot_sweeps(results: dict, fig=None):
    """Plot :func:`sweep_data` results: rows twist and bend; columns area, min radius, volume.

    Parameters
    ----------
    results : dict
        From :func:`sweep_data`.
    fig : matplotlib.figure.Figure, optional
        Draw into this (empty) figure; default a new one.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if fig is None:
        fig, axes = new_figure(2, 3, width=7.2, height=4.8)
    else:
        axes = fig.subplots(2, 3)
    quantities = (
        ("area_ratio", "cross-section area / rest"),
        ("radius_ratio", "min radius / rest"),
        ("volume_ratio", "volume / rest"),
    )
    for row, kind in enumerate(("twist", "bend")):
        for column, (attribute, label) in enumerate(quantities):
            ax = axes[row, column]
            for method in artifacts.SWEEP_METHODS:
                result = results[kind, method]
                ax.plot(
                    result.degrees,
                    getattr(result, attribute),
                    color=_METHOD_COLORS[method],
                    marker="o",
                    markersize=3,
                    label=_METHOD_NAMES[method],
                )
            if kind == "twist" and attribute == "radius_ratio":
                degrees = results[kind, "lbs"].degrees
                ax.plot(
                    degrees,
                    np.abs(np.cos(np.radians(degrees) / 2)),
                    color=PALETTE["muted"],
                    ls=":",
                    lw=1.5,
                    label="|cos(θ/2)|",
                )
            ax.set_ylim(-0.03, 1.08)
            ax.xaxis.set_major_locator(MultipleLocator(45))
            ax.set_xlabel(f"{kind} angle θ (degrees)")
            ax.set_ylabel(label)
    axes[0, 1].legend(loc="lower left")
    return fig


@register(
    "artifact_sweeps_tube",
    "Twisting (top) and bending (bottom) the tube's joint: linear blend "
    "skinning loses area, radius and volume, dual quaternion skinning keeps them",
)
def artifact_sweeps_tube():
    """:func:`plot_sweeps` of :func:`sweep_data` for the tube.

    Returns
    -------
    matplotlib.figure.Figure
    """
    return plot_sweeps(sweep_data("tube"))


@register(
    "artifact_sweeps_arm",
    "Twisting (top) and bending (bottom) the humanoid's left elbow: "
    "the same losses as the tube's with LBS, none with DQS",
)
def artifact_sweeps_arm():
    """:func:`plot_sweeps` of :func:`sweep_data` for the humanoid's arm.

    Returns
    -------
    matplotlib.figure.Figure
    """
    return plot_sweeps(sweep_data("arm"))


@register(
    "blend_collapse",
    "Why blending rotated vectors collapses: halfway between a point and its "
    "rotation by θ lies at distance |cos(θ/2)| from the axis, 0 at 180 degrees",
)
def blend_collapse(angles_degrees=(0.0, 60.0, 120.0, 180.0), n_points: int = 24):
    """A ring of a twisted joint seen along the bone, blended half-and-half by LBS.

    Each ring vertex ``v`` is moved by its two bones to ``v`` (parent, not twisted) and to
    ``R(θ) v`` (twisted bone); linear blend skinning with weights 1/2 puts it at the midpoint
    ``(v + R(θ) v) / 2``, whose distance from the axis is ``|cos(θ/2)| |v|``.

    Parameters
    ----------
    angles_degrees : sequence of float
        Twist angles of the panels.
    n_points : int
        Vertices on the ring.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ring = np.exp(2j * np.pi * np.arange(n_points) / n_points)
    fig = Figure(figsize=(7.2, 4.4))
    grid = fig.add_gridspec(2, len(angles_degrees), height_ratios=(1.0, 0.9))
    handles = []
    for column, degrees in enumerate(angles_degrees):
        ax = fig.add_subplot(grid[0, column])
        turned = ring * np.exp(1j * math.radians(degrees))
        blended = (ring + turned) / 2
        k = n_points // 8
        ax.plot(
            [ring[k].real, turned[k].real],
            [ring[k].imag, turned[k].imag],
            color=PALETTE["joint"],
            lw=0.8,
            marker="o",
            ms=4,
            zorder=3,
        )
        ax.plot(blended[k].real, blended[k].imag, "*", color=PALETTE["joint"], ms=9, zorder=4)
        handles = [
            ax.plot(
                ring.real,
                ring.imag,
                "o",
                color=PALETTE["muted"],
                ms=5.5,
                mfc="none",
                mew=1.0,
                label="v (parent's position)",
            )[0],
            ax.plot(turned.real, turned.imag, "o", color=PALETTE["c2"], ms=2.5, label="R(θ) v (twisted bone's)")[0],
            ax.plot(
                np.append(blended.real, blended.real[0]),
                np.append(blended.imag, blended.imag[0]),
                "-o",
                color=PALETTE["highlight"],
                ms=3,
                lw=1.2,
                label="LBS with weights ½, ½: (v + R(θ) v) / 2",
            )[0],
        ]
        ax.set_aspect("equal")
        ax.set_xlim(-1.15, 1.15)
        ax.set_ylim(-1.15, 1.15)
        ax.set_axis_off()
        ax.set_title(f"θ = {degrees:.0f}°\nradius {abs(math.cos(math.radians(degrees) / 2)):.2f}")
    curve = fig.add_subplot(grid[1, :])
    theta = np.linspace(0.0, 360.0, 361)
    handles.append(
        curve.plot(
            theta, np.abs(np.cos(np.radians(theta) / 2)), color=PALETTE["highlight"], ls="--", label="|cos(θ/2)|"
        )[0]
    )
    curve.set_xlabel("twist θ (degrees)")
    curve.set_ylabel("blended radius / radius")
    curve.xaxis.set_major_locator(MultipleLocator(45))
    curve.legend(handles=handles, loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    return fig


@dataclass(frozen=True, eq=False)
class HelperJointResult:
    """The minimum joint radius of a twisted tube, with and without a helper joint.

    Attributes
    ----------
    angles : numpy.ndarray, shape (m,)
        Total twist of the tube's end, radians.
    method : str
        ``"lbs"`` or ``"dqs"``.
    single : numpy.ndarray, shape (m,)
        Smallest radius at any joint / rest radius, the whole twist at one joint.
    split : numpy.ndarray, shape (m,)
        The same with the twist split evenly over two joints (a helper joint halfway).
    """

    angles: np.ndarray
    method: str
    single: np.ndarray
    split: np.ndarray

    @property
    def degrees(self) -> np.ndarray:
        """The angles in degrees, shape (m,)."""
        return np.degrees(self.angles)


def _joint_radii(binding: Binding, pose, joint_heights, radius: float, method: str) -> float:
    positions = skin(binding, pose, method=method)[0]
    rest = binding.mesh.positions
    smallest = math.inf
    for height in joint_heights:
        ring = np.abs(rest[:, 1] - height) < 1e-9
        smallest = min(smallest, float(np.min(np.hypot(positions[ring, 0], positions[ring, 2]))))
    return smallest / radius


def helper_joint_sweep(angles_degrees=None, method: str = "lbs") -> HelperJointResult:
    """Twist a 3-bone tube's end by each angle, all at one joint or split over two.

    The tube (:func:`skinlab.models.tube` with 3 bones along Y, radius 0.25) keeps
    ``bone0`` still. *Single*: ``bone1`` twists by the whole angle about its axis and
    ``bone2`` follows it. *Split* (the helper joint of the thesis's reference [4]): ``bone1``
    and ``bone2`` each twist by half the angle relative to their parents, so the end turns
    just as far. The twists keep the tube's axis on Y, so a vertex's radius is its distance
    from the Y axis; the result is the smallest over the rings at both joints.

    Parameters
    ----------
    angles_degrees : array_like, optional
        Total twists; default 0..360 in steps of 15.
    method : {"lbs", "dqs"}

    Returns
    -------
    HelperJointResult
    """
    degrees = np.arange(0.0, 361.0, 15.0) if angles_degrees is None else np.asarray(angles_degrees, dtype=np.float64)
    if method not in artifacts.SWEEP_METHODS:
        raise ValueError(f"method: expected one of {artifacts.SWEEP_METHODS}, got {method!r}")
    radius = 0.25
    mesh, skeleton = models.tube(n_bones=3, length=3.0, radius=radius)
    binding = bind(mesh, skeleton)
    joints = (1.0, 2.0)
    single, split = [], []
    for angle in np.radians(degrees):
        posed = skeleton.copy()
        posed.set_rotation("bone1", quat.from_axis_angle(BONE_DIRECTION, angle))
        single.append(_joint_radii(binding, posed.forward_kinematics(), joints, radius, method))
        posed.set_rotation("bone1", quat.from_axis_angle(BONE_DIRECTION, angle / 2))
        posed.set_rotation("bone2", quat.from_axis_angle(BONE_DIRECTION, angle / 2))
        split.append(_joint_radii(binding, posed.forward_kinematics(), joints, radius, method))
    return HelperJointResult(np.radians(degrees), method, np.array(single), np.array(split))


@register(
    "helper_joint",
    "The remedy the thesis cites: a helper joint splits a twist over two joints, "
    "so 180 degrees becomes two 90 degree twists and the limb keeps two thirds of its radius",
)
def helper_joint(result: HelperJointResult | None = None):
    """Smallest joint radius against the total twist, one joint against a helper joint.

    Parameters
    ----------
    result : HelperJointResult, optional
        Default :func:`helper_joint_sweep` with LBS.

    Returns
    -------
    matplotlib.figure.Figure
    """
    result = helper_joint_sweep() if result is None else result
    dqs = helper_joint_sweep(result.degrees, "dqs")
    fig, ax = new_figure(width=6.4, height=3.6)
    ax.plot(result.degrees, result.single, "-o", ms=3, color=PALETTE["highlight"], label="LBS, one twist joint")
    ax.plot(result.degrees, result.split, "-o", ms=3, color=PALETTE["c2"], label="LBS, twist split by a helper joint")
    ax.plot(dqs.degrees, dqs.single, "-", color=PALETTE["c1"], label="DQS, one twist joint")
    ax.axvline(180.0, color=PALETTE["light"], lw=1)
    ax.set_xlabel("total twist of the tube's end (degrees)")
    ax.set_ylabel("smallest joint radius / rest radius")
    ax.set_ylim(-0.03, 1.08)
    ax.xaxis.set_major_locator(MultipleLocator(45))
    ax.legend(loc="lower left")
    return fig


# ------------------------------------------------------------------ interpolation
def interpolation_curves(angle_degrees: float = 160.0, axis=(0.3, 1.0, 0.2), n_samples: int = 201) -> dict:
    """Rotation angle over time between two keys, for the three interpolations.

    One bone, keys at 0 s (identity) and 1 s (``angle_degrees`` about ``axis``, stored as
    ``-q``: the same rotation in the opposite hemisphere, as a key recorded by a program
    might be). :meth:`SkeletonAnimation.sample` then interpolates with slerp, nlerp and
    linear-then-normalise.

    Parameters
    ----------
    angle_degrees : float
        Angle of the second key's rotation (0..180).
    axis : array_like, shape (3,)
        Its axis.
    n_samples : int
        Times sampled in [0, 1] s.

    Returns
    -------
    dict
        ``"time"`` (n_samples,) seconds and, per interpolation name, the angle travelled
        from the first key in degrees, ``2 arccos(q0 . q(t))`` (0..360), shape (n_samples,).
    """
    q1 = quat.from_axis_angle(_unit(axis), math.radians(angle_degrees))
    animation = SkeletonAnimation(["bone"], loop_gap=0.0, times=[0.0, 1.0], rotations=[[quat.identity()], [-q1]])
    time = np.linspace(0.0, 1.0, n_samples)
    curves = {"time": time}
    for interpolation in ("slerp", "nlerp", "linear"):
        q = animation.sample(time, loop=False, interpolation=interpolation)[:, 0]
        curves[interpolation] = np.degrees(2.0 * np.arccos(np.clip(q[:, 0], -1.0, 1.0)))
    return curves


@register(
    "interpolation_angle",
    "Between two keys: slerp turns at constant speed, nlerp on the same path "
    "but faster mid-way, linear-then-normalise takes the long way round when q1 is stored as -q1",
)
def interpolation_angle(angle_degrees: float = 160.0):
    """The angle from the first key (left) and the angular speed (right) over time.

    Parameters
    ----------
    angle_degrees : float
        Rotation between the keys.

    Returns
    -------
    matplotlib.figure.Figure
    """
    curves = interpolation_curves(angle_degrees)
    time = curves["time"]
    fig, (left, right) = new_figure(1, 2, width=7.2, height=3.4)
    styles = {
        "slerp": (PALETTE["c1"], "-", "slerp"),
        "nlerp": (PALETTE["c2"], "--", "nlerp"),
        "linear": (PALETTE["highlight"], "-.", "linear, then normalise"),
    }
    for name, (color, ls, label) in styles.items():
        left.plot(time, curves[name], color=color, ls=ls, label=label)
        right.plot(time[1:-1], np.gradient(curves[name], time)[1:-1], color=color, ls=ls, label=label)
    left.axhline(angle_degrees, color=PALETTE["light"], lw=1)
    left.axhline(360.0 - angle_degrees, color=PALETTE["light"], lw=1)
    left.set_xlabel("time (s)")
    left.set_ylabel("angle turned from key 0 (degrees)")
    left.yaxis.set_major_locator(MultipleLocator(45))
    left.legend(loc="upper left")
    right.set_xlabel("time (s)")
    right.set_ylabel("angular speed (degrees / s)")
    right.set_ylim(bottom=0)
    return fig


# -------------------------------------------------------------------------- speed
@register(
    "speed",
    "Time per frame against model size: the thesis's 2007 PC against this machine, numpy skinning against the shader",
)
def speed_plot(rows=None, repeats: int = 3, vertex_counts=speed.THESIS_VERTEX_COUNTS):
    """The thesis's frame times and this machine's medians against the vertex count (log-log).

    Parameters
    ----------
    rows : sequence of SpeedRow, optional
        From :func:`skinlab.speed.measure_speed`; default: measured now with ``repeats``
        and ``vertex_counts`` (about 10 s for the thesis's six sizes).
    repeats : int
    vertex_counts : sequence of int

    Returns
    -------
    matplotlib.figure.Figure
    """
    rows = speed.measure_speed(vertex_counts, repeats=repeats) if rows is None else list(rows)
    fig, ax = new_figure(width=6.4, height=5.0)
    thesis = speed.THESIS_TABLE
    x = [row.vertices for row in thesis]
    ax.plot(x, [row.ms for row in thesis], "-s", color="black", label="thesis: frame (HD 2400, incl. ~8 ms UI)")
    ax.plot(
        x,
        [row.ms - speed.THESIS_OVERHEAD_MS for row in thesis],
        ":s",
        color=PALETTE["muted"],
        ms=4,
        label="thesis: frame minus ~8 ms UI",
    )
    styles = {
        "gpu_frame": (PALETTE["c1"], "-o"),
        "gpu_skin": (PALETTE["quaternion_fixed"], "--o"),
        "gpu_frame_dqs": (PALETTE["product"], "-D"),
        "gpu_skin_dqs": (PALETTE["product"], ":D"),
        "numpy_lbs": (PALETTE["highlight"], "-^"),
        "numpy_dqs": (PALETTE["c2"], "--^"),
    }
    mine = [row.vertices for row in rows]
    for method, (color, style) in styles.items():
        if any(method in row.timings for row in rows):
            label = f"here: {speed.METHOD_LABELS[method]}"
            if method.startswith("gpu_frame") and rows:
                label += f" ({rows[0].size[0]} x {rows[0].size[1]})"
            ax.plot(mine, [row.ms(method) for row in rows], style, color=color, ms=4, label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ticks = sorted(set(x) | set(mine))
    ax.set_xticks(ticks, [f"{n:,}" for n in ticks], rotation=30, fontsize=8)
    ax.minorticks_off()
    ax.set_xlabel("vertices")
    ax.set_ylabel("milliseconds (median)")
    ax.axhline(1000.0 / 60.0, color=PALETTE["light"], lw=1)
    ax.annotate(
        "60 fps",
        (ticks[-1], 1000.0 / 60.0),
        textcoords="offset points",
        xytext=(-30, 3),
        fontsize=8,
        color=PALETTE["muted"],
    )
    fig.legend(loc="outside lower center", ncols=2, fontsize=7.5)
    return fig
