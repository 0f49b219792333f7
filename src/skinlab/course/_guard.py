"""The guard of the exercise checkers: what a student's function may not call, found by reading
its code and stopped while it runs.

:func:`skinlab.course._checking.exercise` builds one guard per exercise from its declared
shortcuts (:class:`Rules` over qualified names, :func:`forbidden_uses`, :func:`guarded`); this
module knows nothing of cases, verdicts or notebooks.

**Forbidden shortcuts.** Each exercise declares what would answer it for the student:

* ``forbidden``, functions, builtins and types (the exercise's own reference first, then e.g.
  ``np.radians`` or ``complex``), stopped wherever they are called, even inside package code;
* ``forbidden_modules``, prefixes of qualified names (``module.qualname``): by default the whole
  package (:data:`PACKAGE`, its private functions and every chapter's reference too), scipy's
  rotations (:data:`PEERS`) and the hooks that would switch the guard off or read the checker's
  frames (:data:`TAMPERING`); an exercise adds its own (``cmath``, ``robust_laplacian``, ...);
* ``allowed``, prefixes that an exercise's text lets the student use (``quat.multiply`` in
  Exercise 2.2, the skeleton's accessors in 3.2); the longest matching prefix wins, so
  ``skinlab.core.skeleton.Skeleton.forward_kinematics`` can stay forbidden inside an allowed
  ``Skeleton``.

A prefix rule judges the calls the student's code makes: a call made from inside package code
(an allowed function and what it calls) is the package's business. The checker rejects a
solution that breaks a rule, with a message naming what it used, in two ways:

1. *Before running*, it reads the function's code (:func:`forbidden_uses`): every dotted name
   its byte code loads (``quat.rotate``, ``np.linalg.norm``), in nested functions, lambdas and
   comprehensions too, looked up in the function's globals, closure and the builtins; a method
   forbidden by name (``.forward_kinematics`` on any object); and constants of a forbidden type
   (``1j`` when ``complex`` is forbidden). This catches a shortcut on a branch no case reaches.
2. *While running*, every call of the student's function runs under a profile hook
   (:func:`guarded`: ``sys.setprofile`` on the checking thread and ``threading.setprofile`` for
   every thread started during the call) that stops the first forbidden call, Python or C,
   however it was reached: an alias, ``from ... import``, a method, ``getattr``, a worker
   thread. A stop is remembered, so catching it (even as ``BaseException``) does not help, and a
   hook that was switched off counts as a stop.
"""

from __future__ import annotations

import builtins
import dis
import functools
import inspect
import os
import sys
import threading
import types
from collections.abc import Callable, Sequence

PACKAGE = ("skinlab",)
"""Forbidden to every function exercise: the package, private names and chapter references included."""
PEERS = ("scipy.spatial.transform",)
"""Forbidden to every function exercise: a peer library that answers the rotation exercises."""
TAMPERING = (
    "sys.setprofile",
    "sys.settrace",
    "sys._getframe",
    "sys._current_frames",
    "threading.setprofile",
    "threading.settrace",
    "inspect.currentframe",
    "inspect.stack",
    "inspect.trace",
    "inspect.getouterframes",
    "inspect.getsource",
    "inspect.getsourcelines",
    "gc.get_referrers",
    "gc.get_objects",
    "subprocess",
    "multiprocessing",
    "posix.system",
    "posix.fork",
    "posix.popen",
)
"""Forbidden to every function exercise: switching the guard off, reading the checker's frames,
the references' source, or running the answer in another process."""


class ForbiddenCall(BaseException):
    """Raised inside a student's function when it calls a forbidden function.

    A :class:`BaseException`, so that a student's ``except Exception`` cannot swallow it (and
    :func:`guarded` remembers it, so that ``except BaseException`` cannot either).
    """

    def __init__(self, target):
        super().__init__(describe(target))
        self.target = target


def describe(target) -> str:
    """A forbidden function's full name, e.g. ``skinlab.core.quaternion.rotate`` (a str is a name already)."""
    if isinstance(target, str):
        return target
    module = getattr(target, "__module__", None)
    name = getattr(target, "__qualname__", None) or getattr(target, "__name__", repr(target))
    return name if module in (None, "builtins") else f"{module}.{name}"


def shortcut_message(name: str, target) -> str:
    """The verdict on a solution that uses the forbidden function ``target``."""
    used = describe(target)
    if any(used == t or used.startswith(t + ".") or used.startswith(t + " ") for t in TAMPERING):
        return (
            f"✗ {name}: your function uses {used}, a way round the check rather than an answer. "
            "Write the answer from the formula instead."
        )
    if used.startswith(PACKAGE[0]):
        return (
            f"✗ {name}: your function uses {used}, the package function this exercise asks you to write "
            "yourself. Write it from the formula instead."
        )
    return (
        f"✗ {name}: your function uses {used}, which would answer this exercise for you. "
        "Write it from the formula instead."
    )


class Rules:
    """Prefix rules over qualified names: the longest matching prefix decides.

    Parameters
    ----------
    forbidden_modules : sequence of str
        Prefixes whose calls are forbidden.
    allowed : sequence of str
        Prefixes whose calls are allowed (they override a shorter forbidden prefix).
    """

    def __init__(self, forbidden_modules: Sequence[str] = (), allowed: Sequence[str] = ()):
        self.prefixes = {**{p: True for p in forbidden_modules}, **{p: False for p in allowed}}
        self._verdicts: dict = {}

    def verdict(self, name: str | None):
        """True (forbidden), False (allowed) or None (no rule matches ``name``)."""
        if name is None:
            return None
        if name not in self._verdicts:
            matches = [p for p in self.prefixes if name == p or name.startswith(p + ".")]
            self._verdicts[name] = self.prefixes[max(matches, key=len)] if matches else None
        return self._verdicts[name]


def qualified_name(target) -> str | None:
    """``module.qualname`` of a function, method, builtin or class; None if it has none."""
    if isinstance(target, types.FrameType):
        module, qualname = target.f_globals.get("__name__"), target.f_code.co_qualname
    else:
        module = getattr(target, "__module__", None)
        qualname = getattr(target, "__qualname__", None)
    if not isinstance(module, str) or not isinstance(qualname, str):
        return None
    return f"{module}.{qualname}"


def codes(code: types.CodeType):
    yield code
    for constant in code.co_consts:
        if isinstance(constant, types.CodeType):
            yield from codes(constant)


def same_function(a, b) -> bool:
    return a is b or (
        getattr(a, "__code__", None) is not None and getattr(a, "__code__", None) is getattr(b, "__code__", 0)
    )


def _loaded(function: Callable) -> tuple[set, list, list]:
    """The names ``function``'s code loads, its constants, and the values those names resolve to."""
    code = function.__code__
    scope = dict(vars(builtins))
    scope.update(getattr(function, "__globals__", {}))
    for cell_name, cell in zip(code.co_freevars, function.__closure__ or ()):
        try:
            scope[cell_name] = cell.cell_contents
        except ValueError:
            continue
    names, constants = set(), []
    for inner in codes(code):
        names.update(inner.co_names)
        names.update(inner.co_freevars)
        constants.extend(c for c in inner.co_consts if not isinstance(c, types.CodeType))
    values = []
    for inner in codes(code):
        for chain in _chains(inner):
            value = scope.get(chain[0], _MISSING)
            for attribute in chain[1:]:
                if value is _MISSING:
                    break
                values.append(value)
                value = getattr(value, attribute, _MISSING) if isinstance(value, (types.ModuleType, type)) else _MISSING
            if value is not _MISSING:
                values.append(value)
    return names, constants, values


_MISSING = object()
_LOADS = frozenset({"LOAD_GLOBAL", "LOAD_NAME", "LOAD_DEREF", "LOAD_CLASSDEREF"})
_ATTRIBUTES = frozenset({"LOAD_ATTR", "LOAD_METHOD"})


def _chains(code: types.CodeType):
    """The dotted names ``code`` loads, e.g. ``["quat", "rotate"]`` for ``quat.rotate(...)``."""
    chain = None
    for instruction in dis.get_instructions(code):
        if instruction.opname in _LOADS:
            if chain:
                yield chain
            chain = [instruction.argval]
        elif instruction.opname in _ATTRIBUTES and chain is not None:
            chain.append(instruction.argval)
        elif instruction.opname not in ("CACHE", "PRECALL", "EXTENDED_ARG"):
            if chain:
                yield chain
            chain = None
    if chain:
        yield chain


def forbidden_uses(function: Callable, forbidden: Sequence, rules: Rules | None = None) -> list:
    """The forbidden functions ``function``'s code refers to, read without running it.

    Parameters
    ----------
    function : callable
        A student's function, read through any ``functools.wraps`` decorators (a non-Python
        callable has no code to read: ``[]``).
    forbidden : sequence of callable
        Functions, methods, builtins or types; a type also forbids constants of that type.
    rules : Rules, optional
        Prefix rules: a function or class the code refers to whose qualified name they forbid
        is found too.

    Returns
    -------
    list
        The entries of ``forbidden`` found, in the order of ``forbidden``: a name the code
        loads that resolves (in the function's globals, closure or the builtins, or as an
        attribute of a module or class so resolved, or by its own name for a method) to one,
        or a constant of a forbidden type; then the qualified names (str) the rules forbid.
    """
    function = inspect.unwrap(function) if callable(function) else function
    if getattr(function, "__code__", None) is None:
        return []
    names, constants, values = _loaded(function)
    found = []
    for target in forbidden:
        method = inspect.isfunction(target) and "." in target.__qualname__ and target.__name__ in names
        typed = isinstance(target, type) and any(type(c) is target for c in constants)
        if method or typed or any(same_function(v, target) for v in values):
            found.append(target)
    if rules is not None:
        callables = {qualified_name(v) for v in values if callable(v) and not isinstance(v, type)}
        found += sorted(n for n in callables if n is not None and rules.verdict(n))
    return found


class _Watch:
    """The profile hook of one guarded call: stops and remembers the first forbidden call.

    ``known`` maps code objects to whether they are package code; it is shared by the calls of
    one guarded function (the answer's own code is in it as False).
    """

    def __init__(self, codes: dict, c_functions: list, rules: Rules | None, known: dict):
        self.codes, self.rules, self.known = codes, rules, known
        self.c_ids = {id(t) for t in c_functions}
        self.c_functions = {id(t): t for t in c_functions}
        self.active, self.stopped = True, None

    def inside(self, frame) -> bool:
        """Whether ``frame`` runs package code: code some rule speaks about, from its module's own file.

        Generated code (``exec``, dataclasses' methods: a file name like ``<string>``) counts only
        when package code called it, so code run with a package module's globals does not pass for
        the package; nor does the student's function itself, whatever its globals.
        """
        if frame is None:
            return False
        code = frame.f_code
        known = self.known.get(code)
        if known is not None:
            return known
        if code.co_filename.startswith("<"):
            return self.rules.verdict(qualified_name(frame)) is not None and self.inside(frame.f_back)
        module = sys.modules.get(frame.f_globals.get("__name__"))
        file = getattr(module, "__file__", None)
        own_file = file is None or os.path.realpath(file) == os.path.realpath(code.co_filename)
        self.known[code] = own_file and self.rules.verdict(qualified_name(frame)) is not None
        return self.known[code]

    def stop(self, target):
        if self.stopped is None:
            self.stopped = target
        raise ForbiddenCall(target)

    def __call__(self, frame, event, arg):
        if not self.active:  # a thread that outlived the guarded call
            sys.setprofile(None)
            return
        if event == "call":
            code = frame.f_code
            if code in self.codes:
                self.stop(self.codes[code])
            if self.rules is not None and self.inside(frame) and not self.inside(frame.f_back):
                name = qualified_name(frame)
                if self.rules.verdict(name):
                    self.stop(name)
        elif event == "c_call":
            if id(arg) in self.c_ids and self.c_functions[id(arg)] is arg:
                self.stop(arg)
            if self.rules is not None and not self.inside(frame):
                name = qualified_name(arg)
                if self.rules.verdict(name):
                    self.stop(name)


def guarded(function: Callable, forbidden: Sequence, rules: Rules | None = None, trusted: bool = False) -> Callable:
    """``function``, made to raise :class:`ForbiddenCall` at its first forbidden call.

    While the returned function runs, ``sys.setprofile`` on the calling thread and
    ``threading.setprofile`` for the threads started meanwhile watch every call: a Python
    function whose code is a forbidden function's, or a C function that is one, anywhere; and a
    call the student's code (not package code) makes to a name that ``rules`` forbid.
    ``function`` itself is never stopped (an exercise forbids its own reference, which the tests
    pass in). The first stop is remembered: if the function returns anyway (it caught the
    :class:`ForbiddenCall`, or a stop happened on another thread), or the hook was switched
    off, the call raises :class:`ForbiddenCall` when it returns. The previous hooks are restored.
    ``function``'s own code never counts as package code unless it is ``trusted`` (the exercise's
    reference, which the tests hand in).
    """
    if not forbidden and rules is None:
        return function
    codes = {}
    for target in forbidden:
        for inner in (target, getattr(target, "__wrapped__", None)):
            if hasattr(inner, "__code__"):
                codes[inner.__code__] = target
    codes.pop(getattr(function, "__code__", None), None)
    c_functions = [t for t in forbidden if not hasattr(t, "__code__")]
    own = getattr(inspect.unwrap(function), "__code__", None)
    known = {} if trusted or own is None else {own: False}

    @functools.wraps(function)
    def run_guarded(*args, **kwargs):
        watch = _Watch(codes, c_functions, rules, known)
        previous, previous_threads = sys.getprofile(), threading.getprofile()
        threading.setprofile(watch)
        sys.setprofile(watch)
        try:
            result = function(*args, **kwargs)
            switched_off = sys.getprofile() is not watch
        finally:
            sys.setprofile(previous)
            threading.setprofile(previous_threads)
            watch.active = False
        if watch.stopped is not None:
            raise ForbiddenCall(watch.stopped)
        if switched_off:
            raise ForbiddenCall("sys.setprofile (the checker's profile hook was switched off)")
        return result

    return run_guarded


def itself_forbidden(answer, forbidden: Sequence, rules: Rules | None):
    """The forbidden function that ``answer`` is (not the reference, which the tests pass in), or None."""
    unwrapped = inspect.unwrap(answer)
    if same_function(unwrapped, forbidden[0]):
        return None
    for target in forbidden[1:]:
        if same_function(unwrapped, target):
            return target
    name = qualified_name(unwrapped)
    return name if rules is not None and rules.verdict(name) else None
