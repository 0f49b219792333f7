"""Forward kinematics against the skinning it feeds (issue 21: one fast forward kinematics).

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_fk.py``.

On the 43-bone humanoid and its 12,000-vertex mesh (4 bones per vertex), timed in rounds
(``_timing.rounds_ms``: one run of each task per round, medians of the per-round ratios, so a
machine whose speed drifts slows all of a round's tasks alike):

- ``forward_kinematics()`` of a posed humanoid against ``skin()`` of that pose (target: at
  most 10 % of it), twice a round: right after ``skin()``, as in a frame loop, where the
  caches hold the mesh instead of numpy's and the skeleton's (about three times slower), and
  right after itself; beside it the sheared glTF Fox (uneven static scale: linear maps);
- ``set_rotation`` of one bone (target: under 20 us; timed as 100 calls a task).
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

import numpy as np

import skinlab
from skinlab import models
from skinlab import quaternion as Q
from skinlab.models import sample_path

sys.path.insert(0, str(Path(__file__).parent))
from _timing import rounds_ms, verdict  # noqa: E402

FK_SHARE = 0.10
"""Forward kinematics may take at most this share of ``skin()`` at 12,000 vertices."""
SET_ROTATION_US = 20.0
CALLS = 100
"""``set_rotation`` calls in one timed task (one call is too short for the clock)."""


def posed_humanoid(n_vertices: int = 12_000, seed: int = 0):
    """The humanoid's binding and a skeleton posed by random bends of every bone."""
    mesh, skeleton = models.humanoid(n_vertices)
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=4)
    rng = np.random.default_rng(seed)
    bends = Q.from_axis_angle(rng.normal(size=(skeleton.n_bones, 3)), rng.uniform(-0.6, 0.6, skeleton.n_bones))
    skeleton.set_rotations(Q.multiply(skeleton.rotations, bends))
    return binding, skeleton


def sheared_fox() -> skinlab.Skeleton:
    """The Fox with its spine scaled unevenly above turning joints (as tests/strategies.py's
    ``sheared_fox``): a skeleton with linear maps."""
    doc = json.loads(sample_path("fox_gltf").read_text(encoding="utf-8"))
    next(node for node in doc["nodes"] if node.get("name") == "b_Spine01_02")["scale"] = [1.0, 1.6, 1.0]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "sheared_fox.gltf"
        path.write_text(json.dumps(doc), encoding="utf-8")
        skeleton = skinlab.load_gltf(path).skeleton
    assert skeleton.has_linear
    return skeleton


def measure(repeats: int = 41, n_vertices: int = 12_000) -> dict:
    """Median times (ms) and per-round ratios to ``skin()`` of FK, sheared FK and set_rotation."""
    binding, skeleton = posed_humanoid(n_vertices)
    pose = skeleton.forward_kinematics()
    fox = sheared_fox()
    bone, turn = skeleton.names[skeleton.n_bones // 2], Q.from_axis_angle([0.0, 0.0, 1.0], 0.3)

    def set_rotations():
        for _ in range(CALLS):
            skeleton.set_rotation(bone, turn)

    fk = skeleton.forward_kinematics
    tasks = [lambda: skinlab.skin(binding, pose), fk, fk, fox.forward_kinematics, set_rotations]
    medians, ratios = rounds_ms(tasks, repeats=repeats, warmup=3)
    return {
        "n_bones": skeleton.n_bones,
        "n_vertices": binding.n_vertices,
        "fox_bones": fox.n_bones,
        "skin_ms": medians[0],
        "after_skin_ms": medians[1],
        "after_skin_share": ratios[1],
        "fk_ms": medians[2],
        "fk_share": ratios[2],
        "sheared_fk_ms": medians[3],
        "sheared_share": ratios[3],
        "set_rotation_us": medians[4] * 1e3 / CALLS,
    }


def main() -> None:
    m = measure()
    print(f"skinlab {skinlab.__version__} forward kinematics benchmark (medians of rounds)")
    print(f"skin() of the {m['n_vertices']:,}-vertex humanoid, 4 bones per vertex: {m['skin_ms']:.3f} ms")
    for label, key in (("after another", "fk"), ("right after skin(), as in a frame loop", "after_skin")):
        share = m[f"{key}_share"]
        print(
            f"forward_kinematics() of its {m['n_bones']} bones, {label}: {m[f'{key}_ms'] * 1e3:.0f} us = "
            f"{100 * share:.1f} % of skin() (target <= {100 * FK_SHARE:.0f} %: {verdict(share, FK_SHARE)})"
        )
    print(
        f"forward_kinematics() of the sheared Fox ({m['fox_bones']} bones, linear maps): "
        f"{m['sheared_fk_ms'] * 1e3:.0f} us = {100 * m['sheared_share']:.1f} % of that skin()"
    )
    print(
        f"set_rotation of one bone: {m['set_rotation_us']:.1f} us "
        f"(target < {SET_ROTATION_US:.0f} us: {verdict(m['set_rotation_us'], SET_ROTATION_US)})"
    )


if __name__ == "__main__":
    main()
