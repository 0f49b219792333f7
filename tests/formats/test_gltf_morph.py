"""Morph targets: read, sampled, applied before skinning and written back, as the glTF 2.0 specification says.

The expected numbers are computed here from the file with the independent reader of
``gltf_reference``: the weights from the specification's sampler (LINEAR, STEP, CUBICSPLINE per
component, clamped), the vertex ``v = Σ_k w_k jointMatrix_k (p + Σ_t W_t dp_t)`` (morph, then
skin: section 3.7.2.2) and the normal ``normalize(Σ_k w_k jointMatrix_k[:3, :3] (n + Σ_t W_t dn_t))``.
"""

import json

import gltf_build as build
import gltf_fuzz as fuzz
import gltf_reference as reference
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_gltf_export import validate

import skinlab
from skinlab.formats.gltf import load_gltf, save_gltf

RNG = np.random.default_rng(23)
N = 8  # the strip's vertices
RAISE = RNG.normal(size=(N, 3)) * 0.2
WIDEN = np.c_[np.sign(np.arange(N) % 2 - 0.5) * 0.3, np.zeros((N, 2))]
NORMAL = RNG.normal(size=(N, 3)) * 0.5
TIMES = [0.0, 0.5, 1.5]


def _model(tmp_path, interpolation="LINEAR", node_weights=None, name="morph.gltf"):
    """The two-joint model with targets ``raise`` (POSITION, NORMAL) and ``widen`` (POSITION),
    mesh.weights [0.25, 0.5], and an animation "bend" turning the tip and keying both weights."""
    g, _ = build.two_joint_model(targets=[{"POSITION": RAISE, "NORMAL": NORMAL}, {"POSITION": WIDEN}])
    g.doc["meshes"][0].update(weights=[0.25, 0.5], extras={"targetNames": ["raise", "widen"]})
    if node_weights is not None:
        g.doc["nodes"][2]["weights"] = node_weights
    keys = np.array([[0.0, 1.0], [1.0, 0.2], [0.3, -0.5]])  # (k, T)
    if interpolation == "CUBICSPLINE":  # in-tangent, value, out-tangent per key
        tangents = RNG.normal(size=(2, 3, 2))
        keys = np.stack([tangents[0], keys, tangents[1]], axis=1).reshape(-1, 2)
    times = g.accessor(np.array(TIMES)[:, None], bounds=True)
    rotations = g.accessor([[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, np.sin(0.5), np.cos(0.5)]])
    g.doc["animations"] = [
        {
            "name": "bend",
            "samplers": [
                {"input": g.accessor([[0.0], [1.5]], bounds=True), "output": rotations},
                {"input": times, "output": g.accessor(keys.reshape(-1, 1)), "interpolation": interpolation},
            ],
            "channels": [
                {"sampler": 0, "target": {"node": 1, "path": "rotation"}},
                {"sampler": 1, "target": {"node": 2, "path": "weights"}},
            ],
        }
    ]
    return g.write(tmp_path / name)


def _spec(path, t):
    """The specification's morph weights, skinned positions and normals of the body at time ``t`` of animation 0."""
    doc, buffers = reference.read(path)
    body = next(n for n in doc["nodes"] if n.get("skin") == 0 and "mesh" in n)
    mesh = doc["meshes"][body["mesh"]]
    weights = np.array(body.get("weights", mesh.get("weights")), float)
    animation = doc["animations"][0]
    for channel in animation["channels"]:
        if channel["target"]["path"] == "weights":
            sampler = animation["samplers"][channel["sampler"]]
            times = reference.accessor(doc, buffers, sampler["input"])[:, 0]
            values = reference.accessor(doc, buffers, sampler["output"]).reshape(-1, len(weights))
            weights = reference.sample_keys(times, values, sampler.get("interpolation", "LINEAR"), "weights", t)
    primitive = mesh["primitives"][0]
    a = primitive["attributes"]
    position = reference.accessor(doc, buffers, a["POSITION"])
    normal = reference.accessor(doc, buffers, a["NORMAL"])
    for w, target in zip(weights, primitive["targets"]):
        position = position + w * reference.accessor(doc, buffers, target["POSITION"])
        if "NORMAL" in target:
            normal = normal + w * reference.accessor(doc, buffers, target["NORMAL"])
    joint = reference.joint_matrices(doc, buffers, 0, 0, t)
    joints = reference.accessor(doc, buffers, a["JOINTS_0"]).astype(int)
    skin_weights = reference.accessor(doc, buffers, a["WEIGHTS_0"])
    blended = np.einsum("vk,vkij->vij", skin_weights, np.array(joint)[joints])
    positions = np.einsum("vij,vj->vi", blended[:, :3, :3], position) + blended[:, :3, 3]
    normals = np.einsum("vij,vj->vi", blended[:, :3, :3], normal)
    return weights, positions, normals / np.linalg.norm(normals, axis=1, keepdims=True)


def _skinlab(rig, t, animation="bend"):
    skeleton = rig.skeleton.copy()
    rig.animations[animation].apply(skeleton, t, loop=False)
    weights = rig.morph_targets.weights(animation, t)
    positions, normals = skinlab.skin(
        rig.binding, skeleton.forward_kinematics(), morph_targets=rig.morph_targets, morph_weights=weights
    )
    return weights, positions, normals


def test_targets_names_and_default_weights_with_the_specifications_precedence(tmp_path):
    rig = load_gltf(_model(tmp_path))
    targets = rig.morph_targets
    assert targets.names == ("raise", "widen") and targets.positions.dtype == np.float32
    assert targets.positions.shape == (2, N, 3) and targets.normals.shape == (2, N, 3)
    np.testing.assert_allclose(targets.positions[0], RAISE, rtol=1e-6)
    np.testing.assert_array_equal(targets.normals[1], 0.0)  # widen has no NORMAL
    np.testing.assert_array_equal(targets.default_weights, [0.25, 0.5])  # mesh.weights
    overridden = load_gltf(_model(tmp_path, node_weights=[0.75, 0.0], name="node.gltf")).morph_targets
    np.testing.assert_array_equal(overridden.default_weights, [0.75, 0.0])  # node.weights takes precedence


@pytest.mark.parametrize("interpolation", ["LINEAR", "STEP", "CUBICSPLINE"])
def test_morph_then_skin_at_sampled_weights_is_the_specifications(tmp_path, interpolation):
    path = _model(tmp_path, interpolation)
    rig = load_gltf(path)
    for t in (0.0, 0.2, 0.5, 0.9, 1.5, 2.0):
        spec_weights, spec_positions, spec_normals = _spec(path, t)
        weights, positions, normals = _skinlab(rig, t)
        np.testing.assert_allclose(weights, spec_weights, atol=1e-12)
        np.testing.assert_allclose(positions, spec_positions, atol=1e-6)
        np.testing.assert_allclose(normals, spec_normals, atol=1e-6)


def test_default_weights_apply_when_no_weights_are_given(tmp_path):
    rig = load_gltf(_model(tmp_path))
    pose = rig.skeleton.forward_kinematics()
    by_default = skinlab.skin(rig.binding, pose, morph_targets=rig.morph_targets)[0]
    expected = rig.mesh.positions + 0.25 * RAISE + 0.5 * WIDEN  # at rest the joint matrices are the identity
    np.testing.assert_allclose(by_default, expected, atol=1e-6)
    np.testing.assert_allclose(skinlab.skin(rig.binding, pose)[0], rig.mesh.positions, atol=1e-12)


def test_apply_morph_is_the_weighted_sum_of_offsets():
    positions = RNG.normal(size=(5, 3))
    targets = RNG.normal(size=(3, 5, 3))
    weights = np.array([0.5, 0.0, -2.0])
    expected = positions.copy()
    for v in range(5):
        for t in range(3):
            expected[v] += weights[t] * targets[t, v]
    np.testing.assert_allclose(skinlab.apply_morph(positions, targets, weights), expected, atol=1e-12)
    with pytest.raises(ValueError, match=r"targets: expected shape \(2, 5, 3\)"):
        skinlab.apply_morph(positions, targets, weights[:2])


@pytest.mark.parametrize("interpolation", ["LINEAR", "CUBICSPLINE"])
def test_morph_targets_are_written_back_validly(tmp_path, interpolation):
    rig = load_gltf(_model(tmp_path, interpolation))
    blink = skinlab.WeightTrack([1], [0.0, 0.25], [[0.0], [1.0]], "step")  # an animation of weights alone
    targets = skinlab.MorphTargets(
        rig.morph_targets.positions,
        rig.morph_targets.normals,
        rig.morph_targets.names,
        rig.morph_targets.default_weights,
        {**rig.morph_targets.animations, "blink": (blink,)},
    )
    path = save_gltf(
        tmp_path / "written.glb", rig.mesh, rig.skeleton, rig.binding, rig.animations, morph_targets=targets
    )
    issues = validate(path)
    assert (issues["numErrors"], issues["numWarnings"], issues["messages"]) == (0, 0, [])
    back = load_gltf(path).morph_targets
    assert back.names == targets.names and sorted(back.animations) == ["bend", "blink"]
    np.testing.assert_array_equal(back.positions, targets.positions)
    np.testing.assert_array_equal(back.normals, targets.normals)
    np.testing.assert_allclose(back.default_weights, targets.default_weights)
    for t in (0.0, 0.1, 0.3, 0.7, 1.2, 2.0):
        for name in ("bend", "blink"):
            np.testing.assert_allclose(back.weights(name, t), targets.weights(name, t), atol=1e-6)
    for t in (0.3, 1.2):  # the written file skins as the specification says, to the same positions
        np.testing.assert_allclose(_spec(path, t)[1], _skinlab(rig, t)[1], atol=1e-5)


def test_weight_tracks_of_several_parts_are_written_as_one_channel(tmp_path):
    rig = load_gltf(_model(tmp_path))
    tracks = (
        skinlab.WeightTrack([0], [0.0, 1.0], [[0.0], [1.0]]),
        skinlab.WeightTrack([1], [0.5, 2.0], [[1.0], [0.0]]),
    )
    targets = skinlab.MorphTargets(rig.morph_targets.positions, names=("a", "b"), animations={"bend": tracks})
    path = save_gltf(
        tmp_path / "joined.gltf", rig.mesh, rig.skeleton, rig.binding, rig.animations, morph_targets=targets
    )
    back = load_gltf(path).morph_targets
    for t in np.linspace(0.0, 2.5, 11):
        np.testing.assert_allclose(back.weights("bend", t), targets.weights("bend", t), atol=1e-6)
    step = (skinlab.WeightTrack([1], [0.5, 2.0], [[1.0], [0.0]], "step"),)
    mixed = skinlab.MorphTargets(rig.morph_targets.positions, animations={"bend": tracks[:1] + step})
    with pytest.raises(ValueError, match=r"animations\['bend'\]: weight tracks with different key times"):
        save_gltf(tmp_path / "mixed.gltf", rig.mesh, rig.skeleton, rig.binding, morph_targets=mixed)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_morph_files_raise_value_error_or_load(tmp_path, data):
    """The morph model with eyes, mutated as test_gltf mutates the samples: a ValueError naming
    the file, or a rig that morphs and skins to finite numbers at every animation's weights."""
    g, _ = build.two_joint_model(eyes=True, targets=[{"POSITION": RAISE, "NORMAL": NORMAL}, {"POSITION": WIDEN}])
    g.doc["meshes"][0].update(weights=[0.25, 0.5], extras={"targetNames": ["raise", "widen"]})
    sampler = {"input": g.accessor([[0.0], [1.0]], bounds=True), "output": g.accessor([[0.0], [1.0], [1.0], [0.0]])}
    g.doc["animations"] = [
        {"samplers": [sampler], "channels": [{"sampler": 0, "target": {"node": 2, "path": "weights"}}]}
    ]
    doc = json.loads(g.write(tmp_path / "morph.gltf").read_text())
    places = [p for p in fuzz.paths(doc) if p[:1] != ("buffers",)]
    fuzz.mutate(doc, data, places)
    path = tmp_path / "fuzz.gltf"
    path.write_text(json.dumps(doc))
    fuzz.load_or_value_error(path)


def test_a_sparse_target_is_zero_but_at_its_indices(tmp_path):
    """A sparse accessor without a buffer view (what exporters write for a blink that moves a
    few vertices): zeros, and the sparse values at the listed vertices (spec section 3.6.2.3)."""
    g, _ = build.two_joint_model()
    moved = np.array([[0.0, 0.1, 0.0], [0.5, 0.0, -0.2]])
    sparse = {
        "count": 2,
        "indices": {"bufferView": g.view(np.array([1, 6], "<u2").tobytes()), "componentType": 5123},
        "values": {"bufferView": g.view(moved.astype("<f4").tobytes())},
    }
    g.doc["accessors"].append(
        {"componentType": 5126, "count": N, "type": "VEC3", "sparse": sparse, "min": [0, 0, -0.2], "max": [0.5, 0.1, 0]}
    )
    g.doc["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": len(g.doc["accessors"]) - 1}]
    offsets = load_gltf(g.write(tmp_path / "sparse.gltf")).morph_targets.positions[0]
    expected = np.zeros((N, 3))
    expected[[1, 6]] = moved
    np.testing.assert_allclose(offsets, expected, rtol=1e-7)


def test_morph_offsets_follow_a_scaled_armature_the_binding_bakes_in(tmp_path):
    """The armature scaled 0.01 above the root joint with the unscaled inverse binds: skinlab binds
    the mesh at that scale, and the offsets with it, so that morph then skin is still the spec's."""
    doc = json.loads(_model(tmp_path).read_text())
    doc["nodes"].append({"name": "armature", "scale": [0.01, 0.01, 0.01], "children": [0]})
    doc["scenes"][0]["nodes"] = [len(doc["nodes"]) - 1, 2]
    path = tmp_path / "armature.gltf"
    path.write_text(json.dumps(doc))
    rig = load_gltf(path)
    for t in (0.0, 0.7, 1.5):
        _, spec_positions, spec_normals = _spec(path, t)
        _, positions, normals = _skinlab(rig, t)
        np.testing.assert_allclose(positions, spec_positions, atol=1e-8)
        np.testing.assert_allclose(normals, spec_normals, atol=1e-6)


def test_a_static_mesh_morphs_its_normals_as_the_file_does_under_an_uneven_scale(tmp_path):
    """Static node scaled (2, 0.5, 1): the spec's normal is normalize(M^-T (n + Σ W dn)), M the world matrix."""
    g = build.Gltf()
    positions, triangles = build.strip()
    normals = np.tile([0.0, 0.6, 0.8], (N, 1))
    attributes = {"POSITION": g.accessor(positions, bounds=True), "NORMAL": g.accessor(normals)}
    targets = [{"POSITION": g.accessor(RAISE, bounds=True), "NORMAL": g.accessor(NORMAL)}]
    g.mesh([{"attributes": attributes, "indices": g.accessor(triangles.reshape(-1, 1), 5123), "targets": targets}])
    g.node(name="plank", mesh=0, scale=[2.0, 0.5, 1.0], rotation=[0.0, 0.0, np.sin(0.3), np.cos(0.3)])
    path = g.write(tmp_path / "static_morph.gltf")
    rig = load_gltf(path)
    doc, buffers = reference.read(path)
    world = reference.world_matrices(doc, buffers)[0]
    for w in (0.0, 0.4, 1.0):
        morphed = rig.morph_targets.apply(rig.mesh, [w])
        expected = (normals + w * NORMAL) @ np.linalg.inv(world[:3, :3])  # rows: (M^-T n)^T = n^T M^-1
        expected /= np.linalg.norm(expected, axis=1, keepdims=True)
        np.testing.assert_allclose(morphed.normals, expected, atol=1e-6)
        moved = (positions + w * RAISE) @ world[:3, :3].T + world[:3, 3]
        np.testing.assert_allclose(morphed.positions, moved, atol=1e-6)
