"""skinlab: learn and demonstrate skeletal animation with linear blend skinning on the GPU.

The flat names below are the public API; ``docs/conventions.md`` gives the conventions
(w-first Hamilton quaternions, right-handed Y-up, column vectors, bones along ``(0, 1, 0)``)
and ``docs/architecture.md`` the layers. ``import skinlab`` loads the numpy core only
(numpy and scipy); the renderer (moderngl), the widgets (ipywidgets, pythreejs) and the
course (matplotlib) load on first use of one of their names, as ``skinlab.Renderer``,
``skinlab.ui`` or ``skinlab.course`` do.
"""

from __future__ import annotations

import importlib

from skinlab import models
from skinlab._version import __version__
from skinlab.core import animation, complex2d, ik, quaternion
from skinlab.core import dual_quaternion as dqs
from skinlab.core.animation import SkeletonAnimation, helix_twist
from skinlab.core.binding import BIND_METHODS, Binding, bind, point_segment_distance
from skinlab.core.mesh import Mesh, compute_normals
from skinlab.core.morph import MorphTargets, WeightTrack, apply_morph
from skinlab.core.posing import joint_rotation
from skinlab.core.retarget import retarget
from skinlab.core.rig import Rig
from skinlab.core.skeleton import Pose, Skeleton
from skinlab.core.skinning import SKINNING_METHODS, skin, skin_dqs, skin_dqs_reference, skin_reference
from skinlab.core.tracks import Track
from skinlab.formats import load, save
from skinlab.formats.bvh import load_bvh, save_bvh
from skinlab.formats.gltf import load_gltf, save_gltf
from skinlab.formats.obj import load_obj, save_obj
from skinlab.models.clips import walk_cycle, wave
from skinlab.models.samples import sample

_LAZY_NAMES = {
    "Renderer": "skinlab.render.renderer",
    "Camera": "skinlab.render.camera",
    "save_png": "skinlab.render.renderer",
    "save_figure_image": "skinlab.render.renderer",
    "bone_colors": "skinlab.render.renderer",
    "shared_renderer": "skinlab.render.pool",
    "Clip": "skinlab.core.motion",
    "Mixer": "skinlab.core.motion",
    "DeltaMush": "skinlab.core.delta_mush",
    "skin_delta_mush": "skinlab.core.delta_mush",
    "PoseSpaceCorrectives": "skinlab.core.correctives",
    "sculpted_corrective": "skinlab.core.correctives",
}
"""Public names loaded on first access, with the module that defines each."""

_LAZY_MODULES = {
    "artifacts": "skinlab.core.artifacts",
    "weight_quality": "skinlab.core.weights.quality",
    "motion": "skinlab.core.motion",
    "core": "skinlab.core",
    "formats": "skinlab.formats",
    "render": "skinlab.render",
    "ui": "skinlab.ui",
    "course": "skinlab.course",
    "cli": "skinlab.cli",
    "media": "skinlab.render.media",
}
"""Subpackages and modules loaded on first access as ``skinlab.<name>``."""

__all__ = [
    "__version__",
    "animation",
    "artifacts",
    "complex2d",
    "dqs",
    "ik",
    "models",
    "quaternion",
    "weight_quality",
    "Skeleton",
    "Pose",
    "Mesh",
    "compute_normals",
    "load",
    "save",
    "load_obj",
    "save_obj",
    "load_bvh",
    "save_bvh",
    "load_gltf",
    "save_gltf",
    "sample",
    "Rig",
    "Binding",
    "bind",
    "BIND_METHODS",
    "point_segment_distance",
    "joint_rotation",
    "retarget",
    "skin",
    "skin_reference",
    "skin_dqs",
    "skin_dqs_reference",
    "SKINNING_METHODS",
    "SkeletonAnimation",
    "Track",
    "MorphTargets",
    "WeightTrack",
    "apply_morph",
    "walk_cycle",
    "wave",
    "helix_twist",
    *_LAZY_NAMES,
    *_LAZY_MODULES,
]


def __getattr__(name: str):
    if name in _LAZY_NAMES:
        value = getattr(importlib.import_module(_LAZY_NAMES[name]), name)
    elif name in _LAZY_MODULES:
        value = importlib.import_module(_LAZY_MODULES[name])
    else:
        raise AttributeError(f"module 'skinlab' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
