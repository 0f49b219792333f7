"""Posing helpers: joint rotations composed from bend and twist angles.

Pure quaternion arithmetic on w-first Hamilton quaternions ``(s, x, y, z)``; no widgets, no
OpenGL. The pose sliders (:mod:`skinlab.ui.controls`), the figures and the exercises all
compose a joint's rotation with :func:`joint_rotation`.
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core import quaternion as quat

__all__ = ["joint_rotation", "bend_twist"]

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
