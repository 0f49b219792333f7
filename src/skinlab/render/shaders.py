"""The GLSL shader loader: ``#include``, ``#define`` and ``#line``, so errors name the real file.

skinlab's shaders live in the top-level ``shaders/`` folder of the checkout, shipped in the
wheel as ``skinlab/shaders`` (:func:`shader_dir`). :func:`load_shader` expands a file's
``#include "file"`` lines and puts ``#line`` directives around every included text, with one
source-string number per file, so the line numbers a GLSL compiler reports are the files' own.
``includes`` puts another file in an included file's place: that is how one ``skin.vert`` is
compiled for every skinning method (:mod:`skinlab.render.methods`).
:func:`compile_program` compiles a program from such files and rewrites the compiler's
``string:line(column)`` locations into ``file:line(column)``. On drivers with
``GL_ARB_shading_language_include`` (Mesa has it) the ``#line`` directives carry the file
names themselves; elsewhere they carry numbers, which the error message maps back.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from skinlab.core.validation import check_instance
from skinlab.render.uniforms import MAX_BONES

__all__ = [
    "ShaderError",
    "ShaderSource",
    "compile_compute",
    "compile_program",
    "load_shader",
    "load_source",
    "shader_dir",
]

_INCLUDE = re.compile(r'^[ \t]*#include[ \t]+"([^"]+)"[ \t]*$', re.MULTILINE)
_VERSION = re.compile(r"^[ \t]*#version[^\n]*\n", re.MULTILINE)
_NUMBERED = re.compile(r"\b(\d+):(\d+)\((\d+)\)")
_NAMED = re.compile(r'"([^"\n]+)":(\d+)\((\d+)\)')
_INCLUDE_EXTENSION = "GL_ARB_shading_language_include"
_UNNAMEABLE = re.compile(r"[^\w./]")  # what Mesa refuses in a #line "name" (e.g. '-', ' ')


class ShaderError(RuntimeError):
    """A GLSL program failed to compile or link; the message names each error's file and line."""


@dataclass(frozen=True)
class ShaderSource:
    """One shader's GLSL text, ready to compile, and the files its ``#line`` directives number.

    Attributes
    ----------
    text : str
        The expanded source.
    files : dict of int to str
        Source-string number -> file name (the main file and every included file).
    """

    text: str
    files: dict


def shader_dir():
    """The folder holding skinlab's GLSL sources.

    Returns
    -------
    importlib.resources.abc.Traversable or pathlib.Path
        ``skinlab/shaders`` inside an installed wheel, else the top-level ``shaders/`` of
        the source checkout (editable install).
    """
    packaged = resources.files("skinlab") / "shaders"
    if packaged.is_dir():
        return packaged
    checkout = Path(__file__).resolve().parents[3] / "shaders"
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(
        f"skinlab's shaders are missing: looked in {packaged} (installed wheel) and {checkout} "
        "(source checkout); reinstall skinlab"
    )


def load_source(
    name: str,
    defines: dict | None = None,
    folder=None,
    first_string: int = 0,
    named_lines: bool = False,
    includes: dict | None = None,
) -> ShaderSource:
    """Expand one shader file into compilable GLSL, numbering every file for ``#line``.

    ``#include "file"`` lines are replaced by that file's text (recursively; a file is
    included at most once, so one included a second time, even in another ``#ifdef``
    branch, is skipped: include shared files before conditional blocks). Each included text
    is preceded by ``#line 1 k`` (``k`` the file's source-string number) and followed by a
    ``#line`` back to the including file's next line. ``#define`` lines for ``defines`` are
    inserted right after ``#version``, then a ``#line`` that restores the main file's numbering.
    ``MAX_BONES`` is always defined, from :data:`skinlab.render.uniforms.MAX_BONES`.

    Parameters
    ----------
    name : str
        File name in ``folder``, e.g. ``"skin.vert"``.
    defines : dict, optional
        Extra preprocessor definitions ``{name: value}``.
    folder : str or os.PathLike or importlib.resources.abc.Traversable, optional
        Where the files are; default :func:`shader_dir`.
    first_string : int
        Source-string number of ``name``; included files get the following numbers (give
        the stages of one program disjoint numbers so an error location is unambiguous).
    named_lines : bool
        Write ``#line n "file"`` (needs ``GL_ARB_shading_language_include``, which the
        source then requires) instead of ``#line n k`` (Mesa reports every numbered string as
        0). Characters other than letters, digits, ``_``, ``.`` and ``/`` are written as ``_``
        there (Mesa refuses e.g. ``-``); :func:`compile_program` maps them back.
    includes : dict, optional
        ``{included name: replacement}``: every ``#include "name"`` reads the replacement
        instead, a file name in ``folder`` or an ``os.PathLike`` anywhere (named by its full
        path in ``#line`` and error messages; the files it includes are looked up in ``folder``).

    Returns
    -------
    ShaderSource

    Raises
    ------
    FileNotFoundError
        ``name`` or an included file does not exist.
    ValueError
        ``name`` has no ``#version`` line, or files include each other in a cycle.
    """
    check_instance(name, "name", str)
    folder = shader_dir() if folder is None else folder
    folder = Path(folder) if isinstance(folder, str) else folder
    includes = includes or {}
    files: dict[int, str] = {}
    numbers: dict[str, int] = {}

    def marker(line: int, file: str) -> str:
        return f'#line {line} "{_line_name(file)}"' if named_lines else f"#line {line} {numbers[file]}"

    def located(file) -> tuple[str, object]:
        """(the name ``#line`` and messages use, the path to read) of a file name or path."""
        if isinstance(file, os.PathLike):
            label, path, where = os.fspath(file), Path(file), ""
        else:
            label, path, where = file, folder / file, f" in {folder}"
        if not path.is_file():
            raise FileNotFoundError(f"shader {label!r} not found{where}")
        return label, path

    def expand(file: str, path, stack: tuple[str, ...]) -> str:
        numbers[file] = first_string + len(files)
        files[numbers[file]] = file
        text = path.read_text(encoding="utf-8")

        def include(match: re.Match) -> str:
            child, child_path = located(includes.get(match.group(1), match.group(1)))
            if child in stack or child == file:
                raise ValueError(f"shader {file!r}: #include {child!r} forms a cycle ({' -> '.join((*stack, file))})")
            if child in numbers:
                return ""
            line = text.count("\n", 0, match.start()) + 1
            body = expand(child, child_path, (*stack, file))
            if not body.endswith("\n"):
                body += "\n"
            return f"{marker(1, child)}\n{body}{marker(line + 1, file)}"

        return _INCLUDE.sub(include, text)

    source = expand(*located(name), ())
    match = _VERSION.search(source)
    if match is None:
        raise ValueError(f"shader {name!r} has no #version line")
    macros = {"MAX_BONES": MAX_BONES, **(defines or {})}
    block = "".join(f"#define {key} {value}\n" for key, value in macros.items())
    if named_lines:
        block = f"#extension {_INCLUDE_EXTENSION} : require\n" + block
    version_line = source.count("\n", 0, match.end())
    head = source[: match.end()] + block + marker(version_line + 1, name) + "\n"
    return ShaderSource(head + source[match.end() :], files)


def load_shader(name: str, defines: dict | None = None, folder=None, includes: dict | None = None) -> str:
    """GLSL source of one shader file, ready to compile: :func:`load_source`'s text.

    Parameters
    ----------
    name, defines, folder, includes
        As for :func:`load_source`; ``includes`` is e.g. a skinning method's
        :attr:`skinlab.render.methods.GpuMethod.includes`.

    Returns
    -------
    str
        The expanded text, with ``#line`` directives numbering the main file 0 and the
        included files 1, 2, ... in the order they are first included.
    """
    return load_source(name, defines, folder, includes=includes).text


def compile_program(
    ctx,
    vertex: str,
    fragment: str | None = None,
    defines: dict | None = None,
    varyings=(),
    folder=None,
    includes: dict | None = None,
):
    """Compile a moderngl program from shader files; compile errors name the real file and line.

    Parameters
    ----------
    ctx : moderngl.Context
        Used on the thread that owns it.
    vertex : str
        Vertex shader file name, e.g. ``"skin.vert"``.
    fragment : str, optional
        Fragment shader file name; None for a transform feedback program.
    defines : dict, optional
        Preprocessor definitions for both stages.
    varyings : sequence of str
        Outputs captured by transform feedback (captured into separate buffers).
    folder : str or os.PathLike, optional
        Default :func:`shader_dir`.
    includes : dict, optional
        Included files replaced by others in both stages (:func:`load_source`).

    Returns
    -------
    moderngl.Program

    Raises
    ------
    ShaderError
        The driver's message with every ``string:line(column)`` written as ``file:line(column)``.
    """
    named = _INCLUDE_EXTENSION in ctx.extensions
    vertex_source = load_source(vertex, defines, folder, named_lines=named, includes=includes)
    files = dict(vertex_source.files)
    kwargs = {"vertex_shader": vertex_source.text}
    if fragment is not None:
        fragment_source = load_source(
            fragment, defines, folder, first_string=len(files), named_lines=named, includes=includes
        )
        files.update(fragment_source.files)
        kwargs["fragment_shader"] = fragment_source.text
    if varyings:
        kwargs.update(varyings=list(varyings), varyings_capture_mode="separate")
    import moderngl

    try:
        return ctx.program(**kwargs)
    except moderngl.Error as exc:
        raise ShaderError(_name_files(str(exc), files)) from None


def compile_compute(ctx, name: str, defines: dict | None = None, folder=None, includes: dict | None = None):
    """Compile a moderngl compute shader (OpenGL 4.3) from a file; errors name the real file and line.

    Parameters
    ----------
    ctx : moderngl.Context
        Used on the thread that owns it; needs OpenGL 4.3 (llvmpipe has 4.5).
    name : str
        Compute shader file name, e.g. ``"skin_compute.comp"``.
    defines, folder, includes
        As in :func:`compile_program`.

    Returns
    -------
    moderngl.ComputeShader

    Raises
    ------
    ShaderError
        The driver's message with every ``string:line(column)`` written as ``file:line(column)``.
    """
    source = load_source(name, defines, folder, named_lines=_INCLUDE_EXTENSION in ctx.extensions, includes=includes)
    import moderngl

    try:
        return ctx.compute_shader(source.text)
    except moderngl.Error as exc:
        raise ShaderError(_name_files(str(exc), dict(source.files))) from None


def _line_name(file: str) -> str:
    """``file`` as a ``#line n "name"`` may spell it on Mesa."""
    return _UNNAMEABLE.sub("_", file)


def _name_files(message: str, files: dict) -> str:
    """``message`` with numbered (``3:12(5)``) and quoted (``"a.glsl":12(5)``) locations as ``file:12(5)``."""
    named = {_line_name(file): file for file in files.values()}
    message = _NAMED.sub(lambda m: f"{named.get(m.group(1), m.group(1))}:{m.group(2)}({m.group(3)})", message)
    return _NUMBERED.sub(lambda m: f"{files.get(int(m.group(1)), m.group(1))}:{m.group(2)}({m.group(3)})", message)
