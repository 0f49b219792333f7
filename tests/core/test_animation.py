import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skinlab
from skinlab import models
from skinlab import quaternion as Q
from skinlab.core.animation import SkeletonAnimation, helix_twist
from skinlab.formats.skinlab_json import (
    animation_from_dict,
    animation_to_dict,
    animation_to_json,
    load_animation,
    save_skinlab_json,
)
from strategies import random_skeleton, random_unit_quaternions

Z = [0.0, 0.0, 1.0]


def rotation_angle(q):
    """Angle of a rotation in [0, pi], whatever the sign of q."""
    return 2.0 * np.arccos(np.clip(np.abs(Q.normalize(q)[..., 0]), 0.0, 1.0))


def angle_between(p, q):
    """Angle of the rotation taking p to q, in [0, pi]."""
    return rotation_angle(Q.multiply(Q.conjugate(p), q))


def two_bone_skeleton():
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("a", length=1.0)
    skeleton.add_bone("b", parent="a", length=0.5)
    return skeleton


@pytest.fixture
def simple():
    """Bone 'b' turns 0 -> 90 -> 0 degrees about Z at t = 0, 1, 2; bone 'a' stays still."""
    animation = SkeletonAnimation(["a", "b"])
    rest = Q.identity()
    animation.add_key_rotations(0.0, [rest, rest])
    animation.add_key_rotations(1.0, [rest, Q.from_axis_angle(Z, np.pi / 2)])
    animation.add_key_rotations(2.0, [rest, rest])
    return animation


# ------------------------------------------------------------------ keys and sampling
def test_add_key_records_the_skeletons_rotations():
    rng = np.random.default_rng(1)
    skeleton = random_skeleton(rng, 6)
    animation = SkeletonAnimation.for_skeleton(skeleton)
    animation.add_key(0.5, skeleton)
    assert animation.names == skeleton.names
    assert animation.n_keys == 1
    np.testing.assert_allclose(animation.rotations[0], skeleton.rotations)
    np.testing.assert_allclose(animation.sample(123.0), skeleton.rotations)


def test_keys_stay_sorted_and_properties(simple):
    simple.add_key_rotations(0.5, [Q.identity(), Q.from_axis_angle(Z, 0.1)])
    np.testing.assert_array_equal(simple.times, [0.0, 0.5, 1.0, 2.0])
    assert simple.n_keys == 4
    assert simple.n_bones == 2
    assert simple.duration == 2.0
    simple.loop_gap = 0.5
    assert simple.duration == 2.5
    simple.remove_key(0.5)
    np.testing.assert_array_equal(simple.times, [0.0, 1.0, 2.0])
    assert "3 keys" in repr(simple)


def test_duplicate_time_raises_unless_replace(simple):
    new = [Q.identity(), Q.from_axis_angle(Z, 0.3)]
    with pytest.raises(ValueError, match="time: a key already exists at 1.0"):
        simple.add_key_rotations(1.0, new)
    with pytest.raises(ValueError, match="replace=True"):
        simple.add_key_rotations(1.0 + 1e-12, new)
    simple.add_key_rotations(1.0, new, replace=True)
    assert simple.n_keys == 3
    np.testing.assert_allclose(simple.sample(1.0)[1], new[1])


def test_sampling_hits_the_keys_and_interpolates(simple):
    for interpolation in ("slerp", "nlerp", "linear"):
        for k, t in enumerate(simple.times):
            np.testing.assert_allclose(
                simple.sample(t, loop=False, interpolation=interpolation), simple.rotations[k], atol=1e-12
            )
        halfway = simple.sample(0.5, interpolation=interpolation)
        np.testing.assert_allclose(halfway[1], Q.from_axis_angle(Z, np.pi / 4), atol=1e-12)
        np.testing.assert_allclose(halfway[0], Q.identity())


def test_clamped_sampling_holds_the_end_keys(simple):
    simple.remove_key(0.0)
    np.testing.assert_allclose(simple.sample(0.0, loop=False), simple.rotations[0])
    np.testing.assert_allclose(simple.sample(-5.0, loop=False), simple.rotations[0])
    np.testing.assert_allclose(simple.sample(7.0, loop=False), simple.rotations[-1])


def test_loop_with_closing_key_repeats_every_duration(simple):
    assert simple.loop_gap == 0.0
    for t in (0.0, 0.3, 1.0, 1.7):
        for cycle in (-2, 1, 3):
            np.testing.assert_allclose(simple.sample(t + cycle * simple.duration), simple.sample(t), atol=1e-9)


def test_loop_gap_blends_the_last_key_into_the_first():
    animation = SkeletonAnimation(["a"], loop_gap=1.0)
    animation.add_key_rotations(0.0, [Q.identity()])
    animation.add_key_rotations(1.0, [Q.from_axis_angle(Z, np.pi / 2)])
    assert animation.duration == 2.0
    np.testing.assert_allclose(animation.sample(1.5)[0], Q.from_axis_angle(Z, np.pi / 4), atol=1e-12)
    np.testing.assert_allclose(animation.sample(2.0)[0], Q.identity(), atol=1e-12)
    np.testing.assert_allclose(animation.sample(1.5, loop=False)[0], Q.from_axis_angle(Z, np.pi / 2))


def test_array_of_times_gives_one_pose_per_time(simple):
    times = np.linspace(-1.0, 5.0, 12).reshape(3, 4)
    out = simple.sample(times)
    assert out.shape == (3, 4, 2, 4)
    for index in np.ndindex(times.shape):
        np.testing.assert_allclose(out[index], simple.sample(float(times[index])), atol=1e-12)


def test_single_key_is_constant():
    animation = SkeletonAnimation(["a"], loop_gap=0.5)
    q = Q.from_axis_angle(Z, 1.0)
    animation.add_key_rotations(2.0, [q])
    for loop in (True, False):
        np.testing.assert_allclose(animation.sample(-3.0, loop=loop)[0], q)
        np.testing.assert_allclose(animation.sample(9.0, loop=loop)[0], q)


def test_slerp_turns_at_constant_speed_and_nlerp_does_not():
    animation = SkeletonAnimation(["a"])
    animation.add_key_rotations(0.0, [Q.identity()])
    animation.add_key_rotations(1.0, [Q.from_axis_angle([1.0, 2.0, 2.0], np.radians(160.0))])
    t = np.linspace(0.0, 1.0, 21)
    slerp = angle_between(Q.identity(), animation.sample(t, loop=False)[:, 0])
    np.testing.assert_allclose(slerp, np.radians(160.0) * t, atol=1e-9)
    nlerp = angle_between(Q.identity(), animation.sample(t, loop=False, interpolation="nlerp")[:, 0])
    np.testing.assert_allclose(nlerp[[0, 10, 20]], np.radians([0.0, 80.0, 160.0]), atol=1e-9)
    assert np.max(np.abs(nlerp - slerp)) > np.radians(4.0)  # 5.5 degrees off at a quarter


def test_linear_takes_the_long_way_when_signs_differ():
    animation = SkeletonAnimation(["a"])
    animation.add_key_rotations(0.0, [Q.identity()])
    animation.add_key_rotations(1.0, [-Q.from_axis_angle(Z, np.pi / 2)])  # same rotation as +q
    short = animation.sample(0.5, loop=False)[0]
    for interpolation in ("slerp", "nlerp"):
        np.testing.assert_allclose(animation.sample(0.5, loop=False, interpolation=interpolation)[0], short)
    np.testing.assert_allclose(rotation_angle(short), np.pi / 4)
    long_way = animation.sample(0.5, loop=False, interpolation="linear")[0]
    np.testing.assert_allclose(rotation_angle(long_way), np.pi - np.pi / 4)


def test_linear_falls_back_to_the_earlier_key_where_the_blend_is_zero():
    animation = SkeletonAnimation(["a"])
    q = Q.from_axis_angle(Z, 0.4)
    animation.add_key_rotations(0.0, [q])
    animation.add_key_rotations(1.0, [-q])
    np.testing.assert_allclose(animation.sample(0.5, loop=False, interpolation="linear")[0], q)
    np.testing.assert_allclose(np.abs(animation.sample(0.5, loop=False)[0]), np.abs(q))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_keys=st.integers(1, 6), gap=st.floats(0.0, 2.0))
def test_sampling_properties(seed, n_keys, gap):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.1, 1.0, n_keys)) - 0.05
    keys = random_unit_quaternions(rng, n_keys * 3).reshape(n_keys, 3, 4)
    animation = SkeletonAnimation(["x", "y", "z"], gap, times, keys)
    for k, t in enumerate(times):
        for interpolation in ("slerp", "nlerp"):
            np.testing.assert_allclose(
                np.abs(np.sum(animation.sample(t, loop=False, interpolation=interpolation) * keys[k], axis=-1)),
                1.0,
                atol=1e-9,
            )
    t = rng.uniform(-10.0, 10.0, 7)
    out = animation.sample(t)
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-12)
    np.testing.assert_allclose(animation.sample(t + 3 * animation.duration), out, atol=1e-7)
    if n_keys > 1:
        for k in range(n_keys - 1):  # slerp stays on the arc: angles from both ends add up
            mid = animation.sample(0.5 * (times[k] + times[k + 1]), loop=False)
            total = angle_between(keys[k], keys[k + 1])
            np.testing.assert_allclose(angle_between(keys[k], mid) + angle_between(mid, keys[k + 1]), total, atol=1e-7)


# --------------------------------------------------------------------------- applying
def test_apply_sets_rotations_by_name_and_phase():
    skeleton = two_bone_skeleton()
    animation = SkeletonAnimation(["b", "a"], loop_gap=1.0)  # other order than the skeleton
    animation.add_key_rotations(0.0, [Q.identity(), Q.identity()])
    animation.add_key_rotations(1.0, [Q.from_axis_angle(Z, np.pi / 2), Q.from_axis_angle(Z, 0.2)])
    animation.apply(skeleton, 1.0)
    np.testing.assert_allclose(skeleton.rotation("b"), Q.from_axis_angle(Z, np.pi / 2), atol=1e-12)
    np.testing.assert_allclose(skeleton.rotation("a"), Q.from_axis_angle(Z, 0.2), atol=1e-12)
    other = two_bone_skeleton()
    animation.apply(other, 0.5, phase=0.25)  # 0.5 s + a quarter of the 2 s cycle
    np.testing.assert_allclose(other.rotation("b"), Q.from_axis_angle(Z, np.pi / 2), atol=1e-12)
    animation.add_key(3.0, other)
    np.testing.assert_allclose(animation.rotations[-1], [other.rotation("b"), other.rotation("a")])


def test_several_skeletons_share_one_animation_at_their_phases():
    rng = np.random.default_rng(5)
    skeleton = random_skeleton(rng, 5)
    animation = SkeletonAnimation(
        skeleton.names, 0.5, [0.0, 0.5, 1.0], random_unit_quaternions(rng, 15).reshape(3, 5, 4)
    )
    crowd = [skeleton.copy() for _ in range(4)]
    for k, member in enumerate(crowd):
        animation.apply(member, 0.3, phase=k / 4)
    for k, member in enumerate(crowd):
        np.testing.assert_allclose(member.rotations, animation.sample(0.3 + k / 4 * animation.duration), atol=1e-12)
    assert not np.allclose(crowd[0].rotations, crowd[1].rotations)


def test_mismatched_skeletons_are_rejected():
    animation = SkeletonAnimation(["a", "c"])
    with pytest.raises(ValueError, match=r"skeleton: its bones do not match.*missing \['c'\].*\['b'\]"):
        animation.add_key(0.0, two_bone_skeleton())
    animation.add_key_rotations(0.0, [Q.identity()] * 2)
    with pytest.raises(ValueError, match="skeleton: its bones do not match"):
        animation.apply(two_bone_skeleton(), 0.0)
    with pytest.raises(TypeError, match="skeleton: expected Skeleton, got"):
        animation.apply("a", 0.0)


# ------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "time, error, message",
    [
        (-0.1, ValueError, "time: expected at least 0.0, got -0.1"),
        (float("nan"), ValueError, "time: expected a finite number"),
        (float("inf"), ValueError, "time: expected a finite number"),
        ("1", TypeError, "time: expected a number, got str"),
        (True, TypeError, "time: expected a number, got bool"),
    ],
)
def test_bad_key_times(time, error, message):
    animation = SkeletonAnimation(["a"])
    with pytest.raises(error, match=message):
        animation.add_key_rotations(time, [Q.identity()])


@pytest.mark.parametrize(
    "rotations, message",
    [
        ([[1.0, 0.0, 0.0, 0.0]], "rotations: expected 2 rotations"),
        ([[1.0, 0.0, 0.0, 0.0]] * 3, "rotations: expected 2 rotations"),
        ([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]], r"rotations: expected shape \(\.\.\., 4\)"),
        ([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]], "rotations: the quaternion of bone 1 is zero"),
        ([[1.0, 0.0, 0.0, 0.0], [np.nan, 0.0, 0.0, 1.0]], "rotations: contains NaN"),
    ],
)
def test_bad_key_rotations(rotations, message):
    animation = SkeletonAnimation(["a", "b"])
    with pytest.raises(ValueError, match=message):
        animation.add_key_rotations(0.0, rotations)
    assert animation.n_keys == 0


def test_bad_constructor_arguments():
    with pytest.raises(TypeError, match="names: expected a sequence of bone names, got a single string"):
        SkeletonAnimation("ab")
    with pytest.raises(ValueError, match=r"names: duplicate bone names \['a'\]"):
        SkeletonAnimation(["a", "b", "a"])
    with pytest.raises(ValueError, match="names: an animation needs at least one bone"):
        SkeletonAnimation([])
    with pytest.raises(ValueError, match="names: bone names are non-empty strings"):
        SkeletonAnimation(["a", ""])
    with pytest.raises(ValueError, match="loop_gap: expected at least 0.0, got -1.0"):
        SkeletonAnimation(["a"], loop_gap=-1.0)
    with pytest.raises(TypeError, match="loop_gap: expected a number"):
        SkeletonAnimation(["a"], loop_gap="1")
    keys = np.tile(Q.identity(), (3, 1, 1))
    with pytest.raises(ValueError, match="times: unsorted key times 2.0 and 1.0 at keys 1 and 2"):
        SkeletonAnimation(["a"], 0.0, [0.0, 2.0, 1.0], keys)
    with pytest.raises(ValueError, match="times: duplicate key times 1.0 and 1.0"):
        SkeletonAnimation(["a"], 0.0, [0.0, 1.0, 1.0], keys)
    with pytest.raises(ValueError, match="times: key times must not be negative"):
        SkeletonAnimation(["a"], 0.0, [-1.0, 1.0, 2.0], keys)
    with pytest.raises(ValueError, match=r"rotations: expected shape \(3, 2, 4\)"):
        SkeletonAnimation(["a", "b"], 0.0, [0.0, 1.0, 2.0], keys)
    with pytest.raises(ValueError, match="times: give both times and rotations"):
        SkeletonAnimation(["a"], 0.0, [0.0])


def test_bad_sampling_arguments(simple):
    with pytest.raises(ValueError, match="interpolation: expected one of 'slerp', 'nlerp', 'linear', 'step', got 'cub"):
        simple.sample(0.0, interpolation="cubic")
    with pytest.raises(TypeError, match="interpolation: expected one of .*, got int"):
        simple.sample(0.0, interpolation=3)
    with pytest.raises(ValueError, match="interpolation: expected one of"):
        simple.interpolation = "cubic"
    with pytest.raises(ValueError, match="time: contains NaN"):
        simple.sample(float("nan"))
    with pytest.raises(ValueError, match="animation: has no keys yet"):
        SkeletonAnimation(["a"]).sample(0.0)
    with pytest.raises(ValueError, match="phase: expected a finite number"):
        simple.apply(two_bone_skeleton(), 0.0, phase=float("inf"))
    with pytest.raises(TypeError, match="phase: expected a number"):
        simple.apply(two_bone_skeleton(), 0.0, phase="half")
    with pytest.raises(ValueError, match=r"time: no key at 0.25 s; the keys are at \[0.0, 1.0, 2.0\]"):
        simple.remove_key(0.25)


# ------------------------------------------------------------------------------ files
def test_save_load_round_trip(tmp_path):
    rng = np.random.default_rng(9)
    skeleton = random_skeleton(rng, 7)
    animation = SkeletonAnimation(
        skeleton.names, 0.375, [0.0, 0.1, 0.7], random_unit_quaternions(rng, 21).reshape(3, 7, 4)
    )
    path = save_skinlab_json(tmp_path / "walk.json", animation)
    assert [p.name for p in tmp_path.iterdir()] == ["walk.json"]
    data = json.loads(path.read_text())
    assert (data["format"], data["version"]) == ("skinlab-animation", 1)
    assert data["bones"] == list(skeleton.names)
    assert set(data["keys"][0]["rotations"]) == set(skeleton.names)
    loaded = load_animation(path)
    assert loaded.names == animation.names
    assert loaded.loop_gap == animation.loop_gap
    np.testing.assert_array_equal(loaded.times, animation.times)
    np.testing.assert_array_equal(loaded.rotations, animation.rotations)
    empty = save_skinlab_json(tmp_path / "empty.json", SkeletonAnimation(["only"]))
    assert load_animation(empty).n_keys == 0


def test_saving_replaces_the_file_atomically(tmp_path):
    path = tmp_path / "a.json"
    path.write_text("old")
    animation = SkeletonAnimation(["a"])
    animation.add_key_rotations(0.0, [Q.identity()])
    save_skinlab_json(path, animation)
    assert load_animation(path).n_keys == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]


def _valid_text():
    animation = SkeletonAnimation(["hips", "knee"], loop_gap=0.5)
    animation.add_key_rotations(0.0, [Q.identity(), Q.identity()])
    animation.add_key_rotations(1.0, [Q.identity(), Q.from_axis_angle(Z, 0.5)])
    return animation_to_json(animation)


def _line(text, fragment, occurrence=1):
    position = -1
    for _ in range(occurrence):
        position = text.index(fragment, position + 1)
    return text.count("\n", 0, position) + 1


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t.replace('"version": 1', '"version": 4'), r"unknown animation format version 4"),
        (lambda t: t.replace("skinlab-animation", "skinlab-skeleton"), "not a skinlab animation file"),
        (lambda t: t.replace('"loop_gap": 0.5,', ""), r"missing fields \['loop_gap'\]"),
        (lambda t: t.replace('"loop_gap": 0.5', '"loop_gap": -0.5'), "loop_gap: expected at least 0.0"),
        (lambda t: t.replace('"bones": ["hips", "knee"]', '"bones": ["hips", "hips"]'), "duplicate bone names"),
        (lambda t: "[1, 2]", "expected a JSON object at the top level"),
    ],
)
def test_bad_files_name_the_file(tmp_path, edit, message):
    path = tmp_path / "bad.json"
    path.write_text(edit(_valid_text()))
    with pytest.raises(ValueError, match=message) as info:
        load_animation(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    "edit, message, line_of",
    [
        (
            lambda t: t.replace('"time": 1.0', '"time": 0.0'),
            "key 1 time 0.0 duplicates the previous key's 0.0",
            ('"time"', 2),
        ),
        (
            lambda t: t.replace('"time": 0.0', '"time": 2.0'),
            "key 1 time 1.0 comes before the previous key's 2.0",
            ('"time"', 2),
        ),
        (
            lambda t: t.replace('"time": 1.0', '"time": -1.0'),
            "key 1 time: expected at least 0.0",
            ('"time"', 2),
        ),
        (lambda t: t.replace('"time": 1.0', '"time": NaN'), "NaN is not a JSON number", ('"time"', 2)),
        (
            lambda t: t.replace('"time": 1.0', '"time": "soon"'),
            "key 1 time: expected a number",
            ('"time"', 2),
        ),
        (
            lambda t: t.replace('"knee": [1.0, 0.0, 0.0, 0.0]', '"knee": [0.0, 0.0, 0.0, 0.0]'),
            "bone 'knee': rotation is the zero",
            ('"knee": [0', 1),
        ),
        (
            lambda t: t.replace('"knee": [1.0, 0.0, 0.0, 0.0]', '"knee": [NaN, 0.0, 0.0, 1.0]'),
            "NaN is not a JSON number",
            ('"knee": [N', 1),
        ),
        (
            lambda t: t.replace('"knee": [1.0, 0.0, 0.0, 0.0]', '"knee": [1.0, 0.0]'),
            "bone 'knee': rotation must be a list of 4 numbers",
            ('"knee": [1.0, 0.0]', 1),
        ),
        (
            lambda t: t.replace('"knee": [1.0, 0.0, 0.0, 0.0]', '"elbow": [1.0, 0.0, 0.0, 0.0]'),
            r"key 0 has rotations for unknown bones \['elbow'\]",
            ('"elbow"', 1),
        ),
        (
            lambda t: t.replace(',\n        "knee": [1.0, 0.0, 0.0, 0.0]', ""),
            r"key 0 lacks rotations for bones \['knee'\]",
            ('"time"', 1),
        ),
        (
            lambda t: t.replace('"time": 1.0,', '"time": 1.0, "speed": 2,'),
            "key 1 must be an object with exactly 'time' and 'rotations'",
            ('"time"', 2),
        ),
    ],
)
def test_bad_keys_name_the_file_and_line(tmp_path, edit, message, line_of):
    text = edit(_valid_text())
    assert text != _valid_text()
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(ValueError, match=message) as info:
        load_animation(path)
    assert f"{path}, line {_line(text, *line_of)}:" in str(info.value)


def test_malformed_json_names_the_line(tmp_path):
    path = tmp_path / "bad.json"
    text = _valid_text().replace('"time": 1.0,', '"time": 1.0')
    path.write_text(text)
    line = _line(text, '"rotations"', 2)
    with pytest.raises(ValueError, match="malformed JSON") as info:
        load_animation(path)
    assert str(info.value).startswith(f"{path}, line {line}: ")


# --------------------------------------------------------------------------- examples
def test_helix_twist_turns_each_bone_about_its_axis():
    mesh, skeleton = models.helix(turns=1.0, n_bones=6, samples_per_turn=8, segments=4)
    rest_rotation = Q.from_axis_angle([1.0, 0.0, 0.0], 0.3)
    skeleton.set_rotation("bone2", rest_rotation)
    animation = helix_twist(skeleton, duration=2.0, twist=np.pi)
    assert animation.duration == pytest.approx(2.0)
    np.testing.assert_allclose(animation.sample(0.0), skeleton.rotations, atol=1e-12)
    quarter = animation.sample(0.5)
    offsets = Q.multiply(Q.conjugate(skeleton.rotations), quarter)
    np.testing.assert_allclose(offsets, np.tile(Q.from_axis_angle([0.0, 1.0, 0.0], np.pi / 6), (6, 1)), atol=1e-12)


def test_helix_twist_checks_its_arguments():
    with pytest.raises(TypeError, match="skeleton: expected Skeleton, got"):
        helix_twist(None)
    with pytest.raises(ValueError, match="duration: expected a positive number, got 0"):
        helix_twist(two_bone_skeleton(), duration=0.0)
    with pytest.raises(ValueError, match="twist: expected a finite number"):
        helix_twist(two_bone_skeleton(), twist=float("nan"))


def test_the_documented_example_is_what_save_writes():
    doc = (Path(__file__).parents[2] / "docs" / "file_formats.md").read_text(encoding="utf-8")
    example = re.search(r"## Animation files.*?```json\n(.*?)```", doc, re.S).group(1)
    animation = SkeletonAnimation(["hips", "knee"], loop_gap=0.5)
    animation.add_key_rotations(0.0, [Q.identity(), Q.identity()])
    animation.add_key_rotations(1.0, [Q.identity(), Q.from_axis_angle(Z, 0.5)])
    assert animation_to_json(animation) == example
    assert animation_from_dict(json.loads(example)).n_keys == 2


# ---------------------------------------------------------------- translations, step, version 2
def _root_motion():
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("hips", length=0.0)
    skeleton.add_bone("spine", parent="hips", offset=[0.0, 0.1, 0.0])
    turn = Q.from_axis_angle([0, 1, 0], np.pi / 2)
    animation = SkeletonAnimation(
        skeleton.names,
        times=[0.0, 1.0],
        rotations=[[Q.identity(), Q.identity()], [turn, Q.identity()]],
        translated=["hips", "spine"],
        translations=[[[0, 0, 0], [0, 0.1, 0]], [[2, 0, 0], [0, 0.3, 0]]],
        frame_time=1.0,
    )
    return skeleton, animation


def test_translations_move_linearly_and_apply_moves_the_root_and_the_offsets():
    skeleton, animation = _root_motion()
    np.testing.assert_allclose(animation.sample_translations(0.25, loop=False), [[0.5, 0, 0], [0, 0.15, 0]])
    animation.apply(skeleton, 0.5, loop=False)
    pose = skeleton.forward_kinematics()
    np.testing.assert_allclose(pose.heads, [[1.0, 0, 0], [1.0, 0.2, 0]], atol=1e-15)
    animation.apply(skeleton, 7.0, loop=False)
    np.testing.assert_allclose(skeleton.forward_kinematics().heads, [[2.0, 0, 0], [2.0, 0.3, 0]], atol=1e-15)


def test_step_interpolation_holds_the_earlier_key():
    _, animation = _root_motion()
    animation.interpolation = "step"
    np.testing.assert_array_equal(animation.sample(0.999, loop=False), animation.rotations[0])
    np.testing.assert_array_equal(animation.sample_translations(0.999, loop=False), animation.translations[0])
    np.testing.assert_array_equal(animation.sample(1.0, loop=False), animation.rotations[1])


def test_add_key_records_the_translated_bones():
    skeleton, animation = _root_motion()
    skeleton.set_translation("hips", [5.0, 0.0, 0.0])
    animation.add_key(3.0, skeleton)
    np.testing.assert_array_equal(animation.translations[-1], [[5.0, 0, 0], [0, 0.1, 0]])
    with pytest.raises(ValueError, match="translations: this animation translates"):
        animation.add_key_rotations(4.0, animation.rotations[0])


def test_translations_round_trip_through_version_2_and_plain_animations_stay_version_1(tmp_path):
    _, animation = _root_motion()
    animation.interpolation = "nlerp"
    path = save_skinlab_json(tmp_path / "motion.json", animation)
    data = json.loads(path.read_text())
    assert (data["version"], data["translated"], data["frame_time"]) == (2, ["hips", "spine"], 1.0)
    loaded = load_animation(path)
    np.testing.assert_array_equal(loaded.translations, animation.translations)
    np.testing.assert_allclose(loaded.rotations, animation.rotations, atol=1e-15)
    assert (loaded.translated, loaded.frame_time, loaded.interpolation) == (("hips", "spine"), 1.0, "nlerp")
    plain = SkeletonAnimation(["a"], times=[0.0], rotations=[[Q.identity()]])
    assert json.loads(animation_to_json(plain))["version"] == 1


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.update(version=1), r"fields \['frame_time', 'interpolation', 'translated'\] need version 2"),
        (lambda d: d["keys"][1].pop("translations"), "key 1 must be an object with exactly 'time', 'rotations' and"),
        (lambda d: d["keys"][0]["translations"].pop("spine"), "key 0 'translations' must map exactly the bones"),
        (lambda d: d["keys"][0]["translations"].update(spine=[0, "x", 0]), "key 0 bone 'spine': translation must be"),
        (lambda d: d.update(translated=["ghost"]), "translated: names must be distinct bones"),
    ],
)
def test_bad_version_2_files_name_the_problem(edit, message):
    data = animation_to_dict(_root_motion()[1])
    edit(data)
    with pytest.raises(ValueError, match=message):
        animation_from_dict(data)


def test_the_humanoid_clips_old_path_warns_and_gives_the_moved_functions():
    from skinlab.core import animation
    from skinlab.models import clips

    for name in ("walk_cycle", "wave"):
        with pytest.warns(DeprecationWarning, match=f"skinlab.core.animation.{name} is deprecated"):
            assert getattr(animation, name) is getattr(clips, name)
    with pytest.raises(AttributeError, match="no_such_clip"):
        animation.no_such_clip  # noqa: B018
