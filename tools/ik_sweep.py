"""Sweep the inverse-kinematics solvers over many limited targets and count the misses.

Usage::

    python tools/ik_sweep.py property SEEDS [FIRST]   # the property test's poses, seeds FIRST.. FIRST+SEEDS-1
    python tools/ik_sweep.py corner COUNT [SEED]      # arms drawn at the near-singular corner

``property`` solves, for every seed, every limb and solver of
``tests/core/test_ik.py::test_targets_reachable_within_the_limits_are_met_and_the_limits_kept``
from the bind pose and from another limited pose (36 solves a seed), with that test's poses
(:func:`test_ik.random_allowed`: a third of the angles exactly at a stop, a third within 2
degrees of one). ``corner`` draws arms whose target is hardest to meet: the shoulder on the
rim of its cone with its twist at a stop, the elbow within 1 degree of straight, the wrist
often at a stop, so the hand is within about 0.01 % of full reach; CCD or FABRIK, from the
bind pose or a random limited pose.

A miss is a solve that ends farther than 1e-6 of the chain's length from the target, leaves a
limit by 1e-7 or more, or runs more iterations than :data:`skinlab.core.ik.DEFAULT_ITERATIONS`.
Each miss is printed as it happens; the last lines give the count, the worst error (in chain
lengths) and the iterations' median and maximum per solver.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

import skinlab
from skinlab import quaternion as quat
from skinlab.core import ik

sys.path[:0] = [str(Path(__file__).resolve().parents[1] / "tests" / part) for part in ("core", "")]
from test_ik import LIMBS, random_allowed  # noqa: E402  (the property test's poses, not a copy)

TWO_BONE_CHAINS = {
    end: (end.replace("hand", "forearm").replace("foot", "shin"), 2) for end in ("hand_l", "hand_r", "foot_l", "foot_r")
}
"""The two-bone chain the property test solves instead of a three-bone limb (as that test does)."""


def _tail(skeleton, name):
    return skeleton.forward_kinematics().tails[skeleton.index(name)]


def _cone(limit, swing, heading, twist):
    tilt = quat.from_axis_angle([math.cos(heading), 0.0, math.sin(heading)], swing)
    return quat.multiply(limit.rest, quat.multiply(tilt, quat.from_axis_angle([0.0, 1.0, 0.0], twist)))


class _Tally:
    def __init__(self):
        self.count, self.misses, self.worst = 0, 0, 0.0
        self.iterations = {method: [] for method in ik.METHODS}

    def solve(self, skeleton, limits, start, end, n, target, method, label):
        names = ik.chain_bones(skeleton, end, n)
        reach = skeleton.lengths[[skeleton.index(b) for b in names]].sum()
        result = ik.solve(start, end, target, chain_length=n, method=method, limits=limits)
        error = float(np.linalg.norm(_tail(start, end) - target) / reach)
        violation = max(limits[name].violation(start.rotation(name)) for name in names)
        self.count += 1
        self.worst = max(self.worst, error)
        self.iterations[method].append(result.iterations)
        if error > 1e-6 or violation >= 1e-7 or result.iterations > ik.DEFAULT_ITERATIONS[method]:
            self.misses += 1
            print(f"miss: {label}, {method}: error {error:.3g} of the chain, limit {violation:.2g}, "
                  f"{result.iterations} iterations", flush=True)  # fmt: skip

    def report(self, seconds):
        print(f"{self.count} solves, {self.misses} misses, worst error {self.worst:.3g} of the chain, {seconds:.0f} s")
        for method, counts in self.iterations.items():
            if counts:
                print(f"  {method}: iterations median {np.median(counts):g}, max {max(counts)}")


def sweep_property(skeleton, limits, seeds, first, tally):
    """Solve the property test's targets of seeds ``first`` to ``first + seeds - 1`` (36 solves each)."""
    for seed in range(first, first + seeds):
        for limb in LIMBS:
            for method in ik.METHODS:
                for from_bind_pose in (True, False):
                    end, n = TWO_BONE_CHAINS.get(limb[0], limb) if method == "two_bone" else limb
                    rng = np.random.default_rng(seed)
                    posed, start = skeleton.copy(), skeleton.copy()
                    for name in ik.chain_bones(skeleton, end, n):
                        posed.set_rotation(name, random_allowed(rng, limits[name]))
                        if not from_bind_pose:
                            start.set_rotation(name, random_allowed(rng, limits[name]))
                    label = f"seed {seed}, {end} ({n} bones), from the {'bind' if from_bind_pose else 'other'} pose"
                    tally.solve(skeleton, limits, start, end, n, _tail(posed, end), method, label)


def sweep_corner(skeleton, limits, count, seed, tally):
    """Solve ``count`` arms drawn at the near-singular corner, seeded by ``seed``."""
    rng = np.random.default_rng(seed)
    for i in range(count):
        side = rng.choice(["_l", "_r"])
        shoulder, elbow, hand = (limits[b + side] for b in ("upper_arm", "forearm", "hand"))
        posed, start = skeleton.copy(), skeleton.copy()
        twist = rng.choice([shoulder.twist_low, shoulder.twist_high])
        posed.set_rotation("upper_arm" + side, _cone(shoulder, shoulder.angle, rng.uniform(0, 2 * math.pi), twist))
        bend = quat.from_axis_angle(elbow.axis, rng.uniform(0.0, math.radians(1.0)))
        posed.set_rotation("forearm" + side, quat.multiply(elbow.rest, bend))
        swing = rng.choice([hand.angle, rng.uniform(0.0, hand.angle)])
        wrist = rng.choice([hand.twist_low, hand.twist_high, rng.uniform(hand.twist_low, hand.twist_high)])
        posed.set_rotation("hand" + side, _cone(hand, swing, rng.uniform(0, 2 * math.pi), wrist))
        from_bind_pose = rng.random() < 0.5
        if not from_bind_pose:
            for name in ("upper_arm" + side, "forearm" + side, "hand" + side):
                start.set_rotation(name, random_allowed(rng, limits[name]))
        method = str(rng.choice(["ccd", "fabrik"]))
        label = f"corner {i} (seed {seed}), hand{side}, from the {'bind' if from_bind_pose else 'other'} pose"
        tally.solve(skeleton, limits, start, "hand" + side, 3, _tail(posed, "hand" + side), method, label)


def main(argv=None) -> None:
    """Run the sweep the command line names and print its misses and tally."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("kind", choices=["property", "corner"])
    parser.add_argument("count", type=int, help="seeds (property) or arms (corner)")
    parser.add_argument("start", type=int, nargs="?", default=0, help="first seed (property) or the seed (corner)")
    args = parser.parse_args(argv)
    _, skeleton = skinlab.models.humanoid(2000)
    limits = skinlab.models.humanoid_limits(skeleton)
    tally, began = _Tally(), time.perf_counter()
    if args.kind == "property":
        sweep_property(skeleton, limits, args.count, args.start, tally)
    else:
        sweep_corner(skeleton, limits, args.count, args.start, tally)
    tally.report(time.perf_counter() - began)


if __name__ == "__main__":
    main()
