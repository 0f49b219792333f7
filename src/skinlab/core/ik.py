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
every solution respects them. Where the solution sits at or next to a stop (a nearly
straight elbow, a shoulder on the rim of its cone) the turns that a limit cuts make CCD and
FABRIK crawl; there, and after the two-bone solver, damped least-squares steps on the joints'
limited parameters with the active stops clamped finish the solve.

The solvers read the chain from world-space joint positions of forward kinematics (each
bone's head and the end bone's tail), not from bone lengths, so they also work when a child's
head is offset from its parent's tail, as long as that offset turns with the parent (as in
every rig format). They turn the bones' joint frames (``Pose.joint_orientations``), in which
the relative rotations are given, so a bone's frame rotation is carried along. A target
beyond the chain's reach leaves the chain straight, pointing at the target.

The inner loops use plain Python floats on 3-vectors and quaternions (tuples, the helpers of
:mod:`skinlab.core._scalar`): on chains of a few bones numpy's per-call cost dominates. A
solve reads its chain with :meth:`~skinlab.core.skeleton.Skeleton.path_kinematics` (the
chain's ancestors only) and updates, after each turn, only the joints the solver looks at next.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core._scalar import (
    TINY,
    add_scaled,
    cross,
    dot,
    norm,
    qaxis_angle,
    qbetween,
    qconj,
    qmul,
    qnormalize,
    qrotate,
    sub,
    wrap,
)
from skinlab.core.skeleton import Skeleton, check_rigid_skeleton
from skinlab.core.validation import as_float_array, check_choice, check_instance, check_int, check_real

__all__ = ["Hinge", "Cone", "IKResult", "solve", "chain_bones", "METHODS", "DEFAULT_ITERATIONS", "RIGID_ONLY"]

METHODS = ("fabrik", "ccd", "two_bone")
"""The solvers :func:`solve` offers."""

RIGID_ONLY = "inverse kinematics solves rigid chains only"
"""Why :func:`solve` refuses an affine skeleton (:func:`~skinlab.core.skeleton.check_rigid_skeleton`)."""

DEFAULT_ITERATIONS = {"fabrik": 1000, "ccd": 1000, "two_bone": 1}
"""Most iterations each solver runs unless ``iterations`` is given. Limits can trap a chain (a
leg with the knee, hip and ankle at their stops): a stalled FABRIK solve goes on with CCD
sweeps and refined restarts (:func:`_iterate`), so both get the same budget. Most solves take
one iteration; an arm whose shoulder is on the rim of its cone with the elbow about 1 degree
from straight (the hand within 0.005 % of full reach) takes 550-770, about 0.1 s."""


def _clamp_angle(angle, low, high):
    """The angle of ``[low, high]`` nearest to ``angle`` on the circle (all in radians)."""
    if low <= angle <= high:
        return angle
    if abs(wrap(angle - low)) <= abs(wrap(angle - high)):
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
        if length < TINY:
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
        """The hinge angle of ``rotation`` (its turn about the axis, off-axis parts ignored), radians.

        In ``(-pi, pi]``, except ``-pi`` for a half turn when the range ends at ``-pi``.
        """
        return self._angle(tuple(float(x) for x in quat.normalize(rotation, "rotation")))

    def _angle(self, q):
        d = qmul(qconj(self.rest), q)
        angle = wrap(2.0 * math.atan2(dot(d[1:], self.axis), d[0]))
        if angle > self.high and angle - 2.0 * math.pi >= self.low - 1e-12:
            return angle - 2.0 * math.pi
        return angle

    def _at(self, angle):
        """The rotation at hinge angle ``angle`` (not clamped), a w-first tuple."""
        return qmul(self.rest, qaxis_angle(self.axis, angle))

    def _project(self, q):
        return self._at(_clamp_angle(self._angle(q), self.low, self.high))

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
        d = qmul(qconj(self.rest), tuple(float(x) for x in quat.normalize(rotation, "rotation")))
        swing, twist = _swing_twist(d)
        return 2.0 * math.atan2(norm(swing[1:]), abs(swing[0])), twist

    def _project(self, q):
        swing, twist = _swing_twist(qmul(qconj(self.rest), q))
        if swing[0] < 0.0:
            swing = (-swing[0], -swing[1], -swing[2], -swing[3])
        sin_half = norm(swing[1:])
        if 2.0 * math.atan2(sin_half, swing[0]) > self.angle:
            s = math.sin(0.5 * self.angle) / sin_half
            swing = (math.cos(0.5 * self.angle), s * swing[1], s * swing[2], s * swing[3])
        twist = _clamp_angle(twist, self.twist_low, self.twist_high)
        return qmul(self.rest, qmul(swing, qaxis_angle((0.0, 1.0, 0.0), twist)))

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
    if n < TINY:
        return d, 0.0
    twist = (w / n, 0.0, y / n, 0.0)
    return qmul(d, qconj(twist)), wrap(2.0 * math.atan2(y, w))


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


class _Chain:
    """A chain's state during a solve: relative rotations, world orientations and joint points.

    ``points[k]`` is bone ``k``'s head and ``points[m]`` the chain's end; ``seg[k]`` is the
    vector from bone ``k``'s head to the next point in bone ``k``'s own frame (fixed while it
    turns). The solvers keep ``world`` and ``points`` valid for the joints they read next and
    call :meth:`update` where a turn moved more.
    """

    __slots__ = ("base", "parent", "rel", "seg", "lengths", "limits", "world", "points", "reach")

    def __init__(self, base, parent, rel, seg, limits):
        self.base, self.parent, self.rel, self.seg, self.limits = base, parent, rel, seg, limits
        self.lengths = [norm(v) for v in seg]
        self.reach = sum(self.lengths)
        self.world = [None] * len(rel)
        self.points = [base] + [None] * len(rel)
        self.update()

    def update(self, start: int = 0) -> None:
        """World orientations and points of bones ``start`` onwards from the relative rotations."""
        world, points, rel, seg = self.world, self.points, self.rel, self.seg
        w = self.parent if start == 0 else world[start - 1]
        p = points[start]
        for k in range(start, len(rel)):
            w = qmul(w, rel[k])
            world[k] = w
            d = qrotate(seg[k], w)
            p = (p[0] + d[0], p[1] + d[1], p[2] + d[2])
            points[k + 1] = p

    def set_rel(self, k: int, rel) -> None:
        """Give bone ``k`` the relative rotation ``rel``; updates its orientation and ``points[k + 1]`` only."""
        self.rel[k] = rel
        w = qmul(self.parent if k == 0 else self.world[k - 1], rel)
        self.world[k] = w
        self.points[k + 1] = add_scaled(self.points[k], qrotate(self.seg[k], w), 1.0)

    def allowed(self, k: int, world):
        """The relative rotation of bone ``k`` nearest to the world orientation ``world`` within its limit."""
        rel = qnormalize(qmul(qconj(self.parent if k == 0 else self.world[k - 1]), world))
        limit = self.limits[k]
        return rel if limit is None else limit._project(rel)

    def aim(self, k: int, direction) -> None:
        """Turn bone ``k`` by the shortest arc so that its segment points along ``direction`` (then its limit)."""
        turn = qbetween(sub(self.points[k + 1], self.points[k]), direction)
        if turn is not None:
            self.set_rel(k, self.allowed(k, qmul(turn, self.world[k])))

    def error(self, target) -> float:
        return norm(sub(self.points[-1], target))


def _read_chain(skeleton: Skeleton, names: tuple, limits) -> _Chain:
    """The chain ``names`` (parent first) as it is posed now, from the kinematics of its ancestors only."""
    pose = skeleton.path_kinematics(names[-1])
    m = len(names)
    orientations = pose.joint_orientations.tolist()
    heads = pose.heads.tolist()
    points = heads[-m:] + [pose.tails[-1].tolist()]
    world = orientations[-m:]
    parent = (1.0, 0.0, 0.0, 0.0) if len(orientations) == m else tuple(orientations[-m - 1])
    seg = [qrotate(sub(points[k + 1], points[k]), qconj(world[k])) for k in range(m)]
    chain_limits = [limits.get(n) for n in names]
    rel = []
    for name, limit in zip(names, chain_limits):
        q = tuple(skeleton.rotation(name).tolist())
        rel.append(q if limit is None else limit._project(q))
    return _Chain(tuple(points[0]), parent, rel, seg, chain_limits)


def _clear_the_stops(chain: _Chain) -> None:
    """Move every hinge of the chain off its end stops (:func:`_off_the_stop`)."""
    for k, limit in enumerate(chain.limits):
        if isinstance(limit, Hinge):
            chain.rel[k] = _off_the_stop(limit, chain.rel[k])
    chain.update()


_STOP_CLEARANCE = math.radians(1.0)
"""How far :func:`_off_the_stop` moves a hinge from the end of its range."""


def _off_the_stop(hinge: Hinge, q):
    """``q`` projected onto the hinge, then moved a degree inside the range if it sits at an end.

    A hinge at its end stop (a straight knee) cannot start bending under FABRIK's shortest-arc
    turns when they happen to point past the stop; a slight bend shows the solvers which way
    the joint folds.
    """
    clearance = min(_STOP_CLEARANCE, 0.5 * (hinge.high - hinge.low))
    angle = _clamp_angle(hinge._angle(q), hinge.low, hinge.high)
    return hinge._at(min(max(angle, hinge.low + clearance), hinge.high - clearance))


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
        Iterations run, the refinement steps near joint stops included (1 for the two-bone
        solver and for a target at or beyond the chain's reach, refinement included; 0 when
        the end was already at the target).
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


_SWIVEL_GRID = 30.0
"""Degrees between the turns :func:`_swivel_search` tries first."""
_SWIVEL_HALVINGS = 12
"""How often :func:`_swivel_search` halves its step around the best turn after the grid."""


def _swivel_search(evaluate, good: float) -> float:
    """The angle on the circle (radians) where ``evaluate`` is least, or the first one where it is ``<= good``.

    ``evaluate(0)`` first, then a grid of :data:`_SWIVEL_GRID` degree steps nearest first,
    then steps halving around the best angle found: solutions inside joint limits often form
    a narrow window of swivel angles.
    """
    best_angle, best = 0.0, evaluate(0.0)
    if best <= good:
        return best_angle
    step = math.radians(_SWIVEL_GRID)
    for i in range(1, int(round(180.0 / _SWIVEL_GRID)) + 1):
        for angle in (i * step, -i * step):
            value = evaluate(angle)
            if value < best:
                best_angle, best = angle, value
                if value <= good:
                    return best_angle
    for _ in range(_SWIVEL_HALVINGS):
        step *= 0.5
        for angle in (best_angle - step, best_angle + step):
            value = evaluate(angle)
            if value < best:
                best_angle, best = angle, value
        if best <= good:
            break
    return best_angle


def _turn(chain: _Chain, k: int, e, t, search: bool = True):
    """Turn bone ``k``, within its limit, so that the vector ``e`` it carries comes closest to ``t``.

    ``e`` and ``t`` start at bone ``k``'s head (world space). Free bones take the shortest arc.
    A hinge takes the exact best angle in its range: the turn about its world axis that
    brings ``e``'s part normal to the axis onto ``t``'s, clamped. A cone takes the shortest
    arc when that lies inside it; otherwise the nearest allowed rotation to the shortest arc
    followed by the best turn about ``t`` (:func:`_swivel_search`: all of these bring ``e`` onto
    ``t`` before the limit), unless the current rotation is better; without ``search`` just the
    nearest allowed rotation to the shortest arc. Updates ``world[k]`` and ``points[k + 1]``;
    returns ``e`` turned.
    """
    limit = chain.limits[k]
    above = chain.parent if k == 0 else chain.world[k - 1]
    old = chain.world[k]
    if isinstance(limit, Hinge):
        rel = _hinge_turn(limit, above, chain.rel[k], e, t)
    else:
        turn = qbetween(e, t)
        if turn is None:
            return e
        rel = qnormalize(qmul(qconj(above), qmul(turn, old)))
        if limit is not None:
            allowed = limit._project(rel)
            cut = abs(allowed[0] * rel[0] + allowed[1] * rel[1] + allowed[2] * rel[2] + allowed[3] * rel[3])
            if search and cut < 1.0 - 1e-12:
                allowed = _best_in_cone(limit, above, old, chain.rel[k], e, t, turn)
            rel = allowed
    chain.set_rel(k, rel)
    return qrotate(e, qmul(chain.world[k], qconj(old)))


def _hinge_turn(hinge: Hinge, above, rel, e, t):
    axis = qrotate(hinge.axis, qmul(above, hinge.rest))
    e_normal = add_scaled(e, axis, -dot(e, axis))
    t_normal = add_scaled(t, axis, -dot(t, axis))
    if norm(e_normal) < TINY or norm(t_normal) < TINY:
        return rel
    delta = math.atan2(dot(axis, cross(e_normal, t_normal)), dot(e_normal, t_normal))
    return hinge._at(_clamp_angle(wrap(hinge._angle(rel) + delta), hinge.low, hinge.high))


def _best_in_cone(cone: Cone, above, old, rel, e, t, turn):
    """The allowed rotation nearest to the shortest arc turned about ``t`` by the best swivel angle."""
    axis = qnormalize((0.0,) + tuple(t))[1:]
    undo, into_parent = qconj(old), qconj(above)

    def candidate(angle):
        return cone._project(qnormalize(qmul(into_parent, qmul(qaxis_angle(axis, angle), qmul(turn, old)))))

    def error(angle):
        return norm(sub(qrotate(e, qmul(qmul(above, candidate(angle)), undo)), t))

    best = candidate(_swivel_search(error, 1e-12 * norm(t)))
    if norm(sub(qrotate(e, qmul(qmul(above, best), undo)), t)) < norm(sub(e, t)):
        return best
    return rel


def _stretch(chain: _Chain, target) -> None:
    """Point every bone at the target, in order from the root: the chain lies straight."""
    for k in range(len(chain.rel)):
        chain.set_rel(k, chain.rel[k])
        chain.aim(k, sub(target, chain.points[k]))


def _fabrik_iteration(chain: _Chain, target) -> None:
    """One backward pass (end dragged to the target) and one forward pass (root pinned back).

    The forward pass turns each bone, within its limit (:func:`_turn`), towards its point of
    the backward pass; a bone above a hinge is first rolled so that the hinge can bend towards
    the next point (a cone cutting the turn takes the nearest allowed rotation, no search).
    The backward pass knows nothing of the limits, so on a chain with limits
    the passes are undone when they moved the end away from the target, and a limit-aware CCD
    sweep (:func:`_ccd_iteration`) follows: the passes make the big moves, the sweep settles
    the joints against their limits.
    """
    limited = any(limit is not None for limit in chain.limits)
    if limited:
        before, error = list(chain.rel), chain.error(target)
    m = len(chain.rel)
    points, lengths = chain.points, chain.lengths
    reached = [None] * (m + 1)
    reached[m] = target
    for k in range(m - 1, 0, -1):
        towards = sub(points[k], reached[k + 1])
        n = norm(towards)
        reached[k] = add_scaled(reached[k + 1], towards, lengths[k] / n) if n > TINY else points[k]
    for k in range(m):
        if k:
            chain.set_rel(k, chain.rel[k])
        _turn(chain, k, sub(points[k + 1], points[k]), sub(reached[k + 1], points[k]), search=False)
        if k + 1 < m and isinstance(chain.limits[k + 1], Hinge):
            _roll_to_hinge(chain, k, reached[k + 2])
    if limited:
        if chain.error(target) > error:
            chain.rel[:] = before
            chain.update()
        _ccd_iteration(chain, target)


def _ccd_iteration(chain: _Chain, target) -> None:
    """Turn each joint, from the end bone up to the root, so that the end comes closest to the target.

    Only the end is followed while the joints below turn (the joints above do not move); the
    whole chain is updated once at the end of the iteration.
    """
    points, limits = chain.points, chain.limits
    end = points[-1]
    for k in range(len(chain.rel) - 1, -1, -1):
        joint = points[k]
        if k and isinstance(limits[k], Hinge):
            e = _hinge_to_reach(chain, k, sub(end, joint), norm(sub(target, points[k - 1])))
        else:
            e = _turn(chain, k, sub(end, joint), sub(target, joint))
        end = add_scaled(joint, e, 1.0)
    chain.update()


def _hinge_to_reach(chain: _Chain, k: int, e, reach: float):
    """Bend the hinge of bone ``k`` so that the end is ``reach`` away from the joint above (law of cosines).

    ``e`` runs from bone ``k``'s head to the end. With the parent's segment ``s`` and the
    hinge's world axis ``a``, the distance from the parent's head to the end is
    ``|s|² + |e|² + 2 (s·a)(e·a) + 2 |s⊥| |e⊥| cos(beta)`` where ``beta`` is the angle between
    the parts of ``s`` and ``e`` normal to ``a``: the bend that gives ``reach`` is solved for
    ``beta`` (the nearer reach when none gives it exactly), and of its two signs the one
    inside the hinge's range is taken. The parent's turn that follows then points the end at
    the target: CCD's slow crawl on a nearly straight limb becomes one step. Returns ``e``
    turned.
    """
    hinge = chain.limits[k]
    above = chain.world[k - 1]
    old = chain.world[k]
    axis = qrotate(hinge.axis, qmul(above, hinge.rest))
    s = sub(chain.points[k], chain.points[k - 1])
    e_axial, s_axial = dot(e, axis), dot(s, axis)
    e_normal, s_normal = add_scaled(e, axis, -e_axial), add_scaled(s, axis, -s_axial)
    product = norm(e_normal) * norm(s_normal)
    if product < TINY:
        return e
    c = (reach * reach - dot(s, s) - dot(e, e) - 2.0 * s_axial * e_axial) / (2.0 * product)
    wanted = math.acos(max(-1.0, min(1.0, c)))
    beta = math.atan2(dot(axis, cross(s_normal, e_normal)), dot(s_normal, e_normal))
    angle = hinge._angle(chain.rel[k])
    options = [wrap(angle + sign * wanted - beta) for sign in (1.0, -1.0)]
    clamped = [_clamp_angle(option, hinge.low, hinge.high) for option in options]
    off = [abs(wrap(a - b)) for a, b in zip(options, clamped)]
    chain.set_rel(k, hinge._at(clamped[0] if off[0] <= off[1] else clamped[1]))
    return qrotate(e, qmul(chain.world[k], qconj(old)))


def _two_bone(chain: _Chain, target, pole, allowed: float) -> None:
    """Place the middle joint by the law of cosines, then aim both bones.

    The middle joint goes into the plane of the pole, or with a hinge at the middle joint to
    the side it bends to (:func:`_natural_side`), or else to the side it is on now. With limits
    and no pole, if a limit cuts that solution, the middle joint's plane is turned about the
    root-to-target line (:func:`_swivel_search`) until a solution lies within the limits, and
    that is refined (:func:`_refine`); if it still misses the target (a twist against the
    wrong stop), the refinement starts again from the solutions on the swivel grid until one
    reaches it; the best one is kept otherwise.
    """
    to_target = sub(target, chain.base)
    u = add_scaled((0.0, 0.0, 0.0), to_target, 1.0 / norm(to_target))
    if pole is not None:
        side = pole
    elif isinstance(chain.limits[1], Hinge):
        side = _natural_side(chain)
    else:
        side = sub(chain.points[1], chain.base)
    if pole is not None or chain.limits == [None, None]:
        _two_bone_place(chain, target, u, side)
        return
    start = list(chain.rel)

    def error(angle):
        chain.rel[:] = start
        chain.update()
        _two_bone_place(chain, target, u, qrotate(side, qaxis_angle(u, angle)))
        return chain.error(target)

    best_rel, best_error = None, math.inf
    grid = math.radians(_SWIVEL_GRID)
    for angle in [_swivel_search(error, allowed)] + [i * grid for i in range(1, round(2.0 * math.pi / grid))]:
        error(angle)
        _refine(chain, target, allowed, _REFINE_STEPS)
        if chain.error(target) < best_error:
            best_rel, best_error = list(chain.rel), chain.error(target)
        if best_error <= allowed:
            break
    chain.rel[:] = best_rel
    chain.update()


def _two_bone_place(chain: _Chain, target, u, side) -> None:
    a, b = chain.lengths
    base = chain.base
    d = max(norm(sub(target, base)), abs(a - b))
    cos_root = max(-1.0, min(1.0, (a * a + d * d - b * b) / (2.0 * a * d)))
    side = add_scaled(side, u, -dot(side, u))
    if norm(side) < 1e-9 * a:
        helper = (1.0, 0.0, 0.0) if abs(u[0]) < 0.9 else (0.0, 1.0, 0.0)
        side = cross(u, helper)
    side = add_scaled((0.0, 0.0, 0.0), side, 1.0 / norm(side))
    sin_root = math.sqrt(1.0 - cos_root * cos_root)
    middle = add_scaled(add_scaled(base, u, a * cos_root), side, a * sin_root)
    chain.aim(0, sub(middle, base))
    if isinstance(chain.limits[1], Hinge):
        _roll_to_hinge(chain, 0, target)
    chain.set_rel(1, chain.rel[1])
    _turn(chain, 1, sub(chain.points[2], chain.points[1]), sub(target, chain.points[1]))


def _natural_side(chain: _Chain):
    """The side the middle joint goes to when the second bone bends the way its hinge allows.

    Bending by an angle of sign ``s`` about the hinge's world axis ``h`` turns the second bone
    from its rest direction ``c`` towards ``s h x c``; the middle joint then lies on the other
    side of the root-to-target line (a knee that folds the foot back comes forward).
    """
    hinge = chain.limits[1]
    rest_frame = qmul(chain.world[0], hinge.rest)
    fold = cross(qrotate(hinge.axis, rest_frame), qrotate(chain.seg[1], rest_frame))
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
    along = sub(chain.points[k + 1], chain.points[k])
    along = add_scaled((0.0, 0.0, 0.0), along, 1.0 / norm(along))
    rest_frame = qmul(chain.world[k], hinge.rest)
    rest_direction = qrotate(chain.seg[k + 1], rest_frame)
    wanted = sub(goal, chain.points[k + 1])
    normal = cross(rest_direction, wanted)
    if norm(normal) < 1e-9 * norm(wanted):
        return
    bend = math.atan2(norm(normal), dot(rest_direction, wanted))
    if abs(_clamp_angle(bend, hinge.low, hinge.high) - bend) > abs(_clamp_angle(-bend, hinge.low, hinge.high) + bend):
        normal = (-normal[0], -normal[1], -normal[2])
    axis = qrotate(hinge.axis, rest_frame)
    axis = add_scaled(axis, along, -dot(axis, along))
    normal = add_scaled(normal, along, -dot(normal, along))
    if norm(axis) < TINY or norm(normal) < TINY:
        return
    roll = math.atan2(dot(cross(axis, normal), along), dot(axis, normal))
    chain.set_rel(k, chain.allowed(k, qmul(qaxis_angle(along, roll), chain.world[k])))


# ------------------------------------------------------------------- refinement
_REFINE_STEPS = 30
"""Damped least-squares steps of :func:`_refine` after a stretch or the two-bone solver, and the
steps an iterative solve keeps in reserve for refining its best pose."""
_REFINE_WINDOW = 6
"""Steps over which :func:`_refine` must cut the error by the fraction :data:`_REFINE_GAIN`."""
_REFINE_GAIN = 0.2
_REFINE_DELTA = 1e-7
"""Finite-difference step (radians) for the refinement's Jacobian."""


def _joint_parameters(limit, rel):
    """The parameters of a joint's rotation: a hinge's angle; a cone's swing vector (x, z) and twist;
    for a free bone a rotation vector after its rotation when the refinement began (so zero)."""
    if isinstance(limit, Hinge):
        return [limit._angle(rel)]
    if isinstance(limit, Cone):
        swing, twist = _swing_twist(qmul(qconj(limit.rest), rel))
        if swing[0] < 0.0:
            swing = (-swing[0], -swing[1], -swing[2], -swing[3])
        sin_half = norm(swing[1:])
        scale = 2.0 * math.atan2(sin_half, swing[0]) / sin_half if sin_half > TINY else 2.0
        return [scale * swing[1], scale * swing[3], twist]
    return [0.0, 0.0, 0.0]


def _joint_rotation(limit, x, base):
    """The rotation of a joint from its parameters ``x`` (:func:`_joint_parameters`), w-first."""
    if isinstance(limit, Hinge):
        return limit._at(x[0])
    if isinstance(limit, Cone):
        vector = (x[0], 0.0, x[1])
        angle = norm(vector)
        swing = (
            (1.0, 0.0, 0.0, 0.0)
            if angle < TINY
            else qaxis_angle(add_scaled((0.0, 0.0, 0.0), vector, 1.0 / angle), angle)
        )
        return qmul(limit.rest, qmul(swing, qaxis_angle((0.0, 1.0, 0.0), x[2])))
    angle = norm(x)
    if angle < TINY:
        return base
    return qnormalize(qmul(base, qaxis_angle(add_scaled((0.0, 0.0, 0.0), x, 1.0 / angle), angle)))


def _bounded(low, high):
    return high - low < 2.0 * math.pi - 1e-9


def _into_limits(limit, x) -> None:
    """Move the parameters ``x`` (changed in place) into the joint's limit."""
    if isinstance(limit, Hinge):
        if _bounded(limit.low, limit.high):
            x[0] = min(max(x[0], limit.low), limit.high)
    elif isinstance(limit, Cone):
        swing = math.hypot(x[0], x[1])
        if swing > limit.angle:
            x[0] *= limit.angle / swing
            x[1] *= limit.angle / swing
        if _bounded(limit.twist_low, limit.twist_high):
            x[2] = min(max(x[2], limit.twist_low), limit.twist_high)


def _stops(limit, x, step):
    """The directions (in the joint's parameters) that ``step`` may not take: the active stops.

    Returns a list of ``(kind, data)``: ``("fix", i)`` holds parameter ``i`` at its bound;
    ``("tangent", (tx, tz))`` keeps a cone's swing on the rim of the cone.
    """
    stops = []
    if isinstance(limit, Hinge):
        if _bounded(limit.low, limit.high) and (
            (x[0] <= limit.low and step[0] < 0.0) or (x[0] >= limit.high and step[0] > 0.0)
        ):
            stops.append(("fix", 0))
    elif isinstance(limit, Cone):
        swing = math.hypot(x[0], x[1])
        if swing >= limit.angle - 1e-12 and swing > TINY and x[0] * step[0] + x[1] * step[1] > 0.0:
            stops.append(("tangent", (-x[1] / swing, x[0] / swing)))
        if _bounded(limit.twist_low, limit.twist_high) and (
            (x[2] <= limit.twist_low and step[2] < 0.0) or (x[2] >= limit.twist_high and step[2] > 0.0)
        ):
            stops.append(("fix", 2))
    return stops


def _refine(chain: _Chain, target, allowed: float, steps: int) -> int:
    """Damped least-squares (Levenberg-Marquardt) steps on the joints' limited parameters; returns the steps.

    Near a stop CCD and FABRIK crawl: a turn that the limit cuts moves the end a little less
    each time. Here every joint is described by its own parameters (a hinge's angle; a cone's
    swing vector and twist; a free bone's rotation vector), their limits are bounds (a
    disk for the swing), and each step solves for all of them at once: ``dx = Jᵀ (J Jᵀ + λ I)⁻¹ r``
    with the Jacobian ``J`` of the end by finite differences and the residual ``r`` from the
    end to the target. A parameter at its bound that the step would push past it is held
    there (a swing on the rim of its cone may still slide along the rim) and the step is
    solved again without it: the active stops are clamped. A step is kept when it brings the
    end closer (then ``λ`` shrinks), else ``λ`` grows. Stops after ``steps`` steps, when the
    end is within ``allowed`` of the target, or when the error has not dropped by
    :data:`_REFINE_GAIN` in :data:`_REFINE_WINDOW` kept steps (a local minimum, or a stop in the way):
    a refinement that converges, however slowly (near a straight elbow the end moves with the
    square of the elbow's angle), may use all the steps it is given; one that has stalled
    leaves them to the caller.
    """
    limits, m = chain.limits, len(chain.rel)
    bases = list(chain.rel)
    params = [_joint_parameters(limit, rel) for limit, rel in zip(limits, chain.rel)]
    sizes = [len(p) for p in params]
    starts = [sum(sizes[:k]) for k in range(m)]
    n = sum(sizes)
    x = np.array([v for p in params for v in p])
    error = chain.error(target)
    history = [error]
    damping = 1e-3
    done = 0
    while done < steps and error > allowed:
        if len(history) > _REFINE_WINDOW and history[-1] > (1.0 - _REFINE_GAIN) * history[-1 - _REFINE_WINDOW]:
            return done
        end = chain.points[-1]
        residual = np.array(sub(target, end))
        jacobian = np.empty((3, n))
        for k in range(m):
            for i in range(sizes[k]):
                shifted = x[starts[k] : starts[k] + sizes[k]].tolist()
                shifted[i] += _REFINE_DELTA
                chain.rel[k] = _joint_rotation(limits[k], shifted, bases[k])
                chain.update(k)
                jacobian[:, starts[k] + i] = np.subtract(chain.points[-1], end) / _REFINE_DELTA
            chain.rel[k] = _joint_rotation(limits[k], x[starts[k] : starts[k] + sizes[k]].tolist(), bases[k])
            chain.update(k)
        scale = max(float(np.einsum("ij,ij", jacobian, jacobian)) / 3.0, TINY)
        while done < steps:
            step = _clamped_step(limits, x, starts, sizes, jacobian, residual, damping * scale)
            trial = x + step
            rel = []
            for k in range(m):
                joint = trial[starts[k] : starts[k] + sizes[k]]
                joint_list = joint.tolist()
                _into_limits(limits[k], joint_list)
                trial[starts[k] : starts[k] + sizes[k]] = joint_list
                rel.append(_joint_rotation(limits[k], joint_list, bases[k]))
            before = list(chain.rel)
            chain.rel[:] = rel
            chain.update()
            done += 1
            trial_error = chain.error(target)
            if trial_error < error:
                x, error = trial, trial_error
                history.append(error)
                damping = max(0.1 * damping, 1e-12)
                break
            chain.rel[:] = before
            chain.update()
            damping *= 10.0
            if damping > 1e8:
                return done
    return done


def _clamped_step(limits, x, starts, sizes, jacobian, residual, damping):
    """The damped least-squares step in the parameters ``x`` with the active stops clamped (:func:`_refine`)."""
    n = len(x)
    stops = [[] for _ in limits]
    for _ in range(3):
        columns = []
        for k in range(len(limits)):
            fixed = {i for kind, i in stops[k] if kind == "fix"}
            tangents = [t for kind, t in stops[k] if kind == "tangent"]
            for i in range(sizes[k]):
                if i in fixed or (tangents and i < 2):
                    continue
                column = np.zeros(n)
                column[starts[k] + i] = 1.0
                columns.append(column)
            if tangents:
                column = np.zeros(n)
                column[starts[k]], column[starts[k] + 1] = tangents[0]
                columns.append(column)
        if not columns:
            return np.zeros(n)
        directions = np.array(columns).T
        reduced = jacobian @ directions
        step = directions @ (reduced.T @ np.linalg.solve(reduced @ reduced.T + damping * np.eye(3), residual))
        changed = False
        for k, limit in enumerate(limits):
            joint = slice(starts[k], starts[k] + sizes[k])
            for stop in _stops(limit, x[joint].tolist(), step[joint].tolist()):
                if stop[0] == "fix" and stop not in stops[k]:
                    stops[k].append(stop)
                    changed = True
                elif stop[0] == "tangent" and not any(kind == "tangent" for kind, _ in stops[k]):
                    stops[k].append(stop)
                    changed = True
        if not changed:
            break
    return step


_STALL_WINDOW = 5
"""Iterations over which a limited chain must cut its error by the fraction :data:`_STALL_GAIN`."""
_STALL_GAIN = 0.5
_SHAKE_UNLESS = 0.1
"""A stalled solve whose refinement cut the error below this fraction goes on with CCD sweeps
from there instead of jumping to a random pose (:func:`_iterate`)."""


def _iterate(chain: _Chain, target, method: str, iterations: int, allowed: float) -> int:
    """Run the iterative solver until the end is within ``allowed`` of the target; returns the iterations.

    Limits make the error landscape bumpy: a chain can stall against a limit with the target
    still out of reach of small turns (a straight knee pointing past its stop, a hip at the
    edge of its cone). When the error of a chain with limits has not dropped by
    :data:`_STALL_GAIN` in :data:`_STALL_WINDOW` iterations, damped least-squares steps with
    the active stops clamped (:func:`_refine`, each counted as an iteration) try to finish
    from there; if they do not finish, the solve goes on with CCD sweeps. A FABRIK solve's
    sweeps start from the pose it began in (FABRIK's backward pass, blind to the limits, leads
    back to the same place from anywhere; near full reach it straightens an elbow against its
    stop with the shoulder twisted where the elbow cannot bend towards the target, while CCD's
    one-joint turns keep the bend). A CCD solve's go on from the refined pose if the
    refinement cut the error below :data:`_SHAKE_UNLESS` of what it was and found a pose
    better than any before (by :data:`_STALL_GAIN`; else the sweeps would fall back into the
    basin they stalled in, again and again), else from a pose in
    which every limited joint has jumped to a random allowed rotation (seeded, so a solve is
    reproducible) and been refined (a solution at the stops may lie in another basin than the
    one the sweeps keep falling into). The best pose seen is kept; on a chain with limits the last
    :data:`_REFINE_STEPS` iterations (a quarter at most) are kept for refining it when no
    solution was found before, and what a stalled refinement leaves of them goes to more
    random restarts, each refined.
    """
    step = _fabrik_iteration if method == "fabrik" else _ccd_iteration
    limited = any(limit is not None for limit in chain.limits)
    rng = random.Random(14)
    start = list(chain.rel)
    best_rel, best_error = list(chain.rel), chain.error(target)
    history = [best_error]
    done = 0
    reserve = min(_REFINE_STEPS, iterations // 4) if limited else 0
    while done < iterations - reserve and history[-1] > allowed:
        step(chain, target)
        done += 1
        history.append(chain.error(target))
        if history[-1] < best_error:
            best_rel, best_error = list(chain.rel), history[-1]
        if limited and len(history) > _STALL_WINDOW and history[-1] > (1.0 - _STALL_GAIN) * history[-1 - _STALL_WINDOW]:
            stalled, improved = history[-1], False
            for shake in (False, True):
                if shake:
                    if step is _fabrik_iteration:
                        chain.rel[:] = start
                        chain.update()
                        break
                    if improved and chain.error(target) < _SHAKE_UNLESS * stalled:
                        break
                    _shake(chain, rng)
                done += _refine(chain, target, allowed, iterations - reserve - done)
                improved = chain.error(target) < (1.0 - _STALL_GAIN) * best_error
                if chain.error(target) < best_error:
                    best_rel, best_error = list(chain.rel), chain.error(target)
                if best_error <= allowed:
                    break
            if best_error <= allowed:
                break
            step = _ccd_iteration
            history = [chain.error(target)]
    if chain.error(target) > best_error:
        chain.rel[:] = best_rel
        chain.update()
    if best_error > allowed:
        done += _refine(chain, target, allowed, iterations - done)
        best_rel, best_error = list(chain.rel), chain.error(target)
        while limited and best_error > allowed and done < iterations:
            _shake(chain, rng)
            done += _refine(chain, target, allowed, iterations - done)
            if chain.error(target) < best_error:
                best_rel, best_error = list(chain.rel), chain.error(target)
        chain.rel[:] = best_rel
        chain.update()
    return done


def _shake(chain: _Chain, rng: random.Random) -> None:
    """Give every limited joint of the chain a random rotation within its limit."""
    for k, limit in enumerate(chain.limits):
        if isinstance(limit, Hinge):
            chain.rel[k] = limit._at(rng.uniform(limit.low, limit.high))
        elif limit is not None:
            heading = rng.uniform(-math.pi, math.pi)
            swing = qaxis_angle((math.cos(heading), 0.0, math.sin(heading)), limit.angle * math.sqrt(rng.random()))
            twist = qaxis_angle((0.0, 1.0, 0.0), rng.uniform(limit.twist_low, limit.twist_high))
            chain.rel[k] = qmul(limit.rest, qmul(swing, twist))
    chain.update()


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
        then chosen from the current pose). A skeleton with linear maps (an affine skeleton,
        :meth:`Skeleton.linear`): the solvers move rigid chains only.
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
    check_rigid_skeleton(skeleton, RIGID_ONLY)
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
    distance = norm(sub(target, chain.base))
    if distance < 1e-9 * chain.reach:
        raise ValueError(
            f"target: {target} is at the chain's first joint (the head of {names[0]!r}); "
            "no rotation moves the end there"
        )
    allowed = tolerance * chain.reach
    done = 0
    if chain.error(target) > allowed:
        if distance >= chain.reach:
            _stretch(chain, target)
            done = 1
            if distance - chain.reach <= allowed:
                _refine(chain, target, allowed, _REFINE_STEPS)
        elif method == "two_bone":
            _two_bone(chain, target, pole, allowed)
            _refine(chain, target, allowed, _REFINE_STEPS)
            done = 1
        else:
            _clear_the_stops(chain)
            done = _iterate(chain, target, method, iterations, allowed)
    for name, rel in zip(names, chain.rel):
        skeleton.set_rotation(name, rel)
    error = chain.error(target)
    return IKResult(error <= allowed, error, done, method, names)
