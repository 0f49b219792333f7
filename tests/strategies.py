"""Shared hypothesis strategies and seeded helpers for the core tests."""

import json

import numpy as np
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from skinlab.core.testing import random_skeleton, random_unit_quaternions

__all__ = [
    "finite",
    "quaternions",
    "unit_quaternions",
    "vectors",
    "axes",
    "angles",
    "random_unit_quaternions",
    "random_skeleton",
    "random_mesh_around",
    "random_pose",
    "cube",
]

finite = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False, allow_infinity=False)
quaternions = arrays(np.float64, 4, elements=finite).filter(lambda q: np.linalg.norm(q) > 1e-3)
unit_quaternions = quaternions.map(lambda q: q / np.linalg.norm(q))
vectors = arrays(np.float64, 3, elements=finite)
axes = vectors.filter(lambda v: np.linalg.norm(v) > 1e-3)
angles = st.floats(min_value=-2 * np.pi, max_value=2 * np.pi, allow_nan=False)


def random_mesh_around(rng, skeleton, n_vertices=600):
    """Random vertices near the skeleton's bones, with random triangles (three different vertices each)."""
    import skinlab

    pose = skeleton.forward_kinematics()
    bone = rng.integers(0, skeleton.n_bones, size=n_vertices)
    s = rng.uniform(0, 1, size=(n_vertices, 1))
    points = pose.heads[bone] + s * (pose.tails[bone] - pose.heads[bone]) + rng.normal(scale=0.2, size=(n_vertices, 3))
    m = 2 * n_vertices
    first = rng.integers(0, n_vertices, size=m)
    second = rng.integers(1, n_vertices, size=m)
    third = rng.integers(1, n_vertices - 1, size=m)
    third += third >= second
    triangles = np.stack([first, first + second, first + third], axis=1) % n_vertices
    return skinlab.Mesh(points, triangles)


def random_pose(rng, skeleton):
    """A copy of ``skeleton`` with random rotations, and its pose."""
    posed = skeleton.copy()
    posed.set_rotations(random_unit_quaternions(rng, skeleton.n_bones))
    return posed, posed.forward_kinematics()


def cube():
    """The unit cube: positions (8, 3), triangles (12, 3) wound outwards, and its six quads."""
    positions = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    triangles = [t for a, b, c, d in quads for t in ([a, b, c], [a, c, d])]
    return positions, np.array(triangles), quads


def sheared_fox(folder, scale=(1.0, 1.6, 1.0)):
    """The Fox with its spine scaled unevenly (turning joints below it: an affine rig), written
    into ``folder`` as ``sheared_fox.gltf``; returns the path."""
    from skinlab.models import sample_path

    doc = json.loads(sample_path("fox_gltf").read_text(encoding="utf-8"))
    next(node for node in doc["nodes"] if node.get("name") == "b_Spine01_02")["scale"] = list(scale)
    path = folder / "sheared_fox.gltf"
    path.write_text(json.dumps(doc), encoding="utf-8")
    return path
