"""A background worker where the newest request wins (no queue of stale frames).

A slider that is dragged sends many values per second; rendering one frame may take longer
than the gap between two values. :class:`LatestValueWorker` keeps a single "pending" slot:
a new request replaces the one still waiting, so the frame drawn next always shows the latest
slider values and no backlog builds up while the user drags.

The follow-ups of a frame (the sharp frame after a pause, a 3D view following a panel) wait
longer on a machine with more runnable threads than cores (:func:`busy_factor`): there the
browser takes as much longer to show the frame, and a follow-up that overtakes it holds it up.
"""

from __future__ import annotations

import os
import threading
import time
import traceback

from skinlab.core.validation import check_real

__all__ = ["LatestValueWorker", "busy_factor"]

_NOTHING = object()


def busy_factor() -> float:
    """How many times over the machine's cores are booked: the 1-minute load average per core.

    Returns
    -------
    float
        At least 1 (also where the load average is unknown, e.g. on Windows). A follow-up
        delay multiplied by it keeps behind its frame in the browser on a busy machine: at a
        load average of 10 on 2 cores a frame takes about 5 times as long to reach the screen.
    """
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):
        return 1.0
    return max(1.0, load / (os.cpu_count() or 1))


class LatestValueWorker:
    """Run ``function(state)`` on one daemon thread, the latest submitted state first.

    Parameters
    ----------
    function : callable
        ``function(state)``: does the work for one state.
    on_idle : callable, optional
        Called (on the worker thread, without arguments) ``idle_delay`` seconds after a run
        when nothing new has arrived: the slider was released, so a quick frame (JPEG) can
        be replaced by a sharp one (PNG).
    idle_delay : float
        Seconds of quiet after which ``on_idle`` runs, times :func:`busy_factor` (measured
        after each run).
    on_error : callable, optional
        ``on_error(exception, text)`` for an exception raised by ``function`` or ``on_idle``,
        with the formatted traceback; the worker keeps running. Default: keep it only in
        :attr:`last_error`.
    name : str
        Thread name.

    Attributes
    ----------
    submitted : int
        Number of :meth:`submit` calls.
    runs : int
        Number of completed ``function`` calls (always <= ``submitted``).
    last_error : BaseException or None
        The most recent exception raised by ``function`` or ``on_idle``.

    Notes
    -----
    :meth:`submit` may be called from any thread (the kernel's main thread under nbclient,
    kernel subshell threads in JupyterLab >= 4.4, or a user's thread).
    """

    def __init__(
        self, function, *, on_idle=None, idle_delay: float = 0.25, on_error=None, name: str = "skinlab-widget"
    ):
        if not callable(function):
            raise TypeError(f"function: expected a callable, got {type(function).__name__}")
        if on_idle is not None and not callable(on_idle):
            raise TypeError(f"on_idle: expected a callable or None, got {type(on_idle).__name__}")
        idle_delay = check_real(idle_delay, "idle_delay", low=0.0)
        self._function = function
        self._on_idle = on_idle
        self._on_error = on_error
        self._idle_delay = idle_delay
        self._cond = threading.Condition()
        self._pending = _NOTHING
        self._busy = None
        self._closed = False
        self._idle_due = None
        self.submitted = 0
        self.runs = 0
        self.last_error = None
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    @property
    def closed(self) -> bool:
        """True after :meth:`close`."""
        return self._closed

    def submit(self, state) -> None:
        """Ask for ``state`` to be processed, replacing any request still waiting.

        Parameters
        ----------
        state : object
            Passed to ``function``; should be a snapshot (not mutated afterwards).
        """
        with self._cond:
            if self._closed:
                raise RuntimeError("this worker is closed")
            self._pending = state
            self.submitted += 1
            self._cond.notify_all()

    def _next_task(self):
        """Block until there is work; return ("run", state), ("idle", None) or None when closed."""
        with self._cond:
            while not self._closed:
                if self._pending is not _NOTHING:
                    state, self._pending = self._pending, _NOTHING
                    self._busy = "run"
                    self._idle_due = None
                    return "run", state
                if self._idle_due is not None:
                    remaining = self._idle_due - time.monotonic()
                    if remaining <= 0:
                        self._idle_due = None
                        self._busy = "idle"
                        return "idle", None
                    self._cond.wait(remaining)
                else:
                    self._cond.wait()
            return None

    def _loop(self) -> None:
        while True:
            task = self._next_task()
            if task is None:
                return
            kind, state = task
            try:
                if kind == "run":
                    self._function(state)
                else:
                    self._on_idle()
            except Exception as exc:  # keep serving later requests; report through on_error
                self.last_error = exc
                if self._on_error is not None:
                    try:
                        self._on_error(exc, "".join(traceback.format_exception(exc)))
                    except Exception as inner:
                        self.last_error = inner
            finally:
                with self._cond:
                    self._busy = None
                    if kind == "run":
                        self.runs += 1
                        if self._on_idle is not None:
                            self._idle_due = time.monotonic() + self._idle_delay * busy_factor()
                    self._cond.notify_all()

    def _nothing_left(self) -> bool:
        """Nothing pending, running or due; call with ``self._cond`` held."""
        return self._pending is _NOTHING and self._busy is None and self._idle_due is None

    def idle(self) -> bool:
        """True when nothing is pending, running or due (the output is final)."""
        with self._cond:
            return self._nothing_left()

    def wait(self, timeout: float = 30.0) -> bool:
        """Block until the latest request is done, including the ``on_idle`` follow-up.

        Parameters
        ----------
        timeout : float
            Seconds.

        Returns
        -------
        bool
            True if idle, False on timeout.
        """
        with self._cond:
            return self._cond.wait_for(lambda: self._closed or self._nothing_left(), timeout)

    def wait_drawn(self, timeout: float = 30.0) -> bool:
        """Block until the latest request has run: :meth:`wait` (its ``timeout``, its result) without ``on_idle``."""
        with self._cond:
            return self._cond.wait_for(
                lambda: self._closed or (self._pending is _NOTHING and self._busy != "run"), timeout
            )

    def close(self, timeout: float = 5.0) -> None:
        """Stop the thread after the run in progress (idempotent); pending requests are dropped."""
        with self._cond:
            self._closed = True
            self._pending = _NOTHING
            self._idle_due = None
            self._cond.notify_all()
        if self._thread is not threading.current_thread():
            self._thread.join(timeout)
