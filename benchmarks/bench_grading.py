"""What ``skinlab grade`` costs: one student's whole course, every notebook completed, graded in isolation.

The course notebooks are completed as a student who solved everything would hand them in
(:func:`completed_course`: each exercise cell holds its solution), then graded one by one with
:func:`skinlab.course.grading.grade_notebook`, which starts a fresh process per exercise. For
each notebook the benchmark prints the wall time and the CPU time of the grader and of its
finished children (the answers' processes and the GLSL check's), the total, whether the total
CPU stays under the target of 60 s, and the wall time projected for 200 students on two cores
(the CPU total times 200 / 2: grading is CPU-bound and students grade independently). CPU
seconds, unlike the wall time, hardly change with other work on the machine.

Run: ``.venv/bin/python benchmarks/bench_grading.py [--rounds N]`` (default 1 round; with more,
the medians per notebook).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

from skinlab.course.grading import grade_notebook

ROOT = Path(__file__).resolve().parents[1]
TARGET_CPU = 60.0
"""Seconds of CPU for one student's whole course (issue 22)."""
STUDENTS, CORES = 200, 2


def completed_course(folder: Path) -> list[Path]:
    """Every course notebook written to ``folder`` with each exercise cell replaced by its solution cell."""
    paths = []
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        notebook = json.loads(path.read_text(encoding="utf-8"))
        cells = notebook["cells"]
        for cell, following in zip(cells, cells[1:]):
            if "exercise" in cell.get("metadata", {}).get("tags", []):
                cell["source"] = following["source"]
        (folder / path.name).write_text(json.dumps(notebook), encoding="utf-8")
        paths.append(folder / path.name)
    return paths


def cpu_seconds() -> float:
    """Processor time of this process and of its finished children (the answers' processes)."""
    times = os.times()
    return times.user + times.system + times.children_user + times.children_system


def grade_timed(path: Path, seed: int) -> tuple[float, float, float, float]:
    """(wall seconds, CPU seconds, score, max score) of grading the notebook at ``path``."""
    started, cpu = time.perf_counter(), cpu_seconds()
    grades = grade_notebook(path, seed=seed)
    wall, cpu = time.perf_counter() - started, cpu_seconds() - cpu
    return wall, cpu, sum(g.score for g in grades), sum(g.max_score for g in grades)


def main(rounds: int = 1) -> dict:
    """Grade the completed course ``rounds`` times; print and return the medians per notebook and the totals."""
    with tempfile.TemporaryDirectory() as folder:
        paths = completed_course(Path(folder))
        runs = {p.name: [grade_timed(p, seed) for seed in range(rounds)] for p in paths}
    print(f"{'notebook':32s} {'wall s':>7s} {'CPU s':>7s}  score")
    medians = {}
    for name, results in runs.items():
        wall, cpu = (statistics.median(r[k] for r in results) for k in (0, 1))
        score, most = results[-1][2:]
        medians[name] = (wall, cpu)
        print(f"{name:32s} {wall:7.2f} {cpu:7.2f}  {score:g} / {most:g}")
    wall, cpu = sum(w for w, _ in medians.values()), sum(c for _, c in medians.values())
    verdict = "OK" if cpu < TARGET_CPU else "OVER"
    print(f"{'whole course':32s} {wall:7.2f} {cpu:7.2f}  (target under {TARGET_CPU:g} s of CPU: {verdict})")
    projected = cpu * STUDENTS / CORES
    print(f"{STUDENTS} students on {CORES} cores: about {projected / 60:.0f} min of wall time (CPU-bound)")
    return {"notebooks": medians, "wall": wall, "cpu": cpu, "projected_seconds": projected}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=1, help="gradings of the course (medians per notebook)")
    main(parser.parse_args().rounds)
