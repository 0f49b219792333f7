"""The GPU as engines use it, on the GL thread: pre-skinning by a compute shader, an instanced crowd.

Two paths beside the per-draw vertex-shader skinning of :class:`~skinlab.render._gl.GLState`:

* **Pre-skinning** (:func:`pre_skin`): ``skin_compute.comp`` skins every vertex once into a buffer
  (6 floats per vertex, mesh.vert's layout), and any number of draws read that buffer as a plain
  mesh (:func:`draw_pre_skinned`). The vertex-shader path skins again in every draw.
* **An instanced crowd** (:func:`draw_crowd`): ``crowd.vert`` draws N characters in one call,
  instance ``k`` reading its palette from rows ``k * b ...`` of one bone texture; or, for the
  comparison, N calls that each upload their own palette first.

Every function takes the renderer's :class:`~skinlab.render._gl.GLState` and runs on its thread.
The GL objects a binding needs live in its cache entry's ``extras`` and go with it.
"""

from __future__ import annotations

import math

import numpy as np

from skinlab.core.binding import Binding
from skinlab.render.methods import rest_vertex_data
from skinlab.render.shaders import compile_compute, compile_program

WORK_GROUP = 64
"""Invocations per work group of ``skin_compute.comp`` (its ``local_size_x``)."""

_REST_LAYOUT = ("3f 3f 4i 4f", "in_position", "in_normal", "in_bones", "in_weights")


def work_groups(n_vertices: int) -> int:
    """Work groups that cover ``n_vertices`` invocations of :data:`WORK_GROUP` each (the last one partly)."""
    return math.ceil(n_vertices / WORK_GROUP)


def _program(state, name: str):
    program = state.programs_by_file.get(name)
    if program is None:
        if name.endswith(".comp"):
            program = compile_compute(state.ctx, name)
        else:
            program = compile_program(state.ctx, name, "surface.frag")
        state.programs_by_file[name] = program
    return program


def _rest_buffer(state, entry, binding: Binding):
    extras = entry.extras
    if "rest" not in extras:
        extras["rest"] = state.ctx.buffer(np.ascontiguousarray(rest_vertex_data(binding)).tobytes())
    return extras["rest"]


def pre_skin(state, binding: Binding, palette: np.ndarray):
    """Skin ``binding`` with the compute shader into its entry's ``extras["skinned"]`` buffer.

    Parameters
    ----------
    state : GLState
    binding : Binding
    palette : numpy.ndarray, shape (b, 4, 4), float32
        :func:`~skinlab.render.uniforms.pack_palette` of the pose.

    Returns
    -------
    _Entry
        The binding's cache entry; ``extras["skinned"]`` holds (n, 6) float32, position then normal.
    """
    entry = state.entry(binding)
    extras, n = entry.extras, entry.n_vertices
    rest = _rest_buffer(state, entry, binding)
    if "skinned" not in extras:
        extras["skinned"] = state.ctx.buffer(reserve=n * 24)
    program = _program(state, "skin_compute.comp")
    state.bone_texture("bonePalette", palette).use(location=0)
    program["bonePalette"].value = 0
    program["vertexCount"].value = n
    rest.bind_to_storage_buffer(0)
    extras["skinned"].bind_to_storage_buffer(1)
    program.run(group_x=work_groups(n))
    state.ctx.memory_barrier()  # the shader's writes, visible to the vertex fetch and read-back that follow
    state.check("pre-skinning with the compute shader")
    return entry


def read_pre_skinned(state, binding: Binding, palette: np.ndarray):
    """:func:`pre_skin`, then the buffer read back: positions (n, 3) and normals (n, 3), float32."""
    entry = pre_skin(state, binding, palette)
    data = np.frombuffer(entry.extras["skinned"].read(), dtype=np.float32).reshape(-1, 6)
    return data[:, :3].copy(), data[:, 3:].copy()


def draw_pre_skinned(state, entry, frame) -> None:
    """Draw the entry's pre-skinned buffer as a plain mesh (mesh.vert) in ``frame``'s camera."""
    extras = entry.extras
    if "skinned_vao" not in extras:
        extras["skinned_vao"] = state.ctx.vertex_array(
            state.mesh_program,
            [(extras["skinned"], "3f 3f", "in_position", "in_normal")],
            index_buffer=entry.index_buffer,
            index_element_size=4,
        )
    _draw_plain(state, state.mesh_program, extras["skinned_vao"], entry, frame, instances=1)


def _draw_plain(state, program, vao, entry, frame, instances: int) -> None:
    state.camera_uniforms(program, frame)
    program["color"].value = frame.surface.color
    program["lit"].value = int(frame.lighting)
    with state.switches.scoped(cull=entry.closed):
        vao.render(state.moderngl.TRIANGLES, instances=instances)


def draw_crowd(state, binding: Binding, palettes: np.ndarray, frame, instanced: bool) -> None:
    """Draw the crowd: ``len(palettes) // b`` instances of ``binding``, each with its rows of ``palettes``.

    Parameters
    ----------
    state : GLState
    binding : Binding
        ``b`` bones.
    palettes : numpy.ndarray, shape (N * b, 4, 4), float32
        The instances' palettes one after another, each instance's place in the crowd baked in.
    frame : Frame
        Camera, lights and the surface colour.
    instanced : bool
        One draw call of N instances (one upload of every palette), or N calls that each upload
        their own palette first.
    """
    entry = state.entry(binding)
    program = _program(state, "crowd.vert")
    extras = entry.extras
    if "crowd_vao" not in extras:
        rest = _rest_buffer(state, entry, binding)
        extras["crowd_vao"] = state.ctx.vertex_array(
            program, [(rest, *_REST_LAYOUT)], index_buffer=entry.index_buffer, index_element_size=4
        )
    b = binding.n_bones
    program["boneCount"].value = b
    program["bonePalette"].value = 0
    batches = [palettes] if instanced else [palettes[k : k + b] for k in range(0, len(palettes), b)]
    for batch in batches:
        state.bone_texture("bonePalette", batch).use(location=0)
        _draw_plain(state, program, extras["crowd_vao"], entry, frame, instances=len(batch) // b)
    state.check("drawing a crowd")


def render_pre_skinned_views(state, binding: Binding, palette: np.ndarray, frames) -> list:
    """Pre-skin once, then draw and read every frame (one image per frame)."""
    entry = pre_skin(state, binding, palette)
    return [state.render(frame, draw=lambda f: draw_pre_skinned(state, entry, f)) for frame in frames]


def render_crowd_frame(state, binding: Binding, palettes: np.ndarray, frame, instanced: bool) -> np.ndarray:
    """Draw the crowd (:func:`draw_crowd`) in ``frame`` and read the image."""
    return state.render(frame, draw=lambda f: draw_crowd(state, binding, palettes, f, instanced))
