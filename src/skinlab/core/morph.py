"""Morph targets (blend shapes): per-vertex offsets mixed by weights, applied before skinning.

A mesh with ``T`` morph targets moves each vertex, before any bone moves it, to::

    p = p_rest + Σ_t w_t dp_t          n = normalize(n_rest + Σ_t w_t dn_t)

with one weight ``w_t`` per target (glTF 2.0, section 3.7.2.2: "morph then skin"). The offsets
``dp_t``, ``dn_t`` are :class:`MorphTargets` arrays of shape ``(T, V, 3)`` in float32, the layout a
vertex shader reads them in. The weights are the file's defaults, or sampled from a
:class:`WeightTrack` of an animation (glTF's ``weights`` channels, LINEAR/STEP/CUBICSPLINE as the
specification samples them, clamped outside the keys).

:func:`apply_morph` is the formula; :func:`skinlab.skin` takes ``morph_targets=`` and
``morph_weights=`` and applies it to the bound mesh before skinning.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core.mesh import Mesh
from skinlab.core.tracks import check_key_times, evaluate
from skinlab.core.validation import as_float_array, check_choice, frozen_copy

__all__ = ["MorphTargets", "WeightTrack", "apply_morph", "WEIGHT_INTERPOLATIONS"]

WEIGHT_INTERPOLATIONS = ("linear", "step", "cubic")
"""How a :class:`WeightTrack` moves between keys: glTF's LINEAR, STEP and CUBICSPLINE."""


def apply_morph(positions, targets, weights) -> np.ndarray:
    """Vertices moved by weighted morph offsets: ``positions + Σ_t weights[t] targets[t]``.

    Parameters
    ----------
    positions : array_like, shape (V, 3)
        The rest positions (or normals, before normalizing).
    targets : array_like, shape (T, V, 3)
        One offset per target and vertex.
    weights : array_like, shape (T,)
        One weight per target (any real number; glTF's are often in [0, 1]).

    Returns
    -------
    numpy.ndarray, shape (V, 3), float64
    """
    positions = as_float_array(positions, "positions", last_dim=3, ndim=2)
    targets = np.asarray(targets)
    weights = as_float_array(weights, "weights", ndim=1)
    if targets.shape != (len(weights),) + positions.shape:
        raise ValueError(
            f"targets: expected shape {(len(weights),) + positions.shape} (one offset per weight and vertex), "
            f"got {targets.shape}"
        )
    moving = np.flatnonzero(weights)
    if not moving.size:
        return positions.copy()
    return positions + np.tensordot(weights[moving], targets[moving], axes=1)


@dataclass(frozen=True, eq=False)
class WeightTrack:
    """Key frames of some morph targets' weights (one glTF ``weights`` channel).

    Attributes
    ----------
    targets : numpy.ndarray of int, shape (m,)
        The targets (indices into :class:`MorphTargets`) whose weights it keys.
    times : numpy.ndarray, shape (k,)
        Key times in seconds, >= 0, strictly increasing.
    values : numpy.ndarray, shape (k, m)
        The weights at each key.
    interpolation : str
        ``"linear"``, ``"step"`` or ``"cubic"`` (glTF's CUBICSPLINE: the Hermite spline with
        :attr:`in_tangents` and :attr:`out_tangents`, weights per second).
    in_tangents, out_tangents : numpy.ndarray, shape (k, m), or None
        Only for ``"cubic"``.
    """

    targets: np.ndarray
    times: np.ndarray
    values: np.ndarray
    interpolation: str = "linear"
    in_tangents: np.ndarray | None = None
    out_tangents: np.ndarray | None = None

    def __post_init__(self):
        check_choice(self.interpolation, "interpolation", WEIGHT_INTERPOLATIONS)
        times = as_float_array(self.times, "times", ndim=1)
        check_key_times(times)
        values = as_float_array(self.values, "values", ndim=2)
        targets = np.asarray(self.targets)
        if (
            targets.ndim != 1
            or values.shape != (len(times), len(targets))
            or not np.issubdtype(targets.dtype, np.integer)
        ):
            raise ValueError(
                f"values: expected shape ({len(times)}, {targets.size}) (keys x targets) with integer targets, "
                f"got {values.shape}"
            )
        cubic = self.interpolation == "cubic"
        for name in ("in_tangents", "out_tangents"):
            tangent = getattr(self, name)
            if cubic != (tangent is not None):
                raise ValueError(f"{name}: needed for 'cubic' interpolation and only for it")
            if tangent is not None:
                tangent = as_float_array(tangent, name, ndim=2)
                if tangent.shape != values.shape:
                    raise ValueError(f"{name}: expected shape {values.shape}, got {tangent.shape}")
                object.__setattr__(self, name, frozen_copy(tangent))
        for name, array in (("targets", targets.astype(np.int64)), ("times", times), ("values", values)):
            object.__setattr__(self, name, frozen_copy(array))

    def sample(self, time) -> np.ndarray:
        """The weights at ``time``, clamped before the first key and after the last.

        Parameters
        ----------
        time : float
            Seconds.

        Returns
        -------
        numpy.ndarray, shape (m,)
        """
        t = as_float_array(time, "time", ndim=0).reshape(1)
        tangents = [None if a is None else a[:, :, None] for a in (self.in_tangents, self.out_tangents)]
        # each weight is a track of width 1: evaluate's linear, step and cubic formulas component-wise
        return evaluate(self.times, self.values[:, :, None], *tangents, self.interpolation, t)[0, :, 0]


@dataclass(frozen=True, eq=False)
class MorphTargets:
    """The morph targets of a mesh: offsets per target and vertex, names, default weights and animations.

    Attributes
    ----------
    positions : numpy.ndarray, shape (T, V, 3), float32
        Each target's position offsets, read-only.
    normals : numpy.ndarray, shape (T, V, 3), float32, or None
        Each target's normal offsets (``None``: the targets leave the normals alone).
    names : tuple of str
        One per target (a glTF file's ``mesh.extras.targetNames``, else ``"target<t>"``).
    default_weights : numpy.ndarray, shape (T,)
        The weights without an animation (glTF: ``node.weights``, else ``mesh.weights``, else 0).
    animations : dict of str to tuple of WeightTrack
        By animation name (a rig's :attr:`~skinlab.Rig.animations` names, where they share one):
        the tracks that key some targets' weights; the other targets keep their defaults.
    """

    positions: np.ndarray
    normals: np.ndarray | None = None
    names: tuple = ()
    default_weights: np.ndarray | None = None
    animations: dict = field(default_factory=dict)

    def __post_init__(self):
        positions = np.asarray(self.positions)
        if positions.ndim != 3 or positions.shape[2] != 3 or not positions.shape[0]:
            raise ValueError(f"positions: expected shape (T, V, 3) with T >= 1, got {positions.shape}")
        n = positions.shape[0]
        arrays = {"positions": positions}
        if self.normals is not None:
            arrays["normals"] = np.asarray(self.normals)
            if arrays["normals"].shape != positions.shape:
                raise ValueError(f"normals: expected shape {positions.shape}, got {arrays['normals'].shape}")
        for name, array in arrays.items():
            array = as_float_array(array, name)  # (finite)
            object.__setattr__(self, name, frozen_copy(array, np.float32))
        names = tuple(self.names) or tuple(f"target{t}" for t in range(n))
        if len(names) != n or not all(isinstance(name, str) for name in names):
            raise ValueError(f"names: expected {n} strings, one per target, got {self.names!r}")
        object.__setattr__(self, "names", names)
        weights = (
            np.zeros(n) if self.default_weights is None else as_float_array(self.default_weights, "default_weights")
        )
        if weights.shape != (n,):
            raise ValueError(f"default_weights: expected shape ({n},), got {weights.shape}")
        object.__setattr__(self, "default_weights", frozen_copy(weights))
        for name, tracks in self.animations.items():
            for track in tracks:
                if not isinstance(track, WeightTrack) or track.targets.min() < 0 or track.targets.max() >= n:
                    raise ValueError(f"animations[{name!r}]: expected WeightTracks of targets 0..{n - 1}")
        object.__setattr__(self, "animations", dict(self.animations))

    @property
    def n_targets(self) -> int:
        """Number of targets T."""
        return self.positions.shape[0]

    @property
    def n_vertices(self) -> int:
        """Number of vertices V of the mesh the targets move."""
        return self.positions.shape[1]

    def weights(self, animation: str | None = None, time: float = 0.0) -> np.ndarray:
        """The targets' weights: the defaults, with ``animation``'s tracks sampled at ``time``.

        Parameters
        ----------
        animation : str, optional
            A key of :attr:`animations`; ``None``: the defaults alone.
        time : float
            Seconds; each track is clamped outside its keys.

        Returns
        -------
        numpy.ndarray, shape (T,)

        Raises
        ------
        ValueError
            ``animation`` is not ``None`` and not a key of :attr:`animations`.
        """
        weights = self.default_weights.copy()
        if animation is None:
            return weights
        if animation not in self.animations:
            raise ValueError(f"animation: {animation!r} is not one of {sorted(self.animations)}")
        for track in self.animations[animation]:
            weights[track.targets] = track.sample(time)
        return weights

    def apply(self, mesh: Mesh, weights=None) -> Mesh:
        """``mesh`` moved by the targets (:func:`apply_morph`), its normals renormalized.

        Parameters
        ----------
        mesh : Mesh
            The rest mesh the targets move (V vertices).
        weights : array_like, shape (T,), optional
            Default :attr:`default_weights`.

        Returns
        -------
        Mesh
            The same triangles; the normals are the rest normals where :attr:`normals` is ``None``.

        Raises
        ------
        ValueError
            ``mesh`` has another number of vertices, or the weights make a position overflow.
        """
        weights = self.default_weights if weights is None else weights
        if mesh.n_vertices != self.n_vertices:
            raise ValueError(f"mesh: has {mesh.n_vertices} vertices, the morph targets {self.n_vertices}")
        positions = apply_morph(mesh.positions, self.positions, weights)
        if not np.isfinite(positions).all():
            raise ValueError("weights: the morphed positions overflow")
        normals = mesh.normals
        if self.normals is not None:
            normals = kernels.unit_rows(apply_morph(normals, self.normals, weights))
        return Mesh(positions, mesh.triangles, normals, validate=False)

    def __repr__(self) -> str:
        animations = ", ".join(self.animations) or "none"
        return f"MorphTargets({self.n_targets} targets of {self.n_vertices} vertices; animations: {animations})"
