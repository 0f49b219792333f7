"""Weighted averages of more than two rotations, done on the sphere.

Per-component lerp of quaternions is wrong twice: ``q`` and ``-q`` are the same rotation, so a
plain sum can cancel, and the sum leaves the sphere. The methods here, for ``m`` w-first unit
quaternions ``q_i`` with weights ``w_i >= 0``:

* ``"markley"``: Markley, Cheng, Crassidis and Oshman (2007), "Averaging quaternions": the
  unit ``q`` that minimises ``sum_i w_i |R(q) - R(q_i)|_F^2`` (the chordal L2 mean) is the
  eigenvector of the largest eigenvalue of ``M = sum_i w_i q_i q_i^T``. ``q_i q_i^T`` does
  not change with the sign of ``q_i``, so no hemisphere alignment is needed. Solved exactly
  with ``numpy.linalg.eigh``.
* ``"power"``: the same eigenvector by power iteration, ``v <- M v / |M v|`` with
  ``M v = sum_i w_i (q_i . v) q_i``, started from the hemisphere-aligned sum: a few
  multiply-adds per step instead of a 4x4 eigen-solve per bone (what the mixer uses).
* ``"normalized"``: the hemisphere-aligned weighted sum, normalized (the first power step):
  an approximation, exact for two rotations of equal weight.
* ``"geodesic"``: the Karcher mean, minimising ``sum_i w_i angle(q, q_i)^2``, by the iteration
  ``q <- q exp(sum_i w_i log(q^* q_i))`` until the step is below 1e-13 rad: the exact
  average on the rotation group, against which :func:`average_error` measures the others.
"""

from __future__ import annotations

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.motion.curves import exp, log
from skinlab.core.validation import as_float_array, check_choice, check_int

__all__ = ["AVERAGE_METHODS", "POWER_STEPS", "average", "average_error", "power_average"]

AVERAGE_METHODS = ("markley", "power", "normalized", "geodesic")
"""The names :func:`average` takes (module documentation)."""

POWER_STEPS = 2
"""Power-iteration steps of ``"power"`` (each one shrinks the error by the eigenvalue ratio)."""


def _aligned_sum(q: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``sum_i w_i q_i`` with each ``q_i`` flipped into the hemisphere of the first."""
    signs = np.where(np.sum(q * q[:1], axis=-1) < 0, -1.0, 1.0)
    return np.sum((w * signs)[..., None] * q, axis=0)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.sqrt(np.sum(v * v, axis=-1, keepdims=True))


def power_average(q: np.ndarray, w: np.ndarray, steps: int = POWER_STEPS) -> np.ndarray:
    """Markley's average by power iteration, unchecked (the mixer's kernel; :func:`average` checks).

    Parameters
    ----------
    q : numpy.ndarray, shape (m, n, 4)
        Quaternions (w-first; unit, or close to it: the iteration normalizes).
    w : numpy.ndarray, shape (m, n)
        Weights >= 0, summing to 1 per track.
    steps : int
        Power-iteration steps after the hemisphere-aligned sum.

    Returns
    -------
    numpy.ndarray, shape (n, 4)
        Unit quaternions (sign as found).
    """
    v = _unit(_aligned_sum(q, w))
    for _ in range(steps):
        v = _unit(np.sum((w * np.sum(q * v, axis=-1))[..., None] * q, axis=0))
    return v


def _geodesic(q: np.ndarray, w: np.ndarray, max_steps: int = 100) -> np.ndarray:
    mean = _unit(_aligned_sum(q, w))
    for _ in range(max_steps):
        relative = quat.multiply(quat.conjugate(mean)[None], q)
        relative = np.where(relative[..., :1] < 0, -relative, relative)
        step = np.einsum("m...,m...i->...i", w, log(relative))
        mean = _unit(quat.multiply(mean, exp(step)))
        if np.max(np.linalg.norm(step, axis=-1)) < 1e-13:
            break
    return mean


def average(quaternions, weights=None, method: str = "markley", steps: int = POWER_STEPS) -> np.ndarray:
    """The weighted average of rotations, per track.

    Parameters
    ----------
    quaternions : array_like, shape (m, ..., 4)
        ``m`` rotations (w-first) to average, for any tracks after axis 0 (e.g. bones).
    weights : array_like, shape (m,) or (m, ...), optional
        Non-negative, not all zero per track; normalized here. Default: equal.
    method : {"markley", "power", "normalized", "geodesic"}
        The module documentation's methods.
    steps : int
        Power-iteration steps for ``"power"``.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        w-first unit quaternions, the sign with ``w >= 0``.
    """
    q = quat.normalize(as_float_array(quaternions, "quaternions", last_dim=4))
    w = np.ones(q.shape[:1]) if weights is None else as_float_array(weights, "weights")
    if w.shape[0] != q.shape[0] or np.any(w < 0):
        raise ValueError(f"weights: expected {q.shape[0]} non-negative weights (one per rotation), got {w.shape}")
    w = np.broadcast_to(w.reshape(w.shape + (1,) * (q.ndim - 1 - w.ndim)), q.shape[:-1])
    total = w.sum(axis=0)
    if np.any(total <= 0):
        raise ValueError("weights: every track needs a positive total weight")
    w = w / total
    method = check_choice(method, "method", AVERAGE_METHODS)
    if method == "markley":
        matrix = np.einsum("m...,m...i,m...j->...ij", w, q, q)
        mean = np.linalg.eigh(matrix)[1][..., -1]
    elif method == "power":
        flat = (q.shape[0], -1, 4)
        mean = power_average(q.reshape(flat), w.reshape(flat[:2]), check_int(steps, "steps", low=0)).reshape(
            q.shape[1:]
        )
    elif method == "normalized":
        mean = _unit(_aligned_sum(q, w))
    else:
        mean = _geodesic(q, w)
    return np.where(mean[..., :1] < 0, -mean, mean)


def average_error(quaternions, weights=None, method: str = "markley") -> np.ndarray:
    """Angle in radians between ``method``'s average and the exact geodesic (Karcher) mean.

    Parameters
    ----------
    quaternions, weights
        As in :func:`average`.
    method : str
        One of :data:`AVERAGE_METHODS`.

    Returns
    -------
    numpy.ndarray, shape (...)
        Per track.
    """
    exact = average(quaternions, weights, "geodesic")
    found = average(quaternions, weights, method)
    relative = quat.multiply(quat.conjugate(exact), found)
    return 2.0 * np.arctan2(np.linalg.norm(relative[..., 1:], axis=-1), np.abs(relative[..., 0]))
