import numpy as np
import pytest

import skinlab
from strategies import cube


def test_normals_are_area_weighted_unit_vectors():
    positions, triangles, _ = cube()
    mesh = skinlab.Mesh(positions, triangles)
    expected = (positions - 0.5) / np.linalg.norm(positions - 0.5, axis=1, keepdims=True)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    assert np.all(np.sum(mesh.normals * expected, axis=1) > 0.9)


def test_area_weighting_against_hand_computation():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 2]], float)
    mesh = skinlab.Mesh(positions, [[0, 1, 2], [0, 3, 1]])
    # Triangle 0 normal +z with area 0.5; triangle 1 normal +y... (0,3,1): (0,0,2)x(1,0,0) = (0,2,0), area 1.
    expected = np.array([0.0, 2.0, 1.0]) / np.sqrt(5.0)
    np.testing.assert_allclose(mesh.normals[0], expected)
    np.testing.assert_allclose(mesh.normals[2], [0, 0, 1])
    np.testing.assert_allclose(mesh.normals[3], [0, 1, 0])


def test_a_triangle_soup_gets_each_triangles_own_normal():
    # unshared vertices in order (a glTF primitive without indices), one triangle degenerate
    rng = np.random.default_rng(7)
    positions = rng.normal(size=(30, 3))
    positions[5] = positions[4]
    triangles = np.arange(30).reshape(10, 3)
    corners = positions[triangles]
    face = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    np.testing.assert_array_equal(face[1], 0.0)
    face[1] = [0.0, 1.0, 0.0]  # the degenerate triangle's vertices get the fallback normal
    expected = np.repeat(face / np.linalg.norm(face, axis=1, keepdims=True), 3, axis=0)
    np.testing.assert_allclose(skinlab.compute_normals(positions, triangles), expected, atol=1e-12)
    shuffled = rng.permutation(10)  # the same triangles listed in another order: the shared-vertex sums
    np.testing.assert_array_equal(
        skinlab.compute_normals(positions, triangles[shuffled]), skinlab.compute_normals(positions, triangles)
    )


def test_unused_vertex_gets_fallback_normal():
    mesh = skinlab.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], [[0, 1, 2]])
    np.testing.assert_allclose(mesh.normals[3], [0, 1, 0])


def test_given_normals_are_normalized():
    positions, triangles, _ = cube()
    mesh = skinlab.Mesh(positions, triangles, normals=positions - 0.5)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)


@pytest.mark.parametrize(
    ("positions", "triangles", "message"),
    [
        ([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], "positions: contains NaN"),
        ([[0, 0, np.inf], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], "positions: contains NaN or infinite"),
        ([[0, 0], [1, 0], [0, 1]], [[0, 1, 2]], r"positions: expected shape \(\.\.\., 3\)"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 3]], r"triangles: index out of range in triangle 0 \[0, 1, 3\]"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, -1, 2]], "triangles: index out of range"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1]], r"triangles: expected shape \(m, 3\)"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 1.5]], "triangles: indices must be whole numbers"),
    ],
)
def test_bad_meshes(positions, triangles, message):
    with pytest.raises(ValueError, match=message):
        skinlab.Mesh(positions, triangles)


def test_bad_normals():
    positions, triangles, _ = cube()
    with pytest.raises(ValueError, match="normals: expected shape"):
        skinlab.Mesh(positions, triangles, normals=np.ones((3, 3)))
    with pytest.raises(ValueError, match="normals: zero-length normal at vertex 0"):
        skinlab.Mesh(positions, triangles, normals=np.zeros((8, 3)))


def test_validate_false_keeps_the_checked_arrays_and_freezes_them():
    rng = np.random.default_rng(3)
    positions = rng.normal(size=(12, 3))
    triangles = rng.integers(0, 12, size=(8, 3)).astype(np.int64)
    checked = skinlab.Mesh(positions, triangles)
    trusted = skinlab.Mesh(positions, triangles, validate=False)
    assert trusted.positions is positions and trusted.triangles is triangles
    assert not positions.flags.writeable and not triangles.flags.writeable
    np.testing.assert_allclose(trusted.normals, checked.normals)  # computed as the checked mesh's
    normals = checked.normals.copy()
    assert skinlab.Mesh(positions, triangles, normals, validate=False).normals is normals
    with pytest.raises(ValueError, match="read-only"):
        trusted.positions[0, 0] = 1.0
