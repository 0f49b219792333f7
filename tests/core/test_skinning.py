import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import skinlab
from skinlab import quaternion as Q
from skinlab.core.skinning import METHODS, SkinningMethod, skin_dqs, skin_dqs_reference, skin_palette_reference
from strategies import random_mesh_around, random_pose, random_skeleton, random_unit_quaternions


def matrix_skinning(binding, pose):
    """Independent check: 4x4 homogeneous matrices, bone-from-rest composed with pose-from-bone."""

    def homogeneous(q, t):
        m = np.zeros((len(q), 4, 4))
        m[:, :3, :3] = Q.to_matrix(q)
        m[:, :3, 3] = t
        m[:, 3, 3] = 1.0
        return m

    rest = homogeneous(binding.bind_pose.orientations, binding.bind_pose.heads)
    posed = homogeneous(pose.orientations, pose.heads)
    skinning = posed @ np.linalg.inv(rest)
    p = np.concatenate([binding.mesh.positions, np.ones((binding.n_vertices, 1))], axis=1)
    out = np.zeros((binding.n_vertices, 3))
    normals = np.zeros((binding.n_vertices, 3))
    for i in range(binding.bones_per_vertex):
        m = skinning[binding.bone_indices[:, i]]
        w = binding.weights[:, i, None]
        out += w * np.einsum("nij,nj->ni", m, p)[:, :3]
        normals += w * np.einsum("nij,nj->ni", m[:, :3, :3], binding.mesh.normals)
    return out, normals / np.linalg.norm(normals, axis=1, keepdims=True)


@pytest.fixture(scope="module")
def scene():
    rng = np.random.default_rng(13)
    skeleton = random_skeleton(rng, 10)
    return skeleton, random_mesh_around(rng, skeleton, 800)


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_bind_pose_reproduces_the_mesh(scene, k):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=k)
    for method in (skinlab.skin, skinlab.skin_reference):
        positions, normals = method(binding, skeleton.forward_kinematics())
        np.testing.assert_allclose(positions, mesh.positions, atol=1e-9)
        np.testing.assert_allclose(normals, mesh.normals, atol=1e-9)


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_fast_skin_equals_reference_and_matrix_form(scene, k):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=k, exponent=1.0)
    rng = np.random.default_rng(14 + k)
    for _ in range(3):
        _, pose = random_pose(rng, skeleton)
        fast = skinlab.skin(binding, pose)
        reference = skinlab.skin_reference(binding, pose)
        matrices = matrix_skinning(binding, pose)
        for a, b, c in zip(fast, reference, matrices):
            np.testing.assert_allclose(a, b, atol=1e-10)
            np.testing.assert_allclose(a, c, atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(fast[1], axis=1), 1.0)


@settings(deadline=None, max_examples=20)
@given(st.integers(0, 2**32 - 1))
def test_rigid_motion_of_the_skeleton_moves_the_mesh_rigidly(seed):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, 6)
    mesh = random_mesh_around(rng, skeleton, 150)
    binding = skinlab.bind(mesh, skeleton)
    extra = random_unit_quaternions(rng, 1)[0]
    moved = skeleton.copy()
    moved.set_rotation("bone0", Q.multiply(extra, skeleton.rotation("bone0")))
    shift = rng.normal(size=3)
    positions, normals = skinlab.skin(binding, moved.forward_kinematics(skeleton.root_position + shift))
    root = skeleton.root_position
    np.testing.assert_allclose(positions, Q.rotate(mesh.positions - root, extra) + root + shift, atol=1e-9)
    np.testing.assert_allclose(normals, Q.rotate(mesh.normals, extra), atol=1e-9)


def test_pose_of_another_skeleton_is_rejected(scene):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton)
    other = skeleton.copy()
    other.remove_bone("bone9")
    with pytest.raises(ValueError, match="pose: its bones .* differ from the bound skeleton"):
        skinlab.skin(binding, other.forward_kinematics())
    with pytest.raises(TypeError, match=r"pose: expected Pose \(from Skeleton.forward_kinematics\(\)\), got Skeleton"):
        skinlab.skin(binding, skeleton)
    with pytest.raises(TypeError, match="binding: expected Binding, got Mesh"):
        skinlab.skin_reference(mesh, skeleton.forward_kinematics())
    with pytest.raises(ValueError, match="method: expected one of 'lbs', 'dqs', 'palette', got 'magic'"):
        skinlab.skin(binding, skeleton.forward_kinematics(), method="magic")
    with pytest.raises(TypeError, match="method: expected one of 'lbs', 'dqs', 'palette', got NoneType"):
        skinlab.skin(binding, skeleton.forward_kinematics(), method=None)


def test_dqs_method_dispatches_to_dual_quaternion_skinning(scene):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton)
    _, pose = random_pose(np.random.default_rng(21), skeleton)
    for a, b in zip(skinlab.skin(binding, pose, method="dqs"), skinlab.skin_dqs(binding, pose)):
        np.testing.assert_array_equal(a, b)
    other = skeleton.copy()
    other.remove_bone("bone9")
    with pytest.raises(ValueError, match="differ from the bound skeleton"):
        skinlab.skin(binding, other.forward_kinematics(), method="dqs")


def dqs_by_hand(binding, pose, vertex):
    """Independent check of one vertex: rigid bone motions as 4x4 matrices turned into dual
    quaternions with Q.multiply, blended with the hemisphere check, applied as r p r* + t."""
    rest = binding.bind_pose
    total = np.zeros(8)
    first = None
    for bone, weight in zip(binding.bone_indices[vertex], binding.weights[vertex]):
        r = Q.multiply(pose.orientations[bone], Q.conjugate(rest.orientations[bone]))
        t = pose.heads[bone] - Q.to_matrix(r) @ rest.heads[bone]
        dq = np.concatenate([r, 0.5 * Q.multiply(np.concatenate([[0.0], t]), r)])
        first = dq[:4] if first is None else first
        total += weight * (1.0 if dq[:4] @ first >= 0 else -1.0) * dq
    real, dual = total[:4] / np.linalg.norm(total[:4]), total[4:] / np.linalg.norm(total[:4])
    translation = 2.0 * Q.multiply(dual, Q.conjugate(real))[1:]
    position = Q.to_matrix(real) @ binding.mesh.positions[vertex] + translation
    return position, Q.to_matrix(real) @ binding.mesh.normals[vertex]


@settings(deadline=None, max_examples=25)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(2, 4), exponent=st.sampled_from([0.5, 1.0, 2.0, 4.0]))
def test_fast_dqs_equals_the_composed_reference(seed, k, exponent):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, int(rng.integers(k, 10)))
    binding = skinlab.bind(random_mesh_around(rng, skeleton, 120), skeleton, bones_per_vertex=k, exponent=exponent)
    assert binding.bones_per_vertex == k and np.mean(binding.weights[:, 1] > 0.01) > 0.3
    _, pose = random_pose(rng, skeleton)
    fast, reference = skin_dqs(binding, pose), skin_dqs_reference(binding, pose)
    np.testing.assert_allclose(fast[0], reference[0], atol=1e-10)
    np.testing.assert_allclose(fast[1], reference[1], atol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(fast[1], axis=1), 1.0)
    for vertex in rng.choice(binding.n_vertices, 5, replace=False):
        position, normal = dqs_by_hand(binding, pose, vertex)
        np.testing.assert_allclose(reference[0][vertex], position, atol=1e-9)
        np.testing.assert_allclose(reference[1][vertex], normal, atol=1e-9)


@pytest.mark.parametrize("k", [1, 2, 4])
def test_matrix_palette_equals_the_thesis_local_copies(scene, k):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=k)
    rng = np.random.default_rng(40 + k)
    for _ in range(3):
        _, pose = random_pose(rng, skeleton)
        palette = skinlab.skin(binding, pose, method="palette")
        reference = skinlab.skin_reference(binding, pose)
        np.testing.assert_allclose(palette[0], reference[0], rtol=0, atol=1e-12)
        # normals: the inverse transpose of the blend, which is the blend itself for one rigid bone
        if k == 1:
            np.testing.assert_allclose(palette[1], reference[1], rtol=0, atol=1e-12)
        else:
            by_hand = skin_palette_reference(binding, pose)
            np.testing.assert_allclose(palette[1], by_hand[1], rtol=0, atol=1e-10)


def test_inverse_bind_matrices_turn_the_rest_vertex_into_the_local_copies(scene):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton)
    inverse_bind = np.linalg.inv(binding.bind_pose.joint_matrices())
    rest = np.concatenate([mesh.positions, np.ones((mesh.n_vertices, 1))], axis=1)
    for i in range(binding.bones_per_vertex):
        local = np.einsum("nij,nj->ni", inverse_bind[binding.bone_indices[:, i]], rest)[:, :3]
        np.testing.assert_allclose(local, binding.local_positions[:, i], atol=1e-12)


def test_the_palette_of_the_bind_pose_is_the_identity(scene):
    skeleton, _ = scene
    pose = skeleton.forward_kinematics()
    np.testing.assert_allclose(
        skinlab.core.skinning.bone_palette(pose, pose), np.tile(np.eye(4), (10, 1, 1)), atol=1e-12
    )


# ------------------------------------------------------------------ poses with a linear part
def _sheared_scene():
    """A bound chain whose middle bone carries an uneven scale (its child shears as it turns)."""
    rng = np.random.default_rng(31)
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("a", length=1.0)
    skeleton.add_bone("b", "a", 1.0, Q.normalize(rng.normal(size=4)), (0.0, 1.0, 0.0), linear=np.diag([1.6, 0.7, 1.2]))
    skeleton.add_bone(
        "c", "b", 0.8, Q.normalize(rng.normal(size=4)), (0.1, 1.0, 0.0), pre_linear=np.diag([0.8, 1.3, 1.0])
    )
    mesh = random_mesh_around(rng, skeleton, 300)
    return skeleton, skinlab.bind(mesh, skeleton, bones_per_vertex=3, exponent=1.0), rng


def _world_by_hand(skeleton):
    world = []
    for name, parent in zip(skeleton.names, skeleton.parents):
        pre, linear = skeleton.pre_linear(name), skeleton.linear(name)
        local = np.eye(4)
        local[:3, :3] = (np.eye(3) if pre is None else pre) @ Q.to_matrix(skeleton.rotation(name))
        local[:3, :3] = local[:3, :3] @ (np.eye(3) if linear is None else linear)
        local[:3, 3] = skeleton.translation(name)
        world.append(local if parent < 0 else world[parent] @ local)
    return np.array(world)


def test_lbs_and_palette_blend_the_affine_joint_matrices():
    skeleton, binding, rng = _sheared_scene()
    bind_world = _world_by_hand(skeleton)
    rest = np.concatenate([binding.mesh.positions, np.ones((binding.n_vertices, 1))], axis=1)
    for _ in range(4):
        posed = skeleton.copy()
        posed.set_rotations(Q.normalize(rng.normal(size=(3, 4))))
        matrices = _world_by_hand(posed) @ np.linalg.inv(bind_world)  # the spec's joint matrices
        expected = np.zeros((binding.n_vertices, 3))
        for i in range(binding.bones_per_vertex):
            moved = np.einsum("nij,nj->ni", matrices[binding.bone_indices[:, i]], rest)[:, :3]
            expected += binding.weights[:, i, None] * moved
        pose = posed.forward_kinematics()
        assert not pose.rigid
        for method in ("lbs", "palette"):
            np.testing.assert_allclose(skinlab.skin(binding, pose, method=method)[0], expected, atol=1e-12)
        np.testing.assert_allclose(
            skinlab.skin(binding, pose)[1], skinlab.skin(binding, pose, method="palette")[1], atol=1e-12
        )


def test_rigid_only_methods_refuse_a_pose_with_a_linear_part():
    skeleton, binding, _ = _sheared_scene()
    pose = skeleton.forward_kinematics()
    calls = [
        ("skin_reference (bone-local copies", lambda: skinlab.skin_reference(binding, pose)),
        ('which method="dqs" cannot', lambda: skinlab.skin(binding, pose, method="dqs")),
        ("skin_dqs_reference (method", lambda: skin_dqs_reference(binding, pose)),
        ('which method="dqs" cannot', lambda: skin_dqs(binding, pose)),
    ]
    for name, call in calls:
        with pytest.raises(ValueError, match=re.escape(name)):
            call()
        with pytest.raises(ValueError, match=re.escape("has a non-rigid linear part (Pose.linear")):
            call()
        with pytest.raises(ValueError, match=re.escape('cannot represent; use method="palette" or "lbs"')):
            call()
    rigid = skinlab.Pose(pose.names, pose.parents, pose.heads, pose.tails, pose.orientations, pose.joint_orientations)
    with pytest.raises(ValueError, match=r"binding\.bind_pose: has a non-rigid linear part"):
        skinlab.skin(binding, rigid, method="dqs")


# ------------------------------------------------------------------ the table of methods
@pytest.mark.parametrize("name", list(METHODS))
def test_every_method_equals_its_reference_and_skin_dispatches_to_it(scene, name):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=3)
    method = METHODS[name]
    for seed in (41, 42):
        _, pose = random_pose(np.random.default_rng(seed), skeleton)
        positions, normals = method.skin(binding, pose)
        expected_positions, expected_normals = method.reference(binding, pose)
        np.testing.assert_allclose(positions, expected_positions, atol=1e-10)
        np.testing.assert_allclose(normals, expected_normals, atol=1e-10)
        for a, b in zip(skinlab.skin(binding, pose, method=name), (positions, normals), strict=True):
            np.testing.assert_array_equal(a, b)


def test_the_table_says_which_methods_refuse_a_pose_with_a_linear_part():
    skeleton, binding, _ = _sheared_scene()
    pose = skeleton.forward_kinematics()
    assert skinlab.SKINNING_METHODS == tuple(METHODS) == ("lbs", "dqs", "palette")
    for name, method in METHODS.items():
        if method.rigid_only:
            with pytest.raises(ValueError, match=re.escape("has a non-rigid linear part")):
                skinlab.skin(binding, pose, method=name)
        else:
            positions, _ = skinlab.skin(binding, pose, method=name)
            assert np.all(np.isfinite(positions))
    assert [name for name, method in METHODS.items() if method.rigid_only] == ["dqs"]


def test_a_new_cpu_method_is_one_entry(scene, monkeypatch):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton)
    _, pose = random_pose(np.random.default_rng(43), skeleton)

    def first_bone(binding, pose, normals=True):
        """Every vertex moved rigidly by its first bone alone (written with 4x4 matrices)."""
        bone = binding.bone_indices[:, 0]
        matrices = pose.joint_matrices() @ np.linalg.inv(binding.bind_pose.joint_matrices())
        rest = np.concatenate([binding.mesh.positions, np.ones((binding.n_vertices, 1))], axis=1)
        moved = np.einsum("nij,nj->ni", matrices[bone], rest)[:, :3]
        if not normals:
            return moved
        return moved, np.einsum("nij,nj->ni", matrices[bone, :3, :3], binding.mesh.normals)

    monkeypatch.setitem(METHODS, "first", SkinningMethod("first", first_bone, first_bone, rigid_only=False))
    single = skinlab.bind(mesh, skeleton, bones_per_vertex=1)
    for a, b in zip(skinlab.skin(single, pose, method="first"), skinlab.skin(single, pose), strict=True):
        np.testing.assert_allclose(a, b, atol=1e-10)  # one bone per vertex: rigid is the blend
    assert np.max(np.abs(skinlab.skin(binding, pose, method="first")[0] - skinlab.skin(binding, pose)[0])) > 1e-3
    alone = skinlab.skin(single, pose, method="first", normals=False)
    np.testing.assert_array_equal(alone, first_bone(single, pose)[0])
    monkeypatch.undo()
    with pytest.raises(ValueError, match="method: expected one of 'lbs', 'dqs', 'palette', got 'first'"):
        skinlab.skin(binding, pose, method="first")


# ------------------------------------------------------------------ positions alone
@pytest.mark.parametrize("name", list(METHODS))
def test_positions_alone_are_the_positions_of_the_full_skin(scene, name):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=4, exponent=1.0)
    for seed in (51, 52):
        _, pose = random_pose(np.random.default_rng(seed), skeleton)
        alone = skinlab.skin(binding, pose, method=name, normals=False)
        assert isinstance(alone, np.ndarray) and alone.shape == (binding.n_vertices, 3)
        np.testing.assert_array_equal(alone, skinlab.skin(binding, pose, method=name)[0])
        np.testing.assert_array_equal(alone, METHODS[name].skin(binding, pose, normals=False))
        np.testing.assert_allclose(alone, METHODS[name].reference(binding, pose, normals=False), atol=1e-10)
        if name != "dqs":  # the linear blends, against the independent 4x4 matrices
            np.testing.assert_allclose(alone, matrix_skinning(binding, pose)[0], atol=1e-9)


@settings(deadline=None, max_examples=20)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 4))
def test_positions_alone_of_lbs_equal_the_bone_local_copies_moved(seed, k):
    rng = np.random.default_rng(seed)
    skeleton = random_skeleton(rng, int(rng.integers(k, 9)))
    binding = skinlab.bind(random_mesh_around(rng, skeleton, 100), skeleton, bones_per_vertex=k)
    _, pose = random_pose(rng, skeleton)
    moved = np.zeros((binding.n_vertices, 3))
    for i in range(binding.bones_per_vertex):
        bone = binding.bone_indices[:, i]
        local = binding.local_positions[:, i]
        moved += binding.weights[:, i, None] * (Q.rotate(local, pose.orientations[bone]) + pose.heads[bone])
    np.testing.assert_allclose(skinlab.skin(binding, pose, normals=False), moved, atol=1e-10)
    np.testing.assert_allclose(skinlab.skin_reference(binding, pose, normals=False), moved, atol=1e-12)


def test_positions_alone_of_a_pose_with_a_linear_part():
    skeleton, binding, rng = _sheared_scene()
    posed = skeleton.copy()
    posed.set_rotations(Q.normalize(rng.normal(size=(3, 4))))
    pose = posed.forward_kinematics()
    for method in ("lbs", "palette"):
        expected, _ = skinlab.skin(binding, pose, method=method)
        np.testing.assert_array_equal(skinlab.skin(binding, pose, method=method, normals=False), expected)
    with pytest.raises(ValueError, match=re.escape("has a non-rigid linear part")):
        skinlab.skin(binding, pose, method="dqs", normals=False)


def test_normals_must_be_a_bool(scene):
    skeleton, mesh = scene
    binding = skinlab.bind(mesh, skeleton)
    with pytest.raises(TypeError, match="normals: expected True or False, got str"):
        skinlab.skin(binding, skeleton.forward_kinematics(), normals="no")
