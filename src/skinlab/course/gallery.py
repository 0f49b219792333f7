"""The thesis's figures 13 to 22, which no notebook draws: the bound humanoid, posing it, the pose gallery, the helix.

Figures ``humanoid_bound`` (13), ``humanoid_posing`` (14), ``pose_walk``, ``pose_wave``,
``pose_cheer``, ``pose_squat``, ``pose_reach``, ``pose_kick``, ``pose_side_bend`` (15-21,
each :func:`pose_figure` of one of :data:`HUMANOID_POSES`) and ``helix_animation`` (22).
The poses are built by :func:`humanoid_pose` from world-space aims
(:func:`skinlab.core.posing.aim_bones`).
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core.animation import helix_twist
from skinlab.core.binding import bind
from skinlab.core.posing import aim_bones
from skinlab.core.skeleton import Skeleton
from skinlab.core.skinning import skin
from skinlab.course._rendered import CLEAR, FIGURE_VERTICES, camera_for_points, humanoid_binding, image_row, renderer
from skinlab.course._style import figure, styled
from skinlab.models import shapes as models
from skinlab.models.clips import walk_cycle, wave
from skinlab.render import media

_X, _Y, _Z = np.eye(3)


def _mirror(aims: dict) -> dict:
    """Left-side aims copied to the right side (x negated)."""
    mirrored = dict(aims)
    for name, direction in aims.items():
        if name.endswith("_l"):
            mirrored[name[:-2] + "_r"] = np.asarray(direction, dtype=np.float64) * [-1.0, 1.0, 1.0]
    return mirrored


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


_POSE_AIMS = {
    "cheer": (
        _mirror({"upper_arm_l": (0.45, 1.0, 0.1), "forearm_l": (0.2, 1.0, 0.25)}),
        {"head": (_X, -12.0)},
    ),
    "squat": (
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
    ),
    "reach": (
        {
            "upper_arm_r": (-0.15, 0.35, 1.0),
            "forearm_r": (-0.05, 0.4, 1.0),
            "upper_arm_l": (0.35, -1.0, -0.05),
            "forearm_l": (0.3, -1.0, 0.25),
            "thigh_r": (-0.1, -1.0, -0.2),
        },
        {"chest": (_Y, 25.0), "spine": (_X, 10.0)},
    ),
    "kick": (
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
    ),
    "side_bend": (
        {
            "upper_arm_l": (-0.05, 1.0, 0.05),
            "forearm_l": (-0.75, 0.65, 0.05),
            "upper_arm_r": (-0.35, -1.0, 0.05),
            "forearm_r": (-0.1, -1.0, 0.3),
        },
        {"spine": (_Z, 14.0), "chest": (_Z, 14.0), "neck": (_Z, -10.0)},
    ),
}
"""Pose name -> (world-space aims of bones, twists ``{bone: (axis, degrees)}``) of
:func:`skinlab.core.posing.aim_bones`, for the poses of :data:`HUMANOID_POSES` that are not a
frame of an animation."""

_ROOT_DROPS = {"squat": 0.36}
"""Pose name -> how far (metres) the pose lowers the root."""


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
    aims, twists = _POSE_AIMS[name]
    posed = aim_bones(skeleton, aims, twists)
    if name in _ROOT_DROPS:
        posed.root_position = skeleton.root_position - [0.0, _ROOT_DROPS[name], 0.0]
    return posed


@figure(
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
        render.render(binding, camera=render.camera_for(binding, azimuth=azimuth, elevation=5.0), background=CLEAR)
        for azimuth in (15.0, 195.0)
    ]
    return image_row(images, ("front", "back"), height=3.4)


@figure(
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
        render.render(binding, camera=camera, color=("weight", "forearm_l"), show_bones=True, background=CLEAR),
        render.render(
            binding, posed.forward_kinematics(), camera=camera, color="influence", show_bones=True, background=CLEAR
        ),
    ]
    return image_row(images, ("weight of forearm_l (rest pose)", "posed: bones and mesh"), height=3.4)


@styled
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
    camera = camera_for_points(positions, render, azimuth, elevation)
    images = [
        render.render(wire_binding, pose, camera=camera, color="plain", wireframe="only", background=CLEAR),
        render.render(binding, pose, camera=camera, color="influence", background=CLEAR),
    ]
    titles = (
        f"wireframe ({wire_binding.n_vertices:,} vertices)",
        f"solid, influence zones ({binding.n_vertices:,} vertices)",
    )
    return image_row(images, titles, height=4.8)


def _pose(name: str):
    description, number, _ = HUMANOID_POSES[name]

    def pose(
        n_vertices: int = FIGURE_VERTICES,
        wire_vertices: int = 2501,
        azimuth: float | None = None,
        elevation: float = 8.0,
    ):
        return pose_figure(name, n_vertices, wire_vertices, azimuth, elevation)

    pose.__name__ = pose.__qualname__ = f"pose_{name}"
    pose.__doc__ = f"""The humanoid {description}, in wireframe and solid (thesis figure {number}).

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
    return figure(f"pose_{name}", f"Pose of the humanoid: {description}; wireframe and solid", thesis_figure=number)(
        pose
    )


pose_walk = _pose("walk")
pose_wave = _pose("wave")
pose_cheer = _pose("cheer")
pose_squat = _pose("squat")
pose_reach = _pose("reach")
pose_kick = _pose("kick")
pose_side_bend = _pose("side_bend")


@figure(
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
    frames = media.animation_frames(render, binding, skeleton, animation, times, camera=camera, background=CLEAR)
    posed = skeleton.copy()
    titles = []
    for time in times:
        animation.apply(posed, time)
        top = posed.forward_kinematics().orientations[-1]
        top_twist = math.degrees(2.0 * math.atan2(float(top[2]), float(top[0])))
        titles.append(f"t = {time:g} s\ntop turned {top_twist:+.0f}°")
    return image_row(frames, titles, height=4.2)
