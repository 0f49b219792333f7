import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings

import skinlab
from skinlab import dqs, models
from skinlab import quaternion as Q
from skinlab.core.skeleton import Pose
from strategies import (
    random_mesh_around,
    random_pose,
    random_skeleton,
    random_unit_quaternions,
    unit_quaternions,
    vectors,
)

Y = [0.0, 1.0, 0.0]


@pytest.fixture(scope="module")
def scene():
    rng = np.random.default_rng(21)
    skeleton = random_skeleton(rng, 8)
    return skeleton, random_mesh_around(rng, skeleton, 500)


@pytest.fixture(scope="module")
def tube():
    mesh, skeleton = models.tube()
    return mesh, skeleton, skinlab.bind(mesh, skeleton)


def joint_ring_radius(binding, positions, height=1.0):
    """Distances from the Y axis of the tube's vertex ring at the joint (y = 1 at rest)."""
    ring = np.abs(binding.mesh.positions[:, 1] - height) < 1e-9
    assert np.count_nonzero(ring) == 24
    return np.linalg.norm(positions[ring][:, [0, 2]], axis=1)


def twisted(skeleton, angle, bone="bone1"):
    posed = skeleton.copy()
    posed.set_rotation(bone, Q.multiply(skeleton.rotation(bone), Q.from_axis_angle(Y, angle)))
    return posed.forward_kinematics()


# ------------------------------------------------------------------- dual quaternions
@settings(max_examples=60, deadline=None)
@given(q=unit_quaternions, t=vectors, p=vectors)
def test_dual_quaternion_rotates_then_translates(q, t, p):
    dq = dqs.dual_quaternion_from_rotation_translation(q, t)
    assert dq.shape == (8,)
    np.testing.assert_allclose(dqs.dual_quaternion_apply(dq, p), Q.rotate(p, q) + t, atol=1e-9)
    rotation, translation = dqs.dual_quaternion_to_rotation_translation(dq)
    np.testing.assert_allclose(rotation, q, atol=1e-12)
    np.testing.assert_allclose(translation, t, atol=1e-9)
    np.testing.assert_allclose(dqs.dual_quaternion_apply(-dq, p), Q.rotate(p, q) + t, atol=1e-9)
    np.testing.assert_allclose(dqs.dual_quaternion_apply(3.0 * dq, p), Q.rotate(p, q) + t, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(q1=unit_quaternions, t1=vectors, q2=unit_quaternions, t2=vectors, p=vectors)
def test_dual_quaternion_product_composes(q1, t1, q2, t2, p):
    a = dqs.dual_quaternion_from_rotation_translation(q1, t1)
    b = dqs.dual_quaternion_from_rotation_translation(q2, t2)
    both = dqs.dual_quaternion_multiply(a, b)
    np.testing.assert_allclose(
        dqs.dual_quaternion_apply(both, p), dqs.dual_quaternion_apply(a, dqs.dual_quaternion_apply(b, p)), atol=1e-8
    )


def test_helpers_broadcast_and_check_input():
    rng = np.random.default_rng(2)
    q = random_unit_quaternions(rng, 5)
    dq = dqs.dual_quaternion_from_rotation_translation(q, [1.0, 2.0, 3.0])
    assert dq.shape == (5, 8)
    points = rng.normal(size=(4, 5, 3))
    np.testing.assert_allclose(dqs.dual_quaternion_apply(dq, points), Q.rotate(points, q) + [1.0, 2.0, 3.0], atol=1e-12)
    with pytest.raises(ValueError, match="dq: real part is zero"):
        dqs.dual_quaternion_normalize(np.zeros(8))
    with pytest.raises(ValueError, match="rotation: zero quaternion"):
        dqs.dual_quaternion_from_rotation_translation(np.zeros(4), np.zeros(3))
    with pytest.raises(ValueError, match=r"translation: expected shape \(\.\.\., 3\)"):
        dqs.dual_quaternion_from_rotation_translation(Q.identity(), np.zeros(2))
    with pytest.raises(ValueError, match=r"dq: expected shape \(\.\.\., 8\)"):
        dqs.dual_quaternion_apply(np.ones(7), np.zeros(3))


def test_blend_uses_the_hemisphere_of_the_first_influence():
    q = Q.from_axis_angle([1.0, 2.0, 0.5], 2.5)
    bone = dqs.dual_quaternion_from_rotation_translation(q, [0.3, -1.0, 2.0])
    bones = np.stack([bone, -bone])  # the same motion twice, with opposite signs
    blended = dqs.blend_dual_quaternions(bones, [[0, 1], [1, 0]], [[0.5, 0.5], [0.7, 0.3]])
    np.testing.assert_allclose(blended[0], bone, atol=1e-12)
    np.testing.assert_allclose(blended[1], -bone, atol=1e-12)
    with pytest.raises(ValueError, match="bone_indices: shape"):
        dqs.blend_dual_quaternions(bones, [[0, 1]], [[1.0]])
    with pytest.raises(ValueError, match="bone_indices: values must be bone indices 0..1"):
        dqs.blend_dual_quaternions(bones, [[0, 2]], [[0.5, 0.5]])
    with pytest.raises(TypeError, match="bone_indices: expected integers"):
        dqs.blend_dual_quaternions(bones, [[0.0, 1.0]], [[0.5, 0.5]])


# --------------------------------------------------------------------------- skinning
def test_bind_pose_reproduces_the_mesh(scene):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton)
    positions, normals = skinlab.skin_dqs(binding, skeleton.forward_kinematics())
    np.testing.assert_allclose(positions, mesh.positions, atol=1e-12)
    np.testing.assert_allclose(normals, mesh.normals, atol=1e-12)


def test_single_bone_vertices_match_linear_blend_skinning(scene):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=1)
    rng = np.random.default_rng(4)
    for _ in range(5):
        _, pose = random_pose(rng, skeleton)
        positions, normals = skinlab.skin_dqs(binding, pose)
        lbs_positions, lbs_normals = skinlab.skin(binding, pose)
        np.testing.assert_allclose(positions, lbs_positions, atol=1e-12)
        np.testing.assert_allclose(normals, lbs_normals, atol=1e-12)


def test_bone_motion_maps_the_bind_head_to_the_posed_head(scene):
    skeleton, _ = scene
    _, pose = random_pose(np.random.default_rng(8), skeleton)
    bones = dqs.bone_dual_quaternions(skeleton.forward_kinematics(), pose)
    bind_pose = skeleton.forward_kinematics()
    np.testing.assert_allclose(dqs.dual_quaternion_apply(bones, bind_pose.heads), pose.heads, atol=1e-12)
    np.testing.assert_allclose(dqs.dual_quaternion_apply(bones, bind_pose.tails), pose.tails, atol=1e-12)


def test_rigid_motion_of_the_skeleton_moves_the_mesh_rigidly(scene):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton)
    rng = np.random.default_rng(6)
    posed, pose = random_pose(rng, skeleton)
    before, before_normals = skinlab.skin_dqs(binding, pose)
    extra = random_unit_quaternions(rng, 1)[0]
    shift = rng.normal(size=3)
    moved = posed.copy()
    root = moved.names[0]
    moved.set_rotation(root, Q.multiply(extra, moved.rotation(root)))
    moved.root_position = posed.root_position + shift
    after, after_normals = skinlab.skin_dqs(binding, moved.forward_kinematics())
    expected = Q.rotate(before - posed.root_position, extra) + posed.root_position + shift
    np.testing.assert_allclose(after, expected, atol=1e-9)
    np.testing.assert_allclose(after_normals, Q.rotate(before_normals, extra), atol=1e-9)
    first, second = rng.integers(0, mesh.n_vertices, size=(2, 2000))
    np.testing.assert_allclose(
        np.linalg.norm(after[first] - after[second], axis=1),
        np.linalg.norm(before[first] - before[second], axis=1),
        atol=1e-9,
    )


def test_antipodal_quaternions_give_the_same_result(scene):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton)
    rng = np.random.default_rng(10)
    _, pose = random_pose(rng, skeleton)
    flip = np.where(rng.random(pose.n_bones) < 0.5, -1.0, 1.0)[:, None]
    flipped = Pose(pose.names, pose.parents, pose.heads, pose.tails, pose.orientations * flip)
    np.testing.assert_allclose(skinlab.skin_dqs(binding, flipped)[0], skinlab.skin_dqs(binding, pose)[0], atol=1e-12)
    bind_pose = binding.bind_pose
    flipped_bind = dataclasses.replace(
        binding,
        bind_pose=Pose(bind_pose.names, bind_pose.parents, bind_pose.heads, bind_pose.tails, -bind_pose.orientations),
    )
    np.testing.assert_allclose(
        skinlab.skin_dqs(flipped_bind, pose)[0], skinlab.skin_dqs(binding, flipped)[0], atol=1e-12
    )


def test_a_half_turn_twist_does_not_collapse_the_tube(tube):
    mesh, skeleton, binding = tube
    pose = twisted(skeleton, np.pi)
    rest = joint_ring_radius(binding, mesh.positions)
    dqs_radius = joint_ring_radius(binding, skinlab.skin_dqs(binding, pose)[0])
    lbs_radius = joint_ring_radius(binding, skinlab.skin(binding, pose)[0])
    assert dqs_radius.min() > 0.9 * rest.min()
    assert lbs_radius.max() < 0.2 * rest.min()


@pytest.mark.parametrize("angle", np.radians([30.0, 90.0, 150.0, 179.0]))
def test_twist_keeps_every_vertex_at_its_distance_from_the_axis(tube, angle):
    mesh, skeleton, binding = tube
    positions, normals = skinlab.skin_dqs(binding, twisted(skeleton, angle))
    np.testing.assert_allclose(
        np.linalg.norm(positions[:, [0, 2]], axis=1), np.linalg.norm(mesh.positions[:, [0, 2]], axis=1), atol=1e-12
    )
    np.testing.assert_allclose(positions[:, 1], mesh.positions[:, 1], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)


def test_skin_dqs_checks_its_arguments(scene, tube):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton)
    with pytest.raises(TypeError, match="binding: expected Binding, got Mesh"):
        skinlab.skin_dqs(mesh, skeleton.forward_kinematics())
    with pytest.raises(TypeError, match=r"pose: expected Pose \(from Skeleton.forward_kinematics\(\)\), got Skeleton"):
        skinlab.skin_dqs(binding, skeleton)
    with pytest.raises(ValueError, match="pose: its bones"):
        skinlab.skin_dqs(binding, tube[1].forward_kinematics())
