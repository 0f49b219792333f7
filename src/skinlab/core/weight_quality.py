"""Deprecated: the weight quality measures moved to :mod:`skinlab.core.weights.quality`.

Importing this module warns; it re-exports the measures for one release. The humanoid's parts,
leaks and joints (``HUMANOID_PARTS``, ``LEAKS``, ``JOINTS``) are model knowledge and moved to
:data:`skinlab.models.HUMANOID_PARTS` (``.leaks``, ``.joints``).
"""

import importlib
import warnings

from skinlab.core.weights.quality import (
    BodyParts,
    JointQuality,
    WeightReport,
    joint_quality,
    largest_weight_jump,
    leakage,
    weight_matrix,
    weight_report,
)

__all__ = [
    "BodyParts",
    "leakage",
    "joint_quality",
    "JointQuality",
    "largest_weight_jump",
    "weight_matrix",
    "WeightReport",
    "weight_report",
]

warnings.warn(
    "skinlab.core.weight_quality is deprecated: use skinlab.weight_quality (skinlab.core.weights.quality), "
    "and skinlab.models.HUMANOID_PARTS for the humanoid's parts",
    DeprecationWarning,
    stacklevel=2,
)


_MOVED = {"HUMANOID_PARTS": None, "LEAKS": "leaks", "JOINTS": "joints"}
"""The humanoid's parts, leaks and joints: :data:`skinlab.models.HUMANOID_PARTS` and its fields."""


def __getattr__(name: str):
    """The humanoid's ``HUMANOID_PARTS``, ``LEAKS`` and ``JOINTS``, now in :mod:`skinlab.models`."""
    if name not in _MOVED:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    parts = importlib.import_module("skinlab.models").HUMANOID_PARTS
    return parts if _MOVED[name] is None else getattr(parts, _MOVED[name])
