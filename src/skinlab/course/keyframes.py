"""Notebook 06, keyframe animation: interpolating between keys.

Figure ``interpolation_angle`` (slerp, nlerp and linear-then-normalize, from
:func:`interpolation_curves`); exercises ``key_segment`` and ``slerp``, and the prediction
``slerp_midpoint``.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.ticker import MultipleLocator

from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation
from skinlab.course._checking import agree, exercise, make_cases, random_unit_quaternion, run, same_rotations
from skinlab.course._predictions import check_predicted, same_angle
from skinlab.course._style import PALETTE, figure, new_figure


def interpolation_curves(angle_degrees: float = 160.0, axis=(0.3, 1.0, 0.2), n_samples: int = 201) -> dict:
    """Rotation angle over time between two keys, for the three interpolations.

    One bone, keys at 0 s (identity) and 1 s (``angle_degrees`` about ``axis``, stored as
    ``-q``: the same rotation in the opposite hemisphere, as a key recorded by a program
    might be). :meth:`SkeletonAnimation.sample` then interpolates with slerp, nlerp and
    linear-then-normalize.

    Parameters
    ----------
    angle_degrees : float
        Angle of the second key's rotation (0..180).
    axis : array_like, shape (3,)
        Its axis.
    n_samples : int
        Times sampled in [0, 1] s.

    Returns
    -------
    dict
        ``"time"`` (n_samples,) seconds and, per interpolation name, the angle travelled
        from the first key in degrees, ``2 arccos(q0 . q(t))`` (0..360), shape (n_samples,).
    """
    q1 = quat.from_axis_angle(axis, math.radians(angle_degrees))
    animation = SkeletonAnimation(["bone"], loop_gap=0.0, times=[0.0, 1.0], rotations=[[quat.identity()], [-q1]])
    time = np.linspace(0.0, 1.0, n_samples)
    curves = {"time": time}
    for interpolation in ("slerp", "nlerp", "linear"):
        q = animation.sample(time, loop=False, interpolation=interpolation)[:, 0]
        curves[interpolation] = np.degrees(2.0 * np.arccos(np.clip(q[:, 0], -1.0, 1.0)))
    return curves


@figure(
    "interpolation_angle",
    "Between two keys: slerp turns at constant speed, nlerp on the same path "
    "but faster mid-way, linear-then-normalize takes the long way round when q1 is stored as -q1",
)
def interpolation_angle(angle_degrees: float = 160.0):
    """The angle from the first key (left) and the angular speed (right) over time.

    Parameters
    ----------
    angle_degrees : float
        Rotation between the keys.

    Returns
    -------
    matplotlib.figure.Figure
    """
    curves = interpolation_curves(angle_degrees)
    time = curves["time"]
    fig, (left, right) = new_figure(1, 2, width=7.2, height=3.4)
    styles = {
        "slerp": (PALETTE["c1"], "-", "slerp"),
        "nlerp": (PALETTE["c2"], "--", "nlerp"),
        "linear": (PALETTE["highlight"], "-.", "linear, then normalize"),
    }
    for name, (color, ls, label) in styles.items():
        left.plot(time, curves[name], color=color, ls=ls, label=label)
        right.plot(time[1:-1], np.gradient(curves[name], time)[1:-1], color=color, ls=ls, label=label)
    left.axhline(angle_degrees, color=PALETTE["light"], lw=1)
    left.axhline(360.0 - angle_degrees, color=PALETTE["light"], lw=1)
    left.set_xlabel("time (s)")
    left.set_ylabel("angle turned from key 0 (degrees)")
    left.yaxis.set_major_locator(MultipleLocator(45))
    left.legend(loc="upper left")
    right.set_xlabel("time (s)")
    right.set_ylabel("angular speed (degrees / s)")
    right.set_ylim(bottom=0)
    return fig


def _key_segment_reference(times, t):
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


def _slerp_reference(q0, q1, u):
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
    dot = float(q0 @ q1)
    if dot < 0.0:
        q1, dot = -q1, -dot
    omega = math.acos(min(dot, 1.0))
    if math.sin(omega) < 1e-9:
        return q0.copy()
    return (math.sin((1.0 - u) * omega) * q0 + math.sin(u * omega) * q1) / math.sin(omega)


@exercise(
    "key_segment",
    "06",
    "the key interval containing a time and the fraction into it",
    _key_segment_reference,
    forbidden=(SkeletonAnimation.sample,),
)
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
        _key_segment_reference,
        ("times", "t"),
        (not_clamped, whole_span, off_by_one),
        verbose,
    )


@exercise(
    "slerp",
    "06",
    "spherical linear interpolation of two unit quaternions, shorter arc",
    _slerp_reference,
    forbidden=(quat.slerp, quat.nlerp),
    allowed=("skinlab.core.quaternion.normalize",),
)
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
            return "that is nlerp (normalized linear blend); slerp weights by sin((1 - u) Ω) and sin(u Ω) / sin Ω"
        return None

    return run(
        "slerp", slerp, cases, _slerp_reference, ("q0", "q1", "u"), (long_way, lerp), verbose, same=same_rotations
    )


SLERP_MIDPOINT_TURN = 300.0
"""The prediction ``slerp_midpoint``: the second key turns by this many degrees about y (the first is the identity)."""


def _slerp_midpoint_reference():
    """The signed angle in degrees about +y, in ``(-180, 180]``, of the slerp halfway between the two keys."""
    q1 = quat.from_axis_angle((0, 1, 0), math.radians(SLERP_MIDPOINT_TURN))
    middle = _slerp_reference(quat.identity(), q1, 0.5)
    return math.degrees(2.0 * math.atan2(middle[2], middle[0]))


@exercise(
    "slerp_midpoint",
    "06",
    "predict the slerp halfway between the identity and a 300° turn",
    _slerp_midpoint_reference,
    kind="predict",
)
def check_slerp_midpoint(slerp_midpoint, verbose: bool = True) -> bool:
    """Check the prediction ``slerp_midpoint``: the turn about +y, in degrees, halfway between two keys.

    The keys are the identity and a turn of :data:`SLERP_MIDPOINT_TURN` (300°) about y; the
    interpolation is the shorter-arc slerp of Exercise 6.2. Counter-clockwise about +y is
    positive; any angle equal modulo 360° (-30 or 330) within half a degree is right.

    Parameters
    ----------
    slerp_midpoint : float
        Your prediction in degrees, or ``...`` while you think.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool

    Raises
    ------
    TypeError
        ``slerp_midpoint`` is not a number.
    """

    def verdict(degrees):
        hints = (
            "that is halfway along the long way round; slerp first negates q1 when q0 · q1 < 0: which turn is "
            "the same rotation as 300°, and shorter?"
            if same_angle(degrees, SLERP_MIDPOINT_TURN / 2)
            else None,
            "right size, wrong direction: the shorter way to 300° turns clockwise"
            if same_angle(degrees, 30.0)
            else None,
            "a turn of 300° and a turn of 300° - 360° are the same rotation; slerp takes the shorter arc",
        )
        return same_angle(degrees, _slerp_midpoint_reference()), hints

    return check_predicted("slerp_midpoint", slerp_midpoint, verdict, verbose)
