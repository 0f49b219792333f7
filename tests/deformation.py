"""Rigs and independent measures shared by the deformation tests of core and render.

:func:`finite_difference_normals` finds the skinned surface's normal with each vertex's weights
held fixed: two rest tangents ``u1, u2`` (perpendicular to the rest normal) mapped by central
differences of the vertex's blended affine map span the skinned tangent plane, and their cross
product is its normal, computed without any matrix inverse or cofactor.
"""

from __future__ import annotations

import numpy as np

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core.skinning import blended_matrices


def scaled_rig():
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("upper", length=1.0, linear=np.diag([1.6, 0.7, 1.3]))
    skeleton.add_bone("lower", parent="upper", length=1.0, offset=(0.0, 1.0, 0.0))
    mesh, _ = models.tube(n_bones=2)
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=2)
    posed = skeleton.copy()
    posed.set_rotation("lower", quat.from_axis_angle((0.3, 0.2, 1.0), 1.1))
    return binding, posed.forward_kinematics()


def finite_difference_normals(binding, pose, h=1e-6):
    blended = blended_matrices(binding, pose)
    rest, normals = binding.mesh.positions, binding.mesh.normals
    helper = np.where(np.abs(normals[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    u1 = np.cross(normals, helper)
    u1 /= np.linalg.norm(u1, axis=1, keepdims=True)
    u2 = np.cross(normals, u1)

    def mapped(points):
        return np.einsum("nij,nj->ni", blended[:, :, :3], points) + blended[:, :, 3]

    d1 = (mapped(rest + h * u1) - mapped(rest - h * u1)) / (2 * h)
    d2 = (mapped(rest + h * u2) - mapped(rest - h * u2)) / (2 * h)
    fd = np.cross(d1, d2)  # u1 x u2 = n_rest, so the orientation is kept
    return fd / np.linalg.norm(fd, axis=1, keepdims=True)


def degrees_between(a, b):
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=1), -1.0, 1.0)))
