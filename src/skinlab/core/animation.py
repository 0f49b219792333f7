"""Keyframe animation of skeletons (thesis sections 3.1 and 4.1).

A :class:`SkeletonAnimation` is kept apart from any skeleton, as in the thesis, so that several
skeletons with the same bone names can share one animation, each at its own phase. It holds one
:class:`~skinlab.core.tracks.Track` per bone with the bone's relative rotations (w-first unit
quaternions ``(s, x, y, z)``, the same numbers as :attr:`skinlab.Skeleton.rotations`) at its key
times. Bone lengths and the hierarchy never change during an animation. Between keys every
bone's rotation is interpolated on its own (slerp by default).

Key poses (the thesis's keys, :meth:`SkeletonAnimation.add_key`, BVH frames) put a key in every
track at the same time: :attr:`SkeletonAnimation.keyed_together`. An animation imported from
glTF keeps the file's timing instead: every joint's channels have their own key times and
interpolation (STEP, LINEAR, CUBICSPLINE), see :meth:`SkeletonAnimation.from_tracks`.
:attr:`SkeletonAnimation.times` is then every track's key times merged.

Looping
-------
The keys span ``times[0] .. times[-1]``. When played in a loop the last key blends back into
the first over :attr:`SkeletonAnimation.loop_gap` seconds, so one cycle lasts
``duration = times[-1] - times[0] + loop_gap`` and the animation repeats with that period.
Within the cycle each track is clamped to its own keys, and in the gap each blends from its last
value to its first. With ``loop_gap = 0`` the last key is a closing key: the cycle jumps from it
straight back to the first key, which is seamless only if the two keys are equal. Clamped
playback (``loop=False``) holds every track's first key before its first time and its last key
after its last time.

Translations
------------
Bones named in :attr:`SkeletonAnimation.translated` also have a translation track: the bone's
head in its parent's joint frame, world space for the root (root motion from motion capture,
translation channels of glTF joints; see :meth:`skinlab.Skeleton.set_translation`).
Translations move linearly between keys (held with ``"step"``, along the spline with a cubic
track).

The example animation :func:`helix_twist` (for :func:`skinlab.models.helix`) is built from a
skeleton's own rest rotations: every key rotation is ``rest_rotation * offset``. The humanoid's
clips, :func:`skinlab.models.walk_cycle` and :func:`skinlab.models.wave`, are in
:mod:`skinlab.models.clips`.
"""

from __future__ import annotations

import collections
import importlib
import math
import warnings
from pathlib import Path

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core._io import warn_deprecated
from skinlab.core.skeleton import BONE_DIRECTION, Skeleton
from skinlab.core.tracks import TIME_TOLERANCE, Track, blend, check_key_times, evaluate
from skinlab.core.validation import as_float_array, check_choice, check_instance, check_int, check_real

__all__ = [
    "SkeletonAnimation",
    "INTERPOLATIONS",
    "ANIMATION_FORMAT",
    "ANIMATION_VERSION",
    "ANIMATION_VERSIONS",
    "TIME_TOLERANCE",
    "Track",
    "helix_twist",
]

ANIMATION_FORMAT = "skinlab-animation"
ANIMATION_VERSION = 3
"""The newest animation file version (:mod:`skinlab.formats.skinlab_json`): 3 is written for
tracks with their own key times or interpolations (imported from glTF); 2 for key poses with
translations, a frame time or another default interpolation than slerp; 1, as before, for the
other animations."""

ANIMATION_VERSIONS = (1, 2, 3)
"""The animation file versions ``skinlab.load`` reads."""

INTERPOLATIONS = ("slerp", "nlerp", "linear", "step")
"""Interpolation methods accepted by :meth:`SkeletonAnimation.sample`."""


# --------------------------------------------------------------------------- checks
def _check_unit_rotations(rotations, n_bones: int, name: str = "rotations") -> np.ndarray:
    rotations = as_float_array(rotations, name, last_dim=4, ndim=2)
    if rotations.shape[0] != n_bones:
        raise ValueError(f"{name}: expected {n_bones} rotations (one per bone), got {rotations.shape[0]}")
    zero = ~np.any(rotations != 0.0, axis=1)
    if np.any(zero):
        raise ValueError(f"{name}: the quaternion of bone {int(np.argmax(zero))} is zero and has no rotation")
    return quat.normalize(rotations, name)


def _check_translations(translations, n_translated: int, name: str = "translations") -> np.ndarray:
    translations = as_float_array(translations, name, last_dim=3, ndim=2)
    if translations.shape[0] != n_translated:
        raise ValueError(
            f"{name}: expected {n_translated} translations (one per translated bone), got {translations.shape[0]}"
        )
    return translations


# ------------------------------------------------------------------------ animation
class SkeletonAnimation:
    """Keyframe animation of a skeleton: one track per bone and channel, interpolated per bone.

    Parameters
    ----------
    names : sequence of str
        The bone names, in the order the rotations are stored. Skeletons that share the
        animation need the same names (in any order).
    loop_gap : float
        Seconds (>= 0) over which the last key blends back into the first when looping; see
        the module documentation.
    times : array_like, shape (k,), optional
        Key times in seconds, strictly increasing, >= 0, shared by every bone's tracks (key
        poses). Requires ``rotations``. Tracks with their own times: :meth:`from_tracks`.
    rotations : array_like, shape (k, n_bones, 4), optional
        One w-first quaternion per key and bone, relative to the bone's parent (normalized
        here; zero or NaN quaternions raise ``ValueError``).
    translated : sequence of str
        The bones (a subset of ``names``) that also have a translation track.
    translations : array_like, shape (k, len(translated), 3), optional
        Their heads in the parent's joint frame per key; required with ``times`` when
        ``translated`` is not empty.
    frame_time : float, optional
        Seconds per frame of a sampled motion (a BVH clip's ``Frame Time``); ``None`` for
        hand-set keys.
    interpolation : {"slerp", "nlerp", "linear", "step"}
        What :meth:`sample` and :meth:`apply` use for the tracks without an interpolation of
        their own (all tracks of key poses).

    Examples
    --------
    >>> import numpy as np, skinlab
    >>> from skinlab import quaternion as Q
    >>> sk = skinlab.Skeleton()
    >>> sk.add_bone("arm")
    0
    >>> anim = SkeletonAnimation.for_skeleton(sk, loop_gap=1.0)
    >>> anim.add_key(0.0, sk)
    >>> anim.add_key_rotations(1.0, [Q.from_axis_angle([0, 0, 1], np.pi / 2)])
    >>> anim.duration
    2.0
    >>> np.round(anim.sample(0.5)[0], 4)  # halfway to the 90 degree key: 45 degrees
    array([0.9239, 0.    , 0.    , 0.3827])
    """

    def __init__(
        self,
        names,
        loop_gap: float = 0.0,
        times=None,
        rotations=None,
        translated=(),
        translations=None,
        frame_time=None,
        interpolation: str = "slerp",
    ):
        names = _check_names(names)
        translated = _check_translated(translated, names)
        self._assign(
            names,
            check_real(loop_gap, "loop_gap", low=0.0),
            translated,
            None if frame_time is None else check_real(frame_time, "frame_time", positive=True),
            check_choice(interpolation, "interpolation", INTERPOLATIONS),
        )
        if times is None and rotations is None:
            if translations is not None:
                raise ValueError("translations: give them together with times and rotations")
            return
        if times is None or rotations is None:
            raise ValueError("times: give both times and rotations, or neither")
        times, rotations, translations = _check_keys(times, rotations, translations, len(names), len(translated))
        if len(times) == 0:
            return
        # One read-only copy per kind, bone-major: each track's values are a view of it (100,000
        # bones: a third less time than a copy each); times shared, made read-only once.
        times.flags.writeable = False
        rotations = _bone_major(rotations)
        self._rotation_tracks = [Track(times, rotations[b], validate=False) for b in range(len(names))]
        translations = _bone_major(translations)
        self._translation_tracks = [Track(times, translations[b], validate=False) for b in range(len(translated))]

    @classmethod
    def for_skeleton(cls, skeleton: Skeleton, loop_gap: float = 0.0) -> SkeletonAnimation:
        """An empty animation for the bones of ``skeleton`` (in its order).

        Parameters
        ----------
        skeleton : Skeleton
        loop_gap : float
            See :class:`SkeletonAnimation`.
        """
        return cls(check_instance(skeleton, "skeleton", Skeleton).names, loop_gap)

    def _assign(self, names: tuple, loop_gap: float, translated: tuple, frame_time, interpolation: str) -> None:
        """Set every attribute of an animation without keys from checked arguments."""
        self._names = names
        self._index = {name: i for i, name in enumerate(names)}
        self._loop_gap = loop_gap
        self._translated = translated
        self._frame_time = frame_time
        self._interpolation = interpolation
        self._rotation_tracks: list = []  # one Track per bone once there are keys, none before
        self._translation_tracks: list = []  # one Track per translated bone
        self._cache: dict = {}

    @classmethod
    def from_tracks(
        cls,
        names,
        rotations: dict,
        translations: dict | None = None,
        loop_gap: float = 0.0,
        frame_time=None,
        interpolation: str = "slerp",
        validate: bool = True,
    ) -> SkeletonAnimation:
        """An animation whose tracks keep their own key times and interpolations (a glTF file's).

        Parameters
        ----------
        names : sequence of str
            The bone names.
        rotations : dict of str to Track
            One rotation track per bone of ``names`` (a bone that does not move: one key).
        translations : dict of str to Track, optional
            Translation tracks of the bones that move; the dict's order is :attr:`translated`.
        loop_gap, frame_time, interpolation
            As in :class:`SkeletonAnimation`; ``interpolation`` is used by the tracks without
            one of their own.
        validate : bool
            ``False`` skips the checks, for tracks a file reader has made itself (as trimesh's
            ``process=False``). The caller then promises: ``names`` distinct valid bone names
            (a skeleton's), ``rotations`` one rotation :class:`Track` per name,
            ``translations`` translation tracks of some of them, ``loop_gap`` a float >= 0,
            ``frame_time`` ``None`` or a float > 0 and ``interpolation`` one of
            :data:`INTERPOLATIONS`.

        Returns
        -------
        SkeletonAnimation
        """
        if not validate:
            animation = cls.__new__(cls)
            animation._assign(tuple(names), loop_gap, tuple(translations or ()), frame_time, interpolation)
            animation._rotation_tracks = [rotations[n] for n in animation.names]
            animation._translation_tracks = [translations[n] for n in animation.translated]
            return animation
        check_instance(rotations, "rotations", dict)
        translations = {} if translations is None else check_instance(translations, "translations", dict)
        animation = cls(
            names, loop_gap, translated=list(translations), frame_time=frame_time, interpolation=interpolation
        )
        for what, tracks, wanted in (
            ("rotations", rotations, animation.names),
            ("translations", translations, animation.translated),
        ):
            missing = [n for n in wanted if n not in tracks]
            unknown = [n for n in tracks if n not in wanted]
            if missing or unknown:
                raise ValueError(f"{what}: expected one track per bone; missing {missing}, not bones {unknown}")
            for name, track in tracks.items():
                check_instance(track, f"{what}[{name!r}]", Track)
                if track.kind != what[:-1]:
                    raise ValueError(f"{what}[{name!r}]: expected a {what[:-1]} track, got a {track.kind} track")
        animation._rotation_tracks = [rotations[n] for n in animation.names]
        animation._translation_tracks = [translations[n] for n in animation.translated]
        return animation

    # ------------------------------------------------------------------ properties
    @property
    def names(self) -> tuple:
        """Bone names, in the order of the stored rotations."""
        return self._names

    @property
    def n_bones(self) -> int:
        """Number of bones."""
        return len(self._names)

    @property
    def n_keys(self) -> int:
        """Number of key times (of :attr:`times`)."""
        return len(self._union())

    @property
    def times(self) -> np.ndarray:
        """Key times in seconds, shape (k,), increasing (a copy): every track's, merged."""
        return self._union().copy()

    @property
    def keyed_together(self) -> bool:
        """True when every track has its keys at :attr:`times` (key poses; an empty animation too)."""
        if "together" not in self._cache:
            union = self._union()
            self._cache["together"] = all(
                track.times is union or np.array_equal(track.times, union) for track in self._tracks()
            )
        return self._cache["together"]

    @property
    def track_interpolations(self) -> bool:
        """True when some track has an interpolation of its own (a glTF file's), which
        :attr:`interpolation` does not override."""
        return any(track.interpolation is not None for track in self._tracks())

    @property
    def rotations(self) -> np.ndarray:
        """Rotations at :attr:`times`, shape (k, n_bones, 4), w-first unit quaternions (a copy).

        Every bone's key where it has one; between its keys (tracks with their own times) its
        interpolated, or before and after them its clamped, value.
        """
        if not self._rotation_tracks:
            return np.zeros((0, self.n_bones, 4))
        if self.keyed_together:
            return np.stack([track.points("slerp") for track in self._rotation_tracks], axis=1)
        return self.sample(self._union(), loop=False)

    @property
    def translated(self) -> tuple:
        """Names of the bones with a translation track (may be empty)."""
        return self._translated

    @property
    def translations(self) -> np.ndarray:
        """Translations at :attr:`times`, shape (k, len(translated), 3), in the parents' joint
        frames (a copy); sampled like :attr:`rotations`."""
        if not self._rotation_tracks:
            return np.zeros((0, len(self._translated), 3))
        if self.keyed_together and self._translation_tracks:
            return np.stack([track.values for track in self._translation_tracks], axis=1)
        return self.sample_translations(self._union(), loop=False)

    def rotation_track(self, name: str) -> Track:
        """The rotation :class:`~skinlab.core.tracks.Track` of bone ``name``.

        Raises
        ------
        ValueError
            For an unknown bone, or an animation without keys.
        """
        return self._track(name, self._names, self._rotation_tracks, "rotation")

    def translation_track(self, name: str) -> Track:
        """The translation :class:`~skinlab.core.tracks.Track` of bone ``name`` (one of :attr:`translated`)."""
        return self._track(name, self._translated, self._translation_tracks, "translation")

    def _track(self, name, names, tracks, kind) -> Track:
        if name not in names:
            raise ValueError(f"name: {name!r} has no {kind} track in this animation; these do: {list(names)}")
        if not tracks:
            raise ValueError("animation: has no keys yet; add one with add_key or add_key_rotations")
        return tracks[names.index(name)]

    @property
    def frame_time(self):
        """Seconds per frame of a sampled motion (BVH ``Frame Time``), or ``None``."""
        return self._frame_time

    @property
    def interpolation(self) -> str:
        """The interpolation :meth:`sample` and :meth:`apply` use for tracks without their own."""
        return self._interpolation

    @interpolation.setter
    def interpolation(self, value) -> None:
        self._interpolation = check_choice(value, "interpolation", INTERPOLATIONS)

    @property
    def loop_gap(self) -> float:
        """Seconds over which the last key blends into the first when looping (>= 0)."""
        return self._loop_gap

    @loop_gap.setter
    def loop_gap(self, value) -> None:
        self._loop_gap = check_real(value, "loop_gap", low=0.0)

    @property
    def duration(self) -> float:
        """Length of one loop cycle: ``times[-1] - times[0] + loop_gap`` (0 without keys)."""
        if not self._rotation_tracks:
            return 0.0
        start, end = self._span()
        return end - start + self._loop_gap

    def __repr__(self) -> str:
        return f"SkeletonAnimation({self.n_bones} bones, {self.n_keys} keys, duration {self.duration:g} s)"

    # ---------------------------------------------------------------- bookkeeping
    def _tracks(self) -> list:
        return self._rotation_tracks + self._translation_tracks

    def _changed(self) -> None:
        self._cache.clear()

    def _union(self) -> np.ndarray:
        """Every track's key times merged (within :data:`TIME_TOLERANCE`), cached."""
        if "times" not in self._cache:
            tracks = self._tracks()
            if not tracks:
                union = np.zeros(0)
            elif all(track.times is tracks[0].times for track in tracks):
                union = tracks[0].times
            else:
                union = np.unique(np.concatenate([track.times for track in tracks]))
                union = union[np.concatenate([[True], np.diff(union) > TIME_TOLERANCE])]
            self._cache["times"] = union
        return self._cache["times"]

    def _span(self) -> tuple:
        union = self._union()
        return float(union[0]), float(union[-1])

    # --------------------------------------------------------------------- editing
    def _key_index(self, time: float):
        close = np.nonzero(np.abs(self._union() - time) <= TIME_TOLERANCE)[0]
        return int(close[0]) if close.size else None

    def _order_for(self, skeleton: Skeleton) -> np.ndarray:
        """``order[i]`` is the skeleton index of animation bone ``i``."""
        names = skeleton.names
        if names == self._names:
            return np.arange(len(names))
        missing = [n for n in self._names if n not in names]
        extra = [n for n in names if n not in self._index]
        if missing or extra:
            raise ValueError(
                f"skeleton: its bones do not match the animation's (missing {missing}, not in the animation {extra})"
            )
        return np.array([names.index(n) for n in self._names])

    def add_key_rotations(self, time, rotations, replace: bool = False, translations=None) -> None:
        """Add a key from explicit rotations: one key in every track, at ``time``.

        Parameters
        ----------
        time : float
            Key time in seconds, finite and >= 0.
        rotations : array_like, shape (n_bones, 4)
            One w-first quaternion per bone, in :attr:`names` order, relative to the parent;
            normalized here.
        replace : bool
            If a key already exists at ``time`` (within :data:`TIME_TOLERANCE`) in any track:
            replace it (and add the key to the tracks without one) when True, raise
            ``ValueError`` when False.
        translations : array_like, shape (len(translated), 3), optional
            The translated bones' heads, in :attr:`translated` order; required when the
            animation has translated bones.

        Raises
        ------
        ValueError
            Also for an animation with ``"cubic"`` tracks, whose keys need tangents.
        """
        time = check_real(time, "time", low=0.0)
        rotations = _check_unit_rotations(rotations, self.n_bones)
        if translations is None and self._translated:
            raise ValueError(f"translations: this animation translates {list(self._translated)}; give their heads")
        translations = _check_translations(
            np.zeros((0, 3)) if translations is None else translations, len(self._translated)
        )
        if not self._rotation_tracks:
            times = np.array([time])
            self._rotation_tracks = [Track(times, q[None].copy(), validate=False) for q in rotations]
            self._translation_tracks = [Track(times, v[None].copy(), validate=False) for v in translations]
            self._changed()
            return
        existing = self._key_index(time)
        if existing is not None and not replace:
            raise ValueError(
                f"time: a key already exists at {float(self._union()[existing])!r} s; pass replace=True to overwrite it"
            )
        for kind, names, tracks in self._track_lists():
            for name, track in zip(names, tracks):
                if track.interpolation == "cubic":
                    raise ValueError(
                        f"time: the {kind} track of {name!r} is cubic and its keys need tangents; "
                        "build the animation with from_tracks"
                    )
        inserted: dict = {}  # tracks that share times keep sharing them

        def with_key(track: Track, value) -> Track:
            k = track.key_index(time)
            if k is not None:
                values = track.values.copy()
                values[k] = value
                return Track(track.times, values, track.interpolation, validate=False)
            if id(track.times) not in inserted:
                k = int(np.searchsorted(track.times, time))
                inserted[id(track.times)] = (k, np.insert(track.times, k, time))
            k, times = inserted[id(track.times)]
            return Track(times, np.insert(track.values, k, value, axis=0), track.interpolation, validate=False)

        self._rotation_tracks = [with_key(t, q) for t, q in zip(self._rotation_tracks, rotations)]
        self._translation_tracks = [with_key(t, v) for t, v in zip(self._translation_tracks, translations)]
        self._changed()

    def _track_lists(self):
        return (
            ("rotation", self._names, self._rotation_tracks),
            ("translation", self._translated, self._translation_tracks),
        )

    def add_key(self, time, skeleton: Skeleton, replace: bool = False) -> None:
        """Record the current relative rotations (and translations) of ``skeleton`` as the key at ``time``.

        Parameters
        ----------
        time : float
            Key time in seconds, finite and >= 0.
        skeleton : Skeleton
            Must have exactly the animation's bone names (in any order).
        replace : bool
            Overwrite an existing key at ``time`` instead of raising ``ValueError``.
        """
        order = self._order_for(check_instance(skeleton, "skeleton", Skeleton))
        translations = [skeleton.translation(name) for name in self._translated] if self._translated else None
        self.add_key_rotations(time, skeleton.rotations[order], replace=replace, translations=translations)

    def remove_key(self, time) -> None:
        """Remove the key at ``time`` (within :data:`TIME_TOLERANCE`) from every track that has one.

        Raises
        ------
        ValueError
            If there is no key at ``time`` (the message lists the key times), or if it is the
            only key of one track but not of all.
        """
        value = check_real(time, "time", low=0.0)
        if self._key_index(value) is None:
            raise ValueError(f"time: no key at {time!r} s; the keys are at {self._union().tolist()}")
        removed: dict = {}  # tracks that share times keep sharing them
        lists, lone = [], []
        for kind, names, tracks in self._track_lists():
            kept = []
            for name, track in zip(names, tracks):
                k = track.key_index(value)
                if k is None:
                    kept.append(track)
                    continue
                if track.n_keys == 1:
                    lone.append((kind, name))
                    continue
                if id(track.times) not in removed:
                    removed[id(track.times)] = np.delete(track.times, k)
                arrays = [
                    None if a is None else np.delete(a, k, axis=0)
                    for a in (track.values, track.in_tangents, track.out_tangents)
                ]
                kept.append(
                    Track(removed[id(track.times)], arrays[0], track.interpolation, *arrays[1:], validate=False)
                )
            lists.append(kept)
        if lone and len(lone) < len(self._tracks()):
            kind, name = lone[0]
            raise ValueError(f"time: {value!r} s is the only key of the {kind} track of {name!r}; it stays")
        self._rotation_tracks, self._translation_tracks = ([], []) if lone else lists
        self._changed()

    # -------------------------------------------------------------------- sampling
    def _groups(self, kind: str, override):
        """Tracks evaluated together: those sharing key times and interpolation, stacked."""
        key = (kind, override or self._interpolation)
        if key not in self._cache:
            tracks = self._rotation_tracks if kind == "rotation" else self._translation_tracks
            found: dict = {}
            for i, track in enumerate(tracks):
                method = track.method(override, self._interpolation)
                found.setdefault((track.times.tobytes(), method), []).append(i)
            groups = []
            for (_, method), members in found.items():

                def stacked(field, members=members):
                    return np.stack([getattr(tracks[i], field) for i in members], axis=1)

                tangents = (stacked("in_tangents"), stacked("out_tangents")) if method == "cubic" else (None, None)
                values = np.stack([tracks[i].points(method) for i in members], axis=1)
                groups.append((np.array(members), tracks[members[0]].times, values, *tangents, method))
            self._cache[key] = groups
        return self._cache[key]

    def _sampled(self, kind: str, time, loop: bool, interpolation) -> np.ndarray:
        if not self._rotation_tracks:
            raise ValueError("animation: has no keys yet; add one with add_key or add_key_rotations")
        override = None if interpolation is None else check_choice(interpolation, "interpolation", INTERPOLATIONS)
        t = as_float_array(time, "time")
        shape, t = t.shape, t.reshape(-1)
        start, end = self._span()
        in_gap = None
        if loop and self.duration > 0:
            t = start + np.mod(t - start, self.duration)
            if self._loop_gap > 0:
                in_gap = t > end
        n_tracks = len(self._names) if kind == "rotation" else len(self._translated)
        groups = self._groups(kind, override)
        out = None if len(groups) == 1 else np.empty((len(t), n_tracks, 4 if kind == "rotation" else 3))
        for members, times, values, in_tangents, out_tangents, method in groups:
            part = evaluate(times, values, in_tangents, out_tangents, method, t)
            if in_gap is not None and in_gap.any():
                n = int(in_gap.sum())
                u = (t[in_gap] - end) / self._loop_gap
                if method == "cubic":
                    gap = np.full(n, self._loop_gap)
                    part[in_gap] = blend(
                        _repeat(n, values[-1]),
                        _repeat(n, values[0]),
                        u,
                        method,
                        _repeat(n, out_tangents[-1]),
                        _repeat(n, in_tangents[0]),
                        gap,
                    )
                else:
                    part[in_gap] = blend(_repeat(n, values[-1]), _repeat(n, values[0]), u, method)
            if out is None:  # one group holds every track, in order (key poses)
                out = part
            else:
                out[:, members] = part
        return out.reshape(shape + out.shape[1:])

    def sample(self, time, loop: bool = True, interpolation: str | None = None) -> np.ndarray:
        """Interpolated relative rotations at ``time``.

        Parameters
        ----------
        time : float or array_like, shape (...)
            Seconds, any finite value. Looping maps it into ``[times[0], times[0] +
            duration)``; clamping holds every track's end keys outside its own keys.
        loop : bool
            Repeat with period :attr:`duration` (True) or clamp (False).
        interpolation : {"slerp", "nlerp", "linear", "step"}, optional
            One method for every track, ignoring the tracks' own (a cubic track then moves
            between its key values without its tangents). Default: each track's own, else
            :attr:`interpolation` (slerp unless the animation says otherwise). How a bone's
            rotation moves between two keys ``q0`` and ``q1`` at fraction ``u``:

            * ``"slerp"``: along the shorter great arc at constant angular speed.
            * ``"nlerp"``: ``normalize((1 - u) q0 + u q1')``, where ``q1'`` is ``q1`` or
              ``-q1``, whichever is nearer ``q0`` (the same rotation, shorter path). Same path
              as slerp, slightly faster in the middle of a segment.
            * ``"linear"``: ``normalize((1 - u) q0 + u q1)`` without that sign flip. When the
              two keys' quaternions lie in opposite hemispheres (``q0 . q1 < 0``) it turns
              the long way round (more than 180 degrees), and if ``q1 = -q0`` (the same
              rotation!) it spins a full turn; where the blend is exactly zero the earlier
              key is returned. Shown in the notebooks as what not to do.
            * ``"step"``: hold ``q0`` until the next key (glTF's STEP).
            * a track's own ``"cubic"``: glTF's CUBICSPLINE (:mod:`skinlab.core.tracks`).

        Returns
        -------
        numpy.ndarray, shape (..., n_bones, 4)
            w-first unit quaternions in :attr:`names` order.
        """
        return self._sampled("rotation", time, loop, interpolation)

    def sample_translations(self, time, loop: bool = True, interpolation: str | None = None) -> np.ndarray:
        """Interpolated translations of the :attr:`translated` bones at ``time``.

        Parameters
        ----------
        time, loop
            As in :meth:`sample`.
        interpolation : str, optional
            As in :meth:`sample`: ``"step"`` holds the earlier key, the other methods move
            linearly, a track's own ``"cubic"`` along its Hermite spline.

        Returns
        -------
        numpy.ndarray, shape (..., len(translated), 3)
            Heads in the parents' joint frames (world space for the root), in :attr:`translated` order.
        """
        return self._sampled("translation", time, loop, interpolation)

    def apply(
        self, skeleton: Skeleton, time, phase: float = 0.0, loop: bool = True, interpolation: str | None = None
    ) -> None:
        """Set the rotations (and translations) of ``skeleton`` to the animation at ``time``.

        Parameters
        ----------
        skeleton : Skeleton
            With the animation's bone names (in any order); its rotations are replaced.
        time : float
            Seconds.
        phase : float
            This skeleton's phase as a fraction of one cycle: the animation is sampled at
            ``time + phase * duration``. A crowd of ``m`` skeletons walking out of step uses
            phases ``0, 1/m, 2/m, ...``.
        loop, interpolation
            As in :meth:`sample`.
        """
        order = self._order_for(check_instance(skeleton, "skeleton", Skeleton))
        phase, time = check_real(phase, "phase"), check_real(time, "time")
        at = time + phase * self.duration
        sampled = self.sample(at, loop=loop, interpolation=interpolation)
        rotations = np.empty_like(sampled)
        rotations[order] = sampled
        skeleton.set_rotations(rotations)
        if self._translated:
            moved = self.sample_translations(at, loop=loop, interpolation=interpolation)
            for name, translation in zip(self._translated, moved):
                skeleton.set_translation(name, translation)

    # ----------------------------------------------------------------------- files
    # Deprecated for one release: animation files are a format (skinlab.formats.skinlab_json),
    # read and written by skinlab.load/skinlab.save. These shims import that module when called,
    # the one upward import the layers contract allows (its ignored_imports), until they go.
    def to_dict(self) -> dict:
        """Deprecated: ``skinlab.formats.skinlab_json.animation_to_dict(animation)``, the same dict."""
        from skinlab.formats.skinlab_json import animation_to_dict

        warn_deprecated("SkeletonAnimation.to_dict()", "skinlab.formats.skinlab_json.animation_to_dict(animation)")
        return animation_to_dict(self)

    def to_json(self) -> str:
        """Deprecated: ``skinlab.formats.skinlab_json.animation_to_json(animation)``, the same text."""
        from skinlab.formats.skinlab_json import animation_to_json

        warn_deprecated("SkeletonAnimation.to_json()", "skinlab.formats.skinlab_json.animation_to_json(animation)")
        return animation_to_json(self)

    def save(self, path) -> Path:
        """Deprecated: ``skinlab.save(path, animation)`` writes the same file (``docs/file_formats.md``)."""
        from skinlab.formats.skinlab_json import save_skinlab_json

        warn_deprecated("SkeletonAnimation.save(path)", "skinlab.save(path, animation)")
        return save_skinlab_json(path, self)

    @classmethod
    def from_dict(cls, data, source: str = "animation data", text: str | None = None) -> SkeletonAnimation:
        """Deprecated: ``skinlab.formats.skinlab_json.animation_from_dict(data, source, text)``."""
        from skinlab.formats.skinlab_json import animation_from_dict

        warn_deprecated("SkeletonAnimation.from_dict(data)", "skinlab.formats.skinlab_json.animation_from_dict(data)")
        return animation_from_dict(data, source, text)

    @classmethod
    def load(cls, path) -> SkeletonAnimation:
        """Deprecated: ``skinlab.load(path).animation`` reads the same animation, errors naming the file and line."""
        from skinlab.formats.skinlab_json import load_animation

        warn_deprecated("SkeletonAnimation.load(path)", "skinlab.load(path).animation")
        return load_animation(path)


def _repeat(n: int, array: np.ndarray) -> np.ndarray:
    return np.broadcast_to(array, (n,) + array.shape)


# ------------------------------------------------------------------------- examples


def helix_twist(
    skeleton: Skeleton, duration: float = 2.0, n_keys: int = 8, twist: float = math.pi
) -> SkeletonAnimation:
    """A looping twist of a bone chain about the bones' own axes (the thesis's figure 22).

    Every bone turns about its own axis ``(0, 1, 0)`` by ``(twist / n_bones) * sin(2 pi t /
    duration)`` relative to its parent, so the chain's far end turns by up to ``twist`` and
    back: the helix winds up and unwinds.

    Parameters
    ----------
    skeleton : Skeleton
        Any skeleton, normally :func:`skinlab.models.helix`'s chain; its current rotations are
        the rest (key rotation = ``rest * offset``).
    duration : float
        Seconds per cycle.
    n_keys : int
        Evenly spaced keys per cycle (>= 2).
    twist : float
        Largest total twist of the last bone, radians.

    Returns
    -------
    SkeletonAnimation
        ``loop_gap = duration / n_keys``, cycle length ``duration``.
    """
    skeleton = check_instance(skeleton, "skeleton", Skeleton)
    duration, n_keys = check_real(duration, "duration", positive=True), check_int(n_keys, "n_keys", low=2)
    twist = check_real(twist, "twist")
    rest = skeleton.rotations
    animation = SkeletonAnimation(skeleton.names, loop_gap=duration / n_keys)
    for k in range(n_keys):
        angle = twist / skeleton.n_bones * math.sin(2.0 * math.pi * k / n_keys)
        offset = quat.from_axis_angle(BONE_DIRECTION, angle)
        animation.add_key_rotations(k * duration / n_keys, quat.multiply(rest, offset))
    return animation


def _bone_major(keys):
    """``keys`` of shape (k, bones, d) as a read-only copy of shape (bones, k, d); ``None`` stays ``None``."""
    if keys is None:
        return None
    copy = keys.transpose(1, 0, 2).copy()
    copy.flags.writeable = False
    return copy


def _check_names(names) -> tuple:
    """The animation's bone names as a tuple: a non-empty sequence of distinct non-empty strings."""
    if isinstance(names, str):
        raise TypeError("names: expected a sequence of bone names, got a single string")
    try:
        names = tuple(names)
    except TypeError:
        raise TypeError(f"names: expected a sequence of bone names, got {type(names).__name__}") from None
    if not names:
        raise ValueError("names: an animation needs at least one bone")
    for name in names:
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f"names: bone names are non-empty strings, got {name!r}")
    duplicates = sorted(n for n, count in collections.Counter(names).items() if count > 1)
    if duplicates:
        raise ValueError(f"names: duplicate bone names {duplicates}")
    return names


def _check_translated(translated, names: tuple) -> tuple:
    """The translated bones as a tuple: distinct bones of ``names``."""
    if isinstance(translated, str):
        raise TypeError("translated: expected a sequence of bone names, got a single string")
    translated = tuple(translated)
    known = set(names)
    if any(n not in known for n in translated) or len(set(translated)) != len(translated):
        raise ValueError(f"translated: names must be distinct bones of the animation, got {list(translated)}")
    return translated


def _check_keys(times, rotations, translations, n_bones: int, n_translated: int):
    """``times (k,)``, unit ``rotations (k, n_bones, 4)`` and ``translations (k, n_translated, 3)``, checked."""
    times = as_float_array(times, "times", ndim=1)
    rotations = as_float_array(rotations, "rotations", last_dim=4, ndim=3)
    if rotations.shape[:2] != (len(times), n_bones):
        raise ValueError(
            f"rotations: expected shape ({len(times)}, {n_bones}, 4) (one quaternion per key and bone), "
            f"got {rotations.shape}"
        )
    check_key_times(times)
    zero = ~np.any(rotations != 0.0, axis=2)
    if np.any(zero):
        k, bone = (int(i) for i in np.argwhere(zero)[0])
        raise ValueError(f"rotations[{k}]: the quaternion of bone {bone} is zero and has no rotation")
    rotations = quat.normalize(rotations, "rotations")
    translations = as_float_array(
        np.zeros((len(times), 0, 3)) if translations is None else translations, "translations", last_dim=3, ndim=3
    )
    if translations.shape[:2] != (len(times), n_translated):
        raise ValueError(
            f"translations: expected shape ({len(times)}, {n_translated}, 3) (one per key and "
            f"translated bone), got {translations.shape}"
        )
    return times.copy(), rotations, translations


_MOVED = {"walk_cycle": "skinlab.models.clips", "wave": "skinlab.models.clips"}
"""Names that left this module for a layer above it, found there for one release with a warning."""


def __getattr__(name: str):
    """``walk_cycle`` and ``wave``, the humanoid's clips, moved to :mod:`skinlab.models.clips`."""
    if name not in _MOVED:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    warnings.warn(
        f"skinlab.core.animation.{name} is deprecated: use skinlab.{name} or {_MOVED[name]}.{name}",
        DeprecationWarning,
        stacklevel=2,
    )
    return getattr(importlib.import_module(_MOVED[name]), name)
