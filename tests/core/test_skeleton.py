import json
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skinlab
from skinlab import quaternion as Q
from skinlab.core.testing import assert_quaternions_equal
from skinlab.formats.skinlab_json import load_skeleton, save_skinlab_json, skeleton_from_dict, skeleton_to_dict
from strategies import random_skeleton, random_unit_quaternions


def z_rotation(angle):
    return Q.from_axis_angle([0.0, 0.0, 1.0], angle)


def planar_chain(alpha, beta, gamma, lengths=(1.0, 0.8, 0.5)):
    sk = skinlab.Skeleton()
    sk.add_bone("a", length=lengths[0], rotation=z_rotation(alpha))
    sk.add_bone("b", parent="a", length=lengths[1], rotation=z_rotation(beta))
    sk.add_bone("c", parent="b", length=lengths[2], rotation=z_rotation(gamma))
    return sk


def test_planar_chain_matches_hand_computation():
    alpha, beta, gamma = 0.3, -0.7, 1.1
    lengths = (1.0, 0.8, 0.5)
    pose = planar_chain(alpha, beta, gamma, lengths).forward_kinematics()
    # In 2D, a bone at absolute angle phi from +Y points along (-sin phi, cos phi).
    absolute = np.cumsum([alpha, beta, gamma])
    steps = np.stack([-np.sin(absolute), np.cos(absolute), np.zeros(3)], axis=1) * np.array(lengths)[:, None]
    np.testing.assert_allclose(pose.tails, np.cumsum(steps, axis=0), atol=1e-12)
    np.testing.assert_allclose(pose.heads[1:], pose.tails[:-1])
    np.testing.assert_allclose(pose.heads[0], 0.0)


def test_changing_one_joint_moves_only_its_subtree_2d():
    before = planar_chain(0.3, -0.7, 1.1).forward_kinematics()
    after = planar_chain(0.3, 0.4, 1.1).forward_kinematics()
    np.testing.assert_allclose(after.tails[0], before.tails[0])
    assert not np.allclose(after.tails[1], before.tails[1])
    # Figure 5: the relative angle gamma is unchanged, so the last bone keeps its angle to its parent.
    d_b, d_c = after.tails[1:] - after.heads[1:]
    cos_gamma = np.dot(d_b, d_c) / np.linalg.norm(d_b) / np.linalg.norm(d_c)
    assert np.isclose(np.arccos(cos_gamma), 1.1)


def test_three_dimensional_chain_against_matrices():
    rng = np.random.default_rng(5)
    rotations = Q.normalize(rng.normal(size=(4, 4)))
    lengths = rng.uniform(0.5, 2.0, size=4)
    sk = skinlab.Skeleton(root_position=(1.0, 2.0, 3.0))
    sk.add_bone("root", length=lengths[0], rotation=rotations[0])
    sk.add_bone("left", parent="root", length=lengths[1], rotation=rotations[1])
    sk.add_bone("right", parent="root", length=lengths[2], rotation=rotations[2])
    sk.add_bone("tip", parent="left", length=lengths[3], rotation=rotations[3])
    pose = sk.forward_kinematics()
    R = Q.to_matrix(rotations)
    up = np.array([0.0, 1.0, 0.0])
    world = {"root": R[0], "left": R[0] @ R[1], "right": R[0] @ R[2], "tip": R[0] @ R[1] @ R[3]}
    root_tail = np.array([1.0, 2.0, 3.0]) + world["root"] @ up * lengths[0]
    left_tail = root_tail + world["left"] @ up * lengths[1]
    np.testing.assert_allclose(pose.tails[sk.index("left")], left_tail, atol=1e-12)
    np.testing.assert_allclose(pose.tails[sk.index("right")], root_tail + world["right"] @ up * lengths[2], atol=1e-12)
    np.testing.assert_allclose(pose.tails[sk.index("tip")], left_tail + world["tip"] @ up * lengths[3], atol=1e-12)
    np.testing.assert_allclose(Q.to_matrix(pose.orientations[sk.index("tip")]), world["tip"], atol=1e-12)
    # Figure 6: rotating "left" moves "tip" but not "right".
    sk.set_rotation("left", Q.multiply(rotations[1], Q.from_axis_angle([1, 0, 0], 0.5)))
    moved = sk.forward_kinematics()
    np.testing.assert_allclose(moved.tails[sk.index("right")], pose.tails[sk.index("right")], atol=1e-12)
    assert not np.allclose(moved.tails[sk.index("tip")], pose.tails[sk.index("tip")])
    np.testing.assert_allclose(moved.lengths, lengths)


def test_path_kinematics_equals_the_rows_of_full_forward_kinematics_on_random_skeletons():
    rng = np.random.default_rng(7)
    for _ in range(10):
        skeleton = random_skeleton(rng, n_bones=int(rng.integers(1, 40)))
        root = rng.normal(size=3)
        full = skeleton.forward_kinematics(root_position=root)
        for name in rng.choice(skeleton.names, size=min(5, skeleton.n_bones), replace=False):
            path = skeleton.path_kinematics(name, root_position=root)
            rows = list(skeleton.ancestors(name))
            assert rows[-1] == skeleton.index(name) and full.parents[rows[0]] == -1
            assert all(full.parents[child] == parent for parent, child in zip(rows, rows[1:]))
            assert path.names == tuple(skeleton.names[i] for i in rows)
            np.testing.assert_allclose(path.heads, full.heads[rows], atol=1e-12)
            np.testing.assert_allclose(path.tails, full.tails[rows], atol=1e-12)
            np.testing.assert_allclose(path.orientations, full.orientations[rows], atol=1e-12)


def test_root_position_argument_overrides_default():
    sk = planar_chain(0, 0, 0)
    pose = sk.forward_kinematics(root_position=(5.0, 0.0, 0.0))
    np.testing.assert_allclose(pose.tails[-1], [5.0, 2.3, 0.0])


def test_editing_bones():
    sk = planar_chain(0.1, 0.2, 0.3)
    sk.add_bone("c2", parent="b", length=0.4)
    assert sk.children("b") == ("c", "c2")
    assert sk.parent("c2") == "b" and sk.parent("a") is None
    assert sk.remove_bone("b") == ("b", "c", "c2")
    assert sk.names == ("a",) and sk.parents == (-1,)
    sk.set_length("a", 3.0)
    np.testing.assert_allclose(sk.forward_kinematics().lengths, [3.0])
    sk.set_rotation("a", [2.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(sk.rotation("a"), Q.identity())


def test_set_parent_reorders_topologically_and_rejects_cycles():
    sk = skinlab.Skeleton()
    sk.add_bone("root")
    sk.add_bone("x", parent="root")
    sk.add_bone("y", parent="root")
    sk.add_bone("z", parent="y")
    sk.set_parent("y", "x")
    assert all(p < i for i, p in enumerate(sk.parents))
    assert sk.subtree("x") == ("x", "y", "z")
    with pytest.raises(ValueError, match="would create a cycle"):
        sk.set_parent("x", "z")
    with pytest.raises(ValueError, match="is the root"):
        sk.set_parent("root", "z")


def test_copy_is_independent():
    sk = planar_chain(0.1, 0.2, 0.3)
    other = sk.copy()
    other.set_rotation("a", z_rotation(1.0))
    other.set_length("b", 2.0)
    np.testing.assert_allclose(sk.rotation("a"), z_rotation(0.1))
    assert sk.length("b") == 0.8


def test_set_rotations_all_at_once():
    sk = planar_chain(0, 0, 0)
    rotations = Q.normalize(np.random.default_rng(6).normal(size=(3, 4)))
    sk.set_rotations(3 * rotations)
    np.testing.assert_allclose(sk.rotations, rotations)
    with pytest.raises(ValueError, match="rotations: expected 3 rotations"):
        sk.set_rotations(rotations[:2])


@pytest.mark.parametrize(
    ("edit", "error", "message"),
    [
        (lambda s: s.add_bone("a", parent="c"), ValueError, "name: duplicate bone name 'a'"),
        (lambda s: s.add_bone("new"), ValueError, "parent: the skeleton already has a root"),
        (lambda s: s.add_bone("new", parent="missing"), ValueError, "parent: no bone called 'missing'"),
        (lambda s: s.add_bone("", parent="a"), ValueError, "name: bone names must be non-empty"),
        (lambda s: s.add_bone(None, parent="a"), TypeError, "name: bone names are strings"),
        (lambda s: s.add_bone("new", parent="a", length=-0.1), ValueError, "length: expected at least 0.0, got -0.1"),
        (lambda s: s.add_bone("new", parent="a", length=float("nan")), ValueError, "length: expected a finite number"),
        (lambda s: s.add_bone("new", parent="a", length="1.5"), TypeError, "length: expected a number, got str"),
        (lambda s: s.set_length("a", True), TypeError, "length: expected a number, got bool"),
        (lambda s: s.add_bone("new", offset=[0, 1, 0]), ValueError, "offset: the root"),
        (lambda s: s.add_bone("new", parent="a", offset=[0, 1]), ValueError, r"offset: expected shape"),
        (lambda s: s.add_bone("new", parent="a", frame_rotation=[0, 0, 0, 0]), ValueError, "frame_rotation: zero"),
        (lambda s: s.add_bone("new", parent="a", rotation=[0, 0, 0, 0]), ValueError, "rotation: zero quaternion"),
        (lambda s: s.add_bone("new", parent="a", rotation=[np.nan, 0, 0, 1]), ValueError, "rotation: contains NaN"),
        (lambda s: s.set_rotation("a", [1, 0, 0]), ValueError, r"q: expected shape \(\.\.\., 4\)"),
        (lambda s: s.set_length("zz", 1.0), KeyError, "no bone called 'zz'"),
        (lambda s: s.remove_bone("zz"), KeyError, "no bone called 'zz'"),
    ],
)
def test_bad_edits(edit, error, message):
    with pytest.raises(error, match=message):
        edit(planar_chain(0.1, 0.2, 0.3))


def test_empty_skeleton_has_no_pose():
    with pytest.raises(ValueError, match="has no bones"):
        skinlab.Skeleton().forward_kinematics()


def test_save_load_round_trip(tmp_path):
    sk = planar_chain(0.1, 0.2, 0.3)
    sk.root_position = (0.5, 1.0, -2.0)
    sk.set_parent("c", "a")
    path = save_skinlab_json(tmp_path / "chain.json", sk)
    loaded = load_skeleton(path)
    assert loaded.names == sk.names and loaded.parents == sk.parents
    np.testing.assert_array_equal(loaded.rotations, sk.rotations)
    np.testing.assert_array_equal(loaded.lengths, sk.lengths)
    np.testing.assert_array_equal(loaded.root_position, sk.root_position)
    data = json.loads(path.read_text())
    assert data["format"] == "skinlab-skeleton" and data["version"] == 1
    assert list(tmp_path.iterdir()) == [path]


def write(tmp_path, data):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data, indent=2) if not isinstance(data, str) else data)
    return path


def good_data():
    return skeleton_to_dict(planar_chain(0.1, 0.2, 0.3))


def test_load_rejects_malformed_json_with_line(tmp_path):
    path = write(tmp_path, '{\n  "format": "skinlab-skeleton",\n  "version": 1,\n  oops\n}')
    with pytest.raises(ValueError, match=r"bad\.json, line 4: malformed JSON"):
        load_skeleton(path)


def test_load_rejects_unknown_version(tmp_path):
    data = good_data()
    data["version"] = 99
    with pytest.raises(ValueError, match="unknown skeleton format version 99"):
        load_skeleton(write(tmp_path, data))


def test_load_rejects_cycles_naming_the_bone_and_line(tmp_path):
    data = good_data()
    data["bones"].append({"name": "p", "parent": "q", "length": 1.0, "rotation": [1, 0, 0, 0]})
    data["bones"].append({"name": "q", "parent": "p", "length": 1.0, "rotation": [1, 0, 0, 0]})
    path = write(tmp_path, data)
    line = next(i for i, text in enumerate(path.read_text().splitlines(), 1) if '"name": "p"' in text)
    with pytest.raises(ValueError, match=rf"line {line}: bone 'p' is part of a parent cycle"):
        load_skeleton(path)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d["bones"][1].update(parent=None), "exactly one root"),
        (lambda d: d["bones"][2].update(name="b"), "duplicate bone name 'b'"),
        (lambda d: d["bones"][2].update(parent="ghost"), "parent 'ghost', which does not exist"),
        (lambda d: d["bones"][1].update(length=-1), "bone 'b': length: expected at least 0.0, got -1"),
        (lambda d: d["bones"][1].update(rotation=[0, 0, 0, 0]), "bone 'b': rotation: zero quaternion"),
        (lambda d: d["bones"][1].pop("length"), r"bone 'b' lacks \['length'\]"),
        (lambda d: d.update(format="something"), "not a skinlab skeleton file"),
        (lambda d: d.update(bones=[]), "'bones' must be a non-empty list"),
    ],
)
def test_load_rejects_bad_content(tmp_path, change, message):
    data = good_data()
    change(data)
    with pytest.raises(ValueError, match=message):
        load_skeleton(write(tmp_path, data))


def test_interrupted_save_keeps_the_previous_file(tmp_path, monkeypatch):
    path = save_skinlab_json(tmp_path / "s.json", planar_chain(0.1, 0.2, 0.3))
    before = path.read_text()

    def crash(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr("os.replace", crash)
    with pytest.raises(OSError, match="disk full"):
        save_skinlab_json(path, planar_chain(1, 1, 1))
    assert path.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["s.json"]


def test_documented_example_is_what_save_writes():
    import re
    from pathlib import Path

    text = (Path(__file__).parents[2] / "docs" / "file_formats.md").read_text()
    section = text.split("## Skeleton files", 1)[1]
    example = json.loads(re.search(r"```json\n(.*?)```", section, re.S).group(1))
    skeleton = skeleton_from_dict(example)
    expected = skinlab.Skeleton()
    expected.add_bone("upper_arm")
    expected.add_bone("forearm", parent="upper_arm", length=0.8, rotation=Q.from_axis_angle([0, 0, 1], 0.5))
    assert skeleton_to_dict(skeleton) == skeleton_to_dict(expected) == example


def test_skeleton_owns_its_root_position():
    root = np.array([1.0, 2.0, 3.0])
    sk = skinlab.Skeleton(root_position=root)
    sk.add_bone("a")
    root[:] = 0.0
    np.testing.assert_array_equal(sk.forward_kinematics().heads[0], [1.0, 2.0, 3.0])


# ------------------------------------------------------------------ offsets and frame rotations
def _matrix(rotation, translation):
    m = np.eye(4)
    m[:3, :3] = Q.to_matrix(rotation)
    m[:3, 3] = translation
    return m


def _offset_rig(rng, n_bones=10, chain=False):
    """A random tree (or a chain) where every other bone has an offset and a frame rotation."""
    skeleton = skinlab.Skeleton(root_position=rng.normal(size=3))
    skeleton.add_bone("b0", length=0.7, rotation=random_unit_quaternions(rng, 1)[0], frame_rotation=rng.normal(size=4))
    for i in range(1, n_bones):
        skeleton.add_bone(
            f"b{i}",
            parent=f"b{i - 1 if chain else rng.integers(0, i)}",
            length=0.0 if i == 5 else rng.uniform(0.2, 1.0),
            rotation=random_unit_quaternions(rng, 1)[0],
            offset=rng.normal(size=3) if i % 2 else None,
            frame_rotation=random_unit_quaternions(rng, 1)[0] if i % 3 else None,
        )
    return skeleton


@pytest.mark.parametrize(("n_bones", "chain"), [(10, False), (40, False), (2, True), (9, True), (33, True)])
def test_offsets_and_frame_rotations_match_a_chain_of_4x4_matrices(n_bones, chain):
    # trees and chains of depths 1 to 32: forward kinematics composes down the tree by doubling
    rng = np.random.default_rng(21 + n_bones)
    skeleton = _offset_rig(rng, n_bones, chain)
    pose = skeleton.forward_kinematics()
    world = {}
    for name in skeleton.names:
        parent = skeleton.parent(name)
        if parent is None:
            world[name] = _matrix(skeleton.rotation(name), skeleton.root_position)
            continue
        offset = skeleton.offset(name)
        if offset is None:  # the thesis's rule: the parent's tail, in the parent's joint frame
            frame = Q.to_matrix(skeleton.frame_rotation(parent))
            offset = frame @ np.array([0.0, skeleton.length(parent), 0.0])
        world[name] = world[parent] @ _matrix(Q.identity(), offset) @ _matrix(skeleton.rotation(name), np.zeros(3))
    for i, name in enumerate(skeleton.names):
        joint = world[name]
        bone = joint[:3, :3] @ Q.to_matrix(skeleton.frame_rotation(name))
        np.testing.assert_allclose(pose.heads[i], joint[:3, 3], atol=1e-12)
        np.testing.assert_allclose(pose.joint_matrices()[i], joint, atol=1e-12)
        np.testing.assert_allclose(Q.to_matrix(pose.orientations[i]), bone, atol=1e-12)
        np.testing.assert_allclose(pose.tails[i], joint[:3, 3] + bone[:, 1] * skeleton.length(name), atol=1e-12)


def test_translation_is_the_head_in_the_parents_joint_frame_for_either_rule():
    rng = np.random.default_rng(5)
    skeleton = _offset_rig(rng)
    pose = skeleton.forward_kinematics()
    for i, name in enumerate(skeleton.names):
        p = skeleton.parents[i]
        expected = (
            pose.heads[i] if p < 0 else Q.rotate(pose.heads[i] - pose.heads[p], Q.conjugate(pose.joint_orientations[p]))
        )
        np.testing.assert_allclose(skeleton.translation(name), expected, atol=1e-12)


def test_several_children_at_different_offsets_and_a_zero_length_joint():
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("hips", length=0.0)
    skeleton.add_bone("spine", parent="hips", length=1.0, offset=[0, 0, 0])
    skeleton.add_bone(
        "thigh_l", parent="hips", length=1.0, offset=[0.2, 0, 0], rotation=Q.from_axis_angle([0, 0, 1], np.pi)
    )
    skeleton.add_bone(
        "thigh_r", parent="hips", length=1.0, offset=[-0.2, 0, 0], rotation=Q.from_axis_angle([0, 0, 1], np.pi)
    )
    pose = skeleton.forward_kinematics()
    np.testing.assert_allclose(pose.heads, [[0, 0, 0], [0, 0, 0], [0.2, 0, 0], [-0.2, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(pose.tails[2:], [[0.2, -1, 0], [-0.2, -1, 0]], atol=1e-15)
    assert pose.lengths[0] == 0.0


def test_setting_a_translation_moves_the_root_or_a_child():
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("root")
    skeleton.add_bone("child", parent="root")
    skeleton.set_translation("root", [1, 2, 3])
    skeleton.set_translation("child", [0, 0, 1])
    np.testing.assert_allclose(skeleton.forward_kinematics().heads, [[1, 2, 3], [1, 2, 4]])


def test_offsets_round_trip_through_version_2_and_plain_skeletons_stay_version_1(tmp_path):
    skeleton = _offset_rig(np.random.default_rng(8))
    path = save_skinlab_json(tmp_path / "rig.json", skeleton)
    data = json.loads(path.read_text())
    assert data["version"] == 2
    loaded = load_skeleton(path)
    for field in ("heads", "tails", "orientations", "joint_orientations"):
        np.testing.assert_allclose(
            getattr(loaded.forward_kinematics(), field), getattr(skeleton.forward_kinematics(), field), atol=1e-14
        )
    _, plain = skinlab.models.tube()
    assert json.loads(save_skinlab_json(tmp_path / "humanoid.json", plain).read_text())["version"] == 1


def test_a_version_1_file_with_offsets_is_refused(tmp_path):
    data = skeleton_to_dict(_offset_rig(np.random.default_rng(8)))
    data["version"] = 1
    with pytest.raises(ValueError, match=r"bone 'b0' has \['frame_rotation'\], which need version 2"):
        skeleton_from_dict(data)


def test_from_arrays_builds_what_add_bone_builds():
    rng = np.random.default_rng(31)
    n = 12
    parents = [-1] + [int(rng.integers(0, i)) for i in range(1, n)]
    lengths = rng.uniform(0.0, 1.0, n)
    rotations = rng.normal(size=(n, 4))
    offsets = rng.normal(size=(n, 3))
    frames = rng.normal(size=(n, 4))
    frames[3] = [2.0, 0.0, 0.0, 0.0]  # the identity once normalized: stored as no frame rotation
    root = rng.normal(size=3)
    names = [f"b{i}" for i in range(n)]
    built = skinlab.Skeleton(root_position=root)
    for i in range(n):
        built.add_bone(
            names[i],
            None if i == 0 else names[parents[i]],
            lengths[i],
            rotations[i],
            None if i == 0 else offsets[i],
            frames[i],
        )
    fast = skinlab.Skeleton.from_arrays(names, parents, lengths, rotations, offsets, frames, root_position=root)
    assert skeleton_to_dict(fast) == skeleton_to_dict(built)
    a, b = fast.forward_kinematics(), built.forward_kinematics()
    np.testing.assert_array_equal(a.heads, b.heads)
    np.testing.assert_array_equal(a.orientations, b.orientations)
    plain = skinlab.Skeleton.from_arrays(names[:3], [-1, 0, 1], [1.0, 1.0, 1.0], np.tile([1.0, 0, 0, 0], (3, 1)))
    np.testing.assert_allclose(plain.forward_kinematics().tails[-1], [0.0, 3.0, 0.0])


@pytest.mark.parametrize(
    ("change", "error", "message"),
    [
        ({"names": ["a", "b", "a"]}, ValueError, "names: duplicate bone name 'a'"),
        ({"names": ["a", " b", "c"]}, ValueError, "name: bone names must be non-empty"),
        ({"parents": [-1, 0, 2]}, ValueError, "parents: bone 'c' has parent 2, expected an index from 0 to 1"),
        ({"parents": [0, 0, 1]}, ValueError, "parents: bone 'a' has parent 0, expected -1"),
        ({"parents": [-1, 0.0, 1]}, TypeError, "parents: bone 'b' has parent 0.0"),
        ({"lengths": [1.0, -1.0, 1.0]}, ValueError, "lengths: bone 'b' has a negative length"),
        ({"rotations": [[1, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0]]}, ValueError, "rotations: "),
        ({"rotations": [[1, 0, 0, 0]]}, ValueError, "rotations: expected 3 rows (one per bone), got 1"),
        ({"offsets": [[0, 0, 0], [0, np.nan, 0], [0, 0, 0]]}, ValueError, "offsets: contains NaN"),
    ],
)
def test_from_arrays_refuses_bad_bones_naming_them(change, error, message):
    arguments = {
        "names": ["a", "b", "c"],
        "parents": [-1, 0, 1],
        "lengths": [1.0, 1.0, 1.0],
        "rotations": np.tile([1.0, 0.0, 0.0, 0.0], (3, 1)),
        "offsets": np.zeros((3, 3)),
    }
    arguments.update(change)
    with pytest.raises(error, match=re.escape(message)):
        skinlab.Skeleton.from_arrays(**arguments)


# ------------------------------------------------------------------ linear maps (glTF shear)
def _stretch(rng):
    """A random orientation-keeping 3x3 map: a tilted uneven stretch with a turn."""
    turn = Q.to_matrix(Q.normalize(rng.normal(size=4)))
    return Q.to_matrix(Q.normalize(rng.normal(size=4))) @ turn @ np.diag(rng.uniform(0.5, 1.8, 3)) @ turn.T


def _affine_rig(rng):
    """Four bones with offsets, frame rotations, linear and pre-linear maps, one without an offset."""
    skeleton = skinlab.Skeleton(rng.normal(size=3))
    skeleton.add_bone("a", length=0.7, rotation=rng.normal(size=4), linear=_stretch(rng), pre_linear=_stretch(rng))
    skeleton.add_bone("b", "a", 0.5, rng.normal(size=4), rng.normal(size=3), rng.normal(size=4), _stretch(rng))
    skeleton.add_bone("c", "b", 0.4, rng.normal(size=4), None, rng.normal(size=4), pre_linear=_stretch(rng))
    skeleton.add_bone("d", "a", 0.3, rng.normal(size=4), rng.normal(size=3), None, _stretch(rng), _stretch(rng))
    return skeleton


def _world_by_hand(skeleton):
    """Each bone's world 4x4 composed directly: G = G_parent T(translation) P R L."""
    world = []
    for name, parent in zip(skeleton.names, skeleton.parents):
        local = np.eye(4)
        pre = skeleton.pre_linear(name)
        linear = skeleton.linear(name)
        local[:3, :3] = (
            (np.eye(3) if pre is None else pre)
            @ Q.to_matrix(skeleton.rotation(name))
            @ (np.eye(3) if linear is None else linear)
        )
        local[:3, 3] = skeleton.translation(name)
        world.append(local if parent < 0 else world[parent] @ local)
    return np.array(world)


def test_forward_kinematics_with_linear_maps_composes_the_affine_world_matrices():
    skeleton = _affine_rig(np.random.default_rng(21))
    pose = skeleton.forward_kinematics()
    world = _world_by_hand(skeleton)
    np.testing.assert_allclose(pose.joint_matrices(), world, atol=1e-12)
    np.testing.assert_allclose(pose.heads, world[:, :3, 3], atol=1e-12)
    rotation = Q.to_matrix(pose.joint_orientations)
    np.testing.assert_allclose(np.swapaxes(rotation, 1, 2) @ rotation, np.tile(np.eye(3), (4, 1, 1)), atol=1e-12)
    np.testing.assert_allclose(pose.linear, np.swapaxes(pose.linear, 1, 2), atol=1e-12)  # the polar stretch
    assert np.linalg.eigvalsh(pose.linear).min() > 0
    frames = [skeleton.frame_rotation(n) for n in skeleton.names]
    np.testing.assert_allclose(pose.orientations, Q.multiply(pose.joint_orientations, frames), atol=1e-12)
    tails = [
        world[b, :3, :3] @ Q.rotate([0, length, 0], f) + world[b, :3, 3]
        for b, (length, f) in enumerate(zip(skeleton.lengths, frames))
    ]
    np.testing.assert_allclose(pose.tails, tails, atol=1e-12)
    np.testing.assert_allclose(pose.heads[2], pose.tails[1], atol=1e-12)  # "c" has no offset: at b's tail
    path = skeleton.path_kinematics("c")
    np.testing.assert_allclose(path.linear, pose.linear[[0, 1, 2]], atol=0)
    np.testing.assert_allclose(path.joint_matrices(), world[[0, 1, 2]], atol=1e-12)


def test_identity_maps_leave_a_skeleton_rigid_and_its_pose_unchanged():
    rng = np.random.default_rng(22)
    skeleton = _offset_rig(rng)
    before = skeleton.forward_kinematics()
    assert not skeleton.has_linear and before.linear is None and before.rigid
    same = skinlab.Skeleton(skeleton.root_position)
    for name, parent in zip(skeleton.names, skeleton.parents):
        same.add_bone(
            name,
            None if parent < 0 else skeleton.names[parent],
            skeleton.length(name),
            skeleton.rotation(name),
            skeleton.offset(name),
            skeleton.frame_rotation(name),
            np.eye(3),
            np.eye(3),
        )
    assert not same.has_linear
    after = same.forward_kinematics()
    for field in ("heads", "tails", "orientations", "joint_orientations"):
        np.testing.assert_array_equal(getattr(after, field), getattr(before, field))


def test_linear_maps_survive_copy_removal_and_reordering():
    skeleton = _affine_rig(np.random.default_rng(23))
    world = _world_by_hand(skeleton)
    copy = skeleton.copy()
    np.testing.assert_allclose(copy.forward_kinematics().joint_matrices(), world, atol=1e-12)
    copy.remove_bone("b")
    assert copy.names == ("a", "d")
    np.testing.assert_allclose(copy.forward_kinematics().joint_matrices(), world[[0, 3]], atol=1e-12)
    np.testing.assert_array_equal(copy.linear("d"), skeleton.linear("d"))
    np.testing.assert_array_equal(copy.pre_linear("d"), skeleton.pre_linear("d"))
    moved = skeleton.copy()
    moved.set_parent("b", "d")  # reorders: b and c now come after d
    assert moved.names == ("a", "d", "b", "c")
    np.testing.assert_array_equal(moved.pre_linear("c"), skeleton.pre_linear("c"))
    np.testing.assert_allclose(moved.forward_kinematics().joint_matrices(), _world_by_hand(moved), atol=1e-12)


def test_linear_maps_round_trip_through_version_3(tmp_path):
    skeleton = _affine_rig(np.random.default_rng(24))
    path = save_skinlab_json(tmp_path / "affine.json", skeleton)
    data = json.loads(path.read_text())
    assert data["version"] == 3
    assert "pre_linear" in data["bones"][0] and "linear" in data["bones"][1] and "linear" not in data["bones"][2]
    loaded = load_skeleton(path)
    np.testing.assert_allclose(loaded.forward_kinematics().joint_matrices(), _world_by_hand(skeleton), atol=1e-14)
    assert (
        json.loads(save_skinlab_json(tmp_path / "rig.json", _offset_rig(np.random.default_rng(8))).read_text())[
            "version"
        ]
        == 2
    )
    data["version"] = 2
    with pytest.raises(ValueError, match=re.escape("bone 'a' has ['linear', 'pre_linear'], which need version 3")):
        skeleton_from_dict(data)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (np.eye(2), "linear: expected a 3x3 matrix, got shape (2, 2)"),
        (np.diag([1.0, 1.0, -1.0]), "linear: must keep orientation and volume (determinant > 0), got -1"),
        (np.zeros((3, 3)), "linear: must keep orientation and volume (determinant > 0), got 0"),
        ([[1, 0, 0], [0, np.nan, 0], [0, 0, 1]], "linear"),
    ],
)
def test_bad_linear_maps_name_the_argument(value, message):
    skeleton = skinlab.Skeleton()
    with pytest.raises(ValueError, match=re.escape(message)):
        skeleton.add_bone("a", linear=value)
    with pytest.raises(ValueError, match=re.escape(message.replace("linear", "pre_linear", 1))):
        skeleton.add_bone("a", pre_linear=value)
    assert skeleton.n_bones == 0


def test_from_arrays_takes_linear_maps_one_per_bone():
    skeleton = _affine_rig(np.random.default_rng(25))
    args = (
        skeleton.names,
        skeleton.parents,
        skeleton.lengths,
        skeleton.rotations,
        [skeleton.translation(n) for n in skeleton.names],
        [skeleton.frame_rotation(n) for n in skeleton.names],
        skeleton.root_position,
    )
    built = skinlab.Skeleton.from_arrays(
        *args, [skeleton.linear(n) for n in skeleton.names], [skeleton.pre_linear(n) for n in skeleton.names]
    )
    np.testing.assert_allclose(built.forward_kinematics().joint_matrices(), _world_by_hand(skeleton), atol=1e-12)
    with pytest.raises(ValueError, match=re.escape("pre_linear: expected 4 entries (one per bone), got 1")):
        skinlab.Skeleton.from_arrays(*args, None, [None])
    with pytest.raises(ValueError, match=re.escape("linear[2]: must keep orientation")):
        skinlab.Skeleton.from_arrays(*args, [None, None, -np.eye(3), None])


def test_a_pose_checks_its_linear_part():
    pose = _affine_rig(np.random.default_rng(26)).forward_kinematics()
    with pytest.raises(ValueError, match=re.escape("linear: expected shape (4, 3, 3), got (3, 3, 3)")):
        skinlab.Pose(pose.names, pose.parents, pose.heads, pose.tails, pose.orientations, None, pose.linear[:3])
    rebuilt = skinlab.Pose(pose.names, pose.parents, pose.heads, pose.tails, pose.orientations, None, pose.linear)
    expected = Q.to_matrix(pose.orientations) @ pose.linear  # joint frames are the bone frames here
    np.testing.assert_allclose(rebuilt.joint_matrices()[:, :3, :3], expected, atol=0)
    with pytest.raises(ValueError, match="read-only"):
        rebuilt.linear[0, 0, 0] = 2.0


# ------------------------------------------------------------------ one forward-kinematics walk
def _random_rig(rng, n_bones, affine):
    """A random tree whose bones each may have an offset, a frame rotation and (``affine``) maps.

    Returns the skeleton and its bones' raw values, ``(parent, length, rotation, offset, frame,
    pre, linear)`` with ``None`` for the defaults, as given to ``add_bone``.
    """
    skeleton = skinlab.Skeleton(rng.normal(size=3))
    bones = []
    for i in range(n_bones):
        parent = -1 if i == 0 else int(rng.integers(0, i))
        values = (
            parent,
            float(rng.uniform(0.0, 1.5)),
            Q.normalize(rng.normal(size=4)),
            rng.normal(size=3) if parent >= 0 and rng.random() < 0.5 else None,
            Q.normalize(rng.normal(size=4)) if rng.random() < 0.5 else None,
            _stretch(rng) if affine and rng.random() < 0.4 else None,
            _stretch(rng) if affine and rng.random() < 0.4 else None,
        )
        _, length, rotation, offset, frame, pre, linear = values
        skeleton.add_bone(f"j{i}", None if i == 0 else f"j{parent}", length, rotation, offset, frame, linear, pre)
        bones.append(values)
    return skeleton, bones


def _chain_of_4x4(root, bones):
    """World joint matrices and tails by the glTF rule, one 4x4 product per bone.

    ``G = G_parent T(step) P R L``, the step the offset or else the parent's tail in its joint
    frame, ``rotate((0, length, 0), frame)``; the tail is ``G`` applied to the bone's own.
    """
    eye = np.eye(3)
    world, tails = [], []
    for parent, length, rotation, offset, frame, pre, linear in bones:
        local = np.eye(4)
        local[:3, :3] = (eye if pre is None else pre) @ Q.to_matrix(rotation) @ (eye if linear is None else linear)
        if parent < 0:
            local[:3, 3] = root
        else:
            _, above, _, _, above_frame, _, _ = bones[parent]
            own = Q.rotate([0.0, above, 0.0], Q.identity() if above_frame is None else above_frame)
            local[:3, 3] = own if offset is None else offset
        matrix = local if parent < 0 else world[parent] @ local
        world.append(matrix)
        bone = Q.rotate([0.0, length, 0.0], Q.identity() if frame is None else frame)
        tails.append(matrix[:3, :3] @ bone + matrix[:3, 3])
    return np.array(world), np.array(tails)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_bones=st.integers(1, 30), affine=st.booleans())
def test_forward_kinematics_equals_a_chain_of_4x4_matrices_on_random_trees(seed, n_bones, affine):
    rng = np.random.default_rng(seed)
    skeleton, bones = _random_rig(rng, n_bones, affine)
    pose = skeleton.forward_kinematics()
    world, tails = _chain_of_4x4(skeleton.root_position, bones)
    np.testing.assert_allclose(pose.joint_matrices(), world, atol=1e-9)
    np.testing.assert_allclose(pose.heads, world[:, :3, 3], atol=1e-9)
    np.testing.assert_allclose(pose.tails, tails, atol=1e-9)
    assert (pose.linear is None) == (not skeleton.has_linear) == pose.rigid
    rotation = Q.to_matrix(pose.joint_orientations)  # a rotation, whatever the joint's stretch
    np.testing.assert_allclose(np.swapaxes(rotation, 1, 2) @ rotation, np.tile(np.eye(3), (n_bones, 1, 1)), atol=1e-9)
    frames = [Q.identity() if frame is None else frame for *_, frame, _, _ in bones]
    assert_quaternions_equal(pose.orientations, Q.multiply(pose.joint_orientations, frames), atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(pose.orientations, axis=1), 1.0, atol=1e-12)


@pytest.mark.parametrize("n_bones", [1, 2, 3, 4, 5, 8, 9, 16, 17, 40])
def test_forward_kinematics_of_chains_across_the_doubling_rounds(n_bones):
    # a chain is the deepest tree: depth n - 1 takes ceil(log2(n)) rounds; each count around a power of two
    rng = np.random.default_rng(n_bones)
    skeleton = skinlab.Skeleton(rng.normal(size=3))
    bones = []
    for i in range(n_bones):
        values = (i - 1, float(rng.uniform(0.2, 1.0)), Q.normalize(rng.normal(size=4)), None, None, None, None)
        skeleton.add_bone(f"j{i}", None if i == 0 else f"j{i - 1}", values[1], values[2])
        bones.append(values)
    pose = skeleton.forward_kinematics()
    world, tails = _chain_of_4x4(skeleton.root_position, bones)
    np.testing.assert_allclose(pose.joint_matrices(), world, atol=1e-12)
    np.testing.assert_allclose(pose.tails, tails, atol=1e-12)
    np.testing.assert_allclose(pose.heads[1:], pose.tails[:-1], atol=1e-12)


def _rebuilt(skeleton):
    """The same bones built afresh through the public accessors (no kept tables)."""
    names = skeleton.names
    fresh = skinlab.Skeleton(skeleton.root_position)
    for name, parent in zip(names, skeleton.parents):
        fresh.add_bone(
            name,
            None if parent < 0 else names[parent],
            skeleton.length(name),
            skeleton.rotation(name),
            skeleton.offset(name),
            skeleton.frame_rotation(name),
            skeleton.linear(name),
            skeleton.pre_linear(name),
        )
    return fresh


def _same_pose(a, b):
    assert a.names == b.names and a.parents == b.parents
    for field in ("heads", "tails", "orientations", "joint_orientations"):
        np.testing.assert_allclose(getattr(a, field), getattr(b, field), atol=1e-12)
    assert (a.linear is None) == (b.linear is None)


@pytest.mark.parametrize("affine", [False, True])
def test_every_edit_reaches_forward_kinematics(affine):
    # forward kinematics keeps what it reads besides the rotations until an edit: each edit must show
    rng = np.random.default_rng(33)
    skeleton, _ = _random_rig(rng, 12, affine)
    name = skeleton.names[5]
    edits = [
        lambda: skeleton.set_rotation(name, rng.normal(size=4)),
        lambda: skeleton.set_rotations(rng.normal(size=(skeleton.n_bones, 4))),
        lambda: skeleton.set_length(skeleton.parent(name), 2.5),
        lambda: skeleton.set_translation(name, rng.normal(size=3)),
        lambda: setattr(skeleton, "root_position", rng.normal(size=3)),
        lambda: skeleton.add_bone("extra", name, 0.6, rng.normal(size=4)),
        lambda: skeleton.set_parent(
            name, skeleton.names[-1] if skeleton.names[-1] not in skeleton.subtree(name) else skeleton.names[0]
        ),
        lambda: skeleton.remove_bone(skeleton.names[3]),
    ]
    for edit in edits:
        before = skeleton.forward_kinematics()
        edit()
        after = skeleton.forward_kinematics()
        _same_pose(after, _rebuilt(skeleton).forward_kinematics())
        moved = after.n_bones != before.n_bones or not np.allclose(
            np.hstack([after.heads, after.tails]), np.hstack([before.heads, before.tails])
        )
        assert moved  # (each edit changes the pose: the test would notice a stale table)


def test_a_pose_keeps_its_values_when_the_skeleton_moves_on():
    skeleton, _ = _random_rig(np.random.default_rng(4), 6, affine=False)
    pose = skeleton.forward_kinematics()
    kept = {field: getattr(pose, field).copy() for field in ("heads", "tails", "orientations")}
    skeleton.set_rotation(skeleton.names[0], Q.from_axis_angle([1.0, 0.0, 0.0], 1.0))
    for field, values in kept.items():
        np.testing.assert_array_equal(getattr(pose, field), values)
        assert not getattr(pose, field).flags.writeable
    with pytest.raises(ValueError):
        pose.heads[0, 0] = 1.0


def test_copies_share_nothing_that_edits_change():
    skeleton, _ = _random_rig(np.random.default_rng(8), 7, affine=True)
    copy = skeleton.copy()
    pose = copy.forward_kinematics()
    skeleton.set_rotation(skeleton.names[2], Q.from_axis_angle([0.0, 0.0, 1.0], 0.7))
    skeleton.set_length(skeleton.names[1], 3.0)
    _same_pose(copy.forward_kinematics(), pose)


@pytest.mark.parametrize("affine", [False, True])
def test_from_arrays_without_validation_builds_what_the_checked_call_builds(affine):
    rng = np.random.default_rng(15 + affine)
    skeleton, bones = _random_rig(rng, 9, affine)
    names, parents = list(skeleton.names), list(skeleton.parents)
    offsets = np.array([np.zeros(3) if skeleton.offset(n) is None else skeleton.offset(n) for n in names])
    for k, offset in enumerate(skeleton.offset(n) for n in names):
        if offset is None and k > 0:
            offsets[k] = skeleton.translation(names[k])  # every bone placed by an offset
    frames = np.array([skeleton.frame_rotation(n) for n in names])
    maps = [np.eye(3) if m is None else m for m in (skeleton.linear(n) for n in names)]  # identity: no map
    pre = [skeleton.pre_linear(n) for n in names]
    arguments = (names, parents, skeleton.lengths, skeleton.rotations, offsets, frames, skeleton.root_position)
    checked = skinlab.Skeleton.from_arrays(*arguments, maps, pre)
    trusted = skinlab.Skeleton.from_arrays(*arguments, maps, pre, validate=False)
    offsets[:] = 0.0  # the arrays were copied in
    _same_pose(trusted.forward_kinematics(), checked.forward_kinematics())
    _same_pose(trusted.forward_kinematics(), skeleton.forward_kinematics())
    assert trusted.has_linear == checked.has_linear == skeleton.has_linear
    assert [trusted.linear(n) is None for n in names] == [skeleton.linear(n) is None for n in names]
    assert trusted.frame_rotation(names[0]) is not None and trusted.offset(names[0]) is None
