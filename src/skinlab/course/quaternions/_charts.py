"""Notebook 02's maps of many rotations: slerp on the unit sphere of R^4 seen by stereographic
projection, and Euler angles with their gimbal lock.

Figures ``slerp_stereographic`` and ``gimbal_lock``, :func:`stereographic`, :func:`gimbal_axes`
and :func:`gimbal_view` (the figure of :class:`skinlab.ui.EulerQuaternionPanel`). Part of
:mod:`skinlab.course.quaternions`, which re-exports its public names.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from skinlab.core import quaternion as quat
from skinlab.core.validation import check_int, check_real
from skinlab.course._style import PALETTE, axes_3d, figure, new_figure
from skinlab.course.quaternions._intuition import draw_bone


# ---------------------------------------------------------------- slerp on the unit sphere of R^4
def stereographic(q) -> np.ndarray:
    """Stereographic projection of unit quaternions to 3D from the pole ``-1``: ``v / (1 + s)``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions ``(s, x, y, z)`` (normalized here), not ``-1`` itself.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``1`` goes to the origin, the 180° rotations (``s = 0``) to the unit sphere, ``-q`` to
        the inversion ``-p / |p|²`` of ``q``'s image ``p``; great circles go to circles or lines.
    """
    q = quat.normalize(q)
    return q[..., 1:] / (1.0 + q[..., :1])


@figure(
    "slerp_stereographic",
    "Slerp runs along a great circle of the unit quaternions (stereographic projection to 3D, from −1)",
)
def slerp_stereographic(q0=None, q1=None, n_steps: int = 9) -> Figure:
    """The slerp arc from ``q0`` to ``q1`` and the long way to ``-q1``, projected by :func:`stereographic`.

    Parameters
    ----------
    q0, q1 : array_like, shape (4,), optional
        Unit quaternions, w-first; default 100° about x and 120° about (0.3, 1, 0.5).
    n_steps : int
        Equal steps of t drawn as dots (slerp, evenly spaced in angle) and as rings (nlerp, the
        same arc at an uneven speed).

    Returns
    -------
    matplotlib.figure.Figure
        One 3D axes; the unit sphere drawn is the image of the 180° rotations.
    """
    q0 = quat.from_axis_angle((1.0, 0.0, 0.0), math.radians(100)) if q0 is None else quat.normalize(q0, "q0")
    q1 = quat.from_axis_angle((0.3, 1.0, 0.5), math.radians(120)) if q1 is None else quat.normalize(q1, "q1")
    n_steps = check_int(n_steps, "n_steps", 2, 1000)
    fig, ax = new_figure(width=6.4, height=6.0, projection="3d")
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 25), np.linspace(0, np.pi, 13))
    ax.plot_wireframe(
        np.cos(u) * np.sin(v), np.cos(v), np.sin(u) * np.sin(v), color=PALETTE["light"], lw=0.5, rstride=1, cstride=1
    )
    fine = np.linspace(0.0, 1.0, 200)
    arc = stereographic(quat.slerp(q0, q1, fine))
    ax.plot(*arc.T, color=PALETTE["c1"], lw=2.2, label="slerp q0 → q1 (the short way)")
    # the long way: the same great circle on to -q1, cut where it runs off towards the pole -1
    far = _great_arc(q0, -q1, fine)
    far = far[np.linalg.norm(far, axis=1) < 2.5]
    ax.plot(*far.T, color=PALETTE["c2"], lw=1.6, ls="--", label="q0 → −q1 (the long way, same rotations)")
    t = np.linspace(0.0, 1.0, n_steps)
    ax.scatter(*stereographic(quat.slerp(q0, q1, t)).T, color=PALETTE["c1"], s=22, label="slerp, equal t")
    ax.scatter(
        *stereographic(quat.nlerp(q0, q1, t)).T,
        facecolors="none",
        edgecolors=PALETTE["joint"],
        s=60,
        label="nlerp, equal t",
    )
    for q, name in ((q0, "q0"), (q1, "q1"), (-q1, "−q1"), (quat.identity(), "1 (identity)")):
        ax.scatter(*stereographic(q), color=PALETTE["joint"], s=8)
        ax.text(*stereographic(q), f" {name}", fontsize=10)
    axes_3d(ax, 1.6)
    ax.legend(loc="upper left", fontsize=8)
    return fig


def _great_arc(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Stereographic image of the great-circle arc from ``q0`` to ``q1`` without the shortest-path flip."""
    omega = math.acos(float(np.clip(q0 @ q1, -1.0, 1.0)))
    points = (np.sin((1 - t) * omega)[:, None] * q0 + np.sin(t * omega)[:, None] * q1) / math.sin(omega)
    keep = points[:, 0] > -0.999
    return stereographic(points[keep])


# ---------------------------------------------------------------- Euler angles and gimbal lock
def gimbal_axes(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """The world axes that the yaw, pitch and roll sliders turn about, at these Euler angles.

    For ``R = R_y(yaw) R_x(pitch) R_z(roll)`` (:func:`skinlab.quaternion.from_euler`), changing
    yaw turns about ``y``, pitch about ``R_y(yaw) x`` and roll about ``R_y(yaw) R_x(pitch) z``.

    Parameters
    ----------
    yaw, pitch, roll : float
        Radians.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
        Rows: the unit yaw, pitch and roll axes ``(x, y, z)``. At ``pitch = ±90°`` the first
        and last rows are parallel: gimbal lock.
    """
    yaw, pitch = check_real(yaw, "yaw"), check_real(pitch, "pitch")
    check_real(roll, "roll")
    q_yaw = quat.from_euler(yaw, 0.0, 0.0)
    q_pitch = quat.from_euler(yaw, pitch, 0.0)
    return np.stack(
        [np.array([0.0, 1.0, 0.0]), quat.rotate([1.0, 0.0, 0.0], q_yaw), quat.rotate([0.0, 0.0, 1.0], q_pitch)]
    )


_GIMBAL_COLOURS = ("y", "x", "z")


def gimbal_view(rotation=None, euler=None) -> Figure:
    """A bone rotated by ``rotation``, and the three axes its Euler sliders turn about.

    The figure :class:`skinlab.ui.EulerQuaternionPanel` shows.

    Parameters
    ----------
    rotation : array_like, shape (4,), optional
        Unit quaternion, w-first; default ``from_euler(*euler)``.
    euler : array_like, shape (3,), optional
        ``(yaw, pitch, roll)`` in radians describing the same rotation; default
        :func:`skinlab.quaternion.to_euler` of ``rotation``.

    Returns
    -------
    matplotlib.figure.Figure
        One 3D axes; the title shows ``q`` and the Euler angles, and says when two axes
        coincide.
    """
    if rotation is None and euler is None:
        rotation = quat.identity()
    euler = quat.to_euler(rotation) if euler is None else np.asarray(euler, dtype=np.float64)
    rotation = quat.from_euler(*euler) if rotation is None else quat.normalize(rotation, "rotation")
    fig, ax = new_figure(width=5.0, height=5.0, projection="3d")
    axes_3d(ax, 1.1)
    draw_bone(ax, rotation)
    axes = gimbal_axes(*euler)
    for axis, name, colour in zip(axes, ("yaw", "pitch", "roll"), _GIMBAL_COLOURS):
        ax.plot(*np.stack([-axis, axis]).T, color=PALETTE[colour], lw=2.0, ls="--")
        ax.text(*(1.05 * axis), name, color=PALETTE[colour])
    locked = abs(float(axes[0] @ axes[2])) > 1.0 - 1e-6
    s, x, y, z = rotation
    yaw, pitch, roll = np.degrees(euler)
    title = f"q = ({s:.2f}, {x:.2f}, {y:.2f}, {z:.2f})\nyaw {yaw:.0f}°, pitch {pitch:.0f}°, roll {roll:.0f}°"
    if locked:
        title += "\ngimbal lock: yaw and roll turn about the same axis"
    ax.set_title(title, fontsize=10)
    return fig


@figure(
    "gimbal_lock",
    "Gimbal lock: at pitch 90° the yaw and roll sliders sweep the bone along the same circle",
)
def gimbal_lock(free_pitch=math.radians(30)) -> Figure:
    """Paths of the bone's tip as yaw or roll sweeps a full turn, at ``free_pitch`` and at 90°.

    Parameters
    ----------
    free_pitch : float
        Pitch of the left panel, radians (the right panel is at 90°).

    Returns
    -------
    matplotlib.figure.Figure
        Two 3D axes with the tip paths (yaw swept with roll 0, roll swept with yaw 0) and the
        bone at yaw = roll = 0.
    """
    free_pitch = check_real(free_pitch, "free_pitch")
    fig, axes = new_figure(1, 2, width=10.0, height=5.0, projection="3d")
    sweep = np.linspace(-np.pi, np.pi, 121)
    tip = np.array([0.0, 1.0, 0.0])
    for ax, pitch in zip(axes, (free_pitch, math.pi / 2)):
        axes_3d(ax, 1.1)
        draw_bone(ax, quat.from_euler(0.0, pitch, 0.0), faces_alpha=0.6)
        yaw_path = quat.rotate(tip, quat.from_euler(sweep, pitch, 0.0))
        roll_path = quat.rotate(tip, quat.from_euler(0.0, pitch, sweep))
        ax.plot(*yaw_path.T, color=PALETTE["y"], lw=3.0, label="sweep yaw")
        ax.plot(*roll_path.T, color=PALETTE["z"], lw=1.6, ls="--", label="sweep roll")
        ax.set_title(f"pitch {math.degrees(pitch):.0f}°")
        ax.legend(loc="upper left")
    return fig
