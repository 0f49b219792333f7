"""``skinlab weights``: the binding methods compared on the humanoid (leakage, joints, smoothness, time)."""

from __future__ import annotations

import argparse

from skinlab.cli._shared import comma_list, progress_bar
from skinlab.core.binding import BIND_METHODS

__all__ = ["add_parser", "run"]


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register ``weights`` and its options with ``subparsers``; return its parser."""
    weights = subparsers.add_parser(
        "weights",
        help="compare the binding methods on the humanoid (leakage, joints, smoothness)",
        description="Bind the humanoid with each method and print leakage between limbs, the knee "
        "and elbow under LBS and DQS, the largest weight jump and the binding time.",
    )
    weights.add_argument("--vertices", type=int, default=12000, help="vertices of the humanoid (default 12000)")
    weights.add_argument(
        "--methods", default=",".join(BIND_METHODS), help="comma-separated binding methods (default all three)"
    )
    return weights


def run(args) -> int:
    """Bind the humanoid with each of ``--methods`` and print the quality table."""
    from skinlab.core.weights.quality import weight_report
    from skinlab.models import HUMANOID_PARTS, humanoid

    parser = args.command_parser
    methods = comma_list(args.methods)
    unknown = [m for m in methods if m not in BIND_METHODS]
    if unknown or not methods:
        parser.error(f"--methods: unknown {unknown}; choose from {', '.join(BIND_METHODS)}")
    try:
        mesh, skeleton = humanoid(args.vertices)
    except (TypeError, ValueError) as exc:
        parser.error(f"--vertices: {exc}")
    with progress_bar("binding") as bar:
        report = weight_report(mesh, skeleton, methods=methods, progress=bar, parts=HUMANOID_PARTS)
    print(report.table())
    return 0
