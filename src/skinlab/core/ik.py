"""Inverse kinematics: pose a chain of bones by where its end should be (thesis section 2.3).

Forward kinematics answers "where is the hand for these joint rotations"; inverse kinematics
answers the animator's question, "which joint rotations put the hand there". A *chain* is the
path of bones from a root bone down to an end bone; its *end* is the end bone's tail. Three
solvers write the chain's rotations (relative to the parents, w-first, as everywhere):

- ``"two_bone"``: the analytic solver for two bones (law of cosines) with a pole direction
  choosing the plane of the middle joint (the elbow or knee);
- ``"ccd"``: cyclic coordinate descent: from the end bone to the root, turn each joint so that
  the end points at the target;
- ``"fabrik"``: forward and backward reaching: drag the end to the target and pull the chain
  after it, then pin the root back and push the chain out again.

Joint limits (:class:`Hinge` for knees and elbows, :class:`Cone` for shoulders and hips)
are applied to a bone's rotation relative to its parent every time a solver turns it, so
every solution respects them.

The solvers read the chain from world-space joint positions of forward kinematics (each
bone's head and the end bone's tail), not from bone lengths, so they also work when a child's
head is offset from its parent's tail, as long as that offset turns with the parent (as in
every rig format). A target beyond the chain's reach leaves the chain straight, pointing at
the target.

The inner loops use plain Python floats on 3-vectors and quaternions (tuples): on chains of a
few bones numpy's per-call cost dominates, so these private helpers are some ten times faster
than :mod:`skinlab.core.quaternion`, against which the tests check them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import as_float_array, check_choice, check_instance, check_int, check_real

__all__ = ["Hinge", "Cone", "IKResult", "solve", "chain_bones", "METHODS", "DEFAULT_ITERATIONS"]

METHODS = ("fabrik", "ccd", "two_bone")
"""The solvers :func:`solve` offers."""

DEFAULT_ITERATIONS = {"fabrik": 100, "ccd": 400, "two_bone": 1}
"""Most iterations each solver runs unless ``iterations`` is given."""

_TINY = 1e-12


# ----------------------------------------------------------- scalar vector helpers
def _sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _add_scaled(a, b, s):
    return (a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2])


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _norm(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


def _qmul(p, q):
    """Hamilton product of two w-first quaternions (tuples)."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    )


def _qconj(q):
    return (q[0], -q[1], -q[2], -q[3])


def _qnormalize(q):
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] / n, q[1] / n, q[2] / n, q[3] / n)


def _qrotate(v, q):
    """Rotate ``v`` by the unit quaternion ``q``: ``v + 2 w (u x v) + 2 u x (u x v)``."""
    w, u = q[0], (q[1], q[2], q[3])
    t = _cross(u, v)
    t = (2.0 * t[0], 2.0 * t[1], 2.0 * t[2])
    c = _cross(u, t)
    return (v[0] + w * t[0] + c[0], v[1] + w * t[1] + c[1], v[2] + w * t[2] + c[2])


def _qaxis_angle(axis, angle):
    s = math.sin(0.5 * angle)
    return (math.cos(0.5 * angle), s * axis[0], s * axis[1], s * axis[2])


def _qbetween(a, b):
    """Shortest-arc unit quaternion turning direction ``a`` into direction ``b``; ``None`` if undefined.

    Undefined when either vector is (nearly) zero or they point in opposite directions, where
    no single shortest arc exists.
    """
    na, nb = _norm(a), _norm(b)
    if na < _TINY or nb < _TINY:
        return None
    c = _cross(a, b)
    w = na * nb + _dot(a, b)
    n = math.sqrt(w * w + _dot(c, c))
    if w < 1e-12 * na * nb:
        return None
    return (w / n, c[0] / n, c[1] / n, c[2] / n)


def _wrap(angle):
    """``angle`` in ``(-pi, pi]``."""
    return angle - 2.0 * math.pi * math.ceil((angle - math.pi) / (2.0 * math.pi))


def _clamp_angle(angle, low, high):
    """The angle of ``[low, high]`` nearest to ``angle`` on the circle (all in radians)."""
    if low <= angle <= high:
        return angle
    if abs(_wrap(angle - low)) <= abs(_wrap(angle - high)):
        return low
    return high


# ---------------------------------------------------------------------- joint limits
def _as_rest(rest):
    q = quat.normalize(as_float_array(rest, "rest", last_dim=4, ndim=1), "rest")
    return tuple(float(x) for x in q)


@dataclass(frozen=True)
class Hinge:
    """A joint that turns about one axis only, within an angle range: the knee or the elbow.

    The bone's rotation relative to its parent is ``rest * qAxis(angle)`` with ``angle`` in
    ``[low, high]``: ``rest`` is the rotation at angle 0 (usually the bind pose) and ``axis``
    is given in the bone's own frame (after ``rest``; ``(1, 0, 0)`` is the bone's local X).

    Parameters
    ----------
    axis : array_like, shape (3,)
        Hinge axis ``(x, y, z)`` in the bone's frame; normalised here.
    low, high : float
        Angle range in radians, ``-pi <= low <= high <= pi``.
    rest : array_like, shape (4,), optional
        Rotation relative to the parent at angle 0, w-first. Default identity.
    """

    axis: tuple
    low: float
    high: float
    rest: tuple = (1.0, 0.0, 0.0, 0.0)

    def __post_init__(self):
        axis = as_float_array(self.axis, "axis", last_dim=3, ndim=1)
        length = float(np.linalg.norm(axis))
        if length < _TINY:
            raise ValueError("axis: the hinge axis must not be zero")
        low = check_real(self.low, "low", low=-math.pi, high=math.pi)
        high = check_real(self.high, "high", low=-math.pi, high=math.pi)
        if low > high:
            raise ValueError(f"low: must not exceed high, got low={low:g} > high={high:g}")
        object.__setattr__(self, "axis", tuple(float(x) / length for x in axis))
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)
        object.__setattr__(self, "rest", _as_rest(self.rest))

    def angle(self, rotation) -> float:
        """The hinge angle of ``rotation`` (its turn about the axis, off-axis parts ignored), radians."""
        d = _qmul(_qconj(self.rest), tuple(float(x) for x in quat.normalize(rotation, "rotation")))
        return _wrap(2.0 * math.atan2(_dot(d[1:], self.axis), d[0]))

    def _project(self, q):
        d = _qmul(_qconj(self.rest), q)
        angle = _clamp_angle(_wrap(2.0 * math.atan2(_dot(d[1:], self.axis), d[0])), self.low, self.high)
        return _qmul(self.rest, _qaxis_angle(self.axis, angle))

    def project(self, rotation) -> np.ndarray:
        """The allowed rotation nearest to ``rotation``: its turn about the axis, clamped to the range.

        Parameters
        ----------
        rotation : array_like, shape (4,)
            A rotation relative to the parent, w-first.

        Returns
        -------
        numpy.ndarray, shape (4,)
            Unit quaternion, w-first.
        """
        return np.array(self._project(tuple(float(x) for x in quat.normalize(rotation, "rotation"))))

    def violation(self, rotation) -> float:
        """Angle in radians between ``rotation`` and :meth:`project` of it (0 when allowed)."""
        return _angle_between(rotation, self.project(rotation))


@dataclass(frozen=True)
class Cone:
    """A ball joint: the bone swings within a cone and twists within a range: the shoulder or hip.

    The bone's rotation relative to its parent is ``rest * swing * twist``: ``twist`` turns about
    the bone's own axis Y by an angle in ``[twist_low, twist_high]``, then ``swing`` (about an
    axis perpendicular to Y) tilts the bone by at most ``angle`` away from its rest direction.
    This is the bend-then-twist order of :func:`skinlab.core.posing.joint_rotation`.

    Parameters
    ----------
    angle : float
        Half-angle of the cone in radians, in ``[0, pi]``.
    twist_low, twist_high : float
        Twist range in radians, ``-pi <= twist_low <= twist_high <= pi``.
    rest : array_like, shape (4,), optional
        Rotation relative to the parent at the cone's centre with no twist, w-first.
    """

    angle: float
    twist_low: float = -math.pi
    twist_high: float = math.pi
    rest: tuple = (1.0, 0.0, 0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "angle", check_real(self.angle, "angle", low=0.0, high=math.pi))
        low = check_real(self.twist_low, "twist_low", low=-math.pi, high=math.pi)
        high = check_real(self.twist_high, "twist_high", low=-math.pi, high=math.pi)
        if low > high:
            raise ValueError(f"twist_low: must not exceed twist_high, got {low:g} > {high:g}")
        object.__setattr__(self, "twist_low", low)
        object.__setattr__(self, "twist_high", high)
        object.__setattr__(self, "rest", _as_rest(self.rest))

    def swing_twist(self, rotation) -> tuple[float, float]:
        """The swing angle (in ``[0, pi]``) and the twist angle (in ``(-pi, pi]``) of ``rotation``, radians."""
        d = _qmul(_qconj(self.rest), tuple(float(x) for x in quat.normalize(rotation, "rotation")))
        swing, twist = _swing_twist(d)
        return 2.0 * math.atan2(_norm(swing[1:]), abs(swing[0])), twist

    def _project(self, q):
        swing, twist = _swing_twist(_qmul(_qconj(self.rest), q))
        if swing[0] < 0.0:
            swing = (-swing[0], -swing[1], -swing[2], -swing[3])
        sin_half = _norm(swing[1:])
        if 2.0 * math.atan2(sin_half, swing[0]) > self.angle:
            s = math.sin(0.5 * self.angle) / sin_half
            swing = (math.cos(0.5 * self.angle), s * swing[1], s * swing[2], s * swing[3])
        twist = _clamp_angle(twist, self.twist_low, self.twist_high)
        return _qmul(self.rest, _qmul(swing, _qaxis_angle((0.0, 1.0, 0.0), twist)))

    def project(self, rotation) -> np.ndarray:
        """The allowed rotation nearest to ``rotation``: swing clamped to the cone, twist to its range.

        Parameters
        ----------
        rotation : array_like, shape (4,)
            A rotation relative to the parent, w-first.

        Returns
        -------
        numpy.ndarray, shape (4,)
            Unit quaternion, w-first.
        """
        return np.array(self._project(tuple(float(x) for x in quat.normalize(rotation, "rotation"))))

    def violation(self, rotation) -> float:
        """Angle in radians between ``rotation`` and :meth:`project` of it (0 when allowed)."""
        return _angle_between(rotation, self.project(rotation))


def _swing_twist(d):
    """``d = swing * twist`` with ``twist`` about Y; returns ``(swing, twist angle in (-pi, pi])``."""
    w, y = d[0], d[2]
    n = math.hypot(w, y)
    if n < _TINY:
        return d, 0.0
    twist = (w / n, 0.0, y / n, 0.0)
    return _qmul(d, _qconj(twist)), _wrap(2.0 * math.atan2(y, w))


def _angle_between(p, q) -> float:
    p = quat.normalize(p, "rotation")
    return float(2.0 * math.acos(min(1.0, abs(float(np.dot(p, q))))))


_LIMIT_TYPES = (Hinge, Cone)


# --------------------------------------------------------------------------- chains
def chain_bones(skeleton: Skeleton, end: str, chain_length: int | None = None, root: str | None = None) -> tuple:
    """The names of the bones of a chain, from its first bone down to ``end``.

    Parameters
    ----------
    skeleton : Skeleton
    end : str
        The last bone of the chain; its tail is the chain's end.
    chain_length : int, optional
        Number of bones in the chain (at least 1).
    root : str, optional
        The first bone of the chain; must be ``end`` or one of its ancestors. Give at most one
        of ``chain_length`` and ``root``; with neither, the chain runs up to the skeleton's root.

    Returns
    -------
    tuple of str
        Parent first.

    Raises
    ------
    ValueError
        ``root`` is not above ``end``, ``chain_length`` is longer than the path to the
        skeleton's root, or both were given.
    """
    check_instance(skeleton, "skeleton", Skeleton)
    path = [skeleton.index(end)]
    parents = skeleton.parents
    while parents[path[-1]] >= 0:
        path.append(parents[path[-1]])
    names = skeleton.names
    if chain_length is not None and root is not None:
        raise ValueError("chain_length: give chain_length or root, not both")
    if chain_length is not None:
        chain_length = check_int(chain_length, "chain_length", low=1)
        if chain_length > len(path):
            raise ValueError(
                f"chain_length: {end!r} has only {len(path)} bones from the skeleton's root "
                f"({names[path[-1]]!r}) down to it, asked for {chain_length}"
            )
        path = path[:chain_length]
    elif root is not None:
        index = skeleton.index(root)
        if index not in path:
            raise ValueError(
                f"root: {root!r} is not above {end!r}, so they make no chain; "
                f"the bones above {end!r} are {[names[i] for i in path]}"
            )
        path = path[: path.index(index) + 1]
    return tuple(names[i] for i in reversed(path))


@dataclass
class _Chain:
    """A chain's state during a solve: relative rotations and bone-fixed segment vectors."""

    names: tuple
    base: tuple
    parent: tuple
    rel: list
    seg: list
    lengths: list
    limits: list
    world: list = field(default_factory=list)
    points: list = field(default_factory=list)

    @property
    def reach(self) -> float:
        return sum(self.lengths)

    def update(self, start: int = 0) -> None:
        """World orientations and joint points of bones ``start`` onwards from the relative rotations."""
        m = len(self.rel)
        del self.world[start:], self.points[start + 1 :]
        if not self.points:
            self.points.append(self.base)
        w = self.parent if start == 0 else self.world[start - 1]
        p = self.points[start]
        for k in range(start, m):
            w = _qmul(w, self.rel[k])
            p = _add_scaled(p, _qrotate(self.seg[k], w), 1.0)
            self.world.append(w)
            self.points.append(p)

    def set_world(self, k: int, world) -> None:
        """Give bone ``k`` the world orientation ``world`` (then its limit), and update what follows."""
        above = self.parent if k == 0 else self.world[k - 1]
        rel = _qnormalize(_qmul(_qconj(above), world))
        if self.limits[k] is not None:
            rel = self.limits[k]._project(rel)
        self.rel[k] = rel
        self.update(k)

    def aim(self, k: int, direction) -> None:
        """Turn bone ``k`` by the shortest arc so that its segment points along ``direction``."""
        turn = _qbetween(_sub(self.points[k + 1], self.points[k]), direction)
        if turn is not None:
            self.set_world(k, _qmul(turn, self.world[k]))

    def error(self, target) -> float:
        return _norm(_sub(self.points[-1], target))


def _read_chain(skeleton: Skeleton, names: tuple, limits) -> _Chain:
    pose = skeleton.forward_kinematics()
    index = [skeleton.index(n) for n in names]
    parent_index = skeleton.parents[index[0]]
    parent = (1.0, 0.0, 0.0, 0.0) if parent_index < 0 else tuple(float(x) for x in pose.orientations[parent_index])
    points = [tuple(float(x) for x in pose.heads[i]) for i in index] + [tuple(float(x) for x in pose.tails[index[-1]])]
    world = [tuple(float(x) for x in pose.orientations[i]) for i in index]
    seg = [_qrotate(_sub(points[k + 1], points[k]), _qconj(world[k])) for k in range(len(index))]
    rel = [tuple(float(x) for x in skeleton.rotation(n)) for n in names]
    chain_limits = [limits.get(n) for n in names]
    chain = _Chain(names, points[0], parent, rel, seg, [_norm(s) for s in seg], chain_limits)
    for k, limit in enumerate(chain_limits):
        if isinstance(limit, Hinge):
            chain.rel[k] = _off_the_stop(limit, chain.rel[k])
        elif limit is not None:
            chain.rel[k] = limit._project(chain.rel[k])
    chain.update()
    return chain


_STOP_CLEARANCE = math.radians(1.0)
"""How far :func:`_off_the_stop` moves a hinge from the end of its range."""


def _off_the_stop(hinge: Hinge, q):
    """``q`` projected onto the hinge, then moved a degree inside the range if it sits at an end.

    A hinge at its end stop (a straight knee) cannot start bending under CCD's or FABRIK's
    shortest-arc turns when they happen to point past the stop; a slight bend shows the solvers
    which way the joint folds.
    """
    q = hinge._project(q)
    d = _qmul(_qconj(hinge.rest), q)
    angle = _wrap(2.0 * math.atan2(_dot(d[1:], hinge.axis), d[0]))
    clearance = min(_STOP_CLEARANCE, 0.5 * (hinge.high - hinge.low))
    angle = min(max(angle, hinge.low + clearance), hinge.high - clearance)
    return _qmul(hinge.rest, _qaxis_angle(hinge.axis, angle))


def _check_limits(limits, skeleton: Skeleton) -> dict:
    if limits is None:
        return {}
    if not isinstance(limits, dict):
        raise TypeError(f"limits: expected a dict of bone name -> Hinge or Cone, got {type(limits).__name__}")
    for name, limit in limits.items():
        skeleton.index(name)
        if not isinstance(limit, _LIMIT_TYPES):
            raise TypeError(f"limits: the limit of {name!r} must be a Hinge or a Cone, got {type(limit).__name__}")
    return limits


# --------------------------------------------------------------------------- solvers
@dataclass(frozen=True)
class IKResult:
    """What a solve did.

    Attributes
    ----------
    reached : bool
        Whether the chain's end is within the tolerance of the target.
    error : float
        Distance from the chain's end to the target after the solve (world units).
    iterations : int
        Iterations run (1 for the two-bone solver and for a target out of reach).
    method : str
        The solver.
    bones : tuple of str
        The chain, parent first.
    """

    reached: bool
    error: float
    iterations: int
    method: str
    bones: tuple


def _stretch(chain: _Chain, target) -> None:
    """Point every bone at the target, in order from the root: the chain lies straight."""
    for k in range(len(chain.rel)):
        chain.aim(k, _sub(target, chain.points[k]))


def _fabrik_iteration(chain: _Chain, target) -> None:
    """One backward pass (end dragged to the target) and one forward pass (root pinned back).

    The forward pass turns each bone towards its point of the backward pass; a bone above a
    hinge is then rolled so that the hinge can bend towards the next point.
    """
    m = len(chain.rel)
    reached = [None] * (m + 1)
    reached[m] = target
    for k in range(m - 1, 0, -1):
        towards = _sub(chain.points[k], reached[k + 1])
        n = _norm(towards)
        reached[k] = _add_scaled(reached[k + 1], towards, chain.lengths[k] / n) if n > _TINY else chain.points[k]
    for k in range(m):
        chain.aim(k, _sub(reached[k + 1], chain.points[k]))
        if k + 1 < m and isinstance(chain.limits[k + 1], Hinge):
            _roll_to_hinge(chain, k, reached[k + 2])


def _ccd_iteration(chain: _Chain, target) -> None:
    """Turn each joint, from the end bone up to the root, so that the end points at the target."""
    for k in range(len(chain.rel) - 1, -1, -1):
        joint = chain.points[k]
        turn = _qbetween(_sub(chain.points[-1], joint), _sub(target, joint))
        if turn is not None:
            chain.set_world(k, _qmul(turn, chain.world[k]))


def _two_bone(chain: _Chain, target, pole) -> None:
    """Place the middle joint by the law of cosines in the plane of the pole, then aim both bones."""
    a, b = chain.lengths
    base = chain.base
    to_target = _sub(target, base)
    d = _norm(to_target)
    u = (to_target[0] / d, to_target[1] / d, to_target[2] / d)
    d = max(d, abs(a - b))
    cos_root = max(-1.0, min(1.0, (a * a + d * d - b * b) / (2.0 * a * d)))
    if pole is not None:
        side = pole
    elif isinstance(chain.limits[1], Hinge):
        side = _natural_side(chain)
    else:
        side = _sub(chain.points[1], base)
    side = _add_scaled(side, u, -_dot(side, u))
    if _norm(side) < 1e-9 * a:
        helper = (1.0, 0.0, 0.0) if abs(u[0]) < 0.9 else (0.0, 1.0, 0.0)
        side = _cross(u, helper)
    side_length = _norm(side)
    side = (side[0] / side_length, side[1] / side_length, side[2] / side_length)
    sin_root = math.sqrt(1.0 - cos_root * cos_root)
    middle = _add_scaled(_add_scaled(base, u, a * cos_root), side, a * sin_root)
    chain.aim(0, _sub(middle, base))
    if isinstance(chain.limits[1], Hinge):
        _roll_to_hinge(chain, 0, target)
    chain.aim(1, _sub(target, chain.points[1]))


def _natural_side(chain: _Chain):
    """The side the middle joint goes to when the second bone bends the way its hinge allows.

    Bending by an angle of sign ``s`` about the hinge's world axis ``h`` turns the second bone
    from its rest direction ``c`` towards ``s h x c``; the middle joint then lies on the other
    side of the root-to-target line (a knee that folds the foot back comes forward).
    """
    hinge = chain.limits[1]
    rest_frame = _qmul(chain.world[0], hinge.rest)
    fold = _cross(_qrotate(hinge.axis, rest_frame), _qrotate(chain.seg[1], rest_frame))
    sign = -1.0 if hinge.low + hinge.high > 0.0 else 1.0
    return (sign * fold[0], sign * fold[1], sign * fold[2])


def _roll_to_hinge(chain: _Chain, k: int, goal) -> None:
    """Roll bone ``k`` about its segment so that bone ``k + 1``'s hinge axis is normal to the bend plane.

    The bend plane holds bone ``k + 1``'s direction at hinge angle 0 and the direction from its
    head to ``goal``; of the two normals, the one whose bend angle lies in the hinge's range
    (or nearer to it) is taken. Bone ``k + 1``'s head does not move. Exact when bone ``k + 1``
    at hinge angle 0 continues bone ``k`` and the axis is perpendicular to it, as at the
    humanoid's elbows and knees.
    """
    hinge = chain.limits[k + 1]
    along = _sub(chain.points[k + 1], chain.points[k])
    along_length = _norm(along)
    along = (along[0] / along_length, along[1] / along_length, along[2] / along_length)
    rest_frame = _qmul(chain.world[k], hinge.rest)
    rest_direction = _qrotate(chain.seg[k + 1], rest_frame)
    wanted = _sub(goal, chain.points[k + 1])
    normal = _cross(rest_direction, wanted)
    if _norm(normal) < 1e-9 * _norm(wanted):
        return
    bend = math.atan2(_norm(normal), _dot(rest_direction, wanted))
    if abs(_clamp_angle(bend, hinge.low, hinge.high) - bend) > abs(_clamp_angle(-bend, hinge.low, hinge.high) + bend):
        normal = (-normal[0], -normal[1], -normal[2])
    axis = _qrotate(hinge.axis, rest_frame)
    axis = _add_scaled(axis, along, -_dot(axis, along))
    normal = _add_scaled(normal, along, -_dot(normal, along))
    if _norm(axis) < _TINY or _norm(normal) < _TINY:
        return
    roll = math.atan2(_dot(_cross(axis, normal), along), _dot(axis, normal))
    chain.set_world(k, _qmul(_qaxis_angle(along, roll), chain.world[k]))


def solve(
    skeleton: Skeleton,
    end: str,
    target,
    chain_length: int | None = None,
    root: str | None = None,
    method: str = "fabrik",
    limits: dict | None = None,
    pole=None,
    iterations: int | None = None,
    tolerance: float = 1e-6,
) -> IKResult:
    """Turn the bones of a chain so that its end (the tail of ``end``) reaches ``target``.

    The new rotations relative to the parents are written into ``skeleton``
    (:meth:`~skinlab.core.skeleton.Skeleton.set_rotation`, w-first); bones outside the chain
    keep theirs. A target beyond the chain's reach leaves it straight and pointing at the
    target (``reached`` is then false).

    Parameters
    ----------
    skeleton : Skeleton
        Changed in place.
    end : str
        Name of the chain's last bone.
    target : array_like, shape (3,)
        World position ``(x, y, z)`` for the end bone's tail.
    chain_length, root : optional
        Which bones take part (see :func:`chain_bones`); default the whole path from the
        skeleton's root, or two bones for ``method="two_bone"``.
    method : {"fabrik", "ccd", "two_bone"}
        The solver; ``"two_bone"`` needs a chain of exactly two bones.
    limits : dict of str -> Hinge or Cone, optional
        Joint limits by bone name; bones without an entry turn freely.
        :func:`skinlab.models.humanoid_limits` gives the humanoid's.
    pole : array_like, shape (3,), optional
        ``"two_bone"`` only: the world direction the middle joint bends towards (a knee bends
        towards the toes' side). Default: the side the middle joint is on now.
    iterations : int, optional
        Most iterations; default :data:`DEFAULT_ITERATIONS` of the method.
    tolerance : float
        Stop when the end is within ``tolerance`` times the chain's length of the target.

    Returns
    -------
    IKResult

    Raises
    ------
    ValueError
        The target has NaN or infinite entries or lies at the chain's first joint; the chain is
        not a chain (``root`` not above ``end``, too long); ``"two_bone"`` on another length;
        a pole with another method or parallel to the root-to-target line is fine (the plane is
        then chosen from the current pose).
    TypeError
        Arguments of the wrong type.

    Examples
    --------
    >>> import skinlab
    >>> from skinlab.core import ik
    >>> sk = skinlab.Skeleton()
    >>> _ = sk.add_bone("upper", length=1.0)
    >>> _ = sk.add_bone("lower", parent="upper", length=1.0)
    >>> result = ik.solve(sk, "lower", (1.0, 1.0, 0.0))
    >>> result.reached, sk.forward_kinematics().tails[1].round(6) + 0.0
    (True, array([1., 1., 0.]))
    """
    check_instance(skeleton, "skeleton", Skeleton)
    method = check_choice(method, "method", METHODS)
    if method == "two_bone" and chain_length is None and root is None:
        chain_length = 2
    names = chain_bones(skeleton, end, chain_length, root)
    if method == "two_bone" and len(names) != 2:
        raise ValueError(f"method: 'two_bone' needs a chain of exactly 2 bones, got {len(names)}: {list(names)}")
    target = tuple(float(x) for x in as_float_array(target, "target", last_dim=3, ndim=1))
    if pole is not None:
        if method != "two_bone":
            raise ValueError(f"pole: only the 'two_bone' solver takes a pole, not {method!r}")
        pole = tuple(float(x) for x in as_float_array(pole, "pole", last_dim=3, ndim=1))
    iterations = DEFAULT_ITERATIONS[method] if iterations is None else check_int(iterations, "iterations", low=1)
    tolerance = check_real(tolerance, "tolerance", positive=True)
    chain = _read_chain(skeleton, names, _check_limits(limits, skeleton))
    distance = _norm(_sub(target, chain.base))
    if distance < 1e-9 * chain.reach:
        raise ValueError(
            f"target: {target} is at the chain's first joint (the head of {names[0]!r}); "
            "no rotation moves the end there"
        )
    allowed = tolerance * chain.reach
    done = 0
    if distance >= chain.reach:
        _stretch(chain, target)
        done = 1
    elif method == "two_bone":
        _two_bone(chain, target, pole)
        done = 1
    else:
        step = _fabrik_iteration if method == "fabrik" else _ccd_iteration
        while done < iterations and chain.error(target) > allowed:
            step(chain, target)
            done += 1
    for name, rel in zip(names, chain.rel):
        skeleton.set_rotation(name, rel)
    error = chain.error(target)
    return IKResult(error <= allowed, error, done, method, names)
