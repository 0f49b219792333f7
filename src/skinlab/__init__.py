"""skinlab: learn and demonstrate skeletal animation with linear blend skinning on the GPU.

The flat names below are the public API; see ``docs/conventions.md`` for the conventions
(w-first Hamilton quaternions, right-handed Y-up, column vectors, bones along ``(0, 1, 0)``).
The interactive pieces, which need ipywidgets and pythreejs, are imported explicitly:
``from skinlab import widgets, threeview, playback``.
"""

from . import (
    animation,
    artifacts,
    complex2d,
    dqs,
    exercises,
    exercises_binding,
    exercises_course,
    figures,
    figures_binding,
    figures_course,
    media,
    models,
    quaternion,
    rendering,
    speed,
)
from ._version import __version__
from .animation import SkeletonAnimation, helix_twist, walk_cycle, wave
from .binding import Binding, bind, point_segment_distance
from .dqs import skin_dqs
from .camera import Camera
from .mesh import Mesh, compute_normals
from .rendering import Renderer, bone_colors, save_figure_image, save_png
from .skeleton import Pose, Skeleton
from .skinning import skin, skin_reference

__all__ = [
    "__version__",
    "animation",
    "artifacts",
    "complex2d",
    "dqs",
    "exercises",
    "exercises_binding",
    "exercises_course",
    "figures",
    "figures_binding",
    "figures_course",
    "media",
    "models",
    "quaternion",
    "rendering",
    "speed",
    "Skeleton",
    "Pose",
    "Mesh",
    "compute_normals",
    "Binding",
    "bind",
    "point_segment_distance",
    "skin",
    "skin_reference",
    "skin_dqs",
    "SkeletonAnimation",
    "walk_cycle",
    "wave",
    "helix_twist",
    "Renderer",
    "Camera",
    "save_png",
    "save_figure_image",
    "bone_colors",
]
