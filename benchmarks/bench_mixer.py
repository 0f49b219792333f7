"""The mixer against forward kinematics, the rotation curves per sample, and the foot-skate table (issue 24).

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_mixer.py``.

On the 43-bone humanoid, timed in rounds (``_timing.rounds_ms``: one run of each task per
round, medians of the per-round ratios, so a machine whose speed drifts slows all of a
round's tasks alike):

- ``Mixer.sample(t)`` of three clips (the walk, the walk 1.3x faster, the wave masked to the
  upper body) with phase sync, against one ``forward_kinematics()`` (target: under 2x);
- the cost of one sample of the walk's 43 rotation tracks by slerp
  (``SkeletonAnimation.sample``), Hermite (``skinlab.motion.hermite``) and squad
  (``skinlab.motion.sample_squad`` with its control points computed once), against slerp;
- the foot-skate table of notebook 11 (``skinlab.course.blending.foot_skate_table``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import skinlab
from skinlab import models
from skinlab.core.motion import Clip, Mixer, bone_mask, curves, retimed

sys.path.insert(0, str(Path(__file__).parent))
from _timing import rounds_ms, verdict  # noqa: E402

MIX_RATIO = 2.0
"""Sampling and mixing three clips may cost at most this many forward kinematics."""


def three_clip_mixer(skeleton) -> Mixer:
    """The walk, the walk 1.3x faster and the wave on the upper body, phase-synchronised."""
    walk = models.walk_cycle(skeleton)
    mixer = Mixer(skeleton, phase_sync=True)
    mixer.add("walk", Clip(walk, skeleton), 0.5)
    mixer.add("faster", Clip(retimed(walk, 1.3), skeleton), 0.3)
    mixer.add("wave", Clip(models.wave(skeleton, duration=0.8), skeleton), 0.2, mask=bone_mask(skeleton, "chest"))
    return mixer


def measure(repeats: int = 301, skeleton=None) -> dict:
    """Median times (ms) and per-round ratios: the mix to FK, and each curve's sample to slerp's
    (on ``skeleton``, default the humanoid's)."""
    skeleton = models.humanoid_skeleton() if skeleton is None else skeleton
    mixer = three_clip_mixer(skeleton)
    times = iter(np.random.default_rng(0).uniform(0.0, 3.0, 100 * repeats))
    walk = models.walk_cycle(skeleton)
    spline = curves.hermite(walk)
    keys, rotations = walk.times, curves.align_hemispheres(walk.rotations)
    controls = curves.squad_controls(rotations)
    one = np.array([0.37])
    tasks = [
        skeleton.forward_kinematics,
        lambda: mixer.sample(next(times)),
        lambda: walk.sample(one, loop=False),
        lambda: spline.sample(one, loop=False),
        lambda: curves.sample_squad(keys, rotations, one, controls),
    ]
    medians, ratios = rounds_ms(tasks, repeats=repeats, warmup=5)
    return {
        "n_bones": skeleton.n_bones,
        "clips": list(mixer.clips),
        "fk_ms": medians[0],
        "mix_ms": medians[1],
        "mix_ratio": ratios[1],
        "slerp_ms": medians[2],
        "hermite_ms": medians[3],
        "squad_ms": medians[4],
        "hermite_ratio": ratios[3] / ratios[2],
        "squad_ratio": ratios[4] / ratios[2],
    }


def main() -> None:
    m = measure()
    print(f"skinlab {skinlab.__version__} mixer benchmark (medians of rounds)")
    print(f"forward_kinematics() of the {m['n_bones']}-bone humanoid: {m['fk_ms'] * 1e3:.0f} us")
    print(
        f"Mixer.sample of three clips (phase sync, a masked clip): {m['mix_ms'] * 1e3:.0f} us = "
        f"{m['mix_ratio']:.2f}x forward kinematics (target < {MIX_RATIO:.0f}x: {verdict(m['mix_ratio'], MIX_RATIO)})"
    )
    for name in ("slerp", "hermite", "squad"):
        ratio = "" if name == "slerp" else f" = {m[f'{name}_ratio']:.2f}x slerp"
        print(
            f"one sample of the walk's {m['n_bones']} rotation tracks by {name}: {m[f'{name}_ms'] * 1e3:.0f} us{ratio}"
        )
    from skinlab.course import blending

    print("foot skate of a cross-fade (notebook 11):")
    print(blending.skate_markdown())


if __name__ == "__main__":
    main()
