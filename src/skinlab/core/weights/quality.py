"""Measuring binding weights: leakage between limbs, joint quality and smoothness (issue 12).

Three numbers compare the binding methods (:data:`skinlab.core.weights.WEIGHT_METHODS`) on the
same mesh, for the parts of a body named in a :class:`BodyParts` (the humanoid's is
:data:`skinlab.models.HUMANOID_PARTS`):

* **leakage** (:func:`leakage`): of the weight at a limb's vertices, the share that belongs to
  bones of another part of the body. A limb's vertices are the same for every method: those
  whose nearest bone in a straight line is one of the limb's bones. The thesis's case is the
  left calf (vertices nearest ``shin_l``) against the right leg.
* **joint quality** (:func:`joint_quality`): the volume and the joint ring's minimum radius
  relative to the rest pose, when the knee or elbow bends or twists through the angles of
  notebook 07 (:func:`skinlab.core.artifacts.bend_sweep`,
  :func:`~skinlab.core.artifacts.twist_sweep`), for linear blend and dual quaternion skinning.
* **smoothness** (:func:`largest_weight_jump`): the largest change of any bone's weight across
  one mesh edge; a hard border between influence zones is a jump of 1.

:func:`weight_report` measures all three for each method and formats the table the README and
notebook 04 quote (``skinlab weights`` prints it for the humanoid).
"""

from __future__ import annotations

import importlib
import time
import warnings
from dataclasses import dataclass

import numpy as np

from skinlab.core.artifacts import bend_sweep, twist_sweep
from skinlab.core.binding import BIND_METHODS, Binding, bind
from skinlab.core.validation import check_choice, check_instance
from skinlab.core.weights._segments import point_segment_distance
from skinlab.core.weights.parts import BodyParts

__all__ = [
    "BodyParts",
    "leakage",
    "joint_quality",
    "JointQuality",
    "largest_weight_jump",
    "weight_matrix",
    "WeightReport",
    "weight_report",
]


def weight_matrix(binding: Binding) -> np.ndarray:
    """The weight of every bone at every vertex.

    Returns
    -------
    numpy.ndarray, shape (n, b)
        Row ``i`` holds vertex ``i``'s weights in skeleton bone order (0 for bones that do
        not influence it); rows sum to 1. A bone listed twice at a vertex (a glTF file pads its
        four influences with bone 0 at weight 0) gets the sum of its entries.
    """
    check_instance(binding, "binding", Binding)
    weights = np.zeros((binding.n_vertices, binding.n_bones))
    rows = np.broadcast_to(np.arange(binding.n_vertices)[:, None], binding.bone_indices.shape)
    np.add.at(weights, (rows, binding.bone_indices.astype(np.intp)), binding.weights)
    return weights


def _bone_indices(binding: Binding, bones, name: str) -> np.ndarray:
    unknown = [b for b in bones if b not in binding.names]
    if unknown:
        raise ValueError(f"{name}: no bones called {unknown} in the bound skeleton")
    return np.array([binding.names.index(b) for b in bones], dtype=np.intp)


def leakage(binding: Binding, part, others) -> float:
    """Share of a part's weight that belongs to the bones of other parts.

    Parameters
    ----------
    binding : Binding
    part : sequence of str
        The part's bones; its vertices are those whose nearest bone in a straight line (in the
        bind pose) is one of them, whatever the binding's method.
    others : sequence of str
        The bones of the other parts.

    Returns
    -------
    float
        ``mean over the part's vertices of the sum of their weights on others``, in ``[0, 1]``.

    Raises
    ------
    ValueError
        A bone name not in the skeleton, or a part with no vertex.
    """
    check_instance(binding, "binding", Binding)
    own = _bone_indices(binding, part, "part")
    foreign = _bone_indices(binding, others, "others")
    pose = binding.bind_pose
    nearest = np.argmin(point_segment_distance(binding.mesh.positions, pose.heads, pose.tails), axis=1)
    vertices = np.isin(nearest, own)
    if not vertices.any():
        raise ValueError(f"part: no vertex has its nearest bone among {list(part)}")
    return float(weight_matrix(binding)[vertices][:, foreign].sum(axis=1).mean())


def largest_weight_jump(binding: Binding) -> float:
    """Largest change of one bone's weight across one mesh edge.

    Returns
    -------
    float
        ``max over edges (i, j) and bones b of |w_b(i) - w_b(j)|``, in ``[0, 1]``.
    """
    weights = weight_matrix(binding)
    triangles = binding.mesh.triangles
    if len(triangles) == 0:
        return 0.0
    edges = np.unique(np.sort(triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    return float(np.max(np.abs(weights[edges[:, 0]] - weights[edges[:, 1]])))


@dataclass(frozen=True)
class JointQuality:
    """Volume and minimum radius at one joint over a few bends and twists.

    Attributes
    ----------
    joint : str
        The bone whose head is the joint, e.g. ``"shin_l"`` (the knee).
    skinning : str
        ``"lbs"`` or ``"dqs"``.
    bends, twists : tuple of float
        The angles, in degrees.
    bend_volume, bend_radius : tuple of float
        Volume and joint-ring minimum radius relative to the rest pose after each bend.
    twist_volume, twist_radius : tuple of float
        The same after each twist.
    """

    joint: str
    skinning: str
    bends: tuple
    twists: tuple
    bend_volume: tuple
    bend_radius: tuple
    twist_volume: tuple
    twist_radius: tuple


def joint_quality(binding: Binding, skeleton, bone: str, bends, twists, skinning: str) -> JointQuality:
    """Bend and twist the joint at ``bone``'s head through the given angles and measure it.

    Parameters
    ----------
    binding : Binding
        Bound to ``skeleton`` in its current pose.
    skeleton : Skeleton
    bone : str
        A bone with a parent: ``"shin_l"`` is the humanoid's left knee, ``"forearm_l"`` its
        left elbow.
    bends, twists : sequence of float
        Angles in degrees: the bends about the bone's own X axis (``|angle| < 180``), the
        twists about its length.
    skinning : {"lbs", "dqs"}

    Returns
    -------
    JointQuality
    """
    bent = bend_sweep(binding, skeleton, bone, np.radians(bends), method=skinning, axis=(1.0, 0.0, 0.0))
    twisted = twist_sweep(binding, skeleton, bone, np.radians(twists), method=skinning)
    return JointQuality(
        bone,
        skinning,
        tuple(float(a) for a in bent.degrees),
        tuple(float(a) for a in twisted.degrees),
        tuple(float(v) for v in bent.volume_ratio),
        tuple(float(v) for v in bent.radius_ratio),
        tuple(float(v) for v in twisted.volume_ratio),
        tuple(float(v) for v in twisted.radius_ratio),
    )


@dataclass(frozen=True)
class WeightReport:
    """The measurements of :func:`weight_report` for each method.

    Attributes
    ----------
    methods : tuple of str
    n_vertices : int
    body : str
        What was measured (:attr:`BodyParts.name`).
    seconds : dict
        ``method -> time to bind`` in seconds.
    leaks : dict
        ``(part, others) -> {method: share}`` for each leak of the :class:`BodyParts`.
    joints : dict
        ``(joint, skinning) -> {method: JointQuality}``.
    jumps : dict
        ``method -> largest weight jump across an edge``.
    bends, twists : tuple of float
        The angles of the joint measurements, in degrees (the knee's bends are backwards).
    """

    methods: tuple
    n_vertices: int
    seconds: dict
    leaks: dict
    joints: dict
    jumps: dict
    bends: tuple
    twists: tuple
    body: str = "body"

    def table(self) -> str:
        """The report as plain-text (Markdown) tables: leakage, joints, smoothness."""
        head = "| " + " | ".join(self.methods) + " |"
        rule = "|---" * (len(self.methods) + 1) + "|"
        lines = [
            f"Leakage on the {self.n_vertices}-vertex {self.body} in its rest pose (share of the part's weight)",
            "",
        ]
        lines += ["| part's vertices -> bones of | " + head[2:], rule]
        for (part, others), values in self.leaks.items():
            cells = " | ".join(f"{100 * values[m]:.2f} %" for m in self.methods)
            lines.append(f"| {part} -> {' + '.join(others)} | {cells} |")
        bends = " / ".join(f"{a:g}" for a in self.bends)
        twists = " / ".join(f"{a:g}" for a in self.twists)
        lines += [
            "",
            f"Joints: volume and minimum radius / rest after bends of {bends} deg and twists of {twists} deg",
            "",
        ]
        lines += ["| joint, skinning, measure | " + head[2:], rule]
        for (joint, skinning), values in self.joints.items():
            for label, field in (
                ("bend volume", "bend_volume"),
                ("bend min radius", "bend_radius"),
                ("twist volume", "twist_volume"),
                ("twist min radius", "twist_radius"),
            ):
                cells = " | ".join(" / ".join(f"{v:.2f}" for v in getattr(values[m], field)) for m in self.methods)
                lines.append(f"| {joint}, {skinning.upper()}, {label} | {cells} |")
        lines += ["", "| smoothness and speed | " + head[2:], rule]
        lines.append(
            "| largest weight jump across an edge | " + " | ".join(f"{self.jumps[m]:.3f}" for m in self.methods) + " |"
        )
        lines.append("| seconds to bind | " + " | ".join(f"{self.seconds[m]:.2f}" for m in self.methods) + " |")
        return "\n".join(lines)


def weight_report(
    mesh,
    skeleton,
    methods=BIND_METHODS,
    bones_per_vertex: int = 4,
    exponent: float = 2.0,
    bends=(45.0, 90.0, 135.0),
    twists=(45.0, 90.0, 135.0, 180.0),
    progress=None,
    *,
    parts: BodyParts | None = None,
) -> WeightReport:
    """Leakage, joint quality and smoothness for each method, on the parts of a body.

    Parameters
    ----------
    mesh : Mesh
    skeleton : Skeleton
        In its bind pose; it has the bones that ``parts`` names.
    methods : sequence of str
        Binding methods to compare (keys of :data:`skinlab.core.weights.WEIGHT_METHODS`).
    bones_per_vertex, exponent : int, float
        Binding parameters, the same for every method.
    bends, twists : sequence of float
        Degrees each joint of ``parts`` bends (about the bone's X axis, as notebook 07's
        ``bend X``, in the joint's natural direction) and twists; the default twists are
        notebook 07's.
    progress : tqdm-like, optional
        Passed on to :func:`skinlab.bind`.
    parts : BodyParts
        The body's parts, leaks and joints; :data:`skinlab.models.HUMANOID_PARTS` for
        :func:`skinlab.models.humanoid`. Left out, it is the humanoid's, with a
        ``DeprecationWarning``: the call without it works for one release (core no longer knows
        the humanoid).

    Returns
    -------
    WeightReport
    """
    if parts is None:
        parts = _humanoid_parts()
    check_instance(parts, "parts", BodyParts, hint="e.g. skinlab.models.HUMANOID_PARTS")
    methods = tuple(check_choice(m, "methods", BIND_METHODS) for m in methods)
    seconds, bindings = {}, {}
    for method in methods:
        start = time.perf_counter()
        bindings[method] = bind(mesh, skeleton, bones_per_vertex, exponent, method=method, progress=progress)
        seconds[method] = time.perf_counter() - start
    leaks = {}
    for part, others in parts.leaks:
        foreign = [b for other in others for b in parts[other]]
        leaks[(part, others)] = {m: leakage(bindings[m], parts[part], foreign) for m in methods}
    joints = {}
    for joint, bone, sign in parts.joints:
        for skinning in ("lbs", "dqs"):
            joints[(joint, skinning)] = {
                m: joint_quality(bindings[m], skeleton, bone, sign * np.asarray(bends, float), twists, skinning)
                for m in methods
            }
    jumps = {m: largest_weight_jump(bindings[m]) for m in methods}
    return WeightReport(
        methods,
        mesh.n_vertices,
        seconds,
        leaks,
        joints,
        jumps,
        tuple(map(float, bends)),
        tuple(map(float, twists)),
        parts.name,
    )


def _humanoid_parts() -> BodyParts:
    """The humanoid's parts for a :func:`weight_report` called without ``parts`` (one release)."""
    warnings.warn(
        "weight_report without parts= is deprecated: pass parts=skinlab.models.HUMANOID_PARTS",
        DeprecationWarning,
        stacklevel=3,
    )
    return importlib.import_module("skinlab.models").HUMANOID_PARTS
