"""The distance from points to bone segments: the one copy every weight method and model uses."""

from __future__ import annotations

import numpy as np

from skinlab.core.validation import as_float_array


def _clamped_parameter(offsets, axis) -> np.ndarray:
    """``s`` in ``[0, 1]`` minimising ``|offsets - s axis|``; 0 where ``axis`` is zero.

    ``offsets`` (points minus head) has shape ``(n, 3)``; ``axis`` (tail minus head) is one
    segment's, shape ``(3,)``, or one per point, shape ``(n, 3)``. Returns shape ``(n,)``.
    """
    if axis.ndim == 1:  # a matrix-vector product: 8x faster than the einsum at 12,000 points
        along, length2 = offsets @ axis, axis @ axis
    else:
        along, length2 = np.einsum("nk,nk->n", offsets, axis), np.einsum("nk,nk->n", axis, axis)
    inverse = np.divide(1.0, length2, out=np.zeros(np.shape(length2)), where=length2 > 0)
    return np.clip(along * inverse, 0.0, 1.0)


def closest_points_on_segment(points, head, tail) -> np.ndarray:
    """The point of the segment ``[head, tail]`` nearest to each point.

    Parameters
    ----------
    points : numpy.ndarray, shape (n, 3)
    head, tail : numpy.ndarray, shape (3,) or (n, 3)
        One segment for every point, or one segment per point. A zero-length segment is the
        point ``head``.

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        ``head + s (tail - head)`` with ``s`` the projection clamped to ``[0, 1]``.
    """
    axis = tail - head
    return head + _clamped_parameter(points - head, axis)[..., None] * axis


def point_segment_distance(points, heads, tails) -> np.ndarray:
    """Distance from each point to each segment.

    Parameters
    ----------
    points : array_like, shape (n, 3)
    heads, tails : array_like, shape (b, 3)
        Segment end points ``B`` and ``E``. A zero-length segment is a point.

    Returns
    -------
    numpy.ndarray, shape (n, b)
        ``min over s in [0, 1] of |p - (B + s (E - B))|``.
    """
    points = as_float_array(points, "points", last_dim=3, ndim=2)
    heads = as_float_array(heads, "heads", last_dim=3, ndim=2)
    tails = as_float_array(tails, "tails", last_dim=3, ndim=2)
    if heads.shape != tails.shape:
        raise ValueError(f"tails: shape {tails.shape} does not match heads {heads.shape}")
    axes = tails - heads
    out = np.empty((points.shape[0], heads.shape[0]))
    for b in range(heads.shape[0]):
        rel = points - heads[b]
        rel -= _clamped_parameter(rel, axes[b])[:, None] * axes[b]
        out[:, b] = np.sqrt(np.einsum("nk,nk->n", rel, rel))
    return out
