"""nbgrader grades the course with the notebooks' own checkers (``make assignments``, tools/assignments.py).

The whole course is converted and graded once per session, in a child process that starts when
collection ends (tests/background.py), so that its kernels overlap the unit tests. The released
stubs are compared with the course notebooks' own exercise cells (the tool's input, read here
without the tool), and one nbgrader ``autograde`` run grades two students for every notebook: one hands in the
released notebooks completed as a student would (every stub replaced by the solution, the
predicted values written), the other the blank release. Every graded cell must give the first
full marks and the second zero, the blank one because its checker reports the stub "not
attempted yet", and the totals must be the exercises that ``skinlab.course.registry.EXERCISES``
lists for the notebook. The autograde run's wall time and each notebook's seconds go to
``test-artifacts/assignments.txt``.

Both students hand in their notebooks without the code cells that the graded cells do not need
(``notebook_client.needed_cells``: the figures, widgets and demonstrations, which
tests/test_notebooks.py runs once with the solutions): nbgrader grades the cells it tracks, so
each handed-in notebook runs its imports, its answer and test cells and the cells they read.
"""

from __future__ import annotations

import ast
import importlib.util
import json
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat
import pytest

import background
from notebook_client import needed_cells
from skinlab.course.registry import EXERCISES

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
NAMES = [p.stem for p in NOTEBOOKS]
ARTIFACTS = ROOT / "test-artifacts"

_spec = importlib.util.spec_from_file_location("assignments", ROOT / "tools" / "assignments.py")
assignments = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(assignments)


def _own(name: str) -> list[str]:
    """The exercises of notebook ``name`` in the registry, in the notebook's order."""
    return [e.name for e in EXERCISES.values() if e.notebook == name[:2]]


def _stubs(path: Path) -> dict[str, str]:
    """Exercise name -> the course notebook's stub cell (tag ``exercise``), named by its check call."""
    stubs = {}
    for cell in nbformat.read(path, as_version=4).cells:
        if "exercise" in cell.metadata.get("tags", []):
            check = ast.parse(cell.source).body[-1].value
            stubs[check.func.attr.removeprefix("check_")] = cell.source
    return stubs


def _cells(path: Path) -> list[dict]:
    return json.loads(path.read_text())["cells"]


def _graded(path: Path, kind: str) -> dict[str, str]:
    """grade_id -> source of the cells of ``path`` whose nbgrader metadata has ``kind`` set."""
    return {
        c["metadata"]["nbgrader"]["grade_id"]: "".join(c["source"])
        for c in _cells(path)
        if c["metadata"].get("nbgrader", {}).get(kind)
    }


GRADE = """
import sys
from pathlib import Path

sys.path[:0] = sys.argv[2:]
import test_assignments

test_assignments.grade_course(Path(sys.argv[1]))
"""
"""The child process's script: tests/ and tools/ on its path, then :func:`grade_course`."""


def grade_course(folder: Path) -> None:
    """Write the nbgrader course to ``folder``, grade both students, and save ``folder/grades.json``.

    The JSON holds the assignments written (``names``) and the grades (see :func:`_autograde`).
    """
    names = assignments.make_assignments(folder)
    graded = _autograde(folder)
    (folder / "grades.json").write_text(json.dumps({"names": names, "grades": graded}))


@background.early("graded_course")
def _graded_course() -> Path:
    """:func:`grade_course` in a child process (warnings are errors, as here) into a new folder.

    It starts in the background when collection ends: its 22 kernels then overlap the unit tests.
    """
    folder = Path(tempfile.mkdtemp(prefix="skinlab-course-"))
    command = [sys.executable, "-W", "error", "-c", GRADE, str(folder), str(ROOT / "tests"), str(ROOT / "tools")]
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    if done.returncode:
        raise RuntimeError(f"grading the course failed:\n{done.stdout[-3000:]}\n{done.stderr[-6000:]}")
    return folder


@pytest.fixture(scope="module")
def course():
    """An nbgrader course directory holding every notebook of the course as an assignment, graded."""
    folder = background.result("graded_course")
    assert json.loads((folder / "grades.json").read_text())["names"] == NAMES
    yield folder
    shutil.rmtree(folder)


def test_every_notebook_has_exercises():
    assert all(len(_own(name)) >= 2 for name in NAMES)
    assert sorted(e.name for e in EXERCISES.values()) == sorted(x for name in NAMES for x in _own(name))


@pytest.mark.parametrize("name", NAMES)
def test_each_exercise_has_a_solution_region_and_a_graded_check(course, name):
    source = course / "source" / name / f"{name}.ipynb"
    assert list(_graded(source, "solution")) == [f"{e}-answer" for e in _own(name)]
    assert list(_graded(source, "grade")) == [f"{e}-check" for e in _own(name)]
    answers = _graded(source, "solution").values()
    assert all(a.count(assignments.BEGIN) == 1 == a.count(assignments.END) for a in answers)
    assert not [c for c in _cells(source) if set(c["metadata"].get("tags", [])) & {"exercise", "solution"}]


def _raises_not_implemented(statement: ast.stmt) -> bool:
    return ast.dump(statement) == ast.dump(ast.parse("raise NotImplementedError()").body[0])


@pytest.mark.parametrize("exercise", list(EXERCISES), ids=list(EXERCISES))
def test_the_released_stub_keeps_the_signature_and_docstring(course, exercise):
    name = next(n for n in NAMES if n[:2] == EXERCISES[exercise].notebook)
    stub = ast.parse(_stubs(ROOT / "notebooks" / f"{name}.ipynb")[exercise]).body[:-1]
    released_text = _graded(course / "release" / name / f"{name}.ipynb", "solution")[f"{exercise}-answer"]
    released = ast.parse(released_text).body
    assert "# YOUR CODE HERE" in released_text
    assert assignments.BEGIN not in released_text
    if isinstance(stub[0], ast.FunctionDef):
        assert [type(s) for s in released] == [ast.FunctionDef]
        function, given = released[0], stub[0]
        assert function.name == given.name == exercise
        assert ast.dump(function.args) == ast.dump(given.args)
        assert ast.get_docstring(function, clean=False) == ast.get_docstring(given, clean=False)
        assert len(function.body) == 2 and _raises_not_implemented(function.body[1])
    else:
        assert [ast.dump(s) for s in released[:-1]] == [ast.dump(s) for s in stub]
        assert _raises_not_implemented(released[-1])


def test_a_solution_with_another_signature_is_refused():
    stub = 'def f(a, b):\n    "Doc."\n    ...\n\n\nchapter.check_f(f)'
    solution = "# Solution\ndef f(a, c):\n    return a\n\n\nchapter.check_f(f)"
    with pytest.raises(ValueError, match="the stub's signature"):
        assignments.answer_source(stub, solution, "test cell 1")


def test_a_solution_of_another_exercise_is_refused():
    stub = 'def f(a):\n    "Doc."\n    ...\n\n\nchapter.check_f(f)'
    with pytest.raises(ValueError, match="'f', its solution 'g'"):
        assignments.answer_source(stub, "def g(a):\n    return a\n\n\nchapter.check_g(g)", "test cell 1")


def test_a_stub_without_its_check_call_is_refused():
    with pytest.raises(ValueError, match=r"test cell 1 \(exercise\): the cell's last statement is not a check_"):
        assignments.answer_source('def f(a):\n    "Doc."\n    ...\n', "def f(a):\n    return a\n", "test cell 1")


def test_a_solution_helper_moves_into_the_body():
    stub = 'def f(a):\n    "Doc."\n    ...\n\n\nchapter.check_f(f)'
    solution = "# Solution\nSCALE = 3\n\n\ndef f(a):\n    return SCALE * a\n\n\nchapter.check_f(f)"
    answer = assignments.answer_source(stub, solution, "test cell 1")
    (function,) = ast.parse(answer).body
    assert [type(s) for s in function.body] == [ast.Expr, ast.Assign, ast.Return]
    scope = {}
    exec(answer, scope)
    assert scope["f"](2) == 6 and scope["f"].__doc__ == "Doc."


def test_a_helper_that_indenting_would_change_is_refused():
    stub = 'def f(a):\n    "Doc."\n    ...\n\n\nchapter.check_f(f)'
    solution = '# Solution\nTEXT = """one\ntwo"""\n\n\ndef f(a):\n    return TEXT\n\n\nchapter.check_f(f)'
    with pytest.raises(ValueError, match="change when moved into the body of f"):
        assignments.answer_source(stub, solution, "test cell 1")


def _nbgrader_cell(cell) -> bool:
    """An answer or test cell: one that nbgrader tracks."""
    return bool(cell.metadata.get("nbgrader", {}).get("grade_id"))


@pytest.fixture(scope="module")
def grades(course):
    """The grades of :func:`_autograde`: student -> notebook -> cells, score, max score, seconds."""
    graded = json.loads((course / "grades.json").read_text())["grades"]
    for notebooks in graded.values():
        for result in notebooks.values():
            result["cells"] = {grade_id: tuple(grade) for grade_id, grade in result["cells"].items()}
    return graded


def _autograde(course: Path) -> dict:
    """One autograde run over the completed and the blank copy of every notebook, cut to what grading needs."""
    submissions = {"completed": {}, "blank": {}}
    for student in submissions:
        (course / student).mkdir()
    for name in NAMES:
        release, source = (course / kind / name / f"{name}.ipynb" for kind in ("release", "source"))
        handed_in = {
            "completed": assignments.completed_notebook(release, source),
            "blank": nbformat.read(release, as_version=4),
        }
        for student, notebook in handed_in.items():
            path = course / student / f"{name}.ipynb"
            nbformat.write(needed_cells(notebook, _nbgrader_cell), path)
            submissions[student][name] = path
    started = time.perf_counter()
    graded = assignments.autograde(course, submissions)
    seconds = time.perf_counter() - started
    ARTIFACTS.mkdir(exist_ok=True)
    cpu = sum(r["cpu_seconds"] for notebooks in graded.values() for r in notebooks.values())
    lines = [f"autograde of {len(NAMES)} notebooks x 2 students: {seconds:.1f} s wall time, {cpu:.1f} s of CPU"]
    lines += [
        f"{student:>9} {name}: {r['seconds']:5.1f} s, {r['cpu_seconds']:5.1f} s of CPU (this process and the kernel)"
        for student in graded
        for name, r in graded[student].items()
    ]
    (ARTIFACTS / "assignments.txt").write_text("\n".join(lines) + "\n")
    return graded


def _graded_outputs(course: Path, student: str, name: str) -> dict[str, str]:
    """grade_id -> the text of the outputs (tracebacks included) of each graded cell of the autograded notebook."""
    path = course / "autograded" / student / name / f"{name}.ipynb"
    return {
        cell.metadata.nbgrader.grade_id: "".join(
            o.get("text", "") or "\n".join(o.get("traceback", [])) for o in cell.get("outputs", [])
        )
        for cell in nbformat.read(path, as_version=4).cells
        if cell.metadata.get("nbgrader", {}).get("grade")
    }


def _reports(course: Path, student: str, name: str, expected: dict) -> str:
    """The outputs of the graded cells whose grade is not ``expected`` in the autograded notebook."""
    outputs = _graded_outputs(course, student, name)
    return "\n".join(f"{grade_id}:\n{outputs.get(grade_id, '(no such cell)')}" for grade_id in expected)


@pytest.mark.parametrize(("student", "points"), [("completed", 1.0), ("blank", 0.0)])
@pytest.mark.parametrize("name", NAMES)
def test_autograde_gives_the_completed_copy_full_marks_and_the_blank_zero(course, grades, name, student, points):
    result = grades[student][name]
    expected = {f"{e}-check": (points, 1.0) for e in _own(name)}
    if result["cells"] != expected:
        wrong = {k: v for k, v in expected.items() if result["cells"].get(k) != v}
        pytest.fail(f"{student} {name}: {result['cells']}\n{_reports(course, student, name, wrong)}", pytrace=False)
    assert (result["score"], result["max_score"]) == (points * len(_own(name)), len(_own(name)))
    if student == "blank":
        other = {k: v for k, v in _graded_outputs(course, student, name).items() if "not attempted yet" not in v}
        if other:
            pytest.fail(f"blank {name}: checks failed for another reason than the stub:\n{other}", pytrace=False)


def test_the_handed_in_copies_keep_every_graded_cell_and_what_it_reads(course):
    release = nbformat.read(course / "release" / "04_binding_weights" / "04_binding_weights.ipynb", as_version=4)
    cut = needed_cells(release, _nbgrader_cell)
    graded = [c.metadata.nbgrader.grade_id for c in release.cells if _nbgrader_cell(c)]
    assert [c.metadata.nbgrader.grade_id for c in cut.cells if _nbgrader_cell(c)] == graded
    sources = [c.source for c in cut.cells if c.cell_type == "code"]
    assert any("import numpy as np" in s for s in sources)  # the answers read np
    assert not any("BindingPanel(" in s or "weight_report" in s for s in sources)
    assert len(sources) < len([c for c in release.cells if c.cell_type == "code"]) - 10
