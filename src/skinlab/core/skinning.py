"""Skinning on the CPU, the numpy twins of the shaders: linear blend (thesis section 3.4) and dual quaternion.

For each vertex with influences ``i`` (bone ``b_i``, weight ``w_i``, bone-local position
``p_i`` and normal ``n_i``) and the posed bones' heads ``t`` and orientations ``q``::

    p = Σ_i w_i (rotate(p_i, q_{b_i}) + t_{b_i})
    n = normalize(Σ_i w_i rotate(n_i, q_{b_i}))

:func:`skin_reference` is that formula written out. :func:`skin` computes the same numbers
fast: since ``rotate(p_i, q) + t`` is an affine map of the rest position, it first blends each
vertex's bone matrices (the bones' rest-to-pose affine maps, weighted), then applies the blended
3x4 matrix to the rest position and its rotation to the normal: one compiled pass over the
vertices where numba is installed (:mod:`skinlab.core._compiled`), else a sparse product of the
weights with the maps and numpy's passes over its result.
``skin(binding, pose, normals=False)`` returns the positions alone, without the normals' work
(what Blender's armature modifier computes: it deforms positions, normals come on demand).

The **matrix palette** is the same blend in the form every engine and file format uses (glTF's
``jointMatrix = global(joint) inverseBind``): one 4x4 matrix per bone,
``M_i = G_i(pose) G_i(bind)^-1`` (:func:`bone_palette`), blended per vertex and applied to the
rest vertex, ``p = (Σ_i w_i M_{b_i}) (p_rest, 1)``. The thesis's bone-local copy
``p_i = rotate(p_rest - B_i, conj(q_i))`` is exactly ``G_i(bind)^-1 (p_rest, 1)``, so
:func:`skin_palette` equals :func:`skin_reference` to rounding.

Dual quaternion skinning (Kavan et al. 2007, the formulas in :mod:`skinlab.core.dual_quaternion`)
likewise has :func:`skin_dqs_reference`, the algebra's functions composed, and :func:`skin_dqs`,
the same numbers with the blended rotation applied as one 3x3 matrix per vertex.

A pose with a linear part (:attr:`Pose.linear`: a glTF rig with an uneven static scale above a
joint) has affine joint matrices. ``"palette"`` and ``"lbs"`` blend those, exactly the
specification's ``Σ_i w_i G_i(pose) G_i(bind)^-1``. Normals move by the **inverse transpose** of
the blend's 3x3 part ``A`` (:func:`normal_matrices`) in ``"palette"`` always and in ``"lbs"`` for
such a pose: ``A`` itself would tilt them under an uneven scale. For rigid poses ``"lbs"`` keeps
the thesis's blend of rotated normals, ``A n``; the two differ where the bones' rotations differ
(at a 90 degree bend by a few degrees), and neither follows the weights' own change along the
surface. The bone-local copies
(:func:`skin_reference`) and dual quaternions (``"dqs"``) hold rigid motions only: they raise
``ValueError`` for such a pose (:func:`require_rigid`).

Morph targets (:mod:`skinlab.core.morph`) move the rest mesh before any of these:
``skin(binding, pose, morph_targets=..., morph_weights=...)`` skins the morphed mesh, glTF's order.

:data:`METHODS` is the one table of methods: ``skin(binding, pose, method=name)`` calls the
:class:`SkinningMethod` of that name, so a new method is one function and one entry.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core import quaternion as quat
from skinlab.core._compiled import blend_kernel
from skinlab.core.binding import Binding, check_pose, check_pose_matches
from skinlab.core.dual_quaternion import (
    blend_dual_quaternions,
    bone_dual_quaternions,
    dual_quaternion_apply,
)
from skinlab.core.morph import MorphTargets
from skinlab.core.skeleton import Pose
from skinlab.core.validation import as_float_array, check_choice, check_instance

__all__ = [
    "skin",
    "skin_lbs",
    "skin_reference",
    "skin_dqs",
    "skin_dqs_reference",
    "skin_palette",
    "skin_palette_reference",
    "bone_palette",
    "blended_matrices",
    "normal_matrices",
    "require_rigid",
    "METHODS",
    "SKINNING_METHODS",
    "SkinningMethod",
]


def require_rigid(method: str, bind_pose: Pose, pose: Pose, instead: str = '"palette" or "lbs"') -> None:
    """Refuse a skinning method that holds rigid bone motions only for a pose with a linear part.

    Parameters
    ----------
    method : str
        The refusing method, named in the message.
    bind_pose, pose : Pose
        The binding's bind pose and the wanted pose; either with a :attr:`Pose.linear` is refused.
    instead : str
        The methods the message suggests.

    Raises
    ------
    ValueError
        If ``bind_pose`` or ``pose`` is not rigid.
    """
    for name, candidate in (("pose", pose), ("binding.bind_pose", bind_pose)):
        if not candidate.rigid:
            raise ValueError(
                f"{name}: has a non-rigid linear part (Pose.linear, the shear of an uneven static scale above "
                f"a joint), which {method} cannot represent; use method={instead}"
            )


def skin_reference(binding: Binding, pose: Pose, normals: bool = True):
    """Linear blend skinning written plainly, one influence at a time (what the notebooks show).

    Arguments and returns as every method's (:attr:`SkinningMethod.skin`, :func:`skin`).

    Raises
    ------
    ValueError
        If the pose or the bind pose has a linear part (bone-local copies hold rigid motions).
    """
    check_pose(binding, pose)
    require_rigid('skin_reference (bone-local copies, method="lbs" of the thesis)', binding.bind_pose, pose)
    positions = np.zeros((binding.n_vertices, 3))
    blended_normals = np.zeros((binding.n_vertices, 3))
    for i in range(binding.bones_per_vertex):
        bone = binding.bone_indices[:, i]
        q = pose.orientations[bone]
        t = pose.heads[bone]
        w = binding.weights[:, i, None]
        positions += w * (quat.rotate(binding.local_positions[:, i], q) + t)
        if normals:
            blended_normals += w * quat.rotate(binding.local_normals[:, i], q)
    return (positions, kernels.unit_rows(blended_normals)) if normals else positions


def _rest_to_pose(binding: Binding, pose: Pose) -> np.ndarray:
    """Each bone's rest-to-pose affine map ``[R | t]``, shape (b, 3, 4) (for column vectors).

    ``R = R_pose R_bind^T`` (the matrix of ``q_pose conj(q_bind)``; ``R_bind^T`` is kept by the
    binding, :attr:`Binding.bind_rotations_inverse`) and
    ``t = head_pose - R head_bind``, so that
    ``R p + t == rotate(rotate(p - head_bind, conj(q_bind)), q_pose) + head_pose``. With a linear
    part in either pose ``R`` is the joint matrices' ``L_pose L_bind^-1`` (:meth:`Pose.joint_matrices`):
    the map is then the palette's 3x4 part.
    """
    bind_pose = binding.bind_pose
    affine = np.empty((pose.n_bones, 3, 4))
    rotation = affine[:, :, :3]
    if pose.rigid and bind_pose.rigid:  # the pose's orientations are unit float (n, 4) arrays: no checks
        np.matmul(kernels.to_matrix(pose.orientations), binding.bind_rotations_inverse, out=rotation)
    else:
        rotation[:] = pose.joint_matrices()[:, :3, :3] @ np.linalg.inv(bind_pose.joint_matrices()[:, :3, :3])
    np.subtract(pose.heads, np.einsum("bij,bj->bi", rotation, bind_pose.heads), out=affine[:, :, 3])
    return affine


def _blend_affine(binding: Binding, affine: np.ndarray, normals: bool, inverse_transpose: bool = False):
    """Linear blend skinning with every bone's affine map ``affine (b, 3, 4)``: the maps blended per
    vertex, ``[A | t] = Σ_i w_i [R_i | t_i]``, applied to the rest positions and, with ``normals``,
    to the rest normals: by the blend's 3x3 part ``A``, or with ``inverse_transpose`` by its
    cofactor matrix ``det(A) A^-T`` (then normalized; see :func:`normal_matrices`). Returns the
    positions, or ``(positions, normals)``.

    Compiled where numba is installed (:mod:`skinlab.core._compiled`: one pass over the vertices);
    else a sparse product with :attr:`Binding.weight_blocks` and numpy's passes over its result."""
    kernel = blend_kernel()
    if kernel is None:
        return _blend_affine_numpy(binding, affine, normals, inverse_transpose)
    positions = np.empty((binding.n_vertices, 3))
    moved_normals = np.empty((binding.n_vertices, 3)) if normals else positions
    mode = (2 if inverse_transpose else 1) if normals else 0
    mesh = binding.mesh
    kernel(affine, binding.bone_indices, binding.weights, mesh.positions, mesh.normals, mode, positions, moved_normals)
    return (positions, moved_normals) if normals else positions


def _blend_affine_numpy(binding: Binding, affine: np.ndarray, normals: bool, inverse_transpose: bool):
    """:func:`_blend_affine` in numpy: the blend a sparse product, then one einsum for the positions."""
    bones = affine.reshape(-1, 12)
    rest_positions = binding.homogeneous_positions
    rest_normals = binding.mesh.normals
    positions = np.empty((binding.n_vertices, 3))
    moved_normals = np.empty_like(rest_normals) if normals else None
    for start, stop, weights in binding.weight_blocks:
        blended = (weights @ bones).reshape(-1, 3, 4)
        np.einsum("nij,nj->ni", blended, rest_positions[start:stop], out=positions[start:stop])  # [A | t] (p, 1)
        if normals:
            linear = blended[:, :, :3]
            moving = normal_matrices(linear) if inverse_transpose else linear
            moved_normals[start:stop] = np.einsum("nij,nj->ni", moving, rest_normals[start:stop])
    return (positions, kernels.unit_rows(moved_normals)) if normals else positions


def normal_matrices(linear) -> np.ndarray:
    """The matrices that move normals under the linear maps ``linear``: ``sign(det A) det(A) A^-T``.

    A surface mapped by ``x -> A x`` has its normals mapped by the inverse transpose ``A^-T``
    (tangents ``u`` move to ``A u``, and ``(A^-T n) . (A u) = n . u = 0``). Up to a positive
    factor that is the cofactor matrix, whose rows are cross products of ``A``'s rows, which needs
    no inverse and stays finite where ``A`` is singular; the sign of the determinant keeps normals
    pointing outwards under a reflection.

    Parameters
    ----------
    linear : array_like, shape (..., 3, 3)
        For column vectors.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        Not normalized: normalize the moved normals.
    """
    a = np.asarray(linear, dtype=np.float64)
    rows = [kernels.cross(a[..., 1, :], a[..., 2, :]), kernels.cross(a[..., 2, :], a[..., 0, :])]
    rows.append(kernels.cross(a[..., 0, :], a[..., 1, :]))
    cofactor = np.stack(rows, axis=-2)
    determinant = np.sum(a[..., 0, :] * rows[0], axis=-1)
    return np.where(determinant[..., None, None] < 0, -cofactor, cofactor)


def blended_matrices(binding: Binding, pose: Pose) -> np.ndarray:
    """Each vertex's blended skinning matrix ``[A_v | t_v] = sum_i w_i M_{b_i}`` (3x4 parts of the palette).

    Parameters
    ----------
    binding : Binding
    pose : Pose
        Forward kinematics of the bound skeleton.

    Returns
    -------
    numpy.ndarray, shape (n, 3, 4)
        For column vectors: linear blend skinning moves the rest vertex ``p`` to ``A_v p + t_v``.
    """
    check_pose(binding, pose)
    bones = _rest_to_pose(binding, pose).reshape(-1, 12)
    return np.concatenate([(weights @ bones).reshape(-1, 3, 4) for _, _, weights in binding.weight_blocks])


def skin(
    binding: Binding,
    pose: Pose,
    method: str = "lbs",
    *,
    normals: bool = True,
    morph_targets: MorphTargets | None = None,
    morph_weights=None,
):
    """Deform the bound mesh into ``pose``, after its morph targets if given (glTF's order).

    Parameters
    ----------
    binding : Binding
        From :func:`skinlab.bind`.
    pose : Pose
        Forward kinematics of the bound skeleton (same bones, any rotations).
    method : str
        A name in :data:`METHODS`: ``"lbs"``, linear blend skinning as the thesis's shader
        (:func:`skin_lbs`); ``"dqs"``, dual quaternion skinning (Kavan et al. 2007,
        :func:`skin_dqs`), which keeps volume at twisted and bent joints; ``"palette"``, linear
        blend skinning in the matrix palette form (:func:`skin_palette`), the same result as
        ``"lbs"``. For a pose with a linear part (:attr:`Pose.linear`) ``"lbs"`` and
        ``"palette"`` blend the affine joint matrices and ``"dqs"`` raises ``ValueError``.
    normals : bool
        ``True`` (the default): also the deformed normals. ``False``: the positions alone, and
        none of the normals' work (about 40 % of ``"lbs"``'s time).
    morph_targets : MorphTargets, optional
        The bound mesh's morph targets (:attr:`skinlab.Rig.morph_targets`): the rest mesh is moved
        by them (:meth:`MorphTargets.apply`) before it is skinned.
    morph_weights : array_like, shape (T,), optional
        The targets' weights (:meth:`MorphTargets.weights` samples an animation's); default
        the targets' :attr:`~MorphTargets.default_weights`.

    Returns
    -------
    positions : numpy.ndarray, shape (n, 3)
        Alone (not in a tuple) when ``normals`` is ``False``.
    normals : numpy.ndarray, shape (n, 3)
        Unit length; only when ``normals`` is ``True``.

    Raises
    ------
    ValueError
        If ``method`` is not in :data:`METHODS`, or ``pose`` is not of the bound skeleton.
    TypeError
        If ``normals`` is not a bool.

    Examples
    --------
    >>> positions, normals = skin(binding, pose)  # doctest: +SKIP
    >>> positions = skin(binding, pose, normals=False)  # doctest: +SKIP
    """
    check_choice(method, "method", tuple(METHODS))
    if not isinstance(normals, (bool, np.bool_)):
        raise TypeError(f"normals: expected True or False, got {type(normals).__name__}")
    if morph_targets is not None:
        binding = _morphed(binding, morph_targets, morph_weights)
    elif morph_weights is not None:
        raise ValueError("morph_weights: given without morph_targets")
    return METHODS[method].skin(binding, pose, normals=normals)


def _morphed(binding: Binding, targets: MorphTargets, weights) -> Binding:
    """``binding`` with its rest mesh moved by the morph ``targets`` at ``weights`` (the same weights)."""
    check_instance(binding, "binding", Binding)
    check_instance(targets, "morph_targets", MorphTargets)
    weights = targets.default_weights if weights is None else as_float_array(weights, "morph_weights", ndim=1)
    if weights.shape != (targets.n_targets,):
        raise ValueError(f"morph_weights: expected shape ({targets.n_targets},), one per target, got {weights.shape}")
    if not weights.any():
        return binding
    morphed = dataclasses.replace(binding, mesh=targets.apply(binding.mesh, weights))
    # the same bones and weights: the sparse weight blocks (cached on first use) are shared, not rebuilt
    vars(morphed)["weight_blocks"] = binding.weight_blocks
    return morphed


def skin_lbs(binding: Binding, pose: Pose, normals: bool = True):
    """Linear blend skinning, fast: the bones' rest-to-pose maps blended per vertex.

    Arguments and returns as every method's (:attr:`SkinningMethod.skin`, :func:`skin`); a pose's linear
    part (:attr:`Pose.linear`) is blended as the affine joint matrices.

    Notes
    -----
    Equal to :func:`skin_reference` (to rounding) and far faster: each vertex's blend of bone
    matrices is summed and applied in one compiled pass over the vertices
    (:mod:`skinlab.core._compiled`), or, without numba, by a sparse product with
    :attr:`Binding.weight_blocks` (built on the first call and kept by the immutable binding)
    and numpy's passes over its result, about a third as fast at 12,000 vertices.
    """
    check_pose(binding, pose)
    rigid = pose.rigid and binding.bind_pose.rigid
    return _blend_affine(binding, _rest_to_pose(binding, pose), normals, inverse_transpose=not rigid)


def bone_palette(bind_pose: Pose, pose: Pose) -> np.ndarray:
    """The matrix palette: every bone's bind-to-pose 4x4 matrix ``M_i = G_i(pose) G_i(bind)^-1``.

    The matrix form of :func:`~skinlab.core.dual_quaternion.bone_dual_quaternions`, with its
    arguments: ``bind_pose``, the pose the mesh was bound in, and ``pose``, the same bones posed.

    Returns
    -------
    numpy.ndarray, shape (b, 4, 4)
        For column vectors; ``G_i`` is bone ``i``'s joint frame in world space
        (:meth:`Pose.joint_matrices`), so ``G_i(bind)^-1`` is glTF's inverse bind matrix and
        ``M_i`` its joint matrix.
    """
    check_pose_matches(bind_pose, pose)
    return pose.joint_matrices() @ np.linalg.inv(bind_pose.joint_matrices())


def skin_palette(binding: Binding, pose: Pose, normals: bool = True):
    """Linear blend skinning with a matrix palette: ``p = (Σ_i w_i M_{b_i}) (p_rest, 1)``.

    Arguments and returns as every method's (:attr:`SkinningMethod.skin`, :func:`skin`); the normals are
    ``normalize(A^-T n_rest)`` with ``A = Σ_i w_i R_{b_i}``, ``R`` the palette's 3x3 part
    (:func:`normal_matrices`: right under scaled joints too).

    Notes
    -----
    One rest position per vertex instead of four bone-local copies; equal to
    :func:`skin_reference` to 1e-12. The per-vertex sum of palette matrices is computed as
    :func:`skin_lbs` computes its blend, with the palette's 3x4 parts.
    """
    check_pose(binding, pose)
    return _blend_affine(binding, bone_palette(binding.bind_pose, pose)[:, :3, :], normals, inverse_transpose=True)


def skin_palette_reference(binding: Binding, pose: Pose, normals: bool = True):
    """:func:`skin_palette` written plainly: one vertex at a time, ``M = Σ_i w_i M_i``, normals by ``inv(M)^T``.

    Same arguments and returns as :func:`skin_palette`; slow (a Python loop over vertices), for the tests.
    """
    check_pose(binding, pose)
    palette = bone_palette(binding.bind_pose, pose)
    positions = np.empty((binding.n_vertices, 3))
    moved = np.empty((binding.n_vertices, 3))
    for v in range(binding.n_vertices):
        matrix = sum(w * palette[b] for b, w in zip(binding.bone_indices[v], binding.weights[v]))
        positions[v] = (matrix @ np.append(binding.mesh.positions[v], 1.0))[:3]
        normal = np.linalg.inv(matrix[:3, :3]).T @ binding.mesh.normals[v]
        moved[v] = normal / np.linalg.norm(normal)
    return (positions, moved) if normals else positions


def skin_dqs_reference(binding: Binding, pose: Pose, normals: bool = True):
    """Dual quaternion skinning written plainly: the dual quaternion functions composed.

    Each bone's rest-to-pose motion (:func:`~skinlab.core.dual_quaternion.bone_dual_quaternions`),
    blended per vertex with the hemisphere check and normalized
    (:func:`~skinlab.core.dual_quaternion.blend_dual_quaternions`), applied to the rest position
    (:func:`~skinlab.core.dual_quaternion.dual_quaternion_apply`); the normal is rotated by the
    blend's real part.

    Arguments and returns as every method's (:attr:`SkinningMethod.skin`, :func:`skin`).

    Raises
    ------
    ValueError
        If the pose or the bind pose has a linear part (dual quaternions are rigid motions).
    """
    check_pose(binding, pose)
    require_rigid('skin_dqs_reference (method="dqs")', binding.bind_pose, pose)
    bones = bone_dual_quaternions(binding.bind_pose, pose)
    blended = blend_dual_quaternions(bones, binding.bone_indices, binding.weights)
    positions = dual_quaternion_apply(blended, binding.mesh.positions)
    if not normals:
        return positions
    return positions, kernels.unit_rows(quat.rotate(binding.mesh.normals, blended[:, :4]))


def skin_dqs(binding: Binding, pose: Pose, normals: bool = True):
    """Deform the bound mesh into ``pose`` with dual quaternion skinning.

    Arguments and returns as every method's (:attr:`SkinningMethod.skin`, :func:`skin`); the normals are
    rotated by the blended rotation only.

    Notes
    -----
    Equal to :func:`skin_dqs_reference` (to rounding), without re-validating the intermediate
    arrays: the blend's real part becomes one rotation matrix per vertex
    (:func:`skinlab.core.quaternion.to_matrix`'s formula), applied to position and normal.
    Equal to linear blend skinning wherever a vertex has a single bone; rigid motion of the
    whole skeleton moves the mesh rigidly; a 180 degree twist does not collapse the limb (it
    bulges slightly at strongly bent joints instead).

    Raises
    ------
    ValueError
        If the pose or the bind pose has a linear part (dual quaternions are rigid motions).
    """
    check_pose(binding, pose)
    require_rigid('method="dqs"', binding.bind_pose, pose)
    bones = bone_dual_quaternions(binding.bind_pose, pose)
    blended = kernels.blend_dual(bones, binding.bone_indices, binding.weights)
    blended /= np.sqrt(np.einsum("ij,ij->i", blended[:, :4], blended[:, :4]))[:, None]
    rotation = kernels.to_matrix(blended[:, :4])
    positions = np.einsum("nij,nj->ni", rotation, binding.mesh.positions) + kernels.dual_translation(blended)
    if not normals:
        return positions
    return positions, kernels.unit_rows(np.einsum("nij,nj->ni", rotation, binding.mesh.normals))


@dataclass(frozen=True)
class SkinningMethod:
    """One CPU skinning method: ``skin(binding, pose, method=name)`` calls :attr:`skin`.

    Attributes
    ----------
    name : str
        The ``method=`` name; a GPU method of the same name
        (:data:`skinlab.render.methods.GPU_METHODS`) is its shader twin.
    skin : callable
        ``skin(binding, pose, normals=True) -> (positions (n, 3), normals (n, 3))``, checking its
        arguments: ``pose`` is forward kinematics of the bound skeleton, the normals are of unit
        length; with ``normals=False`` it returns the positions alone, skipping the normals' work.
    reference : callable
        The same numbers written plainly, ``reference(binding, pose, normals=True)`` as :attr:`skin`,
        for rigid poses (what the tests compare :attr:`skin` with).
    rigid_only : bool
        Rigid bone motions only: a pose or bind pose with a linear part (:attr:`Pose.linear`)
        raises ``ValueError``.
    """

    name: str
    skin: Callable
    reference: Callable
    rigid_only: bool


METHODS: dict[str, SkinningMethod] = {
    method.name: method
    for method in (
        SkinningMethod("lbs", skin_lbs, skin_reference, rigid_only=False),
        SkinningMethod("dqs", skin_dqs, skin_dqs_reference, rigid_only=True),
        SkinningMethod("palette", skin_palette, skin_palette_reference, rigid_only=False),
    )
}
"""Every CPU skinning method by name, in the order :data:`SKINNING_METHODS` lists them. A new
method is one entry (or ``METHODS[m.name] = m`` at run time)."""

SKINNING_METHODS = tuple(METHODS)
"""The names of the built-in skinning methods, ``("lbs", "dqs", "palette")``: the keys of
:data:`METHODS` when skinlab is imported (``skin`` accepts every current key)."""
