"""Notebook 07, artifacts of linear blend skinning and their fixes (thesis section 4.2, figure 11).

Figures ``lbs_vs_dqs`` (thesis figure 11), ``artifact_sweeps_tube``, ``artifact_sweeps_arm``
(from :func:`sweep_data`, drawn by :func:`plot_sweeps`), ``blend_collapse`` and
``helper_joint`` (from :func:`helper_joint_sweep`); exercises ``lbs_twist_point``,
``split_twist``, ``align_hemisphere`` and ``dqs_blend`` (blend two dual quaternions and apply).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MultipleLocator

from skinlab.core import artifacts
from skinlab.core import dual_quaternion as dq
from skinlab.core import quaternion as quat
from skinlab.core.binding import Binding, bind
from skinlab.core.dual_quaternion import blend_dual_quaternions
from skinlab.core.skeleton import BONE_DIRECTION
from skinlab.core.skinning import skin, skin_dqs, skin_dqs_reference, skin_reference
from skinlab.course._checking import agree, exercise, make_cases, random_unit_quaternion, run, same_rotations
from skinlab.course._rendered import CLEAR, camera_for_points, renderer, show_image
from skinlab.course._style import PALETTE, figure, new_figure, styled
from skinlab.models import shapes as models
from skinlab.render import media

_METHOD_COLORS = {"lbs": PALETTE["highlight"], "dqs": PALETTE["c1"]}


_METHOD_NAMES = {"lbs": "LBS", "dqs": "DQS"}


@functools.lru_cache(maxsize=2)
def _arm_binding(n_vertices: int = 6000):
    mesh, skeleton = models.humanoid(n_vertices)
    return bind(mesh, skeleton), skeleton


def _arm_points(binding: Binding, positions: np.ndarray) -> np.ndarray:
    bones = [binding.names.index(name) for name in ("upper_arm_l", "forearm_l", "hand_l")]
    return positions[np.isin(binding.dominant_bones(), bones)]


@figure(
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
        camera = camera_for_points(points, render, azimuth, 12.0)
        images = [
            media.render_skinned(
                render, binding, pose, method=method, camera=camera, color="plain", wireframe=True, background=CLEAR
            )
            for method in ("lbs", "dqs")
        ]
        for row, (method, image) in enumerate(zip(("lbs", "dqs"), media.crop_to_content(images))):
            if kind == "twist":
                result = artifacts.twist_sweep(binding, skeleton, bone, [angle], method=method)
            else:
                result = artifacts.bend_sweep(binding, skeleton, bone, [angle], method=method, axis=axis)
            ax = axes[row, column]
            show_image(ax, image)
            ax.set_title(
                f"{_METHOD_NAMES[method]}: {label} {math.degrees(angle):.0f}°\n"
                f"min radius {result.radius_ratio[0]:.2f} × rest",
                fontsize=8.5,
            )
    return fig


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


@styled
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


@figure(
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


@figure(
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


@figure(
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


@figure(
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


_Y = np.array([0.0, 1.0, 0.0])


def _lbs_twist_point_reference(v, angle, w):
    """Linear blend skinning of a point at a twisting joint.

    The parent bone does not move the point; the child bone twists it by ``angle`` about the
    bone axis Y. With weight ``w`` for the child: ``p = (1 - w) v + w rotate(v, q_Y(angle))``.

    Parameters
    ----------
    v : numpy.ndarray, shape (3,)
        The point's rest position (the joint at the origin, the bone along Y).
    angle : float
        The child's twist in radians.
    w : float
        The child's weight in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (3,)
    """
    return (1.0 - w) * v + w * quat.rotate(v, quat.from_axis_angle(_Y, angle))


def _split_twist_reference(angle, n):
    """A twist about the bone axis Y split evenly over ``n`` consecutive joints.

    Parameters
    ----------
    angle : float
        Total twist in radians.
    n : int
        Number of joints (>= 1).

    Returns
    -------
    numpy.ndarray, shape (n, 4)
        Each joint's rotation relative to its parent: ``angle / n`` about Y, w-first. Their
        product is the whole twist. The checker accepts each row or its negative (the same
        rotation).
    """
    return np.tile(quat.from_axis_angle(_Y, angle / n), (int(n), 1))


def _align_hemisphere_reference(reference, q):
    """``q`` or ``-q``, whichever lies in the same hemisphere as ``reference``.

    Dual quaternion skinning does this to every bone's rotation before blending (the
    "antipodality" check): ``q`` and ``-q`` are the same rotation, but averaging ``q`` with
    ``-q`` would give 0.

    Parameters
    ----------
    reference, q : numpy.ndarray, shape (4,)

    Returns
    -------
    numpy.ndarray, shape (4,)
        ``q`` if ``reference · q >= 0``, else ``-q``.
    """
    return q if reference @ q >= 0 else -q


@exercise(
    "lbs_twist_point",
    "07",
    "a point blended by a still parent and a twisted child",
    _lbs_twist_point_reference,
    forbidden=(skin, skin_reference, artifacts.twist_sweep),
    allowed=("skinlab.core.quaternion",),
)
def check_lbs_twist_point(lbs_twist_point, n_cases: int = 20, seed: int = 71, verbose: bool = True) -> bool:
    """Check ``lbs_twist_point(v, angle, w) -> (3,)``.

    Parameters
    ----------
    lbs_twist_point : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    fixed = [
        (np.array([1.0, 0.0, 0.0]), math.pi, 0.5),
        (np.array([0.0, 0.2, 1.0]), math.pi / 2, 0.5),
        (np.array([0.3, 0.0, 0.4]), 1.0, 0.25),
    ]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (rng.normal(size=3), float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(0, 1))),
    )

    def swapped(args, expected, got):
        v, angle, w = args
        if agree(got, _lbs_twist_point_reference(v, angle, 1.0 - w)):
            return "w is the twisted child's weight; the parent (which leaves v where it is) gets 1 - w"
        return None

    def degrees(args, expected, got):
        v, angle, w = args
        if agree(got, _lbs_twist_point_reference(v, math.radians(angle), w)):
            return "the angle is already in radians"
        return None

    return run(
        "lbs_twist_point",
        lbs_twist_point,
        cases,
        _lbs_twist_point_reference,
        ("v", "angle", "w"),
        (swapped, degrees),
        verbose,
    )


@exercise(
    "split_twist",
    "07",
    "a twist split evenly over n helper joints",
    _split_twist_reference,
    allowed=("skinlab.core.quaternion",),
)
def check_split_twist(split_twist, n_cases: int = 12, seed: int = 72, verbose: bool = True) -> bool:
    """Check ``split_twist(angle, n) -> (n, 4)``.

    Parameters
    ----------
    split_twist : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    fixed = [(math.pi, 2), (math.pi, 1), (math.pi, 3)]
    cases = make_cases(
        n_cases, seed, fixed, lambda rng: (float(rng.uniform(-2 * math.pi, 2 * math.pi)), int(rng.integers(1, 6)))
    )

    def whole_angle(args, expected, got):
        angle, n = args
        if same_rotations(got, _split_twist_reference(angle * n, n)):
            return "each joint turns by angle / n relative to its parent, so that the n twists add up to angle"
        return None

    def half_angle(args, expected, got):
        angle, n = args
        if same_rotations(got, _split_twist_reference(2 * angle, n)):
            return "from_axis_angle takes the rotation angle itself; it halves it inside (cos(θ/2), sin(θ/2) axis)"
        return None

    return run(
        "split_twist",
        split_twist,
        cases,
        _split_twist_reference,
        ("angle", "n"),
        (whole_angle, half_angle),
        verbose,
        same=same_rotations,
    )


@exercise(
    "align_hemisphere",
    "07",
    "flip a quaternion into the reference's hemisphere",
    _align_hemisphere_reference,
    forbidden=(blend_dual_quaternions, quat.slerp, quat.nlerp),
    allowed=("skinlab.core.quaternion",),
)
def check_align_hemisphere(align_hemisphere, n_cases: int = 20, seed: int = 73, verbose: bool = True) -> bool:
    """Check ``align_hemisphere(reference, q) -> (4,)``.

    Parameters
    ----------
    align_hemisphere : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    z90 = quat.from_axis_angle([0, 0, 1], math.pi / 2)
    fixed = [(quat.identity(), -z90), (quat.identity(), z90)]
    cases = make_cases(n_cases, seed, fixed, lambda rng: (random_unit_quaternion(rng), random_unit_quaternion(rng)))

    def scalar_sign(args, expected, got):
        _, q = args
        if agree(got, q if q[0] >= 0 else -q):
            return "compare with the reference quaternion (the sign of reference · q), not the sign of q's scalar part"
        return None

    return run(
        "align_hemisphere",
        align_hemisphere,
        cases,
        _align_hemisphere_reference,
        ("reference", "q"),
        (scalar_sign,),
        verbose,
    )


def _dqs_blend_reference(dq_a, dq_b, w, p):
    """Dual quaternion skinning of one point by two bones (Kavan et al. 2007).

    Parameters
    ----------
    dq_a, dq_b : numpy.ndarray, shape (8,)
        Unit dual quaternions ``[r, d]``, both parts w-first: rotate by ``r``, then translate by
        ``t = 2 (d r*)_vector``.
    w : float
        Bone b's weight in [0, 1]; bone a gets ``1 - w``.
    p : numpy.ndarray, shape (3,)
        The rest position.

    Returns
    -------
    numpy.ndarray, shape (3,)
        ``dq_b`` negated if its real part lies in the other hemisphere from ``dq_a``'s, the
        blend ``(1 - w) dq_a + w dq_b`` divided by the norm of its real part, applied to ``p``.
    """
    if dq_a[:4] @ dq_b[:4] < 0:
        dq_b = -dq_b
    blend = (1.0 - w) * dq_a + w * dq_b
    blend = blend / np.linalg.norm(blend[:4])
    real, dual = blend[:4], blend[4:]
    return quat.rotate(p, real) + 2.0 * quat.multiply(dual, quat.conjugate(real))[1:]


def _rigid(angle, axis, translation) -> np.ndarray:
    return dq.dual_quaternion_from_rotation_translation(quat.from_axis_angle(axis, angle), np.asarray(translation))


@exercise(
    "dqs_blend",
    "07",
    "blend two bones' dual quaternions (hemisphere check, normalize) and move a point",
    _dqs_blend_reference,
    kind="dqs",
    forbidden=(
        blend_dual_quaternions,
        dq.dual_quaternion_normalize,
        dq.dual_quaternion_apply,
        dq.dual_quaternion_to_rotation_translation,
        skin_dqs,
        skin_dqs_reference,
        skin,
    ),
    allowed=("skinlab.core.quaternion",),
)
def check_dqs_blend(dqs_blend, n_cases: int = 20, seed: int = 74, verbose: bool = True) -> bool:
    """Check ``dqs_blend(dq_a, dq_b, w, p) -> (3,)``, dual quaternion skinning of one point by two bones.

    The first cases are the candy wrapper (a still bone and a 180° twist, half each) and a
    bone given as ``-dq`` (the same motion, the other hemisphere).

    Parameters
    ----------
    dqs_blend : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    still = _rigid(0.0, _Y, (0.0, 0.0, 0.0))
    fixed = [
        (still, _rigid(math.pi, _Y, (0.0, 0.0, 0.0)), 0.5, np.array([1.0, 0.0, 0.0])),
        (still, -_rigid(1.0, _Y, (0.0, 0.5, 0.0)), 0.5, np.array([0.3, 0.2, 0.0])),
        (_rigid(0.4, (1, 0, 0), (1.0, 0.0, 0.0)), _rigid(-0.8, (0, 0, 1), (0.0, 2.0, 0.0)), 0.25, np.ones(3)),
    ]

    def random_case(rng):
        def motion():
            return dq.dual_quaternion_from_rotation_translation(random_unit_quaternion(rng), rng.normal(size=3))

        return motion(), motion(), float(rng.uniform(0, 1)), rng.normal(size=3)

    cases = make_cases(n_cases, seed, fixed, random_case)

    def move(d, p):
        real, dual = d[:4] / np.linalg.norm(d[:4]), d[4:] / np.linalg.norm(d[:4])
        return quat.rotate(p, real) + 2.0 * quat.multiply(dual, quat.conjugate(real))[1:]

    def no_hemisphere(args, expected, got):
        a, b, w, p = args
        blend = (1 - w) * a + w * b
        if a[:4] @ b[:4] < 0 and np.linalg.norm(blend[:4]) > 1e-9 and agree(got, move(blend, p)):
            return "dq_a · dq_b < 0 (real parts): negate dq_b first, or q and -q cancel in the blend"
        return None

    def lbs(args, expected, got):
        a, b, w, p = args
        if agree(got, (1 - w) * move(a, p) + w * move(b, p)):
            return "that is linear blend skinning (blending the moved points); blend the dual quaternions, then move p"
        return None

    def unnormalized(args, expected, got):
        a, b, w, p = args
        b = -b if a[:4] @ b[:4] < 0 else b
        blend = (1 - w) * a + w * b
        real, dual = blend[:4], blend[4:]
        if agree(got, quat.rotate(p, real) + 2.0 * quat.multiply(dual, quat.conjugate(real))[1:]):
            return "divide the blend by the norm of its real part before applying it: the blend is not unit length"
        return None

    def translation_order(args, expected, got):
        a, b, w, p = args
        b = -b if a[:4] @ b[:4] < 0 else b
        blend = (1 - w) * a + w * b
        real, dual = blend[:4] / np.linalg.norm(blend[:4]), blend[4:] / np.linalg.norm(blend[:4])
        if agree(got, quat.rotate(p, real) + 2.0 * quat.multiply(quat.conjugate(real), dual)[1:]):
            return "the translation is t = 2 (d r*), the dual part times the conjugate of the real part, in that order"
        return None

    return run(
        "dqs_blend",
        dqs_blend,
        cases,
        _dqs_blend_reference,
        ("dq_a", "dq_b", "w", "p"),
        (no_hemisphere, lbs, unnormalized, translation_order),
        verbose,
    )
