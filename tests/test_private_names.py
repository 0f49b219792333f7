"""No module of skinlab reaches into another's private names (issue 21, "small rooms").

A private name (``_x``, not a dunder) is a module's own business: another module that imports
it (``from skinlab.a import _x``, or a relative ``from ._b import _x``) or reads it off an
imported module or class (``quat._x``, ``Track._x``) depends on what its author may change
without notice. What several modules share goes into a private *module* whose names are
public inside it; :data:`ALLOWED_MODULES` lists those, each with why it is private. Importing
such a module, or a public name from it, is fine; importing from any other private module, or
any private name at all, is counted.

The counter is :func:`crossings`, parsed with :mod:`ast` (nothing is imported); the tests hold
its count over ``src/skinlab`` at 0, and check on snippets that it does see each kind.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

ALLOWED_MODULES = {
    "skinlab._version": "the version string alone (the build reads it); the package, CLI and glTF writer import it",
    "skinlab.core._kernels": "the unchecked quaternion and matrix kernels, shared by core, formats and the course",
    "skinlab.core._compiled": "the switch to the numba-compiled kernels of a frame loop, for core's skinning and FK",
    "skinlab.core._jit": "the numba-compiled kernels, imported by core._compiled only (numba is slow to import)",
    "skinlab.core._io": "atomic writes, bounded reads and the deprecation warning, shared by every layer with files",
    "skinlab.core._pose": "the Pose, re-exported by core.skeleton, built unchecked by forward kinematics and gltf",
    "skinlab.core._kinematics": "the one forward-kinematics walk and its tables behind Skeleton.forward_kinematics",
    "skinlab.core._bone_checks": "the checks of a skeleton's per-bone values behind add_bone and from_arrays",
    "skinlab.core._skeleton_files": "Skeleton's deprecated file methods (one release), its base class there",
    "skinlab.core._scalar": "tuple-of-floats vector and quaternion helpers for the short sequential IK loops",
    "skinlab.core.weights._*": "the weight methods' parts behind core.weights' public bind (one file per method)",
    "skinlab.formats.gltf._*": "the glTF reader and writer's parts behind formats.gltf's load_gltf and save_gltf",
    "skinlab.models._isosurface": "marching tetrahedra and decimation under the sample models' surfaces",
    "skinlab.render._gl": "the moderngl state behind the Renderer, imported only inside render",
    "skinlab.render._engine": "the compute-shader and instanced-crowd paths the Renderer runs on its GL thread",
    "skinlab.ui._base": "the panels' shared base classes and export helpers",
    "skinlab.ui._worker": "the latest-value worker thread the panels render on",
    "skinlab.ui._skinned_mesh": "the three.js view's SkinnedMesh bound at the identity, and its bones' transforms",
    "skinlab.course._checking": "the exercise checkers' machinery behind every chapter module",
    "skinlab.course._guard": "the checkers' guard against forbidden shortcuts, behind the exercise decorator",
    "skinlab.course._predictions": "the prediction exercises' verdicts, shared by the chapters that pose one",
    "skinlab.course.quaternions._*": "notebook 02's figures and drift experiment behind the chapter module's exercises",
    "skinlab.course.binding_weights._*": "notebook 04's figures and experiments behind the chapter module's exercises",
    "skinlab.course._style": "the figures' shared style (palette, axes, export)",
    "skinlab.course._rendered": "the shared renderer and camera helpers of the course's rendered figures",
    "skinlab.course.grading._*": "the summative grader's parts (answer extraction, sandbox, codec, toolkit) behind "
    "course.grading's grade_answer and grade_notebook",
    "skinlab.cli._shared": "the commands' shared helpers (progress bar, model and rig-file arguments)",
}
"""Private modules whose names are public inside: what the package shares across modules.

A key ending in ``._*`` stands for every private module directly in that package."""


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _allowed(module: str) -> bool:
    """Whether the dotted ``module`` is on :data:`ALLOWED_MODULES` (directly or by a ``._*`` key)."""
    package, _, last = module.rpartition(".")
    return module in ALLOWED_MODULES or (_private(last) and f"{package}._*" in ALLOWED_MODULES)


def _private_module_in(module: str) -> str | None:
    """The first private package or module along the dotted ``module`` that is not allowed, else ``None``."""
    parts = module.split(".")
    for k, part in enumerate(parts):
        prefix = ".".join(parts[: k + 1])
        if _private(part) and not _allowed(prefix):
            return prefix
    return None


def _absolute(node: ast.ImportFrom, package: str) -> str:
    """The module an ``ImportFrom`` names, relative imports resolved against ``package``."""
    if not node.level:
        return node.module or ""
    base = package.split(".")[: len(package.split(".")) - node.level + 1]
    return ".".join(base + ([node.module] if node.module else []))


def crossings(source: str, module: str, is_package: bool = False) -> list[str]:
    """Every use of another module's private names in ``source``, the text of the module ``module``.

    Parameters
    ----------
    source : str
        Python source.
    module : str
        Its dotted name (``skinlab.core.skinning``), to resolve relative imports.
    is_package : bool
        ``source`` is a package's ``__init__``.

    Returns
    -------
    list of str
        ``"line: what"`` for each import of a private name or from a private module that is not
        on :data:`ALLOWED_MODULES`, and each ``alias._name`` where ``alias`` is a skinlab module
        or name the source imported.
    """
    package = module if is_package else module.rpartition(".")[0]
    tree = ast.parse(source)
    found, aliases = [], set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            origin = _absolute(node, package)
            if origin.split(".")[0] != "skinlab":
                continue
            for alias in node.names:
                aliases.add(alias.asname or alias.name)
                target = f"{origin}.{alias.name}"
                if _private(alias.name) and not _allowed(target):
                    found.append(f"{node.lineno}: from {origin} import {alias.name}")
                elif not _private(alias.name) and _private_module_in(origin):
                    found.append(f"{node.lineno}: from {origin} import {alias.name} (private module)")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] != "skinlab":
                    continue
                aliases.add(alias.asname or alias.name.split(".")[0])
                if _private_module_in(alias.name):
                    found.append(f"{node.lineno}: import {alias.name}")
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr):
            if isinstance(node.value, ast.Name) and node.value.id in aliases:
                found.append(f"{node.lineno}: {node.value.id}.{node.attr}")
    return sorted(found, key=lambda f: int(f.split(":")[0]))


def _modules():
    for path in sorted((SRC / "skinlab").rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        yield path, ".".join(parts[:-1] if is_package else parts), is_package


def test_no_module_uses_another_modules_private_names():
    found = [
        f"{path.relative_to(SRC)}:{crossing}"
        for path, module, is_package in _modules()
        for crossing in crossings(path.read_text(encoding="utf-8"), module, is_package)
    ]
    assert found == []


def test_every_allowed_private_module_exists_and_is_private():
    modules = {module for _, module, _ in _modules()}
    stale = []
    for key in ALLOWED_MODULES:
        package, _, last = key.rpartition(".")
        exists = any(m.startswith(f"{package}._") for m in modules) if last == "_*" else key in modules
        if not (_private(last) and exists):
            stale.append(key)
    assert stale == []


@pytest.mark.parametrize(
    "source, seen",
    [
        ("from skinlab.core.skeleton import _polar\n", ["1: from skinlab.core.skeleton import _polar"]),
        ("from skinlab.core import quaternion as quat\nquat._rotate_unit(v, q)\n", ["2: quat._rotate_unit"]),
        ("from skinlab.core.tracks import Track\nTrack._trusted(t, v)\n", ["2: Track._trusted"]),
        ("from .skinning import _rest_to_pose\n", ["1: from skinlab.core.skinning import _rest_to_pose"]),
        (
            "from skinlab.ui.panels import _Hidden\n_Hidden._x\n",
            ["1: from skinlab.ui.panels import _Hidden", "2: _Hidden._x"],
        ),
        ("import skinlab.core._secret\n", ["1: import skinlab.core._secret"]),
        ("from skinlab.core._secret import helper\n", ["1: from skinlab.core._secret import helper (private module)"]),
        ("from ..formats import _private_module\n", ["1: from skinlab.formats import _private_module"]),
    ],
)
def test_the_counter_sees_each_kind_of_crossing(source, seen):
    assert crossings(source, "skinlab.core.example") == seen


@pytest.mark.parametrize(
    "source",
    [
        "from skinlab.core import _kernels as kernels\nkernels.rotate(v, q)\n",
        "from skinlab.core._io import atomic_write_bytes\n",
        "from ._document import Document\n",  # formats.gltf's own private files
        "from skinlab.core.weights._heat import heat_weights\n",
        "import numpy as np\nnp._NoValue\n",  # not skinlab's
        "from skinlab.core import quaternion as quat\nquat.__name__\n",  # a dunder is not private
        "def f(self):\n    return self._cache\n",  # a module's own names
    ],
)
def test_the_counter_passes_allowed_and_own_names(source):
    module = "skinlab.formats.gltf._nodes" if "_document" in source else "skinlab.core.example"
    assert crossings(source, module) == []
