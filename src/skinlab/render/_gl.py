"""The OpenGL side of the renderer: its thread, the context's state, GPU buffers and layouts.

An OpenGL context is current on one thread only, and JupyterLab >= 4.4 runs widget callbacks
on other (subshell) threads, so everything here runs on one :class:`GLThread` per renderer.
:class:`~skinlab.render.renderer.Renderer` prepares a :class:`Frame` on the caller's thread
(numpy only) and hands it to :meth:`GLState.render` on the GL thread.
"""

from __future__ import annotations

import ctypes
import functools
import queue
import threading
import weakref
from concurrent.futures import Future
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from skinlab.core.binding import Binding
from skinlab.render.colors import WEIGHT_RAMP, bone_colors
from skinlab.render.methods import GpuMethod
from skinlab.render.morph import pack_morph_targets
from skinlab.render.overlay import INSTANCE_FLOATS, UNIT_MESHES, Overlay
from skinlab.render.probe import create_context
from skinlab.render.shaders import ShaderError, compile_program
from skinlab.render.uniforms import MAX_BONES

__all__ = [
    "COLOR_INFLUENCE",
    "COLOR_UNIFORM",
    "COLOR_WEIGHT",
    "Frame",
    "GLState",
    "GLThread",
    "Surface",
    "overlay_vertex_array",
    "unbind_context",
]

COLOR_INFLUENCE, COLOR_WEIGHT, COLOR_UNIFORM = 0, 1, 2
"""The ``colorMode`` values of ``skin.vert``: blended bone colours, one bone's weight, one colour."""

_BLEND_ALPHA = ("SRC_ALPHA", "ONE_MINUS_SRC_ALPHA", "ONE", "ONE_MINUS_SRC_ALPHA")
_INSTANCE_BYTES = 4 * INSTANCE_FLOATS * 64  # initial instance buffer per unit mesh; it grows (orphan) when needed


# ----------------------------------------------------------------------- GL thread
class GLThread:
    """One thread that runs submitted callables in order (it owns the OpenGL context).

    A call is queued, and the thread told to stop, under one lock: once :meth:`stop` has
    queued its last call and the end of the queue, no call can follow them, so every call
    queued before runs (none waits forever) and every later one raises ``RuntimeError`` with
    ``closed_message`` (none runs on a released context).

    Parameters
    ----------
    name : str
        The thread's name.
    closed_message : str
        The ``RuntimeError`` of a call after :meth:`stop`.
    """

    def __init__(self, name: str, closed_message: str = "skinlab's OpenGL thread has stopped"):
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._lock = threading.Lock()
        self._stopping = False
        self._closed_message = closed_message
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
        """Run ``fn(*args)`` on the thread, wait, and return its result or raise its error.

        Parameters
        ----------
        fn : callable
        *args
            Its arguments.

        Returns
        -------
        object
            What ``fn`` returned. Called from the GL thread itself, ``fn`` runs at once.
        """
        if threading.get_ident() == self._thread.ident:
            return fn(*args)
        future: Future = Future()
        with self._lock:
            if self._stopping or not self._thread.is_alive():
                raise RuntimeError(self._closed_message)
            self._queue.put((future, fn, args))
        return future.result()

    def stop(self, last=None) -> None:
        """Run the calls already queued, then ``last()`` if given, and end the thread.

        Waits for the thread (up to 10 s) unless called on it, and raises what ``last`` raised.
        Every later :meth:`call` raises ``RuntimeError``; a second ``stop`` only waits (its
        ``last`` is not run).
        """
        final: Future | None = None
        with self._lock:
            if not self._stopping:
                self._stopping = True
                if last is not None:
                    final = Future()
                    self._queue.put((final, last, ()))
                self._queue.put(None)
        if threading.get_ident() != self._thread.ident:
            self._thread.join(timeout=10)
            if final is not None and final.done():
                final.result()


@functools.cache
def _egl():
    """libEGL through ctypes, or ``None`` where there is none (macOS, Windows, no Mesa)."""
    try:
        egl = ctypes.CDLL("libEGL.so.1")
    except OSError:
        return None
    egl.eglGetCurrentContext.restype = ctypes.c_void_p
    egl.eglGetCurrentDisplay.restype = ctypes.c_void_p
    egl.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
    egl.eglMakeCurrent.restype = ctypes.c_uint
    egl.eglReleaseThread.restype = ctypes.c_uint
    return egl


def unbind_context() -> None:
    """Make no EGL context current on this thread and release the thread's EGL state.

    moderngl's ``Context.release`` destroys an EGL context but leaves it current, and EGL frees
    a destroyed context only once no thread has it current; a thread that ends with it current
    keeps it (about 2-3 MB of Mesa state per renderer, 3 GB over 300 renderers). Does nothing
    where no EGL context is current (other backends, no libEGL).
    """
    egl = _egl()
    if egl is None or not egl.eglGetCurrentContext():
        return
    egl.eglMakeCurrent(egl.eglGetCurrentDisplay(), None, None, None)
    egl.eglReleaseThread()


# ------------------------------------------------------------------ scene requests
@dataclass
class Surface:
    """What to draw of a mesh, prepared on the caller's thread.

    Attributes
    ----------
    source : Binding or Mesh
        Whose GPU buffers are used (uploaded on first use, then cached).
    method : GpuMethod or None
        Skinning method of a Binding (:mod:`skinlab.render.methods`); None for a Mesh.
    bones : tuple of numpy.ndarray or None
        The method's float32 bone uniform arrays, in the order of its ``uniforms``.
    color_mode : int
        :data:`COLOR_INFLUENCE`, :data:`COLOR_WEIGHT` or :data:`COLOR_UNIFORM`.
    color : tuple of float
        RGBA in 0..1 of :data:`COLOR_UNIFORM`.
    weight_bone : int
        The bone of :data:`COLOR_WEIGHT` (-1 otherwise).
    wire_color : tuple of float
        RGBA of the wireframe.
    morph : tuple or None
        ``(MorphTargets, weights (MAX_MORPH_TARGETS,) float32)`` moving the rest vertices first
        (:mod:`skinlab.render.morph`), or None.
    """

    source: object
    method: GpuMethod | None
    bones: tuple | None
    color_mode: int
    color: tuple
    weight_bone: int
    wire_color: tuple
    morph: tuple | None = None


@dataclass
class Frame:
    """Everything one image needs, prepared on the caller's thread (numpy only).

    Attributes
    ----------
    surface : Surface or None
        The mesh to draw, if any.
    draw_surface, wireframe, lighting, antialias : bool
        Draw the filled triangles, their edges, shade them, use the MSAA framebuffer.
    overlay : Overlay
        Bones, joints and axes: instances of the unit meshes (:mod:`skinlab.render.overlay`).
    overlay_depth : float
        Fraction of the depth range the overlay keeps (< 1 draws it through the mesh).
    view, projection : numpy.ndarray, shape (4, 4)
        Camera matrices (column vectors); the projection is flipped upside down.
    eye, key, fill : numpy.ndarray, shape (3,)
        The camera position and unit directions towards the two lights, world space.
    clear : tuple of float
        Background RGBA, premultiplied.
    unpremultiply : bool
        Divide the read pixels by their alpha (a transparent background).
    """

    surface: Surface | None
    draw_surface: bool
    wireframe: bool
    lighting: bool
    overlay: Overlay
    overlay_depth: float
    view: np.ndarray
    projection: np.ndarray
    eye: np.ndarray
    key: np.ndarray
    fill: np.ndarray
    clear: tuple
    unpremultiply: bool
    antialias: bool


# -------------------------------------------------------------------- GPU buffers
class _Entry:
    """GPU buffers of one Binding or Mesh (immutable: their arrays are read-only, so the
    buffers never go stale; they are released when the object is garbage collected).

    ``vertex_arrays[method]`` is the (drawing, transform feedback) pair of vertex arrays for
    one :class:`~skinlab.render.methods.GpuMethod`, ``vertex_arrays[None]`` a Mesh's (drawing,
    None); a Binding's vertex data for a method is uploaded when that method is first used.
    ``extras`` holds the GL objects of other paths (:mod:`skinlab.render._engine`) by name,
    released with the rest.
    """

    def __init__(self, ref, n_vertices, closed, index_buffer):
        self.ref = ref
        self.n_vertices = n_vertices
        self.closed = closed
        self.index_buffer = index_buffer
        self.buffers: list = []
        self.vertex_arrays: dict = {}
        self.feedback_out: list = []
        self.extras: dict = {}

    def release(self) -> None:
        vaos = [vao for pair in self.vertex_arrays.values() for vao in pair if vao is not None]
        for obj in (*self.extras.values(), *vaos, *self.feedback_out, *self.buffers, self.index_buffer):
            obj.release()


_MORPH_UNIT = 7
"""The texture unit of the morph offsets (the bone textures count up from 0)."""


class _MorphTexture:
    """The offsets texture of one MorphTargets object (kept with it, so a new object is uploaded afresh)."""

    def __init__(self, ctx, targets):
        self.source = targets
        self.packed = pack_morph_targets(targets)
        height, width = self.packed.data.shape[:2]
        self.texture = ctx.texture((width, height), 4, self.packed.data.tobytes(), dtype="f4")

    def release(self) -> None:
        self.texture.release()


def overlay_vertex_array(ctx, program, vertices, instances):
    """A vertex array drawing instances of one of the overlay's unit meshes.

    Parameters
    ----------
    ctx : moderngl.Context
    program : moderngl.Program
        Compiled from ``overlay.vert``.
    vertices : moderngl.Buffer
        The unit mesh's vertices, float32: position, normal, RGBA (10 floats each).
    instances : moderngl.Buffer
        Its instances, float32: offset, rotation, scale, RGBA (:data:`~skinlab.render.overlay.INSTANCE_FLOATS`
        floats each).

    Returns
    -------
    moderngl.VertexArray
    """
    return ctx.vertex_array(
        program,
        [
            (vertices, "3f 3f 4f", "in_position", "in_normal", "in_color"),
            (instances, "3f 4f 1f 4f/i", "in_offset", "in_rotation", "in_scale", "in_tint"),
        ],
    )


class _UnitMesh:
    """GPU buffers of one overlay unit mesh: its vertices (static), its instances (rewritten
    every frame) and the vertex array drawing them."""

    def __init__(self, ctx, program, vertices: np.ndarray, lines: bool, moderngl):
        self.mode = moderngl.LINES if lines else moderngl.TRIANGLES
        self.vertices = ctx.buffer(vertices.astype(np.float32).tobytes())
        self.instances = ctx.buffer(reserve=_INSTANCE_BYTES, dynamic=True)
        self.vao = overlay_vertex_array(ctx, program, self.vertices, self.instances)

    def draw(self, instances: np.ndarray) -> None:
        """Upload ``instances`` (n, INSTANCE_FLOATS) float32 and draw them."""
        if instances.nbytes > self.instances.size:
            self.instances.orphan(2 * instances.nbytes)
        self.instances.write(instances.tobytes())
        self.vao.render(self.mode, instances=len(instances))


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


# ---------------------------------------------------------------------- GL state
class _Switches:
    """The GL state switches of a frame; each is changed only inside :meth:`scoped`.

    :meth:`reset` sets the frame's base state: depth test on with ``<``, no culling, no
    blending (its function set to straight alpha over), filled polygons without offset, lines
    one pixel wide. skinlab's GL code never toggles these by hand.
    """

    BASE = {
        "cull": False,
        "blend": False,
        "depth_func": "<",
        "polygon_offset": (0.0, 0.0),
        "wireframe": False,
        "line_width": 1.0,
    }

    def __init__(self, ctx, moderngl):
        self.ctx, self.moderngl = ctx, moderngl
        self.current: dict = {}

    def reset(self) -> None:
        ctx, mgl = self.ctx, self.moderngl
        ctx.enable_only(mgl.DEPTH_TEST)
        # The projection is flipped upside down (see Renderer.render), which turns the
        # counter-clockwise front faces clockwise on screen.
        ctx.front_face = "cw"
        ctx.cull_face = "back"
        ctx.blend_func = tuple(getattr(mgl, name) for name in _BLEND_ALPHA)
        self.current = {}
        self._apply(self.BASE)

    @contextmanager
    def scoped(self, **changes):
        """Set the given switches (``cull``, ``blend``, ``depth_func``, ``polygon_offset``,
        ``wireframe``, ``line_width``) for the ``with`` block, then restore their previous values."""
        saved = {key: self.current[key] for key in changes}
        self._apply(changes)
        try:
            yield
        finally:
            self._apply(saved)

    def _apply(self, values: dict) -> None:
        ctx, mgl = self.ctx, self.moderngl
        for key, value in values.items():
            if key == "cull":
                (ctx.enable if value else ctx.disable)(mgl.CULL_FACE)
            elif key == "blend":
                (ctx.enable if value else ctx.disable)(mgl.BLEND)
            elif key in ("depth_func", "polygon_offset", "wireframe", "line_width"):
                setattr(ctx, key, value)
            else:
                raise KeyError(f"unknown GL switch {key!r}")
            self.current[key] = value


class GLState:
    """The context and everything made with it; lives on, and is used only by, the GL thread.

    Parameters
    ----------
    width, height : int
        Framebuffer size in pixels.
    samples : int
        MSAA samples (0 or 1: no multisampled framebuffer).
    backend : str, optional
        moderngl standalone backend (:func:`skinlab.render.probe.create_context`).
    """

    def __init__(self, width: int, height: int, samples: int, backend: str | None):
        import moderngl

        self.moderngl = moderngl
        self.ctx = create_context(backend)
        try:
            self._setup(width, height, samples)
        except BaseException:
            self.ctx.release()
            unbind_context()
            raise
        self.check("creating the renderer")

    def _setup(self, width: int, height: int, samples: int) -> None:
        ctx = self.ctx
        if samples > ctx.max_samples:
            raise ValueError(f"samples: this OpenGL supports at most {ctx.max_samples} MSAA samples, got {samples}")
        self.width, self.height = width, height
        self.switches = _Switches(ctx, self.moderngl)
        self.cache: dict[int, _Entry] = {}
        self.dead: list = []
        self.uploads = 0
        self.method_programs: dict[GpuMethod, tuple] = {}
        self.bone_textures: dict[str, object] = {}
        self.programs_by_file: dict[str, object] = {}
        self.mesh_program = compile_program(ctx, "mesh.vert", "surface.frag")
        self.overlay_program = compile_program(ctx, "overlay.vert", "surface.frag")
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
        self.unit_meshes = {
            name: _UnitMesh(ctx, self.overlay_program, vertices, lines, self.moderngl)
            for name, (vertices, lines) in UNIT_MESHES.items()
        }

    # ------------------------------------------------------------------ helpers
    def check(self, what: str) -> None:
        """Raise RuntimeError naming ``what`` if the context's GL error flag is set."""
        error = self.ctx.error
        if error != "GL_NO_ERROR":
            raise RuntimeError(f"OpenGL error {error} while {what}")

    def clear_cache(self) -> None:
        """Release the GPU buffers of every cached Binding and Mesh."""
        for entry in self.cache.values():
            entry.release()
        self.cache.clear()

    def release(self) -> None:
        """Release the buffers, the bone textures and programs, and the context (with it everything
        made in it), and unbind the context from this thread, so that the driver frees it now
        (:func:`unbind_context`)."""
        try:
            self.clear_cache()
            for obj in (*self.bone_textures.values(), *self.programs_by_file.values()):
                obj.release()
            self.bone_textures.clear()
            self.programs_by_file.clear()
        finally:
            self.ctx.release()
            unbind_context()

    def run(self, fn):
        """``fn(ctx)``, then raise if it left a GL error behind."""
        result = fn(self.ctx)
        self.check("running a run_in_context callable")
        return result

    def stats(self) -> dict:
        """``{"entries": cached sources, "uploads": vertex data uploads so far}``."""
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
        """The cached GPU buffers of a Binding or Mesh, uploading its triangles on first use.

        Keyed on the object's identity, checked through a weak reference (a new object may
        reuse a collected one's ``id`` before :meth:`collect` has run).
        """
        self.collect()
        key = id(source)
        entry = self.cache.get(key)
        if entry is not None and entry.ref() is source:
            return entry
        if entry is not None:
            entry.release()
            del self.cache[key]
        entry = self._upload(source, weakref.ref(source, self.dead.append))
        self.cache[key] = entry
        return entry

    def _upload(self, source, ref) -> _Entry:
        ctx = self.ctx
        mesh = source.mesh if isinstance(source, Binding) else source
        ibo = ctx.buffer(_gpu_triangles(mesh.triangles).tobytes())
        entry = _Entry(ref, mesh.n_vertices, _is_closed_outward(mesh.positions, mesh.triangles), ibo)
        if not isinstance(source, Binding):
            data = np.concatenate([mesh.positions, mesh.normals], axis=1).astype(np.float32)
            vbo = ctx.buffer(data.tobytes())
            entry.buffers.append(vbo)
            vao = ctx.vertex_array(
                self.mesh_program, [(vbo, "3f 3f", "in_position", "in_normal")], index_buffer=ibo, index_element_size=4
            )
            entry.vertex_arrays[None] = (vao, None)
            self.uploads += 1
        self.check("uploading a mesh")
        return entry

    def programs(self, method: GpuMethod) -> tuple:
        """The (drawing, transform feedback) programs of ``method``, compiled on its first use:
        ``skin.vert`` and ``skin_feedback.vert`` with the method's GLSL file in the place of
        ``skinning.glsl``."""
        pair = self.method_programs.get(method)
        if pair is None:
            stages = (("skin.vert", "surface.frag", ()), ("skin_feedback.vert", None, ("out_position", "out_normal")))
            compiled = []
            try:
                for vertex, fragment, varyings in stages:
                    compiled.append(
                        compile_program(self.ctx, vertex, fragment, varyings=varyings, includes=method.includes)
                    )
            except ShaderError:
                _ = self.ctx.error  # reading glGetError clears the flag the failed compile left behind
                for program in compiled:
                    program.release()
                raise
            drawing, feedback = compiled
            drawing["boneColor"].write(bone_colors(MAX_BONES).astype(np.float32).tobytes())
            drawing["weightRamp"].write(WEIGHT_RAMP.astype(np.float32).tobytes())
            pair = self.method_programs[method] = (drawing, feedback)
        return pair

    def vertex_arrays(self, source, method: GpuMethod | None):
        """The cached entry of ``source`` and its (drawing, feedback) vertex arrays for ``method``,
        uploading the method's vertex data on first use."""
        entry = self.entry(source)
        pair = entry.vertex_arrays.get(method)
        if pair is None:
            ctx = self.ctx
            drawing, feedback = self.programs(method)
            unused = [name for name in method.attributes if name not in drawing]
            if unused:
                raise ValueError(
                    f"attributes: the {method.name!r} shader has no active inputs {unused} ({method.glsl} must "
                    "declare and use every attribute of its layout)"
                )
            data = np.ascontiguousarray(method.vertex_data(source))
            if data.dtype.itemsize != 4 or len(data) != entry.n_vertices:
                raise ValueError(
                    f"vertex_data: the {method.name!r} method needs ({entry.n_vertices}, k) 4-byte items, "
                    f"got {data.shape} {data.dtype}"
                )
            vbo = ctx.buffer(data.tobytes())
            entry.buffers.append(vbo)
            content = [(vbo, method.layout, *method.attributes)]
            # The feedback program does not colour, so an input only skin.vert uses may be
            # compiled out of it: skip_errors leaves such inputs unbound (the stride stays).
            pair = (
                ctx.vertex_array(drawing, content, index_buffer=entry.index_buffer, index_element_size=4),
                ctx.vertex_array(feedback, content, skip_errors=True),
            )
            entry.vertex_arrays[method] = pair
            self.uploads += 1
            self.check(f"uploading a binding's {method.name} vertex data")
        return entry, pair

    @staticmethod
    def _set(program, name: str, value) -> None:
        uniform = program.get(name, None)
        if uniform is not None:
            if isinstance(value, np.ndarray):
                uniform.write(value.astype(np.float32).tobytes())
            else:
                uniform.value = value

    def camera_uniforms(self, program, frame: Frame) -> None:
        self._set(program, "m_view", frame.view.T.copy())
        self._set(program, "m_proj", frame.projection.T.copy())
        self._set(program, "eyePosition", frame.eye)
        self._set(program, "keyDirection", frame.key)
        self._set(program, "fillDirection", frame.fill)

    def _bones(self, program, method: GpuMethod, bones: tuple) -> None:
        unit = 0
        for name, array in zip(method.uniforms, bones, strict=True):
            data = np.ascontiguousarray(array, dtype=np.float32)
            if name in method.texture_uniforms:
                self.bone_texture(name, data).use(location=unit)
                program[name].value = unit
                unit += 1
            else:
                program[name].write(data.tobytes())

    def morph_uniforms(self, program, entry: _Entry, morph: tuple | None) -> None:
        """Point ``morph.glsl``'s uniforms at ``morph``'s offsets (uploaded once per targets object) and weights."""
        if "morphCount" not in program:
            if morph is not None:
                raise ValueError('morph_targets: this skinning method\'s shader has no morph targets; use "palette"')
            return
        if morph is None:
            program["morphCount"].value = 0
            return
        targets, weights = morph
        held = entry.extras.get("morph")
        if held is None or held.source is not targets:
            if held is not None:
                held.release()
            held = entry.extras["morph"] = _MorphTexture(self.ctx, targets)
        held.texture.use(location=_MORPH_UNIT)
        program["morphOffsets"].value = _MORPH_UNIT
        program["morphCount"].value = targets.n_targets
        program["morphWidth"].value = held.packed.width
        program["morphRows"].value = held.packed.rows
        program["morphNormals"].value = int(held.packed.normals)
        program["morphWeights"].write(weights.tobytes())

    def bone_texture(self, name: str, data: np.ndarray):
        """The RGBA float texture ``name``, four texels per row, one row per bone, holding ``data`` (rows, 4, 4)."""
        rows = len(data)
        if data.shape[1:] != (4, 4) or not 0 < rows <= self.ctx.info["GL_MAX_TEXTURE_SIZE"]:
            raise ValueError(
                f"{name}: a bone texture takes (rows, 4, 4) float32 with 1 to "
                f"{self.ctx.info['GL_MAX_TEXTURE_SIZE']} rows, got {data.shape}"
            )
        texture = self.bone_textures.get(name)
        if texture is None or texture.size != (4, rows):
            if texture is not None:
                texture.release()
            texture = self.ctx.texture((4, rows), 4, dtype="f4")
            texture.filter = (self.moderngl.NEAREST, self.moderngl.NEAREST)
            self.bone_textures[name] = texture
        texture.write(data.tobytes())
        return texture

    # ------------------------------------------------------------------- frames
    def render(self, frame: Frame, draw=None) -> np.ndarray:
        """Draw ``frame`` and read it back.

        Parameters
        ----------
        frame : Frame
        draw : callable, optional
            ``draw(frame)`` in place of drawing ``frame.surface`` (another path's mesh:
            :mod:`skinlab.render._engine`); the overlay is drawn after it either way.

        Returns
        -------
        numpy.ndarray, shape (height, width, 4), uint8
            RGBA, top row first, straight alpha.
        """
        fbo = self.msaa_fbo if frame.antialias and self.msaa_fbo is not None else self.single_fbo
        fbo.use()
        fbo.clear(*frame.clear, depth=1.0)
        self.switches.reset()
        if draw is not None:
            draw(frame)
        elif frame.surface is not None:
            self._draw_mesh(frame)
        self._draw_overlay(frame)
        return self.read(fbo, frame)

    def _draw_mesh(self, frame: Frame) -> None:
        surface = frame.surface
        entry, (vao, _) = self.vertex_arrays(surface.source, surface.method)
        program = self.mesh_program if surface.method is None else self.programs(surface.method)[0]
        self.camera_uniforms(program, frame)
        if surface.method is not None:
            self._bones(program, surface.method, surface.bones)
            self.morph_uniforms(program, entry, surface.morph)
            program["colorMode"].value = surface.color_mode
            program["weightBone"].value = surface.weight_bone
        if frame.draw_surface:
            with self.switches.scoped(cull=entry.closed):
                self._draw_surface(program, vao, frame)
                if frame.wireframe:
                    self._draw_wireframe(program, vao, surface, over_surface=True)
        elif frame.wireframe:
            self._draw_wireframe(program, vao, surface, over_surface=False)

    def _draw_surface(self, program, vao, frame: Frame) -> None:
        """The filled triangles, pushed back a little when a wireframe goes over them."""
        program["color"].value = frame.surface.color
        program["lit"].value = int(frame.lighting)
        with self.switches.scoped(polygon_offset=(1.0, 1.0) if frame.wireframe else (0.0, 0.0)):
            vao.render(self.moderngl.TRIANGLES)

    def _draw_wireframe(self, program, vao, surface: Surface, over_surface: bool) -> None:
        """The triangle edges, blended and unlit: over a surface in its wire colour, alone in
        the surface's colour mode (uniform colours use the wire colour)."""
        if over_surface and surface.method is not None:
            program["colorMode"].value = COLOR_UNIFORM
        program["color"].value = surface.wire_color
        program["lit"].value = 0
        with self.switches.scoped(blend=True, depth_func="<=", wireframe=True):
            vao.render(self.moderngl.TRIANGLES)

    def _draw_overlay(self, frame: Frame) -> None:
        """The overlay's instances: its triangles lit, then its lines blended over them."""
        overlay = frame.overlay
        if not (overlay.triangles or overlay.lines):
            return
        program = self.overlay_program
        self.camera_uniforms(program, frame)
        program["overlayDepth"].value = frame.overlay_depth
        if overlay.triangles:
            program["lit"].value = 1
            with self.switches.scoped(polygon_offset=(1.0, 1.0)):
                for name, instances in overlay.triangles:
                    self.unit_meshes[name].draw(instances)
        if overlay.lines:
            program["lit"].value = 0
            width = max(1.0, 2.0 * self.height / 512.0)
            with self.switches.scoped(blend=True, depth_func="<=", line_width=width):
                for name, instances in overlay.lines:
                    self.unit_meshes[name].draw(instances)

    def read(self, fbo, frame: Frame) -> np.ndarray:
        """Resolve the multisampled framebuffer, read the pixels, undo premultiplied alpha."""
        if fbo is self.msaa_fbo:
            self.ctx.copy_framebuffer(self.resolve_fbo, fbo)
        image = np.empty((self.height, self.width, 4), dtype=np.uint8)
        self.resolve_fbo.read_into(image, components=4, alignment=1)
        self.check("rendering a frame")
        if frame.unpremultiply:
            alpha = image[..., 3:4].astype(np.float32)
            rgb = image[..., :3] * (255.0 / np.maximum(alpha, 1.0))
            image[..., :3] = np.clip(np.rint(rgb), 0, 255).astype(np.uint8)
        return image

    def skin(self, binding: Binding, method: str, bones: tuple, morph: tuple | None = None):
        """Skin ``binding`` with the feedback program of ``method`` and read the result back.

        Parameters
        ----------
        binding : Binding
        method : GpuMethod
        bones : tuple of numpy.ndarray
            The method's packed bone uniforms (:mod:`skinlab.render.uniforms`).
        morph : tuple, optional
            As :attr:`Surface.morph`.

        Returns
        -------
        positions, normals : numpy.ndarray, shape (n, 3), float32
        """
        entry, (_, feedback_vao) = self.vertex_arrays(binding, method)
        n = entry.n_vertices
        if not entry.feedback_out:
            entry.feedback_out = [self.ctx.buffer(reserve=n * 12), self.ctx.buffer(reserve=n * 12)]
        self._bones(self.programs(method)[1], method, bones)
        self.morph_uniforms(self.programs(method)[1], entry, morph)
        # On a surfaceless EGL context transform feedback writes zeros unless a framebuffer
        # is bound, so bind one although nothing is drawn.
        self.resolve_fbo.use()
        feedback_vao.transform(entry.feedback_out, self.moderngl.POINTS, vertices=n)
        captured = np.empty((2, n, 3), dtype=np.float32)
        for buffer, array in zip(entry.feedback_out, captured, strict=True):
            buffer.read_into(array)
        self.check("skinning with transform feedback")
        return captured[0], captured[1]
