"""The README's examples run as written."""

import re
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_python_example_runs(tmp_path, monkeypatch):
    (code,) = re.findall(r"```python\n(.*?)```", README, re.S)
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    image = np.asarray(Image.open(tmp_path / "elbow.png"))
    assert image.shape == (480, 640, 4)
    assert (image[..., :3] < 200).any(axis=-1).mean() > 0.02


def _cli_examples() -> list:
    """The arguments of every ``.venv/bin/skinlab render|convert`` line of the README, comments cut."""
    lines = [line.split("#", 1)[0].split()[1:] for line in README.splitlines() if line.startswith(".venv/bin/skinlab ")]
    return [arguments for arguments in lines if arguments[0] in ("render", "convert")]


def _image(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def _changed(a, b) -> int:
    return int(np.count_nonzero(np.abs(a - b).sum(axis=-1) > 30))


def _without(arguments: list, *options) -> list:
    """``arguments`` without the ``options`` and the value after each."""
    kept, skip = [], False
    for argument in arguments:
        if skip or argument in options:
            skip = not skip
            continue
        kept.append(argument)
    return kept


def test_cli_examples_render_what_they_say(tmp_path, monkeypatch, capsys):
    """Every README example runs and shows what it says: a pose that is not the rest pose, a rebinding
    that changes the weights, a clip retargeted onto the humanoid."""
    import skinlab
    from skinlab.cli import main

    monkeypatch.chdir(tmp_path)
    mesh, skeleton = skinlab.models.tube()  # the "body.obj" and "body.bvh" of the example
    skinlab.save(tmp_path / "body.obj", mesh)
    skinlab.save(tmp_path / "body.bvh", (skeleton, skinlab.helix_twist(skeleton)))
    examples = _cli_examples()
    assert {a[0] for a in examples} == {"render", "convert"}
    for arguments in examples:
        if arguments[0] == "convert":
            assert main(arguments) == 0
            rig = skinlab.load(arguments[2])
            assert rig.skeleton.n_bones == 43 and len(rig.animations) == 1
            continue
        small = ["--size", "96x72"]  # the examples' own size would only cost time
        assert main([*arguments, *small]) == 0
        image = _image(arguments[arguments.index("--out") + 1])
        assert image.std() > 5
        if "--time" in arguments:  # the pose shows: the image is not the rest pose's
            assert main([*_without(arguments, "--time", "--animation", "--out"), *small, "--out", "rest.png"]) == 0
            assert _changed(image, _image("rest.png")) > 50
        if "--weights" in arguments:  # the rebinding shows: other weights than the file's
            assert main([*_without(arguments, "--weights", "--out"), *small, "--out", "own.png"]) == 0
            assert _changed(image, _image("own.png")) > 30
    capsys.readouterr()


def test_quick_start_names_the_make_targets():
    makefile = (ROOT / "Makefile").read_text()
    for target in re.findall(r"^make (\w+)", README, re.M):
        assert re.search(rf"^{target}:", makefile, re.M)
    assert "make test" in (ROOT / ".ci" / "run").read_text()
