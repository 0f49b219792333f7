"""A live mixer panel: clip weights, a cross-fade button, layers, masks, phase sync and root motion on a timeline.

:class:`MixerPanel` drives a :class:`~skinlab.core.motion.mixer.Mixer` and shows the skinned
mesh it poses at the timeline's time (an ``ipywidgets.Play`` and a time slider). A weight
slider per base clip sets its constant weight; **cross-fade** fades from the weights at the
current time to the chosen clip over the chosen duration; a check box per additive layer turns
it on or off, and the mask choice sets which bones the layers move; **phase sync** and
**root motion** switch the mixer's modes. The camera follows the character's root.
"""

from __future__ import annotations

from dataclasses import replace

import ipywidgets as w
import numpy as np

from skinlab.core.binding import Binding
from skinlab.core.motion.mixer import Mixer
from skinlab.core.validation import check_fps, check_instance, check_real
from skinlab.ui._base import ImagePanel, error_html

__all__ = ["MixerPanel"]


class MixerPanel(ImagePanel):
    """Play a mixer on the skinned mesh, with its controls.

    Parameters
    ----------
    binding : Binding
        The mesh bound to the mixer's skeleton.
    mixer : Mixer
        Base clips and layers added; the panel changes its weights, fades, layer masks and modes.
    masks : dict of str to numpy.ndarray, optional
        Mask name -> one weight per bone (:func:`~skinlab.core.motion.mixer.bone_mask`) for
        the layers; ``"whole body"`` is always offered.
    length : float
        Seconds on the timeline.
    azimuth : float
        Degrees about +Y the camera looks from (70: the left side of a character walking along +Z).
    fps : float
        Frames per second of playback.
    renderer, width, height
        As for :class:`~skinlab.ui.PosePanel`.
    name, export_dir, idle_delay
        As for :class:`~skinlab.ui.PosePanel`.
    """

    def __init__(
        self,
        binding: Binding,
        mixer: Mixer,
        *,
        masks: dict | None = None,
        length: float = 6.0,
        fps: float = 15.0,
        azimuth: float = 70.0,
        renderer=None,
        width: int = 420,
        height: int = 360,
        name: str = "mixer",
        export_dir="figures",
        idle_delay: float = 0.25,
    ):
        self._binding = check_instance(binding, "binding", Binding)
        self.mixer = check_instance(mixer, "mixer", Mixer)
        if mixer.skeleton.names != binding.names:
            raise ValueError("mixer: its skeleton's bones differ from the binding's")
        self.masks = {"whole body": np.ones(mixer.skeleton.n_bones), **(masks or {})}
        ImagePanel.__init__(self, 1, renderer, width, height, name=name, export_dir=export_dir, idle_delay=idle_delay)
        self._camera = replace(self.renderer.camera_for(binding), azimuth=check_real(azimuth, "azimuth"))
        self._posed = mixer.skeleton.copy()
        self._build(check_real(length, "length", positive=True), check_fps(fps, "fps"))
        self.update()

    def _build(self, length: float, fps: float) -> None:
        mixer = self.mixer
        self.weights = {
            name: w.FloatSlider(float(entry.weight(0.0)), min=0.0, max=1.0, step=0.05, description=name)
            for name, entry in mixer.clips.items()
        }
        self.fade_to = w.Dropdown(options=list(mixer.clips), description="fade to")
        self.fade_duration = w.FloatSlider(1.0, min=0.1, max=3.0, step=0.1, description="over (s)")
        self.fade_button = w.Button(description="cross-fade", icon="random")
        self.layer_boxes = {name: w.Checkbox(True, description=f"layer {name}") for name in mixer.layers}
        self.mask = w.Dropdown(options=list(self.masks), description="layer mask")
        self.phase_sync = w.Checkbox(mixer.phase_sync, description="phase sync")
        self.root_motion = w.Checkbox(mixer.root_motion, description="root motion")
        self.root_motion.disabled = any(entry.clip.velocity is None for entry in mixer.clips.values())
        step = 1.0 / fps
        self.play = w.Play(value=0, min=0, max=int(round(length * fps)), interval=int(1000 / fps), description="play")
        self.time = w.FloatSlider(0.0, min=0.0, max=length, step=step, description="time (s)", readout_format=".2f")
        self._step = step
        self.play.observe(lambda change: setattr(self.time, "value", change["new"] * step), "value")
        for slider in self.weights.values():
            slider.observe(self._weights_moved, "value")
        self.fade_button.on_click(self._fade_clicked)
        for box in (*self.layer_boxes.values(), self.mask, self.phase_sync, self.root_motion):
            box.observe(self._settings_moved, "value")
        self.time.observe(self.update, "value")
        left = w.VBox(
            [*self.weights.values(), w.HBox([self.fade_to, self.fade_duration, self.fade_button])]
            + [w.HBox([*self.layer_boxes.values(), self.mask]), w.HBox([self.phase_sync, self.root_motion])]
            + [w.HBox([self.play, self.time]), w.HBox([self.export_button, self.status])]
        )
        self.widget = w.HBox([self.image, left])
        self.widget.add_class("skinlab-mixer-panel")

    # ------------------------------------------------------------- callbacks
    def _weights_moved(self, _change=None) -> None:
        for name, slider in self.weights.items():
            self.mixer.set_weight(name, slider.value)
        self.update()

    def _fade_clicked(self, _button=None) -> None:
        self.crossfade(self.fade_to.value, self.fade_duration.value)

    def crossfade(self, to: str, duration: float) -> None:
        """Fade to base clip ``to`` over ``duration`` seconds from the timeline's current time."""
        self.mixer.crossfade(to, duration, start=self.time.value)
        self.status.value = f"fading to {to} from {self.time.value:.2f} s over {duration:.1f} s"
        self.update()

    def _settings_moved(self, _change=None) -> None:
        mixer = self.mixer
        mixer.phase_sync = self.phase_sync.value
        mixer.root_motion = self.root_motion.value and not self.root_motion.disabled
        for name, box in self.layer_boxes.items():
            mixer.set_weight(name, 1.0 if box.value else 0.0)
            mixer.layers[name].mask = self.masks[self.mask.value]
        self.update()

    # -------------------------------------------------------------- drawing
    def _state(self) -> dict:
        return {"time": float(self.time.value)}

    def _render_frames(self, state: dict, renderer) -> list:
        self.mixer.apply(self._posed, state["time"])
        pose = self._posed.forward_kinematics()
        root = pose.heads[self._posed.parents.index(-1)]
        target = self._camera.target + root * [1.0, 0.0, 1.0]
        camera = replace(self._camera, target=target)
        return [renderer.render(self._binding, pose=pose, camera=camera, show_bones=True)]

    def _report_error(self, exc: BaseException, text: str) -> None:
        self.status.value = error_html(text)
