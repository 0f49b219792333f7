"""What nbgrader costs in ``make assignments`` and in the autograde test (tools/assignments.py).

1. Converting the whole course: ``tools/assignments.py`` (nbgrader's Python API, one
   ``generate_assignment`` over every assignment, in a fresh interpreter) against the same
   ``source/`` released by one ``nbgrader generate_assignment NAME`` command per notebook, as
   the tool did before. Alternated runs, medians, the ratio.
2. Grading one notebook: nbgrader's ``autograde`` of its completed copy (in this process; it
   runs no notebook, only each answer cell alone in a grading subprocess,
   tools/isolated_autograde.py) against executing the same notebook with nbclient (the
   notebook tests' client), alternated. The CPU seconds (this process, the kernel, the grading
   subprocesses) change less with other work on the machine than the wall time.

Run: ``.venv/bin/python benchmarks/bench_assignments.py [NOTEBOOK]`` (default ``00_start_here``).
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbformat
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RUNS = 3

sys.path.insert(0, str(ROOT / "tests"))
from notebook_client import SlicedPollingClient  # noqa: E402

_spec = importlib.util.spec_from_file_location("assignments", ROOT / "tools" / "assignments.py")
assignments = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(assignments)


def convert_in_process(out: Path) -> None:
    """The whole course, as ``make assignments`` converts it."""
    subprocess.run([sys.executable, str(ROOT / "tools" / "assignments.py"), str(out)], check=True, capture_output=True)


def convert_per_notebook(out: Path) -> None:
    """The same ``source/``, released by one ``nbgrader generate_assignment`` command per notebook."""
    out.mkdir()
    (out / "nbgrader_config.py").write_text(assignments.course_config())
    shutil.copy(ROOT / "tools" / "isolated_autograde.py", out / "isolated_autograde.py")
    env = dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")]))
    for path in sorted(assignments.NOTEBOOKS.glob("*.ipynb")):
        folder = out / "source" / path.stem
        folder.mkdir(parents=True)
        nbformat.write(assignments.source_notebook(path), folder / path.name)
        command = [sys.executable, "-m", "nbgrader", "generate_assignment", path.stem, "--force"]
        subprocess.run(command, cwd=out, env=env, check=True, capture_output=True)


def cpu_seconds() -> float:
    """Processor time of this process and of its finished children (the kernels)."""
    times = os.times()
    return times.user + times.system + times.children_user + times.children_system


def main(notebook: str) -> None:
    """Print both comparisons."""
    with tempfile.TemporaryDirectory() as scratch:
        scratch = Path(scratch)
        ways = {
            "one nbgrader command per notebook": convert_per_notebook,
            "one process (make assignments)": convert_in_process,
        }
        seconds = {label: [] for label in ways}
        for run in range(RUNS):
            for number, (label, convert) in enumerate(ways.items()):
                started = time.perf_counter()
                convert(scratch / f"convert_{number}_{run}")
                seconds[label].append(time.perf_counter() - started)
        old, new = (float(np.median(times)) for times in seconds.values())
        print(f"convert the course ({len(list(assignments.NOTEBOOKS.glob('*.ipynb')))} notebooks), medians of {RUNS}:")
        for label, times in seconds.items():
            runs = ", ".join(f"{t:.1f}" for t in times)
            print(f"  {label:34} {np.median(times):7.1f} s  (runs {runs})")
        print(f"  ratio {old / new:.1f}x")

        course = scratch / "course"
        assignments.make_assignments(course, [notebook])
        release, source = (course / kind / notebook / f"{notebook}.ipynb" for kind in ("release", "source"))
        completed = scratch / f"{notebook}.ipynb"
        nbformat.write(assignments.completed_notebook(release, source), completed)
        wall = {"nbclient": [], "autograde": []}
        cpu = {"nbclient": [], "autograde": []}
        for run in range(RUNS):
            nb = nbformat.read(completed, as_version=4)
            client = SlicedPollingClient(
                nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(scratch)}}
            )
            started, used = time.perf_counter(), cpu_seconds()
            client.execute()
            wall["nbclient"].append(time.perf_counter() - started)
            cpu["nbclient"].append(cpu_seconds() - used)
            handed_in = course / "submitted" / f"student{run}" / notebook
            handed_in.mkdir(parents=True)
            shutil.copy(completed, handed_in / f"{notebook}.ipynb")
            started, used = time.perf_counter(), cpu_seconds()
            graded = assignments.autograde(course, f"student{run}")[f"student{run}"][notebook]
            wall["autograde"].append(time.perf_counter() - started)
            cpu["autograde"].append(cpu_seconds() - used)
            lost = {k: v for k, v in graded["cells"].items() if k.endswith("-check") and v[0] != v[1]}
            if lost:
                raise RuntimeError(f"the completed {notebook} lost points: {lost}")
        print(f"grade {notebook}, medians of {RUNS} alternated runs:")
        for label in ("nbclient", "autograde"):
            print(f"  {label:9}  {np.median(wall[label]):6.1f} s wall  {np.median(cpu[label]):6.1f} s CPU")
        ratio = np.median(wall["autograde"]) / np.median(wall["nbclient"])
        cpu_ratio = np.median(cpu["autograde"]) / np.median(cpu["nbclient"])
        print(f"  autograde / nbclient: {ratio:.2f}x wall, {cpu_ratio:.2f}x CPU")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "00_start_here")
