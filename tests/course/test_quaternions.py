"""Notebook 02's intuition figures (half angle, double cover, slerp on S³, gimbal lock) and 03's storage arithmetic."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from skinlab import quaternion as quat
from skinlab.course import bone_chains, quaternions, registry

NEW_FIGURES = ("sandwich_half_angle", "double_cover", "slerp_stereographic", "gimbal_lock")


@pytest.mark.parametrize("name", NEW_FIGURES)
def test_new_figures_are_registered_and_draw(name):
    figure = registry.FIGURES[name].function()
    assert isinstance(figure, Figure)
    assert figure.axes


def test_each_half_of_the_sandwich_turns_by_half_the_angle():
    for degrees in (30, 90, 150):
        steps = quaternions.sandwich_steps(math.radians(degrees), axis=(0.2, 1.0, -0.4), v=(1.0, 0.3, 0.0))
        assert math.isclose(steps["left_angle"], math.radians(degrees) / 2, abs_tol=1e-12)
        assert math.isclose(steps["sandwich_angle"], math.radians(degrees), abs_tol=1e-12)
        assert abs(steps["left"][0]) < 1e-12  # q (0, v) is still a pure quaternion when v ⊥ n
    with pytest.raises(ValueError, match="v"):
        quaternions.sandwich_steps(1.0, axis=(0, 1, 0), v=(0, 2, 0))


def test_belt_ends_stay_put_while_the_720_belt_untwists():
    for untwist in (0.0, 0.3, 0.7, 1.0):
        belt = quaternions.belt_rotations(4 * math.pi, untwist)
        np.testing.assert_allclose(np.linalg.norm(belt, axis=1), 1.0, atol=1e-12)
        np.testing.assert_allclose(belt[0], quat.identity(), atol=1e-12)
        np.testing.assert_allclose(belt[-1], quat.identity(), atol=1e-12)
    flat = quaternions.belt_rotations(4 * math.pi, 1.0)
    np.testing.assert_allclose(flat, np.tile(quat.identity(), (len(flat), 1)), atol=1e-12)


def test_the_360_belt_ends_at_minus_one_and_keeps_its_twist():
    for untwist in (0.0, 0.5, 1.0):
        belt = quaternions.belt_rotations(2 * math.pi, untwist)
        np.testing.assert_allclose(belt[-1], -quat.identity(), atol=1e-12)
        assert belt[:, 0].min() < -0.99  # the path still passes through -1: never flat
    with pytest.raises(ValueError, match="turn"):
        quaternions.belt_rotations(3.0, 0.5)
    with pytest.raises(ValueError, match="untwist"):
        quaternions.belt_rotations(2 * math.pi, 1.5)


def test_belt_trick_frames_are_rgba_images_of_one_size():
    frames = quaternions.belt_trick_frames(4, width=3.0, height=2.0, dpi=40)
    assert len(frames) == 4
    assert {f.shape for f in frames} == {(80, 120, 4)}
    assert frames[0].dtype == np.uint8
    assert not np.array_equal(frames[0], frames[-1])


def test_stereographic_projection_maps_rotations_as_documented():
    q = quat.from_axis_angle((1.0, 2.0, 0.5), 1.1)
    p, minus = quaternions.stereographic(q), quaternions.stereographic(-q)
    np.testing.assert_allclose(minus, -p / (p @ p), atol=1e-12)
    np.testing.assert_allclose(quaternions.stereographic(quat.identity()), 0.0)
    half_turn = quaternions.stereographic(quat.from_axis_angle((0.0, 0.0, 1.0), math.pi))
    assert math.isclose(np.linalg.norm(half_turn), 1.0)


def test_gimbal_axes_coincide_only_at_pitch_90():
    yaw_axis, _, roll_axis = quaternions.gimbal_axes(0.4, math.pi / 2, 0.2)
    assert math.isclose(abs(yaw_axis @ roll_axis), 1.0)
    yaw_axis, _, roll_axis = quaternions.gimbal_axes(0.4, math.radians(60), 0.2)
    assert abs(yaw_axis @ roll_axis) < 0.9
    locked = quaternions.gimbal_view(euler=(0.4, math.pi / 2, 0.2))
    assert "gimbal lock" in locked.axes[0].get_title()
    assert "gimbal lock" not in quaternions.gimbal_view(euler=(0.4, 0.3, 0.2)).axes[0].get_title()


def test_storage_rates_of_the_course_humanoid():
    rates = bone_chains.storage_rates(12000, 43, fps=25.0, key_rate=5.0)
    assert math.isclose(rates.whole_mesh, 12000 * 6 * 4 * 25)  # 7.2 MB/s
    assert math.isclose(rates.vertex_keys, 12000 * 3 * 4 * 5)
    assert math.isclose(rates.bone_keys, (43 * 4 + 3) * 4 * 5)
    assert "MB/s" in str(rates)
    with pytest.raises(ValueError, match="fps"):
        bone_chains.storage_rates(10, 2, fps=0.0)


def test_animation_bandwidth_checker_accepts_the_formula_and_explains_mistakes(capsys):
    def honest(n_vertices, n_bones, fps):
        return n_vertices * 3 * 4 * fps, (4 * n_bones + 3) * 4 * fps

    def matrix_bones(n_vertices, n_bones, fps):
        return n_vertices * 3 * 4 * fps, (9 * n_bones + 3) * 4 * fps

    assert bone_chains.check_animation_bandwidth(honest)
    assert not bone_chains.check_animation_bandwidth(matrix_bones)
    assert "quaternion: 4 floats" in capsys.readouterr().out
