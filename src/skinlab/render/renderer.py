"""Offscreen OpenGL rendering with the thesis's skinning vertex shader (thesis section 3.4).

:class:`Renderer` draws a :class:`~skinlab.Binding` in a pose, an unbound :class:`~skinlab.Mesh`
or a bare skeleton into a numpy image, with the GLSL shaders in the top-level ``shaders/``
folder (shipped in the wheel as ``skinlab/shaders``). The skinning itself happens on the GPU,
in ``skinning.glsl`` (linear blend skinning, ``method="lbs"``) or ``skinning_dqs.glsl`` (dual
quaternion skinning, ``method="dqs"``), exactly as the numpy :func:`skinlab.skin`;
:meth:`Renderer.skin_on_gpu` reads the GPU's result back with transform feedback to prove it.

All OpenGL work runs on one thread that the renderer owns: an OpenGL context is current on
one thread only, and JupyterLab >= 4.4 runs widget callbacks on other (subshell) threads. The
public methods may be called from any thread; they hand the work to that thread and wait.

Images are numpy ``(height, width, 4)`` uint8 arrays, RGBA, top row first, straight (not
premultiplied) alpha.
"""

from __future__ import annotations

import io
import math
import queue
import re
import sys
import threading
import weakref
from concurrent.futures import Future
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core._io import atomic_write_bytes
from skinlab.core.binding import Binding
from skinlab.core.dual_quaternion import bone_dual_quaternions
from skinlab.core.mesh import Mesh
from skinlab.core.skeleton import Pose, Skeleton
from skinlab.render.camera import Camera

__all__ = [
    "GL_INSTALL_HINT",
    "GPU_SKINNING_METHODS",
    "MAX_BONES",
    "WEIGHT_RAMP",
    "Camera",
    "Renderer",
    "bone_colors",
    "encode_image",
    "load_shader",
    "save_figure_image",
    "save_png",
    "shader_dir",
    "weight_colors",
]

MAX_BONES = 64
"""Size of the shader's uniform arrays ``boneRotation[MAX_BONES]`` and
``bonePosition[MAX_BONES]`` (``boneReal[MAX_BONES]`` and ``boneDual[MAX_BONES]`` for dual
quaternion skinning): the most bones a skinned mesh may have. Uploading 64 bones is 64 * 7
floats per frame (64 * 8 for dual quaternions); OpenGL 3.3 guarantees room for many more
uniforms, the limit only keeps the per-frame upload small, as the thesis argues (section 3.1)."""

GPU_SKINNING_METHODS = ("lbs", "dqs")
"""Skinning methods the shaders implement: ``"lbs"``, linear blend skinning
(``skinning.glsl``), and ``"dqs"``, dual quaternion skinning (``skinning_dqs.glsl``)."""

_BONE_ARRAYS = {"lbs": ("boneRotation", "bonePosition"), "dqs": ("boneReal", "boneDual")}

GL_INSTALL_HINT = (
    "On Debian/Ubuntu install the OpenGL libraries (Mesa works without a GPU): "
    "sudo apt-get install libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri"
)

WEIGHT_RAMP = np.array(
    [
        [0.16, 0.23, 0.62],
        [0.16, 0.62, 0.82],
        [0.33, 0.76, 0.38],
        [0.98, 0.81, 0.26],
        [0.86, 0.22, 0.17],
    ]
)
"""Heat-map colours (sRGB in 0..1, shape (5, 3)) at weights 0, 1/4, 1/2, 3/4 and 1,
interpolated linearly in between: blue (no influence) to red (full influence)."""

_BASE_PALETTE = (
    np.array(
        [
            [0x4E, 0x79, 0xA7],
            [0xF2, 0x8E, 0x2B],
            [0x59, 0xA1, 0x4F],
            [0xE1, 0x57, 0x59],
            [0xB0, 0x7A, 0xA1],
            [0xED, 0xC9, 0x48],
            [0x49, 0x98, 0x94],
            [0xFF, 0x9D, 0x9A],
            [0x9D, 0x76, 0x60],
            [0xA0, 0xCB, 0xE8],
            [0xFF, 0xBE, 0x7D],
            [0x8C, 0xD1, 0x7D],
            [0xD3, 0x72, 0x95],
            [0xB6, 0x99, 0x2D],
            [0x86, 0xBC, 0xB6],
            [0xD4, 0xA6, 0xC8],
            [0xF1, 0xCE, 0x63],
            [0xD7, 0xB5, 0xA6],
        ]
    )
    / 255.0
)

_PLAIN_COLOR = (0.80, 0.76, 0.72, 1.0)
_WIRE_COLOR = (0.08, 0.09, 0.12, 0.3)
_WIRE_ONLY_PLAIN = (0.20, 0.22, 0.28, 1.0)
_BONE_GREY = np.array([0.84, 0.85, 0.88])
_JOINT_COLOR = np.array([0.26, 0.27, 0.31])
_EDGE_COLOR = np.array([0.12, 0.13, 0.16])
_AXIS_COLORS = np.array([[0.86, 0.20, 0.18], [0.22, 0.66, 0.26], [0.20, 0.40, 0.86]])
_OVERLAY_DEPTH = 0.1
# Frames are drawn upside down so that glReadPixels, which starts at the bottom row, returns
# the top row first without another copy.
_FLIP_Y = np.diag([1.0, -1.0, 1.0, 1.0])

_COLOR_INFLUENCE, _COLOR_WEIGHT, _COLOR_UNIFORM = 0, 1, 2
_INCLUDE = re.compile(r'^[ \t]*#include[ \t]+"([^"]+)"[ \t]*$', re.MULTILINE)
_VERSION = re.compile(r"^[ \t]*#version[^\n]*\n", re.MULTILINE)


# --------------------------------------------------------------------------- colours
def bone_colors(n: int) -> np.ndarray:
    """The palette of the influence view: one distinct colour per bone.

    Parameters
    ----------
    n : int
        Number of bones.

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        sRGB in 0..1; bone ``i`` gets row ``i``. The first 18 are hand-picked (Tableau 20
        without the greys), further ones step the hue by the golden angle.
    """
    n = int(n)
    if n < 0:
        raise ValueError(f"n: must be >= 0, got {n}")
    colors = [_BASE_PALETTE[i] for i in range(min(n, len(_BASE_PALETTE)))]
    for i in range(len(_BASE_PALETTE), n):
        hue = (i * 0.618033988749895) % 1.0
        saturation = 0.55 if i % 2 else 0.40
        value = 0.80 if i % 3 else 0.92
        colors.append(_hsv_to_rgb(hue, saturation, value))
    return np.array(colors, dtype=np.float64).reshape(n, 3)


def _hsv_to_rgb(h: float, s: float, v: float) -> np.ndarray:
    k = (np.array([5.0, 3.0, 1.0]) + h * 6.0) % 6.0
    return v - v * s * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)


def weight_colors(weights) -> np.ndarray:
    """The heat-map colours of the ``("weight", bone)`` view, computed as the shader does.

    Parameters
    ----------
    weights : array_like, shape (...)
        Weights, clipped to 0..1.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        sRGB in 0..1, interpolated in :data:`WEIGHT_RAMP` (for colour bars and legends).
    """
    x = np.clip(np.asarray(weights, dtype=np.float64), 0.0, 1.0) * 4.0
    i = np.minimum(x.astype(np.int64), 3)
    t = (x - i)[..., None]
    return WEIGHT_RAMP[i] * (1.0 - t) + WEIGHT_RAMP[i + 1] * t


# --------------------------------------------------------------------------- shaders
def shader_dir():
    """The folder holding skinlab's GLSL sources.

    Returns
    -------
    importlib.resources.abc.Traversable or pathlib.Path
        ``skinlab/shaders`` inside an installed wheel, else the top-level ``shaders/`` of
        the source checkout (editable install).
    """
    packaged = resources.files("skinlab") / "shaders"
    if packaged.is_dir():
        return packaged
    checkout = Path(__file__).resolve().parents[3] / "shaders"
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(
        f"skinlab's shaders are missing: looked in {packaged} (installed wheel) and {checkout} "
        "(source checkout); reinstall skinlab"
    )


def load_shader(name: str, defines: dict | None = None) -> str:
    """GLSL source of one shader file, ready to compile.

    ``#include "file"`` lines are replaced by that file's text (recursively, each file at
    most once), and ``#define`` lines for ``defines`` are inserted after ``#version``.
    ``MAX_BONES`` is always defined, from :data:`MAX_BONES`.

    Parameters
    ----------
    name : str
        File name in :func:`shader_dir`, e.g. ``"skin.vert"``.
    defines : dict, optional
        Extra preprocessor definitions ``{name: value}``.

    Returns
    -------
    str
    """
    folder = shader_dir()
    seen: set[str] = set()

    def expand(file: str) -> str:
        path = folder / file
        if not path.is_file():
            raise FileNotFoundError(f"shader {file!r} not found in {folder}")
        seen.add(file)
        text = path.read_text(encoding="utf-8")
        return _INCLUDE.sub(lambda m: "" if m.group(1) in seen else expand(m.group(1)), text)

    source = expand(name)
    macros = {"MAX_BONES": MAX_BONES, **(defines or {})}
    block = "".join(f"#define {key} {value}\n" for key, value in macros.items())
    match = _VERSION.search(source)
    if match is None:
        raise ValueError(f"shader {name!r} has no #version line")
    return source[: match.end()] + block + source[match.end() :]


# ----------------------------------------------------------------------- GL thread
class _GLThread:
    """One thread that runs submitted callables in order (it owns the OpenGL context)."""

    def __init__(self, name: str):
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            future, fn, args = item
            if future.set_running_or_notify_cancel():
                try:
                    future.set_result(fn(*args))
                except BaseException as exc:
                    future.set_exception(exc)

    def call(self, fn, *args):
        """Run ``fn(*args)`` on the thread, wait, and return its result or raise its error."""
        if threading.get_ident() == self._thread.ident:
            return fn(*args)
        if not self._thread.is_alive():
            raise RuntimeError("skinlab's OpenGL thread has stopped")
        future: Future = Future()
        self._queue.put((future, fn, args))
        return future.result()

    def stop(self) -> None:
        self._queue.put(None)
        if threading.get_ident() != self._thread.ident:
            self._thread.join(timeout=10)


# ------------------------------------------------------------------ scene requests
@dataclass
class _Surface:
    """What to draw of a mesh, prepared on the caller's thread."""

    source: object  # the Binding or Mesh whose buffers are cached
    method: str | None  # skinning method of a Binding, None for a Mesh
    bones: tuple | None  # the method's two bone uniform arrays, float32 (see _BONE_ARRAYS)
    color_mode: int
    color: tuple
    weight_bone: int
    wire_color: tuple


@dataclass
class _Frame:
    surface: _Surface | None
    draw_surface: bool
    wireframe: bool
    lighting: bool
    triangles: np.ndarray  # (k, 10) float32 overlay triangles: position, normal, rgba
    lines: np.ndarray  # (l, 10) float32 overlay line vertices
    overlay_depth: float
    view: np.ndarray
    projection: np.ndarray
    eye: np.ndarray
    key: np.ndarray
    fill: np.ndarray
    clear: tuple  # premultiplied background
    unpremultiply: bool
    antialias: bool


class _Entry:
    """GPU buffers of one Binding or Mesh.

    ``vertex_arrays[method]`` is the (drawing, transform feedback) pair of vertex arrays for
    one skinning method, ``vertex_arrays[None]`` a Mesh's (drawing, None); a Binding's
    vertex data for a method is uploaded when that method is first used.
    """

    def __init__(self, ref, fingerprint, n_vertices, closed, index_buffer):
        self.ref = ref
        self.fingerprint = fingerprint
        self.n_vertices = n_vertices
        self.closed = closed
        self.index_buffer = index_buffer
        self.buffers: list = []
        self.vertex_arrays: dict = {}
        self.feedback_out: list = []

    def release(self) -> None:
        vaos = [vao for pair in self.vertex_arrays.values() for vao in pair if vao is not None]
        for obj in (*vaos, *self.feedback_out, *self.buffers, self.index_buffer):
            obj.release()


def _fingerprint(source) -> tuple:
    if isinstance(source, Binding):
        arrays = (
            source.mesh.triangles,
            source.bone_indices,
            source.weights,
            source.local_positions,
            source.local_normals,
            source.mesh.positions,
            source.mesh.normals,
        )
        return (id(source.mesh),) + tuple((id(a), a.shape) for a in arrays)
    return tuple((id(a), a.shape) for a in (source.positions, source.triangles, source.normals))


def _gpu_triangles(triangles: np.ndarray) -> np.ndarray:
    """The triangles reordered by their smallest vertex index, as int32.

    llvmpipe shades the vertices of an indexed draw through a small cache of recent indices;
    neighbouring triangles that share vertices then hit it (4x fewer vertex shader runs on
    the humanoid). The order does not change the image.
    """
    order = np.argsort(triangles.min(axis=1), kind="stable")
    return np.ascontiguousarray(triangles[order], dtype=np.int32)


def _is_closed_outward(positions: np.ndarray, triangles: np.ndarray) -> bool:
    """True if every edge is shared by exactly two triangles in opposite directions and the
    enclosed volume is positive (counter-clockwise seen from outside): back faces are then
    never visible and can be culled."""
    if len(triangles) == 0:
        return False
    n = np.int64(positions.shape[0])
    a, b = triangles[:, [0, 1, 2]].reshape(-1), triangles[:, [1, 2, 0]].reshape(-1)
    forward = np.sort(a * n + b)
    if np.any(forward[1:] == forward[:-1]):
        return False
    if not np.array_equal(forward, np.sort(b * n + a)):
        return False
    p0, p1, p2 = (positions[triangles[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->", p0, np.cross(p1, p2))) > 0.0


def _skin_vertex_data(binding: Binding) -> np.ndarray:
    """Interleaved GPU layout, (n, 32) float32: 4 local positions, 4 normals, 4 indices, 4 weights."""
    indices, weights, positions, normals = binding.padded(4)
    n = binding.n_vertices
    data = np.empty((n, 32), dtype=np.float32)
    data[:, 0:12] = positions.reshape(n, 12)
    data[:, 12:24] = normals.reshape(n, 12)
    data.view(np.int32)[:, 24:28] = indices
    data[:, 28:32] = weights
    return data


def _dqs_vertex_data(binding: Binding) -> np.ndarray:
    """Interleaved GPU layout of dual quaternion skinning, (n, 14) float32: rest position,
    rest normal, 4 indices, 4 weights."""
    indices, weights, _, _ = binding.padded(4)
    data = np.empty((binding.n_vertices, 14), dtype=np.float32)
    data[:, 0:3] = binding.mesh.positions
    data[:, 3:6] = binding.mesh.normals
    data.view(np.int32)[:, 6:10] = indices
    data[:, 10:14] = weights
    return data


_VERTEX_LAYOUTS = {
    "lbs": (_skin_vertex_data, "12f 12f 4i 4f", ("in_positions", "in_normals", "in_bones", "in_weights")),
    "dqs": (_dqs_vertex_data, "3f 3f 4i 4f", ("in_position", "in_normal", "in_bones", "in_weights")),
}


class _GLState:
    """The context and everything made with it; lives on, and is used only by, the GL thread."""

    def __init__(self, width: int, height: int, samples: int, backend: str | None):
        import moderngl

        self.moderngl = moderngl
        kwargs = {"require": 330}
        if backend is None and sys.platform.startswith("linux"):
            backend = "egl"
        if backend is not None:
            kwargs["backend"] = backend
        try:
            self.ctx = moderngl.create_standalone_context(**kwargs)
        except Exception as exc:
            raise RuntimeError(
                f"skinlab could not create an OpenGL 3.3 context (backend {backend or 'default'!r}): "
                f"{exc}. {GL_INSTALL_HINT}"
            ) from exc
        try:
            self._setup(width, height, samples)
        except BaseException:
            self.ctx.release()
            raise
        self.check("creating the renderer")

    def _setup(self, width: int, height: int, samples: int) -> None:
        ctx = self.ctx
        if samples > ctx.max_samples:
            raise ValueError(f"samples: this OpenGL supports at most {ctx.max_samples} MSAA samples, got {samples}")
        self.width, self.height = width, height
        self.cache: dict[int, _Entry] = {}
        self.dead: list = []
        self.uploads = 0
        surface = load_shader("surface.frag")
        self.skin_programs, self.feedback_programs = {}, {}
        for method in GPU_SKINNING_METHODS:
            defines = {"SKINNING_DQS": 1} if method == "dqs" else None
            program = ctx.program(vertex_shader=load_shader("skin.vert", defines), fragment_shader=surface)
            program["boneColor"].write(bone_colors(MAX_BONES).astype(np.float32).tobytes())
            program["weightRamp"].write(WEIGHT_RAMP.astype(np.float32).tobytes())
            self.skin_programs[method] = program
            self.feedback_programs[method] = ctx.program(
                vertex_shader=load_shader("skin_feedback.vert", defines),
                varyings=["out_position", "out_normal"],
                varyings_capture_mode="separate",
            )
        self.mesh_program = ctx.program(vertex_shader=load_shader("mesh.vert"), fragment_shader=surface)
        self.overlay_program = ctx.program(vertex_shader=load_shader("overlay.vert"), fragment_shader=surface)
        # Frames are read from `color`. `single_fbo` draws into it directly (no antialiasing);
        # `msaa_fbo` draws multisampled and is resolved into `resolve_fbo`, which has no depth
        # buffer: moderngl's copy_framebuffer would blit the depth samples too, which doubles
        # the resolve time on llvmpipe.
        color = ctx.renderbuffer((width, height), 4)
        self.single_fbo = ctx.framebuffer(
            color_attachments=[color], depth_attachment=ctx.depth_renderbuffer((width, height))
        )
        self.resolve_fbo = ctx.framebuffer(color_attachments=[color])
        self.msaa_fbo = None
        if samples > 1:
            self.msaa_fbo = ctx.framebuffer(
                color_attachments=[ctx.renderbuffer((width, height), 4, samples=samples)],
                depth_attachment=ctx.depth_renderbuffer((width, height), samples=samples),
            )
        self.overlay_buffer = ctx.buffer(reserve=40 * 4096, dynamic=True)
        self.overlay_vao = ctx.vertex_array(
            self.overlay_program, [(self.overlay_buffer, "3f 3f 4f", "in_position", "in_normal", "in_color")]
        )

    # ------------------------------------------------------------------ helpers
    def check(self, what: str) -> None:
        error = self.ctx.error
        if error != "GL_NO_ERROR":
            raise RuntimeError(f"OpenGL error {error} while {what}")

    def clear_cache(self) -> None:
        for entry in self.cache.values():
            entry.release()
        self.cache.clear()

    def release(self) -> None:
        self.clear_cache()
        self.ctx.release()

    def run(self, fn):
        result = fn(self.ctx)
        self.check("running a run_in_context callable")
        return result

    def stats(self) -> dict:
        self.collect()
        return {"entries": len(self.cache), "uploads": self.uploads}

    def collect(self) -> None:
        """Release the buffers of Bindings and Meshes that were garbage collected."""
        while self.dead:
            ref = self.dead.pop()
            for key, entry in list(self.cache.items()):
                if entry.ref is ref:
                    entry.release()
                    del self.cache[key]

    def entry(self, source) -> _Entry:
        self.collect()
        key = id(source)
        fingerprint = _fingerprint(source)
        entry = self.cache.get(key)
        if entry is not None and entry.ref() is source and entry.fingerprint == fingerprint:
            return entry
        if entry is not None:
            entry.release()
            del self.cache[key]
        dead = self.dead
        ref = weakref.ref(source, dead.append)
        entry = self._upload(source, ref, fingerprint)
        self.cache[key] = entry
        return entry

    def _upload(self, source, ref, fingerprint) -> _Entry:
        ctx = self.ctx
        mesh = source.mesh if isinstance(source, Binding) else source
        ibo = ctx.buffer(_gpu_triangles(mesh.triangles).tobytes())
        entry = _Entry(ref, fingerprint, mesh.n_vertices, _is_closed_outward(mesh.positions, mesh.triangles), ibo)
        if not isinstance(source, Binding):
            data = np.concatenate([mesh.positions, mesh.normals], axis=1).astype(np.float32)
            vbo = ctx.buffer(data.tobytes())
            entry.buffers.append(vbo)
            entry.vertex_arrays[None] = (
                ctx.vertex_array(
                    self.mesh_program,
                    [(vbo, "3f 3f", "in_position", "in_normal")],
                    index_buffer=ibo,
                    index_element_size=4,
                ),
                None,
            )
            self.uploads += 1
        self.check("uploading a mesh")
        return entry

    def vertex_arrays(self, source, method: str | None):
        """The cached entry of ``source`` and its (drawing, feedback) vertex arrays for ``method``,
        uploading the method's vertex data on first use."""
        entry = self.entry(source)
        pair = entry.vertex_arrays.get(method)
        if pair is None:
            ctx = self.ctx
            vertex_data, layout, names = _VERTEX_LAYOUTS[method]
            vbo = ctx.buffer(vertex_data(source).tobytes())
            entry.buffers.append(vbo)
            content = [(vbo, layout, *names)]
            pair = (
                ctx.vertex_array(
                    self.skin_programs[method], content, index_buffer=entry.index_buffer, index_element_size=4
                ),
                ctx.vertex_array(self.feedback_programs[method], content),
            )
            entry.vertex_arrays[method] = pair
            self.uploads += 1
            self.check(f"uploading a binding's {method} vertex data")
        return entry, pair

    @staticmethod
    def _set(program, name: str, value) -> None:
        uniform = program.get(name, None)
        if uniform is not None:
            if isinstance(value, np.ndarray):
                uniform.write(value.astype(np.float32).tobytes())
            else:
                uniform.value = value

    def _camera_uniforms(self, program, frame: _Frame) -> None:
        self._set(program, "m_view", frame.view.T.copy())
        self._set(program, "m_proj", frame.projection.T.copy())
        self._set(program, "eyePosition", frame.eye)
        self._set(program, "keyDirection", frame.key)
        self._set(program, "fillDirection", frame.fill)

    @staticmethod
    def _bones(program, method: str, bones: tuple) -> None:
        for name, array in zip(_BONE_ARRAYS[method], bones, strict=True):
            program[name].write(array.tobytes())

    # ------------------------------------------------------------------- frames
    def render(self, frame: _Frame) -> np.ndarray:
        ctx, mgl = self.ctx, self.moderngl
        fbo = self.msaa_fbo if frame.antialias and self.msaa_fbo is not None else self.single_fbo
        fbo.use()
        fbo.clear(*frame.clear, depth=1.0)
        ctx.enable_only(mgl.DEPTH_TEST)
        # The projection is flipped upside down (see Renderer.render), which turns the
        # counter-clockwise front faces clockwise on screen.
        ctx.front_face = "cw"
        ctx.cull_face = "back"
        ctx.depth_func = "<"
        ctx.line_width = 1.0
        ctx.wireframe = False
        ctx.polygon_offset = (0.0, 0.0)
        surface = frame.surface
        if surface is not None:
            entry, (vao, _) = self.vertex_arrays(surface.source, surface.method)
            skinned = surface.method is not None
            program = self.skin_programs[surface.method] if skinned else self.mesh_program
            self._camera_uniforms(program, frame)
            if skinned:
                self._bones(program, surface.method, surface.bones)
                program["colorMode"].value = surface.color_mode
                program["weightBone"].value = surface.weight_bone
            if frame.draw_surface and entry.closed:
                ctx.enable(mgl.CULL_FACE)
            if frame.draw_surface:
                program["color"].value = surface.color
                program["lit"].value = int(frame.lighting)
                ctx.polygon_offset = (1.0, 1.0) if frame.wireframe else (0.0, 0.0)
                vao.render(mgl.TRIANGLES)
                ctx.polygon_offset = (0.0, 0.0)
            if frame.wireframe:
                if frame.draw_surface and skinned:
                    program["colorMode"].value = _COLOR_UNIFORM
                program["color"].value = surface.wire_color
                program["lit"].value = 0
                ctx.enable(mgl.BLEND)
                ctx.blend_func = (mgl.SRC_ALPHA, mgl.ONE_MINUS_SRC_ALPHA, mgl.ONE, mgl.ONE_MINUS_SRC_ALPHA)
                ctx.depth_func = "<="
                ctx.wireframe = True
                vao.render(mgl.TRIANGLES)
                ctx.wireframe = False
                ctx.disable(mgl.BLEND)
                ctx.depth_func = "<"
            ctx.disable(mgl.CULL_FACE)
        self._overlay(frame)
        if fbo is self.msaa_fbo:
            ctx.copy_framebuffer(self.resolve_fbo, fbo)
        image = np.empty((self.height, self.width, 4), dtype=np.uint8)
        self.resolve_fbo.read_into(image, components=4, alignment=1)
        self.check("rendering a frame")
        if frame.unpremultiply:
            alpha = image[..., 3:4].astype(np.float32)
            rgb = image[..., :3] * (255.0 / np.maximum(alpha, 1.0))
            image[..., :3] = np.clip(np.rint(rgb), 0, 255).astype(np.uint8)
        return image

    def _overlay(self, frame: _Frame) -> None:
        if len(frame.triangles) == 0 and len(frame.lines) == 0:
            return
        ctx, mgl = self.ctx, self.moderngl
        data = np.concatenate([frame.triangles, frame.lines]).astype(np.float32)
        if data.nbytes > self.overlay_buffer.size:
            self.overlay_buffer.orphan(2 * data.nbytes)
        self.overlay_buffer.write(data.tobytes())
        program = self.overlay_program
        self._camera_uniforms(program, frame)
        program["overlayDepth"].value = frame.overlay_depth
        n_tri = len(frame.triangles)
        if n_tri:
            program["lit"].value = 1
            ctx.polygon_offset = (1.0, 1.0)
            self.overlay_vao.render(mgl.TRIANGLES, vertices=n_tri, first=0)
            ctx.polygon_offset = (0.0, 0.0)
        if len(frame.lines):
            program["lit"].value = 0
            ctx.enable(mgl.BLEND)
            ctx.blend_func = (mgl.SRC_ALPHA, mgl.ONE_MINUS_SRC_ALPHA, mgl.ONE, mgl.ONE_MINUS_SRC_ALPHA)
            ctx.depth_func = "<="
            ctx.line_width = max(1.0, 2.0 * self.height / 512.0)
            self.overlay_vao.render(mgl.LINES, vertices=len(frame.lines), first=n_tri)
            ctx.line_width = 1.0
            ctx.depth_func = "<"
            ctx.disable(mgl.BLEND)

    def skin(self, binding: Binding, method: str, bones: tuple):
        entry, (_, feedback_vao) = self.vertex_arrays(binding, method)
        n = entry.n_vertices
        if not entry.feedback_out:
            entry.feedback_out = [self.ctx.buffer(reserve=n * 12), self.ctx.buffer(reserve=n * 12)]
        self._bones(self.feedback_programs[method], method, bones)
        # On a surfaceless EGL context transform feedback writes zeros unless a framebuffer
        # is bound, so bind one although nothing is drawn.
        self.resolve_fbo.use()
        feedback_vao.transform(entry.feedback_out, self.moderngl.POINTS, vertices=n)
        captured = np.empty((2, n, 3), dtype=np.float32)
        for buffer, array in zip(entry.feedback_out, captured, strict=True):
            buffer.read_into(array)
        self.check("skinning with transform feedback")
        return captured[0], captured[1]


# ------------------------------------------------------------------- overlay shapes
def _octahedron() -> tuple[np.ndarray, np.ndarray]:
    """A bone of length 1 along +Y: head at 0, tail at (0, 1, 0); flat triangles and edges."""
    w, h = 0.1, 0.1
    ring = np.array([[w, h, 0.0], [0.0, h, -w], [-w, h, 0.0], [0.0, h, w]])
    head, tail = np.zeros(3), np.array([0.0, 1.0, 0.0])
    faces = []
    for i in range(4):
        a, b = ring[i], ring[(i + 1) % 4]
        faces += [(head, b, a), (tail, a, b)]
    triangles = np.array(faces)
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    centre = np.array([0.0, 0.3, 0.0])
    outward = np.sum(normals * (triangles.mean(axis=1) - centre), axis=1) < 0
    normals[outward] *= -1
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    edges = [(head, r) for r in ring] + [(tail, r) for r in ring] + [(ring[i], ring[(i + 1) % 4]) for i in range(4)]
    return (
        np.concatenate([triangles.reshape(-1, 3), np.repeat(normals, 3, axis=0)], axis=1),
        np.array(edges).reshape(-1, 3),
    )


def _icosphere(subdivisions: int = 1) -> np.ndarray:
    """Unit sphere as flat-listed triangle corners, shape (k, 3) (also its normals)."""
    t = (1.0 + math.sqrt(5.0)) / 2.0
    vertices = [
        np.array(v, dtype=float)
        for v in [
            (-1, t, 0),
            (1, t, 0),
            (-1, -t, 0),
            (1, -t, 0),
            (0, -1, t),
            (0, 1, t),
            (0, -1, -t),
            (0, 1, -t),
            (t, 0, -1),
            (t, 0, 1),
            (-t, 0, -1),
            (-t, 0, 1),
        ]
    ]
    faces = [
        (0, 11, 5),
        (0, 5, 1),
        (0, 1, 7),
        (0, 7, 10),
        (0, 10, 11),
        (1, 5, 9),
        (5, 11, 4),
        (11, 10, 2),
        (10, 7, 6),
        (7, 1, 8),
        (3, 9, 4),
        (3, 4, 2),
        (3, 2, 6),
        (3, 6, 8),
        (3, 8, 9),
        (4, 9, 5),
        (2, 4, 11),
        (6, 2, 10),
        (8, 6, 7),
        (9, 8, 1),
    ]
    triangles = np.array([[vertices[i] for i in f] for f in faces])
    for _ in range(subdivisions):
        a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
        ab, bc, ca = (a + b) / 2, (b + c) / 2, (c + a) / 2
        triangles = np.concatenate([np.stack(f, axis=1) for f in ((a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca))])
    corners = triangles.reshape(-1, 3)
    return corners / np.linalg.norm(corners, axis=1, keepdims=True)


_OCTAHEDRON_TRIANGLES, _OCTAHEDRON_EDGES = _octahedron()
_SPHERE = _icosphere(1)


def _rgba(colors: np.ndarray, count: int, alpha: float = 1.0) -> np.ndarray:
    """Repeat per-item colours ``(b, 3)`` for ``count`` vertices each: (b * count, 4)."""
    rgba = np.concatenate([colors, np.full((len(colors), 1), alpha)], axis=1)
    return np.repeat(rgba, count, axis=0)


def _joint_spheres(heads: np.ndarray, tails: np.ndarray, lengths: np.ndarray):
    """Joint markers of bones with ``heads`` and ``tails`` (b, 3) and ``lengths`` (b,): a sphere
    of radius 0.07 * length at every head and 0.05 * length at every tail, one per joint.

    Where a child's head meets its parent's tail the two spheres are concentric, so only the
    larger one can show: the others are dropped (a chain of b bones draws about b + 1 spheres,
    not 2b). Returns centres (j, 3) and radii (j,).
    """
    centres = np.concatenate([heads, tails])
    radius = np.concatenate([0.07 * lengths, 0.05 * lengths])
    scale = max(float(np.max(np.abs(centres))), 1.0)
    keys = np.round(centres / (1e-9 * scale)).astype(np.int64)
    _, first, group = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    largest = np.zeros(len(first))
    np.maximum.at(largest, group.reshape(-1), radius)
    return centres[first], largest


def _bone_overlay(pose: Pose, colors: np.ndarray, style: str, axes: bool):
    """Overlay geometry of a pose: (triangles (k, 10), lines (l, 10)) float64."""
    lengths = pose.lengths
    keep = lengths > 1e-12
    heads, tails, q = pose.heads[keep], pose.tails[keep], pose.orientations[keep]
    lengths, colors = lengths[keep], colors[keep]
    b = len(lengths)
    triangles, lines = [], []
    if b:
        centres, radius = _joint_spheres(heads, tails, lengths)
        corners = centres[:, None, :] + radius[:, None, None] * _SPHERE[None]
        normals = np.broadcast_to(_SPHERE, corners.shape)
        triangles.append(
            np.concatenate(
                [
                    corners.reshape(-1, 3),
                    normals.reshape(-1, 3),
                    _rgba(np.tile(_JOINT_COLOR, (len(centres), 1)), len(_SPHERE)),
                ],
                axis=1,
            )
        )
        if style == "octahedral":
            k = len(_OCTAHEDRON_TRIANGLES)
            local = _OCTAHEDRON_TRIANGLES[None, :, :3] * lengths[:, None, None]
            qs = np.repeat(q[:, None, :], k, axis=1)
            points = heads[:, None, :] + quat.rotate(local, qs)
            normals = quat.rotate(np.broadcast_to(_OCTAHEDRON_TRIANGLES[None, :, 3:], local.shape), qs)
            triangles.append(np.concatenate([points.reshape(-1, 3), normals.reshape(-1, 3), _rgba(colors, k)], axis=1))
            e = len(_OCTAHEDRON_EDGES)
            edges = heads[:, None, :] + quat.rotate(
                _OCTAHEDRON_EDGES[None] * lengths[:, None, None], np.repeat(q[:, None, :], e, axis=1)
            )
            lines.append(
                np.concatenate(
                    [edges.reshape(-1, 3), np.zeros((b * e, 3)), _rgba(np.tile(_EDGE_COLOR, (b, 1)), e, 0.8)], axis=1
                )
            )
        else:
            segments = np.stack([heads, tails], axis=1).reshape(-1, 3)
            lines.append(np.concatenate([segments, np.zeros((2 * b, 3)), _rgba(colors, 2)], axis=1))
        if axes:
            local = np.eye(3)[None] * (0.3 * lengths)[:, None, None]
            ends = heads[:, None, :] + quat.rotate(local, np.repeat(q[:, None, :], 3, axis=1))
            starts = np.repeat(heads[:, None, :], 3, axis=1)
            segments = np.stack([starts, ends], axis=2).reshape(-1, 3)
            colours = np.repeat(np.tile(_AXIS_COLORS, (b, 1)), 2, axis=0)
            lines.append(
                np.concatenate([segments, np.zeros((len(segments), 3)), colours, np.ones((len(segments), 1))], axis=1)
            )
    return _stack(triangles), _stack(lines)


def _world_axes(length: float) -> np.ndarray:
    ends = np.eye(3) * length
    segments = np.stack([np.zeros((3, 3)), ends], axis=1).reshape(-1, 3)
    return np.concatenate([segments, np.zeros((6, 3)), _rgba(_AXIS_COLORS, 2)], axis=1)


def _stack(parts: list) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros((0, 10))


# -------------------------------------------------------------------- the renderer
def _positive_int(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {value!r}")
    return int(value)


def _check_bone_count(n: int, method: str) -> None:
    if n > MAX_BONES:
        first, second = _BONE_ARRAYS[method]
        raise ValueError(
            f"the skinning shader holds at most MAX_BONES = {MAX_BONES} bones (uniform arrays "
            f"{first}[{MAX_BONES}] and {second}[{MAX_BONES}]), but this skeleton has {n} bones"
        )


def _check_method(method) -> None:
    if method not in GPU_SKINNING_METHODS:
        raise ValueError(
            f"method: unknown skinning method {method!r} for the GPU; choose one of {GPU_SKINNING_METHODS}"
        )


def _as_pose(pose, what: str = "pose") -> Pose:
    if isinstance(pose, Skeleton):
        return pose.forward_kinematics()
    if isinstance(pose, Pose):
        return pose
    raise TypeError(f"{what}: expected a skinlab.Pose or Skeleton, got {type(pose).__name__}")


def _binding_pose(binding: Binding, pose) -> Pose:
    pose = binding.bind_pose if pose is None else _as_pose(pose)
    if pose.names != binding.names:
        raise ValueError(
            f"pose: its {pose.n_bones} bones {list(pose.names)[:4]}... differ from the bound skeleton's "
            f"{binding.n_bones} bones {list(binding.names)[:4]}...; bind again after editing bones"
        )
    return pose


_SPHERES: weakref.WeakKeyDictionary[Binding, tuple] = weakref.WeakKeyDictionary()
_SPHERES_LOCK = threading.Lock()


def _framing_sphere(binding: Binding):
    """Centre (3,) and radius of the sphere :meth:`Renderer.camera_for` frames, cached."""
    key = _fingerprint(binding)
    with _SPHERES_LOCK:
        cached = _SPHERES.get(binding)
    if cached is not None and cached[0] == key:
        return cached[1], cached[2]
    points = np.concatenate([binding.mesh.positions, binding.bind_pose.heads, binding.bind_pose.tails])
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    radius = max(float(np.sqrt(np.max(np.sum((points - centre) ** 2, axis=1)))), 1e-9)
    with _SPHERES_LOCK:
        _SPHERES[binding] = (key, centre, radius)
    return centre, radius


def _bone_uniforms(binding: Binding, pose: Pose, method: str) -> tuple:
    """The two bone uniform arrays of ``method`` (:data:`_BONE_ARRAYS`), float32, padded to
    :data:`MAX_BONES` with identity transforms.

    ``"lbs"``: world orientations ``(MAX_BONES, 4)`` (w-first) and heads ``(MAX_BONES, 3)``;
    ``"dqs"``: the real and dual parts ``(MAX_BONES, 4)`` each of
    :func:`skinlab.dqs.bone_dual_quaternions`.
    """
    n = pose.n_bones
    if method == "dqs":
        dual_quaternions = np.zeros((MAX_BONES, 8), dtype=np.float32)
        dual_quaternions[:, 0] = 1.0
        dual_quaternions[:n] = bone_dual_quaternions(binding.bind_pose, pose)
        return np.ascontiguousarray(dual_quaternions[:, :4]), np.ascontiguousarray(dual_quaternions[:, 4:])
    rotations = np.zeros((MAX_BONES, 4), dtype=np.float32)
    positions = np.zeros((MAX_BONES, 3), dtype=np.float32)
    rotations[:, 0] = 1.0
    rotations[:n] = quat.normalize(pose.orientations)
    positions[:n] = pose.heads
    return rotations, positions


def _color_spec(color, binding: Binding | None):
    """(mode, rgba, weight bone index) for a ``color`` argument."""
    if isinstance(color, str):
        if color == "influence":
            return (_COLOR_INFLUENCE, _PLAIN_COLOR, -1) if binding is not None else (_COLOR_UNIFORM, _PLAIN_COLOR, -1)
        if color == "plain":
            return _COLOR_UNIFORM, _PLAIN_COLOR, -1
        raise ValueError(
            f"color: unknown colour mode {color!r}; use 'influence', 'plain', ('weight', bone) or an RGB tuple"
        )
    if isinstance(color, tuple) and len(color) == 2 and color[0] == "weight":
        if binding is None:
            raise ValueError("color: ('weight', bone) needs a Binding; a bare mesh has no weights")
        bone = color[1]
        if isinstance(bone, str):
            if bone not in binding.names:
                raise KeyError(f"color: no bone called {bone!r}; bones are {list(binding.names)}")
            index = binding.names.index(bone)
        else:
            index = _positive_int(bone, "color bone")
            if not 0 <= index < binding.n_bones:
                raise ValueError(f"color: bone index {index} out of range 0..{binding.n_bones - 1}")
        return _COLOR_WEIGHT, _PLAIN_COLOR, index
    try:
        rgba = np.asarray(color, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        raise TypeError(f"color: expected a colour mode or an RGB(A) tuple, got {color!r}") from None
    if rgba.shape not in ((3,), (4,)) or not np.all((rgba >= 0) & (rgba <= 1)):
        raise ValueError(f"color: an RGB(A) colour needs 3 or 4 numbers in 0..1, got {color!r}")
    rgba = np.append(rgba, 1.0) if len(rgba) == 3 else rgba
    return _COLOR_UNIFORM, tuple(float(c) for c in rgba), -1


def _background(background) -> tuple:
    try:
        rgba = np.asarray(background, dtype=np.float64).ravel()
    except (TypeError, ValueError):
        raise TypeError(f"background: expected an RGB(A) tuple, got {background!r}") from None
    if rgba.shape not in ((3,), (4,)) or not np.all((rgba >= 0) & (rgba <= 1)):
        raise ValueError(f"background: needs 3 or 4 numbers in 0..1, got {background!r}")
    return tuple(float(c) for c in (np.append(rgba, 1.0) if len(rgba) == 3 else rgba))


class Renderer:
    """Offscreen OpenGL renderer running the thesis's skinning shader.

    Parameters
    ----------
    width, height : int
        Image size in pixels.
    samples : int
        MSAA samples per pixel for antialiasing (0 or 1: none).
    backend : str, optional
        moderngl standalone backend; default ``"egl"`` on Linux (no display needed), the
        platform default elsewhere.

    Raises
    ------
    RuntimeError
        If no OpenGL 3.3 context can be made; the message says what to install.

    Notes
    -----
    All OpenGL calls run on a thread this renderer owns, so every method may be called from
    any thread. GPU buffers are kept per Binding or Mesh (released when it is garbage
    collected), so re-rendering the same binding in new poses only uploads the bone uniforms.
    Edit a binding's arrays in place only with :meth:`clear_cache` afterwards.

    A closed mesh wound counter-clockwise seen from outside (every edge shared by two
    triangles in opposite directions, positive volume) is drawn with back-face culling, which
    makes frames ~3x faster on llvmpipe; other meshes are drawn two-sided.

    Examples
    --------
    >>> with Renderer(256, 256) as renderer:                       # doctest: +SKIP
    ...     image = renderer.render(binding, skeleton.forward_kinematics())
    >>> image.shape                                                # doctest: +SKIP
    (256, 256, 4)
    """

    def __init__(self, width: int = 512, height: int = 512, samples: int = 4, backend: str | None = None):
        width = _positive_int(width, "width")
        height = _positive_int(height, "height")
        samples = _positive_int(samples, "samples")
        if not (1 <= width <= 16384 and 1 <= height <= 16384):
            raise ValueError(f"width, height: must be 1..16384 pixels, got {width} x {height}")
        if samples < 0:
            raise ValueError(f"samples: must be >= 0, got {samples}")
        self._width, self._height, self._samples = width, height, samples
        self._worker = _GLThread(f"skinlab-gl-{id(self):x}")
        try:
            self._state = self._worker.call(_GLState, width, height, samples, backend)
        except BaseException:
            self._worker.stop()
            raise
        self._closed = False
        self._lock = threading.Lock()
        self._finalizer = weakref.finalize(self, _shutdown, self._worker, self._state)

    # ----------------------------------------------------------------- lifecycle
    def close(self) -> None:
        """Release the OpenGL context and stop the GL thread (idempotent)."""
        with self._lock:
            self._closed = True
        self._finalizer()

    def __enter__(self) -> Renderer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def closed(self) -> bool:
        """True after :meth:`close`."""
        return self._closed

    def _call(self, fn, *args):
        if self._closed:
            raise RuntimeError("this Renderer is closed")
        return self._worker.call(fn, *args)

    def __repr__(self) -> str:
        state = "closed" if self._closed else f"{self._samples}x MSAA"
        return f"Renderer({self._width} x {self._height}, {state})"

    # ---------------------------------------------------------------- properties
    @property
    def width(self) -> int:
        """Image width in pixels."""
        return self._width

    @property
    def height(self) -> int:
        """Image height in pixels."""
        return self._height

    @property
    def samples(self) -> int:
        """MSAA samples per pixel."""
        return self._samples

    @property
    def info(self) -> dict:
        """OpenGL vendor, renderer and version strings of the context."""
        return self._call(lambda: {k: self._state.ctx.info[k] for k in ("GL_VENDOR", "GL_RENDERER", "GL_VERSION")})

    def run_in_context(self, fn):
        """Run ``fn(ctx)`` with the moderngl context on the GL thread and return its result.

        For experiments with raw moderngl (release what ``fn`` makes, in a later call). A GL
        error left behind by ``fn`` raises RuntimeError.
        """
        return self._call(self._state.run, fn)

    def cache_info(self) -> dict:
        """``{"entries": GPU meshes held, "uploads": vertex data uploaded so far}`` (one upload per
        Mesh, and per Binding and skinning method on its first use)."""
        return self._call(self._state.stats)

    def clear_cache(self) -> None:
        """Release all cached GPU buffers (after editing a binding's arrays in place)."""
        self._call(self._state.clear_cache)

    # ----------------------------------------------------------------- cameras
    def camera_for(
        self, obj, azimuth: float = 20.0, elevation: float = 10.0, fov: float = 35.0, margin: float | None = None
    ) -> Camera:
        """The camera :meth:`render` uses when ``camera`` is None, for this image size.

        Parameters
        ----------
        obj : Binding, Mesh, Skeleton or Pose
            A binding is framed by a sphere around its rest mesh and bind pose (centred on
            their box, through the farthest vertex), so the view stays put while posing and
            bent limbs stay in view; a mesh by its box; a skeleton or pose by the box of its
            joints.
        azimuth, elevation, fov : float
            See :meth:`Camera.frame`.
        margin : float, optional
            See :meth:`Camera.frame`; default 1.2 for a binding's sphere, 1.1 for boxes.

        Returns
        -------
        Camera
        """
        aspect = self._width / self._height
        if isinstance(obj, Binding):
            centre, radius = _framing_sphere(obj)
            return Camera.frame_sphere(
                centre,
                radius,
                azimuth=azimuth,
                elevation=elevation,
                fov=fov,
                aspect=aspect,
                margin=1.2 if margin is None else margin,
            )
        if isinstance(obj, Mesh):
            lower, upper = obj.bounds()
        else:
            pose = _as_pose(obj, "obj")
            if pose.n_bones == 0:
                raise ValueError("obj: the skeleton has no bones")
            joints = np.concatenate([pose.heads, pose.tails])
            lower, upper = joints.min(axis=0), joints.max(axis=0)
            pad = 0.1 * max(float(np.max(upper - lower)), 1e-6)
            lower, upper = lower - pad, upper + pad
        return Camera.frame(
            lower,
            upper,
            azimuth=azimuth,
            elevation=elevation,
            fov=fov,
            aspect=aspect,
            margin=1.1 if margin is None else margin,
        )

    # ------------------------------------------------------------------ render
    def render(
        self,
        obj,
        pose=None,
        camera: Camera | None = None,
        color="influence",
        wireframe=False,
        show_bones=False,
        show_axes: bool = False,
        background=(1.0, 1.0, 1.0, 1.0),
        lighting: bool = True,
        antialias: bool = True,
        method: str = "lbs",
    ) -> np.ndarray:
        """Draw a skinned mesh, a mesh or a skeleton.

        Parameters
        ----------
        obj : Binding, Mesh, Skeleton or Pose
            A Binding is skinned on the GPU into ``pose``; a Mesh is drawn as it is (rest
            pose); a Skeleton or Pose draws its bones only.
        pose : Pose or Skeleton, optional
            For a Binding: the pose (forward kinematics of the bound skeleton, or the skeleton
            itself); None = the bind pose. Ignored for a Mesh; for a Skeleton it replaces the
            skeleton's own pose.
        camera : Camera, optional
            None frames ``obj`` automatically (:meth:`camera_for`).
        color : str, tuple
            ``"influence"``: every bone a colour from :func:`bone_colors`, blended by each
            vertex's weights (the thesis's influence zones); ``("weight", bone)``: heat map
            (:data:`WEIGHT_RAMP`) of one bone's weight, by name or index; ``"plain"``: a
            neutral clay; or an RGB(A) tuple in 0..1. A bare Mesh has no weights and draws
            ``"influence"`` as ``"plain"``.
        wireframe : bool or "only"
            True draws the triangle edges over the surface; ``"only"`` draws just the edges,
            coloured by ``color``.
        show_bones : bool or str
            True or ``"octahedral"``: bones as octahedra with joint spheres; ``"lines"``: as
            lines with joint spheres. Drawn through the mesh (X-ray). Skeletons always show
            their bones.
        show_axes : bool
            Draw the world axes at the origin (X red, Y green, Z blue) and, with bones, every
            bone's local axes at its head.
        background : tuple
            RGB or RGBA in 0..1; alpha 0 gives a transparent background.
        lighting : bool
            False draws the colours unshaded (exact false colours for analysis).
        antialias : bool
            True uses the renderer's MSAA samples; False draws one sample per pixel, which
            is 2-4x faster on a software rasteriser (llvmpipe): use it for frames during an
            interaction and antialias the final one.
        method : {"lbs", "dqs"}
            How a Binding is skinned on the GPU (:data:`GPU_SKINNING_METHODS`): ``"lbs"``,
            linear blend skinning as in the thesis (``skinning.glsl``), or ``"dqs"``, dual
            quaternion skinning (``skinning_dqs.glsl``; Kavan et al. 2007), which keeps a
            twisted limb's thickness. The same as ``skinlab.skin(binding, pose, method=...)``.
            Ignored for a Mesh or a Skeleton.

        Returns
        -------
        numpy.ndarray, shape (height, width, 4), uint8
            RGBA, top row first, straight alpha.
        """
        _check_method(method)
        if wireframe not in (False, True, "only"):
            raise ValueError(f"wireframe: expected True, False or 'only', got {wireframe!r}")
        if show_bones is True:
            show_bones = "octahedral"
        if show_bones not in (False, "octahedral", "lines"):
            raise ValueError(f"show_bones: expected True, False, 'octahedral' or 'lines', got {show_bones!r}")
        clear = _background(background)
        binding = obj if isinstance(obj, Binding) else None
        surface = None
        overlay_pose = None
        if binding is not None:
            _check_bone_count(binding.n_bones, method)
            posed = _binding_pose(binding, pose)
            mode, rgba, bone = _color_spec(color, binding)
            surface = _Surface(binding, method, _bone_uniforms(binding, posed, method), mode, rgba, bone, _WIRE_COLOR)
            overlay_pose = posed if show_bones else None
        elif isinstance(obj, Mesh):
            mode, rgba, bone = _color_spec(color, None)
            surface = _Surface(obj, None, None, mode, rgba, bone, _WIRE_COLOR)
        else:
            overlay_pose = _as_pose(obj if pose is None else pose, "obj")
            show_bones = show_bones or "octahedral"
            if isinstance(color, str) and color == "influence":
                mode, rgba, bone = _COLOR_INFLUENCE, _PLAIN_COLOR, -1
            else:
                mode, rgba, bone = _color_spec(color, None)
        if surface is not None and wireframe == "only":
            custom = mode == _COLOR_UNIFORM and not isinstance(color, str)
            surface.wire_color = rgba if custom else _WIRE_ONLY_PLAIN
        if camera is None:
            camera = self.camera_for(obj)
        elif not isinstance(camera, Camera):
            raise TypeError(f"camera: expected a skinlab.Camera, got {type(camera).__name__}")
        triangles, lines = np.zeros((0, 10)), np.zeros((0, 10))
        if overlay_pose is not None:
            triangles, lines = _bone_overlay(
                overlay_pose, self._bone_palette(overlay_pose, mode, bone), show_bones, show_axes
            )
        if show_axes:
            lines = np.concatenate([lines, _world_axes(0.12 * camera.distance)])
        right, up, back = camera.basis
        key = -0.6 * right + 0.7 * up + 0.45 * back
        fill = 0.75 * right + 0.05 * up + 0.45 * back
        frame = _Frame(
            surface=surface,
            draw_surface=wireframe != "only",
            wireframe=bool(wireframe),
            lighting=bool(lighting),
            triangles=triangles,
            lines=lines,
            overlay_depth=_OVERLAY_DEPTH if surface is not None else 1.0,
            view=camera.view_matrix(),
            projection=_FLIP_Y @ camera.projection_matrix(self._width / self._height),
            eye=camera.eye,
            key=key / np.linalg.norm(key),
            fill=fill / np.linalg.norm(fill),
            clear=(clear[0] * clear[3], clear[1] * clear[3], clear[2] * clear[3], clear[3]),
            unpremultiply=clear[3] < 1.0,
            antialias=bool(antialias),
        )
        return self._call(self._state.render, frame)

    @staticmethod
    def _bone_palette(pose: Pose, mode: int, bone: int) -> np.ndarray:
        if mode == _COLOR_INFLUENCE:
            return 0.8 * bone_colors(pose.n_bones)
        colors = np.tile(_BONE_GREY, (pose.n_bones, 1))
        if mode == _COLOR_WEIGHT:
            colors[bone] = WEIGHT_RAMP[-1]
        return colors

    # ----------------------------------------------------------- GPU skinning
    def skin_on_gpu(self, binding: Binding, pose=None, method: str = "lbs"):
        """Skin on the GPU with the drawing shader's skinning function and read the result back.

        Parameters
        ----------
        binding : Binding
        pose : Pose or Skeleton, optional
            None = the bind pose.
        method : {"lbs", "dqs"}
            ``"lbs"`` runs ``skinVertex`` (``skinning.glsl``), ``"dqs"`` runs
            ``skinVertexDqs`` (``skinning_dqs.glsl``).

        Returns
        -------
        positions : numpy.ndarray, shape (n, 3), float32
        normals : numpy.ndarray, shape (n, 3), float32
            x, y, z world coordinates exactly as the GPU computed them by transform
            feedback, in float32 (the conventions: float32 on the GPU, float64 in the numpy
            references); equal to ``skinlab.skin(binding, pose, method=method)`` to float32
            rounding. Cast with ``.astype(np.float64)`` before accumulating further maths.
        """
        _check_method(method)
        if not isinstance(binding, Binding):
            raise TypeError(f"binding: expected a skinlab.Binding, got {type(binding).__name__}")
        _check_bone_count(binding.n_bones, method)
        bones = _bone_uniforms(binding, _binding_pose(binding, pose), method)
        return self._call(self._state.skin, binding, method, bones)


def _shutdown(worker: _GLThread, state: _GLState) -> None:
    try:
        worker.call(state.release)
    finally:
        worker.stop()


# ------------------------------------------------------------------- image files
def _check_image(image) -> np.ndarray:
    image = np.asarray(image)
    if image.dtype != np.uint8:
        raise TypeError(f"image: expected a uint8 array, got dtype {image.dtype}")
    if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] not in (1, 3, 4)) or 0 in image.shape:
        raise ValueError(f"image: expected shape (h, w), (h, w, 3) or (h, w, 4), got {image.shape}")
    return image[..., 0] if image.ndim == 3 and image.shape[2] == 1 else image


def encode_image(image, format: str = "png", quality: int = 90, dpi: float | None = None) -> bytes:
    """Encode an image as PNG or JPEG bytes (e.g. for an ``ipywidgets.Image``).

    Parameters
    ----------
    image : numpy.ndarray, shape (h, w), (h, w, 3) or (h, w, 4), uint8
        Top row first.
    format : {"png", "jpeg"}
        JPEG has no alpha: a transparent image is composited over white.
    quality : int
        JPEG quality 1..95.
    dpi : float, optional
        Resolution stored in the file's metadata.

    Returns
    -------
    bytes
    """
    from PIL import Image

    image = _check_image(image)
    format = format.lower()
    if format == "jpg":
        format = "jpeg"
    if format not in ("png", "jpeg"):
        raise ValueError(f"format: expected 'png' or 'jpeg', got {format!r}")
    if format == "jpeg" and image.ndim == 3 and image.shape[2] == 4:
        alpha = image[..., 3:4].astype(np.float32) / 255.0
        image = np.rint(image[..., :3] * alpha + 255.0 * (1.0 - alpha)).astype(np.uint8)
    options = {"dpi": (dpi, dpi)} if dpi is not None else {}
    if format == "jpeg":
        options["quality"] = int(quality)
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buffer, format=format.upper(), **options)
    return buffer.getvalue()


def save_png(image, path) -> Path:
    """Write an image to a PNG file atomically (temporary file, then rename).

    Parameters
    ----------
    image : numpy.ndarray, shape (h, w), (h, w, 3) or (h, w, 4), uint8
    path : str or os.PathLike

    Returns
    -------
    pathlib.Path
    """
    return atomic_write_bytes(path, encode_image(image, "png"))


def save_figure_image(image, path, dpi: float = 300) -> Path:
    """Save a rendered image for a document, atomically, with its print resolution.

    Parameters
    ----------
    image : numpy.ndarray, shape (h, w, 3) or (h, w, 4), uint8
    path : str or os.PathLike
        ``.png`` (keeps alpha), ``.jpg``/``.jpeg`` (over white), or ``.pdf``/``.svg``/``.eps``
        (the pixels embedded by matplotlib, at ``dpi``: the page is ``w / dpi`` inches wide).
    dpi : float
        Dots per inch.

    Returns
    -------
    pathlib.Path
    """
    image = _check_image(image)
    path = Path(path)
    dpi = float(dpi)
    if not (math.isfinite(dpi) and dpi > 0):
        raise ValueError(f"dpi: must be a positive number, got {dpi}")
    suffix = path.suffix.lower()
    if suffix == ".png":
        return atomic_write_bytes(path, encode_image(image, "png", dpi=dpi))
    if suffix in (".jpg", ".jpeg"):
        return atomic_write_bytes(path, encode_image(image, "jpeg", quality=95, dpi=dpi))
    if suffix in (".pdf", ".svg", ".eps"):
        from matplotlib.figure import Figure

        height, width = image.shape[:2]
        figure = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        figure.figimage(image, resize=False)
        buffer = io.BytesIO()
        figure.savefig(buffer, format=suffix[1:], dpi=dpi, transparent=True)
        return atomic_write_bytes(path, buffer.getvalue())
    raise ValueError(f"path: unsupported file type {suffix!r}; use .png, .jpg, .jpeg, .pdf, .svg or .eps")
