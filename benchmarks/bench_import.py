"""Import time of skinlab and of its lazily loaded layers, each in a fresh interpreter.

``import skinlab`` should cost little more than its two dependencies (numpy and scipy's
sparse matrices): issue 21's target is at most :data:`TARGET_RATIO` times ``import numpy,
scipy.sparse`` in the same run. The renderer, the widgets and the course load on first use.

Each statement runs in a fresh ``python -c``, in rounds (one run of every statement per round,
so a spell of load on the shared machine slows a round's statements alike); a row is the median
wall time over the rounds and the median of the per-round ratios to the floor,
``import numpy, scipy.sparse``. The last line is the verdict on the target.

The interpreters may write and read the bytecode cache (``PYTHONDONTWRITEBYTECODE`` is dropped
from their environment) and one untimed round goes first, so skinlab's modules load from
``__pycache__`` as numpy's and scipy's do from their install, and as they do for anyone after
the first import; with the variable set, compiling skinlab's sources every time doubled its cost.

Run: ``.venv/bin/python benchmarks/bench_import.py``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _timing import verdict  # noqa: E402

RUNS = 9
TARGET_RATIO = 1.5
"""``import skinlab`` may take at most this many times ``import numpy, scipy.sparse``."""

FLOOR = "numpy + scipy.sparse (the floor)"
STATEMENTS = {
    FLOOR: "import numpy, scipy.sparse",
    "import skinlab": "import skinlab",
    "skinlab.Renderer (render layer)": "import skinlab; skinlab.Renderer",
    "import skinlab.ui (ipywidgets, pythreejs)": "import skinlab.ui",
    "import skinlab.course.registry (matplotlib)": "import skinlab.course.registry",
}

HEAVY = ("ipywidgets", "pythreejs", "matplotlib", "moderngl")

_ENV = {key: value for key, value in os.environ.items() if key != "PYTHONDONTWRITEBYTECODE"}
"""The interpreters' environment: the bytecode cache on, as it is by default."""


def fresh_run(statement: str) -> tuple[float, list[str]]:
    """Wall ms of ``statement`` in a fresh interpreter, and the heavy packages it loaded."""
    probe = (
        "import json, sys, time\n"
        "start = time.perf_counter()\n"
        f"{statement}\n"
        "elapsed = time.perf_counter() - start\n"
        f"print(json.dumps([elapsed, [m for m in {HEAVY!r} if m in sys.modules]]))\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, env=_ENV).stdout
    elapsed, loaded = json.loads(out)
    return elapsed * 1e3, loaded


def measure(statements: dict = STATEMENTS, runs: int = RUNS) -> dict:
    """``{name: (median ms, median ratio to the floor, heavy packages loaded)}`` over ``runs``
    rounds of every statement in a fresh interpreter; ``statements`` must hold :data:`FLOOR`."""
    for statement in statements.values():
        fresh_run(statement)
    times = np.empty((runs, len(statements)))
    loaded = {}
    for r in range(runs):
        for k, (name, statement) in enumerate(statements.items()):
            times[r, k], loaded[name] = fresh_run(statement)
    ratios = times / times[:, [list(statements).index(FLOOR)]]
    return {
        name: (float(np.median(times[:, k])), float(np.median(ratios[:, k])), loaded[name])
        for k, name in enumerate(statements)
    }


def main() -> None:
    """Print one row per statement (median ms, ratio to the floor, heavy packages), then the verdict."""
    rows = measure()
    print(f"import times, medians of {RUNS} rounds of fresh interpreters ({sys.executable})")
    print(f"{'what':<46} {'ms':>8} {'x floor':>8}  heavy packages loaded")
    for name, (ms, ratio, loaded) in rows.items():
        print(f"{name:<46} {ms:8.1f} {ratio:8.2f}  {', '.join(loaded) or '-'}")
    ratio = rows["import skinlab"][1]
    print(
        f"import skinlab: {ratio:.2f}x import numpy, scipy.sparse (target <= {TARGET_RATIO}x): "
        f"{verdict(ratio, TARGET_RATIO)}"
    )


if __name__ == "__main__":
    main()
