"""Every notebook in notebooks/ is committed clean and executes headless with its exercises solved.

Conventions the course notebooks follow (see notebooks/00_start_here.ipynb):

* cells tagged ``exercise`` hold the stub a student fills in; run as committed they must report
  "○ not attempted yet";
* cells tagged ``solution`` are folded (``"jupyter": {"source_hidden": true}``), hold only the
  solution under the exercise's own name and its check (a first line ``# Solution``, imports,
  function definitions, then one ``check_<name>(...)`` call), which must print ✓; nothing else in
  the notebook defines or uses a ``*_solution`` name;
* a cell tagged ``export`` writes the notebook's figures to ``notebooks/figures/``.

Each notebook runs once per test session in a fresh ``python3`` kernel (nbclient), with the working
directory set to ``notebooks/`` as in JupyterLab and MPLBACKEND=Agg: the ``executed`` fixture
(tests/conftest.py) starts the runs, two at a time, when the session starts, and
tests/test_book.py builds the book from the same runs.
"""

from __future__ import annotations

import ast
import re

import nbformat
import pytest

import notebook_client

pytestmark = pytest.mark.integration

NOTEBOOK_DIR = notebook_client.NOTEBOOK_DIR
NOTEBOOKS = notebook_client.NOTEBOOKS
IDS = [p.stem for p in NOTEBOOKS]
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WARNING = re.compile(r"\b\w*Warning\b:")


def _text(cell) -> str:
    parts = []
    for output in cell.get("outputs", []):
        if output.output_type == "stream":
            parts.append(output.text)
        elif output.output_type in ("execute_result", "display_data"):
            parts.append(output.get("data", {}).get("text/plain", ""))
    return "".join(parts)


def _tagged(nb, tag: str) -> list:
    return [c for c in nb.cells if tag in c.get("metadata", {}).get("tags", [])]


def _outputs(nb):
    for cell in nb.cells:
        yield from cell.get("outputs", [])


def test_notebooks_are_numbered_in_order_and_check_their_own_exercises():
    from skinlab.course.registry import EXERCISES

    assert [p.name[:2] for p in NOTEBOOKS] == [f"{i:02d}" for i in range(len(NOTEBOOKS))]
    assert {e.notebook for e in EXERCISES.values()} == {p.name[:2] for p in NOTEBOOKS}
    for path in NOTEBOOKS:
        code = "\n".join(c.source for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code")
        checked = set(re.findall(r"\.check_(\w+)\(", code)) - {"setup"}
        own = {name for name, e in EXERCISES.items() if e.notebook == path.name[:2]}
        if checked != own:
            pytest.fail(f"{path.name} checks {sorted(checked)}, its exercises are {sorted(own)}")


# ------------------------------------------------------------------ as committed
@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_committed_notebook_is_clean(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    if not (re.fullmatch(r"\d\d_[a-z0-9_]+\.ipynb", path.name)):
        pytest.fail("notebooks are named NN_topic.ipynb")
    assert nb.metadata.get("kernelspec", {}).get("name") == "python3"
    if not ("widgets" not in nb.metadata):
        pytest.fail("saved widget state: clear it before committing")
    for index, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            if not (cell.outputs == []):
                pytest.fail(f"{path.name} cell {index} has outputs: clear them before committing")
            if cell.execution_count is not None:
                pytest.fail(f"{path.name} cell {index} has an execution count")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_notebook_has_goals_exercises_and_export(path):
    nb = nbformat.read(path, as_version=4)
    first = nb.cells[0]
    assert first.cell_type == "markdown" and first.source.startswith("# ")
    if "learning goals" not in first.source.lower():
        pytest.fail("the first cell states the learning goals")
    exercises_, solutions = _tagged(nb, "exercise"), _tagged(nb, "solution")
    if not (len(exercises_) >= 2 and len(solutions) >= len(exercises_)):
        pytest.fail("two or more exercises, each with a solution")
    for cell in solutions:
        if not (cell.source.lstrip().startswith("# Solution")):
            pytest.fail("solution cells say so in their first line")
    if not (len(_tagged(nb, "export")) == 1):
        pytest.fail("one cell tagged 'export' writes the notebook's figures")


def _solution_problems(cell) -> list[str]:
    """Why a solution cell breaks the rules above ([] if it keeps them)."""
    problems = []
    if not cell.get("metadata", {}).get("jupyter", {}).get("source_hidden"):
        problems.append("it is not folded (jupyter.source_hidden)")
    body = ast.parse(cell.source).body
    *definitions, last = body or [None]
    if not all(isinstance(node, (ast.FunctionDef, ast.Import, ast.ImportFrom, ast.Assign)) for node in definitions):
        problems.append("it holds more than the solution's definitions")
    check = last.value if isinstance(last, ast.Expr) and isinstance(last.value, ast.Call) else None
    called = check.func.attr if check is not None and isinstance(check.func, ast.Attribute) else ""
    if not called.startswith("check_"):
        problems.append("its last statement is not the exercise's check_<name>(...) call")
    defined = {node.name for node in definitions if isinstance(node, ast.FunctionDef)}
    if called.startswith("check_") and defined and called.removeprefix("check_") not in defined:
        problems.append(f"it defines {sorted(defined)}, not the exercise's own {called.removeprefix('check_')}")
    return problems


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_solution_cells_are_folded_and_hold_only_the_solution(path):
    nb = nbformat.read(path, as_version=4)
    for index, cell in enumerate(nb.cells):
        if "solution" in cell.get("metadata", {}).get("tags", []):
            problems = _solution_problems(cell)
            if problems:
                pytest.fail(f"{path.name} solution cell {index}: {'; '.join(problems)}")
        if cell.cell_type == "code" and re.search(r"\b\w+_solution\b", cell.source):
            pytest.fail(f"{path.name} cell {index} names a *_solution function: use the exercise's own name")


# ------------------------------------------------------------------- executed
@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_notebook_executes(path, executed):
    nb = executed(path).notebook
    assert any(cell.get("outputs") for cell in nb.cells if cell.cell_type == "code")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_stubs_are_unattempted_and_solutions_pass(path, executed):
    nb = executed(path).notebook
    for cell in _tagged(nb, "exercise"):
        text = _text(cell)
        if not ("not attempted yet" in text and "✗" not in text):
            pytest.fail(f"stub cell should be unattempted:\n{cell.source}")
    for cell in _tagged(nb, "solution"):
        text = _text(cell)
        if not ("✓" in text and "✗" not in text and "○" not in text):
            pytest.fail(f"solution failed its check:\n{text}")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_notebook_shows_a_live_widget(path, executed):
    nb = executed(path).notebook
    views = [o for o in _outputs(nb) if WIDGET_VIEW in o.get("data", {})]
    if not (views):
        pytest.fail(f"{path.name} displays no ipywidgets widget")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_notebook_is_warning_free(path, executed):
    nb = executed(path).notebook
    for output in _outputs(nb):
        if output.output_type == "stream" and output.name == "stderr":
            if not (not WARNING.search(output.text)):
                pytest.fail(f"{path.name} printed a warning:\n{output.text}")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_notebook_exports_its_figures(path, executed):
    started = executed(path).started
    prefix = path.name[:3]
    written = [p for p in (NOTEBOOK_DIR / "figures").glob(f"{prefix}*") if p.stat().st_mtime >= started - 1]
    suffixes = {p.suffix for p in written}
    if not ({".png", ".svg", ".pdf"} <= suffixes):
        pytest.fail(f"{path.name} exported {sorted(p.name for p in written)}")
    for png in (p for p in written if p.suffix == ".png"):
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
