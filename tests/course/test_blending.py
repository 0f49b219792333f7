"""skinlab.course.blending (notebook 11): the curves and foot-skate experiments and the four exercises."""

from __future__ import annotations

import os

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest

from skinlab import quaternion as Q
from skinlab.core.motion import curves
from skinlab.core.motion.clip import Clip
from skinlab.core.motion.mixer import crossfade_weight
from skinlab.course import blending, registry

NAMES = ("squad_control", "crossfade_weights", "additive_pose", "phase_time")


@pytest.mark.parametrize("name", NAMES)
def test_the_reference_passes_and_a_stub_does_not(name, capsys):
    exercise = registry.EXERCISES[name]
    assert exercise.notebook == "11" and exercise.checker(exercise.reference) is True
    assert capsys.readouterr().out.startswith(f"✓ {name}")
    assert exercise.checker(lambda *args: None, verbose=False) is False


def test_squad_control_reference_is_the_packages_control_point():
    rng = np.random.default_rng(0)
    keys = curves.align_hemispheres(
        Q.multiply(Q.from_axis_angle(rng.normal(size=(3, 3)), [0.0, 0.5, 0.9]), Q.identity())
    )
    expected = curves.squad_controls(keys)[1]
    np.testing.assert_allclose(blending._squad_control_reference(keys[0], keys[1], -keys[2]), expected, atol=1e-12)


def test_squad_control_by_the_package_is_rejected(capsys):
    def squad_control(q_before, q, q_after):
        return curves.squad_controls(np.stack([q_before, q, q_after]))[1]

    assert blending.check_squad_control(squad_control) is False
    assert "squad_controls" in capsys.readouterr().out


def test_a_linear_crossfade_gets_the_smoothstep_hint(capsys):
    def crossfade_weights(t, start, duration, weights, to):
        u = min(max((t - start) / duration, 0.0), 1.0)
        mixed = (1 - u) * np.asarray(weights) + u * np.eye(len(weights))[to]
        return mixed / mixed.sum()

    assert blending.check_crossfade_weights(crossfade_weights) is False
    assert "smoothstep" in capsys.readouterr().out


def test_crossfade_reference_agrees_with_the_mixers_weight():
    t = np.linspace(0.0, 3.0, 31)
    got = np.array([blending._crossfade_weights_reference(x, 1.0, 1.5, np.array([1.0, 0.0]), 1)[1] for x in t])
    np.testing.assert_allclose(got, crossfade_weight(t, 1.0, 1.5), atol=1e-12)


def test_additive_pose_with_slerp_is_rejected_and_its_reference_matches_slerp(capsys):
    def additive_pose(base, clip_pose, reference, weight):
        return Q.multiply(base, Q.slerp(Q.identity(), Q.multiply(Q.conjugate(reference), clip_pose), weight))

    rng = np.random.default_rng(1)
    base, pose, reference = (Q.normalize(rng.normal(size=(4, 4))) for _ in range(3))
    expected = Q.multiply(base, Q.slerp(Q.identity(), Q.multiply(Q.conjugate(reference), pose), 0.3))
    got = blending._additive_pose_reference(base, pose, reference, 0.3)
    np.testing.assert_allclose(np.abs(np.sum(got * expected, axis=-1)), 1.0, atol=1e-12)
    assert blending.check_additive_pose(additive_pose) is False
    assert "slerp" in capsys.readouterr().out


def test_phase_time_reference_lands_where_the_clips_phase_mapping_does():
    # a loop of 2 cycles in 2.2 s against one of 1 cycle in 0.8 s, each from its footfall; the
    # Clip's own mapping (seconds into the loop at a phase) computed on a stand-in with those numbers
    a, b = (0.3, 2.2, 2), (0.1, 0.8, 1)
    loop_b = object.__new__(Clip)
    loop_b.cycles, loop_b.duration = b[2], b[1]
    for t_a in (0.3, 0.85, 1.4, 2.49, 3.7):
        phase = ((t_a - a[0]) / a[1]) % 1.0 * a[2]
        t_b = blending._phase_time_reference(t_a, a, b)
        np.testing.assert_allclose(t_b - b[0], loop_b.time_at_phase(phase), atol=1e-12)


def test_velocity_jump_curves_measure_slerp_far_above_the_c1_curves():
    data = blending.velocity_jump_curves(n_samples=61)
    assert {"thigh_l", "shin_r", "upper_arm_l"} <= set(data["moving"])
    slerp, hermite, squad = (np.median(data[f"{n}_jumps"]) for n in ("slerp", "hermite", "squad"))
    assert slerp > 0.5 and hermite < 0.01 and squad < 0.01


@pytest.mark.integration  # about 4 s: eight blends of the retargeted CMU walk and the Fox, each posed 270 times
def test_foot_skate_table_rows_and_the_humanoids_sync_with_root_motion_wins():
    rows = blending.foot_skate_table()
    assert len(rows) == 2 * len(blending.BLENDS)
    human = {r["blend"]: r["per_step"] for r in rows if r["model"].startswith("humanoid")}
    assert human["phase-synchronised, root motion"] < 0.5 * human["naive, root motion"]
    fox = {r["blend"]: r["per_step"] for r in rows if r["model"].startswith("Fox")}
    assert fox["naive, root motion"] < 0.5 * fox["naive cross-fade"]
    assert blending.skate_markdown(rows).count("\n") == len(rows) + 1
