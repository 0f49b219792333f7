"""Morph targets for the GPU: the offsets packed into one float texture, the weights as a uniform array.

``shaders/morph.glsl`` reads them (the palette method moves the rest vertex by them before its
bones move it, glTF's order). The texture is uploaded once per :class:`~skinlab.core.morph.MorphTargets`
(they are immutable); every frame sends only the ``T`` weights.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from skinlab.core.morph import MorphTargets
from skinlab.core.validation import as_float_array, check_instance

__all__ = ["MAX_MORPH_TARGETS", "MORPH_WIDTH", "PackedMorph", "pack_morph_targets", "morph_weights"]

MAX_MORPH_TARGETS = 32
"""Targets the shader mixes at most (``morph.glsl``'s ``MAX_MORPH_TARGETS``)."""
MORPH_WIDTH = 4096
"""Texels per row of the offsets texture: a mesh of more vertices wraps onto further rows."""


@dataclass(frozen=True)
class PackedMorph:
    """The offsets texture's data and the uniforms that address it.

    Attributes
    ----------
    data : numpy.ndarray, shape (halves * T * rows, width, 4), float32
        Target ``t``'s offset of vertex ``v`` at row ``(half * T + t) * rows + v // width``, column
        ``v % width`` (``xyz``; ``w`` unused); positions are half 0, normals half 1.
    width, rows : int
        ``morphWidth`` and ``morphRows`` (rows per target).
    normals : bool
        The targets move normals (``morphNormals``).
    """

    data: np.ndarray
    width: int
    rows: int
    normals: bool


def pack_morph_targets(targets: MorphTargets) -> PackedMorph:
    """The offsets of ``targets`` laid out for ``morph.glsl`` (see :class:`PackedMorph`).

    Raises
    ------
    ValueError
        More than :data:`MAX_MORPH_TARGETS` targets.
    """
    check_instance(targets, "morph_targets", MorphTargets)
    n_targets, n_vertices = targets.n_targets, targets.n_vertices
    if n_targets > MAX_MORPH_TARGETS:
        raise ValueError(f"morph_targets: the GPU mixes at most {MAX_MORPH_TARGETS} targets, these have {n_targets}")
    width = min(n_vertices, MORPH_WIDTH)
    rows = math.ceil(n_vertices / width)
    halves = [targets.positions] + ([targets.normals] if targets.normals is not None else [])
    data = np.zeros((len(halves) * n_targets, rows * width, 4), dtype=np.float32)
    data[:, :n_vertices, :3] = np.concatenate(halves)
    return PackedMorph(data.reshape(-1, width, 4), width, rows, targets.normals is not None)


def morph_weights(targets: MorphTargets, weights=None) -> np.ndarray:
    """The targets' weights as the shader's uniform array: (:data:`MAX_MORPH_TARGETS`,) float32, zero-padded.

    Parameters
    ----------
    targets : MorphTargets
    weights : array_like, shape (T,), optional
        Default the targets' :attr:`~skinlab.core.morph.MorphTargets.default_weights`.
    """
    weights = targets.default_weights if weights is None else as_float_array(weights, "morph_weights", ndim=1)
    if weights.shape != (targets.n_targets,):
        raise ValueError(f"morph_weights: expected shape ({targets.n_targets},), one per target, got {weights.shape}")
    padded = np.zeros(MAX_MORPH_TARGETS, dtype=np.float32)
    padded[: targets.n_targets] = weights
    return padded
