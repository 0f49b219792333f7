"""The 3D view's GPU skinning: a pythreejs ``SkinnedMesh`` moved by its bones, not by sent vertices.

three.js r97 skins a ``SkinnedMesh`` in its vertex shader, ``v' = B^-1 (sum_i w_i W_i J_i^-1) B v``
with the bind matrix ``B``, each bone's world matrix ``W_i`` and its inverse ``J_i^-1`` taken when the
skeleton is made. pythreejs cannot set those inverses (pythreejs#391), and computes them from the
bones as they stand in the browser, so skinlab binds at the identity: the bones hang under the mesh
at the scene's root with no transform of their own, and every inverse and the bind matrix are the
identity whenever the browser takes them. A bone's transform then *is* its palette matrix. The view
centres the model at the origin (OrbitControls orbit it), so the geometry holds the rest positions
``p - c`` and bone ``i`` gets ``T(-c) M_i T(c)``: rotation ``R_i``, position ``R_i c + t_i - c`` for
the rest-to-pose map ``M_i = [R_i | t_i]``.

A slider step sends one position and one quaternion per bone that moved, instead of every vertex.
Only rigid rest-to-pose maps decompose so (three.js's Bone has position, quaternion, scale), so a
rig with a linear part in its bind pose (an affine glTF rig) keeps the vertex path.
"""

from __future__ import annotations

import numpy as np
import pythreejs as p3

from skinlab.core import quaternion as quat
from skinlab.core.binding import Binding
from skinlab.core.skeleton import Pose

__all__ = ["skin_attributes", "bone_transforms", "skinned_mesh"]


def skin_attributes(binding: Binding) -> tuple[np.ndarray, np.ndarray]:
    """``skinIndex`` and ``skinWeight``, float32 (n, 4): four influences per vertex, padded with weight 0."""
    indices, weights, _, _ = binding.padded(4)
    return indices.astype(np.float32), weights.astype(np.float32)


def bone_transforms(binding: Binding, pose: Pose, centre) -> list[tuple[tuple, tuple]]:
    """Each bone's ``(position, quaternion xyzw)`` that moves the centred rest mesh into ``pose``.

    Parameters
    ----------
    binding : Binding
        Bound with a rigid bind pose.
    pose : Pose
        A rigid pose of its skeleton.
    centre : array_like, shape (3,)
        The model's centre ``c`` (the origin of the view).

    Returns
    -------
    list of (tuple of 3 float, tuple of 4 float)
        ``R c + t - c`` and ``R`` (three.js order) of each rest-to-pose map ``[R | t]``.
    """
    bind = binding.bind_pose
    rotations = quat.normalize(quat.multiply(pose.orientations, quat.conjugate(bind.orientations)))
    translations = pose.heads - quat.rotate(bind.heads, rotations)
    centre = np.asarray(centre, dtype=np.float64)
    positions = quat.rotate(np.broadcast_to(centre, translations.shape), rotations) + translations - centre
    return [
        (tuple(float(v) for v in p), tuple(float(v) for v in quat.to_xyzw(q))) for p, q in zip(positions, rotations)
    ]


def skinned_mesh(binding: Binding, centre, colors: np.ndarray):
    """A pythreejs SkinnedMesh of ``binding`` bound at the identity: its bones in the bind pose.

    The bones are made with no transform (the rest-to-pose map of the bind pose is the identity),
    so the inverses the browser computes when it makes the skeleton are the identity whenever it
    does; :func:`bone_transforms` of a pose then moves them.

    Returns
    -------
    mesh : pythreejs.SkinnedMesh
        At the scene's root; the geometry's ``position``/``normal`` are the centred rest mesh,
        ``skinIndex``/``skinWeight``/``color`` the binding's.
    bones : list of pythreejs.Bone
        Children of the mesh, in skeleton order.
    """
    index, weight = skin_attributes(binding)
    rest = (binding.mesh.positions - np.asarray(centre)).astype(np.float32)
    geometry = p3.BufferGeometry(
        index=p3.BufferAttribute(binding.mesh.triangles.astype(np.uint32).ravel(), normalized=False),
        attributes={
            "position": p3.BufferAttribute(rest, normalized=False),
            "normal": p3.BufferAttribute(binding.mesh.normals.astype(np.float32), normalized=False),
            "color": p3.BufferAttribute(colors, normalized=False),
            "skinIndex": p3.BufferAttribute(index, normalized=False),
            "skinWeight": p3.BufferAttribute(weight, normalized=False),
        },
    )
    bones = [p3.Bone(position=(0.0, 0.0, 0.0), quaternion=(0.0, 0.0, 0.0, 1.0)) for _ in range(binding.n_bones)]
    material = p3.MeshLambertMaterial(vertexColors="VertexColors", side="DoubleSide", skinning=True)
    mesh = p3.SkinnedMesh(geometry, material, skeleton=p3.Skeleton(bones=bones), children=bones)
    return mesh, bones
