"""The table of weight methods that :func:`skinlab.bind` dispatches on.

A method is one :class:`WeightMethod` entry of :data:`WEIGHT_METHODS`: its name, the function
that computes the weights from a :class:`BindInput`, whether that function returns the
``k`` strongest bones per vertex or a dense weight per bone (of which ``bind`` keeps the
``k`` largest), whether it uses ``exponent``, how many progress steps it reports and which
optional libraries it needs. ``bind`` computes the straight-line distances for every method,
checks the method's optional libraries, and checks the shapes of what it returns.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from skinlab.core.weights._distance import strongest_weights, weights_from_distances
from skinlab.core.weights._geodesic import body_distance_steps, body_distances
from skinlab.core.weights._heat import heat_steps, heat_weights
from skinlab.core.weights._optional import optional_module


@dataclass(frozen=True)
class BindInput:
    """What a weight method is given: the mesh, the bones and the options of one ``bind`` call.

    Attributes
    ----------
    positions : numpy.ndarray, shape (n, 3)
        The rest-pose vertices.
    triangles : numpy.ndarray of int, shape (m, 3)
        Non-degenerate triangles.
    heads, tails : numpy.ndarray, shape (b, 3)
        The bones' segments in the bind pose.
    distances : numpy.ndarray, shape (n, b)
        Straight-line vertex-to-bone distances (:func:`~skinlab.core.weights.point_segment_distance`).
    bones_per_vertex : int
        ``k``, 1 to 4 (``bind`` caps the result at the number of bones).
    exponent : float
        The falloff of ``1 / d**exponent``, positive.
    on_bone : float
        Distances at or below this count as lying on the bone (``1e-9`` of the bounding-box diagonal).
    progress : tqdm-like or None
        Already reset to :attr:`WeightMethod.steps` steps; the method calls ``update(steps)``.
    """

    positions: np.ndarray
    triangles: np.ndarray
    heads: np.ndarray
    tails: np.ndarray
    distances: np.ndarray
    bones_per_vertex: int
    exponent: float
    on_bone: float
    progress: object = None


@dataclass(frozen=True)
class WeightMethod:
    """One way of computing binding weights: an entry of :data:`WEIGHT_METHODS`.

    Attributes
    ----------
    name : str
        The ``method=`` of :func:`skinlab.bind`: the key of the entry, named in its errors.
    compute : callable
        ``compute(BindInput) -> (indices, weights)``: int bone indices and weights, both of
        shape ``(n, j)`` with ``1 <= j <= bones_per_vertex``, rows summing to 1 in descending
        order; or, when :attr:`dense`, weights of every bone, shape ``(n, b)``.
    dense : bool
        ``compute`` returns ``(n, b)`` weights, of which ``bind`` keeps the ``k`` largest
        (:func:`~skinlab.core.weights.strongest_weights`).
    uses_exponent : bool
        Whether ``exponent`` changes the result (a user interface can hide it where not).
    steps : callable or None
        ``steps(n_bones) -> int``: the progress steps ``compute`` reports; ``None`` for none.
    requires : tuple of str
        Optional modules ``compute`` imports (keys of
        :data:`skinlab.core.weights._optional.OPTIONAL_PACKAGES`).
    """

    name: str
    compute: Callable
    dense: bool = False
    uses_exponent: bool = True
    steps: Callable | None = None
    requires: tuple = ()

    def check_available(self) -> None:
        """Import the optional modules the method needs, or raise an ``ImportError`` naming it and them."""
        for module in self.requires:
            optional_module(module, f'bind(method="{self.name}")')

    def weights(self, given: BindInput):
        """Run :attr:`compute` on ``given``: the ``k`` strongest bones of each vertex.

        Returns
        -------
        indices : numpy.ndarray of int, shape (n, j)
        weights : numpy.ndarray, shape (n, j)
            ``1 <= j <= bones_per_vertex``.

        Raises
        ------
        ValueError
            ``compute`` returned arrays of the wrong shapes (named with the method).
        """
        result = self.compute(given)
        if self.dense:
            result = strongest_weights(result, given.bones_per_vertex)
        indices, weights = (np.asarray(a) for a in result)
        n = len(given.positions)
        if indices.shape != weights.shape or indices.ndim != 2 or len(indices) != n:
            raise ValueError(
                f"method {self.name!r}: returned indices {indices.shape} and weights {weights.shape}, "
                f"expected both (n, k) with n = {n}"
            )
        if not 1 <= indices.shape[1] <= given.bones_per_vertex:
            raise ValueError(
                f"method {self.name!r}: returned {indices.shape[1]} bones per vertex, "
                f"expected 1 to {given.bones_per_vertex}"
            )
        return indices, weights


def _distance(given: BindInput):
    return weights_from_distances(given.distances, given.bones_per_vertex, given.exponent, given.on_bone)


def _geodesic(given: BindInput):
    along = body_distances(given.positions, given.triangles, given.heads, given.tails, given.distances, given.progress)
    return weights_from_distances(along, given.bones_per_vertex, given.exponent, given.on_bone)


def _heat(given: BindInput):
    return heat_weights(given.positions, given.triangles, given.heads, given.tails, given.distances, given.progress)


WEIGHT_METHODS = {
    "distance": WeightMethod("distance", _distance),
    "geodesic": WeightMethod("geodesic", _geodesic, steps=body_distance_steps, requires=("embreex",)),
    "heat": WeightMethod(
        "heat", _heat, dense=True, uses_exponent=False, steps=heat_steps, requires=("embreex", "robust_laplacian")
    ),
}
"""The weight methods by name, in the order tables list them. A new method is one entry:
``WEIGHT_METHODS["mine"] = WeightMethod("mine", compute)``."""


class MethodNames(Sequence):
    """The names of :data:`WEIGHT_METHODS`, in table order, always current (``BIND_METHODS``).

    Compares equal to the tuple of the names; ``in``, iteration and indexing read the table.
    """

    def __getitem__(self, index):
        """The name (or tuple of names, for a slice) at ``index`` in table order."""
        return tuple(WEIGHT_METHODS)[index]

    def __len__(self) -> int:
        """Number of methods."""
        return len(WEIGHT_METHODS)

    def __eq__(self, other) -> bool:
        """Whether ``other`` is a sequence of the same names in the same order."""
        return isinstance(other, Sequence) and not isinstance(other, str) and tuple(self) == tuple(other)

    __hash__ = None

    def __repr__(self) -> str:
        """The names as a tuple."""
        return repr(tuple(self))
