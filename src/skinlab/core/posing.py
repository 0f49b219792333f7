"""Posing helpers: joint rotations from bend and twist angles, planar chains, aiming bones.

Pure quaternion arithmetic on w-first Hamilton quaternions ``(s, x, y, z)``; no widgets, no
OpenGL. The pose sliders (:mod:`skinlab.ui.controls`), the figures and the exercises all
compose a joint's rotation with :func:`joint_rotation`; :func:`planar_chain` builds a chain
of bones in the x-y plane from relative angles, and :func:`aim_bones` poses a skeleton from
world-space directions.
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.skeleton import BONE_DIRECTION, Skeleton, check_rigid_skeleton
from skinlab.core.validation import check_instance

__all__ = ["joint_rotation", "bend_twist", "planar_chain", "aim_bones"]

_X = np.array([1.0, 0.0, 0.0])
_Y = np.array([0.0, 1.0, 0.0])
_Z = np.array([0.0, 0.0, 1.0])


def bend_twist(bend_x: float, bend_z: float, twist: float) -> tuple[np.ndarray, np.ndarray]:
    """The bend and the twist quaternions that :func:`joint_rotation` composes.

    Parameters
    ----------
    bend_x, bend_z, twist : float
        Angles in degrees about the bone's own X, Z and Y (length) axes.

    Returns
    -------
    bend : numpy.ndarray, shape (4,)
        ``qX(bend_x) * qZ(bend_z)``, unit, w-first.
    twist : numpy.ndarray, shape (4,)
        ``qY(twist)``, unit, w-first.
    """
    bend = quat.multiply(quat.from_axis_angle(_X, math.radians(bend_x)), quat.from_axis_angle(_Z, math.radians(bend_z)))
    return bend, quat.from_axis_angle(_Y, math.radians(twist))


def joint_rotation(rest, bend_x: float = 0.0, bend_z: float = 0.0, twist: float = 0.0) -> np.ndarray:
    """A joint's rotation relative to its parent from two bend angles and a twist.

    ``q = rest * bend * twist`` with ``bend = qX(bend_x) * qZ(bend_z)`` about the bone's own
    X and Z axes and ``twist = qY(twist)`` about the bone's own axis Y (its length direction).
    Applied to a vector, the twist acts first, then the bend, then the rest rotation.

    Parameters
    ----------
    rest : array_like, shape (4,)
        The bone's rest (bind pose) rotation relative to its parent, w-first ``(s, x, y, z)``.
    bend_x, bend_z, twist : float
        Angles in degrees.

    Returns
    -------
    numpy.ndarray, shape (4,)
        Unit quaternion, w-first.
    """
    bend, twist_q = bend_twist(float(bend_x), float(bend_z), float(twist))
    return quat.normalize(quat.multiply(quat.multiply(quat.normalize(rest, "rest"), bend), twist_q))


def planar_chain(angles, lengths=None, names=None, root_position=(0.0, 0.0, 0.0)) -> Skeleton:
    """A chain of bones in the x-y plane whose relative rotations are angles about z.

    Bone 0 is the root; bone ``k`` is the child of bone ``k - 1``. At rest every bone points
    along ``(0, 1, 0)``; ``angles[k]`` turns bone ``k`` counter-clockwise relative to its
    parent (for the root: relative to ``(0, 1, 0)``).

    Parameters
    ----------
    angles : array_like, shape (n,)
        Relative angles in radians.
    lengths : array_like, shape (n,), optional
        Bone lengths; default all 1.
    names : sequence of str, optional
        Bone names; default ``"root", "k0", "k1", ...`` like the thesis's figures 5 and 6.
    root_position : array_like, shape (3,)
        Head of the root bone.

    Returns
    -------
    Skeleton
    """
    angles = np.asarray(angles, dtype=np.float64).reshape(-1)
    if angles.size == 0 or not np.all(np.isfinite(angles)):
        raise ValueError("angles: expected at least one finite angle")
    lengths = np.ones_like(angles) if lengths is None else np.asarray(lengths, dtype=np.float64).reshape(-1)
    if lengths.shape != angles.shape:
        raise ValueError(f"lengths: expected {angles.size} lengths (one per angle), got {lengths.size}")
    names = ["root"] + [f"k{i}" for i in range(angles.size - 1)] if names is None else list(names)
    if len(names) != angles.size:
        raise ValueError(f"names: expected {angles.size} names, got {len(names)}")
    skeleton = Skeleton(root_position)
    parent = None
    for name, angle, length in zip(names, angles, lengths):
        skeleton.add_bone(name, parent, float(length), quat.from_axis_angle((0.0, 0.0, 1.0), angle))
        parent = name
    return skeleton


def aim_bones(skeleton: Skeleton, aims=None, turns=None) -> Skeleton:
    """Pose a skeleton from world-space intentions: point bones, turn bones.

    Bones are visited parents first. A bone in ``turns`` is rotated about a world axis at its
    head (its subtree follows); then a bone in ``aims`` is turned by the shortest rotation
    that points it in the given world direction. Other bones keep their rotation relative to
    the parent, so they follow their parent.

    Parameters
    ----------
    skeleton : Skeleton
        Not modified.
    aims : dict, optional
        ``{bone: direction}``, directions as 3-vectors in world space (any length).
    turns : dict, optional
        ``{bone: (axis, degrees)}``, world axis and angle.

    Returns
    -------
    Skeleton
        A posed copy.

    Raises
    ------
    ValueError
        An unknown bone, or an affine skeleton (linear maps: a bone's direction is not its
        orientation's there).
    """
    check_instance(skeleton, "skeleton", Skeleton)
    check_rigid_skeleton(skeleton, "aim_bones points bones by their rigid orientations")
    aims, turns = dict(aims or {}), dict(turns or {})
    unknown = sorted(name for name in set(aims) | set(turns) if name not in skeleton.names)
    if unknown:
        raise ValueError(f"aims, turns: no bones called {unknown}")
    posed = skeleton.copy()
    for index, name in enumerate(posed.names):
        if name not in aims and name not in turns:
            continue
        pose = posed.forward_kinematics()
        orientation = pose.orientations[index]
        if name in turns:
            axis, degrees = turns[name]
            orientation = quat.multiply(quat.from_axis_angle(axis, math.radians(degrees)), orientation)
        if name in aims:
            current = quat.rotate(BONE_DIRECTION, orientation)
            orientation = quat.multiply(quat.from_two_vectors(current, aims[name]), orientation)
        parent = posed.parents[index]
        above = quat.identity() if parent < 0 else pose.orientations[parent]
        posed.set_rotation(name, quat.normalize(quat.multiply(quat.conjugate(above), orientation)))
    return posed
