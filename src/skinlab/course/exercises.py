"""Checkers for the notebooks' exercises: you write a function, a checker tests it.

Each ``check_<exercise>(your_function)`` calls your function on seeded random cases (the same
every run) and compares the results with skinlab's reference solution. It prints a ✓ when all
cases agree, or explains the first case that does not (the input, what was expected, what
your function returned, and a hint for common mistakes), and returns ``True`` or ``False``.
A wrong answer never raises; only passing something that is not a function raises
:class:`TypeError`. A function whose body is still ``...`` (it returns ``None``) or that
raises :class:`NotImplementedError` is reported as "not attempted yet".

Example
-------
>>> from skinlab import exercises
>>> def complex_product(a, b, c, d):
...     return a * c - b * d, a * d + b * c
>>> exercises.check_complex_product(complex_product)
✓ complex_product: all 25 cases agree with the reference (largest difference 0).
True

:data:`EXERCISES` lists every exercise (name -> :class:`Exercise`); :func:`reference` returns
a reference solution, :func:`check` runs a checker by name. :func:`check_setup` reports
whether the package, the widgets and the OpenGL renderer work on this machine.
"""

from __future__ import annotations

import importlib
import platform
from collections.abc import Callable
from importlib import metadata

import numpy as np

from skinlab._version import __version__
from skinlab.core import quaternion as quat
from skinlab.core.skeleton import Skeleton
from skinlab.course._checking import (
    EXERCISES,
    Exercise,
    agree,
    case_options,
    make_cases,
    random_unit_quaternion,
    register,
    run,
)

__all__ = [
    "Exercise",
    "EXERCISES",
    "reference",
    "check",
    "check_radians",
    "check_normalize",
    "check_complex_product",
    "check_rotate_polygon",
    "check_quaternion_product",
    "check_rotate_vector",
    "check_chain_points_2d",
    "check_tail_position",
    "check_point_segment_distance",
    "check_binding_weights",
    "check_skin_vertex",
    "check_setup",
]


def reference(name: str) -> Callable:
    """The reference solution of exercise ``name`` (see :data:`EXERCISES`)."""
    try:
        return EXERCISES[name].reference
    except KeyError:
        raise KeyError(f"name: no exercise called {name!r}; exercises are {list(EXERCISES)}") from None


def check(name: str, function: Callable, **options) -> bool:
    """Run the checker of exercise ``name`` on ``function``; see the ``check_*`` functions."""
    try:
        exercise = EXERCISES[name]
    except KeyError:
        raise KeyError(f"name: no exercise called {name!r}; exercises are {list(EXERCISES)}") from None
    return exercise.checker(function, **options)


# ------------------------------------------------------------- 00 warm-up
def _radians_reference(degrees):
    """Degrees to radians: ``degrees * π / 180``."""
    return degrees * np.pi / 180.0


def _normalize_reference(v):
    """``v / |v|``, the unit vector in the direction of ``v``."""
    return v / np.sqrt(np.sum(v * v))


@register("radians", "00", "convert an angle from degrees to radians", _radians_reference)
def check_radians(radians, n_cases: int = 20, seed: int = 10, verbose: bool = True) -> bool:
    """Check ``radians(degrees) -> float``, the warm-up exercise of the first notebook.

    Parameters
    ----------
    radians : callable
        Your function: an angle in degrees in, the same angle in radians out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    cases = make_cases(n_cases, seed, [(180.0,), (90.0,), (-45.0,)], lambda rng: (float(rng.uniform(-720, 720)),))

    def upside_down(args, expected, got):
        return "you multiplied by 180/π; radians = degrees · π / 180" if agree(got, args[0] * 180 / np.pi) else None

    return run("radians", radians, cases, _radians_reference, ("degrees",), (upside_down,), verbose)


@register("normalize", "00", "scale a vector to length 1", _normalize_reference)
def check_normalize(normalize, n_cases: int = 20, seed: int = 11, verbose: bool = True) -> bool:
    """Check ``normalize(v) -> v / |v|`` for vectors of 2, 3 and 4 components.

    Parameters
    ----------
    normalize : callable
        Your function: a non-zero array of shape (n,) in, the unit vector of shape (n,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    cases = make_cases(
        n_cases,
        seed,
        [(np.array([3.0, 4.0]),), (np.array([0.0, 0.0, 2.0]),)],
        lambda rng: (rng.normal(size=int(rng.integers(2, 5))),),
    )

    def squared(args, expected, got):
        v = args[0]
        return "divide by the length sqrt(v·v), not by v·v" if agree(got, v / (v @ v)) else None

    def by_sum(args, expected, got):
        v = args[0]
        if agree(got, v / np.sum(v)) or agree(got, v / np.sum(np.abs(v))):
            return "the length is sqrt(x² + y² + ...), not the sum of the components"
        return None

    return run("normalize", normalize, cases, _normalize_reference, ("v",), (squared, by_sum), verbose)


# ---------------------------------------------------------- 01 complex numbers
def _complex_product_reference(a, b, c, d):
    """``(a + bi)(c + di) = (ac - bd) + i(ad + bc)`` as ``(real, imag)``."""
    return (a * c - b * d, a * d + b * c)


def _rotate_polygon_reference(points, phi):
    """Rotate ``points`` (n, 2) by ``phi`` about the origin: multiply by ``cos φ + i sin φ``."""
    z = points[:, 0] + 1j * points[:, 1]
    w = z * (np.cos(phi) + 1j * np.sin(phi))
    return np.stack([w.real, w.imag], axis=1)


@register("complex_product", "01", "(a + bi)(c + di) as (real, imag), from the formula", _complex_product_reference)
def check_complex_product(complex_product, n_cases: int = 25, seed: int = 1, verbose: bool = True) -> bool:
    """Check ``complex_product(a, b, c, d) -> (real, imag)`` of ``(a + bi)(c + di)``.

    Parameters
    ----------
    complex_product : callable
        Your function: four floats in, a pair of floats out.
    n_cases : int
        Number of test cases (the first few are fixed: 1·1, i·i, ...).
    seed : int
        Seed of the random cases.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
        True if every case agrees with the reference.
    """
    fixed = [(1.0, 0.0, 1.0, 0.0), (0.0, 1.0, 0.0, 1.0), (2.0, 3.0, 4.0, -5.0)]
    cases = make_cases(n_cases, seed, fixed, lambda rng: tuple(float(x) for x in rng.uniform(-3, 3, 4)))

    def sign_of_bd(args, expected, got):
        a, b, c, d = args
        if agree(got, (a * c + b * d, a * d + b * c)):
            return "the real part is ac − bd, because i·i = i² = −1"
        return None

    def swapped(args, expected, got):
        return "you returned (imag, real); return (real, imag)" if agree(got[::-1], expected) else None

    def imaginary_sign(args, expected, got):
        a, b, c, d = args
        if agree(got, (a * c - b * d, a * d - b * c)):
            return "the imaginary part is ad + bc (both terms positive)"
        return None

    return run(
        "complex_product",
        complex_product,
        cases,
        _complex_product_reference,
        ("a", "b", "c", "d"),
        (sign_of_bd, swapped, imaginary_sign),
        verbose,
    )


@register("rotate_polygon", "01", "rotate (n, 2) points by φ with complex multiplication", _rotate_polygon_reference)
def check_rotate_polygon(rotate_polygon, n_cases: int = 20, seed: int = 2, verbose: bool = True) -> bool:
    """Check ``rotate_polygon(points, phi) -> rotated``: points (n, 2) rotated by ``phi`` about 0.

    Parameters
    ----------
    rotate_polygon : callable
        Your function: ``points`` of shape (n, 2) and an angle in radians in, shape (n, 2) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    square = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    fixed = [(square, np.pi / 2), (np.array([[2.0, 1.0], [0.5, -1.0], [0.0, 0.0]]), np.pi / 6)]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (rng.uniform(-2, 2, (int(rng.integers(3, 8)), 2)), float(rng.uniform(-np.pi, np.pi))),
    )

    def clockwise(args, expected, got):
        points, phi = args
        if agree(got, _rotate_polygon_reference(points, -phi)):
            return "you rotated by −φ (clockwise); multiply by cos φ + i sin φ, not by its conjugate"
        return None

    def degrees(args, expected, got):
        points, phi = args
        if agree(got, _rotate_polygon_reference(points, np.radians(phi))):
            return "φ is already in radians; don't convert it"
        return None

    def unchanged(args, expected, got):
        return "the points came back unchanged" if agree(got, args[0]) else None

    return run(
        "rotate_polygon",
        rotate_polygon,
        cases,
        _rotate_polygon_reference,
        ("points", "phi"),
        (clockwise, degrees, unchanged),
        verbose,
    )


# --------------------------------------------------------------- 02 quaternions
def _quaternion_product_reference(p, q):
    """Thesis eq. 3: ``(s1, v1)(s2, v2) = (s1 s2 − v1·v2, s1 v2 + s2 v1 + v1 × v2)``."""
    s1, v1 = p[0], p[1:]
    s2, v2 = q[0], q[1:]
    return np.concatenate([[s1 * s2 - v1 @ v2], s1 * v2 + s2 * v1 + np.cross(v1, v2)])


def _rotate_vector_reference(v, q):
    """Thesis eq. 4: the vector part of ``q (0, v) q*``."""
    w = _quaternion_product_reference(
        _quaternion_product_reference(q, np.concatenate([[0.0], v])), q * np.array([1.0, -1.0, -1.0, -1.0])
    )
    return w[1:]


@register(
    "quaternion_product", "02", "the Hamilton product p q in the vector form (eq. 3)", _quaternion_product_reference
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


@register(
    "rotate_vector", "02", "rotate a 3-vector by a unit quaternion with q (0, v) q* (eq. 4)", _rotate_vector_reference
)
def check_rotate_vector(rotate_vector, n_cases: int = 25, seed: int = 4, verbose: bool = True) -> bool:
    """Check ``rotate_vector(v, q) -> (3,)``: the vector part of ``q (0, v) q*``.

    Parameters
    ----------
    rotate_vector : callable
        Your function: ``v`` of shape (3,) and a unit quaternion ``q`` (4,) in, shape (3,) out.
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
        v, q = args
        if agree(got, _rotate_vector_reference(v, q * np.array([1.0, -1.0, -1.0, -1.0]))):
            return "you rotated the wrong way (q* v q is the inverse rotation); compute q (0, v) q*"
        return None

    def half(args, expected, got):
        v, q = args
        if agree(got, _quaternion_product_reference(q, np.concatenate([[0.0], v]))[1:]):
            return "q (0, v) is only half of it; multiply by the conjugate q* on the right as well"
        return None

    def unchanged_vector(args, expected, got):
        return "the vector came back unchanged" if agree(got, args[0]) else None

    return run(
        "rotate_vector",
        rotate_vector,
        cases,
        _rotate_vector_reference,
        ("v", "q"),
        (inverse, half, unchanged_vector),
        verbose,
    )


# -------------------------------------------------------------- 03 bone chains
def _chain_points_2d_reference(angles, lengths):
    """Joint positions of a planar chain: bone k turns by ``sum(angles[:k+1])`` from ``(0, 1)``."""
    absolute = np.cumsum(angles)
    directions = 1j * np.exp(1j * absolute)
    points = np.concatenate([[0.0], np.cumsum(lengths * directions)])
    return np.stack([points.real, points.imag], axis=1)


def _tail_position_reference(skeleton, name):
    """Tail of bone ``name``, walking the chain from the root (thesis sections 3.3 and 3.5.1)."""
    return skeleton.forward_kinematics().tails[skeleton.index(name)]


@register("chain_points_2d", "03", "joint positions of a 2D chain of relative angles", _chain_points_2d_reference)
def check_chain_points_2d(chain_points_2d, n_cases: int = 20, seed: int = 5, verbose: bool = True) -> bool:
    """Check ``chain_points_2d(angles, lengths) -> (n + 1, 2)``: forward kinematics in the plane.

    Bone 0 starts at the origin; every bone points along ``(0, 1)`` at rest and ``angles[k]``
    turns bone ``k`` counter-clockwise relative to its parent. The result lists the root's head
    and then the tail of every bone.

    Parameters
    ----------
    chain_points_2d : callable
        Your function: ``angles`` and ``lengths`` of shape (n,) in, shape (n + 1, 2) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """
    n, rng = case_options(n_cases, seed)
    fixed = [
        (np.zeros(3), np.ones(3)),
        (np.array([np.pi / 2, 0.0]), np.array([1.0, 2.0])),
        (np.array([0.0, np.pi / 2, -np.pi / 2]), np.array([1.0, 1.0, 0.5])),
    ]
    cases = (fixed + [(rng.uniform(-1.5, 1.5, k), rng.uniform(0.2, 2.0, k)) for k in rng.integers(1, 7, size=n)])[:n]

    def absolute(args, expected, got):
        angles, lengths = args
        directions = 1j * np.exp(1j * angles)
        points = np.concatenate([[0.0], np.cumsum(lengths * directions)])
        if agree(got, np.stack([points.real, points.imag], axis=1)):
            return "each angle is relative to the parent bone: add them up (np.cumsum) to get the absolute angle"
        return None

    def from_x(args, expected, got):
        angles, lengths = args
        points = np.concatenate([[0.0], np.cumsum(lengths * np.exp(1j * np.cumsum(angles)))])
        if agree(got, np.stack([points.real, points.imag], axis=1)):
            return "bones point along (0, 1) at rest, not (1, 0): the direction is i · e^{iθ} = (−sin θ, cos θ)"
        return None

    return run(
        "chain_points_2d",
        chain_points_2d,
        cases,
        _chain_points_2d_reference,
        ("angles", "lengths"),
        (absolute, from_x),
        verbose,
    )


def _random_skeleton(rng, n_bones: int) -> Skeleton:
    skeleton = Skeleton(rng.uniform(-1, 1, 3))
    names = []
    for i in range(n_bones):
        name = f"b{i}"
        parent = None if i == 0 else names[int(rng.integers(0, i))]
        skeleton.add_bone(name, parent, float(rng.uniform(0.3, 1.5)), random_unit_quaternion(rng))
        names.append(name)
    return skeleton


@register("tail_position", "03", "the tail of one bone from relative rotations and lengths", _tail_position_reference)
def check_tail_position(tail_position, n_cases: int = 15, seed: int = 6, verbose: bool = True) -> bool:
    """Check ``tail_position(skeleton, name) -> (3,)`` without ``forward_kinematics``.

    The tail is found by composing the rotations from the root down to the bone
    (``orientation = parent orientation * relative rotation``) and adding up
    ``rotate((0, 1, 0), orientation) * length`` from ``skeleton.root_position``.

    Parameters
    ----------
    tail_position : callable
        Your function: a :class:`~skinlab.Skeleton` and a bone name in, shape (3,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """

    def random_case(rng):
        skeleton = _random_skeleton(rng, int(rng.integers(1, 7)))
        return skeleton, skeleton.names[int(rng.integers(0, skeleton.n_bones))]

    cases = make_cases(n_cases, seed, (), random_case)

    def chain_of(skeleton, name):
        chain = [name]
        while skeleton.parent(chain[-1]) is not None:
            chain.append(skeleton.parent(chain[-1]))
        return chain[::-1]

    def walk(skeleton, name, compose):
        position, orientation = skeleton.root_position, quat.identity()
        for bone in chain_of(skeleton, name):
            orientation = compose(orientation, skeleton.rotation(bone))
            position = position + quat.rotate((0.0, 1.0, 0.0), orientation) * skeleton.length(bone)
        return position

    def wrong_order(args, expected, got):
        if agree(got, walk(*args, lambda parent, own: quat.multiply(own, parent))):
            return "compose parent * relative (quat.multiply(parent, own)), not the other way round"
        return None

    def own_rotation_only(args, expected, got):
        if agree(got, walk(*args, lambda parent, own: own)):
            return "a bone's rotation is relative to its parent: multiply the parent's orientation by it"
        return None

    def no_root_position(args, expected, got):
        skeleton, name = args
        if agree(got, expected - skeleton.root_position):
            return "start from skeleton.root_position, not from the origin"
        return None

    return run(
        "tail_position",
        tail_position,
        cases,
        _tail_position_reference,
        ("skeleton", "name"),
        (wrong_order, own_rotation_only, no_root_position),
        verbose,
    )


# ------------------------------------------------------------ 04 binding weights
def _point_segment_distance_reference(point, head, tail):
    """Distance from ``point`` to the segment ``[head, tail]``: clamp the projection to [0, 1]."""
    axis = tail - head
    length2 = axis @ axis
    s = 0.0 if length2 == 0 else float(np.clip((point - head) @ axis / length2, 0.0, 1.0))
    return float(np.linalg.norm(point - (head + s * axis)))


def _binding_weights_reference(distances, exponent):
    """Weights ``∝ 1 / d**exponent``, normalised to sum to 1 (a zero distance takes all the weight)."""
    distances = np.asarray(distances, dtype=np.float64)
    if np.any(distances == 0):
        weights = (distances == 0).astype(np.float64)
    else:
        weights = distances**-exponent
    return weights / weights.sum()


@register(
    "point_segment_distance",
    "04",
    "distance from a point to a bone's segment [B, E]",
    _point_segment_distance_reference,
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


@register("binding_weights", "04", "inverse-distance weights normalised to sum to 1", _binding_weights_reference)
def check_binding_weights(binding_weights, n_cases: int = 25, seed: int = 8, verbose: bool = True) -> bool:
    """Check ``binding_weights(distances, exponent) -> (k,)``: ``1 / d**exponent`` normalised.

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

    def not_normalised(args, expected, got):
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
        (not_normalised, not_inverse),
        verbose,
    )


# ------------------------------------------------------------------ 05 the shader
def _skin_vertex_reference(local_positions, weights, heads, orientations):
    """``p = Σ_i w_i (rotate(p_i, q_i) + t_i)`` for one vertex with k influences."""
    moved = quat.rotate(local_positions, orientations) + heads
    return weights @ moved


@register("skin_vertex", "05", "linear blend skinning of one vertex", _skin_vertex_reference)
def check_skin_vertex(skin_vertex, n_cases: int = 20, seed: int = 9, verbose: bool = True) -> bool:
    """Check ``skin_vertex(local_positions, weights, heads, orientations) -> (3,)``.

    Parameters
    ----------
    skin_vertex : callable
        Your function: ``local_positions`` (k, 3) in each bone's frame, ``weights`` (k,) summing
        to 1, the posed bones' ``heads`` (k, 3) and world ``orientations`` (k, 4) w-first in;
        the skinned position (3,) out.
    n_cases, seed, verbose
        As in :func:`check_complex_product`.

    Returns
    -------
    bool
    """

    def random_case(rng):
        k = int(rng.integers(1, 5))
        weights = rng.uniform(0.1, 1.0, k)
        return (
            rng.normal(size=(k, 3)),
            weights / weights.sum(),
            rng.normal(size=(k, 3)),
            np.array([random_unit_quaternion(rng) for _ in range(k)]),
        )

    cases = make_cases(n_cases, seed, (), random_case)

    def no_translation(args, expected, got):
        p, w, t, q = args
        return "add the bone's head t_i after rotating" if agree(got, w @ quat.rotate(p, q)) else None

    def unweighted(args, expected, got):
        p, w, t, q = args
        moved = quat.rotate(p, q) + t
        if agree(got, moved.sum(axis=0)) or agree(got, moved.mean(axis=0)):
            return "multiply each bone's result by its weight w_i before adding"
        return None

    return run(
        "skin_vertex",
        skin_vertex,
        cases,
        _skin_vertex_reference,
        ("local_positions", "weights", "heads", "orientations"),
        (no_translation, unweighted),
        verbose,
    )


# --------------------------------------------------------------------- set-up check
def check_setup(verbose: bool = True) -> dict:
    """Report what works on this machine: versions, widgets, and the OpenGL renderer.

    Never raises: a missing piece is reported, so the course's first notebook always runs.

    Parameters
    ----------
    verbose : bool
        Print the report.

    Returns
    -------
    dict
        ``{"skinlab": version, "python": ..., "numpy": ..., "matplotlib": ..., "ipywidgets": ...,
        "rendering": "ok: <GL renderer>" or the reason it is unavailable}``.
    """
    report = {"skinlab": __version__, "python": platform.python_version()}
    for module in ("numpy", "matplotlib", "ipywidgets", "pythreejs", "moderngl"):
        try:
            importlib.import_module(module)
            report[module] = metadata.version(module)
        except Exception as exc:  # report any import failure, keep going
            report[module] = f"missing ({type(exc).__name__}: {exc})"
    report["rendering"] = _rendering_status()
    if verbose:
        for key, value in report.items():
            print(f"{key:>11}: {value}")
    return report


def _rendering_status() -> str:
    try:
        rendering = importlib.import_module("skinlab.render.renderer")
    except Exception as exc:  # the renderer module may be absent or broken
        return f"unavailable: skinlab.render.renderer cannot be imported ({type(exc).__name__}: {exc})"
    try:
        with rendering.Renderer(16, 16, samples=0) as renderer:
            info = renderer.info
    except Exception as exc:  # no OpenGL 3.3 here: say why
        return f"unavailable: no OpenGL context ({type(exc).__name__}: {exc})"
    name = info.get("GL_RENDERER", "unknown renderer") if isinstance(info, dict) else str(info)
    version = info.get("GL_VERSION", "") if isinstance(info, dict) else ""
    return f"ok: {name} {version}".strip()
