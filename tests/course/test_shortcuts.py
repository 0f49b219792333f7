"""Every exercise rejects a solution that uses the package function it asks the student to write."""

from __future__ import annotations

import sys
import threading

import pytest

from skinlab.core import quaternion as quat
from skinlab.course import quaternions, registry
from skinlab.course._checking import FUNCTION_KINDS, ForbiddenCall, forbidden_uses, guarded

FUNCTIONS = [name for name, e in registry.EXERCISES.items() if e.kind in FUNCTION_KINDS]


def _delegating(target):
    """A 'solution' that hands its arguments to ``target`` (the shortcut)."""

    def shortcut(*args):
        return target(*args)

    return shortcut


def _hidden(target):
    """The same shortcut, reached through getattr at run time (invisible to reading the code)."""
    owner = sys.modules[target.__module__]
    path = target.__qualname__.split(".")

    def shortcut(*args):
        found = owner
        for part in path:
            found = getattr(found, part)
        return found(*args)

    return shortcut


@pytest.mark.parametrize("name", FUNCTIONS)
def test_every_function_exercise_forbids_its_reference_and_a_package_function(name):
    exercise = registry.EXERCISES[name]
    assert exercise.forbidden[0] is exercise.reference
    assert all(callable(f) for f in exercise.forbidden)


@pytest.mark.parametrize("name", FUNCTIONS)
@pytest.mark.parametrize("disguise", [_delegating, _hidden], ids=["read", "run"])
def test_calling_the_reference_is_rejected_with_the_reason(name, disguise, capsys):
    exercise = registry.EXERCISES[name]
    assert exercise.checker(disguise(exercise.reference)) is False
    out = capsys.readouterr().out
    assert out.startswith(f"✗ {name}: your function uses ") and "package function this exercise asks you" in out


@pytest.mark.parametrize("name", FUNCTIONS)
def test_the_honest_reference_still_passes(name, capsys):
    assert registry.EXERCISES[name].checker(registry._reference(name)) is True
    assert capsys.readouterr().out.startswith(f"✓ {name}")


PACKAGE_SHORTCUTS = [
    (name, target)
    for name, e in registry.EXERCISES.items()
    if e.kind in FUNCTION_KINDS
    for target in e.forbidden[1:]
    if getattr(target, "__module__", "").startswith("skinlab")
]


@pytest.mark.parametrize(
    ("name", "target"), PACKAGE_SHORTCUTS, ids=[f"{n}-{t.__qualname__}" for n, t in PACKAGE_SHORTCUTS]
)
def test_a_package_function_is_named_when_read_in_the_code(name, target):
    assert target in forbidden_uses(_delegating(target), registry.EXERCISES[name].forbidden)


def test_rotate_vector_by_the_package_is_rejected_both_ways(capsys):
    def by_alias(v, q):
        return quat.rotate(v, q)

    def by_getattr(v, q):
        return getattr(quat, "ro" + "tate")(v, q)

    for shortcut in (by_alias, by_getattr):
        assert quaternions.check_rotate_vector(shortcut) is False
        assert "skinlab.core.quaternion.rotate" in capsys.readouterr().out


def test_a_shortcut_in_a_nested_function_is_read(capsys):
    def nested(v, q):
        def inner():
            return quat.to_matrix(q) @ v

        return inner()

    assert forbidden_uses(nested, quaternions.check_rotate_vector.exercise.forbidden) == [quat.to_matrix]


def test_except_exception_cannot_swallow_the_stop():
    def sneaky(v, q):
        try:
            return quat.rotate(v, q)
        except Exception:
            return v

    with pytest.raises(ForbiddenCall):
        guarded(sneaky, (quat.rotate,))([1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0])


@pytest.mark.filterwarnings("ignore::pytest.PytestUnhandledThreadExceptionWarning")  # the stop ends the thread
def test_the_guard_watches_threads_started_during_the_call_and_restores_the_hooks():
    seen = []

    def elsewhere():
        seen.append(quat.rotate([1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]))

    def student(v, q):
        thread = threading.Thread(target=elsewhere)
        thread.start()
        thread.join()
        return v

    with pytest.raises(ForbiddenCall, match="skinlab.core.quaternion.rotate"):
        guarded(student, (quat.rotate,))([1.0, 0.0, 0.0], None)
    assert seen == [] and sys.getprofile() is None and threading.getprofile() is None


def test_exercise_check_is_the_same_checker_without_the_in_process_guard(capsys):
    # the summative grader calls Exercise.check with a proxy whose calls run in another process
    exercise = registry.EXERCISES["rotate_vector"]
    shortcut = _delegating(quat.rotate)
    assert exercise.checker(shortcut) is False
    assert exercise.check(shortcut, n_cases=5, seed=123, verbose=False) is True
    assert exercise.check(lambda p, q: p, n_cases=5, seed=123, verbose=False) is False
    assert exercise.forbidden_modules[:2] == ("skinlab", "scipy.spatial.transform")
    assert "skinlab.core.quaternion.multiply" in exercise.allowed
