"""Weights by hand: the brush strokes of a weight-painting tool (Blender's Weight Paint, issue 25).

A stroke changes one bone's weight in a round brush around a vertex, then the binding is made a
binding again: every vertex keeps its strongest ``bones_per_vertex`` bones and its weights are
normalised to sum to 1 (what the GPU's four influences need). For the vertex ``v`` at distance
``d`` from the brush centre, the brush's strength is ``s(d) = strength (1 - (d / radius)^2)^2``
(smooth, 0 at the rim), and the stroke's modes are

* ``"add"``: ``w_bone <- w_bone + s (1 - w_bone)``, towards 1;
* ``"subtract"``: ``w_bone <- w_bone (1 - s)``, towards 0;
* ``"smooth"``: every bone's weight ``<- (1 - s) w + s mean(w over the vertex's neighbours)``,
  one umbrella-Laplacian step (the smoothing operator of :mod:`skinlab.core.delta_mush`).

After ``"add"`` and ``"subtract"`` the painted bone keeps the weight the stroke gave it and the
vertex's other bones share the rest in their old proportions (Blender's auto-normalize); a vertex
whose only bone is the painted one keeps weight 1, having no other bone to give weight to. After
``"smooth"`` each vertex's weights are divided by their sum. Distances are straight-line, as
Blender's brush measures them.
"""

from __future__ import annotations

import numpy as np

from skinlab.core.binding import Binding
from skinlab.core.validation import check_choice, check_instance, check_int, check_real
from skinlab.core.weights._distance import strongest_weights
from skinlab.core.weights.quality import weight_matrix

__all__ = ["STROKE_MODES", "brush_strength", "paint_stroke"]

STROKE_MODES = ("add", "subtract", "smooth")
"""The brush's modes, as in the module documentation."""


def brush_strength(positions, centre, radius: float, strength: float = 1.0) -> np.ndarray:
    """The brush's strength at every vertex: ``strength (1 - (d / radius)^2)^2`` inside the radius, 0 outside.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
    centre : array_like, shape (3,)
    radius : float
        > 0, in the mesh's units.
    strength : float
        In [0, 1].

    Returns
    -------
    numpy.ndarray, shape (n,)
    """
    radius = check_real(radius, "radius", positive=True)
    strength = check_real(strength, "strength", low=0.0, high=1.0)
    distance = np.linalg.norm(np.asarray(positions, dtype=np.float64) - np.asarray(centre, dtype=np.float64), axis=1)
    inside = np.clip(1.0 - (distance / radius) ** 2, 0.0, 1.0)
    return strength * inside**2


def _neighbour_mean(binding: Binding, weights: np.ndarray) -> np.ndarray:
    from skinlab.core.delta_mush import smooth  # the umbrella operator, one full step

    return smooth(weights, binding.mesh.triangles, iterations=1, step=1.0)


def paint_stroke(binding: Binding, bone, vertex: int, radius: float, strength: float = 0.5, mode: str = "add"):
    """One brush stroke on ``bone``'s weight around ``vertex``: a new, normalised binding.

    Parameters
    ----------
    binding : Binding
        Its weights are painted; it is not changed (bindings are immutable).
    bone : str or int
        The bone painted (its name or index).
    vertex : int
        The brush's centre, a vertex index (e.g. picked in the 3D view).
    radius : float
        The brush radius, > 0, in the mesh's units.
    strength : float
        In [0, 1]: the stroke's effect at the centre.
    mode : {"add", "subtract", "smooth"}
        See the module documentation.

    Returns
    -------
    Binding
        Same mesh, bind pose and bones per vertex, ``method="painted"``; each vertex's strongest
        ``bones_per_vertex`` bones, weights non-negative and summing to 1. Vertices outside the
        brush keep their weights exactly.

    Raises
    ------
    ValueError
        An unknown bone or mode, a vertex out of range, a radius <= 0 or a strength outside [0, 1].
    """
    check_instance(binding, "binding", Binding)
    mode = check_choice(mode, "mode", STROKE_MODES)
    index = binding.names.index(check_choice(bone, "bone", binding.names)) if isinstance(bone, str) else bone
    index = check_int(index, "bone", low=0, high=binding.n_bones - 1)
    vertex = check_int(vertex, "vertex", low=0, high=binding.n_vertices - 1)
    positions = binding.mesh.positions
    s = brush_strength(positions, positions[vertex], radius, strength)
    weights = weight_matrix(binding)
    if mode == "smooth":
        weights = (1.0 - s[:, None]) * weights + s[:, None] * _neighbour_mean(binding, weights)
        return _rebound(binding, weights / weights.sum(axis=1, keepdims=True), s > 0)
    painted = weights[:, index]
    painted = painted + s * (1.0 - painted) if mode == "add" else painted * (1.0 - s)
    others = 1.0 - weights[:, index]
    alone = others <= 1e-12
    weights *= np.where(alone, 0.0, (1.0 - painted) / np.where(alone, 1.0, others))[:, None]
    weights[:, index] = np.where(alone, 1.0, painted)
    return _rebound(binding, weights, s > 0)


def _rebound(binding: Binding, weights: np.ndarray, touched: np.ndarray) -> Binding:
    """The binding with ``weights`` (n, b) at the ``touched`` vertices, each kept to its strongest bones."""
    indices, strongest = binding.bone_indices.copy(), binding.weights.copy()
    if np.any(touched):  # bones_per_vertex is capped at the bone count, so every row gets as many
        indices[touched], strongest[touched] = strongest_weights(weights[touched], binding.bones_per_vertex)
    return Binding(
        binding.mesh,
        binding.bind_pose,
        indices,
        strongest,
        binding.bones_per_vertex,
        binding.exponent,
        method="painted",
    )
