"""Rotation curves beyond slerp: Hermite (glTF's CUBICSPLINE) and squad, and their angular velocity.

Piecewise slerp turns at constant angular speed inside a segment and changes speed and axis
abruptly at every key: the angular velocity jumps there (the curve is only C0). Two C1
curves through the same key quaternions ``q_k`` (w-first, made to lie in one hemisphere
along the track first, :func:`align_hemispheres`):

* **Hermite** (:func:`hermite`): glTF 2.0's CUBICSPLINE, the cubic Hermite spline in the four
  quaternion components with an in- and an out-tangent per key, normalized afterwards. When a
  track has no tangents, :func:`catmull_rom_tangents` takes them from the neighbouring keys
  (Catmull-Rom): ``m_k = (q_{k+1} - q_{k-1}) / (t_{k+1} - t_{k-1})`` inside, one-sided at the
  ends. The in- and out-tangent of a key are the same, so the curve's velocity, and after
  normalizing its angular velocity, is continuous at every key.
* **Squad** (Shoemake 1987, :func:`squad`): spherical quadrangle interpolation,
  ``squad(u) = slerp(slerp(q_k, q_{k+1}, u), slerp(s_k, s_{k+1}, u), 2u(1 - u))`` with the
  control points of :func:`squad_controls`,
  ``s_k = q_k exp(-(log(q_k^* q_{k+1}) + log(q_k^* q_{k-1})) / 4)``. It stays on the sphere
  (no normalizing) and is C1 at keys that are evenly spaced in time.

:func:`angular_velocity` and :func:`velocity_jumps` measure what the curves are for: the
angular velocity (rad/s, world frame: ``omega = 2 log(q(t + h) q(t)^*) / h``) just before and
just after each key.
"""

from __future__ import annotations

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.tracks import Track
from skinlab.core.validation import as_float_array, check_instance, check_real

__all__ = [
    "CURVES",
    "align_hemispheres",
    "log",
    "exp",
    "catmull_rom_tangents",
    "hermite",
    "squad_controls",
    "squad",
    "sample_squad",
    "angular_velocity",
    "velocity_jumps",
]

CURVES = ("slerp", "nlerp", "hermite", "squad")
"""Rotation curves through key quaternions this module and :mod:`skinlab.core.tracks` provide."""

_SMALL = 1e-12


def align_hemispheres(q) -> np.ndarray:
    """Key quaternions with signs flipped so that each lies in the hemisphere of the one before.

    Parameters
    ----------
    q : array_like, shape (k, ..., 4)
        w-first quaternions along axis 0 (the keys), any tracks after it.

    Returns
    -------
    numpy.ndarray, shape like ``q``
        The same rotations, with ``q_k . q_{k+1} >= 0`` for every k (a spline through them takes
        the short way).
    """
    q = as_float_array(q, "q", last_dim=4).copy()
    for k in range(1, len(q)):
        flip = np.sum(q[k] * q[k - 1], axis=-1) < 0
        q[k][flip] *= -1.0
    return q


def log(q) -> np.ndarray:
    """Logarithm of unit quaternions: ``(theta / 2) * axis`` for a turn by ``theta``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        w-first unit quaternions.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        The vector part of ``log q`` (its scalar part is 0 for unit quaternions).
    """
    q = np.asarray(q, dtype=float)
    w, v = np.clip(q[..., 0], -1.0, 1.0), q[..., 1:]
    sin_half = np.linalg.norm(v, axis=-1)
    half = np.arctan2(sin_half, w)
    scale = np.where(sin_half > _SMALL, half / np.where(sin_half > _SMALL, sin_half, 1.0), 1.0)
    return v * scale[..., None]


def exp(v) -> np.ndarray:
    """Exponential of pure quaternions ``(0, v)``: the unit quaternion ``(cos |v|, sin |v| v / |v|)``.

    Parameters
    ----------
    v : array_like, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        w-first unit quaternions; :func:`log` inverts it for ``|v| < pi``.
    """
    v = np.asarray(v, dtype=float)
    angle = np.linalg.norm(v, axis=-1)
    scale = np.where(angle > _SMALL, np.sin(angle) / np.where(angle > _SMALL, angle, 1.0), 1.0)
    return np.concatenate([np.cos(angle)[..., None], v * scale[..., None]], axis=-1)


def catmull_rom_tangents(times, values) -> np.ndarray:
    """Hermite tangents from the neighbouring keys (Catmull-Rom), in value units per second.

    Parameters
    ----------
    times : array_like, shape (k,)
        Key times in seconds, increasing, k >= 2.
    values : array_like, shape (k, ..., d)
        Key values (quaternions already :func:`align_hemispheres`-ed, or translations).

    Returns
    -------
    numpy.ndarray, shape like ``values``
        ``m_k = (v_{k+1} - v_{k-1}) / (t_{k+1} - t_{k-1})`` for the inner keys, the one-sided
        difference at the first and last; use it as both the in- and the out-tangent (C1).
    """
    times = as_float_array(times, "times", ndim=1)
    values = as_float_array(values, "values")
    if len(times) < 2 or values.shape[0] != len(times):
        raise ValueError(f"values: expected one value per key time and at least 2 keys, got {values.shape}")
    tangents = np.empty_like(values)
    shape = (-1,) + (1,) * (values.ndim - 1)
    tangents[1:-1] = (values[2:] - values[:-2]) / (times[2:] - times[:-2]).reshape(shape)
    tangents[0] = (values[1] - values[0]) / (times[1] - times[0])
    tangents[-1] = (values[-1] - values[-2]) / (times[-1] - times[-2])
    return tangents


def _cubic(track: Track) -> Track:
    if track.interpolation == "cubic" or track.n_keys < 2:
        return track
    values = track.values
    if track.kind == "rotation":
        values = align_hemispheres(values)
    tangents = catmull_rom_tangents(track.times, values)
    return Track(track.times, values, "cubic", tangents, tangents)


def hermite(animation: SkeletonAnimation) -> SkeletonAnimation:
    """The animation with every track a glTF CUBICSPLINE through its keys, tangents by Catmull-Rom.

    Parameters
    ----------
    animation : SkeletonAnimation
        Any animation; its tracks that are already cubic keep their own tangents.

    Returns
    -------
    SkeletonAnimation
        The same bones, key times, loop gap and frame time; rotation tracks through the same
        rotations (aligned to one hemisphere along each track), C1 at every key. It saves to
        glTF as CUBICSPLINE samplers.
    """
    check_instance(animation, "animation", SkeletonAnimation)
    rotations = {name: _cubic(animation.rotation_track(name)) for name in animation.names}
    translations = {name: _cubic(animation.translation_track(name)) for name in animation.translated}
    return SkeletonAnimation.from_tracks(
        animation.names,
        rotations,
        translations,
        loop_gap=animation.loop_gap,
        frame_time=animation.frame_time,
        interpolation=animation.interpolation,
    )


def squad_controls(q) -> np.ndarray:
    """Shoemake's inner control points ``s_k`` for squad through keys ``q``.

    Parameters
    ----------
    q : array_like, shape (k, ..., 4)
        Key quaternions along axis 0, :func:`align_hemispheres`-ed.

    Returns
    -------
    numpy.ndarray, shape like ``q``
        ``s_k = q_k exp(-(log(q_k^* q_{k+1}) + log(q_k^* q_{k-1})) / 4)`` for the inner keys;
        ``s_0 = q_0`` and ``s_{k-1} = q_{k-1}`` at the ends.
    """
    q = as_float_array(q, "q", last_dim=4)
    s = q.copy()
    if len(q) > 2:
        inverse = quat.conjugate(q[1:-1])
        after = log(quat.multiply(inverse, q[2:]))
        before = log(quat.multiply(inverse, q[:-2]))
        s[1:-1] = quat.multiply(q[1:-1], exp(-(after + before) / 4.0))
    return s


def squad(q0, q1, s0, s1, u) -> np.ndarray:
    """Spherical quadrangle interpolation between keys ``q0`` and ``q1`` with controls ``s0``, ``s1``.

    Parameters
    ----------
    q0, q1, s0, s1 : array_like, shape (..., 4)
        The segment's keys and their :func:`squad_controls`.
    u : array_like, shape (...)
        Fraction of the segment, in [0, 1].

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``slerp(slerp(q0, q1, u), slerp(s0, s1, u), 2u(1 - u))``.
    """
    u = np.asarray(u, dtype=float)
    return quat.slerp(quat.slerp(q0, q1, u), quat.slerp(s0, s1, u), 2.0 * u * (1.0 - u))


def sample_squad(times, q, t, controls=None) -> np.ndarray:
    """Squad through keys ``q`` at ``times``, evaluated at ``t`` (clamped outside the keys).

    Parameters
    ----------
    times : array_like, shape (k,)
        Key times, increasing (evenly spaced for a C1 curve).
    q : array_like, shape (k, m, 4)
        ``m`` tracks' key quaternions.
    t : array_like, shape (n,)
        Seconds.
    controls : array_like, shape (k, m, 4), optional
        :func:`squad_controls` of ``q``, computed once for many calls; ``q`` must then be
        :func:`align_hemispheres`-ed already.

    Returns
    -------
    numpy.ndarray, shape (n, m, 4)
        w-first unit quaternions.
    """
    times = as_float_array(times, "times", ndim=1)
    t = as_float_array(t, "t", ndim=1)
    if controls is None:
        q = align_hemispheres(q)
        s = squad_controls(q)
    else:
        q, s = np.asarray(q, dtype=float), np.asarray(controls, dtype=float)
    k0 = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    u = np.clip((t - times[k0]) / (times[k0 + 1] - times[k0]), 0.0, 1.0)
    u = np.broadcast_to(u[:, None], (len(t), q.shape[1]))
    return squad(q[k0], q[k0 + 1], s[k0], s[k0 + 1], u)


def angular_velocity(rotations, dt: float) -> np.ndarray:
    """Angular velocity between successive samples of a rotation, world frame.

    Parameters
    ----------
    rotations : array_like, shape (n, ..., 4)
        w-first unit quaternions sampled ``dt`` seconds apart.
    dt : float
        Seconds between samples.

    Returns
    -------
    numpy.ndarray, shape (n - 1, ..., 3)
        ``2 log(q_{i+1} q_i^*) / dt`` in rad/s (the sign of ``q`` does not matter).
    """
    q = as_float_array(rotations, "rotations", last_dim=4)
    dt = check_real(dt, "dt", positive=True)
    step = quat.multiply(q[1:], quat.conjugate(q[:-1]))
    step = np.where(step[..., :1] < 0, -step, step)
    return 2.0 * log(step) / dt


def velocity_jumps(sample, key_times, h: float = 1e-4) -> np.ndarray:
    """How much the angular velocity of a curve jumps at each inner key.

    Parameters
    ----------
    sample : callable
        ``sample(t)`` with ``t`` of shape (n,) returns rotations of shape (n, ..., 4).
    key_times : array_like, shape (k,)
        The keys; the first and the last are left out (one side only).
    h : float
        The one-sided difference step, seconds (well below the key spacing).

    Returns
    -------
    numpy.ndarray, shape (k - 2, ...)
        ``|omega(t_k, t_k + h) - omega(t_k - h, t_k)|`` in rad/s: finite for slerp, O(h) for a
        C1 curve.
    """
    inner = as_float_array(key_times, "key_times", ndim=1)[1:-1]
    h = check_real(h, "h", positive=True)
    t = np.stack([inner - h, inner, inner + h], axis=1).reshape(-1)
    q = np.asarray(sample(t)).reshape((len(inner), 3) + np.shape(sample(t[:1]))[1:])
    before = angular_velocity(np.moveaxis(q[:, :2], 1, 0), h)[0]
    after = angular_velocity(np.moveaxis(q[:, 1:], 1, 0), h)[0]
    return np.linalg.norm(after - before, axis=-1)
