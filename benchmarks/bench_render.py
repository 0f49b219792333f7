"""GPU skinning and rendering speed (issue 3), beside the thesis's table (section 4.3).

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_render.py``.

Every figure is the median of repeated calls through the public API, from the Python call to
the numpy result: the bone uniforms are uploaded, the frame drawn and resolved (MSAA) and
read back into a ``(height, width, 4)`` array; ``skin_on_gpu`` includes the transform
feedback read-back and the float64 conversion. Poses change from call to call (a slider
drag); the mesh is uploaded once per binding, before timing.

The thesis measured a Core2 Duo E6550 with an ATI Radeon HD 2400 at 1680x1050 without
antialiasing; its "double", "quadruple" and "sextuple" models repeat the original model, so
here the 11,735-vertex humanoid's binding is repeated (the copies drawn in place) and the
thesis's table is repeated at its own resolution and without antialiasing, static (the rest
mesh, no skinning) and skinned.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

import skinlab
from skinlab import models
from skinlab import quaternion as Q
from skinlab.rendering import Renderer
from skinlab.speed import THESIS_TABLE

sys.path.insert(0, str(Path(__file__).parent))
from _timing import tiled, verdict  # noqa: E402

THESIS_SIZE = (1680, 1050)


def poses(skeleton: skinlab.Skeleton, count: int = 8, seed: int = 0) -> list:
    """``count`` random poses (every bone bent up to 0.5 rad about a random axis)."""
    rng = np.random.default_rng(seed)
    result = []
    for _ in range(count):
        posed = skeleton.copy()
        bends = Q.from_axis_angle(rng.normal(size=(skeleton.n_bones, 3)), rng.uniform(-0.5, 0.5, skeleton.n_bones))
        posed.set_rotations(Q.multiply(skeleton.rotations, bends))
        result.append(posed.forward_kinematics())
    return result


def timed(function, repeats: int, warmup: int) -> tuple:
    """``(median, best)`` wall time of ``function()`` in ms; the best shows how much of the
    median is other processes sharing the CPU."""
    for _ in range(warmup):
        function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(np.median(times) * 1e3), float(np.min(times) * 1e3)


def frame_ms(renderer: Renderer, obj, pose_list, repeats: int = 30, **kwargs) -> tuple:
    """``(median, best)`` ms of ``renderer.render`` cycling through ``pose_list`` (None: no pose)."""
    calls = iter(range(10**9))
    camera = renderer.camera_for(obj)

    def one():
        renderer.render(obj, pose_list[next(calls) % len(pose_list)] if pose_list else None, camera=camera, **kwargs)

    return timed(one, repeats, warmup=3)


def skin_ms(renderer: Renderer, binding, pose_list, repeats: int = 30) -> tuple:
    calls = iter(range(10**9))
    return timed(lambda: renderer.skin_on_gpu(binding, pose_list[next(calls) % len(pose_list)]), repeats, warmup=2)


def load() -> str:
    return "load average %.2f" % os.getloadavg()[0] if hasattr(os, "getloadavg") else "load unknown"


def main() -> None:
    mesh12, skeleton = models.humanoid(12_000)
    binding12 = skinlab.bind(mesh12, skeleton)
    mesh100, skeleton100 = models.humanoid(100_000)
    binding100 = skinlab.bind(mesh100, skeleton100)
    million = tiled(binding12, -(-1_000_000 // binding12.n_vertices))
    pose_list = poses(skeleton)
    pose_list100 = poses(skeleton100)

    with Renderer(512, 512, samples=4) as renderer:
        info = renderer.info
        print(f"skinlab {skinlab.__version__} GPU benchmark on {info['GL_RENDERER']} ({info['GL_VERSION']}), "
              f"{os.cpu_count()} CPU cores ({load()}); humanoid with {skeleton.n_bones} bones, 4 bones per vertex")
        print("median of repeated calls, read-back included; default colours (influence view), lit;")
        print("'4x MSAA' is the default, 'none' is render(..., antialias=False)")
        print()
        rows = []
        with Renderer(1024, 1024, samples=4) as large:
            for antialias in (True, False):
                label = "4x MSAA" if antialias else "none"
                rows.append(("render", binding12, "512x512", label,
                             frame_ms(renderer, binding12, pose_list, antialias=antialias), 8.0))
                rows.append(("render", binding12, "1024x1024", label,
                             frame_ms(large, binding12, pose_list, antialias=antialias), 12.0))
                rows.append(("render", binding100, "512x512", label,
                             frame_ms(renderer, binding100, pose_list100, repeats=15, antialias=antialias), 50.0))
        rows.append(("skin_on_gpu", binding12, "-", "-", skin_ms(renderer, binding12, pose_list), 1.0))
        rows.append(("skin_on_gpu", million, "-", "-", skin_ms(renderer, million, pose_list, repeats=10), 60.0))
        header = (f"{'what':<12} | {'vertices':>9} | {'image':<9} | {'antialias':<9} | {'median ms':>9} | "
                  f"{'best ms':>7} | {'target':>6} |")
        print(header)
        print("-" * len(header))
        for what, binding, image, antialias, (ms, best), target in rows:
            print(f"{what:<12} | {binding.n_vertices:>9,} | {image:<9} | {antialias:<9} | {ms:>9.2f} | "
                  f"{best:>7.2f} | {target:>6.1f} | {verdict(ms, target)}")
        renderer.clear_cache()
        del million

    print()
    width, height = THESIS_SIZE
    print(f"The thesis's table (section 4.3: Radeon HD 2400, {width}x{height}, no antialiasing, skinned) beside")
    print("skinlab on this machine at the same size, no antialiasing, plain colour; static = the rest mesh")
    print("without skinning (mesh.vert), skinned = the thesis's shader (skin.vert); copies drawn in place")
    print()
    originals = {n: skinlab.bind(*models.humanoid(n)) for n in (547, 2_501)}
    originals[11_735] = skinlab.bind(*models.humanoid(11_735))
    header = (f"{'model':<12} | {'vertices':>8} | {'triangles':>9} | {'thesis ms':>9} | {'fps':>4} | "
              f"{'static ms':>9} | {'skinned ms':>10} | {'fps':>5} | {'speed-up':>8}")
    print(header)
    print("-" * len(header))
    with Renderer(width, height, samples=0) as renderer:
        for row in THESIS_TABLE:
            binding = originals.get(row.vertices) or tiled(originals[11_735], row.vertices // 11_735)
            static, _ = frame_ms(renderer, binding.mesh, None, color="plain")
            skinned, _ = frame_ms(renderer, binding, pose_list, color="plain")
            print(f"{row.model:<12} | {binding.n_vertices:>8,} | {binding.mesh.n_triangles:>9,} | {row.ms:>9.0f} | "
                  f"{row.fps:>4.0f} | {static:>9.2f} | {skinned:>10.2f} | {1e3 / skinned:>5.0f} | "
                  f"{row.ms / skinned:>7.1f}x")
            renderer.clear_cache()
    print()
    print("The thesis's frame times include ~8 ms of its UI and housekeeping; its triangle counts")
    print("differ slightly from the procedural humanoid's. Medians; other processes on the same")
    print(f"cores inflate them ({load()} at the end).")


if __name__ == "__main__":
    main()
