"""Tests of the private polygoniser behind the models: marching tetrahedra and decimation."""

from __future__ import annotations

import math

import mesh_checks
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skinlab.models._isosurface import decimate, marching_tetrahedra, neighbour_mean, vertex_adjacency


def grid(spacing, low=-1.5, high=1.5):
    axis = np.arange(low, high + spacing / 2, spacing)
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    return axis, x, y, z


@pytest.mark.parametrize("spacing", [0.3, 0.1, 0.05])
def test_sphere_is_a_closed_outward_sphere(spacing):
    axis, x, y, z = grid(spacing)
    positions, triangles = marching_tetrahedra(np.sqrt(x**2 + y**2 + z**2) - 1.0, axis, axis, axis)
    assert mesh_checks.closed_manifold_topology(positions, triangles) == (2, 1)
    np.testing.assert_allclose(np.linalg.norm(positions, axis=1), 1.0, atol=spacing**2)
    assert mesh_checks.signed_volume(positions, triangles) == pytest.approx(4.0 / 3.0 * math.pi, rel=3 * spacing**2)


def test_torus_has_genus_one_and_separate_blobs_stay_separate():
    axis, x, y, z = grid(0.05)
    torus = np.sqrt((np.sqrt(x**2 + y**2) - 0.9) ** 2 + z**2) - 0.3
    positions, triangles = marching_tetrahedra(torus, axis, axis, axis)
    assert mesh_checks.closed_manifold_topology(positions, triangles) == (0, 1)
    two = np.minimum(np.sqrt((x - 0.7) ** 2 + y**2 + z**2), np.sqrt((x + 0.7) ** 2 + y**2 + z**2)) - 0.5
    positions, triangles = marching_tetrahedra(two, axis, axis, axis)
    assert mesh_checks.closed_manifold_topology(positions, triangles) == (4, 2)
    assert mesh_checks.signed_volume(positions, triangles) > 0


def test_exact_zeros_and_uneven_spacing_still_give_a_manifold():
    axis = np.array([-1.5, -1.0, -0.7, -0.5, -0.25, 0.0, 0.25, 0.5, 0.6, 1.0, 1.5])
    x, y, z = np.meshgrid(axis, axis, axis, indexing="ij")
    box = np.maximum(np.maximum(np.abs(x), np.abs(y)), np.abs(z)) - 0.5
    assert np.count_nonzero(box == 0.0) > 0
    positions, triangles = marching_tetrahedra(box, axis, axis, axis)
    assert mesh_checks.closed_manifold_topology(positions, triangles) == (2, 1)
    assert mesh_checks.signed_volume(positions, triangles) > 0


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    centres=st.lists(st.tuples(*[st.floats(-0.6, 0.6)] * 3), min_size=1, max_size=5),
    radii=st.lists(st.floats(0.08, 0.5), min_size=5, max_size=5),
)
def test_any_union_of_balls_polygonises_to_closed_manifolds(centres, radii):
    axis, x, y, z = grid(0.1, -1.3, 1.3)
    field = np.full(x.shape, np.inf)
    for (cx, cy, cz), r in zip(centres, radii):
        field = np.minimum(field, np.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) - r)
    positions, triangles = marching_tetrahedra(field, axis, axis, axis)
    if len(triangles):
        euler, components = mesh_checks.closed_manifold_topology(positions, triangles)
        assert euler % 2 == 0 and components >= 1
        assert mesh_checks.signed_volume(positions, triangles) > 0


@pytest.mark.parametrize("target", [60, 400, 1500])
def test_decimation_keeps_topology_orientation_and_hits_the_target(target):
    axis, x, y, z = grid(0.12)
    torus = np.sqrt((np.sqrt(x**2 + y**2) - 0.9) ** 2 + z**2) - 0.35
    positions, triangles = marching_tetrahedra(torus, axis, axis, axis)
    before = mesh_checks.signed_volume(positions, triangles)
    small, faces = decimate(positions, triangles, target)
    assert len(small) == target
    assert len(faces) == 2 * target
    assert mesh_checks.closed_manifold_topology(small, faces) == (0, 1)
    assert mesh_checks.signed_volume(small, faces) == pytest.approx(before, rel=0.2 if target == 60 else 0.03)


def test_weights_keep_more_vertices_where_they_are_heavy():
    axis, x, y, z = grid(0.1)
    positions, triangles = marching_tetrahedra(np.sqrt(x**2 + y**2 + z**2) - 1.0, axis, axis, axis)
    weights = np.where(positions[:, 0] > 0, 100.0, 1.0)
    small, faces = decimate(positions, triangles, 300, weights)
    assert mesh_checks.closed_manifold_topology(small, faces) == (2, 1)
    assert np.count_nonzero(small[:, 0] > 0) > 2 * np.count_nonzero(small[:, 0] < 0)


def test_decimation_to_more_vertices_changes_nothing():
    axis, x, y, z = grid(0.3)
    positions, triangles = marching_tetrahedra(np.sqrt(x**2 + y**2 + z**2) - 1.0, axis, axis, axis)
    same, faces = decimate(positions, triangles, len(positions))
    np.testing.assert_array_equal(same, positions)
    assert sorted(map(tuple, faces.tolist())) == sorted(map(tuple, triangles.tolist()))


def test_adjacency_and_neighbour_mean_on_a_tetrahedron():
    positions = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    triangles = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    offsets, neighbours = vertex_adjacency(triangles, 4)
    np.testing.assert_array_equal(offsets, [0, 3, 6, 9, 12])
    for v in range(4):
        assert sorted(neighbours[offsets[v] : offsets[v + 1]]) == [u for u in range(4) if u != v]
    mean = neighbour_mean(positions, offsets, neighbours)
    np.testing.assert_allclose(mean[0], [1 / 3, 1 / 3, 1 / 3])
