"""Correct but unusual answers get full marks from the summative grader and pass the notebook's checker.

float32 results, lists, ``-q``, equivalent angles, a pick in other case, and what the exercise
texts recommend (``quat.multiply`` in 2.2, ``np.polyfit`` in 8.1, ``np.multiply`` on real
numbers in 1.1, a GLSL comment naming ``multiplyQuaternions``). Each grades in its own
process (about 0.4 s; the GLSL one compiles a shader in another): an integration test.
"""

from __future__ import annotations

import contextlib
import io
import math

import numpy as np
import pytest

from skinlab.core import quaternion as quat
from skinlab.course.grading import grade_answer
from skinlab.course.registry import EXERCISES

pytestmark = pytest.mark.integration

ANSWERS = [
    ("normalize", "def normalize(v):\n    return (v / np.sqrt(v @ v)).astype(np.float32)"),
    ("radians", "def radians(degrees):\n    return np.float32(degrees / 180 * math.pi)"),
    ("complex_product", "def complex_product(a, b, c, d):\n"
     "    return np.multiply(a, c) - np.multiply(b, d), np.multiply(a, d) + np.multiply(b, c)"),
    ("quaternion_product", "def quaternion_product(p, q):\n    (a, b, c, d), (e, f, g, h) = p, q\n"
     "    return [a*e - b*f - c*g - d*h, a*f + b*e + c*h - d*g, a*g - b*h + c*e + d*f, a*h + b*g - c*f + d*e]"),
    ("rotate_vector", "def rotate_vector(v, q):\n"
     "    return quat.multiply(quat.multiply(q, np.concatenate([[0.0], v])), quat.conjugate(q))[1:]"),
    ("split_twist", "def split_twist(angle, n):\n"
     "    return -np.tile(quat.from_axis_angle([0.0, 1.0, 0.0], angle / n), (n, 1))"),
    ("fit_line", "def fit_line(vertices, ms):\n"
     "    slope, fixed = np.polyfit(vertices, ms, 1)\n    return fixed, slope"),
    ("product_angle", "product_angle = -90"),
    ("slerp_midpoint", "slerp_midpoint = 330.0"),
    ("winning_bone", "winning_bone = ' Arm '"),
    ("rotate_vector_glsl", 'rotate_vector_glsl = """\n// not multiplyQuaternions: the expanded product\n'
     "vec3 rotateVector(vec3 v, vec4 q)\n{\n    vec3 uv = cross(q.yzw, v);\n"
     '    return v + 2.0 * q.x * uv + 2.0 * cross(q.yzw, uv);\n}\n"""'),
]  # fmt: skip


def _notebook_value(name: str, source: str):
    """The answer as the notebook holds it: the cell run with the notebook's imports."""
    scope = {"np": np, "math": math, "quat": quat}
    exec(source, scope)
    return scope[name]


@pytest.mark.parametrize(("name", "source"), ANSWERS, ids=[name for name, _ in ANSWERS])
def test_an_unusual_right_answer_gets_full_marks_from_both_kinds_of_checking(name, source):
    if EXERCISES[name].kind != "glsl":
        with contextlib.redirect_stdout(io.StringIO()) as report:
            assert EXERCISES[name].checker(_notebook_value(name, source)), report.getvalue()
    grade = grade_answer(name, source, seed=5)
    assert grade.score == grade.max_score, grade
