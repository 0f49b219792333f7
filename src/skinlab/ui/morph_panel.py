"""A morph-target panel: one weight slider per target beside the pose sliders, morphed and skinned on the GPU.

The rest mesh is moved by the targets at the sliders' weights, then skinned into the pose
(glTF's order; :meth:`skinlab.Renderer.render` with ``morph_targets=``, ``shaders/morph.glsl``):
the GPU receives the offsets once and ``T`` weights per slider step.
"""

from __future__ import annotations

import ipywidgets as w
import numpy as np

from skinlab.core.binding import Binding
from skinlab.core.morph import MorphTargets
from skinlab.core.validation import check_instance
from skinlab.ui.panels import PosePanel

__all__ = ["MorphPanel"]


class MorphPanel(PosePanel):
    """Weight sliders for a mesh's morph targets, and the posed, morphed, skinned mesh.

    Parameters
    ----------
    binding : Binding
    skeleton : Skeleton
        The bound skeleton in its bind pose.
    morph_targets : MorphTargets
        The bound mesh's targets (:attr:`skinlab.Rig.morph_targets`).
    weight_range : tuple of float
        The sliders' range; default ``(0, 1)``, glTF's usual one (weights may be negative).
    **panel
        The options of :class:`~skinlab.ui.PosePanel`.

    Attributes
    ----------
    weight_sliders : list of ipywidgets.FloatSlider
        One per target, named after it, starting at its default weight.
    """

    def __init__(self, binding: Binding, skeleton, morph_targets: MorphTargets, *, weight_range=(0.0, 1.0), **panel):
        check_instance(morph_targets, "morph_targets", MorphTargets)
        if morph_targets.n_vertices != binding.n_vertices:
            raise ValueError(
                f"morph_targets: they move {morph_targets.n_vertices} vertices, the binding has {binding.n_vertices}"
            )
        self.morph_targets = morph_targets
        low, high = (float(v) for v in weight_range)
        self.weight_sliders = [
            w.FloatSlider(value=float(np.clip(d, low, high)), min=low, max=high, step=0.01, description=name)
            for name, d in zip(morph_targets.names, morph_targets.default_weights)
        ]
        panel.setdefault("name", "morph")
        super().__init__(binding, skeleton, **panel)
        box = w.VBox([w.HTML("<b>morph targets</b>"), *self.weight_sliders])
        self.widget.children[1].children = (box, *self.widget.children[1].children)
        for slider in self.weight_sliders:
            slider.observe(self.update, names="value")

    def morph_weights(self) -> np.ndarray:
        """The sliders' weights, shape (T,)."""
        return np.array([slider.value for slider in self.weight_sliders])

    def _state(self) -> dict:
        return {**super()._state(), "morph_weights": self.morph_weights()}

    def _render_options(self, state: dict) -> dict:
        return {"morph_targets": self.morph_targets, "morph_weights": state["morph_weights"]}
