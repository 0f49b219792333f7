"""Example models: procedural ones built from code (a limb tube, a humanoid, a DNA helix) and shipped rigs and clips.

Each procedural function returns ``(Mesh, Skeleton)`` in the bind pose (see
:mod:`skinlab.models.shapes`); the isosurface and decimation code they use is
:mod:`skinlab.models._isosurface`; the humanoid's joint limits for inverse kinematics are
:func:`humanoid_limits` and its example clips :func:`walk_cycle` and :func:`wave`
(:mod:`skinlab.models.clips`). :func:`sample` loads the freely licensed rigs and motion capture
shipped in ``models/data`` (:mod:`skinlab.models.samples`) with the readers of
:mod:`skinlab.formats`. Imports the core and formats layers only.
"""

from skinlab.models.clips import HUMANOID_FEET, walk_cycle, wave
from skinlab.models.ik_limits import humanoid_limits
from skinlab.models.samples import CMU_FEET, CMU_TO_HUMANOID, FOX_FEET, SAMPLES, sample, sample_path
from skinlab.models.shapes import (
    HUMANOID_FINGERS,
    HUMANOID_PARTS,
    HUMANOID_SIDES,
    helix,
    humanoid,
    humanoid_skeleton,
    tube,
)

__all__ = [
    "tube",
    "humanoid",
    "humanoid_skeleton",
    "helix",
    "HUMANOID_SIDES",
    "HUMANOID_FINGERS",
    "HUMANOID_PARTS",
    "humanoid_limits",
    "walk_cycle",
    "wave",
    "sample",
    "sample_path",
    "SAMPLES",
    "CMU_TO_HUMANOID",
    "CMU_FEET",
    "FOX_FEET",
    "HUMANOID_FEET",
]
