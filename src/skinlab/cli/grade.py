"""``skinlab grade``: grade submitted notebooks in isolation, on hidden cases (:mod:`skinlab.course.grading`)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``grade`` and its options with ``subparsers``; return its parser."""
    grade = subparsers.add_parser(
        "grade",
        help="grade submitted notebooks: each answer alone in a fresh process, on hidden cases",
        description="Grade each exercise of the submitted notebooks (a notebook, or a folder searched for "
        "*.ipynb): its answer cell runs alone in a resource-limited process without skinlab, on cases "
        "from a fresh seed. Prints per exercise the score, the maximum and a one-line reason; exits 0 "
        "whatever the answers, 2 for a missing file or one that is not a notebook.",
    )
    grade.add_argument("submission", help="a submitted notebook, or a folder of them (searched recursively)")
    grade.add_argument("--json", action="store_true", help="print a JSON list, one object per exercise")
    grade.add_argument("--seed", type=int, default=None, help="seed of the hidden cases (default: a fresh one)")
    grade.add_argument("--timeout", type=float, default=None, help="wall-clock seconds per exercise (default 20)")
    return grade


def _notebooks(path: Path) -> list[Path]:
    if path.is_dir():
        return sorted(p for p in path.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    return [path]


def run(args) -> int:
    """Grade ``args.submission`` and print the grades (text, or JSON with ``--json``)."""
    from skinlab.course.grading import TIMEOUT, grade_notebook

    path = Path(args.submission)
    if not path.exists():
        print(f"skinlab grade: error: {path}: no such file or folder", file=sys.stderr)
        return 2
    timeout = TIMEOUT if args.timeout is None else args.timeout
    if timeout <= 0:
        args.command_parser.error(f"--timeout: expected a positive number of seconds, got {timeout:g}")
    rows = []
    for notebook in _notebooks(path):
        try:
            grades = grade_notebook(notebook, seed=args.seed, timeout=timeout)
        except ValueError as error:
            print(f"skinlab grade: error: {error}", file=sys.stderr)
            return 2
        rows += [{"notebook": str(notebook), "name": g.name, "score": g.score, "max": g.max_score,
                  "reason": g.reason} for g in grades]  # fmt: skip
    if args.json:
        print(json.dumps(rows, indent=1))
        return 0
    for notebook in dict.fromkeys(row["notebook"] for row in rows):
        mine = [row for row in rows if row["notebook"] == notebook]
        print(f"{notebook}: {sum(r['score'] for r in mine):g} / {sum(r['max'] for r in mine):g}")
        for row in mine:
            print(f"  {row['name']:24s} {row['score']:5g} / {row['max']:g}  {row['reason']}")
    return 0
