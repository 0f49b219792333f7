"""The GPU as engines use it (issue 25): compute pre-skinning against vertex-shader skinning, an
instanced crowd against one draw per character. Ratios measured in one run, in alternation.

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_engine.py``.

Every figure is a median of paired calls through the public API (``Renderer.render_views`` and
``Renderer.render_crowd``, images read back), poses changing as under a slider. On llvmpipe the
"GPU" is the CPU: a vertex costs the same arithmetic in a compute shader as in a vertex shader, and
a draw call costs little, so these ratios show what the paths change in work done, not what a
discrete GPU would gain (there, skinning once for three views saves two passes over the vertex
data, and one instanced draw saves N - 1 draw calls and uploads; notebook 08 explains).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import skinlab
from skinlab import models
from skinlab import quaternion as quat

sys.path.insert(0, str(Path(__file__).parent))
from _timing import paired_ms  # noqa: E402

SIZE = 512
CROWD = 50


def _poses(skeleton, count: int, seed: int = 3) -> list:
    rng = np.random.default_rng(seed)
    poses = []
    for _ in range(count):
        posed = skeleton.copy()
        for name in ("upper_arm_l", "forearm_l", "thigh_r", "shin_r"):
            posed.set_rotation(name, quat.from_axis_angle(rng.normal(size=3), rng.uniform(0.2, 1.0)))
        poses.append(posed.forward_kinematics())
    return poses


def views(renderer, binding, poses, n_views: int) -> tuple[float, float, float]:
    """(vertex-shader ms, pre-skinned ms, ratio pre/vertex) for ``n_views`` views of one pose."""
    cameras = [renderer.camera_for(binding.mesh, azimuth=a) for a in np.linspace(0.0, 240.0, n_views)]
    cycle = iter(range(10**9))

    def per_draw():
        renderer.render_views(binding, poses[next(cycle) % len(poses)], cameras, pre_skin=False, antialias=False)

    def pre_skinned():
        renderer.render_views(binding, poses[next(cycle) % len(poses)], cameras, pre_skin=True, antialias=False)

    return paired_ms(per_draw, pre_skinned)


def crowd(renderer, binding, poses) -> tuple[float, float, float]:
    """(N draws ms, one instanced draw ms, ratio instanced/draws) for a crowd of :data:`CROWD`."""
    offsets = np.array([[1.2 * (k % 10), 0.0, -1.2 * (k // 10)] for k in range(CROWD)])
    chosen = [poses[k % len(poses)] for k in range(CROWD)]
    camera = renderer.camera_for(binding.mesh)
    lower, upper = binding.mesh.bounds()
    camera = skinlab.Camera.frame(lower + offsets.min(axis=0), upper + offsets.max(axis=0), elevation=25.0)

    def draws():
        renderer.render_crowd(binding, chosen, offsets, camera, instanced=False, antialias=False)

    def instanced():
        renderer.render_crowd(binding, chosen, offsets, camera, instanced=True, antialias=False)

    return paired_ms(draws, instanced)


def main() -> None:
    mesh, skeleton = models.humanoid()
    binding = skinlab.bind(mesh, skeleton)
    small_mesh, small_skeleton = models.humanoid(2_000)
    small = skinlab.bind(small_mesh, small_skeleton)
    renderer = skinlab.Renderer(width=SIZE, height=SIZE)
    try:
        poses = _poses(skeleton, 8)
        print(f"GPU paths on this machine's OpenGL ({SIZE}x{SIZE}, no MSAA), humanoid {mesh.n_vertices} vertices")
        print(f"{'case':44s} {'baseline ms':>12s} {'candidate ms':>13s} {'ratio':>7s}")
        for n_views in (1, 3):
            base, candidate, ratio = views(renderer, binding, poses, n_views)
            label = f"{n_views} view(s): vertex shader vs compute pre-skin"
            print(f"{label:44s} {base:12.2f} {candidate:13.2f} {ratio:7.2f}")
        base, candidate, ratio = crowd(renderer, small, _poses(small_skeleton, 8))
        label = f"crowd of {CROWD} x {small_mesh.n_vertices}: {CROWD} draws vs instanced"
        print(f"{label:44s} {base:12.2f} {candidate:13.2f} {ratio:7.2f}")
    finally:
        renderer.close()


if __name__ == "__main__":
    main()
