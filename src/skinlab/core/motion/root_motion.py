"""Root motion: a clip's travel over the ground taken out (an in-place clip plus a trajectory) and put back.

The **trajectory** of a clip is its root bone's head projected on the ground, ``(x, 0, z)``,
and its heading, the yaw ``psi`` of the root's rotation: the angle of its twist about the up
axis +Y (``2 atan2(q_y, q_w)``, unwrapped over time). The **in-place** clip keeps everything
else: the root's rotation ``yaw(psi)^* q`` and its head ``(0, y, 0)``. :func:`restore` puts
them together again exactly (``q = yaw(psi) q_in_place``, head = trajectory + height), so a
mixer can blend in-place clips and move the character by its own, integrated trajectory:
a looping clip then walks on instead of jumping back at every loop.

The root must be a root bone whose translation track is its head in world space (a BVH
clip's hips, a retargeted clip's root).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.validation import as_float_array, check_instance

__all__ = ["UP", "Trajectory", "yaw", "yaw_rotation", "split_root", "join_root", "extract", "restore"]

UP = np.array([0.0, 1.0, 0.0])
"""The up axis about which the heading turns."""


@dataclass(frozen=True)
class Trajectory:
    """Where a clip's root goes over the ground.

    Attributes
    ----------
    times : numpy.ndarray, shape (k,)
        Seconds.
    positions : numpy.ndarray, shape (k, 3)
        The root's head on the ground, ``(x, 0, z)``.
    headings : numpy.ndarray, shape (k,)
        Yaw about +Y in radians, unwrapped.
    """

    times: np.ndarray
    positions: np.ndarray
    headings: np.ndarray


def yaw(q) -> np.ndarray:
    """The heading of rotations ``q`` (w-first, shape (..., 4)): their twist about +Y, radians in (-pi, pi]."""
    q = np.asarray(q, dtype=float)
    angle = 2.0 * np.arctan2(q[..., 2], q[..., 0])
    return np.arctan2(np.sin(angle), np.cos(angle))


def yaw_rotation(angle) -> np.ndarray:
    """Quaternions turning by ``angle`` (radians, shape (...)) about +Y, shape (..., 4)."""
    half = 0.5 * np.asarray(angle, dtype=float)
    zero = np.zeros_like(half)
    return np.stack([np.cos(half), zero, np.sin(half), zero], axis=-1)


def split_root(rotations, heads):
    """Take the trajectory out of a root's rotations and heads.

    Parameters
    ----------
    rotations : array_like, shape (k, 4)
        The root's rotation per frame (w-first).
    heads : array_like, shape (k, 3)
        The root's head per frame, world space.

    Returns
    -------
    tuple
        ``(in_place_rotations (k, 4), in_place_heads (k, 3), positions (k, 3), headings (k,))``:
        ``in_place_heads`` are ``(0, y, 0)``, ``positions`` ``(x, 0, z)``, ``headings`` unwrapped.
    """
    rotations = as_float_array(rotations, "rotations", last_dim=4, ndim=2)
    heads = as_float_array(heads, "heads", last_dim=3, ndim=2)
    headings = np.unwrap(yaw(rotations))
    in_place = quat.multiply(yaw_rotation(-headings), rotations)
    positions = heads * [1.0, 0.0, 1.0]
    return in_place, heads * UP, positions, headings


def join_root(in_place_rotations, in_place_heads, positions, headings):
    """Put a trajectory back onto in-place root rotations and heads (inverse of :func:`split_root`).

    Parameters
    ----------
    in_place_rotations : array_like, shape (k, 4)
    in_place_heads : array_like, shape (k, 3)
    positions : array_like, shape (k, 3)
    headings : array_like, shape (k,)

    Returns
    -------
    tuple
        ``(rotations (k, 4), heads (k, 3))``: ``yaw(psi) q`` and ``positions + yaw(psi) head``.
    """
    turn = yaw_rotation(headings)
    rotations = quat.multiply(turn, as_float_array(in_place_rotations, "in_place_rotations", last_dim=4))
    heads = as_float_array(positions, "positions", last_dim=3) + quat.rotate(in_place_heads, turn)
    return rotations, heads


def _root(animation: SkeletonAnimation, root):
    root = animation.translated[0] if root is None and animation.translated else root
    if root not in animation.translated:
        raise ValueError(f"root: expected a bone with a translation track {list(animation.translated)}, got {root!r}")
    return animation.names.index(root), animation.translated.index(root)


def extract(animation: SkeletonAnimation, root=None):
    """Split a clip into an in-place clip and its root's trajectory, at the clip's key times.

    Parameters
    ----------
    animation : SkeletonAnimation
        A clip whose ``root`` has a translation track in world space.
    root : str, optional
        The root bone; default the first translated bone.

    Returns
    -------
    tuple
        ``(in_place, trajectory)``: a :class:`~skinlab.core.animation.SkeletonAnimation` keyed
        together at :attr:`~skinlab.core.animation.SkeletonAnimation.times` (loop gap, frame
        time and interpolation kept) and a :class:`Trajectory` at those times.
    """
    check_instance(animation, "animation", SkeletonAnimation)
    bone, slot = _root(animation, root)
    times = animation.times
    rotations = animation.sample(times, loop=False)
    translations = animation.sample_translations(times, loop=False)
    rotations[:, bone], translations[:, slot], positions, headings = split_root(
        rotations[:, bone], translations[:, slot]
    )
    return _rebuilt(animation, times, rotations, translations), Trajectory(times, positions, headings)


def restore(in_place: SkeletonAnimation, trajectory: Trajectory, root=None) -> SkeletonAnimation:
    """Put a :class:`Trajectory` back onto an in-place clip (inverse of :func:`extract`).

    Parameters
    ----------
    in_place : SkeletonAnimation
        Sampled at ``trajectory.times``.
    trajectory : Trajectory
    root : str, optional
        As in :func:`extract`.

    Returns
    -------
    SkeletonAnimation
        Keyed together at ``trajectory.times``.
    """
    check_instance(in_place, "in_place", SkeletonAnimation)
    check_instance(trajectory, "trajectory", Trajectory)
    bone, slot = _root(in_place, root)
    times = trajectory.times
    rotations = in_place.sample(times, loop=False)
    translations = in_place.sample_translations(times, loop=False)
    rotations[:, bone], translations[:, slot] = join_root(
        rotations[:, bone], translations[:, slot], trajectory.positions, trajectory.headings
    )
    return _rebuilt(in_place, times, rotations, translations)


def _rebuilt(animation: SkeletonAnimation, times, rotations, translations) -> SkeletonAnimation:
    return SkeletonAnimation(
        animation.names,
        loop_gap=animation.loop_gap,
        times=times,
        rotations=rotations,
        translated=animation.translated,
        translations=translations,
        frame_time=animation.frame_time,
        interpolation=animation.interpolation,
    )
