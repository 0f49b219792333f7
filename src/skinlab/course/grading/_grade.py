"""Grading one answer: its process (:mod:`._sandbox`), the exercise's own checker, hidden cases, partial credit.

The checker of the registry runs here, in the grader, on cases drawn from a fresh seed, with a
*proxy* in place of the student's function: the proxy sends each call's arguments to the
answer's process and returns what comes back. So the expected values are computed where the
answer cannot reach them, and the checker's comparison and tolerances are the notebook's.
The checker is called undecorated (``__wrapped__``): the answer's code never runs in this
process, so the notebook's guard has nothing to watch here; the answer's process enforces
the exercise's ``forbidden`` instead (:func:`setup`).

**Partial credit.** A checker stops at the first case that differs. When it does, the grader
runs it once more with the reference alone to learn every call's arguments, asks the answer
for the calls it has not answered yet in one exchange, and runs the checker again once per
call ``k`` at which the answer returned a value, with the answer's result at call ``k`` and the
reference's at every other: the score is the share of calls whose result the checker accepts
(a call that raised or returned ``None`` fails without a run).
"""

from __future__ import annotations

import contextlib
import importlib
import io
import secrets
from collections.abc import Callable
from dataclasses import dataclass

from skinlab.core import quaternion as quat
from skinlab.course.grading import _toolkit
from skinlab.course.grading._sandbox import Sandbox, Stopped
from skinlab.course.grading.points import POINTS

TIMEOUT = 20.0
"""Default wall-clock seconds for one exercise: its process's start, loading and every call."""
BLOCKED = (
    "skinlab", "scipy", "robust_laplacian", "embreex", "trimesh", "igl", "pyquaternion", "quaternion",
    "transforms3d", "pytransform3d", "moderngl", "OpenGL",
)  # fmt: skip
"""Packages no answer may import when graded (skinlab itself, and libraries that do the course's work)."""
_HOMES = ("builtins", "math", "numpy", "numpy.linalg")
VALUE_KINDS = frozenset({"predict", "glsl"})
"""Exercise kinds whose answer is a value (a number, a pick, GLSL source), not a function."""


@dataclass(frozen=True)
class ExerciseGrade:
    """The grade of one exercise.

    Attributes
    ----------
    name : str
        The exercise.
    score : float
        Points earned, ``0 <= score <= max_score`` (rounded to 2 decimals).
    max_score : float
        The exercise's points (:data:`skinlab.course.grading.POINTS`).
    reason : str
        One line: why points were lost (the checker's first complaint, a timeout, a forbidden
        import, ...), or that every hidden case passed.
    """

    name: str
    score: float
    max_score: float
    reason: str


def _homes(target) -> list[list[str]]:
    """``[module, name]`` where ``target`` sits in builtins, math or numpy (the first found), else ``[]``."""
    for home in _HOMES:
        for name, value in vars(importlib.import_module(home)).items():
            if value is target:
                return [[home, name]]
    return []


def prefix_verdict(name: str, exercise) -> bool | None:
    """``exercise``'s prefix rules on the qualified ``name``: True forbidden, False allowed, None no rule.

    The rules are the exercise's ``forbidden_modules`` and ``allowed`` prefixes (where the
    registry's :class:`~skinlab.course._checking.Exercise` has them); the longest matching
    prefix decides, so an allowed ``skinlab.core.quaternion.multiply`` wins over ``skinlab``.
    """
    rules = {p: True for p in getattr(exercise, "forbidden_modules", ())}
    rules.update({p: False for p in getattr(exercise, "allowed", ())})
    matches = [p for p in rules if name == p or name.startswith(p + ".")]
    return rules[max(matches, key=len)] if matches else None


def _module_rule(prefix: str) -> tuple[list[str], list[list[str]]]:
    """A forbidden prefix outside skinlab: (packages to block, ``[module, name]`` to stub in the answer's process).

    A module numpy itself loads (``numpy.lib.scimath``) cannot be kept from being imported, so
    its functions are stubbed; another module is blocked; a function of builtins, math or numpy
    is stubbed. Prefixes into ``sys``, ``threading`` and ``inspect`` (the notebook's tampering
    rules) are left out: in the answer's process there is nothing for them to reach.
    """
    head = prefix.split(".")[0]
    if head in ("skinlab", "sys", "threading", "inspect"):
        return [], []
    try:
        module = importlib.import_module(prefix)
    except ImportError:
        module = None
    if module is None:
        owner, _, attribute = prefix.rpartition(".")
        try:
            owner_module = importlib.import_module(owner)
        except (ImportError, ValueError):
            return [head], []
        return [], _homes(getattr(owner_module, attribute)) if hasattr(owner_module, attribute) else []
    if head != "numpy":
        return [prefix], []
    public = [n for n, v in vars(module).items() if callable(v) and not n.startswith("_")]
    return [], [[prefix, n] for n in public]


def _offered(name: str, exercise) -> bool:
    """Whether the answer's ``quat`` offers ``name``: allowed by a prefix, or neither forbidden by one nor listed."""
    verdict = prefix_verdict(f"{quat.__name__}.{name}", exercise)
    return verdict is False or (verdict is None and not any(getattr(quat, name) is t for t in exercise.forbidden))


def setup(exercise) -> dict:
    """What the answer's process of ``exercise`` (a registry :class:`~skinlab.course._checking.Exercise`) is told.

    Returns
    -------
    dict
        ``name``; ``value`` (a value exercise); ``toolkit``, the :mod:`._toolkit` functions
        whose skinlab twin the exercise allows (:func:`_offered`);
        ``forbidden``, ``[module, name]`` of each forbidden function outside skinlab
        (builtins, math, numpy), stubbed there; ``no_complex`` (``complex`` is forbidden:
        complex constants are too); ``blocked``, the packages not importable: :data:`BLOCKED`
        and the forbidden modules outside skinlab (:func:`_module_rule`).
    """
    forbidden = tuple(exercise.forbidden)
    blocked, pairs = list(BLOCKED), []
    for target in forbidden:
        home = _homes(target)
        module = getattr(target, "__module__", None) or ""
        if home:
            pairs += home
        elif module and not module.startswith("skinlab"):
            blocked.append(module.split(".")[0])
    for prefix in getattr(exercise, "forbidden_modules", ()):
        more_blocked, more_pairs = _module_rule(prefix)
        blocked += more_blocked
        pairs += [pair for pair in more_pairs if pair not in pairs]
    toolkit = [n for n in _toolkit.NAMES if _offered(n, exercise)]
    return {
        "name": exercise.name,
        "value": exercise.kind in VALUE_KINDS,
        "toolkit": toolkit,
        "forbidden": pairs,
        "no_complex": complex in forbidden,
        "blocked": sorted(set(blocked)),
    }


class _Calls:
    """The proxy's memory: each call's arguments and the answer's reply, by the call's number in a checker run."""

    def __init__(self, box: Sandbox, reference: Callable):
        self.box, self.reference, self.replies, self.arguments = box, reference, {}, {}

    def proxy(self, student_at: int | None = None) -> tuple[Callable, list]:
        """A stand-in for the student's function, and the list counting its calls.

        ``student_at=None``: every call goes to the answer; else only call number
        ``student_at`` does and the others get the reference's result.
        """
        count = []

        def answer(*args):
            number = len(count)
            count.append(number)
            self.arguments.setdefault(number, args)
            if student_at is not None and number != student_at:
                return self.reference(*args)
            if number not in self.replies:
                self.replies[number] = self.box.call(args)
            return _result(self.replies[number])

        return answer, count

    def fetch(self, numbers) -> None:
        """Ask the answer for every call in ``numbers`` not answered yet, in one exchange."""
        missing = [n for n in numbers if n not in self.replies]
        self.replies.update(zip(missing, self.box.call_many([self.arguments[n] for n in missing])))

    def returned(self, number: int) -> bool:
        """Whether the answer returned something at call ``number`` (not an error, ``None`` or ``...``)."""
        reply = self.replies[number]
        return "result" in reply and reply["result"] is not None


class _AnswerError(Exception):
    """What the answer raised, re-raised in the grader for the checker to report."""


def _result(reply: dict):
    if "result" in reply:
        return reply["result"]
    kind = str(reply.get("type", ""))
    if kind == "NotImplementedError":
        raise NotImplementedError(reply.get("error", ""))
    raise _AnswerError(str(reply.get("error", "the answer failed")))


def complaint(report: str) -> str:
    """The first line of a checker's report that says what is wrong (✗ or ○), cut to one line."""
    lines = [line.strip() for line in report.splitlines()]
    marked = [line for line in lines if line[:1] in ("✗", "○")]
    return (marked or [line for line in lines if line] or ["the checker rejected the answer"])[0][:300]


def _check(checker: Callable, answer, **options) -> tuple[bool, str]:
    """Run ``checker(answer, verbose=True, **options)``, its report captured: (passed, report)."""
    report = io.StringIO()
    try:
        with contextlib.redirect_stdout(report):
            passed = bool(checker(answer, verbose=True, **options))
    except Stopped:
        raise
    except Exception as error:  # a checker that cannot read an answer rejects it
        return False, f"✗ the checker could not use the answer: {type(error).__name__}: {error}"
    return passed, report.getvalue()


def _function_grade(exercise, box: Sandbox, seed: int, points: float) -> ExerciseGrade:
    checker = unguarded(exercise)
    calls = _Calls(box, exercise.reference)
    answer, count = calls.proxy()
    passed, report = _check(checker, answer, seed=seed)
    if passed:
        return ExerciseGrade(exercise.name, float(points), float(points), f"all {len(count)} hidden cases passed")
    reason = complaint(report)
    reference_only, total = calls.proxy(student_at=-1)
    _check(checker, reference_only, seed=seed)
    calls.fetch(range(len(total)))
    right = sum(_check(checker, calls.proxy(k)[0], seed=seed)[0] for k in range(len(total)) if calls.returned(k))
    cases = max(len(total), 1)
    return ExerciseGrade(exercise.name, round(points * right / cases, 2), float(points), f"{right}/{cases}: {reason}")


def _value_grade(exercise, value, seed: int, timeout: float, points: float) -> ExerciseGrade:
    if exercise.kind == "glsl":
        from skinlab.course.grading._glsl import check_glsl

        passed, reason = check_glsl(exercise, value, seed, timeout)
    else:
        passed, report = _check(unguarded(exercise), value)
        reason = "right" if passed else complaint(report)
    return ExerciseGrade(exercise.name, float(points) if passed else 0.0, float(points), reason)


def unguarded(exercise) -> Callable:
    """``exercise``'s checker without the notebook's in-process guard (``Exercise.check`` where the registry has it)."""
    return getattr(exercise, "check", None) or getattr(exercise.checker, "__wrapped__", exercise.checker)


def exercise_named(name: str):
    """The registry's exercise ``name``; :class:`ValueError` naming the known ones otherwise."""
    from skinlab.course.registry import EXERCISES

    if name not in EXERCISES:
        raise ValueError(f"name: no exercise called {name!r}; exercises are {list(EXERCISES)}")
    return EXERCISES[name]


def grade_answer(name: str, source: str, *, seed: int | None = None, timeout: float = TIMEOUT) -> ExerciseGrade:
    """Grade the answer ``source`` to exercise ``name`` in isolation, on hidden cases.

    Parameters
    ----------
    name : str
        The exercise (a key of :data:`skinlab.course.registry.EXERCISES`).
    source : str
        Python code defining ``name`` (a function, or for a prediction or GLSL exercise a
        value), with any helpers it needs; only its imports, definitions and assignments to
        plain names run, in a fresh process without skinlab (:mod:`._child`). ``np``,
        ``math`` and the exercise's allowed ``quat`` functions are given, as the notebooks
        import them.
    seed : int, optional
        Seed of the hidden cases; default a fresh random one.
    timeout : float
        Wall-clock seconds for the whole exercise.

    Returns
    -------
    ExerciseGrade
        Never raises for a bad answer: a crash, a timeout or a forbidden use scores 0 with
        the reason.

    Notes
    -----
    Not thread-safe: the checker's report, whose first complaint becomes the reason, is
    captured by redirecting ``sys.stdout`` (grade several answers at once in processes).

    Raises
    ------
    ValueError
        ``name`` is no exercise.
    """
    from skinlab.course.grading._answers import runnable

    exercise = exercise_named(name)
    points = float(POINTS[name])
    seed = secrets.randbelow(2**31) if seed is None else int(seed)
    try:
        with Sandbox({**setup(exercise), "source": runnable(source)}, timeout) as box:
            first = box.reply()
            if "error" in first:
                return ExerciseGrade(name, 0.0, points, str(first["error"])[:300])
            if exercise.kind in VALUE_KINDS:
                return _value_grade(exercise, first.get("value"), seed, timeout, points)
            return _function_grade(exercise, box, seed, points)
    except Stopped as stopped:
        return ExerciseGrade(name, 0.0, points, str(stopped))
