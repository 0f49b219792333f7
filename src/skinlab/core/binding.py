"""Binding a mesh to a skeleton: weights from distances to bones (thesis section 3.2).

For every vertex, the distance to each bone's segment ``[B, E]`` in the bind pose is measured;
the ``k`` nearest bones get weights proportional to ``1 / d**exponent``, normalized to sum to 1
(``method="distance"``, the thesis's). ``method="geodesic"`` measures the same distance along
the body instead of through the air, ``method="heat"`` uses bone heat. Each method is an entry
of :data:`skinlab.core.weights.WEIGHT_METHODS`, and a new method is one more entry there. The
vertex position and normal are then re-expressed in the frame of each of its bones:
``local = rotate(p - B, conjugate(orientation))``.
"""

from __future__ import annotations

import functools
import math
import numbers
from dataclasses import KW_ONLY, InitVar, dataclass

import numpy as np
import scipy.sparse

from skinlab.core import quaternion as quat
from skinlab.core.mesh import Mesh
from skinlab.core.skeleton import Pose, Skeleton
from skinlab.core.validation import (
    as_float_array,
    check_choice,
    check_instance,
    check_int,
    check_real,
    check_triangles_nondegenerate,
    frozen_copy,
)
from skinlab.core.weights import (
    WEIGHT_METHODS,
    BindInput,
    MethodNames,
    point_segment_distance,
    strongest_weights,
    weights_from_distances,
)

__all__ = [
    "Binding",
    "bind",
    "check_pose",
    "check_pose_matches",
    "point_segment_distance",
    "weights_from_distances",
    "strongest_weights",
    "MAX_BONES_PER_VERTEX",
    "WEIGHT_BLOCK_ROWS",
    "WEIGHT_SUM_TOLERANCE",
    "BIND_METHODS",
]

MAX_BONES_PER_VERTEX = 4
"""The shader takes at most 4 influences per vertex, as in the thesis."""

WEIGHT_BLOCK_ROWS = 131072
"""Vertices per row block of :attr:`Binding.weight_blocks` (each block's blended matrices stay in cache)."""

BIND_METHODS = MethodNames()
"""The names of :data:`~skinlab.core.weights.WEIGHT_METHODS`, in table order (``"distance"``,
``"geodesic"``, ``"heat"``, and any method added there): a read-only sequence equal to their tuple."""


@dataclass(frozen=True, eq=False)
class Binding:
    """A mesh bound to a skeleton: up to 4 bones, weights and bone-local copies per vertex.

    Immutable: the arrays are copied in on construction and read-only (``flags.writeable =
    False``; writing raises ``ValueError``), so quantities derived from them, such as
    :attr:`weight_blocks`, are computed once and never go stale. Bind again for other weights.

    Checked on construction: ``mesh`` a :class:`Mesh` and ``bind_pose`` a :class:`Pose`,
    ``bone_indices`` integers of shape (n, k) for the mesh's n vertices, each in
    ``0 .. n_bones - 1``, ``weights`` of the same shape, finite, non-negative, each row summing
    to 1 within :data:`WEIGHT_SUM_TOLERANCE` (not renormalized: divide by the row sums first),
    ``bones_per_vertex`` equal to k, ``exponent`` positive or NaN (a method without one). A
    wrong type raises ``TypeError``, a wrong value ``ValueError`` naming the attribute.

    Attributes
    ----------
    mesh : Mesh
        The rest-pose mesh that was bound (n vertices).
    bind_pose : Pose
        The skeleton's forward kinematics at binding time.
    bone_indices : numpy.ndarray of int32, shape (n, k)
        Bones influencing each vertex, nearest first.
    weights : numpy.ndarray, shape (n, k)
        Non-negative, each row sums to 1, in descending order.
    bones_per_vertex : int
        ``k``: the requested count, capped at the number of bones.
    exponent : float
        The falloff exponent used (by ``"distance"`` and ``"geodesic"``; ``"heat"`` has none); NaN
        for weights that were not computed (a binding loaded from a file).
    method : str
        The key of the :data:`skinlab.core.weights.WEIGHT_METHODS` entry that computed the weights.

    Parameters
    ----------
    validate : bool, keyword-only
        ``False`` skips the checks and the copies, for arrays a file reader has checked itself
        (as :class:`~skinlab.core.tracks.Track`'s). The caller then promises: ``mesh`` a
        :class:`Mesh` and ``bind_pose`` a :class:`Pose`, ``bone_indices`` an int32 array
        (n, k) for the mesh's n vertices with k in 1..4, each in ``0 .. n_bones - 1``,
        ``weights`` a float64 array (n, k), finite, non-negative, rows summing to 1 within
        :data:`WEIGHT_SUM_TOLERANCE`, ``bones_per_vertex`` the int k, ``exponent`` a float,
        positive or NaN, and ``method`` a str. The binding keeps those very arrays and makes
        them read-only.
    """

    mesh: Mesh
    bind_pose: Pose
    bone_indices: np.ndarray
    weights: np.ndarray
    bones_per_vertex: int
    exponent: float
    method: str = "distance"
    _: KW_ONLY
    validate: InitVar[bool] = True

    def __post_init__(self, validate: bool):
        if not validate:  # checked by the caller (the class documentation says what it promises)
            self.bone_indices.flags.writeable = False
            self.weights.flags.writeable = False
            return
        check_instance(self.mesh, "mesh", Mesh)
        check_instance(self.bind_pose, "bind_pose", Pose, hint="from Skeleton.forward_kinematics()")
        n, b = self.mesh.n_vertices, self.bind_pose.n_bones
        indices, weights = _binding_arrays(self.bone_indices, self.weights, n, b)
        object.__setattr__(self, "bone_indices", indices)
        object.__setattr__(self, "weights", weights)
        k = check_int(self.bones_per_vertex, "bones_per_vertex", 1, MAX_BONES_PER_VERTEX)
        if k != indices.shape[1]:
            raise ValueError(f"bones_per_vertex: {k}, but bone_indices has {indices.shape[1]} per vertex")
        object.__setattr__(self, "bones_per_vertex", k)
        exponent = self.exponent
        if not (isinstance(exponent, numbers.Real) and math.isnan(exponent)):  # NaN: the method has none
            exponent = check_real(exponent, "exponent", positive=True)
        object.__setattr__(self, "exponent", float(exponent))
        check_instance(self.method, "method", str)

    def __repr__(self) -> str:
        return (
            f"Binding({self.n_vertices} vertices, {self.n_bones} bones, {self.bones_per_vertex} per vertex, "
            f"method {self.method!r})"
        )

    @functools.cached_property
    def local_positions(self) -> np.ndarray:
        """Each vertex in the frame of each of its bones, shape (n, k, 3), read-only.

        ``rotate(p - B_bone, conjugate(orientation_bone))`` with the bind pose's head ``B`` and
        orientation (w-first) of bone ``bone_indices[v, i]``: the thesis's bone-local copy, which
        :func:`skinlab.skin_reference` and the thesis's shader move. Computed on first use and
        kept; the matrix-palette and fast paths of :func:`skinlab.skin` start from the rest
        vertex and never need it.
        """
        pose = self.bind_pose
        inverse = quat.conjugate(pose.orientations)[self.bone_indices]
        local = quat.rotate(self.mesh.positions[:, None, :] - pose.heads[self.bone_indices], inverse)
        local.flags.writeable = False
        return local

    @functools.cached_property
    def local_normals(self) -> np.ndarray:
        """Each vertex normal in the frame of each of its bones, shape (n, k, 3), read-only.

        ``rotate(normal, conjugate(orientation_bone))`` per influence, as
        :attr:`local_positions`; computed on first use and kept.
        """
        inverse = quat.conjugate(self.bind_pose.orientations)[self.bone_indices]
        normals = np.broadcast_to(self.mesh.normals[:, None, :], inverse.shape[:2] + (3,))
        local = quat.rotate(normals, inverse)
        local.flags.writeable = False
        return local

    @functools.cached_property
    def homogeneous_positions(self) -> np.ndarray:
        """The rest positions with a fourth coordinate 1, ``(x, y, z, 1)``, shape (n, 4), read-only.

        What a vertex's blended 3x4 matrix ``[A | t]`` multiplies: ``[A | t] (p, 1) = A p + t``.
        Computed on first use and kept.
        """
        positions = np.ones((self.n_vertices, 4))
        positions[:, :3] = self.mesh.positions
        positions.flags.writeable = False
        return positions

    @functools.cached_property
    def bind_rotations_inverse(self) -> np.ndarray:
        """Each bone's bind rotation matrix transposed, ``R_bind^T``, shape (b, 3, 3), read-only.

        The rotation matrices of the bind pose's :attr:`~Pose.orientations` (for column vectors),
        inverted: the rest-to-pose rotation of a bone is ``R_pose R_bind^T``. Computed on first use
        and kept.
        """
        inverse = np.ascontiguousarray(quat.to_matrix(self.bind_pose.orientations).transpose(0, 2, 1))
        inverse.flags.writeable = False
        return inverse

    @functools.cached_property
    def weight_blocks(self) -> tuple:
        """Row blocks of the sparse ``(n, b)`` weight matrix ``W`` (``W[v, bone]`` = that bone's weight at ``v``).

        Computed on first use and kept (the binding never changes); :func:`skinlab.skin` blends
        the bones' matrices with one sparse product per block.

        Returns
        -------
        tuple of (int, int, scipy.sparse.csr_matrix)
            ``(start, stop, W[start:stop])`` for consecutive blocks of at most
            :data:`WEIGHT_BLOCK_ROWS` vertices, each of shape ``(stop - start, n_bones)``.
        """
        n, k = self.weights.shape
        blocks = []
        for start in range(0, n, WEIGHT_BLOCK_ROWS):
            stop = min(n, start + WEIGHT_BLOCK_ROWS)
            rows = stop - start
            matrix = scipy.sparse.csr_matrix(
                (
                    self.weights[start:stop].ravel(),
                    self.bone_indices[start:stop].ravel(),
                    np.arange(0, rows * k + 1, k, dtype=np.int32),
                ),
                shape=(rows, self.n_bones),
            )
            blocks.append((start, stop, matrix))
        return tuple(blocks)

    @property
    def names(self) -> tuple:
        """Bone names, in skeleton order."""
        return self.bind_pose.names

    @property
    def n_bones(self) -> int:
        """Number of bones of the bound skeleton."""
        return self.bind_pose.n_bones

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return self.mesh.n_vertices

    def bone_weights(self, bone) -> np.ndarray:
        """Weight of one bone at every vertex.

        Parameters
        ----------
        bone : str or int
            Bone name or index.

        Returns
        -------
        numpy.ndarray, shape (n,)
            0 where the bone is not among the vertex's influences.
        """
        index = self.bind_pose.index(bone) if isinstance(bone, str) else int(bone)
        if not 0 <= index < self.n_bones:
            raise ValueError(f"bone: index {index} out of range 0..{self.n_bones - 1}")
        return np.sum(np.where(self.bone_indices == index, self.weights, 0.0), axis=1)

    def dominant_bones(self) -> np.ndarray:
        """Index of the bone with the largest weight at each vertex, shape (n,)."""
        return self.bone_indices[:, 0].copy()

    def padded(self, k: int = MAX_BONES_PER_VERTEX):
        """The binding widened to ``k`` influences with zero-weight padding (GPU layout).

        Returns
        -------
        bone_indices : numpy.ndarray of int32, shape (n, k)
        weights : numpy.ndarray, shape (n, k)
        local_positions : numpy.ndarray, shape (n, k, 3)
        local_normals : numpy.ndarray, shape (n, k, 3)
        """
        have = self.bones_per_vertex
        if k < have:
            raise ValueError(f"k: binding has {have} bones per vertex, cannot pad to {k}")
        n = self.n_vertices
        extra = k - have
        return (
            np.concatenate([self.bone_indices, np.zeros((n, extra), np.int32)], axis=1),
            np.concatenate([self.weights, np.zeros((n, extra))], axis=1),
            np.concatenate([self.local_positions, np.zeros((n, extra, 3))], axis=1),
            np.concatenate([self.local_normals, np.tile([0.0, 1.0, 0.0], (n, extra, 1))], axis=1),
        )


WEIGHT_SUM_TOLERANCE = 1e-6
"""How far from 1 a :class:`Binding`'s weights may sum at a vertex."""


def _binding_arrays(bone_indices, weights, n_vertices: int, n_bones: int) -> tuple[np.ndarray, np.ndarray]:
    """A binding's ``bone_indices`` (int32) and ``weights`` (float64) as read-only copies of shape
    (n, k), checked: integers in ``0..n_bones - 1``, finite non-negative weights summing to 1."""
    indices = np.asarray(bone_indices)
    if indices.dtype == bool or not np.issubdtype(indices.dtype, np.integer):
        raise TypeError(f"bone_indices: expected an array of integers, got dtype {indices.dtype}")
    weights = as_float_array(weights, "weights")
    if indices.ndim != 2 or not 1 <= indices.shape[1] <= MAX_BONES_PER_VERTEX or len(indices) != n_vertices:
        raise ValueError(
            f"bone_indices: expected shape ({n_vertices}, k) with k in 1..{MAX_BONES_PER_VERTEX} (one row per "
            f"vertex), got {indices.shape}"
        )
    if weights.shape != indices.shape:
        raise ValueError(f"weights: expected shape {indices.shape} (like bone_indices), got {weights.shape}")
    outside = (indices < 0) | (indices >= n_bones)
    if np.any(outside):
        v, i = (int(x) for x in np.argwhere(outside)[0])
        raise ValueError(f"bone_indices: vertex {v} names bone {int(indices[v, i])}, outside 0..{n_bones - 1}")
    if np.any(weights < 0.0):
        v, i = (int(x) for x in np.argwhere(weights < 0.0)[0])
        raise ValueError(f"weights: vertex {v}'s weight {weights[v, i]:.6g} is negative")
    sums = weights.sum(axis=1)
    off = np.abs(sums - 1.0) > WEIGHT_SUM_TOLERANCE
    if np.any(off):
        v = int(np.argmax(off))
        raise ValueError(f"weights: vertex {v}'s weights sum to {sums[v]:.6g}, not 1 (divide each row by its sum)")
    return frozen_copy(indices, np.int32), frozen_copy(weights, np.float64)


def check_pose_matches(bind_pose, pose) -> None:
    """Check that ``pose`` is a :class:`Pose` of the same bones as ``bind_pose``.

    Raises
    ------
    TypeError
        If either is not a :class:`Pose`.
    ValueError
        If the pose's bones differ from the bound skeleton's (bones edited after binding).
    """
    check_instance(bind_pose, "bind_pose", Pose)
    check_instance(pose, "pose", Pose, hint="from Skeleton.forward_kinematics()")
    if pose.names != bind_pose.names:
        raise ValueError(
            f"pose: its bones {list(pose.names)[:5]}... ({pose.n_bones}) differ from the bound "
            f"skeleton's {list(bind_pose.names)[:5]}... ({bind_pose.n_bones}); bind again after editing bones"
        )


def check_pose(binding, pose) -> None:
    """Check that ``pose`` can deform ``binding``: the right types and the same bones.

    Raises
    ------
    TypeError
        If ``binding`` is not a :class:`Binding` or ``pose`` not a :class:`Pose`.
    ValueError
        If the pose's bones differ from the bound skeleton's (bones edited after binding).
    """
    check_instance(binding, "binding", Binding)
    check_pose_matches(binding.bind_pose, pose)


def bind(
    mesh: Mesh,
    skeleton: Skeleton,
    bones_per_vertex: int = 4,
    exponent: float = 2.0,
    method: str = "distance",
    progress=None,
) -> Binding:
    """Bind a rest-pose mesh to a skeleton in its current pose (thesis section 3.2).

    Parameters
    ----------
    mesh : Mesh
        The mesh in the rest (bind) pose, n vertices; finite, no degenerate triangle.
    skeleton : Skeleton
        Its current rotations are the bind pose.
    bones_per_vertex : int
        1 to 4 influences per vertex (capped at the number of bones).
    exponent : float
        Falloff: weight ``∝ 1 / d**exponent`` (the thesis uses 2; also tried 1 and 0.5). Not
        used by ``"heat"``, whose falloff is that of the heat equation.
    method : str
        A key of :data:`skinlab.core.weights.WEIGHT_METHODS` (:data:`BIND_METHODS`).
        ``"distance"``: ``d`` is the straight-line distance to the bone's segment (the
        thesis's). ``"geodesic"``: ``d`` is measured along the body, straight from the bone to
        where it is visible and on along the surface
        (:func:`skinlab.core.weights.body_distances`). ``"heat"``: bone heat (Baran and
        Popović 2007, Blender's "With Automatic Weights";
        :func:`skinlab.core.weights.heat_weights`), the ``k`` largest kept and
        renormalized.
    progress : tqdm-like, optional
        For the methods that report progress (``"geodesic"`` and ``"heat"``): an object with
        ``reset(total=steps)``, called once before the work, and ``update(steps_done)``, called
        as it goes (a ``tqdm`` bar).

    Returns
    -------
    Binding
        ``bone_indices (n, k)``, ``weights (n, k)``; the bone-local copies
        ``local_positions (n, k, 3)`` and ``local_normals (n, k, 3)`` follow from them.

    Raises
    ------
    TypeError
        ``mesh`` or ``skeleton`` of the wrong type, ``bones_per_vertex`` not an integer,
        ``exponent`` not a number, ``method`` not a string.
    ImportError
        The method needs an optional library that is not installed (named, with its pip package).
    ValueError
        ``bones_per_vertex`` outside 1-4, ``exponent`` not positive, an unknown ``method``,
        a degenerate triangle (named; NaN positions are refused when the Mesh is made).

    Notes
    -----
    A vertex closer than ``1e-9`` times the mesh's bounding-box diagonal to a bone is on it and
    gets weight 1 there (never a division by zero). A bone that no vertex is bound to (one
    outside the mesh, or smaller than its neighbours) is not an error for any method: it gets
    weight 0 everywhere and moves nothing.
    """
    check_instance(mesh, "mesh", Mesh, hint="from skinlab.load_obj or skinlab.models")
    check_instance(skeleton, "skeleton", Skeleton)
    k = check_int(bones_per_vertex, "bones_per_vertex", 1, MAX_BONES_PER_VERTEX)
    exponent = check_real(exponent, "exponent", positive=True)
    method = check_choice(method, "method", WEIGHT_METHODS)
    chosen = WEIGHT_METHODS[method]
    chosen.check_available()
    positions = mesh.positions
    check_triangles_nondegenerate(positions, mesh.triangles, "mesh")
    pose = skeleton.forward_kinematics()
    lower, upper = mesh.bounds()
    given = BindInput(
        positions,
        mesh.triangles,
        pose.heads,
        pose.tails,
        point_segment_distance(positions, pose.heads, pose.tails),
        k,
        exponent,
        on_bone=1e-9 * max(float(np.linalg.norm(upper - lower)), 1e-300),
        progress=progress,
    )
    if progress is not None and chosen.steps is not None:
        progress.reset(total=chosen.steps(pose.n_bones))
    indices, weights = chosen.weights(given)
    return Binding(mesh, pose, indices, weights, indices.shape[1], exponent, method)
