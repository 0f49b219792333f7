"""Bone heat (Baran and Popović 2007, "Automatic rigging and animation of 3D characters").

The method behind Blender's "With Automatic Weights": each bone's weight is the steady state
of heat flowing over the surface from the bones each vertex sees (:mod:`._visibility`).
Boundaries (holes) need nothing special: ``robust_laplacian``'s Laplacian has the natural
(zero-flux) boundary condition there, and a ray through a hole sees the bone.
``robust_laplacian`` and ``embreex`` are optional for skinlab as a whole: they are imported
when the weights are first computed.
"""

from __future__ import annotations

import numpy as np

from skinlab.core.weights._optional import optional_module
from skinlab.core.weights._visibility import nearest_visible_distance, pairs_unblocked, ray_scene
from skinlab.core.weights._welding import blind_components, weld_with_distances

_TIE = 1e-6
"""Bones within this relative distance of the nearest visible bone share its heat (Pinocchio)."""

_SOLVE_CHUNK = 8
"""Bones solved per call of the factorisation (one progress step each)."""


def heat_weights(positions, triangles, heads, tails, distances, progress=None) -> np.ndarray:
    """Bone heat weights of every vertex for every bone (Baran and Popović 2007).

    For each bone ``b``, the weight ``w_b`` is the steady state of heat diffusing over the
    surface from the bone: ``(-Δ + H) w_b = H p_b``, with ``Δ`` the cotangent Laplacian,
    ``H_ii = 1 / d_i**2`` where ``d_i`` is the distance from vertex ``i`` to its nearest
    *visible* bone (:func:`~skinlab.core.weights.nearest_visible_distance`; ``H_ii = 0`` when it
    sees none) and ``p_b[i] = 1`` when ``b`` is that bone (shared ``1 / t`` when ``t`` visible bones are
    equally near, as at a joint, where they share the nearest point). In the weak form solved here,
    ``(L + M H) w_b = M H p_b`` with ``L`` and the lumped mass matrix ``M`` from
    ``robust_laplacian`` (Sharp and Crane 2020: the intrinsic Delaunay Laplacian, whose weights
    are never negative, so every ``w_b`` lies in ``[0, 1]`` and together they sum to 1 at each
    vertex; it also copes with non-manifold edges and near-degenerate triangles). One sparse
    factorisation serves all bones.

    Parameters
    ----------
    positions, triangles, heads, tails, distances : numpy.ndarray
        The :class:`~skinlab.core.weights.BindInput` fields of these names (and shapes).
    progress : tqdm-like, optional
        Called as ``progress.update(steps)`` while working; :func:`heat_steps` steps in all.

    Returns
    -------
    numpy.ndarray, shape (n, b)
        Weights in ``[0, 1]``; each row sums to 1.

    Notes
    -----
    Welded seams and components that see no bone are handled as in :mod:`._welding`; a vertex
    used by no triangle gets weight 1 on its nearest visible bone. A vertex on a bone (``d_i``
    below ``1e-6`` of the bounding-box diagonal) counts as being at that distance, which pins
    its weight to 1 there.
    """
    welded, welded_triangles, inverse, near = weld_with_distances(positions, triangles, distances)
    sources, nearest = _sources(welded, welded_triangles, heads, tails, near)
    if progress is not None:
        progress.update(1)
    return _diffuse(welded, welded_triangles, sources, nearest, progress)[inverse]


def heat_steps(n_bones: int) -> int:
    """Number of progress steps :func:`heat_weights` reports for ``n_bones`` bones."""
    return 2 + -(-n_bones // _SOLVE_CHUNK)


def _sources(welded, welded_triangles, heads, tails, near):
    """Each vertex's share ``p_b`` of each bone's heat (n, b) and its nearest visible distance (n,)."""
    scene = ray_scene(welded, welded_triangles, "heat_weights")
    nearest = nearest_visible_distance(welded, welded_triangles, heads, tails, near, scene)
    blind = blind_components(np.isfinite(nearest), welded_triangles)
    nearest[blind] = near[blind].min(axis=1)
    floor = 1e-6 * max(float(np.linalg.norm(np.ptp(welded, axis=0))), 1e-300)
    nearest = np.maximum(nearest, floor)
    # the bones as near as the nearest visible one (those nearer were tried first and are
    # hidden), less the equally near ones that are hidden too
    gap = np.abs(np.maximum(near, floor) - nearest[:, None])
    nearest_bones = gap <= nearest[:, None] * _TIE
    vertex, bone = np.nonzero(nearest_bones & ~blind[:, None])
    hidden = ~pairs_unblocked(scene, welded, heads, tails, vertex, bone)
    nearest_bones[vertex[hidden], bone[hidden]] = False
    nearest_bones[~nearest_bones.any(axis=1)] = True
    return nearest_bones / nearest_bones.sum(axis=1, keepdims=True), nearest


def _diffuse(welded, welded_triangles, sources, nearest, progress):
    """Solve ``(L + M H) w_b = M H p_b`` for every bone over the vertices used by a triangle."""
    import scipy.sparse.linalg  # on first use: `import skinlab` does not load it

    n, b = sources.shape
    used = np.zeros(n, dtype=bool)
    used[welded_triangles.reshape(-1)] = True
    weights = sources.copy()
    if not used.any():
        if progress is not None:
            progress.update(1 + -(-b // _SOLVE_CHUNK))
        return weights
    robust_laplacian = optional_module("robust_laplacian", "heat_weights")
    index = np.cumsum(used) - 1
    laplacian, mass = robust_laplacian.mesh_laplacian(welded[used], index[welded_triangles])
    heat = mass.diagonal() / nearest[used] ** 2
    system = (laplacian + scipy.sparse.diags(heat)).tocsc()
    factor = scipy.sparse.linalg.splu(
        system, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
    )
    if progress is not None:
        progress.update(1)
    right = heat[:, None] * sources[used]
    solved = np.empty_like(right)
    for start in range(0, b, _SOLVE_CHUNK):
        solved[:, start : start + _SOLVE_CHUNK] = factor.solve(right[:, start : start + _SOLVE_CHUNK])
        if progress is not None:
            progress.update(1)
    weights[used] = np.clip(solved, 0.0, 1.0)
    return weights
