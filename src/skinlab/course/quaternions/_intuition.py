"""Notebook 02's pictures of one rotation: a bone turned by ``q (0, v) q*``, the two half
angles of the sandwich, and the double cover (``q`` and ``-q``, the belt trick).

Figures ``quaternion_rotation_3d``, ``sandwich_half_angle`` and ``double_cover``, the belt-trick
animation :func:`belt_trick_frames`, and :func:`draw_bone` (the bone solid the gimbal figures
draw too). Part of :mod:`skinlab.course.quaternions`, which re-exports its public names.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from skinlab.core import quaternion as quat
from skinlab.core.validation import check_int, check_real
from skinlab.course._style import PALETTE, axes_3d, figure, new_figure


def _bone_solid(length: float = 1.0, width: float = 0.14):
    """Octahedral "bone" along +y like a modelling program draws it: (6, 3) corners, 8 faces."""
    w = width * length
    corners = np.array(
        [
            [0, 0, 0],
            [w, 0.2 * length, 0],
            [0, 0.2 * length, w],
            [-w, 0.2 * length, 0],
            [0, 0.2 * length, -w],
            [0, length, 0],
        ],
        dtype=np.float64,
    )
    faces = [(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 1), (5, 2, 1), (5, 3, 2), (5, 4, 3), (5, 1, 4)]
    return corners, faces


@figure(
    "quaternion_rotation_3d", "A bone rotated by the unit quaternion q = (cos θ/2, sin θ/2 · axis) with v' = q v q*"
)
def quaternion_rotation_3d(axis=(1.0, -0.5, 1.0), angle=math.radians(80)) -> Figure:
    """A bone-shaped solid rotated about ``axis`` by ``angle`` with :func:`skinlab.quaternion.rotate`.

    The faces on the bone's +x side are orange and on its -x side blue, so a twist about the
    bone's own axis is visible. The rest pose is drawn grey, the rotation axis dashed.

    Parameters
    ----------
    axis : array_like, shape (3,)
        Rotation axis ``(x, y, z)``, any non-zero length.
    angle : float
        Angle in radians (right-hand rule about ``axis``).

    Returns
    -------
    matplotlib.figure.Figure
        One 3D axes labelled x, y, z; the title shows ``q`` as ``(s, x, y, z)``.
    """
    angle = check_real(angle, "angle")
    q = quat.from_axis_angle(axis, angle)
    unit_axis = quat.normalize(np.concatenate([[0.0], np.asarray(axis, dtype=np.float64)]))[1:]
    corners, faces = _bone_solid()
    fig, ax = new_figure(width=5.6, height=5.4, projection="3d")
    axes_3d(ax, 1.1)
    for name, direction in zip("xyz", np.eye(3)):
        ax.plot(*np.stack([np.zeros(3), 0.9 * direction]).T, color=PALETTE[name], lw=1.2)
        ax.text(*(0.98 * direction), name, color=PALETTE[name])
    ax.add_collection3d(
        Poly3DCollection(
            [corners[list(f)] for f in faces],
            facecolors=PALETTE["light"],
            edgecolors=PALETTE["muted"],
            alpha=0.35,
            linewidths=0.6,
        )
    )
    draw_bone(ax, q)
    ax.plot(*np.stack([-1.05 * unit_axis, 1.05 * unit_axis]).T, ls="--", color=PALETTE["axis"], lw=1.8)
    ax.text(*(1.08 * unit_axis), "axis", color=PALETTE["axis"])
    s, x, y, z = q
    ax.set_title(f"θ = {math.degrees(angle):.0f}°   q = ({s:.3f}, {x:.3f}, {y:.3f}, {z:.3f})")
    return fig


def draw_bone(ax, q, faces_alpha: float = 0.9) -> None:
    """The bone solid of :func:`quaternion_rotation_3d` rotated by ``q`` (4,), +x faces orange."""
    corners, faces = _bone_solid()
    rotated = quat.rotate(corners, q)
    side_colours = [PALETTE["c2"], PALETTE["c1"], PALETTE["c1"], PALETTE["c2"]] * 2
    ax.add_collection3d(
        Poly3DCollection(
            [rotated[list(f)] for f in faces],
            facecolors=side_colours,
            edgecolors=PALETTE["joint"],
            alpha=faces_alpha,
            linewidths=0.6,
        )
    )


def sandwich_steps(angle: float = math.radians(90), axis=(0.0, 1.0, 0.0), v=(1.0, 0.0, 0.0)) -> dict:
    """The two halves of ``q (0, v) q*`` for ``v`` perpendicular to the axis: each turns it by half.

    Parameters
    ----------
    angle : float
        Rotation angle θ in radians.
    axis : array_like, shape (3,)
        Rotation axis ``n`` (normalized here).
    v : array_like, shape (3,)
        A vector; its part perpendicular to ``axis`` is used.

    Returns
    -------
    dict
        ``"q"`` (4,) ``(cos θ/2, sin θ/2 n)``; ``"v"`` (3,) the perpendicular vector;
        ``"left"`` (4,) ``q (0, v)``; ``"sandwich"`` (4,) ``q (0, v) q*``; ``"left_angle"`` and
        ``"sandwich_angle"`` (radians), how far the vector parts are turned from ``v`` about ``n``.
    """
    angle = check_real(angle, "angle")
    n = quat.normalize(np.concatenate([[0.0], np.asarray(axis, dtype=np.float64)]), "axis")[1:]
    v = np.asarray(v, dtype=np.float64)
    v = v - (v @ n) * n
    if np.linalg.norm(v) < 1e-12:
        raise ValueError("v: must not be parallel to axis")
    q = quat.from_axis_angle(n, angle)
    left = quat.multiply(q, np.concatenate([[0.0], v]))
    sandwich = quat.multiply(left, quat.conjugate(q))

    def turned(u):
        return float(np.arctan2(np.cross(v, u) @ n, v @ u))

    return {
        "q": q,
        "v": v,
        "left": left,
        "sandwich": sandwich,
        "left_angle": turned(left[1:]),
        "sandwich_angle": turned(sandwich[1:]),
    }


@figure("sandwich_half_angle", "Why q = (cos θ/2, sin θ/2 n): q (0, v) turns v by θ/2, the q* on the right by θ/2 more")
def sandwich_half_angle(angle=math.radians(120)) -> Figure:
    """Top view (down the axis ``n = y``) of ``v``, the vector part of ``q (0, v)`` and of ``q (0, v) q*``.

    Parameters
    ----------
    angle : float
        Rotation angle θ in radians.

    Returns
    -------
    matplotlib.figure.Figure
        One 2D axes in the z-x plane seen from +y; the title gives both turned angles.
    """
    steps = sandwich_steps(angle)
    fig, ax = new_figure(width=5.0, height=5.0)
    for vector, colour, label in (
        (steps["v"], PALETTE["muted"], "v"),
        (steps["left"][1:], PALETTE["c1"], "vector part of q (0, v)"),
        (steps["sandwich"][1:], PALETTE["c2"], "q (0, v) q*"),
    ):
        # seen from +y with x to the right, z points down the page
        x, z = vector[0], vector[2]
        ax.annotate("", (x, -z), (0, 0), arrowprops=dict(arrowstyle="-|>", color=colour, lw=2.2))
        ax.plot([], [], color=colour, lw=2.2, label=label)
    ax.text(0, 0, " n = y (towards you)", va="bottom", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, 1.3)
    ax.set_ylim(-1.3, 1.3)
    ax.set_xlabel("x")
    ax.set_ylabel("−z")
    ax.legend(loc="lower left")
    ax.set_title(
        f"θ = {math.degrees(angle):.0f}°: q (0, v) turns v by {math.degrees(steps['left_angle']):.0f}°, "
        f"the sandwich by {math.degrees(steps['sandwich_angle']):.0f}°"
    )
    return fig


def belt_rotations(turn: float, untwist: float = 0.0, n_points: int = 25) -> np.ndarray:
    """Orientations along a belt from a fixed wall (s = 0) to a plate (s = 1), the plate turned by ``turn`` about y.

    With ``untwist = 0`` the belt point at ``s`` is turned by ``s * turn`` about the belt's axis
    ``y``: its quaternions ``(cos(s turn / 2), sin(s turn / 2) y)`` run along a great circle of
    the unit quaternions from 1 to ``q(turn)``. For a 720° turn that path is a closed loop
    (``q(720°) = 1``) and ``untwist`` in [0, 1] shrinks it, through smaller circles on the unit
    sphere that all start and end at 1, to the constant path: the belt untwists while both
    ends stay put (the plate's rotation stays the identity). For a 360° turn the path ends at
    ``-1``, so no deformation with fixed ends exists; ``untwist`` then only tips the axis of
    the half circle from 1 to -1 (through z): the twist moves but stays.

    Parameters
    ----------
    turn : float
        The plate's rotation angle, radians: ``2π`` (360°) or ``4π`` (720°) for ``untwist > 0``.
    untwist : float
        Fraction of the deformation, 0 (the plain twist) to 1.
    n_points : int
        Points along the belt.

    Returns
    -------
    numpy.ndarray, shape (n_points, 4)
        Unit quaternions, w-first, from the wall (row 0) to the plate (last row).
    """
    turn = check_real(turn, "turn")
    untwist = check_real(untwist, "untwist")
    n_points = check_int(n_points, "n_points", 2, 10_000)
    if not 0.0 <= untwist <= 1.0:
        raise ValueError(f"untwist: expected a fraction in [0, 1], got {untwist}")
    s = np.linspace(0.0, 1.0, n_points)[:, None]
    one, m, n = np.eye(4)[0], np.eye(4)[3], np.eye(4)[2]  # 1, the pure unit z, the belt axis y
    if untwist == 0.0:
        return quat.from_axis_angle(n[1:], s[:, 0] * turn)
    if math.isclose(turn, 4 * math.pi):
        rho = (1.0 - untwist) * math.pi / 2
        centre = math.cos(rho) * one + math.sin(rho) * m
        e1 = math.sin(rho) * one - math.cos(rho) * m
        circle = np.cos(2 * math.pi * s) * e1 + np.sin(2 * math.pi * s) * n
        return quat.normalize(math.cos(rho) * centre + math.sin(rho) * circle)
    if math.isclose(turn, 2 * math.pi):
        tip = untwist * math.pi / 2
        axis = math.cos(tip) * n + math.sin(tip) * m
        return np.cos(math.pi * s) * one + np.sin(math.pi * s) * axis
    raise ValueError(f"turn: the belt can be deformed only for 360° or 720° (2π or 4π), got {turn:.4g}")


def _draw_belt(ax, rotations: np.ndarray, width: float = 0.35) -> None:
    """A belt along y from 0 to 1: its cross-line at each point is that point's rotated x, patches between."""
    s = np.linspace(0.0, 1.0, len(rotations))
    centre = np.stack([np.zeros_like(s), s, np.zeros_like(s)], axis=1)
    across = 0.5 * width * quat.rotate(np.array([1.0, 0.0, 0.0]), rotations)
    left, right = centre - across, centre + across
    faces = [np.array([left[i], right[i], right[i + 1], left[i + 1]]) for i in range(len(s) - 1)]
    facing = quat.rotate(np.array([0.0, 0.0, 1.0]), rotations)[:-1, 2]
    colours = [PALETTE["c2"] if f >= 0 else PALETTE["c1"] for f in facing]
    ax.add_collection3d(Poly3DCollection(faces, facecolors=colours, edgecolors=PALETTE["joint"], linewidths=0.3))
    plate = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], dtype=np.float64) * 0.3
    plate = quat.rotate(plate, rotations[-1]) + centre[-1]
    ax.add_collection3d(Poly3DCollection([plate], facecolors=PALETTE["light"], edgecolors=PALETTE["joint"]))
    wall = np.array([[-0.4, 0, -0.4], [0.4, 0, -0.4], [0.4, 0, 0.4], [-0.4, 0, 0.4]])
    ax.add_collection3d(Poly3DCollection([wall], facecolors=PALETTE["muted"], alpha=0.5))
    axes_3d(ax, 0.6, centre=(0.0, 0.5, 0.0))


def _belt_title(turn_degrees: float, rotations: np.ndarray) -> str:
    s, x, y, z = np.round(rotations[-1]) + 0.0
    return f"plate turned {turn_degrees:.0f}°\nplate q = ({s:.0f}, {x:.0f}, {y:.0f}, {z:.0f})"


@figure(
    "double_cover",
    "The double cover: q and −q are one rotation; a belt turned 360° stays twisted, one turned 720° untwists",
)
def double_cover(untwist: float = 0.5) -> Figure:
    """Left, ``q(φ) = (cos φ/2, sin φ/2 n)`` against the angle φ; right, belts turned 360° and 720°.

    Parameters
    ----------
    untwist : float
        How far both belts are deformed (see :func:`belt_rotations`), 0 to 1.

    Returns
    -------
    matplotlib.figure.Figure
        A 2D axes (the scalar part ``s`` and ``sin φ/2``, φ from 0 to 720°)
        and two 3D axes (the 360° and the 720° belt).
    """
    fig = Figure(figsize=(11.0, 4.2))
    ax = fig.add_subplot(1, 3, 1)
    phi = np.linspace(0.0, 720.0, 361)
    ax.plot(phi, np.cos(np.radians(phi) / 2), color=PALETTE["c1"], label="s = cos φ/2")
    ax.plot(phi, np.sin(np.radians(phi) / 2), color=PALETTE["c2"], label="sin φ/2, with v = sin φ/2 · n")
    for degrees, text in ((0, "q = 1"), (360, "q = −1\n(same rotation)"), (720, "q = 1")):
        ax.axvline(degrees, color=PALETTE["muted"], lw=0.8, ls=":")
        ax.annotate(text, (degrees, np.cos(np.radians(degrees) / 2)), textcoords="offset points", xytext=(4, 6))
    ax.set_xticks([0, 180, 360, 540, 720])
    ax.set_xlabel("rotation angle φ about n (°)")
    ax.set_ylim(-1.35, 1.35)
    ax.legend(loc="lower left")
    ax.set_title("one turn of the rotation, half a turn of q")
    for k, degrees in enumerate((360, 720)):
        ax3 = fig.add_subplot(1, 3, k + 2, projection="3d")
        ax3.view_init(elev=18, azim=35, vertical_axis="y")
        rotations = belt_rotations(math.radians(degrees), untwist)
        _draw_belt(ax3, rotations)
        ax3.set_title(_belt_title(degrees, rotations) + f", deformed {untwist:.0%}")
    return fig


def belt_trick_frames(n_frames: int = 48, width: float = 7.0, height: float = 3.8, dpi: int = 72) -> list:
    """Frames of the belt (plate) trick: both plates turn, then both belts are deformed with fixed ends.

    The first half of the frames turns the plates from 0 to 360° (left) and 720° (right);
    the second half runs :func:`belt_rotations`' ``untwist`` from 0 to 1 with the plates
    still: the 720° belt comes out flat, the 360° one keeps its twist.

    Parameters
    ----------
    n_frames : int
        Number of frames, at least 2.
    width, height : float
        Frame size in inches.
    dpi : int
        Pixels per inch.

    Returns
    -------
    list of numpy.ndarray, each shape (height * dpi, width * dpi, 4), uint8
        RGBA frames for :func:`skinlab.render.media.save_gif`.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    n_frames = check_int(n_frames, "n_frames", 2, 10_000)
    turning = n_frames // 2
    frames = []
    for k in range(n_frames):
        fig = Figure(figsize=(width, height), dpi=dpi)
        canvas = FigureCanvasAgg(fig)
        for column, degrees in enumerate((360, 720)):
            ax = fig.add_subplot(1, 2, column + 1, projection="3d")
            ax.view_init(elev=18, azim=35, vertical_axis="y")
            if k < turning:
                done = k / max(turning - 1, 1)
                rotations = belt_rotations(math.radians(degrees * done), 0.0)
                title = _belt_title(degrees * done, rotations)
            else:
                untwist = (k - turning) / max(n_frames - turning - 1, 1)
                rotations = belt_rotations(math.radians(degrees), untwist)
                title = _belt_title(degrees, rotations) + f"\nends fixed, belt moved {untwist:.0%}"
            _draw_belt(ax, rotations)
            ax.set_title(title, fontsize=9)
        canvas.draw()
        frames.append(np.asarray(canvas.buffer_rgba()).copy())
    return frames
