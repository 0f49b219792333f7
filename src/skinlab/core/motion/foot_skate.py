"""Foot contacts and foot skate: how far a planted foot slides, per step, in body heights.

A foot point (the tail of a foot bone: the ball of the foot) is **planted** in a frame when it
is within ``threshold`` body heights of the lowest that foot gets over the frames measured
(the ground; Y is up). A **step** is one run of planted frames. The **foot skate** of a motion
is the horizontal (X, Z) distance the planted feet travel while planted, summed over the
steps and divided by their number and by the body height: 0 for feet that stay put, about
one stride for a walk played in place. The contacts found in a clip give its phase:
:func:`contact_starts` are the times each foot comes down.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import as_float_array, check_instance, check_real

__all__ = [
    "CONTACT_THRESHOLD",
    "FOOTFALL_THRESHOLD",
    "STILL",
    "MIN_FRAMES",
    "Skate",
    "body_height",
    "foot_points",
    "planted",
    "contact_starts",
    "stance",
    "footfalls",
    "foot_skate",
]

CONTACT_THRESHOLD = 0.01
"""A foot within this many body heights of its lowest is planted (for the skate measure)."""

FOOTFALL_THRESHOLD = 0.02
"""The looser height :func:`footfalls` takes, beside its test that the foot is not swinging forward."""

STILL = 0.5
"""A foot coming down moves forward (+Z) slower than this many body heights per second."""

MIN_FRAMES = 3
"""Shorter runs of frames are noise: a shorter lift between two plants is filled, a shorter plant dropped."""


def body_height(skeleton: Skeleton) -> float:
    """Height of ``skeleton``'s current pose: the highest head or tail above the lowest (Y up)."""
    pose = check_instance(skeleton, "skeleton", Skeleton).forward_kinematics()
    heights = np.concatenate([pose.heads[:, 1], pose.tails[:, 1]])
    return float(heights.max() - heights.min())


def foot_points(skeleton: Skeleton, feet, pose_at: Callable, times) -> np.ndarray:
    """World positions of the tails of the ``feet`` bones at each of ``times``.

    Parameters
    ----------
    skeleton : Skeleton
        Posed by ``pose_at`` (its rotations and translations are overwritten).
    feet : sequence of str
        Foot bone names.
    pose_at : callable
        ``pose_at(skeleton, t)`` poses the skeleton at time ``t`` (e.g. ``Mixer.apply``, or an
        animation's ``apply``).
    times : array_like, shape (n,)
        Seconds.

    Returns
    -------
    numpy.ndarray, shape (n, len(feet), 3)
    """
    check_instance(skeleton, "skeleton", Skeleton)
    index = [skeleton.index(name) for name in feet]
    times = as_float_array(times, "times", ndim=1)
    points = np.empty((len(times), len(index), 3))
    for k, t in enumerate(times):
        pose_at(skeleton, float(t))
        points[k] = skeleton.forward_kinematics().tails[index]
    return points


def _runs(flags: np.ndarray, value: bool, shorter_than: int) -> np.ndarray:
    """``flags`` (n,) with inner runs of ``value`` shorter than ``shorter_than`` frames flipped."""
    out = flags.copy()
    edges = np.flatnonzero(np.diff(flags.astype(int))) + 1
    bounds = np.concatenate([[0], edges, [len(flags)]])
    for a, b in zip(bounds[:-1], bounds[1:]):
        if flags[a] == value and b - a < shorter_than and (value or (a > 0 and b < len(flags))):
            out[a:b] = not value
    return out


def planted(points, height: float, threshold: float = CONTACT_THRESHOLD) -> np.ndarray:
    """Which feet are planted in which frames.

    Parameters
    ----------
    points : array_like, shape (n, n_feet, 3)
        :func:`foot_points`.
    height : float
        Body height (:func:`body_height`), in the points' units.
    threshold : float
        In body heights above each foot's lowest point.

    Returns
    -------
    numpy.ndarray of bool, shape (n, n_feet)
        Lifts between two plants of fewer than :data:`MIN_FRAMES` frames are filled, then
        plants of fewer frames dropped.
    """
    points = as_float_array(points, "points", last_dim=3, ndim=3)
    height = check_real(height, "height", positive=True)
    y = points[..., 1]
    low = y <= y.min(axis=0) + check_real(threshold, "threshold", positive=True) * height
    for foot in range(low.shape[1]):
        low[:, foot] = _runs(_runs(low[:, foot], False, MIN_FRAMES), True, MIN_FRAMES)
    return low


def contact_starts(down, times) -> list:
    """Times at which each foot comes down (the first frame of each of its steps).

    Parameters
    ----------
    down : array_like of bool, shape (n, n_feet)
        :func:`planted`.
    times : array_like, shape (n,)

    Returns
    -------
    list of numpy.ndarray
        One array of times per foot; a step already under way at the first frame is left out.
    """
    down = np.asarray(down, dtype=bool)
    times = as_float_array(times, "times", ndim=1)
    starts = []
    for foot in range(down.shape[1]):
        rising = np.nonzero(down[1:, foot] & ~down[:-1, foot])[0] + 1
        starts.append(times[rising])
    return starts


def stance(points, times, height: float, threshold: float = FOOTFALL_THRESHOLD) -> np.ndarray:
    """Which feet stand on the ground in a clip: planted (:func:`planted`) and not swinging forward.

    A foot low in its swing is not standing: it moves forward (+Z, the character's facing)
    fast, while a standing foot stays still (a captured walk) or moves backwards (a walk
    played in place). These are the contacts found in a clip, which give its gait phase.

    Parameters
    ----------
    points : array_like, shape (n, n_feet, 3)
        :func:`foot_points` at ``times``.
    times : array_like, shape (n,)
        Seconds, increasing.
    height, threshold
        As in :func:`planted`.

    Returns
    -------
    numpy.ndarray of bool, shape (n, n_feet)
    """
    points = as_float_array(points, "points", last_dim=3, ndim=3)
    times = as_float_array(times, "times", ndim=1)
    forward = np.gradient(points[..., 2], times, axis=0) / height
    down = planted(points, height, threshold) & (forward < STILL)
    for foot in range(down.shape[1]):
        down[:, foot] = _runs(_runs(down[:, foot], False, MIN_FRAMES), True, MIN_FRAMES)
    return down


def footfalls(points, times, height: float, threshold: float = FOOTFALL_THRESHOLD) -> list:
    """When each foot comes down in a clip: :func:`contact_starts` of its :func:`stance`.

    Parameters
    ----------
    points, times, height, threshold
        As in :func:`stance`.

    Returns
    -------
    list of numpy.ndarray
        One array of times per foot.
    """
    return contact_starts(stance(points, times, height, threshold), times)


@dataclass(frozen=True)
class Skate:
    """A foot-skate measurement (:func:`foot_skate`).

    Attributes
    ----------
    per_step : float
        Mean horizontal slide of a planted foot per step, in body heights.
    steps : int
        Steps (runs of planted frames) over all feet.
    slide : float
        Total horizontal slide while planted, in the points' units.
    """

    per_step: float
    steps: int
    slide: float


def foot_skate(points, height: float, threshold: float = CONTACT_THRESHOLD, down=None) -> Skate:
    """How far the planted feet slide, per step, in body heights.

    Parameters
    ----------
    points : array_like, shape (n, n_feet, 3)
        Foot positions over time in world space (:func:`foot_points`), frames evenly spaced.
    height : float
        Body height in the points' units.
    threshold : float
        As in :func:`planted`.
    down : array_like of bool, shape (n, n_feet), optional
        Which feet should stand in which frames (a mixer's :meth:`~skinlab.core.motion.mixer.Mixer.stance`:
        the contacts of the clips it blends); default the feet found :func:`planted`. A
        blend whose feet float above the ground while they should stand is then measured
        too, rather than left out.

    Returns
    -------
    Skate
        ``per_step`` = slide while planted / steps / height (0 without steps).
    """
    points = as_float_array(points, "points", last_dim=3, ndim=3)
    down = planted(points, height, threshold) if down is None else np.asarray(down, dtype=bool)
    both = down[1:] & down[:-1]
    moved = np.linalg.norm(np.diff(points[..., [0, 2]], axis=0), axis=-1)
    slide = float(np.sum(moved[both]))
    steps = int(np.sum(down[0]) + np.sum(down[1:] & ~down[:-1]))
    return Skate(slide / steps / height if steps else 0.0, steps, slide)
