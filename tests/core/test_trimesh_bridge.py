"""Mesh.from_trimesh / Mesh.to_trimesh, checked against trimesh's own measures."""

from __future__ import annotations

import sys

import numpy as np
import pytest

import skinlab
from skinlab import models

trimesh = pytest.importorskip("trimesh", reason="trimesh is optional: pip install skinlab[trimesh]")


@pytest.fixture(scope="module")
def tube():
    return models.tube(n_bones=3)[0]


def test_to_trimesh_keeps_every_vertex_in_order_and_trimesh_measures_a_closed_outward_surface(tube):
    converted = tube.to_trimesh()
    np.testing.assert_array_equal(converted.vertices, tube.positions)
    np.testing.assert_array_equal(converted.faces, tube.triangles)
    assert converted.is_watertight and converted.is_winding_consistent
    corners = tube.positions[tube.triangles]
    volume = np.einsum("ij,ij->", corners[:, 0], np.cross(corners[:, 1], corners[:, 2])) / 6.0  # divergence theorem
    np.testing.assert_allclose(converted.volume, volume, rtol=1e-12)
    assert volume > 0
    np.testing.assert_allclose(converted.vertex_normals, tube.normals, atol=1e-12)
    converted.vertices[0] = 99.0  # trimesh got copies
    assert tube.positions[0, 0] != 99.0


def test_from_trimesh_gives_a_mesh_whose_normals_point_out_of_trimesh_s_sphere():
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=2.0)
    mesh = skinlab.Mesh.from_trimesh(sphere)
    assert (mesh.n_vertices, mesh.n_triangles) == (len(sphere.vertices), len(sphere.faces))
    radial = sphere.vertices / np.linalg.norm(sphere.vertices, axis=1, keepdims=True)
    assert np.min(np.sum(mesh.normals * radial, axis=1)) > 0.99
    kept = skinlab.Mesh.from_trimesh(sphere, normals=True)
    np.testing.assert_allclose(kept.normals, sphere.vertex_normals, atol=1e-12)


def test_a_round_trip_binds_and_skins_the_same(tube):
    skeleton = models.tube(n_bones=3)[1]
    back = skinlab.Mesh.from_trimesh(tube.to_trimesh(), normals=True)
    np.testing.assert_array_equal(back.positions, tube.positions)
    pose = skeleton.forward_kinematics()
    a, b = skinlab.bind(tube, skeleton), skinlab.bind(back, skeleton)
    np.testing.assert_allclose(skinlab.skin(a, pose)[0], skinlab.skin(b, pose)[0], atol=1e-12)


def test_from_trimesh_refuses_a_scene_naming_what_to_do():
    scene = trimesh.Scene([trimesh.creation.box()])
    with pytest.raises(TypeError, match="mesh: expected a trimesh.Trimesh .* scene.to_geometry"):
        skinlab.Mesh.from_trimesh(scene)


def test_to_trimesh_without_trimesh_names_the_pip_package(tube, monkeypatch):
    monkeypatch.setitem(sys.modules, "trimesh", None)  # as if not installed
    with pytest.raises(ImportError, match=r"Mesh.to_trimesh\(\) needs the trimesh package: pip install trimesh"):
        tube.to_trimesh()
