"""Turn the course notebooks into an nbgrader course: ``source/`` with solution regions, ``release/``.

Usage: ``python tools/assignments.py OUT [NOTEBOOK ...]`` (``make assignments`` writes ``assignments/``).

Each notebook ``notebooks/NN_topic.ipynb`` becomes the nbgrader assignment ``NN_topic``. Its
exercise cells (tag ``exercise``, the stubs) are dropped; each solution cell (tag ``solution``)
becomes two cells:

* an **answer cell** (nbgrader ``solution``): the solution between ``### BEGIN SOLUTION`` and
  ``### END SOLUTION``, which ``nbgrader generate_assignment`` replaces by ``raise
  NotImplementedError()`` in the release;
* a **graded test cell** (nbgrader ``grade``, locked, one point): the notebook's own
  ``check_<name>(...)`` call, raising ``AssertionError`` when the checker says ✗ or ○.

So nbgrader grades with the same checkers as the notebooks, forbidden shortcuts included. Every
other cell is kept as it is. Then ``nbgrader generate_assignment`` (run in ``OUT``) writes
``OUT/release/``.
"""

from __future__ import annotations

import ast
import csv
import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
CONFIG = '''"""nbgrader configuration of the skinlab course (written by skinlab's tools/assignments.py)."""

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
c.ClearSolutions.code_stub = {"python": "# YOUR CODE HERE\\nraise NotImplementedError()"}
c.Execute.timeout = 300  # seconds per cell, as skinlab's notebook tests allow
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


def _split_solution(source: str) -> tuple[str, str, str]:
    """A solution cell's (answer, check call, exercise name): the ``# Solution`` line dropped."""
    lines = source.splitlines()
    check = ast.parse(source).body[-1]
    answer = "\n".join(line for line in lines[: check.lineno - 1] if not line.startswith("# Solution")).strip()
    call = "\n".join(lines[check.lineno - 1 :]).strip()
    name = check.value.func.attr.removeprefix("check_")
    return answer, call, name


def _grading(grade_id: str, grade: bool, solution: bool) -> dict:
    fields = {"grade": grade, "grade_id": grade_id, "locked": not solution, "schema_version": 3, "solution": solution}
    if grade:
        fields["points"] = 1
    return {"nbgrader": fields}


def source_notebook(path: Path):
    """The nbgrader source version of the course notebook ``path`` (see the module docstring)."""
    notebook = nbformat.read(path, as_version=4)
    cells = []
    for cell in notebook.cells:
        tags = cell.get("metadata", {}).get("tags", [])
        if "exercise" in tags:
            continue
        if "solution" not in tags:
            cells.append(cell)
            continue
        answer, call, name = _split_solution(cell.source)
        cells.append(
            new_code_cell(
                f"### BEGIN SOLUTION\n{answer}\n### END SOLUTION",
                id=f"{name}-answer",
                metadata=_grading(f"{name}-answer", grade=False, solution=True),
            )
        )
        cells.append(
            new_code_cell(
                f'if not {call}:\n    raise AssertionError("{name}: the checker\'s report above says what is missing")',
                id=f"{name}-check",
                metadata=_grading(f"{name}-check", grade=True, solution=False),
            )
        )
    notebook.cells = cells
    return notebook


def nbgrader(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    """Run ``nbgrader ARGS`` in the course directory ``cwd`` with this interpreter; raise with its log if it fails.

    nbgrader runs the ``alembic`` command of its own environment, so that environment's
    ``bin`` folder goes first on ``PATH``.
    """
    env = dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")]))
    done = subprocess.run([sys.executable, "-m", "nbgrader", *args], cwd=cwd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"nbgrader {' '.join(args)} failed:\n{done.stdout}{done.stderr}")
    return done


def autograde(course: Path, assignment: str, submissions: dict) -> dict:
    """Submit notebooks as students and grade them with ``nbgrader autograde``.

    Parameters
    ----------
    course : pathlib.Path
        A course directory written by :func:`make_assignments`.
    assignment : str
        The assignment (notebook stem).
    submissions : dict
        Student id -> path of the notebook that student hands in.

    Returns
    -------
    dict
        Student id -> ``(score, max_score)`` from nbgrader's gradebook (``nbgrader export``).
    """
    for student, notebook in submissions.items():
        folder = course / "submitted" / student / assignment
        folder.mkdir(parents=True, exist_ok=True)
        shutil.copy(notebook, folder / f"{assignment}.ipynb")
    nbgrader("autograde", assignment, "--force", cwd=course)
    nbgrader("export", "--to=grades.csv", cwd=course)
    with open(course / "grades.csv", newline="") as table:
        rows = {row["student_id"]: row for row in csv.DictReader(table) if row["assignment"] == assignment}
    return {student: (float(rows[student]["score"]), float(rows[student]["max_score"])) for student in submissions}


def make_assignments(out: Path, names=None) -> list[str]:
    """Write the nbgrader course to ``out``: ``source/`` and, by ``nbgrader generate_assignment``, ``release/``.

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
    names = sorted(p.stem for p in NOTEBOOKS.glob("*.ipynb")) if not names else list(names)
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    (out / "nbgrader_config.py").write_text(CONFIG)
    for name in names:
        folder = out / "source" / name
        folder.mkdir(parents=True)
        nbformat.write(source_notebook(NOTEBOOKS / f"{name}.ipynb"), folder / f"{name}.ipynb")
        nbgrader("generate_assignment", name, "--force", cwd=out)
    return names


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for assignment in make_assignments(Path(sys.argv[1]).resolve(), sys.argv[2:]):
        print(f"{assignment}: source and release written")
