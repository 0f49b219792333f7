"""Measuring the weaknesses of linear blend skinning (thesis section 9, figure 11).

Two artifacts appear at a joint between a bone and its parent:

* **flattening** when the bone bends: the joint's cross-section shrinks and the limb loses
  volume on the inside of the bend;
* **pinching** (the candy wrapper) when the bone twists about its own axis: at 180 degrees the
  vertices at the joint, pulled half by each bone, collapse onto the axis.

:func:`bend_sweep` and :func:`twist_sweep` pose a bone through a list of angles, skin the mesh
with linear blend skinning (``"lbs"``), dual quaternion skinning (``"dqs"``), delta mush
(``"delta_mush"``) or any function of the binding and the pose (:data:`DEFORMERS`), and measure at
each angle

* the **cross-section area** at the joint: the mesh is sliced by the plane through the joint
  (the bone's head) perpendicular to the bisector of the parent's and the bone's directions
  (:func:`cross_section_area`);
* the **minimum radius**: the smallest distance of the joint ring's vertices from the joint
  axis, the line through the joint along that bisector. The ring is chosen once, in the rest
  pose: the vertices nearest the joint plane whose heaviest bone is the bone or its parent;
* the **volume** of the closed mesh by the divergence theorem (:func:`mesh_volume`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse

from skinlab.core import quaternion as quat
from skinlab.core.binding import Binding, bind
from skinlab.core.delta_mush import skin_delta_mush
from skinlab.core.mesh import Mesh
from skinlab.core.skeleton import BONE_DIRECTION, Pose, Skeleton
from skinlab.core.skinning import skin, skin_dqs
from skinlab.core.validation import as_float_array, check_choice, check_instance

__all__ = [
    "SweepResult",
    "bend_sweep",
    "twist_sweep",
    "cross_section_area",
    "cross_section_loops",
    "joint_plane",
    "mesh_volume",
    "SWEEP_METHODS",
    "DEFORMERS",
]

DEFORMERS = {
    "lbs": lambda binding, pose: skin(binding, pose, normals=False),
    "dqs": lambda binding, pose: skin_dqs(binding, pose, normals=False),
    "delta_mush": lambda binding, pose: skin_delta_mush(binding, pose, normals=False),
}
"""What the sweeps can measure, by name: ``deform(binding, pose) -> positions (n, 3)``. A sweep's
``method`` is a key here or any such function (e.g. :meth:`skinlab.core.correctives.PoseSpaceCorrectives.skin`
wrapped as ``lambda binding, pose: correctives.skin(pose)``)."""

SWEEP_METHODS = ("lbs", "dqs")
"""The skinning methods the course's sweeps compare side by side (the thesis's pair)."""


# --------------------------------------------------------------------------- arguments
def _check_positions(positions) -> np.ndarray:
    return as_float_array(positions, "positions", last_dim=3, ndim=2)


def _check_triangles(triangles, n_vertices: int) -> np.ndarray:
    triangles = np.asarray(triangles)
    if triangles.ndim != 2 or triangles.shape[1] != 3:
        raise ValueError(f"triangles: expected shape (m, 3), got shape {triangles.shape}")
    if triangles.size and not np.issubdtype(triangles.dtype, np.integer):
        raise TypeError(f"triangles: expected integer vertex indices, got dtype {triangles.dtype}")
    triangles = triangles.astype(np.int64)
    if triangles.size and (triangles.min() < 0 or triangles.max() >= n_vertices):
        raise ValueError(f"triangles: vertex indices must be in 0..{n_vertices - 1}")
    return triangles


def _unit(vector, name: str) -> np.ndarray:
    vector = as_float_array(vector, name, last_dim=3, ndim=1)
    length = float(np.linalg.norm(vector))
    if length < 1e-12:
        raise ValueError(f"{name}: must not be the zero vector")
    return vector / length


# ------------------------------------------------------------------------------ volume
def _cap_holes(positions: np.ndarray, triangles: np.ndarray):
    """Close each boundary loop with a fan to the centroid of its vertices."""
    n = len(positions)
    directed = triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    keys = directed[:, 0] * n + directed[:, 1]
    boundary = directed[~np.isin(directed[:, 1] * n + directed[:, 0], keys)]
    if len(boundary) == 0:
        return positions, triangles
    graph = scipy.sparse.coo_matrix((np.ones(len(boundary)), (boundary[:, 0], boundary[:, 1])), shape=(n, n))
    from scipy.sparse.csgraph import connected_components  # loaded with the first measurement

    _, labels = connected_components(graph, directed=False)
    hole_of_edge = labels[boundary[:, 0]]
    holes, hole_index = np.unique(hole_of_edge, return_inverse=True)
    centres = np.zeros((len(holes), 3))
    members = np.unique(boundary[:, 0])
    member_hole = np.searchsorted(holes, labels[members])
    np.add.at(centres, member_hole, positions[members])
    centres /= np.bincount(member_hole, minlength=len(holes))[:, None]
    caps = np.stack([boundary[:, 1], boundary[:, 0], n + hole_index], axis=1)
    return np.concatenate([positions, centres]), np.concatenate([triangles, caps])


def mesh_volume(positions, triangles, close_holes: bool = False) -> float:
    """Volume enclosed by a triangle mesh, by the divergence theorem.

    ``V = Σ_triangles a . (b x c) / 6`` over the triangles' corners ``(a, b, c)``.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
    triangles : array_like of int, shape (m, 3)
        Counter-clockwise seen from outside (then the volume is positive).
    close_holes : bool
        Close every boundary loop with a fan of triangles to the centroid of its vertices
        first (for open meshes, whose volume is otherwise not defined).

    Returns
    -------
    float
        Signed volume: positive for outward winding, negative for inward.
    """
    positions = _check_positions(positions)
    triangles = _check_triangles(triangles, len(positions))
    if close_holes:
        positions, triangles = _cap_holes(positions, triangles)
    a, b, c = (positions[triangles[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0)


# ------------------------------------------------------------------------ cross-section
def _plane_frame(normal: np.ndarray):
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(normal, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(normal, u)


def cross_section_loops(positions, triangles, origin, normal) -> list:
    """The curves where a plane cuts a triangle mesh.

    Vertices with signed distance ``>= 0`` count as above the plane, the others below, so
    every triangle with corners on both sides is crossed by exactly one segment between two
    of its edges; segments are chained through the shared edges. A closed manifold mesh gives
    closed loops; a mesh with holes can also give open chains.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
    triangles : array_like of int, shape (m, 3)
    origin : array_like, shape (3,)
        A point of the plane.
    normal : array_like, shape (3,)
        The plane's normal (any non-zero length).

    Returns
    -------
    list of numpy.ndarray, each shape (k, 3)
        One ordered polyline per curve. For a closed loop the first point is not repeated
        at the end.
    """
    positions = _check_positions(positions)
    triangles = _check_triangles(triangles, len(positions))
    origin = as_float_array(origin, "origin", last_dim=3, ndim=1)
    normal = _unit(normal, "normal")
    n = len(positions)
    distance = (positions - origin) @ normal
    above = distance >= 0
    side = above[triangles]
    crossed = np.any(side, axis=1) & ~np.all(side, axis=1)
    tris, side = triangles[crossed], side[crossed]
    if len(tris) == 0:
        return []
    starts = tris
    ends = tris[:, [1, 2, 0]]
    cut = side != side[:, [1, 2, 0]]
    keys = np.minimum(starts, ends) * n + np.maximum(starts, ends)
    pair = keys[cut].reshape(-1, 2)
    nodes, segments = np.unique(pair, return_inverse=True)
    segments = segments.reshape(-1, 2)
    a, b = nodes // n, nodes % n
    t = distance[a] / (distance[a] - distance[b])
    points = positions[a] + t[:, None] * (positions[b] - positions[a])
    return [points[chain] for chain in _chains(len(nodes), segments)]


def _chains(n_nodes: int, segments: np.ndarray) -> list:
    """Walk segments (pairs of node ids) into chains of node ids; loops come out closed."""
    neighbours = [[] for _ in range(n_nodes)]
    for s, (u, v) in enumerate(segments.tolist()):
        neighbours[u].append((v, s))
        neighbours[v].append((u, s))
    used = np.zeros(len(segments), dtype=bool)
    ends = [node for node in range(n_nodes) if len(neighbours[node]) % 2]
    chains = []
    for start in ends + list(range(n_nodes)):
        while any(not used[s] for _, s in neighbours[start]):
            chain, node = [start], start
            while True:
                step = next(((v, s) for v, s in neighbours[node] if not used[s]), None)
                if step is None:
                    break
                used[step[1]] = True
                node = step[0]
                if node == start:
                    break
                chain.append(node)
            chains.append(np.array(chain))
    return chains


def _loop_area_and_distance(loop2d: np.ndarray):
    """|Shoelace area|, whether the origin is inside (even-odd rule), distance to the origin."""
    x, y = loop2d[:, 0], loop2d[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    area = 0.5 * abs(float(np.sum(x * yn - xn * y)))
    straddles = (y > 0) != (yn > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        crossing_x = np.where(straddles, x + (0.0 - y) * (xn - x) / (yn - y), -np.inf)
    inside = bool(np.count_nonzero(straddles & (crossing_x > 0)) % 2)
    edge = np.stack([xn - x, yn - y], axis=1)
    length2 = np.einsum("ij,ij->i", edge, edge)
    s = np.clip(
        np.divide(-np.einsum("ij,ij->i", loop2d, edge), length2, out=np.zeros_like(length2), where=length2 > 0), 0, 1
    )
    closest = loop2d + s[:, None] * edge
    return area, inside, float(np.min(np.linalg.norm(closest, axis=1)))


def cross_section_area(positions, triangles, origin, normal) -> float:
    """Area of the mesh's cross-section by a plane, around ``origin``.

    The plane through ``origin`` with normal ``normal`` cuts the mesh into curves
    (:func:`cross_section_loops`); each is expressed in an orthonormal 2D frame of the plane
    and its area computed with the shoelace formula (open chains are closed by a straight
    segment). The curve measured is the one around ``origin`` (containing it; the nearest such
    curve if several do), else the curve nearest ``origin``: slicing a humanoid at the elbow
    measures the arm, not the torso the same plane also cuts.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
    triangles : array_like of int, shape (m, 3)
    origin : array_like, shape (3,)
        The plane's point, e.g. the joint.
    normal : array_like, shape (3,)
        The plane's normal (any non-zero length).

    Returns
    -------
    float
        The area (>= 0); 0 when the plane misses the mesh. A self-intersecting (pinched)
        curve's lobes count with opposite signs, so a section twisted into a figure eight
        measures close to 0, as it should for a collapsed limb.
    """
    loops = cross_section_loops(positions, triangles, origin, normal)
    if not loops:
        return 0.0
    origin = np.asarray(origin, dtype=np.float64)
    u, v = _plane_frame(_unit(normal, "normal"))
    best = None
    for loop in loops:
        relative = loop - origin
        area, inside, distance = _loop_area_and_distance(np.stack([relative @ u, relative @ v], axis=1))
        rank = (not inside, distance)
        if best is None or rank < best[0]:
            best = (rank, area)
    return best[1]


# ---------------------------------------------------------------------------- sweeps
@dataclass(frozen=True, eq=False)
class SweepResult:
    """Measurements of one joint over a sweep of angles.

    Attributes
    ----------
    kind : str
        ``"bend"`` or ``"twist"``.
    method : str
        The :data:`DEFORMERS` key, or the name of the function that deformed.
    bone : str
        The bone that was rotated; the joint is at its head.
    angles : numpy.ndarray, shape (m,)
        Angles in radians.
    area : numpy.ndarray, shape (m,)
        Cross-section area at the joint.
    min_radius : numpy.ndarray, shape (m,)
        Smallest distance of the joint ring's vertices from the joint axis.
    volume : numpy.ndarray, shape (m,)
        Volume of the deformed mesh (holes closed).
    rest_area, rest_min_radius, rest_volume : float
        The same measurements in the rest pose.
    """

    kind: str
    method: str
    bone: str
    angles: np.ndarray
    area: np.ndarray
    min_radius: np.ndarray
    volume: np.ndarray
    rest_area: float
    rest_min_radius: float
    rest_volume: float

    @property
    def degrees(self) -> np.ndarray:
        """The angles in degrees, shape (m,)."""
        return np.degrees(self.angles)

    @property
    def area_ratio(self) -> np.ndarray:
        """``area / rest_area``, shape (m,)."""
        return self.area / self.rest_area

    @property
    def radius_ratio(self) -> np.ndarray:
        """``min_radius / rest_min_radius``, shape (m,)."""
        return self.min_radius / self.rest_min_radius

    @property
    def volume_ratio(self) -> np.ndarray:
        """``volume / rest_volume``, shape (m,)."""
        return self.volume / self.rest_volume

    def table(self) -> str:
        """The measurements as a plain-text table, relative to the rest pose."""
        lines = [
            f"{self.kind} of {self.bone!r} with {self.method.upper()}",
            f"{'angle (deg)':>11}  {'area/rest':>9}  {'min radius/rest':>15}  {'volume/rest':>11}",
        ]
        for row in zip(self.degrees, self.area_ratio, self.radius_ratio, self.volume_ratio):
            lines.append(f"{row[0]:11.1f}  {row[1]:9.3f}  {row[2]:15.3f}  {row[3]:11.3f}")
        return "\n".join(lines)


def _prepare(mesh, skeleton, bone, bones_per_vertex, exponent):
    check_instance(skeleton, "skeleton", Skeleton)
    check_instance(mesh, "mesh", (Mesh, Binding))
    if isinstance(mesh, Binding):
        binding = mesh
        if binding.names != skeleton.names:
            raise ValueError("mesh: the binding was made for a skeleton with other bones than skeleton's")
    else:
        binding = bind(mesh, skeleton, bones_per_vertex=bones_per_vertex, exponent=exponent)
    return binding, _joint_index(skeleton.names, skeleton.parents, bone)


def _joint_index(names, parents, bone) -> int:
    """Index of ``bone``, which must have a parent (the joint is at its head)."""
    check_choice(bone, "bone", names)
    index = names.index(bone)
    if parents[index] < 0:
        raise ValueError(f"bone: {bone!r} is the root; the joint measured is at a bone's head, which needs a parent")
    return index


def _check_angles(angles) -> np.ndarray:
    angles = as_float_array(angles, "angles")
    if angles.ndim != 1 or angles.size == 0:
        raise ValueError(f"angles: expected a non-empty 1-D array of radians, got shape {angles.shape}")
    return angles


def _joint_frame(pose, index: int):
    parent = pose.parents[index]
    incoming = pose.tails[parent] - pose.heads[parent]
    outgoing = pose.tails[index] - pose.heads[index]
    bisector = incoming / np.linalg.norm(incoming) + outgoing / np.linalg.norm(outgoing)
    return pose.heads[index], bisector / np.linalg.norm(bisector)


def joint_plane(pose: Pose, bone: str) -> tuple[np.ndarray, np.ndarray]:
    """The plane the measurements cut a joint with: through ``bone``'s head, its normal the
    bisector of the parent's and the bone's directions.

    Parameters
    ----------
    pose : Pose
        Forward kinematics of the skeleton, in any pose.
    bone : str
        A bone with a parent; the joint is at its head.

    Returns
    -------
    origin : numpy.ndarray, shape (3,)
        The bone's head.
    normal : numpy.ndarray, shape (3,)
        Unit length. Pass both to :func:`cross_section_area` for the joint's cross-section.
    """
    check_instance(pose, "pose", Pose)
    return _joint_frame(pose, _joint_index(pose.names, pose.parents, bone))


def _ring(binding: Binding, skeleton: Skeleton, index: int) -> np.ndarray:
    mesh = binding.mesh
    origin, normal = _joint_frame(skeleton.forward_kinematics(), index)
    near_bones = np.isin(binding.bone_indices[:, 0], [index, skeleton.parents[index]])
    distance = np.abs((mesh.positions - origin) @ normal)
    edges = mesh.positions[mesh.triangles[:, [1, 2, 0]]] - mesh.positions[mesh.triangles]
    band = float(np.min(distance[near_bones])) + 0.5 * float(np.mean(np.linalg.norm(edges, axis=-1)))
    return np.nonzero(near_bones & (distance <= band))[0]


def _measure(positions, triangles, pose, index, ring):
    origin, normal = _joint_frame(pose, index)
    relative = positions[ring] - origin
    radial = relative - (relative @ normal)[:, None] * normal
    return (
        cross_section_area(positions, triangles, origin, normal),
        float(np.min(np.linalg.norm(radial, axis=1))),
        mesh_volume(positions, triangles, close_holes=True),
    )


def _sweep(kind, mesh, skeleton, bone, angles, method, bones_per_vertex, exponent, offset_axis):
    deform = method if callable(method) else DEFORMERS[check_choice(method, "method", tuple(DEFORMERS))]
    method = getattr(method, "__name__", "custom") if callable(method) else method
    angles = _check_angles(angles)
    binding, index = _prepare(mesh, skeleton, bone, bones_per_vertex, exponent)
    if kind == "bend" and np.any(np.abs(angles) >= math.pi - 1e-6):
        raise ValueError("angles: a bend of 180 degrees folds the bone back onto its parent; use |angle| < pi")
    ring = _ring(binding, skeleton, index)
    triangles = binding.mesh.triangles
    rest_pose = skeleton.forward_kinematics()
    rest = _measure(deform(binding, rest_pose), triangles, rest_pose, index, ring)
    posed = skeleton.copy()
    rest_rotation = skeleton.rotations[index]
    rows = []
    for angle in angles:
        posed.set_rotation(bone, quat.multiply(rest_rotation, quat.from_axis_angle(offset_axis, angle)))
        pose = posed.forward_kinematics()
        rows.append(_measure(deform(binding, pose), triangles, pose, index, ring))
    area, radius, volume = (np.array(column) for column in zip(*rows))
    return SweepResult(kind, method, bone, angles.copy(), area, radius, volume, *rest)


def twist_sweep(mesh, skeleton, bone, angles, method="lbs", bones_per_vertex=4, exponent=2.0) -> SweepResult:
    """Twist ``bone`` about its own axis through ``angles`` and measure its head's joint.

    Each angle sets the bone's rotation to ``rest_rotation * from_axis_angle((0, 1, 0),
    angle)``, skins the mesh and measures the cross-section area, the joint ring's minimum
    radius and the volume (see the module documentation).

    Parameters
    ----------
    mesh : Mesh or Binding
        A rest-pose mesh, bound here to ``skeleton`` in its current pose with
        ``bones_per_vertex`` and ``exponent``; or an existing binding to ``skeleton`` (then
        those two are not used).
    skeleton : Skeleton
        Its current rotations are the rest of the sweep; it is not modified.
    bone : str
        A bone with a parent, e.g. ``"bone1"`` of :func:`skinlab.models.tube` or
        ``"forearm_l"`` of the humanoid.
    angles : array_like, shape (m,)
        Twist angles in radians.
    method : str or callable
        A key of :data:`DEFORMERS`: ``"lbs"`` (linear blend), ``"dqs"`` (dual quaternion) or
        ``"delta_mush"`` (delta mush over linear blend); or a function
        ``deform(binding, pose) -> positions (n, 3)``.
    bones_per_vertex : int
    exponent : float
        Binding parameters, see :func:`skinlab.bind`.

    Returns
    -------
    SweepResult
        ``area``, ``min_radius``, ``volume`` of shape (m,) and the rest values.

    Examples
    --------
    >>> import numpy as np
    >>> from skinlab import models, artifacts
    >>> mesh, skeleton = models.tube()
    >>> lbs = artifacts.twist_sweep(mesh, skeleton, "bone1", np.radians([0, 180]))
    >>> bool(lbs.radius_ratio[1] < 0.2)
    True
    """
    return _sweep("twist", mesh, skeleton, bone, angles, method, bones_per_vertex, exponent, BONE_DIRECTION)


def bend_sweep(
    mesh, skeleton, bone, angles, method="lbs", axis=(0.0, 0.0, 1.0), bones_per_vertex=4, exponent=2.0
) -> SweepResult:
    """Bend ``bone`` away from its parent's direction through ``angles`` and measure its head's joint.

    Each angle sets the bone's rotation to ``rest_rotation * from_axis_angle(axis, angle)``,
    a rotation about an axis of the bone's own frame perpendicular to the bone, skins the
    mesh and measures the cross-section area in the plane bisecting the joint, the joint
    ring's minimum radius and the volume (see the module documentation).

    Parameters
    ----------
    mesh, skeleton, method, bones_per_vertex, exponent
        As in :func:`twist_sweep`: a rest-pose mesh (bound here) or a binding to ``skeleton``, whose
        current rotations are the rest of the sweep, the deformer, the binding parameters.
    bone : str
        A bone with a parent.
    angles : array_like, shape (m,)
        Bend angles in radians, ``|angle| < pi``.
    axis : array_like, shape (3,)
        Hinge axis in the bone's frame; its component along the bone ``(0, 1, 0)`` is
        removed. Default ``(0, 0, 1)``: for the tube, a bend in the XY plane.

    Returns
    -------
    SweepResult

    Notes
    -----
    Beyond about 150 degrees the bisecting plane runs along the folded limb instead of
    across it, so the area stops being a cross-section of the joint.
    """
    axis = as_float_array(axis, "axis", last_dim=3, ndim=1)
    axis = axis - (axis @ BONE_DIRECTION) * BONE_DIRECTION
    if np.linalg.norm(axis) < 1e-9:
        raise ValueError("axis: must not be parallel to the bone (0, 1, 0); that would be a twist")
    return _sweep("bend", mesh, skeleton, bone, angles, method, bones_per_vertex, exponent, axis / np.linalg.norm(axis))
