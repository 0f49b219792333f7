"""nbgrader grades the course with the notebooks' own checkers (``make assignments``, tools/assignments.py).

Every nbgrader command starts slowly (10-30 s here) and autograding executes the notebook twice
(a completed copy and the released blank copy), so this test converts and grades one notebook:
01_complex_numbers, the quickest to run that holds both a function and a prediction exercise
(two notebooks took three minutes on the shared machine under load; one takes about a minute).
``make assignments`` converts the whole course, which executes nothing.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from skinlab.course.registry import EXERCISES

ROOT = Path(__file__).resolve().parents[1]
GRADED = ("01_complex_numbers",)

_spec = importlib.util.spec_from_file_location("assignments", ROOT / "tools" / "assignments.py")
assignments = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(assignments)


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    """An nbgrader course directory holding the GRADED assignments."""
    folder = tmp_path_factory.mktemp("course")
    assignments.make_assignments(folder, GRADED)
    return folder


def _cells(path: Path) -> list[dict]:
    return json.loads(path.read_text())["cells"]


def _grade_ids(path: Path, kind: str) -> list[str]:
    return [c["metadata"]["nbgrader"]["grade_id"] for c in _cells(path) if c["metadata"].get("nbgrader", {}).get(kind)]


@pytest.mark.parametrize("name", GRADED)
def test_each_exercise_has_a_solution_region_and_a_graded_check(course, name):
    source = course / "source" / name / f"{name}.ipynb"
    own = [e.name for e in EXERCISES.values() if e.notebook == name[:2]]
    assert _grade_ids(source, "solution") == [f"{e}-answer" for e in own]
    assert _grade_ids(source, "grade") == [f"{e}-check" for e in own]
    assert not [c for c in _cells(source) if "exercise" in c["metadata"].get("tags", [])]


@pytest.mark.parametrize("name", GRADED)
def test_the_release_holds_no_solution(course, name):
    release = course / "release" / name / f"{name}.ipynb"
    answers = [c for c in _cells(release) if c["metadata"].get("nbgrader", {}).get("solution")]
    assert answers and all("".join(c["source"]).strip().endswith("raise NotImplementedError()") for c in answers)
    assert "BEGIN SOLUTION" not in release.read_text()


@pytest.mark.parametrize("name", GRADED)
def test_autograde_gives_a_completed_copy_full_marks_and_the_blank_release_zero(course, name):
    scores = assignments.autograde(
        course,
        name,
        {
            "completed": course / "source" / name / f"{name}.ipynb",
            "blank": course / "release" / name / f"{name}.ipynb",
        },
    )
    exercises = sum(e.notebook == name[:2] for e in EXERCISES.values())
    assert scores == {"completed": (exercises, exercises), "blank": (0.0, exercises)}
