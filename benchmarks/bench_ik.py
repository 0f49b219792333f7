"""Inverse kinematics speed: one solve, as a median and as a ratio to one forward-kinematics call.

Targets (issue 14): the humanoid's arm (3 bones, with its joint limits) under 1 ms, a 20-bone
tentacle under 5 ms, each solve from the same pose (a fresh copy made before timing). The
arm is timed on a target the bind pose is far from (the hand raised in front) and on one made
by forward kinematics from a bent, limited pose. Then the iterations each solver needs on a
few targets, with and without the humanoid's limits.
Run: ``.venv/bin/python benchmarks/bench_ik.py``.
"""

from __future__ import annotations

import math
import os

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


def bent_arm_target(humanoid) -> tuple:
    """Where the left hand's tail is with the shoulder swung 60 degrees, the elbow bent 70, the wrist 20."""
    posed = humanoid.copy()
    for name, axis, degrees in (
        ("upper_arm_l", (1, 0, 0), -60),
        ("forearm_l", (1, 0, 0), 70),
        ("hand_l", (0, 0, 1), 20),
    ):
        posed.set_rotation(
            name, quat.multiply(humanoid.rotation(name), quat.from_axis_angle(axis, math.radians(degrees)))
        )
    return tuple(posed.forward_kinematics().tails[posed.index("hand_l")])


def time_solve(skeleton, end, target, limit_ms, label, reference_ms, **options):
    copies = iter([skeleton.copy() for _ in range(REPEATS + 2)])
    results = []
    median, best = timed(lambda: results.append(ik.solve(next(copies), end, target, **options)), REPEATS)
    result = results[-1]
    print(
        f"{label:<46} {median:7.3f} ms median (best {best:.3f}), {median / reference_ms:6.2f} x FK, "
        f"{result.iterations:3d} iterations, error {result.error:.1e}, reached {result.reached}  "
        f"[{verdict(median, limit_ms)} < {limit_ms:g} ms]"
    )


def iteration_table(humanoid, limits) -> None:
    print("\niterations from the bind pose (error); the same targets with and without the humanoid's limits")
    targets = {
        "hand in front (hand_l, 3 bones)": ("hand_l", 3, (0.5, 1.3, 0.3)),
        "hand, bent pose (hand_l, 3 bones)": ("hand_l", 3, bent_arm_target(humanoid)),
        "foot forward (foot_l, 3 bones)": ("foot_l", 3, (0.15, 0.35, 0.35)),
        "ankle forward (shin_l, 2 bones)": ("shin_l", 2, (0.15, 0.3, 0.3)),
    }
    for label, (end, n, target) in targets.items():
        cells = []
        for method in ik.METHODS:
            if method == "two_bone" and n != 2:
                cells.append(f"{'':>29}")
                continue
            for chain_limits, tag in ((None, "free"), (limits, "limits")):
                result = ik.solve(humanoid.copy(), end, target, chain_length=n, method=method, limits=chain_limits)
                cells.append(f"{method} {tag} {result.iterations:3d} ({result.error:.0e})")
        print(f"{label:<36} " + "  ".join(cells))


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}")
    _, humanoid = skinlab.models.humanoid(2000)
    limits = skinlab.models.humanoid_limits(humanoid)
    fk_humanoid, fk_best = timed(humanoid.forward_kinematics, REPEATS)
    print(f"{'forward kinematics, humanoid (43 bones)':<46} {fk_humanoid:7.3f} ms median (best {fk_best:.3f})")
    for target_label, hand in (("hand in front", (0.5, 1.3, 0.3)), ("bent pose", bent_arm_target(humanoid))):
        for method in ("fabrik", "ccd"):
            for chain_limits, tag in ((limits, "limits"), (None, "free")):
                time_solve(humanoid, "hand_l", hand, 1.0, f"arm, 3 bones, {tag}, {method}, {target_label}",
                           fk_humanoid, chain_length=3, method=method, limits=chain_limits)  # fmt: skip
    time_solve(humanoid, "forearm_l", (0.5, 1.3, 0.3), 1.0, "arm, 2 bones, limits, two_bone", fk_humanoid,
               method="two_bone", limits=limits)  # fmt: skip
    chain = tentacle()
    fk_chain, fk_best = timed(chain.forward_kinematics, REPEATS)
    print(f"{'forward kinematics, tentacle (20 bones)':<46} {fk_chain:7.3f} ms median (best {fk_best:.3f})")
    end = chain.forward_kinematics().tails[-1]
    target = tuple(np.array([0.6, 0.9, 0.5]) * 0.8 * np.linalg.norm(end) / np.linalg.norm([0.6, 0.9, 0.5]))
    for method in ("fabrik", "ccd"):
        time_solve(chain, "t19", target, 5.0, f"tentacle, 20 bones, {method}", fk_chain, method=method)
    iteration_table(humanoid, limits)


if __name__ == "__main__":
    main()
