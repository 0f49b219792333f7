"""skinlab.course.gallery, the thesis figures: poses, aim_bones, the cached humanoid binding.

Every registered figure is drawn and checked for blankness by tests/cli/test_cli.py (the figures
command); these tests check the data behind them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core.posing import aim_bones
from skinlab.course import gallery, registry
from skinlab.course._rendered import humanoid_binding
from strategies import sheared_fox

THESIS_NUMBERS = {
    "lbs_vs_dqs": 11,
    "humanoid_bound": 13,
    "humanoid_posing": 14,
    "pose_walk": 15,
    "pose_wave": 16,
    "pose_cheer": 17,
    "pose_squat": 18,
    "pose_reach": 19,
    "pose_kick": 20,
    "pose_side_bend": 21,
    "helix_animation": 22,
}


def test_the_course_figures_are_registered_with_their_thesis_numbers():
    for name, number in THESIS_NUMBERS.items():
        assert registry.FIGURES[name].thesis_figure == number
    for name in (
        "artifact_sweeps_tube",
        "artifact_sweeps_arm",
        "blend_collapse",
        "helper_joint",
        "interpolation_angle",
        "speed",
    ):
        assert name in registry.FIGURES
    assert registry.FIGURES["pose_kick"].function.__name__ == "pose_kick"


@pytest.fixture(scope="module")
def humanoid_skeleton():
    return models.humanoid(600)[1]


def test_aim_bones_points_bones_and_keeps_the_input(humanoid_skeleton):
    before = humanoid_skeleton.rotations
    target = np.array([0.0, 1.0, 1.0]) / math.sqrt(2.0)
    posed = aim_bones(humanoid_skeleton, {"upper_arm_l": target * 3}, {"chest": ([0, 1, 0], 30.0)})
    pose = posed.forward_kinematics()
    i = pose.index("upper_arm_l")
    direction = (pose.tails[i] - pose.heads[i]) / pose.lengths[i]
    assert np.allclose(direction, target, atol=1e-9)
    assert np.array_equal(humanoid_skeleton.rotations, before)
    with pytest.raises(ValueError, match="nose"):
        aim_bones(humanoid_skeleton, {"nose": (0, 1, 0)})
    with pytest.raises(TypeError, match="skeleton: expected Skeleton"):
        aim_bones("humanoid", {"upper_arm_l": target})


def test_aim_bones_refuses_an_affine_skeleton(tmp_path):
    # a sheared bone's drawn direction is its affine world matrix applied, not its orientation's
    sheared = skinlab.load_gltf(sheared_fox(tmp_path)).skeleton
    with pytest.raises(ValueError, match="skeleton: has linear maps .*; aim_bones points bones by their rigid"):
        aim_bones(sheared, {"b_Head_05": (0, 1, 0)})


def test_every_pose_moves_the_humanoid(humanoid_skeleton):
    rest = humanoid_skeleton.forward_kinematics().tails
    for name in gallery.HUMANOID_POSES:
        posed = gallery.humanoid_pose(humanoid_skeleton, name)
        assert posed.names == humanoid_skeleton.names
        moved = np.abs(posed.forward_kinematics().tails - rest).max()
        if moved <= 0.1:
            pytest.fail(f"pose {name!r} moves no joint by more than {moved:.3f}")
    with pytest.raises(ValueError, match="poses are"):
        gallery.humanoid_pose(humanoid_skeleton, "moonwalk")


def test_the_squat_keeps_the_feet_near_the_ground(humanoid_skeleton):
    pose = gallery.humanoid_pose(humanoid_skeleton, "squat").forward_kinematics()
    feet = [pose.index(name) for name in ("foot_l", "foot_r")]
    assert np.all(np.abs(pose.heads[feet, 1] - humanoid_skeleton.forward_kinematics().heads[feet, 1]) < 0.15)


def test_humanoid_binding_is_cached_and_hands_out_fresh_skeletons():
    first, skeleton = humanoid_binding(600)
    again, other = humanoid_binding(600)
    assert first is again and skeleton is not other
    skeleton.set_rotation("hips", quat.from_axis_angle([1, 0, 0], 1.0))
    assert not np.allclose(humanoid_binding(600)[1].rotations, skeleton.rotations)
    assert isinstance(first, skinlab.Binding)
