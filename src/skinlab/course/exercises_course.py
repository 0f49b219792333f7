"""Checkers for the exercises of notebooks 06 (keyframes), 07 (artifacts) and 08 (speed).

They work like :mod:`skinlab.exercises` and are added to its
:data:`~skinlab.exercises.EXERCISES`: ``check_<exercise>(your_function)`` runs your function
on seeded cases (the same every run), prints ✓ when every case agrees with the reference,
otherwise the first case that differs (with a hint for common mistakes), and returns
``True`` or ``False``. A wrong answer never raises; a function that still returns ``None`` or
raises :class:`NotImplementedError` is "not attempted yet".

Example
-------
>>> import math
>>> from skinlab import exercises_course
>>> def max_vertices(fixed_ms, per_vertex_ms, fps):
...     return max(0, math.floor((1000 / fps - fixed_ms) / per_vertex_ms))
>>> exercises_course.check_max_vertices(max_vertices)
✓ max_vertices: all 12 cases agree with the reference (largest difference 0).
True
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.course._checking import agree, make_cases, random_unit_quaternion, register, run
from skinlab.course.speed import fit_line as _fit_line

__all__ = [
    "key_segment_reference",
    "slerp_reference",
    "lbs_twist_point_reference",
    "split_twist_reference",
    "align_hemisphere_reference",
    "fit_line_reference",
    "max_vertices_reference",
    "check_key_segment",
    "check_slerp",
    "check_lbs_twist_point",
    "check_split_twist",
    "check_align_hemisphere",
    "check_fit_line",
    "check_max_vertices",
]

_Y = np.array([0.0, 1.0, 0.0])


# --------------------------------------------------------------------- 06 keyframes
def key_segment_reference(times, t):
    """The key interval that contains time ``t``, and how far into it ``t`` is.

    Parameters
    ----------
    times : numpy.ndarray, shape (k,)
        Key times, strictly increasing, k >= 2.
    t : float
        A time; before the first key it clamps to the first interval, after the last key to
        the last.

    Returns
    -------
    (int, float)
        ``i`` with ``times[i] <= t < times[i + 1]`` (``0 <= i <= k - 2``) and the fraction
        ``u = (t - times[i]) / (times[i + 1] - times[i])`` clamped to [0, 1].
    """
    i = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2))
    u = (t - times[i]) / (times[i + 1] - times[i])
    return i, float(np.clip(u, 0.0, 1.0))


def slerp_reference(q0, q1, u):
    """Spherical linear interpolation along the shorter arc (thesis: keys interpolated).

    ``cos Ω = q0 · q1`` (after negating ``q1`` if that is negative: the same rotation, a shorter
    path); ``slerp = (sin((1 - u) Ω) q0 + sin(u Ω) q1) / sin Ω``.

    Parameters
    ----------
    q0, q1 : numpy.ndarray, shape (4,)
        Unit quaternions, w-first.
    u : float
        In [0, 1].

    Returns
    -------
    numpy.ndarray, shape (4,)
    """
    return quat.slerp(q0, q1, u)


@register("key_segment", "06", "the key interval containing a time and the fraction into it", key_segment_reference)
def check_key_segment(key_segment, n_cases: int = 20, seed: int = 61, verbose: bool = True) -> bool:
    """Check ``key_segment(times, t) -> (i, u)``.

    Parameters
    ----------
    key_segment : callable
        Your function: key times (k,) and a time in, ``(i, u)`` out.
    n_cases : int
        Number of cases (the first few are fixed).
    seed : int
        Seed of the random cases.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
    """
    fixed = [
        (np.array([0.0, 3.0]), 1.42),
        (np.array([0.0, 0.5, 1.0, 2.0]), 0.75),
        (np.array([0.0, 0.5, 1.0, 2.0]), 0.5),
        (np.array([0.0, 1.0, 2.0]), 2.0),
        (np.array([1.0, 2.0]), 0.5),
    ]

    def random_case(rng):
        times = np.cumsum(rng.uniform(0.1, 1.0, int(rng.integers(2, 7))))
        return times, float(rng.uniform(times[0], times[-1]))

    cases = make_cases(n_cases, seed, fixed, random_case)

    def not_clamped(args, expected, got):
        times, t = args
        if t <= times[0] or t >= times[-1]:
            return "outside the keys, clamp: before the first key use i = 0, after the last i = k - 2 (and u in [0, 1])"
        return None

    def whole_span(args, expected, got):
        times, t = args
        if agree(got[1], (t - times[0]) / (times[-1] - times[0])):
            return "u is the fraction of the interval [times[i], times[i + 1]], not of the whole animation"
        return None

    def off_by_one(args, expected, got):
        if agree(got[0], expected[0] + 1) or agree(got[0], expected[0] - 1):
            return "i is the key at or before t: np.searchsorted(times, t, side='right') - 1"
        return None

    return run(
        "key_segment",
        key_segment,
        cases,
        key_segment_reference,
        ("times", "t"),
        (not_clamped, whole_span, off_by_one),
        verbose,
    )


@register("slerp", "06", "spherical linear interpolation of two unit quaternions, shorter arc", slerp_reference)
def check_slerp(slerp, n_cases: int = 25, seed: int = 62, verbose: bool = True) -> bool:
    """Check ``slerp(q0, q1, u) -> (4,)`` against :func:`skinlab.quaternion.slerp`.

    Parameters
    ----------
    slerp : callable
        Your function: two unit quaternions (4,) and a fraction ``u`` in, a unit quaternion out.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    z90 = quat.from_axis_angle([0, 0, 1], math.pi / 2)
    fixed = [(quat.identity(), z90, 0.5), (quat.identity(), -z90, 0.5), (quat.identity(), z90, 1.0)]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (random_unit_quaternion(rng), random_unit_quaternion(rng), float(rng.uniform(0, 1))),
    )

    def long_way(args, expected, got):
        q0, q1, u = args
        dot = float(q0 @ q1)
        if dot >= 0:
            return None
        omega = math.acos(max(dot, -1.0))
        unflipped = (math.sin((1 - u) * omega) * q0 + math.sin(u * omega) * q1) / math.sin(omega)
        if agree(got, unflipped):
            return "q0 · q1 < 0: negate q1 first (q and -q are the same rotation), else slerp turns the long way round"
        return None

    def lerp(args, expected, got):
        q0, q1, u = args
        q1 = -q1 if q0 @ q1 < 0 else q1
        blend = (1 - u) * q0 + u * q1
        if agree(got, blend / np.linalg.norm(blend)):
            return "that is nlerp (normalised linear blend); slerp weights by sin((1 - u) Ω) and sin(u Ω) / sin Ω"
        return None

    return run("slerp", slerp, cases, slerp_reference, ("q0", "q1", "u"), (long_way, lerp), verbose)


# --------------------------------------------------------------------- 07 artifacts
def lbs_twist_point_reference(v, angle, w):
    """Linear blend skinning of a point at a twisting joint.

    The parent bone does not move the point; the child bone twists it by ``angle`` about the
    bone axis Y. With weight ``w`` for the child: ``p = (1 - w) v + w rotate(v, q_Y(angle))``.

    Parameters
    ----------
    v : numpy.ndarray, shape (3,)
        The point's rest position (the joint at the origin, the bone along Y).
    angle : float
        The child's twist in radians.
    w : float
        The child's weight in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (3,)
    """
    return (1.0 - w) * v + w * quat.rotate(v, quat.from_axis_angle(_Y, angle))


def split_twist_reference(angle, n):
    """A twist about the bone axis Y split evenly over ``n`` consecutive joints.

    Parameters
    ----------
    angle : float
        Total twist in radians.
    n : int
        Number of joints (>= 1).

    Returns
    -------
    numpy.ndarray, shape (n, 4)
        Each joint's rotation relative to its parent: ``angle / n`` about Y, w-first. Their
        product is the whole twist.
    """
    return np.tile(quat.from_axis_angle(_Y, angle / n), (int(n), 1))


def align_hemisphere_reference(reference, q):
    """``q`` or ``-q``, whichever lies in the same hemisphere as ``reference``.

    Dual quaternion skinning does this to every bone's rotation before blending (the
    "antipodality" check): ``q`` and ``-q`` are the same rotation, but averaging ``q`` with
    ``-q`` would give 0.

    Parameters
    ----------
    reference, q : numpy.ndarray, shape (4,)

    Returns
    -------
    numpy.ndarray, shape (4,)
        ``q`` if ``reference · q >= 0``, else ``-q``.
    """
    return q if reference @ q >= 0 else -q


@register("lbs_twist_point", "07", "a point blended by a still parent and a twisted child", lbs_twist_point_reference)
def check_lbs_twist_point(lbs_twist_point, n_cases: int = 20, seed: int = 71, verbose: bool = True) -> bool:
    """Check ``lbs_twist_point(v, angle, w) -> (3,)``.

    Parameters
    ----------
    lbs_twist_point : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    fixed = [
        (np.array([1.0, 0.0, 0.0]), math.pi, 0.5),
        (np.array([0.0, 0.2, 1.0]), math.pi / 2, 0.5),
        (np.array([0.3, 0.0, 0.4]), 1.0, 0.25),
    ]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (rng.normal(size=3), float(rng.uniform(-math.pi, math.pi)), float(rng.uniform(0, 1))),
    )

    def swapped(args, expected, got):
        v, angle, w = args
        if agree(got, lbs_twist_point_reference(v, angle, 1.0 - w)):
            return "w is the twisted child's weight; the parent (which leaves v where it is) gets 1 - w"
        return None

    def degrees(args, expected, got):
        v, angle, w = args
        if agree(got, lbs_twist_point_reference(v, math.radians(angle), w)):
            return "the angle is already in radians"
        return None

    return run(
        "lbs_twist_point",
        lbs_twist_point,
        cases,
        lbs_twist_point_reference,
        ("v", "angle", "w"),
        (swapped, degrees),
        verbose,
    )


@register("split_twist", "07", "a twist split evenly over n helper joints", split_twist_reference)
def check_split_twist(split_twist, n_cases: int = 12, seed: int = 72, verbose: bool = True) -> bool:
    """Check ``split_twist(angle, n) -> (n, 4)``.

    Parameters
    ----------
    split_twist : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    fixed = [(math.pi, 2), (math.pi, 1), (math.pi, 3)]
    cases = make_cases(
        n_cases, seed, fixed, lambda rng: (float(rng.uniform(-2 * math.pi, 2 * math.pi)), int(rng.integers(1, 6)))
    )

    def whole_angle(args, expected, got):
        angle, n = args
        if agree(got, split_twist_reference(angle * n, n)):
            return "each joint turns by angle / n relative to its parent, so that the n twists add up to angle"
        return None

    def half_angle(args, expected, got):
        angle, n = args
        if agree(got, split_twist_reference(2 * angle, n)):
            return "from_axis_angle takes the rotation angle itself; it halves it inside (cos(θ/2), sin(θ/2) axis)"
        return None

    return run(
        "split_twist", split_twist, cases, split_twist_reference, ("angle", "n"), (whole_angle, half_angle), verbose
    )


@register("align_hemisphere", "07", "flip a quaternion into the reference's hemisphere", align_hemisphere_reference)
def check_align_hemisphere(align_hemisphere, n_cases: int = 20, seed: int = 73, verbose: bool = True) -> bool:
    """Check ``align_hemisphere(reference, q) -> (4,)``.

    Parameters
    ----------
    align_hemisphere : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    z90 = quat.from_axis_angle([0, 0, 1], math.pi / 2)
    fixed = [(quat.identity(), -z90), (quat.identity(), z90)]
    cases = make_cases(n_cases, seed, fixed, lambda rng: (random_unit_quaternion(rng), random_unit_quaternion(rng)))

    def scalar_sign(args, expected, got):
        _, q = args
        if agree(got, q if q[0] >= 0 else -q):
            return "compare with the reference quaternion (the sign of reference · q), not the sign of q's scalar part"
        return None

    return run(
        "align_hemisphere",
        align_hemisphere,
        cases,
        align_hemisphere_reference,
        ("reference", "q"),
        (scalar_sign,),
        verbose,
    )


# ------------------------------------------------------------------------- 08 speed
def fit_line_reference(vertices, ms):
    """Least-squares line ``ms = fixed + per_vertex * vertices`` (:func:`skinlab.speed.fit_line`).

    Parameters
    ----------
    vertices, ms : numpy.ndarray, shape (k,)

    Returns
    -------
    (float, float)
        ``(fixed, per_vertex)``.
    """
    return _fit_line(vertices, ms)


def max_vertices_reference(fixed_ms, per_vertex_ms, fps):
    """The largest model that still renders at ``fps`` under the cost model ``fixed + per_vertex n``.

    Parameters
    ----------
    fixed_ms, per_vertex_ms : float
        Milliseconds per frame, and per vertex (> 0).
    fps : float
        Wanted frames per second.

    Returns
    -------
    int
        ``floor((1000 / fps - fixed_ms) / per_vertex_ms)``, or 0 if even an empty frame is too slow.
    """
    return max(0, math.floor((1000.0 / fps - fixed_ms) / per_vertex_ms))


@register("fit_line", "08", "a least-squares line through (vertices, ms)", fit_line_reference)
def check_fit_line(fit_line, n_cases: int = 12, seed: int = 81, verbose: bool = True) -> bool:
    """Check ``fit_line(vertices, ms) -> (fixed, per_vertex)``.

    Parameters
    ----------
    fit_line : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    thesis_x = np.array([547.0, 2501.0, 11735.0, 23470.0, 46940.0, 70410.0])
    fixed = [(thesis_x, np.array([13.0, 16.0, 18.0, 27.0, 45.0, 63.0])), (np.array([0.0, 1.0]), np.array([1.0, 3.0]))]

    def random_case(rng):
        x = np.sort(rng.uniform(500, 100_000, int(rng.integers(3, 8))))
        return x, rng.uniform(1, 10) + rng.uniform(1e-4, 1e-3) * x + rng.normal(0, 0.5, len(x))

    cases = make_cases(n_cases, seed, fixed, random_case)

    def swapped(args, expected, got):
        return "return (fixed, per_vertex): the intercept first, then the slope" if agree(got[::-1], expected) else None

    return run("fit_line", fit_line, cases, fit_line_reference, ("vertices", "ms"), (swapped,), verbose)


@register("max_vertices", "08", "the largest model that still renders at a frame rate", max_vertices_reference)
def check_max_vertices(max_vertices, n_cases: int = 12, seed: int = 82, verbose: bool = True) -> bool:
    """Check ``max_vertices(fixed_ms, per_vertex_ms, fps) -> int``.

    Parameters
    ----------
    max_vertices : callable
        Your function.
    n_cases, seed, verbose
        As in :func:`check_key_segment`.

    Returns
    -------
    bool
    """
    fixed = [(8.0, 0.0008, 60.0), (9.0, 0.00035, 30.0), (20.0, 0.001, 60.0)]
    cases = make_cases(
        n_cases,
        seed,
        fixed,
        lambda rng: (float(rng.uniform(0, 15)), float(rng.uniform(1e-4, 2e-3)), float(rng.choice([24, 30, 60, 120]))),
    )

    def negative(args, expected, got):
        return "if the fixed cost alone exceeds the frame budget no model fits: return 0" if got < 0 else None

    def budget(args, expected, got):
        fixed_ms, per_vertex_ms, fps = args
        if abs(got - (1.0 / fps - fixed_ms) / per_vertex_ms) < 1:
            return "the frame budget in milliseconds is 1000 / fps"
        return None

    return run(
        "max_vertices",
        max_vertices,
        cases,
        max_vertices_reference,
        ("fixed_ms", "per_vertex_ms", "fps"),
        (budget, negative),
        verbose,
    )
