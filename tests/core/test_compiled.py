"""The compiled blend (numba) against numpy's sparse product, and the switch between them."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab.core import _compiled
from skinlab.core.testing import random_skeleton, random_unit_quaternions

pytest.importorskip("numba")


def _random_pose(skeleton: skinlab.Skeleton, seed: int) -> skinlab.Pose:
    posed = skeleton.copy()
    posed.set_rotations(random_unit_quaternions(np.random.default_rng(seed), skeleton.n_bones))
    return posed.forward_kinematics()


@pytest.fixture(scope="module")
def humanoid_binding():
    mesh, skeleton = models.humanoid(3000)
    return skinlab.bind(mesh, skeleton, bones_per_vertex=4), skeleton


def _skinned(monkeypatch, compiled: bool, *args, **kwargs):
    monkeypatch.setenv(_compiled.ENVIRONMENT, "1" if compiled else "0")
    return skinlab.skin(*args, **kwargs)


@pytest.mark.parametrize("method", ["lbs", "palette"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_compiled_equals_numpys_sparse_product(monkeypatch, humanoid_binding, method, seed):
    binding, skeleton = humanoid_binding
    pose = _random_pose(skeleton, seed)
    positions, normals = _skinned(monkeypatch, True, binding, pose, method)
    numpy_positions, numpy_normals = _skinned(monkeypatch, False, binding, pose, method)
    np.testing.assert_allclose(positions, numpy_positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(normals, numpy_normals, rtol=0, atol=1e-12)
    alone = _skinned(monkeypatch, True, binding, pose, method, normals=False)
    np.testing.assert_array_equal(alone, positions)


def test_compiled_equals_the_per_vertex_formula(monkeypatch, humanoid_binding):
    binding, skeleton = humanoid_binding
    pose = _random_pose(skeleton, 7)
    positions, normals = _skinned(monkeypatch, True, binding, pose)
    expected_positions, expected_normals = skinlab.skin_reference(binding, pose)
    np.testing.assert_allclose(positions, expected_positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(normals, expected_normals, rtol=0, atol=1e-9)


def _chain_binding(seed: int):
    """A two-bone chain bound to 200 random points with random normals."""
    rng = np.random.default_rng(seed)
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("a", length=1.0)
    skeleton.add_bone("b", parent="a", length=1.0)
    mesh = skinlab.Mesh(rng.uniform(-0.5, 2.5, (200, 3)), np.zeros((0, 3), int), normals=rng.normal(size=(200, 3)))
    return skinlab.bind(mesh, skeleton, bones_per_vertex=2)


def _with_linear(pose: skinlab.Pose, linear) -> skinlab.Pose:
    """``pose`` with every joint's linear part ``linear (3, 3)``: any matrix, reflections and singular ones too."""
    stretch = np.broadcast_to(np.asarray(linear, float), (pose.n_bones, 3, 3))
    return skinlab.Pose(pose.names, pose.parents, pose.heads, pose.tails, pose.orientations, linear=stretch)


@pytest.mark.parametrize(
    "linear",
    [np.diag([1.0, -1.0, 1.0]), np.diag([1.0, 0.0, 1.0]), [[2.0, 0.3, 0.0], [0.0, 0.5, 0.1], [0.2, 0.0, -1.0]]],
    ids=["reflection", "singular", "sheared reflection"],
)
def test_inverse_transpose_normals_match_numpy_for_reflections_and_singular_maps(monkeypatch, linear):
    binding = _chain_binding(3)
    pose = _with_linear(binding.bind_pose, linear)
    positions, normals = _skinned(monkeypatch, True, binding, pose)
    numpy_positions, numpy_normals = _skinned(monkeypatch, False, binding, pose)
    np.testing.assert_allclose(positions, numpy_positions, rtol=0, atol=1e-12)
    np.testing.assert_allclose(normals, numpy_normals, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)


def test_a_normal_moved_to_zero_becomes_the_fallback_as_in_numpy(monkeypatch):
    binding = _chain_binding(4)
    pose = _with_linear(binding.bind_pose, np.zeros((3, 3)))
    _, normals = _skinned(monkeypatch, True, binding, pose)
    _, numpy_normals = _skinned(monkeypatch, False, binding, pose)
    np.testing.assert_array_equal(normals, np.tile([0.0, 1.0, 0.0], (binding.n_vertices, 1)))
    np.testing.assert_array_equal(normals, numpy_normals)


def test_the_environment_switches_the_kernel_off(monkeypatch):
    monkeypatch.setenv(_compiled.ENVIRONMENT, "0")
    assert _compiled.blend_kernel() is None
    monkeypatch.setenv(_compiled.ENVIRONMENT, "1")
    assert callable(_compiled.blend_kernel())


def test_threads_skinning_at_once_get_each_their_own_pose(humanoid_binding):
    binding, skeleton = humanoid_binding
    poses = [_random_pose(skeleton, seed) for seed in range(4)]
    expected = [skinlab.skin(binding, pose, normals=False) for pose in poses]
    results: dict = {}

    def run(i: int) -> None:
        results[i] = [skinlab.skin(binding, poses[i], normals=False) for _ in range(20)]

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for i, runs in results.items():
        for positions in runs:
            np.testing.assert_array_equal(positions, expected[i])


def test_set_rotations_gives_the_numbers_normalize_gives(monkeypatch):
    rng = np.random.default_rng(11)
    skeleton = models.humanoid(500)[1]
    rotations = rng.normal(size=(skeleton.n_bones, 4)) * rng.uniform(1e-3, 1e3, (skeleton.n_bones, 1))
    skeleton.set_rotations(rotations)
    np.testing.assert_array_equal(skeleton.rotations, skinlab.quaternion.normalize(rotations))
    monkeypatch.setenv(_compiled.ENVIRONMENT, "0")
    other = skeleton.copy()
    other.set_rotations(rotations)
    np.testing.assert_array_equal(other.rotations, skeleton.rotations)


@pytest.mark.parametrize(
    ("row", "error"),
    [([0.0, 0.0, 0.0, 0.0], "zero quaternion"), ([np.nan, 0.0, 0.0, 1.0], "NaN"), ([np.inf, 0, 0, 1], "NaN")],
)
def test_set_rotations_refuses_what_normalize_refuses(row, error):
    skeleton = models.humanoid(500)[1]
    rotations = np.tile([1.0, 0.0, 0.0, 0.0], (skeleton.n_bones, 1))
    rotations[5] = row
    with pytest.raises(ValueError, match=error):
        skeleton.set_rotations(rotations)


def test_set_rotations_scales_huge_and_tiny_quaternions_as_normalize_does():
    skeleton = models.humanoid(500)[1]
    rotations = np.tile([1.0, 2.0, 0.0, 0.0], (skeleton.n_bones, 1))
    rotations[3] *= 1e200
    rotations[4] *= 1e-200
    skeleton.set_rotations(rotations)
    np.testing.assert_allclose(skeleton.rotations, np.tile([1.0, 2.0, 0.0, 0.0], (skeleton.n_bones, 1)) / 5**0.5)


def _with_offsets_and_frames(seed: int) -> skinlab.Skeleton:
    """A random tree where every third bone has an offset and every other a frame rotation."""
    rng = np.random.default_rng(seed)
    plain = random_skeleton(rng, 30)
    skeleton = skinlab.Skeleton(rng.normal(size=3))
    frames = random_unit_quaternions(rng, plain.n_bones)
    for i, name in enumerate(plain.names):
        parent = plain.parent(name)
        skeleton.add_bone(
            name,
            parent=parent,
            length=plain.length(name),
            rotation=plain.rotation(name),
            offset=rng.normal(size=3) if parent is not None and i % 3 == 0 else None,
            frame_rotation=frames[i] if i % 2 else None,
        )
    return skeleton


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_compiled_forward_kinematics_equals_numpys_doubling(monkeypatch, seed):
    skeleton = _with_offsets_and_frames(seed)
    pose = skeleton.forward_kinematics()
    monkeypatch.setenv(_compiled.ENVIRONMENT, "0")
    expected = skeleton.copy().forward_kinematics()
    for field in ("heads", "tails", "orientations", "joint_orientations"):
        np.testing.assert_allclose(getattr(pose, field), getattr(expected, field), rtol=0, atol=1e-12)
    assert pose.linear is None and expected.linear is None
    assert pose.names == expected.names and pose.parents == expected.parents


def test_compiled_forward_kinematics_of_the_humanoid_and_a_moved_root(monkeypatch):
    skeleton = models.humanoid(500)[1]
    skeleton.set_rotations(random_unit_quaternions(np.random.default_rng(5), skeleton.n_bones))
    pose = skeleton.forward_kinematics(root_position=[0.5, -1.0, 2.0])
    monkeypatch.setenv(_compiled.ENVIRONMENT, "0")
    expected = skeleton.forward_kinematics(root_position=[0.5, -1.0, 2.0])
    np.testing.assert_allclose(pose.heads, expected.heads, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pose.tails, expected.tails, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pose.orientations, expected.orientations, rtol=0, atol=1e-12)
    assert pose.joint_orientations is pose.orientations
