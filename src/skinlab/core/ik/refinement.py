"""Damped least-squares refinement with the active joint stops clamped (:func:`refine`).

Near a stop CCD and FABRIK crawl: a turn that the limit cuts moves the end a little less each
time. The refinement describes every joint by its own parameters (:func:`joint_parameters`: a
hinge's angle; a cone's swing vector and twist; a free bone's rotation vector), treats the
limits as bounds on them (a disk for the swing) and moves all of them at once.
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core._scalar import TINY, add_scaled, norm, qaxis_angle, qconj, qmul, qnormalize, sub
from skinlab.core.ik.chain import Chain
from skinlab.core.ik.limits import Cone, Hinge, swing_twist

__all__ = ["REFINE_STEPS", "refine", "joint_parameters", "joint_rotation"]

REFINE_STEPS = 30
"""Damped least-squares steps of :func:`refine` after a stretch or the two-bone solver, and the
steps an iterative solve keeps in reserve for refining its best pose."""
_REFINE_WINDOW = 6
"""Steps over which :func:`refine` must cut the error by the fraction :data:`_REFINE_GAIN`."""
_REFINE_GAIN = 0.2
_REFINE_DELTA = 1e-7
"""Finite-difference step (radians) for the refinement's Jacobian."""


def joint_parameters(limit, rel) -> list:
    """The parameters of a joint's rotation ``rel`` (w-first tuple) under its limit.

    A hinge's angle; a cone's swing vector (x, z) and twist; for a free bone (``limit`` None) a
    rotation vector after its rotation when the refinement began (so zero).
    """
    if isinstance(limit, Hinge):
        return [limit.angle_of(rel)]
    if isinstance(limit, Cone):
        swing, twist = swing_twist(qmul(qconj(limit.rest), rel))
        if swing[0] < 0.0:
            swing = (-swing[0], -swing[1], -swing[2], -swing[3])
        sin_half = norm(swing[1:])
        scale = 2.0 * math.atan2(sin_half, swing[0]) / sin_half if sin_half > TINY else 2.0
        return [scale * swing[1], scale * swing[3], twist]
    return [0.0, 0.0, 0.0]


def joint_rotation(limit, x, base):
    """The rotation of a joint from its parameters ``x`` (:func:`joint_parameters`), a w-first tuple.

    ``base`` is a free bone's rotation when the refinement began.
    """
    if isinstance(limit, Hinge):
        return limit.at(x[0])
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


class _Layout:
    """Where each joint's parameters sit in the flat parameter vector: ``slices[k]``."""

    def __init__(self, params):
        self.sizes = [len(p) for p in params]
        self.starts = [sum(self.sizes[:k]) for k in range(len(params))]
        self.slices = [slice(s, s + n) for s, n in zip(self.starts, self.sizes)]
        self.n = sum(self.sizes)


def _jacobian(chain: Chain, layout: _Layout, x, bases):
    """The end's derivatives by the parameters ``x`` (3, n), by finite differences; leaves the chain at ``x``."""
    limits, end = chain.limits, chain.points[-1]
    jacobian = np.empty((3, layout.n))
    for k, joint in enumerate(layout.slices):
        for i in range(layout.sizes[k]):
            shifted = x[joint].tolist()
            shifted[i] += _REFINE_DELTA
            chain.rel[k] = joint_rotation(limits[k], shifted, bases[k])
            chain.update(k)
            jacobian[:, joint.start + i] = np.subtract(chain.points[-1], end) / _REFINE_DELTA
        chain.rel[k] = joint_rotation(limits[k], x[joint].tolist(), bases[k])
        chain.update(k)
    return jacobian


def _trial(chain: Chain, layout: _Layout, trial, bases) -> list:
    """Move the parameters ``trial`` (changed in place) into the limits; returns the joints' rotations."""
    rel = []
    for limit, joint, base in zip(chain.limits, layout.slices, bases):
        joint_list = trial[joint].tolist()
        _into_limits(limit, joint_list)
        trial[joint] = joint_list
        rel.append(joint_rotation(limit, joint_list, base))
    return rel


def refine(chain: Chain, target, allowed: float, steps: int) -> int:
    """Damped least-squares (Levenberg-Marquardt) steps on the joints' limited parameters; returns the steps.

    Each step solves for all parameters at once: ``dx = Jᵀ (J Jᵀ + λ I)⁻¹ r`` with the Jacobian
    ``J`` of the end by finite differences and the residual ``r`` from the end to the target. A
    parameter at its bound that the step would push past it is held there (a swing on the rim
    of its cone may still slide along the rim) and the step is solved again without it: the
    active stops are clamped. A step is kept when it brings the end closer (then ``λ``
    shrinks), else ``λ`` grows. Stops after ``steps`` steps, when the end is within ``allowed``
    of the target, or when the error has not dropped by :data:`_REFINE_GAIN` in
    :data:`_REFINE_WINDOW` kept steps (a local minimum, or a stop in the way): a refinement that
    converges, however slowly (near a straight elbow the end moves with the square of the
    elbow's angle), may use all the steps it is given; one that has stalled leaves them to the
    caller.
    """
    limits = chain.limits
    bases = list(chain.rel)
    params = [joint_parameters(limit, rel) for limit, rel in zip(limits, chain.rel)]
    layout = _Layout(params)
    x = np.array([v for p in params for v in p])
    error = chain.error(target)
    history = [error]
    damping = 1e-3
    done = 0
    while done < steps and error > allowed:
        if len(history) > _REFINE_WINDOW and history[-1] > (1.0 - _REFINE_GAIN) * history[-1 - _REFINE_WINDOW]:
            return done
        residual = np.array(sub(target, chain.points[-1]))
        jacobian = _jacobian(chain, layout, x, bases)
        scale = max(float(np.einsum("ij,ij", jacobian, jacobian)) / 3.0, TINY)
        while done < steps:
            trial = x + _clamped_step(limits, x, layout, jacobian, residual, damping * scale)
            rel = _trial(chain, layout, trial, bases)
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


def _directions(stops, layout: _Layout):
    """The free directions of the parameters (columns), with the stops found so far held."""
    columns = []
    for k, joint_stops in enumerate(stops):
        start = layout.starts[k]
        fixed = {i for kind, i in joint_stops if kind == "fix"}
        tangents = [t for kind, t in joint_stops if kind == "tangent"]
        for i in range(layout.sizes[k]):
            if i in fixed or (tangents and i < 2):
                continue
            column = np.zeros(layout.n)
            column[start + i] = 1.0
            columns.append(column)
        if tangents:
            column = np.zeros(layout.n)
            column[start], column[start + 1] = tangents[0]
            columns.append(column)
    return columns


def _add_stops(stops, limits, layout: _Layout, x, step) -> bool:
    """Add to ``stops`` the stops that ``step`` runs into; returns whether any was new."""
    changed = False
    for k, limit in enumerate(limits):
        joint = layout.slices[k]
        for stop in _stops(limit, x[joint].tolist(), step[joint].tolist()):
            if stop[0] == "fix" and stop not in stops[k]:
                stops[k].append(stop)
                changed = True
            elif stop[0] == "tangent" and not any(kind == "tangent" for kind, _ in stops[k]):
                stops[k].append(stop)
                changed = True
    return changed


def _clamped_step(limits, x, layout: _Layout, jacobian, residual, damping):
    """The damped least-squares step in the parameters ``x`` with the active stops clamped (:func:`refine`)."""
    stops = [[] for _ in limits]
    for _ in range(3):
        columns = _directions(stops, layout)
        if not columns:
            return np.zeros(layout.n)
        directions = np.array(columns).T
        reduced = jacobian @ directions
        step = directions @ (reduced.T @ np.linalg.solve(reduced @ reduced.T + damping * np.eye(3), residual))
        if not _add_stops(stops, limits, layout, x, step):
            break
    return step
