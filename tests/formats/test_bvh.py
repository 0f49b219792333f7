"""BVH motion capture reading and writing (skinlab.formats.bvh)."""

import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import skinlab
from skinlab.formats.bvh import euler_to_quaternion, load_bvh, quaternion_to_euler, save_bvh
from strategies import random_unit_quaternions

DATA = Path(skinlab.__file__).parent / "models" / "data"
CMU = DATA / "cmu_01_02_first16.bvh"
WALK = DATA / "cmu_35_01_walk.bvh"
EXAMPLE = DATA / "example.bvh"
ORDERS = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]


def _axis_matrix(axis, degrees):
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return {
        "X": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
        "Y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
        "Z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]),
    }[axis]


def _reference_positions(text):
    """World joint positions per frame, by 4x4 matrices straight from the BVH text."""
    words = text.split()
    joints, stack, k = [], [], 0
    while words[k] != "MOTION":
        if words[k] in ("ROOT", "JOINT"):
            joints.append({"name": words[k + 1], "parent": stack[-1] if stack else -1})
            k += 2
        elif words[k] == "End":
            joints.append({"name": None, "parent": stack[-1]})
            k += 2
        elif words[k] == "{":
            stack.append(len(joints) - 1)
            k += 1
        elif words[k] == "}":
            stack.pop()
            k += 1
        elif words[k] == "OFFSET":
            joints[-1]["offset"] = np.array([float(x) for x in words[k + 1 : k + 4]])
            k += 4
        elif words[k] == "CHANNELS":
            n = int(words[k + 1])
            joints[-1]["channels"] = words[k + 2 : k + 2 + n]
            k += 2 + n
        else:
            k += 1
    frames = int(words[k + 2])
    values = np.array(words[k + 6 :], dtype=float).reshape(frames, -1)
    out = []
    for row in values:
        column, world, positions = 0, [], {}
        for joint in joints:
            local = np.eye(4)
            local[:3, 3] = joint["offset"]
            for channel in joint.get("channels", []):
                if channel.endswith("position"):
                    local[" XYZ".index(channel[0]) - 1, 3] = row[column]
                column += 1
            column -= len(joint.get("channels", []))
            rotation = np.eye(3)
            for channel in joint.get("channels", []):
                if channel.endswith("rotation"):
                    rotation = rotation @ _axis_matrix(channel[0], row[column])
                column += 1
            local[:3, :3] = rotation
            world.append(local if joint["parent"] < 0 else world[joint["parent"]] @ local)
            if joint["name"] is not None:
                positions[joint["name"]] = world[-1][:3, 3]
        out.append(positions)
    return out


@pytest.mark.parametrize("path", [CMU, WALK, EXAMPLE], ids=lambda p: p.name)
def test_joint_positions_match_4x4_matrices_built_from_the_text(path):
    rig = load_bvh(path)
    skeleton, animation = rig.skeleton, rig.animation
    expected = _reference_positions(path.read_text())
    assert animation.n_keys == len(expected)
    for k, positions in enumerate(expected):
        animation.apply(skeleton, animation.times[k], loop=False)
        heads = skeleton.forward_kinematics().heads
        for name, position in positions.items():
            np.testing.assert_allclose(heads[skeleton.index(name)], position, atol=1e-9)


def test_the_cmu_clip_has_its_header_timing_root_motion_and_zero_length_joints():
    rig = load_bvh(CMU)
    skeleton, animation = rig.skeleton, rig.animation
    assert skeleton.n_bones == 31 and skeleton.names[:3] == ("Hips", "LHipJoint", "LeftUpLeg")
    assert animation.frame_time == 0.0083333 and animation.loop_gap == 0.0083333
    np.testing.assert_allclose(animation.times[-1], 15 * 0.0083333)
    assert animation.translated == ("Hips",)
    pose = skeleton.forward_kinematics()
    assert pose.lengths[skeleton.index("Hips")] == 0.0  # its three children sit at its origin
    np.testing.assert_allclose(pose.heads[skeleton.index("LHipJoint")], pose.heads[skeleton.index("Hips")])
    toe = skeleton.index("LeftToeBase")  # a leaf: its tail is the End Site
    np.testing.assert_allclose(pose.lengths[toe], 1.18966, rtol=1e-12)


def test_scale_multiplies_offsets_lengths_and_root_motion():
    rig = load_bvh(CMU)
    skeleton, animation = rig.skeleton, rig.animation
    rig = load_bvh(CMU, scale=0.01)
    small, small_animation = rig.skeleton, rig.animation
    np.testing.assert_allclose(small.lengths, skeleton.lengths * 0.01)
    np.testing.assert_allclose(small_animation.translations, animation.translations * 0.01)
    np.testing.assert_array_equal(small_animation.rotations, animation.rotations)


def test_crlf_trailing_spaces_and_short_frame_times_read_alike(tmp_path):
    text = EXAMPLE.read_text().replace("\r\n", "\n")
    messy = tmp_path / "messy.bvh"
    messy.write_bytes("".join(line + "  \r\n" for line in text.split("\n")).replace("0.033333", ".033333").encode())
    rig = load_bvh(EXAMPLE)
    a, anim_a = rig.skeleton, rig.animation
    rig = load_bvh(messy)
    b, anim_b = rig.skeleton, rig.animation
    assert a.names == b.names
    np.testing.assert_array_equal(anim_a.rotations, anim_b.rotations)


@pytest.mark.parametrize("path", [CMU, EXAMPLE], ids=lambda p: p.name)
def test_save_and_load_again_gives_the_same_motion(tmp_path, path):
    rig = load_bvh(path)
    skeleton, animation = rig.skeleton, rig.animation
    rig = load_bvh(save_bvh(tmp_path / "again.bvh", skeleton, animation, order="ZXY"))
    again, again_animation = rig.skeleton, rig.animation
    assert again.names == skeleton.names and again_animation.translated == animation.translated
    assert again_animation.frame_time == animation.frame_time
    for t in animation.times:
        animation.apply(skeleton, t, loop=False)
        again_animation.apply(again, t, loop=False)
        first, second = skeleton.forward_kinematics(), again.forward_kinematics()
        np.testing.assert_allclose(second.heads, first.heads, atol=1e-6)
        np.testing.assert_allclose(second.tails, first.tails, atol=1e-6)


def test_a_thesis_skeleton_and_its_walk_survive_a_bvh_file(tmp_path):
    _, skeleton = skinlab.models.humanoid(target_vertices=2000)
    walk = skinlab.walk_cycle(skeleton)
    rig = load_bvh(save_bvh(tmp_path / "walk.bvh", skeleton, walk))
    loaded, motion = rig.skeleton, rig.animation
    assert set(loaded.names) == set(skeleton.names)
    order = [loaded.index(n) for n in skeleton.names]
    for t in walk.times:
        walk.apply(skeleton, t, loop=False)
        motion.apply(loaded, t, loop=False)
        expected, got = skeleton.forward_kinematics(), loaded.forward_kinematics()
        np.testing.assert_allclose(got.heads[order], expected.heads, atol=1e-7)
        np.testing.assert_allclose(got.tails[order], expected.tails, atol=1e-7)


@pytest.mark.parametrize("order", ORDERS)
def test_euler_angles_compose_as_axis_matrices_and_invert(order):
    rng = np.random.default_rng(3)
    angles = rng.uniform(-170, 170, size=(50, 3))
    angles[:, 1] = rng.uniform(-89, 89, size=50)
    q = euler_to_quaternion(np.radians(angles), order)
    for a, quaternion in zip(angles, q):
        matrix = _axis_matrix(order[0], a[0]) @ _axis_matrix(order[1], a[1]) @ _axis_matrix(order[2], a[2])
        np.testing.assert_allclose(skinlab.quaternion.to_matrix(quaternion), matrix, atol=1e-12)
    np.testing.assert_allclose(np.degrees(quaternion_to_euler(q, order)), angles, atol=1e-9)
    random = random_unit_quaternions(rng, 50)
    back = euler_to_quaternion(quaternion_to_euler(random, order), order)
    np.testing.assert_allclose(np.abs(np.sum(back * random, axis=1)), 1.0, atol=1e-12)
    locked = euler_to_quaternion(np.radians([30.0, 90.0, 40.0]), order)
    back = euler_to_quaternion(quaternion_to_euler(locked, order), order)
    np.testing.assert_allclose(abs(back @ locked), 1.0, atol=1e-12)


def _replace_line(number, new):
    def edit(text):
        lines = text.split("\n")
        lines[number - 1] = new
        return "\n".join(lines)

    return edit


@pytest.mark.parametrize(
    ("edit", "line", "message"),
    [
        (lambda t: t.replace("\t{\n\t\tOFFSET\t 0.00\t 5.21", "\t\tOFFSET\t 0.00\t 5.21", 1), 9, "expected '{'"),
        (_replace_line(11, "\t\tCHANNELS 3 Zrotation Xrotation Wrotation"), 11, "unknown channel 'Wrotation'"),
        (
            _replace_line(6, "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation"),
            8,
            "unknown channel 'JOINT' of joint 'Hips'",
        ),
        (_replace_line(5, "\tOFFSET\t0.00\tzero\t0.00"), 5, "OFFSET of 'Hips' y must be a number"),
        (_replace_line(8, "\tJOINT Hips"), 8, "duplicate joint name 'Hips'"),
        (_replace_line(8, "\tBONE Chest"), 8, "expected JOINT, End Site or '}'"),
        (_replace_line(121, "Frames: 3"), 124, "'Frames: 3' but the file has 2 frames"),
        (_replace_line(121, "Frames: two"), 121, "'Frames:' needs a whole number"),
        (_replace_line(122, "Frame Time: 0"), 122, "'Frame Time:' must be positive"),
    ],
)
def test_bad_files_name_the_line(tmp_path, edit, line, message):
    text = EXAMPLE.read_text().replace("\r\n", "\n")
    path = tmp_path / "bad.bvh"
    path.write_text(edit(text))
    with pytest.raises(ValueError, match=rf"bad\.bvh, line {line}: .*{re.escape(message)}"):
        load_bvh(path)


def test_a_frame_with_too_few_numbers_names_its_line(tmp_path):
    lines = EXAMPLE.read_text().replace("\r\n", "\n").rstrip("\n").split("\n")
    lines[-1] = " ".join(lines[-1].split()[:-1])
    path = tmp_path / "short.bvh"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(
        ValueError, match=rf"short\.bvh, line {len(lines)}: a frame with too few numbers \(56, expected 57\)"
    ):
        load_bvh(path)


def _long_example(frames):
    """The example's hierarchy with ``frames`` seeded random frames: the lines, the first frame's
    line number and the frames' numbers as written."""
    text = EXAMPLE.read_text().replace("\r\n", "\n")
    head = text[: text.index("MOTION")]
    width = len(text.rstrip("\n").split("\n")[-1].split())
    rows = np.random.default_rng(5).uniform(-90, 90, size=(frames, width))
    lines = head.split("\n")[:-1] + ["MOTION", f"Frames: {frames}", "Frame Time: 0.01"]
    first = len(lines) + 1
    frames = [" ".join(f"{x:.4f}" for x in row) for row in rows]
    return lines + frames, first, np.array([[float(x) for x in row.split()] for row in frames])


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda row: row[:-1], "a frame with too few numbers (56, expected 57)"),
        (lambda row: row + ["1.0"], "a frame with too many numbers (58, expected 57)"),
        (lambda row: row[:3] + ["1.0.0"] + row[4:], "'1.0.0' is not a number"),
        (lambda row: row[:5] + ["nan"] + row[6:], "the frame has NaN or infinite values"),
        (lambda row: [], "a blank line among the frames"),
    ],
)
def test_a_bad_frame_deep_in_a_long_file_names_its_own_line(tmp_path, edit, message):
    lines, first, _ = _long_example(1000)
    bad = 1 + int(np.random.default_rng(8).integers(100, 900))
    row = lines[first - 1 + bad].split()
    lines[first - 1 + bad] = " ".join(edit(row))
    if message.startswith("a frame with too few"):  # one number moved to the next line: the total still matches
        lines[first + bad] += " 2.0"
    path = tmp_path / "long.bvh"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=rf"long\.bvh, line {first + bad}: {re.escape(message)}"):
        load_bvh(path)


def test_a_long_file_loads_every_frame_as_its_angles_say(tmp_path):
    lines, _, rows = _long_example(500)
    path = tmp_path / "long.bvh"
    path.write_text("\n".join(lines) + "\n")
    rig = load_bvh(path)
    skeleton, animation = rig.skeleton, rig.animation
    assert animation.n_keys == 500
    np.testing.assert_allclose(animation.translations[:, 0], rows[:, :3], atol=1e-12)
    order = "ZXY"  # the example's rotation channels
    rng = np.random.default_rng(9)
    for k in rng.choice(500, size=5, replace=False):
        for bone in rng.choice(skeleton.n_bones, size=4, replace=False):
            a = rows[k, 3 + 3 * bone : 6 + 3 * bone]
            matrix = _axis_matrix(order[0], a[0]) @ _axis_matrix(order[1], a[1]) @ _axis_matrix(order[2], a[2])
            np.testing.assert_allclose(skinlab.quaternion.to_matrix(animation.rotations[k, bone]), matrix, atol=1e-12)


@pytest.mark.parametrize("order", ["X", "Y", "Z", "XY", "YX", "ZX", "XZ", "YZ", "ZY"])
def test_joints_with_one_or_two_rotation_channels_compose_as_axis_matrices(order):
    angles = np.random.default_rng(4).uniform(-170, 170, size=(20, len(order)))
    q = euler_to_quaternion(np.radians(angles), order)
    for a, quaternion in zip(angles, q):
        matrix = np.eye(3)
        for letter, degrees in zip(order, a):
            matrix = matrix @ _axis_matrix(letter, degrees)
        np.testing.assert_allclose(skinlab.quaternion.to_matrix(quaternion), matrix, atol=1e-12)


def test_wrong_argument_types_raise_type_error(tmp_path):
    rig = load_bvh(EXAMPLE)
    skeleton, animation = rig.skeleton, rig.animation
    with pytest.raises(TypeError, match="scale"):
        load_bvh(EXAMPLE, scale="1")
    with pytest.raises(ValueError, match="scale: expected a positive number"):
        load_bvh(EXAMPLE, scale=0)
    assert load_bvh(EXAMPLE, scale=np.float32(2.0)).skeleton.n_bones == 18  # a numpy number is a number
    with pytest.raises(TypeError, match="skeleton"):
        save_bvh(tmp_path / "x.bvh", animation)
    with pytest.raises(ValueError, match="order"):
        save_bvh(tmp_path / "x.bvh", skeleton, animation, order="XXY")


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_files_raise_value_error_or_load(tmp_path, data):
    text = EXAMPLE.read_text().replace("\r\n", "\n")
    words = re.split(r"(\s+)", text)
    for _ in range(data.draw(st.integers(1, 4))):
        k = data.draw(st.integers(0, len(words) - 1))
        words[k] = data.draw(
            st.sampled_from(
                ["", "{", "}", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "7", "-1", "nan", "1e999", "x"]
            )
        )
    path = tmp_path / "fuzz.bvh"
    path.write_text("".join(words))
    try:
        load_bvh(path)
    except ValueError as exc:
        assert "fuzz.bvh" in str(exc)
