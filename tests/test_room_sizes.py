"""Small rooms: no function of skinlab is over 60 lines of code or McCabe 15.

Lines of code are a function's lines that are neither blank, a comment, nor its docstring;
McCabe's number is counted as ruff's C901 counts it (``ruff check`` enforces the same limit).
"""

import ast
import textwrap
from pathlib import Path

import pytest

import skinlab

PACKAGE = Path(skinlab.__file__).parent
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
    """``(qualified name, lines of code, McCabe)`` of every function and method in ``source``."""
    tree = ast.parse(source)
    lines = source.splitlines()

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield prefix + child.name, _code_lines(child, lines), _complexity(child)
                yield from visit(child, f"{prefix}{child.name}.")
            elif isinstance(child, ast.ClassDef):
                yield from visit(child, f"{prefix}{child.name}.")
            else:
                yield from visit(child, prefix)

    yield from visit(tree, "")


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


def test_functions_are_named_by_their_class_and_enclosing_function():
    source = textwrap.dedent(
        """
        class A:
            def m(self):
                def inner():
                    pass
        def g():
            pass
        """
    )
    assert [name for name, _, _ in _functions(source)] == ["A.m", "A.m.inner", "g"]


MODULES = sorted(PACKAGE.rglob("*.py"))


@pytest.mark.parametrize("module", MODULES, ids=lambda path: path.relative_to(PACKAGE).as_posix())
def test_no_function_is_over_60_lines_of_code_or_mccabe_15(module):
    too_big = [
        (name, lines, complexity)
        for name, lines, complexity in _functions(module.read_text(encoding="utf-8"))
        if lines > MAX_LINES or complexity > MAX_COMPLEXITY
    ]
    assert too_big == []
