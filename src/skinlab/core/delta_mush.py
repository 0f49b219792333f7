"""Delta mush (Mancewicz et al. 2014): smooth the skinned mesh, then put the rest mesh's detail back.

Linear blend skinning collapses joints (notebook 07). Smoothing the skinned mesh hides the
collapse but also erases the shape. Delta mush keeps the smoothing and restores the shape: at
bind time it measures, at every vertex, how far the rest mesh lies from its own smoothed copy
(the *delta*), in a frame that rides on the smoothed surface; after skinning it smooths the
skinned mesh the same way and adds each delta back in the frame of the smoothed, skinned surface.
For a rest vertex ``p``, the smoothing operator ``S`` and a vertex frame ``F`` (three orthonormal
columns)::

    delta = F(S(rest))^T (p - S(rest)_v)            (bind time, once)
    p'    = S(q)_v + F(S(q)) delta,   q = LBS(p)    (every pose)

``S`` is ``iterations`` steps of umbrella smoothing, ``x <- x + step (mean of neighbours - x)``
(Blender's Corrective Smooth with "Simple" smoothing, the paper's operator). The frame at a vertex
is its area-weighted normal ``n`` on the smoothed mesh, the tangent ``t`` towards its first
neighbour projected off ``n``, and ``b = n x t``. At the bind pose ``p' = p`` exactly, whatever
``S`` does; in a pose, the result is as smooth as the skinned mesh's smoothed copy in the large
and carries the rest mesh's detail in the small. Vertices at one position (the seams files split
for texture coordinates) are welded first, so smoothing does not open the seams.

:class:`DeltaMush` holds the bind-time data of one binding; :func:`skin_delta_mush` is the
``"delta_mush"`` entry of :data:`skinlab.core.skinning.METHODS`, with the default parameters
(built once per binding and kept while the binding lives).
"""

from __future__ import annotations

import weakref

import numpy as np
import scipy.sparse

from skinlab.core import _kernels as kernels
from skinlab.core.binding import Binding, check_pose
from skinlab.core.mesh import compute_normals
from skinlab.core.skeleton import Pose
from skinlab.core.validation import check_instance, check_int, check_real
from skinlab.core.weights._welding import weld

__all__ = ["DeltaMush", "skin_delta_mush", "skin_delta_mush_reference", "smooth", "DEFAULT_ITERATIONS", "DEFAULT_STEP"]

DEFAULT_ITERATIONS = 30
"""Smoothing steps of :func:`skin_delta_mush`. Blender's Corrective Smooth repeats 5 by default, which
barely changes the sample tube's joints; the smoothing reaches about ``sqrt(iterations)`` edges, and
at 30 the tube's 180 degree twist keeps 36 % of its radius and 53 % of its volume where linear blend
skinning keeps 0 % and 40 % (100 steps: 79 % and 79 %, at the cost of a flatter bend)."""
DEFAULT_STEP = 0.5
"""Smoothing step of :func:`skin_delta_mush`: each vertex moves half way to its neighbours' mean."""


def _umbrella(n: int, triangles: np.ndarray, step: float) -> scipy.sparse.csr_matrix:
    """The sparse matrix of one smoothing step, ``(1 - step) I + step D^-1 A`` (A: vertex adjacency)."""
    edges = triangles[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
    edges = np.concatenate([edges, edges[:, ::-1]])
    adjacency = scipy.sparse.csr_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n))
    adjacency.data[:] = 1.0  # an edge shared by two triangles counts once
    degree = np.asarray(adjacency.sum(axis=1)).ravel()
    mean = scipy.sparse.diags(1.0 / np.maximum(degree, 1.0)) @ adjacency
    alone = scipy.sparse.diags((degree == 0).astype(float))  # an isolated vertex stays put
    return ((1.0 - step) * scipy.sparse.identity(n) + step * (mean + alone)).tocsr()


def smooth(positions, triangles, iterations: int = DEFAULT_ITERATIONS, step: float = DEFAULT_STEP) -> np.ndarray:
    """Umbrella smoothing: ``iterations`` times, every vertex moves ``step`` of the way to its neighbours' mean.

    Parameters
    ----------
    positions : array_like, shape (n, 3)
    triangles : array_like of int, shape (m, 3)
    iterations : int
        Number of steps, >= 0.
    step : float
        In (0, 1].

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        The smoothed positions (vertices are not welded here; :class:`DeltaMush` welds first).
    """
    positions = np.asarray(positions, dtype=np.float64)
    operator = _umbrella(len(positions), np.asarray(triangles, dtype=np.int64), _check_step(step))
    for _ in range(check_int(iterations, "iterations", low=0)):
        positions = operator @ positions
    return positions


def _check_step(step) -> float:
    step = check_real(step, "step", positive=True)
    if step > 1.0:
        raise ValueError(f"step: expected a number in (0, 1], got {step}")
    return step


def _frames(positions: np.ndarray, triangles: np.ndarray, neighbour: np.ndarray) -> np.ndarray:
    """Each vertex's frame, shape (n, 3, 3): columns tangent, bitangent, normal (orthonormal, right-handed)."""
    normal = compute_normals(positions, triangles)
    edge = positions[neighbour] - positions
    tangent = edge - np.sum(edge * normal, axis=1, keepdims=True) * normal
    length = np.linalg.norm(tangent, axis=1, keepdims=True)
    fallback = kernels.cross(normal, np.where(np.abs(normal[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]]))
    tangent = np.where(length > 1e-12, tangent / np.maximum(length, 1e-300), kernels.unit_rows(fallback))
    return np.stack([tangent, kernels.cross(normal, tangent), normal], axis=2)


class DeltaMush:
    """The bind-time data of delta mush for one binding: the smoothing operator and the rest deltas.

    Parameters
    ----------
    binding : Binding
        From :func:`skinlab.bind`; its rest mesh gives the deltas.
    iterations : int
        Smoothing steps (>= 0; 0 gives plain linear blend skinning).
    step : float
        Smoothing step in (0, 1].
    skinning : str
        The skinning method smoothed, a name in :data:`skinlab.core.skinning.METHODS` other than
        ``"delta_mush"`` (default ``"lbs"``, as the paper).

    Attributes
    ----------
    deltas : numpy.ndarray, shape (w, 3)
        Each welded vertex's rest offset from the smoothed rest mesh, in its frame (tangent,
        bitangent, normal components).
    """

    def __init__(
        self, binding: Binding, iterations: int = DEFAULT_ITERATIONS, step: float = DEFAULT_STEP, skinning: str = "lbs"
    ):
        check_instance(binding, "binding", Binding)
        from skinlab.core.skinning import METHODS  # skinning lists this module's method

        if skinning not in METHODS or skinning == "delta_mush":
            raise ValueError(f"skinning: expected one of {[m for m in METHODS if m != 'delta_mush']}, got {skinning!r}")
        self.binding, self.skinning = binding, skinning
        self.iterations = check_int(iterations, "iterations", low=0)
        welded, self._triangles, self._inverse = weld(binding.mesh.positions, binding.mesh.triangles)
        self._first = np.empty(len(welded), dtype=np.int64)
        self._first[self._inverse] = np.arange(len(self._inverse))
        self._operator = _umbrella(len(welded), self._triangles, _check_step(step))
        self._neighbour = _first_neighbours(len(welded), self._triangles)
        smoothed = self._smooth(welded)
        frames = _frames(smoothed, self._triangles, self._neighbour)
        self.deltas = np.einsum("nji,nj->ni", frames, welded - smoothed)
        self.deltas.flags.writeable = False

    def _smooth(self, positions: np.ndarray) -> np.ndarray:
        for _ in range(self.iterations):
            positions = self._operator @ positions
        return positions

    def apply(self, skinned) -> np.ndarray:
        """Delta mush of already skinned positions: smooth them, then add the deltas in the smoothed frames.

        Parameters
        ----------
        skinned : array_like, shape (n, 3)
            The binding's mesh deformed by any skinning method.

        Returns
        -------
        numpy.ndarray, shape (n, 3)
        """
        skinned = np.asarray(skinned, dtype=np.float64)
        if skinned.shape != self.binding.mesh.positions.shape:
            raise ValueError(f"skinned: expected shape {self.binding.mesh.positions.shape}, got {skinned.shape}")
        smoothed = self._smooth(skinned[self._first])
        frames = _frames(smoothed, self._triangles, self._neighbour)
        return (smoothed + np.einsum("nij,nj->ni", frames, self.deltas))[self._inverse]

    def skin(self, pose: Pose, normals: bool = True):
        """Skin with :attr:`skinning`, then :meth:`apply`; normals recomputed from the result's triangles.

        Returns
        -------
        positions : numpy.ndarray, shape (n, 3)
            Alone when ``normals`` is ``False``.
        normals : numpy.ndarray, shape (n, 3)
            Area-weighted unit normals of the result (welded across seams); only when ``normals`` is ``True``.
        """
        from skinlab.core.skinning import skin

        check_pose(self.binding, pose)
        positions = self.apply(skin(self.binding, pose, self.skinning, normals=False))
        if not normals:
            return positions
        return positions, compute_normals(positions[self._first], self._triangles)[self._inverse]


def _first_neighbours(n: int, triangles: np.ndarray) -> np.ndarray:
    """For each vertex, one neighbour across an edge (the next corner of its first triangle); itself if none."""
    neighbour = np.arange(n)
    corners = triangles.reshape(-1)
    following = triangles[:, [1, 2, 0]].reshape(-1)
    neighbour[corners[::-1]] = following[::-1]  # the last write per vertex is its first triangle's
    return neighbour


_PREPARED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def skin_delta_mush(binding: Binding, pose: Pose, normals: bool = True):
    """Delta mush with the default parameters (:data:`DEFAULT_ITERATIONS`, :data:`DEFAULT_STEP`, over ``"lbs"``).

    The :class:`DeltaMush` of ``binding`` is built on the first call and kept while the binding lives.
    Arguments and returns as every skinning method's (:attr:`skinlab.core.skinning.SkinningMethod.skin`).
    """
    check_instance(binding, "binding", Binding)
    prepared = _PREPARED.get(binding)
    if prepared is None:
        prepared = _PREPARED[binding] = DeltaMush(binding)
    return prepared.skin(pose, normals)


def skin_delta_mush_reference(binding: Binding, pose: Pose, normals: bool = True):
    """:func:`skin_delta_mush` written vertex by vertex, for the tests (slow: small meshes only).

    The same formulas as the module documentation with explicit neighbour sets, Python loops for
    the smoothing and a Gram-Schmidt frame per vertex; the skinned positions come from
    :func:`skinlab.core.skinning.skin_reference`. Same arguments and returns as :func:`skin_delta_mush`.
    """
    from skinlab.core.skinning import skin_reference

    welded, triangles, inverse = weld(binding.mesh.positions, binding.mesh.triangles)
    neighbours = [[] for _ in welded]
    for triangle in triangles.tolist():
        for a, b in zip(triangle, triangle[1:] + triangle[:1]):
            for u, v in ((a, b), (b, a)):
                if v not in neighbours[u]:
                    neighbours[u].append(v)

    def smoothed(points):
        for _ in range(DEFAULT_ITERATIONS):
            means = [np.mean(points[n], axis=0) if n else points[v] for v, n in enumerate(neighbours)]
            points = points + DEFAULT_STEP * (np.array(means) - points)
        return points

    first_triangle = {}
    for triangle in triangles.tolist():
        for k, v in enumerate(triangle):
            first_triangle.setdefault(v, triangle[(k + 1) % 3])

    def frames(points):
        normal = compute_normals(points, triangles)
        result = []
        for v, n in enumerate(normal):
            edge = points[first_triangle.get(v, v)] - points[v]
            t = edge - (edge @ n) * n
            t = t / np.linalg.norm(t)
            result.append(np.column_stack([t, np.cross(n, t), n]))
        return np.array(result)

    rest = smoothed(welded)
    deltas = [f.T @ (p - s) for f, p, s in zip(frames(rest), welded, rest)]
    first = {int(w): v for v, w in reversed(list(enumerate(inverse)))}
    skinned = skin_reference(binding, pose, normals=False)
    moved = smoothed(skinned[[first[w] for w in range(len(welded))]])
    result = np.array([s + f @ d for s, f, d in zip(moved, frames(moved), deltas)])
    positions = result[inverse]
    return (positions, compute_normals(result, triangles)[inverse]) if normals else positions
