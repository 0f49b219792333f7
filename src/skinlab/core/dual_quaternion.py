"""Dual quaternion skinning (Kavan, Collins, Žára and O'Sullivan 2007), the fix for the
candy-wrapper collapse the thesis lists among linear blend skinning's weaknesses (thesis section 4.2).

Linear blend skinning averages already-transformed positions; at a 180 degree twist two
opposite rotations average to a point. Dual quaternion skinning averages the bones' rigid
transforms instead, as unit dual quaternions, and applies the blended (renormalized)
transform to the rest vertex, so every vertex moves rigidly and the limb keeps its thickness.

A dual quaternion is stored as a float64 array ``(..., 8)``: the real part
``(s, x, y, z)`` in ``[..., :4]`` and the dual part in ``[..., 4:]``, both w-first like
:mod:`skinlab.quaternion`. The rigid motion "rotate by the unit quaternion ``r``, then
translate by ``t``" is ``r + ε (1/2) (0, t) r``.

For bone ``b`` with bind orientation ``q_bind``, bind head ``h_bind``, posed orientation
``q_pose`` and posed head ``h_pose``, the rest-to-pose motion is::

    r_b = q_pose * conjugate(q_bind)
    t_b = h_pose - rotate(h_bind, r_b)        (so the bind head lands on the posed head)

Per vertex with influences ``i`` (bone ``b_i``, weight ``w_i``)::

    c = Σ_i w_i s_i dq(b_i),   s_i = sign(real(b_i) . real(b_0))   (hemisphere check)
    c = c / |real(c)|
    p' = apply(c, p_rest),   n' = rotate(n_rest, real(c))

This module is the algebra; the skinning itself is :func:`skinlab.core.skinning.skin_dqs`
(fast) beside :func:`skinlab.core.skinning.skin_dqs_reference` (these functions composed).
"""

from __future__ import annotations

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core import quaternion as quat
from skinlab.core.binding import check_pose_matches
from skinlab.core.skeleton import Pose
from skinlab.core.validation import as_float_array

__all__ = [
    "bone_dual_quaternions",
    "blend_dual_quaternions",
    "dual_quaternion_from_rotation_translation",
    "dual_quaternion_to_rotation_translation",
    "dual_quaternion_multiply",
    "dual_quaternion_normalize",
    "dual_quaternion_apply",
]

_ZERO_NORM = 1e-12


def _as_dual(dq, name: str = "dq") -> np.ndarray:
    return as_float_array(dq, name, last_dim=8)


def _pure(v: np.ndarray) -> np.ndarray:
    return np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)


def dual_quaternion_from_rotation_translation(rotation, translation) -> np.ndarray:
    """Unit dual quaternion of "rotate by ``rotation``, then translate by ``translation``".

    Parameters
    ----------
    rotation : array_like, shape (..., 4)
        w-first quaternions ``(s, x, y, z)``; normalized here.
    translation : array_like, shape (..., 3)
        ``(x, y, z)``. Leading axes broadcast with ``rotation``.

    Returns
    -------
    numpy.ndarray, shape (..., 8)
        ``[r, (1/2) (0, t) r]``: real part ``[..., :4]``, dual part ``[..., 4:]``.
    """
    r = quat.normalize(rotation, "rotation")
    t = as_float_array(translation, "translation", last_dim=3)
    r, t = _broadcast(r, t)
    dual = 0.5 * quat.multiply(_pure(t), r)
    return np.concatenate([r, dual], axis=-1)


def _broadcast(r: np.ndarray, t: np.ndarray):
    lead = np.broadcast_shapes(r.shape[:-1], t.shape[:-1])
    return np.broadcast_to(r, lead + (4,)), np.broadcast_to(t, lead + (3,))


def dual_quaternion_to_rotation_translation(dq):
    """Rotation and translation of a dual quaternion (normalized first).

    Parameters
    ----------
    dq : array_like, shape (..., 8)
        Real part ``[..., :4]``, dual part ``[..., 4:]``, any non-zero real part.

    Returns
    -------
    rotation : numpy.ndarray, shape (..., 4)
        Unit w-first quaternion.
    translation : numpy.ndarray, shape (..., 3)
        ``2 (dual * conjugate(real))``'s vector part, after normalizing.
    """
    dq = dual_quaternion_normalize(dq)
    return dq[..., :4], kernels.dual_translation(dq)


def dual_quaternion_multiply(a, b) -> np.ndarray:
    """Dual quaternion product ``a b`` (apply ``b`` first, then ``a``).

    Parameters
    ----------
    a, b : array_like, shape (..., 8)

    Returns
    -------
    numpy.ndarray, shape (..., 8)
        ``[a_r b_r, a_r b_d + a_d b_r]``.
    """
    a = _as_dual(a, "a")
    b = _as_dual(b, "b")
    real = quat.multiply(a[..., :4], b[..., :4])
    dual = quat.multiply(a[..., :4], b[..., 4:]) + quat.multiply(a[..., 4:], b[..., :4])
    return np.concatenate([real, dual], axis=-1)


def dual_quaternion_normalize(dq) -> np.ndarray:
    """Divide by the norm of the real part (the step after blending).

    The result's real part is a unit quaternion; its dual part is scaled by the same factor.
    The component of the dual part along the real part (which a blend can introduce) is left
    in place: :func:`dual_quaternion_apply` and
    :func:`dual_quaternion_to_rotation_translation` ignore it, as Kavan et al. do.

    Parameters
    ----------
    dq : array_like, shape (..., 8)

    Returns
    -------
    numpy.ndarray, shape (..., 8)

    Raises
    ------
    ValueError
        If a real part is zero (no rotation), NaN or infinite.
    """
    dq = _as_dual(dq)
    length = np.linalg.norm(dq[..., :4], axis=-1, keepdims=True)
    if np.any(length < _ZERO_NORM):
        raise ValueError(f"dq: real part is zero (norm {float(np.min(length)):.3g}); not a rigid transform")
    return dq / length


def dual_quaternion_apply(dq, points) -> np.ndarray:
    """Apply (normalized) dual quaternions to points.

    Parameters
    ----------
    dq : array_like, shape (..., 8)
        Any non-zero real part; normalized first.
    points : array_like, shape (..., 3)
        Leading axes broadcast with ``dq``.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``rotate(p, r) + t`` with ``(r, t)`` from :func:`dual_quaternion_to_rotation_translation`.
    """
    points = as_float_array(points, "points", last_dim=3)
    rotation, translation = dual_quaternion_to_rotation_translation(dq)
    return kernels.rotate(points, rotation) + translation


def bone_dual_quaternions(bind_pose: Pose, pose: Pose) -> np.ndarray:
    """Each bone's rigid rest-to-pose motion as a unit dual quaternion.

    Parameters
    ----------
    bind_pose : Pose
        The pose the mesh was bound in (:attr:`Binding.bind_pose`).
    pose : Pose
        The same skeleton in the wanted pose.

    Returns
    -------
    numpy.ndarray, shape (n_bones, 8)
        Rotation ``r_b = q_pose * conjugate(q_bind)`` and translation
        ``t_b = h_pose - rotate(h_bind, r_b)``, packed as ``[r, (1/2) (0, t) r]``. This is the
        per-bone uniform a dual quaternion shader needs (two ``vec4`` per bone).
    """
    check_pose_matches(bind_pose, pose)
    rotation = quat.normalize(
        quat.multiply(pose.orientations, quat.conjugate(bind_pose.orientations)), "pose.orientations"
    )
    translation = pose.heads - kernels.rotate(bind_pose.heads, rotation)
    return dual_quaternion_from_rotation_translation(rotation, translation)


def blend_dual_quaternions(bone_dqs, bone_indices, weights) -> np.ndarray:
    """Weighted blend of bone dual quaternions per vertex, with the hemisphere check.

    Parameters
    ----------
    bone_dqs : array_like, shape (b, 8)
        Unit dual quaternions, one per bone.
    bone_indices : array_like of int, shape (n, k)
        Influences of each vertex; column 0 is the reference for the hemisphere check (the
        binding's heaviest bone).
    weights : array_like, shape (n, k)
        Non-negative; rows need not sum to 1 (the result is normalized).

    Returns
    -------
    numpy.ndarray, shape (n, 8)
        ``Σ_i w_i s_i dq[b_i]`` with ``s_i = ±1`` so that each real part lies in the same
        hemisphere as influence 0's (``q`` and ``-q`` are the same rotation, but averaging
        them would cancel), divided by the norm of its real part.
    """
    bone_dqs = _as_dual(bone_dqs, "bone_dqs")
    weights = as_float_array(weights, "weights", ndim=2)
    indices = np.asarray(bone_indices)
    if indices.shape != weights.shape:
        raise ValueError(f"bone_indices: shape {indices.shape} does not match weights {weights.shape}")
    if not np.issubdtype(indices.dtype, np.integer):
        raise TypeError(f"bone_indices: expected integers, got dtype {indices.dtype}")
    if indices.size and (indices.min() < 0 or indices.max() >= len(bone_dqs)):
        raise ValueError(f"bone_indices: values must be bone indices 0..{len(bone_dqs) - 1}")
    return dual_quaternion_normalize(kernels.blend_dual(bone_dqs, indices, weights))
