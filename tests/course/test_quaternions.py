"""skinlab.course.quaternions (notebook 02): the intuition figures (half angle, double cover,
slerp on S³, gimbal lock), drift, the exercises."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from skinlab import quaternion as quat
from skinlab.core.testing import random_unit_quaternions
from skinlab.course import quaternions, registry
from skinlab.course.quaternions._drift import gram_schmidt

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


# ------------------------------------------- references against independent package code
def _random_unit_quaternions(rng, n):
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_quaternion_references_match_the_quaternion_module():
    rng = np.random.default_rng(102)
    p, q = _random_unit_quaternions(rng, 10), _random_unit_quaternions(rng, 10)
    for a, b, v in zip(p, q, rng.normal(size=(10, 3))):
        assert np.allclose(registry._reference("quaternion_product")(a, b), quat.multiply(a, b))
        assert np.allclose(registry._reference("rotate_vector")(v, b), quat.to_matrix(b) @ v)


# ---------------------------------------------------------------------------- drift
@pytest.fixture(scope="module")
def drift():
    return quaternions.rotation_drift(n_steps=2000, n_trials=8, seed=0)


def test_renormalized_quaternion_stays_at_float32_precision(drift):
    assert np.max(drift.norm_error["quaternion + normalize"]) < 2e-7
    assert np.max(drift.length_error["quaternion + normalize"]) < 3e-7


def test_unnormalized_representations_drift(drift):
    matrix = drift.orthogonality_error["matrix"]
    assert matrix[-1] > 1e-6 and matrix[-1] > 20 * matrix[0]
    raw = drift.norm_error["quaternion"]
    assert raw[-1] > 2e-7 and raw[-1] > 5 * drift.norm_error["quaternion + normalize"][-1]
    assert drift.length_error["matrix"][-1] > 5e-7


def test_gram_schmidt_also_fixes_the_matrix(drift):
    assert np.max(drift.orthogonality_error["matrix + Gram-Schmidt"]) < 5e-7
    assert np.max(drift.length_error["matrix + Gram-Schmidt"]) < 2e-7


def test_renormalizing_does_not_fix_the_direction_error(drift):
    for method in quaternions.DRIFT_METHODS:
        error = drift.direction_error[method]
        assert error[-1] > 10 * error[0]


def test_drift_result_shapes_and_final(drift):
    n = drift.steps.shape
    assert drift.steps[0] == 1 and drift.steps[-1] == 2000 and np.all(np.diff(drift.steps) > 0)
    for table in (drift.length_error, drift.direction_error):
        assert set(table) == set(quaternions.DRIFT_METHODS)
        assert all(v.shape == n for v in table.values())
    final = drift.final()
    assert final["quaternion"]["norm_error"] == drift.norm_error["quaternion"][-1]
    assert "orthogonality_error" in final["matrix"]


def test_float64_drift_is_negligible():
    result = quaternions.rotation_drift(n_steps=200, n_trials=4, dtype=np.float64)
    assert max(v["length_error"] for v in result.final().values()) < 1e-13


def test_drift_is_deterministic():
    a = quaternions.rotation_drift(n_steps=50, n_trials=2, seed=3)
    b = quaternions.rotation_drift(n_steps=50, n_trials=2, seed=3)
    assert np.array_equal(a.norm_error["quaternion"], b.norm_error["quaternion"])


@pytest.mark.parametrize(
    ("arguments", "error"),
    [
        ({"n_steps": 0}, ValueError),
        ({"n_steps": 1.5}, TypeError),
        ({"dtype": np.int32}, ValueError),
        ({"step_angle": math.nan}, ValueError),
    ],
)
def test_drift_rejects_bad_arguments(arguments, error):
    with pytest.raises(error):
        quaternions.rotation_drift(**arguments)


def test_drift_figure_takes_a_result_or_arguments(drift):
    assert len(quaternions.quaternion_drift(drift).axes) == 4
    with pytest.raises(TypeError, match="either a result"):
        quaternions.quaternion_drift(drift, n_steps=10)
    with pytest.raises(TypeError, match="DriftResult"):
        quaternions.quaternion_drift({"steps": []})


def test_renormalization_cost_report():
    report = quaternions.renormalization_cost(n_rotations=2000, repeats=2)
    assert report.floats == {"quaternion": 4, "matrix": 9}
    assert report.flops["quaternion"] < report.flops["matrix"]
    assert all(s > 0 for s in report.seconds.values())
    text = str(report)
    assert "floats/bone" in text and "quaternion" in text and "Gram-Schmidt" in text


def test_the_british_spelling_of_renormalization_cost_still_works_for_one_release():
    with pytest.warns(DeprecationWarning, match="use renormalization_cost"):
        report = quaternions.renormalisation_cost(n_rotations=200, repeats=1, seed=3)
    assert report.floats == quaternions.renormalization_cost(n_rotations=200, repeats=1, seed=3).floats
    assert report.n_rotations == 200


def test_the_old_spelling_of_the_normalized_quaternion_method_still_reads_for_one_release(drift):
    for errors in (drift.norm_error, drift.length_error, drift.direction_error):
        with pytest.warns(DeprecationWarning, match="quaternion \\+ normalize"):
            old = errors["quaternion + normalise"]
        assert old is errors["quaternion + normalize"]
    with pytest.raises(KeyError):
        drift.norm_error["matrix"]


def test_gram_schmidt_returns_a_rotation():
    rng = np.random.default_rng(0)
    noisy = quat.to_matrix(quat.normalize(rng.normal(size=(50, 4)))) + 1e-3 * rng.normal(size=(50, 3, 3))
    fixed = gram_schmidt(noisy)
    assert np.allclose(np.swapaxes(fixed, -1, -2) @ fixed, np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(fixed), 1.0)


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
