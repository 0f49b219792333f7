"""The package's layers: contracts, a light ``import skinlab``, and a true architecture page."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

import skinlab

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("ipywidgets", "pythreejs", "matplotlib", "moderngl")


def _fresh(code: str) -> object:
    """Run ``code`` in a fresh interpreter; it prints one JSON value, returned here."""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout)


def test_import_linter_contracts_hold():
    lint = Path(sys.executable).with_name("lint-imports")
    result = subprocess.run([str(lint), str(ROOT / "pyproject.toml")], capture_output=True, text=True)
    if result.returncode != 0:
        pytest.fail(result.stdout + result.stderr)
    assert re.search(r"Contracts: (\d+) kept, 0 broken", result.stdout)


def test_every_layer_is_named_in_the_layers_contract():
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    layers = config["tool"]["importlinter"]["contracts"][0]["layers"]
    packages = sorted(f"skinlab.{p.name}" for p in (ROOT / "src" / "skinlab").iterdir() if (p / "__init__.py").exists())
    assert sorted(layers) == packages


def test_the_architecture_page_draws_the_layers_in_the_contracts_order():
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    layers = config["tool"]["importlinter"]["contracts"][0]["layers"]
    page = (ROOT / "docs" / "architecture.md").read_text()
    drawing = page.split("## The layers", 1)[1].split("```", 2)[1]
    assert [f"skinlab.{line.split()[0]}" for line in drawing.strip().splitlines()] == layers
    assert layers.index("skinlab.models") < layers.index("skinlab.formats")  # shipped rigs sit above the readers


def test_import_skinlab_loads_none_of_the_heavy_packages():
    code = f"import json, sys, skinlab; print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    assert _fresh(code) == []


@pytest.mark.parametrize(
    ("name", "module"),
    [
        ("Renderer", "skinlab.render.renderer"),
        ("Camera", "skinlab.render.camera"),
        ("ui", "skinlab.ui"),
        ("course", "skinlab.course"),
    ],
)
def test_heavier_names_load_on_first_use(name, module):
    code = (
        "import json, sys, skinlab\n"
        f"before = {module!r} in sys.modules\n"
        f"getattr(skinlab, {name!r})\n"
        f"print(json.dumps([before, {module!r} in sys.modules]))"
    )
    assert _fresh(code) == [False, True]


def test_every_public_name_resolves():
    missing = [name for name in skinlab.__all__ if not hasattr(skinlab, name)]
    assert missing == []


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no_such_thing"):
        skinlab.no_such_thing  # noqa: B018


def test_architecture_page_names_only_modules_that_exist():
    text = (ROOT / "docs" / "architecture.md").read_text()
    dotted = set(re.findall(r"`(skinlab(?:\.\w+)+)`", text))
    paths = set(re.findall(r"`((?:src|tests|shaders|notebooks|benchmarks|docs)/[\w./-]+)`", text))
    assert dotted and paths
    missing = [name for name in sorted(dotted) if not _resolves(name)]
    missing += [path for path in sorted(paths) if not (ROOT / path).exists()]
    assert missing == []


def _resolves(dotted: str) -> bool:
    """Whether ``dotted`` names a module of skinlab, or an attribute of one."""
    import importlib

    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except ModuleNotFoundError:
            continue
        for attribute in parts[cut:]:
            if not hasattr(obj, attribute):
                return False
            obj = getattr(obj, attribute)
        return True
    return False


def _external_imports() -> dict[str, set[str]]:
    """Layer -> the third-party packages its modules import (grimp, import-linter's graph)."""
    import grimp

    graph = grimp.build_graph("skinlab", include_external_packages=True)
    stdlib = set(sys.stdlib_module_names)
    found = {}
    for layer in (p.name for p in (ROOT / "src" / "skinlab").iterdir() if (p / "__init__.py").exists()):
        package = f"skinlab.{layer}"
        modules = graph.find_descendants(package) | {package}
        imported = {i for m in modules for i in graph.find_modules_directly_imported_by(m)}
        found[layer] = {i.split(".")[0] for i in imported if not i.startswith("skinlab")} - stdlib
    return found


def _allowed_imports() -> dict[str, set[str]]:
    """Layer -> the packages the architecture page's table says it may import."""
    page = (ROOT / "docs" / "architecture.md").read_text()
    table = page.split("## What each layer may import", 1)[1].split("\n\n", 2)[1]
    allowed = {}
    for row in table.splitlines()[2:]:
        layer, packages = (cell.strip() for cell in row.strip("|").split("|")[:2])
        allowed[layer.strip("`")] = set(re.findall(r"`(\w+)`", packages))
    return allowed


def test_each_layer_imports_exactly_the_packages_the_architecture_page_allows():
    assert _external_imports() == _allowed_imports()


def test_the_optional_packages_on_the_architecture_page_are_the_ones_core_loads_on_first_use():
    from skinlab.core.weights._optional import OPTIONAL_PACKAGES

    page = (ROOT / "docs" / "architecture.md").read_text()
    row = next(r for r in page.split("## What each layer may import", 1)[1].splitlines() if r.startswith("| `core`"))
    assert set(re.findall(r"`(\w+)`", row.split("|")[3])) == set(OPTIONAL_PACKAGES)


def test_import_skinlab_leaves_the_weight_solvers_and_numba_for_their_first_use():
    lazy = ("scipy.sparse.csgraph", "scipy.sparse.linalg", "embreex", "robust_laplacian", "trimesh", "numba")
    code = f"import json, sys, skinlab; print(json.dumps([m for m in {lazy!r} if m in sys.modules]))"
    assert _fresh(code) == []
