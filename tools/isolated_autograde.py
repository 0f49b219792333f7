"""nbgrader's autograde step for the skinlab course: grade answer cells in isolation, run no notebook.

nbgrader's own ``Execute`` runs a submission top to bottom in one kernel, so whatever a
student's answer cell does to the kernel (replace the chapter module's checker, patch numpy)
is still in force when the locked grade cells run. :class:`IsolatedGrades` takes its place in
``Autograde.autograde_preprocessors`` (tools/assignments.py writes that configuration): no
kernel starts, no cell of the notebook runs. For each grade cell ``<name>-check`` it hands the
source of the answer cell ``<name>-answer`` (with the earlier answers' definitions it uses:
:func:`skinlab.course.grading.notebook_answers`) to :func:`skinlab.course.grading.grade_answer`,
which runs it alone in a fresh subprocess on hidden cases drawn from a seed of this grading
run, compares in the grader's process, and returns a score with a one-line reason.
The grade cell's outputs become what nbgrader reads as partial credit
(``nbgrader.utils.determine_grade``: a grade cell whose first ``execute_result`` holds a number
scores that many points, 0 to the cell's ``points``): the reason as ``stdout`` text, then the
points earned, ``points * score / max_score``. The heavy demonstration cells (bindings,
renders, sweeps) are never executed.

nbgrader loads this module from the course directory, where tools/assignments.py copies it
beside ``nbgrader_config.py``.
"""

from __future__ import annotations

import secrets

from nbformat.v4 import new_output
from nbgrader.preprocessors import NbGraderPreprocessor
from traitlets import Float, Integer

from skinlab.course.grading import POINTS, TIMEOUT, ExerciseGrade, grade_answer, notebook_answers

ANSWER, CHECK = "-answer", "-check"
"""The suffixes of an exercise's answer cell and grade cell ids (tools/assignments.py names them)."""


def _grading(cell) -> dict:
    return cell.get("metadata", {}).get("nbgrader", {})


def graded_outputs(name: str, grade, points: float) -> list:
    """The outputs of the grade cell of exercise ``name`` for ``grade``, worth ``points`` in all.

    Parameters
    ----------
    name : str
        The exercise.
    grade : ExerciseGrade
        :func:`skinlab.course.grading.grade_answer`'s result (``score``, ``max_score``, ``reason``).
    points : float
        The grade cell's points (its nbgrader metadata).

    Returns
    -------
    list
        A ``stdout`` stream with the score and the reason, then an ``execute_result`` whose
        ``text/plain`` is the points earned, between 0 and ``points``.
    """
    earned = points * grade.score / grade.max_score if grade.max_score else 0.0
    earned = min(points, max(0.0, round(earned, 2)))
    text = f"{name}: {grade.score:g} of {grade.max_score:g} ({earned:g} of {points:g} points). {grade.reason}\n"
    return [
        new_output("stream", name="stdout", text=text),
        new_output("execute_result", data={"text/plain": f"{earned:g}"}, execution_count=None),
    ]


class IsolatedGrades(NbGraderPreprocessor):
    """Write each grade cell's outputs from an isolated grading of its answer cell (see the module docstring)."""

    timeout = Float(TIMEOUT, help="Seconds one exercise's answer may run in its subprocess before it scores 0.").tag(
        config=True
    )
    seed = Integer(
        None,
        allow_none=True,
        help="Seed of the hidden cases; by default a fresh one for every notebook graded (logged, to regrade alike).",
    ).tag(config=True)

    def preprocess(self, nb, resources):
        """Grade every grade cell of ``nb`` whose answer cell it names; other cells are left as they are.

        Parameters
        ----------
        nb : nbformat.NotebookNode
            The sanitised submission (outputs cleared, locked cells restored by nbgrader).
        resources : dict
            nbgrader's resources (unused).

        Returns
        -------
        nb, resources
            ``nb`` with the grade cells' outputs written.
        """
        answers = notebook_answers(nb)
        seed = secrets.randbelow(2**31) if self.seed is None else self.seed
        self.log.info("Grading the answer cells in isolation, hidden cases of seed %d", seed)
        for cell in nb.cells:
            grade_id = _grading(cell).get("grade_id", "")
            if not (_grading(cell).get("grade") and cell.cell_type == "code" and grade_id.endswith(CHECK)):
                continue
            name = grade_id.removesuffix(CHECK)
            if name in answers:
                grade = grade_answer(name, answers[name], seed=seed, timeout=self.timeout)
            else:
                grade = ExerciseGrade(name, 0.0, float(POINTS[name]), "no answer cell for this exercise")
            cell.outputs = graded_outputs(name, grade, float(_grading(cell)["points"]))
            cell.execution_count = None
        return nb, resources
