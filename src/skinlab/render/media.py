"""Rendered frames of animations and crowds, exported as animated GIF or MP4.

Frames are numpy ``(height, width, 3 or 4)`` uint8 arrays, top row first, as
:meth:`skinlab.render.renderer.Renderer.render` returns them.

* :func:`animation_frames` renders a :class:`~skinlab.SkeletonAnimation` playing on a bound
  mesh; :func:`render_crowd` renders several characters sharing one animation, each at its own
  phase, in one scene (thesis section 2.2: one animation drives many characters);
  :func:`render_skinned` draws a binding skinned on the GPU with linear blend or dual
  quaternion skinning.
* :func:`save_gif` writes an animated GIF with Pillow; :func:`save_mp4` an H.264 MP4 through
  the ``ffmpeg`` binary that the ``imageio-ffmpeg`` package (a dependency) ships
  (:func:`mp4_encoder`), streaming the frames to it (:func:`imageio_ffmpeg.write_frames`;
  :func:`iter_animation_frames` renders them one at a time).
  Both write atomically: a temporary file in the same folder, renamed when complete, with the
  permissions of any other new file (``0o666`` less the umask).
"""

from __future__ import annotations

import io
import itertools
import os
import subprocess
import tempfile
import threading
from pathlib import Path

import numpy as np
from PIL import Image

from skinlab.core._io import atomic_write_bytes
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.binding import Binding
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import as_float_array, check_fps, check_instance, check_int, check_real
from skinlab.render.camera import Camera

__all__ = [
    "mp4_encoder",
    "encoder_status",
    "save_gif",
    "save_mp4",
    "animation_frames",
    "iter_animation_frames",
    "render_crowd",
    "crowd_offsets",
    "render_skinned",
    "crop_to_content",
    "side_by_side",
]


# ------------------------------------------------------------------------- checks
def _check_frame(frame: np.ndarray, k: int, shape=None) -> None:
    """A (h, w, 3|4) uint8 image, of ``shape[:2]``'s size if given; else TypeError/ValueError naming ``frames[k]``."""
    if frame.dtype != np.uint8:
        raise TypeError(f"frames[{k}]: expected a uint8 image, got dtype {frame.dtype}")
    if frame.ndim != 3 or frame.shape[2] not in (3, 4) or 0 in frame.shape:
        raise ValueError(f"frames[{k}]: expected shape (height, width, 3 or 4), got {frame.shape}")
    if shape is not None and frame.shape[:2] != shape[:2]:
        raise ValueError(f"frames[{k}]: size {frame.shape[:2]} differs from the first frame's {shape[:2]}")


def _check_frames(frames) -> list:
    """A non-empty list of same-shape (h, w, 3|4) uint8 arrays."""
    if isinstance(frames, np.ndarray) and frames.ndim == 3:
        raise TypeError("frames: expected a sequence of images, got a single image; wrap it in a list")
    frames = [np.asarray(frame) for frame in frames]
    if not frames:
        raise ValueError("frames: need at least one frame")
    for k, frame in enumerate(frames):
        _check_frame(frame, k, frames[0].shape)
    return frames


def _background_rgb(background) -> np.ndarray:
    rgb = as_float_array(background, "background").reshape(-1)
    if rgb.size not in (3, 4) or not np.all((rgb >= 0) & (rgb <= 1)):
        raise ValueError(f"background: expected an RGB(A) colour with components in 0..1, got {background!r}")
    return rgb[:3]


def _opaque(frame: np.ndarray, background: np.ndarray) -> np.ndarray:
    """RGB uint8: an RGBA frame composited over ``background`` (RGB in 0..1)."""
    if frame.shape[2] == 3:
        return frame
    alpha = frame[..., 3:4].astype(np.float64) / 255.0
    rgb = frame[..., :3] * alpha + 255.0 * background * (1.0 - alpha)
    return np.rint(rgb).astype(np.uint8)


def _output_path(path, suffixes) -> Path:
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise ValueError(f"path: expected a file name ending in {' or '.join(suffixes)}, got {str(path)!r}")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise FileNotFoundError(f"path: folder {str(folder)!r} does not exist")
    return path


# --------------------------------------------------------------------------- GIF
def save_gif(frames, path, fps: float = 12.0, loop: int = 0, background=(1.0, 1.0, 1.0)) -> Path:
    """Write frames as an animated GIF (Pillow), atomically.

    Parameters
    ----------
    frames : sequence of numpy.ndarray, each shape (h, w, 3) or (h, w, 4), uint8
        All the same size. RGBA frames are composited over ``background`` (GIF has no
        partial transparency).
    path : str or os.PathLike
        A ``.gif`` file in an existing folder.
    fps : float
        Frames per second, in (0, MAX_FPS] (:data:`skinlab.core.validation.MAX_FPS`). GIF
        stores delays in hundredths of a second, so the played rate is rounded to that.
    loop : int
        0 repeats forever; any other value is stored as the GIF's loop count.
    background : tuple
        RGB in 0..1 behind transparent pixels.

    Returns
    -------
    pathlib.Path

    Notes
    -----
    Each frame gets its own 256-colour palette. Pillow merges consecutive identical frames
    into one (adding their delays), so a still stretch of an animation becomes one longer
    frame; the playing time stays the same.
    """
    frames = _check_frames(frames)
    fps = check_fps(fps)
    loop = check_int(loop, "loop", low=0)
    path = _output_path(path, (".gif",))
    rgb = _background_rgb(background)
    images = [
        Image.fromarray(_opaque(frame, rgb)).quantize(colors=256, method=Image.Quantize.MEDIANCUT) for frame in frames
    ]
    buffer = io.BytesIO()
    images[0].save(
        buffer,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=max(20, round(1000.0 / fps)),
        loop=loop,
        disposal=1,
    )
    return atomic_write_bytes(path, buffer.getvalue())


# --------------------------------------------------------------------------- MP4
def mp4_encoder():
    """The ``ffmpeg`` executable to encode MP4 with, or None if there is none.

    The binary shipped in the ``imageio-ffmpeg`` wheel, a dependency of skinlab (or the one
    named by the environment variable ``IMAGEIO_FFMPEG_EXE``,
    :func:`imageio_ffmpeg.get_ffmpeg_exe`). None only where the package carries no binary
    (a platform without a wheel) and no ``ffmpeg`` is installed.

    Returns
    -------
    str or None
        Path of the executable.
    """
    import imageio_ffmpeg

    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return None


def encoder_status() -> str:
    """One sentence saying whether MP4 export works here, and how to enable it if not."""
    encoder = mp4_encoder()
    if encoder:
        return f"MP4 export available: ffmpeg at {encoder}"
    return (
        "MP4 export unavailable: the imageio-ffmpeg package carries no ffmpeg binary for this platform "
        "(install ffmpeg, e.g. `apt-get install ffmpeg`); GIF export works without it"
    )


def _video_codec(encoder: str) -> tuple:
    """``(codec, output options)``: H.264 (x264, quality 20) where the encoder has it, else MPEG-4."""
    listing = subprocess.run([encoder, "-hide_banner", "-encoders"], capture_output=True, text=True, check=False)
    if "libx264" in listing.stdout:
        return "libx264", ["-preset", "medium", "-crf", "20"]
    return "mpeg4", ["-q:v", "3"]


def _new_file_mode(path: Path) -> int:
    """The permissions ``path`` keeps when replaced, or a new file's: ``0o666`` less the umask."""
    if path.exists():
        return path.stat().st_mode & 0o7777
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


_ENCODER_LOCK = threading.Lock()


def _start_writer(encoder: str, temporary: str, size: tuple, fps: float):
    """An :func:`imageio_ffmpeg.write_frames` generator on ``encoder``, started (its ffmpeg running)."""
    import imageio_ffmpeg

    codec, options = _video_codec(encoder)
    writer = imageio_ffmpeg.write_frames(
        temporary,
        size,
        fps=fps,
        codec=codec,
        quality=None,
        macro_block_size=1,
        ffmpeg_log_level="error",
        output_params=[*options, "-movflags", "+faststart", "-f", "mp4"],
    )
    with _ENCODER_LOCK:  # write_frames runs get_ffmpeg_exe(), which reads IMAGEIO_FFMPEG_EXE, when started
        previous = os.environ.get("IMAGEIO_FFMPEG_EXE")
        os.environ["IMAGEIO_FFMPEG_EXE"] = encoder
        try:
            writer.send(None)
        finally:
            if previous is None:
                del os.environ["IMAGEIO_FFMPEG_EXE"]
            else:
                os.environ["IMAGEIO_FFMPEG_EXE"] = previous
    return writer


def save_mp4(frames, path, fps: float = 24.0, background=(1.0, 1.0, 1.0), encoder: str | None = None) -> Path:
    """Write frames as an MP4 video with ``ffmpeg``, streaming them, atomically.

    Parameters
    ----------
    frames : iterable of numpy.ndarray, each shape (h, w, 3) or (h, w, 4), uint8
        All the same size; RGBA is composited over ``background``. An odd width or height is
        padded by one pixel of ``background`` (the yuv420p pixel format needs even sizes). Any
        iterable: each frame goes to the encoder as it comes (:func:`imageio_ffmpeg.write_frames`),
        so a generator, e.g. :func:`iter_animation_frames`, is never held in memory whole.
    path : str or os.PathLike
        An ``.mp4`` file in an existing folder.
    fps : float
        Frames per second, in (0, MAX_FPS] (:data:`skinlab.core.validation.MAX_FPS`).
    background : tuple
        RGB in 0..1.
    encoder : str, optional
        The ``ffmpeg`` executable; default :func:`mp4_encoder`.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    RuntimeError
        If there is no encoder (the message says how to get one) or ``ffmpeg`` fails (ffmpeg
        prints its own error on stderr).
    TypeError, ValueError
        A frame that is not a uint8 image of the first one's size (named by its index); the
        file is then not written.

    Notes
    -----
    The video goes to a temporary file in the same folder, renamed over ``path`` when ffmpeg
    has finished, with the permissions a new file gets (``0o666`` less the umask) or those of
    the file it replaces, as every skinlab save.
    """
    fps = check_fps(fps)
    path = _output_path(path, (".mp4",))
    rgb = _background_rgb(background)
    encoder = mp4_encoder() if encoder is None else str(encoder)
    if not encoder:
        raise RuntimeError(encoder_status())
    if isinstance(frames, np.ndarray) and frames.ndim == 3:
        raise TypeError("frames: expected a sequence of images, got a single image; wrap it in a list")
    mode = _new_file_mode(path)
    folder = path.parent if str(path.parent) else Path(".")
    fd, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".mp4", dir=folder)
    os.close(fd)
    try:
        _encode(iter(frames), path, temporary, fps, rgb, encoder)
        if os.path.getsize(temporary) == 0:
            raise RuntimeError(f"ffmpeg could not write {path}: it wrote nothing (its message is on stderr)")
        os.chmod(temporary, mode)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    return path


def _encode(frames, path: Path, temporary: str, fps: float, rgb, encoder: str) -> None:
    """Send each frame, checked and made opaque and even-sized, to a writer on ``temporary`` (for ``path``)."""
    first = next(frames, None)
    if first is None:
        raise ValueError("frames: need at least one frame")
    (first,) = _check_frames([first])
    height, width = first.shape[:2]
    canvas = np.empty((height + height % 2, width + width % 2, 3), dtype=np.uint8)
    canvas[...] = np.rint(255.0 * rgb).astype(np.uint8)
    writer = _start_writer(encoder, temporary, (canvas.shape[1], canvas.shape[0]), fps)
    try:
        for k, frame in enumerate(itertools.chain([first], frames)):
            frame = np.asarray(frame)
            _check_frame(frame, k, first.shape)
            canvas[:height, :width] = _opaque(frame, rgb)
            writer.send(canvas)
    except OSError as exc:
        raise RuntimeError(f"ffmpeg could not write {path}: {' '.join(str(exc).split())}") from exc
    finally:
        writer.close()


# ---------------------------------------------------------------------- rendering
def _check_types(binding, skeleton, animation) -> None:
    check_instance(binding, "binding", Binding)
    check_instance(skeleton, "skeleton", Skeleton)
    check_instance(animation, "animation", SkeletonAnimation)


def iter_animation_frames(
    renderer,
    binding: Binding,
    skeleton: Skeleton,
    animation: SkeletonAnimation,
    times,
    phase: float = 0.0,
    interpolation: str | None = None,
    loop: bool = True,
    camera: Camera | None = None,
    **options,
):
    """Render an animation playing on a bound mesh, one frame per time, as the frames are asked for.

    The parameters are :func:`animation_frames`'s. A generator: ``save_mp4(iter_animation_frames(...),
    path)`` encodes each frame as it is rendered and holds one at a time.

    Yields
    ------
    numpy.ndarray, shape (height, width, 4), uint8
    """
    _check_types(binding, skeleton, animation)
    times = as_float_array(times, "times").reshape(-1)
    camera = renderer.camera_for(binding) if camera is None else camera
    posed = skeleton.copy()
    for time in times:
        animation.apply(posed, float(time), phase=phase, loop=loop, interpolation=interpolation)
        yield renderer.render(binding, posed.forward_kinematics(), camera=camera, **options)


def animation_frames(
    renderer,
    binding: Binding,
    skeleton: Skeleton,
    animation: SkeletonAnimation,
    times,
    phase: float = 0.0,
    interpolation: str | None = None,
    loop: bool = True,
    camera: Camera | None = None,
    **options,
) -> list:
    """Render an animation playing on a bound mesh, one frame per time.

    Parameters
    ----------
    renderer : Renderer
    binding : Binding
        The mesh bound to ``skeleton``.
    skeleton : Skeleton
        The bound skeleton (not modified; a copy is posed).
    animation : SkeletonAnimation
        With the skeleton's bone names.
    times : array_like, shape (n,)
        Seconds.
    phase, interpolation, loop
        As in :meth:`SkeletonAnimation.apply`; the default interpolation is each track's own
        (a glTF file's), else the animation's.
    camera : Camera, optional
        One camera for all frames; default :meth:`Renderer.camera_for` the binding.
    **options
        Passed to :meth:`Renderer.render` (``color``, ``wireframe``, ``show_bones``, ...).

    Returns
    -------
    list of numpy.ndarray, each shape (height, width, 4), uint8
        All the frames; :func:`iter_animation_frames` yields them one by one.
    """
    _check_types(binding, skeleton, animation)
    return list(
        iter_animation_frames(
            renderer, binding, skeleton, animation, times, phase, interpolation, loop, camera, **options
        )
    )


def crowd_offsets(binding: Binding, count: int, spacing: float | None = None, stagger: float = 0.35) -> np.ndarray:
    """Positions of ``count`` characters in a row along X, every other one set back.

    Parameters
    ----------
    binding : Binding
        The character; its rest mesh's width sets the default spacing.
    count : int
        Number of characters (>= 1).
    spacing : float, optional
        Distance between neighbours along X; default 0.75 of the mesh's width.
    stagger : float
        Every second character stands this fraction of the spacing further back (-Z).

    Returns
    -------
    numpy.ndarray, shape (count, 3)
        Offsets added to the skeleton's root position, centred on X = 0.
    """
    count = check_int(count, "count", low=1)
    stagger = check_real(stagger, "stagger")
    lower, upper = binding.mesh.bounds()
    spacing = 0.75 * float(upper[0] - lower[0]) if spacing is None else check_real(spacing, "spacing", positive=True)
    offsets = np.zeros((count, 3))
    offsets[:, 0] = (np.arange(count) - 0.5 * (count - 1)) * spacing
    offsets[1::2, 2] = -stagger * spacing
    return offsets


def render_crowd(
    renderer,
    binding: Binding,
    skeleton: Skeleton,
    animation: SkeletonAnimation,
    time: float,
    phases,
    offsets=None,
    camera: Camera | None = None,
    background=(1.0, 1.0, 1.0, 1.0),
    interpolation: str | None = None,
    **options,
) -> np.ndarray:
    """Several characters sharing one animation, each at its own phase, in one image.

    Each character is the same binding, skinned on the GPU with its own copy of the skeleton
    (posed by ``animation.apply(copy, time, phase)``) and its root moved by its offset. They
    are rendered one by one on a transparent background with one camera and composited from
    the farthest to the nearest.

    Parameters
    ----------
    renderer : Renderer
    binding : Binding
    skeleton : Skeleton
        The bound skeleton (not modified).
    animation : SkeletonAnimation
    time : float
        Seconds.
    phases : array_like, shape (m,)
        Each character's phase, a fraction of the cycle (e.g. ``k / m``).
    offsets : array_like, shape (m, 3), optional
        Each character's root offset; default :func:`crowd_offsets`.
    camera : Camera, optional
        Default: frames the whole crowd's rest meshes, seen from slightly above and aside.
    background : tuple
        RGB(A) in 0..1 of the final image.
    interpolation : str, optional
        As in :meth:`SkeletonAnimation.sample` (default each track's own, else the animation's).
    **options
        Passed to :meth:`Renderer.render` (``color``, ``wireframe``, ...).

    Returns
    -------
    numpy.ndarray, shape (height, width, 4), uint8
    """
    _check_types(binding, skeleton, animation)
    phases = as_float_array(phases, "phases").reshape(-1)
    if phases.size == 0:
        raise ValueError("phases: expected one finite phase per character")
    offsets = crowd_offsets(binding, len(phases)) if offsets is None else as_float_array(offsets, "offsets")
    if offsets.shape != (len(phases), 3):
        raise ValueError(f"offsets: expected shape ({len(phases)}, 3), one per phase, got {offsets.shape}")
    if camera is None:
        lower, upper = binding.mesh.bounds()
        camera = Camera.frame(
            lower + offsets.min(axis=0),
            upper + offsets.max(axis=0),
            azimuth=15.0,
            elevation=12.0,
            aspect=renderer.width / renderer.height,
            margin=1.05,
        )
    order = np.argsort(-np.linalg.norm(offsets + skeleton.root_position - camera.eye, axis=1))
    clear = as_float_array(background, "background").reshape(-1)
    canvas = np.empty((renderer.height, renderer.width, 4))
    canvas[...] = np.append(clear[:3], clear[3] if clear.size == 4 else 1.0) * 255.0
    posed = skeleton.copy()
    for k in order:
        animation.apply(posed, float(time), phase=float(phases[k]), interpolation=interpolation)
        pose = posed.forward_kinematics(root_position=skeleton.root_position + offsets[k])
        layer = renderer.render(binding, pose, camera=camera, background=(0.0, 0.0, 0.0, 0.0), **options)
        alpha = layer[..., 3:4] / 255.0
        canvas[..., :3] = layer[..., :3] * alpha + canvas[..., :3] * (1.0 - alpha)
        canvas[..., 3:] = 255.0 * alpha + canvas[..., 3:] * (1.0 - alpha)
    return np.rint(canvas).astype(np.uint8)


def render_skinned(
    renderer, binding: Binding, pose, method: str | None = None, camera: Camera | None = None, color="plain", **options
) -> np.ndarray:
    """Draw a binding in a pose, skinned on the GPU with linear blend or dual quaternion skinning.

    Parameters
    ----------
    renderer : Renderer
    binding : Binding
    pose : Pose
        Forward kinematics of the bound skeleton.
    method : {"lbs", "dqs", "palette"}, optional
        One of :data:`skinlab.SKINNING_METHODS` (the shaders implement every one); default as in
        :meth:`Renderer.render`.
    camera : Camera, optional
        Default :meth:`Renderer.camera_for` the binding (the same for both methods).
    color : str or tuple
        As in :meth:`Renderer.render`; default ``"plain"`` (shape is what differs).
    **options
        Passed to :meth:`Renderer.render`.

    Returns
    -------
    numpy.ndarray, shape (height, width, 4), uint8
    """
    check_instance(binding, "binding", Binding)
    camera = renderer.camera_for(binding) if camera is None else camera
    return renderer.render(binding, pose, camera=camera, color=color, method=method, **options)


# ------------------------------------------------------------------ image layout
def _content_box(image: np.ndarray):
    differs = np.any(image != image[0, 0], axis=2)
    rows, cols = np.nonzero(differs.any(axis=1))[0], np.nonzero(differs.any(axis=0))[0]
    if rows.size == 0:
        return None
    return rows[0], rows[-1] + 1, cols[0], cols[-1] + 1


def crop_to_content(images, margin: int = 6):
    """Cut away the empty border: everything that looks like the top-left pixel.

    Parameters
    ----------
    images : numpy.ndarray, shape (h, w, c), uint8, or a sequence of them
        Several images (all the same size) are cut by one box, the union of their contents,
        so that images drawn with one camera keep a common scale and position.
    margin : int
        Pixels of border kept around the content.

    Returns
    -------
    numpy.ndarray, shape (h', w', c), uint8, or a list of them
        As given (one image or a list); an image that is all background is returned whole.
    """
    margin = check_int(margin, "margin", low=0)
    single = isinstance(images, np.ndarray) and images.ndim == 3
    stack = [np.asarray(image) for image in ([images] if single else images)]
    if not stack or any(image.ndim != 3 or image.shape != stack[0].shape for image in stack):
        raise ValueError("images: expected one (h, w, c) image or several of the same shape")
    boxes = [box for box in map(_content_box, stack) if box is not None]
    if boxes:
        height, width = stack[0].shape[:2]
        top = max(min(b[0] for b in boxes) - margin, 0)
        bottom = min(max(b[1] for b in boxes) + margin, height)
        left = max(min(b[2] for b in boxes) - margin, 0)
        right = min(max(b[3] for b in boxes) + margin, width)
        stack = [image[top:bottom, left:right] for image in stack]
    return stack[0] if single else stack


def side_by_side(images, gap: int = 0, background=(255, 255, 255, 255)) -> np.ndarray:
    """Images next to each other, vertically centred, on one canvas.

    Parameters
    ----------
    images : sequence of numpy.ndarray, each shape (h_i, w_i, c), uint8
        All with the same number of channels ``c`` (3 or 4).
    gap : int
        Pixels between neighbours.
    background : tuple of int
        Fill colour, ``c`` components in 0..255.

    Returns
    -------
    numpy.ndarray, shape (max h_i, sum w_i + gaps, c), uint8
    """
    gap = check_int(gap, "gap", low=0)
    images = [np.asarray(image) for image in images]
    if not images:
        raise ValueError("images: need at least one image")
    channels = images[0].shape[2]
    height = max(image.shape[0] for image in images)
    width = sum(image.shape[1] for image in images) + gap * (len(images) - 1)
    canvas = np.empty((height, width, channels), dtype=np.uint8)
    canvas[...] = np.asarray(background[:channels], dtype=np.uint8)
    x = 0
    for image in images:
        if image.shape[2] != channels:
            raise ValueError("images: all images need the same number of channels")
        top = (height - image.shape[0]) // 2
        canvas[top : top + image.shape[0], x : x + image.shape[1]] = image
        x += image.shape[1] + gap
    return canvas
