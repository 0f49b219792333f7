"""The humanoid's example clips: a walk cycle and a wave (for :func:`skinlab.models.humanoid`).

Both are built from a skeleton's own rest rotations: every key rotation is
``rest_rotation * offset``, where the offset turns a bone towards a world direction (the
humanoid's up, left and forward from its rest pose) or by a world-space rotation at its head.
They need the humanoid's bone names, which is why they live with the models and not in
:mod:`skinlab.core.animation` (whose :func:`~skinlab.core.animation.helix_twist` works on any
chain).
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_instance, check_int, check_real

__all__ = ["walk_cycle", "wave", "HUMANOID_LIMBS", "HUMANOID_FEET"]


class _KeyRotations:
    """Builds key rotations as ``rest_rotation * offset`` from world-space intentions.

    For each bone, ``extra`` is a rotation in the rest pose's world frame applied at the bone's
    head on top of whatever its parent did; ``aims`` gives a world direction the bone should
    point in (reached by the shortest turn, without twisting). Bones named in neither keep
    their rest rotation relative to the parent.
    """

    def __init__(self, skeleton: Skeleton):
        self.skeleton = skeleton
        pose = skeleton.forward_kinematics()
        self.rest = skeleton.rotations
        self.orientations = pose.orientations
        self.directions = (pose.tails - pose.heads) / pose.lengths[:, None]
        self.heads = pose.heads
        self.tails = pose.tails

    def frame(self):
        """Character axes from the humanoid's rest pose: up, left (+X) and forward (+Z)."""
        i = self.skeleton.index
        up = self.tails[i("chest")] - self.heads[i("hips")]
        up /= np.linalg.norm(up)
        left = self.heads[i("thigh_l")] - self.heads[i("thigh_r")]
        left -= (left @ up) * up
        left /= np.linalg.norm(left)
        return up, left, np.cross(left, up)

    def rotations(self, extra=None, aims=None) -> np.ndarray:
        extra, aims = extra or {}, aims or {}
        names, parents = self.skeleton.names, self.skeleton.parents
        moved = np.empty((len(names), 4))
        out = np.empty((len(names), 4))
        for i, (name, p) in enumerate(zip(names, parents)):
            above = quat.identity() if p < 0 else moved[p]
            if name in aims:
                local_target = quat.rotate(aims[name], quat.conjugate(above))
                turn = quat.from_two_vectors(self.directions[i], local_target)
            else:
                turn = extra.get(name, quat.identity())
            moved[i] = quat.multiply(above, turn)
            offset = quat.multiply(quat.multiply(quat.conjugate(self.orientations[i]), turn), self.orientations[i])
            out[i] = quat.normalize(quat.multiply(self.rest[i], offset))
        return out


def _require_bones(skeleton: Skeleton, names, what: str) -> None:
    missing = [n for n in names if n not in skeleton.names]
    if missing:
        raise ValueError(f"skeleton: {what} needs the humanoid's bones (skinlab.models.humanoid); missing {missing}")


HUMANOID_LIMBS = [
    f"{part}{side}" for side in ("_l", "_r") for part in ("upper_arm", "forearm", "thigh", "shin", "foot")
]
"""The humanoid's limb bones the clips turn: per side ``upper_arm``, ``forearm``, ``thigh``, ``shin``, ``foot``."""

HUMANOID_FEET = ("toe_l", "toe_r")
"""The humanoid's bones whose tails (the toe tips) touch the ground, left first (foot contacts, foot skate)."""


def _turned(axis, angle, vector) -> np.ndarray:
    return quat.rotate(vector, quat.from_axis_angle(axis, angle))


def walk_cycle(
    skeleton: Skeleton, duration: float = 1.0, n_keys: int = 8, stride: float = math.radians(25.0)
) -> SkeletonAnimation:
    """A looping walk for the humanoid: legs alternate, arms swing against them.

    Over one cycle the left thigh swings ``stride * sin(2 pi t / duration)`` forward and the
    right thigh the opposite; each knee bends most while its leg swings forward; the feet
    pitch with the legs; each arm hangs 20 degrees out from the body and swings opposite to
    the leg on its side, with the elbow slightly bent; the hips turn with the forward leg and
    the chest against them.

    Parameters
    ----------
    skeleton : Skeleton
        A humanoid in its rest pose (:func:`skinlab.models.humanoid`): needs ``hips``,
        ``chest`` and per side ``upper_arm``, ``forearm``, ``thigh``, ``shin``, ``foot``.
        Its current rotations are the rest: every key rotation is ``rest * offset``.
    duration : float
        Seconds per cycle (two steps).
    n_keys : int
        Evenly spaced keys per cycle (>= 2); the last blends back into the first.
    stride : float
        Thigh swing amplitude in radians.

    Returns
    -------
    SkeletonAnimation
        Keys at ``k * duration / n_keys``, ``loop_gap = duration / n_keys``, so
        :attr:`~SkeletonAnimation.duration` equals ``duration``.
    """
    skeleton = check_instance(skeleton, "skeleton", Skeleton)
    _require_bones(skeleton, ["hips", "chest", *HUMANOID_LIMBS], "walk_cycle")
    duration, n_keys = check_real(duration, "duration", positive=True), check_int(n_keys, "n_keys", low=2)
    stride = check_real(stride, "stride")
    rig = _KeyRotations(skeleton)
    up, left, forward = rig.frame()
    swing_axis = -left
    i = skeleton.index
    hang = {
        side: -math.cos(math.radians(20.0)) * up + sign * math.sin(math.radians(20.0)) * left
        for side, sign in (("_l", 1), ("_r", -1))
    }
    animation = SkeletonAnimation(skeleton.names, loop_gap=duration / n_keys)
    for k in range(n_keys):
        s = 2.0 * math.pi * k / n_keys
        aims = {}
        for side, sign in (("_l", 1.0), ("_r", -1.0)):
            leg = sign * stride * math.sin(s)
            knee = math.radians(5.0) + math.radians(45.0) * ((1.0 + sign * math.cos(s)) / 2.0) ** 2
            aims[f"thigh{side}"] = _turned(swing_axis, leg, rig.directions[i(f"thigh{side}")])
            aims[f"shin{side}"] = _turned(swing_axis, leg - knee, rig.directions[i(f"shin{side}")])
            aims[f"foot{side}"] = _turned(swing_axis, 0.5 * leg, rig.directions[i(f"foot{side}")])
            arm = -0.8 * leg
            elbow = math.radians(15.0) + 0.75 * max(arm, 0.0)
            aims[f"upper_arm{side}"] = _turned(swing_axis, arm, hang[side])
            aims[f"forearm{side}"] = _turned(swing_axis, arm + elbow, hang[side])
        turn = math.radians(5.0) * math.sin(s)
        extra = {"hips": quat.from_axis_angle(up, -turn), "chest": quat.from_axis_angle(up, 2.0 * turn)}
        animation.add_key_rotations(k * duration / n_keys, rig.rotations(extra, aims))
    return animation


def wave(
    skeleton: Skeleton, duration: float = 1.0, n_keys: int = 8, amplitude: float = math.radians(25.0)
) -> SkeletonAnimation:
    """A looping wave for the humanoid: the right arm raised, the forearm waving.

    The right upper arm points out to the side and 30 degrees up; the forearm points up and
    swings side to side by ``amplitude`` about the forward axis, twice per cycle; the left
    arm hangs at the side.

    Parameters
    ----------
    skeleton : Skeleton
        A humanoid in its rest pose (:func:`skinlab.models.humanoid`); its current rotations
        are the rest (key rotation = ``rest * offset``).
    duration : float
        Seconds per cycle (two waves).
    n_keys : int
        Evenly spaced keys per cycle (>= 2).
    amplitude : float
        Side-to-side forearm angle in radians.

    Returns
    -------
    SkeletonAnimation
        ``loop_gap = duration / n_keys``, cycle length ``duration``.
    """
    skeleton = check_instance(skeleton, "skeleton", Skeleton)
    _require_bones(skeleton, ["hips", "chest", *HUMANOID_LIMBS], "wave")
    duration, n_keys = check_real(duration, "duration", positive=True), check_int(n_keys, "n_keys", low=2)
    amplitude = check_real(amplitude, "amplitude")
    rig = _KeyRotations(skeleton)
    up, left, forward = rig.frame()
    right = -left
    raised = math.cos(math.radians(30.0)) * right + math.sin(math.radians(30.0)) * up + 0.15 * forward
    vertical = up + 0.1 * right + 0.15 * forward
    hang = -math.cos(math.radians(20.0)) * up + math.sin(math.radians(20.0)) * left
    animation = SkeletonAnimation(skeleton.names, loop_gap=duration / n_keys)
    for k in range(n_keys):
        angle = amplitude * math.cos(4.0 * math.pi * k / n_keys)
        aims = {
            "upper_arm_r": raised,
            "forearm_r": _turned(forward, angle, vertical),
            "upper_arm_l": hang,
            "forearm_l": _turned(-left, math.radians(10.0), hang),
        }
        animation.add_key_rotations(k * duration / n_keys, rig.rotations(aims=aims))
    return animation
