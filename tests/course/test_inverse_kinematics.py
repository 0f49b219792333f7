"""Notebook 09's figures and exercises."""

import math

import matplotlib
import numpy as np
import pytest

from skinlab.core import ik
from skinlab.core.ik.chain import read_chain
from skinlab.core.ik.turns import turn
from skinlab.core.posing import planar_chain
from skinlab.course import inverse_kinematics as course
from skinlab.course import registry

matplotlib.use("Agg")


def honest_ccd_step(joints, target, k, turn=1.0):
    a, b = joints[-1] - joints[k], target - joints[k]
    angle = turn * math.atan2(a[0] * b[1] - a[1] * b[0], a @ b)
    c, s = math.cos(angle), math.sin(angle)
    out = joints.copy()
    rel = joints[k + 1 :] - joints[k]
    out[k + 1 :] = joints[k] + np.stack([c * rel[:, 0] - s * rel[:, 1], s * rel[:, 0] + c * rel[:, 1]], axis=1)
    return out


def honest_knee_angle(thigh, shin, distance):
    return math.pi - math.acos((thigh**2 + shin**2 - distance**2) / (2 * thigh * shin))


def shortcut_knee_angle(thigh, shin, distance):
    from skinlab import Skeleton

    sk = Skeleton()
    sk.add_bone("a", length=thigh)
    sk.add_bone("b", parent="a", length=shin)
    ik.solve(sk, "b", (distance, 0.0, 0.0), method="two_bone")
    return 0.0


def test_honest_solutions_pass_and_shortcuts_and_mistakes_fail():
    assert course.check_ccd_step(honest_ccd_step, verbose=False)
    assert course.check_knee_angle(honest_knee_angle, verbose=False)
    assert not course.check_knee_angle(shortcut_knee_angle, verbose=False)
    assert not course.check_knee_angle(lambda a, b, d: math.acos((a * a + b * b - d * d) / (2 * a * b)), verbose=False)
    assert not course.check_ccd_step(lambda j, t, k: honest_ccd_step(j, t, k, turn=-1.0), verbose=False)


def test_the_ccd_step_is_the_first_step_of_the_package_solver():
    """One planar CCD step turns the end bone's joint as skinlab's 3-D CCD does on its first joint."""
    skeleton = planar_chain((0.2, 0.4, -0.3), (1.0, 0.8, 0.6))
    pose = skeleton.forward_kinematics()
    joints = np.vstack([pose.heads[:, :2], pose.tails[-1:, :2]])
    target = np.array([-1.0, 1.5])
    stepped = honest_ccd_step(joints, target, 2)
    chain = read_chain(skeleton, skeleton.names, {})
    turn(chain, 2, np.subtract(chain.points[-1], chain.points[2]), np.subtract((-1.0, 1.5, 0.0), chain.points[2]))
    np.testing.assert_allclose(np.array(chain.points)[:, :2], stepped, atol=1e-12)


def test_the_knee_figure_shows_the_knee_in_front_only_with_limits():
    fig = course.ik_knee_limits()
    left, right = fig.axes
    knee_left = left.lines[0].get_xydata()[1]
    knee_right = right.lines[0].get_xydata()[1]
    assert knee_left[0] < 0.0 < knee_right[0]


@pytest.mark.parametrize("method", ["ccd", "fabrik"])
def test_the_step_figures_frames_come_closer_to_the_target(method):
    target = np.array([-1.6, 1.4, 0.0])
    poses = course._solve_frames(method, (0.2, 0.3, 0.3, 0.2), (1.0, 0.8, 0.7, 0.5), target, 5)
    errors = [np.linalg.norm(p.tails[-1] - target) for p in poses]
    assert all(later < earlier for earlier, later in zip(errors, errors[1:]))


def test_the_ik_figures_and_exercises_are_in_the_registry():
    names = ("ik_two_bone", "ik_ccd_steps", "ik_fabrik_steps", "ik_knee_limits")
    assert all(registry.FIGURES[name].function is getattr(course, name) for name in names)
    assert [registry.EXERCISES[name].notebook for name in ("knee_angle", "ccd_step")] == ["09", "09"]
