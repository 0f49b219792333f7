"""Joint limits: :class:`Hinge` for knees and elbows, :class:`Cone` for shoulders and hips.

A limit says which rotations of a bone relative to its parent are allowed. Both kinds share
one base, :class:`JointLimit`: a limit knows the allowed rotation nearest to a given one
(:meth:`JointLimit.nearest`), and from that the base gives :meth:`~JointLimit.project` and
:meth:`~JointLimit.violation` for any array-like rotation.

The solvers call the limits in their inner loops on plain w-first tuples (the helpers of
:mod:`skinlab.core._scalar`); the methods that take tuples (:meth:`JointLimit.nearest`,
:meth:`Hinge.angle_of`, :meth:`Hinge.at`) do not check their input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core._scalar import TINY, dot, norm, qaxis_angle, qconj, qmul, wrap
from skinlab.core.validation import as_float_array, check_real

__all__ = ["JointLimit", "Hinge", "Cone", "clamp_angle", "swing_twist"]


def clamp_angle(angle: float, low: float, high: float) -> float:
    """The angle of ``[low, high]`` nearest to ``angle`` on the circle (all in radians)."""
    if low <= angle <= high:
        return angle
    if abs(wrap(angle - low)) <= abs(wrap(angle - high)):
        return low
    return high


def swing_twist(d: tuple) -> tuple:
    """Split the unit quaternion ``d = swing * twist`` with ``twist`` about Y.

    Parameters
    ----------
    d : tuple of 4 floats
        Unit quaternion, w-first.

    Returns
    -------
    swing : tuple of 4 floats
        Unit quaternion, w-first, turning about an axis perpendicular to Y.
    twist : float
        The twist angle about Y in radians, in ``(-pi, pi]`` (0 when ``d`` is a half turn
        about an axis perpendicular to Y).
    """
    w, y = d[0], d[2]
    n = math.hypot(w, y)
    if n < TINY:
        return d, 0.0
    twist = (w / n, 0.0, y / n, 0.0)
    return qmul(d, qconj(twist)), wrap(2.0 * math.atan2(y, w))


def _unit_tuple(rotation, name: str) -> tuple:
    return tuple(float(x) for x in quat.normalize(rotation, name))


def _rest(rest) -> tuple:
    return _unit_tuple(as_float_array(rest, "rest", last_dim=4, ndim=1), "rest")


class JointLimit:
    """The base of the joint limits: which rotations of a bone relative to its parent are allowed.

    A subclass gives :meth:`nearest`; :meth:`project` and :meth:`violation` follow from it.
    """

    def nearest(self, q: tuple) -> tuple:
        """The allowed rotation nearest to the unit quaternion ``q`` (w-first tuples, not checked)."""
        raise NotImplementedError

    def project(self, rotation) -> np.ndarray:
        """The allowed rotation nearest to ``rotation`` (see the class for what is allowed).

        Parameters
        ----------
        rotation : array_like, shape (4,)
            A rotation relative to the parent, w-first.

        Returns
        -------
        numpy.ndarray, shape (4,)
            Unit quaternion, w-first.
        """
        return np.array(self.nearest(_unit_tuple(rotation, "rotation")))

    def violation(self, rotation) -> float:
        """Angle in radians between ``rotation`` and :meth:`project` of it (0 when allowed)."""
        p = quat.normalize(rotation, "rotation")
        return float(2.0 * math.acos(min(1.0, abs(float(np.dot(p, self.project(rotation)))))))


@dataclass(frozen=True)
class Hinge(JointLimit):
    """A joint that turns about one axis only, within an angle range: the knee or the elbow.

    The bone's rotation relative to its parent is ``rest * qAxis(angle)`` with ``angle`` in
    ``[low, high]``: ``rest`` is the rotation at angle 0 (usually the bind pose) and ``axis``
    is given in the bone's own frame (after ``rest``; ``(1, 0, 0)`` is the bone's local X).
    :meth:`project` keeps a rotation's turn about the axis, clamped to the range.

    Parameters
    ----------
    axis : array_like, shape (3,)
        Hinge axis ``(x, y, z)`` in the bone's frame; normalized here.
    low, high : float
        Angle range in radians, ``-pi <= low <= high <= pi``.
    rest : array_like, shape (4,), optional
        Rotation relative to the parent at angle 0, w-first. Default identity.
    """

    axis: tuple
    low: float
    high: float
    rest: tuple = (1.0, 0.0, 0.0, 0.0)

    def __post_init__(self):
        axis = as_float_array(self.axis, "axis", last_dim=3, ndim=1)
        length = float(np.linalg.norm(axis))
        if length < TINY:
            raise ValueError("axis: the hinge axis must not be zero")
        low = check_real(self.low, "low", low=-math.pi, high=math.pi)
        high = check_real(self.high, "high", low=-math.pi, high=math.pi)
        if low > high:
            raise ValueError(f"low: must not exceed high, got low={low:g} > high={high:g}")
        object.__setattr__(self, "axis", tuple(float(x) / length for x in axis))
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)
        object.__setattr__(self, "rest", _rest(self.rest))

    def angle(self, rotation) -> float:
        """The hinge angle of ``rotation`` (its turn about the axis, off-axis parts ignored), radians.

        In ``(-pi, pi]``, except ``-pi`` for a half turn when the range ends at ``-pi``.
        """
        return self.angle_of(_unit_tuple(rotation, "rotation"))

    def angle_of(self, q: tuple) -> float:
        """:meth:`angle` of the unit quaternion ``q`` (a w-first tuple, not checked)."""
        d = qmul(qconj(self.rest), q)
        angle = wrap(2.0 * math.atan2(dot(d[1:], self.axis), d[0]))
        if angle > self.high and angle - 2.0 * math.pi >= self.low - 1e-12:
            return angle - 2.0 * math.pi
        return angle

    def at(self, angle: float) -> tuple:
        """The rotation at hinge angle ``angle`` (radians, not clamped), a w-first tuple."""
        return qmul(self.rest, qaxis_angle(self.axis, angle))

    def nearest(self, q: tuple) -> tuple:
        """The allowed rotation nearest to the unit quaternion ``q``: its angle, clamped (w-first tuples)."""
        return self.at(clamp_angle(self.angle_of(q), self.low, self.high))


@dataclass(frozen=True)
class Cone(JointLimit):
    """A ball joint: the bone swings within a cone and twists within a range: the shoulder or hip.

    The bone's rotation relative to its parent is ``rest * swing * twist``: ``twist`` turns about
    the bone's own axis Y by an angle in ``[twist_low, twist_high]``, then ``swing`` (about an
    axis perpendicular to Y) tilts the bone by at most ``angle`` away from its rest direction.
    This is the bend-then-twist order of :func:`skinlab.core.posing.joint_rotation`.
    :meth:`project` clamps the swing to the cone and the twist to its range.

    Parameters
    ----------
    angle : float
        Half-angle of the cone in radians, in ``[0, pi]``.
    twist_low, twist_high : float
        Twist range in radians, ``-pi <= twist_low <= twist_high <= pi``.
    rest : array_like, shape (4,), optional
        Rotation relative to the parent at the cone's centre with no twist, w-first.
    """

    angle: float
    twist_low: float = -math.pi
    twist_high: float = math.pi
    rest: tuple = (1.0, 0.0, 0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "angle", check_real(self.angle, "angle", low=0.0, high=math.pi))
        low = check_real(self.twist_low, "twist_low", low=-math.pi, high=math.pi)
        high = check_real(self.twist_high, "twist_high", low=-math.pi, high=math.pi)
        if low > high:
            raise ValueError(f"twist_low: must not exceed twist_high, got {low:g} > {high:g}")
        object.__setattr__(self, "twist_low", low)
        object.__setattr__(self, "twist_high", high)
        object.__setattr__(self, "rest", _rest(self.rest))

    def swing_twist(self, rotation) -> tuple[float, float]:
        """The swing angle (in ``[0, pi]``) and the twist angle (in ``(-pi, pi]``) of ``rotation``, radians."""
        swing, twist = swing_twist(qmul(qconj(self.rest), _unit_tuple(rotation, "rotation")))
        return 2.0 * math.atan2(norm(swing[1:]), abs(swing[0])), twist

    def nearest(self, q: tuple) -> tuple:
        """The allowed rotation nearest to the unit quaternion ``q``: swing and twist clamped (w-first tuples)."""
        swing, twist = swing_twist(qmul(qconj(self.rest), q))
        if swing[0] < 0.0:
            swing = (-swing[0], -swing[1], -swing[2], -swing[3])
        sin_half = norm(swing[1:])
        if 2.0 * math.atan2(sin_half, swing[0]) > self.angle:
            s = math.sin(0.5 * self.angle) / sin_half
            swing = (math.cos(0.5 * self.angle), s * swing[1], s * swing[2], s * swing[3])
        twist = clamp_angle(twist, self.twist_low, self.twist_high)
        return qmul(self.rest, qmul(swing, qaxis_angle((0.0, 1.0, 0.0), twist)))
