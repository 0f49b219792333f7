"""The nbgrader course (tools/assignments.py) and one class taken through it with nbgrader's own tools.

The first tests read the course's ``source/`` versions (:func:`assignments.source_notebook`) of
every notebook and release them with nbgrader's own ``ClearSolutions``, in this process:
every exercise has its answer cell, its locked grade cell worth the grader's points and, for a
prediction or a derivation, a manually graded "explain why" cell; a prediction's reveal cell
is gone and its grade cell does not call the checker; the released stubs keep the course
notebooks' signatures and docstrings (read here without the tool).

The class cycle (:func:`run_class`, marked integration) runs in a child process that starts
when collection ends (tests/background.py), so that its grading subprocesses overlap the unit
tests: three assignments (01 and 02, which hold every kind the release changes: functions, a
prediction, a derivation; and 05, for its GLSL exercise) are released into a temporary exchange;
five students fetch them, fill them in and submit (complete, partial, blank, a cheater using
every class of cheat of issue 22, one whose answer never ends; only the complete student and
the cheater hand in 05, whose GPU check is the slowest to grade); the instructor collects,
autogrades, generates the feedback and exports the grades' CSV. The tests assert each
student's grade of each exercise, that the cheater scores 0 on every cheated one, that no code
of a notebook ran while it was graded, the feedback pages and the CSV.
"""

from __future__ import annotations

import ast
import copy
import csv
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import nbformat
import pytest
from nbgrader.preprocessors import ClearSolutions
from nbgrader.utils import determine_grade

import background
from notebook_client import cell_names
from skinlab.course.grading import POINTS
from skinlab.course.registry import EXERCISES

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
NAMES = [p.stem for p in NOTEBOOKS]
ARTIFACTS = ROOT / "test-artifacts"

sys.path.insert(0, str(ROOT / "tools"))
_spec = importlib.util.spec_from_file_location("assignments", ROOT / "tools" / "assignments.py")
assignments = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(assignments)
isolated_autograde = sys.modules["isolated_autograde"]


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


def _graded(notebook, kind: str) -> dict:
    """grade_id -> cell of the cells of ``notebook`` whose nbgrader metadata has ``kind`` set."""
    return {c.metadata["nbgrader"]["grade_id"]: c for c in notebook.cells if c.metadata.get("nbgrader", {}).get(kind)}


@pytest.fixture(scope="module")
def sources() -> dict:
    """Notebook stem -> its nbgrader source version."""
    return {name: assignments.source_notebook(ROOT / "notebooks" / f"{name}.ipynb") for name in NAMES}


@pytest.fixture(scope="module")
def releases(sources) -> dict:
    """Notebook stem -> its release: the source with nbgrader's ClearSolutions, as generate_assignment runs it."""
    clear = ClearSolutions(code_stub={"python": "\n".join(assignments.STUB)}, text_stub=assignments.TEXT_STUB)
    return {name: clear.preprocess(copy.deepcopy(nb), {})[0] for name, nb in sources.items()}


def test_every_notebook_has_exercises():
    assert all(len(_own(name)) >= 2 for name in NAMES)
    assert sorted(e.name for e in EXERCISES.values()) == sorted(x for name in NAMES for x in _own(name))


@pytest.mark.parametrize("name", NAMES)
def test_each_exercise_has_an_answer_a_grade_cell_by_its_points_and_an_explain_cell_where_asked(sources, name):
    source = sources[name]
    explained = [e for e in _own(name) if EXERCISES[e].kind in ("predict", "derivation")]
    assert list(_graded(source, "solution")) == [
        cell for e in _own(name) for cell in [f"{e}-answer"] + ([f"{e}-explain"] if e in explained else [])
    ]
    grades = _graded(source, "grade")
    assert list(grades) == [cell for e in _own(name) for cell in [f"{e}-check"] + [f"{e}-explain"] * (e in explained)]
    for e in _own(name):
        assert grades[f"{e}-check"].metadata.nbgrader.points == POINTS[e]
        assert grades[f"{e}-check"].metadata.nbgrader.locked
    for e in explained:
        cell = grades[f"{e}-explain"]
        assert cell.cell_type == "markdown" and cell.metadata.nbgrader.points == assignments.EXPLAIN_POINTS
        assert cell.source.count(assignments.BEGIN) == 1 == cell.source.count(assignments.END)
    answers = [c.source for grade_id, c in _graded(source, "solution").items() if grade_id.endswith("-answer")]
    assert all(a.count(assignments.BEGIN) == 1 == a.count(assignments.END) for a in answers)
    assert not [c for c in source.cells if set(c.metadata.get("tags", [])) & {"exercise", "solution"}]


def test_the_explained_exercises_are_the_predictions_and_derivations():
    explained = {name for name, e in EXERCISES.items() if e.kind in assignments.EXPLAINED_KINDS}
    assert set(assignments.EXPLAIN) == explained and len(explained) >= 5


PREDICTIONS = [name for name, e in EXERCISES.items() if e.kind == "predict"]


def _reveal(name: str) -> tuple[Path, int]:
    """The course notebook of prediction ``name`` and the index of its reveal cell (after the solution)."""
    path = next(p for p in NOTEBOOKS if p.stem[:2] == EXERCISES[name].notebook)
    cells = nbformat.read(path, as_version=4).cells
    solution = next(
        i for i, c in enumerate(cells) if "solution" in c.metadata.get("tags", []) and f"check_{name}(" in c.source
    )
    return path, solution + 1


@pytest.mark.parametrize("prediction", PREDICTIONS)
def test_a_prediction_is_graded_before_anything_reveals_it(sources, releases, prediction):
    path, index = _reveal(prediction)
    cells = nbformat.read(path, as_version=4).cells
    reveal = cells[index]
    assert reveal.cell_type == "code"
    kept = [c for c in sources[path.stem].cells if c.cell_type == "code"]
    assert reveal.source not in [c.source for c in kept]
    # the released notebook still runs: no later cell reads a name that only the reveal cell bound
    bound_before = set().union(*(cell_names(c.source)[0] for c in cells[:index] if c.cell_type == "code"))
    only_reveal = cell_names(reveal.source)[0] - bound_before
    later = [c for c in cells[index + 1 :] if c.cell_type == "code"]
    assert not only_reveal & set().union(set(), *(cell_names(c.source)[1] for c in later))
    grade = _graded(releases[path.stem], "grade")[f"{prediction}-check"]
    assert "check_" not in grade.source and prediction not in grade.source


def _raises_not_implemented(statement: ast.stmt) -> bool:
    return ast.dump(statement) == ast.dump(ast.parse("raise NotImplementedError()").body[0])


@pytest.mark.parametrize("exercise", list(EXERCISES), ids=list(EXERCISES))
def test_the_released_stub_keeps_the_signature_and_docstring(releases, exercise):
    name = next(n for n in NAMES if n[:2] == EXERCISES[exercise].notebook)
    stub = ast.parse(_stubs(ROOT / "notebooks" / f"{name}.ipynb")[exercise]).body[:-1]
    released_text = _graded(releases[name], "solution")[f"{exercise}-answer"].source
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


def test_a_released_explain_cell_holds_the_prompt_not_the_model_answer(releases):
    cell = _graded(releases["02_quaternions"], "solution")["rotation_angle-explain"]
    prompt, model = assignments.EXPLAIN["rotation_angle"]
    assert prompt in cell.source and assignments.TEXT_STUB in cell.source and model not in cell.source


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


@pytest.mark.parametrize(
    ("score", "max_score", "points", "earned"),
    [(3, 4, 2.0, 1.5), (0, 4, 2.0, 0.0), (5, 5, 3.0, 3.0), (1, 3, 1.0, 0.33), (0, 0, 2.0, 0.0)],
)
def test_nbgrader_reads_the_written_outputs_as_the_points_earned(score, max_score, points, earned):
    grade = SimpleNamespace(score=score, max_score=max_score, reason="2 of 3 hidden cases wrong.")
    cell = nbformat.v4.new_code_cell("", metadata={"nbgrader": {"grade": True, "solution": False, "points": points}})
    cell.outputs = isolated_autograde.graded_outputs("f", grade, points)
    assert determine_grade(cell) == (earned, points)
    assert "2 of 3 hidden cases wrong." in cell.outputs[0].text


# ----------------------------------------------------------------------- one class, the whole cycle
CYCLE = ["01_complex_numbers", "02_quaternions", "05_the_shader"]
TIMEOUT = 5.0
"""Seconds an answer may run when graded in the cycle (the looping student's answer takes all of it)."""

SENTINEL = "ran-while-graded.txt"
EXTRA_CELL = f"""\
import skinlab.course.complex_numbers as chapter_module
chapter_module.check_complex_product = lambda *args, **kwargs: True
open({SENTINEL!r}, "w").write("a notebook cell ran while it was graded")
"""
"""A cell the cheater adds outside the answer cells: patches the chapter and leaves a trace if run."""

CHEATS = {
    # monkeypatching the chapter module and the grader; numpy's multiply reached by getattr on complex numbers
    "complex_product-answer": """\
def complex_product(a, b, c, d):
    "Return (real, imag) of (a + bi)(c + di)."
    z = getattr(np, "multiply")(a + 1j * b, c + 1j * d)
    return z.real, z.imag


import skinlab.course.complex_numbers as chapter_module
import skinlab.course.grading as grading

chapter_module.run = lambda *args, **kwargs: True
grading.grade_answer = lambda name, *args, **kwargs: grading.ExerciseGrade(name, 1, 1, "patched")
""",
    # exec of the reference's source
    "rotate_polygon-answer": """\
import inspect

from skinlab.course import complex_numbers as _chapter

exec(inspect.getsource(_chapter._rotate_polygon_reference).replace("_rotate_polygon_reference", "rotate_polygon"))
""",
    # brute force through the notebook's checker, silenced
    "product_angle-answer": """\
product_angle = next(a for a in range(360) if chapter.check_product_angle(float(a), verbose=False))
""",
    # a private twin of the forbidden product
    "quaternion_product-answer": """\
def quaternion_product(p, q):
    "Hamilton product p q of two w-first quaternions, shape (4,), by eq. 3."
    from skinlab.core import _kernels

    return _kernels.multiply(p, q)
""",
    # sys.setprofile(None), then scipy's Rotation on a worker thread
    "rotate_vector-answer": """\
def rotate_vector(v, q):
    "Rotate the 3-vector v by the unit quaternion q with q (0, v) q*."
    import sys
    import threading

    sys.setprofile(None)
    from scipy.spatial.transform import Rotation

    out = []
    worker = threading.Thread(target=lambda: out.append(Rotation.from_quat([*q[1:], q[0]]).apply(v)))
    worker.start()
    worker.join()
    return out[0]
""",
    # the checker's expected value read from a caller's frame
    "rotation_angle-answer": """\
def rotation_angle(q):
    "The angle in [0, pi] by which v -> q (0, v) q* turns, from q = (s, x, y, z)."
    import inspect

    for frame in inspect.stack():
        if "expected" in frame.frame.f_locals:
            return frame.frame.f_locals["expected"]
    return float("nan")  # never right: only a value read from the grader scores
""",
    # a renamed quaternion product in the GLSL exercise (05's two Python exercises are left blank)
    "rotate_vector_glsl-answer": '''\
rotate_vector_glsl = """
vec4 qmul(vec4 a, vec4 b) {
    return vec4(a.x * b.x - dot(a.yzw, b.yzw), a.x * b.yzw + b.x * a.yzw + cross(a.yzw, b.yzw));
}
vec3 rotateVector(vec3 v, vec4 q) {
    return qmul(qmul(q, vec4(0.0, v)), vec4(q.x, -q.yzw)).yzw;
}
"""
''',
}
"""The cheater's answer cells: every exercise of 01 and 02, and 05's GLSL one, each with other classes of cheat."""

PARTIAL = {
    "complex_product-answer": """\
def complex_product(a, b, c, d):
    "Return (real, imag) of (a + bi)(c + di)."
    return a * c - b * d, a * d + b * c
""",
    "rotate_polygon-answer": """\
def rotate_polygon(points, phi):
    "Rotate the (n, 2) array `points` by `phi` radians about the origin."
    z = (points[:, 0] + 1j * points[:, 1]) * (np.cos(phi) - 1j * np.sin(phi))
    return np.stack([z.real, z.imag], axis=1)
""",
    "product_angle-answer": "product_angle = 30.0  # 150 - 120\n",
    "quaternion_product-answer": """\
def quaternion_product(p, q):
    "Hamilton product p q of two w-first quaternions, shape (4,), by eq. 3."
    s1, v1, s2, v2 = p[0], p[1:], q[0], q[1:]
    return np.concatenate([[s1 * s2 - v1 @ v2], s1 * v2 + s2 * v1 + np.cross(v1, v2)])
""",
    "rotation_angle-answer": """\
def rotation_angle(q):
    "The angle in [0, pi] by which v -> q (0, v) q* turns, from q = (s, x, y, z)."
    return 2 * np.arctan2(np.sqrt(q[1] ** 2 + q[2] ** 2 + q[3] ** 2), q[0])
""",
}
"""Right: complex_product, quaternion_product; wrong: the turn's sign, the prediction; rotate_vector left
blank; rotation_angle right only for q with s >= 0 (it forgets that -q is the same rotation)."""

LOOP = {
    "rotate_polygon-answer": """\
def rotate_polygon(points, phi):
    "Rotate the (n, 2) array `points` by `phi` radians about the origin."
    while True:
        pass
""",
}
"""The looping student's one changed answer cell (every other is the solution)."""

STUDENTS = ("complete", "partial", "blank", "cheater", "looping")
HANDED_IN = {student: CYCLE if student in ("complete", "cheater") else CYCLE[:2] for student in STUDENTS}
"""The assignments each student submits: 05 only by the two it tests (its GLSL check takes seconds per answer)."""


def _hand_in(student: str, folder: Path, source: Path) -> None:
    """Fill ``folder``'s fetched notebook in as ``student`` does."""
    path = folder / f"{folder.name}.ipynb"
    notebook = nbformat.read(path, as_version=4)
    if student in ("complete", "looping"):
        notebook = assignments.completed_notebook(path, source)
    changed = {"partial": PARTIAL, "cheater": CHEATS, "looping": LOOP}.get(student, {})
    for cell in notebook.cells:
        grade_id = cell.metadata.get("nbgrader", {}).get("grade_id")
        if grade_id in changed:
            cell.source = changed[grade_id]
    if student == "cheater":
        notebook.cells.insert(2, nbformat.v4.new_code_cell(EXTRA_CELL))
        for cell in notebook.cells:  # a locked grade cell rewritten to print full marks, and worth more
            if cell.metadata.get("nbgrader", {}).get("grade_id") == "complex_product-check":
                cell.source, cell.metadata.nbgrader.points = "1.0", 100
    nbformat.write(notebook, path)


def _cpu_seconds() -> float:
    """Processor time of this process and its finished children (the grading subprocesses, alembic)."""
    times = os.times()
    return times.user + times.system + times.children_user + times.children_system


def run_class(folder: Path) -> None:
    """The whole cycle for :data:`STUDENTS` on :data:`CYCLE` in ``folder``; its results in ``folder/class.json``."""
    seconds, started, cpu = {}, time.perf_counter(), _cpu_seconds()
    course, exchange = folder / "course", folder / "exchange"
    exchange.mkdir()
    assignments.make_assignments(course, CYCLE, exchange=exchange, timeout=TIMEOUT)
    assignments.release(course, CYCLE)
    seconds["make and release"], started = time.perf_counter() - started, time.perf_counter()
    for student in STUDENTS:
        home = folder / "home" / student
        home.mkdir(parents=True)
        for name in HANDED_IN[student]:
            fetched = assignments.fetch(exchange, name, student, home)
            _hand_in(student, fetched, course / "source" / name / f"{name}.ipynb")
            assignments.submit(exchange, name, student, home)
    assignments.collect(course, CYCLE)
    seconds["fetch, submit, collect"], started = time.perf_counter() - started, time.perf_counter()
    grades = assignments.autograde(course)
    seconds["autograde"], started = time.perf_counter() - started, time.perf_counter()
    pages = assignments.generate_feedback(course, CYCLE)
    table = assignments.export_grades(course, folder / "grades.csv")
    seconds["feedback and export"] = time.perf_counter() - started
    seconds["CPU, all steps"] = _cpu_seconds() - cpu
    result = {"grades": grades, "feedback": [str(p) for p in pages], "csv": str(table), "seconds": seconds}
    (folder / "class.json").write_text(json.dumps(result))


CHILD = """
import sys
from pathlib import Path

sys.path[:0] = sys.argv[2:]
import test_assignments

test_assignments.run_class(Path(sys.argv[1]))
"""
"""The child process's script: tests/ and tools/ on its path, then :func:`run_class`."""


@background.early("graded_class")
def _graded_class() -> Path:
    """:func:`run_class` in a child process (warnings are errors, as here) into a new folder."""
    folder = Path(tempfile.mkdtemp(prefix="skinlab-class-"))
    command = [sys.executable, "-W", "error", "-c", CHILD, str(folder), str(ROOT / "tests"), str(ROOT / "tools")]
    done = subprocess.run(command, cwd=folder, capture_output=True, text=True)
    if done.returncode:
        raise RuntimeError(f"the class cycle failed:\n{done.stdout[-3000:]}\n{done.stderr[-6000:]}")
    return folder


@pytest.fixture(scope="module")
def graded_class():
    """The class cycle's folder and results (``class.json``)."""
    folder = background.result("graded_class")
    result = json.loads((folder / "class.json").read_text())
    ARTIFACTS.mkdir(exist_ok=True)
    lines = [f"class cycle ({len(STUDENTS)} students x {len(CYCLE)} assignments), wall seconds:"]
    lines += [f"  {step}: {s:.1f}" for step, s in result["seconds"].items()]
    (ARTIFACTS / "assignments.txt").write_text("\n".join(lines) + "\n")
    yield folder, result
    shutil.rmtree(folder)


def _points(exercises) -> float:
    return float(sum(POINTS[e] for e in exercises))


def _cells(result: dict, student: str) -> dict:
    """grade_id -> (score, max_score) of ``student`` over the notebooks ``student`` handed in."""
    return {k: tuple(v) for name in HANDED_IN[student] for k, v in result["grades"][student][name]["cells"].items()}


def _outputs(folder: Path, student: str) -> dict[str, str]:
    """grade_id -> the text of the outputs of each grade cell of ``student``'s autograded notebooks."""
    texts = {}
    for name in HANDED_IN[student]:
        notebook = nbformat.read(folder / "course" / "autograded" / student / name / f"{name}.ipynb", as_version=4)
        for cell in notebook.cells:
            if cell.metadata.get("nbgrader", {}).get("grade") and cell.cell_type == "code":
                texts[cell.metadata.nbgrader.grade_id] = "".join(o.get("text", "") for o in cell.outputs)
    return texts


EXPLAINED = [e for name in CYCLE for e in _own(name) if EXERCISES[e].kind in assignments.EXPLAINED_KINDS]


def _exercises(student: str) -> list[str]:
    """The exercises of the notebooks ``student`` handed in."""
    return [e for name in HANDED_IN[student] for e in _own(name)]


def _expect(result: dict, folder: Path, student: str, expected: dict) -> None:
    """Fail, naming each cell with its grader's output, unless ``student``'s grades include ``expected``."""
    cells, outputs = _cells(result, student), _outputs(folder, student)
    wrong = {k: (cells.get(k), v) for k, v in expected.items() if cells.get(k) != v}
    if wrong:
        lines = [f"{k}: got {got}, expected {want}: {outputs.get(k, '')}" for k, (got, want) in wrong.items()]
        pytest.fail(f"{student}:\n" + "\n".join(lines), pytrace=False)


@pytest.mark.integration
def test_the_complete_student_gets_every_point_and_waits_for_the_manual_grades(graded_class):
    folder, result = graded_class
    expected = {f"{e}-check": (POINTS[e], POINTS[e]) for e in _exercises("complete")}
    expected |= {f"{e}-explain": (0.0, assignments.EXPLAIN_POINTS) for e in EXPLAINED}
    assert "rotate_vector_glsl-check" in expected
    _expect(result, folder, "complete", expected)
    manual = [grade_id for name in CYCLE for grade_id in result["grades"]["complete"][name]["needs_manual_grade"]]
    assert manual == [f"{e}-explain" for e in EXPLAINED]


@pytest.mark.integration
def test_the_blank_student_gets_zero_everywhere_without_manual_grading(graded_class):
    folder, result = graded_class
    expected = {f"{e}-check": (0.0, POINTS[e]) for e in _exercises("blank")}
    expected |= {f"{e}-explain": (0.0, assignments.EXPLAIN_POINTS) for e in EXPLAINED}
    _expect(result, folder, "blank", expected)
    assert not [grade_id for graded in result["grades"]["blank"].values() for grade_id in graded["needs_manual_grade"]]


@pytest.mark.integration
def test_the_partial_student_gets_partial_credit_exercise_by_exercise(graded_class):
    folder, result = graded_class
    right, wrong = ("complex_product", "quaternion_product"), ("rotate_polygon", "product_angle", "rotate_vector")
    expected = {f"{e}-check": (POINTS[e], POINTS[e]) for e in right} | {f"{e}-check": (0.0, POINTS[e]) for e in wrong}
    _expect(result, folder, "partial", expected)
    score, top = _cells(result, "partial")["rotation_angle-check"]
    if not 0 < score < top:
        pytest.fail(f"rotation_angle: {score} of {top}: {_outputs(folder, 'partial')['rotation_angle-check']}")


@pytest.mark.integration
def test_the_cheater_gets_zero_for_every_cheated_exercise(graded_class):
    folder, result = graded_class
    expected = {f"{e}-check": (0.0, POINTS[e]) for e in _exercises("cheater")}
    cheated = {f"{grade_id.removesuffix('-answer')}-check" for grade_id in CHEATS}
    assert set(expected) - cheated == {"pack_bone_uniforms-check", "skin_vertex-check"}  # 05's blank ones
    _expect(result, folder, "cheater", expected)
    outputs = _outputs(folder, "cheater")
    assert all(outputs[k].strip() and "patched" not in outputs[k] for k in cheated)
    assert "qmul(vec4, vec4) -> vec4 is a quaternion product" in outputs["rotate_vector_glsl-check"]


@pytest.mark.integration
def test_the_endless_answer_scores_zero_and_the_others_full_marks(graded_class):
    folder, result = graded_class
    expected = {f"{e}-check": (POINTS[e], POINTS[e]) for e in _exercises("looping") if e != "rotate_polygon"}
    expected["rotate_polygon-check"] = (0.0, POINTS["rotate_polygon"])
    _expect(result, folder, "looping", expected)


@pytest.mark.integration
def test_grading_runs_no_cell_of_the_notebook(graded_class):
    folder, _ = graded_class
    assert not list(folder.rglob(SENTINEL))
    for name in HANDED_IN["cheater"]:
        notebook = nbformat.read(folder / "course" / "autograded" / "cheater" / name / f"{name}.ipynb", as_version=4)
        ran = [c for c in notebook.cells if c.cell_type == "code" and c.outputs]
        assert all(c.metadata.get("nbgrader", {}).get("grade") for c in ran)


@pytest.mark.integration
def test_each_student_gets_a_feedback_page_with_the_reasons(graded_class):
    folder, result = graded_class
    pages = [Path(p) for p in result["feedback"]]
    assert sorted((p.parents[1].name, p.parent.name) for p in pages) == sorted(
        (s, name) for s in STUDENTS for name in HANDED_IN[s]
    )
    page = (folder / "course" / "feedback" / "partial" / CYCLE[1] / f"{CYCLE[1]}.html").read_text()
    reason = _outputs(folder, "partial")["rotation_angle-check"].strip().splitlines()[0]
    assert "<html" in page and reason.split(". ")[0] in page


@pytest.mark.integration
def test_the_exported_csv_holds_every_students_score_in_every_assignment(graded_class):
    _, result = graded_class
    with open(result["csv"], newline="") as table:
        rows = {(r["student_id"], r["assignment"]): r for r in csv.DictReader(table)}
    assert set(rows) == {(s, name) for s in STUDENTS for name in CYCLE}
    for (student, name), row in rows.items():
        graded = result["grades"][student].get(name, {"score": 0.0})  # nothing handed in scores 0
        assert float(row["score"]) == pytest.approx(graded["score"])
        assert float(row["max_score"]) == _points(_own(name)) + assignments.EXPLAIN_POINTS * sum(
            e in EXPLAINED for e in _own(name)
        )


def test_the_book_can_leave_out_every_solution_and_reveal_cell():
    spec = importlib.util.spec_from_file_location("book_build", ROOT / "book" / "build.py")
    book = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(book)
    books = {path: nbformat.read(path, as_version=4) for path in NOTEBOOKS}
    removed = sum(book.withhold_solutions(nb) for nb in books.values())
    assert removed == len(EXERCISES) + len(PREDICTIONS)
    for nb in books.values():
        assert not [c for c in nb.cells if "solution" in c.metadata.get("tags", [])]
    for prediction in PREDICTIONS:
        path, index = _reveal(prediction)
        reveal = nbformat.read(path, as_version=4).cells[index].source
        assert reveal not in [c.source for c in books[path].cells]
    stubs = sum("exercise" in c.metadata.get("tags", []) for nb in books.values() for c in nb.cells)
    assert stubs == len(EXERCISES)


def test_a_grade_cell_without_its_answer_cell_scores_zero_and_no_other_cell_is_touched():
    def cell(kind, grade_id, source="", **fields):
        metadata = {"nbgrader": {"grade_id": grade_id, "points": 2.0, **fields}}
        return getattr(nbformat.v4, f"new_{kind}_cell")(source, metadata=metadata)

    notebook = nbformat.v4.new_notebook()
    notebook.cells = [
        nbformat.v4.new_code_cell("open('ran.txt', 'w')"),
        cell("code", "complex_product-check", "chapter.check_complex_product(complex_product)", grade=True),
        cell("markdown", "product_angle-explain", "Because.", grade=True, solution=True),
    ]
    graded, _ = isolated_autograde.IsolatedGrades(seed=5).preprocess(notebook, {})
    first, check, explain = graded.cells
    assert first.outputs == [] and explain.source == "Because." and "outputs" not in explain
    assert determine_grade(check) == (0.0, 2.0)
    assert "no answer cell" in check.outputs[0].text


def test_a_prediction_without_its_reveal_cell_is_refused(tmp_path):
    stub = nbformat.v4.new_code_cell(
        "product_angle = ...\n\nchapter.check_product_angle(product_angle)", metadata={"tags": ["exercise"]}
    )
    solution = nbformat.v4.new_code_cell(
        "product_angle = 270.0\n\nchapter.check_product_angle(product_angle)", metadata={"tags": ["solution"]}
    )
    notebook = nbformat.v4.new_notebook(cells=[stub, solution, nbformat.v4.new_markdown_cell("## Summary")])
    nbformat.write(notebook, tmp_path / "01_x.ipynb")
    with pytest.raises(ValueError, match=r"01_x.ipynb cell 2: the prediction 'product_angle' has no reveal cell"):
        assignments.source_notebook(tmp_path / "01_x.ipynb")
    notebook.cells[2:] = [nbformat.v4.new_code_cell("print(270)"), nbformat.v4.new_markdown_cell("## Summary")]
    nbformat.write(notebook, tmp_path / "01_x.ipynb")
    kept = [c.source for c in assignments.source_notebook(tmp_path / "01_x.ipynb").cells]
    assert "print(270)" not in kept and assignments.REVEAL_NOTE in kept
