"""A rig: a mesh, its skeleton, the binding between them and the animations that move it.

Every loader returns one (:func:`skinlab.load`): a glTF file fills every part, a BVH clip is a
rig without a mesh (a skeleton and one animation), an OBJ file one without a skeleton (a mesh
only), a skinlab skeleton or animation file one with that part only. The sample models build
them too.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from skinlab.core.animation import SkeletonAnimation
from skinlab.core.binding import Binding
from skinlab.core.mesh import Mesh
from skinlab.core.morph import MorphTargets
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import as_float_array, check_instance

__all__ = ["Rig"]


@dataclass(frozen=True, eq=False)
class Rig:
    """A skinned model, or the parts of one a file holds: what every loader returns.

    Attributes
    ----------
    mesh : Mesh or None
        The skinned mesh in its bind pose; for glTF the triangle primitives of every mesh node
        using the skin merged: the file's positions (times the stretch the inverse bind matrices
        leave on every joint alike, if they leave one); a file without skins: every mesh node at
        its world transform. ``None`` for a file without a mesh (BVH, a skeleton or animation file).
    skeleton : Skeleton or None
        The bones in their rest pose; for glTF one bone per joint, named by node name, in
        ``skin.joints`` order (parents first), with linear and pre-linear maps when an uneven
        static scale sits above a joint (see :mod:`skinlab.formats.gltf`). ``None`` for a file
        without bones (OBJ, an animation file).
    binding : Binding or None
        ``bone_indices``/``weights`` (up to 4 per vertex, renormalized, descending) and bone-local
        copies from the inverse bind matrices; ``None`` unless the file has both mesh and bones.
    animations : dict of str to SkeletonAnimation
        The file's animations by name (glTF: ``"animation<i>"`` for unnamed ones; BVH and
        animation files: the file's stem).
    inverse_bind_matrices : numpy.ndarray, shape (n_bones, 4, 4), or None
        A glTF skin's inverse bind matrices in bone order, for column vectors (identity when the
        file has none); ``None`` for the other formats.
    joint_nodes : tuple of int
        A glTF file's node index of each bone; empty for the other formats.
    morph_targets : MorphTargets or None
        The mesh's morph targets (glTF), with their default weights and the weights of each
        animation; applied before skinning with ``skin(..., morph_targets=rig.morph_targets)``.
        ``None`` when the mesh has none.
    part_ids : numpy.ndarray of int32, shape (n_vertices,), or None
        For a mesh merged from several glTF mesh nodes (a body, its eyes, its clothes): the part
        each vertex came from, an index into :attr:`part_names`. ``None`` for the other formats.
    part_names : tuple of str
        The name of each part (the mesh node's name); empty for the other formats.

    Notes
    -----
    Checked on construction: each part of its type or ``None``, the animations a dict of names
    to :class:`SkeletonAnimation`, the binding of the rig's mesh (as many vertices) and
    skeleton (the same bone names), the inverse bind matrices finite, one per bone;
    ``TypeError`` or ``ValueError`` names the part.

    For one release a rig without a mesh and with one animation (what :func:`skinlab.load_bvh`
    returns) also unpacks as the ``(skeleton, animation)`` pair ``load_bvh`` used to return, with
    a ``DeprecationWarning``; use :attr:`skeleton` and :attr:`animation` instead.
    """

    mesh: Mesh | None = None
    skeleton: Skeleton | None = None
    binding: Binding | None = None
    animations: dict = field(default_factory=dict)
    inverse_bind_matrices: np.ndarray | None = None
    joint_nodes: tuple = ()
    morph_targets: MorphTargets | None = None
    part_ids: np.ndarray | None = None
    part_names: tuple = ()

    def __post_init__(self):
        _check_parts(self)
        object.__setattr__(self, "joint_nodes", tuple(self.joint_nodes))

    def __repr__(self) -> str:
        return f"Rig({', '.join(_part_summary(self, part) for part in self.parts) or 'empty'})"

    @property
    def parts(self) -> tuple:
        """The names of the parts the rig has, of ``("mesh", "skeleton", "binding", "animations", "morph_targets")``.

        A saver refuses a rig with a part its format cannot hold (OBJ and BVH hold no morph targets).
        """
        present = tuple(part for part in ("mesh", "skeleton", "binding") if getattr(self, part) is not None)
        return (
            present
            + (("animations",) if self.animations else ())
            + (("morph_targets",) if self.morph_targets is not None else ())
        )

    @property
    def animation(self):
        """The rig's one animation (a BVH clip's motion).

        Raises
        ------
        ValueError
            The rig has no animation or several (the message names them; pick one from
            :attr:`animations`).
        """
        if len(self.animations) != 1:
            names = ", ".join(repr(name) for name in self.animations) or "none"
            raise ValueError(f"animation: the rig has {len(self.animations)} animations ({names}), not one")
        return next(iter(self.animations.values()))

    def __iter__(self):
        """Deprecated: ``skeleton, animation = rig``, the pair ``load_bvh`` returned before it returned a rig."""
        if self.mesh is not None or self.skeleton is None or len(self.animations) != 1:
            raise TypeError("a Rig unpacks only as a BVH clip's (skeleton, animation); use its attributes")
        warnings.warn(
            "unpacking a Rig as (skeleton, animation) is deprecated and goes in the next release; "
            "use rig.skeleton and rig.animation",
            DeprecationWarning,
            stacklevel=2,
        )
        return iter((self.skeleton, self.animation))


def _check_parts(rig: Rig) -> None:
    """Refuse a rig whose parts have the wrong types or do not fit together (the class's Notes)."""
    for part, kind in (("mesh", Mesh), ("skeleton", Skeleton), ("binding", Binding)):
        if getattr(rig, part) is not None:
            check_instance(getattr(rig, part), part, kind)
    check_instance(rig.animations, "animations", dict)
    for name, animation in rig.animations.items():
        check_instance(name, "animations' names", str)
        check_instance(animation, f"animations[{name!r}]", SkeletonAnimation)
    binding = rig.binding
    if binding is not None and rig.mesh is not None and binding.n_vertices != rig.mesh.n_vertices:
        raise ValueError(f"binding: binds {binding.n_vertices} vertices, the mesh has {rig.mesh.n_vertices}")
    if binding is not None and rig.skeleton is not None and binding.names != rig.skeleton.names:
        raise ValueError(
            f"binding: its bones {list(binding.names)[:4]}... ({binding.n_bones}) differ from the skeleton's "
            f"{list(rig.skeleton.names)[:4]}... ({rig.skeleton.n_bones})"
        )
    if rig.inverse_bind_matrices is not None:
        matrices = as_float_array(rig.inverse_bind_matrices, "inverse_bind_matrices", ndim=3)
        n = rig.skeleton.n_bones if rig.skeleton is not None else len(matrices)
        if matrices.shape != (n, 4, 4):
            raise ValueError(f"inverse_bind_matrices: expected shape ({n}, 4, 4) (one per bone), got {matrices.shape}")


def _part_summary(rig: Rig, part: str) -> str:
    """One part of a rig in a few words, for its repr."""
    if part == "mesh":
        return f"mesh of {rig.mesh.n_vertices} vertices"
    if part == "skeleton":
        return f"skeleton of {rig.skeleton.n_bones} bones"
    if part == "binding":
        return f"binding ({rig.binding.method})"
    return f"animations {', '.join(repr(name) for name in list(rig.animations)[:4])}" + (
        ", ..." if len(rig.animations) > 4 else ""
    )
