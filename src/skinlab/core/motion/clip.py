"""A clip ready for the mixer: one loop of a motion sampled densely, with its phase and root motion.

:class:`Clip` samples an animation once, at ``rate`` frames per second over one loop
``[start, end)`` (by default the animation's own cycle; :func:`gait_span` finds whole gait
cycles between two foot contacts), in the bone order of the mixer's skeleton. The mixer then
reads it by linear interpolation between neighbouring frames (1/120 s apart, the frames
aligned to one hemisphere along time), so the curve the clip was sampled along (the
animation's own, a glTF cubic track, or ``curve="hermite"`` or ``"squad"``) is kept.

**Phase.** The loop starts where the first foot of ``feet`` comes down (phase 0) and holds
``cycles`` gait cycles (that foot's contacts in the loop). :meth:`Clip.time_at_phase` maps a
gait phase (in cycles, any real) to a time in the loop, so two clips of different lengths
are read at the same point of their step.

**Root motion.** With ``root_motion=True`` the root's trajectory is taken out
(:func:`~skinlab.core.motion.root_motion.split_root`) and kept as a velocity in the
character's heading frame and a yaw rate per frame, which the mixer blends and integrates. A
clip played in place (its root travels under a tenth of a body height in the loop) gets the
velocity its planted feet imply instead: they move backwards at the speed it walks.
"""

from __future__ import annotations

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.motion import curves, foot_skate, root_motion
from skinlab.core.motion.curves import align_hemispheres
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_choice, check_instance, check_real

__all__ = ["RATE", "Clip", "gait_span", "retimed"]

RATE = 120.0
"""Frames per second a :class:`Clip` samples its animation at."""

_SEARCH = 60.0
"""Frames per second searched for footfalls."""

_IN_PLACE = 0.1
"""A loop whose root travels less than this many body heights is played in place."""


def retimed(animation: SkeletonAnimation, factor: float) -> SkeletonAnimation:
    """The same keys played ``factor`` times faster (key times and loop gap divided by it).

    Parameters
    ----------
    animation : SkeletonAnimation
        Keyed together (key poses, a BVH clip).
    factor : float
        > 0; 1.3 is a walk 30 % faster with the same stride.

    Returns
    -------
    SkeletonAnimation
    """
    check_instance(animation, "animation", SkeletonAnimation)
    factor = check_real(factor, "factor", positive=True)
    return SkeletonAnimation(
        animation.names,
        loop_gap=animation.loop_gap / factor,
        times=animation.times / factor,
        rotations=animation.rotations,
        translated=animation.translated,
        translations=animation.translations,
        frame_time=None if animation.frame_time is None else animation.frame_time / factor,
        interpolation=animation.interpolation,
    )


def _posed(skeleton: Skeleton, animation: SkeletonAnimation, loop: bool):
    def pose_at(posed, t):
        animation.apply(posed, t, loop=loop)

    return pose_at


def gait_span(animation: SkeletonAnimation, skeleton: Skeleton, foot: str, rate: float = _SEARCH) -> tuple:
    """Whole gait cycles of a captured motion: from the first to the last time ``foot`` comes down.

    Parameters
    ----------
    animation : SkeletonAnimation
        A motion of ``skeleton``'s bones, played clamped (a capture, not a loop).
    skeleton : Skeleton
        Posed by the animation (copied).
    foot : str
        The foot bone whose contacts delimit the cycles.
    rate : float
        Frames per second searched.

    Returns
    -------
    tuple
        ``(start, end, cycles)``: seconds, and the gait cycles between them, for
        :class:`Clip`'s ``span``.

    Raises
    ------
    ValueError
        The foot comes down fewer than twice.
    """
    posed = skeleton.copy()
    start, end = animation.times[0], animation.times[-1]
    times = np.arange(start, end, 1.0 / check_real(rate, "rate", positive=True))
    points = foot_skate.foot_points(posed, [foot], _posed(posed, animation, loop=False), times)
    starts = foot_skate.footfalls(points, times, foot_skate.body_height(skeleton))[0]
    if len(starts) < 2:
        raise ValueError(f"foot: {foot!r} comes down {len(starts)} times in the animation; a gait cycle needs 2")
    return float(starts[0]), float(starts[-1]), len(starts) - 1


class Clip:
    """One loop of an animation, sampled for the mixer.

    Parameters
    ----------
    animation : SkeletonAnimation
        Bones named as (some of) ``skeleton``'s; the others keep ``skeleton``'s rotations.
    skeleton : Skeleton
        The mixer's skeleton, in the pose unmapped bones keep.
    feet : sequence of str, optional
        Foot bones; the first sets phase 0 and the cycle count. Without feet the loop is
        one cycle starting at ``start``.
    span : tuple, optional
        ``(start, end, cycles)``: seconds of the loop and the gait cycles it holds
        (:func:`gait_span`); default the animation's cycle ``[times[0], times[0] +
        duration)``, started where the first foot first comes down.
    rate : float
        Frames per second.
    root_motion : bool
        Take the root's trajectory out (module documentation).
    curve : {"slerp", "nlerp", "hermite", "squad"}, optional
        The rotation curve between the animation's keys (:data:`~skinlab.core.motion.curves.CURVES`);
        default the animation's own. ``"squad"`` needs keys shared by every track (key poses).
    """

    def __init__(
        self, animation, skeleton, feet=(), span=None, rate: float = RATE, root_motion: bool = False, curve=None
    ):
        check_instance(animation, "animation", SkeletonAnimation)
        check_instance(skeleton, "skeleton", Skeleton)
        self.curve = None if curve is None else check_choice(curve, "curve", curves.CURVES)
        if self.curve == "hermite":
            animation = curves.hermite(animation)
        self.rate = check_real(rate, "rate", positive=True)
        self.feet = tuple(feet)
        self.height = foot_skate.body_height(skeleton)
        looped = span is None
        start, end = (animation.times[0], animation.times[0] + animation.duration) if looped else span[:2]
        n = max(int(round((end - start) * self.rate)), 2)
        self.duration = n / self.rate
        self.cycles, offset = self._contacts(animation, skeleton, start, n) if looped else (int(span[2]), 0.0)
        times = start + offset + np.arange(n + 1) / self.rate
        self.root = skeleton.parents.index(-1)
        self.rotations, self.heads = self._frames(animation, skeleton, times, looped)
        points = self._foot_points(skeleton) if self.feet else np.zeros((len(times), 0, 3))
        self.stance = foot_skate.stance(points, times, self.height) if self.feet else np.zeros((len(times), 0), bool)
        self.velocity = self.yaw_rate = None
        if root_motion:
            self._take_root_motion(points)

    def _contacts(self, animation, skeleton, start, n):
        """Gait cycles in a looping clip (the first foot's footfalls) and where the first is."""
        if not self.feet:
            return 1, 0.0
        times = start + np.arange(0.0, n / self.rate, 1.0 / _SEARCH)
        posed = skeleton.copy()
        points = foot_skate.foot_points(posed, self.feet[:1], _posed(posed, animation, True), times)
        starts = foot_skate.footfalls(points, times, self.height)[0]
        if not len(starts):
            raise ValueError(f"feet: {self.feet[0]!r} never comes down in the clip")
        return len(starts), float(starts[0] - start)

    def _frames(self, animation, skeleton, times, looped):
        order = [skeleton.index(name) for name in animation.names]
        rotations = np.tile(skeleton.rotations, (len(times), 1, 1))
        rotations[:, order] = self._rotations(animation, times, looped)
        heads = np.tile(skeleton.root_position, (len(times), 1))
        root_name = skeleton.names[self.root]
        if root_name in animation.translated:
            slot = animation.translated.index(root_name)
            heads = animation.sample_translations(times, loop=looped)[:, slot]
        if looped:  # the last frame is the first again: a seamless loop
            rotations[-1], heads[-1] = rotations[0], heads[0]
        return align_hemispheres(rotations), heads

    def _rotations(self, animation, times, looped) -> np.ndarray:
        """The animation's rotations at ``times`` along the clip's curve."""
        if self.curve in ("slerp", "nlerp"):
            return animation.sample(times, loop=looped, interpolation=self.curve)
        if self.curve != "squad":
            return animation.sample(times, loop=looped)
        if not animation.keyed_together:
            raise ValueError("curve: 'squad' needs an animation whose tracks share their key times")
        keys, q = animation.times, animation.rotations
        if looped:  # the loop closes on the first key again
            times = keys[0] + np.mod(times - keys[0], animation.duration)
            if animation.loop_gap > 0:
                keys, q = np.append(keys, keys[-1] + animation.loop_gap), np.concatenate([q, q[:1]])
        return curves.sample_squad(keys, q, times)

    def _foot_points(self, skeleton: Skeleton) -> np.ndarray:
        """The feet's world positions in every frame, shape (n + 1, n_feet, 3)."""
        posed = skeleton.copy()

        def pose_at(s, i):
            s.set_rotations(self.rotations[int(i)])
            s.root_position = self.heads[int(i)]

        return foot_skate.foot_points(posed, self.feet, pose_at, np.arange(len(self.heads)))

    def _take_root_motion(self, points: np.ndarray) -> None:
        travel = np.linalg.norm((self.heads[-1] - self.heads[0])[[0, 2]])
        rotations, heads, positions, headings = root_motion.split_root(self.rotations[:, self.root], self.heads)
        if travel < _IN_PLACE * self.height:
            velocity = self._contact_velocity(points)
            yaw_rate = np.zeros(len(heads))
        else:
            self.rotations[:, self.root], self.heads = align_hemispheres(rotations), heads
            turn = root_motion.yaw_rotation(-headings[:-1])
            velocity = quat.rotate(np.diff(positions, axis=0) * self.rate, turn)
            velocity, yaw_rate = np.vstack([velocity, velocity[-1:]]), np.append(np.diff(headings), 0.0) * self.rate
        self.velocity, self.yaw_rate = velocity, yaw_rate

    def _contact_velocity(self, points: np.ndarray) -> np.ndarray:
        """The ground velocity an in-place loop implies, per frame (n + 1, 3): minus the mean
        velocity of its standing feet, interpolated over the frames where none stands."""
        both = (self.stance[1:] & self.stance[:-1]).astype(float)
        moving = np.diff(points, axis=0) * self.rate * [1.0, 0.0, 1.0]
        count = both.sum(axis=1)
        if not count.any():
            return np.zeros((len(points), 3))
        known = np.flatnonzero(count)
        mean = -np.einsum("nf,nfi->ni", both[known], moving[known]) / count[known, None]
        frames = np.arange(len(points))
        period = len(points) - 1
        return np.stack([np.interp(frames, known, mean[:, c], period=period) for c in range(3)], axis=1)

    # ------------------------------------------------------------------ reading
    def time_at_phase(self, phase) -> np.ndarray:
        """Seconds into the loop at gait ``phase`` (cycles since phase 0, any real)."""
        if np.ndim(phase) == 0:
            return (float(phase) / self.cycles) % 1.0 * self.duration
        return np.mod(np.asarray(phase, dtype=float) / self.cycles, 1.0) * self.duration

    def _at(self, time):
        x = np.mod(time, self.duration) * self.rate
        i = np.minimum(np.asarray(x, dtype=int), len(self.heads) - 2)
        return i, x - i

    def pose_at(self, time: float) -> tuple:
        """Bone rotations (n_bones, 4; w-first, skeleton order, not normalized) and the root's
        head (3,; ``(0, y, 0)`` with root motion) ``time`` seconds into the loop."""
        x = (float(time) % self.duration) * self.rate
        i = min(int(x), len(self.heads) - 2)
        f = x - i
        return (1.0 - f) * self.rotations[i] + f * self.rotations[i + 1], (1.0 - f) * self.heads[i] + f * self.heads[
            i + 1
        ]

    def rotations_at(self, time: float) -> np.ndarray:
        """Bone rotations (w-first, in the skeleton's order, not normalized) ``time`` seconds into the loop."""
        return self.pose_at(time)[0]

    def motion_at(self, time):
        """Root velocity (..., 3) in the heading frame and yaw rate (...) at loop ``time`` (root motion only)."""
        i, f = self._at(time)
        f3 = np.asarray(f)[..., None]
        return (1.0 - f3) * self.velocity[i] + f3 * self.velocity[i + 1], (1.0 - f) * self.yaw_rate[i] + f * (
            self.yaw_rate[i + 1]
        )

    def stance_at(self, time) -> np.ndarray:
        """Which feet stand (float 0 or 1 per foot, shape (..., n_feet)) ``time`` seconds into the loop."""
        i, _ = self._at(np.asarray(time, dtype=float) + 0.5 / self.rate)
        return self.stance[i].astype(float)

    def additive(self, reference=None) -> Clip:
        """This clip as a difference from a reference pose: every frame ``reference^* q`` per bone.

        Parameters
        ----------
        reference : array_like, shape (n_bones, 4), optional
            Rotations per bone (skeleton order); default the clip's first frame.

        Returns
        -------
        Clip
            A copy whose rotations are deltas (identity where a bone matches the reference);
            a layer adds rotations only.
        """
        reference = self.rotations[0] if reference is None else quat.normalize(np.asarray(reference, dtype=float))
        delta = object.__new__(Clip)
        delta.__dict__.update(self.__dict__)
        delta.rotations = align_hemispheres(quat.multiply(quat.conjugate(reference)[None], self.rotations))
        return delta
