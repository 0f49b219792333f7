"""Keyframe animation of skeletons (thesis sections 3.1 and 4.1).

A :class:`SkeletonAnimation` is kept apart from any skeleton, as in the thesis, so that several
skeletons with the same bone names can share one animation, each at its own phase. It stores
keys: a time (seconds) and one relative rotation per bone (w-first unit quaternions
``(s, x, y, z)``, the same numbers as :attr:`skinlab.Skeleton.rotations`). Bone lengths and the
hierarchy never change during an animation. Between keys every bone's rotation is interpolated
on its own (slerp by default).

Looping
-------
The keys span ``times[0] .. times[-1]``. When played in a loop the last key blends back into
the first over :attr:`SkeletonAnimation.loop_gap` seconds, so one cycle lasts
``duration = times[-1] - times[0] + loop_gap`` and the animation repeats with that period.
With ``loop_gap = 0`` the last key is a closing key: the cycle jumps from it straight back to
the first key, which is seamless only if the two keys are equal. Clamped playback
(``loop=False``) holds the first key before ``times[0]`` and the last key after ``times[-1]``.

Translations
------------
Bones named in :attr:`SkeletonAnimation.translated` also get a translation per key: the
bone's head in its parent's joint frame, world space for the root (root motion from motion
capture, translation channels of glTF joints; see :meth:`skinlab.Skeleton.set_translation`).
Translations move linearly between keys (held with ``"step"``), on the same timing.

The example animations :func:`walk_cycle`, :func:`wave` (for :func:`skinlab.models.humanoid`)
and :func:`helix_twist` (for :func:`skinlab.models.helix`) are built from a skeleton's own rest
rotations: every key rotation is ``rest_rotation * offset``.
"""

from __future__ import annotations

import json
import math
import numbers
import re
from pathlib import Path

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core._io import JsonSource, atomic_write_text, read_json
from skinlab.core.skeleton import BONE_DIRECTION, Skeleton
from skinlab.core.validation import as_float_array, check_choice, check_instance, check_int, check_real

__all__ = [
    "SkeletonAnimation",
    "INTERPOLATIONS",
    "ANIMATION_FORMAT",
    "ANIMATION_VERSION",
    "ANIMATION_VERSIONS",
    "TIME_TOLERANCE",
    "walk_cycle",
    "wave",
    "helix_twist",
]

ANIMATION_FORMAT = "skinlab-animation"
ANIMATION_VERSION = 2
"""The version :meth:`SkeletonAnimation.save` writes when the animation has translations, a
frame time or another default interpolation than slerp; other animations are written as
version 1, as before."""

ANIMATION_VERSIONS = (1, 2)
"""The animation file versions :meth:`SkeletonAnimation.load` reads."""

INTERPOLATIONS = ("slerp", "nlerp", "linear", "step")
"""Interpolation methods accepted by :meth:`SkeletonAnimation.sample`."""

TIME_TOLERANCE = 1e-9
"""Key times closer than this (seconds) are the same key."""

_ZERO_NORM = 1e-12


# --------------------------------------------------------------------------- checks
def _check_unit_rotations(rotations, n_bones: int, name: str = "rotations") -> np.ndarray:
    rotations = as_float_array(rotations, name, last_dim=4, ndim=2)
    if rotations.shape[0] != n_bones:
        raise ValueError(f"{name}: expected {n_bones} rotations (one per bone), got {rotations.shape[0]}")
    norms = np.linalg.norm(rotations, axis=1)
    if np.any(norms < _ZERO_NORM):
        raise ValueError(f"{name}: the quaternion of bone {int(np.argmin(norms))} is zero and has no rotation")
    return rotations / norms[:, None]


def _check_translations(translations, n_translated: int, name: str = "translations") -> np.ndarray:
    translations = as_float_array(translations, name, last_dim=3, ndim=2)
    if translations.shape[0] != n_translated:
        raise ValueError(
            f"{name}: expected {n_translated} translations (one per translated bone), got {translations.shape[0]}"
        )
    return translations


# ------------------------------------------------------------------------ animation
class SkeletonAnimation:
    """Key poses of a skeleton over time, interpolated per bone.

    Parameters
    ----------
    names : sequence of str
        The bone names, in the order the key rotations are stored. Skeletons that share the
        animation need the same names (in any order).
    loop_gap : float
        Seconds (>= 0) over which the last key blends back into the first when looping; see
        the module documentation.
    times : array_like, shape (k,), optional
        Key times in seconds, strictly increasing, >= 0. Requires ``rotations``.
    rotations : array_like, shape (k, n_bones, 4), optional
        One w-first quaternion per key and bone, relative to the bone's parent (normalised
        here; zero or NaN quaternions raise ``ValueError``).
    translated : sequence of str
        The bones (a subset of ``names``) that also have a translation per key.
    translations : array_like, shape (k, len(translated), 3), optional
        Their heads in the parent's joint frame per key; required with ``times`` when
        ``translated`` is not empty.
    frame_time : float, optional
        Seconds per frame of a sampled motion (a BVH clip's ``Frame Time``); ``None`` for
        hand-set keys.
    interpolation : {"slerp", "nlerp", "linear", "step"}
        What :meth:`sample` and :meth:`apply` use when not told otherwise.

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
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"names: duplicate bone names {duplicates}")
        self._names = names
        self._index = {name: i for i, name in enumerate(names)}
        self.loop_gap = loop_gap
        if isinstance(translated, str):
            raise TypeError("translated: expected a sequence of bone names, got a single string")
        self._translated = tuple(translated)
        strangers = [n for n in self._translated if n not in self._index]
        if strangers or len(set(self._translated)) != len(self._translated):
            raise ValueError(f"translated: names must be distinct bones of the animation, got {list(self._translated)}")
        self._frame_time = None if frame_time is None else check_real(frame_time, "frame_time", positive=True)
        self._interpolation = check_choice(interpolation, "interpolation", INTERPOLATIONS)
        self._times = np.zeros(0)
        self._rotations = np.zeros((0, len(names), 4))
        self._translations = np.zeros((0, len(self._translated), 3))
        if times is None and rotations is None:
            if translations is not None:
                raise ValueError("translations: give them together with times and rotations")
            return
        if times is None or rotations is None:
            raise ValueError("times: give both times and rotations, or neither")
        times = as_float_array(times, "times", ndim=1)
        rotations = as_float_array(rotations, "rotations", last_dim=4, ndim=3)
        if rotations.shape[:2] != (len(times), len(names)):
            raise ValueError(
                f"rotations: expected shape ({len(times)}, {len(names)}, 4) (one quaternion per key and bone), "
                f"got {rotations.shape}"
            )
        if np.any(times < 0):
            raise ValueError(f"times: key times must not be negative, got {float(times[np.argmax(times < 0)])!r}")
        steps = np.diff(times)
        if np.any(steps <= TIME_TOLERANCE):
            k = int(np.argmax(steps <= TIME_TOLERANCE))
            problem = "duplicate" if abs(steps[k]) <= TIME_TOLERANCE else "unsorted"
            raise ValueError(
                f"times: {problem} key times {float(times[k])!r} and {float(times[k + 1])!r} at keys {k} and {k + 1}; "
                "times must be strictly increasing"
            )
        self._times = times.copy()
        norms = np.linalg.norm(rotations, axis=2)
        if np.any(norms < _ZERO_NORM):
            k, bone = (int(i) for i in np.argwhere(norms < _ZERO_NORM)[0])
            raise ValueError(f"rotations[{k}]: the quaternion of bone {bone} is zero and has no rotation")
        self._rotations = rotations / norms[..., None]
        translations = as_float_array(
            np.zeros((len(times), 0, 3)) if translations is None else translations, "translations", last_dim=3, ndim=3
        )
        if translations.shape[:2] != (len(times), len(self._translated)):
            raise ValueError(
                f"translations: expected shape ({len(times)}, {len(self._translated)}, 3) (one per key and "
                f"translated bone), got {translations.shape}"
            )
        self._translations = translations.copy()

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
        """Number of keys."""
        return len(self._times)

    @property
    def times(self) -> np.ndarray:
        """Key times in seconds, shape (k,), increasing (a copy)."""
        return self._times.copy()

    @property
    def rotations(self) -> np.ndarray:
        """Key rotations, shape (k, n_bones, 4), w-first unit quaternions (a copy)."""
        return self._rotations.copy()

    @property
    def translated(self) -> tuple:
        """Names of the bones with a translation per key (may be empty)."""
        return self._translated

    @property
    def translations(self) -> np.ndarray:
        """Key translations, shape (k, len(translated), 3), in the parents' joint frames (a copy)."""
        return self._translations.copy()

    @property
    def frame_time(self):
        """Seconds per frame of a sampled motion (BVH ``Frame Time``), or ``None``."""
        return self._frame_time

    @property
    def interpolation(self) -> str:
        """The interpolation :meth:`sample` and :meth:`apply` use by default."""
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
        if self.n_keys == 0:
            return 0.0
        return float(self._times[-1] - self._times[0]) + self._loop_gap

    def __repr__(self) -> str:
        return f"SkeletonAnimation({self.n_bones} bones, {self.n_keys} keys, duration {self.duration:g} s)"

    # --------------------------------------------------------------------- editing
    def _key_index(self, time: float):
        close = np.nonzero(np.abs(self._times - time) <= TIME_TOLERANCE)[0]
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
        """Add a key from explicit rotations.

        Parameters
        ----------
        time : float
            Key time in seconds, finite and >= 0.
        rotations : array_like, shape (n_bones, 4)
            One w-first quaternion per bone, in :attr:`names` order, relative to the parent;
            normalised here.
        replace : bool
            If a key already exists at ``time`` (within :data:`TIME_TOLERANCE`): replace it
            when True, raise ``ValueError`` when False.
        translations : array_like, shape (len(translated), 3), optional
            The translated bones' heads, in :attr:`translated` order; required when the
            animation has translated bones.
        """
        time = check_real(time, "time", low=0.0)
        rotations = _check_unit_rotations(rotations, self.n_bones)
        if translations is None and self._translated:
            raise ValueError(f"translations: this animation translates {list(self._translated)}; give their heads")
        translations = _check_translations(
            np.zeros((0, 3)) if translations is None else translations, len(self._translated)
        )
        existing = self._key_index(time)
        if existing is not None:
            if not replace:
                raise ValueError(
                    f"time: a key already exists at {float(self._times[existing])!r} s; "
                    "pass replace=True to overwrite it"
                )
            self._rotations[existing] = rotations
            self._translations[existing] = translations
            return
        k = int(np.searchsorted(self._times, time))
        self._times = np.insert(self._times, k, time)
        self._rotations = np.insert(self._rotations, k, rotations, axis=0)
        self._translations = np.insert(self._translations, k, translations, axis=0)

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
        """Remove the key at ``time`` (within :data:`TIME_TOLERANCE`).

        Raises
        ------
        ValueError
            If there is no key at ``time``; the message lists the key times.
        """
        value = check_real(time, "time", low=0.0)
        k = self._key_index(value)
        if k is None:
            raise ValueError(f"time: no key at {time!r} s; the keys are at {self._times.tolist()}")
        self._times = np.delete(self._times, k)
        self._rotations = np.delete(self._rotations, k, axis=0)
        self._translations = np.delete(self._translations, k, axis=0)

    # -------------------------------------------------------------------- sampling
    def _segments(self, time, loop: bool):
        """Key indices ``k0``, ``k1`` and fractions ``u`` (each shape ``time.shape``) around ``time``."""
        if self.n_keys == 0:
            raise ValueError("animation: has no keys yet; add one with add_key or add_key_rotations")
        t = as_float_array(time, "time")
        times = self._times
        if self.n_keys == 1:
            zero = np.zeros(t.shape, dtype=np.intp)
            return zero, zero, np.zeros(t.shape)
        if loop:
            t = times[0] + np.mod(t - times[0], self.duration)
            if self._loop_gap > 0:
                times = np.append(times, times[-1] + self._loop_gap)
        segment = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
        start, end = times[segment], times[segment + 1]
        u = np.clip((t - start) / (end - start), 0.0, 1.0)
        return segment, (segment + 1) % self.n_keys, u

    def sample(self, time, loop: bool = True, interpolation: str | None = None) -> np.ndarray:
        """Interpolated relative rotations at ``time``.

        Parameters
        ----------
        time : float or array_like, shape (...)
            Seconds, any finite value. Looping maps it into ``[times[0], times[0] +
            duration)``; clamping holds the end keys outside ``[times[0], times[-1]]``.
        loop : bool
            Repeat with period :attr:`duration` (True) or clamp (False).
        interpolation : {"slerp", "nlerp", "linear", "step"}, optional
            Default :attr:`interpolation` (slerp unless the animation says otherwise). How
            each bone's rotation moves between two keys ``q0`` and ``q1`` at fraction ``u``:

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

        Returns
        -------
        numpy.ndarray, shape (..., n_bones, 4)
            w-first unit quaternions in :attr:`names` order.
        """
        interpolation = check_choice(
            self._interpolation if interpolation is None else interpolation, "interpolation", INTERPOLATIONS
        )
        k0, k1, u = self._segments(time, loop)
        if interpolation == "step":
            return self._rotations[np.where(u >= 1.0, k1, k0)]
        q0, q1 = self._rotations[k0], self._rotations[k1]
        u = np.broadcast_to(u[..., None], q0.shape[:-1])
        if interpolation == "slerp":
            return quat.slerp(q0, q1, u)
        if interpolation == "nlerp":
            return quat.nlerp(q0, q1, u)
        blend = (1.0 - u[..., None]) * q0 + u[..., None] * q1
        length = np.linalg.norm(blend, axis=-1, keepdims=True)
        return np.where(length > _ZERO_NORM, blend / np.where(length > _ZERO_NORM, length, 1.0), q0)

    def sample_translations(self, time, loop: bool = True, interpolation: str | None = None) -> np.ndarray:
        """Interpolated translations of the :attr:`translated` bones at ``time``.

        Parameters
        ----------
        time, loop
            As in :meth:`sample`.
        interpolation : str, optional
            ``"step"`` holds the earlier key; every other choice moves linearly.

        Returns
        -------
        numpy.ndarray, shape (..., len(translated), 3)
            Heads in the parents' joint frames (world space for the root), in :attr:`translated` order.
        """
        interpolation = check_choice(
            self._interpolation if interpolation is None else interpolation, "interpolation", INTERPOLATIONS
        )
        k0, k1, u = self._segments(time, loop)
        if interpolation == "step":
            return self._translations[np.where(u >= 1.0, k1, k0)]
        t0, t1 = self._translations[k0], self._translations[k1]
        u = u[..., None, None]
        return (1.0 - u) * t0 + u * t1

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
        sampled = self.sample(time + phase * self.duration, loop=loop, interpolation=interpolation)
        rotations = np.empty_like(sampled)
        rotations[order] = sampled
        skeleton.set_rotations(rotations)
        if self._translated:
            moved = self.sample_translations(
                float(time) + float(phase) * self.duration, loop=loop, interpolation=interpolation
            )
            for name, translation in zip(self._translated, moved):
                skeleton.set_translation(name, translation)

    # ----------------------------------------------------------------------- files
    @property
    def _needs_version_2(self) -> bool:
        return bool(self._translated) or self._frame_time is not None or self._interpolation != "slerp"

    def to_dict(self) -> dict:
        """The JSON-ready description written by :meth:`save`.

        Version 1 (as before version 2 existed) unless the animation has translated bones, a
        frame time or a default interpolation other than slerp; version 2 adds the fields
        ``"translated"``, ``"frame_time"``, ``"interpolation"`` and, per key, ``"translations"``.
        """
        data = {
            "format": ANIMATION_FORMAT,
            "version": ANIMATION_VERSION if self._needs_version_2 else 1,
            "bones": list(self._names),
            "loop_gap": self._loop_gap,
        }
        if self._needs_version_2:
            data["translated"] = list(self._translated)
            data["frame_time"] = self._frame_time
            data["interpolation"] = self._interpolation
        keys = []
        for t, key, moved in zip(self._times, self._rotations, self._translations):
            entry = {"time": float(t), "rotations": {name: [float(x) for x in q] for name, q in zip(self._names, key)}}
            if self._translated:
                entry["translations"] = {name: [float(x) for x in v] for name, v in zip(self._translated, moved)}
            keys.append(entry)
        data["keys"] = keys
        return data

    def to_json(self) -> str:
        """The text :meth:`save` writes: :meth:`to_dict` with one quaternion per line."""
        data = self.to_dict()
        dump = json.dumps
        lines = [
            "{",
            f'  "format": {dump(data["format"])},',
            f'  "version": {data["version"]},',
            f'  "bones": {dump(data["bones"])},',
            f'  "loop_gap": {dump(data["loop_gap"])},',
        ]
        lines += [
            f"  {dump(field)}: {dump(data[field])},"
            for field in ("translated", "frame_time", "interpolation")
            if field in data
        ]
        lines.append('  "keys": [')
        for k, key in enumerate(data["keys"]):
            lines.append("    {")
            lines.append(f'      "time": {dump(key["time"])},')
            for field in ("rotations", "translations"):
                if field not in key:
                    continue
                lines.append(f'      "{field}": {{')
                entries = [f"        {dump(name)}: {dump(q)}" for name, q in key[field].items()]
                lines.append(",\n".join(entries))
                lines.append("      }," if field == "rotations" and "translations" in key else "      }")
            lines.append("    }," if k + 1 < len(data["keys"]) else "    }")
        lines += ["  ]", "}"]
        return "\n".join(lines) + "\n"

    def save(self, path) -> Path:
        """Write the animation as JSON, atomically (temporary file, then rename).

        The format (``docs/file_formats.md``)::

            {"format": "skinlab-animation", "version": 1 or 2,
             "bones": [name, ...], "loop_gap": seconds,
             "translated": [name, ...], "frame_time": seconds | null, "interpolation": str,
             "keys": [{"time": seconds, "rotations": {name: [s, x, y, z], ...},
                       "translations": {name: [x, y, z], ...}}, ...]}

        The fields ``translated``, ``frame_time``, ``interpolation`` and ``translations``
        exist in version 2 only.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        pathlib.Path
        """
        return atomic_write_text(path, self.to_json())

    @classmethod
    def from_dict(cls, data, source: str = "animation data", text: str | None = None) -> SkeletonAnimation:
        """Build an animation from :meth:`to_dict` output.

        Errors are ``ValueError`` naming ``source`` and, when ``text`` (the JSON text) is
        given, the line of the offending key or bone.
        """
        doc = JsonSource(source, text)
        doc.check_header(data, ANIMATION_FORMAT, ANIMATION_VERSIONS, "animation")
        missing = sorted({"bones", "loop_gap", "keys"} - set(data))
        if missing:
            doc.fail(f"missing fields {missing}")
        newer = sorted({"translated", "frame_time", "interpolation"} & set(data))
        if newer and data["version"] < 2:
            doc.fail(f"fields {newer} need version 2")
        bones, keys = data["bones"], data["keys"]
        if not isinstance(bones, list):
            doc.fail("'bones' must be a list of bone names")
        if not isinstance(keys, list):
            doc.fail("'keys' must be a list of keys")
        translated = data.get("translated", [])
        if not isinstance(translated, list):
            doc.fail("'translated' must be a list of bone names")
        try:
            animation = cls(
                bones,
                data["loop_gap"],
                translated=translated,
                frame_time=data.get("frame_time"),
                interpolation=data.get("interpolation", "slerp"),
            )
        except (TypeError, ValueError) as exc:
            doc.fail(str(exc))
        fields = {"time", "rotations", "translations"} if translated else {"time", "rotations"}
        previous = None
        for k, key in enumerate(keys):
            if not isinstance(key, dict) or set(key) != fields:
                wanted = "'time', 'rotations' and 'translations'" if translated else "'time' and 'rotations'"
                doc.fail(f"key {k} must be an object with exactly {wanted}", _key_offset(doc, k))
            try:
                time = check_real(key["time"], f"key {k} time", low=0.0)
            except (TypeError, ValueError) as exc:
                doc.fail(str(exc), _key_offset(doc, k))
            if previous is not None and time <= previous + TIME_TOLERANCE:
                problem = "duplicates" if abs(time - previous) <= TIME_TOLERANCE else "comes before"
                doc.fail(
                    f"key {k} time {time!r} {problem} the previous key's {previous!r}; "
                    "times must be strictly increasing",
                    _key_offset(doc, k),
                )
            previous = time
            rotations = key["rotations"]
            if not isinstance(rotations, dict):
                doc.fail(
                    f"key {k} 'rotations' must be an object mapping bone names to [s, x, y, z]", _key_offset(doc, k)
                )
            unknown = [name for name in rotations if name not in animation._index]
            if unknown:
                doc.fail(f"key {k} has rotations for unknown bones {unknown}", _key_offset(doc, k, unknown[0]))
            absent = [name for name in animation.names if name not in rotations]
            if absent:
                doc.fail(f"key {k} lacks rotations for bones {absent}", _key_offset(doc, k))
            for name in animation.names:
                q = rotations[name]
                if (
                    not isinstance(q, list)
                    or len(q) != 4
                    or not all(isinstance(x, numbers.Real) and not isinstance(x, bool) for x in q)
                ):
                    doc.fail(
                        f"key {k} bone {name!r}: rotation must be a list of 4 numbers [s, x, y, z], got {q!r}",
                        _key_offset(doc, k, name),
                    )
                if not all(math.isfinite(x) for x in q):
                    doc.fail(
                        f"key {k} bone {name!r}: rotation contains NaN or infinite values", _key_offset(doc, k, name)
                    )
                if math.sqrt(sum(x * x for x in q)) < _ZERO_NORM:
                    doc.fail(f"key {k} bone {name!r}: rotation is the zero quaternion", _key_offset(doc, k, name))
            moved = None
            if translated:
                moved = key["translations"]
                if not isinstance(moved, dict) or set(moved) != set(translated):
                    doc.fail(
                        f"key {k} 'translations' must map exactly the bones {translated} to [x, y, z]",
                        _key_offset(doc, k),
                    )
                for name in translated:
                    v = moved[name]
                    if (
                        not isinstance(v, list)
                        or len(v) != 3
                        or not all(
                            isinstance(x, numbers.Real) and not isinstance(x, bool) and math.isfinite(x) for x in v
                        )
                    ):
                        doc.fail(
                            f"key {k} bone {name!r}: translation must be a list of 3 finite numbers, got {v!r}",
                            _key_offset(doc, k, name),
                        )
                moved = [moved[name] for name in translated]
            animation.add_key_rotations(time, [rotations[name] for name in animation.names], translations=moved)
        return animation

    @classmethod
    def load(cls, path) -> SkeletonAnimation:
        """Read an animation written by :meth:`save`.

        Raises
        ------
        ValueError
            Malformed JSON, another format, an unknown version, unsorted or duplicate times,
            unknown or missing bones, bad quaternions; the message names the file and, where
            it can, the line.
        """
        data, text = read_json(path)
        return cls.from_dict(data, str(Path(path)), text)


def _key_offset(doc: JsonSource, key: int, bone: str | None = None) -> int | None:
    """Offset in ``doc`` of key ``key`` (its ``"time"`` field) or of ``bone``'s rotation within it."""
    offset = doc.find(r'"time"\s*:', key, doc.find(r'"keys"'))
    if bone is None:
        return offset
    found = doc.find(re.escape(json.dumps(bone)) + r"\s*:", 0, offset)
    return offset if found is None else found


# ------------------------------------------------------------------------- examples
class _Rig:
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


_HUMANOID_LIMBS = [
    f"{part}{side}" for side in ("_l", "_r") for part in ("upper_arm", "forearm", "thigh", "shin", "foot")
]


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
    _require_bones(skeleton, ["hips", "chest", *_HUMANOID_LIMBS], "walk_cycle")
    duration, n_keys = check_real(duration, "duration", positive=True), check_int(n_keys, "n_keys", low=2)
    stride = check_real(stride, "stride")
    rig = _Rig(skeleton)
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
    _require_bones(skeleton, ["hips", "chest", *_HUMANOID_LIMBS], "wave")
    duration, n_keys = check_real(duration, "duration", positive=True), check_int(n_keys, "n_keys", low=2)
    amplitude = check_real(amplitude, "amplitude")
    rig = _Rig(skeleton)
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
