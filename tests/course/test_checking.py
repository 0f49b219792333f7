"""skinlab.course._checking: every chapter's checkers pass their references, give mistakes
hints and never raise; the prediction kind."""

from __future__ import annotations

import math

import numpy as np
import pytest
from twins import twin

from skinlab import quaternion as quat
from skinlab.course import artifacts, bone_chains, complex_numbers, registry, speed, start
from skinlab.course._checking import FUNCTION_KINDS, KINDS

ALL = [name for name, e in registry.EXERCISES.items() if e.kind in FUNCTION_KINDS]  # one engine, one wording


def _reference(name):
    return registry._reference(name)


def _unguarded(name):
    """The reference as a different function, to build mistakes from (see tests/course/twins.py)."""
    return twin(_reference(name))


@pytest.mark.parametrize("name", ALL)
def test_reference_passes_its_checker(name, capsys):
    assert registry.EXERCISES[name].checker(_reference(name)) is True
    out = capsys.readouterr().out
    assert out.startswith(f"✓ {name}: all ") and "✗" not in out


@pytest.mark.parametrize("name", list(registry.EXERCISES))
def test_every_registered_exercise_is_complete(name):
    exercise = registry.EXERCISES[name]
    assert exercise.name == name and callable(exercise.reference) and callable(exercise.checker)
    assert exercise.notebook.isdigit() and len(exercise.notebook) == 2 and exercise.task.strip()


@pytest.mark.parametrize("name", ALL)
def test_unattempted_stub_is_reported_not_failed(name, capsys):
    def stub(*args): ...

    assert registry.EXERCISES[name].checker(stub) is False
    assert capsys.readouterr().out.startswith(f"○ {name}: not attempted yet")


@pytest.mark.parametrize("name", ALL)
def test_not_implemented_is_reported_not_raised(name, capsys):
    def stub(*args):
        raise NotImplementedError

    assert registry.EXERCISES[name].checker(stub) is False
    assert "not attempted yet" in capsys.readouterr().out


@pytest.mark.parametrize("name", ALL)
def test_student_exception_is_explained_not_raised(name, capsys):
    def broken(*args):
        raise ZeroDivisionError("oops")

    assert registry.EXERCISES[name].checker(broken) is False
    out = capsys.readouterr().out
    assert out.startswith(f"✗ {name}: case 1 raised ZeroDivisionError: oops")
    assert " = " in out


@pytest.mark.parametrize("name", ALL)
def test_not_a_function_raises_type_error(name):
    with pytest.raises(TypeError, match="expected your function itself"):
        registry.EXERCISES[name].checker(42)


@pytest.mark.parametrize("name", ALL)
def test_quiet_mode_prints_nothing(name, capsys):
    assert registry.EXERCISES[name].checker(_reference(name), verbose=False) is True
    assert registry.EXERCISES[name].checker(lambda *args: None, verbose=False) is False
    assert capsys.readouterr().out == ""


def test_checkers_give_students_their_own_copies(capsys):
    def vandal(points, phi):
        result = _unguarded("rotate_polygon")(points.copy(), phi)
        points[:] = np.nan
        return result

    assert complex_numbers.check_rotate_polygon.exercise.check(vandal) is True


def test_checks_are_deterministic(capsys):
    wrong = lambda a, b, c, d: (a * c, b * d)  # noqa: E731
    complex_numbers.check_complex_product(wrong)
    first = capsys.readouterr().out
    complex_numbers.check_complex_product(wrong)
    assert capsys.readouterr().out == first


def _mistakes():
    ref = _unguarded
    multiply = twin(quat.multiply)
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
        ("rotate_vector", lambda v, q: multiply(q, np.concatenate([[0.0], v]))[1:], "conjugate q*"),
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
        ("cotangent_weight", lambda p, q, a, b: 2 * ref("cotangent_weight")(p, q, a, b), "half the sum"),
        ("cotangent_weight", lambda p, q, a, b: 0.5 * (1 / _cot(a, p, q) + 1 / _cot(b, p, q)), "cos / sin"),
        ("cotangent_weight", lambda p, q, a, b: 0.5 * (_cot(p, q, a) + _cot(p, q, b)), "opposite the edge"),
        ("heat_jacobi_step", _gauss_seidel_step, "(Jacobi)"),
        ("heat_jacobi_step", lambda c, m, h, p, w: ref("heat_jacobi_step")(c, 1.0, h, p, w), "by the mass"),
    ]


def _cot(apex, u, v):
    """Cotangent of the angle at apex, from the angle itself (arccos of the normalized dot product)."""
    e1, e2 = u - apex, v - apex
    return 1.0 / np.tan(np.arccos(e1 @ e2 / np.linalg.norm(e1) / np.linalg.norm(e2)))


def _gauss_seidel_step(cot, mass, heat, source, w):
    w = np.array(w, dtype=float)
    for i in range(len(w)):
        w[i] = (mass[i] * heat[i] * source[i] + cot[i] @ w) / (cot[i].sum() + mass[i] * heat[i])
    return w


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
    # the mistakes are built from twins of package functions, so they are checked without the guard
    assert registry.EXERCISES[name].check(mistake) is False
    out = capsys.readouterr().out
    assert out.startswith(f"✗ {name}: case ")
    assert "expected:" in out and "got:" in out
    if hint not in out.split("hint:", 1)[-1]:
        pytest.fail(out)


def test_wrong_shape_is_explained(capsys):
    assert bone_chains.check_chain_points_2d(lambda a, lengths: np.zeros((len(a), 2))) is False
    out = capsys.readouterr().out
    assert "expected shape (4, 2), got shape (3, 2)" in out


def test_complex_result_is_explained(capsys):
    def complex_points(points, phi):
        return (points[:, 0] + 1j * points[:, 1]) * np.exp(1j * phi)

    assert complex_numbers.check_rotate_polygon(complex_points) is False
    assert "returned complex numbers" in capsys.readouterr().out


def test_non_numeric_result_is_explained(capsys):
    assert start.check_radians(lambda d: "3.14") is False
    assert "expected numbers" in capsys.readouterr().out


def test_nan_result_fails(capsys):
    assert start.check_radians(lambda d: np.nan) is False
    assert "differs from the reference" in capsys.readouterr().out


@pytest.mark.parametrize("name", ALL)
def test_case_options_are_checked(name):
    for bad, error in ((0, ValueError), (-1, ValueError), (2.5, TypeError), (True, TypeError)):
        with pytest.raises(error, match="n_cases"):
            registry.EXERCISES[name].checker(_reference(name), n_cases=bad)
    assert registry.EXERCISES[name].checker(_reference(name), n_cases=3, seed=99, verbose=False)


def test_unknown_exercise_names_the_known_ones():
    with pytest.raises(KeyError, match="complex_product"):
        registry._reference("no_such_exercise")


def test_the_registry_hands_out_no_answers():
    public = [name for name in dir(registry) if not name.startswith("_")]
    assert not [name for name in public if "reference" in name or "solution" in name or name == "check"]


def test_same_rotations_takes_each_quaternion_up_to_its_own_sign():
    from skinlab.course._checking import same_rotations

    q = quat.from_axis_angle([0.0, 1.0, 0.0], [0.3, 1.2])
    assert same_rotations(np.stack([q[0], -q[1]]), q)
    assert not same_rotations(quat.conjugate(q), q)
    assert not same_rotations(q[:, :3], q[:, :3])


NAMES = ("key_segment", "slerp", "lbs_twist_point", "split_twist", "align_hemisphere", "fit_line", "max_vertices")


@pytest.mark.parametrize("name", NAMES)
def test_the_reference_passes_and_is_registered(name, capsys):
    checker = registry.EXERCISES[name].checker
    assert checker(registry.EXERCISES[name].reference) is True
    assert "✓" in capsys.readouterr().out
    assert registry.EXERCISES[name].checker is checker
    assert registry.EXERCISES[name].notebook in ("06", "07", "08")


@pytest.mark.parametrize("name", NAMES)
def test_a_stub_is_not_attempted(name, capsys):
    def stub(*args): ...

    assert registry.EXERCISES[name].checker(stub) is False
    assert "not attempted yet" in capsys.readouterr().out


@pytest.mark.parametrize("name", NAMES)
def test_a_crashing_function_is_reported(name, capsys):
    def crash(*args):
        raise ZeroDivisionError("oops")

    assert registry.EXERCISES[name].checker(crash) is False
    assert "✗" in capsys.readouterr().out


def _unflipped_slerp(q0, q1, u):
    """slerp without the shorter-arc flip: the long way round when q0 . q1 < 0."""
    omega = math.acos(np.clip(q0 @ q1, -1.0, 1.0))
    if math.sin(omega) < 1e-9:
        return q0
    return (math.sin((1 - u) * omega) * q0 + math.sin(u * omega) * q1) / math.sin(omega)


_LBS_TWIN = twin(artifacts._lbs_twist_point_reference)


_FIT_TWIN = twin(speed._fit_line_reference)


WRONG = {
    "key_segment": (lambda times, t: (0, (t - times[0]) / (times[-1] - times[0])), "interval"),
    "slerp": (lambda q0, q1, u: _unflipped_slerp(q0, q1, u), "negate q1"),
    "lbs_twist_point": (lambda v, a, w: _LBS_TWIN(v, a, 1 - w), "1 - w"),
    "split_twist": (lambda a, n: np.tile(quat.from_axis_angle([0, 1, 0], a), (n, 1)), "angle / n"),
    "align_hemisphere": (lambda r, q: q if q[0] >= 0 else -q, "reference · q"),
    "fit_line": (lambda x, y: _FIT_TWIN(x, y)[::-1], "intercept first"),
    "max_vertices": (lambda f, p, fps: (1 / fps - f) / p, "1000 / fps"),
}


@pytest.mark.parametrize("name", NAMES)
def test_a_common_mistake_gets_a_hint(name, capsys):
    wrong, hint = WRONG[name]
    assert registry.EXERCISES[name].check(wrong) is False
    out = capsys.readouterr().out
    assert "✗" in out and "hint:" in out and hint in out


PREDICTIONS = [name for name, e in registry.EXERCISES.items() if e.kind == "predict"]


WRONG_PREDICTIONS = {
    "product_angle": (30.0, "adds their angles"),
    "winning_bone": ("hand", "distance to the bone's segment"),
    "slerp_midpoint": (150.0, "long way round"),
    "larger_frame_ms": (100.3, "add the fixed cost"),
}
"""A common wrong prediction of each prediction exercise, and a piece of the hint it gets."""


RIGHT_IN_OTHER_WORDS = {
    "product_angle": -90.0,
    "winning_bone": " Arm",
    "slerp_midpoint": 330.0,
    "larger_frame_ms": 112.2,
}
"""Each prediction's answer written another correct way (another turn, other case, rounded)."""


def test_every_notebook_from_01_to_08_has_an_exercise_of_a_new_kind():
    new = {e.notebook for e in registry.EXERCISES.values() if e.kind != "function"}
    assert new >= {f"{n:02d}" for n in range(1, 9)}
    assert {e.kind for e in registry.EXERCISES.values()} == set(KINDS)


def test_every_prediction_has_a_wrong_answer_here():
    assert set(PREDICTIONS) == set(WRONG_PREDICTIONS) == set(RIGHT_IN_OTHER_WORDS)


@pytest.mark.parametrize("name", PREDICTIONS)
def test_the_right_prediction_passes(name, capsys):
    exercise = registry.EXERCISES[name]
    assert exercise.checker(exercise.reference()) is True
    assert capsys.readouterr().out.startswith(f"✓ {name}: your prediction")


@pytest.mark.parametrize("name", PREDICTIONS)
def test_a_right_prediction_written_another_way_passes(name, capsys):
    assert registry.EXERCISES[name].checker(RIGHT_IN_OTHER_WORDS[name]) is True
    assert capsys.readouterr().out.startswith(f"✓ {name}")


@pytest.mark.parametrize("name", PREDICTIONS)
def test_a_wrong_prediction_fails_with_a_hint_and_keeps_the_answer_hidden(name, capsys):
    wrong, hint = WRONG_PREDICTIONS[name]
    exercise = registry.EXERCISES[name]
    assert exercise.checker(wrong) is False
    out = capsys.readouterr().out
    assert out.startswith(f"✗ {name}: your prediction") and hint in out
    assert str(exercise.reference()) not in out


@pytest.mark.parametrize("name", PREDICTIONS)
def test_an_unmade_prediction_is_not_attempted(name, capsys):
    assert registry.EXERCISES[name].checker(...) is False
    assert capsys.readouterr().out.startswith(f"○ {name}: not attempted yet")


@pytest.mark.parametrize("name", PREDICTIONS)
def test_a_function_is_not_a_prediction(name):
    with pytest.raises(TypeError, match=f"check_{name}: expected your "):
        registry.EXERCISES[name].checker(lambda: registry.EXERCISES[name].reference())
