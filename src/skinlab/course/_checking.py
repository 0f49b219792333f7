"""The engine shared by the exercise checkers of the chapter modules (``check_<exercise>``).

A checker is marked with the :func:`exercise` decorator (listed, by hand, in
:data:`skinlab.course.registry.EXERCISE_CHECKERS`), builds its seeded cases with
:func:`make_cases` and, when its results are numbers compared with a tolerance, hands them
to :func:`run`, which prints the verdict. Checkers with their own comparison use the pieces
:func:`printer`, :func:`check_callable` and :func:`call`, so that every checker rejects a
non-function, reports an unfinished function and explains a crash in the same words.

**Forbidden shortcuts.** Each exercise declares the package functions that would answer it
(``forbidden``: ``quaternion.rotate`` for "rotate a vector", ``Skeleton.forward_kinematics``
for "forward kinematics", ``complex`` for "multiply without complex numbers"). The checker
rejects a solution that uses one of them, with a message naming it, in two ways:

1. *Before running*, it reads the function's code (:func:`forbidden_uses`): every name and
   attribute its byte code loads, in nested functions, lambdas and comprehensions too, looked
   up in the function's globals, closure and the builtins; and constants of a forbidden type
   (``1j`` when ``complex`` is forbidden). This catches a shortcut on a branch no case reaches.
2. *While running*, every call of the student's function runs under a profile hook
   (:func:`guarded`, ``sys.setprofile`` on the checking thread only, so widgets running on
   other threads are not disturbed) that stops the first call of a forbidden function, Python
   or C, however it was reached: an alias, ``from ... import``, a method, ``getattr``.

The references live in the chapter modules as private functions (``_<name>_reference``);
the notebooks never see them, and :mod:`skinlab.course.registry` gives them out only to the
tests. Prediction exercises (``kind="predict"``) are checked values, not functions: a number
calls nothing, so they declare no forbidden functions; :func:`check_prediction` prints the verdict.

**Every correct answer passes.** A rotation is a unit quaternion up to sign (``q`` and ``-q``
are the same rotation): checkers whose answers are rotations compare them with
:func:`same_rotations`, and prediction checkers compare angles modulo 360°.
"""

from __future__ import annotations

import builtins
import copy
import functools
import inspect
import sys
import types
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from skinlab.core.skeleton import Skeleton
from skinlab.core.validation import check_int

RTOL = 1e-7
"""Relative tolerance of :func:`agree`."""
ATOL = 1e-9
"""Absolute tolerance of :func:`agree`."""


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
        ``checker(answer) -> bool``, guarded against the forbidden functions.
    kind : str
        One of :data:`KINDS`.
    forbidden : tuple of callable
        What a solution must not use: the exercise's own reference first, then the package
        functions (and builtins, types) that would answer it.
    """

    name: str
    notebook: str
    task: str
    reference: Callable
    checker: Callable
    kind: str = "function"
    forbidden: tuple = ()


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


class ForbiddenCall(BaseException):
    """Raised inside a student's function when it calls a forbidden function.

    A :class:`BaseException`, so that a student's ``except Exception`` cannot swallow it.
    """

    def __init__(self, target):
        super().__init__(describe(target))
        self.target = target


def describe(target) -> str:
    """A forbidden function's full name, e.g. ``skinlab.core.quaternion.rotate``."""
    module = getattr(target, "__module__", None)
    name = getattr(target, "__qualname__", None) or getattr(target, "__name__", repr(target))
    return name if module in (None, "builtins") else f"{module}.{name}"


def shortcut_message(name: str, target) -> str:
    """The verdict on a solution that uses the forbidden function ``target``."""
    return (
        f"✗ {name}: your function uses {describe(target)}, the package function this exercise asks you "
        "to write yourself. Write it from the formula instead."
    )


def _codes(code: types.CodeType):
    yield code
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            yield from _codes(constant)


def _same(a, b) -> bool:
    return a is b or (
        getattr(a, "__code__", None) is not None and getattr(a, "__code__", None) is getattr(b, "__code__", 0)
    )


def forbidden_uses(function: Callable, forbidden: Sequence) -> list:
    """The forbidden functions ``function``'s code refers to, read without running it.

    Parameters
    ----------
    function : callable
        A student's function (a non-Python callable has no code to read: ``[]``).
    forbidden : sequence of callable
        Functions, methods, builtins or types; a type also forbids constants of that type.

    Returns
    -------
    list
        The entries of ``forbidden`` found, in the order of ``forbidden``: a name the code
        loads that resolves (in the function's globals, closure or the builtins, or as an
        attribute of a module or class so resolved, or by its own name for a method) to one,
        or a constant of a forbidden type.
    """
    code = getattr(function, "__code__", None)
    if code is None:
        return []
    scope = dict(vars(builtins))
    scope.update(getattr(function, "__globals__", {}))
    for cell_name, cell in zip(code.co_freevars, function.__closure__ or ()):
        try:
            scope[cell_name] = cell.cell_contents
        except ValueError:
            continue
    names, constants = set(), []
    for inner in _codes(code):
        names.update(inner.co_names)
        names.update(inner.co_freevars)
        constants.extend(c for c in inner.co_consts if not isinstance(c, types.CodeType))
    values = [scope[n] for n in names if n in scope]
    for _ in range(2):  # module.function and package.module.function
        values += [getattr(v, n, None) for v in values if isinstance(v, (types.ModuleType, type)) for n in names]
    found = []
    for target in forbidden:
        method = inspect.isfunction(target) and "." in target.__qualname__ and target.__name__ in names
        typed = isinstance(target, type) and any(type(c) is target for c in constants)
        if method or typed or any(_same(v, target) for v in values):
            found.append(target)
    return found


def guarded(function: Callable, forbidden: Sequence) -> Callable:
    """``function``, made to raise :class:`ForbiddenCall` at its first call of a forbidden function.

    While the returned function runs, ``sys.setprofile`` on the calling thread watches every
    call: a Python function whose code is a forbidden function's, or a C function that is one,
    raises :class:`ForbiddenCall`. ``function`` itself is never stopped (an exercise forbids
    its own reference, which the tests pass in). The previous profile hook is restored
    afterwards, and other threads are never watched.
    """
    if not forbidden:
        return function
    codes = {}
    for target in forbidden:
        for inner in (target, getattr(target, "__wrapped__", None)):
            if hasattr(inner, "__code__"):
                codes[inner.__code__] = target
    codes.pop(getattr(function, "__code__", None), None)
    c_functions = [t for t in forbidden if not hasattr(t, "__code__")]

    def watch(frame, event, arg):
        if event == "call" and frame.f_code in codes:
            raise ForbiddenCall(codes[frame.f_code])
        if event == "c_call" and any(arg is t for t in c_functions):
            raise ForbiddenCall(arg)

    @functools.wraps(function)
    def run_guarded(*args, **kwargs):
        previous = sys.getprofile()
        sys.setprofile(watch)
        try:
            return function(*args, **kwargs)
        finally:
            sys.setprofile(previous)

    return run_guarded


def exercise(
    name: str, notebook: str, task: str, reference: Callable, kind: str = "function", forbidden: Sequence = ()
) -> Callable:
    """Decorator making a checker exercise ``name``: it guards the answer and attaches an :class:`Exercise`.

    The decorated checker first rejects an answer whose code uses a forbidden function
    (:func:`forbidden_uses`), then runs the checker on the answer :func:`guarded`, and prints
    :func:`shortcut_message` if a forbidden function is called. Prediction and GLSL answers are
    not functions: the checker receives them as they are. The decorator registers nothing:
    the checker is listed in :data:`skinlab.course.registry.EXERCISE_CHECKERS`.

    Parameters
    ----------
    name, notebook, task, reference, kind
        As in :class:`Exercise`.
    forbidden : sequence of callable
        The package functions (builtins, types) that answer the exercise; the reference is
        added in front.

    Returns
    -------
    callable
        ``decorator(checker) -> guarded checker``.
    """
    if kind not in KINDS:
        raise ValueError(f"kind: expected one of {sorted(KINDS)}, got {kind!r}")
    forbidden = (reference, *forbidden)

    def decorator(checker: Callable) -> Callable:
        signature = inspect.signature(checker)

        @functools.wraps(checker)
        def checked(answer, *args, **kwargs):
            options = signature.bind(answer, *args, **kwargs)
            options.apply_defaults()
            say = printer(options.arguments.get("verbose", True))
            if not callable(answer) or not forbidden:
                return checker(answer, *args, **kwargs)
            used = [f for f in forbidden_uses(answer, forbidden) if f is not answer]
            if used:
                say(shortcut_message(name, used[0]))
                return False
            try:
                return checker(guarded(answer, forbidden), *args, **kwargs)
            except ForbiddenCall as stopped:
                say(shortcut_message(name, stopped.target))
                return False

        checked.exercise = Exercise(name, notebook, task, reference, checked, kind, forbidden)
        return checked

    return decorator


class Mismatch(Exception):
    """Raised by :func:`as_result` when a result has the wrong kind or shape."""


def agree(a, b) -> bool:
    """Whether ``a`` and ``b`` are equal within :data:`RTOL` and :data:`ATOL` (element-wise)."""
    return bool(np.allclose(a, b, rtol=RTOL, atol=ATOL))


def same_rotations(a, b, atol: float = ATOL) -> bool:
    """Whether the quaternions ``a`` and ``b``, shape (..., 4), w-first, are the same rotations.

    Each quaternion of ``a`` must equal its partner in ``b`` or its negative within
    :data:`RTOL` and ``atol`` (``q`` and ``-q`` rotate every vector alike); each may take its
    own sign.
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    if a.shape != b.shape or a.shape[-1:] != (4,):
        return False
    close = np.isclose(a, b, rtol=RTOL, atol=atol).all(axis=-1)
    opposite = np.isclose(a, -b, rtol=RTOL, atol=atol).all(axis=-1)
    return bool(np.all(close | opposite))


def same_angle(a_degrees: float, b_degrees: float, tolerance: float = 0.5) -> bool:
    """Whether two angles in degrees are equal modulo 360° (within ``tolerance`` degrees)."""
    difference = (float(a_degrees) - float(b_degrees) + 180.0) % 360.0 - 180.0
    return abs(difference) <= tolerance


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
    :func:`agree`).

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
        ``same(result, expected) -> bool``; :func:`same_rotations` for rotation-valued results.

    Returns
    -------
    bool
        True if every case agrees with the reference.
    """
    check_callable(name, function)
    say = printer(verbose)
    worst = 0.0
    for number, args in enumerate(cases, start=1):
        expected = np.asarray(reference(*copy.deepcopy(args)), dtype=np.float64)
        inputs = input_lines(arg_names, args)
        ok, got = call(name, function, args, number, say, inputs)
        if not ok:
            return False
        try:
            result = as_result(got, expected.shape)
        except Mismatch as problem:
            say(f"✗ {name}: case {number}: {problem}")
            for line in inputs:
                say(line)
            say(f"   expected: {show(expected)}")
            return False
        if not np.all(np.isfinite(result)) or not same(result, expected):
            say(f"✗ {name}: case {number} of {len(cases)} differs from the reference")
            for line in inputs:
                say(line)
            say(f"   expected: {show(expected)}")
            say(f"   got:      {show(result)}")
            for hint in hints:
                message = hint(args, expected, result)
                if message:
                    say(f"   hint: {message}")
                    break
            return False
        worst = max(worst, float(np.max(np.abs(result - expected), initial=0.0)))
    say(f"✓ {name}: all {len(cases)} cases agree with the reference (largest difference {worst:.2g}).")
    return True


def prediction_number(answer, name: str) -> float:
    """A predicted number (``answer`` given to ``check_<name>``) as a float; :class:`TypeError` otherwise."""
    if isinstance(answer, bool) or not isinstance(answer, (int, float, np.integer, np.floating)):
        raise TypeError(
            f"check_{name}: expected your prediction as a number, got {type(answer).__name__}; "
            f"write it in place of the `...`, e.g. {name} = 42"
        )
    return float(answer)


def prediction_choice(answer, name: str, choices: Sequence[str]) -> str:
    """A picked answer (``answer`` given to ``check_<name>``): one of ``choices``, case and spaces ignored.

    Raises
    ------
    TypeError
        ``answer`` is not a str.
    ValueError
        It is none of ``choices``.
    """
    if not isinstance(answer, str):
        raise TypeError(
            f"check_{name}: expected your pick as a str, one of {list(choices)}, got {type(answer).__name__}"
        )
    picked = {c.lower(): c for c in choices}.get(answer.strip().lower())
    if picked is None:
        raise ValueError(f"check_{name}: pick one of {list(choices)}, got {answer!r}")
    return picked


def not_predicted(answer) -> bool:
    """Whether a prediction is still the stub's ``...`` (or ``None``)."""
    return answer is None or answer is Ellipsis


def check_prediction(name: str, answer, right: bool, hints: Sequence[str | None] = (), verbose: bool = True) -> bool:
    """Print the verdict on a prediction the checker has already compared (``right``).

    The answer is not shown when the prediction is wrong (the next cell reveals it): the
    first hint that applies is.

    Parameters
    ----------
    name : str
        The exercise.
    answer : object
        The student's prediction, as it is printed.
    right : bool
        Whether it is right.
    hints : sequence of str or None
        Hints, each ``None`` unless it recognises the mistake; the first one that does is printed.
    verbose : bool
        Print the verdict.

    Returns
    -------
    bool
        ``right``.
    """
    say = printer(verbose)
    if right:
        say(f"✓ {name}: your prediction {show(answer)} is right. Run the next cell to see it happen.")
        return True
    say(f"✗ {name}: your prediction {show(answer)} is not it. Think again, change it and run the cell again.")
    for hint in hints:
        if hint:
            say(f"   hint: {hint}")
            break
    return False


def unpredicted(name: str, verbose: bool) -> bool:
    """Print that the prediction of ``name`` is still ``...``; returns False."""
    printer(verbose)(
        f"○ {name}: not attempted yet (your prediction is still `...`). Write it in place of the `...` "
        "before you run the cell that shows the answer."
    )
    return False
