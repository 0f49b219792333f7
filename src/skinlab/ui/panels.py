"""Interactive panels: the posed, skinned mesh rendered offscreen into an ``ipywidgets.Image``.

Every panel renders on its own :class:`~skinlab.ui.LatestValueWorker` thread, so a dragged
slider never queues frames: while one frame is drawn, newer slider values replace older ones.
The OpenGL work itself runs on the :class:`~skinlab.render.renderer.Renderer`'s own thread.
Frames are sent as JPEG while a slider moves and replaced by a PNG once it rests for
``idle_delay`` seconds. The panels' bases (the worker, the status line and export button, the
image frames) are :class:`~skinlab.ui._base.Panel` and :class:`~skinlab.ui._base.ImagePanel`.
"""

from __future__ import annotations

import io
import threading
from pathlib import Path

import ipywidgets as w
import numpy as np

from skinlab.core import quaternion as quat
from skinlab.core.binding import Binding
from skinlab.core.mesh import Mesh
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_instance
from skinlab.render.images import export_figure
from skinlab.ui._base import ImagePanel, Panel, encode_frame, focused_camera, next_free_path
from skinlab.ui._worker import LatestValueWorker
from skinlab.ui.controls import BindingCache, BindingControls, CameraControls, PoseControls

__all__ = [
    "PosePanel",
    "BindingPanel",
    "ComparisonPanel",
    "FigurePanel",
    "EchoPanel",
    "next_free_path",
    "encode_frame",
]


class PosePanel(ImagePanel):
    """Joint sliders, camera sliders and the bound mesh rendered in that pose.

    Parameters
    ----------
    binding : Binding
        The mesh bound to ``skeleton``.
    skeleton : Skeleton, optional
        The bound skeleton in its bind pose; not needed when ``controls`` is given.
    bones : sequence of str, optional
        Bones with sliders (default all); ignored when ``controls`` is given.
    controls : PoseControls, optional
        Share the pose sliders of another panel.
    camera : CameraControls, optional
        Share camera sliders, or set their start values (e.g. ``CameraControls(azimuth=60)``).
    focus : str or array_like, optional
        Aim the camera at this bone's head (in the bind pose) or at this point (3,), instead of
        the middle of the mesh; zoom in with the camera sliders.
    renderer : Renderer, optional
        Default :func:`shared_renderer` of size ``width x height`` with 4x MSAA for the sharp
        frame at rest, and one without MSAA (:attr:`quick_renderer`) for frames on the move.
        A given renderer is used for both.
    width, height : int
        Image size in pixels (taken from ``renderer`` when given).
    color : str or tuple
        ``"influence"``, ``("weight", bone)`` or ``"plain"``.
    wireframe, show_bones, show_axes : bool
        Drawing options, see :meth:`Renderer.render`.
    export_dir : str or os.PathLike
        Where the export button saves (``<name>-NNN.png``).
    name : str
        File name stem of exports.
    idle_delay : float
        Seconds without slider movement after which the JPEG frame is replaced by a PNG
        (longer on a machine with more runnable threads than cores, times
        :func:`~skinlab.ui._worker.busy_factor`, so that the PNG does not overtake the JPEG).

    Attributes
    ----------
    controls : PoseControls
    camera_controls : CameraControls
    renderer, quick_renderer : Renderer
        Sharp (at rest) and quick (while sliders move) renderers; the same when one was given.
    image : ipywidgets.Image
    status : ipywidgets.HTML
        The export status line (the saved path) or an error.
    export_button : ipywidgets.Button
    widget : ipywidgets.Box
        The whole panel; the panel displays as this widget.
    """

    def __init__(
        self,
        binding: Binding,
        skeleton: Skeleton | None = None,
        *,
        bones=None,
        controls=None,
        camera=None,
        focus=None,
        renderer=None,
        width: int = 480,
        height: int = 400,
        color="influence",
        wireframe: bool = False,
        show_bones: bool = True,
        show_axes: bool = False,
        background=(1.0, 1.0, 1.0, 1.0),
        export_dir="figures",
        name: str = "pose",
        idle_delay: float = 0.25,
    ):
        check_instance(binding, "binding", Binding)
        self._binding = binding
        controls = self._pose_controls(skeleton, bones, controls)
        self._setup(binding, controls, camera, focus, renderer, width, height, export_dir, name, idle_delay)
        self._display = {"color": color, "wireframe": wireframe, "show_bones": show_bones}
        self._show_axes = bool(show_axes)
        self._background = background
        self._finish([])

    @staticmethod
    def _pose_controls(skeleton, bones, controls) -> PoseControls:
        """``controls`` checked, or new pose controls of ``skeleton``'s ``bones`` where it is ``None``."""
        if controls is None:
            if skeleton is None:
                raise ValueError("skeleton: pass the bound skeleton (or shared pose controls)")
            controls = PoseControls(skeleton, bones)
        return check_instance(controls, "controls", PoseControls)

    def _setup(
        self, binding, controls, camera, focus, renderer, width, height, export_dir, name, idle_delay, *, whose=None
    ) -> None:
        """Follow the pose source ``controls`` (of ``binding``'s bones) and set up the image panel.

        ``whose`` names the skeleton in the error for other bones (default: the controls').
        """
        if controls.skeleton.names != binding.names:
            whose = whose or "controls: their skeleton's bones"
            raise ValueError(f"{whose} differ from the binding's; bind this skeleton")
        self.controls = controls
        self.camera_controls = CameraControls() if camera is None else camera
        super().__init__(1, renderer, width, height, name=name, export_dir=export_dir, idle_delay=idle_delay)
        self._base_camera = focused_camera(self.renderer.camera_for(binding), binding, focus)

    def _finish(self, extra_controls: list) -> None:
        self.image.add_class("skinlab-pose-image")
        left = w.VBox([self.image, w.HBox([self.export_button, self.status])])
        right = w.VBox([*extra_controls, self.controls.widget, self.camera_controls.widget])
        self.widget = w.HBox([left, right], layout=w.Layout(align_items="flex-start"))
        self.widget.add_class("skinlab-panel")
        self._show(self.render(), "png")
        self.controls.observe(self.update)
        self.camera_controls.observe(self.update)

    # ------------------------------------------------------------------ state
    def current_binding(self) -> Binding:
        """The binding drawn now."""
        return self._binding

    def camera(self):
        """The camera of the current camera slider values (:class:`skinlab.render.camera.Camera`)."""
        return self.camera_controls.camera(self._base_camera)

    def display_options(self) -> dict:
        """The drawing options of the current widget values: ``color``, ``wireframe``, ``show_bones``.

        A :class:`BindingPanel` gives its binding options instead (:meth:`BindingControls.options`);
        :meth:`binding_for` reads them back.
        """
        return dict(self._display)

    def _state(self) -> dict:
        return {"rotations": self.controls.rotations(), "camera": self.camera(), **self.display_options()}

    def binding_for(self, options: dict) -> Binding:
        """The binding drawn for ``options`` (a :meth:`display_options` dict, or a state holding one)."""
        return self._binding

    def _render_frames(self, state: dict, renderer) -> list:
        return [
            renderer.render(
                self.binding_for(state),
                self.controls.pose_for(state["rotations"]),
                state["camera"],
                color=state["color"],
                wireframe=state["wireframe"],
                show_bones=state["show_bones"],
                show_axes=self._show_axes,
                background=self._background,
                **self._render_options(state),
            )
        ]

    def _render_options(self, state: dict) -> dict:
        """More keyword arguments of :meth:`Renderer.render` for ``state`` (a subclass's; none here)."""
        return {}


class BindingPanel(PosePanel):
    """A :class:`PosePanel` that also rebinds: method, falloff exponent, bones per vertex, colours.

    Bindings are cached by ``(method, bones_per_vertex, exponent)`` (:class:`BindingCache`), so
    moving the exponent slider back and forth on a 12,000-vertex mesh stays interactive, and
    switching back to a method already computed is instant.

    Parameters
    ----------
    mesh : Mesh
        The rest-pose mesh.
    skeleton : Skeleton
        In its bind pose.
    bones : sequence of str, optional
        Bones with pose sliders (default all).
    method, exponent, bones_per_vertex, color, wireframe, show_bones
        Initial binding and display options (:class:`BindingControls`).
    controls, camera, focus, renderer, width, height, show_axes, background, export_dir, name, idle_delay
        As for :class:`PosePanel`.
    cache : BindingCache, optional
        Share bindings with other panels of the same mesh.

    Attributes
    ----------
    binding_controls : BindingControls
    cache : BindingCache
    """

    def __init__(
        self,
        mesh: Mesh,
        skeleton: Skeleton,
        *,
        bones=None,
        method: str = "distance",
        exponent: float = 2.0,
        bones_per_vertex: int = 4,
        color="influence",
        wireframe: bool = False,
        show_bones: bool = True,
        controls=None,
        camera=None,
        focus=None,
        cache=None,
        renderer=None,
        width: int = 480,
        height: int = 400,
        show_axes: bool = False,
        background=(1.0, 1.0, 1.0, 1.0),
        export_dir="figures",
        name: str = "binding",
        idle_delay: float = 0.25,
    ):
        self.cache = BindingCache(mesh, skeleton) if cache is None else cache
        self.binding_controls = BindingControls(
            skeleton.names,
            method=method,
            exponent=exponent,
            bones_per_vertex=bones_per_vertex,
            color=color,
            wireframe=wireframe,
            show_bones=show_bones,
        )
        first = self.cache.get(bones_per_vertex, exponent, method)
        controls = self._pose_controls(skeleton, bones, controls)
        self._setup(first, controls, camera, focus, renderer, width, height, export_dir, name, idle_delay)
        self._show_axes = bool(show_axes)
        self._background = background
        self._finish([self.binding_controls.widget])
        self.widget.add_class("skinlab-binding-panel")
        self.binding_controls.observe(self.update)

    def current_binding(self) -> Binding:
        """The binding of the current method, exponent and bones-per-vertex values."""
        options = self.binding_controls.options()
        return self.cache.get(options["bones_per_vertex"], options["exponent"], options["method"])

    def display_options(self) -> dict:
        """The binding options of the current widget values (:meth:`BindingControls.options`)."""
        return self.binding_controls.options()

    def binding_for(self, options: dict) -> Binding:
        """The cached binding of ``options``' ``bones_per_vertex``, ``exponent`` and ``method``."""
        return self.cache.get(options["bones_per_vertex"], options["exponent"], options["method"])


class ComparisonPanel(ImagePanel):
    """The same pose skinned with 1, 2, 3 and 4 bones per vertex, side by side (thesis Fig. 8).

    Parameters
    ----------
    mesh : Mesh
        The rest-pose mesh.
    skeleton : Skeleton
        In its bind pose.
    bones : sequence of str, optional
        Bones with pose sliders.
    exponent : float
        Initial falloff exponent (one slider for all four bindings).
    color, wireframe, show_bones
        Initial display options.
    controls, camera, cache, renderer
        Share pose sliders, camera sliders, bindings or a renderer with other panels.
    focus : str or array_like, optional
        Aim the camera at this bone's head or point (see :class:`PosePanel`).
    width, height : int
        Size of each of the four images.
    export_dir, name, idle_delay
        As for :class:`PosePanel`; the export is the four images side by side.

    Attributes
    ----------
    images : list of ipywidgets.Image
        One per bones-per-vertex count, 1 to 4.
    controls : PoseControls
    camera_controls : CameraControls
    binding_controls : BindingControls
        Its bones-per-vertex selector is not shown (all four are).
    """

    COUNTS = (1, 2, 3, 4)

    def __init__(
        self,
        mesh: Mesh,
        skeleton: Skeleton,
        *,
        bones=None,
        exponent: float = 2.0,
        color="influence",
        wireframe: bool = False,
        show_bones: bool = False,
        controls=None,
        camera=None,
        focus=None,
        cache=None,
        renderer=None,
        width: int = 240,
        height: int = 320,
        export_dir="figures",
        name: str = "bones_per_vertex",
        idle_delay: float = 0.25,
    ):
        self.cache = BindingCache(mesh, skeleton) if cache is None else cache
        self.controls = PoseControls(skeleton, bones) if controls is None else controls
        if self.controls.skeleton.names != skeleton.names:
            raise ValueError("controls: their skeleton's bones differ from skeleton's")
        self.camera_controls = CameraControls() if camera is None else camera
        self.binding_controls = BindingControls(
            skeleton.names, exponent=exponent, color=color, wireframe=wireframe, show_bones=show_bones
        )
        super().__init__(
            len(self.COUNTS), renderer, width, height, name=name, export_dir=export_dir, idle_delay=idle_delay
        )
        reference = self.cache.get(4, exponent)
        self._base_camera = focused_camera(self.renderer.camera_for(reference), reference, focus)
        columns = [
            w.VBox([w.HTML(f"<b>{k} bone{'s' if k > 1 else ''} per vertex</b>"), image])
            for k, image in zip(self.COUNTS, self.images)
        ]
        b = self.binding_controls
        options = w.VBox(
            [w.HTML("<b>Binding</b>"), b.exponent, b.color, b.weight_bone, w.HBox([b.wireframe, b.show_bones])]
        )
        self.widget = w.VBox(
            [
                w.HBox(columns),
                w.HBox([self.export_button, self.status]),
                w.HBox([self.controls.widget, w.VBox([options, self.camera_controls.widget])]),
            ]
        )
        self.widget.add_class("skinlab-comparison-panel")
        self._show(self.render(), "png")
        for group in (self.controls, self.camera_controls, self.binding_controls):
            group.observe(self.update)

    def camera(self):
        """The camera of the current camera slider values."""
        return self.camera_controls.camera(self._base_camera)

    def _state(self) -> dict:
        return {"rotations": self.controls.rotations(), "camera": self.camera(), **self.binding_controls.options()}

    def bindings(self, exponent: float | None = None) -> list:
        """The four bindings (1 to 4 bones per vertex) for ``exponent`` (default the slider's)."""
        exponent = float(self.binding_controls.exponent.value) if exponent is None else exponent
        return [self.cache.get(k, exponent) for k in self.COUNTS]

    def _render_frames(self, state: dict, renderer) -> list:
        pose = self.controls.pose_for(state["rotations"])
        return [
            renderer.render(
                binding,
                pose,
                state["camera"],
                color=state["color"],
                wireframe=state["wireframe"],
                show_bones=state["show_bones"],
            )
            for binding in self.bindings(state["exponent"])
        ]


class _FigureImagePanel(Panel):
    """A panel showing a matplotlib figure as a PNG image and exporting the figure on show.

    ``function`` draws the figure (the subclass decides its arguments; ``what`` names it in the
    ``TypeError`` of one that is not callable); subclasses draw with :meth:`_show` on the worker.
    """

    def __init__(self, function, what: str, *, formats, dpi: int, export_dir, name: str, idle_delay: float):
        if not callable(function):
            raise TypeError(f"{what}: expected a callable, got {type(function).__name__}")
        super().__init__(name=name, export_dir=export_dir, idle_delay=idle_delay)
        self._function = function
        self.formats = tuple(formats)
        self.dpi = int(dpi)
        self.figure = None
        self._figure_lock = threading.Lock()
        self.image = w.Image(format="png")
        self.image.add_class("skinlab-image")

    def _show(self, figure) -> None:
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", dpi=self.dpi)
        with self._figure_lock:
            self.figure = figure
        self.image.value = buffer.getvalue()

    def export(self, path_stem=None) -> list:
        """Save the figure on show in every format of :attr:`formats`.

        Parameters
        ----------
        path_stem : str or os.PathLike, optional
            Path without suffix; default the next free ``<export_dir>/<name>-NNN``.

        Returns
        -------
        list of pathlib.Path
            Absolute paths written (also shown in the status line).
        """
        with self._figure_lock:
            figure = self.figure
        if figure is None:
            raise RuntimeError("nothing has been drawn yet")
        if path_stem is None:
            path_stem = next_free_path(self.export_dir, self.name, f".{self.formats[0]}").with_suffix("")
        paths = [Path(p).resolve() for p in export_figure(figure, path_stem, self.formats, dpi=self.dpi)]
        self._announce(paths)
        return paths


class FigurePanel(_FigureImagePanel):
    """A matplotlib figure redrawn whenever one of its argument widgets changes.

    Parameters
    ----------
    function : callable
        ``function(**arguments) -> matplotlib.figure.Figure``.
    arguments : dict
        ``{argument name: ipywidget}``; the widgets' values are passed as keyword arguments.
    formats : sequence of str
        Export formats, any of ``"png"``, ``"svg"``, ``"pdf"``.
    dpi : int
        Resolution of the on-screen PNG and the exported PNG.
    export_dir, name, idle_delay
        As for :class:`PosePanel`.

    Attributes
    ----------
    image : ipywidgets.Image
    figure : matplotlib.figure.Figure
        The figure on show.
    """

    def __init__(
        self,
        function,
        arguments: dict,
        *,
        formats=("png", "svg", "pdf"),
        dpi: int = 100,
        export_dir="figures",
        name: str = "figure",
        idle_delay: float = 0.25,
    ):
        kept = dict(formats=formats, dpi=dpi, export_dir=export_dir, name=name, idle_delay=idle_delay)
        super().__init__(function, "function", **kept)
        self.arguments = dict(arguments)
        self.export_button.tooltip = f"save the figure as {', '.join(self.formats).upper()}"
        self.widget = w.VBox(
            [w.HBox(list(self.arguments.values())), self.image, w.HBox([self.export_button, self.status])]
        )
        self._draw(self._state())
        for widget in self.arguments.values():
            widget.observe(self.update, names="value")

    def _state(self) -> dict:
        return {name: widget.value for name, widget in self.arguments.items()}

    def _draw(self, state: dict) -> None:
        self._show(self._function(**state))


class EulerQuaternionPanel(_FigureImagePanel):
    """One bone turned by Euler-angle sliders and by quaternion (axis and angle) sliders.

    Moving either set of sliders rotates the bone and sets the other set to the same
    rotation, so the two agree; the figure shows the bone and the three axes the Euler sliders
    turn about. At pitch ±90° yaw and roll turn about the same axis (gimbal lock): the Euler
    sliders then reach only a two-parameter family of rotations, and a small quaternion
    change can make yaw and roll jump.

    Parameters
    ----------
    draw : callable
        ``draw(rotation, euler) -> matplotlib.figure.Figure`` with ``rotation`` a unit
        quaternion (4,), w-first, and ``euler`` ``(yaw, pitch, roll)`` in radians (for
        example :func:`skinlab.course.quaternions.gimbal_view`).
    yaw, pitch, roll : float
        Initial Euler angles in degrees: ``R = R_y(yaw) R_x(pitch) R_z(roll)``
        (:func:`skinlab.quaternion.from_euler`).
    dpi : int
        Resolution of the figure on show and of its PNG export.
    export_dir, name, idle_delay
        As for :class:`PosePanel`.

    Attributes
    ----------
    euler_sliders : dict
        ``"yaw"``, ``"pitch"``, ``"roll"`` -> ``ipywidgets.FloatSlider`` (degrees).
    quaternion_sliders : dict
        ``"azimuth"``, ``"elevation"`` (the axis ``(cos e sin a, sin e, cos e cos a)``) and
        ``"angle"`` -> ``ipywidgets.FloatSlider`` (degrees).
    quaternion_text : ipywidgets.HTML
        The current ``q`` as ``(s, x, y, z)``.
    """

    def __init__(
        self,
        draw,
        *,
        yaw: float = 30.0,
        pitch: float = 20.0,
        roll: float = 0.0,
        dpi: int = 90,
        export_dir="figures",
        name: str = "euler_quaternion",
        idle_delay: float = 0.25,
    ):
        super().__init__(
            draw, "draw", formats=("png",), dpi=dpi, export_dir=export_dir, name=name, idle_delay=idle_delay
        )
        self._syncing = False
        turn = dict(min=-180.0, max=180.0, step=1.0)
        self.euler_sliders = {
            "yaw": w.FloatSlider(float(yaw), description="yaw y (°)", **turn),
            "pitch": w.FloatSlider(float(pitch), min=-90.0, max=90.0, step=1.0, description="pitch x (°)"),
            "roll": w.FloatSlider(float(roll), description="roll z (°)", **turn),
        }
        self.quaternion_sliders = {
            "azimuth": w.FloatSlider(0.0, description="axis azimuth (°)", **turn),
            "elevation": w.FloatSlider(0.0, min=-90.0, max=90.0, step=1.0, description="axis elevation (°)"),
            "angle": w.FloatSlider(0.0, min=0.0, max=360.0, step=1.0, description="angle θ (°)"),
        }
        self.quaternion_text = w.HTML()
        self.widget = w.VBox(
            [
                w.HBox(
                    [
                        w.VBox([w.HTML("<b>Euler angles</b>"), *self.euler_sliders.values()]),
                        w.VBox(
                            [w.HTML("<b>Quaternion: axis and angle</b>"), *self.quaternion_sliders.values()]
                            + [self.quaternion_text]
                        ),
                    ]
                ),
                self.image,
                w.HBox([self.export_button, self.status]),
            ]
        )
        self._euler_changed()
        for slider in self.euler_sliders.values():
            slider.observe(self._euler_changed, names="value")
        for slider in self.quaternion_sliders.values():
            slider.observe(self._quaternion_changed, names="value")

    def euler_angles(self) -> np.ndarray:
        """``(yaw, pitch, roll)`` of the Euler sliders, radians, shape (3,)."""
        return np.radians([self.euler_sliders[k].value for k in ("yaw", "pitch", "roll")])

    def euler_rotation(self) -> np.ndarray:
        """The rotation of the Euler sliders, a unit quaternion (4,), w-first."""
        return quat.from_euler(*self.euler_angles())

    def quaternion_rotation(self) -> np.ndarray:
        """The rotation of the quaternion sliders, a unit quaternion (4,), w-first."""
        a, e, angle = np.radians([self.quaternion_sliders[k].value for k in ("azimuth", "elevation", "angle")])
        axis = [np.cos(e) * np.sin(a), np.sin(e), np.cos(e) * np.cos(a)]
        return quat.from_axis_angle(axis, angle)

    def _set(self, sliders: dict, values: dict) -> None:
        self._syncing = True
        try:
            for key, value in values.items():
                sliders[key].value = float(value)
        finally:
            self._syncing = False

    def _euler_changed(self, *_ignored) -> None:
        if self._syncing:
            return
        axis, angle = quat.to_axis_angle(self.euler_rotation())
        azimuth = np.degrees(np.arctan2(axis[0], axis[2]))
        elevation = np.degrees(np.arcsin(np.clip(axis[1], -1.0, 1.0)))
        self._set(self.quaternion_sliders, {"azimuth": azimuth, "elevation": elevation, "angle": np.degrees(angle)})
        self.update()

    def _quaternion_changed(self, *_ignored) -> None:
        if self._syncing:
            return
        yaw, pitch, roll = np.degrees(quat.to_euler(self.quaternion_rotation()))
        self._set(self.euler_sliders, {"yaw": yaw, "pitch": pitch, "roll": roll})
        self.update()

    def _state(self) -> dict:
        return {"rotation": self.euler_rotation(), "euler": self.euler_angles()}

    def update(self, *_ignored) -> None:
        """Show the current ``q`` and schedule a redraw (latest value wins)."""
        s, x, y, z = self.euler_rotation()
        self.quaternion_text.value = f"q = ({s:.3f}, {x:.3f}, {y:.3f}, {z:.3f}) &nbsp; (s, x, y, z)"
        super().update()

    def _draw(self, state: dict) -> None:
        self._show(self._function(state["rotation"], state["euler"]))


class EchoPanel:
    """The floor of a slider step: a joint slider whose image changes without drawing anything.

    A step of its slider takes the path of an image panel's step (the slider's observer, a
    snapshot of the pose sliders handed to a :class:`LatestValueWorker`, the image value set
    from the worker thread, the widget message, the browser's decode) but shows, in turn, two
    JPEG frames encoded once from the followed panel's current pose drawn as on the move,
    without antialiasing (the frame and its mirror image: every step shows a new image of
    the size, format and about the byte count of the panel's step). What a panel's step
    takes beyond this panel's is the cost of posing, drawing and encoding.

    Parameters
    ----------
    panel : PosePanel
        The panel to echo; its skeleton and current pose are used.
    bone : str, optional
        The bone of the echo's sliders; default the panel's first bone with sliders.

    Attributes
    ----------
    controls : PoseControls
        The echo's own sliders (moving them leaves ``panel`` alone).
    image : ipywidgets.Image
    widget : ipywidgets.HBox
    """

    def __init__(self, panel: PosePanel, bone: str | None = None):
        check_instance(panel, "panel", PosePanel)
        (frame,) = panel.render(quick=True)
        bone = panel.controls.bones[0] if bone is None else bone
        self.controls = PoseControls(panel.controls.skeleton, [bone])
        self._frames = (encode_frame(frame, "jpeg"), encode_frame(np.ascontiguousarray(frame[:, ::-1]), "jpeg"))
        self._shown = 0
        height, width = frame.shape[:2]
        self.image = w.Image(
            value=self._frames[0], format="jpeg", layout=w.Layout(width=f"{width}px", height=f"{height}px")
        )
        self.image.add_class("skinlab-echo-image")
        self.widget = w.HBox([self.image, self.controls.widget], layout=w.Layout(align_items="flex-start"))
        self.widget.add_class("skinlab-echo-panel")
        self._worker = LatestValueWorker(self._draw, name="skinlab-echo")
        self.controls.observe(self.update)

    def update(self) -> None:
        """Schedule the next frame (what a panel's slider observer does)."""
        if not self._worker.closed:
            self._worker.submit(self.controls.rotations())

    def _draw(self, _rotations) -> None:
        self._shown = 1 - self._shown
        with self.image.hold_sync():
            self.image.format = "jpeg"
            self.image.value = self._frames[self._shown]

    @property
    def render_count(self) -> int:
        """Frames shown so far by the worker (coalesced updates are not shown)."""
        return self._worker.runs

    def wait(self, timeout: float = 30.0) -> bool:
        """Block until the latest slider value is shown; False on timeout."""
        return self._worker.wait(timeout)

    def close(self) -> None:
        """Stop the worker thread and close the widget."""
        self._worker.close()
        self.widget.close()

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
