"""Notebook 02, quaternions: a bone rotated in 3D, the half angle, the double cover, slerp on
the unit sphere of R^4, Euler angles and gimbal lock, the float32 drift experiment and its cost.

Figures ``quaternion_rotation_3d``, ``quaternion_drift``, ``sandwich_half_angle``,
``double_cover``, ``slerp_stereographic`` and ``gimbal_lock``; the belt-trick animation
:func:`belt_trick_frames`; :func:`gimbal_view`, the figure of
:class:`skinlab.ui.EulerQuaternionPanel`; experiments :func:`rotation_drift` and
:func:`renormalization_cost`; exercises ``quaternion_product`` and ``rotate_vector``, and the derivation step
``rotation_angle``.

The figures and experiments live in three private modules re-exported here, one idea each:
``_intuition`` (one rotation pictured), ``_charts`` (stereographic slerp, gimbal lock) and
``_drift`` (the float32 drift experiment); the exercises, their references and checkers are here.
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core import quaternion as quat
from skinlab.course._checking import agree, exercise, make_cases, random_unit_quaternion, run
from skinlab.course.quaternions._charts import gimbal_axes, gimbal_lock, gimbal_view, slerp_stereographic, stereographic
from skinlab.course.quaternions._drift import (
    DRIFT_METHODS,
    CostReport,
    DriftResult,
    quaternion_drift,
    renormalisation_cost,
    renormalization_cost,
    rotation_drift,
)
from skinlab.course.quaternions._intuition import (
    belt_rotations,
    belt_trick_frames,
    double_cover,
    quaternion_rotation_3d,
    sandwich_half_angle,
    sandwich_steps,
)

__all__ = [
    "DRIFT_METHODS",
    "CostReport",
    "DriftResult",
    "belt_rotations",
    "belt_trick_frames",
    "check_quaternion_product",
    "check_rotate_vector",
    "check_rotation_angle",
    "double_cover",
    "gimbal_axes",
    "gimbal_lock",
    "gimbal_view",
    "quaternion_drift",
    "quaternion_rotation_3d",
    "renormalisation_cost",
    "renormalization_cost",
    "rotation_drift",
    "sandwich_half_angle",
    "sandwich_steps",
    "slerp_stereographic",
    "stereographic",
]


_ROTATIONS = (quat.rotate, kernels.rotate, quat.to_matrix, kernels.to_matrix)
"""The package functions that rotate a vector for a student (Exercise 2.2 allows the product, ``quat.multiply``)."""


def _quaternion_product_reference(p, q):
    """Thesis eq. 3: ``(s1, v1)(s2, v2) = (s1 s2 − v1·v2, s1 v2 + s2 v1 + v1 × v2)``."""
    s1, v1 = p[0], p[1:]
    s2, v2 = q[0], q[1:]
    return np.concatenate([[s1 * s2 - v1 @ v2], s1 * v2 + s2 * v1 + np.cross(v1, v2)])


def _rotate_vector_reference(p, q):
    """Thesis eq. 4: the vector part of ``q (0, p) q*``."""
    w = _quaternion_product_reference(
        _quaternion_product_reference(q, np.concatenate([[0.0], p])), q * np.array([1.0, -1.0, -1.0, -1.0])
    )
    return w[1:]


@exercise(
    "quaternion_product",
    "02",
    "the Hamilton product p q in the vector form (eq. 3)",
    _quaternion_product_reference,
    forbidden=(quat.multiply, quat.multiply_vector_form),
)
def check_quaternion_product(quaternion_product, n_cases: int = 25, seed: int = 3, verbose: bool = True) -> bool:
    """Check ``quaternion_product(p, q) -> (4,)``, the Hamilton product ``p q`` (w-first).

    Parameters
    ----------
    quaternion_product : callable
        Your function: two arrays ``(s, x, y, z)`` of shape (4,) in, shape (4,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    unit = np.eye(4)
    fixed = [(unit[1], unit[2]), (unit[2], unit[1]), (unit[0], unit[3])]
    cases = make_cases(n_cases, seed, fixed, lambda rng: (rng.normal(size=4), rng.normal(size=4)))

    def reversed_order(args, expected, got):
        p, q = args
        if agree(got, _quaternion_product_reference(q, p)):
            return "you computed q p instead of p q: the cross product v1 × v2 changes sign when the order flips"
        return None

    def no_cross(args, expected, got):
        p, q = args
        if agree(got[1:], p[0] * q[1:] + q[0] * p[1:]):
            return "the vector part needs the cross product term v1 × v2 too"
        return None

    def dot_sign(args, expected, got):
        p, q = args
        if agree(got[0], p[0] * q[0] + p[1:] @ q[1:]):
            return "the scalar part is s1 s2 − v1·v2 (minus: i² = j² = k² = −1)"
        return None

    return run(
        "quaternion_product",
        quaternion_product,
        cases,
        _quaternion_product_reference,
        ("p", "q"),
        (reversed_order, no_cross, dot_sign),
        verbose,
    )


@exercise(
    "rotate_vector",
    "02",
    "rotate a 3-vector by a unit quaternion with q (0, p) q* (eq. 4)",
    _rotate_vector_reference,
    forbidden=_ROTATIONS,
    allowed=("skinlab.core.quaternion.multiply", "skinlab.core.quaternion.conjugate"),
)
def check_rotate_vector(rotate_vector, n_cases: int = 25, seed: int = 4, verbose: bool = True) -> bool:
    """Check ``rotate_vector(p, q) -> (3,)``: the vector part of ``q (0, p) q*``.

    The notebook writes the rotated vector **p** (``v`` is a quaternion's vector part).
    ``quat.multiply`` and ``quat.conjugate`` are allowed, as the exercise's text says.

    Parameters
    ----------
    rotate_vector : callable
        Your function: ``p`` of shape (3,) and a unit quaternion ``q`` (4,) in, shape (3,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    fixed = [
        (np.array([1.0, 0.0, 0.0]), quat.from_axis_angle((0, 0, 1), np.pi / 2)),
        (np.array([0.0, 1.0, 0.0]), quat.from_axis_angle((1, 0, 0), np.pi / 3)),
    ]
    cases = make_cases(n_cases, seed, fixed, lambda rng: (rng.normal(size=3), random_unit_quaternion(rng)))

    def inverse(args, expected, got):
        p, q = args
        if agree(got, _rotate_vector_reference(p, q * np.array([1.0, -1.0, -1.0, -1.0]))):
            return "you rotated the wrong way (q* p q is the inverse rotation); compute q (0, p) q*"
        return None

    def half(args, expected, got):
        p, q = args
        if agree(got, _quaternion_product_reference(q, np.concatenate([[0.0], p]))[1:]):
            return "q (0, p) is only half of it; multiply by the conjugate q* on the right as well"
        return None

    def unchanged_vector(args, expected, got):
        return "the vector came back unchanged" if agree(got, args[0]) else None

    return run(
        "rotate_vector",
        rotate_vector,
        cases,
        _rotate_vector_reference,
        ("p", "q"),
        (inverse, half, unchanged_vector),
        verbose,
    )


def _rotation_angle_reference(q):
    """The angle in ``[0, π]`` by which ``v -> q v q*`` turns, for a unit quaternion ``q`` (4,), w-first.

    ``q = (cos(θ/2), sin(θ/2) n)`` turns by ``θ`` about ``n``; ``-q`` turns by ``2π - θ``
    about ``-n``, the same rotation, so the angle about the rotation's own axis is
    ``2 atan2(|v|, |s|)``.
    """
    return 2.0 * math.atan2(math.sqrt(q[1] ** 2 + q[2] ** 2 + q[3] ** 2), abs(q[0]))


@exercise(
    "rotation_angle",
    "02",
    "the angle q (0, p) q* turns by, derived from q's half angle",
    _rotation_angle_reference,
    kind="derivation",
    forbidden=(quat.to_axis_angle, *_ROTATIONS, quat.multiply, quat.multiply_vector_form),
)
def check_rotation_angle(rotation_angle, n_cases: int = 25, seed: int = 5, verbose: bool = True) -> bool:
    """Check ``rotation_angle(q) -> float`` in ``[0, π]``, the angle of the rotation ``v -> q v q*``.

    The cases include ``q`` and ``-q`` (the same rotation, the same angle) and the 180° turns.

    Parameters
    ----------
    rotation_angle : callable
        Your function: a unit quaternion ``(s, x, y, z)`` of shape (4,) in, an angle in radians out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    z120 = quat.from_axis_angle((0, 0, 1), 2 * math.pi / 3)
    fixed = [(z120,), (-z120,), (np.array([0.0, 0.0, 0.0, 1.0]),), (quat.identity(),)]
    cases = make_cases(n_cases, seed, fixed, lambda rng: (random_unit_quaternion(rng),))

    def half(args, expected, got):
        if agree(got, expected / 2):
            return "q = (cos(θ/2), sin(θ/2) n) holds the half angle; the sandwich q (0, p) q* turns by twice it"
        return None

    def sign(args, expected, got):
        (q,) = args
        if q[0] < 0 and agree(got, 2 * math.pi - expected):
            return "q and -q are the same rotation: with s < 0 the angle 2 arccos(s) exceeds π; use |s| (or -q)"
        return None

    def degrees(args, expected, got):
        return "return radians, not degrees" if agree(got, math.degrees(expected)) else None

    return run(
        "rotation_angle", rotation_angle, cases, _rotation_angle_reference, ("q",), (half, sign, degrees), verbose
    )
