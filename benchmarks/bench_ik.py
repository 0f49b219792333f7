"""Inverse kinematics speed: one solve, as a median and as a ratio to one forward-kinematics call.

Targets (issue 14): the humanoid's arm (3 bones, with its joint limits) under 1 ms, a 20-bone
tentacle under 5 ms. Each solve starts from the same pose (a fresh copy made before timing).
Run: ``.venv/bin/python benchmarks/bench_ik.py``.
"""

from __future__ import annotations

import math

import numpy as np

import skinlab
from _timing import timed, verdict
from skinlab.core import ik
from skinlab.core import quaternion as quat

REPEATS = 41


def tentacle(n_bones: int = 20) -> skinlab.Skeleton:
    """A gently curling chain of ``n_bones`` bones, 0.1 long each."""
    skeleton = skinlab.Skeleton()
    for i in range(n_bones):
        turn = quat.from_axis_angle([1.0, 0.0, 0.3], math.radians(8.0))
        skeleton.add_bone(f"t{i}", None if i == 0 else f"t{i - 1}", 0.1, turn)
    return skeleton


def time_solve(skeleton, end, target, limit_ms, label, reference_ms, **options):
    copies = iter([skeleton.copy() for _ in range(REPEATS + 2)])
    results = []
    median, best = timed(lambda: results.append(ik.solve(next(copies), end, target, **options)), REPEATS)
    result = results[-1]
    print(
        f"{label:<44} {median:7.3f} ms median (best {best:.3f}), {median / reference_ms:6.2f} x FK, "
        f"{result.iterations:3d} iterations, error {result.error:.1e}, reached {result.reached}  "
        f"[{verdict(median, limit_ms)} < {limit_ms:g} ms]"
    )


def main() -> None:
    _, humanoid = skinlab.models.humanoid(2000)
    limits = skinlab.models.humanoid_limits(humanoid)
    fk_humanoid, fk_best = timed(humanoid.forward_kinematics, REPEATS)
    print(f"{'forward kinematics, humanoid (43 bones)':<44} {fk_humanoid:7.3f} ms median (best {fk_best:.3f})")
    hand = (0.5, 1.3, 0.3)
    for method in ("fabrik", "ccd"):
        time_solve(
            humanoid,
            "hand_l",
            hand,
            1.0,
            f"arm, 3 bones, limits, {method}",
            fk_humanoid,
            chain_length=3,
            method=method,
            limits=limits,
        )
    time_solve(
        humanoid,
        "forearm_l",
        hand,
        1.0,
        "arm, 2 bones, limits, two_bone",
        fk_humanoid,
        method="two_bone",
        limits=limits,
    )
    chain = tentacle()
    fk_chain, fk_best = timed(chain.forward_kinematics, REPEATS)
    print(f"{'forward kinematics, tentacle (20 bones)':<44} {fk_chain:7.3f} ms median (best {fk_best:.3f})")
    end = chain.forward_kinematics().tails[-1]
    target = tuple(np.array([0.6, 0.9, 0.5]) * 0.8 * np.linalg.norm(end) / np.linalg.norm([0.6, 0.9, 0.5]))
    for method in ("fabrik", "ccd"):
        time_solve(chain, "t19", target, 5.0, f"tentacle, 20 bones, {method}", fk_chain, method=method)


if __name__ == "__main__":
    main()
