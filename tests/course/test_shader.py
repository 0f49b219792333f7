"""skinlab.course.shader (notebook 05): folded triangles, the uniforms, the exercises; the
student's GLSL compiled and run on the GPU."""

from __future__ import annotations

import numpy as np
import pytest
from twins import twin

import skinlab
from skinlab import joint_rotation, models
from skinlab import quaternion as quat
from skinlab.course import binding_weights, registry, shader
from skinlab.render.uniforms import pack_lbs

REFERENCE = registry._reference("rotate_vector_glsl")()


def test_the_reference_glsl_agrees_with_numpy_on_the_gpu(capsys):
    assert shader.check_rotate_vector_glsl(REFERENCE) is True
    assert capsys.readouterr().out.startswith("✓ rotate_vector_glsl: the GPU agrees with numpy")


def test_a_compile_error_names_the_students_own_line(capsys):
    broken = "vec3 rotateVector(vec3 v, vec4 q)\n{\n    return v +;\n}\n"
    assert shader.check_rotate_vector_glsl(broken) is False
    assert "your_rotateVector.glsl:3(" in capsys.readouterr().out


def test_the_quaternion_product_shortcut_is_rejected_with_the_reason(capsys):
    shortcut = "vec3 rotateVector(vec3 v, vec4 q) { return multiplyQuaternions(q, vec4(0.0, v)).yzw; }"
    assert shader.check_rotate_vector_glsl(shortcut) is False
    assert "uses multiplyQuaternions" in capsys.readouterr().out


def test_the_inverse_rotation_fails_with_a_hint(capsys):
    inverse = REFERENCE.replace("2.0 * q.x * uv", "-2.0 * q.x * uv")
    assert shader.check_rotate_vector_glsl(inverse) is False
    out = capsys.readouterr().out
    assert "differs from numpy" in out and "hint: that is the inverse rotation" in out


def test_the_stub_is_not_attempted_and_a_non_string_is_a_type_error(capsys):
    assert shader.check_rotate_vector_glsl("...") is False
    assert "not attempted yet" in capsys.readouterr().out
    with pytest.raises(TypeError, match="str"):
        shader.check_rotate_vector_glsl(42)


def test_skin_vertex_reference_matches_skin():
    mesh, skeleton = models.tube()
    binding = skinlab.bind(mesh, skeleton)
    posed = skeleton.copy()
    posed.set_rotation(
        skeleton.names[-1], skinlab.joint_rotation(skeleton.rotation(skeleton.names[-1]), 50.0, 20.0, 70.0)
    )
    pose = posed.forward_kinematics()
    positions = skinlab.skin(binding, pose)[0]
    bone_indices, weights, local_positions, _ = binding.padded(4)
    for vertex in np.random.default_rng(105).choice(mesh.n_vertices, 30, replace=False):
        bones = bone_indices[vertex]
        got = registry._reference("skin_vertex")(
            local_positions[vertex], weights[vertex], pose.heads[bones], pose.orientations[bones]
        )
        assert np.allclose(got, positions[vertex], atol=1e-12)


def test_one_bone_per_vertex_folds_and_four_do_not():
    mesh, skeleton = binding_weights.strip_2d(n_bones=4, columns_per_bone=10, rows=6)
    posed = skeleton.copy()
    posed.set_rotation("b1", joint_rotation(skeleton.rotation("b1"), bend_z=90.0))
    pose = posed.forward_kinematics()
    folded = {
        k: shader.folded_triangles(skinlab.skin(skinlab.bind(mesh, skeleton, k), pose)[0], mesh.triangles)
        for k in (1, 2, 4)
    }
    assert folded[1] > 0
    assert folded[2] == 0 and folded[4] == 0
    assert shader.folded_triangles(mesh.positions, mesh.triangles) == 0


def test_uniform_reference_is_what_the_renderer_uploads(tube):
    _, rest = tube
    skeleton = rest.copy()
    skeleton.set_rotation(rest.names[1], joint_rotation(rest.rotation(rest.names[1]), 40.0, 0.0, 70.0))
    pose = skeleton.forward_kinematics()
    rotations, positions = shader._pack_bone_uniforms_reference(pose, 8)
    expected_rotations, expected_positions = pack_lbs(pose, 8)
    np.testing.assert_array_equal(rotations, expected_rotations)
    np.testing.assert_array_equal(positions, expected_positions)
    assert rotations.dtype == np.float32 and rotations.shape == (8, 4)
    np.testing.assert_allclose(rotations[:3], quat.normalize(pose.orientations), atol=1e-7)
    np.testing.assert_allclose(positions[:3], pose.heads, atol=1e-6)
    np.testing.assert_array_equal(rotations[3:], np.tile([1.0, 0.0, 0.0, 0.0], (5, 1)))
    np.testing.assert_array_equal(positions[3:], 0.0)


def test_pack_bone_uniforms_accepts_negated_orientations(capsys):
    pack = twin(shader._pack_bone_uniforms_reference)

    def negated(pose, max_bones):
        rotations, positions = pack(pose, max_bones)
        return -rotations, positions

    assert shader.check_pack_bone_uniforms.exercise.check(negated) is True
    assert capsys.readouterr().out.startswith("✓ pack_bone_uniforms")


def test_pack_bone_uniforms_reference_passes_and_mistakes_get_hints(capsys):
    assert shader.check_pack_bone_uniforms(shader._pack_bone_uniforms_reference)
    capsys.readouterr()
    pack = twin(shader._pack_bone_uniforms_reference)

    def w_last(pose, max_bones):
        rotations, positions = pack(pose, max_bones)
        rotations[: pose.n_bones] = quat.to_xyzw(pose.orientations)
        return rotations, positions

    assert not shader.check_pack_bone_uniforms.exercise.check(w_last)
    assert "w first" in capsys.readouterr().out
    assert not shader.check_pack_bone_uniforms(lambda pose, m: None)
    assert "not attempted" in capsys.readouterr().out
    assert registry.EXERCISES["pack_bone_uniforms"].checker(registry._reference("pack_bone_uniforms"), verbose=False)
