"""Linear blend skinning on the CPU (thesis section 3.4), the numpy twin of the shader.

For each vertex with influences ``i`` (bone ``b_i``, weight ``w_i``, bone-local position
``p_i`` and normal ``n_i``) and the posed bones' heads ``t`` and orientations ``q``::

    p = Σ_i w_i (rotate(p_i, q_{b_i}) + t_{b_i})
    n = normalize(Σ_i w_i rotate(n_i, q_{b_i}))

:func:`skin_reference` is that formula written out; :func:`skin` computes the same numbers
fast, as one sparse matrix product prepared once per binding.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse

from . import quaternion as quat
from .binding import Binding, check_pose
from .dqs import skin_dqs
from .skeleton import Pose

__all__ = ["skin", "skin_reference", "SKINNING_METHODS"]

SKINNING_METHODS = ("lbs", "dqs")


def _normalized(v: np.ndarray) -> np.ndarray:
    """Unit rows; a zero row (weights cancelling exactly) falls back to ``(0, 1, 0)``."""
    length = np.sqrt(np.einsum("ij,ij->i", v, v))
    zero = length < 1e-300
    if zero.any():
        v = v.copy()
        v[zero] = (0.0, 1.0, 0.0)
        length[zero] = 1.0
    return v / length[:, None]


def skin_reference(binding: Binding, pose: Pose):
    """Linear blend skinning written plainly, one influence at a time (what the notebooks show).

    Parameters
    ----------
    binding : Binding
    pose : Pose
        Forward kinematics of the bound skeleton in the wanted pose.

    Returns
    -------
    positions : numpy.ndarray, shape (n, 3)
    normals : numpy.ndarray, shape (n, 3)
        Unit length.
    """
    check_pose(binding, pose)
    positions = np.zeros((binding.n_vertices, 3))
    normals = np.zeros((binding.n_vertices, 3))
    for i in range(binding.bones_per_vertex):
        bone = binding.bone_indices[:, i]
        q = pose.orientations[bone]
        t = pose.heads[bone]
        w = binding.weights[:, i, None]
        positions += w * (quat.rotate(binding.local_positions[:, i], q) + t)
        normals += w * quat.rotate(binding.local_normals[:, i], q)
    return positions, _normalized(normals)


def _skinning_matrix(binding: Binding):
    """Sparse ``(2n, 4b)`` matrix M with ``[positions; normals] = M @ T(pose)``.

    Row ``v`` holds, for each bone ``b`` of vertex ``v``, ``Σ w_i p_i`` (3 columns) and ``Σ w_i``
    (the translation column); row ``n + v`` holds ``Σ w_i n_i``. ``T`` stacks each bone's
    ``[R_b^T; t_b^T]`` (4 x 3).
    """
    matrix = binding._cache.get("lbs_matrix")
    if matrix is None:
        n, k = binding.weights.shape
        columns = 4 * binding.bone_indices.astype(np.int64)
        w = binding.weights
        pos_rows = np.repeat(np.arange(n), 4 * k)
        pos_cols = (columns[:, :, None] + np.arange(4)).reshape(-1)
        pos_vals = np.concatenate([w[..., None] * binding.local_positions, w[..., None]], axis=2).reshape(-1)
        nrm_rows = np.repeat(np.arange(n, 2 * n), 3 * k)
        nrm_cols = (columns[:, :, None] + np.arange(3)).reshape(-1)
        nrm_vals = (w[..., None] * binding.local_normals).reshape(-1)
        matrix = scipy.sparse.csr_matrix(
            (np.concatenate([pos_vals, nrm_vals]), (np.concatenate([pos_rows, nrm_rows]), np.concatenate([pos_cols, nrm_cols]))),
            shape=(2 * n, 4 * binding.n_bones),
        )
        matrix.sum_duplicates()
        binding._cache["lbs_matrix"] = matrix
    return matrix


def _bone_transforms(pose: Pose) -> np.ndarray:
    transforms = np.empty((pose.n_bones, 4, 3))
    transforms[:, :3, :] = np.swapaxes(quat.to_matrix(pose.orientations), -1, -2)
    transforms[:, 3, :] = pose.heads
    return transforms.reshape(-1, 3)


def skin(binding: Binding, pose: Pose, method: str = "lbs"):
    """Deform the bound mesh into ``pose``.

    Parameters
    ----------
    binding : Binding
        From :func:`skinlab.bind`.
    pose : Pose
        Forward kinematics of the bound skeleton (same bones, any rotations).
    method : str
        ``"lbs"``: linear blend skinning, as the thesis's shader; ``"dqs"``: dual quaternion
        skinning (Kavan et al. 2007, :func:`skinlab.dqs.skin_dqs`), which keeps volume at
        twisted and bent joints.

    Returns
    -------
    positions : numpy.ndarray, shape (n, 3)
    normals : numpy.ndarray, shape (n, 3)
        Unit length.

    Notes
    -----
    For ``"lbs"``, equal to :func:`skin_reference` (to rounding); about 10x faster because the per-vertex sums
    are one sparse product, prepared on the first call and cached on the binding.
    """
    if method not in SKINNING_METHODS:
        raise ValueError(f"method: unknown skinning method {method!r}; choose one of {SKINNING_METHODS}")
    check_pose(binding, pose)
    if method == "dqs":
        return skin_dqs(binding, pose)
    n = binding.n_vertices
    result = _skinning_matrix(binding) @ _bone_transforms(pose)
    return result[:n], _normalized(result[n:])
