"""extensionsRequired (glTF 2.0 section 3.12): what skinlab reads, ignores harmlessly, or refuses by name.

The expected numbers come from the specifications, computed here: KHR_mesh_quantization's
normalized integers decode as ``max(c / (2^(b-1) - 1), -1)`` (signed) and ``c / (2^b - 1)``
(unsigned), non-normalized ones as their integer values; a Draco file decodes to the arrays it was
encoded from within the encoder's quantization step.
"""

import re
import sys

import gltf_build as build
import gltf_reference as reference
import numpy as np
import pytest

import skinlab
from skinlab.formats.gltf import load_gltf


def _required(tmp_path, *names, name="required.gltf"):
    g, _ = build.two_joint_model()
    g.doc["extensionsUsed"] = g.doc["extensionsRequired"] = list(names)
    return g.write(tmp_path / name)


@pytest.mark.parametrize(
    ("extension", "message"),
    [
        ("KHR_unknown_thing", "requires KHR_unknown_thing; skinlab does not decode it"),
        ("EXT_meshopt_compression", "requires EXT_meshopt_compression; its buffers are meshoptimizer-compressed"),
        ("EXT_mesh_gpu_instancing", "requires EXT_mesh_gpu_instancing"),
    ],
)
def test_an_unsupported_required_extension_is_refused_by_name(tmp_path, extension, message):
    path = _required(tmp_path, "KHR_materials_unlit", extension)
    with pytest.raises(ValueError, match=re.escape(f"{path}: extensionsRequired[1]: the file {message}")):
        load_gltf(path)


def test_material_and_texture_extensions_are_ignored_harmlessly(tmp_path):
    plain = load_gltf(_required(tmp_path, name="plain.gltf"))
    g, _ = build.two_joint_model()
    names = ["KHR_materials_variants", "KHR_materials_emissive_strength", "KHR_texture_transform"]
    g.doc["extensionsUsed"] = g.doc["extensionsRequired"] = names
    g.doc["materials"] = [{"extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 5.0}}}]
    g.doc["meshes"][0]["primitives"][0]["material"] = 0
    rig = load_gltf(g.write(tmp_path / "materials.gltf"))
    np.testing.assert_array_equal(rig.mesh.positions, plain.mesh.positions)
    np.testing.assert_array_equal(rig.binding.weights, plain.binding.weights)


def test_a_newer_min_version_is_refused(tmp_path):
    g, _ = build.two_joint_model()
    g.doc["asset"]["minVersion"] = "2.1"
    path = g.write(tmp_path / "newer.gltf")
    with pytest.raises(ValueError, match=re.escape("asset.minVersion: the file needs a glTF reader of version '2.1'")):
        load_gltf(path)


def test_quantized_attributes_decode_as_the_specification_says(tmp_path):
    """KHR_mesh_quantization: int16 positions (not normalized), int8 normalized normals, uint8
    normalized weights and an int8 normalized morph offset."""
    g, info = build.two_joint_model()
    positions = np.round(info["positions"][0] * 1000).astype(np.int16)  # millimetres, as gltfpack writes
    normals = np.tile([0, -127, 127], (len(positions), 1)).astype(np.int8)  # (0, -1, 1), not unit
    weights = np.round(info["weights"][0] * 255).astype(np.uint8)
    offset = np.zeros((len(positions), 3), np.int8)
    offset[:, 0] = -128  # decodes to -1 (clamped), not -128/127
    attributes = g.doc["meshes"][0]["primitives"][0]["attributes"]
    attributes["POSITION"] = g.accessor(positions, 5122, bounds=True)
    attributes["NORMAL"] = g.accessor(normals, 5120, normalized=True)
    attributes["WEIGHTS_0"] = g.accessor(weights, 5121, normalized=True)
    g.doc["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": g.accessor(offset, 5120, normalized=True)}]
    g.doc["extensionsUsed"] = g.doc["extensionsRequired"] = ["KHR_mesh_quantization"]
    rig = load_gltf(g.write(tmp_path / "quantized.gltf"))
    np.testing.assert_array_equal(rig.mesh.positions, positions.astype(float))
    np.testing.assert_allclose(rig.mesh.normals, np.tile([0.0, -1.0, 1.0], (len(positions), 1)) / np.sqrt(2))
    expected = weights / 255.0
    np.testing.assert_allclose(rig.binding.bone_weights("tip"), expected[:, 1] / expected.sum(axis=1))
    np.testing.assert_array_equal(rig.morph_targets.positions[0][:, 0], -1.0)


# ------------------------------------------------------------------------------------- Draco
def _draco_file(tmp_path, bits=14):
    """The two-joint model with its body Draco-compressed (DracoPy's encoder, order kept); ``(path, info)``."""
    draco = pytest.importorskip("DracoPy")
    g, info = build.two_joint_model()
    positions, triangles = info["positions"][0], info["triangles"][0]
    joints, weights = info["joints"][0].astype(np.uint8), info["weights"][0].astype(np.float32)
    stream = draco.encode(
        positions, triangles.astype(np.uint32), quantization_bits=bits, preserve_order=True,
        generic_attributes={5: joints, 6: weights},
    )  # fmt: skip
    ids = {a["attribute_type"]: a["unique_id"] for a in draco.decode(stream).attributes}  # the encoder's choice
    primitive = g.doc["meshes"][0]["primitives"][0]
    count = len(positions)
    primitive["attributes"] = {
        "POSITION": g.accessor(positions, view=False, bounds=True),
        "JOINTS_0": g.accessor(joints, 5121, view=False),
        "WEIGHTS_0": g.accessor(weights, view=False),
    }
    primitive["indices"] = g.accessor(triangles.reshape(-1, 1), 5123, view=False)
    primitive["extensions"] = {
        "KHR_draco_mesh_compression": {
            "bufferView": g.view(stream),
            "attributes": {"POSITION": ids[0], "JOINTS_0": 5, "WEIGHTS_0": 6},
        }
    }
    assert g.doc["accessors"][primitive["attributes"]["POSITION"]]["count"] == count
    g.doc["extensionsUsed"] = g.doc["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    return g.write(tmp_path / "draco.gltf"), info


def test_a_draco_file_decodes_to_its_source_within_the_quantization_step(tmp_path):
    bits = 14
    path, info = _draco_file(tmp_path, bits)
    rig = load_gltf(path)
    source = info["positions"][0]
    step = np.ptp(source, axis=0).max() / (2**bits - 1)  # Draco's grid over the largest extent
    np.testing.assert_allclose(rig.mesh.positions, source, atol=step)
    assert np.abs(rig.mesh.positions - source).max() > 0  # it did go through the quantizer
    np.testing.assert_array_equal(rig.mesh.triangles, info["triangles"][0])
    weights = info["weights"][0]
    np.testing.assert_allclose(rig.binding.bone_weights("tip"), weights[:, 1], atol=1e-7)
    np.testing.assert_allclose(rig.binding.bone_weights("root"), weights[:, 0], atol=1e-7)
    pose = rig.skeleton.forward_kinematics()  # at rest the skinned mesh is the decoded one
    np.testing.assert_allclose(skinlab.skin(rig.binding, pose)[0], rig.mesh.positions, atol=1e-12)


def test_without_dracopy_a_draco_file_names_the_extra(tmp_path, monkeypatch):
    path, _ = _draco_file(tmp_path)
    monkeypatch.setitem(sys.modules, "DracoPy", None)  # what an environment without it gives import
    with pytest.raises(ValueError, match=re.escape("decoding it needs DracoPy: pip install skinlab[draco]")):
        load_gltf(path)


def test_a_corrupt_draco_stream_is_a_value_error(tmp_path):
    path, _ = _draco_file(tmp_path)
    doc, buffers = reference.read(path)
    g = build.Gltf()
    g.doc, g.data = doc, bytearray(buffers[0])
    view = doc["bufferViews"][
        doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"]
    ]
    g.data[view["byteOffset"] : view["byteOffset"] + view["byteLength"]] = b"\x00" * view["byteLength"]
    with pytest.raises(ValueError, match="the Draco bitstream does not decode"):
        load_gltf(g.write(tmp_path / "corrupt.gltf"))
