"""glTF 2.0 skinned models: ``.gltf`` (embedded or external buffers) and ``.glb``.

:func:`load_gltf` turns one skin of a file into a :class:`Rig`: the skinned mesh (every mesh
node using the skin merged, each a part: :attr:`Rig.part_ids`, :attr:`Rig.part_names`), a
:class:`~skinlab.Skeleton` with one bone per joint (in ``skin.joints`` order, parents first), a
:class:`~skinlab.Binding` from ``JOINTS_n``/``WEIGHTS_n`` and the inverse bind matrices, the
file's animations as :class:`~skinlab.SkeletonAnimation` objects and the mesh's morph targets as
:class:`~skinlab.MorphTargets` (with their ``weights`` channels). A file without skins is a static
mesh: a rig with the mesh, its parts and morph targets only. A file that requires an extension
skinlab does not read is refused naming it (:mod:`._extensions`); Draco-compressed primitives are
decoded with the optional DracoPy (:mod:`._draco`).

The conversions at this edge (glTF is right-handed, Y up, metres, like skinlab):

* Quaternions are ``(x, y, z, w)`` in the file and w-first ``(w, x, y, z)`` here; matrices are
  column-major in the file.
* A joint's node rotation is the bone's rotation, its translation the bone's offset (the head in
  the parent joint's frame); non-joint nodes between two joints are folded into the child, the
  transforms of the nodes above the root joint into the root. The skinned mesh node's own
  transform is ignored, as the specification says.
* Static scale, uniform or not, on joints and on any node above them is honoured. Where no
  uneven scale sits above a joint, the skeleton is rigid: each joint's world matrix in the file
  is written as a rigid joint frame (the skeleton's) times a static linear map; that map goes
  into the children's offsets and the bone-local copies, and a stretch the inverse bind matrices
  leave on every joint alike (an armature scaled 0.01 with unscaled inverse binds) into the
  mesh, so that ``"lbs"`` and ``"palette"`` give the specification's positions (``"dqs"`` blends
  the same joints and bone-local copies its own way). An uneven scale above a joint shears that
  joint's frame as it turns, which rigid joints cannot follow; a file with one gives an
  **affine** skeleton instead: every bone keeps its node's scale as its linear map and the
  stretch of the non-joint nodes above it as its pre-linear map
  (:meth:`~skinlab.Skeleton.linear`, :meth:`~skinlab.Skeleton.pre_linear`), forward kinematics
  gives the file's world matrices (:meth:`~skinlab.Pose.joint_matrices`, with
  :attr:`~skinlab.Pose.linear`) in every pose, the bind pose's joint matrices are the inverse
  bind matrices' inverses and the mesh is the file's; ``"lbs"`` and ``"palette"`` then give the
  specification's positions in every pose, while ``"dqs"``, :func:`~skinlab.skin_reference`,
  the GPU's quaternion shaders and :func:`save_gltf` refuse it naming the method. Inverse bind
  matrices that bind the joints of a rigid skeleton at different scales (a leaf joint's
  non-uniform static scale they do not undo) give the affine skeleton too. Animated scale
  is refused naming the node and the channel; so is a static scale float64 cannot skin
  through: world axes that could differ more than 1e8 times, or a skinned vertex that could
  reach 1e300 in some pose (a bound from the chain's scales, ``skins[i].joints``).
* Each joint's bone, drawn from its head, points towards its children (their mean) or, for a
  leaf, on in its parent's direction at half the parent's length; a frame rotation turns the
  joint's frame so that the bone points along ``(0, 1, 0)``.
* The binding's bind pose is the inverse of the inverse bind matrices (the identity when the
  skin has none; with static scale in a rigid skeleton, the rigid part of the inverse of the
  joint's static linear map times its inverse bind matrix); a vertex's bone-local copy is that
  product applied to the rest vertex (in an affine skeleton, the bind pose's rigid part applied
  to it). Weights are renormalized; more than four influences keep the four largest.
* Morph targets: a part's offsets are zero on the other parts' vertices; their default weights
  are ``node.weights``, else ``mesh.weights``, else zeros; names ``mesh.extras.targetNames``. At a
  static scale the mesh is bound at, the offsets are scaled with it. ``weights`` channels become
  :class:`~skinlab.WeightTrack` objects under the animation's name.
* Each animation keeps the file's timing: every joint's rotation and translation channel
  becomes a :class:`~skinlab.core.tracks.Track` with the channel's own key times, values and
  interpolation (STEP as ``"step"``, LINEAR as ``"slerp"`` for rotations and ``"linear"`` for
  translations, CUBICSPLINE as ``"cubic"`` with its in- and out-tangents), so sampling at any
  time gives what the specification's sampler gives; each track is clamped before its first
  key and after its last. A joint without a rotation channel keeps its rest rotation.

Bad files raise ``ValueError`` naming the place in the file (``accessors[3].count``,
``skins[0].joints[7]``).

:func:`save_gltf` writes the other way: one node per bone (its joint frame: the bone's rotation
and :meth:`~skinlab.Skeleton.translation`), the skin's inverse bind matrices from the binding's
bind pose, the mesh with ``JOINTS_0``/``WEIGHTS_0``, and each animation's tracks as samplers
with their own key times (one input accessor per distinct times): LINEAR, STEP for ``"step"``,
CUBICSPLINE with the tangents for ``"cubic"``; a looping animation's ``loop_gap`` becomes keys
that close the cycle (each track held to the last key time, then back to its first value). What
it writes passes the Khronos validator without errors or warnings. It writes rigid rigs only: a
skeleton with (pre-)linear maps is refused with a ``ValueError`` (a node's TRS cannot hold a
general linear map).

The package, one module per concern (read top to bottom in :func:`load_gltf`'s order):
:mod:`._document` the file (JSON, buffers, views, accessors and key times behind one
``get(kind, index)`` cache), :mod:`._extensions` the check of ``extensionsRequired``,
:mod:`._nodes` the node tree and the skeleton (joint order, names, folded static scale, bone
frames), :mod:`._mesh` the mesh nodes' primitives merged with their weights, parts and morph
targets (:mod:`._draco` for compressed ones),
:mod:`._binding` the bind pose from the inverse bind matrices, :mod:`._animation` the channels
as tracks, and :mod:`._writer` :func:`save_gltf`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from skinlab.core.morph import MorphTargets
from skinlab.core.rig import Rig

from ._animation import read_animations, read_weight_animations
from ._binding import binds_at_one_scale, combined_matrices, read_binding
from ._document import GLB_MAGIC, Document
from ._extensions import check_required
from ._mesh import read_mesh, read_static_mesh
from ._nodes import Nodes, read_skeleton
from ._writer import save_gltf

__all__ = ["Rig", "load_gltf", "save_gltf", "GLB_MAGIC", "LOADERS", "SAVERS"]


def load_gltf(path, skin: int = 0) -> Rig:
    """Read one skin of a glTF 2.0 file (``.gltf`` or ``.glb``) with its mesh and animations.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.gltf`` (buffers embedded as base64 data URIs or in files beside it) or ``.glb``.
    skin : int
        Which of the file's skins (``skins[skin]``); its joints become the bones. A file without
        skins loads as a static mesh (every mesh node at its world transform, no skeleton).

    Returns
    -------
    Rig
        ``mesh`` (every mesh node using the skin merged; ``part_ids``/``part_names`` tell them
        apart), ``skeleton``, ``binding``, ``animations`` (name -> SkeletonAnimation),
        ``inverse_bind_matrices``, ``joint_nodes`` and ``morph_targets``; see the module
        documentation for how the file's transforms become skinlab's. Without skins, ``mesh``,
        ``part_ids``, ``part_names`` and ``morph_targets`` only, ready for :func:`skinlab.bind`.

    Raises
    ------
    ValueError
        A malformed file, one that requires an extension skinlab does not read
        (``extensionsRequired``; a Draco file without DracoPy names ``pip install skinlab[draco]``)
        or one skinlab cannot represent; the message names the place in the file
        (``accessors[3].count``, ``skins[0].joints[7]``).
    TypeError
        ``skin`` is not an integer.

    Warns
    -----
    UserWarning
        When vertices have more than four influences: how many vertices changed and by how
        much (the largest total weight dropped); when mesh nodes use other skins: which.
    """
    if isinstance(skin, (bool, np.bool_)) or not isinstance(skin, (int, np.integer)):
        raise TypeError(f"skin: expected an integer index, got {type(skin).__name__}")
    skin = int(skin)  # (a numpy integer, as check_int takes)
    file = Document(Path(path))
    check_required(file)
    skins = file.items("skins")
    nodes = Nodes(file)
    if not skins and skin == 0:
        read = read_static_mesh(file, nodes)
        morph = _morph_targets(file, read.morph, None, None)
        return Rig(read.mesh, morph_targets=morph, part_ids=read.part_ids, part_names=read.part_names)
    if not 0 <= skin < len(skins):
        file.fail(f"skins: the file has {len(skins)} skins, skin {skin} was asked for")
    skin_info = file.item("skins", skin, f"skins[{skin}]")
    where = f"skins[{skin}]"
    joints = _joints(file, nodes, skin_info, where)
    skeleton, order, statics, frames = read_skeleton(file, nodes, joints, where)
    ibm = _inverse_binds(file, skin_info, len(joints), where)[order]
    combined = combined_matrices(file, ibm, statics, where)
    if not statics.affine and not binds_at_one_scale(combined):
        skeleton, order, statics, frames = read_skeleton(file, nodes, joints, where, affine=True)
        combined = combined_matrices(file, ibm, statics, where)
    read = read_mesh(file, nodes, skin, len(joints))
    bone_indices = np.argsort(order)[read.joints].astype(np.int32)
    binding, stretch = read_binding(
        file, read.mesh, skeleton, frames, combined, statics, bone_indices, read.weights, where
    )
    joint_nodes = [joints[k] for k in order]
    animations = read_animations(file, nodes, skeleton, joint_nodes, statics)
    morph = _morph_targets(file, read.morph, stretch, read.mesh.normals)
    return Rig(
        binding.mesh, skeleton, binding, animations, ibm, tuple(joint_nodes), morph, read.part_ids, read.part_names
    )


def _morph_targets(file: Document, morph, stretch, normals):
    """The rig's :class:`~skinlab.MorphTargets` of the :class:`._mesh.Morph` read (``None``: none),
    its offsets at the scale the mesh is bound at (``stretch`` (3, 3), ``None``: as in the file):
    position offsets times it, normal offsets as the mesh's unit ``normals`` (n, 3) move (by its
    inverse, divided by each moved normal's length)."""
    if morph is None:
        return None
    positions, normal_offsets = morph.positions, morph.normals
    if stretch is not None:
        positions = positions.astype(np.float64) @ stretch.T
        if normal_offsets is not None:
            inverse = np.linalg.inv(stretch)  # (symmetric: the row form of its inverse transpose)
            normal_offsets = (normal_offsets.astype(np.float64) @ inverse) / np.linalg.norm(normals @ inverse, axis=1)[
                :, None
            ]
        limit = float(np.finfo(np.float32).max)
        if not all(a is None or np.abs(a).max() < limit for a in (positions, normal_offsets)):
            file.fail("inverseBindMatrices: at the scale they bind at, the morph offsets overflow float32")
    animations = read_weight_animations(file, morph.slices)
    return MorphTargets(positions, normal_offsets, tuple(morph.names), morph.defaults, animations)


def _joints(file: Document, nodes: Nodes, skin_info: dict, where: str) -> list:
    """The skin's ``joints``: distinct node indices, at least one."""
    joints = skin_info.get("joints")
    if type(joints) is not list or not joints:
        file.fail(f"{where}.joints: must be a non-empty list of node indices")
    count = len(nodes.nodes)  # (every node an object: checked by Nodes)
    for k in [k for k, node in enumerate(joints) if type(node) is not int or not 0 <= node < count][:1]:
        file.item("nodes", joints[k], f"{where}.joints[{k}]")  # fails naming the first that is not an index
    if len(set(joints)) != len(joints):
        file.fail(f"{where}.joints: a node is listed twice")
    return joints


def _inverse_binds(file: Document, skin_info: dict, n: int, where: str) -> np.ndarray:
    """The skin's inverse bind matrices (n, 4, 4) for column vectors, in skin order (the identity when absent)."""
    if "inverseBindMatrices" not in skin_info:  # the mesh is bound where the joints' frames are the world's
        return np.tile(np.eye(4), (n, 1, 1))
    values = file.get("accessor", skin_info["inverseBindMatrices"], f"{where}.inverseBindMatrices")
    if values.shape[1] != 16 or len(values) < n:
        file.fail(f"{where}.inverseBindMatrices: needs a MAT4 accessor with {n} matrices")
    return values[:n].reshape(-1, 4, 4).transpose(0, 2, 1)


def _save_rig(path, rig: Rig) -> Path:
    """Write a whole rig (mesh, skeleton, binding, animations) as glTF."""
    if not {"mesh", "skeleton", "binding"} <= set(rig.parts):
        raise ValueError(
            f"rig: a glTF file holds a skinned mesh (mesh, skeleton, binding and animations), and the rig for "
            f"{str(path)!r} has {list(rig.parts)}"
        )
    return save_gltf(path, rig.mesh, rig.skeleton, rig.binding, rig.animations, morph_targets=rig.morph_targets)


LOADERS = {".gltf": load_gltf, ".glb": load_gltf}
"""This format's entries of :data:`skinlab.formats.LOADERS`."""

SAVERS = {".gltf": _save_rig, ".glb": _save_rig}
"""This format's entries of :data:`skinlab.formats.SAVERS`."""
