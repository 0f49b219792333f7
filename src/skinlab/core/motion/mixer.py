"""The mixer: several clips at once, with weights, cross-fades, additive layers, masks, phase sync and root motion.

A :class:`Mixer` plays :class:`~skinlab.core.motion.clip.Clip` s on one skeleton and is read at
any time ``t`` (seconds from 0), like three.js's ``AnimationMixer`` but without state
between calls:

* **Base clips** (:meth:`Mixer.add`) each have a weight that is constant or moves along a
  cross-fade (:meth:`Mixer.crossfade`: from the weights at ``start`` to the new clip alone at
  ``start + duration``, by :func:`crossfade_weight`, a smoothstep with zero slope at both
  ends). Each bone's rotation is the weighted average of the clips' rotations for that bone,
  by Markley's eigenvector method (:mod:`~skinlab.core.motion.averaging`, solved by power
  iteration), the weights multiplied by each clip's bone ``mask`` and normalized per bone (a
  bone no clip covers keeps the skeleton's rotation).
* **Phase synchronisation** (``phase_sync=True``): the clips are read at one gait phase
  ``Phi(t) = integral of sum_i w_i(t) c_i / D_i`` (cycles; clip ``i`` holds ``c_i`` cycles in
  ``D_i`` seconds), each at :meth:`~skinlab.core.motion.clip.Clip.time_at_phase`: a walk and a
  run of different lengths put the same foot down together, and the blend's cadence moves
  from one to the other. Without it every clip plays on its own clock (``t`` into its loop).
* **Additive layers** (:meth:`Mixer.add_layer`): a clip as its difference from a reference
  pose (:meth:`~skinlab.core.motion.clip.Clip.additive`), added on top per bone:
  ``q = q_base slerp(1, delta, weight * mask)``, on the layer's own clock.
* **Root motion** (``root_motion=True``, clips made with ``root_motion=True``): the in-place
  clips are blended and the character moves by the blended root velocity and yaw rate
  integrated over time (each clip's velocity scaled by how fast phase sync plays it), so a
  blended, looping walk travels without jumping back at each loop.

:meth:`Mixer.bake` samples the mix into a :class:`~skinlab.core.animation.SkeletonAnimation`,
which ``skinlab.save`` writes as glTF or BVH.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.motion import root_motion
from skinlab.core.motion.averaging import POWER_STEPS, power_average
from skinlab.core.motion.clip import Clip
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_instance, check_real

__all__ = ["Mixer", "crossfade_weight", "bone_mask"]

_GRID = 240.0
"""Steps per second of the integrated phase and trajectory."""


def crossfade_weight(t, start: float, duration: float) -> np.ndarray:
    """Weight of the clip faded in: 0 before ``start``, 1 after ``start + duration``, smoothstep between.

    Parameters
    ----------
    t : float or array_like
        Seconds.
    start : float
        When the fade begins.
    duration : float
        Seconds (> 0) the fade takes.

    Returns
    -------
    numpy.ndarray, shape of ``t``
        ``3u^2 - 2u^3`` with ``u = clip((t - start) / duration, 0, 1)``; the clip faded out
        has one minus it.
    """
    u = np.clip((np.asarray(t, dtype=float) - start) / duration, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def bone_mask(skeleton: Skeleton, bone: str) -> np.ndarray:
    """1 for ``bone`` and every bone below it, 0 elsewhere: shape (n_bones,), ``skeleton``'s order."""
    mask = np.zeros(check_instance(skeleton, "skeleton", Skeleton).n_bones)
    mask[[skeleton.index(name) for name in skeleton.subtree(bone)]] = 1.0
    return mask


@dataclass
class _Entry:
    clip: Clip
    mask: np.ndarray
    knots: list = field(default_factory=list)  # (time, weight): constant before the first, after the last

    def weight(self, t):
        if len(self.knots) == 1:
            return np.full(np.shape(t), self.knots[0][1])
        if np.ndim(t) == 0:  # one time, as the mixer samples: plain floats
            out = self.knots[0][1]
            for (t0, w0), (t1, w1) in zip(self.knots[:-1], self.knots[1:]):
                if t >= t0:
                    u = min((t - t0) / (t1 - t0), 1.0)
                    out = w0 + (w1 - w0) * u * u * (3.0 - 2.0 * u)
            return out
        out = np.full(np.shape(t), self.knots[0][1], dtype=float)
        for (t0, w0), (t1, w1) in zip(self.knots[:-1], self.knots[1:]):
            inside = np.asarray(t) >= t0
            out = np.where(inside, w0 + (w1 - w0) * crossfade_weight(t, t0, t1 - t0), out)
        return out


class Mixer:
    """Clips blended on one skeleton (module documentation).

    Parameters
    ----------
    skeleton : Skeleton
        The character; clips are made for its bones and it keeps the pose of bones no clip covers.
    phase_sync : bool
        Read base clips at one gait phase (True) or each on its own clock.
    root_motion : bool
        Move the character by the clips' blended trajectories (their clips need root motion).
    """

    def __init__(self, skeleton: Skeleton, phase_sync: bool = True, root_motion: bool = False):
        self.skeleton = check_instance(skeleton, "skeleton", Skeleton).copy()
        self._phase_sync, self._root_motion = bool(phase_sync), bool(root_motion)
        self.clips: dict[str, _Entry] = {}
        self.layers: dict[str, _Entry] = {}
        self._rest = self.skeleton.rotations
        self._grid = None

    @property
    def phase_sync(self) -> bool:
        """Whether base clips are read at one gait phase (settable)."""
        return self._phase_sync

    @phase_sync.setter
    def phase_sync(self, value: bool) -> None:
        self._phase_sync, self._grid = bool(value), None

    @property
    def root_motion(self) -> bool:
        """Whether the character moves by the clips' blended trajectories (settable)."""
        return self._root_motion

    @root_motion.setter
    def root_motion(self, value: bool) -> None:
        if value and any(entry.clip.velocity is None for entry in self.clips.values()):
            raise ValueError(
                "root_motion: every base clip needs root motion; make them with Clip(..., root_motion=True)"
            )
        self._root_motion, self._grid = bool(value), None

    def _mask(self, mask) -> np.ndarray:
        if mask is None:
            return np.ones(self.skeleton.n_bones)
        mask = np.asarray(mask, dtype=float)
        if mask.shape != (self.skeleton.n_bones,):
            raise ValueError(f"mask: expected one weight per bone, shape ({self.skeleton.n_bones},), got {mask.shape}")
        return mask

    def add(self, name: str, clip: Clip, weight: float = 1.0, mask=None) -> None:
        """Play ``clip`` as a base clip called ``name`` with a constant ``weight`` (>= 0) and bone ``mask``."""
        check_instance(clip, "clip", Clip)
        if self.root_motion and clip.velocity is None:
            raise ValueError(f"clip: {name!r} has no root motion; make it with Clip(..., root_motion=True)")
        self.clips[name] = _Entry(clip, self._mask(mask), [(0.0, check_real(weight, "weight", low=0.0))])
        self._grid = None

    def add_layer(self, name: str, clip: Clip, reference=None, weight: float = 1.0, mask=None) -> None:
        """Add ``clip`` on top as an additive layer: its difference from ``reference`` (:meth:`Clip.additive`)."""
        check_instance(clip, "clip", Clip)
        self.layers[name] = _Entry(clip.additive(reference), self._mask(mask), [(0.0, check_real(weight, "weight"))])

    def set_weight(self, name: str, weight: float) -> None:
        """Give base clip or layer ``name`` a constant ``weight`` from now on (drops its cross-fades)."""
        entry = self.clips.get(name) or self.layers.get(name)
        if entry is None:
            raise ValueError(f"name: no clip or layer {name!r}; they are {list(self.clips) + list(self.layers)}")
        entry.knots = [(0.0, check_real(weight, "weight", low=0.0))]
        self._grid = None

    def crossfade(self, to: str, duration: float, start: float = 0.0) -> None:
        """Fade from the weights at ``start`` to base clip ``to`` alone over ``duration`` seconds.

        Later fades of the clips are replaced; before ``start`` the weights are as they were.
        """
        if to not in self.clips:
            raise ValueError(f"to: no base clip {to!r}; they are {list(self.clips)}")
        duration, start = check_real(duration, "duration", positive=True), check_real(start, "start", low=0.0)
        for name, entry in self.clips.items():
            now = float(entry.weight(start))
            entry.knots = [k for k in entry.knots if k[0] < start] + [
                (start, now),
                (start + duration, float(name == to)),
            ]
        self._grid = None

    # ----------------------------------------------------------------- reading
    def weights(self, t) -> np.ndarray:
        """Base clips' weights at ``t``, normalized to sum 1 (shape (m,) or (m, n) for n times)."""
        w = np.array([entry.weight(t) for entry in self.clips.values()], dtype=float)
        total = w.sum(axis=0)
        return w / (total if np.ndim(total) == 0 and total > 0 else np.where(total > 0, total, 1.0))

    def _clip_times(self, t, phase):
        entries = list(self.clips.values())
        if self.phase_sync:
            return [e.clip.time_at_phase(phase) for e in entries]
        return [np.mod(t, e.clip.duration) for e in entries]

    def _build_grid(self, until: float) -> None:
        g = np.arange(0.0, until + 2.0 / _GRID, 1.0 / _GRID)
        w = self.weights(g)
        entries = list(self.clips.values())
        rate = sum(wi * e.clip.cycles / e.clip.duration for wi, e in zip(w, entries))
        phase = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) / _GRID)])
        grid = {"t": g, "phase": phase}
        if self.root_motion:
            velocity, yaw_rate = np.zeros((len(g), 3)), np.zeros(len(g))
            for wi, e, tau in zip(w, entries, self._clip_times(g, phase)):
                speed = e.clip.duration / e.clip.cycles * rate if self.phase_sync else 1.0
                v, y = e.clip.motion_at(tau)
                velocity += (wi * speed)[:, None] * v
                yaw_rate += wi * speed * y
            heading = np.concatenate([[0.0], np.cumsum(0.5 * (yaw_rate[1:] + yaw_rate[:-1]) / _GRID)])
            step = quat.rotate(velocity, root_motion.yaw_rotation(heading)) / _GRID
            grid["heading"] = heading
            grid["position"] = np.concatenate([[np.zeros(3)], np.cumsum(0.5 * (step[1:] + step[:-1]), axis=0)])
        self._grid = grid

    def _on_grid(self, key: str, t: float):
        if self._grid is None or t > self._grid["t"][-1]:
            self._build_grid(max(2.0 * t, 4.0))
        grid = self._grid
        x = max(t, 0.0) * _GRID
        i = min(int(x), len(grid["t"]) - 2)
        f = x - i
        return (1.0 - f) * grid[key][i] + f * grid[key][i + 1]

    def phase(self, t: float) -> float:
        """Gait cycles played from 0 to ``t`` (the integral of the blended cadence; with phase
        sync, the phase every base clip is read at)."""
        return float(self._on_grid("phase", float(t)))

    def stance(self, t) -> np.ndarray:
        """Which feet should stand at times ``t`` (shape (n,)): the clips' own contacts, weighted, over one half.

        Returns
        -------
        numpy.ndarray of bool, shape (n, n_feet)
            For :func:`~skinlab.core.motion.foot_skate.foot_skate`'s ``down``; every base
            clip needs the same feet.
        """
        t = np.asarray(t, dtype=float)
        w = self.weights(t)
        phase = np.array([self._on_grid("phase", float(x)) for x in t]) if self.phase_sync else None
        entries = list(self.clips.values())
        vote = sum(wi[:, None] * e.clip.stance_at(tau) for wi, e, tau in zip(w, entries, self._clip_times(t, phase)))
        return vote > 0.5

    def sample(self, t: float):
        """The mixed pose at ``t`` seconds.

        Returns
        -------
        tuple
            ``(rotations, head)``: rotations (n_bones, 4), w-first unit quaternions in the
            skeleton's order, relative to the parents; the root's head (3,) in world space.
        """
        t = float(t)
        if not self.clips:
            raise ValueError("mixer: add a clip first")
        w = self.weights(t)
        phase = self._on_grid("phase", t) if self.phase_sync else None
        entries = list(self.clips.values())
        taus = self._clip_times(t, phase)
        poses = [e.clip.pose_at(tau) for e, tau in zip(entries, taus)]
        q = np.stack([p[0] for p in poses])
        weights = w[:, None] * np.stack([e.mask for e in entries])
        total = weights.sum(axis=0)
        uncovered = total <= 0
        if uncovered.any():  # bones no clip covers keep the skeleton's rotation
            q = np.concatenate([q, self._rest[None]])
            weights, total = np.vstack([weights, uncovered]), total + uncovered
        rotations = power_average(q, weights / total, POWER_STEPS)
        for entry in self.layers.values():
            amount = entry.weight(t) * entry.mask
            delta = entry.clip.rotations_at(np.mod(t, entry.clip.duration))
            rotations = quat.multiply(rotations, quat.slerp(quat.identity(), delta, amount))
        head = sum(wi * p[1] for wi, p in zip(w, poses))
        if self.root_motion:
            turn = root_motion.yaw_rotation(self._on_grid("heading", t))
            root = self.skeleton.parents.index(-1)
            rotations[root] = quat.multiply(turn, rotations[root])
            head = self._on_grid("position", t) + quat.rotate(head, turn)
        return rotations, head

    def apply(self, skeleton: Skeleton, t: float) -> None:
        """Pose ``skeleton`` (the mixer's bones, same order) as the mix at ``t``."""
        check_instance(skeleton, "skeleton", Skeleton)
        if skeleton.names != self.skeleton.names:
            raise ValueError("skeleton: expected the mixer's bones in its order")
        rotations, head = self.sample(t)
        skeleton.set_rotations(rotations)
        skeleton.root_position = head

    def bake(self, duration: float, rate: float = 30.0) -> SkeletonAnimation:
        """The mix from 0 to ``duration`` seconds as key poses ``1 / rate`` apart (root translated).

        Returns
        -------
        SkeletonAnimation
            The skeleton's bones keyed together, the root with a translation track,
            ``frame_time = 1 / rate``; save it with ``skinlab.save`` (glTF, BVH).
        """
        duration, rate = check_real(duration, "duration", positive=True), check_real(rate, "rate", positive=True)
        times = np.arange(int(np.floor(duration * rate)) + 1) / rate
        poses = [self.sample(t) for t in times]
        return SkeletonAnimation(
            self.skeleton.names,
            times=times,
            rotations=np.stack([p[0] for p in poses]),
            translated=[self.skeleton.names[self.skeleton.parents.index(-1)]],
            translations=np.stack([p[1] for p in poses])[:, None],
            frame_time=1.0 / rate,
        )
