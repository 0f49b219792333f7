"""House rules that a reviewer would otherwise have to check by eye."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_tests_never_assert_with_a_message_tuple():
    """`assert x, msg` hides the compared values; use pytest's plain assert or pytest.fail."""
    offenders = []
    for path in sorted((ROOT / "tests").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Assert) and node.msg is not None:
                offenders.append(f"{path.name}:{node.lineno}")
    assert offenders == []


def test_every_public_function_has_a_docstring():
    missing = []
    for path in sorted((ROOT / "src" / "skinlab").rglob("*.py")):
        if any(part.startswith("_") and part != "__init__.py" for part in path.relative_to(ROOT / "src").parts):
            continue
        tree = ast.parse(path.read_text(), str(path))
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
                if ast.get_docstring(node) is None:
                    missing.append(f"{path.relative_to(ROOT)}:{node.name}")
    assert missing == []
