"""Finding the answers in a submitted notebook, and the part of an answer that runs.

A submission is a course notebook (``notebooks/NN_*.ipynb``: each exercise a code cell tagged
``exercise``, ending in its ``check_<name>(...)`` call) or an nbgrader release of one
(``tools/assignments.py``: each exercise an answer cell whose nbgrader ``grade_id`` is
``<name>-answer``). Cells tagged ``solution`` (the course's own folded solutions) are never
taken for answers, and no other cell runs: the notebook's demos, its imports and its
``check_*`` calls stay out of the grading.
"""

from __future__ import annotations

import ast
import json
import re
from pathlib import Path

_KEPT = (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)
_CHECK = re.compile(r"\bcheck_(\w+)\s*\(")


def _plain_targets(statement) -> bool:
    targets = statement.targets if isinstance(statement, ast.Assign) else [statement.target]

    def plain(target) -> bool:
        return isinstance(target, ast.Name) or (
            isinstance(target, (ast.Tuple, ast.List)) and all(plain(t) for t in target.elts)
        )

    return all(plain(t) for t in targets)


def runnable(source: str) -> str:
    """The statements of ``source`` that run when it is graded, as source.

    Imports, function and class definitions, and assignments to plain names (``x = ...``,
    ``a, b = ...``) are kept, in order; everything else (calls such as the ``check_*`` line,
    loops, ``if`` blocks, assignments to attributes like ``chapter.run = ...``) is dropped.
    Source that does not parse is returned as it is, for the answer's process to report.
    """
    try:
        tree = ast.parse(source)
    except SyntaxError:
        return source
    kept = [
        s
        for s in tree.body
        if isinstance(s, _KEPT) or (isinstance(s, (ast.Assign, ast.AnnAssign)) and _plain_targets(s))
    ]
    return ast.unparse(ast.Module(kept, []))


def _checked_name(source: str) -> str | None:
    try:
        body = ast.parse(source).body
    except SyntaxError:
        found = _CHECK.findall(source)
        return found[-1] if found else None
    last = body[-1].value if body and isinstance(body[-1], ast.Expr) else None
    called = last.func if isinstance(last, ast.Call) else None
    name = getattr(called, "attr", None) or getattr(called, "id", None) or ""
    return name.removeprefix("check_") if name.startswith("check_") else None


def _text(source) -> str:
    return "".join(source) if isinstance(source, list) else str(source)


def answer_cells(notebook: dict) -> list[tuple[str, str]]:
    """``(exercise name, cell source)`` of every answer cell of ``notebook`` (its JSON, nbformat 4), in order."""
    found = []
    for cell in notebook["cells"]:
        if not isinstance(cell, dict) or cell.get("cell_type") != "code":
            continue
        source = _text(cell.get("source", ""))
        metadata = cell.get("metadata") if isinstance(cell.get("metadata"), dict) else {}
        grade_id = str(metadata.get("nbgrader", {}).get("grade_id", ""))
        tags = metadata.get("tags", [])
        if metadata.get("nbgrader", {}).get("solution") and grade_id.endswith("-answer"):
            found.append((grade_id.removesuffix("-answer"), source))
        elif "exercise" in tags and "solution" not in tags:
            name = _checked_name(source)
            if name:
                found.append((name, source))
    return found


def read_notebook(path) -> dict:
    """The notebook at ``path`` as its JSON; :class:`ValueError` naming the file if it is missing or no notebook.

    Read as JSON (nbformat 4: a ``cells`` list), not with nbformat, which the course layer does not import.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    try:
        notebook = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, ValueError) as error:
        raise ValueError(f"{path}: not a Jupyter notebook ({type(error).__name__}: {error})"[:300]) from None
    if not isinstance(notebook, dict) or not isinstance(notebook.get("cells"), list):
        raise ValueError(f"{path}: not a Jupyter notebook (no list of cells)")
    return notebook
