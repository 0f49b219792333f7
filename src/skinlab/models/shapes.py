"""Procedural example models: a limb tube, a humanoid and the thesis's DNA double helix.

Every function returns ``(Mesh, Skeleton)`` in the bind (rest) pose, generated from code
alone: nothing is downloaded and every call with the same arguments returns the same
numbers. Results are cached: meshes are immutable and shared, and each call hands out a
fresh copy of the skeleton, so posing a returned skeleton never changes later results.

Coordinates follow skinlab's conventions: right-handed, Y up, units roughly metres.

* :func:`tube` is a capped cylinder along +Y over a chain of 2 or 3 bones: the classic
  joint test for bending and twisting (thesis figures 8 and 11).
* :func:`humanoid` is one closed, smooth, manifold body with arms spread and legs apart
  (the rest pose the thesis recommends, section 3.2), 1.8 units tall, facing +Z, with a
  43-bone skeleton, at any vertex count from 500 to 100,000.
* :func:`helix` is the DNA double helix of the thesis's figure 22, bound to one chain of
  bones along its axis.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.mesh import Mesh
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_int, check_real
from skinlab.core.weights import point_segment_distance
from skinlab.core.weights.parts import BodyParts
from skinlab.models._isosurface import decimate, marching_tetrahedra, neighbour_mean, vertex_adjacency

__all__ = ["tube", "humanoid", "humanoid_skeleton", "helix", "HUMANOID_SIDES", "HUMANOID_FINGERS", "HUMANOID_PARTS"]

HUMANOID_SIDES = ("_l", "_r")
"""Name suffixes of the humanoid's sides: ``_l`` is the character's own left, at +X (the
character faces +Z with Y up), ``_r`` its right, at -X."""

HUMANOID_FINGERS = ("thumb", "index", "middle", "ring", "pinky")
"""Digits of each humanoid hand. ``<digit>1`` is the metacarpal (inside the palm, from the
hand bone's tail to the knuckle), ``<digit>2`` the finger itself."""

HUMANOID_PARTS = BodyParts(
    bones={
        "torso": ("hips", "spine", "chest", "neck", "head"),
        **{
            f"arm{side}": tuple(
                f"{bone}{side}"
                for bone in ("upper_arm", "forearm", "hand", *(f"{d}{i}" for d in HUMANOID_FINGERS for i in (1, 2)))
            )
            for side in HUMANOID_SIDES
        },
        **{f"leg{side}": tuple(f"{b}{side}" for b in ("thigh", "shin", "foot", "toe")) for side in HUMANOID_SIDES},
        "calf_l": ("shin_l",),
    },
    leaks=(
        ("calf_l", ("leg_r",)),
        ("leg_l", ("leg_r",)),
        ("leg_r", ("leg_l",)),
        ("arm_l", ("torso",)),
        ("torso", ("arm_l", "arm_r")),
        ("arm_l", ("arm_r", "leg_l", "leg_r")),
    ),
    joints=(("knee", "shin_l", -1.0), ("elbow", "forearm_l", 1.0)),
    name="humanoid",
)
"""Parts of :func:`humanoid` by their bones (``HUMANOID_PARTS["leg_l"]``), with the leaks and
joints :func:`skinlab.weight_quality.weight_report` measures on it. The girdle bones
(``clavicle``, ``pelvis``), which join a limb to the torso inside the shoulder and the hip,
belong to no part. The thesis's leak is the left calf (``calf_l``, the vertices nearest
``shin_l``) on the right leg; the knee (``shin_l``'s head) bends backwards, the elbow forwards."""


def _fresh(cached):
    """The cached (immutable) mesh and a copy of the cached skeleton, which callers may edit."""
    mesh, skeleton = cached
    return mesh, skeleton.copy()


# ------------------------------------------------------------------------- skeletons
def _frame(direction, reference) -> np.ndarray:
    """Rotation matrix whose Y column is ``direction`` and Z column leans to ``reference``."""
    y = np.asarray(direction, dtype=np.float64)
    y = y / np.linalg.norm(y)
    z = np.asarray(reference, dtype=np.float64)
    z = z - (z @ y) * y
    z = z / np.linalg.norm(z)
    return np.column_stack([np.cross(y, z), y, z])


def _skeleton_from_points(root_position, bones) -> Skeleton:
    """Build a skeleton from world head/tail points.

    Parameters
    ----------
    root_position : array_like, shape (3,)
    bones : list of (name, parent, head, tail, reference)
        In topological order. ``head`` must equal the parent's ``tail`` (the root's head is
        ``root_position``); ``reference`` is the world direction the bone's local +Z axis
        leans towards (its roll).
    """
    skeleton = Skeleton(root_position)
    world = {}
    for name, parent, head, tail, reference in bones:
        head = np.asarray(head, dtype=np.float64)
        tail = np.asarray(tail, dtype=np.float64)
        orientation = quat.from_matrix(_frame(tail - head, reference))
        world[name] = orientation
        relative = orientation if parent is None else quat.multiply(quat.conjugate(world[parent]), orientation)
        skeleton.add_bone(name, parent, float(np.linalg.norm(tail - head)), relative)
    return skeleton


def _chain(n_bones: int, length: float) -> Skeleton:
    """Bones ``bone0 .. bone{n-1}`` along +Y from the origin, each ``length`` long."""
    skeleton = Skeleton((0.0, 0.0, 0.0))
    for i in range(n_bones):
        skeleton.add_bone(f"bone{i}", None if i == 0 else f"bone{i - 1}", length)
    return skeleton


# ------------------------------------------------------------------------------ tubes
def _swept_tube(rings: np.ndarray, bottom: np.ndarray, top: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Closed tube through rings of vertices, with flat caps fanned from two centres.

    Parameters
    ----------
    rings : ndarray, shape (r, s, 3)
        ``r >= 2`` rings of ``s >= 3`` vertices each, in the same angular order.
    bottom, top : ndarray, shape (3,)
        Cap centres next to the first and the last ring.

    Returns
    -------
    positions : ndarray, shape (r * s + 2, 3)
    triangles : ndarray, shape (2 * r * s, 3), int64
        Outward (counter-clockwise seen from outside).
    """
    r, s = rings.shape[:2]
    positions = np.concatenate([rings.reshape(-1, 3), bottom[None], top[None]])
    i, j = np.meshgrid(np.arange(r - 1), np.arange(s), indexing="ij")
    a = i * s + j
    b = i * s + (j + 1) % s
    c = (i + 1) * s + (j + 1) % s
    d = (i + 1) * s + j
    sides = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    ring = np.arange(s)
    last = (r - 1) * s
    caps_bottom = np.stack([np.full(s, r * s), (ring + 1) % s, ring], -1)
    caps_top = np.stack([np.full(s, r * s + 1), last + ring, last + (ring + 1) % s], -1)
    triangles = np.concatenate([sides, caps_bottom, caps_top]).astype(np.int64)
    if _signed_volume(positions, triangles) < 0:
        triangles = triangles[:, ::-1].copy()
    return positions, triangles


def _signed_volume(positions: np.ndarray, triangles: np.ndarray) -> float:
    a, b, c = (positions[triangles[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0)


@functools.lru_cache(maxsize=32)
def _tube(n_bones, length, radius, rings_per_bone, segments):
    y = np.linspace(0.0, length, n_bones * rings_per_bone + 1)
    angle = 2.0 * np.pi * np.arange(segments) / segments
    rings = np.stack(
        np.broadcast_arrays(radius * np.cos(angle)[None, :], y[:, None], -radius * np.sin(angle)[None, :]), axis=-1
    )
    positions, triangles = _swept_tube(rings, np.zeros(3), np.array([0.0, length, 0.0]))
    return Mesh(positions, triangles), _chain(n_bones, length / n_bones)


def tube(n_bones=2, length=2.0, radius=0.25, rings_per_bone=16, segments=24):
    """A capped cylinder along +Y over a chain of bones: the classic joint test.

    The cylinder stands on the origin: its bottom cap lies in the plane y = 0, its top cap
    in y = ``length``. The skeleton is a straight chain ``bone0``, ``bone1`` (, ``bone2``)
    of equal bones along the axis; the root's head is the origin (``root_position``) and
    all relative rotations are the identity. Bend or twist ``bone1`` to see flattening and
    the candy-wrapper effect (thesis figure 11).

    Parameters
    ----------
    n_bones : int
        Number of bones, 2 or 3.
    length : float
        Height of the cylinder, > 0.
    radius : float
        Radius of the cylinder, > 0.
    rings_per_bone : int
        Rings of vertices per bone along the axis, 1 to 1000.
    segments : int
        Vertices per ring, 3 to 1000.

    Returns
    -------
    mesh : Mesh
        A closed manifold: ``n_bones * rings_per_bone + 1`` rings of ``segments`` vertices
        plus one centre vertex per cap, so ``n_vertices = segments * (n_bones *
        rings_per_bone + 1) + 2`` and ``n_triangles = 2 * (n_vertices - 2)``.
    skeleton : Skeleton
        ``n_bones`` bones of length ``length / n_bones``.

    Raises
    ------
    ValueError
        A bad argument (wrong type, out of range, not finite); the message names it.
    """
    return _fresh(
        _tube(
            check_int(n_bones, "n_bones", 2, 3),
            check_real(length, "length", positive=True),
            check_real(radius, "radius", positive=True),
            check_int(rings_per_bone, "rings_per_bone", 1, 1000),
            check_int(segments, "segments", 3, 1000),
        )
    )


# ------------------------------------------------------------------------------ helix
@functools.lru_cache(maxsize=32)
def _helix(turns, n_bones, height, radius, strand_radius, rungs_per_turn, rung_radius, segments, samples_per_turn):
    angle = 2.0 * np.pi * np.arange(segments) / segments
    cos_a, sin_a = np.cos(angle)[None, :, None], np.sin(angle)[None, :, None]
    n_samples = max(2, int(math.ceil(samples_per_turn * turns)) + 1)
    t = np.linspace(0.0, 1.0, n_samples)
    omega = 2.0 * np.pi * turns
    parts = []
    for phase in (0.0, np.pi):
        theta = omega * t + phase
        centre = np.stack([radius * np.cos(theta), height * t, radius * np.sin(theta)], -1)
        tangent = np.stack(
            [-radius * omega * np.sin(theta), np.full_like(t, height), radius * omega * np.cos(theta)], -1
        )
        tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
        inward = np.stack([-np.cos(theta), np.zeros_like(t), -np.sin(theta)], -1)
        binormal = np.cross(tangent, inward)
        rings = centre[:, None, :] + strand_radius * (cos_a * inward[:, None, :] + sin_a * binormal[:, None, :])
        parts.append(_swept_tube(rings, centre[0], centre[-1]))
    n_rungs = max(1, int(round(rungs_per_turn * turns)))
    for k in range(n_rungs):
        s = (k + 0.5) / n_rungs
        theta = omega * s
        ends = np.array([[radius * np.cos(theta + p), height * s, radius * np.sin(theta + p)] for p in (0.0, np.pi)])
        axis = (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
        u = np.cross(axis, [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(axis, u)
        rings = ends[:, None, :] + rung_radius * (cos_a[0] * u + sin_a[0] * v)[None, :, :]
        parts.append(_swept_tube(rings, ends[0], ends[1]))
    positions, triangles, offset = [], [], 0
    for p, tri in parts:
        positions.append(p)
        triangles.append(tri + offset)
        offset += len(p)
    mesh = Mesh(np.concatenate(positions), np.concatenate(triangles))
    return mesh, _chain(n_bones, height / n_bones)


def helix(
    turns=3.0,
    n_bones=12,
    height=3.0,
    radius=0.5,
    strand_radius=0.08,
    rungs_per_turn=10,
    rung_radius=0.035,
    segments=12,
    samples_per_turn=48,
):
    """The DNA double helix of the thesis's figure 22, bound to a chain along its axis.

    Two strands wind around the Y axis from y = 0 to y = ``height``, half a turn apart;
    straight rungs (the base pairs) join them through the axis. The skeleton is a straight
    chain ``bone0 .. bone{n_bones-1}`` along the axis from the origin, so twisting the
    bones about their own (Y) axes twists the helix: skinning is not only for characters.

    The mesh is several closed, consistently oriented manifold components: two capped
    strand tubes and ``round(rungs_per_turn * turns)`` capped rung cylinders whose ends
    are buried inside the strands (they intersect the strands rather than being welded).

    Parameters
    ----------
    turns : float
        Number of turns of each strand, 0 < turns <= 50.
    n_bones : int
        Number of bones along the axis, 1 to 200.
    height : float
        Height of the helix, > 0.
    radius : float
        Distance of the strand centre lines from the axis, > 0.
    strand_radius : float
        Radius of each strand tube, 0 < strand_radius < radius.
    rungs_per_turn : int
        Rungs per turn (real DNA has about 10.5 base pairs per turn), 1 to 100.
    rung_radius : float
        Radius of each rung, 0 < rung_radius <= strand_radius.
    segments : int
        Vertices around each tube, 3 to 256.
    samples_per_turn : int
        Rings of vertices per turn along each strand, 4 to 1000.

    Returns
    -------
    mesh : Mesh
        Strands and rungs; per strand ``segments * (ceil(samples_per_turn * turns) + 1) + 2``
        vertices, per rung ``2 * segments + 2``.
    skeleton : Skeleton
        ``n_bones`` bones of length ``height / n_bones``, root head at the origin.

    Raises
    ------
    ValueError
        A bad argument (wrong type, out of range, not finite); the message names it.
    """
    turns = check_real(turns, "turns", high=50, positive=True)
    radius = check_real(radius, "radius", positive=True)
    strand_radius = check_real(strand_radius, "strand_radius", positive=True)
    if strand_radius >= radius:
        raise ValueError(f"strand_radius: must be smaller than radius ({radius!r}), got {strand_radius!r}")
    rung_radius = check_real(rung_radius, "rung_radius", positive=True)
    if rung_radius > strand_radius:
        raise ValueError(f"rung_radius: must not exceed strand_radius ({strand_radius!r}), got {rung_radius!r}")
    return _fresh(
        _helix(
            turns,
            check_int(n_bones, "n_bones", 1, 200),
            check_real(height, "height", positive=True),
            radius,
            strand_radius,
            check_int(rungs_per_turn, "rungs_per_turn", 1, 100),
            rung_radius,
            check_int(segments, "segments", 3, 256),
            check_int(samples_per_turn, "samples_per_turn", 4, 1000),
        )
    )


# ---------------------------------------------------------------- signed distances
def _smooth_min(a, b, k):
    """Polynomial smooth minimum (blend radius ``k``); 1-Lipschitz like its inputs."""
    h = np.maximum(k - np.abs(a - b), 0.0) / k
    return np.minimum(a, b) - h * h * k * 0.25


class _RoundCone:
    """Exact signed distance to a cone with rounded ends (radii r1 at a, r2 at b)."""

    def __init__(self, a, b, r1, r2):
        self.a = np.asarray(a, dtype=np.float64)
        self.b = np.asarray(b, dtype=np.float64)
        self.r1, self.r2 = float(r1), float(r2)
        ba = self.b - self.a
        self.l2 = float(ba @ ba)
        self.rr = self.r1 - self.r2
        self.a2 = self.l2 - self.rr * self.rr

    def bounds(self):
        r = max(self.r1, self.r2)
        return np.minimum(self.a, self.b) - r, np.maximum(self.a, self.b) + r

    def distance(self, x, y, z):
        ba = self.b - self.a
        px, py, pz = x - self.a[0], y - self.a[1], z - self.a[2]
        along = px * ba[0] + py * ba[1] + pz * ba[2]
        beyond = along - self.l2
        x2 = (
            (px * self.l2 - ba[0] * along) ** 2
            + (py * self.l2 - ba[1] * along) ** 2
            + (pz * self.l2 - ba[2] * along) ** 2
        )
        y2 = along * along * self.l2
        z2 = beyond * beyond * self.l2
        k = math.copysign(1.0, self.rr) * self.rr * self.rr * x2
        inv = 1.0 / self.l2
        side = (np.sqrt(x2 * self.a2 * inv) + along * self.rr) * inv - self.r1
        near_b = np.sqrt(x2 + z2) * inv - self.r2
        near_a = np.sqrt(x2 + y2) * inv - self.r1
        return np.where(
            np.sign(beyond) * self.a2 * z2 > k, near_b, np.where(np.sign(along) * self.a2 * y2 < k, near_a, side)
        )


class _Ellipsoid:
    """Near-Euclidean signed distance to an oriented ellipsoid (Quilez's k0 (k0 - 1) / k1)."""

    def __init__(self, centre, radii, axes=None):
        self.centre = np.asarray(centre, dtype=np.float64)
        self.radii = np.asarray(radii, dtype=np.float64)
        self.axes = np.eye(3) if axes is None else np.asarray(axes, dtype=np.float64)

    def bounds(self):
        extent = np.abs(self.axes) @ self.radii
        return self.centre - extent, self.centre + extent

    def distance(self, x, y, z):
        px, py, pz = x - self.centre[0], y - self.centre[1], z - self.centre[2]
        k0 = 0.0
        k1 = 0.0
        for j in range(3):
            local = px * self.axes[0, j] + py * self.axes[1, j] + pz * self.axes[2, j]
            k0 = k0 + (local / self.radii[j]) ** 2
            k1 = k1 + (local / self.radii[j] ** 2) ** 2
        k0, k1 = np.sqrt(k0), np.sqrt(k1)
        safe = k1 > 1e-9
        return np.where(safe, k0 * (k0 - 1.0) / np.where(safe, k1, 1.0), -self.radii.min())


class _Body:
    """A signed distance field folded from primitives with smooth minima.

    ``parts`` is a list of ``(primitive, blend)``. They are folded in order of decreasing
    blend radius (stable), each blended into the union of those before it. A primitive is
    evaluated only inside its bounding box grown by a margin of a few blend radii; beyond
    that it is far enough that the field near the surface, and its sign everywhere, are
    unchanged.
    """

    def __init__(self, parts):
        self.parts = sorted(parts, key=lambda part: -part[1])
        lows, highs = zip(*(p.bounds() for p, _ in self.parts))
        margins = np.array([3.75 * blend + 0.01 for _, blend in self.parts])
        self.low = np.array(lows) - margins[:, None]
        self.high = np.array(highs) + margins[:, None]
        self.lower = np.min(lows, axis=0)
        self.upper = np.max(highs, axis=0)

    def grid(self, xs, ys, zs, reach):
        """Field on the grid ``xs x ys x zs``, exact wherever it is below ``reach``.

        Returns
        -------
        ndarray, shape (len(xs), len(ys), len(zs))
        """
        field = np.full((len(xs), len(ys), len(zs)), 1.0 + reach)
        axes = (xs, ys, zs)
        for (primitive, blend), low, high in zip(self.parts, self.low, self.high):
            start = [np.searchsorted(c, low[a] - reach) for a, c in enumerate(axes)]
            stop = [np.searchsorted(c, high[a] + reach) for a, c in enumerate(axes)]
            block = field[start[0] : stop[0], start[1] : stop[1], start[2] : stop[2]]
            d = primitive.distance(
                xs[start[0] : stop[0], None, None],
                ys[None, start[1] : stop[1], None],
                zs[None, None, start[2] : stop[2]],
            )
            block[...] = _smooth_min(block, d, blend)
        return field

    def near(self, p, slack=0.0):
        """For each primitive, the indices of the points ``p`` (n, 3) it can affect."""
        inside = np.all((p[:, None, :] > self.low - slack) & (p[:, None, :] < self.high + slack), axis=2)
        return [np.flatnonzero(column) for column in inside.T]

    def points(self, p, near):
        """Field at points ``p`` of shape (n, 3), given :meth:`near` of (nearly) ``p``."""
        field = np.ones(len(p))
        for (primitive, blend), index in zip(self.parts, near):
            q = p[index]
            field[index] = _smooth_min(field[index], primitive.distance(q[:, 0], q[:, 1], q[:, 2]), blend)
        return field

    def gradient(self, p, near, step=1e-6):
        """Field (n,) and forward-difference gradient (n, 3) at ``p`` (n, 3)."""
        f = self.points(p, near)
        grad = np.empty_like(p)
        for axis in range(3):
            shifted = p.copy()
            shifted[:, axis] += step
            grad[:, axis] = (self.points(shifted, near) - f) / step
        return f, grad


# --------------------------------------------------------------------------- humanoid
def _mirror(point):
    return np.array([-point[0], point[1], point[2]])


_UP, _FORWARD = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
"""World up and forward (metres, y up, the humanoid faces +z): the bones' roll references."""


def _humanoid_design():
    """Joint positions, bones and body primitives of the humanoid (rest pose, metres).

    The torso, then the left arm, hand and leg, each mirrored to the right side (x negated).

    Returns
    -------
    bones : list of (name, parent, head, tail, reference)
    parts : list of (primitive, blend)
    """
    bones, parts, chest_tail, hips_tail = _torso()
    arm, arm_parts = _left_arm(chest_tail)
    leg, leg_parts = _left_leg(hips_tail)
    left, left_parts = arm + leg, arm_parts + leg_parts
    for suffix, flip in (("_l", False), ("_r", True)):
        for name, parent, head, tail, reference in left:
            parent = parent if parent in ("chest", "hips") else parent + suffix
            if flip:
                head, tail = _mirror(head), _mirror(tail)
            bones.append((name + suffix, parent, head, tail, reference))
    for flip in (False, True):
        for primitive, blend in left_parts:
            if flip:
                primitive = _mirrored(primitive)
            parts.append((primitive, blend))
    return bones, parts


def _torso():
    """Hips, spine, chest, neck and head, with the pelvis, belly, chest, neck, skull and nose.

    Returns
    -------
    bones, parts : list
        As :func:`_humanoid_design`'s.
    chest_tail, hips_tail : numpy.ndarray, shape (3,)
        Where the clavicles and the pelvis bones start.
    """
    hips_head = np.array([0.0, 0.95, 0.0])
    hips_tail = np.array([0.0, 1.04, 0.0])
    spine_tail = np.array([0.0, 1.22, -0.005])
    chest_tail = np.array([0.0, 1.42, -0.01])
    neck_tail = np.array([0.0, 1.54, 0.0])
    head_tail = np.array([0.0, 1.75, 0.01])
    bones = [
        ("hips", None, hips_head, hips_tail, _FORWARD),
        ("spine", "hips", hips_tail, spine_tail, _FORWARD),
        ("chest", "spine", spine_tail, chest_tail, _FORWARD),
        ("neck", "chest", chest_tail, neck_tail, _FORWARD),
        ("head", "neck", neck_tail, head_tail, _FORWARD),
    ]
    parts = [
        (_Ellipsoid((0.0, 0.93, -0.01), (0.158, 0.125, 0.11)), 0.08),
        (_Ellipsoid((0.0, 0.83, -0.005), (0.07, 0.06, 0.085)), 0.06),
        (_Ellipsoid((0.0, 1.11, 0.0), (0.132, 0.15, 0.095)), 0.08),
        (_Ellipsoid((0.0, 1.3, 0.0), (0.163, 0.15, 0.105)), 0.08),
        (_RoundCone((0.0, 1.38, -0.015), (0.0, 1.6, 0.005), 0.058, 0.046), 0.05),
        (_Ellipsoid((0.0, 1.685, 0.015), (0.086, 0.115, 0.1)), 0.04),
        (_Ellipsoid((0.0, 1.665, 0.105), (0.016, 0.025, 0.02)), 0.012),
    ]
    return bones, parts, chest_tail, hips_tail


def _left_arm(chest_tail: np.ndarray):
    """Clavicle, upper arm, forearm and hand, hanging 30 degrees below the horizontal, then the
    fingers (:func:`_left_hand`); bones and parts as :func:`_humanoid_design`'s, unsuffixed."""
    arm = np.array([math.cos(math.radians(30.0)), -math.sin(math.radians(30.0)), 0.0])
    palm = np.cross(arm, _FORWARD)
    shoulder = np.array([0.175, 1.405, -0.01])
    elbow = shoulder + 0.28 * arm
    wrist = elbow + 0.26 * arm
    hand_tail = wrist + 0.035 * arm
    bones = [
        ("clavicle", "chest", chest_tail, shoulder, _FORWARD),
        ("upper_arm", "clavicle", shoulder, elbow, _FORWARD),
        ("forearm", "upper_arm", elbow, wrist, _FORWARD),
        ("hand", "forearm", wrist, hand_tail, _FORWARD),
    ]
    parts = [
        (_RoundCone((0.04, 1.395, -0.01), shoulder, 0.06, 0.056), 0.05),
        (_RoundCone(shoulder, elbow, 0.052, 0.04), 0.06),
        (_RoundCone(elbow, wrist, 0.04, 0.03), 0.025),
        (_Ellipsoid(wrist + 0.058 * arm, (0.02, 0.062, 0.046), np.column_stack([palm, arm, _FORWARD])), 0.02),
    ]
    fingers, finger_parts = _left_hand(wrist, hand_tail, arm, palm)
    return bones + fingers, parts + finger_parts


def _left_hand(wrist: np.ndarray, hand_tail: np.ndarray, arm: np.ndarray, palm: np.ndarray):
    """Two bones per finger (index to pinky, then the thumb) from the hand's tail, one part each;
    ``arm`` is the arm's unit direction and ``palm`` the palm's normal."""
    bones, parts = [], []
    knuckles = {"index": (0.0275, 0.068), "middle": (0.009, 0.074), "ring": (-0.009, 0.068), "pinky": (-0.0275, 0.055)}
    for digit, (across, length) in knuckles.items():
        knuckle = wrist + 0.098 * arm + across * _FORWARD
        bones.append((f"{digit}1", "hand", hand_tail, knuckle, _FORWARD))
        bones.append((f"{digit}2", f"{digit}1", knuckle, knuckle + 0.7 * length * arm, _FORWARD))
        parts.append((_RoundCone(knuckle - 0.03 * arm, knuckle + length * arm, 0.0135, 0.0115), 0.01))
    thumb_dir = (0.75 * arm + 0.66 * _FORWARD - 0.1 * palm) / np.linalg.norm(0.75 * arm + 0.66 * _FORWARD - 0.1 * palm)
    thumb_base = wrist + 0.035 * arm + 0.03 * _FORWARD + 0.035 * thumb_dir
    thumb_tip = thumb_base + 0.05 * thumb_dir
    bones.append(("thumb1", "hand", hand_tail, thumb_base, _FORWARD))
    bones.append(("thumb2", "thumb1", thumb_base, thumb_base + 0.03 * thumb_dir, _FORWARD))
    parts.append((_RoundCone(wrist + 0.03 * arm + 0.012 * _FORWARD, thumb_tip, 0.02, 0.0145), 0.015))
    return bones, parts


def _left_leg(hips_tail: np.ndarray):
    """Pelvis, thigh, shin (6 degrees out from vertical), foot and toe, with the thigh, shin,
    calf and foot; bones and parts as :func:`_humanoid_design`'s, unsuffixed."""
    hip_joint = np.array([0.09, 0.9, 0.0])
    leg = np.array([math.sin(math.radians(6.0)), -math.cos(math.radians(6.0)), 0.0])
    knee = hip_joint + 0.42 * leg
    ankle = knee + 0.40 * leg
    ball = np.array([ankle[0], 0.03, 0.125])
    toe_tip = np.array([ankle[0], 0.028, 0.185])
    bones = [
        ("pelvis", "hips", hips_tail, hip_joint, _FORWARD),
        ("thigh", "pelvis", hip_joint, knee, _FORWARD),
        ("shin", "thigh", knee, ankle, _FORWARD),
        ("foot", "shin", ankle, ball, _UP),
        ("toe", "foot", ball, toe_tip, _UP),
    ]
    parts = [
        (_RoundCone(hip_joint + (0.0, 0.02, 0.0), knee, 0.078, 0.052), 0.06),
        (_RoundCone(knee, ankle, 0.052, 0.036), 0.03),
        (_Ellipsoid(knee + 0.13 * leg + (0.0, 0.0, -0.018), (0.05, 0.11, 0.05)), 0.04),
        (_RoundCone(np.array([ankle[0], 0.04, -0.03]), np.array([ankle[0], 0.026, 0.19]), 0.04, 0.026), 0.035),
    ]
    return bones, parts


def _mirrored(primitive):
    if isinstance(primitive, _RoundCone):
        return _RoundCone(_mirror(primitive.a), _mirror(primitive.b), primitive.r1, primitive.r2)
    axes = primitive.axes.copy()
    axes[0, :] *= -1.0
    return _Ellipsoid(_mirror(primitive.centre), primitive.radii, axes)


# ------------------------------------------------------------ humanoid: polygonising
_CORNER_STEPS = ((1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, 0, 1), (0, 1, 1), (1, 1, 1))
_MT_MINIMUM = 8000
"""Fewest marching-tetrahedra vertices: coarser grids lose the fingers' shape, so smaller
humanoids are decimated from a surface of this size."""


def _sample(body, spacing):
    """The field on a grid of the given spacing, offset outwards by half a spacing.

    The offset keeps parts thinner than the grid (the mitten hands at coarse spacings)
    connected; the vertices are projected back onto the true surface afterwards.

    Returns
    -------
    values : ndarray, shape (nx, ny, nz)
    axes : tuple of three ndarrays
        Grid coordinates; x is symmetric about 0 like the body.
    offset : float
    """
    offset = 0.5 * spacing
    pad = offset + 3.0 * spacing
    half = int(math.ceil((max(-body.lower[0], body.upper[0]) + pad) / spacing))
    xs = spacing * np.arange(-half, half + 1)
    ys = (
        body.lower[1]
        - pad
        + spacing * np.arange(int(math.ceil((body.upper[1] - body.lower[1] + 2 * pad) / spacing)) + 1)
    )
    zs = (
        body.lower[2]
        - pad
        + spacing * np.arange(int(math.ceil((body.upper[2] - body.lower[2] + 2 * pad) / spacing)) + 1)
    )
    values = body.grid(xs, ys, zs, offset + spacing) - offset
    return values, (xs, ys, zs), offset


def _crossings(values) -> int:
    """Number of marching-tetrahedra vertices: sign changes on the Kuhn grid's edges."""
    inside = values < 0
    nx, ny, nz = inside.shape
    total = 0
    for dx, dy, dz in _CORNER_STEPS:
        total += int(np.count_nonzero(inside[: nx - dx, : ny - dy, : nz - dz] != inside[dx:, dy:, dz:]))
    return total


def _surface(body, wanted):
    """Marching-tetrahedra surface with from 3 % fewer to 12 % more than ``wanted`` vertices.

    The grid spacing starts from a fit of this body's count, ``n(h) ~ 7.7 / h**2 + 58 / h``,
    and is corrected with ``n ~ 1 / h**2``. Rarely, a thin part (a finger) falls between
    grid nodes so that the surface gets a tunnel; then the spacing is nudged by 0.7 % and
    the surface made again, so the result is always a topological sphere.

    Returns
    -------
    positions : ndarray, shape (n, 3)
        On the surface offset outwards by ``offset``.
    triangles : ndarray, shape (2 n - 4, 3)
    offset, spacing : float
    """
    spacing = (58.0 + math.sqrt(58.0**2 + 4.0 * wanted * 7.7)) / (2.0 * wanted)
    for _ in range(12):
        values, axes, offset = _sample(body, spacing)
        count = _crossings(values)
        if not 0.97 * wanted <= count <= 1.12 * wanted:
            spacing *= math.sqrt(count / wanted)
            continue
        positions, triangles = marching_tetrahedra(values, *axes)
        if len(triangles) == 2 * len(positions) - 4:
            return positions, triangles, offset, spacing
        spacing *= 0.993
    raise RuntimeError(f"humanoid: found no grid giving a closed genus-0 surface of about {wanted} vertices")


def _relax(body, positions, triangles, slack, iterations):
    """Project onto the surface, alternating with tangential umbrella smoothing."""
    offsets, neighbours = vertex_adjacency(triangles, len(positions))
    near = body.near(positions, slack)
    p = positions
    for step in range(iterations + 1):
        f, grad = body.gradient(p, near)
        length2 = np.maximum(np.einsum("ij,ij->i", grad, grad), 1e-12)
        p = p - (f / length2)[:, None] * grad
        if step < iterations:
            normal = grad / np.sqrt(length2)[:, None]
            move = neighbour_mean(p, offsets, neighbours) - p
            move -= np.einsum("ij,ij->i", move, normal)[:, None] * normal
            p = p + 0.5 * move
    return p


@functools.lru_cache(maxsize=16)
def _humanoid(target_vertices):
    bones, parts = _humanoid_design()
    body = _Body(parts)
    positions, triangles, offset, spacing = _surface(body, max(int(math.ceil(1.06 * target_vertices)), _MT_MINIMUM))
    positions = _relax(body, positions, triangles, offset + 3.0 * spacing, 5)
    heads = np.array([bone[2] for bone in bones])
    tails = np.array([bone[3] for bone in bones])
    thickness = point_segment_distance(positions, heads, tails).min(axis=1)
    positions, triangles = decimate(positions, triangles, target_vertices, 1.0 / np.maximum(thickness, 0.01) ** 2)
    return Mesh(positions, triangles), _skeleton_from_points(bones[0][2], bones)


def humanoid(target_vertices=12000):
    """A closed, smooth humanoid with arms spread and legs apart, and its skeleton.

    The body is a smooth union of rounded cones and ellipsoids (a signed distance field),
    polygonised by marching tetrahedra, projected onto the exact surface with tangential
    smoothing, and simplified by quadric edge collapse to exactly ``target_vertices``
    vertices (collapses that would change the topology or flip a triangle are refused;
    thin parts such as the hands are weighted to keep their shape). The result is one
    connected, closed, consistently outward-oriented 2-manifold of genus 0 (every edge in
    exactly two triangles, ``n_triangles == 2 * n_vertices - 4``).

    The character stands on y = 0, is 1.8 units tall, faces +Z and has Y up. The rest pose
    follows the thesis's advice (section 3.2): arms spread 30 degrees below horizontal,
    legs 6 degrees apart and mitten hands with the thumb apart, so that nearest-bone binding
    does not tie a left-calf vertex to the right calf. The same arguments always give the
    same mesh (results are cached; each call returns the shared immutable mesh and a fresh
    skeleton).

    Skeleton (43 bones, every head and tail inside the body; the root's head is
    ``root_position = (0, 0.95, 0)``)::

        hips (root, pointing up) -> spine -> chest -> neck -> head
        chest -> clavicle -> upper_arm -> forearm -> hand -> thumb1 -> thumb2
                                                      hand -> index1, middle1, ring1,
                                                              pinky1 -> <digit>2
        hips  -> pelvis (from the hips' tail down and out to the hip joint)
                 -> thigh -> shin -> foot -> toe

    Bones of a side end in ``_l`` (the character's own left, at +X) or ``_r`` (-X); see
    :data:`HUMANOID_SIDES` and :data:`HUMANOID_FINGERS`. The right side mirrors the left
    in x. Each bone's local Y axis points along the bone and its local Z axis leans
    towards the world's +Z (forward), or +Y (up) for the feet and toes.

    Parameters
    ----------
    target_vertices : int
        Number of vertices, 500 to 100,000 (the thesis's models had 547 to 70,410).

    Returns
    -------
    mesh : Mesh
        ``n_vertices == target_vertices`` and ``n_triangles == 2 * target_vertices - 4``.
    skeleton : Skeleton
        The bind pose: ``skeleton.forward_kinematics()`` gives the rest-pose bones.

    Raises
    ------
    ValueError
        ``target_vertices`` is not an integer from 500 to 100,000.

    Notes
    -----
    The first call for a size takes about 0.35 s at 12,000 vertices, 3.5 s at 100,000 and
    0.8 s at 500 (small bodies are decimated from an 8,000-vertex surface, because coarser
    grids lose the fingers) on a 2-core machine; repeated calls come from the cache.
    """
    return _fresh(_humanoid(check_int(target_vertices, "target_vertices", 500, 100_000)))


def humanoid_skeleton() -> Skeleton:
    """The skeleton of :func:`humanoid` alone, in its rest pose, without building the mesh.

    The same bones, lengths and rotations as ``humanoid(n)[1]`` for every ``n`` (the skeleton
    comes from the body's design, not its surface): for motion work (clips, the mixer, foot
    contacts) that needs no mesh, in microseconds instead of the mesh's fraction of a second.

    Returns
    -------
    Skeleton
        A fresh skeleton (43 bones; see :func:`humanoid`).
    """
    bones, _ = _humanoid_design()
    return _skeleton_from_points(bones[0][2], bones)
