"""The binding of one skin: the bind pose from the inverse bind matrices, and the mesh it binds.

A rigid skeleton: a vertex bound to joint ``j`` moves as ``G_j(pose) IBM_j v = F_j(pose) C_j v``
with ``C_j = A_j IBM_j`` (:mod:`._nodes`). Where ``C_j = Rot_j K`` (polar) leaves one stretch
``K`` for every joint (the identity when the file binds at its nodes' scale;
:func:`binds_at_one_scale`), the bind pose's joint frames are ``Rot_j``'s inverses, and the mesh
is ``K v``, so that both the bone-local copies and the palette's rest vertex give
``F_j(pose) C_j v``; where it does not, the loader builds the affine skeleton instead.

An affine skeleton: the bind pose's joint matrices are the inverses of the ``IBM_j`` themselves
(their polar factors as joint orientations and :attr:`~skinlab.Pose.linear`), so that the
palette is ``G_j(pose) IBM_j`` for any inverse bind matrices; the mesh is the file's. The
bone-local copies are of the bind pose's rigid part.
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core import _kernels as kernels
from skinlab.core import quaternion as quat
from skinlab.core._pose import kinematics_pose
from skinlab.core.binding import MAX_BONES_PER_VERTEX, Binding
from skinlab.core.mesh import Mesh
from skinlab.core.skeleton import Pose

from ._document import Document
from ._nodes import SCALE_TOLERANCE, Statics

__all__ = ["read_binding", "binds_at_one_scale", "combined_matrices"]

_BIND_SCALE_TOLERANCE = 1e-6
"""How far from the identity the stretch the inverse bind matrices leave may be before the mesh is scaled by it."""
_UNEVEN = 1e8
"""Largest ratio of the longest to the shortest axis of an affine skeleton's world matrices (any pose)."""
_REACH = 1e300
"""Largest bind-pose joint coordinate read: the bone-local copies ``rotate(p - B, q*)`` stay finite."""


def read_binding(file: Document, mesh, skeleton, frames, combined, statics: Statics, bone_indices, weights, where):
    """The :class:`~skinlab.Binding` of ``mesh`` to ``skeleton`` (module documentation), and the stretch.

    ``frames`` (n, 4) are the bones' frame rotations, ``combined`` (n, 4, 4) the matrices
    :func:`combined_matrices` made of the inverse bind matrices in bone order, ``bone_indices`` and
    ``weights`` (v, 4) each vertex's bones and weights; ``where`` names the skin. Returns
    ``(binding, stretch)``: if the file binds a rigid skeleton at a static scale, the binding's mesh
    is ``mesh`` scaled by ``stretch`` (3, 3), else ``stretch`` is ``None``.
    """
    stretch = None
    if statics.affine:
        _affine_reach(file, mesh, skeleton, combined, where)
        bind_pose = _affine_bind_pose(file, skeleton, frames, combined, where)
    else:
        bind_pose, stretch = _rigid_bind_pose(file, skeleton, frames, combined, where)
    if stretch is not None:
        try:
            mesh = Mesh(mesh.positions @ stretch.T, mesh.triangles, mesh.normals @ np.linalg.inv(stretch))
        except ValueError as exc:
            file.fail(f"{where}.inverseBindMatrices: the mesh at the scale they bind at: {exc}")
    return _bound(file, mesh, bind_pose, bone_indices, weights, where), stretch


def binds_at_one_scale(combined: np.ndarray) -> bool:
    """Whether a rigid skeleton's ``C_j = A_j IBM_j`` (``combined`` (n, 4, 4), :func:`combined_matrices`)
    leave one stretch ``K`` for every joint.

    They do not where the file binds joints at different scales, as when a joint (a leaf, say)
    has a non-uniform static scale its inverse bind matrix does not undo: the rigid skeleton
    cannot hold that, the affine one can (its bind pose is the inverse bind matrices' inverses).
    """
    linear = combined[:, :3, :3]
    if np.abs(np.swapaxes(linear, 1, 2) @ linear - np.eye(3)).max() <= 2 * _BIND_SCALE_TOLERANCE:
        return True
    _, stretch, sigma = kernels.polar(linear)
    return bool(np.abs(stretch - stretch[0]).max() <= SCALE_TOLERANCE * sigma[0].max())


def combined_matrices(file: Document, ibm: np.ndarray, statics: Statics, where: str) -> np.ndarray:
    """The matrices ``C_j = A_j IBM_j`` (n, 4, 4) of a rigid skeleton (``IBM_j`` of an affine
    one), checked finite, orientation-keeping and affine; made once for :func:`binds_at_one_scale`
    and :func:`read_binding` (twice, they were 20-40 us of the Fox's load)."""
    combined = ibm.copy()
    for b, a in enumerate([None] * len(ibm) if statics.affine else statics.linear):
        if a is not None:
            combined[b, :3] = a @ ibm[b, :3]
    if not np.isfinite(combined).all():
        b = int(np.argmax(~np.isfinite(combined).all(axis=(1, 2))))
        file.fail(f"{where}.inverseBindMatrices[{b}]: with its joint's scale the matrix overflows")
    determinants = np.linalg.det(combined[:, :3, :3])
    if not np.all(determinants > 1e-300):
        b = int(np.argmax(~(determinants > 1e-300)))
        file.fail(f"{where}.inverseBindMatrices[{b}]: the matrix is singular or mirrors space (determinant <= 0)")
    if np.abs(combined[:, 3] - [0.0, 0.0, 0.0, 1.0]).max() > 1e-6:
        b = int(np.argmax(np.abs(combined[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=1) > 1e-6))
        file.fail(f"{where}.inverseBindMatrices[{b}]: the last row must be (0, 0, 0, 1)")
    return combined


def _rigid_bind_pose(file: Document, skeleton, frames, combined, where: str):
    """The bind pose of a rigid skeleton and the one stretch (3, 3) the ``combined`` matrices bind
    at (``None``: unit scale; :func:`binds_at_one_scale` checked there is one)."""
    linear = combined[:, :3, :3]
    stretch = None
    if np.abs(np.swapaxes(linear, 1, 2) @ linear - np.eye(3)).max() <= 2 * _BIND_SCALE_TOLERANCE:
        # bound at unit scale, the common case: each matrix is a rotation to the file's rounding
        # (its stretch, the identity within the tolerance, is left out as in _scaled_bind)
        bind_rotation = np.swapaxes(linear, 1, 2)
        joint_rotations = kernels.from_matrix(bind_rotation)
    else:
        bind_rotation, joint_rotations, stretch = _scaled_bind(file, linear, where)
    heads = -(bind_rotation @ combined[:, :3, 3:])[:, :, 0]
    orientations = kernels.normalize(kernels.multiply(joint_rotations, frames))  # unit, finite
    tails = heads + kernels.rotate_y(orientations) * skeleton.lengths[:, None]  # along skeleton.BONE_DIRECTION, y
    return _bind_pose(file, skeleton, (heads, tails, orientations, joint_rotations, None), where), stretch


def _scaled_bind(file: Document, linear: np.ndarray, where: str):
    """The bind pose's rotations (n, 3, 3) and joint rotations (n, 4) of matrices ``linear``
    (n, 3, 3) that bind at one scale ``K`` (their polar stretch), and ``K`` (``None``: the identity)."""
    rotation, stretch, _ = kernels.polar(linear)
    bind_rotation = np.swapaxes(rotation, 1, 2)
    try:
        joint_rotations = quat.from_matrix(bind_rotation)
    except ValueError:  # the polar factor of a matrix too badly scaled for float64
        file.fail(f"{where}.inverseBindMatrices: with the joints' static scale they are out of float64's reach")
    k = stretch[0] if np.abs(stretch[0] - np.eye(3)).max() > _BIND_SCALE_TOLERANCE else None
    return bind_rotation, joint_rotations, k


def _affine_bind_pose(file: Document, skeleton, frames, ibm, where: str) -> Pose:
    """The bind pose of an affine skeleton: its joint matrices are the inverse bind matrices'
    inverses (``ibm`` (n, 4, 4), checked finite, affine and orientation-keeping)."""
    bind = np.linalg.inv(ibm)
    if not np.isfinite(bind).all():
        b = int(np.argmax(~np.isfinite(bind).all(axis=(1, 2))))
        file.fail(f"{where}.inverseBindMatrices[{b}]: its inverse overflows")
    rotation, stretch, _ = kernels.polar(bind[:, :3, :3])
    try:
        joint_rotations = quat.from_matrix(rotation)
    except ValueError:  # the polar factor of a matrix too badly scaled for float64
        file.fail(f"{where}.inverseBindMatrices: they are out of float64's reach")
    heads = bind[:, :3, 3]
    orientations = kernels.normalize(kernels.multiply(joint_rotations, frames))  # unit, finite
    along = kernels.rotate_y(frames) * skeleton.lengths[:, None]  # tails in the joint frames (y: BONE_DIRECTION)
    tails = heads + np.einsum("bij,bj->bi", bind[:, :3, :3], along)
    return _bind_pose(file, skeleton, (heads, tails, orientations, joint_rotations, stretch), where)


def _spread(a) -> tuple:
    """The spectral norm of a (3, 3) map (``None``: the identity) and its condition number."""
    if a is None:
        return 1.0, 1.0
    sigma = np.linalg.svd(a, compute_uv=False)
    return float(sigma[0]), float(sigma[0] / sigma[2])


def _affine_reach(file: Document, mesh: Mesh, skeleton, ibm, where: str) -> None:
    """Refuse an affine skeleton whose static maps could carry a skinned vertex past :data:`_REACH`.

    In any pose joint ``j``'s world linear part is a product of rotations and of its chain's
    static maps, so its norm is at most ``gain_j``, the product of those maps' spectral norms;
    its head is at most the parent's plus ``gain_parent |offset|``. A vertex ``v`` bound to it
    goes to ``G_j IBM_j v``, at most ``gain_j (|IBM_j| |v| + |t_j|) + |head_j|`` from the origin
    (``ibm`` (n, 4, 4), ``t_j`` its translation).
    """
    gain, head, uneven = [], [], []
    lengths, root = skeleton.lengths, float(np.abs(skeleton.root_position).max())
    for name, p in zip(skeleton.names, skeleton.parents):
        (pre, pre_uneven), (linear, linear_uneven) = _spread(skeleton.pre_linear(name)), _spread(skeleton.linear(name))
        offset = skeleton.offset(name)
        step = 0.0 if p < 0 else lengths[p] if offset is None else float(np.linalg.norm(offset))
        head.append(root if p < 0 else head[p] + gain[p] * step)
        gain.append((1.0 if p < 0 else gain[p]) * pre * linear)
        uneven.append((1.0 if p < 0 else uneven[p]) * pre_uneven * linear_uneven)
        if not uneven[-1] <= _UNEVEN:  # the polar factors of the world matrices would be rounding
            file.fail(
                f"{where}.joints: joint {name!r}'s static scale is too uneven for float64 (its axes "
                f"can differ {uneven[-1]:.3g} times, beyond {_UNEVEN:g})"
            )
    size = float(np.abs(mesh.positions).max()) * np.linalg.norm(ibm[:, :3, :3], 2, axis=(1, 2))
    with np.errstate(over="ignore", invalid="ignore"):
        reach = (np.array(gain) * (size + np.linalg.norm(ibm[:, :3, 3], axis=1)) + np.array(head)).max()
    if not reach < _REACH:
        file.fail(
            f"{where}.joints: the joints' static scale could carry the skinned mesh to {reach:.3g}, beyond {_REACH:g}"
        )


def _bind_pose(file: Document, skeleton, arrays: tuple, where: str) -> Pose:
    """The bind pose of ``arrays``, ``(heads, tails, orientations, joint orientations, linear)`` as
    :class:`~skinlab.Pose` holds them, computed here and held by nothing else (the orientations
    unit by construction), built without Pose's checks once those left are made here: heads and
    tails within :data:`_REACH`, the linear parts finite (Pose's own checks took 32 us of the Fox's
    load; they would refuse without naming the file)."""
    heads, tails, orientations, joints, linear = arrays
    for what, points in (("joints' bind positions", heads), ("bones' tails at their bind positions", tails)):
        reach = np.abs(points).max()
        if not reach < _REACH:
            file.fail(f"{where}.inverseBindMatrices: the {what} reach {reach:.3g}, beyond {_REACH:g}")
    if linear is not None and not np.isfinite(linear).all():
        file.fail(f"{where}.inverseBindMatrices: the stretch of their inverses overflows")
    return kinematics_pose(skeleton.names, skeleton.parents, heads, tails, orientations, joints, linear)


def _bound(file: Document, mesh: Mesh, bind_pose: Pose, bone_indices, weights, where: str) -> Binding:
    """The binding of ``mesh`` in ``bind_pose``; its bone-local copies (of the pose's rigid part)
    follow on first use. Joints and vertices within :data:`_REACH` keep them and every skinned
    position finite."""
    reach = np.abs(mesh.positions).max()
    if not reach < _REACH:
        file.fail(
            f"{where}.inverseBindMatrices: the mesh at the scale they bind at reaches {reach:.3g}, beyond {_REACH:g}"
        )
    # indices int32 in range (_mesh checks them against the skin's joints), weights float64, finite,
    # non-negative and renormalized (_mesh._four_largest): the binding need not check them again
    return Binding(mesh, bind_pose, bone_indices, weights, MAX_BONES_PER_VERTEX, math.nan, validate=False)
