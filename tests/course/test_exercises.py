"""skinlab.course.exercises: references pass, typical mistakes get the right hint, checkers never raise."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from skinlab import quaternion as quat
from skinlab.course import exercises

OWN = (
    "radians",
    "normalize",
    "complex_product",
    "rotate_polygon",
    "quaternion_product",
    "rotate_vector",
    "chain_points_2d",
    "tail_position",
    "point_segment_distance",
    "binding_weights",
    "skin_vertex",
)
ALL = list(exercises.EXERCISES)  # with those of exercises_binding and exercises_course: one engine, one wording


def _reference(name):
    return exercises.reference(name)


@pytest.mark.parametrize("name", ALL)
def test_reference_passes_its_checker(name, capsys):
    assert exercises.check(name, _reference(name)) is True
    out = capsys.readouterr().out
    assert out.startswith(f"✓ {name}: all ") and "✗" not in out


@pytest.mark.parametrize("name", list(exercises.EXERCISES))
def test_every_registered_exercise_is_complete(name):
    exercise = exercises.EXERCISES[name]
    assert exercise.name == name and callable(exercise.reference) and callable(exercise.checker)
    assert exercise.notebook.isdigit() and len(exercise.notebook) == 2 and exercise.task.strip()


@pytest.mark.parametrize("name", ALL)
def test_unattempted_stub_is_reported_not_failed(name, capsys):
    def stub(*args): ...

    assert exercises.check(name, stub) is False
    assert capsys.readouterr().out.startswith(f"○ {name}: not attempted yet")


@pytest.mark.parametrize("name", ALL)
def test_not_implemented_is_reported_not_raised(name, capsys):
    def stub(*args):
        raise NotImplementedError

    assert exercises.check(name, stub) is False
    assert "not attempted yet" in capsys.readouterr().out


@pytest.mark.parametrize("name", ALL)
def test_student_exception_is_explained_not_raised(name, capsys):
    def broken(*args):
        raise ZeroDivisionError("oops")

    assert exercises.check(name, broken) is False
    out = capsys.readouterr().out
    assert out.startswith(f"✗ {name}: case 1 raised ZeroDivisionError: oops")
    assert " = " in out


@pytest.mark.parametrize("name", ALL)
def test_not_a_function_raises_type_error(name):
    with pytest.raises(TypeError, match="expected your function itself"):
        exercises.check(name, 42)


@pytest.mark.parametrize("name", ALL)
def test_quiet_mode_prints_nothing(name, capsys):
    assert exercises.check(name, _reference(name), verbose=False) is True
    assert exercises.check(name, lambda *args: None, verbose=False) is False
    assert capsys.readouterr().out == ""


def test_checkers_give_students_their_own_copies(capsys):
    def vandal(points, phi):
        result = _reference("rotate_polygon")(points.copy(), phi)
        points[:] = np.nan
        return result

    assert exercises.check_rotate_polygon(vandal) is True


def test_checks_are_deterministic(capsys):
    wrong = lambda a, b, c, d: (a * c, b * d)  # noqa: E731
    exercises.check_complex_product(wrong)
    first = capsys.readouterr().out
    exercises.check_complex_product(wrong)
    assert capsys.readouterr().out == first


def _mistakes():
    ref = _reference
    conj = np.array([1.0, -1.0, -1.0, -1.0])
    return [
        ("radians", lambda d: d * 180 / np.pi, "180/π"),
        ("normalize", lambda v: v / (v @ v), "not by v·v"),
        ("normalize", lambda v: v / np.sum(v), "not the sum"),
        ("complex_product", lambda a, b, c, d: (a * c + b * d, a * d + b * c), "i² = −1"),
        ("complex_product", lambda a, b, c, d: (a * d + b * c, a * c - b * d), "(imag, real)"),
        ("complex_product", lambda a, b, c, d: (a * c - b * d, a * d - b * c), "both terms positive"),
        ("rotate_polygon", lambda p, phi: ref("rotate_polygon")(p, -phi), "clockwise"),
        ("rotate_polygon", lambda p, phi: ref("rotate_polygon")(p, np.radians(phi)), "already in radians"),
        ("rotate_polygon", lambda p, phi: p, "unchanged"),
        ("quaternion_product", lambda p, q: ref("quaternion_product")(q, p), "q p instead of p q"),
        (
            "quaternion_product",
            lambda p, q: np.concatenate([[p[0] * q[0] - p[1:] @ q[1:]], p[0] * q[1:] + q[0] * p[1:]]),
            "cross product",
        ),
        (
            "quaternion_product",
            lambda p, q: ref("quaternion_product")(p, q) * [-1, 1, 1, 1] + [2 * p[0] * q[0], 0, 0, 0],
            "s1 s2 − v1·v2",
        ),
        ("rotate_vector", lambda v, q: ref("rotate_vector")(v, q * conj), "inverse rotation"),
        ("rotate_vector", lambda v, q: quat.multiply(q, np.concatenate([[0.0], v]))[1:], "conjugate q*"),
        ("rotate_vector", lambda v, q: v, "unchanged"),
        (
            "chain_points_2d",
            lambda a, lengths: ref("chain_points_2d")(np.diff(np.concatenate([[0], a])), lengths),
            "np.cumsum",
        ),
        ("chain_points_2d", lambda a, lengths: _from_x(a, lengths), "not (1, 0)"),
        ("tail_position", lambda sk, name: _walk(sk, name, lambda p, o: quat.multiply(o, p)), "parent * relative"),
        ("tail_position", lambda sk, name: _walk(sk, name, lambda p, o: o), "relative to its parent"),
        ("tail_position", lambda sk, name: ref("tail_position")(sk, name) - sk.root_position, "root_position"),
        ("point_segment_distance", lambda p, h, t: _line_distance(p, h, t), "clamp"),
        ("point_segment_distance", lambda p, h, t: np.linalg.norm(p - h), "head B only"),
        ("binding_weights", lambda d, e: d**-e, "divide by the sum"),
        ("binding_weights", lambda d, e: d**e / np.sum(d**e), "nearer bones"),
        ("skin_vertex", lambda p, w, t, q: w @ quat.rotate(p, q), "head t_i"),
        ("skin_vertex", lambda p, w, t, q: (quat.rotate(p, q) + t).mean(axis=0), "weight w_i"),
    ]


def _from_x(angles, lengths):
    points = np.concatenate([[0], np.cumsum(lengths * np.exp(1j * np.cumsum(angles)))])
    return np.stack([points.real, points.imag], axis=1)


def _walk(skeleton, name, compose):
    chain = [name]
    while skeleton.parent(chain[-1]) is not None:
        chain.append(skeleton.parent(chain[-1]))
    position, orientation = skeleton.root_position, quat.identity()
    for bone in reversed(chain):
        orientation = compose(orientation, skeleton.rotation(bone))
        position = position + quat.rotate([0, 1, 0], orientation) * skeleton.length(bone)
    return position


def _line_distance(point, head, tail):
    axis = tail - head
    s = (point - head) @ axis / (axis @ axis)
    return np.linalg.norm(point - (head + s * axis))


@pytest.mark.parametrize(("name", "mistake", "hint"), _mistakes(), ids=lambda v: v if isinstance(v, str) else "")
def test_typical_mistake_gets_a_hint(name, mistake, hint, capsys):
    assert exercises.check(name, mistake) is False
    out = capsys.readouterr().out
    assert out.startswith(f"✗ {name}: case ")
    assert "expected:" in out and "got:" in out
    if hint not in out.split("hint:", 1)[-1]:
        pytest.fail(out)


def test_wrong_shape_is_explained(capsys):
    assert exercises.check_chain_points_2d(lambda a, lengths: np.zeros((len(a), 2))) is False
    out = capsys.readouterr().out
    assert "expected shape (4, 2), got shape (3, 2)" in out


def test_complex_result_is_explained(capsys):
    def complex_points(points, phi):
        return (points[:, 0] + 1j * points[:, 1]) * np.exp(1j * phi)

    assert exercises.check_rotate_polygon(complex_points) is False
    assert "returned complex numbers" in capsys.readouterr().out


def test_non_numeric_result_is_explained(capsys):
    assert exercises.check_radians(lambda d: "3.14") is False
    assert "expected numbers" in capsys.readouterr().out


def test_nan_result_fails(capsys):
    assert exercises.check_radians(lambda d: np.nan) is False
    assert "differs from the reference" in capsys.readouterr().out


@pytest.mark.parametrize("name", ALL)
def test_case_options_are_checked(name):
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="n_cases"):
            exercises.check(name, _reference(name), n_cases=bad)
    assert exercises.check(name, _reference(name), n_cases=3, seed=99, verbose=False)


def test_unknown_exercise_names_the_known_ones():
    with pytest.raises(KeyError, match="complex_product"):
        exercises.reference("no_such_exercise")
    with pytest.raises(KeyError, match="no exercise called"):
        exercises.check("no_such_exercise", print)


def test_check_setup_reports_without_raising(capsys):
    report = exercises.check_setup()
    assert {"skinlab", "python", "numpy", "matplotlib", "ipywidgets", "rendering"} <= set(report)
    assert report["rendering"].startswith(("ok:", "unavailable:"))
    assert "rendering:" in capsys.readouterr().out


def test_check_setup_survives_a_missing_renderer(monkeypatch):
    monkeypatch.setitem(sys.modules, "skinlab.render.renderer", None)
    report = exercises.check_setup(verbose=False)
    assert report["rendering"].startswith("unavailable: skinlab.render.renderer cannot be imported")
