"""The GLSL exercise: the student's rotateVector compiled in skinlab's shader and run on the GPU."""

from __future__ import annotations

import pytest

from skinlab.course import registry, shader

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
