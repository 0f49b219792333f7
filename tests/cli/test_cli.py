"""The ``skinlab`` command: figures, render, doctor, and clear errors on bad arguments."""

from __future__ import annotations

import io
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import background
import skinlab
from skinlab import models
from skinlab.cli import ProgressBar, main
from skinlab.course import registry
from skinlab.course._style import FigureSpec
from strategies import sheared_fox

DATA = Path(skinlab.__file__).parent / "models" / "data"
MAGIC = {".png": b"\x89PNG\r\n\x1a\n", ".pdf": b"%PDF"}
FILE = re.compile(r"[\w.-]+\.(?:png|svg|pdf)")


def _check_not_blank(path: Path) -> None:
    pixels = np.asarray(Image.open(path).convert("RGB"), dtype=np.float64)
    colours = np.unique(pixels.reshape(-1, 3)[::7], axis=0)
    if pixels.std() <= 5.0 or len(colours) <= 20:
        pytest.fail(f"{path.name} looks blank: pixel std {pixels.std():.1f}, {len(colours)} colours")


def _check_format(path: Path) -> None:
    data = path.read_bytes()
    if len(data) <= 500:
        pytest.fail(f"{path.name} is (nearly) empty: {len(data)} bytes")
    if path.suffix == ".svg":
        text = data[:2000].decode("utf-8", "replace")
        assert text.startswith("<?xml")
        assert "<svg" in text
    elif not data.startswith(MAGIC[path.suffix]):
        pytest.fail(f"{path.name} is not a {path.suffix} file: it starts with {data[:8]!r}")


# -------------------------------------------------------------------------- figures
@background.early("figures_run")
def _draw_every_figure():
    """``python -m skinlab figures`` into a new folder, all formats, low dpi: (folder, completed process).

    Every registered figure in three formats, about 55 s of CPU: the tests that read it are in the
    integration tier, and the run starts in the background when collection ends.
    """
    out = Path(tempfile.mkdtemp(prefix="skinlab-figures-"))
    result = subprocess.run(
        [sys.executable, "-m", "skinlab", "figures", "--out", str(out), "--dpi", "60"],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    return out, result


@pytest.fixture(scope="module")
def figures_run():
    """The run of :func:`_draw_every_figure`, its folder removed after the module."""
    out, result = background.result("figures_run")
    yield out, result
    shutil.rmtree(out)


@pytest.mark.integration
def test_figures_command_succeeds_with_a_progress_bar(figures_run):
    _, result = figures_run
    if result.returncode != 0:
        pytest.fail(f"skinlab figures exited with {result.returncode}:\n{result.stderr}")
    total = len(registry.FIGURES)
    assert f"{total}/{total}" in result.stderr


@pytest.mark.integration
def test_figures_command_writes_every_listed_file(figures_run):
    out, result = figures_run
    listed = FILE.findall(result.stdout)
    assert {Path(name).stem for name in listed} == set(registry.FIGURES)
    assert len(listed) == 3 * len(registry.FIGURES)
    assert sorted(p.name for p in out.iterdir()) == sorted(listed)
    for name in listed:
        _check_format(out / name)
    for png in out.glob("*.png"):
        _check_not_blank(png)


@pytest.mark.integration
def test_figures_index_names_thesis_figures_and_captions(figures_run):
    _, result = figures_run
    for name, spec in registry.FIGURES.items():
        line = next(line for line in result.stdout.splitlines() if line.startswith(name + " "))
        if spec.thesis_figure:
            assert f"fig. {spec.thesis_figure}" in line
        assert spec.caption.split()[0] in line


def test_every_thesis_figure_that_can_be_reproduced_is_registered():
    numbers = {spec.thesis_figure for spec in registry.FIGURES.values()}
    assert {1, 5, 6, 7, 8, 11, *range(13, 23)} <= numbers


def test_figures_only_and_format(tmp_path, capsys):
    assert (
        main(["figures", "--out", str(tmp_path), "--only", "chain_2d,blend_collapse", "--format", "svg", "--dpi", "50"])
        == 0
    )
    assert sorted(p.name for p in tmp_path.iterdir()) == ["blend_collapse.svg", "chain_2d.svg"]
    captured = capsys.readouterr()
    assert "Wrote 2 files for 2 figures" in captured.out
    assert "2/2" in captured.err


def test_figures_list(capsys):
    assert main(["figures", "--list"]) == 0
    listed = capsys.readouterr().out
    assert "lbs_vs_dqs" in listed and "fig. 11" in listed and "speed" in listed


def test_a_failing_figure_is_reported_and_the_rest_written(tmp_path, monkeypatch, capsys):
    def broken():
        raise RuntimeError("this figure is broken")

    monkeypatch.setitem(registry.FIGURES, "broken", FigureSpec("broken", broken, "A broken figure", None))
    assert main(["figures", "--out", str(tmp_path), "--only", "broken,chain_2d", "--format", "png", "--dpi", "40"]) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["chain_2d.png"]
    captured = capsys.readouterr()
    assert "broken failed: RuntimeError: this figure is broken" in captured.err
    assert "FAILED" in captured.err


# --------------------------------------------------------------------------- render
def _render(tmp_path, *arguments, name="out.png") -> np.ndarray:
    path = tmp_path / name
    assert main(["render", *arguments, "--out", str(path)]) == 0
    return np.asarray(Image.open(path))


def _silhouette(image: np.ndarray) -> np.ndarray:
    """Pixels that differ from the background (the colour of the top-left corner)."""
    rgb = image[..., :3].astype(int)
    return np.abs(rgb - rgb[0, 0]).sum(axis=-1) > 30


def test_render_draws_the_model_in_the_middle_of_the_image(tmp_path, capsys):
    image = _render(tmp_path, "--model", "tube", "--size", "160x120")
    assert image.shape == (120, 160, 4)
    assert capsys.readouterr().out.strip().endswith("out.png")
    mask = _silhouette(image)
    rows, columns = np.nonzero(mask)
    assert 0.03 < mask.mean() < 0.5  # an upright tube, framed by the camera: a column of the image
    assert abs(columns.mean() - 80) < 8 and abs(rows.mean() - 60) < 8
    assert rows.max() - rows.min() > 0.6 * 120  # framed to the image's height
    assert columns.max() - columns.min() < rows.max() - rows.min()  # taller than wide, as the tube


def test_render_bones_draw_over_the_model(tmp_path):
    plain = _render(tmp_path, "--model", "tube", "--size", "160x120", "--color", "plain", name="plain.png")
    bones = _render(tmp_path, "--model", "tube", "--size", "160x120", "--color", "plain", "--bones", name="bones.png")
    changed = np.abs(plain.astype(int) - bones.astype(int))[..., :3].sum(axis=-1) > 30
    rows, columns = np.nonzero(_silhouette(plain))
    assert changed.sum() > 50
    changed_rows, changed_columns = np.nonzero(changed)
    margin = 3  # the joint spheres at the ends may show a pixel or two past the mesh
    assert rows.min() - margin <= changed_rows.min() and changed_rows.max() <= rows.max() + margin
    assert columns.min() - margin <= changed_columns.min() and changed_columns.max() <= columns.max() + margin


def test_render_a_humanoid_walking_with_bones(tmp_path):
    rest = _render(tmp_path, "--vertices", "600", "--size", "120x160", name="rest.png")
    walking = _render(
        tmp_path,
        "--vertices",
        "600",
        "--size",
        "120x160",
        "--animation",
        "walk",
        "--time",
        "0.25",
        "--bones",
        "--color",
        "weight:thigh_l",
        name="walk.png",
    )
    assert walking.shape == rest.shape == (160, 120, 4)
    assert np.abs(walking.astype(int) - rest.astype(int)).mean() > 1.0


def test_render_from_pose_and_animation_files(tmp_path):
    _, skeleton = models.helix()
    animation = skinlab.helix_twist(skeleton)
    skinlab.save(tmp_path / "twist.json", animation)
    animation.apply(skeleton, 0.5)
    skinlab.save(tmp_path / "pose.json", skeleton)
    from_pose = _render(
        tmp_path, "--model", "helix", "--size", "96x96", "--pose", str(tmp_path / "pose.json"), name="a.png"
    )
    from_file = _render(
        tmp_path,
        "--model",
        "helix",
        "--size",
        "96x96",
        "--animation",
        str(tmp_path / "twist.json"),
        "--time",
        "0.5",
        name="b.png",
    )
    built_in = _render(
        tmp_path, "--model", "helix", "--size", "96x96", "--animation", "twist", "--time", "0.5", name="c.png"
    )
    assert from_pose[..., :3].std() > 5.0
    assert np.abs(from_pose.astype(int) - from_file.astype(int)).max() <= 2
    assert np.abs(from_file.astype(int) - built_in.astype(int)).max() <= 2


def test_render_dual_quaternion_skinning(tmp_path, capsys):
    image = _render(tmp_path, "--model", "tube", "--size", "96x128", "--method", "dqs", "--wireframe")
    assert image[..., :3].std() > 5.0
    capsys.readouterr()


def test_render_with_bone_heat_weights(tmp_path, capsys):
    distance = _render(tmp_path, "--model", "tube", "--size", "96x128", "--color", "weight:bone1")
    heat = _render(tmp_path, "--model", "tube", "--size", "96x128", "--color", "weight:bone1", "--weights", "heat")
    assert np.abs(distance.astype(int) - heat.astype(int)).max() > 20
    capsys.readouterr()


def test_weights_prints_the_table_for_the_chosen_methods(capsys):
    assert main(["weights", "--vertices", "1000", "--methods", "distance,heat"]) == 0
    out = capsys.readouterr().out
    assert "| part's vertices -> bones of | distance | heat |" in out
    calf = next(line for line in out.splitlines() if line.startswith("| calf_l -> leg_r |"))
    distance, heat = (float(cell.strip(" %")) for cell in calf.split("|")[2:4])
    assert heat < distance


def test_render_a_gltf_model_playing_its_animation(tmp_path):
    start = _render(tmp_path, "--model", str(DATA / "Fox.glb"), "--animation", "Run", "--size", "160x120")
    later = _render(
        tmp_path,
        "--model",
        str(DATA / "Fox.glb"),
        "--animation",
        "Run",
        "--time",
        "0.4",
        "--size",
        "160x120",
        name="b.png",
    )
    for image in (start, later):
        assert 0.03 < _silhouette(image).mean() < 0.6
    assert np.count_nonzero(_silhouette(start) != _silhouette(later)) > 100  # the legs moved


def test_render_a_sheared_gltf_rig_uses_the_palette_unless_told_and_names_a_method_that_cannot(tmp_path, capsys):
    model = sheared_fox(tmp_path)  # the spine scaled unevenly, turning joints below it: an affine rig
    arguments = ("--model", str(model), "--animation", "Run", "--time", "0.3", "--size", "160x120")
    default = _render(tmp_path, *arguments)
    palette = _render(tmp_path, *arguments, "--method", "palette", name="palette.png")
    np.testing.assert_array_equal(default, palette)
    plain = _render(tmp_path, "--model", str(DATA / "Fox.gltf"), *arguments[2:], "--method", "palette", name="p.png")
    assert np.count_nonzero(_silhouette(default) != _silhouette(plain)) > 100  # the stretched spine shows
    with pytest.raises(SystemExit):
        main(["render", *arguments, "--method", "lbs", "--out", str(tmp_path / "lbs.png")])
    assert "--method lbs: pose: has a non-rigid linear part" in capsys.readouterr().err


def test_render_a_bvh_clip_draws_its_skeleton(tmp_path):
    image = _render(tmp_path, "--model", str(DATA / "cmu_01_02_first16.bvh"), "--time", "0.1", "--size", "120x160")
    rows, columns = np.nonzero(_silhouette(image))
    assert rows.max() - rows.min() > 0.6 * 160  # an upright figure framed to the image's height


def test_convert_a_bvh_clip_onto_the_humanoid_and_add_it_to_a_gltf(tmp_path, capsys):
    out = tmp_path / "humanoid.glb"
    assert main(["convert", str(DATA / "cmu_01_02_first16.bvh"), str(out), "--model", "humanoid"]) == 0
    rig = skinlab.load_gltf(out)
    # 16 frames and the closing key of the loop (loop_gap: one frame)
    assert list(rig.animations) == ["cmu_01_02_first16"] and rig.animations["cmu_01_02_first16"].n_keys == 17
    again = tmp_path / "humanoid_twice.gltf"
    assert main(["convert", str(out), str(again), "--motion", str(DATA / "cmu_01_02_first16.bvh")]) == 0
    assert skinlab.load_gltf(again).animations.keys() == rig.animations.keys()
    assert capsys.readouterr().out.split() == [str(out), str(again)]


def _tube_with_own_timings(tmp_path):
    """A tube glTF whose animation 'own' has a cubic rotation on bone1 (keys 0.5..1.5 s) and a
    stepped one on bone0 (keys 0.2 and 1.0 s)."""
    from skinlab.core.tracks import Track

    mesh, skeleton = models.tube()
    turn = [skinlab.quaternion.from_axis_angle([0, 0, 1], a) for a in (0.0, 1.2, -0.4)]
    rng = np.random.default_rng(2)
    cubic = Track([0.5, 1.0, 1.5], turn, "cubic", rng.normal(size=(3, 4)), rng.normal(size=(3, 4)))
    tracks = {"bone0": Track([0.2, 1.0], turn[:2], "step"), "bone1": cubic}
    animation = skinlab.SkeletonAnimation.from_tracks(skeleton.names, tracks)
    return skinlab.save_gltf(tmp_path / "timed.gltf", mesh, skeleton, skinlab.bind(mesh, skeleton), {"own": animation})


def test_convert_and_render_keep_a_gltfs_own_timings(tmp_path):
    source = _tube_with_own_timings(tmp_path)
    out = tmp_path / "converted.glb"
    assert main(["convert", str(source), str(out)]) == 0
    before, after = (skinlab.load_gltf(p).animations["own"] for p in (source, out))
    for name in before.names:
        mine, theirs = before.rotation_track(name), after.rotation_track(name)
        assert (theirs.interpolation, theirs.times.tolist()) == (mine.interpolation, mine.times.tolist())
    times = np.linspace(0.0, 2.0, 41)
    np.testing.assert_allclose(after.sample(times, loop=False), before.sample(times, loop=False), atol=1e-6)
    frames = {
        t: _render(tmp_path, "--model", str(out), "--animation", "own", "--time", t, "--size", "96x96", name=f"{t}.png")
        for t in ("-1", "0.2", "1.5", "9", "0.8")
    }
    np.testing.assert_array_equal(frames["-1"], frames["0.2"])  # held before the first keys
    np.testing.assert_array_equal(frames["9"], frames["1.5"])  # and after the last ones
    assert np.any(frames["0.8"] != frames["0.2"])


def test_python_dash_m_and_the_console_script(tmp_path):
    script = Path(sys.executable).parent / "skinlab"
    out = tmp_path / "tube.png"
    result = subprocess.run(
        [str(script), "render", "--model", "tube", "--size", "64x64", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    if result.returncode != 0:
        pytest.fail(f"skinlab render exited with {result.returncode}:\n{result.stderr}")
    assert out.read_bytes().startswith(MAGIC[".png"])
    bad = subprocess.run(
        [sys.executable, "-m", "skinlab", "render", "--model", "blob", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert bad.returncode == 2
    assert bad.stderr.startswith("skinlab render: error: --model: expected one of humanoid, tube, helix, a sample (fox")
    assert bad.stderr.endswith("got 'blob'\n") and bad.stderr.count("\n") == 1


# ---------------------------------------------------------------------------- errors
def _bad_files(tmp_path):
    broken = tmp_path / "broken.json"
    broken.write_text("{ not json")
    return broken


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["render", "--model", "blob"], "--model: expected one of humanoid, tube, helix, a sample (fox, "),
        (["render", "--model", "{missing_rig}"], "--model: no such file"),
        (["render", "--model", "{fox}", "--animation", "Dance"], "has no animation 'Dance'; it has Survey, Walk, Run"),
        (
            ["render", "--model", "{fox}", "--time", "1"],
            "--time needs --animation NAME; 'Fox.glb' has Survey, Walk, Run",
        ),
        (["render", "--model", "{cmu}", "--animation", "walk"], "plays the one motion of its BVH file"),
        (["render", "--model", "{broken_rig}"], "cannot read"),
        (["convert", "{cmu}", "{tmp}/x.glb"], "--model is required for a BVH input"),
        (["convert", "{cmu}", "{tmp}/x.obj", "--model", "humanoid"], "OUT: a converted rig is written as glTF"),
        (["convert", "{cmu}", "{tmp}/x.fbx", "--model", "humanoid"], "OUT: path: unknown file suffix '.fbx'"),
        (["convert", "{broken}", "{tmp}/x.glb"], "IN: cannot read"),
        (["render", "--model", "{fox}", "--pose", "{cmu}"], "has other bones than the Fox.glb's"),
        (["render", "--animation", "{cmu}"], "animates other bones than the humanoid's"),
        (["convert", "{fox}", "{tmp}/x.glb", "--motion", "{cmu}"], "give --names MAP.json or one of cmu, mixamo;"),
        (["convert", "{fox}", "{tmp}/x.glb", "--model", "tube"], "--vertices apply to a BVH input"),
        (["render", "--model", "tube", "--vertices", "900"], "--vertices applies to --model humanoid only"),
        (["render", "--vertices", "12"], "target_vertices"),
        (["render", "--vertices", "many"], "invalid int value"),
        (["render", "--pose", "{missing}"], "--pose: cannot read"),
        (["render", "--pose", "{broken}"], "malformed JSON"),
        (["render", "--animation", "dance"], "neither one of walk, wave, twist"),
        (["render", "--model", "tube", "--animation", "walk"], "made for the humanoid"),
        (["render", "--time", "1.0"], "--time needs --animation"),
        (["render", "--pose", "{broken}", "--animation", "walk"], "not allowed with argument"),
        (["render", "--color", "weight:nose"], "no bone called 'nose'"),
        (["render", "--color", "rainbow"], "expected influence, plain or weight:BONE"),
        (["render", "--size", "800"], "expected WIDTHxHEIGHT"),
        (["render", "--size", "8x8"], "16..8192"),
        (["render", "--method", "spline"], "invalid choice"),
        (["render", "--samples", "-1"], "--samples"),
        (["render", "--out", "{missing_folder}"], "does not exist"),
        (["render", "--out", "{wrong_suffix}"], "expected a file ending in"),
        (["render"], "the following arguments are required: --out"),
        (["figures"], "--out DIR is required"),
        (["figures", "--out", "{tmp}", "--only", "nope"], "no figures called nope"),
        (["figures", "--out", "{tmp}", "--format", "gif"], "--format"),
        (["figures", "--out", "{tmp}", "--dpi", "5"], "10..1200"),
        (["figures", "--out", "{broken}"], "is not a folder"),
        (["paint"], "invalid choice"),
        (["render", "--weights", "bbw"], "invalid choice"),
        (["weights", "--methods", "heat,bbw"], "--methods: unknown ['bbw']"),
        (["weights", "--vertices", "10"], "--vertices: target_vertices: expected at least 500"),
    ],
)
def test_bad_arguments_exit_with_a_message(tmp_path, capsys, arguments, message):
    broken = _bad_files(tmp_path)
    names = {
        "missing": tmp_path / "missing.json",
        "broken": broken,
        "missing_folder": tmp_path / "no" / "x.png",
        "wrong_suffix": tmp_path / "x.gif",
        "tmp": tmp_path / "out",
        "fox": DATA / "Fox.glb",
        "cmu": DATA / "cmu_01_02_first16.bvh",
        "missing_rig": tmp_path / "missing.glb",
        "broken_rig": broken.with_suffix(".gltf"),
    }
    broken.with_suffix(".gltf").write_text("{ not json")
    names["tmp"].mkdir()
    arguments = [a.format(**names) for a in arguments]
    if "--out" not in arguments and arguments[0] == "render" and "required: --out" not in message:
        arguments += ["--out", str(tmp_path / "x.png")]
    with pytest.raises(SystemExit) as exit_info:
        main(arguments)
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_no_command_prints_help_and_fails(capsys):
    assert main([]) == 2
    assert "figures" in capsys.readouterr().err


def test_doctor_prints_the_report(capsys):
    assert main(["doctor"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("skinlab doctor")
    assert "OpenGL" in out


# ---------------------------------------------------------------------- progress bar
class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_lines_in_a_log():
    stream = io.StringIO()
    with pytest.warns(DeprecationWarning, match="use tqdm"):
        bar = ProgressBar(4, stream=stream, width=8)
    for name in "abcd":
        bar.start(name)
        bar.advance(name, "0.1 s")
    bar.close()
    lines = stream.getvalue().splitlines()
    assert lines == [
        "[##------] 1/4 a (0.1 s)",
        "[####----] 2/4 b (0.1 s)",
        "[######--] 3/4 c (0.1 s)",
        "[########] 4/4 d (0.1 s)",
    ]


def test_progress_bar_redraws_one_line_on_a_terminal():
    stream = _Terminal()
    with pytest.warns(DeprecationWarning, match="use tqdm"):
        bar = ProgressBar(2, stream=stream, width=4)
    bar.start("first")
    bar.advance("first")
    bar.advance("second")
    bar.close()
    text = stream.getvalue()
    assert text.count("\n") == 1 and text.endswith("\n")
    assert "\r" in text and "[####] 2/2 second" in text


def test_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.strip() == f"skinlab {skinlab.__version__}"
