"""Binding weights: one table of methods, the methods themselves, and their quality measures.

:func:`skinlab.bind` looks ``method=`` up in :data:`WEIGHT_METHODS`, a dict of
:class:`WeightMethod` entries; adding a method is adding one entry. The methods, one file per
idea:

* ``_segments``: :func:`point_segment_distance`, the straight-line distance every method
  starts from (thesis section 3.2), and :func:`closest_points_on_segment`.
* ``_distance``: ``method="distance"``, the thesis's nearest-``k`` ``1 / d**exponent``
  weights (:func:`weights_from_distances`), and :func:`strongest_weights`.
* ``_visibility`` and ``_welding``: which bones a vertex sees through the inside of the body
  (rays through ``embreex``), and meshes as files give them (welded seams, blind parts).
* ``_geodesic``: ``method="geodesic"``, the distance along the body (:func:`body_distances`).
* ``_heat``: ``method="heat"``, bone heat (:func:`heat_weights`, with ``robust_laplacian``).
* :mod:`skinlab.core.weights.quality` (``skinlab.weight_quality``): leakage between parts,
  joint quality and smoothness, measured for each method.

``embreex`` and ``robust_laplacian`` are imported by the methods that need them, on first use:
``import skinlab`` and ``method="distance"`` need neither.
"""

from __future__ import annotations

from skinlab.core.weights._distance import strongest_weights, weights_from_distances
from skinlab.core.weights._geodesic import body_distance_steps, body_distances
from skinlab.core.weights._heat import heat_steps, heat_weights
from skinlab.core.weights._methods import WEIGHT_METHODS, BindInput, MethodNames, WeightMethod
from skinlab.core.weights._segments import closest_points_on_segment, point_segment_distance
from skinlab.core.weights._visibility import bone_visibility, nearest_visible_distance

__all__ = [
    "WEIGHT_METHODS",
    "WeightMethod",
    "BindInput",
    "MethodNames",
    "point_segment_distance",
    "closest_points_on_segment",
    "weights_from_distances",
    "strongest_weights",
    "bone_visibility",
    "nearest_visible_distance",
    "body_distances",
    "body_distance_steps",
    "heat_weights",
    "heat_steps",
]
