"""The one packer of the bone uniforms the skinning shaders read (thesis section 3.1).

Every frame uploads one transform per bone, padded to :data:`MAX_BONES` with the identity:

- linear blend skinning (``skinning.glsl``): ``boneRotation[MAX_BONES]`` (vec4, each bone's
  world orientation, w-first) and ``bonePosition[MAX_BONES]`` (vec3, each bone's head);
- dual quaternion skinning (``skinning_dqs.glsl``): ``boneReal[MAX_BONES]`` and
  ``boneDual[MAX_BONES]`` (vec4 each), the real and dual parts of every bone's rest-to-pose
  motion (:func:`skinlab.core.dual_quaternion.bone_dual_quaternions`).
- the matrix palette (``skinning_palette.glsl``): the bone texture ``bonePalette``, one row of
  four RGBA texels per bone (each bone's bind-to-pose matrix
  :func:`skinlab.core.skinning.bone_palette`, column by column as GLSL reads it), as long as the
  skeleton: a texture has no ``MAX_BONES``.

The arrays are float32, as the GPU reads them. Each method's descriptor in
:mod:`skinlab.render.methods` names its packer and the uniforms it fills.
"""

from __future__ import annotations

import warnings

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.dual_quaternion import bone_dual_quaternions
from skinlab.core.skeleton import Pose
from skinlab.core.skinning import bone_palette
from skinlab.core.validation import check_instance, check_int

__all__ = ["MAX_BONES", "pack_dqs", "pack_lbs", "pack_palette"]

MAX_BONES = 64
"""Size of the shader's uniform arrays ``boneRotation[MAX_BONES]`` and
``bonePosition[MAX_BONES]`` (``boneReal[MAX_BONES]`` and ``boneDual[MAX_BONES]`` for dual
quaternion skinning): the most bones the thesis's and the dual quaternion shaders skin. Uploading
64 bones is 64 * 7 floats per frame (64 * 8 for dual quaternions); OpenGL 3.3 guarantees room for
many more uniforms, the limit only keeps the per-frame upload small, as the thesis argues (section
3.1). The matrix palette keeps its bones in a texture and has no such limit; its influence colours
repeat after this many bones."""


def __getattr__(name: str):
    """``BONE_ARRAYS``, deprecated: ``{method: uniform names}`` from :data:`skinlab.render.methods.GPU_METHODS`."""
    if name == "BONE_ARRAYS":
        from skinlab.render.methods import GPU_METHODS  # imports this module: looked up on use

        warnings.warn(
            "skinlab.render.uniforms.BONE_ARRAYS is deprecated: each method's uniform names are "
            "skinlab.render.methods.GPU_METHODS[name].uniforms",
            DeprecationWarning,
            stacklevel=2,
        )
        return {method.name: method.uniforms for method in GPU_METHODS.values()}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _check(pose: Pose, name: str, max_bones, arrays: tuple) -> int:
    check_instance(pose, name, Pose)
    max_bones = check_int(max_bones, "max_bones", low=1)
    if pose.n_bones > max_bones:
        listed = " and ".join(f"{array}[{max_bones}]" for array in arrays)
        limit = "MAX_BONES" if max_bones == MAX_BONES else "max_bones"
        raise ValueError(
            f"the skinning shader holds at most {limit} = {max_bones} bones (uniform arrays "
            f"{listed}), but this skeleton has {pose.n_bones} bones"
        )
    return max_bones


def pack_lbs(pose: Pose, max_bones: int = MAX_BONES) -> tuple[np.ndarray, np.ndarray]:
    """The linear blend skinning uniforms ``boneRotation[]`` and ``bonePosition[]`` of a pose.

    Parameters
    ----------
    pose : Pose
        Forward kinematics of the bound skeleton, with ``b <= max_bones`` bones.
    max_bones : int
        Length of the shader's arrays.

    Returns
    -------
    rotations : numpy.ndarray, shape (max_bones, 4), float32
        Row ``i < b``: bone ``i``'s unit world orientation ``(w, x, y, z)``; the rows after
        them are the identity ``(1, 0, 0, 0)``.
    positions : numpy.ndarray, shape (max_bones, 3), float32
        Row ``i < b``: bone ``i``'s world head position ``(x, y, z)``; the rest are zero.

    Raises
    ------
    TypeError
        ``pose`` is not a :class:`~skinlab.Pose`, or ``max_bones`` not an integer.
    ValueError
        The pose has more than ``max_bones`` bones.
    """
    max_bones = _check(pose, "pose", max_bones, ("boneRotation", "bonePosition"))
    n = pose.n_bones
    rotations = np.zeros((max_bones, 4), dtype=np.float32)
    positions = np.zeros((max_bones, 3), dtype=np.float32)
    rotations[:, 0] = 1.0
    rotations[:n] = quat.normalize(pose.orientations)
    positions[:n] = pose.heads
    return rotations, positions


def pack_dqs(pose: Pose, bind_pose: Pose, max_bones: int = MAX_BONES) -> tuple[np.ndarray, np.ndarray]:
    """The dual quaternion skinning uniforms ``boneReal[]`` and ``boneDual[]`` of a pose.

    Parameters
    ----------
    pose : Pose
        Forward kinematics of the bound skeleton, with ``b <= max_bones`` bones.
    bind_pose : Pose
        The pose the mesh was bound in (:attr:`Binding.bind_pose`), with the same bones.
    max_bones : int
        Length of the shader's arrays.

    Returns
    -------
    real : numpy.ndarray, shape (max_bones, 4), float32
        Row ``i < b``: the rotation ``r_i = q_pose * conjugate(q_bind)`` of bone ``i``'s
        rest-to-pose motion, ``(w, x, y, z)``; the rows after them are ``(1, 0, 0, 0)``.
    dual : numpy.ndarray, shape (max_bones, 4), float32
        Row ``i < b``: ``(1/2) (0, t_i) r_i`` with the translation
        ``t_i = h_pose - rotate(h_bind, r_i)``, ``(w, x, y, z)``; the rest are zero.

    Raises
    ------
    TypeError
        ``pose`` or ``bind_pose`` is not a :class:`~skinlab.Pose`.
    ValueError
        The poses' bones differ, or there are more than ``max_bones``.
    """
    max_bones = _check(pose, "pose", max_bones, ("boneReal", "boneDual"))
    check_instance(bind_pose, "bind_pose", Pose)
    dual_quaternions = np.zeros((max_bones, 8), dtype=np.float32)
    dual_quaternions[:, 0] = 1.0
    dual_quaternions[: pose.n_bones] = bone_dual_quaternions(bind_pose, pose)
    return np.ascontiguousarray(dual_quaternions[:, :4]), np.ascontiguousarray(dual_quaternions[:, 4:])


def pack_palette(pose: Pose, bind_pose: Pose, max_bones: int | None = None) -> tuple[np.ndarray]:
    """The matrix palette of a pose, as the bone texture ``bonePalette`` (or a ``mat4`` uniform array) holds it.

    Parameters
    ----------
    pose : Pose
        Forward kinematics of the bound skeleton, with ``b`` bones.
    bind_pose : Pose
        The pose the mesh was bound in (:attr:`Binding.bind_pose`), with the same bones.
    max_bones : int, optional
        ``None`` (the default, the bone texture): one entry per bone. An int: the length of a
        ``mat4 bonePalette[max_bones]`` uniform array, padded with the identity.

    Returns
    -------
    tuple of one numpy.ndarray, shape (b, 4, 4) or (max_bones, 4, 4), float32
        Entry ``i < b`` is bone ``i``'s bind-to-pose matrix ``M_i = G_i(pose) G_i(bind)^-1``
        (:func:`skinlab.core.skinning.bone_palette`) **transposed**, so that its bytes are the
        column-major ``mat4`` GLSL reads (texel ``k`` of the texture's row ``i`` is column ``k``);
        the entries after them are the identity.

    Raises
    ------
    TypeError, ValueError
        As :func:`pack_dqs`.
    """
    rows = pose.n_bones if isinstance(pose, Pose) and max_bones is None else max_bones
    rows = _check(pose, "pose", rows, ("bonePalette",))
    check_instance(bind_pose, "bind_pose", Pose)
    palette = np.tile(np.eye(4, dtype=np.float32), (rows, 1, 1))
    palette[: pose.n_bones] = np.swapaxes(bone_palette(bind_pose, pose), 1, 2)
    return (palette,)
