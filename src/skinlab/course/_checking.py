"""The engine shared by the exercise checkers of the chapter modules (``check_<exercise>``).

A checker is marked with the :func:`exercise` decorator (listed, by hand, in
:data:`skinlab.course.registry.EXERCISE_CHECKERS`), builds its seeded cases with
:func:`make_cases` and, when its results are numbers compared with a tolerance, hands them
to :func:`run`, which prints the verdict. Checkers with their own comparison use the pieces
:func:`printer`, :func:`check_callable` and :func:`call`, so that every checker rejects a
non-function, reports an unfinished function and explains a crash in the same words.

**What these checks are.** They help a student learn, in the notebook's own process; they are
not an exam. Code in that process can always defeat a check in it (replace the checker, call
it in a loop until it says yes, copy the reference's source). Graded work is checked in
isolation by ``skinlab grade`` (:mod:`skinlab.course.grading`), which runs each answer in its
own process and calls these checkers through :attr:`Exercise.check`, the checker without the
in-process guard.

**Forbidden shortcuts.** Each exercise declares what would answer it for the student
(``forbidden`` functions, ``forbidden_modules`` prefixes, ``allowed`` prefixes), and the checker
rejects a solution that uses one, before running it and while it runs: the guard that does so
is :mod:`skinlab.course._guard`.

The expected values are computed after the student's function has returned, in a frame that
has gone before the next case runs, so reading the checker's frames finds no answer. A checker
whose module, this engine or its guard had one of its names replaced (``chapter.run = ...``)
refuses to run.

The references live in the chapter modules as private functions (``_<name>_reference``);
the notebooks never see them, and :mod:`skinlab.course.registry` gives them out only to the
tests. Prediction exercises (``kind="predict"``) are checked values, not functions: a number
calls nothing, so they declare no forbidden functions; :mod:`skinlab.course._predictions` judges them.

**Every correct answer passes.** Lists and tuples are accepted where arrays are. A float32
answer is compared at float32 precision (:data:`FLOAT32_RTOL`), and the verdict says so; a
float64 answer that agrees only to that precision passes too, with a note. A rotation is a unit
quaternion up to sign (``q`` and ``-q`` are the same rotation): checkers whose answers are
rotations compare them with :func:`same_rotations`, and prediction checkers compare angles
modulo 360°.
"""

from __future__ import annotations

import builtins
import copy
import functools
import inspect
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_int
from skinlab.course import _guard
from skinlab.course._guard import (
    PACKAGE,
    PEERS,
    TAMPERING,
    ForbiddenCall,
    Rules,
    codes,
    forbidden_uses,
    guarded,
    itself_forbidden,
    same_function,
    shortcut_message,
)

RTOL = 1e-7
"""Relative tolerance of :func:`agree` for float64 answers."""
ATOL = 1e-9
"""Absolute tolerance of :func:`agree` for float64 answers."""
FLOAT32_RTOL = 1e-5
"""Relative tolerance for float32 answers (float32's epsilon is 1.2e-7; a few operations lose more)."""
FLOAT32_ATOL = 1e-6
"""Absolute tolerance for float32 answers."""


@dataclass(frozen=True)
class Exercise:
    """One exercise.

    Attributes
    ----------
    name : str
        The function name the notebook asks for.
    notebook : str
        Notebook that poses it, e.g. ``"01"``.
    task : str
        One-line statement.
    reference : callable
        The reference solution (private to the checker and the tests).
    checker : callable
        ``checker(answer, n_cases=..., seed=..., verbose=...) -> bool``, guarded against the
        forbidden functions: what the notebook calls.
    kind : str
        One of :data:`KINDS`.
    forbidden : tuple of callable
        What a solution must not use anywhere: the exercise's own reference first, then the
        package functions (and builtins, types) that would answer it.
    forbidden_modules : tuple of str
        Prefixes of qualified names (``module.qualname``) the student's code must not call
        (empty for values and GLSL).
    allowed : tuple of str
        Prefixes inside ``forbidden_modules`` that the exercise's text lets the student use.
    check : callable or None
        The same checker without the in-process guard, for an answer that runs elsewhere (the
        summative grader's proxy, whose calls run in another process).
    """

    name: str
    notebook: str
    task: str
    reference: Callable
    checker: Callable
    kind: str = "function"
    forbidden: tuple = ()
    forbidden_modules: tuple = ()
    allowed: tuple = ()
    check: Callable | None = None


KINDS = {
    "function": "write a Python function",
    "predict": "predict a number or pick an answer, then run",
    "derivation": "a derivation step, checked numerically",
    "glsl": "write GLSL, compiled in skinlab's shader and run on the GPU",
    "dqs": "dual quaternion skinning blend",
    "tree": "forward kinematics over a branching tree",
}
"""Exercise kinds -> what the student does."""

FUNCTION_KINDS = frozenset({"function", "derivation", "dqs", "tree"})
"""The kinds whose answer is a Python function (guarded against the forbidden functions)."""


_LATER = object()
"""Marks a name that the checker's module defines after the checker (a helper below it)."""


def _snapshot(function: Callable) -> dict:
    """The global names ``function``'s code loads, with their values now (to detect a monkeypatch)."""
    names = set()
    for inner in codes(function.__code__):
        names.update(inner.co_names)
    scope = function.__globals__
    return {n: scope.get(n, _LATER) for n in names if n in scope or not hasattr(builtins, n)}


def _replaced(checker: Callable, snapshot: dict) -> list[str]:
    """The names of the checker's module, of this engine and of its guard that were replaced since import.

    A name the module defined after the checker cannot be compared with its first value; it
    counts as replaced when it is now a function from another module (a student's cell).
    """
    scope = checker.__globals__
    module = scope["__name__"]
    changed = [
        n
        for n, v in snapshot.items()
        if (scope.get(n, _LATER) is not v and v is not _LATER)
        or (v is _LATER and inspect.isfunction(scope.get(n)) and scope[n].__module__ != module)
    ]
    engine = [f"{m}.{n}" for (m, n), v in _ENGINE.items() if vars(sys.modules[m]).get(n) is not v]
    return [f"{module}.{n}" for n in changed] + engine


def exercise(
    name: str,
    notebook: str,
    task: str,
    reference: Callable,
    kind: str = "function",
    forbidden: Sequence = (),
    forbidden_modules: Sequence[str] = (),
    allowed: Sequence[str] = (),
) -> Callable:
    """Decorator making a checker exercise ``name``: it guards the answer and attaches an :class:`Exercise`.

    The decorated checker first refuses to run if a name its module or this engine had when
    it was decorated has been replaced, then rejects an answer that is itself a forbidden
    function or whose code uses one (:func:`forbidden_uses`), then runs the checker on the
    answer :func:`guarded`, and prints :func:`shortcut_message` if a forbidden function is
    called. Prediction and GLSL answers are not functions: the checker receives them as they
    are. The decorator registers nothing: the checker is listed in
    :data:`skinlab.course.registry.EXERCISE_CHECKERS`.

    Parameters
    ----------
    name, notebook, task, reference, kind
        As in :class:`Exercise`.
    forbidden : sequence of callable
        The package functions (builtins, types) that answer the exercise; the reference is
        added in front.
    forbidden_modules : sequence of str
        Prefixes forbidden besides :data:`PACKAGE`, :data:`PEERS` and :data:`TAMPERING` (which
        every function kind forbids).
    allowed : sequence of str
        Prefixes the exercise's text allows.

    Returns
    -------
    callable
        ``decorator(checker) -> guarded checker``.
    """
    if kind not in KINDS:
        raise ValueError(f"kind: expected one of {sorted(KINDS)}, got {kind!r}")
    forbidden = (reference, *forbidden)
    if kind in FUNCTION_KINDS:
        forbidden_modules = (*PACKAGE, *PEERS, *TAMPERING, *forbidden_modules)
    forbidden_modules, allowed = tuple(forbidden_modules), tuple(allowed)
    rules = Rules(forbidden_modules, allowed) if forbidden_modules else None

    def decorator(checker: Callable) -> Callable:
        signature = inspect.signature(checker)
        snapshot = _snapshot(checker)

        @functools.wraps(checker)
        def checked(answer, *args, **kwargs):
            options = signature.bind(answer, *args, **kwargs)
            options.apply_defaults()
            say = printer(options.arguments.get("verbose", True))
            replaced = _replaced(checker, snapshot)
            if replaced:
                say(
                    f"✗ {name}: {', '.join(replaced)} was replaced since the course was imported, so this check "
                    "cannot be trusted. Restart the kernel and run the notebook from the top."
                )
                return False
            if not callable(answer) or kind not in FUNCTION_KINDS:
                return checker(answer, *args, **kwargs)
            itself = itself_forbidden(answer, forbidden, rules)
            package = same_function(inspect.unwrap(answer), reference)  # the tests' reference: package code
            used = [itself] if itself is not None else forbidden_uses(answer, forbidden[1:], None if package else rules)
            if used:
                say(shortcut_message(name, used[0]))
                return False
            try:
                return checker(guarded(answer, forbidden, rules, trusted=package), *args, **kwargs)
            except ForbiddenCall as stopped:
                say(shortcut_message(name, stopped.target))
                return False

        checked.exercise = Exercise(
            name, notebook, task, reference, checked, kind, forbidden, forbidden_modules, allowed, checker
        )
        return checked

    return decorator


class Mismatch(Exception):
    """Raised by :func:`as_result` when a result has the wrong kind or shape."""


def agree(a, b, rtol: float = RTOL, atol: float = ATOL) -> bool:
    """Whether ``a`` and ``b`` are equal within ``rtol`` and ``atol`` (element-wise; default float64's)."""
    return bool(np.allclose(a, b, rtol=rtol, atol=atol))


def same_rotations(a, b, atol: float = ATOL, rtol: float = RTOL) -> bool:
    """Whether the quaternions ``a`` and ``b``, shape (..., 4), w-first, are the same rotations.

    Each quaternion of ``a`` must equal its partner in ``b`` or its negative within ``rtol``
    and ``atol`` (``q`` and ``-q`` rotate every vector alike); each may take its own sign.
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape or a.shape[-1:] != (4,):
        return False
    close = np.isclose(a, b, rtol=rtol, atol=atol).all(axis=-1)
    opposite = np.isclose(a, -b, rtol=rtol, atol=atol).all(axis=-1)
    return bool(np.all(close | opposite))


def is_float32(value) -> bool:
    """Whether ``value`` (an array, a numpy scalar, or a tuple or list of them) holds float32 or float16 numbers."""
    if isinstance(value, (list, tuple)):
        return any(is_float32(v) for v in value)
    return isinstance(value, (np.ndarray, np.generic)) and value.dtype in (np.float32, np.float16)


FLOAT32_NOTE = f"your result is float32, so it was compared at float32 precision (rtol {FLOAT32_RTOL:g})"
"""The note printed under a verdict on a float32 answer."""


def show(value) -> str:
    """``value`` as a student reads it in a report: arrays rounded to 4 decimals, skeletons by bone."""
    if isinstance(value, Skeleton):
        return f"Skeleton with bones {list(value.names)}"
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "f":
            value = np.round(value, 4) + 0.0
        with np.printoptions(precision=4, suppress=True, threshold=40):
            text = np.array2string(value, separator=", ")
        return text if value.ndim < 2 else "\n      " + text.replace("\n", "\n      ")
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.6g}"
    if isinstance(value, tuple):
        return "(" + ", ".join(show(v) for v in value) + ")"
    return repr(value)


def as_result(got, shape: tuple) -> np.ndarray:
    """A student's result as a float64 array of ``shape``; :class:`Mismatch` says why it is not one."""
    if isinstance(got, (list, tuple)) or np.isscalar(got) or isinstance(got, np.ndarray):
        array = np.asarray(got)
    else:
        raise Mismatch(f"expected numbers of shape {shape}, but your function returned a {type(got).__name__}")
    if np.iscomplexobj(array):
        raise Mismatch(
            "your function returned complex numbers; return the real coordinates "
            "(e.g. np.stack([w.real, w.imag], axis=-1) or (w.real, w.imag))"
        )
    if array.dtype == object or not np.issubdtype(array.dtype, np.number):
        raise Mismatch(f"expected numbers, got an array of {array.dtype}")
    array = array.astype(np.float64)
    if array.shape != shape:
        raise Mismatch(f"expected shape {shape}, got shape {array.shape}")
    return array


def printer(verbose: bool) -> Callable:
    """``print`` if ``verbose``, else a function that prints nothing."""
    return print if verbose else (lambda *args, **kwargs: None)


def check_callable(name: str, function) -> None:
    """Raise :class:`TypeError` unless ``function`` (given to ``check_<name>``) can be called."""
    if not callable(function):
        raise TypeError(
            f"check_{name}: expected your function itself, got {type(function).__name__}; "
            f"write check_{name}({name}) without calling it"
        )


def call(
    name: str, function: Callable, args: tuple, number: int, say: Callable, inputs: Sequence[str]
) -> tuple[bool, object]:
    """Call ``function`` on a deep copy of ``args`` (case ``number``), reporting what stops it.

    Parameters
    ----------
    name : str
        The exercise, as the report names it.
    function : callable
        The student's function.
    args : tuple
        The case's arguments; the function gets its own copy, so it cannot spoil them.
    number : int
        The case's number (from 1) in the report.
    say : callable
        Prints a line (see :func:`printer`).
    inputs : sequence of str
        Lines that describe the case's inputs, printed after a crash.

    Returns
    -------
    ok : bool
        False if the function raised :class:`NotImplementedError`, returned ``None`` or
        ``...`` (reported "not attempted yet") or raised anything else (reported with the
        case); never raises itself.
    result : object
        What the function returned, ``None`` when not ``ok``.
    """
    try:
        result = function(*copy.deepcopy(args))
    except NotImplementedError:
        say(f"○ {name}: not attempted yet (your function raises NotImplementedError). Write its body and run again.")
        return False, None
    except Exception as exc:  # a student's bug is reported, never raised
        say(f"✗ {name}: case {number} raised {type(exc).__name__}: {exc}")
        for line in inputs:
            say(line)
        return False, None
    if result is None or result is Ellipsis:
        say(
            f"○ {name}: not attempted yet (your function returned None). Replace the `...` with your code "
            "and don't forget `return`."
        )
        return False, None
    return True, result


def case_options(n_cases, seed) -> tuple[int, np.random.Generator]:
    """Check a checker's ``n_cases`` (a positive int) and make the generator of its ``seed``.

    Returns
    -------
    n : int
    rng : numpy.random.Generator
    """
    return check_int(n_cases, "n_cases", low=1), np.random.default_rng(seed)


def make_cases(n_cases, seed, fixed, random_case: Callable) -> list[tuple]:
    """A checker's ``n_cases`` cases: the ``fixed`` ones first, then random ones.

    Parameters
    ----------
    n_cases : int
        How many cases, 1 or more (:class:`TypeError` for a non-integer, :class:`ValueError` below 1).
    seed : int
        Seed of the random cases, so that every run checks the same ones.
    fixed : sequence of tuple
        Cases (tuples of arguments) that always come first.
    random_case : callable
        ``random_case(rng) -> tuple``, one random case.

    Returns
    -------
    list of tuple
        ``fixed`` followed by random cases, cut to ``n_cases``; the random ones are drawn in
        order from ``numpy.random.default_rng(seed)``.
    """
    n, rng = case_options(n_cases, seed)
    return (list(fixed) + [random_case(rng) for _ in range(n)])[:n]


def random_unit_quaternion(rng: np.random.Generator) -> np.ndarray:
    """A random unit quaternion, shape (4,), w-first (uniform over rotations)."""
    q = rng.normal(size=4)
    return q / np.linalg.norm(q)


def input_lines(arg_names, args) -> list[str]:
    """The report's lines ``name = value``, one for each argument of a case."""
    return [f"   {arg_name} = {show(value)}" for arg_name, value in zip(arg_names, args)]


def run(
    name: str, function, cases, reference: Callable, arg_names, hints=(), verbose: bool = True, same: Callable = agree
) -> bool:
    """Compare ``function`` with ``reference`` on ``cases`` and print the verdict.

    A result must have the shape of the reference's and be the same (``same``, by default
    :func:`agree`) to float64 precision, or to float32 precision (:data:`FLOAT32_RTOL`, with a
    note) if it is float32 or agrees only that far. Each case's expected value is computed
    after the student's function has returned, in :func:`judge`.

    Parameters
    ----------
    name : str
        The exercise, as the report names it.
    function : callable
        The student's function; :class:`TypeError` if it is not callable.
    cases : sequence of tuple
        The arguments of each case.
    reference : callable
        The reference solution.
    arg_names : sequence of str
        Names of the arguments in the report.
    hints : sequence of callable
        ``hint(args, expected, got) -> str or None`` recognises a common mistake; the first
        that answers is printed under a differing case.
    verbose : bool
        Print the verdict.
    same : callable
        ``same(result, expected, rtol=..., atol=...) -> bool``; :func:`same_rotations` for
        rotation-valued results.

    Returns
    -------
    bool
        True if every case agrees with the reference.
    """
    check_callable(name, function)
    say = printer(verbose)
    worst, notes = 0.0, set()
    for number, args in enumerate(cases, start=1):
        inputs = input_lines(arg_names, args)
        ok, got = call(name, function, args, number, say, inputs)
        if not ok:
            return False
        difference = judge(name, f"case {number} of {len(cases)}", args, got, reference, inputs, hints, same, say)
        if difference is None:
            return False
        worst = max(worst, difference[0])
        notes.update(difference[1:])
        del got
    say(f"✓ {name}: all {len(cases)} cases agree with the reference (largest difference {worst:.2g}).")
    for note in sorted(n for n in notes if n):
        say(f"   note: {note}")
    return True


def judge(name: str, where: str, args: tuple, got, reference: Callable, inputs, hints, same, say):
    """Compare one returned ``got`` with ``reference(*args)``, computed now, and report a difference.

    Returns
    -------
    tuple or None
        ``(largest difference, note)`` if they agree (the note is ``""`` or why the float32
        tolerance applied), None (after printing why) if they do not.
    """
    expected = np.asarray(reference(*copy.deepcopy(args)), dtype=np.float64)
    try:
        result = as_result(got, expected.shape)
    except Mismatch as problem:
        say(f"✗ {name}: {where.split(' of ')[0]}: {problem}")
        for line in inputs:
            say(line)
        say(f"   expected: {show(expected)}")
        return None
    float32 = is_float32(got)
    finite = bool(np.all(np.isfinite(result)))
    strict = finite and not float32 and same(result, expected, rtol=RTOL, atol=ATOL)
    if strict or (finite and same(result, expected, rtol=FLOAT32_RTOL, atol=FLOAT32_ATOL)):
        note = "" if strict else FLOAT32_NOTE if float32 else FLOAT64_NOTE
        return float(np.max(np.abs(result - expected), initial=0.0)), note
    say(f"✗ {name}: {where} differs from the reference")
    for line in inputs:
        say(line)
    say(f"   expected: {show(expected)}")
    say(f"   got:      {show(result)}")
    if finite and show(expected) == show(result):
        say(f"   (they differ by {float(np.max(np.abs(result - expected))):.2g}, beyond the rounding shown)")
    for hint in hints:
        message = hint(args, expected, result)
        if message:
            say(f"   hint: {message}")
            break
    if float32:
        say(f"   hint: {FLOAT32_NOTE}")
    return None


FLOAT64_NOTE = (
    f"your result agrees with the reference only to float32 precision (rtol {FLOAT32_RTOL:g}), not to "
    "float64's: fine for the GPU; did you compute in float32, or near a division by a tiny number?"
)
"""The note printed when a float64 answer passes only at float32 precision."""


_ENGINE: dict = {}
"""The engine's functions by ``(module, name)`` as :func:`protect` found them at import: a checker
refuses to run if one has been replaced since."""


def protect(module) -> None:
    """Remember the course functions ``module`` (a module of the exercise engine) holds now.

    Its own functions and those it imported from another part of the engine: once one of them is
    replaced (``module.name = ...``), every checker refuses to run (:func:`exercise`).
    """
    _ENGINE.update(
        {
            (module.__name__, n): v
            for n, v in list(vars(module).items())
            if inspect.isfunction(v) and v.__module__.startswith("skinlab.course.")
        }
    )


protect(sys.modules[__name__])
protect(_guard)
