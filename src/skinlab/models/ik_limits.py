"""Joint limits for the humanoid's limbs, for :func:`skinlab.core.ik.solve`.

Knees and elbows are hinges about the bone's local X axis (the humanoid's local Z leans
forward, so a turn about X swings the bone forwards or backwards): an elbow bends only
forwards (0 to 150 degrees), a knee only backwards (-150 to 0 degrees). Shoulders, hips,
wrists and ankles are cones with a twist range. Every range is measured from the bind pose.
"""

from __future__ import annotations

import math

from skinlab.core.ik import Cone, Hinge
from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_instance

__all__ = ["humanoid_limits", "HUMANOID_LIMB_LIMITS"]

_X = (1.0, 0.0, 0.0)

HUMANOID_LIMB_LIMITS = {
    "upper_arm": ("cone", 110.0, -90.0, 90.0),
    "forearm": ("hinge", 0.0, 150.0),
    "hand": ("cone", 70.0, -60.0, 60.0),
    "thigh": ("cone", 100.0, -45.0, 45.0),
    "shin": ("hinge", -150.0, 0.0),
    "foot": ("cone", 40.0, -20.0, 20.0),
}
"""Per limb bone (without the ``_l``/``_r`` suffix): ``("cone", half-angle, twist low, twist
high)`` or ``("hinge", low, high)`` about local X, in degrees from the bind pose."""


def humanoid_limits(skeleton: Skeleton) -> dict:
    """The limb joint limits of a humanoid skeleton, measured from its current rotations.

    Parameters
    ----------
    skeleton : Skeleton
        The humanoid of :func:`skinlab.models.humanoid` in its bind pose (the rotations it
        has now are the limits' rest rotations).

    Returns
    -------
    dict of str -> Hinge or Cone
        One entry for each of ``upper_arm``, ``forearm``, ``hand``, ``thigh``, ``shin`` and
        ``foot`` on both sides (``_l``, ``_r``): :data:`HUMANOID_LIMB_LIMITS`.
    """
    check_instance(skeleton, "skeleton", Skeleton)
    limits = {}
    for base, (kind, *degrees) in HUMANOID_LIMB_LIMITS.items():
        for suffix in ("_l", "_r"):
            name = base + suffix
            rest = skeleton.rotation(name)
            angles = [math.radians(d) for d in degrees]
            if kind == "hinge":
                limits[name] = Hinge(_X, angles[0], angles[1], rest)
            else:
                limits[name] = Cone(angles[0], angles[1], angles[2], rest)
    return limits
