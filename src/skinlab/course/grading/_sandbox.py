"""The grader's end of an answer's process (:mod:`._child`): start it, talk to it, stop it.

One :class:`Sandbox` per exercise: a fresh ``python -I`` (no user site, no ``PYTHONPATH``, no
current folder on the path) in its own session and temporary folder, with a scrubbed
environment, its replies on a pipe of their own. Every reply is awaited against the
exercise's wall-clock budget; a process that overruns it, dies, floods the pipe or answers
what is not plain data (:mod:`._codec`) ends the exercise with a :class:`Stopped` and its
one-line reason, and is killed with its whole session.
"""

from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

import numpy as np

from skinlab.course.grading import _codec

CHILD = Path(__file__).with_name("_child.py")
MEMORY = 1 << 30
"""Address space an answer's process may use (bytes)."""
FILE_SIZE = 1 << 20
"""Largest file an answer's process may write (bytes), in its temporary folder only."""
MAX_REPLY = 64 << 20
"""Largest reply read from an answer's process (bytes)."""
BATCH = 32 << 10
"""Most bytes of calls sent ahead before their replies are read (well under a pipe's buffer)."""
_ENVIRONMENT = {"PATH": os.defpath, "LANG": "C.UTF-8", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}


class Stopped(BaseException):
    """An answer's process ended the exercise: timeout, crash, forbidden use or bad reply (``str`` says which).

    A :class:`BaseException`, so that it passes through a checker's ``except Exception``.
    """


def _readable() -> list[str]:
    paths = sysconfig.get_paths()
    roots = {paths[key] for key in ("stdlib", "platstdlib", "purelib", "platlib")}
    roots |= {os.path.dirname(os.path.dirname(np.__file__))}
    return sorted(os.path.realpath(root) for root in roots)


def _hidden() -> list[str]:
    """skinlab's own folder, unreadable even where it lies among the site packages."""
    return [str(Path(__file__).resolve().parents[2])]


class Sandbox:
    """An answer's process, loaded with ``setup`` (see :mod:`._child`), with ``timeout`` seconds in all."""

    def __init__(self, setup: dict, timeout: float):
        self.deadline = time.monotonic() + timeout
        self.timeout = timeout
        self._folder = tempfile.TemporaryDirectory(prefix="skinlab-grade-")
        read, write = os.pipe()
        full = {
            **setup,
            "limits": {"cpu": timeout, "memory": MEMORY, "fsize": FILE_SIZE},
            "readable": _readable(),
            "hidden": _hidden(),
        }
        environment = dict(_ENVIRONMENT, HOME=self._folder.name, TMPDIR=self._folder.name)
        try:
            self._process = subprocess.Popen(
                [sys.executable, "-I", "-B", str(CHILD), str(write)],
                stdin=subprocess.PIPE,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                cwd=self._folder.name,
                env=environment,
                pass_fds=(write,),
                start_new_session=True,
            )
        finally:
            os.close(write)
        self._replies = os.fdopen(read, "rb", buffering=0)
        self._buffer = b""
        self._send(json.dumps(full).encode("utf-8") + b"\n")

    def _send(self, line: bytes) -> None:
        """Write ``line`` to the process's stdin by the deadline (a process that stops reading cannot block us)."""
        stdin = self._process.stdin.fileno()
        os.set_blocking(stdin, False)
        with selectors.DefaultSelector() as selector:
            selector.register(stdin, selectors.EVENT_WRITE)
            while line:
                remaining = self.deadline - time.monotonic()
                if remaining <= 0 or not selector.select(remaining):
                    raise Stopped(f"timed out after {self.timeout:g} s")
                try:
                    line = line[os.write(stdin, line) :]
                except BlockingIOError:
                    continue
                except OSError:
                    raise Stopped(self._ended()) from None

    def _ended(self) -> str:
        try:
            code = self._process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            code = None
        if code is not None and code < 0:
            name = signal.Signals(-code).name
            reason = {"SIGXCPU": "ran out of CPU time", "SIGKILL": "was killed (memory?)", "SIGXFSZ": "wrote too much"}
            return f"the answer's process {reason.get(name, f'ended by {name}')}"
        return f"the answer's process ended (exit status {code})"

    def _line(self) -> bytes:
        with selectors.DefaultSelector() as selector:
            selector.register(self._replies, selectors.EVENT_READ)
            while b"\n" not in self._buffer:
                remaining = self.deadline - time.monotonic()
                if remaining <= 0 or not selector.select(remaining):
                    raise Stopped(f"timed out after {self.timeout:g} s")
                chunk = self._replies.read(1 << 16)
                if not chunk:
                    raise Stopped(self._ended())
                self._buffer += chunk
                if len(self._buffer) > MAX_REPLY:
                    raise Stopped("the answer's reply is too large")
        line, self._buffer = self._buffer.split(b"\n", 1)
        return line

    def reply(self) -> dict:
        """The next reply; :class:`Stopped` if it says ``forbidden``, or on a timeout, crash or bad data."""
        try:
            message = _codec.loads(self._line())
        except _codec.DecodeError as error:
            raise Stopped(f"the answer sent {error}, not plain data") from None
        if "forbidden" in message:
            raise Stopped(f"forbidden: {message['forbidden']}")
        return message

    @staticmethod
    def _line_of(args: tuple) -> bytes:
        try:
            return _codec.dumps({"args": list(args)})
        except TypeError as error:
            raise ValueError(f"args: cannot send {error} to an answer's process") from None

    def call(self, args: tuple) -> dict:
        """The reply to one call of the answer's function with ``args``."""
        self._send(self._line_of(args))
        return self.reply()

    def call_many(self, calls: list[tuple]) -> list[dict]:
        """The replies to several calls, sent ahead in batches of about :data:`BATCH` bytes."""
        replies, lines = [], [self._line_of(args) for args in calls]
        while lines:
            size, count = 0, 0
            while count < len(lines) and (count == 0 or size + len(lines[count]) <= BATCH):
                size, count = size + len(lines[count]), count + 1
            self._send(b"".join(lines[:count]))
            replies += [self.reply() for _ in range(count)]
            lines = lines[count:]
        return replies

    def close(self) -> None:
        """Kill the process and its session and remove its folder."""
        try:
            os.killpg(self._process.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            self._process.kill()
        self._process.wait()
        self._process.stdin.close()
        self._replies.close()
        self._folder.cleanup()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
