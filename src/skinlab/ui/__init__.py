"""Interactive Jupyter widgets: pose sliders, binding controls, comparisons, a three.js view.

Panels (each displays itself when it is the last expression of a cell):

- :class:`PosePanel`: joint sliders (bend X, bend Z, twist, composed as quaternions
  ``rest * bend * twist``), camera sliders and the rendered, skinned mesh;
- :class:`BindingPanel`: the same plus the binding method (distance, along the body, bone
  heat), falloff exponent, bones per vertex, colour mode, wireframe and skeleton toggles,
  rebinding on change (bindings cached; :func:`progress_bar` shows a slow one);
- :class:`ComparisonPanel`: 1, 2, 3 and 4 bones per vertex side by side (thesis Fig. 8);
- :class:`ArtifactPanel`: one joint bent and twisted, linear blend and dual quaternion
  skinning side by side with their cross-section areas (thesis Fig. 11);
- :class:`~skinlab.ui.threeview.ThreeView`: pythreejs scene of the mesh and skeleton, orbitable
  with the mouse, following the same sliders;
- :class:`FigurePanel`: a matplotlib figure redrawn from sliders, exported as PNG/SVG/PDF;
- :class:`EulerQuaternionPanel`: one bone turned by Euler-angle and by quaternion sliders
  kept in step (gimbal lock);
- :class:`EchoPanel`: a slider that swaps two cached images, the floor of a panel's slider step;
- :class:`IKPanel`: the mesh posed by inverse kinematics, a hand or foot following target
  sliders (:class:`IKControls`: solver, joint limits, iterations and error);
- :class:`MixerPanel`: a :class:`~skinlab.core.motion.mixer.Mixer` played on the mesh, with
  clip weights, a cross-fade button, layers, masks, phase sync and root motion on a timeline.
- :class:`MorphPanel`: a weight slider per morph target beside the pose sliders, morphed and
  skinned on the GPU;
- :class:`WeightPaintPanel`: brush strokes on one bone's weights (add, subtract, smooth) around a
  typed or double-clicked vertex, the weight heat map in a chosen pose and notebook 04's measures.

Every panel has an "export" button that saves what it shows and says where. Rendering runs
on one worker thread per panel where the newest slider values win
(:class:`LatestValueWorker`); OpenGL runs on the renderer's own thread.
"""

from skinlab.ui._base import Panel, export_path, next_free_path
from skinlab.ui._worker import LatestValueWorker
from skinlab.ui.artifact_panel import ArtifactPanel
from skinlab.ui.controls import (
    COLOR_MODES,
    BindingCache,
    BindingControls,
    CameraControls,
    PoseControls,
    format_quaternion,
    progress_bar,
)
from skinlab.ui.ik_panel import IKControls, IKPanel
from skinlab.ui.mixer import MixerPanel
from skinlab.ui.morph_panel import MorphPanel
from skinlab.ui.panels import (
    BindingPanel,
    ComparisonPanel,
    EchoPanel,
    EulerQuaternionPanel,
    FigurePanel,
    PosePanel,
)
from skinlab.ui.threeview import ThreeView
from skinlab.ui.timeline import FramePlayer, TimelinePanel
from skinlab.ui.weight_paint import WeightPaintPanel

__all__ = [
    "LatestValueWorker",
    "COLOR_MODES",
    "BindingCache",
    "BindingControls",
    "CameraControls",
    "PoseControls",
    "format_quaternion",
    "progress_bar",
    "PosePanel",
    "EulerQuaternionPanel",
    "BindingPanel",
    "ComparisonPanel",
    "ArtifactPanel",
    "FigurePanel",
    "EchoPanel",
    "IKControls",
    "IKPanel",
    "MixerPanel",
    "Panel",
    "TimelinePanel",
    "FramePlayer",
    "ThreeView",
    "MorphPanel",
    "WeightPaintPanel",
    "export_path",
    "next_free_path",
]
