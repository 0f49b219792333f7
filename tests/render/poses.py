"""Seeded poses that the render tests share (a module, not conftest.py: the tests call it as a function)."""

from __future__ import annotations

import numpy as np

import skinlab
from skinlab import quaternion as quat


def random_pose(skeleton: skinlab.Skeleton, rng: np.random.Generator, spread: float = 0.8) -> skinlab.Pose:
    """``skeleton`` with every bone turned by up to ``spread`` radians about a random axis, and moved: its Pose."""
    posed = skeleton.copy()
    axes = rng.normal(size=(skeleton.n_bones, 3))
    bends = quat.from_axis_angle(axes, rng.uniform(-spread, spread, skeleton.n_bones))
    posed.set_rotations(quat.multiply(posed.rotations, bends))
    return posed.forward_kinematics(root_position=rng.normal(scale=0.2, size=3))
