"""Weights that follow the body: bone heat and the distance along the body (thesis section 3.2).

The thesis weighs each vertex by its straight-line distance to the bones, and names the flaw:
a vertex of the left calf is "near" the right shin through the air between the legs. Its
remedy, a distance measured inside the model, and the method most rigging tools use instead
(bone heat, Baran and Popović 2007, "Automatic rigging and animation of 3D characters", the
method behind Blender's "With Automatic Weights") both start from the same question: from
which bones can a vertex be *seen* through the inside of the body?

* :func:`bone_visibility` answers it with a ray per vertex and bone, from the nearest point of
  the bone to the vertex: the bone is visible when the segment crosses no triangle (Embree's
  occlusion query through ``embreex``, the ray tracer trimesh uses; float32 rays shortened by
  0.1 % so that they stop just before the vertex's own triangles). A bone inside the other
  leg is never visible: the segment leaves that leg through its own skin.
* :func:`heat_weights` solves Pinocchio's equation ``(-Δ + H) w_b = H p_b`` for every bone.
* :func:`body_distances` measures the distance from each bone to each vertex along the body.

Meshes as they come from files are handled as follows. Vertices at exactly the same position
(the seams that OBJ and glTF files split for texture coordinates) are welded first, so the
heat and the distance flow across the seam. A connected component of which no vertex sees any
bone (an eye, a button, a part modelled outside the skeleton) treats every bone as visible
from its vertices, so that it still gets weights, from its nearest bones. A vertex used by no
triangle gets weight 1 on its nearest bone (heat), or its straight-line distances to the bones
it sees (distance along the body). Boundaries (holes) need nothing special: ``robust_laplacian``'s Laplacian
has the natural (zero-flux) boundary condition there, and a ray through a hole sees the bone.
"""

from __future__ import annotations

import numpy as np
import robust_laplacian
import scipy.sparse
import scipy.sparse.csgraph
import scipy.sparse.linalg
from embreex import rtcore_scene
from embreex.mesh_construction import TriangleMesh

__all__ = [
    "bone_visibility",
    "nearest_visible_distance",
    "heat_weights",
    "heat_steps",
    "body_distances",
    "body_distance_steps",
    "closest_points_on_segment",
]

_RAY_SHORTENING = 1e-3
"""Rays stop this fraction of their length before the vertex (its own triangles touch it)."""

_TIE = 1e-6
"""Bones within this relative distance of the nearest visible bone share its heat (Pinocchio)."""

_SOLVE_CHUNK = 8
"""Bones solved per call of the factorisation (one progress step each)."""


def closest_points_on_segment(points, head, tail) -> np.ndarray:
    """The point of the segment ``[head, tail]`` nearest to each point.

    Parameters
    ----------
    points : numpy.ndarray, shape (n, 3)
    head, tail : numpy.ndarray, shape (3,)
        A zero-length segment is the point ``head``.

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        ``head + s (tail - head)`` with ``s`` the projection clamped to ``[0, 1]``.
    """
    axis = tail - head
    length2 = float(axis @ axis)
    if length2 == 0.0:
        return np.broadcast_to(head, points.shape).copy()
    s = np.clip((points - head) @ axis / length2, 0.0, 1.0)
    return head + s[:, None] * axis


def _scene(positions, triangles):
    scene = rtcore_scene.EmbreeScene()
    TriangleMesh(scene=scene, vertices=np.ascontiguousarray(positions[triangles], dtype=np.float32))
    return scene


def _unblocked(scene, origins, ends) -> np.ndarray:
    """Whether each segment from ``origins`` (k, 3) to ``ends`` (k, 3) crosses no triangle."""
    rays = ends - origins
    length = np.linalg.norm(rays, axis=1)
    directions = np.divide(rays, length[:, None], out=np.zeros_like(rays), where=length[:, None] > 0)
    directions[length == 0] = (0.0, 1.0, 0.0)
    hits = scene.run(
        origins.astype(np.float32),
        directions.astype(np.float32),
        dists=(length * (1.0 - _RAY_SHORTENING)).astype(np.float32),
        query="OCCLUDED",
    )
    return (hits == -1) | (length == 0)


def bone_visibility(positions, triangles, heads, tails, progress=None) -> np.ndarray:
    """Which bones each vertex sees through the inside of the mesh.

    Parameters
    ----------
    positions : numpy.ndarray, shape (n, 3)
    triangles : numpy.ndarray of int, shape (m, 3)
    heads, tails : numpy.ndarray, shape (b, 3)
        The bones' segments in the bind pose.
    progress : tqdm-like, optional
        ``progress.update(1)`` is called after each bone.

    Returns
    -------
    numpy.ndarray of bool, shape (n, b)
        ``True`` where the segment from the bone's nearest point to the vertex crosses no
        triangle (a vertex lying on the bone sees it).
    """
    scene = _scene(positions, triangles)
    visible = np.empty((len(positions), len(heads)), dtype=bool)
    for bone, (head, tail) in enumerate(zip(heads, tails)):
        visible[:, bone] = _unblocked(scene, closest_points_on_segment(positions, head, tail), positions)
        if progress is not None:
            progress.update(1)
    return visible


def _pairs_unblocked(scene, positions, heads, tails, vertex, bone) -> np.ndarray:
    """Whether vertex ``vertex[i]`` sees bone ``bone[i]``, for each pair ``i``."""
    head, axis = heads[bone], tails[bone] - heads[bone]
    length2 = np.einsum("ij,ij->i", axis, axis)
    along = np.einsum("ij,ij->i", positions[vertex] - head, axis)
    s = np.clip(np.divide(along, length2, out=np.zeros_like(along), where=length2 > 0), 0.0, 1.0)
    return _unblocked(scene, head + s[:, None] * axis, positions[vertex])


def nearest_visible_distance(positions, triangles, heads, tails, distances, scene=None) -> np.ndarray:
    """Distance from each vertex to its nearest visible bone.

    The bones are tried nearest first: one ray per vertex and round, and only for the vertices
    whose bones so far were all hidden (on the humanoid one round settles 99 % of them).

    Parameters
    ----------
    positions : numpy.ndarray, shape (n, 3)
    triangles : numpy.ndarray of int, shape (m, 3)
    heads, tails : numpy.ndarray, shape (b, 3)
    distances : numpy.ndarray, shape (n, b)
        Straight-line vertex-to-bone distances.
    scene : optional
        The mesh's Embree scene, when the caller has one already.

    Returns
    -------
    numpy.ndarray, shape (n,)
        ``inf`` for a vertex that sees no bone.
    """
    scene = _scene(positions, triangles) if scene is None else scene
    order = np.argsort(distances, axis=1, kind="stable")
    nearest = np.full(len(positions), np.inf)
    pending = np.arange(len(positions))
    for rank in range(distances.shape[1]):
        if len(pending) == 0:
            break
        bone = order[pending, rank]
        seen = _pairs_unblocked(scene, positions, heads, tails, pending, bone)
        nearest[pending[seen]] = distances[pending[seen], bone[seen]]
        pending = pending[~seen]
    return nearest


def _welded(positions, triangles):
    """Weld vertices at identical positions: unique positions, remapped triangles, the map."""
    unique, inverse = np.unique(positions, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    return unique, inverse[triangles], inverse


def _components(n: int, triangles) -> np.ndarray:
    edges = triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    graph = scipy.sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    return scipy.sparse.csgraph.connected_components(graph, directed=False)[1]


def _blind_components(seeing, triangles) -> np.ndarray:
    """For each vertex, whether no vertex of its connected component sees any bone, shape (n,)."""
    labels = _components(len(seeing), triangles)
    return (np.bincount(labels, weights=seeing, minlength=labels.max() + 1) == 0)[labels]


def _welded_with_distances(positions, triangles, distances):
    welded, welded_triangles, inverse = _welded(positions, triangles)
    first = np.empty(len(welded), dtype=np.int64)
    first[inverse] = np.arange(len(positions))
    return welded, welded_triangles, inverse, distances[first]


def heat_weights(positions, triangles, heads, tails, distances, progress=None) -> np.ndarray:
    """Bone heat weights of every vertex for every bone (Baran and Popović 2007).

    For each bone ``b``, the weight ``w_b`` is the steady state of heat diffusing over the
    surface from the bone: ``(-Δ + H) w_b = H p_b``, with ``Δ`` the cotangent Laplacian,
    ``H_ii = 1 / d_i**2`` where ``d_i`` is the distance from vertex ``i`` to its nearest
    *visible* bone (:func:`nearest_visible_distance`; ``H_ii = 0`` when it sees none) and
    ``p_b[i] = 1`` when ``b`` is that bone (shared ``1 / t`` when ``t`` visible bones are
    equally near, as at a joint, where they share the nearest point). In the weak form solved here,
    ``(L + M H) w_b = M H p_b`` with ``L`` and the lumped mass matrix ``M`` from
    ``robust_laplacian`` (Sharp and Crane 2020: the intrinsic Delaunay Laplacian, whose weights
    are never negative, so every ``w_b`` lies in ``[0, 1]`` and together they sum to 1 at each
    vertex; it also copes with non-manifold edges and near-degenerate triangles). One sparse
    factorisation serves all bones.

    Parameters
    ----------
    positions : numpy.ndarray, shape (n, 3)
    triangles : numpy.ndarray of int, shape (m, 3)
        Non-degenerate triangles.
    heads, tails : numpy.ndarray, shape (b, 3)
        The bones in the bind pose.
    distances : numpy.ndarray, shape (n, b)
        Straight-line vertex-to-bone distances (:func:`skinlab.point_segment_distance`).
    progress : tqdm-like, optional
        Called as ``progress.update(steps)`` while working; :func:`heat_steps` steps in all.

    Returns
    -------
    numpy.ndarray, shape (n, b)
        Weights in ``[0, 1]``; each row sums to 1.

    Notes
    -----
    See the module documentation for welded seams, components that see no bone and vertices
    used by no triangle. A vertex on a bone (``d_i`` below ``1e-6`` of the bounding-box
    diagonal) counts as being at that distance, which pins its weight to 1 there.
    """
    welded, welded_triangles, inverse, near = _welded_with_distances(positions, triangles, distances)
    n, b = near.shape
    scene = _scene(welded, welded_triangles)
    nearest = nearest_visible_distance(welded, welded_triangles, heads, tails, near, scene)
    blind = _blind_components(np.isfinite(nearest), welded_triangles)
    nearest[blind] = near[blind].min(axis=1)
    floor = 1e-6 * max(float(np.linalg.norm(np.ptp(welded, axis=0))), 1e-300)
    nearest = np.maximum(nearest, floor)
    # the bones as near as the nearest visible one (those nearer were tried first and are
    # hidden), less the equally near ones that are hidden too
    gap = np.abs(np.maximum(near, floor) - nearest[:, None])
    nearest_bones = gap <= nearest[:, None] * _TIE
    vertex, bone = np.nonzero(nearest_bones & ~blind[:, None])
    hidden = ~_pairs_unblocked(scene, welded, heads, tails, vertex, bone)
    nearest_bones[vertex[hidden], bone[hidden]] = False
    nearest_bones[~nearest_bones.any(axis=1)] = True
    if progress is not None:
        progress.update(1)
    sources = nearest_bones / nearest_bones.sum(axis=1, keepdims=True)
    used = np.zeros(n, dtype=bool)
    used[welded_triangles.reshape(-1)] = True
    weights = sources.copy()
    steps = 1 + -(-b // _SOLVE_CHUNK)
    if used.any():
        steps = 0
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
    if progress is not None and steps:
        progress.update(steps)
    return weights[inverse]


def heat_steps(n_bones: int) -> int:
    """Number of progress steps :func:`heat_weights` reports for ``n_bones`` bones."""
    return 2 + -(-n_bones // _SOLVE_CHUNK)


def body_distances(positions, triangles, heads, tails, distances, progress=None) -> np.ndarray:
    """Distance from each bone to each vertex along the body.

    A bone reaches the surface in a straight line where it is visible (the segment from the
    bone to the vertex stays inside the mesh, :func:`bone_visibility`), and travels on along
    the surface from there: the distance from bone ``b`` to vertex ``v`` is the shortest
    ``|s - bone| + path(s, v)`` over the vertices ``s`` that see the bone, with ``path`` the
    shortest path along the mesh's edges (Dijkstra from one extra graph node per bone, joined
    to each vertex that sees it by an edge as long as the straight distance). Where the bone is
    visible this is the thesis's straight-line distance itself; from the left calf to the
    right shin it runs up the inside of the leg and down the other.

    Why a graph distance rather than the heat method (Crane et al. 2013, e.g. via
    ``potpourri3d``): the distance starts at every visible vertex with its own offset, which
    Dijkstra takes as edge lengths while the heat method only measures from sources at
    distance 0; and the few percent by which edge paths overestimate a surface distance
    change a ``1 / d**2`` weight far less than which bones a vertex counts as near.

    Parameters
    ----------
    positions : numpy.ndarray, shape (n, 3)
    triangles : numpy.ndarray of int, shape (m, 3)
    heads, tails : numpy.ndarray, shape (b, 3)
    distances : numpy.ndarray, shape (n, b)
        Straight-line vertex-to-bone distances.
    progress : tqdm-like, optional
        Called as ``progress.update(steps)``; :func:`body_distance_steps` steps in all.

    Returns
    -------
    numpy.ndarray, shape (n, b)
        At least the straight-line distance; ``inf`` where a bone reaches no vertex of the
        vertex's component.
    """
    welded, welded_triangles, inverse, near = _welded_with_distances(positions, triangles, distances)
    n, b = near.shape
    seen = bone_visibility(welded, welded_triangles, heads, tails, progress)
    seen |= _blind_components(seen.any(axis=1), welded_triangles)[:, None]
    edges = np.unique(np.sort(welded_triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
    lengths = np.linalg.norm(welded[edges[:, 0]] - welded[edges[:, 1]], axis=1)
    vertex, bone = np.nonzero(seen)
    tiny = 1e-12 * max(float(np.linalg.norm(np.ptp(welded, axis=0))), 1e-300)
    rows = np.concatenate([edges[:, 0], edges[:, 1], n + bone])
    cols = np.concatenate([edges[:, 1], edges[:, 0], vertex])
    values = np.maximum(np.concatenate([lengths, lengths, near[vertex, bone]]), tiny)
    graph = scipy.sparse.csr_matrix((values, (rows, cols)), shape=(n + b, n + b))
    result = scipy.sparse.csgraph.dijkstra(graph, directed=True, indices=np.arange(n, n + b))[:, :n].T
    if progress is not None:
        progress.update(1)
    return result[inverse]


def body_distance_steps(n_bones: int) -> int:
    """Number of progress steps :func:`body_distances` reports for ``n_bones`` bones."""
    return n_bones + 1
