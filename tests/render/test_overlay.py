"""The bone overlay: joint spheres, and the instanced unit meshes on the GPU against their numpy vertices."""

from __future__ import annotations

import numpy as np
import pytest

import skinlab
from poses import random_pose
from skinlab import quaternion as quat
from skinlab.render.colors import bone_colors
from skinlab.render.shaders import compile_program


def test_joint_spheres_keep_one_sphere_per_joint_the_largest():
    from skinlab.render.overlay import joint_spheres

    chain = skinlab.Skeleton()
    chain.add_bone("a", length=1.0)
    chain.add_bone("b", parent="a", length=0.5)
    chain.add_bone("c", parent="b", length=2.0)
    chain.add_bone("side", parent="a", length=0.25, rotation=quat.from_axis_angle([0.0, 0.0, 1.0], 1.0))
    pose = chain.forward_kinematics()
    centres, radius = joint_spheres(pose.heads, pose.tails, pose.lengths)
    # Independently: every head and tail with its radius, grouped by distance.
    points = np.concatenate([pose.heads, pose.tails])
    radii = np.concatenate([0.07 * pose.lengths, 0.05 * pose.lengths])
    expected = {}
    for point, r in zip(points, radii):
        key = next((k for k in expected if np.linalg.norm(np.array(k) - point) < 1e-9), tuple(point))
        expected[key] = max(expected.get(key, 0.0), r)
    assert len(centres) == len(expected) == 5  # 4 bones, 8 ends, 5 joints
    for key, r in expected.items():
        match = np.flatnonzero(np.linalg.norm(centres - np.array(key), axis=1) < 1e-9)
        assert len(match) == 1 and radius[match[0]] == pytest.approx(r)


def gpu_overlay_vertices(renderer, name: str, instances: np.ndarray) -> np.ndarray:
    """``overlay.vert`` run on instances of a unit mesh by transform feedback: (n * k, 10)
    float32, position, normal, colour, in the renderer's own vertex array layout."""
    import moderngl

    from skinlab.render._gl import overlay_vertex_array
    from skinlab.render.overlay import UNIT_MESHES

    vertices = UNIT_MESHES[name][0].astype(np.float32)
    count = len(vertices) * len(instances)

    def feedback(ctx):
        program = compile_program(ctx, "overlay.vert", varyings=("v_position", "v_normal", "v_color"))
        for matrix in ("m_view", "m_proj"):
            if matrix in program:
                program[matrix].write(np.eye(4, dtype=np.float32).tobytes())
        vbo, ibo = ctx.buffer(vertices.tobytes()), ctx.buffer(instances.astype(np.float32).tobytes())
        outs = [ctx.buffer(reserve=count * 4 * width) for width in (3, 3, 4)]  # separate capture
        vao = overlay_vertex_array(ctx, program, vbo, ibo)
        # Transform feedback on surfaceless EGL needs a framebuffer bound; the one bound before (the
        # renderer's own, or the default one before the renderer first draws) is bound again before
        # this one is released.
        previous = ctx.fbo if ctx.fbo is not None else ctx.detect_framebuffer()
        fbo = ctx.simple_framebuffer((1, 1))
        fbo.use()
        vao.transform(outs, moderngl.POINTS, vertices=len(vertices), instances=len(instances))
        previous.use()
        captured = np.concatenate(
            [np.frombuffer(out.read(), dtype=np.float32).reshape(count, -1) for out in outs], axis=1
        )
        for obj in (vao, *outs, vbo, ibo, fbo, program):
            obj.release()
        return captured

    return renderer.run_in_context(feedback)


def overlay_pairs(pose: skinlab.Pose) -> list:
    """Every (unit mesh, instances) pair of both bone styles with axes, and the world axes."""
    from skinlab.render.overlay import bone_overlay, world_axes

    colors = bone_colors(pose.n_bones)
    pairs = []
    for style in ("octahedral", "lines"):
        overlay = bone_overlay(pose, colors, style, axes=True) + world_axes(0.7)
        pairs += [*overlay.triangles, *overlay.lines]
    return pairs


def test_instanced_overlay_on_the_gpu_equals_the_numpy_vertices(renderer, humanoid):
    from skinlab.render.overlay import instance_vertices

    pose = random_pose(humanoid[1], np.random.default_rng(5))
    pairs = overlay_pairs(pose)
    assert {name for name, _ in pairs} == {"sphere", "octahedron", "octahedron_edges", "segment", "axes"}
    for name, instances in pairs:
        expected = instance_vertices(name, instances)
        np.testing.assert_allclose(gpu_overlay_vertices(renderer, name, instances), expected, atol=2e-6, err_msg=name)


def test_overlay_vertices_are_the_poses_bones_joints_and_axes(humanoid):
    from skinlab.render.overlay import instance_vertices, joint_spheres

    pose = random_pose(humanoid[1], np.random.default_rng(6))
    keep = pose.lengths > 1e-12
    heads, tails, lengths = pose.heads[keep], pose.tails[keep], pose.lengths[keep]
    pairs = dict(overlay_pairs(pose)[:4])  # octahedral: spheres, octahedra, edges, axes
    b = len(lengths)
    octahedra = instance_vertices("octahedron", pairs["octahedron"])[:, :3].reshape(b, -1, 3)
    # Each octahedron's corners nearest to and farthest from its head are the head and tail.
    distance = np.linalg.norm(octahedra - heads[:, None], axis=2)
    np.testing.assert_allclose(octahedra[np.arange(b), distance.argmin(axis=1)], heads, atol=1e-5)
    np.testing.assert_allclose(octahedra[np.arange(b), distance.argmax(axis=1)], tails, atol=1e-5)
    centres, radii = joint_spheres(heads, tails, lengths)
    spheres = instance_vertices("sphere", pairs["sphere"])[:, :3].reshape(len(centres), -1, 3)
    np.testing.assert_allclose(
        np.linalg.norm(spheres - centres[:, None], axis=2), radii[:, None] * np.ones((1, spheres.shape[1])), atol=1e-6
    )
    # The axes: from each head along the columns of its rotation matrix, 0.3 of its length.
    axes = instance_vertices("axes", pairs["axes"])[:, :3].reshape(b, 3, 2, 3)
    matrices = quat.to_matrix(pose.orientations[keep])
    expected = heads[:, None] + 0.3 * lengths[:, None, None] * np.swapaxes(matrices, 1, 2)
    np.testing.assert_allclose(axes[:, :, 0], np.broadcast_to(heads[:, None], (b, 3, 3)), atol=1e-5)
    np.testing.assert_allclose(axes[:, :, 1], expected, atol=1e-5)
