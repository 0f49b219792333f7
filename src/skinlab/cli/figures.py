"""``skinlab figures``: draw the registered figures into a folder, without a browser."""

from __future__ import annotations

import argparse
import sys
import textwrap
import time
from pathlib import Path

from skinlab.cli._shared import comma_list, progress_bar

__all__ = ["add_parser", "run"]

FORMATS = ("png", "svg", "pdf")


def _dpi(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not 10 <= value <= 1200:
        raise argparse.ArgumentTypeError(f"must be 10..1200, got {value}")
    return value


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``figures`` and its options with ``subparsers``; return its parser."""
    figures = subparsers.add_parser(
        "figures",
        help="regenerate every registered figure into a folder",
        description="Draw the registered figures (the thesis's figures and the course's "
        "plots) and save them; no browser needed.",
    )
    figures.add_argument("--out", type=Path, help="output folder (created if missing)")
    figures.add_argument(
        "--format", default="png,svg,pdf", help="comma-separated formats: png, svg, pdf (default all three)"
    )
    figures.add_argument("--dpi", type=_dpi, default=300, help="resolution of PNG files (default 300)")
    figures.add_argument("--only", help="comma-separated figure names (see --list); default all")
    figures.add_argument("--list", action="store_true", help="list the registered figures and exit")
    return figures


def _list(registry) -> int:
    for name, spec in registry.items():
        number = f"fig. {spec.thesis_figure}" if spec.thesis_figure else "-"
        print(f"{name:<24} {number:<8} {spec.caption}")
    return 0


def _checked(args, parser, registry):
    """``(formats, names)`` from the arguments; the output folder made; parser.error on a bad one."""
    if args.out is None:
        parser.error("--out DIR is required (the folder to write the figures to)")
    formats = comma_list(args.format)
    unknown = [f for f in formats if f not in FORMATS]
    if unknown or not formats:
        parser.error(f"--format: choose from {', '.join(FORMATS)}; got {args.format!r}")
    names = list(registry) if args.only is None else comma_list(args.only)
    missing = [n for n in names if n not in registry]
    if missing or not names:
        parser.error(
            f"--only: no figures called {', '.join(missing) or repr(args.only)}; registered are {', '.join(registry)}"
        )
    out = args.out
    if out.exists() and not out.is_dir():
        parser.error(f"--out: {str(out)!r} exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        parser.error(f"--out: cannot create {str(out)!r}: {exc}")
    return formats, names


def run(args) -> int:
    """Draw and save the figures ``args`` name; exit status 1 if one failed (the rest are written)."""
    from skinlab.course._style import export
    from skinlab.course.registry import FIGURES as registry

    if args.list:
        return _list(registry)
    formats, names = _checked(args, args.command_parser, registry)
    written, failed = {}, {}
    with progress_bar("figures", total=len(names), unit="figure", transient=False) as progress:
        for name in names:
            progress.set_postfix_str(name)
            started = time.perf_counter()
            try:
                written[name] = export(registry[name].function(), args.out / name, formats, args.dpi)
            except Exception as exc:  # report and keep going: one broken figure must not cost the others
                failed[name] = f"{type(exc).__name__}: {exc}"
                progress.write(f"{name}: FAILED", file=sys.stderr)
            else:
                progress.write(f"{name}: {time.perf_counter() - started:.1f} s", file=sys.stderr)
            progress.update(1)
    _print_index(registry, written, args.out)
    for name, error in failed.items():
        print(f"skinlab figures: error: {name} failed: {error}", file=sys.stderr)
    return 1 if failed else 0


def _print_index(registry, written: dict, out: Path) -> None:
    print(f"Wrote {sum(len(files) for files in written.values())} files for {len(written)} figures to {out}:")
    print(f"{'figure':<24} {'thesis':<7} caption / files")
    for name, files in written.items():
        spec = registry[name]
        number = f"fig. {spec.thesis_figure}" if spec.thesis_figure else "-"
        caption = textwrap.fill(spec.caption, 90, initial_indent=" " * 33, subsequent_indent=" " * 33).lstrip()
        print(f"{name:<24} {number:<7} {caption}")
        print(" " * 33 + ", ".join(Path(f).name for f in files))
