"""The distance along the body: the thesis's own remedy for weights that leak through the air.

The thesis weighs each vertex by its straight-line distance to the bones, and names the flaw:
a vertex of the left calf is "near" the right shin through the air between the legs. Its
remedy is a distance measured inside the model: straight from the bone to where the vertex
is visible (:mod:`._visibility`), and on along the surface from there. A vertex used by no
triangle keeps its straight-line distances to the bones it sees.
"""

from __future__ import annotations

import numpy as np

from skinlab.core.weights._visibility import bone_visibility
from skinlab.core.weights._welding import blind_components, weld_with_distances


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
    positions, triangles, heads, tails, distances : numpy.ndarray
        The :class:`~skinlab.core.weights.BindInput` fields of these names (and shapes).
    progress : tqdm-like, optional
        Called as ``progress.update(steps)``; :func:`body_distance_steps` steps in all.

    Returns
    -------
    numpy.ndarray, shape (n, b)
        At least the straight-line distance; ``inf`` where a bone reaches no vertex of the
        vertex's component.
    """
    import scipy.sparse.csgraph  # on first use: `import skinlab` does not load it

    welded, welded_triangles, inverse, near = weld_with_distances(positions, triangles, distances)
    n, b = near.shape
    seen = bone_visibility(welded, welded_triangles, heads, tails, progress)
    seen |= blind_components(seen.any(axis=1), welded_triangles)[:, None]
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
