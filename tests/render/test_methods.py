"""skinlab.render.methods: the GPU skinning methods are descriptors, and a new one is one entry.

A toy method, "rigid" (every vertex follows its first bone alone, rigidly), is registered in
the tests below with one table entry and one GLSL file written into ``tmp_path``; the GPU's
result is compared with scipy rotations, not with skinlab's own code.
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core.skinning import METHODS
from skinlab.render.methods import GPU_METHODS, GpuMethod, gpu_method, rest_vertex_data
from skinlab.render.shaders import ShaderError, compile_program
from skinlab.render.uniforms import MAX_BONES

_RIGID_GLSL = """\
// rigid.glsl -- a toy method: every vertex moves rigidly with its first bone only.
#include "quaternion.glsl"

uniform vec4 rigidRotation[MAX_BONES];     // rest-to-pose rotation, scalar first
uniform vec3 rigidTranslation[MAX_BONES];  // rest-to-pose translation

in vec3 in_position;
in vec3 in_normal;

void skinAttributes(ivec4 bones, vec4 weights, out vec3 position, out vec3 normal)
{
    vec4 q = rigidRotation[bones[0]];
    position = rotateVector(in_position, q) + rigidTranslation[bones[0]];
    normal = rotateVector(in_normal, q);
}
"""


def _scipy(q_wxyz: np.ndarray) -> Rotation:
    return Rotation.from_quat(np.asarray(q_wxyz, dtype=np.float64)[:, [1, 2, 3, 0]])


def _rigid_uniforms(pose: skinlab.Pose, bind_pose: skinlab.Pose) -> tuple:
    """The toy's uniforms: each bone's rest-to-pose rotation and translation, padded to MAX_BONES."""
    relative = _scipy(pose.orientations) * _scipy(bind_pose.orientations).inv()
    rotations = np.tile(np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32), (MAX_BONES, 1))
    translations = np.zeros((MAX_BONES, 3), dtype=np.float32)
    rotations[: pose.n_bones] = relative.as_quat()[:, [3, 0, 1, 2]]
    translations[: pose.n_bones] = pose.heads - relative.apply(np.array(bind_pose.heads))  # scipy wants writable
    return rotations, translations


def _rigid_method(glsl) -> GpuMethod:
    return GpuMethod(
        name="rigid",
        glsl=glsl,
        uniforms=("rigidRotation", "rigidTranslation"),
        pack=_rigid_uniforms,
        vertex_data=rest_vertex_data,
        layout="3f 3f 4i 4f",
        attributes=("in_position", "in_normal", "in_bones", "in_weights"),
        rigid_only=True,
    )


def _rigid_by_scipy(binding: skinlab.Binding, pose: skinlab.Pose):
    """Every vertex moved by its first bone's rest-to-pose motion: (positions, normals) (n, 3)."""
    first = binding.padded(4)[0][:, 0]
    bind = binding.bind_pose
    rotation = _scipy(pose.orientations[first]) * _scipy(bind.orientations[first]).inv()
    positions = rotation.apply(binding.mesh.positions - bind.heads[first]) + pose.heads[first]
    return positions, rotation.apply(np.array(binding.mesh.normals))


def _random_pose(skeleton: skinlab.Skeleton, seed: int) -> skinlab.Pose:
    rng = np.random.default_rng(seed)
    posed = skeleton.copy()
    bends = quat.from_axis_angle(rng.normal(size=(skeleton.n_bones, 3)), rng.uniform(-1.0, 1.0, skeleton.n_bones))
    posed.set_rotations(quat.multiply(posed.rotations, bends))
    return posed.forward_kinematics(root_position=rng.normal(scale=0.2, size=3))


@pytest.fixture(scope="module")
def small():
    """A 2,000-vertex humanoid bound with 4 bones per vertex, and its skeleton."""
    mesh, skeleton = models.humanoid(2000)
    return skinlab.bind(mesh, skeleton), skeleton


@pytest.fixture
def rigid(tmp_path, monkeypatch):
    """The toy method registered (one entry, removed after the test) with its GLSL file in tmp_path."""
    glsl = tmp_path / "rigid.glsl"
    glsl.write_text(_RIGID_GLSL, encoding="utf-8")
    method = _rigid_method(glsl)
    monkeypatch.setitem(GPU_METHODS, method.name, method)
    return method


# ------------------------------------------------------------------ the built-in methods
def test_the_gpu_and_cpu_tables_name_the_same_methods():
    assert list(GPU_METHODS) == list(METHODS) == list(skinlab.SKINNING_METHODS)


@pytest.mark.parametrize("name", list(GPU_METHODS))
def test_every_gpu_method_skins_as_its_cpu_twin(renderer, small, name):
    binding, skeleton = small
    for seed in (1, 2):
        pose = _random_pose(skeleton, seed)
        gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, method=name)
        positions, normals = METHODS[name].skin(binding, pose)
        assert np.max(np.abs(gpu_positions - positions)) < 1e-5
        assert np.max(np.abs(gpu_normals - normals)) < 1e-4


@pytest.mark.parametrize("name", list(GPU_METHODS))
def test_a_descriptor_names_exactly_the_uniforms_its_shaders_read(renderer, small, name):
    binding, skeleton = small
    method = GPU_METHODS[name]
    packed = method.pack(_random_pose(skeleton, 7), binding.bind_pose)
    assert len(packed) == len(method.uniforms)
    rows = {u: skeleton.n_bones if u in method.texture_uniforms else MAX_BONES for u in method.uniforms}
    assert all(array.dtype == np.float32 and len(array) == rows[u] for u, array in zip(method.uniforms, packed))

    def read(ctx):
        found = {}
        for vertex, fragment, varyings in (
            ("skin.vert", "surface.frag", ()),
            ("skin_feedback.vert", None, ("out_position", "out_normal")),
        ):
            program = compile_program(ctx, vertex, fragment, varyings=varyings, includes=method.includes)
            bones = {key for key in program if key.startswith("bone") and key not in ("boneColor",)}
            found[vertex] = {key: program[key].array_length for key in bones}
            program.release()
        return found

    expected = {uniform: 1 if uniform in method.texture_uniforms else MAX_BONES for uniform in method.uniforms}
    assert renderer.run_in_context(read) == {"skin.vert": expected, "skin_feedback.vert": expected}


def test_an_unknown_method_names_the_table():
    with pytest.raises(ValueError, match=r"unknown skinning method 'nope' .*\('lbs', 'dqs', 'palette'\)"):
        gpu_method("nope")


def test_a_descriptor_checks_its_fields(tmp_path):
    with pytest.raises(ValueError, match=re.escape("layout: method 'rigid' has 3 items")):
        GpuMethod("rigid", "x.glsl", (), _rigid_uniforms, rest_vertex_data, "3f 4i 4f", ("a", "in_bones"), True)
    with pytest.raises(ValueError, match=re.escape("attributes: method 'rigid' lacks ['in_weights']")):
        GpuMethod("rigid", "x.glsl", (), _rigid_uniforms, rest_vertex_data, "3f 4i", ("in_position", "in_bones"), True)
    with pytest.raises(TypeError, match="pack: method 'rigid' needs a callable"):
        GpuMethod("rigid", tmp_path, (), None, rest_vertex_data, "4i 4f", ("in_bones", "in_weights"), True)
    with pytest.raises(TypeError, match="glsl: method 'rigid' needs a file name or path"):
        GpuMethod("rigid", 3, (), _rigid_uniforms, rest_vertex_data, "4i 4f", ("in_bones", "in_weights"), True)


def test_bone_arrays_is_a_deprecated_view_of_the_table():
    from skinlab.render import uniforms

    with pytest.warns(DeprecationWarning, match="GPU_METHODS"):
        arrays = uniforms.BONE_ARRAYS
    assert arrays == {
        "lbs": ("boneRotation", "bonePosition"),
        "dqs": ("boneReal", "boneDual"),
        "palette": ("bonePalette",),
    }


# ------------------------------------------------------------ a toy method, one entry
def test_a_toy_method_registered_in_one_entry_skins_on_the_gpu_as_numpy_says(renderer, small, rigid):
    binding, skeleton = small
    for seed in (1, 2, 3):
        pose = _random_pose(skeleton, 10 + seed)
        positions, normals = renderer.skin_on_gpu(binding, pose, method="rigid")
        expected_positions, expected_normals = _rigid_by_scipy(binding, pose)
        assert positions.dtype == np.float32 and positions.shape == (binding.n_vertices, 3)
        assert np.max(np.abs(positions - expected_positions)) < 1e-5
        assert np.max(np.abs(normals - expected_normals)) < 1e-5
        lbs, _ = skinlab.skin(binding, pose)
        assert np.max(np.abs(positions - lbs)) > 1e-2  # the toy differs from blending


def test_a_toy_method_draws_as_lbs_where_every_vertex_has_one_bone(renderer, small, rigid):
    mesh, skeleton = small[0].mesh, small[1]
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=1)
    pose = _random_pose(skeleton, 4)
    camera = renderer.camera_for(binding)
    toy = renderer.render(binding, pose, camera=camera, method="rigid", antialias=False)
    lbs = renderer.render(binding, pose, camera=camera, method="lbs", antialias=False)
    rest = renderer.render(binding, camera=camera, method="lbs", antialias=False)
    differs = np.any(toy != lbs, axis=-1)
    assert differs.mean() < 0.002  # float32 rounding on a few edge pixels
    assert np.any(toy != rest, axis=-1).mean() > 0.02  # and the pose did move the mesh


def test_removing_the_toy_entry_removes_the_method(renderer, small, rigid, monkeypatch):
    binding, _ = small
    renderer.skin_on_gpu(binding, method="rigid")
    monkeypatch.undo()
    assert "rigid" not in GPU_METHODS
    with pytest.raises(ValueError, match="unknown skinning method 'rigid'"):
        renderer.render(binding, method="rigid")


def test_a_toy_methods_glsl_error_names_its_own_file_and_line(renderer, small, tmp_path, monkeypatch):
    broken = tmp_path / "broken.glsl"
    text = _RIGID_GLSL.replace("rotateVector(in_normal, q);", "rotateVector(in_normal, undefinedThing);")
    broken.write_text(text, encoding="utf-8")
    line = 1 + text.splitlines().index(next(row for row in text.splitlines() if "undefinedThing" in row))
    monkeypatch.setitem(GPU_METHODS, "rigid", _rigid_method(broken))
    with pytest.raises(ShaderError, match=re.escape(f"{broken}:{line}(")):
        renderer.skin_on_gpu(small[0], method="rigid")


def test_an_attribute_the_shader_does_not_read_is_named(renderer, small, tmp_path, monkeypatch):
    glsl = tmp_path / "rigid.glsl"
    glsl.write_text(_RIGID_GLSL, encoding="utf-8")
    unread = dataclasses.replace(
        _rigid_method(glsl), attributes=("in_position", "in_normals", "in_bones", "in_weights")
    )
    monkeypatch.setitem(GPU_METHODS, "rigid", unread)
    with pytest.raises(
        ValueError, match=re.escape("attributes: the 'rigid' shader has no active inputs ['in_normals']")
    ):
        renderer.skin_on_gpu(small[0], method="rigid")


def test_the_loader_puts_a_file_anywhere_in_an_included_files_place(tmp_path):
    glsl = tmp_path / "rigid.glsl"
    glsl.write_text(_RIGID_GLSL, encoding="utf-8")
    from skinlab.render.shaders import load_source

    source = load_source("skin_feedback.vert", includes={"skinning.glsl": glsl})
    assert str(glsl) in source.files.values() and "skinning.glsl" not in source.files.values()
    assert source.text.count("vec3 rotateVector(") == 1  # quaternion.glsl, from shaders/, once
    assert "uniform vec4 rigidRotation[MAX_BONES];" in source.text and "boneRotation" not in source.text
    with pytest.raises(FileNotFoundError, match=re.escape(f"shader '{tmp_path / 'none.glsl'}' not found")):
        load_source("skin.vert", includes={"skinning.glsl": tmp_path / "none.glsl"})


def test_vertex_data_of_the_wrong_item_size_is_named(renderer, small, rigid, monkeypatch):
    as_float64 = dataclasses.replace(rigid, vertex_data=lambda binding: rest_vertex_data(binding).astype(np.float64))
    monkeypatch.setitem(GPU_METHODS, "rigid", as_float64)
    with pytest.raises(ValueError, match=re.escape("vertex_data: the 'rigid' method needs (2000, k) 4-byte items")):
        renderer.skin_on_gpu(small[0], method="rigid")
