"""Every correct but unusual answer of tests/course/answers_catalogue.py gets full marks from the summative grader.

The catalogue (float32 results, lists, ``-q``, equivalent angles, the texts' recommended
functions, a GLSL comment naming ``multiplyQuaternions``) is shared with the notebook's
checkers, which tests/course/test_correct_answers.py runs on it: both kinds of checking accept
every entry. Each entry grades in its own process (about 0.2 s of CPU; the GLSL ones compile
a shader in another): an integration test.
"""

from __future__ import annotations

import pytest
from answers_catalogue import CORRECT_ANSWERS

from skinlab.course.grading import POINTS, ExerciseGrade, grade_answer

pytestmark = pytest.mark.integration

ANSWERS = [(name, label, source) for name, answers in CORRECT_ANSWERS.items() for label, source in answers]


@pytest.mark.parametrize(("name", "label", "source"), ANSWERS, ids=[f"{n}-{label}" for n, label, _ in ANSWERS])
def test_an_unusual_right_answer_gets_full_marks(name, label, source):
    grade = grade_answer(name, source, seed=5)
    assert grade == ExerciseGrade(name, POINTS[name], POINTS[name], grade.reason)
    assert "hidden cases passed" in grade.reason or grade.reason == "right"
