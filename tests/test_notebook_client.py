"""tests/notebook_client.py's slicing: which names a cell binds and reads, and which cells a cell needs."""

import nbformat
import pytest
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

from notebook_client import cell_names, needed_cells


@pytest.mark.parametrize(
    ("source", "binds", "reads"),
    [
        ("x = y + 1", {"x"}, {"y"}),
        ("%matplotlib inline\nimport numpy as np\nfrom a.b import c as d", {"np", "d"}, {"get_ipython"}),
        ("def f(a):\n    b = a + g\n    return np.sum(b)", {"f"}, {"g", "np"}),
        ("mesh.flag = True\ncache[0] = 1\nprint(mesh)", {"mesh", "cache"}, {"mesh", "cache", "print"}),
        ("total = [v * k for v in values]", {"total"}, {"values", "k"}),
        ("class A:\n    size = n\n", {"A"}, {"n"}),
        ("def f():\n    global hits\n    hits = 1", {"f", "hits"}, set()),
    ],
    ids=["assignment", "magic and imports", "function globals", "changes", "comprehension", "class", "global"],
)
def test_cell_names_are_the_top_level_names_bound_and_read(source, binds, reads):
    assert cell_names(source) == (binds, reads)


def _notebook(*sources):
    return new_notebook(cells=[new_markdown_cell("# title"), *(new_code_cell(s) for s in sources)])


def test_a_cell_keeps_what_it_reads_transitively_and_nothing_else():
    nb = _notebook(
        "import numpy as np\nimport slow_module",
        "scale = 2.0",
        "picture = slow_module.render()",
        "def double(v):\n    return scale * np.asarray(v)",
        "check(double)",
    )
    cut = needed_cells(nb, lambda cell: cell.source.startswith("check("))
    assert [c.source for c in cut.cells] == [nb.cells[i].source for i in (0, 1, 2, 4, 5)]
    assert len(nb.cells) == 6 and cut.cells[1] is not nb.cells[1]
    nbformat.validate(cut)


def test_a_later_binding_is_not_needed_and_a_change_is():
    nb = _notebook("x = 1", "check(x)", "x = 2", "x.flag = 3", "unrelated = 4")
    cut = needed_cells(nb, lambda cell: cell.source == "check(x)")
    assert [c.source for c in cut.cells if c.cell_type == "code"] == ["x = 1", "check(x)"]
    changed = needed_cells(nb, lambda cell: cell.source == "unrelated = 4")
    assert [c.source for c in changed.cells if c.cell_type == "code"] == ["unrelated = 4"]
    both = needed_cells(_notebook("x = []", "x.append(1)", "x[0] = 2", "check(x)"), lambda c: c.source == "check(x)")
    assert [c.source for c in both.cells if c.cell_type == "code"] == ["x = []", "x[0] = 2", "check(x)"]
