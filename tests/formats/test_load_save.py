"""skinlab.load and skinlab.save: one suffix table over every format (skinlab.formats)."""

import gc
import threading
from pathlib import Path

import numpy as np
import pytest

import skinlab
from skinlab import formats
from skinlab.formats import bvh, obj, skinlab_json
from skinlab.formats.gltf import load_gltf
from strategies import cube

DATA = Path(skinlab.__file__).parent / "models" / "data"


def test_the_table_is_the_union_of_the_format_modules_tables_and_the_flat_names_use_it():
    assert skinlab.load is formats.load and skinlab.save is formats.save
    for module in (obj, bvh, skinlab_json):
        assert module.LOADERS.keys() == module.SAVERS.keys()
        assert all(formats.LOADERS[key] is value for key, value in module.LOADERS.items())
        assert all(formats.SAVERS[key] is value for key, value in module.SAVERS.items())
    assert sorted(formats.LOADERS) == sorted(formats.SAVERS) == [".bvh", ".glb", ".gltf", ".json", ".obj"]


@pytest.mark.parametrize("name", ["x.fbx", "x", "x.obj.gz"])
def test_an_unknown_suffix_is_named_with_the_known_ones(tmp_path, name):
    with pytest.raises(
        ValueError, match=r"unknown file suffix '[^']*'.*skinlab knows \.bvh, \.glb, \.gltf, \.json, \.obj"
    ):
        skinlab.load(tmp_path / name)
    with pytest.raises(ValueError, match="unknown file suffix"):
        skinlab.save(tmp_path / name, skinlab.Skeleton())


def _mesh():
    positions, triangles, _ = cube()
    return skinlab.Mesh(positions, triangles)


def test_a_mesh_goes_through_obj_as_a_rig_with_a_mesh_only(tmp_path):
    mesh = _mesh()
    rig = skinlab.load(skinlab.save(tmp_path / "CUBE.OBJ", mesh))  # any case of the suffix
    assert rig.parts == ("mesh",) and rig.skeleton is None and rig.binding is None and rig.animations == {}
    np.testing.assert_allclose(rig.mesh.positions, mesh.positions)
    np.testing.assert_array_equal(rig.mesh.triangles, mesh.triangles)


def test_a_bvh_clip_is_a_rig_without_a_mesh_and_the_old_pair_saves_too(tmp_path):
    clip = skinlab.load(DATA / "example.bvh", scale=0.5)
    assert clip.parts == ("skeleton", "animations") and list(clip.animations) == ["example"]
    np.testing.assert_allclose(clip.skeleton.lengths, skinlab.load(DATA / "example.bvh").skeleton.lengths * 0.5)
    again = skinlab.load(skinlab.save(tmp_path / "again.bvh", (clip.skeleton, clip.animation), order="ZXY"))
    assert list(again.animations) == ["again"] and again.skeleton.names == clip.skeleton.names
    for t in clip.animation.times[::7]:
        expected = clip.skeleton.copy()
        clip.animation.apply(expected, float(t))
        got = again.skeleton.copy()
        again.animation.apply(got, float(t))
        np.testing.assert_allclose(got.forward_kinematics().heads, expected.forward_kinematics().heads, atol=1e-9)


@pytest.mark.parametrize("suffix", [".glb", ".gltf"])
def test_a_gltf_rig_goes_through_the_table_as_load_gltf_reads_it(tmp_path, suffix):
    rig = skinlab.load(DATA / "SimpleSkin.gltf")
    assert rig.parts == ("mesh", "skeleton", "binding", "animations")
    path = skinlab.save(tmp_path / f"skin{suffix}", rig)
    again, direct = skinlab.load(path), load_gltf(path)
    np.testing.assert_allclose(again.mesh.positions, rig.mesh.positions, atol=1e-6)
    np.testing.assert_array_equal(again.binding.bone_indices, direct.binding.bone_indices)
    assert again.skeleton.names == rig.skeleton.names and list(again.animations) == list(rig.animations)


def test_skinlab_json_is_told_apart_by_its_format_field(tmp_path):
    _, skeleton = skinlab.models.humanoid(2000)
    walk = skinlab.walk_cycle(skeleton)
    bones = skinlab.load(skinlab.save(tmp_path / "bones.json", skeleton))
    motion = skinlab.load(skinlab.save(tmp_path / "walk.json", walk))
    assert bones.parts == ("skeleton",) and motion.parts == ("animations",)
    np.testing.assert_allclose(bones.skeleton.forward_kinematics().tails, skeleton.forward_kinematics().tails)
    np.testing.assert_allclose(motion.animations["walk"].rotations, walk.rotations)
    other = tmp_path / "other.json"
    other.write_text('{"format": "something-else"}')
    with pytest.raises(ValueError, match=r"other\.json: not a skinlab file: 'format' is 'something-else'"):
        skinlab.load(other)


@pytest.mark.parametrize(
    ("name", "parts", "message"),
    [
        ("x.obj", "rig", "an OBJ file holds a mesh only"),
        ("x.bvh", "rig", "a BVH file holds a skeleton and at most one animation"),
        ("x.bvh", "mesh", "a BVH file holds a skeleton"),
        ("x.json", "rig", "a skinlab JSON file holds a skeleton or one animation"),
        ("x.glb", "skeleton", "a glTF file holds a skinned mesh"),
    ],
)
def test_a_format_refuses_a_part_it_cannot_hold_and_writes_nothing(tmp_path, name, parts, message):
    given = {"rig": skinlab.sample("fox"), "mesh": _mesh(), "skeleton": skinlab.Skeleton()}[parts]
    with pytest.raises(ValueError, match=message):
        skinlab.save(tmp_path / name, given)
    assert list(tmp_path.iterdir()) == []


def test_parts_become_a_rig_by_type():
    mesh, skeleton = _mesh(), skinlab.Skeleton()
    skeleton.add_bone("root")
    animation = skinlab.SkeletonAnimation.for_skeleton(skeleton)
    rig = formats.as_rig((mesh, skeleton, {"a": animation}), "unused")
    assert rig.mesh is mesh and rig.skeleton is skeleton and rig.animations == {"a": animation}
    assert formats.as_rig(animation, "clip").animations == {"clip": animation}
    assert formats.as_rig(rig) is rig
    with pytest.raises(TypeError, match="two mesh"):
        formats.as_rig((mesh, mesh))
    with pytest.raises(TypeError, match="got str"):
        formats.as_rig("cube.obj")


def test_a_rig_knows_its_one_animation_and_unpacks_only_as_a_clip():
    fox = skinlab.sample("fox")
    with pytest.raises(ValueError, match=r"3 animations \('Survey', 'Walk', 'Run'\), not one"):
        _ = fox.animation
    with pytest.raises(TypeError, match="unpacks only as a BVH clip"):
        mesh, skeleton = fox
    with pytest.raises(ValueError, match=r"0 animations \(none\)"):
        _ = skinlab.Rig(mesh=_mesh()).animation


def test_load_pauses_the_garbage_collector_and_restores_it_also_on_errors(monkeypatch):
    seen = []

    def loader(path, fail=False):
        seen.append(gc.isenabled())
        if fail:
            raise ValueError(f"{path}: refused")
        return skinlab.Rig()

    monkeypatch.setitem(formats.LOADERS, ".bvh", loader)
    assert gc.isenabled()
    formats.load("a.bvh")
    with pytest.raises(ValueError, match="refused"):
        formats.load("b.bvh", fail=True)
    assert seen == [False, False]
    assert gc.isenabled()
    gc.disable()
    try:
        formats.load("c.bvh")
        assert not gc.isenabled()  # a caller's own choice is kept
    finally:
        gc.enable()


def test_overlapping_loads_in_two_threads_leave_the_collector_on(monkeypatch):
    inside, release = threading.Event(), threading.Event()

    def first_loader(path):
        inside.set()
        assert release.wait(5)
        return skinlab.Rig()

    def second_loader(path):  # lets the first load end while this one is still inside
        release.set()
        first.join(5)
        assert not gc.isenabled()
        return skinlab.Rig()

    monkeypatch.setitem(formats.LOADERS, ".bvh", first_loader)
    first = threading.Thread(target=formats.load, args=("a.bvh",))
    first.start()
    assert inside.wait(5)
    monkeypatch.setitem(formats.LOADERS, ".bvh", second_loader)
    formats.load("b.bvh")  # began with the collector paused by the first load, ends after it
    assert not first.is_alive()
    assert gc.isenabled()
