"""The platform table of docs/platforms.md (tools/check_platforms.py's last run) against pyproject.toml's markers.

Cheap: no network. The table says where each required dependency has a wheel or an sdist; a
dependency that has neither on a platform must be left out there by its marker.
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location("check_platforms", ROOT / "tools" / "check_platforms.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


TOOL = _tool()


def _table() -> dict:
    """Requirement text -> {platform: cell} from docs/platforms.md."""
    lines = [line for line in (ROOT / "docs" / "platforms.md").read_text().splitlines() if line.startswith("| ")]
    header = [cell.strip() for cell in lines[0].strip("|").split("|")]
    assert header == ["requirement", *TOOL.PLATFORMS]
    rows = {}
    for line in lines[1:]:
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        rows[cells[0].strip("`")] = dict(zip(TOOL.PLATFORMS, cells[1:]))
    return rows


def test_the_table_lists_every_required_dependency_as_pyproject_spells_it():
    assert list(_table()) == [str(r) for r in TOOL.requirements()]


@pytest.mark.parametrize("platform", list(TOOL.PLATFORMS))
def test_every_dependency_installs_or_is_left_out_by_its_marker(platform):
    requirements = {str(r): r for r in TOOL.requirements()}
    for name, cells in _table().items():
        cell = cells[platform]
        if not re.fullmatch(r"wheel \S+|sdist \S+|-", cell):  # never NONE
            pytest.fail(f"{name} on {platform}: {cell}")
        if (cell != "-") != TOOL.applies(requirements[name], platform):
            pytest.fail(f"{name} on {platform}: the table says {cell!r}, the marker {requirements[name].marker}")


def test_embreex_is_left_out_on_linux_aarch64_only_where_it_has_no_build():
    (embreex,) = [r for r in TOOL.requirements() if r.name == "embreex"]
    assert [p for p in TOOL.PLATFORMS if not TOOL.applies(embreex, p)] == ["Linux aarch64"]
    for python in ("3.10", "3.13"):
        assert TOOL.applies(embreex, "macOS arm64", python) and not TOOL.applies(embreex, "Linux aarch64", python)


def test_the_marker_environments_are_those_of_the_machines():
    env = TOOL.environment("Windows x86_64", "3.11")
    assert (env["sys_platform"], env["platform_machine"], env["python_version"]) == ("win32", "AMD64", "3.11")
    assert TOOL.environment("macOS arm64")["platform_machine"] == "arm64"  # what macOS reports on Apple Silicon
