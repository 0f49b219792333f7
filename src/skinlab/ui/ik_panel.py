"""Pose a limb by where its hand or foot should be: target sliders, solver, limits, live skinning.

:class:`IKControls` holds the target sliders ``x, y, z`` of one end effector (the humanoid's
hands and feet by default), the solver (:data:`skinlab.core.ik.METHODS`), a joint-limits
switch and a readout of what the last solve did (iterations, error). Its :meth:`rotations`
solves inverse kinematics from the bind pose for the current values, so a slider position
always gives the same pose, and remembers the last solution: the panel and a
:class:`~skinlab.ui.threeview.ThreeView` following it solve once per slider step.

:class:`IKPanel` is a :class:`~skinlab.ui.panels.PosePanel` whose pose comes from those
controls: rendering runs on its latest-value-wins worker, OpenGL on the shared renderer's
thread. ``ThreeView(panel)`` shows the same pose in three.js.
"""

from __future__ import annotations

import html
import threading

import ipywidgets as w
import numpy as np

from skinlab.core import ik
from skinlab.core.binding import Binding
from skinlab.core.skeleton import Pose, Skeleton, check_rigid_skeleton
from skinlab.core.validation import check_choice, check_instance
from skinlab.ui._base import PoseSource
from skinlab.ui.panels import PosePanel

__all__ = ["IKControls", "IKPanel", "HUMANOID_EFFECTORS"]

HUMANOID_EFFECTORS = {
    "left hand": ("hand_l", 3),
    "right hand": ("hand_r", 3),
    "left foot": ("foot_l", 3),
    "right foot": ("foot_r", 3),
}
"""The humanoid's end effectors: label -> (end bone, bones in the chain): shoulder, elbow and
wrist for a hand; hip, knee and ankle for a foot."""

_SLIDER_LAYOUT = w.Layout(width="330px")
_SLIDER_STYLE = {"description_width": "70px"}


def _checked_effectors(effectors, skeleton: Skeleton) -> dict:
    """``effectors`` (None: :data:`HUMANOID_EFFECTORS`) checked against ``skeleton``, as a new dict."""
    if effectors is None and not all(end in skeleton.names for end, _ in HUMANOID_EFFECTORS.values()):
        raise ValueError(
            "effectors: the default effectors are the humanoid's hands and feet "
            f"({', '.join(end for end, _ in HUMANOID_EFFECTORS.values())}), which this skeleton lacks; "
            "pass effectors={label: (end bone, chain length)}"
        )
    effectors = dict(HUMANOID_EFFECTORS if effectors is None else effectors)
    if not effectors:
        raise ValueError("effectors: give at least one {label: (end bone, chain length)}")
    for end, length in effectors.values():
        ik.chain_bones(skeleton, end, length)
    return effectors


def _target_sliders(bind: Pose) -> tuple:
    """The x, y and z target sliders, each over the bind pose's joints plus 35 % of their extent."""
    lower, upper = bind.heads.min(axis=0), bind.heads.max(axis=0)
    pad = 0.35 * float(np.max(upper - lower))
    sliders = tuple(
        w.FloatSlider(
            min=round(float(lower[i]) - pad, 2),
            max=round(float(upper[i]) + pad, 2),
            step=0.005,
            description=f"target {axis}",
            continuous_update=True,
            readout_format=".3f",
            style=_SLIDER_STYLE,
            layout=_SLIDER_LAYOUT,
        )
        for i, axis in enumerate("xyz")
    )
    for axis, slider in zip("xyz", sliders):
        slider.add_class("skinlab-ik-slider")
        slider.add_class(f"skinlab-ik-target-{axis}")
    return sliders


class IKControls(PoseSource):
    """Target sliders, solver and limits for inverse kinematics on one skeleton.

    Parameters
    ----------
    skeleton : Skeleton
        In its bind pose (copied): every solve starts from it.
    effectors : dict, optional
        ``{label: (end bone, chain length)}``; default :data:`HUMANOID_EFFECTORS`.
    limits : dict of str -> Hinge or Cone, optional
        Joint limits the switch turns on (e.g. :func:`skinlab.models.humanoid_limits`);
        without them the switch is disabled.
    method : {"fabrik", "ccd", "two_bone"}
        The first solver. ``"two_bone"`` moves the end of the chain's first two bones (the
        wrist or ankle) to the target.
    use_limits : bool
        Whether the limits are on at first.
    effector : str, optional
        The first effector's label; default the first.

    Attributes
    ----------
    effector : ipywidgets.Dropdown
    method : ipywidgets.ToggleButtons
    use_limits : ipywidgets.Checkbox
    x, y, z : ipywidgets.FloatSlider
        The target, world coordinates; they jump to the end's bind position when the
        effector changes.
    readout : ipywidgets.HTML
        Solver, iterations, error and whether the target was reached.
    widget : ipywidgets.VBox
    """

    def __init__(
        self,
        skeleton: Skeleton,
        effectors: dict | None = None,
        *,
        limits: dict | None = None,
        method: str = "fabrik",
        use_limits: bool = True,
        effector: str | None = None,
    ):
        super().__init__()
        check_instance(skeleton, "skeleton", Skeleton)
        check_rigid_skeleton(skeleton, ik.RIGID_ONLY)
        self.effectors = _checked_effectors(effectors, skeleton)
        self._skeleton = skeleton.copy()
        self._bind = self._skeleton.forward_kinematics()
        self.limits = None if limits is None else dict(limits)
        effector = (
            next(iter(self.effectors)) if effector is None else check_choice(effector, "effector", self.effectors)
        )
        self.effector = w.Dropdown(
            options=list(self.effectors), value=effector, description="effector", style=_SLIDER_STYLE
        )
        self.method = w.ToggleButtons(
            options=list(ik.METHODS),
            value=check_choice(method, "method", ik.METHODS),
            description="solver",
            style={"button_width": "92px", **_SLIDER_STYLE},
        )
        self.use_limits = w.Checkbox(
            value=bool(use_limits) and limits is not None,
            description="joint limits",
            disabled=limits is None,
            indent=False,
        )
        self.x, self.y, self.z = _target_sliders(self._bind)
        self.readout = w.HTML(layout=w.Layout(width="330px"))
        self.readout.add_class("skinlab-ik-readout")
        self._lock = threading.Lock()
        self._solved = None
        self._place_target_at_end()
        self.effector.observe(self._effector_changed, names="value")
        for widget in (self.method, self.use_limits, self.x, self.y, self.z):
            widget.observe(self._notify, names="value")
        self.rotations()
        self.widget = w.VBox(
            [
                w.HTML("<b>Inverse kinematics</b> (target of the end, world units)"),
                self.effector,
                self.method,
                self.use_limits,
                self.x,
                self.y,
                self.z,
                self.readout,
            ]
        )

    # ----------------------------------------------------------------- values
    @property
    def skeleton(self) -> Skeleton:
        """The skeleton in its bind pose (a copy)."""
        return self._skeleton.copy()

    def target(self) -> np.ndarray:
        """The target ``(x, y, z)`` of the sliders, shape (3,)."""
        return np.array([self.x.value, self.y.value, self.z.value], dtype=np.float64)

    def chain(self) -> tuple:
        """``(end bone, chain length)`` the current effector and solver move."""
        end, length = self.effectors[self.effector.value]
        if self.method.value == "two_bone":
            names = ik.chain_bones(self._skeleton, end, length)
            return names[1], 2
        return end, length

    def _key(self) -> tuple:
        return (self.effector.value, self.method.value, bool(self.use_limits.value), *self.target().tolist())

    def solve(self) -> tuple:
        """Solve for the current values from the bind pose (or reuse the last solution of the same values).

        Returns
        -------
        rotations : numpy.ndarray, shape (n_bones, 4)
            Every bone's rotation relative to its parent, w-first.
        result : skinlab.core.ik.IKResult
        """
        key = self._key()
        with self._lock:
            if self._solved is not None and self._solved[0] == key:
                return self._solved[1], self._solved[2]
        end, length = self.chain()
        skeleton = self._skeleton.copy()
        limits = self.limits if key[2] else None
        result = ik.solve(skeleton, end, key[3:], chain_length=length, method=key[1], limits=limits)
        rotations = skeleton.rotations
        with self._lock:
            self._solved = (key, rotations, result)
        first = self._bind.index(result.bones[0])
        reach = float(sum(self._skeleton.length(b) for b in result.bones))
        out_of_reach = float(np.linalg.norm(np.subtract(key[3:], self._bind.heads[first]))) >= reach
        self.readout.value = _readout_html(result, limits is not None, out_of_reach)
        return rotations, result

    def rotations(self) -> np.ndarray:
        """Every bone's rotation for the current target (:meth:`solve`), shape (n_bones, 4), w-first."""
        return self.solve()[0]

    def result(self) -> ik.IKResult:
        """What the solve of the current values did."""
        return self.solve()[1]

    def set_target(self, x=None, y=None, z=None) -> None:
        """Move the target sliders (None keeps a value); observers run once."""
        self._quiet += 1
        try:
            for slider, value in zip((self.x, self.y, self.z), (x, y, z)):
                if value is not None:
                    slider.value = float(value)
        finally:
            self._quiet -= 1
        self._notify()

    # ---------------------------------------------------------------- changes
    def _place_target_at_end(self) -> None:
        end, _ = self.effectors[self.effector.value]
        tail = self._bind.tails[self._bind.index(end)]
        for slider, value in zip((self.x, self.y, self.z), tail):
            slider.value = float(np.clip(value, slider.min, slider.max))

    def _effector_changed(self, _change) -> None:
        self._quiet += 1
        try:
            self._place_target_at_end()
        finally:
            self._quiet -= 1
        self._notify()


def _readout_html(result: ik.IKResult, limited: bool, out_of_reach: bool) -> str:
    if result.reached:
        verdict = "reached"
    elif out_of_reach:
        verdict = "<b>not reached</b>: out of reach, the chain points at it"
    else:
        verdict = "<b>not reached</b>" + (" within the limits" if limited else "")
    return (
        "<div style='font-family:monospace;font-size:12px'>"
        f"{html.escape(result.method)}{' with limits' if limited else ''}: "
        f"{result.iterations} iteration{'s' if result.iterations != 1 else ''}, "
        f"error {result.error:.2e}, {verdict}<br>"
        f"chain {html.escape(' → '.join(result.bones))}</div>"
    )


class IKPanel(PosePanel):
    """The bound mesh posed by inverse kinematics: target sliders, solver and limits, rendered live.

    Parameters
    ----------
    binding : Binding
        The mesh bound to ``skeleton``.
    skeleton : Skeleton
        The bound skeleton in its bind pose.
    effectors, limits, method, use_limits, effector
        As for :class:`IKControls`.
    camera, focus, renderer, width, height, color, wireframe, show_bones, show_axes, background,
    export_dir, name, idle_delay
        As for :class:`~skinlab.ui.panels.PosePanel`.

    Attributes
    ----------
    controls : IKControls
        The panel's pose source; ``ThreeView(panel)`` follows it.
    camera_controls : CameraControls
    image : ipywidgets.Image
    widget : ipywidgets.Box
    """

    def __init__(
        self,
        binding: Binding,
        skeleton: Skeleton,
        *,
        effectors: dict | None = None,
        limits: dict | None = None,
        method: str = "fabrik",
        use_limits: bool = True,
        effector: str | None = None,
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
        name: str = "ik",
        idle_delay: float = 0.25,
    ):
        check_instance(binding, "binding", Binding)
        controls = IKControls(
            skeleton, effectors, limits=limits, method=method, use_limits=use_limits, effector=effector
        )
        self._binding = binding
        self._setup(
            binding,
            controls,
            camera,
            focus,
            renderer,
            width,
            height,
            export_dir,
            name,
            idle_delay,
            whose="skeleton: its bones",
        )
        self._display = {"color": color, "wireframe": wireframe, "show_bones": show_bones}
        self._show_axes = bool(show_axes)
        self._background = background
        self._finish([])
        self.widget.add_class("skinlab-ik-panel")
