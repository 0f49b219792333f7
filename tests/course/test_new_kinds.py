"""The second edition's exercise kinds: predictions, a derivation step, a branching tree, a DQS blend."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skinlab.core import dual_quaternion as dq
from skinlab.core import quaternion as quat
from skinlab.core.testing import random_skeleton, random_unit_quaternions
from skinlab.course import artifacts, bone_chains, quaternions, registry
from skinlab.course._checking import KINDS

PREDICTIONS = [name for name, e in registry.EXERCISES.items() if e.kind == "predict"]

WRONG_PREDICTIONS = {
    "product_angle": (30.0, "adds their angles"),
    "winning_bone": ("hand", "distance to the bone's segment"),
    "slerp_midpoint": (150.0, "long way round"),
    "larger_frame_ms": (100.3, "add the fixed cost"),
}
"""A common wrong prediction of each prediction exercise, and a piece of the hint it gets."""

RIGHT_IN_OTHER_WORDS = {
    "product_angle": -90.0,
    "winning_bone": " Arm",
    "slerp_midpoint": 330.0,
    "larger_frame_ms": 112.2,
}
"""Each prediction's answer written another correct way (another turn, other case, rounded)."""


def test_every_notebook_from_01_to_08_has_an_exercise_of_a_new_kind():
    new = {e.notebook for e in registry.EXERCISES.values() if e.kind != "function"}
    assert new >= {f"{n:02d}" for n in range(1, 9)}
    assert {e.kind for e in registry.EXERCISES.values()} == set(KINDS)


def test_every_prediction_has_a_wrong_answer_here():
    assert set(PREDICTIONS) == set(WRONG_PREDICTIONS) == set(RIGHT_IN_OTHER_WORDS)


@pytest.mark.parametrize("name", PREDICTIONS)
def test_the_right_prediction_passes(name, capsys):
    exercise = registry.EXERCISES[name]
    assert exercise.checker(exercise.reference()) is True
    assert capsys.readouterr().out.startswith(f"✓ {name}: your prediction")


@pytest.mark.parametrize("name", PREDICTIONS)
def test_a_right_prediction_written_another_way_passes(name, capsys):
    assert registry.EXERCISES[name].checker(RIGHT_IN_OTHER_WORDS[name]) is True
    assert capsys.readouterr().out.startswith(f"✓ {name}")


@pytest.mark.parametrize("name", PREDICTIONS)
def test_a_wrong_prediction_fails_with_a_hint_and_keeps_the_answer_hidden(name, capsys):
    wrong, hint = WRONG_PREDICTIONS[name]
    exercise = registry.EXERCISES[name]
    assert exercise.checker(wrong) is False
    out = capsys.readouterr().out
    assert out.startswith(f"✗ {name}: your prediction") and hint in out
    assert str(exercise.reference()) not in out


@pytest.mark.parametrize("name", PREDICTIONS)
def test_an_unmade_prediction_is_not_attempted(name, capsys):
    assert registry.EXERCISES[name].checker(...) is False
    assert capsys.readouterr().out.startswith(f"○ {name}: not attempted yet")


@pytest.mark.parametrize("name", PREDICTIONS)
def test_a_function_is_not_a_prediction(name):
    with pytest.raises(TypeError, match=f"check_{name}: expected your "):
        registry.EXERCISES[name].checker(lambda: registry.EXERCISES[name].reference())


def test_a_bone_that_is_not_there_is_a_value_error():
    with pytest.raises(ValueError, match="pick one of"):
        registry.EXERCISES["winning_bone"].checker("leg")


# ---------------------------------------------------------------- derivation (02)
def test_rotation_angle_is_the_angle_the_sandwich_turns_a_perpendicular_vector_by():
    for q in random_unit_quaternions(np.random.default_rng(3), 20):
        axis, _ = quat.to_axis_angle(q)
        v = np.cross(axis, [0.3, -0.5, 0.8])
        turned = quat.rotate(v, q)
        expected = math.acos(np.clip(v @ turned / (v @ v), -1, 1))
        assert quaternions._rotation_angle_reference(q) == pytest.approx(expected, abs=1e-7)
        assert quaternions._rotation_angle_reference(-q) == pytest.approx(expected, abs=1e-7)


def test_an_honest_arccos_derivation_passes(capsys):
    def rotation_angle(q):
        return 2 * np.arccos(min(abs(q[0]), 1.0))

    assert quaternions.check_rotation_angle(rotation_angle) is True


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [
        (lambda q: math.atan2(np.linalg.norm(q[1:]), abs(q[0])), "twice it"),
        (lambda q: 2 * math.acos(np.clip(q[0], -1, 1)), "use |s|"),
    ],
    ids=["half angle", "sign of s"],
)
def test_rotation_angle_mistakes_get_hints(wrong, hint, capsys):
    assert quaternions.check_rotation_angle(wrong) is False
    out = capsys.readouterr().out
    assert "✗ rotation_angle" in out and hint in out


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


# ---------------------------------------------------------------- DQS (07)
def test_dqs_blend_reference_agrees_with_the_package_blend():
    rng = np.random.default_rng(5)
    motions = dq.dual_quaternion_from_rotation_translation(random_unit_quaternions(rng, 2), rng.normal(size=(2, 3)))
    for w in (0.0, 0.3, 0.5, 1.0):
        point = rng.normal(size=3)
        blended = dq.blend_dual_quaternions(motions, np.array([[0, 1]]), np.array([[1 - w, w]]))
        expected = dq.dual_quaternion_apply(blended, point[None])[0]
        assert np.allclose(artifacts._dqs_blend_reference(motions[0], motions[1], w, point), expected)
        assert np.allclose(artifacts._dqs_blend_reference(motions[0], -motions[1], w, point), expected)


def test_the_candy_wrapper_case_keeps_its_radius():
    still = artifacts._rigid(0.0, (0, 1, 0), (0, 0, 0))
    twisted = artifacts._rigid(math.pi, (0, 1, 0), (0, 0, 0))
    moved = artifacts._dqs_blend_reference(still, twisted, 0.5, np.array([1.0, 0.0, 0.0]))
    assert np.linalg.norm(moved) == pytest.approx(1.0)


def _blend_without_flip(a, b, w, p):
    blend = (1 - w) * a + w * b
    real, dual = blend[:4] / np.linalg.norm(blend[:4]), blend[4:] / np.linalg.norm(blend[:4])
    return quat.rotate(p, real) + 2 * quat.multiply(dual, quat.conjugate(real))[1:]


def _linear_blend(a, b, w, p):
    return (1 - w) * _blend_without_flip(a, a, 0.0, p) + w * _blend_without_flip(b, b, 0.0, p)


@pytest.mark.parametrize(
    ("wrong", "hint"),
    [(_blend_without_flip, "negate dq_b first"), (_linear_blend, "that is linear blend skinning")],
    ids=["no hemisphere check", "LBS"],
)
def test_dqs_blend_mistakes_get_hints(wrong, hint, capsys):
    assert artifacts.check_dqs_blend(wrong) is False
    out = capsys.readouterr().out
    assert "✗ dqs_blend" in out and hint in out


def test_dqs_blend_through_the_package_is_rejected(capsys):
    def by_package(a, b, w, p):
        blended = dq.blend_dual_quaternions(np.stack([a, b]), np.array([[0, 1]]), np.array([[1 - w, w]]))
        return dq.dual_quaternion_apply(blended, p[None])[0]

    assert artifacts.check_dqs_blend(by_package) is False
    assert "blend_dual_quaternions" in capsys.readouterr().out
