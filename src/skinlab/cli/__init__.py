"""The ``skinlab`` command (also ``python -m skinlab``).

``skinlab figures --out DIR [--format png,svg,pdf] [--dpi 300] [--only NAME,...] [--list]``
    Regenerates every course figure (:data:`skinlab.course.registry.FIGURES`) without a browser,
    with a progress bar on stderr, and prints an index of the files written.
``skinlab render --model humanoid|tube|helix|FILE.gltf|FILE.glb|FILE.bvh [--vertices N]
[--pose SKELETON.json|FILE] [--animation walk|wave|twist|FILE.json|NAME --time T]
[--color influence|plain|weight:BONE] [--method lbs|dqs|palette] [--weights distance|geodesic|heat] [--size 800x600]
[--wireframe] [--bones] --out FILE.png``
    Renders one image offscreen. A glTF model plays its animation ``NAME`` at the file's time
    ``T`` (clamped to its keys); a BVH clip draws its skeleton at time ``T``. Files are read by
    :func:`skinlab.load` (any suffix of :data:`skinlab.formats.LOADERS`).
``skinlab weights [--vertices N] [--methods distance,geodesic,heat]``
    Binds the humanoid with each method and prints the table of
    :func:`skinlab.core.weights.quality.weight_report` (leakage between limbs, knee and elbow
    under LBS and DQS, the largest weight jump, seconds to bind), with a progress bar on
    stderr while a binding takes more than a second.
``skinlab convert IN OUT [--model MODEL] [--motion FILE] [--names MAP.json]``
    Writes a rig with :func:`skinlab.save` (a glTF, ``.gltf`` or ``.glb``, is the format that
    holds one): a BVH clip retargeted onto ``--model``
    (built-in names or a glTF file), or a glTF model again, with ``--motion`` (a BVH or glTF
    file) retargeted onto it as one more animation. ``--names`` maps source to target bones
    (JSON object); without it, bones of the same name are matched (the CMU clips onto the
    humanoid with :data:`skinlab.models.samples.CMU_TO_HUMANOID`).
``skinlab grade SUBMISSION.ipynb|FOLDER [--json] [--seed N] [--timeout S]``
    Grades submitted notebooks with :func:`skinlab.course.grading.grade_notebook`: each answer
    cell alone in a fresh, resource-limited process without skinlab, on hidden cases from a
    fresh seed; prints per exercise the score, the maximum and a one-line reason (``--json``: a
    list of objects ``notebook``, ``name``, ``score``, ``max``, ``reason``). Exits 0 whatever the
    answers; 2 for a missing file or one that is not a notebook.
``skinlab doctor``
    Prints :func:`skinlab.cli.doctor.report`: versions, OpenGL, widget extensions.

Bad arguments, unknown models or bones and unreadable files end with a message and exit
status 2; a figure that fails to draw makes ``figures`` exit with status 1 after the rest
are written.

Each command is one module of this package with ``add_parser(subparsers)``, which registers its
subparser and options, and ``run(args)``, which carries it out and returns the exit status; a new
command is one such module and one entry in :data:`COMMANDS`.
"""

from __future__ import annotations

import argparse
import sys

from skinlab._version import __version__
from skinlab.cli import convert, doctor, figures, grade, render, weights
from skinlab.cli._shared import ProgressBar, progress_bar

__all__ = ["main", "build_parser", "COMMANDS", "ProgressBar", "progress_bar"]

COMMANDS = (figures, render, weights, convert, grade, doctor)
"""The command modules, in the order of ``skinlab --help``."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``skinlab`` command, one subcommand per module of :data:`COMMANDS`."""
    parser = argparse.ArgumentParser(
        prog="skinlab", description="skinlab: skeletal animation and skinning, from the command line."
    )
    parser.add_argument("--version", action="version", version=f"skinlab {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in COMMANDS:
        subparser = command.add_parser(subparsers)
        subparser.set_defaults(command_parser=subparser, run=command.run)
    return parser


def main(argv=None) -> int:
    """Run the ``skinlab`` command.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 success, 1 a figure or the renderer failed, 2 bad arguments (argparse
        exits with 2 itself, via ``SystemExit``).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    return args.run(args)
