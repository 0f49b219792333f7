"""Real rigs and real motion: file loading and the matrix palette, each beside a baseline in the same run.

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_rigs.py``.

- Loading the embedded Fox ``.gltf`` and skinning it, against ``json.load`` plus
  ``base64.b64decode`` of the same file (target: within 3x).
- Loading a 4,000-frame BVH (the CMU clip's header and its 16 frames repeated with noise),
  against ``numpy.loadtxt`` on its MOTION block, the two timed in alternation (target: within 2x).
- The matrix palette on the CPU at 100k vertices against the thesis's local-copy formula
  (``skin_reference``) and the fast ``lbs`` path (target: no slower than the thesis path), and
  on the GPU (transform feedback) with the bytes per vertex each shader reads.
"""

from __future__ import annotations

import base64
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import skinlab
from skinlab.models.samples import sample_path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import median_ms, tiled, verdict  # noqa: E402

FRAMES = 4_000


def bench_gltf() -> None:
    path = sample_path("fox_gltf")

    def baseline():
        with open(path, encoding="utf-8") as handle:
            doc = json.load(handle)
        return [base64.b64decode(b["uri"].split(",", 1)[1]) for b in doc["buffers"]]

    def load_and_skin():
        rig = skinlab.load_gltf(path)
        return skinlab.skin(rig.binding, rig.skeleton.forward_kinematics())

    floor, ours = median_ms(baseline), median_ms(load_and_skin)
    ratio = ours / floor
    print(f"Fox.gltf: json.load + b64decode {floor:7.2f} ms   load_gltf + skin {ours:7.2f} ms   ratio {ratio:5.2f}")
    print(f"          target <= 3x: {verdict(ratio, 3.0)}")


def long_bvh(folder: Path) -> Path:
    """The CMU clip's header with FRAMES frames: its 16 frames repeated, with noise."""
    text = sample_path("cmu_01_02").read_text().replace("\r\n", "\n")
    head, motion = text.split("MOTION\n", 1)
    rows = np.array([line.split() for line in motion.strip().split("\n")[2:]], dtype=float)
    rng = np.random.default_rng(0)
    frames = rows[np.arange(FRAMES) % len(rows)] + rng.normal(scale=0.01, size=(FRAMES, rows.shape[1]))
    body = "\n".join(" ".join(f"{x:.6f}" for x in row) for row in frames)
    path = folder / "long.bvh"
    path.write_text(f"{head}MOTION\nFrames: {FRAMES}\nFrame Time: 0.0083333\n{body}\n")
    return path


def paired_ms(baseline, candidate, repeats: int = 9, warmup: int = 2) -> tuple[float, float, float]:
    """Medians of ``baseline`` and ``candidate`` timed in alternation, and the median of their
    per-pair ratios: on a shared machine whose speed drifts, both see the same spell."""
    for _ in range(warmup):
        baseline(), candidate()
    pairs = []
    for _ in range(repeats):
        start = time.perf_counter()
        baseline()
        middle = time.perf_counter()
        candidate()
        pairs.append((middle - start, time.perf_counter() - middle))
    floor, ours = np.array(pairs).T * 1e3
    return float(np.median(floor)), float(np.median(ours)), float(np.median(ours / floor))


def bench_bvh() -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = long_bvh(Path(folder))
        lines = path.read_text().split("\n")
        skip = lines.index("MOTION") + 3
        channels = len(lines[skip].split())
        floor, ours, ratio = paired_ms(lambda: np.loadtxt(path, skiprows=skip), lambda: skinlab.load_bvh(path))
    print(
        f"BVH, {FRAMES} frames, {channels} channels: loadtxt {floor:7.1f} ms   load_bvh {ours:7.1f} ms   "
        f"ratio {ratio:.2f} (median of alternated pairs)"
    )
    print(f"          target <= 2x: {verdict(ratio, 2.0)}")


def bench_palette() -> None:
    mesh, skeleton = skinlab.models.humanoid(12_000)
    small = skinlab.bind(mesh, skeleton)
    binding = tiled(small, int(np.ceil(100_000 / small.n_vertices)))
    posed = skeleton.copy()
    skinlab.walk_cycle(skeleton).apply(posed, 0.3)
    pose = posed.forward_kinematics()
    n = binding.n_vertices
    thesis = median_ms(lambda: skinlab.skin_reference(binding, pose), repeats=7)
    lbs = median_ms(lambda: skinlab.skin(binding, pose), repeats=7)
    palette = median_ms(lambda: skinlab.skin(binding, pose, method="palette"), repeats=7)
    print(f"CPU, {n} vertices: thesis local copies (skin_reference) {thesis:7.1f} ms   lbs {lbs:6.1f} ms")
    print(f"          palette {palette:6.1f} ms: {palette / thesis:4.2f}x the thesis path, {palette / lbs:4.2f}x lbs")
    print(f"          target: palette no slower than the thesis path: {verdict(palette / thesis, 1.0)}")
    try:
        renderer = skinlab.Renderer(64, 64)
    except Exception as exc:  # no OpenGL: the CPU rows stand alone
        print(f"GPU: unavailable ({exc})")
        return
    bytes_per_vertex = {"lbs": 32 * 4, "palette": 14 * 4}
    for method in ("lbs", "palette"):
        ms = median_ms(lambda: renderer.skin_on_gpu(binding, pose, method=method), repeats=7)
        print(f"GPU transform feedback, {method:7s}: {ms:7.1f} ms, {bytes_per_vertex[method]} bytes per vertex")
    renderer.close()


def main() -> None:
    """Print the three comparisons."""
    bench_gltf()
    bench_bvh()
    bench_palette()


if __name__ == "__main__":
    main()
