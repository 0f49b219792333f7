"""Checks of a triangle mesh's topology and volume, shared by the model tests.

Every function takes the vertex ``positions`` (n, 3) and the ``triangles`` (m, 3) of vertex
indices, so that a :class:`skinlab.Mesh` and the polygoniser's bare arrays are checked alike.
"""

import numpy as np


def directed_edges(triangles) -> np.ndarray:
    """The triangles' directed edges, shape (3m, 2): each triangle's three, in its winding."""
    t = triangles
    return np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])


def assert_closed_oriented_manifold(positions, triangles) -> None:
    """Every directed edge once, with its reverse once: each edge in exactly two triangles,
    consistently oriented, no boundary; no degenerate edge; every vertex used."""
    edges = directed_edges(triangles)
    n = len(positions)
    keys = edges[:, 0] * n + edges[:, 1]
    assert len(np.unique(keys)) == len(keys)
    assert np.all(np.isin(edges[:, 1] * n + edges[:, 0], keys))
    assert np.all(edges[:, 0] != edges[:, 1])
    assert len(np.unique(triangles.ravel())) == n


def euler_characteristic(positions, triangles) -> int:
    """``V - E + F`` of a closed mesh (each edge counted once): 2 per sphere-like component."""
    return len(positions) - len(directed_edges(triangles)) // 2 + len(triangles)


def component_labels(positions, triangles) -> np.ndarray:
    """Connected component of each vertex (label propagation along edges), shape (n,)."""
    edges = directed_edges(triangles)
    labels = np.arange(len(positions))
    while True:
        lowest = np.minimum(labels[edges[:, 0]], labels[edges[:, 1]])
        new = labels.copy()
        np.minimum.at(new, edges[:, 0], lowest)
        new = new[new]
        if np.array_equal(new, labels):
            return labels
        labels = new


def closed_manifold_topology(positions, triangles) -> tuple:
    """:func:`assert_closed_oriented_manifold`, then ``(Euler characteristic, number of components)``."""
    assert_closed_oriented_manifold(positions, triangles)
    components = len(np.unique(component_labels(positions, triangles)))
    return euler_characteristic(positions, triangles), components


def signed_volume(positions, triangles) -> float:
    """The enclosed volume, positive for outward-facing triangles (the divergence theorem)."""
    a, b, c = (positions[triangles[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0)
