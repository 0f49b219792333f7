"""skinlab.course.artifacts (notebook 07): the sweeps, the helper joint, the exercises' checkers.

(tests/core/test_artifacts.py covers skinlab.core.artifacts; pytest needs distinct file names.)
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure
from twins import negated, twin

from skinlab import quaternion as quat
from skinlab.core import dual_quaternion as dq
from skinlab.core.testing import random_unit_quaternions
from skinlab.course import artifacts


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


_SPLIT_TWIN = twin(artifacts._split_twist_reference)


@pytest.mark.parametrize("rows", [slice(None), slice(0, 1)], ids=["all", "first"])
def test_split_twist_accepts_the_negated_quaternions(rows, capsys):
    assert artifacts.check_split_twist.exercise.check(negated(_SPLIT_TWIN, rows)) is True
    assert capsys.readouterr().out.startswith("✓ split_twist")


def test_split_twist_still_rejects_a_different_rotation(capsys):
    assert artifacts.check_split_twist.exercise.check(lambda a, n: _SPLIT_TWIN(-a, n)) is False
    assert "differs from the reference" in capsys.readouterr().out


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


def test_lbs_twist_point_reference():
    p = artifacts._lbs_twist_point_reference(np.array([1.0, 0.0, 0.0]), math.pi, 0.5)
    assert np.allclose(p, 0.0)
