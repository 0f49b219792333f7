"""Offscreen OpenGL rendering with the thesis's skinning vertex shader (thesis section 3.4).

:class:`Renderer` draws a :class:`~skinlab.Binding` in a pose, an unbound :class:`~skinlab.Mesh`
or a bare skeleton into a numpy image, with the GLSL shaders in the top-level ``shaders/``
folder (shipped in the wheel as ``skinlab/shaders``; :mod:`skinlab.render.shaders`). The
skinning itself happens on the GPU, in ``skinning.glsl`` (linear blend skinning,
``method="lbs"``), ``skinning_dqs.glsl`` (dual quaternion skinning, ``method="dqs"``) or
``skinning_palette.glsl`` (linear blend skinning with a mat4 matrix palette, ``method="palette"``),
exactly as the numpy :func:`skinlab.skin`; :meth:`Renderer.skin_on_gpu` reads the GPU's
result back with transform feedback to prove it. Each method is one descriptor in
:data:`skinlab.render.methods.GPU_METHODS` (its GLSL file, uniforms, packer and vertex layout).

One frame, step by step: :meth:`Renderer.render` checks its arguments and builds, on the
caller's thread, the surface request (the bone uniforms from :mod:`skinlab.render.uniforms`,
the colour mode), the overlay request (bones, joints, axes from :mod:`skinlab.render.overlay`)
and the lights; the GL thread (:mod:`skinlab.render._gl`) draws them and reads the pixels back.
All OpenGL work runs on that one thread: an OpenGL context is current on one thread only, and
JupyterLab >= 4.4 runs widget callbacks on other (subshell) threads. The public methods may be
called from any thread; they hand the work to that thread and wait.

Images are numpy ``(height, width, 4)`` uint8 arrays, RGBA, top row first, straight (not
premultiplied) alpha.
"""

from __future__ import annotations

import threading
import weakref

import numpy as np

from skinlab.core.binding import Binding
from skinlab.core.mesh import Mesh
from skinlab.core.morph import MorphTargets
from skinlab.core.skeleton import Pose, Skeleton
from skinlab.core.skinning import require_rigid
from skinlab.core.validation import as_float_array, check_instance, check_int
from skinlab.render import _engine
from skinlab.render._gl import (
    COLOR_INFLUENCE,
    COLOR_UNIFORM,
    COLOR_WEIGHT,
    Frame,
    GLState,
    GLThread,
    Surface,
)
from skinlab.render.camera import Camera
from skinlab.render.colors import WEIGHT_RAMP, bone_colors
from skinlab.render.images import encode_image, save_figure_image, save_png
from skinlab.render.methods import gpu_method
from skinlab.render.morph import morph_weights
from skinlab.render.overlay import Overlay, bone_overlay, world_axes
from skinlab.render.shaders import load_shader, shader_dir
from skinlab.render.uniforms import MAX_BONES, pack_palette

# Besides Renderer, the names that lived in this module before it was split: notebooks and
# other layers still import them from here. Their homes are skinlab.render.{colors, images,
# shaders, uniforms}, all re-exported by skinlab.render.
__all__ = [
    "Renderer",
    "MAX_BONES",
    "bone_colors",
    "encode_image",
    "load_shader",
    "save_figure_image",
    "save_png",
    "shader_dir",
]

_PLAIN_COLOR = (0.80, 0.76, 0.72, 1.0)
_WIRE_COLOR = (0.08, 0.09, 0.12, 0.3)
_WIRE_ONLY_PLAIN = (0.20, 0.22, 0.28, 1.0)
_BONE_GREY = np.array([0.84, 0.85, 0.88])
_OVERLAY_DEPTH = 0.1
_MAX_SIZE = 16384
# Frames are drawn upside down so that glReadPixels, which starts at the bottom row, returns
# the top row first without another copy.
_FLIP_Y = np.diag([1.0, -1.0, 1.0, 1.0])
_WIREFRAMES = (False, True, "only")
_CLOSED = "this Renderer is closed"
_BONE_STYLES = (False, True, "octahedral", "lines")


# ------------------------------------------------------------------ argument checks
def _check_method(method) -> str | None:
    return None if method is None else gpu_method(method).name


def _method_for(method: str | None, binding: Binding, pose: Pose, morph=None) -> str:
    """``method``, or for ``None`` the default: ``"lbs"``, the thesis's shader, unless the bind
    pose or ``pose`` has a linear part (an affine glTF rig), which only ``"palette"`` follows, or
    there are morph targets, which only ``"palette"`` applies."""
    if method is not None:
        return method
    return "lbs" if binding.bind_pose.rigid and pose.rigid and morph is None else "palette"


def _morph_request(obj, targets, weights):
    """``(MorphTargets, weights (MAX_MORPH_TARGETS,) float32)`` for a Binding with morph targets, else None."""
    if targets is None:
        if weights is not None:
            raise ValueError("morph_weights: given without morph_targets")
        return None
    check_instance(targets, "morph_targets", MorphTargets)
    if not isinstance(obj, Binding) or obj.n_vertices != targets.n_vertices:
        raise ValueError("morph_targets: they move the vertices of a Binding with as many vertices as they have")
    return targets, morph_weights(targets, weights)


def _as_pose(pose, what: str = "pose") -> Pose:
    check_instance(pose, what, (Pose, Skeleton))
    return pose.forward_kinematics() if isinstance(pose, Skeleton) else pose


def _binding_pose(binding: Binding, pose) -> Pose:
    pose = binding.bind_pose if pose is None else _as_pose(pose)
    if pose.names != binding.names:
        raise ValueError(
            f"pose: its {pose.n_bones} bones {list(pose.names)[:4]}... differ from the bound skeleton's "
            f"{binding.n_bones} bones {list(binding.names)[:4]}...; bind again after editing bones"
        )
    return pose


def _bone_uniforms(binding: Binding, pose: Pose, method: str) -> tuple:
    """The bone uniform arrays of ``method``, packed by its descriptor
    (:data:`~skinlab.render.methods.GPU_METHODS`); the shaders of rigid motions (the quaternions
    of ``"lbs"``, ``"dqs"``) refuse a pose with a linear part."""
    gpu = gpu_method(method)
    if gpu.rigid_only:
        require_rigid(f"the GPU's {method!r} shader (a quaternion per bone)", binding.bind_pose, pose, '"palette"')
    return gpu.pack(pose, binding.bind_pose)


def _rgba(value, name: str) -> tuple:
    """An RGB(A) colour in 0..1 as an RGBA tuple of floats."""
    rgba = as_float_array(value, name).ravel()
    if rgba.shape not in ((3,), (4,)) or not np.all((rgba >= 0) & (rgba <= 1)):
        raise ValueError(f"{name}: an RGB(A) colour needs 3 or 4 numbers in 0..1, got {value!r}")
    return tuple(float(c) for c in (np.append(rgba, 1.0) if len(rgba) == 3 else rgba))


def _color_spec(color, binding: Binding | None):
    """(mode, rgba, weight bone index) for a ``color`` argument."""
    if isinstance(color, str):
        if color not in ("influence", "plain"):
            raise ValueError(
                f"color: unknown colour mode {color!r}; use 'influence', 'plain', ('weight', bone) or an RGB tuple"
            )
        if color == "influence" and binding is not None:
            return COLOR_INFLUENCE, _PLAIN_COLOR, -1
        return COLOR_UNIFORM, _PLAIN_COLOR, -1
    if isinstance(color, tuple) and len(color) == 2 and color[0] == "weight":
        if binding is None:
            raise ValueError("color: ('weight', bone) needs a Binding; a bare mesh has no weights")
        bone = color[1]
        if isinstance(bone, str):
            if bone not in binding.names:
                raise KeyError(f"color: no bone called {bone!r}; bones are {list(binding.names)}")
            return COLOR_WEIGHT, _PLAIN_COLOR, binding.names.index(bone)
        return COLOR_WEIGHT, _PLAIN_COLOR, check_int(bone, "color bone", low=0, high=binding.n_bones - 1)
    return COLOR_UNIFORM, _rgba(color, "color"), -1


_SPHERES: weakref.WeakKeyDictionary[Binding, tuple] = weakref.WeakKeyDictionary()
_SPHERES_LOCK = threading.Lock()


def _framing_sphere(binding: Binding):
    """Centre (3,) and radius of the sphere :meth:`Renderer.camera_for` frames, cached per
    Binding (immutable, so the sphere never goes stale; the entry goes with the binding)."""
    with _SPHERES_LOCK:
        cached = _SPHERES.get(binding)
    if cached is not None:
        return cached
    points = np.concatenate([binding.mesh.positions, binding.bind_pose.heads, binding.bind_pose.tails])
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    radius = max(float(np.sqrt(np.max(np.sum((points - centre) ** 2, axis=1)))), 1e-9)
    centre.flags.writeable = False
    with _SPHERES_LOCK:
        _SPHERES[binding] = (centre, radius)
    return centre, radius


def _shutdown(worker: GLThread, state: GLState) -> None:
    """Release ``state`` after the calls already queued and stop its thread (one step: no call
    can come between the release and the end)."""
    worker.stop(state.release)


# -------------------------------------------------------------------- the renderer
class Renderer:
    """Offscreen OpenGL renderer running the thesis's skinning shader.

    Parameters
    ----------
    width, height : int
        Image size in pixels, 1..16384.
    samples : int
        MSAA samples per pixel for antialiasing (0 or 1: none), at most what the OpenGL
        implementation supports.
    backend : str, optional
        moderngl standalone backend; default ``"egl"`` on Linux (no display needed), the
        platform default elsewhere (:func:`skinlab.render.probe.create_context`).

    Raises
    ------
    TypeError
        A size or ``samples`` is not an integer.
    ValueError
        A size or ``samples`` is out of range.
    RuntimeError
        If no OpenGL 3.3 context can be made; the message says what to install
        (:data:`skinlab.render.probe.GL_INSTALL_HINT`).

    Notes
    -----
    All OpenGL calls run on a thread this renderer owns, so every method may be called from
    any thread. GPU buffers are kept per Binding or Mesh (released when it is garbage
    collected), so re-rendering the same binding in new poses only uploads the bone uniforms.
    Bindings and meshes are immutable (read-only arrays), so the buffers cannot go stale.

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
        width = check_int(width, "width", low=1, high=_MAX_SIZE)
        height = check_int(height, "height", low=1, high=_MAX_SIZE)
        samples = check_int(samples, "samples", low=0)
        if backend is not None:
            check_instance(backend, "backend", str)
        self._width, self._height, self._samples = width, height, samples
        self._worker = GLThread(f"skinlab-gl-{id(self):x}", _CLOSED)
        try:
            self._state = self._worker.call(GLState, width, height, samples, backend)
        except BaseException:
            self._worker.stop()
            raise
        self._closed = False
        self._lock = threading.Lock()
        self._finalizer = weakref.finalize(self, _shutdown, self._worker, self._state)

    # ----------------------------------------------------------------- lifecycle
    def close(self) -> None:
        """Release the OpenGL context and stop the GL thread (idempotent).

        Safe while other threads render: the calls already handed to the GL thread finish
        first, and every call after ``close`` (from any thread) raises ``RuntimeError("this
        Renderer is closed")``.
        """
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
            raise RuntimeError(_CLOSED)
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
        """Release every cached GPU buffer now, to free GPU memory (e.g. between very large meshes).

        Not needed for correctness: Bindings and Meshes are immutable, and their buffers are
        released anyway when they are garbage collected.
        """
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
        method: str | None = None,
        morph_targets=None,
        morph_weights=None,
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
            ``"influence"``: every bone a colour from :func:`~skinlab.render.colors.bone_colors`, blended by each
            vertex's weights (the thesis's influence zones); ``("weight", bone)``: heat map
            (:data:`~skinlab.render.colors.WEIGHT_RAMP`) of one bone's weight, by name or index; ``"plain"``: a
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
        method : str, optional
            How a Binding is skinned on the GPU, a name in :data:`skinlab.render.methods.GPU_METHODS`
            (the same as :data:`skinlab.SKINNING_METHODS`): ``"lbs"``,
            linear blend skinning as in the thesis (``skinning.glsl``), or ``"dqs"``, dual
            quaternion skinning (``skinning_dqs.glsl``; Kavan et al. 2007), which keeps a
            twisted limb's thickness, or ``"palette"``, linear blend skinning from one rest
            position per vertex and a ``mat4`` per bone (``skinning_palette.glsl``). The same
            as ``skinlab.skin(binding, pose, method=...)``. Default ``None``: ``"lbs"``, or
            ``"palette"`` for a pose with a linear part (an affine glTF rig, which the
            quaternion shaders refuse) or with morph targets. Ignored for a Mesh or a Skeleton.
        morph_targets : MorphTargets, optional
            The bound mesh's morph targets (:attr:`skinlab.Rig.morph_targets`), applied to the rest
            vertices on the GPU before the bones (``shaders/morph.glsl``; the ``"palette"`` method).
        morph_weights : array_like, shape (T,), optional
            Their weights; default the targets' defaults.

        Returns
        -------
        numpy.ndarray, shape (height, width, 4), uint8
            RGBA, top row first, straight alpha.
        """
        _check_method(method)
        if wireframe not in _WIREFRAMES:
            raise ValueError(f"wireframe: expected True, False or 'only', got {wireframe!r}")
        if show_bones not in _BONE_STYLES:
            raise ValueError(f"show_bones: expected True, False, 'octahedral' or 'lines', got {show_bones!r}")
        clear = _rgba(background, "background")
        morph = _morph_request(obj, morph_targets, morph_weights)
        surface, posed, mode, bone = self._surface_request(obj, pose, color, wireframe, method, morph)
        if surface is None:  # a skeleton always shows its bones
            show_bones = show_bones or True
        if camera is None:
            camera = self.camera_for(obj)
        check_instance(camera, "camera", Camera)
        overlay = self._overlay_request(posed if show_bones else None, mode, bone, show_bones, show_axes, camera)
        frame = self._frame(surface, camera, clear, antialias, overlay, wireframe=wireframe, lighting=lighting)
        return self._call(self._state.render, frame)

    def _frame(self, surface, camera: Camera, clear: tuple, antialias, overlay=None, wireframe=False, lighting=True):
        """The :class:`Frame` of one image: ``surface`` (or None) seen by ``camera`` on ``clear`` (RGBA)."""
        key, fill = self._lights(camera)
        return Frame(
            surface=surface,
            draw_surface=wireframe != "only",
            wireframe=bool(wireframe),
            lighting=bool(lighting),
            overlay=Overlay() if overlay is None else overlay,
            overlay_depth=_OVERLAY_DEPTH if surface is not None else 1.0,
            view=camera.view_matrix(),
            projection=_FLIP_Y @ camera.projection_matrix(self._width / self._height),
            eye=camera.eye,
            key=key,
            fill=fill,
            clear=(clear[0] * clear[3], clear[1] * clear[3], clear[2] * clear[3], clear[3]),
            unpremultiply=clear[3] < 1.0,
            antialias=bool(antialias),
        )

    @staticmethod
    def _surface_request(obj, pose, color, wireframe, method: str, morph=None):
        """What to draw of ``obj``: (Surface or None, the pose of its bones or None, colour mode,
        weight bone). A Binding is skinned into ``pose``, a Mesh drawn as it is, a Skeleton or
        Pose has no surface, only bones."""
        if isinstance(obj, Binding):
            posed = _binding_pose(obj, pose)
            mode, rgba, bone = _color_spec(color, obj)
            method = _method_for(method, obj, posed, morph)
            bones = _bone_uniforms(obj, posed, method)
            surface = Surface(obj, gpu_method(method), bones, mode, rgba, bone, _WIRE_COLOR, morph)
        elif isinstance(obj, Mesh):
            posed = None
            mode, rgba, bone = _color_spec(color, None)
            surface = Surface(obj, None, None, mode, rgba, bone, _WIRE_COLOR)
        else:
            posed = _as_pose(obj if pose is None else pose, "obj")
            if isinstance(color, str) and color == "influence":
                return None, posed, COLOR_INFLUENCE, -1
            mode, _, bone = _color_spec(color, None)
            return None, posed, mode, bone
        if wireframe == "only":
            custom = mode == COLOR_UNIFORM and not isinstance(color, str)
            surface.wire_color = rgba if custom else _WIRE_ONLY_PLAIN
        return surface, posed, mode, bone

    @staticmethod
    def _overlay_request(
        pose: Pose | None, mode: int, bone: int, show_bones, show_axes: bool, camera: Camera
    ) -> Overlay:
        """The overlay: the bones of ``pose`` (None: none) in the colour mode's palette, and
        with ``show_axes`` the world axes."""
        overlay = Overlay()
        if pose is not None:
            style = "lines" if show_bones == "lines" else "octahedral"
            overlay = bone_overlay(pose, _bone_palette(pose, mode, bone), style, show_axes)
        if show_axes:
            overlay = overlay + world_axes(0.12 * camera.distance)
        return overlay

    @staticmethod
    def _lights(camera: Camera) -> tuple[np.ndarray, np.ndarray]:
        """Unit directions (3,) towards the key light (upper left, in front) and the fill light
        (right), fixed to the camera so every view is lit alike."""
        right, up, back = camera.basis
        key = -0.6 * right + 0.7 * up + 0.45 * back
        fill = 0.75 * right + 0.05 * up + 0.45 * back
        return key / np.linalg.norm(key), fill / np.linalg.norm(fill)

    # ----------------------------------------------------------- GPU skinning
    def skin_on_gpu(
        self, binding: Binding, pose=None, method: str | None = None, morph_targets=None, morph_weights=None
    ):
        """Skin on the GPU with the drawing shader's skinning function and read the result back.

        Parameters
        ----------
        binding : Binding
        pose : Pose or Skeleton, optional
            None = the bind pose.
        method : str, optional
            A name in :data:`skinlab.render.methods.GPU_METHODS`: ``"lbs"`` runs ``skinVertex``
            (``skinning.glsl``), ``"dqs"`` runs ``skinVertexDqs`` (``skinning_dqs.glsl``),
            ``"palette"`` the ``mat4`` palette
            (``skinning_palette.glsl``), with the uniforms of
            :func:`~skinlab.render.uniforms.pack_lbs`, :func:`~skinlab.render.uniforms.pack_dqs`
            or :func:`~skinlab.render.uniforms.pack_palette`. Default ``None``: as in
            :meth:`render`.
        morph_targets, morph_weights
            As in :meth:`render`: morph targets moved on the GPU first.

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
        check_instance(binding, "binding", Binding)
        posed = _binding_pose(binding, pose)
        morph = _morph_request(binding, morph_targets, morph_weights)
        method = _method_for(method, binding, posed, morph)
        bones = _bone_uniforms(binding, posed, method)
        return self._call(self._state.skin, binding, gpu_method(method), bones, morph)

    # ------------------------------------------------- the GPU as engines use it
    def skin_with_compute(self, binding: Binding, pose=None):
        """Pre-skin with the compute shader (``skin_compute.comp``) and read its buffer back.

        Parameters
        ----------
        binding : Binding
        pose : Pose or Skeleton, optional
            None = the bind pose.

        Returns
        -------
        positions, normals : numpy.ndarray, shape (n, 3), float32
            The matrix palette's blend (normals by the inverse transpose), equal to
            ``skinlab.skin(binding, pose, method="palette")`` to float32 rounding.
        """
        check_instance(binding, "binding", Binding)
        (palette,) = pack_palette(_binding_pose(binding, pose), binding.bind_pose)
        return self._call(_engine.read_pre_skinned, self._state, binding, palette)

    def render_views(
        self,
        binding: Binding,
        pose,
        cameras,
        *,
        pre_skin: bool = True,
        color=_PLAIN_COLOR,
        background=(1.0, 1.0, 1.0, 1.0),
        antialias: bool = True,
    ) -> list:
        """Draw one skinned pose from several cameras: skinned once by a compute shader, or in every draw.

        Parameters
        ----------
        binding : Binding
        pose : Pose or Skeleton or None
            None = the bind pose.
        cameras : sequence of Camera
        pre_skin : bool
            ``True``: ``skin_compute.comp`` skins the vertices once into a buffer that every view
            draws as a plain mesh. ``False``: the palette's vertex shader skins them in each draw.
        color, background, antialias
            An RGB(A) surface colour and the rest as in :meth:`render`.

        Returns
        -------
        list of numpy.ndarray, shape (height, width, 4), uint8
            One image per camera; the two paths give the same images.
        """
        check_instance(binding, "binding", Binding)
        posed = _binding_pose(binding, pose)
        (palette,) = pack_palette(posed, binding.bind_pose)
        surface = Surface(
            binding, gpu_method("palette"), (palette,), COLOR_UNIFORM, _rgba(color, "color"), -1, _WIRE_COLOR
        )
        clear = _rgba(background, "background")
        frames = [self._frame(surface, check_instance(c, "cameras", Camera), clear, antialias) for c in cameras]
        if not pre_skin:
            return [self._call(self._state.render, frame) for frame in frames]
        return self._call(_engine.render_pre_skinned_views, self._state, binding, palette, frames)

    def render_crowd(
        self,
        binding: Binding,
        poses,
        offsets,
        camera: Camera | None = None,
        *,
        instanced: bool = True,
        color=_PLAIN_COLOR,
        background=(1.0, 1.0, 1.0, 1.0),
        antialias: bool = True,
    ) -> np.ndarray:
        """Draw a crowd: the bound mesh once per pose, each moved by its offset, in one draw call or one per character.

        Parameters
        ----------
        binding : Binding
        poses : sequence of Pose or Skeleton
            One pose per character (e.g. one clip sampled at different phases).
        offsets : array_like, shape (N, 3)
            Each character's translation, world space.
        camera : Camera, optional
            None frames every character.
        instanced : bool
            ``True``: one draw call of N instances (``crowd.vert``, the N palettes in one bone
            texture). ``False``: N draw calls, each after uploading its own palette.
        color, background, antialias
            As in :meth:`render_views`.

        Returns
        -------
        numpy.ndarray, shape (height, width, 4), uint8
            The same image either way.
        """
        check_instance(binding, "binding", Binding)
        offsets = as_float_array(offsets, "offsets", last_dim=3, ndim=2)
        if len(offsets) != len(poses) or len(poses) == 0:
            raise ValueError(f"offsets: expected one (3,) offset per pose, got {len(offsets)} for {len(poses)} poses")
        palettes = np.concatenate(
            [_moved_palette(binding, _binding_pose(binding, p), o) for p, o in zip(poses, offsets)]
        )
        if camera is None:
            lower, upper = binding.mesh.bounds()
            camera = Camera.frame(lower + offsets.min(axis=0), upper + offsets.max(axis=0), margin=1.1)
        check_instance(camera, "camera", Camera)
        surface = Surface(binding, None, None, COLOR_UNIFORM, _rgba(color, "color"), -1, _WIRE_COLOR)
        frame = self._frame(surface, camera, _rgba(background, "background"), antialias)
        return self._call(_engine.render_crowd_frame, self._state, binding, palettes, frame, bool(instanced))


def _moved_palette(binding: Binding, pose: Pose, offset: np.ndarray) -> np.ndarray:
    """The pose's bone-texture palette (b, 4, 4) with the translation ``offset`` baked in (column-major rows)."""
    (palette,) = pack_palette(pose, binding.bind_pose)
    translate = np.eye(4, dtype=np.float32)
    translate[:3, 3] = offset
    return palette @ translate.T  # (T M)^T = M^T T^T


def _bone_palette(pose: Pose, mode: int, bone: int) -> np.ndarray:
    """Bone colours (b, 3): the influence palette, or grey with the weight view's bone in red."""
    if mode == COLOR_INFLUENCE:
        return 0.8 * bone_colors(pose.n_bones)
    colors = np.tile(_BONE_GREY, (pose.n_bones, 1))
    if mode == COLOR_WEIGHT:
        colors[bone] = WEIGHT_RAMP[-1]
    return colors
