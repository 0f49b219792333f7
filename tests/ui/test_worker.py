"""The latest-value-wins worker: coalescing, sharpening once requests rest, the busy factor, errors."""

from __future__ import annotations

import threading
import time

import pytest

from skinlab.ui import LatestValueWorker


def test_worker_coalesces_to_the_latest_state():
    seen = []
    started = threading.Event()

    def work(state):
        started.set()
        time.sleep(0.05)
        seen.append(state)

    worker = LatestValueWorker(work, idle_delay=0.0)
    try:
        worker.submit(0)
        started.wait(5)
        for i in range(1, 50):
            worker.submit(i)
        assert worker.wait(10)
        assert seen[-1] == 49
        assert len(seen) <= 3
        assert worker.submitted == 50
        assert worker.runs == len(seen)
    finally:
        worker.close()


def test_worker_sharpens_once_the_requests_rest():
    log = []
    worker = LatestValueWorker(
        lambda s: (log.append(("run", s)), time.sleep(0.02)), on_idle=lambda: log.append(("idle",)), idle_delay=0.2
    )
    try:
        worker.submit("first")
        assert worker.wait(5)
        assert log == [("run", "first"), ("idle",)]
        worker.submit("a")
        time.sleep(0.05)
        worker.submit("b")
        assert worker.wait_drawn(5)
        assert log[-1] == ("run", "b")
        assert not worker.idle()
        assert worker.wait(5)
        assert log[2:] == [("run", "a"), ("run", "b"), ("idle",)]
    finally:
        worker.close()


def test_busy_factor_is_the_load_average_per_core_and_at_least_one(monkeypatch):
    from skinlab.ui import _worker

    monkeypatch.setattr(_worker.os, "cpu_count", lambda: 2)
    for load, factor in [(10.0, 5.0), (3.0, 1.5), (0.4, 1.0)]:
        monkeypatch.setattr(_worker.os, "getloadavg", lambda load=load: (load, 0.0, 0.0))
        assert _worker.busy_factor() == factor

    def unknown():
        raise OSError("no load average here")

    monkeypatch.setattr(_worker.os, "getloadavg", unknown)
    assert _worker.busy_factor() == 1.0


def test_on_a_busy_machine_the_sharp_frame_waits_longer(monkeypatch):
    from skinlab.ui import _worker

    monkeypatch.setattr(_worker, "busy_factor", lambda: 6.0)
    ran, idled = [], []
    worker = LatestValueWorker(lambda s: ran.append(time.monotonic()), on_idle=lambda: idled.append(time.monotonic()))
    try:
        worker.submit("step")
        assert worker.wait(10)
        assert idled[0] - ran[0] >= 6.0 * 0.25 - 0.01  # the default idle_delay, stretched
    finally:
        worker.close()


def test_worker_reports_errors_and_keeps_going():
    errors = []

    def work(state):
        if state == "bad":
            raise ValueError("broken state")

    worker = LatestValueWorker(work, on_error=lambda exc, text: errors.append((exc, text)), idle_delay=0.0)
    try:
        worker.submit("bad")
        assert worker.wait(5)
        worker.submit("good")
        assert worker.wait(5)
        assert worker.runs == 2
        assert isinstance(worker.last_error, ValueError)
        assert "broken state" in errors[0][1]
        worker.close()
        with pytest.raises(RuntimeError, match="closed"):
            worker.submit("late")
    finally:
        worker.close()
