"""Animation tracks: one channel of one bone, with its own key times and interpolation.

A :class:`Track` holds the keys of one bone's rotation or translation: key times (seconds,
strictly increasing, >= 0), one value per key (a w-first unit quaternion ``(s, x, y, z)`` for a
rotation, the head ``(x, y, z)`` in the parent's joint frame for a translation) and how the
value moves between two keys. :class:`~skinlab.SkeletonAnimation` keeps one track per bone and
channel; tracks of hand-set key poses share their times, tracks imported from a glTF file keep
the file's timing channel by channel.

Sampling is clamped: before the first key a track gives its first value, after the last key its
last. Between keys ``k`` and ``k + 1``, at the fraction ``u = (t - t_k) / (t_{k+1} - t_k)``:

* ``"step"``: the value of key ``k`` until ``t_{k+1}`` (glTF's STEP).
* ``"slerp"``: rotations along the shorter great arc at constant angular speed (glTF's LINEAR
  for rotations); translations linearly.
* ``"nlerp"``: rotations ``normalize((1 - u) q_k + u q_{k+1}')`` with ``q_{k+1}'`` the sign of
  ``q_{k+1}`` nearer ``q_k``; translations linearly.
* ``"linear"``: rotations ``normalize((1 - u) q_k + u q_{k+1})`` without the sign flip (the
  long way round when the keys lie in opposite hemispheres; where the blend is zero the
  earlier key); translations linearly (glTF's LINEAR for translations).
* ``"cubic"``: glTF 2.0's CUBICSPLINE, the cubic Hermite spline through the key values with
  an in-tangent ``a_k`` and an out-tangent ``b_k`` per key (units per second)::

      p(u) = (2u^3 - 3u^2 + 1) v_k + (u^3 - 2u^2 + u) dt b_k
             + (-2u^3 + 3u^2) v_{k+1} + (u^3 - u^2) dt a_{k+1},      dt = t_{k+1} - t_k

  normalized afterwards for rotations (the specification's rule). Where a rotation spline
  passes through zero (keys ``q`` and ``-q`` with zero tangents) or overflows, it has no
  direction: there the segment gives the two keys' ``"nlerp"`` (:data:`SPLINE_ZERO`), so sampling
  never returns NaN. Quaternion tangents are w-first like the values.
* ``None``: the track follows the interpolation of the animation that holds it.
"""

from __future__ import annotations

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.validation import as_float_array, check_choice

__all__ = ["Track", "TRACK_INTERPOLATIONS", "TIME_TOLERANCE", "SPLINE_ZERO", "check_key_times"]

TRACK_INTERPOLATIONS = ("slerp", "nlerp", "linear", "step", "cubic")
"""Interpolations a :class:`Track` may carry (``None``: its animation's)."""

TIME_TOLERANCE = 1e-9
"""Key times closer than this (seconds) are the same key."""

_ZERO_NORM = 1e-12

SPLINE_ZERO = 1e-9
"""Where a cubic rotation spline's value is smaller than this times its keys' largest component
it is rounding, not a direction: sampling gives the keys' nlerp there (never NaN)."""


def check_key_times(times: np.ndarray) -> None:
    """Raise ``ValueError`` unless key ``times`` are >= 0 and increase by more than :data:`TIME_TOLERANCE`.

    Parameters
    ----------
    times : numpy.ndarray, shape (k,)
        Key times in seconds, float.

    Raises
    ------
    ValueError
        Naming ``times`` and the first keys that are negative, duplicate or unsorted.
    """
    if np.any(times < 0):
        raise ValueError(f"times: key times must not be negative, got {float(times[np.argmax(times < 0)])!r}")
    steps = np.diff(times)
    if np.any(steps <= TIME_TOLERANCE):
        k = int(np.argmax(steps <= TIME_TOLERANCE))
        problem = "duplicate" if abs(steps[k]) <= TIME_TOLERANCE else "unsorted"
        raise ValueError(
            f"times: {problem} key times {float(times[k])!r} and {float(times[k + 1])!r} at keys {k} and "
            f"{k + 1}; times must be strictly increasing"
        )


class Track:
    """The keys of one channel (rotation or translation) of one bone.

    Parameters
    ----------
    times : array_like, shape (k,)
        Key times in seconds, strictly increasing (further apart than :data:`TIME_TOLERANCE`),
        >= 0; at least one key.
    values : array_like, shape (k, 4) or (k, 3)
        One w-first quaternion ``(s, x, y, z)`` per key for a rotation track (normalized here,
        except for a cubic track, whose spline runs through the values as given and is
        normalized afterwards, as glTF specifies; zero quaternions raise ``ValueError``), or one
        ``(x, y, z)`` per key for a translation track.
    interpolation : {"slerp", "nlerp", "linear", "step", "cubic"}, optional
        How the value moves between keys (module documentation); ``None`` follows the
        animation that holds the track.
    in_tangents, out_tangents : array_like, shape (k, 4) or (k, 3), optional
        The Hermite tangents ``a_k`` and ``b_k`` (value per second, w-first for rotations);
        required for ``"cubic"`` and only allowed with it.
    validate : bool
        ``False`` skips the checks, the normalizing and the copies, for arrays a file reader
        has checked itself (as trimesh's ``process=False``). The caller then promises:
        ``times`` a float64 array (k,), k >= 1, >= 0 and increasing by more than
        :data:`TIME_TOLERANCE`; ``values`` a float64 array (k, 4) of unit w-first quaternions
        (any non-zero ones for ``"cubic"``) or (k, 3); ``interpolation`` one of the names
        above or ``None``; tangents float64 arrays shaped like ``values`` exactly when
        ``"cubic"``. The track keeps those very arrays and makes them read-only (arrays may be
        shared between tracks).

    Examples
    --------
    >>> import numpy as np
    >>> track = Track([0.0, 2.0], [[0.0, 0.0, 0.0], [2.0, 4.0, 0.0]], "linear")
    >>> track.sample([-1.0, 0.5, 3.0])  # clamped before the first key and after the last
    array([[0. , 0. , 0. ],
           [0.5, 1. , 0. ],
           [2. , 4. , 0. ]])
    """

    __slots__ = ("_times", "_values", "_interpolation", "_in", "_out")

    def __init__(self, times, values, interpolation=None, in_tangents=None, out_tangents=None, *, validate=True):
        if not validate:
            self._set(times, values, interpolation, in_tangents, out_tangents)
            return
        times = as_float_array(times, "times", ndim=1).copy()  # copied: the track's arrays become read-only
        if len(times) == 0:
            raise ValueError("times: a track needs at least one key")
        check_key_times(times)
        values = as_float_array(values, "values", ndim=2).copy()
        if values.shape[0] != len(times) or values.shape[1] not in (3, 4):
            raise ValueError(
                f"values: expected shape ({len(times)}, 4) for rotations or ({len(times)}, 3) for translations "
                f"(one per key), got {values.shape}"
            )
        if values.shape[1] == 4:
            zero = ~np.any(values != 0.0, axis=1)
            if np.any(zero):
                raise ValueError(f"values: the quaternion of key {int(np.argmax(zero))} is zero")
        if interpolation is not None:
            interpolation = check_choice(interpolation, "interpolation", TRACK_INTERPOLATIONS)
        if values.shape[1] == 4 and interpolation != "cubic":
            values = quat.normalize(values, "values")
        tangents = []
        for name, given in (("in_tangents", in_tangents), ("out_tangents", out_tangents)):
            if interpolation != "cubic":
                if given is not None:
                    raise ValueError(f"{name}: only a 'cubic' track has tangents")
                continue
            if given is None:
                raise ValueError(f"{name}: a 'cubic' track needs in_tangents and out_tangents")
            given = as_float_array(given, name, ndim=2).copy()
            if given.shape != values.shape:
                raise ValueError(f"{name}: expected shape {values.shape} (one per key, like values), got {given.shape}")
            tangents.append(given)
        self._set(times, values, interpolation, *(tangents or (None, None)))

    def _set(self, times, values, interpolation, in_tangents, out_tangents) -> None:
        for array in (times, values, in_tangents, out_tangents):
            if array is not None and array.flags.writeable:
                array.flags.writeable = False
        self._times, self._values, self._interpolation = times, values, interpolation
        self._in, self._out = in_tangents, out_tangents

    # ------------------------------------------------------------------ properties
    @property
    def times(self) -> np.ndarray:
        """Key times in seconds, shape (k,), read-only."""
        return self._times

    @property
    def values(self) -> np.ndarray:
        """Key values, shape (k, 4) w-first quaternions (unit unless cubic) or (k, 3) translations, read-only."""
        return self._values

    def points(self, method: str) -> np.ndarray:
        """The values ``method`` interpolates: as stored, but normalized for a cubic rotation
        track sampled without its spline."""
        if method == "cubic" or self._interpolation != "cubic" or self._values.shape[1] == 3:
            return self._values
        return quat.normalize(self._values, "values")

    @property
    def in_tangents(self):
        """The Hermite in-tangents ``a_k``, shape like :attr:`values` (``None`` unless cubic)."""
        return self._in

    @property
    def out_tangents(self):
        """The Hermite out-tangents ``b_k``, shape like :attr:`values` (``None`` unless cubic)."""
        return self._out

    @property
    def interpolation(self):
        """The track's own interpolation, or ``None`` (its animation's)."""
        return self._interpolation

    @property
    def kind(self) -> str:
        """``"rotation"`` (4 components) or ``"translation"`` (3)."""
        return "rotation" if self._values.shape[1] == 4 else "translation"

    @property
    def n_keys(self) -> int:
        """Number of keys."""
        return len(self._times)

    def __repr__(self) -> str:
        span = f"{self._times[0]:g}" if self.n_keys == 1 else f"{self._times[0]:g}..{self._times[-1]:g}"
        how = self._interpolation or "the animation's interpolation"
        keys = f"{self.n_keys} key" + ("s" if self.n_keys != 1 else "")
        return f"Track({self.kind}, {keys} in {span} s, {how})"

    # -------------------------------------------------------------------- sampling
    def sample(self, time, interpolation: str | None = None) -> np.ndarray:
        """The track's value at ``time``, clamped outside its keys.

        Parameters
        ----------
        time : float or array_like, shape (...)
            Seconds, any finite value.
        interpolation : str, optional
            Default the track's own, or ``"slerp"`` for a track without one; ``"cubic"`` only
            for a track with tangents.

        Returns
        -------
        numpy.ndarray, shape (..., 4) or (..., 3)
            w-first unit quaternions or translations.
        """
        t = as_float_array(time, "time")
        if interpolation is not None:
            check_choice(interpolation, "interpolation", TRACK_INTERPOLATIONS)
        method = self.method(interpolation, "slerp")
        values = self.points(method)[:, None]
        out = evaluate(self._times, values, _tangent(self._in), _tangent(self._out), method, t.ravel())
        return out[:, 0].reshape(t.shape + (self._values.shape[1],))

    def method(self, override: str | None, default: str) -> str:
        """The interpolation used: ``override``, else the track's own, else ``default``."""
        method = override or self._interpolation or default
        if method == "cubic" and self._in is None:
            raise ValueError("interpolation: 'cubic' needs a track with tangents")
        return method

    # --------------------------------------------------------------------- editing
    def key_index(self, time: float):
        """Index of the key at ``time`` (within :data:`TIME_TOLERANCE`), or ``None``."""
        close = np.nonzero(np.abs(self._times - time) <= TIME_TOLERANCE)[0]
        return int(close[0]) if close.size else None


def _tangent(array):
    return None if array is None else array[:, None]


def blend(v0, v1, u, method: str, b0=None, a1=None, dt=None) -> np.ndarray:
    """Interpolate between key values ``v0`` and ``v1`` at fractions ``u`` (the module's formulas).

    Parameters
    ----------
    v0, v1 : numpy.ndarray, shape (n, m, 4) or (n, m, 3)
        ``m`` tracks' values at the segment's two keys for each of ``n`` times; 4 components
        are w-first unit quaternions.
    u : numpy.ndarray, shape (n,)
        Fraction into the segment, in [0, 1].
    method : {"slerp", "nlerp", "linear", "step", "cubic"}
    b0, a1 : numpy.ndarray, shape like ``v0``, optional
        For ``"cubic"``: the out-tangent of the first key and the in-tangent of the second.
    dt : numpy.ndarray, shape (n,), optional
        For ``"cubic"``: the segment's length in seconds.

    Returns
    -------
    numpy.ndarray, shape like ``v0``
    """
    rotation = v0.shape[-1] == 4
    if method == "step":
        return np.where((u >= 1.0)[:, None, None], v1, v0)
    if method == "cubic":
        if not rotation:
            return _hermite(v0, b0, v1, a1, u, dt)
        with np.errstate(over="ignore", invalid="ignore"):  # an overflowing rotation spline falls back
            out = _hermite(v0, b0, v1, a1, u, dt)
        return _spline_rotation(out, v0, v1, u)
    if not rotation:
        return v0 + u[:, None, None] * (v1 - v0)
    fraction = np.broadcast_to(u[:, None], v0.shape[:-1])
    if method == "slerp":
        return quat.slerp(v0, v1, fraction)
    if method == "nlerp":
        return quat.nlerp(v0, v1, fraction)
    mixed = (1.0 - fraction[..., None]) * v0 + fraction[..., None] * v1
    length = np.linalg.norm(mixed, axis=-1, keepdims=True)
    return np.where(length > _ZERO_NORM, mixed / np.where(length > _ZERO_NORM, length, 1.0), v0)


def _hermite(v0, b0, v1, a1, u, dt) -> np.ndarray:
    """The cubic Hermite spline of the module's formula at fractions ``u`` (n,) of segments ``dt`` (n,)."""
    u, dt = u[:, None, None], dt[:, None, None]
    u2, u3 = u * u, u * u * u
    return (2 * u3 - 3 * u2 + 1) * v0 + (u3 - 2 * u2 + u) * dt * b0 + (-2 * u3 + 3 * u2) * v1 + (u3 - u2) * dt * a1


def _spline_rotation(out, v0, v1, u) -> np.ndarray:
    """A cubic rotation spline's points ``out`` normalized; where the spline passes through zero
    (keys ``q`` and ``-q`` with zero tangents), comes within rounding of it (below
    :data:`SPLINE_ZERO` of its keys' size) or overflows, the keys' :func:`~skinlab.core.quaternion.nlerp`
    (which takes the nearer sign of the second key) instead of a NaN."""
    scale = np.max(np.abs(out), axis=-1, keepdims=True)
    size = np.maximum(np.max(np.abs(v0), axis=-1, keepdims=True), np.max(np.abs(v1), axis=-1, keepdims=True))
    good = np.isfinite(scale) & (scale > SPLINE_ZERO * size)
    unit = np.where(good, out, 1.0) / np.where(good, scale, 1.0)
    unit = unit / np.linalg.norm(unit, axis=-1, keepdims=True)
    if np.all(good):
        return unit
    fraction = np.broadcast_to(u[:, None], v0.shape[:-1])
    return np.where(good, unit, quat.nlerp(v0, v1, fraction))


def evaluate(times, values, in_tangents, out_tangents, method: str, t) -> np.ndarray:
    """Tracks sharing key ``times`` evaluated at ``t``, clamped outside their keys.

    Parameters
    ----------
    times : numpy.ndarray, shape (k,)
    values : numpy.ndarray, shape (k, m, 4) or (k, m, 3)
        ``m`` tracks' key values (w-first unit quaternions or translations).
    in_tangents, out_tangents : numpy.ndarray, shape like ``values``, or None
        Needed for ``"cubic"``.
    method : {"slerp", "nlerp", "linear", "step", "cubic"}
    t : numpy.ndarray, shape (n,)
        Seconds.

    Returns
    -------
    numpy.ndarray, shape (n, m, 4) or (n, m, 3)
    """
    if len(times) == 1:
        value = values[0]
        if method == "cubic" and value.shape[-1] == 4:  # a spline's rotation values are normalized after
            value = quat.normalize(value, "values")
        return np.broadcast_to(value, (len(t),) + values.shape[1:]).copy()
    k0 = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    k1 = k0 + 1
    dt = times[k1] - times[k0]
    u = np.clip((t - times[k0]) / dt, 0.0, 1.0)
    if method == "cubic":
        return blend(values[k0], values[k1], u, method, out_tangents[k0], in_tangents[k1], dt)
    return blend(values[k0], values[k1], u, method)
