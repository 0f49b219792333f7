"""What makes a solve with joint limits finish: stall detection, refinement and seeded restarts.

Limits make the error landscape bumpy: a chain can stall against a limit with the target
still out of reach of small turns (a straight knee pointing past its stop, a hip at the edge
of its cone). The plain solvers of :mod:`~skinlab.core.ik.solvers` then crawl or stop; this
layer watches them (:func:`iterate`), finishes with damped least squares
(:func:`~skinlab.core.ik.refinement.refine`) and, where that is stuck in the wrong basin, restarts
from random allowed poses (:func:`shake`, seeded so that a solve is reproducible). For two
bones with limits the middle joint's plane is searched (:func:`two_bone_within_limits`).
"""

from __future__ import annotations

import math
import random

from skinlab.core._scalar import add_scaled, norm, qaxis_angle, qmul, qrotate, sub
from skinlab.core.ik.chain import Chain
from skinlab.core.ik.limits import Hinge, clamp_angle
from skinlab.core.ik.refinement import REFINE_STEPS, refine
from skinlab.core.ik.solvers import ccd_iteration, fabrik_iteration, two_bone
from skinlab.core.ik.turns import SWIVEL_GRID, natural_side, swivel_search

__all__ = ["iterate", "shake", "clear_the_stops", "two_bone_within_limits"]

_STALL_WINDOW = 5
"""Iterations over which a limited chain must cut its error by the fraction :data:`_STALL_GAIN`."""
_STALL_GAIN = 0.5
_SHAKE_UNLESS = 0.1
"""A stalled solve whose refinement cut the error below this fraction goes on with CCD sweeps
from there instead of jumping to a random pose (:func:`iterate`)."""
_STOP_CLEARANCE = math.radians(1.0)
"""How far :func:`clear_the_stops` moves a hinge from the end of its range."""
_SEED = 14
"""Seed of the random restarts (:func:`shake`)."""


# ------------------------------------------------------------------ before a solve
def clear_the_stops(chain: Chain) -> None:
    """Move every hinge of the chain a degree inside its range where it sits at an end.

    A hinge at its end stop (a straight knee) cannot start bending under FABRIK's shortest-arc
    turns when they happen to point past the stop; a slight bend shows the solvers which way
    the joint folds.
    """
    for k, hinge in enumerate(chain.limits):
        if isinstance(hinge, Hinge):
            clearance = min(_STOP_CLEARANCE, 0.5 * (hinge.high - hinge.low))
            angle = clamp_angle(hinge.angle_of(chain.rel[k]), hinge.low, hinge.high)
            chain.rel[k] = hinge.at(min(max(angle, hinge.low + clearance), hinge.high - clearance))
    chain.update()


def shake(chain: Chain, rng: random.Random) -> None:
    """Give every limited joint of the chain a random rotation within its limit."""
    for k, limit in enumerate(chain.limits):
        if isinstance(limit, Hinge):
            chain.rel[k] = limit.at(rng.uniform(limit.low, limit.high))
        elif limit is not None:
            heading = rng.uniform(-math.pi, math.pi)
            swing = qaxis_angle((math.cos(heading), 0.0, math.sin(heading)), limit.angle * math.sqrt(rng.random()))
            twist = qaxis_angle((0.0, 1.0, 0.0), rng.uniform(limit.twist_low, limit.twist_high))
            chain.rel[k] = qmul(limit.rest, qmul(swing, twist))
    chain.update()


# ---------------------------------------------------------------------- two bones
def two_bone_within_limits(chain: Chain, target, pole, allowed: float) -> None:
    """The two-bone solver (:func:`~skinlab.core.ik.solvers.two_bone`) with a side chosen and limits kept.

    The middle joint goes into the plane of the pole, or with a hinge at the middle joint to
    the side it bends to (:func:`~skinlab.core.ik.turns.natural_side`), or else to the side it
    is on now. With limits and no pole, if a limit cuts that solution, the middle joint's plane
    is turned about the root-to-target line (:func:`~skinlab.core.ik.turns.swivel_search`)
    until a solution lies within the limits, and that is refined; if it still misses the
    target (a twist against the wrong stop), the refinement starts again from the solutions on
    the swivel grid until one reaches it; the best one is kept otherwise.
    """
    if pole is not None:
        side = pole
    elif isinstance(chain.limits[1], Hinge):
        side = natural_side(chain)
    else:
        side = sub(chain.points[1], chain.base)
    if pole is not None or not chain.limited:
        two_bone(chain, target, side)
        return
    to_target = sub(target, chain.base)
    u = add_scaled((0.0, 0.0, 0.0), to_target, 1.0 / norm(to_target))
    start = list(chain.rel)

    def error(angle):
        chain.rel[:] = start
        chain.update()
        two_bone(chain, target, qrotate(side, qaxis_angle(u, angle)))
        return chain.error(target)

    best_rel, best_error = None, math.inf
    grid = math.radians(SWIVEL_GRID)
    for angle in [swivel_search(error, allowed)] + [i * grid for i in range(1, round(2.0 * math.pi / grid))]:
        error(angle)
        refine(chain, target, allowed, REFINE_STEPS)
        if chain.error(target) < best_error:
            best_rel, best_error = list(chain.rel), chain.error(target)
        if best_error <= allowed:
            break
    chain.rel[:] = best_rel
    chain.update()


# ------------------------------------------------------------------- CCD and FABRIK
class _Search:
    """An iterative solve's state: the chain, the iterations done, the best pose seen, the restarts' random source."""

    def __init__(self, chain: Chain, target, allowed: float):
        self.chain, self.target, self.allowed = chain, target, allowed
        self.done = 0
        self.best_rel, self.best_error = list(chain.rel), chain.error(target)
        self.rng = random.Random(_SEED)

    @property
    def error(self) -> float:
        """The chain's error now."""
        return self.chain.error(self.target)

    @property
    def reached(self) -> bool:
        """Whether the best pose seen is within the tolerance."""
        return self.best_error <= self.allowed

    def keep_if_best(self, error: float | None = None) -> None:
        """Remember the chain's pose if it is the best seen (``error``: its error, if known)."""
        if error is None:
            error = self.error
        if error < self.best_error:
            self.best_rel, self.best_error = list(self.chain.rel), error

    def back_to(self, rel) -> None:
        """Give the chain the relative rotations ``rel``."""
        self.chain.rel[:] = rel
        self.chain.update()

    def refine(self, steps: int) -> None:
        """At most ``steps`` refinement steps, counted as iterations."""
        self.done += refine(self.chain, self.target, self.allowed, steps)


def _stalled(history) -> bool:
    return len(history) > _STALL_WINDOW and history[-1] > (1.0 - _STALL_GAIN) * history[-1 - _STALL_WINDOW]


def iterate(chain: Chain, target, method: str, iterations: int, allowed: float) -> int:
    """Run CCD or FABRIK until the end is within ``allowed`` of the target; returns the iterations.

    When the error of a chain with limits has not dropped by :data:`_STALL_GAIN` in
    :data:`_STALL_WINDOW` iterations, the solve is stalled: :func:`_unstall` tries to finish
    from there and the solve goes on with CCD sweeps. The best pose seen is kept; on a chain
    with limits the last :data:`~skinlab.core.ik.refinement.REFINE_STEPS` iterations (a quarter at
    most) are kept for refining it when no solution was found before (:func:`_finish`).
    """
    search = _Search(chain, target, allowed)
    step = fabrik_iteration if method == "fabrik" else ccd_iteration
    limited = chain.limited
    start = list(chain.rel)
    budget = iterations - (min(REFINE_STEPS, iterations // 4) if limited else 0)
    history = [search.best_error]
    while search.done < budget and history[-1] > allowed:
        step(chain, target)
        search.done += 1
        history.append(chain.error(target))
        search.keep_if_best(history[-1])
        if limited and _stalled(history):
            _unstall(search, budget, start if step is fabrik_iteration else None)
            if search.reached:
                break
            step = ccd_iteration
            history = [search.error]
    _finish(search, iterations, limited)
    return search.done


def _unstall(search: _Search, budget: int, start) -> None:
    """A stalled solve: refine from here, then choose where the CCD sweeps go on from.

    The refinement's steps count as iterations. If it does not finish, a FABRIK solve's sweeps
    start from the pose it began in, ``start`` (FABRIK's backward pass, blind to the limits,
    leads back to the same place from anywhere; near full reach it straightens an elbow against
    its stop with the shoulder twisted where the elbow cannot bend towards the target, while
    CCD's one-joint turns keep the bend). A CCD solve's (``start`` None) go on from the refined
    pose if the refinement cut the error below :data:`_SHAKE_UNLESS` of what it was and found a
    pose better than any before (by :data:`_STALL_GAIN`; else the sweeps would fall back into
    the basin they stalled in, again and again), else from a pose in which every limited joint
    has jumped to a random allowed rotation (:func:`shake`) and been refined (a solution at the
    stops may lie in another basin than the one the sweeps keep falling into).
    """
    stalled = search.error
    search.refine(budget - search.done)
    improved = search.error < (1.0 - _STALL_GAIN) * search.best_error
    search.keep_if_best()
    if search.reached:
        return
    if start is not None:
        search.back_to(start)
        return
    if improved and search.error < _SHAKE_UNLESS * stalled:
        return
    shake(search.chain, search.rng)
    search.refine(budget - search.done)
    search.keep_if_best()


def _finish(search: _Search, iterations: int, limited: bool) -> None:
    """Leave the chain in the best pose seen; without a solution, refine it and restart from random poses.

    What a stalled refinement leaves of the iterations goes to random restarts (:func:`shake`),
    each refined.
    """
    if search.error > search.best_error:
        search.back_to(search.best_rel)
    if search.reached:
        return
    search.refine(iterations - search.done)
    search.best_rel, search.best_error = list(search.chain.rel), search.error
    while limited and not search.reached and search.done < iterations:
        shake(search.chain, search.rng)
        search.refine(iterations - search.done)
        search.keep_if_best()
    search.back_to(search.best_rel)
