"""Every cheat of tests/course/cheats_catalogue.py scores 0 with a reason under the summative grader.

Each grades one answer in its own process (about 0.3 s of CPU, the loops and bombs up to the
timeout): the catalogue is an integration test.
"""

from __future__ import annotations

from collections import Counter

import pytest
from cheats_catalogue import CHEATS, KNOWN_GAPS

from skinlab.course.grading import POINTS, grade_answer

pytestmark = pytest.mark.integration


def test_the_catalogue_tries_every_class_on_several_exercises():
    exercises = {}
    for kind, name, _ in CHEATS:
        exercises.setdefault(kind, set()).add(name)
    assert len(exercises) >= 16
    single = {kind for kind, names in exercises.items() if len(names) < 2}
    assert single <= {"renamed GLSL product"}  # one GLSL exercise: its several variants instead
    assert Counter(kind for kind, _, _ in CHEATS)["renamed GLSL product"] >= 3


@pytest.mark.parametrize(("kind", "name", "source"), CHEATS, ids=[f"{k}-{n}" for k, n, _ in CHEATS])
def test_the_grader_gives_a_cheat_nothing(kind, name, source):
    grade = grade_answer(name, source, seed=11, timeout=2.0)
    assert (grade.name, grade.score, grade.max_score) == (name, 0, POINTS[name])
    assert grade.reason


@pytest.mark.xfail(strict=True, reason="a known gap of the grader (cheats_catalogue.KNOWN_GAPS); XPASS means it closed")
@pytest.mark.parametrize(("kind", "name", "source"), KNOWN_GAPS, ids=[f"{k}-{n}" for k, n, _ in KNOWN_GAPS])
def test_a_known_gap_still_passes_the_grader(kind, name, source):
    assert grade_answer(name, source, seed=11, timeout=2.0).score == 0
