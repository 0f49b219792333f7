"""The summative grader: points, the plain-data codec, the answer's toolkit, extraction, and grades.

Grading starts a process per exercise (about 0.3 s of CPU here), so only a handful of tests
grade; the catalogue of cheats is tests/course/test_grading_cheats.py.
"""

from __future__ import annotations

import json

import nbformat
import numpy as np
import pytest
from nbformat.v4 import new_code_cell, new_notebook

from skinlab.cli import main
from skinlab.core import quaternion as quat
from skinlab.course.bone_chains import branching_skeleton
from skinlab.course.grading import POINTS, _codec, _toolkit, grade_answer, grade_notebook, notebook_answers, runnable
from skinlab.course.grading._grade import setup
from skinlab.course.registry import EXERCISES

PRODUCT = """
def quaternion_product(p, q):
    s1, v1, s2, v2 = p[0], p[1:], q[0], q[1:]
    return np.concatenate([[s1 * s2 - np.dot(v1, v2)], s1 * v2 + s2 * v1 + np.cross(v1, v2)])
"""


def test_every_exercise_has_points_by_difficulty():
    assert set(POINTS) == set(EXERCISES)
    assert set(POINTS.values()) == {1, 2, 3}


def test_codec_round_trips_plain_data_and_keeps_dtypes():
    grid = np.arange(12, dtype=np.uint16).reshape(3, 4).T  # not C-contiguous
    value = (1, 2.5, "arm", None, [grid], b"\x00\x01", np.float32(0.5), np.array(3.0))
    back = _codec.loads(_codec.dumps({"x": value}))["x"]
    assert back[:4] == value[:4] and back[5] == value[5]
    np.testing.assert_array_equal(back[4][0], grid)
    assert back[4][0].dtype == np.uint16 and back[6].dtype == np.float32 and np.shape(back[6]) == ()
    assert isinstance(back[7], np.ndarray) and back[7].shape == () and back[7] == 3.0


@pytest.mark.parametrize(
    "line",
    [
        b'{"x": {"$": "nd", "dtype": "|O", "shape": [1], "data": "AAAAAAAAAAA="}}',
        b'{"x": {"$": "nd", "dtype": "<f8", "shape": [1000], "data": "AAAAAAAAAAA="}}',
        b'{"x": {"$": "pickle", "data": "gASVAAAAAAAAAA=="}}',
        b'{"x": {"$": "skeleton", "names": []}}',
        b"[1, 2]",
        b"not json",
    ],
)
def test_codec_refuses_what_is_not_plain_data(line):
    with pytest.raises(_codec.DecodeError):
        _codec.loads(line)


def test_codec_refuses_to_send_objects():
    with pytest.raises(TypeError, match="dict"):
        _codec.dumps({"x": {"a": 1}})


def test_a_skeleton_arrives_as_a_view_with_its_lookups_but_no_kinematics():
    skeleton = branching_skeleton()
    view = _codec.loads(_codec.dumps({"s": skeleton}), views=True)["s"]
    assert view.names == skeleton.names and view.parents == skeleton.parents
    for name in skeleton.names:
        assert view.parent(name) == skeleton.parent(name) and view.length(name) == skeleton.length(name)
        assert view.children(name) == skeleton.children(name) and view.subtree(name) == skeleton.subtree(name)
        assert view.ancestors(name) == skeleton.ancestors(name)
    np.testing.assert_array_equal(view.rotation(name), skeleton.rotation(name))
    assert not hasattr(view, "forward_kinematics") and not hasattr(view, "path_kinematics")


def test_toolkit_agrees_with_skinlab_quaternions():
    rng = np.random.default_rng(0)
    p, q = rng.normal(size=(7, 4)), quat.normalize(rng.normal(size=(7, 4)))
    v, axis, angle = rng.normal(size=(7, 3)), rng.normal(size=(7, 3)), rng.normal(size=7)
    np.testing.assert_allclose(_toolkit.multiply(p, q), quat.multiply(p, q), atol=1e-12)
    np.testing.assert_allclose(_toolkit.multiply_vector_form(p, q), quat.multiply(p, q), atol=1e-12)
    np.testing.assert_allclose(_toolkit.norm(p), quat.norm(p), atol=1e-15)
    np.testing.assert_allclose(_toolkit.to_matrix(p), quat.to_matrix(p), atol=1e-12)
    np.testing.assert_allclose(_toolkit.rotate(v, q), quat.rotate(v, q), atol=1e-12)
    np.testing.assert_allclose(_toolkit.conjugate(p), quat.conjugate(p))
    np.testing.assert_allclose(_toolkit.normalize(p), quat.normalize(p), atol=1e-15)
    np.testing.assert_allclose(_toolkit.from_axis_angle(axis, angle), quat.from_axis_angle(axis, angle), atol=1e-12)
    np.testing.assert_array_equal(_toolkit.identity(), quat.identity())


def test_runnable_keeps_definitions_and_drops_calls_loops_and_monkeypatches():
    source = "import math\nX = 2\nchapter.run = None\nfor i in range(3):\n    pass\ndef f():\n    return X\nf()\n"
    assert runnable(source) == "import math\nX = 2\n\ndef f():\n    return X"


def test_setup_offers_only_the_allowed_quaternion_functions_and_stubs_the_rest():
    product = setup(EXERCISES["quaternion_product"])
    assert "multiply" not in product["toolkit"]
    assert {"multiply", "rotate"} <= set(setup(EXERCISES["tail_position"])["toolkit"])  # 3.2's text allows them
    assert "skinlab" in product["blocked"] and "scipy" in product["blocked"]
    assert ["builtins", "complex"] in setup(EXERCISES["complex_product"])["forbidden"]
    assert setup(EXERCISES["product_angle"])["value"]


@pytest.mark.integration  # two graded answers and 27 checker reruns: about 1.5 s
def test_a_right_answer_gets_full_marks_and_a_wrong_one_partial_credit():
    right = grade_answer("quaternion_product", PRODUCT, seed=1)
    assert (right.score, right.max_score) == (2.0, 2.0)
    wrong = grade_answer("quaternion_product", PRODUCT.replace("+ np.cross", "- np.cross"), seed=1)
    # p q - (v1 x v2) equals p q only where v1 and v2 are parallel: a few fixed cases, no random one
    assert 0 < wrong.score < 1 and "differs" in wrong.reason


@pytest.mark.parametrize(
    ("source", "reason"),
    [
        ("def radians(degrees):\n    raise NotImplementedError()", "not attempted"),
        ("def radians(degrees):\n    return degrees[0]", "raised"),
        ("def radians(degrees:\n    return 1", "SyntaxError"),
        ("radians = 3", "not a function"),
        ("x = 1", "does not define radians"),
    ],
)
def test_a_broken_answer_scores_zero_with_a_reason(source, reason):
    grade = grade_answer("radians", source, seed=2)
    assert grade.score == 0 and reason in grade.reason


def test_a_prediction_is_graded_on_its_value():
    assert grade_answer("product_angle", "product_angle = -90.0").score == 1
    assert grade_answer("product_angle", "product_angle = 90").score == 0
    stub = grade_answer("product_angle", "product_angle = ...  # your prediction")
    assert stub.score == 0 and "not attempted" in stub.reason


def test_grade_answer_names_an_unknown_exercise():
    with pytest.raises(ValueError, match="no exercise called 'nope'"):
        grade_answer("nope", "")


def _notebook(tmp_path, cells, name="02_quaternions.ipynb"):
    path = tmp_path / name
    nbformat.write(new_notebook(cells=cells), path)
    return path


@pytest.mark.integration  # grades three exercises, two processes: about 1.2 s
def test_a_notebook_is_graded_from_its_answer_cells_only(tmp_path):
    rotate = "def rotate_vector(v, q):\n    u = np.concatenate([[0.0], v])\n" + (
        "    return quaternion_product(quaternion_product(q, u), q * [1, -1, -1, -1])[1:]\n"
    )
    product_cell = new_code_cell(PRODUCT + "\nchapter.check_quaternion_product(quaternion_product)")
    product_cell.metadata["tags"] = ["exercise"]
    nbgrader = {"solution": True, "grade": False, "grade_id": "rotate_vector-answer"}
    cells = [
        new_code_cell("raise RuntimeError('a demo cell must not run')"),
        product_cell,
        new_code_cell(rotate, metadata={"nbgrader": nbgrader}),
    ]
    path = _notebook(tmp_path, cells)
    assert "def quaternion_product" in notebook_answers(path)["rotate_vector"]
    assert notebook_answers(nbformat.read(path, as_version=4)) == notebook_answers(path)
    grades = {g.name: g for g in grade_notebook(path, seed=4)}
    assert grades["quaternion_product"].score == 2 and grades["rotate_vector"].score == 2
    assert grades["rotation_angle"].score == 0 and "no answer cell" in grades["rotation_angle"].reason


def test_the_command_prints_json_and_exits_0_or_2(tmp_path, capsys):
    path = _notebook(tmp_path, [], name="00_start_here.ipynb")
    assert main(["grade", str(path), "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [(r["name"], r["score"], r["max"]) for r in rows] == [("radians", 0, 1), ("normalize", 0, 1)]
    assert main(["grade", str(tmp_path / "missing.ipynb")]) == 2
    (tmp_path / "bad.ipynb").write_text("{")
    assert main(["grade", str(tmp_path / "bad.ipynb")]) == 2
    assert "not a Jupyter notebook" in capsys.readouterr().err
