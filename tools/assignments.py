"""Turn the course notebooks into an nbgrader course: ``source/`` with solution regions, ``release/``.

Usage: ``python tools/assignments.py OUT [NOTEBOOK ...]`` (``make assignments`` writes ``assignments/``).

Each notebook ``notebooks/NN_topic.ipynb`` becomes the nbgrader assignment ``NN_topic``. Each
exercise (a stub cell tagged ``exercise`` followed by its folded solution cell, tagged
``solution``) becomes two cells in place of those two:

* an **answer cell** (nbgrader ``solution``) built from the stub with the solution inside
  ``### BEGIN SOLUTION`` / ``### END SOLUTION``, which ``generate_assignment`` replaces by
  ``# YOUR CODE HERE`` and ``raise NotImplementedError()`` in the release. For a function the
  region is the function's body, so the released cell keeps the stub's ``def name(args):``
  line and docstring (the solution's own helper statements, imports and constants, go at the
  start of the body); for a value (a prediction, GLSL source) the stub's ``name = ...`` line
  stays and the region follows it;
* a **graded test cell** (nbgrader ``grade``, locked, one point): the notebook's own
  ``check_<name>(...)`` call, raising ``AssertionError`` when the checker says ✗ or ○.

So nbgrader grades with the same checkers as the notebooks, forbidden shortcuts included. Every
other cell is kept as it is. :func:`make_assignments` writes ``source/`` and generates
``release/`` with nbgrader's Python API in this process; :func:`completed_notebook` fills a
released notebook in with the solutions, as a student would; :func:`autograde` grades any
number of submissions with one nbgrader ``autograde`` run.
"""

from __future__ import annotations

import ast
import contextlib
import os
import re
import shutil
import sys
import textwrap
import time
import warnings
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"
STUB = ("# YOUR CODE HERE", "raise NotImplementedError()")
"""The lines nbgrader writes in place of a solution region (``ClearSolutions.code_stub``)."""
CELL_TIMEOUT = 300
"""Seconds a cell may run under autograde (nbgrader's ``Execute.timeout``) before it is interrupted."""
CONFIG = f'''"""nbgrader configuration of the skinlab course (written by skinlab's tools/assignments.py)."""

import time
from queue import Empty

from nbgrader.preprocessors import (
    AssignLatePenalties,
    CheckCellMetadata,
    Execute,
    IgnorePattern,
    LimitOutput,
    SaveAutoGrades,
)
from nbconvert.preprocessors import ClearMetadataPreprocessor


class SlicedExecute(Execute):
    """nbgrader's Execute polling the kernel's replies in 1 s slices.

    With ipykernel 7 a reply that has arrived is sometimes returned only when the whole cell
    timeout expires (jupyter/nbclient#312), which stalls a notebook with widgets for the full
    timeout; polling in short slices up to the same deadline sees it (as skinlab's
    tests/notebook_client.py does).
    """

    async def async_start_new_kernel_client(self):
        client = await super().async_start_new_kernel_client()
        get_msg = client.shell_channel.get_msg

        async def sliced_get_msg(timeout=None):
            deadline = None if timeout is None else time.monotonic() + timeout
            while True:
                remaining = 1.0 if deadline is None else min(1.0, max(0.0, deadline - time.monotonic()))
                try:
                    return await get_msg(timeout=remaining)
                except Empty:
                    if deadline is not None and time.monotonic() >= deadline:
                        raise

        client.shell_channel.get_msg = sliced_get_msg
        return client


c = get_config()  # noqa: F821
c.CourseDirectory.course_id = "skinlab"
c.ClearSolutions.code_stub = {{"python": {chr(10).join(STUB)!r}}}
c.Execute.timeout = {CELL_TIMEOUT}  # seconds per cell before nbgrader interrupts it, as skinlab's notebook tests allow
c.Execute.startup_timeout = 120  # seconds for a kernel to start on a loaded machine
c.Autograde.autograde_preprocessors = [
    SlicedExecute,
    IgnorePattern,
    ClearMetadataPreprocessor,
    LimitOutput,
    SaveAutoGrades,
    AssignLatePenalties,
    CheckCellMetadata,
]
'''


def _tags(cell) -> list[str]:
    return cell.get("metadata", {}).get("tags", [])


def _split(source: str, where: str) -> tuple[list[str], list[ast.stmt], str]:
    """A stub's or solution's (lines, statements before the check call, the exercise's name).

    The cell's last statement must be a ``<module>.check_<name>(...)`` call.
    """
    body = ast.parse(source).body
    check = body[-1].value if body and isinstance(body[-1], ast.Expr) else None
    called = check.func if isinstance(check, ast.Call) else None
    if not (isinstance(called, ast.Attribute) and called.attr.startswith("check_")):
        raise ValueError(f"{where}: the cell's last statement is not a check_<name>(...) call")
    return source.splitlines(), body[:-1], called.attr.removeprefix("check_")


def _text(lines: list[str], first: ast.stmt, last: ast.stmt) -> str:
    """The source lines from statement ``first`` to statement ``last``, decorators and all."""
    start = min([first.lineno, *(d.lineno for d in getattr(first, "decorator_list", ()))])
    return "\n".join(lines[start - 1 : last.end_lineno])


def _docstring(function: ast.FunctionDef) -> ast.stmt | None:
    head = function.body[0]
    is_text = isinstance(head, ast.Expr) and isinstance(head.value, ast.Constant) and isinstance(head.value.value, str)
    return head if is_text else None


def _function_answer(
    stub_lines: list[str], stub: ast.FunctionDef, lines: list[str], statements: list[ast.stmt], where: str
) -> str:
    """The answer cell of a function exercise (see :func:`answer_source`)."""
    functions = [s for s in statements if isinstance(s, ast.FunctionDef) and s.name == stub.name]
    if len(functions) != 1 or ast.dump(functions[0].args) != ast.dump(stub.args):
        raise ValueError(f"{where}: expected one `def {stub.name}` with the stub's signature")
    function = functions[0]
    docstring = _docstring(stub)
    first = min([stub.lineno, *(d.lineno for d in stub.decorator_list)])
    keep = stub_lines[first - 1 : docstring.end_lineno if docstring else stub.body[0].lineno - 1]
    indent = re.match(r"\s*", stub_lines[stub.body[0].lineno - 1]).group(0)
    body = function.body[1:] if _docstring(function) and len(function.body) > 1 else function.body
    helpers = [s for s in statements if s is not function]
    parts = [_text(lines, s, s) for s in helpers] + [textwrap.dedent(_text(lines, body[0], body[-1]))]
    answer = "\n".join([*keep, indent + BEGIN, *(textwrap.indent(p, indent) for p in parts), indent + END])
    moved = ast.parse(answer).body[0].body[1 if docstring else 0 :]
    if [ast.dump(s) for s in moved] != [ast.dump(s) for s in [*helpers, *body]]:
        raise ValueError(f"{where}: its statements change when moved into the body of {stub.name}")
    return answer


def answer_source(stub: str, solution: str, where: str = "cell") -> str:
    """The nbgrader answer cell of one exercise: the stub with the solution in a solution region.

    Parameters
    ----------
    stub : str
        The exercise cell: ``def name(args):`` with a docstring and ``...``, or ``name = ...``,
        then the ``check_<name>(name)`` call.
    solution : str
        The solution cell: a ``# Solution`` comment, definitions, the same check call.
    where : str
        The place named in errors (notebook and cell).

    Returns
    -------
    str
        For a function, the stub's ``def`` line and docstring, then the solution's helper
        statements and the function's body (the solution's own docstring dropped), between the
        region's markers indented as the body; for a value, the stub's statements, then the
        solution's between the markers. The check call is left out (it becomes the test cell).

    Raises
    ------
    ValueError
        The stub is not one function definition or assignment, the two cells check different
        exercises, or the solution does not define the stub's function with the stub's signature.
    """
    stub_lines, stub_body, name = _split(stub, f"{where} (exercise)")
    solution_lines, solution_body, solved = _split(solution, f"{where} (solution)")
    if solved != name:
        raise ValueError(f"{where}: the exercise checks {name!r}, its solution {solved!r}")
    if not stub_body:
        raise ValueError(f"{where} (exercise): no stub before the check call")
    head = stub_body[0]
    if isinstance(head, ast.FunctionDef) and head.name == name and len(stub_body) == 1:
        return _function_answer(stub_lines, head, solution_lines, solution_body, f"{where} (solution)")
    if all(isinstance(s, ast.Assign) for s in stub_body) and any(
        isinstance(t, ast.Name) and t.id == name for s in stub_body for t in s.targets
    ):
        given = _text(stub_lines, stub_body[0], stub_body[-1])
        answer = _text(solution_lines, solution_body[0], solution_body[-1]) if solution_body else ""
        return "\n".join([given, BEGIN, answer, END])
    raise ValueError(f"{where} (exercise): expected `def {name}(...)` or `{name} = ...` before the check call")


def _grading(grade_id: str, grade: bool, solution: bool) -> dict:
    fields = {"grade": grade, "grade_id": grade_id, "locked": not solution, "schema_version": 3, "solution": solution}
    if grade:
        fields["points"] = 1
    return {"nbgrader": fields}


def source_notebook(path: Path):
    """The nbgrader source version of the course notebook ``path`` (see the module docstring).

    Raises
    ------
    ValueError
        A solution cell without its exercise cell just before it, or a pair
        :func:`answer_source` cannot join; the message names the notebook and the cell.
    """
    notebook = nbformat.read(path, as_version=4)
    cells, stub = [], None
    for index, cell in enumerate(notebook.cells):
        where = f"{path.name} cell {index}"
        if "exercise" in _tags(cell):
            stub = cell
            continue
        if "solution" not in _tags(cell):
            cells.append(cell)
            continue
        if stub is None:
            raise ValueError(f"{where}: a solution cell without its exercise cell before it")
        answer = answer_source(stub.source, cell.source, where)
        name = _split(stub.source, where)[2]
        call = stub.source.splitlines()[ast.parse(stub.source).body[-1].lineno - 1 :]
        cells.append(
            new_code_cell(answer, id=f"{name}-answer", metadata=_grading(f"{name}-answer", grade=False, solution=True))
        )
        cells.append(
            new_code_cell(
                f"if not {chr(10).join(call).strip()}:\n"
                f'    raise AssertionError("{name}: the checker\'s report above says what is missing")',
                id=f"{name}-check",
                metadata=_grading(f"{name}-check", grade=True, solution=False),
            )
        )
        stub = None
    notebook.cells = cells
    return notebook


def _regions(source: str) -> list[list[str]]:
    """The lines inside each ``### BEGIN SOLUTION`` ... ``### END SOLUTION`` region of ``source``."""
    regions, inside = [], None
    for line in source.splitlines():
        if line.strip() == BEGIN:
            inside = []
        elif line.strip() == END:
            regions.append(inside)
            inside = None
        elif inside is not None:
            inside.append(line)
    return regions


def completed_notebook(release: Path, source: Path):
    """The released notebook ``release`` completed as a student would: each stub replaced by the solution.

    Parameters
    ----------
    release : pathlib.Path
        A notebook of ``release/`` (nbgrader's stubs in its answer cells).
    source : pathlib.Path
        The same assignment's notebook in ``source/`` (the solution regions).

    Returns
    -------
    nbformat.NotebookNode
        ``release`` with, in every answer cell, each ``# YOUR CODE HERE`` / ``raise
        NotImplementedError()`` pair replaced by the lines of the matching solution region
        (for a prediction: the predicted value under the stub's ``name = ...``).

    Raises
    ------
    ValueError
        An answer cell whose stubs do not match the source's regions one to one.
    """
    solutions = {
        cell.metadata.nbgrader.grade_id: _regions(cell.source)
        for cell in nbformat.read(source, as_version=4).cells
        if cell.get("metadata", {}).get("nbgrader", {}).get("solution")
    }
    notebook = nbformat.read(release, as_version=4)
    for cell in notebook.cells:
        grading = cell.get("metadata", {}).get("nbgrader", {})
        if not grading.get("solution"):
            continue
        regions, lines, filled = list(solutions[grading["grade_id"]]), cell.source.splitlines(), []
        while lines:
            if [line.strip() for line in lines[:2]] == list(STUB) and regions:
                filled += regions.pop(0)
                lines = lines[2:]
            else:
                filled.append(lines.pop(0))
        if regions or STUB[1] in "\n".join(filled):
            raise ValueError(f"{release.name}, {grading['grade_id']}: its stubs do not match the source's regions")
        cell.source = "\n".join(filled)
    return notebook


@contextlib.contextmanager
def _nbgrader_environment():
    """Where nbgrader runs: its environment's ``bin`` folder first on ``PATH``, its gradebook's warnings off.

    nbgrader runs the ``alembic`` command of its own environment when it creates the gradebook,
    and its gradebook (nbgrader 0.9.6 on SQLAlchemy 2) warns ``SAWarning: Object of type
    <SubmittedAssignment> not in session`` while it autogrades, about its own session handling.
    """
    from sqlalchemy.exc import SAWarning

    path = os.environ.get("PATH", "")
    os.environ["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), path])
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", category=SAWarning, module=r"nbgrader\.")
            yield
    finally:
        os.environ["PATH"] = path


def _course(course: Path):
    """The course's nbgrader configuration and a course directory matching every assignment and student."""
    from nbgrader.coursedir import CourseDirectory
    from traitlets.config.loader import PyFileConfigLoader

    config = PyFileConfigLoader("nbgrader_config.py", path=str(course)).load_config()
    return config, CourseDirectory(config=config, root=str(course), assignment_id="*", student_id="*")


def _convert(converter, config, coursedir) -> None:
    converter = converter(coursedir=coursedir, config=config)
    converter.force = True
    with _nbgrader_environment():
        converter.start()


def _cpu_seconds() -> float:
    """Processor time (user and system) of this process and of its finished children, such as kernels.

    Windows counts no children's time (``os.times``): there it is this process's alone.
    """
    times = os.times()
    return times.user + times.system + times.children_user + times.children_system


def make_assignments(out: Path, names=None) -> list[str]:
    """Write the nbgrader course to ``out``: ``source/``, and ``release/`` by nbgrader's ``generate_assignment``.

    Parameters
    ----------
    out : pathlib.Path
        The nbgrader course directory (replaced if it exists).
    names : sequence of str, optional
        Notebook stems (``"01_complex_numbers"``); default every notebook of the course.

    Returns
    -------
    list of str
        The assignments written, one per notebook.
    """
    from nbgrader.converters import GenerateAssignment

    names = sorted(p.stem for p in NOTEBOOKS.glob("*.ipynb")) if not names else list(names)
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    (out / "nbgrader_config.py").write_text(CONFIG)
    for name in names:
        folder = out / "source" / name
        folder.mkdir(parents=True)
        nbformat.write(source_notebook(NOTEBOOKS / f"{name}.ipynb"), folder / f"{name}.ipynb")
    _convert(GenerateAssignment, *_course(out))
    return names


def autograde(course: Path, submissions: dict) -> dict:
    """Hand notebooks in as students and grade them all with one nbgrader ``autograde`` run.

    The run grades every notebook in ``submitted/`` of the students in ``submissions`` (other
    students' folders are left alone).

    Parameters
    ----------
    course : pathlib.Path
        A course directory written by :func:`make_assignments`.
    submissions : dict
        Student id -> {assignment (notebook stem) -> path of the notebook handed in}.

    Returns
    -------
    dict
        Student id -> assignment -> ``{"cells": {grade_id: (score, max_score)}, "score": float,
        "max_score": float, "seconds": float, "cpu_seconds": float}`` from nbgrader's gradebook;
        ``seconds`` is the wall time nbgrader spent on that notebook (sanitising and executing
        it), ``cpu_seconds`` the processor time of this process and of the notebook's kernel in
        that time (which, unlike the wall time, other work on the machine hardly changes).
    """
    from nbgrader.api import Gradebook
    from nbgrader.converters import Autograde

    seconds = {}

    class TimedAutograde(Autograde):
        def convert_single_notebook(self, notebook_filename):
            started, cpu = time.perf_counter(), _cpu_seconds()
            super().convert_single_notebook(notebook_filename)
            path = Path(notebook_filename)
            seconds[path.parents[1].name, path.parent.name] = (time.perf_counter() - started, _cpu_seconds() - cpu)

    for student, notebooks in submissions.items():
        for assignment, notebook in notebooks.items():
            folder = course / "submitted" / student / assignment
            folder.mkdir(parents=True, exist_ok=True)
            shutil.copy(notebook, folder / f"{assignment}.ipynb")
    config, coursedir = _course(course)
    others = sorted({p.name for p in (course / "submitted").iterdir()} - set(submissions))
    coursedir.student_id_exclude = ",".join(others)
    _convert(TimedAutograde, config, coursedir)
    grades = {}
    with Gradebook(coursedir.db_url, coursedir.course_id) as gradebook:
        for student, notebooks in submissions.items():
            for assignment in notebooks:
                graded = gradebook.find_submission_notebook(assignment, assignment, student)
                grades.setdefault(student, {})[assignment] = {
                    "cells": {grade.name: (grade.score, grade.max_score) for grade in graded.grades},
                    "score": graded.score,
                    "max_score": graded.max_score,
                    "seconds": seconds[student, assignment][0],
                    "cpu_seconds": seconds[student, assignment][1],
                }
    return grades


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for assignment in make_assignments(Path(sys.argv[1]).resolve(), sys.argv[2:]):
        print(f"{assignment}: source and release written")
