"""A skinned model: a mesh, its skeleton, the binding between them and the animations that move it.

Every loader in :mod:`skinlab.formats` returns one; the sample models build them too.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from skinlab.core.binding import Binding
from skinlab.core.mesh import Mesh
from skinlab.core.skeleton import Skeleton

__all__ = ["Rig"]


@dataclass(frozen=True, eq=False)
class Rig:
    """A skinned model: what every loader returns.

    Attributes
    ----------
    mesh : Mesh
        The skinned mesh in its bind pose, all triangle primitives merged: the file's positions
        (times the stretch the inverse bind matrices leave on every joint alike, if they leave one).
    skeleton : Skeleton
        One bone per joint, named by node name, in ``skin.joints`` order (parents first), in the
        rest pose of the nodes' transforms; with linear and pre-linear maps when an uneven
        static scale sits above a joint (see the module documentation).
    binding : Binding
        ``bone_indices``/``weights`` (up to 4 per vertex, renormalized, descending) and bone-local
        copies from the inverse bind matrices.
    animations : dict of str to SkeletonAnimation
        The file's animations by name (``"animation<i>"`` for unnamed ones).
    inverse_bind_matrices : numpy.ndarray, shape (n_bones, 4, 4)
        The skin's inverse bind matrices in bone order, for column vectors (identity when the file
        has none).
    joint_nodes : tuple of int
        The node index of each bone.
    """

    mesh: Mesh
    skeleton: Skeleton
    binding: Binding
    animations: dict = field(default_factory=dict)
    inverse_bind_matrices: np.ndarray | None = None
    joint_nodes: tuple = ()
