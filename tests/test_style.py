"""House rules that a reviewer would otherwise have to check by eye."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_tests_never_assert_with_a_message_tuple():
    """`assert x, msg` hides the compared values; use pytest's plain assert or pytest.fail."""
    offenders = []
    for path in sorted((ROOT / "tests").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Assert) and node.msg is not None:
                offenders.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert offenders == []


def test_test_file_names_are_unique_across_the_layer_folders():
    """Test folders have no ``__init__.py``: pytest imports test files by their base name."""
    names = [path.name for path in (ROOT / "tests").rglob("test_*.py")]
    assert sorted({name for name in names if names.count(name) > 1}) == []
