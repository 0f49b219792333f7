"""The README's examples run as written."""

import re
import subprocess
import sys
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


def test_cli_examples_run(tmp_path):
    lines = [
        line.split("#", 1)[0].strip() for line in README.splitlines() if line.startswith(".venv/bin/skinlab render")
    ]
    assert lines
    for line in lines:
        arguments = line.split()[1:]
        subprocess.run([sys.executable, "-m", "skinlab", *arguments], cwd=tmp_path, check=True, capture_output=True)
    image = np.asarray(Image.open(tmp_path / "twist.png"))
    assert image[..., :3].std() > 5


def test_quick_start_names_the_make_targets():
    makefile = (ROOT / "Makefile").read_text()
    for target in re.findall(r"^make (\w+)", README, re.M):
        assert re.search(rf"^{target}:", makefile, re.M)
    assert "make test" in (ROOT / ".ci" / "run").read_text()
