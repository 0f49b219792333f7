"""Slider groups shared by the panels: joint rotations, the camera, the binding options.

Each group owns its ipywidgets and turns their values into skinlab objects (quaternions,
:class:`~skinlab.Pose`, :class:`~skinlab.render.camera.Camera`, binding options). Several panels may
observe the same group: one set of pose sliders drives the rendered image, the comparison of
1 to 4 bones per vertex and the three.js view together.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import replace

import ipywidgets as w
import numpy as np

from skinlab.core.binding import BIND_METHODS, Binding, bind
from skinlab.core.mesh import Mesh
from skinlab.core.posing import bend_twist, joint_rotation
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_choice, check_instance, check_int, check_real
from skinlab.render.camera import Camera
from skinlab.ui._base import Observable, PoseSource

__all__ = [
    "progress_bar",
    "format_quaternion",
    "PoseControls",
    "CameraControls",
    "BindingControls",
    "BindingCache",
    "COLOR_MODES",
]


COLOR_MODES = ("influence", "weight", "plain")
"""Colour modes of the rendered mesh: the influence zones, one bone's weight, plain clay."""

_ANGLES = ("bend_x", "bend_z", "twist")
_ANGLE_LABELS = {"bend_x": "bend X", "bend_z": "bend Z", "twist": "twist Y"}


def format_quaternion(q, digits: int = 3) -> str:
    """``(w, x, y, z)`` with a fixed number of decimals, w first.

    Parameters
    ----------
    q : array_like, shape (4,)
    digits : int

    Returns
    -------
    str
        e.g. ``"(0.966, 0.259, 0.000, 0.000)"``; ``-0.000`` is printed as ``0.000``.
    """
    values = np.asarray(q, dtype=np.float64).reshape(4)
    return "(" + ", ".join(f"{v:.{digits}f}" for v in np.round(values, digits) + 0.0) + ")"


def _checked_bones(bones, names) -> tuple:
    """``bones`` (None: all of ``names``; one name; or names) as a non-empty tuple of known bone names."""
    if bones is None:
        bones = names
    elif isinstance(bones, str):
        bones = (bones,)
    bones = tuple(bones)
    unknown = [b for b in bones if b not in names]
    if unknown:
        raise KeyError(f"bones: no bones called {unknown}; the skeleton has {list(names)}")
    if not bones:
        raise ValueError("bones: choose at least one bone")
    return bones


class PoseControls(PoseSource):
    """Sliders bending and twisting the joints of a skeleton, composed as quaternions.

    For every chosen bone three sliders give angles in degrees: bend about the bone's local X
    axis, bend about its local Z axis and twist about its own axis Y. The bone's rotation
    relative to its parent becomes ``rest * bend * twist`` (:func:`joint_rotation`), shown as
    quaternions, w first, under the sliders.

    Parameters
    ----------
    skeleton : Skeleton
        Its current rotations are the rest pose (all sliders at 0). It is copied.
    bones : sequence of str, optional
        Bones that get sliders, in display order; default all bones.
    limit : float
        Slider range ``-limit .. limit`` degrees.
    step : float
        Slider step in degrees (one arrow key press).

    Attributes
    ----------
    sliders : dict
        ``{bone: {"bend_x": FloatSlider, "bend_z": FloatSlider, "twist": FloatSlider}}``.
    readouts : dict
        ``{bone: HTML}``: the quaternions ``rest · bend · twist = q``.
    reset_button : ipywidgets.Button
    widget : ipywidgets.VBox
        All of the above, scrollable when there are many bones.
    """

    def __init__(self, skeleton: Skeleton, bones=None, *, limit: float = 180.0, step: float = 1.0):
        super().__init__()
        check_instance(skeleton, "skeleton", Skeleton)
        if skeleton.n_bones == 0:
            raise ValueError("skeleton: has no bones")
        self._skeleton = skeleton.copy()
        self._rest = self._skeleton.rotations
        self._composed: dict = {}
        self.bones = _checked_bones(bones, self._skeleton.names)
        limit = check_real(limit, "limit", positive=True)
        step = check_real(step, "step", positive=True)
        self.sliders = {}
        self.readouts = {}
        rows = [self._bone_row(bone, limit, step) for bone in self.bones]
        self.reset_button = w.Button(description="reset pose", icon="undo", tooltip="all joint sliders back to 0")
        self.reset_button.on_click(lambda _: self.reset())
        box = w.VBox(rows, layout=w.Layout(max_height="440px", overflow="hidden auto", width="360px"))
        self.widget = w.VBox(
            [w.HTML("<b>Pose</b> (degrees; q = rest · bend · twist, w first)"), box, self.reset_button]
        )

    def _bone_row(self, bone: str, limit: float, step: float) -> w.VBox:
        """One bone's three sliders and its quaternion readout, kept in ``sliders`` and ``readouts``."""
        group = {
            angle: w.FloatSlider(
                value=0.0,
                min=-limit,
                max=limit,
                step=step,
                description=_ANGLE_LABELS[angle],
                continuous_update=True,
                readout_format=".0f",
                layout=w.Layout(width="330px"),
                style={"description_width": "56px"},
            )
            for angle in _ANGLES
        }
        for angle, slider in group.items():
            slider.observe(lambda change, b=bone: self._changed(b), names="value")
            slider.add_class("skinlab-joint-slider")
            slider.add_class(f"skinlab-joint-{bone}-{angle}")
        self.sliders[bone] = group
        self.readouts[bone] = w.HTML(self._readout_html(bone), layout=w.Layout(width="330px"))
        title = w.HTML(f"<b>{bone}</b>")
        return w.VBox(
            [title, *group.values(), self.readouts[bone]],
            layout=w.Layout(border="1px solid #ddd", padding="2px 4px", margin="2px 0", flex="0 0 auto"),
        )

    # ----------------------------------------------------------------- values
    @property
    def skeleton(self) -> Skeleton:
        """A copy of the skeleton in its rest pose."""
        return self._skeleton.copy()

    def _check_bone(self, bone: str) -> str:
        if bone not in self.sliders:
            raise KeyError(f"bone: {bone!r} has no sliders; bones with sliders are {list(self.bones)}")
        return bone

    def angles(self, bone: str) -> tuple:
        """``(bend_x, bend_z, twist)`` of one bone, in degrees."""
        group = self.sliders[self._check_bone(bone)]
        return tuple(float(group[a].value) for a in _ANGLES)

    def set_angles(self, bone: str, bend_x=None, bend_z=None, twist=None) -> None:
        """Move one bone's sliders (None leaves a slider as it is); observers run once."""
        group = self.sliders[self._check_bone(bone)]
        values = dict(zip(_ANGLES, (bend_x, bend_z, twist)))
        self._quiet += 1
        try:
            for angle, value in values.items():
                if value is not None:
                    group[angle].value = float(value)
        finally:
            self._quiet -= 1
        self._changed(bone)

    def rest_rotation(self, bone: str) -> np.ndarray:
        """The bone's rest rotation relative to its parent, shape (4,), w-first."""
        return self._rest[self._skeleton.index(bone)].copy()

    def rotation(self, bone: str) -> np.ndarray:
        """The bone's current rotation relative to its parent, shape (4,), w-first.

        ``rest * bend * twist`` for a bone with sliders, its rest rotation otherwise.
        """
        if bone not in self.sliders:
            return self.rest_rotation(bone)
        angles = self.angles(bone)
        composed = self._composed.get(bone)
        if composed is None or composed[0] != angles:
            # a slider step moves one bone: the others' rotations are reused, not composed again
            composed = (angles, joint_rotation(self.rest_rotation(bone), *angles))
            self._composed[bone] = composed
        return composed[1].copy()

    def rotations(self) -> np.ndarray:
        """Every bone's current rotation relative to its parent, shape (n_bones, 4), w-first."""
        rotations = self._rest.copy()
        for bone in self.bones:
            rotations[self._skeleton.index(bone)] = self.rotation(bone)
        return rotations

    def posed_skeleton(self) -> Skeleton:
        """A copy of the skeleton with the current slider rotations set."""
        skeleton = self._skeleton.copy()
        skeleton.set_rotations(self.rotations())
        return skeleton

    def reset(self) -> None:
        """All sliders back to 0 (the rest pose); observers run once."""
        self._quiet += 1
        try:
            for bone in self.bones:
                for slider in self.sliders[bone].values():
                    slider.value = 0.0
        finally:
            self._quiet -= 1
        for bone in self.bones:
            self.readouts[bone].value = self._readout_html(bone)
        self._notify()

    # --------------------------------------------------------------- display
    def _readout_html(self, bone: str) -> str:
        bend, twist = bend_twist(*self.angles(bone))
        rest = self.rest_rotation(bone)
        q = self.rotation(bone)
        return (
            "<div style='font-family:monospace;font-size:11px;line-height:1.35'>"
            f"rest&nbsp;&nbsp;{format_quaternion(rest)}<br>"
            f"· bend&nbsp;{format_quaternion(bend)}<br>"
            f"· twist{format_quaternion(twist)}<br>"
            f"<b>= q&nbsp;&nbsp;&nbsp;{format_quaternion(q)}</b></div>"
        )

    def _changed(self, bone: str) -> None:
        if self._quiet:
            return
        self._notify()  # the renderers start first; the readout is sent while they work
        self.readouts[bone].value = self._readout_html(bone)


class CameraControls(Observable):
    """Azimuth, elevation and zoom sliders for an orbit camera.

    Parameters
    ----------
    azimuth, elevation : float
        Degrees (see :class:`skinlab.render.camera.Camera`).
    zoom : float
        Magnification; the camera distance is the framing distance divided by ``zoom``.

    Attributes
    ----------
    azimuth, elevation, zoom : ipywidgets.FloatSlider
    widget : ipywidgets.VBox
    """

    def __init__(self, azimuth: float = 20.0, elevation: float = 10.0, zoom: float = 1.0):
        super().__init__()
        common = dict(continuous_update=True, style={"description_width": "70px"}, layout=w.Layout(width="330px"))
        degrees = dict(common, step=1, readout_format=".0f")
        self.azimuth = w.FloatSlider(value=azimuth, min=-180, max=180, description="azimuth", **degrees)
        self.elevation = w.FloatSlider(value=elevation, min=-89, max=89, description="elevation", **degrees)
        self.zoom = w.FloatSlider(
            value=zoom, min=0.5, max=4.0, step=0.05, readout_format=".2f", description="zoom", **common
        )
        for slider in (self.azimuth, self.elevation, self.zoom):
            slider.observe(self._notify, names="value")
        self.widget = w.VBox([w.HTML("<b>Camera</b>"), self.azimuth, self.elevation, self.zoom])

    def camera(self, base: Camera) -> Camera:
        """``base`` turned to the sliders' azimuth and elevation and moved closer by ``zoom``.

        Parameters
        ----------
        base : Camera
            The framing camera (its target, distance and field of view are kept).

        Returns
        -------
        Camera
            Near and far planes are derived from the new distance.
        """
        return replace(
            base,
            azimuth=float(self.azimuth.value),
            elevation=float(self.elevation.value),
            distance=base.distance / float(self.zoom.value),
            near=None,
            far=None,
        )


_LABEL_STYLE = {"description_width": "110px"}
"""The binding controls' label column."""


class BindingControls(Observable):
    """Binding options (method, falloff exponent, bones per vertex) and display options.

    Parameters
    ----------
    bone_names : sequence of str
        For the "one bone's weight" dropdown.
    method : str
        Initial binding method, one of :data:`skinlab.BIND_METHODS`.
    exponent : float
        Initial falloff exponent: weight ``∝ 1 / d**exponent``.
    bones_per_vertex : int
        Initial number of influences, 1 to 4.
    color : str or tuple
        ``"influence"``, ``"plain"`` or ``("weight", bone)``.
    wireframe, show_bones : bool
        Initial state of the wireframe and skeleton toggles.

    Attributes
    ----------
    method : ipywidgets.Dropdown
        ``"distance"`` (the thesis's), ``"geodesic"`` (along the body) or ``"heat"`` (bone
        heat); the exponent slider is disabled for ``"heat"``, which has no exponent.
    exponent : ipywidgets.FloatLogSlider
        0.25 to 8 in steps of a quarter power of two; 0.5, 1 and 2 (the thesis's three
        choices) are exact stops.
    bones_per_vertex : ipywidgets.ToggleButtons
        1, 2, 3 or 4.
    color : ipywidgets.Dropdown
        One of :data:`COLOR_MODES`.
    weight_bone : ipywidgets.Dropdown
        The bone whose weight the ``"weight"`` mode shows (enabled in that mode only).
    wireframe, show_bones : ipywidgets.Checkbox
    widget : ipywidgets.VBox
    """

    def __init__(
        self,
        bone_names,
        *,
        method: str = "distance",
        exponent: float = 2.0,
        bones_per_vertex: int = 4,
        color="influence",
        wireframe: bool = False,
        show_bones: bool = True,
    ):
        super().__init__()
        names = tuple(bone_names)
        if not names:
            raise ValueError("bone_names: needs at least one bone")
        mode, bone = _split_color(color, names)
        self._add_weight_widgets(method, exponent, bones_per_vertex)
        self._add_display_widgets(names, mode, bone, wireframe, show_bones)
        self.exponent.add_class("skinlab-exponent")
        self.exponent.disabled = method == "heat"
        self.method.observe(self._method_changed, names="value")
        self.color.observe(self._color_changed, names="value")
        for widget in (self.exponent, self.bones_per_vertex, self.weight_bone, self.wireframe, self.show_bones):
            widget.observe(self._notify, names="value")
        self.widget = w.VBox(
            [
                w.HTML("<b>Binding</b>"),
                self.method,
                self.exponent,
                self.bones_per_vertex,
                self.color,
                self.weight_bone,
                w.HBox([self.wireframe, self.show_bones]),
            ]
        )

    def _add_weight_widgets(self, method: str, exponent: float, bones_per_vertex: int) -> None:
        """The binding's own options: :attr:`method`, :attr:`exponent` and :attr:`bones_per_vertex`."""
        self.method = w.Dropdown(
            options=[("distance (thesis)", "distance"), ("distance along the body", "geodesic"), ("bone heat", "heat")],
            value=check_choice(method, "method", BIND_METHODS),
            description="weights from",
            style=_LABEL_STYLE,
            layout=w.Layout(width="330px"),
        )
        self.exponent = w.FloatLogSlider(
            value=float(exponent),
            base=2.0,
            min=-2.0,
            max=3.0,
            step=0.25,
            description="falloff exponent",
            continuous_update=True,
            readout_format=".3g",
            style=_LABEL_STYLE,
            layout=w.Layout(width="330px"),
        )
        self.bones_per_vertex = w.ToggleButtons(
            options=[("1", 1), ("2", 2), ("3", 3), ("4", 4)],
            value=int(bones_per_vertex),
            description="bones/vertex",
            style={**_LABEL_STYLE, "button_width": "40px"},
        )

    def _add_display_widgets(self, names: tuple, mode: str, bone: str, wireframe: bool, show_bones: bool) -> None:
        """How the bound mesh is shown: :attr:`color`, :attr:`weight_bone`, :attr:`wireframe`, :attr:`show_bones`."""
        self.color = w.Dropdown(
            options=[("influence zones", "influence"), ("one bone's weight", "weight"), ("plain", "plain")],
            value=mode,
            description="colour",
            style=_LABEL_STYLE,
            layout=w.Layout(width="330px"),
        )
        self.weight_bone = w.Dropdown(
            options=names,
            value=bone,
            description="weight of",
            style=_LABEL_STYLE,
            disabled=mode != "weight",
            layout=w.Layout(width="330px"),
        )
        self.wireframe = w.Checkbox(
            value=bool(wireframe), description="wireframe", indent=False, layout=w.Layout(width="110px")
        )
        self.show_bones = w.Checkbox(
            value=bool(show_bones), description="skeleton", indent=False, layout=w.Layout(width="110px")
        )

    def _method_changed(self, change) -> None:
        self.exponent.disabled = change["new"] == "heat"
        self._notify()

    def _color_changed(self, change) -> None:
        self.weight_bone.disabled = change["new"] != "weight"
        self._notify()

    def color_spec(self):
        """The ``color`` argument for :meth:`skinlab.render.renderer.Renderer.render`.

        Returns
        -------
        str or tuple
            ``"influence"``, ``"plain"`` or ``("weight", bone_name)``.
        """
        mode = self.color.value
        return ("weight", self.weight_bone.value) if mode == "weight" else mode

    def options(self) -> dict:
        """Current values: ``method``, ``bones_per_vertex``, ``exponent``, ``color``, ``wireframe``, ``show_bones``."""
        return {
            "method": self.method.value,
            "bones_per_vertex": int(self.bones_per_vertex.value),
            "exponent": float(self.exponent.value),
            "color": self.color_spec(),
            "wireframe": bool(self.wireframe.value),
            "show_bones": bool(self.show_bones.value),
        }


def _split_color(color, names):
    if isinstance(color, str):
        if color not in ("influence", "plain"):
            raise ValueError(f"color: expected 'influence', 'plain' or ('weight', bone), got {color!r}")
        return color, names[0]
    if isinstance(color, tuple) and len(color) == 2 and color[0] == "weight":
        bone = color[1] if isinstance(color[1], str) else names[int(color[1])]
        if bone not in names:
            raise KeyError(f"color: no bone called {bone!r}; bones are {list(names)}")
        return "weight", bone
    raise ValueError(f"color: expected 'influence', 'plain' or ('weight', bone), got {color!r}")


class BindingCache:
    """Bindings of one mesh and skeleton, memoised by ``(method, bones_per_vertex, exponent)``.

    Rebinding a 12,000-vertex mesh takes a tenth of a second by distance and about a second by
    bone heat; a slider that returns to a value it had before gets the binding (and the
    renderer its GPU buffers) back at once.

    Parameters
    ----------
    mesh : Mesh
        The rest-pose mesh.
    skeleton : Skeleton
        In its bind pose (copied).
    maxsize : int
        Bindings kept, least recently used dropped first.

    Attributes
    ----------
    hits, misses : int
        Cache statistics.
    """

    def __init__(self, mesh: Mesh, skeleton: Skeleton, maxsize: int = 24):
        check_instance(mesh, "mesh", Mesh)
        check_instance(skeleton, "skeleton", Skeleton)
        maxsize = check_int(maxsize, "maxsize", low=1)
        self.mesh = mesh
        self.skeleton = skeleton.copy()
        self.maxsize = maxsize
        self._bindings: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    @staticmethod
    def key(bones_per_vertex: int, exponent: float, method: str = "distance") -> tuple:
        """The cache key: ``(method, int k, exponent rounded to 9 significant digits)``.

        Bone heat has no exponent, so all its exponents share one key (exponent 2).
        """
        method = check_choice(method, "method", BIND_METHODS)
        exponent = 2.0 if method == "heat" else float(f"{float(exponent):.9g}")
        return method, int(bones_per_vertex), exponent

    def get(self, bones_per_vertex: int = 4, exponent: float = 2.0, method: str = "distance", progress=None) -> Binding:
        """The binding for these options, computed on first use (thread-safe).

        Parameters
        ----------
        bones_per_vertex : int
            1 to 4.
        exponent : float
            Falloff exponent, > 0.
        method : str
            One of :data:`skinlab.BIND_METHODS`.
        progress : tqdm-like, optional
            Shows the binding's progress when it has to be computed (:func:`progress_bar`).

        Returns
        -------
        Binding
        """
        key = self.key(bones_per_vertex, exponent, method)
        with self._lock:
            binding = self._bindings.get(key)
            if binding is not None:
                self._bindings.move_to_end(key)
                self.hits += 1
                return binding
            binding = bind(
                self.mesh, self.skeleton, bones_per_vertex=key[1], exponent=key[2], method=key[0], progress=progress
            )
            self.misses += 1
            self._bindings[key] = binding
            while len(self._bindings) > self.maxsize:
                self._bindings.popitem(last=False)
            return binding

    def __len__(self) -> int:
        return len(self._bindings)


def progress_bar(description: str = "binding"):
    """A progress bar for a slow binding: a widget in a notebook, text elsewhere (``tqdm.auto``).

    It appears only once the work has taken a second, and disappears when it is closed; use it
    as ``with progress_bar("heat") as bar: skinlab.bind(mesh, skeleton, method="heat", progress=bar)``.

    Parameters
    ----------
    description : str
        Label in front of the bar.

    Returns
    -------
    tqdm.auto.tqdm
    """
    from tqdm.auto import tqdm

    return tqdm(desc=description, delay=1.0, leave=False, unit="step")
