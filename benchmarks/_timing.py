"""Shared helpers for the benchmarks: medians of repeated runs (never single shots), big bindings."""

from __future__ import annotations

import time

import numpy as np

import skinlab


def _repeated(function, clock, repeats: int, warmup: int) -> tuple[float, float]:
    """``(median, best)`` of ``clock()`` differences around ``function()``, in milliseconds."""
    for _ in range(warmup):
        function()
    times = []
    for _ in range(repeats):
        start = clock()
        function()
        times.append(clock() - start)
    return float(np.median(times) * 1e3), float(np.min(times) * 1e3)


def timed(function, repeats: int = 15, warmup: int = 2) -> tuple[float, float]:
    """``(median, best)`` wall time of ``function()`` in milliseconds over ``repeats`` runs
    after ``warmup``; the best shows how much of the median is other processes sharing the CPU."""
    return _repeated(function, time.perf_counter, repeats, warmup)


def rounds_ms(tasks, clock=time.perf_counter, repeats: int = 15, warmup: int = 2) -> tuple[list, list]:
    """``tasks`` timed in rounds, one run of each per round: the median time of each in
    milliseconds, and the median over the rounds of each one's time over the first's.

    On a shared machine whose speed drifts, every task of a round sees the same spell, so the
    per-round ratios hold where ratios of separately timed medians swing. ``clock`` is
    ``time.perf_counter`` (wall) or ``time.thread_time``: this thread's CPU time, without the
    slices the scheduler gives other processes (nor OpenBLAS threads spinning after a call);
    for single-threaded work only.
    """
    for _ in range(warmup):
        for task in tasks:
            task()
    times = np.empty((repeats, len(tasks)))
    for r in range(repeats):
        for k, task in enumerate(tasks):
            start = clock()
            task()
            times[r, k] = clock() - start
    return (np.median(times, axis=0) * 1e3).tolist(), np.median(times / times[:, :1], axis=0).tolist()


def paired_ms(baseline, candidate, repeats: int = 9, warmup: int = 2) -> tuple[float, float, float]:
    """Medians of ``baseline`` and ``candidate`` timed in alternation, and the median of their
    per-pair ratios (:func:`rounds_ms` of the two)."""
    (floor, ours), (_, ratio) = rounds_ms([baseline, candidate], repeats=repeats, warmup=warmup)
    return floor, ours, ratio


def median_ms(function, repeats: int = 15, warmup: int = 2) -> float:
    """Median wall time of ``function()`` in milliseconds over ``repeats`` runs after ``warmup``."""
    return timed(function, repeats, warmup)[0]


def verdict(value: float, limit: float) -> str:
    """``ok`` or ``OVER`` against a target, for the printed tables."""
    return "ok" if value <= limit else "OVER"


def tiled(binding: skinlab.Binding, copies: int) -> skinlab.Binding:
    """The same binding repeated ``copies`` times (a large mesh with identical statistics)."""
    mesh = binding.mesh
    n = mesh.n_vertices
    triangles = np.concatenate([mesh.triangles + i * n for i in range(copies)])
    big = skinlab.Mesh(np.tile(mesh.positions, (copies, 1)), triangles, np.tile(mesh.normals, (copies, 1)))
    return skinlab.Binding(
        big,
        binding.bind_pose,
        np.tile(binding.bone_indices, (copies, 1)),
        np.tile(binding.weights, (copies, 1)),
        binding.bones_per_vertex,
        binding.exponent,
    )


def round_times_ms(
    tasks, clock=time.perf_counter, repeats: int = 15, warmup: int = 2, settle: float = 0.0
) -> np.ndarray:
    """Every round's time of each of ``tasks`` in milliseconds, shape (repeats, len(tasks)), timed
    as :func:`rounds_ms` times them, for a benchmark that reports the spread of the per-round
    ratios as well as their median.

    ``settle`` seconds of sleep, untimed, before each task let the worker threads a
    multi-threaded task leaves spinning (TBB's, OpenBLAS's) go idle, so that they do not take
    the cores from the task timed after it.
    """
    for _ in range(warmup):
        for task in tasks:
            task()
    times = np.empty((repeats, len(tasks)))
    for r in range(repeats):
        for k, task in enumerate(tasks):
            time.sleep(settle)
            start = clock()
            task()
            times[r, k] = (clock() - start) * 1e3
    return times
