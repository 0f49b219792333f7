"""Slow preparations that the session starts as soon as collection ends, for the fixtures that need them.

A test module registers ``@early("name")`` on a function of no arguments; when a selected test
uses the fixture ``name``, tests/conftest.py starts the function in a thread of its own at the
end of collection (:func:`start_for`), and the fixture takes its result with :func:`result`.
So a subprocess-bound preparation (building packages, filling a virtual environment) overlaps
the unit tests on the machine's other core instead of running after them.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor

_REGISTERED: dict[str, Callable[[], object]] = {}
_STARTED: dict[str, Future] = {}
_POOL: ThreadPoolExecutor | None = None


def early(fixture: str):
    """Register the decorated function as the preparation of fixture ``fixture``."""

    def register(function):
        _REGISTERED[fixture] = function
        return function

    return register


def start_for(items) -> None:
    """Start, one after another in one thread, the preparations of the fixtures that ``items`` use."""
    global _POOL
    used = set().union(*(getattr(item, "fixturenames", ()) for item in items)) if items else set()
    wanted = [name for name in _REGISTERED if name in used and name not in _STARTED]
    if wanted and _POOL is None:
        _POOL = ThreadPoolExecutor(max_workers=1, thread_name_prefix="background")
    for name in wanted:
        _STARTED[name] = _POOL.submit(_REGISTERED[name])


def result(fixture: str):
    """The preparation's result (raising what it raised); run here if it was not started early."""
    if fixture in _STARTED:
        return _STARTED[fixture].result()
    return _REGISTERED[fixture]()


def stop() -> None:
    """Cancel the preparations not started and wait for the running one."""
    global _POOL
    if _POOL is not None:
        _POOL.shutdown(wait=True, cancel_futures=True)
        _POOL = None
