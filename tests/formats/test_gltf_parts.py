"""Every mesh node of a skin merged with its part ids; a file without skins as a static mesh.

The expected positions are the specification's, computed here with the independent reader of
``gltf_reference``: a skinned vertex is ``Σ_k w_k global(joint_k) inverseBind_k v`` (the mesh
node's own transform ignored), a static vertex ``global(node) v``.
"""

import json
import re

import gltf_build as build
import gltf_fuzz as fuzz
import gltf_reference as reference
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import skinlab
from skinlab.formats.gltf import load_gltf


def _spec_skinned(path, animation=None, t=0.0):
    """Every skinned mesh node's vertices (node order) as the specification skins them."""
    doc, buffers = reference.read(path)
    joint = reference.joint_matrices(doc, buffers, 0, animation, t)
    out = []
    for node in (n for n in doc["nodes"] if n.get("skin") == 0 and "mesh" in n):
        attributes = doc["meshes"][node["mesh"]]["primitives"][0]["attributes"]
        positions = reference.accessor(doc, buffers, attributes["POSITION"])
        joints = reference.accessor(doc, buffers, attributes["JOINTS_0"]).astype(int)
        weights = reference.accessor(doc, buffers, attributes["WEIGHTS_0"])
        for v, p in enumerate(positions):
            moved = sum(w * (joint[j] @ np.append(p, 1.0)) for j, w in zip(joints[v], weights[v]) if w)
            out.append(moved[:3])
    return np.array(out)


def _bent(g):
    """Add an animation turning the tip joint about z (LINEAR, keys at 0 and 1 s)."""
    times = g.accessor([[0.0], [1.0]], bounds=True)
    half = np.sin(0.6)
    rotations = g.accessor([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, half, np.cos(0.6)]])
    channel = {"sampler": 0, "target": {"node": 1, "path": "rotation"}}
    g.doc["animations"] = [{"name": "bend", "samplers": [{"input": times, "output": rotations}], "channels": [channel]}]


def test_every_mesh_node_of_the_skin_is_merged_with_its_part_ids(tmp_path):
    g, info = build.two_joint_model(eyes=True)
    _bent(g)
    path = g.write(tmp_path / "eyes.gltf")
    rig = load_gltf(path)
    body, eyes = (len(p) for p in info["positions"])
    assert rig.mesh.n_vertices == body + eyes
    assert rig.part_names == ("body", "eyes")
    np.testing.assert_array_equal(rig.part_ids, [0] * body + [1] * eyes)
    eye_faces = np.all(rig.part_ids[rig.mesh.triangles] == rig.part_names.index("eyes"), axis=1)
    np.testing.assert_array_equal(rig.mesh.triangles[eye_faces], info["triangles"][1] + body)  # hide the eyes so
    for t in (0.0, 0.5, 1.0):
        skeleton = rig.skeleton.copy()
        rig.animations["bend"].apply(skeleton, t, loop=False)
        skinned = skinlab.skin(rig.binding, skeleton.forward_kinematics())[0]
        np.testing.assert_allclose(skinned, _spec_skinned(path, 0, t), atol=1e-12)


def test_mesh_nodes_with_other_skins_or_none_are_named_in_a_warning(tmp_path):
    g, info = build.two_joint_model(eyes=True)
    g.doc["skins"].append(dict(g.doc["skins"][0]))
    g.doc["nodes"][3]["skin"] = 1
    g.node(name="sword", mesh=1)  # a prop without a skin
    path = g.write(tmp_path / "two_skins.gltf")
    expected = "other skins or none: nodes[3] 'eyes' (skin 1), nodes[4] 'sword' (no skin); load_gltf(skin=...)"
    with pytest.warns(UserWarning, match=re.escape(expected)):
        rig = load_gltf(path)
    assert rig.part_names == ("body",) and rig.mesh.n_vertices == len(info["positions"][0])
    with pytest.warns(UserWarning, match=re.escape("nodes[2] 'body' (skin 0)")):
        assert load_gltf(path, skin=1).part_names == ("eyes",)


def test_a_file_without_skins_loads_as_a_static_mesh_ready_for_bind(tmp_path):
    g = build.Gltf()
    positions, triangles = build.strip()
    primitive = {
        "attributes": {"POSITION": g.accessor(positions, bounds=True)},
        "indices": g.accessor(triangles.reshape(-1, 1), 5123),
    }
    g.mesh([primitive], name="plank")
    s, c = np.sin(0.4), np.cos(0.4)
    parent = g.node(name="stand", translation=[1.0, 2.0, 3.0], scale=[2.0, 1.0, 1.0], children=[1, 2])
    g.node(name="left", mesh=0, rotation=[0.0, s, 0.0, c])
    g.node(name="right", mesh=0, matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0.5, 0, 0, 1])
    g.doc["scenes"][0]["nodes"] = [parent]
    path = g.write(tmp_path / "static.gltf")
    rig = load_gltf(path)
    assert (rig.skeleton, rig.binding, rig.animations) == (None, None, {})
    assert rig.parts == ("mesh",) and rig.part_names == ("left", "right")
    doc, buffers = reference.read(path)
    world = reference.world_matrices(doc, buffers)
    expected = [(world[node] @ np.c_[positions, np.ones(len(positions))].T).T[:, :3] for node in (1, 2)]
    np.testing.assert_allclose(rig.mesh.positions, np.concatenate(expected), atol=1e-12)
    np.testing.assert_array_equal(rig.part_ids, np.repeat([0, 1], len(positions)))
    mesh, skeleton = skinlab.models.tube()
    binding = skinlab.bind(rig.mesh, skeleton)  # ready for a skeleton of the user's
    assert binding.n_vertices == rig.mesh.n_vertices


def test_a_file_with_neither_skin_nor_mesh_names_what_is_missing(tmp_path):
    g = build.Gltf()
    g.node(name="empty")
    with pytest.raises(ValueError, match="no node has a mesh"):
        load_gltf(g.write(tmp_path / "empty.gltf"))


def test_many_nodes_sharing_one_morphed_mesh_are_refused_before_allocating(tmp_path):
    """2,400 nodes of one 8-vertex mesh with one target: merged, 19,200 vertices, but 2,400 targets
    on all of them would be 46 million offsets (550 MB of float32) from a 130 KB file."""
    g = build.Gltf()
    positions, triangles = build.strip()
    primitive = {
        "attributes": {"POSITION": g.accessor(positions, bounds=True)},
        "indices": g.accessor(triangles.reshape(-1, 1), 5123),
        "targets": [{"POSITION": g.accessor(np.ones_like(positions), bounds=True)}],
    }
    g.mesh([primitive])
    g.doc["nodes"] = [{"mesh": 0, "translation": [float(k), 0.0, 0.0]} for k in range(2400)]
    g.doc["scenes"][0]["nodes"] = list(range(2400))
    with pytest.raises(ValueError, match=r"nodes: the 2400 mesh nodes merged hold 46080000 morph target offsets"):
        load_gltf(g.write(tmp_path / "instanced.gltf"))
    g.doc["nodes"] = g.doc["nodes"][:10]  # ten of them load, each target on its own node's vertices
    g.doc["scenes"][0]["nodes"] = list(range(10))
    rig = load_gltf(g.write(tmp_path / "ten.gltf"))
    assert rig.morph_targets.positions.shape == (10, 80, 3)
    moved = rig.morph_targets.apply(rig.mesh, np.eye(10)[3]).positions - rig.mesh.positions
    np.testing.assert_array_equal(moved[rig.part_ids == 3], 1.0)
    np.testing.assert_array_equal(moved[rig.part_ids != 3], 0.0)


@pytest.mark.parametrize("value", [[], {}, "0", 1.0, 7])
def test_a_mesh_node_whose_mesh_is_no_index_names_it(tmp_path, value):
    g, _ = build.two_joint_model(eyes=True)
    g.doc["nodes"][3]["mesh"] = value
    with pytest.raises(ValueError, match=re.escape("nodes[3].mesh: ")):
        load_gltf(g.write(tmp_path / "bad.gltf"))


def test_a_static_node_that_mirrors_space_keeps_its_surface_facing_out(tmp_path):
    """Specification 3.7.2.1: under a transform of negative determinant a primitive's triangles are
    clockwise; read into skinlab's counter-clockwise triangles, each face's normal (the cross product
    of its edges) agrees with the vertex normals, which move by the inverse transpose."""
    g = build.Gltf()
    positions, triangles = build.strip()
    normals = np.tile([0.0, 0.0, 1.0], (len(positions), 1))  # the strip faces +z, counter-clockwise
    attributes = {"POSITION": g.accessor(positions, bounds=True), "NORMAL": g.accessor(normals)}
    g.mesh([{"attributes": attributes, "indices": g.accessor(triangles.reshape(-1, 1), 5123)}])
    g.node(name="right", mesh=0, translation=[1.0, 0.0, 0.0])
    g.node(name="left", mesh=0, translation=[-1.0, 0.0, 0.0], scale=[1.0, 1.0, -1.0])  # mirrored through z
    g.node(name="turned", mesh=0, matrix=[-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 2, 1])  # mirrored through x
    g.doc["scenes"][0]["nodes"] = [0, 1, 2]
    path = g.write(tmp_path / "mirrored.gltf")
    rig = load_gltf(path)
    doc, buffers = reference.read(path)
    world = reference.world_matrices(doc, buffers)
    expected = [(world[k] @ np.c_[positions, np.ones(len(positions))].T).T[:, :3] for k in range(3)]
    np.testing.assert_allclose(rig.mesh.positions, np.concatenate(expected), atol=1e-12)
    corners = rig.mesh.positions[rig.mesh.triangles]
    faces = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    assert (np.einsum("ij,ij->i", faces, rig.mesh.normals[rig.mesh.triangles[:, 0]]) > 0).all()
    np.testing.assert_allclose(rig.mesh.normals[rig.part_ids == 1], np.tile([0.0, 0.0, -1.0], (len(positions), 1)))
    g.doc["nodes"][1]["scale"] = [1.0, 0.0, 1.0]
    with pytest.raises(ValueError, match=re.escape("nodes[1].scale: [1.0, 0.0, 1.0] collapses space")):
        load_gltf(g.write(tmp_path / "flat.gltf"))


def test_a_numpy_integer_picks_the_skin_and_a_float_mode_is_refused(tmp_path):
    g, info = build.two_joint_model()
    path = g.write(tmp_path / "model.gltf")
    assert load_gltf(path, skin=np.int64(0)).mesh.n_vertices == len(info["positions"][0])
    with pytest.raises(TypeError, match="skin: expected an integer index, got bool"):
        load_gltf(path, skin=np.bool_(False))
    g.doc["meshes"][0]["primitives"][0]["mode"] = 4.0  # the specification's mode is an integer
    with pytest.raises(ValueError, match=re.escape("meshes[0].primitives[0].mode: 4.0; only triangles (4)")):
        load_gltf(g.write(tmp_path / "float_mode.gltf"))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_static_files_raise_value_error_or_load(tmp_path, data):
    """A static file of two morphed, mirrored and scaled nodes, its nodes and meshes mutated (huge
    scales too): a ValueError naming the file, or a mesh of finite numbers."""
    g = build.Gltf()
    positions, triangles = build.strip()
    normals = np.tile([0.0, 0.0, 1.0], (len(positions), 1))
    attributes = {"POSITION": g.accessor(positions, bounds=True), "NORMAL": g.accessor(normals)}
    primitive = {"attributes": attributes, "indices": g.accessor(triangles.reshape(-1, 1), 5123)}
    primitive["targets"] = [{"POSITION": g.accessor(positions, bounds=True)}]
    g.mesh([primitive], weights=[0.5])
    g.node(name="p", children=[1, 2], scale=[1.0, -2.0, 1.0], translation=[0.0, 1.0, 0.0])
    g.node(name="a", mesh=0, rotation=[0.0, 0.6, 0.0, 0.8])
    g.node(name="b", mesh=0, matrix=[-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 2, 1])
    g.doc["scenes"][0]["nodes"] = [0]
    doc = json.loads(g.write(tmp_path / "static.gltf").read_text())
    places = [p for p in fuzz.paths(doc) if p[:1] in (("nodes",), ("meshes",))]
    fuzz.mutate(doc, data, places, st.one_of(fuzz.VALUES, st.floats(-1e300, 1e300)), most=2)
    path = tmp_path / "fuzz.gltf"
    path.write_text(json.dumps(doc))
    fuzz.load_or_value_error(path)
