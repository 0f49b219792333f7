"""The ``skinlab`` command (also ``python -m skinlab``).

``skinlab figures --out DIR [--format png,svg,pdf] [--dpi 300] [--only NAME,...] [--list]``
    Regenerates every course figure (:data:`skinlab.course.registry.FIGURES`) without a browser,
    with a progress bar on stderr, and prints an index of the files written.
``skinlab render [--model MODEL] [--skeleton FILE.bvh|FILE.json] [--weights distance|geodesic|heat]
[--vertices N] [--pose SKELETON.json|FILE] [--animation walk|wave|twist|FILE.json|NAME --time T]
[--color influence|plain|weight:BONE] [--method lbs|dqs|palette] [--size 800x600]
[--wireframe] [--bones] --out FILE.png``
    Renders one image offscreen. ``MODEL`` is a built-in model (humanoid, tube, helix), a
    shipped sample by name (``fox``, ``cmu_walk``, ...: :data:`skinlab.models.SAMPLES`) or any
    file :func:`skinlab.load` reads (:data:`skinlab.formats.LOADERS`): a glTF model plays its
    animation ``NAME`` at the file's time ``T`` (clamped to its keys); a BVH clip draws its
    skeleton at time ``T``; an OBJ mesh takes its bones from ``--skeleton`` (and, from a BVH,
    its motion). ``--weights`` binds a model without weights, and rebinds one that has them.
``skinlab weights [--vertices N] [--methods distance,geodesic,heat]``
    Binds the humanoid with each method and prints the table of
    :func:`skinlab.core.weights.quality.weight_report` (leakage between limbs, knee and elbow
    under LBS and DQS, the largest weight jump, seconds to bind), with a progress bar on
    stderr while a binding takes more than a second.
``skinlab convert IN OUT [--model MODEL] [--skeleton FILE] [--weights METHOD] [--motion FILE] [--names MAP]``
    Writes a rig with :func:`skinlab.save` as glTF (``.gltf`` or ``.glb``): a BVH clip
    retargeted onto ``--model`` (as for ``render``), or a glTF model again, with ``--motion``
    (a BVH or glTF file) retargeted onto it as one more animation. Bones are paired by name,
    loosely (:func:`skinlab.core.retarget.match_bone_names`: case, ``mixamorig:`` and the
    spelling of a side aside), or by a shipped map onto the humanoid
    (:data:`skinlab.models.bone_maps.BONE_MAPS`: ``cmu``, ``mixamo``) when it pairs more;
    ``--names`` gives a JSON object of source bone -> target bone or a map's name. When
    nothing pairs, the error lists both skeletons' bones.
``skinlab grade SUBMISSION.ipynb|FOLDER [--json] [--seed N] [--timeout S]``
    Grades submitted notebooks with :func:`skinlab.course.grading.grade_notebook`: each answer
    cell alone in a fresh, resource-limited process without skinlab, on hidden cases from a
    fresh seed; prints per exercise the score, the maximum and a one-line reason (``--json``: a
    list of objects ``notebook``, ``name``, ``score``, ``max``, ``reason``). Exits 0 whatever the
    answers; 2 for a missing file or one that is not a notebook.
``skinlab doctor``
    Prints :func:`skinlab.cli.doctor.report`: versions, OpenGL, the optional parts, widget
    extensions; exit status 1 when something the package needs fails.

Exit status (:data:`EXIT_STATUS`): 0 success; 2 a usage error (bad arguments, an unknown
model, bone or sample, an unreadable file, an output that cannot be written: checked before
the work starts); 1 a failure while working (no OpenGL, a figure that fails to draw, after the
rest are written, ``doctor`` finding a failure, or any unexpected error). Every error is one
line on stderr, ``skinlab COMMAND: error: ...``; ``--debug`` shows the traceback of an
unexpected error instead.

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

__all__ = ["main", "build_parser", "COMMANDS", "EXIT_STATUS", "ProgressBar", "progress_bar"]

COMMANDS = (figures, render, weights, convert, grade, doctor)
"""The command modules, in the order of ``skinlab --help``."""

EXIT_STATUS = {
    0: "success",
    1: "a failure while working",
    2: "a usage error (arguments, input or output files)",
    130: "interrupted",
}
"""The exit statuses of every command, as ``skinlab --help`` lists them."""

_EPILOG = (
    "exit status: "
    + "; ".join(f"{code} {meaning}" for code, meaning in EXIT_STATUS.items())
    + (". Errors are one line on stderr; --debug shows the traceback of an unexpected one.")
)


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, ``PROG: error: MESSAGE``, and exit status 2."""

    def error(self, message):
        """Print ``message`` as one line on stderr and exit with status 2."""
        self.exit(2, f"{self.prog}: error: {' '.join(str(message).split())}\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``skinlab`` command, one subcommand per module of :data:`COMMANDS`."""
    parser = _Parser(
        prog="skinlab", description="skinlab: skeletal animation and skinning, from the command line.", epilog=_EPILOG
    )
    parser.add_argument("--version", action="version", version=f"skinlab {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the traceback of an unexpected error")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in COMMANDS:
        subparser = command.add_parser(subparsers)
        subparser.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS)
        subparser.epilog = f"{subparser.epilog}\n{_EPILOG}" if subparser.epilog else _EPILOG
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
        Exit status (:data:`EXIT_STATUS`): 0 success, 1 a failure while working (an unexpected
        error is reported in one line, its traceback only with ``--debug``), 2 a usage error
        (argparse and the commands' argument checks exit with 2 themselves, via ``SystemExit``).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        return args.run(args)
    except KeyboardInterrupt:
        print(f"skinlab {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # the one handler: a line, not a traceback, unless asked for
        if args.debug:
            raise
        message = " ".join(str(exc).split()) or "(no message)"
        print(f"skinlab {args.command}: error: {type(exc).__name__}: {message} (--debug shows where)", file=sys.stderr)
        return 1
