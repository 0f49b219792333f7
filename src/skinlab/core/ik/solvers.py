"""The three solvers as notebook 09 tells them: two bones by the law of cosines, CCD and FABRIK.

Each works on a :class:`~skinlab.core.ik.chain.Chain` (relative rotations w-first, world
points of the joints) and turns its bones within their limits
(:mod:`~skinlab.core.ik.turns`):

- :func:`two_bone`: the thigh, the shin and the hip-to-target line make a triangle; the law of
  cosines gives its angle at the hip, ``cos A = (a² + d² - b²) / 2ad``, and a side direction
  picks the plane of the middle joint (the elbow or knee);
- :func:`ccd_iteration`: cyclic coordinate descent: from the end bone up to the root, turn each
  joint so that the end points at the target;
- :func:`fabrik_iteration`: forward and backward reaching: drag the end to the target and pull
  the chain after it, then pin the root back and push the chain out again;
- :func:`stretch`: a target beyond reach: every bone points at it, the chain lies straight.

What makes a solve robust near joint stops (refinement, restarts) is in
:mod:`~skinlab.core.ik.robust`, not here.
"""

from __future__ import annotations

import math

from skinlab.core._scalar import TINY, add_scaled, cross, dot, norm, sub
from skinlab.core.ik.chain import Chain
from skinlab.core.ik.limits import Hinge
from skinlab.core.ik.turns import hinge_to_reach, roll_to_hinge, turn

__all__ = ["two_bone", "ccd_iteration", "fabrik_iteration", "stretch"]


def two_bone(chain: Chain, target, side) -> None:
    """Place the middle joint of a two-bone chain by the law of cosines, then aim both bones.

    With ``a`` and ``b`` the bones' lengths and ``d`` the distance from the root to the target,
    the upper bone leaves the root-to-target line ``u`` at the angle ``A`` with
    ``cos A = (a² + d² - b²) / 2ad``, towards ``side`` (its part normal to ``u``; any normal
    when it has none). The lower bone then points at the target (within its limit).

    Parameters
    ----------
    chain : Chain
        Two bones; changed in place.
    target : tuple of 3 floats
        World position for the end, not at the root.
    side : tuple of 3 floats
        World direction the middle joint goes to, off the root-to-target line.
    """
    a, b = chain.lengths
    base = chain.base
    to_target = sub(target, base)
    u = add_scaled((0.0, 0.0, 0.0), to_target, 1.0 / norm(to_target))
    d = max(norm(to_target), abs(a - b))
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
        roll_to_hinge(chain, 0, target)
    chain.set_rel(1, chain.rel[1])
    turn(chain, 1, sub(chain.points[2], chain.points[1]), sub(target, chain.points[1]))


def ccd_iteration(chain: Chain, target) -> None:
    """Turn each joint, from the end bone up to the root, so that the end comes closest to the target.

    At joint ``k`` everything below turns by the angle between joint -> end and
    joint -> target. A hinge (below the first bone) bends instead so that the end lies as far
    from the joint above as the target does (:func:`~skinlab.core.ik.turns.hinge_to_reach`):
    the joint above then finishes in one turn. Only the end is followed while the joints below
    turn (the joints above do not move); the whole chain is updated once at the end.
    """
    points, limits = chain.points, chain.limits
    end = points[-1]
    for k in range(len(chain.rel) - 1, -1, -1):
        joint = points[k]
        if k and isinstance(limits[k], Hinge):
            e = hinge_to_reach(chain, k, sub(end, joint), norm(sub(target, points[k - 1])))
        else:
            e = turn(chain, k, sub(end, joint), sub(target, joint))
        end = add_scaled(joint, e, 1.0)
    chain.update()


def _backward(chain: Chain, target) -> list:
    """FABRIK's backward pass: the end on the target, each joint pulled after it at its bone's length.

    Returns the new points, ``[None, p1, ..., target]`` (the root is pinned by the forward pass).
    """
    points, lengths = chain.points, chain.lengths
    m = len(chain.rel)
    reached = [None] * (m + 1)
    reached[m] = target
    for k in range(m - 1, 0, -1):
        towards = sub(points[k], reached[k + 1])
        n = norm(towards)
        reached[k] = add_scaled(reached[k + 1], towards, lengths[k] / n) if n > TINY else points[k]
    return reached


def _forward(chain: Chain, reached: list) -> None:
    """FABRIK's forward pass: from the pinned root, each bone turned (within its limit) towards its new point.

    A bone above a hinge is first rolled so that the hinge can bend towards the next point; a
    cone that cuts a turn takes the nearest allowed rotation (no search).
    """
    points, m = chain.points, len(chain.rel)
    for k in range(m):
        if k:
            chain.set_rel(k, chain.rel[k])
        turn(chain, k, sub(points[k + 1], points[k]), sub(reached[k + 1], points[k]), search=False)
        if k + 1 < m and isinstance(chain.limits[k + 1], Hinge):
            roll_to_hinge(chain, k, reached[k + 2])


def fabrik_iteration(chain: Chain, target) -> None:
    """One backward pass (end dragged to the target) and one forward pass (root pinned back).

    The backward pass knows nothing of the limits, so on a chain with limits the passes are
    undone when they moved the end away from the target, and a limit-aware CCD sweep
    (:func:`ccd_iteration`) follows: the passes make the big moves, the sweep settles the
    joints against their limits.
    """
    limited = chain.limited
    if limited:
        before, error = list(chain.rel), chain.error(target)
    _forward(chain, _backward(chain, target))
    if limited:
        if chain.error(target) > error:
            chain.rel[:] = before
            chain.update()
        ccd_iteration(chain, target)


def stretch(chain: Chain, target) -> None:
    """Point every bone at the target, in order from the root: the chain lies straight."""
    for k in range(len(chain.rel)):
        chain.set_rel(k, chain.rel[k])
        chain.aim(k, sub(target, chain.points[k]))
