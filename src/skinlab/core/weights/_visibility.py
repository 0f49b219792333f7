"""Which bones a vertex sees through the inside of the body: rays through Embree (``embreex``).

:func:`bone_visibility` casts a ray per vertex and bone, from the nearest point of the bone to
the vertex: the bone is visible when the segment crosses no triangle (Embree's occlusion query
through ``embreex``, the ray tracer trimesh uses; float32 rays shortened by 0.1 % so that they
stop just before the vertex's own triangles). A bone inside the other leg is never visible:
the segment leaves that leg through its own skin. ``embreex`` is optional for skinlab as a
whole: it is imported when the first scene is built.
"""

from __future__ import annotations

import numpy as np

from skinlab.core.weights._optional import optional_module
from skinlab.core.weights._segments import closest_points_on_segment

_RAY_SHORTENING = 1e-3
"""Rays stop this fraction of their length before the vertex (its own triangles touch it)."""


def ray_scene(positions, triangles, user: str = "bone_visibility"):
    """The Embree scene of a triangle mesh (``user`` is named if ``embreex`` is missing)."""
    rtcore_scene = optional_module("embreex.rtcore_scene", user)
    mesh_construction = optional_module("embreex.mesh_construction", user)
    scene = rtcore_scene.EmbreeScene()
    mesh_construction.TriangleMesh(scene=scene, vertices=np.ascontiguousarray(positions[triangles], dtype=np.float32))
    return scene


def unblocked(scene, origins, ends) -> np.ndarray:
    """Whether each segment from ``origins`` (k, 3) to ``ends`` (k, 3) crosses no triangle."""
    rays = ends - origins
    length = np.linalg.norm(rays, axis=1)
    directions = np.divide(rays, length[:, None], out=np.zeros_like(rays), where=length[:, None] > 0)
    directions[length == 0] = (0.0, 1.0, 0.0)
    hits = scene.run(
        origins.astype(np.float32),
        directions.astype(np.float32),
        dists=(length * (1.0 - _RAY_SHORTENING)).astype(np.float32),
        query="OCCLUDED",
    )
    return (hits == -1) | (length == 0)


def bone_visibility(positions, triangles, heads, tails, progress=None) -> np.ndarray:
    """Which bones each vertex sees through the inside of the mesh.

    Parameters
    ----------
    positions, triangles, heads, tails : numpy.ndarray
        The :class:`~skinlab.core.weights.BindInput` fields of these names (and shapes).
    progress : tqdm-like, optional
        ``progress.update(1)`` is called after each bone.

    Returns
    -------
    numpy.ndarray of bool, shape (n, b)
        ``True`` where the segment from the bone's nearest point to the vertex crosses no
        triangle (a vertex lying on the bone sees it).
    """
    scene = ray_scene(positions, triangles)
    visible = np.empty((len(positions), len(heads)), dtype=bool)
    for bone, (head, tail) in enumerate(zip(heads, tails)):
        visible[:, bone] = unblocked(scene, closest_points_on_segment(positions, head, tail), positions)
        if progress is not None:
            progress.update(1)
    return visible


def pairs_unblocked(scene, positions, heads, tails, vertex, bone) -> np.ndarray:
    """Whether vertex ``vertex[i]`` sees bone ``bone[i]``, for each pair ``i``."""
    points = positions[vertex]
    return unblocked(scene, closest_points_on_segment(points, heads[bone], tails[bone]), points)


def nearest_visible_distance(positions, triangles, heads, tails, distances, scene=None) -> np.ndarray:
    """Distance from each vertex to its nearest visible bone.

    The bones are tried nearest first: one ray per vertex and round, and only for the vertices
    whose bones so far were all hidden (on the humanoid one round settles 99 % of them).

    Parameters
    ----------
    positions, triangles, heads, tails, distances : numpy.ndarray
        The :class:`~skinlab.core.weights.BindInput` fields of these names (and shapes).
    scene : optional
        The mesh's Embree scene (:func:`ray_scene`), when the caller has one already.

    Returns
    -------
    numpy.ndarray, shape (n,)
        ``inf`` for a vertex that sees no bone.
    """
    scene = ray_scene(positions, triangles, "nearest_visible_distance") if scene is None else scene
    order = np.argsort(distances, axis=1, kind="stable")
    nearest = np.full(len(positions), np.inf)
    pending = np.arange(len(positions))
    for rank in range(distances.shape[1]):
        if len(pending) == 0:
            break
        bone = order[pending, rank]
        seen = pairs_unblocked(scene, positions, heads, tails, pending, bone)
        nearest[pending[seen]] = distances[pending[seen], bone[seen]]
        pending = pending[~seen]
    return nearest
