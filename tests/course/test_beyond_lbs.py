"""Notebook 12's chapter: its checkers tell right from wrong, and its measures say what the notebook claims."""

from __future__ import annotations

import numpy as np
import pytest

from skinlab.course import beyond_lbs as chapter
from skinlab.course import registry


@pytest.mark.parametrize("name", ["rbf_weights", "smooth_step", "skinned_normal"])
def test_each_checker_passes_its_reference_and_names_the_common_mistake(name, capsys):
    exercise = registry.EXERCISES[name]
    assert exercise.checker(exercise.reference, verbose=False) is True
    wrong = {
        "rbf_weights": lambda x, width, angle: np.exp(-(((angle - np.asarray(x)) / width) ** 2)),
        "smooth_step": lambda p, n, step: np.array([np.mean(np.asarray(p)[list(near)], axis=0) for near in n]),
        "skinned_normal": lambda a, n: (np.asarray(a) @ n) / np.linalg.norm(np.asarray(a) @ n),
    }[name]
    assert exercise.checker(wrong) is False
    hint = {"rbf_weights": "solve Phi", "smooth_step": "step of the way", "skinned_normal": "inverse transpose"}[name]
    assert hint in capsys.readouterr().out


def test_the_rbf_weights_are_one_at_their_example_and_zero_at_the_others():
    examples = np.radians([0.0, 50.0, 100.0])
    for k, angle in enumerate(examples):
        np.testing.assert_allclose(chapter._rbf_weights_reference(examples, 0.8, angle), np.eye(3)[k], atol=1e-12)


def test_the_tube_table_ranks_the_deformers_as_the_notebook_says():
    table = chapter.measure_deformers()
    twist = {name: sweeps["twist"] for name, sweeps in table.items()}
    assert twist["lbs"].radius_ratio[0] < 0.05 < twist["delta_mush"].radius_ratio[0] < twist["dqs"].radius_ratio[0]
    bend = {name: sweeps["bend"] for name, sweeps in table.items()}
    assert np.all(bend["correctives"].radius_ratio > bend["lbs"].radius_ratio + 0.05)


@pytest.mark.integration  # binds a 6,000-vertex humanoid and sweeps two joints: about 3 s
def test_correctives_keep_the_humanoids_elbow_and_knee_between_the_examples():
    table = chapter.measure_humanoid_correctives()
    for joint in ("elbow", "knee"):
        lbs, corrected = table[joint]["lbs"], table[joint]["correctives"]
        assert np.all(corrected.radius_ratio > lbs.radius_ratio + 0.05)
        assert np.all(np.abs(corrected.volume_ratio - 1) < np.abs(lbs.volume_ratio - 1))
