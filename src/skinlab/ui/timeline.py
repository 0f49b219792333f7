"""The thesis's timeline (section 4.1, phase 2): pose, record key frames, play them in a loop.

* :class:`TimelinePanel`: the pose sliders of :class:`~skinlab.ui.PoseControls`, an
  ``ipywidgets.Play`` timeline with a time slider, buttons that record (or delete) a key at
  the current time, the interpolation (the animation's own, or slerp, nlerp,
  linear-then-normalize, step for every bone), looping, saving the animation as JSON, and the
  rendered, skinned mesh (with the translated bones' heads of an imported animation: root
  motion). Moving a pose slider shows the pose being edited; moving the time (or pressing
  play) shows the animation.
* :class:`FramePlayer`: plays a list of pre-rendered frames (e.g. a crowd, a GIF's frames)
  with an ``ipywidgets.Play``; every frame is encoded once, so playback costs nothing.
"""

from __future__ import annotations

import html
import threading
from pathlib import Path

import ipywidgets as w
import numpy as np

from skinlab.core.animation import INTERPOLATIONS, SkeletonAnimation
from skinlab.core.binding import Binding
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_choice, check_fps, check_instance, check_int, check_real
from skinlab.formats.skinlab_json import save_skinlab_json
from skinlab.render.images import encode_image, save_figure_image
from skinlab.render.pool import shared_renderer
from skinlab.ui._base import JPEG_QUALITY, error_html, export_path, saved_html
from skinlab.ui._worker import LatestValueWorker
from skinlab.ui.controls import CameraControls, PoseControls

__all__ = ["TimelinePanel", "FramePlayer"]

_OWN = "own"
"""The interpolation dropdown's value for the animation's own interpolations."""


class TimelinePanel:
    """Record key poses on a timeline and play them back on the skinned mesh.

    Parameters
    ----------
    binding : Binding
        The mesh bound to ``skeleton``.
    skeleton : Skeleton
        The bound skeleton in its bind pose (the sliders' zero).
    animation : SkeletonAnimation, optional
        Keys to start from (e.g. :func:`skinlab.walk_cycle`); it is edited in place. Default
        a new, empty animation whose loop closes at the end of the timeline.
    bones : sequence of str, optional
        Bones with pose sliders (default all).
    length : float, optional
        Seconds on the timeline; default the animation's cycle, or 2 s for a new one.
    fps : float
        Frames per second of playback, in (0, MAX_FPS] (:data:`skinlab.core.validation.MAX_FPS`);
        the time slider's step is ``1 / fps``.
    interpolation : {"slerp", "nlerp", "linear", "step"}, optional
        Initial interpolation between keys, for every track; default the animation's own
        (each track's, as a glTF file has them, else :attr:`SkeletonAnimation.interpolation`).
    loop : bool
        Play in a loop (True) or hold the end keys (False).
    renderer : Renderer, optional
        Default :func:`skinlab.render.pool.shared_renderer` of ``width x height``.
    width, height : int
        Image size.
    color, wireframe, show_bones
        Drawing options of :meth:`Renderer.render`.
    export_dir : str or os.PathLike
        Where the save and export buttons write (``<name>-NNN.json`` / ``.png``).
    name : str
        File name stem.

    Attributes
    ----------
    animation : SkeletonAnimation
    controls : PoseControls
    camera_controls : CameraControls
    play : ipywidgets.Play
        Frame counter driving ``time_slider``.
    time_slider : ipywidgets.FloatSlider
        The current time in seconds.
    record_button, delete_button, save_button, export_button : ipywidgets.Button
    interpolation : ipywidgets.Dropdown
    loop : ipywidgets.Checkbox
    keys : ipywidgets.HTML
        The key times.
    status : ipywidgets.HTML
        What is shown, or the last saved file, or an error.
    image : ipywidgets.Image
    widget : ipywidgets.Box
        The whole panel (the panel displays as this).
    """

    def __init__(
        self,
        binding: Binding,
        skeleton: Skeleton,
        animation: SkeletonAnimation | None = None,
        *,
        bones=None,
        length: float | None = None,
        fps: float = 12.0,
        interpolation: str | None = None,
        loop: bool = True,
        renderer=None,
        width: int = 480,
        height: int = 400,
        color="influence",
        wireframe: bool = False,
        show_bones: bool = True,
        export_dir="figures",
        name: str = "timeline",
    ):
        check_instance(binding, "binding", Binding)
        check_instance(skeleton, "skeleton", Skeleton)
        if skeleton.names != binding.names:
            raise ValueError("skeleton: its bones differ from the binding's; pass the skeleton that was bound")
        if interpolation is not None:
            check_choice(interpolation, "interpolation", INTERPOLATIONS)
        self._own_animation = animation is None
        if animation is None:
            animation = SkeletonAnimation.for_skeleton(skeleton)
        check_instance(animation, "animation", SkeletonAnimation)
        if set(animation.names) != set(skeleton.names):
            raise ValueError("animation: its bones differ from the skeleton's; make it for this skeleton")
        self.animation = animation
        if length is None:
            length = animation.duration if animation.duration > 0 else 2.0
        self.length = check_real(length, "length", positive=True)
        self.fps = check_fps(fps)
        self.binding = binding
        self._skeleton = skeleton.copy()
        self._display = {"color": color, "wireframe": wireframe, "show_bones": show_bones}
        self.export_dir = Path(export_dir)
        self.name = name
        self.controls = PoseControls(skeleton, bones)
        self.camera_controls = CameraControls()
        self.renderer = shared_renderer(width, height) if renderer is None else renderer
        self._base_camera = self.renderer.camera_for(binding)
        self._showing = "pose"
        self._syncing = False
        self._frame = None
        self._frame_lock = threading.Lock()
        self._build_widgets(interpolation, loop)
        self._worker = LatestValueWorker(
            self._draw, on_idle=self._sharpen, on_error=self._report_error, name=f"skinlab-{name}"
        )
        self._draw(self._state())
        self._sharpen()
        self.controls.observe(self._pose_moved)
        self.camera_controls.observe(self.update)

    # ------------------------------------------------------------------ widgets
    def _build_widgets(self, interpolation: str | None, loop: bool) -> None:
        n_frames = max(1, round(self.length * self.fps))
        self.play = w.Play(
            value=0, min=0, max=n_frames - 1, step=1, interval=round(1000 / self.fps), repeat=True, description="play"
        )
        self.time_slider = w.FloatSlider(
            value=0.0,
            min=0.0,
            max=self.length,
            step=1.0 / self.fps,
            description="time (s)",
            readout_format=".2f",
            continuous_update=True,
            layout=w.Layout(width="360px"),
        )
        self.play.observe(self._play_moved, names="value")
        self.time_slider.observe(self._time_moved, names="value")
        self.record_button = w.Button(
            description="record key",
            icon="circle",
            button_style="danger",
            tooltip="store the slider pose as the key at the current time",
        )
        self.delete_button = w.Button(
            description="delete key", icon="trash", tooltip="remove the key at the current time"
        )
        self.save_button = w.Button(description="save", icon="save", tooltip="save the animation as JSON")
        self.export_button = w.Button(description="export", icon="download", tooltip="save the image as PNG")
        self.record_button.on_click(lambda _: self._safely(self.record_key))
        self.delete_button.on_click(lambda _: self._safely(self.delete_key))
        self.save_button.on_click(lambda _: self._safely(self.save))
        self.export_button.on_click(lambda _: self._safely(self.export))
        self.interpolation = w.Dropdown(
            options=[("the animation's own", _OWN)] + [(method, method) for method in INTERPOLATIONS],
            value=interpolation or _OWN,
            description="between keys",
        )
        self.loop = w.Checkbox(value=bool(loop), description="loop", indent=False)
        self.interpolation.observe(self._time_moved, names="value")
        self.loop.observe(self._time_moved, names="value")
        self.keys = w.HTML(self._keys_html())
        self.status = w.HTML("")
        width, height = self.renderer.width, self.renderer.height
        self.image = w.Image(format="png", layout=w.Layout(width=f"{width}px", height=f"{height}px"))
        timeline = w.VBox(
            [
                w.HBox([self.play, self.time_slider]),
                w.HBox([self.record_button, self.delete_button, self.interpolation, self.loop]),
                self.keys,
            ]
        )
        left = w.VBox([self.image, timeline, w.HBox([self.save_button, self.export_button]), self.status])
        right = w.VBox([self.controls.widget, self.camera_controls.widget])
        self.widget = w.HBox([left, right], layout=w.Layout(align_items="flex-start"))

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)

    def _safely(self, action) -> None:
        try:
            action()
        except Exception as exc:  # shown in the panel instead of lost in the log
            self.status.value = error_html(f"{type(exc).__name__}: {exc}")

    def _keys_html(self) -> str:
        times = self.animation.times
        if len(times) == 0:
            return "<i>no keys yet: pose the sliders, choose a time, press record key</i>"
        listed = ", ".join(f"{t:.2f}" for t in times)
        return f"keys at {listed} s; one cycle lasts {self.animation.duration:.2f} s"

    # ------------------------------------------------------------------ events
    def _pose_moved(self) -> None:
        self._showing = "pose"
        self.update()

    def _play_moved(self, change) -> None:
        if self._syncing:
            return
        self._syncing = True
        try:
            self.time_slider.value = min(change["new"] / self.fps, self.length)
        finally:
            self._syncing = False
        self._show_animation()

    def _time_moved(self, change=None) -> None:
        if self._syncing:
            return
        self._syncing = True
        try:
            self.play.value = min(round(self.time_slider.value * self.fps), self.play.max)
        finally:
            self._syncing = False
        self._show_animation()

    def _show_animation(self) -> None:
        if self.animation.n_keys:
            self._showing = "animation"
        self.update()

    # ------------------------------------------------------------------ actions
    @property
    def time(self) -> float:
        """The current time in seconds (the time slider)."""
        return float(self.time_slider.value)

    def set_time(self, time: float) -> None:
        """Move the timeline to ``time`` and show the animation there (once it has keys).

        Parameters
        ----------
        time : float
            Seconds, within ``0 .. length`` (the slider clamps other values).
        """
        self.time_slider.value = float(time)

    @property
    def showing(self) -> str:
        """``"pose"`` (the sliders' pose being edited) or ``"animation"`` (the keys, interpolated)."""
        return self._showing

    def _closing_gap(self) -> None:
        times = self.animation.times
        if self._own_animation and len(times):
            self.animation.loop_gap = max(self.length - (times[-1] - times[0]), 0.0)

    def record_key(self, time: float | None = None) -> None:
        """Store the sliders' pose as the key at ``time``, replacing a key already there.

        For an animation the panel created, the last key then blends back into the first at
        the end of the timeline (``loop_gap`` is set so that one cycle is the timeline's length).

        Parameters
        ----------
        time : float, optional
            Seconds; default the current time.
        """
        time = self.time if time is None else float(time)
        self.animation.add_key(time, self.controls.posed_skeleton(), replace=True)
        self._closing_gap()
        self.keys.value = self._keys_html()
        self.status.value = f"recorded the key at {time:.2f} s"

    def delete_key(self, time: float | None = None) -> None:
        """Remove the key at ``time``.

        Parameters
        ----------
        time : float, optional
            Seconds; default the current time.

        Raises
        ------
        ValueError
            If there is no key at that time (the buttons show it in :attr:`status`).
        """
        time = self.time if time is None else float(time)
        self.animation.remove_key(time)
        self._closing_gap()
        self.keys.value = self._keys_html()
        self.status.value = f"deleted the key at {time:.2f} s"
        self.update()

    def save(self, path=None) -> Path:
        """Save the animation as a skinlab animation file (JSON, as ``skinlab.save`` writes it).

        Parameters
        ----------
        path : str or os.PathLike, optional
            Default the next free ``<export_dir>/<name>-NNN.json``.

        Returns
        -------
        pathlib.Path
        """
        return self._write(path, ".json", lambda path: save_skinlab_json(path, self.animation))

    def export(self, path=None) -> Path:
        """Save the image on show (PNG by default, or ``.jpg``, ``.pdf``, ``.svg``).

        Parameters
        ----------
        path : str or os.PathLike, optional
            Default the next free ``<export_dir>/<name>-NNN.png``.

        Returns
        -------
        pathlib.Path
        """
        return self._write(path, ".png", lambda path: save_figure_image(self.frame(), path, dpi=100))

    def _write(self, path, suffix: str, write) -> Path:
        """``write(path)`` at ``path`` (default the next free ``<export_dir>/<name>-NNN<suffix>``), announced."""
        path = export_path(path, self.export_dir, self.name, suffix)
        write(path)
        self.status.value = saved_html([path])
        return path

    # ---------------------------------------------------------------- drawing
    def skeleton_at(self, time: float) -> Skeleton:
        """A copy of the skeleton posed by the animation at ``time`` (rotations and the
        translated bones' heads) with the panel's interpolation and looping.

        Parameters
        ----------
        time : float
            Seconds.

        Returns
        -------
        Skeleton
        """
        posed = self._skeleton.copy()
        chosen = self.interpolation.value
        self.animation.apply(
            posed, float(time), loop=bool(self.loop.value), interpolation=None if chosen == _OWN else chosen
        )
        return posed

    def rotations_at(self, time: float) -> np.ndarray:
        """Relative rotations of every bone at ``time`` with the panel's interpolation and looping.

        Parameters
        ----------
        time : float
            Seconds.

        Returns
        -------
        numpy.ndarray, shape (n_bones, 4)
            In the skeleton's bone order, w-first.
        """
        return self.skeleton_at(time).rotations

    def _interpolation_label(self) -> str:
        chosen = self.interpolation.value
        if chosen != _OWN:
            return chosen
        return "each track's own" if self.animation.track_interpolations else self.animation.interpolation

    def _state(self) -> dict:
        animated = self._showing == "animation" and self.animation.n_keys > 0
        posed = self.skeleton_at(self.time) if animated else None
        return {
            "rotations": posed.rotations if animated else self.controls.rotations(),
            "translations": {name: posed.translation(name) for name in self.animation.translated} if animated else {},
            "camera": self.camera_controls.camera(self._base_camera),
            "label": (
                f"animation at {self.time:.2f} s ({self._interpolation_label()})"
                if animated
                else "the slider pose (record it as a key)"
            ),
        }

    def render(self, state: dict | None = None) -> np.ndarray:
        """Render a state (default the current one) directly, bypassing the worker thread.

        Returns
        -------
        numpy.ndarray, shape (height, width, 4), uint8
        """
        state = self._state() if state is None else state
        skeleton = self._skeleton.copy()
        skeleton.set_rotations(state["rotations"])
        for name, head in state.get("translations", {}).items():  # root motion of an imported animation
            skeleton.set_translation(name, head)
        return self.renderer.render(self.binding, skeleton.forward_kinematics(), state["camera"], **self._display)

    def _draw(self, state: dict) -> None:
        """Draw on the worker thread; a quick JPEG now, :meth:`_sharpen` sends the PNG once idle."""
        frame = self.render(state)
        with self._frame_lock:
            self._frame = frame
        self._send(frame, "jpeg")
        self.keys.value = f"{self._keys_html()}<br>showing {html.escape(state['label'])}"

    def _send(self, frame: np.ndarray, fmt: str) -> None:
        data = encode_image(frame, fmt, quality=JPEG_QUALITY)
        with self.image.hold_sync():
            self.image.format = fmt
            self.image.value = data

    def _sharpen(self) -> None:
        with self._frame_lock:
            frame = self._frame
        if frame is not None and self.image.format != "png":
            self._send(frame, "png")

    def _report_error(self, exc: BaseException, text: str) -> None:
        self.status.value = error_html(f"{type(exc).__name__}: {exc}")

    def frame(self) -> np.ndarray:
        """The image on show, shape (height, width, 4), uint8."""
        with self._frame_lock:
            return self._frame.copy()

    def update(self, *_ignored) -> None:
        """Schedule a redraw with the current widget values (the newest request wins)."""
        if not self._worker.closed:
            self._worker.submit(self._state())

    def wait(self, timeout: float = 30.0) -> bool:
        """Block until the newest request is drawn; False on timeout."""
        return self._worker.wait(timeout)

    def close(self) -> None:
        """Stop the drawing thread and close the widgets."""
        self._worker.close()
        self.widget.close()


class FramePlayer:
    """Play pre-rendered frames with an ``ipywidgets.Play`` timeline.

    Parameters
    ----------
    frames : sequence of numpy.ndarray, each shape (h, w, 3) or (h, w, 4), uint8
        Encoded to PNG once, here.
    fps : float
        Playback rate in frames per second, in (0, MAX_FPS].
    labels : sequence of str, optional
        A caption per frame (e.g. its time).

    Attributes
    ----------
    play : ipywidgets.Play
    slider : ipywidgets.IntSlider
        The frame number, linked to ``play`` in the browser.
    image : ipywidgets.Image
    caption : ipywidgets.HTML
    widget : ipywidgets.VBox
    """

    def __init__(self, frames, fps: float = 12.0, labels=None):
        frames = [np.asarray(frame) for frame in frames]
        if not frames:
            raise ValueError("frames: need at least one frame")
        fps = check_fps(fps)
        labels = [""] * len(frames) if labels is None else [str(label) for label in labels]
        if len(labels) != len(frames):
            raise ValueError(f"labels: expected {len(frames)} labels (one per frame), got {len(labels)}")
        self._encoded = [encode_image(frame, "png") for frame in frames]
        self._labels = labels
        height, width = frames[0].shape[:2]
        self.play = w.Play(value=0, min=0, max=len(frames) - 1, interval=round(1000 / fps), repeat=True)
        self.slider = w.IntSlider(value=0, min=0, max=len(frames) - 1, description="frame")
        w.jslink((self.play, "value"), (self.slider, "value"))
        self.image = w.Image(
            value=self._encoded[0], format="png", layout=w.Layout(width=f"{width}px", height=f"{height}px")
        )
        self.caption = w.HTML(html.escape(labels[0]))
        self.slider.observe(lambda change: self.show(change["new"]), names="value")
        self.widget = w.VBox([self.image, w.HBox([self.play, self.slider, self.caption])])

    @property
    def n_frames(self) -> int:
        """Number of frames."""
        return len(self._encoded)

    def show(self, index: int) -> None:
        """Show one frame.

        Parameters
        ----------
        index : int
            0-based frame number.
        """
        index = check_int(index, "index")
        if not 0 <= index < self.n_frames:
            raise IndexError(f"index: expected 0..{self.n_frames - 1}, got {index}")
        self.image.value = self._encoded[index]
        self.caption.value = html.escape(self._labels[index])
        if self.slider.value != index:
            self.slider.value = index

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
