"""Notebook 03, bone chains: planar chains, relative angles (thesis figures 5 and 6), skeletons in 3D.

Figures ``chain_2d``, ``relative_angles_2d``, ``skeleton_3d`` and ``relative_angles_3d``
(the chains are built by :func:`skinlab.core.posing.planar_chain`); drawing helpers
:func:`draw_chain_2d` and :func:`draw_pose_3d`; exercises ``chain_points_2d``, ``tail_position``
and ``tree_tails`` (forward kinematics over a branching tree); the storage arithmetic of
thesis section 2.2 (:func:`storage_rates`) and its exercise ``animation_bandwidth``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from skinlab.core import complex2d
from skinlab.core import quaternion as quat
from skinlab.core.posing import planar_chain
from skinlab.core.skeleton import BONE_DIRECTION, Pose, Skeleton
from skinlab.core.testing import random_skeleton
from skinlab.core.validation import check_int, check_real
from skinlab.course._checking import agree, case_options, exercise, make_cases, run
from skinlab.course._style import PALETTE, angle_arc, axes_3d, figure, new_figure


def _bone_outline_2d(head: np.ndarray, tail: np.ndarray, width: float = 0.09) -> np.ndarray:
    direction = tail - head
    side = np.array([-direction[1], direction[0]]) * width
    waist = head + 0.2 * direction
    return np.array([head, waist + side, tail, waist - side])


def draw_chain_2d(
    ax, skeleton_or_pose, color=None, alpha: float = 1.0, labels: bool = True, angle_labels=None, highlight=()
) -> Pose:
    """Draw a planar chain (its x-y projection) into ``ax``: bones as kites, joints as dots.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    skeleton_or_pose : Skeleton or Pose
        Forward kinematics is run for a Skeleton.
    color : str, optional
        Bone colour; default ``PALETTE["bone"]``.
    alpha : float
        Opacity (use a low value for a "before" ghost).
    labels : bool
        Write bone names beside the bones.
    angle_labels : mapping of bone name -> str, optional
        Draw the relative angle of these bones (between the parent's direction, dashed, and the
        bone) with the given label, e.g. ``{"k0": "α"}``.
    highlight : collection of str
        Bone names drawn in ``PALETTE["highlight"]`` (with their angle labels).

    Returns
    -------
    Pose
        The drawn pose.
    """
    pose = skeleton_or_pose.forward_kinematics() if isinstance(skeleton_or_pose, Skeleton) else skeleton_or_pose
    if not isinstance(pose, Pose):
        raise TypeError(f"skeleton_or_pose: expected a Skeleton or Pose, got {type(skeleton_or_pose).__name__}")
    color = PALETTE["bone"] if color is None else color
    angle_labels = dict(angle_labels or {})
    heads, tails = pose.heads[:, :2], pose.tails[:, :2]
    scale = float(np.mean(pose.lengths))
    for i, name in enumerate(pose.names):
        c = PALETTE["highlight"] if name in highlight else color
        ax.add_patch(Polygon(_bone_outline_2d(heads[i], tails[i]), closed=True, fc=c, ec=c, alpha=0.75 * alpha, lw=1))
        ax.add_patch(Circle(heads[i], 0.045 * scale, color=PALETTE["joint"], alpha=alpha, zorder=3))
        if labels:
            d = tails[i] - heads[i]
            normal = np.array([d[1], -d[0]]) / max(np.linalg.norm(d), 1e-12)
            ax.text(*(heads[i] + 0.6 * d + 0.2 * scale * normal), name, ha="center", va="center", color=c, alpha=alpha)
        p = pose.parents[i]
        if name in angle_labels:
            if p < 0:
                parent_dir = np.array([0.0, 1.0])
            else:
                parent_dir = tails[p] - heads[p]
            own_dir = tails[i] - heads[i]
            start = math.degrees(math.atan2(parent_dir[1], parent_dir[0]))
            turn = math.degrees(
                math.atan2(parent_dir[0] * own_dir[1] - parent_dir[1] * own_dir[0], float(parent_dir @ own_dir))
            )
            ext = heads[i] + 0.45 * scale * parent_dir / np.linalg.norm(parent_dir)
            ax.plot(*np.stack([heads[i], ext]).T, ls="--", lw=1, color=PALETTE["muted"], alpha=alpha)
            angle_arc(ax, heads[i], 0.3 * scale, start, start + turn, c, angle_labels[name], 0.42 * scale)
    ax.add_patch(Circle(tails[-1], 0.03 * scale, color=PALETTE["joint"], alpha=alpha, zorder=3))
    return pose


def _chain_limits(ax, poses, margin: float = 0.35) -> None:
    points = np.concatenate([np.concatenate([p.heads[:, :2], p.tails[:, :2]]) for p in poses])
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo)) + margin
    ax.set_aspect("equal")
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_xlabel("x")
    ax.set_ylabel("y (up)")


@figure("chain_2d", "A planar bone chain: each angle is relative to the parent bone")
def chain_2d(angles=(0.0, 0.5, -0.7, 0.6), lengths=None, title: str | None = None) -> Figure:
    """One planar chain from relative angles, with every relative angle drawn.

    Parameters
    ----------
    angles : array_like, shape (n,)
        Relative angles in radians (the root's relative to ``(0, 1, 0)``).
    lengths : array_like, shape (n,), optional
        Bone lengths; default all 1.
    title : str, optional
        Axes title; default lists the angles in degrees and the end point.

    Returns
    -------
    matplotlib.figure.Figure
    """
    skeleton = planar_chain(angles, lengths)
    greek = ["θ", "α", "β", "γ", "δ", "ε", "ζ", "η"]
    labels = {name: (greek[i] if i < len(greek) else f"a{i}") for i, name in enumerate(skeleton.names)}
    fig, ax = new_figure(width=5.2, height=5.2)
    pose = draw_chain_2d(ax, skeleton, angle_labels=labels)
    _chain_limits(ax, [pose])
    end = pose.tails[-1]
    degrees = ", ".join(f"{math.degrees(a):.0f}°" for a in np.asarray(angles, dtype=float).reshape(-1))
    ax.set_title(title if title is not None else f"angles ({degrees}); end at ({end[0]:.2f}, {end[1]:.2f})")
    return fig


@figure(
    "relative_angles_2d", "Skeleton as relative angles in 2D: only α changes, β and γ stay the same", thesis_figure=5
)
def relative_angles_2d(alpha_before=0.35, alpha_after=1.1, beta=-0.7, gamma=0.55, root_angle=-0.25) -> Figure:
    """Thesis figure 5: the chain root, k0, k1, k2 before and after changing only ``α``.

    ``α`` is the rotation of k0 relative to the root, ``β`` of k1 relative to k0 and ``γ`` of k2
    relative to k1. Changing ``α`` swings the whole rest of the chain rigidly: ``β`` and ``γ``
    (stored relative to the parents) stay the same.

    Parameters
    ----------
    alpha_before, alpha_after : float
        ``α`` in the left and right panel, radians.
    beta, gamma : float
        The unchanged relative angles, radians.
    root_angle : float
        Rotation of the root relative to ``(0, 1, 0)``.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes; the right one also shows the left pose as a faint ghost.
    """
    values = [
        check_real(v, n)
        for v, n in (
            (alpha_before, "alpha_before"),
            (alpha_after, "alpha_after"),
            (beta, "beta"),
            (gamma, "gamma"),
            (root_angle, "root_angle"),
        )
    ]
    alpha_before, alpha_after, beta, gamma, root_angle = values
    before = planar_chain([root_angle, alpha_before, beta, gamma]).forward_kinematics()
    after = planar_chain([root_angle, alpha_after, beta, gamma]).forward_kinematics()
    fig, axes = new_figure(1, 2, width=10.0, height=5.0)
    labels = {"k0": "α", "k1": "β", "k2": "γ"}
    draw_chain_2d(axes[0], before, angle_labels=labels, highlight=("k0",))
    draw_chain_2d(axes[1], before, alpha=0.18, labels=False)
    draw_chain_2d(axes[1], after, angle_labels=labels, highlight=("k0",))
    for ax in axes:
        _chain_limits(ax, [before, after])
    axes[0].set_title(
        f"before: α = {math.degrees(alpha_before):.0f}°, β = {math.degrees(beta):.0f}°, γ = {math.degrees(gamma):.0f}°"
    )
    axes[1].set_title(f"after: α = {math.degrees(alpha_after):.0f}°, β and γ unchanged")
    return fig


def draw_pose_3d(ax, pose: Pose, color=None, alpha: float = 1.0, labels: bool = True, highlight=()) -> None:
    """Draw a Pose into 3D axes: bones as thick segments, joints as dots, names at the middles.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.axes3d.Axes3D
    pose : Pose
    color : str, optional
        Bone colour; default ``PALETTE["bone"]``.
    alpha : float
        Opacity.
    labels : bool
        Write the bone names.
    highlight : collection of str
        Bone names drawn in ``PALETTE["highlight"]``.
    """
    if not isinstance(pose, Pose):
        raise TypeError(f"pose: expected a Pose, got {type(pose).__name__}")
    color = PALETTE["bone"] if color is None else color
    for i, name in enumerate(pose.names):
        c = PALETTE["highlight"] if name in highlight else color
        segment = np.stack([pose.heads[i], pose.tails[i]])
        ax.plot(*segment.T, color=c, lw=4, alpha=alpha, solid_capstyle="round")
        if labels:
            ax.text(*(0.5 * (pose.heads[i] + pose.tails[i]) + [0.1, 0.0, 0.0]), name, color=c, alpha=alpha)
    joints = np.concatenate([pose.heads, pose.tails])
    ax.scatter(*joints.T, color=PALETTE["joint"], s=14, alpha=alpha, depthshade=False)


def _limits_3d(ax, poses, margin: float = 0.3) -> None:
    points = np.concatenate([np.concatenate([p.heads, p.tails]) for p in poses])
    lo, hi = points.min(axis=0), points.max(axis=0)
    axes_3d(ax, 0.5 * float(np.max(hi - lo)) + margin, 0.5 * (lo + hi))


def _demo_skeleton() -> Skeleton:
    skeleton = Skeleton()
    skeleton.add_bone("upper_arm", length=1.0, rotation=quat.from_axis_angle((0, 0, 1), -0.4))
    skeleton.add_bone("forearm", "upper_arm", 0.8, quat.from_axis_angle((1, 0, 0), 0.7))
    skeleton.add_bone("hand", "forearm", 0.35, quat.from_axis_angle((0, 0, 1), 0.3))
    skeleton.add_bone("thumb", "hand", 0.3, quat.from_axis_angle((0, 0, 1), 1.2))
    skeleton.add_bone("finger", "hand", 0.4, quat.from_axis_angle((1, 0, 0), -0.9))
    return skeleton


@figure("skeleton_3d", "A skeleton is a tree of bones: forward kinematics gives every head and tail")
def skeleton_3d(skeleton: Skeleton | None = None, title: str | None = None, highlight=()) -> Figure:
    """A skeleton's pose in 3D (Y up), bone names beside the bones.

    Parameters
    ----------
    skeleton : Skeleton, optional
        Default: a small arm with a hand, a thumb and a finger.
    title : str, optional
        Axes title; default the number of bones.
    highlight : collection of str
        Bone names drawn in the highlight colour.

    Returns
    -------
    matplotlib.figure.Figure
        One 3D axes labelled x, y, z.
    """
    skeleton = _demo_skeleton() if skeleton is None else skeleton
    if not isinstance(skeleton, Skeleton):
        raise TypeError(f"skeleton: expected a Skeleton, got {type(skeleton).__name__}")
    pose = skeleton.forward_kinematics()
    fig, ax = new_figure(width=5.6, height=5.4, projection="3d")
    draw_pose_3d(ax, pose, highlight=highlight)
    _limits_3d(ax, [pose])
    root = ", ".join(f"{x:.2f}" for x in skeleton.root_position)
    ax.set_title(title if title is not None else f"{skeleton.n_bones} bones, root at ({root})")
    return fig


@figure(
    "relative_angles_3d",
    "Skeleton as relative rotations in 3D: only the rotation between root and k0 changes",
    thesis_figure=6,
)
def relative_angles_3d(angle_before=0.4, angle_after=1.2, axis=(1.0, 0.0, 0.4)) -> Figure:
    """Thesis figure 6: a 3D chain before and after changing only k0's rotation relative to the root.

    The chain root, k0, k1, k2 has relative rotations about different axes (quaternions); only
    k0's rotation angle changes between the panels, so k1 and k2 follow rigidly.

    Parameters
    ----------
    angle_before, angle_after : float
        Angle of k0's relative rotation about ``axis`` in the two panels, radians.
    axis : array_like, shape (3,)
        Axis of k0's relative rotation.

    Returns
    -------
    matplotlib.figure.Figure
        Two 3D axes; the right one also shows the left pose as a faint ghost.
    """
    angle_before = check_real(angle_before, "angle_before")
    angle_after = check_real(angle_after, "angle_after")

    def chain(angle):
        skeleton = Skeleton()
        skeleton.add_bone("root", length=1.0, rotation=quat.from_axis_angle((0, 0, 1), -0.2))
        skeleton.add_bone("k0", "root", 0.9, quat.from_axis_angle(axis, angle))
        skeleton.add_bone("k1", "k0", 0.8, quat.from_axis_angle((0, 0, 1), 0.8))
        skeleton.add_bone("k2", "k1", 0.6, quat.from_axis_angle((0, 1, 1), -0.9))
        return skeleton.forward_kinematics()

    before, after = chain(angle_before), chain(angle_after)
    fig, axes = new_figure(1, 2, width=10.0, height=5.0, projection="3d")
    draw_pose_3d(axes[0], before, highlight=("k0",))
    draw_pose_3d(axes[1], before, alpha=0.2, labels=False)
    draw_pose_3d(axes[1], after, highlight=("k0",))
    for ax in axes:
        _limits_3d(ax, [before, after])
    axes[0].set_title(f"before: k0 turned {math.degrees(angle_before):.0f}° relative to root")
    axes[1].set_title(f"after: {math.degrees(angle_after):.0f}°; k1 and k2 keep their relative rotations")
    return fig


def _chain_points_2d_reference(angles, lengths):
    """Joint positions of a planar chain: bone k turns by ``sum(angles[:k+1])`` from ``(0, 1)``."""
    absolute = np.cumsum(angles)
    directions = 1j * np.exp(1j * absolute)
    points = np.concatenate([[0.0], np.cumsum(lengths * directions)])
    return np.stack([points.real, points.imag], axis=1)


def _tail_position_reference(skeleton, name):
    """Tail of bone ``name``, walking the chain from the root (thesis sections 3.3 and 3.5.1)."""
    chain = [skeleton.index(name)]
    while skeleton.parents[chain[-1]] >= 0:
        chain.append(skeleton.parents[chain[-1]])
    position, orientation = np.array(skeleton.root_position, dtype=np.float64), quat.identity()
    for bone in reversed(chain):
        orientation = quat.multiply(orientation, skeleton.rotations[bone])
        position = position + quat.rotate(BONE_DIRECTION, orientation) * skeleton.lengths[bone]
    return position


@exercise(
    "chain_points_2d",
    "03",
    "joint positions of a 2D chain of relative angles",
    _chain_points_2d_reference,
    forbidden=(planar_chain, Skeleton.forward_kinematics, complex2d.rotate),
)
def check_chain_points_2d(chain_points_2d, n_cases: int = 20, seed: int = 5, verbose: bool = True) -> bool:
    """Check ``chain_points_2d(angles, lengths) -> (n + 1, 2)``: forward kinematics in the plane.

    Bone 0 starts at the origin; every bone points along ``(0, 1)`` at rest and ``angles[k]``
    turns bone ``k`` counter-clockwise relative to its parent. The result lists the root's head
    and then the tail of every bone.

    Parameters
    ----------
    chain_points_2d : callable
        Your function: ``angles`` and ``lengths`` of shape (n,) in, shape (n + 1, 2) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    n, rng = case_options(n_cases, seed)
    fixed = [
        (np.zeros(3), np.ones(3)),
        (np.array([np.pi / 2, 0.0]), np.array([1.0, 2.0])),
        (np.array([0.0, np.pi / 2, -np.pi / 2]), np.array([1.0, 1.0, 0.5])),
    ]
    cases = (fixed + [(rng.uniform(-1.5, 1.5, k), rng.uniform(0.2, 2.0, k)) for k in rng.integers(1, 7, size=n)])[:n]

    def absolute(args, expected, got):
        angles, lengths = args
        directions = 1j * np.exp(1j * angles)
        points = np.concatenate([[0.0], np.cumsum(lengths * directions)])
        if agree(got, np.stack([points.real, points.imag], axis=1)):
            return "each angle is relative to the parent bone: add them up (np.cumsum) to get the absolute angle"
        return None

    def from_x(args, expected, got):
        angles, lengths = args
        points = np.concatenate([[0.0], np.cumsum(lengths * np.exp(1j * np.cumsum(angles)))])
        if agree(got, np.stack([points.real, points.imag], axis=1)):
            return "bones point along (0, 1) at rest, not (1, 0): the direction is i · e^{iθ} = (−sin θ, cos θ)"
        return None

    return run(
        "chain_points_2d",
        chain_points_2d,
        cases,
        _chain_points_2d_reference,
        ("angles", "lengths"),
        (absolute, from_x),
        verbose,
    )


_FORWARD_KINEMATICS = tuple(
    f"skinlab.core.skeleton.Skeleton.{method}" for method in ("forward_kinematics", "path_kinematics", "_tables")
)
"""The skeleton's methods that do forward kinematics (the rest of :class:`Skeleton` is allowed in 3.2 and 3.3)."""


@exercise(
    "tail_position",
    "03",
    "the tail of one bone from relative rotations and lengths",
    _tail_position_reference,
    forbidden=(Skeleton.forward_kinematics,),
    forbidden_modules=_FORWARD_KINEMATICS,
    allowed=("skinlab.core.quaternion", "skinlab.core.skeleton.Skeleton"),
)
def check_tail_position(tail_position, n_cases: int = 15, seed: int = 6, verbose: bool = True) -> bool:
    """Check ``tail_position(skeleton, name) -> (3,)`` without ``forward_kinematics``.

    The tail is found by composing the rotations from the root down to the bone
    (``orientation = parent orientation * relative rotation``) and adding up
    ``rotate((0, 1, 0), orientation) * length`` from ``skeleton.root_position``.

    Parameters
    ----------
    tail_position : callable
        Your function: a :class:`~skinlab.Skeleton` and a bone name in, shape (3,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """

    def random_case(rng):
        skeleton = random_skeleton(rng, lengths=(0.3, 1.5), prefix="b", n_bones=int(rng.integers(1, 7)))
        return skeleton, skeleton.names[int(rng.integers(0, skeleton.n_bones))]

    cases = make_cases(n_cases, seed, (), random_case)

    def chain_of(skeleton, name):
        chain = [name]
        while skeleton.parent(chain[-1]) is not None:
            chain.append(skeleton.parent(chain[-1]))
        return chain[::-1]

    def walk(skeleton, name, compose):
        position, orientation = skeleton.root_position, quat.identity()
        for bone in chain_of(skeleton, name):
            orientation = compose(orientation, skeleton.rotation(bone))
            position = position + quat.rotate((0.0, 1.0, 0.0), orientation) * skeleton.length(bone)
        return position

    def wrong_order(args, expected, got):
        if agree(got, walk(*args, lambda parent, own: quat.multiply(own, parent))):
            return "compose parent * relative (quat.multiply(parent, own)), not the other way round"
        return None

    def own_rotation_only(args, expected, got):
        if agree(got, walk(*args, lambda parent, own: own)):
            return "a bone's rotation is relative to its parent: multiply the parent's orientation by it"
        return None

    def no_root_position(args, expected, got):
        skeleton, name = args
        if agree(got, expected - skeleton.root_position):
            return "start from skeleton.root_position, not from the origin"
        return None

    return run(
        "tail_position",
        tail_position,
        cases,
        _tail_position_reference,
        ("skeleton", "name"),
        (wrong_order, own_rotation_only, no_root_position),
        verbose,
    )


# ---------------------------------------------------------------- why skeletons (thesis 2.1-2.2)
FLOAT_BYTES = 4
"""Bytes of one 32-bit float (GLfloat), the thesis's number type everywhere (section 3.1)."""


@dataclass(frozen=True)
class StorageRates:
    """Bytes per second of one animated character, stored three ways (thesis section 2.2).

    Attributes
    ----------
    n_vertices, n_bones : int
        The character's size.
    fps : float
        Frames per second played.
    key_rate : float
        Key frames per second of the key-frame methods.
    whole_mesh : float
        Every vertex's position and normal (6 floats) in every frame.
    vertex_keys : float
        Every vertex's position (3 floats) at every key, interpolated in between.
    bone_keys : float
        One quaternion (4 floats) per bone and the root's position (3 floats) at every key;
        lengths and hierarchy are stored once, not per key.
    """

    n_vertices: int
    n_bones: int
    fps: float
    key_rate: float
    whole_mesh: float
    vertex_keys: float
    bone_keys: float

    def __str__(self) -> str:
        rows = (
            (f"whole mesh, every frame ({self.fps:g} fps)", self.whole_mesh),
            (f"vertex key frames ({self.key_rate:g} keys/s)", self.vertex_keys),
            (f"bone key frames ({self.key_rate:g} keys/s)", self.bone_keys),
        )
        lines = [f"{self.n_vertices:,} vertices, {self.n_bones} bones"]
        lines += [f"  {name:34} {rate / 1e6:9.4f} MB/s  {rate * 60 / 1e6:9.2f} MB per minute" for name, rate in rows]
        lines.append(f"  bone keys need {self.vertex_keys / self.bone_keys:,.0f}x less than vertex keys")
        return "\n".join(lines)


def storage_rates(n_vertices: int, n_bones: int, fps: float = 25.0, key_rate: float = 5.0) -> StorageRates:
    """The storage arithmetic of thesis section 2.2: whole meshes, vertex keys or bone keys.

    Parameters
    ----------
    n_vertices, n_bones : int
        Size of the mesh and of its skeleton.
    fps : float
        Frames per second (the thesis's example: 25).
    key_rate : float
        Key frames per second for the two key-frame methods.

    Returns
    -------
    StorageRates
        Bytes per second of each method; ``print`` shows MB/s.
    """
    n_vertices = check_int(n_vertices, "n_vertices", 1, 10**9)
    n_bones = check_int(n_bones, "n_bones", 1, 10**6)
    fps = check_real(fps, "fps", positive=True)
    key_rate = check_real(key_rate, "key_rate", positive=True)
    return StorageRates(
        n_vertices,
        n_bones,
        fps,
        key_rate,
        whole_mesh=n_vertices * 6 * FLOAT_BYTES * fps,
        vertex_keys=n_vertices * 3 * FLOAT_BYTES * key_rate,
        bone_keys=(n_bones * 4 + 3) * FLOAT_BYTES * key_rate,
    )


def _animation_bandwidth_reference(n_vertices, n_bones, fps):
    """Bytes per second: every vertex's 3 floats per frame, against 4 per bone plus the root's 3."""
    return np.array([n_vertices * 3 * FLOAT_BYTES * fps, (n_bones * 4 + 3) * FLOAT_BYTES * fps], dtype=np.float64)


@exercise(
    "animation_bandwidth",
    "03",
    "bytes per second of vertex positions against bone rotations, every frame (thesis 2.2)",
    _animation_bandwidth_reference,
)
def check_animation_bandwidth(animation_bandwidth, n_cases: int = 12, seed: int = 12, verbose: bool = True) -> bool:
    """Check ``animation_bandwidth(n_vertices, n_bones, fps) -> (2,)``: bytes per second two ways.

    Element 0: every vertex's position (3 float32) stored for every frame. Element 1: every
    bone's rotation (a float32 quaternion) and the root's position (3 float32) for every frame.

    Parameters
    ----------
    animation_bandwidth : callable
        Your function: two ints and a float in, two numbers out.
    n_cases, seed, verbose
        As in :func:`skinlab.course.complex_numbers.check_complex_product`.

    Returns
    -------
    bool
    """
    fixed = [(12000, 43, 25.0), (547, 20, 30.0)]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (int(rng.integers(100, 100_000)), int(rng.integers(2, 200)), float(rng.choice([24.0, 25.0, 60.0]))),
    )

    def in_floats(args, expected, got):
        return (
            "count bytes, not floats: a float32 has 4 bytes" if agree(np.asarray(got) * FLOAT_BYTES, expected) else None
        )

    def matrices(args, expected, got):
        n_vertices, n_bones, fps = args
        if agree(got[1], (n_bones * 9 + 3) * FLOAT_BYTES * fps):
            return "a bone's rotation is a quaternion: 4 floats, not a 3x3 matrix's 9"
        return None

    def no_root(args, expected, got):
        n_vertices, n_bones, fps = args
        if agree(got[1], n_bones * 4 * FLOAT_BYTES * fps):
            return "the root also moves: add its position, 3 floats per frame"
        return None

    return run(
        "animation_bandwidth",
        animation_bandwidth,
        cases,
        _animation_bandwidth_reference,
        ("n_vertices", "n_bones", "fps"),
        (in_floats, matrices, no_root),
        verbose,
    )


def _tree_tails_reference(skeleton):
    """Every bone's tail, shape (n_bones, 3), walking the tree once from the root.

    The bones are in topological order (a parent before its children), so one pass composes
    ``orientation[k] = orientation[parent] * rotation[k]`` and puts bone ``k``'s head on its
    parent's tail (the root's on ``skeleton.root_position``).
    """
    parents, rotations, lengths = skeleton.parents, skeleton.rotations, skeleton.lengths
    orientations = np.empty((len(parents), 4))
    tails = np.empty((len(parents), 3))
    for k, parent in enumerate(parents):
        if parent < 0:
            orientations[k], head = rotations[k], np.asarray(skeleton.root_position, dtype=np.float64)
        else:
            orientations[k], head = quat.multiply(orientations[parent], rotations[k]), tails[parent]
        tails[k] = head + quat.rotate(BONE_DIRECTION, orientations[k]) * lengths[k]
    return tails


def branching_skeleton() -> Skeleton:
    """A small branching tree: a spine with two arms and a head, the left arm with a hand.

    Returns
    -------
    Skeleton
        Bones ``spine`` (root at the origin), ``arm_l`` and ``arm_r`` (turned ±80° about z),
        ``head``, and ``hand_l`` (bent 30° further), w-first rotations.
    """
    skeleton = Skeleton()
    skeleton.add_bone("spine", length=1.0)
    skeleton.add_bone("arm_l", "spine", 0.7, quat.from_axis_angle((0, 0, 1), math.radians(80)))
    skeleton.add_bone("arm_r", "spine", 0.7, quat.from_axis_angle((0, 0, 1), math.radians(-80)))
    skeleton.add_bone("head", "spine", 0.3)
    skeleton.add_bone("hand_l", "arm_l", 0.25, quat.from_axis_angle((1, 0, 1), math.radians(30)))
    return skeleton


@exercise(
    "tree_tails",
    "03",
    "forward kinematics over a branching tree: every bone's tail in one pass",
    _tree_tails_reference,
    kind="tree",
    forbidden=(Skeleton.forward_kinematics,),
    forbidden_modules=_FORWARD_KINEMATICS,
    allowed=("skinlab.core.quaternion", "skinlab.core.skeleton.Skeleton"),
)
def check_tree_tails(tree_tails, n_cases: int = 15, seed: int = 7, verbose: bool = True) -> bool:
    """Check ``tree_tails(skeleton) -> (n_bones, 3)`` without ``forward_kinematics``.

    The skeletons branch (:func:`branching_skeleton` first, then random trees whose bone ``k``
    hangs from any earlier bone), so following ``skeleton.parents`` matters.

    Parameters
    ----------
    tree_tails : callable
        Your function: a :class:`~skinlab.Skeleton` in, every bone's tail (in the skeleton's
        bone order) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """

    def random_case(rng):
        return (random_skeleton(rng, lengths=(0.3, 1.5), prefix="b", n_bones=int(rng.integers(2, 9))),)

    cases = make_cases(n_cases, seed, [(branching_skeleton(),)], random_case)

    def walk(skeleton, parents, compose):
        orientations, tails = [], []
        for k, parent in enumerate(parents):
            above = quat.identity() if parent < 0 else orientations[parent]
            head = skeleton.root_position if parent < 0 else tails[parent]
            orientations.append(compose(above, skeleton.rotations[k]))
            tails.append(head + quat.rotate(BONE_DIRECTION, orientations[-1]) * skeleton.lengths[k])
        return np.array(tails)

    def as_chain(args, expected, got):
        (skeleton,) = args
        if agree(got, walk(skeleton, range(-1, skeleton.n_bones - 1), quat.multiply)):
            return "the tree branches: bone k hangs from skeleton.parents[k], not from bone k - 1"
        return None

    def wrong_order(args, expected, got):
        (skeleton,) = args
        if agree(got, walk(skeleton, skeleton.parents, lambda parent, own: quat.multiply(own, parent))):
            return "compose parent * relative (quat.multiply(parent, own)), not the other way round"
        return None

    def heads(args, expected, got):
        (skeleton,) = args
        starts = [skeleton.root_position if p < 0 else expected[p] for p in skeleton.parents]
        if agree(got, np.array(starts)):
            return "those are the heads; the tail is the head plus rotate((0, 1, 0), orientation) * length"
        return None

    return run(
        "tree_tails", tree_tails, cases, _tree_tails_reference, ("skeleton",), (as_chain, wrong_order, heads), verbose
    )
