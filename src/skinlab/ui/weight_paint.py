"""A weight-painting panel: brush strokes on one bone's weights, the deformation updating in a chosen pose.

The student picks a bone, a mode (add, subtract, smooth), a brush radius and strength, and paints
around a vertex: typed in, or picked with a double click on a :class:`~skinlab.ui.ThreeView` the
panel is attached to (:meth:`WeightPaintPanel.attach`, pythreejs's ``Picker``). Each stroke is
:func:`skinlab.core.weights.paint.paint_stroke`: normalised, at most the binding's bones per vertex.
The image shows the painted bone's weight as a heat map on the mesh in the pose of the sliders,
and the measures of notebook 04 (the largest weight jump across an edge and, with body parts, the
leak into the other parts) follow every stroke. ``undo`` takes the last stroke back; ``save``
writes the painted rig as glTF, which :func:`skinlab.load` reads back with the same weights.
"""

from __future__ import annotations

from pathlib import Path

import ipywidgets as w
import numpy as np

from skinlab.core.binding import Binding
from skinlab.core.rig import Rig
from skinlab.core.validation import check_instance
from skinlab.core.weights.paint import STROKE_MODES, paint_stroke
from skinlab.core.weights.parts import BodyParts
from skinlab.core.weights.quality import largest_weight_jump, leakage
from skinlab.ui.panels import PosePanel

__all__ = ["WeightPaintPanel"]


class WeightPaintPanel(PosePanel):
    """Paint one bone's weights with a brush and watch the skinned mesh follow.

    Parameters
    ----------
    binding : Binding
        The weights to start from (not changed: every stroke makes a new binding).
    skeleton : Skeleton
        The bound skeleton in its bind pose.
    bone : str, optional
        The bone painted first; default the first bone with a parent.
    parts : BodyParts, optional
        Body parts for the leak measure (e.g. :data:`skinlab.models.HUMANOID_PARTS`); without
        them only the largest weight jump is shown.
    radius : float, optional
        Brush radius in the mesh's units; default a tenth of the mesh's size.
    **panel
        The options of :class:`~skinlab.ui.PosePanel` (``bones``, ``camera``, ``width``, ...).

    Attributes
    ----------
    bone, mode : ipywidgets.Dropdown, ipywidgets.ToggleButtons
    radius, strength : ipywidgets.FloatSlider
    vertex : ipywidgets.BoundedIntText
        The brush centre of the ``paint`` button.
    measures : ipywidgets.HTML
        The binding's measures after the last stroke.
    history : list of Binding
        The bindings before each stroke (``undo`` pops the last).
    """

    def __init__(self, binding: Binding, skeleton, *, bone=None, parts: BodyParts | None = None, radius=None, **panel):
        check_instance(binding, "binding", Binding)
        if parts is not None:
            check_instance(parts, "parts", BodyParts)
        self._parts = parts
        self.history: list = []
        self._followers: list = []
        names = list(binding.names)
        first = bone if bone is not None else next(n for n, p in zip(names, binding.bind_pose.parents) if p >= 0)
        size = float(np.linalg.norm(np.subtract(*binding.mesh.bounds())))
        self.bone = w.Dropdown(options=names, value=first, description="bone")
        self.mode = w.ToggleButtons(options=STROKE_MODES, value="add", description="brush")
        self.radius = w.FloatSlider(
            value=0.1 * size if radius is None else float(radius),
            min=0.01 * size,
            max=0.5 * size,
            step=0.005 * size,
            description="radius",
        )
        self.strength = w.FloatSlider(value=0.5, min=0.0, max=1.0, step=0.05, description="strength")
        self.vertex = w.BoundedIntText(value=0, min=0, max=binding.n_vertices - 1, description="vertex")
        self.paint_button = w.Button(description="paint", icon="paint-brush")
        self.undo_button = w.Button(description="undo", icon="undo")
        self.measures = w.HTML()
        panel.setdefault("name", "weights")
        super().__init__(binding, skeleton, color=("weight", first), **panel)
        self._refresh_measures()
        self.paint_button.on_click(lambda _: self.stroke())
        self.undo_button.on_click(lambda _: self.undo())
        self.bone.observe(self._bone_changed, names="value")
        tools = w.VBox(
            [
                self.bone,
                self.mode,
                self.radius,
                self.strength,
                w.HBox([self.vertex, self.paint_button, self.undo_button]),
                self.measures,
            ]
        )
        self.widget.children[1].children = (tools, *self.widget.children[1].children)
        self.widget.add_class("skinlab-weight-paint")

    # ---------------------------------------------------------------- strokes
    def stroke(self, vertex: int | None = None) -> Binding:
        """Paint once around ``vertex`` (default the ``vertex`` box) with the current brush; redraw.

        Returns
        -------
        Binding
            The painted binding, now :meth:`current_binding`.
        """
        centre = self.vertex.value if vertex is None else int(vertex)
        painted = paint_stroke(
            self._binding, self.bone.value, centre, self.radius.value, self.strength.value, self.mode.value
        )
        self.history.append(self._binding)
        self._set_binding(painted)
        return painted

    def undo(self) -> None:
        """Take the last stroke back (nothing happens before the first)."""
        if self.history:
            self._set_binding(self.history.pop())

    def _set_binding(self, binding: Binding) -> None:
        self._binding = binding
        self._refresh_measures()
        self.update()
        for follower in self._followers:
            follower()

    def _bone_changed(self, change) -> None:
        self._display["color"] = ("weight", change["new"])
        self.update()

    def _refresh_measures(self) -> None:
        rows = [f"largest weight jump across an edge: <b>{largest_weight_jump(self._binding):.3f}</b>"]
        if self._parts is not None:
            for part, others in self._parts.leaks:
                foreign = [bone for other in others for bone in self._parts[other]]
                share = leakage(self._binding, self._parts[part], foreign)
                rows.append(f"leak of {part} into {', '.join(others)}: <b>{share:.4f}</b>")
        rows.append(f"strokes: {len(self.history)}")
        self.measures.value = "<br>".join(rows)

    # ------------------------------------------------------------- 3D picking
    def attach(self, view) -> None:
        """Paint where the student double-clicks on ``view``'s mesh (a :class:`~skinlab.ui.ThreeView`).

        A pythreejs ``Picker`` on the view's mesh reports the clicked point; the nearest vertex of
        the view's current pose becomes the brush centre (and the ``vertex`` box's value), and one
        stroke is painted. A view made with ``ThreeView(panel)`` shows this panel's binding and is
        redrawn after every stroke.
        """
        import pythreejs as p3

        self.picker = p3.Picker(controlling=view.mesh, event="dblclick")
        view.renderer.controls = [*view.renderer.controls, self.picker]

        def picked(change):
            nearest = view.vertex_at(change["new"])
            self.vertex.value = nearest
            self.stroke(nearest)

        self.picker.observe(picked, names="point")
        self._followers.append(view.update)

    # ------------------------------------------------------------------- save
    def save(self, path) -> Path:
        """Write the painted rig (mesh, skeleton, painted binding) as glTF (``.gltf`` or ``.glb``).

        Returns
        -------
        pathlib.Path
        """
        from skinlab.formats import save

        rig = Rig(mesh=self._binding.mesh, skeleton=self.controls.skeleton.copy(), binding=self._binding)
        path = Path(path)
        save(path, rig)
        self._announce([path])
        return path
