"""Pose-space correctives: the sculpt is reproduced at its pose, the blend interpolates (against scipy's RBF),
and the elbow keeps more of its volume between the examples."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import RBFInterpolator

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core import artifacts
from skinlab.core.correctives import PoseSpaceCorrectives, sculpted_corrective

AXIS = (0.0, 0.0, 1.0)


@pytest.fixture(scope="module")
def tube():
    mesh, skeleton = models.tube()
    return skinlab.bind(mesh, skeleton), skeleton


def bent(skeleton, degrees):
    posed = skeleton.copy()
    posed.set_rotation("bone1", quat.multiply(skeleton.rotations[1], quat.from_axis_angle(AXIS, np.radians(degrees))))
    return posed.forward_kinematics()


def dqs_sculpt(binding, pose):
    """The sculptor's target at an example pose: the dual quaternion result (no flattened elbow)."""
    return sculpted_corrective(binding, pose, skinlab.skin(binding, pose, method="dqs")[0])


def test_the_sculpted_corrective_skins_to_the_target_at_its_pose(tube):
    binding, skeleton = tube
    pose = bent(skeleton, 100)
    target = skinlab.skin(binding, pose, method="dqs")[0]
    corrective = sculpted_corrective(binding, pose, target)
    corrected = skinlab.Mesh(binding.mesh.positions + corrective, binding.mesh.triangles)
    rebound = skinlab.core.binding.Binding(
        corrected, binding.bind_pose, binding.bone_indices, binding.weights, binding.bones_per_vertex, binding.exponent
    )
    np.testing.assert_allclose(skinlab.skin(rebound, pose, normals=False), target, atol=1e-9)


def test_each_example_gets_its_own_corrective_and_the_bind_pose_none(tube):
    binding, skeleton = tube
    poses = [bent(skeleton, d) for d in (60, 120)]
    psd = PoseSpaceCorrectives(binding, ["bone1"], poses, [dqs_sculpt(binding, p) for p in poses])
    for k, pose in enumerate(poses):
        np.testing.assert_allclose(psd.weights(pose), np.eye(3)[k], atol=1e-9)
        np.testing.assert_allclose(psd.skin(pose), skinlab.skin(binding, pose, method="dqs")[0], atol=1e-8)
    np.testing.assert_allclose(psd.corrective(binding.bind_pose), 0.0, atol=1e-12)


def test_the_blend_between_examples_is_scipys_gaussian_rbf_over_the_hinge_angle(tube):
    binding, skeleton = tube
    degrees = np.array([40.0, 90.0, 130.0])
    poses = [bent(skeleton, d) for d in degrees]
    rng = np.random.default_rng(2)
    correctives = [rng.normal(size=binding.mesh.positions.shape) for _ in poses]
    psd = PoseSpaceCorrectives(binding, ["bone1"], poses, correctives, width=0.8)
    angles = np.radians(np.append(degrees, 0.0))[:, None]  # the bind pose is the fourth example
    values = np.stack([c.ravel() for c in correctives] + [np.zeros(binding.mesh.positions.size)])
    scipy_rbf = RBFInterpolator(angles, values, kernel="gaussian", epsilon=1 / 0.8, degree=-1)
    for d in (20.0, 65.0, 110.0, 150.0):
        np.testing.assert_allclose(
            psd.corrective(bent(skeleton, d)).ravel(), scipy_rbf(np.radians([[d]]))[0], atol=1e-8
        )


def test_between_the_examples_the_elbow_keeps_more_volume_than_linear_blend_skinning(tube):
    binding, skeleton = tube
    poses = [bent(skeleton, d) for d in (50, 100, 140)]
    psd = PoseSpaceCorrectives(binding, ["bone1"], poses, [dqs_sculpt(binding, p) for p in poses])
    between = np.radians([75.0, 120.0])
    lbs = artifacts.bend_sweep(binding, skeleton, "bone1", between, method="lbs", axis=AXIS)
    corrected = artifacts.bend_sweep(binding, skeleton, "bone1", between, method=lambda b, p: psd.skin(p), axis=AXIS)
    assert np.all(corrected.volume_ratio > lbs.volume_ratio + 0.05)
    assert np.all(corrected.radius_ratio > lbs.radius_ratio + 0.05)


def test_bad_arguments_are_named(tube):
    binding, skeleton = tube
    pose = bent(skeleton, 90)
    corrective = np.zeros(binding.mesh.positions.shape)
    with pytest.raises(ValueError, match="drivers"):
        PoseSpaceCorrectives(binding, ["elbow"], [pose], [corrective])
    with pytest.raises(ValueError, match="one corrective per pose"):
        PoseSpaceCorrectives(binding, ["bone1"], [pose, pose], [corrective])
    with pytest.raises(ValueError, match="nearly"):
        PoseSpaceCorrectives(binding, ["bone1"], [pose, bent(skeleton, 90)], [corrective, corrective])
    with pytest.raises(ValueError, match="target"):
        sculpted_corrective(binding, pose, np.zeros((2, 3)))
