"""The panels' and controls' common bases: observable widget groups, the panel worker, image panels.

- :class:`Observable`: a group of widgets that calls back after any value change;
  :class:`PoseSource` adds a skeleton's pose from its rotations (pose sliders, IK targets);
- :class:`Panel`: the worker thread, status line and export button of every panel;
  :class:`ImagePanel`: a panel showing rendered frames, JPEG while sliders move and PNG once
  they rest;
- helpers: :func:`next_free_path`, :func:`export_path`, :func:`encode_frame`,
  :func:`focused_camera`, :func:`error_html`.

Every panel renders on its own :class:`~skinlab.ui.LatestValueWorker` thread, so a dragged
slider never queues frames: while one frame is drawn, newer slider values replace older ones.
The OpenGL work itself runs on the :class:`~skinlab.render.renderer.Renderer`'s own thread
(JupyterLab >= 4.4 calls widget callbacks on kernel subshell threads, where no OpenGL context
is current).
"""

from __future__ import annotations

import html
import io
import threading
from dataclasses import replace
from pathlib import Path

import ipywidgets as w
import numpy as np

from skinlab.core.binding import Binding
from skinlab.core.skeleton import Pose
from skinlab.core.validation import check_choice, check_instance
from skinlab.render.images import encode_image, save_figure_image
from skinlab.render.pool import shared_renderer
from skinlab.ui._worker import LatestValueWorker

__all__ = [
    "Observable",
    "PoseSource",
    "Panel",
    "ImagePanel",
    "next_free_path",
    "export_path",
    "encode_frame",
    "focused_camera",
    "error_html",
    "JPEG_QUALITY",
]


class Observable:
    """Callbacks without arguments, called after any value change of a group."""

    def __init__(self):
        self._callbacks: list = []
        self._quiet = 0

    def observe(self, callback) -> None:
        """Call ``callback()`` (no arguments) after every change."""
        if not callable(callback):
            raise TypeError(f"callback: expected a callable, got {type(callback).__name__}")
        self._callbacks.append(callback)

    def unobserve(self, callback) -> None:
        """Stop calling ``callback``."""
        self._callbacks = [c for c in self._callbacks if c is not callback]

    def _notify(self, change=None) -> None:
        if self._quiet:
            return
        for callback in list(self._callbacks):
            callback()


class PoseSource(Observable):
    """An :class:`Observable` group that gives a skeleton's relative rotations, and its pose from them.

    Subclasses keep their skeleton (in its bind pose) as ``self._skeleton`` and implement
    :meth:`rotations`.
    """

    def rotations(self) -> np.ndarray:
        """Every bone's current rotation relative to its parent, shape (n_bones, 4), w-first."""
        raise NotImplementedError

    def pose_for(self, rotations) -> Pose:
        """Forward kinematics of the skeleton with the given relative rotations (any thread).

        Parameters
        ----------
        rotations : array_like, shape (n_bones, 4)
            w-first, e.g. from :meth:`rotations`.

        Returns
        -------
        Pose
        """
        skeleton = self._skeleton.copy()
        skeleton.set_rotations(rotations)
        return skeleton.forward_kinematics()

    def pose(self) -> Pose:
        """Forward kinematics of the current :meth:`rotations`."""
        return self.pose_for(self.rotations())


JPEG_QUALITY = 85
"""JPEG quality of the frames the panels send while sliders move."""


def next_free_path(folder, stem: str, suffix: str) -> Path:
    """``folder/stem-001.suffix``, or the first number not yet taken.

    Parameters
    ----------
    folder : str or os.PathLike
        Created if missing.
    stem : str
        File name without number and suffix.
    suffix : str
        With the dot, e.g. ``".png"``.

    Returns
    -------
    pathlib.Path
        Absolute.
    """
    folder = Path(folder).resolve()
    folder.mkdir(parents=True, exist_ok=True)
    number = 1
    while (folder / f"{stem}-{number:03d}{suffix}").exists():
        number += 1
    return folder / f"{stem}-{number:03d}{suffix}"


def export_path(path, folder, stem: str, suffix: str) -> Path:
    """Where an export button writes: ``path`` made absolute, or when None the next free
    ``folder/stem-NNN.suffix`` (:func:`next_free_path`).

    Parameters
    ----------
    path : str or os.PathLike or None
    folder, stem, suffix
        As in :func:`next_free_path`.

    Returns
    -------
    pathlib.Path
        Absolute.
    """
    return next_free_path(folder, stem, suffix) if path is None else Path(path).resolve()


def focused_camera(camera, binding: Binding, focus):
    """``camera`` aimed at ``focus``: None (unchanged), a bone name (its head) or a point (3,)."""
    if focus is None:
        return camera
    if isinstance(focus, str):
        point = binding.bind_pose.heads[binding.bind_pose.index(focus)]
    else:
        point = np.asarray(focus, dtype=np.float64).reshape(3)
    return replace(camera, target=point)


def encode_frame(frame: np.ndarray, fmt: str) -> bytes:
    """Encode a rendered frame for an ``ipywidgets.Image``, fast.

    Parameters
    ----------
    frame : numpy.ndarray, shape (h, w, 4), uint8
        RGBA.
    fmt : {"jpeg", "png"}
        JPEG (quality 85, an opaque frame's RGB, else composited over white) for frames on the
        move; PNG (RGBA, lightest compression) for the sharp frame at rest.

    Returns
    -------
    bytes
    """
    from PIL import Image

    check_choice(fmt, "fmt", ("jpeg", "png"))
    buffer = io.BytesIO()
    if fmt == "png":
        Image.fromarray(frame).save(buffer, format="PNG", compress_level=1)
        return buffer.getvalue()
    if frame.shape[-1] == 4 and frame[..., 3].min() < 255:
        return encode_image(frame, "jpeg", quality=JPEG_QUALITY)
    # libjpeg reads the RGBA pixels in place as RGBX (the opaque alpha byte skipped): no RGB copy
    rgbx = np.ascontiguousarray(frame)
    height, width = rgbx.shape[:2]
    Image.frombuffer("RGBX", (width, height), rgbx, "raw", "RGBX", 0, 1).save(
        buffer, format="JPEG", quality=JPEG_QUALITY
    )
    return buffer.getvalue()


def error_html(text: str) -> str:
    """``text`` escaped, in the panels' red error style (an HTML snippet)."""
    return f"<span style='color:#b00020'>{html.escape(text)}</span>"


def saved_html(paths) -> str:
    """The status line of files written: ``saved`` and each path escaped, as code (an HTML snippet)."""
    return "saved " + ", ".join(f"<code>{html.escape(str(p))}</code>" for p in paths)


class Panel:
    """Worker thread, status line and export button shared by every panel.

    Subclasses implement ``_state()`` (a snapshot of the widget values, taken on the thread
    of the callback), ``_draw(state)`` (runs on the worker) and ``export(path)``, and set
    ``self.widget``; those with ``_sharpens = True`` also ``_sharpen()``, run when the
    sliders have rested for ``idle_delay`` seconds.
    """

    _sharpens = False

    def __init__(self, *, name: str, export_dir, idle_delay: float):
        check_instance(name, "name", str)
        if not name or any(c in name for c in "/\\"):
            raise ValueError(f"name: expected a file-name-safe string, got {name!r}")
        self.name = name
        self.export_dir = Path(export_dir)
        self.status = w.HTML("", layout=w.Layout(min_width="200px"))
        self.export_button = w.Button(
            description="export",
            icon="download",
            tooltip="save the current image to a file",
            layout=w.Layout(width="100px"),
        )
        self.export_button.on_click(self._export_clicked)
        self.widget = None
        self._worker = LatestValueWorker(
            self._draw,
            on_idle=self._sharpen if self._sharpens else None,
            idle_delay=idle_delay,
            on_error=self._report_error,
            name=f"skinlab-{name}",
        )

    # -------------------------------------------------------------- updating
    def update(self, *_ignored) -> None:
        """Schedule a redraw with the current widget values (latest value wins)."""
        if not self._worker.closed:
            self._worker.submit(self._state())

    def wait(self, timeout: float = 30.0) -> bool:
        """Block until the latest values are drawn and the final (sharp) frame is shown.

        Returns
        -------
        bool
            False on timeout.
        """
        return self._worker.wait(timeout)

    def wait_drawn(self, timeout: float = 30.0) -> bool:
        """Block until the latest values are drawn, without waiting for the sharp frame.

        Returns
        -------
        bool
            False on timeout.
        """
        return self._worker.wait_drawn(timeout)

    @property
    def render_count(self) -> int:
        """Frames drawn so far by the worker (coalesced updates are not drawn)."""
        return self._worker.runs

    @property
    def request_count(self) -> int:
        """Redraws requested so far."""
        return self._worker.submitted

    @property
    def last_error(self):
        """The last exception raised while drawing, or None."""
        return self._worker.last_error

    def _report_error(self, exc: BaseException, text: str) -> None:
        self.status.value = error_html(f"{type(exc).__name__}: {exc}")

    def _export_clicked(self, _button) -> None:
        try:
            self.export()
        except Exception as exc:  # shown to the user in the panel, not lost in a log
            self.status.value = error_html(f"export failed: {type(exc).__name__}: {exc}")

    def _announce(self, paths) -> None:
        self.status.value = saved_html(paths)

    def close(self) -> None:
        """Stop the worker thread and close the panel's top-level widget."""
        self._worker.close()
        if self.widget is not None:
            self.widget.close()

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)


class ImagePanel(Panel):
    """A panel showing one or more rendered frames in ``ipywidgets.Image`` widgets.

    While sliders move, the worker renders each new state without antialiasing and sends it as
    JPEG (about 1 ms to encode, a tenth of the bytes of a PNG), so a slider step reaches the
    screen quickly; once the sliders rest for ``idle_delay`` seconds the state is rendered
    again with MSAA and sent as a lossless PNG.
    """

    _sharpens = True

    def __init__(self, n_images: int, renderer, width: int, height: int, **kwargs):
        if renderer is None:
            self.renderer = shared_renderer(width, height)
            self.quick_renderer = shared_renderer(width, height, samples=0)
        else:
            self.renderer = self.quick_renderer = renderer
        width, height = self.renderer.width, self.renderer.height
        super().__init__(**kwargs)
        self.images = [
            w.Image(format="png", layout=w.Layout(width=f"{width}px", height=f"{height}px")) for _ in range(n_images)
        ]
        for image in self.images:
            image.add_class("skinlab-image")
        self._frames: list = []
        self._frame_lock = threading.Lock()
        self._last_state = None
        self.shown_format = "png"

    @property
    def image(self) -> w.Image:
        """The (first) image widget."""
        return self.images[0]

    @property
    def frames(self) -> list:
        """The frames on show: list of ``(height, width, 4)`` uint8 RGBA arrays."""
        with self._frame_lock:
            return list(self._frames)

    def frame(self) -> np.ndarray:
        """The image on show as one ``(height, total width, 4)`` uint8 array (frames side by side)."""
        frames = self.frames
        if not frames:
            raise RuntimeError("nothing has been drawn yet")
        return np.concatenate(frames, axis=1)

    def render(self, state: dict | None = None, quick: bool = False) -> list:
        """Render the frames of a state directly, bypassing the worker.

        Parameters
        ----------
        state : dict, optional
            Default: the current widget values.
        quick : bool
            Use the renderer without antialiasing (what the panel shows while sliders move).

        Returns
        -------
        list of numpy.ndarray, each shape (height, width, 4), uint8
        """
        state = self._state() if state is None else state
        return self._render_frames(state, self.quick_renderer if quick else self.renderer)

    def _draw(self, state: dict) -> None:
        frames = self._render_frames(state, self.quick_renderer)
        self._last_state = state
        self._show(frames, "jpeg")

    def _show(self, frames: list, fmt: str) -> None:
        with self._frame_lock:
            self._frames = list(frames)
        for widget, frame in zip(self.images, frames):
            data = encode_frame(frame, fmt)
            with widget.hold_sync():
                widget.format = fmt
                widget.value = data
        self.shown_format = fmt

    def _sharpen(self) -> None:
        if self._last_state is None or self.shown_format == "png":
            return
        if self.quick_renderer is self.renderer:
            frames = self.frames
        else:
            frames = self._render_frames(self._last_state, self.renderer)
        self._show(frames, "png")

    def export(self, path=None) -> Path:
        """Save the image on show.

        Parameters
        ----------
        path : str or os.PathLike, optional
            ``.png`` (default), ``.jpg``, ``.pdf`` or ``.svg``; default the next free
            ``<export_dir>/<name>-NNN.png``.

        Returns
        -------
        pathlib.Path
            The absolute path written (also shown in the panel's status line).
        """
        image = self.frame()
        path = export_path(path, self.export_dir, self.name, ".png")
        path.parent.mkdir(parents=True, exist_ok=True)
        save_figure_image(image, path, dpi=100)
        self._announce([path])
        return path
