"""Meshes as they come from files, for the weight methods that follow the body.

Vertices at exactly the same position (the seams that OBJ and glTF files split for texture
coordinates) are welded first (:func:`weld_with_distances`), so that heat and distance flow
across the seam. A connected component of which no vertex sees any bone (an eye, a button, a
part modelled outside the skeleton; :func:`blind_components`) treats every bone as visible
from its vertices, so that it still gets weights, from its nearest bones.
"""

from __future__ import annotations

import numpy as np


def weld(positions, triangles):
    """Weld vertices at identical positions: unique positions, remapped triangles, the map."""
    unique, inverse = np.unique(positions, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    return unique, inverse[triangles], inverse


def weld_with_distances(positions, triangles, distances):
    """:func:`weld`, and the vertex-to-bone ``distances`` (n, b) of each welded vertex."""
    welded, welded_triangles, inverse = weld(positions, triangles)
    first = np.empty(len(welded), dtype=np.int64)
    first[inverse] = np.arange(len(positions))
    return welded, welded_triangles, inverse, distances[first]


def components(n: int, triangles) -> np.ndarray:
    """The connected component of each of the ``n`` vertices, shape (n,) of labels from 0."""
    import scipy.sparse.csgraph  # on first use: `import skinlab` does not load it

    edges = triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    graph = scipy.sparse.coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    return scipy.sparse.csgraph.connected_components(graph, directed=False)[1]


def blind_components(seeing, triangles) -> np.ndarray:
    """For each vertex, whether no vertex of its connected component sees any bone, shape (n,)."""
    labels = components(len(seeing), triangles)
    return (np.bincount(labels, weights=seeing, minlength=labels.max() + 1) == 0)[labels]
