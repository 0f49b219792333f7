"""The checkers of notebooks 06-08: references pass, wrong answers fail with a hint, never raise."""

from __future__ import annotations

import math

import numpy as np
import pytest
from twins import twin

from skinlab import quaternion as quat
from skinlab.course import artifacts, keyframes, registry, speed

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


def _nlerp(q0, q1, u):
    q1 = -q1 if q0 @ q1 < 0 else q1
    blend = (1 - u) * q0 + u * q1
    return blend / np.linalg.norm(blend)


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


def test_nlerp_is_not_slerp(capsys):
    assert keyframes.check_slerp(_nlerp) is False
    assert "that is nlerp" in capsys.readouterr().out


@pytest.mark.parametrize("name", NAMES)
def test_a_common_mistake_gets_a_hint(name, capsys):
    wrong, hint = WRONG[name]
    assert registry.EXERCISES[name].checker(wrong) is False
    out = capsys.readouterr().out
    assert "✗" in out and "hint:" in out and hint in out


def test_references():
    assert keyframes._key_segment_reference(np.array([0.0, 3.0]), 1.42) == (0, pytest.approx(1.42 / 3))
    assert keyframes._key_segment_reference(np.array([0.0, 1.0, 2.0]), 5.0) == (1, 1.0)
    p = artifacts._lbs_twist_point_reference(np.array([1.0, 0.0, 0.0]), math.pi, 0.5)
    assert np.allclose(p, 0.0)
    assert speed._max_vertices_reference(20.0, 0.001, 60.0) == 0
    assert speed._max_vertices_reference(8.0, 0.0008, 60.0) == 10833


def test_checkers_reject_something_that_is_not_a_function():
    with pytest.raises(TypeError):
        keyframes.check_slerp(3)


def _negated(function, rows=slice(None)):
    """``function``'s quaternions with the given rows negated (the same rotations)."""

    def negated(*args):
        result = np.array(function(*args), dtype=np.float64)
        result[rows] *= -1.0
        return result

    return negated


_SPLIT_TWIN = twin(artifacts._split_twist_reference)
_SLERP_TWIN = twin(keyframes._slerp_reference)


@pytest.mark.parametrize("rows", [slice(None), slice(0, 1)], ids=["all", "first"])
def test_split_twist_accepts_the_negated_quaternions(rows, capsys):
    assert artifacts.check_split_twist(_negated(_SPLIT_TWIN, rows)) is True
    assert capsys.readouterr().out.startswith("✓ split_twist")


def test_slerp_accepts_the_negated_quaternion(capsys):
    assert keyframes.check_slerp(_negated(_SLERP_TWIN)) is True
    assert capsys.readouterr().out.startswith("✓ slerp")


def test_split_twist_still_rejects_a_different_rotation(capsys):
    assert artifacts.check_split_twist(lambda a, n: _SPLIT_TWIN(-a, n)) is False
    assert "differs from the reference" in capsys.readouterr().out
