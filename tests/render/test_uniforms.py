"""skinlab.render.uniforms: the bone uniforms, against an independent computation and the GPU.

The reference walks the skeleton with scipy rotation matrices (not skinlab's quaternions):
a bone's world rotation is its parents' matrices times its own, its head the parent's tail.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core.dual_quaternion import dual_quaternion_apply
from skinlab.render.shaders import compile_program
from skinlab.render.uniforms import MAX_BONES, pack_dqs, pack_lbs, pack_palette


def matrices(q_wxyz: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of w-first quaternions, through scipy's x, y, z, w order."""
    return Rotation.from_quat(np.asarray(q_wxyz, dtype=np.float64)[:, [1, 2, 3, 0]]).as_matrix()


def world_frames(skeleton: skinlab.Skeleton):
    """Each bone's world rotation matrix (n, 3, 3) and head (n, 3), walking parent to child."""
    local = matrices(skeleton.rotations)
    rotation, head = np.zeros((skeleton.n_bones, 3, 3)), np.zeros((skeleton.n_bones, 3))
    for i, parent in enumerate(skeleton.parents):
        if parent < 0:
            rotation[i], head[i] = local[i], skeleton.root_position
        else:
            rotation[i] = rotation[parent] @ local[i]
            head[i] = head[parent] + rotation[parent] @ np.array([0.0, skeleton.lengths[parent], 0.0])
    return rotation, head


def random_posed(skeleton: skinlab.Skeleton, seed: int) -> skinlab.Skeleton:
    rng = np.random.default_rng(seed)
    posed = skeleton.copy()
    bends = quat.from_axis_angle(rng.normal(size=(skeleton.n_bones, 3)), rng.uniform(-1.2, 1.2, skeleton.n_bones))
    posed.set_rotations(quat.multiply(posed.rotations, bends))
    posed.root_position = rng.normal(scale=0.3, size=3)
    return posed


@pytest.fixture(scope="module")
def humanoid():
    mesh, skeleton = models.humanoid(2000)
    return skinlab.bind(mesh, skeleton), skeleton


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pack_lbs_holds_every_bones_world_rotation_and_head(humanoid, seed):
    _, skeleton = humanoid
    posed = random_posed(skeleton, seed)
    rotations, positions = pack_lbs(posed.forward_kinematics())
    assert rotations.shape == (MAX_BONES, 4) and positions.shape == (MAX_BONES, 3)
    assert rotations.dtype == positions.dtype == np.float32
    n = skeleton.n_bones
    expected_rotation, expected_head = world_frames(posed)
    assert np.max(np.abs(matrices(rotations[:n]) - expected_rotation)) < 1e-6
    assert np.max(np.abs(positions[:n] - expected_head)) < 1e-5
    assert np.all(rotations[n:] == [1.0, 0.0, 0.0, 0.0]) and np.all(positions[n:] == 0.0)


@pytest.mark.parametrize("seed", [3, 4])
def test_pack_dqs_moves_points_as_each_bones_rest_to_pose_motion(humanoid, seed):
    binding, skeleton = humanoid
    posed = random_posed(skeleton, seed)
    real, dual = pack_dqs(posed.forward_kinematics(), binding.bind_pose)
    assert real.shape == dual.shape == (MAX_BONES, 4) and real.dtype == dual.dtype == np.float32
    n = skeleton.n_bones
    bind_rotation, bind_head = world_frames(skeleton)
    pose_rotation, pose_head = world_frames(posed)
    points = np.random.default_rng(seed).normal(size=(n, 5, 3))
    # Rest to pose: back into the bone's bind frame, out of its posed frame.
    local = np.einsum("nji,nkj->nki", bind_rotation, points - bind_head[:, None])
    expected = np.einsum("nij,nkj->nki", pose_rotation, local) + pose_head[:, None]
    dq = np.concatenate([real[:n], dual[:n]], axis=1).astype(np.float64)
    moved = dual_quaternion_apply(np.repeat(dq[:, None], 5, axis=1), points)
    assert np.max(np.abs(moved - expected)) < 1e-5
    assert np.all(real[n:] == [1.0, 0.0, 0.0, 0.0]) and np.all(dual[n:] == 0.0)


def test_the_packers_check_their_arguments(humanoid):
    binding, skeleton = humanoid
    pose = skeleton.forward_kinematics()
    with pytest.raises(TypeError, match="pose"):
        pack_lbs(skeleton)
    with pytest.raises(TypeError, match="bind_pose"):
        pack_dqs(pose, "rest")
    with pytest.raises(TypeError, match="max_bones"):
        pack_lbs(pose, 8.0)
    with pytest.raises(ValueError, match=rf"boneRotation\[4\] and bonePosition\[4\].* has {skeleton.n_bones} bones"):
        pack_lbs(pose, 4)
    with pytest.raises(ValueError, match=r"boneReal\[4\] and boneDual\[4\]"):
        pack_dqs(pose, binding.bind_pose, 4)
    assert pack_lbs(pose, skeleton.n_bones)[0].shape == (skeleton.n_bones, 4)


@pytest.mark.parametrize("method", ["lbs", "dqs", "palette"])
def test_packed_uniforms_on_the_gpu_skin_as_numpy_does(renderer, humanoid, method):
    """The feedback shader compiled and fed by hand, with nothing but the packer's arrays."""
    binding, skeleton = humanoid
    pose = random_posed(skeleton, 5).forward_kinematics()
    if method == "lbs":
        uniforms = dict(zip(("boneRotation", "bonePosition"), pack_lbs(pose), strict=True))
        indices, weights, positions, normals = binding.padded(4)
        n = binding.n_vertices
        data = np.concatenate(
            [positions.reshape(n, 12), normals.reshape(n, 12), indices.astype(np.float32), weights], axis=1
        ).astype(np.float32)
        data[:, 24:28] = indices.astype(np.int32).view(np.float32)
        layout, names = "12f 12f 4i 4f", ("in_positions", "in_normals", "in_bones", "in_weights")
    else:
        if method == "dqs":
            uniforms = dict(zip(("boneReal", "boneDual"), pack_dqs(pose, binding.bind_pose), strict=True))
        else:
            uniforms = dict(zip(("bonePalette",), pack_palette(pose, binding.bind_pose), strict=True))
        indices, weights, _, _ = binding.padded(4)
        n = binding.n_vertices
        data = np.concatenate([binding.mesh.positions, binding.mesh.normals, np.zeros((n, 4)), weights], axis=1).astype(
            np.float32
        )
        data[:, 6:10] = indices.astype(np.int32).view(np.float32)
        layout, names = "3f 3f 4i 4f", ("in_position", "in_normal", "in_bones", "in_weights")

    def run(ctx):
        skinning = {"lbs": "skinning.glsl", "dqs": "skinning_dqs.glsl", "palette": "skinning_palette.glsl"}[method]
        program = compile_program(
            ctx, "skin_feedback.vert", varyings=("out_position", "out_normal"), includes={"skinning.glsl": skinning}
        )
        textures = []
        for name, array in uniforms.items():
            if method == "palette":  # the bone texture: a row of four RGBA texels (the columns) per bone
                textures.append(ctx.texture((4, len(array)), 4, array.tobytes(), dtype="f4"))
                textures[-1].use(location=0)
                program[name].value = 0
            else:
                program[name].write(array.tobytes())
        vbo = ctx.buffer(data.tobytes())
        vao = ctx.vertex_array(program, [(vbo, layout, *names)])
        out = [ctx.buffer(reserve=n * 12), ctx.buffer(reserve=n * 12)]
        framebuffer = ctx.framebuffer(color_attachments=[ctx.renderbuffer((1, 1))])
        framebuffer.use()  # surfaceless EGL: transform feedback needs a bound framebuffer
        vao.transform(out, 0, vertices=n)  # 0 = GL_POINTS
        result = [np.frombuffer(buffer.read(), dtype=np.float32).reshape(n, 3) for buffer in out]
        # The framebuffer stays: releasing the bound one would leave moderngl restoring a
        # deleted framebuffer when the next one is made.
        for obj in (vao, vbo, *out, program, *textures):
            obj.release()
        return result

    gpu_positions, gpu_normals = renderer.run_in_context(run)
    positions, normals = skinlab.skin(binding, pose, method=method)
    assert np.max(np.abs(gpu_positions - positions)) < 1e-5
    assert np.max(np.abs(gpu_normals - normals)) < 1e-4


def test_the_palette_is_packed_column_major_and_padded_with_the_identity(humanoid):
    binding, skeleton = humanoid
    pose = random_posed(skeleton, 9).forward_kinematics()
    (texture,) = pack_palette(pose, binding.bind_pose)
    (palette,) = pack_palette(pose, binding.bind_pose, MAX_BONES)
    np.testing.assert_array_equal(texture, palette[: skeleton.n_bones])
    assert palette.shape == (MAX_BONES, 4, 4) and palette.dtype == np.float32
    expected = skinlab.core.skinning.bone_palette(binding.bind_pose, pose)
    n = skeleton.n_bones
    np.testing.assert_allclose(palette[:n].reshape(n, 16), expected.transpose(0, 2, 1).reshape(n, 16), atol=1e-6)
    np.testing.assert_array_equal(palette[n:], np.tile(np.eye(4), (MAX_BONES - n, 1, 1)))
    with pytest.raises(ValueError, match=r"bonePalette\[4\]\), but this skeleton has"):
        pack_palette(pose, binding.bind_pose, 4)
