"""The GLSL skinning shader and the offscreen renderer (issue 3).

GPU results are compared with the numpy core; images are checked with numpy (coverage,
centring, where a pose change shows up, colours). The ``renderer`` fixture (conftest.py) is
one 256 x 256 MSAA renderer per module that must leave no GL error behind.
"""

from __future__ import annotations

import re
import textwrap
import threading
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import skinlab
from skinlab import models
from skinlab import quaternion as quat
from skinlab.core.dual_quaternion import bone_dual_quaternions, dual_quaternion_apply
from skinlab.core.skinning import SKINNING_METHODS
from skinlab.render.camera import Camera
from skinlab.render.colors import WEIGHT_RAMP, bone_colors, weight_colors
from skinlab.render.images import encode_image, save_figure_image, save_png
from skinlab.render.probe import GL_INSTALL_HINT
from skinlab.render.renderer import Renderer
from skinlab.render.shaders import ShaderError, compile_program, load_shader, load_source, shader_dir
from skinlab.render.uniforms import MAX_BONES

ROOT = Path(__file__).resolve().parents[1]
WHITE = np.array([255, 255, 255])


@pytest.fixture(scope="module")
def humanoid():
    """The default humanoid and its skeleton, bound with 4 bones per vertex."""
    mesh, skeleton = models.humanoid()
    return skinlab.bind(mesh, skeleton), skeleton


@pytest.fixture(scope="module")
def tube():
    mesh, skeleton = models.tube(n_bones=3)
    return skinlab.bind(mesh, skeleton), skeleton


def random_pose(skeleton: skinlab.Skeleton, rng: np.random.Generator, spread: float = 0.8) -> skinlab.Pose:
    posed = skeleton.copy()
    axes = rng.normal(size=(skeleton.n_bones, 3))
    bends = quat.from_axis_angle(axes, rng.uniform(-spread, spread, skeleton.n_bones))
    posed.set_rotations(quat.multiply(posed.rotations, bends))
    return posed.forward_kinematics(root_position=rng.normal(scale=0.2, size=3))


def bent(skeleton: skinlab.Skeleton, bone: str, angle: float, axis=(0.0, 0.0, 1.0)) -> skinlab.Pose:
    posed = skeleton.copy()
    posed.set_rotation(bone, quat.multiply(posed.rotation(bone), quat.from_axis_angle(axis, angle)))
    return posed.forward_kinematics()


def foreground(image: np.ndarray) -> np.ndarray:
    """Pixels that differ from the white background, (h, w) bool."""
    return np.any(image[..., :3] != WHITE, axis=-1)


def dark_pixels(image: np.ndarray) -> int:
    return int(np.sum(image[..., :3].max(axis=-1) < 90))


def partly_covered(image: np.ndarray) -> int:
    """Pixels with an alpha strictly between 0 and 255 (antialiased edges)."""
    return int(np.sum((image[..., 3] > 0) & (image[..., 3] < 255)))


def dilated(mask: np.ndarray, pixels: int) -> np.ndarray:
    """``mask`` grown by ``pixels`` in every direction (square neighbourhood)."""
    padded = np.pad(mask, pixels)
    h, w = mask.shape
    grown = np.zeros_like(mask)
    for dy in range(2 * pixels + 1):
        for dx in range(2 * pixels + 1):
            grown |= padded[dy : dy + h, dx : dx + w]
    return grown


# ----------------------------------------------------------------------- shaders
@pytest.mark.parametrize("skinning", ["skinning.glsl", "skinning_dqs.glsl", "skinning_palette.glsl"])
def test_every_shader_file_compiles(renderer, skinning):
    folder = Path(shader_dir())
    vertex = sorted(p.name for p in folder.iterdir() if p.suffix == ".vert")
    assert {"skin.vert", "skin_feedback.vert", "mesh.vert", "overlay.vert"} <= set(vertex)
    includes = {"skinning.glsl": skinning}

    def compile_all(ctx):
        for name in vertex:
            if name == "skin_feedback.vert":
                program = compile_program(ctx, name, varyings=("out_position", "out_normal"), includes=includes)
            else:
                program = compile_program(ctx, name, "surface.frag", includes=includes)
            program.release()
        return True

    assert renderer.run_in_context(compile_all)


def _write(folder: Path, name: str, text: str) -> None:
    (folder / name).write_text(textwrap.dedent(text).lstrip("\n"), encoding="utf-8")


def test_a_compile_error_names_the_included_file_and_its_line(renderer, tmp_path):
    _write(
        tmp_path,
        "main.vert",
        """
        // a comment line before the version
        #version 330 core
        #include "helpers.glsl"
        in vec3 in_position;
        void main() { gl_Position = vec4(helper(in_position), 1.0); }
        """,
    )
    _write(
        tmp_path,
        "helpers.glsl",
        """
        // helpers.glsl: line 3 is broken
        vec3 helper(vec3 p) {
            return p * undefinedScale;
        }
        """,
    )
    _write(tmp_path, "plain.frag", "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n")

    def build(ctx):
        try:
            compile_program(ctx, "main.vert", "plain.frag", folder=tmp_path)
        except ShaderError as error:
            return str(error)
        return None

    message = renderer.run_in_context(build)
    assert message is not None and "undefinedScale" in message
    assert re.search(r"helpers\.glsl:3\(\d+\)", message)


def test_a_compile_error_after_an_include_names_the_main_file_and_its_line(renderer, tmp_path):
    _write(tmp_path, "helpers.glsl", "// one\n// two\nfloat two() { return 2.0; }\n")
    _write(
        tmp_path,
        "main.frag",
        """
        #version 330 core
        #include "helpers.glsl"
        out vec4 c;
        void main() {
            c = vec4(two()) + missing;
        }
        """,
    )

    def build(ctx):
        try:
            compile_program(ctx, "mesh.vert", "main.frag", folder=tmp_path)
        except ShaderError as error:
            return str(error)
        return None

    _write(tmp_path, "mesh.vert", (Path(shader_dir()) / "mesh.vert").read_text(encoding="utf-8"))
    message = renderer.run_in_context(build)
    assert message is not None and re.search(r"main\.frag:5\(\d+\)", message)


def test_line_directives_number_every_file_from_its_own_first_line(tmp_path):
    _write(tmp_path, "a.glsl", '// a1\n#include "b.glsl"\n// a3\n')
    _write(tmp_path, "b.glsl", "// b1\n// b2\n")
    _write(tmp_path, "main.vert", '// m1\n#version 330 core\n#include "a.glsl"\n#include "b.glsl"\n// m5\n')
    source = load_source("main.vert", folder=tmp_path)
    assert source.files == {0: "main.vert", 1: "a.glsl", 2: "b.glsl"}
    # Follow the #line directives as a GLSL compiler does: every line gets (file, line).
    where, string, line = {}, 0, 1
    for text in source.text.splitlines():
        match = re.fullmatch(r"#line (\d+) (\d+)", text)
        if match:
            line, string = int(match.group(1)), int(match.group(2))
            continue
        if text.startswith("//"):
            where[text[3:]] = (source.files[string], line)
        line += 1
    assert where == {
        "m1": ("main.vert", 1),
        "a1": ("a.glsl", 1),
        "b1": ("b.glsl", 1),
        "b2": ("b.glsl", 2),
        "a3": ("a.glsl", 3),
        "m5": ("main.vert", 5),
    }
    with pytest.raises(ValueError, match="cycle"):
        _write(tmp_path, "b.glsl", '#include "a.glsl"\n')
        load_source("main.vert", folder=tmp_path)


def test_numbered_error_locations_are_named_where_the_driver_has_no_include_extension(tmp_path):
    """Without GL_ARB_shading_language_include the #line directives carry numbers, which the
    raised error maps back to file names (a driver that reports source strings, faked)."""
    import moderngl

    _write(tmp_path, "main.vert", '#version 330 core\n#include "b.glsl"\nvoid main() {}\n')
    _write(tmp_path, "b.glsl", "// b\n")
    _write(tmp_path, "main.frag", "#version 330 core\nvoid main() {}\n")
    sources = {}

    class NumberingDriver:
        extensions = frozenset()

        def program(self, **kwargs):
            sources.update(kwargs)
            raise moderngl.Error("vertex_shader\n1:1(4): error: a\nfragment_shader\n2:2(7): error: b")

    with pytest.raises(ShaderError) as error:
        compile_program(NumberingDriver(), "main.vert", "main.frag", folder=tmp_path)
    assert "b.glsl:1(4): error: a" in str(error.value) and "main.frag:2(7): error: b" in str(error.value)
    assert "#line 1 1" in sources["vertex_shader"] and "#line 2 2" in sources["fragment_shader"]


def test_each_program_compiles_only_its_methods_skinning(renderer):
    files = {"lbs": "skinning.glsl", "dqs": "skinning_dqs.glsl", "palette": "skinning_palette.glsl"}
    every = ("boneRotation", "bonePosition", "boneReal", "boneDual", "bonePalette")

    def uniforms(ctx):
        found = {}
        for method, file in files.items():
            for vertex, fragment, varyings in (
                ("skin_feedback.vert", None, ("out_position", "out_normal")),
                ("skin.vert", "surface.frag", ()),
            ):
                program = compile_program(ctx, vertex, fragment, varyings=varyings, includes={"skinning.glsl": file})
                found[method, vertex] = {name for name in every if name in program}
                program.release()
        return found

    found = renderer.run_in_context(uniforms)
    for vertex in ("skin_feedback.vert", "skin.vert"):
        assert found["lbs", vertex] == {"boneRotation", "bonePosition"}
        assert found["dqs", vertex] == {"boneReal", "boneDual"}
        assert found["palette", vertex] == {"bonePalette"}


def test_skinning_shader_is_written_the_thesis_way():
    source = load_shader("skin.vert")
    assert "uniform vec4 boneRotation[MAX_BONES];" in source
    assert "uniform vec3 bonePosition[MAX_BONES];" in source
    assert "vec3 rotateVector(vec3 v, vec4 q)" in source
    assert "#include" not in source
    lines = source.splitlines()
    assert (
        lines.index(f"#define MAX_BONES {MAX_BONES}")
        == next(i for i, line in enumerate(lines) if line.startswith("#version")) + 1
    )


def test_drawing_and_feedback_shaders_share_one_skinning_function():
    skinning = (Path(shader_dir()) / "skinning.glsl").read_text(encoding="utf-8")
    for name in ("skin.vert", "skin_feedback.vert"):
        raw = (Path(shader_dir()) / name).read_text(encoding="utf-8")
        assert '#include "skinning.glsl"' in raw
        assert "void skinVertex" not in raw
        assert load_shader(name).count("void skinVertex(") == 1
    assert "void skinVertex(" in skinning


def test_uniform_arrays_hold_max_bones(renderer):
    def lengths(ctx):
        from skinlab.render.shaders import load_shader as load

        program = ctx.program(vertex_shader=load("skin_feedback.vert"), varyings=["out_position", "out_normal"])
        result = (program["boneRotation"].array_length, program["bonePosition"].array_length)
        program.release()
        return result

    assert renderer.run_in_context(lengths) == (MAX_BONES, MAX_BONES)


def test_unknown_shader_file_is_a_clear_error():
    with pytest.raises(FileNotFoundError, match="nope.vert"):
        load_shader("nope.vert")


# ------------------------------------------------------------ GPU == numpy skinning
@pytest.mark.parametrize("bones_per_vertex", [1, 2, 3, 4])
def test_skin_on_gpu_equals_skin(renderer, humanoid, bones_per_vertex):
    _, skeleton = humanoid
    binding = skinlab.bind(humanoid[0].mesh, skeleton, bones_per_vertex=bones_per_vertex)
    rng = np.random.default_rng(bones_per_vertex)
    for _ in range(3):
        pose = random_pose(skeleton, rng)
        gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose)
        positions, normals = skinlab.skin(binding, pose)
        assert gpu_positions.dtype == np.float32 and gpu_positions.shape == positions.shape
        assert gpu_normals.dtype == np.float32 and gpu_normals.shape == normals.shape
        assert np.max(np.abs(gpu_positions - positions)) < 1e-5
        assert np.max(np.abs(gpu_normals - normals)) < 1e-4


@pytest.mark.parametrize("method", SKINNING_METHODS)
def test_skin_on_gpu_in_bind_pose_gives_the_mesh_back(renderer, tube, method):
    binding, _ = tube
    positions, normals = renderer.skin_on_gpu(binding, method=method)
    assert np.max(np.abs(positions - binding.mesh.positions)) < 1e-5
    assert np.max(np.abs(normals - binding.mesh.normals)) < 1e-4


def test_the_gpu_palette_skins_a_sheared_rig_as_the_cpu_and_the_quaternion_shaders_refuse_it(renderer):
    skeleton = skinlab.Skeleton()
    skeleton.add_bone("upper", length=1.0, linear=np.diag([1.5, 0.8, 1.2]))
    skeleton.add_bone("lower", parent="upper", length=1.0, offset=(0.0, 1.0, 0.0))
    mesh, _ = models.tube(n_bones=2)
    binding = skinlab.bind(mesh, skeleton)
    posed = skeleton.copy()
    posed.set_rotation("lower", quat.from_axis_angle((0.0, 0.0, 1.0), 1.1))
    pose = posed.forward_kinematics()
    gpu_positions, _ = renderer.skin_on_gpu(binding, pose, method="palette")
    positions, _ = skinlab.skin(binding, pose, method="palette")
    assert np.max(np.abs(gpu_positions - positions)) < 1e-5
    for method in ("lbs", "dqs"):
        with pytest.raises(ValueError, match=re.escape(f"the GPU's {method!r} shader (a quaternion per bone) cannot")):
            renderer.skin_on_gpu(binding, pose, method=method)
    np.testing.assert_array_equal(renderer.skin_on_gpu(binding, pose)[0], gpu_positions)  # the default: palette
    np.testing.assert_array_equal(
        renderer.render(binding, pose, show_bones=True),
        renderer.render(binding, pose, method="palette", show_bones=True),
    )
    rigid = models.tube(n_bones=2)
    rigid_binding = skinlab.bind(*rigid)
    np.testing.assert_array_equal(  # a rigid rig's default stays the thesis's shader
        renderer.skin_on_gpu(rigid_binding)[0], renderer.skin_on_gpu(rigid_binding, method="lbs")[0]
    )


def test_skin_on_gpu_checks_its_arguments(renderer, tube, humanoid):
    binding, skeleton = tube
    with pytest.raises(TypeError, match="Binding"):
        renderer.skin_on_gpu(binding.mesh, skeleton.forward_kinematics())
    with pytest.raises(ValueError, match="differ from the bound skeleton"):
        renderer.skin_on_gpu(binding, humanoid[1].forward_kinematics())
    with pytest.raises(ValueError, match="method"):
        renderer.skin_on_gpu(binding, method="quaternions")


def test_more_bones_than_the_shader_holds_is_a_clear_error(renderer):
    mesh, _ = models.tube(n_bones=2)
    chain = skinlab.Skeleton()
    parent = None
    for i in range(MAX_BONES + 1):
        chain.add_bone(f"b{i}", parent=parent, length=2.0 / (MAX_BONES + 1))
        parent = f"b{i}"
    binding = skinlab.bind(mesh, chain)
    message = f"at most MAX_BONES = {MAX_BONES} bones .* has {MAX_BONES + 1} bones"
    with pytest.raises(ValueError, match=message):
        renderer.render(binding)
    with pytest.raises(ValueError, match=message):
        renderer.skin_on_gpu(binding)
    for call in (renderer.render, renderer.skin_on_gpu):
        with pytest.raises(ValueError, match=message) as error:
            call(binding, method="dqs")
        assert f"boneReal[{MAX_BONES}] and boneDual[{MAX_BONES}]" in str(error.value)
    assert foreground(renderer.render(chain)).any()


# ------------------------------------------------------------------------ images
def test_rest_pose_image_is_not_empty_and_centred(renderer, humanoid):
    binding, _ = humanoid
    image = renderer.render(binding, camera=renderer.camera_for(binding, azimuth=0.0, elevation=0.0))
    assert image.shape == (256, 256, 4) and image.dtype == np.uint8
    mask = foreground(image)
    assert 0.08 < mask.mean() < 0.6
    rows, cols = np.nonzero(mask)
    assert abs(cols.mean() - 128) < 6
    assert abs(0.5 * (rows.min() + rows.max()) - 128) < 12
    assert np.all(image[..., 3] == 255)
    assert not mask[0].any() and not mask[-1].any() and not mask[:, 0].any() and not mask[:, -1].any()


def test_a_pose_change_changes_pixels_only_around_the_moved_limb(renderer, humanoid):
    binding, skeleton = humanoid
    camera = renderer.camera_for(binding, azimuth=0.0, elevation=0.0)
    rest = skeleton.forward_kinematics()
    pose = bent(skeleton, "forearm_l", 0.9)
    before = renderer.render(binding, rest, camera=camera)
    after = renderer.render(binding, pose, camera=camera)
    changed = np.any(before != after, axis=-1)
    assert changed.sum() > 200

    old, _ = skinlab.skin(binding, rest)
    new, _ = skinlab.skin(binding, pose)
    moved = np.linalg.norm(new - old, axis=1) > 1e-9
    pixels = np.concatenate([camera.project(old[moved], 256, 256), camera.project(new[moved], 256, 256)])
    low, high = np.floor(pixels.min(axis=0)) - 3, np.ceil(pixels.max(axis=0)) + 3
    rows, cols = np.nonzero(changed)
    assert cols.min() >= low[0] and cols.max() <= high[0]
    assert rows.min() >= low[1] and rows.max() <= high[1]
    assert high[0] < 128 or low[0] > 128  # the limb is on one side of the body only


def palette_labels(image: np.ndarray, n_bones: int, within: float | None = None) -> np.ndarray:
    """Per foreground pixel: the bone whose palette colour is nearest (-1 if farther than ``within``)."""
    palette = bone_colors(n_bones) * 255.0
    distance = np.linalg.norm(image[foreground(image)][:, None, :3].astype(float) - palette[None], axis=2)
    labels = np.argmin(distance, axis=1)
    if within is not None:
        labels[distance.min(axis=1) > within] = -1
    return labels


def test_influence_view_shows_one_colour_per_owning_bone(renderer, tube):
    binding, _ = tube
    image = renderer.render(binding, camera=renderer.camera_for(binding, azimuth=0.0, elevation=0.0), lighting=False)
    counts = np.bincount(palette_labels(image, binding.n_bones), minlength=binding.n_bones)
    shown = set(np.nonzero(counts > 0.05 * counts.sum())[0].tolist())
    owners = set(np.unique(binding.bone_indices[:, 0]).tolist())
    assert owners == {0, 1, 2}
    assert shown == owners


def test_humanoid_influence_zones_show_every_owning_bone(humanoid):
    mesh, skeleton = humanoid[0].mesh, humanoid[1]
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=1)
    counts = np.zeros(binding.n_bones, dtype=np.int64)
    with Renderer(512, 512) as big:
        for azimuth in (0.0, 180.0):
            image = big.render(binding, camera=big.camera_for(binding, azimuth=azimuth, elevation=0.0), lighting=False)
            labels = palette_labels(image, binding.n_bones, within=2.0)
            counts += np.bincount(labels[labels >= 0], minlength=binding.n_bones)
    owned = np.bincount(binding.bone_indices[:, 0], minlength=binding.n_bones)
    assert set(np.nonzero(owned >= 50)[0].tolist()) <= set(np.nonzero(counts >= 20)[0].tolist())
    assert set(np.nonzero(counts)[0].tolist()) <= set(np.nonzero(owned)[0].tolist())


def test_weight_view_is_a_heat_map_of_one_bone(renderer, tube):
    binding, _ = tube
    camera = renderer.camera_for(binding, azimuth=0.0, elevation=0.0)
    image = renderer.render(binding, camera=camera, color=("weight", "bone2"), lighting=False)
    facing = binding.mesh.normals @ camera.basis[2] > 0.95
    columns, rows = np.floor(camera.project(binding.mesh.positions[facing], 256, 256)).astype(int).T
    expected = weight_colors(binding.bone_weights("bone2")[facing]) * 255.0
    error = np.abs(image[rows, columns, :3] - expected)
    assert facing.sum() > 50
    assert np.median(error) < 3.0 and np.percentile(error, 90) < 12.0
    assert np.array_equal(renderer.render(binding, camera=camera, color=("weight", 2), lighting=False), image)
    with pytest.raises(KeyError, match="elbow"):
        renderer.render(binding, color=("weight", "elbow"))


def test_weight_colors_match_the_ramp():
    assert np.allclose(weight_colors([0.0, 0.25, 1.0]), WEIGHT_RAMP[[0, 1, 4]])
    assert np.allclose(weight_colors(0.125), 0.5 * (WEIGHT_RAMP[0] + WEIGHT_RAMP[1]))
    colors = bone_colors(MAX_BONES)
    assert colors.shape == (MAX_BONES, 3) and len(np.unique(np.round(colors, 3), axis=0)) == MAX_BONES


def test_wireframe_and_bones_overlays_add_pixels(renderer, humanoid):
    binding, _ = humanoid
    camera = renderer.camera_for(binding)
    plain = renderer.render(binding, camera=camera)
    wire = renderer.render(binding, camera=camera, wireframe=True)
    assert dark_pixels(wire) > dark_pixels(plain) + 500
    assert not np.any(foreground(wire) & ~dilated(foreground(plain), 2))  # lines stay on the mesh
    for style in (True, "lines"):
        bones = renderer.render(binding, camera=camera, show_bones=style)
        assert np.sum(np.any(bones != plain, axis=-1)) > 300
    axes = renderer.render(binding, camera=camera, show_axes=True)
    assert np.sum(np.any(axes != plain, axis=-1)) > 50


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
        # Transform feedback on surfaceless EGL needs a framebuffer bound; the renderer's own
        # is bound again before this one is released.
        previous, fbo = ctx.fbo, ctx.simple_framebuffer((1, 1))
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


def test_wireframe_alone_shows_the_edges(renderer):
    binding = skinlab.bind(*models.tube(n_bones=2, rings_per_bone=3, segments=10))
    surface = foreground(renderer.render(binding))
    only = renderer.render(binding, wireframe="only")
    lines = foreground(only)
    assert 0.2 * surface.sum() < lines.sum() < 0.9 * surface.sum()
    assert not np.any(lines & ~dilated(surface, 2))
    colored = renderer.render(binding, wireframe="only", color=(1.0, 0.0, 0.0))
    assert np.all(colored[lines][:, 0] >= colored[lines][:, 1])


def test_plain_and_rgb_colours(renderer, tube):
    binding, _ = tube
    plain = renderer.render(binding, color="plain", lighting=False)
    assert np.median(plain[foreground(plain)][:, :3], axis=0).tolist() == [204, 194, 184]
    red = renderer.render(binding, color=(1.0, 0.0, 0.0), lighting=False)
    inside = foreground(red)
    assert np.median(red[inside][:, 0]) == 255 and np.median(red[inside][:, 1]) == 0
    with pytest.raises(ValueError, match="colour mode"):
        renderer.render(binding, color="rainbow")


def test_transparent_background(renderer, tube):
    binding, _ = tube
    image = renderer.render(binding, background=(1.0, 1.0, 1.0, 0.0))
    assert image[0, 0, 3] == 0
    opaque = image[..., 3] == 255
    assert opaque.sum() > 1000
    edge = (image[..., 3] > 0) & ~opaque
    assert edge.sum() > 20  # antialiased silhouette
    assert np.array_equal(image[opaque], renderer.render(binding)[opaque])


def test_antialias_false_draws_one_sample_per_pixel(renderer, tube):
    binding, _ = tube
    smooth = renderer.render(binding, background=(1, 1, 1, 0))
    sharp = renderer.render(binding, background=(1, 1, 1, 0), antialias=False)
    assert partly_covered(sharp) == 0 and partly_covered(smooth) > 50
    opaque = sharp[..., 3] == 255
    assert not np.any(opaque & ~dilated(smooth[..., 3] > 0, 1))
    assert abs(int(opaque.sum()) - int(np.sum(smooth[..., 3] > 127))) < 0.05 * opaque.sum()


def test_mesh_and_bare_skeleton_render(renderer, tube):
    binding, skeleton = tube
    mesh_image = renderer.render(binding.mesh)
    assert foreground(mesh_image).mean() > 0.05
    assert np.array_equal(mesh_image, renderer.render(binding.mesh, color="plain"))
    with pytest.raises(ValueError, match="needs a Binding"):
        renderer.render(binding.mesh, color=("weight", 0))
    bones = renderer.render(skeleton)
    assert foreground(bones).mean() > 0.005
    assert np.array_equal(bones, renderer.render(skeleton.forward_kinematics()))


def test_rendering_from_another_thread_gives_the_same_image(renderer, humanoid):
    binding, skeleton = humanoid
    pose = random_pose(skeleton, np.random.default_rng(7), spread=0.4)
    here = renderer.render(binding, pose, show_bones=True)
    there = {}
    worker = threading.Thread(target=lambda: there.update(image=renderer.render(binding, pose, show_bones=True)))
    worker.start()
    worker.join()
    assert np.array_equal(here, there["image"])
    assert foreground(here).any()


def test_repeated_renders_of_one_binding_upload_it_once(renderer, tube):
    skeleton = tube[1]
    binding = skinlab.bind(tube[0].mesh, skeleton)
    renderer.render(binding)
    uploads = renderer.cache_info()["uploads"]
    renderer.render(binding, method="dqs")
    assert renderer.cache_info()["uploads"] == uploads + 1  # the dual quaternion layout, once
    rng = np.random.default_rng(3)
    for _ in range(4):
        for method in SKINNING_METHODS:
            renderer.render(binding, random_pose(skeleton, rng), method=method)
            renderer.skin_on_gpu(binding, random_pose(skeleton, rng), method=method)
    assert renderer.cache_info()["uploads"] == uploads + 2  # and the matrix palette's, once


def test_gpu_buffers_are_released_with_their_binding(renderer, tube):
    binding, _ = tube
    copy = skinlab.bind(binding.mesh.copy(), tube[1])
    renderer.render(copy)
    entries = renderer.cache_info()["entries"]
    del copy
    assert renderer.cache_info()["entries"] == entries - 1


def test_the_gpu_cache_cannot_go_stale(renderer, tube):
    """Buffers are cached per object: a binding cannot change, a new one gets its own buffers."""
    binding, skeleton = tube
    with pytest.raises(ValueError, match="read-only"):
        binding.mesh.positions[:, 0] += 0.5
    camera = renderer.camera_for(binding)
    before = renderer.render(binding, camera=camera)
    moved = skinlab.Mesh(binding.mesh.positions + [0.5, 0.0, 0.0], binding.mesh.triangles, binding.mesh.normals)
    shifted = renderer.render(skinlab.bind(moved, skeleton), camera=camera)
    assert np.array_equal(renderer.render(binding, camera=camera), before)
    columns = np.nonzero(foreground(shifted).any(axis=0))[0]
    expected = camera.project(moved.positions, 256, 256)[:, 0]
    assert abs(columns.min() - expected.min()) <= 2 and abs(columns.max() - expected.max()) <= 2


def test_render_checks_its_arguments(renderer, tube):
    binding, _ = tube
    with pytest.raises(ValueError, match="wireframe"):
        renderer.render(binding, wireframe="yes")
    with pytest.raises(ValueError, match="show_bones"):
        renderer.render(binding, show_bones="sticks")
    with pytest.raises(TypeError, match="camera"):
        renderer.render(binding, camera=(0, 0, 3))
    with pytest.raises(ValueError, match="background"):
        renderer.render(binding, background=(2, 0, 0))
    with pytest.raises(TypeError, match="Pose or Skeleton"):
        renderer.render(binding, pose="rest")


def test_gl_errors_are_raised(renderer):
    with pytest.raises(RuntimeError, match="GL_INVALID_ENUM"):
        renderer.run_in_context(lambda ctx: ctx.enable_direct(0x1234))


def test_missing_opengl_names_the_packages(monkeypatch):
    import moderngl

    def no_gl(**kwargs):
        raise moderngl.Error("libEGL.so: cannot open shared object file")

    monkeypatch.setattr(moderngl, "create_standalone_context", no_gl)
    with pytest.raises(RuntimeError) as error:
        Renderer(32, 32)
    for package in ("libegl1", "libgl1", "libegl-mesa0", "libgl1-mesa-dri"):
        assert package in str(error.value)
    assert GL_INSTALL_HINT in str(error.value)


def test_close_and_context_manager(tube):
    binding, _ = tube
    with Renderer(64, 48, samples=0) as small:
        assert small.render(binding).shape == (48, 64, 4)
        assert set(small.info) == {"GL_VENDOR", "GL_RENDERER", "GL_VERSION"}
    assert small.closed
    with pytest.raises(RuntimeError, match="closed"):
        small.render(binding)
    small.close()


@pytest.mark.parametrize(
    "kwargs, error",
    [
        ({"width": 12.5}, TypeError),
        ({"width": "64"}, TypeError),
        ({"height": True}, TypeError),
        ({"width": 0}, ValueError),
        ({"height": 16385}, ValueError),
        ({"samples": -1}, ValueError),
        ({"samples": 64}, ValueError),
    ],
)
def test_renderer_arguments(kwargs, error):
    name = next(iter(kwargs))
    with pytest.raises(error, match=name):
        Renderer(**{"width": 16, "height": 16, **kwargs})


def test_bone_colors_are_computed_once_but_handed_out_as_copies():
    first = bone_colors(43)
    first[:] = 0.0
    again = bone_colors(43)
    assert again.flags.writeable
    np.testing.assert_array_equal(again[:18], bone_colors(18))
    assert np.all(again.max(axis=1) > 0.3)  # no bone is black: the caller's change did not leak


def test_colour_arguments_raise_type_and_value_errors():
    with pytest.raises(TypeError, match="n"):
        bone_colors("3")
    with pytest.raises(ValueError, match="n"):
        bone_colors(-1)
    with pytest.raises(ValueError, match="weights"):
        weight_colors([0.5, np.nan])


# ------------------------------------------------------------------------ camera
def test_camera_looks_at_its_target():
    camera = Camera(azimuth=35.0, elevation=20.0, distance=3.0, target=(1.0, 2.0, 3.0))
    right, up, back = camera.basis
    assert np.allclose(np.cross(right, up), back)
    assert np.allclose(camera.eye, camera.target + 3.0 * back)
    assert np.allclose(camera.project([[1.0, 2.0, 3.0]], 200, 100), [[100.0, 50.0]])
    above = camera.project([[1.0, 2.0, 3.0] + 0.1 * up], 200, 100)[0]
    assert above[1] < 50.0
    assert np.allclose(Camera(azimuth=0, elevation=0, distance=2).eye, [0.0, 0.0, 2.0])
    assert np.allclose(Camera(azimuth=90, elevation=0, distance=2).eye, [2.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="distance"):
        Camera(distance=0)
    with pytest.raises(ValueError, match="fov"):
        Camera(fov=180)


@pytest.mark.parametrize("fit", ["box", "sphere"])
def test_camera_frame_fits_the_box(fit):
    lower, upper = np.array([-1.0, 0.0, -0.2]), np.array([1.0, 1.8, 0.2])
    camera = Camera.frame(lower, upper, azimuth=30.0, elevation=15.0, aspect=1.5, fit=fit)
    corners = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (0.0, 1.8) for z in (-0.2, 0.2)])
    pixels = camera.project(corners, 300, 200)
    assert np.all(pixels >= 0) and np.all(pixels <= [300, 200])
    near, far = camera.clip_range
    depth = (corners - camera.eye) @ -camera.basis[2]
    assert near < depth.min() and depth.max() < far
    if fit == "box":  # tight: some corner lies on the margin's edge
        inset = (1 - 1 / 1.1) / 2 * np.array([300.0, 200.0])
        edges = np.concatenate([pixels.min(axis=0) - inset, [300.0, 200.0] - inset - pixels.max(axis=0)])
        assert np.isclose(edges.min(), 0.0, atol=1e-6)


def test_camera_orbit():
    camera = Camera(azimuth=170.0, elevation=80.0).orbit(20.0, 30.0)
    assert np.isclose(camera.azimuth, -170.0) and camera.elevation == 89.0


# ----------------------------------------------------------------------- files
def test_save_png_round_trips(tmp_path, renderer, tube):
    image = renderer.render(tube[0], background=(1, 1, 1, 0))
    path = save_png(image, tmp_path / "frame.png")
    assert np.array_equal(np.asarray(Image.open(path)), image)
    assert [p.name for p in tmp_path.iterdir()] == ["frame.png"]
    with pytest.raises(TypeError, match="uint8"):
        save_png(image.astype(float), tmp_path / "bad.png")
    with pytest.raises(FileNotFoundError):
        save_png(image, tmp_path / "missing" / "frame.png")


@pytest.mark.parametrize("suffix", [".png", ".jpg", ".pdf", ".svg"])
def test_save_figure_image(tmp_path, renderer, tube, suffix):
    image = renderer.render(tube[0], background=(1, 1, 1, 0))
    path = save_figure_image(image, tmp_path / f"figure{suffix}", dpi=300)
    assert path.stat().st_size > 1000
    if suffix in (".png", ".jpg"):
        with Image.open(path) as saved:
            assert saved.size == (256, 256)
            assert round(saved.info["dpi"][0]) == 300
    if suffix == ".jpg":
        assert np.asarray(Image.open(path))[0, 0].tolist() == [255, 255, 255]
    with pytest.raises(ValueError, match="unsupported"):
        save_figure_image(image, tmp_path / "figure.bmp")


def test_encode_image():
    image = np.zeros((4, 6, 4), np.uint8)
    assert encode_image(image).startswith(b"\x89PNG")
    assert encode_image(image, "jpeg").startswith(b"\xff\xd8")
    with pytest.raises(ValueError, match="format"):
        encode_image(image, "gif")


# ------------------------------------------------------------------ packaging
# ------------------------------------------------------- dual quaternion skinning
@pytest.fixture(scope="module")
def small_humanoid():
    """A 2,000-vertex humanoid and its skeleton (unbound)."""
    return models.humanoid(2000)


def twisted(skeleton: skinlab.Skeleton, bone: str, angle: float) -> skinlab.Pose:
    """``bone`` rotated by ``angle`` about its own axis (local Y)."""
    return bent(skeleton, bone, angle, axis=(0.0, 1.0, 0.0))


def test_dqs_shader_reuses_the_quaternion_functions():
    folder = Path(shader_dir())
    raw = (folder / "skinning_dqs.glsl").read_text(encoding="utf-8")
    assert '#include "quaternion.glsl"' in raw
    assert "vec4 multiplyQuaternions(" not in raw and "vec3 rotateVector(" not in raw
    assert "uniform vec4 boneReal[MAX_BONES];" in raw and "uniform vec4 boneDual[MAX_BONES];" in raw
    for name in ("skin.vert", "skin_feedback.vert"):
        source = load_shader(name, includes={"skinning.glsl": "skinning_dqs.glsl"})
        assert source.count("void skinVertexDqs(") == 1
        assert source.count("void skinAttributes(") == 1
        assert source.count("vec3 rotateVector(") == 1
        assert "void skinVertex(" not in source and "boneRotation" not in source


def test_dqs_uniform_arrays_hold_max_bones(renderer):
    def lengths(ctx):
        from skinlab.render.shaders import load_shader as load

        program = ctx.program(
            vertex_shader=load("skin_feedback.vert", includes={"skinning.glsl": "skinning_dqs.glsl"}),
            varyings=["out_position", "out_normal"],
        )
        result = (program["boneReal"].array_length, program["boneDual"].array_length)
        program.release()
        return result

    assert renderer.run_in_context(lengths) == (MAX_BONES, MAX_BONES)


@pytest.mark.parametrize("bones_per_vertex", [1, 2, 3, 4])
def test_skin_on_gpu_dqs_equals_numpy_dqs(renderer, small_humanoid, bones_per_vertex):
    mesh, skeleton = small_humanoid
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=bones_per_vertex)
    rng = np.random.default_rng(100 + bones_per_vertex)
    poses = [random_pose(skeleton, rng, spread=1.2) for _ in range(3)]
    poses.append(twisted(skeleton, "forearm_l", np.radians(250.0)))
    for pose in poses:
        gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, method="dqs")
        positions, normals = skinlab.skin(binding, pose, method="dqs")
        assert gpu_positions.dtype == np.float32 and gpu_positions.shape == positions.shape
        assert gpu_normals.dtype == np.float32 and gpu_normals.shape == normals.shape
        assert np.max(np.abs(gpu_positions - positions)) < 1e-5
        assert np.max(np.abs(gpu_normals - normals)) < 1e-4


@pytest.mark.parametrize("bones_per_vertex", [1, 4])
def test_skin_on_gpu_palette_equals_numpy_palette(renderer, small_humanoid, bones_per_vertex):
    mesh, skeleton = small_humanoid
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=bones_per_vertex)
    rng = np.random.default_rng(200 + bones_per_vertex)
    for pose in [random_pose(skeleton, rng, spread=1.2) for _ in range(3)]:
        gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, method="palette")
        positions, normals = skinlab.skin(binding, pose, method="palette")
        assert gpu_positions.dtype == np.float32 and gpu_positions.shape == positions.shape
        assert np.max(np.abs(gpu_positions - positions)) < 1e-5
        assert np.max(np.abs(gpu_normals - normals)) < 1e-4


def test_an_imported_rig_skins_alike_on_the_gpu_with_every_method(renderer):
    rig = skinlab.load_gltf(Path(skinlab.__file__).parent / "models" / "data" / "Fox.gltf")
    skeleton = rig.skeleton.copy()
    rig.animations["Run"].apply(skeleton, 0.4, loop=False)
    pose = skeleton.forward_kinematics()
    size = np.ptp(rig.mesh.positions, axis=0).max()
    for method in SKINNING_METHODS:
        gpu_positions, gpu_normals = renderer.skin_on_gpu(rig.binding, pose, method=method)
        positions, normals = skinlab.skin(rig.binding, pose, method=method)
        assert np.max(np.abs(gpu_positions - positions)) < 1e-6 * size
        assert np.max(np.abs(gpu_normals - normals)) < 1e-4


def test_skin_on_gpu_dqs_flips_antipodal_bones_into_one_hemisphere(renderer, small_humanoid):
    mesh, skeleton = small_humanoid
    binding = skinlab.bind(mesh, skeleton, bones_per_vertex=4)
    pose = twisted(skeleton, "forearm_l", np.radians(250.0))
    bones = bone_dual_quaternions(binding.bind_pose, pose)
    indices, weights = binding.bone_indices, binding.weights
    dots = np.sum(bones[indices, :4] * bones[indices[:, :1], :4], axis=2)
    mixed = np.any((dots < -0.5) & (weights > 0.05), axis=1)  # q and -q of nearby rotations meet here
    assert mixed.sum() >= 20

    unchecked = np.einsum("nk,nkd->nd", weights, bones[indices])  # the blend without the check
    naive = dual_quaternion_apply(unchecked[mixed], binding.mesh.positions[mixed])
    positions, normals = skinlab.skin(binding, pose, method="dqs")
    assert np.max(np.linalg.norm(naive - positions[mixed], axis=1)) > 0.01
    gpu_positions, gpu_normals = renderer.skin_on_gpu(binding, pose, method="dqs")
    assert np.max(np.abs(gpu_positions - positions)) < 1e-5
    assert np.max(np.abs(gpu_normals - normals)) < 1e-4


def silhouette_width(image: np.ndarray, row: int) -> int:
    """Pixels from the leftmost to the rightmost non-background pixel of one image row."""
    columns = np.nonzero(foreground(image)[row])[0]
    return int(columns[-1] - columns[0] + 1) if columns.size else 0


def test_dqs_render_keeps_a_twisted_tube_thick_where_lbs_collapses(renderer):
    mesh, skeleton = models.tube(n_bones=2, radius=0.25)
    binding = skinlab.bind(mesh, skeleton)
    camera = renderer.camera_for(binding, azimuth=0.0, elevation=0.0)  # looks along -Z, across the tube
    joint = skeleton.forward_kinematics().heads[1]
    row = int(camera.project(joint[None], 256, 256)[0, 1])
    edges = camera.project(joint + np.array([[-0.25, 0.0, 0.0], [0.25, 0.0, 0.0]]), 256, 256)[:, 0]
    pose = twisted(skeleton, "bone1", np.pi)
    rest = silhouette_width(renderer.render(binding, color="plain", camera=camera), row)
    lbs = silhouette_width(renderer.render(binding, pose, color="plain", camera=camera, method="lbs"), row)
    dqs = silhouette_width(renderer.render(binding, pose, color="plain", camera=camera, method="dqs"), row)
    assert abs(rest - (edges[1] - edges[0])) <= 3
    assert dqs >= 0.8 * rest
    assert lbs <= 0.2 * rest


def test_unknown_skinning_method_names_the_choices(renderer, tube):
    binding, _ = tube
    choices = r"unknown skinning method 'magic' .* \('lbs', 'dqs', 'palette'\)"
    with pytest.raises(ValueError, match=choices):
        renderer.render(binding, method="magic")
    with pytest.raises(ValueError, match=choices):
        renderer.skin_on_gpu(binding, method="magic")
