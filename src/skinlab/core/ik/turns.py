"""Turning one joint within its limit: the building blocks of the solvers in :mod:`~skinlab.core.ik.solvers`.

Without limits a joint turns by the shortest arc that points what it carries at the target.
With a limit the shortest arc may be cut, and a better turn is found:

- :func:`turn`: a hinge takes the exact best angle in its range; a cone searches the turns
  about the target line (:func:`swivel_search`) for one that stays inside it;
- :func:`hinge_to_reach`: CCD's step at a hinge, bent by the law of cosines so that the joint
  above can finish the reach in one turn;
- :func:`roll_to_hinge` and :func:`natural_side`: roll a bone so that the hinge below it can
  bend towards a goal, and the side a hinge folds to.
"""

from __future__ import annotations

import math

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
from skinlab.core.ik.chain import Chain
from skinlab.core.ik.limits import Cone, Hinge, clamp_angle

__all__ = ["SWIVEL_GRID", "swivel_search", "turn", "hinge_to_reach", "roll_to_hinge", "natural_side"]

SWIVEL_GRID = 30.0
"""Degrees between the turns :func:`swivel_search` tries first."""
_SWIVEL_HALVINGS = 12
"""How often :func:`swivel_search` halves its step around the best turn after the grid."""


def swivel_search(evaluate, good: float) -> float:
    """The angle on the circle (radians) where ``evaluate`` is least, or the first one where it is ``<= good``.

    ``evaluate(0)`` first, then a grid of :data:`SWIVEL_GRID` degree steps nearest first,
    then steps halving around the best angle found: solutions inside joint limits often form
    a narrow window of swivel angles.
    """
    best_angle, best = 0.0, evaluate(0.0)
    if best <= good:
        return best_angle
    step = math.radians(SWIVEL_GRID)
    for i in range(1, int(round(180.0 / SWIVEL_GRID)) + 1):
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


def turn(chain: Chain, k: int, e, t, search: bool = True):
    """Turn bone ``k``, within its limit, so that the vector ``e`` it carries comes closest to ``t``.

    ``e`` and ``t`` start at bone ``k``'s head (world space). Free bones take the shortest arc.
    A hinge takes the exact best angle in its range: the turn about its world axis that
    brings ``e``'s part normal to the axis onto ``t``'s, clamped. A cone takes the shortest
    arc when that lies inside it; otherwise the nearest allowed rotation to the shortest arc
    followed by the best turn about ``t`` (:func:`swivel_search`: all of these bring ``e`` onto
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
        shortest = qbetween(e, t)
        if shortest is None:
            return e
        rel = qnormalize(qmul(qconj(above), qmul(shortest, old)))
        if limit is not None:
            allowed = limit.nearest(rel)
            cut = abs(allowed[0] * rel[0] + allowed[1] * rel[1] + allowed[2] * rel[2] + allowed[3] * rel[3])
            if search and cut < 1.0 - 1e-12:
                allowed = _best_in_cone(limit, above, old, chain.rel[k], e, t, shortest)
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
    return hinge.at(clamp_angle(wrap(hinge.angle_of(rel) + delta), hinge.low, hinge.high))


def _best_in_cone(cone: Cone, above, old, rel, e, t, shortest):
    """The allowed rotation nearest to the shortest arc turned about ``t`` by the best swivel angle."""
    axis = qnormalize((0.0,) + tuple(t))[1:]
    undo, into_parent = qconj(old), qconj(above)

    def candidate(angle):
        return cone.nearest(qnormalize(qmul(into_parent, qmul(qaxis_angle(axis, angle), qmul(shortest, old)))))

    def error(angle):
        return norm(sub(qrotate(e, qmul(qmul(above, candidate(angle)), undo)), t))

    best = candidate(swivel_search(error, 1e-12 * norm(t)))
    if norm(sub(qrotate(e, qmul(qmul(above, best), undo)), t)) < norm(sub(e, t)):
        return best
    return rel


def hinge_to_reach(chain: Chain, k: int, e, reach: float):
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
    angle = hinge.angle_of(chain.rel[k])
    options = [wrap(angle + sign * wanted - beta) for sign in (1.0, -1.0)]
    clamped = [clamp_angle(option, hinge.low, hinge.high) for option in options]
    off = [abs(wrap(a - b)) for a, b in zip(options, clamped)]
    chain.set_rel(k, hinge.at(clamped[0] if off[0] <= off[1] else clamped[1]))
    return qrotate(e, qmul(chain.world[k], qconj(old)))


def natural_side(chain: Chain):
    """The side the middle joint of a two-bone chain goes to when the second bone bends the way its hinge allows.

    Bending by an angle of sign ``s`` about the hinge's world axis ``h`` turns the second bone
    from its rest direction ``c`` towards ``s h x c``; the middle joint then lies on the other
    side of the root-to-target line (a knee that folds the foot back comes forward).
    """
    hinge = chain.limits[1]
    rest_frame = qmul(chain.world[0], hinge.rest)
    fold = cross(qrotate(hinge.axis, rest_frame), qrotate(chain.seg[1], rest_frame))
    sign = -1.0 if hinge.low + hinge.high > 0.0 else 1.0
    return (sign * fold[0], sign * fold[1], sign * fold[2])


def roll_to_hinge(chain: Chain, k: int, goal) -> None:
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
    if abs(clamp_angle(bend, hinge.low, hinge.high) - bend) > abs(clamp_angle(-bend, hinge.low, hinge.high) + bend):
        normal = (-normal[0], -normal[1], -normal[2])
    axis = qrotate(hinge.axis, rest_frame)
    axis = add_scaled(axis, along, -dot(axis, along))
    normal = add_scaled(normal, along, -dot(normal, along))
    if norm(axis) < TINY or norm(normal) < TINY:
        return
    roll = math.atan2(dot(cross(axis, normal), along), dot(axis, normal))
    chain.set_rel(k, chain.allowed(k, qmul(qaxis_angle(along, roll), chain.world[k])))
