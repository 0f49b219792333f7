"""Import time of skinlab and of its lazily loaded layers, each in a fresh interpreter.

``import skinlab`` should cost little more than its two dependencies (numpy and scipy's
sparse matrices); the renderer, the widgets and the course load on first use. Each row is the
median wall time of a fresh ``python -c`` over several runs, beside the same measurement of
``import numpy, scipy.sparse`` (the floor) in this run.

Run: ``.venv/bin/python benchmarks/bench_import.py``.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

RUNS = 9

STATEMENTS = {
    "numpy + scipy.sparse (the floor)": "import numpy, scipy.sparse",
    "import skinlab": "import skinlab",
    "skinlab.Renderer (render layer)": "import skinlab; skinlab.Renderer",
    "import skinlab.ui (ipywidgets, pythreejs)": "import skinlab.ui",
    "import skinlab.course.registry (matplotlib)": "import skinlab.course.registry",
}

HEAVY = ("ipywidgets", "pythreejs", "matplotlib", "moderngl")


def fresh_ms(statement: str) -> tuple[float, list[str]]:
    """Median ms of ``statement`` in a fresh interpreter, and the heavy packages it loaded."""
    probe = (
        "import json, sys, time\n"
        "start = time.perf_counter()\n"
        f"{statement}\n"
        "elapsed = time.perf_counter() - start\n"
        f"print(json.dumps([elapsed, [m for m in {HEAVY!r} if m in sys.modules]]))\n"
    )
    times, loaded = [], []
    for _ in range(RUNS):
        out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
        elapsed, loaded = json.loads(out)
        times.append(elapsed * 1e3)
    return float(np.median(times)), loaded


def main() -> None:
    """Print one row per statement: median ms, ratio to the numpy + scipy floor, heavy packages."""
    rows = {name: fresh_ms(statement) for name, statement in STATEMENTS.items()}
    floor = rows["numpy + scipy.sparse (the floor)"][0]
    print(f"import times, median of {RUNS} fresh interpreters ({sys.executable})")
    print(f"{'what':<46} {'ms':>8} {'x floor':>8}  heavy packages loaded")
    for name, (ms, loaded) in rows.items():
        print(f"{name:<46} {ms:8.1f} {ms / floor:8.2f}  {', '.join(loaded) or '-'}")


if __name__ == "__main__":
    main()
