"""What the commands share: the progress bars, comma lists, and the models and rig files they read.

A private module with public names: the command modules of :mod:`skinlab.cli` import from it.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import warnings
from pathlib import Path

__all__ = [
    "MODELS",
    "ProgressBar",
    "add_model_arguments",
    "built_in_model",
    "check_output",
    "comma_list",
    "finite",
    "is_file_name",
    "model_binding",
    "model_choices",
    "model_path",
    "model_rig",
    "progress_bar",
    "rig_file",
]

MODELS = ("humanoid", "tube", "helix")
"""The built-in models that ``--model`` names."""


class ProgressBar:
    """A text progress bar on a stream (stderr by default); deprecated, use :func:`progress_bar` (tqdm).

    On a terminal it redraws one line (``[#####-----] 5/10 name``); otherwise (a log, a
    pipe) it prints one line per step. The commands draw their bars with tqdm since 0.2.0;
    this class warns (``DeprecationWarning``) and goes in the next release.

    Parameters
    ----------
    total : int
        Number of steps.
    stream : file-like, optional
        Default ``sys.stderr``.
    width : int
        Characters of the bar.
    """

    def __init__(self, total: int, stream=None, width: int = 28):
        warnings.warn(
            "skinlab.cli.ProgressBar is deprecated and goes in the next release; use tqdm (skinlab.cli.progress_bar)",
            DeprecationWarning,
            stacklevel=2,
        )
        self.total = max(int(total), 1)
        self.stream = sys.stderr if stream is None else stream
        self.width = int(width)
        self.done = 0
        self._tty = bool(getattr(self.stream, "isatty", lambda: False)())

    def _bar(self) -> str:
        filled = round(self.width * self.done / self.total)
        return "[" + "#" * filled + "-" * (self.width - filled) + f"] {self.done}/{self.total}"

    def start(self, label: str) -> None:
        """Announce the step about to run."""
        if self._tty:
            self.stream.write(f"\r\033[K{self._bar()} {label} ...")
            self.stream.flush()

    def advance(self, label: str, note: str = "") -> None:
        """Count one step as done."""
        self.done += 1
        line = f"{self._bar()} {label}" + (f" ({note})" if note else "")
        self.stream.write(f"\r\033[K{line}" if self._tty else line + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End the bar's line."""
        if self._tty:
            self.stream.write("\n")
            self.stream.flush()


def progress_bar(description: str, total: int | None = None, unit: str = "step", transient: bool = True):
    """The commands' one progress bar: tqdm on stderr.

    Parameters
    ----------
    description : str
        Shown before the bar.
    total : int, optional
        Steps, if known now (a binding sets its own through ``reset``).
    unit : str
        What a step is.
    transient : bool
        True (a binding): the bar appears once the work has taken a second, only on a terminal,
        and is wiped when done, so a log gets no stale line. False (``figures``): shown from
        the start, on a log too, and kept.

    Returns
    -------
    tqdm.tqdm
        Pass it as ``skinlab.bind(..., progress=progress_bar("heat"))``, or ``update`` it.
    """
    from tqdm import tqdm

    if transient:
        return tqdm(desc=description, total=total, delay=1.0, leave=False, file=sys.stderr, unit=unit, disable=None)
    return tqdm(desc=description, total=total, file=sys.stderr, unit=unit, dynamic_ncols=True)


def finite(text: str) -> float:
    """An argparse type: a finite number (``nan`` and ``inf`` refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def check_output(path: Path, parser, option: str, suffixes) -> None:
    """parser.error unless ``path`` can be written: a known suffix, not a folder, in a writable folder.

    Run before any work, so that a typo in the output costs nothing.
    """
    if path.suffix.lower() not in suffixes:
        parser.error(f"{option}: expected a file ending in {', '.join(suffixes)}, got {str(path)!r}")
    if path.is_dir():
        parser.error(f"{option}: {str(path)!r} is a folder; give a file name")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        parser.error(f"{option}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        parser.error(f"{option}: cannot write in folder {str(folder)!r}")


def comma_list(text: str) -> list:
    """The non-empty, stripped items of a comma-separated argument."""
    return [item.strip() for item in text.split(",") if item.strip()]


def is_file_name(value: str) -> bool:
    """Whether ``value`` names a file skinlab reads (its suffix is in the formats' table), not a built-in."""
    from skinlab.formats import LOADERS

    return Path(value).suffix.lower() in LOADERS


def model_choices() -> str:
    """What ``--model`` takes, for help texts and errors: the built-ins, the samples and the file suffixes."""
    from skinlab.formats import LOADERS
    from skinlab.models.samples import SAMPLES

    return f"one of {', '.join(MODELS)}, a sample ({', '.join(SAMPLES)}) or a file ({', '.join(sorted(LOADERS))})"


def add_model_arguments(parser, default=None) -> None:
    """Add ``--model``, ``--vertices``, ``--skeleton`` and ``--weights`` (what :func:`model_rig` reads)."""
    from skinlab.core.binding import BIND_METHODS

    parser.add_argument(
        "--model",
        default=default,
        metavar="MODEL",
        help="a built-in model (humanoid, tube, helix), a sample by name (fox, cmu_walk, ...: "
        "skinlab.models.SAMPLES) or a file skinlab reads (.gltf, .glb, .bvh, .obj, skeleton .json)"
        + (f"; default {default}" if default else ""),
    )
    parser.add_argument("--vertices", type=int, help="vertices of the humanoid, 500..100000 (default 12000)")
    parser.add_argument(
        "--skeleton",
        metavar="FILE.bvh|FILE.json",
        help="the skeleton of a model without one (an .obj mesh), bound with --weights",
    )
    parser.add_argument(
        "--weights",
        choices=BIND_METHODS,
        default=None,
        help="binding method: distance (the thesis's, default for models without weights), geodesic (along "
        "the body) or heat (bone heat); given for a file that brings its own weights, it rebinds the mesh",
    )


def model_path(value: str, parser, option: str = "--model") -> Path:
    """The file a sample name or a file name ``value`` stands for; parser.error for anything else."""
    from skinlab.models.samples import SAMPLES, sample_path

    if value in SAMPLES:
        return sample_path(value)
    if not is_file_name(value):
        parser.error(f"{option}: expected {model_choices()}, got {value!r}")
    return Path(value)


def rig_file(value, parser, option: str = "--model", needs: tuple = ("skeleton",)):
    """The :class:`~skinlab.Rig` in file (or sample) ``value`` with the parts ``needs``, or parser.error."""
    from skinlab.formats import load

    path = model_path(str(value), parser, option)
    if not path.is_file():
        parser.error(f"{option}: no such file {str(value)!r}")
    try:
        rig = load(path)
    except (OSError, ValueError, TypeError) as exc:
        parser.error(f"{option}: cannot read {str(value)!r}: {exc}")
    missing = [part for part in needs if part not in rig.parts]
    if missing:
        parser.error(f"{option}: {str(value)!r} has no {' or '.join(missing)}")
    return rig


def built_in_model(args, parser):
    """The built-in model ``args.model`` (with ``args.vertices`` for the humanoid): ``(mesh, skeleton)``."""
    from skinlab.models import shapes as models

    if args.model not in MODELS:
        parser.error(f"--model: expected {model_choices()}, got {args.model!r}")
    if args.vertices is not None and args.model != "humanoid":
        parser.error("--vertices applies to --model humanoid only")
    try:
        if args.model == "humanoid":
            return models.humanoid(12000 if args.vertices is None else args.vertices)
        return models.tube() if args.model == "tube" else models.helix()
    except ValueError as exc:
        parser.error(f"--vertices: {exc}")


def model_rig(args, parser, value: str, option: str = "--model"):
    """The rig ``value`` names, ``(rig, built_in)``: a built-in model (mesh and skeleton), or a sample or file.

    A mesh without bones (OBJ) takes its skeleton, and any animations, from ``--skeleton``;
    binding is :func:`model_binding`'s.
    """
    from skinlab.core.rig import Rig

    if value in MODELS:
        if args.skeleton is not None:
            parser.error("--skeleton applies to a mesh file without bones (.obj)")
        mesh, skeleton = built_in_model(args, parser)
        return Rig(mesh, skeleton), True
    if args.vertices is not None:
        parser.error("--vertices applies to --model humanoid only")
    rig = rig_file(value, parser, option, needs=())
    if args.skeleton is not None:
        if rig.skeleton is not None or rig.mesh is None:
            parser.error(f"--skeleton applies to a mesh file without bones (.obj); {value!r} has its own")
        bones = rig_file(args.skeleton, parser, "--skeleton")
        rig = Rig(rig.mesh, bones.skeleton, animations=dict(bones.animations))
    elif rig.skeleton is None:
        parser.error(f"{option}: {value!r} is a mesh without bones; give its skeleton with --skeleton FILE.bvh|.json")
    return rig, False


def model_binding(args, parser, rig):
    """The binding to draw ``rig`` with: the file's own, or one made with ``--weights`` (default distance).

    A file's own binding is replaced when ``--weights`` is given: the mesh is skinned into the
    skeleton's rest pose with the file's weights, then bound there (a file's bind pose need not
    be its rest pose).
    """
    from skinlab.core.binding import bind
    from skinlab.core.mesh import Mesh
    from skinlab.core.skinning import skin

    if rig.binding is not None and args.weights is None:
        return rig.binding
    method = args.weights or "distance"
    mesh = rig.mesh
    if rig.binding is not None:
        mesh = Mesh(skin(rig.binding, rig.skeleton.forward_kinematics(), normals=False), mesh.triangles)
    with progress_bar(f"binding ({method})") as bar:
        try:
            return bind(mesh, rig.skeleton, method=method, progress=bar)
        except ValueError as exc:
            parser.error(f"--weights {method}: {exc}")
