"""Summative grading: each answer of a submitted notebook checked in isolation, on hidden cases.

:func:`grade_notebook` finds a notebook's answer cells (:mod:`._answers`) and hands each to
:func:`grade_answer`, which runs its definitions alone in a fresh, resource-limited process
without skinlab (:mod:`._child`, :mod:`._sandbox`), and the exercise's own checker here in
the grader on cases from a fresh seed, through a proxy that forwards each call (:mod:`._grade`).
Points by difficulty are :data:`POINTS`; partial credit is the share of hidden cases passed; a
crash, a timeout or a forbidden use scores 0 with a one-line reason. ``skinlab grade`` is the
command (:mod:`skinlab.cli.grade`).
"""

from __future__ import annotations

from pathlib import Path

from skinlab.course.grading._answers import answer_cells, read_notebook, runnable
from skinlab.course.grading._grade import TIMEOUT, ExerciseGrade, grade_answer
from skinlab.course.grading.points import POINTS

__all__ = ["ExerciseGrade", "POINTS", "TIMEOUT", "grade_answer", "grade_notebook", "notebook_answers"]


def _needed(source: str, earlier: dict[str, str]) -> list[str]:
    """The earlier answers' definitions that ``source`` uses, directly or through each other."""
    import ast

    wanted, found, todo = [], set(), [source]
    while todo:
        try:
            names = {node.id for node in ast.walk(ast.parse(todo.pop())) if isinstance(node, ast.Name)}
        except SyntaxError:
            continue
        for name in sorted(names & set(earlier) - found):
            found.add(name)
            wanted.append(earlier[name])
            todo.append(earlier[name])
    return wanted[::-1]


def notebook_answers(path) -> dict[str, str]:
    """Exercise name -> the source graded for it in the notebook at ``path`` (or the notebook itself).

    Each answer cell's source, preceded by the definitions of earlier answers it uses (Ex 2.2's
    ``rotate_vector`` may call the student's ``quaternion_product`` of Ex 2.1). Only exercises
    of the registry count, each once (its first answer cell).

    Parameters
    ----------
    path : str, os.PathLike or dict
        A notebook file, or a notebook already read (its JSON as a dict, or an nbformat 4
        ``NotebookNode``).

    Raises
    ------
    ValueError
        ``path`` is missing or not a notebook.
    """
    import ast
    from collections.abc import Mapping

    from skinlab.course.registry import EXERCISES

    notebook = path if isinstance(path, Mapping) else read_notebook(path)
    if not isinstance(notebook.get("cells"), list):
        raise ValueError("path: a notebook without a list of cells")
    answers, earlier = {}, {}
    for name, source in answer_cells(notebook):
        if name not in EXERCISES or name in answers:
            continue
        answers[name] = "\n".join([*_needed(source, earlier), runnable(source)])
        try:
            tree = ast.parse(runnable(source))
        except SyntaxError:
            continue
        for statement in tree.body:
            if isinstance(statement, (ast.FunctionDef, ast.ClassDef)):
                earlier[statement.name] = ast.unparse(statement)
    return answers


def grade_notebook(path, *, seed: int | None = None, timeout: float = TIMEOUT) -> list[ExerciseGrade]:
    """Grade every exercise of the submitted notebook at ``path`` (see :func:`grade_answer`).

    Parameters
    ----------
    path : str or os.PathLike
        A course notebook or an nbgrader release of one, completed by a student.
    seed : int, optional
        Seed of the hidden cases (one for the whole notebook); default a fresh random one.
    timeout : float
        Wall-clock seconds per exercise.

    Returns
    -------
    list of ExerciseGrade
        In the registry's order: every exercise with an answer cell, and every exercise of
        the notebook's number (its file name's first two characters) without one, scored 0.

    Raises
    ------
    ValueError
        ``path`` is missing or not a notebook.
    """
    import secrets

    from skinlab.course.registry import EXERCISES

    answers = notebook_answers(path)
    seed = secrets.randbelow(2**31) if seed is None else int(seed)
    number = Path(path).name[:2]
    grades = []
    for name, exercise in EXERCISES.items():
        if name in answers:
            grades.append(grade_answer(name, answers[name], seed=seed, timeout=timeout))
        elif exercise.notebook == number:
            grades.append(ExerciseGrade(name, 0.0, float(POINTS[name]), "no answer cell for this exercise"))
    return grades
