"""skinlab.course.registry: the explicit lists hold every figure and exercise of the chapter modules, once."""

from __future__ import annotations

import importlib
import pkgutil
import re
from pathlib import Path

import pytest

import skinlab.course
from skinlab.course import registry

CHAPTERS = ("start", "complex_numbers", "quaternions", "bone_chains", "binding_weights", "shader", "keyframes")
CHAPTERS += ("artifacts", "speed", "inverse_kinematics", "real_rigs", "blending", "beyond_lbs")
"""The chapter of each notebook, 00 to 12."""
ROOT = Path(__file__).resolve().parents[2]


def _declared(attribute: str) -> set:
    found = set()
    for info in pkgutil.iter_modules(skinlab.course.__path__):
        module = importlib.import_module(f"skinlab.course.{info.name}")
        for value in vars(module).values():
            if callable(value) and hasattr(value, attribute):
                found.add(getattr(value, attribute).name)
    return found


def test_the_chapter_modules_are_the_course_package():
    public = sorted(
        info.name for info in pkgutil.iter_modules(skinlab.course.__path__) if not info.name.startswith("_")
    )
    assert public == sorted((*CHAPTERS, "gallery", "grading", "registry"))


def test_every_decorated_figure_is_listed_once():
    names = [f.figure_spec.name for f in registry.FIGURE_FUNCTIONS]
    assert len(names) == len(set(names)) == len(registry.FIGURES)
    assert set(names) == _declared("figure_spec")


def test_every_exercise_checker_is_listed_once_in_notebook_order():
    names = [c.exercise.name for c in registry.EXERCISE_CHECKERS]
    assert len(names) == len(set(names)) == len(registry.EXERCISES)
    assert set(names) == _declared("exercise")
    notebooks = [registry.EXERCISES[name].notebook for name in names]
    assert notebooks == sorted(notebooks)


def test_each_exercise_checker_lives_in_its_notebooks_chapter():
    module_of = {f"{number:02d}": chapter for number, chapter in enumerate(CHAPTERS)}
    for checker in registry.EXERCISE_CHECKERS:
        exercise = checker.exercise
        module = importlib.import_module(f"skinlab.course.{module_of[exercise.notebook]}")
        assert getattr(module, f"check_{exercise.name}") is checker


def test_a_duplicate_name_is_refused():
    first = registry.FIGURE_FUNCTIONS[0]
    with pytest.raises(ValueError, match="two entries"):
        registry._by_name((first, first), "figure_spec")


def _markdown_of_notebook_00() -> str:
    import nbformat

    notebook = nbformat.read(ROOT / "notebooks" / "00_start_here.ipynb", as_version=4)
    return "\n".join(cell.source for cell in notebook.cells if cell.cell_type == "markdown")


def test_notebook_00_and_the_readme_list_exactly_the_registered_exercises():
    table = registry.exercise_table()
    rows = table.splitlines()[2:]
    assert [row.split(" | ")[1].strip("`") for row in rows] == list(registry.EXERCISES)
    for where, text in (("README.md", (ROOT / "README.md").read_text()), ("notebook 00", _markdown_of_notebook_00())):
        if table not in text:
            pytest.fail(f"{where}: its exercise table is not registry.exercise_table(); paste the table again")


def test_notebook_00_counts_the_registered_exercises():
    counted = re.search(r"(\d+) exercises, by notebook", _markdown_of_notebook_00())
    assert counted is not None and int(counted.group(1)) == len(registry.EXERCISES) == 45


def test_notebook_00s_pipeline_table_and_the_course_package_name_every_notebook():
    notebooks = sorted(p.name[:2] for p in (ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb"))
    pipeline = _markdown_of_notebook_00().split("The pipeline you will build", 1)[1].split("## ", 1)[0]
    listed = set(re.findall(r"\b(\d\d)\b", pipeline))
    assert set(notebooks) - {"00"} <= listed
    assert all(f"({n})" in skinlab.course.__doc__ for n in notebooks)
