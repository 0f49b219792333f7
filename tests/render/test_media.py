"""skinlab.render.media: frames of animations and crowds, GIF and MP4 export."""

from __future__ import annotations

import math
import os
import stat
import subprocess
import sys
import textwrap
import weakref

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core.validation import MAX_FPS
from skinlab.render import media
from skinlab.render.colors import weight_colors


def _frames(n=5, height=24, width=32, channels=4):
    frames = []
    for k in range(n):
        frame = np.zeros((height, width, channels), dtype=np.uint8)
        frame[..., 0] = 40 * k
        frame[: height // 2, : (k + 1) * width // (n + 1), 1] = 200
        frame[..., -1] = 255
        frames.append(frame)
    return frames


# ----------------------------------------------------------------------------- GIF
def test_save_gif_writes_an_animated_gif_with_every_frame(tmp_path):
    path = media.save_gif(_frames(5), tmp_path / "anim.gif", fps=10)
    assert path == tmp_path / "anim.gif"
    with Image.open(path) as gif:
        assert gif.format == "GIF" and gif.is_animated
        assert gif.n_frames == 5
        assert gif.size == (32, 24)
        assert gif.info["loop"] == 0
        assert gif.info["duration"] == 100
        gif.seek(4)
        last = np.asarray(gif.convert("RGB"))
    assert abs(int(last[-1, -1, 0]) - 160) <= 8
    assert [p.name for p in tmp_path.iterdir()] == ["anim.gif"]


def test_save_gif_composites_transparency_over_the_background(tmp_path):
    frame = np.zeros((8, 8, 4), dtype=np.uint8)
    frame[:4, :, :3] = (255, 0, 0)
    frame[:4, :, 3] = 255
    path = media.save_gif([frame, frame[::-1].copy()], tmp_path / "a.gif", background=(0.0, 0.0, 1.0))
    with Image.open(path) as gif:
        first = np.asarray(gif.convert("RGB"))
    assert tuple(first[0, 0]) == (255, 0, 0)
    assert tuple(first[-1, 0]) == (0, 0, 255)


def test_save_gif_accepts_rgb_frames_and_a_loop_count(tmp_path):
    path = media.save_gif(_frames(3, channels=3), tmp_path / "rgb.gif", fps=25, loop=2)
    with Image.open(path) as gif:
        assert gif.n_frames == 3 and gif.info["loop"] == 2 and gif.info["duration"] == 40


@pytest.mark.parametrize(
    "frames, kwargs, error, message",
    [
        ([], {}, ValueError, "at least one frame"),
        (np.zeros((4, 4, 3), np.uint8), {}, TypeError, "single image"),
        ([np.zeros((4, 4, 3))], {}, TypeError, "uint8"),
        ([np.zeros((4, 4), np.uint8)], {}, ValueError, "shape"),
        ([np.zeros((4, 4, 3), np.uint8), np.zeros((4, 5, 3), np.uint8)], {}, ValueError, "differs"),
        ([np.zeros((4, 4, 3), np.uint8)], {"fps": 0}, ValueError, "fps"),
        ([np.zeros((4, 4, 3), np.uint8)], {"fps": MAX_FPS * 1.01}, ValueError, "fps"),
        ([np.zeros((4, 4, 3), np.uint8)], {"fps": "12"}, TypeError, "fps"),
        ([np.zeros((4, 4, 3), np.uint8)], {"loop": -1}, ValueError, "loop"),
        ([np.zeros((4, 4, 3), np.uint8)], {"loop": 1.5}, TypeError, "loop"),
        ([np.zeros((4, 4, 3), np.uint8)], {"background": (2, 0, 0)}, ValueError, "background"),
    ],
)
def test_save_gif_rejects_bad_input(tmp_path, frames, kwargs, error, message):
    with pytest.raises(error, match=message):
        media.save_gif(frames, tmp_path / "bad.gif", **kwargs)
    assert list(tmp_path.iterdir()) == []


def test_save_gif_checks_the_path(tmp_path):
    with pytest.raises(ValueError, match=".gif"):
        media.save_gif(_frames(2), tmp_path / "anim.png")
    with pytest.raises(FileNotFoundError):
        media.save_gif(_frames(2), tmp_path / "missing" / "anim.gif")


# ----------------------------------------------------------------------------- MP4
def test_the_encoder_is_imageio_ffmpegs_binary():
    encoder = media.mp4_encoder()
    assert encoder == imageio_ffmpeg.get_ffmpeg_exe()
    assert os.access(encoder, os.X_OK)
    assert encoder in media.encoder_status()


def test_no_encoder_is_reported(monkeypatch, tmp_path):
    def no_binary():
        raise RuntimeError("No ffmpeg exe could be found")

    monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", no_binary)
    assert media.mp4_encoder() is None
    assert "unavailable" in media.encoder_status()
    with pytest.raises(RuntimeError, match="MP4 export unavailable"):
        media.save_mp4(_frames(2), tmp_path / "a.mp4")
    assert list(tmp_path.iterdir()) == []


def _fake_ffmpeg(tmp_path, fail=False):
    script = tmp_path / "ffmpeg"
    script.write_text(
        textwrap.dedent(f"""\
        #!{sys.executable}
        import sys
        args = sys.argv[1:]
        if "-encoders" in args:
            print(" V....D libx264              H.264")
            sys.exit(0)
        data = sys.stdin.buffer.read()
        if {fail}:
            sys.stderr.write("boom: cannot encode")
            sys.exit(1)
        size = args[args.index("-s") + 1]
        codec = [args[i + 1] for i, a in enumerate(args) if a == "-vcodec"][-1]
        with open(args[-1], "wb") as out:
            out.write(f"ftyp {{len(data)}} {{size}} {{codec}} {{args[args.index('-r') + 1]}}".encode())
        """)
    )
    script.chmod(0o755)
    return str(script)


def test_save_mp4_pipes_raw_frames_to_ffmpeg(tmp_path):
    encoder = _fake_ffmpeg(tmp_path)
    out = tmp_path / "video"
    out.mkdir()
    path = media.save_mp4(_frames(3, height=5, width=7), out / "a.mp4", fps=12, encoder=encoder)
    assert path.read_text() == f"ftyp {3 * 6 * 8 * 3} 8x6 libx264 12"
    assert [p.name for p in out.iterdir()] == ["a.mp4"]


def test_save_mp4_reports_ffmpeg_errors_and_leaves_nothing(tmp_path, capfd):
    encoder = _fake_ffmpeg(tmp_path, fail=True)
    out = tmp_path / "video"
    out.mkdir()
    with pytest.raises(RuntimeError, match="ffmpeg could not write .*a.mp4: it wrote nothing"):
        media.save_mp4(_frames(2), out / "a.mp4", encoder=encoder)
    assert "boom: cannot encode" in capfd.readouterr().err  # ffmpeg's own message, on stderr
    assert list(out.iterdir()) == []


def test_save_mp4_streams_the_frames_holding_none_it_has_sent(tmp_path):
    """A generator's frames reach ffmpeg one by one: when frame k is made, frames before k - 1 are gone."""
    made, alive_when_made = [], []

    def frames():
        for k in range(6):
            frame = _frames(6, height=31, width=40)[k]  # made when asked for, as a renderer would
            alive_when_made.append(sum(ref() is not None for ref in made))
            made.append(weakref.ref(frame))
            yield frame
            del frame

    path = media.save_mp4(frames(), tmp_path / "a.mp4", fps=12)
    assert len(made) == 6 and max(alive_when_made) <= 2  # the one being sent and, at most, the one before
    probe = subprocess.run(
        [media.mp4_encoder(), "-hide_banner", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
        capture_output=True,
        check=True,
    )
    assert len(probe.stdout) == 6 * 32 * 40 * 3  # every frame encoded, the odd height padded


@pytest.mark.parametrize("umask, existing, expected", [(0o027, None, 0o640), (0o022, 0o600, 0o600)])
def test_save_mp4_gives_the_permissions_of_any_new_file(tmp_path, umask, existing, expected):
    encoder = _fake_ffmpeg(tmp_path)
    path = tmp_path / "a.mp4"
    if existing is not None:
        path.write_bytes(b"old")
        path.chmod(existing)
    previous = os.umask(umask)
    try:
        media.save_mp4(_frames(2), path, encoder=encoder)
    finally:
        os.umask(previous)
    assert stat.S_IMODE(path.stat().st_mode) == expected
    assert path.read_text().startswith("ftyp")


def test_save_mp4_refuses_a_bad_frame_in_the_stream_and_leaves_nothing(tmp_path):
    encoder = _fake_ffmpeg(tmp_path)
    out = tmp_path / "video"
    out.mkdir()
    frames = _frames(3) + [np.zeros((5, 5, 4), dtype=np.uint8)]
    with pytest.raises(ValueError, match=r"frames\[3\]: size \(5, 5\) differs from the first frame's \(24, 32\)"):
        media.save_mp4(iter(frames), out / "a.mp4", encoder=encoder)
    with pytest.raises(ValueError, match="need at least one frame"):
        media.save_mp4(iter([]), out / "a.mp4", encoder=encoder)
    assert list(out.iterdir()) == []


def test_save_mp4_with_the_real_encoder(tmp_path):
    frames = _frames(6, height=31, width=40)
    path = media.save_mp4(frames, tmp_path / "a.mp4", fps=12)
    assert path.read_bytes()[4:8] == b"ftyp"
    assert [p.name for p in tmp_path.iterdir()] == ["a.mp4"]
    probe = subprocess.run(
        [media.mp4_encoder(), "-hide_banner", "-i", str(path), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
        capture_output=True,
        check=True,
    )
    assert "h264" in probe.stderr.decode()
    assert "40x32" in probe.stderr.decode()  # the odd height padded to even
    decoded = np.frombuffer(probe.stdout, dtype=np.uint8).reshape(-1, 32, 40, 3)
    assert len(decoded) == len(frames)


# ------------------------------------------------------------------------ rendering
@pytest.fixture(scope="module")
def tube():
    mesh, skeleton = models.tube()
    return skinlab.bind(mesh, skeleton), skeleton


def _twisted(skeleton, degrees):
    posed = skeleton.copy()
    posed.set_rotation("bone1", quat.from_axis_angle([0, 1, 0], math.radians(degrees)))
    return posed.forward_kinematics()


def _drawn(image) -> int:
    """Pixels that are not (nearly) white."""
    return int(np.count_nonzero(np.any(image[..., :3] < 250, axis=-1)))


def test_animation_frames_render_every_time(renderer, tube):
    binding, skeleton = tube
    animation = skinlab.SkeletonAnimation.for_skeleton(skeleton, loop_gap=1.0)
    animation.add_key(0.0, skeleton)
    bent = skeleton.copy()
    bent.set_rotation("bone1", quat.from_axis_angle([0, 0, 1], math.radians(90)))
    animation.add_key(1.0, bent)
    camera = renderer.camera_for(binding)
    times = [0.0, 0.5, 1.0]
    frames = media.animation_frames(renderer, binding, skeleton, animation, times, color="plain", camera=camera)
    assert len(frames) == 3
    assert all(f.shape == (256, 256, 4) and f.dtype == np.uint8 for f in frames)
    # The first and last frames differ, and only where the bent limb moves (bone1 and bone2).
    changed = np.any(frames[0] != frames[2], axis=-1)
    assert changed.sum() > 500
    rest, _ = skinlab.skin(binding, skeleton.forward_kinematics())
    posed, _ = skinlab.skin(binding, bent.forward_kinematics())
    moved = np.linalg.norm(posed - rest, axis=1) > 1e-9
    pixels = np.concatenate([camera.project(rest[moved], 256, 256), camera.project(posed[moved], 256, 256)])
    rows, cols = np.nonzero(changed)
    low, high = pixels.min(axis=0) - 3, pixels.max(axis=0) + 3
    assert cols.min() >= low[0] and cols.max() <= high[0] and rows.min() >= low[1] and rows.max() <= high[1]
    assert np.allclose(skeleton.rotations[1], quat.identity())


def test_render_crowd_draws_every_character(renderer, tube):
    binding, skeleton = tube
    twist = skinlab.helix_twist(skeleton, twist=math.pi)
    one = media.render_crowd(renderer, binding, skeleton, twist, 0.3, [0.0])
    three = media.render_crowd(renderer, binding, skeleton, twist, 0.3, [0.0, 1 / 3, 2 / 3])
    assert one.shape == three.shape == (256, 256, 4)
    assert _drawn(three) > 2 * _drawn(one)
    with pytest.raises(ValueError, match="offsets"):
        media.render_crowd(renderer, binding, skeleton, twist, 0.0, [0.0, 0.5], offsets=np.zeros((3, 3)))
    with pytest.raises(TypeError, match="SkeletonAnimation"):
        media.render_crowd(renderer, binding, skeleton, "walk", 0.0, [0.0])


def test_crowd_offsets_are_a_centred_row():
    binding = skinlab.bind(*models.tube())
    offsets = media.crowd_offsets(binding, 4, spacing=1.0)
    assert offsets.shape == (4, 3)
    assert np.allclose(offsets[:, 0], [-1.5, -0.5, 0.5, 1.5])
    assert np.allclose(offsets[:, 2], [0.0, -0.35, 0.0, -0.35])
    with pytest.raises(ValueError, match="count"):
        media.crowd_offsets(binding, 0)
    with pytest.raises(TypeError, match="count"):
        media.crowd_offsets(binding, 2.0)


@pytest.mark.parametrize("method", ["lbs", "dqs"])
def test_render_skinned_draws_the_mesh_skinned_by_the_method_with_its_weights(renderer, tube, method):
    binding, skeleton = tube
    pose = _twisted(skeleton, 180)
    camera = renderer.camera_for(binding)
    image = media.render_skinned(
        renderer, binding, pose, method=method, camera=camera, color=("weight", "bone1"), lighting=False
    )
    # Independently: where numpy's skinning by the same method puts the vertices.
    positions, normals = skinlab.skin(binding, pose, method=method)
    pixels = camera.project(positions, 256, 256)
    drawn = np.any(image[..., :3] != 255, axis=-1)
    rows, cols = np.nonzero(drawn)
    low, high = pixels.min(axis=0) - 2, pixels.max(axis=0) + 2
    assert cols.min() >= low[0] and cols.max() <= high[0] and rows.min() >= low[1] and rows.max() <= high[1]
    towards = np.sum(normals * (camera.eye - positions), axis=1) / np.linalg.norm(camera.eye - positions, axis=1)
    facing = towards > 0.5
    column, row = np.floor(pixels[facing]).astype(int).T
    assert np.mean(drawn[row, column]) > 0.95
    # The colour at each facing vertex is the heat map of its weight of bone1.
    expected = weight_colors(binding.bone_weights("bone1")[facing]) * 255.0
    error = np.abs(image[row, column, :3] - expected)
    assert np.median(error) < 4.0 and np.percentile(error, 90) < 20.0


def test_render_skinned_shows_the_candy_wrapper_only_with_lbs(renderer, tube):
    binding, skeleton = tube
    pose = _twisted(skeleton, 180)
    lbs, dqs = (media.render_skinned(renderer, binding, pose, method=m) for m in ("lbs", "dqs"))
    assert _drawn(dqs[128:129]) > 2 * _drawn(lbs[128:129])


def test_crop_to_content_cuts_the_empty_border():
    image = np.full((40, 50, 4), 255, dtype=np.uint8)
    image[10:20, 5:15] = 0
    assert media.crop_to_content(image, margin=2).shape == (14, 14, 4)
    other = np.full_like(image, 255)
    other[30:35, 40:45] = 0
    both = media.crop_to_content([image, other], margin=0)
    assert [b.shape for b in both] == [(25, 40, 4), (25, 40, 4)]
    blank = np.full((5, 5, 3), 7, dtype=np.uint8)
    assert media.crop_to_content(blank) is blank
    with pytest.raises(ValueError):
        media.crop_to_content([image, blank])


def test_side_by_side_centres_images():
    a = np.zeros((4, 3, 3), dtype=np.uint8)
    b = np.full((2, 5, 3), 9, dtype=np.uint8)
    row = media.side_by_side([a, b], gap=1)
    assert row.shape == (4, 9, 3)
    assert np.all(row[1:3, 4:] == 9) and np.all(row[0, 4:] == 255)
    with pytest.raises(ValueError):
        media.side_by_side([])
