import numpy as np
import pytest

import skinlab


def cube():
    positions = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=float)
    quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    triangles = [t for a, b, c, d in quads for t in ([a, b, c], [a, c, d])]
    return positions, np.array(triangles), quads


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


def test_unused_vertex_gets_fallback_normal():
    mesh = skinlab.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5]], [[0, 1, 2]])
    np.testing.assert_allclose(mesh.normals[3], [0, 1, 0])


def test_given_normals_are_normalised():
    positions, triangles, _ = cube()
    mesh = skinlab.Mesh(positions, triangles, normals=positions - 0.5)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)


def test_obj_round_trip(tmp_path):
    positions, triangles, _ = cube()
    mesh = skinlab.Mesh(positions * 1.23456789, triangles)
    path = skinlab.save_obj(mesh, tmp_path / "cube.obj")
    loaded = skinlab.load_obj(path)
    np.testing.assert_allclose(loaded.positions, mesh.positions, rtol=1e-8)
    np.testing.assert_array_equal(loaded.triangles, mesh.triangles)
    np.testing.assert_allclose(loaded.normals, mesh.normals, atol=1e-8)


def test_obj_quads_and_ngons_are_triangulated(tmp_path):
    positions, _, quads = cube()
    text = "\n".join(
        ["# cube", "o cube", "mtllib x.mtl"] + [f"v {x} {y} {z}" for x, y, z in positions] + ["vt 0 0", "s off"]
    )
    text += "\n" + "\n".join("f " + " ".join(f"{i + 1}/1" for i in quad) for quad in quads[:5])
    text += "\nf " + " ".join(str(i - 8) for i in quads[5]) + "\n"
    path = tmp_path / "quads.obj"
    path.write_text(text)
    mesh = skinlab.load_obj(path)
    assert mesh.n_triangles == 12
    np.testing.assert_array_equal(mesh.triangles, cube()[1])
    pentagon = tmp_path / "pentagon.obj"
    angles = np.linspace(0, 2 * np.pi, 6)[:-1]
    pentagon.write_text("".join(f"v {np.cos(a)} {np.sin(a)} 0\n" for a in angles) + "f 1 2 3 4 5\n")
    assert skinlab.load_obj(pentagon).n_triangles == 3


@pytest.mark.parametrize(
    ("body", "line", "message"),
    [
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "vertex index 4 out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2 3\n", 3, "not a number"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", 4, "at least 3 vertices"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 nan\nf 1 2 3\n", 3, "NaN or infinite"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3//7\n", 4, "normal index 7 out of range"),
        ("v 0 0 0\nbogus 1 2\n", 2, "unknown record 'bogus'"),
        ("v 0 0\n", 1, "'v' needs 3 numbers"),
    ],
)
def test_malformed_obj_names_file_and_line(tmp_path, body, line, message):
    path = tmp_path / "bad.obj"
    path.write_text(body)
    with pytest.raises(ValueError, match=rf"bad\.obj, line {line}: .*{message}"):
        skinlab.load_obj(path)


def test_obj_without_faces(tmp_path):
    path = tmp_path / "empty.obj"
    path.write_text("v 0 0 0\n")
    with pytest.raises(ValueError, match="no faces"):
        skinlab.load_obj(path)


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


def test_mesh_owns_its_arrays():
    positions, triangles, _ = cube()
    mesh = skinlab.Mesh(positions, triangles)
    positions[0] = 9.0
    triangles[0] = 0
    assert np.all(mesh.positions <= 1.0) and mesh.triangles[0].tolist() == [0, 1, 3]
