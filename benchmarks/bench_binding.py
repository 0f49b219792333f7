"""Binding speed and memory per method (issue 12: weights that follow the body).

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_binding.py``.

Prints the median of repeated ``skinlab.bind`` calls on the procedural humanoid for each
method, with the ratio against ``method="distance"`` (the thesis's, measured in the same run
on the same mesh), and for 100,000 vertices the peak memory of a fresh process that loads the
humanoid from files (built and saved by this process: building it peaks higher than binding)
and binds it with bone heat (``VmHWM`` of ``/proc/self/status``, the resident high-water mark,
which counts the sparse factorisation's C allocations too, unlike tracemalloc, and starts
afresh with the process, unlike ``ru_maxrss``, which Linux carries over from the parent),
against the same process's peak before binding.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import skinlab
from skinlab import models
from skinlab.core.weights import WEIGHT_METHODS

sys.path.insert(0, str(Path(__file__).parent))
from _timing import timed, verdict  # noqa: E402

TARGETS_S = {("heat", 12_000): 1.0, ("geodesic", 12_000): 3.0, ("heat", 100_000): 30.0}
PEAK_TARGET_MB = 2048.0
REPEATS = {12_000: 7, 100_000: 3}

_CHILD = """
import sys, time
import numpy as np
import skinlab

def peak_mb():
    with open("/proc/self/status") as status:
        line = next(line for line in status if line.startswith("VmHWM:"))
    return int(line.split()[1]) / 1024

arrays = np.load(sys.argv[1])
mesh = skinlab.Mesh(arrays["positions"], arrays["triangles"], arrays["normals"])
skeleton = skinlab.load(sys.argv[2]).skeleton
before = peak_mb()
start = time.perf_counter()
skinlab.bind(mesh, skeleton, method="heat")
seconds = time.perf_counter() - start
print(before, peak_mb(), seconds)
"""


def available_methods() -> list:
    """The binding methods whose optional libraries are installed; each other one is printed as skipped."""
    names = []
    for name, method in WEIGHT_METHODS.items():
        try:
            method.check_available()
        except ImportError as error:
            print(f"  skipped {name}: {error}")
            continue
        names.append(name)
    return names


def bind_times(n: int, methods) -> dict:
    mesh, skeleton = models.humanoid(n)
    repeats = REPEATS[n]
    return {
        method: timed(lambda: skinlab.bind(mesh, skeleton, method=method), repeats=repeats, warmup=1)
        for method in methods
    }


def peak_memory(n: int):
    """(MB after loading the humanoid, MB peak after binding it with heat, seconds) in a fresh process."""
    mesh, skeleton = models.humanoid(n)
    with tempfile.TemporaryDirectory() as folder:
        arrays, bones = Path(folder) / "mesh.npz", Path(folder) / "skeleton.json"
        np.savez(arrays, positions=mesh.positions, triangles=mesh.triangles, normals=mesh.normals)
        skinlab.save(bones, skeleton)
        command = [sys.executable, "-c", _CHILD, str(arrays), str(bones)]
        out = subprocess.run(command, capture_output=True, text=True, check=True)
    before, peak, seconds = (float(v) for v in out.stdout.split())
    return before, peak, seconds


def main() -> None:
    print(f"skinlab {skinlab.__version__}: bind(method=...) on the humanoid, median (best) of repeated runs")
    methods = available_methods()
    for n in (12_000, 100_000):
        times = bind_times(n, methods)
        base = times["distance"][0]
        for method, (median, best) in times.items():
            line = f"  {n:>7} vertices  {method:>8}: {median / 1e3:7.3f} s (best {best / 1e3:.3f})"
            line += f"  x{median / base:6.1f} distance"
            target = TARGETS_S.get((method, n))
            if target is not None:
                line += f"  target < {target:g} s: {verdict(median / 1e3, target)}"
            print(line)
    if "heat" not in methods:
        return
    start = time.perf_counter()
    before, peak, seconds = peak_memory(100_000)
    print(
        f"  100000 vertices heat, fresh process: peak {peak:.0f} MB (loaded humanoid {before:.0f} MB, "
        f"binding adds {peak - before:.0f} MB)  target < {PEAK_TARGET_MB:g} MB: {verdict(peak, PEAK_TARGET_MB)}; "
        f"bind {seconds:.2f} s, process {time.perf_counter() - start:.1f} s"
    )


if __name__ == "__main__":
    main()
