"""The thesis's weights: the nearest bones by distance, weighted by ``1 / d**exponent`` (section 3.2).

:func:`weights_from_distances` turns any vertex-to-bone distances into weights (the straight
line of ``method="distance"``, the distance along the body of ``"geodesic"``);
:func:`strongest_weights` keeps the largest of dense weights (bone heat's).
"""

from __future__ import annotations

import numpy as np


def weights_from_distances(distances, bones_per_vertex: int, exponent: float, on_bone: float = 0.0):
    """Nearest-``k`` inverse-distance weights.

    Parameters
    ----------
    distances : numpy.ndarray, shape (n, b)
        Vertex-to-bone distances.
    bones_per_vertex : int
        ``k`` (capped at ``b``).
    exponent : float
        Weight ``∝ 1 / d**exponent``.
    on_bone : float
        Distances at or below this count as "on the bone": such a vertex gets weight 1 on that
        bone (shared equally if it lies on several bones, e.g. exactly at a joint).

    Returns
    -------
    indices : numpy.ndarray of int32, shape (n, k)
    weights : numpy.ndarray, shape (n, k)
        Rows sum to 1, descending.
    """
    n, b = distances.shape
    k = min(bones_per_vertex, b)
    if k < b:
        nearest = np.argpartition(distances, k - 1, axis=1)[:, :k]
    else:
        nearest = np.broadcast_to(np.arange(b), (n, b)).copy()
    near = np.take_along_axis(distances, nearest, axis=1)
    order = np.argsort(near, axis=1, kind="stable")
    nearest = np.take_along_axis(nearest, order, axis=1)
    near = np.take_along_axis(near, order, axis=1)
    closest = near[:, :1]
    touching = near <= on_bone
    ratio = np.divide(closest, near, out=np.zeros_like(near), where=near > 0)
    weights = np.where(touching.any(axis=1, keepdims=True), touching.astype(np.float64), ratio**exponent)
    weights /= weights.sum(axis=1, keepdims=True)
    return nearest.astype(np.int32), weights


def strongest_weights(weights, bones_per_vertex: int):
    """The ``k`` largest of each vertex's weights, renormalized to sum to 1.

    Parameters
    ----------
    weights : numpy.ndarray, shape (n, b)
        Non-negative weights of every bone at every vertex, each row with a positive sum.
    bones_per_vertex : int
        ``k`` (capped at ``b``).

    Returns
    -------
    indices : numpy.ndarray of int32, shape (n, k)
    weights : numpy.ndarray, shape (n, k)
        Rows sum to 1, descending (ties in bone order).
    """
    n, b = weights.shape
    k = min(bones_per_vertex, b)
    order = np.argsort(-weights, axis=1, kind="stable")[:, :k]
    strongest = np.take_along_axis(weights, order, axis=1)
    return order.astype(np.int32), strongest / strongest.sum(axis=1, keepdims=True)
