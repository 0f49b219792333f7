"""Parsing time grows linearly with the joints and nodes: 4 times the file, about 4 times the time.

Issue 23 (review D9) measured quadratic parses: a 40,000-node glTF chain in 7-14 s, 20,000 BVH
siblings in 26 s, 8,000 reversed skeleton JSON siblings in 4.9 s. Each case here loads the
files of ``benchmarks/bench_parse.py`` at ``n`` and ``4 n`` joints or nodes and compares the
CPU times of this thread (the best of a few loads each, so that other processes on a shared
machine do not count): a linear parse gives a ratio near 4, a quadratic one near 16, and the
bound, 9, sits between. ``benchmarks/bench_parse.py`` prints the times at 100,000.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import bench_parse  # noqa: E402

RATIO = 9.0
"""The largest CPU time ratio of the 4 n load to the n load taken as linear (linear: 4, quadratic: 16)."""


def _cpu_seconds(path: Path, loads: int) -> float:
    best = float("inf")
    for _ in range(loads):
        start = time.thread_time()
        bench_parse.load_quietly(path)
        best = min(best, time.thread_time() - start)
    return best


@pytest.mark.parametrize(
    "case, n",
    [
        ("BVH chain", 1_000),
        ("BVH siblings", 1_500),
        ("glTF node chain", 2_000),
        ("glTF node siblings", 2_000),
        ("glTF joint chain", 700),
        ("skeleton JSON siblings", 1_000),
    ],
)
def test_four_times_the_file_takes_about_four_times_as_long(tmp_path, case, n):
    small, large = bench_parse.build(case, n, tmp_path), bench_parse.build(case, 4 * n, tmp_path)
    bench_parse.load_quietly(small)  # (first use: imports, caches)
    ratio = _cpu_seconds(large, 2) / _cpu_seconds(small, 3)
    if ratio >= RATIO:
        pytest.fail(f"{case}: {4 * n} take {ratio:.1f} times the CPU time of {n} (linear: 4)")
