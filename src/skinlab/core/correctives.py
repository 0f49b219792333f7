"""Pose-space deformation (Lewis et al. 2000): corrective shapes keyed to joint rotations.

Where skinning goes wrong at a pose (the elbow flattens at 120 degrees, notebook 07), an artist
sculpts the mesh right at that pose. The *corrective* is the sculpted change carried back to the
rest mesh, so that skinning it reproduces the sculpt: for vertex ``v`` with the blended skinning
matrix ``[A_v | t_v]`` of that pose (:func:`skinlab.core.skinning.blended_matrices`)::

    skin(p + c) = A_v (p + c) + t_v = skin(p) + A_v c      so      c_v = A_v^-1 (target_v - skin(p)_v)

A few such example poses, each with its corrective ``c_k``, cover the joint's range. At any other
pose the correctives are blended by **radial basis functions** over pose space: the pose is
described by the rotations of a few *driver* joints relative to their parents (against the bind
pose), the distance between two poses is the root sum of squares of the drivers' rotation angles
between them, and the blend weights ``r_k(pose)`` interpolate the examples exactly::

    r(pose) = Phi^-1 phi(pose),   Phi_jk = phi(d(pose_j, pose_k)),   phi(d) = exp(-(d / width)^2)

so ``r_k`` is 1 at example ``k`` and 0 at the others. The bind pose is always an example with no
correction, so the correction fades to nothing towards the rest. The deformed mesh is
``skin(rest + sum_k r_k c_k)``, corrections applied before skinning (the glTF order of morph
targets and skins, which these are at run time).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.binding import Binding, check_pose
from skinlab.core.skeleton import Pose
from skinlab.core.skinning import blended_matrices
from skinlab.core.validation import as_float_array, check_instance, check_real

__all__ = ["PoseSpaceCorrectives", "sculpted_corrective", "pose_distance", "driver_rotations"]


def driver_rotations(pose: Pose, bind_pose: Pose, drivers: Sequence[int]) -> np.ndarray:
    """Each driver joint's rotation relative to its parent, against the bind pose, shape (d, 4) w-first.

    ``conj(r_bind) r`` with ``r = conj(o_parent) o`` from the world orientations ``o``; a root
    driver uses its world orientation. The identity at the bind pose.
    """

    def relative(p: Pose) -> np.ndarray:
        rows = []
        for j in drivers:
            parent = p.parents[j]
            own = p.orientations[j]
            rows.append(own if parent < 0 else quat.multiply(quat.conjugate(p.orientations[parent]), own))
        return np.array(rows)

    return quat.multiply(quat.conjugate(relative(bind_pose)), relative(pose))


def pose_distance(a, b) -> float:
    """The distance of two pose features (d, 4): root sum of squares of the rotation angles between them (radians)."""
    dots = np.clip(np.abs(np.sum(np.asarray(a) * np.asarray(b), axis=-1)), 0.0, 1.0)
    return float(np.sqrt(np.sum((2.0 * np.arccos(dots)) ** 2)))


def sculpted_corrective(binding: Binding, pose: Pose, target) -> np.ndarray:
    """The rest-space corrective that makes skinning ``binding`` in ``pose`` give ``target``.

    Parameters
    ----------
    binding : Binding
    pose : Pose
        The example pose (forward kinematics of the bound skeleton).
    target : array_like, shape (n, 3)
        The sculpted positions at that pose.

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        ``c_v = A_v^-1 (target_v - skin(p)_v)`` with the vertex's blended linear map ``A_v``
        (module documentation); linear blend skinning of ``rest + c`` in ``pose`` is ``target``.
    """
    check_pose(binding, pose)
    target = as_float_array(target, "target", last_dim=3, ndim=2)
    if target.shape != binding.mesh.positions.shape:
        raise ValueError(f"target: expected shape {binding.mesh.positions.shape}, got {target.shape}")
    blended = blended_matrices(binding, pose)
    skinned = np.einsum("nij,nj->ni", blended[:, :, :3], binding.mesh.positions) + blended[:, :, 3]
    return np.linalg.solve(blended[:, :, :3], (target - skinned)[:, :, None])[:, :, 0]


class PoseSpaceCorrectives:
    """Corrective shapes at example poses, blended over pose space by Gaussian radial basis functions.

    Parameters
    ----------
    binding : Binding
    drivers : sequence of str
        The joints whose rotations describe a pose (e.g. ``["forearm_l"]`` for the elbow).
    poses : sequence of Pose
        The example poses (forward kinematics of the bound skeleton), at least one.
    correctives : sequence of array_like, shape (n, 3)
        One rest-space corrective per example pose (e.g. from :func:`sculpted_corrective`).
    width : float, optional
        The Gaussian's width in radians; default the mean distance between the examples and the
        bind pose.

    Notes
    -----
    The bind pose joins the examples with a zero corrective (unless it is one of them). The
    interpolation matrix ``Phi`` is solved once; two examples at the same pose make it singular
    and raise ``ValueError``.
    """

    def __init__(self, binding: Binding, drivers: Sequence[str], poses: Sequence[Pose], correctives, width=None):
        check_instance(binding, "binding", Binding)
        unknown = [d for d in drivers if d not in binding.names]
        if not drivers or unknown:
            raise ValueError(f"drivers: expected bone names of the binding, got {list(drivers)}")
        if len(poses) == 0 or len(poses) != len(correctives):
            counts = f"{len(poses)} and {len(correctives)}"
            raise ValueError(f"poses, correctives: expected one corrective per pose (at least one), got {counts}")
        self.binding = binding
        self.drivers = tuple(binding.names.index(d) for d in drivers)
        shape = binding.mesh.positions.shape
        shapes = [as_float_array(c, "correctives", last_dim=3, ndim=2) for c in correctives]
        if any(c.shape != shape for c in shapes):
            raise ValueError(f"correctives: each must have the mesh's shape {shape}")
        for pose in poses:
            check_pose(binding, pose)
        features = [self.features(p) for p in poses]
        if not any(pose_distance(f, self.features(binding.bind_pose)) < 1e-9 for f in features):
            features.append(self.features(binding.bind_pose))
            shapes.append(np.zeros(shape))
        self.examples = np.array(features)
        self.correctives = np.array(shapes)
        distances = self._distances_to_examples
        table = np.array([distances(f) for f in self.examples])
        self.width = float(np.mean(table[table > 0])) if width is None else check_real(width, "width", positive=True)
        self._phi = np.exp(-((table / self.width) ** 2))
        if np.linalg.cond(self._phi) > 1e12:
            raise ValueError("poses: two example poses are (nearly) the same; the interpolation is singular")

    def _distances_to_examples(self, feature) -> np.ndarray:
        return np.array([pose_distance(feature, e) for e in self.examples])

    def features(self, pose: Pose) -> np.ndarray:
        """The pose's driver rotations (d, 4), as :func:`driver_rotations` against the bind pose."""
        return driver_rotations(pose, self.binding.bind_pose, self.drivers)

    def weights(self, pose: Pose) -> np.ndarray:
        """Each example's blend weight ``r_k`` at ``pose``, shape (k,): 1 at its own example, 0 at the others."""
        check_pose(self.binding, pose)
        phi = np.exp(-((self._distances_to_examples(self.features(pose)) / self.width) ** 2))
        return np.linalg.solve(self._phi, phi)

    def corrective(self, pose: Pose) -> np.ndarray:
        """The blended rest-space corrective at ``pose``, ``sum_k r_k c_k``, shape (n, 3)."""
        return np.einsum("k,knj->nj", self.weights(pose), self.correctives)

    def skin(self, pose: Pose) -> np.ndarray:
        """Skin the corrected rest mesh: ``skin(rest + corrective(pose))`` with linear blend skinning.

        Returns
        -------
        numpy.ndarray, shape (n, 3)
            The deformed positions.
        """
        blended = blended_matrices(self.binding, pose)
        corrected = self.binding.mesh.positions + self.corrective(pose)
        return np.einsum("nij,nj->ni", blended[:, :, :3], corrected) + blended[:, :, 3]
