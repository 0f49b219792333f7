"""Pose, Binding and Rig check what they are given on construction, and print in one short line."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import skinlab
from skinlab import models
from skinlab.core.skeleton import Pose


@pytest.fixture(scope="module")
def tube():
    mesh, skeleton = models.tube(n_bones=3)
    binding = skinlab.bind(mesh, skeleton)
    skeleton.set_rotation(skeleton.names[1], skinlab.quaternion.from_axis_angle([0, 0, 1], 0.7))
    return binding, skeleton, skeleton.forward_kinematics()


def _pose_fields(pose):
    return dict(
        names=pose.names, parents=pose.parents, heads=pose.heads, tails=pose.tails, orientations=pose.orientations
    )


def _nan_at(array, index):
    copy = np.array(array)
    copy[index] = np.nan
    return copy


@pytest.mark.parametrize(
    ("change", "error", "message"),
    [
        (lambda f: {"heads": _nan_at(f["heads"], (1, 0))}, ValueError, "heads: contains NaN"),
        (lambda f: {"tails": np.full_like(f["tails"], np.inf)}, ValueError, "tails: contains NaN or infinite"),
        (lambda f: {"heads": f["heads"][:1]}, ValueError, r"heads: expected shape \(3, 3\), got \(1, 3\)"),
        (lambda f: {"orientations": np.zeros((3, 4))}, ValueError, "orientations: bone 0's quaternion has norm 0"),
        (lambda f: {"orientations": 2 * f["orientations"]}, ValueError, "orientations: bone 0's quaternion has norm 2"),
        (lambda f: {"orientations": f["orientations"][:, :3]}, ValueError, "orientations: expected shape"),
        (lambda f: {"heads": [["a", "b", "c"]] * 3}, TypeError, "heads: expected an array of numbers"),
        (lambda f: {"parents": (-1, 0)}, ValueError, "parents: expected 3 parents"),
        (lambda f: {"parents": (-1, 2, 1)}, ValueError, "parents: bone 1's parent 2 is not -1 or an earlier bone"),
        (lambda f: {"parents": (-1, 0.0, 1)}, TypeError, "parents: bone 1's parent is a float"),
        (lambda f: {"names": ("a", "a", "b")}, ValueError, "names: bone names repeat"),
        (lambda f: {"names": ("a", ["b"], "c")}, TypeError, "names: bone 1's name is a list"),
    ],
)
def test_a_pose_refuses_bad_values_naming_them(tube, change, error, message):
    fields = _pose_fields(tube[2])
    fields.update(change(fields))
    with pytest.raises(error, match=message):
        Pose(**fields)


def test_a_pose_checks_its_joint_orientations_and_linear_part(tube):
    pose = tube[2]
    with pytest.raises(ValueError, match="joint_orientations: contains NaN"):
        Pose(**_pose_fields(pose), joint_orientations=_nan_at(pose.orientations, (2, 1)))
    with pytest.raises(ValueError, match="linear: contains NaN"):
        Pose(**_pose_fields(pose), linear=_nan_at(np.tile(np.eye(3), (3, 1, 1)), (0, 0, 0)))


def test_a_valid_pose_built_by_hand_skins_as_forward_kinematics(tube):
    binding, _, pose = tube
    rebuilt = Pose(**{k: np.array(v) if isinstance(v, np.ndarray) else list(v) for k, v in _pose_fields(pose).items()})
    np.testing.assert_array_equal(skinlab.skin(binding, rebuilt)[0], skinlab.skin(binding, pose)[0])


@pytest.mark.parametrize(
    ("change", "error", "message"),
    [
        (lambda b: {"bone_indices": np.full_like(b.bone_indices, 99)}, ValueError, "names bone 99, outside 0..2"),
        (lambda b: {"bone_indices": np.full_like(b.bone_indices, -5)}, ValueError, "names bone -5, outside 0..2"),
        (lambda b: {"bone_indices": b.bone_indices.astype(float)}, TypeError, "bone_indices: expected an array of int"),
        (lambda b: {"bone_indices": b.bone_indices[:-1]}, ValueError, "bone_indices: expected shape"),
        (lambda b: {"weights": b.weights[:, :1]}, ValueError, r"weights: expected shape \(\d+, 3\)"),
        (lambda b: {"weights": _nan_at(b.weights, (5, 0))}, ValueError, "weights: contains NaN"),
        (lambda b: {"weights": 2 * b.weights}, ValueError, "weights: vertex 0's weights sum to 2, not 1"),
        (lambda b: {"weights": b.weights * [[1.5, -0.5, 0.0]]}, ValueError, "weights: vertex .* is negative"),
        (lambda b: {"bones_per_vertex": 2}, ValueError, "bones_per_vertex: 2, but bone_indices has 3"),
        (lambda b: {"exponent": -1.0}, ValueError, "exponent"),
        (lambda b: {"mesh": b.bind_pose}, TypeError, "mesh"),
        (lambda b: {"bind_pose": b.mesh}, TypeError, "bind_pose"),
        (lambda b: {"method": 3}, TypeError, "method"),
    ],
)
def test_a_binding_refuses_bad_values_naming_them(tube, change, error, message):
    binding = tube[0]
    with pytest.raises(error, match=message):
        dataclasses.replace(binding, **change(binding))


def test_a_binding_accepts_weights_within_rounding_and_a_missing_exponent(tube):
    binding, _, pose = tube
    nudged = binding.weights.copy()
    nudged[:, 0] += 1e-9
    rebuilt = dataclasses.replace(binding, weights=nudged, exponent=float("nan"), bone_indices=binding.bone_indices)
    np.testing.assert_allclose(skinlab.skin(rebuilt, pose)[0], skinlab.skin(binding, pose)[0], atol=1e-8)


def test_a_rig_refuses_parts_that_do_not_fit(tube):
    binding, skeleton, _ = tube
    other_mesh, other_skeleton = models.tube(n_bones=2)
    with pytest.raises(TypeError, match="mesh"):
        skinlab.Rig(mesh=skeleton)
    with pytest.raises(TypeError, match=r"animations\['walk'\]"):
        skinlab.Rig(animations={"walk": skeleton})
    with pytest.raises(ValueError, match="binding: binds .* vertices, the mesh has"):
        skinlab.Rig(mesh=skinlab.Mesh(other_mesh.positions[:10], [[0, 1, 2]]), binding=binding)
    with pytest.raises(ValueError, match="binding: its bones .* differ from the skeleton's"):
        skinlab.Rig(binding.mesh, other_skeleton, binding)
    with pytest.raises(ValueError, match="inverse_bind_matrices: contains NaN"):
        skinlab.Rig(skeleton=skeleton, inverse_bind_matrices=np.full((3, 4, 4), np.nan))
    with pytest.raises(ValueError, match=r"inverse_bind_matrices: expected shape \(3, 4, 4\)"):
        skinlab.Rig(skeleton=skeleton, inverse_bind_matrices=np.tile(np.eye(4), (2, 1, 1)))
    assert skinlab.Rig(binding.mesh, skeleton, binding, joint_nodes=[4, 5, 6]).joint_nodes == (4, 5, 6)


def test_reprs_are_one_short_line_with_the_counts():
    rig = skinlab.sample("fox")
    reprs = {
        "rig": repr(rig),
        "binding": repr(rig.binding),
        "pose": repr(rig.binding.bind_pose),
        "mesh": repr(rig.mesh),
        "skeleton": repr(rig.skeleton),
    }
    for text in reprs.values():
        assert "\n" not in text and len(text) < 120 and "array" not in text
    assert reprs["binding"].startswith("Binding(1728 vertices, 24 bones, 4 per vertex")
    assert reprs["pose"].startswith("Pose(24 bones: _rootJoint, b_Root_00")
    assert reprs["rig"] == (
        "Rig(mesh of 1728 vertices, skeleton of 24 bones, binding (distance), animations 'Survey', 'Walk', 'Run')"
    )
    assert repr(skinlab.Rig()) == "Rig(empty)"


def test_an_unchecked_binding_keeps_the_arrays_it_is_given_read_only(tube):
    """validate=False: the caller's very arrays, made read-only, skinning as the checked binding does."""
    binding, _, pose = tube
    indices, weights = binding.bone_indices.copy(), binding.weights.copy()
    fields = (binding.mesh, binding.bind_pose, indices, weights, binding.bones_per_vertex, binding.exponent)
    unchecked = skinlab.Binding(*fields, binding.method, validate=False)
    assert unchecked.bone_indices is indices and unchecked.weights is weights
    assert not indices.flags.writeable and not weights.flags.writeable
    np.testing.assert_array_equal(skinlab.skin(unchecked, pose)[0], skinlab.skin(binding, pose)[0])


@pytest.mark.parametrize("name", ["Fox.gltf", "Fox.glb", "RiggedSimple.gltf", "SimpleSkin.gltf"])
def test_the_gltf_reader_keeps_the_promises_of_its_unchecked_binding(name):
    """load_gltf builds its Binding and bind pose unchecked: the checked constructors accept the same arrays."""
    binding = skinlab.load_gltf(Path(skinlab.__file__).parent / "models" / "data" / name).binding
    pose = binding.bind_pose
    checked = Pose(**_pose_fields(pose), joint_orientations=pose.joint_orientations, linear=pose.linear)
    for field in ("heads", "tails", "orientations", "joint_orientations"):
        np.testing.assert_array_equal(getattr(checked, field), getattr(pose, field))
    checked = dataclasses.replace(binding, bone_indices=np.array(binding.bone_indices), weights=binding.weights + 0.0)
    assert checked.bone_indices.dtype == binding.bone_indices.dtype == np.int32
    np.testing.assert_array_equal(checked.weights, binding.weights)
