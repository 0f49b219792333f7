"""Deprecated: the weight methods that follow the body moved to :mod:`skinlab.core.weights`.

Importing this module warns; it re-exports the old names for one release.
"""

import warnings

from skinlab.core.weights import (
    body_distance_steps,
    body_distances,
    bone_visibility,
    closest_points_on_segment,
    heat_steps,
    heat_weights,
    nearest_visible_distance,
)

__all__ = [
    "bone_visibility",
    "nearest_visible_distance",
    "heat_weights",
    "heat_steps",
    "body_distances",
    "body_distance_steps",
    "closest_points_on_segment",
]

warnings.warn(
    "skinlab.core.body_weights is deprecated: import these names from skinlab.core.weights",
    DeprecationWarning,
    stacklevel=2,
)
