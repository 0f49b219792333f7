"""skinlab.course.bone_chains (notebook 03): planar and 3D chains, the storage arithmetic, the exercises' references."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skinlab import quaternion as quat
from skinlab.core.posing import planar_chain
from skinlab.core.testing import random_skeleton
from skinlab.course import bone_chains, registry


def test_chain_and_tail_references_match_forward_kinematics():
    rng = np.random.default_rng(104)
    angles, lengths = rng.uniform(-2, 2, 5), rng.uniform(0.3, 1.5, 5)
    pose = planar_chain(angles, lengths).forward_kinematics()
    joints = np.concatenate([pose.heads[:1], pose.tails])[:, :2]
    assert np.allclose(registry._reference("chain_points_2d")(angles, lengths), joints)
    for n_bones in (1, 3, 6):
        skeleton = random_skeleton(rng, n_bones)
        tails = skeleton.forward_kinematics().tails
        for index, name in enumerate(skeleton.names):
            assert np.allclose(registry._reference("tail_position")(skeleton, name), tails[index])


# --------------------------------------------------------------------------- chains
def test_planar_chain_matches_the_complex_number_formula():
    angles = np.array([0.3, -0.5, 1.1, 0.2])
    lengths = np.array([1.0, 0.5, 2.0, 0.7])
    pose = planar_chain(angles, lengths).forward_kinematics()
    expected = registry._reference("chain_points_2d")(angles, lengths)
    assert np.allclose(pose.tails[:, :2], expected[1:])
    assert np.allclose(pose.heads[0], 0.0) and np.allclose(pose.tails[:, 2], 0.0)
    assert pose.names == ("root", "k0", "k1", "k2")


def test_changing_alpha_keeps_the_other_relative_angles():
    before = planar_chain([0.2, 0.3, -0.4, 0.5])
    after = planar_chain([0.2, 1.0, -0.4, 0.5])
    for name in ("root", "k1", "k2"):
        assert np.allclose(before.rotation(name), after.rotation(name))
    moved = after.forward_kinematics()
    assert np.allclose(moved.tails[0], before.forward_kinematics().tails[0])
    segment_angles = np.diff(np.unwrap(np.arctan2(*(moved.tails - moved.heads)[:, 1::-1].T)))
    assert np.allclose(segment_angles[1:], [-0.4, 0.5])


@pytest.mark.parametrize(
    ("arguments", "error"),
    [
        (([],), ValueError),
        (([0.1, 0.2], [1.0]), ValueError),
        (([0.1], None, ["a", "b"]), ValueError),
        (([math.inf],), ValueError),
    ],
)
def test_planar_chain_rejects_bad_input(arguments, error):
    with pytest.raises(error):
        planar_chain(*arguments)


# ---------------------------------------------------------------- tree (03)
def test_tree_tails_reference_agrees_with_forward_kinematics_on_branching_trees():
    rng = np.random.default_rng(9)
    for skeleton in [bone_chains.branching_skeleton()] + [random_skeleton(rng, n_bones=10) for _ in range(5)]:
        assert np.allclose(bone_chains._tree_tails_reference(skeleton), skeleton.forward_kinematics().tails)
    assert len(bone_chains.branching_skeleton().children("spine")) == 3


def test_treating_the_tree_as_a_chain_gets_a_hint(capsys):
    def chain_tails(skeleton):
        orientation, tail, tails = quat.identity(), skeleton.root_position, []
        for rotation, length in zip(skeleton.rotations, skeleton.lengths):
            orientation = quat.multiply(orientation, rotation)
            tail = tail + quat.rotate([0.0, 1.0, 0.0], orientation) * length
            tails.append(tail)
        return np.array(tails)

    assert bone_chains.check_tree_tails(chain_tails) is False
    assert "not from bone k - 1" in capsys.readouterr().out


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
