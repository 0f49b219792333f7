"""Procedural example models built from code alone: a limb tube, a humanoid, a DNA helix.

Each function returns ``(Mesh, Skeleton)`` in the bind pose (see :mod:`skinlab.models.shapes`);
the isosurface and decimation code they use is :mod:`skinlab.models._isosurface`; the
humanoid's joint limits for inverse kinematics are :func:`humanoid_limits`. Imports
the core layer only.
"""

from skinlab.models.ik_limits import humanoid_limits
from skinlab.models.shapes import HUMANOID_FINGERS, HUMANOID_SIDES, helix, humanoid, tube

__all__ = ["tube", "humanoid", "helix", "HUMANOID_SIDES", "HUMANOID_FINGERS", "humanoid_limits"]
