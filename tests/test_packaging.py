"""Packaging and Binder: the sdist, the wheel built from it, and binder/'s environment."""

import ast
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
import threading
import venv
import zipfile
from pathlib import Path

import pytest
import tomllib

import background

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[1]
CLEAN_ENV = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}


def requirement_names(lines):
    names = {}
    for line in lines:
        line = line.split("#", 1)[0].strip()
        if line:
            name = re.match(r"[A-Za-z0-9_.\-]+", line).group(0).lower().replace("_", "-")
            names[name] = line.replace(" ", "")
    return names


def fresh_venv(path, with_pip=False, see_project_packages=False):
    """A new virtual environment; optionally seeing this environment's installed dependencies."""
    venv.create(path, with_pip=with_pip)
    python = path / "bin" / "python"
    if see_project_packages:
        site = subprocess.run(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
        project_site = next(p for p in sys.path if p.endswith("site-packages") and Path(p, "numpy").is_dir())
        Path(site, "project_dependencies.pth").write_text(project_site + "\n", encoding="utf-8")
    return python


def run(command, env=None, **kwargs):
    result = subprocess.run([str(c) for c in command], capture_output=True, text=True, env=env or CLEAN_ENV, **kwargs)
    if result.returncode:
        pytest.fail(f"{' '.join(map(str, command))} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}")
    return result


@background.early("dists")
def build_dists() -> Path:
    """A new folder holding the sdist and the wheel that `python -m build` makes from that sdist."""
    out = Path(tempfile.mkdtemp(prefix="skinlab-dist-"))
    run([sys.executable, "-m", "build", "--outdir", out, ROOT], cwd=out)
    return out


@pytest.fixture(scope="module")
def dists():
    """sdist, and the wheel built from it (started in the background when collection ends)."""
    out = background.result("dists")
    (sdist,) = out.glob("skinlab-*.tar.gz")
    (wheel,) = out.glob("skinlab-*.whl")
    yield sdist, wheel
    shutil.rmtree(out)


@pytest.mark.slow
def test_sdist_and_wheel_ship_shaders_models_and_notebooks(dists):
    sdist, wheel = dists
    shaders = sorted(p.name for p in (ROOT / "shaders").glob("*") if p.is_file())
    assert shaders
    with tarfile.open(sdist) as archive:
        sdist_names = {name.split("/", 1)[1] for name in archive.getnames() if "/" in name}
    for name in shaders:
        assert f"shaders/{name}" in sdist_names
    notebooks = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))
    assert {f"notebooks/{name}" for name in notebooks} <= sdist_names
    assert {"src/skinlab/models/shapes.py", "pyproject.toml", "README.md", "binder/requirements.txt"} <= sdist_names
    with zipfile.ZipFile(wheel) as archive:
        wheel_names = set(archive.namelist())
    assert {f"skinlab/shaders/{name}" for name in shaders} <= wheel_names
    layers = {
        f"skinlab/{layer}/__init__.py" for layer in ("core", "models", "formats", "render", "ui", "course", "cli")
    }
    assert layers | {"skinlab/__main__.py", "skinlab/models/_isosurface.py"} <= wheel_names
    data = sorted(p.name for p in (ROOT / "src" / "skinlab" / "models" / "data").iterdir())
    assert {"LICENSES.md", "Fox.glb"} <= set(data)
    assert {f"skinlab/models/data/{name}" for name in data} <= wheel_names
    entry_points = next(n for n in wheel_names if n.endswith("entry_points.txt"))
    with zipfile.ZipFile(wheel) as archive:
        assert "skinlab = skinlab.cli:main" in archive.read(entry_points).decode()


@pytest.mark.slow
def test_the_wheel_and_sdist_carry_the_licences_the_typing_marker_and_the_project_urls(dists):
    sdist, wheel = dists
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
        (metadata,) = [n for n in names if n.endswith(".dist-info/METADATA")]
        text = archive.read(metadata).decode()
        licence = archive.read(metadata.replace("METADATA", "licenses/LICENSE")).decode()
    print("the wheel's files:", *sorted(names), sep="\n  ")
    info = metadata.rsplit("/", 1)[0]
    assert {
        f"{info}/licenses/LICENSE",
        f"{info}/licenses/src/skinlab/models/data/LICENSES.md",
        "skinlab/models/data/LICENSES.md",
        "skinlab/py.typed",
    } <= names
    assert licence == (ROOT / "LICENSE").read_text() and licence.startswith("MIT License")
    assert "License-Expression: MIT" in text
    assert "License-File: LICENSE" in text and "License-File: src/skinlab/models/data/LICENSES.md" in text
    urls = dict(re.findall(r"^Project-URL: (\w+), (\S+)$", text, re.M))
    assert set(urls) == {"Source", "Issues", "Changelog", "Documentation"}
    assert all(url.startswith("https://github.com/skinlab/skinlab") for url in urls.values())
    assert "Classifier: Typing :: Typed" in text and "Classifier: Programming Language :: Python :: 3.13" in text
    assert "Requires-Dist: embreex>=2.17; platform_machine != 'aarch64'" in text
    with tarfile.open(sdist) as archive:
        sdist_names = {name.split("/", 1)[1] for name in archive.getnames() if "/" in name}
    assert {"LICENSE", "src/skinlab/py.typed", "src/skinlab/models/data/LICENSES.md"} <= sdist_names


@pytest.mark.slow
def test_wheel_from_sdist_runs_outside_the_checkout(dists, tmp_path):
    _, wheel = dists
    python = fresh_venv(tmp_path / "venv", see_project_packages=True)
    run([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps", "--quiet", wheel], cwd=tmp_path)
    script = (
        "import skinlab, skinlab.render.renderer as r\n"
        "print(skinlab.__version__, skinlab.__file__, r.shader_dir())\n"
        "mesh, skeleton = skinlab.models.humanoid(600)\n"
        "with skinlab.Renderer(96, 96) as renderer:\n"
        "    image = renderer.render(skinlab.bind(mesh, skeleton), show_bones=True)\n"
        "assert (image[..., :3] < 200).sum() > 300\n"
        "assert skinlab.models.sample('fox').skeleton.n_bones == 24\n"
    )
    out = run([python, "-c", script], cwd=tmp_path).stdout
    version, module, shaders = out.split()
    import skinlab

    assert version == skinlab.__version__
    assert str(tmp_path) in module and str(tmp_path) in shaders
    doctor = run([tmp_path / "venv" / "bin" / "skinlab", "doctor"], cwd=tmp_path).stdout
    assert f"skinlab     {skinlab.__version__}" in doctor and "OpenGL      ok" in doctor


def _version_key(version: str) -> tuple:
    return tuple(int(part) for part in version.split("."))


def test_version_is_reported_and_in_the_changelog():
    """The version is a release of the CHANGELOG, or the next one while "Unreleased" waits to be cut."""
    import skinlab

    assert re.fullmatch(r"\d+\.\d+\.\d+", skinlab.__version__)
    changelog = (ROOT / "CHANGELOG.md").read_text()
    released = re.findall(r"^## (\d+\.\d+\.\d+) \(\d{4}-\d{2}-\d{2}\)$", changelog, re.M)
    assert released and released == sorted(released, key=_version_key, reverse=True)  # newest first
    if f"## {skinlab.__version__} (" not in changelog:  # bumped, the CHANGELOG not cut yet
        assert "## Unreleased" in changelog
        assert _version_key(skinlab.__version__) > _version_key(released[0])
    result = run([sys.executable, "-m", "skinlab", "--version"])
    assert skinlab.__version__ in result.stdout


def test_binder_requirements_match_the_package_dependencies():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = requirement_names(project["dependencies"])
    binder = requirement_names((ROOT / "binder" / "requirements.txt").read_text().splitlines())
    assert binder == declared


def test_binder_apt_packages_are_the_headless_egl_stack():
    packages = [line.strip() for line in (ROOT / "binder" / "apt.txt").read_text().splitlines() if line.strip()]
    assert packages == ["libegl1", "libgl1", "libegl-mesa0", "libgl1-mesa-dri"]
    assert "libgl1-mesa-glx" not in packages
    if shutil.which("apt-cache") is None:
        pytest.skip("apt-cache is not available to check the package names")
    for name in packages:
        policy = subprocess.run(["apt-cache", "policy", name], capture_output=True, text=True).stdout
        candidate = re.search(r"Candidate:\s*(\S+)", policy)
        assert candidate is not None and candidate.group(1) != "(none)"


def test_binder_post_build_installs_the_repository():
    script = (ROOT / "binder" / "postBuild").read_text()
    assert os.access(ROOT / "binder" / "postBuild", os.X_OK)
    assert "pip install --no-deps ." in script


def course_imports() -> list[str]:
    """Every import statement of the course notebooks' code cells, each once, in order of first use."""
    import nbformat

    from notebook_client import NOTEBOOKS, python_source

    statements = {}
    for path in NOTEBOOKS:
        for cell in nbformat.read(path, as_version=4).cells:
            if cell.cell_type == "code":
                for node in ast.parse(python_source(cell.source)).body:
                    if isinstance(node, (ast.Import, ast.ImportFrom)):
                        statements.setdefault(ast.unparse(node))
    return list(statements)


SMOKE = """\
rows = skinlab.course.start.check_setup()
assert rows["rendering"].startswith("ok"), rows["rendering"]
mesh, skeleton = skinlab.models.humanoid(600)
binding = skinlab.bind(mesh, skeleton)
pose = skeleton.forward_kinematics()
renderer = Renderer(96, 96)
gpu, _ = renderer.skin_on_gpu(binding, pose)
cpu, _ = skinlab.skin(binding, pose)
assert abs(gpu - cpu).max() < 1e-4
image = renderer.render(binding, pose, show_bones=True)
assert (image[..., :3] < 200).sum() > 300
panel = PosePanel(binding, skeleton, bones=["forearm_l"])
panel
"""
"""The Binder check's second cell, after the course's imports: the setup report, the GPU skinning
notebook 05 teaches against the CPU's, a frame, and a live panel."""


def test_the_smoke_notebook_imports_what_every_notebook_imports():
    imports = course_imports()
    assert "import skinlab" in imports and "from skinlab.ui import IKPanel, ThreeView" in imports
    assert len(imports) == len(set(imports)) > 20


@background.early("binder")
def binder_environment() -> Path:
    """A new folder holding ``venv`` (binder/requirements.txt installed) and ``repo`` (a copy of the
    checkout on which binder/postBuild ran, installing skinlab into that venv)."""
    folder = Path(tempfile.mkdtemp(prefix="skinlab-binder-"))
    python = fresh_venv(folder / "venv", with_pip=True)
    run([python, "-m", "pip", "install", "--quiet", "-r", ROOT / "binder" / "requirements.txt"], cwd=folder)
    repo = folder / "repo"
    shutil.copytree(
        ROOT,
        repo,
        ignore=shutil.ignore_patterns(
            ".venv", ".git", "dist", "build", "figures", "test-artifacts", "*.egg-info", "__pycache__", "node_modules"
        ),
    )
    run(["bash", "binder/postBuild"], cwd=repo, env=_binder_env(folder))
    return folder


def _binder_env(folder: Path) -> dict:
    return dict(CLEAN_ENV, PATH=f"{folder / 'venv' / 'bin'}{os.pathsep}{CLEAN_ENV['PATH']}")


@pytest.fixture(scope="module")
def binder():
    """The folder of :func:`binder_environment` (started in the background when collection ends)."""
    folder = background.result("binder")
    yield folder
    # deleting the venv takes 10 s or more: a thread does it while the next tests run (joined at exit)
    threading.Thread(target=shutil.rmtree, args=(folder,), name="rm-binder-venv").start()


@pytest.mark.slow
def test_binder_environment_alone_runs_the_course(binder, tmp_path):
    """A fresh venv from binder/requirements.txt plus binder/postBuild runs the course's kernel.

    In a notebook executed by the suite's client (nbclient comes with JupyterLab's own
    dependencies), the kernel imports every module the course notebooks import, reports the
    setup, skins on the GPU as the CPU does, renders, and shows a live panel (the notebooks
    themselves run once, in tests/test_notebooks.py).
    """
    import nbformat

    python, repo, env = binder / "venv" / "bin" / "python", binder / "repo", _binder_env(binder)
    smoke = nbformat.v4.new_notebook(metadata={"kernelspec": {"name": "python3", "display_name": "Python 3"}})
    imports = "%matplotlib inline\nimport skinlab.course.start\n" + "\n".join(course_imports())
    smoke.cells = [nbformat.v4.new_code_cell(imports), nbformat.v4.new_code_cell(SMOKE)]
    notebook = repo / "notebooks" / "smoke.ipynb"
    nbformat.write(smoke, notebook)
    run(
        [python, ROOT / "tests" / "notebook_client.py", notebook, tmp_path / "executed.ipynb"],
        cwd=repo / "notebooks",
        env=dict(env, MPLBACKEND="Agg"),
    )
    executed = nbformat.read(tmp_path / "executed.ipynb", as_version=4)
    errors = [o for c in executed.cells for o in c.get("outputs", []) if o.get("output_type") == "error"]
    assert errors == []
    report = "".join(o.get("text", "") for o in executed.cells[1].outputs if o.output_type == "stream")
    import skinlab

    assert f"skinlab: {skinlab.__version__}" in report and "rendering: ok" in report
    shown = [o for o in executed.cells[1].outputs if o.output_type == "execute_result"]
    assert len(shown) == 1 and "application/vnd.jupyter.widget-view+json" in shown[0].data
