"""Notebook 04, binding weights (thesis section 3.2): influence zones, falloff, the legs' crosstalk.

Figures ``influence_zones`` (thesis figure 7), ``falloff_exponents``, ``leg_crosstalk``, and
for the weights that follow the body ``binding_methods`` (the three methods rendered side by
side) and ``weight_leakage`` (their leakage between limbs); the crosstalk experiment
:func:`close_legs`, :func:`leg_vertices`, :func:`cross_influence` and
:func:`leg_crosstalk_data`; the planar test skeletons :func:`upper_body_2d` and
:func:`strip_2d`; exercises ``point_segment_distance``, ``binding_weights``,
``nearest_bones``, ``cotangent_weight`` and ``heat_jacobi_step``, and the prediction
``winning_bone``.

The figures and experiments live in two private modules re-exported here, one idea each:
``_planar`` (the planar pictures of the weights) and ``_leaks`` (weights crossing between the
humanoid's limbs); the exercises, their references and checkers are here.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import robust_laplacian

from skinlab.core.binding import bind, point_segment_distance, weights_from_distances
from skinlab.course._checking import (
    agree,
    call,
    check_callable,
    exercise,
    make_cases,
    printer,
    run,
)
from skinlab.course._predictions import check_predicted
from skinlab.course.binding_weights._leaks import (
    LEG_BONES,
    METHOD_TITLES,
    binding_methods,
    close_legs,
    cross_influence,
    leakage_data,
    leg_crosstalk,
    leg_crosstalk_data,
    leg_vertices,
    weight_leakage,
)
from skinlab.course.binding_weights._planar import (
    draw_bones,
    falloff_exponents,
    influence_rgb,
    influence_zones,
    strip_2d,
    upper_body_2d,
)

__all__ = [
    "LEG_BONES",
    "METHOD_TITLES",
    "WINNING_BONE_SETUP",
    "binding_methods",
    "check_binding_weights",
    "check_cotangent_weight",
    "check_heat_jacobi_step",
    "check_nearest_bones",
    "check_point_segment_distance",
    "check_winning_bone",
    "close_legs",
    "cross_influence",
    "draw_bones",
    "falloff_exponents",
    "influence_rgb",
    "influence_zones",
    "leakage_data",
    "leg_crosstalk",
    "leg_crosstalk_data",
    "leg_vertices",
    "strip_2d",
    "upper_body_2d",
    "weight_leakage",
]


def _point_segment_distance_reference(point, head, tail):
    """Distance from ``point`` to the segment ``[head, tail]``: clamp the projection to [0, 1]."""
    axis = tail - head
    length2 = axis @ axis
    s = 0.0 if length2 == 0 else float(np.clip((point - head) @ axis / length2, 0.0, 1.0))
    return float(np.linalg.norm(point - (head + s * axis)))


def _binding_weights_reference(distances, exponent):
    """Weights ``∝ 1 / d**exponent``, normalized to sum to 1 (a zero distance takes all the weight)."""
    distances = np.asarray(distances, dtype=np.float64)
    if np.any(distances == 0):
        weights = (distances == 0).astype(np.float64)
    else:
        weights = distances**-exponent
    return weights / weights.sum()


@exercise(
    "point_segment_distance",
    "04",
    "distance from a point to a bone's segment [B, E]",
    _point_segment_distance_reference,
    forbidden=(point_segment_distance,),
)
def check_point_segment_distance(
    point_segment_distance, n_cases: int = 25, seed: int = 7, verbose: bool = True
) -> bool:
    """Check ``point_segment_distance(point, head, tail) -> float`` (all inputs shape (3,)).

    Parameters
    ----------
    point_segment_distance : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    origin, up = np.zeros(3), np.array([0.0, 1.0, 0.0])
    fixed = [
        (np.array([1.0, 0.5, 0.0]), origin, up),
        (np.array([0.0, 3.0, 0.0]), origin, up),
        (np.array([0.0, -2.0, 1.0]), origin, up),
    ]
    cases = make_cases(n_cases, seed, fixed, lambda rng: tuple(rng.normal(size=(3, 3))))

    def unclamped(args, expected, got):
        point, head, tail = args
        axis = tail - head
        s = (point - head) @ axis / (axis @ axis)
        if agree(got, np.linalg.norm(point - (head + s * axis))):
            return "that is the distance to the infinite line; clamp the projection parameter to [0, 1]"
        return None

    def head_only(args, expected, got):
        point, head, _ = args
        return "that is the distance to the head B only" if agree(got, np.linalg.norm(point - head)) else None

    return run(
        "point_segment_distance",
        point_segment_distance,
        cases,
        _point_segment_distance_reference,
        ("point", "head", "tail"),
        (unclamped, head_only),
        verbose,
    )


@exercise(
    "binding_weights",
    "04",
    "inverse-distance weights normalized to sum to 1",
    _binding_weights_reference,
    forbidden=(weights_from_distances, bind),
)
def check_binding_weights(binding_weights, n_cases: int = 25, seed: int = 8, verbose: bool = True) -> bool:
    """Check ``binding_weights(distances, exponent) -> (k,)``: ``1 / d**exponent`` normalized.

    Parameters
    ----------
    binding_weights : callable
        Your function: positive distances of shape (k,) and an exponent in, shape (k,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    fixed = [(np.array([1.0, 1.0]), 2.0), (np.array([1.0, 2.0, 4.0]), 2.0), (np.array([0.5, 1.5]), 1.0)]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (rng.uniform(0.05, 3.0, int(rng.integers(1, 5))), float(rng.choice([0.5, 1.0, 2.0, 4.0]))),
    )

    def not_normalized(args, expected, got):
        distances, exponent = args
        if agree(got, distances**-exponent):
            return "divide by the sum so the weights add up to 1"
        return None

    def not_inverse(args, expected, got):
        distances, exponent = args
        w = distances**exponent
        if agree(got, w / w.sum()):
            return "nearer bones must weigh more: use 1 / d**exponent, not d**exponent"
        return None

    return run(
        "binding_weights",
        binding_weights,
        cases,
        _binding_weights_reference,
        ("distances", "exponent"),
        (not_normalized, not_inverse),
        verbose,
    )


def _nearest_bones_reference(distances, k):
    """Indices of the ``k`` smallest distances, nearest first.

    Parameters
    ----------
    distances : numpy.ndarray, shape (b,)
        Distances from one vertex to each bone.
    k : int
        1 <= k <= b.

    Returns
    -------
    numpy.ndarray of int, shape (k,)
    """
    return np.argsort(np.asarray(distances), kind="stable")[: int(k)]


@exercise(
    "nearest_bones",
    "04",
    "indices of the k nearest bones, nearest first",
    _nearest_bones_reference,
    forbidden=(weights_from_distances, bind),
)
def check_nearest_bones(nearest_bones: Callable, n_cases: int = 20, seed: int = 21, verbose: bool = True) -> bool:
    """Check ``nearest_bones(distances, k) -> (k,)``: indices of the k nearest bones, nearest first.

    Parameters
    ----------
    nearest_bones : callable
        Your function: ``distances`` shape (b,) (one vertex to each bone) and ``k`` in.
    n_cases : int
        Random cases.
    seed : int
        Seed of the cases (the same every run).
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
    """
    name = "nearest_bones"
    check_callable(name, nearest_bones)
    say = printer(verbose)

    def random_case(rng):
        b = int(rng.integers(1, 12))
        return rng.uniform(0.01, 3.0, b), int(rng.integers(1, min(b, 4) + 1))

    cases = make_cases(n_cases, seed, [(np.array([0.3, 0.1, 0.7, 0.2]), 2), (np.array([2.0, 1.0]), 2)], random_case)
    for number, (distances, k) in enumerate(cases, start=1):
        inputs = f"   distances = {np.round(distances, 4).tolist()}, k = {k}"
        ok, got = call(name, nearest_bones, (distances, k), number, say, [inputs])
        if not ok or not _nearest_agree(name, f"case {number} of {len(cases)}", distances, k, got, inputs, say):
            return False
        del got  # the next case's call finds no earlier result here
    say(f"✓ {name}: all {len(cases)} cases agree with the reference.")
    return True


def _nearest_agree(name: str, where: str, distances, k: int, got, inputs: str, say) -> bool:
    """Whether ``got`` are the ``k`` nearest bones; the reference is computed now, after the call."""
    got = np.asarray(got)
    if got.shape != (k,) or not np.issubdtype(got.dtype, np.number):
        say(f"✗ {name}: {where.split(' of ')[0]}: expected {k} bone indices (shape ({k},)), got shape {got.shape}")
        say(inputs)
        return False
    expected = _nearest_bones_reference(distances, k)
    if np.array_equal(got, expected):
        return True
    say(f"✗ {name}: {where} differs from the reference")
    say(inputs)
    say(f"   expected: {expected.tolist()}")
    say(f"   got:      {got.tolist()}")
    if np.array_equal(np.sort(got), np.sort(expected)):
        say("   hint: the right bones in the wrong order; sort them nearest first")
    elif np.allclose(got, np.sort(distances)[:k]):
        say("   hint: those are the distances; return the bone indices (np.argsort)")
    elif np.array_equal(got, np.argsort(distances)[::-1][:k]):
        say("   hint: those are the farthest bones; argsort sorts ascending")
    return False


def _cot(apex, u, v) -> float:
    """Cotangent of the angle at ``apex`` of the triangle (apex, u, v): cos / sin from the dot and cross products."""
    e1, e2 = np.asarray(u) - apex, np.asarray(v) - apex
    return float(e1 @ e2 / np.linalg.norm(np.cross(e1, e2)))


def _cotangent_weight_reference(p, q, a, b):
    return 0.5 * (_cot(np.asarray(a), p, q) + _cot(np.asarray(b), p, q))


def _tetrahedron_pair(rng):
    while True:
        p, q, a, b = rng.normal(size=(4, 3))
        if min(np.linalg.norm(np.cross(q - p, a - p)), np.linalg.norm(np.cross(q - p, b - p))) > 0.2:
            return p, q, a, b


@exercise(
    "cotangent_weight",
    "04",
    "the cotangent weight of the edge [p, q] between triangles (p, q, a) and (q, p, b)",
    _cotangent_weight_reference,
    forbidden=(robust_laplacian.mesh_laplacian,),
    forbidden_modules=("robust_laplacian",),
)
def check_cotangent_weight(cotangent_weight, n_cases: int = 25, seed: int = 41, verbose: bool = True) -> bool:
    """Check ``cotangent_weight(p, q, a, b) -> float``: ``(cot α + cot β) / 2``.

    ``α`` is the angle at ``a`` of the triangle ``(p, q, a)``, ``β`` the angle at ``b`` of
    ``(q, p, b)``: the weight of the edge ``[p, q]`` in the cotangent Laplacian.

    Parameters
    ----------
    cotangent_weight : callable
        Your function: four points of shape (3,) in, a float out.
    n_cases, seed, verbose
        As in :func:`check_point_segment_distance`.

    Returns
    -------
    bool
    """
    h = math.sqrt(3.0) / 2
    fixed = [
        # two equilateral triangles: cot 60° = 1 / sqrt(3)
        (np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0.5, h, 0]), np.array([0.5, -h, 0])),
        # a unit square split along [p, q]: two right angles, cot 90° = 0
        (np.array([0.0, 0, 0]), np.array([1.0, 1, 0]), np.array([1.0, 0, 0]), np.array([0.0, 1, 0])),
    ]
    cases = make_cases(n_cases, seed, fixed, _tetrahedron_pair)

    def no_half(args, expected, got):
        return "the weight is half the sum of the two cotangents" if agree(got, 2 * expected) else None

    def tangent(args, expected, got):
        p, q, a, b = args
        cotangents = _cot(a, p, q), _cot(b, p, q)
        if 0.0 in cotangents:
            return None
        tangents = 0.5 * (1 / cotangents[0] + 1 / cotangents[1])
        return "cot = cos / sin, not sin / cos" if agree(got, tangents) else None

    def wrong_corner(args, expected, got):
        p, q, a, b = args
        return (
            "the angles are the ones opposite the edge, at a and b"
            if agree(got, 0.5 * (_cot(p, q, a) + _cot(p, q, b)))
            else None
        )

    return run(
        "cotangent_weight",
        cotangent_weight,
        cases,
        _cotangent_weight_reference,
        ("p", "q", "a", "b"),
        (no_half, tangent, wrong_corner),
        verbose,
    )


def _heat_jacobi_step_reference(cot, mass, heat, source, w):
    cot, mass, heat, source, w = (np.asarray(v, dtype=np.float64) for v in (cot, mass, heat, source, w))
    pull = mass * heat
    return (pull * source + cot @ w) / (cot.sum(axis=1) + pull)


def _heat_case(rng):
    n = int(rng.integers(3, 8))
    upper = np.triu(rng.uniform(0.0, 1.5, (n, n)) * (rng.random((n, n)) < 0.7), 1)
    cot = upper + upper.T
    heat = rng.uniform(0.0, 20.0, n) * (rng.random(n) < 0.8)
    heat[cot.sum(axis=1) == 0] += 1.0  # every vertex has a neighbour or heat: the step is defined
    return (
        cot,
        rng.uniform(0.1, 1.0, n),
        heat,
        (rng.random(n) < 0.5).astype(float),
        rng.uniform(0.0, 1.0, n),
    )


@exercise(
    "heat_jacobi_step",
    "04",
    "one Jacobi step of the bone-heat equation (L + M H) w = M H p",
    _heat_jacobi_step_reference,
)
def check_heat_jacobi_step(heat_jacobi_step, n_cases: int = 25, seed: int = 42, verbose: bool = True) -> bool:
    """Check ``heat_jacobi_step(cot, mass, heat, source, w) -> (n,)``: one Jacobi sweep.

    The system is ``(L + M H) w = M H p`` with ``L_ii = Σ_j cot_ij`` and ``L_ij = -cot_ij``;
    one Jacobi step computes every new ``w_i`` from the old values of its neighbours:
    ``w_i ← (m_i h_i p_i + Σ_j cot_ij w_j) / (Σ_j cot_ij + m_i h_i)``.

    Parameters
    ----------
    heat_jacobi_step : callable
        Your function: ``cot`` (n, n) symmetric edge weights (0 where there is no edge, 0 on
        the diagonal), ``mass`` (n,), ``heat`` (n,) the ``H_ii``, ``source`` (n,) the ``p_i``
        and the current weights ``w`` (n,) in, the new weights (n,) out.
    n_cases, seed, verbose
        As in :func:`check_point_segment_distance`.

    Returns
    -------
    bool
    """
    chain = np.diag([1.0, 1.0], 1)
    fixed = [
        # three vertices in a row, the first on the bone (p = 1), heat only there
        (chain + chain.T, np.ones(3), np.array([4.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.zeros(3)),
    ]
    cases = make_cases(n_cases, seed, fixed, _heat_case)

    def gauss_seidel(args, expected, got):
        cot, mass, heat, source, w = (np.array(v, dtype=float) for v in args)
        for i in range(len(w)):
            w[i] = (mass[i] * heat[i] * source[i] + cot[i] @ w) / (cot[i].sum() + mass[i] * heat[i])
        return "use the old w for every vertex (Jacobi), not the ones already updated" if agree(got, w) else None

    def no_mass(args, expected, got):
        cot, mass, heat, source, w = args
        return (
            "H is multiplied by the mass m_i"
            if agree(got, _heat_jacobi_step_reference(cot, 1.0, heat, source, w))
            else None
        )

    return run(
        "heat_jacobi_step",
        heat_jacobi_step,
        cases,
        _heat_jacobi_step_reference,
        ("cot", "mass", "heat", "source", "w"),
        (gauss_seidel, no_mass),
        verbose,
    )


WINNING_BONE_SETUP = {
    "vertex": (0.5, 1.8, 0.0),
    "bones": {"arm": ((0.0, 0.0, 0.0), (0.0, 2.0, 0.0)), "hand": ((0.0, 2.0, 0.0), (0.0, 2.2, 0.0))},
}
"""The prediction ``winning_bone``: one vertex and two bones (name -> (head, tail))."""


def _winning_bone_reference():
    """The bone of :data:`WINNING_BONE_SETUP` with the larger inverse-distance weight: the nearer segment."""
    vertex = np.array(WINNING_BONE_SETUP["vertex"])
    distances = {
        name: _point_segment_distance_reference(vertex, np.array(head), np.array(tail))
        for name, (head, tail) in WINNING_BONE_SETUP["bones"].items()
    }
    return min(distances, key=distances.get)


@exercise(
    "winning_bone",
    "04",
    "predict which of two bones gets the larger weight of a vertex",
    _winning_bone_reference,
    kind="predict",
)
def check_winning_bone(winning_bone, verbose: bool = True) -> bool:
    """Check the prediction ``winning_bone``: ``"arm"`` or ``"hand"`` (:data:`WINNING_BONE_SETUP`).

    The vertex ``(0.5, 1.8, 0)`` lies beside the long ``arm`` bone from ``(0, 0, 0)`` to
    ``(0, 2, 0)``, close to the short ``hand`` bone from ``(0, 2, 0)`` to ``(0, 2.2, 0)``.

    Parameters
    ----------
    winning_bone : str
        Your pick, ``"arm"`` or ``"hand"``, or ``...`` while you think.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool

    Raises
    ------
    TypeError
        ``winning_bone`` is not a str.
    ValueError
        It names neither bone.
    """
    hint = (
        "the weight falls with the distance to the bone's segment (its nearest point), not to its head or its "
        "middle: measure both with your point_segment_distance"
    )

    def verdict(picked):
        return picked == _winning_bone_reference(), (hint,)

    return check_predicted("winning_bone", winning_bone, verdict, verbose, tuple(WINNING_BONE_SETUP["bones"]))
