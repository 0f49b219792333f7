"""Shared timing helpers for the benchmarks: medians of repeated runs, never single shots."""

from __future__ import annotations

import time

import numpy as np


def median_ms(function, repeats: int = 15, warmup: int = 2) -> float:
    """Median wall time of ``function()`` in milliseconds over ``repeats`` runs after ``warmup``."""
    for _ in range(warmup):
        function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(np.median(times) * 1e3)


def verdict(value: float, limit: float) -> str:
    """``ok`` or ``OVER`` against a target, for the printed tables."""
    return "ok" if value <= limit else "OVER"
