"""Renderer.close() while other threads render, and many renderers made and closed in one process.

The GL thread queues a call and the stop under one lock (skinlab.render._gl.GLThread): a call
either runs before the context is released or raises "this Renderer is closed". A renderer's
EGL context is unbound from its thread when released, so the driver frees it.
"""

from __future__ import annotations

import gc
import queue
import sys
import threading

import pytest

from skinlab.render._gl import GLThread
from skinlab.render.renderer import Renderer

CLOSED = "this Renderer is closed"


class _SwitchingQueue:
    """A queue whose first call's ``put`` starts ``stop`` on another thread and gives it 0.2 s:
    the worst thread switch between a call's closed check and its enqueue."""

    def __init__(self):
        self._queue, self.start_stop, self._first = queue.SimpleQueue(), None, True

    def get(self):
        return self._queue.get()

    def put(self, item):
        if item is not None and self._first and self.start_stop is not None:
            self._first = False
            self.start_stop().join(timeout=0.2)
        self._queue.put(item)


def test_a_call_racing_stop_runs_or_raises_and_never_waits_forever(monkeypatch):
    switching = _SwitchingQueue()
    with monkeypatch.context() as patch:
        patch.setattr(queue, "SimpleQueue", lambda: switching)
        worker = GLThread("race", CLOSED)
    released, stoppers = [], []

    def start_stop():
        stopper = threading.Thread(target=worker.stop, args=(lambda: released.append(True),), daemon=True)
        stopper.start()
        stoppers.append(stopper)
        return stopper

    switching.start_stop = start_stop
    results = []
    caller = threading.Thread(target=lambda: results.append(worker.call(lambda: not released)), daemon=True)
    caller.start()
    caller.join(timeout=5)
    assert not caller.is_alive()  # else the call was queued after the end of the queue and waits forever
    assert results == [True]  # it ran, before the release
    stoppers[0].join(timeout=5)
    assert released == [True]
    with pytest.raises(RuntimeError, match=CLOSED):
        worker.call(lambda: None)


def _render_while_closing(binding, threads: int, renders: int) -> list:
    """One renderer, ``threads`` threads each rendering ``renders`` times from a barrier, closed
    from this thread at the same barrier; what each render gave."""
    renderer = Renderer(8, 8, samples=0)
    barrier = threading.Barrier(threads + 1)
    outcomes = []

    def work():
        barrier.wait()
        for _ in range(renders):
            try:
                outcomes.append(renderer.render(binding).shape)
            except Exception as exc:  # noqa: BLE001 (every kind is recorded and checked)
                outcomes.append(f"{type(exc).__name__}: {exc}")

    workers = [threading.Thread(target=work, daemon=True) for _ in range(threads)]
    for thread in workers:
        thread.start()
    barrier.wait()
    renderer.close()
    for thread in workers:
        thread.join(timeout=20)
    outcomes.extend("BLOCKED" for thread in workers if thread.is_alive())
    for after in (lambda: renderer.render(binding), lambda: renderer.skin_on_gpu(binding), renderer.cache_info):
        with pytest.raises(RuntimeError, match=CLOSED):
            after()
    return outcomes


def _stress(binding, trials: int) -> set:
    switch = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        seen = set()
        for _ in range(trials):
            seen.update(_render_while_closing(binding, threads=4, renders=3))
        return seen
    finally:
        sys.setswitchinterval(switch)


def test_close_during_renders_from_other_threads(tube):
    seen = _stress(tube[0], trials=4)
    assert seen <= {(8, 8, 4), f"RuntimeError: {CLOSED}"}


@pytest.mark.integration  # 60 renderers made and raced, about 8 s on a loaded 2-core machine
def test_close_during_renders_from_other_threads_many_times(tube):
    seen = _stress(tube[0], trials=60)
    assert seen <= {(8, 8, 4), f"RuntimeError: {CLOSED}"}
    assert f"RuntimeError: {CLOSED}" in seen  # some renders did come after close


def _rss_mb() -> float:
    with open("/proc/self/status", encoding="ascii") as status:
        line = next(line for line in status if line.startswith("VmRSS:"))
    return int(line.split()[1]) / 1024.0


def _growth_mb(binding, warmup: int, cycles: int) -> float:
    """RSS growth (MB) over ``cycles`` renderers made (drawing ``binding`` once, if given) and
    closed, after ``warmup`` such cycles."""

    def cycle():
        renderer = Renderer(16, 16, samples=0)
        if binding is not None:
            renderer.render(binding)
        renderer.close()

    for _ in range(warmup):
        cycle()
    gc.collect()
    before = _rss_mb()
    for _ in range(cycles):
        cycle()
    gc.collect()
    return _rss_mb() - before


needs_proc = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads RSS from /proc/self/status")


@needs_proc
def test_renderers_made_and_closed_give_their_memory_back():
    # each cycle kept about 3.3 MB (6 MB with a render) before the context was unbound
    growth = _growth_mb(None, warmup=4, cycles=8)
    assert growth < 10.0  # MB kept by 8 renderers made and closed


@needs_proc
@pytest.mark.integration  # 320 renderers made, drawn and closed: about 20 s on a loaded 2-core machine
def test_300_renderers_made_and_closed_keep_memory_flat(tube):
    # The allocator settles over the first ~70 cycles (RSS +17 MB by cycle 70, measured); after that
    # each renderer kept about 0.05 MB (2.7 MB per 50), where before the context was unbound it kept 6 MB.
    growth = _growth_mb(tube[0], warmup=70, cycles=250)
    assert growth < 40.0  # MB kept by the last 250 of 320 renderers made, drawn and closed
