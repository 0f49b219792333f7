"""Figures of notebooks 06-08 and the thesis gallery: poses, experiments and the figures they draw.

Every registered figure is drawn and checked for blankness by tests/cli/test_cli.py (the figures
command); these tests check the data behind them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core.posing import aim_bones
from skinlab.course import artifacts, gallery, keyframes, registry, speed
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


def test_interpolation_curves():
    curves = keyframes.interpolation_curves(160.0, n_samples=101)
    slerp, nlerp, linear = curves["slerp"], curves["nlerp"], curves["linear"]
    assert slerp[-1] == pytest.approx(160.0) and nlerp[-1] == pytest.approx(160.0)
    assert linear[-1] == pytest.approx(200.0)
    assert np.allclose(slerp, 160.0 * curves["time"], atol=1e-6)
    assert np.ptp(np.diff(nlerp)) > 0.1


def test_helper_joint_sweep():
    lbs = artifacts.helper_joint_sweep([0.0, 180.0])
    assert lbs.single[0] == pytest.approx(1.0) and lbs.split[0] == pytest.approx(1.0)
    assert lbs.single[1] < 0.1
    assert lbs.split[1] > 0.6
    dqs = artifacts.helper_joint_sweep([180.0], method="dqs")
    assert dqs.single[0] > 0.95
    assert np.allclose(lbs.degrees, [0.0, 180.0])
    with pytest.raises(ValueError):
        artifacts.helper_joint_sweep([90.0], method="cubic")


def test_sweep_data_and_plot():
    results = artifacts.sweep_data("tube", twist_degrees=[0, 90, 180], bend_degrees=[0, 90])
    assert set(results) == {(k, m) for k in ("twist", "bend") for m in ("lbs", "dqs")}
    assert results["twist", "lbs"].radius_ratio[-1] < 0.05
    assert results["twist", "dqs"].radius_ratio[-1] > 0.9
    assert results["twist", "lbs"].radius_ratio[1] == pytest.approx(math.cos(math.pi / 4), abs=0.02)
    fig = artifacts.plot_sweeps(results)
    assert isinstance(fig, Figure) and len(fig.axes) == 6
    with pytest.raises(ValueError):
        artifacts.sweep_data("leg")


def test_speed_plot_of_given_rows_does_not_measure():
    timings = {m: speed.Timing(np.array([0.002, 0.003])) for m in speed.SPEED_METHODS}
    rows = [speed.SpeedRow(n, 2 * n, timings, (64, 48), None) for n in (600, 1200)]
    fig = speed.speed_plot(rows)
    lines = fig.axes[0].get_lines()
    labels = [line.get_label() for line in lines]
    assert any("thesis: frame" in label for label in labels)
    assert any("(64 x 48)" in label for label in labels)
    assert len([label for label in labels if label.startswith("here:")]) == len(speed.SPEED_METHODS)


def test_humanoid_binding_is_cached_and_hands_out_fresh_skeletons():
    first, skeleton = humanoid_binding(600)
    again, other = humanoid_binding(600)
    assert first is again and skeleton is not other
    skeleton.set_rotation("hips", quat.from_axis_angle([1, 0, 0], 1.0))
    assert not np.allclose(humanoid_binding(600)[1].rotations, skeleton.rotations)
    assert isinstance(first, skinlab.Binding)
