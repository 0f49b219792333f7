"""The glTF reader and writer stay small rooms: no function over 60 lines of code or McCabe 15."""

import ast
import textwrap
from pathlib import Path

import pytest

import skinlab.formats.gltf

PACKAGE = Path(skinlab.formats.gltf.__file__).parent
MAX_LINES = 60
MAX_COMPLEXITY = 15
_BRANCHES = (ast.If, ast.For, ast.AsyncFor, ast.While, ast.ExceptHandler, ast.match_case)


def _complexity(function: ast.AST) -> int:
    """McCabe's number as ruff's C901 counts it: one plus every statement that branches
    (``if``/``elif``, a loop and its ``else``, ``except``, ``case``), nested functions included
    (each one more)."""
    count = 1
    for node in ast.walk(function):
        if isinstance(node, _BRANCHES):
            count += 1 + bool(isinstance(node, (ast.For, ast.AsyncFor, ast.While)) and node.orelse)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) and node is not function:
            count += 1
    return count


def _code_lines(function: ast.AST, lines: list) -> int:
    """Lines of ``function`` that are neither blank, a comment, nor its docstring."""
    skipped = set()
    body = function.body
    if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
        skipped = set(range(body[0].lineno, body[0].end_lineno + 1))
    code = [
        lines[n - 1].strip()
        for n in range(function.lineno, function.end_lineno + 1)
        if n not in skipped and lines[n - 1].strip()
    ]
    return sum(1 for line in code if not line.startswith("#"))


def _functions(source: str):
    tree = ast.parse(source)
    lines = source.splitlines()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node.name, _code_lines(node, lines), _complexity(node)


def test_the_measures_count_what_they_say():
    source = textwrap.dedent(
        '''
        def f(a, b):
            """Doc
            string."""
            # a comment

            if a and b or a:
                return [x for x in a if x]
            for x in b:
                try:
                    pass
                except ValueError:
                    return 1 if x else 2
            while a:
                a -= 1
        '''
    )
    ((name, lines, complexity),) = _functions(source)
    assert (name, lines, complexity) == ("f", 10, 1 + 4)  # if, for, except, while


@pytest.mark.parametrize("module", sorted(PACKAGE.glob("*.py")), ids=lambda path: path.name)
def test_no_function_is_over_60_lines_of_code_or_mccabe_15(module):
    too_big = [
        (name, lines, complexity)
        for name, lines, complexity in _functions(module.read_text(encoding="utf-8"))
        if lines > MAX_LINES or complexity > MAX_COMPLEXITY
    ]
    assert too_big == []
