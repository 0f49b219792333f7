"""The GLSL sources and their loader: every file compiles, includes and #line numbering, errors naming the file
and line, one skinning method per program."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import pytest

from skinlab.render.shaders import ShaderError, compile_program, load_shader, load_source, shader_dir
from skinlab.render.uniforms import MAX_BONES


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
