"""skinlab's own JSON formats (skinlab.formats.skinlab_json): upgrade steps, one validator, the core's old methods."""

import json

import numpy as np
import pytest

import skinlab
from skinlab.formats import skinlab_json
from skinlab.formats.skinlab_json import animation as animation_format
from skinlab.formats.skinlab_json import skeleton as skeleton_format
from skinlab.formats.skinlab_json.source import JsonSource


def _walk():
    _, skeleton = skinlab.models.humanoid(2000)
    return skeleton, skinlab.walk_cycle(skeleton)


def _clip():
    return skinlab.sample("cmu_01_02")


def _same_motion(a, b, times):
    for t in times:
        np.testing.assert_allclose(np.abs(np.sum(a.sample(t) * b.sample(t), axis=-1)), 1.0, atol=1e-12)
        np.testing.assert_allclose(a.sample_translations(t), b.sample_translations(t), atol=1e-12)


def test_key_poses_read_through_the_upgrades_as_the_tracks_they_are():
    """A version 2 file (key poses) reads as the version 3 document written by hand from its keys."""
    clip = _clip().animation
    data = skinlab_json.animation_to_dict(clip)
    assert data["version"] == 2
    by_hand = {key: data[key] for key in ("format", "bones", "loop_gap", "translated", "frame_time", "interpolation")}
    times = [key["time"] for key in data["keys"]]
    by_hand["version"] = 3
    by_hand["tracks"] = [
        {
            "bone": bone,
            "path": path,
            "interpolation": None,
            "times": times,
            "values": [key[field][bone] for key in data["keys"]],
        }
        for path, field, bones in (
            ("rotation", "rotations", data["bones"]),
            ("translation", "translations", data["translated"]),
        )
        for bone in bones
    ]
    upgraded = skinlab_json.animation_from_dict(data)
    written = skinlab_json.animation_from_dict(by_hand)
    assert upgraded.keyed_together and not upgraded.track_interpolations
    assert upgraded.frame_time == clip.frame_time and upgraded.translated == clip.translated
    _same_motion(upgraded, written, np.linspace(0.0, clip.duration, 23))
    _same_motion(upgraded, clip, np.linspace(0.0, clip.duration, 23))
    assert skinlab_json.animation_to_json(upgraded) == skinlab_json.animation_to_json(written)  # and written back as 2


def test_each_step_moves_one_version_and_version_1_means_the_version_2_defaults():
    _, walk = _walk()
    data = skinlab_json.animation_to_dict(walk)
    assert data["version"] == 1
    two = animation_format._UPGRADES[1](data, JsonSource("walk"))
    assert two["version"] == 2 and (two["translated"], two["frame_time"], two["interpolation"]) == ([], None, "slerp")
    three = animation_format._UPGRADES[2](two, JsonSource("walk"))
    assert three["version"] == 3 and "keys" not in three and len(three["tracks"]) == walk.n_bones
    assert data["version"] == 1 and "tracks" not in data  # the steps copy, they do not edit the document


def test_an_animation_without_keys_is_an_empty_track_list_in_version_3():
    empty = skinlab.SkeletonAnimation(["a", "b"], loop_gap=0.5)
    data = skinlab_json.animation_to_dict(empty)
    assert data["version"] == 1 and data["keys"] == []
    upgraded = animation_format._UPGRADES[2](animation_format._UPGRADES[1](data, None), None)
    assert upgraded["tracks"] == []
    read = skinlab_json.animation_from_dict(upgraded)
    assert read.n_keys == 0 and read.names == ("a", "b") and read.loop_gap == 0.5


def test_skeleton_versions_are_one_shape_and_a_step_refuses_only_the_newer_fields():
    skeleton = _clip().skeleton
    data = skinlab_json.skeleton_to_dict(skeleton)
    assert data["version"] == 2
    relabelled = skinlab_json.skeleton_from_dict({**data, "version": 3})
    np.testing.assert_array_equal(
        skinlab_json.skeleton_from_dict(data).forward_kinematics().heads, relabelled.forward_kinematics().heads
    )
    with pytest.raises(
        ValueError, match=r"line \d+: bone 'LHipJoint' has \['frame_rotation', 'offset'\], which need version 2"
    ):
        skinlab_json.skeleton_from_dict(
            {**data, "version": 1}, "rig.json", json.dumps({**data, "version": 1}, indent=2)
        )
    assert sorted(skeleton_format._UPGRADES) == [1, 2]


def test_the_core_methods_still_work_for_one_release_with_a_warning(tmp_path):
    skeleton, walk = _walk()
    with pytest.warns(DeprecationWarning, match=r"use skinlab\.save\(path, skeleton\)"):
        path = skeleton.save(tmp_path / "bones.json")
    assert path.read_text() == skinlab.save(tmp_path / "new.json", skeleton).read_text()
    with pytest.warns(DeprecationWarning, match=r"use skinlab\.load\(path\)\.skeleton"):
        loaded = skinlab.Skeleton.load(path)
    np.testing.assert_array_equal(
        loaded.forward_kinematics().tails, skinlab.load(path).skeleton.forward_kinematics().tails
    )
    with pytest.warns(DeprecationWarning, match="skeleton_to_dict"):
        data = skeleton.to_dict()
    assert data == skinlab_json.skeleton_to_dict(skeleton)
    with pytest.warns(DeprecationWarning, match="skeleton_from_dict"):
        assert skinlab.Skeleton.from_dict(data).names == skeleton.names
    with pytest.warns(DeprecationWarning, match=r"use skinlab\.save\(path, animation\)"):
        path = walk.save(tmp_path / "walk.json")
    assert path.read_text() == skinlab.save(tmp_path / "walk2.json", walk).read_text()
    with pytest.warns(DeprecationWarning, match=r"use skinlab\.load\(path\)\.animation"):
        np.testing.assert_array_equal(
            skinlab.SkeletonAnimation.load(path).rotations, skinlab.load(path).animation.rotations
        )
    with pytest.warns(DeprecationWarning, match="animation_to_json"):
        assert walk.to_json() == path.read_text()
    with pytest.warns(DeprecationWarning, match="animation_to_dict"):
        data = walk.to_dict()
    with pytest.warns(DeprecationWarning, match="animation_from_dict"):
        assert skinlab.SkeletonAnimation.from_dict(data).n_keys == walk.n_keys


def test_load_names_what_the_file_holds_not_a_guess(tmp_path):
    _, walk = _walk()
    path = skinlab.save(tmp_path / "walk.json", walk)
    with pytest.raises(ValueError, match="not a skinlab skeleton file"):
        skinlab_json.load_skeleton(path)
    with pytest.raises(TypeError, match="part: expected a Skeleton or a SkeletonAnimation, got Mesh"):
        skinlab_json.save_skinlab_json(tmp_path / "x.json", skinlab.Mesh(np.eye(3), [[0, 1, 2]]))


@pytest.mark.parametrize("with_offsets", [False, True])
def test_a_skeleton_read_in_bulk_is_the_one_add_bone_builds_from_the_same_values(with_offsets):
    rng = np.random.default_rng(23)
    n = 40
    parents = [None] + [f"b{int(rng.integers(0, k))}" for k in range(1, n)]
    bones = []
    for k in range(n):
        bone = {"name": f"b{k}", "parent": parents[k], "length": float(rng.uniform(0, 2))}
        bone["rotation"] = rng.normal(size=4).tolist()  # not unit: the reader normalizes
        if k % 3:
            bone["frame_rotation"] = rng.normal(size=4).tolist()
        if with_offsets and k:
            bone["offset"] = rng.normal(size=3).tolist()
        bones.append(bone)
    data = {"format": "skinlab-skeleton", "version": 2, "root_position": [1.0, 2.0, 3.0], "bones": bones[::-1]}
    read = skeleton_format.skeleton_from_dict(data)
    one_by_one = skinlab.Skeleton((1.0, 2.0, 3.0))
    for b in bones:
        one_by_one.add_bone(
            b["name"], b["parent"], b["length"], b["rotation"], b.get("offset"), b.get("frame_rotation")
        )
    assert sorted(read.names) == sorted(one_by_one.names)
    for name in one_by_one.names:
        assert read.parent(name) == one_by_one.parent(name)
        assert read.length(name) == one_by_one.length(name)
        np.testing.assert_allclose(read.rotation(name), one_by_one.rotation(name), rtol=0, atol=1e-15)
        np.testing.assert_allclose(read.frame_rotation(name), one_by_one.frame_rotation(name), rtol=0, atol=1e-15)
        np.testing.assert_array_equal(read.translation(name), one_by_one.translation(name))
