"""Tracks with their own key times inside SkeletonAnimation (skinlab.core.tracks)."""

import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from skinlab import quaternion as Q
from skinlab.core.animation import SkeletonAnimation
from skinlab.core.tracks import Track
from skinlab.formats.skinlab_json import animation_from_dict, animation_to_dict, animation_to_json, load_animation

Z = [0.0, 0.0, 1.0]


def _turn(angle):
    return Q.from_axis_angle(Z, angle)


def _two_timings():
    """Bone 'a' turns about Z from 0 to 90 degrees over 0..1 s; bone 'b' is stepped at 0.5 and 2 s;
    'a' moves from (0, 0, 0) to (4, 0, 0) over 1..3 s."""
    return SkeletonAnimation.from_tracks(
        ["a", "b"],
        {
            "a": Track([0.0, 1.0], [_turn(0.0), _turn(np.pi / 2)]),
            "b": Track([0.5, 2.0], [_turn(0.3), _turn(-0.3)], "step"),
        },
        {"a": Track([1.0, 3.0], [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0]])},
        loop_gap=1.0,
    )


# ------------------------------------------------------------------ sampling
@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_keys=st.integers(1, 7))
def test_linear_and_step_translations_match_numpy_interp_and_a_search(seed, n_keys):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.05, 1.0, n_keys)) + rng.uniform(0.0, 1.0)
    values = rng.normal(size=(n_keys, 3))
    t = rng.uniform(-1.0, times[-1] + 1.0, 40)
    linear = Track(times, values, "linear").sample(t)
    np.testing.assert_allclose(linear, np.stack([np.interp(t, times, v) for v in values.T], axis=1), atol=1e-12)
    held = [values[max(0, int(np.sum(times <= x)) - 1)] for x in t]
    np.testing.assert_array_equal(Track(times, values, "step").sample(t), held)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_bones=st.integers(1, 6))
def test_an_animation_samples_every_bone_as_its_track_alone(seed, n_bones):
    rng = np.random.default_rng(seed)
    names = [f"bone{i}" for i in range(n_bones)]
    shared = np.sort(rng.choice(np.arange(1, 40) / 10, 3, replace=False))  # some tracks share their times

    def random_track(width):
        n = int(rng.integers(1, 5))
        times = shared if rng.random() < 0.4 else np.sort(rng.choice(np.arange(0, 40) / 10, n, replace=False))
        method = rng.choice([None, "slerp", "nlerp", "linear", "step", "cubic"])
        values = rng.normal(size=(len(times), width))
        tangents = rng.normal(size=(2, len(times), width)) if method == "cubic" else (None, None)
        return Track(times, values, method, *tangents)

    rotations = {name: random_track(4) for name in names}
    translations = {name: random_track(3) for name in names if rng.random() < 0.5}
    animation = SkeletonAnimation.from_tracks(names, rotations, translations, interpolation="nlerp")
    t = rng.uniform(-1.0, 5.0, 25)
    for b, name in enumerate(names):
        alone = rotations[name].sample(t, "nlerp" if rotations[name].interpolation is None else None)
        np.testing.assert_allclose(animation.sample(t, loop=False)[:, b], alone, atol=1e-12)
    for k, name in enumerate(translations):
        np.testing.assert_allclose(
            animation.sample_translations(t, loop=False)[:, k], translations[name].sample(t), atol=1e-12
        )


def test_each_track_is_clamped_on_its_own_and_the_times_merge():
    animation = _two_timings()
    assert not animation.keyed_together and animation.track_interpolations
    np.testing.assert_array_equal(animation.times, [0.0, 0.5, 1.0, 2.0, 3.0])
    assert animation.duration == pytest.approx(4.0)
    at = animation.sample([0.0, 0.25, 0.5, 1.9, 2.0, 2.5], loop=False)
    angles = 2 * np.arctan2(at[..., 3], at[..., 0])
    np.testing.assert_allclose(angles[:, 0], [0.0, np.pi / 8, np.pi / 4, np.pi / 2, np.pi / 2, np.pi / 2])
    np.testing.assert_allclose(angles[:, 1], [0.3, 0.3, 0.3, 0.3, -0.3, -0.3])
    moved = animation.sample_translations([0.0, 1.0, 2.0, 3.0, 9.0], loop=False)[:, 0, 0]
    np.testing.assert_allclose(moved, [0.0, 0.0, 2.0, 4.0, 4.0])


def test_the_loop_gap_blends_every_tracks_last_value_into_its_first():
    animation = _two_timings()  # the cycle is 0..3 s, then 1 s back to the start
    t = np.array([3.25, 3.5, 3.75])
    u = (t - 3.0) / 1.0
    at = animation.sample(t)
    angles = 2 * np.arctan2(at[..., 3], at[..., 0])
    np.testing.assert_allclose(angles[:, 0], (1 - u) * np.pi / 2)  # a slerp about one axis: the angle moves linearly
    np.testing.assert_allclose(angles[:, 1], -0.3)  # a step track holds its last key through the gap
    np.testing.assert_allclose(animation.sample_translations(t)[:, 0, 0], (1 - u) * 4.0)
    np.testing.assert_allclose(animation.sample(t + 4.0 * 3), at, atol=1e-12)


# ------------------------------------------------------------------ editing
def test_a_new_key_goes_into_every_track_and_removing_a_lone_key_is_refused():
    animation = _two_timings()
    animation.add_key_rotations(2.5, [_turn(1.0), _turn(1.0)], translations=[[1.0, 1.0, 1.0]])
    for name in ("a", "b"):
        assert 2.5 in animation.rotation_track(name).times
    np.testing.assert_allclose(animation.sample_translations(2.5, loop=False), [[1.0, 1.0, 1.0]])
    with pytest.raises(ValueError, match="a key already exists at 2.5 s"):
        animation.add_key_rotations(2.5, [_turn(0.0), _turn(0.0)], translations=[[0.0, 0.0, 0.0]])
    animation.remove_key(2.5)
    np.testing.assert_array_equal(animation.times, [0.0, 0.5, 1.0, 2.0, 3.0])
    lone = SkeletonAnimation.from_tracks(
        ["a", "b"], {"a": Track([0.0, 1.0], [_turn(0), _turn(1)]), "b": Track([1.0], [_turn(0)])}
    )
    with pytest.raises(ValueError, match="1.0 s is the only key of the rotation track of 'b'"):
        lone.remove_key(1.0)


def test_cubic_tracks_take_no_keys_without_tangents():
    cubic = Track([0.0, 1.0], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], "cubic", np.zeros((2, 3)), np.zeros((2, 3)))
    animation = SkeletonAnimation.from_tracks(["a"], {"a": Track([0.0], [_turn(0)])}, {"a": cubic})
    with pytest.raises(ValueError, match="the translation track of 'a' is cubic"):
        animation.add_key_rotations(0.5, [_turn(0)], translations=[[0.0, 0.0, 0.0]])


# ------------------------------------------------------------------ errors
@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        (([], np.zeros((0, 3))), "times: a track needs at least one key"),
        (([0.0, 0.0], np.zeros((2, 3))), "times: duplicate key times 0.0 and 0.0"),
        (([-1.0], np.zeros((1, 3))), "times: key times must not be negative"),
        (([0.0], np.zeros((1, 5))), r"values: expected shape \(1, 4\) for rotations or \(1, 3\)"),
        (([0.0], np.zeros((1, 4))), "values: the quaternion of key 0 is zero"),
        (([0.0], np.zeros((1, 3)), "cubic"), "in_tangents: a 'cubic' track needs in_tangents and out_tangents"),
        (([0.0], np.zeros((1, 3)), "linear", np.zeros((1, 3))), "in_tangents: only a 'cubic' track has tangents"),
        (([0.0], np.zeros((1, 3)), "spline"), "interpolation: expected one of 'slerp'"),
        (([0.0], np.zeros((1, 3)), "cubic", np.zeros((1, 3)), np.zeros((2, 3))), r"out_tangents: expected shape"),
    ],
)
def test_bad_tracks_name_the_argument(arguments, message):
    with pytest.raises(ValueError, match=message):
        Track(*arguments)


def test_bad_sampling_arguments_name_the_argument():
    track = Track([0.0, 1.0], [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="interpolation: expected one of 'slerp', 'nlerp', 'linear', 'step', 'cubic'"):
        track.sample(0.5, interpolation="bogus")
    with pytest.raises(ValueError, match="interpolation: 'cubic' needs a track with tangents"):
        track.sample(0.5, interpolation="cubic")
    with pytest.raises(ValueError, match="time: contains NaN"):
        track.sample([0.0, np.nan])


def test_bad_track_sets_name_the_bone():
    with pytest.raises(ValueError, match=r"rotations: expected one track per bone; missing \['b'\]"):
        SkeletonAnimation.from_tracks(["a", "b"], {"a": Track([0.0], [_turn(0)])})
    with pytest.raises(ValueError, match=r"translations\['a'\]: expected a translation track, got a rotation"):
        SkeletonAnimation.from_tracks(["a"], {"a": Track([0.0], [_turn(0)])}, {"a": Track([0.0], [_turn(0)])})
    with pytest.raises(TypeError, match=r"rotations\['a'\]: expected Track"):
        SkeletonAnimation.from_tracks(["a"], {"a": [1.0, 0.0, 0.0, 0.0]})
    with pytest.raises(ValueError, match="name: 'c' has no rotation track"):
        _two_timings().rotation_track("c")


# ------------------------------------------------------------------ files
OLD_VERSION_1 = """{
  "format": "skinlab-animation",
  "version": 1,
  "bones": ["hips", "knee"],
  "loop_gap": 0.5,
  "keys": [
    {
      "time": 0.0,
      "rotations": {
        "hips": [1.0, 0.0, 0.0, 0.0],
        "knee": [1.0, 0.0, 0.0, 0.0]
      }
    },
    {
      "time": 1.0,
      "rotations": {
        "hips": [1.0, 0.0, 0.0, 0.0],
        "knee": [0.9689124217106447, 0.0, 0.0, 0.24740395925452294]
      }
    }
  ]
}
"""

OLD_VERSION_2 = """{"format": "skinlab-animation", "version": 2, "bones": ["hips", "spine"], "loop_gap": 0.0,
 "translated": ["hips"], "frame_time": 0.5, "interpolation": "step",
 "keys": [{"time": 0.0, "rotations": {"hips": [1, 0, 0, 0], "spine": [1, 0, 0, 0]},
           "translations": {"hips": [0, 1, 0]}},
          {"time": 0.5, "rotations": {"hips": [0, 0, 1, 0], "spine": [1, 0, 0, 0]},
           "translations": {"hips": [2, 1, 0]}}]}
"""


def test_files_of_versions_1_and_2_still_load(tmp_path):
    (tmp_path / "v1.json").write_text(OLD_VERSION_1)
    (tmp_path / "v2.json").write_text(OLD_VERSION_2)
    first = load_animation(tmp_path / "v1.json")
    assert first.keyed_together and (first.n_keys, first.loop_gap) == (2, 0.5)
    np.testing.assert_allclose(first.sample(0.5)[1], _turn(0.25), atol=1e-15)  # halfway to the 0.5 rad key
    assert json.loads(animation_to_json(first))["version"] == 1  # and written back as version 1
    second = load_animation(tmp_path / "v2.json")
    assert (second.translated, second.frame_time, second.interpolation) == (("hips",), 0.5, "step")
    np.testing.assert_array_equal(second.sample_translations(0.49, loop=False), [[0.0, 1.0, 0.0]])
    np.testing.assert_array_equal(second.sample(0.5, loop=False)[0], [0.0, 0.0, 1.0, 0.0])
    assert json.loads(animation_to_json(second))["version"] == 2


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d["tracks"].pop(0), r"no rotation tracks for the bones \['a'\]"),
        (lambda d: d["tracks"][0].update(path="scale"), r"tracks\[0\] 'path' must be 'rotation' or 'translation'"),
        (lambda d: d["tracks"][1].update(times=[0.5, "2"]), r"tracks\[1\] \(rotation of 'b'\): 'times' must be"),
        (lambda d: d["tracks"][1].update(times=[2.0, 0.5]), r"tracks\[1\] \(rotation of 'b'\): times: unsorted"),
        (lambda d: d["tracks"][2].update(bone="b"), r"tracks\[2\] \(translation of 'b'\): not one of the translated"),
        (lambda d: d["tracks"][0].update(values=[[1, 0, 0], [1, 0, 0]]), r"'values' must be a list of lists of 4"),
        (lambda d: d.update(keys=[]), "version 3 files have 'tracks', not 'keys'"),
        (lambda d: d.update(version=2), r"missing fields \['keys'\]"),
    ],
)
def test_bad_version_3_files_name_the_track(edit, message):
    data = animation_to_dict(_two_timings())
    assert data["version"] == 3
    edit(data)
    with pytest.raises(ValueError, match=message):
        animation_from_dict(data)


def test_version_3_names_the_line_of_the_bad_track(tmp_path):
    text = animation_to_json(_two_timings()).replace("[0.5, 2.0]", "[0.5, 0.5]")  # bone b's key times
    path = tmp_path / "bad.json"
    path.write_text(text)
    line = next(k for k, row in enumerate(text.splitlines(), 1) if '"bone": "b"' in row)
    with pytest.raises(ValueError, match=rf"bad.json, line {line}: tracks\[1\] \(rotation of 'b'\): times: duplicate"):
        load_animation(path)


def test_a_track_copies_its_arrays_in_and_they_are_read_only():
    times, values = np.array([0.0, 1.0]), np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]])
    track = Track(times, values, "linear")
    times[1], values[1, 0] = 5.0, 9.0  # the caller's arrays stay theirs
    np.testing.assert_array_equal(track.times, [0.0, 1.0])
    np.testing.assert_array_equal(track.values[1], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="read-only"):
        track.values[0, 0] = 1.0


def test_the_documented_version_3_track_reads_as_a_track():
    doc = (Path(__file__).parents[2] / "docs" / "file_formats.md").read_text(encoding="utf-8")
    entry = json.loads(re.search(r"Version 3 .*?```json\n(.*?)```", doc, re.S).group(1))
    stepped = Track([0.0], [[1.0, 0.0, 0.0, 0.0]], "step")  # a track's own interpolation: version 3
    data = animation_to_dict(SkeletonAnimation.from_tracks([entry["bone"]], {entry["bone"]: stepped}))
    data["tracks"] = [entry]
    track = animation_from_dict(data).rotation_track(entry["bone"])
    assert (track.interpolation, track.n_keys) == ("cubic", 2)
    np.testing.assert_allclose(track.sample(0.5), Q.normalize(entry["values"][1]))


def test_validate_false_keeps_the_arrays_and_samples_as_the_checked_track():
    rng = np.random.default_rng(11)
    times = np.cumsum(rng.uniform(0.1, 1.0, size=6))
    values = Q.normalize(rng.normal(size=(6, 4)))
    checked = Track(times, values, "slerp")
    trusted = Track(times, values, "slerp", validate=False)
    assert trusted.times is times and trusted.values is values
    assert not times.flags.writeable and not values.flags.writeable
    t = rng.uniform(-1.0, times[-1] + 1.0, size=20)
    np.testing.assert_allclose(trusted.sample(t), checked.sample(t))


def test_from_tracks_without_validation_is_the_checked_animation():
    rng = np.random.default_rng(12)
    names = ("root", "arm")
    rotations = {n: Track(np.cumsum(rng.uniform(0.1, 1, 4)), Q.normalize(rng.normal(size=(4, 4)))) for n in names}
    translations = {"arm": Track([0.0, 1.0], rng.normal(size=(2, 3)), "linear")}
    checked = SkeletonAnimation.from_tracks(names, rotations, translations, interpolation="nlerp")
    trusted = SkeletonAnimation.from_tracks(names, rotations, translations, interpolation="nlerp", validate=False)
    assert trusted.names == checked.names and trusted.translated == ("arm",)
    assert trusted.rotation_track("arm") is rotations["arm"]
    for t in (0.0, 0.4, 1.7, 9.0):
        np.testing.assert_allclose(trusted.sample(t), checked.sample(t))
        np.testing.assert_allclose(trusted.sample_translations(t), checked.sample_translations(t))
