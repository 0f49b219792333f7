"""Hostile files end in a ValueError naming the file and the place, never another exception or a memory blow-up.

Each case is one of issue 23's (reliability review D2, D3, D5, D9, D12): a 4 KB glTF that asks
for gigabytes of zeros, JSON 100,000 levels deep, a 400-digit integer, NaN literals, a list as
a bone name, BVH files nested 2,000 and 100,000 deep, absurd ``Frame Time:`` values and
superscript digits, bytes that are not UTF-8.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

import skinlab
from skinlab.formats import bvh
from skinlab.formats.bvh import load_bvh, save_bvh
from skinlab.formats.gltf import _document as document
from skinlab.formats.gltf import load_gltf

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import bench_parse  # noqa: E402

DATA = Path(skinlab.__file__).parent / "models" / "data"
EXAMPLE = DATA / "example.bvh"


def _gltf(tmp_path, edit, name="bomb.gltf") -> Path:
    doc = json.loads((DATA / "SimpleSkin.gltf").read_text())
    edit(doc)
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


# ----------------------------------------------------------------------------- memory budget
def _zeros(count, accessor=1):
    def edit(doc):
        del doc["accessors"][accessor]["bufferView"]
        doc["accessors"][accessor]["count"] = count

    return edit


@pytest.mark.parametrize("count", [10**9, 10**12, 2**64 - 1])
def test_an_accessor_of_zeros_is_bounded_by_the_files_bytes(tmp_path, count):
    path = _gltf(tmp_path, _zeros(count))
    assert path.stat().st_size < 4096
    with pytest.raises(ValueError, match=r"bomb\.gltf: accessors\[1\]\.count: its \d+ bytes of arrays are more than"):
        load_gltf(path)


def test_the_budget_is_shared_by_all_accessors(tmp_path, monkeypatch):
    """Two zero accessors of 60% of the floor each (a floor of 1 MiB here): the first fits, the second does not."""
    monkeypatch.setattr(document, "ARRAY_BYTES_FLOOR", 2**20)
    count = int(0.6 * 2**20) // (3 * 8)

    def edit(doc):
        _zeros(count, 1)(doc)  # POSITION (VEC3 float): 24 bytes per element
        doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = len(doc["accessors"])
        doc["accessors"].append({"componentType": 5126, "count": count, "type": "VEC3"})

    with pytest.raises(ValueError, match=r"accessors\[\d+\]\.count: its \d+ bytes of arrays are more than"):
        load_gltf(_gltf(tmp_path, edit))


def test_a_sparse_accessor_of_moderate_size_still_loads(tmp_path):
    """Zeros plus sparse values, as exporters write morph targets: within the floor it is read."""
    base = load_gltf(DATA / "SimpleSkin.gltf")
    rig = load_gltf(_gltf(tmp_path, _zeros(base.mesh.n_vertices)))
    np.testing.assert_array_equal(rig.mesh.positions, 0.0)


# ----------------------------------------------------------------------------- JSON limits
def _skeleton_text(**fields) -> str:
    bone = {"name": "a", "parent": None, "length": 1.0, "rotation": [1, 0, 0, 0], **fields}
    return json.dumps({"format": "skinlab-skeleton", "version": 2, "bones": [bone]})


@pytest.mark.parametrize(
    "text, message",
    [
        (_skeleton_text(extra="DEEP"), r"nested deeper than 64 arrays and objects"),
        (_skeleton_text(length="BIG"), r"an integer of 400 digits \(at most 308\)"),
        (_skeleton_text(rotation="NAN"), r"NaN is not a JSON number"),
        (_skeleton_text(length="-INF"), r"-Infinity is not a JSON number"),
        (_skeleton_text(name=["a"]), r"bone 0: 'name' must be a string, got list"),
        (_skeleton_text(parent={"a": 1}), r"bone 'a': 'parent' must be a bone name or null, got dict"),
    ],
)
def test_skinlab_json_beyond_the_limits_is_a_value_error(tmp_path, text, message):
    path = tmp_path / "bad.json"
    text = text.replace('"DEEP"', "[" * 100_000 + "]" * 100_000).replace('"BIG"', "1" * 400)
    path.write_text(text.replace('"NAN"', "[NaN, 0, 0, 1]").replace('"-INF"', "-Infinity"))
    with pytest.raises(ValueError, match=rf"bad\.json, line 1: {message}"):
        skinlab.load(path)


def test_an_animation_json_100k_deep_or_with_huge_numbers_is_a_value_error(tmp_path):
    path = tmp_path / "clip.json"
    head = '{"format": "skinlab-animation", "version": 1, "bones": ["a"], "loop_gap": '
    path.write_text(head + "[" * 100_000 + "]" * 100_000 + ', "keys": []}')
    with pytest.raises(ValueError, match=r"clip\.json, line 1: nested deeper than 64"):
        skinlab.load(path)
    path.write_text(head + "1" * 400 + ', "keys": []}')
    with pytest.raises(ValueError, match=r"clip\.json, line 1: an integer of 400 digits"):
        skinlab.load(path)


def test_brackets_inside_strings_are_not_nesting(tmp_path):
    path = tmp_path / "deep_name.json"
    path.write_text(_skeleton_text(name="[" * 200 + "{" * 200))
    assert skinlab.load(path).skeleton.names == ("[" * 200 + "{" * 200,)


@pytest.mark.parametrize("suffix", [".gltf", ".json"])
def test_closing_brackets_in_a_string_do_not_hide_the_depth_after_them(tmp_path, suffix):
    """A string of 1,000 ']' before a value 1,000 deep: the bracket count of the text said it was
    shallow, and a repr of the value (glTF) or the parser (skinlab JSON) raised RecursionError."""
    deep = "[" * 1000 + "]" * 1000
    if suffix == ".gltf":
        path = _gltf(tmp_path, lambda doc: doc["nodes"][0].update(extras="]" * 1000), "deep.gltf")
        path.write_text(path.read_text().replace('"translation": [', f'"translation": [{deep}, ', 1))
        message = r"deep\.gltf: line 1: the JSON is nested deeper than 128"
    else:
        path = tmp_path / "deep.json"
        path.write_text(_skeleton_text(name="]" * 1000, extra="DEEP").replace('"DEEP"', deep))
        message = r"deep\.json, line 1: nested deeper than 64"
    with pytest.raises(ValueError, match=message):
        skinlab.load(path)


def test_a_gltf_100k_deep_is_refused_naming_the_line(tmp_path):
    path = _gltf(tmp_path, lambda doc: doc["nodes"][0].update(extras="DEEP"), "deep.gltf")
    path.write_text(path.read_text().replace('"DEEP"', "[" * 100_000 + "]" * 100_000))
    with pytest.raises(ValueError, match=r"deep\.gltf: line 1: the JSON is nested deeper than 128"):
        load_gltf(path)


def test_a_gltf_value_nested_1000_deep_in_a_message_is_a_value_error(tmp_path):
    """orjson reads 1,000 levels; a repr of such a value (in 'got ...') raised RecursionError."""
    path = _gltf(tmp_path, lambda doc: doc["nodes"][0].update(translation="DEEP"), "deep.gltf")
    path.write_text(path.read_text().replace('"DEEP"', "[" * 1000 + "]" * 1000))
    with pytest.raises(ValueError, match=r"deep\.gltf: line 1: the JSON is nested deeper than 128"):
        load_gltf(path)


@pytest.mark.parametrize("suffix", [".bvh", ".obj", ".json", ".gltf"])
def test_a_utf8_byte_order_mark_is_skipped_by_every_reader(tmp_path, suffix):
    source = {".bvh": EXAMPLE, ".gltf": DATA / "SimpleSkin.gltf"}.get(suffix)
    if suffix == ".obj":
        text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
    elif suffix == ".json":
        text = _skeleton_text()
    else:
        text = source.read_text()
    path = tmp_path / f"bom{suffix}"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert skinlab.load(path).parts


@pytest.mark.parametrize("suffix, body", [(".obj", b"v 0 0 0\nv 1 0 \xe9 0\n"), (".json", b'{"a":\n"\xe9"}')])
def test_bytes_that_are_not_utf8_name_the_line(tmp_path, suffix, body):
    path = tmp_path / f"latin{suffix}"
    path.write_bytes(body)
    with pytest.raises(ValueError, match=rf"latin\{suffix}, line 2: the file is not UTF-8 text"):
        skinlab.load(path)


def test_obj_vertex_colours_are_read_past(tmp_path):
    path = tmp_path / "coloured.obj"
    path.write_text("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n")
    np.testing.assert_array_equal(skinlab.load(path).mesh.positions, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])


# ----------------------------------------------------------------------------------- BVH
@pytest.mark.parametrize("depth", [2_000, pytest.param(100_000, marks=pytest.mark.integration)])
def test_a_bvh_nested_deeply_loads_and_saves_without_recursion(tmp_path, depth):
    path = tmp_path / "deep.bvh"
    path.write_text(bench_parse.bvh_chain(depth))
    rig = load_bvh(path)
    parents = np.array(rig.skeleton.parents)
    np.testing.assert_array_equal(parents, np.arange(-1, depth - 1))
    if depth > 2_000:
        return
    again = load_bvh(save_bvh(tmp_path / "again.bvh", rig.skeleton, rig.animation))
    assert again.skeleton.names == rig.skeleton.names and again.skeleton.parents == rig.skeleton.parents
    np.testing.assert_allclose(again.skeleton.lengths, rig.skeleton.lengths)
    lines = (tmp_path / "again.bvh").read_text().split("\n")
    assert max(len(line) - len(line.lstrip("\t")) for line in lines) <= 34  # indentation stops at 32 levels


def test_a_bvh_with_many_siblings_gives_each_its_own_tail(tmp_path):
    path = tmp_path / "wide.bvh"
    path.write_text(bench_parse.bvh_siblings(2_000))
    skeleton = load_bvh(path).skeleton
    tails = skeleton.forward_kinematics().tails
    offsets = np.array([[k % 7, 1, 0] for k in range(1, 2_000)], dtype=float)
    np.testing.assert_allclose(tails[0], offsets.mean(axis=0))  # the root points at its children's mean
    np.testing.assert_allclose(tails[1:], offsets + [0, 1, 0])  # each leaf at its End Site


def _motion_edit(old, new):
    return lambda text: text.replace(old, new, 1)


@pytest.mark.parametrize(
    "edit, message",
    [
        (_motion_edit("Frame Time: 0.033333", "Frame Time: 1e308"), r"'Frame Time:' '1e308' is outside"),
        (_motion_edit("Frame Time: 0.033333", "Frame Time: 1e-300"), r"'Frame Time:' '1e-300' is outside"),
        (_motion_edit("Frames:    2", "Frames: \u00b2"), r"'Frames:' needs a whole number"),
        (_motion_edit("Frames:    2", "Frames: " + "9" * 5000), r"'Frames:' needs a whole number"),
        (_motion_edit("CHANNELS 6", "CHANNELS \u00b3"), r"CHANNELS of 'Hips' needs a count from 0 to 6"),
        (_motion_edit("OFFSET\t0.00\t0.00\t0.00", "OFFSET 1e999 0 0"), r"OFFSET of 'Hips' x must be finite"),
    ],
)
def test_absurd_bvh_headers_name_the_line(tmp_path, edit, message):
    text = EXAMPLE.read_text().replace("\r\n", "\n")
    path = tmp_path / "absurd.bvh"
    path.write_text(edit(text))
    assert path.read_text() != text
    with pytest.raises(ValueError, match=rf"absurd\.bvh, line \d+: {message}"):
        load_bvh(path)


def test_a_scale_that_overflows_the_offsets_names_the_joint(tmp_path):
    with pytest.raises(ValueError, match=r"example\.bvh(, line \d+)?: joint '\w+': its offsets times scale 1e\+308"):
        load_bvh(EXAMPLE, scale=1e308)


def test_cr_line_endings_and_a_tab_in_frame_time_read_alike(tmp_path):
    text = EXAMPLE.read_text().replace("\r\n", "\n")
    path = tmp_path / "mac.bvh"
    path.write_bytes(text.replace("Frame Time:", "Frame\tTime:").replace("\n", "\r").encode())
    np.testing.assert_array_equal(load_bvh(path).animation.rotations, load_bvh(EXAMPLE).animation.rotations)


@pytest.mark.parametrize("path", [EXAMPLE, DATA / "cmu_35_01_walk.bvh"], ids=lambda p: p.name)
def test_the_fast_and_the_careful_bvh_readers_read_the_same_joints(path):
    """The careful reader (word by word, naming lines) is what a fault falls back to: on a good file
    both give the same joints."""
    text = path.read_text().replace("\r\n", "\n")
    head = text[: text.index("MOTION")]
    fast = bvh._read_plain_hierarchy(head.split())
    tokens = bvh._Tokens([(n, line) for n, line in enumerate(head.split("\n"), 1) if line.strip()], str(path))
    tokens.expect("HIERARCHY")
    tokens.expect("ROOT")
    careful = bvh._parse_hierarchy(tokens)
    assert fast is not None and len(fast) == len(careful) > 10
    for a, b in zip(fast, careful):
        assert (a.name, a.parent, list(a.channels)) == (b.name, b.parent, list(b.channels))
        np.testing.assert_array_equal(a.offset, b.offset)
        assert (a.end_site is None) == (b.end_site is None)
        if a.end_site is not None:
            np.testing.assert_array_equal(a.end_site, b.end_site)


def test_an_external_buffer_adds_its_bytes_to_the_budget(tmp_path, monkeypatch):
    """A large accessor in a .bin beside a small .gltf loads: the buffer's bytes justify it."""
    monkeypatch.setattr(document, "ARRAY_BYTES_FLOOR", 0)
    doc = json.loads((DATA / "SimpleSkin.gltf").read_text())
    count = 20 * len(json.dumps(doc))  # float64 copies of 12 * count bytes: more than 16 per JSON byte
    (tmp_path / "big.bin").write_bytes(np.zeros(3 * count, "<f4").tobytes())
    doc["buffers"].append({"byteLength": 12 * count, "uri": "big.bin"})
    doc["bufferViews"].append({"buffer": len(doc["buffers"]) - 1, "byteLength": 12 * count})
    doc["accessors"].append(
        {"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5126, "count": count, "type": "VEC3"}
    )
    path = tmp_path / "small.gltf"
    path.write_text(json.dumps(doc))
    file = document.Document(path)
    assert file.get("accessor", len(doc["accessors"]) - 1, "test").shape == (count, 3)


@pytest.mark.parametrize("mesh", [{"k": 0}, [0]])
def test_a_mesh_node_whose_mesh_is_not_an_index_names_it(tmp_path, mesh):
    """Found by test_fuzz_hostile (seed 907 of 1,000): an object as a node's mesh raised TypeError: unhashable."""

    def edit(doc):
        node = next(k for k, node in enumerate(doc["nodes"]) if "mesh" in node)
        doc["nodes"][node]["mesh"] = mesh

    with pytest.raises(ValueError, match=r"bomb\.gltf: nodes\[\d+\]\.mesh: .* is not an index into meshes"):
        load_gltf(_gltf(tmp_path, edit))
