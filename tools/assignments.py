"""Turn the course notebooks into an nbgrader course, and run a class through it.

Usage: ``python tools/assignments.py OUT [NOTEBOOK ...] [--exchange DIR] [--course-id ID]`` (``make
assignments`` writes ``assignments/``; docs/teaching.md runs a class through it).

Each notebook ``notebooks/NN_topic.ipynb`` becomes the nbgrader assignment ``NN_topic``. Each
exercise (a stub cell tagged ``exercise`` followed by its folded solution cell, tagged
``solution``) becomes, in place of those two:

* an **answer cell** ``<name>-answer`` (nbgrader ``solution``) built from the stub with the
  solution inside ``### BEGIN SOLUTION`` / ``### END SOLUTION``, which ``generate_assignment``
  replaces by ``# YOUR CODE HERE`` and ``raise NotImplementedError()`` in the release. For a
  function the region is the function's body, so the released cell keeps the stub's
  ``def name(args):`` line and docstring (the solution's own helper statements, imports and
  constants, go at the start of the body); for a value (a prediction, GLSL source) the stub's
  ``name = ...`` line stays and the region follows it;
* a locked **grade cell** ``<name>-check`` worth the exercise's points (by difficulty:
  :func:`points`). The autograder never runs it: tools/isolated_autograde.py grades the answer
  cell's source alone, in a fresh subprocess, on hidden cases of a fresh seed
  (:func:`skinlab.course.grading.grade_answer`), and writes the points earned and the reason
  as the cell's output, which nbgrader records as partial credit. In the student's copy the
  cell runs the notebook's own check, which only helps (a prediction's would give the answer
  away, so a prediction's grade cell holds only its note);
* for a prediction or a derivation, a **manually graded** markdown cell ``<name>-explain``
  ("explain why", :data:`EXPLAIN_POINTS`), whose model answer is the solution region;
* for a prediction, its **reveal cell** (the code cell right after the solution, which computes
  the answer) is left out of the graded copy, a short note in its place.

Every other cell is kept as it is, after a note at the top on what the graded copy changes.
:func:`make_assignments` writes ``source/`` and ``release/`` with nbgrader's Python API in this
process; :func:`completed_notebook` fills a released notebook in with the solutions, as a
student would. The class cycle runs through nbgrader's own exchange, in this process:
:func:`release` (``release_assignment``), :func:`fetch` and :func:`submit` (each as a student),
:func:`collect`, :func:`autograde`, :func:`generate_feedback` and :func:`export_grades` (the
CSV ``nbgrader export`` writes).
"""

from __future__ import annotations

import ast
import contextlib
import os
import re
import shutil
import sys
import textwrap
import warnings
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell

TOOLS = Path(__file__).resolve().parent
if str(TOOLS) not in sys.path:
    sys.path.insert(0, str(TOOLS))
import isolated_autograde  # noqa: E402
from isolated_autograde import ANSWER, CHECK  # noqa: E402

from skinlab.course.grading import POINTS, TIMEOUT  # noqa: E402
from skinlab.course.registry import EXERCISES  # noqa: E402

ROOT = TOOLS.parent
NOTEBOOKS = ROOT / "notebooks"
COURSE_ID = "skinlab"
"""nbgrader's course id of the course (``CourseDirectory.course_id``, the exchange's folder)."""
BEGIN, END = "### BEGIN SOLUTION", "### END SOLUTION"
STUB = ("# YOUR CODE HERE", "raise NotImplementedError()")
"""The lines nbgrader writes in place of a code solution region (``ClearSolutions.code_stub``)."""
TEXT_STUB = "YOUR ANSWER HERE"
"""The line nbgrader writes in place of a markdown solution region (``ClearSolutions.text_stub``)."""
GRADE_TIMEOUT = TIMEOUT
"""Seconds one exercise's answer may run in its grading subprocess (``IsolatedGrades.timeout``): the grader's."""
EXPLAIN_SUFFIX = "-explain"
EXPLAINED_KINDS = frozenset({"predict", "derivation"})
"""The exercise kinds that get a manually graded "explain why" cell."""
EXPLAIN_POINTS = 1.0
"""Points of each "explain why" cell, graded by hand in nbgrader's formgrader."""
EXPLAIN = {
    "product_angle": (
        "Why does $z_1 z_2$ point at that angle, and why do the lengths 2 and 0.5 not change it? Two or three "
        "sentences.",
        "In polar form lengths multiply and angles add: 150° + 120° = 270°, the direction of −90°. The lengths "
        "multiply to 1 and set only how far from 0 the product lies, never its direction.",
    ),
    "rotation_angle": (
        "Why is the angle *twice* the angle that $|(x, y, z)|$ and $|s|$ give, and why must $-q$ give the same "
        "angle as $q$?",
        "q = (cos θ/2, sin θ/2 n) holds the half angle, so atan2(|(x, y, z)|, |s|) is θ/2, and the sandwich "
        "q (0, v) q* applies q twice, turning v by θ. (−q)(0, v)(−q)* = q (0, v) q*: the same rotation, so the "
        "same angle; |s| folds −q's half angle π − θ/2 back to θ/2, keeping the result in [0, π].",
    ),
    "winning_bone": (
        "Why does that bone win, although the vertex sits close to the joint where the hand begins? Say which "
        "distance each bone measures.",
        "A bone's weight follows the distance to its segment, not to a joint: the vertex is 0.5 from the arm's "
        "segment (its nearest point (0, 1.8, 0) lies inside it) and about 0.54 from the hand's nearest point, the "
        "hand's head (0, 2, 0). The nearer segment, the arm's, gets the larger weight (1/d² with exponent 2).",
    ),
    "slerp_midpoint": (
        "Why is halfway not +150°? Use the sign of $q_0 \\cdot q_1$.",
        "The 300° turn is q1 = (cos 150°, sin 150° ŷ), and q0 · q1 = cos 150° < 0. −q1 is the same rotation, a "
        "turn of −60°, and slerp takes the shorter arc, towards −q1: halfway is −30°.",
    ),
    "larger_frame_ms": (
        "Why may you extend the fitted line to a model twice the largest one measured, and what could make the "
        "real frame time differ?",
        "The thesis's times lie on a line, fixed + per vertex · n (11.87 ms + 0.712 ms per 1000 vertices), so "
        "140,820 vertices give about 112 ms. Extending it assumes the cost stays linear beyond the measured range; "
        "caches that no longer hold the model, memory bandwidth or another limit of the frame (pixels, the driver) "
        "could bend the line there.",
    ),
}
"""Prediction or derivation -> (the "explain why" prompt, the model answer the grader sees)."""
GRADED_NOTE = "# Graded after you hand in: your answer cell alone, in a fresh process, on hidden cases."
RELEASE_NOTE = """\
**The graded copy.** This is the assignment version of the notebook. Write each answer in its
answer cell (`# YOUR CODE HERE`, then remove `raise NotImplementedError()`). The locked cell
after a function's answer runs the notebook's own check, which is there to help you learn; the
grade comes later, after you hand in: each answer cell is run alone, in a fresh process, on cases
you do not see, and code anywhere else in the notebook is not run at all. A prediction is graded
as you hand it in, so nothing in this copy checks it, and the cell that computes its answer is
left out. The "Explain why" cells are read and graded by hand. Solutions are not in this copy."""
REVEAL_NOTE = (
    "*The cell that computes this prediction's answer is left out of the graded copy: your prediction is graded "
    "as you hand it in. The course notebook has the cell.*"
)
CONFIG = '''"""nbgrader configuration of the skinlab course (written by skinlab's tools/assignments.py).

Autograding runs no notebook: IsolatedGrades (isolated_autograde.py, beside this file) grades each
answer cell alone in a fresh subprocess on hidden cases and writes its grade cell's output.
"""

import sys
from pathlib import Path

from nbconvert.preprocessors import ClearMetadataPreprocessor
from nbgrader.preprocessors import AssignLatePenalties, CheckCellMetadata, LimitOutput, SaveAutoGrades

_here = str(Path(__file__).resolve().parent)
if _here not in sys.path:
    sys.path.insert(0, _here)
from isolated_autograde import IsolatedGrades  # noqa: E402

c = get_config()  # noqa: F821
c.CourseDirectory.course_id = {course_id!r}
c.ClearSolutions.code_stub = {code_stub!r}
c.ClearSolutions.text_stub = {text_stub!r}
c.IsolatedGrades.timeout = {timeout!r}  # seconds one answer may run in its grading subprocess
c.Autograde.autograde_preprocessors = [
    IsolatedGrades,
    ClearMetadataPreprocessor,
    LimitOutput,
    SaveAutoGrades,
    AssignLatePenalties,
    CheckCellMetadata,
]
'''
"""The course's ``nbgrader_config.py`` (:func:`course_config` fills it in)."""


def course_config(course_id: str = COURSE_ID, timeout: float = GRADE_TIMEOUT, exchange: Path | None = None) -> str:
    """The text of the course's ``nbgrader_config.py``.

    Parameters
    ----------
    course_id : str
        nbgrader's course id.
    timeout : float
        Seconds one exercise's answer may run when it is graded.
    exchange : pathlib.Path, optional
        The exchange's root folder (``Exchange.root``); default nbgrader's
        (``/usr/local/share/nbgrader/exchange``).
    """
    text = CONFIG.format(
        course_id=course_id, code_stub={"python": "\n".join(STUB)}, text_stub=TEXT_STUB, timeout=float(timeout)
    )
    return text if exchange is None else text + f"c.Exchange.root = {str(exchange)!r}\n"


def points(name: str) -> float:
    """The points of exercise ``name``'s grade cell: skinlab's grader's table, by difficulty."""
    return float(POINTS[name])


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


def _grading(grade_id: str, *, grade: bool, solution: bool, worth: float = 0) -> dict:
    fields = {"grade": grade, "grade_id": grade_id, "locked": not solution, "schema_version": 3, "solution": solution}
    if grade:
        fields["points"] = worth
    return {"nbgrader": fields}


def _grade_cell(name: str, call: str):
    """The locked grade cell of exercise ``name``: what it says to the student, the checker's ``call`` or none.

    Its source is never run by the autograder (tools/isolated_autograde.py grades the answer cell
    alone); in the student's copy it runs the notebook's own check, which only helps, except
    for a prediction, whose check would give the answer away.
    """
    kind = EXERCISES[name].kind
    lines = [GRADED_NOTE]
    if kind != "predict":
        lines += ["# The notebook's own check, to help you now:", call]
    metadata = _grading(f"{name}{CHECK}", grade=True, solution=False, worth=points(name))
    return new_code_cell("\n".join(lines), id=f"{name}{CHECK}", metadata=metadata)


def _explain_cell(name: str):
    """The manually graded markdown cell "explain why" of a prediction or derivation ``name``."""
    prompt, model = EXPLAIN[name]
    worth = f"{EXPLAIN_POINTS:g} point{'' if EXPLAIN_POINTS == 1 else 's'}"
    source = "\n".join([f"**Explain why** ({worth}, graded by hand). {prompt}", "", BEGIN, model, END])
    metadata = _grading(f"{name}{EXPLAIN_SUFFIX}", grade=True, solution=True, worth=EXPLAIN_POINTS)
    return new_markdown_cell(source, id=f"{name}{EXPLAIN_SUFFIX}", metadata=metadata)


def _exercise_cells(stub, solution, where: str) -> tuple[str, list]:
    """The exercise's name and the cells that replace its stub and solution cells in ``source/``."""
    answer = answer_source(stub.source, solution.source, where)
    name = _split(stub.source, where)[2]
    if name not in EXERCISES:
        raise ValueError(f"{where}: {name!r} is not an exercise of skinlab.course.registry.EXERCISES")
    call = "\n".join(stub.source.splitlines()[ast.parse(stub.source).body[-1].lineno - 1 :]).strip()
    metadata = _grading(f"{name}{ANSWER}", grade=False, solution=True)
    cells = [new_code_cell(answer, id=f"{name}{ANSWER}", metadata=metadata), _grade_cell(name, call)]
    if EXERCISES[name].kind in EXPLAINED_KINDS:
        cells.append(_explain_cell(name))
    return name, cells


def source_notebook(path: Path):
    """The nbgrader source version of the course notebook ``path`` (see the module docstring).

    Raises
    ------
    ValueError
        A solution cell without its exercise cell just before it, a pair :func:`answer_source`
        cannot join, an exercise the registry does not list, or a prediction without its reveal
        cell (a code cell) just after its solution; the message names the notebook and the cell.
    """
    notebook = nbformat.read(path, as_version=4)
    cells, stub, reveal = [new_markdown_cell(RELEASE_NOTE, id="graded-copy")], None, None
    for index, cell in enumerate(notebook.cells):
        where = f"{path.name} cell {index}"
        if reveal is not None:
            if cell.cell_type != "code":
                raise ValueError(f"{where}: the prediction {reveal!r} has no reveal cell (code) after its solution")
            cells.append(new_markdown_cell(REVEAL_NOTE, id=f"{reveal}-reveal-left-out"))
            reveal = None
        elif "exercise" in _tags(cell):
            stub = cell
        elif "solution" in _tags(cell):
            if stub is None:
                raise ValueError(f"{where}: a solution cell without its exercise cell before it")
            name, exercise = _exercise_cells(stub, cell, where)
            cells += exercise
            stub, reveal = None, name if EXERCISES[name].kind == "predict" else None
        else:
            cells.append(cell)
    if reveal is not None:
        raise ValueError(f"{path.name}: the prediction {reveal!r} has no reveal cell after its solution")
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
        NotImplementedError()`` pair (``YOUR ANSWER HERE`` in an "explain why" cell) replaced
        by the lines of the matching solution region (for a prediction: the predicted value
        under the stub's ``name = ...``).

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
        stub = list(STUB) if cell.cell_type == "code" else [TEXT_STUB]
        regions, lines, filled = list(solutions[grading["grade_id"]]), cell.source.splitlines(), []
        while lines:
            if [line.strip() for line in lines[: len(stub)]] == stub and regions:
                filled += regions.pop(0)
                lines = lines[len(stub) :]
            else:
                filled.append(lines.pop(0))
        if regions or stub[-1] in "\n".join(filled):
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


def _course(course: Path, assignment: str = "*", student: str = "*"):
    """The course's nbgrader configuration and a course directory of ``assignment`` and ``student`` (globs)."""
    from nbgrader.coursedir import CourseDirectory
    from traitlets.config.loader import PyFileConfigLoader

    config = PyFileConfigLoader("nbgrader_config.py", path=str(course)).load_config()
    return config, CourseDirectory(config=config, root=str(course), assignment_id=assignment, student_id=student)


def _convert(converter, config, coursedir) -> None:
    converter = converter(coursedir=coursedir, config=config)
    converter.force = True
    with _nbgrader_environment():
        converter.start()


def _api(course: Path, check_owner: bool = True):
    """nbgrader's high-level API (``NbGraderAPI``) on the course directory ``course``.

    ``check_owner`` is ``ExchangeCollect.check_owner``: whether collecting warns of a submission
    whose files another user owns than the student it names.
    """
    from nbgrader.apps import NbGraderAPI

    config, coursedir = _course(course)
    config.ExchangeCollect.check_owner = check_owner
    return NbGraderAPI(coursedir=coursedir, config=config)


def _succeeded(result: dict, what: str) -> None:
    """Raise RuntimeError with nbgrader's log when ``result`` (an ``NbGraderAPI`` call's) failed."""
    if not result["success"]:
        raise RuntimeError(f"nbgrader {what} failed:\n{result.get('error', '')}\n{result.get('log', '')}")


def make_assignments(
    out: Path, names=None, *, course_id: str = COURSE_ID, exchange: Path | None = None, timeout: float = GRADE_TIMEOUT
) -> list[str]:
    """Write the nbgrader course to ``out``: ``source/``, and ``release/`` by nbgrader's ``generate_assignment``.

    Parameters
    ----------
    out : pathlib.Path
        The nbgrader course directory (replaced if it exists). It gets ``nbgrader_config.py``
        (:func:`course_config`) and, beside it, the autograde step ``isolated_autograde.py``.
    names : sequence of str, optional
        Notebook stems (``"01_complex_numbers"``); default every notebook of the course.
    course_id : str
        nbgrader's course id.
    exchange : pathlib.Path, optional
        The exchange's root folder, for :func:`release` and :func:`collect`; default nbgrader's.
    timeout : float
        Seconds one exercise's answer may run when it is graded.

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
    (out / "nbgrader_config.py").write_text(course_config(course_id, timeout, exchange))
    shutil.copy(isolated_autograde.__file__, out / "isolated_autograde.py")
    for name in names:
        folder = out / "source" / name
        folder.mkdir(parents=True)
        nbformat.write(source_notebook(NOTEBOOKS / f"{name}.ipynb"), folder / f"{name}.ipynb")
    _convert(GenerateAssignment, *_course(out))
    return names


def release(course: Path, names) -> None:
    """``nbgrader release_assignment`` of each assignment ``names`` of ``course`` into its exchange."""
    api = _api(course)
    for name in names:
        _succeeded(api.release_assignment(name), f"release_assignment {name}")


def _as_student(exchange: Path, course_id: str, student: str, home: Path, assignment: str) -> dict:
    """What the exchange's student commands take: the student's own configuration, course folder and identity."""
    from nbgrader.auth import Authenticator
    from nbgrader.coursedir import CourseDirectory
    from traitlets.config import Config

    config = Config()
    config.Exchange.root = str(exchange)
    config.Exchange.assignment_dir = str(home)
    config.Exchange.cache = str(home / ".nbgrader_cache")
    config.CourseDirectory.course_id = course_id
    coursedir = CourseDirectory(config=config, root=str(home), assignment_id=assignment, student_id=student)
    return {"coursedir": coursedir, "authenticator": Authenticator(config=config), "config": config}


def fetch(exchange: Path, assignment: str, student: str, home: Path, course_id: str = COURSE_ID) -> Path:
    """``nbgrader fetch_assignment`` as ``student``: the released ``assignment`` copied into ``home``.

    Returns
    -------
    pathlib.Path
        The fetched folder, ``home/assignment``.
    """
    from nbgrader.exchange import ExchangeFactory

    arguments = _as_student(exchange, course_id, student, home, assignment)
    ExchangeFactory(config=arguments["config"]).FetchAssignment(**arguments).start()
    return home / assignment


def submit(exchange: Path, assignment: str, student: str, home: Path, course_id: str = COURSE_ID) -> None:
    """``nbgrader submit`` as ``student``: ``home/assignment`` handed in to the exchange's inbox."""
    from nbgrader.exchange import ExchangeFactory

    arguments = _as_student(exchange, course_id, student, home, assignment)
    ExchangeFactory(config=arguments["config"]).Submit(**arguments).start()


def collect(course: Path, names) -> None:
    """``nbgrader collect`` of each assignment ``names``: the newest submission of each student into ``submitted/``.

    Every submission here belongs to one user of the machine, so nbgrader's check that the
    files' owner is the student is off (on a JupyterHub each student owns their files).
    """
    api = _api(course, check_owner=False)
    for name in names:
        _succeeded(api.collect(name), f"collect {name}")


def autograde(course: Path, student: str = "*") -> dict:
    """``nbgrader autograde`` of the submissions in ``submitted/`` (one run), then each notebook's grades.

    Parameters
    ----------
    course : pathlib.Path
        A course directory written by :func:`make_assignments`.
    student : str
        The student id to grade, or a glob (default every student).

    Returns
    -------
    dict
        Student id -> assignment -> ``{"cells": {grade_id: (score, max_score)}, "score": float,
        "max_score": float, "needs_manual_grade": [grade_id, ...]}`` from nbgrader's gradebook: a
        manually graded cell scores 0 until it is graded by hand, and needs it unless it was
        left blank (nbgrader's rule: an unchanged answer scores 0).
    """
    from nbgrader.api import Gradebook
    from nbgrader.converters import Autograde

    config, coursedir = _course(course, student=student)
    _convert(Autograde, config, coursedir)
    grades = {}
    with Gradebook(coursedir.db_url, coursedir.course_id) as gradebook:
        for folder in sorted((course / "submitted").glob(f"{student}/*")):
            student, assignment = folder.parent.name, folder.name
            graded = gradebook.find_submission_notebook(assignment, assignment, student)
            grades.setdefault(student, {})[assignment] = {
                "cells": {grade.name: (grade.score, grade.max_score) for grade in graded.grades},
                "score": graded.score,
                "max_score": graded.max_score,
                "needs_manual_grade": sorted(grade.name for grade in graded.grades if grade.needs_manual_grade),
            }
    return grades


def generate_feedback(course: Path, names) -> list[Path]:
    """``nbgrader generate_feedback`` of each assignment ``names``: one HTML page per student and notebook.

    Returns
    -------
    list of pathlib.Path
        The pages written, ``feedback/<student>/<assignment>/<assignment>.html``.
    """
    api = _api(course)
    for name in names:
        with _nbgrader_environment():
            _succeeded(api.generate_feedback(name), f"generate_feedback {name}")
    return sorted(p for name in names for p in (course / "feedback").glob(f"*/{name}/*.html"))


def export_grades(course: Path, path: Path) -> Path:
    """``nbgrader export``: every student's score in every assignment as the CSV an LMS imports, written to ``path``."""
    from nbgrader.api import Gradebook
    from nbgrader.plugins import CsvExportPlugin

    config, coursedir = _course(course)
    temporary = path.with_name(f".{path.name}.part")
    with Gradebook(coursedir.db_url, coursedir.course_id) as gradebook:
        CsvExportPlugin(to=str(temporary), config=config).export(gradebook)
    temporary.replace(path)
    return path


def main(argv: list[str] | None = None) -> None:
    """Command line: ``python tools/assignments.py OUT [NOTEBOOK ...] [--exchange DIR] [--course-id ID]``."""
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="the nbgrader course directory to write (replaced)")
    parser.add_argument("notebooks", nargs="*", help="notebook stems (default every notebook)")
    parser.add_argument("--exchange", type=Path, help="the exchange's root folder (default nbgrader's)")
    parser.add_argument("--course-id", default=COURSE_ID, help=f"nbgrader's course id (default {COURSE_ID})")
    args = parser.parse_args(argv)
    exchange = args.exchange.resolve() if args.exchange else None
    for assignment in make_assignments(args.out.resolve(), args.notebooks, course_id=args.course_id, exchange=exchange):
        print(f"{assignment}: source and release written")


if __name__ == "__main__":
    main()
