"""The GPU skinning methods: one descriptor per method, one table the renderer reads.

A method is what the drawing shader ``skin.vert`` and the transform feedback shader
``skin_feedback.vert`` need to skin with it: the GLSL file that takes the place of
``skinning.glsl`` in both (:data:`SKINNING_SLOT`), the bone uniforms it reads and the packer that
fills them every frame, and the per-vertex data uploaded once per binding with its vertex layout.
:data:`GPU_METHODS` holds one :class:`GpuMethod` per name; :class:`~skinlab.render.Renderer`
``render(method=...)`` and ``skin_on_gpu(method=...)`` look the name up there, and every name has
a numpy twin of the same name in :data:`skinlab.core.skinning.METHODS` that the tests compare
it with.

Adding a method is one entry here and one GLSL file in ``shaders/``. The file (an include file,
no ``#version``) declares its bone uniforms (``MAX_BONES`` long) and its vertex inputs other
than ``in_bones`` and ``in_weights`` (which ``skin.vert`` declares: it colours by them), and
defines::

    void skinAttributes(ivec4 bones, vec4 weights, out vec3 position, out vec3 normal)

returning the skinned world position and unit normal of the current vertex. It may include
``quaternion.glsl``. Registering at run time is one item too, ``GPU_METHODS[m.name] = m``
(tests do it with ``monkeypatch.setitem``, which removes it again).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from skinlab.core.binding import Binding
from skinlab.core.skeleton import Pose
from skinlab.render.uniforms import pack_dqs, pack_lbs, pack_palette

__all__ = ["GPU_METHODS", "SKINNING_SLOT", "GpuMethod", "gpu_method", "lbs_vertex_data", "rest_vertex_data"]

SKINNING_SLOT = "skinning.glsl"
"""The include of ``skin.vert`` and ``skin_feedback.vert`` that a method's GLSL file replaces."""

_SHARED_ATTRIBUTES = ("in_bones", "in_weights")


@dataclass(frozen=True, eq=False)
class GpuMethod:
    """One GPU skinning method: its GLSL file, bone uniforms and vertex data.

    Attributes
    ----------
    name : str
        The ``method=`` name; the numpy twin in :data:`skinlab.core.skinning.METHODS` has the same.
    glsl : str or os.PathLike
        The GLSL file put in the place of :data:`SKINNING_SLOT`: a name in ``shaders/``, or a
        path anywhere (its own includes are still found in ``shaders/``).
    uniforms : tuple of str
        The uniform arrays the file declares, in the order :attr:`pack` returns them.
    pack : callable
        ``pack(pose, bind_pose) -> tuple of numpy.ndarray``: the float32 arrays uploaded to
        :attr:`uniforms` every frame, each ``MAX_BONES`` entries long
        (:mod:`skinlab.render.uniforms`).
    vertex_data : callable
        ``vertex_data(binding) -> numpy.ndarray``, shape (n, k), 4-byte items: every vertex's
        data in :attr:`layout` (integers stored as int32 bits), uploaded once per binding.
    layout : str
        The moderngl buffer format of one vertex, e.g. ``"3f 3f 4i 4f"``.
    attributes : tuple of str
        The vertex inputs the layout fills, in its order; they include ``in_bones`` (ivec4)
        and ``in_weights`` (vec4), which ``skin.vert`` reads to colour the vertex.
    rigid_only : bool
        The uniforms hold rigid bone motions only (a quaternion per bone): a pose with a
        linear part (:attr:`skinlab.Pose.linear`) is refused.
    texture_uniforms : tuple of str
        The names in :attr:`uniforms` that are ``sampler2D`` bone textures rather than uniform
        arrays: the renderer writes each one's array, shape (rows, 4, 4) float32, into an RGBA
        float texture four texels wide and ``rows`` high (texel ``k`` of row ``i`` is column ``k``
        of bone ``i``'s matrix, as ``texelFetch`` reads it). A texture has no ``MAX_BONES``: a
        method that keeps its bones there skins any number of them (the bone texture of three.js
        and most engines).

    Notes
    -----
    Compared and hashed by identity: a renderer keeps its compiled programs and vertex arrays
    per descriptor object, so an entry replaced by a new descriptor is compiled afresh.

    Raises
    ------
    TypeError
        A field has the wrong type.
    ValueError
        The layout and attributes disagree in length, or the shared attributes are missing.
    """

    name: str
    glsl: str | os.PathLike
    uniforms: tuple
    pack: Callable
    vertex_data: Callable
    layout: str
    attributes: tuple
    rigid_only: bool
    texture_uniforms: tuple = ()

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise TypeError(f"name: a GPU method needs a non-empty str name, got {self.name!r}")
        if not isinstance(self.glsl, (str, os.PathLike)):
            raise TypeError(f"glsl: method {self.name!r} needs a file name or path, got {self.glsl!r}")
        for field in ("pack", "vertex_data"):
            if not callable(getattr(self, field)):
                raise TypeError(f"{field}: method {self.name!r} needs a callable, got {getattr(self, field)!r}")
        if len(self.layout.split()) != len(self.attributes):
            raise ValueError(
                f"layout: method {self.name!r} has {len(self.layout.split())} items in {self.layout!r} "
                f"for {len(self.attributes)} attributes {self.attributes}"
            )
        missing = [name for name in _SHARED_ATTRIBUTES if name not in self.attributes]
        if missing:
            raise ValueError(f"attributes: method {self.name!r} lacks {missing}, which skin.vert colours by")
        stray = [name for name in self.texture_uniforms if name not in self.uniforms]
        if stray:
            raise ValueError(f"texture_uniforms: method {self.name!r} lists {stray}, which are not among its uniforms")

    @property
    def includes(self) -> dict:
        """``{SKINNING_SLOT: glsl}``, the ``includes`` of :func:`skinlab.render.shaders.compile_program`."""
        return {SKINNING_SLOT: self.glsl}


def lbs_vertex_data(binding: Binding) -> np.ndarray:
    """The thesis's vertex data, (n, 32) float32: 4 bone-local positions, 4 normals, 4 indices, 4 weights.

    Layout ``"12f 12f 4i 4f"``: ``in_positions`` and ``in_normals`` (``mat4x3``, one influence
    per column, from :meth:`Binding.padded`), ``in_bones`` (int32 bits), ``in_weights``.
    """
    indices, weights, positions, normals = binding.padded(4)
    n = binding.n_vertices
    data = np.empty((n, 32), dtype=np.float32)
    data[:, 0:12] = positions.reshape(n, 12)
    data[:, 12:24] = normals.reshape(n, 12)
    data.view(np.int32)[:, 24:28] = indices
    data[:, 28:32] = weights
    return data


def rest_vertex_data(binding: Binding) -> np.ndarray:
    """One rest vertex per vertex, (n, 14) float32: rest position, rest normal, 4 indices, 4 weights.

    Layout ``"3f 3f 4i 4f"``: ``in_position``, ``in_normal`` (world space, bind pose),
    ``in_bones`` (int32 bits), ``in_weights``; for the methods that move the rest vertex.
    """
    indices, weights, _, _ = binding.padded(4)
    data = np.empty((binding.n_vertices, 14), dtype=np.float32)
    data[:, 0:3] = binding.mesh.positions
    data[:, 3:6] = binding.mesh.normals
    data.view(np.int32)[:, 6:10] = indices
    data[:, 10:14] = weights
    return data


def _lbs_uniforms(pose: Pose, bind_pose: Pose) -> tuple:
    """:func:`~skinlab.render.uniforms.pack_lbs`: world orientations and heads (no bind pose needed)."""
    return pack_lbs(pose)


_REST_LAYOUT = "3f 3f 4i 4f"
_REST_ATTRIBUTES = ("in_position", "in_normal", "in_bones", "in_weights")

GPU_METHODS: dict[str, GpuMethod] = {
    method.name: method
    for method in (
        GpuMethod(
            name="lbs",
            glsl="skinning.glsl",
            uniforms=("boneRotation", "bonePosition"),
            pack=_lbs_uniforms,
            vertex_data=lbs_vertex_data,
            layout="12f 12f 4i 4f",
            attributes=("in_positions", "in_normals", "in_bones", "in_weights"),
            rigid_only=True,
        ),
        GpuMethod(
            name="dqs",
            glsl="skinning_dqs.glsl",
            uniforms=("boneReal", "boneDual"),
            pack=pack_dqs,
            vertex_data=rest_vertex_data,
            layout=_REST_LAYOUT,
            attributes=_REST_ATTRIBUTES,
            rigid_only=True,
        ),
        GpuMethod(
            name="palette",
            glsl="skinning_palette.glsl",
            uniforms=("bonePalette",),
            pack=pack_palette,
            vertex_data=rest_vertex_data,
            layout=_REST_LAYOUT,
            attributes=_REST_ATTRIBUTES,
            rigid_only=False,
            texture_uniforms=("bonePalette",),
        ),
    )
}
"""Every GPU skinning method by name: linear blend skinning with a quaternion and a head per
bone (the thesis's), dual quaternions, and linear blend skinning with a ``mat4`` palette in a
bone texture (which alone follows a pose with a linear part, and any number of bones)."""


def gpu_method(name) -> GpuMethod:
    """The GPU method called ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`GPU_METHODS`.

    Returns
    -------
    GpuMethod

    Raises
    ------
    ValueError
        No method has that name; the message lists the names.
    """
    method = GPU_METHODS.get(name) if isinstance(name, str) else None
    if method is None:
        raise ValueError(f"method: unknown skinning method {name!r} for the GPU; choose one of {tuple(GPU_METHODS)}")
    return method
