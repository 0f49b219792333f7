"""Grading the GLSL exercise: textual rules on the source without its comments, then the GPU check apart.

The answer comes back from its process as a string. Comments are stripped first (a comment
naming ``multiplyQuaternions`` is no use of it); then the source may hold no preprocessor
directive (``#define mul multiplyQuaternions``, ``#include``), call none of skinlab's own GLSL
functions, and define no function shaped like a quaternion product (``vec4 f(vec4, vec4)``:
a renamed product). What passes is compiled and run by the exercise's checker in a separate
process with a timeout (a loop in a shader must not hang the grader).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

CHECK_SECONDS = 60.0
"""Least wall-clock budget of the GPU check: its process imports skinlab and opens a GL context
(3-9 s on a loaded machine), which is the grader's time, not the answer's."""
_COMMENTS = re.compile(r"//[^\n]*|/\*.*?\*/", re.DOTALL)
_FUNCTION = re.compile(r"\b(vec[234]|float|int|bool|void|mat[234])\s+(\w+)\s*\(([^)]*)\)\s*\{")
_SCRIPT = """
import contextlib, io, json, sys
from skinlab.course.registry import EXERCISES
given = json.loads(sys.stdin.read())
exercise = EXERCISES[given["name"]]
report = io.StringIO()
with contextlib.redirect_stdout(report):
    passed = bool(exercise.checker(given["source"], seed=given["seed"], verbose=True))
print(json.dumps({"passed": passed, "report": report.getvalue()}))
"""


def strip_comments(source: str) -> str:
    """``source`` without its ``//`` and ``/* */`` comments (each block comment becomes a space)."""
    return _COMMENTS.sub(" ", source)


def skinlab_functions() -> set[str]:
    """The names of the functions skinlab's own shaders define (``multiplyQuaternions``, ...)."""
    from skinlab.render.renderer import shader_dir

    names = set()
    for path in Path(shader_dir()).glob("*"):
        if path.suffix in (".glsl", ".vert", ".frag"):
            names |= {match.group(2) for match in _FUNCTION.finditer(strip_comments(path.read_text()))}
    return names - {"main", "rotateVector"}


def textual_problem(source: str) -> str | None:
    """Why the GLSL ``source`` breaks the exercise's rules (comments ignored), or None."""
    code = strip_comments(source)
    if re.search(r"^\s*#", code, re.MULTILINE):
        return "preprocessor directives (#define, #include, ...) are not allowed in this answer"
    used = sorted(name for name in skinlab_functions() if re.search(rf"\b{name}\b", code))
    if used:
        return f"forbidden: the answer uses skinlab's GLSL function {used[0]}"
    for kind, name, parameters in _FUNCTION.findall(code):
        types = [p.split()[0] for p in parameters.split(",") if p.strip()]
        if kind == "vec4" and types == ["vec4", "vec4"]:
            return f"forbidden: {name}(vec4, vec4) -> vec4 is a quaternion product, which this exercise does without"
    return None


def check_glsl(exercise, source, seed: int, timeout: float) -> tuple[bool, str]:
    """Grade the GLSL answer ``source`` of ``exercise``: (passed, one-line reason).

    The GPU check gets ``timeout`` seconds, or :data:`CHECK_SECONDS` if that is more.
    """
    from skinlab.course.grading._grade import complaint

    if not isinstance(source, str):
        return False, f"expected the GLSL source as a str, got {type(source).__name__}"
    problem = textual_problem(source)
    if problem:
        return False, problem
    given = json.dumps({"name": exercise.name, "source": strip_comments(source), "seed": seed})
    timeout = max(timeout, CHECK_SECONDS)
    try:
        done = subprocess.run(
            [sys.executable, "-c", _SCRIPT], input=given, capture_output=True, text=True, timeout=timeout, check=False
        )
        result = json.loads(done.stdout.strip().splitlines()[-1])
    except subprocess.TimeoutExpired:
        return False, f"the shader check timed out after {timeout:g} s"
    except (ValueError, IndexError):
        return False, f"the shader check failed: {(done.stderr.strip().splitlines() or ['no output'])[-1]}"[:300]
    return result["passed"], "right" if result["passed"] else complaint(result["report"])
