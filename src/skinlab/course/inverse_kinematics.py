"""Notebook 09, inverse kinematics: its figures and its two checked exercises.

Figures (listed in :data:`skinlab.course.registry.FIGURE_FUNCTIONS`, drawn by ``skinlab
figures``): ``ik_two_bone`` (the law-of-cosines construction), ``ik_ccd_steps`` and
``ik_fabrik_steps`` (the solvers iteration by iteration on a planar chain) and
``ik_knee_limits`` (a leg reaching forwards with and without the knee's hinge limit).

Exercises: ``ccd_step`` (one CCD turn of a planar chain) and ``knee_angle`` (the knee's bend
from the law of cosines). Their checkers reject a function that calls skinlab's inverse
kinematics (:mod:`skinlab.core.ik`, listed in :data:`_IK`, and the rest of the package)
instead of computing the answer, both by reading its code and while it runs
(:mod:`skinlab.course._checking`).
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from skinlab.core import ik
from skinlab.core.ik import solvers
from skinlab.core.posing import planar_chain
from skinlab.course._checking import agree, exercise, make_cases, run
from skinlab.course._style import PALETTE, figure, new_figure
from skinlab.course.bone_chains import draw_chain_2d

__all__ = [
    "ik_two_bone",
    "ik_ccd_steps",
    "ik_fabrik_steps",
    "ik_knee_limits",
    "check_ccd_step",
    "check_knee_angle",
]


# ------------------------------------------------------------------------ figures
def _frame(ax, poses, margin: float = 0.35) -> None:
    """Equal-aspect limits of ``ax`` around every joint of ``poses``, with ``margin``."""
    points = np.concatenate([np.vstack([p.heads[:, :2], p.tails[:, :2]]) for p in poses])
    low, high = points.min(axis=0) - margin, points.max(axis=0) + margin
    half = 0.5 * float(np.max(high - low))
    centre = 0.5 * (low + high)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y (up)")


def _solve_frames(method: str, angles, lengths, target, frames: int):
    """Poses of a planar chain after 0, 1, ..., ``frames - 1`` iterations of ``method``."""
    poses = []
    for n in range(frames):
        skeleton = planar_chain(angles, lengths)
        if n:
            ik.solve(skeleton, skeleton.names[-1], target, method=method, iterations=n, tolerance=1e-12)
        poses.append(skeleton.forward_kinematics())
    return poses


def _steps_figure(method: str, frames: int) -> Figure:
    angles, lengths = (0.2, 0.3, 0.3, 0.2), (1.0, 0.8, 0.7, 0.5)
    target = np.array([-1.6, 1.4, 0.0])
    poses = _solve_frames(method, angles, lengths, target, frames)
    fig, axes = new_figure(1, frames, width=2.6 * frames, height=3.0)
    for n, (ax, pose) in enumerate(zip(axes.ravel(), poses)):
        if n:
            draw_chain_2d(ax, poses[n - 1], color=PALETTE["muted"], alpha=0.35, labels=False)
        draw_chain_2d(ax, pose, labels=False)
        ax.plot(*target[:2], marker="x", markersize=10, color=PALETTE["highlight"], mew=2.5)
        _frame(ax, poses)
        error = np.linalg.norm(pose.tails[-1] - target)
        ax.set_title(
            f"start, error {error:.3f}" if n == 0 else f"{n} iteration{'s' if n > 1 else ''}, error {error:.3f}"
        )
    return fig


@figure("ik_ccd_steps", "CCD iteration by iteration: each joint, end first, turns the end towards the target")
def ik_ccd_steps(frames: int = 5) -> Figure:
    """A planar four-bone chain after 0 to ``frames - 1`` CCD iterations (the previous pose in grey).

    Returns
    -------
    matplotlib.figure.Figure
    """
    return _steps_figure("ccd", frames)


@figure("ik_fabrik_steps", "FABRIK iteration by iteration: drag the end to the target, pin the root back, repeat")
def ik_fabrik_steps(frames: int = 5) -> Figure:
    """A planar four-bone chain after 0 to ``frames - 1`` FABRIK iterations (the previous pose in grey).

    Returns
    -------
    matplotlib.figure.Figure
    """
    return _steps_figure("fabrik", frames)


@figure("ik_two_bone", "Two bones by the law of cosines: the triangle root, middle joint, target")
def ik_two_bone(a: float = 1.0, b: float = 0.8, target=(1.1, 0.9)) -> Figure:
    """The two-bone solution drawn as its triangle, with the angles the law of cosines gives.

    Parameters
    ----------
    a, b : float
        Lengths of the upper and the lower bone.
    target : array_like, shape (2,)
        Where the lower bone's tail should go (x, y), within reach.

    Returns
    -------
    matplotlib.figure.Figure
    """
    target = np.array([target[0], target[1], 0.0])
    skeleton = planar_chain((0.0, 0.0), (a, b))
    ik.solve(skeleton, "k0", target, method="two_bone", pole=(-target[1], target[0], 0.0))
    pose = skeleton.forward_kinematics()
    d = float(np.linalg.norm(target))
    root_angle = math.acos((a * a + d * d - b * b) / (2 * a * d))
    middle_angle = math.acos((a * a + b * b - d * d) / (2 * a * b))
    fig, ax = new_figure(width=5.2, height=4.6)
    ax.plot([0, target[0]], [0, target[1]], linestyle="--", color=PALETTE["muted"])
    draw_chain_2d(ax, pose, labels=False)
    ax.plot(*target[:2], marker="x", markersize=10, color=PALETTE["highlight"], mew=2.5)
    middle = pose.heads[1]
    ax.annotate(f"a = {a:g}", (0.5 * middle[0], 0.5 * middle[1]), textcoords="offset points", xytext=(-40, 6))
    ax.annotate(f"b = {b:g}", (0.5 * (middle[0] + target[0]), 0.5 * (middle[1] + target[1])),
                textcoords="offset points", xytext=(6, 6))  # fmt: skip
    ax.annotate(f"d = {d:.2f}", (0.5 * target[0], 0.5 * target[1]), textcoords="offset points", xytext=(8, -14))
    ax.annotate(f"A = {math.degrees(root_angle):.1f}°", (0, 0), textcoords="offset points", xytext=(10, -4))
    ax.annotate(
        f"bend = 180° - C = {math.degrees(math.pi - middle_angle):.1f}°",
        middle[:2],
        textcoords="offset points",
        xytext=(-30, 12),
    )
    _frame(ax, [pose])
    ax.set_title("cos C = (a² + b² - d²) / 2ab,   cos A = (a² + d² - b²) / 2ad")
    return fig


@figure("ik_knee_limits", "A leg reaching forwards: without limits the knee may bend backwards")
def ik_knee_limits() -> Figure:
    """The humanoid's left leg (side view, z to the right) solving for a foot target in front.

    Left: no limits and the pole behind the leg, so the knee folds the wrong way. Right: the
    humanoid's limits (:func:`skinlab.models.humanoid_limits`), so the knee comes forward.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from skinlab.models import humanoid, humanoid_limits

    _, skeleton = humanoid(2000)
    limits = humanoid_limits(skeleton)
    target = np.array([0.15, 0.3, 0.3])
    fig, axes = new_figure(1, 2, width=7.0, height=4.2)
    cases = (
        ("no limits, pole behind", None, (0.0, 0.0, -1.0)),
        ("humanoid limits: knee forward", limits, None),
    )
    for ax, (title, chain_limits, pole) in zip(axes.ravel(), cases):
        solved = skeleton.copy()
        ik.solve(solved, "shin_l", target, method="two_bone", limits=chain_limits, pole=pole)
        pose = solved.forward_kinematics()
        for name, color in (("thigh_l", PALETTE["bone"]), ("shin_l", PALETTE["c2"])):
            i = solved.index(name)
            ax.plot([pose.heads[i][2], pose.tails[i][2]], [pose.heads[i][1], pose.tails[i][1]], lw=5, color=color)
            ax.plot(pose.heads[i][2], pose.heads[i][1], "o", color=PALETTE["joint"])
        ax.plot(target[2], target[1], marker="x", markersize=10, color=PALETTE["highlight"], mew=2.5)
        ax.set_aspect("equal")
        ax.set_xlim(-0.5, 0.6)
        ax.set_ylim(0.0, 1.0)
        ax.set_xlabel("z (forward)")
        ax.set_ylabel("y (up)")
        ax.set_title(title)
    return fig


# ---------------------------------------------------------------------- exercises
def _ccd_step_reference(joints, target, k):
    joints = np.asarray(joints, dtype=np.float64)
    to_end, to_target = joints[-1] - joints[k], np.asarray(target, dtype=np.float64) - joints[k]
    angle = math.atan2(to_end[0] * to_target[1] - to_end[1] * to_target[0], to_end @ to_target)
    c, s = math.cos(angle), math.sin(angle)
    turned = joints.copy()
    turned[k + 1 :] = joints[k] + (joints[k + 1 :] - joints[k]) @ np.array([[c, s], [-s, c]])
    return turned


_IK = (ik.solve, ik.two_bone_within_limits, solvers.two_bone, solvers.ccd_iteration, solvers.fabrik_iteration)
"""skinlab's inverse kinematics, forbidden in both exercises (the rest of the package is too, by prefix)."""


def _random_planar_case(rng):
    n = int(rng.integers(2, 6))
    directions = rng.uniform(0.0, 2.0 * np.pi, n)
    steps = rng.uniform(0.3, 1.0, size=(n, 1)) * np.stack([np.cos(directions), np.sin(directions)], axis=1)
    joints = rng.normal(size=2) + np.concatenate([np.zeros((1, 2)), np.cumsum(steps, axis=0)])
    return joints, joints[0] + 1.5 * rng.normal(size=2), int(rng.integers(0, n))


@exercise("ccd_step", "09", "one CCD turn: rotate joints k+1.. about joint k so the end points at the target",
          _ccd_step_reference, forbidden=_IK)  # fmt: skip
def check_ccd_step(ccd_step, n_cases: int = 20, seed: int = 141, verbose: bool = True) -> bool:
    """Check ``ccd_step(joints, target, k) -> joints`` on planar chains.

    Parameters
    ----------
    ccd_step : callable
        Your function: joint positions (n + 1, 2), a target (2,) and a joint index ``k`` in;
        the joint positions after turning joints ``k + 1 ..`` about joint ``k`` by the angle
        that points the end (the last joint) at the target, (n + 1, 2), out.
    n_cases : int
        Number of cases (the first few are fixed).
    seed : int
        Seed of the random cases.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
    """
    straight = np.array([[0.0, 0.0], [0.0, 1.0], [0.0, 2.0]])
    fixed = [(straight, np.array([1.0, 0.0]), 0), (straight, np.array([1.0, 0.0]), 1),
             (straight, np.array([-1.0, 1.0]), 1)]  # fmt: skip

    def clockwise(args, expected, got):
        joints, target, k = args
        mirror = _ccd_step_reference(joints * [1, -1], np.asarray(target) * [1, -1], k) * [1, -1]
        if np.allclose(got, mirror) or not np.allclose(got[: k + 1], joints[: k + 1]):
            return "joints up to k stay where they are; the rest turn by atan2(cross, dot), counter-clockwise"
        return None

    cases = make_cases(n_cases, seed, fixed, _random_planar_case)
    return run("ccd_step", ccd_step, cases, _ccd_step_reference, ("joints", "target", "k"), (clockwise,), verbose)


def _knee_angle_reference(thigh, shin, distance):
    cos_c = (thigh * thigh + shin * shin - distance * distance) / (2.0 * thigh * shin)
    return math.pi - math.acos(max(-1.0, min(1.0, cos_c)))


@exercise("knee_angle", "09", "the knee's bend (pi minus the angle C at the knee) from the law of cosines",
          _knee_angle_reference, forbidden=_IK)  # fmt: skip
def check_knee_angle(knee_angle, n_cases: int = 20, seed: int = 142, verbose: bool = True) -> bool:
    """Check ``knee_angle(thigh, shin, distance) -> float``, the bend in radians (0 for a straight leg).

    Parameters
    ----------
    knee_angle : callable
        Your function: the thigh's and shin's lengths and the hip-to-ankle distance (within
        ``[|thigh - shin|, thigh + shin]``) in, ``pi - C`` out, where ``C`` is the triangle's
        angle at the knee.
    n_cases, seed, verbose
        As in :func:`check_ccd_step`.

    Returns
    -------
    bool
    """
    fixed = [(0.42, 0.40, 0.82), (0.42, 0.40, 0.58), (1.0, 1.0, math.sqrt(2.0))]

    def random_case(rng):
        thigh, shin = rng.uniform(0.2, 1.0, size=2)
        return float(thigh), float(shin), float(rng.uniform(abs(thigh - shin) + 1e-3, thigh + shin))

    def interior(args, expected, got):
        if abs(got - (math.pi - expected)) < 1e-6:
            return "that is the angle C inside the triangle; the bend is pi - C (a straight leg bends 0)"
        return None

    cases = make_cases(n_cases, seed, fixed, random_case)
    return run("knee_angle", knee_angle, cases, _knee_angle_reference, ("thigh", "shin", "distance"), (interior,),
               verbose, same=_same_bend)  # fmt: skip


def _same_bend(got, expected, rtol: float, atol: float) -> bool:
    """Whether two bends in [0, pi] agree, compared by their cosines.

    Near a straight leg ``acos`` magnifies rounding (float32 gives about 3e-4 rad at a bend of 0),
    while the cosine, which the law of cosines computes, stays accurate.
    """
    return bool(np.all(got >= -atol)) and agree(np.cos(got), np.cos(expected), rtol=rtol, atol=atol)
