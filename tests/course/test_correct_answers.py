"""The notebook's checkers accept every correct-but-unusual answer of tests/course/answers_catalogue.py.

Each answer runs as a notebook cell runs it (a fresh ``__main__`` namespace) and goes through the
guarded checker the notebook calls, so an allowed package function (``quat.multiply`` in 2.2)
really is allowed and a float32 result really is compared at float32 precision.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from answers_catalogue import CORRECT_ANSWERS, answer

from skinlab.course import registry

CASES = [(name, label, source) for name, answers in CORRECT_ANSWERS.items() for label, source in answers]
NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


def test_the_catalogue_covers_every_exercise():
    assert set(CORRECT_ANSWERS) == set(registry.EXERCISES)


@pytest.mark.parametrize(("name", "label", "source"), CASES, ids=[f"{n}-{label}" for n, label, _ in CASES])
def test_a_correct_answer_passes_the_notebooks_checker(name, label, source, capsys):
    verdict = registry.EXERCISES[name].checker(answer(name, source))
    out = capsys.readouterr().out
    if verdict is not True:
        pytest.fail(out)
    assert out.startswith(f"✓ {name}")
    if "float32" in label and name != "pack_bone_uniforms" and "compared at float32 precision" not in out:
        pytest.fail(f"a float32 answer is compared at float32 precision (5.1 asks for float32): {out}")


FLOAT32 = [(name, label, source) for name, label, source in CASES if "float32" in label]


def test_float32_answers_that_the_old_tolerance_rejected_are_counted():
    # the review counted float32 rejections in 7 exercises; the catalogue has a float32 answer in many more
    assert len({name for name, _, _ in FLOAT32}) >= 20


def test_a_wrong_float32_answer_is_still_rejected_with_the_hint(capsys):
    wrong = answer(
        "radians", "import numpy as np\n\ndef radians(d):\n    return np.float32(d) * np.float32(3.14) / 180\n"
    )
    assert registry.EXERCISES["radians"].checker(wrong) is False
    out = capsys.readouterr().out
    assert "differs" in out and "hint: your result is float32" in out


def test_a_difference_hidden_by_rounding_is_shown(capsys):
    near = answer("normalize", "import numpy as np\n\ndef normalize(v):\n    return v / np.sqrt(v @ v) * (1 + 3e-5)\n")
    assert registry.EXERCISES["normalize"].checker(near) is False
    assert "beyond the rounding shown" in capsys.readouterr().out


def _solution_cells():
    """Every folded solution cell of every notebook: (notebook, exercise name, source)."""
    found = []
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        for cell in json.loads(path.read_text())["cells"]:
            source = "".join(cell["source"])
            called = re.search(r"\.check_(\w+)\(", source)
            if "solution" in cell.get("metadata", {}).get("tags", []) and called:
                found.append((path.stem[:2], called.group(1), source[: called.start()].rsplit("\n", 1)[0]))
    return found


SOLUTIONS = _solution_cells()
PRELUDE = "import math\nimport numpy as np\nfrom skinlab import quaternion as quat\n"


def test_every_exercise_has_a_solution_cell():
    assert {name for _, name, _ in SOLUTIONS} == set(registry.EXERCISES)


@pytest.mark.parametrize(("notebook", "name", "source"), SOLUTIONS, ids=[f"{nb}-{n}" for nb, n, _ in SOLUTIONS])
def test_each_notebooks_own_solution_passes(notebook, name, source, capsys):
    helpers = {
        "rotate_vector": "\n".join(s for _, n, s in SOLUTIONS if n == "quaternion_product"),
    }
    code = PRELUDE + helpers.get(name, "") + "\n" + source
    if registry.EXERCISES[name].checker(answer(name, code)) is not True:
        pytest.fail(capsys.readouterr().out)


def test_a_float64_answer_right_only_to_float32_precision_passes_with_a_note(capsys):
    near = answer("normalize", "import numpy as np\n\ndef normalize(v):\n    return v / np.sqrt(v @ v) * (1 + 3e-7)\n")
    assert registry.EXERCISES["normalize"].checker(near) is True
    assert "only to float32 precision" in capsys.readouterr().out
