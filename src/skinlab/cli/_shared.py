"""What the commands share: the progress bars, comma lists, and the models and rig files they read.

A private module with public names: the command modules of :mod:`skinlab.cli` import from it.
"""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["MODELS", "ProgressBar", "built_in_model", "comma_list", "is_file_name", "progress_bar", "rig_file"]

MODELS = ("humanoid", "tube", "helix")
"""The built-in models that ``--model`` names."""


class ProgressBar:
    """A text progress bar on a stream (stderr by default).

    On a terminal it redraws one line (``[#####-----] 5/10 name``); otherwise (a log, a
    pipe) it prints one line per step.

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


def progress_bar(description: str):
    """A tqdm bar on stderr that appears only once the work has taken a second.

    Pass it as ``skinlab.bind(..., progress=progress_bar("heat"))``.
    """
    from tqdm import tqdm

    return tqdm(desc=description, delay=1.0, leave=False, file=sys.stderr, unit="step")


def comma_list(text: str) -> list:
    """The non-empty, stripped items of a comma-separated argument."""
    return [item.strip() for item in text.split(",") if item.strip()]


def is_file_name(value: str) -> bool:
    """Whether ``value`` names a file skinlab reads (its suffix is in the formats' table), not a built-in."""
    from skinlab.formats import LOADERS

    return Path(value).suffix.lower() in LOADERS


def rig_file(value, parser, option: str = "--model", needs: tuple = ("skeleton",)):
    """The :class:`~skinlab.Rig` in file ``value`` (:func:`skinlab.load`) with the parts ``needs``, or parser.error."""
    from skinlab.formats import load

    path = Path(value)
    if not path.is_file():
        parser.error(f"{option}: no such file {str(value)!r}")
    try:
        rig = load(path)
    except (OSError, ValueError) as exc:
        parser.error(f"{option}: cannot read {str(value)!r}: {exc}")
    missing = [part for part in needs if part not in rig.parts]
    if missing:
        parser.error(f"{option}: {str(value)!r} has no {' or '.join(missing)}")
    return rig


def built_in_model(args, parser):
    """The built-in model ``args.model`` (with ``args.vertices`` for the humanoid): ``(mesh, skeleton)``."""
    from skinlab.models import shapes as models

    if args.model not in MODELS:
        parser.error(
            f"--model: expected one of {', '.join(MODELS)} or a .gltf, .glb, .bvh or skeleton .json file, "
            f"got {args.model!r}"
        )
    if args.vertices is not None and args.model != "humanoid":
        parser.error("--vertices applies to --model humanoid only")
    try:
        if args.model == "humanoid":
            return models.humanoid(12000 if args.vertices is None else args.vertices)
        return models.tube() if args.model == "tube" else models.helix()
    except ValueError as exc:
        parser.error(f"--vertices: {exc}")
