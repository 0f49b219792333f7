"""glTF animations keep every channel's own timing, checked against the specification's sampler.

The Fox gets an animation whose channels each have their own key times: a STEP rotation on one
joint, a LINEAR one on another and a CUBICSPLINE one on a third, and translations with the
interpolations the other way round. skinlab's tracks are sampled at many times (before, between
and after the keys) against ``gltf_reference.sample_keys``, the specification's formulas.
"""

import json

import gltf_reference as reference
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_gltf import _add_accessor, _add_buffer, _document, _write
from test_gltf_export import validate

import skinlab
from skinlab.core.tracks import Track
from skinlab.formats.gltf import load_gltf, save_gltf
from skinlab.formats.skinlab_json import load_animation, save_skinlab_json

CHANNELS = [  # (joint name, path, interpolation, number of keys, first and last key time)
    ("b_Spine01_02", "rotation", "STEP", 5, 0.2, 1.2),
    ("b_RightForeArm_07", "rotation", "LINEAR", 7, 0.0, 2.0),
    ("b_LeftUpperArm_09", "rotation", "CUBICSPLINE", 4, 0.5, 1.7),
    ("b_Spine01_02", "translation", "CUBICSPLINE", 5, 0.1, 1.9),
    ("b_RightForeArm_07", "translation", "STEP", 4, 0.3, 0.9),
    ("b_LeftUpperArm_09", "translation", "LINEAR", 3, 0.05, 1.4),
]
TIMES = np.concatenate([np.linspace(-0.5, 2.5, 241), [0.2, 0.5, 1.2, 1.7, 2.0]])


def _channels(doc, seed=11):
    """(joint, node, path, mode, key times, file values) for CHANNELS; values as a file stores
    them (x, y, z, w rotations; CUBICSPLINE as in-tangent, value, out-tangent)."""
    rng = np.random.default_rng(seed)
    nodes = {node.get("name"): n for n, node in enumerate(doc["nodes"])}
    made = []
    for joint, path, mode, n_keys, first, last in CHANNELS:
        times = np.sort(np.concatenate([[first, last], rng.uniform(first, last, n_keys - 2)]))
        if path == "rotation":
            points = rng.normal(size=(n_keys, 4))
            points /= np.linalg.norm(points, axis=1, keepdims=True)
        else:
            points = np.array(doc["nodes"][nodes[joint]]["translation"]) + rng.normal(scale=2.0, size=(n_keys, 3))
        if mode == "CUBICSPLINE":
            tangents = rng.normal(scale=0.8, size=(2, *points.shape))
            values = np.stack([tangents[0], points, tangents[1]], axis=1).reshape(-1, points.shape[1])
        else:
            values = points
        made.append((joint, nodes[joint], path, mode, times.astype(np.float32), values.astype(np.float32)))
    return made


@pytest.fixture(scope="module")
def timed(tmp_path_factory):
    """(path, channels, rig) of the Fox with only the generated animation."""
    doc = _document("Fox.gltf")
    channels = _channels(doc)
    samplers, targets = [], []
    for c, (_, node, path, mode, times, values) in enumerate(channels):
        time_accessor = _add_accessor(doc, times, 5126, "SCALAR", min=[float(times[0])], max=[float(times[-1])])
        output = _add_accessor(doc, values, 5126, f"VEC{values.shape[1]}")
        samplers.append({"input": time_accessor, "output": output, "interpolation": mode})
        targets.append({"sampler": c, "target": {"node": node, "path": path}})
    doc["animations"] = [{"name": "timings", "samplers": samplers, "channels": targets}]
    path = _write(tmp_path_factory.mktemp("timed"), doc, "timed.gltf")
    return path, channels, load_gltf(path)


def _expected(channel, times):
    """The specification's value of ``channel`` at ``times``, rotations w-first."""
    _, _, path, mode, key_times, values = channel
    out = np.array([reference.sample_keys(key_times.astype(float), values.astype(float), mode, path, t) for t in times])
    return np.roll(out, 1, axis=1) if path == "rotation" else out


def _assert_same_rotations(actual, expected, atol):
    """q and -q are one rotation (save_gltf writes neighbouring LINEAR keys in one hemisphere)."""
    signs = np.where(np.sum(actual * expected, axis=-1, keepdims=True) < 0, -1.0, 1.0)
    np.testing.assert_allclose(signs * actual, expected, atol=atol)


def _sampled(animation, channel, times, loop=False):
    name, _, path = channel[:3]
    if path == "rotation":
        return animation.sample(times, loop=loop)[:, animation.names.index(name)]
    return animation.sample_translations(times, loop=loop)[:, animation.translated.index(name)]


def test_every_channel_keeps_its_times_values_and_interpolation(timed):
    _, channels, rig = timed
    animation = rig.animations["timings"]
    assert not animation.keyed_together
    for name, _, path, mode, key_times, _ in channels:
        track = animation.rotation_track(name) if path == "rotation" else animation.translation_track(name)
        np.testing.assert_array_equal(track.times, key_times.astype(float))
        wanted = {"STEP": "step", "CUBICSPLINE": "cubic"}.get(mode, "slerp" if path == "rotation" else "linear")
        assert track.interpolation == wanted
    assert animation.translated == ("b_Spine01_02", "b_RightForeArm_07", "b_LeftUpperArm_09")
    assert animation.rotation_track("b_Head_05").n_keys == 1  # not animated: its rest rotation
    np.testing.assert_allclose(animation.times[[0, -1]], [0.0, 2.0])


def test_every_channel_samples_as_the_specification_says_and_clamps(timed):
    _, channels, rig = timed
    animation = rig.animations["timings"]
    for channel in channels:
        name, node, path, _, key_times, _ = channel
        if path == "translation":  # no scale or fold above these joints: the file's numbers
            np.testing.assert_allclose(
                rig.skeleton.translation(name), _document("Fox.gltf")["nodes"][node]["translation"]
            )
        np.testing.assert_allclose(_sampled(animation, channel, TIMES), _expected(channel, TIMES), atol=1e-6)
        first, last = float(key_times[0]), float(key_times[-1])
        ends = _sampled(animation, channel, np.array([first - 5.0, first, last, last + 5.0]))
        np.testing.assert_array_equal(ends[0], ends[1])
        np.testing.assert_array_equal(ends[2], ends[3])


def test_the_skinned_fox_moves_as_the_specification_says(timed):
    path, _, rig = timed
    size = np.ptp(rig.mesh.positions, axis=0).max()
    for t in (-1.0, 0.15, 0.37, 0.61, 0.95, 1.33, 1.8, 3.0):
        skeleton = rig.skeleton.copy()
        rig.animations["timings"].apply(skeleton, t, loop=False)
        positions = skinlab.skin(rig.binding, skeleton.forward_kinematics())[0]
        np.testing.assert_allclose(positions, reference.skinned_positions(path, animation=0, t=t), atol=1e-6 * size)


def test_looping_repeats_the_cycle_and_clamping_does_not(timed):
    _, channels, rig = timed
    animation = rig.animations["timings"]
    period = animation.duration
    assert period == pytest.approx(2.0)
    inside = np.linspace(0.0, 1.99, 50)
    np.testing.assert_allclose(animation.sample(inside + 3 * period), animation.sample(inside, loop=False), atol=1e-12)
    np.testing.assert_allclose(
        animation.sample_translations(inside - period), animation.sample_translations(inside, loop=False), atol=1e-12
    )
    late = animation.sample(inside + period, loop=False)
    np.testing.assert_array_equal(late, np.broadcast_to(late[0], late.shape))


def test_save_gltf_writes_each_channel_back_with_its_own_times(tmp_path, timed):
    _, channels, rig = timed
    animation = rig.animations["timings"]
    path = save_gltf(tmp_path / "again.glb", rig.mesh, rig.skeleton, rig.binding, {"timings": animation})
    issues = validate(path)
    assert (issues["numErrors"], issues["numWarnings"], issues["messages"]) == (0, 0, [])
    doc, buffers = reference.read(path)
    written = doc["animations"][0]
    modes = {
        (doc["nodes"][c["target"]["node"]]["name"], c["target"]["path"]): written["samplers"][c["sampler"]]
        for c in written["channels"]
    }
    for name, _, kind, mode, key_times, _ in channels:
        assert modes[(name, kind)]["interpolation"] == mode
        np.testing.assert_array_equal(reference.accessor(doc, buffers, modes[(name, kind)]["input"])[:, 0], key_times)
    again = load_gltf(path).animations["timings"]
    np.testing.assert_array_equal(again.times, animation.times)
    _assert_same_rotations(again.sample(TIMES, loop=False), animation.sample(TIMES, loop=False), atol=1e-6)
    np.testing.assert_allclose(
        again.sample_translations(TIMES, loop=False), animation.sample_translations(TIMES, loop=False), atol=1e-5
    )


def test_a_loop_gap_is_written_as_keys_that_close_every_track(tmp_path, timed):
    _, _, rig = timed
    animation = rig.animations["timings"]
    looping = skinlab.SkeletonAnimation.from_tracks(
        animation.names,
        {name: animation.rotation_track(name) for name in animation.names},
        {name: animation.translation_track(name) for name in animation.translated},
        loop_gap=0.4,
    )
    path = save_gltf(tmp_path / "loop.gltf", rig.mesh, rig.skeleton, rig.binding, {"loop": looping})
    issues = validate(path)
    assert (issues["numErrors"], issues["numWarnings"], issues["messages"]) == (0, 0, [])
    written = load_gltf(path).animations["loop"]
    cycle = np.linspace(0.0, 2.39, 97)  # 2.4 itself wraps to 0, but is a float32 hair before the closing key
    _assert_same_rotations(written.sample(cycle, loop=False), looping.sample(cycle), atol=1e-6)
    np.testing.assert_allclose(
        written.sample_translations(cycle, loop=False), looping.sample_translations(cycle), atol=1e-5
    )


def test_json_round_trip_keeps_every_track(tmp_path, timed):
    _, _, rig = timed
    animation = rig.animations["timings"]
    path = save_skinlab_json(tmp_path / "timings.json", animation)
    assert json.loads(path.read_text())["version"] == 3
    loaded = load_animation(path)
    for kind, names in (("rotation", animation.names), ("translation", animation.translated)):
        for name in names:
            mine, theirs = (getattr(a, f"{kind}_track")(name) for a in (animation, loaded))
            assert theirs.interpolation == mine.interpolation
            np.testing.assert_array_equal(theirs.times, mine.times)
            for field in ("values", "in_tangents", "out_tangents"):  # unit quaternions normalized again
                if getattr(mine, field) is None:
                    assert getattr(theirs, field) is None
                else:
                    np.testing.assert_allclose(getattr(theirs, field), getattr(mine, field), rtol=0, atol=1e-15)
    np.testing.assert_allclose(loaded.sample(TIMES), animation.sample(TIMES), rtol=0, atol=1e-14)


def test_a_cubic_track_alone_matches_the_hermite_formula_written_as_a_matrix():
    rng = np.random.default_rng(3)
    times = np.array([0.0, 0.4, 1.5])
    values, a, b = rng.normal(size=(3, 3, 3))
    track = Track(times, values, "cubic", a, b)
    t = np.linspace(0.4, 1.5, 23)
    u = (t - 0.4) / 1.1
    hermite = np.array([[2, -2, 1, 1], [-3, 3, -2, -1], [0, 0, 1, 0], [1, 0, 0, 0]])  # rows: u^3, u^2, u, 1
    geometry = np.stack([values[1], values[2], 1.1 * b[1], 1.1 * a[2]])
    expected = np.stack([u**3, u**2, u, np.ones_like(u)], axis=1) @ hermite @ geometry
    np.testing.assert_allclose(track.sample(t), expected, atol=1e-12)


def test_key_times_closer_than_the_tolerance_name_their_sampler(tmp_path):
    doc = _document("Fox.gltf")
    sampler = doc["animations"][1]["samplers"][2]
    count = doc["accessors"][sampler["input"]]["count"]
    times = np.linspace(0.0, 1.0, count)
    times[1] = 1e-10  # increasing, as the glTF specification wants, but the same key for skinlab
    sampler["input"] = _add_accessor(doc, times, 5126, "SCALAR", min=[0.0], max=[1.0])
    where = r"animations\[1\]\.samplers\[2\]\.input"
    with pytest.raises(ValueError, match=where + r": .* keys 0 and 1 are 0\.0 and 1\.0+\d*e-10"):
        load_gltf(_write(tmp_path, doc))


@settings(max_examples=80, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_keys=st.integers(1, 6),
    mode=st.sampled_from(["STEP", "LINEAR", "CUBICSPLINE"]),
    path=st.sampled_from(["rotation", "translation"]),
)
def test_any_channel_samples_as_the_specification_says(seed, n_keys, mode, path):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.05, 1.0, n_keys))
    width = 4 if path == "rotation" else 3
    points = rng.normal(size=(n_keys, width))  # x, y, z, w for rotations, as in a file
    if path == "rotation" and mode != "CUBICSPLINE":
        points /= np.linalg.norm(points, axis=1, keepdims=True)
    a, b = rng.normal(size=(2, n_keys, width))
    stored = np.stack([a, points, b], axis=1).reshape(-1, width) if mode == "CUBICSPLINE" else points

    def ours(x):
        return x[:, [3, 0, 1, 2]] if path == "rotation" else x

    method = {"STEP": "step", "CUBICSPLINE": "cubic"}.get(mode, "slerp" if path == "rotation" else "linear")
    tangents = (ours(a), ours(b)) if mode == "CUBICSPLINE" else (None, None)
    track = Track(times, ours(points), method, *tangents)
    t = rng.uniform(times[0] - 1.0, times[-1] + 1.0, 30)
    expected = ours(np.array([reference.sample_keys(times, stored, mode, path, x) for x in t]))
    if path == "rotation":  # slerp may end a segment at -q of its key: the same rotation
        _assert_same_rotations(track.sample(t), expected, atol=1e-9)
    else:
        np.testing.assert_allclose(track.sample(t), expected, atol=1e-9)


@pytest.mark.parametrize(("animation", "channel", "key"), [(0, 0, 0), (1, 5, 3), (2, -1, -1)])
def test_a_zero_rotation_key_names_its_sampler_and_key(tmp_path, animation, channel, key):
    """Among the 20 rotation channels of a Fox animation, normalized together: a key of the first,
    of one inside and the last key of the last are found where they are."""
    doc = _document("Fox.gltf")
    channels = doc["animations"][animation]["channels"]
    sampler = [c["sampler"] for c in channels if c["target"]["path"] == "rotation"][channel]
    place = doc["animations"][animation]["samplers"][sampler]
    values = np.zeros((doc["accessors"][place["output"]]["count"], 4))
    values[:, 3] = 1.0
    values[key] = 0.0
    place["output"] = _add_accessor(doc, values, 5126, "VEC4")
    number = key % len(values)
    where = rf"animations\[{animation}\]\.samplers\[{sampler}\]\.output: rotation key {number} is the zero quaternion"
    with pytest.raises(ValueError, match=where):
        load_gltf(_write(tmp_path, doc))


def _rotation_output(doc, keys, layout):
    """An accessor of rotation ``keys`` (k, 4), x, y, z, w, stored as ``layout`` says, and what
    the file then holds (float32-rounded or int16-quantized, as the specification decodes it)."""
    if layout == "normalized":  # KHR_mesh_quantization's signed shorts, c / 32767 per component
        shorts = np.round(keys * 32767).astype("<i2")
        view = _add_buffer(doc, shorts.tobytes())
        accessor = {"bufferView": view, "componentType": 5122, "normalized": True}
        stored = np.maximum(shorts / 32767.0, -1.0)
    else:
        stored = keys.astype("<f4")
        rows = np.full((len(keys), 8), np.nan, "<f4")  # the unread half of a 32-byte stride: NaN
        rows[:, :4] = stored
        data = {
            "packed": stored.tobytes() + np.full(4, np.nan, "<f4").tobytes(),  # a NaN key after the last read
            "strided": rows.tobytes(),
            "unaligned": np.zeros(2, "<f4").tobytes() + stored.tobytes(),
        }[layout]
        view = _add_buffer(doc, data, stride=32 if layout == "strided" else None)
        accessor = {"bufferView": view, "componentType": 5126, "byteOffset": 8 if layout == "unaligned" else 0}
    doc["accessors"].append({**accessor, "count": len(keys), "type": "VEC4"})
    return len(doc["accessors"]) - 1, stored.astype(np.float64)


@pytest.mark.parametrize("layout", ["packed", "strided", "unaligned", "normalized"])
def test_rotation_keys_in_any_layout_are_the_files_keys_w_first_and_unit(tmp_path, layout):
    """The reader normalizes the keys of a packed view once for all its accessors, any other
    layout accessor by accessor: either way each key is the stored one, w-first, over its length."""
    doc = _document("Fox.gltf")
    animation, rng, expected = doc["animations"][0], np.random.default_rng(5), {}
    for channel in animation["channels"]:
        if channel["target"]["path"] == "rotation":
            sampler = animation["samplers"][channel["sampler"]]
            keys = rng.uniform(-1.0, 1.0, size=(doc["accessors"][sampler["output"]]["count"], 4))
            sampler["output"], stored = _rotation_output(doc, keys, layout)
            name = doc["nodes"][channel["target"]["node"]]["name"]
            expected[name] = stored[:, [3, 0, 1, 2]] / np.linalg.norm(stored, axis=1, keepdims=True)
    read = load_gltf(_write(tmp_path, doc)).animations[animation["name"]]
    for name, keys in expected.items():
        np.testing.assert_allclose(read.rotation_track(name).values, keys, rtol=0, atol=1e-15)


def test_a_nan_rotation_key_names_its_accessor_and_element(tmp_path):
    doc = _document("Fox.gltf")
    sampler = doc["animations"][2]["samplers"][4]
    values = np.tile([0.0, 0.0, 0.0, 1.0], (doc["accessors"][sampler["output"]]["count"], 1))
    values[7, 2] = np.nan
    sampler["output"] = _add_accessor(doc, values, 5126, "VEC4")
    with pytest.raises(ValueError, match=rf"accessors\[{sampler['output']}\]: element 7 is NaN or infinite"):
        load_gltf(_write(tmp_path, doc))
