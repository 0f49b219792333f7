"""glTF 2.0 skins and animations (skinlab.formats.gltf), checked against gltf_reference."""

import base64
import copy
import json
import re
import struct
from pathlib import Path

import gltf_fuzz as fuzz
import gltf_reference as reference
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import skinlab
from skinlab.core.skinning import skin_reference
from skinlab.formats.gltf import load_gltf

DATA = Path(skinlab.__file__).parent / "models" / "data"
SAMPLES = ["SimpleSkin.gltf", "RiggedSimple.gltf", "Fox.gltf", "Fox.glb"]


def _skinlab_positions(rig, animation=None, t=0.0):
    skeleton = rig.skeleton.copy()
    if animation is not None:
        rig.animations[animation].apply(skeleton, t, loop=False)
    return skinlab.skin(rig.binding, skeleton.forward_kinematics())[0]


def _check_against_reference(path, rig, times=(0.0,)):
    size = np.ptp(rig.mesh.positions, axis=0).max()
    np.testing.assert_allclose(_skinlab_positions(rig), reference.skinned_positions(path), atol=1e-6 * size)
    for a, name in enumerate(rig.animations):
        for t in times:
            expected = reference.skinned_positions(path, animation=a, t=t)
            np.testing.assert_allclose(_skinlab_positions(rig, name, t), expected, atol=1e-6 * size)


@pytest.mark.parametrize("name", SAMPLES)
def test_sample_rigs_skin_as_the_specification_says(name):
    path = DATA / name
    rig = load_gltf(path)
    times = (-1.0, 0.0, 0.05, 0.3, 0.71, 1.9, 2.5, 3.3, 99.0)
    _check_against_reference(path, rig, times)


def test_fox_has_its_joints_animations_and_timing():
    rig = load_gltf(DATA / "Fox.gltf")
    assert rig.skeleton.n_bones == 24 and rig.skeleton.names[:3] == ("_rootJoint", "b_Root_00", "b_Hip_01")
    assert rig.mesh.n_vertices == 1728
    assert sorted(rig.animations) == ["Run", "Survey", "Walk"]
    walk = rig.animations["Walk"]
    np.testing.assert_allclose(walk.times[[0, -1]], [0.0, 0.7083333134651184])
    assert walk.translated == ("b_Hip_01",)
    glb = load_gltf(DATA / "Fox.glb")
    np.testing.assert_array_equal(glb.binding.weights, rig.binding.weights)
    np.testing.assert_array_equal(glb.animations["Run"].rotations, rig.animations["Run"].rotations)


def test_unnamed_joints_and_a_first_key_after_zero():
    rig = load_gltf(DATA / "RiggedSimple.gltf")
    assert rig.skeleton.names == ("node2", "node3")
    animation = rig.animations["animation0"]
    assert animation.times[0] > 0.04
    skeleton = rig.skeleton.copy()
    animation.apply(skeleton, 0.0, loop=False)
    before = skeleton.forward_kinematics().heads
    animation.apply(skeleton, animation.times[0], loop=False)
    np.testing.assert_allclose(skeleton.forward_kinematics().heads, before)


def test_bone_local_copies_are_inverse_bind_matrices_applied_to_the_rest_vertex():
    rig = load_gltf(DATA / "Fox.gltf")
    binding = rig.binding
    vertex, influence = 100, 0
    bone = binding.bone_indices[vertex, influence]
    joint_space = rig.inverse_bind_matrices[bone] @ np.append(rig.mesh.positions[vertex], 1.0)
    frame = skinlab.quaternion.conjugate(rig.skeleton.frame_rotation(rig.skeleton.names[bone]))
    np.testing.assert_allclose(
        binding.local_positions[vertex, influence], skinlab.quaternion.rotate(joint_space[:3], frame), atol=1e-6
    )


@pytest.mark.parametrize("name", ["SimpleSkin.gltf", "RiggedSimple.gltf", "Fox.gltf"])
def test_the_bind_pose_is_the_inverse_of_the_inverse_bind_matrices(name):
    rig = load_gltf(DATA / name)
    bind = rig.binding.bind_pose
    ibm = rig.inverse_bind_matrices
    size = np.abs(ibm[:, :3, 3]).max() + 1.0
    np.testing.assert_allclose(np.linalg.inv(bind.joint_matrices()), ibm, atol=1e-6 * size)
    u, _, vt = np.linalg.svd(ibm[:, :3, :3])  # the rotations the file binds at: polar factors, by SVD
    expected = skinlab.quaternion.from_matrix(np.swapaxes(u @ vt, 1, 2))
    np.testing.assert_allclose(np.abs(np.sum(bind.joint_orientations * expected, axis=1)), 1.0, atol=1e-12)


# ------------------------------------------------------------------------ building variants
def _document(name):
    return json.loads((DATA / name).read_text())


def _add_buffer(doc, data: bytes, stride=None):
    doc["buffers"].append(
        {"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}
    )
    view = {"buffer": len(doc["buffers"]) - 1, "byteLength": len(data)}
    if stride:
        view["byteStride"] = stride
    doc["bufferViews"].append(view)
    return len(doc["bufferViews"]) - 1


def _add_accessor(doc, array, component, kind, **extra):
    array = np.asarray(array)
    dtype = reference.DTYPES[component]
    view = _add_buffer(doc, array.astype(dtype).tobytes())
    doc["accessors"].append(
        {"bufferView": view, "componentType": component, "count": len(array), "type": kind, **extra}
    )
    return len(doc["accessors"]) - 1


def _write(tmp_path, doc, name="variant.gltf"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def test_the_skinned_mesh_nodes_own_transform_is_ignored(tmp_path):
    doc = _document("SimpleSkin.gltf")
    doc["nodes"][0].update(
        translation=[5.0, -2.0, 1.0], rotation=[0.0, 0.7071068, 0.0, 0.7071068], scale=[3.0, 1.0, 2.0]
    )
    moved = load_gltf(_write(tmp_path, doc))
    plain = load_gltf(DATA / "SimpleSkin.gltf")
    for t in (0.0, 2.0):
        np.testing.assert_array_equal(
            _skinlab_positions(moved, "animation0", t), _skinlab_positions(plain, "animation0", t)
        )


def test_external_buffers_read_like_embedded_ones(tmp_path):
    doc = _document("SimpleSkin.gltf")
    for k, buffer in enumerate(doc["buffers"]):
        (tmp_path / f"part {k}.bin").write_bytes(base64.b64decode(buffer["uri"].split(",", 1)[1]))
        buffer["uri"] = f"part%20{k}.bin"
    external = load_gltf(_write(tmp_path, doc))
    embedded = load_gltf(DATA / "SimpleSkin.gltf")
    np.testing.assert_array_equal(external.binding.local_positions, embedded.binding.local_positions)


def test_normalized_integer_weights_and_sparse_positions(tmp_path):
    doc = _document("SimpleSkin.gltf")
    path = DATA / "SimpleSkin.gltf"
    d, buffers = reference.read(path)
    weights = reference.accessor(d, buffers, 3)
    quantized = np.round(weights * 255).astype(np.uint8)
    doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = _add_accessor(
        doc, quantized, 5121, "VEC4", normalized=True
    )
    indices = _add_buffer(doc, np.array([2, 7], np.uint16).tobytes() + b"\0\0")
    values = _add_buffer(doc, np.array([[0.2, 0.6, 0.1], [-0.3, 1.7, 0.4]], np.float32).tobytes())
    doc["accessors"][1]["sparse"] = {
        "count": 2,
        "indices": {"bufferView": indices, "componentType": 5123},
        "values": {"bufferView": values},
    }
    variant = _write(tmp_path, doc)
    rig = load_gltf(variant)
    np.testing.assert_allclose(rig.mesh.positions[7], [-0.3, 1.7, 0.4], rtol=1e-7)
    _check_against_reference(variant, rig, (0.5, 2.2, 4.0))


def test_byte_stride_interleaved_attributes(tmp_path):
    doc = _document("SimpleSkin.gltf")
    d, buffers = reference.read(DATA / "SimpleSkin.gltf")
    positions = reference.accessor(d, buffers, 1).astype(np.float32)
    interleaved = np.zeros((len(positions), 5), np.float32)
    interleaved[:, 1:4] = positions
    view = _add_buffer(doc, interleaved.tobytes(), stride=20)
    doc["accessors"].append({"bufferView": view, "byteOffset": 4, "componentType": 5126, "count": 10, "type": "VEC3"})
    doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = len(doc["accessors"]) - 1
    rig = load_gltf(_write(tmp_path, doc))
    np.testing.assert_array_equal(rig.mesh.positions, positions)


def test_a_skin_without_inverse_bind_matrices(tmp_path):
    doc = _document("SimpleSkin.gltf")
    del doc["skins"][0]["inverseBindMatrices"]
    variant = _write(tmp_path, doc)
    _check_against_reference(variant, load_gltf(variant), (1.0, 3.0))


def test_several_primitives_merge_into_one_mesh(tmp_path):
    doc = _document("SimpleSkin.gltf")
    doc["meshes"][0]["primitives"].append(copy.deepcopy(doc["meshes"][0]["primitives"][0]))
    variant = _write(tmp_path, doc)
    rig = load_gltf(variant)
    assert (rig.mesh.n_vertices, rig.mesh.n_triangles) == (20, 16)
    _check_against_reference(variant, rig, (1.0, 3.0))


@pytest.mark.parametrize("mode", ["STEP", "CUBICSPLINE"])
def test_step_and_cubic_spline_samplers(tmp_path, mode):
    doc = _document("SimpleSkin.gltf")
    d, buffers = reference.read(DATA / "SimpleSkin.gltf")
    sampler = doc["animations"][0]["samplers"][0]
    sampler["interpolation"] = mode
    if mode == "CUBICSPLINE":
        values = reference.accessor(d, buffers, sampler["output"])
        rng = np.random.default_rng(4)
        triples = np.stack(
            [rng.normal(scale=0.3, size=values.shape), values, rng.normal(scale=0.3, size=values.shape)], 1
        )
        sampler["output"] = _add_accessor(doc, triples.reshape(-1, 4), 5126, "VEC4")
    variant = _write(tmp_path, doc)
    rig = load_gltf(variant)
    times = reference.accessor(d, buffers, 5)[:, 0]
    fractions = np.array([0.0, 1 / 16, 3 / 8, 0.5, 0.9])  # exact anywhere in a segment, not only at keys
    checked = (times[:-1, None] + np.diff(times)[:, None] * fractions).ravel()
    _check_against_reference(variant, rig, np.concatenate([checked, times[-1:]]))


def test_more_than_four_influences_keep_the_four_largest_with_one_warning(tmp_path):
    doc = _document("SimpleSkin.gltf")
    primitive = doc["meshes"][0]["primitives"][0]["attributes"]
    extra = np.zeros((10, 4))
    extra[:3] = [0.01, 0.02, 0.03, 0.04]  # vertices 0-2 get five to six influences
    primitive["JOINTS_1"] = _add_accessor(doc, np.zeros((10, 4)), 5123, "VEC4")
    primitive["WEIGHTS_1"] = _add_accessor(doc, extra, 5126, "VEC4")
    d, buffers = reference.read(DATA / "SimpleSkin.gltf")
    weights = np.concatenate([reference.accessor(d, buffers, 3), extra], axis=1)
    weights /= weights.sum(axis=1, keepdims=True)
    ranked = -np.sort(-weights, axis=1)
    dropped = ranked[:, 4:].sum(axis=1)
    with pytest.warns(UserWarning) as caught:
        rig = load_gltf(_write(tmp_path, doc))
    assert len(caught) == 1
    assert "3 vertices have more than 4 influences" in str(caught[0].message)
    assert f"was {dropped.max():.6g})" in str(caught[0].message)
    np.testing.assert_allclose(rig.binding.weights, ranked[:, :4] / ranked[:, :4].sum(axis=1, keepdims=True))


# ---------------------------------------------------------------------------------- errors
def _set(path_, value):
    def edit(doc):
        *parents, last = path_
        target = doc
        for key in parents:
            target = target[key]
        target[last] = value

    return edit


def _truncate_buffer(doc):
    uri = doc["buffers"][0]["uri"]
    doc["buffers"][0]["uri"] = uri[: len(uri) - 40]


def _nan_weights(doc):
    d, buffers = reference.read(DATA / "SimpleSkin.gltf")
    weights = reference.accessor(d, buffers, 3)
    weights[4, 1] = np.nan
    doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = _add_accessor(doc, weights, 5126, "VEC4")


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (_set(["accessors", 1, "count"], 1000), "accessors[1].count: 1000 elements need"),
        (_set(["skins", 0, "joints", 1], 99), "skins[0].joints[1]: 99 is not an index into nodes"),
        (_set(["skins", 0, "joints"], [1]), "attributes.JOINTS_0: vertex 0 names joint 1, the skin has 1"),
        (_set(["meshes", 0, "primitives", 0, "indices"], 42), "meshes[0].primitives[0].indices: 42 is not an index"),
        (_truncate_buffer, "buffers[0].byteLength: says 168 bytes"),
        (_set(["buffers", 0, "uri"], "data:application/gltf-buffer;base64,@@@@"), "buffers[0].uri: the base64 data"),
        (_nan_weights, "is NaN or infinite"),
        (_set(["nodes", 2, "children"], [1]), "its ancestors form a cycle"),
        (_set(["animations", 0, "channels", 0, "target", "path"], "scale"), "animations[0].samplers[0].output: scale"),
        (_set(["accessors", 2, "componentType"], 5127), "accessors[2].componentType: 5127"),
        (_set(["asset", "version"], "1.0"), "asset.version"),
    ],
)
def test_bad_files_name_the_place(tmp_path, edit, message):
    doc = _document("SimpleSkin.gltf")
    edit(doc)
    with pytest.raises(ValueError, match=re.escape(message)):
        load_gltf(_write(tmp_path, doc))


def test_animated_scale_is_refused_naming_the_channel(tmp_path):
    doc = _document("SimpleSkin.gltf")
    times = doc["animations"][0]["samplers"][0]["input"]
    output = _add_accessor(doc, np.linspace([1, 1, 1], [1, 3, 1], 12), 5126, "VEC3")
    doc["animations"][0]["samplers"].append({"input": times, "output": output})
    doc["animations"][0]["channels"].append({"sampler": 1, "target": {"node": 2, "path": "scale"}})
    with pytest.raises(ValueError, match=r"animations\[0\]\.channels\[1\]: animated scale of node 'node2'"):
        load_gltf(_write(tmp_path, doc))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"asset": {"version": "2.0"},\n "nodes": [,]}', "line 2: malformed JSON"),
        ('{"asset": {"version": "2.0"}, "nodes": [{"translation": [NaN, 0, 0]}]}', "line 1: malformed JSON"),
        ("[" * 5000 + "]" * 5000, "line 1: the JSON is nested deeper than 128 arrays and objects"),
        ("[1, 2]", "the top level must be a JSON object"),
    ],
)
def test_malformed_json_names_the_line(tmp_path, text, message):
    path = tmp_path / "bad.gltf"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError, match=re.escape(f"{path}: {message}")):
        load_gltf(path)


def test_a_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "bom.gltf"
    path.write_bytes(b"\xef\xbb\xbf" + (DATA / "SimpleSkin.gltf").read_bytes())
    np.testing.assert_array_equal(load_gltf(path).mesh.positions, load_gltf(DATA / "SimpleSkin.gltf").mesh.positions)


def test_two_channels_for_one_target_are_refused(tmp_path):
    doc = _document("SimpleSkin.gltf")
    channel = doc["animations"][0]["channels"][0]
    doc["animations"][0]["channels"].append(json.loads(json.dumps(channel)))  # the specification forbids a repeat
    with pytest.raises(ValueError, match=r"animations\[0\]\.channels\[1\]\.target: a second channel for node"):
        load_gltf(_write(tmp_path, doc))


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (_set(["accessors", 1, "byteOffset"], 2), "accessors[1].byteOffset: 2 is not a multiple of the component size"),
        (_set(["accessors", 1, "byteOffset"], -4), "accessors[1].byteOffset: expected an integer >= 0, got -4"),
        (_set(["accessors", 1, "count"], 0), "accessors[1].count: expected an integer >= 1, got 0"),
        (_set(["accessors", 1, "count"], 2.0), "accessors[1].count: expected an integer >= 1, got 2.0"),
        (_set(["accessors", 1, "componentType"], 5126.0), "accessors[1].componentType: 5126.0 is not"),
        (_set(["accessors", 1, "type"], ["VEC3"]), "accessors[1].type: ['VEC3'] is not a glTF accessor type"),
        (_set(["accessors", 1, "normalized"], True), "accessors[1].normalized: only integer components"),
        (_set(["accessors", 1, "bufferView"], 9), "accessors[1].bufferView: 9 is not an index into bufferViews"),
    ],
)
def test_bad_float_accessors_name_the_field(tmp_path, edit, message):
    doc = _document("SimpleSkin.gltf")
    edit(doc)
    with pytest.raises(ValueError, match=re.escape(message)):
        load_gltf(_write(tmp_path, doc))


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda raw: b"glTf" + raw[4:], "GLB header: magic is b'glTf'"),
        (lambda raw: raw[:8] + struct.pack("<I", len(raw) + 4) + raw[12:], "GLB header: length says"),
        (lambda raw: raw[: len(raw) - 100], "GLB header: length says"),
    ],
)
def test_bad_glb_containers(tmp_path, edit, message):
    path = tmp_path / "bad.glb"
    path.write_bytes(edit((DATA / "Fox.glb").read_bytes()))
    with pytest.raises(ValueError, match=re.escape(message)):
        load_gltf(path)


def test_wrong_argument_types():
    with pytest.raises(TypeError, match="skin"):
        load_gltf(DATA / "SimpleSkin.gltf", skin="0")
    with pytest.raises(ValueError, match="skins: the file has 1 skins, skin 3"):
        load_gltf(DATA / "SimpleSkin.gltf", skin=3)


# ------------------------------------------------------------------------------------ fuzz
FUZZED = {name: _document(name) for name in ("SimpleSkin.gltf", "RiggedSimple.gltf", "Fox.gltf")}
FUZZED_PATHS = {name: list(fuzz.paths(doc)) for name, doc in FUZZED.items()}


@pytest.mark.parametrize("name", FUZZED)  # 150 each here; tests/formats/test_fuzz_hostile.py mutates further
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_files_raise_value_error_or_load(tmp_path, name, data):
    doc = copy.deepcopy(FUZZED[name])
    fuzz.mutate(doc, data, FUZZED_PATHS[name])
    fuzz.load_or_value_error(_write(tmp_path, doc, "fuzz.gltf"))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    flips=st.lists(
        st.tuples(st.one_of(st.integers(0, 1500), st.integers(0, 162851)), st.integers(0, 255)), min_size=1, max_size=8
    )
)
def test_mutated_glb_bytes_raise_value_error_or_load(tmp_path, flips):
    raw = bytearray((DATA / "Fox.glb").read_bytes())
    for position, value in flips:
        raw[position % len(raw)] = value
    path = tmp_path / "fuzz.glb"
    path.write_bytes(bytes(raw))
    fuzz.load_or_value_error(path)


def test_every_shipped_sample_loads_and_the_package_data_stays_small():
    from skinlab.models.samples import DATA, SAMPLES

    for name in SAMPLES:
        loaded = skinlab.sample(name)
        skeleton = loaded.skeleton if isinstance(loaded, skinlab.Rig) else loaded[0]
        assert skeleton.n_bones >= 2
    assert sum(f.stat().st_size for f in DATA.iterdir()) < 2_000_000
    assert all(SAMPLES[name] in (DATA / "LICENSES.md").read_text() for name in SAMPLES)
    with pytest.raises(ValueError, match="name: expected one of"):
        skinlab.sample("dragon")


# ------------------------------------------------------------------------------ static scale
def _set_inverse_binds(doc, matrices):
    """Replace skin 0's inverse bind matrices by ``matrices`` (n, 4, 4), column-major in the file."""
    flat = np.asarray(matrices).transpose(0, 2, 1).reshape(len(matrices), 16)
    doc["skins"][0]["inverseBindMatrices"] = _add_accessor(doc, flat, 5126, "MAT4")


def _bind_at_rest(doc):
    """Inverse bind matrices that are the inverses of the joints' rest world matrices (what exporters write)."""
    world = reference.rest_world_matrices(doc)
    _set_inverse_binds(doc, np.linalg.inv([world[j] for j in doc["skins"][0]["joints"]]))


def _armature(doc, **transform):
    """Put SimpleSkin's root joint under a new node with ``transform`` (TRS or matrix)."""
    doc["nodes"].append({"name": "armature", "children": [1], **transform})
    doc["scenes"][0]["nodes"] = [0, len(doc["nodes"]) - 1]


def _check_all_methods_against_reference(path, rig, times):
    _check_against_reference(path, rig, times)
    skeleton = rig.skeleton.copy()
    for name in rig.animations:
        for t in times:
            rig.animations[name].apply(skeleton, t, loop=False)
            pose = skeleton.forward_kinematics()
            np.testing.assert_allclose(
                skinlab.skin(rig.binding, pose, method="palette")[0], skinlab.skin(rig.binding, pose)[0], atol=1e-9
            )


@pytest.mark.parametrize("bind", ["at the scaled rest", "as before the scale"])
def test_an_armature_scaled_0_01_skins_as_the_specification_says(tmp_path, bind):
    doc = _document("SimpleSkin.gltf")
    _armature(doc, scale=[0.01, 0.01, 0.01], translation=[0.3, 0.0, -0.2])
    if bind == "at the scaled rest":
        _bind_at_rest(doc)
    variant = _write(tmp_path, doc)
    rig = load_gltf(variant)
    size = np.ptp(reference.skinned_positions(variant), axis=0).max()
    assert size < 0.05 if bind == "as before the scale" else size > 0.5  # the spec shrinks an unscaled bind
    _check_all_methods_against_reference(variant, rig, (0.0, 0.7, 1.9, 3.3, 5.0))
    written = skinlab.save_gltf(tmp_path / "written.glb", rig.mesh, rig.skeleton, rig.binding, rig.animations)
    for t in (0.7, 3.3):  # the baked rig writes a file without scale that skins the same
        np.testing.assert_allclose(
            reference.skinned_positions(written, animation=0, t=t),
            reference.skinned_positions(variant, animation=0, t=t),
            atol=1e-6 * size,
        )


def _check_sheared_against_reference(path, rig, times=None):
    """``"lbs"`` and ``"palette"`` equal the specification's skinning to 1e-9 at every time of every
    animation (``None``: every fourth key time of each, where the samplers agree exactly) and at
    rest; the rigid-only methods refuse the sheared poses."""
    size = max(1.0, np.ptp(rig.mesh.positions, axis=0).max())
    assert rig.skeleton.has_linear and not rig.binding.bind_pose.rigid
    cases = [(None, None, 0.0)] + [
        (a, name, t)
        for a, name in enumerate(rig.animations)
        for t in (rig.animations[name].times[::4] if times is None else times)
    ]
    for index, name, t in cases:
        skeleton = rig.skeleton.copy()
        if name is not None:
            rig.animations[name].apply(skeleton, t, loop=False)
        pose = skeleton.forward_kinematics()
        expected = reference.skinned_positions(path, animation=index, t=t)
        for method in ("lbs", "palette"):
            np.testing.assert_allclose(skinlab.skin(rig.binding, pose, method=method)[0], expected, atol=1e-9 * size)
    for refused in (lambda: skinlab.skin(rig.binding, pose, method="dqs"), lambda: skin_reference(rig.binding, pose)):
        with pytest.raises(ValueError, match=re.escape("cannot represent; use method=")):
            refused()


def _spec_matrices(path, rig, animation=None, t=0.0):
    """The specification's global matrix and joint matrix of every joint at time ``t``, in the rig's
    bone order (``rig.joint_nodes``), from the independent reference."""
    doc, buffers = reference.read(path)
    world = reference.world_matrices(doc, buffers, animation, t)
    joint = reference.joint_matrices(doc, buffers, 0, animation, t)
    skin_order = doc["skins"][0]["joints"]
    return np.array([world[j] for j in rig.joint_nodes]), np.array(
        [joint[skin_order.index(j)] for j in rig.joint_nodes]
    )


def test_a_non_uniform_scale_above_the_root_joint_under_a_turning_joint(tmp_path):
    doc = _document("SimpleSkin.gltf")
    _armature(doc, scale=[1.0, 2.0, 0.5], rotation=[0.0, 0.0, 0.25881905, 0.96592583])
    animated = _write(tmp_path, doc, "animated.gltf")
    rig = load_gltf(animated)
    times = (0.0, 0.37, 0.7, 1.9, 2.45, 3.3, 5.0)
    _check_sheared_against_reference(animated, rig, times)
    for t in times:  # the skeleton's joint matrices are the file's world matrices
        skeleton = rig.skeleton.copy()
        rig.animations["animation0"].apply(skeleton, t, loop=False)
        np.testing.assert_allclose(
            skeleton.forward_kinematics().joint_matrices(), _spec_matrices(animated, rig, 0, t)[0], atol=1e-12
        )


def test_a_matrix_node_with_non_uniform_scale_above_the_root_joint(tmp_path):
    doc = _document("SimpleSkin.gltf")
    rng = np.random.default_rng(5)
    turn = skinlab.quaternion.to_matrix(skinlab.quaternion.normalize(rng.normal(size=4)))
    matrix = np.eye(4)
    matrix[:3, :3] = turn @ np.diag([0.5, 1.5, 1.0]) @ turn.T  # a stretch along a tilted axis
    matrix[:3, 3] = [0.1, -0.4, 0.2]
    _armature(doc, matrix=matrix.T.ravel().tolist())
    del doc["animations"]
    _bind_at_rest(doc)
    variant = _write(tmp_path, doc)
    _check_all_methods_against_reference(variant, load_gltf(variant), (0.0,))


@pytest.mark.parametrize("bind", ["at the scaled rest", "as the file had it"])
def test_non_uniform_static_scale_on_a_joint_with_rotations_below_it(tmp_path, bind):
    doc = _document("Fox.gltf")
    spine = next(i for i, node in enumerate(doc["nodes"]) if node.get("name") == "b_Spine01_02")
    doc["nodes"][spine]["scale"] = [1.3, 0.8, 1.1]
    if bind == "at the scaled rest":
        _bind_at_rest(doc)
    animated = _write(tmp_path, doc, "animated.gltf")
    rig = load_gltf(animated)
    head = rig.skeleton.index("b_Head_05")
    assert rig.skeleton.forward_kinematics().linear is not None
    turned = rig.animations["Survey"].rotations[:, head]
    assert np.ptp(turned, axis=0).max() > 0.1  # the head below the scaled spine turns
    _check_sheared_against_reference(animated, rig)


@pytest.mark.parametrize("turned", ["the joint below", "the joint above"])
def test_an_uneven_scale_on_a_node_between_two_joints(tmp_path, turned):
    doc = _document("SimpleSkin.gltf")
    doc["nodes"].append(
        {"name": "between", "scale": [1.0, 1.6, 0.7], "rotation": [0.0, 0.0, 0.6, 0.8], "children": [2]}
    )
    doc["nodes"][1]["children"] = [len(doc["nodes"]) - 1]
    _bind_at_rest(doc)
    if turned == "the joint above":
        doc["animations"][0]["channels"][0]["target"]["node"] = 1
    variant = _write(tmp_path, doc)
    rig = load_gltf(variant)
    assert rig.skeleton.pre_linear("node2") is not None
    _check_sheared_against_reference(variant, rig, (0.0, 0.7, 1.9, 3.3))


@pytest.mark.parametrize("name", SAMPLES)
def test_rigs_without_uneven_scale_stay_rigid(name):
    rig = load_gltf(DATA / name)
    assert not rig.skeleton.has_linear and rig.binding.bind_pose.rigid
    size = np.ptp(rig.mesh.positions, axis=0).max()
    skeleton = rig.skeleton.copy()
    for animation in rig.animations.values():
        animation.apply(skeleton, 0.5 * animation.times[-1], loop=False)
        pose = skeleton.forward_kinematics()
        assert pose.linear is None
        np.testing.assert_allclose(
            skinlab.skin(rig.binding, pose)[0], skin_reference(rig.binding, pose)[0], atol=1e-9 * size
        )
        assert np.isfinite(skinlab.skin(rig.binding, pose, method="dqs")[0]).all()


def test_a_translation_channel_below_an_uneven_scale_moves_the_joint_as_the_file_does(tmp_path):
    doc = _document("SimpleSkin.gltf")
    doc["nodes"].append({"name": "between", "scale": [0.5, 1.0, 2.0], "children": [2]})
    doc["nodes"][1].update(scale=[1.4, 0.6, 1.0], children=[len(doc["nodes"]) - 1])
    _bind_at_rest(doc)
    times = doc["animations"][0]["samplers"][0]["input"]
    path = np.linspace([0.0, 1.0, 0.0], [0.7, 1.3, -0.4], 12)
    output = _add_accessor(doc, path, 5126, "VEC3")
    doc["animations"][0]["samplers"].append({"input": times, "output": output, "interpolation": "LINEAR"})
    doc["animations"][0]["channels"].append({"sampler": 1, "target": {"node": 2, "path": "translation"}})
    variant = _write(tmp_path, doc)
    rig = load_gltf(variant)
    assert rig.animations["animation0"].translated == ("node2",)
    _check_sheared_against_reference(variant, rig, (0.0, 0.7, 1.9, 3.3, 5.5))


def test_save_gltf_refuses_a_binding_whose_bind_pose_has_a_linear_part(tmp_path):
    doc = _document("SimpleSkin.gltf")
    doc["nodes"][1]["scale"] = [1.0, 2.0, 1.0]
    rig = load_gltf(_write(tmp_path, doc))
    rigid = skinlab.Skeleton.from_arrays(
        rig.skeleton.names,
        rig.skeleton.parents,
        rig.skeleton.lengths,
        rig.skeleton.rotations,
        [rig.skeleton.translation(n) for n in rig.skeleton.names],
    )
    with pytest.raises(ValueError, match=re.escape("binding: its bind pose has a linear part")):
        skinlab.save_gltf(tmp_path / "out.gltf", rig.mesh, rigid, rig.binding)


def test_a_sheared_rig_is_refused_by_save_gltf_and_the_gpu_quaternion_shaders(tmp_path):
    doc = _document("SimpleSkin.gltf")
    doc["nodes"][1]["scale"] = [1.0, 2.0, 1.0]
    rig = load_gltf(_write(tmp_path, doc))
    with pytest.raises(ValueError, match=re.escape("skeleton: has linear maps")):
        skinlab.save_gltf(tmp_path / "out.glb", rig.mesh, rig.skeleton, rig.binding, rig.animations)
    from skinlab.render.renderer import _bone_uniforms

    pose = rig.skeleton.forward_kinematics()
    for method in ("lbs", "dqs"):
        with pytest.raises(ValueError, match=re.escape(f"the GPU's {method!r} shader (a quaternion per bone) cannot")):
            _bone_uniforms(rig.binding, pose, method)
    (palette,) = _bone_uniforms(rig.binding, pose, "palette")  # float32, transposed for GLSL
    expected = _spec_matrices(tmp_path / "variant.gltf", rig)[1]
    np.testing.assert_allclose(np.swapaxes(palette[: rig.skeleton.n_bones], 1, 2), expected, atol=1e-6)


def test_non_uniform_scale_on_an_animated_leaf_joint_follows_every_animation(tmp_path):
    doc = _document("Fox.gltf")
    head = next(i for i, node in enumerate(doc["nodes"]) if node.get("name") == "b_Head_05")
    doc["nodes"][head]["scale"] = [1.5, 0.7, 1.2]
    _bind_at_rest(doc)
    variant = _write(tmp_path, doc)
    rig = load_gltf(variant)
    _check_all_methods_against_reference(variant, rig, (0.0, 0.31, 1.2))


@pytest.mark.parametrize(
    ("scale", "message"),
    [
        ([1.0, 1e9, 1.0], "joint 'node1''s static scale is too uneven for float64 (its axes can differ 1e+09 times"),
        ([1e300, 2e300, 1e300], "the joints' static scale could carry the skinned mesh to"),
    ],
)
def test_an_uneven_scale_float64_cannot_skin_through_is_refused(tmp_path, scale, message):
    # the root joint (node 1) stretched unevenly, its child turned by the animation: an affine rig
    doc = _document("SimpleSkin.gltf")
    doc["nodes"][1]["scale"] = scale
    with pytest.raises(ValueError, match=re.escape(f"skins[0].joints: {message}")):
        load_gltf(_write(tmp_path, doc))
    doc["nodes"][1]["scale"] = [1.0, 1e7, 1.0]  # within both limits: loads and skins to finite numbers
    fuzz.load_or_value_error(_write(tmp_path, doc, "within.gltf"))
    assert load_gltf(tmp_path / "within.gltf").skeleton.has_linear


def test_inverse_binds_at_a_scale_the_nodes_do_not_share_skin_as_the_specification_says(tmp_path):
    doc = _document("SimpleSkin.gltf")
    d, buffers = reference.read(DATA / "SimpleSkin.gltf")
    matrices = reference.accessor(d, buffers, 4).reshape(-1, 4, 4).transpose(0, 2, 1)
    matrices[1] = matrices[1] @ np.diag([1.0, 3.0, 1.0, 1.0])
    _set_inverse_binds(doc, matrices)
    path = _write(tmp_path, doc)
    rig = load_gltf(path)  # the affine skeleton: its bind pose is the inverse bind matrices' inverses
    assert not rig.binding.bind_pose.rigid
    for t in (0.0, 0.7, 1.9, 3.3):
        skeleton = rig.skeleton.copy()
        rig.animations["animation0"].apply(skeleton, t, loop=False)
        expected = reference.skinned_positions(path, animation=0, t=t)
        np.testing.assert_allclose(skinlab.skin(rig.binding, skeleton.forward_kinematics())[0], expected, atol=1e-9)


def test_accessors_sharing_a_view_are_checked_each_on_its_own_elements(tmp_path):
    doc = _document("SimpleSkin.gltf")
    d, buffers = reference.read(DATA / "SimpleSkin.gltf")
    weights = reference.accessor(d, buffers, 3)
    spoiled = weights.copy()
    spoiled[6, 2] = np.nan
    view = _add_buffer(doc, np.concatenate([weights, spoiled]).astype(np.float32).tobytes())
    attributes = doc["meshes"][0]["primitives"][0]["attributes"]
    doc["accessors"].append({"bufferView": view, "componentType": 5126, "count": 10, "type": "VEC4"})
    attributes["WEIGHTS_0"] = len(doc["accessors"]) - 1
    rig = load_gltf(_write(tmp_path, doc, "clean.gltf"))
    np.testing.assert_allclose(rig.binding.weights.sum(axis=1), 1.0)
    doc["accessors"].append({"bufferView": view, "byteOffset": 160, "componentType": 5126, "count": 10, "type": "VEC4"})
    attributes["WEIGHTS_0"] = len(doc["accessors"]) - 1
    with pytest.raises(ValueError, match=re.escape(f"accessors[{len(doc['accessors']) - 1}]: element 6 is NaN")):
        load_gltf(_write(tmp_path, doc, "spoiled.gltf"))


_SCALES = st.one_of(
    st.lists(st.sampled_from([1.0, 0.01, 2.0, -1.0, 0.0, 1e-200, 1e308, 3]), min_size=3, max_size=3),
    st.sampled_from([None, [], [1.0, 1.0], "x", [True, 1, 1]]),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_files_with_random_static_scale_raise_value_error_or_load(tmp_path, data):
    doc = _document(data.draw(st.sampled_from(["SimpleSkin.gltf", "RiggedSimple.gltf"])))
    if data.draw(st.booleans()):
        doc["nodes"].append({"name": "armature", "children": [doc["scenes"][0]["nodes"][-1]]})
        doc["scenes"][0]["nodes"][-1] = len(doc["nodes"]) - 1
    for _ in range(data.draw(st.integers(1, 3))):
        node = doc["nodes"][data.draw(st.integers(0, len(doc["nodes"]) - 1))]
        if data.draw(st.booleans()):
            node["scale"] = data.draw(_SCALES)
        else:
            for key in ("translation", "rotation", "scale"):
                node.pop(key, None)
            entries = data.draw(st.lists(st.sampled_from([0.0, 1.0, 0.5, -2.0, 1e308]), min_size=16, max_size=16))
            if data.draw(st.booleans()):  # an affine matrix: its last row (column-major 3, 7, 11, 15) is 0 0 0 1
                entries[3], entries[7], entries[11], entries[15] = 0.0, 0.0, 0.0, 1.0
            node["matrix"] = entries
    fuzz.load_or_value_error(_write(tmp_path, doc, "scaled.gltf"))
