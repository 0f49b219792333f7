"""Wavefront OBJ reading and writing (skinlab.formats.obj)."""

import numpy as np
import pytest

import skinlab
from strategies import cube


def _mesh(path):
    rig = skinlab.load(path)
    assert rig.parts == ("mesh",)
    return rig.mesh


def test_obj_round_trip(tmp_path):
    positions, triangles, _ = cube()
    mesh = skinlab.Mesh(positions * 1.23456789, triangles)
    path = skinlab.save_obj(tmp_path / "cube.obj", mesh)
    loaded = skinlab.load(path).mesh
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
    mesh = _mesh(path)
    assert mesh.n_triangles == 12
    np.testing.assert_array_equal(mesh.triangles, cube()[1])
    pentagon = tmp_path / "pentagon.obj"
    angles = np.linspace(0, 2 * np.pi, 6)[:-1]
    pentagon.write_text("".join(f"v {np.cos(a)} {np.sin(a)} 0\n" for a in angles) + "f 1 2 3 4 5\n")
    assert _mesh(pentagon).n_triangles == 3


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
        _mesh(path)


def test_obj_without_faces(tmp_path):
    path = tmp_path / "empty.obj"
    path.write_text("v 0 0 0\n")
    with pytest.raises(ValueError, match="no faces"):
        _mesh(path)


def test_the_old_argument_order_and_return_type_still_work_with_a_warning(tmp_path):
    positions, triangles, _ = cube()
    mesh = skinlab.Mesh(positions, triangles)
    with pytest.warns(DeprecationWarning, match=r"save_obj\(path, mesh\)"):
        path = skinlab.save_obj(mesh, tmp_path / "old.obj")
    assert path == tmp_path / "old.obj"
    with pytest.warns(DeprecationWarning, match=r"skinlab.load\(path\).mesh"):
        loaded = skinlab.load_obj(path)
    assert isinstance(loaded, skinlab.Mesh)
    np.testing.assert_array_equal(loaded.triangles, _mesh(path).triangles)


def test_save_obj_refuses_what_is_not_a_mesh(tmp_path):
    with pytest.raises(TypeError, match="mesh: expected Mesh"):
        skinlab.save_obj(tmp_path / "x.obj", "cube")
